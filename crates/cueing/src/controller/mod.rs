//! The MPC-based motion cueing controller (paper §II, docs/model.md §3–5).
//!
//! Every step `k` the controller
//!
//! 1. computes the reference sensations `f̂_ref[k]`, `ω̂_ref[k]` of the vehicle sample
//!    ([`crate::reference`]);
//! 2. fills the condensed QP of paper eq. 13–14 for the current plant state `x_k` and the previous
//!    input `u_{k−1}`: `g = 2(GᵀQ(f − R_ref) + TᵀSŪ)` and the two-sided bounds of eq. 14 —
//!    input rate `|Δω_θ| ≤ α_max·dt` (and `|Δa_x| ≤ j_max·dt` if configured), input
//!    `|a_x| ≤ a_max`, `|ω_θ| ≤ ω_max`, and outputs `|x| ≤ x_max`, `|v| ≤ v_max`, `|θ| ≤ θ_max`
//!    at every prediction step (paper Table I). The reference over the horizon is
//!    `[f̂_ref, ω̂_ref, 0, 0, 0]` — the platform states are washed out to the neutral pose with
//!    small weights — held constant (`constant`) or read ahead from the recording (`preview`);
//! 3. solves it with the configured backend, warm-started from the previous step — through
//!    [`mca_mpc::Mpc`], which for the native backend and the constant reference uses its
//!    parametric fast path (the QP data are affine in `(x_k, u_{k−1}, r_k)`);
//! 4. if the hard-constrained QP is infeasible (or the solver fails), solves the softened QP
//!    (output constraints relaxed with an exact L1 penalty on slack, [`mca_mpc::SoftProblem`]) and
//!    counts the step as infeasible; if that fails too, falls back to the *safe command* — the
//!    previous input moved towards zero by at most the rate limits — also counted;
//! 5. applies the first move, `u_k = u_{k−1} + Δu_0` (receding horizon), after checking that it
//!    is inside the input and rate limits, and advances its internal plant model.
//!
//! `H` and `A` are built once per horizon; a step allocates nothing.

mod problem;

pub use problem::{BoxedSolver, CueingTemplate, make_solver, mpc_weights_and_bounds};
use problem::{mpc_settings, plant_of, weights_error};

use crate::algorithm::{
    CoupledStep, CueingAlgorithm, PlatformCommand, SolvedMove, StepDiagnostics,
};
use crate::channel_drive::{ChannelDrive, ChannelSample};
use crate::config::{ReferenceMode, ValidatedConfig};
use crate::envelope::Envelope;
use crate::error::CueingError;
use crate::plant::{McaPlant, PlantSim, VestibularModels, Y_W_ROT};
use crate::reference::{PitchTarget, ReferenceGenerator, reference_sequence_with};
use mca_mpc::{Condensed, Mpc, MpcError, Reference};

/// The reference of a prepared step in `r_traj`: all of it as a trajectory, or its first `ny`
/// entries held.
fn reference_in(r_traj: &[f64], ny: usize, trajectory: bool) -> Reference<'_> {
    if trajectory {
        Reference::Trajectory(r_traj)
    } else {
        Reference::Constant(&r_traj[..ny])
    }
}

/// Most MPC inputs of any configuration (`[a_x, ω_tilt, ω_rot]`).
const MAX_NU: usize = 3;

/// `v` padded with zeros to [`MAX_NU`] entries.
fn padded(v: &[f64]) -> [f64; MAX_NU] {
    let mut out = [0.0; MAX_NU];
    out[..v.len()].copy_from_slice(v);
    out
}

