//! The drive library, [`LapSpec::library`], written down with [`Plan`].

use super::{AccelSegment, Bump, BumpShape, Corner, LaneChange, LapSpec, Split};
use std::f64::consts::PI;

/// A drive of [`LapSpec::library`] written down as the driver does it: a cursor time and the
/// speed at it; every manoeuvre starts at the cursor and moves it on.
struct Plan {
    spec: LapSpec,
    /// Cursor (s).
    t: f64,
    /// Speed at the cursor (m/s), the exact value in exact arithmetic.
    v: f64,
}

impl Plan {
    /// At rest until `launch` (s).
    fn new(name: &str, description: &str, launch: f64) -> Self {
        Self {
            spec: LapSpec {
                name: name.into(),
                description: description.into(),
                duration: 0.0,
                accel: Vec::new(),
                stop_release: 0.0,
                corners: Vec::new(),
                lane_changes: Vec::new(),
                bumps: Vec::new(),
            },
            t: launch,
            v: 0.0,
        }
    }

    /// Keep the speed for `dt` (s); a negative `dt` moves the cursor back (the next manoeuvre
    /// overlaps the end of the previous one: trail braking, accelerating out of a corner).
    fn cruise(&mut self, dt: f64) -> &mut Self {
        self.t += dt;
        self
    }

    /// Change the speed to `v1` at the level `a` (m/s², its sign that of `v1 − v`): a
    /// raised-cosine ramp to `a` over `ramp`, the hold, the ramp back to 0 over `ramp`.
    fn speed_to(&mut self, v1: f64, a: f64, ramp: f64) -> &mut Self {
        let hold = (v1 - self.v) / a - ramp;
        assert!(
            hold >= 0.0,
            "{}: speed_to({v1}, {a}, {ramp})",
            self.spec.name
        );
        self.spec.accel.push(AccelSegment::Ramp {
            start: self.t,
            duration: ramp,
            level: a,
        });
        self.spec.accel.push(AccelSegment::Ramp {
            start: self.t + ramp + hold,
            duration: ramp,
            level: 0.0,
        });
        self.t += 2.0 * ramp + hold;
        self.v = v1;
        self
    }

    /// When braking at `a` (< 0, reached over `ramp`) and releasing over `release` brings the
    /// car to rest: `(ramp + hold + release)`.
    fn stop_time(&self, a: f64, ramp: f64, release: f64) -> f64 {
        let v_r = self.v + 0.5 * a * ramp;
        ramp - (v_r + 0.5 * a * release) / a + release
    }

    /// Stop in the middle of the drive ([`AccelSegment::Stop`]).
    fn stop(&mut self, a: f64, ramp: f64, release: f64) -> &mut Self {
        self.spec.accel.push(AccelSegment::Ramp {
            start: self.t,
            duration: ramp,
            level: a,
        });
        self.spec.accel.push(AccelSegment::Stop { release });
        self.t += self.stop_time(a, ramp, release);
        self.v = 0.0;
        self
    }

    /// A corner of radius `radius` (m, positive to the right, negative to the left) turning
    /// the heading by `degrees` at the cursor's speed: ramps of `ramp`, the hold what the
    /// angle needs.
    fn corner(&mut self, radius: f64, degrees: f64, ramp: f64) -> &mut Self {
        let hold = degrees.to_radians() / (self.v / radius.abs()) - ramp;
        assert!(
            hold >= 0.0,
            "{}: corner({radius}, {degrees})",
            self.spec.name
        );
        self.curve(radius, ramp, hold)
    }

    /// A corner of radius `radius` (m, signed as [`Plan::corner`]) with ramps of `ramp` and a
    /// hold of `hold` (s).
    fn curve(&mut self, radius: f64, ramp: f64, hold: f64) -> &mut Self {
        self.spec.corners.push(Corner {
            start: self.t,
            ramp,
            hold,
            curvature: 1.0 / radius,
        });
        self.t += 2.0 * ramp + hold;
        self
    }

    /// A slalom at the cursor's speed through `gates` cones `spacing` (m) apart: one cosine
    /// bell of curvature per cone ([`Corner`] with no hold), alternating, of amplitude
    /// `curvature` (1/m, the first to the right if > 0), the first and the last at half
    /// amplitude so that the heading swings symmetrically and ends where it began. `gates`
    /// must be odd.
    fn slalom(&mut self, gates: usize, spacing: f64, curvature: f64) -> &mut Self {
        assert!(gates % 2 == 1 && gates >= 3);
        let ramp = 0.5 * spacing / self.v;
        for g in 0..gates {
            let sign = if g % 2 == 0 { 1.0 } else { -1.0 };
            let scale = if g == 0 || g == gates - 1 { 0.5 } else { 1.0 };
            self.spec.corners.push(Corner {
                start: self.t,
                ramp,
                hold: 0.0,
                curvature: sign * scale * curvature,
            });
            self.t += 2.0 * ramp;
        }
        self
    }

