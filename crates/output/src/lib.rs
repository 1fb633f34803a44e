//! What an `mca` command writes around its work: output directories that never overwrite
//! results or inputs, files staged until everything succeeded, clean-up on an error and on
//! Ctrl-C, and progress of long work on stderr ([`progress`]).
//!
//! * [`prepare`] refuses an output directory that holds an input of the command (`--scenario`,
//!   `--config`, …) or, without `--force`, any of the files the command writes; it creates the
//!   directory and checks that it is writable *before* any simulation runs.
//! * [`Staging`] (simulate, compare, export-qp, omct) writes into
//!   `DIR/.mca-partial-<pid>/` and moves the files into `DIR` only when all of them were
//!   written; with `--force` the command's earlier results in `DIR` — every file it can write,
//!   also those this run does not (the SVGs `simulate --channels all --no-plots` skips) — are
//!   replaced as a whole ([`Staging::commit`]), a user's other files are kept. On an error
//!   (drop) or a Ctrl-C the staging directory is removed, and so is `DIR` if this command
//!   created it and it is still empty.
//! * [`write_atomic`] (tune, study) writes one file through a temporary name and a rename; these
//!   commands keep a ledger in `DIR` to resume from, so `--force` removes their earlier results
//!   at the first write instead of staging.
//! * [`install_interrupt`]: the handler of SIGINT (Ctrl-C), SIGTERM and SIGHUP alike (`ctrlc`'s
//!   `termination` feature). Every staging directory and temporary file is registered while it
//!   exists, and the handler removes them before the process exits (status [`INTERRUPTED`] for
//!   all three signals); a move into place in progress is finished first, so `DIR` never holds
//!   a half-moved result set. The budget guard (`mca_tuning::budget`) stops a command the same
//!   way ([`stop_as_interrupted`], [`remove_partial_and_exit`]), with the status it is given
//!   (`mca`: 1).
//!
//! ```no_run
//! # fn main() -> Result<(), mca_output::OutputError> {
//! let out = std::path::Path::new("results");
//! let mut st = mca_output::prepare(out, &["a.csv"], &[("--scenario", "drive.csv".as_ref())], false)?;
//! std::fs::write(st.path("a.csv"), "t,x\n").map_err(|source| mca_output::OutputError::Write {
//!     path: out.join("a.csv"),
//!     source,
//! })?;
//! st.commit()?; // results/a.csv appears now, not before
//! # Ok(())
//! # }
//! ```

mod check;
mod error;
mod interrupt;
pub mod progress;
mod staging;

pub use check::{
    Input, check, check_inputs_outside, check_resumable, create_writable, existing, list,
    resumable_refusal,
};
pub use error::OutputError;
pub use interrupt::{
    INTERRUPTED, OnInterrupt, install_interrupt, remove_partial_and_exit, stop_as_interrupted,
};
pub use staging::{Staging, prepare, render_atomic, write_atomic};
