//! `mca_tuning::results`: the output directory once opened (earlier results removed at the
//! first write, the resumed ledger, the closing warnings); the set-up of a horizon tuning
//! (`horizon_tuning::single_scenario`, `parse_max_bound`, `StudySettings::from_budget`) and its
//! state files.

use mca_cueing::CueingConfig;
use mca_cueing::{Channel, Recording};
use mca_metaheuristics::EvalCache;
use mca_tuning::TuningError;
use mca_tuning::error::ResumeProblem;
use mca_tuning::horizon_runs::Study;
use mca_tuning::horizon_tuning;
use mca_tuning::ledger::{FailedRun, HorizonLedger, Outcome};
use mca_tuning::results::{
    ResultDir, failed_runs_warning, implausible_warning, pretty_json, resumed,
};
use mca_tuning::resume::{self, Opening};
use mca_tuning::study::{Algo, RunRecord, StudySettings};
use mca_tuning::tuning::{HorizonProblem, TuningSettings};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mca-results-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn record(algo: Algo, run: usize, fitness: f64) -> RunRecord {
    RunRecord {
        algo,
        run,
        seed: run as u64,
        np: 40 + run,
        nc: 3,
        fitness,
        j_mca: fitness - 0.5,
        j_com: 5.0,
        evaluations: 6,
        cache_hits: 2,
        rejections: 0,
        iterations: 2,
        seconds: 0.5,
        convergence: Vec::new(),
    }
}

fn failed(algo: Algo, run: usize) -> FailedRun {
    FailedRun {
        algo,
        run,
        seed: 9,
        evaluations: 1,
        cache_hits: 0,
        seconds: 0.1,
        reason: "no feasible candidate".into(),
    }
}

