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
use crate::tune::{Method, Progress, Results, TuneArgs, TuneTarget};
use crate::{cost, plots, status, tune};
use anyhow::{Context, Result, anyhow, bail};
use mca_cueing::{CueingConfig, Scenario, WashoutConfig};
use mca_metaheuristics::EvalCache;
use mca_tuning::TuningError;
use mca_tuning::fidelity::space::{check_targets, normalising_washout};
use mca_tuning::fidelity::{
    Candidate, ChannelParams, FidelityProblem, FidelitySettings, HorizonBounds, Param, ParamRange,
    Score, apply_span, target_params_on,
};
use mca_tuning::fidelity_runs::{
    self, Baselines, Experiment, FailedFidelityRun, FidelityLedger as Ledger, FidelityResult,
    FidelityRun, FrontPoint, planned,
};
use mca_tuning::ledger::{Outcome, RunEvent, RunObserver};
use mca_tuning::progress;
use mca_tuning::run_csv::{fidelity_convergence_csv, fidelity_runs_csv, pareto_csv};
use mca_tuning::study::StudySettings;
use std::sync::Arc;
use std::time::Instant;

/// Files written again at the end of a run set (removed at the first write when resuming).
const REGENERATED: [&str; 4] = ["best.toml", "pareto.csv", "pareto.svg", "front"];

/// The TOML `mca tune` writes for a candidate (`best.toml`, `front/NNN.toml`): without
/// `--channel` (or for a washout) the configuration itself, for `mca simulate --config` (or
/// `--washout-config`; a channel washout cues every channel of `mca simulate --channels all
/// --algorithm washout`); with `--channel C` an MPC's is the `[C]` table of a 6-DoF
/// configuration, for `mca simulate --channels all --config`, `compare --channels all` and
/// `bench --channels all` (the other channels take their defaults). Checked by reading it back
/// ([`Candidate::to_toml_for`]).
fn candidate_toml(cand: &Candidate, channel: Option<mca_cueing::Channel>) -> Result<String> {
    Ok(cand.to_toml_for(channel)?)
}

/// The base candidate (the washout's or the MPC's configuration), on `channel` and validated
/// ([`Candidate::on_channel`]).
fn base_candidate(args: &TuneArgs, channel: mca_cueing::Channel) -> Result<Candidate> {
    let washout = args.tune.contains(&TuneTarget::Washout);
    let base = if washout {
        if args.fitness.config.is_some() {
            bail!(
                "--config is the MPC's base configuration; --tune washout starts from \
                 --washout-config FILE (default: the published values)"
            );
        }
        Candidate::Washout(match &args.washout_config {
            Some(p) => crate::read_washout_config(p)?,
            None => WashoutConfig::default(),
        })
    } else {
        Candidate::Mpc(match &args.fitness.config {
            Some(p) => crate::read_config(p, args.channel)?,
            // `--channel C`: that channel's 6-DoF default; no channel: the longitudinal-only
            // default (the controller `mca simulate` runs), as docs/cli.md says.
            None if args.channel.is_some() => mca_cueing::sixdof::channel_default(channel),
            None => CueingConfig::default(),
        })
    };
    let flag = if washout {
        "--washout-config"
    } else {
        "--config"
    };
    // Validated now (a bad file is named before any work).
    base.on_channel(channel).map_err(|e| match e {
        TuningError::OtherChannel { configured, wanted } => {
            anyhow!("{flag} configures the {configured} channel, but --channel is {wanted}")
        }
        e => anyhow::Error::new(e).context(flag),
    })
}

/// Check the flags against the targets; the parameters (the idle ones said on stderr) and the
/// base candidate.
fn set_up(args: &TuneArgs, given: &[String]) -> Result<(Candidate, Vec<Param>)> {
    let is_given = |id: &str| given.iter().any(|g| g == id);
    check_targets(&args.tune, args.algo, &is_given)?;
    let channel = args.channel.unwrap_or(mca_cueing::Channel::Longitudinal);
    let base = base_candidate(args, channel)?;
    let ChannelParams { mut params, idle } = target_params_on(&args.tune, &base, channel)?;
    if !idle.is_empty() {
        eprintln!(
            "note: --channel {channel}: {} {} no effect on this channel ({}); searched, but \
             {} value does not change the result",
            idle.join(", "),
            if idle.len() == 1 { "has" } else { "have" },
            channel.parts(),
            if idle.len() == 1 { "its" } else { "their" }
        );
    }
    for spec in &args.range {
        spec.parse::<ParamRange>()?.apply(&mut params)?;
    }
    if let Some(span) = args.span {
        apply_span(span, &base, &mut params)?;
    }
    let f = &args.fitness;
    let bound = |id: &str, v: usize| is_given(id).then_some(v);
    HorizonBounds {
        np_min: bound("np_min", f.np_min),
        np_max: bound("np_max", f.np_max),
        nc_min: bound("nc_min", f.nc_min),
        nc_max: bound("nc_max", f.nc_max),
    }
    .apply(&mut params)
    .context("--tune horizons")?;
    Ok((base, params))
}

