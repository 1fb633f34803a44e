//! Up-front cost estimates: memory and time of a command from everything its work depends on —
//! each MPC's QP (its variables and constraint rows as the QP builder lays them out, the rows
//! its presolve keeps), tilt split, reference (`preview` takes the generic path at every step
//! and holds the whole recording) and QP backend, the number of samples *after resampling to
//! `dt`* (not the file's rows), the channel set (the 6-DoF commands: the sum over the four
//! channels, each with its own options), the washout, the outputs (CSV files, plots),
//! populations and iterations. Above [`MAX_BYTES`] or [`MAX_SECONDS`] an estimate
//! [exceeds the limits](Estimate::exceeds_limits): a command admits it ([`Estimate::admit`]), prints it and
//! then refuses to start unless `--allow-expensive` ([`TuningError::TooExpensive`]), and the
//! budget guard ([`crate::budget`]) stops a run that goes past [`BUDGET_SECONDS`] or
//! [`BUDGET_BYTES`] after all.
//!
//! The sizes come from the QP itself: the bounds the controller is built with
//! (`mca_cueing::controller::mpc_weights_and_bounds`) and `mca_mpc::RowLayout`, the rule
//! `mca_mpc::Condensed::new` lays its rows out by ([`QpLayout`]): `n = nu·Nc` variables and
//! `m = Nc·(bounded Δu and u channels) + Np·(bounded outputs)` rows (the paper's controller:
//! `3·(Np + Nc)`), of which the presolve keeps about `m_s` = the input rows, `Np` rows of the
//! position and `Nc` of each other output ([`Shape`]; a unit test checks all three against
//! built controllers). The formulas and their calibration are in docs/cli.md ("Safety of the
//! work itself"):
//!
//! * controller memory `8 B·(4.6·m·n + 6·n²)` (+ 40 B per sample for `preview`);
//! * set-up `(0.6·Np·Nc + 0.0035·Np·Nc²) µs` (native; ×1.5 for Clarabel);
//! * native step: the fast path `(0.6 + 0.12e-3·m + 7e-3·n + 4e-3·m_s) µs`, or for `preview`
//!   the generic path `10 µs + 0.3 ns·m·n + 1.5 ns·n²`, plus `I` active-set iterations of
//!   `1.5 µs + 0.04 ns·(n² + m_s·n)` each — `I` = 0.5 for a given configuration
//!   ([`Work::Run`]), `1 + Nc/50` for a tuning candidate with random weights ([`Work::Tuning`]);
//!   Clarabel `1 ms + (12·n² + 200·n)·m_s ns`; with the washout prior (`washout_prior.lambda >
//!   0`: its `n` input targets are extra parameters of the fast path) `+ 0.25 ns·(n + m)·n` and
//!   half an iteration more (measured on the built-in lap at 570×18: 0.98 iterations per step
//!   against 0.07, the lateral step 22–33 µs against 1.4 µs); with its washout tail
//!   (`washout_prior.tail = "washout"`) every row kept (`m_s = m`) and `+ 0.3 µs·Np`;
//! * per sample: a run with outputs (`simulate`) 250 B and 6 µs; a loop without outputs
//!   (tuning, `compare`) 160 B and 0.3 µs; the washout's step 0.3 µs; the 6-DoF outputs
//!   ([`SixOutputs`]) 24 µs with plots, 12 µs without, 3 µs for a summary;
//! * a tuning run: its expected objective calls × the mean candidate cost over the search space
//!   ÷ the worker threads.

use crate::TuningError;
use crate::fidelity::{Candidate, Param};
use crate::study::{Algo, Method, StudySettings};
use crate::tuning::{TuningSettings, j_com_paper};
use mca_cueing::controller::mpc_weights_and_bounds;
use mca_cueing::{ReferenceMode, SolverKind, ValidatedConfig};
use mca_mpc::RowLayout;

/// Largest estimated memory (bytes) a command may use without `--allow-expensive`.
pub const MAX_BYTES: f64 = 1e9;
/// Largest estimated time (s) a command may take without `--allow-expensive`.
pub const MAX_SECONDS: f64 = 60.0;
/// Memory per sample of a scenario being read or built (bytes; four columns and the rows).
pub const SCENARIO_BYTES: f64 = 40.0;
/// Memory per sample of a closed-loop run with its outputs (bytes).
pub const SAMPLE_BYTES: f64 = 250.0;
/// Time per sample of a closed-loop run besides the controller step (s).
pub const SAMPLE_SECONDS: f64 = 6e-6;
/// Per-step time of the classical washout filter (s).
pub const WASHOUT_STEP: f64 = 0.3e-6;
/// Process base memory (bytes).
pub const BASE_BYTES: f64 = 10e6;
/// Time per sample of a closed loop without outputs besides the controller step (s):
/// reference, plant, trajectory, metrics and the one-channel platform step with its hexapod
/// check (docs/performance.md: 0.17 µs for the runner and 0.37 µs for the platform and the
/// metrics per sample, 2026-12-25).
pub const LOOP_SECONDS: f64 = 0.5e-6;
/// Memory per sample of a closed loop without outputs (trajectory and metrics; bytes).
pub const LOOP_BYTES: f64 = 160.0;
/// Time of a `preview` step (the generic path: the reference trajectory's gradient, the whole
/// fill and the full solve, instead of the parametric fast path) per entry of the `m × n`
/// constraint matrix (s). With [`PREVIEW_SECONDS_PER_N2`] and [`PREVIEW_STEP_BASE`] fitted to
/// the median steps of `mca bench --reference preview` (tilt split): 54 µs at 570×18,
/// 386 µs at 1000×100, 2.1 ms at 2000×200, 6.3 ms at 1000×500, 1.1 ms at 3000×100.
pub const PREVIEW_SECONDS_PER_MN: f64 = 0.3e-9;
/// Time of a `preview` step per entry of `H` (`n²`; s).
pub const PREVIEW_SECONDS_PER_N2: f64 = 1.5e-9;
/// Fixed time of a `preview` step (s).
pub const PREVIEW_STEP_BASE: f64 = 10e-6;
/// Memory per sample of the recording a `preview` controller holds (bytes): the future
/// reference `[f, ω, ω_tilt]` and the sequences it is built from.
pub const PREVIEW_SAMPLE_BYTES: f64 = 40.0;

