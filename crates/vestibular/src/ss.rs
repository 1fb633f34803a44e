//! Continuous and discrete state-space models (MIMO).

use faer::{Mat, MatRef, c64};

use crate::error::{Result, VestibularError};
use crate::expm::{check_finite, zoh};
use crate::filter::DiscreteFilter;
use mca_lti::{Lti, LtiError};

/// The accessors of a model holding its matrices in `sys` ([`Lti`]): `system`, `a`, `b`, `c`,
/// `d`, `n_states`, `n_inputs`, `n_outputs` (`$a`, `$b` name `A` and `B` in the docs).
macro_rules! lti_accessors {
    ($a:literal, $b:literal) => {
        /// The matrices, as the state-space type shared with the MPC plant.
        pub fn system(&self) -> &Lti {
            &self.sys
        }
        #[doc = concat!("State matrix `", $a, "` (`n×n`).")]
        pub fn a(&self) -> MatRef<'_, f64> {
            self.sys.a()
        }
        #[doc = concat!("Input matrix `", $b, "` (`n×m`).")]
        pub fn b(&self) -> MatRef<'_, f64> {
            self.sys.b()
        }
        /// Output matrix `C` (`p×n`).
        pub fn c(&self) -> MatRef<'_, f64> {
            self.sys.c()
        }
        /// Feed-through matrix `D` (`p×m`).
        pub fn d(&self) -> MatRef<'_, f64> {
            self.sys.d()
        }
        /// Number of states `n`.
        pub fn n_states(&self) -> usize {
            self.sys.n_states()
        }
        /// Number of inputs `m`.
        pub fn n_inputs(&self) -> usize {
            self.sys.n_inputs()
        }
        /// Number of outputs `p`.
        pub fn n_outputs(&self) -> usize {
            self.sys.n_outputs()
        }
    };
}

/// [`VestibularError`] for an [`LtiError`] (the dimensions or entries of `(A, B, C, D)`).
fn lti_error(e: LtiError, n: usize, m: usize) -> VestibularError {
    match e {
        LtiError::NotSquare { rows, cols } => VestibularError::NotSquare {
            what: "A",
            rows,
            cols,
        },
        LtiError::Shape {
            matrix,
            expected,
            got,
        } => {
            let (what, expected, got) = match matrix {
                "B" => (
                    "B rows (must equal the number of states)",
                    expected.0,
                    got.0,
                ),
                "C" => (
                    "C columns (must equal the number of states)",
                    expected.1,
                    got.1,
                ),
                _ if expected.0 != got.0 => (
                    "D rows (must equal the number of outputs)",
                    expected.0,
                    got.0,
                ),
                _ => (
                    "D columns (must equal the number of inputs)",
                    expected.1,
                    got.1,
                ),
            };
            VestibularError::DimensionMismatch {
                what,
                expected,
                got,
            }
        }
        LtiError::NonFinite {
            matrix,
            row,
            col,
            value,
        } => {
            let (what, cols) = match matrix {
                "A" => ("A matrix", n),
                "B" => ("B matrix", m),
                "C" => ("C matrix", n),
                _ => ("D matrix", m),
            };
            VestibularError::NonFinite {
                what,
                index: row * cols + col,
                value,
            }
        }
    }
}

/// The validated model of `(A, B, C, D)`.
fn lti(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<Lti> {
    let (n, m) = (a.nrows(), b.ncols());
    Lti::new(a, b, c, d).map_err(|e| lti_error(e, n, m))
}

/// Solves `(z I − A) X = B` for complex `z` by Gaussian elimination with partial pivoting and
/// returns `C X + D`. Small dense kernel; used only for frequency responses (not a hot path).
fn resolvent_response(sys: &Lti, z: c64) -> Result<Mat<c64>> {
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    for (index, value) in [z.re, z.im].into_iter().enumerate() {
        if !value.is_finite() {
            return Err(VestibularError::NonFinite {
                what: "evaluation point",
                index,
                value,
            });
        }
    }
    let n = a.nrows();
    let m = b.ncols();
    let mut lhs: Vec<Vec<c64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let diag = if i == j { z } else { c64::new(0.0, 0.0) };
                    diag - a[(i, j)]
                })
                .collect()
        })
        .collect();
    let mut rhs: Vec<Vec<c64>> = (0..n)
        .map(|i| (0..m).map(|j| c64::new(b[(i, j)], 0.0)).collect())
        .collect();
    let scale = lhs
        .iter()
        .flat_map(|r| r.iter().map(|x| x.norm()))
        .fold(0.0, f64::max);
    for k in 0..n {
        let piv = (k..n)
            .max_by(|&p, &q| lhs[p][k].norm().total_cmp(&lhs[q][k].norm()))
            .unwrap_or(k);
        if lhs[piv][k].norm() <= scale * 1e-14 || lhs[piv][k].norm() == 0.0 {
            return Err(VestibularError::EvaluationAtPole { re: z.re, im: z.im });
        }
        lhs.swap(k, piv);
        rhs.swap(k, piv);
        for i in (k + 1)..n {
            let f = lhs[i][k] / lhs[k][k];
            for j in k..n {
                let t = lhs[k][j];
                lhs[i][j] -= f * t;
            }
            for j in 0..m {
                let t = rhs[k][j];
                rhs[i][j] -= f * t;
            }
        }
    }
    for k in (0..n).rev() {
        for j in 0..m {
            let mut s = rhs[k][j];
            for l in (k + 1)..n {
                s -= lhs[k][l] * rhs[l][j];
            }
            rhs[k][j] = s / lhs[k][k];
        }
    }
    Ok(Mat::from_fn(c.nrows(), m, |i, j| {
        let mut s = c64::new(d[(i, j)], 0.0);
        for l in 0..n {
            s += c[(i, l)] * rhs[l][j];
        }
        s
    }))
}

