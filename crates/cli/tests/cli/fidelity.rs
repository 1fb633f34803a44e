//! Issue 12 through the `mca` binary: `mca tune --tune weights|predictor|horizons|washout` with
//! the GA, the BOA and NSGA-II over several short drives (tiny budgets), the tuned TOML
//! round-tripping through `mca simulate`, the Pareto front and its plot, `mca compare`, and
//! bad input.

use mca_test_support::cli::{Table, code, col, json, stderr, temp_dir};
use mca_test_support::mca;
use std::path::{Path, PathBuf};

/// A drive `t,a_x,w_pitch,theta` of `secs` seconds at 100 Hz: launches and stops (period
/// `period` s), a small pitch motion.
fn drive(path: &Path, secs: f64, period: f64, amp: f64) {
    let mut s = String::from("# synthetic test drive\nt,a_x,w_pitch,theta\n");
    let n = (secs * 100.0).round() as usize;
    for k in 0..=n {
        let t = k as f64 * 0.01;
        let w = 2.0 * std::f64::consts::PI / period;
        s.push_str(&format!(
            "{t},{},{},{}\n",
            amp * (w * t).sin(),
            0.02 * (0.9 * t).cos(),
            0.02 * (0.9 * t).sin()
        ));
    }
    std::fs::write(path, s).unwrap();
}

/// `DIR/train/{a,b}.csv` and `DIR/validation/c.csv` (4–5 s each) and `DIR/small.toml`: a
/// small MPC (60×3) with the decay predictor and the tilt split.
fn library(d: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let train = d.join("train");
    let val = d.join("validation");
    std::fs::create_dir_all(&train).unwrap();
    std::fs::create_dir_all(&val).unwrap();
    drive(&train.join("a.csv"), 4.0, 4.0, 1.5);
    drive(&train.join("b.csv"), 5.0, 2.5, 1.0);
    drive(&val.join("c.csv"), 4.0, 3.0, 1.2);
    let cfg = d.join("small.toml");
    std::fs::write(
        &cfg,
        "np = 60\nnc = 3\nreference = \"decay\"\n[limits]\ntilt_rate_max = 0.0524\n",
    )
    .unwrap();
    (train, val, cfg)
}

/// Tune the weights with the GA on two drives; `best.toml` runs in `mca simulate --config` as
/// is and reproduces the tuning's score on each training drive.
#[test]
fn weight_tuning_writes_a_config_that_simulate_accepts() {
    let d = temp_dir("weights");
    let (train, _, cfg) = library(&d);
    let out = d.join("tune");
    let o = mca!()
        .args([
            "tune", "--tune", "weights", "--algo", "ga", "--pop", "6", "--iters", "2",
        ])
        .arg("--config")
        .arg(&cfg)
        .arg("--scenario")
        .arg(&train)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stderr(&o).contains("cost estimate:"), "{}", stderr(&o));
    for f in ["best.toml", "best.json", "runs.csv", "convergence.csv"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    assert!(!out.join("pareto.csv").exists());
    let b = json(&out.join("best.json"));
    assert_eq!(b["complete"], true);
    assert_eq!(b["tune"][0], "weights");
    // Ten weights under the tilt split.
    assert_eq!(b["params"].as_array().unwrap().len(), 10);
    let drives = b["best"]["score"]["drives"].as_array().unwrap();
    assert_eq!(drives.len(), 2);
    let Table { header: h, rows: r } = Table::read(&out.join("runs.csv"));
    assert_eq!(r.len(), 1);
    assert_eq!(r[0][col(&h, "status")], "ok");
    let fitness: f64 = r[0][col(&h, "fitness")].parse().unwrap();
    let (ef, ew): (f64, f64) = (
        r[0][col(&h, "e_f")].parse().unwrap(),
        r[0][col(&h, "e_w")].parse().unwrap(),
    );
    assert!((fitness - ef - ew).abs() < 1e-9 * fitness.abs().max(1.0));
    // The GA's budget: pop + iters·(pop − elites) = 6 + 2·5.
    assert_eq!(r[0][col(&h, "evaluations")], "16");
    let Table {
        header: ch,
        rows: cr,
    } = Table::read(&out.join("convergence.csv"));
    assert_eq!(ch, ["algo", "run", "iteration", "best", "mean"]);
    assert_eq!(cr.len(), 3);
    // e_f and e_w from the per-drive scores (means over the drives, λ = 10).
    let mean = |k: &str| drives.iter().map(|x| x[k].as_f64().unwrap()).sum::<f64>() / 2.0;
    assert!((mean("n_f") - ef).abs() < 1e-9, "{} vs {ef}", mean("n_f"));
    assert!((mean("n_w") + 10.0 * mean("above") - ew).abs() < 1e-9);
    // The round trip: simulate --config best.toml on each training drive gives the tuning's
    // RMSEs (to round-off: the tuning ran on rayon's workers, where faer may split its
    // products differently; 1e-12 relative seen), and its configuration is the TOML's.
    for (i, name) in ["a", "b"].iter().enumerate() {
        assert_eq!(drives[i]["drive"], *name);
        let sim = d.join(format!("sim-{name}"));
        let o = mca!()
            .arg("simulate")
            .arg("--config")
            .arg(out.join("best.toml"))
            .arg("--scenario")
            .arg(train.join(format!("{name}.csv")))
            .arg("--out")
            .arg(&sim)
            .output()
            .unwrap();
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        let m = json(&sim.join("metrics.json"));
        for k in ["rmse_f_hat", "rmse_w_hat", "time_above_w_threshold"] {
            let (a, t) = (
                m["channels"]["longitudinal"]["metrics"][k]
                    .as_f64()
                    .unwrap(),
                drives[i]["metrics"][k].as_f64().unwrap(),
            );
            assert!(
                (a - t).abs() <= 1e-9 * t.abs().max(1e-12),
                "{name} {k}: {a} vs {t}"
            );
        }
        let w = &m["config"]["weights"];
        let best = &b["best"]["values"];
        for p in ["weights.f_hat", "weights.w_rot", "weights.w_tilt"] {
            let field = p.trim_start_matches("weights.");
            assert_eq!(w[field].as_f64(), best[p].as_f64(), "{p}");
        }
        assert_eq!(m["config"]["reference"], "decay");
        assert_eq!(m["config"]["np"], 60);
    }
}

