//! Safety through the `mca` binary: the exit status tells the truth, work is bounded and
//! estimated up front, results and inputs are never overwritten, interrupted runs clean up, a
//! failed tuning run does not stop the study, and the messages name what went wrong once.

use mca_test_support::cli::{code, json, signal, stderr, temp_dir, wait_for};
use mca_test_support::mca;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A CSV recording `t,a_x,w_pitch` of `rows` rows `step` s apart.
fn csv(path: &Path, rows: usize, step: f64, a_x: impl Fn(usize) -> f64) {
    let mut s = String::from("t,a_x,w_pitch\n");
    for k in 0..rows {
        let t = k as f64 * step;
        s.push_str(&format!("{t},{},{}\n", a_x(k), 0.01 * (0.7 * t).sin()));
    }
    std::fs::write(path, s).unwrap();
}

/// The exit status the metrics call for (docs/cli.md): 3 workspace or leg violations, 4
/// fallback (infeasible or envelope), 5 implausible samples, else 0.
fn expected_status(m: &serde_json::Value) -> i32 {
    let n = |k: &str| m[k].as_u64().unwrap();
    let legs = m["hexapod"]["violations"].as_u64().unwrap_or(0);
    if n("workspace_violations") > 0 || legs > 0 {
        3
    } else if n("infeasible_steps") > 0 || n("envelope_steps") > 0 {
        4
    } else if n("implausible_samples") > 0 {
        5
    } else {
        0
    }
}

fn partial_dirs(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains("mca-partial") || n.contains("mca-probe"))
                .collect()
        })
        .unwrap_or_default()
}

/// Spawn `c` with its stderr read line by line by a thread; the lines arrive on the receiver
/// (an empty string marks the end).
fn spawn_watching(c: &mut Command) -> (std::process::Child, std::sync::mpsc::Receiver<String>) {
    use std::io::BufRead;
    let mut child = c
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let err = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(err).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                return;
            }
        }
        let _ = tx.send(String::new());
    });
    (child, rx)
}