/// Assumed active-set iterations per step of a given configuration (`simulate`, `compare`, the
/// 6-DoF commands): the default and the shipped configurations measure 0.03–0.16 on the drives
/// of `data/`, a configuration with bad weights on a busy drive up to 2–10 (not assumed).
pub const RUN_ITERATIONS: f64 = 0.5;

/// Extra active-set iterations per step with the washout prior (its plan's held tail meets a
/// stroke bound at most steps: 0.98 iterations per step on the lap against 0.07 without).
pub const PRIOR_ITERATIONS: f64 = 0.5;

/// Seconds per `(n + m)·n` of the washout prior's input targets in the fast path (0.25 ns,
/// fitted to the lateral prior's 22–33 µs median step at 570×18, `mca bench --channels all`).
pub const PRIOR_SECONDS_PER_NM: f64 = 0.25e-9;
/// Seconds per prediction step of the washout tail (`washout_prior.tail = "washout"`): the
/// scratch washout's `Np + 1` moves and the two sparse passes over the horizon (0.3 µs, fitted
/// to the lateral channel's median step at 570×18 on `cmap4108468_rough_slow`, 194 µs with the
/// tail against 33 µs without, `mca simulate --channels all`'s `step_us`).
pub const TAIL_SECONDS_PER_NP: f64 = 0.3e-6;
/// Assumed active-set iterations per step of a tuning candidate (random weights): `1 + Nc/50`
/// (measured 1.9 at 570×18, 4.0 at 2000×200, 10.6 at 1000×500 on the sparse drive of random
/// rows 0.99 s apart; 0.03–0.16 on the smooth drives).
fn tuning_iterations(nc: usize) -> f64 {
    1.0 + nc as f64 / 50.0
}

/// How much active-set work an MPC step is assumed to do (see [`RUN_ITERATIONS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Work {
    /// A given configuration.
    Run,
    /// A tuning candidate (random weights).
    Tuning,
}

/// The constraint rows of one MPC configuration's QP, independent of its horizons: the bounds
/// the controller is built with (`mca_cueing::controller::mpc_weights_and_bounds`) laid out as
/// the QP builder lays them out ([`RowLayout::of`]), and the options its cost depends on.
#[derive(Clone, Debug)]
pub struct QpLayout {
    /// MPC inputs: 2, or 3 with the tilt split.
    nu: usize,
    /// Which `Δu`, `u` and output channels carry bound rows.
    rows: RowLayout,
    solver: SolverKind,
    /// The `preview` reference (the generic path at every step, the whole future loaded).
    preview: bool,
    /// The washout prior is on (`washout_prior.lambda > 0`).
    prior: bool,
    /// Its plan continues with the washout's after the moves (`washout_prior.tail`).
    tail: bool,
}

impl QpLayout {
    /// The layout of the MPC `cfg` (its horizons aside).
    pub fn of(cfg: &ValidatedConfig) -> Self {
        let (_, bounds) = mpc_weights_and_bounds(cfg);
        let c = cfg.config();
        QpLayout {
            nu: bounds.u_min.len(),
            rows: RowLayout::of(&bounds),
            solver: c.solver,
            preview: c.reference == ReferenceMode::Preview,
            prior: c.washout_prior.lambda > 0.0,
            tail: c.washout_prior.has_washout_tail(),
        }
    }

    /// The QP at horizons `(np, nc)`.
    pub fn at(&self, np: usize, nc: usize) -> Shape {
        let m = self.rows.rows(np, nc);
        let inputs = self.rows.y_start(nc);
        let outputs = self.rows.y_channels.len();
        // The presolve (`mca_mpc::presolve`) drops the tail of the outputs that are affine in
        // the prediction step once the input is held (velocity, tilt, rate): about `Nc` rows of
        // each output channel but the position's are kept.
        let tail = match outputs {
            0 => 0,
            k => np + (k - 1) * nc,
        };
        // The washout tail keeps every row (its shift moves them all).
        let kept = if self.tail { m } else { inputs + tail };
        Shape {
            np,
            nc,
            nu: self.nu,
            n: (self.nu * nc) as f64,
            m: m as f64,
            ms: kept.min(m) as f64,
            solver: self.solver,
            preview: self.preview,
            prior: self.prior,
            tail: self.tail,
        }
    }
}

/// The sizes and options of one MPC that its cost depends on.
#[derive(Clone, Copy, Debug)]
pub struct Shape {
    np: usize,
    nc: usize,
    /// MPC inputs `nu`.
    nu: usize,
    /// QP variables `n = nu·Nc` (`mca_mpc::Condensed::num_variables`).
    n: f64,
    /// Constraint rows `m` (`mca_mpc::Condensed::num_constraints`): `Nc` rows per bounded
    /// input channel (`Δu` and `u`) and `Np` per bounded output channel.
    m: f64,
    /// Rows the presolve keeps (estimated): the input rows, `Np` rows of one output channel
    /// and `Nc` of each other, at most `m`.
    ms: f64,
    solver: SolverKind,
    /// The `preview` reference (the generic path at every step, the whole future loaded).
    preview: bool,
    /// The washout prior is on (`washout_prior.lambda > 0`).
    prior: bool,
    /// With the washout tail.
    tail: bool,
}

impl Shape {
    /// The MPC `cfg` at its own horizons.
    pub fn of(cfg: &ValidatedConfig) -> Self {
        QpLayout::of(cfg).at(cfg.np(), cfg.nc())
    }

    /// Rows the presolve is estimated to keep (`m_s`).
    pub fn kept_rows(&self) -> f64 {
        self.ms
    }

    /// `(n, m)`.
    pub fn dims(&self) -> (f64, f64) {
        (self.n, self.m)
    }

    /// Set-up time (s): `(0.6·Np·Nc + 0.0035·Np·Nc²) µs`, ×1.5 for Clarabel.
    pub fn setup(&self) -> f64 {
        let (p, c) = (self.np as f64, self.nc as f64);
        let native = (0.6 * p * c + 0.0035 * p * c * c) * 1e-6;
        match self.solver {
            SolverKind::Clarabel => 1.5 * native,
            _ => native,
        }
    }

