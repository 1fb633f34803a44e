//! Codemasters / EA Sports F1 (F1 23, F1 24, F1 25): the motion packet, `PacketMotionData`.
//!
//! F1 25 (`m_packetFormat` 2025) keeps the 2024 motion layout: 1349 bytes, 22 cars (per the
//! `f1-packets` 2025.1.1 Python package, `f1/packets.py`, whose fixtures
//! `crates/live/tests/live/issue25.rs` decodes). A later format is decoded if its motion packet still
//! has that length, and refused as unsupported otherwise; a format before 2023 (F1 22 and older,
//! another header) is refused as unsupported.
//!
//! Source of the layout: the game's "F1 24 UDP Specification" (EA forums,
//! <https://answers.ea.com/t5/General-Discussion/F1-24-UDP-Specification/td-p/13745220>; the
//! F1 23 one is the same for these structs), as transcribed in many public decoders, e.g.
//! `rayani1203/F1PitWall` `core/packetStructs.hpp` (`PacketHeader` of F1 23, `CarMotionData`)
//! and `vazhure/vAzhureRacingHub` `F1Series/F12024.cs` (packet ids). Little-endian, packed.
//!
//! `PacketHeader`, 29 bytes:
//!
//! | offset | type | field |
//! |---|---|---|
//! | 0 | `uint16` | `m_packetFormat` (2023, 2024, 2025) |
//! | 2 | `uint8` | `m_gameYear` (23, 24) |
//! | 3 | `uint8` | `m_gameMajorVersion` |
//! | 4 | `uint8` | `m_gameMinorVersion` |
//! | 5 | `uint8` | `m_packetVersion` |
//! | 6 | `uint8` | `m_packetId` (0 = motion) |
//! | 7 | `uint64` | `m_sessionUID` |
//! | 15 | `float` | `m_sessionTime` (s) |
//! | 19 | `uint32` | `m_frameIdentifier` |
//! | 23 | `uint32` | `m_overallFrameIdentifier` |
//! | 27 | `uint8` | `m_playerCarIndex` |
//! | 28 | `uint8` | `m_secondaryPlayerCarIndex` (255 = none) |
//!
//! `PacketMotionData` = header + `CarMotionData m_carMotionData[22]`, 29 + 22 × 60 = 1349 bytes.
//! `CarMotionData`, 60 bytes:
//!
//! | offset | type | field |
//! |---|---|---|
//! | 0 | 3 × `float` | `m_worldPosition{X,Y,Z}` (m; not used) |
//! | 12 | 3 × `float` | `m_worldVelocity{X,Y,Z}` (m/s; not used) |
//! | 24 | 3 × `int16` | `m_worldForwardDir{X,Y,Z}` (normalised: ÷ 32767) |
//! | 30 | 3 × `int16` | `m_worldRightDir{X,Y,Z}` (normalised: ÷ 32767) |
//! | 36 | `float` | `m_gForceLateral` |
//! | 40 | `float` | `m_gForceLongitudinal` |
//! | 44 | `float` | `m_gForceVertical` |
//! | 48 | `float` | `m_yaw` (rad; not used) |
//! | 52 | `float` | `m_pitch` (rad; not used) |
//! | 56 | `float` | `m_roll` (rad; not used) |
//!
//! Conversion to §8 (see `docs/live-formats.md`):
//! - **Attitude** from the two direction vectors, which need no sign convention: with the
//!   world's Y axis vertical (up), `θ = asin(forward_Y)` and `φ = atan2(−right_Y, −down_Y)`,
//!   `down` being the unit vector normal to forward and right that points down. Forming `down`
//!   from the cross product this way does not depend on the handedness of the game's world axes.
//!   The `m_yaw/m_pitch/m_roll` fields, whose signs the specification does not state, are not
//!   read.
//! - **Acceleration** from the g-forces, read as the specific force (what an accelerometer in the
//!   car reads) in g along the car's forward, right and up axes: `gForceLongitudinal` > 0
//!   accelerating, `gForceLateral` > 0 in a right-hand turn, `gForceVertical` ≈ 1 at rest (the
//!   specification gives no signs; these are the readings of published motion-rig decoders and
//!   the physics of an accelerometer). So `f = g (long, lat, −vert)` and `a = f + g_body(φ, θ)`,
//!   which is 0 at rest.
//! - **Angular rates**: the motion packet of F1 23/24 has none (they moved to the Motion Ex
//!   packet, id 13, in axes the specification does not define). The decoder differentiates the
//!   body axes between consecutive motion packets of the same session:
//!   `ω = log(R_prevᵀ R) / Δt`, `Δt` from `m_sessionTime`. The first packet, a new session, a
//!   time going back (flashback) or a gap over 0.5 s give `ω = 0`.
//!
//! Packets with another `m_packetId` (session, laps, telemetry, Motion Ex, …) are well-formed but
//! carry no motion sample: `Ok(None)`; so is a motion packet with `m_playerCarIndex` = 255
//! (spectating).

