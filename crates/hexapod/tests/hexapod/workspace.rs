//! Inscribed workspace box: the derived box of the default geometry holds on dense samples and
//! corners, a slightly larger box fails, the Lipschitz bound holds against brute force, Table I
//! fits, and bad input is a typed error.

use mca_hexapod::{
    ActuatorLimits, Axis, BoxCheck, CartesianLimits, Geometry, HexapodError, InscribedBox,
    InscribedBoxSettings, Pose, SymmetricLayout,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Table I's position proportions on every channel: 0.15 m per translation, 0.1047 rad per
/// rotation.
const TABLE_I_SHAPE: [f64; 6] = [0.15, 0.15, 0.15, 0.1047, 0.1047, 0.1047];
/// Table I's longitudinal box: surge and pitch only.
const TABLE_I_LONGITUDINAL: [f64; 6] = [0.15, 0.0, 0.0, 0.0, 0.1047, 0.0];

fn settings(margin: f64) -> InscribedBoxSettings {
    InscribedBoxSettings {
        stroke_margin: margin,
        ..InscribedBoxSettings::default()
    }
}

/// A pose uniformly in the box, with each coordinate snapped to a face (±h) with probability 1/4,
/// so faces and edges are sampled as well as the interior.
fn sample_in(rng: &mut Xoshiro256PlusPlus, h: &[f64; 6]) -> Pose {
    let mut q = [0.0; 6];
    for k in 0..6 {
        q[k] = match rng.random_range(0..8) {
            0 => h[k],
            1 => -h[k],
            _ => rng.random_range(-1.0..=1.0) * h[k],
        };
    }
    Pose::from_array(q)
}

fn corners(h: &[f64; 6]) -> impl Iterator<Item = Pose> + '_ {
    (0u32..64).map(move |mask| {
        let mut q = [0.0; 6];
        for k in 0..6 {
            q[k] = if mask & (1 << k) != 0 { h[k] } else { -h[k] };
        }
        Pose::from_array(q)
    })
}

/// The smallest distance (m) of any leg to the shrunk stroke ends (negative: outside).
fn slack(g: &Geometry, pose: &Pose, margin: f64) -> f64 {
    let (lo, hi) = (
        g.actuators().min_length + margin,
        g.actuators().max_length - margin,
    );
    g.leg_lengths(pose)
        .unwrap()
        .iter()
        .map(|&l| (l - lo).min(hi - l))
        .fold(f64::INFINITY, f64::min)
}

fn midsize_box(margin: f64) -> InscribedBox {
    Geometry::midsize()
        .inscribed_box(&TABLE_I_SHAPE, &settings(margin))
        .unwrap()
}

