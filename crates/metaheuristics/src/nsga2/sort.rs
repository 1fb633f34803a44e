//! Non-dominated sorting and crowding distance (Deb et al. 2002), plain and constrained.

use super::*;

/// Lexicographic order with `total_cmp`.
pub(super) fn lexicographic(a: &[f64], b: &[f64]) -> Ordering {
    for (p, q) in a.iter().zip(b) {
        match p.total_cmp(q) {
            Ordering::Equal => {}
            other => return other,
        }
    }
    Ordering::Equal
}

/// Outcome of comparing two candidates under constrained domination.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Dom {
    First,
    Second,
    Neither,
}

/// Constrained domination (Deb's rule) of `(fa, va)` and `(fb, vb)`; `v = 0`: accepted.
pub(super) fn compare(fa: &[f64], va: f64, fb: &[f64], vb: f64) -> Dom {
    match (va == 0.0, vb == 0.0) {
        (true, false) => Dom::First,
        (false, true) => Dom::Second,
        (false, false) => {
            if va < vb {
                Dom::First
            } else if vb < va {
                Dom::Second
            } else {
                Dom::Neither
            }
        }
        (true, true) => {
            let (mut a_better, mut b_better) = (false, false);
            for (p, q) in fa.iter().zip(fb) {
                if p < q {
                    a_better = true;
                } else if q < p {
                    b_better = true;
                }
                if a_better && b_better {
                    return Dom::Neither;
                }
            }
            match (a_better, b_better) {
                (true, false) => Dom::First,
                (false, true) => Dom::Second,
                _ => Dom::Neither,
            }
        }
    }
}

/// Deb's fast non-dominated sort, reusing its buffers between calls.
#[derive(Debug, Default, Clone)]
pub(super) struct Sorter {
    /// `S_p`: the members `p` dominates.
    pub(super) dominated: Vec<Vec<usize>>,
    /// `n_p`: how many members dominate `p` (counted down while peeling).
    pub(super) count: Vec<usize>,
    /// All members, front by front (each front in increasing index).
    pub(super) order: Vec<usize>,
    /// `order[starts[k]..starts[k + 1]]` is front `k`.
    pub(super) starts: Vec<usize>,
}

impl Sorter {
    /// Sorts the `n = v.len()` members with objectives `f` (`n × m`) and violations `v`.
    pub(super) fn sort(&mut self, f: &[f64], v: &[f64], m: usize) {
        let n = v.len();
        if self.dominated.len() < n {
            self.dominated.resize_with(n, Vec::new);
        }
        for s in &mut self.dominated[..n] {
            s.clear();
        }
        self.count.clear();
        self.count.resize(n, 0);
        for p in 0..n {
            let fp = &f[p * m..(p + 1) * m];
            for q in p + 1..n {
                match compare(fp, v[p], &f[q * m..(q + 1) * m], v[q]) {
                    Dom::First => {
                        self.dominated[p].push(q);
                        self.count[q] += 1;
                    }
                    Dom::Second => {
                        self.dominated[q].push(p);
                        self.count[p] += 1;
                    }
                    Dom::Neither => {}
                }
            }
        }
        self.order.clear();
        self.starts.clear();
        self.order.extend((0..n).filter(|&p| self.count[p] == 0));
        let mut start = 0;
        while start < self.order.len() {
            let end = self.order.len();
            self.starts.push(start);
            for k in start..end {
                let p = self.order[k];
                for &q in &self.dominated[p] {
                    self.count[q] -= 1;
                    if self.count[q] == 0 {
                        self.order.push(q);
                    }
                }
            }
            self.order[end..].sort_unstable();
            start = end;
        }
        self.starts.push(self.order.len());
    }

    pub(super) fn front_count(&self) -> usize {
        self.starts.len() - 1
    }

    pub(super) fn front(&self, k: usize) -> &[usize] {
        &self.order[self.starts[k]..self.starts[k + 1]]
    }
}

/// Crowding distances of `front` (global row indices) into `crowd[i]`; `scratch` is an index
/// buffer. Rejected members (`v > 0`) get 0.
pub(super) fn assign_crowding(
    f: &[f64],
    v: &[f64],
    m: usize,
    front: &[usize],
    crowd: &mut [f64],
    scratch: &mut Vec<usize>,
) {
    if front.iter().any(|&i| v[i] != 0.0) {
        // Constrained domination never mixes accepted and rejected members in one front.
        for &i in front {
            crowd[i] = 0.0;
        }
        return;
    }
    if front.len() <= 2 {
        for &i in front {
            crowd[i] = f64::INFINITY;
        }
        return;
    }
    for &i in front {
        crowd[i] = 0.0;
    }
    let last = front.len() - 1;
    for k in 0..m {
        scratch.clear();
        scratch.extend_from_slice(front);
        scratch.sort_unstable_by(|&a, &b| f[a * m + k].total_cmp(&f[b * m + k]).then(a.cmp(&b)));
        let (lo, hi) = (f[scratch[0] * m + k], f[scratch[last] * m + k]);
        crowd[scratch[0]] = f64::INFINITY;
        crowd[scratch[last]] = f64::INFINITY;
        let range = hi - lo;
        if range > 0.0 {
            for j in 1..last {
                let i = scratch[j];
                crowd[i] += (f[scratch[j + 1] * m + k] - f[scratch[j - 1] * m + k]) / range;
            }
        }
    }
}

