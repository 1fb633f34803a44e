//! The integration tests of `mca-tuning`, one test binary (one link of the dependency
//! tree) with a module per subject; run one with `cargo test -p mca-tuning --test tuning <module>::`.

mod box_shape;
mod compare_run;
mod comparison_md;
mod contenders;
mod cost;
mod drive_load;
mod drive_set;
mod fidelity;
mod fidelity_setup;
mod legs_caps;
mod old_names;
mod omct;
mod omct_plan;
mod omct_report;
mod omct_run;
mod progress;
mod results;
mod resume;
mod run_cost;
mod run_csv;
mod sixdof_comparison;
mod space;
mod study;
mod tuning;
