//! `mca omct` end to end: the outputs (CSV rows and columns, JSON, one Bode sheet per test of
//! every channel tested, the legend beside the charts), `--channels`, the refusal to replace
//! results without `--force`, and bad input as errors (status 1).

use mca_test_support::cli::temp_path;
use mca_test_support::mca;

const TESTS: [&str; 20] = [
    "surge",
    "pitch",
    "pitch-to-surge",
    "surge-to-pitch",
    "sensed-surge",
    "sensed-pitch",
    "sensed-pitch-to-surge",
    "sensed-surge-to-pitch",
    "sway",
    "roll",
    "roll-to-sway",
    "sway-to-roll",
    "sensed-sway",
    "sensed-roll",
    "sensed-roll-to-sway",
    "sensed-sway-to-roll",
    "heave",
    "sensed-heave",
    "yaw",
    "sensed-yaw",
];

/// The tests of the lateral channel.
const LATERAL: [&str; 8] = [
    "sway",
    "roll",
    "roll-to-sway",
    "sway-to-roll",
    "sensed-sway",
    "sensed-roll",
    "sensed-roll-to-sway",
    "sensed-sway-to-roll",
];

#[test]
fn omct_writes_csv_json_and_bode_sheets_and_refuses_to_overwrite() {
    let out = temp_path("both");
    let o = mca!()
        .args(["omct", "--frequencies", "1,10", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stdout}\n{stderr}");
    assert!(stderr.contains("cost estimate"), "{stderr}");
    assert!(
        stdout.contains("washout") && stdout.contains("linear"),
        "{stdout}"
    );

    let csv = std::fs::read_to_string(out.join("omct.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in [
        "test",
        "algorithm",
        "frequency_rad_s",
        "gain",
        "phase_deg",
        "distortion",
        "limited_steps",
    ] {
        assert!(header.contains(&c), "missing column {c}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 20 tests of the four channels × 2 frequencies × 2 algorithms (the MPC of the
    // configurations and the washout).
    assert_eq!(rows.len(), 20 * 2 * 2);
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (it, ia, ig, iw) = (
        col("test"),
        col("algorithm"),
        col("gain"),
        col("frequency_rad_s"),
    );
    for t in TESTS {
        assert_eq!(rows.iter().filter(|r| r[it] == t).count(), 4, "{t}");
    }
    // The washout's direct surge gain at 10 rad/s: the high-pass passes, below s_t = 0.2.
    let g: f64 = rows
        .iter()
        .find(|r| r[it] == "surge" && r[ia] == "washout" && r[iw] == "10")
        .unwrap()[ig]
        .parse()
        .unwrap();
    assert!(g > 0.1 && g < 0.2, "{g}");
    // The washout is the same on the lateral channel (its frame is the longitudinal form): the
    // sway test measures what the surge test does.
    let gain = |t: &str, a: &str, w: &str| -> f64 {
        rows.iter()
            .find(|r| r[it] == t && r[ia] == a && r[iw] == w)
            .unwrap()[ig]
            .parse()
            .unwrap()
    };
    assert_eq!(gain("sway", "washout", "10"), g);
    // Each row names its channel and its input.
    let (ic, ii) = (col("channel"), col("input"));
    for r in &rows {
        let (c, i) = match r[it].trim_start_matches("sensed-") {
            "surge" | "surge-to-pitch" => ("longitudinal", "surge"),
            "pitch" | "pitch-to-surge" => ("longitudinal", "pitch"),
            "sway" | "sway-to-roll" => ("lateral", "sway"),
            "roll" | "roll-to-sway" => ("lateral", "roll"),
            "heave" => ("vertical", "heave"),
            "yaw" => ("yaw", "yaw"),
            other => panic!("{other}"),
        };
        assert_eq!((r[ic], r[ii]), (c, i), "{r:?}");
    }

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("omct.json")).unwrap()).unwrap();
    let algos = json["algorithms"].as_array().unwrap();
    assert_eq!(algos.len(), 2);
    assert_eq!(algos[1]["kind"], "washout");
    assert_eq!(algos[1]["linear"], true);
    assert_eq!(
        algos[1]["report"]["points"].as_array().unwrap().len(),
        20 * 2
    );
    assert_eq!(algos[0]["channel_mpcs"].as_array().unwrap().len(), 4);
    assert!(json["config"].as_str().unwrap().contains("np"));
    assert!(
        json["six_dof_config"]
            .as_str()
            .unwrap()
            .contains("[lateral")
    );
    assert_eq!(json["tests"].as_array().unwrap().len(), 20);
    for t in TESTS {
        let s = std::fs::read_to_string(out.join(format!("{t}.svg"))).unwrap();
        assert!(s.starts_with("<svg") && s.contains("polyline"), "{t}");
        assert!(s.contains("washout"), "{t}: legend");
        // The legend's labels are drawn right of the charts (x > 900 of 1160 px), off the
        // curves.
        let at = s
            .find("washout\n</text>")
            .unwrap_or_else(|| panic!("{t}: no legend label"));
        let tag = &s[s[..at].rfind("<text").unwrap()..at];
        let x: f64 = tag
            .split("x=\"")
            .nth(1)
            .and_then(|v| v.split('"').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{t}: {tag}"));
        assert!(x > 900.0, "{t}: legend at x = {x}");
    }

    // Results are not replaced without --force.
    let o = mca!()
        .args([
            "omct",
            "--algorithm",
            "washout",
            "--frequencies",
            "1",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("--force"), "{stderr}");
    let o = mca!()
        .args([
            "omct",
            "--algorithm",
            "washout",
            "--frequencies",
            "1",
            "--force",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(out.join("omct.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 20);

    // One channel: its tests only, and --force removes the sheets of the others.
    let o = mca!()
        .args([
            "omct",
            "--algorithm",
            "washout",
            "--channels",
            "lateral",
            "--frequencies",
            "1",
            "--force",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("roll to sway") && !stdout.contains("surge"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("omct.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8);
    for t in TESTS {
        assert_eq!(
            out.join(format!("{t}.svg")).exists(),
            LATERAL.contains(&t),
            "{t}"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Large amplitudes: the washout's limits act; the command says so on stderr and in its
/// summary. A tilt-rate limit is not a safety matter (status 0); the envelope acting is
/// (status 4, as in every command).
#[test]
fn omct_reports_limits_that_acted() {
    let out = temp_path("limits");
    for (w, amp, code) in [("5", "3", 0), ("1", "20", 4)] {
        let o = mca!()
            .args([
                "omct",
                "--algorithm",
                "washout",
                "--frequencies",
                w,
                "--surge-amplitude",
                amp,
                "--force",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{stderr}");
        assert!(stderr.contains("describing function"), "{stderr}");
        assert_eq!(stderr.contains("safety envelope"), code == 4, "{stderr}");
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(stdout.contains("LIMITS ACTED"), "{stdout}");
        let csv = std::fs::read_to_string(out.join("omct.csv")).unwrap();
        assert!(
            csv.contains("tilt rate") || csv.contains("f_s clip"),
            "{csv}"
        );
    }
    // A roll amplitude beyond the lateral MPC's limits: the warning names the roll input and
    // its flag.
    let o = mca!()
        .args([
            "omct",
            "--algorithm",
            "mpc",
            "--channels",
            "lateral",
            "--frequencies",
            "3",
            "--roll-amplitude",
            "0.05",
            // A tenth of the default sway: the lateral MPC's prior meets the stroke at the
            // default one (docs/omct.md), and the warning names the first input that acted.
            "--sway-amplitude",
            "0.05",
            "--force",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("describing function") && stderr.contains("--roll-amplitude"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn omct_bad_input_is_an_error() {
    let out = temp_path("bad");
    let cfg = std::env::temp_dir().join(format!("mca-cli-omct-{}-bad.toml", std::process::id()));
    std::fs::write(&cfg, "np = 3\nnc = 5\n").unwrap();
    let six = std::env::temp_dir().join(format!("mca-cli-omct-{}-six.toml", std::process::id()));
    std::fs::write(&six, "[lateral.limits]\nx_max = 0.5\n").unwrap();
    let six_long =
        std::env::temp_dir().join(format!("mca-cli-omct-{}-six-long.toml", std::process::id()));
    std::fs::write(&six_long, "[longitudinal]\nnp = 300\n").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--frequencies".into(), "1,0.5".into()], "increase"),
        (vec!["--frequencies".into(), "abc".into()], "abc"),
        (
            vec!["--frequencies".into(), "500".into()],
            "samples per period",
        ),
        (vec!["--surge-amplitude=-1".into()], "surge_amplitude"),
        (
            vec!["--pitch-amplitude".into(), "0".into()],
            "pitch_amplitude",
        ),
        (vec!["--config".into(), cfg.display().to_string()], "nc"),
        (
            vec!["--config".into(), "/nonexistent/c.toml".into()],
            "cannot read",
        ),
        (
            vec![
                "--algorithm".into(),
                "washout".into(),
                "--reference".into(),
                "preview".into(),
            ],
            "--reference",
        ),
        (vec!["--reference".into(), "decay,decay".into()], "twice"),
        (vec!["--channels".into(), "yaw,yaw".into()], "twice"),
        (vec!["--channels".into(), "pitch".into()], "pitch"),
        (
            vec!["--sway-amplitude".into(), "0".into()],
            "sway_amplitude",
        ),
        (vec!["--roll-amplitude=-1".into()], "roll_amplitude"),
        (
            vec!["--heave-amplitude".into(), "inf".into()],
            "heave_amplitude",
        ),
        (
            vec!["--yaw-amplitude".into(), "NaN".into()],
            "yaw_amplitude",
        ),
        (
            vec!["--config".into(), six.display().to_string()],
            "lateral.limits",
        ),
        (
            vec![
                "--channels".into(),
                "lateral".into(),
                "--config".into(),
                cfg.display().to_string(),
            ],
            "--config",
        ),
    ];
    for (args, needle) in cases {
        let o = mca!()
            .arg("omct")
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(
            matches!(o.status.code(), Some(1) | Some(2)),
            "{args:?}: {:?} {stderr}",
            o.status
        );
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(!out.join("omct.csv").exists(), "{args:?}");
    }
    // A 6-DoF --config gives every channel its table, the longitudinal one included.
    let o = mca!()
        .args([
            "omct",
            "--algorithm",
            "mpc",
            "--channels",
            "longitudinal,yaw",
        ])
        .args(["--frequencies", "1", "--config"])
        .arg(&six_long)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("omct.json")).unwrap()).unwrap();
    let mpcs = json["algorithms"][0]["channel_mpcs"].as_array().unwrap();
    assert_eq!(mpcs[0]["channel"], "longitudinal");
    assert_eq!(mpcs[0]["np"], 300, "{mpcs:?}");
    assert_eq!(json["six_dof_config_file"], six_long.display().to_string());
    assert!(json["config_file"].is_null());
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_file(&cfg);
    let _ = std::fs::remove_file(&six);
    let _ = std::fs::remove_file(&six_long);
    let _ = std::fs::remove_dir_all(&out);
}

/// A `limits = "legs"` configuration: its coupled 6-DoF MPC and the 6-DoF washout measured on
/// the whole platform, beside the box MPC at the same horizons; every test of every channel,
/// no leg violation in any run (exact inverse kinematics, counted per run in the JSON); the
/// 6-DoF washout's longitudinal responses are the channel washout's of a plain `mca omct`
/// (nothing acts at these amplitudes: driving one axis of the platform is the channel); the
/// legs and box MPCs are different algorithms (their heave responses differ, the box's heave
/// limit being 2.92 cm against 15 cm); `--reference` is refused with a legs configuration.
#[test]
fn omct_of_a_legs_configuration_runs_on_the_whole_platform() {
    let out = temp_path("legs");
    std::fs::create_dir_all(&out).unwrap();
    let cfg = out.join("legs.toml");
    let mut text = String::from("limits = \"legs\"\n");
    for c in ["longitudinal", "lateral", "vertical", "yaw"] {
        text.push_str(&format!("[{c}]\nnp = 60\nnc = 3\n"));
    }
    std::fs::write(&cfg, text).unwrap();
    let res = out.join("res");
    let o = mca!()
        .args(["omct", "--frequencies", "1,10", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&res)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let rows = |dir: &std::path::Path| -> (Vec<String>, Vec<Vec<String>>) {
        let csv = std::fs::read_to_string(dir.join("omct.csv")).unwrap();
        let mut l = csv.lines();
        let header = l.next().unwrap().split(',').map(String::from).collect();
        let rows = l
            .map(|r| r.split(',').map(String::from).collect())
            .collect();
        (header, rows)
    };
    let (header, legs_rows) = rows(&res);
    let col = |n: &str| header.iter().position(|c| c == n).unwrap();
    let (it, ia, iw, ig) = (
        col("test"),
        col("algorithm"),
        col("frequency_rad_s"),
        col("gain"),
    );
    let algos = [
        "mpc6 legs 60x3 (decay-next)",
        "mpc box 60x3 (decay-next)",
        "washout6 legs",
    ];
    assert_eq!(legs_rows.len(), TESTS.len() * 2 * algos.len());
    for a in algos {
        for t in TESTS {
            assert_eq!(
                legs_rows
                    .iter()
                    .filter(|r| r[ia] == a && r[it] == t)
                    .count(),
                2,
                "{a} {t}"
            );
        }
    }
    let gain = |rows: &[Vec<String>], t: &str, a: &str, w: &str| -> f64 {
        rows.iter()
            .find(|r| r[it] == t && r[ia] == a && r[iw] == w)
            .unwrap_or_else(|| panic!("{t} {a} {w}"))[ig]
            .parse()
            .unwrap()
    };
    // Every run's legs, checked by inverse kinematics: none out.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(res.join("omct.json")).unwrap()).unwrap();
    let algs = json["algorithms"].as_array().unwrap();
    assert_eq!(algs.len(), 3);
    for a in algs {
        let runs = a["report"]["runs"].as_array().unwrap();
        // One run per input axis (six) and frequency.
        assert_eq!(runs.len(), 6 * 2, "{}", a["label"]);
        for r in runs {
            assert_eq!(r["leg_violations"].as_u64(), Some(0), "{r}");
        }
        assert_eq!(a["safe"].as_bool(), Some(true), "{}", a["label"]);
    }
    // The plain channel washout of the longitudinal channel.
    let plain = out.join("plain");
    let o = mca!()
        .args([
            "omct",
            "--algorithm",
            "washout",
            "--channels",
            "longitudinal",
            "--frequencies",
            "1,10",
            "--out",
        ])
        .arg(&plain)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (_, plain_rows) = rows(&plain);
    for t in [
        "surge",
        "pitch",
        "pitch-to-surge",
        "surge-to-pitch",
        "sensed-surge",
    ] {
        for w in ["1", "10"] {
            let (x, y) = (
                gain(&legs_rows, t, "washout6 legs", w),
                gain(&plain_rows, t, "washout", w),
            );
            assert!((x - y).abs() <= 1e-9 * y.abs(), "{t} at {w}: {x} vs {y}");
        }
    }
    let (l, b) = (
        gain(&legs_rows, "heave", algos[0], "1"),
        gain(&legs_rows, "heave", algos[1], "1"),
    );
    assert!((l - b).abs() > 0.05 * b, "legs {l} vs box {b}");
    // --reference is the file's business with legs.
    let o = mca!()
        .args([
            "omct",
            "--reference",
            "constant",
            "--frequencies",
            "1",
            "--config",
        ])
        .arg(&cfg)
        .arg("--out")
        .arg(out.join("ref"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("legs"));
}

/// A longitudinal `--config` with another sample time than the 6-DoF defaults the other channels
/// are tested with is refused before any work, by a message that names the flag that exists.
#[test]
fn a_longitudinal_config_with_another_dt_than_the_other_channels_is_refused() {
    let dir = temp_path("omct-dt");
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("dt02.toml");
    std::fs::write(&cfg, "dt = 0.02\n").unwrap();
    let o = mca!()
        .args([
            "omct",
            "--channels",
            "longitudinal,lateral",
            "--frequencies",
            "1",
        ])
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains(
            "the lateral channel's dt = 0.01 s differs from the longitudinal channel's 0.02 s"
        ),
        "{e}"
    );
    assert!(e.contains("give a 6-DoF --config"), "{e}");
    assert!(!e.contains("--six-dof-config"), "{e}");
    assert!(!dir.join("out").exists(), "nothing written");
}