#[test]
fn exit_status_reports_the_fallback_and_implausible_samples() {
    let d = temp_dir("status");
    // Np = Nc = 1: the envelope has to brake the controller (it used to exit 0 with 9
    // workspace violations).
    let out = d.join("np1");
    let o = mca!()
        .args(["simulate", "--np", "1", "--nc", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let m = json(&out.join("metrics.json"))["channels"]["longitudinal"]["metrics"].clone();
    assert_eq!(m["workspace_violations"], 0);
    let env = m["envelope_steps"].as_u64().unwrap();
    assert!(env > 0);
    assert_eq!(code(&o), 4, "{}", stderr(&o));
    assert_eq!(code(&o), expected_status(&m));
    let err = stderr(&o);
    assert!(
        err.contains(&format!("{env} of 3501 steps in which the safety envelope")),
        "{err}"
    );
    // Outputs are written all the same.
    assert!(out.join("trajectory.csv").exists() && out.join("platform.svg").exists());

    // One glitched sample: counted, said, and the status is not 0.
    let spike = d.join("spike.csv");
    csv(&spike, 1000, 0.01, |k| {
        if k == 100 {
            1e10
        } else {
            (0.01 * k as f64).sin()
        }
    });
    for algo in ["mpc", "washout"] {
        let out = d.join(format!("spike-{algo}"));
        let o = mca!()
            .args(["simulate", "--np", "100", "--nc", "5", "--algorithm", algo])
            .arg("--scenario")
            .arg(&spike)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let m = json(&out.join("metrics.json"))["channels"]["longitudinal"]["metrics"].clone();
        assert!(
            m["implausible_samples"].as_u64().unwrap() >= 1,
            "{algo}: {m}"
        );
        assert_eq!(m["workspace_violations"], 0, "{algo}");
        assert_eq!(code(&o), expected_status(&m), "{algo}: {}", stderr(&o));
        assert!(code(&o) == 4 || code(&o) == 5);
        assert!(
            stderr(&o).contains("vehicle samples were implausible"),
            "{algo}: {}",
            stderr(&o)
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn help_documents_the_exit_statuses() {
    for args in [
        vec!["--help"],
        vec!["simulate", "--help"],
        vec!["study", "--help"],
    ] {
        let o = mca!().args(&args).output().unwrap();
        assert_eq!(code(&o), 0);
        let text = String::from_utf8_lossy(&o.stdout);
        for needle in [
            "Exit status",
            "3    workspace",
            "4    fallback",
            "5    implausible",
        ] {
            assert!(text.contains(needle), "{args:?} lacks {needle}");
        }
    }
    // A usage error is status 2.
    let o = mca!().args(["simulate", "--bogus"]).output().unwrap();
    assert_eq!(code(&o), 2);
}

#[test]
fn expensive_work_is_refused_up_front() {
    let d = temp_dir("expensive");
    let refused = |args: &[&str], needle: &str| {
        let out = d.join("out");
        let t = Instant::now();
        let o = mca!().args(args).arg("--out").arg(&out).output().unwrap();
        assert_eq!(code(&o), 1, "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(needle), "{args:?}: `{err}` lacks `{needle}`");
        assert!(
            t.elapsed() < Duration::from_secs(20),
            "{args:?} took {:?}",
            t.elapsed()
        );
        assert!(!out.exists(), "{args:?} created its output directory");
    };
    refused(
        &["simulate", "--np", "5000", "--nc", "5000"],
        "--allow-expensive",
    );
    refused(&["simulate", "--np", "5000", "--nc", "5000"], "GB memory");
    refused(
        &["export-qp", "--np", "5000", "--nc", "5000"],
        "--allow-expensive",
    );
    refused(
        &["tune", "--algo", "ga", "--pop", "1000000"],
        "--allow-expensive",
    );
    // The paper's full study takes minutes: an explicit override is needed.
    refused(&["study"], "--allow-expensive");
    // A configuration with dt = 1e-6 makes the built-in drive 35 million samples long.
    let cfg = d.join("dt.toml");
    std::fs::write(&cfg, "dt = 1e-6\n").unwrap();
    let cfgs = cfg.to_str().unwrap();
    refused(&["simulate", "--config", cfgs], "--max-samples");
    refused(
        &["simulate", "--config", cfgs, "--max-samples", "100000000"],
        "--allow-expensive",
    );
    // bench has no --out; it must refuse before any work.
    for args in [
        vec!["bench", "--horizons", "5000x5000"],
        vec!["bench", "--solver", "clarabel", "--horizons", "2000x200"],
        vec!["bench", "--config", cfgs, "--horizons", "60x3"],
    ] {
        let t = Instant::now();
        let o = mca!().args(&args).output().unwrap();
        assert_eq!(code(&o), 1, "{args:?}");
        assert!(stderr(&o).contains("--allow-expensive"), "{}", stderr(&o));
        assert!(o.stdout.is_empty());
        assert!(t.elapsed() < Duration::from_secs(20));
    }
    // The estimate is printed also when it passes.
    let o = mca!()
        .args(["bench", "--horizons", "60x3", "--steps", "10", "--json"])
        .output()
        .unwrap();
    assert_eq!(code(&o), 0);
    assert!(stderr(&o).contains("cost estimate:"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn reader_limits_are_flags() {
    let d = temp_dir("reader");
    // 201 samples at dt = 0.01.
    let short = d.join("short.csv");
    csv(&short, 101, 0.02, |k| if k > 30 { 1.0 } else { 0.0 });
    let o = mca!()
        .args([
            "simulate",
            "--np",
            "30",
            "--nc",
            "3",
            "--max-samples",
            "100",
        ])
        .arg("--scenario")
        .arg(&short)
        .arg("--out")
        .arg(d.join("o1"))
        .output()
        .unwrap();
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("--max-samples"), "{}", stderr(&o));
    // A 3 s hole is an error by default, accepted (and reported) with --max-gap.
    let holey = d.join("holey.csv");
    std::fs::write(
        &holey,
        "t,a_x,w_pitch\n0,0,0\n0.5,0.5,0\n3.5,0.5,0\n4,0,0\n",
    )
    .unwrap();
    for (tool, extra) in [
        ("simulate", vec!["--np", "30", "--nc", "3"]),
        ("tune", vec!["--algo", "tae"]),
    ] {
        let o = mca!()
            .arg(tool)
            .args(&extra)
            .arg("--scenario")
            .arg(&holey)
            .arg("--out")
            .arg(d.join(format!("{tool}-gap")))
            .output()
            .unwrap();
        assert_eq!(code(&o), 1, "{tool}");
        assert!(stderr(&o).contains("max_gap"), "{tool}: {}", stderr(&o));
    }
    let out = d.join("gap-ok");
    let o = mca!()
        .args(["simulate", "--np", "30", "--nc", "3", "--max-gap", "5"])
        .arg("--scenario")
        .arg(&holey)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(code(&o) != 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("gap of 3 s"), "{}", stderr(&o));
    let m = json(&out.join("metrics.json"));
    assert!(
        m["scenario_warnings"][0]
            .as_str()
            .unwrap()
            .contains("gap of 3 s")
    );
    // Time stamps in milliseconds are named.
    let ms = d.join("ms.csv");
    csv(&ms, 200, 10.0, |_| 0.0);
    let o = mca!()
        .args(["simulate", "--np", "30", "--nc", "3", "--scenario"])
        .arg(&ms)
        .arg("--out")
        .arg(d.join("ms"))
        .output()
        .unwrap();
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("milliseconds"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn progress_lines_when_stderr_is_not_a_terminal() {
    let d = temp_dir("progress");
    // 100,001 samples: long enough for a few 20 ms progress lines.
    let long = d.join("long.csv");
    csv(&long, 2001, 0.5, |k| (0.05 * k as f64).sin());
    let o = mca!()
        .env("MCA_PROGRESS_INTERVAL", "0.02")
        .args(["simulate", "--np", "200", "--nc", "10", "--scenario"])
        .arg(&long)
        .arg("--out")
        .arg(d.join("out"))
        .output()
        .unwrap();
    assert!(code(&o) != 1, "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.lines()
            .any(|l| l.starts_with("[00:0") && l.contains("simulate: step")),
        "{err}"
    );
    let o = mca!()
        .env("MCA_PROGRESS_INTERVAL", "0.02")
        .args([
            "tune",
            "--algo",
            "boa",
            "--samples",
            "2000",
            "--pop",
            "8",
            "--iters",
            "4",
            "--np-max",
            "400",
            "--nc-max",
            "10",
            "--out",
        ])
        .arg(d.join("tune"))
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.lines()
            .any(|l| l.starts_with("[00:0") && l.contains("candidates")),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn results_and_inputs_are_never_overwritten() {
    let d = temp_dir("overwrite");
    let out = d.join("sim");
    let run = |np: &str, extra: &[&str]| {
        mca!()
            .args(["simulate", "--np", np, "--nc", "3"])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    assert_eq!(code(&run("60", &[])), 0);
    let before = std::fs::read(out.join("trajectory.csv")).unwrap();
    let o = run("80", &[]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("trajectory.csv")).unwrap(), before);
    let o = run("80", &["--force"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(
        json(&out.join("metrics.json"))["channels"]["longitudinal"]["np"],
        80
    );
    assert!(partial_dirs(&out).is_empty());

    // The input recording inside the output directory (it must not be replaced).
    let data = d.join("data");
    std::fs::create_dir_all(&data).unwrap();
    let rec = data.join("trajectory.csv");
    csv(&rec, 101, 0.02, |k| if k > 30 { 1.0 } else { 0.0 });
    let original = std::fs::read(&rec).unwrap();
    for extra in [&[][..], &["--force"][..]] {
        let o = mca!()
            .args(["simulate", "--np", "60", "--nc", "3", "--scenario"])
            .arg(&rec)
            .args(extra)
            .arg("--out")
            .arg(&data)
            .output()
            .unwrap();
        assert_eq!(code(&o), 1);
        assert!(stderr(&o).contains("input"), "{}", stderr(&o));
        assert_eq!(std::fs::read(&rec).unwrap(), original);
    }
    // Also through `..` and for the configuration.
    let cfg = data.join("c.toml");
    std::fs::write(&cfg, "np = 60\nnc = 3\n").unwrap();
    let o = mca!()
        .args(["simulate", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(data.join("sub/.."))
        .output()
        .unwrap();
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("--config"), "{}", stderr(&o));

    // A bad --out is found before the simulation runs.
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = mca!()
        .args(["simulate", "--np", "60", "--nc", "3", "--out"])
        .arg(file.join("sub"))
        .output()
        .unwrap();
    assert_eq!(code(&o), 1);
    assert!(
        stderr(&o).contains("cannot create output directory"),
        "{}",
        stderr(&o)
    );
    assert!(o.stdout.is_empty(), "the simulation ran");
    let _ = std::fs::remove_dir_all(&d);
}

/// Tiny tuning problem (as in tests/cli/study.rs).
const TINY: [&str; 12] = [
    "--samples",
    "400",
    "--np-max",
    "320",
    "--nc-max",
    "8",
    "--pop",
    "6",
    "--iters",
    "3",
    "--seed",
    "5",
];

fn runs_rows(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').take(11).map(str::to_string).collect())
        .collect()
}

#[test]
fn tune_refuses_old_results_and_resumes_its_own() {
    let d = temp_dir("resume-tune");
    let out = d.join("tune");
    let tune = |runs: &str, extra: &[&str], dir: &Path| {
        mca!()
            .args(["tune", "--algo", "ga", "--runs", runs])
            .args(TINY)
            .args(extra)
            .arg("--out")
            .arg(dir)
            .output()
            .unwrap()
    };
    assert_eq!(code(&tune("1", &[], &out)), 0);
    let one = runs_rows(&out.join("runs.csv"));
    assert_eq!(one.len(), 1);
    let best_before = std::fs::read(out.join("best.json")).unwrap();
    // Into the directory of a complete tune: refused, nothing touched.
    let o = tune("2", &[], &out);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("--resume") && stderr(&o).contains("--force"));
    assert_eq!(std::fs::read(out.join("best.json")).unwrap(), best_before);
    // Other settings cannot resume.
    let o = tune("2", &["--resume", "--w-com", "0.02"], &out);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("w_com"), "{}", stderr(&o));
    // Resume with one more run: only run 1 is run; the result equals a fresh two-run tune.
    let o = tune("2", &["--resume"], &out);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("1 completed and 0 failed runs recorded"),
        "{}",
        stderr(&o)
    );
    let resumed = runs_rows(&out.join("runs.csv"));
    assert_eq!(resumed.len(), 2);
    assert_eq!(resumed[0], one[0]);
    let fresh = d.join("fresh");
    assert_eq!(code(&tune("2", &[], &fresh)), 0);
    let fresh_rows = runs_rows(&fresh.join("runs.csv"));
    for (a, b) in resumed.iter().zip(&fresh_rows) {
        assert_eq!(a[..6], b[..6], "algo,run,seed,np,nc,fitness");
    }
    let best = json(&out.join("best.json"));
    assert_eq!(best["complete"], true);
    assert_eq!(best["runs_completed"], 2);
    // --force replaces them.
    let o = tune("1", &["--force", "--w-com", "0.02"], &out);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(runs_rows(&out.join("runs.csv")).len(), 1);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn study_resumes_from_its_completed_runs() {
    let d = temp_dir("resume-study");
    let out = d.join("study");
    let study = |runs: &str, extra: &[&str], dir: &Path| {
        mca!()
            .args(["study", "--runs", runs])
            .args(TINY)
            .args(extra)
            .arg("--out")
            .arg(dir)
            .output()
            .unwrap()
    };
    assert_eq!(code(&study("1", &[], &out)), 0);
    let o = study("2", &[], &out);
    assert_eq!(code(&o), 1);
    let o = study("2", &["--resume"], &out);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let fresh = d.join("fresh");
    assert_eq!(code(&study("2", &[], &fresh)), 0);
    let (a, b) = (
        json(&out.join("study.json")),
        json(&fresh.join("study.json")),
    );
    assert_eq!(a["complete"], true);
    for (x, y) in a["runs"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["runs"].as_array().unwrap())
    {
        for k in ["algo", "run", "seed", "np", "nc", "fitness"] {
            assert_eq!(x[k], y[k], "{k}");
        }
    }
    assert_eq!(a["runs"].as_array().unwrap().len(), 4);
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    assert!(md.contains("2 runs of GA and BOA"), "{md}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_failed_run_is_recorded_and_the_study_goes_on() {
    let d = temp_dir("failed");
    // Alternating ±4 m/s² with a high specific-force weight: the GA finds nothing under the
    // perception threshold, the BOA does (found by hand; the neutral platform passes).
    let hard = d.join("hard.csv");
    let mut s = String::from("t,a_x,w_pitch\n");
    for k in 0..401 {
        let t = k as f64 * 0.01;
        let a = if ((t * 2.0) as i64) % 2 == 0 {
            4.0
        } else {
            -4.0
        };
        s.push_str(&format!("{t},{a},{}\n", 0.06 * (3.0 * t).sin()));
    }
    std::fs::write(&hard, s).unwrap();
    let cfg = d.join("w.toml");
    // The paper's controller (configs/paper.toml) with a heavy specific-force weight.
    let paper = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/paper.toml"),
    )
    .unwrap();
    std::fs::write(&cfg, paper.replace("f_hat = 1.0", "f_hat = 20.0")).unwrap();
    let out = d.join("study");
    let o = mca!()
        .args([
            "study",
            "--runs",
            "3",
            "--pop",
            "4",
            "--iters",
            "2",
            "--scenario",
        ])
        .arg(&hard)
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = stderr(&o);
    // Some runs failed: status 6, unless a tuned controller needed the fallback (4, more
    // severe); never 0 or an error.
    assert!(code(&o) == 6 || code(&o) == 4, "{}: {err}", code(&o));
    assert!(err.contains("runs failed"), "{err}");
    let j = json(&out.join("study.json"));
    assert_eq!(j["complete"], true);
    let failed = j["failed"].as_array().unwrap();
    assert!(!failed.is_empty());
    assert!(
        !j["runs"].as_array().unwrap().is_empty(),
        "no run completed"
    );
    for f in failed {
        assert!(f["reason"].as_str().unwrap().contains("rejected"), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(
        csv.lines().filter(|l| l.contains(",failed,")).count(),
        failed.len()
    );
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    assert!(md.contains("failed"), "{md}");
    assert!(out.join("fig7_platform.svg").exists());

    // A tune whose every run fails: recorded, status 6, the completed runs (none) not claimed.
    let out = d.join("tune");
    std::fs::write(&cfg, "[weights]\nf_hat = 1000.0\n").unwrap();
    let o = mca!()
        .args([
            "tune",
            "--algo",
            "ga",
            "--runs",
            "2",
            "--pop",
            "6",
            "--iters",
            "3",
            "--scenario",
        ])
        .arg(&hard)
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&o), 6, "{}", stderr(&o));
    let b = json(&out.join("best.json"));
    assert_eq!(b["runs_failed"], 2);
    assert_eq!(b["best"], serde_json::Value::Null);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn missing_configuration_files_are_named_once() {
    let d = temp_dir("missing");
    for args in [
        vec!["simulate", "--np", "30", "--nc", "3", "--config"],
        vec!["simulate", "--algorithm", "washout", "--washout-config"],
        vec!["tune", "--algo", "tae", "--config"],
    ] {
        let o = mca!()
            .args(&args)
            .arg(d.join("nope.toml"))
            .arg("--out")
            .arg(d.join("out"))
            .output()
            .unwrap();
        assert_eq!(code(&o), 1);
        let err = stderr(&o);
        assert!(err.contains("cannot read configuration"), "{args:?}: {err}");
        assert_eq!(err.matches("nope.toml").count(), 1, "{args:?}: {err}");
        assert_eq!(err.matches("os error 2").count(), 1, "{args:?}: {err}");
    }
    let o = mca!()
        .args(["tune", "--algo", "tae", "--scenario"])
        .arg(d.join("nope.csv"))
        .arg("--out")
        .arg(d.join("out"))
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(err.contains("cannot read scenario"), "{err}");
    assert_eq!(err.matches("nope.csv").count(), 1, "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn ctrl_c_cleans_up_the_staging_directory() {
    let d = temp_dir("ctrlc");
    let long = d.join("long.csv");
    // 300,001 samples of the washout filter: the write phase takes a while.
    csv(&long, 6001, 0.5, |k| (0.05 * k as f64).sin());
    // Interrupted during the run and during the write phase.
    for phase in ["run", "write"] {
        let out = d.join(format!("out-{phase}"));
        let mut child = mca!()
            .args(["simulate", "--algorithm", "washout", "--scenario"])
            .arg(&long)
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let staged = |name: Option<&str>| {
            partial_dirs(&out).iter().any(|p| match name {
                None => true,
                Some(n) => out.join(p).join(n).exists(),
            })
        };
        let seen = match phase {
            "run" => wait_for(|| staged(None), Duration::from_secs(20)),
            _ => wait_for(|| staged(Some("trajectory.csv")), Duration::from_secs(30)),
        };
        assert!(seen, "{phase}: no staging directory seen");
        signal(&child, "INT");
        let st = child.wait().unwrap();
        // The run phase lasts long enough for the signal to arrive in it.
        assert!(phase != "run" || st.code() == Some(130), "{phase}: {st:?}");
        if st.code() == Some(130) {
            assert!(
                partial_dirs(&out).is_empty(),
                "{phase}: {:?}",
                partial_dirs(&out)
            );
            assert!(!out.join("trajectory.csv").exists());
        } else {
            // It finished before the signal arrived: then it is complete.
            assert!(out.join("metrics.json").exists(), "{phase}: {st:?}");
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn interrupted_tune_keeps_completed_runs_and_old_results() {
    let d = temp_dir("ctrlc-tune");
    let out = d.join("tune");
    let args = |runs: &str| {
        let mut c = mca!();
        c.args([
            "tune",
            "--algo",
            "boa",
            "--runs",
            runs,
            "--samples",
            "1500",
            "--pop",
            "10",
        ])
        .args(["--iters", "6", "--np-max", "600", "--nc-max", "20", "--out"])
        .arg(&out);
        c
    };
    assert_eq!(code(&args("1").output().unwrap()), 0);
    let old = std::fs::read(out.join("best.json")).unwrap();
    // --force, interrupted before its first run completes: the old results stay.
    let (child, lines) = spawn_watching(args("3").arg("--force"));
    // The estimate is printed after the Ctrl-C handler is installed, before the first run.
    let started = lines
        .iter()
        .take_while(|l| !l.is_empty())
        .any(|l| l.contains("cost estimate"));
    assert!(started);
    signal(&child, "INT");
    let o = child.wait_with_output().unwrap();
    let err: String = lines.iter().collect::<Vec<_>>().join("\n");
    assert_eq!(code(&o), 130, "{err}");
    if err.contains("nothing written") {
        assert_eq!(std::fs::read(out.join("best.json")).unwrap(), old);
    }
    assert!(partial_dirs(&out).is_empty(), "{:?}", partial_dirs(&out));
    // Interrupted after its first run: the completed runs are kept and marked incomplete.
    let child = args("3")
        .arg("--force")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let first = wait_for(
        || std::fs::read(out.join("best.json")).is_ok_and(|b| b != old),
        Duration::from_secs(60),
    );
    assert!(first);
    signal(&child, "INT");
    let o = child.wait_with_output().unwrap();
    let b = json(&out.join("best.json"));
    if code(&o) == 130 {
        assert_eq!(b["complete"], false, "{}", stderr(&o));
        assert!(b["runs_completed"].as_u64().unwrap() >= 1);
        assert!(!b["best"].is_null());
        assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
        assert!(!runs_rows(&out.join("runs.csv")).is_empty());
        // ... and --resume finishes them.
        let o = args("3").arg("--resume").output().unwrap();
        assert_eq!(code(&o), 0, "{}", stderr(&o));
    }
    assert_eq!(json(&out.join("best.json"))["runs_completed"], 3);
    assert!(partial_dirs(&out).is_empty());
    let _ = std::fs::remove_dir_all(&d);
}
