//! The seeded runs of a fidelity tuning (`mca tune --tune weights|predictor|horizons|washout`)
//! on a [`FidelityProblem`], their bookkeeping and their report (`best.json`).
//!
//! * [`run_one`] runs one seeded BOA, GA or NSGA-II run and returns its [`Outcome`]: a
//!   [`FidelityRun`] (best point, its `e_f` and `e_ω`, convergence, NSGA-II's front) or, when
//!   the run found no accepted candidate, a [`FailedFidelityRun`] — the other runs go on.
//!   [`run_missing`] runs those of a [`FidelityLedger`] still missing (a resumed tuning runs
//!   only those; the seeds depend only on the run number, [`seed`]).
//! * [`FidelityLedger::merged_front`] is the non-dominated union of the runs' fronts and
//!   [`FidelityLedger::best_point`] the tuning's result.
//! * [`Baselines`] are the washouts a tuning is judged against; [`Experiment::report`] builds
//!   the typed `best.json` ([`FidelityReport`]) and [`resume_key`] its `resume` record.

use crate::TuningError;
use crate::error::ResumeProblem;
use crate::fidelity::{
    Candidate, DriveScore, ErrorMeasure, FidelityProblem, FidelitySettings, Objective, Param,
    Score, Target,
};
use crate::ledger::{self, Entry, Ledger, Outcome, RunEvent, RunObserver};
use crate::resume;
use crate::study::{Algo, Method, StudySettings};
use mca_cueing::config::PlatformConfig;
use mca_cueing::{ChannelDrive, WashoutConfig};
use mca_metaheuristics::{
    EvalCache, Ga, GaOperators, GenerationInfo, IterationInfo, Nsga2, Runner, Stall, dominates,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// One point of a Pareto front.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrontPoint {
    /// The run that found it.
    pub run: usize,
    /// Search coordinates (log10 of the value for a log parameter).
    pub x: Vec<f64>,
    /// The parameter values.
    pub values: Vec<f64>,
    /// `e_f`.
    pub e_f: f64,
    /// `e_ω` (with the threshold term).
    pub e_w: f64,
}

/// One entry of a run's convergence history (`None` while no candidate is accepted).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Convergence {
    /// Iteration or generation (0 = the initial population).
    pub iteration: usize,
    /// Best `J = e_f + e_ω` so far (NSGA-II: the smallest on the current front).
    pub best: Option<f64>,
    /// Mean `J` of the population's accepted members (NSGA-II: of the front).
    pub mean: Option<f64>,
    /// NSGA-II: members of the current front.
    pub front_size: Option<usize>,
    /// NSGA-II: hypervolume of the current front (reference point in `best.json`).
    pub hypervolume: Option<f64>,
}

/// A completed fidelity-tuning run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FidelityRun {
    /// The method (`ga`, `boa` or `nsga2`).
    pub algo: Method,
    /// Run number (0-based).
    pub run: usize,
    /// Seed.
    pub seed: u64,
    /// The best point (NSGA-II: the front point of smallest `J`).
    pub x: Vec<f64>,
    /// Its parameter values.
    pub values: Vec<f64>,
    /// Its `J = e_f + e_ω`.
    pub fitness: f64,
    /// Its `e_f`.
    pub e_f: f64,
    /// Its `e_ω`.
    pub e_w: f64,
    /// Objective calls.
    pub evaluations: usize,
    /// Cache hits (only when every parameter is an integer).
    pub cache_hits: usize,
    /// Rejected candidates.
    pub rejections: usize,
    /// Iterations (generations) after the initial population.
    pub iterations: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Convergence history.
    pub convergence: Vec<Convergence>,
    /// NSGA-II: the run's front.
    pub front: Option<Vec<FrontPoint>>,
}

/// A fidelity-tuning run that found no accepted candidate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailedFidelityRun {
    /// The method.
    pub algo: Method,
    /// Run number.
    pub run: usize,
    /// Seed.
    pub seed: u64,
    /// Objective calls made.
    pub evaluations: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Why (the optimiser's error).
    pub reason: String,
}

