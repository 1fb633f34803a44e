//! The built-in lap: its tables, [`LapSpec::builtin`] and [`Recording::builtin_lap`].

use super::{AccelSegment, Bump, BumpShape, Corner, LaneChange, LapSpec};
use crate::error::CueingError;
use crate::recording::Recording;

/// Duration of the lap (s).
pub const LAP_DURATION: f64 = 85.0;

/// Samples of the built-in lap at `dt` (known before it is built).
pub fn lap_len(dt: f64) -> usize {
    ((LAP_DURATION / dt).round() as usize).saturating_add(1)
}

/// The samples of the built-in lap at `dt`, refused ([`CueingError::LapSamples`]) above
/// `max_samples` (`--max-samples`) before the lap is built.
pub fn check_lap_samples(dt: f64, max_samples: usize) -> Result<usize, CueingError> {
    let samples = lap_len(dt);
    if samples > max_samples {
        return Err(CueingError::LapSamples {
            duration: LAP_DURATION,
            dt,
            samples,
            max_samples,
        });
    }
    Ok(samples)
}

/// The raised-cosine transitions of the lap's acceleration profile:
/// `(start time s, duration s, target level m/s²)`. The final release (to 0 over
/// [`LAP_STOP_RELEASE`]) is appended at the instant that brings the car exactly to rest.
pub const LAP_ACCEL_SEGMENTS: [(f64, f64, f64); 11] = [
    (2.0, 0.8, 3.0),   // launch
    (5.0, 0.3, 1.0),   // gear-shift dip
    (5.3, 0.3, 2.2),   // second gear
    (9.0, 1.5, 0.0),   // cruise at 18.01 m/s
    (20.0, 1.0, 2.0),  // accelerate on the straight
    (24.0, 1.0, 0.0),  // cruise at 26.01 m/s
    (27.0, 0.6, -6.0), // brake into corner 2
    (29.5, 0.8, 0.0),  // release while turning in: 10.41 m/s
    (35.5, 1.0, 2.5),  // corner exit
    (40.0, 1.0, 0.0),  // cruise at 21.66 m/s
    (75.0, 1.0, -4.0), // final stop
];

/// Duration of the release of the final stop (s).
pub const LAP_STOP_RELEASE: f64 = 0.6;

/// The corners: `(start time s, ramp duration s, hold duration s, curvature 1/m)`, curvature
/// positive to the right (`1/R`); a raised-cosine ramp in, the hold at constant radius, the same
/// ramp out.
pub const LAP_CORNERS: [(f64, f64, f64, f64); 4] = [
    (12.0, 1.5, 4.0, 1.0 / 60.0),   // 1: right, R = 60 m at 18.01 m/s
    (29.8, 1.2, 3.0, -1.0 / 20.0),  // 2: left, R = 20 m at 10.41 m/s, after braking
    (57.0, 2.0, 3.5, 1.0 / 80.0),   // 3: right, R = 80 m at 21.66 m/s
    (67.0, 1.5, 3.0, -1.0 / 100.0), // 4: left, R = 100 m at 21.66 m/s
];

/// The double lane change: `(start time s, period s, pause s, curvature amplitude 1/m)`:
/// `κ = −κ_lc sin(2π s)` over one period (a lane to the left), straight for the pause, then
/// `κ = +κ_lc sin(2π s)` over one period (back to the right).
pub const LAP_LANE_CHANGE: (f64, f64, f64, f64) = (43.0, 2.5, 1.5, 0.0075);

/// The road bumps under the front axle: `(time s, duration s, height m)`, height positive up
/// (a bump), negative a pothole; half-sine profiles.
pub const LAP_BUMPS: [(f64, f64, f64); 3] = [
    (51.0, 0.25, 0.05),  // a 5 cm bump
    (53.0, 0.15, -0.03), // a 3 cm pothole
    (54.5, 0.2, 0.04),   // a 4 cm bump
];

impl LapSpec {
    /// The built-in lap, [`Recording::builtin_lap`]: the `pub const` tables of this module
    /// ([`LAP_ACCEL_SEGMENTS`], [`LAP_STOP_RELEASE`], [`LAP_CORNERS`], [`LAP_LANE_CHANGE`],
    /// [`LAP_BUMPS`], [`LAP_DURATION`]), named `"builtin-lap"`.
    pub fn builtin() -> Self {
        let (lc_start, lc_period, lc_pause, lc_amp) = LAP_LANE_CHANGE;
        Self {
            name: "builtin-lap".into(),
            description: "launch, four corners (two right, two left), braking into a corner, a \
                          double lane change, road bumps and a pothole, a stop"
                .into(),
            duration: LAP_DURATION,
            accel: LAP_ACCEL_SEGMENTS
                .iter()
                .map(|&(start, duration, level)| AccelSegment::Ramp {
                    start,
                    duration,
                    level,
                })
                .collect(),
            stop_release: LAP_STOP_RELEASE,
            corners: LAP_CORNERS
                .iter()
                .map(|&(start, ramp, hold, curvature)| Corner {
                    start,
                    ramp,
                    hold,
                    curvature,
                })
                .collect(),
            // To the left first: κ = −κ_lc sin, then +κ_lc sin.
            lane_changes: vec![LaneChange {
                start: lc_start,
                period: lc_period,
                curvature: -lc_amp,
                pause: Some(lc_pause),
            }],
            bumps: LAP_BUMPS
                .iter()
                .map(|&(start, duration, height)| Bump {
                    start,
                    duration,
                    height,
                    shape: BumpShape::HalfSine,
                })
                .collect(),
        }
    }
}

impl Recording {
    /// The built-in 85 s 6-DoF lap sampled at `dt` (`0 < dt ≤ 0.1`), named `"builtin-lap"`;
    /// see [`crate::recording::lap`] for how it is made. Samples at `t_k = k·dt` for
    /// `k = 0..=round(85/dt)`, all three attitude angles recorded. The same as
    /// [`Recording::from_lap_spec`]`(&`[`LapSpec::builtin`]`(), dt)`.
    pub fn builtin_lap(dt: f64) -> Result<Recording, CueingError> {
        Self::from_lap_spec(&LapSpec::builtin(), dt)
    }
}
