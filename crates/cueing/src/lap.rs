//! The built-in 6-DoF drive, [`MotionScenario::builtin_lap`] (issue 13): an 85 s lap of a road
//! car with a launch from standstill, four corners (two right, two left), braking into a
//! corner, a double lane change, road bumps and a pothole, and a stop.
//!
//! Body axes (model.md §8): `x` forward, `y` right, `z` down; roll `φ` positive right side
//! down, pitch `θ` positive nose up, yaw `ψ` positive nose right; accelerations without gravity.
//! Everything is deterministic and made from a simple vehicle model whose numbers are the
//! `pub const`s of this module ([`LapProfile`] evaluates its inputs):
//!
//! 1. **Speed.** The longitudinal acceleration `a_x(t)` is a piecewise profile of constant levels
//!    joined by raised-cosine transitions `a(t) = a₀ + (a₁ − a₀)(1 − cos(π s))/2`,
//!    `s = (t − t₀)/T` (as [`Scenario::builtin`]), the transitions [`LAP_ACCEL_SEGMENTS`]:
//!    standstill until 2 s; launch to 3 m/s² over 0.8 s; a gear-shift dip to 1 m/s² at 5 s and
//!    back to 2.2 m/s² (0.3 s each); easing off at 9 s (1.5 s) to cruise at 18.01 m/s; on the
//!    straight after the first corner 2 m/s² from 20 s (1 s) to 24 s (1 s): 26.01 m/s; **braking
//!    into the second corner**, −6 m/s² from 27 s (0.6 s), released from 29.5 s over 0.8 s
//!    while turning in (trail braking), leaving 10.41 m/s; the exit, 2.5 m/s² from 35.5 s (1 s)
//!    to 40 s (1 s): 21.66 m/s; the final stop, −4 m/s² from 75 s (1 s), released over
//!    [`LAP_STOP_RELEASE`] = 0.6 s at the instant (≈ 80.6 s) at which the speed reaches zero
//!    exactly; standstill to [`LAP_DURATION`] = 85 s. The speed `v(t)` is the exact integral of
//!    the profile (closed form, [`LapProfile::speed`]), never negative, at most 26.01 m/s;
//!    `|a_x|` ≤ 6 m/s², also combined with `a_y`.
//! 2. **Path.** The path curvature `κ(t)` (1/m, positive = turning right) is the sum of the
//!    corners [`LAP_CORNERS`] — raised-cosine ramps into and out of a constant radius — and the
//!    double lane change [`LAP_LANE_CHANGE`] — one period of `−κ_lc sin(2π s)` (a lane to the
//!    left and straight again), a pause, one period of `+κ_lc sin(2π s)` (back):
//!
//!    | corner | start (s) | ramp (s) | hold (s) | radius (m) | speed (m/s) | `a_y` (m/s²) |
//!    |---|---|---|---|---|---|---|
//!    | 1 right | 12.0 | 1.5 | 4.0 | 60 | 18.01 | 5.41 |
//!    | 2 left (after braking) | 29.8 | 1.2 | 3.0 | 20 | 10.41 | −5.42 |
//!    | 3 right | 57.0 | 2.0 | 3.5 | 80 | 21.66 | 5.86 |
//!    | 4 left | 67.0 | 1.5 | 3.0 | 100 | 21.66 | −4.69 |
//!
//!    The lane change starts at 43 s with periods of 2.5 s and a 1.5 s pause, `κ_lc` =
//!    0.0075 1/m: at 21.66 m/s a lateral offset `v²κ_lc T²/(2π)` ≈ 3.5 m and `|a_y|` peaks of ≈ 3.5 m/s².
//!    The yaw rate is `ω_ψ = v κ`, the lateral acceleration `a_y = v² κ = v ω_ψ` (positive to
//!    the right, the centripetal acceleration of a right turn), the heading `ψ = ∫ ω_ψ dt` (up to 1.65 rad after corner 1, back to
//!    −0.02 rad at the end: the lap nearly closes its heading).
//! 3. **Pitch and roll** from damped second-order suspension models:
//!    `θ̈ + 2ζ_θωθ θ̇ + ωθ² θ = ωθ² (k_θ a_x + θ_road)` with the longitudinal built-in's
//!    [`PITCH_OMEGA_N`] = 2π·1.2 rad/s, [`PITCH_ZETA`] = 0.4, [`PITCH_GAIN`] = 0.003 rad/(m/s²)
//!    (nose up on acceleration, down on braking; ≈ 1° of dive at −6 m/s², 1.2° with the overshoot), and
//!    `φ̈ + 2ζ_φωφ φ̇ + ωφ² φ = −ωφ² k_φ a_y` with [`ROLL_OMEGA_N`] = 2π·1.0 rad/s,
//!    [`ROLL_ZETA`] = 0.5, [`ROLL_GAIN`] = 0.008 rad/(m/s²): the body rolls *out* of the corner,
//!    a right turn (`a_y > 0`) lowers the left side, `φ < 0` (≈ 2.7° at 5.9 m/s²).
//!    `w_roll = φ̇`, `w_pitch = θ̇`.
//! 4. **Road bumps** ([`LAP_BUMPS`]): half-sine road height profiles `h(t) = H sin(π s)` under
//!    the front axle (a 5 cm bump at 51 s over 0.25 s, a 3 cm pothole at 53 s over 0.15 s, a
//!    4 cm bump at 54.5 s over 0.2 s), met by the rear axle [`LAP_WHEELBASE`]` / v` later (2.7 m;
//!    ≈ 0.125 s). The body's height `y` (up) follows the mean height of the axles
//!    `h_m = (h_f + h_r)/2` through a quarter-car-like suspension,
//!    `ÿ = ω_z² (h_m − y) + 2ζ_z ω_z (ḣ_m − ẏ)` with [`HEAVE_OMEGA_N`] = 2π·1.3 rad/s,
//!    [`HEAVE_ZETA`] = 0.35, and `a_z = −ÿ` (positive down: going up over a bump is `a_z < 0`
//!    first; peaks of 2.5–2.8 m/s²); the road pitch under the car, `θ_road = (h_f − h_r)/L`, is the
//!    small pitch excitation of the bumps.
//!
//! The model is integrated with classical RK4 at `dt/10` from rest (state `θ, θ̇, φ, φ̇, y, ẏ,
//! ψ`); the samples are taken at `t_k = k·dt`, `k = 0..=round(85/dt)`, with the exact
//! inputs (`a_x`, `v`, `κ`) at `t_k`. All three attitude angles are recorded.
//!
//! ```
//! use mca_cueing::{Channel, MotionScenario};
//! let lap = MotionScenario::builtin_lap(0.01)?;
//! assert_eq!((lap.name(), lap.len()), ("builtin-lap", 8501));
//! let lateral = lap.channel(Channel::Lateral)?;
//! assert!(lateral.a_x().iter().any(|&a| a > 5.0) && lateral.a_x().iter().any(|&a| a < -5.0));
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::error::CueingError;
use crate::motion::MotionScenario;
#[cfg(doc)]
use crate::scenario::Scenario;
use crate::scenario::{MAX_SAMPLES, PITCH_GAIN, PITCH_OMEGA_N, PITCH_ZETA};
use std::f64::consts::PI;

