//! Tuning the cueing controller itself — its weights, predictor and horizons, or the washout's
//! filters — for perceptual fidelity over several drives.
//!
//! The paper tuned its MPC weights by trial and error and tuned only the horizons with the BOA
//! and the GA ([`crate::tuning`]). Here any set of configuration fields is a search variable
//! ([`Param`], e.g. `weights.w_tilt` on a log scale, `decay_tau_w`, `np`), and a candidate is
//! judged on a set of **training drives** at once, never on the drives it is compared on.
//!
//! # The objective
//!
//! For candidate `c` and training drive `d` the closed loop ([`mca_cueing::run_closed_loop`], the
//! same plant, reference and metrics as every comparison) gives the RMSE of the sensed specific
//! force `E_f(c, d)`, of the sensed pitch rate `E_ω(c, d)`, and the time `T_>(c, d)` with the
//! sensed pitch-rate error above the 3.6 °/s perception threshold. Each error is **normalised
//! per drive by the default classical washout's** on the same drive and the same platform (the
//! MPC base's `dt`, plant and limits; computed once, when the problem is built), so every drive
//! weighs the same and `1` means "as good as the washout":
//!
//! ```text
//! e_f(c) = (1/D) Σ_d E_f(c, d) / E_f(washout, d)
//! e_ω(c) = (1/D) Σ_d E_ω(c, d) / E_ω(washout, d) + λ · (1/D) Σ_d T_>(c, d) / T(d)
//! J(c)   = e_f(c) + e_ω(c)                                 (single objective, BOA / GA)
//! ```
//!
//! or, with [`Objective::Worst`], the worst normalised error over drives and sensations,
//! `J(c) = max_d max(E_f(c,d)/E_f(washout,d), E_ω(c,d)/E_ω(washout,d) + λ·T_>(c,d)/T(d),
//! 1 + ΔCC_f(c,d), 1 + ΔCC_ω(c,d))`, `ΔCC = max(0, CC(washout) − CC(c))`, the RMSE ratios
//! raised by a margin `m` if asked ([`FidelitySettings::margin`]); with
//! [`Objective::WorstMean`], the mean of that worst drive term and the drive terms' average
//! (`J = ½(max_d s(d) + mean_d s(d))`, so that among candidates that tie on the hardest drive the
//! one better on the others wins). The normalising washout can
//! be another one ([`FidelitySettings::normalise_by`], e.g. the washout tuned on the same
//! drives), or the better of that one and the default per drive and sensation (lower RMSE,
//! higher CC: [`FidelitySettings::best_of_default`], both bars at once)
//! (`J < 1`: better than the washout in both RMSEs on every training drive), with `λ` = [`FidelitySettings::lambda_above`] (default 10: one percent of the drive above
//! the threshold costs as much as a 10 % larger pitch-rate error). The multi-objective form is
//! the pair `(e_f, e_ω)` ([`FidelityProblem::objectives`], for NSGA-II).
//!
//! **Error measure.** `E` is the RMSE by default; with [`ErrorMeasure::Perceptual`] it is the
//! perceptual RMS of [`mca_cueing::metrics::perceptual_error`] — an error below the channel's
//! perception threshold counts a quarter, the part above it fully — for both the candidate and
//! its normalising washout, so that errors a rider cannot feel (left-out vibration, sub-threshold
//! tilt) weigh less than false or missing cues. The correlation terms are unchanged.
//!
//! **Rejection.** A candidate whose run on any training drive leaves the workspace
//! (`Metrics::workspace_violations`), puts a leg outside its stroke, needs the MPC's infeasible
//! fallback (`infeasible_steps`) or the safety envelope (`envelope_steps`) is rejected: a tuned
//! controller must be safe by itself, not by its safety net. So is one whose configuration does
//! not validate (e.g. `Nc > Np`).
//!
//! The search space on a cueing channel — which variable acts on which channel, the
//! parameters of the targets on a channel, `mca tune`'s `--range`, `--span` and horizon
//! bounds — is [`space`].
//!
//! ```
//! use mca_tuning::fidelity::{Candidate, FidelityProblem, FidelitySettings, Param};
//! use mca_cueing::{Channel, CueingConfig, Recording};
//! let drive = Recording::builtin(0.01)?.channel(Channel::Longitudinal)?.truncated(400)?;
//! let base = Candidate::Mpc(CueingConfig { np: 60, nc: 3, ..CueingConfig::default() });
//! let params = vec![Param::log("weights.rotation_rate", 1e-1, 1e3)];
//! let p = FidelityProblem::new(base, params, vec![drive], FidelitySettings::default())?;
//! let score = p.score(&[2.0])?; // w_pitch = 10^2
//! assert!(score.accepted() && score.e_f > 0.0 && score.e_w > 0.0);
//! # Ok::<(), mca_tuning::TuningError>(())
//! ```

use crate::comparison::Sense;
use crate::error::TuningError;
use mca_cueing::channel_drive::ChannelDrive;
use mca_cueing::config::{CueingConfig, PlatformConfig, ReferenceMode, ValidatedPlatform};
use mca_cueing::config::{ValidatedWashout, WashoutConfig};
use mca_cueing::controller::{CueingTemplate, MpcCueing};
use mca_cueing::error::CueingError;
use mca_cueing::metrics::Metrics;
use mca_cueing::runner::run_closed_loop;
use mca_cueing::runner::simulate_washout;
use mca_metaheuristics::{Evaluation, MultiObjectiveProblem, Problem, Rejection};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

pub mod space;
pub use space::{
    ChannelParams, ChannelPart, HorizonBounds, ParamRange, acts_on, apply_span, needs,
    target_params_on,
};

/// The MPC search variable an older name means (`"weights.w_pitch"` → `"weights.rotation_rate"`,
/// `"pitch_target_tau"` → `"rotation_target_tau"`: [`mca_cueing::config::OLD_KEYS`] but the
/// limits, none of which an MPC tuning searches); every other name as it is (the washout's
/// `"limits.w_max"` among them).
pub fn param_name(name: &str) -> &str {
    if name.starts_with("limits.") {
        name
    } else {
        mca_cueing::config::current_key(name)
    }
}

/// One search variable: a configuration field (dotted TOML path) and its range. A log-scaled
/// parameter is searched as `log10(value)` in `[log10(lo), log10(hi)]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Param {
    /// Dotted field path, e.g. `"weights.f_hat"`, `"limits.tilt_rate_max"`, `"np"`, or for the
    /// washout `"tilt.rate_max"` ([`Candidate::set`] lists them).
    pub name: String,
    /// Lower bound of the value.
    pub lo: f64,
    /// Upper bound of the value.
    pub hi: f64,
    /// Searched on a log scale.
    pub log: bool,
    /// An integer field (`np`, `nc`, filter orders).
    pub integer: bool,
}

