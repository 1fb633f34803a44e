//! [`NativeSettings`]: tolerances, limits and switches of the [`super::NativeSolver`].

use crate::error::MpcError;

/// Settings of the [`NativeSolver`](super::NativeSolver), built in the builder style:
/// `NativeSettings::default().max_iterations(200).primal_tol(1e-10)`.
#[derive(Clone, Debug, PartialEq)]
pub struct NativeSettings {
    /// Maximum number of working-set changes per solve (default 10 000); reaching it gives
    /// [`QpStatus::IterationLimit`](crate::QpStatus::IterationLimit).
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
    /// [`NativeSolver::screening_rank`](super::NativeSolver::screening_rank)) at set-up (default `false`). It costs two `m n²`
    /// products and an `n × n` eigendecomposition at set-up and `O(p)` per uncertain row per
    /// check; measured on the MPC replay of `crates/bench/benches/mpc_step.rs` it no longer pays for itself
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

    pub(super) fn validate(&self) -> Result<(), MpcError> {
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
