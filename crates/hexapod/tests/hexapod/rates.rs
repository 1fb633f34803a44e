//! Certified rate boxes and the finite-difference leg monitor, against independent computations:
//! the Jacobian leg speeds of `Geometry::leg_speeds` and second differences of the inverse
//! kinematics along sampled motions.

use mca_hexapod::{
    Geometry, InscribedBoxSettings, LegQuantity, LegRateMonitor, Pose, PoseRate, RateBox, RateCheck,
};
use proptest::prelude::*;

const TABLE_I: [f64; 6] = [0.15, 0.0, 0.0, 0.0, 0.1047, 0.0];

fn settings() -> InscribedBoxSettings {
    InscribedBoxSettings::default()
}

fn longitudinal(v: f64, w: f64, a: f64, alpha: f64) -> RateBox {
    RateBox {
        velocity: [v, 0.0, 0.0, 0.0, w, 0.0],
        acceleration: [a, 0.0, 0.0, 0.0, alpha, 0.0],
    }
}

/// `|L̈|` of `leg` along `q(t) = q + q̇ t + q̈ t²/2` at `t = 0`, by a central second difference of
/// the inverse kinematics.
fn leg_acceleration(g: &Geometry, q: [f64; 6], qd: [f64; 6], qdd: [f64; 6]) -> [f64; 6] {
    let h = 1e-3;
    let at = |t: f64| {
        let p: [f64; 6] = std::array::from_fn(|k| q[k] + qd[k] * t + 0.5 * qdd[k] * t * t);
        g.leg_lengths(&Pose::from_array(p)).unwrap()
    };
    let (a, b, c) = (at(h), at(0.0), at(-h));
    std::array::from_fn(|i| (a[i] - 2.0 * b[i] + c[i]) / (h * h))
}

fn rate(qd: [f64; 6]) -> PoseRate {
    PoseRate {
        x: qd[0],
        y: qd[1],
        z: qd[2],
        roll: qd[3],
        pitch: qd[4],
        yaw: qd[5],
    }
}

#[test]
fn the_midsize_limits_are_the_documented_ones() {
    let a = *Geometry::midsize().actuators();
    assert_eq!(a.max_speed, Some(1.0));
    assert_eq!(
        a.max_acceleration,
        Some(mca_hexapod::MIDSIZE_MAX_ACCELERATION)
    );
    assert!(a.with_max_acceleration(Some(-1.0)).is_err());
    assert!(a.with_max_acceleration(Some(f64::NAN)).is_err());
}

/// Table I's own rates are far beyond the legs: the counterexample is real (the Jacobian leg
/// speed at its pose with the rates of the box's corner exceeds the limit).
#[test]
fn table_i_rates_are_refuted_by_a_real_counterexample() {
    let g = Geometry::midsize();
    let b = longitudinal(15.0, 2.35, 35.0, 43.63);
    match g.check_rates(&TABLE_I, &b, &settings()).unwrap() {
        RateCheck::Violated { violation, .. } => {
            assert_eq!(violation.quantity, LegQuantity::Speed);
            let j = g.pose_jacobian(&violation.pose).unwrap();
            let qd: [f64; 6] =
                std::array::from_fn(|k| j[violation.leg][k].signum() * b.velocity[k]);
            let s = g.leg_speeds(&violation.pose, &rate(qd)).unwrap()[violation.leg];
            assert!(
                (s.abs() - violation.value).abs() < 1e-9,
                "{s} {violation:?}"
            );
            assert!(s.abs() > 1.0);
        }
        other => panic!("{other:?}"),
    }
}

