//! Leg-length constraints in the 6-DoF MPC: one coupled QP over the four channels
//! (`limits = "legs"` in a 6-DoF configuration, docs/six-dof.md §3b, docs/mpc.md).
//!
//! With `limits = "box"` (the default) every channel runs its own condensed QP inside a
//! Cartesian box certified against the leg strokes ([`crate::sixdof::derive_box`]). With
//! `limits = "legs"` the four channel QPs are **stacked** into one ([`LegsCoupler`]): the
//! block-diagonal plant of the four channel plants (their vestibular models, predictors and
//! costs unchanged), with six more outputs, the leg lengths linearised, constrained at every
//! predicted step:
//!
//! ```text
//! L_j(P) ≈ L_j(P̄_i) + J_j (P − P̄_i),    L_min + m + m_lin ≤ … ≤ L_max − m − m_lin,
//! i = 1..Np, j = 1..6,
//! ```
//!
//! with `P` the hexapod pose (a fixed linear map of the channels' position and tilt outputs),
//! `J = ∂L/∂P` at the neutral pose (so that the QP's matrix, its factorisation and `M = A L⁻ᵀ`
//! stay fixed), and the **offsets** `L_j(P̄_i) − J_j P̄_i` re-computed every step from the
//! exact inverse kinematics along the previous step's plan, shifted by one step (the
//! reference trajectory of the linearisation; [`mca_mpc::Mpc::set_output_shift`]). The
//! linearisation error is never assumed away: every plan is **re-checked** by exact inverse
//! kinematics at all `Np` predicted poses against `[L_min + m, L_max − m]`; a plan that fails is
//! re-linearised about itself and solved again (at most [`RELINEARISATIONS`] times), and if it
//! still fails the previous verified plan, shifted, is used if it verifies from the current
//! state; only if neither does is an unverified move sent (counted,
//! [`LegsStats::unverified`]). The per-channel safety envelopes, the leg-space envelope
//! ([`crate::leg_envelope`]: every commanded state stoppable with every leg inside its stroke)
//! and the exact check of every commanded pose by [`crate::sixdof::SixDof::step`] keep the
//! last word.

use crate::algorithm::{CoupledStep, CueingAlgorithm, SolvedMove};
use crate::channel::Channel;
use crate::config::ValidatedConfig;
use crate::controller::mpc_weights_and_bounds;
use crate::error::CueingError;
use crate::plant::{McaPlant, Y_THETA, Y_X};
use crate::recording::{MotionCommand, MotionSample};
use faer::Mat;
use mca_hexapod::{Geometry, Pose};
use mca_mpc::{
    Bounds, Condensed, Mpc, MpcError, MpcSettings, Plant, Reference, SoftPenalty, Weights,
};
use serde::{Deserialize, Serialize};

/// How many times a plan that fails the exact check is re-linearised about itself and solved
/// again in one step before the fallbacks.
pub const RELINEARISATIONS: usize = 2;

/// How the 6-DoF MPC keeps the platform inside its legs' strokes (`limits` in a 6-DoF TOML).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitsMode {
    /// A Cartesian box certified against the strokes, one QP per channel (the default).
    #[default]
    Box,
    /// The six leg lengths as constrained outputs of one coupled QP over all channels.
    Legs,
}

impl LimitsMode {
    /// The TOML value.
    pub fn as_str(self) -> &'static str {
        match self {
            LimitsMode::Box => "box",
            LimitsMode::Legs => "legs",
        }
    }
}

/// The `[legs]` table of a 6-DoF configuration with `limits = "legs"`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegsSettings {
    /// The linearisation margin `m_lin` (m): the QP plans every leg this far inside the
    /// checked stroke `[L_min + m, L_max − m]` (`m` = [`crate::sixdof::STROKE_MARGIN`]), so that
    /// a plan's linearisation error below it passes the exact check without a re-solve.
    #[serde(default = "default_lin_margin")]
    pub lin_margin: f64,
    /// The leg rows' sampling stride `k`: the QP constrains the legs at the predicted steps
    /// `i = 1`, the multiples of `k` and `Np` only (`1`: every step); the exact check of every
    /// plan still covers all `Np` steps (docs/six-dof.md §3b).
    #[serde(default = "default_stride")]
    pub stride: usize,
}

fn default_lin_margin() -> f64 {
    0.003
}

fn default_stride() -> usize {
    DEFAULT_STRIDE
}

