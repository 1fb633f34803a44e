//! Kinematics tests: Table I reach of the default geometry, IK/FK round trips, Jacobian against
//! finite differences, and typed errors on bad input.

use mca_hexapod::{
    ActuatorLimits, Axis, FkSettings, Geometry, HexapodError, JointSide, Pose, SymmetricLayout,
};
use proptest::prelude::*;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn layout(rb: f64, rp: f64, bb: f64, bp: f64) -> SymmetricLayout {
    SymmetricLayout {
        base_radius: rb,
        platform_radius: rp,
        base_pair_angle: bb,
        platform_pair_angle: bp,
    }
}

fn wide_actuators() -> ActuatorLimits {
    ActuatorLimits::new(0.1, 10.0, None).unwrap()
}

fn max_stroke_usage(g: &Geometry, pose: &Pose) -> f64 {
    let l = g.leg_lengths(pose).unwrap();
    g.stroke_usage(&l).into_iter().fold(0.0, f64::max)
}

#[test]
fn midsize_reaches_table_i_box_with_margin() {
    // Grid over the whole Table I box |x| ≤ 0.15 m, |θ| ≤ 0.1047 rad, corners included.
    let g = Geometry::midsize();
    let n = 12;
    let mut worst = 0.0f64;
    for i in 0..=n {
        for j in 0..=n {
            let x = -0.15 + 0.30 * i as f64 / n as f64;
            let th = -0.1047 + 0.2094 * j as f64 / n as f64;
            let pose = Pose::surge_pitch(x, th);
            assert!(g.is_reachable(&pose).unwrap(), "x={x}, θ={th} unreachable");
            worst = worst.max(max_stroke_usage(&g, &pose));
        }
    }
    // Every leg stays within 60 % of its stroke on either side of neutral.
    assert!(worst < 0.6, "worst stroke usage {worst}");
    // And the corners do use a good part of it (the check is not vacuous).
    assert!(worst > 0.3, "worst stroke usage {worst}");
    for (x, th) in [
        (0.15, 0.1047),
        (0.15, -0.1047),
        (-0.15, 0.1047),
        (-0.15, -0.1047),
    ] {
        g.inverse_kinematics(&Pose::surge_pitch(x, th)).unwrap();
    }
}

#[test]
fn midsize_parameters_are_as_documented() {
    let g = Geometry::midsize();
    assert_eq!(g, Geometry::default());
    assert_eq!(g.neutral_height(), 0.85);
    let a = g.actuators();
    assert_eq!(
        (a.min_length, a.max_length, a.max_speed),
        (0.85, 1.25, Some(1.0))
    );
    let l0 = g.neutral_leg_lengths()[0];
    // Neutral leg: sqrt(h0² + |b − a|²) for the documented radii/angles, computed independently.
    let (rb, rp) = (0.90, 0.60);
    let a0 = [rb * (-10.0 * DEG).cos(), rb * (-10.0 * DEG).sin()];
    let b0 = [rp * (-50.0 * DEG).cos(), rp * (-50.0 * DEG).sin()];
    let expect = ((a0[0] - b0[0]).powi(2) + (a0[1] - b0[1]).powi(2) + 0.85f64.powi(2)).sqrt();
    assert!((l0 - expect).abs() < 1e-12, "{l0} vs {expect}");
}

#[test]
fn pure_heave_changes_legs_by_pythagoras() {
    let g = Geometry::midsize();
    let l0 = g.neutral_leg_lengths()[0];
    let h0 = g.neutral_height();
    let horiz2 = l0 * l0 - h0 * h0;
    let l = g
        .leg_lengths(&Pose::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0))
        .unwrap();
    for li in l {
        assert!((li - (horiz2 + (h0 + 0.1f64).powi(2)).sqrt()).abs() < 1e-12);
    }
}

