//! The work of `mca live`, `mca send` and `mca bench-live` once their options are read and the
//! controller is built ([`crate::setup::ControllerSpec`]): the checks of their options, the
//! sockets, sinks and recorder they open, the loop or the sender they run, and what they print
//! at the end. What is said while they run (the start line, status lines, notices) goes through
//! a `say` callback, one line each; what they print at the end comes back as lines, with the
//! run's [`Report`] and the [`Finding`]s the caller weighs into its exit status.

use crate::bench_rig::{Platform, game_drive, spawn_game};
use crate::error::LiveError;
use crate::record::Recorder;
use crate::replay::{SendOptions, SendReport, send_scenario};
use crate::report::{
    Bench, BenchLine, Finding, LoopbackNote, Severity, loop_findings, notice_line, open_recorder,
    status_line, summary,
};
use crate::rt::{Event, LoopMode, Report, SenderFilter, SpinClock, run};
use crate::safety::SafetySettings;
use crate::serial::check_capacity;
use crate::setup::{Built, Destination, output_format, run_options};
use crate::sink::OutputKind;
use crate::source::{UdpSource, decoder_for, encoder_for};
use crate::telemetry::Encoder;
use crate::{ChannelSet, Core, CoreSettings, Sampling};
use mca_cueing::Recording;
use std::net::{SocketAddr, UdpSocket};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::sync::atomic::Ordering;
use std::time::Duration;

fn arguments(reason: &str) -> LiveError {
    LiveError::Arguments {
        reason: reason.into(),
    }
}

/// The options of the loop shared by `mca live` and `mca bench-live`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopSettings {
    /// Loss timeout, ramp and neutral return.
    pub safety: SafetySettings,
    /// Busy-wait before each deadline after sleeping (µs).
    pub spin_us: u64,
    /// A step starting more than this after its deadline counts as late (ms).
    pub late_ms: f64,
    /// Seconds between status lines (0: none).
    pub status_interval: f64,
    /// The real-time priority of the loop's thread (SCHED_FIFO), if asked for.
    pub rt_priority: Option<u8>,
}

impl LoopSettings {
    /// The clock of the loop: sleeps, then spins the last `spin_us`.
    fn clock(&self) -> SpinClock {
        SpinClock::new(Duration::from_micros(self.spin_us))
    }
}

/// What [`set_rt_priority`] did; its `Display` is the line for stderr.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RtPriority {
    /// The thread `tid` runs with SCHED_FIFO priority `prio`.
    Set {
        /// The thread's id.
        tid: String,
        /// The priority.
        prio: u8,
    },
    /// No `/proc/thread-self` (not Linux): nothing was changed.
    NoThreadSelf,
    /// `chrt` failed or is missing (no root or CAP_SYS_NICE, no util-linux).
    Failed {
        /// The thread's id.
        tid: String,
        /// The priority asked for.
        prio: u8,
    },
}

impl std::fmt::Display for RtPriority {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RtPriority::Set { tid, prio } => {
                write!(
                    f,
                    "live: loop thread {tid} runs with SCHED_FIFO priority {prio}"
                )
            }
            RtPriority::NoThreadSelf => write!(
                f,
                "warning: --rt-priority: no /proc/thread-self (Linux only); running without it"
            ),
            RtPriority::Failed { tid, prio } => write!(
                f,
                "warning: --rt-priority: `chrt -f -p {prio} {tid}` failed (needs root or \
                 CAP_SYS_NICE, and util-linux's chrt); running without it"
            ),
        }
    }
}

/// Give the calling thread the real-time priority `prio` (SCHED_FIFO) with `chrt -f -p`, which
/// applies to a thread id on Linux. Done before the loop.
pub fn set_rt_priority(prio: u8) -> RtPriority {
    let tid = std::fs::read_link("/proc/thread-self")
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()));
    let Some(tid) = tid else {
        return RtPriority::NoThreadSelf;
    };
    let ok = std::process::Command::new("chrt")
        .args(["-f", "-p", &prio.to_string(), &tid])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        RtPriority::Set { tid, prio }
    } else {
        RtPriority::Failed { tid, prio }
    }
}

