//! The channels' limits against the hexapod's actuators: every accepted configuration's position,
//! rate and acceleration limits are **certified** to keep every leg inside its stroke, speed and
//! acceleration limits, and a configuration that asks for more is refused, naming the field and
//! its largest admissible value.
//!
//! A channel's limits bound the pose coordinates of its axes (the longitudinal channel: surge
//! `x` and pitch `θ`): positions `|q| ≤ x_max, θ_max`, rates `|q̇| ≤ v_max, w_max` and
//! accelerations `|q̈| ≤ a_max, α_max`. The controllers keep all of them at every step (the MPC's
//! constraints, and the safety envelope of [`crate::envelope`] whatever the controller wanted).
//! Together they form a position box and a [`RateBox`] that [`Geometry::check_box`] and
//! [`Geometry::check_rates`] prove safe for the legs (see [`mca_hexapod::rates`]): the
//! translation moves between two samples by at most `v_max·dt/2` beyond the positions at the
//! samples, so the rates are certified on the position box widened by that much. The envelope's
//! stoppability test (every state can brake to rest inside the Cartesian limits at `a_max`,
//! `α_max`) is then a stoppability test in leg space: the braking path stays in the certified
//! boxes, so every leg can stop inside its stroke without exceeding its speed or acceleration
//! limit.

use crate::error::field_err;
use crate::error::{CueingError, num};
use mca_hexapod::{
    Axis, BoxCheck, Geometry, InscribedBoxSettings, LegQuantity, RateBox, RateCheck,
};

/// Stroke margin (m) of every certified position box: legs stay at least 1 cm from their end
/// stops.
pub const STROKE_MARGIN: f64 = 0.01;

/// What a limit bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// A position (m or rad).
    Position,
    /// A rate (m/s or rad/s).
    Velocity,
    /// An acceleration (m/s² or rad/s²).
    Acceleration,
}

/// One limit of a configuration on one axis of the hexapod.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisLimit {
    /// The configuration field (e.g. `"lateral.limits.velocity_max"`).
    pub field: String,
    /// The hexapod axis it bounds.
    pub axis: Axis,
    /// Position, rate or acceleration.
    pub bound: Bound,
    /// Its value.
    pub value: f64,
}

/// The limits of a position box `half_widths` (order `x, y, z, roll, pitch, yaw`) with one
/// velocity limit and one acceleration limit on every axis (no configuration field named): what
/// the rate derivations ([`crate::sixdof::derive_rates`], [`crate::legs::derive_acceleration`])
/// certify.
pub fn uniform_limits(half_widths: &[f64; 6], velocity: f64, acceleration: f64) -> Vec<AxisLimit> {
    let mut out = Vec::with_capacity(18);
    for axis in Axis::ALL {
        for (bound, value) in [
            (Bound::Position, half_widths[axis.index()]),
            (Bound::Velocity, velocity),
            (Bound::Acceleration, acceleration),
        ] {
            out.push(AxisLimit {
                field: String::new(),
                axis,
                bound,
                value,
            });
        }
    }
    out
}

