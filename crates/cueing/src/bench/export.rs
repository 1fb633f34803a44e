//! The QP export (`mca export-qp`): the QPs a closed-loop run solved, for peer solvers.

use super::{BenchPhase, BenchProgress, NpyArray, check_steps, setup_text};
use crate::algorithm::CueingAlgorithm;
use crate::channel_drive::ChannelDrive;
use crate::config::{CueingConfig, ReferenceMode, ValidatedConfig};
use crate::controller::MpcCueing;
use crate::error::CueingError;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// The QPs `min ½ zᵀHz + gᵀz  s.t.  lo ≤ Az ≤ hi` of a recorded closed-loop run of one
/// longitudinal MPC, one row of `g`, `lo`, `hi`, `z` per step (row-major), and the time of each
/// step of the same run unrecorded.
#[derive(Clone, Debug, PartialEq)]
pub struct QpExport {
    /// Variables of the QP.
    pub n: usize,
    /// Rows of the full condensed QP.
    pub m_full: usize,
    /// The rows exported (indices into the full QP's rows, increasing): all of them, or with
    /// `reduced` the rows the solver works on.
    pub rows: Vec<usize>,
    /// `H`, `n × n`.
    pub h: Vec<f64>,
    /// The exported rows of `A`, `rows.len() × n`.
    pub a: Vec<f64>,
    /// `g` of each step, `steps × n`.
    pub g: Vec<f64>,
    /// The lower bounds of the exported rows at each step, `steps × rows.len()`.
    pub lo: Vec<f64>,
    /// The upper bounds, as `lo`.
    pub hi: Vec<f64>,
    /// The solution of each step, `steps × n`.
    pub z: Vec<f64>,
    /// The objective of each step's solution.
    pub objective: Vec<f64>,
    /// Wall-clock time of each unrecorded step (µs).
    pub step_us: Vec<f64>,
    /// The steps whose QP was infeasible.
    pub infeasible: Vec<usize>,
    /// Steps the safety envelope changed.
    pub envelope_steps: usize,
    /// Vehicle samples the plausibility guard clipped or held.
    pub implausible_samples: usize,
}

impl QpExport {
    /// The files an export writes: [`QpExport::arrays`], `meta.json` ([`QpExport::meta`]) and
    /// `rows.json` ([`QpExport::rows`]).
    pub const FILES: [&str; 10] = [
        "H.npy",
        "A.npy",
        "g.npy",
        "lo.npy",
        "hi.npy",
        "z.npy",
        "step_us.npy",
        "objective.npy",
        "meta.json",
        "rows.json",
    ];

    /// Run the MPC of `cfg` over the first `steps` samples of `scenario` (more than it has is
    /// [`CueingError::BenchSteps`]), recording each step's QP (with `reduced`, only the rows
    /// the solver works on) and solution; then reset it and run the same steps again unrecorded,
    /// timing each (the recording fills `g`, `lo`, `hi` explicitly, which the native solver's
    /// parametric fast path never needs; the run is deterministic, so it solves exactly the QPs
    /// recorded).
    pub fn record(
        cfg: &ValidatedConfig,
        scenario: &ChannelDrive,
        steps: usize,
        reduced: bool,
        progress: &mut (impl BenchProgress + ?Sized),
    ) -> Result<Self, CueingError> {
        check_steps(Some(steps), scenario.len(), scenario.name())?;
        progress.setup(&setup_text("export-qp", cfg.np(), cfg.nc()));
        let mut mpc = MpcCueing::new(cfg)?;
        if cfg.reference() == ReferenceMode::Preview {
            mpc.load_preview(scenario)?;
        }
        let (n, m_full) = (
            mpc.condensed().num_variables(),
            mpc.condensed().num_constraints(),
        );
        let rows: Vec<usize> = match (reduced, mpc.kept_rows()) {
            (true, Some(k)) => k.to_vec(),
            _ => (0..m_full).collect(),
        };
        let mut x = Self::recorded(&mut mpc, scenario, steps, rows, progress)?;
        x.step_us = time_steps(&mut mpc, scenario, steps, progress)?;
        let (h, a) = (mpc.condensed().h(), mpc.condensed().a());
        x.h = (0..n * n).map(|k| h[(k / n, k % n)]).collect();
        x.a = (0..x.rows.len() * n)
            .map(|k| a[(x.rows[k / n], k % n)])
            .collect();
        Ok(Self { n, m_full, ..x })
    }

