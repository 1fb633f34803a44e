//! The error type of `mca-tuning`.

use crate::fidelity::Target;
use crate::fidelity::space::ChannelPart;
use mca_cueing::{Channel, CueingError};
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
    /// A `--scenario` value that does not expand ([`crate::drive_set::expand_scenarios`]).
    #[error("--scenario {spec}: {reason}")]
    ScenarioFlag {
        /// The value as given.
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A run of `mca compare` failed: `label` on the drive `drive`.
    #[error("{label} on drive {drive}")]
    CompareRun {
        /// The contender's label.
        label: String,
        /// The drive's name.
        drive: String,
        /// The run's error.
        #[source]
        source: Box<CueingError>,
    },
    /// The flags of the 6-DoF comparison name more than it compares
    /// ([`crate::compare_run::six_inputs`]).
    #[error("{reason}")]
    SixCompare {
        /// What is refused, naming the flags.
        reason: String,
    },
    /// `--samples` below 2 ([`crate::drive_load::load_channel`]).
    #[error("--samples must be ≥ 2")]
    SamplesFlag,
    /// A drive of a set did not read (`spec`: as named in the set).
    #[error("drive {spec}")]
    Drive {
        /// The drive (`builtin`, `builtin-lap` or its file).
        spec: String,
        /// The reader's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The built-in lap at `dt` has more samples than `--max-samples`
    /// ([`crate::drive_load::load_motion`]).
    #[error(
        "the built-in lap at dt = {dt} s has {samples} samples, more than --max-samples = {max_samples}"
    )]
    LapTooLong {
        /// The sample time (s).
        dt: f64,
        /// The lap's samples at `dt`.
        samples: usize,
        /// `--max-samples`.
        max_samples: usize,
    },
    /// A closed-loop run of a study's controller failed (`label`: `TAE`, `GA`, `BOA`).
    #[error("simulating {label}")]
    Simulation {
        /// The controller.
        label: String,
        /// The run's error.
        #[source]
        source: CueingError,
    },
    /// Two drives of a set have the same name (results are keyed by name).
    #[error("two drives are named `{name}` ({first} and {second}); rename one")]
    DuplicateDrive {
        /// The name both drives have.
        name: String,
        /// The drive already in the set (its file, or `builtin`).
        first: String,
        /// The drive refused (its spec).
        second: String,
    },
    /// A CSV file could not be written (a record of another length than the header's).
    #[error("{what} cannot be written as CSV: {error}")]
    Csv {
        /// The file, e.g. `"runs.csv"`.
        what: &'static str,
        /// The csv crate's message.
        error: String,
    },
    /// The recorded runs of an output directory cannot be continued (`--resume`); the message
    /// ends with what to do about it ([`ResumeProblem::hint`]).
    #[error("cannot resume {dir}: {problem}{}", .problem.hint())]
    Resume {
        /// The directory being resumed.
        dir: String,
        /// What is wrong with it.
        problem: ResumeProblem,
    },
    /// A tuning target none of whose parameters acts on the channel tuned
    /// ([`crate::fidelity::space::target_params_on`]).
    #[error(
        "--tune {} cannot be tuned on the {channel} channel: {} {} on its {}, which the \
         {channel} channel does not have ({}); choose another --tune target or --channel",
        .target.as_str(),
        .params.join(", "),
        if .params.len() == 1 { "acts" } else { "act" },
        .needs.describe(),
        .channel.parts()
    )]
    TargetOffChannel {
        /// The target.
        target: Target,
        /// The channel tuned.
        channel: Channel,
        /// The target's parameters (none acts on the channel).
        params: Vec<String>,
        /// The part of a channel they act through, which `channel` lacks.
        needs: ChannelPart,
    },
    /// The base configuration of a tuning is of another channel than the one tuned
    /// ([`crate::fidelity::Candidate::on_channel`]).
    #[error(
        "the base configuration is of the {configured} channel, but the {wanted} channel is tuned"
    )]
    OtherChannel {
        /// The configuration's channel.
        configured: Channel,
        /// The channel tuned.
        wanted: Channel,
    },
    /// A search range `NAME=LO:HI` that does not parse or does not fit its variable
    /// ([`crate::fidelity::space::ParamRange`]).
    #[error("--range {spec:?}: {problem}")]
    Range {
        /// The range as given.
        spec: String,
        /// What is wrong with it.
        problem: RangeProblem,
    },
    /// What `mca omct` was asked to measure does not go together
    /// ([`crate::omct_plan::OmctConfigs`]).
    #[error("{0}")]
    OmctPlan(OmctProblem),
    /// The OMCT of one algorithm (`label`) failed.
    #[error("OMCT of {label}")]
    Omct {
        /// The algorithm's label.
        label: String,
        /// The measurement's error.
        #[source]
        source: Box<TuningError>,
    },
    /// A configuration did not validate; `context` names it (`--config FILE`, `the default
    /// 6-DoF configuration`, …).
    #[error("{context}")]
    Config {
        /// The configuration, as the command names it.
        context: String,
        /// The validation's error.
        #[source]
        source: CueingError,
    },
    /// Flags that do not go with the fidelity targets of `mca tune`.
    #[error("{0}")]
    Targets(TargetProblem),
    /// A search span that is not a positive number ([`crate::fidelity::space::apply_span`]).
    #[error(
        "--span {}: must be a positive number (decades for log parameters)",
        mca_cueing::error::num(*.span)
    )]
    Span {
        /// The span given.
        span: f64,
    },
    /// An earlier result of an output directory (`--force`, `--resume`) cannot be removed
    /// ([`crate::results::ResultDir::clear_stale`]).
    #[error("cannot remove the earlier result {path}")]
    RemoveResult {
        /// The file or directory.
        path: String,
        /// The file system's error.
        #[source]
        source: std::io::Error,
    },
    /// `--scenario` names a directory or is given several times for the paper's horizon
    /// tuning or the study ([`crate::horizon_tuning::single_scenario`]).
    #[error("{0}")]
    OneScenario(String),
    /// A setting of the paper's horizon tuning out of range, with its search space
    /// ([`crate::horizon_tuning::problem`]).
    #[error(
        "{0} (the paper's search space is Np ∈ [{np_min}, {np_max}], Nc ∈ [{nc_min}, {nc_max}])",
        np_min = crate::tuning::NP_MIN,
        np_max = crate::tuning::NP_MAX,
        nc_min = crate::tuning::NC_MIN,
        nc_max = crate::tuning::NC_MAX
    )]
    SearchSpace(Box<TuningError>),
    /// NSGA-II with a population below 4
    /// ([`crate::fidelity_runs::Experiment::check_population`]).
    #[error("--pop {0}: NSGA-II needs a population of at least 4")]
    NsgaPopulation(usize),
    /// `--runs 0` ([`crate::study::StudySettings::from_budget`]).
    #[error("--runs must be at least 1")]
    NoRuns,
    /// A flag's value is refused; the source says why (`--tune horizons`, `--config`, …).
    #[error("{flag}")]
    Flag {
        /// The flag.
        flag: &'static str,
        /// Why its value is refused.
        #[source]
        source: Box<TuningError>,
    },
    /// The base configuration file of a fidelity tuning is of another channel than `--channel`
    /// ([`crate::fidelity_setup::base_on_channel`]).
    #[error("{flag} configures the {configured} channel, but --channel is {wanted}")]
    BaseChannel {
        /// `--config` or `--washout-config`.
        flag: &'static str,
        /// The file's channel.
        configured: Channel,
        /// `--channel`.
        wanted: Channel,
    },
    /// An integer search variable whose bounds are not `1 ≤ lo ≤ hi`
    /// ([`crate::fidelity::space::HorizonBounds::apply`]).
    #[error("bad bounds for {name}: [{lo}, {hi}] (need 1 ≤ min ≤ max)")]
    IntegerBounds {
        /// The variable, e.g. `"np"`.
        name: String,
        /// Its lower bound.
        lo: f64,
        /// Its upper bound.
        hi: f64,
    },
    /// A cost estimate above the limits ([`crate::cost::Estimate::exceeds_limits`]) that a
    /// command was not allowed to run ([`crate::cost::Estimate::admit`]).
    #[error(
        "refusing to start: the estimated cost ({} memory, {}) exceeds the limits of 1 GB and \
         {} s ({detail}); pass --allow-expensive to run it anyway",
        crate::cost::fmt_bytes_over(*bytes),
        crate::cost::fmt_seconds_over(*seconds),
        crate::cost::MAX_SECONDS
    )]
    TooExpensive {
        /// The estimated peak memory (bytes).
        bytes: f64,
        /// The estimated wall time (s).
        seconds: f64,
        /// What the estimate is made of ([`crate::cost::Estimate::detail`]).
        detail: String,
    },
    /// The file named by `MCA_ESTIMATE_FILE` ([`crate::cost::ESTIMATE_FILE_ENV`]) could not be
    /// appended to.
    #[error("{}={path}", crate::cost::ESTIMATE_FILE_ENV)]
    EstimateFile {
        /// The file.
        path: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A test knob of the budget guard ([`crate::budget::limits`]) that is not a positive number
    /// (`raises: None`) or that would raise the budget `raises`.
    #[error(
        "{knob}={value}: {}",
        match raises {
            None => format!("expected a positive number of {unit}"),
            Some(max) => format!("the test knob can only lower the budget of {max} {unit}"),
        }
    )]
    BudgetKnob {
        /// The environment variable, e.g. `MCA_BUDGET_SECONDS`.
        knob: &'static str,
        /// Its value.
        value: String,
        /// The unit of the budget (`s`, `bytes`).
        unit: &'static str,
        /// The budget the value exceeds, if it is a positive number.
        raises: Option<f64>,
    },
    /// The watchdog thread of the budget guard could not be started.
    #[error("cannot start the budget guard")]
    BudgetGuard(#[source] std::io::Error),
    /// Reading a drive could take more memory than [`crate::cost::MAX_BYTES`]
    /// ([`crate::run_cost::check_reading`]), checked before it is read.
    #[error("{}", crate::run_cost::reading_message(.bound, *.bytes))]
    ReadingTooLarge {
        /// What reading may hold.
        bound: mca_cueing::drive::ReadBound,
        /// The memory that would take (bytes).
        bytes: f64,
    },
}

