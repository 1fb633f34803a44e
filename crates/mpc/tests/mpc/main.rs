//! The integration tests of `mca-mpc`, one test binary (one link of the dependency
//! tree) with a module per subject; run one with `cargo test -p mca-mpc --test mpc <module>::`.

// The per-thread counting allocator (tests run on parallel threads), for the modules that check
// that a hot loop allocates nothing (`mca_test_support::alloc`).
#[global_allocator]
static ALLOCATOR: mca_test_support::alloc::CountingAllocator =
    mca_test_support::alloc::CountingAllocator;

mod common;
// Compares against (or runs on) the Clarabel backend.
#[cfg(feature = "clarabel")]
mod agreement;
mod condensed;
// Compares against (or runs on) the Clarabel backend.
#[cfg(feature = "clarabel")]
mod controller;
mod input_target;
mod no_alloc;
// Compares against (or runs on) the Clarabel backend.
#[cfg(feature = "clarabel")]
mod parametric;
// Compares against (or runs on) the Clarabel backend.
#[cfg(feature = "clarabel")]
mod presolve;
// Compares against (or runs on) the Clarabel backend.
#[cfg(feature = "clarabel")]
mod reweight;