impl Entry for FidelityRun {
    type Key = usize;
    type Order = usize;
    fn key(&self) -> usize {
        self.run
    }
    fn order(run: usize) -> usize {
        run
    }
}

impl FailedFidelityRun {
    /// The run as a message names it: `ga run 2`.
    pub fn label(&self) -> String {
        format!("{} run {}", self.algo.as_str(), self.run)
    }
}

impl Entry for FailedFidelityRun {
    type Key = usize;
    type Order = usize;
    fn key(&self) -> usize {
        self.run
    }
    fn order(run: usize) -> usize {
        run
    }
}

/// The outcome of one fidelity-tuning run.
pub type FidelityOutcome = Outcome<FidelityRun, FailedFidelityRun>;

/// The runs of a fidelity tuning so far, by run number.
pub type FidelityLedger = Ledger<FidelityRun, FailedFidelityRun>;

impl FidelityLedger {
    /// The completed run of the smallest `J` (the first of equal ones).
    pub fn best(&self) -> Option<&FidelityRun> {
        self.done().min_by(|a, b| a.fitness.total_cmp(&b.fitness))
    }

    /// The non-dominated union of the runs' fronts (each objective pair once), by `e_f`
    /// (then `e_ω`).
    pub fn merged_front(&self) -> Vec<FrontPoint> {
        let all: Vec<&FrontPoint> = self.done().flat_map(|r| r.front.iter().flatten()).collect();
        let mut out: Vec<FrontPoint> = Vec::new();
        for p in &all {
            let o = [p.e_f, p.e_w];
            let dominated = all.iter().any(|q| dominates(&[q.e_f, q.e_w], &o));
            let seen = out.iter().any(|q| q.e_f == p.e_f && q.e_w == p.e_w);
            if !dominated && !seen {
                out.push((*p).clone());
            }
        }
        out.sort_by(|a, b| a.e_f.total_cmp(&b.e_f).then(a.e_w.total_cmp(&b.e_w)));
        out
    }

    /// The tuning's result, `(run, x)`: NSGA-II (`nsga`) the point of `front` (the merged
    /// front) of smallest `e_f + e_ω`, else the best run's point; `None` without a completed
    /// run.
    pub fn best_point(&self, nsga: bool, front: &[FrontPoint]) -> Option<(usize, Vec<f64>)> {
        if nsga {
            front
                .iter()
                .min_by(|a, b| (a.e_f + a.e_w).total_cmp(&(b.e_f + b.e_w)))
                .map(|p| (p.run, p.x.clone()))
        } else {
            self.best().map(|b| (b.run, b.x.clone()))
        }
    }
}

/// The fidelity runs recorded in a state file's JSON (`runs`, `failed`).
///
/// # Errors
/// [`ResumeProblem::BadRecords`] if a record does not parse.
pub fn ledger(path: &str, state: &serde_json::Value) -> Result<FidelityLedger, ResumeProblem> {
    Ok(FidelityLedger::from_parts(
        resume::records(path, state, "runs")?,
        resume::records(path, state, "failed")?,
    ))
}

/// The seed of run `run`: as the study's for the GA and the BOA (`seed + 1000·a + r`), `seed
/// + 3000 + r` for NSGA-II.
pub fn seed(method: Method, s: &StudySettings, run: usize) -> u64 {
    match method {
        Method::Ga => s.seed(Algo::Ga, run),
        Method::Boa => s.seed(Algo::Boa, run),
        Method::Nsga2 | Method::Tae => s.base_seed.wrapping_add(3000).wrapping_add(run as u64),
    }
}

/// Candidates one run examines (objective calls plus cache hits): NSGA-II `pop·(iters + 1)`,
/// the BOA whole iterations, the GA the candidate budget.
pub fn planned(method: Method, s: &StudySettings) -> u64 {
    match method {
        Method::Nsga2 => (s.population * (s.iterations + 1)) as u64,
        Method::Boa => s.planned_candidates(Algo::Boa),
        Method::Ga | Method::Tae => s.candidate_budget() as u64,
    }
}

