//! The softened problem of the infeasibility fallback (see the crate documentation).

use super::{Condensed, Fixed};
use crate::error::MpcError;
use crate::plant::check_len;
use faer::{Mat, MatRef};
use std::sync::{Arc, OnceLock};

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
    pub(super) fn new(p: &Condensed, pen: &SoftPenalty) -> Result<Self, MpcError> {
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
