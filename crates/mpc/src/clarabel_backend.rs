//! [Clarabel](https://clarabel.org) interior-point backend behind the [`QpSolver`] trait.
//!
//! Clarabel solves conic programmes in the standard form
//!
//! ```text
//! minimise   ½ xᵀ P x + qᵀ x
//! subject to A_c x + s = b,   s ∈ K
//! ```
//!
//! The two-sided rows `lo_i ≤ a_iᵀ z ≤ hi_i` of the [`QpSolver`] problem are mapped to cone rows
//! as follows (with `P = H` given as its upper triangle in CSC form, `q = g`):
//!
//! | row kind                        | cone rows                                     |
//! |---------------------------------|-----------------------------------------------|
//! | `lo_i == hi_i` (equality)       | one zero-cone row `a_iᵀ z + s = lo_i`, `s = 0` |
//! | `hi_i` finite                   | one non-negative row `a_iᵀ z + s = hi_i`        |
//! | `lo_i` finite                   | one non-negative row `−a_iᵀ z + s = −lo_i`      |
//! | `lo_i = −∞`, `hi_i = +∞` (free) | none                                          |
//!
//! The cone structure therefore depends on *which* bounds are finite or equal. It is built at
//! set-up for "every finite bound is a row" and rebuilt (this allocates) only when a call brings
//! a different pattern of infinite / equal bounds; in an MPC the pattern is fixed per horizon, so
//! every call after the first only overwrites `q` and `b` through Clarabel's
//! `update_q` / `update_b` (presolve and zero dropping are disabled so that these updates are
//! allowed). No bound is ever clamped.
//!
//! Clarabel has no warm start; the backend exists to cross-check the native solver and as a
//! robust fallback. The active set it reports is read from the interior-point solution: a cone
//! row is active when its dual exceeds its slack (`z_k > s_k`); equality rows are always active.

use crate::error::MpcError;
use crate::qp::validate::{validate_constraints, validate_data, validate_hessian};
use crate::qp::{ActiveConstraint, QpSolver, QpStatus, Side, SolveInfo, objective};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use faer::{Mat, MatRef};

/// Settings of the [`ClarabelSolver`] (a subset of Clarabel's `DefaultSettings`), built in the
/// builder style: `ClarabelSettings::default().max_iterations(100).tol_gap_rel(1e-9)`.
#[derive(Clone, Debug, PartialEq)]
pub struct ClarabelSettings {
    /// Maximum number of interior-point iterations (Clarabel `max_iter`, default 200).
    pub max_iterations: u32,
    /// Time limit per solve in seconds (default `+∞`).
    pub time_limit: f64,
    /// Absolute duality-gap tolerance (default 1e-8).
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance (default 1e-8).
    pub tol_gap_rel: f64,
    /// Primal and dual feasibility tolerance (default 1e-8).
    pub tol_feas: f64,
    /// Absolute infeasibility-certificate tolerance (default 1e-8).
    pub tol_infeas_abs: f64,
    /// Relative infeasibility-certificate tolerance (default 1e-8).
    pub tol_infeas_rel: f64,
    /// Whether a reduced-accuracy solution (`AlmostSolved`) counts as [`QpStatus::Solved`]
    /// (default `true`); if `false` it is reported as [`QpStatus::NumericalError`].
    pub accept_almost_solved: bool,
}

impl Default for ClarabelSettings {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            time_limit: f64::INFINITY,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_feas: 1e-8,
            tol_infeas_abs: 1e-8,
            tol_infeas_rel: 1e-8,
            accept_almost_solved: true,
        }
    }
}

