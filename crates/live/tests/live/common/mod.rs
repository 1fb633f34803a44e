//! Helpers shared by the live-loop tests.
#![allow(dead_code)]

use mca_cueing::{Channel, Recording};
use mca_cueing::{ChannelDrive, ClosedLoop, CueingConfig, MpcCueing, Trajectory, ValidatedConfig};
use mca_live::generic::GenericEncoder;
use mca_live::replay::telemetry_of;
use mca_live::rt::{Core, CoreSettings};
use mca_live::safety::SafetySettings;
use mca_live::{Encoder, source::decoder_for};

/// A small, fast MPC (the tests' controller): the stage-4 default's controller structure (the
/// tilt split, `decay-next`) with fixed weights, so that the loop's tests do not move with each
/// re-tuning of the shipped default (whose rotation tracking follows the vehicle pitch rate so
/// closely that F1's differentiated rates move its surge by more than the tolerance below).
pub fn cfg() -> ValidatedConfig {
    CueingConfig::from_toml_str(
        "np = 150\nnc = 4\nreference = \"decay-next\"\ndecay_tau = 852.2\ndecay_tau_w = 0.069\n\
         rotation_target_tau = \"off\"\nexcess_above = \"off\"\n\
         [limits]\ntilt_rate_max = 0.0364\nplan_margin = 0.001\n\
         [weights]\nf_hat = 0.0295\nw_hat = 0.131\nx = 3.58\nv = 3.03\ntheta = 0.0776\n\
         w_pitch = 0.332\ndw_pitch = 46.0\nw_tilt = 0.864\ndw_tilt = 0.0622\nw_rot = 12064.0\n",
    )
    .unwrap()
    .validate()
    .unwrap()
}

/// A core with the generic input, `ramp` seconds of start-up ramp and loss timeout `timeout`.
pub fn core(cfg: &ValidatedConfig, ramp: f64, timeout: f64) -> Core {
    core_for(cfg, "generic", ramp, timeout)
}

/// A core reading `input` (a format name), as [`core`].
pub fn core_for(cfg: &ValidatedConfig, input: &str, ramp: f64, timeout: f64) -> Core {
    let settings = CoreSettings {
        safety: SafetySettings {
            ramp,
            timeout,
            ..SafetySettings::default()
        },
        ..CoreSettings::default()
    };
    Core::new(
        cfg,
        Box::new(MpcCueing::new(cfg).unwrap()),
        decoder_for(input).unwrap(),
        settings,
    )
    .unwrap()
}

/// The built-in drive's first `n` samples.
pub fn drive(cfg: &ValidatedConfig, n: usize) -> ChannelDrive {
    Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(n)
        .unwrap()
}

/// A drive that moves from its first sample on (the built-in one stands still for 2 s):
/// launches and brakes with pitch, `n` samples.
pub fn lively(cfg: &ValidatedConfig, n: usize) -> ChannelDrive {
    let dt = cfg.dt();
    let a: Vec<f64> = (0..n)
        .map(|k| 3.0 * (k as f64 * dt * 0.9).sin() + 1.0)
        .collect();
    let w: Vec<f64> = (0..n).map(|k| 0.05 * (k as f64 * dt * 2.1).cos()).collect();
    let th: Vec<f64> = (0..n).map(|k| 0.01 * (k as f64 * dt * 2.1).sin()).collect();
    ChannelDrive::from_samples("lively", dt, 0.0, a, w, Some(th)).unwrap()
}

/// The generic packets of a scenario (acceleration form, or specific force).
pub fn packets(s: &ChannelDrive, specific_force: bool) -> Vec<Vec<u8>> {
    let mut enc = GenericEncoder::new(specific_force);
    s.samples()
        .map(|x| {
            let mut b = Vec::new();
            enc.encode(&telemetry_of(&x), &mut b).unwrap();
            b
        })
        .collect()
}

/// The offline closed loop of the MPC of `cfg` over `s`.
pub fn offline(cfg: &ValidatedConfig, s: &ChannelDrive) -> Trajectory {
    let mut mpc = MpcCueing::new(cfg).unwrap();
    ClosedLoop::from_config(cfg)
        .unwrap()
        .run(&mut mpc, s)
        .unwrap()
}

/// The packets of a fixture file of `tests/fixtures/` (one hex-encoded packet per line).
pub fn fixture(name: &str) -> Vec<Vec<u8>> {
    let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .map(|l| {
            (0..l.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(&l[i..i + 2], 16).unwrap())
                .collect()
        })
        .collect()
}