    /// Time of one active-set iteration (s): `1.5 µs + 0.04 ns·(n² + m_s·n)`.
    fn iteration(&self) -> f64 {
        1.5e-6 + 0.04e-9 * (self.n * self.n + self.ms * self.n)
    }

    /// Mean time of one step (s).
    pub fn step(&self, work: Work) -> f64 {
        let (n, m, ms) = (self.n, self.m, self.ms);
        match self.solver {
            SolverKind::Clarabel => 1e-3 + (12.0 * n * n + 200.0 * n) * ms * 1e-9,
            _ => {
                let iterations = match work {
                    Work::Run => RUN_ITERATIONS,
                    Work::Tuning => tuning_iterations(self.nc),
                } + if self.prior { PRIOR_ITERATIONS } else { 0.0 };
                let path = if self.preview {
                    // The generic path: the trajectory gradient, the whole fill and the full
                    // solve.
                    PREVIEW_STEP_BASE
                        + PREVIEW_SECONDS_PER_MN * m * n
                        + PREVIEW_SECONDS_PER_N2 * n * n
                } else {
                    // The parametric fast path: (n + m)·dim p, and the lazily computed bounds
                    // of the rows near their limits (on a busy drive about all kept rows).
                    (0.6 + 0.12e-3 * m + 7e-3 * n + 4e-3 * ms) * 1e-6
                };
                let targets = if self.prior {
                    PRIOR_SECONDS_PER_NM * (n + m) * n
                } else {
                    0.0
                };
                let tail = if self.tail {
                    TAIL_SECONDS_PER_NP * self.np as f64
                } else {
                    0.0
                };
                path + targets + tail + iterations * self.iteration()
            }
        }
    }

    /// Controller memory (bytes, without the process base): `8 B·(4.6·m·n + 6·n²)`.
    pub fn bytes(&self) -> f64 {
        8.0 * (4.6 * self.m * self.n + 6.0 * self.n * self.n)
    }

    /// Memory per sample of the recording a `preview` controller holds (bytes; 0 otherwise):
    /// the reference sequences and the preview.
    pub fn sample_bytes(&self) -> f64 {
        if self.preview {
            PREVIEW_SAMPLE_BYTES
        } else {
            0.0
        }
    }

    /// `Np×Nc native preview`.
    fn label(&self) -> String {
        format!(
            "{}x{} {}{}{}",
            self.np,
            self.nc,
            self.solver.as_str(),
            if self.nu == 3 { " tilt split" } else { "" },
            if self.preview { " preview" } else { "" }
        )
    }
}

/// Worker threads of the parallel population evaluation (rayon's default).
pub fn threads() -> usize {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// An estimate of a command's memory and time.
#[derive(Clone, Debug)]
pub struct Estimate {
    /// Peak memory (bytes).
    pub bytes: f64,
    /// Wall time (s).
    pub seconds: f64,
    /// Controller steps assumed, over every run and candidate (MPC steps; a 6-DoF step is one
    /// per channel).
    pub steps: f64,
    /// Samples of the drive(s) after resampling to `dt` (summed over the drives).
    pub samples: usize,
    /// What it is made of, for the message.
    pub detail: String,
}

impl Estimate {
    /// Whether the estimate exceeds [`MAX_BYTES`] or [`MAX_SECONDS`] (a command refuses it
    /// unless told otherwise).
    pub fn exceeds_limits(&self) -> bool {
        self.bytes > MAX_BYTES || self.seconds > MAX_SECONDS
    }
}

/// `1.2 GB`, `35 MB`.
pub fn fmt_bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else {
        format!("{:.0} MB", (b / 1e6).max(1.0))
    }
}

/// `3.2 s`, `12 min`, `5.1 h`, `40 µs`.
pub fn fmt_seconds(s: f64) -> String {
    if !s.is_finite() {
        "∞".into()
    } else if s >= 2.0 * 86400.0 {
        format!("{:.0} days", s / 86400.0)
    } else if s >= 3600.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s >= 120.0 {
        format!("{:.0} min", s / 60.0)
    } else if s >= 1.0 {
        format!("{s:.1} s")
    } else if s >= 1e-3 {
        format!("{:.1} ms", s * 1e3)
    } else {
        format!("{:.1} µs", s * 1e6)
    }
}

/// `value / unit` with as many decimals (1 to 9) as it takes to read above `limit / unit`, for
/// a value over a limit (`1.004 GB` over `1 GB`, never `1.0 GB` over `1 GB`).
fn over(value: f64, limit: f64, unit: f64, name: &str) -> String {
    let (v, l) = (value / unit, limit / unit);
    let mut d = 1;
    while d < 9 && format!("{v:.d$}").parse::<f64>().is_ok_and(|p| p <= l) {
        d += 1;
    }
    format!("{v:.d$} {name}")
}

/// [`fmt_bytes`] of an estimate over the memory limit: enough digits to read above it.
pub fn fmt_bytes_over(b: f64) -> String {
    if b > MAX_BYTES && b < 10.0 * MAX_BYTES {
        over(b, MAX_BYTES, 1e9, "GB")
    } else {
        fmt_bytes(b)
    }
}

/// [`fmt_seconds`] of an estimate over the time limit: enough digits to read above it.
pub fn fmt_seconds_over(s: f64) -> String {
    if s > MAX_SECONDS && s < 120.0 {
        over(s, MAX_SECONDS, 1.0, "s")
    } else {
        fmt_seconds(s)
    }
}

/// A closed-loop run of the MPC `cfg` over `samples` samples with its outputs (`simulate`).
pub fn simulate_mpc(cfg: &ValidatedConfig, samples: usize) -> Estimate {
    let sh = Shape::of(cfg);
    let (setup, step) = (sh.setup(), sh.step(Work::Run));
    let s = samples as f64;
    Estimate {
        bytes: BASE_BYTES + sh.bytes() + s * (SAMPLE_BYTES + sh.sample_bytes()),
        seconds: setup + s * (step + SAMPLE_SECONDS),
        steps: s,
        samples,
        detail: format!(
            "{}: set-up {} + {samples} steps × {} + outputs {}",
            sh.label(),
            fmt_seconds(setup),
            fmt_seconds(step),
            fmt_seconds(s * SAMPLE_SECONDS)
        ),
    }
}

