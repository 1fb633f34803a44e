//! The drive of a run, named as on the command line (`--scenario`): `builtin` (the built-in
//! 35 s longitudinal drive), `builtin-lap` (the built-in 85 s 6-DoF lap) or a CSV recording.
//!
//! Every drive is read as a [`Recording`]; a command that runs one channel projects it
//! ([`Recording::channel`]).
//!
//! Reading is in two steps so that a caller can check the memory reading may take before
//! anything is allocated: [`DriveRead::new`] checks the reader's options and the built-in
//! drives' lengths against `--max-samples` and says what reading may hold ([`ReadBound`]);
//! [`DriveRead::read`] then reads.

use crate::error::CueingError;
use crate::recording::lap::check_lap_samples;
use crate::recording::{ColumnSet, ReadOptions, Recording, check_builtin_samples};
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

/// The reading of a drive, checked and not yet read: the built-in drive, the lap or a CSV
/// recording, each a [`Recording`] (a caller that runs one channel projects it,
/// [`Recording::channel`]).
#[derive(Clone, Debug)]
pub struct DriveRead {
    source: DriveSource,
    dt: f64,
    opts: ReadOptions,
    bound: ReadBound,
}

impl DriveRead {
    /// Check the built-in drives' lengths at `dt` against `opts.max_samples` before they are
    /// built — the lap's ([`CueingError::LapSamples`]; no other option applies to it) — or
    /// `opts` ([`CueingError::InvalidReadOption`]) and, for `builtin`, its length
    /// ([`CueingError::BuiltinSamples`]).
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

    /// The same reading with CSV recordings read with `columns` ([`ReadOptions::columns`]).
    pub fn with_columns(mut self, columns: ColumnSet) -> Self {
        self.opts = self.opts.with_columns(columns);
        self
    }

    /// What reading may hold.
    pub fn bound(&self) -> ReadBound {
        self.bound
    }

    /// The source.
    pub fn source(&self) -> &DriveSource {
        &self.source
    }

    /// Read the drive (a CSV recording with the options' column set,
    /// [`ReadOptions::columns`]).
    pub fn read(&self) -> Result<Recording, CueingError> {
        match &self.source {
            DriveSource::Builtin => Recording::builtin(self.dt),
            DriveSource::BuiltinLap => Recording::builtin_lap(self.dt),
            DriveSource::Recording(p) => Recording::from_csv_path_with(p, self.dt, &self.opts),
        }
    }
}

/// `s`, or its first `samples` (`--samples`; [`Recording::truncated`]).
pub fn keep(s: Recording, samples: Option<usize>) -> Result<Recording, CueingError> {
    match samples {
        Some(n) => s.truncated(n),
        None => Ok(s),
    }
}
