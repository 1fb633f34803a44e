//! Tests of the MATLAB-style genetic algorithm.

use mca_metaheuristics::functions::{Benchmark, TestFunction};
use mca_metaheuristics::{
    Evaluation, Ga, GaOperators, LinearConstraint, Problem, Runner, Stall, StopReason,
};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::sync::Mutex;

/// A small integer problem with a known optimum, `Nc ≤ Np`-style constraints, recording every
/// evaluated point.
struct IntQuad {
    target: Vec<f64>,
    seen: Mutex<Vec<Vec<f64>>>,
}
impl IntQuad {
    fn new(target: &[f64]) -> Self {
        Self {
            target: target.to_vec(),
            seen: Mutex::new(Vec::new()),
        }
    }
}
impl Problem for IntQuad {
    fn dimension(&self) -> usize {
        3
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![5.0, 2.0, -10.0], vec![2000.0, 200.0, 10.0])
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        Some(vec![true, true, true])
    }
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        vec![
            LinearConstraint::less_equal(3, 1, 0), // x1 ≤ x0
            LinearConstraint {
                a: vec![0.0, 1.0, 1.0],
                b: 150.0,
            }, // x1 + x2 ≤ 150
        ]
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        self.seen.lock().unwrap().push(x.to_vec());
        Evaluation::Fitness(
            x.iter()
                .zip(&self.target)
                .enumerate()
                .map(|(i, (a, b))| (i + 1) as f64 * (a - b).powi(2))
                .sum(),
        )
    }
}

fn check_all_feasible(p: &IntQuad) {
    let seen = p.seen.lock().unwrap();
    assert!(!seen.is_empty());
    for x in seen.iter() {
        for v in x {
            assert_eq!(*v, v.round(), "{x:?}");
        }
        assert!((5.0..=2000.0).contains(&x[0]), "{x:?}");
        assert!((2.0..=200.0).contains(&x[1]), "{x:?}");
        assert!((-10.0..=10.0).contains(&x[2]), "{x:?}");
        assert!(x[1] <= x[0], "{x:?}");
        assert!(x[1] + x[2] <= 150.0, "{x:?}");
    }
}

#[test]
fn mixed_integer_ga_finds_a_known_integer_optimum() {
    let p = IntQuad::new(&[450.0, 9.0, -3.0]);
    let r = Runner::new(&p)
        .max_iterations(100)
        .seed(2)
        .stall(Stall::default())
        .run(Ga::new(100))
        .unwrap();
    assert_eq!(r.best_point, vec![450.0, 9.0, -3.0]);
    assert_eq!(r.best_fitness, 0.0);
    check_all_feasible(&p);
}

#[test]
fn optimum_on_the_constraint_edge_and_every_point_feasible() {
    // Unconstrained optimum (20, 150, 5) violates x1 ≤ x0 and x1 + x2 ≤ 150.
    for ops in [GaOperators::Continuous, GaOperators::MI_LXPM] {
        let p = IntQuad::new(&[20.0, 150.0, 5.0]);
        let r = Runner::new(&p)
            .max_iterations(150)
            .seed(4)
            .run(Ga::new(60).operators(ops))
            .unwrap();
        check_all_feasible(&p);
        // Brute force over the feasible integer points near the edge.
        let mut best = f64::INFINITY;
        for x0 in 5..=300 {
            for x1 in 2..=x0.min(200) {
                for x2 in -10..=10 {
                    if x1 + x2 <= 150 {
                        let x = [x0 as f64, x1 as f64, x2 as f64];
                        let f: f64 = (x[0] - 20.0).powi(2)
                            + 2.0 * (x[1] - 150.0).powi(2)
                            + 3.0 * (x[2] - 5.0).powi(2);
                        best = best.min(f);
                    }
                }
            }
        }
        assert!(
            r.best_fitness <= best * 1.01,
            "{ops:?}: {} vs {best} at {:?}",
            r.best_fitness,
            r.best_point
        );
    }
}

