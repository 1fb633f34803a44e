//! The 6-DoF configuration: four channel configurations on one platform ([`SixDofConfig`]:
//! the shipped default, TOML, the limits mode and the leg settings), validated together into a
//! [`ValidatedSixDof`] (every channel, the certified position box and rates).

use super::limits::PlatformDefaults;
use crate::actuators::STROKE_MARGIN;
use crate::channel::{Channel, PerChannel};
use crate::config::{CueingConfig, ValidatedConfig, WashoutConfig, six_dof_channel_presets};
use crate::error::CueingError;
use crate::legs::{LEGS_AXES, LegsSettings, LimitsMode};
use mca_hexapod::{BoxCheck, Geometry, GeometryPreset, InscribedBoxSettings};
use serde::Serialize;

/// The per-channel configurations of a 6-DoF controller ([`PerChannel`], indexed by
/// [`Channel`]), one table each in TOML (`[longitudinal]`, `[lateral]`, `[vertical]`, `[yaw]`,
/// each a [`CueingConfig`]). A missing
/// table or field takes **that channel's** default ([`channel_default`]; e.g. `[lateral]` with
/// only `np = 300` keeps the lateral limits of [`MIDSIZE_BOX`](crate::sixdof::MIDSIZE_BOX)); unknown tables and fields are
/// errors naming them.
///
/// ```
/// use mca_cueing::sixdof::{SixDofConfig, MIDSIZE_BOX};
/// use mca_cueing::Channel::Lateral;
/// let c = SixDofConfig::from_toml_str("[lateral]\nnp = 300\n[lateral.weights]\nf_hat = 2.0\n")?;
/// assert_eq!((c[Lateral].np, c[Lateral].weights.f_hat), (300, 2.0));
/// assert_eq!(c[Lateral].limits.translation_max, MIDSIZE_BOX[1]);
/// assert!(SixDofConfig::from_toml_str("[lateral]\nnp_typo = 1\n").is_err());
/// # Ok::<(), mca_cueing::CueingError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SixDofConfig {
    /// The configuration of each channel (also `six[channel]`).
    pub channels: PerChannel<CueingConfig>,
    /// How the platform's legs are kept inside their strokes (`limits = "box" | "legs"` at the
    /// top of the file; default [`LimitsMode::Box`], docs/six-dof.md §3b).
    pub limits: LimitsMode,
    /// The `[legs]` table (used with `limits = "legs"`).
    pub legs: LegsSettings,
    /// The hexapod (`platform = "midsize" | "simona"` at the top of the file; default
    /// [`GeometryPreset::Midsize`], docs/six-dof.md §3c): the geometry the limits are certified
    /// against and the legs are checked on, and the source of the defaults of the channel limits
    /// a table does not set ([`PlatformDefaults::of`]).
    pub platform: GeometryPreset,
}

/// The channel tables; with another hexapod than the midsize one, `platform` first; with
/// `limits = "legs"`, `limits` next and the `[legs]` table last (a midsize box configuration
/// serialises exactly as before the options existed).
impl Serialize for SixDofConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let legs = self.limits == LimitsMode::Legs;
        let other = self.platform != GeometryPreset::Midsize;
        let n = 4 + 2 * usize::from(legs) + usize::from(other);
        let mut m = s.serialize_map(Some(n))?;
        if other {
            m.serialize_entry("platform", self.platform.name())?;
        }
        if legs {
            m.serialize_entry("limits", &self.limits)?;
        }
        for (c, v) in self.channels.iter() {
            m.serialize_entry(c.name(), v)?;
        }
        if legs {
            m.serialize_entry("legs", &self.legs)?;
        }
        m.end()
    }
}

impl std::ops::Index<Channel> for SixDofConfig {
    type Output = CueingConfig;
    fn index(&self, c: Channel) -> &CueingConfig {
        &self.channels[c]
    }
}

impl std::ops::IndexMut<Channel> for SixDofConfig {
    fn index_mut(&mut self, c: Channel) -> &mut CueingConfig {
        &mut self.channels[c]
    }
}

