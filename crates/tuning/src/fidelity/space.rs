//! The search space of a fidelity tuning on a cueing channel: which part of a channel each
//! search variable acts through ([`needs`], [`acts_on`]), the parameters of a set of targets on
//! a channel with the targets that cannot act there refused ([`target_params_on`]), the base
//! configuration of a tuning on a channel ([`Candidate::on_channel`], or longitudinal-only:
//! [`Candidate::longitudinal_only`]), and the changes `mca tune` makes to the built-in ranges:
//! `--range NAME=LO:HI` ([`ParamRange`]), `--span` ([`apply_span`]) and the horizon bounds
//! `--np-min` … ([`HorizonBounds`]); the flags that do not go with the targets
//! ([`check_targets`], [`normalising_washout`]).
//!
//! The messages of the errors are those `mca tune` prints (they name its flags).
//!
//! ```
//! use mca_cueing::{Channel, CueingConfig};
//! use mca_tuning::fidelity::space::{ParamRange, acts_on, target_params_on};
//! use mca_tuning::fidelity::{Candidate, Target};
//!
//! assert!(!acts_on(Channel::Yaw, "weights.f_hat")); // the yaw channel has no specific force
//! let base = Candidate::Mpc(CueingConfig::default());
//! let mut on = target_params_on(&[Target::Weights], &base, Channel::Vertical)?;
//! assert!(on.idle.contains(&"weights.w_hat".to_string())); // no rotation on the vertical channel
//! "weights.translation=1e-2:10".parse::<ParamRange>()?.apply(&mut on.params)?;
//! let x = on.params.iter().find(|p| p.name == "weights.translation").unwrap();
//! assert_eq!((x.lo, x.hi), (1e-2, 10.0));
//! # Ok::<(), mca_tuning::TuningError>(())
//! ```

use super::{Candidate, NormaliseBy, Param, Target, target_params};
use crate::error::{RangeProblem, TargetProblem, TuningError};
use crate::study::{Algo, Method};
use mca_cueing::config::channel_platform;
use mca_cueing::{Channel, WashoutConfig};
use std::str::FromStr;

/// The part of a cueing channel a search variable acts through ([`needs`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ChannelPart {
    /// Tilt coordination: the longitudinal and lateral channels ([`Channel::has_tilt`]).
    Tilt,
    /// The translation (specific force): every channel but yaw ([`Channel::translation`]).
    Translation,
    /// The rotation: every channel but vertical ([`Channel::rotation`]).
    Rotation,
}

impl ChannelPart {
    /// Whether `channel` has this part.
    pub const fn of(self, channel: Channel) -> bool {
        match self {
            ChannelPart::Tilt => channel.has_tilt(),
            ChannelPart::Translation => channel.translation().is_some(),
            ChannelPart::Rotation => channel.rotation().is_some(),
        }
    }

    /// The part, for messages: `"tilt coordination"`, `"translation (specific force)"` or
    /// `"rotation"`.
    pub const fn describe(self) -> &'static str {
        match self {
            ChannelPart::Tilt => "tilt coordination",
            ChannelPart::Translation => "translation (specific force)",
            ChannelPart::Rotation => "rotation",
        }
    }
}

/// The part of a channel search variable `name` ([`Candidate::set`]'s names) needs to act on
/// it: the tilt's limit and weights, the rotation target and the washout's `tilt.*` need tilt
/// coordination; the excess and frequency splits, the specific-force, position and velocity
/// weights and the washout's `translational.*` need the translation; the rotation's weights,
/// the pitch-rate predictor `decay_tau_w` and the washout's `rotational.*` need the rotation.
/// `None` for a variable that acts on every channel (`np`, `nc`, `decay_tau`,
/// `washout_prior.lambda`, an unknown name). An older MPC name is read as its current one
/// ([`crate::fidelity::param_name`]).
pub fn needs(name: &str) -> Option<ChannelPart> {
    match crate::fidelity::param_name(name) {
        "limits.tilt_rate_max"
        | "rotation_target_tau"
        | "weights.w_tilt"
        | "weights.dw_tilt"
        | "weights.w_rot" => Some(ChannelPart::Tilt),
        "excess_above"
        | "excess_tau"
        | "transient_hz"
        | "weights.f_hat"
        | "weights.translation"
        | "weights.velocity" => Some(ChannelPart::Translation),
        "weights.w_hat"
        | "weights.rotation"
        | "weights.rotation_rate"
        | "weights.d_rotation_rate"
        | "decay_tau_w" => Some(ChannelPart::Rotation),
        n if n.starts_with("tilt.") => Some(ChannelPart::Tilt),
        n if n.starts_with("translational.") => Some(ChannelPart::Translation),
        n if n.starts_with("rotational.") => Some(ChannelPart::Rotation),
        _ => None,
    }
}

