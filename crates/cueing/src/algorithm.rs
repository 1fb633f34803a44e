//! The [`CueingAlgorithm`] trait: anything that maps vehicle samples to platform commands.
//!
//! The closed-loop runner ([`crate::run_closed_loop`]), the metrics and the plots accept any
//! implementation, so the MPC-based MCA ([`crate::MpcCueing`]) and e.g. a classical washout
//! filter are evaluated the same way.

use crate::channel::Channel;
use crate::channel_drive::ChannelSample;
use crate::error::CueingError;
use crate::recording::MotionCommand;
use mca_mpc::Reference;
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
    fn step(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError>;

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

    /// The split step this algorithm offers a coupled QP ([`CoupledStep`]; `None` by default):
    /// the MPC's ([`crate::MpcCueing`]), through which the 6-DoF coupled QP ([`crate::legs`])
    /// steps the channel MPCs.
    fn coupled_step_mut(&mut self) -> Option<&mut dyn CoupledStep> {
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
    fn propose(&mut self, _sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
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

/// A solved first move for [`crate::MpcCueing::finish`] and [`CoupledStep::propose_move`]: `Δu(k)` (length of the MPC's inputs) and
/// what the solver reported.
#[derive(Clone, Copy, Debug)]
pub struct SolvedMove<'a> {
    /// The first move `Δu(k)`.
    pub du: &'a [f64],
    /// Whether the softened QP gave it (counted as an infeasible step).
    pub soft: bool,
    /// Solver iterations.
    pub iterations: usize,
    /// Largest output slack of the softened solution (0 for a hard solution).
    pub max_slack: f64,
}

/// A channel controller whose step a caller can split around its own solve of the controller's
/// QP: the 6-DoF coupled QP ([`crate::legs`]) prepares every channel, stacks their QPs with the
/// leg rows, solves once and hands each channel its first move. The MPC ([`crate::MpcCueing`])
/// is one ([`CueingAlgorithm::coupled_step_mut`]); the caller commits the proposed commands with
/// [`CueingAlgorithm::commit`].
pub trait CoupledStep {
    /// Check the sample and set up this step's QP (the MPC: [`crate::MpcCueing::prepare`]).
    ///
    /// # Errors
    /// A bad sample, a preview beyond the recording.
    fn prepare(&mut self, sample: &ChannelSample) -> Result<(), CueingError>;

    /// The QP of the prepared step: the plant state, the previous input, the reference over
    /// the horizon and the input targets, if any ([`crate::MpcCueing::qp_data`]).
    fn qp_data(&self) -> (&[f64], &[f64], Reference<'_>, Option<&[f64]>);

    /// The command for the solved first move (`None`: no solution), through the controller's
    /// safety envelope, without committing it ([`crate::MpcCueing::propose_move`]).
    fn propose_move(&mut self, solved: Option<SolvedMove<'_>>) -> PlatformCommand;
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
    fn step(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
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
    fn coupled_step_mut(&mut self) -> Option<&mut dyn CoupledStep> {
        (**self).coupled_step_mut()
    }
    fn propose(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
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
    fn step(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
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
    fn coupled_step_mut(&mut self) -> Option<&mut dyn CoupledStep> {
        (**self).coupled_step_mut()
    }
    fn propose(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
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
