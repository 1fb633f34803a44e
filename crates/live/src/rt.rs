//! The live loop: a [`Core`] that is fed datagrams and stepped (deterministic, no clock, no
//! socket: what the tests drive), and [`run`], which drives a core in real time between a
//! [`Source`] and a [`Sink`] with a [`Clock`].
//!
//! # Fixed rate ([`LoopMode::FixedRate`], the default)
//!
//! The controller steps on the grid `t_k = t_0 + k·dt` (`dt` of the controller configuration,
//! 100 Hz by default), independently of the telemetry rate. Each step
//!
//! 1. waits for its deadline `t_k`: a sleep until [`SpinClock::spin`] before it, then a busy
//!    wait (the sleep alone overshoots by 50–100 µs and more under load);
//! 2. records its **jitter** (wake-up time − deadline) and counts it **late** when that exceeds
//!    [`RunOptions::late_after`] (default 1 ms);
//! 3. drains every datagram waiting on the source into [`Core::receive_from`] (decoded,
//!    validated, counted; the newest accepted sample is held). A dropped datagram is counted by
//!    its reason ([`Counters::drop_reasons`]); one from another sender than the locked-in one
//!    ([`SenderFilter`]) is dropped before it is decoded; [`MISCONFIGURED_STOP`] misconfigured
//!    ones in a row stop the run; what happens once is reported as a [`Notice`];
//! 4. steps the core ([`Core::step`]) on the held sample — or, with [`Sampling::Interpolate`],
//!    on the linear interpolation between the two newest samples one packet interval behind,
//!    which smooths a 20–60 Hz game at the cost of that interval of latency;
//! 5. sends the output and writes the recording row; a step whose output leaves after the next
//!    deadline `t_k + dt` is a **missed deadline**. A late loop does not skip steps (the
//!    controller's model assumes one step per `dt`): it catches up back to back.
//!
//! # Lock-step ([`LoopMode::LockStep`])
//!
//! Each accepted sample drives exactly one controller step, at once; nothing is held or
//! interpolated. With a sender at the controller's rate and no loss this is exactly the
//! offline closed loop over the same samples (`mca simulate --channels all`,
//! [`mca_cueing::sixdof::simulate`]; for a longitudinal controller `mca simulate`,
//! [`mca_cueing::ClosedLoop`]): the tests check it bit for bit in memory and to 1e-9 through
//! real sockets. A telemetry loss still returns the
//! platform to neutral — on the clock, at `dt` — and the loop waits for packets again.
//!
//! No allocation happens inside the loop once it runs (checked by a test with a counting
//! allocator): buffers, the histograms and the recorder's buffer are allocated before.

pub use crate::clock::{Clock, SimClock, SpinClock};
use crate::controller::Controller;
use crate::error::LiveError;
use crate::record::Recorder;
use crate::safety::{Mode, NeutralReturn, SafetySettings, at_neutral, ramp_gain};
use crate::sink::{PlatformOutput, Sink};
use crate::source::{MAX_DATAGRAM, Source};
use crate::stats::{Histogram, Percentiles};
use crate::telemetry::{Decoder, Telemetry};
use mca_cueing::envelope::EnvelopeState;
use mca_cueing::{
    Channel, CueingAlgorithm, Envelope, Limits, MotionCommand, MotionSample, PlatformCommand,
    ValidatedConfig,
};
use mca_hexapod::Geometry;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// How the fixed-rate loop forms the sample of a step.
///
/// With feature `clap` it is a `clap::ValueEnum` (`mca live --sampling`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Sampling {
    /// The newest accepted sample (zero-order hold).
    #[default]
    #[cfg_attr(feature = "clap", value(help = "Use the newest sample"))]
    Hold,
    /// Linear interpolation between the two newest samples, one packet interval behind.
    #[cfg_attr(
        feature = "clap",
        value(help = "Interpolate between the two newest samples, one packet interval behind")
    )]
    Interpolate,
}

/// Fixed rate or lock-step (see the module docs).
///
/// With feature `clap` it is a `clap::ValueEnum` (`mca live --mode`: `fixed-rate`, `lockstep`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum LoopMode {
    /// Steps on the clock at `dt`.
    #[default]
    #[cfg_attr(
        feature = "clap",
        value(
            help = "Step on the clock at the controller's rate, holding or interpolating the telemetry"
        )
    )]
    FixedRate,
    /// One step per accepted sample.
    #[cfg_attr(
        feature = "clap",
        value(
            name = "lockstep",
            help = "One controller step per accepted packet (replays: equals `mca simulate`)"
        )
    )]
    LockStep,
}

/// Settings of a [`Core`].
#[derive(Clone, Debug)]
pub struct CoreSettings {
    /// Start-up ramp, loss timeout, neutral return.
    pub safety: SafetySettings,
    /// Hold or interpolate.
    pub sampling: Sampling,
    /// The hexapod whose leg lengths are sent and checked.
    pub geometry: Geometry,
}

impl Default for CoreSettings {
    fn default() -> Self {
        Self {
            safety: SafetySettings::default(),
            sampling: Sampling::Hold,
            geometry: Geometry::midsize(),
        }
    }
}

