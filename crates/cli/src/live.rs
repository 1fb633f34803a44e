//! `mca live`, `mca send` and `mca bench-live`: the 6-DoF cueing in real time between a
//! driving simulator and a motion platform, a 6-DoF recording played as a stand-in simulator,
//! and the localhost benchmark of the loop's timing (see `docs/live.md`).
//!
//! The controller is the 6-DoF algorithm of `mca_cueing::sixdof` (`mca_live::Controller`):
//! the default 6-DoF configuration, or a 6-DoF `--config` (the `mca simulate --channels all --write-config`
//! format); a longitudinal `--config` (the format of `mca simulate`, what `mca live` read
//! before it drove six degrees of freedom) or `--channels longitudinal` runs the same
//! algorithm with the longitudinal channel alone.

use crate::status::{self, Safety};
use crate::{AlgorithmArg, ControllerArgs, ReadArgs, build_config, cost};
use anyhow::{Context, Result, bail};
use clap::Args;
use mca_cueing::lap::LAP_DURATION;
use mca_cueing::scenario::ReadOptions;
use mca_cueing::sixdof::{SixDofConfig, ValidatedSixDof};
use mca_cueing::{Channel, MotionScenario, WashoutConfig};
use mca_live::bench_rig::{Platform, game_drive, spawn_game};
use mca_live::replay::{SendOptions, send_scenario};
use mca_live::report::{self, Bench, LoopbackNote, Severity, bench_json, notice_line, status_line};
use mca_live::rt::{Event, Report, SenderFilter, SpinClock, run};
use mca_live::safety::{ReturnLimits, SafetySettings};
use mca_live::serial::check_capacity;
use mca_live::setup::{self, Built, Chosen, DEFAULT_BAUD, Destination, Overrides};
use mca_live::source::{UdpSource, decoder_for, encoder_for};
use mca_live::{ChannelSet, Core, CoreSettings, LoopMode, OutputKind, Sampling};
use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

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

fn safety_of(a: &LoopArgs) -> SafetySettings {
    SafetySettings {
        timeout: a.timeout,
        ramp: a.ramp,
        ret: ReturnLimits {
            rate: a.return_rate,
            accel: a.return_accel,
            ..ReturnLimits::default()
        },
    }
}

/// The 6-DoF configuration of `six` (or the default) with the common options' horizons,
/// solver and reference on every channel, validated.
fn six_config(a: &LoopArgs, six: Option<SixDofConfig>) -> Result<ValidatedSixDof> {
    let what = a
        .controller
        .config
        .as_ref()
        .map_or("the default 6-DoF configuration".to_string(), |p| {
            format!("--config {}", p.display())
        });
    let overrides = Overrides {
        np: a.np,
        nc: a.nc,
        solver: a.controller.solver,
        reference: a.controller.reference,
    };
    let mut cfg = six.unwrap_or_default();
    for c in Channel::ALL {
        let ch = cfg.get(c);
        crate::check_horizon_flags(
            a.np,
            a.nc,
            (ch.np, ch.nc),
            &format!("the {c} channel of {what}"),
        )?;
        overrides.apply(cfg.get_mut(c), c, &mut |n| eprintln!("{n}"));
    }
    cfg.validate().with_context(|| what.clone())
}

/// The controller of the common options: the 6-DoF one, or the longitudinal channel alone (a
/// longitudinal `--config` or `--channels longitudinal`).
fn controller(a: &LoopArgs) -> Result<Built> {
    if a.washout_config.is_some() && a.algorithm != AlgorithmArg::Washout {
        bail!("--washout-config is only used with --algorithm washout");
    }
    let config = a.controller.config.as_deref();
    let chosen = setup::choose(config, a.channels, &mut |n| eprintln!("{n}"))?;
    // The washout of --algorithm washout (`None`: the MPC), read once the configuration is.
    let washout = || -> Result<Option<WashoutConfig>> {
        Ok(match (a.algorithm, &a.washout_config) {
            (AlgorithmArg::Mpc, _) => None,
            (AlgorithmArg::Washout, Some(p)) => Some(WashoutConfig::from_toml_path(p)?),
            (AlgorithmArg::Washout, None) => Some(WashoutConfig::default()),
        })
    };
    Ok(match chosen {
        Chosen::Six(six) => {
            let cfg = six_config(a, six.map(|c| *c))?;
            Built::six(&cfg, washout()?.as_ref())?
        }
        Chosen::Longitudinal => {
            let cfg = build_config(&a.controller, a.np, a.nc)?;
            Built::longitudinal(&cfg, washout()?.as_ref())?
        }
    })
}