/// Whether search variable `name` can change anything on `channel` (the vertical channel has no
/// rotation and no tilt, the yaw channel no translation and no tilt; [`mca_cueing::channel`]).
pub fn acts_on(channel: Channel, name: &str) -> bool {
    needs(name).is_none_or(|part| part.of(channel))
}

/// The search variables of a set of targets on a channel ([`target_params_on`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelParams {
    /// Every target's parameters ([`target_params`]), in the order of the targets.
    pub params: Vec<Param>,
    /// The names of those without effect on the channel (searched all the same), in order.
    pub idle: Vec<String>,
}

/// The parameters of `targets` (of base `base`) on `channel`, with the names of those that
/// cannot act on it ([`acts_on`]).
///
/// # Errors
/// Those of [`target_params`] (a target the base cannot take), and
/// [`TuningError::TargetOffChannel`] for a target none of whose parameters acts on `channel`
/// (`tilt` on the vertical channel, `excess` on the yaw channel, …), the first in order.
pub fn target_params_on(
    targets: &[Target],
    base: &Candidate,
    channel: Channel,
) -> Result<ChannelParams, TuningError> {
    let mut on = ChannelParams {
        params: Vec::new(),
        idle: Vec::new(),
    };
    for &target in targets {
        let these = target_params(target, base)?;
        let idle: Vec<String> = these
            .iter()
            .filter(|p| !acts_on(channel, &p.name))
            .map(|p| p.name.clone())
            .collect();
        if idle.len() == these.len() {
            // Every one of them needs a part (a variable without a need acts everywhere).
            if let Some(part) = these.iter().find_map(|p| needs(&p.name)) {
                return Err(TuningError::TargetOffChannel {
                    target,
                    channel,
                    params: idle,
                    needs: part,
                });
            }
        }
        on.idle.extend(idle);
        on.params.extend(these);
    }
    Ok(on)
}

impl Candidate {
    /// The base of a tuning on `channel` of the 6-DoF controller (`mca tune --channel`): as
    /// [`Candidate::longitudinal_only`] but on `channel`, and a washout put on that channel's
    /// platform of the 6-DoF default ([`channel_platform`]: the certified box, where `mca
    /// compare --channels all` runs it).
    ///
    /// # Errors
    /// [`TuningError::OtherChannel`] for a configuration of another channel than `channel`
    /// (other than the default), checked first; [`TuningError::Cueing`] for one that does not
    /// validate.
    pub fn on_channel(self, channel: Channel) -> Result<Self, TuningError> {
        let mut c = self.checked_on(channel)?;
        if let Candidate::Washout { platform, .. } = &mut c {
            *platform = Some(channel_platform(channel));
        }
        Ok(c)
    }

    /// The base of a longitudinal-only tuning (`mca tune` without `--channel`): its
    /// configuration's `channel` set to the longitudinal one (which a configuration that states
    /// none is at), validated; a washout keeps its platform (`None`: Table I's limits).
    ///
    /// # Errors
    /// As [`Candidate::on_channel`].
    pub fn longitudinal_only(self) -> Result<Self, TuningError> {
        self.checked_on(Channel::Longitudinal)
    }

    /// The candidate with its configuration's `channel` set to `channel` (a configuration that
    /// states none is at the default, longitudinal, and is taken as `channel`'s), validated.
    fn checked_on(mut self, channel: Channel) -> Result<Self, TuningError> {
        let own = match &mut self {
            Candidate::Mpc(c) => &mut c.channel,
            Candidate::Washout { washout, .. } => &mut washout.channel,
        };
        if *own != channel && *own != Channel::default() {
            return Err(TuningError::OtherChannel {
                configured: *own,
                wanted: channel,
            });
        }
        *own = channel;
        match &self {
            Candidate::Mpc(c) => {
                c.validate()?;
            }
            Candidate::Washout { washout, .. } => {
                washout.validate()?;
            }
        }
        Ok(self)
    }
}

/// A replacement of one search variable's range, `NAME=LO:HI` (`mca tune --range`, e.g.
/// `weights.w_rot=1e-2:1e8`): parsed by [`FromStr`], applied by [`ParamRange::apply`]; the
/// variable keeps its scale (log, linear or integer).
#[derive(Clone, Debug, PartialEq)]
pub struct ParamRange {
    /// The text parsed (named in the errors).
    pub spec: String,
    /// The variable's name, trimmed.
    pub name: String,
    /// The new lower bound.
    pub lo: f64,
    /// The new upper bound.
    pub hi: f64,
}

impl FromStr for ParamRange {
    type Err = TuningError;

