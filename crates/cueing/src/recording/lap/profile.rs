//! The inputs of the lap's vehicle model as functions of time: [`LapProfile`].

use super::check::SpecCheck;
use super::{BumpShape, Corner, LaneChange, LapSpec};
use crate::error::CueingError;
use std::f64::consts::PI;

/// The inputs of the lap's vehicle model as functions of time (module docs): acceleration,
/// speed, curvature and road height, of the built-in lap ([`LapProfile::new`]) or of any
/// [`LapSpec`] ([`LapProfile::from_spec`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LapProfile {
    /// The acceleration transitions, the stop releases included: `(start, duration, level)`.
    pub(super) segs: Vec<(f64, f64, f64)>,
    /// The bumps with the rear axle's delay: `(time, duration, height, delay, shape)`.
    bumps: Vec<(f64, f64, f64, f64, BumpShape)>,
    /// The corners.
    corners: Vec<Corner>,
    /// The lane changes.
    lane_changes: Vec<LaneChange>,
    /// Duration (s).
    pub(super) duration: f64,
}

impl Default for LapProfile {
    fn default() -> Self {
        Self::new()
    }
}

/// `(1 − cos(π s))/2` for `s` in `[0, 1]`.
fn raised(s: f64) -> f64 {
    0.5 * (1.0 - (PI * s).cos())
}

impl LapProfile {
    /// The built-in lap's profile ([`LapSpec::builtin`]).
    pub fn new() -> Self {
        Self::from_spec(&LapSpec::builtin()).expect("the built-in lap is a valid spec")
    }

    /// The profile of `spec`, validated: every value finite; durations, ramps and periods > 0,
    /// holds and pauses ≥ 0; every table in time order and starting at ≥ 0, transitions,
    /// corners and lane changes not overlapping; everything over by `spec.duration`; a stop
    /// only from a braking level; the speed never negative (never clamped: a spec whose speed
    /// would go negative is an error); no bump met at less than 1 m/s. Errors are
    /// [`CueingError::InvalidScenario`] naming the spec and what is wrong.
    pub fn from_spec(spec: &LapSpec) -> Result<Self, CueingError> {
        let ck = SpecCheck {
            name: &spec.name,
            duration: spec.duration,
        };
        if spec.name.trim().is_empty() {
            return Err(ck.bad("the name is empty".into()));
        }
        ck.positive("duration", spec.duration)?;
        ck.positive("stop_release", spec.stop_release)?;
        let segs = ck.accel_segments(spec)?;
        ck.corners(&spec.corners)?;
        ck.lane_changes(&spec.lane_changes)?;
        ck.bumps(&spec.bumps)?;
        let mut p = Self {
            segs,
            bumps: Vec::new(),
            corners: spec.corners.clone(),
            lane_changes: spec.lane_changes.clone(),
            duration: spec.duration,
        };
        ck.speed_never_negative(&p)?;
        p.bumps = ck.placed_bumps(&p, &spec.bumps)?;
        Ok(p)
    }

    /// Duration of the drive (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Longitudinal acceleration `a_x(t)` (m/s²).
    pub fn accel(&self, t: f64) -> f64 {
        let mut a = 0.0;
        for &(t0, dur, a1) in &self.segs {
            if t < t0 {
                return a;
            }
            if t < t0 + dur {
                return a + (a1 - a) * raised((t - t0) / dur);
            }
            a = a1;
        }
        a
    }

    /// Speed `v(t) = ∫₀ᵗ a_x` (m/s), in closed form; never negative (rounding at rest is
    /// clamped to 0; [`LapProfile::from_spec`] refuses a spec whose speed would go negative).
    pub fn speed(&self, t: f64) -> f64 {
        self.raw_speed(t).max(0.0)
    }

    /// The closed-form speed, not clamped.
    pub(super) fn raw_speed(&self, t: f64) -> f64 {
        let (mut v, mut level, mut tp) = (0.0, 0.0, 0.0);
        for &(t0, dur, a1) in &self.segs {
            if t < t0 {
                return v + level * (t - tp);
            }
            v += level * (t0 - tp);
            if t < t0 + dur {
                let tau = t - t0;
                let ramp = tau - dur / PI * (PI * tau / dur).sin();
                return v + level * tau + 0.5 * (a1 - level) * ramp;
            }
            v += dur * 0.5 * (level + a1);
            level = a1;
            tp = t0 + dur;
        }
        v + level * (t - tp)
    }

    /// Path curvature `κ(t)` (1/m, positive turning right): the corners and the lane changes.
    pub fn curvature(&self, t: f64) -> f64 {
        let mut k = 0.0;
        for c in &self.corners {
            let (t0, ramp, hold, kc) = (c.start, c.ramp, c.hold, c.curvature);
            let s = t - t0;
            k += if s < 0.0 || s >= 2.0 * ramp + hold {
                0.0
            } else if s < ramp {
                kc * raised(s / ramp)
            } else if s <= ramp + hold {
                kc
            } else {
                kc * (1.0 - raised((s - ramp - hold) / ramp))
            };
        }
        for l in &self.lane_changes {
            let (t0, period, amp) = (l.start, l.period, l.curvature);
            let s = t - t0;
            if (0.0..period).contains(&s) {
                k += amp * (2.0 * PI * s / period).sin();
            }
            if let Some(pause) = l.pause {
                let s = t - t0 - period - pause;
                if (0.0..period).contains(&s) {
                    k -= amp * (2.0 * PI * s / period).sin();
                }
            }
        }
        k
    }

    /// Road height under the front and the rear axle and their rates:
    /// `(h_f, h_r, ḣ_f, ḣ_r)` (m, m/s; up positive).
    pub fn road(&self, t: f64) -> (f64, f64, f64, f64) {
        let profile = |s: f64, dur: f64, h: f64, shape: BumpShape| -> (f64, f64) {
            if !(0.0..dur).contains(&s) {
                return (0.0, 0.0);
            }
            match shape {
                BumpShape::HalfSine => {
                    let x = PI * s / dur;
                    (h * x.sin(), h * PI / dur * x.cos())
                }
                BumpShape::Cosine => {
                    let x = 2.0 * PI * s / dur;
                    (0.5 * h * (1.0 - x.cos()), h * PI / dur * x.sin())
                }
            }
        };
        let mut out = (0.0, 0.0, 0.0, 0.0);
        for &(t0, dur, h, delay, shape) in &self.bumps {
            let (hf, df) = profile(t - t0, dur, h, shape);
            let (hr, dr) = profile(t - t0 - delay, dur, h, shape);
            out.0 += hf;
            out.1 += hr;
            out.2 += df;
            out.3 += dr;
        }
        out
    }
}
