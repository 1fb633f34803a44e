//! The run of `mca omct` (`mca_tuning::omct_run`): the configurations of `--config`, the
//! washout's line, every line measured with its progress, the safety totals and `omct.json`.

use mca_cueing::sixdof::SixDofConfig;
use mca_cueing::{Channel, CueingConfig, SolverKind, WashoutConfig};
use mca_tuning::TuningError;
use mca_tuning::omct::{Omct, OmctSettings, OmctTest};
use mca_tuning::omct_plan::{OmctConfigs, OmctLine};
use mca_tuning::omct_run::{RunOf, Totals, measure, omct_file, washout_line};
use std::path::PathBuf;
use std::sync::Mutex;

/// A file `name` with `text` in a fresh directory of this test process.
fn file(name: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mca-omct-run-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn the_config_file_configures_what_its_kind_configures() {
    let long = CueingConfig {
        np: 123,
        ..CueingConfig::default()
    };
    let lp = file("long.toml", &long.to_toml_string());
    let cf = OmctConfigs::read(Some(&lp), None, vec![Channel::Longitudinal]).unwrap();
    assert_eq!(
        (cf.long_file.as_deref(), cf.six_file.as_deref()),
        (Some(lp.as_path()), None)
    );
    assert_eq!(cf.base.np, 123);
    assert_eq!(
        cf.six.to_toml_string(),
        SixDofConfig::default().to_toml_string()
    );
    // A longitudinal file when the longitudinal channel is not tested.
    let e = OmctConfigs::read(Some(&lp), None, vec![Channel::Yaw]).unwrap_err();
    assert!(matches!(e, TuningError::OmctPlan(_)), "{e}");
    let mut six = SixDofConfig::default();
    six.get_mut(Channel::Longitudinal).np = 321;
    let sp = file("six.toml", &six.to_toml_string());
    let cf = OmctConfigs::read(Some(&sp), Some(SolverKind::Clarabel), vec![Channel::Yaw]).unwrap();
    assert_eq!(
        (cf.long_file.as_deref(), cf.six_file.as_deref()),
        (None, Some(sp.as_path()))
    );
    // The 6-DoF file's longitudinal table is the longitudinal configuration; the solver is
    // every channel's.
    assert_eq!((cf.base.np, cf.base.solver), (321, SolverKind::Clarabel));
    assert!(
        Channel::ALL
            .iter()
            .all(|&c| cf.six.get(c).solver == SolverKind::Clarabel)
    );
    let none = OmctConfigs::read(None, None, vec![Channel::Yaw]).unwrap();
    assert_eq!(
        none.base.to_toml_string(),
        CueingConfig::default().to_toml_string()
    );
}

#[test]
fn a_washout_that_does_not_validate_is_named_as_the_command_names_it() {
    let bad = WashoutConfig {
        scaling: mca_cueing::config::Scaling {
            translational: -1.0,
            ..WashoutConfig::default().scaling
        },
        ..WashoutConfig::default()
    };
    let p = PathBuf::from("w.toml");
    let e = washout_line(&bad, Some(&p), None).unwrap_err();
    assert!(
        matches!(&e, TuningError::Config { context, .. } if context == "--washout-config w.toml"),
        "{e}"
    );
    let e = washout_line(&bad, None, None).unwrap_err();
    assert_eq!(e.to_string(), "the default washout");
    let ok = washout_line(&WashoutConfig::default(), None, None).unwrap();
    assert_eq!(ok.label, "washout");
}

/// Every run of every line is announced once, in order of lines; the totals sum the runs; the
/// file names the lines and the washout only when measured.
#[test]
fn every_line_is_measured_and_its_runs_counted() {
    let six = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let cfg = six.channel(Channel::Yaw).clone();
    let settings = OmctSettings {
        frequencies: vec![1.0, 2.0],
        ..OmctSettings::default()
    };
    let omcts = vec![Omct::new(&cfg, settings).unwrap()];
    let wcfg = WashoutConfig::default();
    let lines = vec![
        OmctLine::mpc(vec![cfg.clone()]).unwrap(),
        washout_line(&wcfg, None, None).unwrap(),
    ];
    let said = Mutex::new(Vec::new());
    let (reports, elapsed) = measure(&omcts, &lines, &|s| said.lock().unwrap().push(s)).unwrap();
    let said = said.into_inner().unwrap();
    let per_line = omcts[0].axes().count() * 2;
    assert_eq!(said.len(), 2 * per_line);
    let washout_started = said
        .iter()
        .filter(|s| s.starts_with("omct: washout: "))
        .count();
    assert_eq!(washout_started, per_line);
    assert!(said.iter().any(|s| s.ends_with(&format!(
        "{}/{} runs started",
        2 * per_line,
        2 * per_line
    ))));
    assert_eq!(reports.len(), 2);
    assert!(reports.iter().all(|m| m.seconds <= elapsed));
    for m in &reports {
        let t = Totals::of(&m.report);
        let samples: usize = m.report.runs.iter().map(|r| r.plan.samples()).sum();
        let infeasible: usize = m.report.runs.iter().map(|r| r.infeasible_steps).sum();
        assert_eq!((t.steps, t.infeasible), (samples, infeasible));
        assert!(t.steps > 0);
        assert_eq!(m.measured().label, m.line.label);
    }
    let cf = OmctConfigs::read(None, None, vec![Channel::Yaw]).unwrap();
    let tests = [OmctTest::ALL
        .into_iter()
        .find(|t| t.channel() == Channel::Yaw)
        .unwrap()];
    let command = ["omct".to_string()];
    let of = RunOf {
        command: &command,
        washout_file: None,
        washout: None,
        elapsed,
        exit_status: 0,
    };
    let json = omct_file(&cf, (&omcts[0], &cfg), (&tests, &reports), &of);
    assert_eq!(json.channels, vec!["yaw"]);
    assert_eq!(json.algorithms.len(), 2);
    assert_eq!(json.algorithms[1].kind, "washout");
    assert_eq!(
        (json.washout_config.as_deref(), json.config.as_deref()),
        (None, None)
    );
    assert!(
        json.six_dof_config.is_some(),
        "the yaw channel is a 6-DoF table"
    );
    let with = RunOf {
        washout: Some(&wcfg),
        ..of
    };
    let json = omct_file(&cf, (&omcts[0], &cfg), (&tests, &reports), &with);
    assert_eq!(json.washout_config, Some(wcfg.to_toml_string()));
}
