//! Native dense dual active-set QP solver: the solver the real-time loop uses.
//!
//! # Problem
//!
//! ```text
//! minimise   ½ zᵀ H z + gᵀ z
//! subject to lo ≤ A z ≤ hi          (m two-sided rows, ±∞ allowed, lo_i = hi_i an equality)
//! ```
//!
//! with `H` (n×n, symmetric positive definite) and `A` (m×n) fixed at set-up — in the MPC these are
//! the condensed Hessian of paper eq. 13 and the stacked constraint rows of eq. 14 — and `g`, `lo`,
//! `hi` new at every call.
//!
//! # Least-distance form (set-up)
//!
//! `H = L Lᵀ` is factored once (Cholesky) and `M = A L⁻ᵀ` is precomputed (row `i` is
//! `m_iᵀ = (L⁻¹ a_i)ᵀ`, stored row-major so a constraint value is one contiguous dot product).
//! With `w = Lᵀ z` and `w₀ = −L⁻¹ g` the QP becomes the least-distance problem
//!
//! ```text
//! minimise ½ ‖w − w₀‖²   subject to   lo ≤ M w ≤ hi,      and   ½zᵀHz + gᵀz = ½‖w‖² − w₀ᵀw.
//! ```
//!
//! Only the `O(n²)` forward substitution for `w₀` and the back substitution `z = L⁻ᵀ w` depend on
//! `g`; the constraint matrix `M` never changes. This is the form of DAQP (Arnström, Bemporad &
//! Axehill, *A dual active-set solver for embedded quadratic programming using recursive LDLᵀ
//! updates*, IEEE TAC 67(8), 2022), itself a variant of Goldfarb & Idnani (*A numerically stable
//! dual method for solving strictly convex quadratic programs*, Math. Prog. 27, 1983).
//!
//! # Dual active-set iteration
//!
//! A working set `W` holds linearly independent rows, each with a side: `Upper` (`m_iᵀw = hi_i`,
//! multiplier `λ_i ≥ 0`), `Lower` (`m_iᵀw = lo_i`, `λ_i ≤ 0`) or `Equality` (`λ_i` free): a
//! two-sided row is **one** row with a side flag. For a working set the stationarity condition
//! `w = w₀ − M_Wᵀ λ` and the active rows `M_W w = b_W` give
//!
//! ```text
//! (M_W M_Wᵀ) λ* = M_W w₀ − b_W .
//! ```
//!
//! The iterate `λ` is always dual feasible and the dual objective never decreases:
//!
//! 1. Solve for `λ*`. If some `λ*_i` has the wrong sign, step `λ ← λ + α(λ* − λ)` with the largest
//!    `α ∈ [0, 1)` that keeps the signs, and drop the row that blocks.
//! 2. Otherwise `λ ← λ*`, `w = w₀ − M_Wᵀλ`; if every row holds to `primal_tol` the point is optimal.
//!    Else the most violated row `j` (violation divided by `‖m_j‖`) enters `W`.
//! 3. If `m_j` is (numerically) a combination `M_Wᵀβ` of the working rows (duplicate or dependent
//!    rows), `W ∪ {j}` is singular. Raising `λ_j` along the dual ray `(Δλ_j, Δλ_W) = (σ_j, −σ_j β)`
//!    leaves `w` unchanged and increases the dual objective; if no working row blocks that ray the
//!    dual is unbounded, i.e. **the QP is infeasible** ([`QpStatus::Infeasible`]). Otherwise step
//!    to the first blocking row, drop it and add `j`.
//!
//! # Factorisation
//!
//! `M_W M_Wᵀ = L_W D_W L_Wᵀ` is kept up to date by appending a row (`O(|W| n)` for the new Gram
//! column plus `O(|W|²)`) and by the rank-one update that removes a row (`O(|W|²)`), never
//! refactored from scratch. The new pivot `‖m_j‖² − lᵀ D l` is the squared distance of `m_j` to the
//! span of the working rows: below `singular_tol · ‖m_j‖²` the row counts as dependent (step 3).
//!
//! # Warm start
//!
//! The working set and its factor are kept between calls (`M` is fixed, so the factor stays
//! valid). Each call starts from `λ = 0` on the previous working set, which is dual feasible;
//! rows whose side lost its bound (now `±∞`) are dropped first, rows whose new `λ*` has the wrong
//! sign are dropped by step 1 with `α = 0`. When the active set did not change, the call costs one
//! `O(|W|²)` solve plus the feasibility check.
//!
//! # Cheap feasibility checks
//!
//! Checking all `m` rows costs `m·n` flops. Instead the solver keeps a reference point `w_ref` with
//! exact values `c_i = m_iᵀ w_ref`; by Cauchy–Schwarz `|m_iᵀw − c_i| ≤ ‖m_i‖ ‖w − w_ref‖`, so a
//! row whose slack at `w_ref` exceeds `‖m_i‖ r` (with `r = ‖w − w_ref‖`) is certified feasible
//! without a dot product. Only uncertain rows are evaluated; when more than `refresh_fraction · m`
//! are uncertain the reference is moved to the current point (one full `M w`). A second, fixed
//! reference at `w = 0` (values exactly 0) certifies a row when `‖m_i‖ ‖w‖` is below its slack
//! at 0. In an MPC the solution moves little between steps, so most rows are never touched.
//! An optional middle tier ([`NativeSettings::subspace_screening`], off by default: measured, it
//! no longer pays once [`crate::Mpc`] drops the implied rows) bounds each row through its
//! projection on the leading eigenvectors of `MᵀM`. The loop is compiled for
//! the best instruction set the CPU offers (AVX2 where present) through `pulp`'s runtime dispatch
//! (re-exported by faer), and runs tier 1 on chunks of 8 rows at a time, the per-row tests only
//! on the chunks it leaves uncertain (in row order, so the decisions are those of the row loop).
//!
//! The parametric fast path of [`crate::Mpc`] feeds the check lazily computed bounds
//! (`RowBounds`, see `parametric.rs`): a chunk whose exact bounds were not computed this step
//! is first tested against bounds on the safe side of them, and a group of 32 rows against the
//! least slacks of those over the group; only what these leave uncertain gets its exact bounds
//! and the tests above. Whatever they certify the exact test certifies, so the solver's
//! decisions do not change.
//!
//! # Shifted entry point
//!
//! [`NativeSolver::solve_shifted`] takes the least-distance data directly: the centre `w₀` and the
//! bounds shifted by `M w₀`, and iterates on `y = w − w₀` (centre 0). A caller whose data are
//! affine in a few parameters precomputes both as small affine maps ([`crate::Mpc`] does, see the
//! crate documentation); solution, active set and warm start are those of [`QpSolver::solve`].
//! In shifted coordinates the iterate does not move while the working set stays empty (it is 0),
//! so after one refresh at 0 such steps certify their rows at tier 1 without dot products.
//!
//! # Degenerate input
//!
//! Zero rows (`‖m_i‖ ≤ zero_row_tol · maxₖ‖m_k‖`) never enter `W`: they are feasible iff
//! `lo_i ≤ primal_tol` and `hi_i ≥ −primal_tol`, otherwise the QP is reported infeasible.
//! Duplicate and dependent rows are handled by step 3. Degenerate cycling is cut by
//! `max_iterations` ([`QpStatus::IterationLimit`]).
//!
//! The solve path allocates nothing: every buffer is sized at set-up.
//!
//! ```
//! use faer::mat;
//! use mca_mpc::native::{NativeSettings, NativeSolver};
//! use mca_mpc::{QpSolver, QpStatus, Side};
//!
//! // min ½(z0² + z1²) − z0 − z1  s.t.  z0 + z1 ≤ 1,  −1 ≤ z0 ≤ 0.2  → z = (0.2, 0.8)
//! let h = mat![[1.0, 0.0], [0.0, 1.0]];
//! let a = mat![[1.0, 1.0], [1.0, 0.0]];
//! let mut qp = NativeSolver::new(h.as_ref(), a.as_ref(), NativeSettings::default()).unwrap();
//! let info = qp.solve(&[-1.0, -1.0], &[f64::NEG_INFINITY, -1.0], &[1.0, 0.2]).unwrap();
//! assert_eq!(info.status, QpStatus::Solved);
//! assert!((qp.solution()[0] - 0.2).abs() < 1e-12 && (qp.solution()[1] - 0.8).abs() < 1e-12);
//! assert_eq!(qp.active_set().len(), 2);
//! ```

