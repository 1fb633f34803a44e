//! Cartesian (per-axis) limits of the platform motion: the paper's Table I.

use crate::error::{HexapodError, Result};
use crate::pose::Axis;

/// Which derivative of a pose coordinate a limit bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Quantity {
    /// The coordinate itself (m or rad, relative to neutral).
    Position,
    /// Its rate (m/s or rad/s).
    Velocity,
    /// Its second derivative (m/s² or rad/s²).
    Acceleration,
}

impl Quantity {
    /// The three quantities in order.
    pub const ALL: [Quantity; 3] = [
        Quantity::Position,
        Quantity::Velocity,
        Quantity::Acceleration,
    ];

    /// Position of this quantity in [`Quantity::ALL`].
    pub const fn index(self) -> usize {
        match self {
            Quantity::Position => 0,
            Quantity::Velocity => 1,
            Quantity::Acceleration => 2,
        }
    }

    /// The lower-case name.
    pub const fn name(self) -> &'static str {
        match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
        }
    }
}

impl core::fmt::Display for Quantity {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// Symmetric bounds `|position| ≤ position`, `|velocity| ≤ velocity`,
/// `|acceleration| ≤ acceleration` for one axis. `f64::INFINITY` means unlimited.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisLimits {
    /// Bound on |coordinate| (m or rad).
    pub position: f64,
    /// Bound on |rate| (m/s or rad/s).
    pub velocity: f64,
    /// Bound on |second derivative| (m/s² or rad/s²).
    pub acceleration: f64,
}

impl AxisLimits {
    /// No limit on any quantity.
    pub const UNLIMITED: AxisLimits = AxisLimits {
        position: f64::INFINITY,
        velocity: f64::INFINITY,
        acceleration: f64::INFINITY,
    };

    /// Validated limits: each positive (`+∞` allowed), none NaN.
    pub fn new(position: f64, velocity: f64, acceleration: f64) -> Result<Self> {
        let l = AxisLimits {
            position,
            velocity,
            acceleration,
        };
        l.validate("axis")?;
        Ok(l)
    }

    /// The bound on `quantity`.
    pub const fn get(&self, quantity: Quantity) -> f64 {
        match quantity {
            Quantity::Position => self.position,
            Quantity::Velocity => self.velocity,
            Quantity::Acceleration => self.acceleration,
        }
    }

    fn validate(&self, axis: &'static str) -> Result<()> {
        for q in Quantity::ALL {
            let v = self.get(q);
            if v.is_nan() || v <= 0.0 {
                return Err(HexapodError::InvalidLimit {
                    limit: limit_name(axis, q),
                    value: v,
                    reason: "must be positive (use f64::INFINITY for no limit)",
                });
            }
        }
        Ok(())
    }
}

fn limit_name(axis: &'static str, q: Quantity) -> &'static str {
    const NAMES: [[&str; 3]; 7] = [
        ["x.position", "x.velocity", "x.acceleration"],
        ["y.position", "y.velocity", "y.acceleration"],
        ["z.position", "z.velocity", "z.acceleration"],
        ["roll.position", "roll.velocity", "roll.acceleration"],
        ["pitch.position", "pitch.velocity", "pitch.acceleration"],
        ["yaw.position", "yaw.velocity", "yaw.acceleration"],
        ["axis.position", "axis.velocity", "axis.acceleration"],
    ];
    let row = Axis::ALL.iter().position(|a| a.name() == axis).unwrap_or(6);
    NAMES[row][q.index()]
}

/// Per-axis Cartesian limits of the platform, relative to the neutral pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartesianLimits {
    /// Surge.
    pub x: AxisLimits,
    /// Sway.
    pub y: AxisLimits,
    /// Heave.
    pub z: AxisLimits,
    /// Roll.
    pub roll: AxisLimits,
    /// Pitch.
    pub pitch: AxisLimits,
    /// Yaw.
    pub yaw: AxisLimits,
}

impl Default for CartesianLimits {
    /// [`CartesianLimits::table_i`].
    fn default() -> Self {
        CartesianLimits::table_i()
    }
}

