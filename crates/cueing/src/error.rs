//! The error type of `mca-cueing`.

use thiserror::Error;

/// Everything that can go wrong when building or running the motion cueing algorithm.
///
/// Bad input never panics: it comes back as one of these variants, naming what is wrong and
/// where (CSV line and column, configuration field, sample time).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CueingError {
    /// A file (a scenario CSV, a configuration TOML) could not be read at all.
    ///
    /// The OS error is the [`std::error::Error::source`] and not repeated in the message, so a
    /// chain printer (`anyhow`'s `{:#}`) shows it once: `cannot read configuration c.toml: No
    /// such file or directory (os error 2)`.
    #[error("cannot read {what} {path}")]
    Io {
        /// What the file was meant to be: `"scenario"`, `"configuration"`.
        what: &'static str,
        /// The file that was being read.
        path: String,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// An input file is larger than its cap ([`crate::input`]): `size` is its size, or `None`
    /// when it is not a regular file (a FIFO) and sent more than `cap` bytes.
    #[error(
        "{what} {path} {} the cap of {}: not read (raise the cap with {flag} BYTES)",
        match size { Some(n) => format!("is {}, more than", fmt_bytes(*n)),
                     None => "sent more than".to_string() },
        fmt_bytes(*cap)
    )]
    InputTooLarge {
        /// What the file was meant to be: `"scenario"`, `"configuration"`.
        what: &'static str,
        /// The file.
        path: String,
        /// Its size in bytes (`None`: a FIFO, which has none).
        size: Option<u64>,
        /// The cap in bytes.
        cap: u64,
        /// The command-line flag that raises the cap.
        flag: &'static str,
    },
    /// An input path is not a regular file or a FIFO: a device (`/dev/zero`), a socket or a
    /// directory ([`crate::input`]).
    #[error(
        "{what} {path} is {kind}, not a file: give a regular file (a FIFO or a process \
         substitution `<(...)` is read up to the input cap)"
    )]
    NotAFile {
        /// What the file was meant to be: `"scenario"`, `"configuration"`.
        what: &'static str,
        /// The path.
        path: String,
        /// What it is: `"a character device"`, `"a directory"`, …
        kind: &'static str,
    },
    /// A CSV line is malformed: wrong number of fields, a value that is not a finite number,
    /// or a time that does not increase.
    #[error("scenario CSV line {line}, column `{column}`: {reason}")]
    Csv {
        /// 1-based line number in the file, counting comment and blank lines (a UTF-8 byte
        /// order mark is not a line).
        line: u64,
        /// Column name (from the header) or `"*"` for a whole-line problem.
        column: String,
        /// What is wrong.
        reason: String,
    },
    /// The CSV header is missing, names an unknown column (shown with invisible characters
    /// escaped, e.g. `\u{a0}`), lacks a required column (`t` and at least one motion column;
    /// with [`crate::recording::ColumnSet::Longitudinal`] `t`, `a_x` and `w_pitch`) or repeats
    /// one.
    #[error("scenario CSV header (line {line}): {reason}")]
    CsvHeader {
        /// 1-based line number of the header (after any comment and blank lines).
        line: u64,
        /// What is wrong with the header.
        reason: String,
    },
    /// Two consecutive CSV rows are further apart than the reader accepts
    /// ([`crate::recording::ReadOptions::max_gap`]); resampling would bridge the hole with a
    /// straight line.
    #[error(
        "scenario CSV line {line}, column `t`: gap of {} s since the previous row \
         (t = {} -> {}) exceeds max_gap = {} s; a hole this long would be bridged \
         by a straight line: fill or split the recording, or raise max_gap \
         (ReadOptions::max_gap, `mca --max-gap`) to accept it",
        num(*.gap), num_exact(*.prev_t), num_exact(*.t), num(*.max_gap)
    )]
    CsvGap {
        /// 1-based line number of the row after the gap.
        line: u64,
        /// The gap `t − prev_t` (s).
        gap: f64,
        /// Time stamp of the previous row (s).
        prev_t: f64,
        /// Time stamp of this row (s).
        t: f64,
        /// The largest accepted gap (s).
        max_gap: f64,
    },
    /// The recording, resampled at `dt`, would have more samples than the reader accepts
    /// ([`crate::recording::ReadOptions::max_samples`]). Checked before anything is allocated.
    #[error(
        "scenario CSV line {line}, column `t`: the recording spans {} s, which resampled \
         at dt = {} s gives {} samples, more than max_samples = {max_samples}; \
         raise max_samples (ReadOptions::max_samples, `mca --max-samples`) or use a larger dt",
        num(*.span), num(*.dt), num(*.samples)
    )]
    CsvTooLong {
        /// 1-based line number of the last data row.
        line: u64,
        /// `t_last − t_0` (s).
        span: f64,
        /// The sample time asked for (s).
        dt: f64,
        /// The number of samples resampling would produce (a float: it may exceed `usize`).
        samples: f64,
        /// The largest accepted number of samples.
        max_samples: usize,
    },
    /// A scenario reader option ([`crate::recording::ReadOptions`]) is out of range.
    #[error("scenario reader option `{field}` = {value}: {reason}")]
    InvalidReadOption {
        /// `"max_samples"` or `"max_gap"`.
        field: &'static str,
        /// The value given, as text.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// A scenario is unusable as a whole (too short, wrong `dt`, ...).
    #[error("invalid scenario: {reason}")]
    InvalidScenario {
        /// Why.
        reason: String,
    },
    /// A `--config` file looked at to choose the platform
    /// ([`crate::platform_choice::is_six_dof_config`]) did not read.
    #[error("--config {path}")]
    ConfigFile {
        /// The file.
        path: String,
        /// The reader's error.
        #[source]
        source: Box<CueingError>,
    },
    /// A `--config` file looked at to choose the platform is not TOML.
    #[error("--config {path}: not TOML")]
    NotToml {
        /// The file.
        path: String,
    },
    /// A `--scenario` recording whose header was read to choose the platform
    /// ([`crate::platform_choice::recording_has_other_channels`]) did not open or read.
    #[error("--scenario {path}: {what}")]
    RecordingHeader {
        /// The file.
        path: String,
        /// `"cannot open"` or `"cannot read"`.
        what: &'static str,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// `--channels` names a subset of the channels other than the longitudinal one alone or all
    /// four ([`crate::platform_choice::choose`]).
    #[error(
        "--channels {channels}: run the longitudinal channel alone or all four (--channels all); \
         the 6-DoF controller runs its four channels together, within one box certified \
         against the legs"
    )]
    ChannelSubset {
        /// The channels given, comma-separated.
        channels: String,
    },
    /// Two `--config` files of different kinds (a 6-DoF and a longitudinal one)
    /// ([`crate::platform_choice::choose`]).
    #[error(
        "--config {first} and --config {other}: one is a 6-DoF configuration, the other a \
         longitudinal one; compare one kind at a time"
    )]
    MixedConfigs {
        /// The first file.
        first: String,
        /// The first file of the other kind.
        other: String,
    },
    /// A configuration file is not valid TOML or has an unknown / mistyped field.
    #[error("configuration parse error: {0}")]
    ConfigParse(String),
    /// A 6-DoF configuration (a file with `[longitudinal]`, `[lateral]`, `[vertical]`, `[yaw]` tables)
    /// given where one channel's configuration or a washout's is read
    /// ([`crate::config::CueingConfig::read`], [`crate::config::WashoutConfig::read`]): the
    /// parse error and a hint naming the file and what the option takes.
    #[error(
        "{parse}\nhint: {path} is a 6-DoF configuration ([longitudinal], [lateral], [vertical], \
         [yaw] tables), read by `mca simulate`, `compare`, `bench` and `omct` on all four \
         channels (`mca simulate --channels all`, or without --channels) and by `mca tune \
         --channel C`; this option takes {takes}"
    )]
    SixDofConfigGiven {
        /// The file.
        path: String,
        /// The channel table the parser found first (`"lateral"`, …).
        table: String,
        /// The parse error ([`CueingError::ConfigParse`]): unknown field `lateral`, ….
        parse: Box<CueingError>,
        /// What the reader takes instead ([`crate::config::ONE_CHANNEL`],
        /// [`crate::config::A_WASHOUT`]).
        takes: &'static str,
    },
    /// A configuration field has a value outside its valid range.
    #[error("invalid configuration field `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Dotted field name, e.g. `"limits.translation_max"` or `"weights.q_f"`.
        field: String,
        /// The value given, as text.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// The horizon overrides `--np`/`--nc` ([`crate::config::check_horizon_flags`]): a zero
    /// horizon, or `Nc > Np` once they replace the horizons of the configuration `of`; the
    /// message names the flag, not the configuration field it was written to.
    #[error("{}", horizon_flags_message(*.np, *.nc, (*.config_np, *.config_nc), .of))]
    HorizonFlags {
        /// `--np`, if given.
        np: Option<usize>,
        /// `--nc`, if given.
        nc: Option<usize>,
        /// The prediction horizon of the configuration overridden.
        config_np: usize,
        /// The control horizon of the configuration overridden.
        config_nc: usize,
        /// The configuration overridden, e.g. `"the default configuration"`.
        of: String,
    },
    /// The built-in drive at `dt` has more samples than `--max-samples`
    /// ([`crate::recording::check_builtin_samples`]).
    #[error(
        "the built-in {duration} s drive at dt = {dt} s has {samples} samples, more than \
         --max-samples = {max_samples}; raise --max-samples or use a larger dt"
    )]
    BuiltinSamples {
        /// The drive's duration ([`crate::recording::BUILTIN_DURATION`], s).
        duration: f64,
        /// The sample time (s).
        dt: f64,
        /// The drive's samples at `dt`.
        samples: usize,
        /// `--max-samples`.
        max_samples: usize,
    },
    /// The built-in drive at `dt` is too long to build without `--allow-expensive`: more than
    /// [`crate::recording::MAX_SAMPLES`] samples ([`crate::recording::check_builtin_len`]).
    #[error(
        "refusing to start: the built-in {duration} s drive at dt = {dt} s has {samples} samples \
         (more than {max_samples}); use a larger dt, or pass --allow-expensive"
    )]
    BuiltinTooLong {
        /// The drive's duration ([`crate::recording::BUILTIN_DURATION`], s).
        duration: f64,
        /// The largest length built without `--allow-expensive`
        /// ([`crate::recording::MAX_SAMPLES`]).
        max_samples: usize,
        /// The sample time (s).
        dt: f64,
        /// The drive's samples at `dt`.
        samples: usize,
    },
    /// The built-in 6-DoF lap at `dt` has more samples than `--max-samples`
    /// ([`crate::recording::lap::check_lap_samples`], checked before it is built).
    #[error(
        "the built-in {duration} s lap at dt = {dt} s has {samples} samples, more than \
         --max-samples = {max_samples}; raise --max-samples or use a larger dt"
    )]
    LapSamples {
        /// The lap's duration ([`crate::recording::lap::LAP_DURATION`], s).
        duration: f64,
        /// The sample time (s).
        dt: f64,
        /// The lap's samples at `dt`.
        samples: usize,
        /// `--max-samples`.
        max_samples: usize,
    },
    /// More `--steps` than the built-in drive has samples at `dt`
    /// ([`crate::recording::check_builtin_steps`]): the steps run over it once.
    #[error(
        "--steps {steps} exceeds the {samples} samples of the built-in {duration} s drive at dt = \
         {dt} s (the steps run over it once): give at most {samples}"
    )]
    BuiltinSteps {
        /// The drive's duration ([`crate::recording::BUILTIN_DURATION`], s).
        duration: f64,
        /// The steps asked for.
        steps: usize,
        /// The drive's samples at `dt`.
        samples: usize,
        /// The sample time (s).
        dt: f64,
    },
    /// A 6-DoF configuration did not validate ([`crate::sixdof::build_config`]): `config` names
    /// it (`--config c.toml`, `the default 6-DoF configuration`), the channel's error is the
    /// source, and a box that is not certified lists the channel limits above the default box
    /// ([`crate::sixdof::SixDofConfig::above_default_box`]):
    /// `--config c.toml (lateral.limits.translation_max = 0.5 is above the default 0.0695)`.
    #[error(
        "{config}{}",
        if above_box.is_empty() { String::new() } else { format!(" ({})", above_box.join(", ")) }
    )]
    SixDofInvalid {
        /// The configuration.
        config: String,
        /// The channel limits above the default box (empty unless the box is the problem).
        above_box: Vec<String>,
        /// Why it did not validate.
        #[source]
        source: Box<CueingError>,
    },
    /// A washout's scaling differs from a channel's of the 6-DoF configuration it runs with
    /// ([`crate::sixdof::ValidatedSixDof::check_washout_scaling`]); both are measured against
    /// the one reference.
    #[error(
        "{washout}: its scaling ({}, {}) must equal the {channel} channel's ({}, {}) of the 6-DoF \
         configuration, the reference both are measured against",
        .washout_scaling.0, .washout_scaling.1, .channel_scaling.0, .channel_scaling.1
    )]
    WashoutScaling {
        /// The washout (`--washout-config w.toml`, `the default washout`).
        washout: String,
        /// The first channel whose scaling differs.
        channel: String,
        /// The washout's scaling (translational, rotational).
        washout_scaling: (f64, f64),
        /// The channel's scaling (translational, rotational).
        channel_scaling: (f64, f64),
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
    /// The 6-DoF bench was asked for more timed steps than its drive has samples
    /// ([`crate::bench::BenchPass::over`]): the timed pass runs over the drive once.
    #[error(
        "--steps {steps} exceeds the {samples} samples of {scenario} (the timed pass runs over \
         the drive once): give at most {samples}, a longer --scenario, or leave --steps out for \
         the whole drive"
    )]
    BenchSteps {
        /// The timed steps asked for.
        steps: usize,
        /// The drive's samples.
        samples: usize,
        /// The drive's name.
        scenario: String,
    },
    /// A `--horizons` pair is not `NPxNC` with `1 ≤ Nc ≤ Np`
    /// ([`crate::config::parse_horizons`]).
    #[error("--horizons: {}", horizons_message(.pair, .fault))]
    Horizons {
        /// The pair, as given (trimmed).
        pair: String,
        /// What is wrong with it.
        fault: HorizonsFault,
    },
    /// `--steps 0`: a bench or an export runs at least one step.
    #[error("--steps must be ≥ 1")]
    StepsZero,
    /// The longitudinal bench was given a drive other than the built-in one
    /// ([`crate::bench::QpBenchPlan::new`]).
    #[error(
        "--scenario {scenario}: the longitudinal bench times the QP on the built-in drive; a \
         recording is timed with --channels all"
    )]
    BenchScenario {
        /// The drive given.
        scenario: String,
    },
    /// The longitudinal bench was given `--samples` ([`crate::bench::QpBenchPlan::new`]).
    #[error("--samples is for --channels all; the longitudinal bench takes --steps N")]
    BenchSamples,
    /// An `.npy` array's values do not fill its shape ([`crate::bench::NpyArray::new`]).
    #[error("npy: {values} values for shape {rows}x{cols:?}")]
    NpyShape {
        /// The values given.
        values: usize,
        /// The rows of the shape.
        rows: usize,
        /// Its columns (`None`: a 1-D array).
        cols: Option<usize>,
    },
    /// `--samples` below 2 ([`crate::drive::check_keep`]): a run needs two samples.
    #[error("--samples must be ≥ 2")]
    KeepSamples {
        /// The samples asked for.
        samples: usize,
    },
    /// `--washout-config` given to a run of another algorithm
    /// ([`crate::simulate_runs::check_washout_flag`]).
    #[error("--washout-config is only used with --algorithm washout")]
    WashoutConfigUnused,
    /// A flag of the longitudinal controller given to a 6-DoF run
    /// ([`crate::simulate_runs::refuse_longitudinal_flags`]).
    #[error(
        "{flag} sets the longitudinal controller; on the four channels set `solver` / \
         `reference` in each channel's table of the 6-DoF configuration (--config), or run \
         --channels longitudinal"
    )]
    LongitudinalOnlyFlag {
        /// The flag, e.g. `--solver`.
        flag: &'static str,
    },
    /// A washout did not validate for a 6-DoF run ([`crate::simulate_runs::six_dof_washout`]):
    /// `washout` names it (`--washout-config w.toml`, `the default washout`), its error is the
    /// source.
    #[error("{washout}")]
    WashoutInvalid {
        /// The washout.
        washout: String,
        /// Why it did not validate.
        #[source]
        source: Box<CueingError>,
    },
    /// A channel controller of a 6-DoF MPC could not be set up
    /// ([`crate::sixdof_bench::timed_mpc`]); the channel's error is the source.
    #[error("setting up the channel MPCs")]
    ChannelSetup {
        /// What went wrong in the channel.
        #[source]
        source: Box<CueingError>,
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
    /// A cap on input files (`--max-input-bytes`) that is not a byte count
    /// ([`crate::input::parse_bytes`]).
    #[error("{}", byte_count_message(text, problem))]
    ByteCount {
        /// The text given.
        text: String,
        /// What is wrong with it.
        problem: ByteCountProblem,
    },
}

