//! X-Plane's UDP data output ("Data Output" screen, "Network via UDP"): `DATA` packets.
//!
//! Source of the layout: X-Plane's `DATA` message as read by ArduPilot's X-Plane bridge,
//! `ArduPilot/ardupilot` `libraries/SITL/SIM_XPlane.cpp` (`receive_data`, the data-set enum and
//! the X-Plane 11 / 12 difference of set 16), and the byte dump of
//! `PrzemyslawHausman/X-Plane-UDP-communication-with-Arduino-Due` `README.md` (header
//! `44 41 54 41 2a`, then records of a 4-byte index and 8 little-endian floats).
//!
//! A packet is the 4 bytes `"DATA"`, one byte of internal use (`'*'` from X-Plane 11/12, `'@'`
//! from older versions; not checked), then one 36-byte record per selected data set:
//!
//! | offset in record | type | field |
//! |---|---|---|
//! | 0 | `int32` | data-set index |
//! | 4 | 8 × `float` | values (−999 where the set has no value) |
//!
//! Sets used (values numbered 0–7):
//!
//! | set | values used | units |
//! |---|---|---|
//! | 1 "times" | 2: the sim clock ArduPilot reads | s |
//! | 4 "Mach, VVI, g-load" | 4: g-load normal, 5: axial, 6: side | g |
//! | 16 "angular velocities" | X-Plane 12: 0 P (roll), 1 Q (pitch), 2 R (yaw), deg/s; X-Plane 11: 0 Q, 1 P, 2 R, rad/s | |
//! | 17 "pitch, roll, headings" | 0 pitch, 1 roll, 2 true heading | deg |
//!
//! Conversion to §8 (the axes of ArduPilot's reading, which are the aircraft body axes x
//! forward, y right, z down): the g-loads include gravity — they are the specific force in g, 1
//! normal at rest — so `f = g (axial, side, −normal)` and `a = f + g_body(φ, θ)` with
//! `θ = pitch`, `φ = roll` (nose up, right wing down positive, as X-Plane's attitude and
//! ArduPilot's `from_euler(roll, pitch, yaw)`), 0 at rest. `ω = (P, Q, R)`, in rad/s.
//!
//! **Which X-Plane.** Both versions send the same `"DATA*"` packets; only set 16 differs (order
//! and unit), and reading one version's as the other's gives rates 57× too large or too small
//! (and roll and pitch swapped). The decoder tells them apart from the packets themselves: the
//! body rates implied by the change of set 17's attitude between consecutive packets
//! (`p = φ̇ − ψ̇ sin θ`, `q = θ̇ cos φ + ψ̇ sin φ cos θ`, `r = −θ̇ sin φ + ψ̇ cos φ cos θ`) are
//! compared with set 16 read both ways, over the packets with a rate of at least
//! [`CHECK_MIN_RATE`]; after [`CHECK_PACKETS`] of them, if the other version's reading is closer
//! by a factor of [`CHECK_RATIO`] or more, every further packet is [`LiveError::Misconfigured`]
//! naming the right `--input` (the loop then returns the platform to neutral and stops). At rest
//! both readings are 0 and nothing is decided; after [`CHECK_CONFIRM`] agreeing packets the check
//! ends.
//!
//! Sets 4, 16 and 17 must all be selected; a packet with none of them carries no motion
//! (`Ok(None)`), one with only some is malformed (its message names the missing sets). Without
//! set 1 the sample time is the receive time (seconds since the decoder was made).

use std::time::Instant;

use super::frame::{Heading, accel_from_specific_force, specific_force_from_accel};
use super::wire::{Writer, finite_f32_at, i32_at, malformed, truncated};
use crate::error::LiveError;
use crate::telemetry::{Decoder, Encoder, Telemetry};
use mca_cueing::channel::G;

