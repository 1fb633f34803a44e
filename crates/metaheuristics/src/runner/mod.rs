//! The [`Runner`] (in the style of argmin's `Executor`): one loop, budget and stop logic for
//! single-objective algorithms ([`Algorithm`]) and NSGA-II, the observers of both problem kinds
//! ([`ProblemKind`]), the [`Evaluator`] that does the parallel, cached population evaluation of
//! a single-objective run, and the run report.

mod evaluator;
mod observe;

pub use evaluator::Evaluator;
pub use observe::{
    ConvergenceRecorder, HistoryPoint, IterationInfo, MultiObjective, Observer, ProblemKind,
    SingleObjective,
};

use crate::Error;
use crate::cache::EvalCache;
use crate::problem::{Problem, SearchSpace};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The random number generator every algorithm uses (portable, seeded with
/// `Xoshiro256PlusPlus::seed_from_u64(seed)`).
pub type Rng = Xoshiro256PlusPlus;

/// A single-objective population-based optimiser ([`Boa`](crate::Boa), [`Ga`](crate::Ga))
/// driven by the [`Runner`].
///
/// All randomness must be drawn from [`Context::rng`] on the calling (driver) thread; objective
/// values come only from [`Evaluator::evaluate_batch`]. That makes a run a pure function of the
/// seed, whatever the number of rayon threads.
pub trait Algorithm {
    /// Short name used in reports.
    fn name(&self) -> &'static str;
    /// Population size (points evaluated per iteration, at most).
    fn population_size(&self) -> usize;
    /// Checks parameters, creates and evaluates the initial population.
    ///
    /// # Errors
    /// Invalid parameters, infeasible constraints, non-finite fitness.
    fn initialise(&mut self, ctx: &mut Context<'_>) -> Result<(), Error>;
    /// One iteration (generation).
    ///
    /// # Errors
    /// Non-finite fitness.
    fn iterate(&mut self, ctx: &mut Context<'_>) -> Result<(), Error>;
    /// Mean fitness of the current population over its non-rejected members (`+∞` if none).
    fn mean_fitness(&self) -> f64;
}

/// What an algorithm sees during a run.
///
/// An algorithm draws and repairs its candidates through [`Context::sample_population`] and
/// [`Context::repair`], which keep them inside the whole feasible region (bounds, integrality,
/// linear constraints and the problem's cheap constraints, [`Problem::cheap_feasible`]).
pub struct Context<'a> {
    /// The validated search space.
    pub space: &'a SearchSpace,
    /// The problem (for its cheap constraints; evaluate through [`Context::evaluator`]).
    pub problem: &'a dyn Problem,
    /// Evaluates points (parallel, cached, counted).
    pub evaluator: Evaluator<'a>,
    /// The run's random number generator.
    pub rng: Rng,
    /// Iterations completed so far (0 during initialisation).
    pub iteration: usize,
    /// The number of iterations the run is planned for (`T` in the BOA's updates): the
    /// iteration budget, or `⌈(max_evaluations − pop)/pop⌉` if only evaluations are limited.
    pub planned_iterations: usize,
}

impl Context<'_> {
    /// Whether `x` is in the feasible region: [`SearchSpace::is_feasible`] and
    /// [`Problem::cheap_feasible`].
    pub fn is_feasible(&self, x: &[f64]) -> bool {
        self.space.is_feasible(x) && self.problem.cheap_feasible(x)
    }

    /// [`SearchSpace::repair_with`] with the problem's cheap constraints: makes `x` feasible by
    /// bisection towards the feasible `anchor` (unchanged if already feasible).
    pub fn repair(&self, x: &mut [f64], anchor: &[f64], scratch: &mut [f64]) {
        let problem = self.problem;
        self.space
            .repair_with(x, anchor, scratch, &|y: &[f64]| problem.cheap_feasible(y));
    }

    /// Fills `population` (`n × d`, row-major) with points of the feasible region drawn from
    /// [`Context::rng`] ([`SearchSpace::sample_population_with`] with the problem's cheap
    /// constraints).
    ///
    /// # Errors
    /// [`Error::NoFeasiblePointFound`] (naming the cheap constraints) if no feasible point was
    /// found; the runner wraps it in [`Error::RunFailed`].
    pub fn sample_population(&mut self, population: &mut [f64]) -> Result<(), Error> {
        let problem = self.problem;
        self.space
            .sample_population_with(&mut self.rng, population, &|y: &[f64]| {
                problem.cheap_feasible(y)
            })
            .map_err(|e| name_cheap_constraint(e, || problem.describe_cheap_constraints()))
    }
}

/// Stall stopping (MATLAB `ga`'s `MaxStallGenerations` / `FunctionTolerance`): stop when the
/// average relative change of the watched measure `b` — the best fitness of a single-objective
/// run, the front's hypervolume in NSGA-II ([`ProblemKind::progress`]) — over the last
/// `generations` iterations, `mean_t |b_{t−1} − b_t| / max(1, |b_{t−1}|)`, is at most
/// `tolerance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stall {
    /// Window length (MATLAB default 50).
    pub generations: usize,
    /// Function tolerance (MATLAB default 1e-6).
    pub tolerance: f64,
}

