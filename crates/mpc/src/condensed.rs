//! The condensed Δu formulation (paper eq. 7–14, docs/model.md §3 and §5).
//!
//! See the crate documentation for the mathematics. [`Condensed`] is built once per horizon
//! `(Np, Nc)`; [`Condensed::fill`] then turns `(x0, u_prev, reference)` into the QP data
//! `(g, lo, hi)` of one control step, in preallocated buffers and without allocating.

use crate::error::MpcError;
use crate::plant::{Plant, check_len, check_vec};
use faer::{Mat, MatRef};
use std::sync::{Arc, OnceLock};

/// Diagonal weights of the cost (paper eq. 10): `Q` on the outputs, `S` on the inputs and `R` on
/// the input increments, one entry per channel, repeated over the horizon.
#[derive(Clone, Debug, PartialEq)]
pub struct Weights {
    /// Output weights, length `ny` (block-diagonal `Q` of eq. 10 repeats it `Np` times).
    pub q: Vec<f64>,
    /// Input weights, length `nu` (`S`, repeated over the `Nc` moves).
    pub s: Vec<f64>,
    /// Input-increment weights, length `nu` (`R`, repeated over the `Nc` moves).
    pub r: Vec<f64>,
}

/// Box bounds of eq. 14, per channel; `±∞` switches a side off.
///
/// Input-increment and input bounds apply to the `Nc` moves (the input is held afterwards, so the
/// held value is the last move's); output bounds apply at each of the `Np` predicted steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    /// Lower bound on `Δu` (length `nu`).
    pub du_min: Vec<f64>,
    /// Upper bound on `Δu` (length `nu`).
    pub du_max: Vec<f64>,
    /// Lower bound on `u` (length `nu`).
    pub u_min: Vec<f64>,
    /// Upper bound on `u` (length `nu`).
    pub u_max: Vec<f64>,
    /// Lower bound on `y` (length `ny`).
    pub y_min: Vec<f64>,
    /// Upper bound on `y` (length `ny`).
    pub y_max: Vec<f64>,
}

impl Bounds {
    /// No bounds at all (every side infinite) for `nu` inputs and `ny` outputs.
    pub fn unbounded(nu: usize, ny: usize) -> Self {
        Self {
            du_min: vec![f64::NEG_INFINITY; nu],
            du_max: vec![f64::INFINITY; nu],
            u_min: vec![f64::NEG_INFINITY; nu],
            u_max: vec![f64::INFINITY; nu],
            y_min: vec![f64::NEG_INFINITY; ny],
            y_max: vec![f64::INFINITY; ny],
        }
    }
}

/// The reference `R_ref` of eq. 10 over the prediction horizon.
#[derive(Clone, Copy, Debug)]
pub enum Reference<'a> {
    /// One output vector (length `ny`) held over all `Np` steps (causal use).
    Constant(&'a [f64]),
    /// A trajectory of `Np` rows, row-major (`Np·ny` values): row `i-1` is the reference for
    /// `y(k+i)`, `i = 1..Np` (preview use). Costs `O(Np·Nc·nu·ny)` per step instead of
    /// `O(Nc·nu·ny)`.
    Trajectory(&'a [f64]),
}

/// How the constraint rows of `A` are laid out (all row ranges are contiguous, in this order).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RowLayout {
    /// Input channels with a finite `Δu` bound; one row per move and channel, move-major.
    pub du_channels: Vec<usize>,
    /// Input channels with a finite `u` bound; one row per move and channel, move-major.
    pub u_channels: Vec<usize>,
    /// Output channels with a finite bound; one row per prediction step `i = 1..Np` and channel,
    /// step-major.
    pub y_channels: Vec<usize>,
}

impl RowLayout {
    /// The rows [`Condensed::new`] builds for `bounds`: one per channel with a finite bound on
    /// either side (`Δu`, `u`, output), per move or prediction step.
    pub fn of(bounds: &Bounds) -> Self {
        RowLayout {
            du_channels: finite_channels(&bounds.du_min, &bounds.du_max),
            u_channels: finite_channels(&bounds.u_min, &bounds.u_max),
            y_channels: finite_channels(&bounds.y_min, &bounds.y_max),
        }
    }
    /// Rows of `A` at horizons `(Np, Nc)`: `Nc·(Δu channels + u channels) + Np·(output
    /// channels)` ([`Condensed::num_constraints`] of the problem built with this layout).
    pub fn rows(&self, np: usize, nc: usize) -> usize {
        nc * (self.du_channels.len() + self.u_channels.len()) + np * self.y_channels.len()
    }
    /// Index of the first input-bound row.
    pub fn u_start(&self, nc: usize) -> usize {
        nc * self.du_channels.len()
    }
    /// Index of the first output-bound row.
    pub fn y_start(&self, nc: usize) -> usize {
        nc * (self.du_channels.len() + self.u_channels.len())
    }
}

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

