//! Configuration of the MPC-based motion cueing algorithm, read from TOML through serde and
//! validated into a [`ValidatedConfig`] (the linfa `Params → validated params` pattern): a
//! platform ([`PlatformConfig`] → [`ValidatedPlatform`]) plus the MPC's settings
//! ([`MpcSettings`]), in one flat file.
//!
//! Every field has a default, so an empty file is the default configuration, the preset
//! `presets/default.toml` ([`DEFAULT_PRESET`]): Table I's positions with the certified rates, the
//! paper's scale factors (0.2 translational, 0.5 rotational), `dt = 0.01 s`, the BOA horizons
//! `(Np, Nc) = (570, 18)` and the tuned predictor and weights.
//!
//! ```
//! use mca_cueing::CueingConfig;
//! let cfg: CueingConfig = toml::from_str("np = 300\nnc = 3\n[limits]\ntranslation_max = 0.2\n").unwrap();
//! let v = cfg.validate().unwrap();
//! assert_eq!((v.np(), v.nc()), (300, 3));
//! // Unknown fields are rejected, naming the field:
//! assert!(CueingConfig::from_toml_str("np = 300\nnp_typo = 1\n").is_err());
//! // So are horizons with Nc > Np:
//! let bad: CueingConfig = toml::from_str("np = 3\nnc = 5\n").unwrap();
//! assert!(bad.validate().is_err());
//! ```

mod horizons;
mod platform;
mod washout;
mod weights;

pub use horizons::{HorizonsFault, parse_horizons};
pub use platform::{
    ACTUATOR_RATES, CanalPreset, Limits, MAX_SCALING, OtolithPreset, PlatformConfig, Scaling,
    ValidatedPlatform, VestibularConfig, channel_limits, channel_platform,
};
pub use weights::{MAX_WEIGHT, Weights};

pub use washout::{
    DEFAULT_TILT_RATE_MAX, InputLimits, MAX_LAMBDA, PriorTail, RotationalHighPass,
    TiltCoordination, TranslationalHighPass, ValidatedWashout, WashoutConfig, WashoutPriorConfig,
};

use crate::channel::{Channel, PerChannel};
use crate::error::{CueingError, field_err};
use crate::plausibility::Plausibility;
use serde::{Deserialize, Serialize};

/// What a one-channel configuration option takes ([`CueingError::SixDofConfigGiven`]'s hint).
pub const ONE_CHANNEL: &str = "one channel's configuration (e.g. the fields of the [longitudinal] \
                               table without its header)";
/// What a washout configuration option takes ([`CueingError::SixDofConfigGiven`]'s hint).
pub const A_WASHOUT: &str = "a washout configuration (one table of washout parameters)";

/// The channel table a TOML parse error complains about (`unknown field `lateral``): the file
/// is then a 6-DoF configuration.
pub fn six_dof_table(e: &CueingError) -> Option<Channel> {
    let CueingError::ConfigParse(m) = e else {
        return None;
    };
    Channel::ALL
        .into_iter()
        .find(|c| m.contains(&format!("unknown field `{}`", c.name())))
}

/// Check the horizon overrides `np`, `nc` (`--np`, `--nc`) against each other and against the
/// horizons `config` of the configuration they override (`of`, e.g. "the default
/// configuration"): a zero horizon, or a control horizon above the prediction horizon once
/// they are applied, is [`CueingError::HorizonFlags`], whose message names the flag.
pub fn check_horizon_flags(
    np: Option<usize>,
    nc: Option<usize>,
    config: (usize, usize),
    of: &str,
) -> Result<(), CueingError> {
    let zero = np == Some(0) || nc == Some(0);
    let given = np.is_some() || nc.is_some();
    if zero || (given && nc.unwrap_or(config.1) > np.unwrap_or(config.0)) {
        return Err(CueingError::HorizonFlags {
            np,
            nc,
            config_np: config.0,
            config_nc: config.1,
            of: of.to_string(),
        });
    }
    Ok(())
}

/// A one-channel configuration from `path` (`--config`, read by [`CueingConfig::read`]) or the
/// default, with the command-line overrides set, validated: the horizons `np`, `nc` (checked
/// first by [`check_horizon_flags`] against the file's), the QP backend `solver` and the
/// reference mode `reference`, which turns off what it does not define, said through `note`.
pub fn build_config(
    path: Option<&std::path::Path>,
    (np, nc): (Option<usize>, Option<usize>),
    solver: Option<SolverKind>,
    reference: Option<ReferenceMode>,
    note: &mut dyn FnMut(String),
) -> Result<ValidatedConfig, CueingError> {
    let mut cfg = match path {
        Some(p) => CueingConfig::read(p)?,
        None => CueingConfig::default(),
    };
    let of = path.map_or("the default configuration".into(), |p| {
        format!("--config {}", p.display())
    });
    check_horizon_flags(np, nc, (cfg.np, cfg.nc), &of)?;
    cfg.np = np.unwrap_or(cfg.np);
    cfg.nc = nc.unwrap_or(cfg.nc);
    cfg.solver = solver.unwrap_or(cfg.solver);
    if let Some(r) = reference {
        let (with, off) = cfg.with_reference(r);
        if !off.is_empty() {
            note(format!(
                "note: --reference {}: {} turned off (not defined for this reference mode)",
                with.reference.as_str(),
                off.join(", ")
            ));
        }
        cfg = with;
    }
    cfg.validate()
}

