//! The built-in 35 s longitudinal drive, [`Recording::builtin`]: a recording with four columns,
//! `t`, `a_x`, `w_pitch` and `theta` (the other accelerations and rates zero, roll and yaw not
//! recorded).
//!
//! The paper's 35 s Rigs-of-Rods recording is not available, so we ship a synthetic drive of the
//! same kind. It is made in two steps, both deterministic:
//!
//! 1. **Longitudinal acceleration.** A piecewise profile of constant levels joined by raised-cosine
//!    transitions `a(t) = a₀ + (a₁ − a₀)(1 − cos(π s))/2`, `s = (t − t₀)/T`, so `a` is continuous
//!    and the jerk is bounded by `π|a₁ − a₀|/(2T)`. The transitions ([`BUILTIN_SEGMENTS`]) are:
//!    standstill until 2 s; launch to 3.5 m/s² over 0.8 s; a gear-shift dip to 1.0 m/s² at
//!    5.0 s (0.3 s) and back to 2.5 m/s² (0.3 s); easing off to cruise from 9.0 s (1.5 s);
//!    cruise at ≈ 20.7 m/s; braking to −3 m/s² at 16 s (1.0 s); release to −1 m/s² at 19 s
//!    (0.5 s); re-acceleration to 1.5 m/s² at 21 s (1.0 s), back to cruise at 24 s (1.0 s); a
//!    hard stop to −6 m/s² at 27 s (0.6 s), released over 0.25 s at the instant at which the
//!    vehicle speed (the exact integral of the profile) reaches zero, ≈ 29.62 s; standstill to
//!    35 s. The speed never becomes negative.
//! 2. **Body pitch** from a quarter-car–style pitch suspension model, a damped second-order
//!    system driven by the acceleration:
//!    `θ̈ + 2 ζ ωₙ θ̇ + ωₙ² θ = ωₙ² k_θ a_x` with `ωₙ = 2π·1.2 rad/s`, `ζ = 0.4`,
//!    `k_θ = 0.003 rad/(m/s²)` (≈ 1.7° of squat per g of acceleration; acceleration pitches the
//!    nose up, braking dives it). It is integrated with classical RK4 at `dt/10`, starting at
//!    rest; `w_pitch` is its state `θ̇` (exactly the derivative of `theta`). The hard-stop
//!    release excites the familiar pitch rebound.

use super::{MAX_SAMPLES, Recording};
use crate::error::CueingError;

/// One raised-cosine transition of the built-in acceleration profile:
/// `(start time s, duration s, target level m/s²)`. The last (hard-stop release) start time is
/// computed so that the vehicle comes to rest exactly; see the module docs.
pub const BUILTIN_SEGMENTS: [(f64, f64, f64); 9] = [
    (2.0, 0.8, 3.5),   // launch
    (5.0, 0.3, 1.0),   // gear-shift dip
    (5.3, 0.3, 2.5),   // second gear
    (9.0, 1.5, 0.0),   // reach cruise
    (16.0, 1.0, -3.0), // braking
    (19.0, 0.5, -1.0), // brake release
    (21.0, 1.0, 1.5),  // re-acceleration
    (24.0, 1.0, 0.0),  // cruise
    (27.0, 0.6, -6.0), // hard stop
];

/// Duration of the hard-stop release transition (s).
pub const BUILTIN_RELEASE: f64 = 0.25;
/// Duration of the built-in drive (s).
pub const BUILTIN_DURATION: f64 = 35.0;

/// Samples of the built-in drive at `dt` (known before it is built).
pub fn builtin_len(dt: f64) -> usize {
    ((BUILTIN_DURATION / dt).round() as usize).saturating_add(1)
}

/// The samples of the built-in drive at `dt`, refused ([`CueingError::BuiltinSamples`]) above
/// `max_samples` (`--max-samples`).
pub fn check_builtin_samples(dt: f64, max_samples: usize) -> Result<usize, CueingError> {
    let samples = builtin_len(dt);
    if samples > max_samples {
        return Err(CueingError::BuiltinSamples {
            duration: BUILTIN_DURATION,
            dt,
            samples,
            max_samples,
        });
    }
    Ok(samples)
}

/// The samples of the built-in drive at `dt`, refused ([`CueingError::BuiltinTooLong`]) above
/// [`MAX_SAMPLES`]: a drive too long to build without `--allow-expensive` (checked before
/// building it).
pub fn check_builtin_len(dt: f64) -> Result<usize, CueingError> {
    let samples = builtin_len(dt);
    if samples > MAX_SAMPLES {
        return Err(CueingError::BuiltinTooLong {
            duration: BUILTIN_DURATION,
            max_samples: MAX_SAMPLES,
            dt,
            samples,
        });
    }
    Ok(samples)
}

