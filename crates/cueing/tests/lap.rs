//! The built-in 6-DoF lap ([`MotionScenario::builtin_lap`], issue 13): shape, realism and the
//! consistency of its vehicle model.

use mca_cueing::lap::{
    LAP_BUMPS, LAP_CORNERS, LAP_DURATION, LAP_LANE_CHANGE, LapProfile, ROLL_GAIN,
};
use mca_cueing::{Channel, CueingError, MotionScenario};

fn lap() -> MotionScenario {
    MotionScenario::builtin_lap(0.01).unwrap()
}

#[test]
fn length_dt_and_name() {
    for dt in [0.01, 0.005, 0.02, 0.1] {
        let s = MotionScenario::builtin_lap(dt).unwrap();
        assert_eq!(s.len(), (LAP_DURATION / dt).round() as usize + 1, "dt={dt}");
        assert_eq!((s.dt(), s.name()), (dt, "builtin-lap"));
        assert!((s.duration() - LAP_DURATION).abs() < 1e-9);
        assert!((60.0..=90.0).contains(&s.duration()));
        assert_eq!(s.t()[0], 0.0);
        assert!(s.warnings().is_empty());
        assert_eq!(s.sample(0).att_known, [true; 3]);
    }
}

#[test]
fn speed_never_negative_and_ends_at_rest() {
    let s = lap();
    let p = LapProfile::new();
    let mut vmax = 0.0f64;
    for &t in s.t() {
        let v = p.speed(t);
        assert!(v >= 0.0, "t={t}: {v}");
        vmax = vmax.max(v);
    }
    assert!(vmax > 20.0 && vmax <= 30.0, "top speed {vmax}");
    // The speed is the integral of a_x: the trapezoidal sum of the samples agrees.
    let mut v = 0.0f64;
    let mut vmin = 0.0f64;
    for k in 1..s.len() {
        v += 0.5 * (s.a(0)[k - 1] + s.a(0)[k]) * s.dt();
        vmin = vmin.min(v);
        assert!((v - p.speed(s.t()[k])).abs() < 1e-3, "k={k}");
    }
    assert!(vmin > -1e-3, "{vmin}");
    // At rest at both ends: no acceleration, no turning, no motion of the body.
    assert!(p.speed(LAP_DURATION) < 1e-9);
    assert!(p.speed(LAP_DURATION - 3.0) < 1e-9);
    for k in [0, s.len() - 1] {
        let m = s.sample(k);
        for i in 0..3 {
            assert!(m.a[i].abs() < 1e-6, "k={k} a{i}={}", m.a[i]);
            assert!(m.w[i].abs() < 1e-6, "k={k} w{i}={}", m.w[i]);
        }
        assert!(m.att[0].abs() < 1e-6 && m.att[1].abs() < 1e-6);
    }
    // A launch from standstill.
    assert_eq!(p.speed(1.9), 0.0);
    assert!(s.a(0)[300] > 2.0);
}

#[test]
fn every_column_finite_and_realistic() {
    let s = lap();
    for m in s.samples() {
        m.validate().unwrap();
        assert!(m.a[0].abs() <= 7.0, "{m:?}");
        assert!(m.a[1].abs() <= 8.0, "{m:?}");
        assert!(m.a[0].hypot(m.a[1]) <= 8.0, "{m:?}");
        assert!(m.a[2].abs() <= 5.0, "{m:?}");
        assert!(m.att[0].abs() < 0.07 && m.att[1].abs() < 0.05, "{m:?}");
        assert!(m.w[0].abs() < 0.3 && m.w[1].abs() < 0.3, "{m:?}");
    }
    // Braking (−6 m/s²) and acceleration both present.
    assert!(s.a(0).iter().any(|&a| a < -5.5));
    assert!(s.a(0).iter().any(|&a| a > 2.5));
    // Every channel projects.
    for c in Channel::ALL {
        assert_eq!(s.channel(c).unwrap().len(), s.len());
    }
}

#[test]
fn lateral_acceleration_is_speed_times_yaw_rate() {
    let s = lap();
    let p = LapProfile::new();
    let mut psi = 0.0;
    for k in 0..s.len() {
        let t = s.t()[k];
        let (v, w) = (p.speed(t), s.w(2)[k]);
        assert_eq!(w, v * p.curvature(t), "k={k}");
        assert!(
            (s.a(1)[k] - v * w).abs() <= 1e-12 * (1.0 + s.a(1)[k].abs()),
            "k={k}"
        );
        // ψ is the integral of ω_ψ (trapezoid vs RK4).
        if k > 0 {
            psi += 0.5 * (s.w(2)[k - 1] + w) * s.dt();
            assert!((s.att(2).unwrap()[k] - psi).abs() < 1e-3, "k={k}");
        }
    }
}

