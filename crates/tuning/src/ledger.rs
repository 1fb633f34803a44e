//! The bookkeeping of a resumable experiment: which seeded runs have an outcome (completed or
//! failed), in the order the outputs list them, so that a resumed experiment runs only the
//! others.
//!
//! One [`Ledger`] serves the horizon tuning and the study ([`HorizonLedger`]: runs keyed by
//! `(Algo, run)`, the trial-and-error run first, then run by run the GA before the BOA) and any
//! other experiment whose records implement [`Entry`] (the fidelity tuning: keyed by run
//! number). A run's own failure — no feasible candidate — is an outcome like a completed run
//! ([`own_failure`] tells it from a set-up error that every run would share). A resumed
//! experiment must be the same one: [`fingerprint`] identifies a drive's samples, and
//! [`differences`] names what changed between a recorded resume record and today's.
//!
//! ```
//! use mca_tuning::ledger::{Entry, Ledger, Outcome};
//!
//! #[derive(Clone, Debug, PartialEq)]
//! struct Run(usize);
//! impl Entry for Run {
//!     type Key = usize;
//!     type Order = usize;
//!     fn key(&self) -> usize { self.0 }
//!     fn order(key: usize) -> usize { key }
//! }
//! let mut l: Ledger<Run, Run> = Ledger::from_parts(vec![Run(2), Run(0)], vec![]);
//! l.push(Outcome::Failed(Run(1)));
//! assert!(l.has(1) && !l.has(3));
//! assert_eq!(l.done().map(|r| r.0).collect::<Vec<_>>(), [0, 2]);
//! ```

use crate::TuningError;
use crate::study::{Algo, RunRecord};
use mca_metaheuristics::{GenerationInfo, IterationInfo};
use serde::{Deserialize, Serialize};

/// A record of one run in a [`Ledger`]: the key that identifies the run and its place in the
/// outputs.
pub trait Entry {
    /// What identifies a run (e.g. `(Algo, run)`, or the run number).
    type Key: Copy + PartialEq;
    /// The output order of the runs (ascending).
    type Order: Ord;
    /// The run this record is of.
    fn key(&self) -> Self::Key;
    /// The place of run `key` in the outputs.
    fn order(key: Self::Key) -> Self::Order;
}

/// The outcome of one seeded run.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome<D, F> {
    /// It completed with a best point.
    Done(D),
    /// It failed (no feasible candidate); recorded with its reason, the other runs go on.
    Failed(F),
}

impl<D: Entry, F: Entry<Key = D::Key>> Outcome<D, F> {
    /// The run it is the outcome of.
    pub fn key(&self) -> D::Key {
        match self {
            Outcome::Done(d) => d.key(),
            Outcome::Failed(f) => f.key(),
        }
    }
}

/// The runs of an experiment so far, at most one outcome per run, in output order.
#[derive(Clone, Debug)]
pub struct Ledger<D, F> {
    outcomes: Vec<Outcome<D, F>>,
}

impl<D, F> Default for Ledger<D, F> {
    fn default() -> Self {
        Self {
            outcomes: Vec::new(),
        }
    }
}

impl<D: Entry, F: Entry<Key = D::Key>> Ledger<D, F> {
    /// From recorded completed and failed runs (a resumed directory); a run recorded twice
    /// keeps its last record (the failed ones after the completed ones).
    pub fn from_parts(done: Vec<D>, failed: Vec<F>) -> Self {
        let mut l = Self::default();
        for d in done {
            l.push(Outcome::Done(d));
        }
        for f in failed {
            l.push(Outcome::Failed(f));
        }
        l
    }

    /// Add an outcome, replacing the one of the same run.
    pub fn push(&mut self, o: Outcome<D, F>) {
        let k = o.key();
        self.outcomes.retain(|x| x.key() != k);
        self.outcomes.push(o);
        // Stable: runs of equal order keep the order they came in.
        self.outcomes.sort_by_key(|o| D::order(o.key()));
    }

    /// Whether run `key` has an outcome.
    pub fn has(&self, key: D::Key) -> bool {
        self.outcomes.iter().any(|o| o.key() == key)
    }

    /// Every outcome, in output order.
    pub fn outcomes(&self) -> &[Outcome<D, F>] {
        &self.outcomes
    }

