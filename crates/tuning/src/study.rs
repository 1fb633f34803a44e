//! The paper's study (section IV; docs/model.md §7): seeded BOA and GA runs of the horizon tuning
//! ([`crate::tuning`]), their statistics, and the comparison of the tuned controllers.
//!
//! * [`run_algorithm`] runs one seeded tuning run of [`Algo::Boa`] or [`Algo::Ga`] (or
//!   evaluates the fixed trial-and-error pair [`Algo::Tae`], `(300, 3)`) on a shared
//!   [`EvalCache`] and returns a [`RunRecord`]: best horizons, fitness split into `J_MCA` and
//!   `J_com` (eq. 16–18), evaluations, cache hits, wall time and convergence history.
//! * **Settings** ([`StudySettings`]): the paper's GA (Table II: population 100, 45
//!   generations, crossover fraction 0.8, scattered crossover and adaptive-feasible mutation,
//!   `ceil(0.05·100) = 5` elites, function tolerance 1e-6 over MATLAB's 50-generation stall
//!   window) and BOA (`c = 0.01`, `a` rising from 0.1 to 0.3, `p = 0.5`, synchronous schedule).
//! * **Equal budgets.** A GA generation evaluates only its `pop − elites` new children (the
//!   elites are carried over), so the GA sees `pop + iters·(pop − elites)` candidates
//!   (`100 + 45·95 = 4375`). The BOA evaluates `pop` candidates per iteration; it is given the
//!   same candidate budget ([`StudySettings::candidate_budget`], counted as objective calls plus
//!   cache hits, so the shared cache does not change the comparison), i.e.
//!   `ceil((4375 − 100)/100) = 43` iterations (4400 candidates, the budget rounded up to whole
//!   iterations).
//! * **Seeds**: run `r` (0-based) of an algorithm uses `base_seed + 1000·a + r` (`a = 0` for GA,
//!   `1` for BOA), so the twenty runs are distinct and each is reproducible on its own.
//! * **Statistics**: [`mean_std`] (sample standard deviation, `n − 1`) and the Wilcoxon
//!   rank-sum / Mann–Whitney test [`rank_sum`] (written here: exact null distribution when there
//!   are no ties and both samples have at most 25 values, otherwise the normal approximation
//!   with tie correction and continuity correction).
//! * **Table IV**: [`ControllerRow`] holds the RMSE and correlation of the sensed pitch rate and
//!   specific force of a controller; [`improvement_percent`] is the paper's "decrease by x per
//!   cent" (`100·(old − new)/old`).
//!
//! ```
//! use mca_tuning::study::{mean_std, rank_sum};
//! let (m, s) = mean_std(&[1.0, 2.0, 3.0]);
//! assert!((m - 2.0).abs() < 1e-12 && (s - 1.0).abs() < 1e-12);
//! // Completely separated samples of 3 and 3: exact two-sided p = 2/20.
//! let t = rank_sum(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]).unwrap();
//! assert!(t.exact && (t.p_value - 0.1).abs() < 1e-12);
//! ```

use crate::tuning::{Assessment, CostModel, HorizonProblem, TRIAL_AND_ERROR, TuningError};
use mca_cueing::metrics::Metrics;
use mca_cueing::{Simulation, WashoutConfig, simulate, simulate_washout};
use mca_metaheuristics::{
    Boa, BoaSchedule, EvalCache, Ga, GaOperators, Observer, PowerExponent, Runner, Stall,
};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The paper's published numbers, for side-by-side comparison (section IV).
pub mod paper {
    /// Table III, GA column (best fitness of each of the ten runs).
    pub const TABLE3_GA: [f64; 10] = [
        6.8649, 6.8534, 6.8542, 6.8568, 6.8355, 6.8793, 6.8682, 6.8574, 6.8786, 6.8478,
    ];
    /// Table III, BOA column (labelled "BFO" in the paper).
    pub const TABLE3_BOA: [f64; 10] = [
        6.1106, 6.1947, 6.2837, 6.2003, 6.1885, 6.1106, 6.1955, 6.2034, 6.2837, 6.2082,
    ];
    /// Horizons found by the GA `(Np, Nc)`.
    pub const GA_HORIZONS: (usize, usize) = (450, 9);
    /// Horizons found by the BOA `(Np, Nc)`.
    pub const BOA_HORIZONS: (usize, usize) = (570, 18);
    /// Table IV, RMSE of the sensed pitch rate (SCC ω_θ): TAE, GA, BOA.
    pub const RMSE_W: [f64; 3] = [0.0193, 0.0096, 0.0075];
    /// Table IV, RMSE of the sensed specific force (OTO a_x): TAE, GA, BOA.
    pub const RMSE_F: [f64; 3] = [0.4278, 0.3443, 0.3348];
    /// Table IV, CC of the sensed pitch rate: TAE, GA, BOA.
    pub const CC_W: [f64; 3] = [0.8140, 0.9545, 0.9720];
    /// Table IV, CC of the sensed specific force: TAE, GA, BOA.
    pub const CC_F: [f64; 3] = [0.1860, 0.4443, 0.5090];
    /// Quoted improvements of BOA (per cent): pitch-rate RMSE vs GA and vs TAE, specific-force
    /// RMSE vs GA and vs TAE.
    pub const IMPROVEMENTS: [f64; 4] = [21.88, 61.14, 2.76, 21.73];
}

