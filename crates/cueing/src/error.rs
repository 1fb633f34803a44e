//! The error type of `mca-cueing`.

use thiserror::Error;

/// Everything that can go wrong when building or running the motion cueing algorithm.
///
/// Bad input never panics: it comes back as one of these variants, naming what is wrong and
/// where (CSV line and column, configuration field, sample time).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CueingError {
    /// A scenario file could not be read at all.
    #[error("cannot read scenario {path}: {source}")]
    Io {
        /// The file that was being read.
        path: String,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A CSV line is malformed: wrong number of fields, a value that is not a finite number,
    /// or a time that does not increase.
    #[error("scenario CSV line {line}, column `{column}`: {reason}")]
    Csv {
        /// 1-based line number in the file (the header is line 1).
        line: u64,
        /// Column name (from the header) or `"*"` for a whole-line problem.
        column: String,
        /// What is wrong.
        reason: String,
    },
    /// The CSV header lacks a required column (`t`, `a_x`, `w_pitch`) or repeats one.
    #[error("scenario CSV header (line 1): {reason}")]
    CsvHeader {
        /// What is wrong with the header.
        reason: String,
    },
    /// A scenario is unusable as a whole (too short, wrong `dt`, ...).
    #[error("invalid scenario: {reason}")]
    InvalidScenario {
        /// Why.
        reason: String,
    },
    /// A configuration file is not valid TOML or has an unknown / mistyped field.
    #[error("configuration parse error: {0}")]
    ConfigParse(String),
    /// A configuration field has a value outside its valid range.
    #[error("invalid configuration field `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Dotted field name, e.g. `"limits.x_max"` or `"weights.q_f"`.
        field: String,
        /// The value given, as text.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// A live vehicle sample contains NaN or infinity. The controller state is untouched.
    #[error("non-finite vehicle sample at t = {t}: field `{field}` = {value}")]
    NonFiniteSample {
        /// Time stamp of the sample (may itself be the non-finite field).
        t: f64,
        /// Which field (`"t"`, `"a_x"`, `"w_pitch"`, `"theta"`).
        field: &'static str,
        /// The value found.
        value: f64,
    },
    /// A sample does not fit the controller's stream (e.g. preview mode beyond the loaded
    /// recording).
    #[error("sample {index} (t = {t}): {reason}")]
    Stream {
        /// Step index of the sample.
        index: usize,
        /// Its time stamp.
        t: f64,
        /// What is wrong.
        reason: String,
    },
    /// The controller produced a command outside the workspace limits (it never should; this is
    /// reported rather than silently clamped).
    #[error("step {step}: command {what} = {value} outside its limit ±{limit}")]
    LimitViolation {
        /// Step index.
        step: usize,
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// The vestibular models could not be built or discretised.
    #[error("vestibular model: {0}")]
    Vestibular(#[from] mca_vestibular::VestibularError),
    /// The hexapod geometry or inverse kinematics failed.
    #[error("hexapod: {0}")]
    Hexapod(#[from] mca_hexapod::HexapodError),
    /// The MPC layer (condensed QP, solver) reported an error.
    #[error("MPC: {0}")]
    Mpc(#[from] mca_mpc::MpcError),
    /// Tuning: the optimiser rejected its set-up or failed (e.g. every candidate was rejected).
    #[error("optimiser: {0}")]
    Optimiser(#[from] mca_metaheuristics::Error),
    /// Tuning: a tuning or study setting is out of range.
    #[error("tuning setting `{field}` = {value}: {reason}")]
    InvalidSetting {
        /// The setting, e.g. `"np_range"`.
        field: &'static str,
        /// The value given, as text.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// Tuning: the scenario cannot be used for tuning (see
    /// [`crate::tuning::HorizonProblem::new`]).
    #[error("scenario `{scenario}` unusable for tuning: {reason}")]
    UnusableScenario {
        /// The scenario's name.
        scenario: String,
        /// Why.
        reason: String,
    },
    /// Tuning: the run was interrupted (Ctrl-C) before it finished.
    #[error("interrupted")]
    Interrupted,
}
