//! The typed run report: what `mca simulate` writes to `metrics.json` ([`RunReport`], one
//! schema for a single-channel run and a 6-DoF run), and the parts another report shares with
//! it ([`PoseChecks`], [`StepTiming`], [`ChannelReport`]).
//!
//! Each is a `serde::Serialize` view over the run and its configuration (nothing is copied
//! but the few numbers a report derives); `serde_json::to_string_pretty` writes it.

use crate::config::ValidatedWashout;
use crate::sixdof::{SixDofConfig, SixDofRun, ValidatedSixDof};
use crate::trajectory::Trajectory;
use crate::{
    AlgorithmKind, Channel, ChannelDrive, CueingConfig, Metrics, Recording, Simulation,
    ValidatedConfig, WashoutConfig,
};
use serde::Serialize;
use std::collections::BTreeMap;

/// Median, 90th, 99th percentile (nearest rank) and maximum of a set of timings (µs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepTiming {
    /// Median (the mean of the two middle values of an even count).
    pub median: f64,
    /// 90th percentile (nearest rank).
    pub p90: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

impl StepTiming {
    /// Of `samples` (all zeros for none).
    pub fn of(samples: &[f64]) -> Self {
        let mut s = samples.to_vec();
        s.sort_by(f64::total_cmp);
        Self {
            median: crate::metrics::TimingStats::from_samples(&s).median,
            p90: percentile(&s, 0.90),
            p99: percentile(&s, 0.99),
            max: s.last().copied().unwrap_or(0.0),
        }
    }
}

/// Nearest-rank percentile `p` (0–1) of sorted samples (0 for none).
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let n = sorted.len();
    let rank = ((p * n as f64).ceil() as usize).clamp(1, n);
    sorted[rank - 1]
}

/// The channel-frame names of a channel's translation and rotation (`None`: the half the
/// channel does not have).
pub fn axis_names(c: Channel) -> (Option<&'static str>, Option<&'static str>) {
    match c {
        Channel::Longitudinal => (Some("x"), Some("theta")),
        Channel::Lateral => (Some("y"), Some("-phi")),
        Channel::Vertical => (Some("z"), None),
        Channel::Yaw => (None, Some("psi")),
    }
}

/// One channel of a run: its controller's settings, its axes and its metrics.
#[derive(Clone, Debug, Serialize)]
pub struct ChannelReport<'a> {
    /// Prediction horizon.
    pub np: usize,
    /// Control horizon.
    pub nc: usize,
    /// QP solver.
    pub solver: &'static str,
    /// Reference mode.
    pub reference: &'static str,
    /// The name of its translation ([`axis_names`]).
    pub translation: Option<&'static str>,
    /// The name of its rotation.
    pub rotation: Option<&'static str>,
    /// The channel's metrics.
    pub metrics: &'a Metrics,
}

impl<'a> ChannelReport<'a> {
    /// The report of a channel run with `cfg` (its channel's axes) that gave `metrics`.
    pub fn of(cfg: &ValidatedConfig, metrics: &'a Metrics) -> Self {
        let (translation, rotation) = axis_names(cfg.channel());
        Self {
            np: cfg.np(),
            nc: cfg.nc(),
            solver: cfg.solver().as_str(),
            reference: cfg.reference().as_str(),
            translation,
            rotation,
            metrics,
        }
    }
}

/// The per-channel reports of `run` with `cfg`, keyed by the channel's name.
pub fn channel_reports<'a>(
    cfg: &ValidatedSixDof,
    run: &'a SixDofRun,
) -> BTreeMap<&'static str, ChannelReport<'a>> {
    Channel::ALL
        .iter()
        .map(|&c| (c.name(), ChannelReport::of(cfg.channel(c), run.metrics(c))))
        .collect()
}

/// The pose checks of a run (through the hexapod's inverse kinematics and the position box): in
/// `metrics.json` and, per algorithm, in `compare6.json`. A 6-DoF run checks the pose after
/// each step; a single-channel run the pose of each row of its trajectory (`t_0` neutral to
/// `t_{N-1}`: [`crate::trajectory::HexapodCheck`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PoseChecks {
    /// Steps with a leg outside its stroke or beyond its speed or acceleration limit.
    pub leg_violations: usize,
    /// Steps with a position outside its channel's limit.
    pub cartesian_violations: usize,
    /// Shortest and longest leg over the run (m).
    pub leg_range_m: [f64; 2],
}

impl PoseChecks {
    /// Of `run`.
    pub fn of(run: &SixDofRun) -> Self {
        Self {
            leg_violations: run.leg_violations,
            cartesian_violations: run.cartesian_violations,
            leg_range_m: [run.leg_range.0, run.leg_range.1],
        }
    }

    /// Of a single-channel run's trajectory (its hexapod and position box checks; 0 for a
    /// check not run).
    pub fn of_trajectory(t: &Trajectory) -> Self {
        let h = t.hexapod.clone().unwrap_or_default();
        Self {
            leg_violations: h.violations,
            cartesian_violations: t.position_box.map_or(0, |b| b.violations),
            leg_range_m: [h.min_leg, h.max_leg],
        }
    }
}