fn check_weights(what: &str, w: &[f64], len: usize) -> Result<(), MpcError> {
    check_len(what, w.len(), len)?;
    if let Some((index, &value)) = w
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite() || **v < 0.0)
    {
        return Err(MpcError::InvalidWeight {
            what: what.to_string(),
            index,
            value,
        });
    }
    Ok(())
}

fn check_bound_pair(what: &str, lo: &[f64], hi: &[f64], len: usize) -> Result<(), MpcError> {
    check_len(&format!("{what} lower bound"), lo.len(), len)?;
    check_len(&format!("{what} upper bound"), hi.len(), len)?;
    for (i, (&l, &h)) in lo.iter().zip(hi).enumerate() {
        for (v, side) in [(l, "lower"), (h, "upper")] {
            if v.is_nan() {
                return Err(MpcError::NonFinite {
                    what: format!("{what} {side} bound"),
                    index: i,
                    value: v,
                });
            }
        }
        if l == f64::INFINITY || h == f64::NEG_INFINITY || l > h {
            return Err(MpcError::InvertedBounds {
                what: what.to_string(),
                row: i,
                lo: l,
                hi: h,
            });
        }
    }
    Ok(())
}

fn finite_channels(lo: &[f64], hi: &[f64]) -> Vec<usize> {
    // Zipped: bounds of unequal lengths (refused by `Condensed::new`) cannot index out of range.
    lo.iter()
        .zip(hi)
        .enumerate()
        .filter(|(_, (l, h))| l.is_finite() || h.is_finite())
        .map(|(i, _)| i)
        .collect()
}

