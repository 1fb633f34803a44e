//! What the loop tells its operator: the status line, the notices as lines, the end-of-run
//! summary, the problems a run survived ([`loop_findings`]), the loopback note, the
//! recording's comment and the `--json` line of the bench (`mca live`, `mca bench-live`).
//!
//! The texts are built here and printed by the caller; the exit statuses a [`Finding`] implies
//! are the caller's (its [`Severity`] says how much it weighs).

use crate::error::LiveError;
use crate::record::Recorder;
use crate::rt::{Counters, MISCONFIGURED_STOP, Notice, Report};
use crate::safety::Mode;
use crate::stats::Percentiles;
use crate::{ChannelSet, Controller};
use mca_cueing::Channel;
use serde::Serialize;
use std::net::SocketAddr;
use std::path::Path;
use std::time::Duration;

/// Seconds without a datagram on a loopback address after which [`LoopbackNote`] speaks.
pub const QUIET_LOOPBACK: f64 = 10.0;

/// A duration as `mm:ss`, or `h:mm:ss` from an hour on: the one clock of every command's lines.
pub use mca_output::progress::clock;

/// A notice of the loop as a line for stderr (`who`: `live`, `bench-live`).
pub fn notice_line(who: &str, n: &Notice) -> String {
    match *n {
        Notice::Unsupported {
            format,
            version,
            supported,
        } => format!(
            "warning: {who}: {format} packets of version {version} are dropped (counted as \
             \"unsupported version\"): --input {format} reads {supported}; set the game's UDP \
             format to one of them"
        ),
        Notice::OtherSender { from, locked } => match locked {
            Some(l) => format!(
                "warning: {who}: packets from {from} are dropped (counted as \"other sender\"): \
                 the telemetry comes from {l}, the first sender; two senders on one port would \
                 be mixed sample by sample. Stop the other sender, or choose with --from ADDR"
            ),
            None => format!(
                "warning: {who}: packets from {from} are dropped (counted as \"other sender\"): \
                 --from admits another sender"
            ),
        },
        Notice::Misconfigured { format, fix } => {
            format!("error: {who}: the packets do not match --input {format}: {fix}")
        }
        Notice::StoppingMisconfigured => format!(
            "error: {who}: {MISCONFIGURED_STOP} misconfigured packets in a row: returning to \
             neutral and exiting"
        ),
        Notice::SendFailed { to, kind } => {
            let to = to.map_or("the platform".to_string(), |t| t.to_string());
            if kind == std::io::ErrorKind::ConnectionRefused {
                format!(
                    "warning: {who}: sending to {to} is refused (ICMP port unreachable): nothing \
                     listens on that address; check --to and that the platform controller runs \
                     (the failed sends are counted)"
                )
            } else {
                format!(
                    "warning: {who}: cannot send to {to}: {kind} (the failed sends are counted)"
                )
            }
        }
    }
}

/// `N dropped: truncated a, …` with the reasons that happened, or `0 dropped`.
pub fn dropped_text(c: &Counters) -> String {
    let n = c.dropped();
    if n == 0 {
        return "0 dropped".into();
    }
    let reasons: Vec<String> = c
        .drop_reasons()
        .iter()
        .filter(|(_, k)| *k > 0)
        .map(|(name, k)| format!("{name} {k}"))
        .collect();
    format!("{n} dropped: {}", reasons.join(", "))
}