fn fin(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// What [`run_one`]'s two kinds of run share: the problem, the run, its seed and start, the
/// observer and the interrupt flag.
struct OneRun<'a, 'o> {
    problem: &'a FidelityProblem,
    method: Method,
    run: usize,
    seed: u64,
    start: Instant,
    observer: &'o mut dyn RunObserver<FidelityRun, FailedFidelityRun>,
    interrupt: &'a AtomicBool,
}

/// A run's result: `None` if interrupted, else its outcome.
type OneResult = Result<Option<FidelityOutcome>, TuningError>;

impl OneRun<'_, '_> {
    fn interrupted(&self) -> bool {
        self.interrupt.load(Ordering::Relaxed)
    }

    /// The parameter values of the search coordinates `x`.
    fn values(&self, x: &[f64]) -> Vec<f64> {
        self.problem
            .params()
            .iter()
            .zip(x)
            .map(|(p, &xi)| p.value(xi))
            .collect()
    }

    /// An optimiser error: the run's own failure is its outcome, another error is returned.
    fn failed(&self, e: mca_metaheuristics::Error) -> OneResult {
        match e {
            mca_metaheuristics::Error::RunFailed { evaluations, .. } => {
                Ok(Some(Outcome::Failed(FailedFidelityRun {
                    algo: self.method,
                    run: self.run,
                    seed: self.seed,
                    evaluations,
                    seconds: self.start.elapsed().as_secs_f64(),
                    reason: e.to_string(),
                })))
            }
            e => Err(TuningError::from(e)),
        }
    }

    /// An NSGA-II run: its front, the point of smallest `e_f + e_ω` its best.
    fn nsga2(self, s: &StudySettings, reference: &[f64]) -> OneResult {
        let (run, problem) = (self.run, self.problem);
        let mut convergence = Vec::new();
        let nsga = Nsga2::new(s.population).reference_point(reference.to_vec());
        let observer = &mut *self.observer;
        let mut obs = |g: &GenerationInfo<'_>| {
            let j: Vec<f64> = g.front_objectives.chunks(2).map(|o| o[0] + o[1]).collect();
            let best = j.iter().copied().fold(f64::INFINITY, f64::min);
            let mean = j.iter().sum::<f64>() / j.len().max(1) as f64;
            convergence.push(Convergence {
                iteration: g.record.generation,
                best: fin(best),
                mean: (!j.is_empty()).then_some(mean).and_then(fin),
                front_size: Some(g.record.front_size),
                hypervolume: g.record.hypervolume,
            });
            observer.event(run, RunEvent::Generation(g));
        };
        let res = Runner::multi_objective(problem)
            .max_iterations(s.iterations)
            .seed(self.seed)
            .observer(&mut obs)
            .run(nsga);
        if self.interrupted() {
            return Ok(None);
        }
        let rep = match res {
            Ok(r) => r,
            Err(e) => return self.failed(e),
        };
        let front: Vec<FrontPoint> = rep
            .front
            .iter()
            .map(|p| FrontPoint {
                run,
                x: p.x.clone(),
                values: self.values(&p.x),
                e_f: p.objectives[0],
                e_w: p.objectives[1],
            })
            .collect();
        let Some(b) = front
            .iter()
            .min_by(|a, b| (a.e_f + a.e_w).total_cmp(&(b.e_f + b.e_w)))
        else {
            return Err(TuningError::EmptyFront { run });
        };
        Ok(Some(Outcome::Done(FidelityRun {
            algo: self.method,
            run,
            seed: self.seed,
            x: b.x.clone(),
            values: b.values.clone(),
            fitness: b.e_f + b.e_w,
            e_f: b.e_f,
            e_w: b.e_w,
            evaluations: rep.evaluations,
            cache_hits: 0,
            rejections: rep.rejections,
            iterations: rep.generations,
            seconds: self.start.elapsed().as_secs_f64(),
            convergence,
            front: Some(front),
        })))
    }

    /// A GA or BOA run of `J = e_f + e_ω`; its best scored again for the split into the two
    /// objectives.
    fn single(self, s: &StudySettings, cache: Option<&Arc<EvalCache>>) -> OneResult {
        let (run, problem, method) = (self.run, self.problem, self.method);
        let mut convergence = Vec::new();
        let observer = &mut *self.observer;
        let mut obs = |info: &IterationInfo<'_>| {
            convergence.push(Convergence {
                iteration: info.iteration,
                best: fin(info.best_fitness),
                mean: fin(info.mean_fitness),
                front_size: None,
                hypervolume: None,
            });
            observer.event(run, RunEvent::Iteration(info));
        };
        let mut runner = Runner::new(problem).seed(self.seed).observer(&mut obs);
        if let Some(c) = cache {
            runner = runner.cache(c.clone());
        }
        let res = if method == Method::Ga {
            runner
                .max_iterations(s.iterations)
                .stall(Stall::default())
                .run(Ga::new(s.population).operators(GaOperators::Auto))
        } else {
            runner
                .max_evaluations(s.candidate_budget())
                .run(crate::study::study_boa(s.population))
        };
        if self.interrupted() {
            return Ok(None);
        }
        let rep = match res {
            Ok(r) => r,
            Err(e) => return self.failed(e),
        };
        // The split of the best fitness into its two objectives (one more candidate).
        let sc = problem.score(&rep.best_point)?;
        if self.interrupted() {
            return Ok(None);
        }
        if !sc.accepted() {
            return Err(TuningError::NotDeterministic {
                method: method.label(),
                run,
                reason: sc.rejected.unwrap_or_default(),
            });
        }
        Ok(Some(Outcome::Done(FidelityRun {
            algo: method,
            run,
            seed: self.seed,
            x: rep.best_point.clone(),
            values: self.values(&rep.best_point),
            fitness: rep.best_fitness,
            e_f: sc.e_f,
            e_w: sc.e_w,
            evaluations: rep.evaluations,
            cache_hits: rep.cache_hits,
            rejections: rep.rejections,
            iterations: rep.iterations,
            seconds: self.start.elapsed().as_secs_f64(),
            convergence,
            front: None,
        })))
    }
}

