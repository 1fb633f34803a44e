//! The **washout prior**: an MPC whose family contains the classical washout.
//!
//! With `washout_prior.lambda = λ > 0` ([`crate::CueingConfig::washout_prior`]) the MPC's cost
//! gains a term that pulls the planned inputs towards what a classical washout
//! ([`crate::washout`], any [`WashoutConfig`](crate::config::WashoutConfig)) would command on the same samples:
//!
//! ```text
//! J_λ = J + λ Σ_{j=0}^{Nc−1} ‖u_{k+j} − u^wo_{k+j}‖²_{S_p},     S_p = diag(1/a_max², 1/w_max²[, 1/w_max²])
//! ```
//!
//! `J` is the MPC's own cost (paper eq. 10), `u_{k+j}` its planned inputs over the control
//! horizon and `S_p` normalises each input by its limit (`a_max` for the surge acceleration,
//! `w_max` for every pitch-rate input), so that one dimensionless λ weighs both channels.
//! `λ = 0` is the MPC without the prior (the same code path, bit for bit); `λ → ∞` makes the
//! MPC's first move the washout's command whenever that command is inside the QP's constraints
//! (below).
//!
//! # The prior over the horizon
//!
//! The washout's command `u^wo_k` for the current sample is exact: a copy of the washout runs on
//! the real samples, one step per control step. Its commands further ahead need the future
//! vehicle signals, which the causal MPC does not know; the prior uses **the same model of the
//! future as the MPC's reference predictor** ([`crate::ReferenceMode`]), applied to the scaled,
//! clipped vehicle signals `f_s = clip(s_t f^veh)`, `w_s = clip(s_r ω^veh)` that drive the
//! washout's filters:
//!
//! | reference mode | predicted `(f_s, w_s)` at `k + j`, `j ≥ 1` |
//! |---|---|
//! | `decay` | `(f_s,k e^{−j·dt/τ_f}, w_s,k e^{−j·dt/τ_ω})` |
//! | `decay-next` | `(f_s,k e^{−(j−1)·dt/τ_f}, w_s,k e^{−(j−1)·dt/τ_ω})` (held one sample, then decaying) |
//! | `constant`, `vehicle` | `(f_s,k, w_s,k)` held |
//! | `preview` | the recording's own samples `k + j` (guarded, scaled, clipped) |
//!
//! (`τ_f = decay_tau`, `τ_ω = decay_tau_w`; the excess split and the pitch target shape the
//! MPC's sensation reference only, not this prediction.) From the washout copy's current state
//! a scratch washout runs forward over these inputs for the `Nc` moves — filters, tilt rate
//! limiter and all, without the envelope (the QP has its own constraints) — giving
//! `u^wo_{k..k+Nc−1}`. Each is mapped to the MPC's inputs: `[a_x, ω_tilt + ω_rot]`, or with the
//! tilt split ([`crate::Limits::tilt_rate_max`] `= r`) `[a_x, clamp(ω_tilt, ±r), ω_tilt + ω_rot
//! − clamp(ω_tilt, ±r)]`, which keeps the platform's total pitch rate the washout's while the
//! tilt input stays inside its bound.
//!
//! After the step, the washout copy is **committed with the command the platform actually
//! received** (the envelope's output), exactly as the washout commits its own envelope's output:
//! the filters advance as planned, the tilt keeps its own rate, the rotational channel takes the
//! rest of the pitch rate, and the copy's platform state integrates the real command. So the
//! copy tracks the real platform; with `λ → ∞` the platform follows the washout's commands, the
//! copy's state is the standalone washout's, and by induction the closed loop is the washout's.
//!
//! # In the condensed QP
//!
//! The MPC's input weight `S` already pulls the inputs towards zero, `Σ_j u_jᵀ S u_j`. The two
//! quadratics add up to one with a target (per input `i`, up to a constant):
//!
//! ```text
//! s_i u² + λ s_p,i (u − u^wo)² = (s_i + λ s_p,i)·(u − ū)² + const,   ū = λ s_p,i u^wo / (s_i + λ s_p,i)
//! ```
//!
//! so the prior is the MPC's `S` raised to `S + λ S_p` (in `H = 2(GᵀQG + R + TᵀST)`, computed
//! once when λ is fixed, [`crate::controller::mpc_weights_and_bounds`]) and the input targets
//! `Ū* = [ū_0 … ū_{Nc−1}]`, whose gradient in the Δu form is `−2 Tᵀ(S + λS_p)Ū*`, a suffix sum
//! over the moves ([`mca_mpc::Condensed::add_input_target`]; the cumulative-sum map `T` of eq. 11
//! turns the input prior into a quadratic in the Δu's). The targets are extra parameters of the
//! parametric fast path ([`mca_mpc::Mpc::enable_input_targets`]). A step costs `Nc` washout
//! steps and the longer parameter vector; it allocates nothing.
//!
//! # When λ → ∞ is the washout
//!
//! The QP keeps its constraints: the Δu bounds (pitch acceleration, jerk), the input bounds and
//! the output bounds `|x|, |v|, |θ| ≤ (1 − plan_margin)·limit` at every one of the `Np`
//! predicted steps, with the input **held after the `Nc` moves** (eq. 11). The washout's first
//! command is reproduced when some input sequence starting with it satisfies all of them. The
//! held tail is the one that can bind: a washout surge acceleration still non-zero at
//! `k + Nc − 1`, held for the rest of the horizon, drives the predicted stroke out of its bounds,
//! and the QP then bends the plan (the first move included) away from the washout's. How often
//! that happens on the library drives is measured in docs/cueing.md §3c.
//!
//! # The washout tail (`washout_prior.tail = "washout"`)
//!
//! With the option the plan after the `Nc` moves is not held but continues with the washout's
//! own plan: the scratch washout runs `Np + 1` moves (`u^wo_{k..k+Np}`), and the predicted input
//! beyond the moves is
//!
//! ```text
//! u_{k+j} = u_{k+Nc−1} + o_j,    o_j = u^wo_{k+j} − u^wo_{k+Nc−1}   (j ≥ Nc;  o_j = 0 for j < Nc)
//! ```
//!
//! so with `λ → ∞` (`u_{k+j} = u^wo_{k+j}` for `j < Nc`) the whole predicted plan is the
//! washout's, and the QP's constraints see the washout's own predicted motion. The known
//! offsets `o` add their response `y^tail = Γ o` to the predicted outputs, `Y = f + GΔU +
//! y^tail` (`y^tail(k+i) = C x_i + D o_i`, `x_i = A x_{i−1} + B o_{i−1}`, `x_0 = 0`, on the
//! MPC's own model). In the condensed QP this is
//!
//! * the output bounds shifted by `−y^tail` on the constrained outputs
//!   ([`mca_mpc::Mpc::set_output_shift`]; the presolve keeps every output row), and
//! * the gradient's extra `2GᵀQ y^tail`, computed by the adjoint recursion `v_l = Dᵀ Σ_{i ≥
//!   max(l,1)} q_i + Bᵀ Σ_{m=l}^{Np−1} w_m`, `w_m = Cᵀ q_{m+1} + Aᵀ w_{m+1}`, `w_Np = 0`,
//!   `q_i = Q y^tail(k+i)` (`O(Np·nnz)` instead of the dense `O(Np·Nc·nu·ny)`), and carried by
//!   extra input targets `E`: `−2Tᵀ(S + λS_p)E = 2v` is `(S + λS_p)E_l = −(v_l − v_{l+1})`
//!   (`v_Nc = 0`), so the parametric fast path with its targets stays exact.
//!
//! It is an option, not the default: at `λ = 0` it is not the MPC without the prior (its tail
//! is the washout's), and it needs `λ > 0` (refused otherwise) and the box limits (refused with
//! `limits = "legs"`, whose coupled QP shifts its own bounds). It costs `Np + 1` washout steps
//! and two sparse passes over the horizon per control step. With it `λ = 1e12` reproduces the
//! washout at (570, 18) to 2e-10 on every longitudinal drive of both libraries; it departs only
//! where the washout's own predicted plan leaves the QP's bounds (on cornering drives, where the
//! washout needs its safety envelope, the limit plans inside the stroke instead; docs/cueing.md
//! §3c).
//!
//! ```
//! use mca_cueing::{Channel, CueingAlgorithm, CueingConfig, MpcCueing, Recording};
//! let mut cfg = CueingConfig { np: 100, nc: 5, ..CueingConfig::default() };
//! cfg.washout_prior.lambda = 10.0;
//! let mut mpc = MpcCueing::new(&cfg.validate()?)?;
//! let scenario = Recording::builtin(0.01)?.channel(Channel::Longitudinal)?.truncated(50)?;
//! for s in scenario.samples() {
//!     mpc.step(&s)?;
//! }
//! // A negative weight is refused, naming the field.
//! cfg.washout_prior.lambda = -1.0;
//! assert!(cfg.validate().unwrap_err().to_string().contains("washout_prior.lambda"));
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::channel_drive::{ChannelDrive, ChannelSample};
use crate::config::{PriorTail, ReferenceMode, ValidatedConfig};
use crate::error::CueingError;
use crate::plausibility::SampleGuard;
use crate::washout::{Washout, WashoutPlan};

