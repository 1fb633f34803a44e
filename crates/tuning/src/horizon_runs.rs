//! The seeded runs of the paper's horizon tuning (`mca tune --tune paper-horizons`) and of the
//! study (`mca study`), their bookkeeping and their reports (`best.json`, `study.json`).
//!
//! * [`run_recorded`] runs one seeded run ([`run_algorithm`]) and returns its [`Outcome`]: a
//!   [`RunRecord`], or a [`FailedRun`] when the run itself failed ([`own_failure`]: no
//!   feasible candidate) — the other runs go on. [`run_missing`] runs the jobs a
//!   [`HorizonLedger`] holds no outcome of (a resumed experiment runs only those).
//! * [`study_jobs`] lists the study's runs in output order; [`TuneReport`] and
//!   [`StudyReport`] are the typed reports.

use crate::TuningError;
use crate::ledger::{
    FailedRun, HorizonLedger, Outcome, RunEvent, RunFailure, RunObserver, own_failure,
};
use crate::study::{
    Algo, ControllerRow, RankSum, RunRecord, StudySettings, best_run, mean_std, rank_sum,
    run_algorithm,
};
use crate::tuning::{Breakdown, HorizonProblem, TRIAL_AND_ERROR, TuningSettings};
use mca_metaheuristics::{EvalCache, IterationInfo};
use serde::Serialize;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The outcome of one seeded horizon run.
pub type HorizonOutcome = Outcome<RunRecord, FailedRun>;

/// Run `run` of `algo` on `problem` ([`run_algorithm`], reporting its iterations to
/// `observer`) and record its outcome: `None` if interrupted, a [`FailedRun`] for a run's own
/// failure.
///
/// # Errors
/// A set-up error every run would share (invalid settings, a cueing failure).
pub fn run_recorded(
    problem: &HorizonProblem,
    (algo, run): (Algo, usize),
    settings: &StudySettings,
    cache: &Arc<EvalCache>,
    observer: &mut dyn RunObserver<RunRecord, FailedRun>,
    interrupt: &AtomicBool,
) -> Result<Option<HorizonOutcome>, TuningError> {
    observer.event((algo, run), RunEvent::Started);
    let start = Instant::now();
    let mut obs = |info: &IterationInfo<'_>| observer.event((algo, run), RunEvent::Iteration(info));
    match run_algorithm(
        problem,
        algo,
        run,
        settings,
        cache,
        Some(&mut obs),
        Some(interrupt),
    ) {
        Ok(rec) => Ok(Some(Outcome::Done(rec))),
        Err(TuningError::Interrupted) => Ok(None),
        Err(e) => match own_failure(&e) {
            Some(RunFailure {
                evaluations,
                cache_hits,
            }) => Ok(Some(Outcome::Failed(FailedRun {
                algo,
                run,
                seed: settings.seed(algo, run),
                evaluations,
                cache_hits,
                seconds: start.elapsed().as_secs_f64(),
                reason: e.to_string(),
            }))),
            None => Err(e),
        },
    }
}

/// Run the `jobs` (`(algo, run)`) that `ledger` holds no outcome of, in order
/// ([`run_recorded`], [`crate::ledger::Ledger::run_missing`]); after each, `on_run` gets the
/// ledger. Returns `false` if interrupted.
///
/// # Errors
/// As [`run_recorded`], and `on_run`'s.
#[allow(clippy::too_many_arguments)]
pub fn run_missing<E: From<TuningError>>(
    problem: &HorizonProblem,
    jobs: &[(Algo, usize)],
    settings: &StudySettings,
    cache: &Arc<EvalCache>,
    interrupt: &AtomicBool,
    ledger: &mut HorizonLedger,
    observer: &mut dyn RunObserver<RunRecord, FailedRun>,
    on_run: &mut dyn FnMut(&HorizonLedger) -> Result<(), E>,
) -> Result<bool, E> {
    ledger.run_missing(
        jobs,
        |job, obs| run_recorded(problem, job, settings, cache, obs, interrupt),
        observer,
        on_run,
    )
}