/// What the loop counted: packets, modes, and what the safety layers had to do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Datagrams received.
    pub packets: u64,
    /// Samples accepted.
    pub accepted: u64,
    /// Well-formed packets that carry no motion (a game's other packet kinds).
    pub ignored: u64,
    /// Truncated packets (dropped).
    pub truncated: u64,
    /// Malformed packets: wrong magic, unknown kind or flags, wrong length (dropped).
    pub malformed: u64,
    /// Packets of a version of the format the decoder does not speak, e.g. an F1 packet format
    /// before 2023 (dropped).
    pub unsupported: u64,
    /// Packets with a NaN or infinite field (dropped).
    pub non_finite: u64,
    /// Packets that say the input is misconfigured ([`LiveError::Misconfigured`]: another
    /// X-Plane version, other OutSim options; dropped). A few in a row stop the run.
    pub misconfigured: u64,
    /// Packets from another sender than the one the loop takes telemetry from (the first
    /// sender whose packet was accepted, or `--from`; dropped).
    pub other_sender: u64,
    /// Packets whose time stamp is not after the newest accepted one: reordered or duplicated
    /// (dropped). Three in a row are taken as a restarted source and accepted.
    pub out_of_order: u64,
    /// Samples missing from the stream, estimated from the time stamps (gaps larger than 1.5
    /// times the smallest interval seen), less the ones that arrived late.
    pub missing: u64,
    /// Telemetry losses (timeouts while cueing).
    pub losses: u64,
    /// Returns to neutral completed.
    pub returns: u64,
    /// Controller steps.
    pub steps: u64,
    /// Steps per [`Mode`] (indexed by `mode as usize`).
    pub mode_steps: [u64; 5],
    /// Outputs the sink could not send.
    pub send_errors: u64,
    /// Of those, the sends refused with "connection refused": an ICMP port unreachable came
    /// back for an earlier datagram, i.e. nothing listens on the platform's address.
    pub send_refused: u64,
    /// Steps at which a platform state or command was outside its limit (never expected).
    pub workspace: u64,
    /// Steps at which a leg length was outside the actuator stroke, or a leg's finite-difference
    /// speed or acceleration beyond the actuators' limits.
    pub legs: u64,
    /// Of those, the steps with a leg speed or acceleration beyond the limits
    /// ([`mca_hexapod::LegRateMonitor`]; never expected: the limits are certified).
    pub leg_rates: u64,
    /// Controller steps with an infeasible QP (softened fallback).
    pub infeasible: u64,
    /// Steps at which a safety envelope changed a command (the controller's own or the loop's).
    pub envelope: u64,
    /// Vehicle samples the plausibility guard clipped or held.
    pub implausible: u64,
    /// Controller steps that failed (never expected): each starts the neutral return.
    pub controller_errors: u64,
    /// Socket receive errors other than "nothing waiting" (the loop carries on).
    pub recv_errors: u64,
    /// Recording rows that could not be written (the recording stops at the first).
    pub record_errors: u64,
}

impl Counters {
    /// Datagrams dropped, for every reason: truncated, malformed, non-finite, unsupported
    /// version, misconfigured, out of order, other sender.
    pub fn dropped(&self) -> u64 {
        self.drop_reasons().iter().map(|(_, n)| n).sum()
    }

    /// The drop reasons and their counts, in a fixed order (the names of [`Received::Dropped`]).
    pub fn drop_reasons(&self) -> [(&'static str, u64); 7] {
        [
            ("truncated", self.truncated),
            ("malformed", self.malformed),
            ("non-finite", self.non_finite),
            ("unsupported version", self.unsupported),
            ("misconfigured", self.misconfigured),
            ("out of order", self.out_of_order),
            ("other sender", self.other_sender),
        ]
    }
}

/// Which sender the loop takes telemetry from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SenderFilter {
    /// The sender of the first accepted packet, locked in while its telemetry is fresh; after a
    /// telemetry loss (a restarted game sends from a new port) the next accepted sender is.
    #[default]
    First,
    /// Only this address (`--from`): an IP, and a port unless any port of it will do.
    Only(std::net::IpAddr, Option<u16>),
}

impl SenderFilter {
    fn admits(&self, from: std::net::SocketAddr) -> bool {
        match *self {
            Self::First => true,
            Self::Only(ip, port) => from.ip() == ip && port.is_none_or(|p| p == from.port()),
        }
    }
}

/// Something the loop tells its operator once, as it happens (each kind at most once per run).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Notice {
    /// The first packet of a version the decoder does not speak.
    Unsupported {
        /// The wire format.
        format: &'static str,
        /// The version in the packet.
        version: u32,
        /// What the decoder speaks.
        supported: &'static str,
    },
    /// The first packet from a sender other than the one the telemetry comes from.
    OtherSender {
        /// Its address.
        from: std::net::SocketAddr,
        /// The sender locked in, if one is (with [`SenderFilter::Only`] none may be yet).
        locked: Option<std::net::SocketAddr>,
    },
    /// Packets say the input is misconfigured ([`LiveError::Misconfigured`]).
    Misconfigured {
        /// The format configured.
        format: &'static str,
        /// What the packets are and the option that reads them.
        fix: &'static str,
    },
    /// The run stops: [`MISCONFIGURED_STOP`] misconfigured packets in a row.
    StoppingMisconfigured,
    /// The first output the sink could not send.
    SendFailed {
        /// The destination, if the sink said.
        to: Option<std::net::SocketAddr>,
        /// The error's kind (`ConnectionRefused`: nothing listens there).
        kind: std::io::ErrorKind,
    },
}

