//! The [`Problem`] trait and its validated form, [`SearchSpace`].

use crate::Error;
use rand::{Rng, RngExt};

/// The outcome of one objective evaluation.
#[derive(Debug, Clone, PartialEq)]
pub enum Evaluation {
    /// A finite fitness (smaller is better). NaN or ±∞ is an error
    /// ([`Error::NonFiniteFitness`]), never silently ranked.
    Fitness(f64),
    /// The candidate is unacceptable (for the cueing study: it leaves the workspace or exceeds a
    /// perception threshold). It ranks as `+∞` and never becomes the best point.
    Rejected {
        /// Why it was rejected.
        reason: String,
    },
}

/// One linear inequality constraint `aᵀx ≤ b`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearConstraint {
    /// Row `a`, one coefficient per variable.
    pub a: Vec<f64>,
    /// Right-hand side `b`.
    pub b: f64,
}

impl LinearConstraint {
    /// The constraint `x[i] ≤ x[j]`, e.g. `Nc ≤ Np`.
    pub fn less_equal(dimension: usize, i: usize, j: usize) -> Self {
        let mut a = vec![0.0; dimension];
        if i < dimension {
            a[i] += 1.0;
        }
        if j < dimension {
            a[j] -= 1.0;
        }
        Self { a, b: 0.0 }
    }
}

/// A minimisation problem over a box, possibly with integer variables and linear inequalities.
///
/// The problem is `Sync`: a population is evaluated in parallel with rayon. The objective must
/// be deterministic (the memo cache and the 1-vs-2-thread reproducibility rely on it).
pub trait Problem: Sync {
    /// Number of variables.
    fn dimension(&self) -> usize;
    /// Lower and upper bounds, one entry per variable (finite, `lower ≤ upper`).
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// Which variables are integers; `None` (the default) means all continuous.
    fn integer_variables(&self) -> Option<Vec<bool>> {
        None
    }
    /// Linear inequality constraints `aᵀx ≤ b` (default: none).
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        Vec::new()
    }
    /// The objective at `x` (smaller is better), or a rejection.
    fn evaluate(&self, x: &[f64]) -> Evaluation;
    /// **Cheap constraints**: whether `x` satisfies the constraints that can be decided without
    /// evaluating the objective (for the horizon tuning: the bound `J_com(Np, Nc) ≤ Max` of
    /// eq. 18). Default: always `true` (no cheap constraints).
    ///
    /// The optimisers never *generate* a point that fails it: the initial population is drawn
    /// inside the region where it holds (rejection sampling, see
    /// [`SearchSpace::sample_population_with`]) and every child or trial point is repaired
    /// towards a feasible parent ([`SearchSpace::repair_with`]), exactly as for the linear
    /// constraints. So it is only ever called on points that are in the box, integral where
    /// required and satisfy the linear constraints; it is called often (up to about 40 times per
    /// repaired candidate, and in the worst case ~10⁶ times when sampling a nearly empty
    /// region), so it must be cheap, deterministic and must not allocate. Unlike the linear
    /// constraints the region may be non-convex: the repair still returns a feasible point (at
    /// worst the parent itself).
    fn cheap_feasible(&self, x: &[f64]) -> bool {
        let _ = x;
        true
    }
    /// A short description of the cheap constraints for error messages, e.g.
    /// `"J_com(Np, Nc) ≤ 1000 (eq. 18)"` (default: `"none declared"`).
    fn describe_cheap_constraints(&self) -> String {
        "none declared".to_string()
    }
}

/// A [`Problem`]'s bounds, integer mask and constraints, validated once before a run.
#[derive(Debug, Clone)]
pub struct SearchSpace {
    lower: Vec<f64>,
    upper: Vec<f64>,
    integer: Vec<bool>,
    /// Row-major `m × d`.
    a: Vec<f64>,
    b: Vec<f64>,
}

