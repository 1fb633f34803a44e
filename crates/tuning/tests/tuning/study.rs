//! The study's set-up: its budgets, and the controllers of Table IV run on the study's drive
//! (trial and error, the best of each algorithm, the washout).

use mca_cueing::{Channel, Recording};
use mca_cueing::{CueingConfig, WashoutConfig, simulate, simulate_washout};
use mca_tuning::study::{Algo, FINAL_FILES, RunRecord, StudySettings, TunedRun, tuned_controllers};
use mca_tuning::tuning::{HorizonProblem, TRIAL_AND_ERROR, TuningSettings};

#[test]
fn budgets_are_named_by_what_they_are() {
    let q = StudySettings::quick(9);
    assert_eq!(
        (q.runs, q.population, q.iterations, q.base_seed),
        (10, 20, 10, 9)
    );
    assert_eq!(
        q.candidate_budget(),
        210,
        "the --quick help's 210 candidates per run"
    );
    assert_eq!(q.budget_note(true), "REDUCED budget (--quick)");
    assert_eq!(q.budget_note(false), "a custom budget");
    assert_eq!(
        StudySettings::paper().budget_note(false),
        "the paper's budget"
    );
    assert!(FINAL_FILES.contains(&"study.md") && !FINAL_FILES.contains(&"study.json"));
}

fn record(algo: Algo, run: usize, (np, nc): (usize, usize), fitness: f64) -> RunRecord {
    RunRecord {
        algo,
        run,
        seed: run as u64,
        np,
        nc,
        fitness,
        j_mca: fitness,
        j_com: 0.0,
        evaluations: 1,
        cache_hits: 0,
        rejections: 0,
        iterations: 1,
        seconds: 0.0,
        convergence: Vec::new(),
    }
}

#[test]
fn table4_runs_trial_and_error_each_algorithms_best_and_the_washout() {
    let cfg = CueingConfig::paper().validate().unwrap();
    let drive = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(200)
        .unwrap();
    let settings = TuningSettings {
        np_range: (5, 60),
        nc_range: (2, 6),
        ..TuningSettings::default()
    };
    let problem = HorizonProblem::new(&cfg, drive.clone(), settings).unwrap();
    let runs = [
        record(Algo::Ga, 0, (20, 3), 2.0),
        record(Algo::Ga, 1, (30, 4), 1.0),
        record(Algo::Boa, 0, (25, 2), 1.5),
    ];
    let (sims, note) = tuned_controllers(&problem, &runs).unwrap();
    let (tae_np, tae_nc) = TRIAL_AND_ERROR;
    let labels: Vec<(&str, Option<(usize, usize)>)> =
        sims.iter().map(|(l, h, _)| (l.as_str(), *h)).collect();
    assert_eq!(
        labels,
        [
            (
                format!("TAE ({tae_np}, {tae_nc})").as_str(),
                Some(TRIAL_AND_ERROR)
            ),
            ("GA (30, 4)", Some((30, 4))),
            ("BOA (25, 2)", Some((25, 2))),
            ("washout", None),
        ]
    );
    assert!(note.is_empty(), "the washout ran");
    let ga: &TunedRun = &sims[1];
    let direct = simulate(&cfg.with_horizons(30, 4).unwrap(), &drive).unwrap();
    assert_eq!(
        ga.2.metrics.rmse_f_hat.to_bits(),
        direct.metrics.rmse_f_hat.to_bits()
    );
    let w = WashoutConfig::default().validate().unwrap();
    let washout = simulate_washout(&cfg, &w, &drive).unwrap();
    assert_eq!(
        sims[3].2.metrics.rmse_w_hat.to_bits(),
        washout.metrics.rmse_w_hat.to_bits()
    );
    let (only_tae, _) = tuned_controllers(&problem, &[]).unwrap();
    assert_eq!(
        only_tae.len(),
        2,
        "no runs: trial and error and the washout"
    );
}