/// Duration of the lap (s).
pub const LAP_DURATION: f64 = 85.0;

/// The raised-cosine transitions of the lap's acceleration profile:
/// `(start time s, duration s, target level m/s²)`. The final release (to 0 over
/// [`LAP_STOP_RELEASE`]) is appended at the instant that brings the car exactly to rest.
pub const LAP_ACCEL_SEGMENTS: [(f64, f64, f64); 11] = [
    (2.0, 0.8, 3.0),   // launch
    (5.0, 0.3, 1.0),   // gear-shift dip
    (5.3, 0.3, 2.2),   // second gear
    (9.0, 1.5, 0.0),   // cruise at 18.01 m/s
    (20.0, 1.0, 2.0),  // accelerate on the straight
    (24.0, 1.0, 0.0),  // cruise at 26.01 m/s
    (27.0, 0.6, -6.0), // brake into corner 2
    (29.5, 0.8, 0.0),  // release while turning in: 10.41 m/s
    (35.5, 1.0, 2.5),  // corner exit
    (40.0, 1.0, 0.0),  // cruise at 21.66 m/s
    (75.0, 1.0, -4.0), // final stop
];

/// Duration of the release of the final stop (s).
pub const LAP_STOP_RELEASE: f64 = 0.6;

/// The corners: `(start time s, ramp duration s, hold duration s, curvature 1/m)`, curvature
/// positive to the right (`1/R`); a raised-cosine ramp in, the hold at constant radius, the same
/// ramp out.
pub const LAP_CORNERS: [(f64, f64, f64, f64); 4] = [
    (12.0, 1.5, 4.0, 1.0 / 60.0),   // 1: right, R = 60 m at 18.01 m/s
    (29.8, 1.2, 3.0, -1.0 / 20.0),  // 2: left, R = 20 m at 10.41 m/s, after braking
    (57.0, 2.0, 3.5, 1.0 / 80.0),   // 3: right, R = 80 m at 21.66 m/s
    (67.0, 1.5, 3.0, -1.0 / 100.0), // 4: left, R = 100 m at 21.66 m/s
];

