//! Horizon tuning (paper eq. 16–18) and the study pipeline, on a shortened built-in drive so that
//! every test runs in well under a second of simulation.

use mca_cueing::{Channel, Recording};
use mca_cueing::{ChannelDrive, CueingConfig, ValidatedConfig, simulate};
use mca_metaheuristics::{Boa, Error, EvalCache, Evaluation, Ga, GaOperators, Problem, Runner};
use mca_tuning::study::{Algo, StudySettings, best_run, run_algorithm};
use mca_tuning::tuning::{
    Assessment, HorizonProblem, Rejection, ThresholdRule, TuningError, TuningSettings, j_com_paper,
    workspace_violation,
};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

const SAMPLES: usize = 400;

fn cfg() -> ValidatedConfig {
    CueingConfig::paper().validate().unwrap()
}

fn scenario() -> ChannelDrive {
    Recording::builtin(0.01)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(SAMPLES)
        .unwrap()
}

fn small_settings() -> TuningSettings {
    TuningSettings {
        np_range: (5, 120),
        nc_range: (2, 8),
        ..TuningSettings::default()
    }
}

fn problem(settings: TuningSettings) -> HorizonProblem {
    HorizonProblem::new(&cfg(), scenario(), settings).unwrap()
}

#[test]
fn fitness_agrees_with_an_independent_closed_loop_run() {
    let p = problem(small_settings());
    let (np, nc) = (60, 4);
    let b = match p.assess(np, nc).unwrap() {
        Assessment::Accepted(b) => b,
        other => panic!("expected acceptance, got {other:?}"),
    };
    // Second computation: the crate's own closed-loop runner and its trajectory.
    let sim = simulate(&cfg().with_horizons(np, nc).unwrap(), &scenario()).unwrap();
    let tr = &sim.trajectory;
    let dt = tr.dt;
    let sq = |v: &mut dyn Iterator<Item = f64>| v.map(|e| e * e).sum::<f64>() * dt;
    let f = sq(&mut tr.f_hat.iter().zip(&tr.f_hat_ref).map(|(a, r)| a - r));
    let w = sq(&mut tr.w_hat.iter().zip(&tr.w_hat_ref).map(|(a, r)| a - r));
    let x = sq(&mut tr.x.iter().copied());
    let th = sq(&mut tr.theta.iter().copied());
    let mut prev = 0.0;
    let alpha = sq(&mut tr.w_pitch_cmd.iter().map(|&u| {
        let a = (u - prev) / dt;
        prev = u;
        a
    }));
    let rel = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
    assert!(rel(b.terms.f_hat, f), "{} vs {f}", b.terms.f_hat);
    assert!(rel(b.terms.w_hat, w));
    assert!(rel(b.terms.x, x));
    assert!(rel(b.terms.theta, th));
    assert!(rel(b.terms.alpha, alpha));
    assert!(rel(b.rms_w_error, sim.metrics.rmse_w_hat));
    assert_eq!(sim.metrics.workspace_violations, 0);
    // eq. 16 with eq. 18.
    assert!(rel(b.j_com, j_com_paper(np, nc)));
    let w_com = p.settings().w_com;
    assert!(rel(b.fitness, b.j_mca + w_com * b.j_com));
    assert!(rel(b.j_mca, b.terms.weighted(&p.settings().weights)));
    // The Problem view gives the same number, and is deterministic.
    assert_eq!(
        p.evaluate(&[np as f64, nc as f64]),
        Evaluation::Fitness(b.fitness)
    );
    assert_eq!(
        p.evaluate(&[np as f64, nc as f64]),
        Evaluation::Fitness(b.fitness)
    );
}

