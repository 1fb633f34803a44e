//! `mca live`, `mca send` and `mca bench-live`: the 6-DoF cueing in real time between a
//! driving simulator and a motion platform, a 6-DoF recording played as a stand-in simulator,
//! and the localhost benchmark of the loop's timing (see `docs/live.md`).
//!
//! The controller is the 6-DoF algorithm of `mca_cueing::sixdof` (`mca_live::Controller`):
//! the default 6-DoF configuration, or a 6-DoF `--config` (the `mca simulate --channels all --write-config`
//! format); a longitudinal `--config` (the format of `mca simulate`, what `mca live` read
//! before it drove six degrees of freedom) or `--channels longitudinal` runs the same
//! algorithm with the longitudinal channel alone.

use crate::status::{self, Safety, SafetyReport};
use crate::{AlgorithmArg, ControllerArgs, ReadArgs, cost};
use anyhow::{Context, Result, bail};
use clap::Args;
use mca_cueing::Recording;
use mca_cueing::recording::lap::LAP_DURATION;
use mca_live::report::{Finding, Severity};
use mca_live::rt::{Report, SenderFilter};
use mca_live::safety::{ReturnLimits, SafetySettings};
use mca_live::session::{self, BenchSpec, Ended, LiveSpec, LoopSettings, SendSpec};
use mca_live::setup::{Built, ControllerSpec, DEFAULT_BAUD, Destination, Overrides};
use mca_live::{ChannelSet, LoopMode, OutputKind, Sampling};
use mca_tuning::drive_load::{ReadLimits, load_motion as load_motion_file};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Options of the controller and its safety shared by `live` and `bench-live`.
#[derive(Args, Debug, Clone)]
pub struct LoopArgs {
    /// Prediction horizon Np of every channel (default: the configuration's, else 570).
    #[arg(long)]
    np: Option<usize>,
    /// Control horizon Nc of every channel (default: the configuration's, else 18).
    #[arg(long)]
    nc: Option<usize>,
    /// `--config` is a 6-DoF configuration (TOML with [longitudinal], [lateral], [vertical],
    /// [yaw] tables, `mca simulate --channels all --write-config`) or a longitudinal one (`mca simulate`'s);
    /// --solver and --reference apply to every channel.
    #[command(flatten)]
    controller: ControllerArgs,
    /// The channels that cue: `six` (default; the 6-DoF configuration) or `longitudinal`
    /// (surge and pitch alone, the longitudinal configuration). Default: what --config is.
    #[arg(long, value_enum)]
    channels: Option<ChannelSet>,
    /// Cueing algorithm.
    #[arg(long, value_enum, default_value = "mpc")]
    algorithm: AlgorithmArg,
    /// TOML file of the washout filter (with --algorithm washout).
    #[arg(long, value_name = "FILE")]
    washout_config: Option<PathBuf>,
    /// Telemetry loss: no accepted packet for this long returns the platform to neutral (s).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.5)]
    timeout: f64,
    /// Start-up ramp: the telemetry is faded in over this long (s; 0 = none).
    #[arg(long, value_name = "SECONDS", default_value_t = 2.0)]
    ramp: f64,
    /// Largest rotation rate (pitch, roll, yaw) of the neutral return (rad/s).
    #[arg(long, value_name = "RAD_PER_S", default_value_t = ReturnLimits::default().rate)]
    return_rate: f64,
    /// Largest translation acceleration (surge, sway, heave) of the neutral return (m/s²).
    #[arg(long, value_name = "M_PER_S2", default_value_t = ReturnLimits::default().accel)]
    return_accel: f64,
    /// Busy-wait this long before each deadline after sleeping (µs): precision against CPU.
    #[arg(long, value_name = "US", default_value_t = 1000)]
    spin_us: u64,
    /// A step starting more than this after its deadline counts as late (ms).
    #[arg(long, value_name = "MS", default_value_t = 1.0)]
    late_ms: f64,
    /// Seconds between status lines on stderr (0: none).
    #[arg(long, value_name = "SECONDS", default_value_t = 5.0)]
    status_interval: f64,
    /// Run the loop's thread with real-time priority N (1–99, SCHED_FIFO, Linux; needs root
    /// or CAP_SYS_NICE; set through `chrt`): keeps the deadlines on a busy machine.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=99))]
    rt_priority: Option<u8>,
}