/// The study's runs in output order: the trial-and-error pair (if inside the search space of
/// `problem`), then run by run the GA and the BOA.
pub fn study_jobs(problem: &HorizonProblem, settings: &StudySettings) -> Vec<(Algo, usize)> {
    let (tnp, tnc) = TRIAL_AND_ERROR;
    let s = problem.settings();
    let tae_in_space = (s.np_range.0..=s.np_range.1).contains(&tnp)
        && (s.nc_range.0..=s.nc_range.1).contains(&tnc);
    let mut jobs = Vec::new();
    if tae_in_space {
        jobs.push((Algo::Tae, 0));
    }
    for r in 0..settings.runs {
        jobs.push((Algo::Ga, r));
        jobs.push((Algo::Boa, r));
    }
    jobs
}

/// `best.json` of a horizon tuning, written after every run and at the end.
#[derive(Clone, Debug, Serialize)]
pub struct TuneReport<'a> {
    /// Every run has an outcome and the best is assessed.
    pub complete: bool,
    /// The method.
    pub algo: Algo,
    /// Runs asked for.
    pub runs_requested: usize,
    /// Runs completed.
    pub runs_completed: usize,
    /// Runs failed.
    pub runs_failed: usize,
    /// The budget.
    pub budget: &'a StudySettings,
    /// The fitness settings.
    pub fitness: &'a TuningSettings,
    /// The scenario's name.
    pub scenario: &'a str,
    /// Its samples.
    pub scenario_samples: usize,
    /// The best run.
    pub best: Option<&'a RunRecord>,
    /// The best pair's fitness terms (the final report).
    pub best_breakdown: Option<&'a Breakdown>,
    /// Objective calls.
    pub evaluations: usize,
    /// Cache hits.
    pub cache_hits: usize,
    /// Distinct points evaluated (the cache's size).
    pub distinct_points: usize,
    /// Wall time so far (s).
    pub wall_seconds: f64,
    /// The completed runs.
    pub runs: &'a [RunRecord],
    /// The failed runs.
    pub failed: Vec<&'a FailedRun>,
    /// The `resume` record ([`crate::resume::horizon_key`]).
    pub resume: &'a serde_json::Value,
}

impl<'a> TuneReport<'a> {
    /// The report of `study`'s runs `runs` (the ledger's completed runs,
    /// [`HorizonLedger::runs`]) and the `ledger`'s failed runs, of `runs_requested` runs of
    /// `algo`, after `wall_seconds`; `breakdown`: the best pair's terms (the final report).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        study: &Study<'a>,
        algo: Algo,
        runs_requested: usize,
        ledger: &'a HorizonLedger,
        runs: &'a [RunRecord],
        complete: bool,
        breakdown: Option<&'a Breakdown>,
        wall_seconds: f64,
    ) -> Self {
        let failed: Vec<&FailedRun> = ledger.failed().collect();
        let problem = study.problem;
        Self {
            complete,
            algo,
            runs_requested,
            runs_completed: runs.len(),
            runs_failed: failed.len(),
            budget: study.settings,
            fitness: problem.settings(),
            scenario: problem.scenario().name(),
            scenario_samples: problem.scenario().len(),
            best: runs.iter().min_by(|a, b| a.fitness.total_cmp(&b.fitness)),
            best_breakdown: breakdown,
            evaluations: runs.iter().map(|r| r.evaluations).sum(),
            cache_hits: runs.iter().map(|r| r.cache_hits).sum(),
            distinct_points: study.cache.len(),
            wall_seconds,
            runs,
            failed,
            resume: study.key,
        }
    }
}

/// Summary of one algorithm's runs (Table III).
#[derive(Clone, Debug, Serialize)]
pub struct AlgoSummary {
    /// Completed runs.
    pub runs: usize,
    /// Mean best fitness.
    pub mean: f64,
    /// Its sample standard deviation.
    pub std: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
    /// The best run's `Np`.
    pub best_np: Option<usize>,
    /// The best run's `Nc`.
    pub best_nc: Option<usize>,
    /// Every run's horizons.
    pub horizons: Vec<(usize, usize)>,
}

impl AlgoSummary {
    /// The summary of `algo`'s runs among `runs`.
    pub fn of(runs: &[RunRecord], algo: Algo) -> Self {
        let f = fitness_of(runs, algo);
        let (mean, std) = mean_std(&f);
        let best = best_run(runs, algo);
        Self {
            runs: f.len(),
            mean,
            std,
            min: f.iter().cloned().fold(f64::INFINITY, f64::min),
            max: f.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            best_np: best.map(|b| b.np),
            best_nc: best.map(|b| b.nc),
            horizons: runs
                .iter()
                .filter(|r| r.algo == algo)
                .map(|r| (r.np, r.nc))
                .collect(),
        }
    }
}

