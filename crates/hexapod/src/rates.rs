//! Leg speeds and accelerations: certified Cartesian rate boxes, and the per-step check of the
//! legs' finite differences.
//!
//! A position box certified by [`Geometry::check_box`] keeps every leg inside its stroke. The
//! actuators have speed and acceleration limits as well ([`crate::ActuatorLimits::max_speed`],
//! [`crate::ActuatorLimits::max_acceleration`]), and a controller bounds the *Cartesian* rates
//! of the pose coordinates `q = (x, y, z, φ, θ, ψ)`: `|q̇_k| ≤ r_k`, `|q̈_k| ≤ c_k`. This module
//! proves that such a [`RateBox`] keeps every leg inside its speed and acceleration limits at
//! **every** pose of a position box, or finds a pose and rates where it does not.
//!
//! # The bounds
//!
//! With `l_i = p + R(ρ) b_i − a_i`, `L_i = |l_i|`, `n_i = l_i / L_i` and the joint velocity
//! `w_i = ṗ + Σ_j R_j b_i ρ̇_j` (`R_j = ∂R/∂ρ_j`):
//!
//! ```text
//! L̇_i = n_i · w_i = G_i(q) · q̇                      (G = Geometry::pose_jacobian)
//! L̈_i = G_i(q) · q̈ + n_i · Σ_jk R_jk b_i ρ̇_j ρ̇_k + (|w_i|² − (n_i·w_i)²) / L_i
//! ```
//!
//! Every derivative of `R = Rz Ry Rx` applied to `b` has a length of at most `|b|` (each factor is
//! an isometry or the derivative of one about a unit axis), so over the rate box
//! `|w_i| ≤ W_i = |r_p|₂ + |b_i| Σ r_ρ` and the velocity-product terms of `L̈_i` are at most
//! `|b_i| (Σ r_ρ)² + W_i² / L_i`. On a sub-box of poses with centre `c` and half-widths `d`
//! (`δ_i(d) = |d_p|₂ + |b_i| Σ d_ρ` bounds `|l_i(q) − l_i(c)|`, see [`crate::workspace`]):
//!
//! ```text
//! |n_i(q) − n_i(c)| ≤ 2 δ_i / L_i(c),      |w_i(q) − w_i(c)| ≤ |b_i| (Σ r_ρ)(Σ d_ρ)
//! sup |L̇_i| ≤ Σ_k |G_ik(c)| r_k + 2 δ_i W_i / L_i(c) + |b_i| (Σ r_ρ)(Σ d_ρ)
//! sup |L̈_i| ≤ Σ_k |G_ik(c)| c_k + 2 δ_i A_i / L_i(c) + |b_i| (Σ c_ρ)(Σ d_ρ)
//!             + |b_i| (Σ r_ρ)² + W_i² / (L_i(c) − δ_i)
//! ```
//!
//! (`A_i = |c_p|₂ + |b_i| Σ c_ρ`). The first term of each is attained at the centre (`q̇_k = ±r_k`
//! with the signs of `G_ik(c)`, `q̇ = 0` for the acceleration), so a centre above the limit is a
//! counterexample; a sub-box whose bound is below the limit is certified; otherwise it is halved
//! along the axis that contributes most, as in [`Geometry::check_box`]. The velocity-product terms
//! do not shrink with the sub-box: when the rest of the bound is below 10⁻³ of the limit and the
//! sum is still above it, the check stops as [`RateCheck::Undecided`] (not certified).
//!
//! # Sampled trajectories
//!
//! A controller's commands are held for a step `dt`: the translation is then quadratic and the
//! rotation linear in time between samples, the rates at the samples are inside the box, and the
//! rotation rate jumps by at most `c_ρ dt` at a sample. Then the leg's finite differences
//! `(L_{k+1} − L_k)/dt` (a mean value of `L̇`) and `(L_{k+1} − 2L_k + L_{k−1})/dt²` (a weighted
//! mean of `L̈`, the rotation-rate jump included as `G_ρ · Δρ̇/dt`) obey the same bounds provided
//! the poses between samples are in the certified position box. [`LegRateMonitor`] checks exactly
//! these differences at every step.

use crate::error::{HexapodError, Result};
use crate::geometry::Geometry;
use crate::pose::{Pose, norm};
use crate::workspace::{InscribedBoxSettings, ROUNDING_SLACK};

/// Bounds on the rates of the pose coordinates (order `x, y, z, roll, pitch, yaw`; m/s, rad/s and
/// m/s², rad/s²): `|q̇_k| ≤ velocity[k]`, `|q̈_k| ≤ acceleration[k]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateBox {
    /// Largest `|q̇_k|`.
    pub velocity: [f64; 6],
    /// Largest `|q̈_k|`.
    pub acceleration: [f64; 6],
}

