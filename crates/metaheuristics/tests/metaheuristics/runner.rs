//! Runner, cache, determinism and bad-input tests.

use mca_metaheuristics::functions::{Benchmark, TestFunction};
use mca_metaheuristics::{
    Boa, BoaSchedule, Error, EvalCache, Evaluation, Ga, IterationInfo, LinearConstraint, Problem,
    RunReport, Runner,
};
use std::sync::Arc;

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
}

fn same(a: &RunReport, b: &RunReport) {
    assert_eq!(a.best_point, b.best_point);
    assert_eq!(a.best_fitness.to_bits(), b.best_fitness.to_bits());
    assert_eq!(a.evaluations, b.evaluations);
    assert_eq!(a.cache_hits, b.cache_hits);
    assert_eq!(a.history, b.history);
}

/// Integer problem with a rejected region: `x0 + x1 > 60` is rejected although it holds the
/// unconstrained minimum.
struct Rejecting;
impl Problem for Rejecting {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], vec![100.0, 100.0])
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        Some(vec![true, true])
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        if x[0] + x[1] > 60.0 {
            return Evaluation::Rejected {
                reason: "leaves the workspace".into(),
            };
        }
        Evaluation::Fitness((x[0] - 80.0).powi(2) + (x[1] - 80.0).powi(2))
    }
}

#[test]
fn identical_results_with_one_and_two_threads() {
    let cont = Benchmark::new(TestFunction::Ackley, 8);
    for seed in [1, 2] {
        let a = pool(1).install(|| {
            Runner::new(&cont)
                .max_iterations(40)
                .seed(seed)
                .run(Boa::new(16))
                .unwrap()
        });
        let b = pool(2).install(|| {
            Runner::new(&cont)
                .max_iterations(40)
                .seed(seed)
                .run(Boa::new(16))
                .unwrap()
        });
        same(&a, &b);
        let a = pool(1).install(|| {
            Runner::new(&cont)
                .max_iterations(40)
                .seed(seed)
                .run(Ga::new(16))
                .unwrap()
        });
        let b = pool(2).install(|| {
            Runner::new(&cont)
                .max_iterations(40)
                .seed(seed)
                .run(Ga::new(16))
                .unwrap()
        });
        same(&a, &b);
        // With a cache on an integer problem with rejections.
        let run = |threads: usize| {
            pool(threads).install(|| {
                let c = Arc::new(EvalCache::new());
                let g = Runner::new(&Rejecting)
                    .max_iterations(30)
                    .seed(seed)
                    .cache(c.clone())
                    .run(Ga::new(20))
                    .unwrap();
                let b = Runner::new(&Rejecting)
                    .max_iterations(30)
                    .seed(seed)
                    .cache(c)
                    .run(Boa::new(20))
                    .unwrap();
                (g, b)
            })
        };
        let (g1, b1) = run(1);
        let (g2, b2) = run(2);
        same(&g1, &g2);
        same(&b1, &b2);
    }
}

#[test]
fn different_seeds_give_different_runs() {
    let p = Benchmark::new(TestFunction::Rastrigin, 5);
    let a = Runner::new(&p)
        .max_iterations(20)
        .seed(1)
        .run(Boa::new(10))
        .unwrap();
    let b = Runner::new(&p)
        .max_iterations(20)
        .seed(2)
        .run(Boa::new(10))
        .unwrap();
    assert_ne!(a.best_point, b.best_point);
}

#[test]
fn rejected_candidates_never_become_best() {
    for seed in 0..4 {
        for r in [
            Runner::new(&Rejecting)
                .max_iterations(40)
                .seed(seed)
                .run(Ga::new(30))
                .unwrap(),
            Runner::new(&Rejecting)
                .max_iterations(40)
                .seed(seed)
                .run(Boa::new(30))
                .unwrap(),
        ] {
            assert!(
                r.best_point[0] + r.best_point[1] <= 60.0,
                "{:?}",
                r.best_point
            );
            assert!(r.rejections > 0);
            assert!(r.best_fitness.is_finite());
            for h in &r.history {
                assert!(h.best.is_finite() && h.mean.is_finite());
            }
        }
    }
    // The GA finds the constrained-by-rejection optimum (30, 30).
    let r = Runner::new(&Rejecting)
        .max_iterations(60)
        .seed(3)
        .run(Ga::new(40))
        .unwrap();
    assert_eq!(r.best_point, vec![30.0, 30.0]);
}