impl Param {
    /// A linearly searched real parameter.
    pub fn linear(name: &str, lo: f64, hi: f64) -> Self {
        Self {
            name: name.into(),
            lo,
            hi,
            log: false,
            integer: false,
        }
    }
    /// A log-scaled real parameter (`0 < lo < hi`).
    pub fn log(name: &str, lo: f64, hi: f64) -> Self {
        Self {
            log: true,
            ..Self::linear(name, lo, hi)
        }
    }
    /// An integer parameter.
    pub fn integer(name: &str, lo: usize, hi: usize) -> Self {
        Self {
            integer: true,
            ..Self::linear(name, lo as f64, hi as f64)
        }
    }
    /// The search bounds (log10 of the value bounds for a log parameter).
    pub fn search_bounds(&self) -> (f64, f64) {
        if self.log {
            (self.lo.log10(), self.hi.log10())
        } else {
            (self.lo, self.hi)
        }
    }
    /// The same parameter searched only near `value` (a local refinement): a log parameter in
    /// `[value/10^span, value·10^span]`, a linear one in `value ± span·(hi − lo)/2`, each
    /// intersected with the parameter's own range (a `value` outside it is clamped into it
    /// first). Integers keep whole bounds.
    pub fn around(&self, value: f64, span: f64) -> Self {
        let v = value.clamp(self.lo, self.hi);
        let (lo, hi) = if self.log {
            (v / 10f64.powf(span), v * 10f64.powf(span))
        } else {
            let h = span * (self.hi - self.lo) / 2.0;
            (v - h, v + h)
        };
        let (mut lo, mut hi) = (lo.max(self.lo), hi.min(self.hi));
        if self.integer {
            lo = lo.floor().max(self.lo);
            hi = hi.ceil().min(self.hi);
        }
        Self {
            lo,
            hi,
            ..self.clone()
        }
    }
    /// The field value of a search coordinate.
    pub fn value(&self, x: f64) -> f64 {
        if self.log {
            10f64.powf(x)
        } else if self.integer {
            x.round()
        } else {
            x
        }
    }
    fn validate(&self) -> Result<(), TuningError> {
        let ok = self.lo.is_finite()
            && self.hi.is_finite()
            && self.lo <= self.hi
            && (!self.log || self.lo > 0.0)
            && (!self.integer || (self.lo >= 0.0 && !self.log));
        if ok {
            Ok(())
        } else {
            Err(TuningError::InvalidSetting {
                field: "param",
                value: format!(
                    "{} in [{}, {}] (log: {})",
                    self.name, self.lo, self.hi, self.log
                ),
                reason: "bounds must be finite with lo ≤ hi (lo > 0 on a log scale; integers ≥ 0, \
                         not log)"
                    .into(),
            })
        }
    }
}

/// A tunable field of a [`Candidate`] ([`Candidate::slot`]).
enum Slot<'a> {
    /// A real field.
    Real(&'a mut f64),
    /// An optional real field; setting it switches it on.
    Optional(&'a mut Option<f64>),
    /// A count (`np`, `nc`); a value is rounded to the nearest non-negative integer.
    Count(&'a mut usize),
}

/// What is tuned: an MPC cueing configuration or a classical washout configuration (with the
/// platform it runs on), with its base values for every field that is not a search variable.
#[derive(Clone, Debug, PartialEq)]
#[allow(
    clippy::large_enum_variant,
    reason = "one value per tuning candidate, built and read outside the closed loop"
)]
pub enum Candidate {
    /// The MPC cueing controller ([`mca_cueing::MpcCueing`]).
    Mpc(CueingConfig),
    /// The classical washout ([`mca_cueing::Washout`]) in the closed loop of `platform`, with
    /// the washout's scaling and plausibility bounds ([`Candidate::washout`]: the preset).
    Washout {
        /// The washout's configuration (what is tuned and written).
        washout: WashoutConfig,
        /// Its `dt`, plant and limits; `None`: its channel's preset ([`PlatformConfig::preset`]).
        platform: Option<PlatformConfig>,
    },
}

impl Candidate {
    /// The washout `w` on its channel's preset platform ([`PlatformConfig::preset`]: Table I's
    /// limits for the longitudinal channel alone, the 6-DoF default's box for the others).
    pub fn washout(w: WashoutConfig) -> Self {
        Candidate::Washout {
            washout: w,
            platform: None,
        }
    }

    /// The cueing channel the candidate is configured for.
    pub fn channel(&self) -> mca_cueing::Channel {
        match self {
            Candidate::Mpc(c) => c.channel,
            Candidate::Washout { washout, .. } => washout.channel,
        }
    }

    /// The platform a washout is run on next to this candidate (its normaliser, the washout
    /// points of its tuning): an MPC's own, a washout's own; `None`: the channel's preset.
    pub fn washout_platform(&self) -> Option<PlatformConfig> {
        match self {
            Candidate::Mpc(c) => Some(c.platform()),
            Candidate::Washout { platform, .. } => platform.clone(),
        }
    }

    /// Per drive, its name, the samples the candidate's plausibility guard clips or holds in
    /// it, and its length (for the exit status of implausible input).
    pub fn implausible_samples(&self, drives: &[ChannelDrive]) -> Vec<(String, usize, usize)> {
        drives
            .iter()
            .map(|s| {
                let n = self.plausible().implausible_samples(s);
                (s.name().to_string(), n, s.len())
            })
            .collect()
    }