/// What is wrong with a byte count ([`CueingError::ByteCount`]).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum ByteCountProblem {
    /// It does not start with a whole number.
    NotANumber,
    /// Its unit is none of `K`/`KiB`, `M`/`MiB`, `G`/`GiB`, `T`/`TiB` (nor `B`).
    UnknownUnit(String),
    /// It is more than `u64::MAX` bytes.
    TooLarge,
    /// It is 0 (a cap must let at least one byte through).
    Zero,
}

/// The message of [`CueingError::ByteCount`].
fn byte_count_message(text: &str, problem: &ByteCountProblem) -> String {
    match problem {
        ByteCountProblem::NotANumber => format!(
            "`{text}` is not a byte count (a whole number, optionally with KiB, MiB, GiB or TiB)"
        ),
        ByteCountProblem::UnknownUnit(u) => format!(
            "unknown unit `{u}` in `{text}` (use KiB, MiB, GiB or TiB, or a number of bytes)"
        ),
        ByteCountProblem::TooLarge => {
            format!("`{text}` is too large (at most {} bytes)", u64::MAX)
        }
        ByteCountProblem::Zero => "the cap must be at least 1 byte".into(),
    }
}

/// What is wrong with a `--horizons` pair ([`CueingError::Horizons`]).
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum HorizonsFault {
    /// Not of the form `NPxNC`.
    NotAPair,
    /// Its Np is not a number.
    BadNp,
    /// Its Nc is not a number.
    BadNc,
    /// A horizon is 0.
    Zero,
    /// Nc exceeds Np.
    NcAboveNp {
        /// The prediction horizon.
        np: usize,
        /// The control horizon.
        nc: usize,
    },
}