/// The default leg-row sampling stride ([`LegsSettings::stride`]; measured, docs/six-dof.md
/// §3b).
pub const DEFAULT_STRIDE: usize = 5;

impl Default for LegsSettings {
    fn default() -> Self {
        Self {
            lin_margin: default_lin_margin(),
            stride: default_stride(),
        }
    }
}

/// The per-axis position limits (order `x, y, z, roll, pitch, yaw`; m, rad) a channel takes in
/// legs mode when its table does not set them: Table I's surge and pitch limits on every
/// translation and rotation. Not a certified box (its corners are outside the strokes): the
/// leg rows of the coupled QP keep the legs inside; these bound each axis alone, for the
/// envelopes and for the rate certification.
pub const LEGS_AXES: [f64; 6] = [0.15, 0.15, 0.15, 0.1047, 0.1047, 0.1047];

/// The acceleration limit (m/s² on the translations, rad/s² on the rotations) a channel takes in
/// legs mode when its table does not set it: certified with the velocity limit
/// [`crate::sixdof::SIX_DOF_VELOCITY`] against the legs' speed and acceleration over the whole
/// per-axis box [`LEGS_AXES`] (the box mode's 6.28 is certified only over the smaller
/// certified box; derived 5.632). A test re-derives it.
pub const LEGS_ACCELERATION: f64 = 5.63;

/// The largest common acceleration limit (m/s², rad/s²; to a relative 1e-4 by bisection on
/// `(0, 1000]`) that [`crate::actuators::check_rates_only`] certifies with the velocity limit
/// `velocity` on every axis over the per-axis position box `axes` at sample time `dt`: how
/// [`LEGS_ACCELERATION`] is derived.
///
/// # Errors
/// [`CueingError::InvalidConfig`] if no positive acceleration is certified; the hexapod's
/// errors.
pub fn derive_acceleration(
    geometry: &Geometry,
    axes: &[f64; 6],
    velocity: f64,
    dt: f64,
) -> Result<f64, CueingError> {
    let ok = |a: f64| -> Result<bool, CueingError> {
        let l = crate::actuators::uniform_limits(axes, velocity, a);
        Ok(crate::actuators::check_rates_only(geometry, &l, dt)?.is_none())
    };
    let hi = 1000.0;
    if ok(hi)? {
        return Ok(hi);
    }
    let lo = crate::actuators::bisect_largest(0.0, hi, ok)?;
    if lo <= 0.0 {
        return Err(crate::error::field_err(
            "limits",
            axes,
            "no positive acceleration limit is certified over this box with this velocity",
        ));
    }
    Ok(lo)
}

/// What the coupled QP did over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LegsStats {
    /// Steps.
    pub steps: usize,
    /// QP solves (one per step plus the re-solves).
    pub solves: usize,
    /// Re-solves after a plan failed the exact check.
    pub relinearised: usize,
    /// Steps that used the previous verified plan, shifted.
    pub fallbacks: usize,
    /// Steps that sent a move whose plan failed the exact check (or no move at all).
    pub unverified: usize,
}

/// Where a hexapod axis comes from in the stacked plant: its channel, the channel's output
/// (position or tilt) and the sign from the channel frame to the hexapod's frame.
#[derive(Clone, Copy, Debug)]
struct AxisSource {
    channel: usize,
    output: usize,
    sign: f64,
}

/// The coupled QP of a 6-DoF MPC in legs mode: the stacked channel problems, the leg rows and
/// the re-check (module docs). Built by [`crate::sixdof::ValidatedSixDof::platform`] for
/// channels that are MPCs.
pub struct LegsCoupler {
    mpc: Mpc,
    geometry: Geometry,
    np: usize,
    nc: usize,
    dt: f64,
    // Per channel: offsets of its states, inputs and outputs in the stacked plant, and sizes.
    lay: Offsets,
    nu: usize,
    // Outputs of the stacked plant, the six leg outputs included.
    ny: usize,
    n_yc: usize,
    // Some channel has a washout prior: the stacked input targets go to the QP.
    targets_on: bool,
    // `J = ∂L/∂P` at neutral (rows legs, columns hexapod axes).
    jac: [[f64; 6]; 6],
    // The checked stroke `[L_min + m, L_max − m]`.
    check: (f64, f64),
    // Stacked step data.
    x0: Vec<f64>,
    u_prev: Vec<f64>,
    r: Vec<f64>,
    targets: Vec<f64>,
    shift: Vec<f64>,
    moves: Vec<f64>,
    saved: Vec<f64>,
    // `(soft, iterations, slack)` of the last solve of this step, whose moves are in `saved`.
    last_solve: Option<(bool, usize, f64)>,
    u_sim: Vec<f64>,
    // The last applied plan: poses (hexapod frame) and exact leg lengths at steps 1..Np, its
    // moves, and whether it passed the check.
    plan: Vec<[f64; 6]>,
    plan_legs: Vec<[f64; 6]>,
    plan_moves: Vec<f64>,
    have_plan: bool,
    // Scratch plan.
    trial: Vec<[f64; 6]>,
    trial_legs: Vec<[f64; 6]>,
    stats: LegsStats,
}