/// The shipped 6-DoF default, [`SIX_DOF_PRESET`](crate::config::SIX_DOF_PRESET) (`presets/six-dof.toml`): every channel's
/// position limits from [`MIDSIZE_BOX`](crate::sixdof::MIDSIZE_BOX) and its rate and acceleration limits from
/// [`MIDSIZE_RATES`](crate::sixdof::MIDSIZE_RATES) (certified together against the legs), and the per-channel controllers of
/// the fidelity tuning of each channel (docs/six-dof.md §7, docs/fidelity.md §3). Complete on its
/// own: nothing in it follows the longitudinal-only default ([`CueingConfig::default`]).
impl Default for SixDofConfig {
    fn default() -> Self {
        six_dof_preset().clone()
    }
}

/// [`SIX_DOF_PRESET`](crate::config::SIX_DOF_PRESET): its channel tables ([`crate::config::six_dof_channel_presets`]) with the
/// box limits, the default leg settings and the midsize hexapod, built once.
fn six_dof_preset() -> &'static SixDofConfig {
    static PRESET: std::sync::LazyLock<SixDofConfig> = std::sync::LazyLock::new(|| SixDofConfig {
        channels: six_dof_channel_presets().clone(),
        limits: LimitsMode::Box,
        legs: LegsSettings::default(),
        platform: GeometryPreset::Midsize,
    });
    &PRESET
}

/// The shipped default configuration of one channel: its table of [`SixDofConfig::default`].
pub fn channel_default(channel: Channel) -> CueingConfig {
    six_dof_preset().get(channel).clone()
}

/// A one-channel configuration file (`mca --config`). A 6-DoF configuration is refused
/// ([`CueingConfig::read`]: [`CueingError::SixDofConfigGiven`]), or with `channel` (`mca tune
/// --channel C`) its `[C]` table is read (a missing table is that channel's default,
/// [`channel_default`]); the channel is returned when its table was read.
pub fn read_channel_config(
    path: &std::path::Path,
    channel: Option<Channel>,
) -> Result<(CueingConfig, Option<Channel>), CueingError> {
    match (CueingConfig::read(path), channel) {
        (Err(CueingError::SixDofConfigGiven { .. }), Some(c)) => {
            Ok((SixDofConfig::from_toml_path(path)?.get(c).clone(), Some(c)))
        }
        (r, _) => Ok((r?, None)),
    }
}

impl SixDofConfig {
    /// The configuration of `channel` (`&self[channel]`).
    pub fn get(&self, channel: Channel) -> &CueingConfig {
        &self.channels[channel]
    }

    /// The configuration of `channel`, mutably (`&mut self[channel]`).
    pub fn get_mut(&mut self, channel: Channel) -> &mut CueingConfig {
        &mut self.channels[channel]
    }

    /// The same with horizons `(np, nc)` on every channel (tests, quick runs).
    pub fn with_horizons(mut self, np: usize, nc: usize) -> Self {
        for (_, cfg) in self.channels.iter_mut() {
            cfg.np = np;
            cfg.nc = nc;
        }
        self
    }

    /// Set the prediction horizon (`np`) and the control horizon (`nc`) of every channel, each
    /// only where given (`None` keeps each channel's own).
    pub fn set_horizons(&mut self, np: Option<usize>, nc: Option<usize>) {
        for (_, cfg) in self.channels.iter_mut() {
            if let Some(np) = np {
                cfg.np = np;
            }
            if let Some(nc) = nc {
                cfg.nc = nc;
            }
        }
    }

    /// The channel position limits above the certified default box of the configuration's
    /// hexapod ([`PlatformDefaults::box_half_widths`], [`MIDSIZE_BOX`](crate::sixdof::MIDSIZE_BOX) on the midsize one), in
    /// [`Channel::ALL`] order, translation before rotation, each as
    /// `lateral.limits.translation_max = 0.5 is above the default 0.0695`: why a box that is not certified
    /// may fail.
    pub fn above_default_box(&self) -> Vec<String> {
        let default_box = PlatformDefaults::of(self.platform).box_half_widths;
        let mut out = Vec::new();
        for c in Channel::ALL {
            let (t, r) = c.hexapod_axes();
            let l = &self.get(c).limits;
            if let Some(t) = t
                && l.translation_max > default_box[t.index()]
            {
                out.push(format!(
                    "{c}.limits.translation_max = {} is above the default {}",
                    l.translation_max,
                    default_box[t.index()]
                ));
            }
            if let Some(r) = r
                && l.rotation_max > default_box[r.index()]
            {
                out.push(format!(
                    "{c}.limits.rotation_max = {} is above the default {}",
                    l.rotation_max,
                    default_box[r.index()]
                ));
            }
        }
        out
    }