/// Relative tolerance of the feasibility test `aᵀx ≤ b + tol·(1 + |b|)`.
const FEAS_TOL: f64 = 1e-9;
/// Bisection steps of the constraint repair.
const REPAIR_STEPS: usize = 40;
/// Uniform tries for the first feasible point of a population.
const FIRST_TRIES: usize = 10_000;
/// Uniform tries for each further point before it is repaired towards an earlier one.
const ROW_TRIES: usize = 1_000;
/// Largest number of grid points of the deterministic scan (the fallback for the first point).
const SCAN_POINTS: usize = 1 << 20;

impl SearchSpace {
    /// Validates a problem's description.
    ///
    /// # Errors
    /// [`Error::EmptyBounds`], [`Error::NonFiniteBound`], [`Error::InvertedBounds`],
    /// [`Error::IntegerMaskLength`], [`Error::NoIntegerInBounds`], [`Error::MalformedConstraint`],
    /// [`Error::InfeasibleConstraint`].
    pub fn from_problem<P: Problem + ?Sized>(problem: &P) -> Result<Self, Error> {
        let (lower, upper) = problem.bounds();
        Self::new(
            problem.dimension(),
            lower,
            upper,
            problem.integer_variables(),
            problem.linear_constraints(),
        )
    }

    /// Validates bounds, integer mask and constraints (see [`SearchSpace::from_problem`]).
    ///
    /// # Errors
    /// As [`SearchSpace::from_problem`].
    pub fn new(
        dimension: usize,
        lower: Vec<f64>,
        upper: Vec<f64>,
        integer: Option<Vec<bool>>,
        constraints: Vec<LinearConstraint>,
    ) -> Result<Self, Error> {
        if dimension == 0 || lower.len() != dimension || upper.len() != dimension {
            return Err(Error::EmptyBounds {
                dimension,
                lower: lower.len(),
                upper: upper.len(),
            });
        }
        let integer = integer.unwrap_or_else(|| vec![false; dimension]);
        if integer.len() != dimension {
            return Err(Error::IntegerMaskLength {
                dimension,
                got: integer.len(),
            });
        }
        for i in 0..dimension {
            let (l, u) = (lower[i], upper[i]);
            if !l.is_finite() || !u.is_finite() {
                return Err(Error::NonFiniteBound {
                    index: i,
                    lower: l,
                    upper: u,
                });
            }
            if l > u {
                return Err(Error::InvertedBounds {
                    index: i,
                    lower: l,
                    upper: u,
                });
            }
            if integer[i] && l.ceil() > u.floor() {
                return Err(Error::NoIntegerInBounds {
                    index: i,
                    lower: l,
                    upper: u,
                });
            }
        }
        let mut a = Vec::with_capacity(constraints.len() * dimension);
        let mut b = Vec::with_capacity(constraints.len());
        for (row, c) in constraints.iter().enumerate() {
            if c.a.len() != dimension {
                return Err(Error::MalformedConstraint {
                    row,
                    what: format!("{} coefficients for {} variables", c.a.len(), dimension),
                });
            }
            if !c.b.is_finite() || c.a.iter().any(|v| !v.is_finite()) {
                return Err(Error::MalformedConstraint {
                    row,
                    what: "non-finite coefficient or right-hand side".to_string(),
                });
            }
            // Smallest aᵀx over the box (over its integer points for integer variables).
            let box_minimum: f64 = (0..dimension)
                .map(|i| {
                    let (l, u) = if integer[i] {
                        (lower[i].ceil(), upper[i].floor())
                    } else {
                        (lower[i], upper[i])
                    };
                    if c.a[i] >= 0.0 {
                        c.a[i] * l
                    } else {
                        c.a[i] * u
                    }
                })
                .sum();
            if box_minimum > c.b + FEAS_TOL * (1.0 + c.b.abs()) {
                return Err(Error::InfeasibleConstraint {
                    row,
                    box_minimum,
                    rhs: c.b,
                });
            }
            a.extend_from_slice(&c.a);
            b.push(c.b);
        }
        Ok(Self {
            lower,
            upper,
            integer,
            a,
            b,
        })
    }

