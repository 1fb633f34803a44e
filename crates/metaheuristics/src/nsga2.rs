//! **NSGA-II**, the elitist non-dominated sorting genetic algorithm of Deb, Pratap, Agarwal &
//! Meyarivan (2002), over a [`MultiObjectiveProblem`], with the Pareto utilities it is built
//! from ([`dominates`], [`non_dominated_fronts`], [`constrained_non_dominated_fronts`],
//! [`crowding_distance`], [`hypervolume`]).
//!
//! ## Problem and dominance
//! Minimise `F(x) = (f₁(x), …, f_M(x))` over the feasible region `X` (box, integrality,
//! linear constraints `aᵀx ≤ b`, cheap constraints; see [`MultiObjectiveProblem`]). `a`
//! **dominates** `b` (`a ≺ b`) iff `aₘ ≤ bₘ` for every `m` and `aₘ < bₘ` for at least one.
//! An evaluated candidate is either *accepted* (constraint violation `CV = 0`) or *rejected*
//! ([`Rejection`], `CV = violation > 0`, `+∞` if unmeasured). **Constrained domination**
//! (Deb et al. 2002, section VI, Definition 1): `a ≺_c b` iff
//! 1. `CV(a) = 0 < CV(b)` (accepted beats rejected), or
//! 2. `0 < CV(a) < CV(b)` (the less violating of two rejected), or
//! 3. `CV(a) = CV(b) = 0` and `F(a) ≺ F(b)`.
//!
//! So every accepted candidate is in an earlier front than every rejected one, rejected
//! candidates are ordered by violation alone (their objectives are never read), and the
//! returned front — the accepted members of the first front — never holds a rejected
//! candidate.
//!
//! ## Fast non-dominated sorting (section III.A)
//! For each `p`: `S_p = {q : p ≺_c q}` and `n_p = |{q : q ≺_c p}|`, by one comparison per pair
//! (`O(M N²)`). Front 1 is `{p : n_p = 0}`; front `k + 1` is what remains with `n_q = 0` after
//! decrementing `n_q` for every `q ∈ S_p`, `p ∈` front `k`. The **rank** of `p` is its front's
//! index (0-based here).
//!
//! ## Crowding distance (section III.B)
//! Within one front of accepted members, for each objective `m` sort the front by `fₘ`; the
//! two extreme members get `∞`; an interior member `i` adds
//! `(fₘ(i₊) − fₘ(i₋)) / (fₘᵐᵃˣ − fₘᵐⁱⁿ)` with `i₋`, `i₊` its neighbours in that order (a
//! degenerate objective, `fₘᵐᵃˣ = fₘᵐⁱⁿ`, adds nothing). A front of one or two members is all
//! `∞`. Rejected members get distance 0.
//!
//! ## One generation (section III.C)
//! Parent population `P_t` (`N` members with rank and crowding distance):
//! 1. **binary tournament** with the crowded-comparison operator `≺_n`: of two distinct members
//!    drawn uniformly, the lower rank wins, then the larger crowding distance, then a fair coin;
//! 2. pairs of winners `(p₁, p₂)` give two children by **SBX** with probability `p_c` (else
//!    copies), then **polynomial mutation**; `N` children in all (the last pair gives one
//!    child if `N` is odd);
//! 3. integer variables are **rounded to the nearest integer** inside the bounds (as the GA's
//!    continuous operators and the BOA do), then each child is **repaired** towards its parent
//!    (`p₁` for the first child, `p₂` for the second) into the linear and cheap constraints by
//!    the same bisection as the GA and BOA ([`SearchSpace::repair_with`]); so every evaluated
//!    point is feasible for those constraints;
//! 4. the children `Q_t` are evaluated as one rayon batch;
//! 5. **elitist survival**: `R_t = P_t ∪ Q_t` (`2N`) is sorted into fronts; `P_{t+1}` takes
//!    whole fronts while they fit; the front that does not fit is sorted by crowding distance
//!    (computed on the whole front), descending, ties in random order (as pymoo's
//!    `randomized_argsort`), and its first members fill the population. Ranks and distances
//!    computed on `R_t` are kept for the next tournament, as in Deb's code.
//!
//! **SBX** (simulated binary crossover, Deb & Agrawal 1995; the bounded form of Deb's NSGA-II
//! code): with probability ½ per variable and if `|p₁ − p₂| > 10⁻¹⁴`, let `y₁ < y₂` be the
//! parents' values, `[l, u]` the bounds, `r ~ U(0, 1)` and, for the lower child,
//! `β = 1 + 2(y₁ − l)/(y₂ − y₁)` (upper child: `β = 1 + 2(u − y₂)/(y₂ − y₁)`),
//! `α = 2 − β^{−(η_c+1)}`,
//! `β_q = (rα)^{1/(η_c+1)}` if `r ≤ 1/α`, else `(1/(2 − rα))^{1/(η_c+1)}`;
//! children `c₁ = ½[(y₁ + y₂) − β_q(y₂ − y₁)]`, `c₂ = ½[(y₁ + y₂) + β_q(y₂ − y₁)]`, clamped to
//! `[l, u]` and assigned to the two children in random order (otherwise the children copy
//! their parents' values).
//!
//! **Polynomial mutation** (Deb & Goyal 1996; the bounded form of Deb's code): with probability
//! `p_m` per variable, `δ₁ = (y − l)/(u − l)`, `δ₂ = (u − y)/(u − l)`, `r ~ U(0, 1)`,
//! `δ_q = [2r + (1 − 2r)(1 − δ₁)^{η_m+1}]^{1/(η_m+1)} − 1` if `r ≤ ½`, else
//! `δ_q = 1 − [2(1 − r) + 2(r − ½)(1 − δ₂)^{η_m+1}]^{1/(η_m+1)}`; `y ← y + δ_q(u − l)`,
//! clamped. Fixed variables (`l = u`) are left alone.
//!
//! Defaults ([`Nsga2::new`]): `p_c = 0.9`, `η_c = 20`, `p_m = 1/n` (`n` variables),
//! `η_m = 20` — the values of Deb et al. (2002) section V (which uses `η_c = η_m = 20`,
//! `p_c = 0.9`, `p_m = 1/n`).
//!
//! ## Hypervolume
//! Given a reference point `r`, the hypervolume of a set `A` is the Lebesgue measure of
//! `⋃_{a ∈ A} [a₁, r₁] × … × [a_M, r_M]` (points not strictly below `r` in every objective
//! add nothing). Two objectives: one sweep in increasing `f₁`; more: slicing along the last
//! objective (HSO, While et al. 2006), exact, `O(N^{M−1} log N)`. With
//! [`Nsga2::reference_point`] it is recorded for the front after every generation, so a
//! convergence curve can be plotted.
//!
//! ## Determinism
//! All random numbers come from one `Xoshiro256PlusPlus::seed_from_u64(seed)` on the driver
//! thread; the parallel part only calls the (pure) objective and collects the results in
//! order; every sort has a total tie-break. So a run is bit-identical with 1 or 2 threads.
//!
//! ## Sources
//! - K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective genetic
//!   algorithm: NSGA-II", *IEEE Trans. Evol. Comput.* 6(2), 182–197, 2002, and the authors'
//!   C code (nsga2-gnu, revision 1.1.6: `realcross`, `real_mutate_ind`).
//! - K. Deb, R. B. Agrawal, "Simulated binary crossover for continuous search space",
//!   *Complex Systems* 9, 115–148, 1995; K. Deb, M. Goyal, "A combined genetic adaptive
//!   search (GeneAS) for engineering design", *Comput. Sci. Informatics* 26(4), 30–45, 1996.
//! - L. While, P. Hingston, L. Barone, S. Huband, "A faster algorithm for calculating
//!   hypervolume", *IEEE Trans. Evol. Comput.* 10(1), 29–38, 2006.