/// Most MPC inputs (`[a_x, ω_tilt, ω_rot]`).
const MAX_NU: usize = 3;

/// How the prior predicts the scaled vehicle inputs beyond the current sample.
#[derive(Clone, Copy, Debug)]
enum Future {
    /// Multiply by `[e^{−dt/τ_f}, e^{−dt/τ_ω}]` per sample, from sample `k + lag`.
    Decay { factor: [f64; 2], lag: usize },
    /// Held.
    Hold,
    /// The loaded recording.
    Preview,
}

/// The washout prior of one controller (see the module docs): the washout copy on the real
/// samples, the scratch copy for the forward run, and this step's input targets.
#[derive(Clone, Debug)]
pub struct WashoutPrior {
    lambda: f64,
    nu: usize,
    nc: usize,
    // `λ s_p,i / (s_i + λ s_p,i)`: the factor from a washout input to the combined target.
    gain: [f64; MAX_NU],
    tilt_bound: Option<f64>,
    future: Future,
    wo: Washout,
    scratch: Washout,
    plan: Option<(WashoutPlan, bool, bool)>,
    // The moves of the washout's forward run: `Nc`, or `Np + 1` with the washout tail.
    moves: usize,
    // `u^wo_{k+j}` in MPC inputs (`moves·nu`), then the combined targets `ū_j` (`Nc·nu`).
    wo_inputs: Vec<f64>,
    targets: Vec<f64>,
    // The washout tail's prediction (`tail = "washout"`, [`WashoutPrior::attach_tail`]).
    tail: Option<Tail>,
    // `(f_s, w_s)` of the loaded recording (preview mode).
    preview: Option<Vec<[f64; 2]>>,
    k: usize,
}

