//! The controller a live [`crate::Core`] runs: the 6-DoF algorithm of `mca_cueing::sixdof`
//! ([`SixDof`]: one cueing algorithm per channel, the channels' projections of the vehicle
//! sample and their commands in the body frame), with the limits of each channel's safety
//! envelope in the loop.
//!
//! * [`Controller::mpc`]: the four channel MPCs of a 6-DoF configuration
//!   ([`mca_cueing::sixdof::channel_mpcs`], what `mca simulate --channels all` runs).
//! * [`Controller::washout`]: the classical washout on every channel (as
//!   [`mca_cueing::sixdof::washout`]).
//! * [`Controller::longitudinal`]: a longitudinal configuration (surge and pitch only, what
//!   `mca live` ran before it drove six degrees of freedom): the **same** 6-DoF algorithm with
//!   one active channel ([`SixDof::one_channel`], as every single-channel run of
//!   `mca_cueing::runner`); the lateral, vertical and yaw channels are [`Still`] (zero
//!   commands), so their axes stay at neutral exactly.
//!
//! The preview reference reads the future of a recording and cannot run live: every
//! constructor refuses it, naming the channel.

use crate::error::LiveError;
pub use mca_cueing::sixdof::Still;
use mca_cueing::sixdof::{SixDof, ValidatedSixDof, channel_default, channel_mpcs, mpc_name};
use mca_cueing::{
    Channel, CueingAlgorithm, Limits, ReferenceMode, ValidatedConfig, Washout, WashoutConfig,
};
use mca_hexapod::Geometry;

/// The channels a live controller cues (`mca live --channels`): all four of a 6-DoF
/// configuration ([`Controller::mpc`], [`Controller::washout`]) or the longitudinal channel
/// alone of a longitudinal configuration ([`Controller::longitudinal`]).
///
/// Its names (`six`, `longitudinal`) are the same in serde and, with feature `clap`, as a
/// `clap::ValueEnum`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ChannelSet {
    /// All four channels (surge+pitch, sway+roll, heave, yaw) of the 6-DoF configuration.
    Six,
    /// The longitudinal channel (surge+pitch) alone, of a longitudinal configuration; the
    /// other axes stay at neutral.
    Longitudinal,
}

impl ChannelSet {
    /// The name: `six` or `longitudinal`.
    pub fn as_str(self) -> &'static str {
        match self {
            ChannelSet::Six => "six",
            ChannelSet::Longitudinal => "longitudinal",
        }
    }

    /// What the set cues, for a start line.
    pub fn describe(self) -> &'static str {
        match self {
            ChannelSet::Six => "6-DoF: longitudinal, lateral, vertical, yaw",
            ChannelSet::Longitudinal => "longitudinal channel only",
        }
    }
}

/// A boxed channel algorithm the loop can move to its thread.
pub type ChannelAlgorithm = Box<dyn CueingAlgorithm + Send>;

/// The 6-DoF algorithm of a live core and its channels' envelope limits (module docs).
pub struct Controller {
    pub(crate) algo: SixDof<ChannelAlgorithm>,
    pub(crate) limits: [Limits; 4],
    pub(crate) active: [bool; 4],
    pub(crate) dt: f64,
}

impl std::fmt::Debug for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Controller")
            .field("name", &self.algo.name())
            .field("active", &self.active)
            .field("dt", &self.dt)
            .finish()
    }
}

/// Refuse the preview reference (`channel` names the table in the message).
fn refuse_preview(cfg: &ValidatedConfig, channel: Option<Channel>) -> Result<(), LiveError> {
    if cfg.reference() == ReferenceMode::Preview {
        let at = channel.map_or(String::new(), |c| format!(" ({c} channel)"));
        return Err(LiveError::InvalidConfig {
            field: "reference",
            reason: format!(
                "the preview reference{at} reads the future of a recording and cannot run \
                 live; use constant, decay, decay-next or vehicle"
            ),
        });
    }
    Ok(())
}

