//! # mca-tuning — tuning and objective testing of the motion cueing
//!
//! Everything that *evaluates* the cueing of `mca-cueing` offline, over whole drives, and
//! searches for better settings with the optimisers of `mca-metaheuristics`; the real-time
//! controller itself lives in `mca-cueing` and knows nothing of this crate.
//!
//! ```text
//! recording / built-in drive ─► ChannelDrive ─► closed loop (MpcCueing or Washout, mca-cueing)
//!     ─► Trajectory ─► Metrics and the workspace rule (mca-cueing)
//!     ─► fitness (tuning: eq. 16–18; fidelity: against the washout) ─► BOA / GA / NSGA-II
//!        (mca-metaheuristics) ─► tuned horizons or configuration ─► study statistics
//! ```
//!
//! * [`tuning`]: the fitness of a pair of MPC horizons `(Np, Nc)` (paper §III.A, eq. 16–18),
//!   with the paper's rejection rules and early abort, as a `mca_metaheuristics::Problem`
//!   ([`tuning::HorizonProblem`]).
//! * [`fidelity`]: tuning the controller itself — weights, predictor, horizons, or the
//!   washout's filters — for perceptual fidelity over several training drives
//!   ([`fidelity::FidelityProblem`], single- and multi-objective); its search space on a
//!   cueing channel (which variable acts where, `--range`, `--span`) in [`fidelity::space`].
//! * [`study`]: the paper's study (section IV): seeded BOA and GA runs on a shared cache, their
//!   statistics (mean, standard deviation, Wilcoxon rank-sum) and Table IV's comparison.
//! * [`omct`]: the Objective Motion Cueing Test — the frequency response (gain, phase) of the
//!   whole cueing system, per channel and input axis, at the OMCT frequencies; [`omct_report`]:
//!   `omct.csv`, the limit warning and the printed summary of `mca omct`; [`omct_plan`]: which
//!   algorithm `mca omct` measures on which channel with which validated configuration, and
//!   its cost; [`omct_run`]: the configurations of `--config`, every line measured, the safety
//!   totals and the typed `omct.json`.
//! * [`compare_run`]: the run of `mca compare` — its platform, the 6-DoF comparison's inputs,
//!   every contender on every drive, the printed summary.
//! * [`comparison`]: who wins — the sensation criteria, the MPC-against-washout verdict, the
//!   winners among several algorithms and the pairwise tally over drives (`mca compare`,
//!   `compare --channels all`), the washout bar of the fidelity tuning; [`comparison_md`]:
//!   `compare.md`, rendered from the typed report.
//! * [`sixdof_comparison`]: the 6-DoF MPC against the 6-DoF washout per channel, its typed
//!   report and Markdown (`compare --channels all`).
//! * [`drive_set`]: the drives of a tuning or a comparison (`builtin`, files, directories) and
//!   the split each belongs to (training, validation); [`drive_load`]: those drives read at a
//!   sample time within the reader's limits, on one channel or longitudinal.
//! * [`cost`]: up-front estimates of the memory and time of a simulation, comparison, tuning or
//!   study, from the sizes of each controller's QP, and the check that refuses one above its
//!   limits; [`budget`]: the watchdog that stops a command whose wall time or memory passes its
//!   budget (an estimate is not a bound).
//! * [`ledger`]: the bookkeeping of a resumable experiment — the outcome (completed or
//!   failed) of each seeded run, in output order, and the loop that runs the missing ones —
//!   shared by the tuning, the study and the fidelity tuning; [`resume`]: the state file a
//!   resumed experiment continues from (its `resume` record and recorded runs).
//! * [`horizon_runs`], [`fidelity_runs`]: the seeded runs of the horizon tuning and the study,
//!   and of the fidelity tuning, with their typed reports (`best.json`, `study.json`);
//!   [`run_csv`]: their `runs.csv` and `convergence.csv`, and NSGA-II's `pareto.csv`.
//! * [`TuningError`]: the crate's error enum; a failure of the cueing layer underneath is its
//!   [`TuningError::Cueing`] variant.
//!
//! ```
//! use mca_cueing::{Channel, CueingConfig, Recording};
//! use mca_tuning::tuning::{Assessment, HorizonProblem, TuningSettings};
//!
//! let cfg = CueingConfig::paper().validate()?;
//! let drive = Recording::builtin(cfg.dt())?.channel(Channel::Longitudinal)?.truncated(300)?;
//! let problem = HorizonProblem::new(&cfg, drive, TuningSettings::default())?;
//! if let Assessment::Accepted(b) = problem.assess(40, 3)? {
//!     assert!(b.fitness >= b.j_mca);
//! }
//! # Ok::<(), mca_tuning::TuningError>(())
//! ```

pub mod box_shape;
pub mod budget;
pub mod compare_run;
pub mod comparison;
pub mod comparison_md;
pub mod contenders;
pub mod cost;
pub mod drive_load;
pub mod drive_set;
pub mod error;
pub mod fidelity;
pub mod fidelity_files;
pub mod fidelity_runs;
pub mod fidelity_setup;
pub mod horizon_runs;
pub mod horizon_tuning;
pub mod ledger;
pub mod legs_caps;
pub mod omct;
pub mod omct_plan;
pub mod omct_report;
pub mod omct_run;
pub mod omct_six;
pub mod progress;
pub mod results;
pub mod resume;
pub mod run_cost;
pub mod run_csv;
pub mod sixdof_comparison;
pub mod study;
pub mod study_md;
pub mod tuning;

pub use error::TuningError;

/// A report as the JSON value it is written as: its objects' keys sorted (`serde_json::Map`),
/// as the reports built with `serde_json::json!` were.
///
/// # Errors
/// [`TuningError::Serialise`] (cannot happen for the crate's reports).
pub fn report_json(
    what: &'static str,
    report: &impl serde::Serialize,
) -> Result<serde_json::Value, TuningError> {
    serde_json::to_value(report).map_err(|e| TuningError::Serialise {
        what,
        error: e.to_string(),
    })
}