impl WashoutPrior {
    /// The prior of a configuration, or `None` for `λ = 0`. Its target factors use the
    /// configuration's own input weights `s` (the prior's `λS_p` is added to them by
    /// [`crate::controller::mpc_weights_and_bounds`]).
    pub fn new(cfg: &ValidatedConfig) -> Result<Option<Self>, CueingError> {
        let p = &cfg.config().washout_prior;
        if p.lambda == 0.0 {
            return Ok(None);
        }
        let params = p.washout.validate()?;
        let dt = cfg.dt();
        let wo = Washout::new(&params, dt)?.with_limits(cfg.limits());
        let tilt_bound = cfg.limits().tilt_rate_max;
        let nu = if tilt_bound.is_some() { 3 } else { 2 };
        let s = own_input_weights(cfg);
        let sp = normalisation(cfg);
        let mut gain = [0.0; MAX_NU];
        for i in 0..nu {
            let ls = p.lambda * sp[i];
            gain[i] = ls / (s[i] + ls);
        }
        let tau_w = cfg.config().decay_tau_w.unwrap_or(cfg.decay_tau());
        let factor = [(-dt / cfg.decay_tau()).exp(), (-dt / tau_w).exp()];
        let future = match cfg.reference() {
            ReferenceMode::Decay => Future::Decay { factor, lag: 0 },
            ReferenceMode::DecayNext => Future::Decay { factor, lag: 1 },
            ReferenceMode::Constant | ReferenceMode::Vehicle => Future::Hold,
            ReferenceMode::Preview => Future::Preview,
        };
        let n = cfg.nc() * nu;
        let moves = match p.tail {
            PriorTail::Held => cfg.nc(),
            PriorTail::Washout => cfg.np() + 1,
        };
        Ok(Some(Self {
            lambda: p.lambda,
            nu,
            nc: cfg.nc(),
            gain,
            tilt_bound,
            future,
            scratch: wo.clone(),
            wo,
            plan: None,
            moves,
            wo_inputs: vec![0.0; moves * nu],
            targets: vec![0.0; n],
            tail: None,
            preview: None,
            k: 0,
        }))
    }

