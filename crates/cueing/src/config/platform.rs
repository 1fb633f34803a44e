//! The **platform** a controller drives ([`PlatformConfig`] → [`ValidatedPlatform`]), apart from
//! any algorithm's settings: the channel, the sample time, the pre-scaling of the vehicle signals
//! ([`Scaling`]), the vestibular models ([`VestibularConfig`]), the workspace limits
//! ([`Limits`], certified against the hexapod's legs, [`crate::actuators`]) and the plausibility
//! bounds; the presets' platforms ([`PlatformConfig::longitudinal`], [`channel_platform`]).

use super::{default_preset, dflt, six_dof_channel_presets, tilt_rate_serde};
use crate::actuators::{AxisLimit, Bound};
use crate::channel::Channel;
use crate::error::{CueingError, field_err, num};
use crate::plausibility::Plausibility;
use mca_hexapod::Axis;
use serde::{Deserialize, Serialize};

/// Otolith model preset (vestibular crate; each preset cites its source there).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum OtolithPreset {
    /// The paper's eq. 15.a: `K = 0.4, τL = 5.3, τs = 0.016, τa = 13.2` (default).
    #[default]
    Paper,
    /// Young & Meiry (1968): as the paper but `τs = 0.66 s`.
    YoungMeiry,
    /// Telban & Cardullo (2005), values as commonly quoted (unverified).
    TelbanCardullo,
}

/// Semicircular-canal model preset (vestibular crate).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum CanalPreset {
    /// The paper's eq. 15.b: `τ1 = 5.3, τa = 30` (default).
    #[default]
    Paper,
    /// Reid & Nahon (1985) three-pole pitch canal: `τL = 5.3, τs = 0.1, τa = 30`.
    ReidNahon,
    /// Telban & Cardullo (2005) with a lead term, values as commonly quoted (unverified).
    TelbanCardullo,
}

/// Which vestibular models the plant and the reference use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct VestibularConfig {
    /// Otolith preset: `"paper"` (default), `"young-meiry"`, `"telban-cardullo"`.
    pub otolith: OtolithPreset,
    /// Canal preset: `"paper"` (default), `"reid-nahon"`, `"telban-cardullo"`.
    pub canal: CanalPreset,
}

/// Pre-scaling of the vehicle signals before the vestibular models (paper §IV: 0.2
/// translational, 0.5 rotational).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scaling {
    /// Factor on the vehicle specific force `a + g_c ρ` of the channel (default 0.2).
    pub translational: f64,
    /// Factor on the vehicle rotation rate `ω` of the channel (default 0.5).
    pub rotational: f64,
}

impl Default for Scaling {
    fn default() -> Self {
        Self {
            translational: 0.2,
            rotational: 0.5,
        }
    }
}

