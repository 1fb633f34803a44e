//! The dual active-set iteration: the warm working set, the loop, its bookkeeping.

use super::ldl::dot;
use super::rows::{CHUNK, RowBounds};
use super::{Exit, NativeSolver};
use crate::qp::Side;

/// Sign of a side: `+1` upper, `−1` lower, `0` equality.
#[inline]
fn sigma(side: Side) -> f64 {
    match side {
        Side::Upper => 1.0,
        Side::Lower => -1.0,
        Side::Equality => 0.0,
    }
}

impl NativeSolver {
    /// Removes working-set position `p` (factor and bookkeeping).
    pub(super) fn ws_remove(&mut self, p: usize) {
        self.ldl.remove(p);
        let row = self.ws_row.remove(p);
        self.in_ws[row] = false;
        self.ws_side.remove(p);
        self.lam.remove(p);
        self.lam_star.remove(p);
        self.ws_e.remove(p);
        self.ws_b.remove(p);
    }

    /// `w = w₀ − M_Wᵀ λ` for the current `λ`.
    pub(super) fn primal_from_lambda(&mut self) {
        self.w.copy_from_slice(&self.w0);
        for (k, &row) in self.ws_row.iter().enumerate() {
            let l = self.lam[k];
            if l != 0.0 {
                let r = &self.mm[row * self.n..(row + 1) * self.n];
                for (wi, ri) in self.w.iter_mut().zip(r) {
                    *wi -= l * ri;
                }
            }
        }
    }

    /// Prepares the warm working set for new bounds: fixes sides, drops rows whose bound is gone,
    /// recomputes `e_i = m_iᵀ w₀` and `b_i`, sets `λ = 0`.
    pub(super) fn prepare_warm<B: RowBounds>(&mut self, b: &mut B) {
        let mut p = 0;
        while p < self.ws_row.len() {
            let row = self.ws_row[p];
            b.ensure(row / CHUNK);
            let (l, h) = (b.lo()[row], b.hi()[row]);
            let side = if l == h {
                Some(Side::Equality)
            } else {
                let s = match self.ws_side[p] {
                    Side::Equality => {
                        if self.lam[p] >= 0.0 {
                            Side::Upper
                        } else {
                            Side::Lower
                        }
                    }
                    s => s,
                };
                match s {
                    Side::Upper if h.is_finite() => Some(Side::Upper),
                    Side::Lower if l.is_finite() => Some(Side::Lower),
                    _ => None,
                }
            };
            match side {
                Some(s) => {
                    self.ws_side[p] = s;
                    self.ws_b[p] = if s == Side::Lower { l } else { h };
                    self.ws_e[p] = dot(&self.mm[row * self.n..(row + 1) * self.n], &self.w0);
                    p += 1;
                }
                None => self.ws_remove(p),
            }
        }
        for v in self.lam.iter_mut() {
            *v = 0.0;
        }
    }

    /// The dual active-set loop. Returns how it ended and the iteration count.
    pub(super) fn iterate<B: RowBounds>(&mut self, b: &mut B) -> (Exit, usize) {
        let max_it = self.settings.max_iterations;
        let mut it = 0usize;
        loop {
            if self.drop_blocking() {
                it += 1;
                if it >= max_it {
                    self.primal_from_lambda();
                    return (Exit::Limit, it);
                }
                continue;
            }
            let k = self.ws_row.len();
            self.lam[..k].copy_from_slice(&self.lam_star[..k]);
            self.primal_from_lambda();
            let Some((j, side, dir)) = self.most_violated(b) else {
                return (Exit::Optimal, it);
            };
            // (j went through the exact per-row test: its chunk is exact.)
            b.ensure(j / CHUNK);
            let bound = if side == Side::Lower {
                b.lo()[j]
            } else {
                b.hi()[j]
            };
            if let Some(exit) = self.add_row(j, side, dir, bound, &mut it) {
                return (exit, it);
            }
            it += 1;
            if it >= max_it {
                self.primal_from_lambda();
                return (Exit::Limit, it);
            }
        }
    }