impl Condensed {
    /// Builds the condensed problem for `plant` over `Np = np` prediction steps and `Nc = nc`
    /// moves.
    ///
    /// Cost: `O(Np·nx²·ny + Nc·Np·nu²·ny + Nc²·nu²)` for the prediction and `H` (the block-Toeplitz
    /// structure of `G` is used, `G` itself is never formed) plus the size of `A`.
    ///
    /// # Errors
    /// [`MpcError::InvalidHorizon`] unless `np ≥ nc ≥ 1`; [`MpcError::Dimension`] for weights or
    /// bounds of the wrong length; [`MpcError::InvalidWeight`] for a negative or non-finite
    /// weight; [`MpcError::NonFinite`] for a NaN bound; [`MpcError::InvertedBounds`] for
    /// `lo > hi` (or `lo = +∞`, `hi = −∞`).
    pub fn new(
        plant: &Plant,
        np: usize,
        nc: usize,
        weights: &Weights,
        bounds: &Bounds,
    ) -> Result<Self, MpcError> {
        if nc == 0 || nc > np {
            return Err(MpcError::InvalidHorizon { np, nc });
        }
        let (nx, nu, ny) = (plant.nx(), plant.nu(), plant.ny());
        check_weights("Q", &weights.q, ny)?;
        check_weights("S", &weights.s, nu)?;
        check_weights("R", &weights.r, nu)?;
        check_bound_pair("du", &bounds.du_min, &bounds.du_max, nu)?;
        check_bound_pair("u", &bounds.u_min, &bounds.u_max, nu)?;
        check_bound_pair("y", &bounds.y_min, &bounds.y_max, ny)?;
        let n = nc * nu;
        let (am, bm, cm, dm) = (plant.a(), plant.b(), plant.c(), plant.d());

        // Φ_i = C A^i (i = 0..=Np, Φ_0 = C kept in a local) and S_t (t = 0..=Np).
        let blk_y = ny * nu;
        let blk_x = ny * nx;
        let mut phi = vec![0.0; np * blk_x];
        let mut step_resp = vec![0.0; (np + 1) * blk_y];
        let mut cur = vec![0.0; blk_x]; // Φ_s
        for c in 0..ny {
            for j in 0..nx {
                cur[c * nx + j] = cm[(c, j)];
            }
            for a in 0..nu {
                step_resp[c * nu + a] = dm[(c, a)];
            }
        }
        let mut next = vec![0.0; blk_x];
        for t in 1..=np {
            // S_t = S_{t-1} + Φ_{t-1} B
            for c in 0..ny {
                for a in 0..nu {
                    let mut s = step_resp[(t - 1) * blk_y + c * nu + a];
                    for j in 0..nx {
                        s += cur[c * nx + j] * bm[(j, a)];
                    }
                    step_resp[t * blk_y + c * nu + a] = s;
                }
            }
            // Φ_t = Φ_{t-1} A
            for c in 0..ny {
                for j in 0..nx {
                    let mut s = 0.0;
                    for k in 0..nx {
                        s += cur[c * nx + k] * am[(k, j)];
                    }
                    next[c * nx + j] = s;
                }
            }
            std::mem::swap(&mut cur, &mut next);
            phi[(t - 1) * blk_x..t * blk_x].copy_from_slice(&cur);
        }
        let sblk = |t: usize| &step_resp[t * blk_y..(t + 1) * blk_y];
        let q = &weights.q;

        // Sᵀ_a Q S_b (nu×nu, row-major) helper.
        let stqs = |sa: &[f64], sb: &[f64], out: &mut [f64], sign: f64| {
            for i in 0..nu {
                for j in 0..nu {
                    let mut v = 0.0;
                    for c in 0..ny {
                        v += sa[c * nu + i] * q[c] * sb[c * nu + j];
                    }
                    out[i * nu + j] += sign * v;
                }
            }
        };

        // W(l, l') = Σ_{i=1}^{Np} S_{i-l}ᵀ Q S_{i-l'} (S_t = 0 for t < 0), computed for l ≤ l'.
        // First block row directly, then along diagonals with
        // W(l+1, l'+1) = W(l, l') + [l = l' = 0] DᵀQD − S_{Np-l}ᵀ Q S_{Np-l'}.
        let bb = nu * nu;
        let mut w = vec![0.0; nc * nc * bb]; // block (l, l') at (l*nc + l')*bb
        for lp in 0..nc {
            let out = &mut w[lp * bb..(lp + 1) * bb];
            for i in lp.max(1)..=np {
                stqs(sblk(i), sblk(i - lp), out, 1.0);
            }
        }
        let mut tmp = vec![0.0; bb];
        for l in 0..nc - 1 {
            for lp in l..nc - 1 {
                tmp.copy_from_slice(&w[(l * nc + lp) * bb..(l * nc + lp + 1) * bb]);
                if l == 0 && lp == 0 {
                    stqs(sblk(0), sblk(0), &mut tmp, 1.0);
                }
                stqs(sblk(np - l), sblk(np - lp), &mut tmp, -1.0);
                let dst = ((l + 1) * nc + lp + 1) * bb;
                w[dst..dst + bb].copy_from_slice(&tmp);
            }
        }
        // H = 2(GᵀQG + R + TᵀST), (TᵀST)_{l,l'} = (Nc − max(l, l')) S.
        let mut h = Mat::<f64>::zeros(n, n);
        for l in 0..nc {
            for lp in l..nc {
                let blk = &w[(l * nc + lp) * bb..(l * nc + lp + 1) * bb];
                for i in 0..nu {
                    for j in 0..nu {
                        let mut v = blk[i * nu + j];
                        if i == j {
                            v += (nc - lp) as f64 * weights.s[i];
                            if l == lp {
                                v += weights.r[i];
                            }
                        }
                        h[(l * nu + i, lp * nu + j)] = 2.0 * v;
                        h[(lp * nu + j, l * nu + i)] = 2.0 * v;
                    }
                }
            }
        }

        // g = 2 GᵀQ(Φ x0 + Ψ u_prev − R_ref) + 2 TᵀS Ū with Ψ_i = S_i:
        //   Kx_l = 2 Σ_i S_{i-l}ᵀ Q Φ_i  (via Z_{l+1} = (Z_l + [l=0] DᵀQC − S_{Np-l}ᵀ Q Φ_Np) A),
        //   Ku_l = 2 W(0, l)ᵀ + 2 (Nc − l) S,
        //   Kr_l = −2 (Σ_{t} S_t)ᵀ Q over t = max(1−l, 0)..=Np−l.
        let ncol = nx + nu + ny;
        let mut kg = vec![0.0; n * ncol];
        // Φ_i for i ≥ 1 (Φ_0 = C is `cmat` below).
        let phi_blk = |i: usize| -> &[f64] { &phi[(i - 1) * blk_x..i * blk_x] };
        let stq_phi = |sa: &[f64], ph: &[f64], out: &mut [f64], sign: f64| {
            for i in 0..nu {
                for j in 0..nx {
                    let mut v = 0.0;
                    for c in 0..ny {
                        v += sa[c * nu + i] * q[c] * ph[c * nx + j];
                    }
                    out[i * nx + j] += sign * v;
                }
            }
        };
        let mut z = vec![0.0; nu * nx];
        for i in 1..=np {
            stq_phi(sblk(i), phi_blk(i), &mut z, 1.0);
        }
        let mut cmat = vec![0.0; blk_x];
        for c in 0..ny {
            for j in 0..nx {
                cmat[c * nx + j] = cm[(c, j)];
            }
        }
        let mut zt = vec![0.0; nu * nx];
        for l in 0..nc {
            for i in 0..nu {
                for j in 0..nx {
                    kg[j * n + l * nu + i] = 2.0 * z[i * nx + j];
                }
            }
            if l + 1 < nc {
                zt.copy_from_slice(&z);
                if l == 0 {
                    stq_phi(sblk(0), &cmat, &mut zt, 1.0);
                }
                stq_phi(sblk(np - l), phi_blk(np), &mut zt, -1.0);
                for i in 0..nu {
                    for j in 0..nx {
                        let mut v = 0.0;
                        for k in 0..nx {
                            v += zt[i * nx + k] * am[(k, j)];
                        }
                        z[i * nx + j] = v;
                    }
                }
            }
        }
        // prefix sums of S_t for Kr
        let mut prefix = vec![0.0; (np + 1) * blk_y];
        prefix[..blk_y].copy_from_slice(sblk(0));
        for t in 1..=np {
            for e in 0..blk_y {
                prefix[t * blk_y + e] = prefix[(t - 1) * blk_y + e] + step_resp[t * blk_y + e];
            }
        }
        for l in 0..nc {
            // Ku
            let w0l = &w[l * bb..(l + 1) * bb]; // W(0, l) = Σ S_iᵀ Q S_{i-l}
            for i in 0..nu {
                for a in 0..nu {
                    // (W(0,l)ᵀ)[i][a] = W(0,l)[a][i]
                    let mut v = w0l[a * nu + i];
                    if i == a {
                        v += (nc - l) as f64 * weights.s[i];
                    }
                    kg[(nx + a) * n + l * nu + i] = 2.0 * v;
                }
            }
            // Kr
            let sum: Vec<f64> = if l == 0 {
                (0..blk_y)
                    .map(|e| prefix[np * blk_y + e] - step_resp[e])
                    .collect()
            } else {
                prefix[(np - l) * blk_y..(np - l + 1) * blk_y].to_vec()
            };
            for i in 0..nu {
                for c in 0..ny {
                    kg[(nx + nu + c) * n + l * nu + i] = -2.0 * sum[c * nu + i] * q[c];
                }
            }
        }

        // Constraint rows.
        let layout = RowLayout::of(bounds);
        let ndu = layout.du_channels.len();
        let nuc = layout.u_channels.len();
        let nyc = layout.y_channels.len();
        let n_out = np * nyc;
        let m = layout.rows(np, nc);
        let mut a = Mat::<f64>::zeros(m, n);
        for j in 0..nc {
            for (k, &ch) in layout.du_channels.iter().enumerate() {
                a[(j * ndu + k, j * nu + ch)] = 1.0;
            }
        }
        let u0 = nc * ndu;
        for j in 0..nc {
            for (k, &ch) in layout.u_channels.iter().enumerate() {
                for l in 0..=j {
                    a[(u0 + j * nuc + k, l * nu + ch)] = 1.0;
                }
            }
        }
        let y0 = u0 + nc * nuc;
        let mut ko = vec![0.0; n_out * (nx + nu)];
        let mut y_lo_rows = vec![0.0; n_out];
        let mut y_hi_rows = vec![0.0; n_out];
        for i in 1..=np {
            for (k, &ch) in layout.y_channels.iter().enumerate() {
                let r = (i - 1) * nyc + k;
                for l in 0..nc.min(i + 1) {
                    let s = sblk(i - l);
                    for b in 0..nu {
                        a[(y0 + r, l * nu + b)] = s[ch * nu + b];
                    }
                }
                let ph = phi_blk(i);
                for j in 0..nx {
                    ko[j * n_out + r] = ph[ch * nx + j];
                }
                let s = sblk(i);
                for b in 0..nu {
                    ko[(nx + b) * n_out + r] = s[ch * nu + b];
                }
                y_lo_rows[r] = bounds.y_min[ch];
                y_hi_rows[r] = bounds.y_max[ch];
            }
        }

        let am_rows = (0..nx * nx).map(|e| am[(e / nx, e % nx)]).collect();
        Ok(Self {
            nx,
            nu,
            ny,
            np,
            nc,
            weights: weights.clone(),
            fixed: Arc::new(Fixed {
                bounds: bounds.clone(),
                layout,
                step_resp_rev: (0..ny)
                    .flat_map(|c| {
                        let step_resp = &step_resp;
                        (0..=np).flat_map(move |j| {
                            let k = np - j;
                            step_resp[k * blk_y + c * nu..][..nu].iter().copied()
                        })
                    })
                    .collect(),
                step_resp,
                phi,
                am: am_rows,
                cm: cmat,
                a,
                ko,
                y_lo_rows,
                y_hi_rows,
                basis: OnceLock::new(),
            }),
            h,
            kg,
        })
    }

