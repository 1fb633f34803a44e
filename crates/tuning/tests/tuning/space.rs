//! The search space of the fidelity tuning on a channel (`mca_tuning::fidelity::space`): which
//! channel each search variable acts on, the refusal of a target that cannot act on a channel,
//! the base configuration's channel, `NAME=LO:HI` ranges, spans centred on the base value and
//! the checks of integer and log bounds.

use mca_cueing::{Channel, CueingConfig, WashoutConfig};
use mca_tuning::TuningError;
use mca_tuning::error::RangeProblem;
use mca_tuning::fidelity::space::{
    ChannelPart, HorizonBounds, ParamRange, acts_on, apply_span, needs, target_params_on,
};
use mca_tuning::fidelity::{Candidate, Param, Target, target_params};

/// An MPC base with a tilt-rate limit (so `weights` includes the tilt's weights).
fn mpc() -> Candidate {
    let mut c = CueingConfig::default();
    c.limits.tilt_rate_max = Some(0.02);
    Candidate::Mpc(c)
}

/// Every fidelity target with the base it takes.
fn targets() -> Vec<(Target, Candidate)> {
    Target::ALL
        .into_iter()
        .filter(|t| *t != Target::PaperHorizons)
        .map(|t| {
            let base = if t == Target::Washout {
                Candidate::washout(WashoutConfig::default())
            } else {
                mpc()
            };
            (t, base)
        })
        .collect()
}

/// Whether `channel` has `part`, from the channel's own description.
fn has(channel: Channel, part: ChannelPart) -> bool {
    match part {
        ChannelPart::Tilt => channel.tilt_gain() != 0.0,
        ChannelPart::Translation => channel.translation().is_some(),
        ChannelPart::Rotation => channel.rotation().is_some(),
    }
}

#[test]
fn each_search_variable_acts_on_the_channels_that_have_its_part() {
    let expected = [
        ("limits.tilt_rate_max", Some(ChannelPart::Tilt)),
        ("rotation_target_tau", Some(ChannelPart::Tilt)),
        ("weights.w_tilt", Some(ChannelPart::Tilt)),
        ("weights.dw_tilt", Some(ChannelPart::Tilt)),
        ("weights.w_rot", Some(ChannelPart::Tilt)),
        ("tilt.rate_max", Some(ChannelPart::Tilt)),
        ("tilt.omega_n", Some(ChannelPart::Tilt)),
        ("excess_above", Some(ChannelPart::Translation)),
        ("excess_tau", Some(ChannelPart::Translation)),
        ("transient_hz", Some(ChannelPart::Translation)),
        ("weights.f_hat", Some(ChannelPart::Translation)),
        ("weights.translation", Some(ChannelPart::Translation)),
        ("weights.velocity", Some(ChannelPart::Translation)),
        ("translational.omega_b", Some(ChannelPart::Translation)),
        ("weights.w_hat", Some(ChannelPart::Rotation)),
        ("weights.rotation", Some(ChannelPart::Rotation)),
        ("weights.rotation_rate", Some(ChannelPart::Rotation)),
        ("weights.d_rotation_rate", Some(ChannelPart::Rotation)),
        ("decay_tau_w", Some(ChannelPart::Rotation)),
        ("rotational.zeta", Some(ChannelPart::Rotation)),
        ("np", None),
        ("nc", None),
        ("decay_tau", None),
        ("washout_prior.lambda", None),
    ];
    for (name, part) in expected {
        assert_eq!(needs(name), part, "{name}");
    }
    // Every variable of every target: acts exactly on the channels with its part, and a
    // variable that needs nothing acts everywhere.
    for (target, base) in targets() {
        for p in target_params(target, &base).unwrap() {
            for channel in Channel::ALL {
                let acts = needs(&p.name).is_none_or(|part| has(channel, part));
                assert_eq!(acts_on(channel, &p.name), acts, "{} on {channel}", p.name);
            }
            // The longitudinal and lateral channels have every part.
            assert!(acts_on(Channel::Longitudinal, &p.name), "{}", p.name);
            assert!(acts_on(Channel::Lateral, &p.name), "{}", p.name);
        }
    }
    // The parts as the channels have them.
    assert!(!ChannelPart::Tilt.of(Channel::Vertical) && !ChannelPart::Tilt.of(Channel::Yaw));
    assert!(!ChannelPart::Translation.of(Channel::Yaw));
    assert!(!ChannelPart::Rotation.of(Channel::Vertical));
    assert!(
        ChannelPart::Rotation.of(Channel::Yaw) && ChannelPart::Translation.of(Channel::Vertical)
    );
}

