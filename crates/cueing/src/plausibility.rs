//! The **plausibility guard**: the input half of the safety layer every cueing controller
//! applies ([`crate::envelope`] has the output half, the safety envelope).
//!
//! A finite sample of a channel ([`ChannelSample`]) is *implausible* when a vehicle cannot
//! produce it: `|a| > acceleration_max` (default 100 m/s², about 10 g), `|ω| >
//! rotation_rate_max` (default 10 rad/s) or `|tilt| > tilt_max` (default π/2). Each implausible field is either clipped to its bound ([`ImplausiblePolicy::Clip`],
//! the default) or replaced by the last plausible value of that field
//! ([`ImplausiblePolicy::Hold`]; 0 before the first one), and the step is counted
//! ([`crate::StepDiagnostics::implausible`]). The bounds are far above any real driving (a hard
//! emergency stop is about 10 m/s², a crash 30–50 g for milliseconds) and below the values at
//! which the vestibular filters' states would poison the reference for minutes: one bad sample
//! never poisons the next thousand. Non-finite samples are not guarded but rejected with
//! [`crate::CueingError::NonFiniteSample`], leaving the controller untouched.

use crate::channel_drive::{ChannelDrive, ChannelSample};
use crate::error::{CueingError, field_err};
use serde::{Deserialize, Serialize};

/// What the plausibility guard does with an implausible field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ImplausiblePolicy {
    /// Clip the field to its bound (default).
    #[default]
    Clip,
    /// Replace the field by its last plausible value (0 before the first).
    Hold,
}

/// Bounds on what a vehicle sample can physically contain (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Plausibility {
    /// Largest plausible vehicle acceleration along the channel's translation axis, `|a|`
    /// (m/s²; `a_x`, `a_y`, `a_z` on the longitudinal, lateral, vertical channel). Default 100
    /// (about 10 g). `a_max` in older files.
    #[serde(alias = "a_max")]
    pub acceleration_max: f64,
    /// Largest plausible vehicle rate about the channel's rotation axis, `|ω|` (rad/s; pitch,
    /// roll, yaw rate). Default 10. `w_max` in older files.
    #[serde(alias = "w_max")]
    pub rotation_rate_max: f64,
    /// Largest plausible vehicle tilt angle of the channel, `|θ|` or `|φ|` (rad). Default π/2.
    /// `theta_max` in older files.
    #[serde(alias = "theta_max")]
    pub tilt_max: f64,
    /// `"clip"` (default) or `"hold"`.
    pub policy: ImplausiblePolicy,
}

impl Default for Plausibility {
    fn default() -> Self {
        Self {
            acceleration_max: 100.0,
            rotation_rate_max: 10.0,
            tilt_max: std::f64::consts::FRAC_PI_2,
            policy: ImplausiblePolicy::Clip,
        }
    }
}

impl Plausibility {
    /// Check the bounds: `0 < acceleration_max ≤ 1000` m/s², `0 < rotation_rate_max ≤ 100`
    /// rad/s, `0 < tilt_max ≤ π/2` (the caps keep every filter state of the reference and the washout
    /// far from overflow). `section` prefixes the field names in the error (e.g. `"plausible"`).
    pub fn validate(&self, section: &str) -> Result<(), CueingError> {
        for (f, v, cap) in [
            ("acceleration_max", self.acceleration_max, 1000.0),
            ("rotation_rate_max", self.rotation_rate_max, 100.0),
            ("tilt_max", self.tilt_max, std::f64::consts::FRAC_PI_2),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= cap) {
                return Err(field_err(
                    &format!("{section}.{f}"),
                    v,
                    &format!("must be in (0, {cap}]"),
                ));
            }
        }
        Ok(())
    }

    /// The samples of `s` a guard with these bounds clips or holds ([`SampleGuard::guard`]),
    /// counted from the start of the drive: the same in every closed loop of `s` with these
    /// bounds.
    pub fn implausible_samples(&self, s: &ChannelDrive) -> usize {
        let mut guard = SampleGuard::new(*self);
        s.samples().filter(|x| guard.guard(x).1).count()
    }
}

/// The plausibility guard of one stream: [`Plausibility`] plus the last plausible values (for
/// [`ImplausiblePolicy::Hold`]). Allocation-free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleGuard {
    bounds: Plausibility,
    last: [f64; 3],
}

impl SampleGuard {
    /// A guard at the start of a stream.
    pub fn new(bounds: Plausibility) -> Self {
        Self {
            bounds,
            last: [0.0; 3],
        }
    }

    /// The bounds.
    pub fn bounds(&self) -> &Plausibility {
        &self.bounds
    }

    /// Forget the last plausible values.
    pub fn reset(&mut self) {
        self.last = [0.0; 3];
    }

    /// The sample to use in place of `s` and whether any field of `s` was implausible. `s` must
    /// be finite (see [`ChannelSample::validate`]); the time stamp is never changed.
    pub fn guard(&mut self, s: &ChannelSample) -> (ChannelSample, bool) {
        let b = &self.bounds;
        let mut out = *s;
        let mut bad = false;
        let mut fix = |v: f64, lim: f64, last: &mut f64| -> f64 {
            if v.abs() <= lim {
                *last = v;
                v
            } else {
                bad = true;
                match b.policy {
                    ImplausiblePolicy::Clip => v.clamp(-lim, lim),
                    ImplausiblePolicy::Hold => *last,
                }
            }
        };
        let [la, lw, lt] = &mut self.last;
        out.a = fix(s.a, b.acceleration_max, la);
        out.w = fix(s.w, b.rotation_rate_max, lw);
        out.tilt = s.tilt.map(|th| fix(th, b.tilt_max, lt));
        (out, bad)
    }
}