    /// The same problem with other weights: same plant, horizons and bounds, new `Q`, `S`, `R`.
    ///
    /// Only what depends on the weights is computed: `H = 2(GᵀQG + R + TᵀST)` and the
    /// gradient maps `K_x`, `K_u`, `K_r` of `g`. The prediction (`Φ_i`, `S_t`), `A` and the
    /// output-row offsets are shared with `self` (not copied; see
    /// [`Condensed::shares_prediction_with`]). Because `GᵀQG = Σ_c q_c G_cᵀG_c` (`G_c` the `Np`
    /// rows of `G` of output `c`) and `K_x = 2 Σ_c q_c G_cᵀΦ_c`, the first call on a family of
    /// problems computes the unweighted per-channel blocks `G_cᵀG_c` and `G_cᵀΦ_c` once (one
    /// pass over the horizon, the cost of building `H` in [`Condensed::new`] plus
    /// `O(ny·Nc·nu·nx²)`; memory `ny·Nc(Nc+1)/2·nu² + ny·Nc·nu·nx` numbers) and shares them with
    /// every problem re-weighted from it; each call then costs `O(ny·Nc²·nu²/2)` for `H` and
    /// `O(ny·Nc·nu·(nx + nu))` for the maps, independent of `Np`.
    ///
    /// The result equals a fresh [`Condensed::new`] with the new weights up to rounding (the sums
    /// run in another order; tested to 1e-10 relative), not bit for bit.
    ///
    /// # Errors
    /// As [`Condensed::new`] for the weights: [`MpcError::Dimension`] for a weight vector of
    /// the wrong length, [`MpcError::InvalidWeight`] for a negative or non-finite weight.
    pub fn with_weights(&self, weights: &Weights) -> Result<Self, MpcError> {
        let (nx, nu, ny, nc) = (self.nx, self.nu, self.ny, self.nc);
        check_weights("Q", &weights.q, ny)?;
        check_weights("S", &weights.s, nu)?;
        check_weights("R", &weights.r, nu)?;
        let basis = self.fixed.basis.get_or_init(|| self.weight_basis());
        let (n, bb, q) = (nc * nu, nu * nu, &weights.q);
        // Weighted sum over the channels of one basis entry.
        let wsum = |v: &[f64]| -> f64 { v.iter().zip(q).map(|(a, b)| a * b).sum() };
        // H, block by block, exactly as in `new` (upper blocks mirrored).
        let mut h = Mat::<f64>::zeros(n, n);
        let mut blk = vec![0.0; bb];
        for l in 0..nc {
            for lp in l..nc {
                let base = tri(nc, l, lp) * bb;
                for (e, v) in blk.iter_mut().enumerate() {
                    *v = wsum(&basis.w[(base + e) * ny..(base + e + 1) * ny]);
                }
                for i in 0..nu {
                    for j in 0..nu {
                        let mut v = blk[i * nu + j];
                        if i == j {
                            v += (nc - lp) as f64 * weights.s[i];
                            if l == lp {
                                v += weights.r[i];
                            }
                        }
                        h[(l * nu + i, lp * nu + j)] = 2.0 * v;
                        h[(lp * nu + j, l * nu + i)] = 2.0 * v;
                    }
                }
            }
        }
        // Kg = [Kx | Ku | Kr] (column-major n × (nx+nu+ny)).
        let mut kg = vec![0.0; n * (nx + nu + ny)];
        let blk_y = ny * nu;
        for l in 0..nc {
            for i in 0..nu {
                for j in 0..nx {
                    let e = (l * nu + i) * nx + j;
                    kg[j * n + l * nu + i] = 2.0 * wsum(&basis.z[e * ny..(e + 1) * ny]);
                }
            }
            let base = tri(nc, 0, l) * bb;
            for i in 0..nu {
                for a in 0..nu {
                    let e = base + a * nu + i; // W(0, l)[a][i]
                    let mut v = wsum(&basis.w[e * ny..(e + 1) * ny]);
                    if i == a {
                        v += (nc - l) as f64 * weights.s[i];
                    }
                    kg[(nx + a) * n + l * nu + i] = 2.0 * v;
                }
            }
            let sum = &basis.kr[l * blk_y..(l + 1) * blk_y];
            for i in 0..nu {
                for c in 0..ny {
                    kg[(nx + nu + c) * n + l * nu + i] = -2.0 * sum[c * nu + i] * q[c];
                }
            }
        }
        Ok(Self {
            nx,
            nu,
            ny,
            np: self.np,
            nc,
            weights: weights.clone(),
            fixed: Arc::clone(&self.fixed),
            h,
            kg,
        })
    }

