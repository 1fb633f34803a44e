//! The 6-DoF closed-loop run: [`SixDof`] through the closed loop every run goes through
//! ([`crate::closed_loop::run_loop`]), recorded by every channel's closed loop
//! ([`ClosedLoop::recorder`]) and by the pose check's rows and counts ([`SixDofRun`]).

use super::{SixDof, SixDofStep, ValidatedSixDof, channel_mpcs, mpc_name, per_channel};
use crate::algorithm::CueingAlgorithm;
use crate::channel::Channel;
use crate::closed_loop::{
    ClosedLoop, LoopRecorder, Step, StepObserver, StepRecorder, Stepped, run_loop,
};
use crate::error::CueingError;
use crate::metrics::Metrics;
use crate::recording::{MotionCommand, MotionSample, Recording};
use crate::trajectory::Trajectory;
use mca_hexapod::Pose;

/// A 6-DoF closed-loop run: the channel trajectories (each in its channel frame, as a
/// single-channel run makes them), the pose and actuator lengths per step, the violation counts
/// and per-channel metrics.
#[derive(Clone, Debug)]
pub struct SixDofRun {
    /// Name of the algorithm.
    pub algorithm: String,
    /// The channel trajectories, in [`Channel::ALL`] order.
    pub channels: [Trajectory; 4],
    /// Their metrics.
    pub metrics: [Metrics; 4],
    /// The pose `[x, y, z, φ, θ, ψ]` (body frame) at `t_k`, one row per sample (row 0 neutral).
    pub pose: Vec<[f64; 6]>,
    /// The actuator lengths at that pose (m).
    pub legs: Vec<[f64; 6]>,
    /// Wall-clock time of each whole 6-DoF step (all channels and the pose check), µs.
    pub step_us: Vec<f64>,
    /// Steps at which a leg was outside its stroke or beyond its speed or acceleration limit.
    pub leg_violations: usize,
    /// Steps at which a leg was faster than its actuator's limit (finite differences).
    pub leg_speed_violations: usize,
    /// Steps at which a leg accelerated beyond its actuator's limit (second differences).
    pub leg_acceleration_violations: usize,
    /// Largest |leg speed| (m/s) and |leg acceleration| (m/s²) over the run.
    pub leg_rate_peaks: (f64, f64),
    /// Steps at which a position was outside its channel limit.
    pub cartesian_violations: usize,
    /// Steps at which the leg-space envelope replaced the channels' command
    /// ([`SixDofStep::leg_envelope`]; 0 with the box).
    pub leg_envelope_steps: usize,
    /// Shortest and longest leg over the run (m).
    pub leg_range: (f64, f64),
}

impl SixDofRun {
    /// The trajectory of `channel`.
    pub fn trajectory(&self, channel: Channel) -> &Trajectory {
        &self.channels[channel.index()]
    }
    /// The metrics of `channel`.
    pub fn metrics(&self, channel: Channel) -> &Metrics {
        &self.metrics[channel.index()]
    }
    /// Total workspace violations, infeasible, envelope steps over the channels and the two
    /// pose checks: 0 for a safe run.
    pub fn violations(&self) -> usize {
        self.leg_violations
            + self.cartesian_violations
            + self
                .metrics
                .iter()
                .map(|m| m.workspace_violations)
                .sum::<usize>()
    }

    /// The columns of the pose CSV ([`SixDofRun::write_pose_csv`]).
    pub const POSE_COLUMNS: [&'static str; 14] = [
        "t", "x", "y", "z", "roll", "pitch", "yaw", "leg1", "leg2", "leg3", "leg4", "leg5", "leg6",
        "step_us",
    ];

    /// Write `t`, the pose and the six actuator lengths per step as CSV.
    pub fn write_pose_csv<W: std::io::Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "{}", Self::POSE_COLUMNS.join(","))?;
        let t = &self.channels[0].t;
        for k in 0..self.pose.len() {
            write!(w, "{}", t[k])?;
            for v in self.pose[k].iter().chain(&self.legs[k]) {
                write!(w, ",{v:e}")?;
            }
            writeln!(w, ",{:.3}", self.step_us[k])?;
        }
        Ok(())
    }
}

impl<A: CueingAlgorithm> Stepped for SixDof<A> {
    type Sample = MotionSample;
    type Command = MotionCommand;
    type Diagnostics = SixDofStep;
    fn rewind(&mut self) {
        self.reset();
    }
    fn advance(&mut self, sample: &MotionSample) -> Result<MotionCommand, CueingError> {
        self.step(sample)
    }
    fn step_report(&self) -> SixDofStep {
        *self.last()
    }
}

/// Run a 6-DoF algorithm over a recording (after [`SixDof::reset`]): every channel's closed loop
/// ([`ClosedLoop::recorder`], the runner every other command uses) records its trajectory from
/// the channel's own commands; the pose and legs are those the algorithm checked, aligned to
/// `t_k` (row 0 is neutral). `cfg` gives the channel loops (models, scaling, limits for the
/// metrics).
pub fn run<A: CueingAlgorithm>(
    algo: &mut SixDof<A>,
    scenario: &Recording,
    cfg: &ValidatedSixDof,
) -> Result<SixDofRun, CueingError> {
    run_observed(algo, scenario, cfg, &mut ())
}

