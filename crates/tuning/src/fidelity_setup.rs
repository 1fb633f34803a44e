//! The set-up of a fidelity tuning (`mca tune --tune weights|predictor|horizons|washout`) from
//! its flags, once the configuration files are read: the base candidate on the tuned channel
//! ([`base_on_channel`]), the searched variables refined by `--range`, `--span` and the horizon
//! bounds ([`refine`]), the note on the variables idle on the channel ([`idle_note`]), the
//! objective's settings ([`settings`]) and the sample time of the drives ([`drive_dt`]).
//!
//! ```
//! use mca_cueing::Channel;
//! use mca_tuning::fidelity_setup::idle_note;
//!
//! assert_eq!(idle_note(&[], Channel::Yaw), None);
//! let note = idle_note(&["tilt.gain".into()], Channel::Yaw).unwrap();
//! assert!(note.starts_with("note: --channel yaw: tilt.gain has no effect on this channel"));
//! ```

use crate::TuningError;
use crate::error::TargetProblem;
use crate::fidelity::space::normalising_washout;
use crate::fidelity::{
    Candidate, ErrorMeasure, FidelitySettings, HorizonBounds, NormaliseBy, Objective, Param,
    ParamRange, apply_span,
};
use mca_cueing::config::PlatformConfig;
use mca_cueing::{Channel, CueingConfig, WashoutConfig};

/// Refuse `--config` (the MPC's base) for `--tune washout` (`washout`), before any file is
/// read.
///
/// # Errors
/// [`TargetProblem::ConfigForWashout`].
pub fn check_base_flags(washout: bool, config_given: bool) -> Result<(), TuningError> {
    if washout && config_given {
        return Err(TuningError::Targets(TargetProblem::ConfigForWashout));
    }
    Ok(())
}

/// The MPC's base configuration without `--config`: the 6-DoF default of `channel` if given,
/// else the longitudinal-only default (the controller `mca simulate` runs).
pub fn default_mpc(channel: Option<Channel>) -> CueingConfig {
    match channel {
        Some(c) => mca_cueing::sixdof::channel_default(c),
        None => CueingConfig::default(),
    }
}

/// The flag that gives `base`: `--washout-config` for a washout, `--config` for an MPC.
fn base_flag(base: &Candidate) -> &'static str {
    match base {
        Candidate::Washout { .. } => "--washout-config",
        Candidate::Mpc(_) => "--config",
    }
}

/// `base` on `channel` of the 6-DoF controller (`--channel`, [`Candidate::on_channel`]: a
/// washout in that channel's box) or, without one, on the longitudinal channel alone
/// ([`Candidate::longitudinal_only`]: a washout on Table I's limits), validated, the errors
/// naming its flag.
///
/// # Errors
/// [`TuningError::BaseChannel`] if the file configures another channel, else
/// [`TuningError::Flag`] around the validation's error.
pub fn base_on_channel(
    base: Candidate,
    channel: Option<Channel>,
) -> Result<Candidate, TuningError> {
    let flag = base_flag(&base);
    match channel {
        Some(c) => base.on_channel(c),
        None => base.longitudinal_only(),
    }
    .map_err(|e| match e {
        TuningError::OtherChannel { configured, wanted } => TuningError::BaseChannel {
            flag,
            configured,
            wanted,
        },
        e => TuningError::Flag {
            flag,
            source: Box::new(e),
        },
    })
}

/// The note on the searched variables `idle` on `channel` (searched all the same, without
/// effect), `None` if there are none.
pub fn idle_note(idle: &[String], channel: Channel) -> Option<String> {
    let one = idle.len() == 1;
    (!idle.is_empty()).then(|| {
        format!(
            "note: --channel {channel}: {} {} no effect on this channel ({}); searched, but \
             {} value does not change the result",
            idle.join(", "),
            if one { "has" } else { "have" },
            channel.parts(),
            if one { "its" } else { "their" }
        )
    })
}

/// Refine the searched variables `params` of `base`: each `--range NAME=LO:HI` of `ranges`,
/// then `--span`, then the horizon bounds given.
///
/// # Errors
/// [`TuningError::Range`], [`TuningError::Span`], or [`TuningError::Flag`]
/// (`--tune horizons`) around [`TuningError::IntegerBounds`].
pub fn refine(
    params: &mut [Param],
    base: &Candidate,
    ranges: &[String],
    span: Option<f64>,
    bounds: HorizonBounds,
) -> Result<(), TuningError> {
    for spec in ranges {
        spec.parse::<ParamRange>()?.apply(params)?;
    }
    if let Some(span) = span {
        apply_span(span, base, params)?;
    }
    bounds.apply(params).map_err(|e| TuningError::Flag {
        flag: "--tune horizons",
        source: Box::new(e),
    })
}

/// The tuned washout of `--washout-config` scored next to an MPC tuning, validated.
///
/// # Errors
/// [`TuningError::Config`] naming `--washout-config`.
pub fn check_tuned_washout(w: WashoutConfig) -> Result<WashoutConfig, TuningError> {
    w.validate().map_err(|source| TuningError::Config {
        context: "--washout-config".into(),
        source,
    })?;
    Ok(w)
}

/// The sample time of the training drives: that of the base's platform (the MPC's, a
/// washout's, or its channel's preset: [`Candidate::washout_platform`]).
pub fn drive_dt(base: &Candidate) -> f64 {
    base.washout_platform()
        .map_or_else(|| PlatformConfig::preset(base.channel()).dt, |p| p.dt)
}

/// The objective's settings: `λ`, the objective and its margin, the error measure, and the
/// washout `by` names to normalise by (`tuned`: the `--washout-config` washout).
///
/// # Errors
/// [`TargetProblem::NoWashoutToNormaliseBy`] for `tuned` or `both` without a tuned washout.
pub fn settings(
    lambda_above: f64,
    (objective, margin): (Objective, f64),
    error: ErrorMeasure,
    by: NormaliseBy,
    tuned: Option<&WashoutConfig>,
) -> Result<FidelitySettings, TuningError> {
    Ok(FidelitySettings {
        lambda_above,
        objective,
        margin,
        normalise_by: normalising_washout(by, tuned)?,
        best_of_default: by == NormaliseBy::Both,
        error,
    })
}

/// The drive specs of a tuning: `specs` (`--scenario`), or without any the built-in drive —
/// `builtin`, or the 6-DoF lap `builtin-lap` for a `channel` of the 6-DoF controller.
pub fn drive_specs(specs: &[String], channel: Option<Channel>) -> Vec<String> {
    if !specs.is_empty() {
        return specs.to_vec();
    }
    let builtin = if channel.is_some() {
        "builtin-lap"
    } else {
        "builtin"
    };
    vec![builtin.to_string()]
}
