//! Six-degree-of-freedom cueing: one controller per channel, one platform.
//!
//! ```text
//! MotionSample ─► Channel::project ─► 4 × CueingAlgorithm (MPC or washout, channel frame)
//!              ─► MotionCommand (body frame) ─► pose integration ─► hexapod IK check (counted)
//! ```
//!
//! * **Channels.** The longitudinal (surge + pitch), lateral (sway + roll), vertical (heave) and
//!   yaw channels ([`crate::channel`]) are cued independently, each by its own condensed QP (the
//!   plant of each channel is the paper's, eq. 1–4 and 15, with the channel's per-axis vestibular
//!   models and tilt gain). Small-angle decoupling: with `|φ|, |θ| ≤ 0.1 rad` the cross terms of the
//!   gravity projection (`g·sinθ·cosφ` vs `gθ`) are below 0.5 % and are neglected, as in the
//!   classical washout.
//! * **Limits from the whole platform** ([`derive_box`], [`SixDofConfig::default`]). Axes that are
//!   each inside their limit can together push a leg out of its stroke. The per-channel
//!   position limits form a box `|q_k| ≤ h_k` about neutral that is **certified** against the
//!   hexapod's leg strokes by [`mca_hexapod::Geometry::check_box`] (a branch-and-bound proof on a
//!   Lipschitz bound of the inverse kinematics): every combination of positions inside the limits
//!   keeps every leg inside its stroke. The default box is the largest certified box (with a
//!   stroke margin) along a shape chosen by fidelity on training drives ([`BOX_SHAPE`], fractions
//!   of Table I's 0.15 m and 0.1047 rad on each axis). [`SixDofConfig::validate`] re-checks the
//!   box of any user configuration and rejects one that is not certified.
//! * **Pose.** The commands are integrated exactly as the channel plants integrate them
//!   (zero-order hold: `q ← q + v·dt + a·dt²/2`, `v ← v + a·dt`, `ρ ← ρ + ω·dt`) into the pose
//!   `(x, y, z, φ, θ, ψ)` at `t_{k+1}`, converted to the hexapod's frame (`y` left, `z` up, yaw nose
//!   left: [`Pose::from_body_axes`]) and checked by inverse kinematics at every step: leg lengths
//!   outside the stroke and positions outside the channel limits are counted
//!   ([`SixDofStep`], [`SixDofRun`]).
//! * **One active channel.** A single-channel configuration runs as this platform with its
//!   channel active and the other three [`Still`] ([`SixDof::one_channel`], [`run_channel`]):
//!   what `mca_cueing::runner`'s runs and a longitudinal live controller do.
//!
//! ```
//! use mca_cueing::sixdof::{SixDof, SixDofConfig};
//! use mca_cueing::Recording;
//! let cfg = SixDofConfig::default().with_horizons(60, 3).validate()?;
//! let drive = Recording::builtin_lap(cfg.dt())?.truncated(300)?;
//! let run = mca_cueing::sixdof::simulate(&cfg, &drive)?;
//! assert_eq!((run.leg_violations, run.cartesian_violations), (0, 0));
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::algorithm::{CueingAlgorithm, PlatformCommand, StepDiagnostics};
use crate::channel::Channel;
use crate::closed_loop::timed;
use crate::config::WashoutConfig;
use crate::controller::MpcCueing;
use crate::error::CueingError;
use crate::recording::{MotionCommand, MotionSample, Recording};
use crate::washout::Washout;
pub use mca_hexapod::GeometryPreset;
use mca_hexapod::{Geometry, LegRateMonitor, LegRates, Pose};

mod config;
mod limits;
mod one;
mod run;

use config::per_channel;
pub use config::{
    SixDofConfig, ValidatedSixDof, build_config, channel_default, read_channel_config,
};
pub use limits::{
    BOX_SHAPE, MIDSIZE_BOX, MIDSIZE_DEFAULTS, MIDSIZE_RATES, PlatformDefaults, SIMONA_DEFAULTS,
    SIX_DOF_VELOCITY, derive_box, derive_box_along, derive_rates,
};

pub use crate::actuators::STROKE_MARGIN;
pub use crate::leg_envelope::{BrakingState, LegEnvelope, LegEnvelopeStats};
pub use crate::legs::{
    LEGS_ACCELERATION, LEGS_AXES, LegsCoupler, LegsSettings, LegsStats, LimitsMode,
};
pub use one::{ChannelSlot, Still, run_channel};
pub use run::{SixDofRun, run, run_observed, simulate};