    /// Parse `NAME=LO:HI` (spaces around the numbers and the name allowed).
    ///
    /// # Errors
    /// [`TuningError::Range`] with [`RangeProblem::Syntax`] without a `=` or without a `:`
    /// after it, [`RangeProblem::NotFinite`] for a bound that is not a finite number (`LO`
    /// first).
    fn from_str(spec: &str) -> Result<Self, TuningError> {
        let bad = |problem| TuningError::Range {
            spec: spec.to_string(),
            problem,
        };
        let (name, lohi) = spec
            .split_once('=')
            .ok_or_else(|| bad(RangeProblem::Syntax))?;
        let (lo, hi) = lohi
            .split_once(':')
            .ok_or_else(|| bad(RangeProblem::Syntax))?;
        let num = |v: &str| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(RangeProblem::NotFinite(v.to_string())))
        };
        Ok(Self {
            spec: spec.to_string(),
            name: name.trim().to_string(),
            lo: num(lo)?,
            hi: num(hi)?,
        })
    }
}

impl ParamRange {
    /// Set the range of the parameter of `params` it names (an older MPC name names its
    /// current one, [`crate::fidelity::param_name`]).
    ///
    /// # Errors
    /// [`TuningError::Range`] (nothing changed) with [`RangeProblem::NotTuned`] for a name not
    /// among `params`; with [`RangeProblem::LogBounds`] unless `0 < LO < HI` for a log-scaled
    /// variable, [`RangeProblem::IntegerBounds`] unless `LO < HI` are integers with `LO ≥ 1`
    /// for an integer one, [`RangeProblem::Bounds`] unless `LO < HI` for a linear one.
    pub fn apply(&self, params: &mut [Param]) -> Result<(), TuningError> {
        let bad = |problem| TuningError::Range {
            spec: self.spec.clone(),
            problem,
        };
        let names = params.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
        let name = crate::fidelity::param_name(&self.name);
        let Some(p) = params
            .iter_mut()
            .find(|p| p.name == self.name || p.name == name)
        else {
            return Err(bad(RangeProblem::NotTuned(names)));
        };
        let (lo, hi) = (self.lo, self.hi);
        if lo >= hi
            || (p.log && lo <= 0.0)
            || (p.integer && (lo < 1.0 || lo.fract() != 0.0 || hi.fract() != 0.0))
        {
            return Err(bad(if p.log {
                RangeProblem::LogBounds
            } else if p.integer {
                RangeProblem::IntegerBounds
            } else {
                RangeProblem::Bounds
            }));
        }
        (p.lo, p.hi) = (lo, hi);
        Ok(())
    }
}

/// `--span`: every parameter's range narrowed to `span` around the base candidate's value
/// ([`Param::around`]: decades for a log parameter, half-ranges for a linear one); an unset
/// optional field (`decay_tau_w`, `limits.tilt_rate_max`) centres on the middle of its search
/// range.
///
/// # Errors
/// [`TuningError::Span`] (nothing changed) unless `span` is finite and positive.
pub fn apply_span(span: f64, base: &Candidate, params: &mut [Param]) -> Result<(), TuningError> {
    if !(span.is_finite() && span > 0.0) {
        return Err(TuningError::Span { span });
    }
    for p in params.iter_mut() {
        let centre = base.get(&p.name).unwrap_or_else(|| {
            let (a, b) = p.search_bounds();
            p.value((a + b) / 2.0)
        });
        *p = p.around(centre, span);
    }
    Ok(())
}

/// Bounds replacing those of the searched horizons `np` and `nc` (`mca tune --tune horizons
/// --np-min …`); `None` keeps the range's own.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HorizonBounds {
    /// Lower bound of `np`.
    pub np_min: Option<usize>,
    /// Upper bound of `np`.
    pub np_max: Option<usize>,
    /// Lower bound of `nc`.
    pub nc_min: Option<usize>,
    /// Upper bound of `nc`.
    pub nc_max: Option<usize>,
}

impl HorizonBounds {
    /// Set the bounds given on the `np` and `nc` of `params`, then check every integer
    /// variable's bounds (also those set by a [`ParamRange`] or left built in).
    ///
    /// # Errors
    /// [`TuningError::IntegerBounds`] for the first integer variable whose bounds are not
    /// `1 ≤ lo ≤ hi` (the variables before it changed).
    pub fn apply(&self, params: &mut [Param]) -> Result<(), TuningError> {
        for p in params.iter_mut() {
            let (lo, hi) = match p.name.as_str() {
                "np" => (self.np_min, self.np_max),
                "nc" => (self.nc_min, self.nc_max),
                _ => (None, None),
            };
            if let Some(lo) = lo {
                p.lo = lo as f64;
            }
            if let Some(hi) = hi {
                p.hi = hi as f64;
            }
            if p.integer && !(p.lo >= 1.0 && p.lo <= p.hi) {
                return Err(TuningError::IntegerBounds {
                    name: p.name.clone(),
                    lo: p.lo,
                    hi: p.hi,
                });
            }
        }
        Ok(())
    }
}

