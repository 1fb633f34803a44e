//! The runtime budget guard: the cost estimate ([`crate::cost::Estimate::admit`]) is checked before the
//! work, but an estimate is not a bound (a configuration's active-set work per step can be many
//! times what was assumed). Unless `--allow-expensive` is given, the `mca` command calls
//! [`start`], which runs a watchdog thread that polls every [`POLL`] and stops the command when
//! its wall time since the process started exceeds [`cost::BUDGET_SECONDS`] or its resident
//! memory (`VmRSS` of `/proc/self/status`; not checked where that file does not exist) exceeds
//! [`cost::BUDGET_BYTES`].
//!
//! The stop is an interrupt's ([`mca_output::stop_as_interrupted`]): the staging directory
//! `DIR/.mca-partial-<pid>/` and temporary files are removed (a move into place in progress is
//! finished first), and the commands that keep a ledger (`tune`, `study`) first finish their
//! current evaluations and write the completed runs, resumable with `--resume`, as after a first
//! Ctrl-C (after [`WIND_DOWN`] they are stopped at once, as by a second Ctrl-C). The process
//! prints one line (`error: simulate ran past its budget of 60 s (the cost estimate was 24 s):
//! stopped; pass --allow-expensive to run it to the end`) and exits with the status [`start`]
//! was given.
//!
//! Not guarded ([`guarded`]): `live` and `send`, which run until stopped or for the `--duration`
//! the user gives, and `bench-live`, whose length is its `--duration` (at most 3600 s). They read
//! bounded inputs and hold no growing state besides a `--record` file.
//!
//! Test knobs, read only to *lower* the budget (a larger value is refused): `MCA_BUDGET_SECONDS`
//! ([`SECONDS_ENV`]) and `MCA_BUDGET_BYTES` ([`BYTES_ENV`]).

use crate::TuningError;
use crate::cost::{self, fmt_bytes, fmt_seconds};
use std::ffi::OsString;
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
/// "interrupted" error, which `mca` reports with this line and the guard's exit status).
pub fn stopped() -> Option<&'static str> {
    STOPPED.get().map(String::as_str)
}

/// Whether the guard watches subcommand `name` (see the module documentation).
pub fn guarded(name: &str) -> bool {
    !matches!(name, "live" | "send" | "bench-live")
}

/// The budget: `(seconds, bytes)`, lowered by the test knobs of the environment.
///
/// # Errors
/// [`TuningError::BudgetKnob`]: a knob that is not a positive number or that would raise the
/// budget.
pub fn limits() -> Result<(f64, f64), TuningError> {
    limits_from(|name| std::env::var_os(name))
}

