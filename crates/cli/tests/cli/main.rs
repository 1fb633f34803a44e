//! The integration tests of `mca-cli`, one test binary (one link of the dependency
//! tree) with a module per subject; run one with `cargo test -p mca-cli --test cli <module>::`.

mod budget;
#[cfg(not(debug_assertions))]
mod estimates;
mod fidelity;
mod inputs;
mod live;
mod omct;
mod replace;
mod safety;
mod simulate;
mod sixdof;
mod statuses;
mod study;
