//! The CSV files of the tunings and the study: `runs.csv` (one row per run) and
//! `convergence.csv` (each run's history) of the horizon tuning and the study
//! ([`horizon_runs_csv`], [`horizon_convergence_csv`]) and of a fidelity tuning
//! ([`fidelity_runs_csv`], [`fidelity_convergence_csv`], from the [`FidelityLedger`] and the
//! tuned parameters), and with NSGA-II `pareto.csv` (the merged front, [`pareto_csv`]).

use crate::error::TuningError;
use crate::fidelity::Param;
use crate::fidelity_runs::{FidelityLedger, FrontPoint};
use crate::horizon_runs::HorizonOutcome;
use crate::ledger::Outcome;
use crate::study::RunRecord;
use std::fmt::Write;

/// The columns of the horizon tuning's and the study's `runs.csv`.
pub const HORIZON_RUNS_COLUMNS: [&str; 13] = [
    "algo",
    "run",
    "seed",
    "np",
    "nc",
    "fitness",
    "j_mca",
    "j_com",
    "evaluations",
    "cache_hits",
    "seconds",
    "status",
    "reason",
];

/// The horizon tuning's (and the study's) `runs.csv`, one row per outcome in their order; a
/// failed run has `status` `failed`, its reason, and empty horizons and fitness.
pub fn horizon_runs_csv(outcomes: &[HorizonOutcome]) -> Result<Vec<u8>, TuningError> {
    let mut records = vec![HORIZON_RUNS_COLUMNS.iter().map(|s| s.to_string()).collect()];
    for o in outcomes {
        records.push(match o {
            Outcome::Done(r) => vec![
                r.algo.as_str().to_string(),
                r.run.to_string(),
                r.seed.to_string(),
                r.np.to_string(),
                r.nc.to_string(),
                r.fitness.to_string(),
                r.j_mca.to_string(),
                r.j_com.to_string(),
                r.evaluations.to_string(),
                r.cache_hits.to_string(),
                format!("{:.3}", r.seconds),
                "ok".into(),
                String::new(),
            ],
            Outcome::Failed(f) => vec![
                f.algo.as_str().to_string(),
                f.run.to_string(),
                f.seed.to_string(),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
                f.evaluations.to_string(),
                f.cache_hits.to_string(),
                format!("{:.3}", f.seconds),
                "failed".into(),
                f.reason.clone(),
            ],
        });
    }
    csv_of("runs.csv", &records)
}

/// The horizon tuning's (and the study's) `convergence.csv`: `algo,run,iteration,best,mean`,
/// empty fields for `+∞`.
pub fn horizon_convergence_csv(runs: &[RunRecord]) -> Vec<u8> {
    let mut s = String::from("algo,run,iteration,best,mean\n");
    let f = |v: f64| {
        if v.is_finite() {
            v.to_string()
        } else {
            String::new()
        }
    };
    for r in runs {
        for c in &r.convergence {
            let _ = writeln!(
                s,
                "{},{},{},{},{}",
                r.algo.as_str(),
                r.run,
                c.iteration,
                f(c.best),
                f(c.mean)
            );
        }
    }
    s.into_bytes()
}

/// The fixed columns of a fidelity tuning's `runs.csv`; the parameters' values follow, by name.
pub const FIDELITY_RUNS_COLUMNS: [&str; 14] = [
    "algo",
    "run",
    "seed",
    "fitness",
    "e_f",
    "e_w",
    "front_size",
    "evaluations",
    "cache_hits",
    "rejections",
    "iterations",
    "seconds",
    "status",
    "reason",
];

/// The CSV of `records` (quoted where a field needs it), or what failed in `what`.
fn csv_of(what: &'static str, records: &[Vec<String>]) -> Result<Vec<u8>, TuningError> {
    let err = |e: String| TuningError::Csv { what, error: e };
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.write_record(r).map_err(|e| err(e.to_string()))?;
    }
    w.into_inner().map_err(|e| err(e.to_string()))
}

/// A fidelity tuning's `runs.csv`: one row per run in run order (completed: `status` `ok` and the best point's
/// parameter values; failed: `failed`, the `reason`, the values empty).
pub fn fidelity_runs_csv(l: &FidelityLedger, params: &[Param]) -> Result<Vec<u8>, TuningError> {
    let mut header: Vec<String> = FIDELITY_RUNS_COLUMNS
        .iter()
        .map(|s| s.to_string())
        .collect();
    header.extend(params.iter().map(|p| p.name.clone()));
    let mut rows: Vec<(usize, Vec<String>)> = Vec::new();
    for r in l.done() {
        let mut row = vec![
            r.algo.as_str().to_string(),
            r.run.to_string(),
            r.seed.to_string(),
            r.fitness.to_string(),
            r.e_f.to_string(),
            r.e_w.to_string(),
            r.front
                .as_ref()
                .map_or(String::new(), |f| f.len().to_string()),
            r.evaluations.to_string(),
            r.cache_hits.to_string(),
            r.rejections.to_string(),
            r.iterations.to_string(),
            format!("{:.3}", r.seconds),
            "ok".into(),
            String::new(),
        ];
        row.extend(r.values.iter().map(|v| v.to_string()));
        rows.push((r.run, row));
    }
    for f in l.failed() {
        let mut row = vec![
            f.algo.as_str().to_string(),
            f.run.to_string(),
            f.seed.to_string(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            f.evaluations.to_string(),
            String::new(),
            String::new(),
            String::new(),
            format!("{:.3}", f.seconds),
            "failed".into(),
            f.reason.clone(),
        ];
        row.extend(params.iter().map(|_| String::new()));
        rows.push((f.run, row));
    }
    rows.sort_by_key(|r| r.0);
    let records: Vec<Vec<String>> = std::iter::once(header)
        .chain(rows.into_iter().map(|(_, r)| r))
        .collect();
    csv_of("runs.csv", &records)
}

/// A fidelity tuning's `convergence.csv`: `algo,run,iteration,best,mean` per iteration of every completed run
/// (with `nsga`: `,front_size,hypervolume` too); undefined values empty.
pub fn fidelity_convergence_csv(l: &FidelityLedger, nsga: bool) -> Vec<u8> {
    let o = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let mut s = String::from("algo,run,iteration,best,mean");
    if nsga {
        s.push_str(",front_size,hypervolume");
    }
    s.push('\n');
    for r in l.done() {
        for c in &r.convergence {
            let _ = write!(
                s,
                "{},{},{},{},{}",
                r.algo.as_str(),
                r.run,
                c.iteration,
                o(c.best),
                o(c.mean)
            );
            if nsga {
                let size = c.front_size.map_or(String::new(), |v| v.to_string());
                let _ = write!(s, ",{size},{}", o(c.hypervolume));
            }
            s.push('\n');
        }
    }
    s.into_bytes()
}

/// `pareto.csv`: `index,run,<parameter values>,e_f,e_w`, one row per point of `front`.
pub fn pareto_csv(front: &[FrontPoint], params: &[Param]) -> Result<Vec<u8>, TuningError> {
    let mut header = vec!["index".to_string(), "run".into()];
    header.extend(params.iter().map(|p| p.name.clone()));
    header.extend(["e_f".into(), "e_w".into()]);
    let mut records = vec![header];
    for (i, p) in front.iter().enumerate() {
        let mut row = vec![format!("{i:03}"), p.run.to_string()];
        row.extend(p.values.iter().map(|v| v.to_string()));
        row.extend([p.e_f.to_string(), p.e_w.to_string()]);
        records.push(row);
    }
    csv_of("pareto.csv", &records)
}
