//! The classical washout filter (Conrad & Schmidt; Reid & Nahon) for the longitudinal channel:
//! the baseline every motion-cueing algorithm is compared with.
//!
//! # The algorithm
//!
//! Driven by the same [`ChannelSample`] stream as the MPC cueing ([`crate::MpcCueing`]) and
//! returning the same command `u = [a_x, ω_θ]` (platform surge acceleration and pitch rate, the
//! inputs of the MCA plant, docs/model.md §3):
//!
//! ```text
//!              ┌──────────────┐   f_s  ┌───────────────┐  a_hp                 a_x
//! a_x + g·θ ──▶│ ×s_t, clip   │───┬───▶│ HP_t(s)       │─────────────────────────▶
//!  (eq. 1)     │ ±f_max       │   │    └───────────────┘
//!              └──────────────┘   │    ┌───────────────┐ θ_lp  ┌───────────────┐ ω_tilt
//!                                 └───▶│ LP(s) / g     │──────▶│ rate limit    │───┐
//!                                      └───────────────┘       │ |θ̇| ≤ r_max  │   │
//!              ┌──────────────┐   w_s  ┌───────────────┐ ω_rot └───────────────┘   ▼  ω_θ
//! ω^veh ──────▶│ ×s_r, clip   │───────▶│ HP_r(s)       │─────────────────────────▶(+)──▶
//!              │ ±w_max       │        └───────────────┘
//!              └──────────────┘
//! ```
//!
//! 1. **Scaling and limiting.** The vehicle specific force `f^veh = a_x + g θ^veh` (paper eq. 1;
//!    `a_x` alone without a recorded pitch) and pitch rate `ω^veh` are scaled like the MPC's
//!    reference (docs/model.md §4: `s_t = 0.2`, `s_r = 0.5`) and clipped, `f_s = clip(s_t f^veh,
//!    ±f_max)`, `w_s = clip(s_r ω^veh, ±w_max)`. The washout has no constraint handling: the clip
//!    is what keeps the platform inside its workspace (see *Workspace* below).
//! 2. **Translational high-pass** on the specific force (Reid & Nahon's surge channel), second
//!    order or third order with the extra first-order washout term:
//!
//!    ```text
//!    HP_t,2(s) = s² / (s² + 2ζ_t ω_t s + ω_t²)
//!    HP_t,3(s) = s² / (s² + 2ζ_t ω_t s + ω_t²) · s / (s + ω_b)
//!    ```
//!
//!    The platform position of a sustained step `f_s = A` is `X(s) = HP_t(s)·A/s³`: with the
//!    second-order filter the velocity returns to zero but the position settles at the offset
//!    `x_∞ = A/ω_t²` (final-value theorem); with the third-order filter `X(s) = A/((s + ω_b)(s² +
//!    2ζ_t ω_t s + ω_t²))` and the platform returns to the neutral position.
//! 3. **Tilt coordination** (paper eq. 1): the low-frequency part of the specific force is
//!    rendered by pitching the cabin so that gravity supplies it,
//!    `θ_lp = LP(s) f_s / g`, `LP(s) = ω_l² / (s² + 2ζ_l ω_l s + ω_l²)` (small-angle form, as the
//!    linear plant `f = a_x + g θ`), followed by a **rate limiter** `|θ̇_tilt| ≤ r_max`,
//!    default 3 °/s, held below the pitch-rate perception threshold (3.6 °/s, Reid & Nahon) so
//!    that the tilt itself is not perceived as a rotation.
//! 4. **Rotational high-pass** on the pitch rate, first or second order:
//!    `HP_r,1(s) = s / (s + ω_r)`, `HP_r,2(s) = s² / (s² + 2ζ_r ω_r s + ω_r²)`.
//! 5. **Output** `a_x = a_hp`, `ω_θ = ω_rot + ω_tilt`: the total platform pitch is the
//!    rotational-channel angle plus the tilt angle.
//!
//! # Discretisation
//!
//! Each channel is realised as the filter from its (zero-order-held) input to the platform state
//! it drives, which is strictly proper, and discretised exactly with the vestibular crate's ZOH
//! (`exp([[A, B], [0, 0]]·dt)`):
//!
//! ```text
//! surge velocity   V(s)/F_s(s) = HP_t(s) / s
//! tilt target      Θ_lp(s)/F_s(s) = LP(s) / g
//! rotational pitch Θ_rot(s)/W_s(s) = HP_r(s) / s
//! ```
//!
//! The command over `[t_k, t_k + dt)` is the finite difference of that state,
//! `a_x[k] = (v[k+1] − v[k]) / dt` (the exact mean of the continuous filter output over the
//! step), and likewise for the pitch rates. The plant integrates the held command exactly, so
//! the platform velocity and pitch at the sample times equal the continuous filters' responses.
//! (Discretising `HP_t(s)` itself and holding its output would not: a ZOH-held high-pass output
//! does not integrate to zero: a step `A` would leave a velocity drift of about `A·dt/2`, and
//! over a drive the position would drift by about `(dt/2)·∫f_s dt`.) The tilt rate limiter acts on
//! `(θ_lp[k+1] − θ_tilt[k]) / dt`.
//!
//! # Workspace
//!
//! With critically or over-damped filters (`ζ ≥ 1`) the impulse responses of `LP(s)` and of the
//! second-order surge position filter `1/(s² + 2ζ_t ω_t s + ω_t²)` are non-negative, so the clip
//! bounds them: `|θ_tilt| ≤ f_max/g` (the rate limiter only moves towards the target) and, for
//! the second-order high-pass, `|x| ≤ f_max/ω_t²`. The third-order surge position and the
//! rotational channel have no such simple bound. The filters know nothing of the workspace, so,
//! like the MPC, the washout passes its command through the safety envelope
//! ([`crate::envelope`]; limits from [`Washout::with_limits`], Table I by default), which keeps
//! the platform stoppable inside the limits and counts every step at which it had to change the
//! command ([`crate::StepDiagnostics::envelope`]); a pitch-rate correction is taken from the
//! rotational channel (the tilt keeps its rate limit). The vehicle samples first pass the plausibility guard
//! ([`WashoutConfig::plausible`]). With the default parameters on realistic drives the envelope
//! never acts; the closed-loop runner's [`crate::Metrics`] report its interventions.
//!
//! # Example
//!
//! ```
//! use mca_cueing::{CueingAlgorithm, ChannelSample};
//! use mca_cueing::config::WashoutConfig;
//! use mca_cueing::washout::Washout;
//!
//! let params = WashoutConfig::default().validate()?;
//! let mut w = Washout::new(&params, 0.01)?;
//! // A sustained 2 m/s² vehicle acceleration: the platform first surges, then tilts.
//! let s = ChannelSample { t: 0.0, a: 2.0, w: 0.0, tilt: None };
//! let first = w.step(&s)?;
//! assert!(first.a_x > 0.0);
//! for _ in 0..6000 {
//!     w.step(&s)?;
//! }
//! let p = w.platform();
//! // Steady state: no surge motion, the tilt supplies the scaled specific force 0.2·2 m/s².
//! assert!(p.x.abs() < 1e-4 && p.v.abs() < 1e-6);
//! assert!((9.81 * p.theta - 0.4).abs() < 1e-6);
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::algorithm::{CueingAlgorithm, PlatformCommand, StepDiagnostics};
use crate::channel_drive::ChannelSample;
use crate::config::{Limits, ValidatedWashout, WashoutConfig};
use crate::envelope::Envelope;
use crate::error::CueingError;
use crate::error::field_err;
use crate::plausibility::SampleGuard;
use mca_vestibular::TransferFunction;

