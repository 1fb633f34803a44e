//! The live loop's safety behaviour, as a platform operator expects it (see `docs/live.md`):
//!
//! * **Start-up ramp.** The platform starts in the neutral pose, at rest. When telemetry
//!   arrives the vehicle samples handed to the controller are faded in over
//!   [`SafetySettings::ramp`] seconds with the raised cosine `g = (1 − cos(π k/N))/2`, so a game
//!   that is already at speed, in a corner or braking does not kick the platform.
//! * **Telemetry loss.** No accepted sample for [`SafetySettings::timeout`] seconds (by the
//!   loop's clock) hands the platform to the **neutral return**: a minimum-jerk (quintic) path
//!   from the current position, velocity and acceleration of each axis to the neutral pose at
//!   rest, re-planned every step from the platform's state and landed exactly by a two-step
//!   dead-beat, in the shortest duration `T` of a 0.25 s grid in
//!   [[`ReturnLimits::min_time`], [`ReturnLimits::max_time`]] whose path keeps the gentle
//!   [`ReturnLimits`] (translation acceleration and jerk, rotation rate and acceleration). The
//!   loop runs one return per channel (in the channel frame: surge and pitch, sway and roll,
//!   heave, yaw), all with the longest duration any channel needs, so that the six axes land
//!   together. It ends
//!   in the neutral pose at rest, exactly ([`at_neutral`]); the controller is then reset and a
//!   new start-up ramp begins as soon as packets are back. Packets that come back during a
//!   return wait for its end.
//! * **Ctrl-C** (or `--duration` reached) starts the same return; the loop exits at neutral.
//! * **The envelope.** Every command the loop sends — the controller's, the return's, the idle
//!   zero — passes through the safety envelope of its channel ([`mca_cueing::Envelope`]) that
//!   tracks the platform from the commands actually sent: no command ever leaves it, whatever
//!   the controller or the return path asked for. (The MPC's commands are already inside its own
//!   identical envelope and pass unchanged, bit for bit.)
//!
//! A return takes its planned duration (a whole number of steps) and one step of zero command
//! after it: at most [`ReturnLimits::max_time`] plus two steps (default 10.02 s) from anywhere
//! in the workspace; from the Table I corners at rest (x = ±0.15 m, θ = ±0.1047 rad) the
//! defaults take 4.0 s, set by the 0.05 rad/s pitch rate of the return — the tests check both.
//! With the loss timeout before it, the platform is back at neutral at most
//! `timeout + max_time + 3·dt` after the last packet (default 10.53 s; typically 1.5–4.5 s).

use mca_cueing::envelope::EnvelopeState;

/// What the loop is doing (the `mode` byte of the output packet).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Mode {
    /// Neutral pose, at rest, waiting for telemetry.
    #[default]
    Idle = 0,
    /// Fading the controller in after telemetry arrived.
    Ramp = 1,
    /// Cueing.
    Active = 2,
    /// Returning to neutral after a telemetry loss.
    Returning = 3,
    /// Returning to neutral before exiting (Ctrl-C, `--duration`).
    Stopping = 4,
}

impl Mode {
    /// Lower-case name for status lines.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Idle => "idle",
            Mode::Ramp => "ramp",
            Mode::Active => "active",
            Mode::Returning => "returning",
            Mode::Stopping => "stopping",
        }
    }
}

/// The gentle limits of the neutral return (targets for its path; the platform's own limits
/// are enforced by the envelope in any case).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReturnLimits {
    /// Largest translation (surge, sway, heave) acceleration of the path (m/s²). Default 1.0.
    pub accel: f64,
    /// Largest translation jerk of the path (m/s³). Default 5.0.
    pub jerk: f64,
    /// Largest rotation (pitch, roll, yaw) rate of the path (rad/s). Default 0.05 (below the
    /// 3.6 °/s = 0.063 rad/s pitch-rate perception threshold).
    pub rate: f64,
    /// Largest rotation acceleration of the path (rad/s²). Default 0.5.
    pub alpha: f64,
    /// Shortest return (s). Default 0.5.
    pub min_time: f64,
    /// Longest return (s): when even this duration exceeds the limits above, the path takes it
    /// anyway (the envelope still holds the platform's limits). Default 10.
    pub max_time: f64,
}

impl Default for ReturnLimits {
    fn default() -> Self {
        Self {
            accel: 1.0,
            jerk: 5.0,
            rate: 0.05,
            alpha: 0.5,
            min_time: 0.5,
            max_time: 10.0,
        }
    }
}