impl ClarabelSettings {
    /// Sets [`ClarabelSettings::max_iterations`].
    pub fn max_iterations(mut self, v: u32) -> Self {
        self.max_iterations = v;
        self
    }
    /// Sets [`ClarabelSettings::time_limit`] (seconds).
    pub fn time_limit(mut self, v: f64) -> Self {
        self.time_limit = v;
        self
    }
    /// Sets [`ClarabelSettings::tol_gap_abs`].
    pub fn tol_gap_abs(mut self, v: f64) -> Self {
        self.tol_gap_abs = v;
        self
    }
    /// Sets [`ClarabelSettings::tol_gap_rel`].
    pub fn tol_gap_rel(mut self, v: f64) -> Self {
        self.tol_gap_rel = v;
        self
    }
    /// Sets [`ClarabelSettings::tol_feas`].
    pub fn tol_feas(mut self, v: f64) -> Self {
        self.tol_feas = v;
        self
    }
    /// Sets [`ClarabelSettings::tol_infeas_abs`].
    pub fn tol_infeas_abs(mut self, v: f64) -> Self {
        self.tol_infeas_abs = v;
        self
    }
    /// Sets [`ClarabelSettings::tol_infeas_rel`].
    pub fn tol_infeas_rel(mut self, v: f64) -> Self {
        self.tol_infeas_rel = v;
        self
    }
    /// Sets [`ClarabelSettings::accept_almost_solved`].
    pub fn accept_almost_solved(mut self, v: bool) -> Self {
        self.accept_almost_solved = v;
        self
    }

    fn validate(&self) -> Result<(), MpcError> {
        let positive = |name: &str, v: f64| {
            if v > 0.0 && !v.is_nan() {
                Ok(())
            } else {
                Err(MpcError::InvalidSetting {
                    name: name.into(),
                    reason: format!("must be > 0, got {v}"),
                })
            }
        };
        if self.max_iterations == 0 {
            return Err(MpcError::InvalidSetting {
                name: "max_iterations".into(),
                reason: "must be ≥ 1".into(),
            });
        }
        positive("time_limit", self.time_limit)?;
        positive("tol_gap_abs", self.tol_gap_abs)?;
        positive("tol_gap_rel", self.tol_gap_rel)?;
        positive("tol_feas", self.tol_feas)?;
        positive("tol_infeas_abs", self.tol_infeas_abs)?;
        positive("tol_infeas_rel", self.tol_infeas_rel)?;
        Ok(())
    }

    fn to_clarabel(&self) -> Result<DefaultSettings<f64>, MpcError> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(self.max_iterations)
            .time_limit(self.time_limit)
            .tol_gap_abs(self.tol_gap_abs)
            .tol_gap_rel(self.tol_gap_rel)
            .tol_feas(self.tol_feas)
            .tol_infeas_abs(self.tol_infeas_abs)
            .tol_infeas_rel(self.tol_infeas_rel)
            .build()
            .map_err(|e| MpcError::Clarabel(format!("settings: {e}")))
    }
}

/// Which bounds of a two-sided row are present; fixes the cone structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RowKind {
    Free,
    Lower,
    Upper,
    Both,
    Equality,
}

impl RowKind {
    #[inline]
    fn of(lo: f64, hi: f64) -> Self {
        if lo == hi {
            RowKind::Equality
        } else {
            match (lo.is_finite(), hi.is_finite()) {
                (false, false) => RowKind::Free,
                (true, false) => RowKind::Lower,
                (false, true) => RowKind::Upper,
                (true, true) => RowKind::Both,
            }
        }
    }
}

/// One cone row of the Clarabel problem: which original row, and which bound with which sign.
#[derive(Clone, Copy, Debug)]
struct ConeRow {
    row: usize,
    side: Side,
}