#[test]
fn nose_up_pitch_lengthens_front_legs() {
    // Legs 0 and 1 attach to the front base pair (azimuth 0°): nose-up raises the front of the
    // platform, so they extend.
    let g = Geometry::midsize();
    let l0 = g.neutral_leg_lengths();
    let l = g.leg_lengths(&Pose::surge_pitch(0.0, 0.05)).unwrap();
    assert!(l[0] > l0[0] && l[1] > l0[1]);
}

#[test]
fn out_of_reach_names_the_leg() {
    let g = Geometry::midsize();
    let pose = Pose::new(0.0, 0.0, 0.5, 0.0, 0.0, 0.0);
    match g.inverse_kinematics(&pose) {
        Err(HexapodError::LegOutOfRange {
            leg,
            length,
            min,
            max,
        }) => {
            assert_eq!(leg, 0);
            assert!(length > max);
            assert_eq!((min, max), (0.85, 1.25));
        }
        other => panic!("unexpected {other:?}"),
    }
    // A surge that only over-retracts some legs: the reported leg is the first one out of range.
    let pose = Pose::surge_pitch(0.6, 0.0);
    let l = g.leg_lengths(&pose).unwrap();
    let first = (0..6).find(|&i| !(0.85..=1.25).contains(&l[i])).unwrap();
    match g.inverse_kinematics(&pose) {
        Err(HexapodError::LegOutOfRange { leg, length, .. }) => {
            assert_eq!(leg, first);
            assert_eq!(length, l[first]);
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(!g.is_reachable(&pose).unwrap());
    let msg = g.inverse_kinematics(&pose).unwrap_err().to_string();
    assert!(msg.contains(&format!("leg {first}")), "{msg}");
}

#[test]
fn non_finite_pose_is_a_typed_error() {
    let g = Geometry::midsize();
    let bad = Pose::new(0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0);
    for r in [
        g.inverse_kinematics(&bad).map(|_| ()),
        g.jacobian(&bad).map(|_| ()),
        g.leg_speeds(&Pose::NEUTRAL, &bad).map(|_| ()),
    ] {
        match r {
            Err(HexapodError::NonFinitePose { axis: Axis::Y, .. }) => {}
            other => panic!("unexpected {other:?}"),
        }
    }
}

#[test]
fn coincident_joints_are_rejected() {
    // Base pair angle 0: joints 0 and 1 coincide.
    match Geometry::symmetric(&layout(0.9, 0.6, 0.0, 20.0 * DEG), 0.85, wide_actuators()) {
        Err(HexapodError::CoincidentJoints {
            side: JointSide::Base,
            first: 0,
            second: 1,
            ..
        }) => {}
        other => panic!("unexpected {other:?}"),
    }
    // Platform pair angle 120°: the two legs of a base pair meet at one platform point (a 6-3
    // layout, not 6-6).
    match Geometry::symmetric(
        &layout(0.9, 0.6, 20.0 * DEG, 120.0 * DEG),
        0.85,
        wide_actuators(),
    ) {
        Err(HexapodError::CoincidentJoints {
            side: JointSide::Platform,
            first: 0,
            second: 1,
            ..
        }) => {}
        other => panic!("unexpected {other:?}"),
    }
    // Explicit joints with a duplicate.
    let (base, mut plat) = layout(0.9, 0.6, 20.0 * DEG, 20.0 * DEG).joints().unwrap();
    plat[4] = plat[2];
    match Geometry::from_joints(base, plat, 0.85, wide_actuators()) {
        Err(HexapodError::CoincidentJoints {
            side: JointSide::Platform,
            first: 2,
            second: 4,
            ..
        }) => {}
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn degenerate_layouts_are_rejected() {
    // Vertical legs (platform joints directly above the base joints): x, y and yaw do not change
    // any leg length to first order, so the Jacobian is singular.
    let (base, _) = layout(0.9, 0.6, 20.0 * DEG, 20.0 * DEG).joints().unwrap();
    match Geometry::from_joints(base, base, 0.85, wide_actuators()) {
        Err(HexapodError::DegenerateLayout { pivot }) => assert!(pivot < 1e-9),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn invalid_parameters_are_named() {
    let act = wide_actuators();
    match Geometry::symmetric(&layout(f64::NAN, 0.6, 0.3, 0.3), 0.85, act) {
        Err(HexapodError::NonFiniteParameter { parameter, .. }) => {
            assert_eq!(parameter, "base_radius")
        }
        other => panic!("unexpected {other:?}"),
    }
    match Geometry::symmetric(&layout(0.9, -0.6, 0.3, 0.3), 0.85, act) {
        Err(HexapodError::InvalidGeometry { parameter, .. }) => {
            assert_eq!(parameter, "platform_radius")
        }
        other => panic!("unexpected {other:?}"),
    }
    match Geometry::symmetric(&layout(0.9, 0.6, 0.3, 3.0), 0.85, act) {
        Err(HexapodError::InvalidGeometry { parameter, .. }) => {
            assert_eq!(parameter, "platform_pair_angle")
        }
        other => panic!("unexpected {other:?}"),
    }
    match Geometry::symmetric(&layout(0.9, 0.6, 0.3, 0.3), -0.85, act) {
        Err(HexapodError::InvalidGeometry { parameter, .. }) => {
            assert_eq!(parameter, "neutral_height")
        }
        other => panic!("unexpected {other:?}"),
    }
    let (mut base, plat) = layout(0.9, 0.6, 0.3, 0.3).joints().unwrap();
    base[3][2] = f64::NAN;
    match Geometry::from_joints(base, plat, 0.85, act) {
        Err(HexapodError::NonFiniteParameter { parameter, .. }) => {
            assert_eq!(parameter, "base_joints[3].z")
        }
        other => panic!("unexpected {other:?}"),
    }
    // Actuator limits.
    assert!(matches!(
        ActuatorLimits::new(1.2, 1.0, None),
        Err(HexapodError::InvalidLimit {
            limit: "max_length",
            ..
        })
    ));
    assert!(matches!(
        ActuatorLimits::new(0.0, 1.0, None),
        Err(HexapodError::InvalidLimit {
            limit: "min_length",
            ..
        })
    ));
    assert!(matches!(
        ActuatorLimits::new(0.5, 1.0, Some(f64::NAN)),
        Err(HexapodError::InvalidLimit {
            limit: "max_speed",
            ..
        })
    ));
    // Neutral legs must lie strictly inside the stroke.
    let short = ActuatorLimits::new(0.5, 1.0, None).unwrap();
    match Geometry::symmetric(&layout(0.9, 0.6, 0.3, 0.3), 0.85, short) {
        Err(HexapodError::NeutralOutOfRange {
            leg: 0,
            length,
            max,
            ..
        }) => assert!(length > max),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn forward_kinematics_errors() {
    let g = Geometry::midsize();
    let mut l = *g.neutral_leg_lengths();
    l[2] = f64::NAN;
    assert!(matches!(
        g.forward_kinematics(&l, &Pose::NEUTRAL),
        Err(HexapodError::NonFiniteLegLength { leg: 2, .. })
    ));
    l[2] = 2.0;
    assert!(matches!(
        g.forward_kinematics(&l, &Pose::NEUTRAL),
        Err(HexapodError::LegOutOfRange { leg: 2, .. })
    ));
    // One Newton iteration from neutral cannot reach a far pose to 1e-12 m.
    let target = g
        .inverse_kinematics(&Pose::new(0.1, -0.05, 0.05, 0.05, 0.08, -0.1))
        .unwrap();
    let settings = FkSettings {
        max_iterations: 1,
        tolerance: 1e-12,
    };
    match g.forward_kinematics_with(&target, &Pose::NEUTRAL, &settings) {
        Err(HexapodError::ForwardKinematicsDidNotConverge {
            iterations: 1,
            residual,
            ..
        }) => assert!(residual > 1e-12 && residual.is_finite()),
        other => panic!("unexpected {other:?}"),
    }
    let bad = FkSettings {
        max_iterations: 10,
        tolerance: 0.0,
    };
    assert!(matches!(
        g.forward_kinematics_with(&target, &Pose::NEUTRAL, &bad),
        Err(HexapodError::InvalidSetting {
            setting: "tolerance",
            ..
        })
    ));
    // With the defaults it converges.
    let q = g.forward_kinematics(&target, &Pose::NEUTRAL).unwrap();
    assert!((q.yaw + 0.1).abs() < 1e-9);
}

#[test]
fn pose_jacobian_matches_finite_differences_column_by_column() {
    let g = Geometry::midsize();
    let q = Pose::new(0.05, -0.03, 0.02, 0.04, -0.06, 0.07);
    let jq = g.pose_jacobian(&q).unwrap();
    let h = 1e-6;
    for c in 0..6 {
        let mut qp = q.to_array();
        let mut qm = q.to_array();
        qp[c] += h;
        qm[c] -= h;
        let lp = g.leg_lengths(&Pose::from_array(qp)).unwrap();
        let lm = g.leg_lengths(&Pose::from_array(qm)).unwrap();
        for i in 0..6 {
            let fd = (lp[i] - lm[i]) / (2.0 * h);
            assert!(
                (jq[i][c] - fd).abs() < 1e-8,
                "J[{i}][{c}] = {} vs {fd}",
                jq[i][c]
            );
        }
    }
}

fn reachable_pose() -> impl Strategy<Value = Pose> {
    (
        -0.15..0.15f64,
        -0.12..0.12f64,
        -0.1..0.1f64,
        -0.12..0.12f64,
        -0.1047..0.1047f64,
        -0.15..0.15f64,
    )
        .prop_map(|(x, y, z, r, p, w)| Pose::new(x, y, z, r, p, w))
}

fn rate() -> impl Strategy<Value = Pose> {
    prop::array::uniform6(-2.0..2.0f64).prop_map(Pose::from_array)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn ik_then_fk_returns_the_pose(q in reachable_pose()) {
        let g = Geometry::midsize();
        let legs = g.leg_lengths(&q).unwrap();
        prop_assume!(g.is_reachable(&q).unwrap());
        let back = g.forward_kinematics(&legs, &Pose::NEUTRAL).unwrap();
        for (a, b) in q.to_array().iter().zip(back.to_array()) {
            prop_assert!((a - b).abs() < 1e-9, "{q:?} vs {back:?}");
        }
    }

    #[test]
    fn neutral_pose_gives_six_equal_legs(
        rb in 0.3..2.0f64,
        ratio in 0.3..1.2f64,
        bb in 5.0..100.0f64,
        bp in 5.0..100.0f64,
        h in 0.3..2.0f64,
    ) {
        let lay = layout(rb, rb * ratio, bb * DEG, bp * DEG);
        let g = Geometry::symmetric(&lay, h, ActuatorLimits::new(0.01, 100.0, None).unwrap());
        // Some random layouts are legitimately degenerate; every valid one has equal legs.
        prop_assume!(g.is_ok());
        let g = g.unwrap();
        let l = g.inverse_kinematics(&Pose::NEUTRAL).unwrap();
        for li in l {
            prop_assert!((li - l[0]).abs() < 1e-12 * l[0], "{l:?}");
        }
        prop_assert!(l[0] >= h);
    }

    #[test]
    fn jacobian_leg_speeds_equal_finite_differences(q in reachable_pose(), qd in rate()) {
        let g = Geometry::midsize();
        let s = g.leg_speeds(&q, &qd).unwrap();
        let h = 1e-6;
        let shift = |t: f64| {
            let (a, b) = (q.to_array(), qd.to_array());
            let mut c = [0.0; 6];
            for k in 0..6 {
                c[k] = a[k] + t * b[k];
            }
            Pose::from_array(c)
        };
        let lp = g.leg_lengths(&shift(h)).unwrap();
        let lm = g.leg_lengths(&shift(-h)).unwrap();
        for i in 0..6 {
            let fd = (lp[i] - lm[i]) / (2.0 * h);
            prop_assert!((s[i] - fd).abs() < 1e-7, "leg {i}: {} vs {fd}", s[i]);
        }
    }
}