/// `e`, a 6-DoF configuration's parse error, as [`CueingError::SixDofConfigGiven`] (`path`,
/// `takes`); any other error unchanged.
pub(crate) fn six_dof_given(
    e: CueingError,
    path: &std::path::Path,
    takes: &'static str,
) -> CueingError {
    match six_dof_table(&e) {
        Some(c) => CueingError::SixDofConfigGiven {
            path: path.display().to_string(),
            table: c.name().to_string(),
            parse: Box::new(e),
            takes,
        },
        None => e,
    }
}

/// How the future reference over the prediction horizon is formed (docs/model.md §4).
///
/// With feature `clap` it is a `clap::ValueEnum` (`mca --reference`; each value's help is the
/// short text given in its `value(help)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ReferenceMode {
    /// Hold the current reference over the horizon (causal; what a live simulator can do).
    #[default]
    #[cfg_attr(
        feature = "clap",
        value(help = "Hold the current reference over the horizon (causal; the paper's reading)")
    )]
    Constant,
    /// Read the future reference from the recording (offline only; the upper bound of what a
    /// causal predictor can reach).
    #[cfg_attr(
        feature = "clap",
        value(help = "Read the future reference from the recording (offline)")
    )]
    Preview,
    /// Let the held reference decay to zero with time constant `decay_tau`:
    /// `r(k+i) = r_k·e^{−i·dt/τ}` (causal). The usual way to let an MPC use the surge stroke
    /// for onset cues instead of treating every onset as a sustained demand.
    #[cfg_attr(
        feature = "clap",
        value(
            help = "Let the held reference decay to zero with the configuration's `decay_tau` (causal)"
        )
    )]
    Decay,
    /// As `Decay`, but the decay starts one sample ahead: from the reference at `t_{k+1}` if
    /// the current vehicle sample is held (`r̂_{k+1|k}`, the reference filters advanced by sample
    /// `k`), `r(k+i) = r̂_{k+1|k}·e^{−(i−1)·dt/τ}` (causal). `Decay` predicts from `r_k`, which does
    /// not yet feel sample `k` (the otolith is strictly proper), so its first predicted value
    /// lags the vehicle by one sample — irrelevant for slow specific forces, decisive for a road
    /// bump of a few samples (the vertical channel, docs/six-dof.md).
    #[serde(rename = "decay-next")]
    #[cfg_attr(
        feature = "clap",
        value(
            help = "As `decay`, from the reference one sample ahead with the current sample held (causal; for sharp inputs such as road bumps; the default configuration's)"
        )
    )]
    DecayNext,
    /// Hold the scaled *vehicle* signals and propagate them through the vestibular models from
    /// the reference filters' current states: what the otolith and canal will feel if the
    /// vehicle's specific force and pitch rate persist (causal).
    #[cfg_attr(
        feature = "clap",
        value(
            help = "Hold the scaled vehicle signals and propagate them through the vestibular models (causal)"
        )
    )]
    Vehicle,
}

impl ReferenceMode {
    /// `"constant"`, `"preview"`, `"decay"`, `"decay-next"` or `"vehicle"`.
    pub fn as_str(self) -> &'static str {
        match self {
            ReferenceMode::Constant => "constant",
            ReferenceMode::Preview => "preview",
            ReferenceMode::Decay => "decay",
            ReferenceMode::DecayNext => "decay-next",
            ReferenceMode::Vehicle => "vehicle",
        }
    }

    /// Whether the mode is a decay predictor (`"decay"`, `"decay-next"`): the modes with the
    /// excess and frequency splits.
    pub fn is_decay(self) -> bool {
        matches!(self, ReferenceMode::Decay | ReferenceMode::DecayNext)
    }
}

/// How an MPC with the tilt split (`limits.tilt_rate_max`) bounds the changes of its two
/// pitch-rate inputs, the tilt `ω_tilt` and the rotation `ω_rot`, whose sum is the platform's
/// pitch rate and whose sum's change per step is bounded by the pitch-acceleration limit
/// `alpha_max·dt` (`tilt_acceleration` in TOML).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum TiltAcceleration {
    /// A box on each input's change: the tilt's at most `min(2·tilt_rate_max, alpha_max·dt/2)`,
    /// the rotation's the rest of `alpha_max·dt` — inside the limit, but a change of the total
    /// rate carried by one input alone gets only its part (the default, the tuned presets').
    #[default]
    Split,
    /// One row per move on the sum, `|Δω_tilt + Δω_rot| ≤ alpha_max·dt` (exactly the
    /// platform's limit), with the tilt's change at most `min(2·tilt_rate_max, alpha_max·dt)`
    /// and the rotation's at most `alpha_max·dt` plus that: every command the platform can
    /// follow, among them every classical washout's (its tilt and rotation share the limit).
    Shared,
}

/// Which QP backend solves the condensed problem (`solver = "native"` or `"clarabel"`): the
/// solver choice of `mca-mpc`, which owns the solvers.
pub use mca_mpc::SolverKind;

/// An optional number in TOML whose absence has a keyword (TOML has no null, and a missing
/// field takes the default, which may be `Some`): `keyword_option!(module, "field", "keyword")`.
macro_rules! keyword_option {
    ($module:ident, $field:literal, $keyword:literal) => {
        mod $module {
            use serde::{Deserialize, Deserializer, Serializer, de::Error};

            pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
                match v {
                    Some(x) => s.serialize_f64(*x),
                    None => s.serialize_str($keyword),
                }
            }

            pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
                #[derive(Deserialize)]
                #[serde(untagged)]
                enum Value {
                    Number(f64),
                    Text(String),
                }
                match Value::deserialize(d)? {
                    Value::Number(x) => Ok(Some(x)),
                    Value::Text(t) if t == $keyword => Ok(None),
                    Value::Text(t) => Err(D::Error::custom(format!(
                        "{}: expected a number or \"{}\", found \"{t}\"",
                        $field, $keyword
                    ))),
                }
            }
        }
    };
}

