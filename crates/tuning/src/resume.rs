//! Resuming an experiment from its state file (`best.json` of a tuning, `study.json` of the
//! study): the `resume` record that must be equal for the recorded runs to be continued, and
//! the runs recorded.
//!
//! A state file is the JSON report the experiment writes after every run; its `resume` field
//! holds the record built by [`horizon_key`] (the horizon tuning, the study) or
//! [`crate::fidelity_runs::resume_key`] (the fidelity tuning) from everything the runs depend
//! on. [`read_state`] reads a state file and checks its record against today's; the recorded
//! outcomes are then read back into a [`crate::ledger::Ledger`] ([`horizon_ledger`],
//! [`crate::fidelity_runs::ledger`]).
//!
//! ```
//! use mca_tuning::resume::{check_record, records};
//! use mca_tuning::error::ResumeProblem;
//!
//! let key = serde_json::json!({"seed": 1});
//! let state = serde_json::json!({"resume": {"seed": 1}, "runs": [3, 4]});
//! check_record("best.json", &state, &key)?;
//! assert_eq!(records::<u32>("best.json", &state, "runs")?, [3, 4]);
//! let other = serde_json::json!({"seed": 2});
//! assert!(matches!(
//!     check_record("best.json", &state, &other),
//!     Err(ResumeProblem::OtherSettings(d)) if d == ["seed: recorded 1, now 2"]
//! ));
//! # Ok::<(), ResumeProblem>(())
//! ```

use crate::TuningError;
use crate::error::ResumeProblem;
use crate::ledger::{self, FailedRun, HorizonLedger};
use crate::study::{Algo, RunRecord, StudySettings};
use crate::tuning::{HorizonProblem, TuningSettings};
use mca_cueing::CueingConfig;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Check that state file `path`'s JSON `state` holds a `resume` record equal to `key` (its
/// older configuration names read as today's, [`with_current_keys`]).
///
/// # Errors
/// [`ResumeProblem::NoRecord`] without one, [`ResumeProblem::OtherSettings`] (naming each
/// difference) if it differs.
pub fn check_record(
    path: &str,
    state: &serde_json::Value,
    key: &serde_json::Value,
) -> Result<(), ResumeProblem> {
    let Some(stored) = state.get("resume") else {
        return Err(ResumeProblem::NoRecord { path: path.into() });
    };
    let stored = with_current_keys(stored);
    if stored != *key {
        return Err(ResumeProblem::OtherSettings(ledger::differences(
            &stored, key,
        )));
    }
    Ok(())
}

/// A recorded `resume` record with today's names of the configuration fields that had older
/// ones ([`mca_cueing::config::OLD_KEYS`]), so that results written before the fields were
/// renamed still resume: the keys of its `config` (a horizon tuning's or a study's
/// configuration), the names of its searched variables `params[].name`
/// ([`crate::fidelity::param_name`]) and the keys of its `base` (a fidelity tuning's
/// configuration as TOML text; of a washout's, the plausibility bounds'). Nothing else
/// changes: a record written today is returned as it is.
pub fn with_current_keys(stored: &serde_json::Value) -> serde_json::Value {
    let mut out = stored.clone();
    if let Some(serde_json::Value::Object(config)) = out.get_mut("config") {
        rename_json_keys(config);
    }
    if let Some(serde_json::Value::Array(params)) = out.get_mut("params") {
        for p in params {
            if let Some(serde_json::Value::String(name)) = p.get_mut("name") {
                *name = crate::fidelity::param_name(name).to_string();
            }
        }
    }
    if let Some(serde_json::Value::String(base)) = out.get_mut("base") {
        *base = rename_toml_keys(base);
    }
    out
}

/// The older keys of [`mca_cueing::config::OLD_KEYS`] in a configuration's JSON object given
/// their fields' names, where the field's own key is not there too.
fn rename_json_keys(config: &mut serde_json::Map<String, serde_json::Value>) {
    for (old, new) in mca_cueing::config::OLD_KEYS {
        let (table, old, new) = match (old.split_once('.'), new.split_once('.')) {
            (Some((t, o)), Some((_, n))) => match config.get_mut(t) {
                Some(serde_json::Value::Object(t)) => (t, o, n),
                _ => continue,
            },
            _ => (&mut *config, old, new),
        };
        if !table.contains_key(new) {
            if let Some(v) = table.remove(old) {
                table.insert(new.to_string(), v);
            }
        }
    }
}