    /// The completed runs, in output order.
    pub fn done(&self) -> impl Iterator<Item = &D> {
        self.outcomes.iter().filter_map(|o| match o {
            Outcome::Done(d) => Some(d),
            Outcome::Failed(_) => None,
        })
    }

    /// The failed runs, in output order.
    pub fn failed(&self) -> impl Iterator<Item = &F> {
        self.outcomes.iter().filter_map(|o| match o {
            Outcome::Failed(f) => Some(f),
            Outcome::Done(_) => None,
        })
    }
}

/// What a run reports while it runs (for a progress display).
#[derive(Clone, Copy, Debug)]
pub enum RunEvent<'a> {
    /// The run starts (before its initial population is evaluated).
    Started,
    /// An iteration of a single-objective run (GA, BOA) ended.
    Iteration(&'a IterationInfo<'a>),
    /// A generation of an NSGA-II run ended.
    Generation(&'a GenerationInfo<'a>),
}

/// Watches the runs of an experiment: each run's progress and outcome (e.g. a progress bar).
/// Both methods do nothing by default.
pub trait RunObserver<D: Entry, F> {
    /// Run `run` reports progress.
    fn event(&mut self, run: D::Key, event: RunEvent<'_>) {
        let _ = (run, event);
    }
    /// A run ended with `outcome` (before it is added to the ledger).
    fn outcome(&mut self, outcome: &Outcome<D, F>) {
        let _ = outcome;
    }
}

/// An observer that watches nothing.
impl<D: Entry, F> RunObserver<D, F> for () {}

impl<D: Entry, F: Entry<Key = D::Key>> Ledger<D, F> {
    /// What an interrupted experiment of `runs` runs in `out` leaves (`state`: its state file,
    /// e.g. `best.json`): nothing, or the runs recorded and how to continue them.
    pub fn interrupted_message(&self, runs: usize, out: &std::path::Path, state: &str) -> String {
        let n = self.outcomes().len();
        if n == 0 {
            return format!(
                "interrupted before any run completed; nothing written to {}",
                out.display()
            );
        }
        format!(
            "interrupted after {n} of {runs} runs ({} failed); the completed runs are in {} \
             ({state}: \"complete\": false); continue them with --resume",
            self.failed().count(),
            out.display()
        )
    }
}

impl<D: Entry, F: Entry<Key = D::Key>> Ledger<D, F> {
    /// Run, in the order given, each run of `keys` that has no outcome yet: `run(key,
    /// observer)` returns its outcome, or `None` if the experiment was interrupted during it
    /// (the run is discarded and no further run is started). Each outcome is shown to
    /// `observer`, recorded, and then `on_run` is called with the ledger (e.g. to write the
    /// results so far).
    ///
    /// Returns `true` if every run of `keys` has an outcome, `false` after an interrupt. A
    /// resumed experiment (a ledger rebuilt from the recorded outcomes) thus runs only the
    /// missing runs and ends with the same ledger as one never interrupted, provided each run
    /// depends only on its key.
    ///
    /// # Errors
    /// The first error of `run` (a set-up error every run would share: the experiment stops)
    /// or of `on_run`.
    pub fn run_missing<E: From<TuningError>>(
        &mut self,
        keys: &[D::Key],
        mut run: impl FnMut(
            D::Key,
            &mut dyn RunObserver<D, F>,
        ) -> Result<Option<Outcome<D, F>>, TuningError>,
        observer: &mut dyn RunObserver<D, F>,
        on_run: &mut dyn FnMut(&Self) -> Result<(), E>,
    ) -> Result<bool, E> {
        for &key in keys {
            if self.has(key) {
                continue;
            }
            let Some(outcome) = run(key, &mut *observer)? else {
                return Ok(false);
            };
            observer.outcome(&outcome);
            self.push(outcome);
            on_run(self)?;
        }
        Ok(true)
    }
}

/// A seeded horizon-tuning run that produced no result: it found no feasible candidate (every
/// candidate rejected, or no feasible initial point).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailedRun {
    /// Which method.
    pub algo: Algo,
    /// Run number (0-based).
    pub run: usize,
    /// Seed.
    pub seed: u64,
    /// Objective calls made before it gave up.
    pub evaluations: usize,
    /// Cache hits.
    pub cache_hits: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Why (the optimiser's error).
    pub reason: String,
}

