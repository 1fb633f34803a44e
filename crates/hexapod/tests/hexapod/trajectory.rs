//! Trajectory-check tests: first violation, usage ratios, streaming = batch, bad input.

use mca_hexapod::{
    ActuatorLimits, Axis, CartesianLimits, Geometry, HexapodError, Limit, Platform, Pose,
    PoseSample, Quantity, SymmetricLayout,
};

fn sine_trajectory(n: usize, dt: f64, ax: f64, ath: f64, w: f64) -> Vec<PoseSample> {
    (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            let (s, c) = (w * t).sin_cos();
            PoseSample::longitudinal(
                ax * s,
                ax * w * c,
                -ax * w * w * s,
                ath * s,
                ath * w * c,
                -ath * w * w * s,
            )
        })
        .collect()
}

#[test]
fn within_limits_reports_usage_of_each_limit() {
    let p = Platform::default();
    let dt = 0.01;
    // x = 0.075 sin(2t), θ = 0.05 sin(2t) over 5 s (more than a period: peaks are reached to
    // within the sampling).
    let samples = sine_trajectory(501, dt, 0.075, 0.05, 2.0);
    let r = p.check_trajectory(&samples, dt).unwrap();
    assert!(r.is_within_limits(), "{:?}", r.first_violation);
    assert_eq!(r.samples, 501);
    assert_eq!(r.violating_samples, 0);
    let ux = r
        .usage(Limit::Cartesian {
            axis: Axis::X,
            quantity: Quantity::Position,
        })
        .unwrap();
    assert!((ux.peak - 0.075).abs() < 1e-4, "{ux:?}");
    assert!((ux.ratio - 0.5).abs() < 1e-3);
    let uv = r
        .usage(Limit::Cartesian {
            axis: Axis::X,
            quantity: Quantity::Velocity,
        })
        .unwrap();
    assert!((uv.peak - 0.15).abs() < 1e-9); // at t = 0: cos 0 = 1
    assert!((uv.ratio - 0.15 / 15.0).abs() < 1e-9);
    let ua = r
        .usage(Limit::Cartesian {
            axis: Axis::Pitch,
            quantity: Quantity::Acceleration,
        })
        .unwrap();
    assert!((ua.ratio - 0.2 / 43.63).abs() < 1e-4);
    // Unlimited axes have ratio 0; the y axis never moves.
    let uy = r
        .usage(Limit::Cartesian {
            axis: Axis::Y,
            quantity: Quantity::Position,
        })
        .unwrap();
    assert_eq!((uy.peak, uy.ratio), (0.0, 0.0));
    // Leg usages agree with a direct computation over the samples.
    let g = p.geometry();
    for leg in 0..6 {
        let (mut lmax, mut lmin, mut smax) = (f64::MIN, f64::MAX, 0.0f64);
        for s in &samples {
            let l = g.leg_lengths(&s.pose).unwrap()[leg];
            lmax = lmax.max(l);
            lmin = lmin.min(l);
            smax = smax.max(g.leg_speeds(&s.pose, &s.velocity).unwrap()[leg].abs());
        }
        let u = r.usage(Limit::LegMaxLength { leg }).unwrap();
        assert_eq!(u.peak, lmax);
        assert!((u.ratio - g.stroke_usage(&[lmax; 6])[leg]).abs() < 1e-15);
        assert!(u.ratio > 0.0 && u.ratio < 1.0);
        let u = r.usage(Limit::LegMinLength { leg }).unwrap();
        assert_eq!(u.peak, lmin);
        assert!(u.ratio > 0.0 && u.ratio < 1.0);
        let u = r.usage(Limit::LegSpeed { leg }).unwrap();
        assert_eq!(u.peak, smax);
        assert_eq!(u.ratio, smax / 1.0);
    }
    assert_eq!(r.usages().count(), 36);
    assert!(r.usage(Limit::LegSpeed { leg: 6 }).is_none());
    assert!(r.max_usage().ratio >= ux.ratio);
}

#[test]
fn first_violation_is_the_earliest_sample() {
    let p = Platform::default();
    let dt = 0.01;
    // x ramps up past 0.15 m at sample 16 (x = 0.01 k).
    let samples: Vec<_> = (0..30)
        .map(|k| PoseSample::longitudinal(0.01 * k as f64, 1.0, 0.0, 0.0, 0.0, 0.0))
        .collect();
    let r = p.check_trajectory(&samples, dt).unwrap();
    let v = r.first_violation.unwrap();
    assert_eq!(v.sample, 16);
    assert!((v.time - 0.16).abs() < 1e-12);
    assert_eq!(
        v.limit,
        Limit::Cartesian {
            axis: Axis::X,
            quantity: Quantity::Position
        }
    );
    assert!((v.value - 0.16).abs() < 1e-12);
    assert_eq!(v.bound, 0.15);
    assert!((v.excess - 0.01).abs() < 1e-12);
    assert_eq!(r.violating_samples, 14);
    assert!(v.to_string().contains("x position"));
    // Negative side: signed bound.
    let s = [PoseSample::longitudinal(0.0, 0.0, 0.0, -0.2, 0.0, 0.0)];
    let v = p.check_trajectory(&s, dt).unwrap().first_violation.unwrap();
    assert_eq!(v.bound, -0.1047);
    assert!((v.excess - (0.2 - 0.1047)).abs() < 1e-12);
}