/// What one 6-DoF step did besides its command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SixDofStep {
    /// The pose `[x, y, z, φ, θ, ψ]` (body frame, m and rad) at `t_{k+1}`, after the command.
    pub pose: [f64; 6],
    /// The six actuator lengths (m) at that pose.
    pub legs: [f64; 6],
    /// Whether a leg is outside its stroke `[L_min, L_max]` at that pose, or its finite-difference
    /// speed or acceleration beyond the actuators' limits ([`SixDofStep::leg_rates`]).
    pub leg_violation: bool,
    /// The legs' finite-difference speeds and accelerations at this step and whether they
    /// violate the actuators' limits ([`mca_hexapod::LegRateMonitor`]).
    pub leg_rates: LegRates,
    /// Whether a position is outside its channel limit (tolerance 1e-9 relative).
    pub cartesian_violation: bool,
    /// Whether the leg-space envelope ([`crate::leg_envelope`], `limits = "legs"`) replaced the
    /// channels' command, because its state was not stoppable with every leg inside its stroke.
    pub leg_envelope: bool,
    /// The channels' commands (channel frame, [`Channel::project`]'s frame).
    pub commands: [PlatformCommand; 4],
    /// The channels' diagnostics.
    pub diagnostics: [StepDiagnostics; 4],
    /// Wall-clock time of each channel's step (µs; 0 for a channel that is not active,
    /// [`SixDof::active`]).
    pub channel_us: [f64; 4],
}

/// A 6-DoF cueing algorithm: one [`CueingAlgorithm`] per channel (in [`Channel::ALL`] order),
/// the pose integration and the inverse-kinematics check of every commanded pose.
pub struct SixDof<A> {
    channels: [A; 4],
    // Which channels step (the others command zero: [`SixDof::one_channel`]).
    active: [bool; 4],
    name: String,
    dt: f64,
    geometry: Geometry,
    half_widths: [f64; 6],
    // Body-frame positions and speeds `[x, y, z, φ, θ, ψ]` and their rates.
    pos: [f64; 6],
    vel: [f64; 3],
    last: SixDofStep,
    // Steps that returned a command since the reset.
    steps: usize,
    rates: LegRateMonitor,
    neutral_legs: [f64; 6],
    // The coupled QP of legs mode (`None`: each channel steps on its own).
    coupler: Option<Box<LegsCoupler>>,
    // The leg-space envelope of legs mode (`None`: the per-channel envelopes and the
    // certified box keep the legs inside).
    leg_envelope: Option<LegEnvelope>,
    leg_envelope_off: bool,
}

impl<A> std::fmt::Debug for SixDof<A> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SixDof")
            .field("name", &self.name)
            .field("dt", &self.dt)
            .finish()
    }
}

impl<A: CueingAlgorithm> SixDof<A> {
    /// The 6-DoF algorithm of four channel algorithms (in [`Channel::ALL`] order) at sample time
    /// `dt`, checked against `geometry` and the position box `half_widths` (order `x, y, z,
    /// roll, pitch, yaw`).
    ///
    /// # Errors
    /// `dt` not finite and positive.
    pub fn new(
        name: impl Into<String>,
        channels: [A; 4],
        dt: f64,
        geometry: Geometry,
        half_widths: [f64; 6],
    ) -> Result<Self, CueingError> {
        let neutral_legs = geometry.leg_lengths(&Pose::NEUTRAL)?;
        let rates = LegRateMonitor::new(&geometry, dt)?.at_rest(neutral_legs);
        Ok(Self {
            channels,
            active: [true; 4],
            name: name.into(),
            dt,
            geometry,
            half_widths,
            pos: [0.0; 6],
            vel: [0.0; 3],
            last: SixDofStep::default(),
            steps: 0,
            rates,
            neutral_legs,
            coupler: None,
            leg_envelope: None,
            leg_envelope_off: false,
        })
    }

