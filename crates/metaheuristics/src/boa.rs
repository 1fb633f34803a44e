//! The butterfly optimisation algorithm (Arora & Singh 2019; paper eq. 19–20).
//!
//! See the [crate documentation](crate) for the update rules.

use crate::Error;
use crate::runner::{Algorithm, Context, check, check_population, finite_mean};
use rand::RngExt;

/// The power exponent `a` of the fragrance `f = c·|I|^a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PowerExponent {
    /// A constant `a` (the author's reference code: 0.1).
    Fixed(f64),
    /// `a` rising linearly from `start` (first iteration) to `end` (last planned iteration);
    /// the paper's `a ∈ [0.1, 0.3]`.
    Linear {
        /// Value at the first iteration.
        start: f64,
        /// Value at the last planned iteration.
        end: f64,
    },
}

impl PowerExponent {
    /// The exponent at iteration `t` (0-based) of `planned` iterations.
    pub fn at(&self, t: usize, planned: usize) -> f64 {
        match *self {
            Self::Fixed(a) => a,
            Self::Linear { start, end } => {
                let s = if planned > 1 {
                    (t as f64 / (planned - 1) as f64).min(1.0)
                } else {
                    0.0
                };
                start + (end - start) * s
            }
        }
    }
}

/// How the butterflies of one iteration are updated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoaSchedule {
    /// Butterflies are moved and evaluated one after another, each seeing the positions and the
    /// global best already updated by the previous ones: exactly the author's reference code.
    /// Evaluations are serial.
    Sequential,
    /// All trial positions of an iteration are built from the positions and the global best at
    /// the start of the iteration, evaluated as one parallel batch, then accepted in butterfly
    /// order (greedy `≤`). Same random draws, same rules; the default, because the cueing
    /// fitness is expensive.
    Synchronous,
}

/// The butterfly optimisation algorithm.
///
/// `Boa::default()` is the author's reference code (`n = 30`, `c0 = 0.01`, `a = 0.1`,
/// `p = 0.8`) with the [`BoaSchedule::Synchronous`] schedule; [`Boa::paper`] is the paper's
/// setting (`p = 0.5`, `a` rising from 0.1 to 0.3).
#[derive(Debug, Clone)]
pub struct Boa {
    population: usize,
    sensory_modality: f64,
    power_exponent: PowerExponent,
    switch_probability: f64,
    schedule: BoaSchedule,
    // State.
    c: f64,
    pos: Vec<f64>,
    fit: Vec<f64>,
    trial: Vec<f64>,
    trial_fit: Vec<f64>,
    best: Vec<f64>,
    best_fit: f64,
    scratch: Vec<f64>,
}

impl Default for Boa {
    fn default() -> Self {
        Self::new(30)
    }
}

impl Boa {
    /// The author's reference parameters with `population` butterflies.
    pub fn new(population: usize) -> Self {
        Self {
            population,
            sensory_modality: 0.01,
            power_exponent: PowerExponent::Fixed(0.1),
            switch_probability: 0.8,
            schedule: BoaSchedule::Synchronous,
            c: 0.01,
            pos: Vec::new(),
            fit: Vec::new(),
            trial: Vec::new(),
            trial_fit: Vec::new(),
            best: Vec::new(),
            best_fit: f64::INFINITY,
            scratch: Vec::new(),
        }
    }

    /// The paper's setting (section III.C): `c = 0.01`, `a` from 0.1 to 0.3, `p = 0.5`.
    pub fn paper(population: usize) -> Self {
        Self::new(population)
            .switch_probability(0.5)
            .power_exponent(PowerExponent::Linear {
                start: 0.1,
                end: 0.3,
            })
    }

    /// Initial sensory modality `c0` (default 0.01).
    pub fn sensory_modality(mut self, c0: f64) -> Self {
        self.sensory_modality = c0;
        self
    }
    /// Power exponent `a` (default fixed 0.1).
    pub fn power_exponent(mut self, a: PowerExponent) -> Self {
        self.power_exponent = a;
        self
    }
    /// Switch probability `p` between the global and the local move (default 0.8).
    pub fn switch_probability(mut self, p: f64) -> Self {
        self.switch_probability = p;
        self
    }
    /// Update schedule (default [`BoaSchedule::Synchronous`]).
    pub fn schedule(mut self, schedule: BoaSchedule) -> Self {
        self.schedule = schedule;
        self
    }

    /// The current sensory modality `c`.
    pub fn current_sensory_modality(&self) -> f64 {
        self.c
    }

