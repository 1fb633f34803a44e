//! Cheap (pre-evaluation) constraints, `Problem::cheap_feasible`: the initial population and
//! every later candidate of the GA and the BOA lie inside them, a run on an empty region is a
//! typed error, and a cheap constraint that never binds changes nothing.

use mca_metaheuristics::{
    Boa, Error, EvalCache, Evaluation, Ga, GaOperators, LinearConstraint, Problem, RunReport,
    Runner, SearchSpace,
};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::sync::Arc;
use std::sync::Mutex;

/// Integer `(x0, x1) ∈ [0, 1000]²` with `x1 ≤ x0` and the thin cheap band
/// `|x0 − x1 − 300| ≤ 5` (0.8 % of the box). The fitness has its minimum on the band at
/// `(500, 200)`. Every evaluated point is recorded.
struct Band {
    /// `true`: the band is declared as a cheap constraint; `false`: it is only enforced by
    /// rejecting in `evaluate` (all a problem could do before cheap constraints).
    declared: bool,
    seen: Mutex<Vec<Vec<f64>>>,
}

const HALF_WIDTH: f64 = 5.0;
const OPTIMUM: [f64; 2] = [500.0, 200.0];

fn in_band(x: &[f64]) -> bool {
    (x[0] - x[1] - 300.0).abs() <= HALF_WIDTH
}

impl Band {
    fn new(declared: bool) -> Self {
        Self {
            declared,
            seen: Mutex::new(Vec::new()),
        }
    }
    fn seen(&self) -> Vec<Vec<f64>> {
        self.seen.lock().unwrap().clone()
    }
}

impl Problem for Band {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], vec![1000.0, 1000.0])
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        Some(vec![true, true])
    }
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        vec![LinearConstraint::less_equal(2, 1, 0)]
    }
    fn cheap_feasible(&self, x: &[f64]) -> bool {
        !self.declared || in_band(x)
    }
    fn describe_cheap_constraints(&self) -> String {
        "|x0 - x1 - 300| <= 5".into()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        self.seen.lock().unwrap().push(x.to_vec());
        if !in_band(x) {
            return Evaluation::Rejected {
                reason: "outside the band".into(),
            };
        }
        Evaluation::Fitness((x[0] - OPTIMUM[0]).powi(2) + 3.0 * (x[1] - OPTIMUM[1]).powi(2))
    }
}

fn ga(p: &Band, seed: u64, pop: usize, iters: usize, ops: GaOperators) -> RunReport {
    Runner::new(p)
        .max_iterations(iters)
        .seed(seed)
        .run(Ga::new(pop).operators(ops))
        .unwrap()
}

fn boa(p: &Band, seed: u64, pop: usize, iters: usize) -> RunReport {
    Runner::new(p)
        .max_iterations(iters)
        .seed(seed)
        .run(Boa::paper(pop))
        .unwrap()
}