/// Maximum state dimension of a channel filter (the third-order surge filter).
const MAX_N: usize = 3;

/// An exactly (ZOH) discretised strictly proper SISO filter of order ≤ 3 with fixed-size storage:
/// `y[k] = c·ξ[k]`, `ξ[k+1] = A ξ[k] + b u[k]`. Stepping is split into a pure prediction and a
/// commit so that a failed step leaves the state untouched.
#[derive(Clone, Debug)]
struct Channel {
    n: usize,
    a: [[f64; MAX_N]; MAX_N],
    b: [f64; MAX_N],
    c: [f64; MAX_N],
    xi: [f64; MAX_N],
}

impl Channel {
    fn new(tf: &TransferFunction, dt: f64) -> Result<Self, CueingError> {
        let ss = tf.state_space();
        let d = ss.discretize(dt)?;
        let n = d.n_states();
        // Only the washout's own filters are built here: strictly proper, order 1..=3.
        debug_assert!((1..=MAX_N).contains(&n) && d.d()[(0, 0)] == 0.0);
        let mut ch = Self {
            n,
            a: [[0.0; MAX_N]; MAX_N],
            b: [0.0; MAX_N],
            c: [0.0; MAX_N],
            xi: [0.0; MAX_N],
        };
        for i in 0..n {
            for j in 0..n {
                ch.a[i][j] = d.a()[(i, j)];
            }
            ch.b[i] = d.b()[(i, 0)];
            ch.c[i] = d.c()[(0, i)];
        }
        Ok(ch)
    }

