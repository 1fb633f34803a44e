//! What a tuning's progress display says: the totals of the finished runs ([`Tally`]) and the
//! message and position of each event of the runs of a horizon tuning or study
//! ([`Tally::iteration`], [`Tally::finished`], …) and of a fidelity tuning
//! ([`fidelity_event`], [`fidelity_outcome`]), and the observers of the runs that keep those
//! totals and send them to a [`ProgressView`] ([`HorizonProgress`], [`FidelityProgress`]). The
//! caller draws them (a bar, plain lines).
//!
//! ```
//! use mca_tuning::progress::{Tally, fmt_best};
//!
//! let tally = Tally::new();
//! assert_eq!(fmt_best(f64::INFINITY), "—");
//! assert_eq!(tally.started("GA 1/2"), "| GA 1/2: initial population | 0 evals, 0 cache hits | best —");
//! ```

use crate::fidelity_runs::{FailedFidelityRun, FidelityRun};
use crate::ledger::{FailedRun, Outcome, RunEvent, RunObserver};
use crate::study::{Algo, Method, RunRecord, StudySettings};
use mca_metaheuristics::IterationInfo;

/// A fitness for a progress line: four decimals, `—` before any finite value.
pub fn fmt_best(b: f64) -> String {
    if b.is_finite() {
        format!("{b:.4}")
    } else {
        "—".into()
    }
}

/// The totals of the finished runs of a set of horizon runs: the candidates they planned
/// (`done`, the position at which the running run starts), their objective calls, cache hits
/// and the best fitness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tally {
    /// Candidates planned by the runs that ended (completed or failed).
    pub done: u64,
    /// Objective calls of the runs that ended.
    pub evaluations: usize,
    /// Cache hits of the runs that ended.
    pub hits: usize,
    /// The best fitness of the completed runs (`∞` before any).
    pub best: f64,
}

impl Default for Tally {
    fn default() -> Self {
        Self::new()
    }
}

impl Tally {
    /// Nothing finished yet.
    pub fn new() -> Self {
        Self {
            done: 0,
            evaluations: 0,
            hits: 0,
            best: f64::INFINITY,
        }
    }

    /// The message while run `label` (e.g. `"GA 3/10"`) evaluates its initial population.
    pub fn started(&self, label: &str) -> String {
        format!(
            "| {label}: initial population | {} evals, {} cache hits | best {}",
            self.evaluations,
            self.hits,
            fmt_best(self.best)
        )
    }

    /// The position and message after an iteration of run `label`: the candidates of the
    /// finished runs and this one's, the totals with this run's, the best so far.
    pub fn iteration(&self, label: &str, info: &IterationInfo<'_>) -> (u64, String) {
        let (ev, hits) = (
            self.evaluations + info.evaluations,
            self.hits + info.cache_hits,
        );
        let position = self.done + (info.evaluations + info.cache_hits) as u64;
        let best = self.best.min(info.best_fitness);
        let message = format!(
            "| {label} it {} | {ev} evals, {hits} cache hits | best {}",
            info.iteration,
            fmt_best(best)
        );
        (position, message)
    }

    /// Count the completed run `rec`, which planned `planned` candidates; the line that says it.
    pub fn finished(&mut self, rec: &RunRecord, planned: u64) -> String {
        self.done += planned;
        self.evaluations += rec.evaluations;
        self.hits += rec.cache_hits;
        self.best = self.best.min(rec.fitness);
        format!(
            "{} run {}: Np = {}, Nc = {}, J = {:.4} (J_MCA {:.4}, J_com {:.1}), {} evals, {} \
             hits, {:.1} s",
            rec.algo.as_str().to_uppercase(),
            rec.run,
            rec.np,
            rec.nc,
            rec.fitness,
            rec.j_mca,
            rec.j_com,
            rec.evaluations,
            rec.cache_hits,
            rec.seconds
        )
    }

    /// Count the failed run `f`, which planned `planned` candidates; the warning that says it.
    pub fn failed(&mut self, f: &FailedRun, planned: u64) -> String {
        self.done += planned;
        self.evaluations += f.evaluations;
        self.hits += f.cache_hits;
        format!(
            "warning: {} run {} (seed {}) failed: {}; continuing with the other runs",
            f.algo.as_str().to_uppercase(),
            f.run,
            f.seed,
            f.reason
        )
    }
}

/// The position within the run and the message of an event of fidelity run `run` (0-based) of
/// `runs` with `method`: an NSGA-II generation's best `J` is the smallest `e_f + e_w` on its
/// front.
pub fn fidelity_event(
    method: Method,
    run: usize,
    runs: usize,
    event: RunEvent<'_>,
) -> (u64, String) {
    let tag = format!("{} {}/{}", method.label(), run + 1, runs);
    match event {
        RunEvent::Started => (0, format!("| {tag}: initial population")),
        RunEvent::Generation(g) => {
            let best = g
                .front_objectives
                .chunks(2)
                .map(|o| o[0] + o[1])
                .fold(f64::INFINITY, f64::min);
            (
                g.record.evaluations as u64,
                format!(
                    "| {tag} gen {} | {} evals, {} rejected | front {}, best J {}",
                    g.record.generation,
                    g.record.evaluations,
                    g.record.rejections,
                    g.record.front_size,
                    fmt_best(best)
                ),
            )
        }
        RunEvent::Iteration(info) => (
            (info.evaluations + info.cache_hits) as u64,
            format!(
                "| {tag} it {} | {} evals, {} rejected | best J {}",
                info.iteration,
                info.evaluations,
                info.rejections,
                fmt_best(info.best_fitness)
            ),
        ),
    }
}

