//! The offline closed loop every run goes through, which records a [`Trajectory`].
//!
//! [`ClosedLoop::run`] feeds a [`ChannelDrive`] sample by sample to any [`CueingAlgorithm`] and
//! simulates the MCA plant ([`McaPlant`]) with the commands it returns, independently of whatever
//! model the algorithm keeps internally. Row `k` of the trajectory holds
//!
//! * `t_k`, the command `u_k = [a_x, ω_θ]` applied over `[t_k, t_k + dt)`,
//! * the reference sensations `f̂_ref[k]`, `ω̂_ref[k]` ([`crate::reference`]),
//! * the platform sensations and states `y_k = C x_k + D u_k = [f̂, ω̂, x, v, θ]` at `t_k`,
//!
//! with the platform at rest in the neutral pose at `t_0` (`x_0 = 0`). The wall-clock time of
//! each `step` call is recorded (µs), as are the algorithm's diagnostics.
//!
//! **One closed loop.** [`run_loop`] is the loop every offline run goes through: it resets what
//! it steps ([`Stepped`]: a channel's [`CueingAlgorithm`], or the 6-DoF platform
//! [`crate::sixdof::SixDof`]), times each step call alone and hands each step to a
//! [`StepRecorder`] (a channel's [`LoopRecorder`]: the plant simulation above; the 6-DoF run's:
//! its active channels' recorders and the pose check's rows) and to the observers.
//! [`ClosedLoop::run_observed`] is it with one [`LoopRecorder`], [`crate::sixdof::run_observed`]
//! and [`crate::sixdof::run_channel`] with the 6-DoF platform's recorders.
//!
//! **Observers.** A run can be watched step by step without wrapping the algorithm: a
//! [`StepObserver`] gets the algorithm (`&mut`) after its reset, before each step and after it,
//! with a [`Step`] (index, sample, command, diagnostics, step time). [`ClosedLoop::run_observed`],
//! [`crate::runner::simulate_observed`] and the 6-DoF [`crate::sixdof::run_observed`] take one;
//! the plain functions run with `()`, the observer that does nothing. The step time is the loop's
//! own measurement around the step call (the trajectory's `step_us`), so no observer's work is
//! in it; the observers see it in [`Step::step_us`].

use crate::algorithm::{CueingAlgorithm, PlatformCommand, StepDiagnostics};
use crate::channel::Channel;
use crate::channel_drive::{ChannelDrive, ChannelSample};
use crate::config::{Scaling, ValidatedPlatform};
use crate::error::CueingError;
use crate::plant::{McaPlant, NY, PlantSim, VestibularModels, Y_F_HAT, Y_THETA, Y_V, Y_W_HAT, Y_X};
use crate::plausibility::Plausibility;
use crate::reference::ReferenceGenerator;
use crate::trajectory::Trajectory;
use std::time::Instant;

/// What a closed loop steps, for its observers ([`StepObserver`]): every [`CueingAlgorithm`]
/// (one channel: [`ChannelSample`] in, [`PlatformCommand`] out, [`StepDiagnostics`]) and the
/// 6-DoF platform [`crate::sixdof::SixDof`] (a [`crate::MotionSample`] in, a
/// [`crate::MotionCommand`] out, its [`crate::sixdof::SixDofStep`]).
/// The closed loop ([`run_loop`]) drives it through these three methods, named apart from the
/// algorithms' own `reset`, `step` and `diagnostics` (which they call).
pub trait Stepped {
    /// The sample one step consumes.
    type Sample;
    /// The command one step returns.
    type Command;
    /// What a step reports besides its command.
    type Diagnostics;
    /// Return to rest before a run ([`CueingAlgorithm::reset`], [`crate::sixdof::SixDof::reset`]).
    fn rewind(&mut self);
    /// One step: the command for `[t_k, t_k + dt)` ([`CueingAlgorithm::step`],
    /// [`crate::sixdof::SixDof::step`]).
    fn advance(&mut self, sample: &Self::Sample) -> Result<Self::Command, CueingError>;
    /// What the last step reported besides its command ([`CueingAlgorithm::diagnostics`],
    /// [`crate::sixdof::SixDof::last`]).
    fn step_report(&self) -> Self::Diagnostics;
}

