//! The cost estimate of a fidelity tuning's runs still to do (`mca_tuning::cost::fidelity_runs`).

use mca_cueing::{Channel, CueingConfig};
use mca_tuning::cost::{self, fidelity_candidate, fidelity_run_evaluations};
use mca_tuning::fidelity::space::target_params_on;
use mca_tuning::fidelity::{Candidate, Target};
use mca_tuning::study::{Method, StudySettings};

#[test]
fn the_estimate_grows_by_one_run_per_run_to_do_and_names_them() {
    let base = Candidate::Mpc(CueingConfig::default());
    let targets = [Target::Weights, Target::Predictor];
    let params = target_params_on(&targets, &base, Channel::Longitudinal)
        .unwrap()
        .params;
    let settings = StudySettings {
        runs: 3,
        population: 6,
        iterations: 4,
        base_seed: 1,
    };
    let samples = [1000, 3000];
    let at = |todo| {
        cost::fidelity_runs(
            (&targets, Method::Ga),
            &settings,
            &base,
            &params,
            &samples,
            todo,
        )
        .unwrap()
    };
    let (none, one, two) = (at(0), at(1), at(2));
    assert_eq!(
        none.detail.split(':').next().unwrap(),
        "no run left to do (every run is recorded)"
    );
    assert!(
        one.detail
            .starts_with("1 GA run(s) of --tune weights,predictor: "),
        "{}",
        one.detail
    );
    assert!(
        two.detail
            .starts_with("2 GA run(s) of --tune weights,predictor: "),
        "{}",
        two.detail
    );
    // Each run adds its planned candidates (and one re-scoring) at the candidate's cost.
    let (per_candidate, _) = fidelity_candidate(&base, &params, &samples).unwrap();
    let per_run = fidelity_run_evaluations(Method::Ga, &settings, &params);
    let total: f64 = samples.iter().sum::<usize>() as f64;
    let step = |a: &cost::Estimate, b: &cost::Estimate| b.steps - a.steps;
    assert!((step(&none, &one) - (per_run + 1.0) * total).abs() < 1e-6 * total);
    assert!((step(&one, &two) - (per_run + 1.0) * total).abs() < 1e-6 * total);
    assert!(one.seconds > none.seconds && two.seconds > one.seconds);
    // Without a run to do, the re-scoring alone: three candidates run alone.
    assert!((none.seconds - 3.0 * per_candidate).abs() < 1e-9 * none.seconds.max(1.0));
    assert_eq!(none.samples, 4000);
}

#[test]
fn an_estimate_above_the_limits_is_refused_unless_allowed() {
    use mca_tuning::TuningError;
    use mca_tuning::cost::{Admitted, Estimate};
    let estimate = |bytes, seconds| Estimate {
        bytes,
        seconds,
        steps: 1e6,
        samples: 1000,
        detail: "a test".into(),
    };
    let e = estimate(1.004e9, 30.0).admit(false).unwrap_err();
    assert!(
        matches!(&e, TuningError::TooExpensive { bytes, detail, .. } if *bytes == 1.004e9 && detail == "a test"),
        "{e:?}"
    );
    // The exceeded quantity reads above its limit (`1.004 GB`, not `1.0 GB`).
    assert_eq!(
        e.to_string(),
        "refusing to start: the estimated cost (1.004 GB memory, 30.0 s) exceeds the limits of \
         1 GB and 60 s (a test); pass --allow-expensive to run it anyway"
    );
    assert!(estimate(1e8, 60.5).admit(false).is_err());
    // Allowed above the limits: admitted, and it says so; at the limits: not over.
    let Admitted { line, over } = estimate(1.004e9, 61.0).admit(true).unwrap();
    assert!(over);
    assert_eq!(line, estimate(1.004e9, 61.0).line());
    assert!(
        line.starts_with("cost estimate: ") && line.ends_with(" (a test)"),
        "{line}"
    );
    let at = estimate(cost::MAX_BYTES, cost::MAX_SECONDS)
        .admit(false)
        .unwrap();
    assert!(!at.over);
}
