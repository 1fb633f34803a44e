//! Test functions: known values, shifts, parsing.

use approx::assert_abs_diff_eq;
use mca_metaheuristics::functions::{Benchmark, TestFunction};
use mca_metaheuristics::{Evaluation, Problem};

#[test]
fn optimum_is_zero_at_the_shift() {
    for f in TestFunction::ALL {
        for d in [1, 2, 30, 100] {
            for shift in [f.optimum_coordinate(), 3.5, -7.0] {
                let p = Benchmark::new(f, d).with_shift(shift);
                let x = vec![shift; d];
                match p.evaluate(&x) {
                    Evaluation::Fitness(v) => assert_abs_diff_eq!(v, 0.0, epsilon = 1e-12),
                    Evaluation::Rejected { .. } => panic!("rejected"),
                }
                let mut y = x.clone();
                y[0] += 0.5;
                let Evaluation::Fitness(v) = p.evaluate(&y) else {
                    panic!()
                };
                // (Rosenbrock in one variable is identically zero: it has no pairs.)
                assert!(
                    v > 0.0 || (f == TestFunction::Rosenbrock && d == 1),
                    "{f} d={d}"
                );
            }
        }
    }
}

#[test]
fn known_values() {
    let ones = [1.0; 4];
    assert_eq!(TestFunction::Sphere.value(&ones), 4.0);
    // Rastrigin at integers: Σ x² (the cosines are 1).
    assert_abs_diff_eq!(
        TestFunction::Rastrigin.value(&[1.0, -2.0]),
        5.0,
        epsilon = 1e-12
    );
    // Rosenbrock at the origin: d − 1.
    assert_eq!(TestFunction::Rosenbrock.value(&[0.0; 5]), 4.0);
    assert_eq!(TestFunction::Rosenbrock.value(&ones), 0.0);
    // Griewank at (π√1·… ) independent check: one variable, x = 2π → 1 + π²/1000 − cos 2π.
    let x = 2.0 * std::f64::consts::PI;
    assert_abs_diff_eq!(
        TestFunction::Griewank.value(&[x]),
        x * x / 4000.0,
        epsilon = 1e-12
    );
    // Ackley at x = 1 (1-D): −20 e^{−0.2} − e^{1} + 20 + e = 20 − 20 e^{−0.2}.
    assert_abs_diff_eq!(
        TestFunction::Ackley.value(&[1.0]),
        20.0 - 20.0 * (-0.2f64).exp(),
        epsilon = 1e-12
    );
}

#[test]
fn parsing_and_boxes() {
    for f in TestFunction::ALL {
        assert_eq!(f.name().parse::<TestFunction>().unwrap(), f);
        assert_eq!(
            f.to_string()
                .to_uppercase()
                .parse::<TestFunction>()
                .unwrap(),
            f
        );
    }
    assert!("schwefel".parse::<TestFunction>().is_err());
    let (lo, hi) = Benchmark::new(TestFunction::Griewank, 3).bounds();
    assert_eq!((lo, hi), (vec![-600.0; 3], vec![600.0; 3]));
}