    /// A lane change at the cursor's speed by `offset` (m, positive to the right) over
    /// `period` (s); with `pause = Some(p)`, back after `p` s (a double lane change).
    fn lane_change(&mut self, offset: f64, period: f64, pause: Option<f64>) -> &mut Self {
        let c = 2.0 * PI * offset / (self.v * self.v * period * period);
        let l = LaneChange {
            start: self.t,
            period,
            curvature: c,
            pause,
        };
        self.t = l.end();
        self.spec.lane_changes.push(l);
        self
    }

    /// A road bump of `height` (m) under the front axle `after` (s) from the cursor, `length`
    /// (m) long at the cursor's speed; the cursor does not move.
    fn bump(&mut self, after: f64, length: f64, height: f64) -> &mut Self {
        self.spec.bumps.push(Bump {
            start: self.t + after,
            duration: length / self.v,
            height,
            shape: BumpShape::HalfSine,
        });
        self
    }

    /// A crest (`height > 0`) or a dip (`< 0`) of [`BumpShape::Cosine`], `length` (m) long at
    /// the cursor's speed, `after` (s) from the cursor; the cursor does not move.
    fn crest(&mut self, after: f64, length: f64, height: f64) -> &mut Self {
        self.spec.bumps.push(Bump {
            start: self.t + after,
            duration: length / self.v,
            height,
            shape: BumpShape::Cosine,
        });
        self
    }

    /// A road bump of `height` (m) under the front axle `after` (s) from the cursor, lasting
    /// `duration` (s) under one axle (for a bump met while the speed changes); the cursor does
    /// not move.
    fn bump_for(&mut self, after: f64, duration: f64, height: f64) -> &mut Self {
        self.spec.bumps.push(Bump {
            start: self.t + after,
            duration,
            height,
            shape: BumpShape::HalfSine,
        });
        self
    }

    /// The final stop (braking at `a` < 0 reached over `ramp`, released over `release`), then
    /// `rest` s at rest.
    fn finish(mut self, a: f64, ramp: f64, release: f64, rest: f64) -> LapSpec {
        self.spec.accel.push(AccelSegment::Ramp {
            start: self.t,
            duration: ramp,
            level: a,
        });
        self.spec.stop_release = release;
        self.spec.duration = (self.t + self.stop_time(a, ramp, release) + rest).ceil();
        self.spec.bumps.sort_by(|a, b| a.start.total_cmp(&b.start));
        self.spec
    }
}

impl LapSpec {
    /// The library of 6-DoF drives of the lap's model besides the built-in lap (module docs,
    /// "The drive library"): four for tuning ([`Split::Train`]: `slalom`, `city`, `highway`,
    /// `country`) and two for validation ([`Split::Validation`]: `mountain`,
    /// `double_lane_change`; the built-in lap is validation too and is not listed). Every
    /// spec is valid; the files of `data/drives6/` are these drives at `dt = 0.01`.
    pub fn library() -> Vec<(LapSpec, Split)> {
        vec![
            (Self::slalom(), Split::Train),
            (Self::city(), Split::Train),
            (Self::highway(), Split::Train),
            (Self::country(), Split::Train),
            (Self::mountain(), Split::Validation),
            (Self::double_lane_change(), Split::Validation),
        ]
    }

    /// `slalom` (training): module docs.
    pub fn slalom() -> Self {
        let mut p = Plan::new(
            "slalom",
            "launch to 15 m/s, a slalom through 11 cones 18 m apart, a stop",
            2.0,
        );
        p.speed_to(15.0, 2.5, 0.8)
            .cruise(2.0)
            .slalom(11, 18.0, 0.028)
            .cruise(2.0);
        p.finish(-5.0, 0.8, 0.6, 4.0)
    }

    /// `city` (training): module docs.
    pub fn city() -> Self {
        let mut p = Plan::new(
            "city",
            "low speed: launches and stops at junctions, four tight corners R 12-25 m at \
             6-9 m/s, two speed humps (7 and 10 cm), a pothole, a stop",
            2.0,
        );
        p.speed_to(9.0, 2.0, 0.8)
            .cruise(1.5)
            .speed_to(7.0, -2.0, 0.6)
            .corner(15.0, 90.0, 1.0)
            .speed_to(9.0, 1.8, 0.6)
            .cruise(1.0)
            .speed_to(6.0, -2.0, 0.6)
            .bump(0.5, 3.7, 0.07)
            .cruise(2.0)
            .speed_to(8.0, 1.5, 0.6)
            .cruise(1.5)
            .stop(-3.0, 0.6, 0.5)
            .cruise(3.0)
            .speed_to(8.0, 2.2, 0.8)
            .corner(-20.0, 90.0, 1.0)
            .cruise(1.5)
            .bump(0.5, 1.0, -0.04)
            .cruise(1.5)
            .speed_to(6.0, -2.0, 0.6)
            .corner(12.0, 90.0, 1.0)
            .speed_to(9.0, 2.0, 0.6)
            .cruise(1.5)
            .speed_to(7.0, -2.0, 0.6)
            .bump(0.5, 4.0, 0.10)
            .cruise(2.0)
            .stop(-3.5, 0.6, 0.5)
            .cruise(2.5)
            .speed_to(9.0, 2.5, 0.8)
            .corner(-25.0, 60.0, 1.0)
            .cruise(1.5);
        p.finish(-3.5, 0.6, 0.5, 4.0)
    }