// `limits.tilt_rate_max`: a rate (rad/s) or "off" (no tilt split).
keyword_option!(tilt_rate_serde, "limits.tilt_rate_max", "off");
// `decay_tau_w`: a time constant (s) or "same" (= decay_tau).
keyword_option!(decay_tau_w_serde, "decay_tau_w", "same");
// `rotation_target_tau`: a time constant (s) or "off" (the MPC tracks the reference as it is).
keyword_option!(rotation_target_serde, "rotation_target_tau", "off");
// `excess_above`: a sensed specific force (m/s²) or "off" (no excess split).
keyword_option!(excess_above_serde, "excess_above", "off");
// `transient_hz`: a cut-off frequency (Hz) or "off" (no frequency split).
keyword_option!(transient_hz_serde, "transient_hz", "off");

/// The longitudinal default, `presets/default.toml` ([`CueingConfig::default`]).
pub const DEFAULT_PRESET: &str = include_str!("../../presets/default.toml");

/// The paper's controller, `presets/paper.toml` ([`CueingConfig::paper`]).
pub const PAPER_PRESET: &str = include_str!("../../presets/paper.toml");

/// The 6-DoF default, `presets/six-dof.toml` ([`crate::sixdof::SixDofConfig::default`]).
pub const SIX_DOF_PRESET: &str = include_str!("../../presets/six-dof.toml");

/// The channel tables of [`SIX_DOF_PRESET`], parsed once: each table is a complete
/// [`CueingConfig`] (a test checks it), read as it is (no merge onto any other default); its
/// washout prior's washout is its channel's.
pub(crate) fn six_dof_channel_presets() -> &'static PerChannel<CueingConfig> {
    static PRESET: std::sync::LazyLock<PerChannel<CueingConfig>> = std::sync::LazyLock::new(|| {
        // A preset is part of the crate, checked by its tests: not an input.
        let fail = |e: &dyn std::fmt::Display| -> ! { panic!("presets/six-dof.toml: {e}") };
        let mut root: toml::Table = toml::from_str(SIX_DOF_PRESET).unwrap_or_else(|e| fail(&e));
        PerChannel::new(|c| {
            let table = root
                .remove(c.name())
                .unwrap_or_else(|| fail(&format!("no [{c}]")));
            let mut cfg: CueingConfig = table.try_into().unwrap_or_else(|e| fail(&e));
            cfg.washout_prior.washout.channel = c;
            cfg
        })
    });
    &PRESET
}

/// A preset, parsed once. A preset gives every field (`tests/cueing/presets.rs` checks it), so reading
/// it never calls the per-field defaults ([`mod@dflt`]) that read the longitudinal default.
fn preset(name: &str, text: &str) -> CueingConfig {
    match toml::from_str(text) {
        Ok(c) => c,
        // A preset is part of the crate, checked by its tests: not an input.
        Err(e) => panic!("presets/{name}: {e}"),
    }
}

fn default_preset() -> &'static CueingConfig {
    static DEFAULT: std::sync::LazyLock<CueingConfig> =
        std::sync::LazyLock::new(|| preset("default.toml", DEFAULT_PRESET));
    &DEFAULT
}

fn paper_preset() -> &'static CueingConfig {
    static PAPER: std::sync::LazyLock<CueingConfig> =
        std::sync::LazyLock::new(|| preset("paper.toml", PAPER_PRESET));
    &PAPER
}

/// Serde's defaults of the fields of [`CueingConfig`], [`Limits`] and [`Weights`]: the field of
/// the longitudinal default ([`DEFAULT_PRESET`]). Per field, not per struct (serde calls a
/// struct's default before it reads any field, a field's only when the field is missing), so
/// that reading the preset itself, which gives every field, never needs them.
mod dflt {
    use super::*;
    macro_rules! preset_fields {
        ($($name:ident: $ty:ty = $($path:ident).+;)*) => {
            $(pub(super) fn $name() -> $ty {
                default_preset().$($path).+
            })*
        };
    }
    preset_fields! {
        channel: Channel = channel;
        dt: f64 = dt;
        np: usize = np;
        nc: usize = nc;
        reference: ReferenceMode = reference;
        decay_tau: f64 = decay_tau;
        decay_tau_w: Option<f64> = decay_tau_w;
        rotation_target_tau: Option<f64> = rotation_target_tau;
        excess_above: Option<f64> = excess_above;
        excess_tau: f64 = excess_tau;
        transient_hz: Option<f64> = transient_hz;
        solver: SolverKind = solver;
        scaling: Scaling = scaling;
        vestibular: VestibularConfig = vestibular;
        limits: Limits = limits;
        weights: Weights = weights;
        plausible: Plausibility = plausible;
        limits_translation_max: f64 = limits.translation_max;
        limits_velocity_max: f64 = limits.velocity_max;
        limits_acceleration_max: f64 = limits.acceleration_max;
        limits_rotation_max: f64 = limits.rotation_max;
        limits_rotation_rate_max: f64 = limits.rotation_rate_max;
        limits_rotation_acceleration_max: f64 = limits.rotation_acceleration_max;
        limits_tilt_rate_max: Option<f64> = limits.tilt_rate_max;
        limits_plan_margin: f64 = limits.plan_margin;
        weights_f_hat: f64 = weights.f_hat;
        weights_w_hat: f64 = weights.w_hat;
        weights_translation: f64 = weights.translation;
        weights_velocity: f64 = weights.velocity;
        weights_rotation: f64 = weights.rotation;
        weights_acceleration: f64 = weights.acceleration;
        weights_rotation_rate: f64 = weights.rotation_rate;
        weights_d_acceleration: f64 = weights.d_acceleration;
        weights_d_rotation_rate: f64 = weights.d_rotation_rate;
        weights_slack: f64 = weights.slack;
        weights_w_tilt: f64 = weights.w_tilt;
        weights_dw_tilt: f64 = weights.dw_tilt;
        weights_w_rot: f64 = weights.w_rot;
    }
}