#[test]
fn a_target_is_refused_on_a_channel_where_none_of_its_parameters_acts() {
    let refused = |channel| -> Vec<Target> {
        targets()
            .into_iter()
            .filter(|(t, base)| target_params_on(&[*t], base, channel).is_err())
            .map(|(t, _)| t)
            .collect()
    };
    assert_eq!(refused(Channel::Longitudinal), vec![]);
    assert_eq!(refused(Channel::Lateral), vec![]);
    assert_eq!(
        refused(Channel::Vertical),
        vec![Target::Tilt, Target::PitchTarget]
    );
    assert_eq!(
        refused(Channel::Yaw),
        vec![
            Target::Tilt,
            Target::PitchTarget,
            Target::Excess,
            Target::Transient
        ]
    );
    // Accepted or not, the parameters are the target's and the idle ones those that do not act.
    for channel in Channel::ALL {
        for (target, base) in targets() {
            let all = target_params(target, &base).unwrap();
            let idle: Vec<String> = all
                .iter()
                .filter(|p| !acts_on(channel, &p.name))
                .map(|p| p.name.clone())
                .collect();
            match target_params_on(&[target], &base, channel) {
                Ok(on) => {
                    assert_eq!(on.params, all);
                    assert_eq!(on.idle, idle);
                    assert!(idle.len() < all.len(), "{target:?} on {channel}");
                }
                Err(TuningError::TargetOffChannel {
                    target: t,
                    channel: c,
                    params,
                    needs: part,
                }) => {
                    assert_eq!((t, c), (target, channel));
                    assert_eq!(params, idle);
                    assert!(!has(channel, part));
                }
                Err(e) => panic!("{target:?} on {channel}: {e}"),
            }
        }
    }
    // The message `mca tune` prints.
    let e = target_params_on(&[Target::Tilt], &mpc(), Channel::Yaw).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--tune tilt cannot be tuned on the yaw channel: limits.tilt_rate_max acts on its tilt \
         coordination, which the yaw channel does not have (yaw only: no translation, no \
         specific force, no tilt coordination); choose another --tune target or --channel"
    );
    let e = target_params_on(&[Target::Excess], &mpc(), Channel::Yaw).unwrap_err();
    assert!(
        e.to_string()
            .contains("excess_above, excess_tau act on its translation (specific force)"),
        "{e}"
    );
    // Several targets: the first that cannot act is named, after one that can.
    let e = target_params_on(
        &[Target::Predictor, Target::PitchTarget, Target::Tilt],
        &mpc(),
        Channel::Vertical,
    )
    .unwrap_err();
    assert!(matches!(
        e,
        TuningError::TargetOffChannel {
            target: Target::PitchTarget,
            ..
        }
    ));
    // Idle parameters of several targets, in order: the predictor's pitch-rate time constant
    // and the washout's tilt and rotation on the vertical channel.
    let on = target_params_on(
        &[Target::Predictor, Target::Horizons],
        &mpc(),
        Channel::Vertical,
    )
    .unwrap();
    assert_eq!(on.idle, ["decay_tau_w"]);
    assert_eq!(on.params.len(), 4);
    let w = Candidate::washout(WashoutConfig::default());
    let on = target_params_on(&[Target::Washout], &w, Channel::Vertical).unwrap();
    assert!(
        on.idle
            .iter()
            .all(|n| n.starts_with("tilt.") || n.starts_with("rotational."))
    );
    assert_eq!(on.idle.len(), 5);
    // A target the base cannot take is still the base's error.
    assert!(matches!(
        target_params_on(&[Target::Washout], &mpc(), Channel::Longitudinal),
        Err(TuningError::InvalidSetting { field: "tune", .. })
    ));
}

#[test]
fn the_base_is_taken_on_the_channel_tuned() {
    // A configuration at the default channel is the tuned channel's; one of that channel stays.
    let lateral = mca_cueing::sixdof::channel_default(Channel::Lateral);
    assert_eq!(lateral.channel, Channel::Lateral);
    for channel in [Channel::default(), Channel::Lateral] {
        let base = Candidate::Mpc(CueingConfig {
            channel,
            ..lateral.clone()
        });
        let Candidate::Mpc(c) = base.on_channel(Channel::Lateral).unwrap() else {
            unreachable!()
        };
        assert_eq!(c, lateral);
    }
    // One of another channel is refused.
    let w = WashoutConfig {
        channel: Channel::Yaw,
        ..WashoutConfig::default()
    };
    let e = Candidate::washout(w)
        .on_channel(Channel::Vertical)
        .unwrap_err();
    assert!(matches!(
        e,
        TuningError::OtherChannel {
            configured: Channel::Yaw,
            wanted: Channel::Vertical
        }
    ));
    // One that does not validate is the cueing layer's error.
    let bad = Candidate::Mpc(CueingConfig {
        np: 5,
        nc: 10,
        ..CueingConfig::default()
    });
    assert!(matches!(
        bad.on_channel(Channel::Longitudinal),
        Err(TuningError::Cueing(_))
    ));
}