    /// Fragrance `c·|I|^a` of butterfly `i` from the fitness at its last trial position; a
    /// rejected trial uses the worst accepted fitness of the population (or `I = 1` if none).
    fn fragrance(&self, i: usize, a: f64) -> f64 {
        let mut intensity = self.trial_fit[i];
        if !intensity.is_finite() {
            intensity = self
                .fit
                .iter()
                .copied()
                .filter(|f| f.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            if !intensity.is_finite() {
                intensity = 1.0;
            }
        }
        self.c * intensity.abs().powf(a)
    }

    /// Builds the trial position of butterfly `i` into `self.trial` (eq. 19 or 20, clamp,
    /// integer rounding, repair of the linear and cheap constraints towards its current position).
    fn build_trial(&mut self, ctx: &mut Context<'_>, i: usize, a: f64) {
        let d = ctx.space.dimension();
        let n = self.population;
        let frag = self.fragrance(i, a);
        let rng = &mut ctx.rng;
        let (xs, trial) = (&self.pos, &mut self.trial[i * d..(i + 1) * d]);
        let x = &xs[i * d..(i + 1) * d];
        if rng.random::<f64>() < self.switch_probability {
            // Global move, eq. (19): x + (r1·r2·g* − x)·f.
            let r = rng.random::<f64>() * rng.random::<f64>();
            for m in 0..d {
                trial[m] = x[m] + (r * self.best[m] - x[m]) * frag;
            }
        } else {
            // Local move, eq. (20): x + (ε²·x_j − x_k)·f with j ≠ k.
            let eps = rng.random::<f64>();
            let j = rng.random_range(0..n);
            let mut k = rng.random_range(0..n - 1);
            if k >= j {
                k += 1;
            }
            let (xj, xk) = (&xs[j * d..(j + 1) * d], &xs[k * d..(k + 1) * d]);
            for m in 0..d {
                trial[m] = x[m] + (eps * eps * xj[m] - xk[m]) * frag;
            }
        }
        ctx.space.clamp(trial);
        ctx.space.round_integers(trial);
        ctx.repair(trial, x, &mut self.scratch);
    }

    /// Greedy replacement (`≤`) of butterfly `i` and of the global best.
    fn accept(&mut self, i: usize, d: usize) {
        let f = self.trial_fit[i];
        let t = &self.trial[i * d..(i + 1) * d];
        if f <= self.fit[i] {
            self.pos[i * d..(i + 1) * d].copy_from_slice(t);
            self.fit[i] = f;
        }
        if f.is_finite() && f <= self.best_fit {
            self.best.copy_from_slice(t);
            self.best_fit = f;
        }
    }
}

impl Algorithm for Boa {
    fn name(&self) -> &'static str {
        "BOA"
    }

    fn population_size(&self) -> usize {
        self.population
    }

    fn initialise(&mut self, ctx: &mut Context<'_>) -> Result<(), Error> {
        let n = self.population;
        check_population("BOA", n, 2)?;
        let p = self.switch_probability;
        check(
            "switch_probability",
            p,
            (0.0..=1.0).contains(&p),
            "in [0, 1]",
        )?;
        let c0 = self.sensory_modality;
        check(
            "sensory_modality",
            c0,
            c0.is_finite() && c0 > 0.0,
            "finite and > 0",
        )?;
        let (a0, a1) = match self.power_exponent {
            PowerExponent::Fixed(a) => (a, a),
            PowerExponent::Linear { start, end } => (start, end),
        };
        for a in [a0, a1] {
            check(
                "power_exponent",
                a,
                a.is_finite() && a >= 0.0,
                "finite and ≥ 0",
            )?;
        }
        let d = ctx.space.dimension();
        self.c = c0;
        self.pos = vec![0.0; n * d];
        self.fit = vec![0.0; n];
        self.scratch = vec![0.0; d];
        ctx.sample_population(&mut self.pos)?;
        ctx.evaluator.evaluate_batch(&self.pos, &mut self.fit)?;
        self.trial = self.pos.clone();
        self.trial_fit = self.fit.clone();
        // [fmin, I] = min(Fitness): the first minimum.
        let mut ib = 0;
        for i in 1..n {
            if self.fit[i] < self.fit[ib] {
                ib = i;
            }
        }
        self.best = self.pos[ib * d..(ib + 1) * d].to_vec();
        self.best_fit = if self.fit[ib].is_finite() {
            self.fit[ib]
        } else {
            f64::INFINITY
        };
        Ok(())
    }

    fn iterate(&mut self, ctx: &mut Context<'_>) -> Result<(), Error> {
        let n = self.population;
        let d = ctx.space.dimension();
        let a = self
            .power_exponent
            .at(ctx.iteration, ctx.planned_iterations);
        match self.schedule {
            BoaSchedule::Sequential => {
                for i in 0..n {
                    self.build_trial(ctx, i, a);
                    ctx.evaluator.evaluate_batch(
                        &self.trial[i * d..(i + 1) * d],
                        &mut self.trial_fit[i..i + 1],
                    )?;
                    self.accept(i, d);
                }
            }
            BoaSchedule::Synchronous => {
                for i in 0..n {
                    self.build_trial(ctx, i, a);
                }
                ctx.evaluator
                    .evaluate_batch(&self.trial, &mut self.trial_fit)?;
                for i in 0..n {
                    self.accept(i, d);
                }
            }
        }
        // Sensory modality update of the reference code: c ← c + 0.025/(c·T).
        self.c += 0.025 / (self.c * ctx.planned_iterations as f64);
        Ok(())
    }

    fn mean_fitness(&self) -> f64 {
        finite_mean(&self.fit)
    }
}
