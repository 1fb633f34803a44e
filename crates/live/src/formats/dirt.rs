//! Codemasters' rally titles (DiRT Rally, DiRT Rally 2.0, DiRT 4): the UDP telemetry packet
//! with `extradata="3"` (`hardware_settings_config.xml`, `<udp enabled="true" extradata="3"
//! ip="…" port="20777" delay="1" />`), 66 little-endian `f32`, 264 bytes.
//!
//! Source of the layout: Codemasters' UDP telemetry as transcribed by the `RaceTelemetry`
//! 4.4.6.post1 Python package (PyPI; `RaceTelemetry/data_structures/Dirt_Rally_struct.py`,
//! `UDPPacket`, whose first 38 fields — everything up to `engine_rate`, all this decoder
//! reads — build the fixtures of `crates/live/tests/live/issue25_games.rs`; its later fields are
//! not at the offsets of the 264-byte packet and are not used), and the `cm-telemetry` Rust
//! crate (`dirt/rally2.rs`), which refuses packets under 256 bytes "please set extradata=3".
//!
//! | offset | field | meaning |
//! |---:|---|---|
//! | 0 | `total_time` | s since the stage started |
//! | 32 | `velocity_{x,y,z}` | world velocity (m/s; not used) |
//! | 44 | `roll_vector_{x,y,z}` | the car's lateral (right) axis in world axes, Y up |
//! | 56 | `pitch_vector_{x,y,z}` | the car's longitudinal (forward) axis in world axes |
//! | 136 | `gforce_lateral` | g |
//! | 140 | `gforce_longitudinal` | g |
//!
//! Conversion to §8 (docs/live-formats.md), as for the F1 motion packet ([`super::f1`]):
//! - **Attitude** from the two vectors: `θ = asin(forward_Y)`, `φ = atan2(−right_Y, −down_Y)`,
//!   `down` the unit normal of forward and right pointing down (independent of the handedness
//!   of the world axes). Reading `roll_vector` as the car's right axis and `pitch_vector` as its
//!   forward axis is the usual reading of these names; the packet's documentation does not say.
//! - **Acceleration** from the g-forces, read as the specific force an accelerometer in the car
//!   measures (as F1's): `gforce_longitudinal` > 0 accelerating, `gforce_lateral` > 0 in a
//!   right-hand turn. **There is no vertical g-force**: the vertical specific force is taken as
//!   gravity's, so `a_z = 0` (the heave channel gets nothing). So
//!   `a_x = g·long + g_body,x`, `a_y = g·lat + g_body,y`, `a_z = 0`.
//! - **Angular rates**: none in the packet; differentiated between consecutive packets,
//!   `ω = log(R_prevᵀ R) / Δt` with `Δt` from `total_time`; the first packet, a time that goes
//!   back (a new stage) or a gap over 0.5 s give `ω = 0`.
//!
//! **The senses of the g-forces and of `roll_vector` are read as above, not checked against
//! the running game**: check them with the manoeuvres of docs/live.md.
//!
//! A packet of another length is [`LiveError::Misconfigured`], naming `extradata="3"` (three in
//! a row stop the run).

use super::frame::{
    BadDirection, Mat3, Orientation, accel_from_specific_force, axes_from_directions, column, dot,
    gravity_body, log_so3, scale,
};
use super::wire::{Writer, finite_f32_at, finite_vec3_at, malformed};
use crate::error::LiveError;
use crate::telemetry::{Decoder, Encoder, Telemetry};
use mca_cueing::channel::G;

const FORMAT: &str = "dirt";
/// Length of the packet with `extradata="3"`.
pub const DIRT_LEN: usize = 264;
/// The longest gap (s) between two packets over which the rates are differentiated.
pub const MAX_GAP: f64 = 0.5;

/// The body axes (forward, right, down) in world axes (Y up) and `φ, θ`, from the forward and
/// right vectors; `down_sign` as in the F1 decoder (learned from a packet whose car is not on
/// its side).
fn body_axes(
    fwd: [f64; 3],
    right: [f64; 3],
    down_sign: &mut Option<f64>,
) -> Result<(Mat3, f64, f64), LiveError> {
    axes_from_directions(fwd, right, down_sign, 1.5).map_err(|b| match b {
        BadDirection::Forward => malformed(FORMAT, "pitch_vector is not a unit vector"),
        BadDirection::Right => malformed(
            FORMAT,
            "roll_vector is not a unit vector normal to pitch_vector",
        ),
    })
}

#[derive(Clone, Copy, Debug)]
struct Previous {
    t: f64,
    axes: Mat3,
    w: [f64; 3],
}

