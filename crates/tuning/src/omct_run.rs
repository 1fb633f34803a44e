//! The run of `mca omct` once its flags are read: the configurations of `--config`
//! ([`OmctConfigs::read`]), the washout's line ([`washout_line`]), every line measured on the
//! OMCTs of the channels tested ([`measure`]), the safety totals of each ([`Totals`]) and the
//! typed `omct.json` ([`omct_file`]).

use crate::error::TuningError;
use crate::omct::TestReport;
use crate::omct::{AlgorithmReport, Omct, OmctFile, OmctReport, OmctRun, OmctSettings, OmctTest};
use crate::omct_plan::{OmctConfigs, OmctLine};
use crate::omct_report::Measured;
use mca_cueing::platform_choice::is_six_dof_config;
use mca_cueing::sixdof::{SixDofConfig, ValidatedSixDof};
use mca_cueing::{Channel, CueingConfig, SolverKind, ValidatedConfig, WashoutConfig};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

impl OmctConfigs {
    /// The configurations of `--config` (`config`) and `--solver` for `channels`: a 6-DoF file
    /// ([`is_six_dof_config`]) configures every channel, a longitudinal one the longitudinal
    /// channel (refused when it is not tested, [`OmctConfigs::check_long_file`]); without a
    /// file, the defaults.
    ///
    /// # Errors
    /// The file's reading; a longitudinal file without the longitudinal channel.
    pub fn read(
        config: Option<&Path>,
        solver: Option<SolverKind>,
        channels: Vec<Channel>,
    ) -> Result<Self, TuningError> {
        let six_file = match config {
            Some(p) if is_six_dof_config(p)? => Some(p),
            _ => None,
        };
        let long_file = config.filter(|_| six_file.is_none());
        Self::check_long_file(long_file.is_some(), &channels)?;
        let six = match six_file {
            Some(p) => SixDofConfig::from_toml_path(p)?,
            None => SixDofConfig::default(),
        };
        let base = match (long_file, six_file) {
            (Some(p), _) => CueingConfig::read(p)?,
            (None, Some(_)) => six[Channel::Longitudinal].clone(),
            (None, None) => CueingConfig::default(),
        };
        Ok(Self::new(
            (six_file.map(Path::to_path_buf), six),
            (long_file.map(Path::to_path_buf), base),
            solver,
            channels,
        ))
    }
}

/// The washout's line: `wcfg` validated (named as `--washout-config FILE` when read from
/// `file`, else `the default washout`), on the channel loops or on the legs platform
/// `legs_six` when the configuration is `limits = "legs"`.
///
/// # Errors
/// [`TuningError::Config`]: the washout does not validate.
pub fn washout_line(
    wcfg: &WashoutConfig,
    file: Option<&Path>,
    legs_six: Option<ValidatedSixDof>,
) -> Result<OmctLine, TuningError> {
    let w = wcfg.validate().map_err(|source| TuningError::Config {
        context: match file {
            Some(p) => format!("--washout-config {}", p.display()),
            None => "the default washout".into(),
        },
        source,
    })?;
    Ok(OmctLine::washout(w, legs_six))
}

/// An algorithm measured: its line, report and wall time (s).
#[derive(Clone, Debug)]
pub struct MeasuredLine<'a> {
    /// The line.
    pub line: &'a OmctLine,
    /// Its report on every channel tested.
    pub report: OmctReport,
    /// Its wall time (s).
    pub seconds: f64,
}

impl MeasuredLine<'_> {
    /// As the text reports see it ([`crate::omct_report`]).
    pub fn measured(&self) -> Measured<'_> {
        Measured {
            label: &self.line.label,
            report: &self.report,
            seconds: self.seconds,
        }
    }
}