/// [`limits`] with the knobs read by `var`.
fn limits_from(var: impl Fn(&str) -> Option<OsString>) -> Result<(f64, f64), TuningError> {
    let knob = |knob: &'static str, max: f64, unit: &'static str| -> Result<f64, TuningError> {
        let Some(v) = var(knob) else {
            return Ok(max);
        };
        let value = v.to_string_lossy().into_owned();
        let refused = |raises| TuningError::BudgetKnob {
            knob,
            value: value.clone(),
            unit,
            raises,
        };
        match value.trim().parse::<f64>() {
            Ok(x) if x > 0.0 && f64::is_finite(x) && x > max => Err(refused(Some(max))),
            Ok(x) if x > 0.0 && f64::is_finite(x) => Ok(x),
            _ => Err(refused(None)),
        }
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

/// Start the watchdog of subcommand `name`, whose process started at `started`; a command it
/// stops exits with status `code`.
///
/// # Errors
/// A bad test knob ([`limits`]) or a thread that cannot be spawned
/// ([`TuningError::BudgetGuard`]).
pub fn start(name: String, started: Instant, code: i32) -> Result<(), TuningError> {
    let (seconds, bytes) = limits()?;
    let memory = resident_bytes().is_some();
    std::thread::Builder::new()
        .name("mca-budget".into())
        .spawn(move || watch(name, started, seconds, memory.then_some(bytes), code))
        .map(|_| ())
        .map_err(TuningError::BudgetGuard)
}

/// What ran over the budget, or `None` while within it; `.1` is whether it was the time.
fn over_budget(
    elapsed: Duration,
    seconds: f64,
    bytes: Option<f64>,
    rss: impl FnOnce() -> Option<f64>,
) -> Option<(String, bool)> {
    if elapsed >= Duration::from_secs_f64(seconds) {
        return Some((format!("ran past its budget of {seconds} s"), true));
    }
    match (bytes, bytes.and_then(|_| rss())) {
        (Some(max), Some(rss)) if rss > max => Some((
            format!(
                "used {} of memory, past its budget of {}",
                fmt_bytes(rss),
                fmt_bytes(max)
            ),
            false,
        )),
        _ => None,
    }
}

/// The line of a stop of `name` for `over` (from [`over_budget`]), with the latest estimate
/// (of the exceeded quantity first).
fn stop_message(name: &str, (over, time): (String, bool), estimate: Option<(f64, f64)>) -> String {
    let estimate = match estimate {
        Some((b, s)) if time => {
            format!("the cost estimate was {}, {}", fmt_seconds(s), fmt_bytes(b))
        }
        Some((b, s)) => format!("the cost estimate was {}, {}", fmt_bytes(b), fmt_seconds(s)),
        None => "before its cost estimate".to_string(),
    };
    format!("{name} {over} ({estimate}): stopped; pass --allow-expensive to run it to the end")
}

fn watch(name: String, started: Instant, seconds: f64, bytes: Option<f64>, code: i32) {
    let budget = Duration::from_secs_f64(seconds);
    let over = loop {
        let elapsed = started.elapsed();
        if let Some(over) = over_budget(elapsed, seconds, bytes, resident_bytes) {
            break over;
        }
        std::thread::sleep(POLL.min(budget - elapsed));
    };
    let message = stop_message(&name, over, estimate());
    let _ = STOPPED.set(message.clone());
    if mca_output::stop_as_interrupted() {
        // tune, study: they finish the current evaluations, write their ledger and return
        // their "interrupted" error to the caller, which prints the message.
        std::thread::sleep(WIND_DOWN);
    }
    mca_output::remove_partial_and_exit(&format!("error: {message}"), code);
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

    #[test]
    fn the_knobs_only_lower_the_budget() {
        let with = |k: &'static str, v: &str| {
            let v = OsString::from(v);
            limits_from(move |name| (name == k).then(|| v.clone()))
        };
        assert_eq!(limits_from(|_| None).unwrap(), (60.0, 1e9));
        assert_eq!(with(SECONDS_ENV, " 0.3").unwrap(), (0.3, 1e9));
        assert_eq!(with(BYTES_ENV, "40e6").unwrap(), (60.0, 40e6));
        let e = with(SECONDS_ENV, "61").unwrap_err();
        assert!(
            matches!(
                e,
                TuningError::BudgetKnob {
                    raises: Some(60.0),
                    ..
                }
            ),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            "MCA_BUDGET_SECONDS=61: the test knob can only lower the budget of 60 s"
        );
        for bad in ["-1", "soon", "inf", "0"] {
            let e = with(BYTES_ENV, bad).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("MCA_BUDGET_BYTES={bad}: expected a positive number of bytes")
            );
        }
    }

    #[test]
    fn a_stop_names_what_ran_over_and_its_estimate() {
        let none = || None;
        assert_eq!(
            over_budget(Duration::from_secs(1), 2.0, Some(1e9), none),
            None
        );
        let time = over_budget(Duration::from_millis(500), 0.5, None, none).unwrap();
        assert_eq!(time, ("ran past its budget of 0.5 s".to_string(), true));
        assert_eq!(
            stop_message("simulate", time, Some((35e6, 24.0))),
            "simulate ran past its budget of 0.5 s (the cost estimate was 24.0 s, 35 MB): \
             stopped; pass --allow-expensive to run it to the end"
        );
        let memory = over_budget(Duration::ZERO, 60.0, Some(40e6), || Some(50e6)).unwrap();
        assert_eq!(memory.0, "used 50 MB of memory, past its budget of 40 MB");
        assert!(stop_message("tune", memory, None).contains("(before its cost estimate)"));
        // Memory is not read where it is not checked.
        let unread = || -> Option<f64> { panic!("read") };
        assert_eq!(over_budget(Duration::ZERO, 60.0, None, unread), None);
    }
}