/// Which tuning method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    /// The genetic algorithm (Table II).
    Ga,
    /// The butterfly optimisation algorithm (section III.C).
    Boa,
    /// The paper's trial-and-error pair `(300, 3)`.
    Tae,
}

impl Algo {
    /// `"ga"`, `"boa"` or `"tae"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Algo::Ga => "ga",
            Algo::Boa => "boa",
            Algo::Tae => "tae",
        }
    }
    fn index(self) -> u64 {
        match self {
            Algo::Ga => 0,
            Algo::Boa => 1,
            Algo::Tae => 2,
        }
    }
}

/// A tuning method as a command chooses it (`mca tune --algo`): the study's [`Algo`]s, or
/// NSGA-II for the fidelity tuning's Pareto front. With feature `clap` it is a
/// `clap::ValueEnum`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Butterfly optimisation algorithm.
    Boa,
    /// Genetic algorithm.
    Ga,
    /// The trial-and-error pair (300, 3) (paper horizons only).
    Tae,
    /// NSGA-II: the Pareto front of specific-force against pitch-rate error (fidelity targets
    /// only).
    Nsga2,
}

impl Method {
    /// `boa`, `ga`, `tae` or `nsga2`.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Boa => "boa",
            Method::Ga => "ga",
            Method::Tae => "tae",
            Method::Nsga2 => "nsga2",
        }
    }

    /// `BOA`, `GA`, `TAE` or `NSGA-II`, for messages.
    pub fn label(self) -> &'static str {
        match self {
            Method::Ga => "GA",
            Method::Boa => "BOA",
            Method::Nsga2 => "NSGA-II",
            Method::Tae => "TAE",
        }
    }

    /// The study's algorithm (`None` for NSGA-II, which the horizon study does not have).
    pub fn study_algo(self) -> Option<Algo> {
        match self {
            Method::Boa => Some(Algo::Boa),
            Method::Ga => Some(Algo::Ga),
            Method::Tae => Some(Algo::Tae),
            Method::Nsga2 => None,
        }
    }
}

/// Budget and algorithm settings of a study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudySettings {
    /// Runs per algorithm (paper: 10).
    pub runs: usize,
    /// Population size of both algorithms (paper: 100).
    pub population: usize,
    /// GA generations (paper: 45); the BOA gets the same candidate budget.
    pub iterations: usize,
    /// Base seed (see the module docs for the per-run seeds).
    pub base_seed: u64,
}

impl Default for StudySettings {
    fn default() -> Self {
        Self::paper()
    }
}

impl StudySettings {
    /// The paper's budget: 10 runs, population 100, 45 iterations.
    pub fn paper() -> Self {
        Self {
            runs: 10,
            population: 100,
            iterations: 45,
            base_seed: 1,
        }
    }

    /// The reduced budget of `mca study --quick` (a study of a few minutes on 2 cores): 10 runs,
    /// population 20, 10 iterations, from `seed`.
    pub fn quick(seed: u64) -> Self {
        Self {
            runs: 10,
            population: 20,
            iterations: 10,
            base_seed: seed,
        }
    }