/// The older keys of [`mca_cueing::config::OLD_KEYS`] in the TOML text of a one-channel MPC
/// configuration as [`CueingConfig::to_toml_string`] writes it (`key = value` lines under
/// `[table]` headers) given their fields' names; in a washout's text (and a prior's washout
/// inside an MPC's) only its `[plausible]` keys, the one table it shares with the MPC.
fn rename_toml_keys(text: &str) -> String {
    let mpc = text.lines().any(|l| l.starts_with("np = "));
    let mut table = "";
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        if let Some(t) = line.trim_end().strip_prefix('[') {
            table = t.strip_suffix(']').unwrap_or(t);
        }
        let renamed = mca_cueing::config::OLD_KEYS.iter().find_map(|(old, new)| {
            let (t, old, new) = match (old.split_once('.'), new.split_once('.')) {
                (Some((t, o)), Some((_, n))) => (t, o, n),
                _ => ("", *old, *new),
            };
            let rest = line.strip_prefix(old)?.strip_prefix(" = ")?;
            let here = if t == "plausible" {
                table == "plausible" || table.ends_with(".plausible")
            } else {
                mpc && t == table
            };
            here.then(|| format!("{new} = {rest}"))
        });
        out.push_str(renamed.as_deref().unwrap_or(line));
    }
    out
}

/// Read the state file `dir/state` (at most the input size limit of
/// `mca_cueing::input::max_input_bytes`) and check its `resume` record against `key`; its
/// JSON.
///
/// # Errors
/// [`TuningError::Resume`] naming `dir` and the problem: the file cannot be read, is not
/// JSON, has no `resume` record, or one that differs from `key`.
pub fn read_state(
    dir: &Path,
    state: &str,
    key: &serde_json::Value,
) -> Result<serde_json::Value, TuningError> {
    let path = dir.join(state);
    let fail = |problem| TuningError::Resume {
        dir: dir.display().to_string(),
        problem,
    };
    let cap = mca_cueing::input::max_input_bytes(mca_cueing::input::MAX_RECORDING_BYTES);
    let text = mca_cueing::input::read_bounded_string(&path, "state file", cap).map_err(|e| {
        fail(ResumeProblem::Unreadable(format!(
            "{e}{}",
            std::error::Error::source(&e).map_or(String::new(), |s| format!(": {s}"))
        )))
    })?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        fail(ResumeProblem::NotJson {
            path: path.display().to_string(),
            error: e.to_string(),
        })
    })?;
    check_record(&path.display().to_string(), &v, key).map_err(fail)?;
    Ok(v)
}

/// The records of list `field` of a state file's JSON (`[]` if absent), each parsed as `T`
/// (`path` names the file in the error).
///
/// # Errors
/// [`ResumeProblem::BadRecords`] if a record does not parse.
pub fn records<T: serde::de::DeserializeOwned>(
    path: &str,
    state: &serde_json::Value,
    field: &'static str,
) -> Result<Vec<T>, ResumeProblem> {
    state
        .get(field)
        .and_then(|x| x.as_array())
        .cloned()
        .unwrap_or_default()
        .into_iter()
        .map(serde_json::from_value)
        .collect::<Result<_, _>>()
        .map_err(|e| ResumeProblem::BadRecords {
            path: path.into(),
            field,
            error: e.to_string(),
        })
}

/// The horizon runs recorded in a state file's JSON (`runs`, the trial-and-error run `tae` of
/// a study, `failed`).
///
/// # Errors
/// [`ResumeProblem::BadRecords`] if a record does not parse.
pub fn horizon_ledger(
    path: &str,
    state: &serde_json::Value,
) -> Result<HorizonLedger, ResumeProblem> {
    let mut done: Vec<RunRecord> = records(path, state, "runs")?;
    if let Some(t) = state.get("tae").filter(|t| !t.is_null()) {
        done.push(
            serde_json::from_value(t.clone()).map_err(|e| ResumeProblem::BadRecords {
                path: path.into(),
                field: "tae",
                error: e.to_string(),
            })?,
        );
    }
    let failed: Vec<FailedRun> = records(path, state, "failed")?;
    Ok(HorizonLedger::from_parts(done, failed))
}

