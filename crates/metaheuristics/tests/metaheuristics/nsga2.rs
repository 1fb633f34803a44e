//! NSGA-II: convergence to the analytic ZDT1/ZDT2 fronts, rejected candidates, constrained
//! domination, integer variables and constraints, 1 vs 2 threads, observers, the `Runner`'s
//! budgets and stall rule, bad input, and the Pareto utilities against brute-force /
//! independent computations.
//!
//! The measured numbers of `docs/metaheuristics.md` are printed by
//! `cargo test -p mca-metaheuristics --test metaheuristics nsga2::zdt -- --nocapture --test-threads 1`.

use mca_metaheuristics::functions::{Zdt, ZdtBenchmark};
use mca_metaheuristics::{
    Error, GenerationInfo, GenerationRecord, LinearConstraint, MultiObjectiveProblem, Nsga2,
    ParetoReport, Rejection, Runner, Stall, StopReason, constrained_non_dominated_fronts,
    crowding_distance, dominates, hypervolume, non_dominated_fronts,
};
use proptest::prelude::*;
use std::collections::HashSet;
use std::sync::Mutex;

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
}

// ---------------------------------------------------------------------------------------------
// Independent reference computations (written from the definitions, not from the library).

/// `a` dominates `b` (minimisation), written out from the definition.
fn ref_dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
}

/// Deb's constrained domination from its three cases.
fn ref_constrained(a: &[f64], va: f64, b: &[f64], vb: f64) -> bool {
    (va == 0.0 && vb > 0.0)
        || (va > 0.0 && vb > 0.0 && va < vb)
        || (va == 0.0 && vb == 0.0 && ref_dominates(a, b))
}

/// Fronts by repeated peeling: the members of the remaining set that no remaining member
/// dominates (O(n³), the definition of the ranking).
fn brute_force_fronts(f: &[f64], v: &[f64], m: usize) -> Vec<Vec<usize>> {
    let n = v.len();
    let row = |i: usize| &f[i * m..(i + 1) * m];
    let mut remaining: Vec<usize> = (0..n).collect();
    let mut fronts = Vec::new();
    while !remaining.is_empty() {
        let front: Vec<usize> = remaining
            .iter()
            .copied()
            .filter(|&p| {
                !remaining
                    .iter()
                    .any(|&q| q != p && ref_constrained(row(q), v[q], row(p), v[p]))
            })
            .collect();
        remaining.retain(|i| !front.contains(i));
        fronts.push(front);
    }
    fronts
}

/// Hypervolume by inclusion–exclusion over all non-empty subsets: the volume of the
/// intersection of the boxes `[a, r]` of a subset is the box from the component-wise maximum.
fn inclusion_exclusion(points: &[f64], m: usize, r: &[f64]) -> f64 {
    let n = points.len() / m;
    let mut total = 0.0;
    for mask in 1u32..(1 << n) {
        let mut corner = vec![f64::NEG_INFINITY; m];
        for i in 0..n {
            if mask & (1 << i) != 0 {
                for k in 0..m {
                    corner[k] = corner[k].max(points[i * m + k]);
                }
            }
        }
        let vol: f64 = (0..m).map(|k| (r[k] - corner[k]).max(0.0)).product();
        let sign = if mask.count_ones() % 2 == 1 {
            1.0
        } else {
            -1.0
        };
        total += sign * vol;
    }
    total
}

/// ZDT1/ZDT2 objectives written out from Zitzler, Deb & Thiele (2000).
fn zdt_reference(which: Zdt, x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (n - 1.0);
    let f1 = x[0];
    let f2 = match which {
        Zdt::Zdt1 => g * (1.0 - (f1 / g).sqrt()),
        Zdt::Zdt2 => g * (1.0 - (f1 / g).powi(2)),
        _ => unreachable!(),
    };
    (f1, f2)
}

/// The analytic Pareto front `f₂ = h(f₁)`, `f₁ ∈ [0, 1]`.
fn analytic_front(which: Zdt, t: f64) -> f64 {
    match which {
        Zdt::Zdt1 => 1.0 - t.sqrt(),
        Zdt::Zdt2 => 1.0 - t * t,
        _ => unreachable!(),
    }
}

/// The analytic hypervolume w.r.t. `(r, r)`, `r ≥ 1`: the square `[0, r]²` minus the area
/// under the front, `∫₀¹ h(t) dt` (ZDT1: `1 − 2/3`; ZDT2: `1 − 1/3`).
fn analytic_hypervolume(which: Zdt, r: f64) -> f64 {
    let under = match which {
        Zdt::Zdt1 => 1.0 - 2.0 / 3.0,
        Zdt::Zdt2 => 1.0 - 1.0 / 3.0,
        _ => unreachable!(),
    };
    r * r - under
}

/// The largest hypervolume w.r.t. `(r, r)` of `mu` points on the analytic front that we can
/// find (a lower bound of the optimal μ-distribution): the extremes `f₁ = 0, 1` fixed, each
/// interior point moved to maximise its own contribution `(t₊ − t)(h(t₋) − h(t))` between its
/// neighbours (golden section), 300 sweeps. It shows how much of the gap to the analytic
/// hypervolume no front of `mu` points can close.
fn best_finite_front_hypervolume(which: Zdt, mu: usize, r: f64) -> f64 {
    let h = |t: f64| analytic_front(which, t);
    let mut ts: Vec<f64> = (0..mu).map(|i| i as f64 / (mu - 1) as f64).collect();
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..300 {
        for i in 1..mu - 1 {
            let (prev, next) = (ts[i - 1], ts[i + 1]);
            let gain = |t: f64| (next - t) * (h(prev) - h(t));
            let (mut a, mut b) = (prev, next);
            for _ in 0..60 {
                let (c, d) = (b - phi * (b - a), a + phi * (b - a));
                if gain(c) > gain(d) {
                    b = d;
                } else {
                    a = c;
                }
            }
            ts[i] = 0.5 * (a + b);
        }
    }
    // Staircase area, written out independently of the library.
    let mut volume = 0.0;
    let mut previous = r;
    for &t in &ts {
        volume += (r - t) * (previous - h(t));
        previous = h(t);
    }
    volume
}

