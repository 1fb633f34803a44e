//! The up-front cost check of every command: the estimate of `mca_tuning::cost` (memory and
//! time from each controller's QP, the samples after resampling, the outputs, populations and
//! iterations; formulas and calibration in docs/cli.md, "Safety of the work itself"), printed
//! and refused above its limits unless `--allow-expensive`.
//!
//! With `MCA_ESTIMATE_FILE=PATH` ([`ESTIMATE_FILE_ENV`]) every checked estimate is also appended
//! to `PATH` as a JSON line (for crates/cli/tests/cli/estimates.rs).

use anyhow::{Context, Result, bail};
pub use mca_tuning::cost::*;

/// Largest resident memory (bytes) a command may reach without `--allow-expensive`: the budget
/// guard (crate::budget) stops it there, whatever the estimate said.
pub const BUDGET_BYTES: f64 = MAX_BYTES;
/// Longest wall time (s) a command may run without `--allow-expensive` (the budget guard).
pub const BUDGET_SECONDS: f64 = MAX_SECONDS;

/// Environment variable naming a file to which [`Check::check`] writes the estimate as JSON
/// (`bytes`, `seconds`, `steps`, `samples`): for the tests that compare it with a measured run.
pub const ESTIMATE_FILE_ENV: &str = "MCA_ESTIMATE_FILE";

/// Write the estimate to the file named by [`ESTIMATE_FILE_ENV`], if set (appended as one
/// JSON line: a command may check more than one estimate).
fn record(e: &Estimate) -> Result<()> {
    let Some(path) = std::env::var_os(ESTIMATE_FILE_ENV) else {
        return Ok(());
    };
    use std::io::Write;
    let line = serde_json::json!({
        "bytes": e.bytes,
        "seconds": e.seconds,
        "steps": e.steps,
        "samples": e.samples,
    });
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .with_context(|| format!("{ESTIMATE_FILE_ENV}={}", path.to_string_lossy()))?;
    writeln!(f, "{line}")
        .with_context(|| format!("{ESTIMATE_FILE_ENV}={}", path.to_string_lossy()))?;
    Ok(())
}

/// The command's check of an [`Estimate`].
pub trait Check {
    /// Print the estimate (stderr) and refuse it above the limits unless `allow`.
    fn check(&self, allow: bool) -> Result<()>;
}

impl Check for Estimate {
    fn check(&self, allow: bool) -> Result<()> {
        let over = self.exceeds_limits();
        record(self)?;
        crate::budget::note_estimate(self.bytes, self.seconds);
        eprintln!(
            "cost estimate: {} memory, {} ({})",
            fmt_bytes(self.bytes),
            fmt_seconds(self.seconds),
            self.detail
        );
        if over && !allow {
            bail!(
                "refusing to start: the estimated cost ({} memory, {}) exceeds the limits of {} \
                 and {} s ({}); pass --allow-expensive to run it anyway",
                fmt_bytes_over(self.bytes),
                fmt_seconds_over(self.seconds),
                "1 GB",
                MAX_SECONDS,
                self.detail
            );
        }
        if over {
            eprintln!("--allow-expensive: running it anyway");
        }
        Ok(())
    }
}
