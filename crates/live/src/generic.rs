//! The generic telemetry packet of `mca` (format name `generic`): what a game plug-in, a bridge
//! script or `mca send` writes when no game format fits.
//!
//! One UDP datagram per sample, **little-endian**, 72 bytes (88 with the attitude):
//!
//! | offset | size | type     | field   | meaning                                                        |
//! |-------:|-----:|----------|---------|----------------------------------------------------------------|
//! | 0      | 4    | `u8[4]`  | magic   | `"MCAT"` = `4D 43 41 54`                                       |
//! | 4      | 2    | `u16`    | version | 1                                                              |
//! | 6      | 2    | `u16`    | flags   | bit 0 `SPECIFIC_FORCE`, bit 1 `ATTITUDE`; other bits must be 0 |
//! | 8      | 4    | `u32`    | seq     | sender's packet counter (informational, wraps)                 |
//! | 12     | 4    | `u32`    | reserved| written 0, ignored                                             |
//! | 16     | 8    | `f64`    | t       | sender's time stamp (s)                                        |
//! | 24     | 24   | `f64[3]` | a / f   | x, y, z (m/s², body axes x forward, y right, z down)           |
//! | 48     | 24   | `f64[3]` | ω       | roll, pitch, yaw rates ω_x, ω_y, ω_z (rad/s)                   |
//! | 72     | 16   | `f64[2]` | φ, θ    | roll (right side down +), pitch (nose up +) (rad); only with `ATTITUDE` |
//!
//! Axes, signs and units are those of docs/model.md §8 ([`crate::telemetry`]). Without
//! `SPECIFIC_FORCE` the three values at offset 24 are the vehicle's **acceleration** without
//! gravity (0 at rest). With it they are the **specific force** `f = a − g_body` (what an
//! accelerometer measures, `f_z = −g` at rest), converted on decoding as the game formats are
//! (`docs/live-formats.md`): `a = f + g_body` with `g_body = g (−sin θ, sin φ cos θ,
//! cos φ cos θ)` — for small angles the relations of §8, `f_x = a_x + g θ`, `f_y = a_y − g φ`,
//! `f_z = a_z − g` — θ = φ = 0 when the attitude is absent, `g = 9.81` m/s²
//! ([`mca_cueing::channel::G`]).
//!
//! A datagram shorter than its flags require is [`LiveError::Truncated`]; a wrong magic, unknown
//! flag bits or a datagram longer than its flags say is [`LiveError::Malformed`]; another version
//! is [`LiveError::UnsupportedVersion`]; a NaN or infinite value is [`LiveError::NonFinite`].
//!
//! ```
//! use mca_live::generic::{GenericDecoder, GenericEncoder};
//! use mca_live::{Decoder, Encoder, Telemetry};
//!
//! let s = Telemetry { t: 1.5, a: [2.0, 0.0, 0.0], w: [0.0, 0.1, 0.0], attitude: Some([0.0, 0.02]) };
//! let mut buf = Vec::new();
//! GenericEncoder::default().encode(&s, &mut buf)?;
//! assert_eq!(buf.len(), 88);
//! assert_eq!(&buf[..4], b"MCAT");
//! assert_eq!(GenericDecoder::default().decode(&buf)?, Some(s));
//! # Ok::<(), mca_live::LiveError>(())
//! ```

use crate::error::LiveError;
use crate::formats::wire::{f64_at, u16_at};
use crate::telemetry::{Decoder, Encoder, Telemetry};
use mca_cueing::channel::G;

/// The format's name on the command line.
pub const NAME: &str = "generic";
/// The magic number at offset 0.
pub const MAGIC: [u8; 4] = *b"MCAT";
/// The version this module reads and writes.
pub const VERSION: u16 = 1;
/// Flag bit 0: the values at offset 24 are the specific force, not the acceleration.
pub const SPECIFIC_FORCE: u16 = 1;
/// Flag bit 1: the attitude (φ, θ) follows at offset 72.
pub const ATTITUDE: u16 = 2;
/// Length without the attitude.
pub const LEN: usize = 72;
/// Length with the attitude.
pub const LEN_ATTITUDE: usize = 88;

/// Gravity in body axes (z down) at attitude `(φ, θ)` (level when unknown):
/// `g (−sin θ, sin φ cos θ, cos φ cos θ)`.
pub fn g_body(attitude: Option<[f64; 2]>) -> [f64; 3] {
    let [phi, theta] = attitude.unwrap_or([0.0, 0.0]);
    [
        -G * theta.sin(),
        G * phi.sin() * theta.cos(),
        G * phi.cos() * theta.cos(),
    ]
}

