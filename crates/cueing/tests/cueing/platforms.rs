//! The hexapod of a 6-DoF configuration (`platform = "midsize" | "simona"`): the defaults are
//! derived from the geometry by one path (the midsize constants are what that path gives), the
//! key parses, round-trips and is refused with a typed error naming it, validation and the run's
//! inverse-kinematics check use the selected geometry, box and legs.

use mca_cueing::sixdof::{
    self, GeometryPreset, LEGS_ACCELERATION, LEGS_AXES, LimitsMode, MIDSIZE_BOX, MIDSIZE_RATES,
    PlatformDefaults, SixDofConfig,
};
use mca_cueing::{Channel, CueingError, Recording, actuators};
use mca_hexapod::{Geometry, InscribedBoxSettings, Pose};

#[test]
fn the_midsize_constants_are_what_the_derivation_gives() {
    let derived = PlatformDefaults::derive(&Geometry::midsize(), 0.01).unwrap();
    assert_eq!(derived, PlatformDefaults::of(GeometryPreset::Midsize));
    assert_eq!(derived.box_half_widths, MIDSIZE_BOX);
    assert_eq!(derived.box_rates, MIDSIZE_RATES);
    assert_eq!(derived.legs_acceleration, LEGS_ACCELERATION);
    assert_eq!(derived.legs_velocity, sixdof::SIX_DOF_VELOCITY);
    // And the midsize defaults are the shipped preset, untouched.
    for mode in [LimitsMode::Box, LimitsMode::Legs] {
        let cfg = SixDofConfig::for_platform(GeometryPreset::Midsize, mode);
        let text = if mode == LimitsMode::Box {
            ""
        } else {
            "limits = \"legs\"\n"
        };
        assert_eq!(cfg, SixDofConfig::from_toml_str(text).unwrap());
    }
    assert_eq!(
        SixDofConfig::for_platform(GeometryPreset::Midsize, LimitsMode::Box),
        SixDofConfig::default()
    );
}

/// The shipped midsize box is the box-shape search's choice (docs/six-dof.md §3): the largest
/// certified box along the tuned shape (`derive_box_along`, the search's own candidate), with
/// the rates the search gave it — those of the file the search wrote for it.
#[test]
fn the_midsize_box_is_the_searched_one() {
    let g = Geometry::midsize();
    let shape: [f64; 6] = std::array::from_fn(|i| sixdof::BOX_SHAPE[i] * LEGS_AXES[i]);
    let along = sixdof::derive_box_along(&g, &shape, sixdof::STROKE_MARGIN).unwrap();
    assert_eq!(along, MIDSIZE_BOX);
    assert_eq!(
        PlatformDefaults::box_rates(&g, &MIDSIZE_BOX, 0.01).unwrap(),
        MIDSIZE_RATES
    );
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../docs/tuning/v2/box-shape-seed1.toml");
    let searched = SixDofConfig::from_toml_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    assert_eq!(searched.validate().unwrap().half_widths(), &MIDSIZE_BOX);
    // The preset has that file's limits (the channel tables' other fields keep their values).
    let default = SixDofConfig::default();
    for c in Channel::ALL {
        let (d, f) = (&default[c].limits, &searched[c].limits);
        let (t, r) = c.hexapod_axes();
        if t.is_some() {
            assert_eq!(
                (d.translation_max, d.velocity_max, d.acceleration_max),
                (f.translation_max, f.velocity_max, f.acceleration_max),
                "{c}"
            );
        }
        if r.is_some() {
            let got = (
                d.rotation_max,
                d.rotation_rate_max,
                d.rotation_acceleration_max,
            );
            assert_eq!(
                got,
                (
                    f.rotation_max,
                    f.rotation_rate_max,
                    f.rotation_acceleration_max
                ),
                "{c}"
            );
        }
        // The longitudinal and vertical tables were re-tuned since, inside this box (the
        // presets test checks them against their tuning files).
        if matches!(c, Channel::Lateral | Channel::Yaw) {
            assert_eq!(default[c].weights, searched[c].weights, "{c}");
        }
    }
}

