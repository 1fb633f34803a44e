//! The typed run reports (`metrics.json`): what is written reads back as the run's values, the
//! timing percentiles are the nearest-rank ones, the totals add up from their parts.

use mca_cueing::report::{POSE_AXES, RunReport, StepTiming};
use mca_cueing::sixdof::{self, SixDofConfig};
use mca_cueing::{AlgorithmKind, Channel, CueingConfig, Recording};
use serde_json::Value;

#[test]
fn step_timing_is_the_nearest_rank_percentiles() {
    // 100, 99, …, 1: sorted 1..=100, so rank k holds k.
    let s: Vec<f64> = (1..=100).rev().map(f64::from).collect();
    let t = StepTiming::of(&s);
    assert_eq!((t.median, t.p90, t.p99, t.max), (50.5, 90.0, 99.0, 100.0));
    let t = StepTiming::of(&[7.0]);
    assert_eq!((t.median, t.p90, t.p99, t.max), (7.0, 7.0, 7.0, 7.0));
    assert_eq!(StepTiming::of(&[]), StepTiming::default());
    // 11 values 0..=10: p90 is rank ceil(9.9) = 10, the value 9.
    let s: Vec<f64> = (0..=10).map(f64::from).collect();
    assert_eq!(StepTiming::of(&s).p90, 9.0);
}

#[test]
fn the_longitudinal_report_reads_back_as_the_run() {
    let cfg = CueingConfig::default()
        .validate()
        .unwrap()
        .with_horizons(60, 3)
        .unwrap();
    let drive = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(400)
        .unwrap();
    let sim = mca_cueing::simulate(&cfg, &drive).unwrap();
    let report = RunReport::one_channel(AlgorithmKind::Mpc, &cfg, None, &drive, &sim);
    let text = serde_json::to_string_pretty(&report).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["algorithm"], "mpc");
    assert_eq!(v["samples"], 400);
    // The one channel the run cues, and only it.
    assert_eq!(v["channels"].as_object().unwrap().len(), 1);
    let ch = &v["channels"]["longitudinal"];
    assert_eq!((ch["np"].as_u64(), ch["nc"].as_u64()), (Some(60), Some(3)));
    assert_eq!(
        (&ch["translation"], &ch["rotation"]),
        (&"x".into(), &"theta".into())
    );
    let m = &ch["metrics"];
    assert_eq!(m["samples"], 400);
    assert_eq!(m["rmse_f_hat"].as_f64(), Some(sim.metrics.rmse_f_hat));
    assert_eq!(m["peak_x"].as_f64(), Some(sim.metrics.peak_x));
    // The pose checks are the trajectory's hexapod check; the box is the channel's limits on
    // its axes (surge and pitch), 0 elsewhere.
    let h = sim.trajectory.hexapod.as_ref().unwrap();
    assert_eq!(v["leg_violations"].as_u64(), Some(h.violations as u64));
    assert_eq!(v["leg_range_m"][0].as_f64(), Some(h.min_leg));
    assert_eq!(v["leg_range_m"][1].as_f64(), Some(h.max_leg));
    assert_eq!(v["leg_stroke_m"][1].as_f64(), Some(h.leg_max_allowed));
    let l = cfg.limits();
    let want = [l.translation_max, 0.0, 0.0, 0.0, l.rotation_max, 0.0];
    for (k, w) in want.iter().enumerate() {
        assert_eq!(v["position_box"][k].as_f64(), Some(*w), "{k}");
    }
    let cart = v["cartesian_violations"].as_u64().unwrap();
    assert_eq!(
        v["violations"].as_u64(),
        Some(h.violations as u64 + cart + sim.metrics.workspace_violations as u64)
    );
    assert!(v["washout"].is_null());
    // The configuration written is the one run: it reads back as a configuration.
    let back: CueingConfig = serde_json::from_value(v["config"].clone()).unwrap();
    assert_eq!(&back, cfg.config());
}