#[test]
fn actuator_violations_are_found_without_cartesian_limits() {
    let p = Platform::new(Geometry::midsize(), CartesianLimits::unlimited()).unwrap();
    // Heave up 0.5 m: every leg too long; leg 0 is reported first.
    let s = [PoseSample::new(
        Pose::new(0.0, 0.0, 0.5, 0.0, 0.0, 0.0),
        Pose::NEUTRAL,
        Pose::NEUTRAL,
    )];
    let v = p
        .check_trajectory(&s, 0.01)
        .unwrap()
        .first_violation
        .unwrap();
    assert_eq!(v.limit, Limit::LegMaxLength { leg: 0 });
    assert_eq!(v.bound, 1.25);
    assert!((v.excess - (v.value - 1.25)).abs() < 1e-15 && v.excess > 0.0);
    // Heave down 0.3 m: too short.
    let s = [PoseSample::new(
        Pose::new(0.0, 0.0, -0.3, 0.0, 0.0, 0.0),
        Pose::NEUTRAL,
        Pose::NEUTRAL,
    )];
    let v = p
        .check_trajectory(&s, 0.01)
        .unwrap()
        .first_violation
        .unwrap();
    assert_eq!(v.limit, Limit::LegMinLength { leg: 0 });
    assert!(v.value < 0.85);
    // Pitch rate at the Table I bound (2.35 rad/s) needs more than the 1 m/s leg speed of the
    // mid-size geometry: legs 3 and 4 (rear pair) are the fastest.
    let s = [PoseSample::longitudinal(0.0, 0.0, 0.0, 0.0, 2.35, 0.0)];
    let r = p.check_trajectory(&s, 0.01).unwrap();
    let v = r.first_violation.unwrap();
    assert!(matches!(v.limit, Limit::LegSpeed { leg: 0 | 1 | 3 | 4 }));
    let speeds = p
        .geometry()
        .leg_speeds(&Pose::NEUTRAL, &Pose::surge_pitch(0.0, 2.35))
        .unwrap();
    let first = (0..6).find(|&i| speeds[i].abs() > 1.0).unwrap();
    assert_eq!(v.limit, Limit::LegSpeed { leg: first });
    assert_eq!(v.value, speeds[first]);
    assert!(r.max_usage().ratio > 1.0);
}

#[test]
fn no_speed_limit_means_no_speed_violation() {
    let layout = SymmetricLayout {
        base_radius: 0.9,
        platform_radius: 0.6,
        base_pair_angle: 0.35,
        platform_pair_angle: 0.35,
    };
    let g = Geometry::symmetric(
        &layout,
        0.85,
        ActuatorLimits::new(0.85, 1.25, None).unwrap(),
    )
    .unwrap();
    let p = Platform::new(g, CartesianLimits::unlimited()).unwrap();
    let s = [PoseSample::longitudinal(0.0, 100.0, 0.0, 0.0, 100.0, 0.0)];
    let r = p.check_trajectory(&s, 0.01).unwrap();
    assert!(r.is_within_limits());
    assert!(r.leg_speed.iter().all(|u| u.ratio == 0.0 && u.peak > 0.0));
}

#[test]
fn streaming_checker_equals_batch() {
    let p = Platform::default();
    let samples = sine_trajectory(300, 0.01, 0.2, 0.08, 3.0);
    let batch = p.check_trajectory(&samples, 0.01).unwrap();
    let mut c = p.checker(0.01).unwrap();
    let mut firsts = Vec::new();
    for s in &samples {
        if let Some(v) = c.push(s).unwrap() {
            firsts.push(v);
        }
    }
    assert_eq!(c.report(), batch);
    assert_eq!(firsts.len(), batch.violating_samples);
    assert_eq!(firsts.first().copied(), batch.first_violation);
    assert!(!batch.is_within_limits());
}

#[test]
fn bad_input_is_a_typed_error() {
    let p = Platform::default();
    let mut samples = sine_trajectory(10, 0.01, 0.1, 0.05, 1.0);
    samples[7].acceleration.pitch = f64::NAN;
    match p.check_trajectory(&samples, 0.01) {
        Err(HexapodError::NonFiniteSample {
            sample: 7,
            quantity: "acceleration",
            axis: Axis::Pitch,
            ..
        }) => {}
        other => panic!("unexpected {other:?}"),
    }
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            p.check_trajectory(&[], dt),
            Err(HexapodError::InvalidSetting { setting: "dt", .. })
        ));
    }
    let mut l = CartesianLimits::table_i();
    l.x.position = -1.0;
    assert!(matches!(
        Platform::new(Geometry::midsize(), l),
        Err(HexapodError::InvalidLimit {
            limit: "x.position",
            ..
        })
    ));
    // An empty trajectory is fine.
    let r = p.check_trajectory(&[], 0.01).unwrap();
    assert_eq!(r.samples, 0);
    assert!(r.is_within_limits());
}