    /// What this budget is, for `study.md` and stderr: the reduced one (`quick`), the paper's
    /// or a custom one.
    pub fn budget_note(&self, quick: bool) -> &'static str {
        if quick {
            "REDUCED budget (--quick)"
        } else if self.runs == 10 && self.population == 100 && self.iterations == 45 {
            "the paper's budget"
        } else {
            "a custom budget"
        }
    }

    /// Check the budget.
    ///
    /// # Errors
    /// [`TuningError::InvalidSetting`] for zero runs, a population below 2 or zero iterations.
    pub fn validate(&self) -> Result<(), TuningError> {
        let bad = |field: &'static str, v: usize, reason: &str| TuningError::InvalidSetting {
            field,
            value: v.to_string(),
            reason: reason.into(),
        };
        if self.runs == 0 {
            return Err(bad("runs", 0, "at least one run per algorithm is needed"));
        }
        if self.population < 2 {
            return Err(bad("population", self.population, "must be ≥ 2"));
        }
        if self.iterations == 0 {
            return Err(bad("iterations", 0, "must be ≥ 1"));
        }
        Ok(())
    }

    /// The GA's elite count, `ceil(0.05·pop)` (MATLAB's default).
    pub fn elites(&self) -> usize {
        (0.05 * self.population as f64).ceil() as usize
    }

    /// Candidates the GA examines: `pop + iters·(pop − elites)`; the BOA's budget.
    pub fn candidate_budget(&self) -> usize {
        self.population + self.iterations * (self.population - self.elites().min(self.population))
    }

    /// Candidates one run of `algo` examines: the candidate budget for the GA, whole BOA
    /// iterations (the budget rounded up to a multiple of the population), 1 for the TAE.
    pub fn planned_candidates(&self, algo: Algo) -> u64 {
        match algo {
            Algo::Tae => 1,
            Algo::Ga => self.candidate_budget() as u64,
            Algo::Boa => {
                let extra = self.candidate_budget().saturating_sub(self.population);
                (self.population + extra.div_ceil(self.population) * self.population) as u64
            }
        }
    }

    /// The seed of run `run` of `algo`.
    pub fn seed(&self, algo: Algo, run: usize) -> u64 {
        self.base_seed
            .wrapping_add(1000 * algo.index())
            .wrapping_add(run as u64)
    }
}

/// One entry of a run's convergence history.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConvergencePoint {
    /// Iteration (0 = the initial population).
    pub iteration: usize,
    /// Best accepted fitness so far.
    pub best: f64,
    /// Mean fitness of the population's accepted members.
    pub mean: f64,
}

/// The outcome of one tuning run (one row of `runs.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Which method.
    pub algo: Algo,
    /// Run number (0-based).
    pub run: usize,
    /// Seed.
    pub seed: u64,
    /// Best prediction horizon.
    pub np: usize,
    /// Best control horizon.
    pub nc: usize,
    /// Its fitness (eq. 16).
    pub fitness: f64,
    /// Its `J_MCA` (eq. 17).
    pub j_mca: f64,
    /// Its `J_com` (eq. 18 or measured).
    pub j_com: f64,
    /// Objective calls made by this run (cache hits excluded).
    pub evaluations: usize,
    /// Candidates answered by the (shared) cache.
    pub cache_hits: usize,
    /// Rejected objective calls.
    pub rejections: usize,
    /// Iterations completed.
    pub iterations: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Best and mean fitness after each iteration.
    pub convergence: Vec<ConvergencePoint>,
}

