//! `mca tune --tune weights|predictor|horizons|washout`: tuning the cueing controller (or the
//! classical washout) for perceptual fidelity over several training drives, with the BOA, the
//! GA or NSGA-II, on [`mca_tuning::fidelity::FidelityProblem`] (objective in its docs and in
//! docs/fidelity.md).
//!
//! Writes `best.toml` (the best candidate's configuration, accepted as is by `mca simulate
//! --config`, or `--washout-config` for the washout), `best.json` (its score per training
//! drive, every run, the washouts' scores, the `resume` record), `runs.csv`, `convergence.csv`
//! and, with NSGA-II, `pareto.csv`, `pareto.svg` and `front/NNN.toml`. The output directory
//! follows the rules of the horizon tuning (never overwritten; `--force`, `--resume`).

use crate::cost::Check;
use crate::drives::{self, Drive};
use crate::output::Input;
use crate::tune::{Progress, Results, TuneArgs, TuneTarget};
use crate::{cost, plots, tune};
use anyhow::{Context, Result};
use mca_cueing::{Channel, ChannelDrive};
use mca_tuning::fidelity::space::check_targets;
use mca_tuning::fidelity::{
    Candidate, ChannelParams, FidelityProblem, HorizonBounds, Param, target_params_on,
};
use mca_tuning::fidelity_files::Finale;
use mca_tuning::fidelity_runs::{self, Baselines, Experiment, FidelityLedger as Ledger, planned};
use mca_tuning::fidelity_setup as setup;
use std::time::Instant;

/// Files written again at the end of a run set (removed at the first write when resuming).
const REGENERATED: [&str; 4] = ["best.toml", "pareto.csv", "pareto.svg", "front"];

/// The base candidate (the washout's or the MPC's configuration), on `--channel` and validated.
fn base_candidate(args: &TuneArgs) -> Result<Candidate> {
    let washout = args.tune.contains(&TuneTarget::Washout);
    setup::check_base_flags(washout, args.fitness.config.is_some())?;
    let base = if washout {
        Candidate::washout(match &args.washout_config {
            Some(p) => crate::read_washout_config(p)?,
            None => Default::default(),
        })
    } else {
        Candidate::Mpc(match &args.fitness.config {
            Some(p) => crate::read_config(p, args.channel)?,
            None => setup::default_mpc(args.channel),
        })
    };
    // Validated now (a bad file is named before any work); a washout with `--channel` in
    // that channel's box, without on Table I's limits.
    Ok(setup::base_on_channel(base, args.channel)?)
}

/// Check the flags against the targets; the parameters (the idle ones said on stderr) and the
/// base candidate.
fn set_up(args: &TuneArgs, given: &[String]) -> Result<(Candidate, Vec<Param>)> {
    let is_given = |id: &str| given.iter().any(|g| g == id);
    check_targets(&args.tune, args.algo, &is_given)?;
    let channel = args.channel.unwrap_or(Channel::Longitudinal);
    let base = base_candidate(args)?;
    let ChannelParams { mut params, idle } = target_params_on(&args.tune, &base, channel)?;
    setup::idle_note(&idle, channel).inspect(|n| eprintln!("{n}"));
    let (f, bound) = (&args.fitness, |id: &str, v| is_given(id).then_some(v));
    let bounds = HorizonBounds {
        np_min: bound("np_min", f.np_min),
        np_max: bound("np_max", f.np_max),
        nc_min: bound("nc_min", f.nc_min),
        nc_max: bound("nc_max", f.nc_max),
    };
    setup::refine(&mut params, &base, &args.range, args.span, bounds)?;
    Ok((base, params))
}

