//! The feasibility check of an iterate: the most violated row, in three tiers.

use super::NativeSolver;
use super::ldl::dot;
use super::rows::{CHUNK, Drift, GROUP, Group, RowBounds, chunk_uncertain};
use crate::qp::Side;

/// [`NativeSolver::most_violated_impl`] as a `pulp` operation. A named type with an
/// `#[inline(always)]` `with_simd`, not a closure: a closure's `FnOnce::call_once` shim is not
/// inlined into the `#[target_feature]` function of the dispatch, so its body was compiled
/// for the baseline instruction set (SSE2) whatever the CPU had.
struct MostViolated<'a, B> {
    this: &'a mut NativeSolver,
    b: &'a mut B,
}

impl<B: RowBounds> faer::traits::pulp::WithSimd for MostViolated<'_, B> {
    type Output = Option<(usize, Side, f64)>;
    #[inline(always)]
    fn with_simd<S: faer::traits::pulp::Simd>(self, simd: S) -> Self::Output {
        self.this.most_violated_impl(simd, self.b)
    }
}

impl NativeSolver {
    /// Most violated row at `w` (scaled by `1/‖m_i‖`), skipping rows certified feasible.
    /// Returns `(row, side, direction)`.
    ///
    /// Three tiers: (1) `‖m_i‖ r ≤ slack_i` certifies a row for free; (2) with
    /// `δ = w − w_ref = V_p α + δ⊥`, the value lies in `c_i + P_i α ± ρ_i ‖δ⊥‖` (p flops);
    /// (3) otherwise `m_iᵀ w` is computed (n flops). Many tier-3 rows move the reference.
    pub(super) fn most_violated<B: RowBounds>(&mut self, b: &mut B) -> Option<(usize, Side, f64)> {
        // Compiled for the best instruction set the CPU has (AVX2/FMA where present): the row
        // loop and its dot products vectorise at 4 lanes instead of SSE2's 2.
        faer::traits::pulp::Arch::new().dispatch(MostViolated { this: self, b })
    }

    #[inline(always)]
    fn most_violated_impl<S: faer::traits::pulp::Simd, B: RowBounds>(
        &mut self,
        simd: S,
        b: &mut B,
    ) -> Option<(usize, Side, f64)> {
        let tol = self.settings.primal_tol;
        let mut r2 = 0.0;
        for ((d, a), b) in self.delta.iter_mut().zip(&self.w).zip(&self.w_ref) {
            *d = a - b;
            r2 += *d * *d;
        }
        // Safety margin for rounding in the bounds.
        let r = r2.sqrt() * (1.0 + 1e-12);
        // Second, fixed reference at w = 0 (exact values 0): certifies rows at no cost whenever
        // w is small, e.g. the shifted iterate y = 0 of a step with no active constraint.
        let r0 = dot(&self.w, &self.w).sqrt() * (1.0 + 1e-12);
        self.stats.checks += 1;
        let full = self.full_next;
        if full {
            // Full pass: every row exactly, and the reference moves to w.
            self.full_next = false;
            self.w_ref.copy_from_slice(&self.w);
            self.stats.refreshes += 1;
            self.c_version += 1;
        }
        // The tier-2 projection α = V_p δ (O(p n)) is computed lazily, at the first row that
        // tier 1 does not certify: steps whose iterate did not move never need it.
        let mut scan = Scan {
            r2,
            r,
            r0,
            tol,
            full,
            eperp: 0.0,
            alpha_ready: false,
            best: 0.0,
            pick: None,
            exact: 0,
        };
        // The rows go in chunks of [`CHUNK`]. Outside a full pass a whole chunk is first put
        // through tier 1 at once (both references), and skipped when tier 1 certifies every
        // row of it: that is the common case, and the per-row tests below would skip each of
        // them too. A chunk whose bounds are not computed yet (lazy bounds, see `RowBounds`)
        // is tested with its safe-side bounds first; if they leave a row uncertain, its exact
        // bounds are computed and the chunk is tested again. A chunk with any uncertain row
        // (or in the working set: the vector test does not look at `in_ws`) goes row by row
        // through the tests below, which decide exactly as before.
        //
        // Pass 1: the chunks that tier 1 does not certify as a whole (all of them in a full
        // pass), in order. Outside a full pass the tier-1 decisions of a chunk do not depend on
        // what the per-row tests of another do (they change neither `c_ref` nor `r`, and making
        // a chunk exact changes no other chunk), so testing them all first decides as testing
        // them one after the other.
        let mut pending = std::mem::take(&mut self.pending);
        pending.clear();
        if full {
            pending.extend(0..self.m.div_ceil(CHUNK));
        } else {
            self.uncertain_chunks(simd, b, r, r0, &mut pending);
        }
        // Pass 2: a stale chunk its safe-side bounds left uncertain is made exact and tested
        // again; the rest go row by row.
        let mut misses = 0usize;
        for &ch in &pending {
            let (missed, certified) = self.recheck_chunk(simd, b, ch, &scan);
            misses += usize::from(missed);
            if certified {
                continue;
            }
            let i0 = ch * CHUNK;
            let end = (i0 + CHUNK).min(self.m);
            let (lo, hi) = (b.lo(), b.hi());
            for i in i0..end {
                self.row_test(i, lo[i], hi[i], &mut scan);
            }
        }
        self.pending = pending;
        b.missed(misses);
        self.stats.rows_evaluated += scan.exact;
        if !full && scan.exact as f64 > self.settings.refresh_fraction * self.m as f64 {
            // The reference is stale: the next check is a full pass that moves it.
            self.full_next = true;
        }
        scan.pick
    }