/// What `mca omct` was asked to measure that does not go together ([`TuningError::OmctPlan`]).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum OmctProblem {
    /// A channel of `--channels` given twice.
    #[error("--channels {0} is given twice")]
    ChannelTwice(Channel),
    /// `--reference` with `--algorithm washout` ([`crate::omct_plan::OmctAlgorithms::check`]).
    #[error("--reference applies to the MPC; it is not used with --algorithm washout")]
    ReferenceWithoutMpc,
    /// `--washout-config` with `--algorithm mpc` ([`crate::omct_plan::OmctAlgorithms::check`]).
    #[error("--washout-config is not used with --algorithm mpc")]
    WashoutConfigWithoutWashout,
    /// A `--reference` given twice.
    #[error("--reference {} is given twice", .0.as_str())]
    ReferenceTwice(mca_cueing::ReferenceMode),
    /// A longitudinal `--config` with `--channels` that leave out the longitudinal channel.
    #[error(
        "--config is a longitudinal configuration, for the longitudinal channel, which \
         --channels leaves out (a 6-DoF configuration configures every channel)"
    )]
    LongitudinalLeftOut,
    /// A channel other than the longitudinal one without the 6-DoF configuration validated.
    #[error("the {0} channel needs the 6-DoF configuration")]
    NoSixDof(Channel),
    /// The channels tested have different sample times.
    #[error(
        "the {channel} channel's dt = {dt} s differs from the {first} channel's {first_dt} s (a \
         longitudinal --config tests the other channels with their 6-DoF defaults, which share \
         one sample time: keep their dt, or give a 6-DoF --config with one dt for every channel)"
    )]
    DtMismatch {
        /// The first channel whose sample time differs.
        channel: Channel,
        /// Its sample time (s).
        dt: f64,
        /// The first channel tested.
        first: Channel,
        /// Its sample time (s).
        first_dt: f64,
    },
}

