//! The 6-DoF comparison's report: its Markdown and JSON read back as the two runs' values, and
//! the winners are the lower RMSE and the higher CC, computed here again.

use mca_cueing::sixdof::{self, SixDofConfig};
use mca_cueing::{Channel, Metrics, Recording, WashoutConfig};
use mca_tuning::sixdof_comparison::SixDofComparison;
use serde_json::Value;

/// Who wins by hand: the lower RMSE, the higher CC, `n/a` where either is undefined.
fn by_hand(m: &Metrics, w: &Metrics) -> Vec<String> {
    let lower = |a: f64, b: f64| match a.partial_cmp(&b) {
        Some(std::cmp::Ordering::Less) => "mpc",
        Some(std::cmp::Ordering::Greater) => "washout",
        _ => "tie",
    };
    let higher = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => lower(b, a),
        _ => "n/a",
    };
    vec![
        lower(m.rmse_f_hat, w.rmse_f_hat).to_string(),
        higher(m.cc_f_hat, w.cc_f_hat).to_string(),
        lower(m.rmse_w_hat, w.rmse_w_hat).to_string(),
        higher(m.cc_w_hat, w.cc_w_hat).to_string(),
    ]
}

#[test]
fn the_report_reads_back_as_the_two_runs() {
    let cfg = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let drive = Recording::builtin_lap(cfg.dt())
        .unwrap()
        .truncated(300)
        .unwrap();
    let wcfg = WashoutConfig::default();
    let mpc = sixdof::simulate(&cfg, &drive).unwrap();
    let wo = sixdof::run(&mut sixdof::washout(&cfg, &wcfg).unwrap(), &drive, &cfg).unwrap();
    let cmd = vec!["compare".to_string(), "--channels".into(), "all".into()];
    let report = SixDofComparison::new(&cmd, &drive, &cfg, &wcfg, (&mpc, &wo), 4);

    // The Markdown: two table rows per channel with each run's values, then the winners.
    let md = report.markdown();
    assert!(md.contains("Command: `mca compare --channels all`"));
    let rows: Vec<Vec<&str>> = md
        .lines()
        .filter(|l| l.starts_with("| "))
        .map(|l| l.trim_matches('|').split('|').map(str::trim).collect())
        .collect();
    for c in Channel::ALL {
        for (name, run) in [("MPC", &mpc), ("washout", &wo)] {
            let row = rows
                .iter()
                .find(|r| r[0] == c.name() && r[1] == name)
                .unwrap_or_else(|| panic!("no row {c} {name}"));
            let m = run.metrics(c);
            let rmse_f: f64 = row[2].parse().unwrap();
            let rmse_w: f64 = row[4].parse().unwrap();
            assert!((rmse_f - m.rmse_f_hat).abs() <= 5e-6, "{c} {name}");
            assert!((rmse_w - m.rmse_w_hat).abs() <= 5e-6, "{c} {name}");
            assert_eq!(row[6], m.workspace_violations.to_string());
        }
        let want = by_hand(mpc.metrics(c), wo.metrics(c));
        let win = rows
            .iter()
            .find(|r| r[0] == c.name() && r.len() == 5)
            .unwrap_or_else(|| panic!("no winners row {c}"));
        assert_eq!(win[1..], want, "{c}");
    }
    assert!(md.contains(&format!(
        "Pose checks: MPC {} cartesian / {} leg violations, washout {} / {}.",
        mpc.cartesian_violations, mpc.leg_violations, wo.cartesian_violations, wo.leg_violations
    )));

    // The JSON: per channel both runs' metrics and the same winners.
    let v: Value = serde_json::from_str(&serde_json::to_string(&report).unwrap()).unwrap();
    assert_eq!(v["samples"], 300);
    assert_eq!(v["exit_status"], 4);
    assert_eq!(v["mpc"].as_str(), Some(mpc.algorithm.as_str()));
    for c in Channel::ALL {
        let ch = &v["channels"][c.name()];
        assert_eq!(
            ch["mpc"]["rmse_f_hat"].as_f64(),
            Some(mpc.metrics(c).rmse_f_hat)
        );
        assert_eq!(
            ch["washout"]["rmse_w_hat"].as_f64(),
            Some(wo.metrics(c).rmse_w_hat)
        );
        let want = by_hand(mpc.metrics(c), wo.metrics(c));
        let got: Vec<&str> = ["rmse_f_hat", "cc_f_hat", "rmse_w_hat", "cc_w_hat"]
            .iter()
            .map(|k| ch["winner"][k].as_str().unwrap())
            .collect();
        assert_eq!(got, want, "{c}");
    }
    assert_eq!(
        v["pose"]["washout"]["leg_range_m"][1].as_f64(),
        Some(wo.leg_range.1)
    );
    assert_eq!(
        v["pose"]["mpc"]["leg_violations"].as_u64(),
        Some(mpc.leg_violations as u64)
    );
}

/// The printed summary: a row per channel with both runs' RMSE of the specific force
/// (`MPC / washout`, 4 decimals) and the winners computed by hand.
#[test]
fn the_summary_has_both_runs_values_and_the_winners_per_channel() {
    let cfg = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let drive = Recording::builtin_lap(cfg.dt())
        .unwrap()
        .truncated(300)
        .unwrap();
    let wcfg = WashoutConfig::default();
    let mpc = sixdof::simulate(&cfg, &drive).unwrap();
    let wo = sixdof::run(&mut sixdof::washout(&cfg, &wcfg).unwrap(), &drive, &cfg).unwrap();
    let cmd = vec!["compare".to_string()];
    let report = SixDofComparison::new(&cmd, &drive, &cfg, &wcfg, (&mpc, &wo), 0);
    let s = report.summary(std::path::Path::new("dir"));
    let lines: Vec<&str> = s.lines().collect();
    assert_eq!(lines.len(), 3 + Channel::ALL.len(), "{s}");
    assert_eq!(
        lines[0],
        format!(
            "{} (300 samples): 6-DoF MPC ({}) vs washout",
            drive.name(),
            mpc.algorithm
        )
    );
    for (line, c) in lines[2..].iter().zip(Channel::ALL) {
        let (m, w) = (mpc.metrics(c), wo.metrics(c));
        assert!(line.starts_with(c.name()), "{line}");
        let rmse = format!("{:.4} / {:.4}", m.rmse_f_hat, w.rmse_f_hat);
        assert!(line.contains(&rmse), "{line}");
        assert!(line.ends_with(&by_hand(m, w).join(", ")), "{line}");
    }
    assert_eq!(
        lines[lines.len() - 1],
        "(MPC/washout); wrote dir/compare6.md"
    );
}
