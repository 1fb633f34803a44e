//! Six-degree-of-freedom cueing: one controller per channel, one platform.
//!
//! ```text
//! MotionSample ─► Channel::project ─► 4 × CueingAlgorithm (MPC or washout, channel frame)
//!              ─► MotionCommand (body frame) ─► pose integration ─► hexapod IK check (counted)
//! ```
//!
//! * **Channels.** The longitudinal (surge + pitch), lateral (sway + roll), vertical (heave) and
//!   yaw channels ([`crate::channel`]) are cued independently, each by its own condensed QP (the
//!   plant of each channel is the paper's, eq. 1–4 and 15, with the channel's per-axis vestibular
//!   models and tilt gain). Small-angle decoupling: with `|φ|, |θ| ≤ 0.1 rad` the cross terms of the
//!   gravity projection (`g·sinθ·cosφ` vs `gθ`) are below 0.5 % and are neglected, as in the
//!   classical washout.
//! * **Limits from the whole platform** ([`derive_box`], [`SixDofConfig::default`]). Axes that are
//!   each inside their limit can together push a leg out of its stroke. The per-channel
//!   position limits form a box `|q_k| ≤ h_k` about neutral that is **certified** against the
//!   hexapod's leg strokes by [`mca_hexapod::Geometry::check_box`] (a branch-and-bound proof on a
//!   Lipschitz bound of the inverse kinematics): every combination of positions inside the limits
//!   keeps every leg inside its stroke. The default box is the largest certified box (with a
//!   stroke margin) along a shape chosen by fidelity on training drives ([`BOX_SHAPE`], fractions
//!   of Table I's 0.15 m and 0.1047 rad on each axis). [`SixDofConfig::validate`] re-checks the
//!   box of any user configuration and rejects one that is not certified.
//! * **Pose.** The commands are integrated exactly as the channel plants integrate them
//!   (zero-order hold: `q ← q + v·dt + a·dt²/2`, `v ← v + a·dt`, `ρ ← ρ + ω·dt`) into the pose
//!   `(x, y, z, φ, θ, ψ)` at `t_{k+1}`, converted to the hexapod's frame (`y` left, `z` up, yaw nose
//!   left: [`Pose::from_body_axes`]) and checked by inverse kinematics at every step: leg lengths
//!   outside the stroke and positions outside the channel limits are counted
//!   ([`SixDofStep`], [`SixDofRun`]).
//!
//! ```
//! use mca_cueing::sixdof::{SixDof, SixDofConfig};
//! use mca_cueing::MotionScenario;
//! let cfg = SixDofConfig::default().with_horizons(60, 3).validate()?;
//! let drive = MotionScenario::builtin_lap(cfg.dt())?.truncated(300)?;
//! let run = mca_cueing::sixdof::simulate(&cfg, &drive)?;
//! assert_eq!((run.leg_violations, run.cartesian_violations), (0, 0));
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::algorithm::{CueingAlgorithm, PlatformCommand, StepDiagnostics};
use crate::channel::{Channel, PerChannel};
use crate::config::{CueingConfig, ValidatedConfig, WashoutConfig, six_dof_channel_presets};
use crate::controller::MpcCueing;
use crate::error::CueingError;
use crate::metrics::Metrics;
use crate::motion::{MotionCommand, MotionSample, MotionScenario};
use crate::runner::{ClosedLoop, Step, StepObserver, Stepped};
use crate::trajectory::Trajectory;
use crate::washout::Washout;
pub use mca_hexapod::GeometryPreset;
use mca_hexapod::{BoxCheck, Geometry, InscribedBoxSettings, LegRateMonitor, LegRates, Pose};
use serde::Serialize;
use std::time::Instant;

pub use crate::actuators::STROKE_MARGIN;
pub use crate::leg_envelope::{BrakingState, LegEnvelope, LegEnvelopeStats};
pub use crate::legs::{
    LEGS_ACCELERATION, LEGS_AXES, LegsCoupler, LegsSettings, LegsStats, LimitsMode,
};

/// The shape of the default box (order `x, y, z, roll, pitch, yaw`): fractions of the per-axis
/// reach [`LEGS_AXES`] (Table I's 0.15 m and 0.1047 rad on every axis), the point a box-shape
/// search chose by fidelity on library v2's training drives under the certificate
/// (`mca_tuning::box_shape`, GA seed 1, chosen over seed 2 on the validation drives;
/// docs/six-dof.md §3). [`derive_box`] scales it.
pub const BOX_SHAPE: [f64; 6] = [
    0.8800951879137171,
    0.48874013879848477,
    0.20537282029146386,
    0.615503301395961,
    0.7337612431344271,
    0.8768242064679641,
];

/// The default position box of a geometry (order `x, y, z, roll, pitch, yaw`; m and rad): the
/// largest certified box along the tuned shape, capped at the per-axis reach. The box
/// `b(s)_i = min(s · BOX_SHAPE_i, 1) · LEGS_AXES_i` ([`BOX_SHAPE`], [`LEGS_AXES`]) for the
/// largest `s` (to a relative 1e-3, by bisection) for which [`Geometry::check_box`] certifies
/// it with the stroke margin `margin`, rounded down to 4 decimals. Where the shape itself is
/// not certified (`s < 1`, the midsize hexapod: `s ≈ 0.95`) this is
/// [`derive_box_along`] of the shape; on a platform whose legs hold more, the axes grow
/// together until each reaches its [`LEGS_AXES`] value (a platform that holds [`LEGS_AXES`]
/// whole, SIMONA, gets Table I on every axis).
///
/// # Errors
/// [`CueingError::InvalidConfig`] if not even 0.1 % of the shape is certified for this
/// geometry; the hexapod's errors for invalid settings.
pub fn derive_box(geometry: &Geometry, margin: f64) -> Result<[f64; 6], CueingError> {
    let settings = InscribedBoxSettings {
        stroke_margin: margin,
        ..InscribedBoxSettings::default()
    };
    let certified = |h: &[f64; 6]| -> Result<bool, CueingError> {
        Ok(geometry.check_box(h, &settings)?.is_certified())
    };
    // The cap itself (every axis at its reach) is the largest box of the path.
    if certified(&LEGS_AXES)? {
        return Ok(LEGS_AXES);
    }
    let shape: [f64; 6] = std::array::from_fn(|i| BOX_SHAPE[i] * LEGS_AXES[i]);
    if !certified(&shape.map(|w| 1e-3 * w))? {
        return Err(crate::error::field_err(
            "geometry",
            "…",
            "not even 0.1 % of the default box shape is inside the legs' strokes",
        ));
    }
    if !certified(&shape)? {
        return derive_box_along(geometry, &shape, margin);
    }
    // Beyond the shape: s from 1 to the s at which every axis is capped.
    let s_cap = 1.0 / BOX_SHAPE.iter().copied().fold(f64::INFINITY, f64::min);
    let at = |t: f64| {
        let s = 1.0 + t * (s_cap - 1.0);
        std::array::from_fn(|i| (s * BOX_SHAPE[i]).min(1.0) * LEGS_AXES[i])
    };
    let b = largest_certified(geometry, &settings, at)?;
    Ok(b.map(|h| round_down(h, 1e4)))
}

