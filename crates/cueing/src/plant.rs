//! The MCA plant the MPC predicts with (docs/model.md §3, paper eq. 1–4 and 15).
//!
//! Inputs `u = [a_x, ω_θ]` (platform surge acceleration and pitch rate). States, in order:
//!
//! ```text
//! ξ = [x, v, θ, o₁ … o_no, c₁ … c_nc]
//! ẋ = v,  v̇ = a_x,  θ̇ = ω_θ                       (platform integrators, eq. 3–4)
//! ȯ = A_o o + B_o f_x,   f_x = a_x + g θ           (otolith on the specific force, eq. 1, 15.a)
//! ċ = A_c c + B_c ω_θ                               (semicircular canal, eq. 15.b)
//! ```
//!
//! Outputs `y = [f̂_x, ω̂_θ, x, v, θ]` with `f̂_x = C_o o + D_o (a_x + gθ)` and
//! `ω̂_θ = C_c c + D_c ω_θ` (the canal is biproper, `D_c = 1`, so `D ≠ 0`). The continuous model
//! `(A, B, C, D)` is assembled from the vestibular crate's state-space realisations of the two
//! transfer functions and discretised exactly with its zero-order hold
//! (`exp([[A, B], [0, 0]]·dt)`); `C` and `D` carry over unchanged.

use crate::channel::Channel;
use crate::config::{
    CanalPreset, OtolithPreset, ReferenceMode, ValidatedConfig, ValidatedPlatform,
};
use crate::error::CueingError;
use faer::Mat;
use mca_vestibular::{
    CanalModel, OtolithModel, RotationAxis, StateSpace, TransferFunction, TranslationAxis,
};

/// Index of `f̂_x` in the output vector.
pub const Y_F_HAT: usize = 0;
/// Index of `ω̂_θ` in the output vector.
pub const Y_W_HAT: usize = 1;
/// Index of `x` in the output vector.
pub const Y_X: usize = 2;
/// Index of `v` in the output vector.
pub const Y_V: usize = 3;
/// Index of `θ` in the output vector.
pub const Y_THETA: usize = 4;
/// Number of outputs (of the plain plant; the tilt-split plant adds [`Y_W_TOTAL`]).
pub const NY: usize = 5;
/// Number of inputs (of the plain plant; the tilt-split plant has 3).
pub const NU: usize = 2;
/// Index of the total pitch rate `ω_tilt + ω_rot` in the outputs of the tilt-split plant.
pub const Y_W_TOTAL: usize = 5;
/// Index of the rotation input `ω_rot` (minus its predicted reference, with a predictor) in the
/// outputs of the tilt-split plant: the rotation input tracks the scaled vehicle pitch rate.
pub const Y_W_ROT: usize = 6;

/// The vestibular transfer functions used by the plant and by the reference, and the tilt gain
/// of the channel they belong to.
#[derive(Clone, Debug, PartialEq)]
pub struct VestibularModels {
    /// Otolith: specific force → sensed specific force.
    pub otolith: TransferFunction,
    /// Semicircular canal (pitch): angular velocity → sensed angular velocity.
    pub canal: TransferFunction,
    /// Tilt gain `g_c` of the plant's specific force `f = a + g_c θ` ([`Channel::tilt_gain`]:
    /// `g` for the longitudinal and lateral channels, 0 for the vertical and yaw channels).
    pub tilt_gain: f64,
}

impl VestibularModels {
    /// The paper's models (eq. 15): otolith `K(τa s + 1)/((τL s + 1)(τs s + 1))` with
    /// `K = 0.4, τL = 5.3, τs = 0.016, τa = 13.2`; canal `τ1 τa s²/((τa s + 1)(τ1 s + 1))` with
    /// `τ1 = 5.3, τa = 30` (the `Default`s of the vestibular crate).
    pub fn paper() -> Self {
        Self::from_presets(OtolithPreset::Paper, CanalPreset::Paper)
    }

    /// Models of the longitudinal channel from named presets of the vestibular crate.
    pub fn from_presets(otolith: OtolithPreset, canal: CanalPreset) -> Self {
        Self::for_channel(Channel::Longitudinal, otolith, canal)
    }

