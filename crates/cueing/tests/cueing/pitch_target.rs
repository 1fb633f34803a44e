//! The MPC's pitch target (`rotation_target_tau`): with the paper's pre-scaling a
//! faithfully rendered vehicle pitch `s_r·θ` tilts the platform's gravity vector by `s_r·g·θ`
//! while the specific-force reference holds only `s_t·g·θ`; the MPC then spends its tilt input
//! cancelling the difference on every road bump, and the rendered bump is too small. The pitch
//! target adds `Otolith{(s_r − s_t)·g·HP_τ(θ)}` to what the MPC tracks (never to what the
//! metrics judge by).

use mca_cueing::channel::G;
use mca_cueing::reference::PitchTarget;
use mca_cueing::{ChannelDrive, CueingConfig, CueingError, Scaling, VestibularModels, simulate};
use mca_vestibular::OtolithModel;

const DT: f64 = 0.01;

/// A step of the vehicle pitch: the high-pass of a step is `α^{j+1}·θ₀` (`α = e^{−dt/τ}`, `j`
/// samples after the step), so the target is the otolith's response to that sequence — a second
/// computation with the vestibular crate's own filter.
#[test]
fn the_target_is_the_otolith_of_the_high_passed_scaled_pitch() {
    let models = VestibularModels::paper();
    let scaling = Scaling::default();
    for tau in [0.05, 0.2, 3.0, 1e6] {
        let mut target = PitchTarget::new(&models, scaling, tau, DT).unwrap();
        let mut otolith = OtolithModel::paper().filter(DT).unwrap();
        let alpha = (-DT / tau).exp();
        let gain = (scaling.rotational - scaling.translational) * G;
        let (theta0, start) = (0.03, 20);
        let mut worst = 0.0f64;
        for k in 0..600i32 {
            let theta = if k < start { 0.0 } else { theta0 };
            let hp = if k < start {
                0.0
            } else {
                alpha.powi(k - start + 1) * theta0
            };
            let want = otolith.step(gain * hp).unwrap();
            let got = target.step(theta).unwrap();
            worst = worst.max((got - want).abs());
            // One sample ahead with the input held: the otolith's next output for it.
            assert!((target.next_held() - otolith.output(gain * hp)).abs() < 1e-12);
        }
        assert!(worst < 1e-12, "τ = {tau}: largest difference {worst}");
        target.reset();
        assert_eq!(target.step(0.0).unwrap(), 0.0);
    }
}

/// Road bumps: the vehicle pitches ±0.5° at 1.5 Hz with no acceleration. Without the pitch
/// target the MPC (the weights it was tuned with: the longitudinal default on library v1,
/// docs/tuning/v1/default-v1.toml) renders the bump smaller than `s_r·θ`, because its tilt
/// cancels the gravity component of the pitch it renders; with it the sensed pitch rate follows
/// the reference more closely. (The default on library v2 weighs the pitch rate so little that
/// the target moves its ω̂ RMSE by 2.5 % only.)
#[test]
fn on_road_bumps_the_pitch_target_renders_more_of_the_pitch() {
    let n = 2000;
    let (amp, f) = (0.5f64.to_radians(), 1.5);
    let w = 2.0 * std::f64::consts::PI * f;
    let t = |k: usize| k as f64 * DT;
    let theta: Vec<f64> = (0..n).map(|k| amp * (w * t(k)).sin()).collect();
    let rate: Vec<f64> = (0..n).map(|k| amp * w * (w * t(k)).cos()).collect();
    let drive =
        ChannelDrive::from_samples("bumps", DT, 0.0, vec![0.0; n], rate, Some(theta)).unwrap();
    let run = |tau: Option<f64>| {
        let v1 = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../docs/tuning/v1/default-v1.toml");
        let c = CueingConfig {
            rotation_target_tau: tau,
            ..CueingConfig::from_toml_path(v1).unwrap()
        };
        simulate(&c.validate().unwrap(), &drive).unwrap()
    };
    let (off, on) = (run(None), run(Some(0.2)));
    for s in [&off, &on] {
        assert_eq!(s.metrics.workspace_violations, 0);
        assert_eq!(s.metrics.infeasible_steps, 0);
        assert_eq!(s.metrics.envelope_steps, 0);
    }
    let (e_off, e_on) = (off.metrics.rmse_w_hat, on.metrics.rmse_w_hat);
    assert!(
        e_on < 0.9 * e_off,
        "ω̂ RMSE with the target {e_on}, without {e_off}"
    );
    // The platform's pitch amplitude over the last 10 s, against s_r·θ.
    let peak = |s: &mca_cueing::Simulation| {
        s.trajectory.theta[n / 2..]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
    };
    let want = Scaling::default().rotational * amp;
    assert!(
        (peak(&on) - want).abs() < (peak(&off) - want).abs(),
        "pitch amplitude with the target {}, without {}, s_r·θ = {want}",
        peak(&on),
        peak(&off)
    );
}