/// On a platform whose legs hold the tuned shape itself but not Table I on every axis, the
/// default box grows along the shape beyond it, each axis stopping at its `LEGS_AXES` value:
/// the largest certified box of that path.
#[test]
fn the_default_box_grows_along_the_shape_up_to_the_per_axis_reach() {
    // The midsize layout with 5 cm more stroke at each end.
    let midsize = Geometry::midsize();
    let act = mca_hexapod::ActuatorLimits::new(0.80, 1.30, Some(1.0)).unwrap();
    let g = Geometry::from_joints(
        *midsize.base_joints(),
        *midsize.platform_joints(),
        midsize.neutral_height(),
        act,
    )
    .unwrap();
    let settings = InscribedBoxSettings {
        stroke_margin: sixdof::STROKE_MARGIN,
        ..InscribedBoxSettings::default()
    };
    let certified = |h: &[f64; 6]| g.check_box(h, &settings).unwrap().is_certified();
    let shape: [f64; 6] = std::array::from_fn(|i| sixdof::BOX_SHAPE[i] * LEGS_AXES[i]);
    assert!(certified(&shape) && !certified(&LEGS_AXES));
    let b = sixdof::derive_box(&g, sixdof::STROKE_MARGIN).unwrap();
    assert!(certified(&b), "{b:?}");
    // Beyond the shape on every axis, within the reach on every axis, and at the reach on some.
    for k in 0..6 {
        assert!(shape[k] < b[k] && b[k] <= LEGS_AXES[k], "{k}: {b:?}");
    }
    assert!((0..6).any(|k| b[k] == LEGS_AXES[k]), "{b:?}");
    // The largest: 1 % further along the path (the axes not yet capped) is not certified.
    let s = (0..6)
        .filter(|&k| b[k] < LEGS_AXES[k])
        .map(|k| b[k] / shape[k])
        .fold(f64::INFINITY, f64::min);
    let further: [f64; 6] =
        std::array::from_fn(|k| (1.01 * s * sixdof::BOX_SHAPE[k] + 2e-4).min(1.0) * LEGS_AXES[k]);
    assert!(!certified(&further), "{b:?} is not the largest");
}

