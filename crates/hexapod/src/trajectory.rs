//! Checking a platform trajectory against Cartesian and actuator limits.

use crate::error::{HexapodError, Result};
use crate::geometry::Geometry;
use crate::limits::{CartesianLimits, Quantity};
use crate::pose::{Axis, Pose, PoseRate};

/// One sample of a platform trajectory: pose, pose rate and pose acceleration (relative to neutral,
/// same fields and conventions as [`Pose`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PoseSample {
    /// Pose.
    pub pose: Pose,
    /// Time derivative of the pose coordinates.
    pub velocity: PoseRate,
    /// Second time derivative of the pose coordinates.
    pub acceleration: PoseRate,
}

impl PoseSample {
    /// A sample from its three parts.
    pub const fn new(pose: Pose, velocity: PoseRate, acceleration: PoseRate) -> Self {
        PoseSample {
            pose,
            velocity,
            acceleration,
        }
    }

    /// A longitudinal-channel sample (the MCA plant's platform states): surge position `x` (m),
    /// velocity `v` (m/s) and acceleration `a_x` (m/s²); pitch `θ` (rad, nose-up positive), pitch
    /// rate `ω` (rad/s) and pitch acceleration `α` (rad/s²). Other degrees of freedom are zero.
    pub const fn longitudinal(
        x: f64,
        v: f64,
        a_x: f64,
        theta: f64,
        omega: f64,
        alpha: f64,
    ) -> Self {
        PoseSample {
            pose: Pose::surge_pitch(x, theta),
            velocity: Pose::surge_pitch(v, omega),
            acceleration: Pose::surge_pitch(a_x, alpha),
        }
    }

    fn check_finite(&self, sample: usize) -> Result<()> {
        for (quantity, p) in [
            ("pose", &self.pose),
            ("velocity", &self.velocity),
            ("acceleration", &self.acceleration),
        ] {
            if let Some((axis, value)) = p.first_non_finite() {
                return Err(HexapodError::NonFiniteSample {
                    sample,
                    quantity,
                    axis,
                    value,
                });
            }
        }
        Ok(())
    }
}

/// A limit that a trajectory can violate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Limit {
    /// `|quantity of axis| ≤ bound` (Cartesian, [`CartesianLimits`]).
    Cartesian {
        /// The axis.
        axis: Axis,
        /// Position, velocity or acceleration.
        quantity: Quantity,
    },
    /// Leg length ≥ `min_length`.
    LegMinLength {
        /// The leg (0-based).
        leg: usize,
    },
    /// Leg length ≤ `max_length`.
    LegMaxLength {
        /// The leg (0-based).
        leg: usize,
    },
    /// |leg speed| ≤ `max_speed`.
    LegSpeed {
        /// The leg (0-based).
        leg: usize,
    },
}

impl core::fmt::Display for Limit {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Limit::Cartesian { axis, quantity } => write!(f, "{axis} {quantity}"),
            Limit::LegMinLength { leg } => write!(f, "leg {leg} minimum length"),
            Limit::LegMaxLength { leg } => write!(f, "leg {leg} maximum length"),
            Limit::LegSpeed { leg } => write!(f, "leg {leg} speed"),
        }
    }
}

/// A limit violation at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    /// Sample index.
    pub sample: usize,
    /// Sample time `sample · dt` (s).
    pub time: f64,
    /// Which limit.
    pub limit: Limit,
    /// The value found: the signed coordinate / rate / acceleration, the leg length or the leg
    /// speed.
    pub value: f64,
    /// The bound it crossed (signed for Cartesian limits: `±bound` on the side of `value`; for legs
    /// the min or max length, or `±max_speed`).
    pub bound: f64,
    /// By how much, always positive: `|value| − bound` for Cartesian and speed limits,
    /// `min_length − L` or `L − max_length` for leg lengths.
    pub excess: f64,
}

impl core::fmt::Display for Violation {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "sample {} (t = {} s): {} = {} beyond bound {} by {}",
            self.sample, self.time, self.limit, self.value, self.bound, self.excess
        )
    }
}

/// How much of one limit a trajectory used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Usage {
    /// Which limit.
    pub limit: Limit,
    /// The extreme value: max |value| for Cartesian and speed limits, the longest (for
    /// [`Limit::LegMaxLength`]) or shortest ([`Limit::LegMinLength`]) leg length.
    pub peak: f64,
    /// The bound (`+∞` if unlimited).
    pub bound: f64,
    /// Usage ratio: `peak / bound` for Cartesian and speed limits (0 if unlimited); for leg lengths
    /// the stroke used from neutral, `(L − L₀)/(L_max − L₀)` or `(L₀ − L)/(L₀ − L_min)`, floored at
    /// 0. Above 1 means violated.
    pub ratio: f64,
    /// The sample at which the peak occurred (0 for an empty trajectory).
    pub sample: usize,
}