/// The QP `min ½zᵀHz + gᵀz s.t. lo ≤ Az ≤ hi` solved by Clarabel's interior-point method.
///
/// ```
/// use faer::mat;
/// use mca_mpc::clarabel_backend::{ClarabelSettings, ClarabelSolver};
/// use mca_mpc::{QpSolver, QpStatus};
///
/// // min ½(z0² + z1²) − z0 − z1  s.t.  z0 + z1 ≤ 1  → z = (½, ½)
/// let h = mat![[1.0, 0.0], [0.0, 1.0]];
/// let a = mat![[1.0, 1.0]];
/// let mut qp = ClarabelSolver::new(h.as_ref(), a.as_ref(), ClarabelSettings::default()).unwrap();
/// let info = qp.solve(&[-1.0, -1.0], &[f64::NEG_INFINITY], &[1.0]).unwrap();
/// assert_eq!(info.status, QpStatus::Solved);
/// assert!((qp.solution()[0] - 0.5).abs() < 1e-6);
/// ```
pub struct ClarabelSolver {
    n: usize,
    m: usize,
    h: Mat<f64>,
    /// Lower Cholesky factor of `H`, used when no cone row is present (unconstrained solve).
    l: Mat<f64>,
    a: Mat<f64>,
    p_csc: CscMatrix<f64>,
    settings: ClarabelSettings,
    kinds: Vec<RowKind>,
    cone_rows: Vec<ConeRow>,
    solver: Option<DefaultSolver<f64>>,
    b: Vec<f64>,
    /// Copy of `g` (Clarabel's `update_q` takes a `Vec`).
    q: Vec<f64>,
    z: Vec<f64>,
    active: Vec<ActiveConstraint>,
}

impl std::fmt::Debug for ClarabelSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClarabelSolver")
            .field("n", &self.n)
            .field("m", &self.m)
            .field("cone_rows", &self.cone_rows.len())
            .field("settings", &self.settings)
            .finish()
    }
}

impl ClarabelSolver {
    /// Sets up the backend for fixed `H` (n×n, symmetric positive definite) and `A` (m×n).
    ///
    /// # Errors
    /// [`MpcError::InvalidHessian`] (not square / not symmetric / not positive definite),
    /// [`MpcError::Dimension`] (`A` has not `n` columns, `n = 0`), [`MpcError::NonFinite`],
    /// [`MpcError::InvalidSetting`], [`MpcError::Clarabel`].
    pub fn new(
        h: MatRef<'_, f64>,
        a: MatRef<'_, f64>,
        settings: ClarabelSettings,
    ) -> Result<Self, MpcError> {
        settings.validate()?;
        let (hs, l) = validate_hessian(h)?;
        let n = hs.nrows();
        validate_constraints(a, n)?;
        let m = a.nrows();
        // Upper triangle of H in CSC form.
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for j in 0..n {
            for i in 0..=j {
                let v = hs[(i, j)];
                if v != 0.0 {
                    rowval.push(i);
                    nzval.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        let p_csc = CscMatrix::new(n, n, colptr, rowval, nzval);
        let mut s = Self {
            n,
            m,
            h: hs,
            l,
            a: a.to_owned(),
            p_csc,
            settings,
            kinds: vec![RowKind::Both; m],
            cone_rows: Vec::with_capacity(2 * m),
            solver: None,
            b: Vec::with_capacity(2 * m),
            q: vec![0.0; n],
            z: vec![0.0; n],
            active: Vec::with_capacity(2 * m),
        };
        s.rebuild(&vec![0.0; n])?;
        Ok(s)
    }

    /// The settings in use.
    pub fn settings(&self) -> &ClarabelSettings {
        &self.settings
    }

    /// Builds the cone rows and the Clarabel solver for the current `self.kinds`.
    fn rebuild(&mut self, g: &[f64]) -> Result<(), MpcError> {
        self.cone_rows.clear();
        // Zero-cone rows first, then the non-negative ones.
        for (i, k) in self.kinds.iter().enumerate() {
            if *k == RowKind::Equality {
                self.cone_rows.push(ConeRow {
                    row: i,
                    side: Side::Equality,
                });
            }
        }
        let n_eq = self.cone_rows.len();
        for (i, k) in self.kinds.iter().enumerate() {
            if matches!(k, RowKind::Upper | RowKind::Both) {
                self.cone_rows.push(ConeRow {
                    row: i,
                    side: Side::Upper,
                });
            }
            if matches!(k, RowKind::Lower | RowKind::Both) {
                self.cone_rows.push(ConeRow {
                    row: i,
                    side: Side::Lower,
                });
            }
        }
        let p = self.cone_rows.len();
        self.b.clear();
        self.b.resize(p, 0.0);
        if p == 0 {
            self.solver = None;
            return Ok(());
        }
        let mut colptr = Vec::with_capacity(self.n + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for j in 0..self.n {
            for (k, cr) in self.cone_rows.iter().enumerate() {
                let v = self.a[(cr.row, j)];
                if v != 0.0 {
                    rowval.push(k);
                    nzval.push(if cr.side == Side::Lower { -v } else { v });
                }
            }
            colptr.push(rowval.len());
        }
        let a_csc = CscMatrix::new(p, self.n, colptr, rowval, nzval);
        let mut cones = Vec::with_capacity(2);
        if n_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_eq));
        }
        if p > n_eq {
            cones.push(SupportedConeT::NonnegativeConeT(p - n_eq));
        }
        let solver = DefaultSolver::new(
            &self.p_csc,
            g,
            &a_csc,
            &self.b,
            &cones,
            self.settings.to_clarabel()?,
        )
        .map_err(|e| MpcError::Clarabel(format!("set-up: {e}")))?;
        self.solver = Some(solver);
        Ok(())
    }

    /// `z = −H⁻¹ g` through the stored Cholesky factor (no cone rows at all).
    fn solve_unconstrained(&mut self, g: &[f64]) {
        let n = self.n;
        let l = &self.l;
        let z = &mut self.z;
        for i in 0..n {
            let mut s = -g[i];
            for k in 0..i {
                s -= l[(i, k)] * z[k];
            }
            z[i] = s / l[(i, i)];
        }
        for i in (0..n).rev() {
            let mut s = z[i];
            for k in (i + 1)..n {
                s -= l[(k, i)] * z[k];
            }
            z[i] = s / l[(i, i)];
        }
    }
}

impl QpSolver for ClarabelSolver {
    fn num_variables(&self) -> usize {
        self.n
    }