    /// The shipped default on the hexapod `platform` with the limits mode `limits`: the
    /// preset's channels with the position, rate and acceleration limits of
    /// [`PlatformDefaults::of`] (`platform = "…"` and `limits = "…"` alone in a file).
    pub fn for_platform(platform: GeometryPreset, limits: LimitsMode) -> Self {
        let mut out = Self {
            platform,
            limits,
            ..Self::default()
        };
        out.apply_platform_defaults();
        out
    }

    /// Set every channel's position, rate and acceleration limits to the defaults of
    /// [`SixDofConfig::platform`] in [`SixDofConfig::limits`] mode. With `limits = "box"` on the
    /// midsize hexapod the preset file's own limits are those defaults and nothing is changed;
    /// in legs mode the positions are [`LEGS_AXES`] and the accelerations
    /// [`PlatformDefaults::legs_acceleration`]; with another hexapod in box mode its certified
    /// box and rates.
    fn apply_platform_defaults(&mut self) {
        if self.limits == LimitsMode::Box && self.platform == GeometryPreset::Midsize {
            return;
        }
        let d = PlatformDefaults::of(self.platform);
        let legs = self.limits == LimitsMode::Legs;
        let (axes, rates) = if legs {
            (LEGS_AXES, ([d.legs_velocity; 6], [d.legs_acceleration; 6]))
        } else {
            (d.box_half_widths, d.box_rates)
        };
        self.set_axis_limits(&axes, rates);
    }

    /// Set every channel's position, rate and acceleration limits from per-axis values (order
    /// `x, y, z, roll, pitch, yaw`; `axes` the position half-widths, `(v, a)` the velocity and
    /// acceleration limits): each channel takes its hexapod axes' values
    /// ([`Channel::hexapod_axes`]), and both of its acceleration limits are set (the unused
    /// one from the `x` axis). Not validated here: [`SixDofConfig::validate`] certifies them.
    pub fn set_axis_limits(&mut self, axes: &[f64; 6], (v, a): ([f64; 6], [f64; 6])) {
        for c in Channel::ALL {
            let (t, r) = c.hexapod_axes();
            let l = &mut self.get_mut(c).limits;
            // Both accelerations on every channel (the unused one takes the x axis's).
            l.acceleration_max = t.map_or(a[0], |t| a[t.index()]);
            l.rotation_acceleration_max = r.map_or(a[0], |r| a[r.index()]);
            if let Some(t) = t {
                l.translation_max = axes[t.index()];
                l.velocity_max = v[t.index()];
            }
            if let Some(r) = r {
                l.rotation_max = axes[r.index()];
                l.rotation_rate_max = v[r.index()];
            }
        }
    }

