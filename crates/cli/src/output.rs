//! The output directories of the commands ([`mca_output`]), with `anyhow` results where a
//! caller returns them as they are.

use anyhow::Result;
pub use mca_output::*;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// [`mca_output::install_interrupt`].
pub fn install_interrupt(mode: OnInterrupt) -> Result<Arc<AtomicBool>> {
    Ok(mca_output::install_interrupt(mode)?)
}

/// [`mca_output::check_resumable`].
pub fn check_resumable(
    out: &Path,
    names: &[&str],
    inputs: &[Input<'_>],
    force: bool,
    resume: bool,
) -> Result<()> {
    Ok(mca_output::check_resumable(
        out, names, inputs, force, resume,
    )?)
}

/// [`mca_output::create_writable`].
pub fn create_writable(out: &Path) -> Result<bool> {
    Ok(mca_output::create_writable(out)?)
}

/// [`mca_output::resumable_refusal`].
pub fn resumable_refusal(out: &Path, old: &[String]) -> anyhow::Error {
    mca_output::resumable_refusal(out, old).into()
}

/// [`mca_output::write_atomic`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(mca_output::write_atomic(path, bytes)?)
}

/// [`mca_output::render_atomic`] of a renderer with any error.
pub fn render_atomic<E: Into<anyhow::Error>>(
    path: &Path,
    f: impl FnOnce(&Path) -> std::result::Result<(), E>,
) -> Result<()> {
    mca_output::render_atomic(path, |p| f(p).map_err(Into::into))
}