impl CartesianLimits {
    /// Surge position bound of Table I (m).
    pub const TABLE_I_X_POSITION: f64 = 0.15;
    /// Surge velocity bound of Table I (m/s). The paper prints 15 m/s, which looks like a typo for a
    /// platform with ±0.15 m of travel; it is kept as the default (see docs/model.md §5).
    pub const TABLE_I_X_VELOCITY: f64 = 15.0;
    /// Surge acceleration bound of Table I (m/s²).
    pub const TABLE_I_X_ACCELERATION: f64 = 35.0;
    /// Pitch angle bound of Table I (rad, = 6°).
    pub const TABLE_I_PITCH_POSITION: f64 = 0.1047;
    /// Pitch rate bound of Table I (rad/s).
    pub const TABLE_I_PITCH_VELOCITY: f64 = 2.35;
    /// Pitch acceleration bound of Table I (rad/s²).
    pub const TABLE_I_PITCH_ACCELERATION: f64 = 43.63;

    /// The paper's Table I ("the working area limitation of the hexapod SBMP in longitudinal
    /// channel"): x ±0.15 m, ±15 m/s, ±35 m/s²; pitch ±0.1047 rad, ±2.35 rad/s, ±43.63 rad/s².
    /// The paper constrains only the longitudinal channel, so y, z, roll and yaw are unlimited here;
    /// the actuator (leg length and speed) check still bounds them.
    pub const fn table_i() -> Self {
        CartesianLimits {
            x: AxisLimits {
                position: Self::TABLE_I_X_POSITION,
                velocity: Self::TABLE_I_X_VELOCITY,
                acceleration: Self::TABLE_I_X_ACCELERATION,
            },
            y: AxisLimits::UNLIMITED,
            z: AxisLimits::UNLIMITED,
            roll: AxisLimits::UNLIMITED,
            pitch: AxisLimits {
                position: Self::TABLE_I_PITCH_POSITION,
                velocity: Self::TABLE_I_PITCH_VELOCITY,
                acceleration: Self::TABLE_I_PITCH_ACCELERATION,
            },
            yaw: AxisLimits::UNLIMITED,
        }
    }

    /// No Cartesian limit at all (only the actuator limits remain).
    pub const fn unlimited() -> Self {
        CartesianLimits {
            x: AxisLimits::UNLIMITED,
            y: AxisLimits::UNLIMITED,
            z: AxisLimits::UNLIMITED,
            roll: AxisLimits::UNLIMITED,
            pitch: AxisLimits::UNLIMITED,
            yaw: AxisLimits::UNLIMITED,
        }
    }

    /// The limits of `axis`.
    pub const fn axis(&self, axis: Axis) -> &AxisLimits {
        match axis {
            Axis::X => &self.x,
            Axis::Y => &self.y,
            Axis::Z => &self.z,
            Axis::Roll => &self.roll,
            Axis::Pitch => &self.pitch,
            Axis::Yaw => &self.yaw,
        }
    }

    /// The limits of `axis`, mutably (to change one entry of a preset).
    pub fn axis_mut(&mut self, axis: Axis) -> &mut AxisLimits {
        match axis {
            Axis::X => &mut self.x,
            Axis::Y => &mut self.y,
            Axis::Z => &mut self.z,
            Axis::Roll => &mut self.roll,
            Axis::Pitch => &mut self.pitch,
            Axis::Yaw => &mut self.yaw,
        }
    }

    /// Checks that every bound is positive (or `+∞`) and not NaN, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        for a in Axis::ALL {
            self.axis(a).validate(a.name())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_i_values() {
        let l = CartesianLimits::table_i();
        assert_eq!(l.x.position, 0.15);
        assert_eq!(l.x.velocity, 15.0);
        assert_eq!(l.x.acceleration, 35.0);
        assert_eq!(l.pitch.position, 0.1047);
        assert_eq!(l.pitch.velocity, 2.35);
        assert_eq!(l.pitch.acceleration, 43.63);
        assert!(l.y.position.is_infinite());
        assert!(l.validate().is_ok());
    }

    #[test]
    fn invalid_limits_are_named() {
        let mut l = CartesianLimits::table_i();
        l.pitch.velocity = f64::NAN;
        match l.validate() {
            Err(HexapodError::InvalidLimit { limit, .. }) => assert_eq!(limit, "pitch.velocity"),
            other => panic!("unexpected {other:?}"),
        }
        l.pitch.velocity = 1.0;
        l.axis_mut(Axis::Z).acceleration = -1.0;
        match l.validate() {
            Err(HexapodError::InvalidLimit { limit, .. }) => assert_eq!(limit, "z.acceleration"),
            other => panic!("unexpected {other:?}"),
        }
        assert!(AxisLimits::new(1.0, 0.0, 1.0).is_err());
    }
}
