//! The tunings' CSV files read back with a CSV reader: the header, one row per run in run
//! order, every number exactly as recorded, a failure's reason intact (commas and quotes too).

use mca_tuning::fidelity::Param;
use mca_tuning::fidelity_runs::{
    Convergence, FailedFidelityRun, FidelityLedger, FidelityRun, FrontPoint,
};
use mca_tuning::ledger::{FailedRun, Outcome};
use mca_tuning::run_csv::{
    FIDELITY_RUNS_COLUMNS, HORIZON_RUNS_COLUMNS, fidelity_convergence_csv, fidelity_runs_csv,
    horizon_convergence_csv, horizon_runs_csv, pareto_csv,
};
use mca_tuning::study::{Algo, ConvergencePoint, Method, RunRecord};

fn read(bytes: &[u8]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_reader(bytes);
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(str::to_string).collect())
        .collect();
    (header, rows)
}

const REASON: &str = "no accepted candidate, \"all rejected\"\nafter 3 evaluations";

fn fidelity_run(run: usize, fitness: f64) -> FidelityRun {
    FidelityRun {
        algo: Method::Nsga2,
        run,
        seed: 40 + run as u64,
        x: vec![0.1, -2.0],
        values: vec![0.1 * fitness, 1e-2 / 3.0],
        fitness,
        e_f: fitness / 3.0,
        e_w: fitness * 2.0 / 3.0,
        evaluations: 12,
        cache_hits: 0,
        rejections: 1,
        iterations: 2,
        seconds: 1.23456,
        convergence: (0..3)
            .map(|i| Convergence {
                iteration: i,
                best: (i > 0).then(|| fitness + 1.0 / (i as f64)),
                mean: Some(fitness * 1.5),
                front_size: Some(i + 1),
                hypervolume: (i == 2).then_some(0.75),
            })
            .collect(),
        front: Some(vec![FrontPoint {
            run,
            x: vec![0.0, 0.0],
            values: vec![1.0, 2.0],
            e_f: 0.5,
            e_w: 0.25,
        }]),
    }
}

#[test]
fn fidelity_runs_read_back_in_run_order() {
    let params = [
        Param::linear("weights.f_hat", 0.0, 1.0),
        Param::linear("tilt.rate_max", 0.0, 1.0),
    ];
    let failed = FailedFidelityRun {
        algo: Method::Nsga2,
        run: 1,
        seed: 41,
        evaluations: 3,
        seconds: 0.5,
        reason: REASON.into(),
    };
    let done = [fidelity_run(2, 0.3), fidelity_run(0, 1.0 / 7.0)];
    let ledger = FidelityLedger::from_parts(done.to_vec(), vec![failed]);
    let (header, rows) = read(&fidelity_runs_csv(&ledger, &params).unwrap());
    let mut want: Vec<String> = FIDELITY_RUNS_COLUMNS
        .iter()
        .map(|s| s.to_string())
        .collect();
    want.extend(["weights.f_hat".into(), "tilt.rate_max".into()]);
    assert_eq!(header, want);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let runs: Vec<&str> = rows.iter().map(|r| r[col("run")].as_str()).collect();
    assert_eq!(runs, ["0", "1", "2"]);
    for (row, r) in [(&rows[0], &done[1]), (&rows[2], &done[0])] {
        assert_eq!(row[col("status")], "ok");
        assert_eq!(row[col("fitness")].parse::<f64>().unwrap(), r.fitness);
        assert_eq!(row[col("e_w")].parse::<f64>().unwrap(), r.e_w);
        assert_eq!(
            row[col("tilt.rate_max")].parse::<f64>().unwrap(),
            r.values[1]
        );
        assert_eq!(row[col("front_size")], "1");
        assert_eq!(row[col("seconds")], "1.235");
    }
    assert_eq!(rows[1][col("status")], "failed");
    assert_eq!(rows[1][col("reason")], REASON);
    assert_eq!(rows[1][col("fitness")], "");
    assert_eq!(rows[1][col("weights.f_hat")], "");

    // Convergence: one line per iteration of each completed run, undefined values empty.
    let (header, rows) = read(&fidelity_convergence_csv(&ledger, true));
    assert_eq!(
        header,
        [
            "algo",
            "run",
            "iteration",
            "best",
            "mean",
            "front_size",
            "hypervolume"
        ]
    );
    assert_eq!(rows.len(), 6);
    let first = rows.iter().find(|r| r[1] == "2" && r[2] == "0").unwrap();
    assert_eq!((first[3].as_str(), first[6].as_str()), ("", ""));
    let last = rows.iter().find(|r| r[1] == "0" && r[2] == "2").unwrap();
    assert_eq!(last[3].parse::<f64>().unwrap(), 1.0 / 7.0 + 0.5);
    assert_eq!(last[6].parse::<f64>().unwrap(), 0.75);
    let (header, _) = read(&fidelity_convergence_csv(&ledger, false));
    assert_eq!(header.len(), 5);

    // Pareto: numbered points with their values.
    let front = ledger.merged_front();
    let (header, rows) = read(&pareto_csv(&front, &params).unwrap());
    assert_eq!(
        header,
        [
            "index",
            "run",
            "weights.f_hat",
            "tilt.rate_max",
            "e_f",
            "e_w"
        ]
    );
    assert_eq!(rows.len(), front.len());
    assert_eq!(rows[0][0], "000");
    assert_eq!(rows[0][4].parse::<f64>().unwrap(), front[0].e_f);
    // A parameter list of another length than the values is refused, not written ragged.
    assert!(pareto_csv(&front, &params[..1]).is_err());
}

