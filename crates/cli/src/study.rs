//! `mca study`: the paper's section IV in one command — ten seeded GA and BOA runs of the horizon
//! tuning on one shared memo cache, Table III with mean and standard deviation, the horizons
//! found, a Wilcoxon rank-sum test of BOA against GA, Table IV (RMSE and CC of the sensed pitch
//! rate and specific force for trial-and-error, GA's best, BOA's best and the classical washout)
//! and Figs. 2–7 as SVG; `DIR/study.md` puts every number beside the paper's, `DIR/study.json`
//! holds them all. An interrupted study (Ctrl-C) keeps its completed runs, marked incomplete.

use crate::status::{self, Safety};
use crate::tune::{
    BudgetArgs, FailedRun, FitnessArgs, HorizonProgress, Ledger, Progress, RESULT_FILES,
    ResultArgs, Results, check_cost, interrupt_flag, interrupted, report_failed, study_settings,
};
use crate::{output, plots};
use anyhow::{Context, Result, bail};
use clap::Args;
use mca_cueing::{Simulation, WashoutConfig, simulate, simulate_washout};
use mca_metaheuristics::EvalCache;
use mca_tuning::horizon_runs::{self, Study, study_jobs};
use mca_tuning::resume;
use mca_tuning::run_csv::{horizon_convergence_csv, horizon_runs_csv};
use mca_tuning::study::{Algo, ControllerRow, RunRecord, StudySettings, best_run};
use mca_tuning::study_md::StudyMd;
use mca_tuning::tuning::{HorizonProblem, TRIAL_AND_ERROR};
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// A controller's label, horizons and closed-loop run.
type LabelledSim = (String, Option<(usize, usize)>, Simulation);
/// A titled panel: title, y label, points.
type Panel<'a> = (&'a str, &'a str, Vec<(f64, f64)>);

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

/// The files written again at the end of a study (removed when a resumed study starts).
const FINAL_FILES: [&str; 7] = [
    "study.md",
    "fig2_convergence.svg",
    "fig3_boxplot.svg",
    "fig4_reference.svg",
    "fig5_sensations.svg",
    "fig6_errors.svg",
    "fig7_platform.svg",
];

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

/// The quick (reduced) budget.
fn quick_settings(seed: u64) -> StudySettings {
    StudySettings {
        runs: 10,
        population: 20,
        iterations: 10,
        base_seed: seed,
    }
}

/// What the study's budget is, for `study.md` and stderr.
fn budget_note(quick: bool, settings: &StudySettings) -> &'static str {
    if quick {
        "REDUCED budget (--quick)"
    } else if settings.runs == 10 && settings.population == 100 && settings.iterations == 45 {
        "the paper's budget"
    } else {
        "a custom budget"
    }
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
fn table4(sims: &[LabelledSim]) -> (Vec<ControllerRow>, i32) {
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
        quick_settings(args.budget.seed)
    } else {
        study_settings(&args.budget, args.runs.unwrap_or(10))?
    };
    let interrupt = interrupt_flag()?;
    let inputs = args.fitness.inputs();
    // Cheap checks of the output directory first (a bad --out is found before any work).
    output::check_resumable(
        &args.out,
        &RESULT_FILES,
        &inputs,
        args.results.force,
        args.results.resume,
    )?;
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
    let budget_note = budget_note(args.quick, &settings);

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

/// The closed loops of Table IV: trial and error, the GA's and the BOA's best, the washout
/// (and why the washout was not run, if it was not).
fn tuned_controllers(
    problem: &HorizonProblem,
    runs: &[RunRecord],
) -> Result<(Vec<LabelledSim>, String)> {
    let cfg = problem.config();
    let scenario = problem.scenario();
    let mut pairs: Vec<(&str, (usize, usize))> = vec![("TAE", TRIAL_AND_ERROR)];
    if let Some(b) = best_run(runs, Algo::Ga) {
        pairs.push(("GA", (b.np, b.nc)));
    }
    if let Some(b) = best_run(runs, Algo::Boa) {
        pairs.push(("BOA", (b.np, b.nc)));
    }
    let mut sims: Vec<LabelledSim> = Vec::new();
    for (label, (np, nc)) in pairs {
        let c = cfg.with_horizons(np, nc)?;
        let sim = simulate(&c, scenario).with_context(|| format!("simulating {label}"))?;
        sims.push((format!("{label} ({np}, {nc})"), Some((np, nc)), sim));
    }
    let mut washout_note = String::new();
    match WashoutConfig::default()
        .validate()
        .and_then(|p| simulate_washout(cfg, &p, scenario))
    {
        Ok(sim) => sims.push(("washout".into(), None, sim)),
        Err(e) => washout_note = format!("(washout baseline not run: {e})"),
    }
    Ok((sims, washout_note))
}

