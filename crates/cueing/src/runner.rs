//! The offline single-channel runs ([`simulate`], [`simulate_washout`], [`run_closed_loop`]),
//! which record a [`Trajectory`] and its [`Metrics`] ([`Simulation`]).
//!
//! A single-channel run is a run of the one platform: the 6-DoF algorithm with one active
//! channel ([`SixDof::one_channel`]: the other channels are still) on the crate's midsize
//! geometry, through the closed loop every run goes through ([`crate::closed_loop`], re-exported
//! here). The channel's closed loop records the trajectory ([`ClosedLoop::recorder`]: row `k`
//! holds `t_k`, the command, the reference sensations and the platform's sensations and states at
//! `t_k`, the step's diagnostics and time), and every pose the platform commands is checked by
//! the platform's inverse kinematics ([`SixDof::step`]): the trajectory's
//! [`Trajectory::hexapod`] ([`crate::sixdof::run_channel`]).

pub use crate::closed_loop::{
    ClosedLoop, LoopRecorder, Step, StepObserver, StepRecorder, Stepped, run_loop, timed,
};

use crate::algorithm::CueingAlgorithm;
use crate::channel::Channel;
use crate::channel_drive::ChannelDrive;
use crate::config::ValidatedWashout;
use crate::config::{ValidatedConfig, ValidatedPlatform};
use crate::controller::MpcCueing;
use crate::error::{CueingError, field_err};
use crate::metrics::Metrics;
use crate::recording::MotionSample;
use crate::sixdof::{ChannelSlot, SixDof, run_channel};
use crate::trajectory::Trajectory;
use crate::washout::Washout;
use mca_hexapod::Geometry;

/// Result of [`simulate`]: the trajectory and its metrics.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The closed-loop trajectory (with the hexapod check filled in).
    pub trajectory: Trajectory,
    /// Its metrics.
    pub metrics: Metrics,
    /// Set-up time of the controller (prediction matrices, `H`, `A`, solver), ms.
    pub setup_ms: f64,
}

/// Build the MPC of `cfg`, run it over `scenario`, check the hexapod (the crate's midsize
/// geometry) and compute the metrics. The convenience entry point of the crate.
///
/// ```no_run
/// use mca_cueing::{Channel, CueingConfig, Recording, simulate};
/// let cfg = CueingConfig { np: 300, nc: 3, ..Default::default() }.validate()?;
/// let sim = simulate(&cfg, &Recording::builtin(cfg.dt())?.channel(Channel::Longitudinal)?)?;
/// println!("RMSE ω̂ = {}", sim.metrics.rmse_w_hat);
/// # Ok::<(), mca_cueing::CueingError>(())
/// ```
pub fn simulate(cfg: &ValidatedConfig, scenario: &ChannelDrive) -> Result<Simulation, CueingError> {
    simulate_observed(cfg, scenario, &mut ())
}

/// [`simulate`] with an observer of the closed loop, e.g. to show progress: it sees the MPC
/// after its reset, before each step and after it with the channel's sample, command,
/// diagnostics and step time, as [`ClosedLoop::run_observed`]'s observers do.
pub fn simulate_observed<O: StepObserver<MpcCueing> + ?Sized>(
    cfg: &ValidatedConfig,
    scenario: &ChannelDrive,
    obs: &mut O,
) -> Result<Simulation, CueingError> {
    let (mpc, setup_us) = timed(|| {
        let mut mpc = MpcCueing::new(cfg)?;
        if cfg.reference() == crate::config::ReferenceMode::Preview {
            mpc.load_preview(scenario)?;
        }
        Ok::<_, CueingError>(mpc)
    });
    let mut mpc = mpc?;
    let mut watch = ChannelObserver {
        obs,
        channel: cfg.channel(),
    };
    let (trajectory, metrics) = run_one(&mut mpc, scenario, cfg, &mut watch)?;
    Ok(Simulation {
        trajectory,
        metrics,
        setup_ms: setup_us * 1e-3,
    })
}

/// Run any algorithm over a scenario with the closed loop of the platform `cfg` and compute its
/// metrics (hexapod check included): the algorithm cues `cfg`'s channel of the platform with
/// one active channel ([`SixDof::one_channel`], the crate's midsize geometry). For plugging in
/// other algorithms (e.g. a washout filter); a `&ValidatedConfig` is a platform too.
pub fn run_closed_loop<A: CueingAlgorithm + ?Sized>(
    algo: &mut A,
    scenario: &ChannelDrive,
    cfg: &ValidatedPlatform,
) -> Result<(Trajectory, Metrics), CueingError> {
    run_one(algo, scenario, cfg, &mut ())
}

