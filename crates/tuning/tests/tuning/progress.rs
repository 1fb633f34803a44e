//! `mca_tuning::progress`: the totals and the lines of a tuning's progress display.

use mca_metaheuristics::{GenerationInfo, GenerationRecord, IterationInfo};
use mca_tuning::fidelity_runs::{FailedFidelityRun, FidelityRun, FrontPoint};
use mca_tuning::ledger::{FailedRun, Outcome, RunEvent};
use mca_tuning::progress::{Tally, fidelity_event, fidelity_outcome, fmt_best};
use mca_tuning::study::{Algo, Method, RunRecord};

fn record(
    algo: Algo,
    run: usize,
    fitness: f64,
    evaluations: usize,
    cache_hits: usize,
) -> RunRecord {
    RunRecord {
        algo,
        run,
        seed: 7,
        np: 120,
        nc: 6,
        fitness,
        j_mca: 0.5,
        j_com: 12.25,
        evaluations,
        cache_hits,
        rejections: 0,
        iterations: 3,
        seconds: 1.25,
        convergence: Vec::new(),
    }
}

fn info(
    iteration: usize,
    evaluations: usize,
    cache_hits: usize,
    best: f64,
) -> IterationInfo<'static> {
    IterationInfo {
        iteration,
        evaluations,
        cache_hits,
        rejections: 2,
        best_fitness: best,
        mean_fitness: best + 1.0,
        best_point: &[],
    }
}

#[test]
fn best_values_print_with_four_decimals_or_a_dash() {
    assert_eq!(fmt_best(0.123456), "0.1235");
    assert_eq!(fmt_best(f64::INFINITY), "—");
    assert_eq!(fmt_best(f64::NAN), "—");
}

#[test]
fn the_tally_adds_the_finished_runs_and_positions_the_running_one_after_them() {
    let mut t = Tally::new();
    assert_eq!(
        t.started("GA 1/2"),
        "| GA 1/2: initial population | 0 evals, 0 cache hits | best —"
    );
    let (pos, msg) = t.iteration("GA 1/2", &info(4, 30, 5, 0.75));
    assert_eq!(pos, 35);
    assert_eq!(msg, "| GA 1/2 it 4 | 30 evals, 5 cache hits | best 0.7500");
    let line = t.finished(&record(Algo::Ga, 0, 0.5, 40, 8), 50);
    assert_eq!(
        line,
        "GA run 0: Np = 120, Nc = 6, J = 0.5000 (J_MCA 0.5000, J_com 12.2), 40 evals, 8 hits, 1.2 s"
    );
    assert_eq!((t.done, t.evaluations, t.hits, t.best), (50, 40, 8, 0.5));
    // The second run starts after the first's planned candidates; its totals include the first's,
    // and a worse iteration does not hide the better best of the finished run.
    let (pos, msg) = t.iteration("BOA 1/2", &info(1, 10, 0, 0.9));
    assert_eq!(pos, 60);
    assert_eq!(msg, "| BOA 1/2 it 1 | 50 evals, 8 cache hits | best 0.5000");
    let warning = t.failed(
        &FailedRun {
            algo: Algo::Boa,
            run: 1,
            seed: 9,
            evaluations: 12,
            cache_hits: 1,
            seconds: 0.5,
            reason: "no feasible candidate".into(),
        },
        50,
    );
    assert_eq!(
        warning,
        "warning: BOA run 1 (seed 9) failed: no feasible candidate; continuing with the other runs"
    );
    assert_eq!((t.done, t.evaluations, t.hits, t.best), (100, 52, 9, 0.5));
}

fn fidelity_run(front: Option<Vec<FrontPoint>>) -> FidelityRun {
    FidelityRun {
        algo: Method::Nsga2,
        run: 2,
        seed: 11,
        x: vec![1.0],
        values: vec![1.0],
        fitness: 1.5,
        e_f: 0.75,
        e_w: 0.75,
        evaluations: 64,
        cache_hits: 0,
        rejections: 3,
        iterations: 4,
        seconds: 2.0,
        convergence: Vec::new(),
        front,
    }
}

