//! The platform with one active channel: a single-channel configuration (`mca simulate`
//! without `--channels all`, `mca live --channels longitudinal`) runs as the 6-DoF algorithm
//! whose other three channels are [`Still`] ([`SixDof::one_channel`]), so its poses are checked
//! by the same inverse kinematics and position box as every 6-DoF step ([`SixDof::step`]).
//! [`run_channel`] runs it over a channel's drive and records the active channel's closed loop
//! ([`LoopRecorder`]) and the hexapod check of the poses ([`HexapodCheck`]).

use super::SixDof;
use crate::algorithm::{CoupledStep, CueingAlgorithm, PlatformCommand, StepDiagnostics};
use crate::channel::Channel;
use crate::channel_drive::{ChannelDrive, ChannelSample};
use crate::closed_loop::{ClosedLoop, LoopRecorder, Step, StepObserver, StepRecorder, run_loop};
use crate::config::ValidatedPlatform;
use crate::error::CueingError;
use crate::trajectory::{HexapodCheck, PositionBoxCheck, Trajectory};
use mca_hexapod::{Geometry, LegRates, Pose};

/// A channel algorithm that never moves the platform: the inactive channels of
/// [`SixDof::one_channel`]. It validates its sample like every algorithm and commands zero.
/// (The platform does not step its inactive channels: [`SixDof::active`].)
#[derive(Clone, Copy, Debug, Default)]
pub struct Still;

impl CueingAlgorithm for Still {
    fn step(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        sample.validate()?;
        Ok(PlatformCommand::default())
    }
    fn reset(&mut self) {}
    fn name(&self) -> &str {
        "still"
    }
}

impl From<Still> for Box<dyn CueingAlgorithm + Send> {
    fn from(s: Still) -> Self {
        Box::new(s)
    }
}

impl From<Still> for Box<dyn CueingAlgorithm> {
    fn from(s: Still) -> Self {
        Box::new(s)
    }
}

/// One channel of a platform with one active channel: the active channel's algorithm `A`
/// (e.g. `&mut MpcCueing`: the platform borrows it) or [`Still`]. Every method is the one of
/// the algorithm it holds.
#[derive(Debug)]
pub enum ChannelSlot<A> {
    /// The active channel's algorithm.
    Active(A),
    /// An inactive channel.
    Still(Still),
}

impl<A> ChannelSlot<A> {
    /// The active channel's algorithm (`None` for [`ChannelSlot::Still`]).
    pub fn active_mut(&mut self) -> Option<&mut A> {
        match self {
            ChannelSlot::Active(a) => Some(a),
            ChannelSlot::Still(_) => None,
        }
    }
}

impl<A> From<Still> for ChannelSlot<A> {
    fn from(s: Still) -> Self {
        ChannelSlot::Still(s)
    }
}

impl<A: CueingAlgorithm> CueingAlgorithm for ChannelSlot<A> {
    fn step(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        match self {
            ChannelSlot::Active(a) => a.step(sample),
            ChannelSlot::Still(s) => s.step(sample),
        }
    }
    fn reset(&mut self) {
        match self {
            ChannelSlot::Active(a) => a.reset(),
            ChannelSlot::Still(s) => s.reset(),
        }
    }
    fn name(&self) -> &str {
        match self {
            ChannelSlot::Active(a) => a.name(),
            ChannelSlot::Still(s) => s.name(),
        }
    }
    fn diagnostics(&self) -> StepDiagnostics {
        match self {
            ChannelSlot::Active(a) => a.diagnostics(),
            ChannelSlot::Still(s) => s.diagnostics(),
        }
    }
    fn coupled_step_mut(&mut self) -> Option<&mut dyn CoupledStep> {
        match self {
            ChannelSlot::Active(a) => a.coupled_step_mut(),
            ChannelSlot::Still(s) => s.coupled_step_mut(),
        }
    }
    fn propose(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        match self {
            ChannelSlot::Active(a) => a.propose(sample),
            ChannelSlot::Still(s) => s.propose(sample),
        }
    }
    fn commit(&mut self, replace: Option<PlatformCommand>) -> Result<PlatformCommand, CueingError> {
        match self {
            ChannelSlot::Active(a) => a.commit(replace),
            ChannelSlot::Still(s) => s.commit(replace),
        }
    }
    fn braking_command(&self) -> Option<PlatformCommand> {
        match self {
            ChannelSlot::Active(a) => a.braking_command(),
            ChannelSlot::Still(s) => s.braking_command(),
        }
    }
}

impl<A: CueingAlgorithm + From<Still>> SixDof<A> {
    /// The single-channel configuration `cfg` as the 6-DoF algorithm with one active channel:
    /// `algo` cues `cfg`'s channel, the other three are [`Still`] and are not stepped (their
    /// commands are zero, so their axes stay at neutral exactly). Every pose is checked against
    /// `geometry` and the position box of `cfg`'s limits: `translation_max` and `rotation_max` on
    /// the channel's translation and rotation axes ([`Channel::hexapod_axes`]; surge and pitch
    /// on the longitudinal channel), 0 on the other axes. Named `algo`'s name.
    ///
    /// # Errors
    /// As [`SixDof::new`].
    pub fn one_channel(
        cfg: &ValidatedPlatform,
        algo: A,
        geometry: Geometry,
    ) -> Result<Self, CueingError> {
        let channel = cfg.channel();
        let l = cfg.limits();
        let mut half_widths = [0.0; 6];
        let (t, r) = channel.hexapod_axes();
        if let Some(a) = t {
            half_widths[a.index()] = l.translation_max;
        }
        if let Some(a) = r {
            half_widths[a.index()] = l.rotation_max;
        }
        let name = algo.name().to_string();
        let mut algo = Some(algo);
        let channels = Channel::ALL.map(|c| {
            let mine = if c == channel { algo.take() } else { None };
            mine.unwrap_or_else(|| A::from(Still))
        });
        let mut six = SixDof::new(name, channels, cfg.dt(), geometry, half_widths)?;
        six.active = Channel::ALL.map(|c| c == channel);
        Ok(six)
    }
}

