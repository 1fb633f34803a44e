//! The safety envelope in leg space: with `limits = "legs"` every commanded state is
//! **stoppable with every leg inside its stroke** (docs/six-dof.md §3d, docs/mpc.md).
//!
//! With the certified box (`limits = "box"`) the per-channel envelopes ([`crate::envelope`])
//! already imply it: each axis's braking path stays inside its own limit, so the whole braking
//! path stays inside the box, and every pose of the box is certified inside the strokes. With
//! `limits = "legs"` the per-axis limits ([`crate::legs::LEGS_AXES`]) are looser than any
//! certified box (their corners are outside the strokes): a pose inside the strokes moving
//! outwards can be unable to stop before a leg leaves its stroke, whatever the per-channel
//! envelopes allow. [`LegEnvelope`] closes that gap for the whole platform.
//!
//! # The condition
//!
//! After the command `u` over `[t_k, t_k + dt)` the platform's state is the pose `q⁺`, the
//! translational speeds `v⁺` and the commanded accelerations and rates `(a, ω)` of `u` (the
//! rate limits start from them). From it, every axis applies the braking policy of its own
//! channel's envelope ([`crate::envelope::brake_accel`], [`crate::envelope::brake_rate`]: the
//! maximum deceleration within the acceleration, jerk and angular-acceleration limits, the
//! per-channel stopping argument) until every axis is at rest. The state is **stoppable**
//! when every pose of that braking path, at every sample `t_{k+1+i}`, has every leg, by exact
//! inverse kinematics, inside `[L_min + m', L_max − m']` with `m' = max(m, δ̄)`, `m` the stroke
//! margin ([`crate::actuators::STROKE_MARGIN`]) and `δ̄` the bound between samples below.
//!
//! **Between samples.** With `L_j = ‖p + R b_j − a_j‖`, a change of the pose moves a leg by at
//! most `‖Δp‖₂ + ‖b_j‖ (|Δφ| + |Δθ| + |Δψ|)` (the rotation is a product of three rotations about
//! fixed axes, each moving `b_j` by at most `‖b_j‖·|Δangle|`). Within a held step the position
//! is `q_k + v_k τ + a τ²/2`, within `|v| dt/2 + a_max dt²/8` of the nearer sample, the angle
//! within `|ω| dt/2`; with the speeds bounded by the channels' `v_max`, `w_max` (which their
//! envelopes enforce):
//!
//! ```text
//! δ̄ = √(Σ_t (v_max,t dt/2 + a_max,t dt²/8)²) + r_b Σ_r w_max,r dt/2,   r_b = max_j ‖b_j‖.
//! ```
//!
//! So every leg stays inside `[L_min + m' − δ̄, L_max − m' + δ̄]` ⊂ `[L_min, L_max]` along the
//! continuous braking path too ([`LegEnvelope::between_samples`]; 4.54 mm on the midsize
//! hexapod's legs-mode defaults, below `m` = 10 mm).
//!
//! # The fallback and invariance
//!
//! Each axis's braking policy is Markov (the next command depends on the speed and the last
//! command only), so from the state one braking step leads to, the policy continues the same
//! path: **the braking command of a stoppable state leads to a stoppable state.** Starting at
//! rest at neutral (stoppable), the 6-DoF step ([`crate::sixdof::SixDof::step`]) sends the
//! channels' command if its state is stoppable; otherwise the command
//! `b + λ (u − b)` nearest `u` among 12 halvings of `λ ∈ [0, 1]` whose state is stoppable, `b`
//! the channels' braking commands (`λ = 0`, always stoppable by the above; each channel's own
//! envelope admits every `λ`, its admissible set being an interval containing `u` and `b`).
//! Every such step is counted ([`LegEnvelopeStats`], [`crate::sixdof::SixDofStep::leg_envelope`],
//! and the channels' [`crate::StepDiagnostics::envelope`]); nothing is clamped silently.
//! The exact check of every commanded pose keeps the last word.

use crate::actuators::STROKE_MARGIN;
use crate::channel::Channel;
use crate::config::ValidatedConfig;
use crate::envelope::{brake_accel, brake_rate};
use crate::error::CueingError;
use crate::recording::MotionCommand;
use mca_hexapod::{Geometry, Pose};

