//! What one iteration reports, by problem kind: the [`ProblemKind`] trait with its two kinds
//! ([`SingleObjective`], [`MultiObjective`]), the [`Observer`] family the [`Runner`] calls, and
//! the single-objective [`IterationInfo`], [`HistoryPoint`] and [`ConvergenceRecorder`].
//!
//! [`Runner`]: super::Runner

use crate::nsga2::{GenerationInfo, GenerationRecord};

mod sealed {
    /// Only this crate's problem kinds can be driven by the [`Runner`](crate::Runner).
    pub trait Sealed {}
    impl Sealed for super::SingleObjective {}
    impl Sealed for super::MultiObjective {}
}

/// The kind of problem a [`Runner`](super::Runner) drives, and so what one iteration reports:
/// the information its [`Observer`]s receive after the initial population and after every
/// iteration, the entry the run's history keeps, and the scalar the [`Stall`](super::Stall)
/// rule watches.
///
/// | kind | problem | observers get | history entry | stall watches |
/// |---|---|---|---|---|
/// | [`SingleObjective`] | [`Problem`](crate::Problem) | [`IterationInfo`] | [`HistoryPoint`] | best fitness |
/// | [`MultiObjective`] | [`MultiObjectiveProblem`](crate::MultiObjectiveProblem) | [`GenerationInfo`] | [`GenerationRecord`] | hypervolume |
///
/// Sealed: the two kinds above are the only ones.
pub trait ProblemKind: sealed::Sealed {
    /// What an observer receives after an iteration.
    type Info<'a>;
    /// One entry of the run's history.
    type Record: Copy + std::fmt::Debug;
    /// The history entry for `info`.
    fn record(info: &Self::Info<'_>) -> Self::Record;
    /// The measure the [`Stall`](super::Stall) rule watches in an entry (`None`: not measured).
    fn progress(record: &Self::Record) -> Option<f64>;
}

/// A single-objective [`Problem`](crate::Problem), optimised by an
/// [`Algorithm`](super::Algorithm) ([`Boa`](crate::Boa), [`Ga`](crate::Ga)): an iteration
/// reports the best and mean fitness ([`IterationInfo`]); the stall rule watches the best.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SingleObjective {}

/// A [`MultiObjectiveProblem`](crate::MultiObjectiveProblem), optimised by
/// [`Nsga2`](crate::Nsga2): a generation reports the current front ([`GenerationInfo`]); the
/// stall rule watches its hypervolume (so it needs
/// [`Nsga2::reference_point`](crate::Nsga2::reference_point)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MultiObjective {}

impl ProblemKind for SingleObjective {
    type Info<'a> = IterationInfo<'a>;
    type Record = HistoryPoint;
    fn record(info: &IterationInfo<'_>) -> HistoryPoint {
        HistoryPoint {
            iteration: info.iteration,
            evaluations: info.evaluations,
            best: info.best_fitness,
            mean: info.mean_fitness,
        }
    }
    fn progress(record: &HistoryPoint) -> Option<f64> {
        Some(record.best)
    }
}

impl ProblemKind for MultiObjective {
    type Info<'a> = GenerationInfo<'a>;
    type Record = GenerationRecord;
    fn record(info: &GenerationInfo<'_>) -> GenerationRecord {
        info.record
    }
    fn progress(record: &GenerationRecord) -> Option<f64> {
        record.hypervolume
    }
}

/// Called by the [`Runner`](super::Runner) after the initial population and after every
/// iteration (e.g. to drive a progress bar or plot the front as it moves), with what an
/// iteration of the problem kind `K` reports. `dyn Observer` is a single-objective observer;
/// `dyn Observer<MultiObjective>` an NSGA-II one. Closures taking `&IterationInfo<'_>` or
/// `&GenerationInfo<'_>` work.
pub trait Observer<K: ProblemKind = SingleObjective> {
    /// Receives the state after an iteration.
    fn observe(&mut self, info: &K::Info<'_>);
}

impl<F: FnMut(&IterationInfo<'_>)> Observer for F {
    fn observe(&mut self, info: &IterationInfo<'_>) {
        self(info)
    }
}

impl<F: FnMut(&GenerationInfo<'_>)> Observer<MultiObjective> for F {
    fn observe(&mut self, info: &GenerationInfo<'_>) {
        self(info)
    }
}

/// What a single-objective iteration reports to the observers.
#[derive(Debug, Clone, Copy)]
pub struct IterationInfo<'a> {
    /// Iteration number (0 = the initial population).
    pub iteration: usize,
    /// Objective calls made so far.
    pub evaluations: usize,
    /// Cache hits so far.
    pub cache_hits: usize,
    /// Rejected candidates so far.
    pub rejections: usize,
    /// Best accepted fitness so far (`+∞` if none yet).
    pub best_fitness: f64,
    /// Mean fitness of the current population's accepted members.
    pub mean_fitness: f64,
    /// Best point so far.
    pub best_point: &'a [f64],
}

/// One entry of the convergence history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HistoryPoint {
    /// Iteration (0 = the initial population).
    pub iteration: usize,
    /// Objective calls made so far.
    pub evaluations: usize,
    /// Best accepted fitness so far.
    pub best: f64,
    /// Mean fitness of the current population's accepted members.
    pub mean: f64,
}

/// An observer that records the convergence history (best and mean per iteration).
#[derive(Debug, Clone, Default)]
pub struct ConvergenceRecorder {
    /// The recorded history.
    pub history: Vec<HistoryPoint>,
}

impl Observer for ConvergenceRecorder {
    fn observe(&mut self, info: &IterationInfo<'_>) {
        self.history.push(SingleObjective::record(info));
    }
}