/// The MPC-based MCA as a streaming [`CueingAlgorithm`].
pub struct MpcCueing {
    name: String,
    cfg: ValidatedConfig,
    mpc: Mpc,
    reference: ReferenceGenerator,
    // The MPC's extra specific-force target for rendered vehicle pitch (`rotation_target_tau`).
    pitch_target: Option<PitchTarget>,
    // The excess split (`excess_above`, or `+∞` with only `transient_hz`): the level held and
    // `e^{dt/τ_x}` (its state is the predictor's last).
    excess: Option<(f64, f64)>,
    // The frequency split (`transient_hz`): the low-pass gain `1 − e^{−2π f_c dt}` and the
    // low-pass state `r̄` of the predicted specific force.
    transient: Option<(f64, f64)>,
    model: PlantSim,
    // The MPC's inputs: `[a_x, ω_θ]`, or `[a_x, ω_tilt, ω_rot]` with a tilt-rate limit (`nu`).
    nu: usize,
    ny: usize,
    u_prev: [f64; MAX_NU],
    du_lim: [f64; MAX_NU],
    u_lim: [f64; MAX_NU],
    envelope: Envelope,
    // Preview reference of the loaded recording, `[f̂_ref, ω̂_ref, s_r·ω^veh]` per sample.
    preview: Option<Vec<[f64; 3]>>,
    k: usize,
    // The predictor's states in the internal model (`McaPlant::with_predictor`): offset and a
    // buffer for their initial values.
    pred_offset: usize,
    pred: Vec<f64>,
    // `decay-next`: `[e^{dt/τ_f}, e^{dt/τ_ω}]`, the factors that put the first predicted value at
    // the one-step-ahead reference.
    lead: [f64; 2],
    // Per-step buffers.
    r_traj: Vec<f64>,
    // The prepared step's reference is `r_traj` as a trajectory (else its first `ny` entries,
    // held) and the sample's plausibility flag ([`MpcCueing::prepare`]).
    trajectory_reference: bool,
    pending_implausible: bool,
    // The last step's hard-QP data, filled only when recording (`set_record_qp`).
    record_qp: bool,
    g: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    last: StepDiagnostics,
    // The washout prior (`washout_prior.lambda > 0`).
    prior: Option<crate::prior::WashoutPrior>,
    // A proposed step not yet committed ([`MpcCueing::propose_move`]): the wanted inputs, the
    // envelope's command and the diagnostics.
    pending: Option<([f64; MAX_NU], [f64; 2], StepDiagnostics)>,
}

impl std::fmt::Debug for MpcCueing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpcCueing")
            .field("name", &self.name)
            .field("np", &self.cfg.np())
            .field("nc", &self.cfg.nc())
            .field("solver", &self.mpc.backend_name())
            .field("k", &self.k)
            .finish()
    }
}

impl MpcCueing {
    /// Build the controller of a validated configuration (constant reference unless the
    /// configuration asks for `preview`, in which case [`MpcCueing::load_preview`] must be called
    /// before stepping).
    pub fn new(cfg: &ValidatedConfig) -> Result<Self, CueingError> {
        let (models, plant) = plant_of(cfg)?;
        let (weights, bounds) = mpc_weights_and_bounds(cfg);
        let condensed = Condensed::new(&plant.mpc_plant()?, cfg.np(), cfg.nc(), &weights, &bounds)
            .map_err(weights_error)?;
        let mpc = Mpc::from_problem(condensed, &mpc_settings(cfg)).map_err(weights_error)?;
        Self::assemble(cfg, &models, &plant, mpc)
    }

    /// The controller around a built `Mpc` of `cfg`'s plant, weights and bounds.
    fn assemble(
        cfg: &ValidatedConfig,
        models: &VestibularModels,
        plant: &McaPlant,
        mut mpc: Mpc,
    ) -> Result<Self, CueingError> {
        let (_, bounds) = mpc_weights_and_bounds(cfg);
        let mut prior = crate::prior::WashoutPrior::new(cfg)?;
        if let Some(p) = prior.as_mut() {
            mpc.enable_input_targets()?;
            if p.has_washout_tail() {
                p.attach_tail(plant.discrete(), mpc.problem())?;
            }
        }
        let n = mpc.problem().num_variables();
        let m = mpc.problem().num_constraints();
        let reference = ReferenceGenerator::new(models, *cfg.scaling(), cfg.dt())?
            .with_plausibility(*cfg.plausible());
        let name = format!("mpc-{}x{}", cfg.np(), cfg.nc());
        let pred_offset = plant.predictor_offset();
        Ok(Self {
            pred_offset,
            pred: vec![0.0; plant.predictor_states()],
            name,
            cfg: cfg.clone(),
            nu: bounds.u_max.len(),
            ny: bounds.y_max.len(),
            du_lim: padded(&bounds.du_max),
            u_lim: padded(&bounds.u_max),
            envelope: Envelope::new(cfg.limits(), cfg.dt()),
            model: PlantSim::new(plant.discrete()),
            mpc,
            r_traj: vec![0.0; cfg.np() * bounds.y_max.len()],
            trajectory_reference: false,
            pending_implausible: false,
            lead: match cfg.predictor() {
                Some(crate::plant::Predictor::Decay { tau, tau_w, .. }) => {
                    [(cfg.dt() / tau).exp(), (cfg.dt() / tau_w).exp()]
                }
                _ => [1.0; 2],
            },
            excess: cfg.excess().map(|(a, tx)| (a, (cfg.dt() / tx).exp())),
            transient: cfg.transient_hz().map(|fc| {
                (
                    1.0 - (-2.0 * std::f64::consts::PI * fc * cfg.dt()).exp(),
                    0.0,
                )
            }),
            record_qp: false,
            g: vec![0.0; n],
            lo: vec![0.0; m],
            hi: vec![0.0; m],
            reference,
            pitch_target: match cfg.rotation_target_tau() {
                Some(tau) => Some(PitchTarget::new(models, *cfg.scaling(), tau, cfg.dt())?),
                None => None,
            },
            u_prev: [0.0; MAX_NU],
            preview: None,
            k: 0,
            last: StepDiagnostics::default(),
            pending: None,
            prior,
        })
    }

