//! The built-in 6-DoF drive, [`Recording::builtin_lap`]: an 85 s lap of a road
//! car with a launch from standstill, four corners (two right, two left), braking into a
//! corner, a double lane change, road bumps and a pothole, and a stop; and the other drives of
//! its vehicle model, [`LapSpec`] and the drive library [`LapSpec::library`] (below).
//!
//! Body axes (docs/model.md §8): `x` forward, `y` right, `z` down; roll `φ` positive right side
//! down, pitch `θ` positive nose up, yaw `ψ` positive nose right; accelerations without gravity.
//! Everything is deterministic and made from a simple vehicle model whose numbers are the
//! `pub const`s of this module ([`LapProfile`] evaluates its inputs):
//!
//! 1. **Speed.** The longitudinal acceleration `a_x(t)` is a piecewise profile of constant levels
//!    joined by raised-cosine transitions `a(t) = a₀ + (a₁ − a₀)(1 − cos(π s))/2`,
//!    `s = (t − t₀)/T` (as [`Recording::builtin`]), the transitions [`LAP_ACCEL_SEGMENTS`]:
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
//! use mca_cueing::{Channel, Recording};
//! let lap = Recording::builtin_lap(0.01)?;
//! assert_eq!((lap.name(), lap.len()), ("builtin-lap", 8501));
//! let lateral = lap.channel(Channel::Lateral)?;
//! assert!(lateral.a().iter().any(|&a| a > 5.0) && lateral.a().iter().any(|&a| a < -5.0));
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```
//!
//! # Other drives: [`LapSpec`]
//!
//! The tables above are [`LapSpec::builtin`]; any [`LapSpec`] — its own acceleration entries
//! ([`AccelSegment::Ramp`] and mid-drive stops [`AccelSegment::Stop`], released at the instant
//! the car reaches rest, as the final stop), [`Corner`]s, single or double [`LaneChange`]s,
//! [`Bump`]s (half-sine as the lap's, or a smooth [`BumpShape::Cosine`] crest or dip), a
//! duration and the final stop's release — goes through the same model with
//! [`Recording::from_lap_spec`]. The spec is validated ([`LapProfile::from_spec`]):
//! finite values, times in order, durations > 0, everything over by the duration, the speed
//! never negative (an error, never clamped), no bump met below 1 m/s;
//! [`Recording::builtin_lap`] is `from_lap_spec(&LapSpec::builtin(), dt)`, unchanged bit
//! for bit.
//!
//! # The drive library ([`LapSpec::library`], `data/drives6/`)
//!
//! Six more drives of the same model for tuning and validating the cueing per channel; the
//! tuning drives never share a drive (or a manoeuvre's numbers) with the validation ones. The
//! files `data/drives6/<split>/<name>.csv` are these drives at `dt = 0.01`
//! (`cargo run --release --example make_drives6`). Every drive starts and ends at rest; speeds
//! change by raised-cosine ramps to a level, a hold and a ramp back to 0 ("to `v` at `a`");
//! corners are given by radius (positive right) and heading change at constant speed.
//!
//! **Training** ([`Split::Train`]):
//!
//! - **`slalom`** (34 s): launch at 2 s to 15 m/s at 2.5 m/s² (ramps 0.8 s); from 10.8 s a
//!   slalom through 11 cones 18 m apart — one cosine bell of curvature per cone (1.2 s each),
//!   alternating, peak curvature 0.028 1/m (R 35.7 m, `|a_y|` 6.3 m/s²), the first and last at
//!   half amplitude so that the heading swings symmetrically (±0.13 rad) and ends at 0: the
//!   car weaves ±0.97 m about the cone line; the stop at −5 m/s² from 26 s.
//! - **`city`** (79 s, 6–9 m/s): launch to 9 m/s at 2 m/s²; slow to 7 m/s, a 90° right corner
//!   R 15 m (`a_y` 3.3 m/s²); to 9 m/s; slow to 6 m/s over a 7 cm speed hump 3.7 m long
//!   (0.62 s); to 8 m/s; a stop at a junction (−3 m/s²), 3 s waiting; launch to 8 m/s at
//!   2.2 m/s², a 90° left corner R 20 m (3.2 m/s²); a 4 cm pothole (0.125 s); slow to 6 m/s, a
//!   90° right corner R 12 m (3.0 m/s²); to 9 m/s; slow to 7 m/s over a 10 cm hump 4 m long
//!   (0.57 s); a stop (−3.5 m/s²), 2.5 s; launch to 9 m/s at 2.5 m/s², a 60° left corner
//!   R 25 m (3.2 m/s²); the stop at −3.5 m/s².
//! - **`highway`** (90 s, 28–33 m/s): merge to 28 m/s at 2.5 m/s² (ramps 1 s); a right curve
//!   R 600 m (ramps 3 s, 6 s held, 1.3 m/s²); a single lane change 3.5 m to the left over 4 s
//!   (1.4 m/s²); to 33 m/s at 1.2 m/s², two expansion joints (8 mm, 1.6 m, 1 s apart); a left
//!   curve R 900 m (3 s, 7 s, 1.2 m/s²); a single lane change 3.5 m to the right over 4.5 s
//!   (1.1 m/s²); to 30 m/s at −1 m/s², a right curve R 400 m (3 s, 5 s, 2.25 m/s²) with two
//!   joints (1 cm, 1.5 m, 1.5 s apart); the stop at −3 m/s² (ramps 1 s and 0.8 s).
//! - **`country`** (77 s, 15–22 m/s): launch to 20 m/s at 2.5 m/s²; alternating corners —
//!   right R 120 m (ramps 1.5 s, 2.5 s held, 3.3 m/s²), left R 180 m (1.5 s, 2 s, 2.2 m/s²);
//!   to 22 m/s at 1 m/s², a 40 cm crest 55 m long (cosine, 2.5 s); **braking** to 15 m/s at
//!   −4 m/s², right R 70 m (1.2 s, 2 s, 3.2 m/s²); to 20 m/s at 2 m/s², a 30 cm dip 40 m long
//!   (2 s); left R 100 m (1.5 s, 2 s, 4.0 m/s²); **braking** to 16 m/s at −4.5 m/s², right
//!   R 80 m (1.2 s, 2.5 s, 3.2 m/s²); to 21 m/s at 2 m/s², left R 150 m (1.5 s, 3 s,
//!   2.9 m/s²); the stop at −3.5 m/s².
//!
//! **Validation** ([`Split::Validation`], besides the built-in lap):
//!
//! - **`mountain`** (78 s): four 180° hairpins, each after **hard braking** (ramps 0.5 s) and
//!   left **accelerating** at 3 m/s² (from 0.5 s before the corner's end): launch to 18 m/s at
//!   3 m/s² (a 4 cm bump on the climb at 5 s); braking to 7 m/s at −7 m/s² (a 4 cm bump under
//!   the brakes), right hairpin R 15 m (ramps 1 s, 3.3 m/s²); to 17 m/s; braking to 9 m/s at
//!   −6.5 m/s², left hairpin R 25 m (1.2 s, 3.2 m/s²); to 18 m/s (a 5 cm bump on the climb);
//!   braking to 8 m/s at −7 m/s², right hairpin R 20 m (1 s, 3.2 m/s²); to 16 m/s; braking to
//!   10 m/s at −6 m/s² (a 4 cm pothole under the brakes), left hairpin R 30 m (1.2 s,
//!   3.3 m/s²); to 15 m/s; the stop at −5 m/s².
//! - **`double_lane_change`** (55 s): an ISO 3888-style double lane change, 3.5 m to the left
//!   and back, at 20 m/s (launch at 3 m/s²; lane changes of 1.8 s = 36 m, 1.25 s = 25 m in
//!   the other lane; `|a_y|` 6.8 m/s²), a stop at −5 m/s², 3 s at rest, the same at 25 m/s
//!   (2 s = 50 m, 1 s = 25 m; 5.5 m/s²), the stop at −5 m/s². (ISO 3888-1's first section is
//!   30 m; at 20 m/s that would be 9.8 m/s², beyond a road car's 8.)
//!
//! All seven drives keep `|a_x|`, `|a_y|` ≤ 8 m/s², `√(a_x² + a_y²)` ≤ 9 m/s², `|a_z|` ≤ 5 m/s²
//! (`tests/cueing/drives6.rs`).

#[cfg(doc)]
use crate::channel_drive::ChannelDrive;
use crate::error::CueingError;
use crate::recording::Recording;
use crate::recording::{MAX_SAMPLES, PITCH_GAIN, PITCH_OMEGA_N, PITCH_ZETA};
use std::f64::consts::PI;

/// Duration of the lap (s).
pub const LAP_DURATION: f64 = 85.0;

/// Samples of the built-in lap at `dt` (known before it is built).
pub fn lap_len(dt: f64) -> usize {
    ((LAP_DURATION / dt).round() as usize).saturating_add(1)
}

/// The samples of the built-in lap at `dt`, refused ([`CueingError::LapSamples`]) above
/// `max_samples` (`--max-samples`) before the lap is built.
pub fn check_lap_samples(dt: f64, max_samples: usize) -> Result<usize, CueingError> {
    let samples = lap_len(dt);
    if samples > max_samples {
        return Err(CueingError::LapSamples {
            duration: LAP_DURATION,
            dt,
            samples,
            max_samples,
        });
    }
    Ok(samples)
}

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

/// The height profile of a [`Bump`] over `s` in `[0, duration)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BumpShape {
    /// `h = height sin(π s/duration)`: a sharp edge (the road's slope jumps at both ends), a
    /// bump, a speed hump, a pothole, a joint.
    HalfSine,
    /// `h = height (1 − cos(2π s/duration))/2`: smooth everywhere, a crest or a dip.
    Cosine,
}

