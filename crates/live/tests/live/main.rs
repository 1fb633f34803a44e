//! The integration tests of `mca-live`, one test binary (one link of the dependency
//! tree) with a module per subject; run one with `cargo test -p mca-live --test live <module>::`.

// The per-thread counting allocator (tests run on parallel threads), for the modules that check
// that a hot loop allocates nothing (`mca_test_support::alloc`).
#[global_allocator]
static ALLOCATOR: mca_test_support::alloc::CountingAllocator =
    mca_test_support::alloc::CountingAllocator;

mod alloc;
mod common;
mod formats;
mod generic;
mod issue25;
mod issue25_games;
mod loop_sim;
mod neutral;
#[cfg(unix)]
mod serial;
mod session;
mod setup;
mod sink;
mod sixdof;
mod udp;