    /// `y = c·ξ` for the current state.
    fn output(&self) -> f64 {
        dot(&self.c, &self.xi, self.n)
    }

    /// The next state `A ξ + b u` and its output `c·ξ⁺`, without changing `self`.
    fn predict(&self, u: f64) -> ([f64; MAX_N], f64) {
        let mut next = [0.0; MAX_N];
        for i in 0..self.n {
            next[i] = dot(&self.a[i], &self.xi, self.n) + self.b[i] * u;
        }
        let y = dot(&self.c, &next, self.n);
        (next, y)
    }

    fn reset(&mut self) {
        self.xi = [0.0; MAX_N];
    }
}

fn dot(a: &[f64; MAX_N], b: &[f64; MAX_N], n: usize) -> f64 {
    let mut s = 0.0;
    for i in 0..n {
        s += a[i] * b[i];
    }
    s
}

/// Scale and clip one signal: `(clip(scale·v, ±lim), whether it clipped)`; a zero scale factor
/// gives 0 even for an overflowing input (the washout's input stage, eqs. of docs/washout.md §1).
pub fn scale_clip(scale: f64, v: f64, lim: f64) -> (f64, bool) {
    if scale == 0.0 {
        return (0.0, false);
    }
    let s = scale * v;
    if s > lim {
        (lim, true)
    } else if s < -lim {
        (-lim, true)
    } else {
        (s, false)
    }
}

/// The platform state the washout has commanded so far, integrated exactly from its own
/// commands (the closed-loop runner simulates the plant independently).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WashoutState {
    /// Surge position `x` (m).
    pub x: f64,
    /// Surge velocity `v` (m/s).
    pub v: f64,
    /// Total pitch `θ = θ_tilt + θ_rot` (rad).
    pub theta: f64,
    /// Tilt-coordination part of the pitch (rad).
    pub theta_tilt: f64,
    /// Rotational-channel part of the pitch (rad).
    pub theta_rot: f64,
}

/// What the last step did, beyond the command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WashoutStepInfo {
    /// The scaled, clipped specific force `f_s` (m/s²).
    pub f_scaled: f64,
    /// The scaled, clipped pitch rate `w_s` (rad/s).
    pub w_scaled: f64,
    /// `true` if the specific force was clipped at `±f_max`.
    pub f_clipped: bool,
    /// `true` if the pitch rate was clipped at `±w_max`.
    pub w_clipped: bool,
    /// Tilt target `θ_lp` at `t_{k+1}` (rad).
    pub tilt_target: f64,
    /// Commanded tilt rate `ω_tilt` (rad/s).
    pub w_tilt: f64,
    /// Commanded rotational-channel rate `ω_rot` (rad/s).
    pub w_rot: f64,
    /// `true` if the tilt-rate limiter was active.
    pub tilt_rate_limited: bool,
}

