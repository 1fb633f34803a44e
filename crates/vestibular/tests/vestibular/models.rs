//! Vestibular models against analytic truth: closed-form step responses derived by partial
//! fractions (independently of the state space), steady-state gains, frequency responses.

use mca_vestibular::{
    CanalModel, DiscreteFilter, OtolithModel, TransferFunction, VestibularError, c64, thresholds,
};

const DT: f64 = 0.01;

/// Otolith step response by partial fractions of K(τa s+1)/(s(τL s+1)(τs s+1)):
/// y(t) = K [1 + (τa−τL)/(τL−τs) e^{−t/τL} − (τa−τs)/(τL−τs) e^{−t/τs}].
fn otolith_step(m: &OtolithModel, t: f64) -> f64 {
    let (k, ta, tl, ts) = (m.k(), m.tau_a(), m.tau_l(), m.tau_s());
    k * (1.0 + (ta - tl) / (tl - ts) * (-t / tl).exp() - (ta - ts) / (tl - ts) * (-t / ts).exp())
}

/// Two-pole canal step response: Y(s) = s/((s+a)(s+b)), a = 1/τa, b = 1/τ1:
/// y(t) = (b e^{−bt} − a e^{−at}) / (b − a).
fn canal2_step(tau_a: f64, tau_1: f64, t: f64) -> f64 {
    let (a, b) = (1.0 / tau_a, 1.0 / tau_1);
    (b * (-b * t).exp() - a * (-a * t).exp()) / (b - a)
}

/// Generic residue formula for the step response of N(s)/D(s), D with distinct real roots p_i:
/// y(t) = N(0)/D(0) + Σ_i N(p_i) / (p_i D'(p_i)) e^{p_i t}.
fn residue_step(num: &[f64], lead: f64, poles: &[f64], t: f64) -> f64 {
    let horner = |c: &[f64], x: f64| c.iter().fold(0.0, |acc, &a| acc * x + a);
    let d = |x: f64| lead * poles.iter().map(|p| x - p).product::<f64>();
    let mut y = horner(num, 0.0) / d(0.0);
    for (i, &p) in poles.iter().enumerate() {
        let dprime = lead
            * poles
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, q)| p - q)
                .product::<f64>();
        y += horner(num, p) / (p * dprime) * (p * t).exp();
    }
    y
}

fn step_samples(mut f: DiscreteFilter, n: usize) -> Vec<f64> {
    (0..n).map(|_| f.step(1.0).unwrap()).collect()
}

#[test]
fn otolith_steady_state_gain_is_k() {
    for m in [
        OtolithModel::paper(),
        OtolithModel::young_meiry(),
        OtolithModel::telban_cardullo(),
    ] {
        assert!((m.transfer_function().dc_gain().unwrap() - m.k()).abs() < 1e-15);
        let y = step_samples(m.filter(DT).unwrap(), 10_001); // 100 s
        assert!((y[10_000] - 0.4).abs() < 1e-4, "{m:?}: {}", y[10_000]);
    }
    assert_eq!(OtolithModel::default(), OtolithModel::paper());
}

#[test]
fn discrete_otolith_step_equals_continuous_closed_form() {
    for m in [
        OtolithModel::paper(),
        OtolithModel::young_meiry(),
        OtolithModel::telban_cardullo(),
    ] {
        let y = step_samples(m.filter(DT).unwrap(), 2001);
        for (k, yk) in y.iter().enumerate() {
            let want = otolith_step(&m, k as f64 * DT);
            assert!((yk - want).abs() < 1e-9, "{m:?} k={k}: {yk} vs {want}");
        }
    }
}