    /// `highway` (training): module docs.
    pub fn highway() -> Self {
        let mut p = Plan::new(
            "highway",
            "merge to 28 m/s, 28-33 m/s on long curves R 400-900 m, two single lane changes, \
             expansion joints, a stop",
            2.0,
        );
        p.speed_to(28.0, 2.5, 1.0)
            .cruise(1.0)
            .curve(600.0, 3.0, 6.0)
            .cruise(1.5)
            .lane_change(-3.5, 4.0, None)
            .speed_to(33.0, 1.2, 1.0)
            .bump(0.5, 1.6, 0.008)
            .bump(1.5, 1.6, 0.008)
            .cruise(2.0)
            .curve(-900.0, 3.0, 7.0)
            .cruise(1.0)
            .lane_change(3.5, 4.5, None)
            .speed_to(30.0, -1.0, 1.0)
            .curve(400.0, 3.0, 5.0)
            .bump(1.0, 1.5, 0.01)
            .bump(2.5, 1.5, 0.01)
            .cruise(1.0);
        p.finish(-3.0, 1.0, 0.8, 4.0)
    }

    /// `country` (training): module docs.
    pub fn country() -> Self {
        let mut p = Plan::new(
            "country",
            "alternating corners R 70-180 m at 15-22 m/s, braking before two of them, a crest \
             and a dip, a stop",
            2.0,
        );
        p.speed_to(20.0, 2.5, 0.8)
            .cruise(1.5)
            .curve(120.0, 1.5, 2.5)
            .cruise(1.0)
            .curve(-180.0, 1.5, 2.0)
            .speed_to(22.0, 1.0, 0.8)
            .crest(0.5, 55.0, 0.4)
            .cruise(3.5)
            .speed_to(15.0, -4.0, 0.6)
            .curve(70.0, 1.2, 2.0)
            .speed_to(20.0, 2.0, 0.8)
            .crest(0.5, 40.0, -0.3)
            .cruise(3.0)
            .curve(-100.0, 1.5, 2.0)
            .cruise(0.5)
            .speed_to(16.0, -4.5, 0.6)
            .curve(80.0, 1.2, 2.5)
            .speed_to(21.0, 2.0, 0.8)
            .curve(-150.0, 1.5, 3.0)
            .cruise(1.5);
        p.finish(-3.5, 0.8, 0.6, 4.0)
    }

    /// `mountain` (validation): module docs.
    pub fn mountain() -> Self {
        let mut p = Plan::new(
            "mountain",
            "four hairpins R 15-30 m, hard braking (6-7 m/s²) before each and accelerating out \
             (3 m/s²), bumps on the climbs and on the descents, a stop",
            2.0,
        );
        p.bump_for(3.0, 0.2, 0.04) // on the climb, while accelerating
            .speed_to(18.0, 3.0, 0.8)
            .cruise(1.0)
            .bump_for(0.3, 0.17, 0.04) // on the descent, while braking
            .speed_to(7.0, -7.0, 0.5)
            .corner(15.0, 180.0, 1.0)
            .cruise(-0.5)
            .speed_to(17.0, 3.0, 0.8)
            .cruise(1.0)
            .speed_to(9.0, -6.5, 0.5)
            .corner(-25.0, 180.0, 1.2)
            .cruise(-0.5)
            .bump_for(1.5, 0.12, 0.05) // on the climb
            .speed_to(18.0, 3.0, 0.8)
            .cruise(1.0)
            .speed_to(8.0, -7.0, 0.5)
            .corner(20.0, 180.0, 1.0)
            .cruise(-0.5)
            .speed_to(16.0, 3.0, 0.8)
            .cruise(1.0)
            .bump_for(0.3, 0.19, -0.04) // a pothole on the descent, braking
            .speed_to(10.0, -6.0, 0.5)
            .corner(-30.0, 180.0, 1.2)
            .cruise(-0.5)
            .speed_to(15.0, 3.0, 0.8)
            .cruise(1.0);
        p.finish(-5.0, 0.6, 0.6, 4.0)
    }

    /// `double_lane_change` (validation): module docs.
    pub fn double_lane_change() -> Self {
        let mut p = Plan::new(
            "double_lane_change",
            "ISO 3888-style double lane change (3.5 m to the left and back) at 20 m/s, a stop, \
             the same at 25 m/s, a stop",
            2.0,
        );
        p.speed_to(20.0, 3.0, 0.8)
            .cruise(2.0)
            .lane_change(-3.5, 1.8, Some(1.25))
            .cruise(2.5)
            .stop(-5.0, 0.6, 0.5)
            .cruise(3.0)
            .speed_to(25.0, 3.0, 0.8)
            .cruise(2.0)
            .lane_change(-3.5, 2.0, Some(1.0))
            .cruise(2.5);
        p.finish(-5.0, 0.6, 0.5, 4.0)
    }
}