#[test]
fn rejections_carry_reasons_and_abort_early() {
    // The optional J_com ≤ Max bound: decided before simulating.
    let p = problem(TuningSettings {
        j_com_max: Some(j_com_paper(100, 5) - 1e-9),
        ..small_settings()
    });
    match p.assess(100, 5).unwrap() {
        Assessment::Rejected {
            rejection: Rejection::ComputationalBound { .. },
            steps_simulated: 0,
        } => {}
        other => panic!("{other:?}"),
    }
    assert!(matches!(p.assess(99, 5).unwrap(), Assessment::Accepted(_)));

    // The paper's literal peak rule: rejection at the first sample whose error exceeds the
    // threshold, which the full run confirms.
    let peak = match HorizonProblem::new(
        &cfg(),
        Recording::builtin(0.01)
            .unwrap()
            .channel(Channel::Longitudinal)
            .unwrap(),
        TuningSettings {
            threshold_rule: ThresholdRule::Peak,
            ..small_settings()
        },
    ) {
        Ok(p) => p,
        // The neutral platform already fails the peak rule on this drive: also a valid outcome
        // of the check, reported as unusable.
        Err(TuningError::UnusableScenario { reason, .. }) => {
            assert!(reason.contains("neutral"), "{reason}");
            return;
        }
        Err(e) => panic!("{e}"),
    };
    let (np, nc) = (60, 4);
    let sim = simulate(&cfg().with_horizons(np, nc).unwrap(), peak.scenario()).unwrap();
    let tr = &sim.trajectory;
    let thr = peak.settings().w_threshold;
    let first = (0..tr.len()).find(|&k| (tr.w_hat[k] - tr.w_hat_ref[k]).abs() > thr);
    match (peak.assess(np, nc).unwrap(), first) {
        (
            Assessment::Rejected {
                rejection: Rejection::Threshold { step, value, .. },
                steps_simulated,
            },
            Some(k),
        ) => {
            assert_eq!(step, k);
            assert_eq!(steps_simulated, k + 1);
            assert!(value > thr);
            assert!(steps_simulated < tr.len(), "early abort");
        }
        (Assessment::Accepted(_), None) => {}
        (a, f) => panic!("inconsistent: {a:?} vs first exceedance {f:?}"),
    }
}

