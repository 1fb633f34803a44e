//! The `mca` command: simulate the MPC-based motion cueing algorithm, benchmark its QPs and
//! export them for peer solvers, tune its horizons or its weights, predictor and the washout
//! for perceptual fidelity, and compare the cueing algorithms on a drive library. See
//! `docs/cli.md`.
//!
//! Every command checks its output directory and estimates its cost before any work, shows
//! progress of long work (also when stderr is not a terminal) and exits with a status that tells
//! whether the platform stayed safe ([`status`]).

mod budget;
mod bytes;
mod compare;
mod cost;
mod drives;
mod fidelity;
mod live;
mod npy;
mod omct;
mod output;
mod platform;
use mca_cueing::simulate_runs as runs;
use mca_cueing::status;
use mca_plot as plots;
mod progress;
mod sixdof;
mod study;
mod tune;

use crate::cost::Check;
use anyhow::{Result, bail};
use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use mca_cueing::scenario::{ReadOptions, builtin_len, check_builtin_steps};
use mca_cueing::{
    Channel, CueingAlgorithm, CueingConfig, MpcCueing, ReferenceMode, Scenario, SolverKind,
    StepDiagnostics, ValidatedConfig, metrics::TimingStats,
};
use output::{Input, OnInterrupt};
use progress::Status;
use status::Safety;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    name = "mca",
    version,
    about = "Model-predictive motion cueing: simulate, benchmark and export the MPC-based MCA, tune it, compare it with the washout",
    after_help = status::EXIT_STATUS_HELP
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Largest input file read (bytes; K/KiB, M/MiB, G/GiB, T/TiB suffixes): replaces the
    /// defaults, 128 MiB for recordings and resume state, 1 MiB for configurations. Devices are
    /// refused; a FIFO or `<(...)` is read up to the cap.
    #[arg(long, global = true, value_name = "BYTES", value_parser = bytes::parse_bytes)]
    max_input_bytes: Option<u64>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the MCA in closed loop over a drive — the longitudinal channel (trajectory.csv) or the
    /// four channels of the 6-DoF controller (trajectory-<channel>.csv, pose.csv) — and write
    /// metrics.json and SVG plots.
    #[command(after_help = status::EXIT_STATUS_HELP)]
    Simulate(SimulateArgs),
    /// Time the controller's step: the per-step QP (bounds and g filled, QP solved) on the real
    /// MCA plant and built-in drive, or (--channels all) one whole 6-DoF step.
    #[command(after_help = status::EXIT_STATUS_HELP)]
    Bench(BenchArgs),
    /// Export the QPs a closed-loop run solved as NumPy .npy files for peer solvers.
    #[command(after_help = status::EXIT_STATUS_HELP)]
    ExportQp(ExportArgs),
    /// Tune the horizons (Np, Nc) with BOA or GA (or evaluate the trial-and-error pair), or —
    /// with --tune weights|predictor|horizons|tilt|pitch-target|excess|prior|washout — the
    /// controller or the washout for perceptual fidelity over training drives with BOA, GA or
    /// NSGA-II.
    #[command(after_help = status::EXIT_STATUS_HELP)]
    Tune(tune::TuneArgs),
    /// Compare the MPC (default, the paper's, given configurations, preview) with the classical
    /// washout (default, given) on every drive: compare.md and compare.json; with --channels
    /// all the 6-DoF MPC with the 6-DoF washout per channel: compare6.md and compare6.json.
    #[command(after_help = status::EXIT_STATUS_HELP)]
    Compare(compare::CompareArgs),
    /// Reproduce the paper's study: seeded GA and BOA runs, Tables III–IV, Figs. 2–7.
    #[command(after_help = status::EXIT_STATUS_HELP)]
    Study(study::StudyArgs),
    /// The Objective Motion Cueing Test: gain, phase and distortion of the MPC and the washout
    /// at the OMCT frequencies; omct.csv, omct.json and one Bode sheet per test.
    #[command(after_help = status::EXIT_STATUS_HELP)]
    Omct(omct::OmctArgs),
    /// Run the cueing in real time: telemetry in over UDP, platform pose, legs or text out
    /// (docs/live.md).
    #[command(after_help = status::EXIT_STATUS_HELP)]
    Live(live::LiveArgs),
    /// Play a recording to `mca live` as a stand-in simulator, at its own rate.
    Send(live::SendArgs),
    /// Benchmark the live loop on localhost: missed deadlines, jitter percentiles.
    #[command(after_help = status::EXIT_STATUS_HELP)]
    BenchLive(live::BenchLiveArgs),
}

