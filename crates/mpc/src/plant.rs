//! The discrete linear time-invariant plant the MPC predicts with (paper eq. 2, with feed-through).
//!
//! ```text
//! x(k+1) = A x(k) + B u(k)
//! y(k)   = C x(k) + D u(k)
//! ```
//!
//! The paper writes `y = C x` (eq. 2.b); docs/model.md §3 keeps `D` because the semicircular
//! canal model is biproper. `D = 0` recovers the paper's model.

use crate::error::MpcError;
use faer::{Mat, MatRef};
use mca_lti::{Lti, LtiError};

/// A discrete LTI model `x⁺ = A x + B u`, `y = C x + D u` with `nx` states, `nu` inputs and `ny`
/// outputs.
///
/// All four matrices are validated at construction: consistent dimensions, every entry finite and
/// at least one state, input and output. The matrices and the state and output equations are
/// those of [`mca_lti::Lti`], the type the vestibular models use too.
#[derive(Clone, Debug)]
pub struct Plant {
    sys: Lti,
}

/// [`MpcError`] for an [`LtiError`] of the matrices `(a, b, c, d)`.
fn plant_error(e: LtiError, rows_of: impl Fn(&str) -> usize) -> MpcError {
    match e {
        LtiError::NotSquare { rows, cols } => MpcError::Dimension {
            what: "A".into(),
            expected: format!("{rows}x{rows}"),
            got: format!("{rows}x{cols}"),
        },
        LtiError::Shape {
            matrix,
            expected,
            got,
        } => MpcError::Dimension {
            what: matrix.into(),
            expected: format!("{}x{}", expected.0, expected.1),
            got: format!("{}x{}", got.0, got.1),
        },
        LtiError::NonFinite {
            matrix,
            row,
            col,
            value,
        } => MpcError::NonFinite {
            what: format!("{matrix}[({row}, {col})]"),
            index: row + col * rows_of(matrix),
            value,
        },
    }
}

/// Checks that a slice has length `len` and only finite entries.
pub(crate) fn check_vec(what: &str, v: &[f64], len: usize) -> Result<(), MpcError> {
    if v.len() != len {
        return Err(MpcError::Dimension {
            what: what.to_string(),
            expected: len.to_string(),
            got: v.len().to_string(),
        });
    }
    if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(MpcError::NonFinite {
            what: what.to_string(),
            index,
            value,
        });
    }
    Ok(())
}

impl Plant {
    /// Builds `x⁺ = A x + B u`, `y = C x + D u`.
    ///
    /// # Errors
    /// [`MpcError::Dimension`] if `A` is not square, `B`, `C`, `D` do not match it, or a
    /// dimension is zero; [`MpcError::NonFinite`] for a NaN or infinite entry.
    pub fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
    ) -> Result<Self, MpcError> {
        let nx = a.nrows();
        let nu = b.ncols();
        let ny = c.nrows();
        if nx == 0 || nu == 0 || ny == 0 {
            return Err(MpcError::Dimension {
                what: "plant (nx, nu, ny)".into(),
                expected: "all >= 1".into(),
                got: format!("({nx}, {nu}, {ny})"),
            });
        }
        let rows_of = |m: &str| match m {
            "A" | "B" => nx,
            _ => ny,
        };
        let sys = Lti::new(a.to_owned(), b.to_owned(), c.to_owned(), d.to_owned())
            .map_err(|e| plant_error(e, rows_of))?;
        Ok(Self { sys })
    }

    /// Builds a strictly proper plant (`D = 0`), the paper's eq. 2.
    ///
    /// # Errors
    /// As [`Plant::new`].
    pub fn strictly_proper(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
    ) -> Result<Self, MpcError> {
        let d = Mat::<f64>::zeros(c.nrows(), b.ncols());
        Self::new(a, b, c, d.as_ref())
    }

    /// The matrices, as the shared state-space type.
    pub fn system(&self) -> &Lti {
        &self.sys
    }
    /// Number of states `nx`.
    pub fn nx(&self) -> usize {
        self.sys.n_states()
    }
    /// Number of inputs `nu`.
    pub fn nu(&self) -> usize {
        self.sys.n_inputs()
    }
    /// Number of outputs `ny`.
    pub fn ny(&self) -> usize {
        self.sys.n_outputs()
    }
    /// State matrix `A` (nx×nx).
    pub fn a(&self) -> MatRef<'_, f64> {
        self.sys.a()
    }
    /// Input matrix `B` (nx×nu).
    pub fn b(&self) -> MatRef<'_, f64> {
        self.sys.b()
    }
    /// Output matrix `C` (ny×nx).
    pub fn c(&self) -> MatRef<'_, f64> {
        self.sys.c()
    }
    /// Feed-through matrix `D` (ny×nu).
    pub fn d(&self) -> MatRef<'_, f64> {
        self.sys.d()
    }

    /// One step of the state equation: `x_next = A x + B u`. Allocates nothing.
    ///
    /// # Errors
    /// [`MpcError::Dimension`] for wrong lengths, [`MpcError::NonFinite`] for a NaN in `x` or `u`.
    pub fn step(&self, x: &[f64], u: &[f64], x_next: &mut [f64]) -> Result<(), MpcError> {
        check_vec("x", x, self.nx())?;
        check_vec("u", u, self.nu())?;
        check_len("x_next", x_next.len(), self.nx())?;
        self.sys.state_update(x, u, x_next);
        Ok(())
    }

    /// The output equation: `y = C x + D u`. Allocates nothing.
    ///
    /// # Errors
    /// As [`Plant::step`].
    pub fn output(&self, x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), MpcError> {
        check_vec("x", x, self.nx())?;
        check_vec("u", u, self.nu())?;
        check_len("y", y.len(), self.ny())?;
        self.sys.output(x, u, y);
        Ok(())
    }
}

pub(crate) fn check_len(what: &str, got: usize, expected: usize) -> Result<(), MpcError> {
    if got != expected {
        return Err(MpcError::Dimension {
            what: what.to_string(),
            expected: expected.to_string(),
            got: got.to_string(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_shapes_and_nan() {
        let a = faer::mat![[1.0, 0.1], [0.0, 1.0]];
        let b = faer::mat![[0.0], [0.1]];
        let c = faer::mat![[1.0, 0.0]];
        let d = faer::mat![[0.0]];
        assert!(Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).is_ok());
        let bad_b = faer::mat![[0.0], [0.1], [0.2]];
        assert!(matches!(
            Plant::new(a.as_ref(), bad_b.as_ref(), c.as_ref(), d.as_ref()),
            Err(MpcError::Dimension { .. })
        ));
        let bad_d = faer::mat![[0.0, 1.0]];
        assert!(matches!(
            Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), bad_d.as_ref()),
            Err(MpcError::Dimension { .. })
        ));
        let nan_a = faer::mat![[1.0, f64::NAN], [0.0, 1.0]];
        assert!(matches!(
            Plant::new(nan_a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()),
            Err(MpcError::NonFinite { .. })
        ));
        let p = Plant::strictly_proper(a.as_ref(), b.as_ref(), c.as_ref()).unwrap();
        let mut xn = [0.0; 2];
        p.step(&[1.0, 2.0], &[3.0], &mut xn).unwrap();
        assert_eq!(xn, [1.2, 2.3]);
        assert!(p.step(&[1.0, f64::NAN], &[3.0], &mut xn).is_err());
        assert!(p.step(&[1.0], &[3.0], &mut xn).is_err());
    }
}