/// `at(s)` for the largest `s ∈ [0, 1]` (to a relative 1e-3, by bisection; 1 itself if it is
/// certified) for which [`Geometry::check_box`] certifies the box `at(s)`, assuming `at(0)` is
/// certified and the boxes grow with `s`.
fn largest_certified(
    geometry: &Geometry,
    settings: &InscribedBoxSettings,
    at: impl Fn(f64) -> [f64; 6],
) -> Result<[f64; 6], CueingError> {
    let ok = |s: f64| -> Result<bool, CueingError> {
        Ok(geometry.check_box(&at(s), settings)?.is_certified())
    };
    if ok(1.0)? {
        return Ok(at(1.0));
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    while hi - lo > 1e-3 * hi {
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(at(lo))
}

/// The largest certified box of the shape `shape` (half-widths, order `x, y, z, roll, pitch,
/// yaw`; m and rad): `s · shape` for the largest `s ≤ 1` (so no axis exceeds `shape`; to a
/// relative 1e-3, by bisection) for which [`Geometry::check_box`] certifies it with the stroke
/// margin `margin`, rounded down to 4 decimals as the defaults are. What a box-shape search
/// (`mca_tuning::box_shape`) evaluates.
///
/// # Errors
/// [`CueingError::InvalidConfig`] naming `shape` if a value is not finite and positive; the
/// hexapod's errors for invalid settings.
pub fn derive_box_along(
    geometry: &Geometry,
    shape: &[f64; 6],
    margin: f64,
) -> Result<[f64; 6], CueingError> {
    if shape.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(crate::error::field_err(
            "shape",
            format!("{shape:?}"),
            "every half-width must be finite and positive",
        ));
    }
    let settings = InscribedBoxSettings {
        stroke_margin: margin,
        ..InscribedBoxSettings::default()
    };
    let b = largest_certified(geometry, &settings, |s| shape.map(|w| s * w))?;
    Ok(b.map(|h| round_down(h, 1e4)))
}

/// [`derive_box`] for the crate's midsize geometry ([`Geometry::midsize`]) with
/// [`STROKE_MARGIN`] (scale 0.948 of the shape [`BOX_SHAPE`] of [`LEGS_AXES`]): the position
/// limits of [`SixDofConfig::default`] (order `x, y, z, roll, pitch, yaw`; m and rad: surge
/// ±12.51 cm, sway ±6.95 cm, heave ±2.92 cm, roll ±3.50°, pitch ±4.17°, yaw ±4.98°). A test
/// re-derives them; [`SixDofConfig::validate`] certifies them.
pub const MIDSIZE_BOX: [f64; 6] = [0.1251, 0.0695, 0.0292, 0.0611, 0.0728, 0.087];

/// The velocity limit (m/s on the translations, rad/s on the rotations) of every axis of the
/// shipped 6-DoF default: about twice the largest rate the shipped 6-DoF MPC reaches on the
/// 6-DoF drive library (0.12 rad/s of pitch on `city`), and low enough to leave most of the legs'
/// acceleration to the accelerations ([`derive_rates`]).
pub const SIX_DOF_VELOCITY: f64 = 0.25;

/// The acceleration limits of the whole platform for a common velocity limit `velocity` on every
/// axis: the largest common acceleration limit (m/s² and rad/s², to a relative 1e-4, by
/// bisection) for which [`crate::actuators::check`] certifies the position box `half_widths`
/// with these rates at sample time `dt`. Returns `(velocity, acceleration)`, order `x, y, z,
/// roll, pitch, yaw`.
///
/// # Errors
/// [`CueingError::InvalidConfig`] if no positive acceleration is certified with `velocity`; the
/// hexapod's errors.
pub fn derive_rates(
    geometry: &Geometry,
    half_widths: &[f64; 6],
    velocity: f64,
    dt: f64,
) -> Result<([f64; 6], [f64; 6]), CueingError> {
    let ok = |a: f64| -> Result<bool, CueingError> {
        let l = crate::actuators::uniform_limits(half_widths, velocity, a);
        Ok(crate::actuators::check(geometry, &l, dt)?.is_none())
    };
    let mut hi = 1.0;
    while hi < 1e6 && ok(hi)? {
        hi *= 2.0;
    }
    let lo = crate::actuators::bisect_largest(0.0, hi, ok)?;
    if lo <= 0.0 {
        return Err(crate::error::field_err(
            "geometry",
            velocity,
            "no positive acceleration limits are certified for the legs with this position box \
             and velocity",
        ));
    }
    Ok(([velocity; 6], [lo; 6]))
}

/// [`derive_rates`] for the crate's midsize geometry, [`MIDSIZE_BOX`], [`SIX_DOF_VELOCITY`] and
/// dt = 0.01 s, the acceleration rounded down to 3 digits: the rate and acceleration limits of
/// [`SixDofConfig::default`] (`(velocity, acceleration)`, order `x, y, z, roll, pitch, yaw`; m/s
/// or rad/s, m/s² or rad/s²). A test re-derives them; [`SixDofConfig::validate`] certifies them.
// 6.28 m/s² is the derived acceleration (rounded down to 3 digits), not 2π.
#[allow(clippy::approx_constant)]
pub const MIDSIZE_RATES: ([f64; 6], [f64; 6]) = ([SIX_DOF_VELOCITY; 6], [6.28; 6]);

/// The default limits of the 6-DoF channels on one hexapod: what a channel takes when its table
/// does not set them (docs/six-dof.md §3c). Every number is derived from the geometry by the
/// same path: [`derive_box`] and [`derive_rates`] for `limits = "box"`,
/// [`crate::legs::derive_acceleration`] over [`LEGS_AXES`] for `limits = "legs"`, each rounded
/// down ([`PlatformDefaults::derive`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatformDefaults {
    /// The certified position box (order `x, y, z, roll, pitch, yaw`; m, rad).
    pub box_half_widths: [f64; 6],
    /// The rate and acceleration limits certified with that box (`(velocity, acceleration)`).
    pub box_rates: ([f64; 6], [f64; 6]),
    /// The velocity limit (m/s, rad/s) of `limits = "legs"` on every axis.
    pub legs_velocity: f64,
    /// The acceleration limit (m/s², rad/s²) of `limits = "legs"`, certified with
    /// [`PlatformDefaults::legs_velocity`] over [`LEGS_AXES`].
    pub legs_acceleration: f64,
}