/// Misconfigured packets in a row (none accepted between) that stop the run.
pub const MISCONFIGURED_STOP: u32 = 3;

/// The channel loop's envelope and neutral return (channel frame).
#[derive(Clone, Debug)]
struct ChannelLoop {
    limits: Limits,
    env: Envelope,
    ret: NeutralReturn,
}

/// The loop's deterministic part: decoding and counting, the hold, the safety modes, the
/// controller (the 6-DoF algorithm of [`Controller`]) and one envelope per channel. Fed by
/// [`Core::receive`] and stepped by [`Core::step`] with the loop's time (s); it never reads a
/// clock itself.
pub struct Core {
    dt: f64,
    settings: CoreSettings,
    controller: Controller,
    decoder: Box<dyn Decoder>,
    channels: [ChannelLoop; 4],
    mode: Mode,
    ramp_k: usize,
    ramp_n: usize,
    latest: Option<(Telemetry, f64)>,
    prev: Option<(Telemetry, f64)>,
    min_interval: f64,
    old_in_row: u32,
    stop: bool,
    finished: bool,
    counters: Counters,
    last_sample: Option<MotionSample>,
    last_error: Option<&'static str>,
    sender: SenderFilter,
    locked: Option<std::net::SocketAddr>,
    misconfigured_in_row: u32,
    misconfigured: Option<&'static str>,
    /// Notices not yet taken, and the kinds told ([`Notice`] order: unsupported, other sender,
    /// misconfigured, stopping, send failed).
    notices: [Option<Notice>; 5],
    told: [bool; 5],
    pose: [f64; 6],
    rates: mca_hexapod::LegRateMonitor,
}

impl std::fmt::Debug for Core {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Core")
            .field("controller", &self.controller.name())
            .field("input", &self.decoder.name())
            .field("mode", &self.mode)
            .field("step", &self.counters.steps)
            .finish()
    }
}

/// What [`Core::receive`] did with a datagram.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Received {
    /// A new sample, now the newest.
    Accepted,
    /// A well-formed packet without motion.
    Ignored,
    /// Dropped: the counter it went to.
    Dropped(&'static str),
}

impl Core {
    /// A longitudinal core: `controller` (built from `cfg`, in its initial state) as the one
    /// active channel of the 6-DoF algorithm ([`Controller::longitudinal`], on
    /// `settings.geometry`), reading `decoder`'s format. The preview reference cannot run live
    /// (it reads the future of a recording).
    pub fn new(
        cfg: &ValidatedConfig,
        controller: Box<dyn CueingAlgorithm + Send>,
        decoder: Box<dyn Decoder>,
        settings: CoreSettings,
    ) -> Result<Self, LiveError> {
        let c = Controller::longitudinal(cfg, controller, &settings.geometry)?;
        Self::with_controller(c, decoder, settings)
    }

    /// A core around a [`Controller`] (e.g. [`Controller::mpc`] of a 6-DoF configuration), in
    /// its initial state, reading `decoder`'s format. The loop checks the legs of
    /// `settings.geometry`: a controller certified for another geometry can drive them out of
    /// their stroke, and [`Counters::legs`] counts it.
    pub fn with_controller(
        controller: Controller,
        decoder: Box<dyn Decoder>,
        settings: CoreSettings,
    ) -> Result<Self, LiveError> {
        settings.safety.validate()?;
        let dt = controller.dt();
        let rates = mca_hexapod::LegRateMonitor::new(&settings.geometry, dt)
            .and_then(
                |m| Ok(m.at_rest(settings.geometry.leg_lengths(&mca_hexapod::Pose::NEUTRAL)?)),
            )
            .map_err(|e| LiveError::InvalidConfig {
                field: "geometry",
                reason: e.to_string(),
            })?;
        let channels = controller.limits.map(|limits| ChannelLoop {
            limits,
            env: Envelope::new(&limits, dt),
            ret: NeutralReturn::new(settings.safety.ret, dt),
        });
        Ok(Self {
            rates,
            dt,
            ramp_n: (settings.safety.ramp / dt).round() as usize,
            channels,
            settings,
            controller,
            decoder,
            mode: Mode::Idle,
            ramp_k: 0,
            latest: None,
            prev: None,
            min_interval: f64::INFINITY,
            old_in_row: 0,
            stop: false,
            finished: false,
            counters: Counters::default(),
            last_sample: None,
            last_error: None,
            sender: SenderFilter::First,
            locked: None,
            misconfigured_in_row: 0,
            misconfigured: None,
            notices: [None; 5],
            told: [false; 5],
            pose: [0.0; 6],
        })
    }