    /// Pass 1 outside a full pass: pushes onto `pending` the chunks that tier 1 does not
    /// certify as a whole (with their exact bounds, or their safe-side ones if stale), and the
    /// last, partial chunk.
    #[inline(always)]
    fn uncertain_chunks<S: faer::traits::pulp::Simd, B: RowBounds>(
        &mut self,
        simd: S,
        b: &B,
        r: f64,
        r0: f64,
        pending: &mut Vec<usize>,
    ) {
        let tol = self.settings.primal_tol;
        let m = self.m;
        let nv = CHUNK / S::F64_LANES;
        let (nfull, nch) = (m / CHUNK, m.div_ceil(CHUNK));
        let vtol = simd.splat_f64s(tol);
        let zero = simd.splat_f64s(0.0);
        let rows = nfull * CHUNK;
        // The group test: with `t = r·max‖m_i‖ + scale·max kap_i` (and `t0` likewise with
        // r0), every row of a group passes tier 1 with its safe-side bounds when
        // `t + e + 1e-12·t ≤ su + tol` and `≤ sl + tol` (the test at w_ref), or the same
        // with `t0`, `zu`, `zl` (the test at 0): each row's own slack is at least the
        // group's least one and its `‖m_i‖ r + kap_i·scale` at most `t`, and the margin
        // `e = 1e-12·max(|c_ref| + |lo_ref| + |hi_ref| + mag, tol)` (finite sides) plus
        // `1e-12·t` exceeds, by more than 10², the rounding of the group bounds, of this
        // test and of the per-row test. Such a row would be certified by the chunk test
        // with its safe-side bounds, hence by the exact test: the group is skipped.
        let groups = match b.drift() {
            Some(d) => {
                let groups = rows / GROUP;
                if groups > 0 {
                    self.refresh_groups(&d, groups, tol);
                }
                groups
            }
            None => 0,
        };
        let (c_v, _) = S::as_simd_f64s(&self.c_ref[..rows]);
        let (n_v, _) = S::as_simd_f64s(&self.nrm_screen[..rows]);
        let (h_v, _) = S::as_simd_f64s(&b.hi()[..rows]);
        let (l_v, _) = S::as_simd_f64s(&b.lo()[..rows]);
        let drift = b.drift().map(|d| {
            (
                S::as_simd_f64s(&d.kap[..rows]).0,
                S::as_simd_f64s(&d.mag[..rows]).0,
                S::as_simd_f64s(&d.hi_ref[..rows]).0,
                S::as_simd_f64s(&d.lo_ref[..rows]).0,
                simd.splat_f64s(d.scale),
                d.stamp,
                d.step,
            )
        });
        let scale = b.drift().map_or(0.0, |d| d.scale);
        let (mut h, mut l) = ([zero; CHUNK], [zero; CHUNK]);
        let mut ch = 0;
        while ch < nfull {
            if ch % (GROUP / CHUNK) == 0 && ch / (GROUP / CHUNK) < groups {
                let q = &self.groups[ch / (GROUP / CHUNK)];
                let t = r * q.nrm + scale * q.kap;
                let t0 = r0 * q.nrm + scale * q.kap;
                let (a, a0) = (t + q.e + 1e-12 * t, t0 + q.e + 1e-12 * t0);
                if (a <= q.su + tol && a <= q.sl + tol) || (a0 <= q.zu + tol && a0 <= q.zl + tol) {
                    ch += GROUP / CHUNK;
                    continue;
                }
            }
            let v = ch * nv..(ch + 1) * nv;
            match &drift {
                Some((kap, mag, hr, lr, sc, stamp, step)) if stamp[ch] != *step => {
                    for k in 0..nv {
                        let q = v.start + k;
                        let dk = simd.add_f64s(simd.mul_f64s(kap[q], *sc), mag[q]);
                        h[k] = simd.add_f64s(simd.sub_f64s(hr[q], dk), vtol);
                        l[k] = simd.sub_f64s(simd.add_f64s(lr[q], dk), vtol);
                    }
                }
                _ => {
                    for k in 0..nv {
                        h[k] = simd.add_f64s(h_v[v.start + k], vtol);
                        l[k] = simd.sub_f64s(l_v[v.start + k], vtol);
                    }
                }
            }
            if chunk_uncertain(simd, &c_v[v.clone()], &n_v[v], &h[..nv], &l[..nv], r, r0) {
                pending.push(ch);
            }
            ch += 1;
        }
        if nch > nfull {
            pending.push(nfull);
        }
    }