/// The common velocity limit of the defaults over the position domain `axes`: [`SIX_DOF_VELOCITY`]
/// if the legs follow it on every axis at once (with an acceleration limit of 1e-3), otherwise
/// the largest velocity they do follow rounded down to 2 significant digits (bisection to
/// 0.2 %, then the one 2-digit value in the last bracket checked). `rates_only`: certify over
/// `axes` as a domain ([`crate::actuators::check_rates_only`], legs mode) instead of with the
/// box ([`crate::actuators::check`]).
fn default_velocity(
    geometry: &Geometry,
    axes: &[f64; 6],
    dt: f64,
    rates_only: bool,
) -> Result<f64, CueingError> {
    let ok = |v: f64| -> Result<bool, CueingError> {
        let l = crate::actuators::uniform_limits(axes, v, 1e-3);
        Ok(if rates_only {
            crate::actuators::check_rates_only(geometry, &l, dt)?.is_none()
        } else {
            crate::actuators::check(geometry, &l, dt)?.is_none()
        })
    };
    if ok(SIX_DOF_VELOCITY)? {
        return Ok(SIX_DOF_VELOCITY);
    }
    // Bisection to 0.2 % (enough for 2 digits; each step is a certification).
    let (mut lo, mut hi) = (0.0, SIX_DOF_VELOCITY);
    while hi - lo > 2e-3 * hi {
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    if lo <= 0.0 {
        return Err(crate::error::field_err(
            "geometry",
            axes,
            "no positive velocity limit is certified for the legs over this position box",
        ));
    }
    // The answer is the largest 2-digit value ≤ the largest certified velocity in [lo, hi): at
    // most one 2-digit value lies in (lo, hi) (their spacing is ≥ 1 % of the value).
    let scale = 10f64.powi(1 - lo.log10().floor() as i32);
    let below = round_down(lo, scale);
    let next = (below * scale + 1.0).round() / scale;
    Ok(if next < hi && ok(next)? { next } else { below })
}

/// [`PlatformDefaults::derive`] for the midsize hexapod at 0.01 s: [`MIDSIZE_BOX`],
/// [`MIDSIZE_RATES`], [`SIX_DOF_VELOCITY`] and [`LEGS_ACCELERATION`] (the preset file holds the
/// box-mode ones).
pub const MIDSIZE_DEFAULTS: PlatformDefaults = PlatformDefaults {
    box_half_widths: MIDSIZE_BOX,
    box_rates: MIDSIZE_RATES,
    legs_velocity: SIX_DOF_VELOCITY,
    legs_acceleration: LEGS_ACCELERATION,
};

/// [`PlatformDefaults::derive`] for [`Geometry::simona`] at 0.01 s: Table I's 0.15 m and
/// 0.1047 rad on every axis (certified: [`derive_box`] stops at its cap [`LEGS_AXES`]), 0.2 m/s or rad/s
/// (its legs do not follow [`SIX_DOF_VELOCITY`] on every axis at once with the assumed 1 m/s)
/// and 1.74 m/s² or rad/s² (its legs' 10 m/s²), the same in both modes (the legs-mode domain
/// [`LEGS_AXES`] is this box). A test checks each certified and the next value on its rounding
/// grid not.
pub const SIMONA_DEFAULTS: PlatformDefaults = PlatformDefaults {
    box_half_widths: [0.15, 0.15, 0.15, 0.1047, 0.1047, 0.1047],
    box_rates: ([0.2; 6], [1.74; 6]),
    legs_velocity: 0.2,
    legs_acceleration: 1.74,
};

/// `x` rounded down to a multiple of `1/scale` (a value already on the grid is kept).
fn round_down(x: f64, scale: f64) -> f64 {
    let mut n = (x * scale).round();
    if n / scale > x {
        n -= 1.0;
    }
    n / scale
}

/// `x > 0` rounded down to three significant digits.
fn round_down_3(x: f64) -> f64 {
    round_down(x, 10f64.powi(2 - x.log10().floor() as i32))
}

impl PlatformDefaults {
    /// The defaults of `geometry` at sample time `dt`: [`derive_box`] with [`STROKE_MARGIN`]
    /// (rounded down to 4 decimals); the common velocity limit [`SIX_DOF_VELOCITY`], or the largest
    /// the legs follow if they do not follow that one (`default_velocity`, 2 significant
    /// digits); [`derive_rates`] over the box with that velocity; the legs-mode velocity the
    /// same way over [`LEGS_AXES`] and its acceleration by
    /// [`crate::legs::derive_acceleration`]; both accelerations rounded down to 3 significant
    /// digits. (For the midsize hexapod at 0.01 s this gives exactly [`MIDSIZE_BOX`],
    /// [`MIDSIZE_RATES`] and [`LEGS_ACCELERATION`] with [`SIX_DOF_VELOCITY`]: a test.)
    ///
    /// # Errors
    /// Those of the derivations (a geometry whose legs cannot hold Table I's longitudinal box).
    pub fn derive(geometry: &Geometry, dt: f64) -> Result<Self, CueingError> {
        let box_half_widths = derive_box(geometry, STROKE_MARGIN)?;
        let box_rates = Self::box_rates(geometry, &box_half_widths, dt)?;
        let legs_velocity = default_velocity(geometry, &LEGS_AXES, dt, true)?;
        let legs = crate::legs::derive_acceleration(geometry, &LEGS_AXES, legs_velocity, dt)?;
        Ok(Self {
            box_half_widths,
            box_rates,
            legs_velocity,
            legs_acceleration: round_down_3(legs),
        })
    }

    /// The rates of the defaults for a given position box `half_widths`, as
    /// [`PlatformDefaults::derive`] gives them for its own box: the common velocity limit
    /// ([`SIX_DOF_VELOCITY`] or the largest the legs follow, 2 significant digits) and the
    /// largest common acceleration certified with it ([`derive_rates`]), rounded down to 3
    /// significant digits. Returns `(velocity, acceleration)`, order `x, y, z, roll, pitch, yaw`.
    ///
    /// # Errors
    /// Those of the derivations (no positive velocity or acceleration is certified).
    pub fn box_rates(
        geometry: &Geometry,
        half_widths: &[f64; 6],
        dt: f64,
    ) -> Result<([f64; 6], [f64; 6]), CueingError> {
        let velocity = default_velocity(geometry, half_widths, dt, false)?;
        let (v, a) = derive_rates(geometry, half_widths, velocity, dt)?;
        Ok((v, a.map(round_down_3)))
    }

    /// The defaults of a built-in geometry at the presets' `dt = 0.01` s: [`MIDSIZE_DEFAULTS`]
    /// or [`SIMONA_DEFAULTS`], the results of [`PlatformDefaults::derive`] shipped as
    /// constants (deriving takes seconds; the tests re-derive the midsize ones and check the SIMONA
    /// ones tight).
    pub const fn of(preset: GeometryPreset) -> Self {
        match preset {
            GeometryPreset::Midsize => MIDSIZE_DEFAULTS,
            GeometryPreset::Simona => SIMONA_DEFAULTS,
        }
    }
}

/// The per-channel configurations of a 6-DoF controller ([`PerChannel`], indexed by
/// [`Channel`]), one table each in TOML (`[longitudinal]`, `[lateral]`, `[vertical]`, `[yaw]`,
/// each a [`CueingConfig`]). A missing
/// table or field takes **that channel's** default ([`channel_default`]; e.g. `[lateral]` with
/// only `np = 300` keeps the lateral limits of [`MIDSIZE_BOX`]); unknown tables and fields are
/// errors naming them.
///
/// ```
/// use mca_cueing::sixdof::{SixDofConfig, MIDSIZE_BOX};
/// use mca_cueing::Channel::Lateral;
/// let c = SixDofConfig::from_toml_str("[lateral]\nnp = 300\n[lateral.weights]\nf_hat = 2.0\n")?;
/// assert_eq!((c[Lateral].np, c[Lateral].weights.f_hat), (300, 2.0));
/// assert_eq!(c[Lateral].limits.x_max, MIDSIZE_BOX[1]);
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
/// position limits from [`MIDSIZE_BOX`] and its rate and acceleration limits from
/// [`MIDSIZE_RATES`] (certified together against the legs), and the per-channel controllers of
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
    /// hexapod ([`PlatformDefaults::box_half_widths`], [`MIDSIZE_BOX`] on the midsize one), in
    /// [`Channel::ALL`] order, translation before rotation, each as
    /// `lateral.limits.x_max = 0.5 is above the default 0.0695`: why a box that is not certified
    /// may fail.
    pub fn above_default_box(&self) -> Vec<String> {
        let default_box = PlatformDefaults::of(self.platform).box_half_widths;
        let mut out = Vec::new();
        for c in Channel::ALL {
            let (t, r) = c.hexapod_axes();
            let l = &self.get(c).limits;
            if let Some(t) = t
                && l.x_max > default_box[t.index()]
            {
                out.push(format!(
                    "{c}.limits.x_max = {} is above the default {}",
                    l.x_max,
                    default_box[t.index()]
                ));
            }
            if let Some(r) = r
                && l.theta_max > default_box[r.index()]
            {
                out.push(format!(
                    "{c}.limits.theta_max = {} is above the default {}",
                    l.theta_max,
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
            l.a_max = t.map_or(a[0], |t| a[t.index()]);
            l.alpha_max = r.map_or(a[0], |r| a[r.index()]);
            if let Some(t) = t {
                l.x_max = axes[t.index()];
                l.v_max = v[t.index()];
            }
            if let Some(r) = r {
                l.theta_max = axes[r.index()];
                l.w_max = v[r.index()];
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
            let toml::Value::Table(user) = user else {
                return Err(parse(format!("`{c}` must be a table ([{c}])")));
            };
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
                given("pitch_target_tau"),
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
                cfg.pitch_target_tau = fitted.pitch_target_tau;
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

    /// Validate every channel (errors name the channel: `lateral.limits.x_max`), check that they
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
fn per_channel<T, E>(f: impl FnMut(Channel) -> Result<T, E>) -> Result<[T; 4], E> {
    PerChannel::try_new(f).map(PerChannel::into_array)
}

/// The position box (order `x, y, z, roll, pitch, yaw`) of the channels' limits.
fn position_box(channels: &[ValidatedConfig; 4]) -> [f64; 6] {
    let mut h = [0.0; 6];
    for (c, cfg) in Channel::ALL.iter().zip(channels) {
        let (t, r) = c.hexapod_axes();
        if let Some(t) = t {
            h[t.index()] = cfg.limits().x_max;
        }
        if let Some(r) = r {
            h[r.index()] = cfg.limits().theta_max;
        }
    }
    h
}

/// A validated [`SixDofConfig`]: four validated channel configurations and the certified box.
#[derive(Clone, Debug)]
pub struct ValidatedSixDof {
    channels: [ValidatedConfig; 4],
    geometry: Geometry,
    half_widths: [f64; 6],
    limits: LimitsMode,
    legs: LegsSettings,
    platform: GeometryPreset,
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
    /// The 6-DoF algorithm of four channel algorithms (in [`Channel::ALL`] order) on this
    /// configuration's platform: its `dt`, geometry and box ([`SixDof::new`]). With
    /// `limits = "legs"` and an MPC on every channel
    /// ([`CueingAlgorithm::coupled_step_mut`]), the channels are stepped through one coupled QP
    /// with the leg rows ([`LegsCoupler`]); other algorithms (the washout) run as with the box,
    /// inside each axis's own limits.
    pub fn platform<A: CueingAlgorithm>(
        &self,
        name: impl Into<String>,
        mut channels: [A; 4],
    ) -> Result<SixDof<A>, CueingError> {
        let coupled = self.limits == LimitsMode::Legs
            && channels.iter_mut().all(|a| a.coupled_step_mut().is_some());
        let mut six = SixDof::new(
            name,
            channels,
            self.dt(),
            self.geometry.clone(),
            self.half_widths,
        )?;
        if coupled {
            six.coupler = Some(Box::new(LegsCoupler::new(
                &self.channels,
                &self.geometry,
                &self.legs,
            )?));
        }
        if self.limits == LimitsMode::Legs {
            if let Some(a) = six.channels.iter().find(|a| a.braking_command().is_none()) {
                return Err(crate::error::field_err(
                    "limits",
                    a.name(),
                    "the leg-space envelope (limits = \"legs\") needs channel algorithms that \
                     propose and commit their steps (the MPC, the washout)",
                ));
            }
            six.leg_envelope = Some(LegEnvelope::new(&self.channels, &self.geometry)?);
        }
        Ok(six)
    }
}

/// What one 6-DoF step did besides its command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SixDofStep {
    /// The pose `[x, y, z, φ, θ, ψ]` (body frame, m and rad) at `t_{k+1}`, after the command.
    pub pose: [f64; 6],
    /// The six actuator lengths (m) at that pose.
    pub legs: [f64; 6],
    /// Whether a leg is outside its stroke `[L_min, L_max]` at that pose, or its finite-difference
    /// speed or acceleration beyond the actuators' limits ([`SixDofStep::leg_rates`]).
    pub leg_violation: bool,
    /// The legs' finite-difference speeds and accelerations at this step and whether they
    /// violate the actuators' limits ([`mca_hexapod::LegRateMonitor`]).
    pub leg_rates: LegRates,
    /// Whether a position is outside its channel limit (tolerance 1e-9 relative).
    pub cartesian_violation: bool,
    /// Whether the leg-space envelope ([`crate::leg_envelope`], `limits = "legs"`) replaced the
    /// channels' command, because its state was not stoppable with every leg inside its stroke.
    pub leg_envelope: bool,
    /// The channels' commands (channel frame, [`Channel::project`]'s frame).
    pub commands: [PlatformCommand; 4],
    /// The channels' diagnostics.
    pub diagnostics: [StepDiagnostics; 4],
    /// Wall-clock time of each channel's step (µs).
    pub channel_us: [f64; 4],
}

/// A 6-DoF cueing algorithm: one [`CueingAlgorithm`] per channel (in [`Channel::ALL`] order),
/// the pose integration and the inverse-kinematics check of every commanded pose.
pub struct SixDof<A> {
    channels: [A; 4],
    name: String,
    dt: f64,
    geometry: Geometry,
    half_widths: [f64; 6],
    // Body-frame positions and speeds `[x, y, z, φ, θ, ψ]` and their rates.
    pos: [f64; 6],
    vel: [f64; 3],
    last: SixDofStep,
    rates: LegRateMonitor,
    neutral_legs: [f64; 6],
    // The coupled QP of legs mode (`None`: each channel steps on its own).
    coupler: Option<Box<LegsCoupler>>,
    // The leg-space envelope of legs mode (`None`: the per-channel envelopes and the
    // certified box keep the legs inside).
    leg_envelope: Option<LegEnvelope>,
    leg_envelope_off: bool,
}

impl<A> std::fmt::Debug for SixDof<A> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SixDof")
            .field("name", &self.name)
            .field("dt", &self.dt)
            .finish()
    }
}

impl<A: CueingAlgorithm> SixDof<A> {
    /// The 6-DoF algorithm of four channel algorithms (in [`Channel::ALL`] order) at sample time
    /// `dt`, checked against `geometry` and the position box `half_widths` (order `x, y, z,
    /// roll, pitch, yaw`).
    ///
    /// # Errors
    /// `dt` not finite and positive.
    pub fn new(
        name: impl Into<String>,
        channels: [A; 4],
        dt: f64,
        geometry: Geometry,
        half_widths: [f64; 6],
    ) -> Result<Self, CueingError> {
        let neutral_legs = geometry.leg_lengths(&Pose::NEUTRAL)?;
        let rates = LegRateMonitor::new(&geometry, dt)?.at_rest(neutral_legs);
        Ok(Self {
            channels,
            name: name.into(),
            dt,
            geometry,
            half_widths,
            pos: [0.0; 6],
            vel: [0.0; 3],
            last: SixDofStep::default(),
            rates,
            neutral_legs,
            coupler: None,
            leg_envelope: None,
            leg_envelope_off: false,
        })
    }

    /// The channel algorithms.
    pub fn channels(&self) -> &[A; 4] {
        &self.channels
    }
    /// The channel algorithms, mutably (e.g. to load a preview).
    pub fn channels_mut(&mut self) -> &mut [A; 4] {
        &mut self.channels
    }
    /// Name for reports.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// What the last step did.
    pub fn last(&self) -> &SixDofStep {
        &self.last
    }
    /// The coupled leg-constrained QP (`limits = "legs"` with MPC channels; `None` otherwise).
    pub fn coupler(&self) -> Option<&LegsCoupler> {
        self.coupler.as_deref()
    }
    /// The leg-space envelope (`limits = "legs"`; `None` with the box).
    pub fn leg_envelope(&self) -> Option<&LegEnvelope> {
        self.leg_envelope.as_ref()
    }
    /// Switch the leg-space envelope off (`false`) or back on: for tests that show what it
    /// catches. With it off the channels' commands are sent as they are.
    pub fn set_leg_envelope_enabled(&mut self, on: bool) {
        self.leg_envelope_off = !on;
    }

    /// Consume a 6-DoF vehicle sample and return the platform command for `[t_k, t_k + dt)`.
    /// A non-finite sample is an error and changes nothing; otherwise every channel steps (each
    /// keeps its own safety envelope), and the resulting pose is checked.
    pub fn step(&mut self, sample: &MotionSample) -> Result<MotionCommand, CueingError> {
        sample.validate()?;
        let mut cmd = MotionCommand::default();
        let supervised = self.leg_envelope.is_some();
        if let Some(coupler) = self.coupler.as_mut() {
            // One QP for all channels: its time is shared out equally in `channel_us`. The
            // coupler proposes the channels' steps; the leg-space envelope commits them.
            let start = Instant::now();
            let mut out = [PlatformCommand::default(); 4];
            coupler.step(&mut self.channels, sample, &self.pos, &self.vel, &mut out)?;
            let us = start.elapsed().as_secs_f64() * 1e6 / 4.0;
            self.last.channel_us = [us; 4];
            self.last.commands = out;
        } else {
            for (c, algo) in Channel::ALL.iter().zip(self.channels.iter_mut()) {
                let start = Instant::now();
                let s = c.project(sample);
                let u = if supervised {
                    algo.propose(&s)?
                } else {
                    algo.step(&s)?
                };
                self.last.channel_us[c.index()] = start.elapsed().as_secs_f64() * 1e6;
                self.last.commands[c.index()] = u;
            }
        }
        self.last.leg_envelope = false;
        if supervised {
            self.supervise()?;
        }
        for (c, algo) in Channel::ALL.iter().zip(self.channels.iter()) {
            c.write_command(&self.last.commands[c.index()], &mut cmd);
            self.last.diagnostics[c.index()] = algo.diagnostics();
        }
        // Exact integration of the held command (the channel plants' integrators).
        let dt = self.dt;
        for i in 0..3 {
            self.pos[i] += self.vel[i] * dt + 0.5 * cmd.a[i] * dt * dt;
            self.vel[i] += cmd.a[i] * dt;
            self.pos[3 + i] += cmd.w[i] * dt;
        }
        self.last.pose = self.pos;
        // Body-frame pose and box share the order x, y, z, roll, pitch, yaw.
        self.last.cartesian_violation = self
            .pos
            .iter()
            .zip(&self.half_widths)
            .any(|(q, h)| q.abs() > h * (1.0 + 1e-9) + 1e-12);
        let legs = self
            .geometry
            .leg_lengths(&Pose::from_body_axes(&self.pos))?;
        let act = self.geometry.actuators();
        self.last.legs = legs;
        self.last.leg_rates = self.rates.push(&legs);
        let r = &self.last.leg_rates;
        self.last.leg_violation = r.speed_violation
            || r.acceleration_violation
            || legs
                .iter()
                .any(|&l| l < act.min_length || l > act.max_length);
        Ok(cmd)
    }

    /// Return every channel and the pose to rest.
    pub fn reset(&mut self) {
        for a in &mut self.channels {
            a.reset();
        }
        self.pos = [0.0; 6];
        self.vel = [0.0; 3];
        self.last = SixDofStep::default();
        self.rates.reset();
        self.rates = self.rates.clone().at_rest(self.neutral_legs);
        if let Some(c) = self.coupler.as_mut() {
            c.reset();
        }
        if let Some(e) = self.leg_envelope.as_mut() {
            e.reset();
        }
    }

    /// The leg-space envelope's half of a step in legs mode ([`crate::leg_envelope`]): the
    /// channels' proposed commands (`self.last.commands`) are sent if the state they lead to
    /// is stoppable with every leg inside its stroke; otherwise the stoppable blend nearest
    /// them towards the channels' braking commands. Commits every channel; what was sent is
    /// left in `self.last.commands`.
    fn supervise(&mut self) -> Result<(), CueingError> {
        let Some(env) = self.leg_envelope.as_mut() else {
            return Ok(());
        };
        let (pos, vel, dt) = (self.pos, self.vel, self.dt);
        let ok = |env: &LegEnvelope, cmds: &[PlatformCommand; 4]| {
            env.check(&BrakingState::after(&pos, &vel, &body_command(cmds), dt))
                .map(|c| c.stoppable)
        };
        let wanted = self.last.commands;
        let mut send = None;
        let (mut braked, mut unrecoverable) = (false, false);
        if !self.leg_envelope_off && !ok(env, &wanted)? {
            let mut brake = [PlatformCommand::default(); 4];
            for (b, a) in brake.iter_mut().zip(&self.channels) {
                // Checked when the envelope was built ([`ValidatedSixDof::platform`]).
                *b = a.braking_command().unwrap_or_default();
            }
            let mix = |l: f64| -> [PlatformCommand; 4] {
                std::array::from_fn(|i| PlatformCommand {
                    a_x: brake[i].a_x + l * (wanted[i].a_x - brake[i].a_x),
                    w_pitch: brake[i].w_pitch + l * (wanted[i].w_pitch - brake[i].w_pitch),
                })
            };
            if ok(env, &brake)? {
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..crate::leg_envelope::HALVINGS {
                    let m = 0.5 * (lo + hi);
                    if ok(env, &mix(m))? {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                braked = lo == 0.0;
                send = Some(mix(lo));
            } else {
                (braked, unrecoverable) = (true, true);
                send = Some(brake);
            }
        }
        for (i, a) in self.channels.iter_mut().enumerate() {
            self.last.commands[i] = a.commit(send.map(|s| s[i]))?;
        }
        if let Some(s) = send {
            // A channel's own envelope may move the replacement by its round-off tolerance:
            // what was sent is re-checked.
            let moved = s.iter().zip(&self.last.commands).any(|(x, y)| {
                (x.a_x - y.a_x).abs() > 1e-12 || (x.w_pitch - y.w_pitch).abs() > 1e-12
            });
            if moved && !ok(env, &self.last.commands)? {
                unrecoverable = true;
            }
        }
        env.count(send.is_some(), braked, unrecoverable);
        self.last.leg_envelope = send.is_some();
        Ok(())
    }
}

/// The body-frame command of four channel commands.
fn body_command(cmds: &[PlatformCommand; 4]) -> MotionCommand {
    let mut m = MotionCommand::default();
    for c in Channel::ALL {
        c.write_command(&cmds[c.index()], &mut m);
    }
    m
}

/// The four channel MPCs of a validated configuration, in [`Channel::ALL`] order; a channel in
/// `preview` mode reads its future from `preview` (without a recording it needs
/// [`MpcCueing::load_preview`] before stepping).
pub fn channel_mpcs(
    cfg: &ValidatedSixDof,
    preview: Option<&MotionScenario>,
) -> Result<[MpcCueing; 4], CueingError> {
    per_channel(|c| {
        let ch = cfg.channel(c);
        let mut m = MpcCueing::new(ch)?;
        if let (Some(s), crate::config::ReferenceMode::Preview) = (preview, ch.reference()) {
            m.load_preview(&s.channel(c)?)?;
        }
        Ok(m)
    })
}

/// The name of the 6-DoF MPC of `cfg` (`mpc6-NPxNC`, the longitudinal channel's horizons).
pub fn mpc_name(cfg: &ValidatedSixDof) -> String {
    let l = cfg.channel(Channel::Longitudinal);
    format!("mpc6-{}x{}", l.np(), l.nc())
}

/// The 6-DoF MPC of a validated configuration (one [`MpcCueing`] per channel,
/// [`channel_mpcs`]). A channel in `preview` mode needs
/// [`SixDof::channels_mut`]`[i].load_preview(&scenario.channel(c)?)` ([`simulate`] does it).
pub fn mpc(cfg: &ValidatedSixDof) -> Result<SixDof<MpcCueing>, CueingError> {
    cfg.platform(mpc_name(cfg), channel_mpcs(cfg, None)?)
}

/// The 6-DoF classical washout (Reid & Nahon): the washout of `washout` on every channel, in the
/// channel frame — translational high-pass, tilt coordination with its rate limit on the
/// longitudinal and lateral channels (none on the vertical and yaw channels, which have no tilt
/// axis: [`WashoutConfig::channel`]),
/// rotational high-pass — each through the safety envelope of its channel's limits in `cfg`;
/// the pose check is the same as the MPC's.
pub fn washout(
    cfg: &ValidatedSixDof,
    washout: &WashoutConfig,
) -> Result<SixDof<Washout>, CueingError> {
    let channels = per_channel(|c| {
        let w = WashoutConfig {
            channel: c,
            ..*washout
        };
        Ok::<_, CueingError>(
            Washout::new(&w.validate()?, cfg.dt())?.with_limits(cfg.channel(c).limits()),
        )
    })?;
    cfg.platform("washout6", channels)
}

/// A 6-DoF closed-loop run: the channel trajectories (each in its channel frame, as the
/// longitudinal runner makes them), the pose and actuator lengths per step, the violation counts
/// and per-channel metrics.
#[derive(Clone, Debug)]
pub struct SixDofRun {
    /// Name of the algorithm.
    pub algorithm: String,
    /// The channel trajectories, in [`Channel::ALL`] order.
    pub channels: [Trajectory; 4],
    /// Their metrics.
    pub metrics: [Metrics; 4],
    /// The pose `[x, y, z, φ, θ, ψ]` (body frame) at `t_k`, one row per sample (row 0 neutral).
    pub pose: Vec<[f64; 6]>,
    /// The actuator lengths at that pose (m).
    pub legs: Vec<[f64; 6]>,
    /// Wall-clock time of each whole 6-DoF step (all channels and the pose check), µs.
    pub step_us: Vec<f64>,
    /// Steps at which a leg was outside its stroke or beyond its speed or acceleration limit.
    pub leg_violations: usize,
    /// Steps at which a leg was faster than its actuator's limit (finite differences).
    pub leg_speed_violations: usize,
    /// Steps at which a leg accelerated beyond its actuator's limit (second differences).
    pub leg_acceleration_violations: usize,
    /// Largest |leg speed| (m/s) and |leg acceleration| (m/s²) over the run.
    pub leg_rate_peaks: (f64, f64),
    /// Steps at which a position was outside its channel limit.
    pub cartesian_violations: usize,
    /// Steps at which the leg-space envelope replaced the channels' command
    /// ([`SixDofStep::leg_envelope`]; 0 with the box).
    pub leg_envelope_steps: usize,
    /// Shortest and longest leg over the run (m).
    pub leg_range: (f64, f64),
}

impl SixDofRun {
    /// The trajectory of `channel`.
    pub fn trajectory(&self, channel: Channel) -> &Trajectory {
        &self.channels[channel.index()]
    }
    /// The metrics of `channel`.
    pub fn metrics(&self, channel: Channel) -> &Metrics {
        &self.metrics[channel.index()]
    }
    /// Total workspace violations, infeasible, envelope steps over the channels and the two
    /// pose checks: 0 for a safe run.
    pub fn violations(&self) -> usize {
        self.leg_violations
            + self.cartesian_violations
            + self
                .metrics
                .iter()
                .map(|m| m.workspace_violations)
                .sum::<usize>()
    }

    /// The columns of the pose CSV ([`SixDofRun::write_pose_csv`]).
    pub const POSE_COLUMNS: [&'static str; 14] = [
        "t", "x", "y", "z", "roll", "pitch", "yaw", "leg1", "leg2", "leg3", "leg4", "leg5", "leg6",
        "step_us",
    ];

    /// Write `t`, the pose and the six actuator lengths per step as CSV.
    pub fn write_pose_csv<W: std::io::Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "{}", Self::POSE_COLUMNS.join(","))?;
        let t = &self.channels[0].t;
        for k in 0..self.pose.len() {
            write!(w, "{}", t[k])?;
            for v in self.pose[k].iter().chain(&self.legs[k]) {
                write!(w, ",{v:e}")?;
            }
            writeln!(w, ",{:.3}", self.step_us[k])?;
        }
        Ok(())
    }
}

impl<A: CueingAlgorithm> Stepped for SixDof<A> {
    type Sample = MotionSample;
    type Command = MotionCommand;
    type Diagnostics = SixDofStep;
}

/// Run a 6-DoF algorithm over a recording (after [`SixDof::reset`]): every channel's closed loop
/// ([`ClosedLoop::recorder`], the runner every other command uses) records its trajectory from
/// the channel's own commands; the pose and legs are those the algorithm checked, aligned to
/// `t_k` (row 0 is neutral). `cfg` gives the channel loops (models, scaling, limits for the
/// metrics).
pub fn run<A: CueingAlgorithm>(
    algo: &mut SixDof<A>,
    scenario: &MotionScenario,
    cfg: &ValidatedSixDof,
) -> Result<SixDofRun, CueingError> {
    run_observed(algo, scenario, cfg, &mut ())
}

/// [`run`] with an observer ([`StepObserver`], as [`ClosedLoop::run_observed`]'s): it sees the
/// platform after its reset, before each step and after it with the 6-DoF sample, the body-frame
/// command, the [`SixDofStep`] and the whole step's time ([`SixDofRun::step_us`], taken around
/// [`SixDof::step`] alone).
pub fn run_observed<A, O>(
    algo: &mut SixDof<A>,
    scenario: &MotionScenario,
    cfg: &ValidatedSixDof,
    obs: &mut O,
) -> Result<SixDofRun, CueingError>
where
    A: CueingAlgorithm,
    O: StepObserver<SixDof<A>> + ?Sized,
{
    let n = scenario.len();
    let mut recs = per_channel(|c| {
        let l = ClosedLoop::from_config(cfg.channel(c))?;
        l.check_dt(scenario.dt())?;
        l.recorder(&format!("{}-{c}", algo.name()), n)
    })?;
    algo.reset();
    let neutral = cfg.geometry.leg_lengths(&Pose::NEUTRAL)?;
    let mut pose = Vec::with_capacity(n);
    let mut legs = Vec::with_capacity(n);
    let mut step_us = Vec::with_capacity(n);
    let (mut prev_pose, mut prev_legs) = ([0.0; 6], neutral);
    let (mut leg_v, mut cart_v, mut speed_v, mut acc_v, mut env_v) = (0, 0, 0, 0, 0);
    let (mut peak_s, mut peak_a) = (0.0f64, 0.0f64);
    let (mut lmin, mut lmax) = (f64::INFINITY, f64::NEG_INFINITY);
    obs.start(algo, n);
    for k in 0..n {
        let s = scenario.sample(k);
        obs.before_step(algo, k, &s);
        let (cmd, us) = crate::runner::timed(|| algo.step(&s));
        let cmd = cmd?;
        let st = *algo.last();
        for ((c, rec), a) in Channel::ALL.iter().zip(&mut recs).zip(algo.channels.iter()) {
            let i = c.index();
            rec.record(
                &c.project(&s),
                st.commands[i],
                st.diagnostics[i],
                st.channel_us[i],
                a.name(),
            )?;
        }
        pose.push(prev_pose);
        legs.push(prev_legs);
        step_us.push(us);
        leg_v += usize::from(st.leg_violation);
        speed_v += usize::from(st.leg_rates.speed_violation);
        acc_v += usize::from(st.leg_rates.acceleration_violation);
        for i in 0..6 {
            peak_s = peak_s.max(st.leg_rates.speed[i].abs());
            peak_a = peak_a.max(st.leg_rates.acceleration[i].abs());
        }
        cart_v += usize::from(st.cartesian_violation);
        env_v += usize::from(st.leg_envelope);
        for &l in &st.legs {
            lmin = lmin.min(l);
            lmax = lmax.max(l);
        }
        prev_pose = st.pose;
        prev_legs = st.legs;
        obs.after_step(algo, &Step::new(k, &s, &cmd, &st, us));
    }
    let channels: [Trajectory; 4] = recs.map(|r| r.finish());
    let metrics =
        Channel::ALL.map(|c| Metrics::compute(&channels[c.index()], cfg.channel(c).limits()));
    Ok(SixDofRun {
        algorithm: algo.name().to_string(),
        channels,
        metrics,
        pose,
        legs,
        step_us,
        leg_violations: leg_v,
        leg_speed_violations: speed_v,
        leg_acceleration_violations: acc_v,
        leg_rate_peaks: (peak_s, peak_a),
        cartesian_violations: cart_v,
        leg_envelope_steps: env_v,
        leg_range: (lmin, lmax),
    })
}

/// Build the 6-DoF MPC of `cfg` (loading the preview of channels in `preview` mode) and run it
/// over `scenario`.
pub fn simulate(
    cfg: &ValidatedSixDof,
    scenario: &MotionScenario,
) -> Result<SixDofRun, CueingError> {
    let mut algo = cfg.platform(mpc_name(cfg), channel_mpcs(cfg, Some(scenario))?)?;
    run(&mut algo, scenario, cfg)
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
                     (longitudinal.limits.x_max, lateral.limits.x_max, \
                     vertical.limits.x_max, lateral.limits.theta_max, \
                     longitudinal.limits.theta_max, yaw.limits.theta_max) are not \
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
