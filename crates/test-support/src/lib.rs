//! **For tests only** (`publish = false`; use it as a `[dev-dependencies]` entry, never as a
//! dependency of library or binary code).
//!
//! What the workspace's integration tests share:
//!
//! * [`alloc`]: a counting global allocator, [`alloc::CountingAllocator`], with
//!   [`alloc::allocations_in`] to count the heap allocations a closure makes on the current
//!   thread (the test harness's other threads never disturb the count). Used to assert that hot
//!   loops allocate nothing.
//! * [`cli`]: the harness of the `mca` command-line tests: the [`mca!`] command (the binary
//!   Cargo built for the calling test crate, with the environment knobs removed), fresh temporary
//!   directories, and readers for the outputs (exit code, stderr, JSON, CSV tables, directory
//!   listings).
//! * [`error_chain`]: an error and its sources as one message.

pub mod alloc;
pub mod cli;

/// The messages of an error and its sources joined by `: `, each message once (what the CLI
/// prints for an error): for tests that check a whole message chain.
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let t = c.to_string();
        if !s.contains(&t) {
            s = format!("{s}: {t}");
        }
        cause = c.source();
    }
    s
}