    /// Whether `self` and `other` share their weight-independent data (prediction, `A`,
    /// bounds): true for a clone and for problems obtained from one another by
    /// [`Condensed::with_weights`].
    pub fn shares_prediction_with(&self, other: &Condensed) -> bool {
        Arc::ptr_eq(&self.fixed, &other.fixed)
    }

    /// The unweighted per-channel pieces of `H` and `Kg` (see [`WeightBasis`]), by the same
    /// Toeplitz recursions as [`Condensed::new`] with `Q = e_c` for every channel at once.
    fn weight_basis(&self) -> WeightBasis {
        let (nx, nu, ny, np, nc) = (self.nx, self.nu, self.ny, self.np, self.nc);
        let f = &*self.fixed;
        let blk_y = ny * nu;
        let blk_x = ny * nx;
        let sblk = |t: usize| &f.step_resp[t * blk_y..(t + 1) * blk_y];
        let phi_blk = |i: usize| -> &[f64] { &f.phi[(i - 1) * blk_x..i * blk_x] };
        let bb = nu * nu;
        // out[(i·nu + j)·ny + c] += sign · sa[c,i] sb[c,j]
        let stsc = |sa: &[f64], sb: &[f64], out: &mut [f64], sign: f64| {
            for i in 0..nu {
                for j in 0..nu {
                    let o = &mut out[(i * nu + j) * ny..(i * nu + j + 1) * ny];
                    for c in 0..ny {
                        o[c] += sign * (sa[c * nu + i] * sb[c * nu + j]);
                    }
                }
            }
        };
        let wb = bb * ny; // one block, all channels
        let mut w = vec![0.0; nc * (nc + 1) / 2 * wb];
        for lp in 0..nc {
            let base = tri(nc, 0, lp) * wb;
            let out = &mut w[base..base + wb];
            for i in lp.max(1)..=np {
                stsc(sblk(i), sblk(i - lp), out, 1.0);
            }
        }
        let mut tmp = vec![0.0; wb];
        for l in 0..nc - 1 {
            for lp in l..nc - 1 {
                let src = tri(nc, l, lp) * wb;
                tmp.copy_from_slice(&w[src..src + wb]);
                if l == 0 && lp == 0 {
                    stsc(sblk(0), sblk(0), &mut tmp, 1.0);
                }
                stsc(sblk(np - l), sblk(np - lp), &mut tmp, -1.0);
                let dst = tri(nc, l + 1, lp + 1) * wb;
                w[dst..dst + wb].copy_from_slice(&tmp);
            }
        }
        // out[(i·nx + j)·ny + c] += sign · sa[c,i] ph[c,j]
        let stpc = |sa: &[f64], ph: &[f64], out: &mut [f64], sign: f64| {
            for i in 0..nu {
                for j in 0..nx {
                    let o = &mut out[(i * nx + j) * ny..(i * nx + j + 1) * ny];
                    for c in 0..ny {
                        o[c] += sign * (sa[c * nu + i] * ph[c * nx + j]);
                    }
                }
            }
        };
        let zb = nu * nx * ny;
        let mut z = vec![0.0; nc * zb];
        let mut cur = vec![0.0; zb];
        for i in 1..=np {
            stpc(sblk(i), phi_blk(i), &mut cur, 1.0);
        }
        let mut zt = vec![0.0; zb];
        for l in 0..nc {
            z[l * zb..(l + 1) * zb].copy_from_slice(&cur);
            if l + 1 < nc {
                zt.copy_from_slice(&cur);
                if l == 0 {
                    stpc(sblk(0), &f.cm, &mut zt, 1.0);
                }
                stpc(sblk(np - l), phi_blk(np), &mut zt, -1.0);
                // cur = zt · A (per channel)
                cur.fill(0.0);
                for i in 0..nu {
                    for k in 0..nx {
                        let src = &zt[(i * nx + k) * ny..(i * nx + k + 1) * ny];
                        for j in 0..nx {
                            let akj = f.am[k * nx + j];
                            if akj == 0.0 {
                                continue;
                            }
                            let o = &mut cur[(i * nx + j) * ny..(i * nx + j + 1) * ny];
                            for c in 0..ny {
                                o[c] += src[c] * akj;
                            }
                        }
                    }
                }
            }
        }
        // Kr sums, as in `new`.
        let mut prefix = vec![0.0; (np + 1) * blk_y];
        prefix[..blk_y].copy_from_slice(sblk(0));
        for t in 1..=np {
            for e in 0..blk_y {
                prefix[t * blk_y + e] = prefix[(t - 1) * blk_y + e] + f.step_resp[t * blk_y + e];
            }
        }
        let mut kr = vec![0.0; nc * blk_y];
        for l in 0..nc {
            let dst = &mut kr[l * blk_y..(l + 1) * blk_y];
            if l == 0 {
                for e in 0..blk_y {
                    dst[e] = prefix[np * blk_y + e] - f.step_resp[e];
                }
            } else {
                dst.copy_from_slice(&prefix[(np - l) * blk_y..(np - l + 1) * blk_y]);
            }
        }
        WeightBasis { w, z, kr }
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
        let (nx, nu, ny, n) = (self.nx, self.nu, self.ny, self.num_variables());
        check_vec("x0", x0, nx)?;
        check_vec("u_prev", u_prev, nu)?;
        self.check_reference(&reference)?;
        check_len("g", g.len(), n)?;
        let m = self.num_constraints();
        check_len("lo", lo.len(), m)?;
        check_len("hi", hi.len(), m)?;

        // g = Kx x0 + Ku u_prev + (Kr r | trajectory term)
        g.fill(0.0);
        let axpy = |dst: &mut [f64], col: &[f64], alpha: f64| {
            for (d, c) in dst.iter_mut().zip(col) {
                *d += alpha * c;
            }
        };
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
        Ok(())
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

/// The exact-penalty weights of the softened problem.
///
/// One slack `ε_c ≥ 0` per constrained output channel, shared over the horizon; cost
/// `ρ Σ ε_c + ½ μ Σ ε_c²`. The softened problem has the hard problem's solution (with `ε = 0`)
/// whenever the hard problem is feasible and `ρ > Σ_i λ_i` for every channel, the sum running over
/// the Lagrange multipliers of that channel's output rows (`Np` rows share one slack, so the
/// L1 norm of their multipliers, not the largest one, must be exceeded).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoftPenalty {
    /// Linear (exact, L1) penalty `ρ` per unit of slack.
    pub l1: f64,
    /// Quadratic penalty `μ` (keeps the softened Hessian positive definite).
    pub quadratic: f64,
}

impl SoftPenalty {
    /// Checks `ρ` and `μ` are finite and positive.
    ///
    /// # Errors
    /// [`MpcError::InvalidSetting`] naming the offending field.
    pub fn validate(&self) -> Result<(), MpcError> {
        for (name, v) in [
            ("soft penalty l1", self.l1),
            ("soft penalty quadratic", self.quadratic),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(MpcError::InvalidSetting {
                    name: name.into(),
                    reason: format!("must be finite and > 0, got {v}"),
                });
            }
        }
        Ok(())
    }
}