    /// Whether TOML text is a 6-DoF configuration rather than a longitudinal one: not empty and
    /// every top-level key a 6-DoF one — a channel table (`[longitudinal]`, `[lateral]`,
    /// `[vertical]`, `[yaw]`), `platform`, `[legs]` or `limits` as a string (`"box"`, `"legs"`;
    /// a longitudinal file's `[limits]` is a table). How the CLI and the Python bindings tell
    /// the two kinds of file apart.
    ///
    /// # Errors
    /// [`CueingError::ConfigParse`] if the text is not TOML.
    pub fn is_six_dof_toml(text: &str) -> Result<bool, CueingError> {
        let v: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| CueingError::ConfigParse(e.to_string()))?;
        let six_key = |k: &str, val: &toml::Value| {
            Channel::ALL.iter().any(|c| c.name() == k)
                || k == "platform"
                || k == "legs"
                || (k == "limits" && !val.is_table())
        };
        Ok(!v.is_empty() && v.iter().all(|(k, val)| six_key(k, val)))
    }

    /// Parse TOML text (see the type's docs for the per-channel defaults).
    pub fn from_toml_str(text: &str) -> Result<Self, CueingError> {
        let parse = |m: String| CueingError::ConfigParse(m);
        let mut root: toml::Table = crate::config::parse_toml(text)?;
        let mut out = Self::default();
        if let Some(v) = root.remove("limits") {
            out.limits = v.try_into().map_err(|e: toml::de::Error| {
                parse(format!(
                    "limits: {} (expected \"box\" or \"legs\")",
                    e.message()
                ))
            })?;
        }
        if let Some(v) = root.remove("platform") {
            out.platform = parse_platform(&v)?;
        }
        if let Some(v) = root.remove("legs") {
            out.legs = v
                .try_into()
                .map_err(|e: toml::de::Error| parse(format!("[legs]: {}", e.message())))?;
        }
        if let Some(k) = root.keys().find(|k| Channel::from_name(k).is_none()) {
            return Err(parse(format!(
                "unknown table `{k}` (expected longitudinal, lateral, vertical, yaw, legs, or \
                 the keys limits and platform)"
            )));
        }
        out.apply_platform_defaults();
        for c in Channel::ALL {
            let Some(user) = root.remove(c.name()) else {
                continue;
            };
            let toml::Value::Table(mut user) = user else {
                return Err(parse(format!("`{c}` must be a table ([{c}])")));
            };
            // Older keys take the fields' names before the merge onto the default (which writes
            // the names); a table with both keys of a field keeps both and is refused below.
            crate::config::rename_old_keys(&mut user);
            let mut base = match toml::Value::try_from(out.get(c).clone()) {
                Ok(toml::Value::Table(t)) => t,
                _ => unreachable!("a configuration serialises to a table"),
            };
            // The prior's washout is the channel's unless the table names another channel.
            let prior_channel = user
                .get("washout_prior")
                .and_then(|p| p.get("washout"))
                .and_then(|w| w.get("channel"))
                .is_some();
            // A reference mode the table names drops the default's predictor options that mode
            // lacks (as `CueingConfig::with_reference`), unless the table names them too (then
            // validation refuses the pair).
            let given = |k: &str| user.contains_key(k);
            let keep = (
                given("excess_above"),
                given("transient_hz"),
                given("rotation_target_tau"),
            );
            merge(&mut base, user);
            let cfg = out.get_mut(c);
            *cfg = toml::Value::Table(base)
                .try_into()
                .map_err(|e: toml::de::Error| parse(format!("[{c}]: {}", e.message())))?;
            if !prior_channel {
                cfg.washout_prior.washout.channel = c;
            }
            let (fitted, _) = cfg.clone().with_reference(cfg.reference);
            if !keep.0 {
                cfg.excess_above = fitted.excess_above;
            }
            if !keep.1 {
                cfg.transient_hz = fitted.transient_hz;
            }
            if !keep.2 {
                cfg.rotation_target_tau = fitted.rotation_target_tau;
            }
        }
        Ok(out)
    }

    /// Read and parse a TOML file.
    pub fn from_toml_path(path: impl AsRef<std::path::Path>) -> Result<Self, CueingError> {
        let path = path.as_ref();
        let cap = crate::input::max_input_bytes(crate::input::MAX_CONFIG_BYTES);
        let text = crate::input::read_bounded_string(path, "configuration", cap)?;
        Self::from_toml_str(&text).map_err(|e| match e {
            CueingError::ConfigParse(m) => {
                CueingError::ConfigParse(format!("{}: {m}", path.display()))
            }
            e => e,
        })
    }

    /// Serialise to TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Validate every channel (errors name the channel: `lateral.limits.translation_max`), check that they
    /// share one `dt` and that each table's `channel` is its own (or left at the default), and
    /// certify the position box of the limits against the hexapod of
    /// [`SixDofConfig::platform`] ([`SixDofConfig::validate_for`]).
    pub fn validate(&self) -> Result<ValidatedSixDof, CueingError> {
        self.validate_for(&self.platform.geometry())
    }

    /// [`SixDofConfig::validate`] against another geometry.
    pub fn validate_for(&self, geometry: &Geometry) -> Result<ValidatedSixDof, CueingError> {
        let prefix = |c: Channel, e: CueingError| match e {
            CueingError::InvalidConfig {
                field,
                value,
                reason,
            } => CueingError::InvalidConfig {
                field: format!("{c}.{field}"),
                value,
                reason,
            },
            e => e,
        };
        let preset = GeometryPreset::of(geometry);
        let name = preset.map_or("given", GeometryPreset::name);
        let channels = per_channel(|c| {
            let mut cfg = self.get(c).clone();
            if cfg.channel != c && cfg.channel != Channel::default() {
                return Err(crate::error::field_err(
                    &format!("{c}.channel"),
                    cfg.channel.name(),
                    &format!("the [{c}] table configures the {c} channel"),
                ));
            }
            cfg.channel = c;
            cfg.validate_fields().map_err(|e| prefix(c, e))
        })?;
        let dt = channels[0].dt();
        for (c, v) in Channel::ALL.iter().zip(&channels) {
            if v.dt() != dt {
                return Err(crate::error::field_err(
                    &format!("{c}.dt"),
                    v.dt(),
                    &format!("every channel must share longitudinal.dt = {dt}"),
                ));
            }
        }
        let half_widths = position_box(&channels);
        if self.limits == LimitsMode::Legs {
            return self.validate_legs(geometry, channels, half_widths);
        }
        certify_position_box(geometry, &half_widths, preset)?;
        // The rates and accelerations of all channels together (the positions are certified
        // above, with the message that names them).
        let mut all = Vec::with_capacity(24);
        for (c, v) in Channel::ALL.iter().zip(&channels) {
            all.extend(crate::config::channel_limits(
                *c,
                v.limits(),
                &format!("{c}."),
            ));
        }
        let presets = || {
            let defaults = Self::for_platform(self.platform, LimitsMode::Box);
            Channel::ALL
                .iter()
                .flat_map(|c| {
                    crate::config::channel_limits(*c, &defaults.get(*c).limits, &format!("{c}."))
                })
                .collect()
        };
        crate::actuators::certify(geometry, &all, presets, dt, name)?;
        Ok(ValidatedSixDof {
            channels,
            geometry: geometry.clone(),
            half_widths,
            limits: LimitsMode::Box,
            legs: self.legs,
            platform: self.platform,
        })
    }

    /// The rest of [`SixDofConfig::validate_for`] with `limits = "legs"`: the channels share
    /// their horizons, backend and slack weight (one QP), the `[legs]` settings are valid, and
    /// the rate and acceleration limits are certified against the legs' speed and acceleration
    /// over the channels' position limits taken as a domain (no position box is certified:
    /// the QP's leg rows keep the strokes).
    fn validate_legs(
        &self,
        geometry: &Geometry,
        channels: [ValidatedConfig; 4],
        half_widths: [f64; 6],
    ) -> Result<ValidatedSixDof, CueingError> {
        let first = &channels[0];
        for (c, v) in Channel::ALL.iter().zip(&channels).skip(1) {
            let same = [
                ("np", v.np() == first.np()),
                ("nc", v.nc() == first.nc()),
                ("solver", v.solver() == first.solver()),
                ("weights.slack", v.weights().slack == first.weights().slack),
            ];
            if let Some((field, _)) = same.iter().find(|(_, ok)| !ok) {
                return Err(crate::error::field_err(
                    &format!("{c}.{field}"),
                    "…",
                    &format!(
                        "with limits = \"legs\" the channels are one QP: every channel must \
                         share longitudinal.{field}"
                    ),
                ));
            }
        }
        for (c, v) in Channel::ALL.iter().zip(&channels) {
            if v.config().washout_prior.tail == crate::config::PriorTail::Washout {
                return Err(crate::error::field_err(
                    &format!("{c}.washout_prior.tail"),
                    "washout",
                    "the washout tail is not available with limits = \"legs\" (the coupled QP \
                     shifts its own output bounds); use tail = \"held\" or limits = \"box\"",
                ));
            }
        }
        let m = self.legs.lin_margin;
        if !(m.is_finite() && (0.0..=0.05).contains(&m)) {
            return Err(crate::error::field_err(
                "legs.lin_margin",
                m,
                "must be a length in [0, 0.05] m",
            ));
        }
        let dt = first.dt();
        let mut all = Vec::with_capacity(24);
        for (c, v) in Channel::ALL.iter().zip(&channels) {
            all.extend(crate::config::channel_limits(
                *c,
                v.limits(),
                &format!("{c}."),
            ));
        }
        if let Some(f) = crate::actuators::check_rates_only(geometry, &all, dt)? {
            return Err(crate::error::field_err(
                "limits",
                half_widths,
                &format!(
                    "with limits = \"legs\" the channels' rate and acceleration limits must \
                     keep the legs within their speed and acceleration over the channels' \
                     position limits (x, y, z, roll, pitch, yaw), and they do not ({f:?}); \
                     lower them or the position limits"
                ),
            ));
        }
        Ok(ValidatedSixDof {
            channels,
            geometry: geometry.clone(),
            half_widths,
            limits: LimitsMode::Legs,
            legs: self.legs,
            platform: self.platform,
        })
    }
}