/// After the last run: `best.toml`, NSGA-II's front, the final state files; the best on stdout.
fn finish(
    results: &mut Results,
    (args, experiment): (&TuneArgs, &Experiment<'_>),
    ledger: &Ledger,
    (base, scenarios): (&Candidate, &[ChannelDrive]),
    wall: &dyn Fn() -> f64,
) -> Result<()> {
    let problem = experiment.problem;
    let end = experiment.finale(ledger, base, scenarios)?;
    if let Some(toml) = end.best_toml(problem, args.channel)? {
        results.write("best.toml", toml.as_bytes())?;
    }
    if experiment.nsga() {
        write_front(results, args, experiment, &end)?;
    }
    let result = Some(end.result(experiment));
    results.write_all(experiment.state_files(ledger, true, wall(), result)?)?;
    for line in end.summary(experiment, ledger, wall(), &args.out) {
        println!("{line}");
    }
    Ok(())
}

/// `mca tune --tune weights|predictor|horizons|washout`.
pub fn run(args: TuneArgs, given: &[String]) -> Result<i32> {
    let (base, params) = set_up(&args, given)?;
    let settings = tune::study_settings(&args.budget, args.runs)?;
    Experiment::check_population(args.algo, &settings)?;
    let interrupt = tune::interrupt_flag()?;
    let mut inputs: Vec<Input<'_>> = args.fitness.inputs();
    if let Some(p) = &args.washout_config {
        inputs.push(("--washout-config", p));
    }
    args.results.check(&args.out, &inputs)?;
    let tuned_washout = match (&base, &args.washout_config) {
        (Candidate::Mpc(_), Some(p)) => {
            Some(setup::check_tuned_washout(crate::read_washout_config(p)?)?)
        }
        _ => None,
    };
    let drives = load_drives(&args, &base)?;
    let scenarios: Vec<ChannelDrive> = drives.iter().map(|d| d.scenario.clone()).collect();
    let fs = setup::settings(
        args.lambda_above,
        (args.objective, args.margin),
        args.error,
        args.normalise_by,
        tuned_washout.as_ref(),
    )?;
    let problem = FidelityProblem::new(base.clone(), params.clone(), scenarios.clone(), fs)?
        .with_interrupt(interrupt.clone());
    let key = fidelity_runs::resume_key(
        &args.tune, args.algo, &settings, &fs, args.span, &params, &base, &scenarios,
    )?;
    let (mut results, mut ledger) = Results::open(
        &args.out,
        &inputs,
        &args.results,
        ("best.json", &key),
        &REGENERATED,
        fidelity_runs::ledger,
    )?;
    let todo = (0..args.runs).filter(|&r| !ledger.has(r)).count();
    let samples: Vec<usize> = scenarios.iter().map(ChannelDrive::len).collect();
    let what = (args.tune.as_slice(), args.algo);
    cost::fidelity_runs(what, &settings, &base, &params, &samples, todo)?
        .check(args.results.allow_expensive)?;
    results.create()?;

    let start = Instant::now();
    let wall = || start.elapsed().as_secs_f64();
    // The washouts' points (cheap), judged on the base's channel (the drives are projected on
    // it) and platform, as the normaliser: the default (1, 1 + λ·above) and a tuned one.
    let baselines = Baselines::score(&base, tuned_washout.as_ref(), &scenarios, fs)?;
    let sources: Vec<fidelity_runs::DriveSource> = drives
        .iter()
        .map(|d| (d.file(), d.split.as_str()))
        .collect();
    let experiment = Experiment {
        targets: &args.tune,
        method: args.algo,
        runs: args.runs,
        settings: &settings,
        problem: &problem,
        fidelity: fs,
        drives: Experiment::drives(&problem, &sources),
        baselines: &baselines,
        key: &key,
    };
    let mut progress = Progress::new(todo as u64 * planned(args.algo, &settings));
    let complete = experiment.run_missing(&interrupt, &mut ledger, &mut progress, &mut |l| {
        results.write_all(experiment.state_files(l, false, wall(), None)?)
    })?;
    progress.finish();
    if !complete {
        let state = "best.json";
        return Err(tune::interrupted(&ledger, args.runs, &args.out, state));
    }
    let drives = (&base, scenarios.as_slice());
    finish(&mut results, (&args, &experiment), &ledger, drives, &wall)?;
    // The exit status: implausible samples of the drives (said per drive), failed runs.
    let bad = tune::report_implausible(&base.implausible_samples(&scenarios));
    let which: Vec<String> = ledger.failed().map(|f| f.label()).collect();
    let failed = tune::report_failed_runs(&which, args.runs);
    Ok(crate::status::worst(failed, bad))
}

/// The training drives at the base's sample time.
fn load_drives(args: &TuneArgs, base: &Candidate) -> Result<Vec<Drive>> {
    let specs = drives::expand(&args.fitness.scenarios(args.channel))?;
    let (read, samples) = (&args.fitness.read, args.fitness.samples);
    let allow = args.results.allow_expensive;
    let dt = setup::drive_dt(base);
    drives::load_channel(&specs, read, dt, samples, allow, args.channel)
}

/// NSGA-II's outputs: `pareto.csv`, `front/NNN.toml` and `pareto.svg` (with the washouts' and
/// the base's points).
fn write_front(
    results: &mut Results,
    args: &TuneArgs,
    experiment: &Experiment<'_>,
    end: &Finale,
) -> Result<()> {
    let problem = experiment.problem;
    results.write("pareto.csv", &end.pareto_csv(problem)?)?;
    let dir = results.dir().join("front");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for (name, toml) in end.front_tomls(problem, args.channel)? {
        results.write(&name, toml.as_bytes())?;
    }
    let markers: Vec<plots::Marker> = end
        .markers(experiment.baselines, &args.tune)
        .into_iter()
        .map(|(label, point)| plots::Marker { label, point })
        .collect();
    let pts = end.points();
    results.render("pareto.svg", |path| plots::pareto(path, &pts, &markers))
}
