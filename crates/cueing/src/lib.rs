//! # mca-cueing — the MPC-based motion cueing algorithm, end to end
//!
//! Connects the workspace's crates into the paper's MCA for the longitudinal channel (surge and
//! pitch) of a hexapod (docs/model.md §2–5, §7; user guide `docs/cueing.md`):
//!
//! ```text
//! ChannelDrive ─► plausibility guard ─► reference (scaling, vestibular eq. 15) ─┐
//! McaPlant (eq. 1–4, 15; exact ZOH) ─► Condensed QP (eq. 7–14) ─► QP solver ─► safety envelope
//!                                                                        ─► PlatformCommand
//!                     ClosedLoop::run ─► Trajectory ─► Metrics (Table IV) + hexapod IK check
//! ```
//!
//! * [`McaPlant`]: inputs `u = [a_x, ω_θ]`; states `[x, v, θ]` (`ẋ = v, v̇ = a_x, θ̇ = ω_θ`,
//!   eq. 3–4), the otolith driven by the tilt-coordinated specific force `f_x = a_x + gθ`
//!   (eq. 1, 15.a) and the canal driven by `ω_θ` (eq. 15.b); outputs `y = [f̂_x, ω̂_θ, x, v, θ]`
//!   with the canal's feed-through `D`; discretised exactly by zero-order hold.
//! * [`mod@reference`]: `f̂_ref = Otolith{0.2·(a_x + gθ)}`, `ω̂_ref = Canal{0.5·ω}` of the vehicle
//!   (paper §IV pre-scaling), held constant over the horizon or previewed.
//! * [`MpcCueing`]: the receding-horizon controller, cost eq. 10 / 13
//!   `J = (R_ref − Y)ᵀQ(R_ref − Y) + UᵀSU + ΔUᵀRΔU`, constraints eq. 14 with Table I's limits,
//!   a softened fallback when infeasible; implements [`CueingAlgorithm`].
//! * [`mod@plausibility`], [`mod@envelope`]: what keeps a person safe whatever comes in — the
//!   plausibility guard on every vehicle sample and the safety envelope on every command
//!   (stoppability: the platform can always brake to rest inside its limits), applied by the
//!   MPC and the washout alike.
//! * [`mod@recording`], [`mod@channel_drive`]: the drive of a run — a [`Recording`] (read from
//!   CSV, the built-in drive, the lap) — and one channel's view of it in the channel frame, the
//!   [`ChannelDrive`] a single-channel controller runs on ([`Recording::channel`]).
//! * [`mod@channel`], [`mod@sixdof`], [`recording::lap`]: six degrees of freedom
//!   (`docs/six-dof.md`) — the longitudinal, lateral, vertical and yaw channels, each
//!   the controller above in its channel frame (`f = a + g_c ρ`: `f_x = a_x + gθ`,
//!   `f_y = a_y − gφ`, `f_z + g = a_z`), the 6-DoF runner with the
//!   pose checked by the hexapod's inverse kinematics at every step inside per-channel limits
//!   certified against the leg strokes, and the built-in lap and drive library.
//! * [`ClosedLoop`] / [`simulate`] / [`run_closed_loop`] / [`simulate_washout`]: the offline
//!   runner for any [`CueingAlgorithm`] (on the 6-DoF platform with one active channel,
//!   [`sixdof::SixDof::one_channel`]), which records a [`Trajectory`] ([`mod@trajectory`]); [`Metrics`]: RMSE and correlation of the sensations (Table IV), workspace
//!   use ([`metrics::workspace_violation`], the one workspace rule), threshold time, per-step timing.
//! * [`mod@platform_choice`]: which platform a command runs (the longitudinal channel alone or
//!   the four of the 6-DoF controller) from its `--channels`, `--config` files and drives.
//! * [`mod@report`]: the typed `metrics.json` of a run; [`mod@summary`]: the printed summary of a
//!   6-DoF run; [`mod@sixdof_bench`]: the timed 6-DoF runs; [`mod@bench`]: the longitudinal and
//!   the 6-DoF benches (their typed rows) and the QP export of `mca export-qp`.
//! * [`run_loop`]: the one closed loop both runs go through (one channel,
//!   [`ClosedLoop::run_observed`], or the 6-DoF platform, [`sixdof::run_observed`]), each with
//!   its [`StepRecorder`]; [`StepObserver`]: one way to watch it (also through
//!   [`simulate_observed`]) step by step — progress, a window of recording, per-step statistics
//!   — without wrapping the algorithm; its hooks get the algorithm (`&mut`) and a [`Step`]
//!   (index, sample, command, diagnostics, the step's time); `()` observes nothing.
//!
//! # Configuration: one model, one pattern
//!
//! * **The platform apart from the algorithm.** [`PlatformConfig`] is what a controller drives:
//!   channel, `dt`, scaling, vestibular models, workspace limits, plausibility bounds. An
//!   algorithm's settings are apart: [`MpcSettings`] (horizons, predictor, solver, weights,
//!   washout prior) or [`WashoutConfig`]. [`CueingConfig`] is a platform plus MPC settings in one
//!   flat TOML file ([`CueingConfig::from_parts`], [`CueingConfig::platform`],
//!   [`CueingConfig::mpc`]). The closed loop, the envelope, the metrics and the washout take a
//!   platform only.
//! * **One way to build and validate** (linfa's params → validated params): a configuration is a
//!   plain struct with public fields, read from TOML (`from_toml_str`, `from_toml_path`; unknown
//!   fields are errors naming them) or built in code, and `validate()` checks every field (the
//!   error names the first bad one) and returns its `Validated…` type, which is what the
//!   algorithms accept: [`CueingConfig`] → [`ValidatedConfig`] (which dereferences to its
//!   [`ValidatedPlatform`]), [`PlatformConfig`] → [`ValidatedPlatform`], [`WashoutConfig`] →
//!   [`ValidatedWashout`], [`sixdof::SixDofConfig`] → [`sixdof::ValidatedSixDof`].
//! * **Presets are data**: `presets/default.toml` ([`CueingConfig::default`], the longitudinal
//!   default), `presets/paper.toml` ([`CueingConfig::paper`]) and `presets/six-dof.toml`
//!   ([`sixdof::SixDofConfig::default`]), loaded with `include_str!`. A field missing from a file
//!   takes the preset's value; each preset gives every field, and the 6-DoF preset follows
//!   nothing of the longitudinal one. Per-channel values are a [`PerChannel`].
//!
//! Tuning (the horizon fitness of eq. 16–18, the fidelity weights, the paper's study) and the
//! frequency-response measurement (OMCT) build on this crate in `mca-tuning`.
//!
//! ```
//! use mca_cueing::{Channel, CueingAlgorithm, CueingConfig, MpcCueing, Recording, simulate};
//!
//! let cfg = CueingConfig { np: 100, nc: 3, ..CueingConfig::default() }.validate()?;
//! let drive = Recording::builtin(cfg.dt())?.channel(Channel::Longitudinal)?.truncated(400)?;
//! // Offline: the whole drive, with metrics.
//! let sim = simulate(&cfg, &drive)?;
//! assert_eq!(sim.metrics.workspace_violations, 0);
//! // Live: one sample at a time.
//! let mut mca = MpcCueing::new(&cfg)?;
//! for s in drive.samples() {
//!     let cmd = mca.step(&s)?;
//!     assert!(cmd.a_x.abs() <= cfg.limits().acceleration_max);
//! }
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

