//! The four cueing **channels** of a six-degree-of-freedom platform (docs/model.md §8).
//!
//! A channel couples one translation, the rotation that tilt-coordinates it, and their
//! vestibular models. Body axes (docs/model.md §8): `x` forward, `y` right, `z` down; `θ` positive
//! nose up, `φ` positive right side down, `ψ` positive nose right. The specific force is
//! `f = a − g_body`, in small angles
//!
//! ```text
//! f_x = a_x + g θ        (paper eq. 1)          longitudinal: surge x + pitch θ
//! f_y = a_y − g φ                               lateral:      sway y + roll φ
//! f_z = a_z − g          (sensed about 1 g)     vertical:     heave z, no tilt
//!                                               yaw:          ψ, no specific force
//! ```
//!
//! Every channel is cued by the same controller and plant as the longitudinal one, in the
//! **channel frame**: translation `q` with acceleration `a`, rotation `ρ` with rate `ω`, and the
//! otolith driven by `f = a + g_c ρ` with the channel's tilt gain `g_c` ([`Channel::tilt_gain`]):
//!
//! | channel | `a` | `ω` | `ρ` | `g_c` | otolith | canal |
//! |---|---|---|---|---|---|---|
//! | longitudinal | `a_x` | `ω_θ` | `θ` | `g` | x | pitch |
//! | lateral | `a_y` | `−ω_φ` | `−φ` | `g` | y | roll |
//! | vertical | `a_z` | — (0) | — | 0 | z (about 1 g) | — |
//! | yaw | — (0) | `ω_ψ` | `ψ` | 0 | — | yaw |
//!
//! A vehicle sample in a channel's frame is a [`ChannelSample`](crate::channel_drive::ChannelSample)
//! ([`Channel::project`]), a recording's view of one channel a
//! [`ChannelDrive`](crate::channel_drive::ChannelDrive)
//! ([`Recording::channel`](crate::recording::Recording::channel)).
//!
//! The lateral channel's rotation is the *negative* roll so that `f_y = a_y − gφ = a + gρ`, the
//! channel frame's `f = a + g_c ρ`: a lateral recording then gives exactly the longitudinal channel's
//! commands with `a_y ↔ a_x`, `−ω_φ ↔ ω_θ` (test `tests/cueing/sixdof.rs`). The vertical and yaw
//! channels have no tilt (`g_c = 0`), so their plant separates into the translation and the
//! rotation half; the unused half is driven by zero and stays at rest (the QP is separable and its
//! optimum for that half is exactly zero from rest), and its command is not sent.
//!
//! ```
//! use mca_cueing::channel::Channel;
//! use mca_cueing::recording::MotionSample;
//! let s = MotionSample {
//!     a: [1.0, 2.0, 3.0],
//!     w: [0.1, 0.2, 0.3],
//!     att: [0.01, 0.02, 0.03],
//!     att_known: [true; 3],
//!     ..MotionSample::rest(0.0)
//! };
//! let lat = Channel::Lateral.project(&s);
//! assert_eq!((lat.a, lat.w, lat.tilt), (2.0, -0.1, Some(-0.01)));
//! // f_y = a_y − gφ, in the channel frame a + g·ρ:
//! assert!((lat.specific_force() - (2.0 - 9.81 * 0.01)).abs() < 1e-15);
//! assert_eq!(Channel::Vertical.project(&s).w, 0.0);
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use mca_hexapod::Axis;
use mca_vestibular::{RotationAxis, TranslationAxis};
use serde::{Deserialize, Serialize};

/// Gravitational acceleration (m/s²) used in tilt coordination, paper eq. (1): the vestibular
/// crate's [`mca_vestibular::thresholds::G`] (one source for the workspace).
pub const G: f64 = mca_vestibular::thresholds::G;