    /// The weight λ.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Load the recording whose future samples the `preview` prediction reads (guarded as the
    /// stream will be, scaled and clipped as the washout does).
    pub fn load_preview(&mut self, scenario: &ChannelDrive) {
        let mut guard = SampleGuard::new(self.wo.params().config().plausible);
        let v = scenario
            .samples()
            .map(|s| {
                let g = guard.guard(&s).0;
                let (f, w, _, _) = self.wo.scaled_inputs(&g);
                [f, w]
            })
            .collect();
        self.preview = Some(v);
    }

    /// The washout's commands `u^wo_{k..k+Nc−1}` of the last [`WashoutPrior::plan`] (with the
    /// washout tail `u^wo_{k..k+Np}`), in MPC inputs (move-major, `nu` per move).
    pub fn washout_inputs(&self) -> &[f64] {
        &self.wo_inputs
    }

    /// The QP's input targets of the last plan: `ū_j = λ s_p u^wo_j / (s + λ s_p)`, plus with
    /// the washout tail the targets `ē_j` that carry its gradient (module docs).
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// With the washout tail, the output-bound shift of the last plan, `−y^tail` on the
    /// constrained outputs (for [`mca_mpc::Mpc::set_output_shift`]); `None` with the held tail.
    pub fn output_shift(&self) -> Option<&[f64]> {
        self.tail.as_ref().map(|t| &t.shift[..])
    }

    /// With the washout tail, the predicted outputs `y^tail(k+1..k+Np)` of the tail's input
    /// changes alone (step-major, `Np·ny`); `None` with the held tail.
    pub fn tail_response(&self) -> Option<&[f64]> {
        self.tail.as_ref().map(|t| &t.y[..])
    }

    /// Whether the plan continues with the washout's changes after the `Nc` moves
    /// (`washout_prior.tail = "washout"`).
    pub fn has_washout_tail(&self) -> bool {
        self.moves > self.nc
    }

    /// Set up the washout tail's prediction on the MPC's own model: `plant` (the discrete plant
    /// of the condensed problem) and `problem` (its weights `Q` and the raised `S + λS_p`, its
    /// constrained outputs). Called by the controller when `tail = "washout"`; without it the
    /// tail's inputs are planned but no shift or gradient is formed.
    ///
    /// # Errors
    /// [`CueingError::InvalidConfig`] if an input weight of `problem` is not positive (the
    /// tail's gradient is carried by input targets, which needs `S + λS_p > 0`).
    pub fn attach_tail(
        &mut self,
        plant: &mca_mpc::Plant,
        problem: &mca_mpc::Condensed,
    ) -> Result<(), CueingError> {
        self.tail = Some(Tail::new(plant, problem)?);
        Ok(())
    }

    /// The washout copy (tracking the real platform).
    pub fn washout(&self) -> &Washout {
        &self.wo
    }