struct AllRejected;
impl Problem for AllRejected {
    fn dimension(&self) -> usize {
        1
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![1.0])
    }
    fn evaluate(&self, _: &[f64]) -> Evaluation {
        Evaluation::Rejected {
            reason: "always".into(),
        }
    }
}

#[test]
fn all_rejected_is_a_failed_run_with_its_context() {
    let e = Runner::new(&AllRejected)
        .max_iterations(3)
        .seed(11)
        .run(Boa::new(4))
        .unwrap_err();
    match &e {
        Error::RunFailed {
            algorithm: "BOA",
            seed: 11,
            iterations: 3,
            evaluations: 16,
            cache_hits: 0,
            rejections: 16,
            cause,
        } => assert_eq!(
            **cause,
            Error::AllRejected {
                evaluations: 16,
                last_reason: "always".into()
            }
        ),
        other => panic!("{other}"),
    }
    // The message quoted in docs/metaheuristics.md.
    assert_eq!(
        e.to_string(),
        "BOA run with seed 11 failed after 3 iterations (16 objective calls, 0 cache hits, 16 \
         rejected): all 16 evaluated candidates were rejected (last reason: always)"
    );
    let e = Runner::new(&AllRejected)
        .max_iterations(3)
        .run(Ga::new(4))
        .unwrap_err();
    match e {
        Error::RunFailed {
            algorithm: "GA",
            seed: 0,
            cause,
            ..
        } => assert!(matches!(*cause, Error::AllRejected { .. })),
        other => panic!("{other}"),
    }
}

#[test]
fn cache_changes_counts_not_results_and_is_shareable() {
    let plain = Runner::new(&Rejecting)
        .max_iterations(30)
        .seed(5)
        .run(Ga::new(20))
        .unwrap();
    let cache = Arc::new(EvalCache::new());
    let first = Runner::new(&Rejecting)
        .max_iterations(30)
        .seed(5)
        .cache(cache.clone())
        .run(Ga::new(20))
        .unwrap();
    assert_eq!(plain.best_point, first.best_point);
    assert_eq!(plain.history, {
        // the history's evaluation counts differ; compare best and mean only
        first.history.iter().zip(&plain.history).for_each(|(a, b)| {
            assert_eq!(a.best, b.best);
            assert_eq!(a.mean, b.mean);
        });
        plain.history.clone()
    });
    assert!(first.cache_hits > 0);
    assert_eq!(first.evaluations + first.cache_hits, plain.evaluations);
    assert_eq!(cache.len(), first.evaluations);
    // The same run again with the shared cache: no objective call at all.
    let again = Runner::new(&Rejecting)
        .max_iterations(30)
        .seed(5)
        .cache(cache.clone())
        .run(Ga::new(20))
        .unwrap();
    assert_eq!(again.evaluations, 0);
    assert_eq!(again.cache_hits, plain.evaluations);
    assert_eq!(again.best_point, plain.best_point);
    assert_eq!(cache.hits(), first.cache_hits + again.cache_hits);
    let key: Vec<i64> = plain.best_point.iter().map(|v| *v as i64).collect();
    assert_eq!(cache.fitness(&key), Some(Some(plain.best_fitness)));
    assert_eq!(cache.fitness(&[-1, -1]), None);
}

#[test]
fn evaluation_budget_counts_cache_hits_so_a_cache_never_changes_a_run() {
    let plain = Runner::new(&Rejecting)
        .max_evaluations(500)
        .seed(6)
        .run(Boa::new(10))
        .unwrap();
    let cache = Arc::new(EvalCache::new());
    for _ in 0..2 {
        let cached = Runner::new(&Rejecting)
            .max_evaluations(500)
            .seed(6)
            .cache(cache.clone())
            .run(Boa::new(10))
            .unwrap();
        assert_eq!(cached.iterations, plain.iterations);
        assert_eq!(cached.best_point, plain.best_point);
        assert_eq!(cached.evaluations + cached.cache_hits, plain.evaluations);
    }
    assert_eq!(plain.evaluations, 500);
}

#[test]
fn observers_see_every_iteration() {
    let p = Benchmark::new(TestFunction::Griewank, 3);
    let mut seen = Vec::new();
    let mut obs = |i: &IterationInfo<'_>| seen.push((i.iteration, i.evaluations, i.best_fitness));
    let r = Runner::new(&p)
        .max_iterations(10)
        .seed(1)
        .observer(&mut obs)
        .run(Boa::new(5))
        .unwrap();
    assert_eq!(seen.len(), 11);
    assert_eq!(seen[0], (0, 5, r.history[0].best));
    assert_eq!(seen[10].1, 55);
    assert!(r.wall_time.as_nanos() > 0);
}

