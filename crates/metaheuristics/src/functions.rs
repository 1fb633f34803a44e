//! Classical test functions (minimum 0), each with an optional shift of the optimum.
//!
//! | function | `f(x)` | default box | optimum |
//! |---|---|---|---|
//! | sphere | `Σ xᵢ²` | ±100 | 0 |
//! | Rastrigin | `10d + Σ (xᵢ² − 10 cos 2πxᵢ)` | ±5.12 | 0 |
//! | Ackley | `−20 exp(−0.2 √(Σxᵢ²/d)) − exp(Σ cos 2πxᵢ / d) + 20 + e` | ±32 | 0 |
//! | Griewank | `Σ xᵢ²/4000 − Π cos(xᵢ/√i) + 1` | ±600 | 0 |
//! | Rosenbrock | `Σ 100(xᵢ₊₁ − xᵢ²)² + (xᵢ − 1)²` (needs `d ≥ 2`) | ±30 | 1 |
//!
//! A shift `s` moves the optimum to `s` in every coordinate: `f_s(x) = f(x − s + x*)` with `x*`
//! the unshifted optimum. Because the BOA's global move pulls towards the origin (see the
//! crate docs), shifted functions are the honest test of it.
//!
//! For multi-objective optimisers ([`Nsga2`](crate::Nsga2)) the bi-objective **ZDT** problems
//! ([`Zdt`], [`ZdtBenchmark`]) of Zitzler, Deb & Thiele (2000) are here too.

use crate::problem::{Evaluation, MultiObjectiveProblem, Problem, Rejection};
use std::f64::consts::{E, PI};
use std::fmt;
use std::str::FromStr;

/// One of the classical test functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TestFunction {
    /// `Σ xᵢ²`.
    Sphere,
    /// `10d + Σ (xᵢ² − 10 cos 2πxᵢ)`.
    Rastrigin,
    /// Ackley's function.
    Ackley,
    /// Griewank's function.
    Griewank,
    /// Rosenbrock's valley.
    Rosenbrock,
}

impl TestFunction {
    /// All functions.
    pub const ALL: [Self; 5] = [
        Self::Sphere,
        Self::Rastrigin,
        Self::Ackley,
        Self::Griewank,
        Self::Rosenbrock,
    ];

    /// The usual symmetric box half-width.
    pub fn default_bound(self) -> f64 {
        match self {
            Self::Sphere => 100.0,
            Self::Rastrigin => 5.12,
            Self::Ackley => 32.0,
            Self::Griewank => 600.0,
            Self::Rosenbrock => 30.0,
        }
    }

    /// The unshifted optimum coordinate (1 for Rosenbrock, 0 otherwise).
    pub fn optimum_coordinate(self) -> f64 {
        if self == Self::Rosenbrock { 1.0 } else { 0.0 }
    }

    /// The unshifted function value.
    pub fn value(self, x: &[f64]) -> f64 {
        let d = x.len() as f64;
        match self {
            Self::Sphere => x.iter().map(|v| v * v).sum(),
            Self::Rastrigin => {
                10.0 * d
                    + x.iter()
                        .map(|v| v * v - 10.0 * (2.0 * PI * v).cos())
                        .sum::<f64>()
            }
            Self::Ackley => {
                let s2: f64 = x.iter().map(|v| v * v).sum();
                let sc: f64 = x.iter().map(|v| (2.0 * PI * v).cos()).sum();
                -20.0 * (-0.2 * (s2 / d).sqrt()).exp() - (sc / d).exp() + 20.0 + E
            }
            Self::Griewank => {
                let s: f64 = x.iter().map(|v| v * v).sum::<f64>() / 4000.0;
                let p: f64 = x
                    .iter()
                    .enumerate()
                    .map(|(i, v)| (v / ((i + 1) as f64).sqrt()).cos())
                    .product();
                s - p + 1.0
            }
            Self::Rosenbrock => x
                .windows(2)
                .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (w[0] - 1.0).powi(2))
                .sum(),
        }
    }

    /// The value with the optimum moved to `shift` in every coordinate.
    pub fn shifted_value(self, x: &[f64], shift: f64) -> f64 {
        let off = self.optimum_coordinate() - shift;
        if off == 0.0 {
            return self.value(x);
        }
        // Small fixed-size buffer: the benchmark dimensions are ≤ 64; beyond that allocate.
        let mut buf = [0.0; 64];
        if x.len() <= buf.len() {
            for (b, v) in buf.iter_mut().zip(x) {
                *b = v + off;
            }
            self.value(&buf[..x.len()])
        } else {
            let y: Vec<f64> = x.iter().map(|v| v + off).collect();
            self.value(&y)
        }
    }

    /// Lower-case name (`sphere`, `rastrigin`, `ackley`, `griewank`, `rosenbrock`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Sphere => "sphere",
            Self::Rastrigin => "rastrigin",
            Self::Ackley => "ackley",
            Self::Griewank => "griewank",
            Self::Rosenbrock => "rosenbrock",
        }
    }
}

