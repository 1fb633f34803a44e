//! The [`Runner`] (in the style of argmin's `Executor`), the [`Evaluator`] that does the
//! parallel, cached population evaluation, observers and the run report.

use crate::Error;
use crate::cache::{Cached, EvalCache};
use crate::problem::{Evaluation, Problem, SearchSpace};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The random number generator every algorithm uses (portable, seeded with
/// `Xoshiro256PlusPlus::seed_from_u64(seed)`).
pub type Rng = Xoshiro256PlusPlus;

/// A population-based optimiser driven by the [`Runner`].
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

/// Evaluates batches of points: in parallel with rayon (order kept), through the memo cache for
/// all-integer problems, counting objective calls, hits and rejections and tracking the best
/// accepted point.
pub struct Evaluator<'a> {
    problem: &'a dyn Problem,
    dimension: usize,
    cache: Option<&'a EvalCache>,
    evaluations: usize,
    cache_hits: usize,
    rejections: usize,
    last_reason: String,
    best_point: Vec<f64>,
    best_fitness: f64,
    // Scratch reused between batches.
    results: Vec<Evaluation>,
    pending: Vec<usize>,
    duplicate_of: Vec<usize>,
    batch_keys: HashMap<Vec<i64>, usize>,
}

/// Marks "not a duplicate" in `duplicate_of`.
const NONE: usize = usize::MAX;

impl<'a> Evaluator<'a> {
    fn new(problem: &'a dyn Problem, dimension: usize, cache: Option<&'a EvalCache>) -> Self {
        Self {
            problem,
            dimension,
            cache,
            evaluations: 0,
            cache_hits: 0,
            rejections: 0,
            last_reason: String::new(),
            best_point: vec![0.0; dimension],
            best_fitness: f64::INFINITY,
            results: Vec::new(),
            pending: Vec::new(),
            duplicate_of: Vec::new(),
            batch_keys: HashMap::new(),
        }
    }

    /// Evaluates the points stored row-major in `points` (`n × d`) into `fitness` (`n`).
    ///
    /// Rejected points get `+∞`. A rejected point never becomes the best.
    ///
    /// # Errors
    /// [`Error::NonFiniteFitness`] for the first (lowest-index) point whose objective value is
    /// NaN or infinite.
    pub fn evaluate_batch(&mut self, points: &[f64], fitness: &mut [f64]) -> Result<(), Error> {
        let d = self.dimension;
        let n = fitness.len();
        debug_assert_eq!(points.len(), n * d);
        let problem = self.problem;
        self.pending.clear();
        self.duplicate_of.clear();
        self.duplicate_of.resize(n, NONE);
        match self.cache {
            None => self.pending.extend(0..n),
            Some(cache) => {
                self.batch_keys.clear();
                let map = cache.lock();
                let mut hits = 0;
                for i in 0..n {
                    let key: Vec<i64> = points[i * d..(i + 1) * d]
                        .iter()
                        .map(|&v| v.round() as i64)
                        .collect();
                    if let Some(c) = map.get(&key) {
                        hits += 1;
                        fitness[i] = match c {
                            Cached::Fitness(f) => *f,
                            Cached::Rejected(_) => f64::INFINITY,
                        };
                    } else if let Some(&j) = self.batch_keys.get(&key) {
                        hits += 1;
                        self.duplicate_of[i] = j;
                    } else {
                        self.batch_keys.insert(key, i);
                        self.pending.push(i);
                    }
                }
                drop(map);
                self.cache_hits += hits;
                cache.add_hits(hits);
            }
        }
        // The only parallel part: pure objective calls, collected in order.
        if self.pending.len() == 1 {
            let i = self.pending[0];
            self.results.clear();
            self.results
                .push(problem.evaluate(&points[i * d..(i + 1) * d]));
        } else {
            self.pending
                .par_iter()
                .map(|&i| problem.evaluate(&points[i * d..(i + 1) * d]))
                .collect_into_vec(&mut self.results);
        }
        self.evaluations += self.pending.len();
        for (k, &i) in self.pending.iter().enumerate() {
            let x = &points[i * d..(i + 1) * d];
            let f = match &self.results[k] {
                Evaluation::Fitness(f) => {
                    if !f.is_finite() {
                        return Err(Error::NonFiniteFitness {
                            value: *f,
                            point: x.to_vec(),
                        });
                    }
                    *f
                }
                Evaluation::Rejected { reason } => {
                    self.rejections += 1;
                    self.last_reason.clone_from(reason);
                    f64::INFINITY
                }
            };
            fitness[i] = f;
            if let Some(cache) = self.cache {
                let key: Vec<i64> = x.iter().map(|&v| v.round() as i64).collect();
                let value = match &self.results[k] {
                    Evaluation::Fitness(f) => Cached::Fitness(*f),
                    Evaluation::Rejected { reason } => Cached::Rejected(reason.clone()),
                };
                cache.lock().insert(key, value);
            }
        }
        for i in 0..n {
            if self.duplicate_of[i] != NONE {
                fitness[i] = fitness[self.duplicate_of[i]];
            }
        }
        for i in 0..n {
            if fitness[i] < self.best_fitness {
                self.best_fitness = fitness[i];
                self.best_point.copy_from_slice(&points[i * d..(i + 1) * d]);
            }
        }
        Ok(())
    }