fn problem(spec: &str) -> RangeProblem {
    match spec.parse::<ParamRange>() {
        Err(TuningError::Range { spec: s, problem }) => {
            assert_eq!(s, spec);
            problem
        }
        other => panic!("{spec}: {other:?}"),
    }
}

#[test]
fn ranges_parse_or_say_why_not() {
    for spec in ["weights.w_rot", "weights.w_rot=1", "=", ""] {
        assert_eq!(problem(spec), RangeProblem::Syntax, "{spec}");
    }
    assert_eq!(
        problem("weights.translation=1:inf"),
        RangeProblem::NotFinite("inf".into())
    );
    assert_eq!(
        problem("weights.translation=NaN:1"),
        RangeProblem::NotFinite("NaN".into())
    );
    // LO first; the text as given (untrimmed).
    assert_eq!(problem("x= a :b"), RangeProblem::NotFinite(" a ".into()));
    assert_eq!(
        "weights.translation=1:inf"
            .parse::<ParamRange>()
            .unwrap_err()
            .to_string(),
        "--range \"weights.translation=1:inf\": \"inf\" is not a finite number"
    );
    assert_eq!(
        "weights.w_rot"
            .parse::<ParamRange>()
            .unwrap_err()
            .to_string(),
        "--range \"weights.w_rot\": expected NAME=LO:HI, e.g. weights.w_rot=1e-2:1e8"
    );
    let r: ParamRange = " weights.translation = 1e-2 : 10 ".parse().unwrap();
    assert_eq!(
        (r.name.as_str(), r.lo, r.hi),
        ("weights.translation", 1e-2, 10.0)
    );
}

#[test]
fn a_range_fits_its_variable_or_changes_nothing() {
    let params = vec![
        Param::log("weights.translation", 1e-3, 1e2),
        Param::integer("np", 50, 1000),
        Param::linear("tilt.zeta", 1.0, 2.0),
    ];
    let apply = |spec: &str| {
        let mut p = params.clone();
        let r = spec.parse::<ParamRange>().unwrap().apply(&mut p);
        (p, r)
    };
    let refused = |spec: &str| match apply(spec) {
        (p, Err(TuningError::Range { problem, .. })) => {
            assert_eq!(p, params, "{spec} changed the parameters");
            problem
        }
        (_, r) => panic!("{spec}: {r:?}"),
    };
    for spec in [
        "weights.translation=0:1",
        "weights.translation=-1:1",
        "weights.translation=2:1",
    ] {
        assert_eq!(refused(spec), RangeProblem::LogBounds, "{spec}");
    }
    for spec in ["np=0:10", "np=1.5:10", "np=2:10.5", "np=10:10"] {
        assert_eq!(refused(spec), RangeProblem::IntegerBounds, "{spec}");
    }
    for spec in ["tilt.zeta=2:1", "tilt.zeta=1:1"] {
        assert_eq!(refused(spec), RangeProblem::Bounds, "{spec}");
    }
    assert_eq!(
        refused("decay_tau=1:2"),
        RangeProblem::NotTuned(vec![
            "weights.translation".into(),
            "np".into(),
            "tilt.zeta".into()
        ])
    );
    assert!(
        RangeProblem::NotTuned(vec!["a".into(), "b".into()])
            .to_string()
            .ends_with("they are: a, b")
    );
    // Accepted: that variable's bounds only, its scale kept; a linear one may go negative.
    let (p, r) = apply("np=60:70");
    r.unwrap();
    assert_eq!(p[1], Param::integer("np", 60, 70));
    assert_eq!((&p[0], &p[2]), (&params[0], &params[2]));
    let (p, r) = apply("tilt.zeta=-1:0.5");
    r.unwrap();
    assert_eq!(p[2], Param::linear("tilt.zeta", -1.0, 0.5));
    let (p, r) = apply("weights.translation=1e-5:1e8");
    r.unwrap();
    assert!(p[0].log && (p[0].lo, p[0].hi) == (1e-5, 1e8));
}