/// Flags of `mca tune` that do not go with its fidelity targets ([`TuningError::Targets`],
/// [`crate::fidelity::space::check_targets`]).
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum TargetProblem {
    /// `paper-horizons` next to a fidelity target.
    #[error(
        "--tune paper-horizons (the paper's horizon tuning) cannot be combined with the \
         fidelity targets weights, predictor, horizons, washout"
    )]
    PaperHorizons,
    /// `washout` next to an MPC target.
    #[error(
        "--tune washout tunes the classical washout; it cannot be combined with the MPC \
         targets (weights, predictor, horizons)"
    )]
    WashoutWithMpc,
    /// `--config` (the MPC's base) for `--tune washout`.
    #[error(
        "--config is the MPC's base configuration; --tune washout starts from \
         --washout-config FILE (default: the published values)"
    )]
    ConfigForWashout,
    /// A target named twice.
    #[error("--tune names `{}` twice", .0.as_str())]
    Twice(Target),
    /// `--algo tae` (the paper's pair) for a fidelity target.
    #[error(
        "--algo tae evaluates the paper's trial-and-error horizons; the fidelity targets \
         are tuned with --algo boa, ga or nsga2"
    )]
    TrialAndError,
    /// A flag of the paper's horizon fitness.
    #[error(
        "{flag} belongs to the paper's horizon fitness (eq. 16–18), not to the fidelity \
         objective of --tune {} (see docs/fidelity.md)",
        .target.as_str()
    )]
    HorizonFitness {
        /// The flag, e.g. `"--w-com"`.
        flag: &'static str,
        /// The first target of `--tune`.
        target: Target,
    },
    /// A horizon bound without `--tune horizons`.
    #[error("{flag} bounds the searched horizons: only with --tune horizons")]
    HorizonBound {
        /// The flag, e.g. `"--np-min"`.
        flag: &'static str,
    },
    /// `--algo nsga2` for the paper's horizon tuning.
    #[error(
        "--algo nsga2 tunes for perceptual fidelity: give a fidelity target, e.g. --tune \
         weights (the paper's horizon tuning, --tune paper-horizons, uses boa, ga or tae)"
    )]
    Nsga2Horizons,
    /// A flag of the fidelity targets given for the paper's horizon tuning.
    #[error(
        "{flag} applies to the fidelity targets (--tune weights|predictor|horizons|washout), \
         not to the paper's horizon tuning"
    )]
    FidelityFlag {
        /// The flag, e.g. `"--span"`.
        flag: &'static str,
    },
    /// `--normalise-by tuned|both` without a washout to normalise by.
    #[error(
        "--normalise-by {} needs an MPC target and --washout-config FILE (the washout to \
         normalise by)",
        .0.as_str()
    )]
    NoWashoutToNormaliseBy(crate::fidelity::NormaliseBy),
}