    /// The washout's command for `sample` (the current one; validated by the caller) and its
    /// forward run over the predicted inputs: fills [`WashoutPrior::targets`]. Advances only
    /// the plausibility guard; [`WashoutPrior::commit`] completes the step.
    pub fn plan(&mut self, sample: &ChannelSample) -> Result<(), CueingError> {
        let (g, _) = self.wo.guard_sample(sample);
        let (f0, w0, fc, wc) = self.wo.scaled_inputs(&g);
        let first = self.wo.plan_scaled(f0, w0);
        self.scratch.copy_state_from(&self.wo);
        let mut plan = first;
        for j in 0..self.moves {
            if j > 0 {
                let (f, w) = self.predicted(j, f0, w0);
                plan = self.scratch.plan_scaled(f, w);
            }
            self.write(j, &plan);
            if j + 1 < self.moves {
                let sent = [plan.a_x, plan.w_tilt + plan.w_rot];
                self.scratch.commit_plan(&plan, sent, false, false);
            }
        }
        if let Some(bad) = self.wo_inputs.iter().find(|v| !v.is_finite()) {
            return Err(CueingError::Stream {
                index: self.k,
                t: sample.t,
                reason: format!("the washout prior's command became non-finite ({bad})"),
            });
        }
        if let Some(tail) = self.tail.as_mut() {
            tail.update(&self.wo_inputs, self.nc, &mut self.targets);
        }
        self.plan = Some((first, fc, wc));
        Ok(())
    }

    /// The predicted scaled inputs at `k + j` (`j ≥ 1`).
    fn predicted(&self, j: usize, f0: f64, w0: f64) -> (f64, f64) {
        match self.future {
            Future::Hold => (f0, w0),
            Future::Decay { factor, lag } => {
                let e = (j - lag.min(j)) as i32;
                (f0 * factor[0].powi(e), w0 * factor[1].powi(e))
            }
            Future::Preview => match self.preview.as_deref() {
                Some(p) if !p.is_empty() => {
                    let v = p[(self.k + j).min(p.len() - 1)];
                    (v[0], v[1])
                }
                _ => (f0, w0),
            },
        }
    }

    /// Move `j`'s washout command in MPC inputs and its combined target.
    fn write(&mut self, j: usize, plan: &WashoutPlan) {
        let nu = self.nu;
        let row = &mut self.wo_inputs[j * nu..(j + 1) * nu];
        row[0] = plan.a_x;
        match self.tilt_bound {
            None => row[1] = plan.w_tilt + plan.w_rot,
            Some(r) => {
                let tilt = plan.w_tilt.clamp(-r, r);
                row[1] = tilt;
                row[2] = plan.w_tilt + plan.w_rot - tilt;
            }
        }
        if j < self.nc {
            for i in 0..nu {
                self.targets[j * nu + i] = self.gain[i] * self.wo_inputs[j * nu + i];
            }
        }
    }

    /// Complete the step with the command the platform received (the envelope's output).
    pub fn commit(&mut self, sent: [f64; 2]) {
        if let Some((plan, fc, wc)) = self.plan.take() {
            self.wo.commit_plan(&plan, sent, fc, wc);
        }
        self.k += 1;
    }

    /// Back to rest (the loaded recording is kept).
    pub fn reset(&mut self) {
        use crate::CueingAlgorithm;
        self.wo.reset();
        self.scratch.reset();
        self.plan = None;
        self.wo_inputs.fill(0.0);
        self.targets.fill(0.0);
        if let Some(t) = self.tail.as_mut() {
            t.y.fill(0.0);
            t.shift.fill(0.0);
        }
        self.k = 0;
    }
}

/// The washout tail's prediction on the MPC's model (module docs, "The washout tail"): the
/// plant's matrices and their transposes (sparse rows), the output weights, the raised input
/// weights, the constrained outputs, and the per-step buffers.
#[derive(Clone, Debug)]
struct Tail {
    nx: usize,
    nu: usize,
    ny: usize,
    np: usize,
    // `A`, `B`, `C`, `D` and their transposes, by rows of their non-zero entries (the plant's
    // blocks are sparse; the predictor's states are not reached by the inputs at all).
    a: Csr,
    b: Csr,
    c: Csr,
    d: Csr,
    at: Csr,
    bt: Csr,
    ct: Csr,
    dt: Csr,
    q: Vec<f64>,
    s: Vec<f64>,
    y_channels: Vec<usize>,
    // Tail input changes `o_j` (`(Np + 1)·nu`), the tail response `y^tail` (`Np·ny`), its
    // weighted copy `Q y^tail`, the shift (`Np·n_yc`), `GᵀQy^tail` (`Nc·nu`), and state
    // buffers (`nx` each).
    o: Vec<f64>,
    y: Vec<f64>,
    qy: Vec<f64>,
    shift: Vec<f64>,
    grad: Vec<f64>,
    x: Vec<f64>,
    xn: Vec<f64>,
    w: Vec<f64>,
    wsum: Vec<f64>,
    qsum: Vec<f64>,
    qd: Vec<f64>,
}