    /// One step of the frequency split's first-order low-pass `r̄ ← r̄ + α(f − r̄)` (the
    /// identity without `transient_hz`): the part of the specific force the predictor holds.
    fn low_pass(transient: &mut Option<(f64, f64)>, f: f64) -> f64 {
        match transient {
            Some((alpha, state)) => {
                *state += *alpha * (f - *state);
                *state
            }
            None => f,
        }
    }

    /// Load the recording whose future reference the `preview` mode reads. The controller then
    /// expects that recording's samples in order (it checks the time stamps).
    pub fn load_preview(&mut self, scenario: &ChannelDrive) -> Result<(), CueingError> {
        let models = self.cfg.models();
        let (f, w) = reference_sequence_with(
            scenario,
            &models,
            *self.cfg.scaling(),
            *self.cfg.plausible(),
        )?;
        // One guarded pass over the recording, as the stream will see it: the pitch target of
        // the vehicle pitch (added to the specific force) and the scaled vehicle pitch rate the
        // rotation input tracks (tilt split).
        let mut target = match self.cfg.rotation_target_tau() {
            Some(tau) => Some(PitchTarget::new(
                &models,
                *self.cfg.scaling(),
                tau,
                self.cfg.dt(),
            )?),
            None => None,
        };
        let mut guard = crate::plausibility::SampleGuard::new(*self.cfg.plausible());
        let s_r = self.cfg.scaling().rotational;
        let mut preview = Vec::with_capacity(f.len());
        for ((fk, wk), smp) in f.into_iter().zip(w).zip(scenario.samples()) {
            let g = guard.guard(&smp).0;
            let fk = match target.as_mut() {
                Some(pt) => fk + pt.step(g.tilt.unwrap_or(0.0))?,
                None => fk,
            };
            preview.push([fk, wk, s_r * g.w]);
        }
        self.preview = Some(preview);
        if let Some(p) = self.prior.as_mut() {
            p.load_preview(scenario);
        }
        Ok(())
    }