    /// The controller's sample time (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }
    /// The counters.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    /// The state of `channel` the loop's envelope tracks (channel frame, after the last step).
    pub fn platform(&self, channel: Channel) -> EnvelopeState {
        self.channels[channel.index()].env.state()
    }
    /// The pose `[x, y, z, φ, θ, ψ]` (body frame, m and rad) after the last step.
    pub fn pose(&self) -> [f64; 6] {
        self.pose
    }
    /// The envelope limits of `channel` (channel frame).
    pub fn limits(&self, channel: Channel) -> &Limits {
        &self.channels[channel.index()].limits
    }
    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }
    /// The settings.
    pub fn settings(&self) -> &CoreSettings {
        &self.settings
    }
    /// The controller's name.
    pub fn controller_name(&self) -> &str {
        self.controller.name()
    }
    /// The input format's name.
    pub fn input_name(&self) -> &'static str {
        self.decoder.name()
    }
    /// The neutral return (its planned duration and progress; every channel's return shares
    /// the duration, this is the longitudinal channel's).
    pub fn neutral_return(&self) -> &NeutralReturn {
        &self.channels[0].ret
    }
    /// The vehicle sample the controller was handed at the last step (before the ramp's
    /// fade), if it ran.
    pub fn last_sample(&self) -> Option<MotionSample> {
        self.last_sample
    }
    /// The kind of the last dropped packet's error, for status lines.
    pub fn last_error(&self) -> Option<&'static str> {
        self.last_error
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.counters.steps
    }
    /// Loop time of the newest accepted sample's arrival.
    pub fn last_receive(&self) -> Option<f64> {
        self.latest.map(|(_, r)| r)
    }

    /// Ask the loop to return to neutral and finish (Ctrl-C, end of `--duration`).
    pub fn request_stop(&mut self) {
        self.stop = true;
    }
    /// `true` once a requested stop has brought the platform to neutral.
    pub fn finished(&self) -> bool {
        self.finished
    }
    /// `true` when the next step must come from the clock, not from a packet (returning,
    /// stopping).
    pub fn needs_clock(&self) -> bool {
        matches!(self.mode, Mode::Returning | Mode::Stopping) || self.stop
    }
    /// `true` if an accepted sample arrived within the loss timeout before `now`.
    pub fn fresh(&self, now: f64) -> bool {
        self.latest
            .is_some_and(|(_, r)| now - r <= self.settings.safety.timeout)
    }

    /// Take telemetry only from `filter`'s sender (default [`SenderFilter::First`]).
    pub fn set_sender(&mut self, filter: SenderFilter) {
        self.sender = filter;
    }
    /// The sender the telemetry is taken from now, if one is locked in.
    pub fn sender(&self) -> Option<std::net::SocketAddr> {
        self.locked
    }
    /// The fix named by the misconfigured packets that stopped the run, if they did.
    pub fn stopped_misconfigured(&self) -> Option<&'static str> {
        self.misconfigured
    }

    /// The next notice not yet taken (each kind is given once per run). Allocation-free.
    pub fn take_notice(&mut self) -> Option<Notice> {
        self.notices.iter_mut().find_map(Option::take)
    }

    fn notify(&mut self, kind: usize, n: Notice) {
        if !self.told[kind] {
            self.told[kind] = true;
            self.notices[kind] = Some(n);
        }
    }

    /// Count an output the sink could not send (the error of [`Sink::send`]).
    pub fn send_failed(&mut self, e: &LiveError) {
        self.counters.send_errors += 1;
        let (to, kind) = match e {
            LiveError::Send { to, source } => (Some(*to), source.kind()),
            LiveError::Io { source, .. } | LiveError::SerialWrite { source } => {
                (None, source.kind())
            }
            _ => (None, std::io::ErrorKind::Other),
        };
        if kind == std::io::ErrorKind::ConnectionRefused {
            self.counters.send_refused += 1;
        }
        self.notify(4, Notice::SendFailed { to, kind });
    }

    /// Decode, validate and count one datagram that arrived at loop time `now` (from a sender
    /// not known: see [`Core::receive_from`]).
    pub fn receive(&mut self, packet: &[u8], now: f64) -> Received {
        self.receive_from(packet, None, now)
    }

    /// Decode, validate and count one datagram from `from` that arrived at loop time `now`.
    /// A packet from another sender than the one locked in (or not admitted by
    /// [`Core::set_sender`]'s filter) is dropped as "other sender", before it is decoded.
    pub fn receive_from(
        &mut self,
        packet: &[u8],
        from: Option<std::net::SocketAddr>,
        now: f64,
    ) -> Received {
        self.counters.packets += 1;
        if let Some(from) = from {
            let locked_out = match self.locked {
                Some(l) => l != from && self.fresh(now),
                None => false,
            };
            if !self.sender.admits(from) || locked_out {
                self.counters.other_sender += 1;
                let locked = self.locked;
                self.notify(1, Notice::OtherSender { from, locked });
                self.last_error = Some("other sender");
                return Received::Dropped("other sender");
            }
        }
        let r = self.decode_and_check(packet, now);
        if r == Received::Accepted {
            if let Some(from) = from {
                self.locked = Some(from);
            }
        }
        r
    }

    fn decode_and_check(&mut self, packet: &[u8], now: f64) -> Received {
        let name = self.decoder.name();
        let s = match self
            .decoder
            .decode(packet)
            .and_then(|s| s.map(|s| s.validate(name).map(|()| s)).transpose())
        {
            Ok(Some(s)) => s,
            Ok(None) => {
                self.counters.ignored += 1;
                return Received::Ignored;
            }
            Err(e) => {
                if !matches!(e, LiveError::Misconfigured { .. }) {
                    self.misconfigured_in_row = 0;
                }
                let c = &mut self.counters;
                let kind = match e {
                    LiveError::Truncated { .. } => {
                        c.truncated += 1;
                        "truncated"
                    }
                    LiveError::NonFinite { .. } => {
                        c.non_finite += 1;
                        "non-finite"
                    }
                    LiveError::UnsupportedVersion {
                        format,
                        version,
                        supported,
                    } => {
                        c.unsupported += 1;
                        self.notify(
                            0,
                            Notice::Unsupported {
                                format,
                                version,
                                supported,
                            },
                        );
                        "unsupported version"
                    }
                    LiveError::Misconfigured { format, fix } => {
                        c.misconfigured += 1;
                        self.notify(2, Notice::Misconfigured { format, fix });
                        self.misconfigured_in_row += 1;
                        if self.misconfigured_in_row >= MISCONFIGURED_STOP
                            && self.misconfigured.is_none()
                        {
                            self.misconfigured = Some(fix);
                            self.stop = true;
                            self.notify(3, Notice::StoppingMisconfigured);
                        }
                        "misconfigured"
                    }
                    _ => {
                        c.malformed += 1;
                        "malformed"
                    }
                };
                self.last_error = Some(kind);
                return Received::Dropped(kind);
            }
        };
        let c = &mut self.counters;
        if let Some((l, r)) = self.latest {
            let stale = now - r > self.settings.safety.timeout;
            if s.t <= l.t && !stale && self.old_in_row < 2 {
                c.out_of_order += 1;
                self.old_in_row += 1;
                // It was counted missing when the newer one arrived.
                if s.t < l.t && c.missing > 0 {
                    c.missing -= 1;
                }
                self.last_error = Some("out of order");
                return Received::Dropped("out of order");
            }
            let gap = s.t - l.t;
            if gap > 0.0 && !stale && self.old_in_row == 0 {
                if gap > 1.5 * self.min_interval {
                    c.missing += ((gap / self.min_interval).round() as u64).saturating_sub(1);
                }
                self.min_interval = self.min_interval.min(gap);
            }
        }
        self.old_in_row = 0;
        self.misconfigured_in_row = 0;
        self.prev = self.latest;
        self.latest = Some((s, now));
        c.accepted += 1;
        Received::Accepted
    }

    /// The telemetry of the step at `now`: held, or interpolated one packet interval behind.
    fn sample_at(&self, now: f64) -> Option<Telemetry> {
        let (s1, r1) = self.latest?;
        if self.settings.sampling == Sampling::Hold {
            return Some(s1);
        }
        let Some((s0, r0)) = self.prev else {
            return Some(s1);
        };
        let span = r1 - r0;
        if span.is_nan() || span <= 0.0 {
            return Some(s1);
        }
        let u = ((now - span - r0) / span).clamp(0.0, 1.0);
        let lerp = |a: f64, b: f64| a + u * (b - a);
        let mut s = s1;
        s.t = lerp(s0.t, s1.t);
        for i in 0..3 {
            s.a[i] = lerp(s0.a[i], s1.a[i]);
            s.w[i] = lerp(s0.w[i], s1.w[i]);
        }
        s.attitude = match (s0.attitude, s1.attitude) {
            (Some(a), Some(b)) => Some([lerp(a[0], b[0]), lerp(a[1], b[1])]),
            (_, b) => b,
        };
        Some(s)
    }

    /// Start the neutral return of every channel, with the longest duration any of them
    /// needs, so that the platform lands on all axes at once.
    fn begin_return(&mut self, mode: Mode) {
        self.mode = mode;
        let t = self
            .channels
            .iter()
            .map(|c| c.ret.plan(&c.env.state()))
            .fold(0.0, f64::max);
        for c in &mut self.channels {
            c.ret.start_within(&c.env.state(), t, &c.limits);
        }
    }

    /// One controller step at loop time `now` (s): mode changes, the controller (or the
    /// neutral return), the envelope, the pose and leg lengths. Allocation-free.
    ///
    /// Never fails today (a failing controller step is counted in
    /// [`Counters::controller_errors`] and starts the neutral return); the `Result` leaves room
    /// for controllers that must stop the loop.
    pub fn step(&mut self, now: f64) -> Result<PlatformOutput, LiveError> {
        let fresh = self.fresh(now);
        self.advance_mode(fresh);
        let mode = self.mode;
        self.last_sample = None;
        let (wanted, ran) = self.wanted(now, mode);
        let command = self.enveloped(&wanted, ran);
        self.finish_return(mode);
        let (pose, legs) = self.pose_and_legs();
        let out = PlatformOutput {
            step: self.counters.steps,
            t: now,
            mode,
            command,
            pose,
            legs,
        };
        self.counters.steps += 1;
        self.counters.mode_steps[mode as usize] += 1;
        Ok(out)
    }

    /// The mode change of a step with (`fresh`) or without fresh telemetry.
    fn advance_mode(&mut self, fresh: bool) {
        match self.mode {
            Mode::Idle => {
                if self.stop {
                    self.finished = true;
                } else if fresh {
                    self.mode = if self.ramp_n > 0 {
                        Mode::Ramp
                    } else {
                        Mode::Active
                    };
                    self.ramp_k = 0;
                }
            }
            Mode::Ramp | Mode::Active => {
                if self.stop {
                    self.begin_return(Mode::Stopping);
                } else if !fresh {
                    self.counters.losses += 1;
                    self.begin_return(Mode::Returning);
                }
            }
            Mode::Returning => {
                if self.stop {
                    self.mode = Mode::Stopping;
                }
            }
            Mode::Stopping => {}
        }
    }

    /// The channel-frame commands each channel wants at `now` in `mode` (the controller's on a
    /// fresh sample, the neutral return's otherwise), and whether the controller ran.
    fn wanted(&mut self, now: f64, mode: Mode) -> ([[f64; 2]; 4], bool) {
        let mut wanted = [[0.0; 2]; 4];
        let mut ran = false;
        match mode {
            Mode::Idle => {}
            Mode::Ramp | Mode::Active => {
                // `fresh` holds here, so there is a sample.
                let ms = self.sample_at(now).unwrap_or_default().motion();
                self.last_sample = Some(ms);
                let g = ramp_gain(self.ramp_k, self.ramp_n);
                let fed = MotionSample {
                    a: ms.a.map(|v| g * v),
                    w: ms.w.map(|v| g * v),
                    att: ms.att.map(|v| g * v),
                    ..ms
                };
                match self.controller.algo.step(&fed) {
                    Ok(_) => {
                        let last = self.controller.algo.last();
                        let d = &last.diagnostics;
                        let c = &mut self.counters;
                        c.infeasible += u64::from(d.iter().any(|d| d.infeasible));
                        c.implausible += u64::from(d.iter().any(|d| d.implausible));
                        for ch in Channel::ALL {
                            let u = last.commands[ch.index()];
                            // The unused half of the vertical and yaw channels is not sent
                            // (as the 6-DoF algorithm drops it).
                            let (t, r) = ch.hexapod_axes();
                            wanted[ch.index()] = [
                                if t.is_some() { u.a_x } else { 0.0 },
                                if r.is_some() { u.w_pitch } else { 0.0 },
                            ];
                        }
                        ran = true;
                        self.ramp_k += 1;
                        if self.ramp_k >= self.ramp_n {
                            self.mode = Mode::Active;
                        }
                    }
                    // Never expected (samples are validated on receipt): the platform goes
                    // home rather than the loop stopping with it in motion.
                    Err(_) => {
                        self.counters.controller_errors += 1;
                        self.last_sample = None;
                        self.begin_return(Mode::Returning);
                        for (w, c) in wanted.iter_mut().zip(&mut self.channels) {
                            *w = c.ret.command_in(&c.env, &c.limits);
                        }
                    }
                }
            }
            Mode::Returning | Mode::Stopping => {
                for (w, c) in wanted.iter_mut().zip(&mut self.channels) {
                    *w = c.ret.command_in(&c.env, &c.limits);
                }
            }
        }
        (wanted, ran)
    }

    /// The commands `wanted` through each channel's envelope (committed), counting the steps
    /// where an envelope acted and where a state left its limits; `ran`: the controller ran.
    fn enveloped(&mut self, wanted: &[[f64; 2]; 4], ran: bool) -> MotionCommand {
        let tol = |lim: f64| lim * (1.0 + 1e-9) + 1e-12;
        let (mut acted, mut outside) = (false, false);
        let mut command = MotionCommand::default();
        for ch in Channel::ALL {
            let c = &mut self.channels[ch.index()];
            let (sent, changed) = c.env.filter(wanted[ch.index()]);
            // The MPC's admissible commands pass bit for bit; a change here is the loop's
            // envelope acting on its own (return path, or a controller that ignored its own
            // envelope).
            acted |=
                changed && !(ran && self.controller.algo.last().diagnostics[ch.index()].envelope);
            c.env.commit(sent);
            let s = c.env.state();
            let l = &c.limits;
            outside |= s.x.abs() > tol(l.translation_max)
                || s.v.abs() > tol(l.velocity_max)
                || s.theta.abs() > tol(l.rotation_max)
                || sent[0].abs() > tol(l.acceleration_max)
                || sent[1].abs() > tol(l.rotation_rate_max);
            ch.write_command(
                &PlatformCommand {
                    a_x: sent[0],
                    w_pitch: sent[1],
                },
                &mut command,
            );
        }
        // One count per step: a channel controller's own envelope acted, or the loop's did.
        let own = ran
            && self
                .controller
                .algo
                .last()
                .diagnostics
                .iter()
                .any(|d| d.envelope);
        self.counters.envelope += u64::from(own || acted);
        self.counters.workspace += u64::from(outside);
        command
    }

    /// The end of a neutral return in `mode`: at neutral, the loop resets and idles (or
    /// finishes); bent off its path by the envelope, the return is planned again.
    fn finish_return(&mut self, mode: Mode) {
        if matches!(mode, Mode::Returning | Mode::Stopping)
            && self.channels.iter().all(|c| c.ret.done())
        {
            if self
                .channels
                .iter()
                .all(|c| at_neutral(&c.env.state(), &c.limits))
            {
                // Round-off of the landing (below 1e-12 of each limit) is dropped: the
                // platform and the reset controller agree on the neutral pose exactly.
                for c in &mut self.channels {
                    c.env.reset();
                }
                self.controller.algo.reset();
                self.counters.returns += 1;
                self.mode = Mode::Idle;
                if mode == Mode::Stopping || self.stop {
                    self.finished = true;
                }
            } else {
                // The envelope bent the path: plan again from here.
                self.begin_return(mode);
            }
        }
    }

    /// The pose of the channels' states (body frame, one entry per hexapod axis) and its leg
    /// lengths, counting legs out of stroke or too fast.
    fn pose_and_legs(&mut self) -> ([f64; 6], [f64; 6]) {
        // The pose of the channels' states (body frame), one entry per hexapod axis.
        let mut pose = [0.0; 6];
        for ch in Channel::ALL {
            let s = self.channels[ch.index()].env.state();
            let (t, r) = ch.hexapod_axes();
            let (qt, qr) = ch.to_body(s.x, s.theta);
            if let (Some(axis), Some(q)) = (t, qt) {
                pose[axis.index()] = q;
            }
            if let (Some(axis), Some(q)) = (r, qr) {
                pose[axis.index()] = q;
            }
        }
        self.pose = pose;
        let legs = self
            .settings
            .geometry
            .leg_lengths(&mca_hexapod::Pose::from_body_axes(&pose))
            .unwrap_or([f64::NAN; 6]);
        let act = self.settings.geometry.actuators();
        let r = self.rates.push(&legs);
        let fast = r.speed_violation || r.acceleration_violation;
        self.counters.leg_rates += u64::from(fast);
        if fast
            || legs
                .iter()
                .any(|&x| !(x >= act.min_length && x <= act.max_length))
        {
            self.counters.legs += 1;
        }
        (pose, legs)
    }
}

