//! The offline closed-loop runner and its [`Trajectory`].
//!
//! [`run_closed_loop`] feeds a [`Scenario`] sample by sample to any [`CueingAlgorithm`] and
//! simulates the MCA plant ([`McaPlant`]) with the commands it returns, independently of whatever
//! model the algorithm keeps internally. Row `k` of the trajectory holds
//!
//! * `t_k`, the command `u_k = [a_x, ω_θ]` applied over `[t_k, t_k + dt)`,
//! * the reference sensations `f̂_ref[k]`, `ω̂_ref[k]` ([`crate::reference`]),
//! * the platform sensations and states `y_k = C x_k + D u_k = [f̂, ω̂, x, v, θ]` at `t_k`,
//!
//! with the platform at rest in the neutral pose at `t_0` (`x_0 = 0`). The wall-clock time of
//! each `step` call is recorded (µs), as are the algorithm's diagnostics.

use crate::algorithm::CueingAlgorithm;
use crate::config::{Scaling, ValidatedConfig};
use crate::controller::MpcCueing;
use crate::envelope::Plausibility;
use crate::error::CueingError;
use crate::metrics::{HexapodCheck, Metrics};
use crate::plant::{McaPlant, NY, PlantSim, VestibularModels, Y_F_HAT, Y_THETA, Y_V, Y_W_HAT, Y_X};
use crate::reference::ReferenceGenerator;
use crate::scenario::Scenario;
use mca_hexapod::{Geometry, Pose};
use std::time::Instant;

/// A closed-loop run, one row per sample (column vectors of equal length).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Name of the algorithm that produced it.
    pub algorithm: String,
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
    /// Hexapod inverse-kinematics check, if run ([`check_hexapod`]).
    pub hexapod: Option<HexapodCheck>,
}