/// A matrix by rows of its non-zero entries (compressed sparse rows).
#[derive(Clone, Debug)]
struct Csr {
    start: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

impl Csr {
    fn of(m: faer::MatRef<'_, f64>) -> Self {
        let (mut start, mut col, mut val) = (vec![0], vec![], vec![]);
        for r in 0..m.nrows() {
            for c in 0..m.ncols() {
                if m[(r, c)] != 0.0 {
                    col.push(c);
                    val.push(m[(r, c)]);
                }
            }
            start.push(col.len());
        }
        Self { start, col, val }
    }

    /// `out = M x`, or `out += M x` with `add`.
    fn apply(&self, x: &[f64], out: &mut [f64], add: bool) {
        for (r, o) in out.iter_mut().enumerate() {
            let mut v = if add { *o } else { 0.0 };
            for e in self.start[r]..self.start[r + 1] {
                v += self.val[e] * x[self.col[e]];
            }
            *o = v;
        }
    }
}

impl Tail {
    fn new(plant: &mca_mpc::Plant, problem: &mca_mpc::Condensed) -> Result<Self, CueingError> {
        let (nx, nu, ny, np) = (plant.nx(), plant.nu(), plant.ny(), problem.np());
        let s = problem.weights().s.clone();
        if let Some(bad) = s
            .iter()
            .find(|v| v.partial_cmp(&&0.0) != Some(std::cmp::Ordering::Greater))
        {
            return Err(crate::error::field_err(
                "washout_prior.tail",
                bad,
                "the washout tail needs every input weight plus λ·s_p positive",
            ));
        }
        let y_channels = problem.layout().y_channels.clone();
        Ok(Self {
            nx,
            nu,
            ny,
            np,
            a: Csr::of(plant.a()),
            b: Csr::of(plant.b()),
            c: Csr::of(plant.c()),
            d: Csr::of(plant.d()),
            at: Csr::of(plant.a().transpose()),
            bt: Csr::of(plant.b().transpose()),
            ct: Csr::of(plant.c().transpose()),
            dt: Csr::of(plant.d().transpose()),
            q: problem.weights().q.clone(),
            s,
            o: vec![0.0; (np + 1) * nu],
            y: vec![0.0; np * ny],
            qy: vec![0.0; np * ny],
            shift: vec![0.0; np * y_channels.len()],
            y_channels,
            grad: vec![0.0; problem.nc() * nu],
            x: vec![0.0; nx],
            xn: vec![0.0; nx],
            w: vec![0.0; nx],
            wsum: vec![0.0; nx],
            qsum: vec![0.0; ny],
            qd: vec![0.0; ny],
        })
    }

    /// From the washout's inputs `u^wo_{0..Np}` (MPC inputs, move-major): the tail's input
    /// changes, its response, the bound shift, and the targets that carry its gradient, added to
    /// `targets` (`Nc·nu`, holding the prior's own).
    fn update(&mut self, wo: &[f64], nc: usize, targets: &mut [f64]) {
        let (nu, ny, np) = (self.nu, self.ny, self.np);
        let last = &wo[(nc - 1) * nu..nc * nu];
        self.o.fill(0.0);
        for j in nc..=np {
            for i in 0..nu {
                self.o[j * nu + i] = wo[j * nu + i] - last[i];
            }
        }
        self.forward(nc);
        let n_yc = self.y_channels.len();
        for i in 0..np {
            for (c, &ch) in self.y_channels.iter().enumerate() {
                self.shift[i * n_yc + c] = -self.y[i * ny + ch];
            }
            for c in 0..ny {
                self.qy[i * ny + c] = self.q[c] * self.y[i * ny + c];
            }
        }
        self.gradient(nc);
        // `Tᵀ S̃ E = −GᵀQy`: `S̃ E_l = −(v_l − v_{l+1})`, `v_Nc = 0`.
        for l in 0..nc {
            for i in 0..nu {
                let next = if l + 1 < nc {
                    self.grad[(l + 1) * nu + i]
                } else {
                    0.0
                };
                targets[l * nu + i] -= (self.grad[l * nu + i] - next) / self.s[i];
            }
        }
    }