#[test]
fn midsize_box_holds_on_corners_and_dense_random_sample() {
    let g = Geometry::midsize();
    for margin in [0.0, 0.01] {
        let b = midsize_box(margin);
        assert!(b.scale > 0.3 && b.scale < 1.0, "scale {}", b.scale);
        for pose in corners(&b.half_widths) {
            assert!(b.contains(&pose));
            assert!(slack(&g, &pose, margin) >= 0.0, "corner {pose:?}");
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(13);
        let mut tightest = f64::INFINITY;
        for _ in 0..100_000 {
            let pose = sample_in(&mut rng, &b.half_widths);
            let s = slack(&g, &pose, margin);
            assert!(
                s >= 0.0,
                "margin {margin}: {pose:?} leaves the stroke by {s}"
            );
            tightest = tightest.min(s);
        }
        // The box is not trivially small: some sampled pose comes within 2 mm of a stop.
        assert!(tightest < 2e-3, "tightest slack {tightest}");
    }
}

#[test]
fn slightly_larger_box_has_a_violation() {
    let g = Geometry::midsize();
    let b = midsize_box(0.0);
    // The search bracket is tight and its upper end has a real counterexample.
    assert!(b.upper_scale <= b.scale * 1.001 + 1e-12);
    let (s, v) = b.counterexample.expect("counterexample at the upper scale");
    assert_eq!(s, b.upper_scale);
    for k in 0..6 {
        assert!(v.pose.to_array()[k].abs() <= s * TABLE_I_SHAPE[k] + 1e-15);
    }
    assert!(matches!(
        g.inverse_kinematics(&v.pose),
        Err(HexapodError::LegOutOfRange { leg, .. }) if leg == v.leg
    ));

    // ×1.05 on all axes: not certified, and the counterexample is a real stroke violation.
    let bigger = b.half_widths.map(|h| 1.05 * h);
    match g.check_box(&bigger, &settings(0.0)).unwrap() {
        BoxCheck::Violated { violation, .. } => {
            assert!(g.inverse_kinematics(&violation.pose).is_err());
        }
        other => panic!("expected a violation, got {other:?}"),
    }
    // ×1.05 on a single axis.
    let mut binding = Vec::new();
    for axis in Axis::ALL {
        let mut h = b.half_widths;
        h[axis.index()] *= 1.05;
        if let BoxCheck::Violated { violation, .. } = g.check_box(&h, &settings(0.0)).unwrap() {
            assert!(g.inverse_kinematics(&violation.pose).is_err());
            binding.push(axis);
        }
    }
    // At Table I's proportions the critical pose is a corner: every axis binds.
    assert_eq!(binding, Axis::ALL.to_vec(), "binding axes");
}

#[test]
fn lipschitz_bound_holds_against_brute_force() {
    let g = Geometry::midsize();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let mut best_ratio = 0.0f64;
    for _ in 0..200 {
        // A random centre near neutral and random half-widths (some axes zero).
        let c = sample_in(&mut rng, &[0.1, 0.1, 0.1, 0.1, 0.1, 0.1]).to_array();
        let mut d = [0.0; 6];
        for k in 0..6 {
            if rng.random_bool(0.7) {
                d[k] = rng.random_range(0.0..0.08);
            }
        }
        let l_c = g.leg_lengths(&Pose::from_array(c)).unwrap();
        for _ in 0..200 {
            let off = sample_in(&mut rng, &d).to_array();
            let q: [f64; 6] = std::array::from_fn(|k| c[k] + off[k]);
            let l_q = g.leg_lengths(&Pose::from_array(q)).unwrap();
            for leg in 0..6 {
                let bound = g.leg_length_change_bound(leg, &d);
                let change = (l_q[leg] - l_c[leg]).abs();
                assert!(change <= bound + 1e-12, "leg {leg}: {change} > {bound}");
                if bound > 0.0 {
                    best_ratio = best_ratio.max(change / bound);
                }
            }
        }
    }
    // Not vacuous: somewhere the change reaches a good part of the bound.
    assert!(best_ratio > 0.5, "best ratio {best_ratio}");
    // A translation along a leg's own direction attains the bound exactly (first order).
    let legs = g.leg_vectors(&Pose::NEUTRAL).unwrap();
    let n = legs[0].map(|v| v / g.neutral_leg_lengths()[0]);
    let t = 1e-3;
    let q = Pose::new(t * n[0], t * n[1], t * n[2], 0.0, 0.0, 0.0);
    let change = g.leg_lengths(&q).unwrap()[0] - g.neutral_leg_lengths()[0];
    let d = [
        t * n[0].abs(),
        t * n[1].abs(),
        t * n[2].abs(),
        0.0,
        0.0,
        0.0,
    ];
    assert!((change - g.leg_length_change_bound(0, &d)).abs() < 1e-9);
}

#[test]
fn table_i_longitudinal_box_fits_the_midsize_platform() {
    let g = Geometry::midsize();
    for margin in [0.0, 0.01] {
        assert!(
            g.check_box(&TABLE_I_LONGITUDINAL, &settings(margin))
                .unwrap()
                .is_certified()
        );
        let b = g
            .inscribed_box(&TABLE_I_LONGITUDINAL, &settings(margin))
            .unwrap();
        assert!(b.fits_requested() && b.scale > 1.5, "scale {}", b.scale);
        assert_eq!(b.half_width(Axis::Y), 0.0);
    }
    // With every channel at Table I's proportions at once, Table I does not fit: the scale is
    // about one half.
    let b = midsize_box(0.0);
    assert!(!b.fits_requested());
    let limits = b.to_cartesian_limits(&CartesianLimits::table_i());
    limits.validate().unwrap();
    assert_eq!(limits.axis(Axis::X).position, b.half_width(Axis::X));
    assert_eq!(
        limits.axis(Axis::X).velocity,
        CartesianLimits::TABLE_I_X_VELOCITY
    );
}

#[test]
fn the_margin_shrinks_the_box() {
    let (b0, b1) = (midsize_box(0.0), midsize_box(0.01));
    assert!(b1.scale < b0.scale);
    assert_eq!(b1.stroke_margin, 0.01);
}

#[test]
fn no_box_when_neutral_is_outside_the_shrunk_stroke() {
    let g = Geometry::midsize();
    // The neutral leg is ≈ 0.182 m above the short stop.
    let e = g
        .inscribed_box(&TABLE_I_SHAPE, &settings(0.19))
        .unwrap_err();
    assert!(
        matches!(e, HexapodError::NoInscribedBox { leg: 0, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("no inscribed box"));

    // A geometry whose neutral legs sit 0.5 mm above the short stop: no margin of 1 mm fits.
    let layout = SymmetricLayout {
        base_radius: 0.90,
        platform_radius: 0.60,
        base_pair_angle: 20.0 * DEG,
        platform_pair_angle: 20.0 * DEG,
    };
    let l0 = Geometry::midsize().neutral_leg_lengths()[0];
    let act = ActuatorLimits::new(l0 - 5e-4, 1.25, None).unwrap();
    let tight = Geometry::symmetric(&layout, 0.85, act).unwrap();
    assert!(matches!(
        tight.inscribed_box(&TABLE_I_SHAPE, &settings(1e-3)),
        Err(HexapodError::NoInscribedBox { .. })
    ));
    // Without the margin a (small) box exists.
    let b = tight.inscribed_box(&TABLE_I_SHAPE, &settings(0.0)).unwrap();
    assert!(b.scale > 0.0 && b.scale < 0.05, "scale {}", b.scale);
}

#[test]
fn bad_input_is_a_typed_error() {
    let g = Geometry::midsize();
    let ok = settings(0.0);
    for shape in [
        [0.0; 6],
        [f64::NAN, 0.1, 0.1, 0.1, 0.1, 0.1],
        [0.1, -0.1, 0.1, 0.1, 0.1, 0.1],
        [0.1, 0.1, f64::INFINITY, 0.1, 0.1, 0.1],
    ] {
        assert!(matches!(
            g.inscribed_box(&shape, &ok),
            Err(HexapodError::InvalidSetting {
                setting: "shape",
                ..
            })
        ));
    }
    assert!(matches!(
        g.check_box(&[0.1, 0.1, -1.0, 0.0, 0.0, 0.0], &ok),
        Err(HexapodError::InvalidSetting {
            setting: "half_widths",
            ..
        })
    ));
    for (s, name) in [
        (
            InscribedBoxSettings {
                stroke_margin: -0.01,
                ..ok
            },
            "stroke_margin",
        ),
        (
            InscribedBoxSettings {
                scale_tolerance: 0.0,
                ..ok
            },
            "scale_tolerance",
        ),
        (
            InscribedBoxSettings {
                scale_tolerance: 1.0,
                ..ok
            },
            "scale_tolerance",
        ),
        (
            InscribedBoxSettings {
                max_sub_boxes: 0,
                ..ok
            },
            "max_sub_boxes",
        ),
    ] {
        assert!(matches!(
            g.inscribed_box(&TABLE_I_SHAPE, &s),
            Err(HexapodError::InvalidSetting { setting, .. }) if setting == name
        ));
    }
}

#[test]
fn exhausted_budget_is_undecided_not_certified() {
    let g = Geometry::midsize();
    let b = midsize_box(0.0);
    // Just inside the certified box the proof needs many sub-boxes; a budget of 1 is not enough.
    let s = InscribedBoxSettings {
        max_sub_boxes: 1,
        ..settings(0.0)
    };
    let check = g.check_box(&b.half_widths, &s).unwrap();
    assert!(
        matches!(check, BoxCheck::Undecided { sub_boxes: 1 }),
        "{check:?}"
    );
    assert!(!check.is_certified());
    // With the default budget it is certified.
    assert!(
        g.check_box(&b.half_widths, &settings(0.0))
            .unwrap()
            .is_certified()
    );
}

fn random_geometry() -> impl Strategy<Value = Geometry> {
    (
        0.6f64..1.2,
        0.3f64..0.8,
        5.0f64..40.0,
        5.0f64..40.0,
        0.6f64..1.0,
    )
        .prop_filter_map("valid geometry", |(rb, rp, bb, bp, h)| {
            let layout = SymmetricLayout {
                base_radius: rb,
                platform_radius: rp,
                base_pair_angle: bb * DEG,
                platform_pair_angle: bp * DEG,
            };
            let (base, plat) = layout.joints().ok()?;
            let d: Vec<f64> = (0..3).map(|c| plat[0][c] - base[0][c]).collect();
            let l0 = (d[0] * d[0] + d[1] * d[1] + (d[2] + h) * (d[2] + h)).sqrt();
            let act = ActuatorLimits::new(l0 - 0.15, l0 + 0.2, None).ok()?;
            Geometry::symmetric(&layout, h, act).ok()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// For random geometries, shapes and margins: sampled poses of the derived box stay in the
    /// shrunk stroke, and the counterexample at the upper scale is a real violation inside the
    /// upper box.
    #[test]
    fn derived_box_holds_for_random_geometries(
        g in random_geometry(),
        shape in proptest::array::uniform6(0.0f64..1.0),
        margin in 0.0f64..0.02,
        seed in any::<u64>(),
    ) {
        prop_assume!(shape.iter().any(|&w| w > 0.05));
        let b = g.inscribed_box(&shape, &settings(margin)).unwrap();
        prop_assert!(b.scale > 0.0);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        for _ in 0..500 {
            let pose = sample_in(&mut rng, &b.half_widths);
            prop_assert!(slack(&g, &pose, margin) >= 0.0);
        }
        if let Some((s, v)) = b.counterexample {
            prop_assert!(s >= b.upper_scale);
            prop_assert!(slack(&g, &v.pose, margin) < 0.0);
            for k in 0..6 {
                prop_assert!(v.pose.to_array()[k].abs() <= s * shape[k] + 1e-15);
            }
        }
    }
}
