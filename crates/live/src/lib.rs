//! Real-time I/O for motion cueing: telemetry sources, platform sinks and the fixed-rate loop.
//!
//! I/O stays out of `mca-cueing`: this crate decodes what a driving simulator sends
//! ([`telemetry::Decoder`]), runs the 6-DoF cueing controller of `mca_cueing::sixdof`
//! ([`controller::Controller`]) at a fixed rate, and encodes what a motion platform controller
//! expects.
//!
//! ```text
//! game ─UDP─► Source ─► Decoder ─► Core::receive (validate, count, hold)
//!                                   Core::step every dt: ramp / 6-DoF controller / neutral return
//!                                   ─► 4 channel envelopes ─► pose (6 axes), legs ─► Sink ─UDP─► platform
//! ```
//!
//! * [`generic`]: the documented generic telemetry packet; [`formats`]: game formats.
//! * [`source`]: the [`Source`] trait, UDP and in-memory sources, format lookup
//!   ([`source::decoder_for`]).
//! * [`sink`]: the [`Sink`] trait, the binary pose/legs packet, the text template, the COBS
//!   frame, the UDP sink; [`serial`]: the serial sink (the same encodings on a serial port).
//! * [`controller`]: the [`Controller`]: the 6-DoF MPC or washout, or a longitudinal
//!   controller as the 6-DoF algorithm with one active channel.
//! * [`rt`]: the deterministic [`rt::Core`] and the real-time [`rt::run`] with its
//!   [`clock::Clock`] ([`clock`]: the real spin clock and the simulated one); [`safety`]: ramp,
//!   loss, neutral return; [`record`]: `--record`.
//! * [`report`]: what the loop tells its operator: status line, notices, summary, the
//!   problems a run survived, the bench's `--json` line.
//! * [`setup`]: what the live commands set up from their options: the destination, the output
//!   encoding, the loop's options, the controller of a configuration file;
//!   [`bench_rig`]: the stand-in game and platform of `mca bench-live`; [`session`]: the work of
//!   `mca live`, `mca send` and `mca bench-live` once the controller is built.
//!
//! ```
//! use mca_cueing::sixdof::SixDofConfig;
//! use mca_cueing::Recording;
//! use mca_live::generic::GenericEncoder;
//! use mca_live::rt::{Core, CoreSettings};
//! use mca_live::{Controller, Encoder};
//!
//! let cfg = SixDofConfig::default().with_horizons(60, 3).validate()?;
//! let mut core = Core::with_controller(Controller::mpc(&cfg)?,
//!     mca_live::source::decoder_for("generic")?, CoreSettings::default())?;
//! let lap = Recording::builtin_lap(cfg.dt())?.truncated(300)?;
//! let (mut enc, mut buf) = (GenericEncoder::default(), Vec::new());
//! for (k, s) in lap.samples().enumerate() {
//!     let t = k as f64 * cfg.dt();
//!     enc.encode(&mca_live::replay::telemetry_of_motion(&s), &mut buf)?;
//!     core.receive(&buf, t);
//!     let out = core.step(t)?;
//!     for (q, h) in out.pose.iter().zip(cfg.half_widths()) {
//!         assert!(q.abs() <= h * (1.0 + 1e-9));
//!     }
//! }
//! assert_eq!(core.counters().accepted, 300);
//! assert_eq!(core.counters().legs, 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bench_rig;
pub mod clock;
pub mod controller;
pub mod error;
pub mod formats;
pub mod generic;
pub mod record;
pub mod replay;
pub mod report;
pub mod rt;
pub mod safety;
pub mod serial;
pub mod session;
pub mod setup;
pub mod sink;
pub mod source;
pub mod stats;
pub mod telemetry;

pub use controller::{ChannelSet, Controller, Still};
pub use error::LiveError;
pub use rt::{Core, CoreSettings, LoopMode, RunOptions, Sampling};
pub use sink::{OutputFormat, OutputKind, PlatformOutput, Sink, Template, TemplateError};
pub use source::{Source, decoder_for, encoder_for};
pub use telemetry::{Decoder, Encoder, Telemetry};
