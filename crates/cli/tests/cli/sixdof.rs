//! The 6-DoF commands end to end (`mca simulate --channels all`, `compare --channels all`, `bench --channels all`): the files and
//! their columns, metrics.json with four safe channels, a box that is not certified as an error
//! naming the field, the refusal to replace results or a configuration file, the bench's
//! numbers, a `limits = "legs"` configuration through `simulate` and `bench`. Small horizons (Np = 60, Nc = 3 on every channel, from a configuration file) and a
//! 4 s recording on all six axes keep them fast.

use mca_test_support::cli::temp_path;
use mca_test_support::mca;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A work directory with `drive.csv` (4 s at 100 Hz, every axis moving) and `six.toml`
/// (Np = 60, Nc = 3 on every channel).
fn inputs(name: &str) -> PathBuf {
    let d = temp_path(name);
    std::fs::create_dir_all(&d).unwrap();
    let mut csv = String::from("t,a_x,a_y,a_z,w_roll,w_pitch,w_yaw\n");
    for i in 0..=400 {
        let t = i as f64 * 0.01;
        csv.push_str(&format!(
            "{t:.2},{},{},{},{},{},{}\n",
            (1.0 * t).sin(),
            0.8 * (2.0 * t).sin(),
            0.3 * (5.0 * t).sin(),
            0.05 * (3.0 * t).sin(),
            0.02 * t.cos(),
            0.1 * (1.5 * t).sin()
        ));
    }
    std::fs::write(d.join("drive.csv"), csv).unwrap();
    let mut toml = String::new();
    for c in CHANNELS {
        toml.push_str(&format!("[{c}]\nnp = 60\nnc = 3\n"));
    }
    std::fs::write(d.join("six.toml"), toml).unwrap();
    d
}

const CHANNELS: [&str; 4] = ["longitudinal", "lateral", "vertical", "yaw"];