/// A road bump of a [`LapSpec`] under the front axle, a height profile ([`BumpShape`]) met by
/// the rear axle [`LAP_WHEELBASE`]` / v(start)` later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    /// Time the front axle meets it (s).
    pub start: f64,
    /// Duration under one axle (s, > 0).
    pub duration: f64,
    /// Height (m): positive a bump, negative a pothole or a dip.
    pub height: f64,
    /// The profile.
    pub shape: BumpShape,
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
/// [`Recording::from_lap_spec`] validates and samples it.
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
    /// The built-in lap, [`Recording::builtin_lap`]: the `pub const` tables of this module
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
                    shape: BumpShape::HalfSine,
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
    /// The bumps with the rear axle's delay: `(time, duration, height, delay, shape)`.
    bumps: Vec<(f64, f64, f64, f64, BumpShape)>,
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

/// The checks of [`LapProfile::from_spec`] on one spec: its name (for the messages) and its
/// duration (everything must be over by then).
struct SpecCheck<'a> {
    name: &'a str,
    duration: f64,
}

impl SpecCheck<'_> {
    /// The error naming the spec and `what` is wrong.
    fn bad(&self, what: String) -> CueingError {
        CueingError::InvalidScenario {
            reason: format!("lap spec {:?}: {what}", self.name),
        }
    }

    fn finite(&self, what: &str, v: f64) -> Result<(), CueingError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.bad(format!("{what} = {v} is not finite")))
        }
    }

    fn positive(&self, what: &str, v: f64) -> Result<(), CueingError> {
        self.finite(what, v)?;
        if v > 0.0 {
            Ok(())
        } else {
            Err(self.bad(format!("{what} = {v} must be > 0")))
        }
    }

    fn non_negative(&self, what: &str, v: f64) -> Result<(), CueingError> {
        self.finite(what, v)?;
        if v >= 0.0 {
            Ok(())
        } else {
            Err(self.bad(format!("{what} = {v} must be ≥ 0")))
        }
    }

    /// `what`, ending at `end`, is over by the duration.
    fn within(&self, what: &str, end: f64) -> Result<(), CueingError> {
        let dur = self.duration;
        if end <= dur + TIME_SLACK {
            Ok(())
        } else {
            Err(self.bad(format!(
                "{what} ends at {end} s, after the duration {dur} s"
            )))
        }
    }

    /// `earlier` (ending at `end`) and `later` (starting at `start`) do not overlap.
    fn in_order(
        &self,
        later: &str,
        start: f64,
        earlier: &str,
        end: f64,
    ) -> Result<(), CueingError> {
        if start < end - TIME_SLACK {
            return Err(self.bad(format!(
                "{later} starts at {start} s, before {earlier} ends at {end} s (times must \
                 increase)"
            )));
        }
        Ok(())
    }

    /// The start of a stop at speed `v` and braking `level` after `t`: hold at `level` (< 0) for
    /// `h`, then release to 0 over `release`, so that `v + level·h + level·release/2 = 0`.
    fn stop(
        &self,
        i: &dyn std::fmt::Display,
        v: f64,
        level: f64,
        t: f64,
        release: f64,
    ) -> Result<f64, CueingError> {
        if level >= 0.0 {
            return Err(self.bad(format!(
                "{i}: a stop needs a braking level < 0, the level is {level} m/s²"
            )));
        }
        let hold = -(v + level * 0.5 * release) / level;
        if hold < -TIME_SLACK {
            return Err(self.bad(format!(
                "{i}: the speed would become negative ({v} m/s at {t} s is too slow to \
                 release the brake over {release} s): the car would reverse"
            )));
        }
        Ok(t + hold)
    }

    /// The acceleration profile, the stops resolved: `(start, duration, level)` per transition,
    /// the final stop's release last. The speed at the end of each transition, exactly: a
    /// transition from a0 to a1 over T adds T (a0 + a1)/2, a hold at a adds a·duration.
    fn accel_segments(&self, spec: &LapSpec) -> Result<Vec<(f64, f64, f64)>, CueingError> {
        let Some(&AccelSegment::Ramp { level: last, .. }) = spec.accel.last() else {
            return Err(self.bad(
                "the acceleration profile must end with a ramp to a braking level (the final \
                 stop)"
                    .into(),
            ));
        };
        if last >= 0.0 {
            return Err(self.bad(format!(
                "the last acceleration level is {last} m/s²: the final stop needs a braking \
                 level < 0"
            )));
        }
        let mut segs: Vec<(f64, f64, f64)> = Vec::with_capacity(spec.accel.len() + 1);
        let (mut v, mut level, mut t) = (0.0, 0.0, 0.0);
        for (i, seg) in spec.accel.iter().enumerate() {
            let (t0, d, a1) = match *seg {
                AccelSegment::Ramp {
                    start,
                    duration,
                    level,
                } => {
                    self.non_negative(&format!("accel[{i}].start"), start)?;
                    self.positive(&format!("accel[{i}].duration"), duration)?;
                    self.finite(&format!("accel[{i}].level"), level)?;
                    (start, duration, level)
                }
                AccelSegment::Stop { release } => {
                    self.positive(&format!("accel[{i}].release"), release)?;
                    let t0 = self.stop(&format_args!("accel[{i}] (stop)"), v, level, t, release)?;
                    (t0, release, 0.0)
                }
            };
            if t0 < t - TIME_SLACK {
                return Err(self.bad(format!(
                    "accel[{i}] starts at {t0} s, before the previous transition ends at {t} s \
                     (times must increase)"
                )));
            }
            segs.push((t0, d, a1));
            v += level * (t0 - t) + d * 0.5 * (level + a1);
            level = a1;
            t = t0 + d;
        }
        let t0 = self.stop(&"the final stop", v, level, t, spec.stop_release)?;
        segs.push((t0, spec.stop_release, 0.0));
        self.within("the final stop", t0 + spec.stop_release)?;
        Ok(segs)
    }

    /// A curvature of a corner or lane change: a radius of at least 5 m.
    fn curvature(&self, what: &str, curvature: f64) -> Result<(), CueingError> {
        self.finite(what, curvature)?;
        if curvature.abs() > 0.2 {
            return Err(self.bad(format!("{what} = {curvature} 1/m: a radius under 5 m")));
        }
        Ok(())
    }

    fn corners(&self, corners: &[Corner]) -> Result<(), CueingError> {
        for (i, c) in corners.iter().enumerate() {
            self.non_negative(&format!("corners[{i}].start"), c.start)?;
            self.positive(&format!("corners[{i}].ramp"), c.ramp)?;
            self.non_negative(&format!("corners[{i}].hold"), c.hold)?;
            self.curvature(&format!("corners[{i}].curvature"), c.curvature)?;
            if i > 0 {
                let p = &corners[i - 1];
                let end = p.start + 2.0 * p.ramp + p.hold;
                let earlier = format!("corners[{}]", i - 1);
                self.in_order(&format!("corners[{i}]"), c.start, &earlier, end)?;
            }
            self.within(&format!("corners[{i}]"), c.start + 2.0 * c.ramp + c.hold)?;
        }
        Ok(())
    }

    fn lane_changes(&self, lane_changes: &[LaneChange]) -> Result<(), CueingError> {
        for (i, l) in lane_changes.iter().enumerate() {
            self.non_negative(&format!("lane_changes[{i}].start"), l.start)?;
            self.positive(&format!("lane_changes[{i}].period"), l.period)?;
            self.curvature(&format!("lane_changes[{i}].curvature"), l.curvature)?;
            if let Some(p) = l.pause {
                self.non_negative(&format!("lane_changes[{i}].pause"), p)?;
            }
            if i > 0 {
                let end = lane_changes[i - 1].end();
                let earlier = format!("lane_changes[{}]", i - 1);
                self.in_order(&format!("lane_changes[{i}]"), l.start, &earlier, end)?;
            }
            self.within(&format!("lane_changes[{i}]"), l.end())?;
        }
        Ok(())
    }

    fn bumps(&self, bumps: &[Bump]) -> Result<(), CueingError> {
        for (i, b) in bumps.iter().enumerate() {
            self.non_negative(&format!("bumps[{i}].start"), b.start)?;
            self.positive(&format!("bumps[{i}].duration"), b.duration)?;
            self.finite(&format!("bumps[{i}].height"), b.height)?;
            if b.height.abs() > 1.0 {
                return Err(self.bad(format!("bumps[{i}].height = {} m: more than 1 m", b.height)));
            }
            if i > 0 && b.start <= bumps[i - 1].start {
                return Err(self.bad(format!(
                    "bumps[{i}] at {} s is not after bumps[{}] at {} s (times must increase)",
                    b.start,
                    i - 1,
                    bumps[i - 1].start
                )));
            }
        }
        Ok(())
    }

    /// The speed never negative: its minima are where a_x turns from < 0 to ≥ 0 — at the ends of
    /// transitions or where a transition crosses 0 — or at the ends of the drive.
    fn speed_never_negative(&self, p: &LapProfile) -> Result<(), CueingError> {
        let mut candidates = vec![0.0, p.duration];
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
                return Err(self.bad(format!(
                    "the speed would become negative ({v} m/s at {t} s): the car would reverse"
                )));
            }
        }
        Ok(())
    }

    /// The bumps with the rear axle's delay at the speed each is met (≥ 1 m/s), rear axle
    /// included over by the duration.
    #[allow(clippy::type_complexity)]
    fn placed_bumps(
        &self,
        p: &LapProfile,
        bumps: &[Bump],
    ) -> Result<Vec<(f64, f64, f64, f64, BumpShape)>, CueingError> {
        let mut out = Vec::with_capacity(bumps.len());
        for (i, b) in bumps.iter().enumerate() {
            let v = p.speed(b.start);
            if v < 1.0 {
                return Err(self.bad(format!(
                    "bumps[{i}] at {} s is met at {v} m/s: the car must move (≥ 1 m/s)",
                    b.start
                )));
            }
            out.push((
                b.start,
                b.duration,
                b.height,
                LAP_WHEELBASE / v.max(1.0),
                b.shape,
            ));
            self.within(
                &format!("bumps[{i}] (rear axle)"),
                b.start + b.duration + LAP_WHEELBASE / v,
            )?;
        }
        Ok(out)
    }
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