/// Each certificate of the large platform costs ~0.1 s (its box is wide), so deriving its
/// defaults by bisection takes tens of them; the derivation itself is tested on the midsize
/// hexapod (above). Here the shipped SIMONA constants are checked to be what that derivation
/// stands for: each certified, and the next value on its rounding grid not — the velocity's
/// (2 significant digits), the accelerations' (3), the box at Table I (the cap `LEGS_AXES`,
/// where `derive_box` stops).
#[test]
fn the_simona_defaults_are_certified_and_tight() {
    let g = Geometry::simona();
    let d = PlatformDefaults::of(GeometryPreset::Simona);
    assert_eq!(d, sixdof::SIMONA_DEFAULTS);
    // The large simulator holds Table I on every axis at once (derive_box's cap, LEGS_AXES).
    assert_eq!(
        d.box_half_widths,
        [0.15, 0.15, 0.15, 0.1047, 0.1047, 0.1047]
    );
    assert_eq!(LEGS_AXES, d.box_half_widths);
    let margin = InscribedBoxSettings {
        stroke_margin: sixdof::STROKE_MARGIN,
        ..InscribedBoxSettings::default()
    };
    assert!(
        g.check_box(&d.box_half_widths, &margin)
            .unwrap()
            .is_certified()
    );
    assert_eq!(
        sixdof::derive_box(&g, sixdof::STROKE_MARGIN).unwrap(),
        d.box_half_widths
    );
    // One velocity and one acceleration on every axis, as the derivation gives them.
    assert_eq!(
        d.box_rates,
        ([d.legs_velocity; 6], [d.legs_acceleration; 6])
    );
    let (v, a) = (d.legs_velocity, d.legs_acceleration);
    let boxed = |v: f64, a: f64| {
        actuators::check(
            &g,
            &actuators::uniform_limits(&d.box_half_widths, v, a),
            0.01,
        )
        .unwrap()
    };
    let rates = |v: f64, a: f64| {
        actuators::check_rates_only(&g, &actuators::uniform_limits(&LEGS_AXES, v, a), 0.01).unwrap()
    };
    // The legs of the large platform cannot follow 0.25 m/s and rad/s on every axis at once
    // with 1 m/s (its lever arms are 1.6 m): the velocity is the largest 2-digit one they
    // follow (with the derivation's probe acceleration of 1e-3).
    assert!((0.1..sixdof::SIX_DOF_VELOCITY).contains(&v), "{v}");
    assert_eq!(boxed(v, 1e-3), None);
    assert!(boxed(v + 0.01, 1e-3).is_some());
    assert_eq!(rates(v, 1e-3), None);
    assert!(rates(v + 0.01, 1e-3).is_some());
    // The acceleration is the largest 3-digit one certified with that velocity, in both modes.
    assert_eq!(boxed(v, a), None);
    assert!(boxed(v, a + 0.01).is_some());
    assert_eq!(rates(v, a), None);
    assert!(rates(v, a + 0.01).is_some());

    for mode in [LimitsMode::Box, LimitsMode::Legs] {
        let cfg = SixDofConfig::for_platform(GeometryPreset::Simona, mode);
        let val = cfg.validate().unwrap();
        assert_eq!(val.geometry(), &Geometry::simona());
        assert_eq!(val.geometry_preset(), GeometryPreset::Simona);
        let want_box = match mode {
            LimitsMode::Box => d.box_half_widths,
            LimitsMode::Legs => LEGS_AXES,
        };
        assert_eq!(val.half_widths(), &want_box);
        for c in Channel::ALL {
            let l = &cfg[c].limits;
            let (t, r) = c.hexapod_axes();
            assert_eq!(
                (l.acceleration_max, l.rotation_acceleration_max),
                (a, a),
                "{c}"
            );
            if t.is_some() {
                assert_eq!(l.velocity_max, v, "{c}");
            }
            if r.is_some() {
                assert_eq!(l.rotation_rate_max, v, "{c}");
            }
        }
    }
    // Validation refuses the midsize velocity on SIMONA, naming its legs.
    let mut faster = SixDofConfig::for_platform(GeometryPreset::Simona, LimitsMode::Box);
    for c in Channel::ALL {
        let (t, r) = c.hexapod_axes();
        let l = &mut faster[c].limits;
        if t.is_some() {
            l.velocity_max = sixdof::SIX_DOF_VELOCITY;
        }
        if r.is_some() {
            l.rotation_rate_max = sixdof::SIX_DOF_VELOCITY;
        }
    }
    let e = faster.validate().unwrap_err();
    assert!(matches!(e, CueingError::InvalidConfig { .. }), "{e}");
    assert!(e.to_string().contains("simona hexapod"), "{e}");
}

#[test]
fn the_platform_key_parses_and_round_trips() {
    let c = SixDofConfig::from_toml_str("platform = \"simona\"\n").unwrap();
    assert_eq!(c.platform, GeometryPreset::Simona);
    assert_eq!(
        c,
        SixDofConfig::for_platform(GeometryPreset::Simona, LimitsMode::Box)
    );
    let text = c.to_toml_string();
    assert!(text.starts_with("platform = \"simona\"\n"), "{text}");
    assert_eq!(SixDofConfig::from_toml_str(&text).unwrap(), c);
    // A validated configuration gives back its platform.
    assert_eq!(c.validate().unwrap().config(), c);
    // The midsize default serialises without the key (as before it existed), also when named.
    let m = SixDofConfig::from_toml_str("platform = \"midsize\"\n").unwrap();
    assert_eq!(m, SixDofConfig::default());
    assert!(!m.to_toml_string().contains("platform"));
    // Legs mode on SIMONA round-trips with both keys.
    let l = SixDofConfig::from_toml_str("platform = \"simona\"\nlimits = \"legs\"\n").unwrap();
    assert_eq!(SixDofConfig::from_toml_str(&l.to_toml_string()).unwrap(), l);
    // A table's own limit wins over the platform's default; the others keep it.
    let u = SixDofConfig::from_toml_str("platform = \"simona\"\n[lateral.limits]\nx_max = 0.1\n")
        .unwrap();
    assert_eq!(u[Channel::Lateral].limits.translation_max, 0.1);
    assert_eq!(u[Channel::Lateral].limits.rotation_max, 0.1047);
    assert_eq!(u[Channel::Vertical].limits.translation_max, 0.15);
    u.validate().unwrap();
}

