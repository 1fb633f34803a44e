//! The integration tests of `mca-metaheuristics`, one test binary (one link of the dependency
//! tree) with a module per subject; run one with `cargo test -p mca-metaheuristics --test metaheuristics <module>::`.

mod boa;
mod cheap;
mod functions;
mod ga;
mod nsga2;
mod repair;
mod runner;