#[derive(Args, Debug)]
pub struct LiveArgs {
    /// UDP address to receive telemetry on (port 0 picks a free one, printed at start). The
    /// default 127.0.0.1 is reachable from this machine only: for a game on another PC or a
    /// console, listen on 0.0.0.0:PORT (all interfaces) or this machine's LAN address.
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1:4444")]
    listen: SocketAddr,
    /// Take telemetry only from this sender: IP or IP:PORT. Default: the first sender whose
    /// packet is accepted is locked in (until its telemetry is lost); packets from any other
    /// are dropped, counted as "other sender" and warned about.
    #[arg(long, value_name = "IP[:PORT]")]
    from: Option<SenderFilter>,
    /// Telemetry format: generic, outsim (LFS, OutSim ID 0), outsim:id (OutSim ID not 0),
    /// outsim2[:HEX] (OutSimPack2, OutSim Opts), f1 (F1 23/24/25), xplane (X-Plane 12),
    /// xplane11, forza (Forza Data Out), beamng (BeamNG MotionSim), dirt (DiRT Rally 1/2, DiRT
    /// 4, extradata="3") (see docs/live-formats.md). Packets that show another format, version or
    /// OutSim options stop the run (exit status 1), naming the input that reads them.
    #[arg(long, value_name = "FORMAT", default_value = "generic")]
    input: String,
    /// The platform controller: a UDP address IP:PORT (sends refused there, nothing listening,
    /// are counted and warned about), or a serial port serial:PATH[@BAUD] (default 115200 baud,
    /// 8N1; --output cobs or text; a rate the baud rate cannot carry is refused).
    #[arg(long, value_name = "ADDR|serial:PATH[@BAUD]")]
    to: Destination,
    /// What to send.
    #[arg(long, value_enum, default_value = "pose")]
    output: OutputKind,
    /// Text template for --output text: {x} {y} {z} {roll} {pitch} {yaw} {l1}…{l6}, each
    /// optionally with its own integer range {l1:0:1023}; \n \r \t \\ escapes, {{ }} braces.
    /// SimTools' <Axis1a>…<Axis6a> and X-Sim's ~a01~…~a06~ are the legs 1–6 (in --range),
    /// X-Sim's ~13~ a literal byte; every value is written as decimal text.
    #[arg(long, value_name = "TEMPLATE")]
    template: Option<String>,
    /// Integer range LO:HI the text values are mapped onto (--output text).
    #[arg(long, value_name = "LO:HI", default_value = "0:65535")]
    range: String,
    /// Fixed rate (default) or lock-step.
    #[arg(long, value_enum, default_value = "fixed-rate")]
    mode: LoopMode,
    /// How the fixed-rate loop forms a step's sample.
    #[arg(long, value_enum, default_value = "hold")]
    sampling: Sampling,
    #[command(flatten)]
    common: LoopArgs,
    /// Write the vehicle samples of the run as a scenario CSV (mca simulate --scenario).
    #[arg(long, value_name = "FILE")]
    record: Option<PathBuf>,
    /// Replace an existing --record file.
    #[arg(long)]
    force: bool,
    /// End the run after this long (s): return to neutral, then exit.
    #[arg(long, value_name = "SECONDS")]
    duration: Option<f64>,
    /// End after the first telemetry session: when it is lost, return to neutral and exit.
    #[arg(long)]
    once: bool,
}

#[derive(Args, Debug)]
pub struct SendArgs {
    /// `builtin` (the 35 s longitudinal drive), `builtin-lap` (the 85 s 6-DoF lap) or a CSV
    /// recording (columns t and any of a_x, a_y, a_z, w_roll, w_pitch, w_yaw, phi, theta, psi),
    /// e.g. one from mca live --record; every axis is sent (psi is not: no format carries it).
    #[arg(
        long,
        default_value = "builtin",
        value_name = "builtin|builtin-lap|FILE"
    )]
    scenario: String,
    /// UDP address to send to (mca live --listen).
    #[arg(long, value_name = "ADDR")]
    to: SocketAddr,
    /// Telemetry format.
    #[arg(long, value_name = "FORMAT", default_value = "generic")]
    format: String,
    /// Packets per second (the recording is resampled to it).
    #[arg(long, value_name = "HZ", default_value_t = 100.0)]
    rate: f64,
    /// Time scale: 2 plays twice as fast (the time stamps stay the recording's).
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Play the recording this many times.
    #[arg(long, default_value_t = 1)]
    repeat: u32,
    /// Stop after this long (s).
    #[arg(long, value_name = "SECONDS")]
    duration: Option<f64>,
    /// Generic format: send the specific force f = a − g_body instead of the acceleration.
    #[arg(long)]
    specific_force: bool,
    #[command(flatten)]
    read: ReadArgs,
}