/// The largest `x` in `(lo, hi]` for which `ok(x)` holds, to a relative `1e-4` of `hi`, by
/// bisection, assuming `ok` holds at `lo` (returned when it holds nowhere above) and is monotone.
pub(crate) fn bisect_largest(
    mut lo: f64,
    mut hi: f64,
    ok: impl Fn(f64) -> Result<bool, CueingError>,
) -> Result<f64, CueingError> {
    while hi - lo > 1e-4 * hi {
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// The position half-widths and rate box of a set of limits (axes without a limit are pinned at
/// neutral and at rest).
pub fn boxes(limits: &[AxisLimit]) -> ([f64; 6], RateBox) {
    let mut h = [0.0; 6];
    let mut r = RateBox {
        velocity: [0.0; 6],
        acceleration: [0.0; 6],
    };
    for l in limits {
        let i = l.axis.index();
        match l.bound {
            Bound::Position => h[i] = l.value,
            Bound::Velocity => r.velocity[i] = l.value,
            Bound::Acceleration => r.acceleration[i] = l.value,
        }
    }
    (h, r)
}

/// Why a set of limits is not certified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Failure {
    /// A pose of the position box puts a leg outside the stroke shrunk by [`STROKE_MARGIN`].
    Stroke {
        /// The leg (0-based).
        leg: usize,
        /// Its length there (m).
        length: f64,
    },
    /// Rates of the box drive a leg beyond its speed or acceleration limit.
    Rate {
        /// The leg (0-based).
        leg: usize,
        /// Speed or acceleration.
        quantity: LegQuantity,
        /// The value reached (m/s or m/s²).
        value: f64,
        /// The actuator limit.
        limit: f64,
    },
    /// The proof ran out of budget (not certified).
    Undecided,
}

/// Check a set of limits against `geometry` at sample time `dt`: `None` if certified.
pub fn check(
    geometry: &Geometry,
    limits: &[AxisLimit],
    dt: f64,
) -> Result<Option<Failure>, CueingError> {
    check_parts(geometry, limits, dt, true)
}

/// [`check`] of the rate and acceleration limits alone, over the position box of `limits`
/// taken as the domain of poses (not certified itself): the 6-DoF MPC in legs mode, whose leg
/// rows keep the legs inside their strokes, certifies its rates this way.
pub fn check_rates_only(
    geometry: &Geometry,
    limits: &[AxisLimit],
    dt: f64,
) -> Result<Option<Failure>, CueingError> {
    check_parts(geometry, limits, dt, false)
}

/// [`check`], with or without the position box (the rates alone when the positions are known to
/// be certified).
fn check_parts(
    geometry: &Geometry,
    limits: &[AxisLimit],
    dt: f64,
    positions: bool,
) -> Result<Option<Failure>, CueingError> {
    let (h, rates) = boxes(limits);
    let settings = InscribedBoxSettings {
        stroke_margin: STROKE_MARGIN,
        ..InscribedBoxSettings::default()
    };
    if !positions {
        return rate_failure(geometry, h, &rates, dt, &settings);
    }
    match geometry.check_box(&h, &settings)? {
        BoxCheck::Certified { .. } => {}
        BoxCheck::Violated { violation, .. } => {
            return Ok(Some(Failure::Stroke {
                leg: violation.leg,
                length: violation.length,
            }));
        }
        BoxCheck::Undecided { .. } => return Ok(Some(Failure::Undecided)),
    }
    rate_failure(geometry, h, &rates, dt, &settings)
}

fn rate_failure(
    geometry: &Geometry,
    h: [f64; 6],
    rates: &RateBox,
    dt: f64,
    settings: &InscribedBoxSettings,
) -> Result<Option<Failure>, CueingError> {
    let mut widened = h;
    for i in 0..3 {
        widened[i] += 0.5 * rates.velocity[i] * dt;
    }
    Ok(match geometry.check_rates(&widened, rates, settings)? {
        RateCheck::Certified { .. } => None,
        RateCheck::Violated { violation, .. } => Some(Failure::Rate {
            leg: violation.leg,
            quantity: violation.quantity,
            value: violation.value,
            limit: violation.limit,
        }),
        RateCheck::Undecided { .. } => Some(Failure::Undecided),
    })
}

/// The largest value of `limits[index]` (the others as given) that [`check`] certifies, found by
/// bisection on `[0, value]` to a relative 1e-4 and rounded down to 4 significant digits; `None`
/// if even a tiny value is not certified.
pub fn largest_admissible(
    geometry: &Geometry,
    limits: &[AxisLimit],
    index: usize,
    dt: f64,
) -> Result<Option<f64>, CueingError> {
    let mut trial = limits.to_vec();
    // Varying a rate leaves the position box as it is: check it once.
    let positions = limits[index].bound == Bound::Position;
    if !positions
        && check_parts(geometry, limits, dt, true)?
            .is_some_and(|f| matches!(f, Failure::Stroke { .. }))
    {
        return Ok(None);
    }
    let mut ok = |v: f64| -> Result<bool, CueingError> {
        trial[index].value = v;
        Ok(check_parts(geometry, &trial, dt, positions)?.is_none())
    };
    let hi0 = limits[index].value.min(1e6);
    if ok(hi0)? {
        return Ok(Some(hi0));
    }
    let (mut lo, mut hi) = (0.0, hi0);
    if !ok(hi0 * 1e-9)? {
        return Ok(None);
    }
    for _ in 0..200 {
        if hi - lo <= 1e-4 * hi {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let digits = 10f64.powi(lo.log10().floor() as i32 - 3);
    Ok(Some((lo / digits).floor() * digits))
}

/// Certify a set of limits against `geometry` at sample time `dt`, or refuse them with
/// [`CueingError::InvalidConfig`] naming the field most beyond what the platform can do and its
/// largest admissible value with the other limits as given.
///
/// `presets` gives the limits' preset values (same fields; e.g. the channel's defaults), built
/// only for a refusal's message: the
/// fields that differ from them are named first, since those are the ones a user set.
pub fn certify(
    geometry: &Geometry,
    limits: &[AxisLimit],
    presets: impl FnOnce() -> Vec<AxisLimit>,
    dt: f64,
    geometry_name: &str,
) -> Result<(), CueingError> {
    let Some(failure) = check(geometry, limits, dt)? else {
        return Ok(());
    };
    let (bounds, what) = describe(failure, geometry, geometry_name);
    let presets = presets();
    let changed = |i: usize| {
        !presets
            .iter()
            .any(|p| p.field == limits[i].field && p.value == limits[i].value)
    };
    // Furthest above its largest admissible value first, the changed fields before the others.
    let rank = |items: &mut Vec<(usize, f64)>| {
        items.sort_by(|a, b| {
            let r = |&(i, v): &(usize, f64)| (changed(i), limits[i].value / v);
            let (ra, rb) = (r(a), r(b));
            rb.0.cmp(&ra.0).then(rb.1.total_cmp(&ra.1))
        });
    };
    let list = |items: &[(usize, f64)]| {
        items
            .iter()
            .take(3)
            .map(|&(i, v)| format!("{} = {}", limits[i].field, num(v)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut fixes = single_fixes(geometry, limits, bounds, dt, &changed)?;
    rank(&mut fixes);
    let (field, value, hint) = if let Some(&(i, _)) = fixes.first() {
        (
            limits[i].field.clone(),
            limits[i].value,
            format!(
                "the largest admissible value of each with the other limits as given (the ones that \
                 differ from the presets first): {}",
                list(&fixes)
            ),
        )
    } else {
        let mut alone = fixes_alone(geometry, limits, bounds, dt)?;
        rank(&mut alone);
        match alone.first() {
            Some(&(i, _)) => (
                limits[i].field.clone(),
                limits[i].value,
                format!(
                    "no single limit fixes it; lower them together (the largest admissible value \
                     of each with the other rates and accelerations at 0: {})",
                    list(&alone)
                ),
            ),
            None => (
                "limits".to_string(),
                f64::NAN,
                "lower the limits together".to_string(),
            ),
        }
    };
    Err(field_err(&field, value, &format!("{what}; {hint}")))
}

/// The kinds of limit a failure asks to lower, and what failed, for a refusal's message.
fn describe(
    failure: Failure,
    geometry: &Geometry,
    geometry_name: &str,
) -> (&'static [Bound], String) {
    let act = geometry.actuators();
    match failure {
        Failure::Stroke { leg, length } => (
            &[Bound::Position],
            format!(
                "a pose inside the position limits puts leg {} of the {geometry_name} hexapod at \
                 {length:.4} m, outside its stroke [{}, {}] m less the {STROKE_MARGIN} m margin",
                leg + 1,
                act.min_length,
                act.max_length
            ),
        ),
        Failure::Rate {
            leg,
            quantity,
            value,
            limit,
        } => {
            let speed = quantity == LegQuantity::Speed;
            let (unit, article) = if speed { ("m/s", "a") } else { ("m/s²", "an") };
            (
                if speed {
                    &[Bound::Velocity]
                } else {
                    &[Bound::Acceleration, Bound::Velocity]
                },
                format!(
                    "inside these limits leg {} of the {geometry_name} hexapod reaches {article} \
                     {quantity} of {} {unit}, above its actuator's {limit} {unit}",
                    leg + 1,
                    num(value)
                ),
            )
        }
        Failure::Undecided => (
            &[Bound::Acceleration, Bound::Velocity, Bound::Position],
            format!("these limits could not be certified for the {geometry_name} hexapod's legs"),
        ),
    }
}

/// Every field of the kinds `bounds` whose lowering alone (the other limits as given)
/// certifies the limits, with its largest admissible value; the changed ones (`changed`) are
/// searched first. A refusal names three, changed ones first: when three changed fields have a
/// fix, the unchanged ones cannot be among them and are not searched (each search is a
/// bisection of certifications).
fn single_fixes(
    geometry: &Geometry,
    limits: &[AxisLimit],
    bounds: &[Bound],
    dt: f64,
    changed: &impl Fn(usize) -> bool,
) -> Result<Vec<(usize, f64)>, CueingError> {
    let mut fixes = Vec::new();
    for pass_changed in [true, false] {
        if !pass_changed && fixes.len() >= 3 {
            break;
        }
        for (i, l) in limits.iter().enumerate() {
            if changed(i) == pass_changed && bounds.contains(&l.bound) && l.value > 0.0 {
                if let Some(b) = largest_admissible(geometry, limits, i, dt)? {
                    if b < l.value {
                        fixes.push((i, b));
                    }
                }
            }
        }
    }
    Ok(fixes)
}

/// When no single limit fixes it: the largest admissible value of each rate or acceleration
/// field of the kinds `bounds` alone (the other rates and accelerations at 0, the positions as
/// given), for the fields it is below.
fn fixes_alone(
    geometry: &Geometry,
    limits: &[AxisLimit],
    bounds: &[Bound],
    dt: f64,
) -> Result<Vec<(usize, f64)>, CueingError> {
    let mut alone = Vec::new();
    for (i, l) in limits.iter().enumerate() {
        if l.bound == Bound::Position || !bounds.contains(&l.bound) || l.value <= 0.0 {
            continue;
        }
        let mut solo: Vec<AxisLimit> = limits.to_vec();
        for (k, m) in solo.iter_mut().enumerate() {
            if k != i && m.bound != Bound::Position {
                m.value = 0.0;
            }
        }
        if let Some(b) = largest_admissible(geometry, &solo, i, dt)? {
            if b < l.value {
                alone.push((i, b));
            }
        }
    }
    Ok(alone)
}