/// Options shared by the commands that build a controller.
#[derive(Args, Debug, Clone)]
struct ControllerArgs {
    /// TOML configuration file (see docs/cueing.md); flags given here override it.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// QP backend (default: the configuration's, else native).
    #[arg(long, value_enum)]
    solver: Option<SolverKind>,
    /// Reference over the prediction horizon (default: the configuration's, else decay-next).
    #[arg(long, value_enum)]
    reference: Option<ReferenceMode>,
}

/// Limits of the scenario reader, shared by every command that reads a scenario.
#[derive(Args, Debug, Clone)]
pub struct ReadArgs {
    /// Largest scenario length after resampling to dt (samples); also caps the built-in drive
    /// at a small dt.
    #[arg(long, value_name = "N", default_value_t = mca_cueing::scenario::MAX_SAMPLES)]
    pub max_samples: usize,
    /// Largest gap between two rows of a CSV recording (s; `inf` accepts any); a larger hole is
    /// an error rather than a silent straight line.
    #[arg(long, value_name = "SECONDS", default_value_t = mca_cueing::scenario::MAX_GAP)]
    pub max_gap: f64,
}

impl ReadArgs {
    /// The reader's options: `--max-samples`, `--max-gap`.
    pub fn options(&self) -> ReadOptions {
        ReadOptions::default()
            .with_max_samples(self.max_samples)
            .with_max_gap(self.max_gap)
    }

    /// Read `builtin` or a CSV file at `dt` ([`mca_cueing::drive::LongitudinalRead`]: of a
    /// recording with lateral, vertical or yaw columns its longitudinal channel), printing the
    /// reader's warnings on stderr. Reading is bounded by `--max-samples` (checked before
    /// anything is allocated); a cap so high that reading alone could exceed the memory limit
    /// needs `allow_expensive`.
    pub fn load(&self, spec: &str, dt: f64, allow_expensive: bool) -> Result<Scenario> {
        let source = mca_cueing::drive::DriveSource::parse(spec);
        let read = mca_cueing::drive::LongitudinalRead::new(source, dt, self.options())?;
        if let Some(bound) = read.bound() {
            let per_sample = cost::SCENARIO_BYTES;
            mca_tuning::run_cost::check_reading(bound, per_sample, allow_expensive)?;
        }
        let six = match read.source().path() {
            Some(p) => platform::recording_has_other_channels(p)?,
            None => false,
        };
        let s = read.read(six)?;
        for w in s.warnings() {
            eprintln!("warning: scenario {}: {w}", s.name());
        }
        Ok(s)
    }
}