/// The best fitness of each of `algo`'s runs among `runs`.
pub fn fitness_of(runs: &[RunRecord], algo: Algo) -> Vec<f64> {
    runs.iter()
        .filter(|r| r.algo == algo)
        .map(|r| r.fitness)
        .collect()
}

/// `study.json`: everything the study found.
#[derive(Clone, Debug, Serialize)]
pub struct StudyReport<'a> {
    /// Every run has an outcome and Table IV is in.
    pub complete: bool,
    /// The budget.
    pub budget: &'a StudySettings,
    /// Candidates per run ([`StudySettings::candidate_budget`]).
    pub candidate_budget_per_run: usize,
    /// The fitness settings.
    pub fitness: &'a TuningSettings,
    /// The scenario's name.
    pub scenario: &'a str,
    /// Its samples.
    pub scenario_samples: usize,
    /// The QP solver.
    pub solver: &'static str,
    /// The completed GA and BOA runs.
    pub runs: &'a [RunRecord],
    /// The trial-and-error run.
    pub tae: Option<&'a RunRecord>,
    /// The failed runs.
    pub failed: &'a [FailedRun],
    /// Table III, GA.
    pub ga: AlgoSummary,
    /// Table III, BOA.
    pub boa: AlgoSummary,
    /// The rank-sum test of BOA against GA.
    pub rank_sum_boa_vs_ga: Option<RankSum>,
    /// Table IV.
    pub table4: &'a [ControllerRow],
    /// Objective calls.
    pub evaluations: usize,
    /// Cache hits.
    pub cache_hits: usize,
    /// Distinct points evaluated.
    pub distinct_points: usize,
    /// Cache hits per candidate.
    pub cache_hit_rate: f64,
    /// Wall time so far (s).
    pub wall_seconds: f64,
    /// Objective calls per second.
    pub evaluations_per_second: f64,
    /// The `resume` record.
    pub resume: &'a serde_json::Value,
}

/// The fixed parts of a horizon tuning or a study, for its reports ([`TuneReport`],
/// [`StudyReport`]).
#[derive(Clone, Copy, Debug)]
pub struct Study<'a> {
    /// The budget.
    pub settings: &'a StudySettings,
    /// The problem.
    pub problem: &'a HorizonProblem,
    /// The shared cache.
    pub cache: &'a Arc<EvalCache>,
    /// The `resume` record.
    pub key: &'a serde_json::Value,
}

impl<'a> Study<'a> {
    /// The report of the runs `runs` (GA and BOA), `all` (with the trial-and-error run) and
    /// `failed` after `wall_seconds`, with Table IV `table4` (empty until the end).
    #[allow(clippy::too_many_arguments)]
    pub fn report(
        &self,
        runs: &'a [RunRecord],
        tae: Option<&'a RunRecord>,
        all: &[RunRecord],
        failed: &'a [FailedRun],
        table4: &'a [ControllerRow],
        complete: bool,
        wall_seconds: f64,
    ) -> StudyReport<'a> {
        let evaluations: usize = all.iter().map(|r| r.evaluations).sum();
        let cache_hits: usize = all.iter().map(|r| r.cache_hits).sum();
        let ga = fitness_of(runs, Algo::Ga);
        let boa = fitness_of(runs, Algo::Boa);
        StudyReport {
            complete,
            budget: self.settings,
            candidate_budget_per_run: self.settings.candidate_budget(),
            fitness: self.problem.settings(),
            scenario: self.problem.scenario().name(),
            scenario_samples: self.problem.scenario().len(),
            solver: self.problem.config().solver().as_str(),
            runs,
            tae,
            failed,
            ga: AlgoSummary::of(runs, Algo::Ga),
            boa: AlgoSummary::of(runs, Algo::Boa),
            rank_sum_boa_vs_ga: rank_sum(&boa, &ga),
            table4,
            evaluations,
            cache_hits,
            distinct_points: self.cache.len(),
            cache_hit_rate: cache_hits as f64 / (evaluations + cache_hits).max(1) as f64,
            wall_seconds,
            evaluations_per_second: evaluations as f64 / wall_seconds.max(1e-9),
            resume: self.key,
        }
    }
}