    fn num_constraints(&self) -> usize {
        self.m
    }

    fn solve(&mut self, g: &[f64], lo: &[f64], hi: &[f64]) -> Result<SolveInfo, MpcError> {
        validate_data(g, lo, hi, self.n, self.m)?;
        let mut changed = false;
        for (i, k) in self.kinds.iter_mut().enumerate() {
            let kind = RowKind::of(lo[i], hi[i]);
            if kind != *k {
                *k = kind;
                changed = true;
            }
        }
        if changed {
            self.rebuild(g)?;
        }
        for (b, cr) in self.b.iter_mut().zip(&self.cone_rows) {
            *b = match cr.side {
                Side::Equality => lo[cr.row],
                Side::Upper => hi[cr.row],
                Side::Lower => -lo[cr.row],
            };
        }
        self.q.copy_from_slice(g);
        self.active.clear();
        let Some(solver) = self.solver.as_mut() else {
            self.solve_unconstrained(g);
            return Ok(SolveInfo {
                status: QpStatus::Solved,
                iterations: 0,
                objective: objective(self.h.as_ref(), g, &self.z),
            });
        };
        solver
            .update_q(&self.q)
            .map_err(|e| MpcError::Clarabel(format!("update_q: {e}")))?;
        solver
            .update_b(&self.b)
            .map_err(|e| MpcError::Clarabel(format!("update_b: {e}")))?;
        solver.solve();
        let sol = &solver.solution;
        let status = match sol.status {
            SolverStatus::Solved => QpStatus::Solved,
            SolverStatus::AlmostSolved if self.settings.accept_almost_solved => QpStatus::Solved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                QpStatus::Infeasible
            }
            SolverStatus::MaxIterations | SolverStatus::MaxTime => QpStatus::IterationLimit,
            _ => QpStatus::NumericalError,
        };
        self.z.copy_from_slice(&sol.x);
        if status == QpStatus::Solved {
            for (k, cr) in self.cone_rows.iter().enumerate() {
                if cr.side == Side::Equality || sol.z[k] > sol.s[k] {
                    self.active.push(ActiveConstraint {
                        row: cr.row,
                        side: cr.side,
                    });
                }
            }
        }
        Ok(SolveInfo {
            status,
            iterations: sol.iterations as usize,
            objective: objective(self.h.as_ref(), g, &self.z),
        })
    }