impl Default for Stall {
    fn default() -> Self {
        Self {
            generations: 50,
            tolerance: 1e-6,
        }
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StopReason {
    /// The iteration budget was used up.
    MaxIterations,
    /// The candidate-evaluation budget (calls + cache hits) was used up (may be exceeded by
    /// less than one population).
    MaxEvaluations,
    /// The watched measure stalled (see [`Stall`]).
    Stalled,
}

/// The result of one single-objective run.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Algorithm name.
    pub algorithm: &'static str,
    /// The seed used.
    pub seed: u64,
    /// Best accepted point.
    pub best_point: Vec<f64>,
    /// Its fitness.
    pub best_fitness: f64,
    /// Objective calls actually made in this run (cache hits excluded).
    pub evaluations: usize,
    /// Cache hits in this run.
    pub cache_hits: usize,
    /// Rejected objective calls in this run.
    pub rejections: usize,
    /// Iterations completed (after the initial population).
    pub iterations: usize,
    /// Why the run stopped.
    pub stop_reason: StopReason,
    /// Wall-clock time of the run.
    pub wall_time: Duration,
    /// Best and mean fitness after the initial population and after every iteration.
    pub history: Vec<HistoryPoint>,
}

/// Runs an optimiser on a problem with a budget, a seed, observers, optional stall stopping
/// and (single-objective) an optional shared memo cache: one loop, one budget and stop logic
/// for both [problem kinds](ProblemKind).
///
/// * single-objective ([`SingleObjective`], the default `K`): [`Runner::new`]`(&problem)` for a
///   [`Problem`], then [`Runner::run`]`(algorithm)` with an [`Algorithm`] ([`Boa`](crate::Boa),
///   [`Ga`](crate::Ga)) → [`RunReport`];
/// * multi-objective ([`MultiObjective`]): [`Runner::multi_objective`]`(&problem)` for a
///   [`MultiObjectiveProblem`](crate::MultiObjectiveProblem), then `run(`[`Nsga2`](crate::Nsga2)`)`
///   → [`ParetoReport`](crate::ParetoReport).
///
/// The loop: initialise (the initial population is iteration 0) and report it to the
/// observers; then, until the iteration budget, the candidate-evaluation budget or the stall
/// rule stops it, one iteration and its report.
///
/// ```
/// use mca_metaheuristics::functions::{Benchmark, TestFunction};
/// use mca_metaheuristics::{Boa, Runner};
/// let problem = Benchmark::new(TestFunction::Sphere, 5);
/// let report = Runner::new(&problem).max_iterations(100).seed(1).run(Boa::default()).unwrap();
/// assert!(report.best_fitness < 1e-3);
/// assert_eq!(report.history.len(), 101);
/// ```
pub struct Runner<'a, P: ?Sized, K: ProblemKind = SingleObjective> {
    pub(crate) problem: &'a P,
    max_iterations: Option<usize>,
    max_evaluations: Option<usize>,
    pub(crate) seed: u64,
    observers: Vec<&'a mut dyn Observer<K>>,
    cache: Option<Arc<EvalCache>>,
    pub(crate) stall: Option<Stall>,
}

impl<'a, P: Problem> Runner<'a, P> {
    /// A runner for the single-objective `problem` (seed 0, no budget yet, no observers, no
    /// cache, no stall stop).
    pub fn new(problem: &'a P) -> Self {
        Self::for_problem(problem)
    }
}

