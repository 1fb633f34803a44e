//! # mca-metaheuristics
//!
//! Generic derivative-free optimisers over bounded, possibly integer variables with optional
//! linear inequality constraints: the **butterfly optimisation algorithm** (BOA) and a
//! **genetic algorithm** (GA) configured like MATLAB's `ga`. The crate knows nothing of MPC;
//! the horizon-tuning fitness of `mca-cueing` plugs in through the [`Problem`] trait
//! (paper section III.B–C, eq. 19–20; the fitness itself is eq. 16–18).
//!
//! ## Data flow
//! [`Problem`] → validated [`SearchSpace`] → [`Runner`] (budget, seed, observers, stall
//! stop, shared [`EvalCache`]) → an [`Algorithm`] ([`Boa`] or [`Ga`]) → [`Evaluator`]
//! (rayon batch evaluation, order kept) → [`RunReport`] (best point and fitness, objective calls,
//! cache hits, rejections, wall time, convergence history of best and mean per iteration).
//!
//! The same [`Runner`] drives NSGA-II on a [`MultiObjectiveProblem`]
//! ([`Runner::multi_objective`], then `run(`[`Nsga2`]`)` → [`ParetoReport`]): one loop, one
//! budget and stop logic (`max_iterations`, `max_evaluations`, [`Stall`]) and one observer
//! family for both. The [`ProblemKind`] ([`SingleObjective`] or [`MultiObjective`]) says what
//! an iteration reports: to an [`Observer`] (`dyn Observer` for [`IterationInfo`],
//! `dyn Observer<MultiObjective>` for [`GenerationInfo`]), to the history
//! ([`HistoryPoint`] / [`GenerationRecord`]) and to the stall rule (the best fitness / the
//! front's hypervolume).
//!
//! ## Determinism
//! All random numbers come from one `Xoshiro256PlusPlus::seed_from_u64(seed)` drawn on the
//! driver thread; the parallel part of an iteration only calls the (pure) objective and collects
//! the values in order. Cache lookups and inserts also happen on the driver thread, and
//! duplicates within one batch are evaluated once. So a run gives bit-identical results with 1 or
//! 2 rayon threads, and a cache (fresh or shared) changes only the evaluation count, never the
//! result. For the same reason `Runner::max_evaluations` counts candidate evaluations
//! (objective calls plus cache hits); each report gives both numbers.
//!
//! ## Rejected candidates and bad values
//! [`Evaluation::Rejected`] ranks as `+∞`: it never becomes the best point (if nothing was
//! accepted the run fails with [`Error::RunFailed`], cause [`Error::AllRejected`]), the GA gives
//! it zero selection expectation,
//! and the BOA keeps it only where the butterfly's retained point was itself rejected. A NaN or
//! infinite [`Evaluation::Fitness`] is a typed error ([`Error::NonFiniteFitness`]), not ranked.
//!
//! ## Integer variables, the memo cache, linear and cheap constraints
//! Trial points are made integral where required (BOA: rounding to nearest; GA: rounding after
//! scattered crossover / adaptive-feasible mutation, Deep's stochastic truncation in MI-LXPM).
//! For all-integer problems an [`EvalCache`] keyed by the integer point avoids re-evaluation;
//! share one `Arc<EvalCache>` across runs on the same problem.
//!
//! The **feasible region** is the box, the integrality, the linear constraints `Ax ≤ b` (e.g.
//! `Nc ≤ Np`, [`LinearConstraint::less_equal`]) and the problem's optional **cheap constraints**
//! [`Problem::cheap_feasible`]: conditions decidable without evaluating the objective (for the
//! horizon tuning, `J_com(Np, Nc) ≤ Max` of eq. 18; default: none). It is kept by **repair**:
//! every operator produces a child from a feasible parent (BOA: the butterfly's current
//! position; GA: the first parent); if the child is infeasible it is pulled back along the
//! segment towards that parent by bisection ([`SearchSpace::repair_with`], through
//! [`Context::repair`]), integer coordinates rounded at every trial, down to the parent itself in
//! the worst case (so this also holds for a non-convex cheap region). The initial population is
//! drawn by **rejection sampling** inside the region ([`SearchSpace::sample_population_with`]):
//! up to 10 000 uniform samples for the first point, then a deterministic scan of at most 2²⁰
//! grid points (every point of a small integer box); up to 1 000 samples for each further point,
//! then a repair towards an earlier one. Hence **every evaluated point satisfies the bounds, the
//! integrality, all linear and all cheap constraints**, and a cheap constraint that holds
//! wherever the samples fall changes nothing (the same draws, the same run). Before a run each
//! linear row is checked against the box: if `min_{x∈box} aᵀx > b` the run fails with
//! [`Error::InfeasibleConstraint`]; if no feasible point is found at all, with
//! [`Error::RunFailed`] (cause [`Error::NoFeasiblePointFound`], naming the cheap constraints
//! and saying whether the scan proved the region empty).
//!
//! ## Failed runs
//! [`Error::RunFailed`] `{ algorithm, seed, iterations, evaluations, cache_hits, rejections,
//! cause }` is the one error of a *valid* run that produced no best point (cause
//! [`Error::AllRejected`] or [`Error::NoFeasiblePointFound`]); a study can record it and go on
//! with its next run. Every other variant is a set-up error that all runs would share, or a
//! broken objective ([`Error::NonFiniteFitness`]).
//!
//! ## NSGA-II: the multi-objective optimiser (Deb et al. 2002)
//! For trade-offs (e.g. specific-force error against pitch-rate error) the crate also has
//! **NSGA-II** ([`Nsga2`]; the maths — constrained domination, fast non-dominated sorting,
//! crowding distance, SBX and polynomial mutation, hypervolume — is written out in the
//! [`nsga2`] module docs). [`MultiObjectiveProblem`] mirrors [`Problem`]: the same box, integer
//! mask, linear and cheap constraints, but `evaluate(x, objectives)` writes `M` objective values
//! or returns a [`Rejection`] (with an optional degree of violation). [`Nsga2::new`]`(population)`
//! (population ≥ 4; defaults `p_c = 0.9`, `η_c = 20`, `p_m = 1/n`, `η_m = 20`;
//! `.reference_point(..)`) is run by [`Runner::multi_objective`]`(&problem)` (`.seed(..)`,
//! `.max_iterations(generations)` and/or `.max_evaluations(..)`, `.stall(..)` on the
//! hypervolume, `.observer(..)` per generation) → [`ParetoReport`]: the final
//! non-dominated front ([`ParetoPoint`]: decision and objective vectors), objective calls,
//! rejections, the stop reason and a per-generation [`GenerationRecord`] (front size,
//! hypervolume). Deb's
//! constrained domination ranks every accepted candidate before every rejected one and rejected
//! ones by violation alone, so **a rejected candidate is never in the front**; children are
//! rounded to nearest (as by the GA's continuous operators) and repaired into the feasible
//! region by the same bisection as in the GA and BOA; the population is one
//! rayon batch per generation, with the same determinism (1 or 2 threads, same front). The ZDT
//! problems are in [`functions`]; measured convergence is in `docs/metaheuristics.md`.
//!
//! ## BOA (Arora & Singh 2019; paper eq. 19–20)
//! `n` butterflies `x_i` with fitness `F_i`, trial points `s_i` (initially `s_i = x_i`),
//! global best `g*`. Each iteration `t = 0..T−1`, for each butterfly:
//! 1. fragrance `f_i = c · |I_i|^a`, where `I_i` is the fitness at the butterfly's **last
//!    trial position** `s_i` (as in the author's code, which calls the objective on `s_i`
//!    again: here that value is stored, so an iteration costs exactly `n` evaluations);
//! 2. with probability `p`, the global move (eq. 19) `s_i = x_i + (r1·r2·g* − x_i)·f_i`,
//!    otherwise the local move (eq. 20) `s_i = x_i + (ε²·x_j − x_k)·f_i` with `j ≠ k` drawn at
//!    random (either may equal `i`); `r1, r2, ε ~ U(0,1)` are **scalars per butterfly**, shared
//!    by all dimensions (the author's `rand*rand*best_pos`);
//! 3. clamp to the bounds (`simplebounds`), round integers, repair constraints, evaluate;
//! 4. greedy replacement: `x_i ← s_i` if `F(s_i) ≤ F_i`; `g* ← s_i` if `F(s_i) ≤ F(g*)`
//!    (accepted points only).
//!
//! After each iteration the sensory modality grows: `c ← c + 0.025/(c·T)`. Parameters:
//! `c0 = 0.01`; `a = 0.1` fixed (author's code) or rising linearly from 0.1 to 0.3 (the
//! paper's `a ∈ [0.1, 0.3]`); `p = 0.8` (author's code) or 0.5 (paper). `T` is the iteration
//! budget (or derived from the evaluation budget). [`BoaSchedule::Sequential`] reproduces the
//! author's loop exactly (each butterfly sees the updates of the previous ones);
//! [`BoaSchedule::Synchronous`] builds the whole iteration from its starting state and
//! evaluates it as one parallel batch.
//!
//! *Negative fitness*: `I^a` of a negative `I` is not real (MATLAB silently goes complex);
//! here the fragrance uses `|I|`, so only the magnitude sets the step. Shift an objective that
//! can be negative to keep the intended "worse butterflies move farther" behaviour (the cueing
//! fitness is a sum of squares plus a positive cost, so `I > 0`). A rejected trial point's
//! fragrance uses the worst accepted fitness in the population (`I = 1` if none).
//!
//! *Pull towards the origin*: `r1·r2·g*` lies between `0` and `g*` (mean `g*/4`), and `ε²x_j` is
//! likewise shrunk, so the moves are biased towards the origin. Functions with the optimum at 0
//! flatter the algorithm (the tiny sphere/Ackley/Griewank values partly come from this); see the
//! `--shift` option of the `metaheuristics_benchmark` example and `docs/metaheuristics.md`.
//!
//! ## GA (MATLAB `ga`; paper Table II)
//! Population `n` (paper 100); each generation:
//! 1. **rank scaling** (`fitscalingrank`): the individual of rank `r` gets expectation
//!    `1/√r`, scaled to sum to the number of parents (rejected: 0);
//! 2. **stochastic uniform selection** (`selectionstochunif`): one random offset, equally
//!    spaced pointers over the cumulative expectation; the parents are shuffled;
//! 3. **elites**: the `ceil(0.05·n)` best individuals pass unchanged (not re-evaluated);
//! 4. `round(0.8·(n − elites))` children by **crossover**, the rest by **mutation**;
//! 5. operators ([`GaOperators`]):
//!    - *continuous* (MATLAB's default for bounded/linearly-constrained problems): **scattered
//!      crossover** (each gene from either parent with probability ½) and **adaptive-feasible
//!      mutation**: a step `Δ·(u − l)∘d` along one random column `d` of a MADS-style random
//!      lower-triangular positive basis (pivot `±round(1/√Δ)`, random integers below it), backed
//!      off towards the parent until feasible; `Δ = 1` at first, `×4` (max 1) after a generation
//!      that improved the best, `÷4` (min `√ε`) otherwise. Like MATLAB's tangent-cone
//!      directions, when a linear constraint is nearly active (slack ≤ `‖a‖·‖step‖`) half of the
//!      steps are projected onto its hyperplane, so the search can slide along `Nc = Np`.
//!    - *mixed integer* **MI-LXPM** (Deep, Singh, Deep & Katiyar 2009), MATLAB's integer `ga`:
//!      **Laplace crossover** `y = x1 + β|x1 − x2|`, `β = a − b ln u` (`u ≤ ½`) or `a + b ln u`,
//!      `a = 0`, `b = 0.15` (real) / `0.35` (integer); **power mutation** `s = s1^p`,
//!      `t = (x − l)/(u − x)`, `x' = x − s(x − l)` if `t < r` else `x + s(u − x)`, `p = 10`
//!      (real) / `4` (integer); **truncation** of integer genes (floor or ceil with probability
//!      ½); children are clamped to the bounds, then repaired. (MATLAB's integer `ga` handles
//!      linear constraints with a penalty and tournament selection; here repair keeps every
//!      point feasible, and selection stays rank + stochastic uniform.)
//!
//! **Stall stop** ([`Stall`], both algorithms; the default): the average relative change
//! `|best_{t−1} − best_t| / max(1, |best_{t−1}|)` over the last 50 iterations ≤ 1e-6 (for
//! NSGA-II the same rule on the front's hypervolume).
//!
//! ## Example
//! ```
//! use mca_metaheuristics::{Boa, Evaluation, Ga, LinearConstraint, Problem, Runner, Stall};
//!
//! /// Two integer "horizons" with `Nc ≤ Np` and a known optimum at (40, 7).
//! struct Horizons;
//! impl Problem for Horizons {
//!     fn dimension(&self) -> usize { 2 }
//!     fn bounds(&self) -> (Vec<f64>, Vec<f64>) { (vec![5.0, 2.0], vec![2000.0, 200.0]) }
//!     fn integer_variables(&self) -> Option<Vec<bool>> { Some(vec![true, true]) }
//!     fn linear_constraints(&self) -> Vec<LinearConstraint> {
//!         vec![LinearConstraint::less_equal(2, 1, 0)] // Nc − Np ≤ 0
//!     }
//!     fn evaluate(&self, x: &[f64]) -> Evaluation {
//!         let (np, nc) = (x[0], x[1]);
//!         if np > 1500.0 {
//!             return Evaluation::Rejected { reason: "too long".into() };
//!         }
//!         Evaluation::Fitness((np - 40.0).powi(2) + 10.0 * (nc - 7.0).powi(2))
//!     }
//! }
//!
//! let cache = std::sync::Arc::new(mca_metaheuristics::EvalCache::new());
//! let ga = Runner::new(&Horizons).max_iterations(60).seed(7).cache(cache.clone())
//!     .stall(Stall::default()).run(Ga::new(40))?;
//! assert_eq!(ga.best_point, vec![40.0, 7.0]);
//! let boa = Runner::new(&Horizons).max_iterations(60).seed(7).cache(cache.clone())
//!     .run(Boa::paper(20))?;
//! assert!(boa.best_fitness <= 100.0);
//! println!("GA: {} calls, {} hits; BOA: {} calls, {} hits", ga.evaluations, ga.cache_hits,
//!          boa.evaluations, boa.cache_hits);
//! # Ok::<(), mca_metaheuristics::Error>(())
//! ```
//!
//! ## Sources
//! - S. Arora, S. Singh, "Butterfly optimization algorithm: a novel approach for global
//!   optimization", *Soft Computing* 23(3), 715–734, 2019, and the author's MATLAB code (BOA.m).
//! - K. Deep, K. P. Singh, M. L. Kansal, C. Mohan, "A real coded genetic algorithm for solving
//!   integer and mixed integer optimization problems", *Appl. Math. Comput.* 212, 505–518, 2009.
//! - MathWorks, *Global Optimization Toolbox* documentation of `ga` (`fitscalingrank`,
//!   `selectionstochunif`, `crossoverscattered`, `mutationadaptfeasible`, mixed-integer `ga`).

mod boa;
mod cache;
mod error;
pub mod functions;
mod ga;
pub mod nsga2;
mod problem;
mod runner;

pub use boa::{Boa, BoaSchedule, PowerExponent};
pub use cache::EvalCache;
pub use error::Error;
pub use ga::{Ga, GaOperators};
pub use nsga2::{
    GenerationInfo, GenerationRecord, Nsga2, ParetoPoint, ParetoReport,
    constrained_non_dominated_fronts, crowding_distance, dominates, hypervolume,
    non_dominated_fronts,
};
pub use problem::{
    Evaluation, LinearConstraint, MultiObjectiveProblem, Problem, Rejection, SearchSpace,
};
pub use runner::{
    Algorithm, Context, ConvergenceRecorder, Evaluator, HistoryPoint, IterationInfo,
    MultiObjective, Observer, ProblemKind, Rng, RunReport, Runner, SingleObjective, Stall,
    StopReason,
};
