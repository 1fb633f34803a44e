//! The runtime budget guard ([`mca_tuning::budget`]), stopping a command with status
//! [`crate::status::ERROR`].

pub use mca_tuning::budget::{guarded, stopped};

/// [`mca_tuning::budget::start`].
pub fn start(name: String, started: std::time::Instant) -> anyhow::Result<()> {
    Ok(mca_tuning::budget::start(
        name,
        started,
        crate::status::ERROR,
    )?)
}