/// The `platform` key: the name of a [`GeometryPreset`].
fn parse_platform(v: &toml::Value) -> Result<GeometryPreset, CueingError> {
    v.as_str()
        .and_then(GeometryPreset::from_name)
        .ok_or_else(|| CueingError::InvalidConfig {
            field: "platform".to_string(),
            value: v.to_string(),
            reason: format!(
                "not a hexapod geometry: expected one of {}",
                GeometryPreset::ALL.map(|p| format!("\"{p}\"")).join(", ")
            ),
        })
}

/// Merge `user` into `base`, recursively for tables (the user's values win).
fn merge(base: &mut toml::Table, user: toml::Table) {
    for (k, v) in user {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(u)) => merge(b, u),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// `f` of every channel as an array in [`Channel::ALL`] order ([`PerChannel::try_new`]), or its
/// first error.
pub(super) fn per_channel<T, E>(f: impl FnMut(Channel) -> Result<T, E>) -> Result<[T; 4], E> {
    PerChannel::try_new(f).map(PerChannel::into_array)
}

/// The position box (order `x, y, z, roll, pitch, yaw`) of the channels' limits.
fn position_box(channels: &[ValidatedConfig; 4]) -> [f64; 6] {
    let mut h = [0.0; 6];
    for (c, cfg) in Channel::ALL.iter().zip(channels) {
        let (t, r) = c.hexapod_axes();
        if let Some(t) = t {
            h[t.index()] = cfg.limits().translation_max;
        }
        if let Some(r) = r {
            h[r.index()] = cfg.limits().rotation_max;
        }
    }
    h
}

/// A 6-DoF configuration from `path` (`--config`) or the default, with the horizon overrides
/// `np`, `nc` (`--np`, `--nc`; [`crate::config::check_horizon_flags`] against every channel's)
/// set on every channel, validated; a configuration that does not validate is
/// [`CueingError::SixDofInvalid`], naming it and, for a box that is not certified, the channel
/// limits above the default box.
pub fn build_config(
    path: Option<&std::path::Path>,
    np: Option<usize>,
    nc: Option<usize>,
) -> Result<ValidatedSixDof, CueingError> {
    let mut cfg = match path {
        Some(p) => SixDofConfig::from_toml_path(p)?,
        None => SixDofConfig::default(),
    };
    for c in Channel::ALL {
        let ch = cfg.get(c);
        let of = path.map_or(
            format!("the {c} channel of the default 6-DoF configuration"),
            |p| format!("the {c} channel of --config {}", p.display()),
        );
        crate::config::check_horizon_flags(np, nc, (ch.np, ch.nc), &of)?;
    }
    cfg.set_horizons(np, nc);
    cfg.validate().map_err(|e| CueingError::SixDofInvalid {
        config: path.map_or("the default 6-DoF configuration".to_string(), |p| {
            format!("--config {}", p.display())
        }),
        above_box: match &e {
            CueingError::InvalidConfig { field, .. } if field == "limits" => {
                cfg.above_default_box()
            }
            _ => Vec::new(),
        },
        source: Box::new(e),
    })
}

/// A validated [`SixDofConfig`]: four validated channel configurations and the certified box.
#[derive(Clone, Debug)]
pub struct ValidatedSixDof {
    pub(super) channels: [ValidatedConfig; 4],
    pub(super) geometry: Geometry,
    pub(super) half_widths: [f64; 6],
    pub(super) limits: LimitsMode,
    pub(super) legs: LegsSettings,
    pub(super) platform: GeometryPreset,
}

impl ValidatedSixDof {
    /// The validated configuration of `channel`.
    pub fn channel(&self, channel: Channel) -> &ValidatedConfig {
        &self.channels[channel.index()]
    }
    /// The four channel configurations, in [`Channel::ALL`] order.
    pub fn channels(&self) -> &[ValidatedConfig; 4] {
        &self.channels
    }
    /// Sample time (s).
    pub fn dt(&self) -> f64 {
        self.channels[0].dt()
    }
    /// Refuse ([`CueingError::WashoutScaling`]) a washout `w` (called `what` in the message)
    /// whose scaling differs from a channel's: every channel's loop measures the washout
    /// against the reference of its own scaling.
    pub fn check_washout_scaling(&self, w: &WashoutConfig, what: &str) -> Result<(), CueingError> {
        for c in Channel::ALL {
            let s = self.channel(c).scaling();
            if w.scaling != *s {
                return Err(CueingError::WashoutScaling {
                    washout: what.to_string(),
                    channel: c.name().to_string(),
                    washout_scaling: (w.scaling.translational, w.scaling.rotational),
                    channel_scaling: (s.translational, s.rotational),
                });
            }
        }
        Ok(())
    }
    /// The hexapod the box was certified for.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }
    /// The position box of the channels' limits (order `x, y, z, roll, pitch, yaw`; m, rad):
    /// certified against the strokes with `limits = "box"`, each axis's own bound with
    /// `limits = "legs"`.
    pub fn half_widths(&self) -> &[f64; 6] {
        &self.half_widths
    }
    /// How the legs are kept inside their strokes.
    pub fn limits_mode(&self) -> LimitsMode {
        self.limits
    }
    /// The `[legs]` settings.
    pub fn legs_settings(&self) -> &LegsSettings {
        &self.legs
    }
    /// The configuration this was validated from.
    pub fn config(&self) -> SixDofConfig {
        SixDofConfig {
            channels: PerChannel::new(|c| self.channel(c).config().clone()),
            limits: self.limits,
            legs: self.legs,
            platform: self.platform,
        }
    }
    /// The hexapod preset the configuration names ([`SixDofConfig::platform`]; the geometry
    /// validated against is [`ValidatedSixDof::geometry`]).
    pub fn geometry_preset(&self) -> GeometryPreset {
        self.platform
    }
}

/// The channels' position box `half_widths` certified inside `geometry`'s leg strokes with
/// [`STROKE_MARGIN`]; the error names the six fields, the leg that leaves its stroke, and the
/// default box of a preset geometry.
fn certify_position_box(
    geometry: &Geometry,
    half_widths: &[f64; 6],
    preset: Option<GeometryPreset>,
) -> Result<(), CueingError> {
    let settings = InscribedBoxSettings {
        stroke_margin: STROKE_MARGIN,
        ..InscribedBoxSettings::default()
    };
    match geometry.check_box(half_widths, &settings)? {
        BoxCheck::Certified { .. } => {}
        other => {
            return Err(crate::error::field_err(
                "limits",
                *half_widths,
                &format!(
                    "the channels' position limits (x, y, z, roll, pitch, yaw) = \
                     (longitudinal.limits.translation_max, lateral.limits.translation_max, \
                     vertical.limits.translation_max, lateral.limits.rotation_max, \
                     longitudinal.limits.rotation_max, yaw.limits.rotation_max) are not \
                     certified inside the hexapod's leg strokes with a {STROKE_MARGIN} m \
                     margin ({}); lower them{}",
                    match other {
                        BoxCheck::Violated { violation, .. } => format!(
                            "leg {} reaches {:.4} m at pose {:?}",
                            violation.leg + 1,
                            violation.length,
                            violation.pose.to_array()
                        ),
                        _ => "undecided within the search budget".to_string(),
                    },
                    match preset.map(PlatformDefaults::of) {
                        Some(d) => format!(" (the default is {:?})", d.box_half_widths),
                        None => String::new(),
                    }
                ),
            ));
        }
    }
    Ok(())
}