    /// Models of a channel ([`crate::channel`]) from named presets: the preset's otolith for the
    /// channel's translation axis and its canal for the channel's rotation axis (the
    /// per-axis presets of the vestibular crate: `paper_axis`, `young_meiry_axis`,
    /// `reid_nahon_axis`; Telban & Cardullo give one model, used on every axis), with the
    /// channel's tilt gain. A channel without a translation (yaw) or rotation (vertical) still
    /// gets the preset's x otolith or pitch canal for its unused half, which is driven by zero.
    pub fn for_channel(channel: Channel, otolith: OtolithPreset, canal: CanalPreset) -> Self {
        let ta = channel.translation().unwrap_or(TranslationAxis::X);
        let ra = channel.rotation().unwrap_or(RotationAxis::Pitch);
        let oto = match otolith {
            OtolithPreset::Paper => OtolithModel::paper_axis(ta),
            OtolithPreset::YoungMeiry => OtolithModel::young_meiry_axis(ta),
            OtolithPreset::TelbanCardullo => OtolithModel::telban_cardullo(),
        };
        let can = match canal {
            CanalPreset::Paper => CanalModel::paper_axis(ra),
            CanalPreset::ReidNahon => CanalModel::reid_nahon_axis(ra),
            CanalPreset::TelbanCardullo => CanalModel::telban_cardullo(),
        };
        Self {
            otolith: oto.transfer_function(),
            canal: can.transfer_function(),
            tilt_gain: channel.tilt_gain(),
        }
    }
}

/// A causal model of the future reference sensations, carried as extra plant states
/// (docs/model.md §4; see [`McaPlant::with_predictor`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Predictor {
    /// The held reference `r_k` decays to zero, each sensation with its own time constant (s):
    /// `r_f(k+i) = r_f,k·e^{−i·dt/τ_f}`, `r_ω(k+i) = r_ω,k·e^{−i·dt/τ_ω}` (states `[r_f, r_ω]`,
    /// `ṙ = −r/τ`).
    Decay {
        /// Time constant of the specific force (s), finite and > 0.
        tau: f64,
        /// Time constant of the pitch rate (s), finite and > 0.
        tau_w: f64,
        /// With an excess split (`excess_above`, [`crate::CueingConfig`]), the time constant (s)
        /// of the specific force's **excess** state `r_x`, `ṙ_x = −r_x/τ_x`: the predicted
        /// specific force is `r_f + r_x`, where the controller puts the part of the reference
        /// beyond the level it holds into `r_x` (the part the platform cannot sustain, predicted
        /// to pass). The state follows the others (and `ρ_rot` with the tilt split).
        tau_excess: Option<f64>,
    },
    /// The scaled *vehicle* signals are held and propagated through the vestibular models from
    /// the reference filters' current states: what the otolith and canal will feel if the
    /// vehicle's specific force and pitch rate persist (states: otolith and canal reference
    /// states, then the held inputs `f_v = s_t·(a_x + gθ)`, `w_v = s_r·ω`).
    VehicleHold,
}

/// The continuous and discrete MCA plant.
#[derive(Clone, Debug)]
pub struct McaPlant {
    continuous: StateSpace,
    // The one discrete model: the MPC predicts with it and `PlantSim` simulates it.
    discrete: mca_mpc::Plant,
    dt: f64,
    n_oto: usize,
    n_canal: usize,
    predictor: Option<Predictor>,
    n_pred: usize,
    tilt_split: bool,
}

impl McaPlant {
    /// Assemble the plant from vestibular models and discretise it with sample time `dt`.
    pub fn new(models: &VestibularModels, dt: f64) -> Result<Self, CueingError> {
        Self::build(models, dt, None, false)
    }