/// The double lane change: `(start time s, period s, pause s, curvature amplitude 1/m)`:
/// `κ = −κ_lc sin(2π s)` over one period (a lane to the left), straight for the pause, then
/// `κ = +κ_lc sin(2π s)` over one period (back to the right).
pub const LAP_LANE_CHANGE: (f64, f64, f64, f64) = (43.0, 2.5, 1.5, 0.0075);

/// The road bumps under the front axle: `(time s, duration s, height m)`, height positive up
/// (a bump), negative a pothole; half-sine profiles.
pub const LAP_BUMPS: [(f64, f64, f64); 3] = [
    (51.0, 0.25, 0.05),  // a 5 cm bump
    (53.0, 0.15, -0.03), // a 3 cm pothole
    (54.5, 0.2, 0.04),   // a 4 cm bump
];

/// Wheelbase (m): the rear axle meets a bump `LAP_WHEELBASE / v` after the front axle.
pub const LAP_WHEELBASE: f64 = 2.7;
/// Natural frequency of the lap's roll suspension model (rad/s).
pub const ROLL_OMEGA_N: f64 = 2.0 * PI * 1.0;
/// Damping ratio of the lap's roll suspension model.
pub const ROLL_ZETA: f64 = 0.5;
/// Static roll gain (rad per m/s² of lateral acceleration; the body rolls out of the corner).
pub const ROLL_GAIN: f64 = 0.008;
/// Natural frequency of the lap's heave (quarter-car body) model (rad/s).
pub const HEAVE_OMEGA_N: f64 = 2.0 * PI * 1.3;
/// Damping ratio of the lap's heave model.
pub const HEAVE_ZETA: f64 = 0.35;

/// One entry of a [`LapSpec`]'s acceleration profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AccelSegment {
    /// A raised-cosine transition from the current level to `level` (m/s²) over `duration` (s)
    /// from `start` (s); the level holds until the next entry.
    Ramp {
        /// Start time (s).
        start: f64,
        /// Duration of the transition (s, > 0).
        duration: f64,
        /// The level reached (m/s²).
        level: f64,
    },
    /// A stop in the middle of the drive: the current (braking, `< 0`) level holds until, released
    /// to 0 over `release` (s), it brings the car exactly to rest (the instant is computed, as
    /// for the final stop). The next entry starts at the earliest when the car is at rest.
    Stop {
        /// Duration of the release (s, > 0).
        release: f64,
    },
}