/// The raw configuration as read from TOML: a platform ([`PlatformConfig`]: `channel`, `dt`,
/// `scaling`, `vestibular`, `limits`, `plausible`) and the MPC's settings ([`MpcSettings`]: the
/// rest), in one flat file. A missing field takes the longitudinal default's
/// ([`CueingConfig::default`], `presets/default.toml`; the washout prior's is λ = 0); unknown
/// fields are an error. Call [`CueingConfig::validate`] before use.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CueingConfig {
    /// The channel this configuration cues ([`crate::channel`]): `"longitudinal"` (default;
    /// surge and pitch, the paper's), `"lateral"` (sway and roll), `"vertical"` (heave) or
    /// `"yaw"`. It selects the per-axis vestibular models and the tilt gain; the limits and
    /// weights are read in the channel frame (`translation…` = the channel's translation,
    /// `rotation…` = its rotation).
    #[serde(default = "dflt::channel")]
    pub channel: Channel,
    /// Sample time (s). Default 0.01 (100 Hz).
    #[serde(default = "dflt::dt")]
    pub dt: f64,
    /// Prediction horizon `Np` (steps). Default 570 (the paper's BOA result).
    #[serde(default = "dflt::np")]
    pub np: usize,
    /// Control horizon `Nc` (steps, `1 ≤ Nc ≤ Np`). Default 18.
    #[serde(default = "dflt::nc")]
    pub nc: usize,
    /// Reference over the horizon: `"constant"` (the paper's), `"preview"`, `"decay"`,
    /// `"decay-next"` (the default) or `"vehicle"` ([`ReferenceMode`]).
    #[serde(default = "dflt::reference")]
    pub reference: ReferenceMode,
    /// Time constant of the `"decay"`/`"decay-next"` reference's specific force (s), in (0, 1e6]. Default
    /// the longitudinal default's (the paper's controller: 1.0, unused with its constant reference).
    #[serde(default = "dflt::decay_tau")]
    pub decay_tau: f64,
    /// Time constant of the `"decay"`/`"decay-next"` reference's rotation rate (s), in (0, 1e6]; absent = the same
    /// as `decay_tau`. Vehicle pitch rates are short (bumps, pitching on braking), specific
    /// forces are often sustained: a short `decay_tau_w` with a long `decay_tau` predicts both.
    /// `"same"` in TOML (`None`) = `decay_tau`.
    #[serde(with = "decay_tau_w_serde")]
    #[serde(default = "dflt::decay_tau_w")]
    pub decay_tau_w: Option<f64>,
    /// The MPC's specific-force target for the vehicle rotation `ρ` it renders (pitch θ on the
    /// longitudinal channel, roll on the lateral one; s, in (0, 1e6]; `"off"` in TOML = `None`,
    /// the paper's; older key `pitch_target_tau`). The rotation is pre-scaled by `s_r`, the
    /// specific force by `s_t`, so a faithfully rendered vehicle rotation `ρ` tilts the
    /// platform's gravity vector by `s_r·ρ` where the reference expects `s_t·ρ`. With a time
    /// constant `τ` the MPC tracks `f̂_ref + Otolith{(s_r − s_t)·g_c·HP_τ(ρ^veh)}` instead of
    /// `f̂_ref`: rotation faster than `τ` (road bumps) keeps its gravity component, slow rotation
    /// (grades, banked roads) is still rendered at `s_t`. No effect on the channels without tilt
    /// (`g_c = 0`). The metrics always judge by `f̂_ref` (docs/model.md §4). Not with
    /// `reference = "vehicle"` ([`crate::reference::PitchTarget`]).
    #[serde(with = "rotation_target_serde", alias = "pitch_target_tau")]
    #[serde(default = "dflt::rotation_target_tau")]
    pub rotation_target_tau: Option<f64>,
    /// The `"decay"`/`"decay-next"` predictor's **excess split** (m/s² of sensed specific force,
    /// in (0, 100]; `"off"` in TOML = `None`, [`CueingConfig::paper`]'s). The
    /// predicted specific force becomes `clamp(r, ±a)·e^{−t/τ} + (r − clamp(r, ±a))·e^{−t/τ_x}`
    /// (`a = excess_above`, `τ = decay_tau`, `τ_x = excess_tau`): the part of the reference
    /// beyond what the platform is to sustain by tilt is predicted to pass, so the MPC renders
    /// its onset with the surge stroke instead of planning the stroke for a demand it can never
    /// hold (a hard stop, a hard launch). Needs `reference = "decay"` or `"decay-next"`.
    #[serde(with = "excess_above_serde")]
    #[serde(default = "dflt::excess_above")]
    pub excess_above: Option<f64>,
    /// Time constant (s, in (0, 1e6]) of the excess's decay ([`CueingConfig::excess_above`],
    /// [`CueingConfig::transient_hz`]). Used only with `excess_above` or `transient_hz`.
    #[serde(default = "dflt::excess_tau")]
    pub excess_tau: f64,
    /// The `"decay"`/`"decay-next"` predictor's **frequency split** (Hz, in (0, 1/(2·dt))];
    /// `"off"` in TOML = `None`, the default): the predicted specific force holds (decays with
    /// `decay_tau`) only the first-order low-pass `r̄` of the reference at this cut-off, and
    /// predicts the rest `r − r̄` — road, ride and powertrain vibration, sensor noise — to pass
    /// with `excess_tau`, in the excess state: `r̄·e^{−t/τ} + (r − r̄)·e^{−t/τ_x}` (with
    /// `excess_above` too: `clamp(r̄, ±a)` is held). A vibration is then rendered by the
    /// translation while it lasts instead of being planned for as a sustained demand (which
    /// the MPC would meet by tilting: a false cue). Needs `reference = "decay"` or
    /// `"decay-next"`.
    #[serde(with = "transient_hz_serde")]
    #[serde(default = "dflt::transient_hz")]
    pub transient_hz: Option<f64>,
    /// How the tilt and rotation inputs of the tilt split share the pitch-acceleration limit:
    /// `"split"` (default) or `"shared"` ([`TiltAcceleration`]); not written while it is the
    /// default. Used only with `limits.tilt_rate_max`.
    #[serde(default, skip_serializing_if = "is_split")]
    pub tilt_acceleration: TiltAcceleration,
    /// QP backend: `"native"` (default) or `"clarabel"`.
    #[serde(default = "dflt::solver")]
    pub solver: SolverKind,
    /// Vehicle-signal pre-scaling.
    #[serde(default = "dflt::scaling")]
    pub scaling: Scaling,
    /// Vestibular model presets.
    #[serde(default = "dflt::vestibular")]
    pub vestibular: VestibularConfig,
    /// Workspace limits (Table I).
    #[serde(default = "dflt::limits")]
    pub limits: Limits,
    /// MPC cost weights.
    #[serde(default = "dflt::weights")]
    pub weights: Weights,
    /// Bounds of a physically plausible vehicle sample (the plausibility guard,
    /// [`crate::envelope`]).
    #[serde(default = "dflt::plausible")]
    pub plausible: Plausibility,
    /// The **washout prior** (`[washout_prior]`, [`crate::prior`]): `lambda = λ` weighs a cost
    /// term pulling the MPC's inputs towards what `washout` would command on the same samples.
    /// Default `λ = 0` (no prior: the MPC as without the option); not written by
    /// [`CueingConfig::to_toml_string`] while it is the default.
    #[serde(default, skip_serializing_if = "crate::config::is_default_prior")]
    pub washout_prior: WashoutPriorConfig,
}

