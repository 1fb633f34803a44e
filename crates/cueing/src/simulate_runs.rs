//! The runs of `mca simulate` (one channel or the four of the 6-DoF platform) and
//! `mca compare --channels all`: which washout a run uses, the closed loop of one channel,
//! what a 6-DoF run needed to stay safe, and the files each command writes.

use crate::error::CueingError;
use crate::sixdof::{SixDofRun, ValidatedSixDof};
use crate::status::Safety;
use crate::{
    AlgorithmKind, Channel, ChannelDrive, MpcCueing, PlatformConfig, Simulation, StepObserver,
    ValidatedConfig, ValidatedWashout, WashoutConfig,
};
use std::path::Path;

/// The files `mca simulate` writes for one channel.
pub const SIMULATE_FILES: [&str; 5] = [
    "trajectory.csv",
    "metrics.json",
    "sensations.svg",
    "errors.svg",
    "platform.svg",
];

/// The files `mca compare --channels all` writes.
pub const COMPARE_SIX_DOF_FILES: [&str; 2] = ["compare6.md", "compare6.json"];

/// Every file `mca simulate --channels all` can write: a trajectory per channel, `pose.csv`,
/// `metrics.json` and a sheet per channel (also with `--no-plots`: an earlier run's sheets
/// count as its results).
pub fn simulate_six_dof_files() -> Vec<String> {
    let mut v: Vec<String> = Channel::ALL
        .iter()
        .map(|c| format!("trajectory-{c}.csv"))
        .collect();
    v.push("pose.csv".into());
    v.push("metrics.json".into());
    v.extend(Channel::ALL.iter().map(|c| format!("sensations-{c}.svg")));
    v
}

/// Refuse a washout configuration (`given`) for a run of the MPC
/// ([`CueingError::WashoutConfigUnused`]).
pub fn check_washout_flag(given: bool, algorithm: AlgorithmKind) -> Result<(), CueingError> {
    if given && algorithm != AlgorithmKind::Washout {
        return Err(CueingError::WashoutConfigUnused);
    }
    Ok(())
}

/// Refuse `--solver` (`solver`) and `--reference` (`reference`) for a 6-DoF run
/// ([`CueingError::LongitudinalOnlyFlag`]): they set the longitudinal controller, and each
/// channel's are fields of the 6-DoF configuration.
pub fn refuse_longitudinal_flags(solver: bool, reference: bool) -> Result<(), CueingError> {
    for (flag, given) in [("--solver", solver), ("--reference", reference)] {
        if given {
            return Err(CueingError::LongitudinalOnlyFlag { flag });
        }
    }
    Ok(())
}

/// The validated washout of a one-channel run: the file `path` (whatever `algorithm`; see
/// [`check_washout_flag`]), else the default for the washout, else none (the MPC).
pub fn longitudinal_washout(
    path: Option<&Path>,
    algorithm: AlgorithmKind,
) -> Result<Option<ValidatedWashout>, CueingError> {
    Ok(match (path, algorithm) {
        (Some(p), _) => Some(WashoutConfig::read(p)?.validate()?),
        (None, AlgorithmKind::Washout) => Some(WashoutConfig::default().validate()?),
        (None, AlgorithmKind::Mpc) => None,
    })
}

/// The closed loop of a one-channel run over `scenario`: the MPC of `cfg` (observed by `obs`),
/// or the washout `washout` on `cfg`'s platform if it came from a file (`config_given`), else
/// on the longitudinal platform.
pub fn simulate_one<O: StepObserver<MpcCueing> + ?Sized>(
    cfg: &ValidatedConfig,
    washout: Option<&ValidatedWashout>,
    config_given: bool,
    scenario: &ChannelDrive,
    obs: &mut O,
) -> Result<Simulation, CueingError> {
    match washout {
        None => crate::simulate_observed(cfg, scenario, obs),
        Some(w) => {
            let platform = match config_given {
                true => cfg.platform().clone(),
                false => PlatformConfig::longitudinal().validate()?,
            };
            crate::simulate_washout(&platform, w, scenario)
        }
    }
}

/// The washout of a 6-DoF run: the file `path` (or the default), validated
/// ([`CueingError::WashoutInvalid`] naming it), with the scaling of every channel of `cfg`
/// (the reference the washout is measured against;
/// [`ValidatedSixDof::check_washout_scaling`]).
pub fn six_dof_washout(
    path: Option<&Path>,
    cfg: &ValidatedSixDof,
) -> Result<WashoutConfig, CueingError> {
    let w = match path {
        Some(p) => WashoutConfig::read(p)?,
        None => WashoutConfig::default(),
    };
    let what = path.map_or("the default washout".to_string(), |p| {
        format!("--washout-config {}", p.display())
    });
    w.validate().map_err(|e| CueingError::WashoutInvalid {
        washout: what.clone(),
        source: Box::new(e),
    })?;
    cfg.check_washout_scaling(&w, &what)?;
    Ok(w)
}

/// What a 6-DoF run needed to stay safe, labelled: each channel's (`longitudinal channel`, …,
/// from its metrics) in [`Channel::ALL`] order, then the pose checks' (`pose`: positions
/// outside the box as workspace violations, legs outside their strokes).
pub fn six_dof_safety(run: &SixDofRun) -> Vec<(String, Safety)> {
    let mut parts: Vec<(String, Safety)> = Channel::ALL
        .iter()
        .map(|&c| (format!("{c} channel"), Safety::of(run.metrics(c))))
        .collect();
    let pose = Safety {
        workspace: run.cartesian_violations,
        legs: run.leg_violations,
        ..Safety::default()
    };
    parts.push(("pose".to_string(), pose));
    parts
}
