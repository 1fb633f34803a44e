//! The safety layer every cueing controller applies: a **plausibility guard** on what comes in
//! and a **safety envelope** on what goes out.
//!
//! A person sits on the platform, and a recording or a live stream can carry anything finite: a
//! glitched sample of `a_x = 1e10`, a wrong unit, a bit flip. The controllers ([`crate::MpcCueing`]
//! and [`crate::Washout`]) therefore never trust their input, nor their own optimiser or
//! filters, to keep the platform inside its workspace:
//!
//! ```text
//! ChannelSample ─► Plausibility guard ─► controller (MPC / washout) ─► Envelope ─► PlatformCommand
//!                  clip or hold, count                                  stoppable, count
//! ```
//!
//! # The plausibility guard
//!
//! In [`crate::plausibility`]: [`Plausibility`](crate::plausibility::Plausibility) and
//! [`SampleGuard`](crate::plausibility::SampleGuard), which clip or hold an
//! implausible field of every vehicle sample before a controller sees it.
//!
//! # The safety envelope
//!
//! The platform's longitudinal channel is two chains of integrators driven by the held command
//! `u = [a_x, ω_θ]` (docs/model.md §3): `ẋ = v, v̇ = a_x` and `θ̇ = ω_θ`. Under the zero-order hold,
//! exactly,
//!
//! ```text
//! x⁺ = x + v dt + a_x dt²/2,   v⁺ = v + a_x dt,   θ⁺ = θ + ω_θ dt.
//! ```
//!
//! The limits are the MPC's (paper Table I, [`crate::Limits`]): input `|a_x| ≤ a_max`,
//! `|ω_θ| ≤ w_max`; rate `|Δω_θ| ≤ α_max dt` (and `|Δa_x| ≤ j_max dt` if a jerk limit is set);
//! outputs `|x| ≤ x_max`, `|v| ≤ v_max`, `|θ| ≤ θ_max`. Keeping the outputs inside their bounds
//! *now* is not enough: a platform at the edge of its stroke moving outwards will cross it
//! whatever it does next. The envelope enforces the **stoppability condition** of the MPC motion
//! cueing literature (the "braking constraint"): after the command, the platform must still be
//! able to come to rest inside the limits by braking at the maximum deceleration.
//!
//! * **Surge, no jerk limit.** Braking from speed `v > 0` at `−a_max` per held step, the last
//!   step with the exact `−v_n/dt`, travels exactly
//!   `D(v) = n v dt − a_max dt² n²/2 + (v − n a_max dt) dt/2`, `n = ⌊v/(a_max dt)⌋`
//!   (≤ the continuous `v²/(2 a_max)` + `a_max dt²/8`). The command is admissible when
//!   `|x⁺| ≤ x_max`, `|v⁺| ≤ v_max` and `−x_max ≤ x⁺ ± D(|v⁺|) ≤ x_max` (sign of `v⁺`).
//! * **Surge with a jerk limit.** The braking profile is simulated step by step: the
//!   acceleration moves at the jerk limit towards `−sign(v)·min(a_max, √(2 j_max |v|))` (the
//!   time-optimal switching curve), until the velocity changes sign.
//! * **Pitch.** The pitch rate is the input and its rate is limited, so braking from `ω > 0`
//!   takes `ω_k = max(ω − k α_max dt, 0)` and travels exactly
//!   `dt (n ω − α_max dt n(n+1)/2)`, `n = ⌊ω/(α_max dt)⌋`; the command must also satisfy the
//!   rate limit from the previous command.
//!
//! Each stopping position is monotone in the command, so the admissible commands of each axis are
//! an interval, found by bisection at its ends (60 halvings, only when the wanted command is
//! outside it). A wanted command is judged against the limits themselves (plus 1e-12 round-off);
//! a bisected end is placed 1e-6 of the limit inside them, so that a path riding the limit stays
//! admissible from the next state despite round-off. The envelope returns the admissible command nearest the wanted one — the wanted
//! command itself when it is admissible. That is the case for an MPC whose predicted trajectory
//! respects its constraints *and comes to rest within the horizon* (its own plan is then a way
//! to stop) — true of the long horizons of the paper; a short horizon's plan can end with the
//! platform still moving, and then the envelope brakes. A change of more than
//! 1e-6 of the limit counts as an intervention ([`crate::StepDiagnostics::envelope`]); smaller
//! ones are the solver's numerical tolerance. Because the braking command is always admissible
//! from an admissible state, starting at rest the set is invariant: **every** command keeps the
//! platform inside its limits, whatever the controller wanted.
//!
//! ```
//! use mca_cueing::envelope::Envelope;
//! use mca_cueing::Limits;
//!
//! let limits = Limits::default();
//! let mut env = Envelope::new(&limits, 0.01);
//! // A controller gone mad asks for full forward acceleration forever.
//! for _ in 0..10_000 {
//!     let (u, _) = env.filter([1e9, 1e9]);
//!     env.commit(u);
//!     let s = env.state();
//!     assert!(s.x.abs() <= limits.translation_max * (1.0 + 1e-9));
//!     assert!(s.theta.abs() <= limits.rotation_max * (1.0 + 1e-9));
//! }
//! ```