/// Workspace limits of one channel of the platform, in its channel frame ([`crate::channel`]:
/// translation `q` with acceleration `a`, rotation `ρ` with rate `ω`), with paper Table I's
/// longitudinal values. All are symmetric bounds `|·| ≤ max`.
///
/// A field missing from a `[limits]` table takes the longitudinal default's
/// ([`CueingConfig::default`](crate::config::CueingConfig::default), `presets/default.toml`).
/// Each field also accepts its older longitudinal key (`x_max`, `v_max`, `a_max`, `theta_max`,
/// `w_max`, `alpha_max`); a table giving both a field's keys is refused (`duplicate field`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Translation of the channel's axis `|q|` (m): surge x, sway y, heave z (none on yaw).
    /// Table I (surge): 0.15.
    #[serde(alias = "x_max", default = "dflt::limits_translation_max")]
    pub translation_max: f64,
    /// Translation velocity `|q̇|` (m/s): surge, sway or heave velocity. Table I (surge): 15
    /// (beyond any hexapod's legs; the presets take [`ACTUATOR_RATES`]).
    #[serde(alias = "v_max", default = "dflt::limits_velocity_max")]
    pub velocity_max: f64,
    /// Translation acceleration command `|a|` (m/s²): `a_x`, `a_y` or `a_z`. Table I (surge): 35.
    #[serde(alias = "a_max", default = "dflt::limits_acceleration_max")]
    pub acceleration_max: f64,
    /// Rotation of the channel `|ρ|` (rad): pitch θ, roll (`ρ = −φ`), yaw ψ (none on vertical). Table I
    /// (pitch): 0.1047 (6°).
    #[serde(alias = "theta_max", default = "dflt::limits_rotation_max")]
    pub rotation_max: f64,
    /// Rotation-rate command `|ω|` (rad/s): pitch, roll or yaw rate. Table I (pitch): 2.35.
    #[serde(alias = "w_max", default = "dflt::limits_rotation_rate_max")]
    pub rotation_rate_max: f64,
    /// Rotation acceleration `|Δω|/dt` (rad/s²), enforced as an input-rate limit. Table I
    /// (pitch): 43.63.
    #[serde(
        alias = "alpha_max",
        default = "dflt::limits_rotation_acceleration_max"
    )]
    pub rotation_acceleration_max: f64,
    /// Optional translation jerk limit `|Δa|/dt` (m/s³; surge, sway or heave jerk), ≥ 1;
    /// absent = no limit (the paper has none, nor has any preset).
    #[serde(default)]
    pub jerk_max: Option<f64>,
    /// Optional **tilt-rate limit** (rad/s): perception-aware tilt. When set, the MPC splits the
    /// platform's rotation rate (pitch, roll) into a tilt-coordination input `ω_tilt`, bounded by
    /// `|ω_tilt| ≤ tilt_rate_max` (set it below the 3.6 °/s rotation-rate perception threshold;
    /// the classical washout's 3 °/s = 0.0524 rad/s is the usual choice), and a rotation input
    /// `ω_rot` for the vehicle's own rotation; `|ω_tilt + ω_rot| ≤ rotation_rate_max` and the
    /// rotation-acceleration limit apply to the sum ([`crate::McaPlant::with_options`]). `"off"`
    /// in TOML (`None`) = one rotation-rate input (the paper, [`Limits::paper`]). Only on the
    /// channels with tilt (longitudinal, lateral). Read by the MPC alone.
    #[serde(with = "tilt_rate_serde", default = "dflt::limits_tilt_rate_max")]
    pub tilt_rate_max: Option<f64>,
    /// Relative margin, in `[0, 0.1]`, by which the MPC *plans* inside the output limits
    /// `translation_max`, `velocity_max`, `rotation_max` (its QP bounds are the limits ×
    /// `(1 − plan_margin)`; the envelope and the metrics still use the limits themselves). A plan
    /// that runs the translation up to `translation_max` at
    /// speed (a short horizon, or weights that make the stroke cheap) is inside the QP's
    /// constraints at every sample but not stoppable by the envelope's exact test (which also
    /// counts the braking distance between two samples), and the envelope then corrects the
    /// command. The presets' 0.001 (0.15 mm of the 15 cm stroke); the paper's controller 0
    /// ([`Limits::paper`], so that the study's tables stay as they are). Read by the MPC alone.
    #[serde(default = "dflt::limits_plan_margin")]
    pub plan_margin: f64,
}

impl Limits {
    /// Table I's positions (the hexapod crate's `CartesianLimits::TABLE_I_*`, the one source)
    /// with the rates and accelerations of [`ACTUATOR_RATES`]: no jerk limit, no tilt split (the
    /// paper's single pitch-rate input). Table I's own rates (15 m/s, 2.35 rad/s, 35 m/s²,
    /// 43.63 rad/s²) are beyond the actuators of any hexapod of this size (the midsize legs'
    /// 1 m/s: [`crate::actuators`] refuses them); the paper's controller never comes near the
    /// certified ones (docs/cueing.md §6), so the study's tables are those of Table I.
    pub fn paper() -> Self {
        use mca_hexapod::CartesianLimits as T1;
        let [
            velocity_max,
            rotation_rate_max,
            acceleration_max,
            rotation_acceleration_max,
        ] = ACTUATOR_RATES;
        Self {
            translation_max: T1::TABLE_I_X_POSITION,
            velocity_max,
            acceleration_max,
            rotation_max: T1::TABLE_I_PITCH_POSITION,
            rotation_rate_max,
            rotation_acceleration_max,
            jerk_max: None,
            tilt_rate_max: None,
            plan_margin: 0.0,
        }
    }
}