#[test]
fn workspace_rejection_agrees_with_the_full_run_metrics() {
    // The hard-constrained MPC keeps the platform inside the box (the unit test of the check
    // itself is in `tuning.rs`); a candidate is rejected for the workspace exactly when the
    // full closed-loop run counts a violation.
    // The same with a jerk limit, which both count (`Metrics::compute`, `workspace_violation`).
    let jerky = {
        let mut c = CueingConfig::paper();
        c.limits.jerk_max = Some(1.0);
        c.validate().unwrap()
    };
    for c in [cfg(), jerky] {
        let p = HorizonProblem::new(&c, scenario(), small_settings()).unwrap();
        for (np, nc) in [(5, 2), (20, 3), (120, 8)] {
            let sim = simulate(&c.with_horizons(np, nc).unwrap(), p.scenario()).unwrap();
            let tr = &sim.trajectory;
            let first = (0..tr.len()).find(|&k| workspace_violation(tr, k, c.limits()).is_some());
            match (p.assess(np, nc).unwrap(), first) {
                (
                    Assessment::Rejected {
                        rejection: Rejection::Workspace { step, .. },
                        steps_simulated,
                    },
                    Some(k),
                ) => assert_eq!((step, steps_simulated), (k, k + 1), "({np}, {nc})"),
                (Assessment::Rejected { rejection, .. }, None) => {
                    assert!(
                        !matches!(rejection, Rejection::Workspace { .. }),
                        "({np}, {nc})"
                    );
                    assert_eq!(sim.metrics.workspace_violations, 0);
                }
                (Assessment::Accepted(_), None) => assert_eq!(sim.metrics.workspace_violations, 0),
                (a, f) => panic!("({np}, {nc}): {a:?} vs first violation {f:?}"),
            }
            assert_eq!(
                first.is_some(),
                sim.metrics.workspace_violations > 0,
                "({np}, {nc})"
            );
        }
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let c = cfg();
    for (np_range, nc_range) in [
        ((3, 100), (2, 8)),
        ((5, 2500), (2, 8)),
        ((5, 100), (2, 300)),
        ((5, 10), (20, 30)),
    ] {
        let s = TuningSettings {
            np_range,
            nc_range,
            ..TuningSettings::default()
        };
        assert!(
            matches!(
                HorizonProblem::new(&c, scenario(), s),
                Err(TuningError::InvalidSetting { .. })
            ),
            "{np_range:?} {nc_range:?}"
        );
    }
    let s = TuningSettings {
        w_com: f64::NAN,
        ..TuningSettings::default()
    };
    assert!(HorizonProblem::new(&c, scenario(), s).is_err());
    // A pair outside the space or with Nc > Np.
    let p = problem(small_settings());
    assert!(p.assess(121, 3).is_err());
    assert!(p.assess(6, 7).is_err());
    // A scenario on which even the neutral platform fails the threshold rule: a violent pitch
    // oscillation of 2 rad/s.
    let mut csv = String::from("t,a_x,w_pitch\n");
    for k in 0..300 {
        let t = k as f64 * 0.01;
        csv.push_str(&format!("{t},0,{}\n", 2.0 * (10.0 * t).sin()));
    }
    let violent = Recording::from_csv_str(&csv, 0.01, "violent")
        .and_then(|r| r.channel(Channel::Longitudinal))
        .unwrap();
    match HorizonProblem::new(&c, violent, TuningSettings::default()) {
        Err(TuningError::UnusableScenario { scenario, reason }) => {
            assert_eq!(scenario, "violent");
            assert!(reason.contains("neutral platform"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // Zero runs.
    let s = StudySettings {
        runs: 0,
        ..StudySettings::paper()
    };
    let cache = Arc::new(EvalCache::new());
    assert!(matches!(
        run_algorithm(&p, Algo::Ga, 0, &s, &cache, None, None),
        Err(TuningError::InvalidSetting { field: "runs", .. })
    ));
}

fn tiny() -> StudySettings {
    StudySettings {
        runs: 2,
        population: 8,
        iterations: 4,
        base_seed: 7,
    }
}

#[test]
fn tiny_study_best_is_the_best_evaluated_and_never_rejected() {
    // A threshold just above the neutral platform's peak error (0.0112 rad/s on this drive)
    // rejects the longer horizons (peak 0.0125 at (100, 8)), so rejected points occur; the
    // J_com ≤ Max bound cuts the space further but, as a cheap constraint, is never evaluated.
    let max = j_com_paper(115, 5);
    let p = problem(TuningSettings {
        j_com_max: Some(max),
        w_threshold: 0.012,
        ..small_settings()
    });
    let s = tiny();
    let cache = Arc::new(EvalCache::new());
    let mut runs = Vec::new();
    for r in 0..s.runs {
        for algo in [Algo::Ga, Algo::Boa] {
            runs.push(run_algorithm(&p, algo, r, &s, &cache, None, None).unwrap());
        }
    }
    let (mut accepted, mut rejected) = (0, 0);
    let overall = runs.iter().map(|r| r.fitness).fold(f64::INFINITY, f64::min);
    for np in 5..=120usize {
        for nc in 2..=8usize.min(np) {
            let key = [np as i64, nc as i64];
            if j_com_paper(np, nc) > max {
                assert_eq!(cache.fitness(&key), None, "({np}, {nc}) is above the bound");
                continue;
            }
            match cache.fitness(&key) {
                Some(Some(f)) => {
                    accepted += 1;
                    assert!(
                        f >= overall,
                        "({np}, {nc}) = {f} beats the reported best {overall}"
                    );
                }
                Some(None) => {
                    rejected += 1;
                    assert!(
                        runs.iter().all(|r| (r.np, r.nc) != (np, nc)),
                        "a rejected point was reported as best"
                    );
                }
                None => {}
            }
        }
    }
    assert!(
        accepted > 0 && rejected > 0,
        "{accepted} accepted, {rejected} rejected"
    );
    assert_eq!(accepted + rejected, cache.len());
    for r in &runs {
        // The reported best is accepted with exactly that fitness, split consistently.
        assert_eq!(
            cache.fitness(&[r.np as i64, r.nc as i64]),
            Some(Some(r.fitness))
        );
        assert!((r.fitness - (r.j_mca + p.settings().w_com * r.j_com)).abs() < 1e-9);
        assert!(r.nc <= r.np);
        // Convergence history ends at the reported best and never increases.
        let last = r.convergence.last().unwrap();
        assert_eq!(last.best, r.fitness);
        assert!(r.convergence.windows(2).all(|w| w[1].best <= w[0].best));
        assert!(r.rejections <= r.evaluations);
    }
    // GA candidate count: pop + iters·(pop − elites); BOA: whole iterations ≥ the same budget.
    for r in &runs {
        let seen = r.evaluations + r.cache_hits;
        match r.algo {
            Algo::Ga => assert_eq!(seen, s.candidate_budget()),
            _ => {
                assert!(seen >= s.candidate_budget() && seen < s.candidate_budget() + s.population)
            }
        }
    }
    let best = best_run(&runs, Algo::Ga).unwrap();
    assert!(
        runs.iter()
            .filter(|r| r.algo == Algo::Ga)
            .all(|r| r.fitness >= best.fitness)
    );
}

#[test]
fn shared_cache_counts_hits_and_seeds_are_deterministic() {
    let p = problem(small_settings());
    let s = tiny();
    let cache = Arc::new(EvalCache::new());
    let first = run_algorithm(&p, Algo::Boa, 0, &s, &cache, None, None).unwrap();
    let distinct = cache.len();
    assert_eq!(
        first.evaluations, distinct,
        "each distinct point simulated once"
    );
    // The same run again on the shared cache: no simulation at all, every candidate a hit.
    let again = run_algorithm(&p, Algo::Boa, 0, &s, &cache, None, None).unwrap();
    assert_eq!(again.evaluations, 0);
    assert_eq!(again.cache_hits, first.evaluations + first.cache_hits);
    assert_eq!(cache.len(), distinct);
    // Same seed, fresh cache: the identical run.
    let fresh = run_algorithm(
        &p,
        Algo::Boa,
        0,
        &s,
        &Arc::new(EvalCache::new()),
        None,
        None,
    )
    .unwrap();
    for r in [&again, &fresh] {
        assert_eq!((r.np, r.nc, r.fitness), (first.np, first.nc, first.fitness));
        assert_eq!(r.convergence, first.convergence);
    }
    assert_eq!(fresh.evaluations, first.evaluations);
    // Another seed is another run (its seed differs; its path almost surely too).
    let other = run_algorithm(&p, Algo::Boa, 1, &s, &cache, None, None).unwrap();
    assert_ne!(other.seed, first.seed);
}

#[test]
fn an_interrupt_discards_the_run() {
    let flag = Arc::new(AtomicBool::new(true));
    let p = problem(small_settings()).with_interrupt(flag.clone());
    assert!(matches!(
        p.assess(50, 3).unwrap(),
        Assessment::Rejected {
            rejection: Rejection::Interrupted,
            ..
        }
    ));
    let cache = Arc::new(EvalCache::new());
    assert!(matches!(
        run_algorithm(&p, Algo::Ga, 0, &tiny(), &cache, None, Some(&flag)),
        Err(TuningError::Interrupted)
    ));
}

/// `HorizonProblem` without its cheap constraint: the `J_com` bound only rejects in `evaluate`
/// (the optimisers then draw and move candidates in the whole box).
struct Undeclared<'a>(&'a HorizonProblem);
impl Problem for Undeclared<'_> {
    fn dimension(&self) -> usize {
        self.0.dimension()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.0.bounds()
    }
    fn integer_variables(&self) -> Option<Vec<bool>> {
        self.0.integer_variables()
    }
    fn linear_constraints(&self) -> Vec<mca_metaheuristics::LinearConstraint> {
        self.0.linear_constraints()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        self.0.evaluate(x)
    }
}

#[test]
fn tiny_populations_on_the_paper_space_with_the_j_com_bound_find_a_feasible_best() {
    // Issue 11: `mca study --runs 2 --pop 8 --iters 4` with J_com ≤ 1000 on the paper's space
    // [5, 2000] × [2, 200]. The initial populations and every later candidate are drawn inside
    // the bound, so no candidate is spent on it and each run ends with an accepted best.
    let max = 1000.0;
    let p = problem(TuningSettings {
        j_com_max: Some(max),
        ..TuningSettings::default()
    });
    assert!(p.cheap_feasible(&[1000.0, 73.0]) && !p.cheap_feasible(&[1500.0, 10.0]));
    assert!(p.describe_cheap_constraints().contains("1000"));
    let s = StudySettings {
        runs: 2,
        population: 8,
        iterations: 4,
        base_seed: 1,
    };
    let cache = Arc::new(EvalCache::new());
    for run in 0..s.runs {
        for algo in [Algo::Ga, Algo::Boa] {
            let r = run_algorithm(&p, algo, run, &s, &cache, None, None).unwrap();
            assert!(r.fitness.is_finite() && r.j_com <= max && r.nc <= r.np);
            assert_eq!(
                cache.fitness(&[r.np as i64, r.nc as i64]),
                Some(Some(r.fitness))
            );
        }
    }
    // Nothing above the bound was ever evaluated (the cache holds every evaluated pair).
    let mut inside = 0;
    for np in 5..=2000usize {
        for nc in 2..=200usize.min(np) {
            if cache.fitness(&[np as i64, nc as i64]).is_some() {
                assert!(j_com_paper(np, nc) <= max, "({np}, {nc}) evaluated");
                inside += 1;
            }
        }
    }
    assert_eq!(inside, cache.len());

    // The same GA and BOA runs on the problem without the cheap constraint (the old
    // behaviour) spend candidates on pairs above the bound.
    let old = Undeclared(&p);
    let mut wasted = 0;
    for run in 0..s.runs as u64 {
        for r in [
            Runner::new(&old)
                .seed(1 + run)
                .max_iterations(4)
                .run(Ga::new(8).operators(GaOperators::Continuous)),
            Runner::new(&old)
                .seed(1001 + run)
                .max_evaluations(s.candidate_budget())
                .run(Boa::paper(8)),
        ] {
            match r {
                Ok(r) => wasted += r.rejections,
                Err(Error::RunFailed { rejections, .. }) => wasted += rejections,
                Err(e) => panic!("{e}"),
            }
        }
    }
    assert!(wasted > 0, "the old runs never met the bound");
}

#[test]
fn an_empty_j_com_region_is_refused_up_front() {
    let s = TuningSettings {
        j_com_max: Some(j_com_paper(5, 2) / 2.0),
        ..TuningSettings::default()
    };
    assert!(matches!(
        HorizonProblem::new(&cfg(), scenario(), s),
        Err(TuningError::InvalidSetting {
            field: "j_com_max",
            ..
        })
    ));
}