/// One status line: time, mode, steps, packets, timing (jitter of a fixed-rate run, else the
/// work per step) and the pose.
pub fn status_line(r: &Report) -> String {
    let c = &r.counters;
    let timing = if r.jitter.n > 0 {
        format!(
            "late {}, missed {}; jitter p99 {:.0} us, max {:.0} us",
            r.late, r.missed, r.jitter.p99, r.jitter.max
        )
    } else {
        format!("work p99 {:.0} us", r.work.p99)
    };
    format!(
        "[{}] live: {}, {} steps; packets {} ({} accepted, {}, ~{} missing), losses {}; \
         {timing}; pose x {:+.4} y {:+.4} z {:+.4} m, roll {:+.4} pitch {:+.4} yaw {:+.4} rad",
        clock(Duration::from_secs_f64(r.elapsed.max(0.0))),
        r.mode.as_str(),
        c.steps,
        c.packets,
        c.accepted,
        dropped_text(c),
        c.missing,
        c.losses,
        r.pose[0],
        r.pose[1],
        r.pose[2],
        r.pose[3],
        r.pose[4],
        r.pose[5],
    )
}

/// The end-of-run summary: three lines (steps by mode; packets; timing, the jitter's
/// percentiles only if `fixed_rate`).
pub fn summary(r: &Report, fixed_rate: bool) -> [String; 3] {
    let c = &r.counters;
    let m = |mode: Mode| c.mode_steps[mode as usize];
    let steps = format!(
        "{} steps in {:.1} s (idle {}, ramp {}, active {}, returning {}, stopping {})",
        c.steps,
        r.elapsed,
        m(Mode::Idle),
        m(Mode::Ramp),
        m(Mode::Active),
        m(Mode::Returning),
        m(Mode::Stopping)
    );
    let packets = format!(
        "packets {}: accepted {}, ignored {}, dropped {} (truncated {}, malformed {}, \
         non-finite {}, unsupported version {}, misconfigured {}, out of order {}, other sender \
         {}), missing ~{}; telemetry losses {}, returns to neutral {}; send errors {} (refused \
         {})",
        c.packets,
        c.accepted,
        c.ignored,
        c.dropped(),
        c.truncated,
        c.malformed,
        c.non_finite,
        c.unsupported,
        c.misconfigured,
        c.out_of_order,
        c.other_sender,
        c.missing,
        c.losses,
        c.returns,
        c.send_errors,
        c.send_refused
    );
    let (j, w) = (&r.jitter, &r.work);
    let timing = if fixed_rate {
        format!(
            "timing: jitter p50 {:.0} us, p90 {:.0} us, p99 {:.0} us, p99.9 {:.0} us, max {:.0} \
             us; late steps {}, missed deadlines {}; work per step p50 {:.0} us, p99 {:.0} us, \
             max {:.0} us",
            j.p50, j.p90, j.p99, j.p999, j.max, r.late, r.missed, w.p50, w.p99, w.max
        )
    } else {
        format!(
            "timing (lock-step): work per step p50 {:.0} us, p99 {:.0} us, max {:.0} us",
            w.p50, w.p99, w.max
        )
    };
    [steps, packets, timing]
}

/// How much a [`Finding`] weighs on the run's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// Said, the run is still clean.
    Warning,
    /// Controller steps failed: the platform went home (a fallback).
    Fallback,
    /// Something the run was asked for did not happen (a recording that stopped).
    Error,
}

/// A problem a run survived: a line for stderr and its weight.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Finding {
    /// How much it weighs.
    pub severity: Severity,
    /// The line (`warning: WHO: …`); a caller that maps the severity to an exit status appends
    /// it.
    pub text: String,
}

/// What the loop survived, in a fixed order: failed controller steps, a recording that stopped,
/// receive errors, send errors, another sender's packets, packets of an unsupported version.
pub fn loop_findings(r: &Report, who: &str) -> Vec<Finding> {
    let c = &r.counters;
    let mut out = Vec::new();
    let mut say = |severity, text| out.push(Finding { severity, text });
    if c.controller_errors > 0 {
        say(
            Severity::Fallback,
            format!(
                "warning: {who}: {} controller steps failed and started the neutral return",
                c.controller_errors
            ),
        );
    }
    if c.record_errors > 0 {
        say(
            Severity::Error,
            format!("warning: {who}: the recording could not be written and stopped"),
        );
    }
    if c.recv_errors > 0 {
        say(
            Severity::Warning,
            format!("warning: {who}: {} socket receive errors", c.recv_errors),
        );
    }
    if c.send_errors > 0 {
        say(
            Severity::Warning,
            format!(
                "warning: {who}: {} of {} outputs could not be sent ({} refused: nothing \
                 listened on the platform's address)",
                c.send_errors, c.steps, c.send_refused
            ),
        );
    }
    if c.other_sender > 0 {
        say(
            Severity::Warning,
            format!(
                "warning: {who}: {} packets from another sender were dropped",
                c.other_sender
            ),
        );
    }
    if c.unsupported > 0 {
        say(
            Severity::Warning,
            format!(
                "warning: {who}: {} packets of an unsupported version were dropped",
                c.unsupported
            ),
        );
    }
    out
}