impl std::fmt::Debug for LegsCoupler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LegsCoupler")
            .field("np", &self.np)
            .field("nc", &self.nc)
            .field("stats", &self.stats)
            .finish()
    }
}

/// The sign of each coordinate of [`Pose::from_body_axes`] (`y`, `z`, yaw flip).
fn hexapod_sign(axis: usize) -> f64 {
    let mut q = [0.0; 6];
    q[axis] = 1.0;
    Pose::from_body_axes(&q).to_array()[axis]
}

impl LegsCoupler {
    /// The coupled QP of four validated channel configurations (in [`Channel::ALL`] order, one
    /// `dt`, the same horizons, backend and slack weight: [`crate::sixdof::SixDofConfig::validate`]
    /// checks them) on `geometry`.
    ///
    /// # Errors
    /// The plants' and the QP's errors; the neutral pose outside the planned stroke.
    pub fn new(
        channels: &[ValidatedConfig; 4],
        geometry: &Geometry,
        settings: &LegsSettings,
    ) -> Result<Self, CueingError> {
        let (np, nc, dt) = (channels[0].np(), channels[0].nc(), channels[0].dt());
        let (plants, mut weights, mut bounds) = stack_channels(channels)?;
        let lay = Offsets::of(&plants);
        let jac = geometry.pose_jacobian(&Pose::NEUTRAL)?;
        let stacked = stacked_plant(&plants, &lay, &axis_sources(), &jac)?;
        let stroke = PlannedStroke::of(geometry, settings, np)?;
        weights.q.extend([0.0; 6]);
        bounds.y_min.extend([stroke.plan.0; 6]);
        bounds.y_max.extend([stroke.plan.1; 6]);
        let problem = Condensed::new(&stacked, np, nc, &weights, &bounds)?;
        let n_yc = problem.layout().y_channels.len();
        let (mpc, targets_on) = coupled_mpc(channels, problem, lay.ny, settings.stride)?;
        let (nx, nu, ny) = (lay.nx, lay.nu, lay.ny);
        let n = nc * nu;
        let neutral = stroke.neutral;
        Ok(Self {
            mpc,
            geometry: geometry.clone(),
            np,
            nc,
            dt,
            lay,
            nu,
            ny: ny + 6,
            n_yc,
            targets_on,
            jac,
            check: stroke.check,
            x0: vec![0.0; nx],
            u_prev: vec![0.0; nu],
            r: vec![0.0; np * (ny + 6)],
            targets: vec![0.0; n],
            shift: vec![0.0; np * n_yc],
            moves: vec![0.0; n],
            saved: vec![0.0; n],
            last_solve: None,
            u_sim: vec![0.0; nu],
            plan: vec![[0.0; 6]; np],
            plan_legs: vec![neutral; np],
            plan_moves: vec![0.0; n],
            have_plan: false,
            trial: vec![[0.0; 6]; np],
            trial_legs: vec![neutral; np],
            stats: LegsStats::default(),
        })
    }

    /// What the coupled QP did since the last reset.
    pub fn stats(&self) -> LegsStats {
        self.stats
    }

    /// The stacked problem (inspection, tests).
    pub fn problem(&self) -> &Condensed {
        self.mpc.problem()
    }

    /// Number of constraint rows the QP solver works on (the channels' rows the presolve
    /// keeps and the leg rows of the sampled steps, [`LegsSettings::stride`]).
    pub fn solver_rows(&self) -> usize {
        self.mpc.solver_rows()
    }

    /// The active constraint rows of the last solve of the stacked QP (rows of
    /// [`LegsCoupler::problem`]'s `A`; [`LegsCoupler::row_kind`] names them).
    pub fn active_set(&self) -> &[mca_mpc::ActiveConstraint] {
        self.mpc.active_set()
    }

