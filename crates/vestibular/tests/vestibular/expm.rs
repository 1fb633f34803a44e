//! Matrix exponential against closed forms and an independent Taylor-series computation.

use faer::{Mat, mat};
use mca_vestibular::{VestibularError, expm, zoh};

fn max_rel_err(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let scale = (0..b.nrows())
        .flat_map(|i| (0..b.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| b[(i, j)].abs())
        .fold(0.0, f64::max);
    let mut e: f64 = 0.0;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            e = e.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    e / scale
}

#[test]
fn diagonal_matches_scalar_exponentials() {
    // Norms spanning every Padé degree and the scaling-and-squaring branch.
    for d in [
        [1e-3, -2e-3, 5e-3],
        [0.1, -0.2, 0.05],
        [0.5, -0.3, 0.2],
        [1.5, -1.0, 0.7],
        [10.0, -20.0, 3.0],
        [-50.0, 40.0, 0.0],
    ] {
        let a = Mat::from_fn(3, 3, |i, j| if i == j { d[i] } else { 0.0 });
        let e = expm(a.as_ref()).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                if i == j {
                    let want = d[i].exp();
                    assert!(((e[(i, i)] - want) / want).abs() < 1e-12, "d={d:?}");
                } else {
                    assert!(e[(i, j)].abs() < 1e-12 * e[(i, i)].abs().max(1.0));
                }
            }
        }
    }
}

#[test]
fn nilpotent_matches_finite_series() {
    for s in [0.01, 1.0, 7.0] {
        let n = Mat::from_fn(4, 4, |i, j| {
            if j > i {
                s * (1.0 + i as f64 + 2.0 * j as f64)
            } else {
                0.0
            }
        });
        let n2 = &n * &n;
        let n3 = &n2 * &n;
        let want = Mat::from_fn(4, 4, |i, j| {
            (if i == j { 1.0 } else { 0.0 }) + n[(i, j)] + n2[(i, j)] / 2.0 + n3[(i, j)] / 6.0
        });
        let e = expm(n.as_ref()).unwrap();
        assert!(max_rel_err(&e, &want) < 1e-12, "s={s}");
    }
}

#[test]
fn rotation_matches_cos_sin() {
    for theta in [1e-4, 0.3, 1.0, 3.0, 12.0, 100.0] {
        let a = mat![[0.0, -theta], [theta, 0.0]];
        let e = expm(a.as_ref()).unwrap();
        let (c, s) = (theta.cos(), theta.sin());
        let want = mat![[c, -s], [s, c]];
        assert!(max_rel_err(&e, &want) < 1e-12, "theta={theta}");
    }
}

/// Independent method: scale by 2^-k, sum 40 Taylor terms, square k times.
fn expm_taylor(a: &Mat<f64>, k: u32) -> Mat<f64> {
    let n = a.nrows();
    let s = 0.5f64.powi(k as i32);
    let a_s = Mat::from_fn(n, n, |i, j| a[(i, j)] * s);
    let mut term = Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 });
    let mut sum = term.clone();
    for m in 1..40 {
        term = &term * &a_s;
        term = Mat::from_fn(n, n, |i, j| term[(i, j)] / m as f64);
        sum = &sum + &term;
    }
    for _ in 0..k {
        sum = &sum * &sum;
    }
    sum
}

#[test]
fn random_matrices_match_taylor_series() {
    // Fixed pseudo-random entries (LCG), small and large norms.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for (scale, k) in [(0.01, 0), (0.2, 0), (1.0, 4), (4.0, 8)] {
        let a = Mat::from_fn(6, 6, |_, _| scale * next());
        let e = expm(a.as_ref()).unwrap();
        let t = expm_taylor(&a, k);
        assert!(
            max_rel_err(&e, &t) < 1e-12,
            "scale={scale}: {}",
            max_rel_err(&e, &t)
        );
        // e^A e^-A = I.
        let neg = Mat::from_fn(6, 6, |i, j| -a[(i, j)]);
        let prod = &e * &expm(neg.as_ref()).unwrap();
        let eye = Mat::from_fn(6, 6, |i, j| if i == j { 1.0 } else { 0.0 });
        assert!(max_rel_err(&prod, &eye) < 1e-10);
    }
}

#[test]
fn zoh_of_first_order_lag_is_closed_form() {
    // ẋ = -x/τ + u/τ: A_d = e^{-dt/τ}, B_d = 1 - e^{-dt/τ}.
    let tau = 0.7;
    let dt = 0.05;
    let (ad, bd) = zoh(mat![[-1.0 / tau]].as_ref(), mat![[1.0 / tau]].as_ref(), dt).unwrap();
    let e = (-dt / tau).exp();
    assert!((ad[(0, 0)] - e).abs() < 1e-15);
    assert!((bd[(0, 0)] - (1.0 - e)).abs() < 1e-15);
}

#[test]
fn bad_input_is_a_typed_error() {
    assert!(matches!(
        expm(Mat::<f64>::zeros(2, 3).as_ref()),
        Err(VestibularError::NotSquare {
            rows: 2,
            cols: 3,
            ..
        })
    ));
    let a = mat![[0.0, f64::NAN], [0.0, 0.0]];
    assert!(matches!(
        expm(a.as_ref()),
        Err(VestibularError::NonFinite { index: 1, .. })
    ));
    let big = mat![[1e308, 0.0], [0.0, 0.0]];
    assert!(matches!(
        expm(big.as_ref()),
        Err(VestibularError::MatrixExponential { .. })
    ));
    let a = mat![[0.0]];
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            zoh(a.as_ref(), a.as_ref(), dt),
            Err(VestibularError::InvalidSampleTime { .. })
        ));
    }
    assert!(matches!(
        zoh(a.as_ref(), Mat::<f64>::zeros(2, 1).as_ref(), 0.01),
        Err(VestibularError::DimensionMismatch {
            expected: 1,
            got: 2,
            ..
        })
    ));
    assert_eq!(expm(Mat::<f64>::zeros(0, 0).as_ref()).unwrap().nrows(), 0);
}
