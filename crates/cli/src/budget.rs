//! The runtime budget guard: the cost estimate ([`crate::cost`]) is checked before the work, but
//! an estimate is not a bound (a configuration's active-set work per step can be many times what
//! was assumed). Unless `--allow-expensive` is given, [`start`] runs a watchdog thread that polls
//! every [`POLL`] and stops the command when its wall time since the process started exceeds
//! [`cost::BUDGET_SECONDS`] or its resident memory (`VmRSS` of `/proc/self/status`; not checked
//! where that file does not exist) exceeds [`cost::BUDGET_BYTES`].
//!
//! The stop is an interrupt's ([`output::stop_as_interrupted`]): the staging directory
//! `DIR/.mca-partial-<pid>/` and temporary files are removed (a move into place in progress is
//! finished first), and the commands that keep a ledger (`tune`, `study`) first finish their
//! current evaluations and write the completed runs, resumable with `--resume`, as after a first
//! Ctrl-C (after [`WIND_DOWN`] they are stopped at once, as by a second Ctrl-C). The process
//! prints one line (`error: simulate ran past its budget of 60 s (the cost estimate was 24 s):
//! stopped; pass --allow-expensive to run it to the end`) and exits with status 1.
//!
//! Not guarded ([`guarded`]): `live` and `send`, which run until stopped or for the `--duration`
//! the user gives, and `bench-live`, whose length is its `--duration` (at most 3600 s). They read
//! bounded inputs and hold no growing state besides a `--record` file.
//!
//! Test knobs, read only to *lower* the budget (a larger value is refused): `MCA_BUDGET_SECONDS`
//! ([`SECONDS_ENV`]) and `MCA_BUDGET_BYTES` ([`BYTES_ENV`]).

use crate::cost::{self, fmt_bytes, fmt_seconds};
use crate::output;
use anyhow::{Result, bail};
use std::sync::Mutex;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Test knob: a lower time budget (s).
pub const SECONDS_ENV: &str = "MCA_BUDGET_SECONDS";
/// Test knob: a lower memory budget (bytes).
pub const BYTES_ENV: &str = "MCA_BUDGET_BYTES";
/// Polling interval of the watchdog.
pub const POLL: Duration = Duration::from_millis(250);
/// How long `tune` and `study` may take, after the budget ran out, to finish their current
/// evaluations and write their ledger before they are stopped at once.
pub const WIND_DOWN: Duration = Duration::from_secs(5);

/// The latest checked cost estimate `(bytes, seconds)` (for the message).
static ESTIMATE: Mutex<Option<(f64, f64)>> = Mutex::new(None);
/// The message of the stop, once the guard stopped the command.
static STOPPED: OnceLock<String> = OnceLock::new();

/// Remember the estimate the command checked (the last one counts).
pub fn note_estimate(bytes: f64, seconds: f64) {
    *ESTIMATE.lock().unwrap_or_else(|e| e.into_inner()) = Some((bytes, seconds));
}

fn estimate() -> Option<(f64, f64)> {
    *ESTIMATE.lock().unwrap_or_else(|e| e.into_inner())
}

/// The guard's message if it stopped the command (`tune` and `study` then return their
/// "interrupted" error, which `main` reports with this line and status 1).
pub fn stopped() -> Option<&'static str> {
    STOPPED.get().map(String::as_str)
}

/// Whether the guard watches subcommand `name` (see the module documentation).
pub fn guarded(name: &str) -> bool {
    !matches!(name, "live" | "send" | "bench-live")
}

