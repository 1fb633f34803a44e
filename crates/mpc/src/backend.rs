//! Choosing a QP backend: [`SolverKind`] names the solver, [`Backend`] is a solver with its
//! settings and builds it behind `Box<dyn QpSolver + Send>`.

#[cfg(feature = "clarabel")]
use crate::clarabel_backend::{ClarabelSettings, ClarabelSolver};
use crate::condensed::Condensed;
use crate::error::MpcError;
use crate::native::{NativeMpcSolver, NativeSettings, NativeSolver};
use crate::qp::QpSolver;
use faer::MatRef;

/// Which QP solver: the choice alone, without settings ([`Backend::kind`]; a configuration
/// names it, [`SolverKind::backend`] gives the solver with default settings).
///
/// With feature `serde` it (de)serialises as `"native"` / `"clarabel"`; with feature `clap` it
/// is a `clap::ValueEnum` (`mca --solver`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SolverKind {
    /// The native dense dual active-set solver (warm-started; the real-time one; the default).
    #[default]
    #[cfg_attr(
        feature = "clap",
        value(help = "The workspace's dense dual active-set solver")
    )]
    Native,
    /// The Clarabel interior-point solver (feature `clarabel`, on by default).
    #[cfg(feature = "clarabel")]
    #[cfg_attr(
        feature = "clap",
        value(help = "The Clarabel interior-point solver (about 1000× slower per step)")
    )]
    Clarabel,
}

impl SolverKind {
    /// `"native"` or `"clarabel"`.
    pub fn as_str(self) -> &'static str {
        match self {
            SolverKind::Native => "native",
            #[cfg(feature = "clarabel")]
            SolverKind::Clarabel => "clarabel",
        }
    }

    /// The solver with its default settings.
    pub fn backend(self) -> Backend {
        match self {
            SolverKind::Native => Backend::native(),
            #[cfg(feature = "clarabel")]
            SolverKind::Clarabel => Backend::clarabel(),
        }
    }
}

/// Which QP solver an [`crate::Mpc`] uses, with its settings.
#[derive(Clone, Debug)]
pub enum Backend {
    /// The native dense dual active-set solver (the real-time one; the default).
    Native(NativeSettings),
    /// The Clarabel interior-point backend (robust, slower; for cross-checks; feature
    /// `clarabel`, on by default).
    #[cfg(feature = "clarabel")]
    Clarabel(ClarabelSettings),
}

impl Default for Backend {
    /// `Backend::Native(NativeSettings::default())`.
    fn default() -> Self {
        Backend::Native(NativeSettings::default())
    }
}

impl Backend {
    /// The native solver with default settings.
    pub fn native() -> Self {
        Backend::Native(NativeSettings::default())
    }

    /// The Clarabel backend with default settings (feature `clarabel`).
    #[cfg(feature = "clarabel")]
    pub fn clarabel() -> Self {
        Backend::Clarabel(ClarabelSettings::default())
    }

    /// Which solver it is.
    pub fn kind(&self) -> SolverKind {
        match self {
            Backend::Native(_) => SolverKind::Native,
            #[cfg(feature = "clarabel")]
            Backend::Clarabel(_) => SolverKind::Clarabel,
        }
    }

    /// Short name (`"native"`, `"clarabel"`; [`SolverKind::as_str`]).
    pub fn name(&self) -> &'static str {
        self.kind().as_str()
    }

    /// Sets up the chosen solver for fixed `H` and `A`.
    ///
    /// # Errors
    /// Whatever the solver's constructor reports (e.g. [`MpcError::InvalidHessian`]).
    pub fn build(
        &self,
        h: MatRef<'_, f64>,
        a: MatRef<'_, f64>,
    ) -> Result<Box<dyn QpSolver + Send>, MpcError> {
        Ok(match self {
            Backend::Native(s) => Box::new(NativeSolver::new(h, a, s.clone())?),
            #[cfg(feature = "clarabel")]
            Backend::Clarabel(s) => Box::new(ClarabelSolver::new(h, a, s.clone())?),
        })
    }
}

impl Backend {
    /// Sets up the hard solver of an [`crate::Mpc`] on `problem.h()` and `a` (the rows `keep`
    /// of `problem.a()`, `None`: all), with whatever capabilities the backend offers
    /// ([`QpSolver::parametric_mut`]; the native one prepares its fast path here).
    ///
    /// # Errors
    /// As [`Backend::build`], and as [`crate::ParametricSolver::prepare`].
    pub(crate) fn build_for_mpc(
        &self,
        problem: &Condensed,
        a: MatRef<'_, f64>,
        keep: Option<&[usize]>,
    ) -> Result<Box<dyn QpSolver + Send>, MpcError> {
        Ok(match self {
            Backend::Native(s) => Box::new(NativeMpcSolver::new(problem, a, keep, s.clone())?),
            #[allow(unreachable_patterns)]
            other => other.build(problem.h(), a)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kind_and_backend_agree() {
        let kinds = [
            SolverKind::Native,
            #[cfg(feature = "clarabel")]
            SolverKind::Clarabel,
        ];
        for kind in kinds.iter().copied() {
            assert_eq!(kind.backend().kind(), kind);
            assert_eq!(kind.backend().name(), kind.as_str());
        }
        assert_eq!(Backend::default().kind(), SolverKind::default());
        #[cfg(feature = "clarabel")]
        assert_eq!(Backend::clarabel().kind(), SolverKind::Clarabel);
    }
}