    /// What constraint row `row` of the stacked QP bounds — `"Δu"`, `"Δu sum"` (a rate sum,
    /// [`mca_mpc::RateSum`]), `"u"`, `"leg length"` or `"channel output"` — and for an output row its prediction step (1…Np).
    pub fn row_kind(&self, row: usize) -> (&'static str, Option<usize>) {
        let p = self.mpc.problem();
        let (lay, nc) = (p.layout(), p.nc());
        if row < lay.sum_start(nc) {
            ("Δu", None)
        } else if row < lay.u_start(nc) {
            ("Δu sum", None)
        } else if row < lay.y_start(nc) {
            ("u", None)
        } else {
            let k = row - lay.y_start(nc);
            let n = lay.y_channels.len().max(1);
            let kind = if leg_rows(n).contains(&(k % n)) {
                "leg length"
            } else {
                "channel output"
            };
            (kind, Some(k / n + 1))
        }
    }

    /// The leg Jacobian `∂L/∂P` (rows legs, columns the hexapod's `x, y, z, φ, θ, ψ`) the QP's
    /// leg rows use: the exact inverse kinematics' at the neutral pose.
    pub fn jacobian(&self) -> &[[f64; 6]; 6] {
        &self.jac
    }

    /// The linearised leg lengths of the QP's rows at the hexapod pose `p` about `around`:
    /// `L(around) + J (p − around)`.
    ///
    /// # Errors
    /// A non-finite pose.
    pub fn linearised(&self, p: &[f64; 6], around: &[f64; 6]) -> Result<[f64; 6], CueingError> {
        let l = self.geometry.leg_lengths(&Pose::from_array(*around))?;
        let mut out = l;
        for (j, o) in out.iter_mut().enumerate() {
            for a in 0..6 {
                *o += self.jac[j][a] * (p[a] - around[a]);
            }
        }
        Ok(out)
    }

    /// Forget the warm start and the plan (the platform is at rest in the neutral pose).
    pub fn reset(&mut self) {
        self.mpc.reset();
        self.have_plan = false;
        self.stats = LegsStats::default();
    }

    /// One coupled step of four channel MPCs: prepares each channel, solves the stacked QP
    /// with the leg rows linearised along the previous plan, checks the plan by exact inverse
    /// kinematics (re-solving or falling back, module docs) and proposes each channel's move
    /// ([`MpcCueing::propose_move`](crate::MpcCueing::propose_move): the caller commits them, [`MpcCueing::commit_move`](crate::MpcCueing::commit_move), as
    /// the leg-space envelope of [`crate::sixdof::SixDof::step`] does). `pos`, `vel` are the
    /// body-frame pose `[x, y, z, φ, θ, ψ]` and the translational speeds at `t_k`. Writes the
    /// proposed channel commands into `out[c]` (channel frame).
    ///
    /// # Errors
    /// A channel that is not an MPC; the channels' and the QP's errors (not an infeasible QP,
    /// which falls back).
    pub fn step<A: CueingAlgorithm>(
        &mut self,
        channels: &mut [A; 4],
        sample: &MotionSample,
        pos: &[f64; 6],
        vel: &[f64; 3],
        out: &mut [crate::algorithm::PlatformCommand; 4],
    ) -> Result<(), CueingError> {
        self.stats.steps += 1;
        let trajectory = self.gather(channels, sample)?;
        self.start_linearisation(pos)?;
        let mut chosen = self.solve_and_check(pos, vel, trajectory)?;
        if chosen.is_none() {
            chosen = self.fall_back(pos, vel)?;
        }
        // Keep the applied plan as the next linearisation trajectory and fallback.
        std::mem::swap(&mut self.plan, &mut self.trial);
        std::mem::swap(&mut self.plan_legs, &mut self.trial_legs);
        self.plan_moves.copy_from_slice(&self.moves);
        self.have_plan = chosen.is_some();
        for (c, algo) in channels.iter_mut().enumerate() {
            let m = mpc_of(algo)?;
            let uo = self.lay.u_off[c];
            let du = &self.moves[uo..uo + self.lay.nus[c]];
            out[c] = m.propose_move(chosen.map(|(soft, iterations, max_slack)| SolvedMove {
                du,
                soft,
                iterations,
                max_slack,
            }));
        }
        Ok(())
    }