#[test]
fn beats_random_search_at_equal_budget() {
    let p = Benchmark::new(TestFunction::Rastrigin, 10);
    let (lo, hi) = p.bounds();
    let mut wins = 0;
    for seed in 0..5 {
        let r = Runner::new(&p)
            .max_iterations(100)
            .seed(seed)
            .run(Ga::new(50))
            .unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1000 + seed);
        let mut x = vec![0.0; 10];
        let mut best = f64::INFINITY;
        for _ in 0..r.evaluations {
            for i in 0..10 {
                x[i] = rng.random_range(lo[i]..hi[i]);
            }
            best = best.min(TestFunction::Rastrigin.value(&x));
        }
        if r.best_fitness < best {
            wins += 1;
        }
        assert!(
            r.best_fitness < 0.5 * best,
            "GA {} vs random {best}",
            r.best_fitness
        );
    }
    assert_eq!(wins, 5);
}

#[test]
fn continuous_ga_converges_on_sphere_and_elites_are_not_reevaluated() {
    let p = Benchmark::new(TestFunction::Sphere, 5);
    let r = Runner::new(&p)
        .max_iterations(200)
        .seed(8)
        .run(Ga::new(40))
        .unwrap();
    assert!(r.best_fitness < 1e-2, "{}", r.best_fitness);
    // 40 initial + 200 generations × (40 − ceil(0.05·40) = 2 elites).
    assert_eq!(r.evaluations, 40 + 200 * 38);
    for w in r.history.windows(2) {
        assert!(w[1].best <= w[0].best);
    }
}

/// Constant fitness: the best never changes, so the stall stop fires after 50 generations.
struct Flat;
impl Problem for Flat {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 2], vec![1.0; 2])
    }
    fn evaluate(&self, _: &[f64]) -> Evaluation {
        Evaluation::Fitness(1.0)
    }
}

#[test]
fn stall_stop_after_fifty_unchanged_generations() {
    let r = Runner::new(&Flat)
        .max_iterations(1000)
        .seed(1)
        .stall(Stall::default())
        .run(Ga::new(10))
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::Stalled);
    assert_eq!(r.iterations, 50);
    let r = Runner::new(&Flat)
        .max_iterations(30)
        .seed(1)
        .stall(Stall::default())
        .run(Ga::new(10))
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::MaxIterations);
    // A slowly improving objective does not stall.
    let p = Benchmark::new(TestFunction::Rosenbrock, 4);
    let r = Runner::new(&p)
        .max_evaluations(2000)
        .seed(1)
        .stall(Stall::default())
        .run(Ga::new(20))
        .unwrap();
    assert_eq!(r.stop_reason, StopReason::MaxEvaluations);
    assert!(r.evaluations >= 2000 && r.evaluations < 2000 + 20);
}

/// The paper's horizon search space with a smooth stand-in fitness whose optimum is the GA's
/// reported horizons (Np 450, Nc 9).
struct PaperHorizons;
impl Problem for PaperHorizons {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![5.0, 2.0], vec![2000.0, 200.0])
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        Some(vec![true, true])
    }
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        vec![LinearConstraint::less_equal(2, 1, 0)]
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation::Fitness(1.0 + ((x[0] - 450.0) / 100.0).powi(2) + ((x[1] - 9.0) / 5.0).powi(2))
    }
}

#[test]
fn table_ii_settings_on_the_horizon_space() {
    for (ga, name) in [
        (Ga::paper(), "paper"),
        (Ga::new(100).operators(GaOperators::MI_LXPM), "mi-lxpm"),
    ] {
        let cache = std::sync::Arc::new(mca_metaheuristics::EvalCache::new());
        let r = Runner::new(&PaperHorizons)
            .max_iterations(45)
            .seed(1)
            .stall(Stall::default())
            .cache(cache)
            .run(ga)
            .unwrap();
        assert!(r.iterations <= 45);
        assert!(
            (r.best_point[0] - 450.0).abs() <= 10.0 && (r.best_point[1] - 9.0).abs() <= 1.0,
            "{name}: {:?}",
            r.best_point
        );
        assert!(r.cache_hits > 0, "{name}");
    }
}