#[test]
fn an_unknown_platform_is_a_typed_error_naming_the_field() {
    for (text, shown) in [
        ("platform = \"stewart\"\n", "\"stewart\""),
        ("platform = \"Simona\"\n", "\"Simona\""),
        ("platform = 3\n", "3"),
    ] {
        match SixDofConfig::from_toml_str(text) {
            Err(CueingError::InvalidConfig {
                field,
                value,
                reason,
            }) => {
                assert_eq!(field, "platform");
                assert_eq!(value, shown);
                assert!(reason.contains("\"midsize\", \"simona\""), "{reason}");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
}

#[test]
fn the_selected_geometry_is_the_one_certified() {
    // SIMONA's box (Table I on every axis) is far outside the midsize strokes: the same channel
    // limits on the midsize hexapod are refused, naming the limits and the midsize default box.
    let mut c = SixDofConfig::for_platform(GeometryPreset::Simona, LimitsMode::Box);
    c.validate().unwrap();
    c.platform = GeometryPreset::Midsize;
    match c.validate() {
        Err(CueingError::InvalidConfig { field, reason, .. }) => {
            assert_eq!(field, "limits");
            assert!(reason.contains(&format!("{MIDSIZE_BOX:?}")), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // And the midsize defaults are checked against SIMONA's legs when it is named: their
    // rates are not SIMONA's (its 10 m/s² legs), and the refusal names the simona hexapod.
    let m = SixDofConfig {
        platform: GeometryPreset::Simona,
        ..SixDofConfig::default()
    };
    let e = m.validate().unwrap_err().to_string();
    assert!(e.contains("simona hexapod"), "{e}");
}

#[test]
fn a_simona_run_checks_the_simona_legs() {
    let drive = Recording::builtin_lap(0.01)
        .unwrap()
        .truncated(400)
        .unwrap();
    let g = Geometry::simona();
    let neutral = g.neutral_leg_lengths()[0];
    let act = *g.actuators();
    for mode in [LimitsMode::Box, LimitsMode::Legs] {
        let cfg = SixDofConfig::for_platform(GeometryPreset::Simona, mode)
            .with_horizons(100, 4)
            .validate()
            .unwrap();
        let run = sixdof::simulate(&cfg, &drive).unwrap();
        assert_eq!(
            (run.leg_violations, run.cartesian_violations),
            (0, 0),
            "{mode:?}"
        );
        // Row 0 is neutral: SIMONA's 2.706 m legs, not the midsize 1.032 m.
        assert!(run.legs[0].iter().all(|l| (l - neutral).abs() < 1e-12));
        assert!(run.leg_range.0 >= act.min_length && run.leg_range.1 <= act.max_length);
        // Every recorded leg is SIMONA's exact inverse kinematics of the recorded pose.
        for k in (0..run.pose.len()).step_by(37) {
            let l = g.leg_lengths(&Pose::from_body_axes(&run.pose[k])).unwrap();
            assert_eq!(l, run.legs[k], "{mode:?} step {k}");
        }
        // The platform moved (the check is not vacuous).
        assert!(
            run.leg_range.1 - run.leg_range.0 > 1e-3,
            "{:?}",
            run.leg_range
        );
    }
}

#[test]
fn a_six_dof_file_is_told_from_a_longitudinal_one_by_its_top_level_keys() {
    let six = [
        "[lateral]\nnp = 100\n",
        "limits = \"legs\"\n",
        "platform = \"simona\"\n",
        "[legs]\nstride = 5\n",
        "platform = \"midsize\"\nlimits = \"box\"\n[yaw]\nnc = 3\n",
    ];
    for text in six {
        assert!(SixDofConfig::is_six_dof_toml(text).unwrap(), "{text}");
        // And each parses as what it was told to be.
        SixDofConfig::from_toml_str(text).unwrap();
    }
    let longitudinal = [
        "np = 100\n",
        "[limits]\nx_max = 0.1\n",
        "[lateral]\nnp = 100\n[limits]\nx_max = 0.1\n",
        "",
    ];
    for text in longitudinal {
        assert!(!SixDofConfig::is_six_dof_toml(text).unwrap(), "{text:?}");
    }
    assert!(matches!(
        SixDofConfig::is_six_dof_toml("np = = 3"),
        Err(CueingError::ConfigParse(_))
    ));
}