    /// Objective calls made so far in this run.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
    /// Cache hits so far in this run.
    pub fn cache_hits(&self) -> usize {
        self.cache_hits
    }
    /// Rejected objective calls so far in this run.
    pub fn rejections(&self) -> usize {
        self.rejections
    }
    /// Best accepted fitness so far (`+∞` if none).
    pub fn best_fitness(&self) -> f64 {
        self.best_fitness
    }
    /// Best accepted point so far (meaningless while [`Evaluator::best_fitness`] is `+∞`).
    pub fn best_point(&self) -> &[f64] {
        &self.best_point
    }
}

/// Per-iteration information given to observers.
#[derive(Debug, Clone, Copy)]
pub struct IterationInfo<'a> {
    /// Iteration number (0 = the initial population).
    pub iteration: usize,
    /// Objective calls made so far.
    pub evaluations: usize,
    /// Cache hits so far.
    pub cache_hits: usize,
    /// Rejected candidates so far.
    pub rejections: usize,
    /// Best accepted fitness so far (`+∞` if none yet).
    pub best_fitness: f64,
    /// Mean fitness of the current population's accepted members.
    pub mean_fitness: f64,
    /// Best point so far.
    pub best_point: &'a [f64],
}

/// Called after initialisation and after every iteration (e.g. to drive a progress bar).
pub trait Observer {
    /// Receives the state after an iteration.
    fn observe(&mut self, info: &IterationInfo<'_>);
}

impl<F: FnMut(&IterationInfo<'_>)> Observer for F {
    fn observe(&mut self, info: &IterationInfo<'_>) {
        self(info)
    }
}

/// One entry of the convergence history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HistoryPoint {
    /// Iteration (0 = the initial population).
    pub iteration: usize,
    /// Objective calls made so far.
    pub evaluations: usize,
    /// Best accepted fitness so far.
    pub best: f64,
    /// Mean fitness of the current population's accepted members.
    pub mean: f64,
}

/// An observer that records the convergence history (best and mean per iteration).
#[derive(Debug, Clone, Default)]
pub struct ConvergenceRecorder {
    /// The recorded history.
    pub history: Vec<HistoryPoint>,
}

impl Observer for ConvergenceRecorder {
    fn observe(&mut self, info: &IterationInfo<'_>) {
        self.history.push(HistoryPoint {
            iteration: info.iteration,
            evaluations: info.evaluations,
            best: info.best_fitness,
            mean: info.mean_fitness,
        });
    }
}

/// Stall stopping (MATLAB `ga`'s `MaxStallGenerations` / `FunctionTolerance`): stop when the
/// average relative change of the best fitness over the last `generations` iterations,
/// `mean_t |best_{t−1} − best_t| / max(1, |best_{t−1}|)`, is at most `tolerance`.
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
    /// The best fitness stalled (see [`Stall`]).
    Stalled,
}

/// The result of one run.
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

/// Runs an [`Algorithm`] on a [`Problem`] with a budget, a seed, observers, an optional shared
/// memo cache and optional stall stopping.
///
/// ```
/// use mca_metaheuristics::functions::{Benchmark, TestFunction};
/// use mca_metaheuristics::{Boa, Runner};
/// let problem = Benchmark::new(TestFunction::Sphere, 5);
/// let report = Runner::new(&problem).max_iterations(100).seed(1).run(Boa::default()).unwrap();
/// assert!(report.best_fitness < 1e-3);
/// assert_eq!(report.history.len(), 101);
/// ```
pub struct Runner<'a, P: Problem> {
    problem: &'a P,
    max_iterations: Option<usize>,
    max_evaluations: Option<usize>,
    seed: u64,
    observers: Vec<&'a mut dyn Observer>,
    cache: Option<Arc<EvalCache>>,
    stall: Option<Stall>,
}