/// Run `run` of `method` (BOA, GA or NSGA-II) on `problem` with the budget `s`, reporting to
/// `observer`; `cache` is shared by the runs (only when every parameter is an integer);
/// `reference` is NSGA-II's hypervolume reference point.
///
/// Returns `None` if `interrupt` was set during the run (the run is discarded), a
/// [`FailedFidelityRun`] if the optimiser found no accepted candidate.
///
/// # Errors
/// [`TuningError::InvalidSetting`] for [`Method::Tae`]; an optimiser error other than a run's
/// own failure; [`TuningError::NotDeterministic`] if the best point is rejected when scored
/// again; [`TuningError::EmptyFront`].
#[allow(clippy::too_many_arguments)]
pub fn run_one(
    problem: &FidelityProblem,
    method: Method,
    run: usize,
    s: &StudySettings,
    cache: Option<&Arc<EvalCache>>,
    reference: &[f64],
    observer: &mut dyn RunObserver<FidelityRun, FailedFidelityRun>,
    interrupt: &AtomicBool,
) -> Result<Option<FidelityOutcome>, TuningError> {
    if method == Method::Tae {
        return Err(TuningError::InvalidSetting {
            field: "algo",
            value: "tae".into(),
            reason: "the fidelity targets are tuned with boa, ga or nsga2".into(),
        });
    }
    let one = OneRun {
        problem,
        method,
        run,
        seed: seed(method, s, run),
        start: Instant::now(),
        observer,
        interrupt,
    };
    one.observer.event(run, RunEvent::Started);
    if method == Method::Nsga2 {
        one.nsga2(s, reference)
    } else {
        one.single(s, cache)
    }
}