use super::frame::{
    BadDirection, Mat3, Orientation, accel_from_specific_force, axes_from_directions, column, dot,
    log_so3, scale, specific_force_from_accel,
};
use super::wire::{Writer, finite_f32_at, i16_at, malformed, truncated, u16_at, u64_at};
use crate::error::LiveError;
use crate::telemetry::{Decoder, Encoder, Telemetry};
use mca_cueing::channel::G;

const FORMAT: &str = "f1";
/// Length of `PacketHeader` (F1 23, F1 24).
pub const HEADER_LEN: usize = 29;
/// Length of one `CarMotionData`.
pub const CAR_MOTION_LEN: usize = 60;
/// Cars in `m_carMotionData`.
pub const CARS: usize = 22;
/// Length of `PacketMotionData`.
pub const MOTION_LEN: usize = HEADER_LEN + CARS * CAR_MOTION_LEN;
/// `m_packetId` of the motion packet.
pub const PACKET_ID_MOTION: u8 = 0;
/// The first `m_packetFormat` of this layout (F1 23).
pub const FIRST_FORMAT: u16 = 2023;
/// The last `m_packetFormat` whose motion packet is known to have this layout (F1 25, per the
/// `f1-packets` 2025.1.1 Python package). A later format is decoded when its motion packet has
/// the same length ([`MOTION_LEN`]), and refused as [`LiveError::UnsupportedVersion`] when not
/// (F1 26's has 24 cars and `int16` g-forces, 1325 bytes, per `f1-packets` 2026.1.1).
pub const LAST_KNOWN_FORMAT: u16 = 2025;
/// What [`LiveError::UnsupportedVersion`] says this decoder speaks.
const SUPPORTED: &str = "2023–2025 (F1 23, F1 24, F1 25) and later years whose motion packet keeps \
                         the 1349-byte layout";
/// The longest gap (s) between two motion packets over which the rates are differentiated.
pub const MAX_GAP: f64 = 0.5;
/// Scale of the normalised `int16` direction vectors.
const UNIT: f64 = 32767.0;
/// `m_sessionUID` the encoder sends ("mca").
const ENCODER_UID: u64 = 0x0061_636d;

/// The body axes (forward, right, down) in the game's world coordinates, and `φ, θ`.
struct Axes {
    axes: Mat3,
    phi: f64,
    theta: f64,
}

/// Body axes and attitude from the two normalised direction vectors. `down_sign` is the sign
/// that turns `forward × right` (computed as in right-handed axes) into the downward normal; it
/// is learned from any packet whose car is not on its side and kept for the others.
fn body_axes(
    fwd: [i16; 3],
    right: [i16; 3],
    down_sign: &mut Option<f64>,
) -> Result<Axes, LiveError> {
    let fwd = fwd.map(|v| f64::from(v) / UNIT);
    let right = right.map(|v| f64::from(v) / UNIT);
    // The wire's int16 directions are at most unit length: no upper bound to check.
    let (axes, phi, theta) = axes_from_directions(fwd, right, down_sign, f64::INFINITY)
        .map_err(|b| match b {
            BadDirection::Forward => malformed(
                FORMAT,
                "m_worldForwardDir of the player's car is not a unit vector",
            ),
            BadDirection::Right => malformed(
                FORMAT,
                "m_worldRightDir of the player's car is not a unit vector normal to m_worldForwardDir",
            ),
        })?;
    Ok(Axes { axes, phi, theta })
}