impl Recording {
    /// The built-in 85 s 6-DoF lap sampled at `dt` (`0 < dt ≤ 0.1`), named `"builtin-lap"`;
    /// see [`crate::recording::lap`] for how it is made. Samples at `t_k = k·dt` for
    /// `k = 0..=round(85/dt)`, all three attitude angles recorded. The same as
    /// [`Recording::from_lap_spec`]`(&`[`LapSpec::builtin`]`(), dt)`.
    pub fn builtin_lap(dt: f64) -> Result<Recording, CueingError> {
        Self::from_lap_spec(&LapSpec::builtin(), dt)
    }

    /// The drive `spec` of the lap's vehicle model (module docs) sampled at `dt`
    /// (`0 < dt ≤ 0.1`), named `spec.name`: samples at `t_k = k·dt` for
    /// `k = 0..=round(spec.duration/dt)`, all three attitude angles recorded. The spec is
    /// validated first ([`LapProfile::from_spec`]); errors are
    /// [`CueingError::InvalidScenario`].
    pub fn from_lap_spec(spec: &LapSpec, dt: f64) -> Result<Recording, CueingError> {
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
        Recording::from_columns(
            spec.name.as_str(),
            dt,
            0.0,
            a,
            w,
            [Some(phi), Some(theta), Some(psi)],
        )
    }
}