/// The runs `0..runs` of `method` on `problem` that `ledger` holds no outcome of, in order
/// ([`run_one`], [`Ledger::run_missing`]): after each, `on_run` gets the ledger. Returns
/// `false` if interrupted.
///
/// # Errors
/// As [`run_one`], and `on_run`'s.
#[allow(clippy::too_many_arguments)]
pub fn run_missing<E: From<TuningError>>(
    problem: &FidelityProblem,
    method: Method,
    runs: usize,
    s: &StudySettings,
    cache: Option<&Arc<EvalCache>>,
    reference: &[f64],
    interrupt: &AtomicBool,
    ledger: &mut FidelityLedger,
    observer: &mut dyn RunObserver<FidelityRun, FailedFidelityRun>,
    on_run: &mut dyn FnMut(&FidelityLedger) -> Result<(), E>,
) -> Result<bool, E> {
    let keys: Vec<usize> = (0..runs).collect();
    ledger.run_missing(
        &keys,
        |run, obs| run_one(problem, method, run, s, cache, reference, obs, interrupt),
        observer,
        on_run,
    )
}

/// Score one fixed candidate on `drives`, normalised by the settings' washout as the tuning
/// is.
///
/// # Errors
/// The candidate cannot be run ([`FidelityProblem::new`], [`FidelityProblem::score`]).
pub fn score_candidate(
    c: &Candidate,
    drives: &[ChannelDrive],
    s: FidelitySettings,
) -> Result<Score, TuningError> {
    // A parameter set to the value the candidate already has.
    let (name, v) = match c {
        Candidate::Mpc(cfg) => ("weights.f_hat", cfg.weights.f_hat),
        Candidate::Washout { washout, .. } => ("tilt.rate_max", washout.tilt.rate_max),
    };
    let p = FidelityProblem::new(
        c.clone(),
        vec![Param::linear(name, v, v)],
        drives.to_vec(),
        s,
    )?;
    p.score(&[v])
}

/// The washouts a fidelity tuning is judged against, scored on its drives.
#[derive(Clone, Debug)]
pub struct Baselines {
    /// The default washout on the tuned channel and platform.
    pub default_washout: Score,
    /// The `--washout-config` washout (an MPC tuning's), on the tuned channel and platform.
    pub tuned_washout: Option<Score>,
}

impl Baselines {
    /// Score the default washout and `tuned` (if any) on `drives`, on the channel and platform
    /// of the tuning's `base` ([`Candidate::washout_platform`]: where its normaliser runs them).
    ///
    /// # Errors
    /// As [`score_candidate`].
    pub fn score(
        base: &Candidate,
        tuned: Option<&WashoutConfig>,
        drives: &[ChannelDrive],
        s: FidelitySettings,
    ) -> Result<Self, TuningError> {
        let (channel, platform) = (base.channel(), base.washout_platform());
        let on = |w: &WashoutConfig| Candidate::Washout {
            washout: WashoutConfig { channel, ..*w },
            platform: platform.clone(),
        };
        let default_washout = score_candidate(&on(&WashoutConfig::default()), drives, s)?;
        let tuned_washout = match tuned {
            Some(w) => Some(score_candidate(&on(w), drives, s)?),
            None => None,
        };
        Ok(Self {
            default_washout,
            tuned_washout,
        })
    }

    /// NSGA-II's hypervolume reference point: twice the default washout's objectives
    /// (`e_ω` at least 1; 1 if the washout is rejected, e.g. it needs the safety envelope in a
    /// 6-DoF channel's box, so that the point stays finite).
    pub fn reference(&self) -> [f64; 2] {
        let e_w = Some(self.default_washout.e_w).filter(|e| e.is_finite());
        [2.0, 2.0 * e_w.unwrap_or(1.0).max(1.0)]
    }
}

/// The base configuration's score, if it is worth reporting: an MPC's always, a washout's
/// unless it is the default one (whose score is [`Baselines::default_washout`]).
///
/// # Errors
/// As [`score_candidate`].
pub fn base_score(
    base: &Candidate,
    drives: &[ChannelDrive],
    s: FidelitySettings,
) -> Result<Option<Score>, TuningError> {
    match base {
        Candidate::Washout { washout, .. } if *washout == WashoutConfig::default() => Ok(None),
        _ => score_candidate(base, drives, s).map(Some),
    }
}

