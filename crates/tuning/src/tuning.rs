//! Horizon tuning: the fitness of a pair of MPC horizons `(Np, Nc)` (paper §III.A, eq. 16–18;
//! docs/model.md §6), as a [`mca_metaheuristics::Problem`] for the BOA and the GA.
//!
//! # The fitness
//!
//! ```text
//! J(Np, Nc) = J_MCA + w_com · J_com                                                   (16)
//! J_MCA     = Σ_k w_k ∫ e_k(t)² dt                                                    (17)
//! J_com     = 0.03 Np + 0.039 Nc² + 0.00054 Np² + 0.0028 Np Nc                        (18)
//! ```
//!
//! `J_MCA` is computed from one closed-loop run of the MPC cueing controller
//! ([`mca_cueing::MpcCueing`], configured by the base [`ValidatedConfig`] with the candidate's
//! horizons) over the whole scenario — the runner's closed loop in streaming form
//! ([`ClosedLoop::recorder`], the plant and reference of [`ClosedLoop::from_config`], as for
//! `mca simulate`), its rows read as they are recorded — the integrals as rectangle sums
//! `Σ e_k² · dt` over the `N` samples. The nine terms of eq. 17 ([`FitnessWeights`]) are, per sample `k`:
//! the sensed specific-force error `f̂ − f̂_ref`, the sensed pitch-rate error `ω̂ − ω̂_ref`
//! (the paper writes `∫(f̂ − f) dt`; squared errors are meant, docs/model.md §6), the platform surge
//! `x`, surge velocity `v`, pitch `θ`, the commanded pitch rate `ω_θ`, the commanded surge
//! acceleration `a_x`, the pitch acceleration `α = Δω_θ/dt` and the surge jerk `Δa_x/dt`
//! (both counted from rest, like [`mca_cueing::Metrics`]).
//!
//! ## Default weights ([`FitnessWeights::default`])
//!
//! The paper only says the weights were found by trial and error. Our defaults make every term
//! dimensionless: a sensation error is measured in units of its perception threshold (Reid &
//! Nahon, docs/model.md §1: 0.17 m/s² for the specific force, 3.6 °/s for the pitch rate) with weight 1,
//! so `w_f = 1/0.17²`, `w_ω = 1/(3.6 °/s)²`; a platform or input term is measured in units of its
//! Table I limit with weight `10⁻²` (`w_x = 10⁻²/0.15²`, `w_θ = 10⁻²/0.1047²`,
//! `w_ωθ = 10⁻²/2.35²`, `w_ax = 10⁻²/35²`, `w_α = 10⁻²/43.63²`) — they only break ties in
//! favour of a calmer platform. The values are read from their one source: the thresholds from
//! [`mca_vestibular::thresholds`], the limits from [`Limits::paper`]. The surge velocity limit of Table I (15 m/s) is a typo (docs/model.md
//! §5), so `w_v = 10⁻²/1 (m/s)⁻²`; Table I has no jerk limit, so `w_jerk = 0`.
//!
//! `w_com` ([`TuningSettings::w_com`], default [`DEFAULT_W_COM`]) trades the sensation error
//! against the computational cost. With eq. 18 the fitness is deterministic.
//!
//! ## Measured computational cost ([`CostModel::Measured`])
//!
//! Instead of eq. 18, `J_com` can be the candidate's own median wall-clock time of one
//! controller step (µs), measured during its closed-loop run, so that the tuning targets the
//! user's real hardware. That makes the fitness **non-deterministic** (machine load, the other
//! evaluation running in parallel, CPU frequency): two runs with the same seed can differ, and
//! results differ between 1 and 2 threads. The memo cache then freezes the *first* measurement
//! of each `(Np, Nc)` for the rest of the study, so within a study every point keeps one value
//! (the optimisers see a consistent, if noisy, function).
//!
//! # Rejection (paper §IV: "rejected and substituted by another solution")
//!
//! A candidate is [`Evaluation::Rejected`] with its reason ([`Rejection`]) when
//!
//! 1. **(optional, before simulating)** its eq. 18 cost exceeds the bound `J_com ≤ Max`
//!    ([`TuningSettings::j_com_max`]; the paper: "to avoid the results with high simulation
//!    time"). The eq. 18 value is used even with the measured cost model, because the bound must
//!    be decided before the run. The bound is also declared to the optimisers as a **cheap
//!    constraint** ([`Problem::cheap_feasible`]): the GA and the BOA draw their initial
//!    populations inside it and repair every child or trial point back into it, exactly as
//!    for `Nc ≤ Np`, so no optimiser candidate is ever spent on (or rejected for) it — only a
//!    direct [`HorizonProblem::assess`] of an out-of-bound pair gets this rejection (so a small
//!    study, e.g. population 8, cannot lose a run to an initial population entirely above the
//!    bound). A bound below the smallest
//!    `J_com` of the search space is an [`TuningError::InvalidSetting`];
//! 2. **it leaves the workspace**: at some sample a platform state `x, v, θ`, a command `a_x, ω_θ`,
//!    the pitch acceleration `|Δω_θ|/dt` or — with a jerk limit ([`Limits::jerk_max`]) — the
//!    surge jerk `|Δa_x|/dt` exceeds its limit (Table I; relative tolerance `10⁻⁹`, the test of
//!    [`mca_cueing::Metrics::workspace_violations`], [`workspace_violation`]);
//! 3. **its sensed pitch-rate error exceeds the perception threshold** (3.6 °/s), read according
//!    to [`ThresholdRule`]: by default the paper's literal reading, the peak
//!    `max_k |ω̂ − ω̂_ref|` ([`ThresholdRule::Peak`]); the RMS ([`ThresholdRule::Rms`]) and a
//!    fraction of time are offered.
//!
//! **Early abort.** The closed loop stops at the first sample at which rejection is certain: the
//! first workspace violation; for [`ThresholdRule::Peak`] the first exceedance; for
//! [`ThresholdRule::Rms`] the sample at which the running sum `Σ e_k²` exceeds `N·thr²` (the
//! sum only grows); for [`ThresholdRule::TimeFraction`] the sample at which the count of
//! exceedances passes the allowed fraction. The rejection, and therefore every optimisation
//! result, is the same as with a full run; only time is saved.
//!
//! # Example
//!
//! ```
//! use mca_tuning::tuning::{Assessment, HorizonProblem, TuningSettings};
//! use mca_cueing::{Channel, CueingConfig, Recording};
//! let cfg = CueingConfig::paper().validate()?;
//! // A shortened drive keeps the example fast.
//! let scenario = Recording::builtin(cfg.dt())?.channel(Channel::Longitudinal)?.truncated(300)?;
//! let problem = HorizonProblem::new(&cfg, scenario, TuningSettings::default())?;
//! match problem.assess(40, 3)? {
//!     Assessment::Accepted(b) => {
//!         assert!((b.fitness - (b.j_mca + problem.settings().w_com * b.j_com)).abs() < 1e-9);
//!     }
//!     Assessment::Rejected { rejection, .. } => println!("rejected: {rejection}"),
//! }
//! # Ok::<(), mca_tuning::tuning::TuningError>(())
//! ```