/// Decoder of the rally titles' `extradata="3"` packet (see the [module](self)).
#[derive(Debug, Default, Clone)]
pub struct DirtDecoder {
    previous: Option<Previous>,
    down_sign: Option<f64>,
}

impl DirtDecoder {
    /// A decoder with no previous packet.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Decoder for DirtDecoder {
    fn name(&self) -> &'static str {
        FORMAT
    }

    fn decode(&mut self, p: &[u8]) -> Result<Option<Telemetry>, LiveError> {
        if p.len() != DIRT_LEN {
            return Err(LiveError::Misconfigured {
                format: FORMAT,
                fix: "the rally titles send 264-byte packets with extradata=\"3\" only: set \
                      <udp enabled=\"true\" extradata=\"3\" …/> in hardware_settings_config.xml \
                      (another extradata sends other fields), or another game sends to this port",
            });
        }
        let t = finite_f32_at(p, 0, FORMAT, "total_time")?;
        let right = finite_vec3_at(
            p,
            44,
            FORMAT,
            ["roll_vector_x", "roll_vector_y", "roll_vector_z"],
        )?;
        let fwd = finite_vec3_at(
            p,
            56,
            FORMAT,
            ["pitch_vector_x", "pitch_vector_y", "pitch_vector_z"],
        )?;
        let g_lat = finite_f32_at(p, 136, FORMAT, "gforce_lateral")?;
        let g_long = finite_f32_at(p, 140, FORMAT, "gforce_longitudinal")?;
        let (axes, phi, theta) = body_axes(fwd, right, &mut self.down_sign)?;
        let gb = gravity_body(phi, theta);
        let a = accel_from_specific_force([G * g_long, G * g_lat, -gb[2]], phi, theta);
        let w = match self.previous {
            Some(prev) => {
                let dt = t - prev.t;
                if dt > 0.0 && dt <= MAX_GAP {
                    let mut m = [[0.0; 3]; 3];
                    for i in 0..3 {
                        for j in 0..3 {
                            m[i][j] = dot(prev.axes[i], axes[j]);
                        }
                    }
                    scale(log_so3(&m), 1.0 / dt)
                } else if dt == 0.0 {
                    prev.w
                } else {
                    [0.0; 3]
                }
            }
            None => [0.0; 3],
        };
        self.previous = Some(Previous { t, axes, w });
        let s = Telemetry {
            t,
            a: [a[0], a[1], 0.0],
            w,
            attitude: Some([phi, theta]),
        };
        s.validate(FORMAT)?;
        Ok(Some(s))
    }
}

/// Encoder of an `extradata="3"` packet (the inverse of [`DirtDecoder`] but for `a_z`, which
/// the packet cannot carry): `total_time` the sample time, the car's forward and right axes
/// (world axes X east, Y up, Z north; the orientation kept as the F1 encoder keeps it: from the
/// attitude and the integrated heading, or the integrated body rates without an attitude), the
/// lateral and longitudinal specific force in g; every other field 0.
#[derive(Debug, Clone, Default)]
pub struct DirtEncoder {
    orientation: Orientation,
}

impl DirtEncoder {
    /// An encoder facing north, level.
    pub fn new() -> Self {
        Self::default()
    }
}

/// NED to the world axes X east, Y up, Z north.
fn to_world(v: [f64; 3]) -> [f64; 3] {
    [v[1], -v[2], v[0]]
}

impl Encoder for DirtEncoder {
    fn name(&self) -> &'static str {
        FORMAT
    }

    fn encode(&mut self, s: &Telemetry, buf: &mut Vec<u8>) -> Result<(), LiveError> {
        s.validate(FORMAT)?;
        let r = &self.orientation.advance(s);
        let fwd = to_world(column(r, 0));
        let right = to_world(column(r, 1));
        let theta = fwd[1].clamp(-1.0, 1.0).asin();
        let down = to_world(column(r, 2));
        let phi = (-right[1]).atan2(-down[1]);
        let gb = gravity_body(phi, theta);
        let f = [s.a[0] - gb[0], s.a[1] - gb[1]];
        buf.clear();
        let mut out = Writer(buf);
        out.f32(s.t); // total_time
        out.zeros(40); // lap_time … velocity_z
        for c in right {
            out.f32(c); // roll_vector
        }
        for c in fwd {
            out.f32(c); // pitch_vector
        }
        out.zeros(136 - 68); // suspension … gear
        out.f32(f[1] / G); // gforce_lateral
        out.f32(f[0] / G); // gforce_longitudinal
        out.zeros(DIRT_LEN - 144);
        Ok(())
    }
}