/// Measure every algorithm of `lines` on every channel of `omcts` (not empty, one settings):
/// its report and wall time each, and the total wall time. `progress` gets a line each time a
/// run starts (`omct: LABEL: k/N runs started`).
///
/// # Errors
/// [`TuningError::Omct`] naming the line that failed.
pub fn measure<'a>(
    omcts: &[Omct],
    lines: &'a [OmctLine],
    progress: &(dyn Fn(String) + Sync),
) -> Result<(Vec<MeasuredLine<'a>>, f64), TuningError> {
    let axes: usize = omcts.iter().map(|o| o.axes().count()).sum();
    let runs_per_line = axes * omcts.first().map_or(0, |o| o.settings().frequencies.len());
    let total = runs_per_line * lines.len();
    let started = AtomicUsize::new(0);
    let start = Instant::now();
    let mut reports = Vec::with_capacity(lines.len());
    for line in lines {
        let t0 = Instant::now();
        let on_run = || {
            let k = started.fetch_add(1, Ordering::Relaxed) + 1;
            progress(format!("omct: {}: {k}/{total} runs started", line.label));
        };
        let report = line
            .measure(omcts, on_run)
            .map_err(|source| TuningError::Omct {
                label: line.label.clone(),
                source: Box::new(source),
            })?;
        let seconds = t0.elapsed().as_secs_f64();
        reports.push(MeasuredLine {
            line,
            report,
            seconds,
        });
    }
    Ok((reports, start.elapsed().as_secs_f64()))
}

/// What the runs of one algorithm needed to stay safe, summed over its runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Totals {
    /// Samples outside the workspace limits.
    pub workspace: usize,
    /// Samples with a hexapod leg outside its stroke.
    pub legs: usize,
    /// Steps whose QP was infeasible.
    pub infeasible: usize,
    /// Steps in which the safety envelope changed the command.
    pub envelope: usize,
    /// Vehicle samples clipped or held by the plausibility guard.
    pub implausible: usize,
    /// Samples of all the runs.
    pub steps: usize,
}

impl Totals {
    /// The totals of `report`'s runs.
    pub fn of(report: &OmctReport) -> Self {
        let sum = |f: fn(&OmctRun) -> usize| report.runs.iter().map(f).sum();
        Self {
            workspace: sum(|x| x.workspace_violations),
            legs: sum(|x| x.leg_violations),
            infeasible: sum(|x| x.infeasible_steps),
            envelope: sum(|x| x.envelope_steps),
            implausible: sum(|x| x.implausible_samples),
            steps: sum(|x| x.plan.samples()),
        }
    }
}

/// What `omct.json` says besides the measurement: the command line, the washout's file and
/// configuration (`None`: not measured), the run's wall time and exit status.
#[derive(Clone, Copy, Debug)]
pub struct RunOf<'a> {
    /// The command line's arguments.
    pub command: &'a [String],
    /// `--washout-config`.
    pub washout_file: Option<&'a Path>,
    /// The washout, if measured.
    pub washout: Option<&'a WashoutConfig>,
    /// Wall time of the measurement (s).
    pub elapsed: f64,
    /// The command's exit status.
    pub exit_status: i32,
}

/// `omct.json`: the command, channels, configurations, settings (of `omct`, the first OMCT),
/// the sample time (of `first_loop`), `tests` and every algorithm's report.
pub fn omct_file<'a>(
    cf: &OmctConfigs,
    (omct, first_loop): (&'a Omct, &ValidatedConfig),
    (tests, reports): (&[OmctTest], &'a [MeasuredLine<'_>]),
    run: &RunOf<'a>,
) -> OmctFile<'a> {
    let settings: &'a OmctSettings = omct.settings();
    OmctFile {
        command: run.command,
        channels: cf.channels.iter().map(|c| c.name()).collect(),
        config_file: cf.long_file.as_ref().map(|p| p.display().to_string()),
        config: cf.longitudinal().then(|| cf.base.to_toml_string()),
        six_dof_config_file: cf.six_file.as_ref().map(|p| p.display().to_string()),
        six_dof_config: cf.six_dof_wanted().then(|| cf.six.to_toml_string()),
        washout_config_file: run.washout_file.map(|p| p.display().to_string()),
        washout_config: run.washout.map(WashoutConfig::to_toml_string),
        settings,
        dt: first_loop.dt(),
        tests: tests.iter().map(|&t| TestReport::of(t)).collect(),
        algorithms: reports
            .iter()
            .map(|m| {
                AlgorithmReport::new(&m.line.label, m.line.mpc_configs(), &m.report, m.seconds)
            })
            .collect(),
        wall_seconds: run.elapsed,
        exit_status: run.exit_status,
    }
}