impl<'a, P: crate::MultiObjectiveProblem + ?Sized> Runner<'a, P, MultiObjective> {
    /// A runner for the multi-objective `problem` (seed 0, no budget yet, no observers, no
    /// stall stop), to run [`Nsga2`](crate::Nsga2).
    pub fn multi_objective(problem: &'a P) -> Self {
        Self::for_problem(problem)
    }
}

impl<'a, P: ?Sized, K: ProblemKind> Runner<'a, P, K> {
    fn for_problem(problem: &'a P) -> Self {
        Self {
            problem,
            max_iterations: None,
            max_evaluations: None,
            seed: 0,
            observers: Vec::new(),
            cache: None,
            stall: None,
        }
    }
    /// Maximum number of iterations (generations) after the initial population.
    pub fn max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = Some(n);
        self
    }
    /// Maximum number of candidate evaluations: objective calls **plus cache hits**, so that a
    /// (shared) cache saves time but never changes the course of a run. Checked after each
    /// iteration, so a run may exceed it by less than one population.
    pub fn max_evaluations(mut self, n: usize) -> Self {
        self.max_evaluations = Some(n);
        self
    }
    /// The seed of the run's `Xoshiro256PlusPlus`.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Adds an observer.
    pub fn observer(mut self, observer: &'a mut dyn Observer<K>) -> Self {
        self.observers.push(observer);
        self
    }
    /// Stops when the watched measure stalls (best fitness; NSGA-II: hypervolume).
    pub fn stall(mut self, stall: Stall) -> Self {
        self.stall = Some(stall);
        self
    }

    /// The iterations the budget plans for a population of `pop` (for the observers), after
    /// checking the budget, the stall rule and that a cache goes with an integer `space`.
    pub(crate) fn planned_iterations(
        &self,
        pop: usize,
        space: &SearchSpace,
    ) -> Result<usize, Error> {
        let planned = match (self.max_iterations, self.max_evaluations) {
            (None, None) => {
                return Err(Error::InvalidBudget {
                    what: "give max_iterations and/or max_evaluations",
                });
            }
            (Some(0), _) | (_, Some(0)) => {
                return Err(Error::InvalidBudget {
                    what: "a zero budget",
                });
            }
            (Some(t), _) => t,
            (None, Some(e)) => e.saturating_sub(pop).div_ceil(pop).max(1),
        };
        if let Some(s) = self.stall {
            if s.generations == 0 || s.tolerance.is_nan() || s.tolerance < 0.0 {
                return Err(Error::InvalidParameter {
                    name: "stall",
                    value: s.tolerance,
                    expected: "generations ≥ 1 and tolerance ≥ 0",
                });
            }
        }
        if self.cache.is_some() {
            if let Some(index) = space.integer_mask().iter().position(|&b| !b) {
                return Err(Error::CacheNeedsIntegerProblem { index });
            }
        }
        Ok(planned)
    }

    /// The one run loop: initialises `run` (iteration 0), then iterates until the iteration
    /// budget, the candidate-evaluation budget or the stall rule stops it; every state is
    /// recorded in the history and shown to the observers.
    ///
    /// # Errors
    /// `run`'s errors; [`Error::RunFailed`] (named `algorithm`, with the seed and the counts)
    /// wrapping [`Error::NoFeasiblePointFound`] from the initialisation or `run`'s
    /// [`Drive::no_result`].
    pub(crate) fn drive<D: Drive<K>>(
        &mut self,
        algorithm: &'static str,
        planned_iterations: usize,
        run: &mut D,
    ) -> Result<(StopReason, Vec<K::Record>), Error> {
        let seed = self.seed;
        let run_failed = |cause: Error, c: Counts| Error::RunFailed {
            algorithm,
            seed,
            iterations: c.iteration,
            evaluations: c.evaluations,
            cache_hits: c.cache_hits,
            rejections: c.rejections,
            cause: Box::new(cause),
        };
        match run.initialise() {
            Ok(()) => {}
            Err(e @ Error::NoFeasiblePointFound { .. }) => return Err(run_failed(e, run.counts())),
            Err(e) => return Err(e),
        }
        let mut history = Vec::with_capacity(planned_iterations.min(100_000) + 1);
        self.record(&*run, &mut history);
        let stop_reason = loop {
            let c = run.counts();
            if self.max_iterations.is_some_and(|t| c.iteration >= t) {
                break StopReason::MaxIterations;
            }
            let candidates = c.evaluations + c.cache_hits;
            if self.max_evaluations.is_some_and(|e| candidates >= e) {
                break StopReason::MaxEvaluations;
            }
            run.iterate()?;
            self.record(&*run, &mut history);
            if let Some(s) = self.stall {
                if stalled::<K>(&history, s) {
                    break StopReason::Stalled;
                }
            }
        };
        if let Some(cause) = run.no_result() {
            return Err(run_failed(cause, run.counts()));
        }
        Ok((stop_reason, history))
    }

    fn record<D: Drive<K>>(&mut self, run: &D, history: &mut Vec<K::Record>) {
        let info = run.info();
        history.push(K::record(&info));
        for o in self.observers.iter_mut() {
            o.observe(&info);
        }
    }
}