/// The message of [`CueingError::Horizons`] (after `--horizons: `).
fn horizons_message(pair: &str, fault: &HorizonsFault) -> String {
    let (np, nc) = pair.split_once(['x', 'X']).unwrap_or((pair, ""));
    match fault {
        HorizonsFault::NotAPair => format!("`{pair}` is not of the form NPxNC"),
        HorizonsFault::BadNp => format!("bad Np `{np}` in `{pair}`"),
        HorizonsFault::BadNc => format!("bad Nc `{nc}` in `{pair}`"),
        HorizonsFault::Zero => format!("`{pair}`: a horizon must be ≥ 1"),
        HorizonsFault::NcAboveNp { np, nc } => format!(
            "`{pair}`: Nc = {nc} exceeds Np = {np} (the control horizon must not exceed the \
             prediction horizon)"
        ),
    }
}

/// The message of [`CueingError::HorizonFlags`].
fn horizon_flags_message(
    np: Option<usize>,
    nc: Option<usize>,
    (config_np, config_nc): (usize, usize),
    of: &str,
) -> String {
    for (flag, v) in [("--np", np), ("--nc", nc)] {
        if v == Some(0) {
            return format!("{flag} 0: a horizon must be ≥ 1");
        }
    }
    let (p, c) = (np.unwrap_or(config_np), nc.unwrap_or(config_nc));
    match (np, nc) {
        (Some(_), Some(_)) => format!(
            "--nc {c} exceeds --np {p}: the control horizon must not exceed the prediction horizon"
        ),
        (Some(_), None) => {
            format!("--np {p} is below the control horizon Nc = {c} of {of}: give --nc ≤ {p} too")
        }
        _ => {
            format!("--nc {c} exceeds the prediction horizon Np = {p} of {of}: give --np ≥ {c} too")
        }
    }
}