    /// The recorded pass of [`QpExport::record`] (`H`, `A` and the step times left empty).
    fn recorded(
        mpc: &mut MpcCueing,
        scenario: &ChannelDrive,
        steps: usize,
        rows: Vec<usize>,
        progress: &mut (impl BenchProgress + ?Sized),
    ) -> Result<Self, CueingError> {
        let (n, m) = (mpc.condensed().num_variables(), rows.len());
        let mut r = Self {
            n,
            m_full: 0,
            h: Vec::new(),
            a: Vec::new(),
            g: Vec::with_capacity(steps * n),
            lo: Vec::with_capacity(steps * m),
            hi: Vec::with_capacity(steps * m),
            z: Vec::with_capacity(steps * n),
            objective: Vec::with_capacity(steps),
            step_us: Vec::new(),
            infeasible: Vec::new(),
            envelope_steps: 0,
            implausible_samples: 0,
            rows,
        };
        mpc.set_record_qp(true);
        progress.pass(BenchPhase::Recording, "export-qp: recording step", steps);
        for k in 0..steps {
            mpc.step(&scenario.sample(k))?;
            let d = mpc.diagnostics();
            if d.infeasible {
                r.infeasible.push(k);
            }
            r.envelope_steps += usize::from(d.envelope);
            r.implausible_samples += usize::from(d.implausible);
            let (gk, lk, hk) = mpc.last_qp();
            r.g.extend_from_slice(gk);
            r.lo.extend(r.rows.iter().map(|&i| lk[i]));
            r.hi.extend(r.rows.iter().map(|&i| hk[i]));
            r.z.extend_from_slice(mpc.last_solution());
            r.objective.push(d.objective);
            progress.step();
        }
        Ok(r)
    }

    /// What the recorded steps needed: (infeasible steps, envelope steps, implausible samples).
    pub fn fallbacks(&self) -> (usize, usize, usize) {
        (
            self.infeasible.len(),
            self.envelope_steps,
            self.implausible_samples,
        )
    }

    /// The steps exported.
    pub fn steps(&self) -> usize {
        self.objective.len()
    }

    /// The `.npy` files, by file name: `H`, the exported rows of `A`, then per step `g`, `lo`,
    /// `hi`, `z`, `step_us` and `objective`.
    pub fn arrays(&self) -> Result<[(&'static str, NpyArray<'_>); 8], CueingError> {
        let (n, m, steps) = (self.n, self.rows.len(), self.steps());
        Ok([
            ("H.npy", NpyArray::new(&self.h, n, Some(n))?),
            ("A.npy", NpyArray::new(&self.a, m, Some(n))?),
            ("g.npy", NpyArray::new(&self.g, steps, Some(n))?),
            ("lo.npy", NpyArray::new(&self.lo, steps, Some(m))?),
            ("hi.npy", NpyArray::new(&self.hi, steps, Some(m))?),
            ("z.npy", NpyArray::new(&self.z, steps, Some(n))?),
            ("step_us.npy", NpyArray::new(&self.step_us, steps, None)?),
            (
                "objective.npy",
                NpyArray::new(&self.objective, steps, None)?,
            ),
        ])
    }