/// The **MPC's settings**, apart from the platform ([`PlatformConfig`]): horizons, the reference
/// predictor and its options, the QP backend, the cost weights and the washout prior. The fields
/// mean what the [`CueingConfig`] fields of the same names mean.
#[derive(Clone, Debug, PartialEq)]
#[allow(missing_docs, reason = "the fields are documented on CueingConfig")]
pub struct MpcSettings {
    pub np: usize,
    pub nc: usize,
    pub reference: ReferenceMode,
    pub decay_tau: f64,
    pub decay_tau_w: Option<f64>,
    pub rotation_target_tau: Option<f64>,
    pub excess_above: Option<f64>,
    pub excess_tau: f64,
    pub transient_hz: Option<f64>,
    pub tilt_acceleration: TiltAcceleration,
    pub solver: SolverKind,
    pub weights: Weights,
    pub washout_prior: WashoutPriorConfig,
}

impl CueingConfig {
    /// The configuration of an MPC with `settings` on `platform`.
    pub fn from_parts(platform: PlatformConfig, settings: MpcSettings) -> Self {
        let PlatformConfig {
            channel,
            dt,
            scaling,
            vestibular,
            limits,
            plausible,
        } = platform;
        let MpcSettings {
            np,
            nc,
            reference,
            decay_tau,
            decay_tau_w,
            rotation_target_tau,
            excess_above,
            excess_tau,
            transient_hz,
            tilt_acceleration,
            solver,
            weights,
            washout_prior,
        } = settings;
        Self {
            channel,
            dt,
            np,
            nc,
            reference,
            decay_tau,
            decay_tau_w,
            rotation_target_tau,
            excess_above,
            excess_tau,
            transient_hz,
            tilt_acceleration,
            solver,
            scaling,
            vestibular,
            limits,
            weights,
            plausible,
            washout_prior,
        }
    }

    /// The platform part ([`PlatformConfig`]).
    pub fn platform(&self) -> PlatformConfig {
        PlatformConfig {
            channel: self.channel,
            dt: self.dt,
            scaling: self.scaling,
            vestibular: self.vestibular,
            limits: self.limits,
            plausible: self.plausible,
        }
    }

