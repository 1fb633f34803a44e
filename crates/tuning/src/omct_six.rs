//! The OMCT of a whole 6-DoF platform through one channel: the coupled leg-constrained MPC
//! (`limits = "legs"`) and the 6-DoF washout on the same platform (docs/omct.md, "Leg
//! constraints").
//!
//! With the certified box every channel is its own closed loop, and [`Omct::measure_mpc`]
//! measures each channel's MPC alone. With `limits = "legs"` the channels are one QP (the legs
//! couple them) and the leg-space envelope supervises all of them together, so a channel's
//! response can only be measured on the whole platform: [`SixDofChannel`] feeds each OMCT input
//! (one axis of one channel, [`Channel::embed`]: every other axis at rest) to a
//! [`SixDof`] and returns that channel's command; the OMCT's closed loop of the channel
//! ([`Omct::new`]) measures it as it measures a channel algorithm. Every commanded pose is
//! checked by exact inverse kinematics ([`SixDofChannel::leg_violations`],
//! [`crate::omct::OmctRun::leg_violations`]).

use crate::error::TuningError;
use crate::omct::{LimitActivity, Omct, OmctProbe, OmctReport};
use mca_cueing::algorithm::{CueingAlgorithm, PlatformCommand, StepDiagnostics};
use mca_cueing::channel::Channel;
use mca_cueing::channel_drive::ChannelSample;
use mca_cueing::error::CueingError;
use mca_cueing::sixdof::{self, SixDof, ValidatedSixDof};
use mca_hexapod::Pose;

/// A 6-DoF algorithm seen through one channel: the OMCT's probe of a whole platform (module
/// docs).
#[derive(Debug)]
pub struct SixDofChannel<A> {
    six: SixDof<A>,
    channel: Channel,
    /// The stroke the legs may use, from the neutral length to `[L_min + m, L_max − m]`.
    neutral: [f64; 6],
    stroke: (f64, f64),
    half_widths: [f64; 6],
    leg_violations: usize,
}

impl<A: CueingAlgorithm> SixDofChannel<A> {
    /// `six` on `cfg`'s platform, driven and read through `channel`.
    ///
    /// # Errors
    /// The hexapod's errors.
    pub fn new(
        six: SixDof<A>,
        cfg: &ValidatedSixDof,
        channel: Channel,
    ) -> Result<Self, CueingError> {
        let g = cfg.geometry();
        let act = g.actuators();
        let m = sixdof::STROKE_MARGIN;
        Ok(Self {
            six,
            channel,
            neutral: g.leg_lengths(&Pose::NEUTRAL)?,
            stroke: (act.min_length + m, act.max_length - m),
            half_widths: *cfg.half_widths(),
            leg_violations: 0,
        })
    }

    /// Steps since the last reset at which a leg was outside its stroke or beyond its speed or
    /// acceleration ([`mca_cueing::sixdof::SixDofStep::leg_violation`]).
    pub fn leg_violations(&self) -> usize {
        self.leg_violations
    }

    /// The 6-DoF algorithm.
    pub fn inner(&self) -> &SixDof<A> {
        &self.six
    }
}

impl<A: CueingAlgorithm> CueingAlgorithm for SixDofChannel<A> {
    fn step(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        self.six.step(&self.channel.embed(sample))?;
        let st = self.six.last();
        self.leg_violations += usize::from(st.leg_violation);
        Ok(st.commands[self.channel.index()])
    }

    fn reset(&mut self) {
        self.six.reset();
        self.leg_violations = 0;
    }

    fn name(&self) -> &str {
        self.six.name()
    }

    fn diagnostics(&self) -> StepDiagnostics {
        self.six.last().diagnostics[self.channel.index()]
    }
}

impl<A: CueingAlgorithm> OmctProbe for SixDofChannel<A> {
    /// The platform's limits: the use of a leg's checked stroke `[L_min + m, L_max − m]` from
    /// its neutral length, and of each axis's own limit; active when one is at 1 − 1e-6 or
    /// beyond, when the leg-space envelope replaced the command, when a channel's QP was
    /// infeasible, or — the coupled QP of legs mode — when a constraint row of its last solve
    /// was active (any row over the horizon: an input, a rate, a channel output or a leg
    /// length; reported with usage 1 and its prediction step).
    fn activity(&mut self) -> LimitActivity {
        if let Some(c) = self.six.coupler() {
            if let Some(r) = c.active_set().first() {
                let (limit, step) = c.row_kind(r.row);
                return LimitActivity {
                    active: true,
                    usage: 1.0,
                    limit,
                    step,
                };
            }
        }
        let st = self.six.last();
        let mut a = LimitActivity {
            active: st.leg_envelope || st.diagnostics.iter().any(|d| d.infeasible),
            usage: 0.0,
            limit: if st.leg_envelope { "leg envelope" } else { "" },
            step: None,
        };
        for (j, &l) in st.legs.iter().enumerate() {
            let n = self.neutral[j];
            let u = if l >= n {
                (l - n) / (self.stroke.1 - n)
            } else {
                (n - l) / (n - self.stroke.0)
            };
            if u > a.usage {
                (a.usage, a.limit) = (u, "leg stroke");
            }
        }
        const AXES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
        for (k, (q, h)) in st.pose.iter().zip(&self.half_widths).enumerate() {
            let u = q.abs() / h;
            if u > a.usage {
                (a.usage, a.limit) = (u, AXES[k]);
            }
        }
        a.active |= a.usage >= 1.0 - 1e-6;
        a
    }

    fn leg_violations(&self) -> usize {
        self.leg_violations
    }
}

impl Omct {
    /// [`measure`](Omct::measure) of the 6-DoF MPC of `cfg` (every channel's MPC, with
    /// `limits = "legs"` the coupled leg-constrained QP and the leg-space envelope) through the
    /// channel tested, calling `on_run` as each run starts.
    ///
    /// # Errors
    /// [`TuningError::InvalidOmctSetting`] naming `reference` if a channel previews (the
    /// 6-DoF OMCT has no preview of the other channels' inputs); the MPC's errors and the
    /// closed loop's.
    pub fn measure_six_dof_mpc(
        &self,
        cfg: &ValidatedSixDof,
        on_run: impl Fn() + Sync,
    ) -> Result<OmctReport, TuningError> {
        if let Some(c) = Channel::ALL
            .into_iter()
            .find(|&c| cfg.channel(c).reference() == mca_cueing::config::ReferenceMode::Preview)
        {
            return Err(crate::omct::invalid(
                "reference",
                format!("{c}: preview"),
                "a reference without preview on every channel of a 6-DoF OMCT",
            ));
        }
        self.measure(|_| {
            on_run();
            SixDofChannel::new(sixdof::mpc(cfg)?, cfg, self.channel())
        })
    }

    /// [`measure`](Omct::measure) of the 6-DoF washout of `params` on `cfg`'s platform
    /// ([`sixdof::washout`]: each channel's washout inside its limits, with
    /// `limits = "legs"` under the leg-space envelope) through the channel tested.
    ///
    /// # Errors
    /// The washout's errors and the closed loop's.
    pub fn measure_six_dof_washout(
        &self,
        cfg: &ValidatedSixDof,
        params: &mca_cueing::config::ValidatedWashout,
        on_run: impl Fn() + Sync,
    ) -> Result<OmctReport, TuningError> {
        let params = *params.config();
        self.measure(|_| {
            on_run();
            SixDofChannel::new(sixdof::washout(cfg, &params)?, cfg, self.channel())
        })
    }
}