#[test]
fn canal_step_jumps_to_one_and_decays_to_zero() {
    let m = CanalModel::default();
    assert_eq!(m, CanalModel::paper());
    assert!(m.transfer_function().is_biproper());
    assert_eq!(m.state_space().d()[(0, 0)], 1.0);
    let y = step_samples(m.filter(DT).unwrap(), 20_001);
    assert_eq!(y[0], 1.0);
    for (k, yk) in y.iter().enumerate().take(2001) {
        let want = canal2_step(30.0, 5.3, k as f64 * DT);
        assert!((yk - want).abs() < 1e-9, "k={k}: {yk} vs {want}");
    }
    // Decreasing until the undershoot's zero crossing at t* = ln(b/a)/(b − a) ≈ 11.2 s, then it
    // returns towards 0 from below.
    let (a, b): (f64, f64) = (1.0 / 30.0, 1.0 / 5.3);
    let t_star = (b / a).ln() / (b - a);
    let k_star = (t_star / DT) as usize;
    assert!(y[..k_star].windows(2).all(|w| w[1] < w[0]));
    assert!(y[k_star] > 0.0 && y[k_star + 1] < 0.0);
    assert!(y[20_000].abs() < 2e-3, "y(200 s) = {}", y[20_000]);
}

#[test]
fn three_pole_canals_match_residue_formula() {
    for m in [CanalModel::reid_nahon(), CanalModel::telban_cardullo()] {
        let tf = m.transfer_function();
        // The lead term makes the Telban & Cardullo canal biproper (D = τlead/τs = 12).
        assert_eq!(tf.is_biproper(), m.tau_lead() > 0.0);
        let poles: Vec<f64> = [m.tau_a(), m.tau_l(), m.tau_s()]
            .iter()
            .map(|t| -1.0 / t)
            .collect();
        let lead = m.tau_a() * m.tau_l() * m.tau_s();
        let mut num = vec![m.tau_a() * m.tau_l(), 0.0, 0.0];
        if m.tau_lead() > 0.0 {
            num = vec![
                m.tau_a() * m.tau_l() * m.tau_lead(),
                m.tau_a() * m.tau_l(),
                0.0,
                0.0,
            ];
        }
        let y = step_samples(m.filter(DT).unwrap(), 2001);
        assert_eq!(y[0], m.state_space().d()[(0, 0)]); // first sample = feed-through
        for (k, yk) in y.iter().enumerate() {
            let want = residue_step(&num, lead, &poles, k as f64 * DT);
            assert!((yk - want).abs() < 1e-9, "{m:?} k={k}: {yk} vs {want}");
        }
    }
}

#[test]
fn discrete_frequency_response_matches_continuous_below_nyquist() {
    let systems: Vec<TransferFunction> = vec![
        OtolithModel::paper().transfer_function(),
        OtolithModel::young_meiry().transfer_function(),
        CanalModel::paper().transfer_function(),
        CanalModel::reid_nahon().transfer_function(),
    ];
    let nyquist = std::f64::consts::PI / DT;
    for tf in &systems {
        let ss = tf.state_space();
        let dss = ss.discretize(DT).unwrap();
        for &w in &[1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 0.01 * nyquist] {
            let h = tf.frequency_response(w).unwrap();
            let hc = ss.frequency_response(w).unwrap()[(0, 0)];
            assert!((h - hc).norm() < 1e-12 * h.norm().max(1.0));
            let hd = dss.frequency_response(w).unwrap()[(0, 0)];
            // Well below Nyquist the ZOH model is within O(ω dt) of the continuous one, in
            // absolute terms relative to the peak gain of the strictly proper part H − D (the
            // feed-through passes undelayed; the rest sees about half a sample of delay and
            // aliasing of its high-frequency content). Not relative to |H|: for the high-pass
            // canal, |H| ~ ω² at low frequency but the ZOH error is ~ ω dt.
            let d = ss.d()[(0, 0)];
            let peak = (-30..=40)
                .map(|i| 10f64.powf(i as f64 / 10.0))
                .map(|v| (tf.frequency_response(v).unwrap() - d).norm())
                .fold(0.0, f64::max);
            assert!(
                (hd - h).norm() <= w * DT * peak,
                "{tf:?} ω={w}: {hd} vs {h}"
            );
            // Exact, independent check from the continuous TF alone (sampling theorem for a
            // ZOH-driven, sampled strictly proper system):
            // H_d(e^{jωT}) = D + Σ_k Z(jω_k)(H(jω_k) − D),  ω_k = ω + 2πk/T,  Z(s) = (1 − e^{−sT})/(sT).
            let mut sum = c64::new(d, 0.0);
            for k in -4000i64..=4000 {
                let wk = w + 2.0 * std::f64::consts::PI * k as f64 / DT;
                let s = c64::new(0.0, wk);
                let zoh = (c64::new(1.0, 0.0) - (-s * DT).exp()) / (s * DT);
                sum += zoh * (tf.eval(s).unwrap() - d);
            }
            // Truncation: the terms decay like ω·h1/ω_k² with h1 = lim s(H(s) − D), so the
            // neglected tail is about 2ω·h1/(ω_s² K) for K = 4000 terms each side.
            let big = 1e7;
            let h1 = ((tf.eval(c64::new(0.0, big)).unwrap() - d) * big).norm();
            let ws = 2.0 * std::f64::consts::PI / DT;
            let tail = 2.0 * w * h1 / (ws * ws * 4000.0);
            assert!(
                (hd - sum).norm() <= 1.5 * tail + 1e-11 * h.norm().max(1.0),
                "{tf:?} ω={w}: {hd} vs aliasing sum {sum}"
            );
        }
    }
}