use crate::Error;
use crate::problem::{MultiObjectiveProblem, Rejection, SearchSpace};
use crate::runner::Rng;
use crate::runner::name_cheap_constraint;
use rand::{Rng as _, SeedableRng};
use rayon::prelude::*;
use std::cmp::Ordering;
use std::time::{Duration, Instant};

/// Name used in reports and in [`Error::RunFailed`].
const NAME: &str = "NSGA-II";
/// Smallest population.
const MIN_POPULATION: usize = 4;
/// Parents closer than this are not crossed (Deb's `EPS`).
const SBX_EPS: f64 = 1e-14;

/// The NSGA-II settings: population, generations, seed, variation operators and an optional
/// hypervolume reference point. Run it with [`Nsga2::run`] or [`Nsga2::run_with`].
///
/// ```
/// use mca_metaheuristics::functions::{Zdt, ZdtBenchmark};
/// use mca_metaheuristics::Nsga2;
///
/// let zdt1 = ZdtBenchmark::new(Zdt::Zdt1, 10);
/// let report = Nsga2::new(40, 80).seed(3).reference_point(vec![1.1, 1.1]).run(&zdt1)?;
/// assert_eq!(report.evaluations, 40 * 81);
/// assert_eq!(report.history.len(), 81);
/// // Exact front: f₂ = 1 − √f₁, hypervolume 1.1² − 1/3 ≈ 0.877 w.r.t. (1.1, 1.1).
/// let hv = report.history.last().unwrap().hypervolume.unwrap();
/// assert!(hv > 0.84 && hv < 1.21 - 1.0 / 3.0, "{hv}");
/// for p in &report.front {
///     assert!(p.objectives[1] >= 1.0 - p.objectives[0].sqrt() - 1e-12);
/// }
/// # Ok::<(), mca_metaheuristics::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Nsga2 {
    population: usize,
    generations: usize,
    seed: u64,
    crossover_probability: f64,
    crossover_eta: f64,
    mutation_probability: Option<f64>,
    mutation_eta: f64,
    reference_point: Option<Vec<f64>>,
}

impl Nsga2 {
    /// `population` members (at least 4; any parity) evolved for `generations` generations
    /// (at least 1) after the initial population, seed 0, `p_c = 0.9`, `η_c = 20`,
    /// `p_m = 1/n`, `η_m = 20` (Deb et al. 2002), no hypervolume reference point.
    pub fn new(population: usize, generations: usize) -> Self {
        Self {
            population,
            generations,
            seed: 0,
            crossover_probability: 0.9,
            crossover_eta: 20.0,
            mutation_probability: None,
            mutation_eta: 20.0,
            reference_point: None,
        }
    }
    /// The seed of the run's `Xoshiro256PlusPlus`.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Probability `p_c ∈ [0, 1]` that a pair of parents is crossed by SBX (default 0.9).
    pub fn crossover_probability(mut self, p: f64) -> Self {
        self.crossover_probability = p;
        self
    }
    /// SBX distribution index `η_c ≥ 0` (default 20; larger: children closer to the parents).
    pub fn crossover_eta(mut self, eta: f64) -> Self {
        self.crossover_eta = eta;
        self
    }
    /// Per-variable mutation probability `p_m ∈ [0, 1]` (default `1/n`).
    pub fn mutation_probability(mut self, p: f64) -> Self {
        self.mutation_probability = Some(p);
        self
    }
    /// Polynomial-mutation distribution index `η_m ≥ 0` (default 20).
    pub fn mutation_eta(mut self, eta: f64) -> Self {
        self.mutation_eta = eta;
        self
    }
    /// Records the [`hypervolume`] of the front w.r.t. `reference` (one finite coordinate per
    /// objective) after the initial population and every generation.
    pub fn reference_point(mut self, reference: Vec<f64>) -> Self {
        self.reference_point = Some(reference);
        self
    }

