//! The run of `mca compare` (`mca_tuning::compare_run`): the platform of its flags, the inputs
//! of the 6-DoF comparison, every contender on every drive, the printed summary.

use mca_cueing::Recording;
use mca_cueing::platform_choice::Platform;
use mca_cueing::{Channel, CueingConfig, WashoutConfig};
use mca_tuning::TuningError;
use mca_tuning::compare_run::{platform, run_all, six_inputs, summary};
use mca_tuning::comparison::{RowWins, Standings};
use mca_tuning::contenders::Contender;
use mca_tuning::drive_set::{Drive, Split};
use mca_tuning::fidelity::Candidate;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A fresh directory `name` of this test process holding `files` (name, text).
fn dir(name: &str, files: &[(&str, &str)]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mca-compare-run-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    for (f, text) in files {
        std::fs::write(d.join(f), text).unwrap();
    }
    d
}

#[test]
fn the_drives_of_a_directory_choose_the_platform() {
    let long = dir("long", &[("a.csv", "t,a_x,w_pitch\n0,0,0\n0.01,0,0\n")]);
    let six = dir(
        "six",
        &[("a.csv", "t,a_x\n0,0\n"), ("b.csv", "t,a_x,a_y\n0,0,0\n")],
    );
    let s = |p: &Path| vec![p.display().to_string()];
    assert_eq!(
        platform(&[], &[], &s(&long)).unwrap(),
        Platform::Longitudinal
    );
    assert_eq!(platform(&[], &[], &s(&six)).unwrap(), Platform::SixDof);
    let lap = vec!["builtin".to_string(), "builtin-lap".to_string()];
    assert_eq!(platform(&[], &[], &lap).unwrap(), Platform::SixDof);
    // --channels decides before the drives.
    let one = platform(&[Channel::Longitudinal], &[], &s(&six)).unwrap();
    assert_eq!(one, Platform::Longitudinal);
    let e = platform(&[], &[], &["/nonexistent/d.csv".to_string()]).unwrap_err();
    assert!(matches!(e, TuningError::ScenarioFlag { .. }), "{e}");
    assert!(
        e.to_string().starts_with("--scenario /nonexistent/d.csv: "),
        "{e}"
    );
}

#[test]
fn the_six_dof_comparison_takes_one_drive_one_config_and_one_washout() {
    let none: &[PathBuf] = &[];
    let (drive, c, w) = six_inputs(&[], none, none).unwrap();
    assert_eq!((drive.as_str(), c, w), ("builtin-lap", None, None));
    let one = [PathBuf::from("c.toml")];
    let (_, c, _) = six_inputs(&["x.csv".into()], &one, none).unwrap();
    assert_eq!(c, Some(PathBuf::from("c.toml")));
    let text = |r: Result<_, TuningError>| r.map(|_| ()).unwrap_err().to_string();
    let two = ["builtin".to_string(), "builtin-lap".to_string()];
    assert_eq!(
        text(six_inputs(&two, none, none)),
        "the 6-DoF comparison runs one drive (--scenario builtin-lap|builtin|FILE), got \
         builtin, builtin-lap"
    );
    let d = dir("one", &[]);
    let e = text(six_inputs(&[d.display().to_string()], none, none));
    assert!(e.ends_with("is a directory"), "{e}");
    let w2 = [PathBuf::from("a.toml"), PathBuf::from("b.toml")];
    assert!(text(six_inputs(&[], none, &w2)).contains("at most one --config"));
}