/// [`set_rt_priority`] if `prio` is given, said through `say`.
fn rt_priority(prio: Option<u8>, say: &mut dyn FnMut(String)) {
    if let Some(p) = prio {
        say(set_rt_priority(p).to_string());
    }
}

/// The options of `mca live` other than its controller's.
#[derive(Clone, Copy, Debug)]
pub struct LiveSpec<'a> {
    /// UDP address the telemetry is received on (`--listen`).
    pub listen: SocketAddr,
    /// The sender the telemetry is taken from (`--from`; `None`: the first one).
    pub from: Option<SenderFilter>,
    /// The telemetry format (`--input`).
    pub input: &'a str,
    /// The platform controller (`--to`).
    pub to: &'a Destination,
    /// What is sent (`--output`).
    pub output: OutputKind,
    /// `--template` of `--output text`.
    pub template: Option<&'a str>,
    /// `--range LO:HI` of the text values.
    pub range: &'a str,
    /// Fixed rate or lock-step (`--mode`).
    pub mode: LoopMode,
    /// How a fixed-rate step's sample is formed (`--sampling`).
    pub sampling: Sampling,
    /// The recording of the vehicle samples (`--record`).
    pub record: Option<&'a Path>,
    /// Replace an existing recording (`--force`).
    pub force: bool,
    /// End after this long (s).
    pub duration: Option<f64>,
    /// End after the first telemetry session.
    pub once: bool,
    /// The loop's options.
    pub settings: LoopSettings,
}

impl LiveSpec<'_> {
    /// The line `mca live` says at the start: where it listens and sends, the controller
    /// `name` on `channels` at `1 / dt`, the mode and the safety's times.
    fn start_line(&self, listen: SocketAddr, name: &str, channels: ChannelSet, dt: f64) -> String {
        format!(
            "live: listening on {listen} ({}), sending {} to {}; {name} ({}) at {} Hz ({}); \
             loss timeout {} s, ramp {} s; Ctrl-C returns to neutral and exits",
            self.input,
            self.output.as_str(),
            self.to,
            channels.describe(),
            1.0 / dt,
            match self.mode {
                LoopMode::FixedRate => "fixed rate",
                LoopMode::LockStep => "lock-step",
            },
            self.settings.safety.timeout,
            self.settings.safety.ramp
        )
    }
}

/// A run of `mca live` or `mca bench-live` that ended.
#[derive(Debug)]
pub struct Ended {
    /// The loop's report.
    pub report: Report,
    /// What the command prints on stdout, one line each.
    pub stdout: Vec<String>,
    /// What the run survived ([`loop_findings`]; for `mca live` also input packets of another
    /// format that stopped it), in order, to say on stderr and weigh into the exit status.
    pub findings: Vec<Finding>,
}

