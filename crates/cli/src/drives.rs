//! Loading the drives of `mca tune --tune …` and `mca compare`: `--scenario` given several
//! times, each `builtin`, a CSV file or a directory, expanded and split by
//! [`mca_tuning::drive_set`], read within the reader's limits ([`mca_tuning::drive_load`]).

use crate::ReadArgs;
use crate::output::Input;
use anyhow::Result;
use mca_cueing::Channel;
use mca_tuning::drive_load::{self, ReadLimits};
use mca_tuning::drive_set;
pub use mca_tuning::drive_set::{Drive, DriveSpec};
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

/// [`load`] for one cueing channel ([`drive_load::load_channel`]): the drives a longitudinal
/// command reads by [`ReadArgs::load`], the reader's warnings on stderr.
pub fn load_channel(
    specs: &[DriveSpec],
    read: &ReadArgs,
    dt: f64,
    samples: Option<usize>,
    allow_expensive: bool,
    channel: Option<Channel>,
) -> Result<Vec<Drive>> {
    let limits = ReadLimits {
        max_samples: read.max_samples,
        max_gap: read.max_gap,
    };
    let by_command = &mut |spec: &str| Ok(read.load(spec, dt, allow_expensive)?);
    let warn = &mut |w| eprintln!("{w}");
    let of = (limits, dt, samples);
    Ok(drive_load::load_channel(
        specs, of, channel, by_command, warn,
    )?)
}