/// The budget: `(seconds, bytes)`, lowered by the test knobs.
///
/// # Errors
/// A knob that is not a positive number or that would raise the budget.
pub fn limits() -> Result<(f64, f64)> {
    let knob = |name: &str, max: f64, unit: &str| -> Result<f64> {
        let Some(v) = std::env::var_os(name) else {
            return Ok(max);
        };
        let text = v.to_string_lossy();
        let x: f64 = match text.trim().parse() {
            Ok(x) if x > 0.0 && f64::is_finite(x) => x,
            _ => bail!("{name}={text}: expected a positive number of {unit}"),
        };
        if x > max {
            bail!("{name}={text}: the test knob can only lower the budget of {max} {unit}");
        }
        Ok(x)
    };
    Ok((
        knob(SECONDS_ENV, cost::BUDGET_SECONDS, "s")?,
        knob(BYTES_ENV, cost::BUDGET_BYTES, "bytes")?,
    ))
}

/// Resident memory of this process (bytes), or `None` where `/proc/self/status` is missing.
pub fn resident_bytes() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: f64 = line
        .trim_start_matches("VmRSS:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024.0)
}

/// Start the watchdog of subcommand `name`, whose process started at `started`.
///
/// # Errors
/// A bad test knob ([`limits`]) or a thread that cannot be spawned.
pub fn start(name: String, started: Instant) -> Result<()> {
    let (seconds, bytes) = limits()?;
    let memory = resident_bytes().is_some();
    std::thread::Builder::new()
        .name("mca-budget".into())
        .spawn(move || watch(name, started, seconds, memory.then_some(bytes)))
        .map(|_| ())
        .map_err(|e| anyhow::anyhow!("cannot start the budget guard: {e}"))
}

fn watch(name: String, started: Instant, seconds: f64, bytes: Option<f64>) {
    let budget = Duration::from_secs_f64(seconds);
    let (over, time) = loop {
        let elapsed = started.elapsed();
        if elapsed >= budget {
            break (
                format!("ran past its budget of {} s", fmt_number(seconds)),
                true,
            );
        }
        if let (Some(max), Some(rss)) = (bytes, bytes.and(resident_bytes()))
            && rss > max
        {
            break (
                format!(
                    "used {} of memory, past its budget of {}",
                    fmt_bytes(rss),
                    fmt_bytes(max)
                ),
                false,
            );
        }
        std::thread::sleep(POLL.min(budget - elapsed));
    };
    // The estimate of the exceeded quantity first.
    let estimate = match estimate() {
        Some((b, s)) if time => {
            format!("the cost estimate was {}, {}", fmt_seconds(s), fmt_bytes(b))
        }
        Some((b, s)) => format!("the cost estimate was {}, {}", fmt_bytes(b), fmt_seconds(s)),
        None => "before its cost estimate".to_string(),
    };
    let message =
        format!("{name} {over} ({estimate}): stopped; pass --allow-expensive to run it to the end");
    let _ = STOPPED.set(message.clone());
    if output::stop_as_interrupted() {
        // tune, study: they finish the current evaluations, write their ledger and return
        // their "interrupted" error to `main`, which prints the message.
        std::thread::sleep(WIND_DOWN);
    }
    output::remove_partial_and_exit(&format!("error: {message}"), crate::status::ERROR);
}

/// `60`, `0.5`: a budget in the shortest exact form.
fn fmt_number(x: f64) -> String {
    format!("{x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resident_memory_is_read_on_linux() {
        if std::path::Path::new("/proc/self/status").exists() {
            let rss = resident_bytes().expect("VmRSS");
            // A test process holds at least its code and stack, and far less than the budget.
            assert!(rss > 100e3 && rss < cost::BUDGET_BYTES, "{rss}");
            // A 64 MB allocation that is touched shows up in the resident set.
            let v = vec![1u8; 64 << 20];
            let after = resident_bytes().expect("VmRSS");
            assert!(after - rss > 50e6, "{rss} -> {after} ({})", v[v.len() - 1]);
        }
    }

    #[test]
    fn live_commands_are_not_guarded() {
        for n in ["live", "send", "bench-live"] {
            assert!(!guarded(n));
        }
        for n in ["simulate", "tune", "study", "bench", "simulate", "compare"] {
            assert!(guarded(n));
        }
    }
}