use crate::config::Limits;

/// The platform state the envelope tracks, integrated exactly from the commands it let through.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnvelopeState {
    /// Surge position `x` (m).
    pub x: f64,
    /// Surge velocity `v` (m/s).
    pub v: f64,
    /// Pitch `θ` (rad).
    pub theta: f64,
    /// The last command's surge acceleration (m/s²).
    pub a_x: f64,
    /// The last command's pitch rate (rad/s).
    pub w_pitch: f64,
}

/// Relative change of a command above which the envelope counts an intervention.
pub const INTERVENTION_TOL: f64 = 1e-6;

/// The safety envelope of the longitudinal channel (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    dt: f64,
    x_max: f64,
    v_max: f64,
    a_max: f64,
    /// `j_max·dt`, or ∞.
    da_max: f64,
    theta_max: f64,
    w_max: f64,
    /// `α_max·dt`.
    dw_max: f64,
    state: EnvelopeState,
}

/// Bisection halvings for an interval end.
const HALVINGS: usize = 60;

impl Envelope {
    /// The envelope of `limits` at sample time `dt`, with the platform at rest in the neutral
    /// pose. The limits must be valid ([`crate::CueingConfig::validate`] checks them).
    pub fn new(limits: &Limits, dt: f64) -> Self {
        Self {
            dt,
            x_max: limits.translation_max,
            v_max: limits.velocity_max,
            a_max: limits.acceleration_max,
            da_max: limits.jerk_max.map_or(f64::INFINITY, |j| j * dt),
            theta_max: limits.rotation_max,
            w_max: limits.rotation_rate_max,
            dw_max: limits.rotation_acceleration_max * dt,
            state: EnvelopeState::default(),
        }
    }

    /// The tracked platform state.
    pub fn state(&self) -> EnvelopeState {
        self.state
    }

    /// Back to rest in the neutral pose.
    pub fn reset(&mut self) {
        self.state = EnvelopeState::default();
    }

    /// The admissible command nearest `wanted` (per axis) and whether it differs from `wanted`
    /// by more than [`INTERVENTION_TOL`] of the limit (or `wanted` was not finite). Does not
    /// change the state: call [`Envelope::commit`] with the command actually sent.
    pub fn filter(&self, wanted: [f64; 2]) -> ([f64; 2], bool) {
        let (alo, ahi) = self.surge_interval();
        let (wlo, whi) = self.pitch_interval();
        let pick = |w: f64, lo: f64, hi: f64| {
            if w.is_finite() {
                w.clamp(lo, hi)
            } else {
                0.0f64.clamp(lo, hi)
            }
        };
        let a = pick(wanted[0], alo, ahi);
        let w = pick(wanted[1], wlo, whi);
        let moved = |u: f64, want: f64, lim: f64| {
            !want.is_finite() || (u - want).abs() > INTERVENTION_TOL * lim
        };
        let changed = moved(a, wanted[0], self.a_max) || moved(w, wanted[1], self.w_max);
        ([a, w], changed)
    }

    /// The most braking admissible command: each axis decelerates towards rest as hard as the
    /// limits allow (what a controller sends when it has nothing better).
    pub fn brake(&self) -> [f64; 2] {
        let s = &self.state;
        let (alo, ahi) = self.surge_interval();
        let (wlo, whi) = self.pitch_interval();
        // Surge: the acceleration that stops the velocity within this step, or the nearest.
        let a = (-s.v / self.dt).clamp(alo, ahi);
        let w = 0.0f64.clamp(wlo, whi);
        [a, w]
    }

