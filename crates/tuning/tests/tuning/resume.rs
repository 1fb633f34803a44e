//! Resumable experiments: an experiment interrupted after some runs and resumed from its
//! written report (the state file `mca tune` and `mca study` write after every run) ends with
//! the runs of the same experiment run uninterrupted — for the generic ledger loop, the
//! horizon tuning and the fidelity tuning.

use mca_cueing::CueingConfig;
use mca_cueing::{Channel, Recording};
use mca_metaheuristics::EvalCache;
use mca_tuning::TuningError;
use mca_tuning::error::ResumeProblem;
use mca_tuning::fidelity::{Candidate, FidelityProblem, FidelitySettings, Param, Target};
use mca_tuning::fidelity_runs::{
    self, Baselines, Experiment, FailedFidelityRun, FidelityLedger, FidelityRun,
};
use mca_tuning::horizon_runs::{self, Study, TuneReport};
use mca_tuning::ledger::{Entry, HorizonLedger, Ledger, Outcome, RunEvent, RunObserver};
use mca_tuning::resume;
use mca_tuning::study::{Algo, Method, RunRecord, StudySettings};
use mca_tuning::tuning::{HorizonProblem, TuningSettings};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Run {
    run: usize,
    value: u64,
}

impl Entry for Run {
    type Key = usize;
    type Order = usize;
    fn key(&self) -> usize {
        self.run
    }
    fn order(k: usize) -> usize {
        k
    }
}

/// A run that depends only on its number; run 3 fails on its own.
fn outcome(run: usize) -> Outcome<Run, Run> {
    let r = Run {
        run,
        value: (run as u64 + 7).pow(3) % 11,
    };
    if run == 3 {
        Outcome::Failed(r)
    } else {
        Outcome::Done(r)
    }
}

#[derive(Default)]
struct Count {
    started: Vec<usize>,
    ended: Vec<usize>,
}

impl RunObserver<Run, Run> for Count {
    fn event(&mut self, run: usize, e: RunEvent<'_>) {
        if matches!(e, RunEvent::Started) {
            self.started.push(run);
        }
    }
    fn outcome(&mut self, o: &Outcome<Run, Run>) {
        self.ended.push(o.key());
    }
}

#[test]
fn the_ledger_loop_resumed_ends_as_the_uninterrupted_one() {
    let keys: Vec<usize> = (0..6).collect();
    let run = |k: usize, obs: &mut dyn RunObserver<Run, Run>| {
        obs.event(k, RunEvent::Started);
        Ok::<_, TuningError>(Some(outcome(k)))
    };
    let mut whole = Ledger::<Run, Run>::default();
    let mut writes = 0;
    let done = whole
        .run_missing(&keys, run, &mut (), &mut |_| {
            writes += 1;
            Ok::<(), TuningError>(())
        })
        .unwrap();
    assert!(done && writes == 6);
    assert_eq!(whole.failed().map(|r| r.run).collect::<Vec<_>>(), [3]);

    // Interrupted during run 4: runs 0–3 recorded, run 4 discarded, run 5 never started.
    let mut part = Ledger::<Run, Run>::default();
    let mut count = Count::default();
    let done = part
        .run_missing(
            &keys,
            |k, obs| {
                obs.event(k, RunEvent::Started);
                Ok::<_, TuningError>((k != 4).then(|| outcome(k)))
            },
            &mut count,
            &mut |_| Ok::<(), TuningError>(()),
        )
        .unwrap();
    assert!(!done);
    assert_eq!(count.started, [0, 1, 2, 3, 4]);
    assert_eq!(count.ended, [0, 1, 2, 3]);
    // Written as a state file, read back, resumed: only runs 4 and 5 run.
    let state = serde_json::json!({
        "runs": part.done().collect::<Vec<_>>(),
        "failed": part.failed().collect::<Vec<_>>(),
    });
    let mut resumed = Ledger::<Run, Run>::from_parts(
        resume::records("best.json", &state, "runs").unwrap(),
        resume::records("best.json", &state, "failed").unwrap(),
    );
    let mut count = Count::default();
    assert!(
        resumed
            .run_missing(&keys, run, &mut count, &mut |_| Ok::<(), TuningError>(()))
            .unwrap()
    );
    assert_eq!(count.started, [4, 5]);
    assert_eq!(resumed.outcomes(), whole.outcomes());

    // A set-up error stops the loop and is returned.
    let mut l = Ledger::<Run, Run>::default();
    let r = l.run_missing(
        &keys,
        |k, _| {
            if k == 2 {
                Err(TuningError::Interrupted)
            } else {
                Ok(Some(outcome(k)))
            }
        },
        &mut (),
        &mut |_| Ok::<(), TuningError>(()),
    );
    assert!(matches!(r, Err(TuningError::Interrupted)));
    assert_eq!(l.outcomes().len(), 2);
}