/// Euclidean distance from `(a, b)` to the analytic front: a grid of 10 001 points, then a
/// golden-section refinement between the best grid point's neighbours.
fn distance_to_front(which: Zdt, a: f64, b: f64) -> f64 {
    let d2 = |t: f64| (a - t).powi(2) + (b - analytic_front(which, t)).powi(2);
    let steps: usize = 10_000;
    let best = (0..=steps)
        .min_by(|&i, &j| d2(i as f64 / steps as f64).total_cmp(&d2(j as f64 / steps as f64)))
        .unwrap();
    let (mut lo, mut hi) = (
        (best.saturating_sub(1)) as f64 / steps as f64,
        ((best + 1).min(steps)) as f64 / steps as f64,
    );
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (c, d) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        if d2(c) < d2(d) {
            hi = d;
        } else {
            lo = c;
        }
    }
    let t = 0.5 * (lo + hi);
    d2(t).min(d2(best as f64 / steps as f64)).sqrt()
}

/// Generational distance: the mean Euclidean distance of the front's points to the analytic
/// front. Also checks each distance against the vertical gap `f₂ − h(f₁)`, an upper bound.
fn generational_distance(which: Zdt, report: &ParetoReport) -> f64 {
    let mut sum = 0.0;
    for p in &report.front {
        let (a, b) = (p.objectives[0], p.objectives[1]);
        let d = distance_to_front(which, a, b);
        let vertical = b - analytic_front(which, a);
        assert!(vertical >= -1e-12, "below the Pareto front: {p:?}");
        assert!(d <= vertical + 1e-12, "{d} > {vertical}");
        sum += d;
    }
    sum / report.front.len() as f64
}

