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

mod hypervolume;
mod run;
mod sort;

pub use hypervolume::hypervolume;
use run::{Run, Settings};
use sort::*;
pub use sort::{
    constrained_non_dominated_fronts, crowding_distance, dominates, non_dominated_fronts,
};

use crate::Error;
use crate::problem::{MultiObjectiveProblem, Rejection, SearchSpace};
use crate::runner::{Counts, Drive, MultiObjective, Rng, Runner, StopReason};
use crate::runner::{check_population, name_cheap_constraint};
use rand::{RngExt as _, SeedableRng};
use rayon::prelude::*;
use std::cmp::Ordering;
use std::time::{Duration, Instant};

/// Name used in reports and in [`Error::RunFailed`].
const NAME: &str = "NSGA-II";
/// Smallest population.
const MIN_POPULATION: usize = 4;
/// Parents closer than this are not crossed (Deb's `EPS`).
const SBX_EPS: f64 = 1e-14;

/// The NSGA-II settings: population, variation operators and an optional hypervolume
/// reference point. Run it with a multi-objective [`Runner`] ([`Runner::multi_objective`]),
/// which gives the seed, the budget (generations and/or evaluations), the observers and the
/// stall rule, as for the BOA and the GA.
///
/// ```
/// use mca_metaheuristics::functions::{Zdt, ZdtBenchmark};
/// use mca_metaheuristics::{Nsga2, Runner};
///
/// let zdt1 = ZdtBenchmark::new(Zdt::Zdt1, 10);
/// let report = Runner::multi_objective(&zdt1)
///     .max_iterations(80)
///     .seed(3)
///     .run(Nsga2::new(40).reference_point(vec![1.1, 1.1]))?;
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
    crossover_probability: f64,
    crossover_eta: f64,
    mutation_probability: Option<f64>,
    mutation_eta: f64,
    reference_point: Option<Vec<f64>>,
}

impl Nsga2 {
    /// `population` members (at least 4; any parity), `p_c = 0.9`, `η_c = 20`, `p_m = 1/n`,
    /// `η_m = 20` (Deb et al. 2002), no hypervolume reference point.
    pub fn new(population: usize) -> Self {
        Self {
            population,
            crossover_probability: 0.9,
            crossover_eta: 20.0,
            mutation_probability: None,
            mutation_eta: 20.0,
            reference_point: None,
        }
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
    /// objective) after the initial population and every generation (the measure a
    /// [`Stall`](crate::Stall) rule watches).
    pub fn reference_point(mut self, reference: Vec<f64>) -> Self {
        self.reference_point = Some(reference);
        self
    }

    fn validate(&self, m: usize, d: usize) -> Result<Settings, Error> {
        check_population(NAME, self.population, MIN_POPULATION)?;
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

impl<P: MultiObjectiveProblem + ?Sized> Runner<'_, P, MultiObjective> {
    /// Runs NSGA-II on the problem: generation 0 is the initial population; every generation
    /// is reported to the observers ([`GenerationInfo`]) and recorded in
    /// [`ParetoReport::history`] until the runner's budget or stall rule stops the run.
    ///
    /// # Errors
    /// Set-up errors: the problem's bounds, integer mask or linear constraints
    /// ([`SearchSpace::new`]'s errors, e.g. [`Error::NonFiniteBound`]);
    /// [`Error::PopulationTooSmall`] (below 4); [`Error::InvalidBudget`] (no or a zero budget);
    /// [`Error::InvalidParameter`] for `num_objectives` 0, a probability outside `[0, 1]`, a
    /// negative or non-finite distribution index, a reference point of the wrong length or
    /// with a non-finite coordinate, or a `"stall"` rule that is invalid or has no reference
    /// point (no hypervolume to watch). During the run: [`Error::NonFiniteFitness`] (a NaN or
    /// infinite objective), [`Error::InvalidParameter`] named `"violation"` (a rejection with
    /// violation NaN or `≤ 0`), and [`Error::RunFailed`] when the set-up was valid but there is
    /// no front: its cause is [`Error::NoFeasiblePointFound`] (no initial point in the region)
    /// or [`Error::AllRejected`] (every evaluated candidate was rejected).
    pub fn run(mut self, algorithm: Nsga2) -> Result<ParetoReport, Error> {
        let start = Instant::now();
        let problem = self.problem;
        let (lower, upper) = problem.bounds();
        let space = SearchSpace::new(
            problem.dimension(),
            lower,
            upper,
            problem.integer_variables(),
            problem.linear_constraints(),
        )?;
        let settings = algorithm.validate(problem.num_objectives(), space.dimension())?;
        let planned_iterations = self.planned_iterations(settings.n, &space)?;
        if let (Some(s), None) = (self.stall, &settings.reference) {
            return Err(Error::InvalidParameter {
                name: "stall",
                value: s.tolerance,
                expected: "NSGA-II's stall rule watches the hypervolume: set Nsga2::reference_point",
            });
        }
        let mut run = Run::new(&space, problem, settings, self.seed);
        let (stop_reason, history) = self.drive(NAME, planned_iterations, &mut run)?;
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
            stop_reason,
            history,
            wall_time: start.elapsed(),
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

/// What a multi-objective [`Runner`] returns ([`Runner::run`] with an [`Nsga2`]).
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
    /// Why the run stopped.
    pub stop_reason: StopReason,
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

/// What an NSGA-II generation reports: what an [`Observer`](crate::Observer)`<`[`MultiObjective`]`>` sees
/// after the initial population and after every generation (e.g. to drive a progress bar or
/// plot the front as it moves).
#[derive(Debug, Clone, Copy)]
pub struct GenerationInfo<'a> {
    /// Generation, counts and hypervolume.
    pub record: GenerationRecord,
    /// The current front's objective vectors, row-major `front_size × M`, sorted as
    /// [`ParetoReport::front`].
    pub front_objectives: &'a [f64],
}
