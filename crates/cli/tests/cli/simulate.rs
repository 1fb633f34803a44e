//! Runs the `mca` binary end to end: simulate on the built-in drive and on a CSV, bad input,
//! bench --json and export-qp.

use mca_test_support::cli::temp_path;
use mca_test_support::mca;

const COLUMNS: [&str; 10] = [
    "t",
    "a_x_cmd",
    "w_pitch_cmd",
    "f_hat_ref",
    "w_hat_ref",
    "f_hat",
    "w_hat",
    "x",
    "v",
    "theta",
];

fn check_outputs(out: &std::path::Path, rows: usize) {
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in COLUMNS {
        assert!(header.contains(&c), "missing column {c}");
    }
    let data: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(data.len(), rows);
    // Platform at rest at t0.
    let ix = header.iter().position(|c| *c == "x").unwrap();
    assert_eq!(data[0][ix], 0.0);
    // Inside the workspace.
    assert!(data.iter().all(|r| r[ix].abs() <= 0.15 + 1e-9));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert!(
        m["channels"]["longitudinal"]["metrics"]["rmse_w_hat"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert_eq!(
        m["channels"]["longitudinal"]["metrics"]["workspace_violations"].as_u64(),
        Some(0)
    );
    for svg in ["sensations.svg", "errors.svg", "platform.svg"] {
        let s = std::fs::read_to_string(out.join(svg)).unwrap();
        assert!(s.starts_with("<svg") && s.contains("polyline"), "{svg}");
    }
}

#[test]
fn simulate_builtin_and_csv() {
    let out = temp_path("builtin");
    let st = mca!()
        .args([
            "simulate",
            "--scenario",
            "builtin",
            "--np",
            "100",
            "--nc",
            "3",
            "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    check_outputs(&out, 3501);

    // A 2 s CSV recording sampled at 50 Hz with columns in another order, resampled to 100 Hz.
    let dir = temp_path("csv");
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("w_pitch,t,a_x,theta\n");
    for i in 0..=100 {
        let t = i as f64 * 0.02;
        let a = if t > 0.5 { 2.0 } else { 0.0 };
        csv.push_str(&format!(
            "{},{t},{a},{}\n",
            0.01 * (t * 3.0).sin(),
            0.002 * a
        ));
    }
    let file = dir.join("drive.csv");
    std::fs::write(&file, csv).unwrap();
    let out2 = dir.join("out");
    let st = mca!()
        .args(["simulate", "--np", "80", "--nc", "4", "--scenario"])
        .arg(&file)
        .arg("--out")
        .arg(&out2)
        .status()
        .unwrap();
    assert!(st.success());
    check_outputs(&out2, 201);
}

#[test]
fn bad_input_fails_cleanly_without_output() {
    let dir = temp_path("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.csv");
    std::fs::write(&file, "t,a_x,w_pitch\n0,0,0\n0.01,zz,0\n").unwrap();
    let out = dir.join("out");
    let o = mca!()
        .args(["simulate", "--np", "50", "--nc", "3", "--scenario"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("line 3") && err.contains("a_x"), "{err}");
    assert!(!out.join("trajectory.csv").exists());
    assert!(!out.join("metrics.json").exists());

    let o = mca!()
        .args(["simulate", "--np", "3", "--nc", "9", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nc"));

    let cfg = dir.join("c.toml");
    std::fs::write(&cfg, "[weights]\nw_hat = -1.0\n").unwrap();
    let o = mca!()
        .args(["simulate", "--np", "30", "--nc", "3", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("weights.w_hat"));

    let o = mca!().args(["simulate", "--np", "x"]).output().unwrap();
    assert!(!o.status.success());
    assert!(!out.join("trajectory.csv").exists());
}

#[test]
fn bench_json_and_export() {
    let o = mca!()
        .args([
            "bench",
            "--horizons",
            "60x3,80x4",
            "--steps",
            "50",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2);
    for (l, (np, nc)) in lines.iter().zip([(60, 3), (80, 4)]) {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        for k in [
            "np",
            "nc",
            "n",
            "m",
            "setup_ms",
            "median_us",
            "p99_us",
            "max_us",
            "iterations_median",
        ] {
            assert!(v.get(k).is_some(), "key {k}");
        }
        assert_eq!(v["np"].as_u64(), Some(np));
        // The default's inputs are [a_x, ω_tilt, ω_rot] (the tilt split): n = 3·Nc.
        assert_eq!(v["n"].as_u64(), Some(3 * nc));
    }
    let bad = mca!()
        .args(["bench", "--horizons", "60by3"])
        .output()
        .unwrap();
    assert!(!bad.status.success());

    let out = temp_path("export");
    let st = mca!()
        .args([
            "export-qp",
            "--np",
            "60",
            "--nc",
            "3",
            "--steps",
            "20",
            "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    for f in [
        "H.npy",
        "A.npy",
        "g.npy",
        "lo.npy",
        "hi.npy",
        "z.npy",
        "step_us.npy",
        "meta.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let g = std::fs::read(out.join("g.npy")).unwrap();
    let hl = u16::from_le_bytes([g[8], g[9]]) as usize;
    let header = std::str::from_utf8(&g[10..10 + hl]).unwrap();
    // n = 3·Nc = 9 variables (the default's tilt split: inputs [a_x, ω_tilt, ω_rot]).
    assert!(header.contains("(20, 9)"), "{header}");
    assert_eq!(g.len() - 10 - hl, 20 * 9 * 8);

    // --reduced: the same QPs on the rows the solver keeps (the implied rows left out).
    let red = temp_path("export-reduced");
    let st = mca!()
        .args([
            "export-qp",
            "--np",
            "60",
            "--nc",
            "3",
            "--steps",
            "20",
            "--reduced",
            "--out",
        ])
        .arg(&red)
        .status()
        .unwrap();
    assert!(st.success());
    let meta = |d: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("meta.json")).unwrap()).unwrap()
    };
    let (mf, mr) = (meta(&out), meta(&red));
    let m_full = mf["m"].as_u64().unwrap() as usize;
    let m_red = mr["m"].as_u64().unwrap() as usize;
    assert_eq!(mf["m_full"].as_u64(), Some(m_full as u64));
    assert_eq!(mr["m_full"].as_u64(), Some(m_full as u64));
    assert!(m_red < m_full, "{m_red} of {m_full}");
    let rows: Vec<usize> =
        serde_json::from_str(&std::fs::read_to_string(red.join("rows.json")).unwrap()).unwrap();
    assert_eq!(rows.len(), m_red);
    assert!(rows.windows(2).all(|w| w[0] < w[1]) && rows[m_red - 1] < m_full);
    // same closed loop, same solutions; the kept bounds are the full ones at `rows`
    let data = |d: &std::path::Path, f: &str| -> Vec<f64> {
        let b = std::fs::read(d.join(f)).unwrap();
        let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
        b[10 + hl..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    };
    assert_eq!(data(&out, "z.npy"), data(&red, "z.npy"));
    for f in ["lo.npy", "hi.npy"] {
        let (full, kept) = (data(&out, f), data(&red, f));
        assert_eq!(kept.len(), 20 * m_red);
        for k in 0..20 {
            for (r, &i) in rows.iter().enumerate() {
                assert_eq!(
                    kept[k * m_red + r].to_bits(),
                    full[k * m_full + i].to_bits()
                );
            }
        }
    }
    let (af, ar) = (data(&out, "A.npy"), data(&red, "A.npy"));
    for (r, &i) in rows.iter().enumerate() {
        assert_eq!(ar[r * 9..(r + 1) * 9], af[i * 9..(i + 1) * 9]);
    }
}

#[test]
fn simulate_washout_baseline() {
    let out = temp_path("washout");
    let st = mca!()
        .args([
            "simulate",
            "--algorithm",
            "washout",
            "--scenario",
            "builtin",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    check_outputs(&out, 3501);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["algorithm"].as_str(), Some("washout"));
    // The washout commands differ from the MPC's: its sensed specific force tracks the
    // reference with a correlation the MPC does not reach on this drive (docs/washout.md).
    assert!(
        m["channels"]["longitudinal"]["metrics"]["cc_f_hat"]
            .as_f64()
            .unwrap()
            > 0.5
    );

    // A washout parameter file with a bad value is refused, naming the field, with no output.
    let bad = temp_path("washout-bad");
    std::fs::create_dir_all(&bad).unwrap();
    let cfg = bad.join("washout.toml");
    std::fs::write(&cfg, "[tilt]\nrate_max = -1.0\n").unwrap();
    let out2 = bad.join("out");
    let st = mca!()
        .args(["simulate", "--algorithm", "washout", "--washout-config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out2)
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("rate_max"), "{err}");
    assert!(!out2.join("metrics.json").exists());
}

/// `metrics.json` of `mca simulate ARGS --no-plots --out OUT`, run to success.
fn simulate_report(out: &std::path::Path, args: &[&str]) -> serde_json::Value {
    let o = mca!()
        .arg("simulate")
        .args(args)
        .args(["--no-plots", "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap()
}

/// The keys of a JSON object.
fn keys(v: &serde_json::Value) -> Vec<&str> {
    v.as_object().unwrap().keys().map(String::as_str).collect()
}

/// One schema: a single-channel run and a four-channel run write the same top-level keys and
/// the same keys per channel; the single-channel report holds its one channel, whose metrics
/// are the library's run of the same configuration over the same drive.
#[test]
fn single_and_four_channel_reports_share_one_schema() {
    use mca_cueing::{Channel, CueingConfig, Recording};
    let dir = temp_path("one-schema");
    let short = ["--np", "60", "--nc", "3", "--samples", "400"];
    let one = simulate_report(
        &dir.join("one"),
        &[&["--scenario", "builtin"], &short[..]].concat(),
    );
    let four = simulate_report(
        &dir.join("four"),
        &[
            &["--channels", "all", "--scenario", "builtin-lap"],
            &short[..],
        ]
        .concat(),
    );
    assert_eq!(keys(&one), keys(&four));
    assert_eq!(keys(&one["channels"]), ["longitudinal"]);
    assert_eq!(keys(&four["channels"]).len(), 4);
    let per_channel = keys(&one["channels"]["longitudinal"]);
    for (c, ch) in four["channels"].as_object().unwrap() {
        assert_eq!(keys(ch), per_channel, "{c}");
        assert_eq!(
            keys(&ch["metrics"]),
            keys(&one["channels"]["longitudinal"]["metrics"])
        );
    }
    assert_eq!(keys(&one["step_us"]), keys(&four["step_us"]));
    // The single-channel box: its limits on surge and pitch, 0 elsewhere.
    let cfg = CueingConfig {
        np: 60,
        nc: 3,
        ..Default::default()
    }
    .validate()
    .unwrap();
    let l = cfg.limits();
    let want = [l.translation_max, 0.0, 0.0, 0.0, l.rotation_max, 0.0];
    assert_eq!(one["position_box"], serde_json::json!(want));
    // The configuration written is the one the library runs.
    let back: CueingConfig = serde_json::from_value(one["config"].clone()).unwrap();
    assert_eq!(&back, cfg.config());
    let drive = Recording::builtin(cfg.dt())
        .unwrap()
        .truncated(400)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let sim = mca_cueing::simulate(&cfg, &drive).unwrap();
    // Through the same text, so that both numbers are parsed alike; the wall-clock step
    // times differ from run to run.
    let text = serde_json::to_string(&sim.metrics).unwrap();
    let mut lib: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut cli = one["channels"]["longitudinal"]["metrics"].clone();
    for m in [&mut lib, &mut cli] {
        m.as_object_mut().unwrap().remove("step_us").unwrap();
    }
    assert_eq!(cli, lib);
    assert_eq!(one["samples"], 400);
    let _ = std::fs::remove_dir_all(&dir);
}