    /// The plant with any predictor and, if `tilt_split`, the pitch rate split into a
    /// **tilt-coordination** input and a **rotation** input (perception-aware tilt):
    /// `u = [a_x, ω_tilt, ω_rot]`, `θ̇ = ω_tilt + ω_rot`, the canal driven by the sum, and a sixth
    /// output `y₅ = ω_tilt + ω_rot` ([`Y_W_TOTAL`]) so that the total rate can be bounded, and a
    /// seventh `y₆ = ω_rot` ([`Y_W_ROT`]; with a predictor `ω_rot − ρ_rot`, the predicted scaled
    /// vehicle pitch rate) so that the rotation input can track the vehicle's own rotation. The
    /// tilt input gets its own bound (below the rotational perception threshold) and its own
    /// weights, so the MPC may tilt freely but slowly, while the rotation input is there for the
    /// vehicle's pitch (not for tilting).
    ///
    /// ```
    /// use mca_cueing::{McaPlant, VestibularModels};
    /// let p = McaPlant::with_options(&VestibularModels::paper(), 0.01, None, true)?;
    /// let d = p.discrete();
    /// assert_eq!((d.nu(), d.ny()), (3, 7));
    /// // Both pitch inputs reach the canal's feed-through and the total-rate output alike.
    /// assert_eq!((d.d()[(1, 1)], d.d()[(1, 2)], d.d()[(5, 1)], d.d()[(5, 2)]), (1.0, 1.0, 1.0, 1.0));
    /// # Ok::<(), mca_cueing::CueingError>(())
    /// ```
    pub fn with_options(
        models: &VestibularModels,
        dt: f64,
        predictor: Option<Predictor>,
        tilt_split: bool,
    ) -> Result<Self, CueingError> {
        if let Some(Predictor::Decay {
            tau,
            tau_w,
            tau_excess,
        }) = predictor
        {
            for (f, t) in [
                ("decay_tau", tau),
                ("decay_tau_w", tau_w),
                ("excess_tau", tau_excess.unwrap_or(1.0)),
            ] {
                if !(t.is_finite() && t > 0.0) {
                    return Err(crate::error::field_err(f, t, "must be finite and > 0"));
                }
            }
        }
        Self::build(models, dt, predictor, tilt_split)
    }

    /// Whether the pitch rate is split into tilt and rotation inputs.
    pub fn tilt_split(&self) -> bool {
        self.tilt_split
    }

    /// The plant augmented with a reference predictor: the predictor's states follow the
    /// platform states (`ξ = [x, v, θ, o, c, ρ]`, [`McaPlant::predictor_offset`]), evolve
    /// autonomously (no plant input reaches them), and the two sensation outputs become the
    /// **tracking errors** `e_f = f̂ − r̂_f`, `e_ω = ω̂ − r̂_ω` against the predicted reference
    /// `r̂ = C_ρ ρ`. The MPC then tracks the reference `0` for them, held constant — the
    /// condensed QP stays affine in `(ξ_k, u_{k−1})` and the parametric fast path applies. The
    /// controller writes the predictor's initial state each step:
    ///
    /// * [`Predictor::Decay`]: `ρ = [f̂_ref,k, ω̂_ref,k]`, `ρ̇ = −diag(1/τ_f, 1/τ_ω)·ρ` (with the
    ///   tilt split also `ρ_rot = s_r ω_k`, decaying with `τ_ω`; with `tau_excess` also the
    ///   excess `r_x`, decaying with `τ_x`, added to the specific force's prediction);
    /// * [`Predictor::VehicleHold`]: `ρ = [ξ_o,k, ξ_c,k, f_v,k, w_v,k]`, the reference filters'
    ///   states before sample `k` and the sample's scaled inputs, with `ξ̇_o = A_o ξ_o + B_o f_v`,
    ///   `ξ̇_c = A_c ξ_c + B_c w_v`, `ḟ_v = ẇ_v = 0`, `r̂ = [C_o ξ_o + D_o f_v, C_c ξ_c + D_c w_v]`
    ///   (the same realisations as [`crate::ReferenceGenerator`]'s filters).
    ///
    /// ```
    /// use mca_cueing::{McaPlant, VestibularModels, plant::Predictor};
    /// let p = McaPlant::with_predictor(&VestibularModels::paper(), 0.01, Predictor::Decay { tau: 2.0, tau_w: 0.5, tau_excess: None })?;
    /// assert_eq!((p.nx(), p.predictor_offset(), p.predictor_states()), (9, 7, 2));
    /// # Ok::<(), mca_cueing::CueingError>(())
    /// ```
    pub fn with_predictor(
        models: &VestibularModels,
        dt: f64,
        predictor: Predictor,
    ) -> Result<Self, CueingError> {
        Self::with_options(models, dt, Some(predictor), false)
    }