fn assert_mutually_non_dominated(report: &ParetoReport) {
    for (i, a) in report.front.iter().enumerate() {
        for (j, b) in report.front.iter().enumerate() {
            if i != j {
                assert!(
                    !ref_dominates(&a.objectives, &b.objectives),
                    "{a:?} dominates {b:?}"
                );
                assert_ne!(a.x, b.x, "duplicate decision vector in the front");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Convergence on ZDT1 and ZDT2.

/// Population 100, 250 generations (25 100 evaluations, Deb et al. 2002 section V), 30
/// variables, default operators, seeds 1..=5. Every run must have: generational distance to
/// the analytic front < 5e-3; hypervolume w.r.t. (1.1, 1.1) within `hv_tolerance` of the
/// analytic value and within 1 % of the best 100-point front we can construct; a front of
/// ≥ 90 distinct points spanning f₁ ∈ [0.01, 0.99].
fn zdt_converges(which: Zdt, hv_tolerance: f64) {
    let problem = ZdtBenchmark::new(which, 30);
    let reference = [1.1, 1.1];
    let optimum = analytic_hypervolume(which, reference[0]);
    let best_finite = best_finite_front_hypervolume(which, 100, reference[0]);
    assert!(best_finite < optimum);
    println!(
        "{}: analytic HV {optimum:.5}; best 100-point front found {best_finite:.5} (gap {:.3} %)",
        which.name(),
        100.0 * (optimum - best_finite) / optimum
    );
    let (mut gds, mut gaps) = (Vec::new(), Vec::new());
    for seed in 1..=5 {
        let report = Runner::multi_objective(&problem)
            .max_iterations(250)
            .seed(seed)
            .run(Nsga2::new(100).reference_point(reference.to_vec()))
            .unwrap();
        assert_eq!(report.evaluations, 100 * 251);
        assert_eq!(report.rejections, 0);
        assert_mutually_non_dominated(&report);
        for p in &report.front {
            let (f1, f2) = zdt_reference(which, &p.x);
            assert_eq!(p.objectives, vec![f1, f2]);
        }
        let gd = generational_distance(which, &report);
        // The front's hypervolume, recomputed by the library function and by a sweep here.
        let flat: Vec<f64> = report
            .front
            .iter()
            .flat_map(|p| p.objectives.clone())
            .collect();
        let hv = hypervolume(&flat, 2, &reference).unwrap();
        let mut sweep = 0.0;
        let mut prev = reference[1];
        for p in &report.front {
            sweep += (reference[0] - p.objectives[0]) * (prev - p.objectives[1]);
            prev = p.objectives[1];
        }
        assert!((hv - sweep).abs() < 1e-12, "{hv} vs {sweep}");
        assert_eq!(report.history.last().unwrap().hypervolume, Some(hv));
        let gap = (optimum - hv) / optimum;
        let (lo, hi) = (
            report.front.first().unwrap().objectives[0],
            report.front.last().unwrap().objectives[0],
        );
        println!(
            "{} seed {seed}: front {} points, f1 ∈ [{lo:.4}, {hi:.4}], GD {gd:.3e}, HV {hv:.5} \
             (gap {:.3} % to analytic, {:.3} % to best 100-point), \
             HV after 50/100/250 generations {:.5}/{:.5}/{:.5}",
            which.name(),
            report.front.len(),
            100.0 * gap,
            100.0 * (best_finite - hv) / best_finite,
            report.history[50].hypervolume.unwrap(),
            report.history[100].hypervolume.unwrap(),
            report.history[250].hypervolume.unwrap(),
        );
        assert!(gd < 5e-3, "seed {seed}: GD {gd}");
        assert!(
            hv < optimum,
            "a finite front cannot exceed the analytic hypervolume"
        );
        assert!(gap < hv_tolerance, "seed {seed}: HV gap {gap}");
        assert!(
            hv > 0.99 * best_finite,
            "seed {seed}: HV {hv} vs {best_finite}"
        );
        assert!(report.front.len() >= 90, "{}", report.front.len());
        assert!(lo < 0.01 && hi > 0.99, "front spans [{lo}, {hi}]");
        gds.push(gd);
        gaps.push(gap);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "{}: mean GD {:.3e} (max {:.3e}), mean HV gap {:.3} % (max {:.3} %)",
        which.name(),
        mean(&gds),
        gds.iter().copied().fold(0.0, f64::max),
        100.0 * mean(&gaps),
        100.0 * gaps.iter().copied().fold(0.0, f64::max)
    );
}

#[test]
fn zdt1_reaches_the_analytic_front() {
    zdt_converges(Zdt::Zdt1, 0.015);
}

#[test]
fn zdt2_reaches_the_analytic_front() {
    zdt_converges(Zdt::Zdt2, 0.02);
}

#[test]
fn analytic_reference_values_are_consistent() {
    // The analytic hypervolume against a dense sample of the analytic front (from below).
    for which in [Zdt::Zdt1, Zdt::Zdt2] {
        let k = 20_000;
        let pts: Vec<f64> = (0..=k)
            .flat_map(|i| {
                let t = i as f64 / k as f64;
                [t, analytic_front(which, t)]
            })
            .collect();
        let hv = hypervolume(&pts, 2, &[1.1, 1.1]).unwrap();
        let exact = analytic_hypervolume(which, 1.1);
        assert!(hv < exact && exact - hv < 1e-4, "{hv} vs {exact}");
        // Points on the front are at distance 0; a point above it at its normal distance.
        assert!(distance_to_front(which, 0.25, analytic_front(which, 0.25)) < 1e-9);
    }
    // ZDT1 at (0.25, 0.5 + δ): the normal of f₂ = 1 − √f₁ at t = 0.25 is (1, 1) / √2 scaled.
    let d = distance_to_front(Zdt::Zdt1, 0.25, 0.6);
    assert!(d > 0.0 && d < 0.1);
}

// ---------------------------------------------------------------------------------------------
// Rejections and constrained domination.

/// ZDT1 in 10 variables with the band `0.3 < x₁ < 0.5` rejected (it holds part of the
/// unconstrained front). `degree`: report the distance into the band as the violation.
struct Holed {
    degree: bool,
    rejected: Mutex<HashSet<Vec<u64>>>,
}

impl Holed {
    fn new(degree: bool) -> Self {
        Self {
            degree,
            rejected: Mutex::new(HashSet::new()),
        }
    }
}

impl MultiObjectiveProblem for Holed {
    fn dimension(&self) -> usize {
        10
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 10], vec![1.0; 10])
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], out: &mut [f64]) -> Result<(), Rejection> {
        if x[0] > 0.3 && x[0] < 0.5 {
            self.rejected
                .lock()
                .unwrap()
                .insert(x.iter().map(|v| v.to_bits()).collect());
            let depth = (x[0] - 0.3).min(0.5 - x[0]);
            return Err(if self.degree {
                Rejection::with_violation("in the hole", depth)
            } else {
                Rejection::new("in the hole")
            });
        }
        Zdt::Zdt1.value(x, out);
        Ok(())
    }
}

#[test]
fn rejected_candidates_never_appear_in_the_front() {
    for degree in [false, true] {
        let problem = Holed::new(degree);
        let mut last: Option<GenerationRecord> = None;
        let mut observer = |info: &GenerationInfo<'_>| {
            // The observed front never holds a point of the hole either.
            for p in info.front_objectives.chunks(2) {
                assert!(!(p[0] > 0.3 && p[0] < 0.5), "{p:?}");
            }
            last = Some(info.record);
        };
        let report = Runner::multi_objective(&problem)
            .max_iterations(150)
            .seed(4)
            .observer(&mut observer)
            .run(Nsga2::new(60))
            .unwrap();
        let rejected = problem.rejected.lock().unwrap();
        assert!(report.rejections > 100, "{}", report.rejections);
        assert_eq!(last.unwrap().rejections, report.rejections);
        assert_mutually_non_dominated(&report);
        for p in &report.front {
            let key: Vec<u64> = p.x.iter().map(|v| v.to_bits()).collect();
            assert!(
                !rejected.contains(&key),
                "rejected point in the front: {p:?}"
            );
            assert!(!(p.x[0] > 0.3 && p.x[0] < 0.5), "{p:?}");
            // Still on the analytic ZDT1 front outside the hole.
            assert!(
                p.objectives[1] - (1.0 - p.objectives[0].sqrt()) < 0.05,
                "{p:?}"
            );
        }
        // Both sides of the hole are covered.
        assert!(report.front.iter().any(|p| p.x[0] <= 0.3 && p.x[0] > 0.2));
        assert!(report.front.iter().any(|p| p.x[0] >= 0.5 && p.x[0] < 0.6));
    }
}