    /// The field a dotted path names: the one list of tunable fields behind
    /// [`Candidate::set`] and [`Candidate::get`].
    fn slot(&mut self, name: &str) -> Option<Slot<'_>> {
        Some(match self {
            Candidate::Mpc(c) => {
                let w = &mut c.weights;
                match param_name(name) {
                    "np" => Slot::Count(&mut c.np),
                    "nc" => Slot::Count(&mut c.nc),
                    "decay_tau" => Slot::Real(&mut c.decay_tau),
                    "decay_tau_w" => Slot::Optional(&mut c.decay_tau_w),
                    "rotation_target_tau" => Slot::Optional(&mut c.rotation_target_tau),
                    "excess_above" => Slot::Optional(&mut c.excess_above),
                    "excess_tau" => Slot::Real(&mut c.excess_tau),
                    "transient_hz" => Slot::Optional(&mut c.transient_hz),
                    "limits.tilt_rate_max" => Slot::Optional(&mut c.limits.tilt_rate_max),
                    "weights.f_hat" => Slot::Real(&mut w.f_hat),
                    "weights.w_hat" => Slot::Real(&mut w.w_hat),
                    "weights.translation" => Slot::Real(&mut w.translation),
                    "weights.velocity" => Slot::Real(&mut w.velocity),
                    "weights.rotation" => Slot::Real(&mut w.rotation),
                    "weights.acceleration" => Slot::Real(&mut w.acceleration),
                    "weights.rotation_rate" => Slot::Real(&mut w.rotation_rate),
                    "weights.d_acceleration" => Slot::Real(&mut w.d_acceleration),
                    "weights.d_rotation_rate" => Slot::Real(&mut w.d_rotation_rate),
                    "weights.w_tilt" => Slot::Real(&mut w.w_tilt),
                    "weights.dw_tilt" => Slot::Real(&mut w.dw_tilt),
                    "weights.w_rot" => Slot::Real(&mut w.w_rot),
                    "washout_prior.lambda" => Slot::Real(&mut c.washout_prior.lambda),
                    _ => return None,
                }
            }
            Candidate::Washout { washout: c, .. } => Slot::Real(match name {
                "translational.omega_n" => &mut c.translational.omega_n,
                "translational.zeta" => &mut c.translational.zeta,
                "translational.omega_b" => &mut c.translational.omega_b,
                "tilt.omega_n" => &mut c.tilt.omega_n,
                "tilt.zeta" => &mut c.tilt.zeta,
                "tilt.rate_max" => &mut c.tilt.rate_max,
                "rotational.omega_n" => &mut c.rotational.omega_n,
                "rotational.zeta" => &mut c.rotational.zeta,
                "limits.f_max" => &mut c.limits.f_max,
                "limits.w_max" => &mut c.limits.w_max,
                _ => return None,
            }),
        })
    }

    /// Set one field by its dotted path (for the MPC, an older name as well: [`param_name`]).
    ///
    /// MPC: `np`, `nc`, `decay_tau`, `decay_tau_w`, `rotation_target_tau`, `excess_above`,
    /// `excess_tau`, `transient_hz`, `weights.{f_hat, w_hat, x, v, theta, a_x, w_pitch, da_x,
    /// dw_pitch, w_tilt, dw_tilt, w_rot}`, `limits.tilt_rate_max`, `washout_prior.lambda`.
    /// Washout: `translational.{omega_n, zeta, omega_b}`, `tilt.{omega_n, zeta, rate_max}`,
    /// `rotational.{omega_n, zeta}`, `limits.{f_max, w_max}`.
    ///
    /// # Errors
    /// [`CueingError::InvalidConfig`] naming an unknown field.
    pub fn set(&mut self, name: &str, v: f64) -> Result<(), CueingError> {
        match self.slot(name) {
            Some(Slot::Real(f)) => *f = v,
            Some(Slot::Optional(f)) => *f = Some(v),
            Some(Slot::Count(f)) => *f = v.round().max(0.0) as usize,
            None => {
                return Err(CueingError::InvalidConfig {
                    field: name.to_string(),
                    value: format!("{v:?}"),
                    reason: "not a tunable field".to_string(),
                });
            }
        }
        Ok(())
    }

    /// Read one field by its dotted path (the names of [`Candidate::set`]); `None` for an
    /// unknown field or an unset optional one (`decay_tau_w`, `limits.tilt_rate_max`).
    pub fn get(&self, name: &str) -> Option<f64> {
        match self.clone().slot(name)? {
            Slot::Real(f) => Some(*f),
            Slot::Optional(f) => *f,
            Slot::Count(f) => Some(*f as f64),
        }
    }

    /// The plausibility bounds of the candidate's input guard (not tuned: the same for every
    /// candidate of a base).
    pub fn plausible(&self) -> &mca_cueing::Plausibility {
        match self {
            Candidate::Mpc(c) => &c.plausible,
            Candidate::Washout { washout, .. } => &washout.plausible,
        }
    }

    /// The configuration as TOML, accepted as is by `mca simulate --config` (MPC) or
    /// `--washout-config` (washout; its platform is not written: the channel and the command
    /// that reads it imply it).
    pub fn to_toml_string(&self) -> String {
        match self {
            Candidate::Mpc(c) => c.to_toml_string(),
            Candidate::Washout { washout, .. } => washout.to_toml_string(),
        }
    }

    /// The configuration as TOML for a tuning of `channel`: without a channel (or for a
    /// washout) [`Candidate::to_toml_string`]; an MPC tuned on a channel of the 6-DoF controller
    /// is written as that channel's table of a 6-DoF configuration (`[lateral]`, `[lateral.…]`;
    /// `mca simulate --channels all --config` takes the other channels' defaults), checked to read back as the
    /// candidate.
    ///
    /// # Errors
    /// [`TuningError::Cueing`] if the table written does not read back as the candidate.
    pub fn to_toml_for(&self, channel: Option<mca_cueing::Channel>) -> Result<String, TuningError> {
        use mca_cueing::sixdof::SixDofConfig;
        let (Candidate::Mpc(cfg), Some(ch)) = (self, channel) else {
            return Ok(self.to_toml_string());
        };
        let mut six = SixDofConfig::default();
        *six.get_mut(ch) = cfg.clone();
        let (head, sub) = (format!("[{ch}]"), format!("[{ch}."));
        let mut out = format!(
            "# mca tune --channel {ch}: the tuned [{ch}] table of a 6-DoF configuration (mca \
             simulate --channels all --config;\n# the other channels take their defaults; the tables of several \
             channels' tunings can be joined)\n"
        );
        let mut keep = false;
        for line in six.to_toml_string().lines() {
            if line.starts_with('[') {
                keep = line == head || line.starts_with(&sub);
            }
            if keep {
                out.push_str(line);
                out.push('\n');
            }
        }
        let back = SixDofConfig::from_toml_str(&out)?;
        if back.get(ch) != cfg {
            return Err(TuningError::Cueing(CueingError::InvalidConfig {
                field: ch.name().into(),
                value: format!("[{ch}]"),
                reason: format!(
                    "the [{ch}] table written for the tuned configuration does not read back as it"
                ),
            }));
        }
        Ok(out)
    }

    /// Run the candidate over one drive through the common closed loop.
    pub fn run(&self, drive: &ChannelDrive) -> Result<Metrics, CueingError> {
        Ok(self.run_all(std::slice::from_ref(drive), None)?.remove(0))
    }

    /// Run the candidate over several drives (one controller set-up, from `template` if given:
    /// see [`CueingTemplate`]), stopping after the first drive for which `stop` is true.
    fn run_all_until(
        &self,
        drives: &[ChannelDrive],
        template: Option<&CueingTemplate>,
        mut stop: impl FnMut(&Metrics) -> bool,
    ) -> Result<Vec<Metrics>, CueingError> {
        let mut out = Vec::with_capacity(drives.len());
        match self {
            Candidate::Mpc(c) => {
                let cfg = c.validate()?;
                let mut mpc = match template {
                    Some(t) => t.controller(&cfg)?,
                    None => MpcCueing::new(&cfg)?,
                };
                for d in drives {
                    if cfg.reference() == ReferenceMode::Preview {
                        mpc.load_preview(d)?;
                    }
                    let (_, m) = run_closed_loop(&mut mpc, d, &cfg)?;
                    let done = stop(&m);
                    out.push(m);
                    if done {
                        break;
                    }
                }
            }
            Candidate::Washout { washout, platform } => {
                let (cfg, params) = washout_loop(washout, platform.as_ref())?;
                for d in drives {
                    let m = simulate_washout(&cfg, &params, d)?.metrics;
                    let done = stop(&m);
                    out.push(m);
                    if done {
                        break;
                    }
                }
            }
        }
        Ok(out)
    }

    fn run_all(
        &self,
        drives: &[ChannelDrive],
        template: Option<&CueingTemplate>,
    ) -> Result<Vec<Metrics>, CueingError> {
        self.run_all_until(drives, template, |_| false)
    }
}

/// The closed loop the washout is judged in: `on` (a washout candidate's platform, or that of
/// the candidate it normalises: the same `dt`, plant and limits, as the 6-DoF washout runs
/// inside each channel's limits, [`mca_cueing::sixdof::washout`]) or, without one, the preset
/// platform of its channel ([`PlatformConfig::preset`]: Table I's for the longitudinal channel
/// alone, the 6-DoF default's for the others), with the washout's scaling and plausibility
/// bounds; and the washout's validated parameters.
fn washout_loop(
    w: &WashoutConfig,
    on: Option<&PlatformConfig>,
) -> Result<(ValidatedPlatform, ValidatedWashout), CueingError> {
    let base = on
        .cloned()
        .unwrap_or_else(|| PlatformConfig::preset(w.channel));
    let platform = PlatformConfig {
        scaling: w.scaling,
        plausible: w.plausible,
        ..base
    }
    .validate()?;
    Ok((platform, w.validate()?))
}

/// The single objective the BOA and the GA minimise (NSGA-II always works on `(e_f, e_ω)`).
///
/// With feature `clap` it is a `clap::ValueEnum` (`mca tune --objective`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Objective {
    /// `J = e_f + e_ω`: the mean normalised errors, summed (the default).
    #[default]
    #[cfg_attr(
        feature = "clap",
        value(help = "`J = e_f + e_w` (mean normalised errors)")
    )]
    Sum,
    /// `J = max_d max(n_f(d), n_ω(d) + λ·T_>(d)/T(d), 1 + ΔCC_f(d), 1 + ΔCC_ω(d))`, with
    /// `ΔCC(d) = max(0, CC(washout, d) − CC(c, d))` the shortfall of the correlation
    /// coefficient behind the default washout's: the worst normalised error over the drives and
    /// both sensations. `J < 1` means the candidate beats the default washout in both RMSEs and
    /// is never above the threshold on *every* training drive; `J = 1` exactly may also mean
    /// an equal correlation. The issue's acceptance criteria, as a minimax.
    #[cfg_attr(
        feature = "clap",
        value(help = "`J = max over drives of max(n_f, n_w + λ·above)`")
    )]
    Worst,
    /// `J = ½ (max_d s(d) + (1/D) Σ_d s(d))`, with `s(d) = max(n_f(d), n_ω(d) + λ·T_>(d)/T(d),
    /// 1 + ΔCC_f(d), 1 + ΔCC_ω(d))` the drive's worst term of [`Objective::Worst`]: the worst
    /// drive and the mean drive weigh the same. Where the family contains the washout (a prior
    /// with the washout tail), the washout scores `J = 1` here as with `Worst`, but a candidate
    /// that ties it on the hardest drive and beats it on the others scores below 1, where the
    /// minimax alone cannot tell the two apart.
    #[serde(rename = "worst-mean")]
    #[cfg_attr(
        feature = "clap",
        value(help = "`J = (max_d s + mean_d s) / 2`, s = a drive's worst term")
    )]
    WorstMean,
}

