//! The hypervolume indicator.

use super::*;

/// The **hypervolume** of the points (row-major `n × M`) w.r.t. `reference` (length `M`):
/// the measure of the union of the boxes `[a, reference]` (see the module docs). Points not
/// strictly below the reference in every objective add nothing; dominated points and
/// duplicates are allowed.
///
/// # Errors
/// As [`non_dominated_fronts`], and [`Error::InvalidParameter`] for a reference of the wrong
/// length or with a non-finite coordinate.
pub fn hypervolume(points: &[f64], num_objectives: usize, reference: &[f64]) -> Result<f64, Error> {
    rows(points, num_objectives)?;
    no_nan(points, num_objectives, |_| true)?;
    if reference.len() != num_objectives {
        return Err(Error::InvalidParameter {
            name: "reference",
            value: reference.len() as f64,
            expected: "one coordinate per objective (the value is the given length)",
        });
    }
    if let Some(&v) = reference.iter().find(|v| !v.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "reference",
            value: v,
            expected: "finite coordinates",
        });
    }
    Ok(hypervolume_unchecked(points, num_objectives, reference))
}

/// [`hypervolume`] without the checks: keeps the points strictly below `r`, then slices.
pub(super) fn hypervolume_unchecked(points: &[f64], m: usize, r: &[f64]) -> f64 {
    let mut kept = Vec::with_capacity(points.len());
    for p in points.chunks_exact(m) {
        if p.iter().zip(r).all(|(a, b)| a < b) {
            kept.extend_from_slice(p);
        }
    }
    slice_volume(&kept, m, r)
}

/// Exact hypervolume of points all strictly below `r`.
pub(super) fn slice_volume(points: &[f64], m: usize, r: &[f64]) -> f64 {
    let n = points.len() / m;
    if n == 0 {
        return 0.0;
    }
    let mut idx: Vec<usize> = (0..n).collect();
    if m == 1 {
        let best = points.iter().copied().fold(f64::INFINITY, f64::min);
        return r[0] - best;
    }
    if m == 2 {
        idx.sort_unstable_by(|&a, &b| {
            lexicographic(&points[a * 2..a * 2 + 2], &points[b * 2..b * 2 + 2])
        });
        let mut sorted = Vec::with_capacity(2 * n);
        for &i in &idx {
            sorted.extend_from_slice(&points[i * 2..i * 2 + 2]);
        }
        return hypervolume_2d_sorted(&sorted, r);
    }
    // Slice along the last objective: between consecutive values z_k < z_{k+1} the section
    // is the (M−1)-dimensional hypervolume of the points with f_M ≤ z_k.
    let last = m - 1;
    idx.sort_unstable_by(|&a, &b| points[a * m + last].total_cmp(&points[b * m + last]));
    let mut projected = Vec::with_capacity(n * last);
    let mut volume = 0.0;
    for k in 0..n {
        let i = idx[k];
        projected.extend_from_slice(&points[i * m..i * m + last]);
        let z = points[i * m + last];
        let next = if k + 1 < n {
            points[idx[k + 1] * m + last]
        } else {
            r[last]
        };
        if next > z {
            volume += (next - z) * slice_volume(&projected, last, &r[..last]);
        }
    }
    volume
}

/// Two-objective hypervolume of points sorted lexicographically (by `f₁`, then `f₂`); points
/// not strictly below `r` are skipped.
pub(super) fn hypervolume_2d_sorted(points: &[f64], r: &[f64]) -> f64 {
    let mut previous = r[1];
    let mut volume = 0.0;
    for p in points.chunks_exact(2) {
        if p[0] < r[0] && p[1] < previous {
            volume += (r[0] - p[0]) * (previous - p[1]);
            previous = p[1];
        }
    }
    volume
}