/// What is wrong with a search range `NAME=LO:HI` ([`TuningError::Range`]).
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum RangeProblem {
    /// Not of the form `NAME=LO:HI`.
    #[error("expected NAME=LO:HI, e.g. weights.w_rot=1e-2:1e8")]
    Syntax,
    /// A bound (as given) that is not a finite number.
    #[error("{0:?} is not a finite number")]
    NotFinite(String),
    /// The name is none of the tuned variables (listed).
    #[error("not a tuned variable of this --tune; they are: {}", .0.join(", "))]
    NotTuned(Vec<String>),
    /// The bounds of a log-scaled variable are not `0 < LO < HI`.
    #[error("need 0 < LO < HI (a log-scaled variable)")]
    LogBounds,
    /// The bounds of an integer variable are not integers `1 ≤ LO < HI`.
    #[error("need integers 1 ≤ LO < HI")]
    IntegerBounds,
    /// The bounds of a linear variable are not `LO < HI`.
    #[error("need LO < HI")]
    Bounds,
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

impl ResumeProblem {
    /// What to do about it, appended to the message of [`TuningError::Resume`] (`""` where
    /// the message says it): `; use --force to replace the results`, ….
    pub fn hint(&self) -> &'static str {
        match self {
            ResumeProblem::Unreadable(_) => {
                "; without it the completed runs cannot be checked (use --force to replace the \
                 results)"
            }
            ResumeProblem::NoRecord { .. } => "; use --force to replace the results",
            ResumeProblem::OtherSettings(_) => {
                "; use the same settings, --force to replace them, or another directory"
            }
            _ => "",
        }
    }
}