#[test]
fn the_six_dof_report_reads_back_as_the_run() {
    let cfg = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let drive: Recording = Recording::builtin_lap(cfg.dt())
        .unwrap()
        .truncated(500)
        .unwrap();
    let washout = mca_cueing::WashoutConfig::default();
    let run = sixdof::run(&mut sixdof::washout(&cfg, &washout).unwrap(), &drive, &cfg).unwrap();
    let report = RunReport::six_dof(
        AlgorithmKind::Washout,
        &cfg,
        Some(&washout),
        &drive,
        &run,
        1.5,
    );
    let v: Value = serde_json::from_str(&serde_json::to_string(&report).unwrap()).unwrap();
    assert_eq!(v["algorithm"], "washout");
    assert_eq!(v["samples"], 500);
    assert_eq!(v["setup_ms"], 1.5);
    let mut workspace = 0;
    for c in Channel::ALL {
        let ch = &v["channels"][c.name()];
        let m = run.metrics(c);
        assert_eq!(
            ch["metrics"]["rmse_f_hat"].as_f64(),
            Some(m.rmse_f_hat),
            "{c}"
        );
        assert_eq!(
            ch["metrics"]["rmse_w_hat"].as_f64(),
            Some(m.rmse_w_hat),
            "{c}"
        );
        assert_eq!(ch["np"].as_u64(), Some(cfg.channel(c).np() as u64), "{c}");
        workspace += ch["metrics"]["workspace_violations"].as_u64().unwrap();
    }
    // The pose checks sit at the top level, and the total is their sum with the channels'.
    assert_eq!(v["leg_range_m"][0].as_f64(), Some(run.leg_range.0));
    assert_eq!(v["leg_range_m"][1].as_f64(), Some(run.leg_range.1));
    let legs = v["leg_violations"].as_u64().unwrap();
    let cart = v["cartesian_violations"].as_u64().unwrap();
    assert_eq!(v["violations"].as_u64(), Some(legs + cart + workspace));
    for (k, axis) in POSE_AXES.iter().enumerate() {
        assert_eq!(v["position_box_axes"][k], *axis);
        assert_eq!(v["position_box"][k].as_f64(), Some(cfg.half_widths()[k]));
    }
    let mut steps = run.step_us.clone();
    steps.sort_by(f64::total_cmp);
    assert_eq!(v["step_us"]["max"].as_f64(), steps.last().copied());
    assert_eq!(
        v["washout"]["channel"],
        serde_json::to_value(washout.channel).unwrap()
    );
}

/// The printed summary of a 6-DoF run (`mca_cueing::summary`): a row per channel in order,
/// `—` for the half a channel lacks, and the pose line's counts are the run's.
#[test]
fn the_six_dof_summary_has_a_row_per_channel_and_the_run_s_counts() {
    let cfg = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let drive = Recording::builtin_lap(cfg.dt())
        .unwrap()
        .truncated(300)
        .unwrap();
    let washout = mca_cueing::WashoutConfig::default();
    let run = sixdof::run(&mut sixdof::washout(&cfg, &washout).unwrap(), &drive, &cfg).unwrap();
    let table = mca_cueing::summary::channel_table(&run);
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(rows.len(), 1 + Channel::ALL.len());
    assert!(rows[0].starts_with("channel "), "{table}");
    for (row, c) in rows[1..].iter().zip(Channel::ALL) {
        assert!(row.starts_with(c.name()), "{row}");
        // The vertical channel has no rotation, the yaw channel no translation.
        let dashes = row.matches('—').count();
        let want = usize::from(matches!(c, Channel::Vertical | Channel::Yaw));
        assert_eq!(dashes, want, "{row}");
    }
    let out = std::path::Path::new("out-dir");
    let s = mca_cueing::summary::simulate_summary(true, &cfg, &drive, &run, out);
    assert!(
        s.starts_with(&format!(
            "{} (300 samples), 6-DoF classical washout filter\n",
            drive.name()
        )),
        "{s}"
    );
    assert!(s.contains(&table), "{s}");
    let pose = format!(
        "pose: {} cartesian violations, {} leg violations;",
        run.cartesian_violations, run.leg_violations
    );
    assert!(s.contains(&pose), "{s}");
    assert!(s.ends_with("; wrote out-dir\n"), "{s}");
}

/// The printed summary of a longitudinal run: the headline names the horizons, the counts and
/// peaks are the run's metrics.
#[test]
fn the_longitudinal_summary_shows_the_run_s_metrics() {
    let cfg = CueingConfig::default()
        .validate()
        .unwrap()
        .with_horizons(60, 3)
        .unwrap();
    let drive = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(300)
        .unwrap();
    let sim = mca_cueing::simulate(&cfg, &drive).unwrap();
    let m = &sim.metrics;
    let out = std::path::Path::new("o");
    let s = mca_cueing::summary::longitudinal_summary(false, &cfg, &drive, m, out);
    let lines: Vec<&str> = s.lines().collect();
    assert_eq!(lines.len(), 4, "{s}");
    assert!(lines[0].starts_with(&format!("{} (300 samples), Np=60 Nc=3, ", drive.name())));
    assert!(lines[1].starts_with(&format!("RMSE w_hat {:.5} rad/s", m.rmse_w_hat)));
    let counts = format!(
        "violations {}, infeasible steps {}, envelope steps {}",
        m.workspace_violations, m.infeasible_steps, m.envelope_steps
    );
    assert!(lines[2].contains(&counts), "{s}");
    assert!(lines[3].ends_with("; wrote o"), "{s}");
    let w = mca_cueing::summary::longitudinal_summary(true, &cfg, &drive, m, out);
    assert!(w.starts_with(&format!(
        "{} (300 samples), classical washout filter\n",
        drive.name()
    )));
}