/// The largest certified surge speed alone is tight: a few per cent above it a real
/// counterexample exists (the bound is not vacuous), and it is certified below.
#[test]
fn the_certificate_is_tight_on_one_axis() {
    let g = Geometry::midsize();
    let ok = |v: f64| {
        g.check_rates(&TABLE_I, &longitudinal(v, 0.0, 0.0, 0.0), &settings())
            .unwrap()
    };
    let (mut lo, mut hi) = (0.0, 10.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if ok(mid).is_certified() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert!(lo > 1.0 && lo < 3.0, "{lo}");
    assert!(
        matches!(ok(1.05 * lo), RateCheck::Violated { .. }),
        "{:?}",
        ok(1.05 * lo)
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    /// Inside a certified box every sampled pose, rate and acceleration keeps every leg's exact
    /// speed (Jacobian) and acceleration (second difference of the IK) within the limits.
    #[test]
    fn certified_boxes_hold_at_random_points(
        scale in 0.2f64..1.2,
        u in prop::array::uniform6(-1.0f64..1.0),
        ud in prop::array::uniform6(-1.0f64..1.0),
        udd in prop::array::uniform6(-1.0f64..1.0),
        corner in any::<bool>(),
    ) {
        let g = Geometry::midsize();
        let half = [0.1, 0.04, 0.04, 0.03, 0.08, 0.03];
        let b = RateBox {
            velocity: [0.3 * scale, 0.2 * scale, 0.2 * scale, 0.3 * scale, 0.4 * scale, 0.2 * scale],
            acceleration: [5.0 * scale, 4.0 * scale, 4.0 * scale, 6.0 * scale, 6.0 * scale, 3.0 * scale],
        };
        let check = g.check_rates(&half, &b, &settings()).unwrap();
        prop_assume!(check.is_certified());
        let snap = |x: f64| if corner { x.signum() } else { x };
        let q: [f64; 6] = std::array::from_fn(|k| u[k] * half[k]);
        let qd: [f64; 6] = std::array::from_fn(|k| snap(ud[k]) * b.velocity[k]);
        let qdd: [f64; 6] = std::array::from_fn(|k| snap(udd[k]) * b.acceleration[k]);
        let speeds = g.leg_speeds(&Pose::from_array(q), &rate(qd)).unwrap();
        let acc = leg_acceleration(&g, q, qd, qdd);
        for i in 0..6 {
            prop_assert!(speeds[i].abs() <= 1.0, "leg {i} speed {}", speeds[i]);
            prop_assert!(acc[i].abs() <= 20.0 + 1e-5, "leg {i} acceleration {}", acc[i]);
        }
    }
}

/// The monitor's finite differences are exact for lengths that move at a constant speed and
/// with a constant acceleration, and count the samples above the limits.
#[test]
fn monitor_differences_are_exact_and_counted() {
    let g = Geometry::midsize();
    let dt = 0.01;
    let l0 = *g.neutral_leg_lengths();
    let mut m = LegRateMonitor::new(&g, dt).unwrap().at_rest(l0);
    // Constant acceleration 2 m/s² on every leg from rest: L = L0 + a t²/2 at t = (k+1) dt.
    let a = 2.0;
    for k in 0..50 {
        let t = (k + 1) as f64 * dt;
        let l: [f64; 6] = std::array::from_fn(|i| l0[i] + 0.5 * a * t * t);
        let r = m.push(&l);
        let t0 = k as f64 * dt;
        let v = (0.5 * a * (t * t - t0 * t0)) / dt;
        for i in 0..6 {
            assert!((r.speed[i] - v).abs() < 1e-9, "{k} {} {v}", r.speed[i]);
            let expect = if k == 0 { v / dt } else { a };
            assert!(
                (r.acceleration[i] - expect).abs() < 1e-6,
                "{k} {}",
                r.acceleration[i]
            );
        }
    }
    // The first step from rest jumps to 0.01 m/s: 1 m/s² — no violation so far.
    assert_eq!((m.speed_violations, m.acceleration_violations), (0, 0));
    // A jump of 2 cm in one step: 2 m/s and 100+ m/s².
    let mut l = l0;
    l[3] += 0.02 + 0.5 * a * 0.51 * 0.51;
    let r = m.push(&l);
    assert!(r.speed_violation && r.acceleration_violation);
    assert_eq!((m.speed_violations, m.acceleration_violations), (1, 1));
    assert!(m.peak_speed > 1.0 && m.peak_acceleration > 20.0);
    assert!(LegRateMonitor::new(&g, 0.0).is_err());
    assert!(LegRateMonitor::new(&g, f64::NAN).is_err());
}

/// Bad boxes are typed errors, not panics.
#[test]
fn bad_boxes_are_errors() {
    let g = Geometry::midsize();
    let mut b = longitudinal(0.1, 0.1, 1.0, 1.0);
    b.velocity[2] = f64::NAN;
    assert!(g.check_rates(&TABLE_I, &b, &settings()).is_err());
    let b = longitudinal(0.1, 0.1, -1.0, 1.0);
    assert!(g.check_rates(&TABLE_I, &b, &settings()).is_err());
    let mut h = TABLE_I;
    h[0] = f64::INFINITY;
    assert!(
        g.check_rates(&h, &longitudinal(0.1, 0.1, 1.0, 1.0), &settings())
            .is_err()
    );
}