/// A score in `best.json` (`null` for the infinite objectives of a rejected candidate).
#[derive(Clone, Debug, Serialize)]
pub struct ScoreReport<'a> {
    /// Whether the candidate was accepted.
    pub accepted: bool,
    /// Why it was rejected.
    pub rejected: &'a Option<String>,
    /// `J`.
    pub fitness: Option<f64>,
    /// `e_f`.
    pub e_f: Option<f64>,
    /// `e_ω`.
    pub e_w: Option<f64>,
    /// The worst normalised error.
    pub worst: Option<f64>,
    /// Per drive.
    pub drives: &'a [DriveScore],
}

impl<'a> ScoreReport<'a> {
    /// The report of `s`.
    pub fn of(s: &'a Score) -> Self {
        Self {
            accepted: s.accepted(),
            rejected: &s.rejected,
            fitness: fin(s.fitness()),
            e_f: fin(s.e_f),
            e_w: fin(s.e_w),
            worst: fin(s.worst),
            drives: &s.drives,
        }
    }
}

/// A training drive in `best.json`.
#[derive(Clone, Debug, Serialize)]
pub struct DriveReport {
    /// The drive's name.
    pub name: String,
    /// Its file (`None`: built in).
    pub file: Option<String>,
    /// Its split (`training`, `validation`, `builtin`, …).
    pub split: &'static str,
    /// Samples.
    pub samples: usize,
    /// Duration (s).
    pub duration_s: f64,
    /// The normalising washout's specific-force error `E_f`.
    pub washout_rmse_f_hat: f64,
    /// The normalising washout's pitch-rate error `E_ω`.
    pub washout_rmse_w_hat: f64,
}

/// Where a drive came from: its file (`None`: built in) and split name.
pub type DriveSource = (Option<String>, &'static str);

/// The best candidate in the final `best.json`.
#[derive(Clone, Debug, Serialize)]
pub struct BestReport<'a> {
    /// The run that found it.
    pub run: usize,
    /// Its search coordinates.
    pub x: &'a [f64],
    /// Its parameter values by name.
    pub values: BTreeMap<String, f64>,
    /// Its score.
    pub score: ScoreReport<'a>,
    /// The file of its configuration (`best.toml`).
    pub toml: &'static str,
}

/// What the final `best.json` adds: the base's score, the best candidate, NSGA-II's merged
/// front.
#[derive(Clone, Debug, Serialize)]
pub struct FidelityResult<'a> {
    /// The base configuration's score ([`base_score`]).
    pub base: Option<ScoreReport<'a>>,
    /// The best candidate (`None`: no run completed).
    pub best: Option<BestReport<'a>>,
    /// NSGA-II: the merged front.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pareto: Option<&'a [FrontPoint]>,
}

/// `best.json` of a fidelity tuning, written after every run (`complete` false, no
/// [`FidelityResult`]) and at the end.
#[derive(Clone, Debug, Serialize)]
pub struct FidelityReport<'a> {
    /// Every run has an outcome and the result is in.
    pub complete: bool,
    /// `tune`.
    pub command: &'static str,
    /// The targets.
    pub tune: &'a [Target],
    /// The method.
    pub algo: Method,
    /// Runs asked for.
    pub runs_requested: usize,
    /// Runs completed.
    pub runs_completed: usize,
    /// Runs failed.
    pub runs_failed: usize,
    /// The budget.
    pub budget: &'a StudySettings,
    /// `λ`.
    pub lambda_above: f64,
    /// The objective, as a formula.
    pub objective: &'static str,
    /// The margin of [`Objective::Worst`].
    pub margin: f64,
    /// The error measure, in words.
    pub error: &'static str,
    /// The normalising washout, in words.
    pub normalised_by: &'static str,
    /// The searched variables.
    pub params: &'a [Param],
    /// The training drives.
    pub drives: &'a [DriveReport],
    /// NSGA-II's hypervolume reference point.
    pub hypervolume_reference: [f64; 2],
    /// The default washout's score.
    pub washout_default: ScoreReport<'a>,
    /// The `--washout-config` washout's score.
    pub washout_tuned: Option<ScoreReport<'a>>,
    /// Objective calls of the completed runs.
    pub evaluations: usize,
    /// Wall time so far (s).
    pub wall_seconds: f64,
    /// The completed runs.
    pub runs: Vec<&'a FidelityRun>,
    /// The failed runs.
    pub failed: Vec<&'a FailedFidelityRun>,
    /// The `resume` record ([`resume_key`]).
    pub resume: &'a serde_json::Value,
    /// The result (the final report only).
    #[serde(flatten)]
    pub result: Option<FidelityResult<'a>>,
}