/// How often the nonlinear stages were active since the last reset.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WashoutCounters {
    /// Successful steps.
    pub steps: usize,
    /// Steps with the specific force clipped.
    pub f_clipped: usize,
    /// Steps with the pitch rate clipped.
    pub w_clipped: usize,
    /// Steps with the tilt-rate limiter active.
    pub tilt_rate_limited: usize,
}

/// The classical washout algorithm for the longitudinal channel (see the module docs).
#[derive(Clone, Debug)]
pub struct Washout {
    params: ValidatedWashout,
    dt: f64,
    velocity: Channel,
    tilt: Channel,
    rotation: Channel,
    state: WashoutState,
    info: WashoutStepInfo,
    counters: WashoutCounters,
    guard: SampleGuard,
    envelope: Envelope,
    implausible: bool,
    intervened: bool,
    pending: Option<PendingStep>,
}

/// A washout step proposed and not yet committed ([`CueingAlgorithm::propose`]).
#[derive(Clone, Copy, Debug)]
struct PendingStep {
    guard: SampleGuard,
    implausible: bool,
    plan: WashoutPlan,
    sent: [f64; 2],
    intervened: bool,
    f_clipped: bool,
    w_clipped: bool,
}

impl Washout {
    /// Build the filters for sample time `dt` (s), with the safety envelope of the default
    /// workspace limits (paper Table I; see [`Washout::with_limits`]).
    ///
    /// # Errors
    /// [`CueingError::InvalidConfig`] naming `"dt"` if `dt` is not finite and in `(0, 0.1]`;
    /// [`CueingError::Vestibular`] if a filter cannot be discretised.
    pub fn new(params: &ValidatedWashout, dt: f64) -> Result<Self, CueingError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(field_err("dt", dt, "must be in (0, 0.1] s"));
        }
        let cfg = params.config();
        Ok(Self {
            params: *params,
            dt,
            velocity: Channel::new(&cfg.velocity_filter()?, dt)?,
            tilt: Channel::new(&cfg.tilt_filter()?, dt)?,
            rotation: Channel::new(&cfg.rotation_filter()?, dt)?,
            state: WashoutState::default(),
            info: WashoutStepInfo::default(),
            counters: WashoutCounters::default(),
            guard: SampleGuard::new(cfg.plausible),
            // The longitudinal platform's limits until `with_limits`.
            envelope: Envelope::new(&Limits::paper(), dt),
            implausible: false,
            intervened: false,
            pending: None,
        })
    }

    /// The same algorithm with the safety envelope of other workspace limits (validated, e.g.
    /// from [`crate::ValidatedPlatform::limits`]); the platform is put back at rest.
    pub fn with_limits(mut self, limits: &Limits) -> Self {
        self.envelope = Envelope::new(limits, self.dt);
        self.reset();
        self
    }

    /// Validate `cfg` and build the algorithm: [`WashoutConfig::validate`] then
    /// [`Washout::new`].
    pub fn from_config(cfg: &WashoutConfig, dt: f64) -> Result<Self, CueingError> {
        Self::new(&cfg.validate()?, dt)
    }

    /// The validated parameters.
    pub fn params(&self) -> &ValidatedWashout {
        &self.params
    }

    /// Sample time (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The platform state commanded so far (at the next sample time).
    pub fn platform(&self) -> WashoutState {
        self.state
    }

    /// Details of the last successful step.
    pub fn last_step(&self) -> WashoutStepInfo {
        self.info
    }

    /// Activity counters of the nonlinear stages since the last reset.
    pub fn counters(&self) -> WashoutCounters {
        self.counters
    }

    /// The command of the scaled, clipped inputs `(f_s, w_s)` from the current state, before
    /// the envelope, without changing anything (the filter stages of [`Washout`]'s step).
    pub(crate) fn plan_scaled(&self, f_s: f64, w_s: f64) -> WashoutPlan {
        let cfg = self.params.config();
        let dt = self.dt;
        // Surge: command the mean acceleration of the continuous high-pass over the step.
        let v_now = self.velocity.output();
        let (vel_next, v_next) = self.velocity.predict(f_s);
        let a_x = (v_next - v_now) / dt;

        // Tilt coordination with rate limit.
        let (tilt_next, target) = self.tilt.predict(f_s);
        let r = if cfg.channel.has_tilt() {
            cfg.tilt.rate_max
        } else {
            0.0
        };
        let w_wanted = (target - self.state.theta_tilt) / dt;
        let tilt_rate_limited = w_wanted.abs() > r;
        let w_tilt = w_wanted.clamp(-r, r);

        // Rotational channel.
        let th_now = self.rotation.output();
        let (rot_next, th_next) = self.rotation.predict(w_s);
        let w_rot = (th_next - th_now) / dt;
        WashoutPlan {
            f_s,
            w_s,
            vel_next,
            tilt_next,
            rot_next,
            target,
            a_x,
            w_tilt,
            w_rot,
            tilt_rate_limited,
        }
    }

    /// Commit a plan with the command `sent = [a_x, ω_θ]` the platform actually received (the
    /// envelope's output): the filters advance as planned, the tilt keeps its planned rate and
    /// the rotational channel takes the rest of the pitch rate, and the platform state
    /// integrates `sent`.
    pub(crate) fn commit_plan(
        &mut self,
        plan: &WashoutPlan,
        sent: [f64; 2],
        f_clipped: bool,
        w_clipped: bool,
    ) {
        let dt = self.dt;
        let [a_x, w_pitch] = sent;
        let w_tilt = plan.w_tilt;
        let w_rot = w_pitch - w_tilt;
        self.velocity.xi = plan.vel_next;
        self.tilt.xi = plan.tilt_next;
        self.rotation.xi = plan.rot_next;
        let st = &mut self.state;
        st.x += dt * st.v + 0.5 * dt * dt * a_x;
        st.v += dt * a_x;
        st.theta_tilt += dt * w_tilt;
        st.theta_rot += dt * w_rot;
        st.theta = st.theta_tilt + st.theta_rot;
        self.info = WashoutStepInfo {
            f_scaled: plan.f_s,
            w_scaled: plan.w_s,
            f_clipped,
            w_clipped,
            tilt_target: plan.target,
            w_tilt,
            w_rot,
            tilt_rate_limited: plan.tilt_rate_limited,
        };
        let c = &mut self.counters;
        c.steps += 1;
        c.f_clipped += usize::from(f_clipped);
        c.w_clipped += usize::from(w_clipped);
        c.tilt_rate_limited += usize::from(plan.tilt_rate_limited);
    }

    /// The scaled, clipped filter inputs `(f_s, w_s, f_clipped, w_clipped)` of a guarded
    /// sample.
    pub(crate) fn scaled_inputs(&self, sample: &ChannelSample) -> (f64, f64, bool, bool) {
        let cfg = self.params.config();
        let (f_s, fc) = scale_clip(
            cfg.scaling.translational,
            sample.specific_force(),
            cfg.limits.f_max,
        );
        let (w_s, wc) = scale_clip(cfg.scaling.rotational, sample.w, cfg.limits.w_max);
        (f_s, w_s, fc, wc)
    }

    /// The plausibility guard's verdict on a sample, advancing the guard.
    pub(crate) fn guard_sample(&mut self, sample: &ChannelSample) -> (ChannelSample, bool) {
        let r = self.guard.guard(sample);
        self.implausible = r.1;
        r
    }

    /// Copy the filter and platform states of `other` (same parameters) into `self`.
    pub(crate) fn copy_state_from(&mut self, other: &Washout) {
        self.velocity.xi = other.velocity.xi;
        self.tilt.xi = other.tilt.xi;
        self.rotation.xi = other.rotation.xi;
        self.state = other.state;
    }
}