/// `--normalise-by both`: every per-drive ratio is the candidate's RMSE over the lower of the
/// two washouts' RMSEs, each washout run separately by `mca simulate --algorithm washout`.
#[test]
fn normalise_by_both_divides_by_the_better_washout() {
    let d = temp_dir("both");
    let (train, _, cfg) = library(&d);
    let tuned = d.join("tuned-washout.toml");
    std::fs::write(
        &tuned,
        "[translational]\nomega_n = 5.0\n[tilt]\nrate_max = 0.02\n",
    )
    .unwrap();
    let out = d.join("tune");
    let o = mca!()
        .args(["tune", "--tune", "weights", "--algo", "ga", "--pop", "4"])
        .args([
            "--iters",
            "1",
            "--objective",
            "worst",
            "--normalise-by",
            "both",
        ])
        .args(["--range", "weights.w_rot=1e-3:1e7"])
        .arg("--config")
        .arg(&cfg)
        .arg("--washout-config")
        .arg(&tuned)
        .arg("--scenario")
        .arg(&train)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let b = json(&out.join("best.json"));
    assert!(
        b["normalised_by"]
            .as_str()
            .unwrap()
            .contains("the better of"),
        "{}",
        b["normalised_by"]
    );
    // --range replaced that variable's search range, and only that one.
    let params = b["params"].as_array().unwrap();
    let rot = params
        .iter()
        .find(|p| p["name"] == "weights.w_rot")
        .unwrap();
    assert_eq!(
        (rot["lo"].as_f64(), rot["hi"].as_f64()),
        (Some(1e-3), Some(1e7))
    );
    let f = params
        .iter()
        .find(|p| p["name"] == "weights.f_hat")
        .unwrap();
    assert_eq!(
        (f["lo"].as_f64(), f["hi"].as_f64()),
        (Some(1e-2), Some(1e3))
    );
    let drives = b["best"]["score"]["drives"].as_array().unwrap();
    let mut differs = false;
    for (i, name) in ["a", "b"].iter().enumerate() {
        let washout = |extra: Option<&Path>, tag: &str| {
            let sim = d.join(format!("w-{tag}-{name}"));
            let mut c = mca!();
            c.args(["simulate", "--algorithm", "washout", "--scenario"])
                .arg(train.join(format!("{name}.csv")))
                .arg("--out")
                .arg(&sim);
            if let Some(f) = extra {
                c.arg("--washout-config").arg(f);
            }
            let o = c.output().unwrap();
            assert_eq!(code(&o), 0, "{}", stderr(&o));
            let m = json(&sim.join("metrics.json"));
            (
                m["channels"]["longitudinal"]["metrics"]["rmse_f_hat"]
                    .as_f64()
                    .unwrap(),
                m["channels"]["longitudinal"]["metrics"]["rmse_w_hat"]
                    .as_f64()
                    .unwrap(),
            )
        };
        let (def, tun) = (washout(None, "default"), washout(Some(&tuned), "tuned"));
        differs |= def.0 != tun.0 && def.1 != tun.1;
        let m = &drives[i]["metrics"];
        for (k, n, a, t) in [
            ("rmse_f_hat", "n_f", def.0, tun.0),
            ("rmse_w_hat", "n_w", def.1, tun.1),
        ] {
            let want = m[k].as_f64().unwrap() / a.min(t);
            let got = drives[i][n].as_f64().unwrap();
            assert!(
                (got - want).abs() <= 1e-9 * want,
                "{name} {n}: {got} vs {want}"
            );
        }
    }
    // The test means something only if the two washouts differ.
    assert!(differs, "the two washouts give the same RMSEs");
}