    /// `meta.json`: the problem's form and sizes, the run (`cfg`, `scenario`) and what its
    /// steps needed ([`ExportMeta`]).
    pub fn meta<'a>(
        &'a self,
        cfg: &'a ValidatedConfig,
        scenario: &'a ChannelDrive,
    ) -> ExportMeta<'a> {
        let (n, m, m_full) = (self.n, self.rows.len(), self.m_full);
        ExportMeta {
            problem: ExportMeta::PROBLEM,
            np: cfg.np(),
            nc: cfg.nc(),
            n,
            m,
            steps: self.steps(),
            m_full,
            reduced: m < m_full,
            rows: ExportMeta::ROWS,
            dt: cfg.dt(),
            scenario: scenario.name(),
            solver: cfg.solver().as_str(),
            reference: cfg.reference().as_str(),
            step_us: ExportMeta::STEP_US,
            infeasible_steps: &self.infeasible,
            envelope_steps: self.envelope_steps,
            implausible_samples: self.implausible_samples,
            config: cfg.config(),
        }
    }

    /// The line `mca export-qp` prints: what was exported (of `cfg`) to `out`.
    pub fn summary(&self, cfg: &ValidatedConfig, out: &Path) -> String {
        format!(
            "exported {} QPs (n = {}, m = {} of {} rows) of Np={} Nc={} to {}",
            self.steps(),
            self.n,
            self.rows.len(),
            self.m_full,
            cfg.np(),
            cfg.nc(),
            out.display()
        )
    }
}

/// `meta.json` of `mca export-qp` ([`QpExport::meta`]); written with its keys sorted.
#[derive(Clone, Debug, Serialize)]
pub struct ExportMeta<'a> {
    /// The form of every exported QP ([`ExportMeta::PROBLEM`]).
    pub problem: &'static str,
    /// Prediction horizon.
    pub np: usize,
    /// Control horizon.
    pub nc: usize,
    /// Variables of the QP.
    pub n: usize,
    /// Rows exported.
    pub m: usize,
    /// Steps (QPs) exported.
    pub steps: usize,
    /// Rows of the full condensed QP.
    pub m_full: usize,
    /// Only the rows the solver works on are exported.
    pub reduced: bool,
    /// What the rows are ([`ExportMeta::ROWS`]).
    pub rows: &'static str,
    /// Sample time (s).
    pub dt: f64,
    /// The drive's name.
    pub scenario: &'a str,
    /// The QP solver.
    pub solver: &'static str,
    /// The reference generator.
    pub reference: &'static str,
    /// What `step_us.npy` holds ([`ExportMeta::STEP_US`]).
    pub step_us: &'static str,
    /// The steps whose QP was infeasible.
    pub infeasible_steps: &'a [usize],
    /// Steps whose command the safety envelope changed.
    pub envelope_steps: usize,
    /// Implausible vehicle samples.
    pub implausible_samples: usize,
    /// The configuration run.
    pub config: &'a CueingConfig,
}

impl ExportMeta<'_> {
    /// The QPs' form.
    pub const PROBLEM: &'static str =
        "min 0.5 z'Hz + g'z  s.t.  lo <= A z <= hi (one row of g, lo, hi, z per step)";
    /// The rows of `A`, `lo`, `hi`.
    pub const ROWS: &'static str = "A, lo, hi hold the rows of the full condensed problem listed \
                                    in rows.json (all of them unless reduced)";
    /// The timings.
    pub const STEP_US: &'static str = "wall-clock time of the whole controller step (reference, \
                                       g/lo/hi filled, QP solved)";

    /// The JSON text of `meta.json`: pretty-printed, keys sorted at every level.
    ///
    /// # Errors
    /// A value serde cannot write (none of the fields is such a value).
    pub fn to_json_pretty(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(&serde_json::to_value(self)?)
    }
}

/// Time the closed loop of `mpc` again from its reset, unrecorded (µs per step).
fn time_steps(
    mpc: &mut MpcCueing,
    scenario: &ChannelDrive,
    steps: usize,
    progress: &mut (impl BenchProgress + ?Sized),
) -> Result<Vec<f64>, CueingError> {
    mpc.reset();
    mpc.set_record_qp(false);
    progress.pass(BenchPhase::Timed, "export-qp: timing step", steps);
    let mut step_us = Vec::with_capacity(steps);
    for k in 0..steps {
        let s = scenario.sample(k);
        let t = Instant::now();
        mpc.step(&s)?;
        step_us.push(t.elapsed().as_secs_f64() * 1e6);
        progress.step();
    }
    Ok(step_us)
}