pub use crate::error::TuningError;
use mca_cueing::algorithm::CueingAlgorithm;
use mca_cueing::channel_drive::ChannelDrive;
use mca_cueing::config::{Limits, ReferenceMode, ValidatedConfig};
use mca_cueing::controller::MpcCueing;
use mca_cueing::metrics::{PITCH_RATE_THRESHOLD, TimingStats, WorkspaceViolation};
use mca_cueing::reference::reference_sequence_with;
use mca_cueing::runner::ClosedLoop;
use mca_cueing::trajectory::Trajectory;
use mca_metaheuristics::{Evaluation, LinearConstraint, Problem};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Smallest prediction horizon of the paper's search space.
pub const NP_MIN: usize = 5;
/// Largest prediction horizon of the paper's search space.
pub const NP_MAX: usize = 2000;
/// Smallest control horizon of the paper's search space.
pub const NC_MIN: usize = 2;
/// Largest control horizon of the paper's search space.
pub const NC_MAX: usize = 200;
/// The paper's trial-and-error horizons `(Np, Nc)` (§IV).
pub const TRIAL_AND_ERROR: (usize, usize) = (300, 3);
/// Default weight of the computational cost in eq. 16.
///
/// On the built-in drive `J_MCA` is of order 80–150 (threshold-normalised squared errors over
/// 35 s, dominated by the specific-force term) and `J_com` ranges from 60 at the
/// trial-and-error pair to 4900 at (2000, 200), so `w_com·J_com` spans 0.6–49: the cost term
/// matters without swamping the sensation error.
pub const DEFAULT_W_COM: f64 = 0.01;

/// The nine influence factors of eq. 17 (see the [module documentation](self) for the defaults).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FitnessWeights {
    /// Sensed specific-force error `f̂ − f̂_ref` ((m/s²)⁻² · s⁻¹).
    pub f_hat: f64,
    /// Sensed pitch-rate error `ω̂ − ω̂_ref`.
    pub w_hat: f64,
    /// Platform surge `x`.
    pub x: f64,
    /// Platform surge velocity `v`.
    pub v: f64,
    /// Platform pitch `θ`.
    pub theta: f64,
    /// Commanded pitch rate `ω_θ`.
    pub w_pitch: f64,
    /// Commanded surge acceleration `a_x`.
    pub a_x: f64,
    /// Pitch acceleration `Δω_θ/dt`.
    pub alpha: f64,
    /// Surge jerk `Δa_x/dt`.
    pub jerk: f64,
}

impl Default for FitnessWeights {
    fn default() -> Self {
        let tie = 1e-2;
        let f_thr = mca_vestibular::thresholds::SPECIFIC_FORCE_X;
        // Table I's own numbers as the scales of the tie-break terms (the paper's fitness), not
        // the certified limits of `Limits::paper`.
        use mca_hexapod::CartesianLimits as T1;
        Self {
            f_hat: 1.0 / (f_thr * f_thr),
            w_hat: 1.0 / (PITCH_RATE_THRESHOLD * PITCH_RATE_THRESHOLD),
            x: tie / (T1::TABLE_I_X_POSITION * T1::TABLE_I_X_POSITION),
            v: tie,
            theta: tie / (T1::TABLE_I_PITCH_POSITION * T1::TABLE_I_PITCH_POSITION),
            w_pitch: tie / (T1::TABLE_I_PITCH_VELOCITY * T1::TABLE_I_PITCH_VELOCITY),
            a_x: tie / (T1::TABLE_I_X_ACCELERATION * T1::TABLE_I_X_ACCELERATION),
            alpha: tie / (T1::TABLE_I_PITCH_ACCELERATION * T1::TABLE_I_PITCH_ACCELERATION),
            jerk: 0.0,
        }
    }
}

impl FitnessWeights {
    fn as_array(&self) -> [f64; 9] {
        [
            self.f_hat,
            self.w_hat,
            self.x,
            self.v,
            self.theta,
            self.w_pitch,
            self.a_x,
            self.alpha,
            self.jerk,
        ]
    }
}