#[test]
fn a_span_centres_each_range_on_the_base_value() {
    let mut cfg = CueingConfig::default();
    cfg.weights.translation = 0.1;
    cfg.np = 200;
    cfg.decay_tau_w = None;
    let base = Candidate::Mpc(cfg);
    let params = vec![
        Param::log("weights.translation", 1e-3, 1e2),
        Param::linear("decay_tau", 0.0, 10.0),
        Param::integer("np", 50, 1000),
        Param::log("decay_tau_w", 1e-2, 1e2),
    ];
    let mut p = params.clone();
    let tau = base.get("decay_tau").unwrap();
    apply_span(0.5, &base, &mut p).unwrap();
    // Log: half a decade either side, geometric mean the base value.
    assert!(((p[0].lo * p[0].hi).sqrt() / 0.1 - 1.0).abs() < 1e-12);
    assert!((p[0].hi / p[0].lo - 10.0).abs() < 1e-9);
    // Linear: a quarter of the range either side (clipped to the range).
    let (lo, hi) = ((tau - 2.5).max(0.0), (tau + 2.5).min(10.0));
    assert!((p[1].lo - lo).abs() < 1e-12 && (p[1].hi - hi).abs() < 1e-12);
    assert!(p[1].lo <= tau && tau <= p[1].hi);
    // Integer: whole bounds around 200.
    assert_eq!((p[2].lo, p[2].hi), (50.0, 438.0));
    assert!(p[2].integer);
    // Unset optional field: centred on its range's middle (1 on the log scale).
    assert!(((p[3].lo * p[3].hi).sqrt() - 1.0).abs() < 1e-12);
    // A span that is not a positive finite number changes nothing.
    for span in [0.0, -1.0, f64::NAN, f64::INFINITY, -1e300] {
        let mut q = params.clone();
        let e = apply_span(span, &base, &mut q).unwrap_err();
        assert!(matches!(e, TuningError::Span { .. }), "{span}");
        assert_eq!(q, params);
    }
    assert_eq!(
        apply_span(-1e300, &base, &mut params.clone())
            .unwrap_err()
            .to_string(),
        "--span -1e300: must be a positive number (decades for log parameters)"
    );
}

#[test]
fn horizon_bounds_replace_the_ranges_and_are_checked() {
    let params = target_params(Target::Horizons, &mpc()).unwrap();
    let mut p = params.clone();
    HorizonBounds::default().apply(&mut p).unwrap();
    assert_eq!(p, params);
    HorizonBounds {
        np_max: Some(90),
        nc_min: Some(3),
        ..HorizonBounds::default()
    }
    .apply(&mut p)
    .unwrap();
    assert_eq!(
        p,
        [Param::integer("np", 50, 90), Param::integer("nc", 3, 30)]
    );
    // min = max is one value.
    let mut p = params.clone();
    HorizonBounds {
        nc_min: Some(4),
        nc_max: Some(4),
        ..HorizonBounds::default()
    }
    .apply(&mut p)
    .unwrap();
    assert_eq!((p[1].lo, p[1].hi), (4.0, 4.0));
    for (bounds, name, lo, hi) in [
        (
            HorizonBounds {
                np_min: Some(0),
                ..HorizonBounds::default()
            },
            "np",
            0.0,
            1000.0,
        ),
        (
            HorizonBounds {
                nc_min: Some(20),
                nc_max: Some(10),
                ..HorizonBounds::default()
            },
            "nc",
            20.0,
            10.0,
        ),
    ] {
        let e = bounds.apply(&mut params.clone()).unwrap_err();
        let TuningError::IntegerBounds {
            name: n,
            lo: l,
            hi: h,
        } = &e
        else {
            panic!("{e}");
        };
        assert_eq!((n.as_str(), *l, *h), (name, lo, hi));
        assert!(e.to_string().ends_with("(need 1 ≤ min ≤ max)"), "{e}");
    }
    // The check covers every integer variable, however its bounds were set; not the others.
    let mut p = vec![
        Param::integer("order", 0, 3),
        Param::log("weights.translation", 1e-3, 1e2),
    ];
    assert!(HorizonBounds::default().apply(&mut p).is_err());
    let mut p = vec![Param::linear("tilt.zeta", -1.0, 0.5)];
    HorizonBounds::default().apply(&mut p).unwrap();
}