    /// `y^tail(k+i) = C x_i + D o_i`, `x_i = A x_{i−1} + B o_{i−1}`, `x_0 = 0` (zero up to
    /// `i = Nc − 1`, since `o_j = 0` for `j < Nc`).
    fn forward(&mut self, nc: usize) {
        let (nu, ny, np) = (self.nu, self.ny, self.np);
        self.y[..(nc - 1).min(np) * ny].fill(0.0);
        self.x.fill(0.0);
        for i in nc..=np {
            // x_i from x_{i−1} (x_nc = 0: o_{nc−1} = 0 and x_{nc−1} = 0).
            if i > nc {
                let o = &self.o[(i - 1) * nu..i * nu];
                self.a.apply(&self.x, &mut self.xn, false);
                self.b.apply(o, &mut self.xn, true);
                std::mem::swap(&mut self.x, &mut self.xn);
            }
            let o = &self.o[i * nu..(i + 1) * nu];
            let y = &mut self.y[(i - 1) * ny..i * ny];
            self.c.apply(&self.x, y, false);
            self.d.apply(o, y, true);
        }
    }

    /// `v = GᵀQy^tail` (`Nc·nu`) by the adjoint recursion: `v_l = Dᵀ Σ_{i ≥ max(l,1)} q_i + Bᵀ
    /// Σ_{m=l}^{Np−1} w_m`, `w_m = Cᵀ q_{m+1} + Aᵀ w_{m+1}`, `w_Np = 0` (`q_i = Q y^tail(k+i)`).
    fn gradient(&mut self, nc: usize) {
        let (nx, nu, ny, np) = (self.nx, self.nu, self.ny, self.np);
        self.w.fill(0.0);
        self.wsum.fill(0.0);
        self.qsum.fill(0.0);
        for m in (0..np).rev() {
            let q = &self.qy[m * ny..(m + 1) * ny];
            self.ct.apply(q, &mut self.xn, false);
            self.at.apply(&self.w, &mut self.xn, true);
            std::mem::swap(&mut self.w, &mut self.xn);
            for r in 0..nx {
                self.wsum[r] += self.w[r];
            }
            for k in 0..ny {
                self.qsum[k] += q[k];
            }
            if m < nc {
                // Σ_{i ≥ max(m,1)} q_i: qsum holds Σ_{i ≥ m+1}; add q_m for m ≥ 1.
                for k in 0..ny {
                    let extra = if m >= 1 {
                        self.qy[(m - 1) * ny + k]
                    } else {
                        0.0
                    };
                    self.qd[k] = self.qsum[k] + extra;
                }
                let g = &mut self.grad[m * nu..(m + 1) * nu];
                self.dt.apply(&self.qd, g, false);
                self.bt.apply(&self.wsum, g, true);
            }
        }
    }
}

/// The MPC's own input weights `s` (before the prior), in input order.
fn own_input_weights(cfg: &ValidatedConfig) -> [f64; MAX_NU] {
    let w = cfg.weights();
    match cfg.limits().tilt_rate_max {
        None => [w.acceleration, w.rotation_rate, 0.0],
        Some(_) => [w.acceleration, w.w_tilt, w.rotation_rate],
    }
}

/// The prior's per-input normalisation `S_p`: `1/a_max²` on the surge acceleration, `1/w_max²`
/// on every pitch-rate input (0 beyond the inputs).
pub fn normalisation(cfg: &ValidatedConfig) -> [f64; MAX_NU] {
    let l = cfg.limits();
    let (a, w) = (
        1.0 / (l.acceleration_max * l.acceleration_max),
        1.0 / (l.rotation_rate_max * l.rotation_rate_max),
    );
    match l.tilt_rate_max {
        None => [a, w, 0.0],
        Some(_) => [a, w, w],
    }
}
