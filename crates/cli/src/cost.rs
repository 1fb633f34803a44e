//! Up-front cost estimates: memory and time of a command from its horizons, `dt` (the number of
//! samples), populations and iterations and the QP backend, checked before any work. Above
//! [`MAX_BYTES`] or [`MAX_SECONDS`] the command refuses unless `--allow-expensive`.
//!
//! The formulas (docs/cli.md, "Cost estimates"; calibrated with `/usr/bin/time -v` and
//! `mca bench-qp` on a 2-core machine), with `n = 2·Nc` QP variables and
//! `m = 3·(Np + Nc)` constraint rows:
//!
//! * controller memory `10 MB + 8 B·(4.6·m·n + 6·n²)` — the condensed matrices (`G`, the
//!   constraint matrix and its presolved and softened copies, `H` and its factors);
//! * set-up `(0.6·Np·Nc + 0.0035·Np·Nc²) µs` (native; ×1.5 for Clarabel);
//! * per step, native `(2 + 0.006·Np + 1.6e-4·n² + 5e-6·m·n) µs`; Clarabel
//!   `1 ms + (12·n² + 200·n)·m_s ns` with `m_s = min(Np + 5·Nc, m)` the rows kept by the
//!   presolve;
//! * per sample of a closed-loop run with outputs (scenario, trajectory, hexapod check, metrics,
//!   `trajectory.csv` and the SVG plots): 250 B and 6 µs;
//! * a tuning run: its expected objective calls (GA: `pop + (pop − elites)·min(iters, 6)`, as
//!   the GA's re-proposals are answered by the memo cache; BOA: its whole budget) times the mean
//!   candidate cost over the search space (set-up + samples × step; 0 for pairs above the
//!   `J_com` bound), over the worker threads;
//! * a fidelity candidate (`tune --tune weights…`, [`fidelity_candidate`]): per training drive
//!   one MPC set-up and the closed loop (`samples × (step + 0.3 µs)`, the 0.3 µs being the
//!   loop without outputs: reference, plant, metrics, hexapod check), with `n = 3·Nc` and
//!   `m = 4·Np + 4·Nc` under the tilt split; the `preview` reference takes the generic path,
//!   `+ 0.35 ns·m·n` per step; a washout candidate `samples × (0.3 + 0.3) µs`. A tuning run is its
//!   objective calls (GA `pop + iters·(pop − elites)`, BOA its budget, NSGA-II
//!   `pop·(iters + 1)`) × that cost, over the worker threads ([`fidelity_tuning`]); `compare`
//!   is the sum of its runs ([`compare`]).

use crate::tune::planned_candidates;
use anyhow::{Result, bail};
use mca_cueing::fidelity::{Candidate, Param};
use mca_cueing::study::{Algo, StudySettings};
use mca_cueing::tuning::{TuningSettings, j_com_paper};
use mca_cueing::{CueingConfig, ReferenceMode, SolverKind};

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
/// reference, plant, trajectory, metrics and hexapod check (a washout tuning over the training
/// drives measured 0.34 µs per sample for the loop and the washout's step together).
pub const LOOP_SECONDS: f64 = 0.3e-6;
/// Memory per sample of a closed loop without outputs (trajectory and metrics; bytes).
pub const LOOP_BYTES: f64 = 160.0;
/// Extra time per step of the `preview` reference (the generic path: the reference
/// trajectory's gradient and the whole fill), per entry of the `m × n` constraint matrix (s;
/// measured 44 µs per step at 570×18 and 1.6 ms at 2000×200 with the tilt split,
/// docs/performance.md "The preview reference").
pub const PREVIEW_SECONDS_PER_MN: f64 = 0.35e-9;

fn rows(np: usize, nc: usize) -> (f64, f64) {
    (2.0 * nc as f64, 3.0 * (np + nc) as f64)
}

/// Memory of one MPC controller (bytes).
pub fn controller_bytes(np: usize, nc: usize) -> f64 {
    let (n, m) = rows(np, nc);
    BASE_BYTES + 8.0 * (4.6 * m * n + 6.0 * n * n)
}

/// Set-up time of one MPC controller (s).
pub fn setup_seconds(np: usize, nc: usize, solver: SolverKind) -> f64 {
    let (p, c) = (np as f64, nc as f64);
    let native = (0.6 * p * c + 0.0035 * p * c * c) * 1e-6;
    match solver {
        SolverKind::Clarabel => 1.5 * native,
        _ => native,
    }
}

/// Mean time of one MPC step (s).
pub fn step_seconds(np: usize, nc: usize, solver: SolverKind) -> f64 {
    let (n, m) = rows(np, nc);
    solver_step(np, nc, n, m, solver)
}