/// The rate and acceleration limits `[velocity_max, rotation_rate_max, acceleration_max,
/// rotation_acceleration_max]` (m/s, rad/s, m/s², rad/s²) of [`Limits::paper`] and of the
/// longitudinal presets: round values that, with Table I's positions,
/// [`crate::actuators::certify`] proves keep the midsize hexapod's legs below their 1 m/s and
/// 20 m/s² at every pose (the largest admissible values alone are about 1.65 m/s,
/// 2.0 rad/s, 33 m/s² and 40 rad/s²).
pub const ACTUATOR_RATES: [f64; 4] = [1.0, 1.0, 15.0, 26.0];

/// The limits of the longitudinal default ([`CueingConfig::default`](crate::config::CueingConfig::default)): Table I
/// ([`Limits::paper`]) with its MPC's tuned tilt-rate limit and planning margin.
impl Default for Limits {
    fn default() -> Self {
        default_preset().limits
    }
}

/// The **platform** a controller drives, apart from any algorithm's settings: the channel, the
/// sample time, the pre-scaling of the vehicle signals, the vestibular models, the workspace
/// limits and the plausibility bounds of the vehicle samples. The closed loop
/// ([`crate::ClosedLoop`]), the safety envelope, the metrics, the washout
/// ([`crate::simulate_washout`]) and the OMCT read only these; an MPC configuration
/// ([`CueingConfig`](crate::config::CueingConfig)) is a platform plus [`MpcSettings`](crate::config::MpcSettings) ([`CueingConfig::from_parts`](crate::config::CueingConfig::from_parts)).
///
/// Two fields of [`Limits`] are the MPC's planning options carried in the `[limits]` table:
/// `tilt_rate_max` (the MPC's tilt split) and `plan_margin`; nothing but the MPC reads them, and
/// the platform presets ([`PlatformConfig::preset`]) leave them off (`None`, 0).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlatformConfig {
    /// The channel ([`CueingConfig::channel`](crate::config::CueingConfig::channel)).
    pub channel: Channel,
    /// Sample time (s).
    pub dt: f64,
    /// Vehicle-signal pre-scaling.
    pub scaling: Scaling,
    /// Vestibular model presets.
    pub vestibular: VestibularConfig,
    /// Workspace limits.
    pub limits: Limits,
    /// Bounds of a physically plausible vehicle sample.
    pub plausible: Plausibility,
}

/// The longitudinal-only platform ([`PlatformConfig::longitudinal`]).
impl Default for PlatformConfig {
    fn default() -> Self {
        Self::longitudinal()
    }
}

impl PlatformConfig {
    /// The longitudinal-only platform: Table I's positions with the certified
    /// [`ACTUATOR_RATES`] ([`Limits::paper`]: no jerk limit, no tilt split, no planning margin),
    /// `dt = 0.01 s`, the paper's scaling, vestibular models and plausibility bounds. The closed
    /// loop of the longitudinal washout ([`crate::simulate_washout`]) and the platform part of
    /// the longitudinal presets ([`CueingConfig::default`](crate::config::CueingConfig::default), [`CueingConfig::paper`](crate::config::CueingConfig::paper); a test
    /// checks they agree).
    pub fn longitudinal() -> Self {
        Self {
            channel: Channel::Longitudinal,
            dt: crate::recording::DEFAULT_DT,
            scaling: Scaling::default(),
            vestibular: VestibularConfig::default(),
            limits: Limits::paper(),
            plausible: Plausibility::default(),
        }
    }