/// `mca live`: receive on `spec.listen`, run `built` in real time, send to `spec.to` until the
/// run ends or `stop` is set; the start line, status lines and notices through `say`.
///
/// # Errors
/// An option the loop refuses (`--input`, `--template`, `--range`, `--sampling interpolate`
/// with lock-step, `--duration`, …), a socket, port or recording that does not open, the loop's.
pub fn live(
    spec: &LiveSpec<'_>,
    built: Built,
    stop: &AtomicBool,
    say: &mut dyn FnMut(String),
) -> Result<Ended, LiveError> {
    const WHO: &str = "live";
    let decoder = decoder_for(spec.input)?;
    let format = output_format(spec.output, spec.template, spec.range, built.scale)?;
    let settings = CoreSettings {
        safety: spec.settings.safety,
        sampling: spec.sampling,
        geometry: built.geometry.clone(),
    };
    if spec.mode == LoopMode::LockStep && spec.sampling == Sampling::Interpolate {
        return Err(arguments(
            "--sampling interpolate needs --mode fixed-rate (lock-step steps on each packet)",
        ));
    }
    let s = &spec.settings;
    let opts = run_options(
        spec.mode,
        spec.duration,
        spec.once,
        s.status_interval,
        s.late_ms,
    )?;
    let (dt, channels) = (built.dt, built.channels);
    let mut core = Core::with_controller(built.controller, decoder, settings)?;
    if let Some(f) = spec.from {
        core.set_sender(f);
    }
    let mut source = UdpSource::bind(spec.listen)?;
    let listen = source.local_addr()?;
    let mut sink = spec.to.open(format, dt)?;
    let name = core.controller_name();
    let mut recorder: Option<Recorder> = match spec.record {
        Some(p) => Some(open_recorder(
            p, spec.force, spec.input, listen, name, channels, dt,
        )?),
        None => None,
    };
    say(spec.start_line(listen, name, channels, dt));
    rt_priority(s.rt_priority, say);
    let mut clock = s.clock();
    let mut loopback = LoopbackNote::new(listen);
    let report = run(
        &mut core,
        &mut source,
        sink.as_mut(),
        &mut clock,
        recorder.as_mut(),
        &opts,
        stop,
        &mut |e| match e {
            Event::Status(r) => {
                say(status_line(r));
                if let Some(note) = loopback.check(r) {
                    say(note);
                }
            }
            Event::Notice(n) => say(notice_line(WHO, &n)),
        },
    )?;
    let mut stdout = summary(&report, spec.mode == LoopMode::FixedRate).to_vec();
    if let Some(r) = &recorder {
        stdout.push(format!(
            "recorded {} rows to {}",
            r.rows(),
            r.path().display()
        ));
    }
    let mut findings = loop_findings(&report, WHO);
    if let Some(fix) = core.stopped_misconfigured() {
        findings.push(Finding {
            severity: Severity::Error,
            text: format!(
                "error: live: stopped: the packets do not match --input {}: {fix}",
                spec.input
            ),
        });
    }
    Ok(Ended {
        report,
        stdout,
        findings,
    })
}

/// The options of `mca send`.
#[derive(Clone, Copy, Debug)]
pub struct SendSpec<'a> {
    /// Where to send (`--to`).
    pub to: SocketAddr,
    /// The telemetry format (`--format`).
    pub format: &'a str,
    /// Send the specific force instead of the acceleration (`--specific-force`, generic only).
    pub specific_force: bool,
    /// Packets per second (`--rate`, 10–10000 Hz).
    pub rate: f64,
    /// Time scale (`--speed`).
    pub speed: f64,
    /// Plays of the recording (`--repeat`, ≥ 1).
    pub repeat: u32,
    /// Stop after this long (s).
    pub duration: Option<f64>,
}

