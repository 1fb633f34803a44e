//! Building a [`Condensed`] problem: the prediction, `H`, the gradient maps and the constraint
//! rows ([`Condensed::new`]), and re-weighting it ([`Condensed::with_weights`]).

use super::{Bounds, RowLayout, Weights};
use super::{Condensed, Fixed, WeightBasis, check_bound_pair, check_weights, tri};
use crate::error::MpcError;
use crate::plant::Plant;
use faer::Mat;
use std::sync::{Arc, OnceLock};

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
        check_rate_sums(&bounds.du_sums, nu)?;
        let d = Dims { nx, nu, ny, np, nc };
        let n = nc * nu;
        let (phi, step_resp) = prediction(plant, np);
        let w = hessian_blocks(d, &step_resp, &weights.q);
        // H = 2(GᵀQG + R + TᵀST) from the blocks W(l, l') (block (l, l') at (l*nc + l')*bb).
        let bb = nu * nu;
        let h = assemble_h(d, weights, |l, lp, blk| {
            blk.copy_from_slice(&w[(l * nc + lp) * bb..(l * nc + lp + 1) * bb]);
        });
        // g = 2 GᵀQ(Φ x0 + Ψ u_prev − R_ref) + 2 TᵀS Ū with Ψ_i = S_i:
        //   Kx_l = 2 Σ_i S_{i-l}ᵀ Q Φ_i  (via Z_{l+1} = (Z_l + [l=0] DᵀQC − S_{Np-l}ᵀ Q Φ_Np) A),
        //   Ku_l = 2 W(0, l)ᵀ + 2 (Nc − l) S,
        //   Kr_l = −2 (Σ_{t} S_t)ᵀ Q over t = max(1−l, 0)..=Np−l.
        let cm = plant.c();
        let mut cmat = vec![0.0; ny * nx];
        for c in 0..ny {
            for j in 0..nx {
                cmat[c * nx + j] = cm[(c, j)];
            }
        }
        let mut kg = vec![0.0; n * (nx + nu + ny)];
        kx_maps(d, &step_resp, &phi, &cmat, plant, &weights.q, &mut kg);
        let kr = kr_sums(d, &step_resp);
        // W(0, l) = Σ S_iᵀ Q S_{i-l}, entry (a, i) of the block (0, l).
        fill_ku_kr(d, weights, &kr, |l, a, i| w[l * bb + a * nu + i], &mut kg);
        let rows = constraint_rows(d, bounds, &step_resp, &phi);
        let am = plant.a();
        let am_rows = (0..nx * nx).map(|e| am[(e / nx, e % nx)]).collect();
        let blk_y = ny * nu;
        Ok(Self {
            nx,
            nu,
            ny,
            np,
            nc,
            weights: weights.clone(),
            fixed: Arc::new(Fixed {
                bounds: bounds.clone(),
                layout: rows.layout,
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
                a: rows.a,
                ko: rows.ko,
                y_lo_rows: rows.y_lo,
                y_hi_rows: rows.y_hi,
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
        let d = Dims {
            nx,
            nu,
            ny,
            np: self.np,
            nc,
        };
        // H, block by block, exactly as in `new`.
        let h = assemble_h(d, weights, |l, lp, blk| {
            let base = tri(nc, l, lp) * bb;
            for (e, v) in blk.iter_mut().enumerate() {
                *v = wsum(&basis.w[(base + e) * ny..(base + e + 1) * ny]);
            }
        });
        // Kg = [Kx | Ku | Kr] (column-major n × (nx+nu+ny)).
        let mut kg = vec![0.0; n * (nx + nu + ny)];
        for l in 0..nc {
            for i in 0..nu {
                for j in 0..nx {
                    let e = (l * nu + i) * nx + j;
                    kg[j * n + l * nu + i] = 2.0 * wsum(&basis.z[e * ny..(e + 1) * ny]);
                }
            }
        }
        let w0 = |l: usize, a: usize, i: usize| {
            let e = tri(nc, 0, l) * bb + a * nu + i; // W(0, l)[a][i]
            wsum(&basis.w[e * ny..(e + 1) * ny])
        };
        fill_ku_kr(d, weights, &basis.kr, w0, &mut kg);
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
        let wb = bb * ny; // one block, all channels
        let mut w = vec![0.0; nc * (nc + 1) / 2 * wb];
        for lp in 0..nc {
            let base = tri(nc, 0, lp) * wb;
            let out = &mut w[base..base + wb];
            for i in lp.max(1)..=np {
                add_st_by_channel(sblk(i), sblk(i - lp), nu, nu, ny, out, 1.0);
            }
        }
        let mut tmp = vec![0.0; wb];
        for l in 0..nc - 1 {
            for lp in l..nc - 1 {
                let src = tri(nc, l, lp) * wb;
                tmp.copy_from_slice(&w[src..src + wb]);
                if l == 0 && lp == 0 {
                    add_st_by_channel(sblk(0), sblk(0), nu, nu, ny, &mut tmp, 1.0);
                }
                add_st_by_channel(sblk(np - l), sblk(np - lp), nu, nu, ny, &mut tmp, -1.0);
                let dst = tri(nc, l + 1, lp + 1) * wb;
                w[dst..dst + wb].copy_from_slice(&tmp);
            }
        }
        let zb = nu * nx * ny;
        let mut z = vec![0.0; nc * zb];
        let mut cur = vec![0.0; zb];
        for i in 1..=np {
            add_st_by_channel(sblk(i), phi_blk(i), nu, nx, ny, &mut cur, 1.0);
        }
        let mut zt = vec![0.0; zb];
        for l in 0..nc {
            z[l * zb..(l + 1) * zb].copy_from_slice(&cur);
            if l + 1 < nc {
                zt.copy_from_slice(&cur);
                if l == 0 {
                    add_st_by_channel(sblk(0), &f.cm, nu, nx, ny, &mut zt, 1.0);
                }
                add_st_by_channel(sblk(np - l), phi_blk(np), nu, nx, ny, &mut zt, -1.0);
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
        let kr = kr_sums(Dims { nx, nu, ny, np, nc }, &f.step_resp);
        WeightBasis { w, z, kr }
    }
}

/// The dimensions of a problem: states, inputs, outputs, horizons.
#[derive(Clone, Copy)]
struct Dims {
    nx: usize,
    nu: usize,
    ny: usize,
    np: usize,
    nc: usize,
}

/// `Φ_i = C A^i` for `i = 1..=Np` (each `ny×nx` row-major) and the step-response blocks
/// `S_t = D + Σ_{s<t} C A^s B` for `t = 0..=Np` (each `ny×nu` row-major).
fn prediction(plant: &Plant, np: usize) -> (Vec<f64>, Vec<f64>) {
    let (nx, nu, ny) = (plant.nx(), plant.nu(), plant.ny());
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
    (phi, step_resp)
}

/// `W(l, l') = Σ_{i=1}^{Np} S_{i-l}ᵀ Q S_{i-l'}` (`S_t = 0` for `t < 0`) for `l ≤ l'`, the blocks
/// of `GᵀQG` (block `(l, l')` at `(l·Nc + l')·nu²`, row-major): the first block row directly,
/// then along diagonals with `W(l+1, l'+1) = W(l, l') + [l = l' = 0] DᵀQD − S_{Np-l}ᵀ Q S_{Np-l'}`.
fn hessian_blocks(d: Dims, step_resp: &[f64], q: &[f64]) -> Vec<f64> {
    let Dims { nu, ny, np, nc, .. } = d;
    let blk_y = ny * nu;
    let sblk = |t: usize| &step_resp[t * blk_y..(t + 1) * blk_y];
    let bb = nu * nu;
    let mut w = vec![0.0; nc * nc * bb]; // block (l, l') at (l*nc + l')*bb
    for lp in 0..nc {
        let out = &mut w[lp * bb..(lp + 1) * bb];
        for i in lp.max(1)..=np {
            add_stq(sblk(i), sblk(i - lp), nu, nu, q, out, 1.0);
        }
    }
    let mut tmp = vec![0.0; bb];
    for l in 0..nc - 1 {
        for lp in l..nc - 1 {
            tmp.copy_from_slice(&w[(l * nc + lp) * bb..(l * nc + lp + 1) * bb]);
            if l == 0 && lp == 0 {
                add_stq(sblk(0), sblk(0), nu, nu, q, &mut tmp, 1.0);
            }
            add_stq(sblk(np - l), sblk(np - lp), nu, nu, q, &mut tmp, -1.0);
            let dst = ((l + 1) * nc + lp + 1) * bb;
            w[dst..dst + bb].copy_from_slice(&tmp);
        }
    }
    w
}

/// `H = 2(GᵀQG + R + TᵀST)`, `(TᵀST)_{l,l'} = (Nc − max(l, l')) S`, with `block(l, l', out)`
/// writing the block `(l, l')` of `GᵀQG` (`l ≤ l'`, `nu×nu` row-major) into `out`; the lower
/// blocks mirror the upper ones.
fn assemble_h(
    d: Dims,
    weights: &Weights,
    mut block: impl FnMut(usize, usize, &mut [f64]),
) -> Mat<f64> {
    let Dims { nu, nc, .. } = d;
    let n = nc * nu;
    let mut h = Mat::<f64>::zeros(n, n);
    let mut blk = vec![0.0; nu * nu];
    for l in 0..nc {
        for lp in l..nc {
            block(l, lp, &mut blk);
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
    h
}

/// The `x0` columns of `Kg`: `Kx_l = 2 Σ_i S_{i-l}ᵀ Q Φ_i`, by
/// `Z_{l+1} = (Z_l + [l=0] DᵀQC − S_{Np-l}ᵀ Q Φ_Np) A` (`cmat` = `C` row-major).
fn kx_maps(
    d: Dims,
    step_resp: &[f64],
    phi: &[f64],
    cmat: &[f64],
    plant: &Plant,
    q: &[f64],
    kg: &mut [f64],
) {
    let Dims { nx, nu, ny, np, nc } = d;
    let n = nc * nu;
    let am = plant.a();
    let (blk_y, blk_x) = (ny * nu, ny * nx);
    let sblk = |t: usize| &step_resp[t * blk_y..(t + 1) * blk_y];
    // Φ_i for i ≥ 1 (Φ_0 = C is `cmat`).
    let phi_blk = |i: usize| -> &[f64] { &phi[(i - 1) * blk_x..i * blk_x] };
    let mut z = vec![0.0; nu * nx];
    for i in 1..=np {
        add_stq(sblk(i), phi_blk(i), nu, nx, q, &mut z, 1.0);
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
                add_stq(sblk(0), cmat, nu, nx, q, &mut zt, 1.0);
            }
            add_stq(sblk(np - l), phi_blk(np), nu, nx, q, &mut zt, -1.0);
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
}

/// `Σ_t S_t` over `t = max(1−l, 0)..=Np−l` (`ny×nu` row-major) per move `l` (for `K_r`), from
/// the prefix sums of `S_t`.
fn kr_sums(d: Dims, step_resp: &[f64]) -> Vec<f64> {
    let Dims { nu, ny, np, nc, .. } = d;
    let blk_y = ny * nu;
    let mut prefix = vec![0.0; (np + 1) * blk_y];
    prefix[..blk_y].copy_from_slice(&step_resp[..blk_y]);
    for t in 1..=np {
        for e in 0..blk_y {
            prefix[t * blk_y + e] = prefix[(t - 1) * blk_y + e] + step_resp[t * blk_y + e];
        }
    }
    let mut kr = vec![0.0; nc * blk_y];
    for l in 0..nc {
        let dst = &mut kr[l * blk_y..(l + 1) * blk_y];
        if l == 0 {
            for e in 0..blk_y {
                dst[e] = prefix[np * blk_y + e] - step_resp[e];
            }
        } else {
            dst.copy_from_slice(&prefix[(np - l) * blk_y..(np - l + 1) * blk_y]);
        }
    }
    kr
}

/// The `u_prev` and `r` columns of `Kg`: `Ku_l = 2 W(0, l)ᵀ + 2 (Nc − l) S` with
/// `w0(l, a, i)` the entry `(a, i)` of `W(0, l)`, and `Kr_l = −2 (kr_l)ᵀ Q` ([`kr_sums`]).
fn fill_ku_kr(
    d: Dims,
    weights: &Weights,
    kr: &[f64],
    w0: impl Fn(usize, usize, usize) -> f64,
    kg: &mut [f64],
) {
    let Dims { nx, nu, ny, nc, .. } = d;
    let n = nc * nu;
    let blk_y = ny * nu;
    let q = &weights.q;
    for l in 0..nc {
        for i in 0..nu {
            for a in 0..nu {
                // (W(0,l)ᵀ)[i][a] = W(0,l)[a][i]
                let mut v = w0(l, a, i);
                if i == a {
                    v += (nc - l) as f64 * weights.s[i];
                }
                kg[(nx + a) * n + l * nu + i] = 2.0 * v;
            }
        }
        let sum = &kr[l * blk_y..(l + 1) * blk_y];
        for i in 0..nu {
            for c in 0..ny {
                kg[(nx + nu + c) * n + l * nu + i] = -2.0 * sum[c * nu + i] * q[c];
            }
        }
    }
}

/// Check the rate sums ([`RateSum`](super::RateSum)): inputs `< nu`, distinct, at least one;
/// bounds not NaN and not inverted.
fn check_rate_sums(sums: &[super::RateSum], nu: usize) -> Result<(), MpcError> {
    for (k, s) in sums.iter().enumerate() {
        let what = format!("du_sums[{k}]");
        let mut seen = vec![false; nu];
        if s.inputs.is_empty() {
            return Err(MpcError::InvalidSetting {
                name: format!("{what}.inputs"),
                reason: "no input to sum".to_string(),
            });
        }
        for &i in &s.inputs {
            if i >= nu || seen[i] {
                return Err(MpcError::InvalidSetting {
                    name: format!("{what}.inputs"),
                    reason: format!(
                        "input {i} is {} (the inputs summed are distinct indices below {nu})",
                        if i >= nu { "out of range" } else { "repeated" }
                    ),
                });
            }
            seen[i] = true;
        }
        check_bound_pair(&what, &[s.min], &[s.max], 1)?;
    }
    Ok(())
}

/// The constraint rows of a problem: the layout, `A` (M1 Δu rows, M2 u rows, M3 output rows),
/// and for the output rows the offsets `Ko [x0; u_prev]` (column-major `n_out × (nx+nu)`) and
/// bounds.
struct Rows {
    layout: RowLayout,
    a: Mat<f64>,
    ko: Vec<f64>,
    y_lo: Vec<f64>,
    y_hi: Vec<f64>,
}

fn constraint_rows(d: Dims, bounds: &Bounds, step_resp: &[f64], phi: &[f64]) -> Rows {
    let Dims { nx, nu, ny, np, nc } = d;
    let n = nc * nu;
    let (blk_y, blk_x) = (ny * nu, ny * nx);
    let sblk = |t: usize| &step_resp[t * blk_y..(t + 1) * blk_y];
    let phi_blk = |i: usize| -> &[f64] { &phi[(i - 1) * blk_x..i * blk_x] };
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
    let s0 = layout.sum_start(nc);
    let nsum = layout.du_sums;
    for j in 0..nc {
        for (k, sum) in bounds.du_sums.iter().enumerate() {
            for &ch in &sum.inputs {
                a[(s0 + j * nsum + k, j * nu + ch)] = 1.0;
            }
        }
    }
    let u0 = layout.u_start(nc);
    for j in 0..nc {
        for (k, &ch) in layout.u_channels.iter().enumerate() {
            for l in 0..=j {
                a[(u0 + j * nuc + k, l * nu + ch)] = 1.0;
            }
        }
    }
    let y0 = layout.y_start(nc);
    let mut ko = vec![0.0; n_out * (nx + nu)];
    let mut y_lo = vec![0.0; n_out];
    let mut y_hi = vec![0.0; n_out];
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
            y_lo[r] = bounds.y_min[ch];
            y_hi[r] = bounds.y_max[ch];
        }
    }
    Rows {
        layout,
        a,
        ko,
        y_lo,
        y_hi,
    }
}

/// `out[i·nb + j] += sign · Σ_c sa[c, i] q_c sb[c, j]` for `i < nu`, `j < nb` (`sa` with `nu`
/// columns, `sb` with `nb`, both row-major over the `q.len()` channels): a block `S_aᵀ Q S_b`
/// or `S_aᵀ Q Φ`.
fn add_stq(sa: &[f64], sb: &[f64], nu: usize, nb: usize, q: &[f64], out: &mut [f64], sign: f64) {
    for i in 0..nu {
        for j in 0..nb {
            let mut v = 0.0;
            for c in 0..q.len() {
                v += sa[c * nu + i] * q[c] * sb[c * nb + j];
            }
            out[i * nb + j] += sign * v;
        }
    }
}

/// `out[(i·nb + j)·ny + c] += sign · sa[c, i] sb[c, j]`: [`add_stq`] per channel `c`,
/// unweighted (the pieces of [`WeightBasis`]).
fn add_st_by_channel(
    sa: &[f64],
    sb: &[f64],
    nu: usize,
    nb: usize,
    ny: usize,
    out: &mut [f64],
    sign: f64,
) {
    for i in 0..nu {
        for j in 0..nb {
            let o = &mut out[(i * nb + j) * ny..(i * nb + j + 1) * ny];
            for c in 0..ny {
                o[c] += sign * (sa[c * nu + i] * sb[c * nb + j]);
            }
        }
    }
}
