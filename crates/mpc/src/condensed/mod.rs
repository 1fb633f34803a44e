//! The condensed Δu formulation (paper eq. 7–14, docs/model.md §3 and §5).
//!
//! See the crate documentation for the mathematics. [`Condensed`] is built once per horizon
//! `(Np, Nc)`; [`Condensed::fill`] then turns `(x0, u_prev, reference)` into the QP data
//! `(g, lo, hi)` of one control step, in preallocated buffers and without allocating.

mod build;
mod soft;
mod types;

pub use soft::{SoftPenalty, SoftProblem};
pub use types::{Bounds, RateSum, Reference, RowLayout, Weights};
use types::{check_bound_pair, check_weights};

use crate::error::MpcError;
use crate::plant::{check_len, check_vec};
use faer::{Mat, MatRef};
use std::sync::{Arc, OnceLock};

/// The condensed QP of one horizon `(Np, Nc)`: `min ½ΔUᵀHΔU + gᵀΔU s.t. lo ≤ AΔU ≤ hi`.
///
/// Everything that does not change from step to step is precomputed here: the step-response
/// blocks `S_t`, `H`, `A`, and the small affine maps that give `g`, `lo` and `hi` from
/// `(x0, u_prev, reference)`.
///
/// The part that does not depend on the [`Weights`] (the prediction `Φ_i`, `S_t`, the
/// constraint matrix `A` and the output-row offsets) is held behind an [`Arc`]: a clone, and a
/// problem re-weighted with [`Condensed::with_weights`], share it instead of copying it.
#[derive(Clone, Debug)]
pub struct Condensed {
    nx: usize,
    nu: usize,
    ny: usize,
    np: usize,
    nc: usize,
    weights: Weights,
    /// The weight-independent data, shared by re-weighted copies.
    fixed: Arc<Fixed>,
    h: Mat<f64>,
    /// `g = Kg [x0; u_prev; r]`, column-major `n × (nx+nu+ny)`.
    kg: Vec<f64>,
}

/// What a [`Condensed`] problem holds that does not depend on the weights.
#[derive(Debug)]
struct Fixed {
    bounds: Bounds,
    layout: RowLayout,
    /// `S_t = D + Σ_{s<t} C A^s B` for `t = 0..=Np`, each `ny×nu` row-major.
    step_resp: Vec<f64>,
    /// The same per output channel and in reverse time, for the trajectory term of
    /// [`Condensed::fill`]: `S_{Np−j}[c, b]` at `(c·(Np+1) + j)·nu + b`, so that the moves
    /// `l = 0, 1, …` of one reference sample `i` read `S_{i−l}[c, :]` contiguously.
    step_resp_rev: Vec<f64>,
    /// `Φ_i = C A^i` for `i = 1..=Np`, each `ny×nx` row-major.
    phi: Vec<f64>,
    /// The plant's `A` (`nx×nx`) and `C` (`ny×nx`), row-major (for the weight basis).
    am: Vec<f64>,
    cm: Vec<f64>,
    a: Mat<f64>,
    /// Output-row offsets `Ko [x0; u_prev]`, column-major `n_out × (nx+nu)`.
    ko: Vec<f64>,
    y_lo_rows: Vec<f64>,
    y_hi_rows: Vec<f64>,
    /// The per-channel pieces of `H` and `Kg` ([`WeightBasis`]), built by the first
    /// [`Condensed::with_weights`].
    basis: OnceLock<WeightBasis>,
}

/// `H` and the gradient maps split by weight (see [`Condensed::with_weights`]): everything
/// they contain is linear in `q_c` (one unweighted piece per output channel `c`), in `s` and in
/// `r`, so a new set of weights costs weighted sums of these instead of a pass over the
/// horizon.
#[derive(Debug)]
struct WeightBasis {
    /// `W_c(l, l') = Σ_i S_{i−l}[c,:]ᵀ S_{i−l'}[c,:]` (the block `(l, l')` of `G_cᵀG_c`, `G_c`
    /// the `Np` rows of `G` of output `c`) for `l ≤ l'`: entry `(i, j)` of block `(l, l')` of
    /// channel `c` at `((tri(l, l')·nu + i)·nu + j)·ny + c`.
    w: Vec<f64>,
    /// `Z_c(l) = Σ_i S_{i−l}[c,:]ᵀ Φ_i[c,:]` (`nu×nx`, the `x0` column block of `Kg` per unit
    /// `q_c`, halved): entry `(i, j)` of move `l` of channel `c` at `((l·nu + i)·nx + j)·ny + c`.
    z: Vec<f64>,
    /// `Σ_t S_t` over `t = max(1−l, 0)..=Np−l` (`ny×nu` row-major) per move `l` (for `K_r`).
    kr: Vec<f64>,
}