/// Decoder of the generic packet (see the module docs for the byte table).
#[derive(Clone, Copy, Debug, Default)]
pub struct GenericDecoder;

impl Decoder for GenericDecoder {
    fn name(&self) -> &'static str {
        NAME
    }

    fn decode(&mut self, p: &[u8]) -> Result<Option<Telemetry>, LiveError> {
        if p.len() < 8 {
            return Err(LiveError::Truncated {
                format: NAME,
                len: p.len(),
                expected: LEN,
            });
        }
        if p[..4] != MAGIC {
            return Err(LiveError::Malformed {
                format: NAME,
                detail: format!(
                    "magic {:02x} {:02x} {:02x} {:02x} is not \"MCAT\"",
                    p[0], p[1], p[2], p[3]
                ),
            });
        }
        let version = u16_at(p, 4);
        if version != VERSION {
            return Err(LiveError::UnsupportedVersion {
                format: NAME,
                version: u32::from(version),
                supported: "1",
            });
        }
        let flags = u16_at(p, 6);
        if flags & !(SPECIFIC_FORCE | ATTITUDE) != 0 {
            return Err(LiveError::Malformed {
                format: NAME,
                detail: format!("unknown flag bits {flags:#06x}"),
            });
        }
        let expected = if flags & ATTITUDE != 0 {
            LEN_ATTITUDE
        } else {
            LEN
        };
        if p.len() < expected {
            return Err(LiveError::Truncated {
                format: NAME,
                len: p.len(),
                expected,
            });
        }
        if p.len() > expected {
            return Err(LiveError::Malformed {
                format: NAME,
                detail: format!("datagram of {} bytes, its flags say {expected}", p.len()),
            });
        }
        let t = f64_at(p, 16);
        let v = [f64_at(p, 24), f64_at(p, 32), f64_at(p, 40)];
        let w = [f64_at(p, 48), f64_at(p, 56), f64_at(p, 64)];
        let attitude = (flags & ATTITUDE != 0).then(|| [f64_at(p, 72), f64_at(p, 80)]);
        // Non-finite values are named before the conversion can hide which one it was.
        let raw = Telemetry {
            t,
            a: v,
            w,
            attitude,
        };
        raw.validate(NAME)?;
        let a = if flags & SPECIFIC_FORCE != 0 {
            let g = g_body(attitude);
            [v[0] + g[0], v[1] + g[1], v[2] + g[2]]
        } else {
            v
        };
        let s = Telemetry { a, ..raw };
        s.validate(NAME)?;
        Ok(Some(s))
    }
}

/// Encoder of the generic packet. `specific_force` selects the `SPECIFIC_FORCE` form; the
/// attitude is written when the sample has one. The sequence number counts the packets encoded.
#[derive(Clone, Copy, Debug, Default)]
pub struct GenericEncoder {
    /// Write the specific force `f = a − g_body` (flag bit 0) instead of the acceleration.
    pub specific_force: bool,
    /// The next packet's sequence number.
    pub seq: u32,
}

impl GenericEncoder {
    /// An encoder of the specific-force form (`true`) or the acceleration form.
    pub fn new(specific_force: bool) -> Self {
        Self {
            specific_force,
            seq: 0,
        }
    }
}

impl Encoder for GenericEncoder {
    fn name(&self) -> &'static str {
        NAME
    }

    fn encode(&mut self, s: &Telemetry, buf: &mut Vec<u8>) -> Result<(), LiveError> {
        s.validate(NAME)?;
        buf.clear();
        let mut flags = 0u16;
        if self.specific_force {
            flags |= SPECIFIC_FORCE;
        }
        if s.attitude.is_some() {
            flags |= ATTITUDE;
        }
        let v = if self.specific_force {
            let g = g_body(s.attitude);
            [s.a[0] - g[0], s.a[1] - g[1], s.a[2] - g[2]]
        } else {
            s.a
        };
        buf.extend_from_slice(&MAGIC);
        buf.extend_from_slice(&VERSION.to_le_bytes());
        buf.extend_from_slice(&flags.to_le_bytes());
        buf.extend_from_slice(&self.seq.to_le_bytes());
        buf.extend_from_slice(&0u32.to_le_bytes());
        buf.extend_from_slice(&s.t.to_le_bytes());
        for x in v.iter().chain(&s.w) {
            buf.extend_from_slice(&x.to_le_bytes());
        }
        if let Some(att) = s.attitude {
            for x in att {
                buf.extend_from_slice(&x.to_le_bytes());
            }
        }
        self.seq = self.seq.wrapping_add(1);
        Ok(())
    }
}