/// A drive of [`LapSpec::library`] written down as the driver does it: a cursor time and the
/// speed at it; every manoeuvre starts at the cursor and moves it on.
struct Plan {
    spec: LapSpec,
    /// Cursor (s).
    t: f64,
    /// Speed at the cursor (m/s), the exact value in exact arithmetic.
    v: f64,
}

impl Plan {
    /// At rest until `launch` (s).
    fn new(name: &str, description: &str, launch: f64) -> Self {
        Self {
            spec: LapSpec {
                name: name.into(),
                description: description.into(),
                duration: 0.0,
                accel: Vec::new(),
                stop_release: 0.0,
                corners: Vec::new(),
                lane_changes: Vec::new(),
                bumps: Vec::new(),
            },
            t: launch,
            v: 0.0,
        }
    }

    /// Keep the speed for `dt` (s); a negative `dt` moves the cursor back (the next manoeuvre
    /// overlaps the end of the previous one: trail braking, accelerating out of a corner).
    fn cruise(&mut self, dt: f64) -> &mut Self {
        self.t += dt;
        self
    }

    /// Change the speed to `v1` at the level `a` (m/s², its sign that of `v1 − v`): a
    /// raised-cosine ramp to `a` over `ramp`, the hold, the ramp back to 0 over `ramp`.
    fn speed_to(&mut self, v1: f64, a: f64, ramp: f64) -> &mut Self {
        let hold = (v1 - self.v) / a - ramp;
        assert!(
            hold >= 0.0,
            "{}: speed_to({v1}, {a}, {ramp})",
            self.spec.name
        );
        self.spec.accel.push(AccelSegment::Ramp {
            start: self.t,
            duration: ramp,
            level: a,
        });
        self.spec.accel.push(AccelSegment::Ramp {
            start: self.t + ramp + hold,
            duration: ramp,
            level: 0.0,
        });
        self.t += 2.0 * ramp + hold;
        self.v = v1;
        self
    }