    /// The channel algorithms.
    pub fn channels(&self) -> &[A; 4] {
        &self.channels
    }
    /// The channel algorithms, mutably (e.g. to load a preview).
    pub fn channels_mut(&mut self) -> &mut [A; 4] {
        &mut self.channels
    }
    /// Name for reports.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Which channels (in [`Channel::ALL`] order) step: all four, or the one of
    /// [`SixDof::one_channel`]. An inactive channel is not stepped; its command is zero.
    pub fn active(&self) -> [bool; 4] {
        self.active
    }
    /// What the last step did.
    pub fn last(&self) -> &SixDofStep {
        &self.last
    }
    /// The coupled leg-constrained QP (`limits = "legs"` with MPC channels; `None` otherwise).
    pub fn coupler(&self) -> Option<&LegsCoupler> {
        self.coupler.as_deref()
    }
    /// The leg-space envelope (`limits = "legs"`; `None` with the box).
    pub fn leg_envelope(&self) -> Option<&LegEnvelope> {
        self.leg_envelope.as_ref()
    }
    /// Switch the leg-space envelope off (`false`) or back on: for tests that show what it
    /// catches. With it off the channels' commands are sent as they are.
    pub fn set_leg_envelope_enabled(&mut self, on: bool) {
        self.leg_envelope_off = !on;
    }

    /// Consume a 6-DoF vehicle sample and return the platform command for `[t_k, t_k + dt)`.
    /// A non-finite sample is an error and changes nothing; otherwise every active channel steps
    /// (each keeps its own safety envelope, each timed: [`SixDofStep::channel_us`]), and the
    /// resulting pose is checked.
    ///
    /// # Errors
    /// A non-finite sample; [`CueingError::Stream`] naming the channel algorithm that returned a
    /// non-finite command (and the step's index since the reset); a channel's own errors.
    pub fn step(&mut self, sample: &MotionSample) -> Result<MotionCommand, CueingError> {
        sample.validate()?;
        let supervised = self.leg_envelope.is_some();
        self.step_channels(sample, supervised)?;
        self.last.leg_envelope = false;
        if supervised {
            self.supervise()?;
        }
        let mut cmd = MotionCommand::default();
        for (c, algo) in Channel::ALL.iter().zip(self.channels.iter()) {
            let u = &self.last.commands[c.index()];
            if !(u.a_x.is_finite() && u.w_pitch.is_finite()) {
                return Err(CueingError::Stream {
                    index: self.steps,
                    t: sample.t,
                    reason: format!("algorithm {} returned a non-finite command", algo.name()),
                });
            }
            c.write_command(u, &mut cmd);
            self.last.diagnostics[c.index()] = algo.diagnostics();
        }
        self.check_pose(&cmd)?;
        self.steps += 1;
        Ok(cmd)
    }

    /// The channels' half of a step: their commands (proposed only, when `supervised` by the
    /// leg-space envelope) and times in `self.last`.
    fn step_channels(
        &mut self,
        sample: &MotionSample,
        supervised: bool,
    ) -> Result<(), CueingError> {
        if let Some(coupler) = self.coupler.as_mut() {
            // One QP for all channels: its time is shared out equally in `channel_us`. The
            // coupler proposes the channels' steps; the leg-space envelope commits them.
            let mut out = [PlatformCommand::default(); 4];
            let (done, us) =
                timed(|| coupler.step(&mut self.channels, sample, &self.pos, &self.vel, &mut out));
            done?;
            self.last.channel_us = [us / 4.0; 4];
            self.last.commands = out;
        } else {
            for (c, algo) in Channel::ALL.iter().zip(self.channels.iter_mut()) {
                if !self.active[c.index()] {
                    self.last.channel_us[c.index()] = 0.0;
                    self.last.commands[c.index()] = PlatformCommand::default();
                    continue;
                }
                let (u, us) = timed(|| {
                    let s = c.project(sample);
                    match supervised {
                        true => algo.propose(&s),
                        false => algo.step(&s),
                    }
                });
                let u = u?;
                self.last.channel_us[c.index()] = us;
                self.last.commands[c.index()] = u;
            }
        }
        Ok(())
    }

    /// Integrate the held body-frame command `cmd` exactly (the channel plants' integrators)
    /// into the pose at `t_{k+1}` and check it: positions against the box, legs against their
    /// strokes and rates (`self.last`).
    fn check_pose(&mut self, cmd: &MotionCommand) -> Result<(), CueingError> {
        let dt = self.dt;
        for i in 0..3 {
            self.pos[i] += self.vel[i] * dt + 0.5 * cmd.a[i] * dt * dt;
            self.vel[i] += cmd.a[i] * dt;
            self.pos[3 + i] += cmd.w[i] * dt;
        }
        self.last.pose = self.pos;
        // Body-frame pose and box share the order x, y, z, roll, pitch, yaw.
        self.last.cartesian_violation = self
            .pos
            .iter()
            .zip(&self.half_widths)
            .any(|(q, h)| q.abs() > h * (1.0 + 1e-9) + 1e-12);
        let pose = Pose::from_body_axes(&self.pos);
        let (legs, rates, bad) = check_legs(&self.geometry, &mut self.rates, &pose)?;
        (self.last.legs, self.last.leg_rates, self.last.leg_violation) = (legs, rates, bad);
        Ok(())
    }

