//! The configurations of the classical washout filter ([`WashoutConfig`], run by
//! [`crate::washout`]) and of the MPC's washout prior ([`WashoutPriorConfig`], run by
//! [`crate::prior`]), which holds one.

use super::{Scaling, parse_toml, read_toml};
use crate::channel::Channel;
use crate::channel::G;
use crate::error::{CueingError, field_err};
use crate::plausibility::Plausibility;
use mca_vestibular::TransferFunction;
use serde::{Deserialize, Serialize};

/// 3 °/s in rad/s: the default tilt-rate limit (the vestibular crate's
/// [`mca_vestibular::thresholds::TILT_RATE_LIMIT`], the one source).
pub const DEFAULT_TILT_RATE_MAX: f64 = mca_vestibular::thresholds::TILT_RATE_LIMIT;

/// Limits applied to the *scaled* vehicle signals before filtering (the "limiting" stage of the
/// classical algorithm). Our defaults, derived from the paper's Table I workspace, not
/// published values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InputLimits {
    /// Clip `|f_s| ≤ f_max` of the scaled specific force (m/s²). Default 0.9: with the
    /// critically damped tilt filter the tilt angle stays below `f_max/g` = 0.0917 rad, inside
    /// Table I's 0.1047 rad, with margin for the rotational channel.
    pub f_max: f64,
    /// Clip `|w_s| ≤ w_max` of the scaled rotation rate of the channel (pitch, roll or yaw rate;
    /// rad/s). Default 0.35 (≈ 20 °/s).
    pub w_max: f64,
}

impl Default for InputLimits {
    fn default() -> Self {
        Self {
            f_max: 0.9,
            w_max: 0.35,
        }
    }
}

/// The translational (surge) high-pass filter on the scaled specific force.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TranslationalHighPass {
    /// Filter order: 2 (`s²/(s² + 2ζωs + ω²)`: velocity washes out, position keeps an offset)
    /// or 3 (times `s/(s + ω_b)`: the platform returns to neutral). Default 3 (Reid & Nahon).
    pub order: u8,
    /// Natural frequency `ω_t` of the second-order part (rad/s). Default 2.5.
    pub omega_n: f64,
    /// Damping ratio `ζ_t` (–). Default 1.0 (critically damped).
    pub zeta: f64,
    /// Break frequency `ω_b` of the first-order term of the third-order filter (rad/s); unused
    /// for `order = 2`. Default 0.25.
    pub omega_b: f64,
}

impl Default for TranslationalHighPass {
    fn default() -> Self {
        Self {
            order: 3,
            omega_n: 2.5,
            zeta: 1.0,
            omega_b: 0.25,
        }
    }
}

/// Tilt coordination: second-order low-pass on the scaled specific force and the tilt-rate
/// limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TiltCoordination {
    /// Natural frequency `ω_l` of `ω_l²/(s² + 2ζ_l ω_l s + ω_l²)` (rad/s). Default 5.0.
    pub omega_n: f64,
    /// Damping ratio `ζ_l` (–). Default 1.0 (critically damped: no overshoot of the tilt).
    pub zeta: f64,
    /// Tilt-rate limit `r_max` (rad/s). Default 3 °/s = 0.05236 rad/s, below the pitch-rate
    /// perception threshold of 3.6 °/s. `0` turns tilt coordination off (the tilt stays at
    /// neutral; the 6-DoF washout's vertical and yaw channels).
    pub rate_max: f64,
}

impl Default for TiltCoordination {
    fn default() -> Self {
        Self {
            omega_n: 5.0,
            zeta: 1.0,
            rate_max: DEFAULT_TILT_RATE_MAX,
        }
    }
}

/// The rotational (pitch) high-pass filter on the scaled pitch rate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RotationalHighPass {
    /// Filter order: 1 (`s/(s + ω_r)`: the pitch angle of a sustained rate settles at an
    /// offset) or 2 (`s²/(s² + 2ζ_r ω_r s + ω_r²)`: the angle returns to zero). Default 2.
    pub order: u8,
    /// Break / natural frequency `ω_r` (rad/s). Default 1.0.
    pub omega_n: f64,
    /// Damping ratio `ζ_r` of the second-order filter (–); unused for `order = 1`. Default 1.0.
    pub zeta: f64,
}

