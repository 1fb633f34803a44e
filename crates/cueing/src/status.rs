//! Exit statuses: what a run needed to stay safe ([`Safety`]) and the status a command exits
//! with, so that scripts and CI can trust status 0. A run that left the workspace, needed the
//! fallback or had its input clipped says so ([`Safety::warnings`]) and exits non-zero; when
//! several conditions apply, [`worst`] picks the most severe.

use crate::Metrics;

/// Clean run.
pub const OK: i32 = 0;
/// An error (bad flag value, file, configuration; nothing or only partial output written).
pub const ERROR: i32 = 1;
/// A usage error found by the argument parser.
pub const USAGE: i32 = 2;
/// The platform left its workspace limits or a hexapod leg its stroke.
pub const VIOLATION: i32 = 3;
/// The controller needed its fallback: an infeasible QP or a command changed by the safety
/// envelope.
pub const FALLBACK: i32 = 4;
/// Implausible vehicle samples were clipped or held by the plausibility guard.
pub const IMPLAUSIBLE: i32 = 5;
/// Some tuning runs failed (found no feasible candidate); the others completed.
pub const RUNS_FAILED: i32 = 6;

/// The exit-status table (for `mca --help` and the docs).
pub const EXIT_STATUS_HELP: &str = "\
Exit status:
  0    clean run
  1    error (bad flag value, file or configuration; no output written)
  2    usage error (unknown flag, missing argument)
  3    workspace or hexapod leg violation (the platform left its limits)
  4    fallback needed (infeasible QP steps, or the safety envelope changed commands)
  5    implausible input samples clipped or held by the plausibility guard
  6    some tuning runs failed (tune, study: the others completed)
  130  interrupted (Ctrl-C, SIGTERM or SIGHUP)
Outputs are written also with 3-6; when several apply, the lowest (most severe) of 3-6.";

/// The most severe of two statuses (`0` < `6` < `5` < `4` < `3`; `1`, `2`, `130` and any other
/// code win over these, and between two of them the first).
pub fn worst(a: i32, b: i32) -> i32 {
    let rank = |c: i32| match c {
        OK => 0,
        RUNS_FAILED => 1,
        IMPLAUSIBLE => 2,
        FALLBACK => 3,
        VIOLATION => 4,
        _ => 5,
    };
    if rank(b) > rank(a) { b } else { a }
}

/// What a closed-loop run (or a stretch of controller steps) needed to stay safe.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Safety {
    /// Samples outside the workspace limits (position, velocity, tilt, inputs).
    pub workspace: usize,
    /// Samples at which a hexapod leg left its stroke.
    pub legs: usize,
    /// Steps whose QP was infeasible (softened fallback).
    pub infeasible: usize,
    /// Steps in which the safety envelope changed the controller's command.
    pub envelope: usize,
    /// Vehicle samples clipped or held by the plausibility guard.
    pub implausible: usize,
}

impl Safety {
    /// From a run's metrics.
    pub fn of(m: &Metrics) -> Self {
        Self {
            workspace: m.workspace_violations,
            legs: m.hexapod.as_ref().map_or(0, |h| h.violations),
            infeasible: m.infeasible_steps,
            envelope: m.envelope_steps,
            implausible: m.implausible_samples,
        }
    }

    /// The exit status: the most severe condition found.
    pub fn status(&self) -> i32 {
        if self.workspace > 0 || self.legs > 0 {
            VIOLATION
        } else if self.infeasible > 0 || self.envelope > 0 {
            FALLBACK
        } else if self.implausible > 0 {
            IMPLAUSIBLE
        } else {
            OK
        }
    }

    /// One line per condition found, `who: …` (`who` names the run, e.g. `simulate`; `steps`
    /// is its length), each naming the exit status it sets; none for a clean run.
    pub fn warnings(&self, who: &str, steps: usize) -> Vec<String> {
        let conditions = [
            (
                self.workspace,
                "samples outside the workspace limits (workspace violations; exit status",
                VIOLATION,
            ),
            (
                self.legs,
                "samples with a hexapod leg outside its stroke (leg violations; exit status",
                VIOLATION,
            ),
            (
                self.infeasible,
                "steps had an infeasible QP and used the fallback (exit status",
                FALLBACK,
            ),
            (
                self.envelope,
                "steps in which the safety envelope changed the controller's command (exit \
                 status",
                FALLBACK,
            ),
            (
                self.implausible,
                "vehicle samples were implausible and clipped or held (exit status",
                IMPLAUSIBLE,
            ),
        ];
        conditions
            .into_iter()
            .filter(|&(n, _, _)| n > 0)
            .map(|(n, text, code)| format!("{who}: {n} of {steps} {text} {code})"))
            .collect()
    }
}

/// The most severe [`Safety::status`] of the labelled parts of one run (`OK` for none).
pub fn parts_status(parts: &[(String, Safety)]) -> i32 {
    parts
        .iter()
        .fold(OK, |code, (_, s)| worst(code, s.status()))
}

/// [`Safety::warnings`] of each labelled part of one run, in order, each under `who (label)`
/// (e.g. `simulate (lateral channel)`).
pub fn parts_warnings(parts: &[(String, Safety)], who: &str, steps: usize) -> Vec<String> {
    parts
        .iter()
        .flat_map(|(label, s)| s.warnings(&format!("{who} ({label})"), steps))
        .collect()
}