/// A closed-loop run of the washout filter (`simulate --algorithm washout`).
pub fn simulate_washout(samples: usize) -> Estimate {
    let s = samples as f64;
    Estimate {
        bytes: BASE_BYTES + s * SAMPLE_BYTES,
        seconds: s * (WASHOUT_STEP + SAMPLE_SECONDS),
        steps: 0.0,
        samples,
        detail: format!("washout filter: {samples} steps with outputs"),
    }
}

/// What a 6-DoF command writes per sample besides the four channels' steps (the pose and the
/// legs' inverse kinematics are computed in every case).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SixOutputs {
    /// Four `trajectory-*.csv`, `pose.csv` and the SVG plots (`simulate --channels all`).
    Plots,
    /// The CSV files only (`simulate --channels all --no-plots`).
    Csv,
    /// A summary only (`compare --channels all`).
    Summary,
}

impl SixOutputs {
    /// [`SixOutputs::Plots`] or [`SixOutputs::Csv`].
    pub fn files(plots: bool) -> Self {
        if plots { Self::Plots } else { Self::Csv }
    }
    /// Time per sample (s).
    fn seconds(self) -> f64 {
        match self {
            Self::Plots => 24e-6,
            Self::Csv => 12e-6,
            Self::Summary => 3e-6,
        }
    }
    /// Memory per sample (bytes): four channel trajectories and the pose (`simulate --channels all` over a
    /// million samples of the sparse lateral drive: 696 MB maximum RSS).
    fn bytes(self) -> f64 {
        700.0
    }
}

/// [`six_dof_mpc`] of the four channel controllers of a validated 6-DoF configuration, in
/// [`mca_cueing::Channel::ALL`] order.
pub fn six_dof_mpc_of(
    cfg: &mca_cueing::sixdof::ValidatedSixDof,
    samples: usize,
    outputs: SixOutputs,
) -> Estimate {
    let channels: Vec<_> = cfg.channels().iter().collect();
    six_dof_mpc(&channels, samples, outputs)
}

/// A closed loop of the 6-DoF MPC (the four channels `channels`, each with its own
/// horizons, tilt split, reference and solver) over `samples` samples with `outputs` —
/// `simulate --channels all`, `compare --channels all`.
pub fn six_dof_mpc(channels: &[&ValidatedConfig], samples: usize, outputs: SixOutputs) -> Estimate {
    let s = samples as f64;
    let (mut seconds, mut bytes, mut parts) = (0.0, BASE_BYTES, Vec::new());
    for (i, cfg) in channels.iter().enumerate() {
        let sh = Shape::of(cfg);
        let t = sh.setup() + s * sh.step(Work::Run);
        seconds += t;
        bytes += sh.bytes() + s * sh.sample_bytes();
        parts.push(format!(
            "{} {}: {}",
            mca_cueing::Channel::ALL
                .get(i)
                .map_or_else(|| "?".to_string(), |c| c.to_string()),
            sh.label(),
            fmt_seconds(t)
        ));
    }
    let out = outputs.seconds();
    Estimate {
        bytes: bytes + s * outputs.bytes(),
        seconds: seconds + s * out,
        steps: s * channels.len() as f64,
        samples,
        detail: format!(
            "{} channel MPCs over {samples} samples ({}) + outputs {}",
            channels.len(),
            parts.join(", "),
            fmt_seconds(s * out)
        ),
    }
}

/// The 6-DoF washout (four channel filters) over `samples` samples with outputs.
pub fn six_dof_washout(samples: usize, outputs: SixOutputs) -> Estimate {
    let s = samples as f64;
    let out = outputs.seconds();
    Estimate {
        bytes: BASE_BYTES + s * outputs.bytes(),
        seconds: s * (4.0 * WASHOUT_STEP + out),
        steps: 0.0,
        samples,
        detail: format!("4 channel washout filters: {samples} steps with outputs"),
    }
}

/// `bench` and `bench --channels all`: each set of controllers (one per horizon: the one MPC, or
/// the four channels) in turn, set-up and `steps` steps each; memory of the largest set, plus
/// the drive (`samples`).
pub fn bench(sets: &[Vec<&ValidatedConfig>], steps: usize, samples: usize) -> Estimate {
    let (mut bytes, mut seconds, mut worst) = (0.0f64, 0.0, (0.0, String::new()));
    let k = steps as f64;
    for set in sets {
        let (mut b, mut t) = (0.0, 0.0);
        for cfg in set {
            let sh = Shape::of(cfg);
            b += sh.bytes() + samples as f64 * sh.sample_bytes();
            t += sh.setup() + k * sh.step(Work::Run);
        }
        if t > worst.0 {
            worst = (
                t,
                set.first().map_or(String::new(), |c| Shape::of(c).label()),
            );
        }
        bytes = bytes.max(b);
        seconds += t;
    }
    let per_set = sets.first().map_or(0, Vec::len);
    Estimate {
        bytes: BASE_BYTES + bytes + samples as f64 * SCENARIO_BYTES,
        seconds,
        steps: k * (sets.len() * per_set) as f64,
        samples,
        detail: format!(
            "{} horizons × {per_set} controller(s), {steps} steps each; slowest {}: {}",
            sets.len(),
            worst.1,
            fmt_seconds(worst.0)
        ),
    }
}

/// Extra time per step of `export-qp`'s recording pass, per entry of `A` (s): the QP data
/// filled explicitly and copied.
pub const RECORD_SECONDS_PER_MN: f64 = 0.1e-9;