/// The `resume` record of a horizon tuning or a study: everything its runs depend on.
#[derive(Debug, Serialize)]
struct HorizonKey<'a> {
    command: &'a str,
    algo: Option<Algo>,
    population: usize,
    iterations: usize,
    seed: u64,
    fitness: &'a TuningSettings,
    scenario: &'a str,
    scenario_samples: usize,
    scenario_fingerprint: String,
    config: &'a CueingConfig,
}

/// The `resume` record of a horizon tuning (`command` `"tune"`, its `algo`) or a study
/// (`"study"`, no `algo`) of `problem` with `budget`, as JSON read back from text (as it will
/// be compared with the record read from the state file).
///
/// # Errors
/// Only if the record does not serialise (it always does).
pub fn horizon_key(
    command: &str,
    algo: Option<Algo>,
    budget: &StudySettings,
    problem: &HorizonProblem,
) -> Result<serde_json::Value, TuningError> {
    through_text(&HorizonKey {
        command,
        algo,
        population: budget.population,
        iterations: budget.iterations,
        seed: budget.base_seed,
        fitness: problem.settings(),
        scenario: problem.scenario().name(),
        scenario_samples: problem.scenario().len(),
        scenario_fingerprint: ledger::fingerprint(problem.scenario()),
        config: problem.config().config(),
    })
}

/// `value` (the resume record) as JSON read back from its text (numbers as the file will hold
/// them).
pub(crate) fn through_text(value: &impl Serialize) -> Result<serde_json::Value, TuningError> {
    let err = |e: serde_json::Error| TuningError::Serialise {
        what: "the resume record",
        error: e.to_string(),
    };
    let text = serde_json::to_string(value).map_err(err)?;
    serde_json::from_str(&text).map_err(err)
}

/// Every file a tune or a study writes (an output directory holding any of them holds results;
/// `front` is the directory of the Pareto front's configurations).
pub const RESULT_FILES: [&str; 15] = [
    "runs.csv",
    "convergence.csv",
    "best.json",
    "best.toml",
    "pareto.csv",
    "pareto.svg",
    "front",
    "study.json",
    "study.md",
    "fig2_convergence.svg",
    "fig3_boxplot.svg",
    "fig4_reference.svg",
    "fig5_sensations.svg",
    "fig6_errors.svg",
    "fig7_platform.svg",
];

/// What a resumable experiment does with its output directory, decided by [`open`] before any
/// work.
#[derive(Clone, Debug, PartialEq)]
pub enum Opening {
    /// No earlier results: start from the first run (`resume_asked`: `--resume` was given, and
    /// there is nothing to continue).
    Fresh {
        /// Whether `--resume` was given.
        resume_asked: bool,
    },
    /// Continue the runs recorded in the state file.
    Resume {
        /// The state file.
        path: PathBuf,
        /// Its JSON, whose `resume` record equals today's.
        state: serde_json::Value,
        /// The files written again at the end that exist now (removed at the first write).
        stale: Vec<PathBuf>,
    },
    /// Replace the earlier results (`--force`): each removed at the first write.
    Replace {
        /// The earlier results.
        stale: Vec<PathBuf>,
    },
    /// Earlier results and neither `--resume` nor `--force`: refused before any work.
    Refuse {
        /// The names of the earlier results.
        old: Vec<String>,
    },
}

impl Opening {
    /// The files to remove at the first write.
    pub fn stale(&self) -> &[PathBuf] {
        match self {
            Opening::Resume { stale, .. } | Opening::Replace { stale } => stale,
            Opening::Fresh { .. } | Opening::Refuse { .. } => &[],
        }
    }
}

