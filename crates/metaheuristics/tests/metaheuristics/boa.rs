//! Statistical and behavioural tests of the butterfly optimisation algorithm.

use mca_metaheuristics::functions::{Benchmark, TestFunction};
use mca_metaheuristics::{
    Boa, BoaSchedule, ConvergenceRecorder, Evaluation, LinearConstraint, PowerExponent, Problem,
    Runner,
};
use std::sync::Mutex;

/// Mean and standard deviation of the best fitness of `runs` runs of the author's setting
/// (30 butterflies, 500 iterations, p = 0.8, a = 0.1) in 30 dimensions.
fn reference_stats(f: TestFunction, schedule: BoaSchedule, runs: u64) -> (f64, f64) {
    let problem = Benchmark::new(f, 30);
    let bests: Vec<f64> = (0..runs)
        .map(|k| {
            Runner::new(&problem)
                .max_iterations(500)
                .seed(1 + k)
                .run(Boa::new(30).schedule(schedule))
                .unwrap()
                .best_fitness
        })
        .collect();
    let n = bests.len() as f64;
    let mean = bests.iter().sum::<f64>() / n;
    let std = (bests.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    (mean, std)
}

/// Arora & Singh's reference numbers (30 runs): sphere ≈ 1.3e-11, Ackley ≈ 6.0e-9,
/// Griewank ≈ 4.6e-12, Rosenbrock ≈ 28.94 ± 0.03. The same orders of magnitude with 8 runs.
#[test]
fn reference_code_lands_in_the_published_orders_of_magnitude() {
    for schedule in [BoaSchedule::Sequential, BoaSchedule::Synchronous] {
        let (m, _) = reference_stats(TestFunction::Sphere, schedule, 8);
        assert!((1e-12..1e-10).contains(&m), "sphere {m:e} ({schedule:?})");
        let (m, _) = reference_stats(TestFunction::Ackley, schedule, 8);
        assert!((1e-9..3e-8).contains(&m), "ackley {m:e} ({schedule:?})");
        let (m, _) = reference_stats(TestFunction::Griewank, schedule, 8);
        assert!((1e-13..1e-10).contains(&m), "griewank {m:e} ({schedule:?})");
        let (m, s) = reference_stats(TestFunction::Rosenbrock, schedule, 8);
        assert!((28.8..29.0).contains(&m), "rosenbrock {m} ({schedule:?})");
        assert!(s < 0.1, "rosenbrock std {s}");
    }
}

/// The global move targets `r1·r2·g*`: a shifted optimum is much harder than one at the origin.
#[test]
fn global_move_pulls_towards_the_origin() {
    let centred = Benchmark::new(TestFunction::Sphere, 10);
    let shifted = centred.with_shift(50.0);
    let run = |p: &Benchmark| {
        Runner::new(p)
            .max_iterations(200)
            .seed(3)
            .run(Boa::new(20))
            .unwrap()
            .best_fitness
    };
    let (c, s) = (run(&centred), run(&shifted));
    assert!(c < 1e-6 && s > 1e3 * c, "centred {c:e}, shifted {s:e}");
}

/// Counts every evaluated point: each iteration costs one evaluation per butterfly.
struct Counting {
    inner: Benchmark,
    calls: Mutex<usize>,
}
impl Problem for Counting {
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.inner.bounds()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        *self.calls.lock().unwrap() += 1;
        self.inner.evaluate(x)
    }
}

#[test]
fn one_evaluation_per_butterfly_per_iteration_and_history() {
    let p = Counting {
        inner: Benchmark::new(TestFunction::Rastrigin, 4),
        calls: Mutex::new(0),
    };
    let mut rec = ConvergenceRecorder::default();
    let r = Runner::new(&p)
        .max_iterations(25)
        .seed(9)
        .observer(&mut rec)
        .run(Boa::new(12))
        .unwrap();
    assert_eq!(r.evaluations, 12 * 26);
    assert_eq!(*p.calls.lock().unwrap(), 12 * 26);
    assert_eq!(r.history.len(), 26);
    assert_eq!(rec.history, r.history);
    // Best never increases; the mean is never below the best.
    for w in r.history.windows(2) {
        assert!(w[1].best <= w[0].best);
    }
    for h in &r.history {
        assert!(h.mean >= h.best);
    }
    assert_eq!(r.history.last().unwrap().best, r.best_fitness);
    assert_eq!(r.best_fitness, TestFunction::Rastrigin.value(&r.best_point));
}

#[test]
fn sensory_modality_follows_the_reference_recurrence() {
    let p = Benchmark::new(TestFunction::Sphere, 5);
    for t in [1usize, 7, 50] {
        let mut boa = Boa::new(10);
        let r = Runner::new(&p)
            .max_iterations(t)
            .seed(1)
            .run_mut(&mut boa)
            .unwrap();
        assert_eq!(r.iterations, t);
        let mut c: f64 = 0.01;
        for _ in 0..t {
            c += 0.025 / (c * t as f64);
        }
        assert_eq!(boa.current_sensory_modality(), c);
        // c² grows by ≈ 0.05/T per step: c_T ≈ √(c0² + 0.05) whatever T.
        if t == 50 {
            assert!((c - (0.01f64.powi(2) + 0.05).sqrt()).abs() < 0.01, "{c}");
        }
    }
}

#[test]
fn paper_setting_with_rising_exponent_converges() {
    assert_eq!(
        PowerExponent::Linear {
            start: 0.1,
            end: 0.3
        }
        .at(0, 11),
        0.1
    );
    assert!(
        (PowerExponent::Linear {
            start: 0.1,
            end: 0.3
        }
        .at(10, 11)
            - 0.3)
            .abs()
            < 1e-15
    );
    let p = Benchmark::new(TestFunction::Sphere, 10);
    let r = Runner::new(&p)
        .max_iterations(300)
        .seed(5)
        .run(Boa::paper(30))
        .unwrap();
    assert!(r.best_fitness < 1e-3, "{}", r.best_fitness);
}

/// Integer horizons with `Nc ≤ Np`; records every evaluated point.
struct Horizons {
    seen: Mutex<Vec<Vec<f64>>>,
}
impl Problem for Horizons {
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
        self.seen.lock().unwrap().push(x.to_vec());
        // The unconstrained optimum (20, 150) violates Nc ≤ Np: the optimum is on the edge.
        Evaluation::Fitness((x[0] - 20.0).powi(2) + (x[1] - 150.0).powi(2))
    }
}

#[test]
fn integer_rounding_and_constraint_repair_keep_every_point_feasible() {
    let p = Horizons {
        seen: Mutex::new(Vec::new()),
    };
    let r = Runner::new(&p)
        .max_iterations(150)
        .seed(11)
        .run(Boa::paper(20))
        .unwrap();
    let seen = p.seen.lock().unwrap();
    assert_eq!(seen.len(), r.evaluations);
    for x in seen.iter() {
        assert_eq!(x[0], x[0].round());
        assert_eq!(x[1], x[1].round());
        assert!((5.0..=2000.0).contains(&x[0]) && (2.0..=200.0).contains(&x[1]));
        assert!(x[1] <= x[0], "{x:?}");
    }
    // The constrained optimum is Np = Nc = 85 (fitness 2·65²).
    assert!(
        r.best_fitness <= 2.0 * 65.0f64.powi(2) * 1.05,
        "{:?}",
        r.best_point
    );
}