/// A number for an error message, to 12 significant digits (so that a difference of time
/// stamps reads `0.2`, not `0.19999999999999996`): plain for everyday magnitudes, scientific
/// (`1e300`) for huge or tiny ones, so that a message never holds a 300-digit number. The one
/// number format of the workspace's messages (the `mca` command's too).
///
/// ```
/// use mca_cueing::error::num;
/// assert_eq!((num(1e300), num(0.1 + 0.2), num(2.5), num(-3e-9)), ("1e300".into(), "0.3".into(), "2.5".into(), "-3e-9".into()));
/// ```
pub fn num(x: f64) -> String {
    let rounded = if x.is_finite() {
        format!("{x:.11e}").parse().unwrap_or(x)
    } else {
        x
    };
    num_exact(rounded)
}

/// Like [`num`] but with every digit (the shortest text that reads back as `x`).
pub(crate) fn num_exact(x: f64) -> String {
    let a = x.abs();
    if a.is_finite() && a != 0.0 && !(1e-3..1e7).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// An [`CueingError::InvalidConfig`] naming the field, its value and why it is invalid.
///
/// The value is shown in its `Debug` form, which for floats is the shortest round-trip text in
/// exponent notation where that is shorter (`1e300`, not 301 digits).
pub(crate) fn field_err(field: &str, value: impl std::fmt::Debug, reason: &str) -> CueingError {
    CueingError::InvalidConfig {
        field: field.to_string(),
        value: format!("{value:?}"),
        reason: reason.to_string(),
    }
}

/// `n` bytes for a message: `1048576 bytes (1.0 MiB)`.
pub fn fmt_bytes(n: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if n < 1024 {
        return format!("{n} bytes");
    }
    let mut v = n as f64 / 1024.0;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    format!("{n} bytes ({v:.1} {})", UNITS[u])
}