    /// Runs NSGA-II on `problem`.
    ///
    /// # Errors
    /// As [`Nsga2::run_with`].
    pub fn run<P: MultiObjectiveProblem + ?Sized>(
        &self,
        problem: &P,
    ) -> Result<ParetoReport, Error> {
        self.run_with(problem, &mut |_: &GenerationInfo<'_>| {})
    }

    /// Runs NSGA-II on `problem`, calling `observer` after the initial population (generation
    /// 0) and after every generation.
    ///
    /// # Errors
    /// Set-up errors: the problem's bounds, integer mask or linear constraints
    /// ([`SearchSpace::new`]'s errors, e.g. [`Error::NonFiniteBound`]);
    /// [`Error::PopulationTooSmall`] (below 4); [`Error::InvalidBudget`] (0 generations);
    /// [`Error::InvalidParameter`] for `num_objectives` 0, a probability outside `[0, 1]`, a
    /// negative or non-finite distribution index, or a reference point of the wrong length or
    /// with a non-finite coordinate. During the run: [`Error::NonFiniteFitness`] (a NaN or
    /// infinite objective), [`Error::InvalidParameter`] named `"violation"` (a rejection with
    /// violation NaN or `≤ 0`), and [`Error::RunFailed`] when the set-up was valid but there is
    /// no front: its cause is [`Error::NoFeasiblePointFound`] (no initial point in the region)
    /// or [`Error::AllRejected`] (every evaluated candidate was rejected).
    pub fn run_with<P: MultiObjectiveProblem + ?Sized>(
        &self,
        problem: &P,
        observer: &mut dyn FrontObserver,
    ) -> Result<ParetoReport, Error> {
        let start = Instant::now();
        let (lower, upper) = problem.bounds();
        let space = SearchSpace::new(
            problem.dimension(),
            lower,
            upper,
            problem.integer_variables(),
            problem.linear_constraints(),
        )?;
        let settings = self.validate(problem.num_objectives(), space.dimension())?;
        let mut run = Run::new(&space, problem, settings, self.seed);
        let run_failed = |cause: Error, run: &Run<'_, P>| Error::RunFailed {
            algorithm: NAME,
            seed: self.seed,
            iterations: run.generation,
            evaluations: run.evaluations,
            cache_hits: 0,
            rejections: run.rejections,
            cause: Box::new(cause),
        };
        match run.initialise() {
            Ok(()) => {}
            Err(e @ Error::NoFeasiblePointFound { .. }) => return Err(run_failed(e, &run)),
            Err(e) => return Err(e),
        }
        let mut history = Vec::with_capacity(self.generations + 1);
        run.record(&mut history, observer);
        for _ in 0..self.generations {
            run.generation += 1;
            run.step()?;
            run.record(&mut history, observer);
        }
        if run.front.is_empty() {
            let cause = Error::AllRejected {
                evaluations: run.evaluations,
                last_reason: run.last_reason.clone(),
            };
            return Err(run_failed(cause, &run));
        }
        let (d, m) = (run.d, run.m);
        let front = run
            .front
            .iter()
            .map(|&i| ParetoPoint {
                x: run.x[i * d..(i + 1) * d].to_vec(),
                objectives: run.f[i * m..(i + 1) * m].to_vec(),
            })
            .collect();
        Ok(ParetoReport {
            algorithm: NAME,
            seed: self.seed,
            front,
            evaluations: run.evaluations,
            rejections: run.rejections,
            generations: run.generation,
            history,
            wall_time: start.elapsed(),
        })
    }

    fn validate(&self, m: usize, d: usize) -> Result<Settings, Error> {
        if self.population < MIN_POPULATION {
            return Err(Error::PopulationTooSmall {
                algorithm: NAME,
                population: self.population,
                minimum: MIN_POPULATION,
            });
        }
        if self.generations == 0 {
            return Err(Error::InvalidBudget {
                what: "NSGA-II needs at least 1 generation",
            });
        }
        if m == 0 {
            return Err(Error::InvalidParameter {
                name: "num_objectives",
                value: 0.0,
                expected: "at least 1 objective",
            });
        }
        let pm = self.mutation_probability.unwrap_or(1.0 / d as f64);
        for (name, p) in [
            ("crossover_probability", self.crossover_probability),
            ("mutation_probability", pm),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(Error::InvalidParameter {
                    name,
                    value: p,
                    expected: "a probability in [0, 1]",
                });
            }
        }
        for (name, eta) in [
            ("crossover_eta", self.crossover_eta),
            ("mutation_eta", self.mutation_eta),
        ] {
            if !(eta.is_finite() && eta >= 0.0) {
                return Err(Error::InvalidParameter {
                    name,
                    value: eta,
                    expected: "a finite distribution index ≥ 0",
                });
            }
        }
        if let Some(r) = &self.reference_point {
            if r.len() != m {
                return Err(Error::InvalidParameter {
                    name: "reference_point",
                    value: r.len() as f64,
                    expected: "one coordinate per objective (the value is the given length)",
                });
            }
            if let Some(&v) = r.iter().find(|v| !v.is_finite()) {
                return Err(Error::InvalidParameter {
                    name: "reference_point",
                    value: v,
                    expected: "finite coordinates",
                });
            }
        }
        Ok(Settings {
            n: self.population,
            m,
            pc: self.crossover_probability,
            eta_c: self.crossover_eta,
            pm,
            eta_m: self.mutation_eta,
            reference: self.reference_point.clone(),
        })
    }
}

/// One member of the returned front.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoPoint {
    /// Decision vector (feasible, integral where required).
    pub x: Vec<f64>,
    /// Its objective vector.
    pub objectives: Vec<f64>,
}