/// The note, said once, that a loopback `listen` address cannot be reached from another
/// machine: after [`QUIET_LOOPBACK`] seconds without a datagram.
#[derive(Clone, Copy, Debug)]
pub struct LoopbackNote {
    listen: SocketAddr,
    told: bool,
}

impl LoopbackNote {
    /// For a loop listening on `listen`.
    pub fn new(listen: SocketAddr) -> Self {
        Self {
            listen,
            told: false,
        }
    }

    /// The note, the first time `r` shows a quiet loopback address; `None` otherwise.
    pub fn check(&mut self, r: &Report) -> Option<String> {
        let quiet = r.counters.packets == 0 && r.elapsed >= QUIET_LOOPBACK;
        if !quiet || !self.listen.ip().is_loopback() || self.told {
            return None;
        }
        self.told = true;
        Some(format!(
            "note: live: no telemetry in {:.0} s on {}: a loopback address \
             is reachable from this machine only; for a game on another machine or \
             a console use --listen 0.0.0.0:{} and send to this machine's LAN address",
            r.elapsed,
            self.listen,
            self.listen.port()
        ))
    }
}

/// The `--record` file of `mca live`: the longitudinal format's four columns for a
/// longitudinal controller, else the nine; its comment names the `input` format on `listen`,
/// the `controller` and the rate.
pub fn open_recorder(
    path: &Path,
    force: bool,
    input: &str,
    listen: SocketAddr,
    controller: &str,
    channels: ChannelSet,
    dt: f64,
) -> Result<Recorder, LiveError> {
    let comment = format!(
        "mca live recording: input {input} on {listen}, {controller} ({}) at dt = {dt} s",
        channels.describe()
    );
    match channels {
        ChannelSet::Longitudinal => Recorder::create_longitudinal(path, dt, force, &comment),
        ChannelSet::Six => Recorder::create(path, dt, force, &comment),
    }
}

/// How `mca bench-live` ran and what its stand-in game and platform counted.
#[derive(Clone, Copy, Debug)]
pub struct Bench<'a> {
    /// The stand-in game's rate (Hz).
    pub telemetry_rate: f64,
    /// The output's kind (`OutputKind::as_str`).
    pub output: &'a str,
    /// The baud rate of the serial pseudo-terminal, `None` on UDP.
    pub serial_baud: Option<u32>,
    /// The spin before each deadline (µs).
    pub spin_us: u64,
    /// The real-time priority asked for.
    pub rt_priority: Option<u8>,
    /// Packets the game sent.
    pub sent: u64,
    /// Outputs the platform received.
    pub got: u64,
    /// Frames of the wrong length the platform received.
    pub bad: u64,
}

/// Percentiles of a timing in the `--json` line of `mca bench-live` (µs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JsonPercentiles {
    /// Median.
    pub p50_us: f64,
    /// 90th percentile.
    pub p90_us: f64,
    /// 99th percentile.
    pub p99_us: f64,
    /// 99.9th percentile.
    pub p999_us: f64,
    /// Largest.
    pub max_us: f64,
    /// Mean.
    pub mean_us: f64,
    /// Samples.
    pub n: u64,
}

