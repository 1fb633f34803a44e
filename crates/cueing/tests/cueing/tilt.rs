//! Perception-aware tilt: with a tilt-rate limit the MPC renders a sustained
//! specific force by tilting, and the tilt is not perceived as a rotation.
//!
//! The vehicle accelerates at a steady 2 m/s² for 30 s (no vehicle pitch), so the reference is
//! a sustained specific force `0.2·2 = 0.4 m/s²` through the otolith, and no rotation at all:
//! every sensed pitch rate is a false cue. With `limits.tilt_rate_max = 3 °/s` the platform tilts
//! to `θ = 0.4/g` at no more than 3 °/s, so the sensed pitch-rate error stays below the 3.6 °/s
//! perception threshold, and at the end the platform's sensed specific force equals the
//! reference. Without the split, the one pitch-rate input carries the default weight
//! `w_pitch = 300` against tilting at all; with a weak weight (`w_pitch = 1`) the same MPC tilts
//! faster than the threshold — the contrast shows what the split does: the tilt input is free
//! but slow, and `w_pitch` weighs only the rotation input.

use mca_cueing::channel::G;
use mca_cueing::metrics::PITCH_RATE_THRESHOLD;
use mca_cueing::{ChannelDrive, CueingConfig, simulate};

fn step_drive() -> ChannelDrive {
    let n = 3000;
    let a_x: Vec<f64> = (0..n).map(|k| if k < 50 { 0.0 } else { 2.0 }).collect();
    ChannelDrive::from_samples("step", 0.01, 0.0, a_x, vec![0.0; n], None).unwrap()
}

fn config(tilt: Option<f64>, w_pitch: f64) -> CueingConfig {
    let mut c = CueingConfig {
        np: 300,
        nc: 10,
        ..CueingConfig::paper()
    };
    c.limits.tilt_rate_max = tilt;
    c.weights.rotation_rate = w_pitch;
    c
}

#[test]
fn tilt_rate_limit_keeps_the_tilt_below_the_rotation_threshold() {
    let drive = step_drive();
    let r = 3.0f64.to_radians();
    // `w_pitch` (300 here) weighs only the rotation input: the tilt input is free.
    let sim = simulate(&config(Some(r), 300.0).validate().unwrap(), &drive).unwrap();
    let tr = &sim.trajectory;
    let worst = (0..tr.len())
        .map(|k| (tr.w_hat[k] - tr.w_hat_ref[k]).abs())
        .fold(0.0f64, f64::max);
    assert!(
        worst < PITCH_RATE_THRESHOLD,
        "sensed pitch-rate error {worst} ≥ threshold {PITCH_RATE_THRESHOLD}"
    );
    assert_eq!(sim.metrics.time_above_w_threshold, 0.0);
    // The commanded pitch rate is essentially tilt: the heavily weighted rotation input adds
    // little to the 3 °/s (0.0524 rad/s), the total stays below the threshold.
    let peak_w = tr.w_pitch_cmd.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    assert!(peak_w < PITCH_RATE_THRESHOLD, "peak ω = {peak_w}");
    // The sustained specific force is rendered: the platform has tilted to 0.4/g and senses
    // what the reference senses.
    let last = tr.len() - 1;
    assert!(
        (tr.theta[last] - 0.4 / G).abs() < 2e-3,
        "θ = {}",
        tr.theta[last]
    );
    let e = (tr.f_hat[last] - tr.f_hat_ref[last]).abs();
    assert!(
        e < 0.01 * tr.f_hat_ref[last].abs(),
        "f̂ error at the end {e}"
    );
    assert_eq!(sim.metrics.workspace_violations, 0);
    assert_eq!(sim.metrics.infeasible_steps, 0);

    // The contrast: the same weights without the split tilt faster than perceived.
    let free = simulate(&config(None, 1.0).validate().unwrap(), &drive).unwrap();
    assert!(
        free.metrics.time_above_w_threshold > 0.0,
        "without the tilt-rate limit the tilt should be perceived"
    );
}

/// The rotation input tracks the scaled vehicle pitch rate when `weights.w_rot` asks for it,
/// and does not when only the input weight `w_pitch` speaks. With the `decay` predictor (a
/// pitch-rate pulse is predicted to fade) and with `preview`; the `constant` and `vehicle`
/// holds predict a rotation held for the whole horizon, which would run the platform into its
/// pitch limit, so the MPC does not follow a 0.5 Hz sine with them (their plans cancel it with
/// the tilt input; the command error then exceeds the signal) — a property of the prediction.
#[test]
fn rotation_input_tracks_the_vehicle_pitch_rate() {
    use mca_cueing::ReferenceMode;
    let n = 1500;
    let w: Vec<f64> = (0..n)
        .map(|k| 0.2 * (2.0 * std::f64::consts::PI * 0.5 * k as f64 * 0.01).sin())
        .collect();
    let drive =
        ChannelDrive::from_samples("pitch", 0.01, 0.0, vec![0.0; n], w.clone(), None).unwrap();
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let target: Vec<f64> = w.iter().map(|x| 0.5 * x).collect();
    for mode in [ReferenceMode::Decay, ReferenceMode::Preview] {
        let run = |w_rot: f64, w_pitch: f64| {
            let mut c = config(Some(3.0f64.to_radians()), w_pitch);
            c.reference = mode;
            c.decay_tau_w = Some(0.2);
            c.weights.w_rot = w_rot;
            c.weights.w_hat = 0.0;
            c.weights.f_hat = 0.0;
            c.weights.w_tilt = 1e3;
            let sim = simulate(&c.validate().unwrap(), &drive).unwrap();
            let err: Vec<f64> = sim
                .trajectory
                .w_pitch_cmd
                .iter()
                .zip(&target)
                .map(|(a, b)| a - b)
                .collect();
            rms(&err) / rms(&target)
        };
        let tracking = run(1e4, 0.0);
        let idle = run(0.0, 300.0);
        assert!(
            tracking < 0.2,
            "{mode:?}: relative tracking error {tracking}"
        );
        assert!(
            idle > 0.8,
            "{mode:?}: without w_rot the rotation should stay off ({idle})"
        );
    }
}