/// Run one seeded tuning run of `algo` (or evaluate the trial-and-error pair for
/// [`Algo::Tae`]) with a shared memo cache.
///
/// `interrupt`, if given, is checked after the run: a run during which it was set is discarded
/// ([`TuningError::Interrupted`]); give the same flag to [`HorizonProblem::with_interrupt`] so
/// that the run stops quickly.
///
/// # Errors
/// Invalid settings, an optimiser failure (e.g. every candidate rejected), or an interrupt.
pub fn run_algorithm(
    problem: &HorizonProblem,
    algo: Algo,
    run: usize,
    settings: &StudySettings,
    cache: &Arc<EvalCache>,
    observer: Option<&mut dyn Observer>,
    interrupt: Option<&AtomicBool>,
) -> Result<RunRecord, TuningError> {
    settings.validate()?;
    let seed = settings.seed(algo, run);
    let interrupted = || interrupt.is_some_and(|f| f.load(Ordering::Relaxed));
    let start = std::time::Instant::now();
    if algo == Algo::Tae {
        return trial_and_error(problem, run, seed, start, &interrupted);
    }
    let mut runner = Runner::new(problem).seed(seed).cache(cache.clone());
    if let Some(o) = observer {
        runner = runner.observer(o);
    }
    let result = match algo {
        Algo::Ga => runner
            .max_iterations(settings.iterations)
            .stall(Stall::default())
            .run(Ga::new(settings.population).operators(GaOperators::Continuous)),
        _ => runner
            .max_evaluations(settings.candidate_budget())
            .run(study_boa(settings.population)),
    };
    if interrupted() {
        return Err(TuningError::Interrupted);
    }
    let report = result?;
    let np = report.best_point[0].round() as usize;
    let nc = report.best_point[1].round() as usize;
    let (j_mca, j_com) = best_split(problem, (np, nc), report.best_fitness, &interrupted)?;
    Ok(RunRecord {
        algo,
        run,
        seed,
        np,
        nc,
        fitness: report.best_fitness,
        j_mca,
        j_com,
        evaluations: report.evaluations,
        cache_hits: report.cache_hits,
        rejections: report.rejections,
        iterations: report.iterations,
        seconds: start.elapsed().as_secs_f64(),
        convergence: report
            .history
            .iter()
            .map(|h| ConvergencePoint {
                iteration: h.iteration,
                best: h.best,
                mean: h.mean,
            })
            .collect(),
    })
}

/// The trial-and-error "run": the pair [`TRIAL_AND_ERROR`] assessed once (an error if it is
/// rejected).
fn trial_and_error(
    problem: &HorizonProblem,
    run: usize,
    seed: u64,
    start: std::time::Instant,
    interrupted: &dyn Fn() -> bool,
) -> Result<RunRecord, TuningError> {
    let (np, nc) = TRIAL_AND_ERROR;
    let a = problem.assess(np, nc)?;
    if interrupted() {
        return Err(TuningError::Interrupted);
    }
    let b = match a {
        Assessment::Accepted(b) => b,
        Assessment::Rejected { rejection, .. } => {
            return Err(TuningError::InvalidSetting {
                field: "tae",
                value: format!("({np}, {nc})"),
                reason: format!("the trial-and-error pair is rejected: {rejection}"),
            });
        }
    };
    Ok(RunRecord {
        algo: Algo::Tae,
        run,
        seed,
        np,
        nc,
        fitness: b.fitness,
        j_mca: b.j_mca,
        j_com: b.j_com,
        evaluations: 1,
        cache_hits: 0,
        rejections: 0,
        iterations: 0,
        seconds: start.elapsed().as_secs_f64(),
        convergence: vec![ConvergencePoint {
            iteration: 0,
            best: b.fitness,
            mean: b.fitness,
        }],
    })
}

/// The best point's split into `J_MCA` and `J_com`: a cache-free re-evaluation with eq. 18;
/// with the measured cost the cached fitness `best_fitness` is kept and the split re-measured.
fn best_split(
    problem: &HorizonProblem,
    (np, nc): (usize, usize),
    best_fitness: f64,
    interrupted: &dyn Fn() -> bool,
) -> Result<(f64, f64), TuningError> {
    let w_com = problem.settings().w_com;
    match problem.assess(np, nc)? {
        Assessment::Accepted(b) => Ok(match problem.settings().cost {
            CostModel::Measured if w_com > 0.0 => (b.j_mca, (best_fitness - b.j_mca) / w_com),
            _ => (b.j_mca, b.j_com),
        }),
        Assessment::Rejected { rejection, .. } => {
            if interrupted() {
                return Err(TuningError::Interrupted);
            }
            Err(TuningError::InvalidSetting {
                field: "best",
                value: format!("({np}, {nc})"),
                reason: format!("the reported best is rejected on re-evaluation: {rejection}"),
            })
        }
    }
}

/// Mean and sample standard deviation (`n − 1`; 0 for one value, NaN for none).
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
    (mean, var.sqrt())
}

/// Result of the Wilcoxon rank-sum (Mann–Whitney U) test of sample `a` against sample `b`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RankSum {
    /// Size of `a`.
    pub n1: usize,
    /// Size of `b`.
    pub n2: usize,
    /// Rank sum of `a` in the pooled sample (mid-ranks for ties).
    pub w: f64,
    /// `U = W − n1(n1+1)/2`: the number of pairs with `a_i > b_j` (ties count ½).
    pub u: f64,
    /// Normal score of `U` (tie- and continuity-corrected; 0 when exact).
    pub z: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    /// Whether the p-value is exact (no ties, both samples ≤ 25) or the normal approximation.
    pub exact: bool,
    /// Number of tied groups in the pooled sample.
    pub tie_groups: usize,
}

