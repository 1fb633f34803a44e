//! The horizon tuning (`mca tune`) and the study (`mca study`) around their seeded runs
//! ([`crate::horizon_runs`]): the budget and the one scenario of the flags
//! ([`StudySettings::from_budget`], [`single_scenario`], [`parse_max_bound`], [`problem`]),
//! the runs with their progress and state files ([`Study::run_missing`], [`Study::tune_files`],
//! [`Study::study_files`]), and what is said and written at the end ([`best_line`],
//! [`Study::plan_line`], [`Study::markdown`], Table IV's rows, the figures' legends).

use crate::TuningError;
use crate::horizon_runs::{Study, TuneReport, run_missing};
use crate::ledger::{FailedRun, HorizonLedger};
use crate::progress::{HorizonProgress, ProgressView};
use crate::results::{Files, pretty_json};
use crate::run_csv::{horizon_convergence_csv, horizon_runs_csv};
use crate::study::{Algo, ControllerRow, RunRecord, StudySettings, TunedRun};
use crate::study_md::StudyMd;
use crate::tuning::{Assessment, Breakdown, HorizonProblem, TuningSettings};
use mca_cueing::{ChannelDrive, ValidatedConfig};
use std::path::Path;
use std::sync::atomic::AtomicBool;

impl StudySettings {
    /// The budget of `runs` runs per algorithm from the command's flags: population `pop`
    /// and `iters` iterations (the paper's where not given), base seed `seed`; validated.
    ///
    /// # Errors
    /// [`TuningError::NoRuns`] for zero runs, else as [`StudySettings::validate`].
    pub fn from_budget(
        pop: Option<usize>,
        iters: Option<usize>,
        seed: u64,
        runs: usize,
    ) -> Result<Self, TuningError> {
        let p = Self::paper();
        let s = Self {
            runs,
            population: pop.unwrap_or(p.population),
            iterations: iters.unwrap_or(p.iterations),
            base_seed: seed,
        };
        match s.validate() {
            Err(TuningError::InvalidSetting { field: "runs", .. }) => Err(TuningError::NoRuns),
            r => r.map(|()| s),
        }
    }

    /// Candidates the runs `jobs` plan in all ([`StudySettings::planned_candidates`]).
    pub fn planned_total(&self, jobs: &[(Algo, usize)]) -> u64 {
        jobs.iter().map(|&(a, _)| self.planned_candidates(a)).sum()
    }
}

/// The best of `runs` (smallest fitness) and its fitness terms, assessed again on `problem`
/// (`None` for the terms if it is rejected now).
///
/// # Errors
/// As [`HorizonProblem::assess`].
pub fn best_of<'r>(
    problem: &HorizonProblem,
    runs: &'r [RunRecord],
) -> Result<Option<(&'r RunRecord, Option<Breakdown>)>, TuningError> {
    let Some(best) = runs.iter().min_by(|a, b| a.fitness.total_cmp(&b.fitness)) else {
        return Ok(None);
    };
    let breakdown = match problem.assess(best.np, best.nc)? {
        Assessment::Accepted(x) => Some(x),
        Assessment::Rejected { .. } => None,
    };
    Ok(Some((best, breakdown)))
}

/// The line `mca tune` prints for the best run `b` of `runs`, after `seconds`, its results in
/// `out`.
pub fn best_line(b: &RunRecord, runs: &[RunRecord], seconds: f64, out: &Path) -> String {
    let evals: usize = runs.iter().map(|r| r.evaluations).sum();
    let hits: usize = runs.iter().map(|r| r.cache_hits).sum();
    format!(
        "best: {} run {} Np = {}, Nc = {}, J = {:.4} (J_MCA {:.4} + w_com·J_com, J_com {:.1}); \
         {evals} evaluations, {hits} cache hits, {seconds:.1} s → {}",
        b.algo.as_str(),
        b.run,
        b.np,
        b.nc,
        b.fitness,
        b.j_mca,
        b.j_com,
        out.display()
    )
}

/// The implausible samples of `problem`'s drive (`(name, count, samples)`), for
/// [`crate::results::implausible_warning`].
pub fn implausible(problem: &HorizonProblem) -> Vec<(String, usize, usize)> {
    let s = problem.scenario();
    let n = problem.config().plausible().implausible_samples(s);
    vec![(s.name().to_string(), n, s.len())]
}

