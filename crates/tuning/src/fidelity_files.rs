//! What a fidelity tuning writes and prints, from its [`Experiment`] and ledger: the state
//! files after every run ([`Experiment::state_files`]: `runs.csv`, `convergence.csv`,
//! `best.json`), and at the end the best candidate and NSGA-II's merged front ([`Finale`]:
//! `best.toml`, `pareto.csv`, `front/NNN.toml`, the points and markers of `pareto.svg`, the
//! lines printed). The caller writes the files and draws the plot.

use crate::TuningError;
use crate::fidelity::{Candidate, FidelityProblem, Score, Target};
use crate::fidelity_runs::{
    self, Baselines, Experiment, FidelityLedger, FidelityResult, FrontPoint, ScoreReport,
    base_score, planned,
};
use crate::progress::{FidelityProgress, ProgressView};
use crate::results::{Files, pretty_json};
use crate::run_csv::{fidelity_convergence_csv, fidelity_runs_csv, pareto_csv};
use crate::study::{Method, StudySettings};
use mca_cueing::{Channel, ChannelDrive};
use mca_metaheuristics::EvalCache;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

impl Experiment<'_> {
    /// Whether the runs are NSGA-II's (a front, not one best).
    pub fn nsga(&self) -> bool {
        self.method == Method::Nsga2
    }

    /// Run the runs that `ledger` holds no outcome of ([`fidelity_runs::run_missing`]; on a
    /// memo cache shared by the runs when every searched variable is an integer), their
    /// progress on `view` ([`FidelityProgress`]); after each, `on_run` gets the ledger.
    /// Returns `false` if interrupted.
    ///
    /// # Errors
    /// As [`fidelity_runs::run_missing`].
    pub fn run_missing<E: From<TuningError>>(
        &self,
        interrupt: &AtomicBool,
        ledger: &mut FidelityLedger,
        view: &mut dyn ProgressView,
        on_run: &mut dyn FnMut(&FidelityLedger) -> Result<(), E>,
    ) -> Result<bool, E> {
        let (method, runs, s) = (self.method, self.runs, self.settings);
        let mut progress = FidelityProgress::new(view, method, runs, planned(method, s));
        let reference = self.baselines.reference();
        let all_integer = self.problem.params().iter().all(|p| p.integer);
        let cache = all_integer.then(|| Arc::new(EvalCache::new()));
        fidelity_runs::run_missing(
            self.problem,
            method,
            runs,
            s,
            cache.as_ref(),
            &reference,
            interrupt,
            ledger,
            &mut progress,
            on_run,
        )
    }

    /// Refuse NSGA-II with a population below 4.
    ///
    /// # Errors
    /// [`TuningError::NsgaPopulation`].
    pub fn check_population(method: Method, s: &StudySettings) -> Result<(), TuningError> {
        if method == Method::Nsga2 && s.population < 4 {
            return Err(TuningError::NsgaPopulation(s.population));
        }
        Ok(())
    }

    /// The files of the state (`runs.csv`, `convergence.csv`, `best.json`) for `ledger` after
    /// `wall_seconds` (`result`: the final report's).
    ///
    /// # Errors
    /// [`TuningError::Csv`], [`TuningError::Serialise`] (neither happens for these records).
    pub fn state_files(
        &self,
        ledger: &FidelityLedger,
        complete: bool,
        wall_seconds: f64,
        result: Option<FidelityResult<'_>>,
    ) -> Result<Files, TuningError> {
        let csv = fidelity_runs_csv(ledger, self.problem.params())?;
        let convergence = fidelity_convergence_csv(ledger, self.nsga());
        let report = self.report(ledger, complete, wall_seconds, result);
        Ok(vec![
            ("runs.csv", csv),
            ("convergence.csv", convergence),
            ("best.json", pretty_json("best.json", &report)?),
        ])
    }

    /// After the last run: NSGA-II's merged front, the base's score (`base` on the training
    /// `drives`, [`base_score`]) and the best point, scored again.
    ///
    /// # Errors
    /// As [`base_score`] and [`FidelityProblem::score`].
    pub fn finale(
        &self,
        ledger: &FidelityLedger,
        base: &Candidate,
        drives: &[ChannelDrive],
    ) -> Result<Finale, TuningError> {
        let front = ledger.merged_front();
        let base_score = base_score(base, drives, self.fidelity)?;
        let best = match ledger.best_point(self.nsga(), &front) {
            Some((run, x)) => {
                let score = self.problem.score(&x)?;
                Some((run, x, score))
            }
            None => None,
        };
        Ok(Finale {
            front,
            base_score,
            best,
        })
    }
}

/// The end of a fidelity tuning ([`Experiment::finale`]).
#[derive(Clone, Debug)]
pub struct Finale {
    /// NSGA-II's merged front (empty for the BOA and the GA).
    pub front: Vec<FrontPoint>,
    /// The base configuration's score, if reported.
    pub base_score: Option<Score>,
    /// The best point: its run, coordinates and score (`None`: no run completed).
    pub best: Option<(usize, Vec<f64>, Score)>,
}

