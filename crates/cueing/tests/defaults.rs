//! The shipped configurations: `configs/default.toml` is exactly `CueingConfig::default()` (the
//! tuning's output, docs/fidelity.md §5) and `configs/paper.toml` exactly `CueingConfig::paper()`
//! (the study's controller); the default uses the causal decay predictor and the tilt split.

use mca_cueing::config::{ReferenceMode, TUNED_TILT_RATE_MAX};
use mca_cueing::{CueingConfig, Scenario, simulate};
use std::path::PathBuf;

fn configs() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../configs")
}

#[test]
fn the_shipped_files_are_the_defaults() {
    let d = CueingConfig::from_toml_path(configs().join("default.toml")).unwrap();
    assert_eq!(d, CueingConfig::default());
    let p = CueingConfig::from_toml_path(configs().join("paper.toml")).unwrap();
    assert_eq!(p, CueingConfig::paper());
    for f in [
        "fidelity-start.toml",
        "fidelity-stage2.toml",
        "fidelity-stage5-start.toml",
        "fidelity-stage5a.toml",
        "fidelity-beyond.toml",
        "preview-start.toml",
        "preview-tuned.toml",
    ] {
        CueingConfig::from_toml_path(configs().join(f))
            .unwrap()
            .validate()
            .unwrap();
    }
}

#[test]
fn the_default_is_causal_with_the_tilt_split_and_the_paper_is_not() {
    let d = CueingConfig::default();
    assert_eq!(d.reference, ReferenceMode::DecayNext);
    assert_eq!(d.limits.tilt_rate_max, Some(TUNED_TILT_RATE_MAX));
    // Below the 3.6 °/s pitch-rate threshold.
    assert!(TUNED_TILT_RATE_MAX < 3.6_f64.to_radians());
    assert!(d.excess_above.is_some() && d.pitch_target_tau.is_some());
    assert_eq!(
        d.limits.plan_margin,
        mca_cueing::config::DEFAULT_PLAN_MARGIN
    );
    let p = CueingConfig::paper();
    assert_eq!(p.reference, ReferenceMode::Constant);
    assert_eq!(p.limits.tilt_rate_max, None);
    assert_eq!((p.excess_above, p.pitch_target_tau), (None, None));
    // Only the controller differs: the same plant, limits of Table I, scaling, horizons.
    assert_eq!((d.np, d.nc, d.dt), (p.np, p.nc, p.dt));
    assert_eq!(d.scaling, p.scaling);
    assert_eq!(
        mca_cueing::Limits {
            tilt_rate_max: None,
            plan_margin: 0.0,
            ..d.limits
        },
        p.limits
    );
}

#[test]
fn the_default_runs_the_builtin_drive_safely() {
    let cfg = CueingConfig::default().validate().unwrap();
    let sim = simulate(&cfg, &Scenario::builtin(cfg.dt()).unwrap()).unwrap();
    let m = &sim.metrics;
    assert_eq!(m.workspace_violations, 0);
    assert_eq!(m.infeasible_steps, 0);
    assert_eq!(m.envelope_steps, 0);
    assert_eq!(m.hexapod.as_ref().unwrap().violations, 0);
    // Every commanded pitch rate within Table I, the tilt within its limit + rotation.
    assert!(m.peak_w_pitch <= cfg.limits().w_max + 1e-9);
}
