//! The runtime budget guard (crates/cli/src/budget.rs) through the `mca` binary: a command that
//! runs past its budget is stopped with status 1 and one clear line, its staging directory is
//! removed and nothing of it is written (an earlier run's results in `--out` are kept as they
//! were); with `--allow-expensive` the same command completes; `tune` keeps its completed runs,
//! resumable; the memory budget stops a command the same way. The budget is lowered through
//! the test knobs `MCA_BUDGET_SECONDS` and `MCA_BUDGET_BYTES`, which cannot raise it.

use mca_test_support::cli::{code, entries, stderr, temp_dir};
use mca_test_support::mca;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A simulation whose MPC set-up alone (2000×200) takes longer than 0.3 s (about 1 s in all).
fn heavy_simulate(out: &Path) -> Command {
    let mut c = mca!();
    c.args([
        "simulate",
        "--scenario",
        "builtin",
        "--np",
        "2000",
        "--nc",
        "200",
    ])
    .arg("--out")
    .arg(out);
    c
}

const RESULTS: [&str; 5] = [
    "trajectory.csv",
    "metrics.json",
    "sensations.svg",
    "errors.svg",
    "platform.svg",
];

#[test]
fn simulate_past_its_time_budget_is_stopped_and_writes_nothing() {
    let d = temp_dir("time");
    let out = d.join("run");
    let o = heavy_simulate(&out)
        .env("MCA_BUDGET_SECONDS", "0.3")
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(code(&o), 1, "{err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("error: "))
        .unwrap_or_else(|| panic!("no error line: {err}"));
    assert!(
        line.starts_with("error: simulate ran past its budget of 0.3 s (the cost estimate was ")
            && line.ends_with("): stopped; pass --allow-expensive to run it to the end"),
        "{line}"
    );
    // The directory this command created is removed with its staging directory.
    assert!(!out.exists(), "{:?}", entries(&out));

    // With --allow-expensive the same command (same knob) runs to the end.
    let o = heavy_simulate(&out)
        .env("MCA_BUDGET_SECONDS", "0.3")
        .arg("--allow-expensive")
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(!stderr(&o).contains("budget"), "{}", stderr(&o));
    assert_eq!(entries(&out), {
        let mut v: Vec<String> = RESULTS.iter().map(|s| s.to_string()).collect();
        v.sort();
        v
    });
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_stopped_force_run_keeps_the_earlier_results() {
    let d = temp_dir("force");
    let out = d.join("run");
    let o = mca!()
        .args([
            "simulate",
            "--scenario",
            "builtin",
            "--np",
            "100",
            "--nc",
            "5",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let before: Vec<(String, Vec<u8>)> = entries(&out)
        .into_iter()
        .map(|n| {
            let b = std::fs::read(out.join(&n)).unwrap();
            (n, b)
        })
        .collect();
    let o = heavy_simulate(&out)
        .env("MCA_BUDGET_SECONDS", "0.3")
        .arg("--force")
        .output()
        .unwrap();
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("ran past its budget of 0.3 s"),
        "{}",
        stderr(&o)
    );
    let after: Vec<(String, Vec<u8>)> = entries(&out)
        .into_iter()
        .map(|n| {
            let b = std::fs::read(out.join(&n)).unwrap();
            (n, b)
        })
        .collect();
    // No `.mca-partial-*`, no `.mca-replaced-*`, every earlier file byte for byte.
    assert_eq!(
        before.iter().map(|x| &x.0).collect::<Vec<_>>(),
        after.iter().map(|x| &x.0).collect::<Vec<_>>()
    );
    assert!(before == after, "the earlier results changed");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn simulate_past_its_memory_budget_is_stopped() {
    let d = temp_dir("memory");
    let out = d.join("run");
    // The 2000×200 controller holds about 100 MB; the process starts far below 40 MB.
    let o = heavy_simulate(&out)
        .env("MCA_BUDGET_BYTES", "40e6")
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(code(&o), 1, "{err}");
    assert!(
        err.contains("error: simulate used ")
            && err.contains(" of memory, past its budget of 40 MB (the cost estimate was "),
        "{err}"
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_knobs_only_lower_the_budget() {
    let d = temp_dir("knobs");
    for (k, v) in [
        ("MCA_BUDGET_SECONDS", "61"),
        ("MCA_BUDGET_BYTES", "2e9"),
        ("MCA_BUDGET_SECONDS", "-1"),
        ("MCA_BUDGET_SECONDS", "soon"),
    ] {
        let o = mca!()
            .args([
                "simulate",
                "--scenario",
                "builtin",
                "--np",
                "100",
                "--nc",
                "5",
            ])
            .arg("--out")
            .arg(d.join("run"))
            .env(k, v)
            .output()
            .unwrap();
        assert_eq!(code(&o), 1, "{k}={v}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("{k}={v}")), "{}", stderr(&o));
        assert!(!d.join("run").exists());
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Two short drives at 100 Hz for a fast washout tuning.
fn drives(d: &Path) -> PathBuf {
    let train = d.join("train");
    std::fs::create_dir_all(&train).unwrap();
    for (name, amp) in [("a", 1.5), ("b", 1.0)] {
        let mut s = String::from("t,a_x,w_pitch,theta\n");
        for k in 0..=400 {
            let t = k as f64 * 0.01;
            let w = 2.0 * std::f64::consts::PI / 4.0;
            s.push_str(&format!(
                "{t},{},{},{}\n",
                amp * (w * t).sin(),
                0.02 * (0.9 * t).cos(),
                0.02 * (0.9 * t).sin()
            ));
        }
        std::fs::write(train.join(format!("{name}.csv")), s).unwrap();
    }
    train
}

fn rows(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

/// `tune` stopped by the budget keeps its completed runs (`"complete": false`) and resumes.
#[test]
fn tune_stopped_by_the_budget_is_resumable() {
    let d = temp_dir("tune");
    let train = drives(&d);
    let out = d.join("tune");
    let tune = |runs: &str| {
        let mut c = mca!();
        c.args(["tune", "--tune", "washout", "--algo", "ga", "--pop", "4"])
            .args(["--iters", "1", "--runs", runs, "--scenario"])
            .arg(&train)
            .arg("--out")
            .arg(&out);
        c
    };
    // Each run takes a fraction of a second: 2000 of them are far past a 2 s budget.
    let o = tune("2000")
        .env("MCA_BUDGET_SECONDS", "2")
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(code(&o), 1, "{err}");
    assert!(
        err.contains("error: tune ran past its budget of 2 s (the cost estimate was "),
        "{err}"
    );
    assert!(err.contains("continue them with --resume"), "{err}");
    let done = rows(&out.join("runs.csv"));
    assert!(!done.is_empty() && done.len() < 2000, "{} runs", done.len());
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("best.json")).unwrap()).unwrap();
    assert_eq!(best["complete"], false);
    assert!(
        entries(&out).iter().all(|n| !n.contains(".mca-")),
        "{:?}",
        entries(&out)
    );
    // Resumed with two more runs: the recorded runs are kept and the tuning completes.
    let more = (done.len() + 2).to_string();
    let o = tune(&more)
        .env("MCA_BUDGET_SECONDS", "2")
        .args(["--resume", "--allow-expensive"])
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let all = rows(&out.join("runs.csv"));
    assert_eq!(all.len(), done.len() + 2);
    assert_eq!(all[..done.len()], done[..]);
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("best.json")).unwrap()).unwrap();
    assert_eq!(best["complete"], true);
    std::fs::remove_dir_all(&d).unwrap();
}

/// `bench-live` runs for the `--duration` the user gives: the guard does not stop it.
#[test]
fn bench_live_is_not_guarded() {
    let o = mca!()
        .args(["bench-live", "--duration", "1.5"])
        .env("MCA_BUDGET_SECONDS", "0.5")
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(!stderr(&o).contains("budget"), "{}", stderr(&o));
}

/// `study` stopped by the budget keeps its completed runs, marked incomplete.
#[test]
fn study_stopped_by_the_budget_keeps_its_runs() {
    let d = temp_dir("study");
    let out = d.join("study");
    let o = mca!()
        .args(["study", "--runs", "200", "--pop", "4", "--iters", "2"])
        .args(["--np-max", "300", "--nc-max", "30", "--out"])
        .arg(&out)
        .env("MCA_BUDGET_SECONDS", "2")
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(code(&o), 1, "{err}");
    assert!(
        err.contains("error: study ran past its budget of 2 s (the cost estimate was "),
        "{err}"
    );
    assert!(err.contains("\"complete\": false"), "{err}");
    let done = rows(&out.join("runs.csv"));
    assert!(!done.is_empty(), "{err}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert_eq!(s["complete"], false);
    assert!(
        entries(&out).iter().all(|n| !n.contains(".mca-")),
        "{:?}",
        entries(&out)
    );
    std::fs::remove_dir_all(&d).unwrap();
}