/// [`run`] with an observer ([`StepObserver`], as [`ClosedLoop::run_observed`]'s; both are
/// [`run_loop`]): it sees the platform after its reset, before each step and after it with the
/// 6-DoF sample, the body-frame command, the [`SixDofStep`] and the whole step's time
/// ([`SixDofRun::step_us`], taken around [`SixDof::step`] alone).
pub fn run_observed<A, O>(
    algo: &mut SixDof<A>,
    scenario: &Recording,
    cfg: &ValidatedSixDof,
    obs: &mut O,
) -> Result<SixDofRun, CueingError>
where
    A: CueingAlgorithm,
    O: StepObserver<SixDof<A>> + ?Sized,
{
    let mut rec = RunRecorder::new(algo.name(), scenario, cfg)?;
    run_loop(algo, scenario.len(), |k| scenario.sample(k), &mut rec, obs)?;
    Ok(rec.finish(algo.name(), cfg))
}

/// What [`run_observed`] records of each step: every channel's closed loop, and the pose check's
/// rows and counts.
struct RunRecorder {
    channels: [LoopRecorder; 4],
    pose: Vec<[f64; 6]>,
    legs: Vec<[f64; 6]>,
    step_us: Vec<f64>,
    // The pose and legs at `t_k`, row `k`'s: the last step's (neutral before the first).
    at_t: ([f64; 6], [f64; 6]),
    // Leg, leg-speed, leg-acceleration, position and leg-envelope steps.
    counts: [usize; 5],
    peaks: (f64, f64),
    range: (f64, f64),
}

impl RunRecorder {
    /// Room for the `scenario`'s steps of the platform `name` of `cfg`, every channel's closed
    /// loop checked against the recording's `dt`.
    fn new(name: &str, scenario: &Recording, cfg: &ValidatedSixDof) -> Result<Self, CueingError> {
        let n = scenario.len();
        let channels = per_channel(|c| {
            let l = ClosedLoop::from_config(cfg.channel(c))?;
            l.check_dt(scenario.dt())?;
            l.recorder(&format!("{name}-{c}"), n)
        })?;
        Ok(Self {
            channels,
            pose: Vec::with_capacity(n),
            legs: Vec::with_capacity(n),
            step_us: Vec::with_capacity(n),
            at_t: ([0.0; 6], cfg.geometry.leg_lengths(&Pose::NEUTRAL)?),
            counts: [0; 5],
            peaks: (0.0, 0.0),
            range: (f64::INFINITY, f64::NEG_INFINITY),
        })
    }

    /// The run: the channels' trajectories and metrics (each channel's limits in `cfg`).
    fn finish(self, name: &str, cfg: &ValidatedSixDof) -> SixDofRun {
        let channels: [Trajectory; 4] = self.channels.map(|r| r.finish());
        let metrics =
            Channel::ALL.map(|c| Metrics::compute(&channels[c.index()], cfg.channel(c).limits()));
        let [leg, speed, acc, cart, env] = self.counts;
        SixDofRun {
            algorithm: name.to_string(),
            channels,
            metrics,
            pose: self.pose,
            legs: self.legs,
            step_us: self.step_us,
            leg_violations: leg,
            leg_speed_violations: speed,
            leg_acceleration_violations: acc,
            leg_rate_peaks: self.peaks,
            cartesian_violations: cart,
            leg_envelope_steps: env,
            leg_range: self.range,
        }
    }
}

impl<A: CueingAlgorithm> StepRecorder<SixDof<A>> for RunRecorder {
    fn record(&mut self, algo: &SixDof<A>, step: &Step<'_, SixDof<A>>) -> Result<(), CueingError> {
        let (s, st) = (step.sample, step.diagnostics);
        let recs = Channel::ALL.iter().zip(&mut self.channels);
        for ((c, rec), a) in recs.zip(algo.channels()) {
            let i = c.index();
            rec.record(
                &c.project(s),
                st.commands[i],
                st.diagnostics[i],
                st.channel_us[i],
                a.name(),
            )?;
        }
        self.pose.push(self.at_t.0);
        self.legs.push(self.at_t.1);
        self.step_us.push(step.step_us);
        let r = &st.leg_rates;
        let counted = [
            st.leg_violation,
            r.speed_violation,
            r.acceleration_violation,
            st.cartesian_violation,
            st.leg_envelope,
        ];
        for (n, hit) in self.counts.iter_mut().zip(counted) {
            *n += usize::from(hit);
        }
        for i in 0..6 {
            self.peaks.0 = self.peaks.0.max(r.speed[i].abs());
            self.peaks.1 = self.peaks.1.max(r.acceleration[i].abs());
        }
        for &l in &st.legs {
            self.range = (self.range.0.min(l), self.range.1.max(l));
        }
        self.at_t = (st.pose, st.legs);
        Ok(())
    }
}

/// Build the 6-DoF MPC of `cfg` (loading the preview of channels in `preview` mode) and run it
/// over `scenario`.
pub fn simulate(cfg: &ValidatedSixDof, scenario: &Recording) -> Result<SixDofRun, CueingError> {
    let mut algo = cfg.platform(mpc_name(cfg), channel_mpcs(cfg, Some(scenario))?)?;
    run(&mut algo, scenario, cfg)
}