/// Give the calling thread the real-time priority `prio` (SCHED_FIFO) with `chrt -f -p`, which
/// applies to a thread id on Linux; says on stderr whether it worked. Done before the loop.
fn set_rt_priority(prio: Option<u8>) {
    let Some(prio) = prio else { return };
    let tid = std::fs::read_link("/proc/thread-self")
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()));
    let Some(tid) = tid else {
        eprintln!("warning: --rt-priority: no /proc/thread-self (Linux only); running without it");
        return;
    };
    let ok = std::process::Command::new("chrt")
        .args(["-f", "-p", &prio.to_string(), &tid])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        eprintln!("live: loop thread {tid} runs with SCHED_FIFO priority {prio}");
    } else {
        eprintln!(
            "warning: --rt-priority: `chrt -f -p {prio} {tid}` failed (needs root or \
             CAP_SYS_NICE, and util-linux's chrt); running without it"
        );
    }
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

fn safety_counts(r: &Report) -> Safety {
    let c = &r.counters;
    Safety {
        workspace: c.workspace as usize,
        legs: c.legs as usize,
        infeasible: c.infeasible as usize,
        envelope: c.envelope as usize,
        implausible: c.implausible as usize,
    }
}

/// Warnings for what the loop survived on stderr; the status they imply (controller errors: 4,
/// the platform went home; a recording that could not be written: 1).
fn loop_problems(r: &Report, who: &str) -> i32 {
    let mut code = status::OK;
    for f in report::loop_findings(r, who) {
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

/// The end-of-run summary on stdout.
fn summary(r: &Report, fixed_rate: bool) {
    for line in report::summary(r, fixed_rate) {
        println!("{line}");
    }
}

pub fn run_live(a: LiveArgs) -> Result<i32> {
    const WHO: &str = "live";
    let stop = install_stop("returning the platform to neutral, then exiting")?;
    let built = controller(&a.common)?;
    let decoder = decoder_for(&a.input)?;
    let format = setup::output_format(a.output, a.template.as_deref(), &a.range, built.scale)?;
    let settings = CoreSettings {
        safety: safety_of(&a.common),
        sampling: a.sampling,
        geometry: built.geometry.clone(),
    };
    let mode = a.mode;
    if mode == LoopMode::LockStep && a.sampling == Sampling::Interpolate {
        bail!("--sampling interpolate needs --mode fixed-rate (lock-step steps on each packet)");
    }
    let c = &a.common;
    let opts = setup::run_options(mode, a.duration, a.once, c.status_interval, c.late_ms)?;
    let (dt, channels) = (built.dt, built.channels.describe());
    let mut core = Core::with_controller(built.controller, decoder, settings)?;
    if let Some(f) = a.from {
        core.set_sender(f);
    }
    let mut source = UdpSource::bind(a.listen)?;
    let listen = source.local_addr()?;
    let mut sink = a.to.open(format, dt)?;
    let mut recorder = open_recorder(&a, &core, listen, built.channels, dt)?;
    eprintln!(
        "live: listening on {listen} ({}), sending {} to {}; {} ({channels}) at {} Hz ({}); \
         loss timeout {} s, ramp {} s; Ctrl-C returns to neutral and exits",
        a.input,
        a.output.as_str(),
        a.to,
        core.controller_name(),
        1.0 / dt,
        match mode {
            LoopMode::FixedRate => "fixed rate",
            LoopMode::LockStep => "lock-step",
        },
        a.common.timeout,
        a.common.ramp
    );
    set_rt_priority(a.common.rt_priority);
    let mut clock = SpinClock::new(Duration::from_micros(a.common.spin_us));
    let mut loopback = LoopbackNote::new(listen);
    let rep = run(
        &mut core,
        &mut source,
        sink.as_mut(),
        &mut clock,
        recorder.as_mut(),
        &opts,
        &stop,
        &mut |e| match e {
            Event::Status(r) => {
                eprintln!("{}", status_line(r));
                if let Some(note) = loopback.check(r) {
                    eprintln!("{note}");
                }
            }
            Event::Notice(n) => eprintln!("{}", notice_line(WHO, &n)),
        },
    )?;
    summary(&rep, mode == LoopMode::FixedRate);
    if let Some(r) = &recorder {
        println!("recorded {} rows to {}", r.rows(), r.path().display());
    }
    Ok(live_status(&a, &core, &rep, stop.load(Ordering::SeqCst)))
}

/// The `--record` file of `mca live` ([`report::open_recorder`]).
fn open_recorder(
    a: &LiveArgs,
    core: &Core,
    listen: SocketAddr,
    channels: ChannelSet,
    dt: f64,
) -> Result<Option<mca_live::record::Recorder>> {
    let Some(p) = &a.record else {
        return Ok(None);
    };
    let name = core.controller_name();
    let r = report::open_recorder(p, a.force, &a.input, listen, name, channels, dt)?;
    Ok(Some(r))
}

/// The exit status of a live run (missed deadlines and a misconfigured input said on stderr);
/// an interrupted clean run exits with the interrupt's status.
fn live_status(a: &LiveArgs, core: &Core, rep: &Report, stopped: bool) -> i32 {
    if rep.missed > 0 {
        eprintln!(
            "warning: live: {} missed deadlines (steps whose command left after the next tick)",
            rep.missed
        );
    }
    let mut code = status::worst(
        safety_counts(rep).report("live", rep.counters.steps as usize),
        loop_problems(rep, "live"),
    );
    if let Some(fix) = core.stopped_misconfigured() {
        eprintln!(
            "error: live: stopped: the packets do not match --input {}: {fix} (exit status {})",
            a.input,
            status::ERROR
        );
        code = status::worst(code, status::ERROR);
    }
    if code == status::OK && stopped {
        crate::output::INTERRUPTED
    } else {
        code
    }
}

/// `builtin` (the longitudinal drive, the other axes at rest), `builtin-lap` (the 6-DoF lap)
/// or a CSV recording with any of the 6-DoF columns, read at `dt` within the reader's limits.
fn load_motion(read: &ReadArgs, spec: &str, dt: f64) -> Result<MotionScenario> {
    match spec {
        "builtin" => Ok(MotionScenario::from_longitudinal(
            &read.load("builtin", dt, false)?,
        )),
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
            Ok(MotionScenario::builtin_lap(dt)?)
        }
        path => {
            let opts = ReadOptions::default()
                .with_max_samples(read.max_samples)
                .with_max_gap(read.max_gap);
            opts.validate()?;
            // Ten columns where the longitudinal reader's estimate counts four.
            let bytes = read.max_samples as f64 * cost::SCENARIO_BYTES * 2.5;
            if bytes > cost::MAX_BYTES {
                bail!(
                    "refusing to start: --max-samples {} lets the recording take up to {} \
                     before any check; lower --max-samples",
                    read.max_samples,
                    cost::fmt_bytes(bytes)
                );
            }
            let s = MotionScenario::from_csv_path_with(path, dt, &opts)
                .with_context(|| format!("--scenario {path}"))?;
            for w in s.warnings() {
                eprintln!("warning: scenario {}: {w}", s.name());
            }
            Ok(s)
        }
    }
}

pub fn run_send(a: SendArgs) -> Result<i32> {
    let stop = install_stop("stopping the sender")?;
    if !(a.rate.is_finite() && a.rate >= 10.0 && a.rate <= 10_000.0) {
        bail!(
            "--rate must be in [10, 10000] Hz, got {}",
            mca_cueing::error::num(a.rate)
        );
    }
    if a.repeat == 0 {
        bail!("--repeat must be ≥ 1");
    }
    let mut encoder = encoder_for(&a.format, a.specific_force)?;
    if a.specific_force && a.format != "generic" {
        bail!("--specific-force is only used with --format generic");
    }
    let scenario = load_motion(&a.read, &a.scenario, 1.0 / a.rate)?;
    let socket = UdpSocket::bind(if a.to.is_ipv4() {
        "0.0.0.0:0"
    } else {
        "[::]:0"
    })
    .context("cannot open a UDP socket")?;
    eprintln!(
        "send: {} ({} samples at {} Hz, {:.1} s{}) to {} as {}",
        scenario.name(),
        scenario.len(),
        a.rate,
        scenario.len() as f64 / a.rate / a.speed,
        if a.repeat > 1 {
            format!(", {} times", a.repeat)
        } else {
            String::new()
        },
        a.to,
        a.format
    );
    let mut clock = SpinClock::new(Duration::from_micros(300));
    let opts = SendOptions {
        speed: a.speed,
        repeat: a.repeat,
        duration: a.duration,
    };
    let r = send_scenario(
        &scenario,
        encoder.as_mut(),
        &socket,
        a.to,
        &mut clock,
        &opts,
        &stop,
    )?;
    println!(
        "sent {} packets in {:.2} s ({} refused by the socket); send jitter p99 {:.0} us, max {:.0} us",
        r.packets, r.elapsed, r.errors, r.jitter.p99, r.jitter.max
    );
    Ok(if stop.load(Ordering::SeqCst) {
        crate::output::INTERRUPTED
    } else {
        status::OK
    })
}

pub fn run_bench(a: BenchLiveArgs) -> Result<i32> {
    const WHO: &str = "bench-live";
    let stop = install_stop("ending the benchmark")?;
    if !(a.duration.is_finite() && a.duration > 0.0 && a.duration <= 3600.0) {
        bail!("--duration must be in (0, 3600] s");
    }
    if !(a.telemetry_rate.is_finite() && (10.0..=1000.0).contains(&a.telemetry_rate)) {
        bail!("--telemetry-rate must be in [10, 1000] Hz");
    }
    let built = controller(&a.common)?;
    let format = setup::output_format(a.output, None, &a.range, built.scale)?;
    let (dt, channels) = (built.dt, built.channels.describe());
    let longitudinal = built.channels == ChannelSet::Longitudinal;
    if a.serial_pty {
        check_capacity(&format, a.baud, 1.0 / dt).context("--baud")?;
    }
    let mut core = Core::with_controller(
        built.controller,
        decoder_for("generic")?,
        CoreSettings {
            safety: safety_of(&a.common),
            geometry: built.geometry.clone(),
            ..CoreSettings::default()
        },
    )?;
    let mut source = UdpSource::bind("127.0.0.1:0".parse()?)?;
    let listen = source.local_addr()?;
    // The platform: a listener counting what arrives (frames of the wrong length: `bad`).
    let done = Arc::new(AtomicBool::new(false));
    let mut platform = if a.serial_pty {
        Platform::pty(&format, a.baud, dt, done.clone())?
    } else {
        Platform::udp(done.clone())?
    };
    let drive = game_drive(longitudinal, a.telemetry_rate)?;
    let drive_name = drive.name().to_string();
    let sender = spawn_game(drive, a.duration, listen, done.clone());
    let c = &a.common;
    let opts = setup::run_options(
        LoopMode::FixedRate,
        Some(a.duration),
        false,
        c.status_interval,
        c.late_ms,
    )?;
    eprintln!(
        "bench-live: {} ({channels}) at {} Hz for {} s; stand-in game ({}) at {} Hz on {listen}, \
         platform on {}",
        core.controller_name(),
        1.0 / dt,
        a.duration,
        drive_name,
        a.telemetry_rate,
        platform.to
    );
    set_rt_priority(a.common.rt_priority);
    let mut clock = SpinClock::new(Duration::from_micros(a.common.spin_us));
    let mut sink = platform.sink(format)?;
    let rep = run(
        &mut core,
        &mut source,
        sink.as_mut(),
        &mut clock,
        None,
        &opts,
        &stop,
        &mut |e| match e {
            Event::Status(r) => eprintln!("{}", status_line(r)),
            Event::Notice(n) => eprintln!("{}", notice_line(WHO, &n)),
        },
    )?;
    done.store(true, Ordering::SeqCst);
    let sent = sender
        .join()
        .map_err(|_| anyhow::anyhow!("sender thread panicked"))??;
    let (got, nbad) = platform.finish();
    print_bench(&a, &core, &rep, (sent, got, nbad));
    Ok(bench_status(&rep, nbad))
}

/// The result of `mca bench-live` on stdout: the `--json` line, or the summary and what the
/// stand-in game sent and the platform received (`(sent, got, bad)`).
fn print_bench(a: &BenchLiveArgs, core: &Core, rep: &Report, (sent, got, bad): (u64, u64, u64)) {
    if a.json {
        let bench = Bench {
            telemetry_rate: a.telemetry_rate,
            output: a.output.as_str(),
            serial_baud: a.serial_pty.then_some(a.baud),
            spin_us: a.common.spin_us,
            rt_priority: a.common.rt_priority,
            sent,
            got,
            bad,
        };
        let name = core.controller_name();
        println!("{}", bench_json(name, core.controller(), rep, &bench));
    } else {
        summary(rep, true);
        println!(
            "stand-in game sent {sent} packets, the loop accepted {}; the platform listener \
             received {got} of {} outputs",
            rep.counters.accepted, rep.counters.steps
        );
    }
}

/// The exit status of `mca bench-live` (damaged frames and missed deadlines said on stderr).
fn bench_status(rep: &Report, damaged: u64) -> i32 {
    let mut code = status::worst(
        safety_counts(rep).report("bench-live", rep.counters.steps as usize),
        loop_problems(rep, "bench-live"),
    );
    if damaged > 0 {
        eprintln!("error: bench-live: {damaged} frames arrived damaged on the serial line");
        code = status::worst(code, status::ERROR);
    }
    if rep.missed > 0 {
        eprintln!("warning: bench-live: {} missed deadlines", rep.missed);
    }
    code
}