/// Two-sided Wilcoxon rank-sum / Mann–Whitney test of `a` against `b`.
///
/// Returns `None` if either sample is empty or contains a non-finite value. Exact null
/// distribution (counting the subsets of ranks by dynamic programming) when there are no ties and
/// both samples have at most 25 values; otherwise the normal approximation with
/// `σ² = n1 n2/12 · ((N+1) − Σ(t³ − t)/(N(N−1)))` and a continuity correction of ½. If all
/// values are tied the p-value is 1.
pub fn rank_sum(a: &[f64], b: &[f64]) -> Option<RankSum> {
    let (n1, n2) = (a.len(), b.len());
    if n1 == 0 || n2 == 0 || a.iter().chain(b).any(|v| !v.is_finite()) {
        return None;
    }
    let n = n1 + n2;
    let mut pooled: Vec<(f64, bool)> = a
        .iter()
        .map(|&v| (v, true))
        .chain(b.iter().map(|&v| (v, false)))
        .collect();
    pooled.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut w = 0.0;
    let mut tie_sum = 0.0;
    let mut tie_groups = 0;
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && pooled[j + 1].0 == pooled[i].0 {
            j += 1;
        }
        let t = (j - i + 1) as f64;
        let mid = (i + j) as f64 / 2.0 + 1.0;
        for p in &pooled[i..=j] {
            if p.1 {
                w += mid;
            }
        }
        if j > i {
            tie_groups += 1;
            tie_sum += t * t * t - t;
        }
        i = j + 1;
    }
    let u = w - (n1 * (n1 + 1)) as f64 / 2.0;
    let mean_u = (n1 * n2) as f64 / 2.0;
    if tie_groups == 0 && n1 <= 25 && n2 <= 25 {
        // counts[k][s]: subsets of size k of {1..N} with rank sum s, via U directly:
        // the number of ways to get U = u for sizes (n1, n2) follows the recursion
        // f(u; m, k) = f(u − k; m − 1, k) + f(u; m, k − 1).
        let max_u = n1 * n2;
        let dist = mann_whitney_counts(n1, n2);
        let total: f64 = dist.iter().sum();
        let u_int = u.round() as usize;
        let lo = u_int.min(max_u - u_int);
        let tail: f64 = dist[..=lo].iter().sum::<f64>() / total;
        let p = (2.0 * tail).min(1.0);
        return Some(RankSum {
            n1,
            n2,
            w,
            u,
            z: 0.0,
            p_value: p,
            exact: true,
            tie_groups,
        });
    }
    let nf = n as f64;
    let var = (n1 * n2) as f64 / 12.0 * ((nf + 1.0) - tie_sum / (nf * (nf - 1.0)));
    if var <= 0.0 {
        return Some(RankSum {
            n1,
            n2,
            w,
            u,
            z: 0.0,
            p_value: 1.0,
            exact: false,
            tie_groups,
        });
    }
    let d = u - mean_u;
    let cc = if d.abs() >= 0.5 { 0.5 * d.signum() } else { d };
    let z = (d - cc) / var.sqrt();
    let p = (2.0 * normal_sf(z.abs())).min(1.0);
    Some(RankSum {
        n1,
        n2,
        w,
        u,
        z,
        p_value: p,
        exact: false,
        tie_groups,
    })
}

/// Number of arrangements giving each `U = 0..=n1·n2` under the null hypothesis.
fn mann_whitney_counts(n1: usize, n2: usize) -> Vec<f64> {
    // f[m][k][u]: sequences of m a's and k b's with U = u (U counts pairs a > b, i.e. for each a
    // the number of b's before it). Build by appending the largest element.
    let max_u = n1 * n2;
    let mut f = vec![vec![vec![0.0f64; max_u + 1]; n2 + 1]; n1 + 1];
    for k in 0..=n2 {
        f[0][k][0] = 1.0;
    }
    for m in 1..=n1 {
        f[m][0][0] = 1.0;
        for k in 1..=n2 {
            for u in 0..=m * k {
                // Largest element is an `a` (beats all k b's) or a `b`.
                let from_a = if u >= k { f[m - 1][k][u - k] } else { 0.0 };
                let from_b = f[m][k - 1][u];
                f[m][k][u] = from_a + from_b;
            }
        }
    }
    f[n1][n2].clone()
}