    /// Number of variables.
    pub fn dimension(&self) -> usize {
        self.lower.len()
    }
    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }
    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
    /// Integer mask.
    pub fn integer_mask(&self) -> &[bool] {
        &self.integer
    }
    /// Whether variable `i` is an integer.
    pub fn is_integer(&self, i: usize) -> bool {
        self.integer[i]
    }
    /// Whether every variable is an integer (the memo cache applies).
    pub fn all_integer(&self) -> bool {
        self.integer.iter().all(|&b| b)
    }
    /// Whether any variable is an integer.
    pub fn any_integer(&self) -> bool {
        self.integer.iter().any(|&b| b)
    }
    /// Whether there are linear constraints.
    pub fn has_constraints(&self) -> bool {
        !self.b.is_empty()
    }

    /// Whether `x` is in the box, integral where required, and satisfies every `aᵀx ≤ b`.
    pub fn is_feasible(&self, x: &[f64]) -> bool {
        for i in 0..x.len() {
            if x[i] < self.lower[i]
                || x[i] > self.upper[i]
                || (self.integer[i] && x[i] != x[i].round())
            {
                return false;
            }
        }
        self.satisfies_constraints(x)
    }

    /// Whether `x` satisfies every `aᵀx ≤ b` (bounds not checked).
    pub fn satisfies_constraints(&self, x: &[f64]) -> bool {
        let d = self.dimension();
        self.b.iter().enumerate().all(|(r, &b)| {
            let row = &self.a[r * d..(r + 1) * d];
            let ax: f64 = row.iter().zip(x).map(|(a, x)| a * x).sum();
            ax <= b + FEAS_TOL * (1.0 + b.abs())
        })
    }

    /// Clamps every coordinate into its bounds (the reference BOA's `simplebounds`).
    pub fn clamp(&self, x: &mut [f64]) {
        for i in 0..x.len() {
            x[i] = x[i].clamp(self.lower[i], self.upper[i]);
        }
    }

    /// Rounds the integer variables to the nearest integer inside the bounds.
    pub fn round_integers(&self, x: &mut [f64]) {
        for i in 0..x.len() {
            if self.integer[i] {
                x[i] = x[i]
                    .round()
                    .clamp(self.lower[i].ceil(), self.upper[i].floor());
            }
        }
    }

    /// Deep et al. (2009) truncation: a non-integral integer variable is rounded down or up with
    /// probability ½ each (then kept inside the bounds).
    pub fn truncate_integers<R: Rng + ?Sized>(&self, x: &mut [f64], rng: &mut R) {
        for i in 0..x.len() {
            if self.integer[i] {
                let v = if x[i] == x[i].floor() {
                    x[i]
                } else if rng.random::<f64>() < 0.5 {
                    x[i].floor()
                } else {
                    x[i].ceil()
                };
                x[i] = v.clamp(self.lower[i].ceil(), self.upper[i].floor());
            }
        }
    }

    /// Feasibility repair by bisection towards a feasible `anchor` (bounds, integrality and
    /// linear constraints; see [`SearchSpace::repair_with`] for cheap constraints too).
    ///
    /// If `x` (already clamped/integral as the caller wants) is feasible it is left unchanged.
    /// Otherwise `x` is replaced by the point `anchor + λ(x − anchor)` (integer variables rounded
    /// to nearest) with the largest `λ ∈ [0, 1]` found feasible by 40 bisection steps. Because the
    /// box and the constraints are convex and the anchor is feasible, the result is always
    /// feasible (at worst `λ = 0`, the anchor itself). `scratch` has length `d`; nothing allocates.
    pub fn repair(&self, x: &mut [f64], anchor: &[f64], scratch: &mut [f64]) {
        self.repair_with(x, anchor, scratch, &|_: &[f64]| true);
    }

    /// [`SearchSpace::repair`] inside the region where also `cheap` holds (a problem's
    /// [`Problem::cheap_feasible`]); `anchor` must satisfy it.
    ///
    /// The bisection keeps its lower end feasible, so the result is feasible even when the
    /// `cheap` region is not convex (then `λ` is *a* feasible step, not necessarily the largest).
    /// `cheap` is only called on points that pass [`SearchSpace::is_feasible`].
    pub fn repair_with<F: Fn(&[f64]) -> bool + ?Sized>(
        &self,
        x: &mut [f64],
        anchor: &[f64],
        scratch: &mut [f64],
        cheap: &F,
    ) {
        let ok = |y: &[f64]| self.is_feasible(y) && cheap(y);
        if ok(x) {
            return;
        }
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        for _ in 0..REPAIR_STEPS {
            let mid = 0.5 * (lo + hi);
            self.segment_point(anchor, x, mid, scratch);
            if ok(scratch) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.segment_point(anchor, x, lo, scratch);
        if !ok(scratch) {
            scratch.copy_from_slice(anchor);
        }
        x.copy_from_slice(scratch);
    }

    /// Projects the step `v` from `x` onto the hyperplanes `aᵀv = 0` of the constraints that
    /// are nearly active at `x` (slack `b − aᵀx` at most `‖a‖·‖v‖`): a direction of the tangent
    /// cone, as MATLAB's adaptive-feasible mutation adds. Returns whether any row was active.
    pub(crate) fn project_tangent(&self, x: &[f64], v: &mut [f64]) -> bool {
        let d = self.dimension();
        let vnorm = v.iter().map(|t| t * t).sum::<f64>().sqrt();
        let mut any = false;
        for _ in 0..2 {
            for (r, &b) in self.b.iter().enumerate() {
                let row = &self.a[r * d..(r + 1) * d];
                let aa: f64 = row.iter().map(|t| t * t).sum();
                if aa == 0.0 {
                    continue;
                }
                let ax: f64 = row.iter().zip(x).map(|(a, x)| a * x).sum();
                if b - ax <= aa.sqrt() * vnorm {
                    any = true;
                    let av: f64 = row.iter().zip(v.iter()).map(|(a, v)| a * v).sum();
                    let k = av / aa;
                    for (vi, ai) in v.iter_mut().zip(row) {
                        *vi -= k * ai;
                    }
                }
            }
        }
        any
    }

    fn segment_point(&self, anchor: &[f64], x: &[f64], lambda: f64, out: &mut [f64]) {
        for i in 0..out.len() {
            out[i] = anchor[i] + lambda * (x[i] - anchor[i]);
        }
        self.round_integers(out);
    }

    /// Draws one point uniformly from the box (integer variables uniformly over their integers).
    pub fn sample_box<R: Rng + ?Sized>(&self, rng: &mut R, out: &mut [f64]) {
        for i in 0..out.len() {
            out[i] = if self.integer[i] {
                let lo = self.lower[i].ceil() as i64;
                let hi = self.upper[i].floor() as i64;
                rng.random_range(lo..=hi) as f64
            } else {
                let (l, u) = (self.lower[i], self.upper[i]);
                l + rng.random::<f64>() * (u - l)
            };
        }
    }

    /// Fills `population` (`n × d`, row-major) with points that satisfy the bounds, the
    /// integrality and the linear constraints (see [`SearchSpace::sample_population_with`]).
    ///
    /// # Errors
    /// [`Error::NoFeasiblePointFound`] if no point of the box satisfies all constraints.
    pub fn sample_population<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        population: &mut [f64],
    ) -> Result<(), Error> {
        self.sample_population_with(rng, population, &|_: &[f64]| true)
    }

    /// Fills `population` (`n × d`, row-major) with points of the feasible region: the box,
    /// the integrality, the linear constraints **and** `cheap` (a problem's
    /// [`Problem::cheap_feasible`]), by rejection sampling:
    ///
    /// 1. the first point: up to 10 000 uniform samples of the box; if none is feasible, a
    ///    **deterministic scan** of a grid of at most 2²⁰ points (every integer point of an
    ///    integer box that small, e.g. all 397 000 pairs of `[5, 2000] × [2, 200]`; otherwise
    ///    evenly spaced levels including the bounds), in lexicographic order;
    /// 2. every further point: up to 1 000 uniform samples; if none is feasible, the last
    ///    sample is [repaired](SearchSpace::repair_with) towards an earlier point of the
    ///    population chosen uniformly (so a thin feasible region still gets a spread population).
    ///
    /// When every sample is feasible (no constraints, or constraints that the first sample
    /// meets) this draws exactly one box sample per point. All draws come from `rng`.
    ///
    /// # Errors
    /// [`Error::NoFeasiblePointFound`] when the samples and the scan found no feasible point
    /// (`exhaustive: true`: the scan covered every point of the box, so the region is empty);
    /// its `cheap_constraint` field is left empty here (the [`Runner`](crate::Runner) fills
    /// in [`Problem::describe_cheap_constraints`]).
    pub fn sample_population_with<R: Rng + ?Sized, F: Fn(&[f64]) -> bool + ?Sized>(
        &self,
        rng: &mut R,
        population: &mut [f64],
        cheap: &F,
    ) -> Result<(), Error> {
        let d = self.dimension();
        let mut scratch = vec![0.0; d];
        let (mut linear_violations, mut cheap_violations) = (0usize, 0usize);
        let mut check = |y: &[f64]| {
            if !self.is_feasible(y) {
                linear_violations += 1;
                false
            } else if !cheap(y) {
                cheap_violations += 1;
                false
            } else {
                true
            }
        };
        let n = population.len() / d;
        for r in 0..n {
            let (done, rest) = population.split_at_mut(r * d);
            let row = &mut rest[..d];
            let tries = if r == 0 { FIRST_TRIES } else { ROW_TRIES };
            let mut ok = false;
            for _ in 0..tries {
                self.sample_box(rng, row);
                if check(row) {
                    ok = true;
                    break;
                }
            }
            if ok {
                continue;
            }
            if r == 0 {
                let scan = self.scan(row, &mut check);
                if !scan.found {
                    return Err(Error::NoFeasiblePointFound {
                        tries,
                        scanned: scan.scanned,
                        exhaustive: scan.exhaustive,
                        linear_violations,
                        cheap_violations,
                        cheap_constraint: String::new(),
                    });
                }
            } else {
                let j = rng.random_range(0..r);
                let anchor = &done[j * d..(j + 1) * d];
                self.repair_with(row, anchor, &mut scratch, cheap);
            }
        }
        Ok(())
    }

    /// The deterministic fallback of the sampler: checks the points of a grid over the box in
    /// lexicographic order until `check` accepts one (left in `out`).
    fn scan(&self, out: &mut [f64], check: &mut dyn FnMut(&[f64]) -> bool) -> Scan {
        let d = self.dimension();
        // Distinct values per variable (usize::MAX: a continuous interval).
        let count: Vec<usize> = (0..d)
            .map(|i| {
                let (l, u) = (self.lower[i], self.upper[i]);
                if self.integer[i] {
                    let span = u.floor() - l.ceil() + 1.0;
                    if span >= usize::MAX as f64 {
                        usize::MAX
                    } else {
                        span as usize
                    }
                } else if l == u {
                    1
                } else {
                    usize::MAX
                }
            })
            .collect();
        // Levels per variable: the fewest-valued variables first take all their values, the
        // rest share the remaining budget evenly.
        let mut order: Vec<usize> = (0..d).collect();
        order.sort_by_key(|&i| count[i]);
        let mut levels = vec![1usize; d];
        let mut product = 1usize;
        for (rank, &i) in order.iter().enumerate() {
            let remaining = (d - rank) as f64;
            let share = ((SCAN_POINTS / product) as f64).powf(1.0 / remaining) + 1e-9;
            levels[i] = count[i].min(share.floor().max(1.0) as usize);
            product *= levels[i];
        }
        let exhaustive = levels == count;
        let value = |i: usize, j: usize| -> f64 {
            let (l, u) = (self.lower[i], self.upper[i]);
            if self.integer[i] {
                let (li, ui) = (l.ceil(), u.floor());
                if levels[i] == count[i] {
                    li + j as f64
                } else if levels[i] == 1 {
                    (0.5 * (li + ui)).round()
                } else {
                    (li + j as f64 * (ui - li) / (levels[i] - 1) as f64)
                        .round()
                        .clamp(li, ui)
                }
            } else if levels[i] == 1 {
                0.5 * (l + u)
            } else {
                l + j as f64 * (u - l) / (levels[i] - 1) as f64
            }
        };
        let mut index = vec![0usize; d];
        for scanned in 1..=product {
            for i in 0..d {
                out[i] = value(i, index[i]);
            }
            if check(out) {
                return Scan {
                    found: true,
                    scanned,
                    exhaustive,
                };
            }
            // Odometer step, last variable fastest.
            for i in (0..d).rev() {
                index[i] += 1;
                if index[i] < levels[i] {
                    break;
                }
                index[i] = 0;
            }
        }
        Scan {
            found: false,
            scanned: product,
            exhaustive,
        }
    }
}

