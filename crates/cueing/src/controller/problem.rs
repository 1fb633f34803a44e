//! The controller's QP set up from a configuration: the backend ([`make_solver`]), the cost
//! weights and bounds of eq. 10–14 ([`mpc_weights_and_bounds`]), the plant and the solver
//! settings, and the template that shares them between configurations that differ only in
//! their weights ([`CueingTemplate`]).

use super::MpcCueing;
use crate::config::{Limits, SolverKind, TiltAcceleration, ValidatedConfig};
use crate::error::CueingError;
use crate::plant::{McaPlant, VestibularModels};
use mca_mpc::{Bounds, Condensed, MpcError, MpcSettings, QpSolver, RateSum, SoftPenalty, Weights};

/// A QP backend behind the [`QpSolver`] trait, `Send` so runs can go to worker threads.
pub type BoxedSolver = Box<dyn QpSolver + Send>;

/// Set up a QP backend for fixed `(H, A)`.
pub fn make_solver(
    kind: SolverKind,
    h: faer::MatRef<'_, f64>,
    a: faer::MatRef<'_, f64>,
) -> Result<BoxedSolver, CueingError> {
    Ok(kind.backend().build(h, a)?)
}

/// The condensed-QP weights and bounds of a configuration (docs/model.md §5), with the output bounds
/// `limits.plan_margin` inside the limits ([`crate::Limits::plan_margin`]).
///
/// With a tilt-rate limit (`limits.tilt_rate_max = r`, perception-aware tilt) the inputs are
/// `[a_x, ω_tilt, ω_rot]` and the outputs gain the total pitch rate
/// and the rotation input's tracking output ([`crate::McaPlant::with_options`]), weighed by
/// `weights.w_rot`: `|ω_tilt| ≤ r`, `|ω_rot| ≤ w_max + r`,
/// `|ω_tilt + ω_rot| ≤ w_max` (an output row); the pitch-acceleration limit `α_max·dt` is split
/// between the increments, `|Δω_tilt| ≤ δ_t = min(2r, α_max·dt/2)` and
/// `|Δω_rot| ≤ α_max·dt − δ_t`, so that the sum keeps it.
///
/// With a washout prior (`washout_prior.lambda = λ > 0`, [`crate::prior`]) the input weights
/// are `S + λ S_p` (the prior's Hessian term; `λ = 0` leaves them as they are, bit for bit).
pub fn mpc_weights_and_bounds(cfg: &ValidatedConfig) -> (Weights, Bounds) {
    let (mut weights, bounds) = own_weights_and_bounds(cfg);
    let lambda = cfg.config().washout_prior.lambda;
    if lambda > 0.0 {
        let sp = crate::prior::normalisation(cfg);
        for (s, p) in weights.s.iter_mut().zip(sp) {
            *s += lambda * p;
        }
    }
    (weights, bounds)
}

/// [`mpc_weights_and_bounds`] without the washout prior.
fn own_weights_and_bounds(cfg: &ValidatedConfig) -> (Weights, Bounds) {
    let w = cfg.weights();
    let l: &Limits = cfg.limits();
    let dt = cfg.dt();
    let jerk = l.jerk_max.map_or(f64::INFINITY, |j| j * dt);
    // The MPC plans inside the limits less the planning margin, so that the envelope's exact
    // stoppability check (which also counts the braking distance between two samples) does not
    // have to correct a plan that touches a limit.
    let keep = 1.0 - l.plan_margin;
    let (xm, vm, tm) = (
        l.translation_max * keep,
        l.velocity_max * keep,
        l.rotation_max * keep,
    );
    let y_min = vec![f64::NEG_INFINITY, f64::NEG_INFINITY, -xm, -vm, -tm];
    let y_max = vec![f64::INFINITY, f64::INFINITY, xm, vm, tm];
    let q = vec![w.f_hat, w.w_hat, w.translation, w.velocity, w.rotation];
    let (weights, bounds) = match l.tilt_rate_max {
        None => (
            Weights {
                q,
                s: vec![w.acceleration, w.rotation_rate],
                r: vec![w.d_acceleration, w.d_rotation_rate],
            },
            Bounds {
                du_min: vec![-jerk, -l.rotation_acceleration_max * dt],
                du_max: vec![jerk, l.rotation_acceleration_max * dt],
                u_min: vec![-l.acceleration_max, -l.rotation_rate_max],
                u_max: vec![l.acceleration_max, l.rotation_rate_max],
                y_min,
                y_max,
                du_sums: Vec::new(),
            },
        ),
        Some(r) => {
            let dw = l.rotation_acceleration_max * dt;
            let shared = cfg.tilt_acceleration() == TiltAcceleration::Shared;
            // Split: a box on each change, summing to the limit. Shared: the limit on the sum
            // (a rate-sum row), each change only as large as the sum allows.
            let (dt_tilt, dt_rot) = if shared {
                let t = (2.0 * r).min(dw);
                (t, dw + t)
            } else {
                let t = (2.0 * r).min(0.5 * dw);
                (t, dw - t)
            };
            let du_sums = if shared {
                vec![RateSum {
                    inputs: vec![1, 2],
                    min: -dw,
                    max: dw,
                }]
            } else {
                Vec::new()
            };
            let mut q = q;
            q.extend([0.0, w.w_rot]);
            let (mut y_min, mut y_max) = (y_min, y_max);
            y_min.extend([-l.rotation_rate_max, f64::NEG_INFINITY]);
            y_max.extend([l.rotation_rate_max, f64::INFINITY]);
            (
                Weights {
                    q,
                    s: vec![w.acceleration, w.w_tilt, w.rotation_rate],
                    r: vec![w.d_acceleration, w.dw_tilt, w.d_rotation_rate],
                },
                Bounds {
                    du_min: vec![-jerk, -dt_tilt, -dt_rot],
                    du_max: vec![jerk, dt_tilt, dt_rot],
                    u_min: vec![-l.acceleration_max, -r, -(l.rotation_rate_max + r)],
                    u_max: vec![l.acceleration_max, r, l.rotation_rate_max + r],
                    y_min,
                    y_max,
                    du_sums,
                },
            )
        }
    };
    (weights, bounds)
}