/// The objective of `fs`, as a formula.
fn objective_text(fs: &FidelitySettings) -> &'static str {
    match fs.objective {
        Objective::Sum => {
            "J = e_f + e_w; e_f = mean_d E_f/E_f(washout), e_w = mean_d E_w/E_w(washout) + lambda * mean_d T_above/T (mca_tuning::fidelity)"
        }
        Objective::Worst => {
            "J = max_d max(E_f/E_f(washout) + margin, E_w/E_w(washout) + margin + lambda * T_above/T, 1 + dCC_f, 1 + dCC_w) (mca_tuning::fidelity, Objective::Worst)"
        }
        Objective::WorstMean => {
            "J = (max_d s(d) + mean_d s(d)) / 2; s(d) = max(E_f/E_f(washout) + margin, E_w/E_w(washout) + margin + lambda * T_above/T, 1 + dCC_f, 1 + dCC_w) (mca_tuning::fidelity, Objective::WorstMean)"
        }
    }
}

/// The error measure of `fs`, in words.
fn error_text(fs: &FidelitySettings) -> &'static str {
    match fs.error {
        ErrorMeasure::Rmse => "E = RMSE",
        ErrorMeasure::Perceptual => {
            "E = perceptual RMS (errors below the perception threshold weighted 0.25; mca_cueing::metrics::perceptual_error)"
        }
    }
}

/// The washout `fs` normalises by, in words.
fn normalised_by_text(fs: &FidelitySettings) -> &'static str {
    match (fs.normalise_by.is_some(), fs.best_of_default) {
        (false, _) => "the default washout",
        (true, false) => "the --washout-config washout",
        (true, true) => {
            "per drive and sensation the better of the default and the --washout-config washout"
        }
    }
}

/// A fidelity tuning's fixed parts, for its reports.
#[derive(Clone, Debug)]
pub struct Experiment<'a> {
    /// The targets.
    pub targets: &'a [Target],
    /// The method.
    pub method: Method,
    /// Runs asked for.
    pub runs: usize,
    /// The budget.
    pub settings: &'a StudySettings,
    /// The problem.
    pub problem: &'a FidelityProblem,
    /// The objective's settings.
    pub fidelity: FidelitySettings,
    /// The training drives ([`Experiment::drives`]).
    pub drives: Vec<DriveReport>,
    /// The washouts' scores.
    pub baselines: &'a Baselines,
    /// The `resume` record.
    pub key: &'a serde_json::Value,
}

