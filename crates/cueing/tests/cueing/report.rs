//! The typed run reports (`metrics.json`): what is written reads back as the run's values, the
//! timing percentiles are the nearest-rank ones, the totals add up from their parts.

use mca_cueing::report::{POSE_AXES, RunReport, SixDofRunReport, StepTiming};
use mca_cueing::sixdof::{self, SixDofConfig};
use mca_cueing::{AlgorithmKind, Channel, CueingConfig, MotionScenario, Scenario};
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
    let drive = Scenario::builtin(cfg.dt()).unwrap().truncated(400).unwrap();
    let sim = mca_cueing::simulate(&cfg, &drive).unwrap();
    let text =
        serde_json::to_string_pretty(&RunReport::new(AlgorithmKind::Mpc, &cfg, &drive, &sim))
            .unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["algorithm"], "mpc");
    assert_eq!(v["samples"], 400);
    assert_eq!((v["np"].as_u64(), v["nc"].as_u64()), (Some(60), Some(3)));
    assert_eq!(v["metrics"]["samples"], 400);
    assert_eq!(
        v["metrics"]["rmse_f_hat"].as_f64(),
        Some(sim.metrics.rmse_f_hat)
    );
    assert_eq!(v["metrics"]["peak_x"].as_f64(), Some(sim.metrics.peak_x));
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
    let drive: MotionScenario = MotionScenario::builtin_lap(cfg.dt())
        .unwrap()
        .truncated(500)
        .unwrap();
    let washout = mca_cueing::WashoutConfig::default();
    let run = sixdof::run(&mut sixdof::washout(&cfg, &washout).unwrap(), &drive, &cfg).unwrap();
    let report = SixDofRunReport::new(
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