/// What [`Nsga2::run`] returns.
#[derive(Debug, Clone)]
pub struct ParetoReport {
    /// `"NSGA-II"`.
    pub algorithm: &'static str,
    /// The seed used.
    pub seed: u64,
    /// The final non-dominated front: the accepted members of the final population's first
    /// front, each decision vector once, sorted lexicographically by objectives (so by `f₁`
    /// first). Mutually non-dominated; never a rejected candidate.
    pub front: Vec<ParetoPoint>,
    /// Objective calls made (`population · (generations + 1)`).
    pub evaluations: usize,
    /// Rejected objective calls.
    pub rejections: usize,
    /// Generations completed after the initial population.
    pub generations: usize,
    /// One record after the initial population (generation 0) and after every generation.
    pub history: Vec<GenerationRecord>,
    /// Wall-clock time of the run.
    pub wall_time: Duration,
}

/// One entry of [`ParetoReport::history`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenerationRecord {
    /// Generation (0 = the initial population).
    pub generation: usize,
    /// Objective calls so far.
    pub evaluations: usize,
    /// Rejected calls so far.
    pub rejections: usize,
    /// Distinct decision vectors in the current front (accepted members of rank 0).
    pub front_size: usize,
    /// [`hypervolume`] of the current front w.r.t. [`Nsga2::reference_point`] (`None` without
    /// one).
    pub hypervolume: Option<f64>,
}

/// What a [`FrontObserver`] sees after each generation.
#[derive(Debug, Clone, Copy)]
pub struct GenerationInfo<'a> {
    /// Generation, counts and hypervolume.
    pub record: GenerationRecord,
    /// The current front's objective vectors, row-major `front_size × M`, sorted as
    /// [`ParetoReport::front`].
    pub front_objectives: &'a [f64],
}

/// Called after the initial population and after every generation of [`Nsga2::run_with`]
/// (e.g. to drive a progress bar or plot the front as it moves). Closures work.
pub trait FrontObserver {
    /// Receives the state after a generation.
    fn observe(&mut self, info: &GenerationInfo<'_>);
}

impl<F: FnMut(&GenerationInfo<'_>)> FrontObserver for F {
    fn observe(&mut self, info: &GenerationInfo<'_>) {
        self(info)
    }
}

/// Validated settings.
struct Settings {
    n: usize,
    m: usize,
    pc: f64,
    eta_c: f64,
    pm: f64,
    eta_m: f64,
    reference: Option<Vec<f64>>,
}

/// The state of one run. Rows `0..N` hold the parents, rows `N..2N` the children.
struct Run<'a, P: MultiObjectiveProblem + ?Sized> {
    space: &'a SearchSpace,
    problem: &'a P,
    s: Settings,
    d: usize,
    m: usize,
    rng: Rng,
    generation: usize,
    evaluations: usize,
    rejections: usize,
    last_reason: String,
    /// Decision vectors, `2N × d`.
    x: Vec<f64>,
    /// Objectives, `2N × M` (`+∞` for rejected rows).
    f: Vec<f64>,
    /// Constraint violation, `2N` (0: accepted).
    v: Vec<f64>,
    rank: Vec<usize>,
    crowd: Vec<f64>,
    tiebreak: Vec<u64>,
    sorter: Sorter,
    results: Vec<Result<(), Rejection>>,
    chosen: Vec<usize>,
    // Gather buffers for survival (N rows).
    gx: Vec<f64>,
    gf: Vec<f64>,
    gv: Vec<f64>,
    grank: Vec<usize>,
    gcrowd: Vec<f64>,
    // Children scratch.
    c1: Vec<f64>,
    c2: Vec<f64>,
    scratch: Vec<f64>,
    /// The current front (row indices into `0..N`), distinct, sorted.
    front: Vec<usize>,
    front_objectives: Vec<f64>,
}

impl<'a, P: MultiObjectiveProblem + ?Sized> Run<'a, P> {
    fn new(space: &'a SearchSpace, problem: &'a P, s: Settings, seed: u64) -> Self {
        let (n, m, d) = (s.n, s.m, space.dimension());
        Self {
            space,
            problem,
            d,
            m,
            rng: Rng::seed_from_u64(seed),
            generation: 0,
            evaluations: 0,
            rejections: 0,
            last_reason: String::new(),
            x: vec![0.0; 2 * n * d],
            f: vec![0.0; 2 * n * m],
            v: vec![0.0; 2 * n],
            rank: vec![0; 2 * n],
            crowd: vec![0.0; 2 * n],
            tiebreak: vec![0; 2 * n],
            sorter: Sorter::default(),
            results: Vec::with_capacity(n),
            chosen: Vec::with_capacity(n),
            gx: vec![0.0; n * d],
            gf: vec![0.0; n * m],
            gv: vec![0.0; n],
            grank: vec![0; n],
            gcrowd: vec![0.0; n],
            c1: vec![0.0; d],
            c2: vec![0.0; d],
            scratch: vec![0.0; d],
            front: Vec::with_capacity(n),
            front_objectives: Vec::with_capacity(n * m),
            s,
        }
    }

    fn initialise(&mut self) -> Result<(), Error> {
        let (n, d) = (self.s.n, self.d);
        let problem = self.problem;
        self.space
            .sample_population_with(&mut self.rng, &mut self.x[..n * d], &|y: &[f64]| {
                problem.cheap_feasible(y)
            })
            .map_err(|e| name_cheap_constraint(e, || problem.describe_cheap_constraints()))?;
        self.evaluate_rows(0, n)?;
        // Rank and crowding of P₀ for the first tournament.
        self.sorter
            .sort(&self.f[..n * self.m], &self.v[..n], self.m);
        for k in 0..self.sorter.front_count() {
            let front = self.sorter.front(k);
            for &i in front {
                self.rank[i] = k;
            }
            assign_crowding(
                &self.f,
                &self.v,
                self.m,
                front,
                &mut self.crowd,
                &mut self.chosen,
            );
        }
        self.update_front();
        Ok(())
    }