impl Default for SoftPenalty {
    /// `ρ = 1e6`, `μ = 1`.
    fn default() -> Self {
        Self {
            l1: 1e6,
            quadratic: 1.0,
        }
    }
}

/// The softened QP: variables `z = [ΔU; ε]` (`ε` one slack per constrained output channel),
///
/// ```text
/// minimise   ½ΔUᵀHΔU + gᵀΔU + ρ Σ ε_c + ½ μ Σ ε_c²
/// subject to Δu and u rows as in the hard problem (hard),
///            (GΔU)_{i,c} + ε_c ≥ y_min,c − f_{i,c}   (channels with a finite lower bound)
///            (GΔU)_{i,c} − ε_c ≤ y_max,c − f_{i,c}   (channels with a finite upper bound)
///            ε_c ≥ 0.
/// ```
///
/// Rows, in order: the hard problem's Δu and u rows, the lower output rows (step-major), the upper
/// output rows (step-major), the slack rows.
#[derive(Clone, Debug)]
pub struct SoftProblem {
    h: Mat<f64>,
    /// The hard problem's weight-independent data (its `A`, from which the rows are copied).
    fixed: Arc<Fixed>,
    /// The constraint matrix, built on first use ([`SoftProblem::a`]; the native solver never
    /// needs it) and shared by the softened problems of re-weighted copies.
    a: Arc<OnceLock<Mat<f64>>>,
    m: usize,
    n: usize,
    ns: usize,
    n_in: usize,
    lower_ch: Vec<usize>,
    upper_ch: Vec<usize>,
    nyc: usize,
    np: usize,
    l1: f64,
    mu: f64,
}