/// The 4-byte tag of a data-output packet.
pub const MAGIC: &[u8; 4] = b"DATA";
/// Bytes before the first record (the tag and the internal-use byte).
pub const HEADER_LEN: usize = 5;
/// Bytes of one record (index + 8 floats).
pub const RECORD_LEN: usize = 36;
/// Data set "times".
pub const SET_TIMES: i32 = 1;
/// Data set "Mach, VVI, g-load".
pub const SET_G_LOAD: i32 = 4;
/// Data set "angular velocities".
pub const SET_ANGULAR_VELOCITIES: i32 = 16;
/// Data set "pitch, roll, headings".
pub const SET_PITCH_ROLL_HEADING: i32 = 17;
/// The value X-Plane sends where a set has nothing.
const BLANK: f64 = -999.0;
/// The smallest rate (rad/s, of set 17's attitude change) a packet needs to count in the version
/// check.
pub const CHECK_MIN_RATE: f64 = 0.003;
/// Packets with such a rate before the version check decides.
pub const CHECK_PACKETS: u32 = 10;
/// How much closer the other version's reading must be to decide for it.
pub const CHECK_RATIO: f64 = 4.0;
/// Packets after which a version check that agreed ends.
pub const CHECK_CONFIRM: u32 = 200;
/// The longest interval (s) between two packets whose attitude change counts.
const CHECK_MAX_GAP: f64 = 0.25;

/// The X-Plane version, which decides the order and unit of set 16.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XPlaneVersion {
    /// X-Plane 11: set 16 is Q, P, R in rad/s.
    V11,
    /// X-Plane 12: set 16 is P, Q, R in deg/s.
    V12,
}

impl XPlaneVersion {
    /// The format name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::V11 => "xplane11",
            Self::V12 => "xplane",
        }
    }
}

/// Decoder of X-Plane `DATA` packets; see the [module](self) for the layout, its source and the
/// conversion to §8.
#[derive(Clone, Copy, Debug)]
pub struct XPlaneDecoder {
    version: XPlaneVersion,
    start: Instant,
    check: VersionCheck,
}

/// The state of the version check (see the [module](self)).
#[derive(Clone, Copy, Debug, Default)]
struct VersionCheck {
    /// Time and attitude `(φ, θ, ψ)` (rad) of the previous packet.
    prev: Option<(f64, [f64; 3])>,
    /// Packets counted, and the summed distances of each reading to the attitude's rates.
    n: u32,
    err_configured: f64,
    err_other: f64,
    wrong: bool,
}

impl XPlaneDecoder {
    /// A decoder for this X-Plane version.
    pub fn new(version: XPlaneVersion) -> Self {
        Self {
            version,
            start: Instant::now(),
            check: VersionCheck::default(),
        }
    }

    /// `true` once the version check found the packets to be the other version's.
    pub fn other_version_detected(&self) -> bool {
        self.check.wrong
    }
}

