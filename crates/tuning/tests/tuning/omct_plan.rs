//! The plan of `mca omct` (`mca_tuning::omct_plan`): which algorithm is measured on which
//! channel with which configuration (the lines of a box and of a `limits = "legs"`
//! configuration, their labels), a line's measurement is its channels' measurements merged,
//! and the cost estimate adds up run by run.

use mca_cueing::sixdof::{GeometryPreset, LimitsMode, SixDofConfig};
use mca_cueing::{Channel, CueingConfig, ReferenceMode, SolverKind, WashoutConfig};
use mca_tuning::TuningError;
use mca_tuning::error::OmctProblem;
use mca_tuning::omct::{Omct, OmctReport, OmctSettings};
use mca_tuning::omct_plan::{self, OmctConfigs, OmctLine, OmctSubject};
use std::sync::atomic::{AtomicUsize, Ordering};

fn one_frequency() -> OmctSettings {
    OmctSettings {
        frequencies: vec![1.0],
        ..OmctSettings::default()
    }
}

#[test]
fn legs_lines_measure_the_platform_beside_its_box_default() {
    let cfg =
        SixDofConfig::for_platform(GeometryPreset::Midsize, LimitsMode::Legs).with_horizons(60, 3);
    let six = cfg.validate().unwrap();
    let boxed = omct_plan::legs_box_default(&cfg, (60, 3));
    assert_eq!(boxed.limits, LimitsMode::Box);
    assert_eq!(boxed.platform, cfg.platform);
    for c in Channel::ALL {
        let (b, l) = (boxed.get(c), cfg.get(c));
        assert_eq!((b.np, b.nc, b.solver), (60, 3, l.solver), "{c}");
    }
    let boxed = boxed.validate().unwrap();
    let channels = [Channel::Lateral, Channel::Yaw];
    let [legs, bx] = OmctLine::legs(&six, &boxed, &channels);
    let r = |v: &mca_cueing::sixdof::ValidatedSixDof| {
        v.channel(Channel::Longitudinal).reference().as_str()
    };
    assert_eq!(legs.label, format!("mpc6 legs 60x3 ({})", r(&six)));
    assert_eq!(bx.label, format!("mpc box 60x3 ({})", r(&boxed)));
    assert!(matches!(legs.subject, OmctSubject::LegsMpc(..)));
    assert!(matches!(bx.subject, OmctSubject::Mpc(_)));
    for line in [&legs, &bx] {
        let of: Vec<_> = line
            .mpc_configs()
            .unwrap()
            .iter()
            .map(|c| c.channel())
            .collect();
        assert_eq!(of, channels, "{}", line.label);
    }
    // The box line's limits are the box default's, not the legs configuration's.
    let lat = &bx.mpc_configs().unwrap()[0];
    assert_eq!(
        lat.limits().translation_max,
        boxed.channel(Channel::Lateral).limits().translation_max
    );
    let w = WashoutConfig::default().validate().unwrap();
    let wl = OmctLine::washout(w, Some(six));
    assert_eq!(wl.label, "washout6 legs");
    assert!(wl.mpc_configs().is_none());
    assert_eq!(OmctLine::washout(w, None).label, "washout");
}