impl<'a, P: Problem> Runner<'a, P> {
    /// Uses (and fills) a memo cache, possibly shared with other runs on the same problem.
    pub fn cache(mut self, cache: Arc<EvalCache>) -> Self {
        self.cache = Some(cache);
        self
    }

    /// Runs `algorithm` to the end of the budget (or a stall).
    ///
    /// # Errors
    /// Invalid search space, budget or parameters ([`Error`]), a non-finite fitness, or
    /// [`Error::RunFailed`] (with the algorithm, the seed and the counts) if the run found no
    /// acceptable point: its `cause` is [`Error::NoFeasiblePointFound`] (no initial point in the
    /// feasible region) or [`Error::AllRejected`] (every evaluated candidate was rejected).
    pub fn run<A: Algorithm>(self, mut algorithm: A) -> Result<RunReport, Error> {
        self.run_mut(&mut algorithm)
    }

    /// Like [`Runner::run`], leaving the algorithm's final state inspectable (e.g.
    /// [`Boa::current_sensory_modality`](crate::Boa::current_sensory_modality),
    /// [`Ga::population`](crate::Ga::population)).
    ///
    /// # Errors
    /// As [`Runner::run`].
    pub fn run_mut<A: Algorithm>(mut self, algorithm: &mut A) -> Result<RunReport, Error> {
        let start = Instant::now();
        let space = SearchSpace::from_problem(self.problem)?;
        let pop = algorithm.population_size();
        if pop == 0 {
            return Err(Error::PopulationTooSmall {
                algorithm: algorithm.name(),
                population: 0,
                minimum: 2,
            });
        }
        let planned_iterations = self.planned_iterations(pop, &space)?;
        let cache = self.cache.clone();
        let problem: &dyn Problem = self.problem;
        let name = algorithm.name();
        let mut run = SingleRun {
            algorithm,
            ctx: Context {
                space: &space,
                problem,
                evaluator: Evaluator::new(problem, space.dimension(), cache.as_deref()),
                rng: Xoshiro256PlusPlus::seed_from_u64(self.seed),
                iteration: 0,
                planned_iterations,
            },
        };
        let (stop_reason, history) = self.drive(name, planned_iterations, &mut run)?;
        let ev = &run.ctx.evaluator;
        Ok(RunReport {
            algorithm: name,
            seed: self.seed,
            best_point: ev.best_point().to_vec(),
            best_fitness: ev.best_fitness(),
            evaluations: ev.evaluations(),
            cache_hits: ev.cache_hits(),
            rejections: ev.rejections(),
            iterations: run.ctx.iteration,
            stop_reason,
            wall_time: start.elapsed(),
            history,
        })
    }
}

/// The counts of a run so far (for the budget and [`Error::RunFailed`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Counts {
    /// Iterations completed (0 after the initialisation).
    pub(crate) iteration: usize,
    /// Objective calls.
    pub(crate) evaluations: usize,
    /// Cache hits.
    pub(crate) cache_hits: usize,
    /// Rejected objective calls.
    pub(crate) rejections: usize,
}