#[test]
fn fidelity_events_say_the_run_and_the_best_sum_on_the_front() {
    let (pos, msg) = fidelity_event(Method::Ga, 0, 3, RunEvent::Started);
    assert_eq!((pos, msg.as_str()), (0, "| GA 1/3: initial population"));
    let (pos, msg) = fidelity_event(Method::Boa, 1, 3, RunEvent::Iteration(&info(5, 20, 4, 0.8)));
    assert_eq!(pos, 24);
    assert_eq!(msg, "| BOA 2/3 it 5 | 20 evals, 2 rejected | best J 0.8000");
    // Objectives (e_f, e_w) of three points: the sums are 1.0, 0.9, 1.3.
    let objectives = [0.5, 0.5, 0.2, 0.7, 1.0, 0.3];
    let g = GenerationInfo {
        record: GenerationRecord {
            generation: 6,
            evaluations: 80,
            rejections: 1,
            front_size: 3,
            hypervolume: None,
        },
        front_objectives: &objectives,
    };
    let (pos, msg) = fidelity_event(Method::Nsga2, 2, 3, RunEvent::Generation(&g));
    assert_eq!(pos, 80);
    assert_eq!(
        msg,
        "| NSGA-II 3/3 gen 6 | 80 evals, 1 rejected | front 3, best J 0.9000"
    );
    let empty = GenerationInfo {
        front_objectives: &[],
        ..g
    };
    assert!(
        fidelity_event(Method::Nsga2, 0, 1, RunEvent::Generation(&empty))
            .1
            .ends_with("best J —")
    );
}

#[test]
fn fidelity_outcomes_name_the_front_or_the_score_or_the_failure() {
    let point = FrontPoint {
        run: 2,
        x: vec![1.0],
        values: vec![1.0],
        e_f: 0.75,
        e_w: 0.75,
    };
    let with_front = fidelity_outcome(
        Method::Nsga2,
        &Outcome::Done(fidelity_run(Some(vec![point.clone(), point]))),
    );
    assert_eq!(
        with_front,
        "NSGA-II run 2 (seed 11): front of 2 points, best J = 1.5000 (e_f 0.7500, e_w 0.7500), 64 evals, 3 rejected, 2.0 s"
    );
    let single = fidelity_outcome(Method::Ga, &Outcome::Done(fidelity_run(None)));
    assert_eq!(
        single,
        "GA run 2 (seed 11): J = 1.5000 (e_f 0.7500, e_w 0.7500), 64 evals, 3 rejected, 2.0 s"
    );
    let failed = fidelity_outcome(
        Method::Boa,
        &Outcome::Failed(FailedFidelityRun {
            algo: Method::Boa,
            run: 0,
            seed: 3,
            evaluations: 1,
            seconds: 0.1,
            reason: "interrupted".into(),
        }),
    );
    assert_eq!(
        failed,
        "warning: BOA run 0 (seed 3) failed: interrupted; continuing with the other runs"
    );
}

#[test]
fn an_interrupted_experiment_says_what_it_kept_and_how_to_continue() {
    use mca_tuning::ledger::HorizonLedger;
    let out = std::path::Path::new("results/t");
    let empty = HorizonLedger::default();
    assert_eq!(
        empty.interrupted_message(4, out, "best.json"),
        "interrupted before any run completed; nothing written to results/t"
    );
    let failed = FailedRun {
        algo: Algo::Boa,
        run: 1,
        seed: 2,
        evaluations: 0,
        cache_hits: 0,
        seconds: 0.0,
        reason: "x".into(),
    };
    let two = HorizonLedger::from_parts(vec![record(Algo::Ga, 0, 1.0, 1, 0)], vec![failed]);
    assert_eq!(
        two.interrupted_message(4, out, "study.json"),
        "interrupted after 2 of 4 runs (1 failed); the completed runs are in results/t \
         (study.json: \"complete\": false); continue them with --resume"
    );
}

#[test]
fn every_resume_problem_but_the_self_explaining_ones_says_what_to_do() {
    use mca_tuning::error::ResumeProblem;
    assert!(
        ResumeProblem::Unreadable("gone".into())
            .hint()
            .contains("--force")
    );
    assert_eq!(
        ResumeProblem::NoRecord { path: "p".into() }.hint(),
        "; use --force to replace the results"
    );
    assert!(
        ResumeProblem::OtherSettings(vec![])
            .hint()
            .contains("the same settings")
    );
    let bad = ResumeProblem::NotJson {
        path: "p".into(),
        error: "eof".into(),
    };
    assert_eq!(bad.hint(), "");
}

