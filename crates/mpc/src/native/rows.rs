//! Where a solve reads its row bounds ([`RowBounds`]), chunk by chunk, and the vector test of
//! tier 1 on one chunk.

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
pub(super) const GROUP: usize = 4 * CHUNK;

/// What tier 1 needs to certify a whole group of [`GROUP`] rows with the safe-side bounds of a
/// [`Drift`], from a few numbers (see [`NativeSolver::most_violated_impl`]): over the rows with
/// a finite side, the least slacks `su = min(hi_ref − mag − c_ref)`, `sl = min(c_ref − lo_ref
/// − mag)`, `zu = min(hi_ref − mag)`, `zl = min(−lo_ref − mag)` (`+∞` if no row has that
/// side), the largest `‖m_i‖` and `kap_i`, and a rounding margin `e`.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Group {
    pub(super) su: f64,
    pub(super) sl: f64,
    pub(super) zu: f64,
    pub(super) zl: f64,
    pub(super) nrm: f64,
    pub(super) kap: f64,
    pub(super) e: f64,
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
pub(super) fn chunk_uncertain<S: faer::traits::pulp::Simd>(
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
