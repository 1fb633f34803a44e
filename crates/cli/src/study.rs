//! `mca study`: the paper's section IV in one command — ten seeded GA and BOA runs of the horizon
//! tuning on one shared memo cache, Table III with mean and standard deviation, the horizons
//! found, a Wilcoxon rank-sum test of BOA against GA, Table IV (RMSE and CC of the sensed pitch
//! rate and specific force for trial-and-error, GA's best, BOA's best and the classical washout)
//! and Figs. 2–7 as SVG; `DIR/study.md` puts every number beside the paper's, `DIR/study.json`
//! holds them all. An interrupted study (Ctrl-C) keeps its completed runs, marked incomplete.

use crate::plots;
use crate::status::{self, Safety, SafetyReport};
use crate::tune::{
    BudgetArgs, FailedRun, FitnessArgs, HorizonSetUp, Progress, ResultArgs, Results, interrupted,
    report_failed, study_settings,
};
use anyhow::Result;
use clap::Args;
use mca_metaheuristics::EvalCache;
use mca_tuning::horizon_runs::{Study, study_jobs};
use mca_tuning::horizon_tuning as horizon;
use mca_tuning::study::{
    ControllerRow, FINAL_FILES, RunRecord, StudySettings, TunedRun, tuned_controllers,
};
use mca_tuning::tuning::HorizonProblem;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// `mca study` arguments.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// Seeded runs per algorithm (paper: 10).
    #[arg(long)]
    pub runs: Option<usize>,
    /// Reduced budget for a study of a few minutes on 2 cores: 10 runs, population 20,
    /// 10 iterations (NOT the paper's budget: 210 instead of 4375 candidates per run).
    #[arg(long, conflicts_with_all = ["paper", "runs", "pop", "iters"])]
    pub quick: bool,
    /// The paper's full budget: 10 runs, population 100, 45 iterations (the default).
    #[arg(long, conflicts_with_all = ["quick", "runs", "pop", "iters"])]
    pub paper: bool,
    #[command(flatten)]
    pub budget: BudgetArgs,
    #[command(flatten)]
    pub fitness: FitnessArgs,
    #[command(flatten)]
    pub results: ResultArgs,
    /// Output directory (created if missing; refused if it holds results, unless --force or
    /// --resume).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Table IV's rows of the tuned controllers' runs, and the exit status of their safety (each
/// condition said on stderr).
fn table4(sims: &[TunedRun]) -> (Vec<ControllerRow>, i32) {
    let code = sims.iter().fold(status::OK, |code, (label, _, sim)| {
        let safety =
            Safety::of(&sim.metrics).report(&format!("study, {label}"), sim.trajectory.len());
        status::worst(code, safety)
    });
    (horizon::table4(sims), code)
}

/// `mca study`.
pub fn run(args: StudyArgs) -> Result<i32> {
    let settings = if args.quick {
        StudySettings::quick(args.budget.seed)
    } else {
        study_settings(&args.budget, args.runs.unwrap_or(10))?
    };
    let dirs = (&args.fitness, &args.results, args.out.as_path());
    let state = ("study.json", &FINAL_FILES[..]);
    let mut s = HorizonSetUp::new(dirs, ("study", None), &settings, state)?;
    // Trial and error first (it is also a sanity check of the scenario).
    let jobs = study_jobs(&s.problem, &settings);
    let allow = args.results.allow_expensive;
    let (todo, total) = s.check_cost(&settings, &jobs, 4, allow)?;
    let cache = Arc::new(EvalCache::new());
    let study = Study {
        settings: &settings,
        problem: &s.problem,
        cache: &cache,
        key: &s.key,
    };
    let start = Instant::now();
    let budget_note = settings.budget_note(args.quick);
    eprintln!("{}", study.plan_line(budget_note, todo, jobs.len()));
    let mut progress = Progress::new(total);
    let wall = || start.elapsed().as_secs_f64();
    let (results, ledger) = (&mut s.results, &mut s.ledger);
    let complete = study.run_missing(
        (&jobs, settings.runs),
        &s.interrupt,
        ledger,
        &mut progress,
        &mut |l| results.write_all(study.study_files(l, &[], false, wall())?),
    )?;
    progress.finish();
    let tuning_seconds = wall();
    if !complete {
        if !ledger.outcomes().is_empty() {
            results.write_all(study.study_files(ledger, &[], false, wall())?)?;
        }
        return Err(interrupted(ledger, jobs.len(), &args.out, "study.json"));
    }

    // Table IV and Figs. 4–7: the three controllers (and the washout baseline).
    eprintln!("tuning done in {tuning_seconds:.1} s; simulating the tuned controllers …");
    let runs = ledger.runs(false);
    let (sims, washout_note) = tuned_controllers(&s.problem, &runs)?;
    let (table4, code) = table4(&sims);
    results.write_all(study.study_files(ledger, &table4, true, wall())?)?;
    figures(results, &s.problem, &runs, &sims)?;
    let notes = (table4.as_slice(), washout_note.as_str());
    let md = study.markdown(budget_note, ledger, notes, (wall(), tuning_seconds));
    results.write("study.md", md.as_bytes())?;
    println!("study written to {}/study.md", results.dir().display());
    let failed: Vec<FailedRun> = ledger.failed().cloned().collect();
    Ok(status::worst(code, report_failed(&failed, jobs.len())))
}

/// Figs. 2–7 (Figs. 2–3 only if a GA or BOA run completed).
fn figures(
    results: &mut Results,
    problem: &HorizonProblem,
    runs: &[RunRecord],
    sims: &[TunedRun],
) -> Result<()> {
    if !runs.is_empty() {
        results.render("fig2_convergence.svg", |p| {
            plots::study::convergence(p, runs)
        })?;
        results.render("fig3_boxplot.svg", |p| plots::study::boxplot(p, runs))?;
    }
    let scenario = problem.scenario();
    results.render("fig4_reference.svg", |p| {
        plots::study::reference(p, scenario)
    })?;
    let trajs: Vec<plots::Run> = sims
        .iter()
        .map(|s| plots::Run {
            label: horizon::legend(s),
            trajectory: &s.2.trajectory,
        })
        .collect();
    let limits = problem.config().limits().into();
    results.render("fig5_sensations.svg", |p| plots::sensations(p, &trajs))?;
    results.render("fig6_errors.svg", |p| plots::errors(p, &trajs))?;
    results.render("fig7_platform.svg", |p| plots::platform(p, &trajs, limits))
}