/// Decide what to do with the output directory `dir` holding the earlier results `old` (names
/// among [`RESULT_FILES`]): none, a fresh start; with `resume`, continue from the state file
/// `dir/state` ([`read_state`] against `key`; `regenerated` are the files written again at the
/// end, stale when they exist); else with `force` replace them all; else refuse. `resume`
/// wins over `force`.
///
/// # Errors
/// [`TuningError::Resume`] from [`read_state`] when resuming a state file that cannot be
/// continued.
pub fn open(
    dir: &Path,
    old: Vec<String>,
    (resume, force): (bool, bool),
    state: &str,
    key: &serde_json::Value,
    regenerated: &[&str],
) -> Result<Opening, TuningError> {
    if old.is_empty() {
        return Ok(Opening::Fresh {
            resume_asked: resume,
        });
    }
    Ok(if resume {
        Opening::Resume {
            state: read_state(dir, state, key)?,
            path: dir.join(state),
            stale: regenerated
                .iter()
                .map(|n| dir.join(n))
                .filter(|p| p.exists())
                .collect(),
        }
    } else if force {
        Opening::Replace {
            stale: old.iter().map(|n| dir.join(n)).collect(),
        }
    } else {
        Opening::Refuse { old }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ledger::Outcome;

    #[test]
    fn a_state_file_round_trips_its_horizon_runs() {
        let rec = |algo, run, fitness| RunRecord {
            algo,
            run,
            seed: run as u64,
            np: 100 + run,
            nc: 5,
            fitness,
            j_mca: fitness,
            j_com: 0.5,
            evaluations: 7,
            cache_hits: 1,
            rejections: 0,
            iterations: 2,
            seconds: 0.25,
            convergence: Vec::new(),
        };
        let mut l = HorizonLedger::default();
        l.push(Outcome::Done(rec(Algo::Ga, 1, 2.5)));
        l.push(Outcome::Done(rec(Algo::Tae, 0, 9.0)));
        l.push(Outcome::Failed(FailedRun {
            algo: Algo::Boa,
            run: 0,
            seed: 1001,
            evaluations: 3,
            cache_hits: 0,
            seconds: 0.1,
            reason: "no feasible candidate".into(),
        }));
        // As the study writes them: the seeded runs, the trial-and-error run apart, the failed.
        let state = serde_json::json!({
            "runs": l.runs(false),
            "tae": l.tae(),
            "failed": l.failed().collect::<Vec<_>>(),
        });
        let back = horizon_ledger("study.json", &through_text(&state).unwrap()).unwrap();
        assert_eq!(back.outcomes(), l.outcomes());
        // A record that does not parse is named with its list.
        let bad = serde_json::json!({"runs": [{"algo": "ga"}]});
        assert!(matches!(
            horizon_ledger("study.json", &bad),
            Err(ResumeProblem::BadRecords { field: "runs", .. })
        ));
    }

    #[test]
    fn a_state_file_is_checked_against_the_record() {
        let dir = std::env::temp_dir().join(format!("mca-resume-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let key = serde_json::json!({"seed": 1, "population": 4});
        let problem = |r: Result<serde_json::Value, TuningError>| match r {
            Err(TuningError::Resume { problem, .. }) => problem,
            other => panic!("{other:?}"),
        };
        assert!(matches!(
            problem(read_state(&dir, "none.json", &key)),
            ResumeProblem::Unreadable(_)
        ));
        std::fs::write(dir.join("bad.json"), "{").unwrap();
        assert!(matches!(
            problem(read_state(&dir, "bad.json", &key)),
            ResumeProblem::NotJson { .. }
        ));
        std::fs::write(dir.join("old.json"), r#"{"runs": []}"#).unwrap();
        assert!(matches!(
            problem(read_state(&dir, "old.json", &key)),
            ResumeProblem::NoRecord { .. }
        ));
        std::fs::write(
            dir.join("other.json"),
            r#"{"resume": {"seed": 2, "population": 4}}"#,
        )
        .unwrap();
        assert_eq!(
            problem(read_state(&dir, "other.json", &key)),
            ResumeProblem::OtherSettings(vec!["seed: recorded 2, now 1".into()])
        );
        std::fs::write(
            dir.join("same.json"),
            r#"{"resume": {"population": 4, "seed": 1}, "runs": []}"#,
        )
        .unwrap();
        let v = read_state(&dir, "same.json", &key).unwrap();
        assert!(v["runs"].as_array().is_some_and(Vec::is_empty));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