/// The earlier results go at the first write, files and directories alike, once; one already
/// gone is no error; one that cannot be removed is named.
#[test]
fn earlier_results_are_removed_once_and_a_failure_is_named() {
    let d = temp("stale");
    std::fs::write(d.join("runs.csv"), "x").unwrap();
    std::fs::create_dir_all(d.join("front")).unwrap();
    std::fs::write(d.join("front/000.toml"), "x").unwrap();
    let stale = vec![d.join("runs.csv"), d.join("front"), d.join("gone.csv")];
    let mut r = ResultDir::new(&d, stale);
    assert_eq!(r.path("best.json").unwrap(), d.join("best.json"));
    assert!(!d.join("runs.csv").exists() && !d.join("front").exists());
    assert!(r.stale().is_empty());
    // A new file of the same name is not removed by a later write.
    std::fs::write(d.join("runs.csv"), "new").unwrap();
    r.path("convergence.csv").unwrap();
    assert!(d.join("runs.csv").exists());

    // A path under a regular file cannot be removed (not a directory): named, kept to do.
    let bad = d.join("runs.csv").join("child");
    let mut r = ResultDir::new(&d, vec![bad.clone()]);
    match r.clear_stale() {
        Err(e @ TuningError::RemoveResult { .. }) => {
            assert_eq!(
                e.to_string(),
                format!("cannot remove the earlier result {}", bad.display())
            );
            assert!(std::error::Error::source(&e).is_some());
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(r.stale(), [bad]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_opening_says_a_resume_of_nothing_and_splits_into_the_directory_and_the_state() {
    let d = Path::new("results/t");
    let fresh = Opening::Fresh { resume_asked: true };
    assert_eq!(
        fresh.note(d).unwrap(),
        "--resume: results/t holds no earlier results; starting from the first run"
    );
    assert_eq!(
        Opening::Fresh {
            resume_asked: false
        }
        .note(d),
        None
    );
    let (dir, state) = fresh.into_parts(d).unwrap();
    assert_eq!((dir.dir(), dir.stale(), state), (d, &[][..], None));

    let old = vec!["runs.csv".to_string()];
    let refused = Opening::Refuse { old: old.clone() };
    assert_eq!(refused.note(d), None);
    assert_eq!(refused.into_parts(d).unwrap_err(), old);

    let stale = vec![d.join("runs.csv")];
    let (dir, state) = Opening::Replace {
        stale: stale.clone(),
    }
    .into_parts(d)
    .unwrap();
    assert_eq!((dir.stale(), state), (stale.as_slice(), None));

    let v = serde_json::json!({"runs": []});
    let (dir, state) = Opening::Resume {
        path: d.join("best.json"),
        state: v.clone(),
        stale: stale.clone(),
    }
    .into_parts(d)
    .unwrap();
    assert_eq!(dir.stale(), stale.as_slice());
    assert_eq!(state, Some((d.join("best.json"), v)));
}

/// The resumed ledger holds the recorded runs and says how many; records that do not parse
/// name the directory; without a state file the ledger is empty and nothing is said.
#[test]
fn a_resumed_ledger_is_read_back_and_announced() {
    let d = Path::new("out");
    let (empty, line) = resumed(d, None, resume::horizon_ledger).unwrap();
    assert!(empty.outcomes().is_empty() && line.is_none());

    let state = serde_json::json!({
        "runs": [record(Algo::Ga, 0, 3.0), record(Algo::Ga, 2, 2.0)],
        "failed": [failed(Algo::Ga, 1)],
    });
    let s = (d.join("best.json"), state);
    let (l, line) = resumed(d, Some(&s), resume::horizon_ledger).unwrap();
    assert_eq!((l.done().count(), l.failed().count()), (2, 1));
    assert!(l.has((Algo::Ga, 1)) && !l.has((Algo::Ga, 3)));
    assert_eq!(
        line.unwrap(),
        "--resume: 2 completed and 1 failed runs recorded in out"
    );

    let bad = (
        d.join("best.json"),
        serde_json::json!({"runs": [{"algo": "ga"}]}),
    );
    match resumed(d, Some(&bad), resume::horizon_ledger) {
        Err(TuningError::Resume { dir, problem }) => {
            assert_eq!(dir, "out");
            assert!(matches!(
                problem,
                ResumeProblem::BadRecords { field: "runs", .. }
            ));
        }
        other => panic!("{other:?}"),
    }
}

/// The message of a directory that cannot be resumed ends with what to do about it.
#[test]
fn a_resume_error_says_what_to_do() {
    let e = TuningError::Resume {
        dir: "out".into(),
        problem: ResumeProblem::OtherSettings(vec!["seed: recorded 1, now 2".into()]),
    };
    assert_eq!(
        e.to_string(),
        "cannot resume out: its runs were made with other settings (seed: recorded 1, now 2); \
         use the same settings, --force to replace them, or another directory"
    );
}

#[test]
fn the_closing_warnings_name_each_failed_run_and_each_implausible_drive() {
    assert_eq!(failed_runs_warning(&[], 4, 3), None);
    let which = ["ga run 1".to_string(), "boa run 3".to_string()];
    assert_eq!(
        failed_runs_warning(&which, 4, 3).unwrap(),
        "warning: 2 of 4 runs failed (ga run 1, boa run 3); their reasons are in runs.csv \
         (exit status 3)"
    );
    let drives = [
        ("a".to_string(), 0, 100),
        ("b".to_string(), 7, 200),
        ("c".to_string(), 1, 50),
    ];
    assert_eq!(implausible_warning(&drives[..1], 5), None);
    let w = implausible_warning(&drives, 5).unwrap();
    assert!(
        w.starts_with("warning: tune: implausible vehicle samples"),
        "{w}"
    );
    assert!(
        w.ends_with("(b: 7 of 200, c: 1 of 50; exit status 5)"),
        "{w}"
    );
}

/// `best.json`'s text has its keys sorted whatever the struct's field order.
#[test]
fn pretty_json_sorts_the_keys() {
    #[derive(serde::Serialize)]
    struct Report {
        zeta: u32,
        alpha: Vec<u32>,
    }
    let text = pretty_json(
        "best.json",
        &Report {
            zeta: 1,
            alpha: vec![2],
        },
    )
    .unwrap();
    let text = String::from_utf8(text).unwrap();
    assert!(text.find("\"alpha\"").unwrap() < text.find("\"zeta\"").unwrap());
    let back: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(back, serde_json::json!({"alpha": [2], "zeta": 1}));
}

#[test]
fn the_budget_takes_the_papers_values_where_not_given_and_refuses_zero_runs() {
    let s = StudySettings::from_budget(None, Some(3), 7, 2).unwrap();
    assert_eq!(
        s,
        StudySettings {
            runs: 2,
            population: StudySettings::paper().population,
            iterations: 3,
            base_seed: 7,
        }
    );
    let e = StudySettings::from_budget(None, None, 1, 0).unwrap_err();
    assert!(matches!(e, TuningError::NoRuns));
    assert_eq!(e.to_string(), "--runs must be at least 1");
    assert!(matches!(
        StudySettings::from_budget(Some(1), None, 1, 1),
        Err(TuningError::InvalidSetting {
            field: "population",
            ..
        })
    ));
    let jobs = [(Algo::Tae, 0), (Algo::Ga, 0), (Algo::Boa, 0), (Algo::Ga, 1)];
    let by_hand: u64 = 1 + 2 * s.planned_candidates(Algo::Ga) + s.planned_candidates(Algo::Boa);
    assert_eq!(s.planned_total(&jobs), by_hand);
}

#[test]
fn the_horizon_tuning_takes_one_scenario_and_an_optional_bound() {
    assert_eq!(horizon_tuning::single_scenario(&[]).unwrap(), "builtin");
    assert_eq!(
        horizon_tuning::single_scenario(&["drive.csv".into()]).unwrap(),
        "drive.csv"
    );
    let dir = std::env::temp_dir().display().to_string();
    let e = horizon_tuning::single_scenario(std::slice::from_ref(&dir)).unwrap_err();
    assert!(matches!(&e, TuningError::OneScenario(m) if m.contains("is a directory")));
    let e = horizon_tuning::single_scenario(&["a.csv".into(), "b.csv".into()]).unwrap_err();
    assert!(
        e.to_string().starts_with("--scenario is given 2 times"),
        "{e}"
    );
    // One space between words (the message is one line on the terminal).
    assert!(!e.to_string().contains("  "), "{e}");
    assert!(e.to_string().contains("take one scenario (several"), "{e}");

    assert_eq!(horizon_tuning::parse_max_bound("none"), Ok(None));
    assert_eq!(horizon_tuning::parse_max_bound("off"), Ok(None));
    assert_eq!(horizon_tuning::parse_max_bound("12.5"), Ok(Some(12.5)));
    let e = horizon_tuning::parse_max_bound("big").unwrap_err();
    assert!(
        e.starts_with("`big`: ") && e.ends_with("(a number or `none`)"),
        "{e}"
    );
}

fn small_problem(settings: TuningSettings) -> Result<HorizonProblem, TuningError> {
    let cfg = CueingConfig::paper().validate().unwrap();
    let drive = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(300)
        .unwrap();
    horizon_tuning::problem(&cfg, drive, settings)
}

/// A setting out of range names the paper's search space; the state files of a tuning are its
/// runs (in `runs.csv`, one line each) and `best.json` (keys sorted, the best run in it).
#[test]
fn a_horizon_tuning_names_its_search_space_and_writes_its_state() {
    let e = small_problem(TuningSettings {
        np_range: (60, 5),
        ..TuningSettings::default()
    })
    .unwrap_err();
    assert!(matches!(&e, TuningError::SearchSpace(inner)
        if matches!(**inner, TuningError::InvalidSetting { .. })));
    assert!(
        e.to_string()
            .ends_with("(the paper's search space is Np ∈ [5, 2000], Nc ∈ [2, 200])"),
        "{e}"
    );

    let problem = small_problem(TuningSettings {
        np_range: (5, 60),
        nc_range: (2, 6),
        ..TuningSettings::default()
    })
    .unwrap();
    let budget = StudySettings::from_budget(Some(4), Some(2), 5, 2).unwrap();
    let key = resume::horizon_key("tune", Some(Algo::Ga), &budget, &problem).unwrap();
    let cache = Arc::new(EvalCache::new());
    let study = Study {
        settings: &budget,
        problem: &problem,
        cache: &cache,
        key: &key,
    };
    let mut ledger = HorizonLedger::default();
    ledger.push(Outcome::Done(record(Algo::Ga, 0, 4.0)));
    ledger.push(Outcome::Failed(failed(Algo::Ga, 1)));
    let files = study
        .tune_files((Algo::Ga, 2), &ledger, false, None, 1.5)
        .unwrap();
    let names: Vec<&str> = files.iter().map(|f| f.0).collect();
    assert_eq!(names, ["runs.csv", "convergence.csv", "best.json"]);
    let runs = String::from_utf8(files[0].1.clone()).unwrap();
    assert_eq!(runs.lines().count(), 3, "a header and two runs:\n{runs}");
    let best: serde_json::Value = serde_json::from_slice(&files[2].1).unwrap();
    assert_eq!(best["best"]["run"], 0);
    assert_eq!(best["runs_failed"], 1);
    assert_eq!(best["resume"], key);
    let plan = study.plan_line("a custom budget", 1, 3);
    assert!(plan.starts_with("study on `builtin` (300 samples): 2 runs × (GA + BOA)"));
    assert!(
        plan.ends_with("[a custom budget]; 1 of 3 runs still to do"),
        "{plan}"
    );
    assert!(!study.plan_line("x", 3, 3).contains("still to do"));
}
