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
use crate::output::{self, Input};
use crate::tune::{AlgoArg, Progress, RESULT_FILES, Results, TuneArgs, TuneTarget};
use crate::{Interrupted, cost, plots, status, tune};
use anyhow::{Context, Result, bail};
use mca_cueing::{CueingConfig, Scenario, WashoutConfig};
use mca_metaheuristics::{
    EvalCache, Ga, GaOperators, GenerationInfo, IterationInfo, Nsga2, Runner, Stall, dominates,
};
use mca_tuning::fidelity::{
    Candidate, FidelityProblem, FidelitySettings, Param, Score, target_params,
};
use mca_tuning::ledger::{Entry, Outcome};
use mca_tuning::study::{Algo, StudySettings};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Files written again at the end of a run set (removed at the first write when resuming).
const REGENERATED: [&str; 4] = ["best.toml", "pareto.csv", "pareto.svg", "front"];

/// Flags of the paper's horizon tuning only.
const HORIZON_ONLY: [(&str, &str); 4] = [
    ("w_com", "--w-com"),
    ("cost", "--cost"),
    ("threshold", "--threshold"),
    ("j_com_max", "--j-com-max"),
];

/// Horizon bounds, allowed with `--tune horizons` (they override its ranges).
const HORIZON_BOUNDS: [(&str, &str); 4] = [
    ("np_min", "--np-min"),
    ("np_max", "--np-max"),
    ("nc_min", "--nc-min"),
    ("nc_max", "--nc-max"),
];

/// One point of a Pareto front.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrontPoint {
    /// The run that found it.
    pub run: usize,
    /// Search coordinates (log10 of the value for a log parameter).
    pub x: Vec<f64>,
    /// The parameter values.
    pub values: Vec<f64>,
    /// `e_f`.
    pub e_f: f64,
    /// `e_ω` (with the threshold term).
    pub e_w: f64,
}

/// One entry of a run's convergence history (`None` while no candidate is accepted).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Conv {
    /// Iteration or generation (0 = the initial population).
    pub iteration: usize,
    /// Best `J = e_f + e_ω` so far (NSGA-II: the smallest on the current front).
    pub best: Option<f64>,
    /// Mean `J` of the population's accepted members (NSGA-II: of the front).
    pub mean: Option<f64>,
    /// NSGA-II: members of the current front.
    pub front_size: Option<usize>,
    /// NSGA-II: hypervolume of the current front (reference point in `best.json`).
    pub hypervolume: Option<f64>,
}

/// A completed run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunOut {
    /// `ga`, `boa` or `nsga2`.
    pub algo: String,
    /// Run number (0-based).
    pub run: usize,
    /// Seed.
    pub seed: u64,
    /// The best point (NSGA-II: the front point of smallest `J`).
    pub x: Vec<f64>,
    /// Its parameter values.
    pub values: Vec<f64>,
    /// Its `J = e_f + e_ω`.
    pub fitness: f64,
    /// Its `e_f`.
    pub e_f: f64,
    /// Its `e_ω`.
    pub e_w: f64,
    /// Objective calls.
    pub evaluations: usize,
    /// Cache hits (only when every parameter is an integer).
    pub cache_hits: usize,
    /// Rejected candidates.
    pub rejections: usize,
    /// Iterations (generations) after the initial population.
    pub iterations: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Convergence history.
    pub convergence: Vec<Conv>,
    /// NSGA-II: the run's front.
    pub front: Option<Vec<FrontPoint>>,
}

/// A run that found no accepted candidate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailedOut {
    /// `ga`, `boa` or `nsga2`.
    pub algo: String,
    /// Run number.
    pub run: usize,
    /// Seed.
    pub seed: u64,
    /// Objective calls made.
    pub evaluations: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Why (the optimiser's error).
    pub reason: String,
}

impl Entry for RunOut {
    type Key = usize;
    type Order = usize;
    fn key(&self) -> usize {
        self.run
    }
    fn order(run: usize) -> usize {
        run
    }
}

impl Entry for FailedOut {
    type Key = usize;
    type Order = usize;
    fn key(&self) -> usize {
        self.run
    }
    fn order(run: usize) -> usize {
        run
    }
}

/// The runs so far, by run number.
type Ledger = mca_tuning::ledger::Ledger<RunOut, FailedOut>;

/// The completed run of the smallest `J` (the first of equal ones).
fn best(l: &Ledger) -> Option<&RunOut> {
    l.done().min_by(|a, b| a.fitness.total_cmp(&b.fitness))
}

/// The seed of run `r`: as the study for the GA and the BOA (`seed + 1000·a + r`), `seed +
/// 3000 + r` for NSGA-II.
fn seed_of(algo: AlgoArg, s: &StudySettings, run: usize) -> u64 {
    match algo {
        AlgoArg::Ga => s.seed(Algo::Ga, run),
        AlgoArg::Boa => s.seed(Algo::Boa, run),
        _ => s.base_seed.wrapping_add(3000).wrapping_add(run as u64),
    }
}

/// Candidates one run examines (objective calls plus cache hits), for the progress bar.
fn planned(algo: AlgoArg, s: &StudySettings) -> u64 {
    match algo {
        AlgoArg::Nsga2 => (s.population * (s.iterations + 1)) as u64,
        AlgoArg::Boa => s.planned_candidates(Algo::Boa),
        _ => s.candidate_budget() as u64,
    }
}

fn label(algo: AlgoArg) -> &'static str {
    match algo {
        AlgoArg::Ga => "GA",
        AlgoArg::Boa => "BOA",
        AlgoArg::Nsga2 => "NSGA-II",
        AlgoArg::Tae => "TAE",
    }
}