/// Upper tail `P(Z > z)` of the standard normal (Numerical Recipes' `erfc` Chebyshev fit,
/// relative error < 1.2e-7).
fn normal_sf(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// One row of Table IV: a controller's sensation RMSE and correlation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerRow {
    /// Label (`"TAE"`, `"GA"`, `"BOA"`, `"washout"`).
    pub label: String,
    /// Horizons, if an MPC.
    pub horizons: Option<(usize, usize)>,
    /// RMSE of the sensed pitch rate (rad/s).
    pub rmse_w_hat: f64,
    /// CC of the sensed pitch rate.
    pub cc_w_hat: Option<f64>,
    /// RMSE of the sensed specific force (m/s²).
    pub rmse_f_hat: f64,
    /// CC of the sensed specific force.
    pub cc_f_hat: Option<f64>,
    /// Workspace violations (steps).
    pub workspace_violations: usize,
    /// Median step time (µs).
    pub median_step_us: f64,
}

impl ControllerRow {
    /// The row of a simulation's metrics.
    pub fn from_metrics(label: &str, horizons: Option<(usize, usize)>, m: &Metrics) -> Self {
        Self {
            label: label.to_string(),
            horizons,
            rmse_w_hat: m.rmse_w_hat,
            cc_w_hat: m.cc_w_hat,
            rmse_f_hat: m.rmse_f_hat,
            cc_f_hat: m.cc_f_hat,
            workspace_violations: m.workspace_violations,
            median_step_us: m.step_us.median,
        }
    }
}

/// The paper's "decreases by x per cent": `100·(old − new)/old`.
///
/// ```
/// // Table IV: BOA vs TAE pitch-rate RMSE, 0.0193 → 0.0075: 61.14 %.
/// let p = mca_tuning::study::improvement_percent(0.0193, 0.0075);
/// assert!((p - 61.14).abs() < 0.01);
/// ```
pub fn improvement_percent(old: f64, new: f64) -> f64 {
    100.0 * (old - new) / old
}

/// The best run of an algorithm (smallest fitness; the first on ties).
pub fn best_run(runs: &[RunRecord], algo: Algo) -> Option<&RunRecord> {
    runs.iter()
        .filter(|r| r.algo == algo)
        .min_by(|a, b| a.fitness.total_cmp(&b.fitness))
}

/// The files written again at the end of a study (stale when a resumed study starts:
/// [`crate::resume::open`]'s `regenerated`).
pub const FINAL_FILES: [&str; 7] = [
    "study.md",
    "fig2_convergence.svg",
    "fig3_boxplot.svg",
    "fig4_reference.svg",
    "fig5_sensations.svg",
    "fig6_errors.svg",
    "fig7_platform.svg",
];

/// A controller of Table IV: its label (`GA (12, 5)`, `washout`), its horizons (`None`: the
/// washout) and its closed-loop run on the study's drive.
pub type TunedRun = (String, Option<(usize, usize)>, Simulation);

/// The closed loops of Table IV on `problem`'s drive: trial and error, the GA's and the BOA's
/// best of `runs` (if any), and the default washout, with a note of why the washout was not run
/// (empty if it was).
///
/// # Errors
/// [`TuningError::Simulation`] naming the controller whose run failed, or the horizons'
/// [`TuningError::Cueing`].
pub fn tuned_controllers(
    problem: &HorizonProblem,
    runs: &[RunRecord],
) -> Result<(Vec<TunedRun>, String), TuningError> {
    let cfg = problem.config();
    let scenario = problem.scenario();
    let mut pairs: Vec<(&str, (usize, usize))> = vec![("TAE", TRIAL_AND_ERROR)];
    if let Some(b) = best_run(runs, Algo::Ga) {
        pairs.push(("GA", (b.np, b.nc)));
    }
    if let Some(b) = best_run(runs, Algo::Boa) {
        pairs.push(("BOA", (b.np, b.nc)));
    }
    let mut sims: Vec<TunedRun> = Vec::new();
    for (label, (np, nc)) in pairs {
        let c = cfg.with_horizons(np, nc)?;
        let sim = simulate(&c, scenario).map_err(|source| TuningError::Simulation {
            label: label.to_string(),
            source,
        })?;
        sims.push((format!("{label} ({np}, {nc})"), Some((np, nc)), sim));
    }
    let mut washout_note = String::new();
    match WashoutConfig::default()
        .validate()
        .and_then(|p| simulate_washout(cfg, &p, scenario))
    {
        Ok(sim) => sims.push(("washout".into(), None, sim)),
        Err(e) => washout_note = format!("(washout baseline not run: {e})"),
    }
    Ok((sims, washout_note))
}

