//! The 6-DoF bench: one whole 6-DoF step of the MPC over a drive.

use super::{BenchPass, BenchPhase, BenchProgress, setup_text};
use crate::channel::Channel;
use crate::error::CueingError;
use crate::recording::Recording;
use crate::report::StepTiming;
use crate::sixdof::ValidatedSixDof;
use crate::sixdof_bench::timed_mpc;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// The horizons `mca bench --channels all` times without `--horizons` (on every channel).
pub const SIX_DOF_HORIZONS: &str = "300x3,450x9,570x18";

/// The whole 6-DoF step's timing (µs) in a [`SixDofRow`].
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
pub struct SixDofRow {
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

impl SixDofRow {
    /// The line printed under the table (without `--json`): what is timed.
    pub const TABLE_NOTE: &str = "(whole 6-DoF step: 4 channel controllers, pose integration and IK check; long/lat/vert/yaw: per-channel median us)";

    /// The table's header line: the columns, then the pass over `scenario` and the solver and
    /// reference of `cfg`'s longitudinal channel.
    pub fn table_header(pass: BenchPass, scenario: &Recording, cfg: &ValidatedSixDof) -> String {
        let l0 = cfg.channel(Channel::Longitudinal);
        format!(
            "{:>6} {:>5} {:>9} {:>10} {:>9} {:>9} {:>9}  {:>8} {:>8} {:>8} {:>8}  ({} steps after {} warm-up on {}, {} solver, {} reference)",
            "Np",
            "Nc",
            "setup ms",
            "median us",
            "p90 us",
            "p99 us",
            "max us",
            "long",
            "lat",
            "vert",
            "yaw",
            pass.steps,
            pass.warmup,
            scenario.name(),
            l0.solver().as_str(),
            l0.reference().as_str()
        )
    }

    /// The row's table line (each channel's median step in the last four columns).
    pub fn table_line(&self) -> String {
        let med = |c: Channel| {
            self.channel_median_us
                .get(c.name())
                .copied()
                .unwrap_or(f64::NAN)
        };
        let t = &self.timing;
        format!(
            "{:>6} {:>5} {:>9.2} {:>10.2} {:>9.2} {:>9.2} {:>9.2}  {:>8.2} {:>8.2} {:>8.2} {:>8.2}",
            self.np,
            self.nc,
            self.setup_ms,
            t.median_us,
            t.p90_us,
            t.p99_us,
            t.max_us,
            med(Channel::Longitudinal),
            med(Channel::Lateral),
            med(Channel::Vertical),
            med(Channel::Yaw)
        )
    }
}

/// Time the 6-DoF MPC of `cfg` over `scenario`: set it up ([`timed_mpc`]), run the warm-up
/// steps of `pass`, reset it, then time its `pass.steps` steps; the row, with what the timed
/// steps needed (each channel's diagnostics, the pose checks).
pub fn bench_six_dof(
    cfg: &ValidatedSixDof,
    scenario: &Recording,
    pass: BenchPass,
    progress: &mut (impl BenchProgress + ?Sized),
) -> Result<SixDofRow, CueingError> {
    let l0 = cfg.channel(Channel::Longitudinal);
    let (np, nc) = (l0.np(), l0.nc());
    progress.setup(&setup_text("bench", np, nc));
    let (mut algo, setup_ms) = timed_mpc(cfg, scenario)?;
    let text = format!("bench: Np={np} Nc={nc} warm-up step");
    progress.pass(BenchPhase::Warmup, &text, pass.warmup);
    for k in 0..pass.warmup {
        algo.step(&scenario.sample(k))?;
        progress.step();
    }
    algo.reset();
    let text = format!("bench: Np={np} Nc={nc} step");
    progress.pass(BenchPhase::Timed, &text, pass.steps);
    let mut row = SixDofRow {
        np,
        nc,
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