/// Run the platform `algo` over a channel's drive (after [`SixDof::reset`]): each sample drives
/// the channel of `closed_loop` ([`Channel::embed`]; every other channel at rest), the channel's
/// closed loop ([`ClosedLoop::recorder`]) records its trajectory from the channel's own command,
/// diagnostics and step time ([`super::SixDofStep::channel_us`]), and the trajectory's
/// [`Trajectory::hexapod`] is the platform's check of the pose of every row
/// ([`SixDof::step`]): the neutral pose at rest at `t_0`, and at `t_k` the pose step `k − 1`
/// led to (the pose after the last step is not a row: [`super::SixDofRun`] counts it). With
/// [`SixDof::one_channel`] of the closed loop's configuration this is a single-channel run on
/// the one platform ([`crate::runner::run_closed_loop`]).
///
/// # Errors
/// The drive's `dt` is not the closed loop's; the first error of a step or of the recorder.
pub fn run_channel<A, O>(
    algo: &mut SixDof<A>,
    drive: &ChannelDrive,
    closed_loop: &ClosedLoop,
    obs: &mut O,
) -> Result<Trajectory, CueingError>
where
    A: CueingAlgorithm,
    O: StepObserver<SixDof<A>> + ?Sized,
{
    closed_loop.check_dt(drive.dt())?;
    let channel = closed_loop.channel();
    let name = algo.channels()[channel.index()].name().to_string();
    let mut rec = ChannelRecorder::new(channel, closed_loop.recorder(&name, drive.len())?, algo)?;
    run_loop(
        algo,
        drive.len(),
        |k| channel.embed(&drive.sample(k)),
        &mut rec,
        obs,
    )?;
    let mut trajectory = rec.rec.finish();
    trajectory.hexapod = Some(rec.check);
    trajectory.position_box = Some(rec.position_box);
    Ok(trajectory)
}

/// What [`run_channel`] records of each step: the channel's closed loop, the hexapod check and
/// the position box check.
struct ChannelRecorder {
    channel: Channel,
    rec: LoopRecorder,
    check: HexapodCheck,
    position_box: PositionBoxCheck,
    // The check of the pose at `t_k`, row `k`'s: the last step's (neutral at rest before the
    // first), and whether a position is outside the box.
    at_t: ([f64; 6], LegRates, bool, bool),
}

impl ChannelRecorder {
    /// The recorder of `channel`'s loop `rec` on the platform of `algo`.
    fn new<A>(channel: Channel, rec: LoopRecorder, algo: &SixDof<A>) -> Result<Self, CueingError> {
        let act = algo.geometry.actuators();
        let neutral = algo.geometry.leg_lengths(&Pose::NEUTRAL)?;
        let outside = neutral
            .iter()
            .any(|&l| l < act.min_length || l > act.max_length);
        Ok(Self {
            channel,
            rec,
            check: HexapodCheck {
                min_leg: f64::INFINITY,
                max_leg: f64::NEG_INFINITY,
                leg_min_allowed: act.min_length,
                leg_max_allowed: act.max_length,
                leg_speed_allowed: act.max_speed,
                leg_acceleration_allowed: act.max_acceleration,
                ..HexapodCheck::default()
            },
            position_box: PositionBoxCheck {
                half_widths: algo.half_widths,
                violations: 0,
            },
            at_t: (neutral, LegRates::default(), outside, false),
        })
    }

    /// Count the check of row `k`'s pose ([`ChannelRecorder::at_t`]).
    fn count_row(&mut self) {
        let (legs, r, bad, out_of_box) = &self.at_t;
        self.position_box.violations += usize::from(*out_of_box);
        let c = &mut self.check;
        for &l in legs {
            c.min_leg = c.min_leg.min(l);
            c.max_leg = c.max_leg.max(l);
        }
        for i in 0..6 {
            c.max_leg_speed = c.max_leg_speed.max(r.speed[i].abs());
            c.max_leg_acceleration = c.max_leg_acceleration.max(r.acceleration[i].abs());
        }
        c.speed_violations += usize::from(r.speed_violation);
        c.acceleration_violations += usize::from(r.acceleration_violation);
        c.violations += usize::from(*bad);
    }
}

impl<A: CueingAlgorithm> StepRecorder<SixDof<A>> for ChannelRecorder {
    fn record(&mut self, algo: &SixDof<A>, step: &Step<'_, SixDof<A>>) -> Result<(), CueingError> {
        let (st, i) = (step.diagnostics, self.channel.index());
        self.rec.record(
            &self.channel.project(step.sample),
            st.commands[i],
            st.diagnostics[i],
            st.channel_us[i],
            algo.channels()[i].name(),
        )?;
        self.count_row();
        self.at_t = (
            st.legs,
            st.leg_rates,
            st.leg_violation,
            st.cartesian_violation,
        );
        Ok(())
    }
}