/// The BOA with the study's settings (sensory modality 0.01, power exponent from
/// 0.1 to 0.3, switch probability 0.5, synchronous fragrance update) and `population`
/// butterflies: the one BOA of the study and of `mca tune --algo boa`.
pub fn study_boa(population: usize) -> Boa {
    Boa::new(population)
        .sensory_modality(0.01)
        .power_exponent(PowerExponent::Linear {
            start: 0.1,
            end: 0.3,
        })
        .switch_probability(0.5)
        .schedule(BoaSchedule::Synchronous)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_distribution_matches_enumeration() {
        // Enumerate all C(7,3) assignments of ranks for n1 = 3, n2 = 4.
        let (n1, n2) = (3usize, 4usize);
        let dist = mann_whitney_counts(n1, n2);
        let mut brute = vec![0.0; n1 * n2 + 1];
        for mask in 0u32..(1 << (n1 + n2)) {
            if mask.count_ones() as usize != n1 {
                continue;
            }
            let w: usize = (0..n1 + n2)
                .filter(|i| mask & (1 << i) != 0)
                .map(|i| i + 1)
                .sum();
            brute[w - n1 * (n1 + 1) / 2] += 1.0;
        }
        assert_eq!(dist, brute);
        assert_eq!(dist.iter().sum::<f64>(), 35.0);
    }

    #[test]
    fn rank_sum_known_values() {
        // Ten vs ten, completely separated: exact p = 2 / C(20, 10).
        let a: Vec<f64> = (0..10).map(f64::from).collect();
        let b: Vec<f64> = (10..20).map(f64::from).collect();
        let t = rank_sum(&a, &b).unwrap();
        assert!(t.exact);
        assert_eq!(t.u, 0.0);
        assert!((t.p_value - 2.0 / 184_756.0).abs() < 1e-15);
        // Symmetric in the sense p(a, b) = p(b, a), U(a,b) + U(b,a) = n1 n2.
        let t2 = rank_sum(&b, &a).unwrap();
        assert_eq!(t2.u, 100.0);
        assert!((t2.p_value - t.p_value).abs() < 1e-15);
        // With ties: normal approximation; identical samples give p = 1.
        let t3 = rank_sum(&[1.0, 1.0, 2.0], &[1.0, 2.0, 2.0]).unwrap();
        assert!(!t3.exact && t3.tie_groups == 2);
        assert!(t3.p_value > 0.5 && t3.p_value <= 1.0);
        assert_eq!(rank_sum(&[3.0; 4], &[3.0; 5]).unwrap().p_value, 1.0);
        assert!(rank_sum(&[], &[1.0]).is_none());
        assert!(rank_sum(&[f64::NAN], &[1.0]).is_none());
    }

    #[test]
    fn normal_tail_values() {
        assert!((normal_sf(0.0) - 0.5).abs() < 1e-7);
        assert!((normal_sf(1.959_963_985) - 0.025).abs() < 1e-7);
        assert!((normal_sf(-1.0) - 0.841_344_746).abs() < 1e-7);
    }

    #[test]
    fn budgets_and_seeds() {
        let s = StudySettings::paper();
        assert_eq!(s.elites(), 5);
        assert_eq!(s.candidate_budget(), 4375);
        assert_ne!(s.seed(Algo::Ga, 0), s.seed(Algo::Boa, 0));
        assert_ne!(s.seed(Algo::Ga, 0), s.seed(Algo::Ga, 1));
        let bad = StudySettings {
            runs: 0,
            ..StudySettings::paper()
        };
        assert!(matches!(
            bad.validate(),
            Err(TuningError::InvalidSetting { field: "runs", .. })
        ));
        let (m, sd) = mean_std(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert!((m - 5.0).abs() < 1e-12);
        assert!((sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
    }
}
