//! Per-axis vestibular models and perception thresholds (six degrees of freedom) against
//! independent computations: closed-form step responses by partial fractions, the continuous
//! frequency response written from the factored form, and the ZOH aliasing sum; plus the
//! longitudinal (x, pitch) models against today's defaults, bit for bit.

use mca_vestibular::{
    CanalModel, DiscreteStateSpace, OtolithModel, RotationAxis, TranslationAxis, VestibularError,
    c64, thresholds,
};
use std::f64::consts::PI;

const DT: f64 = 0.01;

fn steps(m: DiscreteStateSpace, n: usize) -> Vec<f64> {
    let mut f = m.filter().unwrap();
    (0..n).map(|_| f.step(1.0).unwrap()).collect()
}

/// Otolith step response by partial fractions of K(τa s+1)/(s(τL s+1)(τs s+1)).
fn otolith_step(m: &OtolithModel, t: f64) -> f64 {
    let (k, ta, tl, ts) = (m.k(), m.tau_a(), m.tau_l(), m.tau_s());
    k * (1.0 + (ta - tl) / (tl - ts) * (-t / tl).exp() - (ta - ts) / (tl - ts) * (-t / ts).exp())
}

/// Three-pole canal step response, Y(s) = τa τL s / ((τa s+1)(τL s+1)(τs s+1)), by residues at
/// the poles p_i = −1/τ_i: y(t) = Σ_i τa τL p_i / (τa τL τs Π_{j≠i}(p_i − p_j)) e^{p_i t}.
fn canal3_step(m: &CanalModel, t: f64) -> f64 {
    let taus = [m.tau_a(), m.tau_l(), m.tau_s()];
    let poles = taus.map(|tau| -1.0 / tau);
    let lead = taus.iter().product::<f64>();
    let gain = m.tau_a() * m.tau_l();
    (0..3)
        .map(|i| {
            let p = poles[i];
            let dprime: f64 = (0..3).filter(|&j| j != i).map(|j| p - poles[j]).product();
            gain * p / (lead * dprime) * (p * t).exp()
        })
        .sum()
}

/// Two-pole canal step response: (b e^{−bt} − a e^{−at}) / (b − a), a = 1/τa, b = 1/τ1.
fn canal2_step(m: &CanalModel, t: f64) -> f64 {
    let (a, b) = (1.0 / m.tau_a(), 1.0 / m.tau_l());
    (b * (-b * t).exp() - a * (-a * t).exp()) / (b - a)
}

/// Continuous H(s) from the factored forms, independent of the crate's polynomials.
fn otolith_h(m: &OtolithModel, s: c64) -> c64 {
    let one = c64::new(1.0, 0.0);
    (s * m.tau_a() + one) * m.k() / ((s * m.tau_l() + one) * (s * m.tau_s() + one))
}

fn canal_h(m: &CanalModel, s: c64) -> c64 {
    let one = c64::new(1.0, 0.0);
    let lag = |tau: f64| if tau == 0.0 { one } else { s * tau + one };
    s * s * (m.tau_a() * m.tau_l()) * lag(m.tau_lead())
        / (lag(m.tau_a()) * lag(m.tau_l()) * lag(m.tau_s()))
}

/// The ZOH-sampled frequency response from the continuous one alone (sampling theorem):
/// H_d(e^{jωT}) = D + Σ_k (1 − e^{−jω_k T})/(jω_k T) (H(jω_k) − D), ω_k = ω + 2πk/T.
fn aliasing_sum(h: impl Fn(c64) -> c64, d: f64, w: f64) -> c64 {
    let mut sum = c64::new(d, 0.0);
    for k in -4000i64..=4000 {
        let wk = w + 2.0 * PI * k as f64 / DT;
        let s = c64::new(0.0, wk);
        let zoh = (c64::new(1.0, 0.0) - (-s * DT).exp()) / (s * DT);
        sum += zoh * (h(s) - d);
    }
    sum
}

fn otolith_presets() -> Vec<(String, OtolithModel)> {
    let mut v = Vec::new();
    for a in TranslationAxis::ALL {
        v.push((format!("paper {a}"), OtolithModel::paper_axis(a)));
        v.push((
            format!("young-meiry {a}"),
            OtolithModel::young_meiry_axis(a),
        ));
    }
    v
}

#[test]
fn per_axis_otoliths_match_closed_form_step() {
    for (name, m) in otolith_presets() {
        let y = steps(m.discretize(DT).unwrap(), 2001);
        assert_eq!(y[0], 0.0, "{name}: strictly proper");
        for (k, yk) in y.iter().enumerate() {
            let want = otolith_step(&m, k as f64 * DT);
            assert!((yk - want).abs() < 1e-9, "{name} k={k}: {yk} vs {want}");
        }
        assert!((m.transfer_function().dc_gain().unwrap() - m.k()).abs() < 1e-15);
    }
}

