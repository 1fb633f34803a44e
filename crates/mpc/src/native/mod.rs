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

mod fast;
mod ldl;

pub(crate) use fast::NativeMpcSolver;

use crate::error::MpcError;
use crate::qp::validate::{validate_constraints, validate_data, validate_hessian};
use crate::qp::{ActiveConstraint, QpSolver, QpStatus, Side, SlackRow, SolveInfo};
use faer::MatRef;
use ldl::{Ldl, dot};

/// Settings of the [`NativeSolver`], built in the builder style:
/// `NativeSettings::default().max_iterations(200).primal_tol(1e-10)`.
#[derive(Clone, Debug, PartialEq)]
pub struct NativeSettings {
    /// Maximum number of working-set changes per solve (default 10 000); reaching it gives
    /// [`QpStatus::IterationLimit`].
    pub max_iterations: usize,
    /// Absolute primal feasibility tolerance on `a_iᵀz` (default 1e-9).
    pub primal_tol: f64,
    /// Dual feasibility tolerance: a multiplier counts as of the wrong sign below `−dual_tol`
    /// (default 1e-12).
    pub dual_tol: f64,
    /// Relative pivot below which an entering row counts as linearly dependent on the working
    /// set (default 1e-12).
    pub singular_tol: f64,
    /// Rows with `‖L⁻¹a_i‖ ≤ zero_row_tol · maxₖ ‖L⁻¹a_k‖` are treated as zero rows
    /// (default 1e-13).
    pub zero_row_tol: f64,
    /// Fraction of rows needing an exact evaluation in one feasibility check above which the
    /// next check is a full pass that moves the screening reference point (default 0.25).
    pub refresh_fraction: f64,
    /// Start each call from the previous call's working set (default `true`).
    pub warm_start: bool,
    /// Build the screening subspace (tier 2 of the feasibility check, see
    /// [`NativeSolver::screening_rank`]) at set-up (default `false`). It costs two `m n²`
    /// products and an `n × n` eigendecomposition at set-up and `O(p)` per uncertain row per
    /// check; measured on the MPC replay of `benches/mpc_step.rs` it no longer pays for itself
    /// (docs/performance.md), so it is off unless asked for.
    pub subspace_screening: bool,
    /// Relative residual that fixes the rank `p` of the screening subspace: the smallest `p`
    /// with `‖m_i (I − V_p V_pᵀ)‖ ≤ screen_tol · ‖m_i‖` for 90 % of the rows, at most `n/2`
    /// (default 0.05; used only with [`NativeSettings::subspace_screening`]).
    pub screen_tol: f64,
}

impl Default for NativeSettings {
    fn default() -> Self {
        Self {
            max_iterations: 10_000,
            primal_tol: 1e-9,
            dual_tol: 1e-12,
            singular_tol: 1e-12,
            zero_row_tol: 1e-13,
            refresh_fraction: 0.25,
            warm_start: true,
            subspace_screening: false,
            screen_tol: 0.05,
        }
    }
}

impl NativeSettings {
    /// Sets [`NativeSettings::max_iterations`].
    pub fn max_iterations(mut self, v: usize) -> Self {
        self.max_iterations = v;
        self
    }
    /// Sets [`NativeSettings::primal_tol`].
    pub fn primal_tol(mut self, v: f64) -> Self {
        self.primal_tol = v;
        self
    }
    /// Sets [`NativeSettings::dual_tol`].
    pub fn dual_tol(mut self, v: f64) -> Self {
        self.dual_tol = v;
        self
    }
    /// Sets [`NativeSettings::singular_tol`].
    pub fn singular_tol(mut self, v: f64) -> Self {
        self.singular_tol = v;
        self
    }
    /// Sets [`NativeSettings::zero_row_tol`].
    pub fn zero_row_tol(mut self, v: f64) -> Self {
        self.zero_row_tol = v;
        self
    }
    /// Sets [`NativeSettings::refresh_fraction`].
    pub fn refresh_fraction(mut self, v: f64) -> Self {
        self.refresh_fraction = v;
        self
    }
    /// Sets [`NativeSettings::subspace_screening`].
    pub fn subspace_screening(mut self, v: bool) -> Self {
        self.subspace_screening = v;
        self
    }
    /// Sets [`NativeSettings::screen_tol`].
    pub fn screen_tol(mut self, v: f64) -> Self {
        self.screen_tol = v;
        self
    }
    /// Sets [`NativeSettings::warm_start`].
    pub fn warm_start(mut self, v: bool) -> Self {
        self.warm_start = v;
        self
    }