/// Checks that `objectives` is `n × m` with `m ≥ 1`; returns `n`.
pub(super) fn rows(objectives: &[f64], num_objectives: usize) -> Result<usize, Error> {
    if num_objectives == 0 {
        return Err(Error::InvalidParameter {
            name: "num_objectives",
            value: 0.0,
            expected: "at least 1 objective",
        });
    }
    if objectives.len() % num_objectives != 0 {
        return Err(Error::InvalidParameter {
            name: "objectives",
            value: objectives.len() as f64,
            expected: "a row-major n × num_objectives array (the value is its length)",
        });
    }
    Ok(objectives.len() / num_objectives)
}

/// Checks that no row `i` with `accepted(i)` holds a NaN.
pub(super) fn no_nan(
    objectives: &[f64],
    num_objectives: usize,
    accepted: impl Fn(usize) -> bool,
) -> Result<(), Error> {
    for (i, row) in objectives.chunks_exact(num_objectives).enumerate() {
        if accepted(i) && row.iter().any(|v| v.is_nan()) {
            return Err(Error::InvalidParameter {
                name: "objectives",
                value: f64::NAN,
                expected: "no NaN objective value (of an accepted candidate)",
            });
        }
    }
    Ok(())
}

/// Whether `a` Pareto-dominates `b` (minimisation): `aₘ ≤ bₘ` for all `m` and `<` for one.
/// Vectors of different length never dominate each other.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && compare(a, 0.0, b, 0.0) == Dom::First
}

/// Deb's fast non-dominated sort of `n` objective vectors (`objectives`, row-major
/// `n × num_objectives`): the fronts, first (non-dominated) first, each in increasing index.
///
/// # Errors
/// [`Error::InvalidParameter`] if `num_objectives` is 0, the length is not a multiple of it,
/// or a value is NaN.
pub fn non_dominated_fronts(
    objectives: &[f64],
    num_objectives: usize,
) -> Result<Vec<Vec<usize>>, Error> {
    let n = rows(objectives, num_objectives)?;
    constrained_non_dominated_fronts(objectives, &vec![0.0; n], num_objectives)
}

/// [`non_dominated_fronts`] under **constrained domination** (Deb's rule, see the module
/// docs): `violations[i] = 0` for an accepted candidate, `> 0` (`+∞`: unknown) for a rejected
/// one (whose objectives are ignored).
///
/// # Errors
/// As [`non_dominated_fronts`] (NaN is allowed in the objectives of rejected rows), and
/// [`Error::InvalidParameter`] if `violations` does not have one entry per row or holds NaN
/// or a negative value.
pub fn constrained_non_dominated_fronts(
    objectives: &[f64],
    violations: &[f64],
    num_objectives: usize,
) -> Result<Vec<Vec<usize>>, Error> {
    let n = rows(objectives, num_objectives)?;
    if violations.len() != n {
        return Err(Error::InvalidParameter {
            name: "violations",
            value: violations.len() as f64,
            expected: "one entry per objective vector (the value is its length)",
        });
    }
    if let Some(&v) = violations.iter().find(|v| v.is_nan() || **v < 0.0) {
        return Err(Error::InvalidParameter {
            name: "violations",
            value: v,
            expected: "0 (accepted) or > 0 (rejected)",
        });
    }
    no_nan(objectives, num_objectives, |i| violations[i] == 0.0)?;
    let mut sorter = Sorter::default();
    sorter.sort(objectives, violations, num_objectives);
    Ok((0..sorter.front_count())
        .map(|k| sorter.front(k).to_vec())
        .collect())
}

/// Crowding distances (Deb et al. 2002, section III.B) of the members `front` (row indices
/// into `objectives`, row-major `n × num_objectives`), in the order of `front`: the extreme
/// members of every objective get `+∞`.
///
/// # Errors
/// As [`non_dominated_fronts`], and [`Error::InvalidParameter`] for an index out of range.
pub fn crowding_distance(
    objectives: &[f64],
    num_objectives: usize,
    front: &[usize],
) -> Result<Vec<f64>, Error> {
    let n = rows(objectives, num_objectives)?;
    no_nan(objectives, num_objectives, |_| true)?;
    if let Some(&i) = front.iter().find(|&&i| i >= n) {
        return Err(Error::InvalidParameter {
            name: "front",
            value: i as f64,
            expected: "row indices below the number of objective vectors",
        });
    }
    let v = vec![0.0; n];
    let mut crowd = vec![0.0; n];
    assign_crowding(
        objectives,
        &v,
        num_objectives,
        front,
        &mut crowd,
        &mut Vec::new(),
    );
    Ok(front.iter().map(|&i| crowd[i]).collect())
}