/// One cueing channel (module docs).
///
/// With feature `clap` it is a `clap::ValueEnum` (`mca tune --channel`, `mca omct --channels`).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, Default,
)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Channel {
    /// Surge `x` and pitch `θ` (the paper's channel; tilt coordination `f_x = a_x + gθ`).
    #[default]
    #[cfg_attr(feature = "clap", value(help = "Surge and pitch"))]
    Longitudinal,
    /// Sway `y` and roll `φ` (tilt coordination `f_y = a_y − gφ`).
    #[cfg_attr(feature = "clap", value(help = "Sway and roll"))]
    Lateral,
    /// Heave `z` (no tilt).
    #[cfg_attr(feature = "clap", value(help = "Heave"))]
    Vertical,
    /// Yaw `ψ` (no specific force).
    #[cfg_attr(feature = "clap", value(help = "Yaw"))]
    Yaw,
}

impl Channel {
    /// The four channels, in the order of every per-channel array.
    pub const ALL: [Channel; 4] = [
        Channel::Longitudinal,
        Channel::Lateral,
        Channel::Vertical,
        Channel::Yaw,
    ];

    /// Position in [`Channel::ALL`].
    pub const fn index(self) -> usize {
        match self {
            Channel::Longitudinal => 0,
            Channel::Lateral => 1,
            Channel::Vertical => 2,
            Channel::Yaw => 3,
        }
    }

    /// `"longitudinal"`, `"lateral"`, `"vertical"` or `"yaw"`.
    pub const fn name(self) -> &'static str {
        match self {
            Channel::Longitudinal => "longitudinal",
            Channel::Lateral => "lateral",
            Channel::Vertical => "vertical",
            Channel::Yaw => "yaw",
        }
    }

    /// The channel of a name ([`Channel::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The translation the channel cues (its otolith axis), if any.
    pub const fn translation(self) -> Option<TranslationAxis> {
        match self {
            Channel::Longitudinal => Some(TranslationAxis::X),
            Channel::Lateral => Some(TranslationAxis::Y),
            Channel::Vertical => Some(TranslationAxis::Z),
            Channel::Yaw => None,
        }
    }

    /// The rotation the channel cues (its canal axis), if any.
    pub const fn rotation(self) -> Option<RotationAxis> {
        match self {
            Channel::Longitudinal => Some(RotationAxis::Pitch),
            Channel::Lateral => Some(RotationAxis::Roll),
            Channel::Vertical => None,
            Channel::Yaw => Some(RotationAxis::Yaw),
        }
    }

    /// The tilt gain `g_c` of `f = a + g_c ρ` in the channel frame: `g` for the longitudinal and
    /// lateral channels, `0` for the vertical and yaw channels.
    pub const fn tilt_gain(self) -> f64 {
        match self {
            Channel::Longitudinal | Channel::Lateral => G,
            Channel::Vertical | Channel::Yaw => 0.0,
        }
    }

    /// Whether the channel has tilt coordination (`g_c ≠ 0`).
    pub const fn has_tilt(self) -> bool {
        matches!(self, Channel::Longitudinal | Channel::Lateral)
    }

    /// The parts of the channel, for messages: `"surge and pitch, tilt-coordinated"`, `"sway
    /// and roll, tilt-coordinated"`, `"heave only: no rotation, no tilt coordination"` or
    /// `"yaw only: no translation, no specific force, no tilt coordination"`.
    pub const fn parts(self) -> &'static str {
        match self {
            Channel::Longitudinal => "surge and pitch, tilt-coordinated",
            Channel::Lateral => "sway and roll, tilt-coordinated",
            Channel::Vertical => "heave only: no rotation, no tilt coordination",
            Channel::Yaw => "yaw only: no translation, no specific force, no tilt coordination",
        }
    }

    /// Sign of the channel rotation `ρ` relative to the body rotation: `−1` for the lateral
    /// channel (`ρ = −φ`), `+1` otherwise.
    pub const fn rotation_sign(self) -> f64 {
        match self {
            Channel::Lateral => -1.0,
            _ => 1.0,
        }
    }

    /// The hexapod axes of the channel's translation and rotation ([`mca_hexapod::Axis`]).
    pub const fn hexapod_axes(self) -> (Option<Axis>, Option<Axis>) {
        match self {
            Channel::Longitudinal => (Some(Axis::X), Some(Axis::Pitch)),
            Channel::Lateral => (Some(Axis::Y), Some(Axis::Roll)),
            Channel::Vertical => (Some(Axis::Z), None),
            Channel::Yaw => (None, Some(Axis::Yaw)),
        }
    }

    /// The body-frame value of the channel-frame translation and rotation (positions, speeds or
    /// accelerations alike): `(translation, rotation)`, `None` for the unused half.
    pub fn to_body(self, translation: f64, rotation: f64) -> (Option<f64>, Option<f64>) {
        match self {
            Channel::Longitudinal => (Some(translation), Some(rotation)),
            Channel::Lateral => (Some(translation), Some(self.rotation_sign() * rotation)),
            Channel::Vertical => (Some(translation), None),
            Channel::Yaw => (None, Some(rotation)),
        }
    }
}