impl FailedRun {
    /// The run as a message names it: `ga run 2`.
    pub fn label(&self) -> String {
        format!("{} run {}", self.algo.as_str(), self.run)
    }
}

/// The output order of the horizon runs: trial and error, then run by run the GA before the
/// BOA.
fn horizon_order((algo, run): (Algo, usize)) -> (u8, usize, u8) {
    match algo {
        Algo::Tae => (0, run, 0),
        Algo::Ga => (1, run, 0),
        Algo::Boa => (1, run, 1),
    }
}

impl Entry for RunRecord {
    type Key = (Algo, usize);
    type Order = (u8, usize, u8);
    fn key(&self) -> (Algo, usize) {
        (self.algo, self.run)
    }
    fn order(key: (Algo, usize)) -> (u8, usize, u8) {
        horizon_order(key)
    }
}

impl Entry for FailedRun {
    type Key = (Algo, usize);
    type Order = (u8, usize, u8);
    fn key(&self) -> (Algo, usize) {
        (self.algo, self.run)
    }
    fn order(key: (Algo, usize)) -> (u8, usize, u8) {
        horizon_order(key)
    }
}

/// The runs of a horizon tuning or of the study.
pub type HorizonLedger = Ledger<RunRecord, FailedRun>;

impl HorizonLedger {
    /// The completed seeded runs (the trial-and-error run excluded unless `tae`).
    pub fn runs(&self, tae: bool) -> Vec<RunRecord> {
        self.done()
            .filter(|r| tae || r.algo != Algo::Tae)
            .cloned()
            .collect()
    }

    /// The trial-and-error run, if recorded.
    pub fn tae(&self) -> Option<RunRecord> {
        self.done().find(|r| r.algo == Algo::Tae).cloned()
    }
}

/// What a run's own failure cost before it gave up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunFailure {
    /// Objective calls made.
    pub evaluations: usize,
    /// Cache hits.
    pub cache_hits: usize,
}

/// Whether `e` is a run's own failure — recorded as its outcome, the other runs go on — rather
/// than a set-up error that every run would share (the experiment stops): the optimiser found
/// no feasible candidate, or the trial-and-error pair or a reported best was rejected.
pub fn own_failure(e: &TuningError) -> Option<RunFailure> {
    use mca_metaheuristics::Error as M;
    let (evaluations, cache_hits) = match e {
        TuningError::Optimiser(M::RunFailed {
            evaluations,
            cache_hits,
            ..
        }) => (*evaluations, *cache_hits),
        TuningError::Optimiser(M::AllRejected { evaluations, .. }) => (*evaluations, 0),
        TuningError::Optimiser(M::NoFeasiblePointFound { .. }) => (0, 0),
        TuningError::InvalidSetting {
            field: "tae" | "best",
            ..
        } => (1, 0),
        _ => return None,
    };
    Some(RunFailure {
        evaluations,
        cache_hits,
    })
}

/// A 64-bit FNV-1a fingerprint of a scenario's samples (for `--resume`).
pub fn fingerprint(s: &mca_cueing::ChannelDrive) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    eat(s.dt());
    for k in 0..s.len() {
        eat(s.t()[k]);
        eat(s.a()[k]);
        eat(s.w()[k]);
        if let Some(th) = s.tilt() {
            eat(th[k]);
        }
    }
    format!("{h:016x}")
}

/// The leaves where the resume record `now` differs from the recorded `was`, as `path:
/// recorded …, now …` (`path` dotted from the top; a key `now` has and `was` lacks: `path: not
/// recorded, now …`; values over 60 characters shortened with `…`).
pub fn differences(was: &serde_json::Value, now: &serde_json::Value) -> Vec<String> {
    let mut out = Vec::new();
    leaf_differences("", was, now, &mut out);
    out
}

fn leaf_differences(
    path: &str,
    was: &serde_json::Value,
    now: &serde_json::Value,
    out: &mut Vec<String>,
) {
    match (was.as_object(), now.as_object()) {
        (Some(a), Some(b)) => {
            for (k, bv) in b {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match a.get(k) {
                    Some(av) => leaf_differences(&p, av, bv, out),
                    None => out.push(format!("{p}: not recorded, now {}", short(bv))),
                }
            }
        }
        _ if was != now => out.push(format!(
            "{path}: recorded {}, now {}",
            short(was),
            short(now)
        )),
        _ => {}
    }
}

