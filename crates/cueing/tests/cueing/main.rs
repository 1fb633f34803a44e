//! The integration tests of `mca-cueing`, one test binary (one link of the dependency
//! tree) with a module per subject; run one with `cargo test -p mca-cueing --test cueing <module>::`.

// The per-thread counting allocator (tests run on parallel threads), for the modules that check
// that a hot loop allocates nothing (`mca_test_support::alloc`).
#[global_allocator]
static ALLOCATOR: mca_test_support::alloc::CountingAllocator =
    mca_test_support::alloc::CountingAllocator;

mod actuators;
mod bench;
mod cli_inputs;
mod config;
mod config_errors;
mod config_keys;
mod drive;
mod drives6;
mod envelope;
mod fuzz_readers;
mod infeasible;
mod input;
mod lap;
mod leg_envelope;
mod legs;
mod longitudinal_recording;
mod metrics;
mod motion;
mod motion_reader;
mod observe;
mod one_platform;
mod pitch_target;
mod plant;
mod platform_choice;
mod platforms;
mod predictors;
mod presets;
mod prior_alloc;
mod reader_limits;
mod report;
mod simulate_runs;
mod sixdof;
mod sixdof_bench;
mod status;
mod tilt;
mod washout;
mod washout_prior;
mod workspace;

use mca_cueing::recording::{ColumnSet, ReadOptions};
use mca_cueing::{Channel, ChannelDrive, CueingError, Recording};

/// `text` read with `opts` as a longitudinal command reads a file without lateral, vertical or
/// yaw columns (the longitudinal columns only, [`ColumnSet::Longitudinal`]), on the
/// longitudinal channel.
pub(crate) fn longitudinal(
    text: &str,
    dt: f64,
    name: &str,
    opts: &ReadOptions,
) -> Result<ChannelDrive, CueingError> {
    let opts = opts.with_columns(ColumnSet::Longitudinal);
    Recording::from_csv_str_with(text, dt, name, &opts)?.channel(Channel::Longitudinal)
}

/// [`longitudinal`] of a file.
pub(crate) fn longitudinal_file(
    path: impl AsRef<std::path::Path>,
    dt: f64,
    opts: &ReadOptions,
) -> Result<ChannelDrive, CueingError> {
    let opts = opts.with_columns(ColumnSet::Longitudinal);
    Recording::from_csv_path_with(path, dt, &opts)?.channel(Channel::Longitudinal)
}