impl Objective {
    /// `"sum"`, `"worst"` or `"worst-mean"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Objective::Sum => "sum",
            Objective::Worst => "worst",
            Objective::WorstMean => "worst-mean",
        }
    }
}

/// The washout the fidelity objective normalises every error by (`mca tune --normalise-by`):
/// it chooses [`FidelitySettings::normalise_by`] and [`FidelitySettings::best_of_default`].
///
/// With feature `clap` it is a `clap::ValueEnum`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum NormaliseBy {
    /// The default washout (`WashoutConfig::default()`).
    #[default]
    Default,
    /// A given washout (`--washout-config`).
    Tuned,
    /// The better of the two per drive and sensation (lower RMSE, higher CC): both bars at once.
    Both,
}

impl NormaliseBy {
    /// `"default"`, `"tuned"` or `"both"`.
    pub fn as_str(self) -> &'static str {
        match self {
            NormaliseBy::Default => "default",
            NormaliseBy::Tuned => "tuned",
            NormaliseBy::Both => "both",
        }
    }
}

/// Which error of each sensation the objective normalises and sums (`mca tune --error`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ErrorMeasure {
    /// The RMSE of each sensation (the default).
    #[default]
    Rmse,
    /// The perceptual RMS: errors below the perception threshold count a quarter, the part
    /// above it fully (`metrics::perceptual_error`).
    Perceptual,
}

impl ErrorMeasure {
    /// `"rmse"` or `"perceptual"`.
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorMeasure::Rmse => "rmse",
            ErrorMeasure::Perceptual => "perceptual",
        }
    }
    /// The measure's `(E_f, E_ω)` of a run.
    pub fn errors(self, m: &Metrics) -> (f64, f64) {
        match self {
            ErrorMeasure::Rmse => (m.rmse_f_hat, m.rmse_w_hat),
            ErrorMeasure::Perceptual => (m.perceptual_f_hat, m.perceptual_w_hat),
        }
    }
}

/// Why a run is unsafe for tuning, if it is: workspace or leg violations, infeasible steps or
/// safety-envelope interventions (a candidate with any is rejected).
pub(crate) fn unsafe_run(m: &Metrics) -> Option<String> {
    let legs = m.hexapod.as_ref().map_or(0, |h| h.violations);
    [
        (m.workspace_violations, "workspace violations"),
        (legs, "leg violations"),
        (m.infeasible_steps, "infeasible steps"),
        (m.envelope_steps, "safety-envelope interventions"),
    ]
    .into_iter()
    .find(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{n} {what}"))
}

/// Settings of the fidelity objective.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FidelitySettings {
    /// Weight `λ` of the fraction of time above the pitch-rate threshold. Default 10.
    pub lambda_above: f64,
    /// What the BOA and the GA minimise. Default [`Objective::Sum`].
    pub objective: Objective,
    /// [`Objective::Worst`] and [`Objective::WorstMean`] only: the margin `m` the RMSE ratios
    /// must keep below the default washout's — the terms `n_f(d)`, `n_ω(d) + λ·above(d)` become
    /// `n_f(d) + m`, `n_ω(d) + m + λ·above(d)`, so `J ≤ 1` means every training RMSE at least
    /// `m` below the washout's (room for drives the tuning never saw). In `[0, 0.5]`; default 0.
    pub margin: f64,
    /// The washout every error is normalised by (its channel is the candidate's): `None` = the
    /// default washout ([`WashoutConfig::default`], the issue's bar); `Some(w)` = e.g. the washout
    /// tuned on the same drives, to tune for the issue's "beyond" bar. Default `None`.
    pub normalise_by: Option<WashoutConfig>,
    /// With [`normalise_by`](Self::normalise_by) set: normalise by the **better** of that
    /// washout and the default one, per drive and sensation (the lower RMSE, the higher
    /// correlation coefficient), so that `J ≤ 1` with [`Objective::Worst`] means beating both
    /// washouts on every training drive — the issue's bar and its "beyond" bar at once.
    /// Without `normalise_by` it changes nothing (the default washout is the only one).
    /// Default `false`.
    pub best_of_default: bool,
    /// The error measure `E` of each sensation (the RMSE, or the perceptual RMS that counts
    /// errors below the perception threshold less). Default [`ErrorMeasure::Rmse`].
    pub error: ErrorMeasure,
}

impl Default for FidelitySettings {
    fn default() -> Self {
        Self {
            lambda_above: 10.0,
            objective: Objective::Sum,
            margin: 0.0,
            normalise_by: None,
            best_of_default: false,
            error: ErrorMeasure::Rmse,
        }
    }
}

/// One drive's result for a candidate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DriveScore {
    /// The drive's name.
    pub drive: String,
    /// `E_f / E_f(washout)`.
    pub n_f: f64,
    /// `E_ω / E_ω(washout)`.
    pub n_w: f64,
    /// Fraction of the drive above the pitch-rate threshold.
    pub above: f64,
    /// The run's metrics.
    pub metrics: Metrics,
}

/// A candidate's score over the training drives.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    /// `e_f` (see the module docs); `+∞` if rejected.
    pub e_f: f64,
    /// `e_ω` including the threshold term; `+∞` if rejected.
    pub e_w: f64,
    /// The worst normalised error `max_d max(n_f(d), n_ω(d) + λ·above(d), 1 + ΔCC_f(d),
    /// 1 + ΔCC_ω(d))` ([`Objective::Worst`]); `+∞` if rejected.
    pub worst: f64,
    /// The single objective of the settings ([`Objective`]); `+∞` if rejected.
    pub j: f64,
    /// Why the candidate was rejected, if it was.
    pub rejected: Option<String>,
    /// Per-drive results (up to the drive that rejected it).
    pub drives: Vec<DriveScore>,
}

impl Score {
    /// `true` if the candidate was accepted.
    pub fn accepted(&self) -> bool {
        self.rejected.is_none()
    }
    /// The single objective `J` of the settings ([`Objective`]; `e_f + e_ω` by default).
    pub fn fitness(&self) -> f64 {
        self.j
    }
    fn rejected(reason: String, drives: Vec<DriveScore>) -> Self {
        Self {
            e_f: f64::INFINITY,
            e_w: f64::INFINITY,
            worst: f64::INFINITY,
            j: f64::INFINITY,
            rejected: Some(reason),
            drives,
        }
    }
}

/// The fidelity-tuning problem (see the module docs): a [`Problem`] for the BOA and the GA.
#[derive(Debug)]
pub struct FidelityProblem {
    base: Candidate,
    params: Vec<Param>,
    drives: Vec<ChannelDrive>,
    /// Per drive: the default washout's `(E_f, E_ω)`.
    baseline: Vec<(f64, f64)>,
    /// Per drive: the default washout's correlation coefficients `(CC_f, CC_ω)` (0 where
    /// undefined).
    baseline_cc: Vec<(f64, f64)>,
    settings: FidelitySettings,
    interrupt: Option<Arc<AtomicBool>>,
    /// When only cost weights are tuned: the weight-independent part of every candidate's MPC,
    /// built once (prediction, constraint rows, presolve).
    template: Option<CueingTemplate>,
}

