//! # mca — model-predictive motion cueing
//!
//! Facade crate re-exporting the workspace's crates. See the README and `docs/` for the user guide.
//!
//! Data flow: [`vestibular`] → plant → condensed QP ([`mpc`]) → solver → closed loop ([`cueing`])
//! → metrics → fitness ([`tuning`]) → optimiser ([`metaheuristics`]); [`hexapod`] checks the
//! platform motion; [`tuning`] also holds the paper's study and the OMCT;
//! [`live`] runs the cueing in real time between a simulator and a platform (`mca live`); [`plot`]
//! draws the runs (SVG); [`output`] writes a command's files without overwriting what a user made.

pub use mca_cueing as cueing;
pub use mca_hexapod as hexapod;
pub use mca_live as live;
pub use mca_metaheuristics as metaheuristics;
pub use mca_mpc as mpc;
pub use mca_output as output;
pub use mca_plot as plot;
pub use mca_tuning as tuning;
pub use mca_vestibular as vestibular;