/// The unweighted integrals `∫ e_k² dt` of eq. 17, one per term.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JmcaTerms {
    /// `∫ (f̂ − f̂_ref)² dt`.
    pub f_hat: f64,
    /// `∫ (ω̂ − ω̂_ref)² dt`.
    pub w_hat: f64,
    /// `∫ x² dt`.
    pub x: f64,
    /// `∫ v² dt`.
    pub v: f64,
    /// `∫ θ² dt`.
    pub theta: f64,
    /// `∫ ω_θ² dt`.
    pub w_pitch: f64,
    /// `∫ a_x² dt`.
    pub a_x: f64,
    /// `∫ α² dt`.
    pub alpha: f64,
    /// `∫ jerk² dt`.
    pub jerk: f64,
}

impl JmcaTerms {
    /// The integrals of the sums of squares `sums` (in the order `f̂, ω̂, x, v, θ, ω_pitch, a_x,
    /// α, jerk`) of samples `dt` apart.
    fn from_sums(sums: &[f64; 9], dt: f64) -> Self {
        Self {
            f_hat: sums[0] * dt,
            w_hat: sums[1] * dt,
            x: sums[2] * dt,
            v: sums[3] * dt,
            theta: sums[4] * dt,
            w_pitch: sums[5] * dt,
            a_x: sums[6] * dt,
            alpha: sums[7] * dt,
            jerk: sums[8] * dt,
        }
    }

    fn as_array(&self) -> [f64; 9] {
        [
            self.f_hat,
            self.w_hat,
            self.x,
            self.v,
            self.theta,
            self.w_pitch,
            self.a_x,
            self.alpha,
            self.jerk,
        ]
    }

    /// `Σ w_k · term_k` (eq. 17).
    pub fn weighted(&self, w: &FitnessWeights) -> f64 {
        self.as_array()
            .iter()
            .zip(w.as_array())
            .map(|(t, w)| t * w)
            .sum()
    }
}

/// Which computational cost enters eq. 16.
///
/// With feature `clap` it is a `clap::ValueEnum` (`mca tune --cost`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum CostModel {
    /// The paper's fitted eq. 18 (deterministic; the default).
    #[default]
    #[cfg_attr(feature = "clap", value(help = "The paper's eq. 18 (deterministic)"))]
    Paper,
    /// The candidate's own median step time in µs (non-deterministic, see the module docs).
    #[cfg_attr(
        feature = "clap",
        value(help = "The candidate's own median step time in µs (non-deterministic)")
    )]
    Measured,
}

/// How "the sensed angular-velocity error exceeds the perception threshold" is read.
///
/// The default is the paper's literal reading, [`ThresholdRule::Peak`]: the error must stay
/// below 3.6 °/s at every sample. With the controller weights of this workspace it rejects a
/// real part of the search space on the built-in drive but not nearly all of it (the
/// trial-and-error pair peaks at 0.034 rad/s = 1.9 °/s; see `docs/study.md`). Where it rejects
/// nearly every candidate (as it does for a weighting whose hard-stop pitch rebound makes every
/// peak exceed 0.4 rad/s), the RMS reading [`ThresholdRule::Rms`] is the one
/// consistent with the paper's Table IV, whose RMS errors (0.0075–0.0193 rad/s) are what a
/// threshold on a typical error would admit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ThresholdRule {
    /// Reject if `max_k |ω̂ − ω̂_ref| > thr` (the paper, literally; the default).
    #[default]
    Peak,
    /// Reject if `sqrt(Σ (ω̂ − ω̂_ref)² / N) > thr`.
    Rms,
    /// Reject if the error exceeds `thr` during more than this fraction of the samples.
    TimeFraction(f64),
    /// No threshold rejection (workspace rejection only).
    Off,
}

/// The threshold rule applied step by step over a run of `n` samples: the statistic so far and
/// the step at which a rejection becomes certain.
struct ThresholdWatch {
    rule: ThresholdRule,
    thr: f64,
    n: usize,
    /// `n·thr²`: the RMS rule's budget for `Σ e_ω²`.
    rms_budget: f64,
    /// The time-fraction rule's allowance of samples above `thr`.
    allowed_above: f64,
    /// Samples above `thr` so far.
    above: usize,
    /// Largest `|e_ω|` so far.
    peak: f64,
}

impl ThresholdWatch {
    fn new(rule: ThresholdRule, thr: f64, n: usize) -> Self {
        Self {
            rule,
            thr,
            n,
            rms_budget: n as f64 * thr * thr,
            allowed_above: match rule {
                ThresholdRule::TimeFraction(f) => f * n as f64,
                _ => f64::INFINITY,
            },
            above: 0,
            peak: 0.0,
        }
    }

    /// Step `k` with rate error `ew` and `Σ e_ω²` so far `sum_w2`: the rejection, once certain.
    fn step(&mut self, ew: f64, sum_w2: f64, k: usize) -> Option<Rejection> {
        let (thr, n) = (self.thr, self.n as f64);
        self.peak = self.peak.max(ew.abs());
        self.above += usize::from(ew.abs() > thr);
        let value = match self.rule {
            ThresholdRule::Peak => (ew.abs() > thr).then_some(ew.abs()),
            ThresholdRule::Rms => (sum_w2 > self.rms_budget).then(|| (sum_w2 / n).sqrt()),
            ThresholdRule::TimeFraction(_) => {
                (self.above as f64 > self.allowed_above).then(|| self.above as f64 / n)
            }
            ThresholdRule::Off => None,
        }?;
        Some(Rejection::Threshold {
            rule: self.rule.label(),
            step: k,
            value,
            threshold: match self.rule {
                ThresholdRule::TimeFraction(f) => f,
                _ => thr,
            },
        })
    }
}

