//! Through the `mca` binary: exit statuses and messages — a tuning
//! target the channel lacks is refused up front, every `best.toml` of `mca tune` loads in the
//! command the docs name, implausible samples of a tuning drive give status 5, finite values are
//! clipped by the plausibility guard whichever column they are in, and the messages name the
//! flag, print numbers compactly and hint at the right command.

use mca_test_support::cli::{code, json, repo, stderr, stdout, temp_dir};
use mca_test_support::mca;
use std::path::Path;
use std::process::Output;

fn run(args: &[&str]) -> Output {
    mca!().args(args).output().unwrap()
}

/// A recording `t,a_x,w_pitch,theta` of `rows` rows 0.01 s apart, a gentle drive with
/// `column` set to `value` at row `at` (if given).
fn drive(path: &Path, rows: usize, spike: Option<(&str, &str, usize)>) {
    let mut s = String::from("t,a_x,w_pitch,theta\n");
    for k in 0..rows {
        let t = k as f64 * 0.01;
        let mut v = [
            format!("{}", 1.5 * (0.8 * t).sin()),
            format!("{}", 0.02 * (1.3 * t).sin()),
            format!("{}", 0.01 * (0.5 * t).sin()),
        ];
        if let Some((col, val, at)) = spike {
            if k == at {
                let i = ["a_x", "w_pitch", "theta"]
                    .iter()
                    .position(|c| *c == col)
                    .unwrap();
                v[i] = val.to_string();
            }
        }
        s.push_str(&format!("{t},{},{},{}\n", v[0], v[1], v[2]));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn tune_refuses_a_target_the_channel_lacks_before_any_work() {
    let d = temp_dir("lacks");
    for (target, channel, needs) in [
        ("tilt", "yaw", "tilt coordination"),
        ("tilt", "vertical", "tilt coordination"),
        ("pitch-target", "vertical", "tilt coordination"),
        ("pitch-target", "yaw", "tilt coordination"),
        ("excess", "yaw", "translation"),
    ] {
        let out = d.join(format!("{target}-{channel}"));
        let o = mca!()
            .args([
                "tune",
                "--tune",
                target,
                "--channel",
                channel,
                "--algo",
                "ga",
            ])
            .args(["--pop", "4", "--iters", "1", "--runs", "1", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(code(&o), 1, "{target} on {channel}: {err}");
        assert!(
            err.contains(&format!(
                "--tune {target} cannot be tuned on the {channel} channel"
            )) && err.contains(needs),
            "{err}"
        );
        // Up front: no estimate, no candidate, nothing written.
        assert!(!err.contains("cost estimate"), "{err}");
        assert!(!out.join("best.json").exists());
    }
    // The same target on a channel that has it is accepted (and runs).
    let out = d.join("tilt-lateral");
    let o = mca!()
        .args([
            "tune",
            "--tune",
            "tilt",
            "--channel",
            "lateral",
            "--algo",
            "ga",
        ])
        .args([
            "--pop",
            "4",
            "--iters",
            "1",
            "--runs",
            "1",
            "--samples",
            "3000",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!stderr(&o).contains("cannot be tuned"), "{}", stderr(&o));
    assert!(out.join("best.json").exists(), "{}", stderr(&o));
}

/// `mca tune --tune predictor --channel C` with a tiny budget; its `best.toml` must load in
/// `mca simulate --channels all --config` (docs/cli.md) with the tuned values in the channel's table.
fn tuned_channel_loads_in_simulate6(channel: &str) {
    let d = temp_dir(&format!("best-{channel}"));
    let t = d.join("tune");
    // The start of the lap: the configuration is what is checked, not the fit (its first heave
    // is at 51 s; a drive without the channel's motion cannot be tuned).
    let samples = if channel == "vertical" {
        "6000"
    } else {
        "3000"
    };
    let o = mca!()
        .args([
            "tune",
            "--tune",
            "predictor",
            "--channel",
            channel,
            "--algo",
            "ga",
        ])
        .args([
            "--pop",
            "4",
            "--iters",
            "1",
            "--runs",
            "1",
            "--samples",
            samples,
        ])
        .arg("--out")
        .arg(&t)
        .output()
        .unwrap();
    assert!(matches!(code(&o), 0 | 5), "{}", stderr(&o));
    let best = json(&t.join("best.json"));
    let values = best["best"]["values"].as_object().unwrap().clone();
    assert!(values.contains_key("decay_tau"), "{values:?}");
    let toml = std::fs::read_to_string(t.join("best.toml")).unwrap();
    assert!(toml.contains(&format!("[{channel}]")), "{toml}");

    // `simulate --channels all` on the first 400 samples (the configuration is what is checked).
    const SIMULATE: [&str; 7] = [
        "simulate",
        "--channels",
        "all",
        "--samples",
        "400",
        "--no-plots",
        "--out",
    ];
    let s = d.join("sim");
    let o = mca!()
        .args(SIMULATE)
        .arg(&s)
        .arg("--config")
        .arg(t.join("best.toml"))
        .output()
        .unwrap();
    assert!(matches!(code(&o), 0 | 3 | 4 | 5), "{}", stderr(&o));
    let m = json(&s.join("metrics.json"));
    let cfg = &m["config"][channel];
    for (name, v) in &values {
        assert_eq!(&cfg[name.as_str()], v, "{channel}.{name}: {cfg}");
    }
    assert_eq!(cfg["channel"], channel);
    // The other channels keep their defaults: the same as simulate --channels all without --config.
    let s0 = d.join("sim0");
    let o = mca!().args(SIMULATE).arg(&s0).output().unwrap();
    assert!(s0.join("metrics.json").exists(), "{}", stderr(&o));
    let m0 = json(&s0.join("metrics.json"));
    for other in ["longitudinal", "lateral", "vertical", "yaw"] {
        if other != channel {
            assert_eq!(m["config"][other], m0["config"][other], "{other}");
        }
    }
    // `mca simulate --channels longitudinal` (one channel) refuses it with a hint at the
    // four channels.
    let o = mca!()
        .args(["simulate", "--channels", "longitudinal", "--config"])
        .arg(t.join("best.toml"))
        .arg("--out")
        .arg(d.join("sim1"))
        .output()
        .unwrap();
    assert_eq!(code(&o), 1);
    assert!(
        stderr(&o).contains("is a 6-DoF configuration"),
        "{}",
        stderr(&o)
    );
    // And `mca tune --channel C --config best.toml` continues from its [C] table.
    let o = mca!()
        .args([
            "tune",
            "--tune",
            "predictor",
            "--channel",
            channel,
            "--algo",
            "ga",
        ])
        .args([
            "--pop",
            "4",
            "--iters",
            "1",
            "--runs",
            "1",
            "--span",
            "0.1",
            "--samples",
            samples,
            "--config",
        ])
        .arg(t.join("best.toml"))
        .arg("--out")
        .arg(d.join("again"))
        .output()
        .unwrap();
    assert!(matches!(code(&o), 0 | 5), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!("using its [{channel}] table")),
        "{}",
        stderr(&o)
    );
}

#[test]
fn tuned_longitudinal_best_toml_loads_in_simulate6() {
    tuned_channel_loads_in_simulate6("longitudinal");
}

#[test]
fn tuned_lateral_best_toml_loads_in_simulate6() {
    tuned_channel_loads_in_simulate6("lateral");
}

#[test]
fn tuned_vertical_best_toml_loads_in_simulate6() {
    tuned_channel_loads_in_simulate6("vertical");
}

#[test]
fn tuned_yaw_best_toml_loads_in_simulate6() {
    tuned_channel_loads_in_simulate6("yaw");
}

#[test]
fn a_variable_without_effect_on_the_channel_is_named() {
    // The vertical channel has no rotation: the rotation weights are searched for nothing.
    let d = temp_dir("idle");
    let o = mca!()
        .args([
            "tune",
            "--tune",
            "weights",
            "--channel",
            "vertical",
            "--algo",
            "ga",
        ])
        .args([
            "--pop",
            "4",
            "--iters",
            "1",
            "--runs",
            "1",
            "--samples",
            "2000",
            "--out",
        ])
        .arg(d.join("t"))
        .output()
        .unwrap();
    let err = stderr(&o);
    let note = err
        .lines()
        .find(|l| l.starts_with("note: --channel vertical:"))
        .unwrap_or_else(|| panic!("{err}"));
    for w in [
        "weights.w_hat",
        "weights.rotation",
        "weights.rotation_rate",
        "weights.d_rotation_rate",
    ] {
        assert!(note.contains(w), "{note}");
    }
    for w in ["weights.f_hat", "weights.translation", "weights.velocity"] {
        assert!(!note.contains(w), "{note}");
    }
}

#[test]
fn tune_counts_implausible_samples_and_exits_5() {
    let d = temp_dir("tune-implausible");
    let clean = d.join("clean.csv");
    let spiked = d.join("spiked.csv");
    drive(&clean, 400, None);
    drive(&spiked, 400, Some(("a_x", "1e308", 200)));
    for (fidelity, name) in [(true, "fid"), (false, "hor")] {
        let args = |scenario: &Path, out: &Path| {
            let mut c = mca!();
            c.arg("tune");
            if fidelity {
                c.args(["--tune", "predictor"]);
            }
            c.args(["--algo", "ga", "--pop", "4", "--iters", "1", "--runs", "1"])
                .arg("--scenario")
                .arg(scenario)
                .arg("--out")
                .arg(out);
            c.output().unwrap()
        };
        let o = args(&clean, &d.join(format!("{name}-clean")));
        assert_eq!(code(&o), 0, "{name}: {}", stderr(&o));
        assert!(!stderr(&o).contains("implausible"), "{}", stderr(&o));
        let o = args(&spiked, &d.join(format!("{name}-spiked")));
        let err = stderr(&o);
        assert_eq!(code(&o), 5, "{name}: {err}");
        assert!(
            err.contains("implausible vehicle samples") && err.contains("spiked: 1 of 400"),
            "{err}"
        );
        // The results are written all the same.
        assert!(d.join(format!("{name}-spiked/best.json")).exists());
    }
}

#[test]
fn a_six_dof_configuration_where_one_channel_is_read_gets_a_hint() {
    let d = temp_dir("hint");
    let six = repo("configs/six-dof.toml");
    let six = six.to_str().unwrap();
    let out = d.join("o");
    let out = out.to_str().unwrap();
    for args in [
        vec![
            "simulate",
            "--channels",
            "longitudinal",
            "--config",
            six,
            "--out",
            out,
        ],
        vec![
            "compare",
            "--channels",
            "longitudinal",
            "--config",
            six,
            "--out",
            out,
        ],
        vec!["omct", "--washout-config", six, "--out", out],
        vec!["tune", "--algo", "ga", "--config", six, "--out", out],
        vec![
            "tune", "--tune", "weights", "--algo", "ga", "--config", six, "--out", out,
        ],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(code(&o), 1, "{args:?}: {err}");
        assert!(
            err.contains("unknown field `longitudinal`")
                && err.contains("hint:")
                && err.contains("is a 6-DoF configuration")
                && err.contains("mca simulate --channels all"),
            "{args:?}: {err}"
        );
    }
    // Where the platform is not fixed to one channel, the 6-DoF configuration runs all four.
    let o = run(&["compare", "--config", six, "--out", out]);
    assert!(matches!(code(&o), 0 | 4), "{}", stderr(&o));
    assert!(d.join("o/compare6.json").exists());
    let _ = std::fs::remove_dir_all(d.join("o"));
    // An ordinary typo gets no such hint.
    std::fs::write(d.join("typo.toml"), "np_typo = 3\n").unwrap();
    let o = run(&[
        "simulate",
        "--config",
        d.join("typo.toml").to_str().unwrap(),
        "--out",
        out,
    ]);
    assert_eq!(code(&o), 1);
    assert!(!stderr(&o).contains("hint:"), "{}", stderr(&o));
    let _ = stdout(&o);
}

/// A run of 20 or more digits: a number printed in full (`1e300` as 301 digits).
fn has_long_number(s: &str) -> bool {
    let mut run = 0;
    for c in s.chars() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        if run >= 20 {
            return true;
        }
    }
    false
}

#[test]
fn theta_and_a_x_follow_one_rule_for_extreme_values() {
    let d = temp_dir("extreme");
    let simulate = |name: &str, spike: Option<(&str, &str, usize)>| {
        let csv = d.join(format!("{name}.csv"));
        drive(&csv, 300, spike);
        let out = d.join(name);
        let o = mca!()
            .args(["simulate", "--np", "60", "--nc", "3", "--scenario"])
            .arg(&csv)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        (o, out)
    };
    // Every finite value, in any column: clipped by the guard, counted, status 5.
    for (col, val) in [
        ("a_x", "1e308"),
        ("theta", "1e308"),
        ("theta", "1e100"),
        ("theta", "-1.7e308"),
        ("w_pitch", "1e308"),
    ] {
        let (o, out) = simulate(&format!("{col}{val}"), Some((col, val, 150)));
        assert_eq!(code(&o), 5, "{col} = {val}: {}", stderr(&o));
        let m = json(&out.join("metrics.json"));
        assert_eq!(
            m["channels"]["longitudinal"]["metrics"]["implausible_samples"], 1,
            "{col} = {val}"
        );
        let traj = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        // Every number of the run is finite (the guard clipped the sample before the filters).
        for line in traj.lines().skip(1) {
            for v in line.split(',') {
                assert!(
                    v.parse::<f64>().is_ok_and(f64::is_finite),
                    "{col} = {val}: {line}"
                );
            }
        }
    }
    // A value that is not a finite number: an error naming line and column.
    let (o, _) = simulate("theta-inf", Some(("theta", "1e400", 150)));
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("line 152, column `theta`") && stderr(&o).contains("not finite"),
        "{}",
        stderr(&o)
    );
    // The control: the same drive without the spike is clean.
    let (o, _) = simulate("clean", None);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
}

#[test]
fn a_recorded_psi_is_warned_about_as_unused() {
    let d = temp_dir("psi");
    let mut with = String::from("t,a_y,w_yaw,psi\n");
    let mut without = String::from("t,a_y,w_yaw\n");
    for k in 0..400 {
        let t = k as f64 * 0.01;
        let (a, w) = ((0.9 * t).sin(), 0.05 * (0.7 * t).sin());
        let psi = if k % 50 == 25 {
            "1e308".to_string()
        } else {
            format!("{}", 0.1 * t)
        };
        with.push_str(&format!("{t},{a},{w},{psi}\n"));
        without.push_str(&format!("{t},{a},{w}\n"));
    }
    std::fs::write(d.join("with.csv"), with).unwrap();
    std::fs::write(d.join("without.csv"), without).unwrap();
    let sim = |name: &str| {
        let out = d.join(format!("out-{name}"));
        let o = mca!()
            .args([
                "simulate",
                "--channels",
                "all",
                "--no-plots",
                "--np",
                "60",
                "--nc",
                "3",
                "--scenario",
            ])
            .arg(d.join(format!("{name}.csv")))
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        (o, json(&out.join("metrics.json")))
    };
    let (o, m) = sim("with");
    let err = stderr(&o);
    assert!(
        err.contains("warning: scenario with: column `psi` (yaw angle) is read but not used"),
        "{err}"
    );
    assert_eq!(err.matches("column `psi`").count(), 1, "{err}");
    let warnings = m["scenario_warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("`psi`"))
    );
    // Ignored indeed: the yaw channel's run is that of the file without psi.
    let (o0, m0) = sim("without");
    assert!(!stderr(&o0).contains("psi"));
    assert_eq!(code(&o), code(&o0));
    for ch in ["yaw", "lateral"] {
        let (a, b) = (
            &m["channels"][ch]["metrics"],
            &m0["channels"][ch]["metrics"],
        );
        assert_eq!(a["rmse_w_hat"], b["rmse_w_hat"], "{ch}");
        assert_eq!(a["rmse_f_hat"], b["rmse_f_hat"], "{ch}");
    }
}

#[test]
fn horizon_flags_are_named_as_flags() {
    let d = temp_dir("np");
    let out = d.join("o");
    let out = out.to_str().unwrap();
    for (args, want) in [
        (
            vec!["simulate", "--np", "0"],
            "--np 0: a horizon must be ≥ 1",
        ),
        (
            vec!["simulate", "--nc", "0"],
            "--nc 0: a horizon must be ≥ 1",
        ),
        (
            vec!["simulate", "--np", "5"],
            "--np 5 is below the control horizon Nc = 18 of the default configuration",
        ),
        (
            vec!["simulate", "--channels", "all", "--np", "0"],
            "--np 0: a horizon must be ≥ 1",
        ),
        (
            vec!["simulate", "--channels", "all", "--np", "0", "--nc", "0"],
            "--np 0",
        ),
        (
            vec!["simulate", "--channels", "all", "--np", "5"],
            "--np 5 is below the control horizon Nc = 18 of the longitudinal channel",
        ),
    ] {
        let mut a = args.clone();
        a.extend(["--out", out]);
        let o = run(&a);
        let err = stderr(&o);
        assert_eq!(code(&o), 1, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("configuration field"), "{args:?}: {err}");
    }
    for args in [
        vec!["bench", "--horizons", "5x18"],
        vec!["bench", "--horizons", "0x3"],
        vec!["bench", "--channels", "all", "--horizons", "300x3,5x18"],
        vec!["bench", "--channels", "all", "--horizons", "0x0"],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(code(&o), 1, "{args:?}: {err}");
        assert!(err.contains("--horizons: `"), "{args:?}: {err}");
        assert!(!err.contains("configuration field"), "{args:?}: {err}");
    }
}

#[test]
fn numbers_in_messages_are_compact() {
    let d = temp_dir("numbers");
    std::fs::write(
        d.join("big.toml"),
        "[limits]\nw_max = 1e300\ntilt_rate_max = 2e300\n",
    )
    .unwrap();
    let big = d.join("big.toml");
    let out = d.join("o");
    let (big, out) = (big.to_str().unwrap(), out.to_str().unwrap());
    for args in [
        vec!["simulate", "--config", big, "--out", out],
        vec!["omct", "--frequencies", "1e300", "--out", out],
        vec!["omct", "--frequencies", "1e300,1", "--out", out],
        vec!["simulate", "--max-gap=-1e300", "--out", out],
        vec!["live", "--duration=-1e300", "--to", "127.0.0.1:9"],
        vec!["live", "--timeout=-1e300", "--to", "127.0.0.1:9"],
        vec![
            "send",
            "--scenario",
            "builtin",
            "--rate",
            "1e300",
            "--to",
            "127.0.0.1:9",
        ],
        vec![
            "tune",
            "--tune",
            "weights",
            "--algo",
            "ga",
            "--span=-1e300",
            "--out",
            out,
        ],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(code(&o), 1, "{args:?}: {err}");
        assert!(!has_long_number(&err), "{args:?}: {err}");
        assert!(err.contains("e300"), "{args:?}: {err}");
    }
}

#[test]
fn omct_names_the_limit_and_the_run_it_acted_in() {
    let d = temp_dir("omct");
    let o = mca!()
        .args(["omct", "--algorithm", "washout", "--frequencies", "1,2"])
        .args(["--surge-amplitude", "20", "--out"])
        .arg(d.join("o"))
        .output()
        .unwrap();
    let err = stderr(&o);
    let line = err
        .lines()
        .find(|l| l.contains("a limit acted in"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        line.contains("acted in the surge run at the input frequency ω = 1.0000 rad/s")
            || line.contains("acted in the surge run at the input frequency ω = 2.0000 rad/s"),
        "{line}"
    );
    assert!(line.contains("its limit `"), "{line}");
    assert!(!line.contains("clip at"), "{line}");
}

#[test]
fn bench_qp_and_export_qp_refuse_more_steps_than_the_drive() {
    let d = temp_dir("steps");
    let out = d.join("o");
    for args in [
        vec!["bench", "--horizons", "60x3", "--steps", "1000000000"],
        vec![
            "export-qp",
            "--np",
            "60",
            "--nc",
            "3",
            "--steps",
            "3502",
            "--out",
            out.to_str().unwrap(),
        ],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(code(&o), 1, "{args:?}: {err}");
        assert!(
            err.contains(&format!(
                "--steps {} exceeds the 3501 samples",
                args[args.iter().position(|a| *a == "--steps").unwrap() + 1]
            )),
            "{args:?}: {err}"
        );
        assert!(!err.contains("cost estimate"), "{err}");
    }
    assert!(!out.join("meta.json").exists());
    // The whole drive is fine.
    let o = run(&["bench", "--horizons", "60x3", "--steps", "3501", "--json"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).lines().next().unwrap()).unwrap();
    assert_eq!(v["steps"], 3501);
}

#[test]
fn bench_six_dof_refuses_more_steps_than_the_drive() {
    let o = run(&[
        "bench",
        "--channels",
        "all",
        "--horizons",
        "60x3",
        "--steps",
        "1000000000",
    ]);
    let err = stderr(&o);
    assert_eq!(code(&o), 1, "{err}");
    assert!(
        err.contains("--steps 1000000000 exceeds the 8501 samples of builtin-lap"),
        "{err}"
    );
    assert!(!err.contains("cost estimate"), "{err}");
    // At most the drive is fine, and a warm-up longer than the drive is said.
    let o = run(&[
        "bench",
        "--channels",
        "all",
        "--horizons",
        "60x3",
        "--samples",
        "300",
        "--steps",
        "300",
        "--warmup",
        "1000",
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stderr(&o).contains("note: --warmup 1000"), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).lines().next().unwrap()).unwrap();
    assert_eq!(
        (v["steps"].as_u64(), v["warmup"].as_u64()),
        (Some(300), Some(300))
    );
}

#[test]
fn compare_runs_an_identical_configuration_once_and_summarises_the_drives_it_ran() {
    let d = temp_dir("compare");
    let paper = repo("configs/paper.toml");
    let o = mca!()
        .args([
            "compare",
            "--no-preview",
            "--scenario",
            "builtin",
            "--samples",
            "600",
        ])
        .arg("--config")
        .arg(&paper)
        .arg("--out")
        .arg(d.join("o"))
        .output()
        .unwrap();
    assert!(matches!(code(&o), 0 | 3 | 4 | 5), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(!out.contains("(2)"), "{out}");
    assert!(
        stderr(&o).contains("is the same configuration as `MPC paper`: compared once"),
        "{}",
        stderr(&o)
    );
    let c = json(&d.join("o/compare.json"));
    let labels: Vec<&str> = c["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["MPC default", "MPC paper", "washout default"]);
    // No validation drive: the summary counts the drives compared, as compare.json's wins.
    assert!(!out.contains("0/0"), "{out}");
    for w in c["wins"].as_array().unwrap() {
        let line = format!(
            "lowest f̂ RMSE on {}/1 drives (none is a validation drive), lowest ω̂ RMSE on {}/1",
            w["all_rmse_f"], w["all_rmse_w"]
        );
        assert!(out.contains(&line), "{line}\n{out}");
    }
    // A different file with the name of a built-in row is labelled by its path.
    let other = d.join("paper.toml");
    std::fs::write(&other, "np = 60\nnc = 3\n").unwrap();
    let o = mca!()
        .args([
            "compare",
            "--no-preview",
            "--scenario",
            "builtin",
            "--samples",
            "300",
        ])
        .arg("--config")
        .arg(&other)
        .arg("--out")
        .arg(d.join("o2"))
        .output()
        .unwrap();
    let c = json(&d.join("o2/compare.json"));
    let labels: Vec<String> = c["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["label"].as_str().unwrap().to_string())
        .collect();
    let by_path = format!("MPC {}", other.display());
    assert_eq!(
        labels,
        [
            "MPC default",
            "MPC paper",
            by_path.as_str(),
            "washout default"
        ],
        "{}",
        stderr(&o)
    );
}

#[test]
fn resuming_a_finished_tune_says_there_is_nothing_left() {
    let d = temp_dir("resume");
    let out = d.join("t");
    let args = |extra: &[&str]| {
        mca!()
            .args([
                "tune", "--algo", "ga", "--pop", "4", "--iters", "1", "--runs", "1",
            ])
            .args(["--samples", "600"])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    for target in [None, Some("predictor")] {
        let extra: Vec<&str> = target.map_or(vec![], |t| vec!["--tune", t]);
        let o = args(&[extra.as_slice(), &["--force"]].concat());
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        let o = args(&[extra.as_slice(), &["--resume"]].concat());
        let err = stderr(&o);
        assert_eq!(code(&o), 0, "{err}");
        assert!(err.contains("no run left to do"), "{target:?}: {err}");
        assert!(!err.contains("-0"), "{err}");
    }
}

#[test]
fn a_tuned_channel_washout_loads_in_simulate6() {
    // docs/cli.md: with --channel a washout's best.toml is for `mca simulate --channels all --algorithm
    // washout --washout-config` (it then cues every channel).
    let d = temp_dir("washout-channel");
    let t = d.join("tune");
    let o = mca!()
        .args([
            "tune",
            "--tune",
            "washout",
            "--channel",
            "vertical",
            "--algo",
            "ga",
        ])
        .args(["--pop", "6", "--iters", "1", "--runs", "1", "--out"])
        .arg(&t)
        .output()
        .unwrap();
    assert!(matches!(code(&o), 0 | 5), "{}", stderr(&o));
    let err = stderr(&o);
    let note = err
        .lines()
        .find(|l| l.starts_with("note: --channel vertical:"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        note.contains("tilt.rate_max") && note.contains("rotational.omega_n"),
        "{note}"
    );
    assert!(!note.contains("translational."), "{note}");
    let values = json(&t.join("best.json"))["best"]["values"]
        .as_object()
        .unwrap()
        .clone();
    let s = d.join("sim");
    let o = mca!()
        .args([
            "simulate",
            "--channels",
            "all",
            "--algorithm",
            "washout",
            "--no-plots",
            "--washout-config",
        ])
        .arg(t.join("best.toml"))
        .arg("--out")
        .arg(&s)
        .output()
        .unwrap();
    assert!(matches!(code(&o), 0 | 3 | 4 | 5), "{}", stderr(&o));
    let w = &json(&s.join("metrics.json"))["washout"];
    for (name, v) in &values {
        let (table, field) = name.split_once('.').unwrap();
        assert_eq!(&w[table][field], v, "{name}");
    }
}