impl XPlaneVersion {
    /// Set 16's values 0–2 as body rates `(p, q, r)` in rad/s.
    fn rates(self, v: [f64; 3]) -> [f64; 3] {
        match self {
            Self::V12 => v.map(f64::to_radians),
            Self::V11 => [v[1], v[0], v[2]],
        }
    }
    fn other(self) -> Self {
        match self {
            Self::V11 => Self::V12,
            Self::V12 => Self::V11,
        }
    }
    /// The fix when the packets are this version's.
    fn fix(self) -> &'static str {
        match self {
            Self::V11 => {
                "set 16 (angular velocities) is X-Plane 11's (Q, P, R in rad/s), against the \
                 attitude's change: use --input xplane11"
            }
            Self::V12 => {
                "set 16 (angular velocities) is X-Plane 12's (P, Q, R in deg/s), against the \
                 attitude's change: use --input xplane"
            }
        }
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl VersionCheck {
    /// Count one packet: time `t`, attitude `att = (φ, θ, ψ)` (rad), set 16's raw values.
    fn push(&mut self, version: XPlaneVersion, t: f64, att: [f64; 3], raw: [f64; 3]) {
        let prev = self.prev.replace((t, att));
        if self.wrong || self.n >= CHECK_CONFIRM {
            return;
        }
        let Some((t0, a0)) = prev else { return };
        let dt = t - t0;
        if !(dt > 1e-4 && dt <= CHECK_MAX_GAP) {
            return;
        }
        let d = |i: usize| super::frame::wrap_pi(att[i] - a0[i]) / dt;
        let (phi_dot, theta_dot, psi_dot) = (d(0), d(1), d(2));
        let mid = |i: usize| a0[i] + 0.5 * super::frame::wrap_pi(att[i] - a0[i]);
        let (sf, cf) = mid(0).sin_cos();
        let (st, ct) = mid(1).sin_cos();
        let w = [
            phi_dot - psi_dot * st,
            theta_dot * cf + psi_dot * sf * ct,
            -theta_dot * sf + psi_dot * cf * ct,
        ];
        if distance(w, [0.0; 3]) < CHECK_MIN_RATE {
            return;
        }
        self.n += 1;
        self.err_configured += distance(version.rates(raw), w);
        self.err_other += distance(version.other().rates(raw), w);
        if self.n >= CHECK_PACKETS && self.err_other * CHECK_RATIO <= self.err_configured {
            self.wrong = true;
        }
    }
}

/// Reads value `i` of the record at `rec`, refused if not finite.
fn value(
    packet: &[u8],
    rec: usize,
    i: usize,
    format: &'static str,
    field: &'static str,
) -> Result<f64, LiveError> {
    finite_f32_at(packet, rec + 4 + 4 * i, format, field)
}

impl Decoder for XPlaneDecoder {
    fn name(&self) -> &'static str {
        self.version.name()
    }

    fn decode(&mut self, packet: &[u8]) -> Result<Option<Telemetry>, LiveError> {
        let format = self.version.name();
        let len = packet.len();
        if len < HEADER_LEN {
            return Err(truncated(format, len, HEADER_LEN + RECORD_LEN));
        }
        if &packet[0..4] != MAGIC {
            return Err(malformed(format, "no \"DATA\" tag"));
        }
        let body = len - HEADER_LEN;
        if body == 0 || body % RECORD_LEN != 0 {
            let records = body.div_ceil(RECORD_LEN).max(1);
            return Err(truncated(format, len, HEADER_LEN + records * RECORD_LEN));
        }
        let (mut time, mut g_load, mut rates, mut attitude) = (None, None, None, None);
        for rec in (HEADER_LEN..len).step_by(RECORD_LEN) {
            match i32_at(packet, rec) {
                SET_TIMES => time = Some(value(packet, rec, 2, format, "times[2]")?),
                SET_G_LOAD => {
                    g_load = Some([
                        value(packet, rec, 4, format, "g-load normal")?,
                        value(packet, rec, 5, format, "g-load axial")?,
                        value(packet, rec, 6, format, "g-load side")?,
                    ]);
                }
                SET_ANGULAR_VELOCITIES => {
                    rates = Some([
                        value(packet, rec, 0, format, "angular velocities[0]")?,
                        value(packet, rec, 1, format, "angular velocities[1]")?,
                        value(packet, rec, 2, format, "angular velocities[2]")?,
                    ]);
                }
                SET_PITCH_ROLL_HEADING => {
                    attitude = Some([
                        value(packet, rec, 0, format, "pitch")?,
                        value(packet, rec, 1, format, "roll")?,
                        value(packet, rec, 2, format, "true heading")?,
                    ]);
                }
                _ => {}
            }
        }
        let (g_load, rates, attitude) = match (g_load, rates, attitude) {
            (None, None, None) => return Ok(None),
            (Some(g), Some(r), Some(a)) => (g, r, a),
            (g, r, a) => {
                let missing = [(g.is_none(), "4"), (r.is_none(), "16"), (a.is_none(), "17")]
                    .iter()
                    .filter(|(m, _)| *m)
                    .map(|(_, s)| *s)
                    .collect::<Vec<_>>()
                    .join(", ");
                return Err(malformed(
                    format,
                    format!("DATA packet lacks set {missing}: select sets 4, 16 and 17 for UDP"),
                ));
            }
        };
        if self.check.wrong {
            return Err(LiveError::Misconfigured {
                format,
                fix: self.version.other().fix(),
            });
        }
        let [pitch, roll, heading] = attitude;
        let (phi, theta) = (roll.to_radians(), pitch.to_radians());
        let [normal, axial, side] = g_load;
        let a = accel_from_specific_force([G * axial, G * side, -G * normal], phi, theta);
        let w = self.version.rates(rates);
        let t = time.unwrap_or_else(|| self.start.elapsed().as_secs_f64());
        self.check
            .push(self.version, t, [phi, theta, heading.to_radians()], rates);
        if self.check.wrong {
            return Err(LiveError::Misconfigured {
                format,
                fix: self.version.other().fix(),
            });
        }
        let sample = Telemetry {
            t,
            a,
            w,
            attitude: Some([phi, theta]),
        };
        sample.validate(format)?;
        Ok(Some(sample))
    }
}

