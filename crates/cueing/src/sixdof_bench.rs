//! The 6-DoF bench (`mca bench --channels all`) and the timed 6-DoF runs of `simulate` and
//! `compare --channels all`.
//!
//! The bench times one whole 6-DoF step ([`SixDof::step`]: four channel controllers, the pose
//! integration and the inverse-kinematics check) of the MPC of a validated configuration: the
//! controllers are set up (timed), step over the first [`BenchPass::warmup`] samples of the
//! drive untimed, are reset, then step over its first [`BenchPass::steps`] samples, each step
//! timed. The result is one typed [`BenchRow`] (the JSON line of `--json`), with what the timed
//! steps needed to stay safe.
//!
//! ```
//! use mca_cueing::sixdof::SixDofConfig;
//! use mca_cueing::sixdof_bench::{self, BenchPass};
//! use mca_cueing::MotionScenario;
//! let cfg = SixDofConfig::default().with_horizons(60, 3).validate()?;
//! let drive = MotionScenario::builtin_lap(cfg.dt())?.truncated(40)?;
//! let pass = BenchPass::over(Some(20), 100, &drive)?;
//! assert_eq!((pass.steps, pass.warmup), (20, 40));
//! let row = sixdof_bench::bench_mpc(&cfg, &drive, pass, &mut ())?;
//! assert_eq!((row.np, row.nc, row.steps), (60, 3, 20));
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::channel::Channel;
use crate::config::WashoutConfig;
use crate::controller::MpcCueing;
use crate::error::CueingError;
use crate::motion::MotionScenario;
use crate::report::StepTiming;
use crate::runner::{StepObserver, timed};
use crate::sixdof::{self, SixDof, SixDofRun, ValidatedSixDof};
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// How many steps the bench runs over a drive: the timed steps and the untimed warm-up before
/// them (both from the drive's start).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BenchPass {
    /// Timed steps.
    pub steps: usize,
    /// Untimed warm-up steps (the controllers are reset after them).
    pub warmup: usize,
}

impl BenchPass {
    /// The pass over `scenario`: `steps` timed steps (default: the whole drive; more than its
    /// samples is [`CueingError::BenchSteps`]) after `warmup` warm-up steps, shortened to the
    /// drive's samples (compare [`BenchPass::warmup`] with the `warmup` asked for to tell).
    pub fn over(
        steps: Option<usize>,
        warmup: usize,
        scenario: &MotionScenario,
    ) -> Result<Self, CueingError> {
        let n = scenario.len();
        if let Some(k) = steps.filter(|&k| k > n) {
            return Err(CueingError::BenchSteps {
                steps: k,
                samples: n,
                scenario: scenario.name().to_string(),
            });
        }
        Ok(Self {
            steps: steps.unwrap_or(n),
            warmup: warmup.min(n),
        })
    }
}

/// Which pass of the bench a [`BenchProgress`] is told about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchPhase {
    /// The untimed warm-up.
    Warmup,
    /// The timed steps.
    Timed,
}

/// What the bench tells about its progress (a progress line): each pass as it starts, with its
/// number of steps, then each step of it.
pub trait BenchProgress {
    /// A pass of `steps` steps starts.
    fn pass(&mut self, phase: BenchPhase, steps: usize);
    /// A step of the current pass is done.
    fn step(&mut self);
}

/// No progress shown.
impl BenchProgress for () {
    fn pass(&mut self, _phase: BenchPhase, _steps: usize) {}
    fn step(&mut self) {}
}

/// The whole 6-DoF step's timing (µs) in a [`BenchRow`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BenchTiming {
    /// Median step (µs).
    pub median_us: f64,
    /// 90th percentile (nearest rank, µs).
    pub p90_us: f64,
    /// 99th percentile (nearest rank, µs).
    pub p99_us: f64,
    /// Longest step (µs).
    pub max_us: f64,
}

impl From<StepTiming> for BenchTiming {
    fn from(t: StepTiming) -> Self {
        Self {
            median_us: t.median,
            p90_us: t.p90,
            p99_us: t.p99,
            max_us: t.max,
        }
    }
}