fn short(v: &serde_json::Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mca_cueing::{Channel, Recording};

    fn rec(algo: Algo, run: usize, fitness: f64) -> RunRecord {
        RunRecord {
            algo,
            run,
            seed: run as u64,
            np: 100,
            nc: 5,
            fitness,
            j_mca: fitness,
            j_com: 0.0,
            evaluations: 1,
            cache_hits: 0,
            rejections: 0,
            iterations: 1,
            seconds: 0.0,
            convergence: Vec::new(),
        }
    }

    fn failed(algo: Algo, run: usize) -> FailedRun {
        FailedRun {
            algo,
            run,
            seed: 0,
            evaluations: 3,
            cache_hits: 0,
            seconds: 0.0,
            reason: "no feasible candidate".into(),
        }
    }

    #[test]
    fn the_horizon_runs_come_in_output_order_one_outcome_each() {
        let mut l = HorizonLedger::from_parts(
            vec![
                rec(Algo::Boa, 1, 3.0),
                rec(Algo::Ga, 1, 2.0),
                rec(Algo::Tae, 0, 9.0),
                rec(Algo::Boa, 0, 1.0),
            ],
            vec![failed(Algo::Ga, 0)],
        );
        let keys: Vec<_> = l.outcomes().iter().map(Outcome::key).collect();
        assert_eq!(
            keys,
            [
                (Algo::Tae, 0),
                (Algo::Ga, 0),
                (Algo::Boa, 0),
                (Algo::Ga, 1),
                (Algo::Boa, 1)
            ]
        );
        assert_eq!(l.runs(false).len(), 3);
        assert_eq!(l.runs(true).len(), 4);
        assert_eq!(l.tae().map(|r| r.fitness), Some(9.0));
        // A run done again replaces its earlier outcome.
        l.push(Outcome::Done(rec(Algo::Ga, 0, 5.0)));
        assert_eq!(l.failed().count(), 0);
        assert_eq!(l.outcomes().len(), 5);
        assert!(l.has((Algo::Ga, 0)) && !l.has((Algo::Ga, 2)));
    }

    #[test]
    fn the_differences_name_each_changed_leaf() {
        let was = serde_json::json!({"seed": 1, "fitness": {"w_com": 0.01, "cost": "paper"}});
        let now = serde_json::json!({
            "seed": 2,
            "fitness": {"w_com": 0.01, "cost": "measured"},
            "algo": "ga"
        });
        let d = differences(&was, &now);
        assert_eq!(d.len(), 3, "{d:?}");
        assert!(d.contains(&"seed: recorded 1, now 2".to_string()), "{d:?}");
        assert!(d.contains(&"fitness.cost: recorded \"paper\", now \"measured\"".to_string()));
        assert!(d.contains(&"algo: not recorded, now \"ga\"".to_string()));
        assert!(differences(&now, &now).is_empty());
        let long = serde_json::json!("x".repeat(100));
        let d = differences(&serde_json::json!("y"), &long);
        assert!(d[0].ends_with('…') && d[0].chars().count() < 100, "{d:?}");
    }

    #[test]
    fn the_fingerprint_follows_the_samples() {
        let s = Recording::builtin(0.01)
            .unwrap()
            .channel(Channel::Longitudinal)
            .unwrap();
        let cut = s.truncated(500).unwrap();
        assert_eq!(fingerprint(&s), fingerprint(&s.clone()));
        assert_ne!(fingerprint(&s), fingerprint(&cut));
        assert_eq!(fingerprint(&s).len(), 16);
    }

    #[test]
    fn only_a_runs_own_failure_is_an_outcome() {
        let own = TuningError::InvalidSetting {
            field: "tae",
            value: "(10, 20)".into(),
            reason: "rejected".into(),
        };
        assert_eq!(
            own_failure(&own),
            Some(RunFailure {
                evaluations: 1,
                cache_hits: 0
            })
        );
        let shared = TuningError::InvalidSetting {
            field: "np_range",
            value: "(0, 1)".into(),
            reason: "empty".into(),
        };
        assert_eq!(own_failure(&shared), None);
        assert_eq!(own_failure(&TuningError::Interrupted), None);
    }
}