/// What a view of the progress was told, in order.
#[derive(Debug, PartialEq)]
enum Shown {
    Position(u64),
    Message(String),
    Line(String),
}

/// A view that records what it is told.
#[derive(Default)]
struct View(Vec<Shown>);

impl mca_tuning::progress::ProgressView for View {
    fn position(&mut self, position: u64) {
        self.0.push(Shown::Position(position));
    }
    fn message(&mut self, message: String) {
        self.0.push(Shown::Message(message));
    }
    fn line(&mut self, text: String) {
        self.0.push(Shown::Line(text));
    }
}

/// The position counts the candidates each finished run planned and the running run's, and
/// the messages carry the finished runs' totals into the next run.
#[test]
fn horizon_progress_positions_the_bar_over_all_runs() {
    use mca_tuning::ledger::RunObserver;
    use mca_tuning::progress::HorizonProgress;
    let s = mca_tuning::study::StudySettings {
        runs: 2,
        population: 4,
        iterations: 2,
        base_seed: 1,
    };
    let planned = s.planned_candidates(Algo::Ga);
    let mut recorded = View::default();
    {
        let mut p = HorizonProgress::new(&mut recorded, 2, &s);
        p.event((Algo::Ga, 0), RunEvent::Started);
        p.event((Algo::Ga, 0), RunEvent::Iteration(&info(1, 5, 1, 3.5)));
        p.outcome(&Outcome::Done(record(Algo::Ga, 0, 3.0, 7, 2)));
        p.event((Algo::Ga, 1), RunEvent::Started);
        p.event((Algo::Ga, 1), RunEvent::Iteration(&info(1, 4, 0, 9.0)));
        let f = FailedRun {
            algo: Algo::Ga,
            run: 1,
            seed: 2,
            evaluations: 4,
            cache_hits: 0,
            seconds: 0.0,
            reason: "no feasible candidate".into(),
        };
        p.outcome(&Outcome::Failed(f));
        assert_eq!(p.tally().done, 2 * planned);
        assert_eq!((p.tally().evaluations, p.tally().hits), (11, 2));
    }
    let view = recorded.0;
    assert_eq!(
        view[0],
        Shown::Message("| GA 1/2: initial population | 0 evals, 0 cache hits | best —".into())
    );
    assert_eq!(view[1], Shown::Position(6));
    assert_eq!(view[3], Shown::Position(planned));
    assert!(matches!(&view[4], Shown::Line(l) if l.starts_with("GA run 0: Np = 120")));
    assert_eq!(
        view[5],
        Shown::Message("| GA 2/2: initial population | 7 evals, 2 cache hits | best 3.0000".into())
    );
    // The second run's candidates count from the first's plan.
    assert_eq!(view[6], Shown::Position(planned + 4));
    assert!(matches!(&view[7], Shown::Message(m) if m.ends_with("best 3.0000")));
    assert_eq!(view[8], Shown::Position(2 * planned));
    assert!(
        matches!(&view[9], Shown::Line(l) if l.starts_with("warning: GA run 1 (seed 2) failed"))
    );
    assert_eq!(view.len(), 10);
}

#[test]
fn fidelity_progress_counts_each_ended_run_as_planned() {
    use mca_tuning::ledger::RunObserver;
    use mca_tuning::progress::FidelityProgress;
    let mut recorded = View::default();
    {
        let mut p = FidelityProgress::new(&mut recorded, Method::Ga, 2, 30);
        p.event(0, RunEvent::Iteration(&info(1, 10, 2, 1.5)));
        p.outcome(&Outcome::Failed(FailedFidelityRun {
            algo: Method::Ga,
            run: 0,
            seed: 1,
            evaluations: 12,
            seconds: 0.0,
            reason: "x".into(),
        }));
        p.event(1, RunEvent::Started);
        p.event(1, RunEvent::Iteration(&info(1, 3, 0, 1.5)));
    }
    let view = recorded.0;
    let positions: Vec<u64> = view
        .iter()
        .filter_map(|s| match s {
            Shown::Position(p) => Some(*p),
            _ => None,
        })
        .collect();
    assert_eq!(positions, [12, 30, 30, 33]);
    assert!(
        matches!(&view[3], Shown::Line(l) if l.starts_with("warning: GA run 0 (seed 1) failed"))
    );
}