#[test]
fn an_mpc_line_is_labelled_by_its_first_channel() {
    let c = CueingConfig {
        np: 80,
        nc: 4,
        ..CueingConfig::default()
    };
    let v = c.validate().unwrap();
    let line = OmctLine::mpc(vec![v.clone()]).unwrap();
    assert_eq!(line.label, format!("mpc 80x4 ({})", v.reference().as_str()));
    let e = OmctLine::mpc(Vec::new()).unwrap_err();
    assert!(
        matches!(
            &e,
            TuningError::InvalidOmctSetting {
                field: "channels",
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn a_line_measures_each_channel_and_merges() {
    let six = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let cfgs: Vec<_> = [Channel::Longitudinal, Channel::Vertical]
        .iter()
        .map(|&c| six.channel(c).clone())
        .collect();
    let omcts: Vec<Omct> = cfgs
        .iter()
        .map(|c| Omct::new(c, one_frequency()).unwrap())
        .collect();
    let line = OmctLine::mpc(cfgs.clone()).unwrap();
    let runs = AtomicUsize::new(0);
    let report = line
        .measure(&omcts, || {
            runs.fetch_add(1, Ordering::Relaxed);
        })
        .unwrap();
    let expected = OmctReport::merge(
        omcts
            .iter()
            .zip(&cfgs)
            .map(|(o, c)| o.measure_mpc(c, || ()).unwrap())
            .collect(),
    )
    .unwrap();
    assert_eq!(report, expected);
    let axes: usize = omcts.iter().map(|o| o.axes().count()).sum();
    assert_eq!(runs.into_inner(), axes);
    assert_eq!(
        report.channels(),
        [Channel::Longitudinal, Channel::Vertical]
    );
    // An MPC line without a configuration for every OMCT is an error, not a panic.
    let short = OmctLine::mpc(cfgs[..1].to_vec()).unwrap();
    let e = short.measure(&omcts, || ()).unwrap_err();
    assert!(matches!(e, TuningError::InvalidOmctSetting { .. }), "{e:?}");
}

#[test]
fn the_estimate_adds_up_run_by_run() {
    let six = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let omcts: Vec<Omct> = [Channel::Longitudinal, Channel::Lateral]
        .iter()
        .map(|&c| Omct::new(six.channel(c), OmctSettings::default()).unwrap())
        .collect();
    let mpc = OmctLine::mpc(
        omcts
            .iter()
            .map(|o| six.channel(o.channel()).clone())
            .collect(),
    )
    .unwrap();
    let wo = OmctLine::washout(WashoutConfig::default().validate().unwrap(), None);
    let both = omct_plan::estimate(&omcts, &[mpc.clone(), wo.clone()], 1);
    let (m, w) = (
        omct_plan::estimate(&omcts, std::slice::from_ref(&mpc), 1),
        omct_plan::estimate(&omcts, std::slice::from_ref(&wo), 1),
    );
    assert!((both.seconds - (m.seconds + w.seconds)).abs() <= 1e-12 * both.seconds);
    assert_eq!(both.steps, m.steps + w.steps);
    assert_eq!(w.steps, 0.0);
    assert_eq!(both.bytes, m.bytes.max(w.bytes));
    // 2 axes on each of the 2 channels × 12 frequencies.
    assert!(
        both.detail.starts_with("2 algorithm(s) × 48 runs"),
        "{}",
        both.detail
    );
    let two = omct_plan::estimate(&omcts, std::slice::from_ref(&mpc), 2);
    assert!((2.0 * two.seconds - m.seconds).abs() <= 1e-12 * m.seconds);
}

#[test]
fn the_channels_tested_are_sorted_all_by_default_and_each_once() {
    assert_eq!(omct_plan::channels(&[]).unwrap(), Channel::ALL.to_vec());
    assert_eq!(
        omct_plan::channels(&[Channel::Yaw, Channel::Longitudinal]).unwrap(),
        vec![Channel::Longitudinal, Channel::Yaw]
    );
    let e = omct_plan::channels(&[Channel::Yaw, Channel::Lateral, Channel::Yaw]).unwrap_err();
    assert!(matches!(
        e,
        TuningError::OmctPlan(OmctProblem::ChannelTwice(Channel::Yaw))
    ));
    assert_eq!(e.to_string(), "--channels yaw is given twice");
}

#[test]
fn the_omcts_of_the_loops_share_one_sample_time() {
    let six = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let loops: Vec<_> = [Channel::Longitudinal, Channel::Vertical]
        .map(|c| six.channel(c).clone())
        .to_vec();
    let omcts = omct_plan::omcts(&loops, &one_frequency()).unwrap();
    assert_eq!(omcts.len(), 2);
    let mut slow = CueingConfig::default();
    (slow.np, slow.nc) = (60, 3);
    slow.dt *= 2.0;
    let mixed = vec![
        slow.validate().unwrap(),
        six.channel(Channel::Vertical).clone(),
    ];
    let Err(e) = omct_plan::omcts(&mixed, &one_frequency()) else {
        panic!("different sample times are refused")
    };
    let TuningError::OmctPlan(OmctProblem::DtMismatch {
        channel,
        dt,
        first,
        first_dt,
    }) = e
    else {
        panic!("{e}")
    };
    assert_eq!((channel, first), (Channel::Vertical, Channel::Longitudinal));
    assert_eq!((dt, first_dt), (mixed[1].dt(), mixed[0].dt()));
}

/// The configurations of the default files, with `long` as the longitudinal one (given as a
/// file when `file`).
fn configs(long: CueingConfig, file: bool, channels: &[Channel]) -> OmctConfigs {
    let six = SixDofConfig::default().with_horizons(60, 3);
    let long_file = file.then(|| std::path::PathBuf::from("long.toml"));
    OmctConfigs::new((None, six), (long_file, long), None, channels.to_vec())
}

fn small() -> CueingConfig {
    let mut c = CueingConfig::default();
    (c.np, c.nc) = (40, 2);
    c
}

#[test]
fn the_loops_take_the_longitudinal_file_for_its_channel_and_the_six_dof_tables_else() {
    let cf = configs(small(), true, &[Channel::Longitudinal, Channel::Lateral]);
    assert!(cf.longitudinal() && cf.six_dof_wanted() && !cf.legs());
    let loops = cf.loops().unwrap();
    assert_eq!(loops.len(), 2);
    assert_eq!(
        (loops[0].channel(), loops[0].np()),
        (Channel::Longitudinal, 40)
    );
    assert_eq!((loops[1].channel(), loops[1].np()), (Channel::Lateral, 60));
    let only = configs(small(), true, &[Channel::Longitudinal]);
    assert!(!only.six_dof_wanted());
    // A longitudinal file with channels that leave its channel out is refused.
    assert!(OmctConfigs::check_long_file(true, &[Channel::Longitudinal]).is_ok());
    assert!(OmctConfigs::check_long_file(false, &[Channel::Yaw]).is_ok());
    let e = OmctConfigs::check_long_file(true, &[Channel::Yaw]).unwrap_err();
    assert!(matches!(
        e,
        TuningError::OmctPlan(OmctProblem::LongitudinalLeftOut)
    ));
    // A configuration that does not validate is named.
    let mut bad = small();
    bad.nc = 50;
    let e = configs(bad.clone(), true, &[Channel::Longitudinal])
        .loops()
        .unwrap_err();
    let TuningError::Config { context, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(context, "--config long.toml");
    let e = configs(bad, false, &[Channel::Longitudinal])
        .loops()
        .unwrap_err();
    assert_eq!(e.to_string(), "the default configuration");
}

#[test]
fn the_solver_is_set_on_every_channel() {
    let six = SixDofConfig::default();
    let cf = OmctConfigs::new(
        (None, six),
        (None, CueingConfig::default()),
        Some(SolverKind::Clarabel),
        Channel::ALL.to_vec(),
    );
    assert_eq!(cf.base.solver, SolverKind::Clarabel);
    for c in Channel::ALL {
        assert_eq!(cf.six.get(c).solver, SolverKind::Clarabel, "{c}");
    }
}

#[test]
fn mpc_lines_follow_the_references_and_say_what_a_reference_turns_off() {
    let mut long = small();
    long.transient_hz = Some(0.5);
    let cf = configs(long, true, &[Channel::Longitudinal, Channel::Yaw]);
    let loops = cf.loops().unwrap();
    let mut notes = Vec::new();
    let own = cf.mpc_lines(&[], &loops, &mut |n| notes.push(n)).unwrap();
    assert_eq!(own.len(), 1);
    assert_eq!(
        own[0].label,
        format!("mpc 40x2 ({})", loops[0].reference().as_str())
    );
    let refs = [ReferenceMode::Constant, ReferenceMode::Vehicle];
    let two = cf.mpc_lines(&refs, &loops, &mut |n| notes.push(n)).unwrap();
    assert_eq!(
        two.iter().map(|l| l.label.as_str()).collect::<Vec<_>>(),
        ["mpc 40x2 (constant)", "mpc 40x2 (vehicle)"]
    );
    for line in &two {
        let cfgs = line.mpc_configs().unwrap();
        assert_eq!(cfgs.len(), 2);
        assert_eq!(cfgs[0].reference(), cfgs[1].reference());
    }
    // Neither reference defines the longitudinal transient split: one note per reference,
    // naming the channel (the yaw channel's default defines nothing they turn off).
    assert_eq!(notes.len(), 2, "{notes:?}");
    for (n, r) in notes.iter().zip(refs) {
        let head = format!(
            "note: --reference {}: turned off (not defined for this reference mode): longitudinal: ",
            r.as_str()
        );
        assert!(n.starts_with(&head) && n.contains("transient_hz"), "{n}");
    }
    let e = cf
        .mpc_lines(
            &[ReferenceMode::Vehicle, ReferenceMode::Vehicle],
            &loops,
            &mut |_| {},
        )
        .unwrap_err();
    assert_eq!(e.to_string(), "--reference vehicle is given twice");
}

#[test]
fn a_legs_configuration_is_a_six_dof_file_with_leg_limits() {
    let legs =
        SixDofConfig::for_platform(GeometryPreset::Midsize, LimitsMode::Legs).with_horizons(60, 3);
    let without_file = OmctConfigs::new(
        (None, legs.clone()),
        (None, CueingConfig::default()),
        None,
        vec![Channel::Longitudinal],
    );
    assert!(!without_file.legs());
    let cf = OmctConfigs::new(
        (Some("legs.toml".into()), legs),
        (None, CueingConfig::default()),
        None,
        vec![Channel::Longitudinal, Channel::Vertical],
    );
    assert!(cf.legs() && cf.six_dof_wanted());
    let (lines, six) = cf.legs_lines().unwrap();
    assert_eq!(lines.len(), 2);
    assert_eq!(six.channel(Channel::Longitudinal).np(), 60);
    // With legs, the longitudinal loop is the 6-DoF configuration's, not the longitudinal file's.
    assert_eq!(cf.loops().unwrap()[0].np(), 60);
}

#[test]
fn the_algorithms_refuse_the_flags_of_an_algorithm_not_measured() {
    use mca_tuning::omct_plan::OmctAlgorithms::{Both, Mpc, Washout};
    assert_eq!(
        [Mpc, Washout, Both].map(|a| (a.mpc(), a.washout())),
        [(true, false), (false, true), (true, true)]
    );
    for a in [Mpc, Washout, Both] {
        // With nothing extra every choice is fine; each extra flag needs its algorithm.
        a.check(0, false).unwrap();
        assert_eq!(a.check(2, false).is_ok(), a.mpc());
        assert_eq!(a.check(0, true).is_ok(), a.washout());
    }
    let e = Washout.check(1, false).unwrap_err();
    assert!(
        matches!(e, TuningError::OmctPlan(OmctProblem::ReferenceWithoutMpc)),
        "{e}"
    );
    assert_eq!(
        e.to_string(),
        "--reference applies to the MPC; it is not used with --algorithm washout"
    );
    let e = Mpc.check(0, true).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--washout-config is not used with --algorithm mpc"
    );
}