/// The progress of a fidelity tuning's runs on a [`Progress`] bar.
struct FidelityProgress<'a> {
    bar: &'a mut Progress,
    method: Method,
    runs: usize,
    /// Candidates one run plans.
    planned: u64,
}

impl RunObserver<FidelityRun, FailedFidelityRun> for FidelityProgress<'_> {
    fn event(&mut self, run: usize, event: RunEvent<'_>) {
        let (position, message) = progress::fidelity_event(self.method, run, self.runs, event);
        self.bar.update(position, message);
    }

    fn outcome(&mut self, outcome: &Outcome<FidelityRun, FailedFidelityRun>) {
        let text = progress::fidelity_outcome(self.method, outcome);
        self.bar.end_run(self.planned, text);
    }
}

/// What every write of a fidelity tuning's files needs.
struct Writer<'a> {
    args: &'a TuneArgs,
    base: &'a Candidate,
    params: &'a [Param],
    scenarios: &'a [Scenario],
    experiment: Experiment<'a>,
    start: Instant,
}

impl Writer<'_> {
    fn nsga(&self) -> bool {
        self.args.algo == Method::Nsga2
    }

    /// `runs.csv`, `convergence.csv` and `best.json` of `ledger`.
    fn write_all(
        &self,
        results: &mut Results,
        ledger: &Ledger,
        complete: bool,
        result: Option<FidelityResult<'_>>,
    ) -> Result<()> {
        results.write("runs.csv", &fidelity_runs_csv(ledger, self.params)?)?;
        results.write(
            "convergence.csv",
            &fidelity_convergence_csv(ledger, self.nsga()),
        )?;
        let wall = self.start.elapsed().as_secs_f64();
        let report = self.experiment.report(ledger, complete, wall, result);
        tune::write_json(
            results,
            "best.json",
            &mca_tuning::report_json("best.json", &report)?,
        )
    }

    /// After the last run: the best candidate, its score per drive, `best.toml`; the front; the
    /// final files; the best on stdout.
    fn finish(&self, results: &mut Results, ledger: &Ledger) -> Result<()> {
        let (args, problem) = (self.args, self.experiment.problem);
        let (fs, baselines) = (self.experiment.fidelity, self.experiment.baselines);
        let nsga = self.nsga();
        let front = ledger.merged_front();
        let base_score = fidelity_runs::base_score(self.base, self.scenarios, fs)?;
        let best = match ledger.best_point(nsga, &front) {
            Some((run, x)) => {
                let sc = problem.score(&x)?;
                let toml = candidate_toml(&problem.candidate(&x)?, args.channel)?;
                results.write("best.toml", toml.as_bytes())?;
                Some((run, x, sc))
            }
            None => None,
        };
        if nsga {
            write_front(
                results,
                args,
                problem,
                &front,
                baselines,
                base_score.as_ref(),
            )?;
        }
        let result = FidelityResult {
            base: base_score.as_ref().map(fidelity_runs::ScoreReport::of),
            best: best
                .as_ref()
                .map(|(run, x, sc)| self.experiment.best(*run, x, sc)),
            pareto: nsga.then_some(front.as_slice()),
        };
        self.write_all(results, ledger, true, Some(result))?;
        let wall = self.start.elapsed().as_secs_f64();
        if let Some((run, _, sc)) = &best {
            print_best(args, ledger, *run, sc, baselines, wall);
        }
        if nsga {
            println!(
                "Pareto front: {} points → {}, pareto.svg, front/",
                front.len(),
                args.out.join("pareto.csv").display()
            );
        }
        Ok(())
    }
}