impl SoftProblem {
    fn new(p: &Condensed, pen: &SoftPenalty) -> Result<Self, MpcError> {
        pen.validate()?;
        let n = p.num_variables();
        let lay = &p.fixed.layout;
        let ns = lay.y_channels.len();
        let nyc = ns;
        // positions (within y_channels) of channels with a finite lower / upper bound
        let lower_ch: Vec<usize> = (0..nyc)
            .filter(|&k| p.fixed.bounds.y_min[lay.y_channels[k]].is_finite())
            .collect();
        let upper_ch: Vec<usize> = (0..nyc)
            .filter(|&k| p.fixed.bounds.y_max[lay.y_channels[k]].is_finite())
            .collect();
        let n_in = lay.y_start(p.nc);
        let np = p.np;
        let m = n_in + np * (lower_ch.len() + upper_ch.len()) + ns;
        let nz = n + ns;
        let mut h = Mat::<f64>::zeros(nz, nz);
        for j in 0..n {
            for i in 0..n {
                h[(i, j)] = p.h[(i, j)];
            }
        }
        for k in 0..ns {
            h[(n + k, n + k)] = pen.quadratic;
        }
        Ok(Self {
            h,
            fixed: Arc::clone(&p.fixed),
            a: Arc::new(OnceLock::new()),
            m,
            n,
            ns,
            n_in,
            lower_ch,
            upper_ch,
            nyc,
            np,
            l1: pen.l1,
            mu: pen.quadratic,
        })
    }

    /// The softened constraint matrix (rows as listed in the type's documentation).
    fn build_a(&self) -> Mat<f64> {
        let (n, ns, n_in, nyc, np) = (self.n, self.ns, self.n_in, self.nyc, self.np);
        let nz = n + ns;
        let hard = &self.fixed.a;
        let mut a = Mat::<f64>::zeros(self.m, nz);
        for j in 0..n {
            for i in 0..n_in {
                a[(i, j)] = hard[(i, j)];
            }
        }
        let mut row = n_in;
        for (list, sign) in [(&self.lower_ch, 1.0), (&self.upper_ch, -1.0)] {
            for i in 0..np {
                for &k in list.iter() {
                    let src = n_in + i * nyc + k;
                    for j in 0..n {
                        a[(row, j)] = hard[(src, j)];
                    }
                    a[(row, n + k)] = sign;
                    row += 1;
                }
            }
        }
        for k in 0..ns {
            a[(row, n + k)] = 1.0;
            row += 1;
        }
        debug_assert_eq!(row, self.m);
        a
    }