/// Each contender runs on each drive at its own sample time, in drive-then-row order, and its
/// cell is what its own run gives.
#[test]
fn every_contender_runs_on_every_drive() {
    let row = |label: &str, candidate| Contender {
        label: label.into(),
        candidate,
        causal: true,
        file: None,
    };
    let slow = CueingConfig {
        dt: 0.02,
        np: 30,
        nc: 3,
        ..CueingConfig::default()
    };
    let rows = [
        row("w", Candidate::washout(WashoutConfig::default())),
        row("w2", Candidate::Mpc(slow)),
    ];
    let mut by_dt = BTreeMap::new();
    for r in &rows {
        let dt = r.dt();
        let drives = [120, 80]
            .map(|n| Drive {
                scenario: Recording::builtin(dt)
                    .unwrap()
                    .channel(Channel::Longitudinal)
                    .unwrap()
                    .truncated(n)
                    .unwrap(),
                path: None,
                split: Split::Builtin,
            })
            .to_vec();
        by_dt.insert(dt.to_bits(), drives);
    }
    assert_eq!(by_dt.len(), 2, "two sample times");
    let (mut progress, mut runs) = (Vec::new(), Vec::new());
    let cells = run_all(
        &rows,
        &by_dt,
        2,
        &mut |p| progress.push(p),
        &mut |who, m, n| runs.push((who.to_string(), m.rmse_f_hat, n)),
    )
    .unwrap();
    assert_eq!(progress.len(), 4);
    assert!(
        progress[0].starts_with("compare: run 1/4: w on builtin (120 samples)"),
        "{progress:?}"
    );
    assert!(
        progress[3].starts_with("compare: run 4/4: w2 on builtin (80 samples)"),
        "{progress:?}"
    );
    assert_eq!(cells.len(), 2);
    for (di, line) in cells.iter().enumerate() {
        assert_eq!(line.len(), 2);
        for (ri, r) in rows.iter().enumerate() {
            let drive = &by_dt[&r.dt().to_bits()][di].scenario;
            let m = r.candidate.run(drive).unwrap();
            assert_eq!(line[ri].row, r.label);
            assert_eq!(line[ri].rmse_f_hat, m.rmse_f_hat);
            assert_eq!(
                runs[di * 2 + ri],
                (
                    format!("compare: {} on builtin", r.label),
                    m.rmse_f_hat,
                    drive.len()
                )
            );
        }
    }
}

#[test]
fn a_failed_run_names_the_contender_and_the_drive() {
    let bad = Contender {
        label: "mpc bad".into(),
        candidate: Candidate::Mpc(CueingConfig {
            nc: 0,
            ..CueingConfig::default()
        }),
        causal: true,
        file: None,
    };
    let dt = bad.dt();
    let drive = Drive {
        scenario: Recording::builtin(dt)
            .unwrap()
            .channel(Channel::Longitudinal)
            .unwrap()
            .truncated(50)
            .unwrap(),
        path: None,
        split: Split::Builtin,
    };
    let by_dt = BTreeMap::from([(dt.to_bits(), vec![drive])]);
    let e = run_all(&[bad], &by_dt, 1, &mut |_| {}, &mut |_, _, _| {}).unwrap_err();
    assert!(matches!(e, TuningError::CompareRun { .. }), "{e}");
    assert_eq!(e.to_string(), "mpc bad on drive builtin");
}

#[test]
fn the_summary_counts_wins_on_the_validation_drives_else_on_all() {
    let standings = Standings {
        wins: vec![RowWins {
            row: "MPC default".into(),
            validation_rmse_f: 1,
            validation_rmse_w: 2,
            all_rmse_f: 3,
            all_rmse_w: 4,
        }],
        pairs: Vec::new(),
    };
    let out = Path::new("out");
    let v = summary(out, 3, (5, 2), &standings);
    let lines: Vec<&str> = v.lines().collect();
    assert_eq!(
        lines[0],
        "compared 3 algorithms on 5 drives (2 validation) → out/compare.md"
    );
    assert!(lines[1].ends_with("lowest f̂ RMSE on 1/2 validation drives, lowest ω̂ RMSE on 2/2"));
    let all = summary(out, 3, (5, 0), &standings);
    assert!(all.contains("on 3/5 drives (none is a validation drive), lowest ω̂ RMSE on 4/5\n"));
    assert_eq!(all.lines().count(), 2);
}