#[test]
fn horizon_runs_read_back_in_outcome_order() {
    let record = |algo, run, fitness: f64| RunRecord {
        algo,
        run,
        seed: 7,
        np: 300 + run,
        nc: 3,
        fitness,
        j_mca: fitness / 2.0,
        j_com: fitness / 4.0,
        evaluations: 20,
        cache_hits: 5,
        rejections: 0,
        iterations: 2,
        seconds: 2.0,
        convergence: vec![
            ConvergencePoint {
                iteration: 0,
                best: f64::INFINITY,
                mean: f64::INFINITY,
            },
            ConvergencePoint {
                iteration: 1,
                best: fitness,
                mean: fitness * 1.1,
            },
        ],
    };
    let outcomes = vec![
        Outcome::Done(record(Algo::Ga, 0, 0.1 / 3.0)),
        Outcome::Failed(FailedRun {
            algo: Algo::Boa,
            run: 0,
            seed: 8,
            evaluations: 4,
            cache_hits: 1,
            seconds: 0.25,
            reason: REASON.into(),
        }),
    ];
    let (header, rows) = read(&horizon_runs_csv(&outcomes).unwrap());
    assert_eq!(header, HORIZON_RUNS_COLUMNS);
    assert_eq!(rows[0][..5], ["ga", "0", "7", "300", "3"]);
    assert_eq!(rows[0][5].parse::<f64>().unwrap(), 0.1 / 3.0);
    assert_eq!(
        (
            rows[1][0].as_str(),
            rows[1][3].as_str(),
            rows[1][11].as_str()
        ),
        ("boa", "", "failed")
    );
    assert_eq!(rows[1][12], REASON);
    let runs: Vec<RunRecord> = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Done(r) => Some(r.clone()),
            Outcome::Failed(_) => None,
        })
        .collect();
    let (header, rows) = read(&horizon_convergence_csv(&runs));
    assert_eq!(header, ["algo", "run", "iteration", "best", "mean"]);
    assert_eq!(rows.len(), 2);
    assert_eq!((rows[0][3].as_str(), rows[0][4].as_str()), ("", ""));
    assert_eq!(rows[1][3].parse::<f64>().unwrap(), 0.1 / 3.0);
}