impl fmt::Display for TestFunction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error of [`TestFunction::from_str`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown test function {0:?} (expected sphere, rastrigin, ackley, griewank or rosenbrock)")]
pub struct UnknownFunction(pub String);

impl FromStr for TestFunction {
    type Err = UnknownFunction;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| UnknownFunction(s.to_string()))
    }
}

/// A test function as a continuous [`Problem`] on the box `[−bound, bound]^d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Benchmark {
    /// The function.
    pub function: TestFunction,
    /// Number of variables.
    pub dimension: usize,
    /// Box half-width.
    pub bound: f64,
    /// Location of the optimum in every coordinate.
    pub shift: f64,
}

impl Benchmark {
    /// `function` in `dimension` variables on its default box, unshifted.
    pub fn new(function: TestFunction, dimension: usize) -> Self {
        Self {
            function,
            dimension,
            bound: function.default_bound(),
            shift: function.optimum_coordinate(),
        }
    }
    /// Moves the optimum to `shift` in every coordinate.
    pub fn with_shift(mut self, shift: f64) -> Self {
        self.shift = shift;
        self
    }
    /// Changes the box half-width.
    pub fn with_bound(mut self, bound: f64) -> Self {
        self.bound = bound;
        self
    }
}

impl Problem for Benchmark {
    fn dimension(&self) -> usize {
        self.dimension
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (
            vec![-self.bound; self.dimension],
            vec![self.bound; self.dimension],
        )
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation::Fitness(self.function.shifted_value(x, self.shift))
    }
}

/// The bi-objective ZDT test problems (E. Zitzler, K. Deb, L. Thiele, "Comparison of
/// multiobjective evolutionary algorithms: empirical results", *Evolutionary Computation* 8(2),
/// 173–195, 2000) on `x ∈ [0, 1]ⁿ`, both objectives minimised:
///
/// `f₁ = x₁`, `g = 1 + 9/(n − 1) · Σᵢ₌₂ⁿ xᵢ` (`g = 1` when `n = 1`), `f₂ = g · h(f₁, g)` with
///
/// | problem | `h(f₁, g)` | Pareto-optimal front (`g = 1`, i.e. `x₂ = … = xₙ = 0`) |
/// |---|---|---|
/// | ZDT1 | `1 − √(f₁/g)` | `f₂ = 1 − √f₁`, convex |
/// | ZDT2 | `1 − (f₁/g)²` | `f₂ = 1 − f₁²`, non-convex |
/// | ZDT3 | `1 − √(f₁/g) − (f₁/g) sin(10π f₁)` | the non-dominated parts of `f₂ = 1 − √f₁ − f₁ sin(10π f₁)`, disconnected |
///
/// The standard setting is `n = 30`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Zdt {
    /// Convex front `f₂ = 1 − √f₁`.
    Zdt1,
    /// Non-convex front `f₂ = 1 − f₁²`.
    Zdt2,
    /// Disconnected front.
    Zdt3,
}

impl Zdt {
    /// Writes `(f₁, f₂)` at `x` (`x` non-empty, in `[0, 1]ⁿ`) into `out[0..2]`.
    pub fn value(self, x: &[f64], out: &mut [f64]) {
        let n = x.len();
        let f1 = x[0];
        let g = if n > 1 {
            1.0 + 9.0 * x[1..].iter().sum::<f64>() / (n - 1) as f64
        } else {
            1.0
        };
        let r = f1 / g;
        let h = match self {
            Self::Zdt1 => 1.0 - r.sqrt(),
            Self::Zdt2 => 1.0 - r * r,
            Self::Zdt3 => 1.0 - r.sqrt() - r * (10.0 * PI * f1).sin(),
        };
        out[0] = f1;
        out[1] = g * h;
    }

    /// Lower-case name (`zdt1`, `zdt2`, `zdt3`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Zdt1 => "zdt1",
            Self::Zdt2 => "zdt2",
            Self::Zdt3 => "zdt3",
        }
    }
}

/// A ZDT problem in `dimension` variables on `[0, 1]^dimension` as a
/// [`MultiObjectiveProblem`] with two objectives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZdtBenchmark {
    /// The problem.
    pub function: Zdt,
    /// Number of variables (standard: 30).
    pub dimension: usize,
}

impl ZdtBenchmark {
    /// `function` in `dimension` variables.
    pub fn new(function: Zdt, dimension: usize) -> Self {
        Self {
            function,
            dimension,
        }
    }
}

impl MultiObjectiveProblem for ZdtBenchmark {
    fn dimension(&self) -> usize {
        self.dimension
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; self.dimension], vec![1.0; self.dimension])
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64]) -> Result<(), Rejection> {
        self.function.value(x, objectives);
        Ok(())
    }
}