impl Default for RotationalHighPass {
    fn default() -> Self {
        Self {
            order: 2,
            omega_n: 1.0,
            zeta: 1.0,
        }
    }
}

/// The raw washout configuration as read from TOML (every field has a default; unknown fields
/// are an error). Call [`WashoutConfig::validate`] before use.
///
/// ```
/// use mca_cueing::config::WashoutConfig;
/// let cfg = WashoutConfig::from_toml_str("[translational]\norder = 2\n[tilt]\nrate_max = 0.04\n")?;
/// assert_eq!(cfg.translational.order, 2);
/// assert!(cfg.validate().is_ok());
/// // Unknown fields and bad values are errors naming the field.
/// assert!(WashoutConfig::from_toml_str("[tilt]\nrate_maxx = 1.0\n").is_err());
/// let bad = WashoutConfig::from_toml_str("[translational]\nomega_n = -1.0\n")?;
/// assert!(bad.validate().unwrap_err().to_string().contains("translational.omega_n"));
/// # Ok::<(), mca_cueing::CueingError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct WashoutConfig {
    /// The channel it cues ([`crate::channel`]; default `"longitudinal"`): the washout works in
    /// that channel's frame ([`crate::channel::Channel::project`]). The vertical and yaw
    /// channels have no tilt axis, so their washout has no tilt coordination (the `tilt`
    /// parameters are not used there).
    pub channel: Channel,
    /// Pre-scaling of the vehicle signals; default the paper's 0.2 / 0.5, as the MPC reference.
    pub scaling: Scaling,
    /// Clip of the scaled signals.
    pub limits: InputLimits,
    /// Surge high-pass filter.
    pub translational: TranslationalHighPass,
    /// Tilt-coordination low-pass and rate limit.
    pub tilt: TiltCoordination,
    /// Pitch-rate high-pass filter.
    pub rotational: RotationalHighPass,
    /// Bounds of a physically plausible vehicle sample (the plausibility guard,
    /// [`crate::plausibility`]).
    pub plausible: Plausibility,
}

/// A washout configuration that passed [`WashoutConfig::validate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValidatedWashout {
    inner: WashoutConfig,
}

impl ValidatedWashout {
    /// The validated configuration.
    pub fn config(&self) -> &WashoutConfig {
        &self.inner
    }

    /// Upper bound on the tilt angle `|θ_tilt| ≤ f_max/g` (rad), guaranteed when the tilt filter
    /// is critically or over-damped (`ζ_l ≥ 1`, the default); `None` otherwise.
    pub fn tilt_bound(&self) -> Option<f64> {
        (self.inner.tilt.zeta >= 1.0).then(|| self.inner.limits.f_max / G)
    }
}

fn positive(field: &str, v: f64) -> Result<(), CueingError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(field_err(field, v, "must be finite and > 0"))
    }
}

fn nonneg(field: &str, v: f64) -> Result<(), CueingError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(field_err(field, v, "must be finite and ≥ 0"))
    }
}

impl WashoutConfig {
    /// Parse TOML text (unknown fields are an error naming the field).
    pub fn from_toml_str(text: &str) -> Result<Self, CueingError> {
        parse_toml(text)
    }

    /// Read and parse a TOML file.
    pub fn from_toml_path(path: impl AsRef<std::path::Path>) -> Result<Self, CueingError> {
        read_toml(path.as_ref())
    }

    /// Read a washout configuration file (`mca --washout-config`): as
    /// [`WashoutConfig::from_toml_path`], but a 6-DoF MPC configuration is refused with
    /// [`CueingError::SixDofConfigGiven`], whose hint says where such a file is read.
    pub fn read(path: &std::path::Path) -> Result<Self, CueingError> {
        Self::from_toml_path(path).map_err(|e| super::six_dof_given(e, path, super::A_WASHOUT))
    }