    /// The softened problem of `p`, a re-weighted copy (see [`Condensed::with_weights`]) of the
    /// problem `self` was built from: the new Hessian `blockdiag(H, μI)`, everything else
    /// (rows, slack layout, penalty) shared with or copied from `self`.
    pub(crate) fn with_hessian_of(&self, p: &Condensed) -> Self {
        let n = p.num_variables();
        debug_assert_eq!(n, self.n);
        let nz = n + self.ns;
        let mut h = Mat::<f64>::zeros(nz, nz);
        for j in 0..n {
            for i in 0..n {
                h[(i, j)] = p.h[(i, j)];
            }
        }
        for k in 0..self.ns {
            h[(n + k, n + k)] = self.mu;
        }
        Self {
            h,
            fixed: Arc::clone(&self.fixed),
            a: Arc::clone(&self.a),
            m: self.m,
            n,
            ns: self.ns,
            n_in: self.n_in,
            lower_ch: self.lower_ch.clone(),
            upper_ch: self.upper_ch.clone(),
            nyc: self.nyc,
            np: self.np,
            l1: self.l1,
            mu: self.mu,
        }
    }

    /// Hessian of the softened problem, `blockdiag(H, μ I)`.
    pub fn h(&self) -> MatRef<'_, f64> {
        self.h.as_ref()
    }
    /// Constraint matrix of the softened problem (built on the first call, `O(m·n)`; the
    /// native solver works from the hard problem's rows and never asks for it).
    pub fn a(&self) -> MatRef<'_, f64> {
        self.a.get_or_init(|| self.build_a()).as_ref()
    }
    /// The quadratic slack penalty `μ` (the slack block of the Hessian is `μ I`).
    pub(crate) fn quadratic_penalty(&self) -> f64 {
        self.mu
    }

    /// Per row of [`SoftProblem::a`]: the row of the hard problem's `A` it copies (if any) and
    /// its slack entry `(slack index, coefficient)` (if any), in row order.
    pub(crate) fn row_sources(&self) -> Vec<crate::qp::SlackRow> {
        let mut rows: Vec<_> = (0..self.n_in).map(|i| (Some(i), None)).collect();
        for (list, sign) in [(&self.lower_ch, 1.0), (&self.upper_ch, -1.0)] {
            for i in 0..self.np {
                for &k in list.iter() {
                    rows.push((Some(self.n_in + i * self.nyc + k), Some((k, sign))));
                }
            }
        }
        for k in 0..self.ns {
            rows.push((None, Some((k, 1.0))));
        }
        debug_assert_eq!(rows.len(), self.num_constraints());
        rows
    }

    /// Number of slack variables (constrained output channels).
    pub fn num_slacks(&self) -> usize {
        self.ns
    }
    /// Number of variables `Nc·nu + slacks`.
    pub fn num_variables(&self) -> usize {
        self.n + self.ns
    }
    /// Number of constraint rows.
    pub fn num_constraints(&self) -> usize {
        self.m
    }

    /// Derives the softened QP data from the hard problem's `(g, lo, hi)` (as filled by
    /// [`Condensed::fill`] for the same step). Allocates nothing.
    ///
    /// # Errors
    /// [`MpcError::Dimension`] for buffers of the wrong length.
    pub fn fill_from_hard(
        &self,
        g: &[f64],
        lo: &[f64],
        hi: &[f64],
        gs: &mut [f64],
        los: &mut [f64],
        his: &mut [f64],
    ) -> Result<(), MpcError> {
        let m_hard = self.n_in + self.np * self.nyc;
        check_len("g (hard)", g.len(), self.n)?;
        check_len("lo (hard)", lo.len(), m_hard)?;
        check_len("hi (hard)", hi.len(), m_hard)?;
        check_len("g (soft)", gs.len(), self.num_variables())?;
        check_len("lo (soft)", los.len(), self.num_constraints())?;
        check_len("hi (soft)", his.len(), self.num_constraints())?;
        gs[..self.n].copy_from_slice(g);
        gs[self.n..].fill(self.l1);
        los[..self.n_in].copy_from_slice(&lo[..self.n_in]);
        his[..self.n_in].copy_from_slice(&hi[..self.n_in]);
        let mut row = self.n_in;
        for i in 0..self.np {
            for &k in &self.lower_ch {
                los[row] = lo[self.n_in + i * self.nyc + k];
                his[row] = f64::INFINITY;
                row += 1;
            }
        }
        for i in 0..self.np {
            for &k in &self.upper_ch {
                los[row] = f64::NEG_INFINITY;
                his[row] = hi[self.n_in + i * self.nyc + k];
                row += 1;
            }
        }
        for _ in 0..self.ns {
            los[row] = 0.0;
            his[row] = f64::INFINITY;
            row += 1;
        }
        Ok(())
    }
}