/// `export-qp`: set-up, a recording pass and a timing pass of `steps` steps, and the arrays
/// held in memory.
pub fn export(cfg: &ValidatedConfig, steps: usize, samples: usize) -> Estimate {
    let sh = Shape::of(cfg);
    let (n, m) = sh.dims();
    let k = steps as f64;
    let arrays = 8.0 * (k * (2.0 * n + 2.0 * m + 2.0) + n * n + m * n);
    let (setup, step) = (sh.setup(), sh.step(Work::Run));
    // Writing the arrays: ~ 200 MB/s.
    let write = 2.0 * arrays / 2e8;
    Estimate {
        bytes: BASE_BYTES
            + sh.bytes()
            + 2.0 * arrays
            + samples as f64 * (SCENARIO_BYTES + sh.sample_bytes()),
        seconds: setup + k * (2.0 * step + RECORD_SECONDS_PER_MN * m * n) + write,
        steps: 2.0 * k,
        samples,
        detail: format!(
            "{}: set-up {} + 2 × {steps} steps × {} + {} of arrays",
            sh.label(),
            fmt_seconds(setup),
            fmt_seconds(step),
            fmt_bytes(arrays)
        ),
    }
}

/// Expected objective calls of one run (see the module docs).
pub fn expected_evaluations(algo: Algo, s: &StudySettings) -> f64 {
    match algo {
        Algo::Tae => 1.0,
        Algo::Boa => s.planned_candidates(algo) as f64,
        Algo::Ga => {
            let p = s.population as f64;
            let children = (s.population - s.elites().min(s.population)) as f64;
            (p + children * s.iterations.min(6) as f64).min(s.candidate_budget() as f64)
        }
    }
}

/// Expected objective calls of one fidelity-tuning run of `method` over `params`: with every
/// parameter an integer (the runs share a cache, repeats are hits) the GA's
/// ([`expected_evaluations`]); the BOA's planned candidates; otherwise every candidate the run
/// plans ([`crate::fidelity_runs::planned`]).
pub fn fidelity_run_evaluations(method: Method, s: &StudySettings, params: &[Param]) -> f64 {
    match method {
        Method::Ga if params.iter().all(|p| p.integer) => expected_evaluations(Algo::Ga, s),
        Method::Boa => s.planned_candidates(Algo::Boa) as f64,
        m => crate::fidelity_runs::planned(m, s) as f64,
    }
}

/// Mean cost (s, one thread) of a candidate of the paper's horizon tuning of `cfg` drawn
/// uniformly from the search space, and the largest controller memory of the candidates that
/// are simulated.
pub fn candidate_cost(cfg: &ValidatedConfig, t: &TuningSettings, samples: usize) -> (f64, f64) {
    let (plo, phi) = t.np_range;
    let (clo, chi) = t.nc_range;
    let layout = QpLayout::of(cfg);
    let (mut sum, mut count, mut bytes) = (0.0, 0usize, 0.0f64);
    for np in plo..=phi {
        for nc in clo..=chi.min(np) {
            count += 1;
            if t.j_com_max.is_some_and(|m| j_com_paper(np, nc) > m) {
                continue;
            }
            let sh = layout.at(np, nc);
            sum += sh.setup() + samples as f64 * (sh.step(Work::Run) + LOOP_SECONDS);
            bytes = bytes.max(sh.bytes() + samples as f64 * sh.sample_bytes());
        }
    }
    (sum / count.max(1) as f64, bytes)
}

/// `tune` / `study`: the runs `jobs` of the horizon tuning of `cfg` over `samples` samples,
/// plus (`final_sims`) closed-loop runs with outputs of the tuned controllers (the study's
/// Table IV and figures).
pub fn tuning(
    cfg: &ValidatedConfig,
    t: &TuningSettings,
    samples: usize,
    budget: &StudySettings,
    jobs: &[(Algo, usize)],
    final_sims: usize,
) -> Estimate {
    let threads = threads() as f64;
    let (per_candidate, worst_bytes) = candidate_cost(cfg, t, samples);
    // A fold from +0 (an empty f64 sum is −0, printed `-0`).
    let evals: f64 = jobs
        .iter()
        .map(|&(a, _)| expected_evaluations(a, budget))
        .fold(0.0, |a, b| a + b);
    let candidates: u64 = jobs
        .iter()
        .map(|&(a, _)| budget.planned_candidates(a))
        .sum();
    let tuning = evals * per_candidate / threads;
    let s = samples as f64;
    // A typical tuned controller, inside the search space.
    let typical = QpLayout::of(cfg).at(
        NP_TYPICAL.clamp(t.np_range.0, t.np_range.1.max(t.np_range.0)),
        NC_TYPICAL.clamp(t.nc_range.0, t.nc_range.1.max(t.nc_range.0)),
    );
    let sims =
        final_sims as f64 * (typical.setup() + s * (typical.step(Work::Run) + SAMPLE_SECONDS));
    let bytes = BASE_BYTES
        + threads * worst_bytes
        + s * 64.0
        + budget.population as f64 * 500.0
        + candidates as f64 * 100.0
        + final_sims as f64 * s * SAMPLE_BYTES;
    Estimate {
        bytes,
        seconds: tuning + sims,
        steps: (evals + final_sims as f64) * s,
        samples,
        detail: if jobs.is_empty() && final_sims == 0 {
            "no run left to do: every run is recorded".into()
        } else {
            format!(
                "{} runs, ~{evals:.0} simulations of {samples} samples at {} each on {threads} \
                 threads{}",
                jobs.len(),
                fmt_seconds(per_candidate),
                if final_sims > 0 {
                    format!(" + {final_sims} closed-loop runs with outputs")
                } else {
                    String::new()
                }
            )
        },
    }
}

/// One closed loop without outputs of the MPC `cfg` over `samples` samples: time (s) and
/// controller memory (bytes, with the preview's recording, without the process base).
pub fn mpc_run(cfg: &ValidatedConfig, samples: usize) -> (f64, f64) {
    let sh = Shape::of(cfg);
    let s = samples as f64;
    (
        sh.setup() + s * (sh.step(Work::Run) + LOOP_SECONDS),
        sh.bytes() + s * sh.sample_bytes(),
    )
}

/// One closed loop without outputs of the washout over `samples` samples (s).
pub fn washout_run(samples: usize) -> f64 {
    samples as f64 * (WASHOUT_STEP + LOOP_SECONDS)
}