    /// Evaluates rows `from..to` in one parallel batch (order kept), then checks the results
    /// on the driver thread.
    fn evaluate_rows(&mut self, from: usize, to: usize) -> Result<(), Error> {
        let (d, m) = (self.d, self.m);
        let problem = self.problem;
        let xs = &self.x[from * d..to * d];
        let fs = &mut self.f[from * m..to * m];
        xs.par_chunks(d)
            .zip(fs.par_chunks_mut(m))
            .map(|(x, f)| problem.evaluate(x, f))
            .collect_into_vec(&mut self.results);
        self.evaluations += to - from;
        for (k, result) in self.results.iter().enumerate() {
            let i = from + k;
            match result {
                Ok(()) => {
                    let row = &self.f[i * m..(i + 1) * m];
                    if let Some(&value) = row.iter().find(|v| !v.is_finite()) {
                        return Err(Error::NonFiniteFitness {
                            value,
                            point: self.x[i * d..(i + 1) * d].to_vec(),
                        });
                    }
                    self.v[i] = 0.0;
                }
                Err(rejection) => {
                    if rejection.violation.is_nan() || rejection.violation <= 0.0 {
                        return Err(Error::InvalidParameter {
                            name: "violation",
                            value: rejection.violation,
                            expected: "a rejection's violation must be > 0 (+∞: unknown degree)",
                        });
                    }
                    self.rejections += 1;
                    self.last_reason.clone_from(&rejection.reason);
                    self.v[i] = rejection.violation;
                    self.f[i * m..(i + 1) * m].fill(f64::INFINITY);
                }
            }
        }
        Ok(())
    }

    /// Binary tournament with the crowded-comparison operator over the parents `0..N`.
    fn tournament(&mut self) -> usize {
        let n = self.s.n;
        let a = self.rng.random_range(0..n);
        let mut b = self.rng.random_range(0..n - 1);
        if b >= a {
            b += 1;
        }
        match self.rank[a].cmp(&self.rank[b]) {
            Ordering::Less => a,
            Ordering::Greater => b,
            Ordering::Equal => {
                if self.crowd[a] > self.crowd[b] {
                    a
                } else if self.crowd[b] > self.crowd[a] {
                    b
                } else if self.rng.random::<bool>() {
                    a
                } else {
                    b
                }
            }
        }
    }

    /// One generation: offspring, evaluation, survival.
    fn step(&mut self) -> Result<(), Error> {
        let (n, d) = (self.s.n, self.d);
        let mut row = n;
        while row < 2 * n {
            let p1 = self.tournament();
            let p2 = self.tournament();
            self.make_children(p1, p2);
            self.x[row * d..(row + 1) * d].copy_from_slice(&self.c1);
            row += 1;
            if row < 2 * n {
                self.x[row * d..(row + 1) * d].copy_from_slice(&self.c2);
                row += 1;
            }
        }
        self.evaluate_rows(n, 2 * n)?;
        self.survive();
        self.update_front();
        Ok(())
    }

    /// SBX + polynomial mutation + rounding + repair of the parents `p1`, `p2` into `c1`, `c2`.
    fn make_children(&mut self, p1: usize, p2: usize) {
        let d = self.d;
        let (lo, up) = (self.space.lower(), self.space.upper());
        let (x1, x2) = (&self.x[p1 * d..(p1 + 1) * d], &self.x[p2 * d..(p2 + 1) * d]);
        self.c1.copy_from_slice(x1);
        self.c2.copy_from_slice(x2);
        let rng = &mut self.rng;
        if rng.random::<f64>() < self.s.pc {
            let e1 = self.s.eta_c + 1.0;
            for i in 0..d {
                if rng.random::<f64>() >= 0.5 || (x1[i] - x2[i]).abs() <= SBX_EPS {
                    continue;
                }
                let (y1, y2) = if x1[i] < x2[i] {
                    (x1[i], x2[i])
                } else {
                    (x2[i], x1[i])
                };
                let (l, u) = (lo[i], up[i]);
                let r: f64 = rng.random();
                let spread = |beta: f64| {
                    let alpha = 2.0 - beta.powf(-e1);
                    if r <= 1.0 / alpha {
                        (r * alpha).powf(1.0 / e1)
                    } else {
                        (1.0 / (2.0 - r * alpha)).powf(1.0 / e1)
                    }
                };
                let bq1 = spread(1.0 + 2.0 * (y1 - l) / (y2 - y1));
                let bq2 = spread(1.0 + 2.0 * (u - y2) / (y2 - y1));
                let lower_child = (0.5 * ((y1 + y2) - bq1 * (y2 - y1))).clamp(l, u);
                let upper_child = (0.5 * ((y1 + y2) + bq2 * (y2 - y1))).clamp(l, u);
                if rng.random::<f64>() < 0.5 {
                    self.c1[i] = upper_child;
                    self.c2[i] = lower_child;
                } else {
                    self.c1[i] = lower_child;
                    self.c2[i] = upper_child;
                }
            }
        }
        for child in [&mut self.c1, &mut self.c2] {
            polynomial_mutation(child, lo, up, self.s.pm, self.s.eta_m, rng);
            self.space.round_integers(child);
        }
        let problem = self.problem;
        let cheap = |y: &[f64]| problem.cheap_feasible(y);
        self.space
            .repair_with(&mut self.c1, x1, &mut self.scratch, &cheap);
        self.space
            .repair_with(&mut self.c2, x2, &mut self.scratch, &cheap);
    }

