//! `mca study`: the paper's section IV in one command — ten seeded GA and BOA runs of the horizon
//! tuning on one shared memo cache, Table III with mean and standard deviation, the horizons
//! found, a Wilcoxon rank-sum test of BOA against GA, Table IV (RMSE and CC of the sensed pitch
//! rate and specific force for trial-and-error, GA's best, BOA's best and the classical washout)
//! and Figs. 2–7 as SVG; `DIR/study.md` puts every number beside the paper's, `DIR/study.json`
//! holds them all. An interrupted study (Ctrl-C) keeps its completed runs, marked incomplete.

use crate::plots;
use crate::status::{self, Safety};
use crate::tune::{
    BudgetArgs, FailedRun, FitnessArgs, Progress, ResultArgs, Results, check_cost, interrupt_flag,
    interrupted, report_failed, study_settings,
};
use anyhow::Result;
use clap::Args;
use mca_metaheuristics::EvalCache;
use mca_tuning::horizon_runs::{self, Study, study_jobs};
use mca_tuning::progress::HorizonProgress;
use mca_tuning::resume;
use mca_tuning::study::{
    self, Algo, ControllerRow, FINAL_FILES, RunRecord, StudySettings, TunedRun, tuned_controllers,
};
use mca_tuning::study_md::StudyMd;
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
    (study::table4(sims), code)
}

/// `mca study`.
pub fn run(args: StudyArgs) -> Result<i32> {
    let settings = if args.quick {
        StudySettings::quick(args.budget.seed)
    } else {
        study_settings(&args.budget, args.runs.unwrap_or(10))?
    };
    let interrupt = interrupt_flag()?;
    let inputs = args.fitness.inputs();
    // Cheap checks of the output directory first (a bad --out is found before any work).
    args.results.check(&args.out, &inputs)?;
    let problem = args
        .fitness
        .problem(&interrupt, args.results.allow_expensive)?;
    let key = resume::horizon_key("study", None, &settings, &problem)?;
    let (mut results, mut ledger) = Results::open(
        &args.out,
        &inputs,
        &args.results,
        "study.json",
        &key,
        &FINAL_FILES,
    )?;
    let cache = Arc::new(EvalCache::new());
    let study = Study {
        settings: &settings,
        problem: &problem,
        cache: &cache,
        key: &key,
    };
    let start = Instant::now();
    let budget_note = settings.budget_note(args.quick);

    // Trial and error first (it is also a sanity check of the scenario).
    let jobs = study_jobs(&problem, &settings);
    let todo: Vec<(Algo, usize)> = jobs.iter().copied().filter(|&j| !ledger.has(j)).collect();
    let total = check_cost(&problem, &settings, &todo, 4, args.results.allow_expensive)?;
    results.create()?;
    eprintln!("{}", study.plan_line(budget_note, todo.len(), jobs.len()));
    let mut progress = Progress::new(total);
    let wall = || start.elapsed().as_secs_f64();
    let complete = horizon_runs::run_missing(
        &problem,
        &jobs,
        &settings,
        &cache,
        &interrupt,
        &mut ledger,
        &mut HorizonProgress::new(&mut progress, settings.runs, &settings),
        &mut |l| results.write_all(study.study_files(l, &[], false, wall())?),
    )?;
    progress.finish();
    let tuning_seconds = start.elapsed().as_secs_f64();
    if !complete {
        if !ledger.outcomes().is_empty() {
            results.write_all(study.study_files(&ledger, &[], false, wall())?)?;
        }
        return Err(interrupted(&ledger, jobs.len(), &args.out, "study.json"));
    }

    // Table IV and Figs. 4–7: the three controllers (and the washout baseline).
    eprintln!("tuning done in {tuning_seconds:.1} s; simulating the tuned controllers …");
    let runs = ledger.runs(false);
    let (sims, washout_note) = tuned_controllers(&problem, &runs)?;
    let (table4, code) = table4(&sims);
    results.write_all(study.study_files(&ledger, &table4, true, wall())?)?;
    figures(&mut results, &problem, &runs, &sims)?;
    let failed: Vec<FailedRun> = ledger.failed().cloned().collect();
    let washout_note = format!("{washout_note}{}", study::figures_note(&runs));
    let md = StudyMd {
        s: &settings,
        budget_note,
        problem: &problem,
        runs: &runs,
        tae: ledger.tae().as_ref(),
        failed: &failed,
        table4: &table4,
        washout_note: &washout_note,
        cache: &cache,
        wall: wall(),
        tuning_wall: tuning_seconds,
    }
    .render();
    results.write("study.md", md.as_bytes())?;
    println!("study written to {}/study.md", results.dir().display());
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
            label: study::legend(s),
            trajectory: &s.2.trajectory,
        })
        .collect();
    let limits = problem.config().limits().into();
    results.render("fig5_sensations.svg", |p| plots::sensations(p, &trajs))?;
    results.render("fig6_errors.svg", |p| plots::errors(p, &trajs))?;
    results.render("fig7_platform.svg", |p| plots::platform(p, &trajs, limits))
}