/// Mean cost (s, one thread) of one candidate of a fidelity tuning over drives of
/// `samples` samples — for the MPC one set-up and one closed loop per drive, with the active-set
/// work of random weights ([`Work::Tuning`]) if weights are searched — and the largest
/// controller memory. If the horizons are searched, the mean over their ranges (`Nc ≤ Np`); if
/// `limits.tilt_rate_max` is, the tilt split.
///
/// # Errors
/// The base configuration's own (with the tilt split on, if its rate is searched), as
/// [`TuningError::Cueing`].
pub fn fidelity_candidate(
    base: &Candidate,
    params: &[Param],
    samples: &[usize],
) -> Result<(f64, f64), TuningError> {
    let total: usize = samples.iter().sum();
    match base {
        Candidate::Washout { .. } => Ok((washout_run(total), 0.0)),
        Candidate::Mpc(cfg) => {
            let mut cfg = cfg.clone();
            if params.iter().any(|p| p.name == "limits.tilt_rate_max") {
                // The rate's value does not change the QP's size: any admissible one will do.
                cfg.limits.tilt_rate_max = cfg
                    .limits
                    .tilt_rate_max
                    .or(Some(cfg.limits.rotation_rate_max));
            }
            let layout = QpLayout::of(&cfg.validate()?);
            let work = if params.iter().any(|p| p.name.starts_with("weights.")) {
                Work::Tuning
            } else {
                Work::Run
            };
            let range = |name: &str, fixed: usize| {
                params
                    .iter()
                    .find(|p| p.name == name)
                    .map_or((fixed, fixed), |p| {
                        (
                            p.lo.round().max(1.0) as usize,
                            p.hi.round().max(1.0) as usize,
                        )
                    })
            };
            let (plo, phi) = range("np", cfg.np);
            let (clo, chi) = range("nc", cfg.nc);
            // At most ~100 values of each, evenly spread.
            let grid = |lo: usize, hi: usize| {
                let step = ((hi.saturating_sub(lo)) / 100).max(1);
                (lo..=hi.max(lo)).step_by(step).collect::<Vec<_>>()
            };
            let longest = samples.iter().copied().max().unwrap_or(0) as f64;
            let (mut sum, mut count, mut bytes) = (0.0, 0usize, 0.0f64);
            for &np in &grid(plo, phi) {
                for &nc in grid(clo, chi).iter().filter(|&&nc| nc <= np) {
                    let sh = layout.at(np, nc);
                    sum += samples.len() as f64 * sh.setup()
                        + total as f64 * (sh.step(work) + LOOP_SECONDS);
                    bytes = bytes.max(sh.bytes() + longest * sh.sample_bytes());
                    count += 1;
                }
            }
            Ok((sum / count.max(1) as f64, bytes))
        }
    }
}

/// The cost of the `todo` fidelity runs of `method` still to do on `targets` from `base`
/// over `params`, plus the re-scoring of the best and the washouts, over drives of `samples`
/// samples ([`fidelity_candidate`], [`fidelity_run_evaluations`], [`fidelity_tuning`]).
///
/// # Errors
/// The base configuration's ([`fidelity_candidate`]).
pub fn fidelity_runs(
    (targets, method): (&[crate::fidelity::Target], Method),
    settings: &StudySettings,
    base: &Candidate,
    params: &[Param],
    samples: &[usize],
    todo: usize,
) -> Result<Estimate, TuningError> {
    let (per_candidate, bytes) = fidelity_candidate(base, params, samples)?;
    let per_run = fidelity_run_evaluations(method, settings, params);
    let detail = if todo == 0 {
        "no run left to do (every run is recorded): the re-scoring of the best".to_string()
    } else {
        let names: Vec<&str> = targets.iter().map(|t| t.as_str()).collect();
        format!(
            "{todo} {} run(s) of --tune {}",
            method.label(),
            names.join(",")
        )
    };
    Ok(fidelity_tuning(
        per_candidate,
        bytes,
        per_run * todo as f64,
        todo as f64 + 3.0,
        samples,
        &detail,
    ))
}

/// A fidelity tuning: `evaluations` candidates of `per_candidate` seconds (and
/// `candidate_bytes` controller memory) on the worker threads, plus `extra` candidates run
/// alone (re-scoring the best, the washouts), over drives of `samples` samples.
pub fn fidelity_tuning(
    per_candidate: f64,
    candidate_bytes: f64,
    evaluations: f64,
    extra: f64,
    samples: &[usize],
    detail: &str,
) -> Estimate {
    let threads = threads() as f64;
    let total: usize = samples.iter().sum();
    let longest = samples.iter().copied().max().unwrap_or(0) as f64;
    Estimate {
        bytes: BASE_BYTES
            + threads * (candidate_bytes + longest * LOOP_BYTES)
            + total as f64 * SCENARIO_BYTES
            + evaluations * 200.0,
        seconds: (evaluations / threads + extra) * per_candidate,
        steps: (evaluations + extra) * total as f64,
        samples: total,
        detail: format!(
            "{detail}: ~{evaluations:.0} candidates × {} ({} drives, {total} samples; a \
             candidate is one set-up and closed loop per drive) on {threads} threads",
            fmt_seconds(per_candidate),
            samples.len()
        ),
    }
}

/// `compare`: closed loops of the MPC configurations `mpcs` (each over every drive, resampled
/// to its own `dt`: the drives' lengths given with it) and `washouts` washouts over drives of
/// `samples` samples, one after the other.
pub fn compare(
    mpcs: &[(ValidatedConfig, Vec<usize>)],
    washouts: usize,
    samples: &[usize],
) -> Estimate {
    let total: usize = samples.iter().sum();
    let mut longest = samples.iter().copied().max().unwrap_or(0) as f64;
    let (mut seconds, mut bytes, mut steps, mut all) = (0.0, 0.0f64, 0.0, 0usize);
    for (cfg, lens) in mpcs {
        for &n in lens {
            let (s, b) = mpc_run(cfg, n);
            seconds += s;
            bytes = bytes.max(b);
            steps += n as f64;
            all += n;
            longest = longest.max(n as f64);
        }
    }
    seconds += washouts as f64 * washout_run(total);
    Estimate {
        bytes: BASE_BYTES
            + bytes
            + longest * LOOP_BYTES
            + longest * SCENARIO_BYTES * mpcs.len().max(1) as f64,
        seconds,
        steps,
        samples: all + washouts * total,
        detail: format!(
            "{} MPC and {washouts} washout runs over each of {} drives ({total} samples)",
            mpcs.len(),
            samples.len()
        ),
    }
}