/// Safety settings of the live loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetySettings {
    /// Telemetry loss: no accepted sample for this long (s). Default 0.5.
    pub timeout: f64,
    /// Start-up ramp (s; 0 = none). Default 2.
    pub ramp: f64,
    /// The neutral return.
    pub ret: ReturnLimits,
}

impl Default for SafetySettings {
    fn default() -> Self {
        Self {
            timeout: 0.5,
            ramp: 2.0,
            ret: ReturnLimits::default(),
        }
    }
}

impl SafetySettings {
    /// Check every value (finite, positive where it must be).
    pub fn validate(&self) -> Result<(), crate::LiveError> {
        let bad = |field: &'static str, v: f64, what: &str| crate::LiveError::InvalidConfig {
            field,
            reason: format!("{} {what}", mca_cueing::error::num(v)),
        };
        if !(self.timeout.is_finite() && self.timeout > 0.0) {
            return Err(bad("timeout", self.timeout, "must be finite and > 0 s"));
        }
        if !(self.ramp.is_finite() && (0.0..=600.0).contains(&self.ramp)) {
            return Err(bad("ramp", self.ramp, "must be in [0, 600] s"));
        }
        let r = &self.ret;
        for (f, v) in [
            ("return.accel", r.accel),
            ("return.jerk", r.jerk),
            ("return.rate", r.rate),
            ("return.alpha", r.alpha),
            ("return.min_time", r.min_time),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(f, v, "must be finite and > 0"));
            }
        }
        if !(r.max_time.is_finite() && r.max_time >= r.min_time && r.max_time <= 600.0) {
            return Err(bad(
                "return.max_time",
                r.max_time,
                "must be in [return.min_time, 600] s",
            ));
        }
        Ok(())
    }
}

/// The start-up ramp's gain at step `k` of `n` (`n = 0`: no ramp).
pub fn ramp_gain(k: usize, n: usize) -> f64 {
    if k >= n {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * k as f64 / n as f64).cos())
    }
}

/// `true` when the platform is in the neutral pose at rest with a zero command, to round-off
/// (1e-12 of each limit).
pub fn at_neutral(s: &EnvelopeState, limits: &mca_cueing::Limits) -> bool {
    let tol = 1e-12;
    s.x.abs() <= tol * limits.translation_max
        && s.v.abs() <= tol * limits.velocity_max
        && s.theta.abs() <= tol * limits.rotation_max
        && s.a_x.abs() <= tol * limits.acceleration_max
        && s.w_pitch.abs() <= tol * limits.rotation_rate_max
}

/// Coefficients `[c3, c4, c5]` of the quintic `p(τ) = p0 + v0 τ + a0 τ²/2 + c3 τ³ + c4 τ⁴ + c5 τ⁵`
/// that reaches `p = ṗ = p̈ = 0` at `τ = T`.
pub fn quintic(p0: f64, v0: f64, a0: f64, t: f64) -> [f64; 3] {
    let (t2, t3) = (t * t, t * t * t);
    [
        (-20.0 * p0 - 12.0 * v0 * t - 3.0 * a0 * t2) / (2.0 * t3),
        (30.0 * p0 + 16.0 * v0 * t + 3.0 * a0 * t2) / (2.0 * t3 * t),
        (-12.0 * p0 - 6.0 * v0 * t - a0 * t2) / (2.0 * t3 * t2),
    ]
}

/// Largest `|p̈|` and `|p⃛|` of the quintic from `(p0, v0, a0)` over `[0, T]` (sampled at 200
/// points plus the ends; the jerk is a quadratic, its extremes are at the ends or its vertex).
fn quintic_peaks(p0: f64, v0: f64, a0: f64, t: f64) -> (f64, f64, f64) {
    let [c3, c4, c5] = quintic(p0, v0, a0, t);
    let (mut vel, mut acc, mut jerk) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..=200 {
        let s = t * i as f64 / 200.0;
        let v = v0 + a0 * s + 3.0 * c3 * s * s + 4.0 * c4 * s.powi(3) + 5.0 * c5 * s.powi(4);
        let a = a0 + 6.0 * c3 * s + 12.0 * c4 * s * s + 20.0 * c5 * s.powi(3);
        let j = 6.0 * c3 + 24.0 * c4 * s + 60.0 * c5 * s * s;
        vel = vel.max(v.abs());
        acc = acc.max(a.abs());
        jerk = jerk.max(j.abs());
    }
    (vel, acc, jerk)
}