    /// The next command of the braking policy the stopping argument assumes (module docs),
    /// from the tracked state: the surge acceleration of [`brake_accel`] and the pitch rate of
    /// [`brake_rate`]. From an admissible state it is admissible, and from the state it leads to
    /// the policy continues the same braking path (it is Markov): the leg-space envelope
    /// ([`crate::leg_envelope`]) simulates this policy on every axis and falls back to it.
    pub fn stop_command(&self) -> [f64; 2] {
        let s = &self.state;
        [
            brake_accel(s.v, s.a_x, self.a_max, self.da_max, self.dt),
            brake_rate(s.w_pitch, self.dw_max),
        ]
    }

    /// Advance the tracked state with the command sent over `[t_k, t_k + dt)`.
    pub fn commit(&mut self, u: [f64; 2]) {
        let dt = self.dt;
        let s = &mut self.state;
        s.x += s.v * dt + 0.5 * u[0] * dt * dt;
        s.v += u[0] * dt;
        s.theta += u[1] * dt;
        s.a_x = u[0];
        s.w_pitch = u[1];
    }

    /// The interval of admissible surge accelerations from the current state.
    pub fn surge_interval(&self) -> (f64, f64) {
        let s = &self.state;
        let dt = self.dt;
        // Input, rate and velocity bounds are linear in a.
        let mut lo = (-self.a_max)
            .max(s.a_x - self.da_max)
            .max((-self.v_max - s.v) / dt);
        let mut hi = self
            .a_max
            .min(s.a_x + self.da_max)
            .min((self.v_max - s.v) / dt);
        // Position after the step: x + v dt + a dt²/2 ∈ [−x_max, x_max].
        let h = 0.5 * dt * dt;
        lo = lo.max((-self.x_max - s.x - s.v * dt) / h);
        hi = hi.min((self.x_max - s.x - s.v * dt) / h);
        if lo > hi {
            return self.surge_braking_only();
        }
        let stop = |a: f64| self.surge_stop(a);
        // Stopping positions are monotone in a: bisect the ends that violate.
        // The extents are in units of the limits (position and, with a jerk limit, speed).
        let (lo, hi) = shrink(lo, hi, stop, -1.0, 1.0);
        if lo > hi {
            return self.surge_braking_only();
        }
        (lo, hi)
    }

    /// Outside the admissible set (never from rest): the hardest braking the input and rate
    /// limits allow, as a one-point interval.
    fn surge_braking_only(&self) -> (f64, f64) {
        let s = &self.state;
        let lo = (-self.a_max).max(s.a_x - self.da_max);
        let hi = self.a_max.min(s.a_x + self.da_max);
        let a = (-s.v / self.dt).clamp(lo, hi);
        let a = if s.x > self.x_max {
            lo.min(a)
        } else if s.x < -self.x_max {
            hi.max(a)
        } else {
            a
        };
        (a, a)
    }

    /// Stopping position after applying `a` over this step, then braking.
    /// The braking extent after applying `a` over this step, in units of the limits: the lowest
    /// and highest of `x/x_max` and `v/v_max` on the way to rest. Without a jerk limit braking
    /// only slows the platform, so the speed is that after this step (bounded linearly in
    /// [`Envelope::surge_interval`]) and the position extreme is where it stops.
    fn surge_stop(&self, a: f64) -> (f64, f64) {
        let s = &self.state;
        let dt = self.dt;
        let x1 = s.x + s.v * dt + 0.5 * a * dt * dt;
        let v1 = s.v + a * dt;
        if self.da_max.is_finite() {
            return self.surge_extent_jerk(x1, v1, a);
        }
        let d = braking_distance_accel(v1.abs(), self.a_max, dt);
        let p = if v1 >= 0.0 { x1 + d } else { x1 - d };
        (p / self.x_max, p / self.x_max)
    }