    /// When braking at `a` (< 0, reached over `ramp`) and releasing over `release` brings the
    /// car to rest: `(ramp + hold + release)`.
    fn stop_time(&self, a: f64, ramp: f64, release: f64) -> f64 {
        let v_r = self.v + 0.5 * a * ramp;
        ramp - (v_r + 0.5 * a * release) / a + release
    }

    /// Stop in the middle of the drive ([`AccelSegment::Stop`]).
    fn stop(&mut self, a: f64, ramp: f64, release: f64) -> &mut Self {
        self.spec.accel.push(AccelSegment::Ramp {
            start: self.t,
            duration: ramp,
            level: a,
        });
        self.spec.accel.push(AccelSegment::Stop { release });
        self.t += self.stop_time(a, ramp, release);
        self.v = 0.0;
        self
    }

    /// A corner of radius `radius` (m, positive to the right, negative to the left) turning
    /// the heading by `degrees` at the cursor's speed: ramps of `ramp`, the hold what the
    /// angle needs.
    fn corner(&mut self, radius: f64, degrees: f64, ramp: f64) -> &mut Self {
        let hold = degrees.to_radians() / (self.v / radius.abs()) - ramp;
        assert!(
            hold >= 0.0,
            "{}: corner({radius}, {degrees})",
            self.spec.name
        );
        self.curve(radius, ramp, hold)
    }

