//! Loading the drives of `mca tune --tune …` and `mca compare`: `--scenario` given several
//! times, each `builtin`, a CSV file or a directory, expanded and split by
//! [`mca_tuning::drive_set`], read within the reader's limits.

use crate::ReadArgs;
use crate::output::Input;
use anyhow::{Context, Result, bail};
use mca_cueing::scenario::ReadOptions;
use mca_cueing::{Channel, MotionScenario};
use mca_tuning::drive_set;
pub use mca_tuning::drive_set::{Drive, DriveSpec, Split};
use std::path::Path;

/// Expand `--scenario` values ([`drive_set::expand_scenarios`]), an error naming the flag.
pub fn expand(specs: &[String]) -> Result<Vec<DriveSpec>> {
    Ok(drive_set::expand_scenarios(specs)?)
}

/// The inputs among `specs` (for the output-directory check): the files and the directories
/// named.
pub fn inputs<'a>(specs: &'a [String]) -> Vec<Input<'a>> {
    specs
        .iter()
        .filter(|s| !drive_set::is_builtin(s))
        .map(|s| ("--scenario", Path::new(s.as_str())))
        .collect()
}

/// Load the drives at `dt` (each bounded by `--max-samples`; `samples` keeps only the first N
/// samples of each). Two drives with the same name are an error (results are keyed by name).
pub fn load(
    specs: &[DriveSpec],
    read: &ReadArgs,
    dt: f64,
    samples: Option<usize>,
    allow_expensive: bool,
) -> Result<Vec<Drive>> {
    load_channel(specs, read, dt, samples, allow_expensive, None)
}

/// [`load`] for one cueing channel: without a channel, longitudinal recordings as [`load`]
/// does; with one, 6-DoF recordings projected on the channel ([`MotionScenario::channel`]; a
/// longitudinal recording projected on the longitudinal channel is bit for bit what the
/// longitudinal reader gives). `builtin` is the built-in 35 s drive and `builtin-lap` the 85 s
/// lap ([`MotionScenario::builtin_lap`]) either way: without a channel, the lap's longitudinal
/// channel.
pub fn load_channel(
    specs: &[DriveSpec],
    read: &ReadArgs,
    dt: f64,
    samples: Option<usize>,
    allow_expensive: bool,
    channel: Option<Channel>,
) -> Result<Vec<Drive>> {
    let mut out: Vec<Drive> = Vec::with_capacity(specs.len());
    if samples.is_some_and(|n| n < 2) {
        bail!("--samples must be ≥ 2");
    }
    for d in specs {
        let spec = d
            .path
            .as_ref()
            .map_or_else(|| d.split.as_str().to_string(), |p| p.display().to_string());
        let lap = d.path.is_none() && d.split == Split::BuiltinLap;
        let s = if let Some(channel) = channel.or(lap.then_some(Channel::Longitudinal)) {
            let m = match (&d.path, d.split) {
                (None, Split::Builtin) => MotionScenario::from_longitudinal(
                    &read
                        .load("builtin", dt, allow_expensive)
                        .with_context(|| format!("drive {spec}"))?,
                ),
                (path, _) => load_motion(read, path.as_deref(), dt)
                    .with_context(|| format!("drive {spec}"))?,
            };
            let m = match samples {
                Some(n) => m.truncated(n)?,
                None => m,
            };
            m.channel(channel)?
        } else {
            let s = read
                .load(&spec, dt, allow_expensive)
                .with_context(|| format!("drive {spec}"))?;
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
        drive_set::push_unique(&mut out, drive, &spec)?;
    }
    Ok(out)
}

/// Read a 6-DoF recording (`None`: the built-in lap) within `--max-samples` / `--max-gap`,
/// printing the reader's warnings on stderr.
pub fn load_motion(read: &ReadArgs, path: Option<&Path>, dt: f64) -> Result<MotionScenario> {
    let opts = ReadOptions::default()
        .with_max_samples(read.max_samples)
        .with_max_gap(read.max_gap);
    opts.validate()?;
    let m = match path {
        None => {
            let m = MotionScenario::builtin_lap(dt)?;
            if m.len() > read.max_samples {
                bail!(
                    "the built-in lap at dt = {dt} s has {} samples, more than --max-samples = {}",
                    m.len(),
                    read.max_samples
                );
            }
            m
        }
        Some(p) => MotionScenario::from_csv_path_with(p, dt, &opts)?,
    };
    for w in m.warnings() {
        eprintln!("warning: scenario {}: {w}", m.name());
    }
    Ok(m)
}