/// Largest `|p|` of the quintic from `(p0, v0, a0)` over `[0, T]` (sampled at 200 points plus the
/// ends).
fn quintic_reach(p0: f64, v0: f64, a0: f64, t: f64) -> f64 {
    let [c3, c4, c5] = quintic(p0, v0, a0, t);
    (0..=200)
        .map(|i| {
            let s = t * i as f64 / 200.0;
            (p0 + v0 * s + 0.5 * a0 * s * s + c3 * s.powi(3) + c4 * s.powi(4) + c5 * s.powi(5))
                .abs()
        })
        .fold(0.0, f64::max)
}

/// The neutral return of one channel, in its channel frame (translation `x`, rotation `θ`;
/// see the module docs). The live loop runs one per channel with a common duration. A return
/// whose path would leave the position limits (the platform moving fast towards a limit when
/// the return begins) first brakes to rest with the envelope's own braking
/// ([`mca_cueing::Envelope::stop_command`], admissible by construction) and then follows the
/// path from rest ([`NeutralReturn::braking`], [`NeutralReturn::resume`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeutralReturn {
    limits: ReturnLimits,
    dt: f64,
    /// Planned duration (s) and steps taken since the return began.
    duration: f64,
    k: usize,
    /// The path's own surge acceleration, pitch rate and pitch acceleration at the start of
    /// this step (the quintic's derivatives, continued from the previous plan: the commands
    /// are step means of the path, so re-planning from them would bend it).
    surge_acc: f64,
    pitch_rate: f64,
    pitch_acc: f64,
    /// Braking to rest before the path ([`NeutralReturn::start_within`]).
    braking: bool,
}

impl NeutralReturn {
    /// A return with these limits at sample time `dt` (not started).
    pub fn new(limits: ReturnLimits, dt: f64) -> Self {
        Self {
            limits,
            dt,
            duration: 0.0,
            k: 0,
            surge_acc: 0.0,
            pitch_rate: 0.0,
            pitch_acc: 0.0,
            braking: false,
        }
    }

    /// The planned duration of the current return (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Steps taken in the current return.
    pub fn steps(&self) -> usize {
        self.k
    }

    /// Begin a return from the platform state `s`: choose the duration ([`NeutralReturn::plan`]).
    pub fn start(&mut self, s: &EnvelopeState) {
        let t = self.plan(s);
        self.start_for(s, t);
    }

    /// The duration (s) a return from `s` would take: the shortest of the 0.25 s grid from
    /// [`ReturnLimits::min_time`] whose path keeps the return's limits, at most
    /// [`ReturnLimits::max_time`].
    pub fn plan(&self, s: &EnvelopeState) -> f64 {
        let l = &self.limits;
        let mut t = l.min_time;
        loop {
            let (_, acc, jerk) = quintic_peaks(s.x, s.v, s.a_x, t);
            let (rate, alpha, _) = quintic_peaks(s.theta, s.w_pitch, 0.0, t);
            let ok = acc <= l.accel && jerk <= l.jerk && rate <= l.rate && alpha <= l.alpha;
            if ok || t >= l.max_time {
                break;
            }
            t = (t + 0.25).min(l.max_time);
        }
        t
    }

    /// Begin a return from `s` that takes `duration` (s; e.g. the longest
    /// [`NeutralReturn::plan`] of all channels, so that the platform lands at once), rounded up
    /// to a whole number of steps, at least 3 (the dead-beat landing takes the last two).
    pub fn start_for(&mut self, s: &EnvelopeState, duration: f64) {
        self.braking = false;
        let n = ((duration / self.dt).ceil() as usize).max(3);
        self.duration = n as f64 * self.dt;
        self.k = 0;
        self.surge_acc = s.a_x;
        self.pitch_rate = s.w_pitch;
        self.pitch_acc = 0.0;
    }

    /// [`NeutralReturn::start_for`], unless the path of `duration` from `s` would leave the
    /// position limits `translation_max` / `rotation_max` of `limits`: then the return brakes to rest first
    /// ([`NeutralReturn::braking`]; the caller sends the envelope's braking command and calls
    /// [`NeutralReturn::resume`] once the platform is at rest).
    pub fn start_within(&mut self, s: &EnvelopeState, duration: f64, limits: &mca_cueing::Limits) {
        self.start_for(s, duration);
        let t = self.duration;
        self.braking = quintic_reach(s.x, s.v, s.a_x, t) > limits.translation_max
            || quintic_reach(s.theta, s.w_pitch, 0.0, t) > limits.rotation_max;
    }

