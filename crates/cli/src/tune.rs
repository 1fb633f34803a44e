//! `mca tune`: seeded BOA / GA runs of the horizon tuning (paper §III, eq. 16–18), or the
//! trial-and-error pair, with progress; writes `runs.csv`, `convergence.csv`, `best.json`.
//! With `--tune weights|predictor|horizons|washout` it tunes the controller for perceptual
//! fidelity over several drives instead ([`crate::fidelity`]).
//!
//! The pieces shared with `mca study` (the fitness, budget and result flags, the set-up, the
//! progress bar, the result directory with `--force` and `--resume`) live here too.

use crate::cost::Check;
use crate::output::{self, Input, write_atomic};
use crate::progress::{Ticker, clock, stderr_is_terminal};
use crate::{Interrupted, ReadArgs, cost, status};
use anyhow::{Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use mca_cueing::{ChannelDrive, CueingConfig, ValidatedConfig};
use mca_metaheuristics::EvalCache;
use mca_tuning::error::ResumeProblem;
use mca_tuning::fidelity::space::check_paper_horizons;
use mca_tuning::fidelity_setup as setup;
use mca_tuning::horizon_runs::Study;
use mca_tuning::horizon_tuning as horizon;
use mca_tuning::ledger::{Entry, Ledger as LedgerOf};
use mca_tuning::progress::ProgressView;
use mca_tuning::results::{self, ResultDir};
use mca_tuning::resume;
pub use mca_tuning::resume::RESULT_FILES;
use mca_tuning::study::{Algo, StudySettings};
use mca_tuning::tuning::{
    CostModel, DEFAULT_W_COM, HorizonProblem, NC_MAX, NC_MIN, NP_MAX, NP_MIN, ThresholdRule,
    TuningSettings,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Tuning method (`--algo`): the library's enum (clap's `ValueEnum` derived there).
pub use mca_tuning::study::Method;

/// What `mca tune` tunes (`--tune`): the library's enum (clap's `ValueEnum` derived there).
pub use mca_tuning::fidelity::Target as TuneTarget;

/// The washout the fidelity objective normalises by (`--normalise-by`): the library's enum
/// (clap's `ValueEnum` derived there).
pub use mca_tuning::fidelity::NormaliseBy;

/// Fitness, scenario and search-space options shared by `tune` and `study`.
#[derive(Args, Debug, Clone)]
pub struct FitnessArgs {
    /// `builtin` (the 35 s drive), `builtin-lap` (the 85 s 6-DoF lap) or a CSV recording. With a
    /// fidelity target (`tune --tune weights…`) the training drives: repeat it, or give a
    /// directory (all its .csv files), e.g. `--scenario data/drives/train`. Default: `builtin`,
    /// or `builtin-lap` with `--channel` (a channel of the 6-DoF controller).
    #[arg(long, value_name = "builtin|builtin-lap|FILE|DIR")]
    pub scenario: Vec<String>,
    /// Keep only the first N samples of the scenario (of each drive; for quick experiments).
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    #[command(flatten)]
    pub read: ReadArgs,
    /// TOML configuration of the controller (weights, limits, solver); np/nc are ignored.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Weight w_com of the computational cost (eq. 16).
    #[arg(long, default_value_t = DEFAULT_W_COM)]
    pub w_com: f64,
    /// Computational cost model.
    #[arg(long, value_enum, default_value_t = CostModel::Paper)]
    pub cost: CostModel,
    /// Reading of the perception-threshold rejection: `peak` (peak error above 3.6 °/s at any
    /// sample: the paper, literally; default), `rms` (RMS of the sensed pitch-rate error above
    /// 3.6 °/s), `time-fraction=F` (the error above 3.6 °/s during more than the fraction F of
    /// the samples) or `off` (no threshold rejection).
    #[arg(
        long,
        value_name = "peak|rms|time-fraction=F|off",
        default_value = "peak",
        value_parser = clap::value_parser!(ThresholdRule)
    )]
    pub threshold: ThresholdRule,
    /// Bound J_com ≤ MAX on the eq. 18 cost, checked before simulating: the paper's "J_com ≤
    /// Max, to avoid the results with high simulation time" (its value is not published).
    /// Default 1000 (our choice, for tuning time; it excludes e.g. Np > 1330 at Nc = 2 and
    /// (1000, 100)); it is active on the built-in drive (see docs/study.md). `none` disables it.
    #[arg(long, value_name = "MAX|none", default_value = "1000", value_parser = parse_max)]
    pub j_com_max: MaxBound,
    /// Lower bound of Np.
    #[arg(long, default_value_t = NP_MIN)]
    pub np_min: usize,
    /// Upper bound of Np.
    #[arg(long, default_value_t = NP_MAX)]
    pub np_max: usize,
    /// Lower bound of Nc.
    #[arg(long, default_value_t = NC_MIN)]
    pub nc_min: usize,
    /// Upper bound of Nc.
    #[arg(long, default_value_t = NC_MAX)]
    pub nc_max: usize,
}