    /// Elitist survival of `N` out of the `2N` rows into rows `0..N`, with ranks and crowding.
    fn survive(&mut self) {
        let (n, d, m) = (self.s.n, self.d, self.m);
        self.sorter.sort(&self.f, &self.v, m);
        self.chosen.clear();
        for k in 0..self.sorter.front_count() {
            let front = self.sorter.front(k);
            for &i in front {
                self.rank[i] = k;
            }
            // `front` (the reported front) is rebuilt after survival: free as index scratch.
            assign_crowding(&self.f, &self.v, m, front, &mut self.crowd, &mut self.front);
            if self.chosen.len() + front.len() <= n {
                self.chosen.extend_from_slice(front);
                if self.chosen.len() == n {
                    break;
                }
            } else {
                // The front that does not fit: largest crowding first, ties at random.
                let start = self.chosen.len();
                self.chosen.extend_from_slice(front);
                for &i in &self.chosen[start..] {
                    self.tiebreak[i] = self.rng.random();
                }
                let (crowd, tiebreak) = (&self.crowd, &self.tiebreak);
                self.chosen[start..].sort_unstable_by(|&a, &b| {
                    crowd[b]
                        .total_cmp(&crowd[a])
                        .then(tiebreak[a].cmp(&tiebreak[b]))
                        .then(a.cmp(&b))
                });
                self.chosen.truncate(n);
                break;
            }
        }
        for (r, &i) in self.chosen.iter().enumerate() {
            self.gx[r * d..(r + 1) * d].copy_from_slice(&self.x[i * d..(i + 1) * d]);
            self.gf[r * m..(r + 1) * m].copy_from_slice(&self.f[i * m..(i + 1) * m]);
            self.gv[r] = self.v[i];
            self.grank[r] = self.rank[i];
            self.gcrowd[r] = self.crowd[i];
        }
        self.x[..n * d].copy_from_slice(&self.gx);
        self.f[..n * m].copy_from_slice(&self.gf);
        self.v[..n].copy_from_slice(&self.gv);
        self.rank[..n].copy_from_slice(&self.grank);
        self.crowd[..n].copy_from_slice(&self.gcrowd);
    }

    /// The accepted rank-0 parents, each decision vector once, sorted by objectives.
    fn update_front(&mut self) {
        let (n, d, m) = (self.s.n, self.d, self.m);
        self.front.clear();
        self.front
            .extend((0..n).filter(|&i| self.rank[i] == 0 && self.v[i] == 0.0));
        let (x, f) = (&self.x, &self.f);
        self.front.sort_unstable_by(|&a, &b| {
            lexicographic(&f[a * m..(a + 1) * m], &f[b * m..(b + 1) * m])
                .then_with(|| lexicographic(&x[a * d..(a + 1) * d], &x[b * d..(b + 1) * d]))
                .then(a.cmp(&b))
        });
        self.front.dedup_by(|a, b| {
            x[*a * d..(*a + 1) * d]
                .iter()
                .zip(&x[*b * d..(*b + 1) * d])
                .all(|(p, q)| p.to_bits() == q.to_bits())
        });
        self.front_objectives.clear();
        for &i in &self.front {
            self.front_objectives
                .extend_from_slice(&f[i * m..(i + 1) * m]);
        }
    }

    fn record(&mut self, history: &mut Vec<GenerationRecord>, observer: &mut dyn FrontObserver) {
        let hypervolume = self.s.reference.as_deref().map(|r| {
            if self.m == 2 {
                // The front is sorted by f₁ and mutually non-dominated: one sweep.
                hypervolume_2d_sorted(&self.front_objectives, r)
            } else {
                hypervolume_unchecked(&self.front_objectives, self.m, r)
            }
        });
        let record = GenerationRecord {
            generation: self.generation,
            evaluations: self.evaluations,
            rejections: self.rejections,
            front_size: self.front.len(),
            hypervolume,
        };
        history.push(record);
        observer.observe(&GenerationInfo {
            record,
            front_objectives: &self.front_objectives,
        });
    }
}

/// Polynomial mutation (Deb's bounded form) of every variable with probability `pm`.
fn polynomial_mutation(x: &mut [f64], lo: &[f64], up: &[f64], pm: f64, eta: f64, rng: &mut Rng) {
    let e1 = eta + 1.0;
    for i in 0..x.len() {
        if rng.random::<f64>() >= pm {
            continue;
        }
        let (l, u) = (lo[i], up[i]);
        if u <= l {
            continue;
        }
        let y = x[i];
        let (d1, d2) = ((y - l) / (u - l), (u - y) / (u - l));
        let r: f64 = rng.random();
        let dq = if r <= 0.5 {
            let val = 2.0 * r + (1.0 - 2.0 * r) * (1.0 - d1).powf(e1);
            val.powf(1.0 / e1) - 1.0
        } else {
            let val = 2.0 * (1.0 - r) + 2.0 * (r - 0.5) * (1.0 - d2).powf(e1);
            1.0 - val.powf(1.0 / e1)
        };
        x[i] = (y + dq * (u - l)).clamp(l, u);
    }
}

/// Lexicographic order with `total_cmp`.
fn lexicographic(a: &[f64], b: &[f64]) -> Ordering {
    for (p, q) in a.iter().zip(b) {
        match p.total_cmp(q) {
            Ordering::Equal => {}
            other => return other,
        }
    }
    Ordering::Equal
}

/// Outcome of comparing two candidates under constrained domination.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dom {
    First,
    Second,
    Neither,
}

/// Constrained domination (Deb's rule) of `(fa, va)` and `(fb, vb)`; `v = 0`: accepted.
fn compare(fa: &[f64], va: f64, fb: &[f64], vb: f64) -> Dom {
    match (va == 0.0, vb == 0.0) {
        (true, false) => Dom::First,
        (false, true) => Dom::Second,
        (false, false) => {
            if va < vb {
                Dom::First
            } else if vb < va {
                Dom::Second
            } else {
                Dom::Neither
            }
        }
        (true, true) => {
            let (mut a_better, mut b_better) = (false, false);
            for (p, q) in fa.iter().zip(fb) {
                if p < q {
                    a_better = true;
                } else if q < p {
                    b_better = true;
                }
                if a_better && b_better {
                    return Dom::Neither;
                }
            }
            match (a_better, b_better) {
                (true, false) => Dom::First,
                (false, true) => Dom::Second,
                _ => Dom::Neither,
            }
        }
    }
}

