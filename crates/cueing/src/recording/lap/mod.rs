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

mod builtin;
mod check;
mod dynamics;
mod library;
mod profile;
mod spec;

pub use builtin::{
    LAP_ACCEL_SEGMENTS, LAP_BUMPS, LAP_CORNERS, LAP_DURATION, LAP_LANE_CHANGE, LAP_STOP_RELEASE,
    check_lap_samples, lap_len,
};
pub use dynamics::{HEAVE_OMEGA_N, HEAVE_ZETA, LAP_WHEELBASE, ROLL_GAIN, ROLL_OMEGA_N, ROLL_ZETA};
pub use profile::LapProfile;
pub use spec::{AccelSegment, Bump, BumpShape, Corner, LaneChange, LapSpec, Split};

#[cfg(doc)]
use crate::recording::{PITCH_GAIN, PITCH_OMEGA_N, PITCH_ZETA, Recording};