#[test]
fn left_and_right_corners_and_the_lane_change() {
    let s = lap();
    let a_y = s.a(1);
    assert!(a_y.iter().any(|&a| a > 3.0), "no right corner");
    assert!(a_y.iter().any(|&a| a < -3.0), "no left corner");
    assert!(LAP_CORNERS.iter().any(|c| c.3 > 0.0) && LAP_CORNERS.iter().any(|c| c.3 < 0.0));
    // The double lane change: left first, then back; heading back to where it was.
    let (t0, period, pause, _) = LAP_LANE_CHANGE;
    let at = |t: f64| (t / s.dt()).round() as usize;
    assert!(a_y[at(t0 + 0.25 * period)] < -3.0);
    assert!(a_y[at(t0 + 0.75 * period)] > 3.0);
    assert!(a_y[at(t0 + period + pause + 0.25 * period)] > 3.0);
    let psi = s.att(2).unwrap();
    let before = psi[at(t0 - 0.1)];
    let after = psi[at(t0 + 2.0 * period + pause + 0.1)];
    assert!((after - before).abs() < 1e-3, "{before} -> {after}");
    // Braking into corner 2: strong deceleration while the curvature builds.
    let t2 = LAP_CORNERS[1].0;
    assert!(s.a(0)[at(t2 - 0.5)] < -3.0);
    assert!(s.a(0)[at(t2 + 0.3)] < -0.5 && a_y[at(t2 + 0.3)] < -0.1);
}

#[test]
fn roll_is_out_of_the_corner() {
    let s = lap();
    let (a_y, phi) = (s.a(1), s.att(0).unwrap());
    for &(t0, ramp, hold, _) in &LAP_CORNERS {
        // Late in the hold the roll mode has settled: φ ≈ −k_φ a_y.
        let k = ((t0 + ramp + 0.9 * hold) / s.dt()).round() as usize;
        assert!(a_y[k].abs() > 3.0);
        assert!(
            phi[k] * a_y[k] < 0.0,
            "t0={t0}: φ={} a_y={}",
            phi[k],
            a_y[k]
        );
        assert!((phi[k] + ROLL_GAIN * a_y[k]).abs() < 0.1 * ROLL_GAIN * a_y[k].abs());
    }
    // w_roll is the derivative of φ, w_pitch that of θ.
    let th = s.att(1).unwrap();
    for k in 1..s.len() - 1 {
        let dphi = (phi[k + 1] - phi[k - 1]) / (2.0 * s.dt());
        let dth = (th[k + 1] - th[k - 1]) / (2.0 * s.dt());
        assert!((dphi - s.w(0)[k]).abs() < 2e-3, "k={k}");
        assert!((dth - s.w(1)[k]).abs() < 5e-3, "k={k}");
    }
}

#[test]
fn bumps_are_felt_vertically_and_in_pitch() {
    let s = lap();
    let a_z = s.a(2);
    assert!(a_z.iter().any(|&a| a.abs() > 1.0));
    let at = |t: f64| (t / s.dt()).round() as usize;
    let first = LAP_BUMPS[0].0;
    // Nothing before the first bump; going up over it is a_z < 0 (up) first.
    assert!(a_z[..at(first)].iter().all(|&a| a == 0.0));
    let k = (at(first)..s.len()).find(|&k| a_z[k].abs() > 0.1).unwrap();
    assert!(a_z[k] < 0.0, "{}", a_z[k]);
    // A small pitch excitation over the bumps (the car cruises: no a_x there).
    let w_pitch = &s.w(1)[at(first)..at(first + 5.0)];
    assert!(w_pitch.iter().any(|w| w.abs() > 0.01));
    assert!(s.a(0)[at(first)..at(first + 5.0)].iter().all(|&a| a == 0.0));
}

#[test]
fn deterministic() {
    assert_eq!(lap(), lap());
    assert_eq!(
        MotionScenario::builtin_lap(0.02).unwrap(),
        MotionScenario::builtin_lap(0.02).unwrap()
    );
}

#[test]
fn dt_out_of_range_is_an_error() {
    for dt in [0.0, -0.01, 0.1000001, 1.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(
                MotionScenario::builtin_lap(dt),
                Err(CueingError::InvalidScenario { .. })
            ),
            "dt={dt}"
        );
    }
}