/// A corner of a [`LapSpec`]: a raised-cosine ramp of the curvature from 0 to `curvature` over
/// `ramp`, the hold at constant radius for `hold`, the same ramp back to 0. With `hold = 0`
/// it is one cosine bell of curvature (a slalom gate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// Start time (s).
    pub start: f64,
    /// Duration of each ramp (s, > 0).
    pub ramp: f64,
    /// Duration at constant curvature (s, ≥ 0).
    pub hold: f64,
    /// Curvature `1/R` (1/m), positive turning right.
    pub curvature: f64,
}

/// A lane change of a [`LapSpec`]: one period of `κ = c sin(2π s/period)` (a lane to the right
/// for `c > 0`, to the left for `c < 0`: lateral offset `v² |c| period²/(2π)`, the heading back
/// to where it was) and, for a double lane change, after `pause` one period of
/// `κ = −c sin(2π s/period)` (back to the first lane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneChange {
    /// Start time (s).
    pub start: f64,
    /// Duration of each lane change (s, > 0).
    pub period: f64,
    /// The curvature amplitude `c` (1/m), positive to the right first.
    pub curvature: f64,
    /// `Some(pause)` (s, ≥ 0): a double lane change, back after `pause` in the other lane;
    /// `None`: a single lane change.
    pub pause: Option<f64>,
}

impl LaneChange {
    /// When the (double) lane change is over (s).
    pub fn end(&self) -> f64 {
        match self.pause {
            Some(p) => self.start + self.period + p + self.period,
            None => self.start + self.period,
        }
    }
}

/// A road bump of a [`LapSpec`] under the front axle: a half-sine height profile
/// `h = height sin(π s/duration)`, met by the rear axle [`LAP_WHEELBASE`]` / v(start)` later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    /// Time the front axle meets it (s).
    pub start: f64,
    /// Duration under one axle (s, > 0).
    pub duration: f64,
    /// Height (m): positive a bump, negative a pothole or a dip.
    pub height: f64,
}

/// Whether a drive of [`LapSpec::library`] is for tuning or for validation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Split {
    /// Used by tuning.
    Train,
    /// Never used by tuning; results are reported on it.
    Validation,
}

impl Split {
    /// `"train"` or `"validation"` (the directory under `data/drives6/`).
    pub fn as_str(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Validation => "validation",
        }
    }
}

/// A drive of the lap's vehicle model (module docs): the tables of its inputs. The model
/// (suspension, heave, wheelbase, integration) is the same for every spec;
/// [`MotionScenario::from_lap_spec`] validates and samples it.
#[derive(Clone, Debug, PartialEq)]
pub struct LapSpec {
    /// Name of the drive (the scenario's name and the CSV file's stem).
    pub name: String,
    /// One line on what the drive contains.
    pub description: String,
    /// Duration (s, > 0); samples at `k·dt` for `k = 0..=round(duration/dt)`.
    pub duration: f64,
    /// The acceleration profile from 0 m/s² at rest, in time order; the last entry must be a
    /// [`AccelSegment::Ramp`] to a braking (`< 0`) level: the final stop.
    pub accel: Vec<AccelSegment>,
    /// Duration of the release of the final stop (s, > 0), at the instant that brings the car
    /// exactly to rest.
    pub stop_release: f64,
    /// The corners, in time order, not overlapping.
    pub corners: Vec<Corner>,
    /// The lane changes, in time order, not overlapping.
    pub lane_changes: Vec<LaneChange>,
    /// The road bumps, in time order.
    pub bumps: Vec<Bump>,
}