fn fin(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The channel of a base configuration file: `--channel`'s, which the file may state
/// (`channel = "…"`) or leave at the default.
fn own_channel(
    file: mca_cueing::Channel,
    wanted: mca_cueing::Channel,
    flag: &str,
) -> Result<mca_cueing::Channel> {
    if file != wanted && file != mca_cueing::Channel::default() {
        bail!("{flag} configures the {file} channel, but --channel is {wanted}");
    }
    Ok(wanted)
}

/// What a search variable needs of the channel to act on it: `Some("tilt")` (tilt
/// coordination), `Some("translation")`, `Some("rotation")`, or `None` (every channel).
fn needs(name: &str) -> Option<&'static str> {
    match name {
        "limits.tilt_rate_max"
        | "pitch_target_tau"
        | "weights.w_tilt"
        | "weights.dw_tilt"
        | "weights.w_rot" => Some("tilt"),
        "excess_above" | "excess_tau" | "transient_hz" | "weights.f_hat" | "weights.x"
        | "weights.v" => Some("translation"),
        "weights.w_hat" | "weights.theta" | "weights.w_pitch" | "weights.dw_pitch"
        | "decay_tau_w" => Some("rotation"),
        n if n.starts_with("tilt.") => Some("tilt"),
        n if n.starts_with("translational.") => Some("translation"),
        n if n.starts_with("rotational.") => Some("rotation"),
        _ => None,
    }
}

/// Whether search variable `name` can change anything on `channel` (the vertical channel has no
/// rotation and no tilt, the yaw channel no translation and no tilt; `mca_cueing::channel`).
fn acts_on(channel: mca_cueing::Channel, name: &str) -> bool {
    match needs(name) {
        Some("tilt") => channel.has_tilt(),
        Some("translation") => channel.translation().is_some(),
        Some("rotation") => channel.rotation().is_some(),
        _ => true,
    }
}

/// The parts of a channel, for messages.
fn channel_parts(channel: mca_cueing::Channel) -> &'static str {
    use mca_cueing::Channel;
    match channel {
        Channel::Longitudinal => "surge and pitch, tilt-coordinated",
        Channel::Lateral => "sway and roll, tilt-coordinated",
        Channel::Vertical => "heave only: no rotation, no tilt coordination",
        Channel::Yaw => "yaw only: no translation, no specific force, no tilt coordination",
    }
}

/// The TOML `mca tune` writes for a candidate (`best.toml`, `front/NNN.toml`): without
/// `--channel` (or for a washout) the configuration itself, for `mca simulate --config` (or
/// `--washout-config`; a channel washout cues every channel of `mca simulate --channels all --algorithm
/// washout`); with `--channel C` an MPC's is the `[C]` table of a 6-DoF configuration, for
/// `mca simulate --channels all --config`, `compare --channels all` and `bench --channels all` (the other channels take their
/// defaults). Checked by reading it back.
fn candidate_toml(cand: &Candidate, channel: Option<mca_cueing::Channel>) -> Result<String> {
    Ok(cand.to_toml_for(channel)?)
}

/// Score one fixed candidate on the drives (normalised by the default washout, as the tuning).
fn score_fixed(c: &Candidate, drives: &[Scenario], s: FidelitySettings) -> Result<Score> {
    // A parameter set to the value the candidate already has.
    let (name, v) = match c {
        Candidate::Mpc(cfg) => ("weights.f_hat", cfg.weights.f_hat),
        Candidate::Washout(w) => ("tilt.rate_max", w.tilt.rate_max),
    };
    let p = FidelityProblem::new(
        c.clone(),
        vec![Param::linear(name, v, v)],
        drives.to_vec(),
        s,
    )?;
    Ok(p.score(&[v])?)
}

