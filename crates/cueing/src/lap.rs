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
use crate::scenario::{PITCH_GAIN, PITCH_OMEGA_N, PITCH_ZETA};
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

/// The inputs of the lap's vehicle model as functions of time (module docs): acceleration,
/// speed, curvature and road height.
#[derive(Clone, Debug, PartialEq)]
pub struct LapProfile {
    /// The acceleration transitions, the final release included.
    segs: Vec<(f64, f64, f64)>,
    /// The bumps with the rear axle's delay: `(time, duration, height, delay)`.
    bumps: Vec<(f64, f64, f64, f64)>,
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
    /// The lap's profile ([`LAP_ACCEL_SEGMENTS`] with the computed stop release, the bumps).
    pub fn new() -> Self {
        let mut segs: Vec<(f64, f64, f64)> = LAP_ACCEL_SEGMENTS.to_vec();
        // The speed at the end of the last listed transition, exactly: a transition from a0 to
        // a1 over T adds T (a0 + a1)/2, a hold at a adds a·duration.
        let (mut v, mut level, mut t) = (0.0, 0.0, 0.0);
        for &(t0, dur, a1) in &segs {
            v += level * (t0 - t) + dur * 0.5 * (level + a1);
            level = a1;
            t = t0 + dur;
        }
        // Hold at `level` (< 0) for h, then release to 0: v + level·h + level·R/2 = 0.
        let hold = -(v + level * 0.5 * LAP_STOP_RELEASE) / level;
        segs.push((t + hold, LAP_STOP_RELEASE, 0.0));
        let mut p = Self {
            segs,
            bumps: Vec::new(),
        };
        p.bumps = LAP_BUMPS
            .iter()
            .map(|&(t0, dur, h)| (t0, dur, h, LAP_WHEELBASE / p.speed(t0).max(1.0)))
            .collect();
        p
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
    /// clamped to 0).
    pub fn speed(&self, t: f64) -> f64 {
        let (mut v, mut level, mut tp) = (0.0, 0.0, 0.0);
        for &(t0, dur, a1) in &self.segs {
            if t < t0 {
                return (v + level * (t - tp)).max(0.0);
            }
            v += level * (t0 - tp);
            if t < t0 + dur {
                let tau = t - t0;
                let ramp = tau - dur / PI * (PI * tau / dur).sin();
                return (v + level * tau + 0.5 * (a1 - level) * ramp).max(0.0);
            }
            v += dur * 0.5 * (level + a1);
            level = a1;
            tp = t0 + dur;
        }
        (v + level * (t - tp)).max(0.0)
    }

    /// Path curvature `κ(t)` (1/m, positive turning right): the corners and the lane change.
    pub fn curvature(&self, t: f64) -> f64 {
        let mut k = 0.0;
        for &(t0, ramp, hold, kc) in &LAP_CORNERS {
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
        let (t0, period, pause, amp) = LAP_LANE_CHANGE;
        let s = t - t0;
        if (0.0..period).contains(&s) {
            k -= amp * (2.0 * PI * s / period).sin();
        }
        let s = t - t0 - period - pause;
        if (0.0..period).contains(&s) {
            k += amp * (2.0 * PI * s / period).sin();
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
    /// `k = 0..=round(85/dt)`, all three attitude angles recorded.
    pub fn builtin_lap(dt: f64) -> Result<MotionScenario, CueingError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(CueingError::InvalidScenario {
                reason: format!("built-in lap needs 0 < dt ≤ 0.1, got {dt}"),
            });
        }
        let p = LapProfile::new();
        let n = (LAP_DURATION / dt).round() as usize + 1;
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
            "builtin-lap",
            dt,
            0.0,
            a,
            w,
            [Some(phi), Some(theta), Some(psi)],
        )
    }
}