    /// A corner of radius `radius` (m, signed as [`Plan::corner`]) with ramps of `ramp` and a
    /// hold of `hold` (s).
    fn curve(&mut self, radius: f64, ramp: f64, hold: f64) -> &mut Self {
        self.spec.corners.push(Corner {
            start: self.t,
            ramp,
            hold,
            curvature: 1.0 / radius,
        });
        self.t += 2.0 * ramp + hold;
        self
    }

    /// A slalom at the cursor's speed through `gates` cones `spacing` (m) apart: one cosine
    /// bell of curvature per cone ([`Corner`] with no hold), alternating, of amplitude
    /// `curvature` (1/m, the first to the right if > 0), the first and the last at half
    /// amplitude so that the heading swings symmetrically and ends where it began. `gates`
    /// must be odd.
    fn slalom(&mut self, gates: usize, spacing: f64, curvature: f64) -> &mut Self {
        assert!(gates % 2 == 1 && gates >= 3);
        let ramp = 0.5 * spacing / self.v;
        for g in 0..gates {
            let sign = if g % 2 == 0 { 1.0 } else { -1.0 };
            let scale = if g == 0 || g == gates - 1 { 0.5 } else { 1.0 };
            self.spec.corners.push(Corner {
                start: self.t,
                ramp,
                hold: 0.0,
                curvature: sign * scale * curvature,
            });
            self.t += 2.0 * ramp;
        }
        self
    }

    /// A lane change at the cursor's speed by `offset` (m, positive to the right) over
    /// `period` (s); with `pause = Some(p)`, back after `p` s (a double lane change).
    fn lane_change(&mut self, offset: f64, period: f64, pause: Option<f64>) -> &mut Self {
        let c = 2.0 * PI * offset / (self.v * self.v * period * period);
        let l = LaneChange {
            start: self.t,
            period,
            curvature: c,
            pause,
        };
        self.t = l.end();
        self.spec.lane_changes.push(l);
        self
    }

    /// A road bump of `height` (m) under the front axle `after` (s) from the cursor, `length`
    /// (m) long at the cursor's speed; the cursor does not move.
    fn bump(&mut self, after: f64, length: f64, height: f64) -> &mut Self {
        self.spec.bumps.push(Bump {
            start: self.t + after,
            duration: length / self.v,
            height,
            shape: BumpShape::HalfSine,
        });
        self
    }

