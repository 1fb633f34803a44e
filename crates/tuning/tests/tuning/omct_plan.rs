//! The plan of `mca omct` (`mca_tuning::omct_plan`): which algorithm is measured on which
//! channel with which configuration (the lines of a box and of a `limits = "legs"`
//! configuration, their labels), a line's measurement is its channels' measurements merged,
//! and the cost estimate adds up run by run.

use mca_cueing::sixdof::{GeometryPreset, LimitsMode, SixDofConfig};
use mca_cueing::{Channel, CueingConfig, WashoutConfig};
use mca_tuning::TuningError;
use mca_tuning::omct::{Omct, OmctReport, OmctSettings};
use mca_tuning::omct_plan::{self, OmctLine, OmctSubject};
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
        lat.limits().x_max,
        boxed.channel(Channel::Lateral).limits().x_max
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
