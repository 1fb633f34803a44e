//! The reference sensations the platform user should feel (docs/model.md §4).
//!
//! The vehicle's specific force `f_x^veh = a_x^veh + g θ^veh` (just `a_x^veh` when the vehicle
//! pitch is not recorded; paper eq. 1) is scaled by the translational factor (paper: 0.2) and
//! its pitch rate `ω^veh` by the rotational factor (paper: 0.5); both pass through the same
//! vestibular models as the platform (eq. 15), discretised exactly with a zero-order hold:
//!
//! ```text
//! f̂_ref[k] = Otolith{ s_t · (a_x^veh + g θ^veh) }[k],     ω̂_ref[k] = Canal{ s_r · ω^veh }[k]
//! ```
//!
//! Output `k` is `C ξ_k + D u_k` with the vehicle sample `u_k` at `t_k` (so the canal's
//! feed-through acts at once), exactly like the plant outputs.
//!
//! Every sample first passes the plausibility guard ([`crate::plausibility::SampleGuard`]): a finite
//! but physically impossible value (`a_x = 1e10`) is clipped or held and counted
//! ([`ReferenceGenerator::last_implausible`]) so that it cannot poison the filters' states.

use crate::channel_drive::{ChannelDrive, ChannelSample};
use crate::config::Scaling;
use crate::error::CueingError;
use crate::plant::VestibularModels;
use crate::plausibility::{Plausibility, SampleGuard};
use mca_vestibular::DiscreteFilter;

/// Streaming reference generator: one call per vehicle sample, allocation-free.
#[derive(Clone, Debug)]
pub struct ReferenceGenerator {
    otolith: DiscreteFilter,
    canal: DiscreteFilter,
    scaling: Scaling,
    guard: SampleGuard,
    implausible: bool,
    inputs: [f64; 2],
    theta: f64,
}

impl ReferenceGenerator {
    /// Build the two filters at sample time `dt`, with the default plausibility bounds.
    pub fn new(models: &VestibularModels, scaling: Scaling, dt: f64) -> Result<Self, CueingError> {
        Ok(Self {
            otolith: models.otolith.state_space().discretize(dt)?.filter()?,
            canal: models.canal.state_space().discretize(dt)?.filter()?,
            scaling,
            guard: SampleGuard::new(Plausibility::default()),
            implausible: false,
            inputs: [0.0; 2],
            theta: 0.0,
        })
    }

    /// The same with other plausibility bounds.
    pub fn with_plausibility(mut self, bounds: Plausibility) -> Self {
        self.guard = SampleGuard::new(bounds);
        self
    }

    /// Whether the last sample was implausible (clipped or held by the guard).
    pub fn last_implausible(&self) -> bool {
        self.implausible
    }

    /// The otolith and canal filter states `ξ_k` (before the next sample is consumed).
    pub fn filter_states(&self) -> (&[f64], &[f64]) {
        (self.otolith.state(), self.canal.state())
    }

    /// The scaled filter inputs `[s_t·(a_x + gθ), s_r·ω]` of the last sample (after the guard).
    pub fn last_inputs(&self) -> [f64; 2] {
        self.inputs
    }

    /// The vehicle pitch `θ^veh` of the last sample after the guard (0 when not recorded).
    pub fn last_theta(&self) -> f64 {
        self.theta
    }

    /// The reference one sample ahead if the last sample is held, `[f̂_ref, ω̂_ref]` at
    /// `t_{k+1}` for the vehicle inputs of sample `k` (after [`ReferenceGenerator::step`] of
    /// sample `k`; what the `decay-next` predictor starts from, [`crate::ReferenceMode`]).
    pub fn next_held(&self) -> [f64; 2] {
        [
            self.otolith.output(self.inputs[0]),
            self.canal.output(self.inputs[1]),
        ]
    }