/// One washout step computed but not committed ([`Washout::plan_scaled`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct WashoutPlan {
    f_s: f64,
    w_s: f64,
    vel_next: [f64; MAX_N],
    tilt_next: [f64; MAX_N],
    rot_next: [f64; MAX_N],
    target: f64,
    /// Surge acceleration command (m/s²).
    pub(crate) a_x: f64,
    /// Tilt-coordination rate (rad/s).
    pub(crate) w_tilt: f64,
    /// Rotational-channel rate (rad/s).
    pub(crate) w_rot: f64,
    tilt_rate_limited: bool,
}

impl CueingAlgorithm for Washout {
    /// One sample: scale and clip, filter, tilt-coordinate with rate limit; returns
    /// `[a_x, ω_θ]` for `[t_k, t_k + dt)`. Allocation-free; a non-finite sample is
    /// [`CueingError::NonFiniteSample`] and leaves the state untouched.
    fn step(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        self.propose(sample)?;
        self.commit(None)
    }

    fn propose(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        sample.validate()?;
        let mut guard = self.guard;
        let (sample, implausible) = guard.guard(sample);
        let sample = &sample;
        let cfg = self.params.config();
        let (f_s, f_clipped) = scale_clip(
            cfg.scaling.translational,
            sample.specific_force(),
            cfg.limits.f_max,
        );
        let (w_s, w_clipped) = scale_clip(cfg.scaling.rotational, sample.w, cfg.limits.w_max);
        let plan = self.plan_scaled(f_s, w_s);
        let (a_x, w_pitch) = (plan.a_x, plan.w_tilt + plan.w_rot);
        if !(a_x.is_finite() && w_pitch.is_finite()) {
            return Err(CueingError::Stream {
                index: self.counters.steps,
                t: sample.t,
                reason: format!(
                    "washout command became non-finite (a_x = {a_x}, w_pitch = {w_pitch})"
                ),
            });
        }
        // The safety envelope has the last word (the filters know nothing of the workspace). A
        // pitch-rate correction is taken from the rotational channel, so the tilt keeps its rate
        // limit and the channel states follow the platform's real pitch.
        let (sent, intervened) = self.envelope.filter([a_x, w_pitch]);
        self.pending = Some(PendingStep {
            guard,
            implausible,
            plan,
            sent,
            intervened,
            f_clipped,
            w_clipped,
        });
        Ok(PlatformCommand {
            a_x: sent[0],
            w_pitch: sent[1],
        })
    }