/// The flags of the paper's horizon fitness (their ids as clap names them, and the flags), which
/// the fidelity targets refuse.
pub const HORIZON_ONLY: [(&str, &str); 4] = [
    ("w_com", "--w-com"),
    ("cost", "--cost"),
    ("threshold", "--threshold"),
    ("j_com_max", "--j-com-max"),
];

/// The horizon bounds (ids and flags), allowed with [`Target::Horizons`] only (they override
/// its ranges, [`HorizonBounds`]).
pub const HORIZON_BOUNDS: [(&str, &str); 4] = [
    ("np_min", "--np-min"),
    ("np_max", "--np-max"),
    ("nc_min", "--nc-min"),
    ("nc_max", "--nc-max"),
];

/// Refuse what does not go with the fidelity targets `targets` (not empty): the paper's
/// horizons among them, the washout with an MPC target, a target twice, `--algo tae`, a flag
/// of the horizon fitness ([`HORIZON_ONLY`]) and, without [`Target::Horizons`], a horizon
/// bound ([`HORIZON_BOUNDS`]); `is_given` tells whether a flag (by its id) was given.
///
/// # Errors
/// [`TuningError::Targets`] with the first problem, in that order.
pub fn check_targets(
    targets: &[Target],
    method: Method,
    is_given: &dyn Fn(&str) -> bool,
) -> Result<(), TuningError> {
    let refuse = |p| Err(TuningError::Targets(p));
    if targets.contains(&Target::PaperHorizons) {
        return refuse(TargetProblem::PaperHorizons);
    }
    if targets.contains(&Target::Washout) && targets.len() > 1 {
        return refuse(TargetProblem::WashoutWithMpc);
    }
    if let Some((_, t)) = targets
        .iter()
        .enumerate()
        .find(|(i, x)| targets[..*i].contains(x))
    {
        return refuse(TargetProblem::Twice(*t));
    }
    if method == Method::Tae {
        return refuse(TargetProblem::TrialAndError);
    }
    if let Some((_, flag)) = HORIZON_ONLY.iter().find(|(id, _)| is_given(id)) {
        return refuse(TargetProblem::HorizonFitness {
            flag,
            target: targets[0],
        });
    }
    if !targets.contains(&Target::Horizons) {
        if let Some((_, flag)) = HORIZON_BOUNDS.iter().find(|(id, _)| is_given(id)) {
            return refuse(TargetProblem::HorizonBound { flag });
        }
    }
    Ok(())
}

/// The washout the errors are normalised by ([`super::FidelitySettings::normalise_by`]) for
/// `--normalise-by by` with the tuned washout `tuned` (`--washout-config` of an MPC tuning):
/// `None` for the default washout, `tuned` for `tuned` and `both`.
///
/// # Errors
/// [`TargetProblem::NoWashoutToNormaliseBy`]: `tuned` or `both` without a tuned washout.
pub fn normalising_washout(
    by: NormaliseBy,
    tuned: Option<&WashoutConfig>,
) -> Result<Option<WashoutConfig>, TuningError> {
    match (by, tuned) {
        (NormaliseBy::Default, _) => Ok(None),
        (NormaliseBy::Tuned | NormaliseBy::Both, Some(w)) => Ok(Some(*w)),
        (by, None) => Err(TuningError::Targets(TargetProblem::NoWashoutToNormaliseBy(
            by,
        ))),
    }
}

/// The flags of the fidelity targets (ids and flags), which the paper's horizon tuning
/// refuses ([`check_paper_horizons`]).
pub const FIDELITY_ONLY: [(&str, &str); 8] = [
    ("washout_config", "--washout-config"),
    ("lambda_above", "--lambda-above"),
    ("objective", "--objective"),
    ("margin", "--margin"),
    ("normalise_by", "--normalise-by"),
    ("error", "--error"),
    ("span", "--span"),
    ("range", "--range"),
];

/// The algorithm of the paper's horizon tuning with `method`, refusing NSGA-II and the flags of
/// the fidelity targets ([`FIDELITY_ONLY`]; `is_given` tells whether a flag, by its id, was
/// given).
///
/// # Errors
/// [`TuningError::Targets`]: [`TargetProblem::Nsga2Horizons`], [`TargetProblem::FidelityFlag`].
pub fn check_paper_horizons(
    method: Method,
    is_given: &dyn Fn(&str) -> bool,
) -> Result<Algo, TuningError> {
    let Some(algo) = method.study_algo() else {
        return Err(TuningError::Targets(TargetProblem::Nsga2Horizons));
    };
    if let Some((_, flag)) = FIDELITY_ONLY.iter().find(|(id, _)| is_given(id)) {
        return Err(TuningError::Targets(TargetProblem::FidelityFlag { flag }));
    }
    Ok(algo)
}