/// Check the flags against the targets; the parameters and the base candidate.
fn set_up(args: &TuneArgs, given: &[String]) -> Result<(Candidate, Vec<Param>)> {
    let is_given = |id: &str| given.iter().any(|g| g == id);
    let t = &args.tune;
    if t.contains(&TuneTarget::PaperHorizons) {
        bail!(
            "--tune paper-horizons (the paper's horizon tuning) cannot be combined with the \
             fidelity targets weights, predictor, horizons, washout"
        );
    }
    let washout = t.contains(&TuneTarget::Washout);
    if washout && t.len() > 1 {
        bail!(
            "--tune washout tunes the classical washout; it cannot be combined with the MPC \
             targets (weights, predictor, horizons)"
        );
    }
    if let Some(d) = t.iter().enumerate().find(|(i, x)| t[..*i].contains(x)) {
        bail!("--tune names `{}` twice", d.1.as_str());
    }
    if args.algo == AlgoArg::Tae {
        bail!(
            "--algo tae evaluates the paper's trial-and-error horizons; the fidelity targets \
             are tuned with --algo boa, ga or nsga2"
        );
    }
    for (id, flag) in HORIZON_ONLY {
        if is_given(id) {
            bail!(
                "{flag} belongs to the paper's horizon fitness (eq. 16–18), not to the fidelity \
                 objective of --tune {} (see docs/fidelity.md)",
                t[0].as_str()
            );
        }
    }
    if !t.contains(&TuneTarget::Horizons) {
        if let Some((_, flag)) = HORIZON_BOUNDS.iter().find(|(id, _)| is_given(id)) {
            bail!("{flag} bounds the searched horizons: only with --tune horizons");
        }
    }
    let channel = args.channel.unwrap_or(mca_cueing::Channel::Longitudinal);
    let base = if washout {
        if args.fitness.config.is_some() {
            bail!(
                "--config is the MPC's base configuration; --tune washout starts from \
                 --washout-config FILE (default: the published values)"
            );
        }
        let mut w = match &args.washout_config {
            Some(p) => crate::read_washout_config(p)?,
            None => WashoutConfig::default(),
        };
        w.channel = own_channel(w.channel, channel, "--washout-config")?;
        Candidate::Washout(w)
    } else {
        let mut c = match &args.fitness.config {
            Some(p) => crate::read_config(p, args.channel)?,
            // `--channel C`: that channel's 6-DoF default; no channel: the longitudinal-only
            // default (the controller `mca simulate` runs), as docs/cli.md says.
            None if args.channel.is_some() => mca_cueing::sixdof::channel_default(channel),
            None => CueingConfig::default(),
        };
        c.channel = own_channel(c.channel, channel, "--config")?;
        Candidate::Mpc(c)
    };
    // Validate the base now (a bad file is named before any work).
    match &base {
        Candidate::Mpc(c) => {
            c.validate().context("--config")?;
        }
        Candidate::Washout(w) => {
            w.validate().context("--washout-config")?;
        }
    }
    let mut params = Vec::new();
    let mut idle = Vec::new();
    for target in t {
        let these = target_params(*target, &base)?;
        let (acting, without): (Vec<&Param>, Vec<&Param>) =
            these.iter().partition(|p| acts_on(channel, &p.name));
        if acting.is_empty() {
            let what = match needs(&these[0].name) {
                Some("tilt") => "tilt coordination",
                Some("translation") => "translation (specific force)",
                _ => "rotation",
            };
            bail!(
                "--tune {} cannot be tuned on the {channel} channel: {} {} on its {what}, which \
                 the {channel} channel does not have ({}); choose another --tune target or \
                 --channel",
                target.as_str(),
                these
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                if these.len() == 1 { "acts" } else { "act" },
                channel_parts(channel)
            );
        }
        idle.extend(without.iter().map(|p| p.name.clone()));
        params.extend(these);
    }
    if !idle.is_empty() {
        eprintln!(
            "note: --channel {channel}: {} {} no effect on this channel ({}); searched, but \
             {} value does not change the result",
            idle.join(", "),
            if idle.len() == 1 { "has" } else { "have" },
            channel_parts(channel),
            if idle.len() == 1 { "its" } else { "their" }
        );
    }
    for spec in &args.range {
        let bad = |why: &str| anyhow::anyhow!("--range {spec:?}: {why}");
        let (name, lohi) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected NAME=LO:HI, e.g. weights.w_rot=1e-2:1e8"))?;
        let (lo, hi) = lohi
            .split_once(':')
            .ok_or_else(|| bad("expected NAME=LO:HI, e.g. weights.w_rot=1e-2:1e8"))?;
        let num = |v: &str| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(&format!("{v:?} is not a finite number")))
        };
        let (lo, hi) = (num(lo)?, num(hi)?);
        let names = params.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
        let Some(p) = params.iter_mut().find(|p| p.name == name.trim()) else {
            return Err(bad(&format!(
                "not a tuned variable of this --tune; they are: {}",
                names.join(", ")
            )));
        };
        if lo >= hi
            || (p.log && lo <= 0.0)
            || (p.integer && (lo < 1.0 || lo.fract() != 0.0 || hi.fract() != 0.0))
        {
            return Err(bad(if p.log {
                "need 0 < LO < HI (a log-scaled variable)"
            } else if p.integer {
                "need integers 1 ≤ LO < HI"
            } else {
                "need LO < HI"
            }));
        }
        (p.lo, p.hi) = (lo, hi);
    }
    if let Some(span) = args.span {
        if !(span.is_finite() && span > 0.0) {
            bail!(
                "--span {}: must be a positive number (decades for log parameters)",
                mca_cueing::error::num(span)
            );
        }
        for p in params.iter_mut() {
            // An unset optional field (decay_tau_w, tilt_rate_max) centres on its range.
            let centre = base.get(&p.name).unwrap_or_else(|| {
                let (a, b) = p.search_bounds();
                p.value((a + b) / 2.0)
            });
            *p = p.around(centre, span);
        }
    }
    let f = &args.fitness;
    for p in params.iter_mut() {
        match p.name.as_str() {
            "np" if is_given("np_min") || is_given("np_max") => {
                if is_given("np_min") {
                    p.lo = f.np_min as f64;
                }
                if is_given("np_max") {
                    p.hi = f.np_max as f64;
                }
            }
            "nc" if is_given("nc_min") || is_given("nc_max") => {
                if is_given("nc_min") {
                    p.lo = f.nc_min as f64;
                }
                if is_given("nc_max") {
                    p.hi = f.nc_max as f64;
                }
            }
            _ => {}
        }
        if p.integer && !(p.lo >= 1.0 && p.lo <= p.hi) {
            bail!(
                "--tune horizons: bad bounds for {}: [{}, {}] (need 1 ≤ min ≤ max)",
                p.name,
                p.lo,
                p.hi
            );
        }
    }
    Ok((base, params))
}