    /// Serialise to TOML (e.g. to write out the defaults as a template).
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Check every field; the error ([`CueingError::InvalidConfig`]) names the first bad field,
    /// e.g. `"tilt.rate_max"`. Cut-off frequencies and limits must be finite and > 0, damping
    /// ratios finite and > 0, scale factors finite and ≥ 0, orders 2/3 (translational) and 1/2
    /// (rotational).
    pub fn validate(&self) -> Result<ValidatedWashout, CueingError> {
        nonneg("scaling.translational", self.scaling.translational)?;
        nonneg("scaling.rotational", self.scaling.rotational)?;
        positive("limits.f_max", self.limits.f_max)?;
        positive("limits.w_max", self.limits.w_max)?;
        let t = &self.translational;
        if !(t.order == 2 || t.order == 3) {
            return Err(field_err("translational.order", t.order, "must be 2 or 3"));
        }
        positive("translational.omega_n", t.omega_n)?;
        positive("translational.zeta", t.zeta)?;
        if t.order == 3 {
            positive("translational.omega_b", t.omega_b)?;
        } else if !t.omega_b.is_finite() {
            return Err(field_err(
                "translational.omega_b",
                t.omega_b,
                "must be finite",
            ));
        }
        positive("tilt.omega_n", self.tilt.omega_n)?;
        positive("tilt.zeta", self.tilt.zeta)?;
        // 0 = no tilt coordination (the vertical and yaw channels, `crate::sixdof`).
        if !(self.tilt.rate_max.is_finite() && self.tilt.rate_max >= 0.0) {
            return Err(field_err(
                "tilt.rate_max",
                self.tilt.rate_max,
                "must be finite and ≥ 0 (0 = no tilt coordination)",
            ));
        }
        let r = &self.rotational;
        if !(r.order == 1 || r.order == 2) {
            return Err(field_err("rotational.order", r.order, "must be 1 or 2"));
        }
        positive("rotational.omega_n", r.omega_n)?;
        if r.order == 2 {
            positive("rotational.zeta", r.zeta)?;
        } else if !r.zeta.is_finite() {
            return Err(field_err("rotational.zeta", r.zeta, "must be finite"));
        }
        self.plausible.validate("plausible")?;
        Ok(ValidatedWashout { inner: *self })
    }

    /// The transfer function from the scaled specific force to the platform surge *velocity*,
    /// `HP_t(s)/s`.
    pub fn velocity_filter(&self) -> Result<TransferFunction, CueingError> {
        let t = &self.translational;
        let quad = [1.0, 2.0 * t.zeta * t.omega_n, t.omega_n * t.omega_n];
        Ok(if t.order == 2 {
            TransferFunction::new(vec![1.0, 0.0], quad.to_vec())?
        } else {
            let den = vec![
                1.0,
                quad[1] + t.omega_b,
                quad[2] + quad[1] * t.omega_b,
                quad[2] * t.omega_b,
            ];
            TransferFunction::new(vec![1.0, 0.0, 0.0], den)?
        })
    }

    /// The transfer function from the scaled specific force to the tilt-angle target,
    /// `LP(s)/g`.
    pub fn tilt_filter(&self) -> Result<TransferFunction, CueingError> {
        let l = &self.tilt;
        let w2 = l.omega_n * l.omega_n;
        Ok(TransferFunction::new(
            vec![w2 / G],
            vec![1.0, 2.0 * l.zeta * l.omega_n, w2],
        )?)
    }

    /// The transfer function from the scaled pitch rate to the rotational-channel pitch angle,
    /// `HP_r(s)/s`.
    pub fn rotation_filter(&self) -> Result<TransferFunction, CueingError> {
        let r = &self.rotational;
        Ok(if r.order == 1 {
            TransferFunction::new(vec![1.0], vec![1.0, r.omega_n])?
        } else {
            TransferFunction::new(
                vec![1.0, 0.0],
                vec![1.0, 2.0 * r.zeta * r.omega_n, r.omega_n * r.omega_n],
            )?
        })
    }
}

/// Largest accepted `washout_prior.lambda` (beyond it `S + λS_p` loses the MPC's own cost to
/// rounding entirely and the Hessian's entries approach overflow in products).
pub const MAX_LAMBDA: f64 = 1e15;