/// Figs. 2–7; a note if Figs. 2–3 are not drawn.
fn figures(
    results: &mut Results,
    problem: &HorizonProblem,
    runs: &[RunRecord],
    sims: &[LabelledSim],
) -> Result<String> {
    let mut figures_note = String::new();
    if runs.is_empty() {
        figures_note = "Figs. 2–3 are not drawn: no GA or BOA run completed.".into();
    } else {
        results.render("fig2_convergence.svg", |p| fig2_convergence(p, runs))?;
        results.render("fig3_boxplot.svg", |p| fig3_boxplot(p, runs))?;
    }
    let scenario = problem.scenario();
    results.render("fig4_reference.svg", |p| fig4_reference(p, scenario))?;
    let trajs: Vec<plots::Run> = sims.iter().map(plot_run).collect();
    let limits = problem.config().limits().into();
    results.render("fig5_sensations.svg", |p| plots::sensations(p, &trajs))?;
    results.render("fig6_errors.svg", |p| plots::errors(p, &trajs))?;
    results.render("fig7_platform.svg", |p| plots::platform(p, &trajs, limits))?;
    Ok(figures_note)
}

fn plot_err<E: std::fmt::Display>(what: &str) -> impl Fn(E) -> anyhow::Error + '_ {
    move |e| anyhow::anyhow!("plot {what}: {e}")
}

/// The legend text of a study's run in Figs. 5–7: the algorithm, how its horizons were found
/// and the horizons (`MPC, GA best (Np=…, Nc=…)`), or `washout`.
fn plot_run((label, horizons, sim): &LabelledSim) -> plots::Run<'_> {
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

