//! Validation of QP data shared by every backend (set-up and per call).

use crate::error::MpcError;
use faer::{Mat, MatRef};

/// Relative tolerance of the symmetry check `|H_ij − H_ji| ≤ tol · max|H|`.
pub(crate) const SYMMETRY_TOL: f64 = 1e-9;

/// Smallest accepted Cholesky pivot `L_ii²`, relative to the largest diagonal entry of `H`.
pub(crate) const PD_PIVOT_TOL: f64 = 1e-14;

/// Checks `H` (square, finite, symmetric to [`SYMMETRY_TOL`]) and returns its symmetrised copy
/// `(H + Hᵀ)/2` together with its lower Cholesky factor `L` (`H = L Lᵀ`).
pub(crate) fn validate_hessian(h: MatRef<'_, f64>) -> Result<(Mat<f64>, Mat<f64>), MpcError> {
    let n = h.nrows();
    if h.ncols() != n {
        return Err(MpcError::InvalidHessian {
            reason: format!("not square: {} x {}", h.nrows(), h.ncols()),
        });
    }
    if n == 0 {
        return Err(MpcError::Dimension {
            what: "H (number of variables)".into(),
            expected: "at least 1".into(),
            got: "0".into(),
        });
    }
    let mut max_abs = 0.0_f64;
    for j in 0..n {
        for i in 0..n {
            let v = h[(i, j)];
            if !v.is_finite() {
                return Err(MpcError::NonFinite {
                    what: "H".into(),
                    index: i * n + j,
                    value: v,
                });
            }
            max_abs = max_abs.max(v.abs());
        }
    }
    for j in 0..n {
        for i in (j + 1)..n {
            if (h[(i, j)] - h[(j, i)]).abs() > SYMMETRY_TOL * max_abs {
                return Err(MpcError::InvalidHessian {
                    reason: format!(
                        "not symmetric at ({i}, {j}): {} vs {}",
                        h[(i, j)],
                        h[(j, i)]
                    ),
                });
            }
        }
    }
    let hs = Mat::from_fn(n, n, |i, j| 0.5 * (h[(i, j)] + h[(j, i)]));
    let max_diag = (0..n).map(|i| hs[(i, i)]).fold(0.0_f64, f64::max);
    let llt = hs
        .llt(faer::Side::Lower)
        .map_err(|e| MpcError::InvalidHessian {
            reason: format!("not positive definite (Cholesky failed: {e:?})"),
        })?;
    let l = llt.L().to_owned();
    for i in 0..n {
        let p = l[(i, i)] * l[(i, i)];
        if p.is_nan() || p <= PD_PIVOT_TOL * max_diag {
            return Err(MpcError::InvalidHessian {
                reason: format!(
                    "not positive definite: Cholesky pivot {i} is {p:e} (max diagonal {max_diag:e})"
                ),
            });
        }
    }
    Ok((hs, l))
}

/// Checks that `A` has `n` columns and only finite entries.
pub(crate) fn validate_constraints(a: MatRef<'_, f64>, n: usize) -> Result<(), MpcError> {
    if a.ncols() != n {
        return Err(MpcError::Dimension {
            what: "A columns".into(),
            expected: n.to_string(),
            got: a.ncols().to_string(),
        });
    }
    for i in 0..a.nrows() {
        for j in 0..n {
            let v = a[(i, j)];
            if !v.is_finite() {
                return Err(MpcError::NonFinite {
                    what: "A".into(),
                    index: i * n + j,
                    value: v,
                });
            }
        }
    }
    Ok(())
}

/// Per-call checks: lengths, finite `g`, no NaN in the bounds, `lo ≤ hi`, `lo < +∞`, `hi > −∞`.
#[inline]
pub(crate) fn validate_data(
    g: &[f64],
    lo: &[f64],
    hi: &[f64],
    n: usize,
    m: usize,
) -> Result<(), MpcError> {
    if g.len() != n {
        return Err(MpcError::Dimension {
            what: "g".into(),
            expected: n.to_string(),
            got: g.len().to_string(),
        });
    }
    if lo.len() != m {
        return Err(MpcError::Dimension {
            what: "lo".into(),
            expected: m.to_string(),
            got: lo.len().to_string(),
        });
    }
    if hi.len() != m {
        return Err(MpcError::Dimension {
            what: "hi".into(),
            expected: m.to_string(),
            got: hi.len().to_string(),
        });
    }
    if let Some(i) = g.iter().position(|v| !v.is_finite()) {
        return Err(MpcError::NonFinite {
            what: "g".into(),
            index: i,
            value: g[i],
        });
    }
    // Fast path: one pass, branch-free accumulation; details only on failure.
    let ok = lo
        .iter()
        .zip(hi)
        .all(|(&l, &h)| l <= h && l < f64::INFINITY && h > f64::NEG_INFINITY);
    if !ok {
        for (i, (&l, &h)) in lo.iter().zip(hi).enumerate() {
            if l.is_nan() || l == f64::INFINITY {
                return Err(MpcError::NonFinite {
                    what: "lo".into(),
                    index: i,
                    value: l,
                });
            }
            if h.is_nan() || h == f64::NEG_INFINITY {
                return Err(MpcError::NonFinite {
                    what: "hi".into(),
                    index: i,
                    value: h,
                });
            }
            if l > h {
                return Err(MpcError::InvertedBounds {
                    what: "lo/hi".into(),
                    row: i,
                    lo: l,
                    hi: h,
                });
            }
        }
    }
    Ok(())
}
