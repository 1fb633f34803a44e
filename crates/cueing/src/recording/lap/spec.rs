//! The tables of a drive of the lap's vehicle model: [`LapSpec`] and its entries.

#[cfg(doc)]
use super::LAP_WHEELBASE;
#[cfg(doc)]
use crate::recording::Recording;

/// One entry of a [`LapSpec`]'s acceleration profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AccelSegment {
    /// A raised-cosine transition from the current level to `level` (m/s²) over `duration` (s)
    /// from `start` (s); the level holds until the next entry.
    Ramp {
        /// Start time (s).
        start: f64,
        /// Duration of the transition (s, > 0).
        duration: f64,
        /// The level reached (m/s²).
        level: f64,
    },
    /// A stop in the middle of the drive: the current (braking, `< 0`) level holds until, released
    /// to 0 over `release` (s), it brings the car exactly to rest (the instant is computed, as
    /// for the final stop). The next entry starts at the earliest when the car is at rest.
    Stop {
        /// Duration of the release (s, > 0).
        release: f64,
    },
}

/// A corner of a [`LapSpec`]: a raised-cosine ramp of the curvature from 0 to `curvature` over
/// `ramp`, the hold at constant radius for `hold`, the same ramp back to 0. With `hold = 0`
/// it is one cosine bell of curvature (a slalom gate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// Start time (s).
    pub start: f64,
    /// Duration of each ramp (s, > 0).
    pub ramp: f64,
    /// Duration at constant curvature (s, ≥ 0).
    pub hold: f64,
    /// Curvature `1/R` (1/m), positive turning right.
    pub curvature: f64,
}

/// A lane change of a [`LapSpec`]: one period of `κ = c sin(2π s/period)` (a lane to the right
/// for `c > 0`, to the left for `c < 0`: lateral offset `v² |c| period²/(2π)`, the heading back
/// to where it was) and, for a double lane change, after `pause` one period of
/// `κ = −c sin(2π s/period)` (back to the first lane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneChange {
    /// Start time (s).
    pub start: f64,
    /// Duration of each lane change (s, > 0).
    pub period: f64,
    /// The curvature amplitude `c` (1/m), positive to the right first.
    pub curvature: f64,
    /// `Some(pause)` (s, ≥ 0): a double lane change, back after `pause` in the other lane;
    /// `None`: a single lane change.
    pub pause: Option<f64>,
}

impl LaneChange {
    /// When the (double) lane change is over (s).
    pub fn end(&self) -> f64 {
        match self.pause {
            Some(p) => self.start + self.period + p + self.period,
            None => self.start + self.period,
        }
    }
}

/// The height profile of a [`Bump`] over `s` in `[0, duration)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BumpShape {
    /// `h = height sin(π s/duration)`: a sharp edge (the road's slope jumps at both ends), a
    /// bump, a speed hump, a pothole, a joint.
    HalfSine,
    /// `h = height (1 − cos(2π s/duration))/2`: smooth everywhere, a crest or a dip.
    Cosine,
}

/// A road bump of a [`LapSpec`] under the front axle, a height profile ([`BumpShape`]) met by
/// the rear axle [`LAP_WHEELBASE`]` / v(start)` later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    /// Time the front axle meets it (s).
    pub start: f64,
    /// Duration under one axle (s, > 0).
    pub duration: f64,
    /// Height (m): positive a bump, negative a pothole or a dip.
    pub height: f64,
    /// The profile.
    pub shape: BumpShape,
}

/// Whether a drive of [`LapSpec::library`] is for tuning or for validation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Split {
    /// Used by tuning.
    Train,
    /// Never used by tuning; results are reported on it.
    Validation,
}

impl Split {
    /// `"train"` or `"validation"` (the directory under `data/drives6/`).
    pub fn as_str(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Validation => "validation",
        }
    }
}

/// A drive of the lap's vehicle model (module docs): the tables of its inputs. The model
/// (suspension, heave, wheelbase, integration) is the same for every spec;
/// [`Recording::from_lap_spec`] validates and samples it.
#[derive(Clone, Debug, PartialEq)]
pub struct LapSpec {
    /// Name of the drive (the scenario's name and the CSV file's stem).
    pub name: String,
    /// One line on what the drive contains.
    pub description: String,
    /// Duration (s, > 0); samples at `k·dt` for `k = 0..=round(duration/dt)`.
    pub duration: f64,
    /// The acceleration profile from 0 m/s² at rest, in time order; the last entry must be a
    /// [`AccelSegment::Ramp`] to a braking (`< 0`) level: the final stop.
    pub accel: Vec<AccelSegment>,
    /// Duration of the release of the final stop (s, > 0), at the instant that brings the car
    /// exactly to rest.
    pub stop_release: f64,
    /// The corners, in time order, not overlapping.
    pub corners: Vec<Corner>,
    /// The lane changes, in time order, not overlapping.
    pub lane_changes: Vec<LaneChange>,
    /// The road bumps, in time order.
    pub bumps: Vec<Bump>,
}