impl LapSpec {
    /// The built-in lap, [`MotionScenario::builtin_lap`]: the `pub const` tables of this module
    /// ([`LAP_ACCEL_SEGMENTS`], [`LAP_STOP_RELEASE`], [`LAP_CORNERS`], [`LAP_LANE_CHANGE`],
    /// [`LAP_BUMPS`], [`LAP_DURATION`]), named `"builtin-lap"`.
    pub fn builtin() -> Self {
        let (lc_start, lc_period, lc_pause, lc_amp) = LAP_LANE_CHANGE;
        Self {
            name: "builtin-lap".into(),
            description: "launch, four corners (two right, two left), braking into a corner, a \
                          double lane change, road bumps and a pothole, a stop"
                .into(),
            duration: LAP_DURATION,
            accel: LAP_ACCEL_SEGMENTS
                .iter()
                .map(|&(start, duration, level)| AccelSegment::Ramp {
                    start,
                    duration,
                    level,
                })
                .collect(),
            stop_release: LAP_STOP_RELEASE,
            corners: LAP_CORNERS
                .iter()
                .map(|&(start, ramp, hold, curvature)| Corner {
                    start,
                    ramp,
                    hold,
                    curvature,
                })
                .collect(),
            // To the left first: κ = −κ_lc sin, then +κ_lc sin.
            lane_changes: vec![LaneChange {
                start: lc_start,
                period: lc_period,
                curvature: -lc_amp,
                pause: Some(lc_pause),
            }],
            bumps: LAP_BUMPS
                .iter()
                .map(|&(start, duration, height)| Bump {
                    start,
                    duration,
                    height,
                })
                .collect(),
        }
    }
}