/// A leg quantity with an actuator limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LegQuantity {
    /// Leg length (m).
    Length,
    /// Leg speed `|L̇|` (m/s).
    Speed,
    /// Leg acceleration `|L̈|` (m/s²).
    Acceleration,
}

impl core::fmt::Display for LegQuantity {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            LegQuantity::Length => "length",
            LegQuantity::Speed => "speed",
            LegQuantity::Acceleration => "acceleration",
        })
    }
}

/// A pose at which rates inside the box drive a leg beyond its actuator limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateViolation {
    /// The pose (inside the position box).
    pub pose: Pose,
    /// The leg (0-based).
    pub leg: usize,
    /// Speed or acceleration.
    pub quantity: LegQuantity,
    /// The largest value the rate box reaches there (m/s or m/s²).
    pub value: f64,
    /// The actuator's limit (m/s or m/s²).
    pub limit: f64,
}

/// The outcome of [`Geometry::check_rates`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RateCheck {
    /// Every pose of the position box and every rate of the box keep every leg inside its speed
    /// and acceleration limits (proved by the bound).
    Certified {
        /// Sub-boxes examined.
        sub_boxes: usize,
    },
    /// A pose and rates of the boxes exceed a leg limit.
    Violated {
        /// The counterexample.
        violation: RateViolation,
        /// Sub-boxes examined.
        sub_boxes: usize,
    },
    /// Neither proved nor refuted within the budget (or only the velocity-product terms stand
    /// between the bound and the limit): not certified.
    Undecided {
        /// Sub-boxes examined.
        sub_boxes: usize,
    },
}

impl RateCheck {
    /// `true` only for [`RateCheck::Certified`].
    pub fn is_certified(&self) -> bool {
        matches!(self, RateCheck::Certified { .. })
    }
}

impl Geometry {
    /// Checks that every pose `|q_k| ≤ half_widths[k]` (order `x, y, z, roll, pitch, yaw`) with
    /// every rate of `rates` keeps every leg inside the actuators' speed and acceleration limits
    /// (a limit that is `None` is not checked), by branch and bound (see the
    /// [module docs](crate::rates)). `settings.max_sub_boxes` is the budget; the stroke margin is
    /// not used (certify the positions with [`Geometry::check_box`]).
    ///
    /// Errors: non-finite or negative widths or rates, invalid settings.
    pub fn check_rates(
        &self,
        half_widths: &[f64; 6],
        rates: &RateBox,
        settings: &InscribedBoxSettings,
    ) -> Result<RateCheck> {
        settings.validate()?;
        for (setting, w) in [
            ("half_widths", half_widths),
            ("rates.velocity", &rates.velocity),
            ("rates.acceleration", &rates.acceleration),
        ] {
            if let Some(&v) = w.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(HexapodError::InvalidSetting {
                    setting,
                    value: v,
                    reason: "every entry must be finite and non-negative",
                });
            }
        }
        let act = self.actuators();
        let limits = [
            (LegQuantity::Speed, act.max_speed),
            (LegQuantity::Acceleration, act.max_acceleration),
        ];
        if limits.iter().all(|(_, l)| l.is_none()) {
            return Ok(RateCheck::Certified { sub_boxes: 0 });
        }
        let radii = self.platform_joints().map(|b| norm(&b));
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let (r, c) = (&rates.velocity, &rates.acceleration);
        let bounds = RateBounds {
            limits,
            radii,
            r_rot: r[3] + r[4] + r[5],
            c_rot: c[3] + c[4] + c[5],
            r_p: (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt(),
            c_p: (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt(),
            rates,
        };
        let mut stack: Vec<([f64; 6], [f64; 6])> = vec![([0.0; 6], *half_widths)];
        let mut count = 0usize;
        while let Some((centre, d)) = stack.pop() {
            if count == settings.max_sub_boxes {
                return Ok(RateCheck::Undecided { sub_boxes: count });
            }
            count += 1;
            match self.examine(&centre, &d, &bounds)? {
                Examined::Certified => continue,
                Examined::Split => {}
                Examined::Violated(violation) => {
                    return Ok(RateCheck::Violated {
                        violation,
                        sub_boxes: count,
                    });
                }
                Examined::Undecided => return Ok(RateCheck::Undecided { sub_boxes: count }),
            }
            let k_best = (0..6)
                .max_by(|&i, &j| {
                    let ci = if i < 3 { d[i] } else { r_max * d[i] };
                    let cj = if j < 3 { d[j] } else { r_max * d[j] };
                    ci.total_cmp(&cj)
                })
                .unwrap_or(0);
            if d[k_best] == 0.0 {
                return Ok(RateCheck::Undecided { sub_boxes: count });
            }
            let mut half = d;
            half[k_best] *= 0.5;
            let (mut lo, mut hi) = (centre, centre);
            lo[k_best] -= half[k_best];
            hi[k_best] += half[k_best];
            stack.push((lo, half));
            stack.push((hi, half));
        }
        Ok(RateCheck::Certified { sub_boxes: count })
    }
}

/// What [`Geometry::check_rates`] bounds with on every sub-box: the limits, the platform
/// joints' radii and the rate box's norms.
struct RateBounds<'a> {
    limits: [(LegQuantity, Option<f64>); 2],
    radii: [f64; 6],
    // Sums of the rotational rates and accelerations, norms of the translational ones.
    r_rot: f64,
    c_rot: f64,
    r_p: f64,
    c_p: f64,
    rates: &'a RateBox,
}