fn assert_all_feasible(seen: &[Vec<f64>]) {
    assert!(!seen.is_empty());
    for x in seen {
        assert!(in_band(x), "{x:?} outside the band");
        assert!(x[1] <= x[0], "{x:?} violates x1 ≤ x0");
        assert!(
            x.iter()
                .all(|v| *v == v.round() && (0.0..=1000.0).contains(v))
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The sampler alone: every point of the population is in the band and the population is
    /// spread (not one point repaired many times).
    #[test]
    fn initial_population_lies_in_the_thin_band(seed in any::<u64>(), n in 2usize..40) {
        let p = Band::new(true);
        let space = SearchSpace::from_problem(&p).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut pop = vec![0.0; 2 * n];
        space
            .sample_population_with(&mut rng, &mut pop, &|x: &[f64]| p.cheap_feasible(x))
            .unwrap();
        let rows: Vec<Vec<f64>> = pop.chunks(2).map(<[f64]>::to_vec).collect();
        assert_all_feasible(&rows);
        let mut distinct = rows.clone();
        distinct.sort_by(|a, b| a.partial_cmp(b).unwrap());
        distinct.dedup();
        prop_assert!(distinct.len() * 4 >= n * 3, "{} distinct of {n}", distinct.len());
    }

    /// Whole runs: every candidate either algorithm evaluates (the initial population
    /// included) is inside the band, so nothing is rejected.
    #[test]
    fn ga_and_boa_evaluate_only_points_in_the_band(seed in any::<u64>()) {
        for ops in [GaOperators::Continuous, GaOperators::MI_LXPM] {
            let p = Band::new(true);
            let r = ga(&p, seed, 8, 4, ops);
            assert_all_feasible(&p.seen());
            prop_assert_eq!(r.rejections, 0);
        }
        let p = Band::new(true);
        let r = boa(&p, seed, 8, 4);
        assert_all_feasible(&p.seen());
        prop_assert_eq!(r.rejections, 0);
    }
}

#[test]
fn the_optimum_on_the_band_is_found() {
    for seed in 0..4 {
        let p = Band::new(true);
        let r = ga(&p, seed, 40, 60, GaOperators::Continuous);
        assert_eq!(r.best_point, OPTIMUM.to_vec(), "GA seed {seed}");
        assert_all_feasible(&p.seen());
        let p = Band::new(true);
        let r = ga(&p, seed, 40, 60, GaOperators::MI_LXPM);
        assert_eq!(r.best_point, OPTIMUM.to_vec(), "MI-LXPM seed {seed}");
        let p = Band::new(true);
        let r = boa(&p, seed, 40, 150);
        assert!(
            r.best_fitness <= 50.0,
            "BOA seed {seed}: {:?} = {}",
            r.best_point,
            r.best_fitness
        );
        assert_all_feasible(&p.seen());
    }
}

#[test]
fn undeclared_band_fails_small_runs_declared_band_does_not() {
    // With the band only enforced by rejection, a population of 8 drawn in the box almost
    // surely misses it (P(one point hits) ≈ 0.8 %), and the run fails.
    let mut failed = 0;
    for seed in 0..10 {
        let p = Band::new(false);
        match Runner::new(&p)
            .max_iterations(4)
            .seed(seed)
            .run(Ga::new(8).operators(GaOperators::Continuous))
        {
            Err(Error::RunFailed { cause, .. }) => {
                assert!(matches!(*cause, Error::AllRejected { .. }));
                failed += 1;
            }
            Ok(r) => assert!(r.best_fitness.is_finite()),
            Err(e) => panic!("{e}"),
        }
        // Declared: never fails.
        let p = Band::new(true);
        assert!(
            ga(&p, seed, 8, 4, GaOperators::Continuous)
                .best_fitness
                .is_finite()
        );
    }
    assert!(failed >= 5, "only {failed} of 10 undeclared runs failed");
}

#[test]
fn same_seed_same_result_with_one_and_two_threads() {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    for seed in [3, 4] {
        let run = |threads| {
            pool(threads).install(|| {
                let p = Band::new(true);
                let cache = Arc::new(EvalCache::new());
                let g = Runner::new(&p)
                    .max_iterations(15)
                    .seed(seed)
                    .cache(cache.clone())
                    .run(Ga::new(16))
                    .unwrap();
                let b = Runner::new(&p)
                    .max_iterations(15)
                    .seed(seed)
                    .cache(cache)
                    .run(Boa::paper(16))
                    .unwrap();
                (g, b)
            })
        };
        let ((g1, b1), (g2, b2)) = (run(1), run(2));
        for (a, b) in [(&g1, &g2), (&b1, &b2)] {
            assert_eq!(a.best_point, b.best_point);
            assert_eq!(a.best_fitness.to_bits(), b.best_fitness.to_bits());
            assert_eq!((a.evaluations, a.cache_hits), (b.evaluations, b.cache_hits));
            assert_eq!(a.history, b.history);
        }
    }
}

/// A cheap constraint that cuts nothing out of the box.
struct Quad {
    cheap: bool,
}
impl Problem for Quad {
    fn dimension(&self) -> usize {
        3
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![5.0, 2.0, -1.0], vec![300.0, 60.0, 1.0])
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        Some(vec![true, true, false])
    }
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        vec![LinearConstraint::less_equal(3, 1, 0)]
    }
    fn cheap_feasible(&self, x: &[f64]) -> bool {
        !self.cheap || x[0] + x[1] <= 1e6
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation::Fitness((x[0] - 40.0).powi(2) + (x[1] - 7.0).powi(2) + x[2] * x[2])
    }
}