/// Outcome of [`SearchSpace::scan`].
struct Scan {
    found: bool,
    scanned: usize,
    exhaustive: bool,
}

/// Why a candidate of a [`MultiObjectiveProblem`] was rejected, with an optional **degree of
/// constraint violation** for Deb's constrained domination (see [`Nsga2`](crate::Nsga2)).
///
/// `violation` is `> 0`: `+∞` (the default of [`Rejection::new`]) means "rejected, degree
/// unknown"; a finite value (e.g. how far a trajectory left the workspace) lets the optimiser
/// prefer the *less* infeasible of two rejected candidates. A rejected candidate is never part
/// of a returned Pareto front, whatever its objectives would have been.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// Why it was rejected.
    pub reason: String,
    /// Degree of constraint violation, `> 0` (`+∞`: unknown). NaN, zero or a negative value is
    /// an error ([`Error::InvalidParameter`] named `"violation"`) when the optimiser sees it.
    pub violation: f64,
}

impl Rejection {
    /// A rejection of unknown degree (`violation = +∞`).
    pub fn new(reason: impl Into<String>) -> Self {
        Self {
            reason: reason.into(),
            violation: f64::INFINITY,
        }
    }
    /// A rejection whose constraint violation is `violation > 0`.
    pub fn with_violation(reason: impl Into<String>, violation: f64) -> Self {
        Self {
            reason: reason.into(),
            violation,
        }
    }
}