/// The inputs of the lap's vehicle model as functions of time (module docs): acceleration,
/// speed, curvature and road height, of the built-in lap ([`LapProfile::new`]) or of any
/// [`LapSpec`] ([`LapProfile::from_spec`]).
#[derive(Clone, Debug, PartialEq)]
pub struct LapProfile {
    /// The acceleration transitions, the stop releases included: `(start, duration, level)`.
    segs: Vec<(f64, f64, f64)>,
    /// The bumps with the rear axle's delay: `(time, duration, height, delay)`.
    bumps: Vec<(f64, f64, f64, f64)>,
    /// The corners.
    corners: Vec<Corner>,
    /// The lane changes.
    lane_changes: Vec<LaneChange>,
    /// Duration (s).
    duration: f64,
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

/// Slack allowed between consecutive times (s): `5.0 + 0.3` is `5.3` to within rounding.
const TIME_SLACK: f64 = 1e-9;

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
        let name = &spec.name;
        let bad = |what: String| CueingError::InvalidScenario {
            reason: format!("lap spec {name:?}: {what}"),
        };
        let finite = |what: &str, v: f64| -> Result<(), CueingError> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(bad(format!("{what} = {v} is not finite")))
            }
        };
        let positive = |what: &str, v: f64| -> Result<(), CueingError> {
            finite(what, v)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(bad(format!("{what} = {v} must be > 0")))
            }
        };
        let non_negative = |what: &str, v: f64| -> Result<(), CueingError> {
            finite(what, v)?;
            if v >= 0.0 {
                Ok(())
            } else {
                Err(bad(format!("{what} = {v} must be ≥ 0")))
            }
        };
        if name.trim().is_empty() {
            return Err(bad("the name is empty".into()));
        }
        positive("duration", spec.duration)?;
        positive("stop_release", spec.stop_release)?;
        let dur = spec.duration;
        let within = |what: &str, end: f64| -> Result<(), CueingError> {
            if end <= dur + TIME_SLACK {
                Ok(())
            } else {
                Err(bad(format!(
                    "{what} ends at {end} s, after the duration {dur} s"
                )))
            }
        };

        // The acceleration profile, the stops resolved. The speed at the end of each
        // transition, exactly: a transition from a0 to a1 over T adds T (a0 + a1)/2, a hold at
        // a adds a·duration.
        let Some(&AccelSegment::Ramp { level: last, .. }) = spec.accel.last() else {
            return Err(bad(
                "the acceleration profile must end with a ramp to a braking level (the final \
                 stop)"
                    .into(),
            ));
        };
        if last >= 0.0 {
            return Err(bad(format!(
                "the last acceleration level is {last} m/s²: the final stop needs a braking \
                 level < 0"
            )));
        }
        let mut segs: Vec<(f64, f64, f64)> = Vec::with_capacity(spec.accel.len() + 1);
        let (mut v, mut level, mut t) = (0.0, 0.0, 0.0);
        let stop = |i: &dyn std::fmt::Display,
                    v: f64,
                    level: f64,
                    t: f64,
                    release: f64|
         -> Result<f64, CueingError> {
            if level >= 0.0 {
                return Err(bad(format!(
                    "{i}: a stop needs a braking level < 0, the level is {level} m/s²"
                )));
            }
            // Hold at `level` (< 0) for h, then release to 0: v + level·h + level·R/2 = 0.
            let hold = -(v + level * 0.5 * release) / level;
            if hold < -TIME_SLACK {
                return Err(bad(format!(
                    "{i}: the speed would become negative ({v} m/s at {t} s is too slow to \
                     release the brake over {release} s): the car would reverse"
                )));
            }
            Ok(t + hold)
        };
        for (i, seg) in spec.accel.iter().enumerate() {
            let (t0, d, a1) = match *seg {
                AccelSegment::Ramp {
                    start,
                    duration,
                    level,
                } => {
                    non_negative(&format!("accel[{i}].start"), start)?;
                    positive(&format!("accel[{i}].duration"), duration)?;
                    finite(&format!("accel[{i}].level"), level)?;
                    (start, duration, level)
                }
                AccelSegment::Stop { release } => {
                    positive(&format!("accel[{i}].release"), release)?;
                    let t0 = stop(&format_args!("accel[{i}] (stop)"), v, level, t, release)?;
                    (t0, release, 0.0)
                }
            };
            if t0 < t - TIME_SLACK {
                return Err(bad(format!(
                    "accel[{i}] starts at {t0} s, before the previous transition ends at {t} s \
                     (times must increase)"
                )));
            }
            segs.push((t0, d, a1));
            v += level * (t0 - t) + d * 0.5 * (level + a1);
            level = a1;
            t = t0 + d;
        }
        let t0 = stop(&"the final stop", v, level, t, spec.stop_release)?;
        segs.push((t0, spec.stop_release, 0.0));
        within("the final stop", t0 + spec.stop_release)?;

        for (i, c) in spec.corners.iter().enumerate() {
            non_negative(&format!("corners[{i}].start"), c.start)?;
            positive(&format!("corners[{i}].ramp"), c.ramp)?;
            non_negative(&format!("corners[{i}].hold"), c.hold)?;
            finite(&format!("corners[{i}].curvature"), c.curvature)?;
            if c.curvature.abs() > 0.2 {
                return Err(bad(format!(
                    "corners[{i}].curvature = {} 1/m: a radius under 5 m",
                    c.curvature
                )));
            }
            if i > 0 {
                let p = &spec.corners[i - 1];
                let end = p.start + 2.0 * p.ramp + p.hold;
                if c.start < end - TIME_SLACK {
                    return Err(bad(format!(
                        "corners[{i}] starts at {} s, before corners[{}] ends at {end} s \
                         (times must increase)",
                        c.start,
                        i - 1
                    )));
                }
            }
            within(&format!("corners[{i}]"), c.start + 2.0 * c.ramp + c.hold)?;
        }
        for (i, l) in spec.lane_changes.iter().enumerate() {
            non_negative(&format!("lane_changes[{i}].start"), l.start)?;
            positive(&format!("lane_changes[{i}].period"), l.period)?;
            finite(&format!("lane_changes[{i}].curvature"), l.curvature)?;
            if l.curvature.abs() > 0.2 {
                return Err(bad(format!(
                    "lane_changes[{i}].curvature = {} 1/m: a radius under 5 m",
                    l.curvature
                )));
            }
            if let Some(p) = l.pause {
                non_negative(&format!("lane_changes[{i}].pause"), p)?;
            }
            if i > 0 {
                let end = spec.lane_changes[i - 1].end();
                if l.start < end - TIME_SLACK {
                    return Err(bad(format!(
                        "lane_changes[{i}] starts at {} s, before lane_changes[{}] ends at \
                         {end} s (times must increase)",
                        l.start,
                        i - 1
                    )));
                }
            }
            within(&format!("lane_changes[{i}]"), l.end())?;
        }
        for (i, b) in spec.bumps.iter().enumerate() {
            non_negative(&format!("bumps[{i}].start"), b.start)?;
            positive(&format!("bumps[{i}].duration"), b.duration)?;
            finite(&format!("bumps[{i}].height"), b.height)?;
            if b.height.abs() > 1.0 {
                return Err(bad(format!(
                    "bumps[{i}].height = {} m: more than 1 m",
                    b.height
                )));
            }
            if i > 0 && b.start <= spec.bumps[i - 1].start {
                return Err(bad(format!(
                    "bumps[{i}] at {} s is not after bumps[{}] at {} s (times must increase)",
                    b.start,
                    i - 1,
                    spec.bumps[i - 1].start
                )));
            }
        }

        let mut p = Self {
            segs,
            bumps: Vec::new(),
            corners: spec.corners.clone(),
            lane_changes: spec.lane_changes.clone(),
            duration: dur,
        };
        // The speed never negative: its minima are where a_x turns from < 0 to ≥ 0 — at the
        // ends of transitions or where a transition crosses 0 — or at the ends of the drive.
        let mut candidates = vec![0.0, dur];
        let mut a0 = 0.0;
        for &(t0, d, a1) in &p.segs {
            candidates.extend([t0, t0 + d]);
            if a0 < 0.0 && a1 > 0.0 {
                let r: f64 = -a0 / (a1 - a0);
                candidates.push(t0 + d * (1.0 - 2.0 * r).acos() / PI);
            }
            a0 = a1;
        }
        let vmax = candidates
            .iter()
            .map(|&t| p.raw_speed(t).abs())
            .fold(0.0, f64::max);
        for &t in &candidates {
            let v = p.raw_speed(t);
            if v < -1e-9 * (1.0 + vmax) {
                return Err(bad(format!(
                    "the speed would become negative ({v} m/s at {t} s): the car would reverse"
                )));
            }
        }
        let mut bumps = Vec::with_capacity(spec.bumps.len());
        for (i, b) in spec.bumps.iter().enumerate() {
            let v = p.speed(b.start);
            if v < 1.0 {
                return Err(bad(format!(
                    "bumps[{i}] at {} s is met at {v} m/s: the car must move (≥ 1 m/s)",
                    b.start
                )));
            }
            bumps.push((b.start, b.duration, b.height, LAP_WHEELBASE / v.max(1.0)));
            within(
                &format!("bumps[{i}] (rear axle)"),
                b.start + b.duration + LAP_WHEELBASE / v,
            )?;
        }
        p.bumps = bumps;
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
    fn raw_speed(&self, t: f64) -> f64 {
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
        let half_sine = |s: f64, dur: f64, h: f64| -> (f64, f64) {
            if (0.0..dur).contains(&s) {
                let x = PI * s / dur;
                (h * x.sin(), h * PI / dur * x.cos())
            } else {
                (0.0, 0.0)
            }
        };
        let mut out = (0.0, 0.0, 0.0, 0.0);
        for &(t0, dur, h, delay) in &self.bumps {
            let (hf, df) = half_sine(t - t0, dur, h);
            let (hr, dr) = half_sine(t - t0 - delay, dur, h);
            out.0 += hf;
            out.1 += hr;
            out.2 += df;
            out.3 += dr;
        }
        out
    }

    /// The model's state derivative at `t`: state `[θ, θ̇, φ, φ̇, y, ẏ, ψ]`.
    fn deriv(&self, t: f64, x: &[f64; 7]) -> [f64; 7] {
        let (a, v, k) = (self.accel(t), self.speed(t), self.curvature(t));
        let w_yaw = v * k;
        let a_y = v * w_yaw;
        let (hf, hr, df, dr) = self.road(t);
        let (wt, zt) = (PITCH_OMEGA_N, PITCH_ZETA);
        let (wr, zr) = (ROLL_OMEGA_N, ROLL_ZETA);
        let (wz, zz) = (HEAVE_OMEGA_N, HEAVE_ZETA);
        let th_road = (hf - hr) / LAP_WHEELBASE;
        let (hm, dm) = (0.5 * (hf + hr), 0.5 * (df + dr));
        [
            x[1],
            wt * wt * (PITCH_GAIN * a + th_road - x[0]) - 2.0 * zt * wt * x[1],
            x[3],
            wr * wr * (-ROLL_GAIN * a_y - x[2]) - 2.0 * zr * wr * x[3],
            x[5],
            wz * wz * (hm - x[4]) + 2.0 * zz * wz * (dm - x[5]),
            w_yaw,
        ]
    }
}