impl Study<'_> {
    /// The files of a horizon tuning's state (`runs.csv`, `convergence.csv`, `best.json`) for
    /// `ledger`, of `runs_requested` runs of `algo` after `wall_seconds` (`breakdown`: the best
    /// pair's terms, the final report).
    ///
    /// # Errors
    /// [`TuningError::Csv`], [`TuningError::Serialise`] (neither happens for these records).
    pub fn tune_files(
        &self,
        (algo, runs_requested): (Algo, usize),
        ledger: &HorizonLedger,
        complete: bool,
        breakdown: Option<&Breakdown>,
        wall_seconds: f64,
    ) -> Result<Files, TuningError> {
        let runs = ledger.runs(true);
        let csv = horizon_runs_csv(ledger.outcomes())?;
        let convergence = horizon_convergence_csv(&runs);
        let report = TuneReport::new(
            self,
            algo,
            runs_requested,
            ledger,
            &runs,
            complete,
            breakdown,
            wall_seconds,
        );
        Ok(vec![
            ("runs.csv", csv),
            ("convergence.csv", convergence),
            ("best.json", pretty_json("best.json", &report)?),
        ])
    }

    /// The files of a study's state (`runs.csv`, `convergence.csv`, `study.json`) for
    /// `ledger` after `wall_seconds` (`table4`: empty until the end).
    ///
    /// # Errors
    /// As [`Study::tune_files`].
    pub fn study_files(
        &self,
        ledger: &HorizonLedger,
        table4: &[ControllerRow],
        complete: bool,
        wall_seconds: f64,
    ) -> Result<Files, TuningError> {
        let runs = ledger.runs(false);
        let tae = ledger.tae();
        let failed: Vec<FailedRun> = ledger.failed().cloned().collect();
        let all = ledger.runs(true);
        let csv = horizon_runs_csv(ledger.outcomes())?;
        let convergence = horizon_convergence_csv(&runs);
        let report = self.report(
            &runs,
            tae.as_ref(),
            &all,
            &failed,
            table4,
            complete,
            wall_seconds,
        );
        // In the report's field order (not through `report_json`).
        let json = serde_json::to_string_pretty(&report).map_err(|e| TuningError::Serialise {
            what: "study.json",
            error: e.to_string(),
        })?;
        Ok(vec![
            ("runs.csv", csv),
            ("convergence.csv", convergence),
            ("study.json", json.into_bytes()),
        ])
    }

    /// `study.md` of the completed study: `ledger`'s runs, Table IV `table4` with the
    /// washout's note, the budget (`budget_note`), after `wall` seconds (`tuning_wall` of
    /// them in the runs); the note of the figures not drawn added ([`figures_note`]).
    pub fn markdown(
        &self,
        budget_note: &str,
        ledger: &HorizonLedger,
        (table4, washout_note): (&[ControllerRow], &str),
        (wall, tuning_wall): (f64, f64),
    ) -> String {
        let runs = ledger.runs(false);
        let failed: Vec<FailedRun> = ledger.failed().cloned().collect();
        let washout_note = format!("{washout_note}{}", figures_note(&runs));
        StudyMd {
            s: self.settings,
            budget_note,
            problem: self.problem,
            runs: &runs,
            tae: ledger.tae().as_ref(),
            failed: &failed,
            table4,
            washout_note: &washout_note,
            cache: self.cache,
            wall,
            tuning_wall,
        }
        .render()
    }

    /// The study's plan, said before its runs: the drive, the budget (`budget_note`: which
    /// one, [`StudySettings::budget_note`]) and, when resuming, the `todo` of `jobs` runs still
    /// to do.
    pub fn plan_line(&self, budget_note: &str, todo: usize, jobs: usize) -> String {
        let (s, scenario) = (self.settings, self.problem.scenario());
        format!(
            "study on `{}` ({} samples): {} runs × (GA + BOA), population {}, {} GA generations \
             = {} candidates per run [{budget_note}]{}",
            scenario.name(),
            scenario.len(),
            s.runs,
            s.population,
            s.iterations,
            s.candidate_budget(),
            if todo < jobs {
                format!("; {todo} of {jobs} runs still to do")
            } else {
                String::new()
            }
        )
    }
}

