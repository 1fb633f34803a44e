//! Body axes for the per-axis vestibular models and perception thresholds.
//!
//! Conventions (docs/model.md §8): body axes x forward, y right, z down; roll φ
//! about x (positive right side down), pitch θ about y (positive nose up), yaw ψ about z
//! (positive nose right). The otoliths sense the specific force along [`TranslationAxis`], the
//! semicircular canals the angular velocity about [`RotationAxis`]. The paper's longitudinal
//! channel is [`TranslationAxis::X`] with [`RotationAxis::Pitch`].

use std::fmt;
use std::str::FromStr;

use crate::error::VestibularError;

/// `Display` (the axis's `name()`) and `FromStr` (a name, case-insensitive, surrounding white
/// space ignored; `$expected` lists them for the error) of an axis enum with `ALL` and `name()`.
macro_rules! named_axis {
    ($ty:ident, $expected:literal) => {
        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = VestibularError;

            #[doc = concat!("Parses ", $expected, " (case-insensitive, surrounding whitespace ignored).")]
            ///
            /// # Errors
            /// [`VestibularError::UnknownAxis`] for anything else.
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                let t = s.trim();
                Self::ALL
                    .into_iter()
                    .find(|a| a.name().eq_ignore_ascii_case(t))
                    .ok_or_else(|| VestibularError::UnknownAxis {
                        given: s.to_owned(),
                        expected: $expected,
                    })
            }
        }
    };
}

/// A translational body axis, sensed by the otoliths (specific force along it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TranslationAxis {
    /// Longitudinal `x`, forward positive (surge; the paper's channel).
    X,
    /// Lateral `y`, right positive (sway).
    Y,
    /// Vertical `z`, down positive (heave).
    Z,
}

impl TranslationAxis {
    /// The three axes in the order `x, y, z`.
    pub const ALL: [TranslationAxis; 3] = [Self::X, Self::Y, Self::Z];

    /// Position in [`TranslationAxis::ALL`] (`x` = 0, `y` = 1, `z` = 2).
    pub const fn index(self) -> usize {
        match self {
            Self::X => 0,
            Self::Y => 1,
            Self::Z => 2,
        }
    }

    /// Lower-case name: `"x"`, `"y"` or `"z"` (what [`FromStr`] accepts).
    pub const fn name(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::Y => "y",
            Self::Z => "z",
        }
    }
}

named_axis!(TranslationAxis, "x, y or z");

/// A rotational body axis, sensed by the semicircular canals (angular velocity about it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RotationAxis {
    /// Roll φ about `x`, right side down positive (rate ω_x).
    Roll,
    /// Pitch θ about `y`, nose up positive (rate ω_y, the paper's `w_pitch`).
    Pitch,
    /// Yaw ψ about `z`, nose right positive (rate ω_z).
    Yaw,
}

impl RotationAxis {
    /// The three axes in the order `roll, pitch, yaw` (about `x, y, z`).
    pub const ALL: [RotationAxis; 3] = [Self::Roll, Self::Pitch, Self::Yaw];

    /// Position in [`RotationAxis::ALL`] (`roll` = 0, `pitch` = 1, `yaw` = 2).
    pub const fn index(self) -> usize {
        match self {
            Self::Roll => 0,
            Self::Pitch => 1,
            Self::Yaw => 2,
        }
    }

    /// Lower-case name: `"roll"`, `"pitch"` or `"yaw"` (what [`FromStr`] accepts).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Roll => "roll",
            Self::Pitch => "pitch",
            Self::Yaw => "yaw",
        }
    }

    /// The translational axis this rotation turns about (`roll` → `x`, `pitch` → `y`,
    /// `yaw` → `z`).
    pub const fn about(self) -> TranslationAxis {
        match self {
            Self::Roll => TranslationAxis::X,
            Self::Pitch => TranslationAxis::Y,
            Self::Yaw => TranslationAxis::Z,
        }
    }
}

named_axis!(RotationAxis, "roll, pitch or yaw");
