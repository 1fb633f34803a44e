//! The `mca` command: simulate the MPC-based motion cueing algorithm, benchmark its QPs and
//! export them for peer solvers, tune its horizons or its weights, predictor and the washout
//! for perceptual fidelity, and compare the cueing algorithms on a drive library. See
//! `docs/cli.md`.
//!
//! Every command checks its output directory and estimates its cost before any work, shows
//! progress of long work (also when stderr is not a terminal) and exits with a status that tells
//! whether the platform stayed safe ([`status`]).

mod budget;
mod compare;
mod cost;
mod drives;
mod fidelity;
mod live;
mod omct;
mod platform;
mod sixdof;
mod status;
mod study;
mod tune;

// The library modules other files reach as `crate::…`.
use mca_cueing::input as bytes;
use mca_cueing::simulate_runs as runs;
use mca_output as output;
use mca_output::progress;
use mca_plot as plots;

use crate::cost::Check;
use anyhow::{Result, bail};
use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use mca_cueing::bench::{self, QpExport};
use mca_cueing::recording::{ColumnSet, ReadOptions, builtin_len};
use mca_cueing::{
    Channel, ChannelDrive, CueingConfig, Recording, ReferenceMode, SolverKind, ValidatedConfig,
};
use output::{Input, OnInterrupt};
use progress::Status;
use status::{Safety, SafetyReport};
use std::path::PathBuf;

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
    #[arg(long, value_name = "N", default_value_t = mca_cueing::recording::MAX_SAMPLES)]
    pub max_samples: usize,
    /// Largest gap between two rows of a CSV recording (s; `inf` accepts any); a larger hole is
    /// an error rather than a silent straight line.
    #[arg(long, value_name = "SECONDS", default_value_t = mca_cueing::recording::MAX_GAP)]
    pub max_gap: f64,
}

impl ReadArgs {
    /// The reader's options: `--max-samples`, `--max-gap`.
    pub fn options(&self) -> ReadOptions {
        ReadOptions::default()
            .with_max_samples(self.max_samples)
            .with_max_gap(self.max_gap)
    }

    /// Read `builtin`, `builtin-lap` or a CSV file at `dt` for a longitudinal command
    /// ([`mca_cueing::drive::DriveRead`]; a recording without lateral, vertical or yaw columns
    /// with [`ColumnSet::Longitudinal`]), printing the reader's warnings on stderr. The reader's
    /// options are checked first, whatever the drive; reading is bounded by `--max-samples`
    /// (checked before anything is allocated); a cap so high that reading alone could exceed
    /// the memory limit needs `allow_expensive`.
    pub fn load(&self, spec: &str, dt: f64, allow_expensive: bool) -> Result<Recording> {
        let source = mca_cueing::drive::DriveSource::parse(spec);
        let opts = self.options();
        opts.validate()?;
        let read = mca_cueing::drive::DriveRead::new(source, dt, opts)?;
        let bound = read.bound();
        if !matches!(bound, mca_cueing::drive::ReadBound::BuiltinLap { .. }) {
            let per_sample = mca_tuning::run_cost::LONGITUDINAL_READ_BYTES;
            mca_tuning::run_cost::check_reading(bound, per_sample, allow_expensive)?;
        }
        let six = match read.source().path() {
            Some(p) => platform::recording_has_other_channels(p)?,
            None => false,
        };
        let read = match six {
            true => read,
            false => read.with_columns(ColumnSet::Longitudinal),
        };
        let s = read.read()?;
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
        mca_cueing::recording::check_builtin_len(dt)?;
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
    washout: Option<&mca_cueing::config::ValidatedWashout>,
    scenario: &ChannelDrive,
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
    let report =
        mca_cueing::report::RunReport::one_channel(a.algorithm, cfg, washout, scenario, sim);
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
        let n = mca_cueing::recording::check_builtin_samples(cfg.dt(), a.read.max_samples)?;
        estimate(n).check(a.allow_expensive)?;
    }
    let scenario = a.read.load(&scenario_arg, cfg.dt(), a.allow_expensive)?;
    let scenario = mca_cueing::drive::keep(scenario, a.samples)?.channel(Channel::Longitudinal)?;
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
    write_simulation(&mut st, &a, &cfg, wcfg.as_ref(), &scenario, &sim, &status)?;
    st.commit()?;
    drop(ticker);
    let washout = a.algorithm == AlgorithmArg::Washout;
    let summary = mca_cueing::summary::longitudinal_summary;
    print!("{}", summary(washout, &cfg, &scenario, &sim.metrics, &out));
    Ok(Safety::of(&sim.metrics).report("simulate", scenario.len()))
}