/// Fig. 2: best fitness per iteration of every run, GA and BOA side by side (one style per run:
/// colour, dash, marker and width, see `plots::style`; the legend beside each panel).
fn fig2_convergence(path: &Path, runs: &[RunRecord]) -> Result<()> {
    let root = SVGBackend::new(path, (1400, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err("fig2"))?;
    let panels = root.split_evenly((1, 2));
    for (area, algo) in panels.iter().zip([Algo::Ga, Algo::Boa]) {
        let series: Vec<plots::Series> = runs
            .iter()
            .filter(|r| r.algo == algo)
            .enumerate()
            .map(|(i, r)| {
                let pts = r.convergence.iter().filter(|c| c.best.is_finite());
                plots::Series {
                    label: format!("run {}", r.run + 1),
                    x: pts.clone().map(|c| c.iteration as f64).collect(),
                    y: pts.map(|c| c.best).collect(),
                    style: plots::style(i),
                }
            })
            .collect();
        let title = format!("{} convergence", algo.as_str().to_uppercase());
        let axes = plots::Axes {
            title: &title,
            x_desc: "iteration",
            y_desc: "best fitness J",
            limit: None,
            min_legend: 0,
        };
        plots::panel(area, &axes, &series, None)?;
    }
    root.present().map_err(plot_err("fig2"))?;
    Ok(())
}

/// Quartiles by linear interpolation (type 7).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 < sorted.len() {
        sorted[i] + f * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

/// Fig. 3: box plot (median, quartiles, whiskers to the extreme values within 1.5 IQR, outliers)
/// of the runs' best fitness.
fn fig3_boxplot(path: &Path, runs: &[RunRecord]) -> Result<()> {
    let root = SVGBackend::new(path, (700, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err("fig3"))?;
    let data: Vec<(Algo, Vec<f64>)> = [Algo::Ga, Algo::Boa]
        .into_iter()
        .map(|a| {
            let mut v = horizon_runs::fitness_of(runs, a);
            v.sort_by(f64::total_cmp);
            (a, v)
        })
        .collect();
    let all: Vec<f64> = data.iter().flat_map(|(_, v)| v.iter().cloned()).collect();
    if all.is_empty() {
        bail!("fig3: no runs");
    }
    let lo = all.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = all.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let pad = ((hi - lo) * 0.1).max(1e-6);
    let mut chart = ChartBuilder::on(&root)
        .caption("Best fitness of the runs", ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..2f64, (lo - pad)..(hi + pad))
        .map_err(plot_err("fig3"))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_label_formatter(&|_| String::new())
        .y_desc("best fitness J")
        .draw()
        .map_err(plot_err("fig3"))?;
    for (k, (algo, v)) in data.iter().enumerate() {
        let c = 0.5 + k as f64;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{} ({} runs)", algo.as_str().to_uppercase(), v.len()),
                (c - 0.15, lo - 0.6 * pad),
                ("sans-serif", 16),
            )))
            .map_err(plot_err("fig3"))?;
        if v.is_empty() {
            continue;
        }
        let (q1, med, q3) = (quantile(v, 0.25), quantile(v, 0.5), quantile(v, 0.75));
        let iqr = q3 - q1;
        let wlo = v
            .iter()
            .cloned()
            .find(|&x| x >= q1 - 1.5 * iqr)
            .unwrap_or(q1);
        let whi = v
            .iter()
            .rev()
            .cloned()
            .find(|&x| x <= q3 + 1.5 * iqr)
            .unwrap_or(q3);
        let color = Palette99::pick(k).to_rgba();
        let w = 0.2;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(c - w, q1), (c + w, q3)],
                color.mix(0.3).filled(),
            )))
            .map_err(plot_err("fig3"))?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(c - w, q1), (c + w, q3)],
                color.stroke_width(2),
            )))
            .map_err(plot_err("fig3"))?;
        for seg in [
            vec![(c - w, med), (c + w, med)],
            vec![(c, q3), (c, whi)],
            vec![(c, q1), (c, wlo)],
            vec![(c - w / 2.0, whi), (c + w / 2.0, whi)],
            vec![(c - w / 2.0, wlo), (c + w / 2.0, wlo)],
        ] {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    seg,
                    BLACK.stroke_width(2),
                )))
                .map_err(plot_err("fig3"))?;
        }
        chart
            .draw_series(
                v.iter()
                    .filter(|&&x| x < wlo || x > whi)
                    .map(|&x| Cross::new((c, x), 5, RED.stroke_width(2))),
            )
            .map_err(plot_err("fig3"))?;
    }
    root.present().map_err(plot_err("fig3"))?;
    Ok(())
}

/// Fig. 4: the vehicle signals (longitudinal acceleration and pitch rate).
fn fig4_reference(path: &Path, scenario: &mca_cueing::Scenario) -> Result<()> {
    let root = SVGBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err("fig4"))?;
    let panels = root.split_evenly((2, 1));
    let samples: Vec<_> = scenario.samples().collect();
    let series: [Panel<'_>; 2] = [
        (
            "(a) vehicle longitudinal acceleration",
            "a_x (m/s²)",
            samples.iter().map(|s| (s.t, s.a_x)).collect(),
        ),
        (
            "(b) vehicle pitch rate",
            "ω_θ (rad/s)",
            samples.iter().map(|s| (s.t, s.w_pitch)).collect(),
        ),
    ];
    for (area, (title, ylab, pts)) in panels.iter().zip(series) {
        let t0 = pts.first().map_or(0.0, |p| p.0);
        let t1 = pts.last().map_or(1.0, |p| p.0).max(t0 + 1e-6);
        let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let pad = ((hi - lo) * 0.08).max(1e-9);
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
            .map_err(plot_err("fig4"))?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(ylab)
            .draw()
            .map_err(plot_err("fig4"))?;
        chart
            .draw_series(LineSeries::new(pts, BLUE.stroke_width(2)))
            .map_err(plot_err("fig4"))?;
    }
    root.present().map_err(plot_err("fig4"))?;
    Ok(())
}