/// The TOML of `problem`'s candidate at `x` for `channel` ([`Candidate::to_toml_for`]).
fn toml_at(
    problem: &FidelityProblem,
    x: &[f64],
    channel: Option<Channel>,
) -> Result<String, TuningError> {
    problem.candidate(x)?.to_toml_for(channel)
}

impl Finale {
    /// `best.toml`: the best candidate's configuration (`--channel`: `channel`), if any.
    ///
    /// # Errors
    /// As [`Candidate::to_toml_for`].
    pub fn best_toml(
        &self,
        problem: &FidelityProblem,
        channel: Option<Channel>,
    ) -> Result<Option<String>, TuningError> {
        self.best
            .as_ref()
            .map(|(_, x, _)| toml_at(problem, x, channel))
            .transpose()
    }

    /// `pareto.csv` of the front.
    ///
    /// # Errors
    /// [`TuningError::Csv`].
    pub fn pareto_csv(&self, problem: &FidelityProblem) -> Result<Vec<u8>, TuningError> {
        pareto_csv(&self.front, problem.params())
    }

    /// The configurations of the front's points, `front/NNN.toml` (name, TOML), in order.
    ///
    /// # Errors
    /// As [`Finale::best_toml`].
    pub fn front_tomls(
        &self,
        problem: &FidelityProblem,
        channel: Option<Channel>,
    ) -> Result<Vec<(String, String)>, TuningError> {
        self.front
            .iter()
            .enumerate()
            .map(|(i, p)| {
                Ok((
                    format!("front/{i:03}.toml"),
                    toml_at(problem, &p.x, channel)?,
                ))
            })
            .collect()
    }

    /// The front's points `(e_f, e_ω)` for `pareto.svg`.
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.front.iter().map(|p| (p.e_f, p.e_w)).collect()
    }

    /// The labelled points drawn next to the front: the default washout, the tuned washout and
    /// the base (of `targets`) when accepted.
    pub fn markers(&self, baselines: &Baselines, targets: &[Target]) -> Vec<(String, (f64, f64))> {
        let d = &baselines.default_washout;
        let mut markers = vec![("default washout".to_string(), (d.e_f, d.e_w))];
        if let Some(s) = baselines.tuned_washout.as_ref().filter(|s| s.accepted()) {
            markers.push(("tuned washout (--washout-config)".into(), (s.e_f, s.e_w)));
        }
        if let Some(s) = self.base_score.as_ref().filter(|s| s.accepted()) {
            let label = if targets.contains(&Target::Washout) {
                "base washout (--washout-config)"
            } else {
                "base MPC configuration"
            };
            markers.push((label.into(), (s.e_f, s.e_w)));
        }
        markers
    }

    /// What the final `best.json` adds, for `experiment`.
    pub fn result<'a>(&'a self, experiment: &Experiment<'_>) -> FidelityResult<'a> {
        FidelityResult {
            base: self.base_score.as_ref().map(ScoreReport::of),
            best: self
                .best
                .as_ref()
                .map(|(run, x, sc)| experiment.best(*run, x, sc)),
            pareto: experiment.nsga().then_some(self.front.as_slice()),
        }
    }

    /// The lines printed at the end: the best candidate and its score per drive (against the
    /// default washout of `experiment`), and NSGA-II's front; `wall_seconds` so far, the
    /// results in `out`.
    pub fn summary(
        &self,
        experiment: &Experiment<'_>,
        ledger: &FidelityLedger,
        wall_seconds: f64,
        out: &Path,
    ) -> Vec<String> {
        let mut lines = Vec::new();
        if let Some((run, _, sc)) = &self.best {
            let evals: usize = ledger.done().map(|r| r.evaluations).sum();
            let d = &experiment.baselines.default_washout;
            lines.push(format!(
                "best: {} run {run}: J = {:.4} (e_f {:.4}, e_w {:.4}; the default washout: e_f \
                 {:.4}, e_w {:.4}); {evals} evaluations, {wall_seconds:.1} s → {}",
                experiment.method.label(),
                sc.fitness(),
                sc.e_f,
                sc.e_w,
                d.e_f,
                d.e_w,
                out.join("best.toml").display()
            ));
            lines.extend(sc.drives.iter().map(|d| {
                format!(
                    "  {:<40} f̂ RMSE {:.4} ({:.3}× washout), ω̂ RMSE {:.5} ({:.3}×), above \
                     threshold {:.2} s",
                    d.drive,
                    d.metrics.rmse_f_hat,
                    d.n_f,
                    d.metrics.rmse_w_hat,
                    d.n_w,
                    d.metrics.time_above_w_threshold
                )
            }));
        }
        if experiment.nsga() {
            lines.push(format!(
                "Pareto front: {} points → {}, pareto.svg, front/",
                self.front.len(),
                out.join("pareto.csv").display()
            ));
        }
        lines
    }
}