/// Largest resident memory (bytes) a command may reach without `--allow-expensive`: the budget
/// guard ([`crate::budget`]) stops it there, whatever the estimate said.
pub const BUDGET_BYTES: f64 = MAX_BYTES;
/// Longest wall time (s) a command may run without `--allow-expensive` (the budget guard).
pub const BUDGET_SECONDS: f64 = MAX_SECONDS;

/// Environment variable naming a file to which [`Estimate::admit`] writes the estimate as JSON
/// (`bytes`, `seconds`, `steps`, `samples`): for the tests that compare it with a measured run.
pub const ESTIMATE_FILE_ENV: &str = "MCA_ESTIMATE_FILE";

/// Write the estimate to the file named by [`ESTIMATE_FILE_ENV`], if set (appended as one
/// JSON line: a command may check more than one estimate).
fn record(e: &Estimate) -> Result<(), TuningError> {
    let Some(path) = std::env::var_os(ESTIMATE_FILE_ENV) else {
        return Ok(());
    };
    use std::io::Write;
    /// One line of the estimate file (keys in sorted order, as the tests read them).
    #[derive(serde::Serialize)]
    struct Line {
        bytes: f64,
        samples: usize,
        seconds: f64,
        steps: f64,
    }
    let line = serde_json::to_string(&Line {
        bytes: e.bytes,
        samples: e.samples,
        seconds: e.seconds,
        steps: e.steps,
    })
    .map_err(|e| TuningError::EstimateFile {
        path: path.to_string_lossy().into_owned(),
        source: std::io::Error::other(e),
    })?;
    let failed = |source| TuningError::EstimateFile {
        path: path.to_string_lossy().into_owned(),
        source,
    };
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(failed)?;
    writeln!(f, "{line}").map_err(failed)
}

/// What [`Estimate::admit`] let run: the line a command prints about it and whether it is above
/// the limits (allowed by `--allow-expensive`).
#[derive(Clone, Debug, PartialEq)]
pub struct Admitted {
    /// `cost estimate: … memory, … (…)`.
    pub line: String,
    /// Above the limits (run only because it was allowed).
    pub over: bool,
}

impl Estimate {
    /// A command's up-front check: refused above the limits unless `allow`. With
    /// `MCA_ESTIMATE_FILE=PATH` ([`ESTIMATE_FILE_ENV`]) every checked estimate is also appended
    /// to `PATH` as a JSON line; the budget guard ([`crate::budget`]) names the last one checked
    /// when it stops a command.
    ///
    /// # Errors
    /// [`TuningError::TooExpensive`], or [`TuningError::EstimateFile`] if the estimate cannot be
    /// recorded.
    pub fn admit(&self, allow: bool) -> Result<Admitted, TuningError> {
        let over = self.exceeds_limits();
        record(self)?;
        crate::budget::note_estimate(self.bytes, self.seconds);
        if over && !allow {
            return Err(TuningError::TooExpensive {
                bytes: self.bytes,
                seconds: self.seconds,
                detail: self.detail.clone(),
            });
        }
        Ok(Admitted {
            line: self.line(),
            over,
        })
    }

    /// `cost estimate: … memory, … (…)`: the line a command prints before the work.
    pub fn line(&self) -> String {
        format!(
            "cost estimate: {} memory, {} ({})",
            fmt_bytes(self.bytes),
            fmt_seconds(self.seconds),
            self.detail
        )
    }
}

/// Horizons of a typical tuned controller (for the study's final simulations).
const NP_TYPICAL: usize = 1000;
const NC_TYPICAL: usize = 100;

#[cfg(test)]
mod tests {
    use super::*;
    use mca_cueing::{CueingConfig, Limits, MpcCueing};

    fn valid(cfg: CueingConfig) -> ValidatedConfig {
        cfg.validate().expect("a valid configuration")
    }

    fn at(np: usize, nc: usize) -> ValidatedConfig {
        valid(CueingConfig {
            np,
            nc,
            ..CueingConfig::default()
        })
    }

    /// The paper's layout (no tilt split) at `(np, nc)`, with or without a jerk limit.
    fn paper(np: usize, nc: usize, jerk: Option<f64>) -> ValidatedConfig {
        let p = CueingConfig::paper();
        valid(CueingConfig {
            np,
            nc,
            limits: Limits {
                jerk_max: jerk,
                tilt_rate_max: None,
                ..p.limits
            },
            ..p
        })
    }

    #[test]
    fn the_sizes_are_those_of_the_built_qp() {
        let split = |np, nc| {
            valid(CueingConfig {
                np,
                nc,
                limits: Limits {
                    tilt_rate_max: Some(0.05),
                    ..CueingConfig::default().limits
                },
                ..CueingConfig::default()
            })
        };
        let mut cases = Vec::new();
        for (np, nc) in [(40, 3), (120, 10), (300, 24), (570, 18)] {
            cases.push(paper(np, nc, None));
            cases.push(paper(np, nc, Some(20.0)));
            cases.push(split(np, nc));
        }
        for cfg in &cases {
            let sh = Shape::of(cfg);
            let mpc = MpcCueing::new(cfg).expect("controller");
            let qp = mpc.condensed();
            let (n, m) = sh.dims();
            let what = format!("{}x{} {}", cfg.np(), cfg.nc(), sh.label());
            assert_eq!(n, qp.num_variables() as f64, "{what}");
            assert_eq!(m, qp.num_constraints() as f64, "{what}");
            assert_eq!(qp.a().nrows() as f64, m, "{what}");
            // The presolve's kept rows: estimated within two rows per output channel (the ends
            // of each dropped run) and never above the rows there are.
            let kept = mpc.kept_rows().map_or(m, |k| k.len() as f64);
            let slack = 2.0 * qp.layout().y_channels.len() as f64;
            assert!(sh.kept_rows() <= m, "{what}");
            assert!(
                (sh.kept_rows() - kept).abs() <= slack,
                "{what}: estimated {} kept rows, the presolve kept {kept}",
                sh.kept_rows()
            );
        }
        // The jerk limit adds one row per move, the tilt split an input and a rate output.
        let (a, b, c) = (
            Shape::of(&paper(300, 24, None)),
            Shape::of(&paper(300, 24, Some(20.0))),
            Shape::of(&split(300, 24)),
        );
        assert_eq!(b.dims().1 - a.dims().1, 24.0);
        assert_eq!(c.dims().0, 72.0);
        assert!(c.dims().1 > b.dims().1);
    }

