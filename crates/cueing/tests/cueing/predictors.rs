//! The causal reference predictors against an independent computation.
//!
//! `MpcCueing` carries the `decay` and `vehicle` predictors as extra plant states
//! (`McaPlant::with_predictor`) and tracks the error outputs against 0 on its parametric fast
//! path. The independent computation builds the plain plant (`McaPlant::new`), forms the
//! predicted reference trajectory explicitly — `r_k·e^{−i·dt/τ}` for `decay`, `r̂_{k+1|k}·e^{−(i−1)·dt/τ}`
//! (`r̂_{k+1|k}`: the generator stepped twice with the sample held) for `decay-next`; for `vehicle` a
//! clone of the reference generator stepped `Np` times with the vehicle sample held, i.e. the
//! vestibular crate's own discrete filters instead of the augmented plant's matrix exponential —
//! and solves the same QP through `mca_mpc::Mpc` with `Reference::Trajectory` (the generic
//! path). The commands must agree step by step, and the predicted references must equal the
//! plant's predictor outputs.

use mca_cueing::controller::mpc_weights_and_bounds;
use mca_cueing::{Channel, Recording};
use mca_cueing::{
    ChannelSample, CueingAlgorithm, CueingConfig, McaPlant, MpcCueing, ReferenceGenerator,
    ReferenceMode, ValidatedConfig, VestibularModels,
};
use mca_mpc::{Backend, Mpc, MpcSettings, Reference, SoftPenalty};

const NP: usize = 200;
const NC: usize = 5;
/// The pitch-rate time constant of the decay predictor, relative to the specific force's.
const TAU_W_RATIO: f64 = 0.3;

fn config(reference: ReferenceMode, tau: f64) -> ValidatedConfig {
    CueingConfig {
        np: NP,
        nc: NC,
        reference,
        decay_tau: tau,
        decay_tau_w: Some(TAU_W_RATIO * tau),
        ..CueingConfig::paper()
    }
    .validate()
    .unwrap()
}

/// The explicit reference trajectory (`Np` rows of `[f̂, ω̂, 0, 0, 0]`) of the mode at sample
/// `s`, with `generator` positioned *before* `s`.
fn explicit_reference(
    mode: ReferenceMode,
    tau: f64,
    dt: f64,
    generator: &ReferenceGenerator,
    s: &ChannelSample,
    out: &mut [f64],
) {
    match mode {
        ReferenceMode::Decay => {
            let mut g = generator.clone();
            let r = g.step(s).unwrap();
            for i in 1..=NP {
                let kf = (-(i as f64) * dt / tau).exp();
                let kw = (-(i as f64) * dt / (TAU_W_RATIO * tau)).exp();
                out[(i - 1) * 5..i * 5].copy_from_slice(&[r[0] * kf, r[1] * kw, 0.0, 0.0, 0.0]);
            }
        }
        ReferenceMode::DecayNext => {
            // The reference at t_{k+1} with sample k held, then the decay.
            let mut g = generator.clone();
            g.step(s).unwrap();
            let r = g.step(s).unwrap();
            for i in 1..=NP {
                let kf = (-((i - 1) as f64) * dt / tau).exp();
                let kw = (-((i - 1) as f64) * dt / (TAU_W_RATIO * tau)).exp();
                out[(i - 1) * 5..i * 5].copy_from_slice(&[r[0] * kf, r[1] * kw, 0.0, 0.0, 0.0]);
            }
        }
        ReferenceMode::Vehicle => {
            let mut g = generator.clone();
            g.step(s).unwrap();
            for i in 1..=NP {
                let r = g.step(s).unwrap();
                out[(i - 1) * 5..i * 5].copy_from_slice(&[r[0], r[1], 0.0, 0.0, 0.0]);
            }
        }
        _ => unreachable!(),
    }
}

/// The controller's MPC rebuilt from its parts on `plain` (the plant without predictor states),
/// fed the explicit reference trajectory by the tests.
fn mirror_mpc(plain: &McaPlant, cfg: &ValidatedConfig) -> Mpc {
    let (weights, bounds) = mpc_weights_and_bounds(cfg);
    Mpc::new(
        &plain.mpc_plant().unwrap(),
        NP,
        NC,
        &weights,
        &bounds,
        &MpcSettings {
            backend: Backend::native(),
            soft: Some(SoftPenalty {
                l1: cfg.weights().slack,
                quadratic: 1.0,
            }),
            ..MpcSettings::default()
        },
    )
    .unwrap()
}