    fn build(
        models: &VestibularModels,
        dt: f64,
        predictor: Option<Predictor>,
        tilt_split: bool,
    ) -> Result<Self, CueingError> {
        let oto = models.otolith.state_space();
        let can = models.canal.state_space();
        let g = models.tilt_gain;
        let (no, nc) = (oto.n_states(), can.n_states());
        // With the tilt split the decay predictor also carries the rotation's reference ρ_rot
        // (the vehicle-hold predictor has it already: its held pitch rate w_v).
        let n_pred = match predictor {
            None => 0,
            Some(Predictor::Decay { tau_excess, .. }) => {
                2 + usize::from(tilt_split) + usize::from(tau_excess.is_some())
            }
            Some(Predictor::VehicleHold) => no + nc + 2,
        };
        let nx = 3 + no + nc + n_pred;
        let (o0, c0) = (3, 3 + no);
        let mut a = Mat::<f64>::zeros(nx, nx);
        let (nu, ny) = if tilt_split { (3, 7) } else { (NU, NY) };
        // Columns of B (and D) the pitch rate enters: ω, or ω_tilt and ω_rot.
        let pitch: &[usize] = if tilt_split { &[1, 2] } else { &[1] };
        let mut b = Mat::<f64>::zeros(nx, nu);
        let mut c = Mat::<f64>::zeros(ny, nx);
        let mut d = Mat::<f64>::zeros(ny, nu);
        // Platform integrators.
        a[(0, 1)] = 1.0;
        b[(1, 0)] = 1.0;
        for &j in pitch {
            b[(2, j)] = 1.0;
        }
        // Otolith driven by f = a_x + g_c θ.
        for i in 0..no {
            for j in 0..no {
                a[(o0 + i, o0 + j)] = oto.a()[(i, j)];
            }
            a[(o0 + i, 2)] = g * oto.b()[(i, 0)];
            b[(o0 + i, 0)] = oto.b()[(i, 0)];
        }
        // Canal driven by ω.
        for i in 0..nc {
            for j in 0..nc {
                a[(c0 + i, c0 + j)] = can.a()[(i, j)];
            }
            for &j in pitch {
                b[(c0 + i, j)] = can.b()[(i, 0)];
            }
        }
        // Outputs.
        for j in 0..no {
            c[(Y_F_HAT, o0 + j)] = oto.c()[(0, j)];
        }
        c[(Y_F_HAT, 2)] = g * oto.d()[(0, 0)];
        d[(Y_F_HAT, 0)] = oto.d()[(0, 0)];
        for j in 0..nc {
            c[(Y_W_HAT, c0 + j)] = can.c()[(0, j)];
        }
        for &j in pitch {
            d[(Y_W_HAT, j)] = can.d()[(0, 0)];
        }
        if tilt_split {
            d[(Y_W_TOTAL, 1)] = 1.0;
            d[(Y_W_TOTAL, 2)] = 1.0;
            d[(Y_W_ROT, 2)] = 1.0;
        }
        c[(Y_X, 0)] = 1.0;
        c[(Y_V, 1)] = 1.0;
        c[(Y_THETA, 2)] = 1.0;
        // The predictor: autonomous states, subtracted from the sensation outputs.
        let r0 = 3 + no + nc;
        if let Some(p) = predictor {
            add_predictor(&mut a, &mut c, p, r0, tilt_split, &oto, &can);
        }
        let continuous = StateSpace::new(a, b, c, d)?;
        let zoh = continuous.discretize(dt)?;
        let discrete = mca_mpc::Plant::new(zoh.a(), zoh.b(), zoh.c(), zoh.d())?;
        Ok(Self {
            continuous,
            discrete,
            dt,
            n_oto: no,
            n_canal: nc,
            predictor,
            n_pred,
            tilt_split,
        })
    }