    /// Prepares each channel on `sample` and stacks its QP data (state, previous input,
    /// reference, input targets); whether some channel's reference is a trajectory.
    fn gather<A: CueingAlgorithm>(
        &mut self,
        channels: &mut [A; 4],
        sample: &MotionSample,
    ) -> Result<bool, CueingError> {
        let mut trajectory = false;
        for (c, algo) in channels.iter_mut().enumerate() {
            let m = mpc_of(algo)?;
            m.prepare(&Channel::ALL[c].project(sample))?;
            let (x0, up, reference, targets) = m.qp_data();
            self.x0[self.lay.x_off[c]..self.lay.x_off[c] + x0.len()].copy_from_slice(x0);
            self.u_prev[self.lay.u_off[c]..self.lay.u_off[c] + up.len()].copy_from_slice(up);
            let (yo, nyc) = (self.lay.y_off[c], self.lay.nys[c]);
            match reference {
                Reference::Constant(r) => {
                    for i in 0..self.np {
                        self.r[i * self.ny + yo..i * self.ny + yo + nyc].copy_from_slice(r);
                    }
                }
                Reference::Trajectory(r) => {
                    trajectory = true;
                    for i in 0..self.np {
                        self.r[i * self.ny + yo..i * self.ny + yo + nyc]
                            .copy_from_slice(&r[i * nyc..(i + 1) * nyc]);
                    }
                }
            }
            let (uo, nuc) = (self.lay.u_off[c], self.lay.nus[c]);
            for j in 0..self.nc {
                let dst = &mut self.targets[j * self.nu + uo..j * self.nu + uo + nuc];
                match targets {
                    Some(t) => dst.copy_from_slice(&t[j * nuc..(j + 1) * nuc]),
                    None => dst.fill(0.0),
                }
            }
        }
        Ok(trajectory)
    }

    /// The linearisation trajectory: the last plan shifted by one step (its last pose held),
    /// or the current body pose `pos` held.
    fn start_linearisation(&mut self, pos: &[f64; 6]) -> Result<(), CueingError> {
        if self.have_plan {
            self.plan.rotate_left(1);
            self.plan_legs.rotate_left(1);
            let n = self.np;
            if n >= 2 {
                self.plan[n - 1] = self.plan[n - 2];
                self.plan_legs[n - 1] = self.plan_legs[n - 2];
            }
        } else {
            let p = Pose::from_body_axes(pos).to_array();
            let l = self.geometry.leg_lengths(&Pose::from_array(p))?;
            self.plan.fill(p);
            self.plan_legs.fill(l);
        }
        Ok(())
    }

    /// Solve, check, re-linearise about the plan that failed: the verified hard solve's
    /// `(soft, iterations, slack)`, or `None` (then the last solved plan, hard or softened, is
    /// in `saved` and `last_solve` for [`LegsCoupler::fall_back`]).
    fn solve_and_check(
        &mut self,
        pos: &[f64; 6],
        vel: &[f64; 3],
        trajectory: bool,
    ) -> Result<Option<(bool, usize, f64)>, CueingError> {
        let mut around_trial = false;
        self.last_solve = None;
        for attempt in 0..=RELINEARISATIONS {
            self.set_shift(around_trial);
            self.stats.solves += 1;
            if attempt > 0 {
                self.stats.relinearised += 1;
            }
            let reference = if trajectory {
                Reference::Trajectory(&self.r)
            } else {
                Reference::Constant(&self.r[..self.ny])
            };
            let res = if self.targets_on {
                self.mpc
                    .step_with_targets(&self.x0, &self.u_prev, reference, &self.targets)
            } else {
                self.mpc.step(&self.x0, &self.u_prev, reference)
            };
            let report = match res {
                Ok(o) => (o.report.soft, o.report.iterations, o.report.max_slack),
                Err(MpcError::SolveFailed { .. }) => break,
                Err(e) => return Err(e.into()),
            };
            self.moves.copy_from_slice(self.mpc.moves());
            self.saved.copy_from_slice(&self.moves);
            self.last_solve = Some(report);
            let verified = self.simulate(pos, vel)?;
            if verified && !report.0 {
                return Ok(Some(report));
            }
            if report.0 {
                // Softened: the hard rows (legs included) had no solution.
                break;
            }
            around_trial = true;
        }
        Ok(None)
    }

