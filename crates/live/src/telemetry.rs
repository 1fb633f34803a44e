//! The vehicle sample every source decodes to, in the conventions of docs/model.md §8.
//!
//! Body axes x forward, y right, z down; roll φ positive right side down, pitch θ positive nose
//! up, yaw ψ positive nose right; rates `ω = (ω_x, ω_y, ω_z)` in rad/s. The acceleration `a` is
//! the vehicle's acceleration in body axes **without gravity** (0 at rest, m/s²); the specific
//! force is `f = a − g_body`, i.e. `f_x = a_x + g θ`, `f_y = a_y − g φ`, `f_z = a_z − g` for small
//! angles. A format that sends specific force (a "g-force") is converted by its decoder.

use crate::error::LiveError;
use mca_cueing::channel_drive::ChannelSample;
use mca_cueing::{Channel, MotionSample};

/// One telemetry sample in body axes (docs/model.md §8).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Telemetry {
    /// The source's time stamp (s), if the format has one; otherwise the receive time.
    pub t: f64,
    /// Acceleration in body axes, gravity excluded (m/s²): `[a_x, a_y, a_z]`.
    pub a: [f64; 3],
    /// Angular rates in body axes (rad/s): `[ω_x (roll), ω_y (pitch), ω_z (yaw)]`.
    pub w: [f64; 3],
    /// Attitude `[φ, θ]` (rad), if the format sends it.
    pub attitude: Option<[f64; 2]>,
}

impl Telemetry {
    /// Check every field is finite; names the first bad one.
    pub fn validate(&self, format: &'static str) -> Result<(), LiveError> {
        let fields: [(&'static str, f64); 7] = [
            ("t", self.t),
            ("a_x", self.a[0]),
            ("a_y", self.a[1]),
            ("a_z", self.a[2]),
            ("w_roll", self.w[0]),
            ("w_pitch", self.w[1]),
            ("w_yaw", self.w[2]),
        ];
        for (field, value) in fields {
            if !value.is_finite() {
                return Err(LiveError::NonFinite {
                    format,
                    field,
                    value,
                });
            }
        }
        if let Some([phi, theta]) = self.attitude {
            for (field, value) in [("phi", phi), ("theta", theta)] {
                if !value.is_finite() {
                    return Err(LiveError::NonFinite {
                        format,
                        field,
                        value,
                    });
                }
            }
        }
        Ok(())
    }

    /// The 6-DoF vehicle sample the controller takes: `a`, `ω` and, if sent, the attitude
    /// `φ, θ` (the yaw angle is never sent: no channel uses it).
    pub fn motion(&self) -> MotionSample {
        let known = self.attitude.is_some();
        let [phi, theta] = self.attitude.unwrap_or([0.0, 0.0]);
        MotionSample {
            t: self.t,
            a: self.a,
            w: self.w,
            att: [phi, theta, 0.0],
            att_known: [known, known, false],
        }
    }

    /// The longitudinal channel's sample ([`Channel::project`] of [`Telemetry::motion`]):
    /// `a_x`, `ω_y` and, if known, `θ`.
    pub fn longitudinal(&self) -> ChannelSample {
        Channel::Longitudinal.project(&self.motion())
    }
}

/// A telemetry wire format, decoding one datagram into a [`Telemetry`] sample.
///
/// `Ok(None)` means a well-formed packet that carries no motion (e.g. a game's session packet on
/// the same port): the loop ignores it without counting it as bad.
pub trait Decoder: Send {
    /// The format's name as on the command line (`"generic"`, `"outsim"`, …).
    fn name(&self) -> &'static str;
    /// Decode one datagram. Must never panic, whatever the bytes.
    fn decode(&mut self, packet: &[u8]) -> Result<Option<Telemetry>, LiveError>;
}

/// The inverse of a [`Decoder`]: writes a sample in the format (for `mca send`, tests and rig
/// bring-up): writes one datagram into `buf` (its length is the datagram's).
pub trait Encoder: Send {
    /// The format's name as on the command line.
    fn name(&self) -> &'static str;
    /// Encode `sample` into `buf` (cleared first); no allocation once `buf` has grown.
    fn encode(&mut self, sample: &Telemetry, buf: &mut Vec<u8>) -> Result<(), LiveError>;
}