struct NanAt(f64);
impl Problem for NanAt {
    fn dimension(&self) -> usize {
        1
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0], vec![1.0])
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation::Fitness(if x[0] > self.0 { f64::NAN } else { x[0] })
    }
}

#[test]
fn nan_fitness_is_a_typed_error() {
    for threads in [1, 2] {
        let e = pool(threads)
            .install(|| Runner::new(&NanAt(0.05)).max_iterations(5).run(Boa::new(6)))
            .unwrap_err();
        match e {
            Error::NonFiniteFitness { value, point } => {
                assert!(value.is_nan());
                assert!(point[0] > 0.05);
            }
            other => panic!("{other}"),
        }
    }
    let e = Runner::new(&NanAt(0.05))
        .max_iterations(5)
        .run(Ga::new(6))
        .unwrap_err();
    assert!(matches!(e, Error::NonFiniteFitness { .. }));
    let e = Runner::new(&NanAt(0.05))
        .max_iterations(5)
        .run(Boa::new(6).schedule(BoaSchedule::Sequential))
        .unwrap_err();
    assert!(matches!(e, Error::NonFiniteFitness { .. }));
}

/// A problem with configurable description, for bad-input tests.
struct Bad {
    dim: usize,
    lower: Vec<f64>,
    upper: Vec<f64>,
    integer: Option<Vec<bool>>,
    cons: Vec<LinearConstraint>,
}
impl Problem for Bad {
    fn dimension(&self) -> usize {
        self.dim
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (self.lower.clone(), self.upper.clone())
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        self.integer.clone()
    }
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        self.cons.clone()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation::Fitness(x.iter().sum())
    }
}

fn bad(lower: Vec<f64>, upper: Vec<f64>) -> Bad {
    Bad {
        dim: lower.len(),
        lower,
        upper,
        integer: None,
        cons: vec![],
    }
}

/// The error of both algorithms on `p` (the cause of a failed run), which must agree.
fn err(p: &Bad) -> Error {
    let cause = |e: Error| match e {
        Error::RunFailed { cause, .. } => *cause,
        other => other,
    };
    let a = Runner::new(p)
        .max_iterations(3)
        .run(Boa::new(4))
        .unwrap_err();
    let b = Runner::new(p)
        .max_iterations(3)
        .run(Ga::new(4))
        .unwrap_err();
    let (a, b) = (cause(a), cause(b));
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    a
}