/// Mean time of one MPC step with `n` variables and `m` constraint rows (s).
fn solver_step(np: usize, nc: usize, n: f64, m: f64, solver: SolverKind) -> f64 {
    match solver {
        SolverKind::Clarabel => {
            let ms = ((np + 5 * nc) as f64).min(m);
            1e-3 + (12.0 * n * n + 200.0 * n) * ms * 1e-9
        }
        _ => native_step(np, n, m),
    }
}

/// Mean time of one native-solver MPC step with `n` variables and `m` constraint rows (s).
/// Calibrated after the lazy-bounds solver (docs/performance.md, "Per-step cost of the closed
/// loop"): a weight tuning at the paper's budget over 8 drives measured 2.07 µs per sample and
/// candidate in all (optimiser, loop and step on 2 threads) at (570, 18) with the tilt split
/// (n = 54, m = 2370), which this plus [`LOOP_SECONDS`] reproduces; the old coefficients
/// (2 + 0.006·Np + 1.6e-4·n² + 5e-6·m·n µs) were 3–4× too high since then.
fn native_step(np: usize, n: f64, m: f64) -> f64 {
    (1.0 + 0.0012 * np as f64 + 2e-5 * n * n + 0.5e-6 * m * n) * 1e-6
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
    /// What it is made of, for the message.
    pub detail: String,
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

impl Estimate {
    /// Print the estimate (stderr) and refuse it above the limits unless `allow`.
    pub fn check(&self, allow: bool) -> Result<()> {
        let over = self.bytes > MAX_BYTES || self.seconds > MAX_SECONDS;
        eprintln!(
            "cost estimate: {} memory, {} ({})",
            fmt_bytes(self.bytes),
            fmt_seconds(self.seconds),
            self.detail
        );
        if over && !allow {
            bail!(
                "refusing to start: the estimated cost ({} memory, {}) exceeds the limits of {} \
                 and {} s ({}); pass --allow-expensive to run it anyway",
                fmt_bytes(self.bytes),
                fmt_seconds(self.seconds),
                fmt_bytes(MAX_BYTES),
                MAX_SECONDS,
                self.detail
            );
        }
        if over {
            eprintln!("--allow-expensive: running it anyway");
        }
        Ok(())
    }
}

/// A closed-loop run of the MPC over `samples` samples with its outputs (`simulate`).
pub fn simulate_mpc(np: usize, nc: usize, solver: SolverKind, samples: usize) -> Estimate {
    let setup = setup_seconds(np, nc, solver);
    let step = step_seconds(np, nc, solver);
    let s = samples as f64;
    Estimate {
        bytes: controller_bytes(np, nc) + s * SAMPLE_BYTES,
        seconds: setup + s * (step + SAMPLE_SECONDS),
        detail: format!(
            "Np={np} Nc={nc} {}: set-up {} + {samples} steps × {} + outputs {}",
            solver.as_str(),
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
        detail: format!("washout filter: {samples} steps with outputs"),
    }
}

/// `bench-qp`: each horizon in turn (set-up and `steps` steps); memory of the largest, plus the
/// built-in drive (`samples`).
pub fn bench(
    horizons: &[(usize, usize)],
    solver: SolverKind,
    steps: usize,
    samples: usize,
) -> Estimate {
    let mut bytes: f64 = 0.0;
    let mut seconds = 0.0;
    let mut worst = (0.0, (0, 0));
    for &(np, nc) in horizons {
        bytes = bytes.max(controller_bytes(np, nc));
        let t = setup_seconds(np, nc, solver) + steps as f64 * step_seconds(np, nc, solver);
        if t > worst.0 {
            worst = (t, (np, nc));
        }
        seconds += t;
    }
    Estimate {
        bytes: bytes + samples as f64 * SCENARIO_BYTES,
        seconds,
        detail: format!(
            "{} horizons, {steps} steps each, {} solver; slowest {}x{}: {}",
            horizons.len(),
            solver.as_str(),
            worst.1.0,
            worst.1.1,
            fmt_seconds(worst.0)
        ),
    }
}

/// `export-qp`: set-up, two passes of `steps` steps, and the arrays held in memory.
pub fn export(np: usize, nc: usize, solver: SolverKind, steps: usize, samples: usize) -> Estimate {
    let (n, m) = rows(np, nc);
    let k = steps as f64;
    let arrays = 8.0 * (k * (2.0 * n + 2.0 * m + 2.0) + n * n + m * n);
    let setup = setup_seconds(np, nc, solver);
    let step = step_seconds(np, nc, solver);
    // Writing the arrays: ~ 200 MB/s.
    let write = 2.0 * arrays / 2e8;
    Estimate {
        bytes: controller_bytes(np, nc) + 2.0 * arrays + samples as f64 * SCENARIO_BYTES,
        seconds: setup + 2.0 * k * step + write,
        detail: format!(
            "Np={np} Nc={nc} {}: set-up {} + 2 × {steps} steps × {} + {} of arrays",
            solver.as_str(),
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
        Algo::Boa => planned_candidates(algo, s) as f64,
        Algo::Ga => {
            let p = s.population as f64;
            let children = (s.population - s.elites().min(s.population)) as f64;
            (p + children * s.iterations.min(6) as f64).min(s.candidate_budget() as f64)
        }
    }
}

/// Mean cost (s, one thread) of a candidate drawn uniformly from the search space, and the
/// largest controller memory of the candidates that are simulated.
pub fn candidate_cost(t: &TuningSettings, solver: SolverKind, samples: usize) -> (f64, f64) {
    let (plo, phi) = t.np_range;
    let (clo, chi) = t.nc_range;
    let (mut sum, mut count, mut bytes) = (0.0, 0usize, 0.0f64);
    for np in plo..=phi {
        for nc in clo..=chi.min(np) {
            count += 1;
            if t.j_com_max.is_some_and(|m| j_com_paper(np, nc) > m) {
                continue;
            }
            sum += setup_seconds(np, nc, solver) + samples as f64 * step_seconds(np, nc, solver);
            bytes = bytes.max(controller_bytes(np, nc));
        }
    }
    (sum / count.max(1) as f64, bytes)
}

/// `tune` / `study`: the runs `jobs` over `samples` samples, plus (`final_sims`) closed-loop
/// runs with outputs of the tuned controllers (the study's Table IV and figures).
pub fn tuning(
    t: &TuningSettings,
    solver: SolverKind,
    samples: usize,
    budget: &StudySettings,
    jobs: &[(Algo, usize)],
    final_sims: usize,
) -> Estimate {
    let threads = threads() as f64;
    let (per_candidate, worst_bytes) = candidate_cost(t, solver, samples);
    let evals: f64 = jobs
        .iter()
        .map(|&(a, _)| expected_evaluations(a, budget))
        .sum();
    let candidates: u64 = jobs
        .iter()
        .map(|&(a, _)| planned_candidates(a, budget))
        .sum();
    let tuning = evals * per_candidate / threads;
    let s = samples as f64;
    let sims = final_sims as f64
        * (setup_seconds(NP_TYPICAL, NC_TYPICAL, solver)
            + s * (step_seconds(NP_TYPICAL, NC_TYPICAL, solver) + SAMPLE_SECONDS));
    let bytes = BASE_BYTES
        + threads * worst_bytes
        + s * 64.0
        + budget.population as f64 * 500.0
        + candidates as f64 * 100.0
        + final_sims as f64 * s * SAMPLE_BYTES;
    Estimate {
        bytes,
        seconds: tuning + sims,
        detail: format!(
            "{} runs, ~{evals:.0} simulations of {samples} samples at {} each on {threads} \
             threads{}",
            jobs.len(),
            fmt_seconds(per_candidate),
            if final_sims > 0 {
                format!(" + {final_sims} closed-loop runs with outputs")
            } else {
                String::new()
            }
        ),
    }
}

/// QP variables and constraint rows of an MPC (`n = 2·Nc`, `m = 3·(Np + Nc)`; with the tilt
/// split three inputs and the total-rate row: `n = 3·Nc`, `m = 4·(Np + Nc)`).
/// QP variables and constraint rows `(n, m)` of an MPC at `(np, nc)`, with or without the tilt
/// split (three inputs and the extra pitch-rate output rows).
pub fn dims(np: usize, nc: usize, split: bool) -> (f64, f64) {
    if split {
        (3.0 * nc as f64, 4.0 * (np + nc) as f64)
    } else {
        rows(np, nc)
    }
}

/// Mean time of one step of the MPC `cfg` at horizons `(np, nc)` (s).
fn mpc_step(cfg: &CueingConfig, np: usize, nc: usize) -> f64 {
    let split = cfg.limits.tilt_rate_max.is_some();
    let (n, m) = dims(np, nc, split);
    let step = solver_step(np, nc, n, m, cfg.solver);
    if cfg.reference == ReferenceMode::Preview {
        step + PREVIEW_SECONDS_PER_MN * m * n
    } else {
        step
    }
}

/// Controller memory of the MPC `cfg` at `(np, nc)` (bytes, without the process base).
fn mpc_bytes(cfg: &CueingConfig, np: usize, nc: usize) -> f64 {
    let (n, m) = dims(np, nc, cfg.limits.tilt_rate_max.is_some());
    8.0 * (4.6 * m * n + 6.0 * n * n)
}

/// One closed loop without outputs of the MPC `cfg` over `samples` samples: time (s) and
/// controller memory (bytes).
pub fn mpc_run(cfg: &CueingConfig, samples: usize) -> (f64, f64) {
    let s = setup_seconds(cfg.np, cfg.nc, cfg.solver)
        + samples as f64 * (mpc_step(cfg, cfg.np, cfg.nc) + LOOP_SECONDS);
    (s, mpc_bytes(cfg, cfg.np, cfg.nc))
}

/// One closed loop without outputs of the washout over `samples` samples (s).
pub fn washout_run(samples: usize) -> f64 {
    samples as f64 * (WASHOUT_STEP + LOOP_SECONDS)
}

/// Mean cost (s, one thread) of one candidate of a fidelity tuning over drives of
/// `samples` samples — for the MPC one set-up and one closed loop per drive — and the
/// largest controller memory. If the horizons are searched, the mean over their ranges
/// (`Nc ≤ Np`).
pub fn fidelity_candidate(base: &Candidate, params: &[Param], samples: &[usize]) -> (f64, f64) {
    let total: usize = samples.iter().sum();
    match base {
        Candidate::Washout(_) => (washout_run(total), 0.0),
        Candidate::Mpc(cfg) => {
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
                let step = ((hi - lo) / 100).max(1);
                (lo..=hi).step_by(step).collect::<Vec<_>>()
            };
            let (mut sum, mut count, mut bytes) = (0.0, 0usize, 0.0f64);
            for &np in &grid(plo, phi) {
                for &nc in grid(clo, chi).iter().filter(|&&nc| nc <= np) {
                    let per_drive = setup_seconds(np, nc, cfg.solver);
                    sum += samples.len() as f64 * per_drive
                        + total as f64 * (mpc_step(cfg, np, nc) + LOOP_SECONDS);
                    bytes = bytes.max(mpc_bytes(cfg, np, nc));
                    count += 1;
                }
            }
            (sum / count.max(1) as f64, bytes)
        }
    }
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
        detail: format!(
            "{detail}: ~{evaluations:.0} candidates × {} ({} drives, {total} samples; a \
             candidate is one set-up and closed loop per drive) on {threads} threads",
            fmt_seconds(per_candidate),
            samples.len()
        ),
    }
}

/// `compare`: closed loops of the MPC configurations `mpcs` (each over every drive) and
/// `washouts` washouts, one after the other.
pub fn compare(mpcs: &[&CueingConfig], washouts: usize, samples: &[usize]) -> Estimate {
    let total: usize = samples.iter().sum();
    let longest = samples.iter().copied().max().unwrap_or(0) as f64;
    let (mut seconds, mut bytes) = (0.0, 0.0f64);
    for cfg in mpcs {
        for &n in samples {
            let (s, b) = mpc_run(cfg, n);
            seconds += s;
            bytes = bytes.max(b);
        }
    }
    seconds += washouts as f64 * washout_run(total);
    Estimate {
        bytes: BASE_BYTES + bytes + longest * LOOP_BYTES + total as f64 * SCENARIO_BYTES,
        seconds,
        detail: format!(
            "{} MPC and {washouts} washout runs over each of {} drives ({total} samples)",
            mpcs.len(),
            samples.len()
        ),
    }
}

/// Horizons of a typical tuned controller (for the study's final simulations).
const NP_TYPICAL: usize = 1000;
const NC_TYPICAL: usize = 100;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn big_horizons_are_expensive_and_small_ones_cheap() {
        let e = simulate_mpc(5000, 5000, SolverKind::Native, 3501);
        assert!(e.bytes > MAX_BYTES && e.seconds > MAX_SECONDS, "{e:?}");
        let e = simulate_mpc(570, 18, SolverKind::Native, 3501);
        assert!(e.bytes < 50e6 && e.seconds < 1.0, "{e:?}");
        // Clarabel at 2000x200: seconds per step.
        let s = step_seconds(2000, 200, SolverKind::Clarabel);
        assert!((2.0..10.0).contains(&s), "{s}");
        assert!(
            step_seconds(570, 18, SolverKind::Clarabel)
                > 1e3 * step_seconds(570, 18, SolverKind::Native)
        );
    }

    #[test]
    fn formats() {
        assert_eq!(fmt_bytes(1.5e9), "1.5 GB");
        assert_eq!(fmt_seconds(90.0), "90.0 s");
        assert_eq!(fmt_seconds(7200.0), "2.0 h");
    }
}