/// The platform state after a command: what the braking path starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BrakingState {
    /// Body-frame pose `[x, y, z, φ, θ, ψ]` (m, rad) at `t_{k+1}`.
    pub pose: [f64; 6],
    /// Translational speeds (m/s) at `t_{k+1}`.
    pub vel: [f64; 3],
    /// The command's accelerations (m/s², the jerk limit starts from them).
    pub acc: [f64; 3],
    /// The command's angular rates (rad/s, the angular-acceleration limit starts from them).
    pub rate: [f64; 3],
}

impl BrakingState {
    /// The state after holding `cmd` for `dt` from the pose `pose` and speeds `vel` (the
    /// channel plants' exact integration, as [`crate::sixdof::SixDof::step`] integrates).
    pub fn after(pose: &[f64; 6], vel: &[f64; 3], cmd: &MotionCommand, dt: f64) -> Self {
        let mut s = BrakingState {
            pose: *pose,
            vel: *vel,
            acc: cmd.a,
            rate: cmd.w,
        };
        for i in 0..3 {
            s.pose[i] += vel[i] * dt + 0.5 * cmd.a[i] * dt * dt;
            s.vel[i] += cmd.a[i] * dt;
            s.pose[3 + i] += cmd.w[i] * dt;
        }
        s
    }
}

/// The verdict on one state ([`LegEnvelope::check`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrakingCheck {
    /// Every checked pose inside `[L_min + m', L_max − m']`.
    pub stoppable: bool,
    /// Samples of the braking path checked (the state's own pose included).
    pub samples: usize,
    /// The smallest clearance of a leg to `[L_min + m', L_max − m']` over the path (m;
    /// negative: that far outside).
    pub clearance: f64,
}

/// What the leg-space envelope did since the last reset.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LegEnvelopeStats {
    /// Steps checked.
    pub steps: usize,
    /// Steps whose wanted command was not stoppable and was replaced (`λ < 1`).
    pub interventions: usize,
    /// Of those, steps that sent the braking command itself (`λ = 0`).
    pub braked: usize,
    /// Steps whose braking command too failed the check (never from a stoppable state; the
    /// braking command is sent).
    pub unrecoverable: usize,
}

/// A translational speed (m/s) taken as rest by the braking path's end: what is left of it
/// travels less than `1e-12·dt` m per step.
pub const REST_SPEED: f64 = 1e-12;

/// Halvings of `λ` in the fallback.
pub const HALVINGS: usize = 12;

/// The leg-space envelope of a 6-DoF platform (module docs). Allocation-free per step.
#[derive(Clone, Debug)]
pub struct LegEnvelope {
    geometry: Geometry,
    dt: f64,
    a_max: [f64; 3],
    da_max: [f64; 3],
    dw_max: [f64; 3],
    lo: f64,
    hi: f64,
    delta: f64,
    max_samples: usize,
    stats: LegEnvelopeStats,
}