/// What must be equal in a run done again: everything but the wall time and, with a cache
/// shared by the runs, the split of the candidates into evaluations and cache hits.
fn same_horizon_run(a: &RunRecord, b: &RunRecord) {
    assert_eq!((a.algo, a.run, a.seed), (b.algo, b.run, b.seed));
    assert_eq!((a.np, a.nc), (b.np, b.nc));
    assert_eq!(a.fitness, b.fitness);
    assert_eq!((a.j_mca, a.j_com), (b.j_mca, b.j_com));
    assert_eq!(a.evaluations + a.cache_hits, b.evaluations + b.cache_hits);
    assert_eq!(a.iterations, b.iterations);
    assert_eq!(a.convergence, b.convergence);
}

#[test]
fn a_resumed_horizon_tuning_finds_what_the_uninterrupted_one_finds() {
    let cfg = CueingConfig::paper().validate().unwrap();
    let drive = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(300)
        .unwrap();
    let settings = TuningSettings {
        np_range: (5, 60),
        nc_range: (2, 6),
        ..TuningSettings::default()
    };
    let problem = HorizonProblem::new(&cfg, drive, settings).unwrap();
    let budget = StudySettings {
        runs: 2,
        population: 4,
        iterations: 2,
        base_seed: 5,
    };
    let jobs = [(Algo::Ga, 0), (Algo::Ga, 1)];
    let never = AtomicBool::new(false);
    let key = resume::horizon_key("tune", Some(Algo::Ga), &budget, &problem).unwrap();
    let run = |ledger: &mut HorizonLedger, jobs: &[(Algo, usize)], cache: &Arc<EvalCache>| {
        horizon_runs::run_missing(
            &problem,
            jobs,
            &budget,
            cache,
            &never,
            ledger,
            &mut (),
            &mut |_| Ok::<(), TuningError>(()),
        )
        .unwrap()
    };
    let mut whole = HorizonLedger::default();
    assert!(run(&mut whole, &jobs, &Arc::new(EvalCache::new())));

    // The first run only (as if interrupted during the second), its best.json written.
    let cache = Arc::new(EvalCache::new());
    let mut first = HorizonLedger::default();
    assert!(run(&mut first, &jobs[..1], &cache));
    let study = Study {
        settings: &budget,
        problem: &problem,
        cache: &cache,
        key: &key,
    };
    let runs = first.runs(true);
    let report = TuneReport::new(&study, Algo::Ga, 2, &first, &runs, false, None, 1.0);
    let text =
        serde_json::to_string_pretty(&mca_tuning::report_json("best.json", &report).unwrap())
            .unwrap();
    let state: serde_json::Value = serde_json::from_str(&text).unwrap();
    // Its record is today's; another seed's is not, and says so.
    resume::check_record("best.json", &state, &key).unwrap();
    let other = StudySettings {
        base_seed: 6,
        ..budget.clone()
    };
    let other_key = resume::horizon_key("tune", Some(Algo::Ga), &other, &problem).unwrap();
    assert_eq!(
        resume::check_record("best.json", &state, &other_key),
        Err(ResumeProblem::OtherSettings(vec![
            "seed: recorded 5, now 6".into()
        ]))
    );
    let mut resumed = resume::horizon_ledger("best.json", &state).unwrap();
    assert_eq!(resumed.outcomes(), first.outcomes());
    assert!(run(&mut resumed, &jobs, &Arc::new(EvalCache::new())));
    let (a, b) = (whole.runs(true), resumed.runs(true));
    assert_eq!(a.len(), 2);
    assert_eq!(b.len(), 2);
    for (x, y) in a.iter().zip(&b) {
        same_horizon_run(x, y);
    }
}

