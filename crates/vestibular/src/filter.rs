//! Allocation-free streaming SISO filter.

use crate::error::{Result, VestibularError};
use crate::ss::DiscreteStateSpace;

/// Streaming single-input single-output discrete filter
/// `y[k] = c·x[k] + d u[k]`, `x[k+1] = A x[k] + b u[k]`.
///
/// All buffers are allocated once in the constructor; [`DiscreteFilter::step`] and
/// [`DiscreteFilter::filter_into`] allocate nothing. A NaN/inf input is rejected with a typed error
/// and leaves the state untouched, as does a step whose output or next state would be non-finite.
#[derive(Debug, Clone)]
pub struct DiscreteFilter {
    n: usize,
    /// `A` row-major, `n*n`.
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: f64,
    dt: f64,
    x: Vec<f64>,
    scratch: Vec<f64>,
}

impl DiscreteFilter {
    /// Builds a filter from a SISO discrete model, with zero initial state.
    ///
    /// # Errors
    /// [`VestibularError::NotSiso`] for a MIMO model.
    pub fn new(model: &DiscreteStateSpace) -> Result<Self> {
        if model.n_inputs() != 1 || model.n_outputs() != 1 {
            return Err(VestibularError::NotSiso {
                what: "DiscreteFilter",
                inputs: model.n_inputs(),
                outputs: model.n_outputs(),
            });
        }
        let n = model.n_states();
        let a = (0..n * n).map(|k| model.a()[(k / n, k % n)]).collect();
        Ok(Self {
            n,
            a,
            b: (0..n).map(|i| model.b()[(i, 0)]).collect(),
            c: (0..n).map(|j| model.c()[(0, j)]).collect(),
            d: model.d()[(0, 0)],
            dt: model.dt(),
            x: vec![0.0; n],
            scratch: vec![0.0; n],
        })
    }

    /// Sample time in seconds.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Current state `x[k]`.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// Resets the state to zero.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
    }

    /// Sets the state.
    ///
    /// # Errors
    /// [`VestibularError::DimensionMismatch`] or [`VestibularError::NonFinite`]; the state is left
    /// unchanged on error.
    pub fn set_state(&mut self, x: &[f64]) -> Result<()> {
        if x.len() != self.n {
            return Err(VestibularError::DimensionMismatch {
                what: "filter state length",
                expected: self.n,
                got: x.len(),
            });
        }
        if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(VestibularError::NonFinite {
                what: "filter state",
                index,
                value,
            });
        }
        self.x.copy_from_slice(x);
        Ok(())
    }

    fn step_at(&mut self, u: f64, index: usize) -> Result<f64> {
        if !u.is_finite() {
            return Err(VestibularError::NonFinite {
                what: "filter input",
                index,
                value: u,
            });
        }
        let n = self.n;
        let mut y = self.d * u;
        for (cj, xj) in self.c.iter().zip(&self.x) {
            y += cj * xj;
        }
        let mut finite = y.is_finite();
        for i in 0..n {
            let row = &self.a[i * n..(i + 1) * n];
            let mut s = self.b[i] * u;
            for (aij, xj) in row.iter().zip(&self.x) {
                s += aij * xj;
            }
            finite &= s.is_finite();
            self.scratch[i] = s;
        }
        if !finite {
            return Err(VestibularError::NonFiniteOutput { index });
        }
        std::mem::swap(&mut self.x, &mut self.scratch);
        Ok(y)
    }

    /// The output `c·x + d u` of the current state for input `u`, without advancing (e.g. the
    /// next sample's output if the last input is held: `output(u_k)` after `step(u_k)` is
    /// `y[k+1]` for `u[k+1] = u[k]`).
    ///
    /// ```
    /// use mca_vestibular::OtolithModel;
    /// let mut f = OtolithModel::paper().filter(0.01)?;
    /// f.step(1.0)?;
    /// let ahead = f.output(1.0);
    /// assert_eq!(f.step(1.0)?, ahead);
    /// # Ok::<(), mca_vestibular::VestibularError>(())
    /// ```
    pub fn output(&self, u: f64) -> f64 {
        let mut y = self.d * u;
        for (cj, xj) in self.c.iter().zip(&self.x) {
            y += cj * xj;
        }
        y
    }

    /// Advances one sample: returns `y[k] = c·x[k] + d u[k]` and moves the state to `x[k+1]`.
    ///
    /// # Errors
    /// [`VestibularError::NonFinite`] for a NaN/inf input (index 0),
    /// [`VestibularError::NonFiniteOutput`] if the result would overflow; the state is unchanged.
    pub fn step(&mut self, u: f64) -> Result<f64> {
        self.step_at(u, 0)
    }

    /// Filters a whole signal into `out` (same length), continuing from the current state; no
    /// allocation.
    ///
    /// # Errors
    /// [`VestibularError::DimensionMismatch`] if the lengths differ; [`VestibularError::NonFinite`]
    /// naming the first bad sample (the state is then that just before the bad sample).
    pub fn filter_into(&mut self, u: &[f64], out: &mut [f64]) -> Result<()> {
        if u.len() != out.len() {
            return Err(VestibularError::DimensionMismatch {
                what: "filter output length (must equal input length)",
                expected: u.len(),
                got: out.len(),
            });
        }
        for (k, (&uk, yk)) in u.iter().zip(out.iter_mut()).enumerate() {
            *yk = self.step_at(uk, k)?;
        }
        Ok(())
    }

    /// Filters a whole signal, continuing from the current state, and returns the output.
    ///
    /// # Errors
    /// As [`DiscreteFilter::filter_into`].
    pub fn filter(&mut self, u: &[f64]) -> Result<Vec<f64>> {
        let mut out = vec![0.0; u.len()];
        self.filter_into(u, &mut out)?;
        Ok(out)
    }
}