#[derive(Args, Debug)]
struct SimulateArgs {
    /// `builtin` (the built-in 35 s longitudinal drive), `builtin-lap` (the built-in 85 s 6-DoF
    /// lap) or a CSV recording (columns t and any of a_x, a_y, a_z, w_roll, w_pitch, w_yaw, phi,
    /// theta, psi). Default: `builtin`, or `builtin-lap` when `--channels` or `--config` chooses
    /// all four channels.
    #[arg(long, value_name = "builtin|builtin-lap|FILE")]
    scenario: Option<String>,
    /// The channels to run: `longitudinal`, or `all` (the four channels of the 6-DoF
    /// controller). Default: as the configuration, else the recording, says (a 6-DoF
    /// configuration, `builtin-lap` or a recording with lateral, vertical or yaw columns: all).
    #[arg(long, value_name = "longitudinal|all", value_parser = platform::parse_channel, value_delimiter = ',')]
    channels: Vec<Vec<Channel>>,
    /// Keep only the first N samples of the drive (quick runs).
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Prediction horizon Np (default: the configuration's, else 570).
    #[arg(long)]
    np: Option<usize>,
    /// Control horizon Nc (default: the configuration's, else 18).
    #[arg(long)]
    nc: Option<usize>,
    #[command(flatten)]
    controller: ControllerArgs,
    /// Cueing algorithm: the MPC-based MCA or the classical washout filter (the baseline).
    #[arg(long, value_enum, default_value = "mpc")]
    algorithm: AlgorithmArg,
    /// TOML file with the washout filter's parameters (see docs/washout.md); only with
    /// `--algorithm washout`. Default: the published values.
    #[arg(long, value_name = "FILE")]
    washout_config: Option<PathBuf>,
    #[command(flatten)]
    read: ReadArgs,
    /// Run even if the estimated cost exceeds 1 GB of memory or 60 s, and past the runtime budget
    /// (60 s, 1 GB resident) at which the command is otherwise stopped.
    #[arg(long)]
    allow_expensive: bool,
    /// Replace the results an earlier run left in the output directory.
    #[arg(long)]
    force: bool,
    /// Do not write the SVG plots.
    #[arg(long)]
    no_plots: bool,
    /// Write the default configuration of the platform chosen (`--channels`) as TOML to FILE
    /// (never over an existing file) and exit.
    #[arg(long, value_name = "FILE", conflicts_with = "out")]
    write_config: Option<PathBuf>,
    /// Output directory (created if missing; refused if it holds results, unless --force).
    #[arg(long, value_name = "DIR", required_unless_present = "write_config")]
    out: Option<PathBuf>,
}

/// `--algorithm mpc|washout`: the library's enum (clap's `ValueEnum` derived there).
pub(crate) use mca_cueing::AlgorithmKind as AlgorithmArg;

#[derive(Args, Debug)]
struct BenchArgs {
    /// Comma-separated horizons NPxNC (set on every channel). Default: 300x3,450x9,570x18,2000x200
    /// (longitudinal), 300x3,450x9,570x18 (all channels).
    #[arg(long)]
    horizons: Option<String>,
    /// The channels: `longitudinal` (the per-step QP on the built-in drive) or `all` (one whole
    /// 6-DoF step: four channels, pose integration, leg check). Default: as the configuration,
    /// else the drive, says (a 6-DoF configuration or `builtin-lap`: all).
    #[arg(long, value_name = "longitudinal|all", value_parser = platform::parse_channel, value_delimiter = ',')]
    channels: Vec<Vec<Channel>>,
    /// The drive: `builtin` (the longitudinal bench's only drive), `builtin-lap` or a CSV
    /// recording (all channels). Default: `builtin`, or `builtin-lap` when `--channels` or
    /// `--config` chooses all four channels.
    #[arg(long, value_name = "builtin|builtin-lap|FILE")]
    scenario: Option<String>,
    /// Timed steps per horizon (default and at most: the whole drive, 3501 on `builtin`).
    #[arg(long)]
    steps: Option<usize>,
    /// All channels: untimed steps over the start of the drive before the timed pass (the
    /// controllers are reset in between).
    #[arg(long, default_value_t = 500)]
    warmup: usize,
    /// All channels: keep only the first N samples of the drive.
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    #[command(flatten)]
    read: ReadArgs,
    /// Print one JSON object per horizon instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    controller: ControllerArgs,
    /// Run even if the estimated cost exceeds 1 GB of memory or 60 s, and past the runtime budget
    /// (60 s, 1 GB resident) at which the command is otherwise stopped.
    #[arg(long)]
    allow_expensive: bool,
}

#[derive(Args, Debug)]
struct ExportArgs {
    /// Prediction horizon Np.
    #[arg(long)]
    np: usize,
    /// Control horizon Nc.
    #[arg(long)]
    nc: usize,
    /// Closed-loop steps to export (at most the 3501 samples of the built-in drive).
    #[arg(long, default_value_t = 500)]
    steps: usize,
    /// Export only the rows the solver works on (the output rows implied by others, which
    /// the MPC's exact presolve drops, left out): the same QPs with fewer rows.
    #[arg(long)]
    reduced: bool,
    #[command(flatten)]
    controller: ControllerArgs,
    /// Run even if the estimated cost exceeds 1 GB of memory or 60 s, and past the runtime budget
    /// (60 s, 1 GB resident) at which the command is otherwise stopped.
    #[arg(long)]
    allow_expensive: bool,
    /// Replace the results an earlier export left in the output directory.
    #[arg(long)]
    force: bool,
    /// Output directory (created if missing; refused if it holds results, unless --force).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Set when a graceful interrupt (tune, study) stopped the work.
#[derive(Debug)]
pub struct Interrupted(pub String);

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

/// The ids of the arguments of subcommand `name` given on the command line (not defaulted).
fn given_args(matches: &clap::ArgMatches, name: &str) -> Vec<String> {
    let Some(m) = matches.subcommand_matches(name) else {
        return Vec::new();
    };
    m.ids()
        .filter(|id| m.value_source(id.as_str()) == Some(clap::parser::ValueSource::CommandLine))
        .map(|id| id.as_str().to_string())
        .collect()
}

fn main() {
    let started = std::time::Instant::now();
    let usage = |e: clap::Error| -> ! {
        // `--help` and `--version` are "errors" printed on stdout with status 0.
        let code = if e.use_stderr() {
            status::USAGE
        } else {
            status::OK
        };
        let _ = e.print();
        std::process::exit(code)
    };
    let matches = Cli::command()
        .try_get_matches()
        .unwrap_or_else(|e| usage(e));
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| usage(e));
    mca_cueing::input::set_max_input_bytes(cli.max_input_bytes);
    if let Some((name, sub)) = matches.subcommand()
        && budget::guarded(name)
        && !matches!(sub.try_get_one::<bool>("allow_expensive"), Ok(Some(true)))
    {
        if let Err(e) = budget::start(name.to_string(), started) {
            eprintln!("error: {}", error_chain(&e));
            std::process::exit(status::ERROR);
        }
    }
    let res = match cli.command {
        Command::Simulate(a) => cmd_simulate(a),
        Command::Bench(a) => cmd_bench(a),
        Command::ExportQp(a) => cmd_export(a),
        Command::Tune(a) => tune::run(a, &given_args(&matches, "tune")),
        Command::Study(a) => study::run(a),
        Command::Omct(a) => omct::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Live(a) => live::run_live(a),
        Command::Send(a) => live::run_send(a),
        Command::BenchLive(a) => live::run_bench(a),
    };
    let code = match res {
        Ok(code) => code,
        Err(e) if budget::stopped().is_some() => {
            // tune, study: the guard set the interrupt flag and they kept their completed runs.
            eprintln!("error: {}", budget::stopped().unwrap_or_default());
            eprintln!("{}", error_chain(&e));
            status::ERROR
        }
        Err(e) => {
            eprintln!("error: {}", error_chain(&e));
            if e.downcast_ref::<Interrupted>().is_some() {
                output::INTERRUPTED
            } else {
                status::ERROR
            }
        }
    };
    std::process::exit(code);
}

/// The error and its causes, `: `-separated, each cause once: a cause whose text the message
/// already holds (a library error that repeats its source) is not printed again.
fn error_chain(e: &anyhow::Error) -> String {
    let mut s = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if text.is_empty() || s.contains(&text) {
            continue;
        }
        if !s.is_empty() {
            s.push_str(": ");
        }
        s.push_str(&text);
    }
    s
}