/// Refuse ([`CueingError::BuiltinSteps`]) more `steps` than the built-in drive has samples at
/// `dt` (the steps run over it once), rather than cap them silently.
pub fn check_builtin_steps(steps: usize, dt: f64) -> Result<(), CueingError> {
    let samples = builtin_len(dt);
    if steps > samples {
        return Err(CueingError::BuiltinSteps {
            duration: BUILTIN_DURATION,
            steps,
            samples,
            dt,
        });
    }
    Ok(())
}
/// Natural frequency of the built-in pitch suspension model (rad/s).
pub const PITCH_OMEGA_N: f64 = 2.0 * std::f64::consts::PI * 1.2;
/// Damping ratio of the built-in pitch suspension model.
pub const PITCH_ZETA: f64 = 0.4;
/// Static pitch gain of the built-in suspension model (rad per m/s²).
pub const PITCH_GAIN: f64 = 0.003;

/// The built-in acceleration profile as a list of transitions including the release.
fn builtin_transitions() -> Vec<(f64, f64, f64)> {
    let mut segs: Vec<(f64, f64, f64)> = BUILTIN_SEGMENTS.to_vec();
    // Exact speed at the end of the last listed transition: every raised-cosine transition from
    // a0 to a1 over T adds T (a0 + a1)/2; a hold at a adds a·duration.
    let mut v = 0.0;
    let mut level = 0.0;
    let mut t = 0.0;
    for &(t0, dur, a1) in &segs {
        v += level * (t0 - t) + dur * 0.5 * (level + a1);
        level = a1;
        t = t0 + dur;
    }
    // Hold at `level` (< 0) for h, then release to 0 over BUILTIN_RELEASE: v + level·h +
    // level·R/2 = 0.
    let hold = -(v + level * 0.5 * BUILTIN_RELEASE) / level;
    segs.push((t + hold, BUILTIN_RELEASE, 0.0));
    segs
}

fn profile_at(segs: &[(f64, f64, f64)], t: f64) -> f64 {
    let mut a = 0.0;
    for &(t0, dur, a1) in segs {
        if t < t0 {
            return a;
        }
        if t < t0 + dur {
            let s = (t - t0) / dur;
            return a + (a1 - a) * 0.5 * (1.0 - (std::f64::consts::PI * s).cos());
        }
        a = a1;
    }
    a
}

impl Recording {
    /// The built-in 35 s longitudinal drive sampled at `dt` ([`crate::recording::builtin`] for
    /// how it is made): the columns `t`, `a_x`, `w_pitch` and `theta`, the other accelerations
    /// and rates zero, roll and yaw not recorded. Samples at `t_k = k·dt` for
    /// `k = 0..=round(35/dt)`.
    ///
    /// ```
    /// use mca_cueing::{Channel, Recording};
    /// let r = Recording::builtin(0.01)?;
    /// assert_eq!((r.name(), r.len()), ("builtin", 3501));
    /// assert!(r.att(1).is_some() && r.att(0).is_none() && r.a(1).iter().all(|&a| a == 0.0));
    /// assert!(r.channel(Channel::Longitudinal)?.tilt().is_some());
    /// # Ok::<(), mca_cueing::CueingError>(())
    /// ```
    pub fn builtin(dt: f64) -> Result<Self, CueingError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(CueingError::InvalidScenario {
                reason: format!("built-in scenario needs 0 < dt ≤ 0.1, got {dt}"),
            });
        }
        let segs = builtin_transitions();
        let n = (BUILTIN_DURATION / dt).round() as usize + 1;
        let sub = 10usize;
        let h = dt / sub as f64;
        let (wn, zeta, k) = (PITCH_OMEGA_N, PITCH_ZETA, PITCH_GAIN);
        let deriv = |t: f64, th: f64, w: f64| -> (f64, f64) {
            let a = profile_at(&segs, t);
            (w, wn * wn * (k * a - th) - 2.0 * zeta * wn * w)
        };
        let mut a_x = Vec::with_capacity(n);
        let mut w_pitch = Vec::with_capacity(n);
        let mut theta = Vec::with_capacity(n);
        let (mut th, mut w) = (0.0f64, 0.0f64);
        for i in 0..n {
            let t = i as f64 * dt;
            a_x.push(profile_at(&segs, t));
            theta.push(th);
            w_pitch.push(w);
            for j in 0..sub {
                let ts = t + j as f64 * h;
                let (k1t, k1w) = deriv(ts, th, w);
                let (k2t, k2w) = deriv(ts + 0.5 * h, th + 0.5 * h * k1t, w + 0.5 * h * k1w);
                let (k3t, k3w) = deriv(ts + 0.5 * h, th + 0.5 * h * k2t, w + 0.5 * h * k2w);
                let (k4t, k4w) = deriv(ts + h, th + h * k3t, w + h * k3w);
                th += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
                w += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
            }
        }
        let z = || vec![0.0; n];
        Self::from_columns(
            "builtin",
            dt,
            0.0,
            [a_x, z(), z()],
            [z(), w_pitch, z()],
            [None, Some(theta), None],
        )
    }
}
