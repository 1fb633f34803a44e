//! The record of a closed-loop run: its [`Trajectory`] (one row per sample, written by the
//! closed loop, [`crate::closed_loop`]) and the result of its hexapod check ([`HexapodCheck`],
//! [`crate::sixdof::run_channel`]), from which [`crate::metrics`] computes the measures.

use crate::channel::Channel;
use serde::Serialize;

/// A closed-loop run, one row per sample (column vectors of equal length).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Name of the algorithm that produced it.
    pub algorithm: String,
    /// The channel it belongs to ([`crate::channel`]; the columns are in its channel frame).
    pub channel: Channel,
    /// Sample time (s).
    pub dt: f64,
    /// Sample times `t_k` (s).
    pub t: Vec<f64>,
    /// Commanded surge acceleration over `[t_k, t_k + dt)` (m/s²).
    pub a_x_cmd: Vec<f64>,
    /// Commanded pitch rate over `[t_k, t_k + dt)` (rad/s).
    pub w_pitch_cmd: Vec<f64>,
    /// Reference sensed specific force (m/s²).
    pub f_hat_ref: Vec<f64>,
    /// Reference sensed pitch rate (rad/s).
    pub w_hat_ref: Vec<f64>,
    /// Platform sensed specific force `f̂_k` (m/s²).
    pub f_hat: Vec<f64>,
    /// Platform sensed pitch rate `ω̂_k` (rad/s).
    pub w_hat: Vec<f64>,
    /// Platform surge `x_k` (m).
    pub x: Vec<f64>,
    /// Platform surge velocity `v_k` (m/s).
    pub v: Vec<f64>,
    /// Platform pitch `θ_k` (rad).
    pub theta: Vec<f64>,
    /// Wall-clock time of each `step` call (µs).
    pub step_us: Vec<f64>,
    /// Solver iterations per step.
    pub iterations: Vec<usize>,
    /// Whether the step needed the infeasibility fallback.
    pub infeasible: Vec<bool>,
    /// Largest output-constraint slack accepted by the softened fallback (0 if not used).
    pub max_slack: Vec<f64>,
    /// Whether the safety envelope changed the algorithm's command at this step.
    pub envelope: Vec<bool>,
    /// Whether the vehicle sample was implausible (clipped or replaced by the guard).
    pub implausible: Vec<bool>,
    /// Hexapod inverse-kinematics check, if run ([`crate::sixdof::run_channel`]).
    pub hexapod: Option<HexapodCheck>,
    /// The platform's check of the rows' poses against its position box, if run
    /// ([`crate::sixdof::run_channel`]).
    pub position_box: Option<PositionBoxCheck>,
}

impl Trajectory {
    /// An empty trajectory with room for `n` rows.
    pub fn with_capacity(algorithm: &str, dt: f64, n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Self {
            algorithm: algorithm.to_string(),
            channel: Channel::Longitudinal,
            dt,
            t: v(),
            a_x_cmd: v(),
            w_pitch_cmd: v(),
            f_hat_ref: v(),
            w_hat_ref: v(),
            f_hat: v(),
            w_hat: v(),
            x: v(),
            v: v(),
            theta: v(),
            step_us: v(),
            iterations: Vec::with_capacity(n),
            infeasible: Vec::with_capacity(n),
            max_slack: Vec::with_capacity(n),
            envelope: Vec::with_capacity(n),
            implausible: Vec::with_capacity(n),
            hexapod: None,
            position_box: None,
        }
    }

    /// Append one row of signals: `cmd = [a_x, ω_θ]`, `reference = [f̂_ref, ω̂_ref]`,
    /// `sensed = [f̂, ω̂]`, `states = [x, v, θ]`.
    pub fn push_row(
        &mut self,
        t: f64,
        cmd: [f64; 2],
        reference: [f64; 2],
        sensed: [f64; 2],
        states: [f64; 3],
    ) {
        self.t.push(t);
        self.a_x_cmd.push(cmd[0]);
        self.w_pitch_cmd.push(cmd[1]);
        self.f_hat_ref.push(reference[0]);
        self.w_hat_ref.push(reference[1]);
        self.f_hat.push(sensed[0]);
        self.w_hat.push(sensed[1]);
        self.x.push(states[0]);
        self.v.push(states[1]);
        self.theta.push(states[2]);
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// `true` if there are no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The columns of `trajectory.csv`, in order.
    pub const CSV_COLUMNS: [&'static str; 16] = [
        "t",
        "a_x_cmd",
        "w_pitch_cmd",
        "f_hat_ref",
        "w_hat_ref",
        "f_hat",
        "w_hat",
        "x",
        "v",
        "theta",
        "step_us",
        "iterations",
        "infeasible",
        "max_slack",
        "envelope",
        "implausible",
    ];

    /// Write the trajectory as CSV (header [`Trajectory::CSV_COLUMNS`]).
    pub fn write_csv<W: std::io::Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "{}", Self::CSV_COLUMNS.join(","))?;
        for k in 0..self.len() {
            writeln!(
                w,
                "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:.3},{},{},{:e},{},{}",
                self.t[k],
                self.a_x_cmd[k],
                self.w_pitch_cmd[k],
                self.f_hat_ref[k],
                self.w_hat_ref[k],
                self.f_hat[k],
                self.w_hat[k],
                self.x[k],
                self.v[k],
                self.theta[k],
                self.step_us.get(k).copied().unwrap_or(0.0),
                self.iterations.get(k).copied().unwrap_or(0),
                u8::from(self.infeasible.get(k).copied().unwrap_or(false)),
                self.max_slack.get(k).copied().unwrap_or(0.0),
                u8::from(self.envelope.get(k).copied().unwrap_or(false)),
                u8::from(self.implausible.get(k).copied().unwrap_or(false)),
            )?;
        }
        Ok(())
    }
}

/// Result of checking the poses of a trajectory's rows against the platform's position box
/// (the pose `t_0` neutral to `t_{N-1}`, as [`HexapodCheck`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PositionBoxCheck {
    /// The box's half widths, in the order `x, y, z, roll, pitch, yaw` (m, rad).
    pub half_widths: [f64; 6],
    /// Rows whose pose has a position outside the box.
    pub violations: usize,
}

/// Result of checking the platform trajectory through the hexapod inverse kinematics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct HexapodCheck {
    /// Shortest leg length reached (m).
    pub min_leg: f64,
    /// Longest leg length reached (m).
    pub max_leg: f64,
    /// Allowed minimum leg length (m).
    pub leg_min_allowed: f64,
    /// Allowed maximum leg length (m).
    pub leg_max_allowed: f64,
    /// Largest |leg speed| reached, by finite differences of the lengths (m/s).
    pub max_leg_speed: f64,
    /// Largest |leg acceleration| reached, by second differences of the lengths (m/s²).
    pub max_leg_acceleration: f64,
    /// The actuators' speed limit (m/s), if any.
    pub leg_speed_allowed: Option<f64>,
    /// The actuators' acceleration limit (m/s²), if any.
    pub leg_acceleration_allowed: Option<f64>,
    /// Samples at which some leg is faster than its actuator's limit.
    pub speed_violations: usize,
    /// Samples at which some leg accelerates beyond its actuator's limit.
    pub acceleration_violations: usize,
    /// Samples at which some leg is outside its range, its speed or its acceleration limit (or
    /// the pose has no IK solution).
    pub violations: usize,
}