    /// The MPC settings part ([`MpcSettings`]).
    pub fn mpc(&self) -> MpcSettings {
        MpcSettings {
            np: self.np,
            nc: self.nc,
            reference: self.reference,
            decay_tau: self.decay_tau,
            decay_tau_w: self.decay_tau_w,
            rotation_target_tau: self.rotation_target_tau,
            excess_above: self.excess_above,
            excess_tau: self.excess_tau,
            transient_hz: self.transient_hz,
            tilt_acceleration: self.tilt_acceleration,
            solver: self.solver,
            weights: self.weights,
            washout_prior: self.washout_prior.clone(),
        }
    }

    /// Split into the platform and the MPC settings ([`CueingConfig::from_parts`] joins them).
    pub fn into_parts(self) -> (PlatformConfig, MpcSettings) {
        (self.platform(), self.mpc())
    }
}

/// Whether the tilt inputs share the pitch-acceleration limit the default way (`"split"`).
fn is_split(t: &TiltAcceleration) -> bool {
    *t == TiltAcceleration::Split
}

/// Whether a washout prior is the default one (λ = 0, the default washout on any channel: a
/// 6-DoF channel's default prior is its own channel's washout, [`crate::sixdof::channel_default`]).
pub(crate) fn is_default_prior(p: &WashoutPriorConfig) -> bool {
    let mut d = WashoutPriorConfig::default();
    d.washout.channel = p.washout.channel;
    *p == d
}

impl CueingConfig {
    /// The paper's controller as the study runs it (`mca study`, `mca tune --tune
    /// paper-horizons`): `(Np, Nc) = (570, 18)`, the constant (hold) reference, Table I
    /// ([`Limits::paper`]), the fixed study weights ([`Weights::paper`]).
    pub fn paper() -> Self {
        paper_preset().clone()
    }
}

/// The longitudinal default, [`DEFAULT_PRESET`] (`presets/default.toml`): the MPC tuned for
/// perceptual fidelity on library v2's training drives (docs/fidelity.md §2): `(Np, Nc) = (570,
/// 18)`, the causal `decay-next` predictor with the frequency split, the excess split, the rotation
/// target, the perception-aware tilt split and the tuned weights — the GA's best (seed 7 of four)
/// on the training drives' longitudinal columns with the minimax objective, chosen on the
/// validation drives. What `mca simulate`, `compare` and `tune` run without
/// `--config` or `--channel`, and nothing else: the washout's closed loop is
/// [`PlatformConfig::longitudinal`], the 6-DoF channels are `presets/six-dof.toml`.
/// [`CueingConfig::paper`] is the study's controller.
impl Default for CueingConfig {
    fn default() -> Self {
        default_preset().clone()
    }
}

/// A configuration that passed [`CueingConfig::validate`]: its validated platform and its
/// MPC settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidatedConfig {
    platform: ValidatedPlatform,
    inner: CueingConfig,
}

/// The older keys of a one-channel configuration ([`CueingConfig`]) that are read as the
/// channel-neutral fields named beside them, as dotted paths `(old, field)`: the longitudinal
/// names of the channel-frame limits, weights, rotation target and plausibility bounds. Serde reads each old key as
/// an alias of its field; a table giving both keys of one field is refused (`duplicate field`).
pub const OLD_KEYS: [(&str, &str); 17] = [
    ("pitch_target_tau", "rotation_target_tau"),
    ("limits.x_max", "limits.translation_max"),
    ("limits.v_max", "limits.velocity_max"),
    ("limits.a_max", "limits.acceleration_max"),
    ("limits.theta_max", "limits.rotation_max"),
    ("limits.w_max", "limits.rotation_rate_max"),
    ("limits.alpha_max", "limits.rotation_acceleration_max"),
    ("weights.x", "weights.translation"),
    ("weights.v", "weights.velocity"),
    ("weights.theta", "weights.rotation"),
    ("weights.a_x", "weights.acceleration"),
    ("weights.w_pitch", "weights.rotation_rate"),
    ("weights.da_x", "weights.d_acceleration"),
    ("weights.dw_pitch", "weights.d_rotation_rate"),
    ("plausible.a_max", "plausible.acceleration_max"),
    ("plausible.w_max", "plausible.rotation_rate_max"),
    ("plausible.theta_max", "plausible.tilt_max"),
];

/// The field a configuration path names: `path` itself, or the field of an older key
/// ([`OLD_KEYS`]), e.g. `"weights.w_pitch"` → `"weights.rotation_rate"`.
pub fn current_key(path: &str) -> &str {
    OLD_KEYS
        .iter()
        .find(|(old, _)| *old == path)
        .map_or(path, |(_, new)| new)
}

/// Give the older keys ([`OLD_KEYS`]) of a one-channel configuration's TOML table their fields'
/// names, where the table does not also give the field's own key (then both stay, and reading
/// the table refuses the pair as a duplicate field); the washout prior's washout shares the
/// plausibility table's struct, and its `[plausible]` keys are renamed too.
pub(crate) fn rename_old_keys(table: &mut toml::Table) {
    let prior_washout = table
        .get_mut("washout_prior")
        .and_then(|p| p.get_mut("washout"))
        .and_then(|w| w.as_table_mut());
    if let Some(w) = prior_washout {
        let mut plausible = toml::Table::new();
        if let Some(p) = w.remove("plausible") {
            plausible.insert("plausible".to_string(), p);
        }
        rename_keys(&mut plausible, |old| old.starts_with("plausible."));
        w.extend(plausible);
    }
    rename_keys(table, |_| true);
}