/// The verdict on one sub-box.
enum Examined {
    /// Every leg inside its limits over the whole sub-box.
    Certified,
    /// The bound is not tight enough: split the sub-box.
    Split,
    /// A pose and rates that exceed a limit.
    Violated(RateViolation),
    /// Only the velocity-product terms stand between the bound and the limit.
    Undecided,
}

impl Geometry {
    /// The bound on the legs' speeds and accelerations over the sub-box `centre ± d` (module
    /// docs): the exact value at the centre, plus the spatial term and the fixed
    /// velocity-product term.
    fn examine(&self, centre: &[f64; 6], d: &[f64; 6], k: &RateBounds<'_>) -> Result<Examined> {
        let (r, c) = (&k.rates.velocity, &k.rates.acceleration);
        let pose = Pose::from_array(*centre);
        let lengths = self.raw_leg_lengths(&pose);
        let g = self.pose_jacobian(&pose)?;
        let t = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let d_rot = d[3] + d[4] + d[5];
        let mut verdict = Examined::Certified;
        for leg in 0..6 {
            let b = k.radii[leg];
            let l = lengths[leg];
            let delta = t + b * d_rot;
            let w = k.r_p + b * k.r_rot;
            let a = k.c_p + b * k.c_rot;
            let at_centre = |x: &[f64; 6]| (0..6).map(|j| g[leg][j].abs() * x[j]).sum::<f64>();
            for &(quantity, limit) in &k.limits {
                let Some(limit) = limit else { continue };
                let (exact, spatial, fixed) = match quantity {
                    LegQuantity::Speed => {
                        (at_centre(r), 2.0 * delta * w / l + b * k.r_rot * d_rot, 0.0)
                    }
                    _ => {
                        let l_lo = l - delta;
                        let fixed = b * k.r_rot * k.r_rot
                            + if l_lo > 0.0 {
                                w * w / l_lo
                            } else {
                                f64::INFINITY
                            };
                        (
                            at_centre(c),
                            2.0 * delta * a / l + b * k.c_rot * d_rot,
                            fixed,
                        )
                    }
                };
                let violation = |value| RateViolation {
                    pose,
                    leg,
                    quantity,
                    value,
                    limit,
                };
                if exact > limit {
                    return Ok(Examined::Violated(violation(exact)));
                }
                if exact + spatial + fixed + ROUNDING_SLACK > limit {
                    if exact + fixed + ROUNDING_SLACK > limit && spatial < 1e-3 * limit {
                        // Only the velocity products stand in the way: look for rates at
                        // the centre that really exceed the limit.
                        if let Some(value) = self.worst_corner_acceleration(&pose, leg, &g, k.rates)
                        {
                            if value > limit * (1.0 + 1e-6) {
                                return Ok(Examined::Violated(violation(value)));
                            }
                        }
                        return Ok(Examined::Undecided);
                    }
                    verdict = Examined::Split;
                }
            }
        }
        Ok(verdict)
    }
}

impl Geometry {
    /// The largest |L̈_leg| at `pose` over the corners of the rate box (`q̇_k = ±r_k`, and
    /// `q̈ = ±sign(G_leg)·c`), each evaluated by a central second difference of the leg length
    /// along `q(t) = q + q̇ t + q̈ t²/2` (step 1e-3 s; error ≈ 1e-6 m/s²).
    fn worst_corner_acceleration(
        &self,
        pose: &Pose,
        leg: usize,
        g: &[[f64; 6]; 6],
        rates: &RateBox,
    ) -> Option<f64> {
        let q = pose.to_array();
        let h = 1e-3;
        let mut worst: Option<f64> = None;
        for mask in 0u32..128 {
            let mut qd = [0.0; 6];
            let mut qdd = [0.0; 6];
            let sign = if mask & 64 != 0 { -1.0 } else { 1.0 };
            for k in 0..6 {
                qd[k] = if mask & (1 << k) != 0 { -1.0 } else { 1.0 } * rates.velocity[k];
                qdd[k] = sign * g[leg][k].signum() * rates.acceleration[k];
            }
            let at = |t: f64| {
                let p: [f64; 6] = core::array::from_fn(|k| q[k] + qd[k] * t + 0.5 * qdd[k] * t * t);
                self.raw_leg_lengths(&Pose::from_array(p))[leg]
            };
            let a = (at(h) - 2.0 * at(0.0) + at(-h)) / (h * h);
            if a.is_finite() {
                worst = Some(worst.map_or(a.abs(), |w: f64| w.max(a.abs())));
            }
        }
        worst
    }
}