    /// The preset platform of `channel`: [`PlatformConfig::longitudinal`] for the longitudinal
    /// channel alone, the 6-DoF default's platform ([`channel_platform`]) for the
    /// others.
    pub fn preset(channel: Channel) -> Self {
        match channel {
            Channel::Longitudinal => Self::longitudinal(),
            c => channel_platform(c),
        }
    }
}

/// The platform of `channel` in the shipped 6-DoF default ([`crate::sixdof::channel_default`]'s platform part,
/// [`PlatformConfig`]), without the MPC's planning options in its limits (no tilt split,
/// no planning margin): the closed loop of that channel's washout.
pub fn channel_platform(channel: Channel) -> PlatformConfig {
    let mut p = six_dof_channel_presets()[channel].platform();
    p.limits.tilt_rate_max = None;
    p.limits.plan_margin = 0.0;
    p
}

/// A platform that passed [`PlatformConfig::validate`].
#[derive(Clone, Debug, PartialEq)]
pub struct ValidatedPlatform {
    pub(super) inner: PlatformConfig,
}

fn positive(field: &str, v: f64) -> Result<(), CueingError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(field_err(
            field,
            v,
            "must be finite and > 0 (a limit ≤ 0 excludes the neutral pose)",
        ))
    }
}

/// Largest accepted pre-scaling factor (`scaling.*`).
pub const MAX_SCALING: f64 = 10.0;

impl PlatformConfig {
    /// Check every field and certify the limits against the midsize hexapod
    /// ([`PlatformConfig::validate_for`]); the error names the first bad field.
    pub fn validate(&self) -> Result<ValidatedPlatform, CueingError> {
        self.validate_for(&mca_hexapod::Geometry::midsize(), "midsize")
    }

    /// Check every field, and certify the channel's position, rate and acceleration limits
    /// against the legs of `geometry` (called `geometry_name` in messages;
    /// [`crate::actuators::certify`]): limits beyond what its actuators can do are refused,
    /// naming the field and its largest admissible value.
    pub fn validate_for(
        &self,
        geometry: &mca_hexapod::Geometry,
        geometry_name: &str,
    ) -> Result<ValidatedPlatform, CueingError> {
        let v = self.validate_fields()?;
        v.certify(geometry, geometry_name)?;
        Ok(v)
    }

    /// Every check of [`PlatformConfig::validate_for`] but the certification against the legs.
    pub(crate) fn validate_fields(&self) -> Result<ValidatedPlatform, CueingError> {
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= 0.1) {
            return Err(field_err("dt", self.dt, "must be in (0, 0.1] s"));
        }
        let s = &self.scaling;
        for (f, v) in [
            ("scaling.translational", s.translational),
            ("scaling.rotational", s.rotational),
        ] {
            if !(v.is_finite() && (0.0..=MAX_SCALING).contains(&v)) {
                return Err(field_err(
                    f,
                    v,
                    &format!("must be in [0, {MAX_SCALING}] (a scale factor, 1 = full scale)"),
                ));
            }
        }
        let l = &self.limits;
        positive("limits.translation_max", l.translation_max)?;
        positive("limits.velocity_max", l.velocity_max)?;
        positive("limits.acceleration_max", l.acceleration_max)?;
        positive("limits.rotation_max", l.rotation_max)?;
        positive("limits.rotation_rate_max", l.rotation_rate_max)?;
        positive(
            "limits.rotation_acceleration_max",
            l.rotation_acceleration_max,
        )?;
        if !(l.plan_margin.is_finite() && (0.0..=0.1).contains(&l.plan_margin)) {
            return Err(field_err(
                "limits.plan_margin",
                l.plan_margin,
                "must be in [0, 0.1] (a fraction of each limit)",
            ));
        }
        if let Some(j) = l.jerk_max {
            if !(j.is_finite() && j >= 1.0) {
                return Err(field_err(
                    "limits.jerk_max",
                    j,
                    "must be finite and ≥ 1 m/s³ (or absent: no jerk limit)",
                ));
            }
        }
        if l.rotation_max >= std::f64::consts::FRAC_PI_2 {
            return Err(field_err(
                "limits.rotation_max",
                l.rotation_max,
                "must be < π/2",
            ));
        }
        if let (Some(r), false) = (l.tilt_rate_max, self.channel.has_tilt()) {
            return Err(field_err(
                "limits.tilt_rate_max",
                r,
                &format!(
                    "the {} channel has no tilt coordination: set it to \"off\"",
                    self.channel
                ),
            ));
        }
        if let Some(r) = l.tilt_rate_max {
            if !(r.is_finite() && r > 0.0 && r <= l.rotation_rate_max) {
                return Err(field_err(
                    "limits.tilt_rate_max",
                    r,
                    &format!(
                        "must be finite, > 0 and ≤ limits.rotation_rate_max = {}",
                        num(l.rotation_rate_max)
                    ),
                ));
            }
        }
        self.plausible.validate("plausible")?;
        Ok(ValidatedPlatform {
            inner: self.clone(),
        })
    }
}

