//! The weights of the MPC's cost (paper eq. 10, `[weights]` in TOML) and their checks.

use super::{default_preset, dflt, paper_preset};
use crate::error::{CueingError, field_err};
use serde::{Deserialize, Serialize};

/// Weights of the MPC cost (paper eq. 10): `Q` on the outputs, `S` on the inputs, `R` on the
/// input increments, plus the penalty on the slack of softened output constraints.
///
/// A field missing from a `[weights]` table takes the longitudinal default's
/// ([`CueingConfig::default`](crate::config::CueingConfig::default), `presets/default.toml`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weights {
    /// `Q` on the sensed specific-force error `f̂ − f̂_ref` ((m/s²)⁻²).
    #[serde(default = "dflt::weights_f_hat")]
    pub f_hat: f64,
    /// `Q` on the sensed pitch-rate error `ω̂ − ω̂_ref` ((rad/s)⁻²).
    #[serde(default = "dflt::weights_w_hat")]
    pub w_hat: f64,
    /// `Q` on the platform surge `x` (washout to 0).
    #[serde(default = "dflt::weights_x")]
    pub x: f64,
    /// `Q` on the platform surge velocity `v` (washout to 0).
    #[serde(default = "dflt::weights_v")]
    pub v: f64,
    /// `Q` on the platform pitch `θ` (washout to 0).
    #[serde(default = "dflt::weights_theta")]
    pub theta: f64,
    /// `S` on the surge-acceleration input `a_x`.
    #[serde(default = "dflt::weights_a_x")]
    pub a_x: f64,
    /// `S` on the pitch-rate input `ω_θ`.
    #[serde(default = "dflt::weights_w_pitch")]
    pub w_pitch: f64,
    /// `R` on the surge-acceleration increment `Δa_x`.
    #[serde(default = "dflt::weights_da_x")]
    pub da_x: f64,
    /// `R` on the pitch-rate increment `Δω_θ`.
    #[serde(default = "dflt::weights_dw_pitch")]
    pub dw_pitch: f64,
    /// Penalty on the slack of the output constraints when they have to be softened (used
    /// only when the hard-constrained QP is infeasible).
    #[serde(default = "dflt::weights_slack")]
    pub slack: f64,
    /// `S` on the tilt-coordination input `ω_tilt` (only with `limits.tilt_rate_max`; then
    /// `w_pitch` and `dw_pitch` weigh the rotation input `ω_rot`). Paper 0 ([`Weights::paper`]).
    #[serde(default = "dflt::weights_w_tilt")]
    pub w_tilt: f64,
    /// `R` on the tilt-rate increment `Δω_tilt` (only with `limits.tilt_rate_max`). Paper 1.
    #[serde(default = "dflt::weights_dw_tilt")]
    pub dw_tilt: f64,
    /// `Q` on the rotation input's deviation from the scaled vehicle pitch rate,
    /// `ω_rot − s_r·ω^veh` (only with `limits.tilt_rate_max`): the rotation input is there to
    /// reproduce the vehicle's own pitch, not to tilt. Paper 0.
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
            ("weights.x", w.x),
            ("weights.v", w.v),
            ("weights.theta", w.theta),
            ("weights.a_x", w.a_x),
            ("weights.w_pitch", w.w_pitch),
            ("weights.da_x", w.da_x),
            ("weights.dw_pitch", w.dw_pitch),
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
        if w.da_x + w.a_x <= 0.0 {
            return Err(field_err(
                "weights.da_x",
                w.da_x,
                "weights.da_x and weights.a_x cannot both be 0 (the QP must be strictly convex)",
            ));
        }
        if w.dw_pitch + w.w_pitch <= 0.0 {
            return Err(field_err(
                "weights.dw_pitch",
                w.dw_pitch,
                "weights.dw_pitch and weights.w_pitch cannot both be 0 (the QP must be strictly convex)",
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