/// [`rename_old_keys`] of the pairs of [`OLD_KEYS`] whose old key `which` selects.
fn rename_keys(table: &mut toml::Table, which: impl Fn(&str) -> bool) {
    for (old, new) in OLD_KEYS.into_iter().filter(|(old, _)| which(old)) {
        let (section, old_key, new_key) = match (old.split_once('.'), new.split_once('.')) {
            (Some((s, o)), Some((_, n))) => (Some(s), o, n),
            _ => (None, old, new),
        };
        let t = match section {
            Some(s) => match table.get_mut(s) {
                Some(toml::Value::Table(t)) => t,
                _ => continue,
            },
            None => &mut *table,
        };
        if !t.contains_key(new_key) {
            if let Some(v) = t.remove(old_key) {
                t.insert(new_key.to_string(), v);
            }
        }
    }
}

/// Parse TOML text into a configuration struct (unknown fields are an error naming the field).
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, CueingError> {
    toml::from_str(text).map_err(|e| CueingError::ConfigParse(e.to_string()))
}

/// Read and parse a TOML file; a parse error is prefixed with the file's path.
pub(crate) fn read_toml<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
) -> Result<T, CueingError> {
    let cap = crate::input::max_input_bytes(crate::input::MAX_CONFIG_BYTES);
    let text = crate::input::read_bounded_string(path, "configuration", cap)?;
    parse_toml(&text).map_err(|e| match e {
        CueingError::ConfigParse(m) => CueingError::ConfigParse(format!("{}: {m}", path.display())),
        e => e,
    })
}

impl CueingConfig {
    /// The same configuration with another reference mode, without the options that mode does
    /// not have: the excess and frequency splits (`excess_above`, `transient_hz`) exist only for
    /// `"decay"` and `"decay-next"`, the rotation target (`rotation_target_tau`) not for `"vehicle"`. Returns the names of the
    /// options it turned off (for a caller to report), e.g. `mca simulate --reference vehicle` on
    /// the default.
    ///
    /// ```
    /// use mca_cueing::{CueingConfig, ReferenceMode};
    /// let (c, off) = CueingConfig::default().with_reference(ReferenceMode::Vehicle);
    /// assert_eq!(off, ["excess_above", "transient_hz", "rotation_target_tau"]);
    /// assert!(c.validate().is_ok());
    /// ```
    pub fn with_reference(mut self, mode: ReferenceMode) -> (Self, Vec<&'static str>) {
        let mut off = Vec::new();
        self.reference = mode;
        if self.excess_above.is_some() && !mode.is_decay() {
            self.excess_above = None;
            off.push("excess_above");
        }
        if self.transient_hz.is_some() && !mode.is_decay() {
            self.transient_hz = None;
            off.push("transient_hz");
        }
        if self.rotation_target_tau.is_some() && mode == ReferenceMode::Vehicle {
            self.rotation_target_tau = None;
            off.push("rotation_target_tau");
        }
        (self, off)
    }

    /// Parse TOML text (unknown fields are an error naming the field).
    pub fn from_toml_str(text: &str) -> Result<Self, CueingError> {
        parse_toml(text)
    }

    /// Read and parse a TOML file.
    pub fn from_toml_path(path: impl AsRef<std::path::Path>) -> Result<Self, CueingError> {
        read_toml(path.as_ref())
    }

    /// Read a one-channel configuration file (`mca --config`): as [`CueingConfig::from_toml_path`],
    /// but a 6-DoF configuration is refused with [`CueingError::SixDofConfigGiven`], whose hint
    /// says where such a file is read ([`crate::sixdof::read_channel_config`] reads one of its
    /// tables instead).
    pub fn read(path: &std::path::Path) -> Result<Self, CueingError> {
        Self::from_toml_path(path).map_err(|e| six_dof_given(e, path, ONE_CHANNEL))
    }

    /// Serialise to TOML (e.g. to write out the defaults as a template).
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Check every field, and certify the limits against the midsize hexapod
    /// ([`CueingConfig::validate_for`]); the error names the first bad field.
    pub fn validate(&self) -> Result<ValidatedConfig, CueingError> {
        self.validate_for(&mca_hexapod::Geometry::midsize(), "midsize")
    }

    /// Check every field, and certify the channel's position, rate and acceleration limits
    /// against the legs of `geometry` (called `geometry_name` in messages;
    /// [`PlatformConfig::validate_for`]): the platform's checks first, then the MPC's.
    pub fn validate_for(
        &self,
        geometry: &mca_hexapod::Geometry,
        geometry_name: &str,
    ) -> Result<ValidatedConfig, CueingError> {
        let platform = self.platform().validate_fields()?;
        self.validate_mpc()?;
        platform.certify(geometry, geometry_name)?;
        Ok(ValidatedConfig {
            platform,
            inner: self.clone(),
        })
    }

    /// Every check of [`CueingConfig::validate_for`] but the certification against the legs
    /// (the 6-DoF configuration certifies its channels together).
    pub(crate) fn validate_fields(&self) -> Result<ValidatedConfig, CueingError> {
        let platform = self.platform().validate_fields()?;
        self.validate_mpc()?;
        Ok(ValidatedConfig {
            platform,
            inner: self.clone(),
        })
    }

    /// The checks of the MPC's settings (with the platform's `dt`, `channel`, `scaling` and
    /// limits they depend on, already checked).
    fn validate_mpc(&self) -> Result<(), CueingError> {
        if self.nc < 1 {
            return Err(field_err("nc", self.nc, "must be ≥ 1"));
        }
        if self.np < 1 {
            return Err(field_err("np", self.np, "must be ≥ 1"));
        }
        if self.nc > self.np {
            return Err(field_err(
                "nc",
                self.nc,
                &format!("the control horizon must not exceed np = {}", self.np),
            ));
        }
        if self.np > 5000 {
            return Err(field_err("np", self.np, "must be ≤ 5000"));
        }
        self.validate_reference()?;
        self.weights.validate(self.limits.tilt_rate_max.is_some())?;
        self.washout_prior.validate(&self.scaling, self.channel)?;
        Ok(())
    }