/// The results directory and the ledger: empty, or the runs of the `best.json` resumed.
fn open_ledger(
    args: &TuneArgs,
    inputs: &[Input<'_>],
    key: &serde_json::Value,
) -> Result<(Results, Ledger)> {
    let (results, state) = Results::open_raw(
        &args.out,
        inputs,
        &args.results,
        "best.json",
        key,
        &REGENERATED,
    )?;
    let ledger = match &state {
        Some((path, v)) => {
            let l = fidelity_runs::ledger(&path.display().to_string(), v)
                .map_err(|p| tune::resume_error(&args.out, p))?;
            tune::announce_resumed(path, l.done().count(), l.failed().count());
            l
        }
        None => Ledger::default(),
    };
    Ok((results, ledger))
}

/// `mca tune --tune weights|predictor|horizons|washout`.
pub fn run(args: TuneArgs, given: &[String]) -> Result<i32> {
    let (base, params) = set_up(&args, given)?;
    let settings = tune::study_settings(&args.budget, args.runs)?;
    if args.algo == Method::Nsga2 && settings.population < 4 {
        bail!(
            "--pop {}: NSGA-II needs a population of at least 4",
            settings.population
        );
    }
    let interrupt = tune::interrupt_flag()?;
    let mut inputs: Vec<Input<'_>> = args.fitness.inputs();
    if let Some(p) = &args.washout_config {
        inputs.push(("--washout-config", p));
    }
    args.results.check(&args.out, &inputs)?;
    let tuned_washout = tuned_washout(&args, &base)?;
    let drives = load_drives(&args, &base)?;
    let scenarios: Vec<Scenario> = drives.iter().map(|d| d.scenario.clone()).collect();
    let fs = fidelity_settings(&args, tuned_washout.as_ref())?;
    let problem = FidelityProblem::new(base.clone(), params.clone(), scenarios.clone(), fs)?
        .with_interrupt(interrupt.clone());
    let key = fidelity_runs::resume_key(
        &args.tune, args.algo, &settings, &fs, args.span, &params, &base, &scenarios,
    )?;
    let (mut results, mut ledger) = open_ledger(&args, &inputs, &key)?;
    let todo = (0..args.runs).filter(|&r| !ledger.has(r)).count();
    estimate(&args, &settings, &base, &params, &scenarios, todo)?
        .check(args.results.allow_expensive)?;
    results.create()?;

    let start = Instant::now();
    // The washouts' points (cheap), judged on the tuned channel (the drives are projected on
    // it): the default (1, 1 + λ·above) and a tuned one.
    let channel = args.channel.unwrap_or(mca_cueing::Channel::Longitudinal);
    let baselines = Baselines::score(channel, tuned_washout.as_ref(), &scenarios, fs)?;
    let sources: Vec<fidelity_runs::DriveSource> = drives
        .iter()
        .map(|d| (d.file(), d.split.as_str()))
        .collect();
    let writer = Writer {
        args: &args,
        base: &base,
        params: &params,
        scenarios: &scenarios,
        experiment: Experiment {
            targets: &args.tune,
            method: args.algo,
            runs: args.runs,
            settings: &settings,
            problem: &problem,
            fidelity: fs,
            drives: Experiment::drives(&problem, &sources),
            baselines: &baselines,
            key: &key,
        },
        start,
    };
    let all_integer = params.iter().all(|p| p.integer);
    let cache = all_integer.then(|| Arc::new(EvalCache::new()));
    let mut progress = Progress::new(todo as u64 * planned(args.algo, &settings));
    let complete = fidelity_runs::run_missing(
        &problem,
        args.algo,
        args.runs,
        &settings,
        cache.as_ref(),
        &baselines.reference(),
        &interrupt,
        &mut ledger,
        &mut FidelityProgress {
            bar: &mut progress,
            method: args.algo,
            runs: args.runs,
            planned: planned(args.algo, &settings),
        },
        &mut |l| writer.write_all(&mut results, l, false, None),
    )?;
    progress.finish();
    if !complete {
        return Err(tune::interrupted(
            &ledger,
            args.runs,
            &args.out,
            "best.json",
        ));
    }
    writer.finish(&mut results, &ledger)?;
    Ok(exit_status(&args, &base, &scenarios, &ledger))
}

/// The tuned washout to score next to an MPC tuning (`--washout-config`).
fn tuned_washout(args: &TuneArgs, base: &Candidate) -> Result<Option<WashoutConfig>> {
    match (base, &args.washout_config) {
        (Candidate::Mpc(_), Some(p)) => {
            let w = crate::read_washout_config(p)?;
            w.validate().context("--washout-config")?;
            Ok(Some(w))
        }
        _ => Ok(None),
    }
}

/// The training drives at the base's sample time.
fn load_drives(args: &TuneArgs, base: &Candidate) -> Result<Vec<Drive>> {
    let dt = match base {
        Candidate::Mpc(c) => c.dt,
        Candidate::Washout(_) => CueingConfig::default().dt,
    };
    let specs = drives::expand(&args.fitness.scenarios(args.channel))?;
    drives::load_channel(
        &specs,
        &args.fitness.read,
        dt,
        args.fitness.samples,
        args.results.allow_expensive,
        args.channel,
    )
}

/// The objective's settings of the flags (`tuned`: the `--washout-config` washout).
fn fidelity_settings(args: &TuneArgs, tuned: Option<&WashoutConfig>) -> Result<FidelitySettings> {
    let normalise_by = normalising_washout(args.normalise_by, tuned)?;
    Ok(FidelitySettings {
        lambda_above: args.lambda_above,
        objective: args.objective,
        margin: args.margin,
        normalise_by,
        best_of_default: args.normalise_by == tune::NormaliseBy::Both,
        error: args.error,
    })
}

/// The cost estimate of the `todo` runs still to do, plus the re-scoring.
fn estimate(
    args: &TuneArgs,
    settings: &StudySettings,
    base: &Candidate,
    params: &[Param],
    scenarios: &[Scenario],
    todo: usize,
) -> Result<cost::Estimate> {
    let samples: Vec<usize> = scenarios.iter().map(Scenario::len).collect();
    let what = (args.tune.as_slice(), args.algo);
    Ok(cost::fidelity_runs(
        what, settings, base, params, &samples, todo,
    )?)
}

/// NSGA-II's outputs: `pareto.csv`, `front/NNN.toml` and `pareto.svg` (with the washouts' and
/// the base's points).
fn write_front(
    results: &mut Results,
    args: &TuneArgs,
    problem: &FidelityProblem,
    front: &[FrontPoint],
    baselines: &Baselines,
    base_score: Option<&Score>,
) -> Result<()> {
    results.write("pareto.csv", &pareto_csv(front, problem.params())?)?;
    let dir = results.dir().join("front");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for (i, p) in front.iter().enumerate() {
        let c = problem.candidate(&p.x)?;
        let toml = candidate_toml(&c, args.channel)?;
        results.write(&format!("front/{i:03}.toml"), toml.as_bytes())?;
    }
    let d = &baselines.default_washout;
    let mut markers = vec![plots::Marker {
        label: "default washout".into(),
        point: (d.e_f, d.e_w),
    }];
    if let Some(s) = baselines.tuned_washout.as_ref().filter(|s| s.accepted()) {
        markers.push(plots::Marker {
            label: "tuned washout (--washout-config)".into(),
            point: (s.e_f, s.e_w),
        });
    }
    if let Some(s) = base_score.filter(|s| s.accepted()) {
        markers.push(plots::Marker {
            label: if args.tune.contains(&TuneTarget::Washout) {
                "base washout (--washout-config)".into()
            } else {
                "base MPC configuration".into()
            },
            point: (s.e_f, s.e_w),
        });
    }
    let pts: Vec<(f64, f64)> = front.iter().map(|p| (p.e_f, p.e_w)).collect();
    results.render("pareto.svg", |path| plots::pareto(path, &pts, &markers))
}

/// Print the best candidate (run `run`, score `sc`) and its score per drive.
fn print_best(
    args: &TuneArgs,
    ledger: &Ledger,
    run: usize,
    sc: &Score,
    baselines: &Baselines,
    wall: f64,
) {
    let evals: usize = ledger.done().map(|r| r.evaluations).sum();
    let d = &baselines.default_washout;
    println!(
        "best: {} run {run}: J = {:.4} (e_f {:.4}, e_w {:.4}; the default washout: e_f {:.4}, \
         e_w {:.4}); {evals} evaluations, {wall:.1} s → {}",
        args.algo.label(),
        sc.fitness(),
        sc.e_f,
        sc.e_w,
        d.e_f,
        d.e_w,
        args.out.join("best.toml").display()
    );
    for d in &sc.drives {
        println!(
            "  {:<40} f̂ RMSE {:.4} ({:.3}× washout), ω̂ RMSE {:.5} ({:.3}×), above threshold {:.2} s",
            d.drive,
            d.metrics.rmse_f_hat,
            d.n_f,
            d.metrics.rmse_w_hat,
            d.n_w,
            d.metrics.time_above_w_threshold
        );
    }
}

/// The exit status: implausible samples of the drives (said per drive), failed runs.
fn exit_status(args: &TuneArgs, base: &Candidate, scenarios: &[Scenario], ledger: &Ledger) -> i32 {
    let bad = tune::report_implausible(&base.implausible_samples(scenarios));
    let which: Vec<String> = ledger.failed().map(|f| f.label()).collect();
    status::worst(tune::report_failed_runs(&which, args.runs), bad)
}