/// `peak`, `rms`, `off` or `time-fraction=F` (`F` a finite number; its range is checked by
/// [`TuningSettings::validate`]), as `mca tune --threshold` takes it.
impl std::str::FromStr for ThresholdRule {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "peak" => Ok(ThresholdRule::Peak),
            "rms" => Ok(ThresholdRule::Rms),
            "off" => Ok(ThresholdRule::Off),
            _ => match s.strip_prefix("time-fraction=") {
                Some(f) => match f.parse::<f64>() {
                    Ok(f) if f.is_finite() => Ok(ThresholdRule::TimeFraction(f)),
                    _ => Err(format!("`{f}` is not a finite number (time-fraction=F)")),
                },
                None => Err(format!(
                    "`{s}` is not a threshold rule [possible values: peak, rms, off, \
                     time-fraction=F]"
                )),
            },
        }
    }
}

impl ThresholdRule {
    /// Short name for reports.
    pub fn label(&self) -> String {
        match self {
            ThresholdRule::Peak => "peak".into(),
            ThresholdRule::Rms => "rms".into(),
            ThresholdRule::TimeFraction(f) => format!("time-fraction {f}"),
            ThresholdRule::Off => "off".into(),
        }
    }
}

/// Settings of the horizon-tuning fitness.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TuningSettings {
    /// The eq. 17 influence factors.
    pub weights: FitnessWeights,
    /// `w_com` of eq. 16 (≥ 0).
    pub w_com: f64,
    /// Which `J_com`.
    pub cost: CostModel,
    /// Reading of the perception-threshold rejection.
    pub threshold_rule: ThresholdRule,
    /// The angular-velocity perception threshold (rad/s), default 3.6 °/s.
    pub w_threshold: f64,
    /// Optional bound `J_com ≤ Max` on the eq. 18 cost, checked before simulating.
    pub j_com_max: Option<f64>,
    /// Search range of `Np` (inclusive), inside `[5, 2000]`.
    pub np_range: (usize, usize),
    /// Search range of `Nc` (inclusive), inside `[2, 200]`.
    pub nc_range: (usize, usize),
}

impl Default for TuningSettings {
    fn default() -> Self {
        Self {
            weights: FitnessWeights::default(),
            w_com: DEFAULT_W_COM,
            cost: CostModel::Paper,
            threshold_rule: ThresholdRule::Peak,
            w_threshold: PITCH_RATE_THRESHOLD,
            j_com_max: None,
            np_range: (NP_MIN, NP_MAX),
            nc_range: (NC_MIN, NC_MAX),
        }
    }
}

fn setting_err(field: &'static str, value: impl std::fmt::Debug, reason: &str) -> TuningError {
    TuningError::InvalidSetting {
        field,
        value: format!("{value:?}"),
        reason: reason.to_string(),
    }
}

