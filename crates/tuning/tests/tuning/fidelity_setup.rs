//! `mca_tuning::fidelity_setup` and `fidelity_files`: a fidelity tuning's base and search space
//! from its flags, and the markers and lines of its end.

use mca_cueing::{Channel, CueingConfig, WashoutConfig};
use mca_tuning::TuningError;
use mca_tuning::error::TargetProblem;
use mca_tuning::fidelity::{
    Candidate, ErrorMeasure, HorizonBounds, NormaliseBy, Objective, Score, Target, target_params,
};
use mca_tuning::fidelity_files::Finale;
use mca_tuning::fidelity_runs::Baselines;
use mca_tuning::fidelity_setup::{
    base_on_channel, check_base_flags, check_tuned_washout, default_mpc, drive_dt, drive_specs,
    idle_note, refine, settings,
};

#[test]
fn a_washout_tuning_refuses_the_mpcs_config() {
    assert!(check_base_flags(true, false).is_ok() && check_base_flags(false, true).is_ok());
    let e = check_base_flags(true, true).unwrap_err();
    assert!(matches!(
        e,
        TuningError::Targets(TargetProblem::ConfigForWashout)
    ));
    assert!(
        e.to_string()
            .starts_with("--config is the MPC's base configuration")
    );
}

/// A base of another channel names its flag and both channels; a base that does not validate
/// names its flag, the validation's error its source.
#[test]
fn the_base_is_put_on_the_channel_and_its_errors_name_the_flag() {
    let lateral = Candidate::washout(WashoutConfig {
        channel: Channel::Lateral,
        ..WashoutConfig::default()
    });
    let e = base_on_channel(lateral.clone(), Some(Channel::Yaw)).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--washout-config configures the lateral channel, but --channel is yaw"
    );
    assert!(base_on_channel(lateral, Some(Channel::Lateral)).is_ok());
    // A default-channel base takes the channel tuned.
    let on = base_on_channel(
        Candidate::Mpc(default_mpc(None)),
        Some(Channel::Longitudinal),
    )
    .unwrap();
    assert!(matches!(on, Candidate::Mpc(c) if c.channel == Channel::Longitudinal));

    let bad = CueingConfig {
        dt: -1.0,
        ..CueingConfig::default()
    };
    match base_on_channel(Candidate::Mpc(bad), Some(Channel::Longitudinal)) {
        Err(
            e @ TuningError::Flag {
                flag: "--config", ..
            },
        ) => {
            let source = std::error::Error::source(&e).expect("the validation's error");
            assert!(!source.to_string().is_empty());
        }
        other => panic!("{other:?}"),
    }
    assert!(check_tuned_washout(WashoutConfig::default()).is_ok());
}

/// With `--channel` a washout base is put on that channel's platform of the 6-DoF default
/// (its `dt`, plant and box) — for the lateral, vertical and yaw channels the preset it ran on
/// before, for the longitudinal one not Table I's; without `--channel` it keeps its preset.
#[test]
fn a_washout_base_on_a_channel_takes_the_channels_six_dof_platform() {
    use mca_cueing::config::{PlatformConfig, channel_platform};
    let on = |c| base_on_channel(Candidate::washout(WashoutConfig::default()), c).unwrap();
    for c in Channel::ALL {
        let Candidate::Washout { washout, platform } = on(Some(c)) else {
            unreachable!()
        };
        assert_eq!(washout.channel, c);
        let platform = platform.unwrap();
        assert_eq!(platform, channel_platform(c));
        let box_limits = mca_cueing::sixdof::channel_default(c).platform().limits;
        assert_eq!(
            (
                platform.limits.translation_max,
                platform.limits.rotation_max
            ),
            (box_limits.translation_max, box_limits.rotation_max)
        );
        assert_eq!(
            platform == PlatformConfig::preset(c),
            c != Channel::Longitudinal
        );
        assert_eq!(drive_dt(&on(Some(c))), platform.dt);
    }
    assert_eq!(on(None), Candidate::washout(WashoutConfig::default()));
}

#[test]
fn the_drives_default_to_the_builtin_one_of_the_controller() {
    assert_eq!(drive_specs(&[], None), ["builtin"]);
    assert_eq!(drive_specs(&[], Some(Channel::Yaw)), ["builtin-lap"]);
    let given = ["a.csv".to_string(), "dir".to_string()];
    assert_eq!(drive_specs(&given, Some(Channel::Yaw)), given);
    let mpc = Candidate::Mpc(CueingConfig {
        dt: 0.02,
        ..CueingConfig::default()
    });
    assert_eq!(drive_dt(&mpc), 0.02);
    let washout = Candidate::washout(WashoutConfig::default());
    assert_eq!(drive_dt(&washout), CueingConfig::default().dt);
    assert_eq!(
        default_mpc(Some(Channel::Yaw)),
        mca_cueing::sixdof::channel_default(Channel::Yaw)
    );
}