impl<T: CueingAlgorithm + ?Sized> Stepped for T {
    type Sample = ChannelSample;
    type Command = PlatformCommand;
    type Diagnostics = StepDiagnostics;
    fn rewind(&mut self) {
        self.reset();
    }
    fn advance(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        self.step(sample)
    }
    fn step_report(&self) -> StepDiagnostics {
        self.diagnostics()
    }
}

/// One step of a closed loop as its observers see it ([`StepObserver::after_step`]).
pub struct Step<'a, A: Stepped + ?Sized> {
    /// The step's index `k` (row `k` of the trajectory).
    pub index: usize,
    /// The sample at `t_k`.
    pub sample: &'a A::Sample,
    /// The command the algorithm returned for `[t_k, t_k + dt)`.
    pub command: &'a A::Command,
    /// What the step reported besides the command.
    pub diagnostics: &'a A::Diagnostics,
    /// Wall-clock time of the step call alone (µs): the trajectory's `step_us`.
    pub step_us: f64,
}

impl<'a, A: Stepped + ?Sized> Step<'a, A> {
    /// A step's view.
    pub fn new(
        index: usize,
        sample: &'a A::Sample,
        command: &'a A::Command,
        diagnostics: &'a A::Diagnostics,
        step_us: f64,
    ) -> Self {
        Self {
            index,
            sample,
            command,
            diagnostics,
            step_us,
        }
    }
}

/// Watches a closed loop ([`ClosedLoop::run_observed`], [`crate::sixdof::run_observed`]) step by
/// step, with the algorithm at hand (`&mut`: e.g. to switch a recording on before a window of
/// steps and read what it recorded after each). Every method does nothing by default; `()` is
/// the loop without an observer, a pair `(a, b)` runs `a`'s hooks, then `b`'s. The hooks run
/// outside the timed step call and must not allocate per step: the loop allocates nothing
/// after its start.
pub trait StepObserver<A: Stepped + ?Sized> {
    /// After the algorithm's reset, before the first step: the run will take `steps` steps.
    fn start(&mut self, _algo: &mut A, _steps: usize) {}
    /// Before step `index` with `sample`.
    fn before_step(&mut self, _algo: &mut A, _index: usize, _sample: &A::Sample) {}
    /// After a step (and its trajectory row) was recorded.
    fn after_step(&mut self, _algo: &mut A, _step: &Step<'_, A>) {}
}

impl<A: Stepped + ?Sized> StepObserver<A> for () {}

impl<A: Stepped + ?Sized, O: StepObserver<A> + ?Sized> StepObserver<A> for &mut O {
    fn start(&mut self, algo: &mut A, steps: usize) {
        (**self).start(algo, steps);
    }
    fn before_step(&mut self, algo: &mut A, index: usize, sample: &A::Sample) {
        (**self).before_step(algo, index, sample);
    }
    fn after_step(&mut self, algo: &mut A, step: &Step<'_, A>) {
        (**self).after_step(algo, step);
    }
}

impl<A: Stepped + ?Sized, O1: StepObserver<A>, O2: StepObserver<A>> StepObserver<A> for (O1, O2) {
    fn start(&mut self, algo: &mut A, steps: usize) {
        self.0.start(algo, steps);
        self.1.start(algo, steps);
    }
    fn before_step(&mut self, algo: &mut A, index: usize, sample: &A::Sample) {
        self.0.before_step(algo, index, sample);
        self.1.before_step(algo, index, sample);
    }
    fn after_step(&mut self, algo: &mut A, step: &Step<'_, A>) {
        self.0.after_step(algo, step);
        self.1.after_step(algo, step);
    }
}

/// What a closed loop ([`run_loop`]) keeps of each step: one channel's trajectory
/// ([`LoopRecorder`]), or the 6-DoF platform's channel trajectories, poses and counts.
pub trait StepRecorder<A: Stepped + ?Sized> {
    /// Record `step` of `algo` (after the step, before the observers' [`StepObserver::after_step`]).
    ///
    /// # Errors
    /// Whatever makes the step unrecordable (e.g. a non-finite command); the run stops with it.
    fn record(&mut self, algo: &A, step: &Step<'_, A>) -> Result<(), CueingError>;
}

/// The closed loop, the one every run goes through (one channel: [`ClosedLoop::run_observed`];
/// the 6-DoF platform: [`crate::sixdof::run_observed`]): [`Stepped::rewind`], then for each of
/// the `steps` samples (`sample(k)`) the observers' [`StepObserver::before_step`], the step
/// (timed alone: [`Step::step_us`]), its report, `rec`'s record and the observers'
/// [`StepObserver::after_step`]. Allocates nothing itself.
///
/// # Errors
/// The first error of a step or of `rec`; the run stops there.
pub fn run_loop<A, R, O>(
    algo: &mut A,
    steps: usize,
    sample: impl Fn(usize) -> A::Sample,
    rec: &mut R,
    obs: &mut O,
) -> Result<(), CueingError>
where
    A: Stepped + ?Sized,
    R: StepRecorder<A> + ?Sized,
    O: StepObserver<A> + ?Sized,
{
    algo.rewind();
    obs.start(algo, steps);
    for k in 0..steps {
        let s = sample(k);
        obs.before_step(algo, k, &s);
        let (cmd, us) = timed(|| algo.advance(&s));
        let cmd = cmd?;
        let d = algo.step_report();
        let step = Step::new(k, &s, &cmd, &d, us);
        rec.record(algo, &step)?;
        obs.after_step(algo, &step);
    }
    Ok(())
}

/// `f()` and its wall-clock time (µs): how the closed loops time a step.
pub fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let start = Instant::now();
    let out = f();
    (out, start.elapsed().as_secs_f64() * 1e6)
}

/// Everything the runner needs besides the algorithm: the plant to simulate and the reference.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    channel: Channel,
    plant: McaPlant,
    models: VestibularModels,
    scaling: Scaling,
    plausible: Plausibility,
}