/// An MPC configuration file (`--config`): [`mca_cueing::sixdof::read_channel_config`], with a
/// note when a 6-DoF configuration's `[channel]` table was read.
pub(crate) fn read_config(p: &std::path::Path, channel: Option<Channel>) -> Result<CueingConfig> {
    let (cfg, table) = mca_cueing::sixdof::read_channel_config(p, channel)?;
    if let Some(c) = table {
        eprintln!(
            "note: --config {} is a 6-DoF configuration: using its [{c}] table",
            p.display()
        );
    }
    Ok(cfg)
}

/// A washout configuration file (`--washout-config`; [`mca_cueing::WashoutConfig::read`]).
pub(crate) fn read_washout_config(p: &std::path::Path) -> Result<mca_cueing::WashoutConfig> {
    Ok(mca_cueing::WashoutConfig::read(p)?)
}

pub(crate) use mca_cueing::config::check_horizon_flags;

/// Configuration from the file (or defaults) with the command-line overrides, validated
/// ([`mca_cueing::config::build_config`]; its notes on stderr).
fn build_config(
    c: &ControllerArgs,
    np: Option<usize>,
    nc: Option<usize>,
) -> Result<ValidatedConfig> {
    let path = c.config.as_deref();
    let note = &mut |n: String| eprintln!("{n}");
    let build = mca_cueing::config::build_config;
    Ok(build(path, (np, nc), c.solver, c.reference, note)?)
}

/// Refuse a built-in drive too long to build at this `dt` (before building it), unless `allow`.
fn check_builtin(dt: f64, allow: bool) -> Result<()> {
    if !allow {
        mca_cueing::scenario::check_builtin_len(dt)?;
    }
    Ok(())
}

/// `--solver` and `--reference` set the longitudinal controller; on the four channels they are
/// each channel's fields of the 6-DoF configuration.
fn refuse_longitudinal_only(c: &ControllerArgs) -> Result<()> {
    let (solver, reference) = (c.solver.is_some(), c.reference.is_some());
    Ok(mca_cueing::simulate_runs::refuse_longitudinal_flags(
        solver, reference,
    )?)
}

/// `trajectory.csv`, the plots (unless `--no-plots`) and `metrics.json` of a simulation.
fn write_simulation(
    st: &mut output::Staging,
    a: &SimulateArgs,
    cfg: &ValidatedConfig,
    scenario: &Scenario,
    sim: &mca_cueing::Simulation,
    status: &Status,
) -> Result<()> {
    use std::io::Write;
    status.set("simulate: writing trajectory.csv");
    let mut w = st.create("trajectory.csv")?;
    sim.trajectory.write_csv(&mut w)?;
    w.flush()?;
    drop(w);
    if !a.no_plots {
        let runs = [plots::Run::new(&sim.trajectory)];
        status.set("simulate: writing the plots");
        plots::sensations(&st.path("sensations.svg"), &runs)?;
        plots::errors(&st.path("errors.svg"), &runs)?;
        plots::platform(&st.path("platform.svg"), &runs, cfg.limits().into())?;
    }
    let report = mca_cueing::report::RunReport::new(a.algorithm, cfg, scenario, sim);
    let json = serde_json::to_string_pretty(&report)?;
    std::fs::write(st.path("metrics.json"), json)?;
    Ok(())
}