#[test]
fn the_idle_note_agrees_in_number() {
    assert_eq!(idle_note(&[], Channel::Vertical), None);
    let one = idle_note(&["a".into()], Channel::Vertical).unwrap();
    assert!(
        one.contains(": a has no effect") && one.contains("but its value"),
        "{one}"
    );
    let two = idle_note(&["a".into(), "b".into()], Channel::Vertical).unwrap();
    assert!(two.contains(": a, b have no effect") && two.contains("but their value"));
}

/// `--range` then `--span` then the horizon bounds; bad bounds are the `--tune horizons`
/// flag's, naming the variable.
#[test]
fn the_search_space_is_refined_in_order_and_bad_bounds_name_the_flag() {
    let base = Candidate::Mpc(CueingConfig::default());
    let mut params = target_params(Target::Horizons, &base).unwrap();
    let bounds = HorizonBounds {
        np_min: Some(20),
        np_max: Some(40),
        nc_min: None,
        nc_max: None,
    };
    refine(&mut params, &base, &["np=10:90".into()], None, bounds).unwrap();
    let np = params.iter().find(|p| p.name == "np").unwrap();
    assert_eq!(
        (np.lo, np.hi),
        (20.0, 40.0),
        "the bounds apply after --range"
    );

    let inverted = HorizonBounds {
        np_min: Some(50),
        np_max: Some(10),
        nc_min: None,
        nc_max: None,
    };
    let e = refine(&mut params, &base, &[], None, inverted).unwrap_err();
    match &e {
        TuningError::Flag {
            flag: "--tune horizons",
            source,
        } => {
            assert!(matches!(**source, TuningError::IntegerBounds { ref name, .. } if name == "np"))
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        refine(
            &mut params,
            &base,
            &[],
            Some(-1.0),
            HorizonBounds::default()
        ),
        Err(TuningError::Span { .. })
    ));
}

#[test]
fn the_objective_settings_follow_the_flags() {
    let s = settings(
        3.0,
        (Objective::Worst, 0.05),
        ErrorMeasure::Perceptual,
        NormaliseBy::Default,
        None,
    )
    .unwrap();
    assert_eq!(
        (s.lambda_above, s.objective, s.margin, s.error),
        (3.0, Objective::Worst, 0.05, ErrorMeasure::Perceptual)
    );
    assert!(s.normalise_by.is_none() && !s.best_of_default);
    let w = WashoutConfig::default();
    let both = settings(
        1.0,
        (Objective::Sum, 0.0),
        ErrorMeasure::Rmse,
        NormaliseBy::Both,
        Some(&w),
    )
    .unwrap();
    assert!(both.normalise_by == Some(w) && both.best_of_default);
    assert!(matches!(
        settings(
            1.0,
            (Objective::Sum, 0.0),
            ErrorMeasure::Rmse,
            NormaliseBy::Tuned,
            None
        ),
        Err(TuningError::Targets(TargetProblem::NoWashoutToNormaliseBy(
            _
        )))
    ));
}

fn score(e_f: f64, e_w: f64, rejected: Option<&str>) -> Score {
    Score {
        e_f,
        e_w,
        worst: e_f.max(e_w),
        j: e_f + e_w,
        rejected: rejected.map(str::to_string),
        drives: Vec::new(),
    }
}

/// `pareto.svg` marks the default washout always, the tuned washout and the base only when
/// accepted, the base by what is tuned.
#[test]
fn the_front_is_drawn_with_the_accepted_baselines() {
    let baselines = Baselines {
        default_washout: score(1.0, 1.5, None),
        tuned_washout: Some(score(0.8, 1.2, None)),
    };
    let finale = Finale {
        front: Vec::new(),
        base_score: Some(score(0.9, 1.1, None)),
        best: None,
    };
    let labels = |m: Vec<(String, (f64, f64))>| m.into_iter().map(|x| x.0).collect::<Vec<_>>();
    assert_eq!(
        labels(finale.markers(&baselines, &[Target::Weights])),
        [
            "default washout",
            "tuned washout (--washout-config)",
            "base MPC configuration"
        ]
    );
    let m = finale.markers(&baselines, &[Target::Washout]);
    assert_eq!(m[2], ("base washout (--washout-config)".into(), (0.9, 1.1)));
    let rejected = Baselines {
        tuned_washout: Some(score(f64::INFINITY, f64::INFINITY, Some("workspace"))),
        ..baselines
    };
    let none = Finale {
        base_score: Some(score(f64::INFINITY, f64::INFINITY, Some("x"))),
        ..finale
    };
    assert_eq!(
        labels(none.markers(&rejected, &[Target::Weights])),
        ["default washout"]
    );
    assert!(none.points().is_empty());
}