/// One row of the 6-DoF bench (`--json`: one JSON object per line, fields in this order, the
/// timing flattened).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchRow {
    /// Prediction horizon of the longitudinal channel (every channel's in `mca bench`).
    pub np: usize,
    /// Control horizon of the longitudinal channel.
    pub nc: usize,
    /// Set-up time of the four channel controllers (ms).
    pub setup_ms: f64,
    /// Timed steps.
    pub steps: usize,
    /// Warm-up steps before them.
    pub warmup: usize,
    /// The drive's name.
    pub scenario: String,
    /// The whole step's timing.
    #[serde(flatten)]
    pub timing: BenchTiming,
    /// Each channel's median step (µs), by name.
    pub channel_median_us: BTreeMap<&'static str, f64>,
    /// The longitudinal channel's QP solver.
    pub solver: &'static str,
    /// The longitudinal channel's reference mode.
    pub reference: &'static str,
    /// Timed channel steps whose QP was infeasible (summed over the channels).
    pub infeasible_steps: usize,
    /// Timed channel steps the safety envelope changed (summed over the channels).
    pub envelope_steps: usize,
    /// Channel samples the plausibility guard clipped or held (summed over the channels).
    pub implausible_samples: usize,
    /// Timed steps with a leg outside its stroke or rates.
    pub leg_violations: usize,
    /// Timed steps with a position outside its channel limit.
    pub cartesian_violations: usize,
}

/// The 6-DoF MPC of `cfg`, with the preview of the channels in `preview` mode loaded from
/// `scenario`, and its set-up time (ms). A channel that cannot be set up is
/// [`CueingError::ChannelSetup`].
pub fn timed_mpc(
    cfg: &ValidatedSixDof,
    scenario: &MotionScenario,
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
    scenario: &MotionScenario,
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
    scenario: &MotionScenario,
) -> Result<(SixDofRun, f64), CueingError> {
    let (algo, setup_us) = timed(|| sixdof::washout(cfg, washout));
    Ok((sixdof::run(&mut algo?, scenario, cfg)?, setup_us * 1e-3))
}

/// Time the 6-DoF MPC of `cfg` over `scenario`: set it up ([`timed_mpc`]), run the warm-up
/// steps of `pass`, reset it, then time its `pass.steps` steps; the row, with what the timed
/// steps needed (each channel's diagnostics, the pose checks).
pub fn bench_mpc(
    cfg: &ValidatedSixDof,
    scenario: &MotionScenario,
    pass: BenchPass,
    progress: &mut (impl BenchProgress + ?Sized),
) -> Result<BenchRow, CueingError> {
    let (mut algo, setup_ms) = timed_mpc(cfg, scenario)?;
    progress.pass(BenchPhase::Warmup, pass.warmup);
    for k in 0..pass.warmup {
        algo.step(&scenario.sample(k))?;
        progress.step();
    }
    algo.reset();
    progress.pass(BenchPhase::Timed, pass.steps);
    let l0 = cfg.channel(Channel::Longitudinal);
    let mut row = BenchRow {
        np: l0.np(),
        nc: l0.nc(),
        setup_ms,
        steps: pass.steps,
        warmup: pass.warmup,
        scenario: scenario.name().to_string(),
        timing: StepTiming::default().into(),
        channel_median_us: BTreeMap::new(),
        solver: l0.solver().as_str(),
        reference: l0.reference().as_str(),
        infeasible_steps: 0,
        envelope_steps: 0,
        implausible_samples: 0,
        leg_violations: 0,
        cartesian_violations: 0,
    };
    let mut times = Vec::with_capacity(pass.steps);
    let mut per: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(pass.steps));
    for k in 0..pass.steps {
        let s = scenario.sample(k);
        let t = Instant::now();
        algo.step(&s)?;
        times.push(t.elapsed().as_secs_f64() * 1e6);
        let last = algo.last();
        for c in Channel::ALL {
            per[c.index()].push(last.channel_us[c.index()]);
            let d = &last.diagnostics[c.index()];
            row.infeasible_steps += usize::from(d.infeasible);
            row.envelope_steps += usize::from(d.envelope);
            row.implausible_samples += usize::from(d.implausible);
        }
        row.leg_violations += usize::from(last.leg_violation);
        row.cartesian_violations += usize::from(last.cartesian_violation);
        progress.step();
    }
    row.timing = StepTiming::of(&times).into();
    row.channel_median_us = Channel::ALL
        .iter()
        .map(|c| (c.name(), StepTiming::of(&per[c.index()]).median))
        .collect();
    Ok(row)
}