mod check;
mod fast;
mod iterate;
mod ldl;
mod rows;
mod screen;
mod settings;
#[cfg(test)]
mod tests;

pub(crate) use fast::NativeMpcSolver;
pub(crate) use rows::{CHUNK, Drift, ExactRows, RowBounds};
pub use settings::NativeSettings;

use rows::{GROUP, Group};
use screen::screening_subspace;

use crate::error::MpcError;
use crate::qp::validate::{validate_constraints, validate_data, validate_hessian};
use crate::qp::{ActiveConstraint, QpSolver, QpStatus, Side, SlackRow, SolveInfo};
use faer::MatRef;
use ldl::{Ldl, dot};

/// Outcome of the inner loop.
enum Exit {
    Optimal,
    Infeasible,
    Limit,
}

/// The dense dual active-set solver (see the [module documentation](self) for the method).
///
/// Construct once per `(H, A)`; call [`QpSolver::solve`] at every control step.
#[derive(Clone, Debug)]
pub struct NativeSolver {
    n: usize,
    m: usize,
    settings: NativeSettings,
    /// Cholesky factor `L` of `H`, row-major, lower (n×n).
    chol: Vec<f64>,
    /// `M = A L⁻ᵀ`, row-major (m×n).
    mm: Vec<f64>,
    /// `1/‖m_i‖` (0 for zero rows) and `‖m_i‖²`.
    inv_nrm: Vec<f64>,
    nrm2: Vec<f64>,
    zero_row: Vec<bool>,
    /// The zero rows, listed (usually none).
    zero_rows: Vec<usize>,
    /// `‖m_i‖` for screening (0 for zero rows, which the per-call check has already cleared).
    nrm_screen: Vec<f64>,
    /// Screening reference point and exact values `c_i = m_iᵀ w_ref`.
    w_ref: Vec<f64>,
    c_ref: Vec<f64>,
    /// Screening subspace: rank `p`, basis `V_p` (p×n, row k = k-th principal direction of
    /// `MᵀM`), projections `P = M V_p` (m×p) and residual norms `ρ_i = ‖m_i − P_i V_pᵀ‖`.
    sp: usize,
    vp: Vec<f64>,
    pp: Vec<f64>,
    rho: Vec<f64>,
    delta: Vec<f64>,
    alpha: Vec<f64>,
    /// `w₀ = −L⁻¹g`, current primal point `w`, solution `z`, scratch.
    w0: Vec<f64>,
    w: Vec<f64>,
    z: Vec<f64>,
    scratch: Vec<f64>,
    // Working set (capacity n), in factor order.
    ldl: Ldl,
    ws_row: Vec<usize>,
    ws_side: Vec<Side>,
    lam: Vec<f64>,
    lam_star: Vec<f64>,
    /// `m_iᵀ w₀` and the active bound `b_i` of each working row.
    ws_e: Vec<f64>,
    ws_b: Vec<f64>,
    in_ws: Vec<bool>,
    active: Vec<ActiveConstraint>,
    stats: NativeStats,
    /// The next feasibility check evaluates every row and moves the screening reference.
    full_next: bool,
    /// Rows `t_j = L⁻¹ e_j` (j < `head`), so that `z_j = t_jᵀ w` (see
    /// [`NativeSolver::solve_shifted_head`]), and whether `z` holds the whole solution.
    head: usize,
    head_rows: Vec<f64>,
    z_complete: bool,
    /// `w` of the solve whose `z` [`NativeSolver::complete_solution`] recovers.
    w_kept: Vec<f64>,
    /// Chunks of the feasibility check left for the per-row tests (capacity: every chunk).
    pending: Vec<usize>,
    /// The group bounds (capacity: every group), valid for `groups_key = (Drift::version,
    /// c_version)`; `c_version` counts the changes of `c_ref`.
    groups: Vec<Group>,
    groups_key: Option<(u64, u64)>,
    c_version: u64,
}