fn run(cmd: &mut Command) -> (Option<i32>, String, String) {
    let o: Output = cmd.output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn simulate6(dir: &Path, out: &Path, extra: &[&str]) -> (Option<i32>, String, String) {
    run(mca!()
        .args(["simulate", "--channels", "all"])
        .arg("--scenario")
        .arg(dir.join("drive.csv"))
        .arg("--config")
        .arg(dir.join("six.toml"))
        .args(extra)
        .arg("--out")
        .arg(out))
}

fn header(path: &Path) -> (Vec<String>, usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let h = lines.next().unwrap().split(',').map(String::from).collect();
    (h, lines.count())
}

#[test]
fn simulate6_writes_every_file_and_four_safe_channels() {
    let dir = inputs("sim");
    let out = dir.join("out");
    let (code, stdout, stderr) = simulate6(&dir, &out, &[]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    for c in CHANNELS {
        assert!(stdout.contains(c), "summary lacks {c}: {stdout}");
        let (h, rows) = header(&out.join(format!("trajectory-{c}.csv")));
        assert_eq!(rows, 401, "{c}");
        for col in [
            "t",
            "a_x_cmd",
            "w_pitch_cmd",
            "f_hat",
            "w_hat",
            "x",
            "theta",
        ] {
            assert!(h.iter().any(|x| x == col), "{c}: missing {col}");
        }
        let svg = std::fs::read_to_string(out.join(format!("sensations-{c}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("polyline"), "{c}");
    }
    let (h, rows) = header(&out.join("pose.csv"));
    assert_eq!(rows, 401);
    assert_eq!(
        h[..13],
        [
            "t", "x", "y", "z", "roll", "pitch", "yaw", "leg1", "leg2", "leg3", "leg4", "leg5",
            "leg6"
        ]
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let ch = m["channels"].as_object().unwrap();
    assert_eq!(ch.len(), 4);
    for c in CHANNELS {
        assert_eq!(ch[c]["np"], 60, "{c}");
        assert_eq!(ch[c]["metrics"]["workspace_violations"], 0, "{c}");
        assert_eq!(ch[c]["metrics"]["infeasible_steps"], 0, "{c}");
    }
    // Every channel is driven by this recording.
    assert!(ch["lateral"]["metrics"]["rmse_f_hat"].as_f64().unwrap() > 0.0);
    assert!(ch["yaw"]["metrics"]["rmse_w_hat"].as_f64().unwrap() > 0.0);
    assert_eq!(m["violations"], 0);
    assert_eq!(m["leg_violations"], 0);
    assert_eq!(m["cartesian_violations"], 0);
    let legs = m["leg_range_m"].as_array().unwrap();
    let stroke = m["leg_stroke_m"].as_array().unwrap();
    assert!(legs[0].as_f64() >= stroke[0].as_f64() && legs[1].as_f64() <= stroke[1].as_f64());
    assert!(m["step_us"]["median"].as_f64().unwrap() > 0.0);
    assert!(m["step_us"]["p90"].as_f64().is_some());

    // The same run again is refused, and the results are untouched.
    let before = std::fs::read(out.join("metrics.json")).unwrap();
    let (code, _, stderr) = simulate6(&dir, &out, &[]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("already holds results"), "{stderr}");
    assert_eq!(std::fs::read(out.join("metrics.json")).unwrap(), before);

    // The washout through the same loop, without plots.
    let wout = dir.join("washout");
    let (code, stdout, stderr) = simulate6(&dir, &wout, &["--algorithm", "washout", "--no-plots"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(wout.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["algorithm"], "washout");
    assert_eq!(m["channels"].as_object().unwrap().len(), 4);
    assert!(!wout.join("sensations-lateral.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_box_that_is_not_certified_is_an_error_naming_the_field() {
    let dir = inputs("badbox");
    std::fs::write(
        dir.join("six.toml"),
        "[longitudinal]\nnp = 60\nnc = 3\n[lateral]\nnp = 60\nnc = 3\n[lateral.limits]\nx_max = 0.5\n",
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, stderr) = simulate6(&dir, &out, &[]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("lateral.limits.translation_max"),
        "{stderr}"
    );
    assert!(stderr.contains("not"), "{stderr}");
    assert!(!out.exists(), "nothing is written");
    // A field that no channel has.
    std::fs::write(dir.join("six.toml"), "[lateral]\nnp_typo = 3\n").unwrap();
    let (code, _, stderr) = simulate6(&dir, &out, &[]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("np_typo"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn write_config_round_trips_and_never_overwrites() {
    let dir = inputs("wcfg");
    let path = dir.join("default.toml");
    let (code, _, stderr) = run(mca!()
        .args(["simulate", "--channels", "all", "--write-config"])
        .arg(&path));
    assert_eq!(code, Some(0), "{stderr}");
    let text = std::fs::read_to_string(&path).unwrap();
    for c in CHANNELS {
        assert!(text.contains(&format!("[{c}]")), "{text}");
    }
    let (code, _, stderr) = run(mca!()
        .args(["simulate", "--channels", "all", "--write-config"])
        .arg(&path));
    assert_eq!(code, Some(1));
    assert!(stderr.contains("already exists"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
    // The written default is a valid configuration (short horizons for speed).
    let out = dir.join("out");
    let (code, stdout, stderr) = run(mca!()
        .args(["simulate", "--channels", "all"])
        .arg("--scenario")
        .arg(dir.join("drive.csv"))
        .arg("--config")
        .arg(&path)
        .args([
            "--np",
            "60",
            "--nc",
            "3",
            "--samples",
            "200",
            "--no-plots",
            "--out",
        ])
        .arg(&out));
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let (_, rows) = header(&out.join("pose.csv"));
    assert_eq!(rows, 200);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare6_names_a_winner_per_channel_and_criterion() {
    let dir = inputs("cmp");
    let out = dir.join("out");
    let (code, stdout, stderr) = run(mca!()
        .args(["compare", "--channels", "all"])
        .arg("--scenario")
        .arg(dir.join("drive.csv"))
        .arg("--config")
        .arg(dir.join("six.toml"))
        .arg("--out")
        .arg(&out));
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let md = std::fs::read_to_string(out.join("compare6.md")).unwrap();
    assert!(md.contains("## Winners"), "{md}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare6.json")).unwrap()).unwrap();
    let ch = j["channels"].as_object().unwrap();
    assert_eq!(ch.len(), 4);
    for c in CHANNELS {
        assert!(stdout.contains(c), "{stdout}");
        for k in ["rmse_f_hat", "cc_f_hat", "rmse_w_hat", "cc_w_hat"] {
            let w = ch[c]["winner"][k].as_str().unwrap();
            assert!(
                ["mpc", "washout", "tie", "n/a"].contains(&w),
                "{c} {k}: {w}"
            );
        }
    }
    // The lateral channel is driven: both RMSEs are defined and someone wins.
    assert_ne!(ch["lateral"]["winner"]["rmse_f_hat"], "n/a");
    // The yaw channel senses no specific force: a tie at zero.
    assert_eq!(ch["yaw"]["winner"]["rmse_f_hat"], "tie");
    let (code, _, stderr) = run(mca!()
        .args(["compare", "--channels", "all"])
        .arg("--scenario")
        .arg(dir.join("drive.csv"))
        .arg("--config")
        .arg(dir.join("six.toml"))
        .arg("--out")
        .arg(&out));
    assert_eq!(code, Some(1));
    assert!(stderr.contains("already holds results"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_six_dof_prints_numbers() {
    let dir = inputs("bench");
    let (code, stdout, stderr) = run(mca!()
        .args([
            "bench",
            "--channels",
            "all",
            "--horizons",
            "60x3,80x4",
            "--steps",
            "150",
            "--warmup",
            "30",
            "--scenario",
        ])
        .arg(dir.join("drive.csv")));
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let rows: Vec<Vec<f64>> = stdout
        .lines()
        .filter_map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .map(str::parse)
                .collect::<Result<_, _>>()
                .ok()?;
            (v.len() == 11).then_some(v)
        })
        .collect();
    assert_eq!(rows.len(), 2, "{stdout}");
    assert_eq!((rows[0][0], rows[0][1]), (60.0, 3.0));
    for r in &rows {
        // median ≤ p90 ≤ p99 ≤ max, all positive
        assert!(
            r[3] > 0.0 && r[3] <= r[4] && r[4] <= r[5] && r[5] <= r[6],
            "{r:?}"
        );
    }
    let (code, stdout, stderr) = run(mca!()
        .args([
            "bench",
            "--channels",
            "all",
            "--horizons",
            "60x3",
            "--steps",
            "50",
            "--warmup",
            "10",
            "--json",
            "--scenario",
        ])
        .arg(dir.join("drive.csv")));
    assert_eq!(code, Some(0), "{stderr}");
    let j: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(j["steps"], 50);
    assert!(j["median_us"].as_f64().unwrap() > 0.0);
    assert_eq!(j["channel_median_us"].as_object().unwrap().len(), 4);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate6_runs_the_builtin_lap_by_default() {
    let dir = inputs("lap");
    let out = dir.join("out");
    let (code, stdout, stderr) = run(mca!()
        .args(["simulate", "--channels", "all"])
        .arg("--config")
        .arg(dir.join("six.toml"))
        .args(["--samples", "1500", "--no-plots", "--out"])
        .arg(&out));
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["scenario"], "builtin-lap");
    assert_eq!(m["samples"], 1500);
    assert_eq!(m["violations"], 0);
    // By 15 s the lap has launched and turned: the longitudinal, lateral and yaw channels move.
    for (c, key) in [
        ("longitudinal", "rmse_f_hat"),
        ("lateral", "rmse_f_hat"),
        ("yaw", "rmse_w_hat"),
    ] {
        assert!(
            m["channels"][c]["metrics"][key].as_f64().unwrap() > 0.0,
            "{c}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A `limits = "legs"` configuration runs through `simulate` and `bench` (the coupled QP and the
/// leg-space envelope need the channel MPCs themselves, which the progress counting leaves
/// alone: it observes the loop), with no leg outside its stroke.
#[test]
fn a_legs_configuration_simulates_and_benches() {
    let dir = inputs("legs");
    let mut toml = std::fs::read_to_string(dir.join("six.toml")).unwrap();
    toml.insert_str(0, "limits = \"legs\"\n");
    std::fs::write(dir.join("six.toml"), toml).unwrap();
    let out = dir.join("out");
    let (code, stdout, stderr) = simulate6(&dir, &out, &["--no-plots"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["config"]["limits"], "legs");
    assert_eq!(
        (m["samples"].as_u64(), m["leg_violations"].as_u64()),
        (Some(401), Some(0))
    );
    assert_eq!(header(&out.join("pose.csv")).1, 401);
    let (code, stdout, stderr) = run(mca!()
        .args([
            "bench",
            "--channels",
            "all",
            "--json",
            "--warmup",
            "10",
            "--steps",
            "100",
        ])
        .arg("--scenario")
        .arg(dir.join("drive.csv"))
        .arg("--config")
        .arg(dir.join("six.toml"))
        .args(["--horizons", "60x3"]));
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let j: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(
        (j["steps"].as_u64(), j["leg_violations"].as_u64()),
        (Some(100), Some(0))
    );
    let _ = std::fs::remove_dir_all(&dir);
}