/// Accepted only on the thin slab `Σᵢ₌₂¹⁰ xᵢ ≤ 0.05` of `[0, 1]¹⁰` (probability ≈ 5e-18 for a
/// uniform point): reachable only if the violation `Σ − 0.05` guides the search.
struct Slab {
    degree: bool,
}

impl MultiObjectiveProblem for Slab {
    fn dimension(&self) -> usize {
        10
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 10], vec![1.0; 10])
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], out: &mut [f64]) -> Result<(), Rejection> {
        let s: f64 = x[1..].iter().sum();
        if s > 0.05 {
            return Err(if self.degree {
                Rejection::with_violation("off the slab", s - 0.05)
            } else {
                Rejection::new("off the slab")
            });
        }
        Zdt::Zdt1.value(x, out);
        Ok(())
    }
}

#[test]
fn constrained_domination_guides_rejected_populations_to_feasibility() {
    // With violation degrees (Deb's rule, case 2) the population walks onto the slab.
    let report = Runner::multi_objective(&Slab { degree: true })
        .max_iterations(150)
        .seed(2)
        .run(Nsga2::new(40))
        .unwrap();
    assert!(report.front.len() > 10, "{}", report.front.len());
    for p in &report.front {
        assert!(p.x[1..].iter().sum::<f64>() <= 0.05);
    }
    // Without them every candidate ties and nothing is accepted: a failed run, typed.
    let err = Runner::multi_objective(&Slab { degree: false })
        .max_iterations(150)
        .seed(2)
        .run(Nsga2::new(40))
        .unwrap_err();
    match err {
        Error::RunFailed {
            algorithm,
            seed,
            iterations,
            evaluations,
            rejections,
            cause,
            ..
        } => {
            assert_eq!((algorithm, seed, iterations), ("NSGA-II", 2, 150));
            assert_eq!((evaluations, rejections), (40 * 151, 40 * 151));
            assert!(
                matches!(*cause, Error::AllRejected { ref last_reason, .. } if last_reason == "off the slab")
            );
        }
        other => panic!("{other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Integer variables, linear and cheap constraints.

/// Integers `(a, b) ∈ [0, 10]²` with `b ≤ a` (linear) and `a ≠ 5` (cheap); `f = (a, 10 − a + b)`.
/// The Pareto front is exactly `{(a, 0) : a ∈ 0..=10, a ≠ 5}`. Every evaluated point is
/// recorded.
struct Discrete {
    seen: Mutex<Vec<Vec<f64>>>,
}

impl MultiObjectiveProblem for Discrete {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 0.0], vec![10.0, 10.0])
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        Some(vec![true, true])
    }
    fn linear_constraints(&self) -> Vec<LinearConstraint> {
        vec![LinearConstraint::less_equal(2, 1, 0)]
    }
    fn cheap_feasible(&self, x: &[f64]) -> bool {
        x[0] != 5.0
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], out: &mut [f64]) -> Result<(), Rejection> {
        self.seen.lock().unwrap().push(x.to_vec());
        out[0] = x[0];
        out[1] = 10.0 - x[0] + x[1];
        Ok(())
    }
}