/// The `resume` record: everything that must be equal for `--resume` to continue the runs.
fn resume_key(
    args: &TuneArgs,
    s: &StudySettings,
    base: &Candidate,
    params: &[Param],
    drives: &[Drive],
) -> Result<serde_json::Value> {
    let v = serde_json::json!({
        "command": "tune",
        "tune": args.tune.iter().map(|t| t.as_str()).collect::<Vec<_>>(),
        "algo": args.algo.as_str(),
        "population": s.population,
        "iterations": s.iterations,
        "seed": s.base_seed,
        "lambda_above": args.lambda_above,
        "objective": args.objective.as_str(),
        "span": args.span,
        "params": params,
        "base": base.to_toml_string(),
        "drives": drives.iter().map(|d| serde_json::json!({
            "name": d.scenario.name(),
            "samples": d.scenario.len(),
            "fingerprint": tune::fingerprint(&d.scenario),
        })).collect::<Vec<_>>(),
    });
    let mut v = v;
    // Only when set, so that the key of a run without them is what it was before.
    if args.margin != 0.0 {
        v["margin"] = serde_json::json!(args.margin);
    }
    if args.error != mca_tuning::fidelity::ErrorMeasure::Rmse {
        v["error"] = serde_json::json!(args.error.as_str());
    }
    match args.normalise_by {
        tune::NormaliseArg::Default => {}
        tune::NormaliseArg::Tuned => v["normalise_by"] = serde_json::json!("tuned"),
        tune::NormaliseArg::Both => v["normalise_by"] = serde_json::json!("both"),
    }
    Ok(serde_json::from_str(&serde_json::to_string(&v)?)?)
}

/// Parse the runs of a resumed `best.json`.
fn parse_ledger(path: &Path, v: &serde_json::Value) -> Result<Ledger> {
    let done: Vec<RunOut> = tune::resume_list(path, v, "runs")?;
    let failed: Vec<FailedOut> = tune::resume_list(path, v, "failed")?;
    eprintln!(
        "--resume: {} completed and {} failed runs recorded in {}",
        done.len(),
        failed.len(),
        path.parent().unwrap_or(path).display()
    );
    Ok(Ledger::from_parts(done, failed))
}

/// What one run produced.
enum RunResult {
    Done(RunOut),
    Failed(FailedOut),
    Interrupted,
}

/// Run `run` of `algo` on `problem`.
#[allow(clippy::too_many_arguments)]
fn one_run(
    problem: &FidelityProblem,
    algo: AlgoArg,
    run: usize,
    runs: usize,
    s: &StudySettings,
    cache: Option<&Arc<EvalCache>>,
    reference: &[f64],
    progress: &mut Progress,
    interrupt: &AtomicBool,
) -> Result<RunResult> {
    let seed = seed_of(algo, s, run);
    let name = label(algo);
    let tag = format!("{name} {}/{runs}", run + 1);
    let params = problem.params();
    let values =
        |x: &[f64]| -> Vec<f64> { params.iter().zip(x).map(|(p, &xi)| p.value(xi)).collect() };
    let start = Instant::now();
    let mut conv = Vec::new();
    progress.update(0, format!("| {tag}: initial population"));
    let failed = |e: &mca_metaheuristics::Error, start: Instant| -> Option<FailedOut> {
        match e {
            mca_metaheuristics::Error::RunFailed { evaluations, .. } => Some(FailedOut {
                algo: algo.as_str().into(),
                run,
                seed,
                evaluations: *evaluations,
                seconds: start.elapsed().as_secs_f64(),
                reason: e.to_string(),
            }),
            _ => None,
        }
    };
    let interrupted = || interrupt.load(Ordering::Relaxed);
    let out = if algo == AlgoArg::Nsga2 {
        let nsga = Nsga2::new(s.population).reference_point(reference.to_vec());
        let mut obs = |g: &GenerationInfo<'_>| {
            let j: Vec<f64> = g.front_objectives.chunks(2).map(|o| o[0] + o[1]).collect();
            let best = j.iter().copied().fold(f64::INFINITY, f64::min);
            let mean = j.iter().sum::<f64>() / j.len().max(1) as f64;
            conv.push(Conv {
                iteration: g.record.generation,
                best: fin(best),
                mean: (!j.is_empty()).then_some(mean).and_then(fin),
                front_size: Some(g.record.front_size),
                hypervolume: g.record.hypervolume,
            });
            progress.update(
                g.record.evaluations as u64,
                format!(
                    "| {tag} gen {} | {} evals, {} rejected | front {}, best J {}",
                    g.record.generation,
                    g.record.evaluations,
                    g.record.rejections,
                    g.record.front_size,
                    fmt(best)
                ),
            );
        };
        let res = Runner::multi_objective(problem)
            .max_iterations(s.iterations)
            .seed(seed)
            .observer(&mut obs)
            .run(nsga);
        if interrupted() {
            return Ok(RunResult::Interrupted);
        }
        let rep = match res {
            Ok(r) => r,
            Err(e) => match failed(&e, start) {
                Some(f) => return Ok(RunResult::Failed(f)),
                None => return Err(e.into()),
            },
        };
        let front: Vec<FrontPoint> = rep
            .front
            .iter()
            .map(|p| FrontPoint {
                run,
                x: p.x.clone(),
                values: values(&p.x),
                e_f: p.objectives[0],
                e_w: p.objectives[1],
            })
            .collect();
        let Some(b) = front
            .iter()
            .min_by(|a, b| (a.e_f + a.e_w).total_cmp(&(b.e_f + b.e_w)))
        else {
            bail!("NSGA-II returned an empty front");
        };
        RunOut {
            algo: algo.as_str().into(),
            run,
            seed,
            x: b.x.clone(),
            values: b.values.clone(),
            fitness: b.e_f + b.e_w,
            e_f: b.e_f,
            e_w: b.e_w,
            evaluations: rep.evaluations,
            cache_hits: 0,
            rejections: rep.rejections,
            iterations: rep.generations,
            seconds: start.elapsed().as_secs_f64(),
            convergence: conv,
            front: Some(front),
        }
    } else {
        let mut obs = |info: &IterationInfo<'_>| {
            conv.push(Conv {
                iteration: info.iteration,
                best: fin(info.best_fitness),
                mean: fin(info.mean_fitness),
                front_size: None,
                hypervolume: None,
            });
            progress.update(
                (info.evaluations + info.cache_hits) as u64,
                format!(
                    "| {tag} it {} | {} evals, {} rejected | best J {}",
                    info.iteration,
                    info.evaluations,
                    info.rejections,
                    fmt(info.best_fitness)
                ),
            );
        };
        let mut runner = Runner::new(problem).seed(seed).observer(&mut obs);
        if let Some(c) = cache {
            runner = runner.cache(c.clone());
        }
        let res = if algo == AlgoArg::Ga {
            runner
                .max_iterations(s.iterations)
                .stall(Stall::default())
                .run(Ga::new(s.population).operators(GaOperators::Auto))
        } else {
            runner
                .max_evaluations(s.candidate_budget())
                .run(mca_tuning::study::study_boa(s.population))
        };
        if interrupted() {
            return Ok(RunResult::Interrupted);
        }
        let rep = match res {
            Ok(r) => r,
            Err(e) => match failed(&e, start) {
                Some(f) => return Ok(RunResult::Failed(f)),
                None => return Err(e.into()),
            },
        };
        // The split of the best fitness into its two objectives (one more candidate).
        let sc = problem.score(&rep.best_point)?;
        if interrupted() {
            return Ok(RunResult::Interrupted);
        }
        if !sc.accepted() {
            bail!(
                "the best point of {name} run {run} is rejected on re-evaluation ({}); the \
                 objective is not deterministic",
                sc.rejected.unwrap_or_default()
            );
        }
        RunOut {
            algo: algo.as_str().into(),
            run,
            seed,
            x: rep.best_point.clone(),
            values: values(&rep.best_point),
            fitness: rep.best_fitness,
            e_f: sc.e_f,
            e_w: sc.e_w,
            evaluations: rep.evaluations,
            cache_hits: rep.cache_hits,
            rejections: rep.rejections,
            iterations: rep.iterations,
            seconds: start.elapsed().as_secs_f64(),
            convergence: conv,
            front: None,
        }
    };
    Ok(RunResult::Done(out))
}