    /// The reference `[f̂_ref, ω̂_ref]` at this sample; advances the filters. A non-finite sample
    /// is an error and leaves the state untouched.
    pub fn step(&mut self, sample: &ChannelSample) -> Result<[f64; 2], CueingError> {
        sample.validate()?;
        let mut guard = self.guard;
        let (sample, implausible) = guard.guard(sample);
        let f = self.scaling.translational * sample.specific_force();
        let w = self.scaling.rotational * sample.w;
        // Both inputs are finite and bounded by the guard (its bounds are capped, see
        // `Plausibility::validate`) and the models are stable, so neither filter can overflow.
        let f_hat = self.otolith.step(f)?;
        let w_hat = self.canal.step(w)?;
        self.guard = guard;
        self.implausible = implausible;
        self.inputs = [f, w];
        self.theta = sample.tilt.unwrap_or(0.0);
        Ok([f_hat, w_hat])
    }

    /// Reset both filters to rest.
    pub fn reset(&mut self) {
        self.otolith.reset();
        self.canal.reset();
        self.guard.reset();
        self.implausible = false;
        self.inputs = [0.0; 2];
        self.theta = 0.0;
    }
}

/// The whole reference of a scenario: `(f̂_ref, ω̂_ref)`, one value per sample (default
/// plausibility bounds).
pub fn reference_sequence(
    scenario: &ChannelDrive,
    models: &VestibularModels,
    scaling: Scaling,
) -> Result<(Vec<f64>, Vec<f64>), CueingError> {
    reference_sequence_with(scenario, models, scaling, Plausibility::default())
}

/// [`reference_sequence`] with other plausibility bounds.
pub fn reference_sequence_with(
    scenario: &ChannelDrive,
    models: &VestibularModels,
    scaling: Scaling,
    bounds: Plausibility,
) -> Result<(Vec<f64>, Vec<f64>), CueingError> {
    let mut generator =
        ReferenceGenerator::new(models, scaling, scenario.dt())?.with_plausibility(bounds);
    let mut f = Vec::with_capacity(scenario.len());
    let mut w = Vec::with_capacity(scenario.len());
    for s in scenario.samples() {
        let [a, b] = generator.step(&s)?;
        f.push(a);
        w.push(b);
    }
    Ok((f, w))
}

/// The MPC's extra specific-force target for the vehicle pitch it renders at the rotational
/// scale: `Otolith{ (s_r − s_t)·g_c·HP_τ(θ^veh) }`, with `HP_τ(θ) = θ − LP_τ(θ)` the complement of
/// the exact first-order low-pass of time constant `τ` (`τ = ∞`: the whole pitch). Added to the
/// specific-force reference the MPC tracks (never to the one the metrics judge by), it stops the
/// MPC from fighting the gravity component of a faithfully rendered pitch (road bumps) that the
/// `s_t`-scaled reference does not contain, while slow pitch (grades) stays at `s_t`.
#[derive(Clone, Debug)]
pub struct PitchTarget {
    alpha: f64,
    lp: f64,
    gain: f64,
    otolith: DiscreteFilter,
    input: f64,
}

impl PitchTarget {
    /// The target for time constant `tau` (s, > 0, may be infinite) at sample time `dt`.
    pub fn new(
        models: &VestibularModels,
        scaling: Scaling,
        tau: f64,
        dt: f64,
    ) -> Result<Self, CueingError> {
        Ok(Self {
            alpha: (-dt / tau).exp(),
            lp: 0.0,
            gain: (scaling.rotational - scaling.translational) * models.tilt_gain,
            otolith: models.otolith.state_space().discretize(dt)?.filter()?,
            input: 0.0,
        })
    }

    /// The extra target at this sample for the guarded vehicle pitch `theta`; advances.
    pub fn step(&mut self, theta: f64) -> Result<f64, CueingError> {
        let lp = self.alpha * self.lp + (1.0 - self.alpha) * theta;
        let u = self.gain * (theta - lp);
        let y = self.otolith.step(u)?;
        self.lp = lp;
        self.input = u;
        Ok(y)
    }

    /// The extra target one sample ahead with the last sample held.
    pub fn next_held(&self) -> f64 {
        self.otolith.output(self.input)
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        self.lp = 0.0;
        self.input = 0.0;
        self.otolith.reset();
    }
}