    /// Computes `λ*` for the current working set and, if some `λ*_p` has the wrong sign,
    /// moves `λ` towards `λ*` until the first such row blocks and drops that row (returns
    /// `true`); else `λ*` is the working set's dual optimum (returns `false`).
    fn drop_blocking(&mut self) -> bool {
        let dual_tol = self.settings.dual_tol;
        let k = self.ws_row.len();
        for p in 0..k {
            self.lam_star[p] = self.ws_e[p] - self.ws_b[p];
        }
        self.ldl.solve(&mut self.lam_star[..k]);
        let mut alpha = f64::INFINITY;
        let mut block = usize::MAX;
        for p in 0..k {
            let s = sigma(self.ws_side[p]);
            if s * self.lam_star[p] < -dual_tol {
                let lp = self.lam[p];
                let ratio = lp / (lp - self.lam_star[p]);
                if ratio < alpha {
                    alpha = ratio;
                    block = p;
                }
            }
        }
        if block == usize::MAX {
            return false;
        }
        let alpha = alpha.clamp(0.0, 1.0);
        for p in 0..k {
            self.lam[p] += alpha * (self.lam_star[p] - self.lam[p]);
        }
        self.lam[block] = 0.0;
        self.ws_remove(block);
        true
    }

    /// Adds the violated row `j` (side `side`, direction `dir`, active bound `bound`) to the
    /// working set; while it is linearly dependent on the working set, follows the dual ray
    /// until a row blocks and drops that row (one iteration each, counted in `it`). Returns
    /// `None` once `j` is in, else how the solve ends (no blocking row: infeasible; the
    /// iteration cap).
    fn add_row(
        &mut self,
        j: usize,
        side: Side,
        dir: f64,
        bound: f64,
        it: &mut usize,
    ) -> Option<Exit> {
        let max_it = self.settings.max_iterations;
        let mut lam_j = 0.0;
        loop {
            let k = self.ws_row.len();
            let n = self.n;
            let mut kv = std::mem::take(&mut self.scratch);
            {
                let rj = &self.mm[j * n..(j + 1) * n];
                for p in 0..k {
                    let rp = &self.mm[self.ws_row[p] * n..(self.ws_row[p] + 1) * n];
                    kv[p] = dot(rp, rj);
                }
            }
            let s = self.ldl.new_row(&mut kv[..k]);
            let d = self.nrm2[j] - s;
            let singular = k >= self.ldl.capacity()
                || d.is_nan()
                || d <= self.settings.singular_tol * self.nrm2[j];
            if !singular {
                self.ldl.push(&kv[..k], d);
                self.scratch = kv;
                self.ws_row.push(j);
                self.in_ws[j] = true;
                self.ws_side.push(side);
                self.lam.push(lam_j);
                self.lam_star.push(0.0);
                self.ws_e.push(dot(&self.mm[j * n..(j + 1) * n], &self.w0));
                self.ws_b.push(bound);
                return None;
            }
            // β = L⁻ᵀ l: m_j ≈ M_Wᵀ β.
            self.ldl.backward(&mut kv[..k]);
            let bmax = kv[..k].iter().fold(0.0_f64, |a, b| a.max(b.abs()));
            let eps = 1e-12 * bmax.max(1.0);
            let mut t = f64::INFINITY;
            let mut block = usize::MAX;
            for p in 0..k {
                let sp = sigma(self.ws_side[p]);
                let db = sp * dir * kv[p];
                if db > eps {
                    let ratio = (self.lam[p] * sp).max(0.0) / db;
                    if ratio < t {
                        t = ratio;
                        block = p;
                    }
                }
            }
            if block == usize::MAX {
                self.scratch = kv;
                return Some(Exit::Infeasible);
            }
            for p in 0..k {
                self.lam[p] -= dir * t * kv[p];
            }
            lam_j += dir * t;
            self.lam[block] = 0.0;
            self.scratch = kv;
            self.ws_remove(block);
            *it += 1;
            if *it >= max_it {
                self.primal_from_lambda();
                return Some(Exit::Limit);
            }
        }
    }

    pub(super) fn clear_working_set(&mut self) {
        for &r in &self.ws_row {
            self.in_ws[r] = false;
        }
        self.ws_row.clear();
        self.ws_side.clear();
        self.lam.clear();
        self.lam_star.clear();
        self.ws_e.clear();
        self.ws_b.clear();
        self.ldl.clear();
    }
}
