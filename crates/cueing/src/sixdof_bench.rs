//! The timed 6-DoF runs of `simulate` and `compare --channels all`, and the timed set-up of the
//! 6-DoF MPC the 6-DoF bench ([`crate::bench::bench_six_dof`]) times.
//!
//! ```
//! use mca_cueing::sixdof::SixDofConfig;
//! use mca_cueing::sixdof_bench;
//! use mca_cueing::Recording;
//! let cfg = SixDofConfig::default().with_horizons(60, 3).validate()?;
//! let drive = Recording::builtin_lap(cfg.dt())?.truncated(40)?;
//! let (run, setup_ms) = sixdof_bench::run_mpc(&cfg, &drive, &mut ())?;
//! assert!(setup_ms > 0.0);
//! assert_eq!(run.step_us.len(), 40);
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::closed_loop::{StepObserver, timed};
use crate::config::WashoutConfig;
use crate::controller::MpcCueing;
use crate::error::CueingError;
use crate::recording::Recording;
use crate::sixdof::{self, SixDof, SixDofRun, ValidatedSixDof};

/// The 6-DoF MPC of `cfg`, with the preview of the channels in `preview` mode loaded from
/// `scenario`, and its set-up time (ms). A channel that cannot be set up is
/// [`CueingError::ChannelSetup`].
pub fn timed_mpc(
    cfg: &ValidatedSixDof,
    scenario: &Recording,
) -> Result<(SixDof<MpcCueing>, f64), CueingError> {
    let (mpcs, setup_us) = timed(|| sixdof::channel_mpcs(cfg, Some(scenario)));
    let mpcs = mpcs.map_err(|e| CueingError::ChannelSetup {
        source: Box::new(e),
    })?;
    Ok((cfg.platform(sixdof::mpc_name(cfg), mpcs)?, setup_us * 1e-3))
}

/// The 6-DoF MPC of `cfg` run over `scenario` ([`sixdof::run_observed`] of [`timed_mpc`]), and
/// its set-up time (ms).
pub fn run_mpc<O>(
    cfg: &ValidatedSixDof,
    scenario: &Recording,
    obs: &mut O,
) -> Result<(SixDofRun, f64), CueingError>
where
    O: StepObserver<SixDof<MpcCueing>> + ?Sized,
{
    let (mut algo, setup_ms) = timed_mpc(cfg, scenario)?;
    Ok((
        sixdof::run_observed(&mut algo, scenario, cfg, obs)?,
        setup_ms,
    ))
}

/// The 6-DoF washout `washout` of `cfg` ([`sixdof::washout`]) run over `scenario`, and its
/// set-up time (ms).
pub fn run_washout(
    cfg: &ValidatedSixDof,
    washout: &WashoutConfig,
    scenario: &Recording,
) -> Result<(SixDofRun, f64), CueingError> {
    let (algo, setup_us) = timed(|| sixdof::washout(cfg, washout));
    Ok((sixdof::run(&mut algo?, scenario, cfg)?, setup_us * 1e-3))
}