/// The limits of one channel's configuration on the hexapod's axes (`prefix` is put before the
/// field names, e.g. `"lateral."`).
pub fn channel_limits(channel: Channel, limits: &Limits, prefix: &str) -> Vec<AxisLimit> {
    let (t, r) = channel.hexapod_axes();
    let mut out = Vec::with_capacity(6);
    let mut push = |axis: Option<Axis>, fields: [(&str, Bound, f64); 3]| {
        if let Some(axis) = axis {
            for (f, bound, value) in fields {
                out.push(AxisLimit {
                    field: format!("{prefix}limits.{f}"),
                    axis,
                    bound,
                    value,
                });
            }
        }
    };
    push(
        t,
        [
            ("translation_max", Bound::Position, limits.translation_max),
            ("velocity_max", Bound::Velocity, limits.velocity_max),
            (
                "acceleration_max",
                Bound::Acceleration,
                limits.acceleration_max,
            ),
        ],
    );
    push(
        r,
        [
            ("rotation_max", Bound::Position, limits.rotation_max),
            (
                "rotation_rate_max",
                Bound::Velocity,
                limits.rotation_rate_max,
            ),
            (
                "rotation_acceleration_max",
                Bound::Acceleration,
                limits.rotation_acceleration_max,
            ),
        ],
    );
    out
}

impl ValidatedPlatform {
    /// Certify the channel's position, rate and acceleration limits against the legs of
    /// `geometry` ([`crate::actuators::certify`]; the message of a refusal cites the channel's
    /// preset limits, [`PlatformConfig::preset`]).
    pub(super) fn certify(
        &self,
        geometry: &mca_hexapod::Geometry,
        geometry_name: &str,
    ) -> Result<(), CueingError> {
        let channel = self.inner.channel;
        let presets = || channel_limits(channel, &PlatformConfig::preset(channel).limits, "");
        crate::actuators::certify(
            geometry,
            &channel_limits(channel, &self.inner.limits, ""),
            presets,
            self.inner.dt,
            geometry_name,
        )
    }

    /// The underlying platform.
    pub fn config(&self) -> &PlatformConfig {
        &self.inner
    }
    /// The channel it cues.
    pub fn channel(&self) -> Channel {
        self.inner.channel
    }
    /// Sample time (s).
    pub fn dt(&self) -> f64 {
        self.inner.dt
    }
    /// Workspace limits.
    pub fn limits(&self) -> &Limits {
        &self.inner.limits
    }
    /// Pre-scaling.
    pub fn scaling(&self) -> &Scaling {
        &self.inner.scaling
    }
    /// Vestibular presets.
    pub fn vestibular(&self) -> &VestibularConfig {
        &self.inner.vestibular
    }
    /// Plausibility bounds of the vehicle samples.
    pub fn plausible(&self) -> &Plausibility {
        &self.inner.plausible
    }
}