/// Options of [`run`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// Fixed rate or lock-step.
    pub mode: LoopMode,
    /// End the run cleanly (return to neutral, then finish) after this long (s).
    pub duration: Option<f64>,
    /// End after the first telemetry session: when the telemetry is lost after it had come,
    /// return to neutral and finish (scripts, tests).
    pub once: bool,
    /// Seconds between status reports (0: none).
    pub status_every: f64,
    /// A step starting later than this after its deadline is late (s).
    pub late_after: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            mode: LoopMode::FixedRate,
            duration: None,
            once: false,
            status_every: 5.0,
            late_after: 1e-3,
        }
    }
}

/// A snapshot of the run for status lines and the summary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report {
    /// Loop time (s).
    pub elapsed: f64,
    /// Current mode.
    pub mode: Mode,
    /// The counters.
    pub counters: Counters,
    /// Wake-up lateness of the fixed-rate steps (µs).
    pub jitter: Percentiles,
    /// Work per step: receive, controller, send, record (µs).
    pub work: Percentiles,
    /// Steps that started more than [`RunOptions::late_after`] after their deadline.
    pub late: u64,
    /// Steps whose output left after the next deadline.
    pub missed: u64,
    /// The platform's pose `[x, y, z, φ, θ, ψ]` (body frame, m and rad).
    pub pose: [f64; 6],
    /// Rows recorded.
    pub recorded: u64,
    /// `true` in the final report.
    pub finished: bool,
}