#[derive(Args, Debug)]
pub struct BenchLiveArgs {
    /// Length of the run (s).
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0)]
    duration: f64,
    /// Rate of the stand-in game on localhost (Hz), independent of the loop's.
    #[arg(long, value_name = "HZ", default_value_t = 100.0)]
    telemetry_rate: f64,
    /// Output form sent to the local listener.
    #[arg(long, value_enum, default_value = "pose")]
    output: OutputKind,
    /// Integer range of --output text and cobs.
    #[arg(long, value_name = "LO:HI", default_value = "0:65535")]
    range: String,
    /// Send to a serial port instead of UDP: a pseudo-terminal pair made for the run (the loop
    /// writes to its slave as to a device at --baud, a reader thread decodes the master end);
    /// needs --output cobs or text. Unix only.
    #[arg(long)]
    serial_pty: bool,
    /// Baud rate declared for --serial-pty (checked against the rate as for a real port).
    #[arg(long, value_name = "BAUD", default_value_t = DEFAULT_BAUD)]
    baud: u32,
    #[command(flatten)]
    common: LoopArgs,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
}

/// The loop's options of the common flags.
fn settings_of(a: &LoopArgs) -> LoopSettings {
    let ret = ReturnLimits {
        rate: a.return_rate,
        accel: a.return_accel,
        ..ReturnLimits::default()
    };
    LoopSettings {
        safety: SafetySettings {
            timeout: a.timeout,
            ramp: a.ramp,
            ret,
        },
        spin_us: a.spin_us,
        late_ms: a.late_ms,
        status_interval: a.status_interval,
        rt_priority: a.rt_priority,
    }
}

/// The controller of the common options ([`ControllerSpec::build`]; its notes on stderr).
fn controller(a: &LoopArgs) -> Result<Built> {
    let spec = ControllerSpec {
        config: a.controller.config.as_deref(),
        channels: a.channels,
        overrides: Overrides {
            np: a.np,
            nc: a.nc,
            solver: a.controller.solver,
            reference: a.controller.reference,
        },
        algorithm: a.algorithm,
        washout_config: a.washout_config.as_deref(),
    };
    Ok(spec.build(&mut |n| eprintln!("{n}"))?)
}

/// The Ctrl-C handler of the live commands: the first sets `flag` (the loop returns to neutral
/// and exits), a second exits at once.
fn install_stop(what: &'static str) -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            eprintln!("\ninterrupted again: exiting now ({what} not finished)");
            std::process::exit(crate::output::INTERRUPTED);
        }
        eprintln!("\ninterrupted: {what} (Ctrl-C again to exit at once)");
    })
    .context("cannot install the Ctrl-C handler")?;
    Ok(flag)
}

/// The exit status of a run that ended: the safety counters and `findings` said on stderr
/// (a finding's weight: a fallback 4, an error 1).
fn ended_status(who: &str, rep: &Report, findings: &[Finding]) -> i32 {
    let c = &rep.counters;
    let safety = Safety {
        workspace: c.workspace as usize,
        legs: c.legs as usize,
        infeasible: c.infeasible as usize,
        envelope: c.envelope as usize,
        implausible: c.implausible as usize,
    };
    let mut code = safety.report(who, c.steps as usize);
    for f in findings {
        let weight = match f.severity {
            Severity::Warning => status::OK,
            Severity::Fallback => status::FALLBACK,
            Severity::Error => status::ERROR,
        };
        if weight == status::OK {
            eprintln!("{}", f.text);
        } else {
            eprintln!("{} (exit status {weight})", f.text);
            code = status::worst(code, weight);
        }
    }
    code
}

/// The lines of a run that ended on stdout.
fn print_ended(e: &Ended) {
    for line in &e.stdout {
        println!("{line}");
    }
}