fn cmd_simulate(a: SimulateArgs) -> Result<i32> {
    let (chosen, scenario_arg) = platform::choose_one(
        &a.channels,
        a.controller.config.as_deref(),
        a.scenario.as_deref(),
    )?;
    if let Some(p) = &a.write_config
        && chosen == platform::Platform::Longitudinal
    {
        return platform::write_default_config(p, chosen);
    }
    if chosen == platform::Platform::SixDof {
        return sixdof::run_simulate(a, scenario_arg);
    }
    let Some(out) = a.out.clone() else {
        bail!("--out is required");
    };
    output::install_interrupt(OnInterrupt::Exit)?;
    let cfg = build_config(&a.controller, a.np, a.nc)?;
    let washout_path = a.washout_config.as_deref();
    runs::check_washout_flag(washout_path.is_some(), a.algorithm)?;
    let wcfg = runs::longitudinal_washout(washout_path, a.algorithm)?;
    let source = mca_cueing::drive::DriveSource::parse(&scenario_arg);
    let mut inputs: Vec<Input<'_>> = Vec::new();
    inputs.extend(source.path().map(|p| ("--scenario", p)));
    inputs.extend(a.controller.config.as_deref().map(|p| ("--config", p)));
    inputs.extend(washout_path.map(|p| ("--washout-config", p)));
    output::check(&out, &runs::SIMULATE_FILES, &inputs, a.force)?;
    mca_cueing::drive::check_keep(a.samples)?;
    let estimate = |n| mca_tuning::run_cost::simulate(a.algorithm, &cfg, n);
    // The built-in drive's length is known before it is built; a recording's after reading
    // (which --max-samples bounds).
    let builtin = scenario_arg == "builtin";
    if builtin {
        let n = mca_cueing::scenario::check_builtin_samples(cfg.dt(), a.read.max_samples)?;
        estimate(n).check(a.allow_expensive)?;
    }
    let scenario = a.read.load(&scenario_arg, cfg.dt(), a.allow_expensive)?;
    let scenario = mca_cueing::drive::keep(scenario, a.samples)?;
    if !builtin {
        estimate(scenario.len()).check(a.allow_expensive)?;
    }
    // The output directory is created and checked before the run.
    let mut st = output::prepare(&out, &runs::SIMULATE_FILES, &inputs, a.force)?;

    let status = Status::new("simulate: setting up the controller");
    let ticker = status.ticker();
    status.set(match &wcfg {
        None => format!(
            "simulate: setting up the controller (Np={}, Nc={})",
            cfg.np(),
            cfg.nc()
        ),
        Some(_) => format!("simulate: washout filter over {} samples", scenario.len()),
    });
    let given = a.controller.config.is_some();
    let mut count = status.steps("simulate: step");
    let sim = runs::simulate_one(&cfg, wcfg.as_ref(), given, &scenario, &mut count)?;
    write_simulation(&mut st, &a, &cfg, &scenario, &sim, &status)?;
    st.commit()?;
    drop(ticker);
    let washout = a.algorithm == AlgorithmArg::Washout;
    let summary = mca_cueing::summary::longitudinal_summary;
    print!("{}", summary(washout, &cfg, &scenario, &sim.metrics, &out));
    Ok(Safety::of(&sim.metrics).report("simulate", scenario.len()))
}

/// The pairs of `--horizons` ([`mca_cueing::config::parse_horizons`]).
fn parse_horizons(s: &str) -> Result<Vec<(usize, usize)>> {
    Ok(mca_cueing::config::parse_horizons(s)?)
}

/// Count the safety diagnostics of one controller step.
fn tally(s: &mut Safety, d: &StepDiagnostics) {
    s.infeasible += usize::from(d.infeasible);
    s.envelope += usize::from(d.envelope);
    s.implausible += usize::from(d.implausible);
}

/// `mca bench` of the four channels.
fn six_bench(a: BenchArgs, scenario: String) -> Result<sixdof::SixBench> {
    refuse_longitudinal_only(&a.controller)?;
    Ok(sixdof::SixBench {
        horizons: a
            .horizons
            .unwrap_or_else(|| "300x3,450x9,570x18".to_string()),
        steps: a.steps,
        warmup: a.warmup,
        scenario: sixdof::SixDrive {
            scenario,
            samples: a.samples,
            read: a.read,
        },
        config: a.controller.config,
        json: a.json,
        allow_expensive: a.allow_expensive,
    })
}