fn agree(mode: ReferenceMode, tau: f64) {
    let cfg = config(mode, tau);
    let dt = cfg.dt();
    let models = VestibularModels::paper();
    let plain = McaPlant::new(&models, dt).unwrap();
    let mut mirror = mirror_mpc(&plain, &cfg);
    let mut mpc = MpcCueing::new(&cfg).unwrap();
    let mut generator = ReferenceGenerator::new(&models, *cfg.scaling(), dt).unwrap();
    let drive = Recording::builtin(dt)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(1200)
        .unwrap();
    let mut r_traj = vec![0.0; NP * 5];
    let mut u_prev = [0.0; 2];
    let mut worst = 0.0f64;
    let mut moving = 0;
    for s in drive.samples() {
        let x_plain = mpc.plant_state()[..plain.nx()].to_vec();
        explicit_reference(mode, tau, dt, &generator, &s, &mut r_traj);
        let out = mirror
            .step(&x_plain, &u_prev, Reference::Trajectory(&r_traj))
            .unwrap();
        let want = [out.u[0], out.u[1]];
        let cmd = mpc.step(&s).unwrap();
        assert!(!mpc.diagnostics().envelope && !mpc.diagnostics().infeasible);
        generator.step(&s).unwrap();
        for (a, b) in [cmd.a_x, cmd.w_pitch].iter().zip(want) {
            worst = worst.max((a - b).abs());
        }
        if cmd.a_x.abs() > 1e-3 {
            moving += 1;
        }
        u_prev = [cmd.a_x, cmd.w_pitch];
    }
    assert!(
        moving > 100,
        "the drive must excite the controller ({moving})"
    );
    assert!(worst < 1e-7, "{mode:?}: worst command difference {worst:e}");
}

#[test]
fn decay_predictor_equals_the_explicit_decaying_reference() {
    agree(ReferenceMode::Decay, 0.7);
}

#[test]
fn decay_next_predictor_equals_the_explicit_reference_one_sample_ahead() {
    for tau in [0.7, 5.0] {
        agree(ReferenceMode::DecayNext, tau);
    }
}

#[test]
fn vehicle_predictor_equals_the_filters_driven_by_the_held_sample() {
    agree(ReferenceMode::Vehicle, 1.0);
}

/// A very long decay time constant is the constant hold.
#[test]
fn decay_with_a_long_time_constant_is_the_constant_hold() {
    let drive = Recording::builtin(0.01)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(600)
        .unwrap();
    let mut a = MpcCueing::new(&config(ReferenceMode::Decay, 1e6)).unwrap();
    let mut b = MpcCueing::new(&config(ReferenceMode::Constant, 1.0)).unwrap();
    for s in drive.samples() {
        let (ca, cb) = (a.step(&s).unwrap(), b.step(&s).unwrap());
        assert!((ca.a_x - cb.a_x).abs() < 1e-4 && (ca.w_pitch - cb.w_pitch).abs() < 1e-5);
    }
}