    /// Jerk-limited braking from `(x, v, a)` to rest: the lowest and highest of `x/x_max` and
    /// `v/v_max` on the way (the speed still grows while the acceleration is jerked down). The policy is Markov (the next acceleration depends on the state only), so from any
    /// state on its path it continues the same path: the set of states it brings to rest inside
    /// the limits is invariant.
    fn surge_extent_jerk(&self, mut x: f64, mut v: f64, mut a: f64) -> (f64, f64) {
        let dt = self.dt;
        let da = self.da_max;
        let j = da / dt;
        let (sx, sv) = (1.0 / self.x_max, 1.0 / self.v_max);
        let (mut lo, mut hi) = ((x * sx).min(v * sv), (x * sx).max(v * sv));
        // Bounded: ramping the acceleration over 2·a_max twice and braking from v_max, plus
        // slack for the final approach (`jerk_max ≥ 1 m/s³` is validated, so at most ~14 000
        // steps at a_max = 35 m/s²).
        let steps = (4.0 * self.a_max / da + self.v_max / (self.a_max * dt)).ceil() as usize + 64;
        for _ in 0..steps.min(1_000_000) {
            if v == 0.0 && a == 0.0 {
                break;
            }
            let a_next = jerk_braking_accel(v, a, self.a_max, da, j, dt);
            x += v * dt + 0.5 * a_next * dt * dt;
            v += a_next * dt;
            a = a_next;
            lo = lo.min(x * sx).min(v * sv);
            hi = hi.max(x * sx).max(v * sv);
        }
        (lo, hi)
    }

    /// The interval of admissible pitch rates from the current state.
    pub fn pitch_interval(&self) -> (f64, f64) {
        let s = &self.state;
        let dt = self.dt;
        let mut lo = (-self.w_max).max(s.w_pitch - self.dw_max);
        let mut hi = self.w_max.min(s.w_pitch + self.dw_max);
        lo = lo.max((-self.theta_max - s.theta) / dt);
        hi = hi.min((self.theta_max - s.theta) / dt);
        if lo > hi {
            return self.pitch_braking_only();
        }
        let stop = |w: f64| {
            let th1 = s.theta + w * dt;
            let d = braking_distance_rate(w.abs(), self.dw_max, dt);
            let p = if w >= 0.0 { th1 + d } else { th1 - d };
            (p, p)
        };
        let (lo, hi) = shrink(lo, hi, stop, -self.theta_max, self.theta_max);
        if lo > hi {
            return self.pitch_braking_only();
        }
        (lo, hi)
    }

    fn pitch_braking_only(&self) -> (f64, f64) {
        let s = &self.state;
        let lo = (-self.w_max).max(s.w_pitch - self.dw_max);
        let hi = self.w_max.min(s.w_pitch + self.dw_max);
        let w = if s.theta > 0.0 {
            lo
        } else if s.theta < 0.0 {
            hi
        } else {
            0.0f64.clamp(lo, hi)
        };
        (w, w)
    }
}

/// Shrink `[lo, hi]` to the commands whose braking extent `stop(u) = (lowest, highest)`
/// position lies in `[pmin, pmax]`, assuming both ends are monotone non-decreasing in `u`. Returns an empty
/// interval (`lo > hi`) when none qualifies.
fn shrink(
    mut lo: f64,
    mut hi: f64,
    stop: impl Fn(f64) -> (f64, f64),
    pmin: f64,
    pmax: f64,
) -> (f64, f64) {
    // A wanted command is judged against the limits themselves (plus round-off); a boundary is
    // placed a hair (1e-6 of the half-range) inside them, so that a path riding the limit
    // stays admissible from the next state despite round-off.
    let half = 0.5 * (pmax - pmin);
    let (cmin, cmax) = (pmin - 1e-12 * half, pmax + 1e-12 * half);
    let (tmin, tmax) = (pmin + 1e-6 * half, pmax - 1e-6 * half);
    // Upper end: the wanted range's top if admissible, else the largest u reaching ≤ tmax.
    if stop(hi).1 > cmax {
        if stop(lo).1 > tmax {
            return (1.0, 0.0);
        }
        let (mut a, mut b) = (lo, hi);
        for _ in 0..HALVINGS {
            let m = 0.5 * (a + b);
            if stop(m).1 > tmax {
                b = m;
            } else {
                a = m;
            }
        }
        hi = a;
    }
    // Lower end, likewise.
    if stop(lo).0 < cmin {
        if stop(hi).0 < tmin {
            return (1.0, 0.0);
        }
        let (mut a, mut b) = (lo, hi);
        for _ in 0..HALVINGS {
            let m = 0.5 * (a + b);
            if stop(m).0 < tmin {
                a = m;
            } else {
                b = m;
            }
        }
        lo = b;
    }
    (lo, hi)
}

