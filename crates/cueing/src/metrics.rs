//! Closed-loop quality measures (the paper's Table IV and more).
//!
//! For a trajectory with `N` samples:
//!
//! * `RMSE(e) = sqrt(Σ e_k² / N)` of the sensation errors `ω̂ − ω̂_ref` (the semicircular
//!   canal, "SCC ω_θ" in Table IV) and `f̂ − f̂_ref` (the otolith, "OTO a_x").
//! * The Pearson correlation coefficient `CC = cov(a, b) / (σ_a σ_b)` between the platform
//!   sensation and the reference sensation (Table IV's shape-similarity measure); undefined
//!   (`None`) when either signal is constant.
//! * Peaks `max |x|, |v|, |θ|` and their use of the limits (`peak / limit`), peak commands
//!   `|a_x|`, `|ω_θ|` and pitch acceleration `|Δω_θ|/dt`, and the number of steps at which any
//!   of these, or the jerk `|Δa_x|/dt` when `limits.jerk_max` is set, exceeds its limit
//!   (workspace violations; tolerance 1e-9 relative).
//! * The time during which the sensed angular-velocity error exceeds the perception threshold
//!   of the trajectory's channel ([`rate_threshold`]: 3.6 °/s in pitch, 3.0 °/s in roll, 2.6 °/s
//!   in yaw, Reid & Nahon; docs/model.md §1).
//! * Per-step computation time of the algorithm (median, 99th percentile, maximum, µs).
//! * The **perceptual** RMS of each sensation error ([`perceptual_error`]): an error below the
//!   channel's perception threshold `τ` (the specific force's of the translation axis, the
//!   angular velocity's of the rotation axis) counts with the weight
//!   [`SUBTHRESHOLD_WEIGHT`] `β`, the part above it fully —
//!   `p(e) = β·e` for `|e| ≤ τ`, `p(e) = sign(e)·(β·τ + |e| − τ)` above — and
//!   `P = sqrt(Σ p(e_k)² / N)`. A fidelity objective built on `P` instead of the RMSE
//!   (`mca_tuning::fidelity::ErrorMeasure::Perceptual`) cares less about errors a rider cannot
//!   feel (e.g. vibration the platform leaves out) than about those above the threshold.

use crate::config::Limits;
use crate::trajectory::{HexapodCheck, Trajectory};
use serde::Serialize;

/// Perception threshold of angular velocity in pitch (rad/s): 3.6 °/s (Reid & Nahon; the
/// vestibular crate's [`mca_vestibular::thresholds::ANGULAR_VELOCITY_PITCH`]).
pub const PITCH_RATE_THRESHOLD: f64 = mca_vestibular::thresholds::ANGULAR_VELOCITY_PITCH;

/// The angular-velocity perception threshold of a channel's rotation (rad/s; Reid & Nahon:
/// roll 3.0, pitch 3.6, yaw 2.6 °/s), the pitch one for the vertical channel (which has no
/// rotation: its `ω̂` is zero).
pub fn rate_threshold(channel: crate::channel::Channel) -> f64 {
    channel.rotation().map_or(
        PITCH_RATE_THRESHOLD,
        mca_vestibular::thresholds::angular_velocity,
    )
}

/// Weight `β` of an error below the perception threshold in [`perceptual_error`]: 0.25 (our
/// choice: a sub-threshold error is not felt as such, but it still adds to the errors beside it,
/// so it is counted at a quarter rather than not at all; `β = 1` is the plain error).
pub const SUBTHRESHOLD_WEIGHT: f64 = 0.25;