#[test]
fn bad_input_gives_typed_errors() {
    assert!(matches!(
        err(&bad(vec![], vec![])),
        Error::EmptyBounds { .. }
    ));
    let mut p = bad(vec![0.0, 0.0], vec![1.0, 1.0]);
    p.upper.pop();
    assert!(matches!(err(&p), Error::EmptyBounds { upper: 1, .. }));
    assert!(matches!(
        err(&bad(vec![0.0, 2.0], vec![1.0, 1.0])),
        Error::InvertedBounds { index: 1, .. }
    ));
    assert!(matches!(
        err(&bad(vec![f64::NAN], vec![1.0])),
        Error::NonFiniteBound { index: 0, .. }
    ));
    assert!(matches!(
        err(&bad(vec![0.0], vec![f64::INFINITY])),
        Error::NonFiniteBound { .. }
    ));
    let mut p = bad(vec![0.2], vec![0.8]);
    p.integer = Some(vec![true]);
    assert!(matches!(err(&p), Error::NoIntegerInBounds { .. }));
    p.integer = Some(vec![true, false]);
    assert!(matches!(err(&p), Error::IntegerMaskLength { got: 2, .. }));
    // x0 + x1 ≤ −1 on [0, 1]²: the box minimum 0 exceeds −1.
    let mut p = bad(vec![0.0, 0.0], vec![1.0, 1.0]);
    p.cons = vec![LinearConstraint {
        a: vec![1.0, 1.0],
        b: -1.0,
    }];
    match err(&p) {
        Error::InfeasibleConstraint {
            row: 0,
            box_minimum,
            rhs,
        } => assert_eq!((box_minimum, rhs), (0.0, -1.0)),
        e => panic!("{e}"),
    }
    // Integer box minimum: x ∈ [0.5, 1.5] integer → x = 1; x ≤ 0.7 is infeasible.
    let mut p = bad(vec![0.5], vec![1.5]);
    p.integer = Some(vec![true]);
    p.cons = vec![LinearConstraint {
        a: vec![1.0],
        b: 0.7,
    }];
    assert!(matches!(err(&p), Error::InfeasibleConstraint { .. }));
    // Each row feasible alone, jointly infeasible: found by sampling.
    let mut p = bad(vec![0.0], vec![1.0]);
    p.cons = vec![
        LinearConstraint {
            a: vec![1.0],
            b: 0.3,
        },
        LinearConstraint {
            a: vec![-1.0],
            b: -0.6,
        },
    ];
    match err(&p) {
        Error::NoFeasiblePointFound {
            tries: 10_000,
            scanned,
            exhaustive: false,
            linear_violations,
            cheap_violations: 0,
            ..
        } => {
            // Continuous: the scan is a grid of 2^20 points, not a proof.
            assert_eq!(scanned, 1 << 20);
            assert_eq!(linear_violations, 10_000 + (1 << 20));
        }
        e => panic!("{e}"),
    }
    // The same on the integers 0..=10 (x ≤ 3.3 and x ≥ 6.6): the scan covers the box, so the
    // region is proved empty.
    let mut p = bad(vec![0.0], vec![10.0]);
    p.integer = Some(vec![true]);
    p.cons = vec![
        LinearConstraint {
            a: vec![1.0],
            b: 3.3,
        },
        LinearConstraint {
            a: vec![-1.0],
            b: -6.6,
        },
    ];
    match err(&p) {
        Error::NoFeasiblePointFound {
            scanned: 11,
            exhaustive: true,
            ..
        } => {}
        e => panic!("{e}"),
    }
    let mut p = bad(vec![0.0], vec![1.0]);
    p.cons = vec![LinearConstraint {
        a: vec![1.0, 2.0],
        b: 0.3,
    }];
    assert!(matches!(err(&p), Error::MalformedConstraint { row: 0, .. }));
    p.cons = vec![LinearConstraint {
        a: vec![f64::NAN],
        b: 0.3,
    }];
    assert!(matches!(err(&p), Error::MalformedConstraint { .. }));

    let ok = bad(vec![0.0], vec![1.0]);
    for pop in [0, 1] {
        let e = Runner::new(&ok)
            .max_iterations(3)
            .run(Boa::new(pop))
            .unwrap_err();
        assert!(matches!(e, Error::PopulationTooSmall { .. }), "{e}");
        let e = Runner::new(&ok)
            .max_iterations(3)
            .run(Ga::new(pop))
            .unwrap_err();
        assert!(matches!(e, Error::PopulationTooSmall { .. }), "{e}");
    }
    let e = Runner::new(&ok).run(Boa::new(4)).unwrap_err();
    assert!(matches!(e, Error::InvalidBudget { .. }));
    let e = Runner::new(&ok)
        .max_iterations(0)
        .run(Boa::new(4))
        .unwrap_err();
    assert!(matches!(e, Error::InvalidBudget { .. }));
    let e = Runner::new(&ok)
        .max_iterations(3)
        .run(Boa::new(4).switch_probability(1.5))
        .unwrap_err();
    assert!(matches!(
        e,
        Error::InvalidParameter {
            name: "switch_probability",
            ..
        }
    ));
    let e = Runner::new(&ok)
        .max_iterations(3)
        .run(Ga::new(4).crossover_fraction(f64::NAN))
        .unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { .. }));
    let e = Runner::new(&ok)
        .max_iterations(3)
        .run(Ga::new(4).elite_count(4))
        .unwrap_err();
    assert!(matches!(
        e,
        Error::InvalidParameter {
            name: "elite_count",
            ..
        }
    ));
    let e = Runner::new(&ok)
        .max_iterations(3)
        .cache(Arc::new(EvalCache::new()))
        .run(Ga::new(4))
        .unwrap_err();
    assert!(matches!(e, Error::CacheNeedsIntegerProblem { index: 0 }));
}

/// Records which threads call the objective.
struct ThreadSpy(std::sync::Mutex<std::collections::HashSet<std::thread::ThreadId>>);
impl Problem for ThreadSpy {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 2], vec![1.0; 2])
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        self.0.lock().unwrap().insert(std::thread::current().id());
        std::thread::sleep(std::time::Duration::from_millis(2));
        Evaluation::Fitness(x[0] + x[1])
    }
}

#[test]
fn batches_are_evaluated_on_every_pool_thread() {
    for threads in [1, 2] {
        let spy = ThreadSpy(Default::default());
        pool(threads).install(|| {
            Runner::new(&spy)
                .max_iterations(2)
                .run(Boa::new(8))
                .unwrap()
        });
        assert_eq!(spy.0.lock().unwrap().len(), threads);
    }
}