/// The washout tuned with the BOA; its `best.toml` runs as `--washout-config`.
#[test]
fn washout_tuning_round_trips_through_washout_config() {
    let d = temp_dir("washout");
    let (train, _, _) = library(&d);
    let out = d.join("tune");
    let o = mca!()
        .args([
            "tune", "--tune", "washout", "--algo", "boa", "--pop", "4", "--iters", "1",
        ])
        .arg("--scenario")
        .arg(train.join("a.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let b = json(&out.join("best.json"));
    // The default washout scores exactly (1, 1 + λ·above).
    let wd = &b["washout_default"];
    assert_eq!(wd["e_f"].as_f64(), Some(1.0));
    let above = wd["drives"][0]["above"].as_f64().unwrap();
    assert!((wd["e_w"].as_f64().unwrap() - 1.0 - 10.0 * above).abs() < 1e-12);
    let sim = d.join("sim");
    let o = mca!()
        .args(["simulate", "--algorithm", "washout", "--washout-config"])
        .arg(out.join("best.toml"))
        .arg("--scenario")
        .arg(train.join("a.csv"))
        .arg("--out")
        .arg(&sim)
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let m = json(&sim.join("metrics.json"));
    let t = &b["best"]["score"]["drives"][0]["metrics"];
    assert_eq!(
        m["channels"]["longitudinal"]["metrics"]["rmse_f_hat"].as_f64(),
        t["rmse_f_hat"].as_f64()
    );
    assert_eq!(
        m["channels"]["longitudinal"]["metrics"]["rmse_w_hat"].as_f64(),
        t["rmse_w_hat"].as_f64()
    );
    assert_eq!(b["params"].as_array().unwrap().len(), 8);
}

/// NSGA-II: a mutually non-dominated `pareto.csv` with one `front/NNN.toml` per point, and an
/// SVG with the front and the washouts' points.
#[test]
fn nsga2_writes_a_non_dominated_front_and_its_plot() {
    let d = temp_dir("nsga2");
    let (train, _, cfg) = library(&d);
    let tuned = d.join("tuned-washout.toml");
    std::fs::write(&tuned, "[tilt]\nrate_max = 0.04\n").unwrap();
    let out = d.join("tune");
    let o = mca!()
        .args(["tune", "--tune", "weights,predictor", "--algo", "nsga2"])
        .args(["--pop", "8", "--iters", "2", "--seed", "4"])
        .arg("--config")
        .arg(&cfg)
        .arg("--washout-config")
        .arg(&tuned)
        .arg("--scenario")
        .arg(train.join("a.csv"))
        .arg("--scenario")
        .arg(train.join("b.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let Table { header: h, rows: r } = Table::read(&out.join("pareto.csv"));
    assert_eq!(h[..2], ["index", "run"]);
    assert_eq!(h[h.len() - 2..], ["e_f", "e_w"]);
    assert!(h.contains(&"decay_tau_w".to_string()) && h.contains(&"weights.w_rot".to_string()));
    assert!(!r.is_empty());
    let pts: Vec<(f64, f64)> = r
        .iter()
        .map(|x| {
            (
                x[col(&h, "e_f")].parse().unwrap(),
                x[col(&h, "e_w")].parse().unwrap(),
            )
        })
        .collect();
    for (i, a) in pts.iter().enumerate() {
        assert!(a.0.is_finite() && a.1.is_finite());
        for (j, b) in pts.iter().enumerate() {
            let dominates = b.0 <= a.0 && b.1 <= a.1 && (b.0 < a.0 || b.1 < a.1);
            assert!(i == j || !dominates, "point {j} {b:?} dominates {i} {a:?}");
        }
    }
    // Sorted by e_f, numbered, one configuration each, which simulate accepts.
    assert!(pts.windows(2).all(|w| w[0].0 <= w[1].0));
    let n = std::fs::read_dir(out.join("front")).unwrap().count();
    assert_eq!(n, r.len());
    assert_eq!(r[0][0], "000");
    let sim = d.join("sim");
    let o = mca!()
        .arg("simulate")
        .arg("--config")
        .arg(out.join("front").join("000.toml"))
        .arg("--scenario")
        .arg(train.join("a.csv"))
        .arg("--out")
        .arg(&sim)
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let svg = std::fs::read_to_string(out.join("pareto.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(svg.contains("NSGA-II front") && svg.contains("default washout"));
    assert!(svg.contains("tuned washout"), "no tuned washout point");
    assert!(svg.matches("<circle").count() >= r.len());
    let b = json(&out.join("best.json"));
    assert_eq!(b["pareto"].as_array().unwrap().len(), r.len());
    assert!(b["washout_tuned"]["e_f"].as_f64().unwrap() > 0.0);
    assert_ne!(b["washout_tuned"]["e_f"].as_f64(), Some(1.0));
    let Table {
        header: ch,
        rows: cr,
    } = Table::read(&out.join("convergence.csv"));
    assert_eq!(ch[5..], ["front_size", "hypervolume"]);
    assert_eq!(cr.len(), 3);
    // best.toml is the front point of smallest e_f + e_w.
    let j = |p: &(f64, f64)| p.0 + p.1;
    let k = (0..pts.len())
        .min_by(|&a, &b| j(&pts[a]).total_cmp(&j(&pts[b])))
        .unwrap();
    assert_eq!(
        std::fs::read(out.join("best.toml")).unwrap(),
        std::fs::read(out.join("front").join(format!("{k:03}.toml"))).unwrap()
    );
}

/// A second run is added with --resume (the first is kept as it was), other settings cannot
/// resume, and a complete directory is refused without --force.
#[test]
fn fidelity_tuning_resumes_and_never_overwrites() {
    let d = temp_dir("resume");
    let (train, _, cfg) = library(&d);
    let out = d.join("tune");
    let tune = |runs: &str, extra: &[&str]| {
        mca!()
            .args(["tune", "--tune", "predictor", "--algo", "ga", "--pop", "4"])
            .args(["--iters", "1", "--runs", runs])
            .arg("--config")
            .arg(&cfg)
            .arg("--scenario")
            .arg(train.join("a.csv"))
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    assert_eq!(code(&tune("1", &[])), 0);
    let Table {
        header: h,
        rows: one,
    } = Table::read(&out.join("runs.csv"));
    let o = tune("2", &[]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    let o = tune("2", &["--resume", "--lambda-above", "3"]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("lambda_above"), "{}", stderr(&o));
    let o = tune("2", &["--resume"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stderr(&o).contains("1 completed and 0 failed runs recorded"));
    let Table {
        header: _,
        rows: two,
    } = Table::read(&out.join("runs.csv"));
    assert_eq!(two.len(), 2);
    let keep = |r: &[String]| {
        let s = col(&h, "seconds");
        r.iter()
            .enumerate()
            .filter(|(i, _)| *i != s)
            .map(|(_, v)| v.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(keep(&two[0]), keep(&one[0]));
    assert_eq!(two[1][col(&h, "run")], "1");
    assert_ne!(two[1][col(&h, "seed")], two[0][col(&h, "seed")]);
    assert_eq!(code(&tune("1", &["--force"])), 0);
    assert_eq!(Table::read(&out.join("runs.csv")).rows.len(), 1);
}

/// `mca compare`: one table per drive, with the right rows, splits from the directories, the
/// summary, and the exit status of the runs' safety.
#[test]
fn compare_writes_a_table_per_drive_with_every_algorithm() {
    let d = temp_dir("compare");
    let (train, val, cfg) = library(&d);
    let w = d.join("slow-tilt.toml");
    std::fs::write(&w, "[tilt]\nrate_max = 0.03\n").unwrap();
    let out = d.join("cmp");
    let o = mca!()
        .arg("compare")
        .arg("--config")
        .arg(&cfg)
        .arg("--washout-config")
        .arg(&w)
        .args(["--scenario", "builtin", "--samples", "400"])
        .arg("--scenario")
        .arg(&train)
        .arg("--scenario")
        .arg(&val)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let j = json(&out.join("compare.json"));
    assert_eq!(
        Some(i64::from(code(&o))),
        j["exit_status"].as_i64(),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("cost estimate:"));
    let labels = [
        "MPC default",
        "MPC paper",
        "MPC small",
        "MPC small, preview (offline)",
        "washout default",
        "washout slow-tilt",
    ];
    let rows: Vec<&str> = j["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["label"].as_str().unwrap())
        .collect();
    assert_eq!(rows, labels);
    let drives = j["drives"].as_array().unwrap();
    let names: Vec<(&str, &str)> = drives
        .iter()
        .map(|x| (x["name"].as_str().unwrap(), x["split"].as_str().unwrap()))
        .collect();
    assert_eq!(
        names,
        [
            ("builtin", "builtin"),
            ("a", "training"),
            ("b", "training"),
            ("c", "validation")
        ]
    );
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    let mut worst = 0;
    for x in drives {
        let name = x["name"].as_str().unwrap();
        let head = format!("## {name} ({}", x["split"].as_str().unwrap());
        let at = md
            .find(&head)
            .unwrap_or_else(|| panic!("no table for {name}"));
        let table: Vec<&str> = md[at..]
            .lines()
            .skip(4)
            .take_while(|l| l.starts_with('|'))
            .collect();
        assert_eq!(table.len(), labels.len(), "{name}: {table:?}");
        for ((line, label), res) in table
            .iter()
            .zip(labels)
            .zip(x["results"].as_array().unwrap())
        {
            assert!(line.starts_with(&format!("| {label} |")), "{line}");
            assert_eq!(res["row"], label);
            // The table shows the JSON's numbers.
            let f = res["rmse_f_hat"].as_f64().unwrap();
            assert!(line.contains(&format!("| {f:.4} |")), "{line} vs {f}");
            assert_eq!(res["metrics"]["samples"].as_u64(), Some(400));
            let m = &res["metrics"];
            let n = |k: &str| m[k].as_u64().unwrap();
            let s = if n("workspace_violations") > 0
                || m["hexapod"]["violations"].as_u64().unwrap_or(0) > 0
            {
                3
            } else if n("infeasible_steps") > 0 || n("envelope_steps") > 0 {
                4
            } else if n("implausible_samples") > 0 {
                5
            } else {
                0
            };
            worst = match (worst, s) {
                (0, s) => s,
                (w, 0) => w,
                (w, s) => w.min(s),
            };
        }
    }
    assert_eq!(code(&o), worst, "{}", stderr(&o));
    // The slower tilt limit changes the washout's result.
    let wd = &drives[0]["results"][4]["rmse_f_hat"];
    let ws = &drives[0]["results"][5]["rmse_f_hat"];
    assert_ne!(wd, ws);
    // Summary: one validation drive, each causal algorithm listed with its wins.
    assert!(
        md.contains("on the 1 validation drives and on all 4 drives"),
        "{md}"
    );
    let wins = j["wins"].as_array().unwrap();
    assert_eq!(wins.len(), 5, "the preview MPC is not a causal competitor");
    let fsum: u64 = wins
        .iter()
        .map(|w| w["validation_rmse_f"].as_u64().unwrap())
        .sum();
    assert!(fsum >= 1);
    assert!(md.contains("| validation (1) | MPC small | washout default |"));
    // Never overwritten.
    let again = mca!()
        .args([
            "compare",
            "--no-preview",
            "--scenario",
            "builtin",
            "--samples",
            "300",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&again), 1);
    assert!(stderr(&again).contains("--force"), "{}", stderr(&again));
}

/// Bad input: a clear error and status 1 (2 for clap's usage errors), nothing written.
#[test]
fn bad_input_is_named() {
    let d = temp_dir("bad");
    let (train, _, cfg) = library(&d);
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let bad = d.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(bad.join("x.csv"), "t,a_x,w_pitch\n0,0,0\n0.01,zz,0\n").unwrap();
    let out = d.join("out");
    let run = |args: &[&str], scenario: &Path| {
        mca!()
            .args(args)
            .arg("--scenario")
            .arg(scenario)
            .arg("--config")
            .arg(&cfg)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let cases: [(&[&str], &Path, i32, &str); 17] = [
        (
            &["tune", "--tune", "everything", "--algo", "ga"],
            &train,
            2,
            "everything",
        ),
        (
            &["tune", "--tune", "weights", "--algo", "ga"],
            &empty,
            1,
            "no .csv file",
        ),
        (
            &["tune", "--tune", "weights", "--algo", "ga"],
            &bad,
            1,
            "line 3",
        ),
        (
            &["tune", "--tune", "weights", "--algo", "tae"],
            &train,
            1,
            "--algo tae",
        ),
        (
            &["tune", "--tune", "weights,washout", "--algo", "ga"],
            &train,
            1,
            "cannot be combined",
        ),
        (
            &[
                "tune", "--tune", "weights", "--algo", "ga", "--w-com", "0.1",
            ],
            &train,
            1,
            "--w-com",
        ),
        (
            &[
                "tune", "--tune", "weights", "--algo", "ga", "--np-max", "90",
            ],
            &train,
            1,
            "--np-max",
        ),
        (&["tune", "--algo", "nsga2"], &train, 1, "nsga2"),
        (
            &[
                "tune",
                "--tune",
                "weights",
                "--algo",
                "ga",
                "--normalise-by",
                "tuned",
            ],
            &train,
            1,
            "--normalise-by tuned needs",
        ),
        (
            &[
                "tune",
                "--tune",
                "weights",
                "--algo",
                "ga",
                "--normalise-by",
                "both",
            ],
            &train,
            1,
            "--normalise-by both needs",
        ),
        (
            &[
                "tune",
                "--tune",
                "weights",
                "--algo",
                "ga",
                "--objective",
                "worst",
                "--margin",
                "0.9",
            ],
            &train,
            1,
            "margin",
        ),
        (
            &[
                "tune",
                "--tune",
                "weights",
                "--algo",
                "ga",
                "--range",
                "weights.w_rot",
            ],
            &train,
            1,
            "expected NAME=LO:HI",
        ),
        (
            &[
                "tune",
                "--tune",
                "weights",
                "--algo",
                "ga",
                "--range",
                "decay_tau=1:2",
            ],
            &train,
            1,
            "not a tuned variable",
        ),
        (
            &[
                "tune",
                "--tune",
                "weights",
                "--algo",
                "ga",
                "--range",
                "weights.translation=0:1",
            ],
            &train,
            1,
            "need 0 < LO < HI",
        ),
        (
            &[
                "tune",
                "--tune",
                "weights",
                "--algo",
                "ga",
                "--range",
                "weights.translation=1:inf",
            ],
            &train,
            1,
            "not a finite number",
        ),
        (
            &["tune", "--algo", "ga", "--range", "np=60:70"],
            &train,
            1,
            "--range applies",
        ),
        (&["compare"], &bad, 1, "zz"),
    ];
    for (args, scenario, status, says) in cases {
        let o = run(args, scenario);
        assert_eq!(code(&o), status, "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // The paper's horizon tuning takes one scenario.
    let o = mca!()
        .args(["tune", "--algo", "ga", "--scenario"])
        .arg(&train)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("is a directory"), "{}", stderr(&o));
    // The paper's budget over the real training drives is refused up front.
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/drives/train");
    let o = mca!()
        .args(["tune", "--tune", "weights", "--algo", "ga", "--scenario"])
        .arg(&lib)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("refusing to start"), "{}", stderr(&o));
    assert!(!out.exists());
}

/// Without a terminal, a tuning prints plain progress lines.
#[test]
fn fidelity_tuning_shows_progress_without_a_terminal() {
    let d = temp_dir("progress");
    let (train, _, cfg) = library(&d);
    let o = mca!()
        .env("MCA_PROGRESS_INTERVAL", "0.02")
        .args([
            "tune", "--tune", "weights", "--algo", "boa", "--pop", "8", "--iters", "6",
        ])
        .arg("--config")
        .arg(&cfg)
        .arg("--scenario")
        .arg(&train)
        .arg("--out")
        .arg(d.join("out"))
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.lines()
            .any(|l| l.starts_with("[00:") && l.contains("candidates")),
        "{e}"
    );
}

/// Issue 13 point 7: `--channel` tunes another channel of a 6-DoF drive against that channel's
/// washout, from that channel's default; a base file for another channel is refused.
#[test]
fn tune_tunes_one_channel_of_a_six_dof_drive() {
    let d = temp_dir("channel");
    let f = d.join("six.csv");
    let mut s = String::from("t,a_y,a_z,w_roll,w_yaw,phi\n");
    for k in 0..=600 {
        let t = k as f64 * 0.01;
        s.push_str(&format!(
            "{t},{},{},{},{},{}\n",
            2.0 * (0.8 * t).sin(),
            1.5 * (9.0 * t).sin() * (-(t - 3.0) * (t - 3.0)).exp(),
            0.01 * (0.8 * t).cos(),
            0.1 * (0.8 * t).sin(),
            -0.02 * (0.8 * t).sin()
        ));
    }
    std::fs::write(&f, s).unwrap();
    for channel in ["lateral", "vertical", "yaw"] {
        let out = d.join(format!("out-{channel}"));
        let o = mca!()
            .args(["tune", "--tune", "weights", "--channel", channel])
            .args(["--algo", "boa", "--pop", "4", "--iters", "2", "--runs", "1"])
            .arg("--scenario")
            .arg(&f)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(code(&o), 0, "{channel}: {}", stderr(&o));
        let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
        assert!(best.contains(&format!("channel = \"{channel}\"")), "{best}");
        // The tuned file is that channel's table of a 6-DoF configuration (issue 21).
        let six = mca_cueing::sixdof::SixDofConfig::from_toml_str(&best).unwrap();
        let ch = mca_cueing::Channel::from_name(channel).unwrap();
        assert_eq!(six.get(ch).channel, ch);
        six.validate().unwrap();
    }
    let other = d.join("lateral.toml");
    std::fs::write(&other, "channel = \"lateral\"\n").unwrap();
    let o = mca!()
        .args([
            "tune",
            "--tune",
            "weights",
            "--channel",
            "yaw",
            "--algo",
            "boa",
        ])
        .arg("--config")
        .arg(&other)
        .arg("--scenario")
        .arg(&f)
        .arg("--out")
        .arg(d.join("bad"))
        .output()
        .unwrap();
    assert_ne!(code(&o), 0);
    assert!(stderr(&o).contains("lateral channel"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}

/// Without `--channel` and `--config`, `mca tune` starts from the longitudinal-only default
/// (`CueingConfig::default()`, the controller `mca simulate` runs), not from the 6-DoF
/// longitudinal channel's default: every field the tuning does not search is that default's.
#[test]
fn tune_without_channel_or_config_starts_from_the_longitudinal_default() {
    use mca_cueing::{Channel, CueingConfig, sixdof};
    let base = CueingConfig::default();
    // The two defaults differ (the 6-DoF channel has the midsize hexapod's rates), so the
    // check below tells them apart.
    assert_ne!(
        base.limits,
        sixdof::channel_default(Channel::Longitudinal).limits
    );
    let d = temp_dir("default-base");
    let f = d.join("a.csv");
    drive(&f, 3.0, 2.0, 1.5);
    let out = d.join("out");
    let o = mca!()
        .args(["tune", "--tune", "weights", "--algo", "boa"])
        .args(["--pop", "3", "--iters", "1", "--runs", "1"])
        .arg("--scenario")
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
    let tuned = CueingConfig::from_toml_str(&best).unwrap();
    assert_eq!(tuned.limits, base.limits);
    assert_eq!((tuned.np, tuned.nc), (base.np, base.nc));
    assert_eq!(tuned.reference, base.reference);
    assert_eq!(tuned.decay_tau, base.decay_tau);
    assert_eq!(tuned.scaling, base.scaling);
    let _ = std::fs::remove_dir_all(&d);
}