/// The perceptual error of one sample: slope `β` up to the threshold `τ`, slope 1 beyond it,
/// continuous at `τ`: `p(e) = β·e` for `|e| ≤ τ`, `sign(e)·(β·τ + |e| − τ)` above.
///
/// ```
/// use mca_cueing::metrics::perceptual_error;
/// assert_eq!(perceptual_error(0.1, 0.2, 0.25), 0.025);
/// assert!((perceptual_error(-0.5, 0.2, 0.25) + (0.05 + 0.3)).abs() < 1e-15);
/// ```
pub fn perceptual_error(e: f64, threshold: f64, beta: f64) -> f64 {
    let a = e.abs();
    if a <= threshold {
        beta * e
    } else {
        (beta * threshold + a - threshold).copysign(e)
    }
}

/// Root-mean-square of the perceptual error ([`perceptual_error`]) of `a − b`. `NaN` for empty
/// input.
pub fn perceptual_rms(a: &[f64], b: &[f64], threshold: f64, beta: f64) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return f64::NAN;
    }
    let s: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| perceptual_error(x - y, threshold, beta).powi(2))
        .sum();
    (s / n as f64).sqrt()
}

/// The specific-force perception threshold of a channel's translation (m/s²; Reid & Nahon:
/// 0.17 in x and y, 0.28 in z), the x one for the yaw channel (which has no translation: its
/// `f̂` is zero).
pub fn force_threshold(channel: crate::channel::Channel) -> f64 {
    channel.translation().map_or(
        mca_vestibular::thresholds::SPECIFIC_FORCE_X,
        mca_vestibular::thresholds::specific_force,
    )
}

/// Root-mean-square of `a − b`. `NaN` for empty input.
pub fn rmse(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return f64::NAN;
    }
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / n as f64).sqrt()
}

/// Pearson correlation coefficient of `a` and `b`; `None` if fewer than two samples or either
/// signal has zero variance.
///
/// ```
/// let a = [1.0, 2.0, 3.0];
/// assert!((mca_cueing::metrics::pearson(&a, &[2.0, 4.0, 6.0]).unwrap() - 1.0).abs() < 1e-12);
/// assert!(mca_cueing::metrics::pearson(&a, &[1.0, 1.0, 1.0]).is_none());
/// ```
pub fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len().min(b.len());
    if n < 2 {
        return None;
    }
    let ma = a[..n].iter().sum::<f64>() / n as f64;
    let mb = b[..n].iter().sum::<f64>() / n as f64;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a[..n].iter().zip(&b[..n]) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    let scale = (saa * sbb).sqrt();
    if scale.is_nan() || scale <= 0.0 || !scale.is_finite() {
        return None;
    }
    Some((sab / scale).clamp(-1.0, 1.0))
}

/// Median, 99th percentile (nearest rank) and maximum of a set of timings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TimingStats {
    /// Median.
    pub median: f64,
    /// 99th percentile (nearest-rank).
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

impl TimingStats {
    /// Compute from samples (all zeros for an empty set).
    pub fn from_samples(samples: &[f64]) -> Self {
        if samples.is_empty() {
            return Self::default();
        }
        let mut s = samples.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        let median = if n % 2 == 1 {
            s[n / 2]
        } else {
            0.5 * (s[n / 2 - 1] + s[n / 2])
        };
        let rank = ((0.99 * n as f64).ceil() as usize).clamp(1, n);
        Self {
            median,
            p99: s[rank - 1],
            max: s[n - 1],
        }
    }
}