/// The previous motion packet, for the rates.
#[derive(Clone, Copy, Debug)]
struct Previous {
    uid: u64,
    t: f64,
    axes: Mat3,
    w: [f64; 3],
}

/// Decoder of the F1 23 / 24 / 25 motion packet (`m_packetId` 0) for the player's car.
///
/// See the [module](self) for the layout, its source and the conversion to §8.
#[derive(Debug, Default, Clone)]
pub struct F1Decoder {
    previous: Option<Previous>,
    down_sign: Option<f64>,
}

impl F1Decoder {
    /// A decoder with no previous packet.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Decoder for F1Decoder {
    fn name(&self) -> &'static str {
        FORMAT
    }

    fn decode(&mut self, packet: &[u8]) -> Result<Option<Telemetry>, LiveError> {
        let len = packet.len();
        if len < HEADER_LEN {
            return Err(truncated(FORMAT, len, HEADER_LEN));
        }
        let packet_format = u16_at(packet, 0);
        let unsupported = LiveError::UnsupportedVersion {
            format: FORMAT,
            version: u32::from(packet_format),
            supported: SUPPORTED,
        };
        if packet_format < FIRST_FORMAT {
            return Err(unsupported);
        }
        if packet[6] != PACKET_ID_MOTION {
            return Ok(None);
        }
        // A later year whose motion packet has another length has another layout.
        if packet_format > LAST_KNOWN_FORMAT && len != MOTION_LEN {
            return Err(unsupported);
        }
        if len < MOTION_LEN {
            return Err(truncated(FORMAT, len, MOTION_LEN));
        }
        if len > MOTION_LEN {
            return Err(malformed(
                FORMAT,
                format!("motion packet of {len} bytes, PacketMotionData is {MOTION_LEN}"),
            ));
        }
        let player = usize::from(packet[27]);
        if player == 255 {
            return Ok(None);
        }
        if player >= CARS {
            return Err(malformed(
                FORMAT,
                format!("m_playerCarIndex {player} is not below {CARS}"),
            ));
        }
        let uid = u64_at(packet, 7);
        let t = finite_f32_at(packet, 15, FORMAT, "m_sessionTime")?;
        let car = HEADER_LEN + player * CAR_MOTION_LEN;
        let fwd = [
            i16_at(packet, car + 24),
            i16_at(packet, car + 26),
            i16_at(packet, car + 28),
        ];
        let right = [
            i16_at(packet, car + 30),
            i16_at(packet, car + 32),
            i16_at(packet, car + 34),
        ];
        let g_lat = finite_f32_at(packet, car + 36, FORMAT, "m_gForceLateral")?;
        let g_long = finite_f32_at(packet, car + 40, FORMAT, "m_gForceLongitudinal")?;
        let g_vert = finite_f32_at(packet, car + 44, FORMAT, "m_gForceVertical")?;
        let Axes { axes, phi, theta } = body_axes(fwd, right, &mut self.down_sign)?;
        let a = accel_from_specific_force([G * g_long, G * g_lat, -G * g_vert], phi, theta);
        let w = match self.previous {
            Some(p) if p.uid == uid => {
                let dt = t - p.t;
                if dt > 0.0 && dt <= MAX_GAP {
                    let mut m = [[0.0; 3]; 3];
                    for i in 0..3 {
                        for j in 0..3 {
                            m[i][j] = dot(p.axes[i], axes[j]);
                        }
                    }
                    scale(log_so3(&m), 1.0 / dt)
                } else if dt == 0.0 {
                    p.w
                } else {
                    [0.0; 3]
                }
            }
            _ => [0.0; 3],
        };
        self.previous = Some(Previous { uid, t, axes, w });
        let sample = Telemetry {
            t,
            a,
            w,
            attitude: Some([phi, theta]),
        };
        sample.validate(FORMAT)?;
        Ok(Some(sample))
    }
}