impl From<&Percentiles> for JsonPercentiles {
    fn from(x: &Percentiles) -> Self {
        Self {
            p50_us: x.p50,
            p90_us: x.p90,
            p99_us: x.p99,
            p999_us: x.p999,
            max_us: x.max,
            mean_us: x.mean,
            n: x.n,
        }
    }
}

/// The `--json` line of `mca bench-live` ([`BenchLine::new`]); written with its keys sorted.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchLine {
    /// The controller's name.
    pub controller: String,
    /// Its sample time (s).
    pub dt: f64,
    /// Its active channels.
    pub channels: Vec<&'static str>,
    /// Wall time of the run (s).
    pub duration_s: f64,
    /// Steps run.
    pub steps: u64,
    /// Steps that started after their deadline had passed.
    pub missed_deadlines: u64,
    /// Steps late by more than the tolerance.
    pub late_steps: u64,
    /// Lateness of each step's start.
    pub jitter: JsonPercentiles,
    /// Work of each step.
    pub work: JsonPercentiles,
    /// The stand-in game's rate (Hz).
    pub telemetry_rate: f64,
    /// Packets the game sent.
    pub packets_sent: u64,
    /// Packets the loop accepted.
    pub packets_accepted: u64,
    /// Outputs the platform received.
    pub outputs_received: u64,
    /// Frames of the wrong length the platform received.
    pub outputs_bad: u64,
    /// The output's kind.
    pub output: String,
    /// `serial-pty` or `udp`.
    pub to: &'static str,
    /// The baud rate of the serial pseudo-terminal, `None` on UDP.
    pub baud: Option<u32>,
    /// Packets dropped, all reasons.
    pub packets_dropped: u64,
    /// Packets dropped per reason (spaces in a reason's name as `_`).
    pub dropped: std::collections::BTreeMap<String, u64>,
    /// Outputs the socket failed to send.
    pub send_errors: u64,
    /// Outputs the socket refused.
    pub send_refused: u64,
    /// Telemetry losses (gaps).
    pub losses: u64,
    /// The spin before each deadline (µs).
    pub spin_us: u64,
    /// The real-time priority asked for.
    pub rt_priority: Option<u8>,
}

impl BenchLine {
    /// The `--json` line of `mca bench-live`: the controller (its `name`, `dt` and active
    /// channels), the run's report `rep` and the bench `b`.
    pub fn new(name: &str, ctrl: &Controller, rep: &Report, b: &Bench) -> Self {
        let c = &rep.counters;
        BenchLine {
            controller: name.to_string(),
            dt: ctrl.dt(),
            channels: Channel::ALL
                .iter()
                .zip(ctrl.active())
                .filter(|(_, a)| *a)
                .map(|(c, _)| c.name())
                .collect(),
            duration_s: rep.elapsed,
            steps: c.steps,
            missed_deadlines: rep.missed,
            late_steps: rep.late,
            jitter: (&rep.jitter).into(),
            work: (&rep.work).into(),
            telemetry_rate: b.telemetry_rate,
            packets_sent: b.sent,
            packets_accepted: c.accepted,
            outputs_received: b.got,
            outputs_bad: b.bad,
            output: b.output.to_string(),
            to: if b.serial_baud.is_some() {
                "serial-pty"
            } else {
                "udp"
            },
            baud: b.serial_baud,
            packets_dropped: c.dropped(),
            dropped: c
                .drop_reasons()
                .iter()
                .map(|(k, n)| (k.replace(' ', "_"), *n))
                .collect(),
            send_errors: c.send_errors,
            send_refused: c.send_refused,
            losses: c.losses,
            spin_us: b.spin_us,
            rt_priority: b.rt_priority,
        }
    }

    /// The line: JSON on one line, keys sorted at every level.
    ///
    /// # Errors
    /// A value serde cannot write (none of the fields is such a value).
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        Ok(serde_json::to_value(self)?.to_string())
    }
}

#[cfg(test)]
#[path = "report_tests.rs"]
mod tests;