impl Trajectory {
    /// An empty trajectory with room for `n` rows.
    pub fn with_capacity(algorithm: &str, dt: f64, n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Self {
            algorithm: algorithm.to_string(),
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

/// Everything the runner needs besides the algorithm: the plant to simulate and the reference.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    plant: McaPlant,
    models: VestibularModels,
    scaling: Scaling,
    plausible: Plausibility,
}

impl ClosedLoop {
    /// A closed loop with the given vestibular models, scaling and sample time.
    pub fn new(models: VestibularModels, scaling: Scaling, dt: f64) -> Result<Self, CueingError> {
        Ok(Self {
            plant: McaPlant::new(&models, dt)?,
            models,
            scaling,
            plausible: Plausibility::default(),
        })
    }

    /// The same with other plausibility bounds for the reference sensations (the vehicle
    /// samples are guarded as the controllers guard them, [`crate::envelope`]).
    pub fn with_plausibility(mut self, bounds: Plausibility) -> Self {
        self.plausible = bounds;
        self
    }

    /// The closed loop a configuration describes.
    pub fn from_config(cfg: &ValidatedConfig) -> Result<Self, CueingError> {
        let v = cfg.vestibular();
        Ok(Self::new(
            VestibularModels::from_presets(v.otolith, v.canal),
            *cfg.scaling(),
            cfg.dt(),
        )?
        .with_plausibility(*cfg.plausible()))
    }

    /// The simulated plant.
    pub fn plant(&self) -> &McaPlant {
        &self.plant
    }

    /// Run `algo` over `scenario` (after [`CueingAlgorithm::reset`]).
    pub fn run<A: CueingAlgorithm + ?Sized>(
        &self,
        algo: &mut A,
        scenario: &Scenario,
    ) -> Result<Trajectory, CueingError> {
        let dt = self.plant.dt();
        if (scenario.dt() - dt).abs() > 1e-12 * dt.max(1.0) {
            return Err(CueingError::InvalidScenario {
                reason: format!(
                    "scenario dt = {} differs from the controller's dt = {dt}",
                    scenario.dt()
                ),
            });
        }
        algo.reset();
        let mut reference = ReferenceGenerator::new(&self.models, self.scaling, dt)?
            .with_plausibility(self.plausible);
        let mut sim = PlantSim::new(self.plant.discrete());
        let mut traj = Trajectory::with_capacity(algo.name(), dt, scenario.len());
        let mut y = [0.0; NY];
        for k in 0..scenario.len() {
            let s = scenario.sample(k);
            let start = Instant::now();
            let cmd = algo.step(&s)?;
            let us = start.elapsed().as_secs_f64() * 1e6;
            let u = [cmd.a_x, cmd.w_pitch];
            if !(u[0].is_finite() && u[1].is_finite()) {
                return Err(CueingError::Stream {
                    index: k,
                    t: s.t,
                    reason: format!("algorithm {} returned a non-finite command", algo.name()),
                });
            }
            let r = reference.step(&s)?;
            sim.output(&u, &mut y);
            traj.push_row(
                s.t,
                u,
                r,
                [y[Y_F_HAT], y[Y_W_HAT]],
                [y[Y_X], y[Y_V], y[Y_THETA]],
            );
            let d = algo.diagnostics();
            traj.step_us.push(us);
            traj.iterations.push(d.iterations);
            traj.infeasible.push(d.infeasible);
            traj.max_slack.push(d.max_slack);
            traj.envelope.push(d.envelope);
            traj.implausible.push(d.implausible);
            sim.advance(&u);
        }
        Ok(traj)
    }
}

/// Check the platform trajectory through the hexapod inverse kinematics: the pose
/// `(x_k, θ_k)` (surge, pitch; other axes neutral) must put every leg inside its range.
pub fn check_hexapod(traj: &Trajectory, geometry: &Geometry) -> Result<HexapodCheck, CueingError> {
    let act = geometry.actuators();
    let mut c = HexapodCheck {
        min_leg: f64::INFINITY,
        max_leg: f64::NEG_INFINITY,
        leg_min_allowed: act.min_length,
        leg_max_allowed: act.max_length,
        violations: 0,
    };
    for k in 0..traj.len() {
        let pose = Pose::surge_pitch(traj.x[k], traj.theta[k]);
        let legs = geometry.leg_lengths(&pose)?;
        let mut bad = false;
        for l in legs {
            c.min_leg = c.min_leg.min(l);
            c.max_leg = c.max_leg.max(l);
            bad |= l < act.min_length || l > act.max_length;
        }
        c.violations += usize::from(bad);
    }
    Ok(c)
}

/// Result of [`simulate`]: the trajectory and its metrics.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The closed-loop trajectory (with the hexapod check filled in).
    pub trajectory: Trajectory,
    /// Its metrics.
    pub metrics: Metrics,
    /// Set-up time of the controller (prediction matrices, `H`, `A`, solver), ms.
    pub setup_ms: f64,
}

/// Build the MPC of `cfg`, run it over `scenario`, check the hexapod (the crate's midsize
/// geometry) and compute the metrics. The convenience entry point of the crate.
///
/// ```no_run
/// use mca_cueing::{CueingConfig, Scenario, simulate};
/// let cfg = CueingConfig { np: 300, nc: 3, ..Default::default() }.validate()?;
/// let sim = simulate(&cfg, &Scenario::builtin(cfg.dt())?)?;
/// println!("RMSE ω̂ = {}", sim.metrics.rmse_w_hat);
/// # Ok::<(), mca_cueing::CueingError>(())
/// ```
pub fn simulate(cfg: &ValidatedConfig, scenario: &Scenario) -> Result<Simulation, CueingError> {
    let start = Instant::now();
    let mut mpc = MpcCueing::new(cfg)?;
    if cfg.reference() == crate::config::ReferenceMode::Preview {
        mpc.load_preview(scenario)?;
    }
    let setup_ms = start.elapsed().as_secs_f64() * 1e3;
    let cl = ClosedLoop::from_config(cfg)?;
    let mut trajectory = cl.run(&mut mpc, scenario)?;
    trajectory.hexapod = Some(check_hexapod(&trajectory, &Geometry::midsize())?);
    let metrics = Metrics::compute(&trajectory, cfg.limits());
    Ok(Simulation {
        trajectory,
        metrics,
        setup_ms,
    })
}

/// Run any algorithm over a scenario with the closed loop of `cfg` and compute its metrics
/// (hexapod check included). For plugging in other algorithms (e.g. a washout filter).
pub fn run_closed_loop<A: CueingAlgorithm + ?Sized>(
    algo: &mut A,
    scenario: &Scenario,
    cfg: &ValidatedConfig,
) -> Result<(Trajectory, Metrics), CueingError> {
    let cl = ClosedLoop::from_config(cfg)?;
    let mut trajectory = cl.run(algo, scenario)?;
    trajectory.hexapod = Some(check_hexapod(&trajectory, &Geometry::midsize())?);
    let metrics = Metrics::compute(&trajectory, cfg.limits());
    Ok((trajectory, metrics))
}