#[test]
fn integer_variables_and_constraints_give_the_exact_discrete_front() {
    for seed in 0..4 {
        let problem = Discrete {
            seen: Mutex::new(Vec::new()),
        };
        let report = Runner::multi_objective(&problem)
            .max_iterations(60)
            .seed(seed)
            .run(Nsga2::new(24))
            .unwrap();
        let front: Vec<Vec<f64>> = report.front.iter().map(|p| p.x.clone()).collect();
        let expected: Vec<Vec<f64>> = (0..=10)
            .filter(|&a| a != 5)
            .map(|a| vec![a as f64, 0.0])
            .collect();
        assert_eq!(front, expected, "seed {seed}");
        let seen = problem.seen.lock().unwrap();
        assert_eq!(seen.len(), 24 * 61);
        for x in seen.iter() {
            assert!(
                x.iter()
                    .all(|v| *v == v.round() && (0.0..=10.0).contains(v)),
                "{x:?}"
            );
            assert!(x[1] <= x[0] && x[0] != 5.0, "{x:?}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Determinism, observers, budget.

fn same(a: &ParetoReport, b: &ParetoReport) {
    assert_eq!(a.front.len(), b.front.len());
    for (p, q) in a.front.iter().zip(&b.front) {
        let bits = |v: &[f64]| v.iter().map(|t| t.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&p.x), bits(&q.x));
        assert_eq!(bits(&p.objectives), bits(&q.objectives));
    }
    assert_eq!(a.evaluations, b.evaluations);
    assert_eq!(a.rejections, b.rejections);
    assert_eq!(a.history, b.history);
}

#[test]
fn identical_results_with_one_and_two_threads() {
    let zdt = ZdtBenchmark::new(Zdt::Zdt2, 12);
    for seed in [1, 9] {
        let run = |threads: usize| {
            pool(threads).install(|| {
                let z = Runner::multi_objective(&zdt)
                    .max_iterations(60)
                    .seed(seed)
                    .run(Nsga2::new(40).reference_point(vec![1.1, 1.1]))
                    .unwrap();
                let h = Runner::multi_objective(&Holed::new(true))
                    .max_iterations(40)
                    .seed(seed)
                    .run(Nsga2::new(30))
                    .unwrap();
                let discrete = Discrete {
                    seen: Mutex::new(Vec::new()),
                };
                let d = Runner::multi_objective(&discrete)
                    .max_iterations(30)
                    .seed(seed)
                    .run(Nsga2::new(24))
                    .unwrap();
                (z, h, d)
            })
        };
        let (a, b) = (run(1), run(2));
        same(&a.0, &b.0);
        same(&a.1, &b.1);
        same(&a.2, &b.2);
        assert!(a.1.rejections > 0);
    }
    // A different seed gives a different run.
    let run = |seed| {
        Runner::multi_objective(&zdt)
            .max_iterations(20)
            .seed(seed)
            .run(Nsga2::new(40))
            .unwrap()
    };
    let (a, b) = (run(1), run(2));
    assert_ne!(a.front, b.front);
}

#[test]
fn observer_sees_every_generation_and_the_report_matches() {
    let zdt = ZdtBenchmark::new(Zdt::Zdt1, 8);
    let mut records = Vec::new();
    let mut last_front = Vec::new();
    let mut observer = |info: &GenerationInfo<'_>| {
        assert_eq!(info.front_objectives.len(), 2 * info.record.front_size);
        records.push(info.record);
        last_front = info.front_objectives.to_vec();
    };
    let report = Runner::multi_objective(&zdt)
        .max_iterations(30)
        .seed(5)
        .observer(&mut observer)
        .run(Nsga2::new(21).reference_point(vec![2.0, 11.0]))
        .unwrap();
    assert_eq!(records, report.history);
    assert_eq!(records.len(), 31);
    for (g, r) in records.iter().enumerate() {
        assert_eq!(r.generation, g);
        assert_eq!(r.evaluations, 21 * (g + 1));
        assert!(r.front_size >= 1 && r.front_size <= 21);
        assert!(r.hypervolume.unwrap() > 0.0);
    }
    assert_eq!(report.generations, 30);
    assert_eq!(report.evaluations, 21 * 31);
    assert_eq!(report.front.len(), records[30].front_size);
    let flat: Vec<f64> = report
        .front
        .iter()
        .flat_map(|p| p.objectives.clone())
        .collect();
    assert_eq!(flat, last_front);
    assert_eq!(
        records[30].hypervolume.unwrap(),
        hypervolume(&flat, 2, &[2.0, 11.0]).unwrap()
    );
    // The front is sorted by f₁; on a bi-objective front f₂ then decreases.
    for w in report.front.windows(2) {
        assert!(w[0].objectives[0] <= w[1].objectives[0]);
        assert!(w[0].objectives[1] > w[1].objectives[1]);
    }
    // Without a reference point no hypervolume is recorded.
    let r = Runner::multi_objective(&zdt)
        .max_iterations(2)
        .run(Nsga2::new(8))
        .unwrap();
    assert!(r.history.iter().all(|h| h.hypervolume.is_none()));
}

// ---------------------------------------------------------------------------------------------
// Bad input.

struct Custom {
    lower: f64,
    m: usize,
    nan_at: Option<usize>,
    violation: f64,
}

impl MultiObjectiveProblem for Custom {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![self.lower, 0.0], vec![1.0, 1.0])
    }
    fn num_objectives(&self) -> usize {
        self.m
    }
    fn evaluate(&self, x: &[f64], out: &mut [f64]) -> Result<(), Rejection> {
        if x[0] > 0.5 {
            return Err(Rejection::with_violation("right half", self.violation));
        }
        for (k, o) in out.iter_mut().enumerate() {
            *o = x[0] + k as f64 * x[1];
        }
        if let Some(k) = self.nan_at {
            out[k] = f64::NAN;
        }
        Ok(())
    }
}

#[test]
fn runner_budgets_and_the_stall_rule_stop_nsga2() {
    let zdt = ZdtBenchmark::new(Zdt::Zdt1, 8);
    let nsga = || Nsga2::new(20).reference_point(vec![1.1, 1.1]);
    let generations = |n| {
        Runner::multi_objective(&zdt)
            .seed(3)
            .max_iterations(n)
            .run(nsga())
            .unwrap()
    };
    // The long run every stopped one must be a prefix of.
    let long = generations(200);
    assert_eq!(long.stop_reason, StopReason::MaxIterations);
    assert_eq!((long.generations, long.history.len()), (200, 201));

    // Evaluation budget, checked before each generation: 101 candidate evaluations stop the
    // run after ⌈(101 − 20)/20⌉ = 5 generations (120 calls). The observer sees each of them.
    let mut seen = Vec::new();
    let mut observer = |g: &GenerationInfo<'_>| seen.push(g.record);
    let by_evaluations = Runner::multi_objective(&zdt)
        .seed(3)
        .max_evaluations(101)
        .observer(&mut observer)
        .run(nsga())
        .unwrap();
    assert_eq!(by_evaluations.stop_reason, StopReason::MaxEvaluations);
    assert_eq!(by_evaluations.generations, 5);
    assert_eq!(by_evaluations.evaluations, 120);
    assert_eq!(seen, by_evaluations.history);
    assert_eq!(seen, long.history[..6]);
    same(&by_evaluations, &generations(5));
    // With both budgets the first one reached stops the run.
    let both = Runner::multi_objective(&zdt)
        .seed(3)
        .max_iterations(3)
        .max_evaluations(101)
        .run(nsga())
        .unwrap();
    assert_eq!(both.stop_reason, StopReason::MaxIterations);
    same(&both, &generations(3));

    // Stall on the hypervolume: the first generation t ≥ w whose mean relative hypervolume
    // change over the last w generations is ≤ tol, found here in the long run's history.
    let (w, tol) = (5, 1e-3);
    let hv: Vec<f64> = long
        .history
        .iter()
        .map(|h| h.hypervolume.unwrap())
        .collect();
    let mean_change = |t: usize| {
        let sum: f64 = (t - w + 1..=t)
            .map(|i| (hv[i - 1] - hv[i]).abs() / hv[i - 1].abs().max(1.0))
            .sum();
        sum / w as f64
    };
    let expected = (w..=200)
        .find(|&t| mean_change(t) <= tol)
        .expect("the hypervolume stalls within 200 generations");
    println!("stall (w = {w}, tol = {tol}) after generation {expected}");
    assert!(expected > w && expected < 200, "{expected}");
    let stalled = Runner::multi_objective(&zdt)
        .seed(3)
        .max_iterations(200)
        .stall(Stall {
            generations: w,
            tolerance: tol,
        })
        .run(nsga())
        .unwrap();
    assert_eq!(stalled.stop_reason, StopReason::Stalled);
    assert_eq!(stalled.generations, expected);
    assert_eq!(stalled.history, long.history[..=expected]);
    same(&stalled, &generations(expected));

    // Without a reference point there is no hypervolume to watch; without a budget no run.
    match Runner::multi_objective(&zdt)
        .max_iterations(10)
        .stall(Stall::default())
        .run(Nsga2::new(20))
    {
        Err(Error::InvalidParameter { name: "stall", .. }) => {}
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        Runner::multi_objective(&zdt).run(nsga()),
        Err(Error::InvalidBudget { .. })
    ));
}