fn cmd_bench(a: BenchArgs) -> Result<i32> {
    let (chosen, scenario) = platform::choose_one(
        &a.channels,
        a.controller.config.as_deref(),
        a.scenario.as_deref(),
    )?;
    if chosen == platform::Platform::SixDof {
        return sixdof::run_bench(six_bench(a, scenario)?);
    }
    let (cfgs, steps) = bench_configs(&a, &scenario)?;
    let scenario = Scenario::builtin(cfgs[0].dt())?;
    let steps = steps.min(scenario.len());
    let status = Status::new("bench");
    let ticker = status.ticker();
    if !a.json {
        println!(
            "{:>6} {:>5} {:>5} {:>6} {:>6} {:>10} {:>10} {:>10} {:>10} {:>6}  ({} steps, {} solver, {} reference)",
            "Np",
            "Nc",
            "n",
            "m",
            "m_solv",
            "setup ms",
            "median us",
            "p99 us",
            "max us",
            "iters",
            steps,
            cfgs[0].solver().as_str(),
            cfgs[0].reference().as_str()
        );
    }
    let mut code = status::OK;
    for cfg in &cfgs {
        let (row, safety) = bench_one(cfg, &scenario, steps, &status)?;
        if a.json {
            println!("{}", serde_json::to_string(&row)?);
        } else {
            println!(
                "{:>6} {:>5} {:>5} {:>6} {:>6} {:>10.2} {:>10.2} {:>10.2} {:>10.2} {:>6}",
                row.np,
                row.nc,
                row.n,
                row.m,
                row.m_solver,
                row.setup_ms,
                row.median_us,
                row.p99_us,
                row.max_us,
                row.iterations_median
            );
        }
        let who = format!("bench {}x{}", cfg.np(), cfg.nc());
        code = status::worst(code, safety.report(&who, steps));
    }
    drop(ticker);
    Ok(code)
}

/// The configurations of the longitudinal bench's `--horizons` (every one validated before any
/// runs, the cost checked) and the steps asked for.
fn bench_configs(a: &BenchArgs, scenario: &str) -> Result<(Vec<ValidatedConfig>, usize)> {
    if scenario != "builtin" {
        bail!(
            "--scenario {scenario}: the longitudinal bench times the QP on the built-in drive; a \
             recording is timed with --channels all"
        );
    }
    if a.samples.is_some() {
        bail!("--samples is for --channels all; the longitudinal bench takes --steps N");
    }
    let horizons_text = a
        .horizons
        .clone()
        .unwrap_or_else(|| "300x3,450x9,570x18,2000x200".to_string());
    let steps_arg = a.steps.unwrap_or(builtin_len(0.01));
    output::install_interrupt(OnInterrupt::Exit)?;
    let horizons = parse_horizons(&horizons_text)?;
    if steps_arg == 0 {
        bail!("--steps must be ≥ 1");
    }
    let cfgs: Vec<ValidatedConfig> = horizons
        .iter()
        .map(|&(np, nc)| build_config(&a.controller, Some(np), Some(nc)))
        .collect::<Result<_>>()?;
    let dt = cfgs[0].dt();
    check_builtin(dt, a.allow_expensive)?;
    check_builtin_steps(steps_arg, dt)?;
    let steps = steps_arg.min(builtin_len(dt));
    let sets: Vec<Vec<_>> = cfgs.iter().map(|c| vec![c]).collect();
    cost::bench(&sets, steps, builtin_len(dt)).check(a.allow_expensive)?;
    Ok((cfgs, steps_arg))
}

/// One row of the longitudinal bench (`--json`: one JSON object per line).
#[derive(Debug, serde::Serialize)]
struct BenchRow {
    np: usize,
    nc: usize,
    /// Variables and constraint rows of the condensed QP, and the rows the solver works on
    /// (the implied rows dropped by the MPC's presolve).
    n: usize,
    m: usize,
    m_solver: usize,
    setup_ms: f64,
    median_us: f64,
    p99_us: f64,
    max_us: f64,
    iterations_median: f64,
    solver: &'static str,
    reference: &'static str,
    steps: usize,
    infeasible_steps: usize,
    envelope_steps: usize,
    implausible_samples: usize,
}