/// The washout-prior option of a [`crate::CueingConfig`] (`[washout_prior]` in TOML).
///
/// ```
/// use mca_cueing::CueingConfig;
/// // Absent: λ = 0, today's MPC.
/// let cfg = CueingConfig::from_toml_str("np = 100\n")?;
/// assert_eq!(cfg.washout_prior.lambda, 0.0);
/// let cfg = CueingConfig::from_toml_str(
///     "[washout_prior]\nlambda = 3.0\n[washout_prior.washout.tilt]\nrate_max = 0.04\n",
/// )?;
/// assert_eq!(cfg.washout_prior.washout.tilt.rate_max, 0.04);
/// assert!(cfg.validate().is_ok());
/// # Ok::<(), mca_cueing::CueingError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct WashoutPriorConfig {
    /// The prior's weight λ (finite, in `[0, 1e15]`); 0 (default) = no prior, today's MPC.
    pub lambda: f64,
    /// The washout whose commands the prior pulls towards (default: the default washout). Its
    /// scaling must equal the configuration's (the MPC's reference uses that one). Boxed: it
    /// is most of the size of a [`crate::CueingConfig`] otherwise.
    pub washout: Box<WashoutConfig>,
    /// How the plan continues after the `Nc` moves ([`PriorTail`]; default `"held"`, not
    /// written while it is the default).
    #[serde(skip_serializing_if = "PriorTail::is_held")]
    pub tail: PriorTail,
}

/// How the MPC's planned input continues after its `Nc` moves when it has a washout prior
/// (`washout_prior.tail`; the maths in [`crate::prior`]).
///
/// ```
/// use mca_cueing::{CueingConfig, config::PriorTail};
/// let cfg = CueingConfig::from_toml_str("[washout_prior]\nlambda = 1.0\ntail = \"washout\"\n")?;
/// assert_eq!(cfg.washout_prior.tail, PriorTail::Washout);
/// // The washout's plan is the prior's: without a prior there is none to follow.
/// let cfg = CueingConfig::from_toml_str("[washout_prior]\ntail = \"washout\"\n")?;
/// assert!(cfg.validate().unwrap_err().to_string().contains("washout_prior.tail"));
/// # Ok::<(), mca_cueing::CueingError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PriorTail {
    /// The last move held to `Np` (paper eq. 11), as without a prior.
    #[default]
    Held,
    /// The last move plus the washout plan's changes after it, `u_j = u_{Nc−1} + u^wo_j −
    /// u^wo_{Nc−1}` for `j ≥ Nc`: with `λ → ∞` the whole predicted plan is the washout's.
    Washout,
}

impl PriorTail {
    /// Whether it is the default, `"held"`.
    pub fn is_held(&self) -> bool {
        *self == PriorTail::Held
    }
}

impl WashoutPriorConfig {
    /// Whether the MPC has a prior whose plan continues with the washout's after the `Nc` moves
    /// (`lambda > 0` and `tail = "washout"`).
    pub fn has_washout_tail(&self) -> bool {
        self.lambda > 0.0 && self.tail == PriorTail::Washout
    }

    /// Check λ and the washout (errors name `washout_prior.lambda` /
    /// `washout_prior.washout.<field>`), against the configuration's `scaling` and `channel`.
    pub(crate) fn validate(&self, scaling: &Scaling, channel: Channel) -> Result<(), CueingError> {
        let l = self.lambda;
        if !(l.is_finite() && (0.0..=MAX_LAMBDA).contains(&l)) {
            return Err(field_err(
                "washout_prior.lambda",
                l,
                &format!("must be finite and in [0, {MAX_LAMBDA:e}] (0 = no prior)"),
            ));
        }
        let prefix = |e: CueingError| match e {
            CueingError::InvalidConfig {
                field,
                value,
                reason,
            } => CueingError::InvalidConfig {
                field: format!("washout_prior.washout.{field}"),
                value,
                reason,
            },
            e => e,
        };
        self.washout.validate().map_err(prefix)?;
        if l == 0.0 && self.tail == PriorTail::Washout {
            return Err(field_err(
                "washout_prior.tail",
                "washout",
                "needs a washout prior, washout_prior.lambda > 0 (or tail = \"held\")",
            ));
        }
        if l == 0.0 {
            // No prior: the washout is never built, its scaling and channel do not matter.
            return Ok(());
        }
        let w = &self.washout;
        for (f, mine, theirs) in [
            (
                "washout_prior.washout.scaling.translational",
                w.scaling.translational,
                scaling.translational,
            ),
            (
                "washout_prior.washout.scaling.rotational",
                w.scaling.rotational,
                scaling.rotational,
            ),
        ] {
            if mine != theirs {
                return Err(field_err(
                    f,
                    mine,
                    &format!("must equal the configuration's scaling ({theirs})"),
                ));
            }
        }
        if w.channel != channel {
            return Err(field_err(
                "washout_prior.washout.channel",
                w.channel,
                &format!("must be the configuration's channel ({channel})"),
            ));
        }
        Ok(())
    }
}