impl LegEnvelope {
    /// The envelope of four validated channel configurations (in [`Channel::ALL`] order, one
    /// `dt`) on `geometry`.
    ///
    /// # Errors
    /// [`CueingError::InvalidConfig`] if the neutral pose is not inside `[L_min + m',
    /// L_max − m']`; the hexapod's errors.
    pub fn new(channels: &[ValidatedConfig; 4], geometry: &Geometry) -> Result<Self, CueingError> {
        let dt = channels[0].dt();
        let (mut a_max, mut da_max, mut dw_max) = ([0.0; 3], [f64::INFINITY; 3], [0.0; 3]);
        let (mut v_max, mut w_max) = ([0.0; 3], [0.0; 3]);
        let mut steps = 0.0f64;
        for (c, cfg) in Channel::ALL.iter().zip(channels) {
            let l = cfg.limits();
            let (t, r) = c.hexapod_axes();
            if let Some(t) = t {
                let i = t.index();
                a_max[i] = l.acceleration_max;
                da_max[i] = l.jerk_max.map_or(f64::INFINITY, |j| j * dt);
                v_max[i] = l.velocity_max;
                // Braking from v_max, plus the jerk ramps (as the channel envelope bounds it).
                let ramp = if da_max[i].is_finite() {
                    4.0 * l.acceleration_max / da_max[i]
                } else {
                    0.0
                };
                steps = steps.max(ramp + l.velocity_max / (l.acceleration_max * dt));
            }
            if let Some(r) = r {
                let i = r.index() - 3;
                dw_max[i] = l.rotation_acceleration_max * dt;
                w_max[i] = l.rotation_rate_max;
                steps = steps.max(l.rotation_rate_max / dw_max[i]);
            }
        }
        let r_b = geometry
            .platform_joints()
            .iter()
            .map(|b| (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt())
            .fold(0.0f64, f64::max);
        let trans: f64 = (0..3)
            .map(|i| {
                let d = v_max[i] * dt / 2.0 + a_max[i] * dt * dt / 8.0;
                d * d
            })
            .sum();
        let delta = trans.sqrt() + r_b * w_max.iter().sum::<f64>() * dt / 2.0;
        let act = geometry.actuators();
        let m = STROKE_MARGIN.max(delta);
        let (lo, hi) = (act.min_length + m, act.max_length - m);
        let neutral = geometry.leg_lengths(&Pose::NEUTRAL)?;
        if neutral.iter().any(|&l| l < lo || l > hi) {
            return Err(crate::error::field_err(
                "limits",
                "legs",
                &format!(
                    "a neutral leg is outside the envelope's stroke [{lo:.4}, {hi:.4}] m \
                     (margin {m:.4} m)"
                ),
            ));
        }
        Ok(Self {
            geometry: geometry.clone(),
            dt,
            a_max,
            da_max,
            dw_max,
            lo,
            hi,
            delta,
            // Every axis at rest after this many braking steps; slack for the last approach.
            max_samples: steps.ceil() as usize + 64,
            stats: LegEnvelopeStats::default(),
        })
    }

    /// The bound `δ̄` (m) on a leg's excursion between two checked samples (module docs).
    pub fn between_samples(&self) -> f64 {
        self.delta
    }

    /// The stroke every checked pose must keep, `[L_min + m', L_max − m']` (m).
    pub fn stroke(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// What the envelope did since the last reset.
    pub fn stats(&self) -> LegEnvelopeStats {
        self.stats
    }

    /// Forget the counts.
    pub fn reset(&mut self) {
        self.stats = LegEnvelopeStats::default();
    }

    pub(crate) fn count(&mut self, intervened: bool, braked: bool, unrecoverable: bool) {
        let s = &mut self.stats;
        s.steps += 1;
        s.interventions += usize::from(intervened);
        s.braked += usize::from(braked);
        s.unrecoverable += usize::from(unrecoverable);
    }

    /// Whether `state` is stoppable with every leg inside its stroke (module docs): the braking
    /// path simulated sample by sample, every pose checked by exact inverse kinematics, until
    /// every axis is at rest (or the first pose outside).
    ///
    /// # Errors
    /// A non-finite state ([`mca_hexapod::HexapodError`]).
    pub fn check(&self, state: &BrakingState) -> Result<BrakingCheck, CueingError> {
        let dt = self.dt;
        let mut s = *state;
        let mut out = BrakingCheck {
            stoppable: true,
            samples: 0,
            clearance: f64::INFINITY,
        };
        for i in 0..=self.max_samples {
            if i > 0 {
                if self.at_rest(&s) {
                    break;
                }
                for k in 0..3 {
                    let a = brake_accel(s.vel[k], s.acc[k], self.a_max[k], self.da_max[k], dt);
                    s.pose[k] += s.vel[k] * dt + 0.5 * a * dt * dt;
                    s.vel[k] += a * dt;
                    s.acc[k] = a;
                    let w = brake_rate(s.rate[k], self.dw_max[k]);
                    s.pose[3 + k] += w * dt;
                    s.rate[k] = w;
                }
            }
            let legs = self.geometry.leg_lengths(&Pose::from_body_axes(&s.pose))?;
            out.samples += 1;
            for &l in &legs {
                out.clearance = out.clearance.min(l - self.lo).min(self.hi - l);
            }
            if out.clearance < 0.0 {
                out.stoppable = false;
                return Ok(out);
            }
        }
        // Not at rest within the bound: not shown stoppable.
        out.stoppable = self.at_rest(&s);
        Ok(out)
    }

    /// Every axis at rest: the rates exactly 0 (the rate policy lands on 0), the speeds within
    /// [`REST_SPEED`] (the speed policy's last step `−v/dt` leaves a round-off residue) and,
    /// with a jerk limit, the acceleration within [`REST_SPEED`]`/dt`.
    fn at_rest(&self, s: &BrakingState) -> bool {
        s.rate.iter().all(|&w| w == 0.0)
            && (0..3).all(|k| {
                s.vel[k].abs() <= REST_SPEED
                    && (!self.da_max[k].is_finite() || s.acc[k].abs() <= REST_SPEED / self.dt)
            })
    }
}