/// The line that says how a fidelity run of `method` ended: its front or its score, or why it
/// failed.
pub fn fidelity_outcome(
    method: Method,
    outcome: &Outcome<FidelityRun, FailedFidelityRun>,
) -> String {
    let name = method.label();
    match outcome {
        Outcome::Done(r) => match &r.front {
            Some(f) => format!(
                "{name} run {} (seed {}): front of {} points, best J = {:.4} (e_f {:.4}, e_w \
                 {:.4}), {} evals, {} rejected, {:.1} s",
                r.run,
                r.seed,
                f.len(),
                r.fitness,
                r.e_f,
                r.e_w,
                r.evaluations,
                r.rejections,
                r.seconds
            ),
            None => format!(
                "{name} run {} (seed {}): J = {:.4} (e_f {:.4}, e_w {:.4}), {} evals, {} \
                 rejected, {:.1} s",
                r.run, r.seed, r.fitness, r.e_f, r.e_w, r.evaluations, r.rejections, r.seconds
            ),
        },
        Outcome::Failed(f) => format!(
            "warning: {name} run {} (seed {}) failed: {}; continuing with the other runs",
            f.run, f.seed, f.reason
        ),
    }
}

/// Where the progress of a set of runs is drawn: a position among all their candidates, a
/// message beside it, and lines above it.
pub trait ProgressView {
    /// Candidates done so far, of every run.
    fn position(&mut self, position: u64);
    /// The message beside the position.
    fn message(&mut self, message: String);
    /// A line printed above (a run ended).
    fn line(&mut self, text: String);
}

/// The progress of the runs of a horizon tuning or a study (`runs` per algorithm, for the
/// labels `GA 3/10`), with the [`Tally`] of the finished ones, on a [`ProgressView`].
pub struct HorizonProgress<'a, V: ?Sized> {
    view: &'a mut V,
    runs: usize,
    settings: &'a StudySettings,
    tally: Tally,
}

impl<'a, V: ProgressView + ?Sized> HorizonProgress<'a, V> {
    /// Nothing finished yet; `settings` gives the candidates each run plans.
    pub fn new(view: &'a mut V, runs: usize, settings: &'a StudySettings) -> Self {
        Self {
            view,
            runs,
            settings,
            tally: Tally::new(),
        }
    }

    /// The totals of the runs finished so far.
    pub fn tally(&self) -> &Tally {
        &self.tally
    }
}

impl<V: ProgressView + ?Sized> RunObserver<RunRecord, FailedRun> for HorizonProgress<'_, V> {
    fn event(&mut self, (algo, run): (Algo, usize), event: RunEvent<'_>) {
        let label = format!("{} {}/{}", algo.as_str().to_uppercase(), run + 1, self.runs);
        match event {
            RunEvent::Started => self.view.message(self.tally.started(&label)),
            RunEvent::Iteration(info) => {
                let (position, message) = self.tally.iteration(&label, info);
                self.view.position(position);
                self.view.message(message);
            }
            RunEvent::Generation(_) => {}
        }
    }

    fn outcome(&mut self, outcome: &Outcome<RunRecord, FailedRun>) {
        let text = match outcome {
            Outcome::Done(rec) => self
                .tally
                .finished(rec, self.settings.planned_candidates(rec.algo)),
            Outcome::Failed(f) => self
                .tally
                .failed(f, self.settings.planned_candidates(f.algo)),
        };
        self.view.position(self.tally.done);
        self.view.line(text);
    }
}

/// The progress of a fidelity tuning's `runs` runs of `method`, each planning `planned`
/// candidates, on a [`ProgressView`] ([`fidelity_event`], [`fidelity_outcome`]).
pub struct FidelityProgress<'a, V: ?Sized> {
    view: &'a mut V,
    method: Method,
    runs: usize,
    planned: u64,
    /// Candidates planned by the runs that ended.
    done: u64,
}

impl<'a, V: ProgressView + ?Sized> FidelityProgress<'a, V> {
    /// Nothing finished yet.
    pub fn new(view: &'a mut V, method: Method, runs: usize, planned: u64) -> Self {
        Self {
            view,
            method,
            runs,
            planned,
            done: 0,
        }
    }
}

impl<V: ProgressView + ?Sized> RunObserver<FidelityRun, FailedFidelityRun>
    for FidelityProgress<'_, V>
{
    fn event(&mut self, run: usize, event: RunEvent<'_>) {
        let (position, message) = fidelity_event(self.method, run, self.runs, event);
        self.view.position(self.done + position);
        self.view.message(message);
    }

    fn outcome(&mut self, outcome: &Outcome<FidelityRun, FailedFidelityRun>) {
        let text = fidelity_outcome(self.method, outcome);
        self.done += self.planned;
        self.view.position(self.done);
        self.view.line(text);
    }
}