    /// A crest (`height > 0`) or a dip (`< 0`) of [`BumpShape::Cosine`], `length` (m) long at
    /// the cursor's speed, `after` (s) from the cursor; the cursor does not move.
    fn crest(&mut self, after: f64, length: f64, height: f64) -> &mut Self {
        self.spec.bumps.push(Bump {
            start: self.t + after,
            duration: length / self.v,
            height,
            shape: BumpShape::Cosine,
        });
        self
    }

    /// A road bump of `height` (m) under the front axle `after` (s) from the cursor, lasting
    /// `duration` (s) under one axle (for a bump met while the speed changes); the cursor does
    /// not move.
    fn bump_for(&mut self, after: f64, duration: f64, height: f64) -> &mut Self {
        self.spec.bumps.push(Bump {
            start: self.t + after,
            duration,
            height,
            shape: BumpShape::HalfSine,
        });
        self
    }

    /// The final stop (braking at `a` < 0 reached over `ramp`, released over `release`), then
    /// `rest` s at rest.
    fn finish(mut self, a: f64, ramp: f64, release: f64, rest: f64) -> LapSpec {
        self.spec.accel.push(AccelSegment::Ramp {
            start: self.t,
            duration: ramp,
            level: a,
        });
        self.spec.stop_release = release;
        self.spec.duration = (self.t + self.stop_time(a, ramp, release) + rest).ceil();
        self.spec.bumps.sort_by(|a, b| a.start.total_cmp(&b.start));
        self.spec
    }
}

impl LapSpec {
    /// The library of 6-DoF drives of the lap's model besides the built-in lap (module docs,
    /// "The drive library"): four for tuning ([`Split::Train`]: `slalom`, `city`, `highway`,
    /// `country`) and two for validation ([`Split::Validation`]: `mountain`,
    /// `double_lane_change`; the built-in lap is validation too and is not listed). Every
    /// spec is valid; the files of `data/drives6/` are these drives at `dt = 0.01`.
    pub fn library() -> Vec<(LapSpec, Split)> {
        vec![
            (Self::slalom(), Split::Train),
            (Self::city(), Split::Train),
            (Self::highway(), Split::Train),
            (Self::country(), Split::Train),
            (Self::mountain(), Split::Validation),
            (Self::double_lane_change(), Split::Validation),
        ]
    }

    /// `slalom` (training): module docs.
    pub fn slalom() -> Self {
        let mut p = Plan::new(
            "slalom",
            "launch to 15 m/s, a slalom through 11 cones 18 m apart, a stop",
            2.0,
        );
        p.speed_to(15.0, 2.5, 0.8)
            .cruise(2.0)
            .slalom(11, 18.0, 0.028)
            .cruise(2.0);
        p.finish(-5.0, 0.8, 0.6, 4.0)
    }

    /// `city` (training): module docs.
    pub fn city() -> Self {
        let mut p = Plan::new(
            "city",
            "low speed: launches and stops at junctions, four tight corners R 12-25 m at \
             6-9 m/s, two speed humps (7 and 10 cm), a pothole, a stop",
            2.0,
        );
        p.speed_to(9.0, 2.0, 0.8)
            .cruise(1.5)
            .speed_to(7.0, -2.0, 0.6)
            .corner(15.0, 90.0, 1.0)
            .speed_to(9.0, 1.8, 0.6)
            .cruise(1.0)
            .speed_to(6.0, -2.0, 0.6)
            .bump(0.5, 3.7, 0.07)
            .cruise(2.0)
            .speed_to(8.0, 1.5, 0.6)
            .cruise(1.5)
            .stop(-3.0, 0.6, 0.5)
            .cruise(3.0)
            .speed_to(8.0, 2.2, 0.8)
            .corner(-20.0, 90.0, 1.0)
            .cruise(1.5)
            .bump(0.5, 1.0, -0.04)
            .cruise(1.5)
            .speed_to(6.0, -2.0, 0.6)
            .corner(12.0, 90.0, 1.0)
            .speed_to(9.0, 2.0, 0.6)
            .cruise(1.5)
            .speed_to(7.0, -2.0, 0.6)
            .bump(0.5, 4.0, 0.10)
            .cruise(2.0)
            .stop(-3.5, 0.6, 0.5)
            .cruise(2.5)
            .speed_to(9.0, 2.5, 0.8)
            .corner(-25.0, 60.0, 1.0)
            .cruise(1.5);
        p.finish(-3.5, 0.6, 0.5, 4.0)
    }