    /// No solve verified: the previous verified plan, shifted, from the current state if it
    /// verifies (counted in [`LegsStats::fallbacks`]); else the last solved plan if any, or no
    /// move (both counted in [`LegsStats::unverified`]).
    fn fall_back(
        &mut self,
        pos: &[f64; 6],
        vel: &[f64; 3],
    ) -> Result<Option<(bool, usize, f64)>, CueingError> {
        if self.have_plan {
            let n = self.nu;
            self.moves[..(self.nc - 1) * n].copy_from_slice(&self.plan_moves[n..]);
            self.moves[(self.nc - 1) * n..].fill(0.0);
            if self.simulate(pos, vel)? {
                self.stats.fallbacks += 1;
                return Ok(Some((true, 0, 0.0)));
            }
        }
        self.stats.unverified += 1;
        match self.last_solve {
            Some(r) => {
                self.moves.copy_from_slice(&self.saved);
                self.simulate(pos, vel)?;
                Ok(Some((true, r.1, r.2)))
            }
            None => Ok(None),
        }
    }

    /// The shift of the leg rows: `−(L(P̄_i) − J P̄_i)` along the plan (`trial`: the plan just
    /// solved, else the previous plan shifted).
    fn set_shift(&mut self, trial: bool) {
        let (poses, legs) = if trial {
            (&self.trial, &self.trial_legs)
        } else {
            (&self.plan, &self.plan_legs)
        };
        let rows = leg_rows(self.n_yc);
        for i in 0..self.np {
            for (j, r) in rows.clone().enumerate() {
                let mut jp = 0.0;
                for a in 0..6 {
                    jp += self.jac[j][a] * poses[i][a];
                }
                self.shift[i * self.n_yc + r] = jp - legs[i][j];
            }
        }
        // Finite by construction (finite poses and lengths).
        if let Err(e) = self.mpc.set_output_shift(Some(&self.shift)) {
            debug_assert!(false, "leg rows are kept: {e}");
        }
    }

    /// The plan of `self.moves` from the body pose `pos`, speeds `vel` and the stacked previous
    /// input: poses (hexapod frame) and exact leg lengths at steps 1..Np into `trial`,
    /// `trial_legs`; whether every leg is inside the checked stroke.
    fn simulate(&mut self, pos: &[f64; 6], vel: &[f64; 3]) -> Result<bool, CueingError> {
        let dt = self.dt;
        let mut q = *pos;
        let mut v = *vel;
        let u = &mut self.u_sim;
        u.copy_from_slice(&self.u_prev);
        let mut ok = true;
        for i in 0..self.np {
            if i < self.nc {
                for (b, ub) in u.iter_mut().enumerate() {
                    *ub += self.moves[i * self.nu + b];
                }
            }
            // The body-frame command of the stacked input.
            let mut cmd = MotionCommand::default();
            for (c, ch) in Channel::ALL.iter().enumerate() {
                let uc = &u[self.lay.u_off[c]..self.lay.u_off[c] + self.lay.nus[c]];
                let w = if uc.len() == 3 { uc[1] + uc[2] } else { uc[1] };
                ch.write_command(
                    &crate::algorithm::PlatformCommand {
                        a_x: uc[0],
                        w_pitch: w,
                    },
                    &mut cmd,
                );
            }
            for k in 0..3 {
                q[k] += v[k] * dt + 0.5 * cmd.a[k] * dt * dt;
                v[k] += cmd.a[k] * dt;
                q[3 + k] += cmd.w[k] * dt;
            }
            let p = Pose::from_body_axes(&q);
            let l = self.geometry.leg_lengths(&p)?;
            ok &= l.iter().all(|&x| x >= self.check.0 && x <= self.check.1);
            self.trial[i] = p.to_array();
            self.trial_legs[i] = l;
        }
        Ok(ok)
    }
}

/// The positions of the six leg outputs among the constrained outputs of a step (they are the
/// last outputs of the stacked plant, all constrained).
fn leg_rows(n_yc: usize) -> std::ops::Range<usize> {
    n_yc - 6..n_yc
}

/// The MPC of a channel algorithm.
fn mpc_of<A: CueingAlgorithm>(algo: &mut A) -> Result<&mut dyn CoupledStep, CueingError> {
    algo.coupled_step_mut().ok_or_else(|| {
        crate::error::field_err(
            "limits",
            "legs",
            "the coupled leg-constrained QP needs an MPC on every channel",
        )
    })
}

