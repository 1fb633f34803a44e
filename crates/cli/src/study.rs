//! `mca study`: the paper's section IV in one command — ten seeded GA and BOA runs of the horizon
//! tuning on one shared memo cache, Table III with mean and standard deviation, the horizons
//! found, a Wilcoxon rank-sum test of BOA against GA, Table IV (RMSE and CC of the sensed pitch
//! rate and specific force for trial-and-error, GA's best, BOA's best and the classical washout)
//! and Figs. 2–7 as SVG; `DIR/study.md` puts every number beside the paper's, `DIR/study.json`
//! holds them all. An interrupted study (Ctrl-C) keeps its completed runs, marked incomplete.

use crate::plots;
use crate::status::{self, Safety};
use crate::tune::{
    BudgetArgs, FailedRun, FitnessArgs, HorizonProgress, Ledger, Progress, ResultArgs, Results,
    check_cost, interrupt_flag, interrupted, report_failed, study_settings,
};
use anyhow::Result;
use clap::Args;
use mca_metaheuristics::EvalCache;
use mca_tuning::horizon_runs::{self, Study, study_jobs};
use mca_tuning::resume;
use mca_tuning::run_csv::{horizon_convergence_csv, horizon_runs_csv};
use mca_tuning::study::{
    Algo, ControllerRow, FINAL_FILES, RunRecord, StudySettings, TunedRun, tuned_controllers,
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

/// Write `runs.csv`, `convergence.csv` and `study.json` for `ledger` (`table4`: empty until
/// the end).
fn write_state(
    results: &mut Results,
    study: &Study<'_>,
    start: Instant,
    ledger: &Ledger,
    table4: &[ControllerRow],
    complete: bool,
) -> Result<()> {
    let runs = ledger.runs(false);
    let tae = ledger.tae();
    let failed: Vec<FailedRun> = ledger.failed().cloned().collect();
    let all = ledger.runs(true);
    results.write("runs.csv", &horizon_runs_csv(ledger.outcomes())?)?;
    results.write("convergence.csv", &horizon_convergence_csv(&runs))?;
    let wall = start.elapsed().as_secs_f64();
    let json = study.report(&runs, tae.as_ref(), &all, &failed, table4, complete, wall);
    results.write(
        "study.json",
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )
}

/// The study's plan on stderr (and how many runs are still to do).
fn announce(
    problem: &HorizonProblem,
    settings: &StudySettings,
    budget_note: &str,
    todo: usize,
    jobs: usize,
) {
    eprintln!(
        "study on `{}` ({} samples): {} runs × (GA + BOA), population {}, {} GA generations = {} \
         candidates per run [{budget_note}]{}",
        problem.scenario().name(),
        problem.scenario().len(),
        settings.runs,
        settings.population,
        settings.iterations,
        settings.candidate_budget(),
        if todo < jobs {
            format!("; {} of {} runs still to do", todo, jobs)
        } else {
            String::new()
        }
    );
}

/// Table IV's rows of the tuned controllers' runs, and the exit status of their safety (each
/// condition said on stderr).
fn table4(sims: &[TunedRun]) -> (Vec<ControllerRow>, i32) {
    let mut code = status::OK;
    for (label, _, sim) in sims {
        let who = format!("study, {label}");
        code = status::worst(
            code,
            Safety::of(&sim.metrics).report(&who, sim.trajectory.len()),
        );
    }
    let table4: Vec<ControllerRow> = sims
        .iter()
        .map(|(l, h, s)| ControllerRow::from_metrics(l, *h, &s.metrics))
        .collect();
    (table4, code)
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
    announce(&problem, &settings, budget_note, todo.len(), jobs.len());
    let mut progress = Progress::new(total);
    let complete = horizon_runs::run_missing(
        &problem,
        &jobs,
        &settings,
        &cache,
        &interrupt,
        &mut ledger,
        &mut HorizonProgress {
            bar: &mut progress,
            runs: settings.runs,
            settings: &settings,
        },
        &mut |l| write_state(&mut results, &study, start, l, &[], false),
    )?;
    progress.finish();
    let tuning_seconds = start.elapsed().as_secs_f64();
    if !complete {
        if !ledger.outcomes().is_empty() {
            write_state(&mut results, &study, start, &ledger, &[], false)?;
        }
        return Err(interrupted(&ledger, jobs.len(), &args.out, "study.json"));
    }

    // Table IV and Figs. 4–7: the three controllers (and the washout baseline).
    eprintln!("tuning done in {tuning_seconds:.1} s; simulating the tuned controllers …");
    let runs = ledger.runs(false);
    let (sims, washout_note) = tuned_controllers(&problem, &runs)?;
    let (table4, code) = table4(&sims);
    write_state(&mut results, &study, start, &ledger, &table4, true)?;
    let figures_note = figures(&mut results, &problem, &runs, &sims)?;
    let failed: Vec<FailedRun> = ledger.failed().cloned().collect();
    let washout_note = format!("{washout_note}{figures_note}");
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
        wall: start.elapsed().as_secs_f64(),
        tuning_wall: tuning_seconds,
    }
    .render();
    results.write("study.md", md.as_bytes())?;
    println!("study written to {}/study.md", results.dir().display());
    Ok(status::worst(code, report_failed(&failed, jobs.len())))
}

/// Figs. 2–7; a note if Figs. 2–3 are not drawn.
fn figures(
    results: &mut Results,
    problem: &HorizonProblem,
    runs: &[RunRecord],
    sims: &[TunedRun],
) -> Result<String> {
    let mut figures_note = String::new();
    if runs.is_empty() {
        figures_note = "Figs. 2–3 are not drawn: no GA or BOA run completed.".into();
    } else {
        results.render("fig2_convergence.svg", |p| {
            plots::study::convergence(p, runs)
        })?;
        results.render("fig3_boxplot.svg", |p| plots::study::boxplot(p, runs))?;
    }
    let scenario = problem.scenario();
    results.render("fig4_reference.svg", |p| {
        plots::study::reference(p, scenario)
    })?;
    let trajs: Vec<plots::Run> = sims.iter().map(plot_run).collect();
    let limits = problem.config().limits().into();
    results.render("fig5_sensations.svg", |p| plots::sensations(p, &trajs))?;
    results.render("fig6_errors.svg", |p| plots::errors(p, &trajs))?;
    results.render("fig7_platform.svg", |p| plots::platform(p, &trajs, limits))?;
    Ok(figures_note)
}

/// The legend text of a study's run in Figs. 5–7: the algorithm, how its horizons were found
/// and the horizons (`MPC, GA best (Np=…, Nc=…)`), or `washout`.
fn plot_run((label, horizons, sim): &TunedRun) -> plots::Run<'_> {
    let label = match horizons {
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
    };
    plots::Run {
        label,
        trajectory: &sim.trajectory,
    }
}