/// The platform of `cfg` with `algo` on its one active channel, run over `scenario`
/// ([`run_channel`]; its trajectory carries the hexapod check), and the metrics.
fn run_one<A, O>(
    algo: &mut A,
    scenario: &ChannelDrive,
    cfg: &ValidatedPlatform,
    obs: &mut O,
) -> Result<(Trajectory, Metrics), CueingError>
where
    A: CueingAlgorithm + ?Sized,
    O: for<'a> StepObserver<SixDof<ChannelSlot<&'a mut A>>>,
{
    let closed_loop = ClosedLoop::from_config(cfg)?;
    let mut platform = SixDof::one_channel(cfg, ChannelSlot::Active(algo), Geometry::midsize())?;
    let trajectory = run_channel(&mut platform, scenario, &closed_loop, obs)?;
    let metrics = Metrics::compute(&trajectory, cfg.limits());
    Ok((trajectory, metrics))
}

/// A channel algorithm's observer watching the platform it cues ([`run_one`]): it sees the
/// algorithm, the channel's sample ([`Channel::project`]), command, diagnostics and step time.
struct ChannelObserver<'o, O: ?Sized> {
    obs: &'o mut O,
    channel: Channel,
}

impl<'a, M, O> StepObserver<SixDof<ChannelSlot<&'a mut M>>> for ChannelObserver<'_, O>
where
    M: CueingAlgorithm + ?Sized,
    O: StepObserver<M> + ?Sized,
{
    fn start(&mut self, algo: &mut SixDof<ChannelSlot<&'a mut M>>, steps: usize) {
        if let Some(m) = algo.channels_mut()[self.channel.index()].active_mut() {
            self.obs.start(&mut **m, steps);
        }
    }
    fn before_step(
        &mut self,
        algo: &mut SixDof<ChannelSlot<&'a mut M>>,
        index: usize,
        sample: &MotionSample,
    ) {
        let s = self.channel.project(sample);
        if let Some(m) = algo.channels_mut()[self.channel.index()].active_mut() {
            self.obs.before_step(&mut **m, index, &s);
        }
    }
    fn after_step(
        &mut self,
        algo: &mut SixDof<ChannelSlot<&'a mut M>>,
        step: &Step<'_, SixDof<ChannelSlot<&'a mut M>>>,
    ) {
        let (st, i) = (step.diagnostics, self.channel.index());
        let s = self.channel.project(step.sample);
        let seen = Step::new(
            step.index,
            &s,
            &st.commands[i],
            &st.diagnostics[i],
            st.channel_us[i],
        );
        if let Some(m) = algo.channels_mut()[i].active_mut() {
            self.obs.after_step(&mut **m, &seen);
        }
    }
}

/// Build the washout of `params` at the sample time of `cfg`, run it over `scenario` through the
/// same platform and closed loop as the MPC ([`run_closed_loop`]: plant, reference and limits
/// of `cfg`, hexapod check) and compute its metrics: the washout counterpart of
/// [`simulate`].
///
/// # Errors
/// [`CueingError::InvalidConfig`] naming `"scaling.translational"` / `"scaling.rotational"` if
/// the washout's scaling differs from `cfg`'s (the reference sensations are computed with
/// `cfg`'s, so the comparison would be meaningless); otherwise the runner's errors.
///
/// ```
/// use mca_cueing::{Channel, PlatformConfig, Recording};
/// use mca_cueing::runner::simulate_washout;
/// use mca_cueing::config::WashoutConfig;
/// let cfg = PlatformConfig::longitudinal().validate()?;
/// let scenario = Recording::builtin(cfg.dt())?.channel(Channel::Longitudinal)?.truncated(500)?;
/// let sim = simulate_washout(&cfg, &WashoutConfig::default().validate()?, &scenario)?;
/// assert_eq!(sim.metrics.algorithm, "washout");
/// assert_eq!(sim.metrics.workspace_violations, 0);
/// # Ok::<(), mca_cueing::CueingError>(())
/// ```
pub fn simulate_washout(
    cfg: &ValidatedPlatform,
    params: &ValidatedWashout,
    scenario: &ChannelDrive,
) -> Result<Simulation, CueingError> {
    let (mine, theirs) = (params.config().scaling, *cfg.scaling());
    if mine.translational != theirs.translational {
        return Err(field_err(
            "scaling.translational",
            mine.translational,
            &format!(
                "the washout's scaling must equal the cueing configuration's ({})",
                theirs.translational
            ),
        ));
    }
    if mine.rotational != theirs.rotational {
        return Err(field_err(
            "scaling.rotational",
            mine.rotational,
            &format!(
                "the washout's scaling must equal the cueing configuration's ({})",
                theirs.rotational
            ),
        ));
    }
    let (washout, setup_us) =
        timed(|| Ok::<_, CueingError>(Washout::new(params, cfg.dt())?.with_limits(cfg.limits())));
    let mut washout = washout?;
    let (trajectory, metrics) = run_closed_loop(&mut washout, scenario, cfg)?;
    Ok(Simulation {
        trajectory,
        metrics,
        setup_ms: setup_us * 1e-3,
    })
}