/// Encoder of X-Plane `DATA` packets (the inverse of [`XPlaneDecoder`]): `"DATA*"` and the
/// records of sets 1, 4, 16 and 17, in that order.
///
/// Set 1: the time in values 0–3; set 4: Mach and VVI 0, g-loads from `f = a − g_body(φ, θ)`;
/// set 16: the rates in the version's order and unit; set 17: pitch, roll, true and magnetic
/// heading in degrees (the heading integrated from the yaw rate, from north, in [0, 360)). Other
/// values −999. A sample without attitude is sent level.
#[derive(Clone, Copy, Debug)]
pub struct XPlaneEncoder {
    version: XPlaneVersion,
    heading: Heading,
}

impl XPlaneEncoder {
    /// An encoder for this X-Plane version.
    pub fn new(version: XPlaneVersion) -> Self {
        Self {
            version,
            heading: Heading::default(),
        }
    }
}

fn record(out: &mut Writer<'_>, index: i32, values: [f64; 8]) {
    out.i32(index);
    for v in values {
        out.f32(v);
    }
}

impl Encoder for XPlaneEncoder {
    fn name(&self) -> &'static str {
        self.version.name()
    }

    fn encode(&mut self, sample: &Telemetry, buf: &mut Vec<u8>) -> Result<(), LiveError> {
        sample.validate(self.version.name())?;
        let [phi, theta] = sample.attitude.unwrap_or([0.0, 0.0]);
        let psi = self.heading.advance(sample).to_degrees().rem_euclid(360.0);
        let f = specific_force_from_accel(sample.a, phi, theta);
        let [p, q, r] = sample.w;
        let rates = match self.version {
            XPlaneVersion::V12 => [p.to_degrees(), q.to_degrees(), r.to_degrees()],
            XPlaneVersion::V11 => [q, p, r],
        };
        let t = sample.t;
        buf.clear();
        let mut out = Writer(buf);
        out.bytes(MAGIC);
        out.u8(b'*');
        record(
            &mut out,
            SET_TIMES,
            [t, t, t, t, BLANK, BLANK, BLANK, BLANK],
        );
        record(
            &mut out,
            SET_G_LOAD,
            [0.0, 0.0, BLANK, BLANK, -f[2] / G, f[0] / G, f[1] / G, BLANK],
        );
        record(
            &mut out,
            SET_ANGULAR_VELOCITIES,
            [
                rates[0], rates[1], rates[2], BLANK, BLANK, BLANK, BLANK, BLANK,
            ],
        );
        record(
            &mut out,
            SET_PITCH_ROLL_HEADING,
            [
                theta.to_degrees(),
                phi.to_degrees(),
                psi,
                psi,
                BLANK,
                BLANK,
                BLANK,
                BLANK,
            ],
        );
        Ok(())
    }
}