/// Time `steps` steps of the MPC of `cfg` over `scenario`: the row and what the steps needed.
fn bench_one(
    cfg: &ValidatedConfig,
    scenario: &Scenario,
    steps: usize,
    status: &Status,
) -> Result<(BenchRow, Safety)> {
    status.set(format!("bench: setting up Np={} Nc={}", cfg.np(), cfg.nc()));
    let t0 = Instant::now();
    let mut mpc = MpcCueing::new(cfg)?;
    if cfg.reference() == ReferenceMode::Preview {
        mpc.load_preview(scenario)?;
    }
    let setup_ms = t0.elapsed().as_secs_f64() * 1e3;
    status.count(
        format!("bench: Np={} Nc={} step", cfg.np(), cfg.nc()),
        steps,
    );
    let mut times = Vec::with_capacity(steps);
    let mut iters = Vec::with_capacity(steps);
    let mut safety = Safety::default();
    for k in 0..steps {
        let s = scenario.sample(k);
        let t = Instant::now();
        mpc.step(&s)?;
        times.push(t.elapsed().as_secs_f64() * 1e6);
        let d = mpc.diagnostics();
        iters.push(d.iterations as f64);
        tally(&mut safety, &d);
        status.inc();
    }
    let ts = TimingStats::from_samples(&times);
    let qp = mpc.condensed();
    let row = BenchRow {
        np: cfg.np(),
        nc: cfg.nc(),
        n: qp.num_variables(),
        m: qp.num_constraints(),
        m_solver: mpc.kept_rows().map_or(qp.num_constraints(), |k| k.len()),
        setup_ms,
        median_us: ts.median,
        p99_us: ts.p99,
        max_us: ts.max,
        iterations_median: TimingStats::from_samples(&iters).median,
        solver: cfg.solver().as_str(),
        reference: cfg.reference().as_str(),
        steps,
        infeasible_steps: safety.infeasible,
        envelope_steps: safety.envelope,
        implausible_samples: safety.implausible,
    };
    Ok((row, safety))
}

/// The files `export-qp` writes.
const EXPORT_FILES: [&str; 10] = [
    "H.npy",
    "A.npy",
    "g.npy",
    "lo.npy",
    "hi.npy",
    "z.npy",
    "step_us.npy",
    "objective.npy",
    "meta.json",
    "rows.json",
];

fn cmd_export(a: ExportArgs) -> Result<i32> {
    output::install_interrupt(OnInterrupt::Exit)?;
    let cfg = build_config(&a.controller, Some(a.np), Some(a.nc))?;
    if a.steps == 0 {
        bail!("--steps must be ≥ 1");
    }
    let mut inputs: Vec<Input<'_>> = Vec::new();
    if let Some(p) = &a.controller.config {
        inputs.push(("--config", p));
    }
    output::check(&a.out, &EXPORT_FILES, &inputs, a.force)?;
    check_builtin(cfg.dt(), a.allow_expensive)?;
    check_builtin_steps(a.steps, cfg.dt())?;
    let steps = a.steps.min(builtin_len(cfg.dt()));
    cost::export(&cfg, steps, builtin_len(cfg.dt())).check(a.allow_expensive)?;
    let mut st = output::prepare(&a.out, &EXPORT_FILES, &inputs, a.force)?;
    let scenario = Scenario::builtin(cfg.dt())?;
    let steps = a.steps.min(scenario.len());
    let status = Status::new(format!(
        "export-qp: setting up Np={} Nc={}",
        cfg.np(),
        cfg.nc()
    ));
    let ticker = status.ticker();
    let mut mpc = MpcCueing::new(&cfg)?;
    if cfg.reference() == ReferenceMode::Preview {
        mpc.load_preview(&scenario)?;
    }
    let m_full = mpc.condensed().num_constraints();
    let rows: Vec<usize> = match (a.reduced, mpc.kept_rows()) {
        (true, Some(k)) => k.to_vec(),
        _ => (0..m_full).collect(),
    };
    let rec = record_qps(&mut mpc, &scenario, steps, &rows, &status)?;
    let step_us = time_steps(&mut mpc, &scenario, steps, &status)?;
    status.set("export-qp: writing the arrays");
    write_qp_arrays(&mut st, &mpc, &rows, &rec, &step_us)?;
    let (n, m) = (mpc.condensed().num_variables(), rows.len());
    let meta = serde_json::json!({
        "problem": "min 0.5 z'Hz + g'z  s.t.  lo <= A z <= hi (one row of g, lo, hi, z per step)",
        "np": cfg.np(), "nc": cfg.nc(), "n": n, "m": m, "steps": steps,
        "m_full": m_full, "reduced": m < m_full,
        "rows": "A, lo, hi hold the rows of the full condensed problem listed in rows.json (all of them unless reduced)",
        "dt": cfg.dt(), "scenario": scenario.name(),
        "solver": cfg.solver().as_str(), "reference": cfg.reference().as_str(),
        "step_us": "wall-clock time of the whole controller step (reference, g/lo/hi filled, QP solved)",
        "infeasible_steps": rec.infeasible,
        "envelope_steps": rec.safety.envelope,
        "implausible_samples": rec.safety.implausible,
        "config": cfg.config(),
    });
    std::fs::write(st.path("meta.json"), serde_json::to_string_pretty(&meta)?)?;
    std::fs::write(st.path("rows.json"), serde_json::to_string(&rows)?)?;
    st.commit()?;
    drop(ticker);
    println!(
        "exported {steps} QPs (n = {n}, m = {m} of {m_full} rows) of Np={} Nc={} to {}",
        cfg.np(),
        cfg.nc(),
        a.out.display()
    );
    Ok(rec.safety.report("export-qp", steps))
}

