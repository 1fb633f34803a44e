//! The runs of `mca simulate` and `mca compare --channels all` (`mca_cueing::simulate_runs`):
//! which washout a run takes, the flags a run refuses, what a 6-DoF run needed to stay safe.

use mca_cueing::recording::lap::lap_len;
use mca_cueing::simulate_runs::{
    check_washout_flag, longitudinal_washout, refuse_longitudinal_flags, simulate_six_dof_files,
    six_dof_safety, six_dof_washout,
};
use mca_cueing::sixdof::build_config;
use mca_cueing::sixdof_bench::run_washout;
use mca_cueing::status::{Safety, parts_status, worst};
use mca_cueing::{AlgorithmKind, Channel, CueingError, Recording, WashoutConfig};
use std::path::PathBuf;

/// A file `name` in a fresh temporary directory of this test, holding `text`.
fn file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mca-sim-runs-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write the file");
    p
}

#[test]
fn flags_a_run_refuses() {
    let e = check_washout_flag(true, AlgorithmKind::Mpc).unwrap_err();
    assert!(matches!(e, CueingError::WashoutConfigUnused), "{e}");
    assert!(check_washout_flag(true, AlgorithmKind::Washout).is_ok());
    assert!(check_washout_flag(false, AlgorithmKind::Mpc).is_ok());
    for (solver, reference, flag) in [
        (true, false, "--solver"),
        (false, true, "--reference"),
        (true, true, "--solver"),
    ] {
        let e = refuse_longitudinal_flags(solver, reference).unwrap_err();
        assert!(
            e.to_string().starts_with(&format!("{flag} sets the ")),
            "{e}"
        );
        assert!(matches!(e, CueingError::LongitudinalOnlyFlag { flag: f } if f == flag));
    }
    assert!(refuse_longitudinal_flags(false, false).is_ok());
}

/// The one-channel washout: the file's whatever the algorithm (the flag check refuses the
/// combination), the default for the washout, none for the MPC.
#[test]
fn the_washout_of_a_one_channel_run() {
    let mut w = WashoutConfig::default();
    w.tilt.rate_max = 0.05;
    let p = file("w.toml", &w.to_toml_string());
    for algorithm in [AlgorithmKind::Mpc, AlgorithmKind::Washout] {
        let got = longitudinal_washout(Some(&p), algorithm).unwrap().unwrap();
        assert_eq!(got.config().tilt.rate_max, 0.05);
    }
    let dflt = longitudinal_washout(None, AlgorithmKind::Washout).unwrap();
    assert_eq!(*dflt.unwrap().config(), WashoutConfig::default());
    assert!(
        longitudinal_washout(None, AlgorithmKind::Mpc)
            .unwrap()
            .is_none()
    );
}

/// The 6-DoF washout: an invalid one is named (the flag and file, or the default) with its
/// field in the source; one whose scaling is not the channels' is refused.
#[test]
fn the_washout_of_a_six_dof_run_is_named_when_refused() {
    let cfg = build_config(None, None, None).unwrap();
    assert_eq!(
        six_dof_washout(None, &cfg).unwrap(),
        WashoutConfig::default()
    );
    let mut bad = WashoutConfig::default();
    bad.translational.order = 5;
    let p = file("bad.toml", &bad.to_toml_string());
    let e = six_dof_washout(Some(&p), &cfg).unwrap_err();
    let CueingError::WashoutInvalid { washout, source } = &e else {
        panic!("{e}");
    };
    assert_eq!(washout, &format!("--washout-config {}", p.display()));
    assert!(
        source.to_string().contains("translational.order"),
        "{source}"
    );
    let mut scaled = WashoutConfig::default();
    scaled.scaling.translational *= 2.0;
    let p = file("scaled.toml", &scaled.to_toml_string());
    let e = six_dof_washout(Some(&p), &cfg).unwrap_err();
    assert!(matches!(e, CueingError::WashoutScaling { .. }), "{e}");
}

/// A 6-DoF run's safety: one part per channel (its metrics) and the pose checks' part (the
/// run's box and leg counts); the report's status is the worst part's.
#[test]
fn six_dof_safety_has_a_part_per_channel_and_the_pose() {
    let cfg = build_config(None, None, None).unwrap();
    let lap = Recording::builtin_lap(cfg.dt())
        .unwrap()
        .truncated(600)
        .unwrap();
    let (run, _) = run_washout(&cfg, &WashoutConfig::default(), &lap).unwrap();
    let parts = six_dof_safety(&run);
    assert_eq!(parts.len(), Channel::ALL.len() + 1);
    for (c, (label, s)) in Channel::ALL.iter().zip(&parts) {
        assert_eq!(label, &format!("{c} channel"));
        assert_eq!(*s, Safety::of(run.metrics(*c)));
    }
    let (label, pose) = &parts[4];
    assert_eq!(label, "pose");
    assert_eq!(
        (pose.workspace, pose.legs),
        (run.cartesian_violations, run.leg_violations)
    );
    assert_eq!(
        (pose.infeasible, pose.envelope, pose.implausible),
        (0, 0, 0)
    );
    let expect = parts.iter().map(|(_, s)| s.status()).fold(0, worst);
    assert_eq!(parts_status(&parts), expect);
    assert!(lap.len() < lap_len(cfg.dt()));
}

#[test]
fn simulate_six_dof_writes_a_file_set_per_channel() {
    let files = simulate_six_dof_files();
    let mut unique = files.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), files.len());
    for c in Channel::ALL {
        for f in [format!("trajectory-{c}.csv"), format!("sensations-{c}.svg")] {
            assert!(files.contains(&f), "{f}");
        }
    }
    assert!(files.iter().any(|f| f == "pose.csv") && files.iter().any(|f| f == "metrics.json"));
    assert_eq!(files.len(), 2 * Channel::ALL.len() + 2);
}