    /// This step's command from the envelope `env` (whose limits are `limits`): while the
    /// return brakes, the envelope's braking ([`mca_cueing::Envelope::stop_command`]) until the
    /// platform is at rest (rates and acceleration within 1e-9 of their limits), then the path
    /// from there ([`NeutralReturn::resume`]); otherwise [`NeutralReturn::command`].
    pub fn command_in(
        &mut self,
        env: &mca_cueing::Envelope,
        limits: &mca_cueing::Limits,
    ) -> [f64; 2] {
        let s = env.state();
        if self.braking {
            let tol = 1e-9;
            let at_rest = s.v.abs() <= tol * limits.velocity_max
                && s.a_x.abs() <= tol * limits.acceleration_max
                && s.w_pitch.abs() <= tol * limits.rotation_rate_max;
            if !at_rest {
                return env.stop_command();
            }
            self.resume(&s);
        }
        self.command(&s)
    }

    /// `true` while the return brakes to rest before its path.
    pub fn braking(&self) -> bool {
        self.braking
    }

    /// End the braking at the rest state `s`: the path from there, with its own duration
    /// ([`NeutralReturn::plan`]).
    pub fn resume(&mut self, s: &EnvelopeState) {
        let t = self.plan(s);
        self.start_for(s, t);
    }

    /// `true` once the planned path and the zero command after it have been sent (the
    /// platform is then at neutral, at rest).
    pub fn done(&self) -> bool {
        !self.braking && self.k > self.steps_planned()
    }

    fn steps_planned(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// The command `[a_x, ω_θ]` for this step from the platform state `s` (allocation-free).
    pub fn command(&mut self, s: &EnvelopeState) -> [f64; 2] {
        let dt = self.dt;
        let left = self.steps_planned().saturating_sub(self.k);
        self.k += 1;
        if left == 0 {
            return [0.0, 0.0];
        }
        // Surge: the quintic's mean acceleration over the step, so that the velocity follows
        // the path exactly at the step ends; the last two steps land (x, v) on zero exactly.
        let a = match left {
            2 => -(s.x + 1.5 * s.v * dt) / (dt * dt),
            1 => -s.v / dt,
            _ => {
                let t = left as f64 * dt;
                let a0 = self.surge_acc;
                let [c3, c4, c5] = quintic(s.x, s.v, a0, t);
                let v1 = s.v
                    + a0 * dt
                    + 3.0 * c3 * dt * dt
                    + 4.0 * c4 * dt.powi(3)
                    + 5.0 * c5 * dt.powi(4);
                self.surge_acc = a0 + 6.0 * c3 * dt + 12.0 * c4 * dt * dt + 20.0 * c5 * dt.powi(3);
                (v1 - s.v) / dt
            }
        };
        // Pitch (the rate is the input): the quintic's mean rate over the step; the last step
        // lands θ on zero exactly.
        let w = if left == 1 {
            -s.theta / dt
        } else {
            let t = left as f64 * dt;
            let (w0, a0) = (self.pitch_rate, self.pitch_acc);
            let [c3, c4, c5] = quintic(s.theta, w0, a0, t);
            let th1 = s.theta
                + w0 * dt
                + 0.5 * a0 * dt * dt
                + c3 * dt.powi(3)
                + c4 * dt.powi(4)
                + c5 * dt.powi(5);
            self.pitch_rate =
                w0 + a0 * dt + 3.0 * c3 * dt * dt + 4.0 * c4 * dt.powi(3) + 5.0 * c5 * dt.powi(4);
            self.pitch_acc = a0 + 6.0 * c3 * dt + 12.0 * c4 * dt * dt + 20.0 * c5 * dt.powi(3);
            (th1 - s.theta) / dt
        };
        [a, w]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_reaches_rest() {
        let (p0, v0, a0, t) = (0.1, -0.3, 2.0, 1.7);
        let [c3, c4, c5] = quintic(p0, v0, a0, t);
        let p = p0 + v0 * t + 0.5 * a0 * t * t + c3 * t.powi(3) + c4 * t.powi(4) + c5 * t.powi(5);
        let v = v0 + a0 * t + 3.0 * c3 * t * t + 4.0 * c4 * t.powi(3) + 5.0 * c5 * t.powi(4);
        let a = a0 + 6.0 * c3 * t + 12.0 * c4 * t * t + 20.0 * c5 * t.powi(3);
        assert!(
            p.abs() < 1e-12 && v.abs() < 1e-12 && a.abs() < 1e-12,
            "{p} {v} {a}"
        );
    }

    #[test]
    fn ramp_is_smooth_and_ends_at_one() {
        assert_eq!(ramp_gain(0, 200), 0.0);
        assert!((ramp_gain(100, 200) - 0.5).abs() < 1e-15);
        assert_eq!(ramp_gain(200, 200), 1.0);
        assert_eq!(ramp_gain(0, 0), 1.0);
    }
}