/// What [`FidelityProblem::new`] refuses before any work: no drives, no parameters, a
/// settings value out of range.
fn check_inputs(
    params: &[Param],
    drives: &[ChannelDrive],
    settings: &FidelitySettings,
) -> Result<(), TuningError> {
    if drives.is_empty() {
        return Err(TuningError::InvalidSetting {
            field: "drives",
            value: "[]".into(),
            reason: "at least one training drive is needed".into(),
        });
    }
    if params.is_empty() {
        return Err(TuningError::InvalidSetting {
            field: "params",
            value: "[]".into(),
            reason: "at least one parameter to tune is needed".into(),
        });
    }
    if !(settings.lambda_above.is_finite() && settings.lambda_above >= 0.0) {
        return Err(TuningError::InvalidSetting {
            field: "lambda_above",
            value: format!("{:?}", settings.lambda_above),
            reason: "must be finite and ≥ 0".into(),
        });
    }
    if !(settings.margin.is_finite() && (0.0..=0.5).contains(&settings.margin)) {
        return Err(TuningError::InvalidSetting {
            field: "margin",
            value: format!("{:?}", settings.margin),
            reason: "must be in [0, 0.5]".into(),
        });
    }
    Ok(())
}

/// One `(f̂, ω̂)` pair per drive.
type PerDrive = Vec<(f64, f64)>;

/// Per drive the washout bar of the objective: the lowest sensation errors `(f̂, ω̂)` and the
/// highest CCs (an undefined CC counts as 0) of the normalising washouts — the default washout
/// of `base`'s channel (or `settings.normalise_by`), and with `best_of_default` the default
/// too. A sensation the channel lacks (yaw: no translation, vertical: no rotation) has bar ∞
/// (its normalised error is 0) and CC −1 (no gap). The washouts run on the base's platform
/// ([`Candidate::washout_platform`]: its `dt`, plant and limits; on a 6-DoF channel the
/// certified box, where the bar of `mca compare --channels all` runs its washout).
fn washout_bars(
    base: &Candidate,
    drives: &[ChannelDrive],
    settings: &FidelitySettings,
) -> Result<(PerDrive, PerDrive), TuningError> {
    let channel = base.channel();
    let mut washouts = vec![WashoutConfig {
        channel,
        ..settings.normalise_by.unwrap_or_default()
    }];
    if settings.best_of_default && settings.normalise_by.is_some() {
        washouts.push(WashoutConfig {
            channel,
            ..WashoutConfig::default()
        });
    }
    let mut baseline = Vec::with_capacity(drives.len());
    let mut baseline_cc = Vec::with_capacity(drives.len());
    let (has_f, has_w) = (
        channel.translation().is_some(),
        channel.rotation().is_some(),
    );
    // A candidate is judged against the washout on its own platform (the bar's washout).
    let on = base.washout_platform();
    let loops = washouts
        .iter()
        .map(|w| washout_loop(w, on.as_ref()))
        .collect::<Result<Vec<_>, _>>()?;
    for d in drives {
        let runs = loops
            .iter()
            .map(|(cfg, params)| simulate_washout(cfg, params, d).map(|s| s.metrics))
            .collect::<Result<Vec<_>, _>>()?;
        let errors: Vec<(f64, f64)> = runs.iter().map(|m| settings.error.errors(m)).collect();
        let rf = Sense::Lower.best(errors.iter().map(|e| e.0));
        let rw = Sense::Lower.best(errors.iter().map(|e| e.1));
        let ccf = Sense::Higher.best(runs.iter().map(|m| m.cc_f_hat.unwrap_or(0.0)));
        let ccw = Sense::Higher.best(runs.iter().map(|m| m.cc_w_hat.unwrap_or(0.0)));
        if (has_f && rf <= 0.0) || (has_w && rw <= 0.0) {
            return Err(TuningError::UnusableScenario {
                scenario: d.name().to_string(),
                reason: format!(
                    "the normalising washout's sensation errors on the {channel} channel are \
                     0: nothing to normalise by"
                ),
            });
        }
        baseline.push((
            if has_f { rf } else { f64::INFINITY },
            if has_w { rw } else { f64::INFINITY },
        ));
        baseline_cc.push((
            if has_f { ccf } else { -1.0 },
            if has_w { ccw } else { -1.0 },
        ));
    }
    Ok((baseline, baseline_cc))
}

impl FidelityProblem {
    /// Build the problem; runs the default washout once per drive for the normalisation.
    ///
    /// # Errors
    /// [`TuningError::InvalidSetting`] for no drives, no parameters, bad bounds or a settings
    /// value out of range; [`TuningError::Cueing`] ([`CueingError::InvalidConfig`]) for an
    /// unknown field;
    /// [`TuningError::UnusableScenario`] for a drive on which the washout's error is 0 (nothing
    /// to normalise by).
    pub fn new(
        base: Candidate,
        params: Vec<Param>,
        drives: Vec<ChannelDrive>,
        settings: FidelitySettings,
    ) -> Result<Self, TuningError> {
        check_inputs(&params, &drives, &settings)?;
        let mut probe = base.clone();
        for p in &params {
            p.validate()?;
            probe.set(&p.name, p.value(p.search_bounds().0))?;
        }
        let (baseline, baseline_cc) = washout_bars(&base, &drives, &settings)?;
        // Weight-only searches share one template (the slack penalty is not a cost weight).
        let weights_only = params
            .iter()
            .all(|p| p.name.starts_with("weights.") && p.name != "weights.slack");
        let template = match &probe {
            Candidate::Mpc(c) if weights_only => Some(CueingTemplate::new(&c.validate()?)?),
            _ => None,
        };
        Ok(Self {
            base,
            params,
            drives,
            baseline,
            baseline_cc,
            settings,
            interrupt: None,
            template,
        })
    }

    /// Make evaluations reject as soon as `flag` is set (Ctrl-C); such results must be
    /// discarded.
    pub fn with_interrupt(mut self, flag: Arc<AtomicBool>) -> Self {
        self.interrupt = Some(flag);
        self
    }

    /// The search variables.
    pub fn params(&self) -> &[Param] {
        &self.params
    }
    /// The training drives.
    pub fn drives(&self) -> &[ChannelDrive] {
        &self.drives
    }
    /// The default washout's `(E_f, E_ω)` per drive.
    pub fn baseline(&self) -> &[(f64, f64)] {
        &self.baseline
    }

    /// The candidate at search point `x` (one coordinate per parameter).
    ///
    /// # Errors
    /// [`TuningError::InvalidSetting`] for a wrong length.
    pub fn candidate(&self, x: &[f64]) -> Result<Candidate, TuningError> {
        if x.len() != self.params.len() {
            return Err(TuningError::InvalidSetting {
                field: "x",
                value: format!("{} coordinates", x.len()),
                reason: format!("the problem has {} parameters", self.params.len()),
            });
        }
        let mut c = self.base.clone();
        for (p, &xi) in self.params.iter().zip(x) {
            c.set(&p.name, p.value(xi))?;
        }
        Ok(c)
    }