/// One step of a [`LegRateMonitor`]: the legs' finite-difference speed and acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegRates {
    /// `(L_k − L_{k−1})/dt` per leg (m/s); 0 at the first sample of a monitor without a rest
    /// position.
    pub speed: [f64; 6],
    /// `(L_k − 2L_{k−1} + L_{k−2})/dt²` per leg (m/s²), the legs at rest before the first
    /// sample.
    pub acceleration: [f64; 6],
    /// Whether a speed is above the actuators' limit.
    pub speed_violation: bool,
    /// Whether an acceleration is above the actuators' limit.
    pub acceleration_violation: bool,
}

/// Checks the leg lengths of a sampled trajectory (one call per sample, `dt` apart) against the
/// actuators' speed and acceleration limits by finite differences (see the
/// [module docs](crate::rates)); allocation-free. The trajectory is taken to start at rest at
/// the first lengths pushed (or at the lengths of [`LegRateMonitor::at_rest`]).
#[derive(Debug, Clone)]
pub struct LegRateMonitor {
    dt: f64,
    max_speed: f64,
    max_acceleration: f64,
    prev: Option<[f64; 6]>,
    prev_speed: [f64; 6],
    /// Samples with a leg above the speed limit.
    pub speed_violations: usize,
    /// Samples with a leg above the acceleration limit.
    pub acceleration_violations: usize,
    /// Largest |leg speed| seen (m/s).
    pub peak_speed: f64,
    /// Largest |leg acceleration| seen (m/s²).
    pub peak_acceleration: f64,
}

/// Relative tolerance of [`LegRateMonitor`]'s comparison (the round-off of differencing lengths
/// of about 1 m: 1e-15 m / dt² is below 1e-9 m/s² at dt ≥ 1 ms).
pub const RATE_TOLERANCE: f64 = 1e-9;

impl LegRateMonitor {
    /// A monitor for samples `dt` apart against `geometry`'s actuator limits (a limit that is
    /// `None` is never violated). Errors: `dt` not finite and positive.
    pub fn new(geometry: &Geometry, dt: f64) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(HexapodError::InvalidSetting {
                setting: "dt",
                value: dt,
                reason: "must be finite and positive",
            });
        }
        let a = geometry.actuators();
        Ok(Self {
            dt,
            max_speed: a.max_speed.unwrap_or(f64::INFINITY),
            max_acceleration: a.max_acceleration.unwrap_or(f64::INFINITY),
            prev: None,
            prev_speed: [0.0; 6],
            speed_violations: 0,
            acceleration_violations: 0,
            peak_speed: 0.0,
            peak_acceleration: 0.0,
        })
    }

    /// The same, starting at rest at `lengths` (e.g. the neutral legs).
    pub fn at_rest(mut self, lengths: [f64; 6]) -> Self {
        self.prev = Some(lengths);
        self
    }

    /// Forget the history and the counts (a new run from rest).
    pub fn reset(&mut self) {
        self.prev = None;
        self.prev_speed = [0.0; 6];
        self.speed_violations = 0;
        self.acceleration_violations = 0;
        self.peak_speed = 0.0;
        self.peak_acceleration = 0.0;
    }

    /// Push the lengths of the next sample; returns its speeds, accelerations and whether they
    /// violate a limit (also counted).
    pub fn push(&mut self, lengths: &[f64; 6]) -> LegRates {
        let mut out = LegRates::default();
        if let Some(prev) = self.prev {
            for i in 0..6 {
                let s = (lengths[i] - prev[i]) / self.dt;
                out.speed[i] = s;
                out.acceleration[i] = (s - self.prev_speed[i]) / self.dt;
            }
        }
        let (smax, amax) = out
            .speed
            .iter()
            .zip(&out.acceleration)
            .fold((0.0f64, 0.0f64), |(s, a), (x, y)| {
                (s.max(x.abs()), a.max(y.abs()))
            });
        self.peak_speed = self.peak_speed.max(smax);
        self.peak_acceleration = self.peak_acceleration.max(amax);
        out.speed_violation = smax > self.max_speed * (1.0 + RATE_TOLERANCE);
        out.acceleration_violation = amax > self.max_acceleration * (1.0 + RATE_TOLERANCE);
        self.speed_violations += usize::from(out.speed_violation);
        self.acceleration_violations += usize::from(out.acceleration_violation);
        self.prev = Some(*lengths);
        self.prev_speed = out.speed;
        out
    }
}
