//! The drive of a run, named as on the command line (`--scenario`): `builtin` (the built-in
//! 35 s longitudinal drive), `builtin-lap` (the built-in 85 s 6-DoF lap) or a CSV recording.
//!
//! Reading is in two steps so that a caller can check the memory reading may take before
//! anything is allocated: [`LongitudinalRead::new`] / [`SixDofRead::new`] check the reader's
//! options and the built-in drives' lengths against `--max-samples` and say what reading may
//! hold ([`ReadBound`]); `read` then reads.

use crate::error::CueingError;
use crate::lap::check_lap_samples;
use crate::scenario::{ReadOptions, check_builtin_samples};
use crate::{Channel, MotionScenario, Scenario};
use std::path::{Path, PathBuf};

/// Where a drive comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DriveSource {
    /// `builtin`: the built-in 35 s longitudinal drive.
    Builtin,
    /// `builtin-lap`: the built-in 85 s 6-DoF lap.
    BuiltinLap,
    /// A CSV recording.
    Recording(PathBuf),
}

impl DriveSource {
    /// The source `spec` names (`builtin`, `builtin-lap`, else a file).
    pub fn parse(spec: &str) -> Self {
        match spec {
            "builtin" => Self::Builtin,
            "builtin-lap" => Self::BuiltinLap,
            path => Self::Recording(PathBuf::from(path)),
        }
    }

    /// The recording's file, if the source is one (an input an output may not overwrite).
    pub fn path(&self) -> Option<&Path> {
        match self {
            Self::Recording(p) => Some(p),
            _ => None,
        }
    }
}

/// What reading a drive may hold, known before it is read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReadBound {
    /// The built-in longitudinal drive: `samples` at `dt`.
    Builtin {
        /// The sample time (s).
        dt: f64,
        /// Its samples at `dt`.
        samples: usize,
    },
    /// The built-in lap: `samples` at `dt`.
    BuiltinLap {
        /// The sample time (s).
        dt: f64,
        /// Its samples at `dt`.
        samples: usize,
    },
    /// A recording, bounded only by `--max-samples`.
    Recording {
        /// `--max-samples`.
        max_samples: usize,
    },
}

impl ReadBound {
    /// The most samples reading may hold.
    pub fn samples(&self) -> usize {
        match *self {
            Self::Builtin { samples, .. } | Self::BuiltinLap { samples, .. } => samples,
            Self::Recording { max_samples } => max_samples,
        }
    }
}

/// Refuse `--samples` below 2 (a run needs two samples).
pub fn check_keep(samples: Option<usize>) -> Result<(), CueingError> {
    match samples {
        Some(n) if n < 2 => Err(CueingError::KeepSamples { samples: n }),
        _ => Ok(()),
    }
}

/// The reading of a longitudinal drive (of a 6-DoF recording or the lap, its longitudinal
/// channel), checked and not yet read.
#[derive(Clone, Debug)]
pub struct LongitudinalRead {
    source: DriveSource,
    dt: f64,
    opts: ReadOptions,
    bound: Option<ReadBound>,
}

impl LongitudinalRead {
    /// Check `opts` and, for `builtin`, its length at `dt` against `opts.max_samples`
    /// ([`CueingError::BuiltinSamples`]).
    pub fn new(source: DriveSource, dt: f64, opts: ReadOptions) -> Result<Self, CueingError> {
        opts.validate()?;
        let bound = match &source {
            DriveSource::Builtin => Some(ReadBound::Builtin {
                dt,
                samples: check_builtin_samples(dt, opts.max_samples)?,
            }),
            // The lap is built, then measured.
            DriveSource::BuiltinLap => None,
            DriveSource::Recording(_) => Some(ReadBound::Recording {
                max_samples: opts.max_samples,
            }),
        };
        Ok(Self {
            source,
            dt,
            opts,
            bound,
        })
    }

    /// What reading may hold (`None` for the lap, measured once built).
    pub fn bound(&self) -> Option<ReadBound> {
        self.bound
    }

    /// The source.
    pub fn source(&self) -> &DriveSource {
        &self.source
    }

    /// Read the drive: a recording with `six_dof` columns (lateral, vertical or yaw) by the
    /// 6-DoF reader, its longitudinal channel; the lap's longitudinal channel, refused
    /// ([`CueingError::LapChannelSamples`]) above `--max-samples`.
    pub fn read(&self, six_dof: bool) -> Result<Scenario, CueingError> {
        let dt = self.dt;
        match &self.source {
            DriveSource::Builtin => Scenario::builtin(dt),
            DriveSource::BuiltinLap => {
                let m = MotionScenario::builtin_lap(dt)?;
                if m.len() > self.opts.max_samples {
                    return Err(CueingError::LapChannelSamples {
                        dt,
                        samples: m.len(),
                        max_samples: self.opts.max_samples,
                    });
                }
                m.channel(Channel::Longitudinal)
            }
            DriveSource::Recording(p) if six_dof => {
                MotionScenario::from_csv_path_with(p, dt, &self.opts)?
                    .channel(Channel::Longitudinal)
            }
            DriveSource::Recording(p) => Scenario::from_csv_path_with(p, dt, &self.opts),
        }
    }
}

/// The reading of a 6-DoF drive, checked and not yet read: the lap, a recording, or the
/// built-in longitudinal drive (the other axes at rest).
#[derive(Clone, Debug)]
pub struct SixDofRead {
    source: DriveSource,
    dt: f64,
    opts: ReadOptions,
    bound: ReadBound,
}

impl SixDofRead {
    /// Check the lap's length at `dt` ([`CueingError::LapSamples`]), or `opts` and, for
    /// `builtin`, its length ([`CueingError::BuiltinSamples`]).
    pub fn new(source: DriveSource, dt: f64, opts: ReadOptions) -> Result<Self, CueingError> {
        let max_samples = opts.max_samples;
        let bound = match &source {
            DriveSource::BuiltinLap => ReadBound::BuiltinLap {
                dt,
                samples: check_lap_samples(dt, max_samples)?,
            },
            DriveSource::Builtin => {
                opts.validate()?;
                let samples = check_builtin_samples(dt, max_samples)?;
                ReadBound::Builtin { dt, samples }
            }
            DriveSource::Recording(_) => {
                opts.validate()?;
                ReadBound::Recording { max_samples }
            }
        };
        Ok(Self {
            source,
            dt,
            opts,
            bound,
        })
    }

    /// What reading may hold.
    pub fn bound(&self) -> ReadBound {
        self.bound
    }

    /// Read the drive.
    pub fn read(&self) -> Result<MotionScenario, CueingError> {
        match &self.source {
            DriveSource::Builtin => Ok(MotionScenario::from_longitudinal(&Scenario::builtin(
                self.dt,
            )?)),
            DriveSource::BuiltinLap => MotionScenario::builtin_lap(self.dt),
            DriveSource::Recording(p) => MotionScenario::from_csv_path_with(p, self.dt, &self.opts),
        }
    }
}

/// `s`, or its first `samples` (`--samples`; [`Scenario::truncated`]).
pub fn keep(s: Scenario, samples: Option<usize>) -> Result<Scenario, CueingError> {
    match samples {
        Some(n) => s.truncated(n),
        None => Ok(s),
    }
}

/// `s`, or its first `samples` (`--samples`; [`MotionScenario::truncated`]).
pub fn keep_motion(
    s: MotionScenario,
    samples: Option<usize>,
) -> Result<MotionScenario, CueingError> {
    match samples {
        Some(n) => s.truncated(n),
        None => Ok(s),
    }
}