const GOOD: Custom = Custom {
    lower: 0.0,
    m: 2,
    nan_at: None,
    violation: 1.0,
};

#[test]
fn bad_settings_and_problems_are_typed_errors() {
    let run = |n: Nsga2, p: &Custom| {
        Runner::multi_objective(p)
            .max_iterations(3)
            .run(n)
            .unwrap_err()
    };
    assert!(
        Runner::multi_objective(&GOOD)
            .max_iterations(3)
            .run(Nsga2::new(10))
            .is_ok()
    );
    assert_eq!(
        run(Nsga2::new(3), &GOOD),
        Error::PopulationTooSmall {
            algorithm: "NSGA-II",
            population: 3,
            minimum: 4
        }
    );
    assert!(matches!(
        Runner::multi_objective(&GOOD)
            .max_iterations(0)
            .run(Nsga2::new(10))
            .unwrap_err(),
        Error::InvalidBudget { .. }
    ));
    let bad = |n: Nsga2, name: &str| match run(n, &GOOD) {
        Error::InvalidParameter { name: got, .. } => assert_eq!(got, name),
        other => panic!("{other:?}"),
    };
    bad(
        Nsga2::new(10).crossover_probability(1.5),
        "crossover_probability",
    );
    bad(
        Nsga2::new(10).crossover_probability(f64::NAN),
        "crossover_probability",
    );
    bad(
        Nsga2::new(10).mutation_probability(-0.1),
        "mutation_probability",
    );
    bad(Nsga2::new(10).crossover_eta(-1.0), "crossover_eta");
    bad(Nsga2::new(10).mutation_eta(f64::INFINITY), "mutation_eta");
    bad(Nsga2::new(10).reference_point(vec![1.0]), "reference_point");
    bad(
        Nsga2::new(10).reference_point(vec![1.0, f64::NAN]),
        "reference_point",
    );
    // The problem's description.
    let nan_bound = Custom {
        lower: f64::NAN,
        ..GOOD
    };
    assert!(matches!(
        run(Nsga2::new(10), &nan_bound),
        Error::NonFiniteBound { index: 0, .. }
    ));
    let inverted = Custom { lower: 2.0, ..GOOD };
    assert!(matches!(
        run(Nsga2::new(10), &inverted),
        Error::InvertedBounds { index: 0, .. }
    ));
    let no_objectives = Custom { m: 0, ..GOOD };
    match run(Nsga2::new(10), &no_objectives) {
        Error::InvalidParameter { name, .. } => assert_eq!(name, "num_objectives"),
        other => panic!("{other:?}"),
    }
    // What the objective returns.
    let nan = Custom {
        nan_at: Some(1),
        ..GOOD
    };
    match run(Nsga2::new(10), &nan) {
        Error::NonFiniteFitness { value, point } => {
            assert!(value.is_nan());
            assert_eq!(point.len(), 2);
            assert!(point[0] <= 0.5);
        }
        other => panic!("{other:?}"),
    }
    for violation in [0.0, -1.0, f64::NAN] {
        let p = Custom { violation, ..GOOD };
        match run(Nsga2::new(10), &p) {
            Error::InvalidParameter { name, .. } => assert_eq!(name, "violation"),
            other => panic!("{other:?}"),
        }
    }
    // An empty cheap region is a failed run with its cause.
    struct Empty;
    impl MultiObjectiveProblem for Empty {
        fn dimension(&self) -> usize {
            1
        }
        fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
            (vec![0.0], vec![3.0])
        }
        fn integer_variables(&self) -> Option<Vec<bool>> {
            Some(vec![true])
        }
        fn cheap_feasible(&self, _: &[f64]) -> bool {
            false
        }
        fn describe_cheap_constraints(&self) -> String {
            "nothing".into()
        }
        fn num_objectives(&self) -> usize {
            2
        }
        fn evaluate(&self, _: &[f64], _: &mut [f64]) -> Result<(), Rejection> {
            unreachable!()
        }
    }
    match Runner::multi_objective(&Empty)
        .max_iterations(2)
        .seed(3)
        .run(Nsga2::new(8))
        .unwrap_err()
    {
        Error::RunFailed {
            algorithm,
            seed,
            evaluations,
            cause,
            ..
        } => {
            assert_eq!((algorithm, seed, evaluations), ("NSGA-II", 3, 0));
            assert!(
                matches!(*cause, Error::NoFeasiblePointFound { exhaustive: true, ref cheap_constraint, .. } if cheap_constraint == "nothing")
            );
        }
        other => panic!("{other:?}"),
    }
    // The utilities.
    assert!(non_dominated_fronts(&[1.0, 2.0, 3.0], 2).is_err());
    assert!(non_dominated_fronts(&[1.0], 0).is_err());
    assert!(non_dominated_fronts(&[f64::NAN, 1.0], 2).is_err());
    assert!(constrained_non_dominated_fronts(&[f64::NAN, 1.0], &[1.0], 2).is_ok());
    assert!(constrained_non_dominated_fronts(&[0.0, 1.0], &[-1.0], 2).is_err());
    assert!(constrained_non_dominated_fronts(&[0.0, 1.0], &[0.0, 0.0], 2).is_err());
    assert!(crowding_distance(&[0.0, 1.0], 2, &[1]).is_err());
    assert!(hypervolume(&[0.0, 1.0], 2, &[1.0]).is_err());
    assert!(hypervolume(&[0.0, 1.0], 2, &[1.0, f64::INFINITY]).is_err());
}