/// The loop's timing state (allocated before the loop).
#[derive(Default)]
struct Timing {
    jitter: Histogram,
    work: Histogram,
    late: u64,
    missed: u64,
}

fn report(
    core: &Core,
    t: &Timing,
    elapsed: f64,
    rec: &Option<&mut Recorder>,
    finished: bool,
) -> Report {
    Report {
        elapsed,
        mode: core.mode(),
        counters: *core.counters(),
        jitter: t.jitter.percentiles(),
        work: t.work.percentiles(),
        late: t.late,
        missed: t.missed,
        pose: core.pose(),
        recorded: rec.as_ref().map_or(0, |r| r.rows()),
        finished,
    }
}

/// What [`run`] tells its caller while it runs.
#[derive(Clone, Copy, Debug)]
pub enum Event<'a> {
    /// A status report, every [`RunOptions::status_every`] seconds.
    Status(&'a Report),
    /// A [`Notice`], right after the step that met it.
    Notice(Notice),
}

/// Drive `core` in real time (or on a [`SimClock`]) until it finishes: a requested stop
/// (`stop` set, e.g. by Ctrl-C; the end of [`RunOptions::duration`]; with
/// [`RunOptions::once`], the loss after the first session; [`MISCONFIGURED_STOP`]
/// misconfigured packets in a row) has brought the platform to neutral. Every `status_every`
/// seconds `on_event` gets an [`Event::Status`], and each [`Notice`] as it happens; the final
/// report is returned.
pub fn run(
    core: &mut Core,
    source: &mut dyn Source,
    sink: &mut dyn Sink,
    clock: &mut dyn Clock,
    mut recorder: Option<&mut Recorder>,
    opts: &RunOptions,
    stop: &AtomicBool,
    on_event: &mut dyn FnMut(Event<'_>),
) -> Result<Report, LiveError> {
    let dt = core.dt();
    let mut buf = vec![0u8; MAX_DATAGRAM];
    let mut timing = Timing::default();
    let start = clock.now();
    let mut next_status = opts.status_every;
    let mut was_active = false;
    // Fixed rate: step k's deadline is start + k·dt. Lock-step: the time of the next clocked
    // step while returning.
    let mut k: u64 = 0;
    let mut next_tick = start;
    let mut recording = true;
    loop {
        let now = clock.now() - start;
        if stop.load(Ordering::Relaxed) || opts.duration.is_some_and(|d| now >= d) {
            core.request_stop();
        }
        if opts.once && was_active && core.mode() == Mode::Returning {
            core.request_stop();
        }
        let wake;
        match opts.mode {
            LoopMode::FixedRate => {
                let deadline = start + k as f64 * dt;
                clock.sleep_until(deadline);
                wake = clock.now();
                let lateness = wake - deadline;
                timing.jitter.add(lateness);
                if lateness > opts.late_after {
                    timing.late += 1;
                }
                drain(core, source, &mut buf, &*clock, start);
                k += 1;
            }
            LoopMode::LockStep => {
                if core.needs_clock() {
                    clock.sleep_until(next_tick);
                    drain(core, source, &mut buf, &*clock, start);
                } else if !lock_step_receive(core, source, &mut buf, &*clock, start, opts) {
                    continue;
                }
                wake = clock.now();
                next_tick = wake + dt;
            }
        }
        let out = core.step(wake - start)?;
        was_active |= matches!(out.mode, Mode::Ramp | Mode::Active);
        if let Err(e) = sink.send(&out) {
            core.send_failed(&e);
        }
        while let Some(n) = core.take_notice() {
            on_event(Event::Notice(n));
        }
        if let (true, Some(r), Some(s)) = (recording, recorder.as_deref_mut(), core.last_sample()) {
            if r.write(out.step, &s).is_err() {
                // A full disk must not stop the loop with the platform in motion.
                core.counters.record_errors += 1;
                recording = false;
            }
        }
        let done = clock.now();
        timing.work.add(done - wake);
        if opts.mode == LoopMode::FixedRate && done > start + k as f64 * dt {
            timing.missed += 1;
        }
        if core.finished() {
            break;
        }
        let elapsed = done - start;
        if opts.status_every > 0.0 && elapsed >= next_status {
            on_event(Event::Status(&report(
                core, &timing, elapsed, &recorder, false,
            )));
            while next_status <= elapsed {
                next_status += opts.status_every;
            }
        }
    }
    let flushed = match recorder.as_deref_mut() {
        Some(r) if recording => r.finish(),
        _ => Ok(()),
    };
    if flushed.is_err() {
        core.counters.record_errors += 1;
    }
    let elapsed = clock.now() - start;
    Ok(report(core, &timing, elapsed, &recorder, true))
}

/// Lock-step: wait for the next datagram (at most until the telemetry would time out while
/// cueing, or the run's end) and take it; whether the loop steps now (a sample was accepted, or
/// the wait saw the telemetry lost while cueing).
fn lock_step_receive(
    core: &mut Core,
    source: &mut dyn Source,
    buf: &mut [u8],
    clock: &dyn Clock,
    start: f64,
    opts: &RunOptions,
) -> bool {
    let now = clock.now() - start;
    let wait = match (core.mode(), core.last_receive()) {
        (Mode::Ramp | Mode::Active, Some(r)) => {
            (r + core.settings().safety.timeout - now).max(0.0) + 1e-4
        }
        _ => 0.05,
    };
    let wait = match opts.duration {
        Some(d) => wait.min((d - now).max(0.0) + 1e-4),
        None => wait,
    };
    let got = match source.recv(buf, Some(Duration::from_secs_f64(wait))) {
        Ok(g) => g,
        Err(_) => {
            core.counters.recv_errors += 1;
            None
        }
    };
    let now = clock.now() - start;
    match got {
        Some(n) => core.receive_from(&buf[..n], source.last_sender(), now) == Received::Accepted,
        // Waited the whole timeout while cueing: the step that sees the loss.
        None => matches!(core.mode(), Mode::Ramp | Mode::Active) && !core.fresh(now),
    }
}

/// Most datagrams read per step: a flood cannot starve the loop.
pub const MAX_DRAIN: usize = 1000;

/// Read every waiting datagram (at most [`MAX_DRAIN`]) into the core.
fn drain(core: &mut Core, source: &mut dyn Source, buf: &mut [u8], clock: &dyn Clock, start: f64) {
    for _ in 0..MAX_DRAIN {
        match source.recv(buf, None) {
            Ok(Some(n)) => {
                core.receive_from(&buf[..n], source.last_sender(), clock.now() - start);
            }
            Ok(None) => break,
            Err(_) => {
                core.counters.recv_errors += 1;
                break;
            }
        }
    }
}