    /// The reference predictor carried in the states, if any.
    pub fn predictor(&self) -> Option<Predictor> {
        self.predictor
    }
    /// Index of the first predictor state (`3 + n_otolith + n_canal`).
    pub fn predictor_offset(&self) -> usize {
        3 + self.n_oto + self.n_canal
    }
    /// Number of predictor states (0 without a predictor).
    pub fn predictor_states(&self) -> usize {
        self.n_pred
    }

    /// The paper's plant (eq. 15 models) at sample time `dt`.
    ///
    /// ```
    /// let p = mca_cueing::McaPlant::paper(0.01).unwrap();
    /// assert_eq!((p.nx(), p.discrete().nu(), p.discrete().ny()), (7, 2, 5));
    /// // The canal's feed-through survives the discretisation.
    /// assert_eq!(p.discrete().d()[(1, 1)], 1.0);
    /// ```
    pub fn paper(dt: f64) -> Result<Self, CueingError> {
        Self::new(&VestibularModels::paper(), dt)
    }

    /// Number of states.
    pub fn nx(&self) -> usize {
        3 + self.n_oto + self.n_canal + self.n_pred
    }
    /// Number of otolith states.
    pub fn n_otolith_states(&self) -> usize {
        self.n_oto
    }
    /// Number of canal states.
    pub fn n_canal_states(&self) -> usize {
        self.n_canal
    }
    /// The continuous model `(A, B, C, D)`.
    pub fn continuous(&self) -> &StateSpace {
        &self.continuous
    }
    /// The exact ZOH discretisation, as the MPC crate's [`mca_mpc::Plant`]: the one discrete model
    /// (the MPC predicts with it, [`PlantSim`] simulates it).
    pub fn discrete(&self) -> &mca_mpc::Plant {
        &self.discrete
    }
    /// Sample time (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The discrete model as the MPC crate's [`mca_mpc::Plant`].
    pub fn mpc_plant(&self) -> Result<mca_mpc::Plant, CueingError> {
        Ok(self.discrete.clone())
    }
}

/// A small allocation-free simulator of the discrete plant ([`McaPlant::discrete`], the MPC's
/// own model), `y_k = C x_k + D u_k`, `x_{k+1} = A x_k + B u_k`: the state and a row-major copy
/// of the matrices (the same sums, in the same order, as [`mca_mpc::Plant::step`] and
/// [`mca_mpc::Plant::output`], without their per-call checks).
#[derive(Clone, Debug)]
pub struct PlantSim {
    nx: usize,
    nu: usize,
    ny: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    x: Vec<f64>,
    scratch: Vec<f64>,
}

impl PlantSim {
    /// A simulator of `model` starting at `x = 0`.
    pub fn new(model: &mca_mpc::Plant) -> Self {
        let (nx, nu, ny) = (model.nx(), model.nu(), model.ny());
        let flat = |m: faer::MatRef<'_, f64>| -> Vec<f64> {
            (0..m.nrows() * m.ncols())
                .map(|k| m[(k / m.ncols(), k % m.ncols())])
                .collect()
        };
        Self {
            nx,
            nu,
            ny,
            a: flat(model.a()),
            b: flat(model.b()),
            c: flat(model.c()),
            d: flat(model.d()),
            x: vec![0.0; nx],
            scratch: vec![0.0; nx],
        }
    }
    /// Current state.
    pub fn state(&self) -> &[f64] {
        &self.x
    }
    /// Set the state to zero.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
    }
    /// Overwrite the states `offset..offset + values.len()` (e.g. a predictor's initial state).
    ///
    /// # Panics
    /// If the range is outside the state (a programming error, not bad input).
    pub fn set_states(&mut self, offset: usize, values: &[f64]) {
        self.x[offset..offset + values.len()].copy_from_slice(values);
    }
    /// Write `y = C x + D u` for the current state into `y` (lengths must match).
    pub fn output(&self, u: &[f64], y: &mut [f64]) {
        for i in 0..self.ny {
            let mut s = 0.0;
            for j in 0..self.nx {
                s += self.c[i * self.nx + j] * self.x[j];
            }
            for j in 0..self.nu {
                s += self.d[i * self.nu + j] * u[j];
            }
            y[i] = s;
        }
    }
    /// Advance `x ← A x + B u`.
    pub fn advance(&mut self, u: &[f64]) {
        for i in 0..self.nx {
            let mut s = 0.0;
            for j in 0..self.nx {
                s += self.a[i * self.nx + j] * self.x[j];
            }
            for j in 0..self.nu {
                s += self.b[i * self.nu + j] * u[j];
            }
            self.scratch[i] = s;
        }
        std::mem::swap(&mut self.x, &mut self.scratch);
    }
}

