//! Forza Motorsport / Forza Horizon "Data Out": the `Sled` and `Dash` UDP packets.
//!
//! Source of the layout: Turn 10's "Forza Motorsport 7 Data Out feature details" (the Forza
//! forums), as transcribed by the `RaceTelemetry` 4.4.6.post1 Python package (PyPI;
//! `RaceTelemetry/data_structures/FM7_struct.py` `SledData`, `DashData`; `FH5_struct.py`;
//! `FM8_struct.py`), whose structures build the fixtures of `crates/live/tests/live/issue25_games.rs`.
//! Little-endian, packed. Every variant starts with the 232-byte `Sled` block; the game's
//! "Data Out Packet Format" setting decides what follows:
//!
//! | length | packet |
//! |---:|---|
//! | 232 | `Sled` (FM7 "Sled") |
//! | 311 | `Sled` + `Dash` (FM7 "Car Dash") |
//! | 324 | `Sled` + 12 bytes of Horizon extras + `Dash` (Forza Horizon 4, 5) |
//! | 331 | `Sled` + `Dash` + 20 bytes of Motorsport extras (Forza Motorsport, 2023) |
//!
//! The fields read, all in the `Sled` block:
//!
//! | offset | type | field | meaning |
//! |---:|---|---|---|
//! | 0 | `s32` | `IsRaceOn` | 1 in a race, 0 in the menus or paused |
//! | 4 | `u32` | `TimestampMS` | ms, wraps |
//! | 20 | 3 × `f32` | `Acceleration{X,Y,Z}` | m/s², the car's local axes: X right, Y up, Z forward |
//! | 44 | 3 × `f32` | `AngularVelocity{X,Y,Z}` | rad/s about those axes: X pitch, Y yaw, Z roll |
//! | 56 | 3 × `f32` | `Yaw`, `Pitch`, `Roll` | rad |
//!
//! Conversion to §8 (docs/live-formats.md): X right, Y up, Z forward is a left-handed set;
//! a rotation about one of its axes by the usual formula turns the next axis toward the one
//! after (Y toward Z about X, Z toward X about Y, X toward Y about Z), so a positive rate about
//! X (right) tips the nose down, about Y (up) turns it right, about Z (forward) lifts the right
//! side. Hence `a = (Z, X, −Y)`, `ω = (−ω_Z, −ω_X, ω_Y)`, `φ = −Roll`, `θ = −Pitch`. The
//! acceleration is read as the car's acceleration without gravity (Turn 10 calls it
//! "acceleration", not a g-force). **These signs are derived from the documented axes, not
//! checked against the running game**: check them with the manoeuvres of docs/live.md.
//! `IsRaceOn` = 0 gives a well-formed packet without motion (`Ok(None)`). A packet of
//! another length is [`LiveError::Misconfigured`] (another game or format on the port; three
//! in a row stop the run, naming it).

use super::frame::{Heading, wrap_pi};
use super::wire::{Writer, finite_f32_at, i32_at, u32_at};
use crate::error::LiveError;
use crate::telemetry::{Decoder, Encoder, Telemetry};

const FORMAT: &str = "forza";
/// Length of the `Sled` packet (and block).
pub const SLED_LEN: usize = 232;
/// Length of FM7's `Car Dash` packet.
pub const DASH_LEN: usize = 311;
/// Length of Forza Horizon 4 / 5's packet.
pub const HORIZON_LEN: usize = 324;
/// Length of Forza Motorsport (2023)'s packet.
pub const MOTORSPORT_LEN: usize = 331;
/// The lengths accepted.
pub const LENGTHS: [usize; 4] = [SLED_LEN, DASH_LEN, HORIZON_LEN, MOTORSPORT_LEN];

/// Decoder of Forza's Data Out packets (every variant; see the [module](self)).
#[derive(Debug, Default, Clone, Copy)]
pub struct ForzaDecoder;

impl ForzaDecoder {
    /// A decoder.
    pub fn new() -> Self {
        Self
    }
}

impl Decoder for ForzaDecoder {
    fn name(&self) -> &'static str {
        FORMAT
    }

    fn decode(&mut self, p: &[u8]) -> Result<Option<Telemetry>, LiveError> {
        let len = p.len();
        if !LENGTHS.contains(&len) {
            return Err(LiveError::Misconfigured {
                format: FORMAT,
                fix: "Forza's Data Out packets are 232 (Sled), 311 (Car Dash), 324 (Horizon) or 331 \
                      (Motorsport 2023) bytes long; these are not: another game or format sends \
                      to this port (choose its --input, or give Forza its own port)",
            });
        }
        if i32_at(p, 0) == 0 {
            return Ok(None);
        }
        let f = |off: usize, name: &'static str| finite_f32_at(p, off, FORMAT, name);
        let t = f64::from(u32_at(p, 4)) * 1e-3;
        let (ax, ay, az) = (
            f(20, "AccelerationX")?,
            f(24, "AccelerationY")?,
            f(28, "AccelerationZ")?,
        );
        let (wx, wy, wz) = (
            f(44, "AngularVelocityX")?,
            f(48, "AngularVelocityY")?,
            f(52, "AngularVelocityZ")?,
        );
        let pitch = f(60, "Pitch")?;
        let roll = f(64, "Roll")?;
        f(56, "Yaw")?;
        let s = Telemetry {
            t,
            a: [az, ax, -ay],
            w: [-wz, -wx, wy],
            attitude: Some([wrap_pi(-roll), wrap_pi(-pitch)]),
        };
        s.validate(FORMAT)?;
        Ok(Some(s))
    }
}

/// Encoder of a Forza `Sled` packet (232 bytes; the inverse of [`ForzaDecoder`]): `IsRaceOn`
/// 1, `TimestampMS` the sample time in ms (rounded, wrapping), the acceleration, rates and
/// angles as the decoder reads them (the yaw integrated from the rates, from 0), every other
/// field 0.
#[derive(Debug, Default, Clone, Copy)]
pub struct ForzaEncoder {
    heading: Heading,
}

impl ForzaEncoder {
    /// An encoder facing yaw 0.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Encoder for ForzaEncoder {
    fn name(&self) -> &'static str {
        FORMAT
    }

    fn encode(&mut self, s: &Telemetry, buf: &mut Vec<u8>) -> Result<(), LiveError> {
        s.validate(FORMAT)?;
        let [phi, theta] = s.attitude.unwrap_or([0.0, 0.0]);
        let psi = self.heading.advance(s);
        buf.clear();
        let mut out = Writer(buf);
        out.i32(1); // IsRaceOn
        out.u32(((s.t * 1e3).round() as i64).rem_euclid(1 << 32) as u32); // TimestampMS
        out.zeros(12); // EngineMaxRpm, EngineIdleRpm, CurrentEngineRpm
        out.f32(s.a[1]); // AccelerationX (right)
        out.f32(-s.a[2]); // AccelerationY (up)
        out.f32(s.a[0]); // AccelerationZ (forward)
        out.zeros(12); // Velocity
        out.f32(-s.w[1]); // AngularVelocityX (pitch, nose down)
        out.f32(s.w[2]); // AngularVelocityY (yaw, nose right)
        out.f32(-s.w[0]); // AngularVelocityZ (roll, right side up)
        out.f32(psi); // Yaw
        out.f32(-theta); // Pitch
        out.f32(-phi); // Roll
        out.zeros(SLED_LEN - 68);
        Ok(())
    }
}
