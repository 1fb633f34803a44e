//! Loading the drives of a set ([`crate::drive_set`]) at a sample time, within the reader's
//! limits (`--max-samples`, `--max-gap`: [`ReadLimits`]): longitudinal drives through the
//! command's own reader of `builtin` and CSV files ([`ReadScenario`]), or 6-DoF recordings
//! projected on one cueing channel ([`load_channel`], [`load_motion`]). The reader's warnings
//! go to a callback, one line each.

use crate::drive_set::{Drive, DriveSpec, Split, push_unique};
use crate::error::TuningError;
use mca_cueing::scenario::ReadOptions;
use mca_cueing::{Channel, MotionScenario, Scenario};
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

/// A command's reader of a longitudinal drive: `builtin` or a CSV file (named as given) at the
/// sample time of the call.
pub type ReadScenario<'a> =
    dyn FnMut(&str) -> Result<Scenario, Box<dyn std::error::Error + Send + Sync>> + 'a;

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
) -> Result<MotionScenario, TuningError> {
    let opts = limits.options()?;
    let m = match path {
        None => {
            let m = MotionScenario::builtin_lap(dt)?;
            if m.len() > limits.max_samples {
                return Err(TuningError::LapTooLong {
                    dt,
                    samples: m.len(),
                    max_samples: limits.max_samples,
                });
            }
            m
        }
        Some(p) => MotionScenario::from_csv_path_with(p, dt, &opts)?,
    };
    for w in m.warnings() {
        warn(format!("warning: scenario {}: {w}", m.name()));
    }
    Ok(m)
}

/// Load the drives `specs` at `dt` (`samples`: only the first N samples of each, N ≥ 2), each
/// name once ([`push_unique`]). Without a `channel`, longitudinal drives through `read`; with
/// one, 6-DoF recordings ([`load_motion`]) projected on the channel
/// ([`MotionScenario::channel`]; a longitudinal recording projected on the longitudinal
/// channel is bit for bit what the longitudinal reader gives), `builtin` through `read`.
/// `builtin-lap` is the 85 s lap either way: without a channel, its longitudinal channel.
///
/// # Errors
/// [`TuningError::SamplesFlag`]; a drive that does not read ([`TuningError::Drive`] naming
/// it); a truncation or projection that fails; two drives of one name.
pub fn load_channel(
    specs: &[DriveSpec],
    (limits, dt, samples): (ReadLimits, f64, Option<usize>),
    channel: Option<Channel>,
    read: &mut ReadScenario<'_>,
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
        let s = if let Some(channel) = channel.or(lap.then_some(Channel::Longitudinal)) {
            let m = match (&d.path, d.split) {
                (None, Split::Builtin) => {
                    MotionScenario::from_longitudinal(&read("builtin").map_err(named)?)
                }
                (path, _) => load_motion(limits, path.as_deref(), dt, warn)
                    .map_err(|e| named(Box::new(e)))?,
            };
            let m = match samples {
                Some(n) => m.truncated(n)?,
                None => m,
            };
            m.channel(channel)?
        } else {
            let s = read(&spec).map_err(named)?;
            match samples {
                Some(n) => s.truncated(n)?,
                None => s,
            }
        };
        let drive = Drive {
            scenario: s,
            path: d.path.clone(),
            split: d.split,
        };
        push_unique(&mut out, drive, &spec)?;
    }
    Ok(out)
}