    fn validate(&self) -> Result<(), MpcError> {
        let bad = |name: &str, reason: String| {
            Err(MpcError::InvalidSetting {
                name: name.into(),
                reason,
            })
        };
        if self.max_iterations == 0 {
            return bad("max_iterations", "must be ≥ 1".into());
        }
        for (name, v) in [
            ("primal_tol", self.primal_tol),
            ("dual_tol", self.dual_tol),
            ("singular_tol", self.singular_tol),
            ("zero_row_tol", self.zero_row_tol),
            ("screen_tol", self.screen_tol),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, format!("must be finite and ≥ 0, got {v}"));
            }
        }
        if !(self.refresh_fraction > 0.0 && self.refresh_fraction <= 1.0) {
            return bad(
                "refresh_fraction",
                format!("must be in (0, 1], got {}", self.refresh_fraction),
            );
        }
        Ok(())
    }
}

/// Sign of a side: `+1` upper, `−1` lower, `0` equality.
#[inline]
fn sigma(side: Side) -> f64 {
    match side {
        Side::Upper => 1.0,
        Side::Lower => -1.0,
        Side::Equality => 0.0,
    }
}

/// The screening subspace of `M` (see [`NativeSolver::most_violated`]): the leading
/// eigenvectors of `MᵀM`, with the smallest rank whose row residuals are below `screen_tol`
/// relative to the row norms for 90 % of the rows (at most `n/2`). Returns
/// `(p, V_p (p×n), P = M V_p (m×p), ρ)`; `p = 0` when the eigendecomposition fails.
fn screening_subspace(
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

/// Rows per chunk of [`RowBounds`] (a multiple of every SIMD width pulp dispatches to).
pub(crate) const CHUNK: usize = 8;

/// Where a solve reads its bounds `lo ≤ M y ≤ hi`, chunk by chunk of [`CHUNK`] rows.
///
/// Plain slices ([`ExactRows`]) are exact everywhere. A lazy source (the parametric fast path
/// of [`crate::Mpc`], see `parametric.rs`) computes a chunk's exact bounds only when the solver
/// asks ([`RowBounds::ensure`]); for a chunk it has not computed it offers bounds on the safe
/// side of the exact ones ([`Drift`]), with which tier 1 of the feasibility check can certify
/// rows: a row certified with them is certified with the exact bounds (the same test on
/// tighter operands; rounding is monotone), and every other row gets its exact bounds and the
/// unchanged tests. The solver therefore decides exactly as with exact bounds everywhere.
pub(crate) trait RowBounds {
    /// Lower bounds (exact on fresh chunks).
    fn lo(&self) -> &[f64];
    /// Upper bounds (exact on fresh chunks).
    fn hi(&self) -> &[f64];
    /// Whether chunk `c` holds its exact bounds.
    fn fresh(&self, c: usize) -> bool;
    /// Makes chunk `c` exact.
    fn ensure(&mut self, c: usize);
    /// Safe-side bounds of the chunks that are not fresh (`None`: every chunk is fresh).
    fn drift(&self) -> Option<Drift<'_>>;
    /// `chunks` chunks were made exact because their safe-side bounds did not certify them.
    fn missed(&mut self, chunks: usize);
}

/// Safe-side bounds of the stale chunks of a [`RowBounds`]: with
/// `d_i = kap_i·scale + mag_i`, `lo_i ≤ lo_ref_i + d_i` and `hi_i ≥ hi_ref_i − d_i` hold for
/// the floating-point exact bounds (`lo_i`, `hi_i`), and so do the floating-point values of
/// the right-hand sides.
pub(crate) struct Drift<'a> {
    pub(crate) lo_ref: &'a [f64],
    pub(crate) hi_ref: &'a [f64],
    pub(crate) kap: &'a [f64],
    pub(crate) mag: &'a [f64],
    pub(crate) scale: f64,
    /// Chunk `c` is fresh iff `stamp[c] == step`.
    pub(crate) stamp: &'a [u64],
    pub(crate) step: u64,
    /// Changes whenever `lo_ref`, `hi_ref`, `kap` or `mag` change (the solver's group bounds,
    /// [`Group`], are rebuilt then).
    pub(crate) version: u64,
}