    fn solution(&self) -> &[f64] {
        &self.z
    }

    fn active_set(&self) -> &[ActiveConstraint] {
        &self.active
    }

    fn reset(&mut self) {
        // Clarabel has no warm start: nothing to forget.
    }

    fn name(&self) -> &'static str {
        "clarabel"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    fn assert_send<T: Send>() {}

    #[test]
    fn is_send() {
        assert_send::<ClarabelSolver>();
    }

    #[test]
    fn box_qp_and_pattern_changes() {
        // min ½|z|² − (2, 2)ᵀz  with  z0 ≤ 1, z1 free, then z1 = 0.5 (equality), then all free.
        let h = mat![[1.0, 0.0], [0.0, 1.0]];
        let a = mat![[1.0, 0.0], [0.0, 1.0]];
        let mut qp = ClarabelSolver::new(h.as_ref(), a.as_ref(), ClarabelSettings::default())
            .expect("valid problem");
        let inf = f64::INFINITY;
        let info = qp.solve(&[-2.0, -2.0], &[-inf, -inf], &[1.0, inf]).unwrap();
        assert_eq!(info.status, QpStatus::Solved);
        assert!((qp.solution()[0] - 1.0).abs() < 1e-6);
        assert!((qp.solution()[1] - 2.0).abs() < 1e-6);
        assert_eq!(
            qp.active_set(),
            &[ActiveConstraint {
                row: 0,
                side: Side::Upper
            }]
        );
        let info = qp.solve(&[-2.0, -2.0], &[-inf, 0.5], &[1.0, 0.5]).unwrap();
        assert_eq!(info.status, QpStatus::Solved);
        assert!((qp.solution()[1] - 0.5).abs() < 1e-6);
        let info = qp.solve(&[-2.0, -2.0], &[-inf, -inf], &[inf, inf]).unwrap();
        assert_eq!(info.status, QpStatus::Solved);
        assert!((qp.solution()[0] - 2.0).abs() < 1e-12);
        assert!((info.objective + 4.0).abs() < 1e-12);
    }

    #[test]
    fn infeasible_rows() {
        // z0 + z1 ≥ 2 and z0 + z1 ≤ 1.
        let h = mat![[2.0, 0.0], [0.0, 2.0]];
        let a = mat![[1.0, 1.0], [1.0, 1.0]];
        let mut qp = ClarabelSolver::new(h.as_ref(), a.as_ref(), ClarabelSettings::default())
            .expect("valid problem");
        let inf = f64::INFINITY;
        let info = qp.solve(&[0.0, 0.0], &[2.0, -inf], &[inf, 1.0]).unwrap();
        assert_eq!(info.status, QpStatus::Infeasible);
    }

    #[test]
    fn bad_input() {
        let h = mat![[1.0, 2.0], [0.0, 1.0]];
        let a = mat![[1.0, 1.0]];
        let e = ClarabelSolver::new(h.as_ref(), a.as_ref(), ClarabelSettings::default());
        assert!(matches!(e, Err(MpcError::InvalidHessian { .. })));
        let h = mat![[1.0, 0.0], [0.0, 1.0]];
        let mut qp =
            ClarabelSolver::new(h.as_ref(), a.as_ref(), ClarabelSettings::default()).unwrap();
        assert!(matches!(
            qp.solve(&[0.0], &[0.0], &[1.0]),
            Err(MpcError::Dimension { .. })
        ));
        assert!(matches!(
            qp.solve(&[0.0, 0.0], &[2.0], &[1.0]),
            Err(MpcError::InvertedBounds { row: 0, .. })
        ));
        assert!(matches!(
            qp.solve(&[0.0, f64::NAN], &[0.0], &[1.0]),
            Err(MpcError::NonFinite { .. })
        ));
    }
}