#[test]
fn reid_nahon_canals_per_axis_match_residue_step() {
    for a in RotationAxis::ALL {
        let m = CanalModel::reid_nahon_axis(a);
        assert_eq!(m.tau_a(), 30.0);
        assert_eq!(m.tau_s(), 0.1);
        assert_eq!(m.tau_lead(), 0.0);
        assert_eq!(m.tau_l(), CanalModel::reid_nahon_tau_l(a));
        // Strictly proper (three poles, double zero at 0): the first sample is 0.
        assert!(!m.transfer_function().is_biproper());
        let y = steps(m.discretize(DT).unwrap(), 3001);
        assert_eq!(y[0], 0.0);
        for (k, yk) in y.iter().enumerate() {
            let want = canal3_step(&m, k as f64 * DT);
            assert!((yk - want).abs() < 1e-9, "{a} k={k}: {yk} vs {want}");
        }
    }
    assert_eq!(CanalModel::reid_nahon_tau_l(RotationAxis::Roll), 6.1);
    assert_eq!(CanalModel::reid_nahon_tau_l(RotationAxis::Pitch), 5.3);
    assert_eq!(CanalModel::reid_nahon_tau_l(RotationAxis::Yaw), 10.2);
}

#[test]
fn paper_canals_per_axis_match_two_pole_step() {
    for a in RotationAxis::ALL {
        let m = CanalModel::paper_axis(a);
        assert_eq!((m.tau_a(), m.tau_l(), m.tau_s()), (30.0, 5.3, 0.0));
        let y = steps(m.discretize(DT).unwrap(), 2001);
        assert_eq!(y[0], 1.0, "{a}: biproper, D = 1");
        for (k, yk) in y.iter().enumerate() {
            let want = canal2_step(&m, k as f64 * DT);
            assert!((yk - want).abs() < 1e-9, "{a} k={k}: {yk} vs {want}");
        }
    }
}

#[test]
fn per_axis_frequency_responses_match_continuous_and_aliasing_sum() {
    type H = Box<dyn Fn(c64) -> c64>;
    let mut systems: Vec<(String, H, DiscreteStateSpace)> = Vec::new();
    for (name, m) in otolith_presets() {
        systems.push((
            name,
            Box::new(move |s| otolith_h(&m, s)),
            m.discretize(DT).unwrap(),
        ));
    }
    for a in RotationAxis::ALL {
        for (tag, m) in [
            ("paper", CanalModel::paper_axis(a)),
            ("reid-nahon", CanalModel::reid_nahon_axis(a)),
        ] {
            systems.push((
                format!("{tag} {a}"),
                Box::new(move |s| canal_h(&m, s)),
                m.discretize(DT).unwrap(),
            ));
        }
    }
    for (name, h, dss) in &systems {
        let d = dss.d()[(0, 0)];
        // Tail of the aliasing sum: terms decay like ω·h1/ω_k², h1 = lim s (H(s) − D).
        let big = 1e7;
        let h1 = ((h(c64::new(0.0, big)) - d) * big).norm();
        let ws = 2.0 * PI / DT;
        for &w in &[0.01, 0.1, 0.5, 1.0, 3.0, 10.0] {
            let hc = h(c64::new(0.0, w));
            let hd = dss.frequency_response(w).unwrap()[(0, 0)];
            let sum = aliasing_sum(h, d, w);
            let tail = 2.0 * w * h1 / (ws * ws * 4000.0);
            assert!(
                (hd - sum).norm() <= 1.5 * tail + 1e-11 * hc.norm().max(1.0),
                "{name} ω={w}: {hd} vs aliasing sum {sum}"
            );
            // And close to the continuous response well below Nyquist (about half a sample of
            // delay on the strictly proper part).
            assert!(
                (hd - hc).norm() <= w * DT * ((hc - d).norm() + 1e-3),
                "{name} ω={w}: {hd} vs {hc}"
            );
        }
    }
}

#[test]
fn longitudinal_models_are_todays_defaults_bit_for_bit() {
    assert_eq!(
        OtolithModel::paper_axis(TranslationAxis::X),
        OtolithModel::default()
    );
    assert_eq!(
        CanalModel::paper_axis(RotationAxis::Pitch),
        CanalModel::default()
    );
    assert_eq!(
        CanalModel::reid_nahon_axis(RotationAxis::Pitch),
        CanalModel::reid_nahon()
    );
    assert_eq!(
        OtolithModel::young_meiry_axis(TranslationAxis::X),
        OtolithModel::young_meiry()
    );
    let same = |a: DiscreteStateSpace, b: DiscreteStateSpace| {
        assert_eq!(a.a(), b.a());
        assert_eq!(a.b(), b.b());
        assert_eq!(a.c(), b.c());
        assert_eq!(a.d(), b.d());
    };
    same(
        OtolithModel::paper_axis(TranslationAxis::X)
            .discretize(DT)
            .unwrap(),
        OtolithModel::default().discretize(DT).unwrap(),
    );
    same(
        CanalModel::paper_axis(RotationAxis::Pitch)
            .discretize(DT)
            .unwrap(),
        CanalModel::default().discretize(DT).unwrap(),
    );
    // Streaming outputs on an arbitrary signal, bit for bit.
    let u: Vec<f64> = (0..500).map(|k| (0.037 * k as f64).sin() * 2.0).collect();
    let mut a = OtolithModel::paper_axis(TranslationAxis::X)
        .filter(DT)
        .unwrap();
    let mut b = OtolithModel::default().filter(DT).unwrap();
    assert_eq!(a.filter(&u).unwrap(), b.filter(&u).unwrap());
    let mut a = CanalModel::paper_axis(RotationAxis::Pitch)
        .filter(DT)
        .unwrap();
    let mut b = CanalModel::default().filter(DT).unwrap();
    assert_eq!(a.filter(&u).unwrap(), b.filter(&u).unwrap());
}