    /// Score the candidate at `x` over every training drive (stops at the first drive that
    /// rejects it). A configuration that does not validate is a rejection, not an error.
    ///
    /// # Errors
    /// A wrong `x` length; a failure of the closed loop that is not the candidate's fault.
    pub fn score(&self, x: &[f64]) -> Result<Score, TuningError> {
        let c = self.candidate(x)?;
        if self.interrupted() {
            return Ok(Score::rejected("interrupted".into(), Vec::new()));
        }
        let runs = match c.run_all_until(&self.drives, self.template.as_ref(), |m| {
            unsafe_run(m).is_some() || self.interrupted()
        }) {
            Ok(r) => r,
            Err(e @ (CueingError::InvalidConfig { .. } | CueingError::Mpc(_))) => {
                return Ok(Score::rejected(
                    format!("invalid candidate: {e}"),
                    Vec::new(),
                ));
            }
            Err(e) => return Err(e.into()),
        };
        let mut drives = Vec::with_capacity(runs.len());
        let (mut sf, mut sw, mut sa, mut worst, mut s_sum) = (0.0, 0.0, 0.0, 0.0_f64, 0.0);
        let lambda = self.settings.lambda_above;
        for (((m, d), &(bf, bw)), &(cf, cw)) in runs
            .into_iter()
            .zip(&self.drives)
            .zip(&self.baseline)
            .zip(&self.baseline_cc)
        {
            if let Some(why) = unsafe_run(&m) {
                return Ok(Score::rejected(
                    format!("{why} on drive `{}`", d.name()),
                    drives,
                ));
            }
            let above = m.time_above_w_threshold / d.duration().max(d.dt());
            let (ef, ew) = self.settings.error.errors(&m);
            let s = DriveScore {
                drive: d.name().to_string(),
                n_f: ef / bf,
                n_w: ew / bw,
                above,
                metrics: m,
            };
            sf += s.n_f;
            sw += s.n_w;
            sa += s.above;
            let cc_gap = |cc: Option<f64>, base: f64| 1.0 + (base - cc.unwrap_or(0.0)).max(0.0);
            let m = self.settings.margin;
            let s_d = (s.n_f + m)
                .max(s.n_w + m + lambda * s.above)
                .max(cc_gap(s.metrics.cc_f_hat, cf))
                .max(cc_gap(s.metrics.cc_w_hat, cw));
            worst = worst.max(s_d);
            s_sum += s_d;
            drives.push(s);
        }
        if drives.len() < self.drives.len() {
            return Ok(Score::rejected("interrupted".into(), drives));
        }
        let nd = self.drives.len() as f64;
        let (e_f, e_w) = (sf / nd, sw / nd + lambda * sa / nd);
        Ok(Score {
            e_f,
            e_w,
            worst,
            j: match self.settings.objective {
                Objective::Sum => e_f + e_w,
                Objective::Worst => worst,
                Objective::WorstMean => 0.5 * (worst + s_sum / nd),
            },
            rejected: None,
            drives,
        })
    }

    fn interrupted(&self) -> bool {
        self.interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// The two objectives `(e_f, e_ω)` at `x`, or the rejection reason.
    pub fn objectives(&self, x: &[f64]) -> Result<[f64; 2], String> {
        match self.score(x) {
            Ok(s) if s.accepted() => Ok([s.e_f, s.e_w]),
            Ok(s) => Err(s.rejected.unwrap_or_default()),
            Err(e) => Err(format!("evaluation failed: {e}")),
        }
    }
}

impl Problem for FidelityProblem {
    fn dimension(&self) -> usize {
        self.params.len()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.params.iter().map(Param::search_bounds).unzip()
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        self.params
            .iter()
            .any(|p| p.integer)
            .then(|| self.params.iter().map(|p| p.integer).collect())
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        match self.score(x) {
            Ok(s) if s.accepted() => Evaluation::Fitness(s.fitness()),
            Ok(s) => Evaluation::Rejected {
                reason: s.rejected.unwrap_or_default(),
            },
            Err(e) => Evaluation::Rejected {
                reason: format!("evaluation failed: {e}"),
            },
        }
    }
}

/// The bi-objective form `(e_f, e_ω)` for NSGA-II: the trade-off between specific-force and
/// pitch-rate fidelity over the training drives.
impl MultiObjectiveProblem for FidelityProblem {
    fn dimension(&self) -> usize {
        self.params.len()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        Problem::bounds(self)
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        Problem::integer_variables(self)
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64]) -> Result<(), Rejection> {
        let o = self.objectives(x).map_err(Rejection::new)?;
        objectives.copy_from_slice(&o);
        Ok(())
    }
}

/// A tuning target: what `mca tune --tune` tunes (comma-separated targets may be combined).
/// With feature `clap` it is a `clap::ValueEnum`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Target {
    /// The paper's horizon tuning: (Np, Nc) by the fitness of eq. 16–18 on one scenario
    /// (default; what `mca study` runs).
    PaperHorizons,
    /// The MPC cost weights (log scales), for perceptual fidelity over the drives.
    Weights,
    /// The decay predictor's time constants `decay_tau`, `decay_tau_w` (log scales).
    Predictor,
    /// The horizons `np`, `nc` for perceptual fidelity over the drives.
    Horizons,
    /// The perception-aware tilt's rate limit `limits.tilt_rate_max` (log scale).
    Tilt,
    /// The time constant `rotation_target_tau` of the MPC's specific-force target for rendered
    /// vehicle pitch (log scale).
    PitchTarget,
    /// The decay predictor's excess split `excess_above`, `excess_tau` (log scales).
    Excess,
    /// The decay predictor's frequency split `transient_hz`, `excess_tau` (log scales): the
    /// part of the specific force above the cut-off is predicted to pass.
    Transient,
    /// The washout prior's weight `washout_prior.lambda` (log scale, 1e-3–1e12; its washout is
    /// the base configuration's `[washout_prior.washout]`).
    Prior,
    /// The classical washout's break frequencies, damping ratios and tilt-rate limit.
    Washout,
}

impl Target {
    /// Every target, in the order of the command line's help.
    pub const ALL: [Target; 10] = [
        Target::PaperHorizons,
        Target::Weights,
        Target::Predictor,
        Target::Horizons,
        Target::Tilt,
        Target::PitchTarget,
        Target::Excess,
        Target::Transient,
        Target::Prior,
        Target::Washout,
    ];

    /// The target of a command-line name (`"weights"`, `"pitch-target"`, …).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.as_str() == name)
    }

    /// The name used on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Target::PaperHorizons => "paper-horizons",
            Target::Weights => "weights",
            Target::Predictor => "predictor",
            Target::Horizons => "horizons",
            Target::Tilt => "tilt",
            Target::PitchTarget => "pitch-target",
            Target::Excess => "excess",
            Target::Transient => "transient",
            Target::Prior => "prior",
            Target::Washout => "washout",
        }
    }
}