impl SendSpec<'_> {
    /// Check the options (rate, repeat, format, `--specific-force`) and make the encoder.
    ///
    /// # Errors
    /// The first option refused, named.
    pub fn encoder(&self) -> Result<Box<dyn Encoder>, LiveError> {
        if !(self.rate.is_finite() && self.rate >= 10.0 && self.rate <= 10_000.0) {
            return Err(arguments(&format!(
                "--rate must be in [10, 10000] Hz, got {}",
                mca_cueing::error::num(self.rate)
            )));
        }
        if self.repeat == 0 {
            return Err(arguments("--repeat must be ≥ 1"));
        }
        let encoder = encoder_for(self.format, self.specific_force)?;
        if self.specific_force && self.format != "generic" {
            return Err(arguments(
                "--specific-force is only used with --format generic",
            ));
        }
        Ok(encoder)
    }

    /// Send `scenario` (read at `1 / rate`) with `encoder` from a new UDP socket, the start line
    /// through `say`, until it ends or `stop` is set.
    ///
    /// # Errors
    /// A socket that does not open; the sender's.
    pub fn send(
        &self,
        encoder: &mut dyn Encoder,
        scenario: &Recording,
        stop: &AtomicBool,
        say: &mut dyn FnMut(String),
    ) -> Result<SendReport, LiveError> {
        let any = if self.to.is_ipv4() {
            "0.0.0.0:0"
        } else {
            "[::]:0"
        };
        let socket = UdpSocket::bind(any).map_err(|source| LiveError::Io {
            context: "cannot open a UDP socket".into(),
            source,
        })?;
        say(format!(
            "send: {} ({} samples at {} Hz, {:.1} s{}) to {} as {}",
            scenario.name(),
            scenario.len(),
            self.rate,
            scenario.len() as f64 / self.rate / self.speed,
            if self.repeat > 1 {
                format!(", {} times", self.repeat)
            } else {
                String::new()
            },
            self.to,
            self.format
        ));
        let mut clock = SpinClock::new(Duration::from_micros(300));
        let opts = SendOptions {
            speed: self.speed,
            repeat: self.repeat,
            duration: self.duration,
        };
        send_scenario(scenario, encoder, &socket, self.to, &mut clock, &opts, stop)
    }
}

/// The options of `mca bench-live` other than its controller's.
#[derive(Clone, Copy, Debug)]
pub struct BenchSpec<'a> {
    /// Length of the run (s; (0, 3600]).
    pub duration: f64,
    /// Rate of the stand-in game (Hz; 10–1000).
    pub telemetry_rate: f64,
    /// What is sent to the stand-in platform.
    pub output: OutputKind,
    /// `--range LO:HI` of the text and COBS values.
    pub range: &'a str,
    /// Send through a pseudo-terminal pair instead of UDP.
    pub serial_pty: bool,
    /// The baud rate declared for the pseudo-terminal.
    pub baud: u32,
    /// Print the result as one JSON object.
    pub json: bool,
    /// The loop's options.
    pub settings: LoopSettings,
}

/// A run of `mca bench-live` that ended: the run, and the frames the platform received
/// damaged (of the wrong length).
#[derive(Debug)]
pub struct BenchEnded {
    /// The run ([`Ended::findings`]: what the loop survived).
    pub ended: Ended,
    /// Frames that arrived damaged on the serial line.
    pub damaged: u64,
}