impl ClosedLoop {
    /// A closed loop with the given vestibular models, scaling and sample time.
    pub fn new(models: VestibularModels, scaling: Scaling, dt: f64) -> Result<Self, CueingError> {
        Ok(Self {
            channel: Channel::Longitudinal,
            plant: McaPlant::new(&models, dt)?,
            models,
            scaling,
            plausible: Plausibility::default(),
        })
    }

    /// The same with other plausibility bounds for the reference sensations (the vehicle
    /// samples are guarded as the controllers guard them, [`crate::envelope`]).
    pub fn with_plausibility(mut self, bounds: Plausibility) -> Self {
        self.plausible = bounds;
        self
    }

    /// The closed loop a configuration describes.
    pub fn from_config(cfg: &ValidatedPlatform) -> Result<Self, CueingError> {
        Ok(Self::new(cfg.models(), *cfg.scaling(), cfg.dt())?
            .with_plausibility(*cfg.plausible())
            .for_channel(cfg.channel()))
    }

    /// The same loop labelled as `channel`'s (its trajectories carry it, and the metrics use
    /// that channel's perception threshold). The models must be the channel's
    /// ([`VestibularModels::for_channel`]).
    pub fn for_channel(mut self, channel: Channel) -> Self {
        self.channel = channel;
        self
    }

    /// The channel whose loop this is.
    pub fn channel(&self) -> Channel {
        self.channel
    }

    /// The simulated plant.
    pub fn plant(&self) -> &McaPlant {
        &self.plant
    }

    /// Run `algo` over `scenario` (after [`CueingAlgorithm::reset`]).
    pub fn run<A: CueingAlgorithm + ?Sized>(
        &self,
        algo: &mut A,
        scenario: &ChannelDrive,
    ) -> Result<Trajectory, CueingError> {
        self.run_observed(algo, scenario, &mut ())
    }

    /// [`ClosedLoop::run`] with an observer: `obs` sees the algorithm after its reset
    /// ([`StepObserver::start`]), before each step and after it with the sample, the command,
    /// the diagnostics and the step's time ([`Step`]). The step time is taken around
    /// [`CueingAlgorithm::step`] alone, so the observer's own work is not in it.
    pub fn run_observed<A, O>(
        &self,
        algo: &mut A,
        scenario: &ChannelDrive,
        obs: &mut O,
    ) -> Result<Trajectory, CueingError>
    where
        A: CueingAlgorithm + ?Sized,
        O: StepObserver<A> + ?Sized,
    {
        self.check_dt(scenario.dt())?;
        let mut rec = self.recorder(algo.name(), scenario.len())?;
        run_loop(algo, scenario.len(), |k| scenario.sample(k), &mut rec, obs)?;
        Ok(rec.finish())
    }

