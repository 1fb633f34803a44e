//! The [`CueingAlgorithm`] trait: anything that maps vehicle samples to platform commands.
//!
//! The closed-loop runner ([`crate::run_closed_loop`]), the metrics and the plots accept any
//! implementation, so the MPC-based MCA ([`crate::MpcCueing`]) and e.g. a classical washout
//! filter are evaluated the same way.

use crate::channel::Channel;
use crate::error::CueingError;
use crate::motion::MotionCommand;
use crate::scenario::VehicleSample;
use serde::{Deserialize, Serialize};

/// Which cueing algorithm: the MPC-based MCA ([`crate::MpcCueing`]) or the classical washout
/// filter ([`crate::Washout`]).
///
/// With feature `clap` it is a `clap::ValueEnum` (`mca simulate --algorithm`, `mca live
/// --algorithm`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum AlgorithmKind {
    /// The MPC-based motion cueing algorithm (the paper's).
    #[default]
    #[cfg_attr(
        feature = "clap",
        value(help = "The MPC-based motion cueing algorithm (the paper's)")
    )]
    Mpc,
    /// The classical washout filter (Reid & Nahon), the field's baseline.
    #[cfg_attr(
        feature = "clap",
        value(help = "The classical washout filter (Reid & Nahon), the field's baseline")
    )]
    Washout,
}

impl AlgorithmKind {
    /// `"mpc"` or `"washout"`.
    pub fn as_str(self) -> &'static str {
        match self {
            AlgorithmKind::Mpc => "mpc",
            AlgorithmKind::Washout => "washout",
        }
    }
}

/// The command a cueing algorithm sends to the platform for one sample period: held over
/// `[t_k, t_k + dt)` (zero-order hold), the inputs `u = [a_x, ω_θ]` of the MCA plant (docs/model.md §3).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlatformCommand {
    /// Platform surge acceleration (m/s²).
    pub a_x: f64,
    /// Platform pitch rate (rad/s).
    pub w_pitch: f64,
}

/// Per-step diagnostics an algorithm may report (solver iterations, softened constraints).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepDiagnostics {
    /// QP iterations of this step (0 for an algorithm without a solver).
    pub iterations: usize,
    /// `true` if the hard-constrained problem was infeasible at this step and a fallback
    /// (softened constraints) produced the command.
    pub infeasible: bool,
    /// Objective value of the solved problem (NaN if not applicable).
    pub objective: f64,
    /// Largest output-constraint slack the softened fallback accepted (0 when the hard problem
    /// was solved): the worst *predicted* violation of a workspace limit at this step.
    pub max_slack: f64,
    /// `true` if the safety envelope ([`crate::envelope`]) changed the command the algorithm
    /// wanted, to keep the platform stoppable inside its limits.
    pub envelope: bool,
    /// `true` if the vehicle sample was physically implausible and the plausibility guard
    /// ([`crate::plausibility::Plausibility`]) clipped or replaced it before use.
    pub implausible: bool,
}

/// A motion cueing algorithm in streaming form: one call per vehicle sample, in time order.
///
/// Implementations must not allocate in [`CueingAlgorithm::step`], must reject non-finite
/// samples with [`CueingError::NonFiniteSample`] without changing their state, and must never
/// return a non-finite command.
pub trait CueingAlgorithm {
    /// Consume the vehicle sample at `t_k` and return the platform command for `[t_k, t_k + dt)`.
    fn step(&mut self, sample: &VehicleSample) -> Result<PlatformCommand, CueingError>;

    /// Return to the initial state: platform at rest in the neutral pose, filters at rest.
    fn reset(&mut self);

    /// Short name for reports and plot legends.
    fn name(&self) -> &str;

    /// Diagnostics of the last successful [`CueingAlgorithm::step`].
    fn diagnostics(&self) -> StepDiagnostics {
        StepDiagnostics {
            objective: f64::NAN,
            ..StepDiagnostics::default()
        }
    }

    /// The MPC controller this algorithm is or wraps (`None` by default): the 6-DoF coupled QP
    /// ([`crate::legs`]) steps the channel MPCs through it.
    fn mpc_cueing_mut(&mut self) -> Option<&mut crate::controller::MpcCueing> {
        None
    }