fn fmt(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "—".into()
    }
}

/// `runs.csv` of a fidelity tuning: one row per run, the best point's parameter values last.
fn runs_csv(l: &Ledger, params: &[Param]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = "algo,run,seed,fitness,e_f,e_w,front_size,evaluations,\
                                   cache_hits,rejections,iterations,seconds,status,reason"
        .split(',')
        .map(str::to_string)
        .collect();
    header.extend(params.iter().map(|p| p.name.clone()));
    w.write_record(&header)?;
    let mut rows: Vec<(usize, Vec<String>)> = Vec::new();
    for r in l.done() {
        let mut row = vec![
            r.algo.clone(),
            r.run.to_string(),
            r.seed.to_string(),
            r.fitness.to_string(),
            r.e_f.to_string(),
            r.e_w.to_string(),
            r.front
                .as_ref()
                .map_or(String::new(), |f| f.len().to_string()),
            r.evaluations.to_string(),
            r.cache_hits.to_string(),
            r.rejections.to_string(),
            r.iterations.to_string(),
            format!("{:.3}", r.seconds),
            "ok".into(),
            String::new(),
        ];
        row.extend(r.values.iter().map(|v| v.to_string()));
        rows.push((r.run, row));
    }
    for f in l.failed() {
        let mut row = vec![
            f.algo.clone(),
            f.run.to_string(),
            f.seed.to_string(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            f.evaluations.to_string(),
            String::new(),
            String::new(),
            String::new(),
            format!("{:.3}", f.seconds),
            "failed".into(),
            f.reason.clone(),
        ];
        row.extend(params.iter().map(|_| String::new()));
        rows.push((f.run, row));
    }
    rows.sort_by_key(|r| r.0);
    for (_, r) in rows {
        w.write_record(&r)?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("runs.csv: {e}"))
}

/// `convergence.csv`: `algo,run,iteration,best,mean` (NSGA-II: `,front_size,hypervolume`).
fn convergence_csv(l: &Ledger, nsga: bool) -> Vec<u8> {
    let o = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let mut s = String::from("algo,run,iteration,best,mean");
    if nsga {
        s.push_str(",front_size,hypervolume");
    }
    s.push('\n');
    for r in l.done() {
        for c in &r.convergence {
            s.push_str(&format!(
                "{},{},{},{},{}",
                r.algo,
                r.run,
                c.iteration,
                o(c.best),
                o(c.mean)
            ));
            if nsga {
                s.push_str(&format!(
                    ",{},{}",
                    c.front_size.map_or(String::new(), |v| v.to_string()),
                    o(c.hypervolume)
                ));
            }
            s.push('\n');
        }
    }
    s.into_bytes()
}

/// The non-dominated union of the runs' fronts (each objective pair once), by `e_f`.
fn merged_front(l: &Ledger) -> Vec<FrontPoint> {
    let all: Vec<&FrontPoint> = l.done().flat_map(|r| r.front.iter().flatten()).collect();
    let mut out: Vec<FrontPoint> = Vec::new();
    for p in &all {
        let o = [p.e_f, p.e_w];
        let dominated = all.iter().any(|q| dominates(&[q.e_f, q.e_w], &o));
        let seen = out.iter().any(|q| q.e_f == p.e_f && q.e_w == p.e_w);
        if !dominated && !seen {
            out.push((*p).clone());
        }
    }
    out.sort_by(|a, b| a.e_f.total_cmp(&b.e_f).then(a.e_w.total_cmp(&b.e_w)));
    out
}

/// `pareto.csv`: `index,run,<parameter values>,e_f,e_w`.
fn pareto_csv(front: &[FrontPoint], params: &[Param]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["index".to_string(), "run".into()];
    header.extend(params.iter().map(|p| p.name.clone()));
    header.extend(["e_f".into(), "e_w".into()]);
    w.write_record(&header)?;
    for (i, p) in front.iter().enumerate() {
        let mut row = vec![format!("{i:03}"), p.run.to_string()];
        row.extend(p.values.iter().map(|v| v.to_string()));
        row.extend([p.e_f.to_string(), p.e_w.to_string()]);
        w.write_record(&row)?;
    }
    w.into_inner()
        .map_err(|e| anyhow::anyhow!("pareto.csv: {e}"))
}

/// A score as JSON (`null` for the infinite objectives of a rejected candidate).
fn score_json(s: &Score) -> serde_json::Value {
    serde_json::json!({
        "accepted": s.accepted(),
        "rejected": s.rejected,
        "fitness": fin(s.fitness()),
        "e_f": fin(s.e_f),
        "e_w": fin(s.e_w),
        "worst": fin(s.worst),
        "drives": s.drives,
    })
}

/// `mca tune --tune weights|predictor|horizons|washout`.
pub fn run(args: TuneArgs, given: &[String]) -> Result<i32> {
    let (base, params) = set_up(&args, given)?;
    let settings = tune::study_settings(&args.budget, args.runs)?;
    if args.algo == AlgoArg::Nsga2 && settings.population < 4 {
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
    output::check_resumable(
        &args.out,
        &RESULT_FILES,
        &inputs,
        args.results.force,
        args.results.resume,
    )?;
    // The tuned washout to score next to an MPC tuning.
    let tuned_washout = match (&base, &args.washout_config) {
        (Candidate::Mpc(_), Some(p)) => {
            let w = crate::read_washout_config(p)?;
            w.validate().context("--washout-config")?;
            Some(w)
        }
        _ => None,
    };
    let dt = match &base {
        Candidate::Mpc(c) => c.dt,
        Candidate::Washout(_) => CueingConfig::default().dt,
    };
    let specs = drives::expand(&args.fitness.scenarios(args.channel))?;
    let drives = drives::load_channel(
        &specs,
        &args.fitness.read,
        dt,
        args.fitness.samples,
        args.results.allow_expensive,
        args.channel,
    )?;
    let scenarios: Vec<Scenario> = drives.iter().map(|d| d.scenario.clone()).collect();
    let normalise_by = match (args.normalise_by, &tuned_washout) {
        (tune::NormaliseArg::Default, _) => None,
        (tune::NormaliseArg::Tuned | tune::NormaliseArg::Both, Some(w)) => Some(*w),
        (arg @ (tune::NormaliseArg::Tuned | tune::NormaliseArg::Both), None) => bail!(
            "--normalise-by {} needs an MPC target and --washout-config FILE (the washout to \
             normalise by)",
            if arg == tune::NormaliseArg::Tuned {
                "tuned"
            } else {
                "both"
            }
        ),
    };
    let fs = FidelitySettings {
        lambda_above: args.lambda_above,
        objective: args.objective,
        margin: args.margin,
        normalise_by,
        best_of_default: args.normalise_by == tune::NormaliseArg::Both,
        error: args.error,
    };
    let problem = FidelityProblem::new(base.clone(), params.clone(), scenarios.clone(), fs)?
        .with_interrupt(interrupt.clone());
    let key = resume_key(&args, &settings, &base, &params, &drives)?;
    let (mut results, state) = Results::open_raw(
        &args.out,
        &inputs,
        &args.results,
        "best.json",
        &key,
        &REGENERATED,
    )?;
    let mut ledger = match &state {
        Some((path, v)) => parse_ledger(path, v)?,
        None => Ledger::default(),
    };
    let todo: Vec<usize> = (0..args.runs).filter(|&r| !ledger.has(r)).collect();
    // Cost estimate: the candidates of the runs still to do, plus the re-scoring.
    let samples: Vec<usize> = scenarios.iter().map(Scenario::len).collect();
    let (per_candidate, bytes) = cost::fidelity_candidate(&base, &params, &samples)?;
    let all_integer = params.iter().all(|p| p.integer);
    let per_run = match args.algo {
        AlgoArg::Ga if all_integer => cost::expected_evaluations(Algo::Ga, &settings),
        AlgoArg::Boa => settings.planned_candidates(Algo::Boa) as f64,
        a => planned(a, &settings) as f64,
    };
    let targets: Vec<&str> = args.tune.iter().map(|t| t.as_str()).collect();
    cost::fidelity_tuning(
        per_candidate,
        bytes,
        per_run * todo.len() as f64,
        todo.len() as f64 + 3.0,
        &samples,
        &if todo.is_empty() {
            "no run left to do (every run is recorded): the re-scoring of the best".to_string()
        } else {
            format!(
                "{} {} run(s) of --tune {}",
                todo.len(),
                label(args.algo),
                targets.join(",")
            )
        },
    )
    .check(args.results.allow_expensive)?;
    results.create()?;

    let start = Instant::now();
    // The washouts' points (cheap): the default (1, 1 + λ·above) and a tuned one.
    // The washouts are judged on the tuned channel (the drives are projected on it).
    let channel = args.channel.unwrap_or(mca_cueing::Channel::Longitudinal);
    let default_washout = score_fixed(
        &Candidate::Washout(WashoutConfig {
            channel,
            ..WashoutConfig::default()
        }),
        &scenarios,
        fs,
    )?;
    let tuned_washout_score = match &tuned_washout {
        Some(w) => Some(score_fixed(
            &Candidate::Washout(WashoutConfig { channel, ..*w }),
            &scenarios,
            fs,
        )?),
        None => None,
    };
    // Hypervolume reference: twice the default washout's objectives.
    let reference = [2.0, 2.0 * default_washout.e_w.max(1.0)];
    let cache = all_integer.then(|| Arc::new(EvalCache::new()));
    let total: u64 = todo.len() as u64 * planned(args.algo, &settings);
    let mut progress = Progress::new(total);

    let summary = |ledger: &Ledger, complete: bool, extra: serde_json::Value| {
        let mut v = serde_json::json!({
            "complete": complete,
            "command": "tune",
            "tune": targets,
            "algo": args.algo.as_str(),
            "runs_requested": args.runs,
            "runs_completed": ledger.done().count(),
            "runs_failed": ledger.failed().count(),
            "budget": settings,
            "lambda_above": args.lambda_above,
            "objective": match fs.objective {
                mca_tuning::fidelity::Objective::Sum => "J = e_f + e_w; e_f = mean_d E_f/E_f(washout), e_w = mean_d E_w/E_w(washout) + lambda * mean_d T_above/T (mca_tuning::fidelity)",
                mca_tuning::fidelity::Objective::Worst => "J = max_d max(E_f/E_f(washout) + margin, E_w/E_w(washout) + margin + lambda * T_above/T, 1 + dCC_f, 1 + dCC_w) (mca_tuning::fidelity, Objective::Worst)",
            },
            "margin": fs.margin,
            "error": match fs.error {
                mca_tuning::fidelity::ErrorMeasure::Rmse => "E = RMSE",
                mca_tuning::fidelity::ErrorMeasure::Perceptual => "E = perceptual RMS (errors below the perception threshold weighted 0.25; mca_cueing::metrics::perceptual_error)",
            },
            "normalised_by": match (fs.normalise_by.is_some(), fs.best_of_default) {
                (false, _) => "the default washout",
                (true, false) => "the --washout-config washout",
                (true, true) => "per drive and sensation the better of the default and the --washout-config washout",
            },
            "params": params,
            "drives": drives.iter().zip(problem.baseline()).map(|(d, b)| serde_json::json!({
                "name": d.scenario.name(),
                "file": d.path.as_ref().map(|p| p.display().to_string()),
                "split": d.split,
                "samples": d.scenario.len(),
                "duration_s": d.scenario.duration(),
                "washout_rmse_f_hat": b.0,
                "washout_rmse_w_hat": b.1,
            })).collect::<Vec<_>>(),
            "hypervolume_reference": reference,
            "washout_default": score_json(&default_washout),
            "washout_tuned": tuned_washout_score.as_ref().map(score_json),
            "evaluations": ledger.done().map(|r| r.evaluations).sum::<usize>(),
            "wall_seconds": start.elapsed().as_secs_f64(),
            "runs": ledger.done().collect::<Vec<_>>(),
            "failed": ledger.failed().collect::<Vec<_>>(),
            "resume": key,
        });
        if let (Some(o), Some(e)) = (v.as_object_mut(), extra.as_object()) {
            for (k, x) in e {
                o.insert(k.clone(), x.clone());
            }
        }
        v
    };
    let nsga = args.algo == AlgoArg::Nsga2;
    let write_all = |results: &mut Results,
                     ledger: &Ledger,
                     complete: bool,
                     extra: serde_json::Value|
     -> Result<()> {
        results.write("runs.csv", &runs_csv(ledger, &params)?)?;
        results.write("convergence.csv", &convergence_csv(ledger, nsga))?;
        let json = summary(ledger, complete, extra);
        results.write("best.json", serde_json::to_string_pretty(&json)?.as_bytes())
    };

    let mut complete = true;
    for &run in &todo {
        let n = planned(args.algo, &settings);
        match one_run(
            &problem,
            args.algo,
            run,
            args.runs,
            &settings,
            cache.as_ref(),
            &reference,
            &mut progress,
            &interrupt,
        )? {
            RunResult::Interrupted => {
                complete = false;
                break;
            }
            RunResult::Done(r) => {
                let text = match &r.front {
                    Some(f) => format!(
                        "{} run {} (seed {}): front of {} points, best J = {:.4} (e_f {:.4}, e_w \
                         {:.4}), {} evals, {} rejected, {:.1} s",
                        label(args.algo),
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
                        "{} run {} (seed {}): J = {:.4} (e_f {:.4}, e_w {:.4}), {} evals, {} \
                         rejected, {:.1} s",
                        label(args.algo),
                        r.run,
                        r.seed,
                        r.fitness,
                        r.e_f,
                        r.e_w,
                        r.evaluations,
                        r.rejections,
                        r.seconds
                    ),
                };
                progress.end_run(n, text);
                ledger.push(Outcome::Done(r));
            }
            RunResult::Failed(f) => {
                progress.end_run(
                    n,
                    format!(
                        "warning: {} run {} (seed {}) failed: {}; continuing with the other runs",
                        label(args.algo),
                        f.run,
                        f.seed,
                        f.reason
                    ),
                );
                ledger.push(Outcome::Failed(f));
            }
        }
        write_all(&mut results, &ledger, false, serde_json::json!({}))?;
    }
    progress.finish();
    if !complete {
        let n = ledger.outcomes().len();
        if n == 0 {
            return Err(Interrupted(format!(
                "interrupted before any run completed; nothing written to {}",
                args.out.display()
            ))
            .into());
        }
        return Err(Interrupted(format!(
            "interrupted after {n} of {} runs ({} failed); the completed runs are in {} \
             (best.json: \"complete\": false); continue them with --resume",
            args.runs,
            ledger.failed().count(),
            args.out.display()
        ))
        .into());
    }

    // The best candidate, its score per drive, best.toml; the front.
    let front = merged_front(&ledger);
    let best_x = match (nsga, best(&ledger)) {
        (true, _) => front
            .iter()
            .min_by(|a, b| (a.e_f + a.e_w).total_cmp(&(b.e_f + b.e_w)))
            .map(|p| (p.run, p.x.clone())),
        (false, Some(b)) => Some((b.run, b.x.clone())),
        (false, None) => None,
    };
    let base_score = match &base {
        Candidate::Mpc(_) => Some(score_fixed(&base, &scenarios, fs)?),
        Candidate::Washout(w) if *w != WashoutConfig::default() => {
            Some(score_fixed(&base, &scenarios, fs)?)
        }
        Candidate::Washout(_) => None,
    };
    let mut extra = serde_json::json!({
        "base": base_score.as_ref().map(score_json),
        "best": null,
    });
    let mut best_line = None;
    if let Some((run, x)) = &best_x {
        let sc = problem.score(x)?;
        let cand = problem.candidate(x)?;
        let toml = candidate_toml(&cand, args.channel)?;
        results.write("best.toml", toml.as_bytes())?;
        let values: serde_json::Map<String, serde_json::Value> = params
            .iter()
            .zip(x)
            .map(|(p, &xi)| (p.name.clone(), serde_json::json!(p.value(xi))))
            .collect();
        extra["best"] = serde_json::json!({
            "run": run,
            "x": x,
            "values": values,
            "score": score_json(&sc),
            "toml": "best.toml",
        });
        best_line = Some((sc, *run));
    }
    if nsga {
        results.write("pareto.csv", &pareto_csv(&front, &params)?)?;
        let dir = results.dir().join("front");
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        for (i, p) in front.iter().enumerate() {
            let c = problem.candidate(&p.x)?;
            let toml = candidate_toml(&c, args.channel)?;
            results.write(&format!("front/{i:03}.toml"), toml.as_bytes())?;
        }
        let mut markers = vec![plots::Marker {
            label: "default washout".into(),
            point: (default_washout.e_f, default_washout.e_w),
        }];
        if let Some(s) = tuned_washout_score.as_ref().filter(|s| s.accepted()) {
            markers.push(plots::Marker {
                label: "tuned washout (--washout-config)".into(),
                point: (s.e_f, s.e_w),
            });
        }
        if let Some(s) = base_score.as_ref().filter(|s| s.accepted()) {
            markers.push(plots::Marker {
                label: match base {
                    Candidate::Mpc(_) => "base MPC configuration".into(),
                    Candidate::Washout(_) => "base washout (--washout-config)".into(),
                },
                point: (s.e_f, s.e_w),
            });
        }
        let pts: Vec<(f64, f64)> = front.iter().map(|p| (p.e_f, p.e_w)).collect();
        results.render("pareto.svg", |path| plots::pareto(path, &pts, &markers))?;
        extra["pareto"] = serde_json::to_value(&front)?;
    }
    write_all(&mut results, &ledger, true, extra)?;
    let wall = start.elapsed().as_secs_f64();
    let evals: usize = ledger.done().map(|r| r.evaluations).sum();
    if let Some((sc, run)) = &best_line {
        println!(
            "best: {} run {run}: J = {:.4} (e_f {:.4}, e_w {:.4}; the default washout: e_f {:.4}, \
             e_w {:.4}); {evals} evaluations, {wall:.1} s → {}",
            label(args.algo),
            sc.fitness(),
            sc.e_f,
            sc.e_w,
            default_washout.e_f,
            default_washout.e_w,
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
    if nsga {
        println!(
            "Pareto front: {} points → {}, pareto.svg, front/",
            front.len(),
            args.out.join("pareto.csv").display()
        );
    }
    let bounds = match &base {
        Candidate::Mpc(c) => c.plausible,
        Candidate::Washout(w) => w.plausible,
    };
    let implausible: Vec<(String, usize, usize)> = scenarios
        .iter()
        .map(|s| {
            let n = tune::implausible_samples(s, &bounds);
            (s.name().to_string(), n, s.len())
        })
        .collect();
    let bad = tune::report_implausible(&implausible);
    if ledger.failed().next().is_none() {
        return Ok(bad);
    }
    let which: Vec<String> = ledger
        .failed()
        .map(|f| format!("{} run {}", f.algo, f.run))
        .collect();
    eprintln!(
        "warning: {} of {} runs failed ({}); their reasons are in runs.csv (exit status {})",
        which.len(),
        args.runs,
        which.join(", "),
        status::RUNS_FAILED
    );
    Ok(status::worst(status::RUNS_FAILED, bad))
}