/// Deb's fast non-dominated sort, reusing its buffers between calls.
#[derive(Debug, Default, Clone)]
struct Sorter {
    /// `S_p`: the members `p` dominates.
    dominated: Vec<Vec<usize>>,
    /// `n_p`: how many members dominate `p` (counted down while peeling).
    count: Vec<usize>,
    /// All members, front by front (each front in increasing index).
    order: Vec<usize>,
    /// `order[starts[k]..starts[k + 1]]` is front `k`.
    starts: Vec<usize>,
}

impl Sorter {
    /// Sorts the `n = v.len()` members with objectives `f` (`n × m`) and violations `v`.
    fn sort(&mut self, f: &[f64], v: &[f64], m: usize) {
        let n = v.len();
        if self.dominated.len() < n {
            self.dominated.resize_with(n, Vec::new);
        }
        for s in &mut self.dominated[..n] {
            s.clear();
        }
        self.count.clear();
        self.count.resize(n, 0);
        for p in 0..n {
            let fp = &f[p * m..(p + 1) * m];
            for q in p + 1..n {
                match compare(fp, v[p], &f[q * m..(q + 1) * m], v[q]) {
                    Dom::First => {
                        self.dominated[p].push(q);
                        self.count[q] += 1;
                    }
                    Dom::Second => {
                        self.dominated[q].push(p);
                        self.count[p] += 1;
                    }
                    Dom::Neither => {}
                }
            }
        }
        self.order.clear();
        self.starts.clear();
        self.order.extend((0..n).filter(|&p| self.count[p] == 0));
        let mut start = 0;
        while start < self.order.len() {
            let end = self.order.len();
            self.starts.push(start);
            for k in start..end {
                let p = self.order[k];
                for &q in &self.dominated[p] {
                    self.count[q] -= 1;
                    if self.count[q] == 0 {
                        self.order.push(q);
                    }
                }
            }
            self.order[end..].sort_unstable();
            start = end;
        }
        self.starts.push(self.order.len());
    }

    fn front_count(&self) -> usize {
        self.starts.len() - 1
    }

    fn front(&self, k: usize) -> &[usize] {
        &self.order[self.starts[k]..self.starts[k + 1]]
    }
}

/// Crowding distances of `front` (global row indices) into `crowd[i]`; `scratch` is an index
/// buffer. Rejected members (`v > 0`) get 0.
fn assign_crowding(
    f: &[f64],
    v: &[f64],
    m: usize,
    front: &[usize],
    crowd: &mut [f64],
    scratch: &mut Vec<usize>,
) {
    if front.iter().any(|&i| v[i] != 0.0) {
        // Constrained domination never mixes accepted and rejected members in one front.
        for &i in front {
            crowd[i] = 0.0;
        }
        return;
    }
    if front.len() <= 2 {
        for &i in front {
            crowd[i] = f64::INFINITY;
        }
        return;
    }
    for &i in front {
        crowd[i] = 0.0;
    }
    let last = front.len() - 1;
    for k in 0..m {
        scratch.clear();
        scratch.extend_from_slice(front);
        scratch.sort_unstable_by(|&a, &b| f[a * m + k].total_cmp(&f[b * m + k]).then(a.cmp(&b)));
        let (lo, hi) = (f[scratch[0] * m + k], f[scratch[last] * m + k]);
        crowd[scratch[0]] = f64::INFINITY;
        crowd[scratch[last]] = f64::INFINITY;
        let range = hi - lo;
        if range > 0.0 {
            for j in 1..last {
                let i = scratch[j];
                crowd[i] += (f[scratch[j + 1] * m + k] - f[scratch[j - 1] * m + k]) / range;
            }
        }
    }
}

/// Checks that `objectives` is `n × m` with `m ≥ 1`; returns `n`.
fn rows(objectives: &[f64], num_objectives: usize) -> Result<usize, Error> {
    if num_objectives == 0 {
        return Err(Error::InvalidParameter {
            name: "num_objectives",
            value: 0.0,
            expected: "at least 1 objective",
        });
    }
    if objectives.len() % num_objectives != 0 {
        return Err(Error::InvalidParameter {
            name: "objectives",
            value: objectives.len() as f64,
            expected: "a row-major n × num_objectives array (the value is its length)",
        });
    }
    Ok(objectives.len() / num_objectives)
}

/// Checks that no row `i` with `accepted(i)` holds a NaN.
fn no_nan(
    objectives: &[f64],
    num_objectives: usize,
    accepted: impl Fn(usize) -> bool,
) -> Result<(), Error> {
    for (i, row) in objectives.chunks_exact(num_objectives).enumerate() {
        if accepted(i) && row.iter().any(|v| v.is_nan()) {
            return Err(Error::InvalidParameter {
                name: "objectives",
                value: f64::NAN,
                expected: "no NaN objective value (of an accepted candidate)",
            });
        }
    }
    Ok(())
}

/// Whether `a` Pareto-dominates `b` (minimisation): `aₘ ≤ bₘ` for all `m` and `<` for one.
/// Vectors of different length never dominate each other.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && compare(a, 0.0, b, 0.0) == Dom::First
}

/// Deb's fast non-dominated sort of `n` objective vectors (`objectives`, row-major
/// `n × num_objectives`): the fronts, first (non-dominated) first, each in increasing index.
///
/// # Errors
/// [`Error::InvalidParameter`] if `num_objectives` is 0, the length is not a multiple of it,
/// or a value is NaN.
pub fn non_dominated_fronts(
    objectives: &[f64],
    num_objectives: usize,
) -> Result<Vec<Vec<usize>>, Error> {
    let n = rows(objectives, num_objectives)?;
    constrained_non_dominated_fronts(objectives, &vec![0.0; n], num_objectives)
}