impl<'a, P: Problem> Runner<'a, P> {
    /// A runner for `problem` (seed 0, no budget yet, no observers, no cache, no stall stop).
    pub fn new(problem: &'a P) -> Self {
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
    pub fn observer(mut self, observer: &'a mut dyn Observer) -> Self {
        self.observers.push(observer);
        self
    }
    /// Uses (and fills) a memo cache, possibly shared with other runs on the same problem.
    pub fn cache(mut self, cache: Arc<EvalCache>) -> Self {
        self.cache = Some(cache);
        self
    }
    /// Stops when the best fitness stalls.
    pub fn stall(mut self, stall: Stall) -> Self {
        self.stall = Some(stall);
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
        let mut ctx = Context {
            space: &space,
            problem,
            evaluator: Evaluator::new(problem, space.dimension(), cache.as_deref()),
            rng: Xoshiro256PlusPlus::seed_from_u64(self.seed),
            iteration: 0,
            planned_iterations,
        };
        let mut history = Vec::with_capacity(planned_iterations.min(100_000) + 1);
        let (name, seed) = (algorithm.name(), self.seed);
        let run_failed = |cause: Error, ctx: &Context<'_>| {
            let ev = &ctx.evaluator;
            Error::RunFailed {
                algorithm: name,
                seed,
                iterations: ctx.iteration,
                evaluations: ev.evaluations(),
                cache_hits: ev.cache_hits(),
                rejections: ev.rejections(),
                cause: Box::new(cause),
            }
        };
        match algorithm.initialise(&mut ctx) {
            Ok(()) => {}
            Err(e @ Error::NoFeasiblePointFound { .. }) => return Err(run_failed(e, &ctx)),
            Err(e) => return Err(e),
        }
        self.record(&ctx, &*algorithm, &mut history);
        let stop_reason = loop {
            if self.max_iterations.is_some_and(|t| ctx.iteration >= t) {
                break StopReason::MaxIterations;
            }
            let candidates = ctx.evaluator.evaluations() + ctx.evaluator.cache_hits();
            if self.max_evaluations.is_some_and(|e| candidates >= e) {
                break StopReason::MaxEvaluations;
            }
            algorithm.iterate(&mut ctx)?;
            ctx.iteration += 1;
            self.record(&ctx, &*algorithm, &mut history);
            if let Some(s) = self.stall {
                if stalled(&history, s) {
                    break StopReason::Stalled;
                }
            }
        };
        let ev = &ctx.evaluator;
        if !ev.best_fitness().is_finite() {
            let cause = Error::AllRejected {
                evaluations: ev.evaluations(),
                last_reason: ev.last_reason.clone(),
            };
            return Err(run_failed(cause, &ctx));
        }
        Ok(RunReport {
            algorithm: algorithm.name(),
            seed: self.seed,
            best_point: ev.best_point().to_vec(),
            best_fitness: ev.best_fitness(),
            evaluations: ev.evaluations(),
            cache_hits: ev.cache_hits(),
            rejections: ev.rejections(),
            iterations: ctx.iteration,
            stop_reason,
            wall_time: start.elapsed(),
            history,
        })
    }

    /// The iterations the budget plans for a population of `pop` (for the observers), after
    /// checking the budget, the stall rule and that a cache goes with an integer `space`.
    fn planned_iterations(&self, pop: usize, space: &SearchSpace) -> Result<usize, Error> {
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

    fn record<A: Algorithm>(
        &mut self,
        ctx: &Context<'_>,
        algo: &A,
        history: &mut Vec<HistoryPoint>,
    ) {
        let ev = &ctx.evaluator;
        let info = IterationInfo {
            iteration: ctx.iteration,
            evaluations: ev.evaluations(),
            cache_hits: ev.cache_hits(),
            rejections: ev.rejections(),
            best_fitness: ev.best_fitness(),
            mean_fitness: algo.mean_fitness(),
            best_point: ev.best_point(),
        };
        history.push(HistoryPoint {
            iteration: info.iteration,
            evaluations: info.evaluations,
            best: info.best_fitness,
            mean: info.mean_fitness,
        });
        for o in self.observers.iter_mut() {
            o.observe(&info);
        }
    }
}

/// Average relative change of the best fitness over the last `s.generations` iterations.
fn stalled(history: &[HistoryPoint], s: Stall) -> bool {
    if history.len() <= s.generations {
        return false;
    }
    let window = &history[history.len() - s.generations - 1..];
    let mut sum = 0.0;
    for w in window.windows(2) {
        let (prev, cur) = (w[0].best, w[1].best);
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