/// Encoder of an F1 24 motion packet (the inverse of [`F1Decoder`]), the player's car at index 0
/// and the 21 others zero.
///
/// The encoder keeps the car's orientation: with an attitude it sets `φ, θ` from the sample and
/// integrates the heading `ψ̇ = (ω_y sin φ + ω_z cos φ) / cos θ` (from north); without one it
/// integrates the body rates, `R ← R exp([ω]× Δt)`, so that the decoder's differentiation gives
/// back `ω`. World axes of the packet: X east, Y up, Z north. The g-forces are
/// `f = a − g_body(φ, θ)` over g along forward, right and up, with `φ, θ` as the decoder will
/// read them from the quantised direction vectors; `m_yaw`, `m_pitch`, `m_roll` carry the §8
/// angles ψ, θ, φ; position and velocity are zero; header: format 2024, game year 24, version
/// 1.0, packet version 1, session UID `0x61636d`, frame identifiers counting from 0, player car
/// 0, no secondary player.
#[derive(Debug, Clone)]
pub struct F1Encoder {
    orientation: Orientation,
    frame: u32,
    down_sign: Option<f64>,
}

impl Default for F1Encoder {
    fn default() -> Self {
        Self {
            orientation: Orientation::default(),
            frame: 0,
            down_sign: Some(-1.0),
        }
    }
}

impl F1Encoder {
    /// An encoder facing north, level.
    pub fn new() -> Self {
        Self::default()
    }
}

/// NED to the encoder's world axes (X east, Y up, Z north), quantised to the wire's `int16`.
fn to_wire_direction(v: [f64; 3]) -> [i16; 3] {
    [v[1], -v[2], v[0]].map(|c| (c * UNIT).round().clamp(-UNIT, UNIT) as i16)
}

impl Encoder for F1Encoder {
    fn name(&self) -> &'static str {
        FORMAT
    }

    fn encode(&mut self, sample: &Telemetry, buf: &mut Vec<u8>) -> Result<(), LiveError> {
        sample.validate(FORMAT)?;
        let r = &self.orientation.advance(sample);
        let fwd = to_wire_direction(column(r, 0));
        let right = to_wire_direction(column(r, 1));
        let Axes { phi, theta, .. } = body_axes(fwd, right, &mut self.down_sign)?;
        let psi = r[1][0].atan2(r[0][0]);
        let f = specific_force_from_accel(sample.a, phi, theta);

        buf.clear();
        let mut out = Writer(buf);
        out.u16(2024); // m_packetFormat
        out.u8(24); // m_gameYear
        out.u8(1); // m_gameMajorVersion
        out.u8(0); // m_gameMinorVersion
        out.u8(1); // m_packetVersion
        out.u8(PACKET_ID_MOTION); // m_packetId
        out.u64(ENCODER_UID); // m_sessionUID
        out.f32(sample.t); // m_sessionTime
        out.u32(self.frame); // m_frameIdentifier
        out.u32(self.frame); // m_overallFrameIdentifier
        out.u8(0); // m_playerCarIndex
        out.u8(255); // m_secondaryPlayerCarIndex
        out.zeros(24); // m_worldPosition, m_worldVelocity
        for c in fwd {
            out.i16(c);
        }
        for c in right {
            out.i16(c);
        }
        out.f32(f[1] / G); // m_gForceLateral
        out.f32(f[0] / G); // m_gForceLongitudinal
        out.f32(-f[2] / G); // m_gForceVertical
        out.f32(psi); // m_yaw
        out.f32(theta); // m_pitch
        out.f32(phi); // m_roll
        out.zeros((CARS - 1) * CAR_MOTION_LEN);
        self.frame = self.frame.wrapping_add(1);
        Ok(())
    }
}