impl Experiment<'_> {
    /// The drive reports of `problem`'s drives, from `sources` (one per drive, in order).
    pub fn drives(problem: &FidelityProblem, sources: &[DriveSource]) -> Vec<DriveReport> {
        problem
            .drives()
            .iter()
            .zip(problem.baseline())
            .zip(sources)
            .map(|((d, b), (file, split))| DriveReport {
                name: d.name().to_string(),
                file: file.clone(),
                split,
                samples: d.len(),
                duration_s: d.duration(),
                washout_rmse_f_hat: b.0,
                washout_rmse_w_hat: b.1,
            })
            .collect()
    }

    /// `best.json` for `ledger` after `wall_seconds`.
    pub fn report<'b>(
        &'b self,
        ledger: &'b FidelityLedger,
        complete: bool,
        wall_seconds: f64,
        result: Option<FidelityResult<'b>>,
    ) -> FidelityReport<'b> {
        let fs = &self.fidelity;
        FidelityReport {
            complete,
            command: "tune",
            tune: self.targets,
            algo: self.method,
            runs_requested: self.runs,
            runs_completed: ledger.done().count(),
            runs_failed: ledger.failed().count(),
            budget: self.settings,
            lambda_above: fs.lambda_above,
            objective: objective_text(fs),
            margin: fs.margin,
            error: error_text(fs),
            normalised_by: normalised_by_text(fs),
            params: self.problem.params(),
            drives: &self.drives,
            hypervolume_reference: self.baselines.reference(),
            washout_default: ScoreReport::of(&self.baselines.default_washout),
            washout_tuned: self.baselines.tuned_washout.as_ref().map(ScoreReport::of),
            evaluations: ledger.done().map(|r| r.evaluations).sum(),
            wall_seconds,
            runs: ledger.done().collect(),
            failed: ledger.failed().collect(),
            resume: self.key,
            result,
        }
    }

    /// The best candidate's entry of the final report: point `x` of run `run`, scored `score`.
    pub fn best<'b>(&self, run: usize, x: &'b [f64], score: &'b Score) -> BestReport<'b> {
        BestReport {
            run,
            x,
            values: self
                .problem
                .params()
                .iter()
                .zip(x)
                .map(|(p, &xi)| (p.name.clone(), p.value(xi)))
                .collect(),
            score: ScoreReport::of(score),
            toml: "best.toml",
        }
    }
}

/// A training drive in the `resume` record.
#[derive(Debug, Serialize)]
struct KeyDrive<'a> {
    name: &'a str,
    samples: usize,
    fingerprint: String,
}

/// The `resume` record of a fidelity tuning.
#[derive(Debug, Serialize)]
struct FidelityKey<'a> {
    command: &'static str,
    tune: &'a [Target],
    algo: Method,
    population: usize,
    iterations: usize,
    seed: u64,
    lambda_above: f64,
    objective: Objective,
    span: Option<f64>,
    params: &'a [Param],
    base: String,
    drives: Vec<KeyDrive<'a>>,
    // Only when set, so that the record of a run without them is what it was before they
    // existed.
    #[serde(skip_serializing_if = "Option::is_none")]
    margin: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<ErrorMeasure>,
    #[serde(skip_serializing_if = "Option::is_none")]
    normalise_by: Option<&'static str>,
    /// A washout base's platform where it is not its channel's preset (its TOML does not say).
    #[serde(skip_serializing_if = "Option::is_none")]
    washout_platform: Option<PlatformConfig>,
}

/// The `resume` record of a fidelity tuning: everything that must be equal for a resumed
/// tuning to continue the recorded runs (targets, method, budget, objective, `span`, the
/// searched ranges, the base configuration and a washout's platform, each drive's samples).
///
/// # Errors
/// Only if the record does not serialise (it always does).
#[allow(clippy::too_many_arguments)]
pub fn resume_key(
    targets: &[Target],
    method: Method,
    s: &StudySettings,
    fs: &FidelitySettings,
    span: Option<f64>,
    params: &[Param],
    base: &Candidate,
    drives: &[ChannelDrive],
) -> Result<serde_json::Value, TuningError> {
    resume::through_text(&FidelityKey {
        command: "tune",
        tune: targets,
        algo: method,
        population: s.population,
        iterations: s.iterations,
        seed: s.base_seed,
        lambda_above: fs.lambda_above,
        objective: fs.objective,
        span,
        params,
        base: base.to_toml_string(),
        drives: drives
            .iter()
            .map(|d| KeyDrive {
                name: d.name(),
                samples: d.len(),
                fingerprint: ledger::fingerprint(d),
            })
            .collect(),
        margin: (fs.margin != 0.0).then_some(fs.margin),
        error: (fs.error != ErrorMeasure::Rmse).then_some(fs.error),
        normalise_by: match (fs.normalise_by.is_some(), fs.best_of_default) {
            (false, _) => None,
            (true, false) => Some("tuned"),
            (true, true) => Some("both"),
        },
        washout_platform: match base {
            Candidate::Washout { platform, .. } => platform
                .clone()
                .filter(|p| *p != PlatformConfig::preset(base.channel())),
            Candidate::Mpc(_) => None,
        },
    })
}
