//! The longitudinal bench: the per-step QP of one MPC on the built-in drive.

use super::{
    BenchPhase, BenchProgress, check_steps, check_steps_given, parse_horizons, setup_text,
};
use crate::algorithm::CueingAlgorithm;
use crate::channel_drive::ChannelDrive;
use crate::config::{ReferenceMode, ValidatedConfig};
use crate::controller::MpcCueing;
use crate::error::CueingError;
use crate::metrics::TimingStats;
use crate::recording;
use serde::Serialize;
use std::time::Instant;

/// The horizons `mca bench` times without `--horizons` on the longitudinal channel.
pub const LONGITUDINAL_HORIZONS: &str = "300x3,450x9,570x18,2000x200";

/// What the longitudinal bench's flags ask for, checked before any configuration is built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct QpBenchPlan {
    /// The horizon pairs `(Np, Nc)`, in the order given.
    pub horizons: Vec<(usize, usize)>,
    /// The timed steps asked for (default: the built-in drive's samples at 0.01 s).
    pub steps: usize,
}

impl QpBenchPlan {
    /// The plan of `--scenario` (only `builtin`: else [`CueingError::BenchScenario`]),
    /// `--samples` (refused: [`CueingError::BenchSamples`]), `--horizons` (default
    /// [`LONGITUDINAL_HORIZONS`]; [`parse_horizons`]) and `--steps` (≥ 1: else
    /// [`CueingError::StepsZero`]), checked in this order.
    pub fn new(
        scenario: &str,
        samples: Option<usize>,
        horizons: Option<&str>,
        steps: Option<usize>,
    ) -> Result<Self, CueingError> {
        if scenario != "builtin" {
            return Err(CueingError::BenchScenario {
                scenario: scenario.to_string(),
            });
        }
        if samples.is_some() {
            return Err(CueingError::BenchSamples);
        }
        let horizons = parse_horizons(horizons.unwrap_or(LONGITUDINAL_HORIZONS))?;
        check_steps_given(steps)?;
        Ok(Self {
            horizons,
            steps: steps.unwrap_or(recording::builtin_len(0.01)),
        })
    }

    /// The steps timed on the built-in drive at `dt`: more than its samples is
    /// [`CueingError::BuiltinSteps`].
    pub fn steps_at(&self, dt: f64) -> Result<usize, CueingError> {
        builtin_steps(self.steps, dt)
    }
}

/// `steps` on the built-in drive at `dt`: more than its samples is
/// [`CueingError::BuiltinSteps`] (the steps run over it once).
pub fn builtin_steps(steps: usize, dt: f64) -> Result<usize, CueingError> {
    recording::check_builtin_steps(steps, dt)?;
    Ok(steps.min(recording::builtin_len(dt)))
}

/// One row of the longitudinal bench (`--json`: one JSON object per line, fields in this
/// order).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QpRow {
    /// Prediction horizon.
    pub np: usize,
    /// Control horizon.
    pub nc: usize,
    /// Variables of the condensed QP.
    pub n: usize,
    /// Constraint rows of the condensed QP.
    pub m: usize,
    /// The rows the solver works on (the implied rows dropped by the MPC's presolve).
    pub m_solver: usize,
    /// Set-up time of the controller, the preview loaded (ms).
    pub setup_ms: f64,
    /// Median step (µs).
    pub median_us: f64,
    /// 99th percentile (nearest rank, µs).
    pub p99_us: f64,
    /// Longest step (µs).
    pub max_us: f64,
    /// Median solver iterations per step.
    pub iterations_median: f64,
    /// The QP solver.
    pub solver: &'static str,
    /// The reference mode.
    pub reference: &'static str,
    /// Timed steps.
    pub steps: usize,
    /// Steps whose QP was infeasible.
    pub infeasible_steps: usize,
    /// Steps the safety envelope changed.
    pub envelope_steps: usize,
    /// Vehicle samples the plausibility guard clipped or held.
    pub implausible_samples: usize,
}

impl QpRow {
    /// The table's header line (without `--json`): the columns, then the steps, the solver and
    /// the reference of `cfg`.
    pub fn table_header(steps: usize, cfg: &ValidatedConfig) -> String {
        format!(
            "{:>6} {:>5} {:>5} {:>6} {:>6} {:>10} {:>10} {:>10} {:>10} {:>6}  ({} steps, {} solver, {} reference)",
            "Np",
            "Nc",
            "n",
            "m",
            "m_solv",
            "setup ms",
            "median us",
            "p99 us",
            "max us",
            "iters",
            steps,
            cfg.solver().as_str(),
            cfg.reference().as_str()
        )
    }

    /// What the timed steps needed: (infeasible steps, envelope steps, implausible samples).
    pub fn fallbacks(&self) -> (usize, usize, usize) {
        (
            self.infeasible_steps,
            self.envelope_steps,
            self.implausible_samples,
        )
    }

    /// The row's table line.
    pub fn table_line(&self) -> String {
        format!(
            "{:>6} {:>5} {:>5} {:>6} {:>6} {:>10.2} {:>10.2} {:>10.2} {:>10.2} {:>6}",
            self.np,
            self.nc,
            self.n,
            self.m,
            self.m_solver,
            self.setup_ms,
            self.median_us,
            self.p99_us,
            self.max_us,
            self.iterations_median
        )
    }
}

/// Time the MPC of `cfg` over the first `steps` samples of `scenario` (more than it has is
/// [`CueingError::BenchSteps`]): its set-up (the preview loaded in `preview` mode), then each
/// step; the row, with what the steps needed.
pub fn bench_qp(
    cfg: &ValidatedConfig,
    scenario: &ChannelDrive,
    steps: usize,
    progress: &mut (impl BenchProgress + ?Sized),
) -> Result<QpRow, CueingError> {
    check_steps(Some(steps), scenario.len(), scenario.name())?;
    let (np, nc) = (cfg.np(), cfg.nc());
    progress.setup(&setup_text("bench", np, nc));
    let t0 = Instant::now();
    let mut mpc = MpcCueing::new(cfg)?;
    if cfg.reference() == ReferenceMode::Preview {
        mpc.load_preview(scenario)?;
    }
    let setup_ms = t0.elapsed().as_secs_f64() * 1e3;
    let text = format!("bench: Np={np} Nc={nc} step");
    progress.pass(BenchPhase::Timed, &text, steps);
    let mut times = Vec::with_capacity(steps);
    let mut iters = Vec::with_capacity(steps);
    let (mut infeasible, mut envelope, mut implausible) = (0, 0, 0);
    for k in 0..steps {
        let s = scenario.sample(k);
        let t = Instant::now();
        mpc.step(&s)?;
        times.push(t.elapsed().as_secs_f64() * 1e6);
        let d = mpc.diagnostics();
        iters.push(d.iterations as f64);
        infeasible += usize::from(d.infeasible);
        envelope += usize::from(d.envelope);
        implausible += usize::from(d.implausible);
        progress.step();
    }
    let ts = TimingStats::from_samples(&times);
    let qp = mpc.condensed();
    Ok(QpRow {
        np,
        nc,
        n: qp.num_variables(),
        m: qp.num_constraints(),
        m_solver: mpc.kept_rows().map_or(qp.num_constraints(), |k| k.len()),
        setup_ms,
        median_us: ts.median,
        p99_us: ts.p99,
        max_us: ts.max,
        iterations_median: TimingStats::from_samples(&iters).median,
        solver: cfg.solver().as_str(),
        reference: cfg.reference().as_str(),
        steps,
        infeasible_steps: infeasible,
        envelope_steps: envelope,
        implausible_samples: implausible,
    })
}