/// Continuous-time linear state-space model `ẋ = A x + B u`, `y = C x + D u` (MIMO).
#[derive(Debug, Clone)]
pub struct StateSpace {
    sys: Lti,
}

impl StateSpace {
    /// Builds a model, checking that `A` is `n×n`, `B` is `n×m`, `C` is `p×n`, `D` is `p×m` and that
    /// every entry is finite.
    ///
    /// # Errors
    /// [`VestibularError::NotSquare`], [`VestibularError::DimensionMismatch`],
    /// [`VestibularError::NonFinite`].
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<Self> {
        Ok(Self {
            sys: lti(a, b, c, d)?,
        })
    }

    pub(crate) fn from_parts_unchecked(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Self {
        Self {
            sys: Lti::from_parts_unchecked(a, b, c, d),
        }
    }

    lti_accessors!("A", "B");

    /// Transfer matrix `G(s) = C (sI − A)⁻¹ B + D` at a complex point (`p×m`).
    ///
    /// # Errors
    /// [`VestibularError::EvaluationAtPole`] if `sI − A` is (numerically) singular;
    /// [`VestibularError::NonFinite`] if `s` is not finite.
    pub fn eval(&self, s: c64) -> Result<Mat<c64>> {
        resolvent_response(&self.sys, s)
    }

    /// Frequency response `G(jω)` at angular frequency `omega` (rad/s).
    ///
    /// # Errors
    /// As [`StateSpace::eval`].
    pub fn frequency_response(&self, omega: f64) -> Result<Mat<c64>> {
        self.eval(c64::new(0.0, omega))
    }

    /// Exact zero-order-hold discretisation with sample time `dt` (see [`zoh`]); `C` and `D` are
    /// unchanged, so a biproper model keeps its feed-through.
    ///
    /// # Errors
    /// [`VestibularError::InvalidSampleTime`] or a matrix-exponential failure.
    pub fn discretize(&self, dt: f64) -> Result<DiscreteStateSpace> {
        let (ad, bd) = zoh(self.a(), self.b(), dt)?;
        Ok(DiscreteStateSpace {
            sys: lti(ad, bd, self.c().to_owned(), self.d().to_owned())?,
            dt,
        })
    }
}

/// Discrete-time linear state-space model `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]`
/// with sample time `dt` (MIMO).
#[derive(Debug, Clone)]
pub struct DiscreteStateSpace {
    sys: Lti,
    dt: f64,
}

impl DiscreteStateSpace {
    /// Builds a discrete model, with the same checks as [`StateSpace::new`] plus a valid `dt`.
    ///
    /// # Errors
    /// Dimension and finiteness errors; [`VestibularError::InvalidSampleTime`].
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>, dt: f64) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(VestibularError::InvalidSampleTime { dt });
        }
        Ok(Self {
            sys: lti(a, b, c, d)?,
            dt,
        })
    }

    lti_accessors!("A_d", "B_d");
    /// Sample time in seconds.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Transfer matrix `G(z) = C (zI − A)⁻¹ B + D` at a complex point `z`.
    ///
    /// # Errors
    /// [`VestibularError::EvaluationAtPole`] or [`VestibularError::NonFinite`].
    pub fn eval_z(&self, z: c64) -> Result<Mat<c64>> {
        resolvent_response(&self.sys, z)
    }

    /// Frequency response `G(e^{jω dt})` at angular frequency `omega` (rad/s).
    ///
    /// # Errors
    /// As [`DiscreteStateSpace::eval_z`].
    pub fn frequency_response(&self, omega: f64) -> Result<Mat<c64>> {
        let z = c64::new(0.0, omega * self.dt).exp();
        self.eval_z(z)
    }

    /// Simulates from `x[0] = 0`. `u` holds one sample per row (`N×m`); returns `y` (`N×p`).
    ///
    /// # Errors
    /// [`VestibularError::DimensionMismatch`] if `u` has the wrong number of columns,
    /// [`VestibularError::NonFinite`] (flat row-major index) for a NaN/inf input.
    pub fn simulate(&self, u: MatRef<'_, f64>) -> Result<Mat<f64>> {
        if u.ncols() != self.n_inputs() {
            return Err(VestibularError::DimensionMismatch {
                what: "input columns (must equal the number of inputs)",
                expected: self.n_inputs(),
                got: u.ncols(),
            });
        }
        check_finite("simulation input", u)?;
        let (n, m, p) = (self.n_states(), self.n_inputs(), self.n_outputs());
        let mut x = vec![0.0; n];
        let mut xn = vec![0.0; n];
        let mut uk = vec![0.0; m];
        let mut yk = vec![0.0; p];
        let mut y = Mat::zeros(u.nrows(), p);
        for k in 0..u.nrows() {
            for (j, v) in uk.iter_mut().enumerate() {
                *v = u[(k, j)];
            }
            self.sys.output(&x, &uk, &mut yk);
            for (i, &v) in yk.iter().enumerate() {
                y[(k, i)] = v;
            }
            self.sys.state_update(&x, &uk, &mut xn);
            std::mem::swap(&mut x, &mut xn);
        }
        Ok(y)
    }

    /// A streaming SISO filter for this model (state starts at zero).
    ///
    /// # Errors
    /// [`VestibularError::NotSiso`] unless the model has one input and one output.
    pub fn filter(&self) -> Result<DiscreteFilter> {
        DiscreteFilter::new(self)
    }
}