/// The QPs of a recorded closed-loop run, one row per step (`lo`, `hi`: the exported `rows`).
struct RecordedQps {
    g: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    z: Vec<f64>,
    objective: Vec<f64>,
    /// The steps whose QP was infeasible.
    infeasible: Vec<usize>,
    safety: Safety,
}

/// Run `mpc` over the first `steps` samples of `scenario`, recording each step's QP (`g`, the
/// bounds of `rows`) and solution.
fn record_qps(
    mpc: &mut MpcCueing,
    scenario: &Scenario,
    steps: usize,
    rows: &[usize],
    status: &Status,
) -> Result<RecordedQps> {
    let (n, m) = (mpc.condensed().num_variables(), rows.len());
    let mut r = RecordedQps {
        g: Vec::with_capacity(steps * n),
        lo: Vec::with_capacity(steps * m),
        hi: Vec::with_capacity(steps * m),
        z: Vec::with_capacity(steps * n),
        objective: Vec::with_capacity(steps),
        infeasible: Vec::new(),
        safety: Safety::default(),
    };
    mpc.set_record_qp(true);
    status.count("export-qp: recording step", steps);
    for k in 0..steps {
        mpc.step(&scenario.sample(k))?;
        let d = mpc.diagnostics();
        if d.infeasible {
            r.infeasible.push(k);
        }
        tally(&mut r.safety, &d);
        let (gk, lk, hk) = mpc.last_qp();
        r.g.extend_from_slice(gk);
        r.lo.extend(rows.iter().map(|&i| lk[i]));
        r.hi.extend(rows.iter().map(|&i| hk[i]));
        r.z.extend_from_slice(mpc.last_solution());
        r.objective.push(d.objective);
        status.inc();
    }
    Ok(r)
}

/// Time the same closed loop again without recording (µs per step): the recording fills
/// `g, lo, hi` explicitly, which the native solver's parametric fast path never needs. The run
/// is deterministic, so it solves exactly the QPs recorded.
fn time_steps(
    mpc: &mut MpcCueing,
    scenario: &Scenario,
    steps: usize,
    status: &Status,
) -> Result<Vec<f64>> {
    mpc.reset();
    mpc.set_record_qp(false);
    status.count("export-qp: timing step", steps);
    let mut step_us = Vec::with_capacity(steps);
    for k in 0..steps {
        let s = scenario.sample(k);
        let t = Instant::now();
        mpc.step(&s)?;
        step_us.push(t.elapsed().as_secs_f64() * 1e6);
        status.inc();
    }
    Ok(step_us)
}

/// The `.npy` files of an export: `H`, the `rows` of `A`, and the recorded steps.
fn write_qp_arrays(
    st: &mut output::Staging,
    mpc: &MpcCueing,
    rows: &[usize],
    rec: &RecordedQps,
    step_us: &[f64],
) -> Result<()> {
    use std::io::Write;
    let (n, m, steps) = (mpc.condensed().num_variables(), rows.len(), step_us.len());
    let h = mpc.condensed().h();
    let am = mpc.condensed().a();
    let hflat: Vec<f64> = (0..n * n).map(|k| h[(k / n, k % n)]).collect();
    let aflat: Vec<f64> = (0..m * n).map(|k| am[(rows[k / n], k % n)]).collect();
    let arrays: [(&str, &[f64], usize, Option<usize>); 8] = [
        ("H.npy", &hflat, n, Some(n)),
        ("A.npy", &aflat, m, Some(n)),
        ("g.npy", &rec.g, steps, Some(n)),
        ("lo.npy", &rec.lo, steps, Some(m)),
        ("hi.npy", &rec.hi, steps, Some(m)),
        ("z.npy", &rec.z, steps, Some(n)),
        ("step_us.npy", step_us, steps, None),
        ("objective.npy", &rec.objective, steps, None),
    ];
    for (name, data, rows, cols) in arrays {
        let mut w = st.create(name)?;
        npy::write_npy(&mut w, data, rows, cols)?;
        w.flush()?;
    }
    Ok(())
}
