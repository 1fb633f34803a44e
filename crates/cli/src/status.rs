//! Exit statuses ([`mca_cueing::status`]) and a run's safety report on stderr.

pub use mca_cueing::status::*;

/// The command-line report of a run's [`Safety`].
pub trait SafetyReport {
    /// Write [`Safety::warnings`] to stderr (`warning: who: …`, one line each) and return the
    /// exit status ([`Safety::status`]).
    fn report(&self, who: &str, steps: usize) -> i32;
}

impl SafetyReport for Safety {
    fn report(&self, who: &str, steps: usize) -> i32 {
        for w in self.warnings(who, steps) {
            eprintln!("warning: {w}");
        }
        self.status()
    }
}

/// [`SafetyReport::report`] of each labelled part of one run (`who (label)`), in order; the most
/// severe status.
pub fn report_parts(parts: &[(String, Safety)], who: &str, steps: usize) -> i32 {
    for w in parts_warnings(parts, who, steps) {
        eprintln!("warning: {w}");
    }
    parts_status(parts)
}
