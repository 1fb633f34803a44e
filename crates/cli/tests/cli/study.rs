//! `mca study` and `mca tune` end to end on a tiny budget and a shortened drive: the outputs
//! exist and agree with each other, and bad input gives a clear error.

use mca_test_support::cli::temp_path;
use mca_test_support::mca;
use std::path::Path;

/// Tiny problem: 400 samples, Np ≤ 320 (so the trial-and-error pair is inside), Nc ≤ 8.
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

fn read_runs_csv(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "algo,run,seed,np,nc,fitness,j_mca,j_com,evaluations,cache_hits,seconds,status,reason"
    );
    lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn tiny_study_outputs_are_complete_and_consistent() {
    let out = temp_path("study");
    let st = mca!()
        .args(["study", "--runs", "2"])
        .args(TINY)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    for f in [
        "runs.csv",
        "convergence.csv",
        "study.json",
        "study.md",
        "fig2_convergence.svg",
        "fig3_boxplot.svg",
        "fig4_reference.svg",
        "fig5_sensations.svg",
        "fig6_errors.svg",
        "fig7_platform.svg",
    ] {
        let p = out.join(f);
        assert!(
            p.metadata().map(|m| m.len() > 0).unwrap_or(false),
            "{f} missing"
        );
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert_eq!(json["complete"], true);
    let runs = json["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    let csv = read_runs_csv(&out.join("runs.csv"));
    // runs.csv = the TAE row + the four tuning runs, in the same order as study.json.
    assert_eq!(csv.len(), 5);
    assert_eq!(csv[0][0], "tae");
    assert_eq!((csv[0][3].as_str(), csv[0][4].as_str()), ("300", "3"));
    for (row, run) in csv[1..].iter().zip(runs) {
        assert_eq!(row[0], run["algo"].as_str().unwrap());
        assert_eq!(row[3], run["np"].to_string());
        assert_eq!(row[4], run["nc"].to_string());
        let f: f64 = row[5].parse().unwrap();
        assert_eq!(f, run["fitness"].as_f64().unwrap());
        assert_eq!(row[8], run["evaluations"].to_string());
        assert_eq!(row[9], run["cache_hits"].to_string());
        let np: usize = row[3].parse().unwrap();
        let nc: usize = row[4].parse().unwrap();
        assert!(nc <= np && np <= 320 && nc <= 8);
    }
    // The summaries are the best of their runs.
    for algo in ["ga", "boa"] {
        let best = csv[1..]
            .iter()
            .filter(|r| r[0] == algo)
            .min_by(|a, b| {
                a[5].parse::<f64>()
                    .unwrap()
                    .total_cmp(&b[5].parse().unwrap())
            })
            .unwrap();
        assert_eq!(json[algo]["best_np"].to_string(), best[3]);
        assert_eq!(json[algo]["best_nc"].to_string(), best[4]);
        assert_eq!(json[algo]["runs"], 2);
    }
    // Table IV: TAE, GA, BOA (and the washout baseline).
    let t4 = json["table4"].as_array().unwrap();
    assert!(t4.len() >= 3);
    assert!(t4[0]["label"].as_str().unwrap().starts_with("TAE"));
    // Convergence: one block per run, iteration 0 first, non-increasing best.
    let conv = std::fs::read_to_string(out.join("convergence.csv")).unwrap();
    assert!(conv.starts_with("algo,run,iteration,best,mean\n"));
    let mut last: Option<(String, f64)> = None;
    for l in conv.lines().skip(1) {
        let v: Vec<&str> = l.split(',').collect();
        let key = format!("{}-{}", v[0], v[1]);
        let best: f64 = v[3].parse().unwrap_or(f64::INFINITY);
        if let Some((k, b)) = &last {
            if *k == key {
                assert!(best <= *b, "{l}");
            }
        }
        last = Some((key, best));
    }
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    for needle in [
        "Table III",
        "Table IV",
        "6.8649",
        "(570, 18)",
        "rank-sum",
        "fig2_convergence.svg",
    ] {
        assert!(md.contains(needle), "study.md lacks {needle}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn tune_writes_runs_convergence_and_best() {
    let out = temp_path("tune");
    let st = mca!()
        .args(["tune", "--algo", "ga", "--runs", "2"])
        .args(TINY)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let csv = read_runs_csv(&out.join("runs.csv"));
    assert_eq!(csv.len(), 2);
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("best.json")).unwrap()).unwrap();
    assert_eq!(best["complete"], true);
    let min = csv
        .iter()
        .map(|r| r[5].parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best["best"]["fitness"].as_f64().unwrap(), min);
    assert_eq!(best["best_breakdown"]["fitness"].as_f64().unwrap(), min);
    // The same seeds again give the same runs (determinism through the CLI).
    let out2 = temp_path("tune2");
    let st = mca!()
        .args(["tune", "--algo", "ga", "--runs", "2"])
        .args(TINY)
        .arg("--out")
        .arg(&out2)
        .output()
        .unwrap();
    assert!(st.status.success());
    let csv2 = read_runs_csv(&out2.join("runs.csv"));
    for (a, b) in csv.iter().zip(&csv2) {
        assert_eq!(a[..10], b[..10]);
    }
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&out2);
}

#[test]
fn bad_input_gives_clear_errors() {
    let out = temp_path("bad");
    let fail = |args: &[&str], needle: &str| {
        let st = mca!().args(args).arg("--out").arg(&out).output().unwrap();
        assert!(!st.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&st.stderr);
        assert!(err.contains(needle), "{args:?}: `{err}` lacks `{needle}`");
    };
    fail(&["study", "--runs", "0"], "--runs must be at least 1");
    fail(
        &["tune", "--algo", "boa", "--np-max", "5000"],
        "search space",
    );
    fail(&["tune", "--algo", "boa", "--nc-min", "1"], "nc_range");
    fail(&["tune", "--algo", "ga", "--pop", "1"], "population");
    // A scenario on which even the neutral platform fails the threshold rule.
    let dir = temp_path("violent");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("violent.csv");
    let mut csv = String::from("t,a_x,w_pitch\n");
    for k in 0..300 {
        let t = k as f64 * 0.01;
        csv.push_str(&format!("{t},0,{}\n", 2.0 * (10.0 * t).sin()));
    }
    std::fs::write(&path, csv).unwrap();
    fail(
        &["tune", "--algo", "ga", "--scenario", path.to_str().unwrap()],
        "neutral platform",
    );
    fail(
        &["tune", "--algo", "ga", "--scenario", "/nonexistent.csv"],
        "nonexistent",
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&out);
}
