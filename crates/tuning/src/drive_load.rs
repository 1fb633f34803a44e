//! Loading the drives of a set ([`crate::drive_set`]) at a sample time, within the reader's
//! limits (`--max-samples`, `--max-gap`: [`ReadLimits`]): recordings read by the command's own
//! reader of `builtin` and CSV files ([`ReadRecording`]) or by [`load_motion`], projected on one
//! cueing channel ([`load_channel`]). The reader's warnings go to a callback, one line each.

use crate::drive_set::{Drive, DriveSpec, Split, push_unique};
use crate::error::TuningError;
use mca_cueing::recording::ReadOptions;
use mca_cueing::{Channel, Recording};
use std::path::Path;

/// The limits of the scenario readers: `--max-samples` and `--max-gap`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReadLimits {
    /// Largest scenario length after resampling (samples).
    pub max_samples: usize,
    /// Largest gap between two rows of a CSV recording (s).
    pub max_gap: f64,
}

impl ReadLimits {
    /// The readers' options of these limits, validated.
    ///
    /// # Errors
    /// [`mca_cueing::CueingError::InvalidReadOption`] naming the option.
    pub fn options(&self) -> Result<ReadOptions, TuningError> {
        let opts = ReadOptions::default()
            .with_max_samples(self.max_samples)
            .with_max_gap(self.max_gap);
        opts.validate()?;
        Ok(opts)
    }
}

/// A command's reader of a drive: `builtin` or a CSV file (named as given) at the sample time of
/// the call.
pub type ReadRecording<'a> =
    dyn FnMut(&str) -> Result<Recording, Box<dyn std::error::Error + Send + Sync>> + 'a;

/// Read a 6-DoF recording (`None`: the built-in lap) at `dt` within `limits`, its warnings
/// through `warn` (`warning: scenario NAME: …`).
///
/// # Errors
/// The limits' and the reader's; [`TuningError::LapTooLong`] above `--max-samples`.
pub fn load_motion(
    limits: ReadLimits,
    path: Option<&Path>,
    dt: f64,
    warn: &mut dyn FnMut(String),
) -> Result<Recording, TuningError> {
    let opts = limits.options()?;
    let m = match path {
        None => {
            let m = Recording::builtin_lap(dt)?;
            if m.len() > limits.max_samples {
                return Err(TuningError::LapTooLong {
                    dt,
                    samples: m.len(),
                    max_samples: limits.max_samples,
                });
            }
            m
        }
        Some(p) => Recording::from_csv_path_with(p, dt, &opts)?,
    };
    for w in m.warnings() {
        warn(format!("warning: scenario {}: {w}", m.name()));
    }
    Ok(m)
}

/// Load the drives `specs` at `dt` (`samples`: only the first N samples of each, N ≥ 2), each
/// name once ([`push_unique`]), projected on `channel` (`None`: the longitudinal one,
/// [`Recording::channel`]). Without a `channel`, every drive through `read` but `builtin-lap`;
/// with one, 6-DoF recordings ([`load_motion`]), `builtin` through `read`. `builtin-lap` is the
/// 85 s lap either way ([`load_motion`]).
///
/// # Errors
/// [`TuningError::SamplesFlag`]; a drive that does not read ([`TuningError::Drive`] naming
/// it); a truncation or projection that fails; two drives of one name.
pub fn load_channel(
    specs: &[DriveSpec],
    (limits, dt, samples): (ReadLimits, f64, Option<usize>),
    channel: Option<Channel>,
    read: &mut ReadRecording<'_>,
    warn: &mut dyn FnMut(String),
) -> Result<Vec<Drive>, TuningError> {
    let mut out: Vec<Drive> = Vec::with_capacity(specs.len());
    if samples.is_some_and(|n| n < 2) {
        return Err(TuningError::SamplesFlag);
    }
    for d in specs {
        let spec = d
            .path
            .as_ref()
            .map_or_else(|| d.split.as_str().to_string(), |p| p.display().to_string());
        let named = |source: Box<dyn std::error::Error + Send + Sync>| TuningError::Drive {
            spec: spec.clone(),
            source,
        };
        let lap = d.path.is_none() && d.split == Split::BuiltinLap;
        let m = match (&d.path, d.split) {
            (None, Split::Builtin) => read("builtin").map_err(named)?,
            (path, _) if channel.is_some() || lap => {
                load_motion(limits, path.as_deref(), dt, warn).map_err(|e| named(Box::new(e)))?
            }
            _ => read(&spec).map_err(named)?,
        };
        let m = match samples {
            Some(n) => m.truncated(n)?,
            None => m,
        };
        let drive = Drive {
            scenario: m.channel(channel.unwrap_or(Channel::Longitudinal))?,
            path: d.path.clone(),
            split: d.split,
        };
        push_unique(&mut out, drive, &spec)?;
    }
    Ok(out)
}
