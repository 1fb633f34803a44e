//! Unit tests of the native solver.

use super::*;
use faer::mat;

fn assert_send<T: Send>() {}

#[test]
fn is_send() {
    assert_send::<NativeSolver>();
}

#[test]
fn duplicate_rows_and_equality() {
    // Same row three times with different bounds plus an equality.
    let h = mat![[2.0, 0.5], [0.5, 1.0]];
    let a = mat![[1.0, 1.0], [1.0, 1.0], [2.0, 2.0], [1.0, -1.0], [0.0, 0.0]];
    let inf = f64::INFINITY;
    let mut qp = NativeSolver::new(h.as_ref(), a.as_ref(), NativeSettings::default()).unwrap();
    let lo = [-inf, -inf, -inf, 0.0, -1.0];
    let hi = [1.0, 0.5, 1.0, 0.0, 1.0];
    let info = qp.solve(&[-3.0, -3.0], &lo, &hi).unwrap();
    assert_eq!(info.status, QpStatus::Solved);
    let z = qp.solution();
    // z0 = z1 (equality), z0 + z1 ≤ 0.5 binding → z = (0.25, 0.25).
    assert!((z[0] - 0.25).abs() < 1e-12, "{z:?}");
    assert!((z[1] - 0.25).abs() < 1e-12, "{z:?}");
    // Zero row with bounds excluding 0 → infeasible.
    let info = qp
        .solve(&[-3.0, -3.0], &lo, &[1.0, 0.5, 1.0, 0.0, -1e-3])
        .unwrap();
    assert_eq!(info.status, QpStatus::Infeasible);
}

#[test]
fn infeasible_by_dual_ray() {
    let h = mat![[1.0, 0.0], [0.0, 1.0]];
    let a = mat![[1.0, 0.0], [-1.0, 0.0]];
    let inf = f64::INFINITY;
    let mut qp = NativeSolver::new(h.as_ref(), a.as_ref(), NativeSettings::default()).unwrap();
    // z0 ≥ 1 and −z0 ≥ 0 (z0 ≤ 0).
    let info = qp.solve(&[0.0, 0.0], &[1.0, 0.0], &[inf, inf]).unwrap();
    assert_eq!(info.status, QpStatus::Infeasible);
    // Now feasible again, warm from the infeasible state.
    let info = qp.solve(&[0.0, 0.0], &[-1.0, 0.0], &[inf, inf]).unwrap();
    assert_eq!(info.status, QpStatus::Solved);
}

#[test]
fn augmented_equals_direct_setup() {
    // base: n = 3, m = 4; augmented with 2 slacks, μ = 0.5
    let h = mat![[2.0, 0.3, 0.1], [0.3, 1.5, -0.2], [0.1, -0.2, 1.0]];
    let a = mat![
        [1.0, 0.5, -0.3],
        [0.0, 1.0, 1.0],
        [2.0, -1.0, 0.5],
        [0.3, 0.3, 0.3]
    ];
    let base = NativeSolver::new(h.as_ref(), a.as_ref(), NativeSettings::default()).unwrap();
    let rows = [
        (Some(0), None),
        (Some(2), Some((0, 1.0))),
        (Some(1), Some((1, -1.0))),
        (Some(3), Some((0, -1.0))),
        (None, Some((0, 1.0))),
        (None, Some((1, 1.0))),
    ];
    let mu = 0.5;
    let mut aug = NativeSolver::augmented(&base, 2, mu, &rows);
    let hs = faer::Mat::from_fn(5, 5, |i, j| {
        if i < 3 && j < 3 {
            h[(i, j)]
        } else if i == j {
            mu
        } else {
            0.0
        }
    });
    let as_ = faer::Mat::from_fn(6, 5, |r, j| {
        let (src, slack) = rows[r];
        let mut v = 0.0;
        if let (Some(s), true) = (src, j < 3) {
            v = a[(s, j)];
        }
        if let Some((k, c)) = slack {
            if j == 3 + k {
                v = c;
            }
        }
        v
    });
    let mut direct =
        NativeSolver::new(hs.as_ref(), as_.as_ref(), NativeSettings::default()).unwrap();
    let inf = f64::INFINITY;
    let g = [-1.0, 2.0, -0.5, 3.0, 3.0];
    let lo = [-0.2, -inf, -0.1, -inf, 0.0, 0.0];
    let hi = [0.2, 0.1, inf, 0.05, inf, inf];
    let ia = aug.solve(&g, &lo, &hi).unwrap();
    let id = direct.solve(&g, &lo, &hi).unwrap();
    assert_eq!(ia.status, QpStatus::Solved);
    assert_eq!(ia.status, id.status);
    for (x, y) in aug.solution().iter().zip(direct.solution()) {
        assert!((x - y).abs() < 1e-10, "{x} vs {y}");
    }
    assert!((ia.objective - id.objective).abs() < 1e-10);
    assert_eq!(aug.screening_rank(), 0);
}

#[test]
fn iteration_limit() {
    let h = mat![[1.0, 0.0], [0.0, 1.0]];
    let a = mat![[1.0, 0.0], [0.0, 1.0]];
    let s = NativeSettings::default().max_iterations(1);
    let mut qp = NativeSolver::new(h.as_ref(), a.as_ref(), s).unwrap();
    let info = qp.solve(&[-5.0, -5.0], &[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    assert_eq!(info.status, QpStatus::IterationLimit);
}

#[test]
fn bad_settings_and_hessian() {
    let h = mat![[1.0, 0.0], [0.0, -1.0]];
    let a = mat![[1.0, 0.0]];
    assert!(matches!(
        NativeSolver::new(h.as_ref(), a.as_ref(), NativeSettings::default()),
        Err(MpcError::InvalidHessian { .. })
    ));
    let h = mat![[1.0, 0.0], [0.0, 1.0]];
    assert!(matches!(
        NativeSolver::new(
            h.as_ref(),
            a.as_ref(),
            NativeSettings::default().dual_tol(-1.0)
        ),
        Err(MpcError::InvalidSetting { .. })
    ));
    let a3 = mat![[1.0, 0.0, 0.0]];
    assert!(matches!(
        NativeSolver::new(h.as_ref(), a3.as_ref(), NativeSettings::default()),
        Err(MpcError::Dimension { .. })
    ));
}