/// With the tilt split the predictors also carry the rotation input's reference (the scaled
/// vehicle pitch rate `s_r·ω_k`, decaying with `τ_ω`), and with `rotation_target_tau` the
/// specific-force target gains the pitch target ([`mca_cueing::reference::PitchTarget`], tested
/// against its own independent filter in `tests/cueing/pitch_target.rs`). The explicit trajectory has
/// the split plant's seven outputs `[f̂, ω̂, x, v, θ, ω_tilt + ω_rot, ω_rot]`:
///
/// * `decay`: `(r_f + p_k)·e^{−i·dt/τ}`, `r_ω·e^{−i·dt/τ_ω}`, `s_r ω_k·e^{−i·dt/τ_ω}`;
/// * `decay-next`: `(r̂_f,k+1|k + p_{k+1|k})·e^{−(i−1)·dt/τ}`, `r̂_ω,k+1|k·e^{−(i−1)·dt/τ_ω}`,
///   `s_r ω_k·e^{−(i−1)·dt/τ_ω}` — every reference starts from its one-step-ahead value with
///   the sample held (for the rotation input that is the held sample itself);
/// * with `excess_above = a`: the specific force's start value `f₀` splits into
///   `clamp(f₀, ±a)·e^{−lag·dt/τ} + (f₀ − clamp(f₀, ±a))·e^{−lag·dt/τ_x}`.
fn agree_split(
    mode: ReferenceMode,
    tau: f64,
    pitch_tau: Option<f64>,
    excess: Option<(f64, f64)>,
    transient: Option<f64>,
) {
    use mca_cueing::reference::PitchTarget;
    const NY: usize = 7;
    let mut c = config(mode, tau).config().clone();
    c.limits.tilt_rate_max = Some(0.05);
    c.weights.w_rot = 100.0;
    c.weights.w_tilt = 0.5;
    c.rotation_target_tau = pitch_tau;
    if let Some((a, tx)) = excess {
        c.excess_above = Some(a);
        c.excess_tau = tx;
    }
    c.transient_hz = transient;
    // With the frequency split alone the excess decays with excess_tau, the level is ±∞.
    let (level, tx) = match (excess, transient) {
        (Some(e), _) => (e.0, e.1),
        (None, _) => (f64::INFINITY, c.excess_tau),
    };
    let split = excess.is_some() || transient.is_some();
    let cfg = c.validate().unwrap();
    let dt = cfg.dt();
    let s_r = cfg.scaling().rotational;
    let tau_w = TAU_W_RATIO * tau;
    let models = VestibularModels::paper();
    let plain = McaPlant::with_options(&models, dt, None, true).unwrap();
    let mut mirror = mirror_mpc(&plain, &cfg);
    let mut mpc = MpcCueing::new(&cfg).unwrap();
    let mut generator = ReferenceGenerator::new(&models, *cfg.scaling(), dt).unwrap();
    let mut target = pitch_tau.map(|t| PitchTarget::new(&models, *cfg.scaling(), t, dt).unwrap());
    let drive = Recording::builtin(dt)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(1200)
        .unwrap();
    assert!(drive.samples().any(|s| s.tilt.unwrap_or(0.0) != 0.0));
    let mut r_traj = vec![0.0; NP * NY];
    let mut u_prev = [0.0; 3];
    let (mut worst, mut rotating) = (0.0f64, 0);
    // The frequency split's low-pass of the predicted specific force, by its definition
    // r̄_k = r̄_{k−1} + (1 − e^{−2π f_c dt})(f_k − r̄_{k−1}), r̄_{−1} = 0.
    let mut low = 0.0f64;
    for s in drive.samples() {
        let x_plain = mpc.plant_state()[..plain.nx()].to_vec();
        // The reference and the pitch target at this sample, and one sample ahead held.
        let mut g = generator.clone();
        let now = g.step(&s).unwrap();
        let next = g.step(&s).unwrap();
        let (p_now, p_next) = match target.as_mut() {
            Some(t) => {
                let p = t.step(s.tilt.unwrap_or(0.0)).unwrap();
                (p, t.next_held())
            }
            None => (0.0, 0.0),
        };
        let w = s_r * s.w;
        for i in 1..=NP {
            let (f0, w0, lag) = match mode {
                ReferenceMode::Decay => (now[0] + p_now, now[1], i as f64),
                ReferenceMode::DecayNext => (next[0] + p_next, next[1], (i - 1) as f64),
                _ => unreachable!(),
            };
            let (kf, kw) = ((-lag * dt / tau).exp(), (-lag * dt / tau_w).exp());
            if i == 1 {
                if let Some(fc) = transient {
                    low += (1.0 - (-2.0 * std::f64::consts::PI * fc * dt).exp()) * (f0 - low);
                }
            }
            let base = if transient.is_some() { low } else { f0 };
            // The excess split: the part beyond ±a (and, with the frequency split, above the
            // cut-off) decays with its own time constant.
            let f = if split {
                let held = base.clamp(-level, level);
                held * kf + (f0 - held) * (-lag * dt / tx).exp()
            } else {
                f0 * kf
            };
            r_traj[(i - 1) * NY..i * NY].copy_from_slice(&[f, w0 * kw, 0.0, 0.0, 0.0, 0.0, w * kw]);
        }
        let out = mirror
            .step(&x_plain, &u_prev, Reference::Trajectory(&r_traj))
            .unwrap();
        let cmd = mpc.step(&s).unwrap();
        assert!(
            !mpc.diagnostics().envelope && !mpc.diagnostics().infeasible,
            "{mode:?} {pitch_tau:?} {excess:?} {transient:?} at t = {}: {:?}",
            s.t,
            mpc.diagnostics()
        );
        generator.step(&s).unwrap();
        let want = [out.u[0], out.u[1] + out.u[2]];
        for (a, b) in [cmd.a_x, cmd.w_pitch].iter().zip(want) {
            worst = worst.max((a - b).abs());
        }
        if out.u[2].abs() > 1e-3 {
            rotating += 1;
        }
        u_prev = [out.u[0], out.u[1], out.u[2]];
    }
    assert!(
        rotating > 100,
        "the rotation input must be used ({rotating})"
    );
    assert!(
        worst < 1e-7,
        "{mode:?}, pitch target {pitch_tau:?}: worst command difference {worst:e}"
    );
}

#[test]
fn split_predictors_equal_the_explicit_reference_with_the_rotation_pitch_target_and_excess() {
    for (mode, pitch, excess, transient) in [
        (ReferenceMode::Decay, None, None, None),
        (ReferenceMode::DecayNext, None, None, None),
        (ReferenceMode::Decay, Some(0.2), None, None),
        (ReferenceMode::DecayNext, Some(0.2), None, None),
        (ReferenceMode::DecayNext, Some(5.0), None, None),
        // The built-in drive's reference reaches ≈ 0.7 m/s² on the launch: 0.5 splits it.
        (ReferenceMode::Decay, None, Some((0.5, 1.0)), None),
        (ReferenceMode::DecayNext, Some(0.2), Some((0.5, 1.0)), None),
        // The frequency split, alone and with the level split.
        (ReferenceMode::Decay, None, None, Some(0.3)),
        (ReferenceMode::DecayNext, Some(0.2), None, Some(1.5)),
        (
            ReferenceMode::DecayNext,
            Some(0.2),
            Some((0.5, 1.0)),
            Some(0.3),
        ),
    ] {
        agree_split(mode, 2.0, pitch, excess, transient);
    }
}