    /// The checks of the reference predictor's settings: the time constants, and the options
    /// that need a decaying reference.
    fn validate_reference(&self) -> Result<(), CueingError> {
        for (f, t) in [
            ("decay_tau", Some(self.decay_tau)),
            ("decay_tau_w", self.decay_tau_w),
            ("rotation_target_tau", self.rotation_target_tau),
            ("excess_tau", Some(self.excess_tau)),
        ] {
            if let Some(t) = t {
                if !(t.is_finite() && t > 0.0 && t <= 1e6) {
                    return Err(field_err(f, t, "must be in (0, 1e6] s"));
                }
            }
        }
        if let (Some(t), ReferenceMode::Vehicle) = (self.rotation_target_tau, self.reference) {
            return Err(field_err(
                "rotation_target_tau",
                t,
                "does not apply to reference = \"vehicle\" (set it \"off\", or use \"constant\", \
                 \"decay\", \"decay-next\" or \"preview\")",
            ));
        }
        if let Some(a) = self.excess_above {
            if !(a.is_finite() && a > 0.0 && a <= 100.0) {
                return Err(field_err(
                    "excess_above",
                    a,
                    "must be in (0, 100] m/s² (or \"off\")",
                ));
            }
            if !self.reference.is_decay() {
                return Err(field_err(
                    "excess_above",
                    a,
                    "needs reference = \"decay\" or \"decay-next\" (or \"off\")",
                ));
            }
        }
        if let Some(f) = self.transient_hz {
            let nyquist = 0.5 / self.dt;
            if !(f.is_finite() && f > 0.0 && f <= nyquist) {
                return Err(field_err(
                    "transient_hz",
                    f,
                    &format!(
                        "must be in (0, {nyquist}] Hz, below the Nyquist frequency of dt (or \"off\")"
                    ),
                ));
            }
            if !self.reference.is_decay() {
                return Err(field_err(
                    "transient_hz",
                    f,
                    "needs reference = \"decay\" or \"decay-next\" (or \"off\")",
                ));
            }
        }
        if self.tilt_acceleration == TiltAcceleration::Shared && self.limits.tilt_rate_max.is_none()
        {
            return Err(field_err(
                "tilt_acceleration",
                "shared",
                "needs the tilt split, limits.tilt_rate_max (or \"split\")",
            ));
        }
        Ok(())
    }
}

/// A validated MPC configuration is a validated platform plus the MPC's settings: the platform's
/// accessors ([`ValidatedPlatform::dt`], [`ValidatedPlatform::limits`], …) are its own, and a
/// `&ValidatedConfig` is accepted wherever a `&ValidatedPlatform` is (the closed loop, the
/// washout, the OMCT).
impl std::ops::Deref for ValidatedConfig {
    type Target = ValidatedPlatform;
    fn deref(&self) -> &ValidatedPlatform {
        &self.platform
    }
}

impl ValidatedConfig {
    /// The underlying configuration.
    pub fn config(&self) -> &CueingConfig {
        &self.inner
    }
    /// The validated platform (also reached through `Deref`).
    pub fn platform(&self) -> &ValidatedPlatform {
        &self.platform
    }
    /// Prediction horizon.
    pub fn np(&self) -> usize {
        self.inner.np
    }
    /// Control horizon.
    pub fn nc(&self) -> usize {
        self.inner.nc
    }
    /// Cost weights.
    pub fn weights(&self) -> &Weights {
        &self.inner.weights
    }
    /// Reference mode.
    pub fn reference(&self) -> ReferenceMode {
        self.inner.reference
    }
    /// The excess state's level and time constant (`excess_above`, `excess_tau`), if the
    /// predictor has one: the level is `+∞` with only the frequency split (`transient_hz`).
    pub fn excess(&self) -> Option<(f64, f64)> {
        match (self.inner.excess_above, self.inner.transient_hz) {
            (Some(a), _) => Some((a, self.inner.excess_tau)),
            (None, Some(_)) => Some((f64::INFINITY, self.inner.excess_tau)),
            (None, None) => None,
        }
    }
    /// The frequency split's cut-off (`transient_hz`, Hz), if on.
    pub fn transient_hz(&self) -> Option<f64> {
        self.inner.transient_hz
    }
    /// Time constant of the MPC's rotation target (`rotation_target_tau`), if on.
    pub fn rotation_target_tau(&self) -> Option<f64> {
        self.inner.rotation_target_tau
    }
    /// Time constant of the `decay` reference (s).
    pub fn decay_tau(&self) -> f64 {
        self.inner.decay_tau
    }
    /// QP backend.
    pub fn solver(&self) -> SolverKind {
        self.inner.solver
    }
    /// How the tilt split's inputs share the pitch-acceleration limit.
    pub fn tilt_acceleration(&self) -> TiltAcceleration {
        self.inner.tilt_acceleration
    }
    /// A copy with other horizons, validated again.
    pub fn with_horizons(&self, np: usize, nc: usize) -> Result<ValidatedConfig, CueingError> {
        let mut c = self.inner.clone();
        c.np = np;
        c.nc = nc;
        c.validate()
    }
}