impl MotionScenario {
    /// The built-in 85 s 6-DoF lap sampled at `dt` (`0 < dt ≤ 0.1`), named `"builtin-lap"`;
    /// see [`crate::lap`] for how it is made. Samples at `t_k = k·dt` for
    /// `k = 0..=round(85/dt)`, all three attitude angles recorded. The same as
    /// [`MotionScenario::from_lap_spec`]`(&`[`LapSpec::builtin`]`(), dt)`.
    pub fn builtin_lap(dt: f64) -> Result<MotionScenario, CueingError> {
        Self::from_lap_spec(&LapSpec::builtin(), dt)
    }

    /// The drive `spec` of the lap's vehicle model (module docs) sampled at `dt`
    /// (`0 < dt ≤ 0.1`), named `spec.name`: samples at `t_k = k·dt` for
    /// `k = 0..=round(spec.duration/dt)`, all three attitude angles recorded. The spec is
    /// validated first ([`LapProfile::from_spec`]); errors are
    /// [`CueingError::InvalidScenario`].
    pub fn from_lap_spec(spec: &LapSpec, dt: f64) -> Result<MotionScenario, CueingError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(CueingError::InvalidScenario {
                reason: format!("lap {:?} needs 0 < dt ≤ 0.1, got {dt}", spec.name),
            });
        }
        let p = LapProfile::from_spec(spec)?;
        let steps = (spec.duration / dt).round();
        if steps >= MAX_SAMPLES as f64 {
            return Err(CueingError::InvalidScenario {
                reason: format!(
                    "lap {:?}: {} s at dt = {dt} s is more than {MAX_SAMPLES} samples",
                    spec.name, spec.duration
                ),
            });
        }
        let n = steps as usize + 1;
        let sub = 10usize;
        let h = dt / sub as f64;
        let col = || Vec::with_capacity(n);
        let (mut a, mut w, mut att) = (
            [col(), col(), col()],
            [col(), col(), col()],
            [col(), col(), col()],
        );
        let mut x = [0.0f64; 7];
        let add = |x: &[f64; 7], k: &[f64; 7], c: f64| -> [f64; 7] {
            std::array::from_fn(|i| x[i] + c * k[i])
        };
        for i in 0..n {
            let t = i as f64 * dt;
            let (v, k) = (p.speed(t), p.curvature(t));
            let w_yaw = v * k;
            let d = p.deriv(t, &x);
            a[0].push(p.accel(t));
            a[1].push(v * w_yaw);
            a[2].push(-d[5]);
            w[0].push(x[3]);
            w[1].push(x[1]);
            w[2].push(w_yaw);
            att[0].push(x[2]);
            att[1].push(x[0]);
            att[2].push(x[6]);
            for j in 0..sub {
                let ts = t + j as f64 * h;
                let k1 = p.deriv(ts, &x);
                let k2 = p.deriv(ts + 0.5 * h, &add(&x, &k1, 0.5 * h));
                let k3 = p.deriv(ts + 0.5 * h, &add(&x, &k2, 0.5 * h));
                let k4 = p.deriv(ts + h, &add(&x, &k3, h));
                x = std::array::from_fn(|m| {
                    x[m] + h / 6.0 * (k1[m] + 2.0 * k2[m] + 2.0 * k3[m] + k4[m])
                });
            }
        }
        let [phi, theta, psi] = att;
        MotionScenario::from_columns(
            spec.name.as_str(),
            dt,
            0.0,
            a,
            w,
            [Some(phi), Some(theta), Some(psi)],
        )
    }
}