/// One run of an optimiser of problem kind `K`, as [`Runner::drive`] steps it.
pub(crate) trait Drive<K: ProblemKind> {
    /// Creates and evaluates the initial population (iteration 0).
    fn initialise(&mut self) -> Result<(), Error>;
    /// One iteration; afterwards [`Counts::iteration`] is one larger.
    fn iterate(&mut self) -> Result<(), Error>;
    /// The counts so far.
    fn counts(&self) -> Counts;
    /// What the current state reports to the observers.
    fn info(&self) -> K::Info<'_>;
    /// At the end: the cause of a failed run if it has no result (e.g. [`Error::AllRejected`]).
    fn no_result(&self) -> Option<Error>;
}

/// An [`Algorithm`] and its [`Context`]: a single-objective run.
struct SingleRun<'r, 'c, A> {
    algorithm: &'r mut A,
    ctx: Context<'c>,
}

impl<A: Algorithm> Drive<SingleObjective> for SingleRun<'_, '_, A> {
    fn initialise(&mut self) -> Result<(), Error> {
        self.algorithm.initialise(&mut self.ctx)
    }
    fn iterate(&mut self) -> Result<(), Error> {
        self.algorithm.iterate(&mut self.ctx)?;
        self.ctx.iteration += 1;
        Ok(())
    }
    fn counts(&self) -> Counts {
        let ev = &self.ctx.evaluator;
        Counts {
            iteration: self.ctx.iteration,
            evaluations: ev.evaluations(),
            cache_hits: ev.cache_hits(),
            rejections: ev.rejections(),
        }
    }
    fn info(&self) -> IterationInfo<'_> {
        let ev = &self.ctx.evaluator;
        IterationInfo {
            iteration: self.ctx.iteration,
            evaluations: ev.evaluations(),
            cache_hits: ev.cache_hits(),
            rejections: ev.rejections(),
            best_fitness: ev.best_fitness(),
            mean_fitness: self.algorithm.mean_fitness(),
            best_point: ev.best_point(),
        }
    }
    fn no_result(&self) -> Option<Error> {
        let ev = &self.ctx.evaluator;
        (!ev.best_fitness().is_finite()).then(|| Error::AllRejected {
            evaluations: ev.evaluations(),
            last_reason: ev.last_reason.clone(),
        })
    }
}

/// Average relative change of the watched measure over the last `s.generations` iterations
/// (never stalled while a measure in the window is missing or not finite).
fn stalled<K: ProblemKind>(history: &[K::Record], s: Stall) -> bool {
    if history.len() <= s.generations {
        return false;
    }
    let window = &history[history.len() - s.generations - 1..];
    let mut sum = 0.0;
    for w in window.windows(2) {
        let (Some(prev), Some(cur)) = (K::progress(&w[0]), K::progress(&w[1])) else {
            return false;
        };
        if !prev.is_finite() || !cur.is_finite() {
            return false;
        }
        sum += (prev - cur).abs() / prev.abs().max(1.0);
    }
    sum / s.generations as f64 <= s.tolerance
}

/// Mean of the finite entries (`+∞` if none).
pub(crate) fn finite_mean(values: &[f64]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for &v in values {
        if v.is_finite() {
            sum += v;
            n += 1;
        }
    }
    if n == 0 {
        f64::INFINITY
    } else {
        sum / n as f64
    }
}

/// `Ok` if `ok`, else [`Error::InvalidParameter`] for `name = value` (`expected` says what
/// is allowed): the parameter checks of the algorithms' `initialise`.
pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), Error> {
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected,
        })
    }
}

/// [`Error::PopulationTooSmall`] unless `population ≥ minimum` (for `algorithm`).
pub(crate) fn check_population(
    algorithm: &'static str,
    population: usize,
    minimum: usize,
) -> Result<(), Error> {
    if population < minimum {
        return Err(Error::PopulationTooSmall {
            algorithm,
            population,
            minimum,
        });
    }
    Ok(())
}

/// A [`Error::NoFeasiblePointFound`] from [`SearchSpace`] sampling, with the problem's own
/// description of its cheap constraints filled in (other errors pass unchanged).
pub(crate) fn name_cheap_constraint(mut e: Error, describe: impl FnOnce() -> String) -> Error {
    if let Error::NoFeasiblePointFound {
        cheap_constraint, ..
    } = &mut e
    {
        *cheap_constraint = describe();
    }
    e
}