impl TuningSettings {
    /// Check every setting; the error names the first bad one.
    ///
    /// # Errors
    /// [`TuningError::InvalidSetting`].
    pub fn validate(&self) -> Result<(), TuningError> {
        let (lo, hi) = self.np_range;
        if lo < NP_MIN || hi > NP_MAX || lo > hi {
            return Err(setting_err(
                "np_range",
                self.np_range,
                &format!("must satisfy {NP_MIN} ≤ lower ≤ upper ≤ {NP_MAX}"),
            ));
        }
        let (clo, chi) = self.nc_range;
        if clo < NC_MIN || chi > NC_MAX || clo > chi {
            return Err(setting_err(
                "nc_range",
                self.nc_range,
                &format!("must satisfy {NC_MIN} ≤ lower ≤ upper ≤ {NC_MAX}"),
            ));
        }
        if clo > hi {
            return Err(setting_err(
                "nc_range",
                self.nc_range,
                "no pair with Nc ≤ Np: the smallest Nc exceeds the largest Np",
            ));
        }
        if !(self.w_com.is_finite() && self.w_com >= 0.0) {
            return Err(setting_err("w_com", self.w_com, "must be finite and ≥ 0"));
        }
        for (i, w) in self.weights.as_array().iter().enumerate() {
            if !(w.is_finite() && *w >= 0.0) {
                return Err(setting_err(
                    "weights",
                    (i, w),
                    "every eq. 17 weight must be finite and ≥ 0",
                ));
            }
        }
        if !(self.w_threshold.is_finite() && self.w_threshold > 0.0) {
            return Err(setting_err(
                "w_threshold",
                self.w_threshold,
                "must be finite and > 0",
            ));
        }
        if let ThresholdRule::TimeFraction(f) = self.threshold_rule {
            if !(0.0..1.0).contains(&f) {
                return Err(setting_err(
                    "threshold_rule",
                    f,
                    "fraction must be in [0, 1)",
                ));
            }
        }
        if let Some(m) = self.j_com_max {
            if !(m.is_finite() && m > 0.0) {
                return Err(setting_err("j_com_max", m, "must be finite and > 0"));
            }
            // eq. 18 increases in Np and Nc, so its minimum over the pairs with Nc ≤ Np is at
            // the smallest Nc and the smallest Np ≥ that Nc.
            let (np, nc) = (lo.max(clo), clo);
            let least = j_com_paper(np, nc);
            if m < least {
                return Err(setting_err(
                    "j_com_max",
                    m,
                    &format!(
                        "below the smallest J_com of the search space, J_com({np}, {nc}) = \
                         {least:.3}: no pair would be feasible"
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The paper's fitted computational cost, eq. 18.
///
/// ```
/// let j = mca_tuning::tuning::j_com_paper(300, 3);
/// assert!((j - (9.0 + 0.351 + 48.6 + 2.52)).abs() < 1e-9);
/// ```
pub fn j_com_paper(np: usize, nc: usize) -> f64 {
    let (p, c) = (np as f64, nc as f64);
    0.03 * p + 0.039 * c * c + 0.00054 * p * p + 0.0028 * p * c
}

/// Why a candidate was rejected.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[non_exhaustive]
pub enum Rejection {
    /// The eq. 18 cost exceeds the optional bound (decided before simulating).
    ComputationalBound {
        /// `J_com(Np, Nc)` of eq. 18.
        j_com: f64,
        /// The bound.
        max: f64,
    },
    /// The platform left the workspace.
    Workspace {
        /// Sample index.
        step: usize,
        /// Its time (s).
        t: f64,
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// The sensed pitch-rate error exceeds the perception threshold.
    Threshold {
        /// The rule (`"peak"`, `"rms"`, ...).
        rule: String,
        /// Sample at which rejection became certain.
        step: usize,
        /// The statistic at that point (rad/s for peak/RMS, fraction for time-fraction).
        value: f64,
        /// The threshold it is compared with.
        threshold: f64,
    },
    /// The evaluation was interrupted (Ctrl-C); never a real verdict.
    Interrupted,
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::ComputationalBound { j_com, max } => {
                write!(f, "J_com = {j_com:.1} > Max = {max}")
            }
            Rejection::Workspace {
                step,
                t,
                what,
                value,
                limit,
            } => write!(
                f,
                "leaves the workspace at step {step} (t = {t:.2} s): |{what}| = {value:.4} > {limit}"
            ),
            Rejection::Threshold {
                rule,
                step,
                value,
                threshold,
            } => write!(
                f,
                "sensed pitch-rate error above the perception threshold ({rule}, certain at step \
                 {step}): {value:.4} > {threshold:.4}"
            ),
            Rejection::Interrupted => write!(f, "interrupted"),
        }
    }
}

/// The fitness of an accepted candidate, term by term.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Breakdown {
    /// Prediction horizon.
    pub np: usize,
    /// Control horizon.
    pub nc: usize,
    /// Unweighted eq. 17 integrals.
    pub terms: JmcaTerms,
    /// `J_MCA` (eq. 17).
    pub j_mca: f64,
    /// `J_com` (eq. 18, or the measured median step time in µs).
    pub j_com: f64,
    /// `J = J_MCA + w_com·J_com` (eq. 16).
    pub fitness: f64,
    /// RMS of the sensed pitch-rate error (rad/s).
    pub rms_w_error: f64,
    /// Peak of the sensed pitch-rate error (rad/s).
    pub peak_w_error: f64,
    /// Median controller step time (µs) of this run.
    pub median_step_us: f64,
    /// Controller set-up time (ms).
    pub setup_ms: f64,
}

/// The verdict on one candidate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Assessment {
    /// Accepted, with its fitness.
    Accepted(Breakdown),
    /// Rejected.
    Rejected {
        /// Why.
        rejection: Rejection,
        /// Samples simulated before the verdict (0 for the `J_com` bound).
        steps_simulated: usize,
    },
}

impl Assessment {
    /// The fitness, if accepted.
    pub fn fitness(&self) -> Option<f64> {
        match self {
            Assessment::Accepted(b) => Some(b.fitness),
            Assessment::Rejected { .. } => None,
        }
    }
}

/// The horizon-tuning problem: integer `(Np, Nc)` with `Nc ≤ Np`, fitness eq. 16.
///
/// Cheap to share between threads (`Sync`); each evaluation builds its own controller.
#[derive(Debug)]
pub struct HorizonProblem {
    cfg: ValidatedConfig,
    scenario: ChannelDrive,
    settings: TuningSettings,
    closed_loop: ClosedLoop,
    w_ref: Vec<f64>,
    interrupt: Option<Arc<AtomicBool>>,
}

/// Statistics of the neutral platform (no motion) on a scenario: its sensed pitch-rate error is
/// the reference itself.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NeutralCheck {
    /// RMS of `ω̂_ref` (rad/s).
    pub rms_w_error: f64,
    /// Peak of `|ω̂_ref|` (rad/s).
    pub peak_w_error: f64,
    /// Whether the neutral platform itself would be rejected by the threshold rule.
    pub rejected: bool,
}

impl HorizonProblem {
    /// The tuning problem for a base configuration (everything but the horizons), a scenario and
    /// the fitness settings.
    ///
    /// # Errors
    /// Invalid settings ([`TuningError::InvalidSetting`]); a scenario whose `dt` differs from
    /// the configuration's, or which is too short; the `preview` reference mode (not supported
    /// by the tuner's closed loop); and a scenario on which **even the neutral platform** (no
    /// motion at all) fails the perception-threshold rule ([`TuningError::UnusableScenario`]):
    /// there, the rejection rule measures the scenario rather than the horizons — scale the
    /// scenario down (`[scaling]`) or choose another [`ThresholdRule`].
    pub fn new(
        cfg: &ValidatedConfig,
        scenario: ChannelDrive,
        settings: TuningSettings,
    ) -> Result<Self, TuningError> {
        settings.validate()?;
        if (scenario.dt() - cfg.dt()).abs() > 1e-12 * cfg.dt().max(1.0) {
            return Err(TuningError::UnusableScenario {
                scenario: scenario.name().to_string(),
                reason: format!(
                    "its dt = {} differs from the configuration's dt = {}",
                    scenario.dt(),
                    cfg.dt()
                ),
            });
        }
        if scenario.len() < 2 {
            return Err(TuningError::UnusableScenario {
                scenario: scenario.name().to_string(),
                reason: "fewer than 2 samples".into(),
            });
        }
        if cfg.reference() == ReferenceMode::Preview {
            return Err(setting_err(
                "reference",
                "preview",
                "the tuner runs the causal `constant` reference mode only",
            ));
        }
        let closed_loop = ClosedLoop::from_config(cfg)?;
        // The reference of the closed loop's recorder (same models, scaling and plausibility
        // bounds), for the neutral-platform check.
        let (_, w_ref) =
            reference_sequence_with(&scenario, &cfg.models(), *cfg.scaling(), *cfg.plausible())?;
        let problem = Self {
            cfg: cfg.clone(),
            scenario,
            settings,
            closed_loop,
            w_ref,
            interrupt: None,
        };
        let neutral = problem.neutral_check();
        if neutral.rejected {
            return Err(TuningError::UnusableScenario {
                scenario: problem.scenario.name().to_string(),
                reason: format!(
                    "even the neutral platform (no motion) fails the perception-threshold rule \
                     ({}): RMS |ω̂_ref| = {:.4} rad/s, peak {:.4} rad/s, threshold {:.4} rad/s",
                    problem.settings.threshold_rule.label(),
                    neutral.rms_w_error,
                    neutral.peak_w_error,
                    problem.settings.w_threshold
                ),
            });
        }
        Ok(problem)
    }

    /// Make evaluations return [`Rejection::Interrupted`] as soon as `flag` is set (checked
    /// before the controller set-up and every 100 samples). Results obtained after the flag is
    /// set must be discarded (the remaining iterations of an interrupted run then cost only the
    /// optimiser's bookkeeping).
    pub fn with_interrupt(mut self, flag: Arc<AtomicBool>) -> Self {
        self.interrupt = Some(flag);
        self
    }

    fn interrupted(&self) -> bool {
        self.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// The fitness settings.
    pub fn settings(&self) -> &TuningSettings {
        &self.settings
    }
    /// The base configuration.
    pub fn config(&self) -> &ValidatedConfig {
        &self.cfg
    }
    /// The scenario.
    pub fn scenario(&self) -> &ChannelDrive {
        &self.scenario
    }

    /// The neutral platform's threshold statistics (see [`HorizonProblem::new`]).
    pub fn neutral_check(&self) -> NeutralCheck {
        let n = self.w_ref.len();
        let mut sum = 0.0;
        let mut peak = 0.0f64;
        let mut above = 0usize;
        let thr = self.settings.w_threshold;
        for &w in &self.w_ref {
            sum += w * w;
            peak = peak.max(w.abs());
            above += usize::from(w.abs() > thr);
        }
        let rms = (sum / n as f64).sqrt();
        let rejected = match self.settings.threshold_rule {
            ThresholdRule::Peak => peak > thr,
            ThresholdRule::Rms => rms > thr,
            ThresholdRule::TimeFraction(f) => above as f64 > f * n as f64,
            ThresholdRule::Off => false,
        };
        NeutralCheck {
            rms_w_error: rms,
            peak_w_error: peak,
            rejected,
        }
    }

    /// The checked, validated configuration of a candidate.
    ///
    /// # Errors
    /// A pair outside the search ranges or with `Nc > Np`.
    pub fn candidate_config(&self, np: usize, nc: usize) -> Result<ValidatedConfig, TuningError> {
        let s = &self.settings;
        if np < s.np_range.0 || np > s.np_range.1 {
            return Err(setting_err(
                "np",
                np,
                &format!("outside the search range {:?}", s.np_range),
            ));
        }
        if nc < s.nc_range.0 || nc > s.nc_range.1 || nc > np {
            return Err(setting_err(
                "nc",
                nc,
                &format!(
                    "outside the search range {:?} or above Np = {np}",
                    s.nc_range
                ),
            ));
        }
        Ok(self.cfg.with_horizons(np, nc)?)
    }

    /// The `J_com ≤ Max` test (eq. 18, [`TuningSettings::j_com_max`]): the rejection if the
    /// pair exceeds the bound. This is the problem's cheap constraint
    /// ([`Problem::cheap_feasible`]), decided without simulating.
    pub fn computational_bound(&self, np: usize, nc: usize) -> Option<Rejection> {
        let max = self.settings.j_com_max?;
        let j_com = j_com_paper(np, nc);
        (j_com > max).then_some(Rejection::ComputationalBound { j_com, max })
    }

    /// Evaluate one candidate: the closed-loop run with early abort, eq. 16–18.
    ///
    /// # Errors
    /// An invalid pair, or a failure of the controller (not a rejection).
    pub fn assess(&self, np: usize, nc: usize) -> Result<Assessment, TuningError> {
        let cfg = self.candidate_config(np, nc)?;
        let j_com_eq18 = j_com_paper(np, nc);
        if let Some(rejection) = self.computational_bound(np, nc) {
            return Ok(Assessment::Rejected {
                rejection,
                steps_simulated: 0,
            });
        }
        if self.interrupted() {
            return Ok(Assessment::Rejected {
                rejection: Rejection::Interrupted,
                steps_simulated: 0,
            });
        }
        let start = Instant::now();
        let mut mpc = MpcCueing::new(&cfg)?;
        let setup_ms = start.elapsed().as_secs_f64() * 1e3;
        mpc.reset();
        let limits = *cfg.limits();
        let dt = cfg.dt();
        let n = self.scenario.len();
        let mut watch =
            ThresholdWatch::new(self.settings.threshold_rule, self.settings.w_threshold, n);
        let measure = self.settings.cost == CostModel::Measured;
        // The plant is simulated by the runner's closed loop; the verdict reads its rows.
        let mut rec = self.closed_loop.recorder(mpc.name(), n)?;
        let mut sums = [0.0f64; 9];
        for k in 0..n {
            if k % 100 == 0 && self.interrupted() {
                return Ok(Assessment::Rejected {
                    rejection: Rejection::Interrupted,
                    steps_simulated: k,
                });
            }
            let s = self.scenario.sample(k);
            let t0 = measure.then(Instant::now);
            let cmd = mpc.step(&s)?;
            let us = t0.map_or(0.0, |t0| t0.elapsed().as_secs_f64() * 1e6);
            rec.record(&s, cmd, mpc.diagnostics(), us, mpc.name())?;
            let row = Row::of(rec.trajectory(), k);
            if let Some(rejection) = workspace_violation(rec.trajectory(), k, &limits) {
                return Ok(Assessment::Rejected {
                    rejection,
                    steps_simulated: k + 1,
                });
            }
            let ew = row.e_w;
            let [x, v, theta] = row.states;
            let e = [
                row.e_f, ew, x, v, theta, row.u[1], row.u[0], row.alpha, row.jerk,
            ];
            for (acc, v) in sums.iter_mut().zip(e) {
                *acc += v * v;
            }
            if let Some(rejection) = watch.step(ew, sums[1], k) {
                return Ok(Assessment::Rejected {
                    rejection,
                    steps_simulated: k + 1,
                });
            }
        }
        let terms = JmcaTerms::from_sums(&sums, dt);
        let median_step_us = if measure {
            TimingStats::from_samples(&rec.trajectory().step_us).median
        } else {
            f64::NAN
        };
        let j_com = match self.settings.cost {
            CostModel::Paper => j_com_eq18,
            CostModel::Measured => median_step_us,
        };
        let j_mca = terms.weighted(&self.settings.weights);
        Ok(Assessment::Accepted(Breakdown {
            np,
            nc,
            terms,
            j_mca,
            j_com,
            fitness: j_mca + self.settings.w_com * j_com,
            rms_w_error: (sums[1] / n as f64).sqrt(),
            peak_w_error: watch.peak,
            median_step_us,
            setup_ms,
        }))
    }
}

/// Row `k` of a closed-loop trajectory, with the pitch acceleration `α = Δω_θ/dt` and the
/// surge jerk `Δa_x/dt` (the first command counted from rest, as in [`mca_cueing::Metrics`]).
struct Row {
    /// `[a_x, ω_θ]`.
    u: [f64; 2],
    /// `[x, v, θ]`.
    states: [f64; 3],
    /// `f̂ − f̂_ref`.
    e_f: f64,
    /// `ω̂ − ω̂_ref`.
    e_w: f64,
    alpha: f64,
    jerk: f64,
}

impl Row {
    fn of(tr: &Trajectory, k: usize) -> Self {
        let u = [tr.a_x_cmd[k], tr.w_pitch_cmd[k]];
        let prev = if k == 0 {
            [0.0; 2]
        } else {
            [tr.a_x_cmd[k - 1], tr.w_pitch_cmd[k - 1]]
        };
        Self {
            u,
            states: [tr.x[k], tr.v[k], tr.theta[k]],
            e_f: tr.f_hat[k] - tr.f_hat_ref[k],
            e_w: tr.w_hat[k] - tr.w_hat_ref[k],
            alpha: (u[1] - prev[1]) / tr.dt,
            jerk: (u[0] - prev[0]) / tr.dt,
        }
    }
}

impl From<WorkspaceViolation> for Rejection {
    fn from(v: WorkspaceViolation) -> Self {
        Rejection::Workspace {
            step: v.step,
            t: v.t,
            what: v.what,
            value: v.value,
            limit: v.limit,
        }
    }
}

/// The workspace test of row `k` of a closed-loop trajectory: the first quantity outside its
/// limit, if any, as a [`Rejection::Workspace`].
///
/// This is [`mca_cueing::metrics::workspace_violation`], the rule of
/// [`mca_cueing::Metrics::workspace_violations`]: the platform states `x, v, θ`,
/// the commands `a_x, ω_θ`, the pitch acceleration `|Δω_θ|/dt` and, when
/// [`Limits::jerk_max`](mca_cueing::config::Limits::jerk_max) is set, the surge jerk `|Δa_x|/dt`
/// (both counted from rest) against their limits with the relative tolerance `10⁻⁹` (plus
/// `10⁻¹²`); a `NaN` is outside.
pub fn workspace_violation(tr: &Trajectory, k: usize, limits: &Limits) -> Option<Rejection> {
    mca_cueing::metrics::workspace_violation(tr, k, limits).map(Rejection::from)
}

impl Problem for HorizonProblem {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let s = &self.settings;
        (
            vec![s.np_range.0 as f64, s.nc_range.0 as f64],
            vec![s.np_range.1 as f64, s.nc_range.1 as f64],
        )
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        Some(vec![true, true])
    }
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        // Nc − Np ≤ 0.
        vec![LinearConstraint::less_equal(2, 1, 0)]
    }
    /// The `J_com ≤ Max` bound ([`HorizonProblem::computational_bound`]); always `true`
    /// without a bound.
    fn cheap_feasible(&self, x: &[f64]) -> bool {
        let (np, nc) = (x[0].round(), x[1].round());
        // The optimisers only ask about points of the (integer, non-negative) box.
        self.computational_bound(np as usize, nc as usize).is_none()
    }
    fn describe_cheap_constraints(&self) -> String {
        match self.settings.j_com_max {
            Some(max) => format!("J_com(Np, Nc) ≤ {max} (eq. 18)"),
            None => "none (no J_com bound)".into(),
        }
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let (np, nc) = (x[0].round(), x[1].round());
        if !(np.is_finite() && nc.is_finite() && np >= 0.0 && nc >= 0.0) {
            return Evaluation::Rejected {
                reason: format!("not a horizon pair: {x:?}"),
            };
        }
        match self.assess(np as usize, nc as usize) {
            Ok(Assessment::Accepted(b)) => Evaluation::Fitness(b.fitness),
            Ok(Assessment::Rejected { rejection, .. }) => Evaluation::Rejected {
                reason: rejection.to_string(),
            },
            // A controller failure is not a verdict on the horizons, but the optimiser must not
            // pick the point: reject it, naming the error.
            Err(e) => Evaluation::Rejected {
                reason: format!("evaluation failed: {e}"),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trajectory of `rows` (`[a_x, ω_θ]` commands, `[x, v, θ]` states) at dt = 0.01 s.
    fn rows(rows: &[([f64; 2], [f64; 3])]) -> Trajectory {
        let mut tr = Trajectory::with_capacity("test", 0.01, rows.len());
        for (k, (u, x)) in rows.iter().enumerate() {
            tr.push_row(k as f64 * 0.01, *u, [0.0; 2], [0.0; 2], *x);
        }
        tr
    }

    #[test]
    fn workspace_violation_names_the_first_violation() {
        let l = Limits::paper();
        let rest = ([0.0; 2], [0.0; 3]);
        let tr = rows(&[rest; 4]);
        assert_eq!(workspace_violation(&tr, 3, &l), None);
        // At the limit (within the relative tolerance) is inside.
        let tr = rows(&[
            rest,
            rest,
            rest,
            ([0.0; 2], [l.translation_max * (1.0 + 1e-10), 0.0, 0.0]),
        ]);
        assert_eq!(workspace_violation(&tr, 3, &l), None);
        let tr = rows(&[rest, rest, rest, ([0.0; 2], [-0.1501, 0.0, 0.0])]);
        match workspace_violation(&tr, 3, &l) {
            Some(Rejection::Workspace {
                step: 3,
                what: "x",
                value,
                limit,
                t,
            }) => assert!(value > limit && (t - 0.03).abs() < 1e-15),
            other => panic!("{other:?}"),
        }
        // α = Δω_θ/dt from rest: 1.01·α_max·dt in one step of dt = 0.01 s.
        for (u, what) in [
            ([1.003 * l.acceleration_max, 0.0], "a_x"),
            ([0.0, -1.02 * l.rotation_rate_max], "w_pitch"),
            ([0.0, 1.01 * l.rotation_acceleration_max * 0.01], "alpha"),
            ([0.0, f64::NAN], "w_pitch"),
        ] {
            match workspace_violation(&rows(&[(u, [0.0; 3])]), 0, &l) {
                Some(Rejection::Workspace { what: w, .. }) => assert_eq!(w, what),
                other => panic!("{other:?}"),
            }
        }
        // The jerk counts only with a jerk limit (as in `Metrics::compute`).
        let tr = rows(&[rest, ([1.0, 0.0], [0.0; 3])]);
        assert_eq!(workspace_violation(&tr, 1, &l), None);
        let jerky = Limits {
            jerk_max: Some(50.0),
            ..l
        };
        match workspace_violation(&tr, 1, &jerky) {
            Some(Rejection::Workspace {
                what: "jerk",
                value,
                limit,
                ..
            }) => assert!((value - 100.0).abs() < 1e-9 && limit == 50.0),
            other => panic!("{other:?}"),
        }
        let tr = rows(&[
            rest,
            rest,
            rest,
            rest,
            rest,
            rest,
            rest,
            ([0.0; 2], [0.0, 0.0, 0.2]),
        ]);
        let r = workspace_violation(&tr, 7, &l).unwrap();
        assert!(r.to_string().contains("theta") && r.to_string().contains("step 7"));
    }

    #[test]
    fn threshold_rules_parse_from_their_names() {
        let p = |s: &str| s.parse::<ThresholdRule>();
        assert_eq!(p("peak"), Ok(ThresholdRule::Peak));
        assert_eq!(p("rms"), Ok(ThresholdRule::Rms));
        assert_eq!(p("off"), Ok(ThresholdRule::Off));
        assert_eq!(
            p("time-fraction=0.25"),
            Ok(ThresholdRule::TimeFraction(0.25))
        );
        for bad in [
            "",
            "Peak",
            "time-fraction",
            "time-fraction=",
            "time-fraction=nan",
        ] {
            assert!(p(bad).is_err(), "{bad:?}");
        }
        // Out of range is the settings' check, naming the field.
        let s = TuningSettings {
            threshold_rule: p("time-fraction=1").unwrap(),
            ..TuningSettings::default()
        };
        assert!(
            s.validate()
                .unwrap_err()
                .to_string()
                .contains("threshold_rule")
        );
    }

    #[test]
    fn eq18_and_settings() {
        assert!((j_com_paper(570, 18) - (17.1 + 12.636 + 175.446 + 28.728)).abs() < 1e-9);
        assert!(TuningSettings::default().validate().is_ok());
        let bad = TuningSettings {
            threshold_rule: ThresholdRule::TimeFraction(1.5),
            ..TuningSettings::default()
        };
        assert!(bad.validate().is_err());
        let bad = TuningSettings {
            j_com_max: Some(-1.0),
            ..TuningSettings::default()
        };
        assert!(bad.validate().is_err());
        // The smallest J_com of the default space is J_com(5, 2) = 0.3475: a bound below it
        // leaves no feasible pair; at it, exactly one.
        let least = j_com_paper(NP_MIN, NC_MIN);
        assert!((least - (0.15 + 0.156 + 0.0135 + 0.028)).abs() < 1e-12);
        for (max, ok) in [(least * 0.999, false), (least, true)] {
            let s = TuningSettings {
                j_com_max: Some(max),
                ..TuningSettings::default()
            };
            match s.validate() {
                Ok(()) => assert!(ok),
                Err(TuningError::InvalidSetting { field, reason, .. }) => {
                    assert!(
                        !ok && field == "j_com_max" && reason.contains("smallest"),
                        "{reason}"
                    );
                }
                Err(e) => panic!("{e}"),
            }
        }
        // With Nc ≥ 30 > Np's lower end the smallest pair is (30, 30).
        let s = TuningSettings {
            np_range: (5, 100),
            nc_range: (30, 40),
            j_com_max: Some(j_com_paper(30, 30) - 1e-9),
            ..TuningSettings::default()
        };
        assert!(s.validate().is_err());
    }
}