/// The order of [`RunReport::position_box`].
pub const POSE_AXES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// The configuration of a run in its [`RunReport`]: serialized as the configuration file
/// itself (untagged), a [`CueingConfig`] for a single-channel run, a [`SixDofConfig`] for a
/// 6-DoF run; the report's `channels` tell which (one channel or four).
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum RunConfig<'a> {
    /// A single-channel run's configuration.
    OneChannel(&'a CueingConfig),
    /// A 6-DoF run's configuration.
    SixDof(Box<SixDofConfig>),
}

/// The `metrics.json` of one run (`mca simulate`, a single-channel run or a 6-DoF run: the
/// platform with the channels it cues).
#[derive(Clone, Debug, Serialize)]
pub struct RunReport<'a> {
    /// The algorithm: `mpc` or `washout`.
    pub algorithm: &'static str,
    /// The run's name (the algorithm and its settings).
    pub name: &'a str,
    /// The drive's name.
    pub scenario: &'a str,
    /// Its number of samples.
    pub samples: usize,
    /// Sample time (s).
    pub dt: f64,
    /// The controllers' set-up time (ms).
    pub setup_ms: f64,
    /// The channels the run cues, by name (a single-channel run: its one channel).
    pub channels: BTreeMap<&'static str, ChannelReport<'a>>,
    /// The pose checks.
    #[serde(flatten)]
    pub pose: PoseChecks,
    /// The pose checks' violations and the channels' workspace violations: 0 for a safe run
    /// ([`SixDofRun::violations`]).
    pub violations: usize,
    /// The actuators' stroke: shortest and longest leg (m).
    pub leg_stroke_m: [f64; 2],
    /// The position box's half widths, in the order of `position_box_axes` (a single-channel
    /// run: its translation and rotation limits on its axes, 0 elsewhere).
    pub position_box: [f64; 6],
    /// [`POSE_AXES`].
    pub position_box_axes: [&'static str; 6],
    /// The wall-clock time of each step (µs): the whole 6-DoF step of a 6-DoF run, the
    /// channel's step of a single-channel run.
    pub step_us: StepTiming,
    /// What reading the drive noted.
    pub scenario_warnings: &'a [String],
    /// The washout's configuration (`None` for the MPC).
    pub washout: Option<&'a WashoutConfig>,
    /// The configuration run.
    pub config: RunConfig<'a>,
}

impl<'a> RunReport<'a> {
    /// The report of the single-channel run `sim` of `algorithm` with `cfg` (and the washout's
    /// `washout`) over `scenario`.
    pub fn one_channel(
        algorithm: AlgorithmKind,
        cfg: &'a ValidatedConfig,
        washout: Option<&'a ValidatedWashout>,
        scenario: &'a ChannelDrive,
        sim: &'a Simulation,
    ) -> Self {
        let channel = ChannelReport::of(cfg, &sim.metrics);
        let t = &sim.trajectory;
        let pose = PoseChecks::of_trajectory(t);
        let h = t.hexapod.clone().unwrap_or_default();
        Self {
            algorithm: algorithm.as_str(),
            name: &sim.metrics.algorithm,
            scenario: scenario.name(),
            samples: scenario.len(),
            dt: cfg.dt(),
            setup_ms: sim.setup_ms,
            channels: BTreeMap::from([(cfg.channel().name(), channel)]),
            pose,
            violations: pose.leg_violations
                + pose.cartesian_violations
                + sim.metrics.workspace_violations,
            leg_stroke_m: [h.leg_min_allowed, h.leg_max_allowed],
            position_box: t.position_box.map_or([0.0; 6], |b| b.half_widths),
            position_box_axes: POSE_AXES,
            step_us: StepTiming::of(&t.step_us),
            scenario_warnings: scenario.warnings(),
            washout: washout.map(ValidatedWashout::config),
            config: RunConfig::OneChannel(cfg.config()),
        }
    }

    /// The report of the 6-DoF run `run` (set up in `setup_ms`), of `algorithm` with `cfg` (and
    /// the washout's `washout`) over `scenario`.
    pub fn six_dof(
        algorithm: AlgorithmKind,
        cfg: &'a ValidatedSixDof,
        washout: Option<&'a WashoutConfig>,
        scenario: &'a Recording,
        run: &'a SixDofRun,
        setup_ms: f64,
    ) -> Self {
        let act = cfg.geometry().actuators();
        Self {
            algorithm: algorithm.as_str(),
            name: &run.algorithm,
            scenario: scenario.name(),
            samples: scenario.len(),
            dt: cfg.dt(),
            setup_ms,
            channels: channel_reports(cfg, run),
            pose: PoseChecks::of(run),
            violations: run.violations(),
            leg_stroke_m: [act.min_length, act.max_length],
            position_box: *cfg.half_widths(),
            position_box_axes: POSE_AXES,
            step_us: StepTiming::of(&run.step_us),
            scenario_warnings: scenario.warnings(),
            washout,
            config: RunConfig::SixDof(Box::new(cfg.config())),
        }
    }
}