#[test]
fn transfer_function_eval_matches_factored_form() {
    let m = OtolithModel::paper();
    let tf = m.transfer_function();
    let s = c64::new(-0.3, 1.7);
    let one = c64::new(1.0, 0.0);
    let want = (s * m.tau_a() + one) * m.k() / ((s * m.tau_l() + one) * (s * m.tau_s() + one));
    assert!((tf.eval(s).unwrap() - want).norm() < 1e-14);
    let c = CanalModel::paper();
    let tfc = c.transfer_function();
    let want = s * s * (c.tau_a() * c.tau_l()) / ((s * c.tau_a() + one) * (s * c.tau_l() + one));
    assert!((tfc.eval(s).unwrap() - want).norm() < 1e-14);
    assert!(matches!(
        tf.eval(c64::new(-1.0 / 5.3, 0.0)),
        Err(VestibularError::EvaluationAtPole { .. })
    ));
}

#[test]
fn bad_parameters_are_rejected() {
    assert!(matches!(
        OtolithModel::new(0.4, 13.2, -5.3, 0.016),
        Err(VestibularError::InvalidParameter { name: "tau_l", .. })
    ));
    assert!(matches!(
        OtolithModel::new(f64::NAN, 13.2, 5.3, 0.016),
        Err(VestibularError::InvalidParameter { name: "k", .. })
    ));
    assert!(matches!(
        CanalModel::new(30.0, 5.3, 0.0, 0.06),
        Err(VestibularError::InvalidParameter {
            name: "tau_lead",
            ..
        })
    ));
    assert!(matches!(
        CanalModel::two_pole(0.0, 5.3),
        Err(VestibularError::InvalidParameter { name: "tau_a", .. })
    ));
    assert!(matches!(
        OtolithModel::paper().filter(0.0),
        Err(VestibularError::InvalidSampleTime { .. })
    ));
}

#[test]
fn thresholds_are_in_rad_per_second() {
    let deg = std::f64::consts::PI / 180.0;
    assert!((thresholds::ANGULAR_VELOCITY_PITCH / deg - 3.6).abs() < 1e-12);
    assert!((thresholds::ANGULAR_VELOCITY_ROLL / deg - 3.0).abs() < 1e-12);
    assert!((thresholds::ANGULAR_VELOCITY_YAW / deg - 2.6).abs() < 1e-12);
    assert!((thresholds::TILT_RATE_LIMIT / deg - 3.0).abs() < 1e-12);
    assert_eq!(thresholds::SPECIFIC_FORCE_X, 0.17);
    assert_eq!(thresholds::SPECIFIC_FORCE_Y, 0.17);
    assert_eq!(thresholds::G, 9.81);
}