    /// The validated configuration.
    pub fn config(&self) -> &ValidatedConfig {
        &self.cfg
    }
    /// The condensed problem (for export and inspection).
    pub fn condensed(&self) -> &Condensed {
        self.mpc.problem()
    }
    /// Record each step's hard-QP data `(g, lo, hi)` and objective, for [`MpcCueing::last_qp`]
    /// (used by `mca export-qp`). Off by default: the parametric fast path of the native solver
    /// never forms `g`, `lo`, `hi`, so recording costs one extra fill per step.
    pub fn set_record_qp(&mut self, on: bool) {
        self.record_qp = on;
    }
    /// The QP data `(g, lo, hi)` of the last step's hard problem (zeros unless recording is on,
    /// see [`MpcCueing::set_record_qp`]).
    pub fn last_qp(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.g, &self.lo, &self.hi)
    }
    /// The move sequence `ΔU` of the last successful step (`&mut`: see [`Mpc::moves`]).
    pub fn last_solution(&mut self) -> &[f64] {
        self.mpc.moves()
    }
    /// Rows of [`MpcCueing::condensed`]'s `A` the solver works on (`None`: all), see
    /// [`Mpc::kept_rows`].
    pub fn kept_rows(&self) -> Option<&[usize]> {
        self.mpc.kept_rows()
    }
    /// Name of the QP backend.
    pub fn solver_name(&self) -> &'static str {
        self.mpc.backend_name()
    }
    /// Steps taken since the last reset.
    pub fn steps(&self) -> usize {
        self.k
    }
    /// The internal plant state `x_k`.
    pub fn plant_state(&self) -> &[f64] {
        self.model.state()
    }
    /// The washout prior (`None` for `washout_prior.lambda = 0`).
    pub fn prior(&self) -> Option<&crate::prior::WashoutPrior> {
        self.prior.as_ref()
    }

    /// The first move `u_prev + Δu₀` if it is inside the input and rate limits (up to a
    /// numerical tolerance of 1e-6 relative, within which it is projected onto the box).
    fn accept(&self, du: &[f64]) -> Option<[f64; MAX_NU]> {
        let mut u = [0.0; MAX_NU];
        for i in 0..self.nu {
            if !du[i].is_finite() {
                return None;
            }
            let mut d = du[i];
            let dl = self.du_lim[i];
            if dl.is_finite() {
                if d.abs() > dl * (1.0 + 1e-6) {
                    return None;
                }
                d = d.clamp(-dl, dl);
            }
            let v = self.u_prev[i] + d;
            let ul = self.u_lim[i];
            if v.abs() > ul * (1.0 + 1e-6) {
                return None;
            }
            u[i] = v.clamp(-ul, ul);
        }
        Some(u)
    }

    /// The platform command `[a_x, ω_θ]` of the MPC's inputs.
    fn platform(&self, u: &[f64; MAX_NU]) -> [f64; 2] {
        if self.nu == 3 {
            [u[0], u[1] + u[2]]
        } else {
            [u[0], u[1]]
        }
    }

    /// The MPC's inputs after the envelope sent `sent` instead of `platform(wanted)`: with the
    /// tilt split, the tilt input is kept (it is inside its bound) and the rotation input takes
    /// the difference, so the inputs add up to what the platform does.
    fn inputs_of(&self, wanted: &[f64; MAX_NU], sent: [f64; 2]) -> [f64; MAX_NU] {
        let mut u = *wanted;
        u[0] = sent[0];
        if self.nu == 3 {
            u[2] = sent[1] - u[1];
        } else {
            u[1] = sent[1];
        }
        u
    }

    /// The first half of a step ([`CueingAlgorithm::step`] is [`MpcCueing::prepare`], the
    /// solve of [`MpcCueing::qp_data`]'s QP, [`MpcCueing::finish`]): checks the sample, advances
    /// the reference and the predictor, and sets the internal model's predictor states, so
    /// that [`MpcCueing::qp_data`] gives this step's QP. A caller that solves the QP itself
    /// (the 6-DoF coupled QP, [`crate::legs`]) calls `prepare`, solves, then `finish`, once
    /// per sample.
    ///
    /// # Errors
    /// As [`CueingAlgorithm::step`] before the solve (a bad sample, a preview beyond the
    /// recording).
    pub fn prepare(&mut self, sample: &ChannelSample) -> Result<(), CueingError> {
        sample.validate()?;
        let np = self.cfg.np();
        if self.cfg.reference() == ReferenceMode::Preview {
            let Some(pv) = self.preview.as_ref() else {
                return Err(CueingError::Stream {
                    index: self.k,
                    t: sample.t,
                    reason: "preview reference mode needs a loaded recording (load_preview)".into(),
                });
            };
            if self.k >= pv.len() {
                return Err(CueingError::Stream {
                    index: self.k,
                    t: sample.t,
                    reason: format!("beyond the loaded recording of {} samples", pv.len()),
                });
            }
        }
        // The vehicle-hold predictor starts from the reference filters' states *before* this
        // sample (so that its first output is this step's reference).
        if self.cfg.reference() == ReferenceMode::Vehicle {
            let (o, c) = self.reference.filter_states();
            self.pred[..o.len()].copy_from_slice(o);
            self.pred[o.len()..o.len() + c.len()].copy_from_slice(c);
        }
        let mut r = self.reference.step(sample)?;
        let mut extra_next = 0.0;
        if let Some(pt) = self.pitch_target.as_mut() {
            r[0] += pt.step(self.reference.last_theta())?;
            extra_next = pt.next_held();
        }
        self.pending_implausible = self.reference.last_implausible();
        let w_scaled = self.reference.last_inputs()[1];
        self.set_predictor(r, extra_next, w_scaled);
        if !self.pred.is_empty() {
            self.model.set_states(self.pred_offset, &self.pred);
        }
        self.fill_reference(np, r, w_scaled);
        if let Some(p) = self.prior.as_mut() {
            p.plan(sample)?;
        }
        Ok(())
    }

    /// The predictor's initial states of this step from the reference `r` (`extra_next`: the
    /// pitch target's next held value, `w_scaled`: the scaled vehicle pitch rate), for the
    /// decaying references and the vehicle-hold predictor ([`crate::plant::Predictor`]).
    fn set_predictor(&mut self, r: [f64; 2], extra_next: f64, w_scaled: f64) {
        match self.cfg.reference() {
            ReferenceMode::Decay => {
                self.pred[..2].copy_from_slice(&r);
                if self.nu == 3 {
                    self.pred[2] = w_scaled;
                }
                if let Some((a, _)) = self.excess {
                    let held = Self::low_pass(&mut self.transient, r[0]).clamp(-a, a);
                    let n = self.pred.len();
                    self.pred[0] = held;
                    self.pred[n - 1] = r[0] - held;
                }
            }
            ReferenceMode::DecayNext => {
                // ρ_k = r̂_{k+1|k}·e^{dt/τ}, so that the first predicted value is r̂_{k+1|k}.
                let next = self.reference.next_held();
                self.pred[0] = (next[0] + extra_next) * self.lead[0];
                self.pred[1] = next[1] * self.lead[1];
                if self.nu == 3 {
                    // The rotation's reference too starts from its one-step-ahead value, the
                    // held scaled vehicle pitch rate.
                    self.pred[2] = w_scaled * self.lead[1];
                }
                if let Some((a, lead_x)) = self.excess {
                    // The part beyond ±a decays with τ_x from the same one-step-ahead value.
                    let f = next[0] + extra_next;
                    let held = Self::low_pass(&mut self.transient, f).clamp(-a, a);
                    let n = self.pred.len();
                    self.pred[0] = held * self.lead[0];
                    self.pred[n - 1] = (f - held) * lead_x;
                }
            }
            ReferenceMode::Vehicle => {
                let n = self.pred.len();
                self.pred[n - 2..].copy_from_slice(&self.reference.last_inputs());
            }
            ReferenceMode::Constant | ReferenceMode::Preview => {}
        }
    }

    /// The reference over the horizon: the recording's next `np` samples (preview), zero
    /// tracking errors (with a predictor), or `r` held (constant).
    fn fill_reference(&mut self, np: usize, r: [f64; 2], w_scaled: f64) {
        let ny = self.ny;
        self.trajectory_reference = match (&self.preview, self.cfg.reference()) {
            (Some(pv), ReferenceMode::Preview) => {
                let last = pv.len() - 1;
                for i in 1..=np {
                    let rr = pv[(self.k + i).min(last)];
                    let row = &mut self.r_traj[(i - 1) * ny..i * ny];
                    row[0] = rr[0];
                    row[1] = rr[1];
                    row[2..].fill(0.0);
                    if ny > Y_W_ROT {
                        row[Y_W_ROT] = rr[2];
                    }
                }
                true
            }
            // With a predictor the sensation outputs are tracking errors: reference 0.
            _ if !self.pred.is_empty() => {
                self.r_traj[..ny].fill(0.0);
                false
            }
            _ => {
                self.r_traj[..ny].fill(0.0);
                self.r_traj[..2].copy_from_slice(&r);
                if ny > Y_W_ROT {
                    self.r_traj[Y_W_ROT] = w_scaled;
                }
                false
            }
        };
    }

    /// The QP of the step [`MpcCueing::prepare`] set up, as [`Mpc::step`] and
    /// [`Mpc::step_with_targets`] take it: the plant state `x_k`, the previous input
    /// `u_{k−1}`, the reference over the horizon and the washout prior's input targets (`None`
    /// without a prior).
    pub fn qp_data(&self) -> (&[f64], &[f64], Reference<'_>, Option<&[f64]>) {
        (
            self.model.state(),
            &self.u_prev[..self.nu],
            reference_in(&self.r_traj, self.ny, self.trajectory_reference),
            self.prior.as_ref().map(|p| p.targets()),
        )
    }

    /// The input after the solved move (`None`: no valid move), and the solver's report in
    /// `diag`.
    fn accept_solved(
        &self,
        solved: Option<SolvedMove<'_>>,
        diag: &mut StepDiagnostics,
    ) -> Option<[f64; MAX_NU]> {
        let Some(out) = solved else {
            diag.infeasible = true;
            return None;
        };
        diag.iterations = out.iterations;
        diag.infeasible = out.soft;
        diag.max_slack = out.max_slack;
        if out.du.len() != self.nu {
            diag.infeasible = true;
            return None;
        }
        let u = self.accept(&padded(out.du));
        if u.is_none() {
            diag.infeasible = true;
        }
        u
    }

    /// The second half of a step ([`MpcCueing::prepare`]): accepts the solved first move
    /// `Δu(k)` (`None`: neither QP gave one; counted infeasible, the envelope's braking command
    /// is sent), sends the command through the safety envelope and advances the internal
    /// model; returns the platform command. [`MpcCueing::propose_move`] then
    /// [`MpcCueing::commit_move`] with no replacement.
    pub fn finish(&mut self, solved: Option<SolvedMove<'_>>) -> PlatformCommand {
        self.propose_move(solved);
        self.commit_move(None).unwrap_or_default()
    }

    /// The first half of [`MpcCueing::finish`]: the command the safety envelope lets through
    /// for the solved move, without changing any state; [`MpcCueing::commit_move`] sends it (or
    /// a replacement, e.g. the leg-space envelope's, [`crate::leg_envelope`]).
    pub fn propose_move(&mut self, solved: Option<SolvedMove<'_>>) -> PlatformCommand {
        let mut diag = StepDiagnostics {
            iterations: 0,
            infeasible: false,
            objective: f64::NAN,
            max_slack: 0.0,
            envelope: false,
            implausible: self.pending_implausible,
        };
        let u = self.accept_solved(solved, &mut diag);
        // Neither QP gave a valid move: the envelope's braking command, with no tilt input.
        let wanted = u.unwrap_or_else(|| self.inputs_of(&[0.0; MAX_NU], self.envelope.brake()));
        // The safety envelope has the last word (module `envelope`): whatever the QP, its
        // softened fallback or the braking command asked for, the platform stays stoppable
        // inside its limits.
        let (sent, changed) = self.envelope.filter(self.platform(&wanted));
        diag.envelope = changed;
        self.pending = Some((wanted, sent, diag));
        PlatformCommand {
            a_x: sent[0],
            w_pitch: sent[1],
        }
    }

    /// Send the proposed command ([`MpcCueing::propose_move`]), or `replace` instead (through
    /// the safety envelope again, counted as an envelope intervention), and advance the
    /// internal model with what was sent; returns it.
    ///
    /// # Errors
    /// [`CueingError::Stream`] if no step is proposed.
    pub fn commit_move(
        &mut self,
        replace: Option<PlatformCommand>,
    ) -> Result<PlatformCommand, CueingError> {
        let Some((wanted, mut sent, mut diag)) = self.pending.take() else {
            return Err(CueingError::Stream {
                index: self.k,
                t: f64::NAN,
                reason: "commit without a proposed step".into(),
            });
        };
        if let Some(r) = replace {
            sent = self.envelope.filter([r.a_x, r.w_pitch]).0;
            diag.envelope = true;
        }
        self.envelope.commit(sent);
        if let Some(p) = self.prior.as_mut() {
            p.commit(sent);
        }
        let u = self.inputs_of(&wanted, sent);
        self.model.advance(&u[..self.nu]);
        self.u_prev = u;
        self.k += 1;
        self.last = diag;
        Ok(PlatformCommand {
            a_x: sent[0],
            w_pitch: sent[1],
        })
    }

    /// Prepare, solve and propose a step ([`MpcCueing::prepare`], the QP,
    /// [`MpcCueing::propose_move`]).
    fn propose_step(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        self.prepare(sample)?;
        let x0 = self.model.state();
        let reference = reference_in(&self.r_traj, self.ny, self.trajectory_reference);
        if let Some(shift) = self.prior.as_ref().and_then(|p| p.output_shift()) {
            self.mpc.set_output_shift(Some(shift))?;
        }
        if self.record_qp {
            self.mpc.problem().fill(
                x0,
                &self.u_prev[..self.nu],
                reference,
                &mut self.g,
                &mut self.lo,
                &mut self.hi,
            )?;
            if let Some(p) = self.prior.as_ref() {
                self.mpc
                    .problem()
                    .add_input_target(p.targets(), &mut self.g)?;
                if let Some(shift) = p.output_shift() {
                    let y0 = self.mpc.problem().layout().y_start(self.mpc.problem().nc());
                    for ((l, h), s) in self.lo[y0..].iter_mut().zip(&mut self.hi[y0..]).zip(shift) {
                        *l += s;
                        *h += s;
                    }
                }
            }
        }
        let result = match self.prior.as_ref() {
            None => self.mpc.step(x0, &self.u_prev[..self.nu], reference),
            Some(p) => {
                self.mpc
                    .step_with_targets(x0, &self.u_prev[..self.nu], reference, p.targets())
            }
        };
        // The first move, copied out of the MPC's workspace, and the solver's report; `None`:
        // neither the hard nor the softened QP gave a valid move (the safe command).
        let mut du = [0.0; MAX_NU];
        let solved = match result {
            Ok(out) => {
                du[..self.nu].copy_from_slice(&out.du[..self.nu]);
                Some((out.report.soft, out.report.iterations, out.report.max_slack))
            }
            Err(MpcError::SolveFailed { .. }) => None,
            Err(e) => return Err(e.into()),
        };
        let nu = self.nu;
        Ok(
            self.propose_move(solved.map(|(soft, iterations, max_slack)| SolvedMove {
                du: &du[..nu],
                soft,
                iterations,
                max_slack,
            })),
        )
    }
}

