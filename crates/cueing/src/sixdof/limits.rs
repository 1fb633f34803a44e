//! The 6-DoF limits derived from the hexapod: the certified position box along [`BOX_SHAPE`]
//! ([`derive_box`], [`MIDSIZE_BOX`]), the rate and acceleration limits ([`derive_rates`],
//! [`MIDSIZE_RATES`]) and the per-platform defaults ([`PlatformDefaults`]).

use crate::actuators::STROKE_MARGIN;
use crate::error::CueingError;
use crate::legs::{LEGS_ACCELERATION, LEGS_AXES};
use mca_hexapod::{Geometry, GeometryPreset, InscribedBoxSettings};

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
/// limits of [`SixDofConfig::default`](crate::sixdof::SixDofConfig::default) (order `x, y, z, roll, pitch, yaw`; m and rad: surge
/// ±12.51 cm, sway ±6.95 cm, heave ±2.92 cm, roll ±3.50°, pitch ±4.17°, yaw ±4.98°). A test
/// re-derives them; [`SixDofConfig::validate`](crate::sixdof::SixDofConfig::validate) certifies them.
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
/// [`SixDofConfig::default`](crate::sixdof::SixDofConfig::default) (`(velocity, acceleration)`, order `x, y, z, roll, pitch, yaw`; m/s
/// or rad/s, m/s² or rad/s²). A test re-derives them; [`SixDofConfig::validate`](crate::sixdof::SixDofConfig::validate) certifies them.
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
