//! The validation of a [`LapSpec`] by [`LapProfile::from_spec`].

use super::{
    AccelSegment, Bump, BumpShape, Corner, LAP_WHEELBASE, LaneChange, LapProfile, LapSpec,
};
use crate::error::CueingError;
use std::f64::consts::PI;

/// Slack allowed between consecutive times (s): `5.0 + 0.3` is `5.3` to within rounding.
const TIME_SLACK: f64 = 1e-9;

/// The checks of [`LapProfile::from_spec`] on one spec: its name (for the messages) and its
/// duration (everything must be over by then).
pub(super) struct SpecCheck<'a> {
    pub(super) name: &'a str,
    pub(super) duration: f64,
}

impl SpecCheck<'_> {
    /// The error naming the spec and `what` is wrong.
    pub(super) fn bad(&self, what: String) -> CueingError {
        CueingError::InvalidScenario {
            reason: format!("lap spec {:?}: {what}", self.name),
        }
    }

    fn finite(&self, what: &str, v: f64) -> Result<(), CueingError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.bad(format!("{what} = {v} is not finite")))
        }
    }

    pub(super) fn positive(&self, what: &str, v: f64) -> Result<(), CueingError> {
        self.finite(what, v)?;
        if v > 0.0 {
            Ok(())
        } else {
            Err(self.bad(format!("{what} = {v} must be > 0")))
        }
    }

    fn non_negative(&self, what: &str, v: f64) -> Result<(), CueingError> {
        self.finite(what, v)?;
        if v >= 0.0 {
            Ok(())
        } else {
            Err(self.bad(format!("{what} = {v} must be ≥ 0")))
        }
    }

    /// `what`, ending at `end`, is over by the duration.
    fn within(&self, what: &str, end: f64) -> Result<(), CueingError> {
        let dur = self.duration;
        if end <= dur + TIME_SLACK {
            Ok(())
        } else {
            Err(self.bad(format!(
                "{what} ends at {end} s, after the duration {dur} s"
            )))
        }
    }

    /// `earlier` (ending at `end`) and `later` (starting at `start`) do not overlap.
    fn in_order(
        &self,
        later: &str,
        start: f64,
        earlier: &str,
        end: f64,
    ) -> Result<(), CueingError> {
        if start < end - TIME_SLACK {
            return Err(self.bad(format!(
                "{later} starts at {start} s, before {earlier} ends at {end} s (times must \
                 increase)"
            )));
        }
        Ok(())
    }

    /// The start of a stop at speed `v` and braking `level` after `t`: hold at `level` (< 0) for
    /// `h`, then release to 0 over `release`, so that `v + level·h + level·release/2 = 0`.
    fn stop(
        &self,
        i: &dyn std::fmt::Display,
        v: f64,
        level: f64,
        t: f64,
        release: f64,
    ) -> Result<f64, CueingError> {
        if level >= 0.0 {
            return Err(self.bad(format!(
                "{i}: a stop needs a braking level < 0, the level is {level} m/s²"
            )));
        }
        let hold = -(v + level * 0.5 * release) / level;
        if hold < -TIME_SLACK {
            return Err(self.bad(format!(
                "{i}: the speed would become negative ({v} m/s at {t} s is too slow to \
                 release the brake over {release} s): the car would reverse"
            )));
        }
        Ok(t + hold)
    }

    /// The acceleration profile, the stops resolved: `(start, duration, level)` per transition,
    /// the final stop's release last. The speed at the end of each transition, exactly: a
    /// transition from a0 to a1 over T adds T (a0 + a1)/2, a hold at a adds a·duration.
    pub(super) fn accel_segments(
        &self,
        spec: &LapSpec,
    ) -> Result<Vec<(f64, f64, f64)>, CueingError> {
        let Some(&AccelSegment::Ramp { level: last, .. }) = spec.accel.last() else {
            return Err(self.bad(
                "the acceleration profile must end with a ramp to a braking level (the final \
                 stop)"
                    .into(),
            ));
        };
        if last >= 0.0 {
            return Err(self.bad(format!(
                "the last acceleration level is {last} m/s²: the final stop needs a braking \
                 level < 0"
            )));
        }
        let mut segs: Vec<(f64, f64, f64)> = Vec::with_capacity(spec.accel.len() + 1);
        let (mut v, mut level, mut t) = (0.0, 0.0, 0.0);
        for (i, seg) in spec.accel.iter().enumerate() {
            let (t0, d, a1) = match *seg {
                AccelSegment::Ramp {
                    start,
                    duration,
                    level,
                } => {
                    self.non_negative(&format!("accel[{i}].start"), start)?;
                    self.positive(&format!("accel[{i}].duration"), duration)?;
                    self.finite(&format!("accel[{i}].level"), level)?;
                    (start, duration, level)
                }
                AccelSegment::Stop { release } => {
                    self.positive(&format!("accel[{i}].release"), release)?;
                    let t0 = self.stop(&format_args!("accel[{i}] (stop)"), v, level, t, release)?;
                    (t0, release, 0.0)
                }
            };
            if t0 < t - TIME_SLACK {
                return Err(self.bad(format!(
                    "accel[{i}] starts at {t0} s, before the previous transition ends at {t} s \
                     (times must increase)"
                )));
            }
            segs.push((t0, d, a1));
            v += level * (t0 - t) + d * 0.5 * (level + a1);
            level = a1;
            t = t0 + d;
        }
        let t0 = self.stop(&"the final stop", v, level, t, spec.stop_release)?;
        segs.push((t0, spec.stop_release, 0.0));
        self.within("the final stop", t0 + spec.stop_release)?;
        Ok(segs)
    }

    /// A curvature of a corner or lane change: a radius of at least 5 m.
    fn curvature(&self, what: &str, curvature: f64) -> Result<(), CueingError> {
        self.finite(what, curvature)?;
        if curvature.abs() > 0.2 {
            return Err(self.bad(format!("{what} = {curvature} 1/m: a radius under 5 m")));
        }
        Ok(())
    }

    pub(super) fn corners(&self, corners: &[Corner]) -> Result<(), CueingError> {
        for (i, c) in corners.iter().enumerate() {
            self.non_negative(&format!("corners[{i}].start"), c.start)?;
            self.positive(&format!("corners[{i}].ramp"), c.ramp)?;
            self.non_negative(&format!("corners[{i}].hold"), c.hold)?;
            self.curvature(&format!("corners[{i}].curvature"), c.curvature)?;
            if i > 0 {
                let p = &corners[i - 1];
                let end = p.start + 2.0 * p.ramp + p.hold;
                let earlier = format!("corners[{}]", i - 1);
                self.in_order(&format!("corners[{i}]"), c.start, &earlier, end)?;
            }
            self.within(&format!("corners[{i}]"), c.start + 2.0 * c.ramp + c.hold)?;
        }
        Ok(())
    }

    pub(super) fn lane_changes(&self, lane_changes: &[LaneChange]) -> Result<(), CueingError> {
        for (i, l) in lane_changes.iter().enumerate() {
            self.non_negative(&format!("lane_changes[{i}].start"), l.start)?;
            self.positive(&format!("lane_changes[{i}].period"), l.period)?;
            self.curvature(&format!("lane_changes[{i}].curvature"), l.curvature)?;
            if let Some(p) = l.pause {
                self.non_negative(&format!("lane_changes[{i}].pause"), p)?;
            }
            if i > 0 {
                let end = lane_changes[i - 1].end();
                let earlier = format!("lane_changes[{}]", i - 1);
                self.in_order(&format!("lane_changes[{i}]"), l.start, &earlier, end)?;
            }
            self.within(&format!("lane_changes[{i}]"), l.end())?;
        }
        Ok(())
    }

    pub(super) fn bumps(&self, bumps: &[Bump]) -> Result<(), CueingError> {
        for (i, b) in bumps.iter().enumerate() {
            self.non_negative(&format!("bumps[{i}].start"), b.start)?;
            self.positive(&format!("bumps[{i}].duration"), b.duration)?;
            self.finite(&format!("bumps[{i}].height"), b.height)?;
            if b.height.abs() > 1.0 {
                return Err(self.bad(format!("bumps[{i}].height = {} m: more than 1 m", b.height)));
            }
            if i > 0 && b.start <= bumps[i - 1].start {
                return Err(self.bad(format!(
                    "bumps[{i}] at {} s is not after bumps[{}] at {} s (times must increase)",
                    b.start,
                    i - 1,
                    bumps[i - 1].start
                )));
            }
        }
        Ok(())
    }

    /// The speed never negative: its minima are where a_x turns from < 0 to ≥ 0 — at the ends of
    /// transitions or where a transition crosses 0 — or at the ends of the drive.
    pub(super) fn speed_never_negative(&self, p: &LapProfile) -> Result<(), CueingError> {
        let mut candidates = vec![0.0, p.duration];
        let mut a0 = 0.0;
        for &(t0, d, a1) in &p.segs {
            candidates.extend([t0, t0 + d]);
            if a0 < 0.0 && a1 > 0.0 {
                let r: f64 = -a0 / (a1 - a0);
                candidates.push(t0 + d * (1.0 - 2.0 * r).acos() / PI);
            }
            a0 = a1;
        }
        let vmax = candidates
            .iter()
            .map(|&t| p.raw_speed(t).abs())
            .fold(0.0, f64::max);
        for &t in &candidates {
            let v = p.raw_speed(t);
            if v < -1e-9 * (1.0 + vmax) {
                return Err(self.bad(format!(
                    "the speed would become negative ({v} m/s at {t} s): the car would reverse"
                )));
            }
        }
        Ok(())
    }

    /// The bumps with the rear axle's delay at the speed each is met (≥ 1 m/s), rear axle
    /// included over by the duration.
    #[allow(clippy::type_complexity)]
    pub(super) fn placed_bumps(
        &self,
        p: &LapProfile,
        bumps: &[Bump],
    ) -> Result<Vec<(f64, f64, f64, f64, BumpShape)>, CueingError> {
        let mut out = Vec::with_capacity(bumps.len());
        for (i, b) in bumps.iter().enumerate() {
            let v = p.speed(b.start);
            if v < 1.0 {
                return Err(self.bad(format!(
                    "bumps[{i}] at {} s is met at {v} m/s: the car must move (≥ 1 m/s)",
                    b.start
                )));
            }
            out.push((
                b.start,
                b.duration,
                b.height,
                LAP_WHEELBASE / v.max(1.0),
                b.shape,
            ));
            self.within(
                &format!("bumps[{i}] (rear axle)"),
                b.start + b.duration + LAP_WHEELBASE / v,
            )?;
        }
        Ok(out)
    }
}