impl std::fmt::Display for Channel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One value per channel, indexed by [`Channel`] (in [`Channel::ALL`] order): the per-channel
/// collections of the 6-DoF configuration ([`crate::sixdof::SixDofConfig`]) instead of four
/// named fields. Serialised as a map from the channel's name (`longitudinal`, `lateral`,
/// `vertical`, `yaw`) to its value: the TOML tables `[longitudinal]`, `[lateral]`, ….
///
/// ```
/// use mca_cueing::channel::{Channel, PerChannel};
/// let mut n = PerChannel::new(|c| c.index());
/// n[Channel::Yaw] += 10;
/// assert_eq!(n[Channel::Lateral], 1);
/// assert_eq!(n.map(|v| v * 2).into_array(), [0, 2, 4, 26]);
/// assert_eq!(n.iter().map(|(c, _)| c).collect::<Vec<_>>(), Channel::ALL);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PerChannel<T>([T; 4]);

impl<T> PerChannel<T> {
    /// `f` of every channel.
    pub fn new(f: impl FnMut(Channel) -> T) -> Self {
        Self(Channel::ALL.map(f))
    }

    /// `f` of every channel, in [`Channel::ALL`] order, or its first error.
    pub fn try_new<E>(mut f: impl FnMut(Channel) -> Result<T, E>) -> Result<Self, E> {
        let [a, b, c, d] = Channel::ALL;
        Ok(Self([f(a)?, f(b)?, f(c)?, f(d)?]))
    }

    /// The values in [`Channel::ALL`] order.
    pub fn from_array(values: [T; 4]) -> Self {
        Self(values)
    }

    /// The values in [`Channel::ALL`] order.
    pub fn into_array(self) -> [T; 4] {
        self.0
    }

    /// The values in [`Channel::ALL`] order, borrowed.
    pub fn as_array(&self) -> &[T; 4] {
        &self.0
    }

    /// Each channel with its value, in [`Channel::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Channel, &T)> {
        Channel::ALL.into_iter().zip(self.0.iter())
    }

    /// Each channel with its value, mutably.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (Channel, &mut T)> {
        Channel::ALL.into_iter().zip(self.0.iter_mut())
    }

    /// The values, in [`Channel::ALL`] order.
    pub fn values(&self) -> std::slice::Iter<'_, T> {
        self.0.iter()
    }

    /// `f` of every value.
    pub fn map<U>(self, f: impl FnMut(T) -> U) -> PerChannel<U> {
        PerChannel(self.0.map(f))
    }
}

impl<T> std::ops::Index<Channel> for PerChannel<T> {
    type Output = T;
    fn index(&self, c: Channel) -> &T {
        &self.0[c.index()]
    }
}

impl<T> std::ops::IndexMut<Channel> for PerChannel<T> {
    fn index_mut(&mut self, c: Channel) -> &mut T {
        &mut self.0[c.index()]
    }
}

impl<T: Serialize> Serialize for PerChannel<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(4))?;
        for (c, v) in self.iter() {
            m.serialize_entry(c.name(), v)?;
        }
        m.end()
    }
}