/// Work counters of the last solve (for profiling and benchmarks).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NativeStats {
    /// Feasibility checks (one per dual-feasible iterate).
    pub checks: usize,
    /// Constraint rows whose value was computed exactly (dot product with `w`).
    pub rows_evaluated: usize,
    /// Times the screening reference point was moved (a full `M w`).
    pub refreshes: usize,
}

impl NativeSolver {
    /// Sets up the solver: validates `H` and `A`, factors `H = L Lᵀ`, precomputes `M = A L⁻ᵀ`
    /// and allocates every buffer the solve path needs.
    ///
    /// # Errors
    /// [`MpcError::InvalidHessian`] (not square / not symmetric / not positive definite),
    /// [`MpcError::Dimension`] (`A` has not `n` columns, `n = 0`), [`MpcError::NonFinite`],
    /// [`MpcError::InvalidSetting`].
    pub fn new(
        h: MatRef<'_, f64>,
        a: MatRef<'_, f64>,
        settings: NativeSettings,
    ) -> Result<Self, MpcError> {
        settings.validate()?;
        let (_hs, l) = validate_hessian(h)?;
        let n = l.nrows();
        validate_constraints(a, n)?;
        let m = a.nrows();
        let mut chol = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                chol[i * n + j] = l[(i, j)];
            }
        }
        // X = L⁻¹ Aᵀ (n×m, column-major): column i is row i of M.
        let mut x = a.transpose().to_owned();
        l.as_ref().solve_lower_triangular_in_place(x.as_mut());
        let mut mm = vec![0.0; m * n];
        for (i, row) in mm.chunks_exact_mut(n).enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = x[(j, i)];
            }
        }
        drop(x);
        let screen = settings.subspace_screening;
        Ok(Self::from_parts(n, m, chol, mm, settings, screen))
    }

    /// Set-up from a validated factor (`chol`, row-major lower n×n) and `M = A L⁻ᵀ` (row-major
    /// m×n); `screen` computes the screening subspace (else its rank is 0).
    fn from_parts(
        n: usize,
        m: usize,
        chol: Vec<f64>,
        mm: Vec<f64>,
        settings: NativeSettings,
        screen: bool,
    ) -> Self {
        let nrm2: Vec<f64> = mm.chunks_exact(n).map(|r| dot(r, r)).collect();
        let nrm: Vec<f64> = nrm2.iter().map(|v| v.sqrt()).collect();
        let max_nrm = nrm.iter().cloned().fold(0.0, f64::max);
        let zero_row: Vec<bool> = nrm
            .iter()
            .map(|&v| v == 0.0 || v <= settings.zero_row_tol * max_nrm)
            .collect();
        let inv_nrm = nrm
            .iter()
            .zip(&zero_row)
            .map(|(&v, &z)| if z { 0.0 } else { 1.0 / v })
            .collect();
        let (sp, vp, pp, rho) = if screen {
            screening_subspace(&mm, &nrm, &zero_row, m, n, settings.screen_tol)
        } else {
            (0, Vec::new(), Vec::new(), nrm.clone())
        };
        let zero_rows = (0..m).filter(|&i| zero_row[i]).collect();

        let nrm_screen = nrm
            .iter()
            .zip(&zero_row)
            .map(|(&v, &z)| if z { 0.0 } else { v })
            .collect();
        Self {
            n,
            m,
            settings,
            chol,
            mm,
            inv_nrm,
            nrm2,
            zero_row,
            w_ref: vec![0.0; n],
            c_ref: vec![0.0; m],
            zero_rows,
            nrm_screen,
            sp,
            vp,
            pp,
            rho,
            delta: vec![0.0; n],
            alpha: vec![0.0; n],
            w0: vec![0.0; n],
            w: vec![0.0; n],
            z: vec![0.0; n],
            scratch: vec![0.0; n.max(1)],
            ldl: Ldl::new(n),
            ws_row: Vec::with_capacity(n),
            ws_side: Vec::with_capacity(n),
            lam: Vec::with_capacity(n),
            lam_star: Vec::with_capacity(n),
            ws_e: Vec::with_capacity(n),
            ws_b: Vec::with_capacity(n),
            in_ws: vec![false; m],
            active: Vec::with_capacity(n),
            stats: NativeStats::default(),
            full_next: false,
            head: 0,
            head_rows: Vec::new(),
            z_complete: true,
            w_kept: vec![0.0; n],
            pending: Vec::with_capacity(m.div_ceil(CHUNK)),
            groups: Vec::with_capacity(m / GROUP),
            groups_key: None,
            c_version: 0,
        }
    }

    /// Precomputes what [`NativeSolver::solve_shifted_head`] needs to return the first `k`
    /// entries of the solution without the `O(n²)` back substitution (`k` rows of `L⁻ᵀ`,
    /// `O(k n²)` once). Allocates; call at set-up.
    pub(crate) fn set_solution_head(&mut self, k: usize) {
        let (n, k) = (self.n, k.min(self.n));
        self.head = k;
        self.head_rows = vec![0.0; k * n];
        for j in 0..k {
            let t = &mut self.head_rows[j * n..(j + 1) * n];
            t[j] = 1.0;
            // forward substitution L t = e_j (t_i = 0 for i < j)
            for i in j..n {
                let row = &self.chol[i * n..i * n + i + 1];
                let s = dot(&row[j..i], &t[j..i]);
                t[i] = (t[i] - s) / row[i];
            }
        }
    }

    /// [`NativeSolver::solve_shifted_trusted`] that recovers only the first
    /// [`NativeSolver::set_solution_head`] entries of `z` (`z_j = t_jᵀ w`, `O(k n)`); the rest
    /// of `z` is stale until [`NativeSolver::complete_solution`]. Status, objective, active set
    /// and warm start are those of the full solve.
    ///
    /// The bounds come from a [`RowBounds`] (exact on the chunks it was asked for, with the
    /// solver's decisions those of exact bounds everywhere); the caller guarantees the lengths,
    /// finiteness of `w0` and `lo ≤ hi` with no NaN on every row.
    pub(crate) fn solve_shifted_head<B: RowBounds>(&mut self, w0: &[f64], b: &mut B) -> SolveInfo {
        debug_assert!(validate_data(w0, b.lo(), b.hi(), self.n, self.m).is_ok());
        self.w0.iter_mut().for_each(|v| *v = 0.0);
        let (exit, iterations) = self.run(b);
        for (w, c) in self.w.iter_mut().zip(w0) {
            *w += c;
        }
        self.w0.copy_from_slice(w0);
        let n = self.n;
        for j in 0..self.head {
            self.z[j] = dot(&self.head_rows[j * n..(j + 1) * n], &self.w);
        }
        self.z_complete = self.head >= n;
        self.finish_status(exit, iterations)
    }

    /// The first [`NativeSolver::set_solution_head`] entries of `z` (valid after any solve).
    pub(crate) fn solution_head(&self) -> &[f64] {
        &self.z[..self.head]
    }

    /// Keeps the current point for a later [`NativeSolver::complete_solution`] (a caller
    /// calls this once it accepts the head-only solve: a later failed solve then does not
    /// spoil the accepted solution).
    pub(crate) fn keep_head_solve(&mut self) {
        self.w_kept.copy_from_slice(&self.w);
    }

    /// `z` of the solve last kept by [`NativeSolver::keep_head_solve`], in full (`O(n²)`).
    pub(crate) fn complete_solution(&mut self) {
        self.scratch[..self.n].copy_from_slice(&self.w_kept);
        self.back_substitute();
    }

    /// Sets up the solver of an augmented problem without refactoring: variables `[z; s]`
    /// (`s` of length `ns`), Hessian `blockdiag(H, μ I)` with `H` the Hessian of `base`, and
    /// rows `[a_src, coef·e_k]` given per row as `(Some(src), Some((k, coef)))` (a row of
    /// `base`'s `A` plus one slack entry), `(Some(src), None)` or `(None, Some((k, coef)))`.
    /// Its factor is `blockdiag(L, √μ I)` and its `M` rows are `base`'s `M` rows with the slack
    /// entries `coef/√μ` appended, so this costs `O(m n)` instead of the `O(m n²)` of
    /// [`NativeSolver::new`]. No screening subspace is built (rank 0). Used for the softened
    /// problem of [`crate::SoftProblem`].
    pub(crate) fn augmented(base: &NativeSolver, ns: usize, mu: f64, rows: &[SlackRow]) -> Self {
        let (n0, nz) = (base.n, base.n + ns);
        let mut chol = vec![0.0; nz * nz];
        for i in 0..n0 {
            chol[i * nz..i * nz + i + 1].copy_from_slice(&base.chol[i * n0..i * n0 + i + 1]);
        }
        let smu = mu.sqrt();
        for k in 0..ns {
            chol[(n0 + k) * nz + n0 + k] = smu;
        }
        let m = rows.len();
        let mut mm = vec![0.0; m * nz];
        for (row, &(src, slack)) in mm.chunks_exact_mut(nz).zip(rows) {
            if let Some(src) = src {
                row[..n0].copy_from_slice(&base.mm[src * n0..(src + 1) * n0]);
            }
            if let Some((k, coef)) = slack {
                row[n0 + k] = coef / smu;
            }
        }
        Self::from_parts(nz, m, chol, mm, base.settings.clone(), false)
    }

    /// The settings in use.
    pub fn settings(&self) -> &NativeSettings {
        &self.settings
    }

    /// Rank `p` of the screening subspace chosen at set-up (0: switched off).
    pub fn screening_rank(&self) -> usize {
        self.sp
    }

    /// Work counters of the last solve.
    pub fn stats(&self) -> NativeStats {
        self.stats
    }

    /// Lagrange multipliers of the active set of the last solve, in the order of
    /// [`QpSolver::active_set`], with the sign convention `H z + g + Σ λ_i a_i = 0`
    /// (`λ ≥ 0` on upper bounds, `λ ≤ 0` on lower bounds).
    pub fn multipliers(&self) -> &[f64] {
        &self.lam
    }

    /// `v ← L⁻¹ v` (forward substitution with the Cholesky factor of `H`; `v` has length `n`).
    ///
    /// With it a caller can map a linear term to the least-distance centre, `w₀ = −L⁻¹ g`,
    /// e.g. to precompute `w₀` as an affine function of its own parameters (see
    /// [`NativeSolver::solve_shifted`]).
    ///
    /// # Errors
    /// [`MpcError::Dimension`] if `v.len() != n`.
    pub fn apply_l_inv(&self, v: &mut [f64]) -> Result<(), MpcError> {
        crate::plant::check_len("v", v.len(), self.n)?;
        let n = self.n;
        for i in 0..n {
            let row = &self.chol[i * n..i * n + i + 1];
            let s = dot(&row[..i], &v[..i]);
            v[i] = (v[i] - s) / row[i];
        }
        Ok(())
    }

    /// `out = M w` with `M = A L⁻ᵀ` (`w` of length `n`, `out` of length `m`): the constraint
    /// values of the least-distance point `w` (`= A z` for `z = L⁻ᵀ w`).
    ///
    /// # Errors
    /// [`MpcError::Dimension`] for wrong lengths.
    pub fn constraint_values(&self, w: &[f64], out: &mut [f64]) -> Result<(), MpcError> {
        crate::plant::check_len("w", w.len(), self.n)?;
        crate::plant::check_len("out", out.len(), self.m)?;
        for (o, r) in out.iter_mut().zip(self.mm.chunks_exact(self.n.max(1))) {
            *o = dot(r, w);
        }
        Ok(())
    }

    /// Solves the QP given directly in shifted least-distance form: with `y = w − w₀`,
    ///
    /// ```text
    /// minimise ½‖y‖²   subject to   blo ≤ M y ≤ bhi,     blo = lo − M w₀,  bhi = hi − M w₀,
    /// ```
    ///
    /// which is the QP of [`QpSolver::solve`] with `g = −L w₀` (so `w₀ = −L⁻¹ g`). A caller
    /// whose `g`, `lo`, `hi` are affine in a few parameters can precompute `w₀` and the shifted
    /// bounds as small affine maps (one `m × dim p` product per step instead of forming `g`,
    /// `lo`, `hi` and the `O(n²)` substitution); [`crate::Mpc`] does this for a constant
    /// reference. The solution, active set, multipliers, objective (`½zᵀHz + gᵀz`) and warm
    /// start are exactly those of [`QpSolver::solve`] on the same QP, and both entry points may
    /// be mixed on one solver.
    ///
    /// # Errors
    /// As [`QpSolver::solve`]: wrong lengths, NaN, `blo > bhi`.
    pub fn solve_shifted(
        &mut self,
        w0: &[f64],
        blo: &[f64],
        bhi: &[f64],
    ) -> Result<SolveInfo, MpcError> {
        validate_data(w0, blo, bhi, self.n, self.m)?;
        Ok(self.solve_shifted_trusted(w0, blo, bhi))
    }

    /// [`NativeSolver::solve_shifted`] without the `O(m)` validation of the data, for callers
    /// that guarantee the lengths, finiteness of `w0` and `blo ≤ bhi` with no NaN.
    pub(crate) fn solve_shifted_trusted(
        &mut self,
        w0: &[f64],
        blo: &[f64],
        bhi: &[f64],
    ) -> SolveInfo {
        debug_assert!(validate_data(w0, blo, bhi, self.n, self.m).is_ok());
        // The iteration runs on y with centre 0; w = y + w₀ afterwards.
        self.w0.iter_mut().for_each(|v| *v = 0.0);
        let (exit, iterations) = self.run(&mut ExactRows { lo: blo, hi: bhi });
        for (w, c) in self.w.iter_mut().zip(w0) {
            *w += c;
        }
        self.w0.copy_from_slice(w0);
        self.finish(exit, iterations)
    }

    /// Shared body of the two entry points, with `self.w0` set: the dual active-set run.
    fn run<B: RowBounds>(&mut self, b: &mut B) -> (Exit, usize) {
        if !self.settings.warm_start {
            self.clear_working_set();
        }
        self.active.clear();
        self.stats = NativeStats::default();
        // Zero rows: feasible iff 0 ∈ [lo − tol, hi + tol].
        let tol = self.settings.primal_tol;
        for &i in &self.zero_rows {
            b.ensure(i / CHUNK);
        }
        let (lo, hi) = (b.lo(), b.hi());
        let zero_infeasible = self.zero_rows.iter().any(|&i| lo[i] > tol || hi[i] < -tol);
        if zero_infeasible {
            self.lam.iter_mut().for_each(|v| *v = 0.0);
            self.w.copy_from_slice(&self.w0);
            (Exit::Infeasible, 0)
        } else {
            self.prepare_warm(b);
            self.iterate(b)
        }
    }

    /// Recovers `z`, the active set and the objective once `self.w` and `self.w0` hold the
    /// final point and centre.
    fn finish(&mut self, exit: Exit, iterations: usize) -> SolveInfo {
        self.recover_z();
        self.finish_status(exit, iterations)
    }

    /// Status, active set and objective from `self.w`, `self.w0` (`z` not touched).
    fn finish_status(&mut self, exit: Exit, iterations: usize) -> SolveInfo {
        let status = match exit {
            Exit::Optimal => QpStatus::Solved,
            Exit::Infeasible => QpStatus::Infeasible,
            Exit::Limit => QpStatus::IterationLimit,
        };
        for (&row, &side) in self.ws_row.iter().zip(&self.ws_side) {
            self.active.push(ActiveConstraint { row, side });
        }
        let objective = 0.5 * dot(&self.w, &self.w) - dot(&self.w0, &self.w);
        SolveInfo {
            status,
            iterations,
            objective,
        }
    }

    /// `z = L⁻ᵀ w`.
    fn recover_z(&mut self) {
        self.scratch[..self.n].copy_from_slice(&self.w);
        self.back_substitute();
    }

    /// `z = L⁻ᵀ v` for `v` in `scratch` (overwritten).
    fn back_substitute(&mut self) {
        self.z_complete = true;
        let n = self.n;
        for i in (0..n).rev() {
            let row = &self.chol[i * n..i * n + i + 1];
            let zi = self.scratch[i] / row[i];
            self.z[i] = zi;
            for (s, l) in self.scratch[..i].iter_mut().zip(&row[..i]) {
                *s -= l * zi;
            }
        }
    }
}