#[test]
fn longer_yaw_time_constant_adapts_more_slowly() {
    // Constant-rate step: the canal output decays with the long time constant, so after 10 s the
    // yaw canal (τL 10.2 s) still senses more than pitch (5.3 s) and roll (6.1 s).
    let at10 = |a| steps(CanalModel::reid_nahon_axis(a).discretize(DT).unwrap(), 1001)[1000];
    let (r, p, y) = (
        at10(RotationAxis::Roll),
        at10(RotationAxis::Pitch),
        at10(RotationAxis::Yaw),
    );
    assert!(y > r && r > p && p > 0.0, "roll {r}, pitch {p}, yaw {y}");
}

#[test]
fn thresholds_per_axis_values_and_units() {
    use thresholds::{angular_velocity, angular_velocity_deg, specific_force};
    // Specific force, m/s².
    assert_eq!(specific_force(TranslationAxis::X), 0.17);
    assert_eq!(specific_force(TranslationAxis::Y), 0.17);
    assert_eq!(specific_force(TranslationAxis::Z), 0.28);
    assert_eq!(thresholds::SPECIFIC_FORCE_Z, 0.28);
    assert_eq!(
        specific_force(TranslationAxis::X),
        thresholds::SPECIFIC_FORCE_X
    );
    assert_eq!(
        specific_force(TranslationAxis::Y),
        thresholds::SPECIFIC_FORCE_Y
    );
    // Rotation: degrees as given, rad/s as stored.
    for (a, deg) in [
        (RotationAxis::Roll, 3.0),
        (RotationAxis::Pitch, 3.6),
        (RotationAxis::Yaw, 2.6),
    ] {
        assert_eq!(angular_velocity_deg(a), deg);
        // Same expression as before this change: bit for bit.
        assert_eq!(angular_velocity(a), deg * (PI / 180.0), "{a}");
        assert!((angular_velocity(a).to_degrees() - deg).abs() < 1e-12);
        assert!(angular_velocity(a) < 0.1, "{a}: rad/s, not °/s");
    }
    assert_eq!(
        angular_velocity(RotationAxis::Pitch),
        thresholds::ANGULAR_VELOCITY_PITCH
    );
    assert_eq!(
        angular_velocity(RotationAxis::Roll),
        thresholds::ANGULAR_VELOCITY_ROLL
    );
    assert_eq!(
        angular_velocity(RotationAxis::Yaw),
        thresholds::ANGULAR_VELOCITY_YAW
    );
    // The pitch threshold's value is unchanged (3.6 °/s in rad/s, to the last bit).
    assert_eq!(thresholds::ANGULAR_VELOCITY_PITCH, 3.6 * (PI / 180.0));
    assert_eq!(
        thresholds::ANGULAR_VELOCITY_PITCH.to_bits(),
        0x3fb015bf9217271a
    );
}

#[test]
fn axes_parse_index_and_name() {
    for (i, a) in TranslationAxis::ALL.into_iter().enumerate() {
        assert_eq!(a.index(), i);
        assert_eq!(a.name().parse::<TranslationAxis>().unwrap(), a);
        assert_eq!(a.to_string(), a.name());
    }
    for (i, a) in RotationAxis::ALL.into_iter().enumerate() {
        assert_eq!(a.index(), i);
        assert_eq!(a.about(), TranslationAxis::ALL[i]);
        assert_eq!(a.name().parse::<RotationAxis>().unwrap(), a);
        assert_eq!(a.to_string(), a.name());
    }
    assert_eq!(
        " Pitch ".parse::<RotationAxis>().unwrap(),
        RotationAxis::Pitch
    );
    assert_eq!("Z".parse::<TranslationAxis>().unwrap(), TranslationAxis::Z);
    assert!(matches!(
        "surge".parse::<TranslationAxis>(),
        Err(VestibularError::UnknownAxis { ref given, .. }) if given == "surge"
    ));
    assert!(matches!(
        "".parse::<RotationAxis>(),
        Err(VestibularError::UnknownAxis { .. })
    ));
}