/// All quality measures of one closed-loop run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Algorithm name.
    pub algorithm: String,
    /// Number of samples.
    pub samples: usize,
    /// Sample time (s).
    pub dt: f64,
    /// RMSE of the sensed pitch rate `ω̂ − ω̂_ref` (rad/s); Table IV "SCC ω_θ".
    pub rmse_w_hat: f64,
    /// Pearson CC of `ω̂` and `ω̂_ref`.
    pub cc_w_hat: Option<f64>,
    /// RMSE of the sensed specific force `f̂ − f̂_ref` (m/s²); Table IV "OTO a_x".
    pub rmse_f_hat: f64,
    /// Pearson CC of `f̂` and `f̂_ref`.
    pub cc_f_hat: Option<f64>,
    /// Perceptual RMS of `f̂ − f̂_ref` (m/s²; [`perceptual_rms`] with [`SUBTHRESHOLD_WEIGHT`]
    /// and [`Metrics::f_threshold`]).
    pub perceptual_f_hat: f64,
    /// Perceptual RMS of `ω̂ − ω̂_ref` (rad/s; threshold [`Metrics::w_threshold`]).
    pub perceptual_w_hat: f64,
    /// The specific-force perception threshold used ([`force_threshold`], m/s²).
    pub f_threshold: f64,
    /// `max |x|` (m).
    pub peak_x: f64,
    /// `max |v|` (m/s).
    pub peak_v: f64,
    /// `max |θ|` (rad).
    pub peak_theta: f64,
    /// `max |a_x|` command (m/s²).
    pub peak_a_x: f64,
    /// `max |ω_θ|` command (rad/s).
    pub peak_w_pitch: f64,
    /// `max |Δω_θ|/dt` (rad/s²), counting the first command from rest.
    pub peak_alpha: f64,
    /// `peak_x / x_max`.
    pub usage_x: f64,
    /// `peak_v / v_max`.
    pub usage_v: f64,
    /// `peak_theta / theta_max`.
    pub usage_theta: f64,
    /// Steps at which any state or command is outside its limit.
    pub workspace_violations: usize,
    /// Time (s) with `|ω̂ − ω̂_ref|` above [`PITCH_RATE_THRESHOLD`].
    pub time_above_w_threshold: f64,
    /// The threshold used (rad/s).
    pub w_threshold: f64,
    /// Steps at which the hard-constrained QP was infeasible (softened fallback used).
    pub infeasible_steps: usize,
    /// Steps at which the safety envelope ([`crate::envelope`]) changed the algorithm's command
    /// (0 when the controller's own plan already kept the platform stoppable, as the MPC at long
    /// horizons does on realistic drives; short horizons, whose plans may end in motion, need it).
    pub envelope_steps: usize,
    /// Vehicle samples the plausibility guard clipped or replaced
    /// ([`crate::plausibility::Plausibility`]).
    pub implausible_samples: usize,
    /// Per-step computation time of the algorithm (µs).
    pub step_us: TimingStats,
    /// Hexapod inverse-kinematics check, if one was run.
    pub hexapod: Option<HexapodCheck>,
}

impl Metrics {
    /// Compute the metrics of a trajectory against the workspace limits.
    pub fn compute(traj: &Trajectory, limits: &Limits) -> Self {
        let n = traj.len();
        let dt = traj.dt;
        let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut violations = 0usize;
        let mut peak_alpha = 0.0f64;
        let mut prev_w = 0.0;
        let mut above = 0usize;
        let threshold = rate_threshold(traj.channel);
        let f_threshold = force_threshold(traj.channel);
        for k in 0..n {
            let alpha = (traj.w_pitch_cmd[k] - prev_w).abs() / dt;
            prev_w = traj.w_pitch_cmd[k];
            peak_alpha = peak_alpha.max(alpha);
            // The one workspace rule (the tuner rejects a candidate by the same function).
            let bad = workspace_violation(traj, k, limits).is_some();
            if bad {
                violations += 1;
            }
            if (traj.w_hat[k] - traj.w_hat_ref[k]).abs() > threshold {
                above += 1;
            }
        }
        let (peak_x, peak_v, peak_theta) = (peak(&traj.x), peak(&traj.v), peak(&traj.theta));
        Self {
            algorithm: traj.algorithm.clone(),
            samples: n,
            dt,
            rmse_w_hat: rmse(&traj.w_hat, &traj.w_hat_ref),
            cc_w_hat: pearson(&traj.w_hat, &traj.w_hat_ref),
            rmse_f_hat: rmse(&traj.f_hat, &traj.f_hat_ref),
            cc_f_hat: pearson(&traj.f_hat, &traj.f_hat_ref),
            perceptual_f_hat: perceptual_rms(
                &traj.f_hat,
                &traj.f_hat_ref,
                f_threshold,
                SUBTHRESHOLD_WEIGHT,
            ),
            perceptual_w_hat: perceptual_rms(
                &traj.w_hat,
                &traj.w_hat_ref,
                threshold,
                SUBTHRESHOLD_WEIGHT,
            ),
            f_threshold,
            peak_x,
            peak_v,
            peak_theta,
            peak_a_x: peak(&traj.a_x_cmd),
            peak_w_pitch: peak(&traj.w_pitch_cmd),
            peak_alpha,
            usage_x: peak_x / limits.translation_max,
            usage_v: peak_v / limits.velocity_max,
            usage_theta: peak_theta / limits.rotation_max,
            workspace_violations: violations,
            time_above_w_threshold: above as f64 * dt,
            w_threshold: threshold,
            infeasible_steps: traj.infeasible.iter().filter(|b| **b).count(),
            envelope_steps: traj.envelope.iter().filter(|b| **b).count(),
            implausible_samples: traj.implausible.iter().filter(|b| **b).count(),
            step_us: TimingStats::from_samples(&traj.step_us),
            hexapod: traj.hexapod.clone(),
        }
    }

