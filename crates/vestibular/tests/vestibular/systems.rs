//! Transfer function / state space / filter: validation, realisation and property tests.

use faer::{Mat, mat};
use mca_vestibular::{
    CanalModel, DiscreteStateSpace, OtolithModel, StateSpace, TransferFunction, VestibularError,
    c64,
};
use proptest::prelude::*;

#[test]
fn transfer_function_validation() {
    assert!(matches!(
        TransferFunction::new(vec![1.0], vec![0.0, 1.0, 2.0]),
        Err(VestibularError::ZeroLeadingDenominator { .. })
    ));
    assert!(matches!(
        TransferFunction::new(vec![1.0], vec![0.0, 0.0]),
        Err(VestibularError::ZeroDenominator)
    ));
    assert!(matches!(
        TransferFunction::new(vec![1.0, 0.0, 0.0], vec![1.0, 1.0]),
        Err(VestibularError::ImproperTransferFunction {
            numerator_degree: 2,
            denominator_degree: 1
        })
    ));
    assert!(matches!(
        TransferFunction::new(vec![1.0, f64::INFINITY], vec![1.0, 1.0]),
        Err(VestibularError::NonFinite {
            what: "numerator",
            index: 1,
            ..
        })
    ));
    assert!(matches!(
        TransferFunction::new(vec![], vec![1.0]),
        Err(VestibularError::EmptyPolynomial { what: "numerator" })
    ));
    // Leading numerator zeros are dropped: 0 s² + 0 s + 1 over s + 1 is proper.
    let tf = TransferFunction::new(vec![0.0, 0.0, 1.0], vec![1.0, 1.0]).unwrap();
    assert_eq!(tf.numerator(), &[1.0]);
    // A static gain has no states and only D.
    let g = TransferFunction::new(vec![3.0], vec![2.0])
        .unwrap()
        .state_space();
    assert_eq!((g.n_states(), g.d()[(0, 0)]), (0, 1.5));
}

#[test]
fn state_space_constructor_checks_dimensions() {
    let a = Mat::<f64>::zeros(2, 2);
    let b = Mat::<f64>::zeros(2, 1);
    let c = Mat::<f64>::zeros(1, 2);
    let d = Mat::<f64>::zeros(1, 1);
    assert!(StateSpace::new(a.clone(), b.clone(), c.clone(), d.clone()).is_ok());
    assert!(matches!(
        StateSpace::new(a.clone(), Mat::zeros(3, 1), c.clone(), d.clone()),
        Err(VestibularError::DimensionMismatch {
            expected: 2,
            got: 3,
            ..
        })
    ));
    assert!(matches!(
        StateSpace::new(Mat::zeros(2, 3), b.clone(), c.clone(), d.clone()),
        Err(VestibularError::NotSquare { .. })
    ));
    assert!(matches!(
        StateSpace::new(a.clone(), b.clone(), c.clone(), Mat::zeros(1, 2)),
        Err(VestibularError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        StateSpace::new(a.clone(), b.clone(), mat![[0.0, f64::NAN]], d.clone()),
        Err(VestibularError::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        DiscreteStateSpace::new(a, b, c, d, -0.01),
        Err(VestibularError::InvalidSampleTime { .. })
    ));
}

#[test]
fn mimo_discretisation_and_simulation() {
    // Double integrator with two outputs (position, velocity), exact ZOH.
    let ss = StateSpace::new(
        mat![[0.0, 1.0], [0.0, 0.0]],
        mat![[0.0], [1.0]],
        mat![[1.0, 0.0], [0.0, 1.0]],
        mat![[0.0], [0.0]],
    )
    .unwrap();
    let dt = 0.1;
    let dss = ss.discretize(dt).unwrap();
    let u = Mat::from_fn(50, 1, |_, _| 1.0);
    let y = dss.simulate(u.as_ref()).unwrap();
    for k in 0..50 {
        let t = k as f64 * dt;
        assert!((y[(k, 0)] - t * t / 2.0).abs() < 1e-12);
        assert!((y[(k, 1)] - t).abs() < 1e-12);
    }
    assert!(matches!(
        dss.filter(),
        Err(VestibularError::NotSiso { outputs: 2, .. })
    ));
    assert!(matches!(
        dss.simulate(Mat::zeros(3, 2).as_ref()),
        Err(VestibularError::DimensionMismatch { .. })
    ));
}

#[test]
fn filter_rejects_bad_samples_and_keeps_state() {
    let mut f = OtolithModel::paper().filter(0.01).unwrap();
    for _ in 0..10 {
        f.step(1.0).unwrap();
    }
    let before = f.state().to_vec();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(
            f.step(bad),
            Err(VestibularError::NonFinite {
                what: "filter input",
                ..
            })
        ));
        assert_eq!(f.state(), &before[..]);
    }
    let mut g = f.clone();
    assert!(matches!(
        g.filter(&[1.0, 2.0, f64::NAN, 3.0]),
        Err(VestibularError::NonFinite { index: 2, .. })
    ));
    let mut out = [0.0; 2];
    assert!(matches!(
        f.filter_into(&[1.0], &mut out),
        Err(VestibularError::DimensionMismatch { .. })
    ));
    // Overflow is detected rather than propagated, and the state is kept.
    let mut big = DiscreteStateSpace::new(mat![[2.0]], mat![[1.0]], mat![[1.0]], mat![[1.0]], 0.01)
        .unwrap()
        .filter()
        .unwrap();
    big.set_state(&[1e308]).unwrap();
    assert!(matches!(
        big.step(1e308),
        Err(VestibularError::NonFiniteOutput { index: 0 })
    ));
    assert_eq!(big.state(), &[1e308]);
    // Streaming equals whole-signal filtering equals MIMO simulation; reset restores zero state.
    let signal: Vec<f64> = (0..300).map(|k| (k as f64 * 0.05).sin()).collect();
    f.reset();
    assert!(f.state().iter().all(|&x| x == 0.0));
    let whole = f.filter(&signal).unwrap();
    f.reset();
    let streamed: Vec<f64> = signal.iter().map(|&u| f.step(u).unwrap()).collect();
    assert_eq!(whole, streamed);
    let dss = OtolithModel::paper().discretize(0.01).unwrap();
    let y = dss
        .simulate(Mat::from_fn(300, 1, |k, _| signal[k]).as_ref())
        .unwrap();
    for k in 0..300 {
        assert!((y[(k, 0)] - whole[k]).abs() < 1e-14);
    }
    assert!(f.set_state(&[1.0]).is_err());
    assert!(f.set_state(&[1.0, f64::NAN]).is_err());
}