    /// `highway` (training): module docs.
    pub fn highway() -> Self {
        let mut p = Plan::new(
            "highway",
            "merge to 28 m/s, 28-33 m/s on long curves R 400-900 m, two single lane changes, \
             expansion joints, a stop",
            2.0,
        );
        p.speed_to(28.0, 2.5, 1.0)
            .cruise(1.0)
            .curve(600.0, 3.0, 6.0)
            .cruise(1.5)
            .lane_change(-3.5, 4.0, None)
            .speed_to(33.0, 1.2, 1.0)
            .bump(0.5, 1.6, 0.008)
            .bump(1.5, 1.6, 0.008)
            .cruise(2.0)
            .curve(-900.0, 3.0, 7.0)
            .cruise(1.0)
            .lane_change(3.5, 4.5, None)
            .speed_to(30.0, -1.0, 1.0)
            .curve(400.0, 3.0, 5.0)
            .bump(1.0, 1.5, 0.01)
            .bump(2.5, 1.5, 0.01)
            .cruise(1.0);
        p.finish(-3.0, 1.0, 0.8, 4.0)
    }

    /// `country` (training): module docs.
    pub fn country() -> Self {
        let mut p = Plan::new(
            "country",
            "alternating corners R 70-180 m at 15-22 m/s, braking before two of them, a crest \
             and a dip, a stop",
            2.0,
        );
        p.speed_to(20.0, 2.5, 0.8)
            .cruise(1.5)
            .curve(120.0, 1.5, 2.5)
            .cruise(1.0)
            .curve(-180.0, 1.5, 2.0)
            .speed_to(22.0, 1.0, 0.8)
            .crest(0.5, 55.0, 0.4)
            .cruise(3.5)
            .speed_to(15.0, -4.0, 0.6)
            .curve(70.0, 1.2, 2.0)
            .speed_to(20.0, 2.0, 0.8)
            .crest(0.5, 40.0, -0.3)
            .cruise(3.0)
            .curve(-100.0, 1.5, 2.0)
            .cruise(0.5)
            .speed_to(16.0, -4.5, 0.6)
            .curve(80.0, 1.2, 2.5)
            .speed_to(21.0, 2.0, 0.8)
            .curve(-150.0, 1.5, 3.0)
            .cruise(1.5);
        p.finish(-3.5, 0.8, 0.6, 4.0)
    }

    /// `mountain` (validation): module docs.
    pub fn mountain() -> Self {
        let mut p = Plan::new(
            "mountain",
            "four hairpins R 15-30 m, hard braking (6-7 m/s²) before each and accelerating out \
             (3 m/s²), bumps on the climbs and on the descents, a stop",
            2.0,
        );
        p.bump_for(3.0, 0.2, 0.04) // on the climb, while accelerating
            .speed_to(18.0, 3.0, 0.8)
            .cruise(1.0)
            .bump_for(0.3, 0.17, 0.04) // on the descent, while braking
            .speed_to(7.0, -7.0, 0.5)
            .corner(15.0, 180.0, 1.0)
            .cruise(-0.5)
            .speed_to(17.0, 3.0, 0.8)
            .cruise(1.0)
            .speed_to(9.0, -6.5, 0.5)
            .corner(-25.0, 180.0, 1.2)
            .cruise(-0.5)
            .bump_for(1.5, 0.12, 0.05) // on the climb
            .speed_to(18.0, 3.0, 0.8)
            .cruise(1.0)
            .speed_to(8.0, -7.0, 0.5)
            .corner(20.0, 180.0, 1.0)
            .cruise(-0.5)
            .speed_to(16.0, 3.0, 0.8)
            .cruise(1.0)
            .bump_for(0.3, 0.19, -0.04) // a pothole on the descent, braking
            .speed_to(10.0, -6.0, 0.5)
            .corner(-30.0, 180.0, 1.2)
            .cruise(-0.5)
            .speed_to(15.0, 3.0, 0.8)
            .cruise(1.0);
        p.finish(-5.0, 0.6, 0.6, 4.0)
    }

    /// `double_lane_change` (validation): module docs.
    pub fn double_lane_change() -> Self {
        let mut p = Plan::new(
            "double_lane_change",
            "ISO 3888-style double lane change (3.5 m to the left and back) at 20 m/s, a stop, \
             the same at 25 m/s, a stop",
            2.0,
        );
        p.speed_to(20.0, 3.0, 0.8)
            .cruise(2.0)
            .lane_change(-3.5, 1.8, Some(1.25))
            .cruise(2.5)
            .stop(-5.0, 0.6, 0.5)
            .cruise(3.0)
            .speed_to(25.0, 3.0, 0.8)
            .cruise(2.0)
            .lane_change(-3.5, 2.0, Some(1.0))
            .cruise(2.5);
        p.finish(-5.0, 0.6, 0.5, 4.0)
    }
}