/// Rows per group of the group test of [`NativeSolver::most_violated_impl`] (a multiple of
/// [`CHUNK`]).
const GROUP: usize = 4 * CHUNK;

/// What tier 1 needs to certify a whole group of [`GROUP`] rows with the safe-side bounds of a
/// [`Drift`], from a few numbers (see [`NativeSolver::most_violated_impl`]): over the rows with
/// a finite side, the least slacks `su = min(hi_ref − mag − c_ref)`, `sl = min(c_ref − lo_ref
/// − mag)`, `zu = min(hi_ref − mag)`, `zl = min(−lo_ref − mag)` (`+∞` if no row has that
/// side), the largest `‖m_i‖` and `kap_i`, and a rounding margin `e`.
#[derive(Clone, Copy, Debug, Default)]
struct Group {
    su: f64,
    sl: f64,
    zu: f64,
    zl: f64,
    nrm: f64,
    kap: f64,
    e: f64,
}

/// Bounds given as slices: exact everywhere.
pub(crate) struct ExactRows<'a> {
    pub(crate) lo: &'a [f64],
    pub(crate) hi: &'a [f64],
}

impl RowBounds for ExactRows<'_> {
    #[inline(always)]
    fn lo(&self) -> &[f64] {
        self.lo
    }
    #[inline(always)]
    fn hi(&self) -> &[f64] {
        self.hi
    }
    #[inline(always)]
    fn fresh(&self, _c: usize) -> bool {
        true
    }
    #[inline(always)]
    fn ensure(&mut self, _c: usize) {}
    #[inline(always)]
    fn drift(&self) -> Option<Drift<'_>> {
        None
    }
    #[inline(always)]
    fn missed(&mut self, _chunks: usize) {}
}