impl QpSolver for NativeSolver {
    fn num_variables(&self) -> usize {
        self.n
    }

    fn num_constraints(&self) -> usize {
        self.m
    }

    fn solve(&mut self, g: &[f64], lo: &[f64], hi: &[f64]) -> Result<SolveInfo, MpcError> {
        let n = self.n;
        validate_data(g, lo, hi, n, self.m)?;
        // w₀ = −L⁻¹ g.
        for i in 0..n {
            let row = &self.chol[i * n..i * n + i + 1];
            let s = dot(&row[..i], &self.w0[..i]);
            self.w0[i] = (-g[i] - s) / row[i];
        }
        let (exit, iterations) = self.run(&mut ExactRows { lo, hi });
        Ok(self.finish(exit, iterations))
    }

    fn solution(&self) -> &[f64] {
        debug_assert!(self.z_complete, "solution read after a head-only solve");
        &self.z
    }

    fn active_set(&self) -> &[ActiveConstraint] {
        &self.active
    }

    fn reset(&mut self) {
        self.clear_working_set();
        self.w_ref.iter_mut().for_each(|v| *v = 0.0);
        self.c_ref.iter_mut().for_each(|v| *v = 0.0);
        self.c_version += 1;
        self.full_next = false;
    }

    fn name(&self) -> &'static str {
        "native"
    }

    /// The augmented solver of the same factor: the factor and `M` rows are reused (no
    /// refactoring).
    fn with_slacks(
        &self,
        num_slacks: usize,
        mu: f64,
        rows: &[SlackRow],
    ) -> Option<Box<dyn QpSolver + Send>> {
        Some(Box::new(NativeSolver::augmented(
            self, num_slacks, mu, rows,
        )))
    }

    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }
}