#[test]
fn an_inactive_cheap_constraint_changes_nothing() {
    for seed in 0..3 {
        let with = Quad { cheap: true };
        let without = Quad { cheap: false };
        let a = Runner::new(&with)
            .max_iterations(20)
            .seed(seed)
            .run(Ga::new(12));
        let b = Runner::new(&without)
            .max_iterations(20)
            .seed(seed)
            .run(Ga::new(12));
        let (a, b) = (a.unwrap(), b.unwrap());
        assert_eq!(a.best_point, b.best_point);
        assert_eq!(a.history, b.history);
        let a = Runner::new(&with)
            .max_iterations(20)
            .seed(seed)
            .run(Boa::paper(12))
            .unwrap();
        let b = Runner::new(&without)
            .max_iterations(20)
            .seed(seed)
            .run(Boa::paper(12))
            .unwrap();
        assert_eq!(a.best_point, b.best_point);
        assert_eq!(a.history, b.history);
    }
}

/// A problem whose cheap constraint holds nowhere; `evaluate` must never be called.
struct Empty {
    integer: bool,
}
impl Problem for Empty {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], vec![50.0, 20.0])
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        Some(vec![self.integer; 2])
    }
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        vec![LinearConstraint::less_equal(2, 1, 0)]
    }
    fn cheap_feasible(&self, x: &[f64]) -> bool {
        x[0] + x[1] > 1000.0
    }
    fn describe_cheap_constraints(&self) -> String {
        "x0 + x1 > 1000".into()
    }
    fn evaluate(&self, _: &[f64]) -> Evaluation {
        panic!("evaluate called on an empty feasible region")
    }
}

#[test]
fn an_empty_feasible_region_is_a_typed_error() {
    for integer in [true, false] {
        let p = Empty { integer };
        for (algo, res) in [
            (
                "GA",
                Runner::new(&p).max_iterations(3).seed(5).run(Ga::new(8)),
            ),
            (
                "BOA",
                Runner::new(&p).max_iterations(3).seed(5).run(Boa::paper(8)),
            ),
        ] {
            let e = res.unwrap_err();
            let text = e.to_string();
            match e {
                Error::RunFailed {
                    algorithm,
                    seed: 5,
                    iterations: 0,
                    evaluations: 0,
                    cause,
                    ..
                } => {
                    assert_eq!(algorithm, algo);
                    match *cause {
                        Error::NoFeasiblePointFound {
                            tries: 10_000,
                            scanned,
                            exhaustive,
                            linear_violations,
                            cheap_violations,
                            cheap_constraint,
                        } => {
                            assert_eq!(cheap_constraint, "x0 + x1 > 1000");
                            // Integer: all 51·21 points of the box were scanned: a proof.
                            assert_eq!(exhaustive, integer);
                            if integer {
                                assert_eq!(scanned, 51 * 21);
                            } else {
                                assert_eq!(scanned, 1 << 20);
                            }
                            assert_eq!(linear_violations + cheap_violations, 10_000 + scanned);
                            assert!(cheap_violations > 0 && linear_violations > 0);
                        }
                        other => panic!("{other}"),
                    }
                }
                other => panic!("{other}"),
            }
            assert!(
                text.contains("x0 + x1 > 1000") && text.contains("seed 5"),
                "{text}"
            );
            if integer {
                assert!(text.contains("feasible region is empty"), "{text}");
            }
        }
    }
}

#[test]
fn the_scan_finds_a_single_feasible_point() {
    // Only (37, 12) of the 1000·200 integer points is feasible: 10 000 uniform tries find it
    // with probability ≈ 5 %, otherwise the deterministic scan does; every further point is
    // repaired onto it.
    struct One;
    impl Problem for One {
        fn dimension(&self) -> usize {
            2
        }
        fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
            (vec![0.0, 0.0], vec![999.0, 199.0])
        }
        fn integer_variables(&self) -> Option<Vec<bool>> {
            Some(vec![true, true])
        }
        fn cheap_feasible(&self, x: &[f64]) -> bool {
            x == [37.0, 12.0]
        }
        fn evaluate(&self, x: &[f64]) -> Evaluation {
            assert_eq!(x, [37.0, 12.0]);
            Evaluation::Fitness(1.0)
        }
    }
    for seed in 0..3 {
        let r = Runner::new(&One)
            .max_iterations(3)
            .seed(seed)
            .run(Ga::new(6))
            .unwrap();
        assert_eq!(r.best_point, vec![37.0, 12.0]);
        let r = Runner::new(&One)
            .max_iterations(3)
            .seed(seed)
            .run(Boa::paper(6))
            .unwrap();
        assert_eq!(r.best_point, vec![37.0, 12.0]);
    }
}
