//! The optional screening subspace of the feasibility check (tier 2, see
//! [`super::NativeSolver::most_violated`]).

/// The screening subspace of `M` (see [`NativeSolver::most_violated`]): the leading
/// eigenvectors of `MᵀM`, with the smallest rank whose row residuals are below `screen_tol`
/// relative to the row norms for 90 % of the rows (at most `n/2`). Returns
/// `(p, V_p (p×n), P = M V_p (m×p), ρ)`; `p = 0` when the eigendecomposition fails.
pub(super) fn screening_subspace(
    mm: &[f64],
    nrm: &[f64],
    zero_row: &[bool],
    m: usize,
    n: usize,
    screen_tol: f64,
) -> (usize, Vec<f64>, Vec<f64>, Vec<f64>) {
    let fallback = || (0, Vec::new(), Vec::new(), nrm.to_vec());
    if m == 0 {
        return fallback();
    }
    let mat = faer::MatRef::from_row_major_slice(mm, m, n);
    let gram = mat.transpose() * mat;
    let Ok(evd) = gram.self_adjoint_eigen(faer::Side::Lower) else {
        return fallback();
    };
    // Columns in decreasing eigenvalue order.
    let u = evd.U();
    let v = faer::Mat::from_fn(n, n, |i, k| u[(i, n - 1 - k)]);
    let proj = mat * &v;
    // covered[p] = number of rows whose relative residual at rank p is ≤ screen_tol.
    let mut covered = vec![0usize; n + 1];
    let mut suffix = vec![0.0_f64; n + 1];
    let mut rows = 0usize;
    for i in 0..m {
        if zero_row[i] {
            continue;
        }
        rows += 1;
        suffix[n] = 0.0;
        for k in (0..n).rev() {
            suffix[k] = suffix[k + 1] + proj[(i, k)] * proj[(i, k)];
        }
        for p in 0..=n {
            if suffix[p].max(0.0).sqrt() <= screen_tol * nrm[i] {
                covered[p] += 1;
            }
        }
    }
    // Smallest rank covering 90 % of the rows, at most n/2 (rows not covered keep a larger ρ).
    let cap = n / 2;
    let p = (0..=cap)
        .find(|&p| covered[p] * 10 >= rows * 9)
        .unwrap_or(cap);
    if p == 0 {
        return fallback();
    }
    let mut vp = vec![0.0; p * n];
    for k in 0..p {
        for j in 0..n {
            vp[k * n + j] = v[(j, k)];
        }
    }
    let mut pp = vec![0.0; m * p];
    let mut rho = vec![0.0; m];
    for i in 0..m {
        let mut e = 0.0;
        for k in 0..n {
            if k < p {
                pp[i * p + k] = proj[(i, k)];
            } else {
                e += proj[(i, k)] * proj[(i, k)];
            }
        }
        // The residual energy summed directly (no cancellation), plus a margin for the
        // orthogonality error of the eigenvectors.
        rho[i] = e.sqrt() + 1e-10 * nrm[i];
    }
    (p, vp, pp, rho)
}