    /// The metrics as pretty-printed JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// A quantity of a closed-loop trajectory outside its workspace limit at one step (found by
/// [`workspace_violation`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WorkspaceViolation {
    /// Sample index.
    pub step: usize,
    /// Its time (s).
    pub t: f64,
    /// Which quantity: `"x"`, `"v"`, `"theta"`, `"a_x"`, `"w_pitch"`, `"alpha"` or `"jerk"`.
    pub what: &'static str,
    /// Its magnitude (`NaN` for a `NaN`).
    pub value: f64,
    /// The limit.
    pub limit: f64,
}

/// The workspace test of row `k` of a closed-loop trajectory: the first quantity outside its
/// limit, if any.
///
/// This is the rule of [`Metrics::workspace_violations`] (and of the horizon tuner's
/// workspace rejection, `mca_tuning::tuning::workspace_violation`): the platform states
/// `x, v, θ`, the commands `a_x, ω_θ`, the pitch acceleration `|Δω_θ|/dt` and, when
/// [`Limits::jerk_max`] is set, the surge jerk `|Δa_x|/dt` (both counted from rest) against
/// their limits with the relative tolerance `10⁻⁹` (plus `10⁻¹²`); a `NaN` is outside.
pub fn workspace_violation(
    tr: &Trajectory,
    k: usize,
    limits: &Limits,
) -> Option<WorkspaceViolation> {
    let u = [tr.a_x_cmd[k], tr.w_pitch_cmd[k]];
    let prev = if k == 0 {
        [0.0; 2]
    } else {
        [tr.a_x_cmd[k - 1], tr.w_pitch_cmd[k - 1]]
    };
    let alpha = (u[1] - prev[1]) / tr.dt;
    let jerk = (u[0] - prev[0]) / tr.dt;
    let tol = |lim: f64| lim * (1.0 + 1e-9) + 1e-12;
    let checks = [
        ("x", tr.x[k], limits.translation_max),
        ("v", tr.v[k], limits.velocity_max),
        ("theta", tr.theta[k], limits.rotation_max),
        ("a_x", u[0], limits.acceleration_max),
        ("w_pitch", u[1], limits.rotation_rate_max),
        ("alpha", alpha, limits.rotation_acceleration_max),
        ("jerk", jerk, limits.jerk_max.unwrap_or(f64::INFINITY)),
    ];
    checks
        .into_iter()
        .find(|(_, value, limit)| value.is_nan() || value.abs() > tol(*limit))
        .map(|(what, value, limit)| WorkspaceViolation {
            step: k,
            t: tr.t[k],
            what,
            value: value.abs(),
            limit,
        })
}