/// Entry `(i, j)` of the block-diagonal stack of `m(plant)` over the four plants with row and
/// column offsets `ro`, `co`.
fn block(
    plants: &[Plant],
    ro: &[usize; 4],
    co: &[usize; 4],
    i: usize,
    j: usize,
    m: impl Fn(&Plant) -> faer::MatRef<'_, f64>,
) -> f64 {
    for (c, p) in plants.iter().enumerate() {
        let mm = m(p);
        if i >= ro[c] && i < ro[c] + mm.nrows() {
            return if j >= co[c] && j < co[c] + mm.ncols() {
                mm[(i - ro[c], j - co[c])]
            } else {
                0.0
            };
        }
    }
    0.0
}

/// The four channels' discrete plants, and their MPC weights and bounds stacked in channel
/// order.
fn stack_channels(
    channels: &[ValidatedConfig; 4],
) -> Result<(Vec<Plant>, Weights, Bounds), CueingError> {
    let mut plants = Vec::with_capacity(4);
    let mut weights = Weights {
        q: vec![],
        s: vec![],
        r: vec![],
    };
    let mut bounds = Bounds::unbounded(0, 0);
    for cfg in channels {
        let plant = McaPlant::with_options(
            &cfg.models(),
            cfg.dt(),
            cfg.predictor(),
            cfg.limits().tilt_rate_max.is_some(),
        )?;
        let (w, b) = mpc_weights_and_bounds(cfg);
        // A channel's rate sums on its inputs, at their place in the stacked inputs.
        let u_off = bounds.du_min.len();
        bounds
            .du_sums
            .extend(b.du_sums.iter().map(|sum| mca_mpc::RateSum {
                inputs: sum.inputs.iter().map(|i| i + u_off).collect(),
                ..sum.clone()
            }));
        weights.q.extend(&w.q);
        weights.s.extend(&w.s);
        weights.r.extend(&w.r);
        bounds.du_min.extend(&b.du_min);
        bounds.du_max.extend(&b.du_max);
        bounds.u_min.extend(&b.u_min);
        bounds.u_max.extend(&b.u_max);
        bounds.y_min.extend(&b.y_min);
        bounds.y_max.extend(&b.y_max);
        plants.push(plant.discrete().clone());
    }
    Ok((plants, weights, bounds))
}

/// Where each channel's states, inputs and outputs sit in the stacked plant, their sizes, and
/// the stacked sizes (without the leg outputs).
struct Offsets {
    x_off: [usize; 4],
    u_off: [usize; 4],
    y_off: [usize; 4],
    nus: [usize; 4],
    nys: [usize; 4],
    nx: usize,
    nu: usize,
    ny: usize,
}

impl Offsets {
    fn of(plants: &[Plant]) -> Self {
        let mut o = Offsets {
            x_off: [0; 4],
            u_off: [0; 4],
            y_off: [0; 4],
            nus: [0; 4],
            nys: [0; 4],
            nx: 0,
            nu: 0,
            ny: 0,
        };
        for (c, p) in plants.iter().enumerate() {
            (o.x_off[c], o.u_off[c], o.y_off[c]) = (o.nx, o.nu, o.ny);
            (o.nus[c], o.nys[c]) = (p.nu(), p.ny());
            o.nx += p.nx();
            o.nu += p.nu();
            o.ny += p.ny();
        }
        o
    }
}

/// For each hexapod axis (`x, y, z, φ, θ, ψ`), the channel output it is made of.
fn axis_sources() -> [Option<AxisSource>; 6] {
    let mut axes = [None; 6];
    for (c, ch) in Channel::ALL.iter().enumerate() {
        let (t, r) = ch.hexapod_axes();
        let (bt, br) = ch.to_body(1.0, 1.0);
        if let (Some(a), Some(s)) = (t, bt) {
            axes[a.index()] = Some(AxisSource {
                channel: c,
                output: Y_X,
                sign: s * hexapod_sign(a.index()),
            });
        }
        if let (Some(a), Some(s)) = (r, br) {
            axes[a.index()] = Some(AxisSource {
                channel: c,
                output: Y_THETA,
                sign: s * hexapod_sign(a.index()),
            });
        }
    }
    axes
}