impl Usage {
    fn new(limit: Limit, bound: f64, peak: f64) -> Self {
        Usage {
            limit,
            peak,
            bound,
            ratio: 0.0,
            sample: 0,
        }
    }

    /// Sample `k` (at `time`) of a value with a symmetric bound (Cartesian, leg speed): the
    /// peak of `|v|` (reset at the first sample) and its ratio to the bound, and the violation
    /// if `|v|` exceeds the bound.
    fn observe_abs(&mut self, v: f64, k: usize, time: f64) -> Option<Violation> {
        if v.abs() > self.peak || k == 0 {
            self.peak = v.abs();
            self.ratio = self.peak / self.bound;
            self.sample = k;
        }
        (v.abs() > self.bound).then(|| Violation {
            sample: k,
            time,
            limit: self.limit,
            value: v,
            bound: self.bound.copysign(v),
            excess: v.abs() - self.bound,
        })
    }

    /// Sample `k` (at `time`) of a leg length `l` against its shortest (`below`) or longest
    /// length: the extreme length with its stroke usage `stroke()`, and the violation if `l`
    /// passes the bound.
    fn observe_length(
        &mut self,
        l: f64,
        below: bool,
        stroke: impl FnOnce() -> f64,
        k: usize,
        time: f64,
    ) -> Option<Violation> {
        let (beyond_peak, beyond_bound, excess) = if below {
            (l < self.peak, l < self.bound, self.bound - l)
        } else {
            (l > self.peak, l > self.bound, l - self.bound)
        };
        if beyond_peak {
            self.peak = l;
            self.ratio = stroke();
            self.sample = k;
        }
        beyond_bound.then_some(Violation {
            sample: k,
            time,
            limit: self.limit,
            value: l,
            bound: self.bound,
            excess,
        })
    }
}

/// The result of a trajectory check.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryReport {
    /// Number of samples checked.
    pub samples: usize,
    /// The sample period used for times (s).
    pub dt: f64,
    /// The first violation: earliest sample; within a sample, in the order Cartesian (x, y, z,
    /// roll, pitch, yaw × position, velocity, acceleration), then leg lengths (leg 0..5), then leg
    /// speeds (leg 0..5).
    pub first_violation: Option<Violation>,
    /// Number of samples with at least one violation.
    pub violating_samples: usize,
    /// Usage of each Cartesian limit, indexed `[axis.index()][quantity.index()]`.
    pub cartesian: [[Usage; 3]; 6],
    /// Usage of each leg's minimum length.
    pub leg_min_length: [Usage; 6],
    /// Usage of each leg's maximum length.
    pub leg_max_length: [Usage; 6],
    /// Usage of each leg's speed limit (ratio 0 when the geometry has no speed limit).
    pub leg_speed: [Usage; 6],
}

impl TrajectoryReport {
    /// `true` if no sample violates any limit.
    pub fn is_within_limits(&self) -> bool {
        self.first_violation.is_none()
    }

    /// All 36 usages: Cartesian, then leg min length, max length, speed.
    pub fn usages(&self) -> impl Iterator<Item = &Usage> {
        self.cartesian
            .iter()
            .flat_map(|r| r.iter())
            .chain(self.leg_min_length.iter())
            .chain(self.leg_max_length.iter())
            .chain(self.leg_speed.iter())
    }

    /// The usage of one limit (`None` for a leg index ≥ 6).
    pub fn usage(&self, limit: Limit) -> Option<&Usage> {
        match limit {
            Limit::Cartesian { axis, quantity } => {
                Some(&self.cartesian[axis.index()][quantity.index()])
            }
            Limit::LegMinLength { leg } => self.leg_min_length.get(leg),
            Limit::LegMaxLength { leg } => self.leg_max_length.get(leg),
            Limit::LegSpeed { leg } => self.leg_speed.get(leg),
        }
    }

    /// The most used limit (largest ratio; the first one on ties).
    pub fn max_usage(&self) -> &Usage {
        let mut best = &self.cartesian[0][0];
        for u in self.usages() {
            if u.ratio > best.ratio {
                best = u;
            }
        }
        best
    }
}

/// A geometry together with Cartesian limits: everything needed to check a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Platform {
    geometry: Geometry,
    limits: CartesianLimits,
}

impl Default for Platform {
    /// The mid-size geometry with the paper's Table I limits.
    fn default() -> Self {
        Platform {
            geometry: Geometry::midsize(),
            limits: CartesianLimits::table_i(),
        }
    }
}