/// Index of block `(l, l')`, `l ≤ l' < nc`, in row-major upper-triangular order.
fn tri(nc: usize, l: usize, lp: usize) -> usize {
    debug_assert!(l <= lp && lp < nc);
    l * (2 * nc - l + 1) / 2 + (lp - l)
}

impl Condensed {
    /// Whether `self` and `other` share their weight-independent data (prediction, `A`,
    /// bounds): true for a clone and for problems obtained from one another by
    /// [`Condensed::with_weights`].
    pub fn shares_prediction_with(&self, other: &Condensed) -> bool {
        Arc::ptr_eq(&self.fixed, &other.fixed)
    }

    /// Number of states.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Number of inputs.
    pub fn nu(&self) -> usize {
        self.nu
    }
    /// Number of outputs.
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Prediction horizon `Np`.
    pub fn np(&self) -> usize {
        self.np
    }
    /// Control horizon `Nc`.
    pub fn nc(&self) -> usize {
        self.nc
    }
    /// Number of QP variables `Nc·nu`.
    pub fn num_variables(&self) -> usize {
        self.nc * self.nu
    }
    /// Number of constraint rows of `A`.
    pub fn num_constraints(&self) -> usize {
        self.fixed.a.nrows()
    }
    /// The weights the problem was built with.
    pub fn weights(&self) -> &Weights {
        &self.weights
    }
    /// The bounds the problem was built with.
    pub fn bounds(&self) -> &Bounds {
        &self.fixed.bounds
    }
    /// Which rows of `A` hold which constraints.
    pub fn layout(&self) -> &RowLayout {
        &self.fixed.layout
    }
    /// The Hessian `H = 2(GᵀQG + R + TᵀST)` (eq. 13).
    pub fn h(&self) -> MatRef<'_, f64> {
        self.h.as_ref()
    }
    /// The constraint matrix `A` (eq. 14 as two-sided rows).
    pub fn a(&self) -> MatRef<'_, f64> {
        self.fixed.a.as_ref()
    }
    /// Step-response block `S_t = D + Σ_{s<t} C A^s B` (`ny×nu`, row-major), `t = 0..=Np`.
    /// Block `(i, l)` of `G` (eq. 9.b with the feed-through) is `S_{i−l}`.
    pub fn step_response(&self, t: usize) -> Option<&[f64]> {
        let b = self.ny * self.nu;
        self.fixed.step_resp.get(t * b..(t + 1) * b)
    }

    /// The dense prediction matrix `G` (`Np·ny × Nc·nu`, eq. 8–9). Allocates; for analysis and
    /// tests, not used on the step path.
    pub fn prediction_matrix(&self) -> Mat<f64> {
        let (ny, nu) = (self.ny, self.nu);
        Mat::from_fn(self.np * ny, self.nc * nu, |r, col| {
            let (i, c) = (r / ny + 1, r % ny);
            let (l, b) = (col / nu, col % nu);
            if l > i {
                0.0
            } else {
                self.fixed.step_resp[(i - l) * ny * nu + c * nu + b]
            }
        })
    }

    /// Free response `f = Φ x0 + Ψ u_prev` (length `Np·ny`): the predicted outputs
    /// `y(k+1..k+Np)` for `ΔU = 0` (eq. 9.a with the feed-through).
    ///
    /// # Errors
    /// Wrong lengths or non-finite inputs.
    pub fn free_response(&self, x0: &[f64], u_prev: &[f64], f: &mut [f64]) -> Result<(), MpcError> {
        check_vec("x0", x0, self.nx)?;
        check_vec("u_prev", u_prev, self.nu)?;
        check_len("f", f.len(), self.np * self.ny)?;
        let (nx, nu, ny) = (self.nx, self.nu, self.ny);
        for i in 1..=self.np {
            let ph = &self.fixed.phi[(i - 1) * ny * nx..i * ny * nx];
            let s = &self.fixed.step_resp[i * ny * nu..(i + 1) * ny * nu];
            for c in 0..ny {
                let mut v = 0.0;
                for j in 0..nx {
                    v += ph[c * nx + j] * x0[j];
                }
                for b in 0..nu {
                    v += s[c * nu + b] * u_prev[b];
                }
                f[(i - 1) * ny + c] = v;
            }
        }
        Ok(())
    }

    /// Predicted outputs `Y = f + G ΔU` (eq. 8), `y(k+i) = C x(k+i) + D u(k+i)` for `i = 1..Np`,
    /// written into `y` (length `Np·ny`, step-major). Uses the Toeplitz structure; allocates
    /// nothing.
    ///
    /// # Errors
    /// Wrong lengths or non-finite inputs.
    pub fn predict(
        &self,
        x0: &[f64],
        u_prev: &[f64],
        du: &[f64],
        y: &mut [f64],
    ) -> Result<(), MpcError> {
        check_vec("dU", du, self.num_variables())?;
        self.free_response(x0, u_prev, y)?;
        let (nu, ny) = (self.nu, self.ny);
        for i in 1..=self.np {
            for l in 0..self.nc.min(i + 1) {
                let s = &self.fixed.step_resp[(i - l) * ny * nu..(i - l + 1) * ny * nu];
                for c in 0..ny {
                    let mut v = 0.0;
                    for b in 0..nu {
                        v += s[c * nu + b] * du[l * nu + b];
                    }
                    y[(i - 1) * ny + c] += v;
                }
            }
        }
        Ok(())
    }

    /// Validates a reference against the problem's dimensions.
    fn check_reference(&self, reference: &Reference<'_>) -> Result<(), MpcError> {
        match reference {
            Reference::Constant(r) => check_vec("reference (constant)", r, self.ny),
            Reference::Trajectory(r) => check_vec("reference (trajectory)", r, self.np * self.ny),
        }
    }

    /// Fills the QP data of one step: `g` (length `Nc·nu`, eq. 13) and the two-sided bounds
    /// `lo`, `hi` (length [`Condensed::num_constraints`], eq. 14) from the current state `x0`,
    /// the previously applied input `u_prev` and the reference. Allocates nothing.
    ///
    /// # Errors
    /// [`MpcError::Dimension`] / [`MpcError::NonFinite`] for wrong lengths or NaN/∞ data.
    pub fn fill(
        &self,
        x0: &[f64],
        u_prev: &[f64],
        reference: Reference<'_>,
        g: &mut [f64],
        lo: &mut [f64],
        hi: &mut [f64],
    ) -> Result<(), MpcError> {
        let (nx, nu, n) = (self.nx, self.nu, self.num_variables());
        check_vec("x0", x0, nx)?;
        check_vec("u_prev", u_prev, nu)?;
        self.check_reference(&reference)?;
        check_len("g", g.len(), n)?;
        let m = self.num_constraints();
        check_len("lo", lo.len(), m)?;
        check_len("hi", hi.len(), m)?;

        self.fill_gradient(x0, u_prev, reference, g);
        self.fill_bounds(x0, u_prev, lo, hi);
        Ok(())
    }

    /// `g = Kx x0 + Ku u_prev + (Kr r | trajectory term)` ([`Condensed::fill`], data checked).
    #[inline]
    fn fill_gradient(&self, x0: &[f64], u_prev: &[f64], reference: Reference<'_>, g: &mut [f64]) {
        let (nx, nu, ny, n) = (self.nx, self.nu, self.ny, self.num_variables());
        // g = Kx x0 + Ku u_prev + (Kr r | trajectory term)
        g.fill(0.0);
        for j in 0..nx {
            axpy(g, &self.kg[j * n..(j + 1) * n], x0[j]);
        }
        for b in 0..nu {
            axpy(g, &self.kg[(nx + b) * n..(nx + b + 1) * n], u_prev[b]);
        }
        match reference {
            Reference::Constant(r) => {
                for c in 0..ny {
                    axpy(g, &self.kg[(nx + nu + c) * n..(nx + nu + c + 1) * n], r[c]);
                }
            }
            Reference::Trajectory(r) => {
                // −2 Σ_i S_{i−l}ᵀ Q r_i, over the pairs i ≥ max(l, 1). Each g[l·nu + b] receives
                // its terms in the order (i, c), as a loop over l outside would give; terms
                // with Q_c r_{i,c} = 0 (outputs without a weight or with a zero reference, e.g.
                // the platform's washout targets) are skipped: they add exactly zero.
                let (q, np) = (&self.weights.q, self.np);
                let rev = &self.fixed.step_resp_rev;
                for i in 1..=np {
                    let ri = &r[(i - 1) * ny..i * ny];
                    let len = self.nc.min(i + 1) * nu;
                    for c in 0..ny {
                        let qr = -2.0 * q[c] * ri[c];
                        if qr == 0.0 {
                            continue;
                        }
                        // S_{i−l}[c, :] for l = 0..len/nu, one after the other.
                        let s = &rev[(c * (np + 1) + np - i) * nu..][..len];
                        for (gb, sb) in g[..len].iter_mut().zip(s) {
                            *gb += sb * qr;
                        }
                    }
                }
            }
        }
    }

    /// The bounds of the Δu, u and output rows ([`Condensed::fill`], data checked).
    #[inline]
    fn fill_bounds(&self, x0: &[f64], u_prev: &[f64], lo: &mut [f64], hi: &mut [f64]) {
        let (nx, nu) = (self.nx, self.nu);
        // Δu rows: constant bounds.
        let lay = &self.fixed.layout;
        let ndu = lay.du_channels.len();
        let mut row = 0;
        for _ in 0..self.nc {
            for &ch in &lay.du_channels {
                lo[row] = self.fixed.bounds.du_min[ch];
                hi[row] = self.fixed.bounds.du_max[ch];
                row += 1;
            }
        }
        debug_assert_eq!(row, self.nc * ndu);
        // rate-sum rows: constant bounds.
        for _ in 0..self.nc {
            for sum in &self.fixed.bounds.du_sums {
                lo[row] = sum.min;
                hi[row] = sum.max;
                row += 1;
            }
        }
        // u rows: u_min − u_prev ≤ Σ_{l≤j} Δu_l ≤ u_max − u_prev.
        for _ in 0..self.nc {
            for &ch in &lay.u_channels {
                lo[row] = self.fixed.bounds.u_min[ch] - u_prev[ch];
                hi[row] = self.fixed.bounds.u_max[ch] - u_prev[ch];
                row += 1;
            }
        }
        // output rows: y_min − (Φ_i x0 + S_i u_prev) ≤ (GΔU)_row ≤ y_max − (…)
        let n_out = self.fixed.y_lo_rows.len();
        let (lo_y, hi_y) = (&mut lo[row..], &mut hi[row..]);
        lo_y.fill(0.0);
        for j in 0..nx {
            axpy(lo_y, &self.fixed.ko[j * n_out..(j + 1) * n_out], -x0[j]);
        }
        for b in 0..nu {
            axpy(
                lo_y,
                &self.fixed.ko[(nx + b) * n_out..(nx + b + 1) * n_out],
                -u_prev[b],
            );
        }
        for r in 0..n_out {
            let off = lo_y[r];
            hi_y[r] = self.fixed.y_hi_rows[r] + off;
            lo_y[r] = self.fixed.y_lo_rows[r] + off;
        }
    }

    /// Adds the gradient of **input targets** to `g` (as filled by [`Condensed::fill`]).
    ///
    /// With targets `Ū* = [ū*_0; …; ū*_{Nc−1}]` (`target`, length `Nc·nu`, move-major) the
    /// input term of the cost becomes `Σ_j (u_j − ū*_j)ᵀ S (u_j − ū*_j)` instead of
    /// `Σ_j u_jᵀ S u_j` (eq. 10 with the target 0), the same `S` ([`Weights::s`]). With
    /// `U = T ΔU + Ū` (eq. 11) the difference is `−2 ū*ᵀ S (TΔU + Ū) + const`, so `H` is
    /// unchanged and the gradient gains `−2 Tᵀ S Ū*`, a suffix sum over the moves:
    ///
    /// ```text
    /// g[l·nu + i] += −2 s_i Σ_{j = l}^{Nc−1} ū*_{j,i}
    /// ```
    ///
    /// `O(Nc·nu)`, no allocation. Zero targets add exactly zero.
    ///
    /// # Errors
    /// [`MpcError::Dimension`] / [`MpcError::NonFinite`] for a target or `g` of the wrong length
    /// or a non-finite target.
    pub fn add_input_target(&self, target: &[f64], g: &mut [f64]) -> Result<(), MpcError> {
        let (nu, nc) = (self.nu, self.nc);
        check_vec("input target", target, nc * nu)?;
        check_len("g", g.len(), nc * nu)?;
        for i in 0..nu {
            let s2 = -2.0 * self.weights.s[i];
            let mut sum = 0.0;
            for l in (0..nc).rev() {
                sum += target[l * nu + i];
                g[l * nu + i] += s2 * sum;
            }
        }
        Ok(())
    }

    /// Builds the softened problem of this horizon (see [`SoftProblem`]).
    ///
    /// # Errors
    /// [`MpcError::InvalidSetting`] for a non-positive or non-finite penalty.
    pub fn soften(&self, penalty: &SoftPenalty) -> Result<SoftProblem, MpcError> {
        SoftProblem::new(self, penalty)
    }
}

/// `dst += alpha · col`.
#[inline(always)]
fn axpy(dst: &mut [f64], col: &[f64], alpha: f64) {
    for (d, c) in dst.iter_mut().zip(col) {
        *d += alpha * c;
    }
}