impl BenchSpec<'_> {
    /// Check `--duration` and `--telemetry-rate` (before the controller is built).
    ///
    /// # Errors
    /// The option out of its range.
    pub fn check(&self) -> Result<(), LiveError> {
        if !(self.duration.is_finite() && self.duration > 0.0 && self.duration <= 3600.0) {
            return Err(arguments("--duration must be in (0, 3600] s"));
        }
        if !(self.telemetry_rate.is_finite() && (10.0..=1000.0).contains(&self.telemetry_rate)) {
            return Err(arguments("--telemetry-rate must be in [10, 1000] Hz"));
        }
        Ok(())
    }

    /// Run `built` on localhost for `duration` between a stand-in game and a stand-in
    /// platform ([`crate::bench_rig`]); the start line, status lines and notices through `say`.
    ///
    /// # Errors
    /// An option refused (`--range`, `--baud` against the rate), a socket or pseudo-terminal
    /// that does not open, the loop's, the game's.
    pub fn run(
        &self,
        built: Built,
        stop: &AtomicBool,
        say: &mut dyn FnMut(String),
    ) -> Result<BenchEnded, LiveError> {
        const WHO: &str = "bench-live";
        let format = output_format(self.output, None, self.range, built.scale)?;
        let (dt, channels) = (built.dt, built.channels);
        if self.serial_pty {
            check_capacity(&format, self.baud, 1.0 / dt).map_err(|e| LiveError::Option {
                option: "--baud",
                source: Box::new(e),
            })?;
        }
        let settings = CoreSettings {
            safety: self.settings.safety,
            geometry: built.geometry.clone(),
            ..CoreSettings::default()
        };
        let mut core = Core::with_controller(built.controller, decoder_for("generic")?, settings)?;
        let mut source = UdpSource::bind(SocketAddr::from(([127, 0, 0, 1], 0)))?;
        let listen = source.local_addr()?;
        // The platform: a listener counting what arrives (frames of the wrong length: `bad`).
        let done = Arc::new(AtomicBool::new(false));
        let mut platform = if self.serial_pty {
            Platform::pty(&format, self.baud, dt, done.clone())?
        } else {
            Platform::udp(done.clone())?
        };
        let drive = game_drive(channels == ChannelSet::Longitudinal, self.telemetry_rate)?;
        let drive_name = drive.name().to_string();
        let sender = spawn_game(drive, self.duration, listen, done.clone());
        let s = &self.settings;
        let mode = LoopMode::FixedRate;
        let opts = run_options(
            mode,
            Some(self.duration),
            false,
            s.status_interval,
            s.late_ms,
        )?;
        say(format!(
            "bench-live: {} ({}) at {} Hz for {} s; stand-in game ({drive_name}) at {} Hz on \
             {listen}, platform on {}",
            core.controller_name(),
            channels.describe(),
            1.0 / dt,
            self.duration,
            self.telemetry_rate,
            platform.to
        ));
        rt_priority(s.rt_priority, say);
        let mut clock = s.clock();
        let mut sink = platform.sink(format)?;
        let report = run(
            &mut core,
            &mut source,
            sink.as_mut(),
            &mut clock,
            None,
            &opts,
            stop,
            &mut |e| match e {
                Event::Status(r) => say(status_line(r)),
                Event::Notice(n) => say(notice_line(WHO, &n)),
            },
        )?;
        done.store(true, Ordering::SeqCst);
        let sent = sender
            .join()
            .map_err(|_| LiveError::ThreadPanicked { what: "sender" })??;
        let (got, bad) = platform.finish();
        let stdout = self.result(&core, &report, (sent, got, bad))?;
        let findings = loop_findings(&report, WHO);
        Ok(BenchEnded {
            ended: Ended {
                report,
                stdout,
                findings,
            },
            damaged: bad,
        })
    }

    /// The result on stdout: the `--json` line, or the summary and what the stand-in game sent
    /// and the platform received (`(sent, got, bad)`).
    fn result(
        &self,
        core: &Core,
        rep: &Report,
        (sent, got, bad): (u64, u64, u64),
    ) -> Result<Vec<String>, LiveError> {
        if self.json {
            let bench = Bench {
                telemetry_rate: self.telemetry_rate,
                output: self.output.as_str(),
                serial_baud: self.serial_pty.then_some(self.baud),
                spin_us: self.settings.spin_us,
                rt_priority: self.settings.rt_priority,
                sent,
                got,
                bad,
            };
            let name = core.controller_name();
            let line = BenchLine::new(name, core.controller(), rep, &bench).to_json();
            Ok(vec![line.map_err(|source| LiveError::Json {
                what: "the --json line",
                source,
            })?])
        } else {
            let mut lines = summary(rep, true).to_vec();
            lines.push(format!(
                "stand-in game sent {sent} packets, the loop accepted {}; the platform listener \
                 received {got} of {} outputs",
                rep.counters.accepted, rep.counters.steps
            ));
            Ok(lines)
        }
    }
}

impl SendReport {
    /// The line `mca send` prints at the end: packets, wall time, refused sends, jitter.
    pub fn line(&self) -> String {
        format!(
            "sent {} packets in {:.2} s ({} refused by the socket); send jitter p99 {:.0} us, \
             max {:.0} us",
            self.packets, self.elapsed, self.errors, self.jitter.p99, self.jitter.max
        )
    }
}