/// A Hessian the backend cannot factor comes from the cost weights: name them.
pub(super) fn weights_error(e: MpcError) -> CueingError {
    match e {
        MpcError::InvalidHessian { reason } => crate::error::field_err(
            "weights",
            "[weights]",
            &format!(
                "the cost weights make H = 2(GᵀQG + R + TᵀST) numerically singular ({reason}); \
                 raise weights.d_acceleration / weights.d_rotation_rate or lower the largest weight"
            ),
        ),
        e => e.into(),
    }
}

/// The vestibular models and the (possibly augmented) plant of a configuration.
pub(super) fn plant_of(cfg: &ValidatedConfig) -> Result<(VestibularModels, McaPlant), CueingError> {
    let models = cfg.models();
    let plant = McaPlant::with_options(
        &models,
        cfg.dt(),
        cfg.predictor(),
        cfg.limits().tilt_rate_max.is_some(),
    )?;
    Ok((models, plant))
}

/// The `mca-mpc` settings of a configuration (backend, softened fallback, the presolve).
pub(super) fn mpc_settings(cfg: &ValidatedConfig) -> MpcSettings {
    MpcSettings {
        backend: cfg.solver().backend(),
        soft: Some(SoftPenalty {
            l1: cfg.weights().slack,
            quadratic: 1.0,
        }),
        // The washout tail shifts the output bounds every step: keep every output row.
        reduce_rows: !cfg.config().washout_prior.has_washout_tail(),
    }
}

/// Everything of an [`MpcCueing`] that does not depend on its cost weights — plant, prediction,
/// constraint rows and their presolve ([`mca_mpc::MpcTemplate`]) — so that controllers with
/// other weights cost only their `H`, factorisation and gradient maps (weight tuning,
/// `mca_tuning::fidelity`).
///
/// ```
/// use mca_cueing::{CueingConfig, controller::CueingTemplate};
/// let base = CueingConfig { np: 100, nc: 4, ..CueingConfig::default() };
/// let template = CueingTemplate::new(&base.validate()?)?;
/// let mut other = base.clone();
/// other.weights.rotation_rate = 3.0;
/// let mpc = template.controller(&other.validate()?)?;
/// // Anything but the weights must match the template:
/// let horizons = CueingConfig { np: 90, ..base };
/// assert!(template.controller(&horizons.validate()?).is_err());
/// # Ok::<(), mca_cueing::CueingError>(())
/// ```
pub struct CueingTemplate {
    cfg: ValidatedConfig,
    models: VestibularModels,
    plant: McaPlant,
    mpc: mca_mpc::MpcTemplate,
}

impl std::fmt::Debug for CueingTemplate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CueingTemplate")
            .field("np", &self.cfg.np())
            .field("nc", &self.cfg.nc())
            .finish()
    }
}

impl CueingTemplate {
    /// The template of `cfg` (its weights are the template's own).
    pub fn new(cfg: &ValidatedConfig) -> Result<Self, CueingError> {
        let (models, plant) = plant_of(cfg)?;
        let (weights, bounds) = mpc_weights_and_bounds(cfg);
        let condensed = Condensed::new(&plant.mpc_plant()?, cfg.np(), cfg.nc(), &weights, &bounds)
            .map_err(weights_error)?;
        let mpc = mca_mpc::MpcTemplate::new(condensed, &mpc_settings(cfg))?;
        Ok(Self {
            cfg: cfg.clone(),
            models,
            plant,
            mpc,
        })
    }

    /// The controller of `cfg`, which must equal the template's configuration in everything
    /// but the cost weights `Q`, `S`, `R` and the washout prior's `λ` (`weights.slack`
    /// included in "everything").
    ///
    /// # Errors
    /// [`CueingError::InvalidConfig`] naming the mismatch; the weights' own errors as
    /// [`MpcCueing::new`].
    pub fn controller(&self, cfg: &ValidatedConfig) -> Result<MpcCueing, CueingError> {
        let mut same = cfg.config().clone();
        same.weights = crate::config::Weights {
            slack: cfg.weights().slack,
            ..*self.cfg.weights()
        };
        // The prior's weight enters `H` only through the input weights.
        same.washout_prior.lambda = self.cfg.config().washout_prior.lambda;
        if &same != self.cfg.config() {
            return Err(crate::error::field_err(
                "template",
                "…",
                "the configuration differs from the template's in more than its weights",
            ));
        }
        let (weights, _) = mpc_weights_and_bounds(cfg);
        let mpc = self.mpc.with_weights(&weights).map_err(weights_error)?;
        MpcCueing::assemble(cfg, &self.models, &self.plant, mpc)
    }
}
