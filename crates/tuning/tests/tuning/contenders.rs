//! The algorithms `mca compare` runs (`mca_tuning::contenders`): the defaults, the given files
//! compared once each, the preview of the first MPC, unique labels.

use mca_cueing::{CueingConfig, ReferenceMode, WashoutConfig};
use mca_tuning::TuningError;
use mca_tuning::contenders::{Contender, contenders, unique_labels};
use mca_tuning::fidelity::Candidate;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The contenders of files whose contents are `mpcs` and `washouts` (path → configuration).
fn of(
    mpcs: &[(&str, CueingConfig)],
    washouts: &[(&str, WashoutConfig)],
    preview: bool,
) -> (Result<Vec<Contender>, TuningError>, Vec<String>) {
    let m: HashMap<PathBuf, CueingConfig> = mpcs
        .iter()
        .map(|(p, c)| (PathBuf::from(p), c.clone()))
        .collect();
    let w: HashMap<PathBuf, WashoutConfig> = washouts
        .iter()
        .map(|(p, c)| (PathBuf::from(p), *c))
        .collect();
    let configs: Vec<PathBuf> = mpcs.iter().map(|(p, _)| p.into()).collect();
    let wfiles: Vec<PathBuf> = washouts.iter().map(|(p, _)| p.into()).collect();
    let mut notes = Vec::new();
    let r = contenders(
        (&configs, &wfiles),
        preview,
        &mut |p: &Path| Ok(m[p].clone()),
        &mut |p: &Path| Ok(w[p]),
        &mut |n| notes.push(n),
    );
    (r, notes)
}

fn labels(rows: &[Contender]) -> Vec<&str> {
    rows.iter().map(|r| r.label.as_str()).collect()
}

fn tuned() -> CueingConfig {
    let mut c = CueingConfig::default();
    c.weights.f_hat *= 2.0;
    c
}

#[test]
fn without_files_the_defaults_the_paper_and_the_preview_are_compared() {
    let (rows, notes) = of(&[], &[], true);
    let rows = rows.unwrap();
    assert!(notes.is_empty());
    assert_eq!(
        labels(&rows),
        [
            "MPC default",
            "MPC paper",
            "MPC default, preview (offline)",
            "washout default"
        ]
    );
    assert_eq!(
        rows.iter()
            .map(|r| (r.kind(), r.causal))
            .collect::<Vec<_>>(),
        [
            ("mpc", true),
            ("mpc", true),
            ("mpc", false),
            ("washout", true)
        ]
    );
    let Candidate::Mpc(p) = &rows[2].candidate else {
        panic!("an MPC")
    };
    assert_eq!(p.reference, ReferenceMode::Preview);
    assert_eq!(rows[3].dt(), CueingConfig::default().dt);
    assert!(!rows[2].entrant().causal && rows[2].entrant().mpc);
    let (rows, _) = of(&[], &[], false);
    assert_eq!(
        labels(&rows.unwrap()),
        ["MPC default", "MPC paper", "washout default"]
    );
}

#[test]
fn given_files_are_named_by_their_stems_and_the_preview_is_the_first_mpcs() {
    let mut slow = tuned();
    slow.dt *= 2.0;
    let mut w = WashoutConfig::default();
    w.translational.omega_n *= 2.0;
    let (rows, notes) = of(
        &[("runs/a/best.toml", tuned()), ("runs/b/best.toml", slow)],
        &[("w/best.toml", w)],
        true,
    );
    let rows = rows.unwrap();
    assert!(notes.is_empty());
    assert_eq!(
        labels(&rows),
        [
            "MPC default",
            "MPC paper",
            "MPC a/best",
            "MPC b/best",
            "MPC a/best, preview (offline)",
            "washout default",
            "washout w/best"
        ]
    );
    assert_eq!(rows[3].dt(), 2.0 * CueingConfig::default().dt);
    assert_eq!(rows[2].file.as_deref(), Some(Path::new("runs/a/best.toml")));
    let Candidate::Mpc(p) = &rows[4].candidate else {
        panic!("an MPC")
    };
    assert_eq!(p.weights.f_hat, tuned().weights.f_hat);
}

#[test]
fn a_file_equal_to_an_earlier_contender_is_compared_once() {
    let (rows, notes) = of(
        &[
            ("d.toml", CueingConfig::default()),
            ("t.toml", tuned()),
            ("t2.toml", tuned()),
        ],
        &[("w.toml", WashoutConfig::default())],
        true,
    );
    assert_eq!(
        labels(&rows.unwrap()),
        [
            "MPC default",
            "MPC paper",
            "MPC t",
            // The first file is the default: its preview is named after the default.
            "MPC default, preview (offline)",
            "washout default"
        ]
    );
    assert_eq!(
        notes,
        [
            "note: --config d.toml is the same configuration as `MPC default`: compared once",
            "note: --config t2.toml is the same configuration as `MPC t`: compared once",
            "note: --washout-config w.toml is the same configuration as `washout default`: \
             compared once"
        ]
    );
}

#[test]
fn a_configuration_that_does_not_validate_is_named() {
    let mut bad = CueingConfig::default();
    bad.nc = bad.np + 1;
    let (rows, _) = of(&[("bad.toml", bad)], &[], true);
    let e = rows.unwrap_err();
    let TuningError::Config { context, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(context, "--config bad.toml");
}

#[test]
fn repeated_labels_name_their_file_then_are_numbered() {
    let row = |label: &str, file: Option<&str>| Contender {
        label: label.into(),
        candidate: Candidate::Mpc(CueingConfig::default()),
        causal: true,
        file: file.map(PathBuf::from),
    };
    let mut rows = vec![
        row("MPC x", Some("a/x.toml")),
        row("MPC x", Some("b/x.toml")),
        row("MPC x", None),
        row("MPC x", None),
    ];
    unique_labels(&mut rows);
    assert_eq!(
        labels(&rows),
        ["MPC x", "MPC b/x.toml", "MPC x (2)", "MPC x (3)"]
    );
}