fn otolith_strategy() -> impl Strategy<Value = OtolithModel> {
    (0.05f64..5.0, 0.0f64..40.0, 0.5f64..20.0, 0.005f64..1.0)
        .prop_map(|(k, ta, tl, ts)| OtolithModel::new(k, ta, tl, ts).unwrap())
}

fn canal_strategy() -> impl Strategy<Value = CanalModel> {
    (1.0f64..100.0, 0.5f64..20.0, 0.0f64..0.3, 0.0f64..0.2).prop_map(|(ta, tl, ts, tlead)| {
        let tlead = if ts == 0.0 { 0.0 } else { tlead };
        CanalModel::new(ta, tl, ts, tlead).unwrap()
    })
}

fn spectral_radius(a: faer::MatRef<'_, f64>) -> f64 {
    a.eigenvalues()
        .unwrap()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn tf_and_realisation_agree_at_random_points(
        m in otolith_strategy(), c in canal_strategy(),
        re in -5.0f64..5.0, im in 0.01f64..50.0,
    ) {
        let s = c64::new(re, im);
        for tf in [m.transfer_function(), c.transfer_function()] {
            let h = tf.eval(s).unwrap();
            let g = tf.state_space().eval(s).unwrap()[(0, 0)];
            prop_assert!((h - g).norm() <= 1e-9 * h.norm().max(1e-3), "{h} vs {g}");
        }
    }

    #[test]
    fn discretisation_of_stable_system_is_stable(
        m in otolith_strategy(), c in canal_strategy(), dt in 0.001f64..0.1,
    ) {
        for ss in [m.state_space(), c.state_space()] {
            let dss = ss.discretize(dt).unwrap();
            // Poles map as z = e^{p dt}: all inside the unit circle, the slowest at e^{-dt/τmax}.
            let rho = spectral_radius(dss.a());
            prop_assert!(rho < 1.0);
            let rho_c = ss.a().eigenvalues().unwrap().iter().map(|l| l.re).fold(f64::MIN, f64::max);
            prop_assert!((rho - (rho_c * dt).exp()).abs() < 1e-9 * rho.max(1e-300) + 1e-12);
        }
    }

    #[test]
    fn dc_gain_is_preserved_by_discretisation(m in otolith_strategy(), dt in 0.001f64..0.1) {
        let dss = m.discretize(dt).unwrap();
        let g = dss.frequency_response(0.0).unwrap()[(0, 0)];
        prop_assert!((g.re - m.k()).abs() < 1e-9 * m.k().max(1.0));
        prop_assert!(g.im.abs() < 1e-12);
    }

    #[test]
    fn expm_of_sum_of_commuting_matrices(x in -3.0f64..3.0, y in -3.0f64..3.0, t in -2.0f64..2.0) {
        // A = x I + t N and B = y I commute: e^{A+B} = e^A e^B.
        let a = mat![[x, t], [0.0, x]];
        let b = mat![[y, 0.0], [0.0, y]];
        let lhs = mca_vestibular::expm((&a + &b).as_ref()).unwrap();
        let rhs = &mca_vestibular::expm(a.as_ref()).unwrap() * &mca_vestibular::expm(b.as_ref()).unwrap();
        for i in 0..2 { for j in 0..2 {
            prop_assert!((lhs[(i, j)] - rhs[(i, j)]).abs() <= 1e-12 * lhs[(i, j)].abs().max(1.0));
        }}
    }
}
