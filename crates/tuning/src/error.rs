//! The error type of `mca-tuning`.

use mca_cueing::CueingError;
use thiserror::Error;

/// Everything that can go wrong when tuning the cueing (horizons, fidelity weights), running
/// the study or measuring a frequency response (OMCT).
///
/// Bad input never panics: it comes back as one of these variants, naming the setting and why.
/// A failure of the cueing layer underneath (a configuration, a scenario, the controller) is a
/// [`TuningError::Cueing`], shown as that error's own message.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TuningError {
    /// The cueing layer (configuration, scenario, plant, controller, closed loop) failed.
    #[error(transparent)]
    Cueing(#[from] CueingError),
    /// The optimiser rejected its set-up or failed (e.g. every candidate was rejected).
    #[error("optimiser: {0}")]
    Optimiser(#[from] mca_metaheuristics::Error),
    /// A tuning or study setting is out of range.
    #[error("tuning setting `{field}` = {value}: {reason}")]
    InvalidSetting {
        /// The setting, e.g. `"np_range"`.
        field: &'static str,
        /// The value given, as text.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// The scenario cannot be used for tuning (see [`crate::tuning::HorizonProblem::new`]).
    #[error("scenario `{scenario}` unusable for tuning: {reason}")]
    UnusableScenario {
        /// The scenario's name.
        scenario: String,
        /// Why.
        reason: String,
    },
    /// The run was interrupted (Ctrl-C) before it finished.
    #[error("interrupted")]
    Interrupted,
    /// A setting of the frequency-response measurement ([`crate::omct::OmctSettings`]) is out
    /// of range.
    #[error("OMCT setting `{field}` = {value}: {reason}")]
    InvalidOmctSetting {
        /// The setting, e.g. `"frequencies"`.
        field: &'static str,
        /// The value given, as text.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// The best point of a fidelity-tuning run is rejected when it is scored again: the
    /// objective is not deterministic.
    #[error(
        "the best point of {method} run {run} is rejected on re-evaluation ({reason}); the \
         objective is not deterministic"
    )]
    NotDeterministic {
        /// The method's label, e.g. `"GA"`.
        method: &'static str,
        /// The run number.
        run: usize,
        /// Why the point is rejected now.
        reason: String,
    },
    /// NSGA-II ended without a front (it cannot when any candidate was accepted).
    #[error("NSGA-II returned an empty front (run {run})")]
    EmptyFront {
        /// The run number.
        run: usize,
    },
    /// A report or `resume` record does not serialise as JSON (the crate's own types always
    /// do: their maps have string keys).
    #[error("{what} does not serialise as JSON: {error}")]
    Serialise {
        /// What, e.g. `"the resume record"`.
        what: &'static str,
        /// serde_json's message.
        error: String,
    },
    /// A drive spec names nothing to load: no such file or directory, a directory without a
    /// CSV file, or one that cannot be read.
    #[error("{spec}: {reason}")]
    DriveSet {
        /// The spec as given (`builtin`, a file, a directory).
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A CSV file could not be written (a record of another length than the header's).
    #[error("{what} cannot be written as CSV: {error}")]
    Csv {
        /// The file, e.g. `"runs.csv"`.
        what: &'static str,
        /// The csv crate's message.
        error: String,
    },
    /// The recorded runs of an output directory cannot be continued (`--resume`).
    #[error("cannot resume {dir}: {problem}")]
    Resume {
        /// The directory being resumed.
        dir: String,
        /// What is wrong with it.
        problem: ResumeProblem,
    },
}

/// Why a directory's recorded runs cannot be continued ([`TuningError::Resume`]).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ResumeProblem {
    /// The state file cannot be read (missing, not a regular file, too large, not UTF-8).
    #[error("{0}")]
    Unreadable(String),
    /// The state file is not JSON.
    #[error("{path} is not valid JSON ({error})")]
    NotJson {
        /// The state file.
        path: String,
        /// The parser's message.
        error: String,
    },
    /// The state file has no `resume` record (another command's or an older version's).
    #[error("{path} has no `resume` record (written by another command or an older mca)")]
    NoRecord {
        /// The state file.
        path: String,
    },
    /// The recorded runs were made with other settings.
    #[error("its runs were made with other settings ({})", if .0.is_empty() {
        "the resume record differs".to_string()
    } else {
        .0.join("; ")
    })]
    OtherSettings(
        /// What differs, `path: recorded …, now …` ([`crate::ledger::differences`]).
        Vec<String>,
    ),
    /// A list of recorded runs does not parse.
    #[error("{path} `{field}`: {error}")]
    BadRecords {
        /// The state file.
        path: String,
        /// The list, e.g. `"runs"`.
        field: &'static str,
        /// The parser's message.
        error: String,
    },
}