impl Platform {
    /// A platform from a geometry and validated Cartesian limits.
    pub fn new(geometry: Geometry, limits: CartesianLimits) -> Result<Self> {
        limits.validate()?;
        Ok(Platform { geometry, limits })
    }

    /// The geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// The Cartesian limits.
    pub fn limits(&self) -> &CartesianLimits {
        &self.limits
    }

    /// A streaming checker (no allocation per sample) with sample period `dt` (s).
    pub fn checker(&self, dt: f64) -> Result<TrajectoryChecker<'_>> {
        TrajectoryChecker::new(self, dt)
    }

    /// Checks a whole trajectory sampled every `dt` seconds. Errors only on bad input (non-finite
    /// sample, bad `dt`); limit violations are reported in the [`TrajectoryReport`].
    pub fn check_trajectory(&self, samples: &[PoseSample], dt: f64) -> Result<TrajectoryReport> {
        let mut c = self.checker(dt)?;
        for s in samples {
            c.push(s)?;
        }
        Ok(c.report())
    }
}

/// Incremental trajectory check: [`push`](TrajectoryChecker::push) samples one by one, then take
/// the [`report`](TrajectoryChecker::report).
#[derive(Debug, Clone)]
pub struct TrajectoryChecker<'a> {
    platform: &'a Platform,
    report: TrajectoryReport,
}

impl<'a> TrajectoryChecker<'a> {
    fn new(platform: &'a Platform, dt: f64) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(HexapodError::InvalidSetting {
                setting: "dt",
                value: dt,
                reason: "sample period must be finite and positive",
            });
        }
        let lim = &platform.limits;
        let act = platform.geometry.actuators();
        let speed = act.max_speed.unwrap_or(f64::INFINITY);
        let l0 = platform.geometry.neutral_leg_lengths();
        let cartesian = Axis::ALL.map(|axis| {
            Quantity::ALL.map(|quantity| {
                Usage::new(
                    Limit::Cartesian { axis, quantity },
                    lim.axis(axis).get(quantity),
                    0.0,
                )
            })
        });
        let leg = [0, 1, 2, 3, 4, 5];
        Ok(TrajectoryChecker {
            platform,
            report: TrajectoryReport {
                samples: 0,
                dt,
                first_violation: None,
                violating_samples: 0,
                cartesian,
                leg_min_length: leg
                    .map(|leg| Usage::new(Limit::LegMinLength { leg }, act.min_length, l0[leg])),
                leg_max_length: leg
                    .map(|leg| Usage::new(Limit::LegMaxLength { leg }, act.max_length, l0[leg])),
                leg_speed: leg.map(|leg| Usage::new(Limit::LegSpeed { leg }, speed, 0.0)),
            },
        })
    }

    /// Checks the next sample. Returns its first violation (if any) in the order documented on
    /// [`TrajectoryReport::first_violation`]; errors on a non-finite value (naming the sample and
    /// field) or a singular leg Jacobian.
    pub fn push(&mut self, sample: &PoseSample) -> Result<Option<Violation>> {
        let k = self.report.samples;
        sample.check_finite(k)?;
        let g = &self.platform.geometry;
        let lengths = g.leg_lengths(&sample.pose)?;
        let speeds = g.leg_speeds(&sample.pose, &sample.velocity)?;
        let time = k as f64 * self.report.dt;
        // The first violation in the documented order: Cartesian (axis, quantity), leg
        // lengths (per leg: shortest, longest), leg speeds.
        let mut first: Option<Violation> = None;
        let r = &mut self.report;
        for axis in Axis::ALL {
            let values = [
                sample.pose.get(axis),
                sample.velocity.get(axis),
                sample.acceleration.get(axis),
            ];
            for q in Quantity::ALL {
                let u = &mut r.cartesian[axis.index()][q.index()];
                first = first.or(u.observe_abs(values[q.index()], k, time));
            }
        }
        for leg in 0..6 {
            let l = lengths[leg];
            let stroke = || g.leg_stroke_usage(leg, l).max(0.0);
            first = first.or(r.leg_min_length[leg].observe_length(l, true, stroke, k, time));
            first = first.or(r.leg_max_length[leg].observe_length(l, false, stroke, k, time));
        }
        for leg in 0..6 {
            first = first.or(r.leg_speed[leg].observe_abs(speeds[leg], k, time));
        }
        r.samples += 1;
        if let Some(v) = first {
            r.violating_samples += 1;
            if r.first_violation.is_none() {
                r.first_violation = Some(v);
            }
        }
        Ok(first)
    }

    /// The report so far.
    pub fn report(&self) -> TrajectoryReport {
        self.report.clone()
    }
}
