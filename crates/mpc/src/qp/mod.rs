//! The QP interface shared by every backend.
//!
//! Every solver here solves the dense, strictly convex quadratic programme
//!
//! ```text
//! minimise   ½ zᵀ H z + gᵀ z
//! subject to lo ≤ A z ≤ hi            (two-sided rows; ±∞ allowed on either side)
//! ```
//!
//! where `H` (n×n, symmetric positive definite) and `A` (m×n) are fixed when the solver is set up
//! (once per MPC horizon) and `g`, `lo`, `hi` change at every call (every control step).
//! An equality row has `lo == hi`.

mod capability;
pub(crate) mod validate;

pub use capability::{ParametricSolver, SlackRow};

use crate::error::MpcError;
use faer::MatRef;

/// Termination status of one QP solve (in the style of clarabel's `SolverStatus`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum QpStatus {
    /// An optimal solution was found to the solver's tolerances.
    Solved,
    /// The constraints admit no point: `{z : lo ≤ A z ≤ hi}` is empty.
    Infeasible,
    /// The iteration cap was reached before optimality; the returned point is the last iterate
    /// and must not be trusted as optimal.
    IterationLimit,
    /// The solver stopped on a numerical problem (e.g. a singular working-set factorisation).
    NumericalError,
}

impl QpStatus {
    /// `true` only for [`QpStatus::Solved`].
    pub fn is_solved(self) -> bool {
        matches!(self, QpStatus::Solved)
    }
}

/// Which side of a two-sided row `lo_i ≤ a_iᵀ z ≤ hi_i` is held active.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// `a_iᵀ z = lo_i`.
    Lower,
    /// `a_iᵀ z = hi_i`.
    Upper,
    /// `lo_i == hi_i`: an equality row.
    Equality,
}

/// One active constraint: row index into `A` and the side held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ActiveConstraint {
    /// Row of `A`.
    pub row: usize,
    /// Which bound is active.
    pub side: Side,
}

/// Summary of one solve. The solution itself is read through [`QpSolver::solution`], so that a
/// solve allocates nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveInfo {
    /// How the solve ended.
    pub status: QpStatus,
    /// Iterations taken (active-set changes for the native solver, interior-point iterations for
    /// Clarabel).
    pub iterations: usize,
    /// Objective `½ zᵀHz + gᵀz` at the returned point.
    pub objective: f64,
}

/// A solver for the QP family above with fixed `H` and `A`.
///
/// Implementations are constructed from `(H, A)` (validated: square, symmetric, positive definite,
/// matching dimensions, finite) and then called once per control step. Consecutive calls
/// warm-start from the previous call's working set / solution.
pub trait QpSolver {
    /// Number of decision variables `n`.
    fn num_variables(&self) -> usize;

    /// Number of constraint rows `m`.
    fn num_constraints(&self) -> usize;

    /// Solve with linear term `g` (length n) and bounds `lo`, `hi` (length m).
    ///
    /// Returns an error for bad data (wrong lengths, NaN, `lo > hi`); an infeasible problem is
    /// **not** an error but a [`QpStatus::Infeasible`] status.
    fn solve(&mut self, g: &[f64], lo: &[f64], hi: &[f64]) -> Result<SolveInfo, MpcError>;

    /// The solution of the last call to [`QpSolver::solve`] (length n).
    fn solution(&self) -> &[f64];

    /// The active set at the solution of the last call (empty for a solver that has none).
    fn active_set(&self) -> &[ActiveConstraint];

    /// Forget the warm start: the next call starts cold.
    fn reset(&mut self);

    /// Short name of the backend, for reports (`"native"`, `"clarabel"`).
    fn name(&self) -> &'static str;

    /// The parametric fast path, if the solver has one (see [`ParametricSolver`]; default:
    /// none, [`crate::Mpc`] then fills `g`, `lo`, `hi` and calls [`QpSolver::solve`]).
    fn parametric_mut(&mut self) -> Option<&mut dyn ParametricSolver> {
        None
    }

    /// The solver of this problem augmented with `num_slacks` slack variables: Hessian
    /// `blockdiag(H, μ I)` (`mu` = μ > 0) and one row per entry of `rows` (a row of this
    /// solver's `A` and/or one slack entry, [`SlackRow`]), set up from this solver's own set-up
    /// (e.g. its factor of `H`) instead of from scratch. Default: `None` (not offered; the
    /// caller builds the softened solver from its matrices).
    fn with_slacks(
        &self,
        num_slacks: usize,
        mu: f64,
        rows: &[SlackRow],
    ) -> Option<Box<dyn QpSolver + Send>> {
        let _ = (num_slacks, mu, rows);
        None
    }

    /// The concrete solver, for a caller that needs what only it offers (e.g.
    /// [`crate::native::NativeSolver::stats`]); default `None`.
    fn as_any(&self) -> Option<&dyn std::any::Any> {
        None
    }
}

/// Objective `½ zᵀHz + gᵀz`, a helper shared by the backends and tests.
pub fn objective(h: MatRef<'_, f64>, g: &[f64], z: &[f64]) -> f64 {
    let n = z.len();
    let mut quad = 0.0;
    for j in 0..n {
        let mut hz = 0.0;
        for i in 0..n {
            hz += h[(i, j)] * z[i];
        }
        quad += z[j] * hz;
    }
    0.5 * quad + g.iter().zip(z).map(|(a, b)| a * b).sum::<f64>()
}