    /// Rebuilds the bounds of the first `groups` groups ([`Group`]) from the safe-side bounds
    /// `d` and `c_ref`, unless they are current (same `d.version` and `c_ref`).
    #[inline(always)]
    fn refresh_groups(&mut self, d: &Drift<'_>, groups: usize, tol: f64) {
        if self.groups_key == Some((d.version, self.c_version)) {
            return;
        }
        self.groups.clear();
        for g in 0..groups {
            let mut q = Group {
                su: f64::INFINITY,
                sl: f64::INFINITY,
                zu: f64::INFINITY,
                zl: f64::INFINITY,
                nrm: 0.0,
                kap: 0.0,
                e: tol,
            };
            for i in g * GROUP..(g + 1) * GROUP {
                let (c, hr, lr, mg) = (self.c_ref[i], d.hi_ref[i], d.lo_ref[i], d.mag[i]);
                let mut e = c.abs() + mg;
                if hr.is_finite() {
                    q.su = q.su.min(hr - mg - c);
                    q.zu = q.zu.min(hr - mg);
                    e += hr.abs();
                }
                if lr.is_finite() {
                    q.sl = q.sl.min(c - lr - mg);
                    q.zl = q.zl.min(-lr - mg);
                    e += lr.abs();
                }
                q.e = q.e.max(e);
                q.nrm = q.nrm.max(self.nrm_screen[i]);
                q.kap = q.kap.max(d.kap[i]);
            }
            q.e *= 1e-12;
            self.groups.push(q);
        }
        self.groups_key = Some((d.version, self.c_version));
    }

    /// Pass 2, first for chunk `ch`: makes its bounds exact, and a chunk that was stale (a
    /// whole chunk, outside a full pass) goes through the vector test of tier 1 again with
    /// them. Returns `(missed, certified)`: whether it was such a chunk, and whether that test
    /// certified every row of it (its rows then need no per-row test).
    #[inline(always)]
    fn recheck_chunk<S: faer::traits::pulp::Simd, B: RowBounds>(
        &self,
        simd: S,
        b: &mut B,
        ch: usize,
        scan: &Scan,
    ) -> (bool, bool) {
        let i0 = ch * CHUNK;
        let end = (i0 + CHUNK).min(self.m);
        let stale = !b.fresh(ch);
        b.ensure(ch);
        if !(stale && !scan.full && end - i0 == CHUNK) {
            return (false, false);
        }
        let nv = CHUNK / S::F64_LANES;
        let vtol = simd.splat_f64s(scan.tol);
        let zero = simd.splat_f64s(0.0);
        let (c_v, _) = S::as_simd_f64s(&self.c_ref[i0..end]);
        let (n_v, _) = S::as_simd_f64s(&self.nrm_screen[i0..end]);
        let (hx, _) = S::as_simd_f64s(&b.hi()[i0..end]);
        let (lx, _) = S::as_simd_f64s(&b.lo()[i0..end]);
        let (mut h, mut l) = ([zero; CHUNK], [zero; CHUNK]);
        for k in 0..nv {
            h[k] = simd.add_f64s(hx[k], vtol);
            l[k] = simd.sub_f64s(lx[k], vtol);
        }
        let uncertain = chunk_uncertain(simd, c_v, n_v, &h[..nv], &l[..nv], scan.r, scan.r0);
        (true, !uncertain)
    }