#[test]
fn odd_and_minimal_populations_work() {
    let zdt = ZdtBenchmark::new(Zdt::Zdt1, 5);
    for n in [4, 5, 7] {
        let r = Runner::multi_objective(&zdt)
            .max_iterations(10)
            .seed(1)
            .run(Nsga2::new(n))
            .unwrap();
        assert_eq!(r.evaluations, n * 11);
        assert!(!r.front.is_empty() && r.front.len() <= n);
    }
}

// ---------------------------------------------------------------------------------------------
// The Pareto utilities.

#[test]
fn crowding_distance_by_hand() {
    // (0,4), (1,2), (2,1), (4,0): f₁ and f₂ ranges 4; interior (1,2): 2/4 + 3/4, (2,1): 3/4 + 2/4.
    let f = [2.0, 1.0, 0.0, 4.0, 4.0, 0.0, 1.0, 2.0];
    let d = crowding_distance(&f, 2, &[0, 1, 2, 3]).unwrap();
    assert_eq!(d, vec![1.25, f64::INFINITY, f64::INFINITY, 1.25]);
    // One or two members: all infinite.
    assert_eq!(crowding_distance(&f, 2, &[3]).unwrap(), vec![f64::INFINITY]);
    assert_eq!(
        crowding_distance(&f, 2, &[0, 3]).unwrap(),
        vec![f64::INFINITY; 2]
    );
    // A degenerate objective adds nothing.
    let g = [0.0, 5.0, 1.0, 5.0, 3.0, 5.0];
    assert_eq!(
        crowding_distance(&g, 2, &[0, 1, 2]).unwrap(),
        vec![f64::INFINITY, 1.0, f64::INFINITY]
    );
    assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
    assert!(!dominates(&[1.0, 3.0], &[1.0, 3.0]));
    assert!(!dominates(&[0.0, 4.0], &[1.0, 3.0]));
    assert!(!dominates(&[0.0], &[1.0, 3.0]));
}

