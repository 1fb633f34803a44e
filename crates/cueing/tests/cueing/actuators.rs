//! The actuators' limits are platform limits: configurations beyond the legs are refused with
//! the field and its largest admissible value, the presets are certified, and whatever comes in
//! inside the plausibility guard, no accepted configuration drives a leg beyond its speed or
//! acceleration limit (checked by inverse kinematics and finite differences at every step,
//! independently of the certificate).

use mca_cueing::sixdof::{self, SixDofConfig};
use mca_cueing::{
    Channel, ChannelDrive, CueingConfig, CueingError, Recording, WashoutConfig,
    config::ACTUATOR_RATES,
};
use mca_hexapod::{Geometry, LegRateMonitor, Pose};
use proptest::prelude::*;

fn refusal(cfg: &CueingConfig) -> (String, String) {
    match cfg.validate() {
        Err(CueingError::InvalidConfig { field, reason, .. }) => (field, reason),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// The largest admissible value named in a refusal for `field`.
fn named_value(reason: &str, field: &str) -> f64 {
    let key = format!("{field} = ");
    let at = reason
        .find(&key)
        .unwrap_or_else(|| panic!("{field} not in {reason}"))
        + key.len();
    let rest = &reason[at..];
    let end = rest.find([',', ')', ' ']).unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|e| panic!("{e}: {rest}"))
}

#[test]
fn absurd_limits_are_refused_naming_the_field_and_its_largest_value() {
    for field in [
        "velocity_max",
        "rotation_rate_max",
        "acceleration_max",
        "rotation_acceleration_max",
    ] {
        let mut c = CueingConfig::default();
        let set = |c: &mut CueingConfig, v: f64| match field {
            "velocity_max" => c.limits.velocity_max = v,
            "rotation_rate_max" => c.limits.rotation_rate_max = v,
            "acceleration_max" => c.limits.acceleration_max = v,
            _ => c.limits.rotation_acceleration_max = v,
        };
        set(&mut c, 1e300);
        let (f, reason) = refusal(&c);
        let name = format!("limits.{field}");
        assert_eq!(f, name, "{reason}");
        assert!(!reason.contains("000000000"), "a compact number: {reason}");
        let best = named_value(&reason, &name);
        // The named value is admissible, a little more is not.
        set(&mut c, best);
        c.validate()
            .unwrap_or_else(|e| panic!("{field} = {best}: {e}"));
        set(&mut c, best * 1.01);
        assert!(c.validate().is_err(), "{field} = {}", best * 1.01);
    }
}

#[test]
fn a_position_beyond_the_stroke_is_refused_with_its_largest_value() {
    let mut c = CueingConfig::default();
    c.limits.translation_max = 0.5;
    let (f, reason) = refusal(&c);
    assert_eq!(f, "limits.translation_max", "{reason}");
    let best = named_value(&reason, "limits.translation_max");
    assert!(best > 0.15 && best < 0.5, "{best}");
    c.limits.translation_max = best;
    c.validate().unwrap();
}

/// The presets: the longitudinal rates and the 6-DoF rates re-derived.
#[test]
fn presets_are_certified_and_rederived() {
    CueingConfig::default().validate().unwrap();
    CueingConfig::paper().validate().unwrap();
    let l = CueingConfig::default().limits;
    assert_eq!(
        [
            l.velocity_max,
            l.rotation_rate_max,
            l.acceleration_max,
            l.rotation_acceleration_max
        ],
        ACTUATOR_RATES
    );
    SixDofConfig::default().validate().unwrap();
    // (The 6-DoF rates are re-derived by platforms::the_midsize_constants_are_what_the_derivation_gives.)
    // Twice the 6-DoF acceleration is not certified.
    let mut six = SixDofConfig::default();
    six[Channel::Lateral].limits.acceleration_max *= 2.0;
    let e = six.validate().unwrap_err().to_string();
    assert!(e.contains("lateral.limits.acceleration_max"), "{e}");
}

/// Square waves inside the plausibility guard on every axis (the input).
fn square_waves(n: usize) -> Recording {
    let sq = |k: usize, p: f64| {
        let t = k as f64 * 0.01;
        if t % p < p / 2.0 { 1.0 } else { -1.0 }
    };
    let col = |amp: f64, p: f64| (0..n).map(|k| amp * sq(k, p)).collect::<Vec<f64>>();
    Recording::from_columns(
        "square",
        0.01,
        0.0,
        [col(99.0, 2.0), col(99.0, 1.3), col(99.0, 0.7)],
        [col(9.9, 0.9), col(9.9, 1.1), col(9.9, 1.7)],
        [Some(col(1.5, 3.1)), Some(col(1.5, 2.3)), None],
    )
    .unwrap()
}

/// Leg speed and acceleration of a run's pose rows by finite differences (independent of the
/// platform's own monitor): the peaks.
fn leg_peaks(legs: &[[f64; 6]], dt: f64) -> (f64, f64) {
    let g = Geometry::midsize();
    let mut m = LegRateMonitor::new(&g, dt)
        .unwrap()
        .at_rest(g.leg_lengths(&Pose::NEUTRAL).unwrap());
    for l in legs {
        m.push(l);
    }
    (m.peak_speed, m.peak_acceleration)
}

#[test]
fn square_waves_keep_every_leg_inside_its_speed_and_acceleration() {
    let drive = square_waves(3000);
    for (np, nc) in [(120, 6), (1, 1)] {
        let cfg = SixDofConfig::default()
            .with_horizons(np, nc)
            .validate()
            .unwrap();
        for run in [
            sixdof::simulate(&cfg, &drive).unwrap(),
            sixdof::run(
                &mut sixdof::washout(&cfg, &WashoutConfig::default()).unwrap(),
                &drive,
                &cfg,
            )
            .unwrap(),
        ] {
            assert_eq!(
                (
                    run.leg_violations,
                    run.leg_speed_violations,
                    run.leg_acceleration_violations
                ),
                (0, 0, 0),
                "{} {np}x{nc}",
                run.algorithm
            );
            let (s, a) = leg_peaks(&run.legs, 0.01);
            assert!(
                s <= 1.0 && a <= 20.0,
                "{} {np}x{nc}: {s} m/s {a} m/s²",
                run.algorithm
            );
            // The input is not too weak to matter: the legs do move fast.
            assert!(s > 0.05, "{s}");
        }
    }
    // The longitudinal path: the same through the longitudinal runner's hexapod check.
    let long = drive.channel(Channel::Longitudinal).unwrap();
    for (np, nc) in [(120, 6), (1, 1)] {
        let cfg = CueingConfig {
            np,
            nc,
            ..CueingConfig::default()
        }
        .validate()
        .unwrap();
        let sim = mca_cueing::simulate(&cfg, &long).unwrap();
        let h = sim.metrics.hexapod.unwrap();
        assert_eq!(h.violations, 0, "{h:?}");
        assert!(
            h.max_leg_speed <= 1.0 && h.max_leg_acceleration <= 20.0,
            "{h:?}"
        );
    }
}

/// Random accepted limits: inside the certified presets, any sub-box is certified too.
fn accepted_config() -> impl Strategy<Value = CueingConfig> {
    (
        1usize..=40,
        1usize..=4,
        0.02f64..=0.15,
        0.01f64..=0.1047,
        0.05f64..=1.0,
        0.05f64..=1.0,
        0.5f64..=15.0,
        0.5f64..=15.0,
    )
        .prop_filter_map(
            "nc ≤ np",
            |(np, nc, x_max, theta_max, v_max, w_max, a_max, alpha_max)| {
                let mut c = CueingConfig {
                    np,
                    nc: nc.min(np),
                    ..CueingConfig::default()
                };
                let l = &mut c.limits;
                (
                    l.translation_max,
                    l.rotation_max,
                    l.velocity_max,
                    l.rotation_rate_max,
                    l.acceleration_max,
                    l.rotation_acceleration_max,
                ) = (x_max, theta_max, v_max, w_max, a_max, alpha_max);
                l.tilt_rate_max = l.tilt_rate_max.map(|r| r.min(w_max));
                c.validate().ok().map(|_| c)
            },
        )
}

/// Piecewise-constant random segments inside the plausibility guard.
fn random_drive() -> impl Strategy<Value = ChannelDrive> {
    prop::collection::vec(
        (-99.0f64..99.0, -9.9f64..9.9, -1.5f64..1.5, 1usize..60),
        5..20,
    )
    .prop_map(|segs| {
        let (mut a, mut w, mut th) = (Vec::new(), Vec::new(), Vec::new());
        for (ax, wp, t, len) in segs {
            for _ in 0..len {
                a.push(ax);
                w.push(wp);
                th.push(t);
            }
        }
        ChannelDrive::from_samples("random", 0.01, 0.0, a, w, Some(th)).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// Any accepted configuration on any input inside the plausibility guard: no leg beyond its
    /// speed or acceleration limit (the runner's IK check), MPC and washout.
    #[test]
    fn no_accepted_configuration_overdrives_a_leg(
        cfg in prop_oneof![1 => Just(CueingConfig::default()), 3 => accepted_config()],
        drive in random_drive(),
    ) {
        let v = cfg.validate().unwrap();
        let sim = mca_cueing::simulate(&v, &drive).unwrap();
        let h = sim.metrics.hexapod.unwrap();
        prop_assert_eq!(h.violations, 0, "{:?}", h);
        let mut wo = mca_cueing::Washout::new(&WashoutConfig::default().validate().unwrap(), v.dt())
            .unwrap()
            .with_limits(v.limits());
        let (_, m) = mca_cueing::run_closed_loop(&mut wo, &drive, &v).unwrap();
        let h = m.hexapod.unwrap();
        prop_assert_eq!(h.violations, 0, "{:?}", h);
    }
}

/// Random segments on all nine columns inside the plausibility guard.
fn random_drive6() -> impl Strategy<Value = Recording> {
    prop::collection::vec(
        (
            prop::array::uniform3(-99.0f64..99.0),
            prop::array::uniform3(-9.9f64..9.9),
            prop::array::uniform2(-1.5f64..1.5),
            1usize..60,
        ),
        4..12,
    )
    .prop_map(|segs| {
        let mut a: [Vec<f64>; 3] = Default::default();
        let mut w: [Vec<f64>; 3] = Default::default();
        let (mut phi, mut theta) = (Vec::new(), Vec::new());
        for (sa, sw, att, len) in segs {
            for _ in 0..len {
                for i in 0..3 {
                    a[i].push(sa[i]);
                    w[i].push(sw[i]);
                }
                phi.push(att[0]);
                theta.push(att[1]);
            }
        }
        Recording::from_columns("random6", 0.01, 0.0, a, w, [Some(phi), Some(theta), None]).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, failure_persistence: None, ..ProptestConfig::default() })]

    /// The shipped 6-DoF default (and its 1×1 horizons) on random 6-DoF input: no leg beyond its
    /// stroke, speed or acceleration, by the platform's check and by an independent one.
    #[test]
    fn the_six_dof_default_never_overdrives_a_leg(drive in random_drive6(), short in any::<bool>()) {
        let cfg = if short {
            SixDofConfig::default().with_horizons(1, 1)
        } else {
            SixDofConfig::default()
        }
        .validate()
        .unwrap();
        let run = sixdof::simulate(&cfg, &drive).unwrap();
        prop_assert_eq!(run.leg_violations, 0);
        let (s, a) = leg_peaks(&run.legs, 0.01);
        prop_assert!(s <= 1.0 && a <= 20.0, "{} m/s {} m/s²", s, a);
    }
}