pub mod actuators;
pub mod algorithm;
pub mod bench;
pub mod channel;
pub mod channel_drive;
pub mod closed_loop;
pub mod config;
pub mod controller;
pub mod drive;
pub mod envelope;
pub mod error;
pub mod input;
pub mod leg_envelope;
pub mod legs;
pub mod metrics;
pub mod plant;
pub mod platform_choice;
pub mod plausibility;
pub mod prior;
pub mod recording;
pub mod reference;
pub mod report;
pub mod runner;
pub mod simulate_runs;
pub mod sixdof;
pub mod sixdof_bench;
pub mod status;
pub mod summary;
pub mod trajectory;
pub mod washout;

pub use algorithm::{AlgorithmKind, CueingAlgorithm, PlatformCommand, StepDiagnostics};
pub use channel::{Channel, PerChannel};
pub use channel_drive::{ChannelDrive, ChannelSample};
pub use closed_loop::{ClosedLoop, Step, StepObserver, StepRecorder, Stepped, run_loop};
pub use config::{
    CanalPreset, CueingConfig, Limits, MpcSettings, OtolithPreset, PlatformConfig, ReferenceMode,
    Scaling, SolverKind, TiltAcceleration, ValidatedConfig, ValidatedPlatform, ValidatedWashout,
    VestibularConfig, WashoutConfig, Weights,
};
pub use controller::{MpcCueing, make_solver};
pub use envelope::Envelope;
pub use error::CueingError;
pub use metrics::Metrics;
pub use plant::{McaPlant, PlantSim, VestibularModels};
pub use plausibility::{ImplausiblePolicy, Plausibility, SampleGuard};
pub use recording::{MotionCommand, MotionSample, Recording};
pub use reference::{ReferenceGenerator, reference_sequence, reference_sequence_with};
pub use runner::{Simulation, run_closed_loop, simulate, simulate_observed, simulate_washout};
pub use trajectory::Trajectory;
pub use washout::Washout;