    /// The first half of a step for a supervisor that may replace the command (the 6-DoF
    /// leg-space envelope, [`crate::leg_envelope`]): consume the sample and return the command
    /// the algorithm (and its own safety envelope) would send, without committing it; then
    /// [`CueingAlgorithm::commit`] once. The default refuses (an algorithm that cannot be
    /// supervised; [`CueingAlgorithm::braking_command`] is `None` for it).
    ///
    /// # Errors
    /// As [`CueingAlgorithm::step`]; [`CueingError::InvalidConfig`] by default.
    fn propose(&mut self, _sample: &VehicleSample) -> Result<PlatformCommand, CueingError> {
        Err(unsupervised(self.name()))
    }

    /// Send the proposed command, or `replace` instead (through the algorithm's own safety
    /// envelope, counted as an envelope intervention); returns what was sent.
    ///
    /// # Errors
    /// No step proposed; [`CueingError::InvalidConfig`] by default.
    fn commit(
        &mut self,
        _replace: Option<PlatformCommand>,
    ) -> Result<PlatformCommand, CueingError> {
        Err(unsupervised(self.name()))
    }

    /// The next command of the braking policy of the algorithm's safety envelope from its
    /// committed state ([`crate::envelope::Envelope::stop_command`]); `None` for an algorithm
    /// that cannot be supervised (the default).
    fn braking_command(&self) -> Option<PlatformCommand> {
        None
    }
}

/// The error of [`CueingAlgorithm::propose`] and [`CueingAlgorithm::commit`] by default.
fn unsupervised(name: &str) -> CueingError {
    crate::error::field_err(
        "limits",
        name,
        "the leg-space envelope (limits = \"legs\") needs an algorithm that proposes and \
         commits its steps (the MPC, the washout)",
    )
}

impl<T: CueingAlgorithm + ?Sized> CueingAlgorithm for Box<T> {
    fn step(&mut self, sample: &VehicleSample) -> Result<PlatformCommand, CueingError> {
        (**self).step(sample)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn name(&self) -> &str {
        (**self).name()
    }
    fn diagnostics(&self) -> StepDiagnostics {
        (**self).diagnostics()
    }
    fn mpc_cueing_mut(&mut self) -> Option<&mut crate::controller::MpcCueing> {
        (**self).mpc_cueing_mut()
    }
    fn propose(&mut self, sample: &VehicleSample) -> Result<PlatformCommand, CueingError> {
        (**self).propose(sample)
    }
    fn commit(&mut self, replace: Option<PlatformCommand>) -> Result<PlatformCommand, CueingError> {
        (**self).commit(replace)
    }
    fn braking_command(&self) -> Option<PlatformCommand> {
        (**self).braking_command()
    }
}

/// A borrowed algorithm is an algorithm (e.g. to wrap one for a while without giving it up).
impl<T: CueingAlgorithm + ?Sized> CueingAlgorithm for &mut T {
    fn step(&mut self, sample: &VehicleSample) -> Result<PlatformCommand, CueingError> {
        (**self).step(sample)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn name(&self) -> &str {
        (**self).name()
    }
    fn diagnostics(&self) -> StepDiagnostics {
        (**self).diagnostics()
    }
    fn mpc_cueing_mut(&mut self) -> Option<&mut crate::controller::MpcCueing> {
        (**self).mpc_cueing_mut()
    }
    fn propose(&mut self, sample: &VehicleSample) -> Result<PlatformCommand, CueingError> {
        (**self).propose(sample)
    }
    fn commit(&mut self, replace: Option<PlatformCommand>) -> Result<PlatformCommand, CueingError> {
        (**self).commit(replace)
    }
    fn braking_command(&self) -> Option<PlatformCommand> {
        (**self).braking_command()
    }
}

/// Where a channel's command goes in the 6-DoF command.
impl Channel {
    /// Write the channel's command (channel frame) into the 6-DoF command (body frame); the
    /// unused half of the vertical and yaw channels is dropped.
    pub fn write_command(self, cmd: &PlatformCommand, out: &mut MotionCommand) {
        match self {
            Channel::Longitudinal => {
                out.a[0] = cmd.a_x;
                out.w[1] = cmd.w_pitch;
            }
            Channel::Lateral => {
                out.a[1] = cmd.a_x;
                out.w[0] = self.rotation_sign() * cmd.w_pitch;
            }
            Channel::Vertical => out.a[2] = cmd.a_x,
            Channel::Yaw => out.w[2] = cmd.w_pitch,
        }
    }
}