/// The next acceleration of the jerk-limited braking policy from `(v, a)`: the time-optimal
/// switching curve `a* = −sign(v)·min(a_max, √(2 j |v|))` (reaching `v = 0` together with
/// `a = 0`), approached at the jerk limit `da` per step. Close to rest, where one step can land
/// exactly, it lands: the acceleration that zeroes the velocity in this step if the jerk limit
/// allows, and 0 once the velocity is 0.
fn jerk_braking_accel(v: f64, a: f64, a_max: f64, da: f64, j: f64, dt: f64) -> f64 {
    let (lo, hi) = ((a - da).max(-a_max), (a + da).min(a_max));
    let stop_now = -v / dt;
    if (lo..=hi).contains(&stop_now) && (stop_now.abs() <= da) {
        // Zero the velocity with an acceleration small enough to be jerked back to 0 next.
        return stop_now;
    }
    let target = -v.signum() * a_max.min((2.0 * j * v.abs()).sqrt());
    target.clamp(lo, hi)
}

/// The braking policy of a translation (the stopping argument, module docs): from speed `v`
/// with the last held acceleration `a_prev`, the next acceleration. Without a jerk limit
/// (`da_max = ∞`) the hardest deceleration that does not reverse the motion,
/// `clamp(−v/dt, −a_max, a_max)`; with one (`da_max = j_max·dt`) the jerk-limited policy of the
/// time-optimal switching curve.
///
/// ```
/// use mca_cueing::envelope::brake_accel;
/// assert_eq!(brake_accel(1.0, 0.0, 5.0, f64::INFINITY, 0.01), -5.0);
/// assert_eq!(brake_accel(0.01, 0.0, 5.0, f64::INFINITY, 0.01), -1.0);
/// ```
pub fn brake_accel(v: f64, a_prev: f64, a_max: f64, da_max: f64, dt: f64) -> f64 {
    if da_max.is_finite() {
        if v == 0.0 && a_prev == 0.0 {
            return 0.0;
        }
        jerk_braking_accel(v, a_prev, a_max, da_max, da_max / dt, dt)
    } else {
        (-v / dt).clamp(-a_max, a_max)
    }
}

/// The braking policy of a rotation whose rate is the held input (module docs): the rate
/// `ω` moved towards 0 by at most `dw_max = α_max·dt`.
///
/// ```
/// use mca_cueing::envelope::brake_rate;
/// assert_eq!(brake_rate(0.5, 0.2), 0.3);
/// assert_eq!(brake_rate(-0.1, 0.2), 0.0);
/// ```
pub fn brake_rate(w: f64, dw_max: f64) -> f64 {
    w - w.clamp(-dw_max, dw_max)
}

/// Distance travelled braking from speed `v ≥ 0` with held accelerations of at most `a_max`
/// per step of `dt`, the last one exactly `−v_n/dt` (see the module docs).
///
/// ```
/// use mca_cueing::envelope::braking_distance_accel;
/// // Braking from 1 m/s at 10 m/s² with dt = 0.01: the continuous v²/(2a) = 0.05 m, plus at
/// // most a·dt²/8.
/// let d = braking_distance_accel(1.0, 10.0, 0.01);
/// assert!(d >= 0.05 && d <= 0.05 + 10.0 * 1e-4 / 8.0 + 1e-15);
/// ```
pub fn braking_distance_accel(v: f64, a_max: f64, dt: f64) -> f64 {
    let step = a_max * dt;
    let n = (v / step).floor();
    let rest = v - n * step;
    n * v * dt - 0.5 * a_max * dt * dt * n * n + 0.5 * rest * dt
}

/// Distance travelled by a position whose rate `ω ≥ 0` is the held input, braking it by at most
/// `dw_max` per step of `dt`: `dt (n ω − dw_max n(n+1)/2)`, `n = ⌊ω/dw_max⌋`.
///
/// ```
/// use mca_cueing::envelope::braking_distance_rate;
/// // ω = 0.5 rad/s, 0.2 rad/s per step: rates 0.3, 0.1, then 0 → (0.3 + 0.1)·dt.
/// assert!((braking_distance_rate(0.5, 0.2, 0.01) - 0.004).abs() < 1e-15);
/// ```
pub fn braking_distance_rate(w: f64, dw_max: f64, dt: f64) -> f64 {
    let n = (w / dw_max).floor();
    dt * (n * w - dw_max * n * (n + 1.0) / 2.0)
}