#[test]
fn flags_that_do_not_go_with_the_fidelity_targets_are_refused_in_order() {
    use mca_tuning::error::TargetProblem;
    use mca_tuning::fidelity::space::{HORIZON_BOUNDS, HORIZON_ONLY, check_targets};
    use mca_tuning::study::Method;
    let none = |_: &str| false;
    let problem = |targets: &[Target], method, given: &[&str]| {
        let is_given = |id: &str| given.contains(&id);
        match check_targets(targets, method, &is_given) {
            Ok(()) => None,
            Err(TuningError::Targets(p)) => Some(p),
            Err(e) => panic!("{e}"),
        }
    };
    assert!(check_targets(&[Target::Weights, Target::Predictor], Method::Ga, &none).is_ok());
    assert_eq!(
        problem(&[Target::Weights, Target::PaperHorizons], Method::Ga, &[]),
        Some(TargetProblem::PaperHorizons)
    );
    assert_eq!(
        problem(&[Target::Washout, Target::Weights], Method::Ga, &[]),
        Some(TargetProblem::WashoutWithMpc)
    );
    assert_eq!(
        problem(
            &[Target::Weights, Target::Tilt, Target::Weights],
            Method::Ga,
            &[]
        ),
        Some(TargetProblem::Twice(Target::Weights))
    );
    assert_eq!(
        problem(&[Target::Weights], Method::Tae, &[]),
        Some(TargetProblem::TrialAndError)
    );
    // Every horizon-fitness flag is refused, naming the first target.
    for (id, flag) in HORIZON_ONLY {
        assert_eq!(
            problem(&[Target::Predictor, Target::Weights], Method::Boa, &[id]),
            Some(TargetProblem::HorizonFitness {
                flag,
                target: Target::Predictor
            })
        );
    }
    // The horizon bounds go with --tune horizons only.
    for (id, flag) in HORIZON_BOUNDS {
        assert_eq!(
            problem(&[Target::Weights], Method::Nsga2, &[id]),
            Some(TargetProblem::HorizonBound { flag })
        );
        assert_eq!(problem(&[Target::Horizons], Method::Nsga2, &[id]), None);
    }
    let e = check_targets(&[Target::Washout, Target::Washout], Method::Ga, &none).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--tune washout tunes the classical washout; it cannot be combined with the MPC targets \
         (weights, predictor, horizons)"
    );
}

#[test]
fn the_normalising_washout_is_the_tuned_one_when_asked_and_needed_then() {
    use mca_tuning::fidelity::NormaliseBy;
    use mca_tuning::fidelity::space::normalising_washout;
    let mut tuned = WashoutConfig::default();
    tuned.translational.omega_n *= 0.5;
    assert_eq!(
        normalising_washout(NormaliseBy::Default, Some(&tuned)).unwrap(),
        None
    );
    assert_eq!(
        normalising_washout(NormaliseBy::Default, None).unwrap(),
        None
    );
    for by in [NormaliseBy::Tuned, NormaliseBy::Both] {
        assert_eq!(normalising_washout(by, Some(&tuned)).unwrap(), Some(tuned));
        let e = normalising_washout(by, None).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "--normalise-by {} needs an MPC target and --washout-config FILE (the washout to \
                 normalise by)",
                by.as_str()
            )
        );
    }
}

#[test]
fn the_paper_horizons_refuse_nsga2_and_every_fidelity_flag() {
    use mca_tuning::error::TargetProblem;
    use mca_tuning::fidelity::space::{FIDELITY_ONLY, check_paper_horizons};
    use mca_tuning::study::{Algo, Method};
    let none = |_: &str| false;
    assert_eq!(check_paper_horizons(Method::Ga, &none).unwrap(), Algo::Ga);
    assert_eq!(check_paper_horizons(Method::Boa, &none).unwrap(), Algo::Boa);
    assert_eq!(check_paper_horizons(Method::Tae, &none).unwrap(), Algo::Tae);
    assert!(matches!(
        check_paper_horizons(Method::Nsga2, &none),
        Err(TuningError::Targets(TargetProblem::Nsga2Horizons))
    ));
    for (id, flag) in FIDELITY_ONLY {
        let given = |g: &str| g == id;
        let e = check_paper_horizons(Method::Ga, &given).unwrap_err();
        assert!(
            matches!(e, TuningError::Targets(TargetProblem::FidelityFlag { flag: f }) if f == flag),
            "{e}"
        );
        assert!(
            e.to_string()
                .starts_with(&format!("{flag} applies to the fidelity targets"))
        );
    }
}
