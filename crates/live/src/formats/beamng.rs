//! BeamNG.drive's MotionSim UDP packet (`BNG1`), the one its "MotionSim" option (Options →
//! Other → Protocols) sends for motion platforms; not OutGauge (dashboard data, no motion).
//!
//! Source of the layout: BeamNG's protocol documentation (documentation.beamng.com, "modding /
//! protocols") and the game's `lua/vehicle/protocols/motionSim.lua`, as transcribed by the
//! `RaceTelemetry` 4.4.6.post1 Python package (PyPI; `RaceTelemetry/data_structures/BNG_struct.py`,
//! `MotionSim`), whose structure builds the fixtures of `crates/live/tests/live/issue25_games.rs`.
//! Little-endian, 88 bytes:
//!
//! | offset | type | field | meaning |
//! |---:|---|---|---|
//! | 0 | `char[4]` | `format` | `"BNG1"` |
//! | 4 | 3 × `f32` | `posX, posY, posZ` | world position (m; not used) |
//! | 16 | 3 × `f32` | `velX, velY, velZ` | velocity (m/s; not used) |
//! | 28 | 3 × `f32` | `accX, accY, accZ` | acceleration, gravity not included (m/s²) |
//! | 40 | 3 × `f32` | `upX, upY, upZ` | the vehicle's up vector (not used) |
//! | 52 | 3 × `f32` | `rollPos, pitchPos, yawPos` | angles (rad) |
//! | 64 | 3 × `f32` | `rollVel, pitchVel, yawVel` | angular velocities (rad/s) |
//! | 76 | 3 × `f32` | `rollAcc, pitchAcc, yawAcc` | angular accelerations (rad/s²; not used) |
//!
//! There is no time stamp: the sample time is the receive time (seconds since the decoder was
//! made). An OutGauge packet (92 or 96 bytes, car name `"beam"`) is
//! [`LiveError::Misconfigured`], naming MotionSim: BeamNG sends both, and OutGauge on this port
//! is the likely mistake; three in a row stop the run.
//!
//! Conversion to §8 (docs/live-formats.md): the fields are read in the motion-simulator sense
//! BeamNG writes them in (its `protocols.lua` negates the vehicle's roll and yaw "as the
//! standard for motion sims"): `accX` lateral positive to the right, `accY` longitudinal
//! positive forward, `accZ` vertical positive up; `rollPos`/`rollVel` positive right side
//! down, `pitchPos`/`pitchVel` positive nose up, `yawPos`/`yawVel` positive nose right. So
//! `a = (accY, accX, −accZ)`, `ω = (rollVel, pitchVel, yawVel)`, `φ = rollPos`, `θ = pitchPos`.
//! **These senses are BeamNG's documentation and source read as above, not checked against
//! the running game**: check them with the manoeuvres of docs/live.md.

use super::frame::{Heading, wrap_pi};
use super::wire::{Writer, finite_f32_at, malformed, truncated};
use crate::error::LiveError;
use crate::telemetry::{Decoder, Encoder, Telemetry};
use std::time::Instant;

const FORMAT: &str = "beamng";
/// Length of the MotionSim packet.
pub const MOTIONSIM_LEN: usize = 88;
/// Its magic.
pub const MOTIONSIM_MAGIC: [u8; 4] = *b"BNG1";
/// Length of BeamNG's OutGauge packet without its optional ID (96 with it).
pub const OUTGAUGE_LEN: usize = 92;

/// Decoder of BeamNG's MotionSim packet (see the [module](self)).
#[derive(Debug, Clone, Copy)]
pub struct BeamNgDecoder {
    start: Instant,
}

impl Default for BeamNgDecoder {
    fn default() -> Self {
        Self {
            start: Instant::now(),
        }
    }
}

impl BeamNgDecoder {
    /// A decoder; sample times count from now.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Decoder for BeamNgDecoder {
    fn name(&self) -> &'static str {
        FORMAT
    }

    fn decode(&mut self, p: &[u8]) -> Result<Option<Telemetry>, LiveError> {
        let len = p.len();
        if len < 4 {
            return Err(truncated(FORMAT, len, MOTIONSIM_LEN));
        }
        if p[..4] != MOTIONSIM_MAGIC {
            // OutGauge (BeamNG can send both) has no magic: its car name at 4 is "beam".
            if (len == OUTGAUGE_LEN || len == OUTGAUGE_LEN + 4) && p.get(4..8) == Some(b"beam") {
                return Err(LiveError::Misconfigured {
                    format: FORMAT,
                    fix: "these are BeamNG's OutGauge packets (dashboard data, no motion): enable \
                          MotionSim in BeamNG's Options > Other > Protocols and send it to this \
                          port, OutGauge to another",
                });
            }
            return Err(malformed(
                FORMAT,
                "the packet does not start with \"BNG1\" (MotionSim)",
            ));
        }
        if len < MOTIONSIM_LEN {
            return Err(truncated(FORMAT, len, MOTIONSIM_LEN));
        }
        if len > MOTIONSIM_LEN {
            return Err(malformed(
                FORMAT,
                format!("a MotionSim packet of {len} bytes, BNG1 is {MOTIONSIM_LEN}"),
            ));
        }
        let f = |off: usize, name: &'static str| finite_f32_at(p, off, FORMAT, name);
        let a = [f(32, "accY")?, f(28, "accX")?, -f(36, "accZ")?];
        let attitude = [wrap_pi(f(52, "rollPos")?), wrap_pi(f(56, "pitchPos")?)];
        f(60, "yawPos")?;
        let w = [f(64, "rollVel")?, f(68, "pitchVel")?, f(72, "yawVel")?];
        let s = Telemetry {
            t: self.start.elapsed().as_secs_f64(),
            a,
            w,
            attitude: Some(attitude),
        };
        s.validate(FORMAT)?;
        Ok(Some(s))
    }
}

/// Encoder of a MotionSim packet (the inverse of [`BeamNgDecoder`]): the acceleration, angles
/// (the yaw integrated from the rates, from 0) and rates as the decoder reads them; position,
/// velocity, up vector and angular accelerations 0 (the up vector is not derived: the decoder
/// does not read it).
#[derive(Debug, Default, Clone, Copy)]
pub struct BeamNgEncoder {
    heading: Heading,
}

impl BeamNgEncoder {
    /// An encoder facing yaw 0.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Encoder for BeamNgEncoder {
    fn name(&self) -> &'static str {
        FORMAT
    }

    fn encode(&mut self, s: &Telemetry, buf: &mut Vec<u8>) -> Result<(), LiveError> {
        s.validate(FORMAT)?;
        let [phi, theta] = s.attitude.unwrap_or([0.0, 0.0]);
        let psi = self.heading.advance(s);
        buf.clear();
        let mut out = Writer(buf);
        out.bytes(&MOTIONSIM_MAGIC);
        out.zeros(24); // position, velocity
        out.f32(s.a[1]); // accX (right)
        out.f32(s.a[0]); // accY (forward)
        out.f32(-s.a[2]); // accZ (up)
        out.zeros(12); // up vector
        out.f32(phi);
        out.f32(theta);
        out.f32(psi);
        out.f32(s.w[0]);
        out.f32(s.w[1]);
        out.f32(s.w[2]);
        out.zeros(12); // angular accelerations
        Ok(())
    }
}
