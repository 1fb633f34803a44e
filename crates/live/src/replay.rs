//! `mca send`: play a 6-DoF recording as a stand-in simulator, paced by a [`Clock`].
//!
//! Every axis of the recording goes into the telemetry ([`telemetry_of_motion`]): the
//! accelerations `a_x, a_y, a_z`, the rates `ω_φ, ω_θ, ω_ψ` and the attitude `φ, θ` (the
//! formats carry no yaw angle, and no channel uses it). Sample `k` of the scenario (resampled to the send rate by the caller) is sent at
//! `k·dt / speed` after the start, stamped with its recording time (plus the recording's length
//! on each repeat, so that the time stamps keep increasing).

use crate::error::LiveError;
use crate::rt::Clock;
use crate::stats::{Histogram, Percentiles};
use crate::telemetry::{Encoder, Telemetry};
use mca_cueing::{ChannelSample, MotionSample, Recording};
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};

/// The §8 telemetry of a longitudinal sample: `a = (a_x, 0, 0)`, `ω = (0, ω_θ, 0)`, attitude
/// `(0, θ)` when θ is known.
pub fn telemetry_of(s: &ChannelSample) -> Telemetry {
    Telemetry {
        t: s.t,
        a: [s.a, 0.0, 0.0],
        w: [0.0, s.w, 0.0],
        attitude: s.tilt.map(|th| [0.0, th]),
    }
}

/// The §8 telemetry of a 6-DoF sample: `a`, `ω`, and the attitude `(φ, θ)` when either is
/// known (the other then 0: the formats send both or neither). The yaw angle is not sent.
pub fn telemetry_of_motion(s: &MotionSample) -> Telemetry {
    let known = s.att_known[0] || s.att_known[1];
    let att = |i: usize| if s.att_known[i] { s.att[i] } else { 0.0 };
    Telemetry {
        t: s.t,
        a: s.a,
        w: s.w,
        attitude: known.then(|| [att(0), att(1)]),
    }
}

/// Options of [`send_scenario`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SendOptions {
    /// Time scale: 2 sends twice as fast as the recording's own time (its time stamps are
    /// unchanged). Default 1.
    pub speed: f64,
    /// Play the recording this many times (default 1).
    pub repeat: u32,
    /// Stop after this long (s of wall time).
    pub duration: Option<f64>,
}

impl Default for SendOptions {
    fn default() -> Self {
        Self {
            speed: 1.0,
            repeat: 1,
            duration: None,
        }
    }
}

/// What [`send_scenario`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SendReport {
    /// Datagrams sent.
    pub packets: u64,
    /// Datagrams the socket refused.
    pub errors: u64,
    /// Wall time (s).
    pub elapsed: f64,
    /// Lateness of the sends against their schedule (µs).
    pub jitter: Percentiles,
}

/// Send `scenario` to `to` through `socket` in `encoder`'s format (see the module docs). Stops
/// early when `stop` is set.
pub fn send_scenario(
    scenario: &Recording,
    encoder: &mut dyn Encoder,
    socket: &UdpSocket,
    to: SocketAddr,
    clock: &mut dyn Clock,
    opts: &SendOptions,
    stop: &AtomicBool,
) -> Result<SendReport, LiveError> {
    if !(opts.speed.is_finite() && opts.speed > 0.0) {
        return Err(LiveError::InvalidConfig {
            field: "speed",
            reason: format!("{} must be finite and > 0", opts.speed),
        });
    }
    let dt = scenario.dt();
    let period = scenario.len() as f64 * dt;
    let mut buf = Vec::with_capacity(2048);
    let mut jitter = Histogram::new();
    let (mut packets, mut errors) = (0u64, 0u64);
    let start = clock.now();
    let mut n: u64 = 0;
    'outer: for rep in 0..opts.repeat {
        for k in 0..scenario.len() {
            if stop.load(Ordering::Relaxed) {
                break 'outer;
            }
            let at = start + n as f64 * dt / opts.speed;
            if opts.duration.is_some_and(|d| at - start >= d) {
                break 'outer;
            }
            let mut s = telemetry_of_motion(&scenario.sample(k));
            s.t += f64::from(rep) * period;
            encoder.encode(&s, &mut buf)?;
            clock.sleep_until(at);
            jitter.add(clock.now() - at);
            match socket.send_to(&buf, to) {
                Ok(_) => packets += 1,
                Err(_) => errors += 1,
            }
            n += 1;
        }
    }
    Ok(SendReport {
        packets,
        errors,
        elapsed: clock.now() - start,
        jitter: jitter.percentiles(),
    })
}
