//! The weights of the MPC's cost (paper eq. 10, `[weights]` in TOML) and their checks.

use super::{default_preset, dflt, paper_preset};
use crate::error::{CueingError, field_err};
use serde::{Deserialize, Serialize};

/// Weights of the MPC cost (paper eq. 10): `Q` on the outputs, `S` on the inputs, `R` on the
/// input increments, plus the penalty on the slack of softened output constraints. Every
/// weight is on a quantity of the channel frame ([`crate::channel`]: translation `q` with
/// acceleration `a`, rotation `ρ` with rate `ω`, sensed specific force `f̂` and rotation rate `ω̂`).
///
/// A field missing from a `[weights]` table takes the longitudinal default's
/// ([`CueingConfig::default`](crate::config::CueingConfig::default), `presets/default.toml`).
/// Each renamed field also accepts its older longitudinal key (`x`, `v`, `theta`, `a_x`,
/// `w_pitch`, `da_x`, `dw_pitch`); a table giving both a field's keys is refused (`duplicate
/// field`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weights {
    /// `Q` on the sensed specific-force error `f̂ − f̂_ref` ((m/s²)⁻²).
    #[serde(default = "dflt::weights_f_hat")]
    pub f_hat: f64,
    /// `Q` on the sensed rotation-rate error `ω̂ − ω̂_ref` ((rad/s)⁻²; pitch, roll or yaw rate).
    #[serde(default = "dflt::weights_w_hat")]
    pub w_hat: f64,
    /// `Q` on the platform's translation `q` (surge x, sway y, heave z; washout to 0).
    #[serde(alias = "x", default = "dflt::weights_translation")]
    pub translation: f64,
    /// `Q` on the platform's translation velocity `q̇` (washout to 0).
    #[serde(alias = "v", default = "dflt::weights_velocity")]
    pub velocity: f64,
    /// `Q` on the platform's rotation `ρ` (pitch θ, roll, yaw ψ; washout to 0).
    #[serde(alias = "theta", default = "dflt::weights_rotation")]
    pub rotation: f64,
    /// `S` on the translation-acceleration input `a` (`a_x`, `a_y`, `a_z`).
    #[serde(alias = "a_x", default = "dflt::weights_acceleration")]
    pub acceleration: f64,
    /// `S` on the rotation-rate input `ω` (pitch, roll or yaw rate).
    #[serde(alias = "w_pitch", default = "dflt::weights_rotation_rate")]
    pub rotation_rate: f64,
    /// `R` on the translation-acceleration increment `Δa`.
    #[serde(alias = "da_x", default = "dflt::weights_d_acceleration")]
    pub d_acceleration: f64,
    /// `R` on the rotation-rate increment `Δω`.
    #[serde(alias = "dw_pitch", default = "dflt::weights_d_rotation_rate")]
    pub d_rotation_rate: f64,
    /// Penalty on the slack of the output constraints when they have to be softened (used
    /// only when the hard-constrained QP is infeasible).
    #[serde(default = "dflt::weights_slack")]
    pub slack: f64,
    /// `S` on the tilt-coordination input `ω_tilt` (only with `limits.tilt_rate_max`; then
    /// `rotation_rate` and `d_rotation_rate` weigh the rotation input `ω_rot`). Paper 0 ([`Weights::paper`]).
    #[serde(default = "dflt::weights_w_tilt")]
    pub w_tilt: f64,
    /// `R` on the tilt-rate increment `Δω_tilt` (only with `limits.tilt_rate_max`). Paper 1.
    #[serde(default = "dflt::weights_dw_tilt")]
    pub dw_tilt: f64,
    /// `Q` on the rotation input's deviation from the scaled vehicle rotation rate,
    /// `ω_rot − s_r·ω^veh` (only with `limits.tilt_rate_max`): the rotation input is there to
    /// reproduce the vehicle's own rotation (pitch, roll), not to tilt. Paper 0.
    #[serde(default = "dflt::weights_w_rot")]
    pub w_rot: f64,
}

impl Weights {
    /// Every weight finite and ≥ 0 (the slack's > 0), and the QP strictly convex: each input's
    /// weight or its move's weight positive (the tilt rate's when `tilt_rate_limited`, the tilt
    /// split's input).
    pub(crate) fn validate(&self, tilt_rate_limited: bool) -> Result<(), CueingError> {
        let w = self;
        for (f, v) in [
            ("weights.f_hat", w.f_hat),
            ("weights.w_hat", w.w_hat),
            ("weights.translation", w.translation),
            ("weights.velocity", w.velocity),
            ("weights.rotation", w.rotation),
            ("weights.acceleration", w.acceleration),
            ("weights.rotation_rate", w.rotation_rate),
            ("weights.d_acceleration", w.d_acceleration),
            ("weights.d_rotation_rate", w.d_rotation_rate),
            ("weights.w_tilt", w.w_tilt),
            ("weights.dw_tilt", w.dw_tilt),
            ("weights.w_rot", w.w_rot),
        ] {
            nonneg(f, v)?;
        }
        if tilt_rate_limited && w.dw_tilt + w.w_tilt <= 0.0 {
            return Err(field_err(
                "weights.dw_tilt",
                w.dw_tilt,
                "weights.dw_tilt and weights.w_tilt cannot both be 0 (the QP must be strictly convex)",
            ));
        }
        if !(w.slack.is_finite() && w.slack > 0.0 && w.slack <= MAX_WEIGHT) {
            return Err(field_err(
                "weights.slack",
                w.slack,
                &format!("must be finite and in (0, {MAX_WEIGHT:e}]"),
            ));
        }
        if w.d_acceleration + w.acceleration <= 0.0 {
            return Err(field_err(
                "weights.d_acceleration",
                w.d_acceleration,
                "weights.d_acceleration and weights.acceleration cannot both be 0 (the QP must be strictly convex)",
            ));
        }
        if w.d_rotation_rate + w.rotation_rate <= 0.0 {
            return Err(field_err(
                "weights.d_rotation_rate",
                w.d_rotation_rate,
                "weights.d_rotation_rate and weights.rotation_rate cannot both be 0 (the QP must be strictly convex)",
            ));
        }
        Ok(())
    }

    /// The fixed weights of the paper's study (`mca study`, Tables III/IV; the paper tuned its
    /// weights by trial and error and gives none, so these are ours, kept unchanged so that the
    /// study's tables stay comparable). No tilt split.
    pub fn paper() -> Self {
        paper_preset().weights
    }
}

/// The tuned weights of the longitudinal default ([`CueingConfig::default`](crate::config::CueingConfig::default)): the fidelity
/// tuning of docs/fidelity.md §2 on library v2's training drives.
impl Default for Weights {
    fn default() -> Self {
        default_preset().weights
    }
}

/// Largest accepted cost weight (`weights.*`): above it `H = 2(GᵀQG + R + TᵀST)` loses every digit
/// of the smaller terms and its factorisation fails.
pub const MAX_WEIGHT: f64 = 1e12;

fn nonneg(field: &str, v: f64) -> Result<(), CueingError> {
    if v.is_finite() && (0.0..=MAX_WEIGHT).contains(&v) {
        Ok(())
    } else {
        Err(field_err(
            field,
            v,
            &format!("weights must be finite and in [0, {MAX_WEIGHT:e}]"),
        ))
    }
}