/// A grade far slower than `τ` is still rendered at the translational scale: the specific-force
/// error barely changes (by less than 1 % of the reference), while tracking the whole pitch at
/// `s_r` (`τ` = 1e6 s) makes it several times larger.
#[test]
fn a_slow_grade_is_left_to_the_translational_scale() {
    let n = 4000;
    // 0 → 3 % grade over 20 s (a ramp of the pitch), held.
    let theta: Vec<f64> = (0..n)
        .map(|k| 0.03 * ((k as f64 * DT - 5.0) / 20.0).clamp(0.0, 1.0))
        .collect();
    let rate: Vec<f64> = (0..n)
        .map(|k| {
            let s = k as f64 * DT;
            if (5.0..25.0).contains(&s) {
                0.03 / 20.0
            } else {
                0.0
            }
        })
        .collect();
    let drive =
        ChannelDrive::from_samples("grade", DT, 0.0, vec![0.0; n], rate, Some(theta)).unwrap();
    let run = |tau: Option<f64>| {
        let c = CueingConfig {
            rotation_target_tau: tau,
            ..CueingConfig::default()
        };
        simulate(&c.validate().unwrap(), &drive).unwrap()
    };
    let (off, on, whole) = (run(None), run(Some(0.2)), run(Some(1e6)));
    let (e_off, e_on, e_whole) = (
        off.metrics.rmse_f_hat,
        on.metrics.rmse_f_hat,
        whole.metrics.rmse_f_hat,
    );
    // Barely changed: by less than 1 % of the sensed specific force the grade asks for.
    let peak = off
        .trajectory
        .f_hat_ref
        .iter()
        .fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(
        (e_on - e_off).abs() < 0.01 * peak,
        "f̂ RMSE with τ = 0.2 s {e_on}, without {e_off} (peak reference {peak})"
    );
    // Tracking the whole pitch at s_r would render the grade 2.5× too strong.
    assert!(
        e_whole > 3.0 * e_on,
        "f̂ RMSE with τ = 1e6 s {e_whole}, τ = 0.2 s {e_on}"
    );
}

#[test]
fn the_setting_is_checked_and_round_trips() {
    let c = CueingConfig::from_toml_str("rotation_target_tau = \"off\"").unwrap();
    assert_eq!(c.rotation_target_tau, None);
    let c = CueingConfig::from_toml_str("rotation_target_tau = 0.25").unwrap();
    assert_eq!(c.rotation_target_tau, Some(0.25));
    let back = CueingConfig::from_toml_str(&c.to_toml_string()).unwrap();
    assert_eq!(back, c);
    for bad in [
        "rotation_target_tau = -1.0",
        "rotation_target_tau = 0.0",
        "rotation_target_tau = nan",
    ] {
        let e = CueingConfig::from_toml_str(bad)
            .unwrap()
            .validate()
            .unwrap_err();
        assert!(
            matches!(&e, CueingError::InvalidConfig { field, .. } if field == "rotation_target_tau"),
            "{bad}: {e}"
        );
    }
    let e = CueingConfig::from_toml_str("reference = \"vehicle\"\nrotation_target_tau = 0.2")
        .unwrap()
        .validate()
        .unwrap_err();
    assert!(e.to_string().contains("rotation_target_tau"), "{e}");
    assert!(
        CueingConfig::from_toml_str("rotation_target_tau = \"on\"").is_err(),
        "a keyword other than \"off\" is a parse error"
    );
}
