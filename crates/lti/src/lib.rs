//! The state-space matrices of a linear time-invariant model,
//!
//! ```text
//! x⁺ = A x + B u   (or ẋ = A x + B u),      y = C x + D u,
//! ```
//!
//! shared by the vestibular models (`mca-vestibular`'s `StateSpace` and `DiscreteStateSpace`,
//! continuous and discrete) and the plant of the MPC (`mca-mpc`'s `Plant`): one validation
//! (consistent dimensions, finite entries) and one implementation of the state and output
//! equations. Each crate keeps its own error type and maps [`LtiError`] into it.

use faer::{Mat, MatRef};

/// What is wrong with a set of matrices.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LtiError {
    /// `A` is not square.
    #[error("A is not square: {rows}x{cols}")]
    NotSquare {
        /// Rows of `A`.
        rows: usize,
        /// Columns of `A`.
        cols: usize,
    },
    /// A matrix does not fit `A` (`B`: `n×m`, `C`: `p×n`, `D`: `p×m` with `n` from `A`, `m`
    /// the columns of `B`, `p` the rows of `C`).
    #[error("{matrix} is {}x{}, expected {}x{}", got.0, got.1, expected.0, expected.1)]
    Shape {
        /// `"B"`, `"C"` or `"D"`.
        matrix: &'static str,
        /// `(rows, cols)` it must have.
        expected: (usize, usize),
        /// `(rows, cols)` it has.
        got: (usize, usize),
    },
    /// An entry is NaN or infinite (the first in row-major order of the first such matrix).
    #[error("{matrix}[({row}, {col})] is not finite: {value}")]
    NonFinite {
        /// `"A"`, `"B"`, `"C"` or `"D"`.
        matrix: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The entry.
        value: f64,
    },
}

/// The matrices `(A, B, C, D)` of an LTI model with `n` states, `m` inputs and `p` outputs,
/// validated: `A` is `n×n`, `B` `n×m`, `C` `p×n`, `D` `p×m`, every entry finite. Zero
/// dimensions are allowed here (a user that needs at least one state, input or output checks
/// it itself).
#[derive(Debug, Clone)]
pub struct Lti {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
}

/// Checks the dimensions (`A` square, then the shapes of `B`, `C`, `D`) and then the entries
/// (of `A`, `B`, `C`, `D` in turn, row-major).
///
/// # Errors
/// The first problem found, as an [`LtiError`].
pub fn validate(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
) -> Result<(), LtiError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LtiError::NotSquare {
            rows: n,
            cols: a.ncols(),
        });
    }
    let (m, p) = (b.ncols(), c.nrows());
    for (matrix, x, expected) in [("B", b, (n, m)), ("C", c, (p, n)), ("D", d, (p, m))] {
        let got = (x.nrows(), x.ncols());
        if got != expected {
            return Err(LtiError::Shape {
                matrix,
                expected,
                got,
            });
        }
    }
    for (matrix, x) in [("A", a), ("B", b), ("C", c), ("D", d)] {
        for row in 0..x.nrows() {
            for col in 0..x.ncols() {
                let value = x[(row, col)];
                if !value.is_finite() {
                    return Err(LtiError::NonFinite {
                        matrix,
                        row,
                        col,
                        value,
                    });
                }
            }
        }
    }
    Ok(())
}

impl Lti {
    /// Validates and takes the matrices ([`validate`]).
    ///
    /// # Errors
    /// As [`validate`].
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<Self, LtiError> {
        validate(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref())?;
        Ok(Self { a, b, c, d })
    }

    /// Takes matrices the caller has built consistent and finite (checked in debug builds).
    pub fn from_parts_unchecked(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Self {
        debug_assert!(validate(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).is_ok());
        Self { a, b, c, d }
    }

    /// State matrix `A` (`n×n`).
    pub fn a(&self) -> MatRef<'_, f64> {
        self.a.as_ref()
    }
    /// Input matrix `B` (`n×m`).
    pub fn b(&self) -> MatRef<'_, f64> {
        self.b.as_ref()
    }
    /// Output matrix `C` (`p×n`).
    pub fn c(&self) -> MatRef<'_, f64> {
        self.c.as_ref()
    }
    /// Feed-through matrix `D` (`p×m`).
    pub fn d(&self) -> MatRef<'_, f64> {
        self.d.as_ref()
    }
    /// Number of states `n`.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs `m`.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs `p`.
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }

    /// The state equation `x_next = A x + B u` (each entry summed over `x` then over `u`, in
    /// index order). Allocates nothing.
    ///
    /// # Panics
    /// If a slice is shorter than its dimension (callers check the lengths first).
    pub fn state_update(&self, x: &[f64], u: &[f64], x_next: &mut [f64]) {
        affine_rows(self.a.as_ref(), self.b.as_ref(), x, u, x_next);
    }

    /// The output equation `y = C x + D u` (summed as [`Lti::state_update`]). Allocates nothing.
    ///
    /// # Panics
    /// If a slice is shorter than its dimension (callers check the lengths first).
    pub fn output(&self, x: &[f64], u: &[f64], y: &mut [f64]) {
        affine_rows(self.c.as_ref(), self.d.as_ref(), x, u, y);
    }
}

/// `out_i = Σ_j m[i, j] x_j + Σ_j k[i, j] u_j` for every row `i` of `m`.
fn affine_rows(m: MatRef<'_, f64>, k: MatRef<'_, f64>, x: &[f64], u: &[f64], out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate().take(m.nrows()) {
        let mut s = 0.0;
        for j in 0..m.ncols() {
            s += m[(i, j)] * x[j];
        }
        for j in 0..k.ncols() {
            s += k[(i, j)] * u[j];
        }
        *o = s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates_shapes_then_entries() {
        let a = faer::mat![[1.0, 0.1], [0.0, 1.0]];
        let b = faer::mat![[0.0], [0.1]];
        let c = faer::mat![[1.0, 0.0]];
        let d = faer::mat![[0.5]];
        let sys = Lti::new(a.clone(), b.clone(), c.clone(), d.clone()).unwrap();
        let (mut xn, mut y) = ([0.0; 2], [0.0; 1]);
        sys.state_update(&[1.0, 2.0], &[3.0], &mut xn);
        assert_eq!(xn, [1.0 + 0.1 * 2.0, 2.0 + 0.1 * 3.0]);
        sys.output(&[1.0, 2.0], &[3.0], &mut y);
        assert_eq!(y, [1.0 + 0.5 * 3.0]);
        let wide = faer::mat![[1.0, 0.0, 0.0]];
        assert_eq!(
            Lti::new(wide.clone(), b.clone(), c.clone(), d.clone()).unwrap_err(),
            LtiError::NotSquare { rows: 1, cols: 3 }
        );
        let bad_d = faer::mat![[0.0, 1.0]];
        assert_eq!(
            Lti::new(a.clone(), b.clone(), c.clone(), bad_d).unwrap_err(),
            LtiError::Shape {
                matrix: "D",
                expected: (1, 1),
                got: (1, 2)
            }
        );
        // A shape error is reported before a NaN elsewhere.
        let nan_a = faer::mat![[1.0, f64::NAN], [0.0, 1.0]];
        let bad_b = faer::mat![[0.0], [0.1], [0.2]];
        assert!(matches!(
            Lti::new(nan_a.clone(), bad_b, c.clone(), d.clone()),
            Err(LtiError::Shape { matrix: "B", .. })
        ));
        assert!(matches!(
            Lti::new(nan_a, b, c, d),
            Err(LtiError::NonFinite { matrix: "A", row: 0, col: 1, value }) if value.is_nan()
        ));
    }
}