/// The MPC tuned by [`fidelity_problem`].
fn fidelity_base() -> Candidate {
    Candidate::Mpc(CueingConfig {
        np: 60,
        nc: 3,
        ..CueingConfig::paper()
    })
}

fn fidelity_problem() -> FidelityProblem {
    let drive = Recording::builtin(0.01)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(400)
        .unwrap();
    FidelityProblem::new(
        fidelity_base(),
        vec![Param::log("weights.rotation_rate", 1e-1, 1e4)],
        vec![drive],
        FidelitySettings::default(),
    )
    .unwrap()
}

fn same_fidelity_run(a: &FidelityRun, b: &FidelityRun) {
    let strip = |r: &FidelityRun| FidelityRun {
        seconds: 0.0,
        ..r.clone()
    };
    assert_eq!(strip(a), strip(b));
}

#[test]
fn a_resumed_fidelity_tuning_finds_what_the_uninterrupted_one_finds() {
    let problem = fidelity_problem();
    let budget = StudySettings {
        runs: 2,
        population: 4,
        iterations: 2,
        base_seed: 3,
    };
    let never = AtomicBool::new(false);
    let fs = FidelitySettings::default();
    let baselines = Baselines::score(&fidelity_base(), None, problem.drives(), fs).unwrap();
    let reference = baselines.reference();
    let run = |ledger: &mut FidelityLedger, method: Method, runs: usize| {
        fidelity_runs::run_missing(
            &problem,
            method,
            runs,
            &budget,
            None,
            &reference,
            &never,
            ledger,
            &mut (),
            &mut |_| Ok::<(), TuningError>(()),
        )
        .unwrap()
    };
    for method in [Method::Ga, Method::Boa, Method::Nsga2] {
        let mut whole = FidelityLedger::default();
        assert!(run(&mut whole, method, 2));
        let mut first = FidelityLedger::default();
        assert!(run(&mut first, method, 1));
        // best.json after the first run; read back as `--resume` reads it.
        let base = Candidate::Mpc(CueingConfig {
            np: 60,
            nc: 3,
            ..CueingConfig::paper()
        });
        let targets = [Target::Weights];
        let key = fidelity_runs::resume_key(
            &targets,
            method,
            &budget,
            &fs,
            None,
            problem.params(),
            &base,
            problem.drives(),
        )
        .unwrap();
        let sources = [(None, "builtin")];
        let experiment = Experiment {
            targets: &targets,
            method,
            runs: 2,
            settings: &budget,
            problem: &problem,
            fidelity: fs,
            drives: Experiment::drives(&problem, &sources),
            baselines: &baselines,
            key: &key,
        };
        let report = experiment.report(&first, false, 1.0, None);
        let state = mca_tuning::report_json("best.json", &report).unwrap();
        resume::check_record("best.json", &state, &key).unwrap();
        assert_eq!(state["drives"][0]["split"], "builtin");
        assert!(
            state.get("best").is_none(),
            "only the final report has a best"
        );
        let mut resumed = fidelity_runs::ledger("best.json", &state).unwrap();
        assert_eq!(resumed.outcomes(), first.outcomes());
        assert!(run(&mut resumed, method, 2));
        let (a, b): (Vec<_>, Vec<_>) = (whole.done().collect(), resumed.done().collect());
        assert_eq!(a.len(), 2, "{method:?}");
        assert_eq!(b.len(), 2);
        for (x, y) in a.iter().zip(&b) {
            same_fidelity_run(x, y);
        }
        assert_eq!(whole.merged_front(), resumed.merged_front());
        assert_eq!(
            whole.best_point(method == Method::Nsga2, &whole.merged_front()),
            resumed.best_point(method == Method::Nsga2, &resumed.merged_front())
        );
        // A failed run recorded in the state file is kept, not run again.
        let failed = FailedFidelityRun {
            algo: method,
            run: 1,
            seed: 0,
            evaluations: 2,
            seconds: 0.0,
            reason: "no accepted candidate".into(),
        };
        assert_eq!(failed.label(), format!("{} run 1", method.as_str()));
        let mut l = FidelityLedger::from_parts(vec![a[0].clone()], vec![failed.clone()]);
        assert!(run(&mut l, method, 2));
        assert_eq!(l.failed().collect::<Vec<_>>(), [&failed]);
    }
}