    /// Return every channel and the pose to rest.
    pub fn reset(&mut self) {
        for a in &mut self.channels {
            a.reset();
        }
        self.pos = [0.0; 6];
        self.vel = [0.0; 3];
        self.last = SixDofStep::default();
        self.steps = 0;
        self.rates.reset();
        self.rates = self.rates.clone().at_rest(self.neutral_legs);
        if let Some(c) = self.coupler.as_mut() {
            c.reset();
        }
        if let Some(e) = self.leg_envelope.as_mut() {
            e.reset();
        }
    }

    /// The leg-space envelope's half of a step in legs mode ([`crate::leg_envelope`]): the
    /// channels' proposed commands (`self.last.commands`) are sent if the state they lead to
    /// is stoppable with every leg inside its stroke; otherwise the stoppable blend nearest
    /// them towards the channels' braking commands. Commits every channel; what was sent is
    /// left in `self.last.commands`.
    fn supervise(&mut self) -> Result<(), CueingError> {
        let Some(env) = self.leg_envelope.as_mut() else {
            return Ok(());
        };
        let (pos, vel, dt) = (self.pos, self.vel, self.dt);
        let ok = |env: &LegEnvelope, cmds: &[PlatformCommand; 4]| {
            env.check(&BrakingState::after(&pos, &vel, &body_command(cmds), dt))
                .map(|c| c.stoppable)
        };
        let wanted = self.last.commands;
        let mut send = None;
        let (mut braked, mut unrecoverable) = (false, false);
        if !self.leg_envelope_off && !ok(env, &wanted)? {
            let mut brake = [PlatformCommand::default(); 4];
            for (b, a) in brake.iter_mut().zip(&self.channels) {
                // Checked when the envelope was built ([`ValidatedSixDof::platform`]).
                *b = a.braking_command().unwrap_or_default();
            }
            let mix = |l: f64| -> [PlatformCommand; 4] {
                std::array::from_fn(|i| PlatformCommand {
                    a_x: brake[i].a_x + l * (wanted[i].a_x - brake[i].a_x),
                    w_pitch: brake[i].w_pitch + l * (wanted[i].w_pitch - brake[i].w_pitch),
                })
            };
            if ok(env, &brake)? {
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..crate::leg_envelope::HALVINGS {
                    let m = 0.5 * (lo + hi);
                    if ok(env, &mix(m))? {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                braked = lo == 0.0;
                send = Some(mix(lo));
            } else {
                (braked, unrecoverable) = (true, true);
                send = Some(brake);
            }
        }
        for (i, a) in self.channels.iter_mut().enumerate() {
            self.last.commands[i] = a.commit(send.map(|s| s[i]))?;
        }
        if let Some(s) = send {
            // A channel's own envelope may move the replacement by its round-off tolerance:
            // what was sent is re-checked.
            let moved = s.iter().zip(&self.last.commands).any(|(x, y)| {
                (x.a_x - y.a_x).abs() > 1e-12 || (x.w_pitch - y.w_pitch).abs() > 1e-12
            });
            if moved && !ok(env, &self.last.commands)? {
                unrecoverable = true;
            }
        }
        env.count(send.is_some(), braked, unrecoverable);
        self.last.leg_envelope = send.is_some();
        Ok(())
    }
}

/// The legs of `geometry` at `pose`, their finite-difference rates (pushed into `rates`) and
/// whether they violate the actuators: a leg outside its stroke `[L_min, L_max]`, or beyond its
/// speed or acceleration limit. The leg check of every pose the platform commands
/// ([`SixDof::step`]).
fn check_legs(
    geometry: &Geometry,
    rates: &mut LegRateMonitor,
    pose: &Pose,
) -> Result<([f64; 6], LegRates, bool), CueingError> {
    let legs = geometry.leg_lengths(pose)?;
    let act = geometry.actuators();
    let r = rates.push(&legs);
    let outside = legs
        .iter()
        .any(|&l| l < act.min_length || l > act.max_length);
    Ok((
        legs,
        r,
        outside || r.speed_violation || r.acceleration_violation,
    ))
}

/// The body-frame command of four channel commands.
fn body_command(cmds: &[PlatformCommand; 4]) -> MotionCommand {
    let mut m = MotionCommand::default();
    for c in Channel::ALL {
        c.write_command(&cmds[c.index()], &mut m);
    }
    m
}

/// The four channel MPCs of a validated configuration, in [`Channel::ALL`] order; a channel in
/// `preview` mode reads its future from `preview` (without a recording it needs
/// [`MpcCueing::load_preview`] before stepping).
pub fn channel_mpcs(
    cfg: &ValidatedSixDof,
    preview: Option<&Recording>,
) -> Result<[MpcCueing; 4], CueingError> {
    per_channel(|c| {
        let ch = cfg.channel(c);
        let mut m = MpcCueing::new(ch)?;
        if let (Some(s), crate::config::ReferenceMode::Preview) = (preview, ch.reference()) {
            m.load_preview(&s.channel(c)?)?;
        }
        Ok(m)
    })
}

/// The name of the 6-DoF MPC of `cfg` (`mpc6-NPxNC`, the longitudinal channel's horizons).
pub fn mpc_name(cfg: &ValidatedSixDof) -> String {
    let l = cfg.channel(Channel::Longitudinal);
    format!("mpc6-{}x{}", l.np(), l.nc())
}

/// The 6-DoF MPC of a validated configuration (one [`MpcCueing`] per channel,
/// [`channel_mpcs`]). A channel in `preview` mode needs
/// [`SixDof::channels_mut`]`[i].load_preview(&scenario.channel(c)?)` ([`simulate`] does it).
pub fn mpc(cfg: &ValidatedSixDof) -> Result<SixDof<MpcCueing>, CueingError> {
    cfg.platform(mpc_name(cfg), channel_mpcs(cfg, None)?)
}

/// The 6-DoF classical washout (Reid & Nahon): the washout of `washout` on every channel, in the
/// channel frame — translational high-pass, tilt coordination with its rate limit on the
/// longitudinal and lateral channels (none on the vertical and yaw channels, which have no tilt
/// axis: [`WashoutConfig::channel`]),
/// rotational high-pass — each through the safety envelope of its channel's limits in `cfg`;
/// the pose check is the same as the MPC's.
pub fn washout(
    cfg: &ValidatedSixDof,
    washout: &WashoutConfig,
) -> Result<SixDof<Washout>, CueingError> {
    let channels = per_channel(|c| {
        let w = WashoutConfig {
            channel: c,
            ..*washout
        };
        Ok::<_, CueingError>(
            Washout::new(&w.validate()?, cfg.dt())?.with_limits(cfg.channel(c).limits()),
        )
    })?;
    cfg.platform("washout6", channels)
}

/// The 6-DoF algorithm a validated configuration builds.
impl ValidatedSixDof {
    /// The 6-DoF algorithm of four channel algorithms (in [`Channel::ALL`] order) on this
    /// configuration's platform: its `dt`, geometry and box ([`SixDof::new`]). With
    /// `limits = "legs"` and an MPC on every channel
    /// ([`CueingAlgorithm::coupled_step_mut`]), the channels are stepped through one coupled QP
    /// with the leg rows ([`LegsCoupler`]); other algorithms (the washout) run as with the box,
    /// inside each axis's own limits.
    pub fn platform<A: CueingAlgorithm>(
        &self,
        name: impl Into<String>,
        mut channels: [A; 4],
    ) -> Result<SixDof<A>, CueingError> {
        let coupled = self.limits == LimitsMode::Legs
            && channels.iter_mut().all(|a| a.coupled_step_mut().is_some());
        let mut six = SixDof::new(
            name,
            channels,
            self.dt(),
            self.geometry.clone(),
            self.half_widths,
        )?;
        if coupled {
            six.coupler = Some(Box::new(LegsCoupler::new(
                &self.channels,
                &self.geometry,
                &self.legs,
            )?));
        }
        if self.limits == LimitsMode::Legs {
            if let Some(a) = six.channels.iter().find(|a| a.braking_command().is_none()) {
                return Err(crate::error::field_err(
                    "limits",
                    a.name(),
                    "the leg-space envelope (limits = \"legs\") needs channel algorithms that \
                     propose and commit their steps (the MPC, the washout)",
                ));
            }
            six.leg_envelope = Some(LegEnvelope::new(&self.channels, &self.geometry)?);
        }
        Ok(six)
    }
}