impl Controller {
    /// Four channel algorithms (in [`Channel::ALL`] order) on the platform of `cfg` (its `dt`,
    /// geometry and certified box), each channel's envelope in the loop with that channel's
    /// limits. `name` is for reports.
    ///
    /// # Errors
    /// A channel in the preview reference; the cueing library's errors.
    pub fn six_dof(
        cfg: &ValidatedSixDof,
        name: impl Into<String>,
        channels: [ChannelAlgorithm; 4],
    ) -> Result<Self, LiveError> {
        for c in Channel::ALL {
            refuse_preview(cfg.channel(c), Some(c))?;
        }
        Ok(Self {
            algo: cfg.platform(name, channels)?,
            limits: Channel::ALL.map(|c| *cfg.channel(c).limits()),
            active: [true; 4],
            dt: cfg.dt(),
        })
    }

    /// The 6-DoF MPC of `cfg` ([`channel_mpcs`], named [`mpc_name`]).
    pub fn mpc(cfg: &ValidatedSixDof) -> Result<Self, LiveError> {
        for c in Channel::ALL {
            refuse_preview(cfg.channel(c), Some(c))?;
        }
        let mpcs = channel_mpcs(cfg, None)?;
        Self::six_dof(
            cfg,
            mpc_name(cfg),
            mpcs.map(|m| Box::new(m) as ChannelAlgorithm),
        )
    }

    /// The classical washout of `washout` on every channel, in the channel frame, each through
    /// the envelope of its channel's limits in `cfg` (as [`mca_cueing::sixdof::washout`]).
    pub fn washout(cfg: &ValidatedSixDof, washout: &WashoutConfig) -> Result<Self, LiveError> {
        let mut made = Vec::with_capacity(4);
        for c in Channel::ALL {
            let w = WashoutConfig {
                channel: c,
                ..*washout
            };
            let algo = Washout::new(&w.validate()?, cfg.dt())?.with_limits(cfg.channel(c).limits());
            made.push(Box::new(algo) as ChannelAlgorithm);
        }
        let channels: [ChannelAlgorithm; 4] = match made.try_into() {
            Ok(a) => a,
            Err(_) => unreachable!("one algorithm per channel"),
        };
        Self::six_dof(cfg, "washout6", channels)
    }

    /// A longitudinal controller `algo` of the configuration `cfg` (surge and pitch) as the
    /// 6-DoF algorithm with one active channel ([`SixDof::one_channel`]): the other three are
    /// [`Still`]; the position box of the pose check is `cfg`'s `translation_max` and
    /// `rotation_max` (the other axes 0). The inactive channels' envelopes take their shipped
    /// default limits ([`mca_cueing::sixdof::channel_default`]; their commands are zero, so they
    /// never act).
    ///
    /// # Errors
    /// The preview reference; a configuration of another channel; the cueing library's errors.
    pub fn longitudinal(
        cfg: &ValidatedConfig,
        algo: ChannelAlgorithm,
        geometry: &Geometry,
    ) -> Result<Self, LiveError> {
        refuse_preview(cfg, None)?;
        if cfg.channel() != Channel::Longitudinal {
            return Err(LiveError::InvalidConfig {
                field: "channel",
                reason: format!(
                    "a longitudinal controller needs a longitudinal configuration, got channel \
                     = \"{}\" (a 6-DoF configuration runs every channel)",
                    cfg.channel()
                ),
            });
        }
        let l = *cfg.limits();
        let algo = SixDof::one_channel(cfg, algo, geometry.clone())?;
        Ok(Self {
            active: algo.active(),
            algo,
            limits: Channel::ALL.map(|c| match c {
                Channel::Longitudinal => l,
                c => channel_default(c).limits,
            }),
            dt: cfg.dt(),
        })
    }

    /// The sample time (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The name for reports (`mpc6-570x18`, `washout6`, or the longitudinal algorithm's).
    pub fn name(&self) -> &str {
        self.algo.name()
    }
    /// Which channels (in [`Channel::ALL`] order) cue; the others command zero.
    pub fn active(&self) -> [bool; 4] {
        self.active
    }
    /// The envelope limits of `channel` (channel frame).
    pub fn limits(&self, channel: Channel) -> &Limits {
        &self.limits[channel.index()]
    }
    /// The 6-DoF algorithm.
    pub fn algorithm(&self) -> &SixDof<ChannelAlgorithm> {
        &self.algo
    }
}