impl FitnessArgs {
    /// The base controller configuration of the paper's horizon tuning and study: `--config`,
    /// else the paper's controller ([`CueingConfig::paper`]: its fixed weights keep Tables
    /// III/IV comparable; the shipped default is the fidelity-tuned controller).
    pub fn config(&self) -> Result<ValidatedConfig> {
        let cfg = match &self.config {
            Some(p) => crate::read_config(p, None)?,
            None => CueingConfig::paper(),
        };
        Ok(cfg.validate()?)
    }

    /// The input files (scenarios, configuration), for the output-directory check.
    pub fn inputs(&self) -> Vec<Input<'_>> {
        let mut v = crate::drives::inputs(&self.scenario);
        if let Some(p) = &self.config {
            v.push(("--config", p));
        }
        v
    }

    /// The drives given, or the default: `builtin`, or `builtin-lap` for a channel of the 6-DoF
    /// controller.
    pub fn scenarios(&self, channel: Option<mca_cueing::Channel>) -> Vec<String> {
        setup::drive_specs(&self.scenario, channel)
    }

    /// The scenario (`allow_expensive`: see [`ReadArgs::load`]).
    pub fn load_scenario(&self, dt: f64, allow_expensive: bool) -> Result<ChannelDrive> {
        let spec = horizon::single_scenario(&self.scenario)?;
        let s = self.read.load(spec, dt, allow_expensive)?;
        let s = match self.samples {
            Some(n) if n < 2 => bail!("--samples must be ≥ 2"),
            Some(n) => s.truncated(n)?,
            None => s,
        };
        Ok(s.channel(mca_cueing::Channel::Longitudinal)?)
    }

    /// The fitness settings.
    pub fn settings(&self) -> TuningSettings {
        TuningSettings {
            w_com: self.w_com,
            cost: self.cost,
            threshold_rule: self.threshold,
            j_com_max: self.j_com_max.0,
            np_range: (self.np_min, self.np_max),
            nc_range: (self.nc_min, self.nc_max),
            ..TuningSettings::default()
        }
    }

    /// Configuration, scenario and problem, with the interrupt flag attached.
    pub fn problem(
        &self,
        interrupt: &Arc<AtomicBool>,
        allow_expensive: bool,
    ) -> Result<HorizonProblem> {
        let cfg = self.config()?;
        let scenario = self.load_scenario(cfg.dt(), allow_expensive)?;
        let problem = horizon::problem(&cfg, scenario, self.settings())?;
        Ok(problem.with_interrupt(interrupt.clone()))
    }
}

/// The optional `J_com ≤ Max` bound (`None` = no bound).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaxBound(pub Option<f64>);

fn parse_max(s: &str) -> std::result::Result<MaxBound, String> {
    horizon::parse_max_bound(s).map(MaxBound)
}