/// [`non_dominated_fronts`] under **constrained domination** (Deb's rule, see the module
/// docs): `violations[i] = 0` for an accepted candidate, `> 0` (`+∞`: unknown) for a rejected
/// one (whose objectives are ignored).
///
/// # Errors
/// As [`non_dominated_fronts`] (NaN is allowed in the objectives of rejected rows), and
/// [`Error::InvalidParameter`] if `violations` does not have one entry per row or holds NaN
/// or a negative value.
pub fn constrained_non_dominated_fronts(
    objectives: &[f64],
    violations: &[f64],
    num_objectives: usize,
) -> Result<Vec<Vec<usize>>, Error> {
    let n = rows(objectives, num_objectives)?;
    if violations.len() != n {
        return Err(Error::InvalidParameter {
            name: "violations",
            value: violations.len() as f64,
            expected: "one entry per objective vector (the value is its length)",
        });
    }
    if let Some(&v) = violations.iter().find(|v| v.is_nan() || **v < 0.0) {
        return Err(Error::InvalidParameter {
            name: "violations",
            value: v,
            expected: "0 (accepted) or > 0 (rejected)",
        });
    }
    no_nan(objectives, num_objectives, |i| violations[i] == 0.0)?;
    let mut sorter = Sorter::default();
    sorter.sort(objectives, violations, num_objectives);
    Ok((0..sorter.front_count())
        .map(|k| sorter.front(k).to_vec())
        .collect())
}

/// Crowding distances (Deb et al. 2002, section III.B) of the members `front` (row indices
/// into `objectives`, row-major `n × num_objectives`), in the order of `front`: the extreme
/// members of every objective get `+∞`.
///
/// # Errors
/// As [`non_dominated_fronts`], and [`Error::InvalidParameter`] for an index out of range.
pub fn crowding_distance(
    objectives: &[f64],
    num_objectives: usize,
    front: &[usize],
) -> Result<Vec<f64>, Error> {
    let n = rows(objectives, num_objectives)?;
    no_nan(objectives, num_objectives, |_| true)?;
    if let Some(&i) = front.iter().find(|&&i| i >= n) {
        return Err(Error::InvalidParameter {
            name: "front",
            value: i as f64,
            expected: "row indices below the number of objective vectors",
        });
    }
    let v = vec![0.0; n];
    let mut crowd = vec![0.0; n];
    assign_crowding(
        objectives,
        &v,
        num_objectives,
        front,
        &mut crowd,
        &mut Vec::new(),
    );
    Ok(front.iter().map(|&i| crowd[i]).collect())
}

/// The **hypervolume** of the points (row-major `n × M`) w.r.t. `reference` (length `M`):
/// the measure of the union of the boxes `[a, reference]` (see the module docs). Points not
/// strictly below the reference in every objective add nothing; dominated points and
/// duplicates are allowed.
///
/// # Errors
/// As [`non_dominated_fronts`], and [`Error::InvalidParameter`] for a reference of the wrong
/// length or with a non-finite coordinate.
pub fn hypervolume(points: &[f64], num_objectives: usize, reference: &[f64]) -> Result<f64, Error> {
    rows(points, num_objectives)?;
    no_nan(points, num_objectives, |_| true)?;
    if reference.len() != num_objectives {
        return Err(Error::InvalidParameter {
            name: "reference",
            value: reference.len() as f64,
            expected: "one coordinate per objective (the value is the given length)",
        });
    }
    if let Some(&v) = reference.iter().find(|v| !v.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "reference",
            value: v,
            expected: "finite coordinates",
        });
    }
    Ok(hypervolume_unchecked(points, num_objectives, reference))
}

/// [`hypervolume`] without the checks: keeps the points strictly below `r`, then slices.
fn hypervolume_unchecked(points: &[f64], m: usize, r: &[f64]) -> f64 {
    let mut kept = Vec::with_capacity(points.len());
    for p in points.chunks_exact(m) {
        if p.iter().zip(r).all(|(a, b)| a < b) {
            kept.extend_from_slice(p);
        }
    }
    slice_volume(&kept, m, r)
}

/// Exact hypervolume of points all strictly below `r`.
fn slice_volume(points: &[f64], m: usize, r: &[f64]) -> f64 {
    let n = points.len() / m;
    if n == 0 {
        return 0.0;
    }
    let mut idx: Vec<usize> = (0..n).collect();
    if m == 1 {
        let best = points.iter().copied().fold(f64::INFINITY, f64::min);
        return r[0] - best;
    }
    if m == 2 {
        idx.sort_unstable_by(|&a, &b| {
            lexicographic(&points[a * 2..a * 2 + 2], &points[b * 2..b * 2 + 2])
        });
        let mut sorted = Vec::with_capacity(2 * n);
        for &i in &idx {
            sorted.extend_from_slice(&points[i * 2..i * 2 + 2]);
        }
        return hypervolume_2d_sorted(&sorted, r);
    }
    // Slice along the last objective: between consecutive values z_k < z_{k+1} the section
    // is the (M−1)-dimensional hypervolume of the points with f_M ≤ z_k.
    let last = m - 1;
    idx.sort_unstable_by(|&a, &b| points[a * m + last].total_cmp(&points[b * m + last]));
    let mut projected = Vec::with_capacity(n * last);
    let mut volume = 0.0;
    for k in 0..n {
        let i = idx[k];
        projected.extend_from_slice(&points[i * m..i * m + last]);
        let z = points[i * m + last];
        let next = if k + 1 < n {
            points[idx[k + 1] * m + last]
        } else {
            r[last]
        };
        if next > z {
            volume += (next - z) * slice_volume(&projected, last, &r[..last]);
        }
    }
    volume
}

/// Two-objective hypervolume of points sorted lexicographically (by `f₁`, then `f₂`); points
/// not strictly below `r` are skipped.
fn hypervolume_2d_sorted(points: &[f64], r: &[f64]) -> f64 {
    let mut previous = r[1];
    let mut volume = 0.0;
    for p in points.chunks_exact(2) {
        if p[0] < r[0] && p[1] < previous {
            volume += (r[0] - p[0]) * (previous - p[1]);
            previous = p[1];
        }
    }
    volume
}