    fn commit(&mut self, replace: Option<PlatformCommand>) -> Result<PlatformCommand, CueingError> {
        let Some(mut p) = self.pending.take() else {
            return Err(CueingError::Stream {
                index: self.counters.steps,
                t: f64::NAN,
                reason: "commit without a proposed step".into(),
            });
        };
        if let Some(r) = replace {
            p.sent = self.envelope.filter([r.a_x, r.w_pitch]).0;
            p.intervened = true;
        }
        self.envelope.commit(p.sent);
        self.guard = p.guard;
        self.implausible = p.implausible;
        self.intervened = p.intervened;
        self.commit_plan(&p.plan, p.sent, p.f_clipped, p.w_clipped);
        let [a_x, w_pitch] = p.sent;
        Ok(PlatformCommand { a_x, w_pitch })
    }

    fn braking_command(&self) -> Option<PlatformCommand> {
        let [a_x, w_pitch] = self.envelope.stop_command();
        Some(PlatformCommand { a_x, w_pitch })
    }

    fn reset(&mut self) {
        self.velocity.reset();
        self.tilt.reset();
        self.rotation.reset();
        self.state = WashoutState::default();
        self.info = WashoutStepInfo::default();
        self.counters = WashoutCounters::default();
        self.guard.reset();
        self.envelope.reset();
        self.implausible = false;
        self.intervened = false;
        self.pending = None;
    }

    fn name(&self) -> &str {
        "washout"
    }

    fn diagnostics(&self) -> StepDiagnostics {
        StepDiagnostics {
            iterations: 0,
            infeasible: false,
            objective: f64::NAN,
            max_slack: 0.0,
            envelope: self.intervened,
            implausible: self.implausible,
        }
    }
}