/// The predictor's autonomous states from row and column `r0` of the continuous `a`, and their
/// subtraction from the sensation outputs in `c` ([`McaPlant::with_predictor`] gives the
/// equations); `oto` and `can` the otolith and canal realisations the plant uses.
fn add_predictor(
    a: &mut Mat<f64>,
    c: &mut Mat<f64>,
    predictor: Predictor,
    r0: usize,
    tilt_split: bool,
    oto: &StateSpace,
    can: &StateSpace,
) {
    let (no, nc) = (oto.n_states(), can.n_states());
    match predictor {
        Predictor::Decay {
            tau,
            tau_w,
            tau_excess,
        } => {
            a[(r0, r0)] = -1.0 / tau;
            a[(r0 + 1, r0 + 1)] = -1.0 / tau_w;
            c[(Y_F_HAT, r0)] = -1.0;
            c[(Y_W_HAT, r0 + 1)] = -1.0;
            if tilt_split {
                a[(r0 + 2, r0 + 2)] = -1.0 / tau_w;
                c[(Y_W_ROT, r0 + 2)] = -1.0;
            }
            if let Some(tx) = tau_excess {
                let i = r0 + 2 + usize::from(tilt_split);
                a[(i, i)] = -1.0 / tx;
                c[(Y_F_HAT, i)] = -1.0;
            }
        }
        Predictor::VehicleHold => {
            let (po, pc, pf, pw) = (r0, r0 + no, r0 + no + nc, r0 + no + nc + 1);
            for i in 0..no {
                for j in 0..no {
                    a[(po + i, po + j)] = oto.a()[(i, j)];
                }
                a[(po + i, pf)] = oto.b()[(i, 0)];
                c[(Y_F_HAT, po + i)] = -oto.c()[(0, i)];
            }
            c[(Y_F_HAT, pf)] = -oto.d()[(0, 0)];
            for i in 0..nc {
                for j in 0..nc {
                    a[(pc + i, pc + j)] = can.a()[(i, j)];
                }
                a[(pc + i, pw)] = can.b()[(i, 0)];
                c[(Y_W_HAT, pc + i)] = -can.c()[(0, i)];
            }
            c[(Y_W_HAT, pw)] = -can.d()[(0, 0)];
            if tilt_split {
                c[(Y_W_ROT, pw)] = -1.0;
            }
        }
    }
}

/// The plant models a validated platform's channel and presets select.
impl ValidatedPlatform {
    /// The vestibular models (and tilt gain) of its channel and presets.
    pub fn models(&self) -> VestibularModels {
        let v = &self.config().vestibular;
        VestibularModels::for_channel(self.channel(), v.otolith, v.canal)
    }
}

/// The predictor a validated configuration's reference mode carries as plant states.
impl ValidatedConfig {
    /// The reference predictor carried as plant states, for the modes that have one.
    pub fn predictor(&self) -> Option<Predictor> {
        let c = self.config();
        match c.reference {
            ReferenceMode::Constant | ReferenceMode::Preview => None,
            ReferenceMode::Decay | ReferenceMode::DecayNext => Some(Predictor::Decay {
                tau: c.decay_tau,
                tau_w: c.decay_tau_w.unwrap_or(c.decay_tau),
                tau_excess: (c.excess_above.is_some() || c.transient_hz.is_some())
                    .then_some(c.excess_tau),
            }),
            ReferenceMode::Vehicle => Some(Predictor::VehicleHold),
        }
    }
}
