//! The integration tests of `mca-vestibular`, one test binary (one link of the dependency
//! tree) with a module per subject; run one with `cargo test -p mca-vestibular --test vestibular <module>::`.

// The per-thread counting allocator (tests run on parallel threads), for the modules that check
// that a hot loop allocates nothing (`mca_test_support::alloc`).
#[global_allocator]
static ALLOCATOR: mca_test_support::alloc::CountingAllocator =
    mca_test_support::alloc::CountingAllocator;

mod expm;
mod models;
mod no_alloc;
mod per_axis;
mod systems;