    /// An error unless `dt` is the loop's sample time.
    pub fn check_dt(&self, dt: f64) -> Result<(), CueingError> {
        let own = self.plant.dt();
        if (dt - own).abs() > 1e-12 * own.max(1.0) {
            return Err(CueingError::InvalidScenario {
                reason: format!("scenario dt = {dt} differs from the controller's dt = {own}"),
            });
        }
        Ok(())
    }

    /// The closed loop in streaming form: feed it each sample with the command an algorithm
    /// returned for it ([`LoopRecorder::record`]), in time order from rest, and it simulates the
    /// plant and appends the trajectory row. [`ClosedLoop::run`] is this around one algorithm; the
    /// 6-DoF runner ([`crate::sixdof`]) drives one recorder per channel.
    pub fn recorder(&self, algorithm: &str, capacity: usize) -> Result<LoopRecorder, CueingError> {
        let dt = self.plant.dt();
        Ok(LoopRecorder {
            reference: ReferenceGenerator::new(&self.models, self.scaling, dt)?
                .with_plausibility(self.plausible),
            sim: PlantSim::new(self.plant.discrete()),
            y: [0.0; NY],
            traj: Trajectory {
                channel: self.channel,
                ..Trajectory::with_capacity(algorithm, dt, capacity)
            },
        })
    }
}

/// One closed loop in streaming form ([`ClosedLoop::recorder`]).
#[derive(Clone, Debug)]
pub struct LoopRecorder {
    reference: ReferenceGenerator,
    sim: PlantSim,
    y: [f64; NY],
    traj: Trajectory,
}

/// A channel's recorder in [`run_loop`]: [`LoopRecorder::record`] of each step.
impl<A: CueingAlgorithm + ?Sized> StepRecorder<A> for LoopRecorder {
    fn record(&mut self, algo: &A, step: &Step<'_, A>) -> Result<(), CueingError> {
        LoopRecorder::record(
            self,
            step.sample,
            *step.command,
            *step.diagnostics,
            step.step_us,
            algo.name(),
        )
    }
}

impl LoopRecorder {
    /// Record sample `s`, the command `cmd` the algorithm returned for it (held over
    /// `[t_k, t_k + dt)`), its diagnostics and step time (µs); advance the plant.
    ///
    /// # Errors
    /// [`CueingError::Stream`] for a non-finite command (naming `algorithm`); the reference's
    /// errors for a non-finite sample.
    pub fn record(
        &mut self,
        s: &ChannelSample,
        cmd: PlatformCommand,
        d: StepDiagnostics,
        us: f64,
        algorithm: &str,
    ) -> Result<(), CueingError> {
        let k = self.traj.len();
        let u = [cmd.a_x, cmd.w_pitch];
        if !(u[0].is_finite() && u[1].is_finite()) {
            return Err(CueingError::Stream {
                index: k,
                t: s.t,
                reason: format!("algorithm {algorithm} returned a non-finite command"),
            });
        }
        let r = self.reference.step(s)?;
        let y = &mut self.y;
        self.sim.output(&u, y);
        self.traj.push_row(
            s.t,
            u,
            r,
            [y[Y_F_HAT], y[Y_W_HAT]],
            [y[Y_X], y[Y_V], y[Y_THETA]],
        );
        let traj = &mut self.traj;
        traj.step_us.push(us);
        traj.iterations.push(d.iterations);
        traj.infeasible.push(d.infeasible);
        traj.max_slack.push(d.max_slack);
        traj.envelope.push(d.envelope);
        traj.implausible.push(d.implausible);
        self.sim.advance(&u);
        Ok(())
    }

    /// The trajectory so far.
    pub fn trajectory(&self) -> &Trajectory {
        &self.traj
    }

    /// The platform states `[x, v, θ]` after the last recorded step (at `t_k + dt`).
    pub fn platform_state(&self) -> [f64; 3] {
        let x = self.sim.state();
        [x[0], x[1], x[2]]
    }

    /// The recorded trajectory.
    pub fn finish(self) -> Trajectory {
        self.traj
    }
}