/// The one scenario of the horizon tuning and the study among the `--scenario` specs given
/// (`builtin` if none).
///
/// # Errors
/// [`TuningError::OneScenario`] for a directory or several specs (training drives are for
/// the fidelity targets).
pub fn single_scenario(specs: &[String]) -> Result<&str, TuningError> {
    let refuse = |reason: String| Err(TuningError::OneScenario(reason));
    match specs {
        [] => Ok("builtin"),
        [s] if !Path::new(s).is_dir() => Ok(s),
        [s] => refuse(format!(
            "--scenario {s} is a directory: the paper's horizon tuning and the study take one \
             scenario (a directory of training drives is for `mca tune --tune \
             weights|predictor|horizons|washout`)"
        )),
        _ => refuse(format!(
            "--scenario is given {} times: the paper's horizon tuning and the study take one \
             scenario (several training drives are for `mca tune --tune \
             weights|predictor|horizons|washout`)",
            specs.len()
        )),
    }
}

/// The problem of the horizon tuning and the study: `cfg` on `scenario` with `settings`
/// ([`HorizonProblem::new`]).
///
/// # Errors
/// As [`HorizonProblem::new`]; a setting out of range as [`TuningError::SearchSpace`] (which
/// names the paper's search space).
pub fn problem(
    cfg: &ValidatedConfig,
    scenario: ChannelDrive,
    settings: TuningSettings,
) -> Result<HorizonProblem, TuningError> {
    HorizonProblem::new(cfg, scenario, settings).map_err(|e| match e {
        e @ TuningError::InvalidSetting { .. } => TuningError::SearchSpace(Box::new(e)),
        e => e,
    })
}

/// The optional bound `J_com ≤ Max` (`--j-com-max`): a number, or `none` (`off`) for no bound.
///
/// # Errors
/// The text's problem, for the command line.
pub fn parse_max_bound(s: &str) -> Result<Option<f64>, String> {
    match s {
        "none" | "off" => Ok(None),
        _ => s
            .parse::<f64>()
            .map(Some)
            .map_err(|e| format!("`{s}`: {e} (a number or `none`)")),
    }
}

impl Study<'_> {
    /// Run the `jobs` that `ledger` holds no outcome of ([`run_missing`]), their progress on
    /// `view` (`runs` per algorithm, for the labels: [`HorizonProgress`]); after each,
    /// `on_run` gets the ledger. Returns `false` if interrupted.
    ///
    /// # Errors
    /// As [`run_missing`].
    pub fn run_missing<E: From<TuningError>>(
        &self,
        (jobs, runs): (&[(Algo, usize)], usize),
        interrupt: &AtomicBool,
        ledger: &mut HorizonLedger,
        view: &mut dyn ProgressView,
        on_run: &mut dyn FnMut(&HorizonLedger) -> Result<(), E>,
    ) -> Result<bool, E> {
        let mut progress = HorizonProgress::new(view, runs, self.settings);
        let (problem, settings, cache) = (self.problem, self.settings, self.cache);
        run_missing(
            problem,
            jobs,
            settings,
            cache,
            interrupt,
            ledger,
            &mut progress,
            on_run,
        )
    }
}

/// Table IV's rows of the tuned controllers' runs `sims`.
pub fn table4(sims: &[TunedRun]) -> Vec<ControllerRow> {
    sims.iter()
        .map(|(l, h, s)| ControllerRow::from_metrics(l, *h, &s.metrics))
        .collect()
}

/// The legend of a tuned controller's run in Figs. 5–7: the algorithm, how its horizons were
/// found and the horizons (`MPC, GA best (Np=…, Nc=…)`), or its label (`washout`).
pub fn legend((label, horizons, _): &TunedRun) -> String {
    match horizons {
        Some((np, nc)) => {
            let how = match label.split(' ').next().unwrap_or(label) {
                "TAE" => "trial and error",
                "GA" => "GA best",
                "BOA" => "BOA best",
                other => other,
            };
            format!("MPC, {how} (Np={np}, Nc={nc})")
        }
        None => label.clone(),
    }
}

/// The note of `study.md` when Figs. 2–3 (of the GA and BOA runs `runs`) are not drawn: `""`
/// when they are.
pub fn figures_note(runs: &[RunRecord]) -> &'static str {
    if runs.is_empty() {
        "Figs. 2–3 are not drawn: no GA or BOA run completed."
    } else {
        ""
    }
}