/// Whether tier 1 of the feasibility check leaves some row of the [`CHUNK`] rows at `c_ref`,
/// `nrm` uncertain, with the bounds `hi + tol`, `lo − tol` given as `h`, `l` (the scalar test
/// of [`NativeSolver::most_violated_impl`], both references, a vector at a time: the same IEEE
/// sums and products; `>`/`<` stand for `!(<=)`/`!(>=)` since no operand is NaN).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn chunk_uncertain<S: faer::traits::pulp::Simd>(
    simd: S,
    c_ref: &[S::f64s],
    nrm: &[S::f64s],
    h: &[S::f64s],
    l: &[S::f64s],
    r: f64,
    r0: f64,
) -> bool {
    let (vr, vr0) = (simd.splat_f64s(r), simd.splat_f64s(r0));
    let mut any = simd.splat_f64s(0.0);
    let one = simd.splat_f64s(1.0);
    for (((c, nr), h), l) in c_ref.iter().zip(nrm).zip(h).zip(l) {
        let (rn, rn0) = (simd.mul_f64s(vr, *nr), simd.mul_f64s(vr0, *nr));
        let fail_ref = simd.or_m64s(
            simd.greater_than_f64s(simd.add_f64s(*c, rn), *h),
            simd.less_than_f64s(simd.sub_f64s(*c, rn), *l),
        );
        let fail_zero = simd.or_m64s(
            simd.greater_than_f64s(rn0, *h),
            simd.less_than_f64s(simd.neg_f64s(rn0), *l),
        );
        any = simd.select_f64s(simd.and_m64s(fail_ref, fail_zero), one, any);
    }
    faer::traits::pulp::bytemuck::cast_slice::<S::f64s, f64>(std::slice::from_ref(&any))
        .iter()
        .any(|&v| v != 0.0)
}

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

    /// Removes working-set position `p` (factor and bookkeeping).
    fn ws_remove(&mut self, p: usize) {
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
    fn primal_from_lambda(&mut self) {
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

    /// Most violated row at `w` (scaled by `1/‖m_i‖`), skipping rows certified feasible.
    /// Returns `(row, side, direction)`.
    ///
    /// Three tiers: (1) `‖m_i‖ r ≤ slack_i` certifies a row for free; (2) with
    /// `δ = w − w_ref = V_p α + δ⊥`, the value lies in `c_i + P_i α ± ρ_i ‖δ⊥‖` (p flops);
    /// (3) otherwise `m_iᵀ w` is computed (n flops). Many tier-3 rows move the reference.
    fn most_violated<B: RowBounds>(&mut self, b: &mut B) -> Option<(usize, Side, f64)> {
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
        let n = self.n;
        let p = self.sp;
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
        // The tier-2 projection α = V_p δ (O(p n)) is computed lazily, at the first row that
        // tier 1 does not certify: steps whose iterate did not move never need it.
        let mut eperp = 0.0;
        let mut alpha_ready = false;
        self.stats.checks += 1;
        let full = self.full_next;
        if full {
            // Full pass: every row exactly, and the reference moves to w.
            self.full_next = false;
            self.w_ref.copy_from_slice(&self.w);
            self.stats.refreshes += 1;
            self.c_version += 1;
        }
        let mut best = 0.0;
        let mut pick = None;
        let mut exact = 0usize;
        // The rows go in chunks of [`CHUNK`]. Outside a full pass a whole chunk is first put
        // through tier 1 at once (both references), and skipped when tier 1 certifies every
        // row of it: that is the common case, and the per-row tests below would skip each of
        // them too. A chunk whose bounds are not computed yet (lazy bounds, see `RowBounds`)
        // is tested with its safe-side bounds first; if they leave a row uncertain, its exact
        // bounds are computed and the chunk is tested again. A chunk with any uncertain row
        // (or in the working set: the vector test does not look at `in_ws`) goes row by row
        // through the tests below, which decide exactly as before.
        let m = self.m;
        let nv = CHUNK / S::F64_LANES;
        let (nfull, nch) = (m / CHUNK, m.div_ceil(CHUNK));
        let vtol = simd.splat_f64s(tol);
        let zero = simd.splat_f64s(0.0);
        // Pass 1: the chunks that tier 1 does not certify as a whole (all of them in a full
        // pass), in order. Outside a full pass the tier-1 decisions of a chunk do not depend on
        // what the per-row tests of another do (they change neither `c_ref` nor `r`, and making
        // a chunk exact changes no other chunk), so testing them all first decides as testing
        // them one after the other.
        let mut pending = std::mem::take(&mut self.pending);
        pending.clear();
        if full {
            pending.extend(0..nch);
        } else {
            let rows = nfull * CHUNK;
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
            // The group test: with `t = r·max‖m_i‖ + scale·max kap_i` (and `t0` likewise with
            // r0), every row of a group passes tier 1 with its safe-side bounds when
            // `t + e + 1e-12·t ≤ su + tol` and `≤ sl + tol` (the test at w_ref), or the same
            // with `t0`, `zu`, `zl` (the test at 0): each row's own slack is at least the
            // group's least one and its `‖m_i‖ r + kap_i·scale` at most `t`, and the margin
            // `e = 1e-12·max(|c_ref| + |lo_ref| + |hi_ref| + mag, tol)` (finite sides) plus
            // `1e-12·t` exceeds, by more than 10², the rounding of the group bounds, of this
            // test and of the per-row test. Such a row would be certified by the chunk test
            // with its safe-side bounds, hence by the exact test: the group is skipped.
            let groups = match &drift {
                Some(_) => nfull * CHUNK / GROUP,
                None => 0,
            };
            if groups > 0 {
                let d = b.drift().expect("drift");
                if self.groups_key != Some((d.version, self.c_version)) {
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
                            let (c, hr, lr, mg) =
                                (self.c_ref[i], d.hi_ref[i], d.lo_ref[i], d.mag[i]);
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
            }
            let scale = b.drift().map_or(0.0, |d| d.scale);
            let (mut h, mut l) = ([zero; CHUNK], [zero; CHUNK]);
            let mut ch = 0;
            while ch < nfull {
                if ch % (GROUP / CHUNK) == 0 && ch / (GROUP / CHUNK) < groups {
                    let q = &self.groups[ch / (GROUP / CHUNK)];
                    let t = r * q.nrm + scale * q.kap;
                    let t0 = r0 * q.nrm + scale * q.kap;
                    let (a, a0) = (t + q.e + 1e-12 * t, t0 + q.e + 1e-12 * t0);
                    if (a <= q.su + tol && a <= q.sl + tol)
                        || (a0 <= q.zu + tol && a0 <= q.zl + tol)
                    {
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
        // Pass 2: a stale chunk its safe-side bounds left uncertain is made exact and tested
        // again; the rest go row by row.
        let mut misses = 0usize;
        for &ch in &pending {
            let i0 = ch * CHUNK;
            let end = (i0 + CHUNK).min(m);
            let stale = !b.fresh(ch);
            b.ensure(ch);
            if stale && !full && end - i0 == CHUNK {
                misses += 1;
                let (c_v, _) = S::as_simd_f64s(&self.c_ref[i0..end]);
                let (n_v, _) = S::as_simd_f64s(&self.nrm_screen[i0..end]);
                let (hx, _) = S::as_simd_f64s(&b.hi()[i0..end]);
                let (lx, _) = S::as_simd_f64s(&b.lo()[i0..end]);
                let (mut h, mut l) = ([zero; CHUNK], [zero; CHUNK]);
                for k in 0..nv {
                    h[k] = simd.add_f64s(hx[k], vtol);
                    l[k] = simd.sub_f64s(lx[k], vtol);
                }
                if !chunk_uncertain(simd, c_v, n_v, &h[..nv], &l[..nv], r, r0) {
                    continue;
                }
            }
            let (lo, hi) = (b.lo(), b.hi());
            for i in i0..end {
                if full {
                    if self.zero_row[i] {
                        continue;
                    }
                } else if self.in_ws[i] || {
                    // Tier 1: |m_iᵀw − c_i| ≤ ‖m_i‖ r, so the row holds if its slack at w_ref
                    // exceeds ‖m_i‖ r.
                    let (c, rn) = (self.c_ref[i], r * self.nrm_screen[i]);
                    let rn0 = r0 * self.nrm_screen[i];
                    (c + rn <= hi[i] + tol && c - rn >= lo[i] - tol)
                        || (rn0 <= hi[i] + tol && -rn0 >= lo[i] - tol)
                } {
                    continue;
                } else if p > 0 {
                    if !alpha_ready {
                        alpha_ready = true;
                        for k in 0..p {
                            self.alpha[k] = dot(&self.vp[k * n..(k + 1) * n], &self.delta);
                        }
                        // ‖δ⊥‖² = ‖δ‖² − ‖α‖² (the rows of V_p are orthonormal): O(p) instead of
                        // the O(n p) of forming δ⊥. The margin covers the cancellation (≈ 1e-16 ‖δ‖²)
                        // and the orthogonality error of the eigenvectors (≈ 1e-14), so `eperp`
                        // stays an upper bound.
                        let a2 = dot(&self.alpha[..p], &self.alpha[..p]);
                        let e2 = (r2 - a2).max(0.0) + 1e-12 * r2;
                        eperp = e2.sqrt() * (1.0 + 1e-12);
                    }
                    let est = self.c_ref[i] + dot(&self.pp[i * p..(i + 1) * p], &self.alpha[..p]);
                    let rad = self.rho[i] * eperp;
                    if est + rad <= hi[i] + tol && est - rad >= lo[i] - tol {
                        continue;
                    }
                }
                exact += 1;
                let val = dot(&self.mm[i * n..(i + 1) * n], &self.w);
                if full {
                    self.c_ref[i] = val;
                    if self.in_ws[i] {
                        continue;
                    }
                }
                let up = val - hi[i];
                let dn = lo[i] - val;

                if up > tol {
                    let s = up * self.inv_nrm[i];
                    if s > best {
                        best = s;
                        let side = if lo[i] == hi[i] {
                            Side::Equality
                        } else {
                            Side::Upper
                        };
                        pick = Some((i, side, 1.0));
                    }
                } else if dn > tol {
                    let s = dn * self.inv_nrm[i];
                    if s > best {
                        best = s;
                        let side = if lo[i] == hi[i] {
                            Side::Equality
                        } else {
                            Side::Lower
                        };
                        pick = Some((i, side, -1.0));
                    }
                }
            }
        }
        self.pending = pending;
        b.missed(misses);
        self.stats.rows_evaluated += exact;
        if !full && exact as f64 > self.settings.refresh_fraction * self.m as f64 {
            // The reference is stale: the next check is a full pass that moves it.
            self.full_next = true;
        }
        pick
    }

    /// Prepares the warm working set for new bounds: fixes sides, drops rows whose bound is gone,
    /// recomputes `e_i = m_iᵀ w₀` and `b_i`, sets `λ = 0`.
    fn prepare_warm<B: RowBounds>(&mut self, b: &mut B) {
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
    fn iterate<B: RowBounds>(&mut self, b: &mut B) -> (Exit, usize) {
        let max_it = self.settings.max_iterations;
        let dual_tol = self.settings.dual_tol;
        let mut it = 0usize;
        loop {
            // λ* for the current working set.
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
            if block != usize::MAX {
                let alpha = alpha.clamp(0.0, 1.0);
                for p in 0..k {
                    self.lam[p] += alpha * (self.lam_star[p] - self.lam[p]);
                }
                self.lam[block] = 0.0;
                self.ws_remove(block);
                it += 1;
                if it >= max_it {
                    self.primal_from_lambda();
                    return (Exit::Limit, it);
                }
                continue;
            }
            self.lam[..k].copy_from_slice(&self.lam_star[..k]);
            self.primal_from_lambda();
            let Some((j, side, dir)) = self.most_violated(b) else {
                return (Exit::Optimal, it);
            };
            // (j went through the exact per-row test: its chunk is exact.)
            b.ensure(j / CHUNK);
            let (lo, hi) = (b.lo(), b.hi());
            // Add j; on singularity follow the dual ray until a row blocks.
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
                    self.ws_b
                        .push(if side == Side::Lower { lo[j] } else { hi[j] });
                    break;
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
                    return (Exit::Infeasible, it);
                }
                for p in 0..k {
                    self.lam[p] -= dir * t * kv[p];
                }
                lam_j += dir * t;
                self.lam[block] = 0.0;
                self.scratch = kv;
                self.ws_remove(block);
                it += 1;
                if it >= max_it {
                    self.primal_from_lambda();
                    return (Exit::Limit, it);
                }
            }
            it += 1;
            if it >= max_it {
                self.primal_from_lambda();
                return (Exit::Limit, it);
            }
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

    fn clear_working_set(&mut self) {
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

    /// [`NativeSolver::augmented`]: the factor and `M` rows are reused.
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

#[cfg(test)]
mod tests {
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
}
