//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong when setting up or running an optimiser.
///
/// Bad input never panics: it is reported here with the offending index and values.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// The problem has no variables, or its bounds do not have one entry per variable.
    #[error(
        "empty or mismatched bounds: the problem has dimension {dimension}, lower bounds have {lower} entries, upper bounds have {upper}"
    )]
    EmptyBounds {
        /// `Problem::dimension()`.
        dimension: usize,
        /// Length of the lower-bound vector.
        lower: usize,
        /// Length of the upper-bound vector.
        upper: usize,
    },
    /// A bound is NaN or infinite (the optimisers sample uniformly inside the box).
    #[error("bound of variable {index} is not finite: [{lower}, {upper}]")]
    NonFiniteBound {
        /// Variable index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// `lower > upper` for some variable.
    #[error("inverted bounds for variable {index}: lower {lower} > upper {upper}")]
    InvertedBounds {
        /// Variable index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// An integer variable whose bounds contain no integer.
    #[error("integer variable {index} has no integer in [{lower}, {upper}]")]
    NoIntegerInBounds {
        /// Variable index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// The integer mask does not have one entry per variable.
    #[error("integer mask has {got} entries, the problem has dimension {dimension}")]
    IntegerMaskLength {
        /// `Problem::dimension()`.
        dimension: usize,
        /// Length of the mask.
        got: usize,
    },
    /// A linear constraint row has the wrong length or non-finite entries.
    #[error("linear constraint {row} is malformed: {what}")]
    MalformedConstraint {
        /// Constraint row.
        row: usize,
        /// What is wrong with it.
        what: String,
    },
    /// A linear constraint `aᵀx ≤ b` that no point of the box satisfies: the smallest value of
    /// `aᵀx` over the box (over its integer points for integer variables) exceeds `b`.
    #[error(
        "linear constraint {row} is infeasible in the bounds: min over the box of a·x is {box_minimum} > b = {rhs}"
    )]
    InfeasibleConstraint {
        /// Constraint row.
        row: usize,
        /// Minimum of `aᵀx` over the box.
        box_minimum: f64,
        /// Right-hand side `b`.
        rhs: f64,
    },
    /// No point of the feasible region (the box, integrality, every linear constraint and the
    /// problem's cheap constraints, [`Problem::cheap_feasible`](crate::Problem::cheap_feasible))
    /// was found for the initial population: neither by uniform sampling nor by the
    /// deterministic scan that follows it
    /// ([`SearchSpace::sample_population_with`](crate::SearchSpace::sample_population_with)).
    /// The [`Runner`](crate::Runner) returns it inside [`Error::RunFailed`].
    #[error(
        "no feasible point found: {tries} uniform samples and {scanned} grid points{}; {linear_violations} outside the bounds or linear constraints, {cheap_violations} outside the cheap constraints ({cheap_constraint})",
        if *exhaustive { " (every point of the box: the feasible region is empty)" } else { "" }
    )]
    NoFeasiblePointFound {
        /// Uniform samples of the box drawn.
        tries: usize,
        /// Grid points checked by the deterministic scan after the samples.
        scanned: usize,
        /// Whether the scan covered every point of the box (an integer box of at most 2²⁰
        /// points): then the feasible region is provably empty.
        exhaustive: bool,
        /// Samples and grid points that violated the bounds, integrality or a linear constraint.
        linear_violations: usize,
        /// Samples and grid points that met those but violated the cheap constraints.
        cheap_violations: usize,
        /// [`Problem::describe_cheap_constraints`](crate::Problem::describe_cheap_constraints)
        /// (empty when the sampler was called directly).
        cheap_constraint: String,
    },
    /// The population is too small for the algorithm (zero, or below the algorithm's minimum).
    #[error("population {population} is too small for {algorithm}: need at least {minimum}")]
    PopulationTooSmall {
        /// Algorithm name.
        algorithm: &'static str,
        /// Requested population.
        population: usize,
        /// Smallest population the algorithm works with.
        minimum: usize,
    },
    /// An algorithm parameter is outside its valid range.
    #[error("invalid parameter {name} = {value}: {expected}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Given value.
        value: f64,
        /// What is expected.
        expected: &'static str,
    },
    /// Neither a maximum number of iterations nor of evaluations was given, or one of them is zero.
    #[error("invalid budget: {what}")]
    InvalidBudget {
        /// What is wrong.
        what: &'static str,
    },
    /// The objective returned NaN or an infinite value (use `Evaluation::Rejected` to reject a point).
    #[error("objective returned non-finite fitness {value} at point {point:?}")]
    NonFiniteFitness {
        /// The returned value.
        value: f64,
        /// The point at which it was returned.
        point: Vec<f64>,
    },
    /// A memo cache was given for a problem that has continuous variables.
    #[error("the evaluation cache is keyed by integer points; variable {index} is continuous")]
    CacheNeedsIntegerProblem {
        /// First continuous variable.
        index: usize,
    },
    /// Every evaluated candidate was rejected, so there is no best point. The
    /// [`Runner`](crate::Runner) returns it inside [`Error::RunFailed`].
    #[error("all {evaluations} evaluated candidates were rejected (last reason: {last_reason})")]
    AllRejected {
        /// Objective calls made.
        evaluations: usize,
        /// The last rejection reason.
        last_reason: String,
    },
    /// **One run failed** to produce a best point although its set-up was valid: `cause` is
    /// [`Error::AllRejected`] (every evaluated candidate was rejected) or
    /// [`Error::NoFeasiblePointFound`] (no initial point in the feasible region). This is the
    /// error a caller running many seeded runs (a study) can record and continue from: match
    /// `Error::RunFailed { .. }`; every other variant is a set-up error (bad bounds,
    /// parameters or budget: all runs would fail alike) or a broken objective
    /// ([`Error::NonFiniteFitness`]).
    #[error(
        "{algorithm} run with seed {seed} failed after {iterations} iterations ({evaluations} objective calls, {cache_hits} cache hits, {rejections} rejected): {cause}"
    )]
    RunFailed {
        /// The algorithm's name ([`Algorithm::name`](crate::Algorithm::name): `"GA"`, `"BOA"`).
        algorithm: &'static str,
        /// The run's seed.
        seed: u64,
        /// Iterations completed after the initial population (0 if it could not be drawn).
        iterations: usize,
        /// Objective calls made.
        evaluations: usize,
        /// Cache hits.
        cache_hits: usize,
        /// Rejected objective calls.
        rejections: usize,
        /// Why: [`Error::AllRejected`] or [`Error::NoFeasiblePointFound`].
        cause: Box<Error>,
    },
}