/// The stacked plant: block-diagonal, plus the six linearised leg outputs
/// `y_leg,j = Σ_a J_ja · sign_a · y_{c(a), o(a)}` (their constant part is the shift).
fn stacked_plant(
    plants: &[Plant],
    lay: &Offsets,
    axes: &[Option<AxisSource>; 6],
    jac: &[[f64; 6]; 6],
) -> Result<Plant, CueingError> {
    let (nx, nu, ny) = (lay.nx, lay.nu, lay.ny);
    let a = Mat::from_fn(nx, nx, |i, j| {
        block(plants, &lay.x_off, &lay.x_off, i, j, |p| p.a())
    });
    let b = Mat::from_fn(nx, nu, |i, j| {
        block(plants, &lay.x_off, &lay.u_off, i, j, |p| p.b())
    });
    let leg_row =
        |leg: usize, col: usize, cols: &[usize; 4], m: fn(&Plant) -> faer::MatRef<'_, f64>| {
            let mut v = 0.0;
            for (ax, src) in axes.iter().enumerate() {
                let Some(s) = src else { continue };
                let (c, mm) = (s.channel, m(&plants[s.channel]));
                if col >= cols[c] && col < cols[c] + mm.ncols() {
                    v += jac[leg][ax] * s.sign * mm[(s.output, col - cols[c])];
                }
            }
            v
        };
    let c = Mat::from_fn(ny + 6, nx, |i, j| {
        if i < ny {
            block(plants, &lay.y_off, &lay.x_off, i, j, |p| p.c())
        } else {
            leg_row(i - ny, j, &lay.x_off, |p| p.c())
        }
    });
    let d = Mat::from_fn(ny + 6, nu, |i, j| {
        if i < ny {
            block(plants, &lay.y_off, &lay.u_off, i, j, |p| p.d())
        } else {
            leg_row(i - ny, j, &lay.u_off, |p| p.d())
        }
    });
    Ok(Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref())?)
}

/// The strokes of the legs: the checked `[L_min + m, L_max − m]`, the planned (the checked less
/// the linearisation margin on each side) and the neutral leg lengths.
struct PlannedStroke {
    check: (f64, f64),
    plan: (f64, f64),
    neutral: [f64; 6],
}

impl PlannedStroke {
    /// # Errors
    /// A stride outside `[1, Np]`; a neutral leg outside the planned stroke.
    fn of(geometry: &Geometry, settings: &LegsSettings, np: usize) -> Result<Self, CueingError> {
        let act = geometry.actuators();
        let m = crate::actuators::STROKE_MARGIN;
        let check = (act.min_length + m, act.max_length - m);
        let stride = settings.stride;
        if stride == 0 || stride > np.max(1) {
            return Err(crate::error::field_err(
                "legs.stride",
                stride,
                &format!("must be a number of steps in [1, Np = {np}]"),
            ));
        }
        let plan_lo = check.0 + settings.lin_margin;
        let plan_hi = check.1 - settings.lin_margin;
        let neutral = geometry.leg_lengths(&Pose::NEUTRAL)?;
        if let Some(l) = neutral.iter().find(|&&l| l <= plan_lo || l >= plan_hi) {
            return Err(crate::error::field_err(
                "legs.lin_margin",
                settings.lin_margin,
                &format!(
                    "a neutral leg ({l:.4} m) is not inside the planned stroke \
                     [{plan_lo:.4}, {plan_hi:.4}] m"
                ),
            ));
        }
        Ok(Self {
            check,
            plan: (plan_lo, plan_hi),
            neutral,
        })
    }
}

/// The MPC of the stacked problem (the channels' backend and slack weight; the leg rows, the
/// last six of the `ny` channel outputs, shifted every step and sampled every `stride` steps),
/// with input targets enabled when some channel has a washout prior (the second value).
fn coupled_mpc(
    channels: &[ValidatedConfig; 4],
    problem: Condensed,
    ny: usize,
    stride: usize,
) -> Result<(Mpc, bool), CueingError> {
    let settings = MpcSettings {
        backend: channels[0].solver().backend(),
        soft: Some(SoftPenalty {
            l1: channels[0].weights().slack,
            quadratic: 1.0,
        }),
        ..MpcSettings::default()
    };
    // The leg rows are shifted every step: the presolve keeps them (and drops the
    // channels' implied rows as with the box), and the shift rides the fast path.
    let leg_outputs: Vec<usize> = (ny..ny + 6).collect();
    let mut mpc = Mpc::from_problem_shifted(problem, &settings, &leg_outputs, stride)?;
    let mut targets_on = false;
    for cfg in channels {
        targets_on |= crate::prior::WashoutPrior::new(cfg)?.is_some();
    }
    if targets_on {
        mpc.enable_input_targets()?;
    }
    Ok((mpc, targets_on))
}