    #[test]
    fn big_horizons_are_expensive_and_small_ones_cheap() {
        let e = simulate_mpc(&at(5000, 5000), 3501);
        assert!(
            e.exceeds_limits() && e.bytes > MAX_BYTES && e.seconds > MAX_SECONDS,
            "{e:?}"
        );
        let e = simulate_mpc(&at(570, 18), 3501);
        assert!(
            !e.exceeds_limits() && e.bytes < 50e6 && e.seconds < 1.0,
            "{e:?}"
        );
        // Clarabel at 2000x200: seconds per step.
        let clarabel = |np, nc| {
            let c = CueingConfig {
                np,
                nc,
                solver: SolverKind::Clarabel,
                ..CueingConfig::paper()
            };
            Shape::of(&valid(c)).step(Work::Run)
        };
        let native = Shape::of(&paper(570, 18, None)).step(Work::Run);
        let s = clarabel(2000, 200);
        assert!((2.0..10.0).contains(&s), "{s}");
        assert!(clarabel(570, 18) > 1e3 * native);
    }

    #[test]
    fn the_reference_the_split_and_the_channels_count() {
        let causal = CueingConfig {
            np: 2000,
            nc: 200,
            ..CueingConfig::default()
        };
        // The preview reference has no excess or frequency split (the causal default's).
        let (preview, _) = causal.clone().with_reference(ReferenceMode::Preview);
        let preview = valid(preview);
        let causal = valid(causal);
        let (c, p) = (
            simulate_mpc(&causal, 10_000),
            simulate_mpc(&preview, 10_000),
        );
        // The generic path: many times the fast path's step, and the recording held.
        assert!(p.seconds > 10.0 * c.seconds, "{c:?} {p:?}");
        assert!(p.bytes > c.bytes, "{c:?} {p:?}");
        // Without the tilt split: fewer variables and rows, a cheaper run.
        let paper = valid(CueingConfig {
            limits: Limits {
                tilt_rate_max: None,
                ..causal.config().limits
            },
            ..causal.config().clone()
        });
        let (split, plain) = (Shape::of(&causal).dims(), Shape::of(&paper).dims());
        assert!(
            split.0 > plain.0 && split.1 > plain.1,
            "{split:?} {plain:?}"
        );
        assert!(simulate_mpc(&paper, 10_000).seconds < c.seconds);
        // Four channels cost about four times one, more with a bigger one among them.
        let one = six_dof_mpc(&[&causal], 10_000, SixOutputs::Plots);
        let four = six_dof_mpc(&[&causal; 4], 10_000, SixOutputs::Plots);
        assert!(four.seconds > 3.0 * one.seconds && four.steps == 4.0 * one.steps);
        let mixed = six_dof_mpc(
            &[&causal, &causal, &causal, &preview],
            10_000,
            SixOutputs::Plots,
        );
        assert!(mixed.seconds > 5.0 * four.seconds, "{four:?} {mixed:?}");
        // A tuning candidate with random weights is assumed to iterate more.
        let sh = Shape::of(&causal);
        assert!(sh.step(Work::Tuning) > sh.step(Work::Run));
    }

    #[test]
    fn a_searched_tilt_rate_is_costed_with_the_split() {
        let base = CueingConfig {
            np: 300,
            nc: 20,
            limits: Limits {
                tilt_rate_max: None,
                ..CueingConfig::default().limits
            },
            ..CueingConfig::default()
        };
        let rate = Param {
            name: "limits.tilt_rate_max".into(),
            lo: 0.01,
            hi: 0.1,
            log: false,
            integer: false,
        };
        let plain = fidelity_candidate(&Candidate::Mpc(base.clone()), &[], &[2000]).unwrap();
        let split = fidelity_candidate(&Candidate::Mpc(base), &[rate], &[2000]).unwrap();
        assert!(
            split.0 > plain.0 && split.1 > plain.1,
            "{plain:?} {split:?}"
        );
        // A configuration that does not validate is its error, not an estimate.
        let bad = CueingConfig {
            np: 10,
            nc: 20,
            ..CueingConfig::default()
        };
        assert!(fidelity_candidate(&Candidate::Mpc(bad), &[], &[100]).is_err());
    }

    #[test]
    fn formats() {
        assert_eq!(fmt_bytes(1.5e9), "1.5 GB");
        assert_eq!(fmt_bytes_over(1.01e9), "1.01 GB");
        assert_eq!(fmt_seconds(90.0), "90.0 s");
        assert_eq!(fmt_seconds(7200.0), "2.0 h");
    }

    #[test]
    fn a_value_over_a_limit_never_reads_as_the_limit() {
        for b in [1.0004e9, 1.004e9, 1.04e9, 1.000_000_1e9, 3.2e9] {
            let text = fmt_bytes_over(b);
            let v: f64 = text.trim_end_matches(" GB").parse().unwrap();
            assert!(v > 1.0 && (v - b / 1e9).abs() < 0.06, "{b}: {text}");
        }
        assert_eq!(fmt_bytes_over(1.004e9), "1.004 GB");
        for s in [60.0001, 60.04, 60.4, 75.0] {
            let text = fmt_seconds_over(s);
            let v: f64 = text.trim_end_matches(" s").parse().unwrap();
            assert!(v > MAX_SECONDS && (v - s).abs() < 0.06, "{s}: {text}");
        }
    }
}