/// The parameters of a tuning target (`mca tune --tune …`).
///
/// * `"weights"`: the MPC cost weights `f_hat, w_hat, x, v, theta, w_pitch, dw_pitch` on log
///   scales over four to six decades around the defaults, plus `w_tilt, dw_tilt, w_rot` when
///   the base has a tilt-rate limit;
/// * `"predictor"`: `decay_tau` and `decay_tau_w` (log, 0.02–1e3 s);
/// * `"tilt"`: `limits.tilt_rate_max` (log, 0.005–0.0524 rad/s);
/// * `"pitch-target"`: `rotation_target_tau` (log, 0.02–100 s);
/// * `"excess"`: `excess_above` (log, 0.05–2 m/s²) and `excess_tau` (log, 0.05–10 s);
/// * `"transient"`: the frequency split `transient_hz` (log, 0.05–10 Hz) and `excess_tau`
///   (log, 0.01–10 s);
/// * `"horizons"`: `np` in 50–1000, `nc` in 2–30;
/// * `"prior"`: the washout prior's weight `washout_prior.lambda` (log, 1e-3–1e12; the top of
///   the range reproduces the prior's washout where the QP's constraints allow,
///   [`mca_cueing::prior`]);
/// * `"washout"`: the washout's break frequencies, damping ratios and tilt-rate limit.
///
/// # Errors
/// [`TuningError::InvalidSetting`] for [`Target::PaperHorizons`] (the horizon tuning of
/// [`crate::tuning`], not a fidelity target) and for a target the base cannot take (a washout
/// target of an MPC, an MPC target of a washout).
pub fn target_params(target: Target, base: &Candidate) -> Result<Vec<Param>, TuningError> {
    let split = matches!(base, Candidate::Mpc(c) if c.limits.tilt_rate_max.is_some());
    Ok(match (target.as_str(), base) {
        ("weights", Candidate::Mpc(_)) => {
            let mut v = vec![
                Param::log("weights.f_hat", 1e-2, 1e3),
                Param::log("weights.w_hat", 1e-4, 1e3),
                Param::log("weights.translation", 1e-3, 1e2),
                Param::log("weights.velocity", 1e-3, 1e2),
                Param::log("weights.rotation", 1e-3, 1e2),
                Param::log("weights.rotation_rate", 1e-2, 1e6),
                Param::log("weights.d_rotation_rate", 1e-3, 1e2),
            ];
            if split {
                v.extend([
                    Param::log("weights.w_tilt", 1e-5, 1e4),
                    Param::log("weights.dw_tilt", 1e-5, 1e2),
                    Param::log("weights.w_rot", 1e-2, 1e6),
                ]);
            }
            v
        }
        ("predictor", Candidate::Mpc(_)) => vec![
            Param::log("decay_tau", 2e-2, 1e3),
            Param::log("decay_tau_w", 2e-3, 1e3),
        ],
        ("tilt", Candidate::Mpc(_)) => vec![Param::log("limits.tilt_rate_max", 5e-3, 0.0524)],
        ("pitch-target", Candidate::Mpc(_)) => vec![Param::log("rotation_target_tau", 2e-2, 1e2)],
        ("excess", Candidate::Mpc(_)) => vec![
            Param::log("excess_above", 0.05, 2.0),
            Param::log("excess_tau", 0.05, 10.0),
        ],
        ("transient", Candidate::Mpc(_)) => vec![
            Param::log("transient_hz", 0.05, 10.0),
            Param::log("excess_tau", 0.01, 10.0),
        ],
        ("horizons", Candidate::Mpc(_)) => {
            vec![Param::integer("np", 50, 1000), Param::integer("nc", 2, 30)]
        }
        ("prior", Candidate::Mpc(_)) => vec![Param::log("washout_prior.lambda", 1e-3, 1e12)],
        ("washout", Candidate::Washout { .. }) => vec![
            Param::log("translational.omega_n", 0.3, 10.0),
            Param::linear("translational.zeta", 0.5, 3.0),
            Param::log("translational.omega_b", 0.01, 2.0),
            Param::log("tilt.omega_n", 0.3, 30.0),
            Param::linear("tilt.zeta", 1.0, 2.0),
            Param::log("tilt.rate_max", 0.01, 0.0628),
            Param::log("rotational.omega_n", 0.05, 5.0),
            Param::linear("rotational.zeta", 0.5, 2.0),
        ],
        ("paper-horizons", _) => {
            return Err(TuningError::InvalidSetting {
                field: "tune",
                value: target.as_str().to_string(),
                reason: "the paper's horizon tuning (crate::tuning::HorizonProblem), not a \
                         fidelity target"
                    .into(),
            });
        }
        _ => {
            return Err(TuningError::InvalidSetting {
                field: "tune",
                value: target.as_str().to_string(),
                reason: "targets: weights, predictor, tilt, pitch-target, excess, transient, \
                         horizons, prior \
                         (MPC), washout (washout)"
                    .into(),
            });
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mca_cueing::{Channel, Recording};

    /// The built-in drive's longitudinal channel.
    fn builtin() -> ChannelDrive {
        Recording::builtin(0.01)
            .unwrap()
            .channel(Channel::Longitudinal)
            .unwrap()
    }

    fn drive() -> ChannelDrive {
        builtin().truncated(500).unwrap()
    }

    #[test]
    fn params_map_to_fields_and_round_trip_through_toml() {
        let base = Candidate::Mpc(CueingConfig {
            np: 60,
            nc: 3,
            ..CueingConfig::paper()
        });
        let params = vec![
            Param::log("weights.rotation_rate", 1e-1, 1e3),
            Param::integer("nc", 2, 10),
            Param::linear("decay_tau", 0.5, 2.0),
        ];
        let p =
            FidelityProblem::new(base, params, vec![drive()], FidelitySettings::default()).unwrap();
        let Candidate::Mpc(c) = p.candidate(&[1.0, 4.4, 1.5]).unwrap() else {
            unreachable!()
        };
        assert!((c.weights.rotation_rate - 10.0).abs() < 1e-12);
        assert_eq!((c.nc, c.decay_tau), (4, 1.5));
        let back = CueingConfig::from_toml_str(&c.to_toml_string()).unwrap();
        assert_eq!(back, c);
        assert_eq!(
            Problem::bounds(&p),
            (vec![-1.0, 2.0, 0.5], vec![3.0, 10.0, 2.0])
        );
        assert_eq!(
            Problem::integer_variables(&p),
            Some(vec![false, true, false])
        );
    }

    #[test]
    fn bad_set_ups_are_typed_errors() {
        let base = Candidate::Mpc(CueingConfig::paper());
        let d = || vec![drive()];
        let s = FidelitySettings::default();
        let e = FidelityProblem::new(base.clone(), vec![], d(), s).unwrap_err();
        assert!(matches!(
            e,
            TuningError::InvalidSetting {
                field: "params",
                ..
            }
        ));
        let e = FidelityProblem::new(base.clone(), vec![Param::linear("np", 1.0, 2.0)], vec![], s)
            .unwrap_err();
        assert!(matches!(
            e,
            TuningError::InvalidSetting {
                field: "drives",
                ..
            }
        ));
        let e = FidelityProblem::new(
            base.clone(),
            vec![Param::log("weights.nope", 1.0, 2.0)],
            d(),
            s,
        )
        .unwrap_err();
        assert!(e.to_string().contains("weights.nope"), "{e}");
        let e = FidelityProblem::new(
            base.clone(),
            vec![Param::log("weights.translation", 0.0, 2.0)],
            d(),
            s,
        )
        .unwrap_err();
        assert!(matches!(
            e,
            TuningError::InvalidSetting { field: "param", .. }
        ));
        assert!(Target::from_name("everything").is_none());
        assert!(target_params(Target::Washout, &base).is_err());
        assert!(target_params(Target::PaperHorizons, &base).is_err());
        assert_eq!(target_params(Target::Horizons, &base).unwrap().len(), 2);
        for t in Target::ALL {
            assert_eq!(Target::from_name(t.as_str()), Some(t));
        }
    }

    /// The washout scored against itself is exactly 1 + 1 (+ its threshold time).
    #[test]
    fn worst_objective_is_the_largest_normalised_term() {
        let base = Candidate::washout(WashoutConfig::default());
        let drives = vec![drive(), builtin()];
        let params = vec![Param::linear("tilt.rate_max", 0.01, 0.06)];
        let worst = FidelitySettings {
            objective: Objective::Worst,
            ..FidelitySettings::default()
        };
        let p = FidelityProblem::new(base.clone(), params.clone(), drives.clone(), worst).unwrap();
        let q = FidelityProblem::new(base, params, drives, FidelitySettings::default()).unwrap();
        // The default washout itself: every ratio 1, no CC gap; its above-time adds λ·above.
        let r = WashoutConfig::default().tilt.rate_max;
        let s = p.score(&[r]).unwrap();
        let expect = s
            .drives
            .iter()
            .map(|d| d.n_f.max(d.n_w + 10.0 * d.above))
            .fold(0.0_f64, f64::max);
        assert!(
            (s.j - expect).abs() < 1e-12 && s.j >= 1.0 - 1e-12,
            "{} vs {expect}",
            s.j
        );
        // Another point: J is the max over drives of every term, recomputed from the metrics.
        let s = p.score(&[0.02]).unwrap();
        let cc = |m: Option<f64>| m.unwrap_or(0.0);
        let mut expect = 0.0_f64;
        for (d, b) in s.drives.iter().zip(p.baseline_cc.iter()) {
            expect = expect
                .max(d.n_f)
                .max(d.n_w + 10.0 * d.above)
                .max(1.0 + (b.0 - cc(d.metrics.cc_f_hat)).max(0.0))
                .max(1.0 + (b.1 - cc(d.metrics.cc_w_hat)).max(0.0));
        }
        assert!((s.j - expect).abs() < 1e-12, "{} vs {expect}", s.j);
        assert_eq!(s.fitness(), s.j);
        // The sum objective of the same point is e_f + e_w, and both share the metrics.
        let t = q.score(&[0.02]).unwrap();
        assert!((t.fitness() - (t.e_f + t.e_w)).abs() < 1e-15);
        assert_eq!(t.worst, s.worst);
    }

    /// Normalised by another washout, that washout scores exactly 1 on every drive and a
    /// different one does not.
    #[test]
    fn the_normalising_washout_scores_one() {
        let mut tuned = WashoutConfig::default();
        tuned.tilt.rate_max = 0.02;
        tuned.translational.omega_n *= 2.0;
        let drives = vec![drive(), builtin()];
        let params = vec![Param::linear("tilt.rate_max", 0.01, 0.06)];
        let s = FidelitySettings {
            normalise_by: Some(tuned),
            ..FidelitySettings::default()
        };
        let p = FidelityProblem::new(Candidate::washout(tuned), params, drives, s).unwrap();
        let own = p.score(&[0.02]).unwrap();
        for d in &own.drives {
            assert!(
                (d.n_f - 1.0).abs() < 1e-12 && (d.n_w - 1.0).abs() < 1e-12,
                "{d:?}"
            );
        }
        let other = p.score(&[0.05]).unwrap();
        assert!(other.drives.iter().any(|d| (d.n_f - 1.0).abs() > 1e-3));
    }

    /// Normalised by the better of two washouts, the bar per drive and sensation is the lower
    /// RMSE and the higher CC of the two, each computed by its own problem.
    #[test]
    fn best_of_two_washouts_is_the_elementwise_better() {
        let mut tuned = WashoutConfig::default();
        tuned.tilt.rate_max = 0.02;
        tuned.translational.omega_n *= 2.0;
        let drives = vec![drive(), builtin()];
        let params = vec![Param::linear("tilt.rate_max", 0.01, 0.06)];
        let base = Candidate::washout(tuned);
        let with = |normalise_by, best_of_default| FidelitySettings {
            normalise_by,
            best_of_default,
            objective: Objective::Worst,
            ..FidelitySettings::default()
        };
        let mk = |s| FidelityProblem::new(base.clone(), params.clone(), drives.clone(), s).unwrap();
        let (only_default, only_tuned) = (mk(with(None, false)), mk(with(Some(tuned), false)));
        let both = mk(with(Some(tuned), true));
        // Without a second washout the flag changes nothing.
        assert_eq!(mk(with(None, true)).baseline, only_default.baseline);
        let mut differs = false;
        for i in 0..drives.len() {
            let (a, b, c) = (
                only_default.baseline[i],
                only_tuned.baseline[i],
                both.baseline[i],
            );
            assert_eq!(c, (a.0.min(b.0), a.1.min(b.1)));
            let (a, b, c) = (
                only_default.baseline_cc[i],
                only_tuned.baseline_cc[i],
                both.baseline_cc[i],
            );
            assert_eq!(c, (a.0.max(b.0), a.1.max(b.1)));
            differs |= only_default.baseline[i] != only_tuned.baseline[i];
        }
        assert!(
            differs,
            "the two washouts must differ for the test to mean anything"
        );
        // The bar is at least as hard as either: J is the largest of the three.
        let x = [0.04];
        let (jd, jt, jb) = (
            only_default.score(&x).unwrap().j,
            only_tuned.score(&x).unwrap().j,
            both.score(&x).unwrap().j,
        );
        assert!(jb >= jd.max(jt) - 1e-12, "{jb} vs {jd}, {jt}");
    }

    #[test]
    fn around_narrows_inside_the_range() {
        let p = Param::log("weights.translation", 1e-3, 1e2);
        let a = p.around(1.0, 0.5);
        assert!((a.lo - 10f64.powf(-0.5)).abs() < 1e-15 && (a.hi - 10f64.powf(0.5)).abs() < 1e-12);
        let b = p.around(50.0, 1.0);
        assert_eq!((b.lo, b.hi), (5.0, 1e2));
        let l = Param::linear("tilt.zeta", 1.0, 2.0).around(1.1, 0.5);
        assert!((l.lo - 1.0).abs() < 1e-15 && (l.hi - 1.35).abs() < 1e-12);
        let i = Param::integer("np", 50, 1000).around(60.0, 0.1);
        assert_eq!((i.lo, i.hi), (50.0, 108.0));
        // Get reads what set wrote.
        let mut c = Candidate::Mpc(CueingConfig::default());
        c.set("weights.w_rot", 7.0).unwrap();
        c.set("limits.tilt_rate_max", 0.03).unwrap();
        assert_eq!(c.get("weights.w_rot"), Some(7.0));
        assert_eq!(c.get("limits.tilt_rate_max"), Some(0.03));
        assert_eq!(c.get("nope"), None);
    }

    #[test]
    fn the_default_washout_scores_one() {
        let base = Candidate::washout(WashoutConfig::default());
        let rate = WashoutConfig::default().tilt.rate_max;
        let p = FidelityProblem::new(
            base,
            vec![Param::linear("tilt.rate_max", rate, rate)],
            vec![drive(), builtin()],
            FidelitySettings::default(),
        )
        .unwrap();
        let s = p.score(&[rate]).unwrap();
        assert!(s.accepted(), "{s:?}");
        assert!((s.e_f - 1.0).abs() < 1e-12, "{}", s.e_f);
        let above: f64 = s.drives.iter().map(|d| d.above).sum::<f64>() / 2.0;
        assert!((s.e_w - 1.0 - 10.0 * above).abs() < 1e-12);
    }

    /// Weight-only searches build candidates from one template; the scores equal those of
    /// controllers built from scratch (a search that also has a horizon "parameter" pinned to
    /// the base value builds every candidate fresh).
    #[test]
    fn template_candidates_equal_fresh_ones() {
        let base = Candidate::Mpc(CueingConfig {
            np: 120,
            nc: 4,
            ..CueingConfig::paper()
        });
        let drives = vec![drive()];
        let s = FidelitySettings::default();
        let w = Param::log("weights.rotation_rate", 1e-1, 1e3);
        let shared =
            FidelityProblem::new(base.clone(), vec![w.clone()], drives.clone(), s).unwrap();
        assert!(shared.template.is_some());
        let fresh =
            FidelityProblem::new(base, vec![w, Param::integer("np", 120, 120)], drives, s).unwrap();
        assert!(fresh.template.is_none());
        for x in [-1.0, 0.5, 2.0] {
            let (a, b) = (
                shared.score(&[x]).unwrap(),
                fresh.score(&[x, 120.0]).unwrap(),
            );
            assert!(a.accepted() && b.accepted());
            assert!(
                (a.e_f - b.e_f).abs() < 1e-9 * b.e_f,
                "{} vs {}",
                a.e_f,
                b.e_f
            );
            assert!(
                (a.e_w - b.e_w).abs() < 1e-9 * b.e_w,
                "{} vs {}",
                a.e_w,
                b.e_w
            );
        }
    }

    /// A candidate that needs the safety envelope is rejected, naming it.
    #[test]
    fn unsafe_candidates_are_rejected() {
        let base = Candidate::Mpc(CueingConfig {
            np: 2,
            nc: 1,
            ..CueingConfig::paper()
        });
        let p = FidelityProblem::new(
            base,
            vec![Param::log("weights.translation", 1e-3, 1.0)],
            vec![builtin()],
            FidelitySettings::default(),
        )
        .unwrap();
        let s = p.score(&[-3.0]).unwrap();
        assert!(!s.accepted());
        assert!(s.rejected.as_deref().unwrap().contains("on drive"), "{s:?}");
        assert!(matches!(
            Problem::evaluate(&p, &[-3.0]),
            Evaluation::Rejected { .. }
        ));
        let mut o = [0.0; 2];
        assert!(MultiObjectiveProblem::evaluate(&p, &[-3.0], &mut o).is_err());
    }
}