/// Budget options shared by `tune` and `study`.
#[derive(Args, Debug, Clone)]
pub struct BudgetArgs {
    /// Population size (both algorithms).
    #[arg(long)]
    pub pop: Option<usize>,
    /// GA generations; the BOA gets the same number of candidate evaluations.
    #[arg(long)]
    pub iters: Option<usize>,
    /// Base seed (run r of an algorithm uses seed + 1000·algo + r).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// What to do with earlier results in the output directory (`tune`, `study`).
#[derive(Args, Debug, Clone)]
pub struct ResultArgs {
    /// Replace the results of an earlier tune or study in the output directory (they are
    /// removed when the first new run completes).
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Continue from the completed (and failed) runs recorded in the output directory: the
    /// recorded settings (seed, population, iterations, fitness, scenario, configuration) must
    /// match; the runs still missing are run, then the summary is written again.
    #[arg(long)]
    pub resume: bool,
    /// Run even if the estimated cost exceeds 1 GB of memory or 60 s, and past the runtime budget
    /// (60 s, 1 GB resident) at which the command is otherwise stopped.
    #[arg(long)]
    pub allow_expensive: bool,
}

impl ResultArgs {
    /// The cheap checks of a tune's or study's output directory `out`, before any work
    /// ([`output::check_resumable`] of [`RESULT_FILES`]).
    pub fn check(&self, out: &Path, inputs: &[Input<'_>]) -> Result<()> {
        Ok(output::check_resumable(
            out,
            &RESULT_FILES,
            inputs,
            self.force,
            self.resume,
        )?)
    }
}

/// `mca tune` arguments.
#[derive(Args, Debug)]
pub struct TuneArgs {
    /// What to tune: the paper's horizons (default, eq. 16–18 on one scenario), or — for
    /// perceptual fidelity over the training drives (docs/fidelity.md) — the MPC's `weights`,
    /// its `predictor`, `tilt`, `pitch-target`, `excess`, `transient`, `prior` or `horizons`
    /// (combine them with commas, e.g. `weights,predictor`), or the classical `washout`.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "paper-horizons"
    )]
    pub tune: Vec<TuneTarget>,
    /// Tuning method (`tae` only for the paper's horizons, `nsga2` only for the fidelity
    /// targets).
    #[arg(long, value_enum)]
    pub algo: Method,
    /// Fidelity targets: the classical washout's TOML file — the base of `--tune washout`, or
    /// (MPC targets) a tuned washout scored on the same drives and drawn in pareto.svg.
    #[arg(long, value_name = "FILE")]
    pub washout_config: Option<PathBuf>,
    /// Fidelity targets: the channel of 6-DoF drives to tune — `longitudinal`, `lateral`,
    /// `vertical` or `yaw`: the drives are read as 6-DoF recordings (`builtin` = the built-in
    /// lap) and projected on the channel, the base configuration defaults to the channel's
    /// shipped default and the baseline is the channel's washout (docs/six-dof.md); a target
    /// the channel lacks (`tilt` on `vertical`/`yaw`, …) is refused, and an MPC's best.toml is
    /// the channel's `[C]` table of a 6-DoF configuration (`mca simulate --channels all --config`). Without it:
    /// longitudinal recordings (`builtin` = the built-in 35 s drive), as before.
    #[arg(long, value_enum)]
    pub channel: Option<mca_cueing::Channel>,
    /// Fidelity targets: weight λ of the fraction of time above the 3.6 °/s pitch-rate
    /// threshold in the pitch-rate objective.
    #[arg(long, value_name = "LAMBDA", default_value_t = 10.0)]
    pub lambda_above: f64,
    /// Fidelity targets, BOA and GA: the single objective — `sum` (`e_f + e_w`), `worst`
    /// (the largest per-drive normalised error of either sensation: below 1 beats the default
    /// washout on every training drive) or `worst-mean` (the mean of that largest drive term and
    /// the drive terms' average: a tie on the hardest drive is broken by the others).
    #[arg(long, value_enum, default_value = "sum")]
    pub objective: mca_tuning::fidelity::Objective,
    /// Fidelity targets, `--objective worst` or `worst-mean`: the margin M every training RMSE ratio must keep
    /// below the default washout's (the ratios enter the minimax as ratio + M; 0.05: J ≤ 1
    /// means every RMSE at least 5 % below the washout's). In [0, 0.5].
    #[arg(long, value_name = "M", default_value_t = 0.0)]
    pub margin: f64,
    /// Fidelity targets: the washout every error is normalised by — `default` (the default
    /// washout), `tuned` (the `--washout-config` washout: `J ≤ 1` with `--objective worst`
    /// then means better than that washout) or `both`
    /// (per drive and sensation the better of the two: `J ≤ 1` means better than both).
    #[arg(long, value_enum, default_value = "default")]
    pub normalise_by: NormaliseBy,
    /// Fidelity targets: the error of each sensation — `rmse`, or `perceptual` (errors below
    /// the channel's perception threshold count a quarter, the part above it fully;
    /// docs/fidelity.md §1), for the candidate and its normalising washout alike.
    #[arg(long, value_enum, default_value = "rmse")]
    pub error: mca_tuning::fidelity::ErrorMeasure,
    /// Fidelity targets: search only near the base configuration's values — log parameters
    /// within ±SPAN decades, linear ones within ±SPAN half-ranges (a local refinement of a
    /// good configuration).
    #[arg(long, value_name = "SPAN")]
    pub span: Option<f64>,
    /// Fidelity targets: replace the search range of one tuned variable, `NAME=LO:HI` (e.g.
    /// `weights.w_rot=1e-2:1e8`; its scale stays log, linear or integer); repeatable, applied
    /// before `--span`. The built-in ranges are in docs/fidelity.md §1.
    #[arg(long = "range", value_name = "NAME=LO:HI")]
    pub range: Vec<String>,
    /// Number of seeded runs.
    #[arg(long, default_value_t = 1)]
    pub runs: usize,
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

/// Install the Ctrl-C handler for tune and study: the first Ctrl-C finishes the current
/// evaluations and keeps the completed runs, a second one exits at once.
pub fn interrupt_flag() -> Result<Arc<AtomicBool>> {
    Ok(output::install_interrupt(output::OnInterrupt::Finish)?)
}

/// A progress bar over all candidates of a set of runs, showing evaluations, cache hits and the
/// best fitness so far; when stderr is not a terminal, a plain line every few seconds. The
/// observers of the runs ([`mca_tuning::progress::HorizonProgress`], `FidelityProgress`) say
/// what it shows.
pub struct Progress {
    bar: ProgressBar,
    ticker: Option<Ticker>,
}

impl Progress {
    /// A bar for `total` candidates.
    pub fn new(total: u64) -> Self {
        let bar = ProgressBar::new(total);
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} candidates, ETA {mean_eta} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .with_key(
                "mean_eta",
                |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let eta = crate::progress::mean_rate_eta(s.pos(), s.len().unwrap_or(0), s.elapsed());
                    let _ = write!(w, "{}", eta.map_or_else(|| "-".into(), clock));
                },
            ),
        );
        let ticker = if bar.is_hidden() || !stderr_is_terminal() {
            let b = bar.clone();
            Some(Ticker::start(move || {
                let (pos, len) = (b.position(), b.length().unwrap_or(0));
                let eta = crate::progress::mean_rate_eta(pos, len, b.elapsed())
                    .map_or_else(String::new, |e| format!(", ETA {}", clock(e)));
                format!("{pos}/{len} candidates{eta} {}", b.message())
            }))
        } else {
            bar.enable_steady_tick(Duration::from_millis(250));
            None
        };
        Self { bar, ticker }
    }

    /// Stop showing progress.
    pub fn finish(&mut self) {
        self.ticker = None;
        self.bar.finish_and_clear();
    }
}