/// An output directory with earlier results: `--resume` wins over `--force` and continues from
/// the state file (the regenerated files that exist are stale), `--force` replaces every
/// earlier result, neither refuses; an empty directory starts afresh either way; a state file of
/// other settings cannot be resumed.
#[test]
fn earlier_results_are_resumed_replaced_or_refused() {
    use resume::{Opening, RESULT_FILES, open};
    let d = std::env::temp_dir().join(format!("mca-resume-open-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let key = serde_json::json!({"seed": 7});
    let state = serde_json::json!({"resume": {"seed": 7}, "runs": []});
    std::fs::write(d.join("best.json"), state.to_string()).unwrap();
    std::fs::write(d.join("runs.csv"), "run\n").unwrap();
    let old = || vec!["runs.csv".to_string(), "best.json".to_string()];
    assert!(RESULT_FILES.contains(&"best.json") && RESULT_FILES.contains(&"front"));
    let regenerated = ["runs.csv", "pareto.csv"];
    for force in [false, true] {
        let o = open(&d, old(), (true, force), "best.json", &key, &regenerated).unwrap();
        assert_eq!(o.stale(), [d.join("runs.csv")], "pareto.csv does not exist");
        assert!(matches!(&o, Opening::Resume { path, state: s, .. }
            if *path == d.join("best.json") && *s == state));
    }
    let o = open(&d, old(), (false, true), "best.json", &key, &regenerated).unwrap();
    assert_eq!(
        o,
        Opening::Replace {
            stale: vec![d.join("runs.csv"), d.join("best.json")]
        }
    );
    let o = open(&d, old(), (false, false), "best.json", &key, &regenerated).unwrap();
    assert_eq!(o, Opening::Refuse { old: old() });
    assert!(o.stale().is_empty());
    for resume_asked in [false, true] {
        let o = open(&d, Vec::new(), (resume_asked, true), "best.json", &key, &[]).unwrap();
        assert_eq!(o, Opening::Fresh { resume_asked });
    }
    let other = serde_json::json!({"seed": 8});
    let e = open(&d, old(), (true, false), "best.json", &other, &[]).unwrap_err();
    assert!(matches!(
        e,
        TuningError::Resume {
            problem: ResumeProblem::OtherSettings(_),
            ..
        }
    ));
    std::fs::remove_dir_all(&d).unwrap();
}

/// A failed run is named in messages (`runs.csv`'s warning) by its method and number.
#[test]
fn failed_runs_are_named_by_method_and_number() {
    use mca_tuning::ledger::FailedRun;
    let f = FailedRun {
        algo: Algo::Boa,
        run: 3,
        seed: 0,
        evaluations: 1,
        cache_hits: 0,
        seconds: 0.0,
        reason: "no feasible candidate".into(),
    };
    assert_eq!(f.label(), "boa run 3");
    assert_eq!(
        FailedRun {
            algo: Algo::Ga,
            ..f
        }
        .label(),
        "ga run 3"
    );
}