/// A **multi-objective** minimisation problem over the same kind of feasible region as
/// [`Problem`]: a box, optional integer variables, linear inequalities `Aᵀx ≤ b` and optional
/// cheap constraints. Solved by [`Nsga2`](crate::Nsga2).
///
/// Like [`Problem`] it is `Sync` (a population is evaluated in parallel with rayon) and must be
/// deterministic (the 1-vs-2-thread reproducibility relies on it).
pub trait MultiObjectiveProblem: Sync {
    /// Number of variables.
    fn dimension(&self) -> usize;
    /// Lower and upper bounds, one entry per variable (finite, `lower ≤ upper`).
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// Which variables are integers; `None` (the default) means all continuous.
    fn integer_variables(&self) -> Option<Vec<bool>> {
        None
    }
    /// Linear inequality constraints `aᵀx ≤ b` (default: none).
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        Vec::new()
    }
    /// Number of objectives `M ≥ 1` (all minimised).
    fn num_objectives(&self) -> usize;
    /// Writes the `M` objective values at `x` into `objectives` (every entry: the slice holds
    /// stale values from an earlier candidate), or rejects `x`. NaN or ±∞ objectives are an
    /// error ([`Error::NonFiniteFitness`]); reject instead.
    ///
    /// # Errors
    /// A [`Rejection`]: the candidate is unacceptable (its `objectives` are ignored).
    fn evaluate(&self, x: &[f64], objectives: &mut [f64]) -> Result<(), Rejection>;
    /// Cheap constraints, exactly as [`Problem::cheap_feasible`]: decidable without
    /// evaluating, honoured by sampling and repair, so never violated by an evaluated point.
    /// Default: always `true`.
    fn cheap_feasible(&self, x: &[f64]) -> bool {
        let _ = x;
        true
    }
    /// A short description of the cheap constraints for error messages (default:
    /// `"none declared"`).
    fn describe_cheap_constraints(&self) -> String {
        "none declared".to_string()
    }
}