impl ProgressView for Progress {
    fn position(&mut self, position: u64) {
        self.bar.set_position(position);
    }
    fn message(&mut self, message: String) {
        self.bar.set_message(message);
    }
    /// Above the bar (to stderr when the bar is hidden, e.g. not a terminal).
    fn line(&mut self, text: String) {
        match &self.ticker {
            Some(t) => t.line(&text),
            None => self.bar.println(text),
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}

pub use mca_tuning::ledger::{FailedRun, HorizonLedger};

/// A tune's or study's output directory: earlier results refused unless `--force` (removed at
/// the first write) or `--resume` (continued).
pub struct Results(ResultDir);

impl Results {
    /// Check `dir` before any work (it is created by [`Results::create`]). With `resume`,
    /// `state` (e.g. `best.json`) must hold a `resume` record equal to `key`; its runs are
    /// read by `read` ([`resume::horizon_ledger`], [`mca_tuning::fidelity_runs::ledger`]; an
    /// empty ledger without `--resume`). `regenerated` are files written again at the end,
    /// removed at the first write when resuming.
    pub fn open<D: Entry, F: Entry<Key = D::Key>>(
        dir: &Path,
        inputs: &[Input<'_>],
        r: &ResultArgs,
        (state, key): (&str, &serde_json::Value),
        regenerated: &[&str],
        read: impl FnOnce(&str, &serde_json::Value) -> Result<LedgerOf<D, F>, ResumeProblem>,
    ) -> Result<(Self, LedgerOf<D, F>)> {
        output::check_inputs_outside(dir, inputs)?;
        let old = output::existing(dir, &RESULT_FILES);
        let opening = resume::open(dir, old, (r.resume, r.force), state, key, regenerated)?;
        opening.note(dir).inspect(|n| eprintln!("{n}"));
        let (d, state) = opening
            .into_parts(dir)
            .map_err(|old| anyhow::Error::from(output::resumable_refusal(dir, &old)))?;
        let (ledger, line) = results::resumed(dir, state.as_ref(), read)?;
        line.inspect(|l| eprintln!("{l}"));
        Ok((Self(d), ledger))
    }

    /// Create the directory and check that it is writable (after the cost estimate passed,
    /// before any run).
    pub fn create(&self) -> Result<()> {
        output::create_writable(self.0.dir())?;
        Ok(())
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        self.0.dir()
    }

    /// Write `name` atomically (removing the earlier results first, once).
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        Ok(write_atomic(&self.0.path(name)?, bytes)?)
    }

    /// Write each of `files` ([`Results::write`]).
    pub fn write_all(&mut self, files: results::Files) -> Result<()> {
        files.iter().try_for_each(|(n, b)| self.write(n, b))
    }

    /// Render `name` with `f` into a temporary file, then move it into place.
    pub fn render<E: Into<anyhow::Error>>(
        &mut self,
        name: &str,
        f: impl FnOnce(&Path) -> std::result::Result<(), E>,
    ) -> Result<()> {
        output::render_atomic(&self.0.path(name)?, |p| f(p).map_err(Into::into))
    }
}

/// Study settings from the budget flags (paper defaults) and a run count.
pub fn study_settings(b: &BudgetArgs, runs: usize) -> Result<StudySettings> {
    Ok(StudySettings::from_budget(b.pop, b.iters, b.seed, runs)?)
}

/// What a horizon tuning and a study set up before their runs ([`HorizonSetUp::new`]).
pub(crate) struct HorizonSetUp {
    /// The Ctrl-C flag ([`interrupt_flag`]).
    pub interrupt: Arc<AtomicBool>,
    /// The problem.
    pub problem: HorizonProblem,
    /// Its `resume` record.
    pub key: serde_json::Value,
    /// The output directory.
    pub results: Results,
    /// The runs resumed (none without `--resume`).
    pub ledger: HorizonLedger,
}

impl HorizonSetUp {
    /// The set-up of `command` (`tune` of its `algo`, or `study`) with `settings`, its state
    /// file `state` and the files `regenerated` at the end in `out`.
    pub fn new(
        (fitness, r, out): (&FitnessArgs, &ResultArgs, &Path),
        (command, algo): (&str, Option<Algo>),
        settings: &StudySettings,
        (state, regenerated): (&str, &[&str]),
    ) -> Result<Self> {
        let interrupt = interrupt_flag()?;
        let inputs = fitness.inputs();
        // Cheap checks of the output directory first (a bad --out is found before any work).
        r.check(out, &inputs)?;
        let problem = fitness.problem(&interrupt, r.allow_expensive)?;
        let key = resume::horizon_key(command, algo, settings, &problem)?;
        let read = resume::horizon_ledger;
        let (results, ledger) = Results::open(out, &inputs, r, (state, &key), regenerated, read)?;
        Ok(Self {
            interrupt,
            problem,
            key,
            results,
            ledger,
        })
    }

    /// Refuse the `jobs` still to do (and `with_outputs` runs with outputs) if they cost too
    /// much unless `allow`, then create the output directory; how many runs are still to do
    /// and the candidates they plan.
    pub fn check_cost(
        &self,
        settings: &StudySettings,
        jobs: &[(Algo, usize)],
        with_outputs: usize,
        allow: bool,
    ) -> Result<(usize, u64)> {
        let todo: Vec<(Algo, usize)> = jobs
            .iter()
            .copied()
            .filter(|&j| !self.ledger.has(j))
            .collect();
        let (p, samples) = (&self.problem, self.problem.scenario().len());
        cost::tuning(
            p.config(),
            p.settings(),
            samples,
            settings,
            &todo,
            with_outputs,
        )
        .check(allow)?;
        self.results.create()?;
        Ok((todo.len(), settings.planned_total(&todo)))
    }
}

/// `mca tune`.
///
/// `given` holds the ids of the flags given on the command line (to refuse flags that do not
/// apply to the chosen target rather than ignore them).
pub fn run(args: TuneArgs, given: &[String]) -> Result<i32> {
    if args.tune.iter().any(|t| *t != TuneTarget::PaperHorizons) {
        return crate::fidelity::run(args, given);
    }
    let is_given = |id: &str| given.iter().any(|g| g == id);
    let algo = check_paper_horizons(args.algo, &is_given)?;
    let settings = study_settings(&args.budget, args.runs)?;
    let dirs = (&args.fitness, &args.results, args.out.as_path());
    let state = ("best.json", &[][..]);
    let mut s = HorizonSetUp::new(dirs, ("tune", Some(algo)), &settings, state)?;
    let jobs: Vec<(Algo, usize)> = (0..args.runs).map(|r| (algo, r)).collect();
    let (_, total) = s.check_cost(&settings, &jobs, 0, args.results.allow_expensive)?;
    let cache = Arc::new(EvalCache::new());
    let mut progress = Progress::new(total);
    let start = Instant::now();
    let wall = || start.elapsed().as_secs_f64();
    let study = Study {
        settings: &settings,
        problem: &s.problem,
        cache: &cache,
        key: &s.key,
    };
    let (what, results, ledger) = ((algo, args.runs), &mut s.results, &mut s.ledger);
    let complete = study.run_missing(
        (&jobs, args.runs),
        &s.interrupt,
        ledger,
        &mut progress,
        &mut |l| results.write_all(study.tune_files(what, l, false, None, wall())?),
    )?;
    progress.finish();
    if !complete {
        return Err(interrupted(ledger, args.runs, &args.out, "best.json"));
    }
    let runs = ledger.runs(true);
    let best = horizon::best_of(&s.problem, &runs)?;
    let breakdown = best.as_ref().and_then(|(_, b)| b.as_ref());
    results.write_all(study.tune_files(what, ledger, true, breakdown, wall())?)?;
    if let Some((b, _)) = best {
        println!("{}", horizon::best_line(b, &runs, wall(), &args.out));
    }
    let bad = report_implausible(&horizon::implausible(&s.problem));
    let failed: Vec<FailedRun> = ledger.failed().cloned().collect();
    Ok(status::worst(report_failed(&failed, args.runs), bad))
}

/// The error of an interrupted tune (`state`: its state file, e.g. `best.json`), for `runs`
/// runs in `out`: nothing written, or the runs kept and how to continue them.
pub fn interrupted<D: Entry, F: Entry<Key = D::Key>>(
    ledger: &mca_tuning::ledger::Ledger<D, F>,
    runs: usize,
    out: &Path,
    state: &str,
) -> anyhow::Error {
    Interrupted(ledger.interrupted_message(runs, out, state)).into()
}

/// Say `warning` on stderr, if any: then the exit status `code`, else 0.
fn warn(warning: Option<String>, code: i32) -> i32 {
    warning.map_or(status::OK, |w| {
        eprintln!("{w}");
        code
    })
}

/// One stderr line for the implausible samples of the tuning drives (`(name, count, samples)`,
/// those with a count only); the exit status (5 if any, else 0).
pub fn report_implausible(drives: &[(String, usize, usize)]) -> i32 {
    let code = status::IMPLAUSIBLE;
    warn(results::implausible_warning(drives, code), code)
}

/// One stderr line for the failed runs; the exit status.
pub fn report_failed(failed: &[FailedRun], total: usize) -> i32 {
    let which: Vec<String> = failed.iter().map(FailedRun::label).collect();
    report_failed_runs(&which, total)
}

/// One stderr line for the failed runs named in `which` (e.g. `ga run 2`) of `total`; the exit
/// status (that of failed runs if any, else 0).
pub fn report_failed_runs(which: &[String], total: usize) -> i32 {
    let code = status::RUNS_FAILED;
    warn(results::failed_runs_warning(which, total, code), code)
}