impl CueingAlgorithm for MpcCueing {
    fn step(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        self.propose_step(sample)?;
        let cmd = self.commit_move(None)?;
        if self.record_qp && !self.last.infeasible {
            self.mpc.moves(); // completes ΔU (the fast path recovers only the first move)
            if let Some(z) = self.mpc.moves_ref() {
                self.last.objective = mca_mpc::qp::objective(self.mpc.problem().h(), &self.g, z);
            }
        }
        Ok(cmd)
    }

    fn propose(&mut self, sample: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        self.propose_step(sample)
    }

    fn commit(&mut self, replace: Option<PlatformCommand>) -> Result<PlatformCommand, CueingError> {
        self.commit_move(replace)
    }

    fn braking_command(&self) -> Option<PlatformCommand> {
        let [a_x, w_pitch] = self.envelope.stop_command();
        Some(PlatformCommand { a_x, w_pitch })
    }

    fn reset(&mut self) {
        self.reference.reset();
        if let Some(pt) = self.pitch_target.as_mut() {
            pt.reset();
        }
        self.envelope.reset();
        self.pending = None;
        self.model.reset();
        self.mpc.reset();
        if let Some((_, state)) = self.transient.as_mut() {
            *state = 0.0;
        }
        if let Some(p) = self.prior.as_mut() {
            p.reset();
        }
        self.u_prev = [0.0; MAX_NU];
        self.k = 0;
        self.last = StepDiagnostics::default();
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn diagnostics(&self) -> StepDiagnostics {
        self.last
    }

    fn coupled_step_mut(&mut self) -> Option<&mut dyn CoupledStep> {
        Some(self)
    }
}

/// The MPC's split step ([`MpcCueing::prepare`], [`MpcCueing::qp_data`],
/// [`MpcCueing::propose_move`]) for the 6-DoF coupled QP.
impl CoupledStep for MpcCueing {
    fn prepare(&mut self, sample: &ChannelSample) -> Result<(), CueingError> {
        MpcCueing::prepare(self, sample)
    }

    fn qp_data(&self) -> (&[f64], &[f64], Reference<'_>, Option<&[f64]>) {
        MpcCueing::qp_data(self)
    }

    fn propose_move(&mut self, solved: Option<SolvedMove<'_>>) -> PlatformCommand {
        MpcCueing::propose_move(self, solved)
    }
}