fn objective_sets() -> impl Strategy<Value = (usize, Vec<f64>, Vec<f64>)> {
    (1usize..=3, 1usize..=40).prop_flat_map(|(m, n)| {
        (
            Just(m),
            // Few distinct values: many ties and duplicates.
            prop::collection::vec((0u8..5).prop_map(f64::from), n * m),
            prop::collection::vec(
                prop_oneof![
                    3 => Just(0.0),
                    1 => Just(0.5),
                    1 => Just(2.0),
                    1 => Just(f64::INFINITY)
                ],
                n,
            ),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Fast non-dominated sort = brute-force peeling, with and without constraint violations.
    #[test]
    fn fast_sort_matches_brute_force((m, f, v) in objective_sets()) {
        let n = v.len();
        let fast = non_dominated_fronts(&f, m).unwrap();
        prop_assert_eq!(&fast, &brute_force_fronts(&f, &vec![0.0; n], m));
        let constrained = constrained_non_dominated_fronts(&f, &v, m).unwrap();
        prop_assert_eq!(&constrained, &brute_force_fronts(&f, &v, m));
        // Every rejected member is behind every accepted one.
        let rank = |i: usize| constrained.iter().position(|fr| fr.contains(&i)).unwrap();
        for i in 0..n {
            for j in 0..n {
                if v[i] == 0.0 && v[j] > 0.0 {
                    prop_assert!(rank(i) < rank(j));
                }
            }
        }
    }

    /// Boundary members of every objective have infinite crowding distance; interior ones
    /// are finite and non-negative.
    #[test]
    fn crowding_boundaries_are_infinite((m, f, _v) in objective_sets()) {
        for front in non_dominated_fronts(&f, m).unwrap() {
            let d = crowding_distance(&f, m, &front).unwrap();
            for k in 0..m {
                let lo = front.iter().map(|&i| f[i * m + k]).fold(f64::INFINITY, f64::min);
                let hi = front.iter().map(|&i| f[i * m + k]).fold(f64::NEG_INFINITY, f64::max);
                // Some member at each extreme value is infinite.
                prop_assert!(front.iter().zip(&d).any(|(&i, &di)| f[i * m + k] == lo && di.is_infinite()));
                prop_assert!(front.iter().zip(&d).any(|(&i, &di)| f[i * m + k] == hi && di.is_infinite()));
            }
            for &di in &d {
                prop_assert!(di >= 0.0);
            }
            if front.len() <= 2 {
                prop_assert!(d.iter().all(|x| x.is_infinite()));
            }
        }
    }

    /// Hypervolume = inclusion–exclusion, for 1–3 objectives.
    #[test]
    fn hypervolume_matches_inclusion_exclusion(
        m in 1usize..=3,
        pts in prop::collection::vec(0.0f64..1.2, 1..=21),
    ) {
        let n = (pts.len() / m).clamp(1, 7);
        let pts = &pts[..(n * m).min(pts.len() / m * m)];
        prop_assume!(!pts.is_empty());
        let r = vec![1.0; m];
        let hv = hypervolume(pts, m, &r).unwrap();
        let ie = inclusion_exclusion(pts, m, &r);
        prop_assert!((hv - ie).abs() < 1e-12, "{} vs {}", hv, ie);
    }
}

#[test]
fn zdt_values_by_hand() {
    let mut out = [0.0; 2];
    // On the Pareto front (x₂ = … = x₃₀ = 0, g = 1) at f₁ = 1/4.
    let mut x = vec![0.0; 30];
    x[0] = 0.25;
    Zdt::Zdt1.value(&x, &mut out);
    assert_eq!(out, [0.25, 0.5]);
    Zdt::Zdt2.value(&x, &mut out);
    assert_eq!(out, [0.25, 0.9375]);
    // ZDT3: 1 − √¼ − ¼ sin(2.5π) = ¼.
    Zdt::Zdt3.value(&x, &mut out);
    assert!((out[1] - 0.25).abs() < 1e-15);
    // Away from the front: all ones gives g = 10.
    let ones = vec![1.0; 30];
    Zdt::Zdt1.value(&ones, &mut out);
    assert!((out[1] - 10.0 * (1.0 - 0.1f64.sqrt())).abs() < 1e-12);
    for which in [Zdt::Zdt1, Zdt::Zdt2] {
        let y: Vec<f64> = (0..30).map(|i| (i as f64 * 0.37).fract()).collect();
        which.value(&y, &mut out);
        let (f1, f2) = zdt_reference(which, &y);
        assert_eq!(out[0], f1);
        assert!((out[1] - f2).abs() < 1e-12);
    }
    let p = ZdtBenchmark::new(Zdt::Zdt2, 30);
    assert_eq!(p.bounds(), (vec![0.0; 30], vec![1.0; 30]));
    assert_eq!((p.dimension(), p.num_objectives()), (30, 2));
}

/// The example of `docs/metaheuristics.md`: `f₁ = ‖x − 1‖²`, `f₂ = ‖x + 1‖²`, whose Pareto set
/// is the segment `x = t·(1, 1, 1)`, `t ∈ [−1, 1]`, and front `(3(t − 1)², 3(t + 1)²)`.
struct Tradeoff;
impl MultiObjectiveProblem for Tradeoff {
    fn dimension(&self) -> usize {
        3
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-3.0; 3], vec![3.0; 3])
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], objectives: &mut [f64]) -> Result<(), Rejection> {
        objectives[0] = x.iter().map(|v| (v - 1.0).powi(2)).sum();
        objectives[1] = x.iter().map(|v| (v + 1.0).powi(2)).sum();
        Ok(())
    }
}

#[test]
fn docs_example_finds_the_pareto_segment() {
    let mut generations = 0;
    let mut observer = |g: &GenerationInfo<'_>| {
        generations = g.record.generation;
    };
    let report = Runner::multi_objective(&Tradeoff)
        .max_iterations(45)
        .seed(1)
        .observer(&mut observer)
        .run(Nsga2::new(100).reference_point(vec![40.0, 40.0]))
        .unwrap();
    assert_eq!(generations, 45);
    assert!(report.front.len() >= 90);
    // Off the segment by z (Σz = 0) both objectives exceed the front by exactly ‖z‖².
    let (mut worst, mut sum): (f64, f64) = (0.0, 0.0);
    for p in &report.front {
        let t = p.x.iter().sum::<f64>() / 3.0;
        let z2: f64 = p.x.iter().map(|v| (v - t).powi(2)).sum();
        assert!((p.objectives[0] - 3.0 * (t - 1.0).powi(2) - z2).abs() < 1e-9);
        assert!((p.objectives[1] - 3.0 * (t + 1.0).powi(2) - z2).abs() < 1e-9);
        assert!((-1.05..=1.05).contains(&t), "{p:?}");
        worst = worst.max(z2);
        sum += z2;
    }
    let mean = sum / report.front.len() as f64;
    println!(
        "docs example: {} front points, objective excess ‖z‖² mean {mean:.2e}, max {worst:.2e}",
        report.front.len()
    );
    // Measured 1.3e-2 / 7.6e-2. Finite-population limit: with 100 points along a front of
    // length ≈ 17 in objective space, a point off the segment by ‖z‖² is only dominated by a
    // population member within ≈ ‖z‖²/12 of it in t. The objectives span [0, 12].
    assert!(mean < 0.03 && worst < 0.2, "{mean} {worst}");
}