    /// The per-row tests of row `i` with bounds `lo`, `hi`: tier 1 (rows of the working set
    /// are skipped), tier 2, else the exact value `m_iᵀ w` (in a full pass every row, which
    /// moves `c_ref`); a violated row becomes `scan.pick` if it is the most violated so far.
    #[inline(always)]
    fn row_test(&mut self, i: usize, lo: f64, hi: f64, scan: &mut Scan) {
        let (n, p, tol) = (self.n, self.sp, scan.tol);
        if scan.full {
            if self.zero_row[i] {
                return;
            }
        } else if self.in_ws[i] || {
            // Tier 1: |m_iᵀw − c_i| ≤ ‖m_i‖ r, so the row holds if its slack at w_ref
            // exceeds ‖m_i‖ r.
            let (c, rn) = (self.c_ref[i], scan.r * self.nrm_screen[i]);
            let rn0 = scan.r0 * self.nrm_screen[i];
            (c + rn <= hi + tol && c - rn >= lo - tol) || (rn0 <= hi + tol && -rn0 >= lo - tol)
        } {
            return;
        } else if p > 0 {
            if !scan.alpha_ready {
                scan.alpha_ready = true;
                for k in 0..p {
                    self.alpha[k] = dot(&self.vp[k * n..(k + 1) * n], &self.delta);
                }
                // ‖δ⊥‖² = ‖δ‖² − ‖α‖² (the rows of V_p are orthonormal): O(p) instead of
                // the O(n p) of forming δ⊥. The margin covers the cancellation (≈ 1e-16 ‖δ‖²)
                // and the orthogonality error of the eigenvectors (≈ 1e-14), so `eperp`
                // stays an upper bound.
                let a2 = dot(&self.alpha[..p], &self.alpha[..p]);
                let e2 = (scan.r2 - a2).max(0.0) + 1e-12 * scan.r2;
                scan.eperp = e2.sqrt() * (1.0 + 1e-12);
            }
            let est = self.c_ref[i] + dot(&self.pp[i * p..(i + 1) * p], &self.alpha[..p]);
            let rad = self.rho[i] * scan.eperp;
            if est + rad <= hi + tol && est - rad >= lo - tol {
                return;
            }
        }
        scan.exact += 1;
        let val = dot(&self.mm[i * n..(i + 1) * n], &self.w);
        if scan.full {
            self.c_ref[i] = val;
            if self.in_ws[i] {
                return;
            }
        }
        let up = val - hi;
        let dn = lo - val;
        if up > tol {
            let s = up * self.inv_nrm[i];
            if s > scan.best {
                scan.best = s;
                let side = if lo == hi {
                    Side::Equality
                } else {
                    Side::Upper
                };
                scan.pick = Some((i, side, 1.0));
            }
        } else if dn > tol {
            let s = dn * self.inv_nrm[i];
            if s > scan.best {
                scan.best = s;
                let side = if lo == hi {
                    Side::Equality
                } else {
                    Side::Lower
                };
                scan.pick = Some((i, side, -1.0));
            }
        }
    }
}

/// The state of one feasibility check across its rows: the radii of the tier-1 tests (`r`
/// around `w_ref`, `r0` around 0, `r2 = ‖w − w_ref‖²`), the tolerance, whether it is a full
/// pass, tier 2's `‖δ⊥‖` bound (computed at the first row that needs it), and the most
/// violated row so far with the count of rows evaluated exactly.
struct Scan {
    r2: f64,
    r: f64,
    r0: f64,
    tol: f64,
    full: bool,
    eperp: f64,
    alpha_ready: bool,
    best: f64,
    pick: Option<(usize, Side, f64)>,
    exact: usize,
}