/// `mca bench` of the four channels.
fn six_bench(a: BenchArgs, scenario: String) -> Result<sixdof::SixBench> {
    refuse_longitudinal_only(&a.controller)?;
    Ok(sixdof::SixBench {
        horizons: a.horizons.unwrap_or_else(|| bench::SIX_DOF_HORIZONS.into()),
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
    let plan = bench::QpBenchPlan::new(&scenario, a.samples, a.horizons.as_deref(), a.steps)?;
    output::install_interrupt(OnInterrupt::Exit)?;
    let cfgs: Vec<ValidatedConfig> = plan
        .horizons
        .iter()
        .map(|&(np, nc)| build_config(&a.controller, Some(np), Some(nc)))
        .collect::<Result<_>>()?;
    let dt = cfgs[0].dt();
    check_builtin(dt, a.allow_expensive)?;
    let steps = plan.steps_at(dt)?;
    let sets: Vec<Vec<_>> = cfgs.iter().map(|c| vec![c]).collect();
    cost::bench(&sets, steps, builtin_len(dt)).check(a.allow_expensive)?;
    let scenario = Recording::builtin(dt)?.channel(Channel::Longitudinal)?;
    let status = Status::new("bench");
    let ticker = status.ticker();
    if !a.json {
        println!("{}", bench::QpRow::table_header(steps, &cfgs[0]));
    }
    let mut code = status::OK;
    for cfg in &cfgs {
        let row = bench::bench_qp(cfg, &scenario, steps, &mut status.clone())?;
        match a.json {
            true => println!("{}", serde_json::to_string(&row)?),
            false => println!("{}", row.table_line()),
        }
        let who = format!("bench {}x{}", row.np, row.nc);
        code = status::worst(code, fallbacks(row.fallbacks()).report(&who, steps));
    }
    drop(ticker);
    Ok(code)
}

/// What the steps of a longitudinal bench or export needed: `(infeasible, envelope,
/// implausible)` steps.
fn fallbacks((infeasible, envelope, implausible): (usize, usize, usize)) -> Safety {
    Safety {
        infeasible,
        envelope,
        implausible,
        ..Safety::default()
    }
}

fn cmd_export(a: ExportArgs) -> Result<i32> {
    output::install_interrupt(OnInterrupt::Exit)?;
    let cfg = build_config(&a.controller, Some(a.np), Some(a.nc))?;
    bench::check_steps_given(Some(a.steps))?;
    let config = a.controller.config.as_deref();
    let inputs: Vec<Input<'_>> = config.map(|p| ("--config", p)).into_iter().collect();
    let files = &QpExport::FILES;
    output::check(&a.out, files, &inputs, a.force)?;
    check_builtin(cfg.dt(), a.allow_expensive)?;
    let steps = bench::builtin_steps(a.steps, cfg.dt())?;
    cost::export(&cfg, steps, builtin_len(cfg.dt())).check(a.allow_expensive)?;
    let mut st = output::prepare(&a.out, files, &inputs, a.force)?;
    let scenario = Recording::builtin(cfg.dt())?.channel(Channel::Longitudinal)?;
    let status = Status::new("export-qp");
    let ticker = status.ticker();
    let x = QpExport::record(&cfg, &scenario, steps, a.reduced, &mut status.clone())?;
    status.set("export-qp: writing the arrays");
    for (name, array) in x.arrays()? {
        let mut w = st.create(name)?;
        array.write_to(&mut w)?;
        std::io::Write::flush(&mut w)?;
    }
    let meta = x.meta(&cfg, &scenario).to_json_pretty()?;
    std::fs::write(st.path("meta.json"), meta)?;
    std::fs::write(st.path("rows.json"), serde_json::to_string(&x.rows)?)?;
    st.commit()?;
    drop(ticker);
    println!("{}", x.summary(&cfg, &a.out));
    Ok(fallbacks(x.fallbacks()).report("export-qp", steps))
}