pub fn run_live(a: LiveArgs) -> Result<i32> {
    let stop = install_stop("returning the platform to neutral, then exiting")?;
    let built = controller(&a.common)?;
    let spec = LiveSpec {
        listen: a.listen,
        from: a.from,
        input: &a.input,
        to: &a.to,
        output: a.output,
        template: a.template.as_deref(),
        range: &a.range,
        mode: a.mode,
        sampling: a.sampling,
        record: a.record.as_deref(),
        force: a.force,
        duration: a.duration,
        once: a.once,
        settings: settings_of(&a.common),
    };
    let e = session::live(&spec, built, &stop, &mut |l| eprintln!("{l}"))?;
    print_ended(&e);
    let rep = &e.report;
    if rep.missed > 0 {
        eprintln!(
            "warning: live: {} missed deadlines (steps whose command left after the next tick)",
            rep.missed
        );
    }
    // An interrupted clean run exits with the interrupt's status.
    let code = ended_status("live", rep, &e.findings);
    Ok(if code == status::OK && stop.load(Ordering::SeqCst) {
        crate::output::INTERRUPTED
    } else {
        code
    })
}

/// `builtin` (the longitudinal drive, the other axes at rest), `builtin-lap` (the 6-DoF lap)
/// or a CSV recording with any of the 6-DoF columns, read at `dt` within the reader's limits.
fn load_motion(read: &ReadArgs, spec: &str, dt: f64) -> Result<Recording> {
    match spec {
        "builtin" => read.load("builtin", dt, false),
        "builtin-lap" => {
            let n = ((LAP_DURATION / dt).round() as usize).saturating_add(1);
            if n > read.max_samples {
                bail!(
                    "the built-in {LAP_DURATION} s lap at {} Hz has {n} samples, more than \
                     --max-samples = {}; raise --max-samples or lower --rate",
                    1.0 / dt,
                    read.max_samples
                );
            }
            Ok(Recording::builtin_lap(dt)?)
        }
        path => {
            let limits = ReadLimits {
                max_samples: read.max_samples,
                max_gap: read.max_gap,
            };
            limits.options()?;
            // Ten columns where a longitudinal command's estimate counts four.
            let bytes = read.max_samples as f64 * cost::SCENARIO_BYTES * 2.5;
            if bytes > cost::MAX_BYTES {
                bail!(
                    "refusing to start: --max-samples {} lets the recording take up to {} \
                     before any check; lower --max-samples",
                    read.max_samples,
                    cost::fmt_bytes(bytes)
                );
            }
            let warn = &mut |w| eprintln!("{w}");
            Ok(load_motion_file(limits, Some(Path::new(path)), dt, warn)
                .with_context(|| format!("--scenario {path}"))?)
        }
    }
}

pub fn run_send(a: SendArgs) -> Result<i32> {
    let stop = install_stop("stopping the sender")?;
    let spec = SendSpec {
        to: a.to,
        format: &a.format,
        specific_force: a.specific_force,
        rate: a.rate,
        speed: a.speed,
        repeat: a.repeat,
        duration: a.duration,
    };
    let mut encoder = spec.encoder()?;
    let scenario = load_motion(&a.read, &a.scenario, 1.0 / a.rate)?;
    let say = &mut |l| eprintln!("{l}");
    let r = spec.send(encoder.as_mut(), &scenario, &stop, say)?;
    println!("{}", r.line());
    Ok(if stop.load(Ordering::SeqCst) {
        crate::output::INTERRUPTED
    } else {
        status::OK
    })
}

pub fn run_bench(a: BenchLiveArgs) -> Result<i32> {
    let stop = install_stop("ending the benchmark")?;
    let spec = BenchSpec {
        duration: a.duration,
        telemetry_rate: a.telemetry_rate,
        output: a.output,
        range: &a.range,
        serial_pty: a.serial_pty,
        baud: a.baud,
        json: a.json,
        settings: settings_of(&a.common),
    };
    spec.check()?;
    let built = controller(&a.common)?;
    let b = spec.run(built, &stop, &mut |l| eprintln!("{l}"))?;
    print_ended(&b.ended);
    let mut code = ended_status("bench-live", &b.ended.report, &b.ended.findings);
    if b.damaged > 0 {
        let n = b.damaged;
        eprintln!("error: bench-live: {n} frames arrived damaged on the serial line");
        code = status::worst(code, status::ERROR);
    }
    if b.ended.report.missed > 0 {
        let n = b.ended.report.missed;
        eprintln!("warning: bench-live: {n} missed deadlines");
    }
    Ok(code)
}
