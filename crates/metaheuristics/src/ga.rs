//! A genetic algorithm configured like MATLAB's `ga` (paper section III.B, Table II).
//!
//! See the [crate documentation](crate) for the operators.

use crate::Error;
use crate::runner::{Algorithm, Context, check, check_population, finite_mean};
use rand::seq::SliceRandom;
use rand::{Rng, RngExt};

/// Which variation operators the GA uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GaOperators {
    /// [`GaOperators::MixedInteger`] if any variable is an integer, else
    /// [`GaOperators::Continuous`] (what MATLAB does when `IntCon` is given).
    Auto,
    /// Scattered crossover and adaptive-feasible mutation (MATLAB's defaults for linearly
    /// constrained problems, and the paper's Table II); integer variables are rounded to the
    /// nearest integer after each operator.
    Continuous,
    /// MI-LXPM (Deep et al. 2009), MATLAB's mixed-integer `ga`: Laplace crossover
    /// (location `a = 0`, scale `b`), power mutation (exponent `p`) and truncation of integer
    /// variables (round down or up with probability ½).
    MixedInteger {
        /// Laplace scale for continuous variables (Deep et al.: 0.15).
        laplace_b_real: f64,
        /// Laplace scale for integer variables (Deep et al.: 0.35).
        laplace_b_integer: f64,
        /// Power-mutation exponent for continuous variables (Deep et al.: 10).
        power_p_real: f64,
        /// Power-mutation exponent for integer variables (Deep et al.: 4).
        power_p_integer: f64,
    },
}

impl GaOperators {
    /// MI-LXPM with the parameters of Deep et al. (2009).
    pub const MI_LXPM: Self = Self::MixedInteger {
        laplace_b_real: 0.15,
        laplace_b_integer: 0.35,
        power_p_real: 10.0,
        power_p_integer: 4.0,
    };
}

/// The genetic algorithm.
///
/// `Ga::new(pop)`: stochastic-uniform selection on rank-scaled fitness, `ceil(0.05·pop)`
/// elites, crossover fraction 0.8, [`GaOperators::Auto`]. [`Ga::paper`] is Table II
/// (population 100, scattered crossover and adaptive-feasible mutation); use it with
/// `Runner::max_iterations(45)` and `Runner::stall(Stall::default())`.
#[derive(Debug, Clone)]
pub struct Ga {
    population: usize,
    elite_count: Option<usize>,
    crossover_fraction: f64,
    operators: GaOperators,
    // State.
    resolved: GaOperators,
    pop: Vec<f64>,
    scores: Vec<f64>,
    next: Vec<f64>,
    next_scores: Vec<f64>,
    order: Vec<usize>,
    expectation: Vec<f64>,
    parents: Vec<usize>,
    direction: Vec<f64>,
    perm: Vec<usize>,
    scratch: Vec<f64>,
    step_size: f64,
    best_history: Vec<f64>,
}

impl Ga {
    /// A GA with `population` individuals and MATLAB's defaults.
    pub fn new(population: usize) -> Self {
        Self {
            population,
            elite_count: None,
            crossover_fraction: 0.8,
            operators: GaOperators::Auto,
            resolved: GaOperators::Continuous,
            pop: Vec::new(),
            scores: Vec::new(),
            next: Vec::new(),
            next_scores: Vec::new(),
            order: Vec::new(),
            expectation: Vec::new(),
            parents: Vec::new(),
            direction: Vec::new(),
            perm: Vec::new(),
            scratch: Vec::new(),
            step_size: 1.0,
            best_history: Vec::new(),
        }
    }

    /// The paper's Table II: population 100, crossover fraction 0.8, scattered crossover,
    /// adaptive-feasible mutation.
    pub fn paper() -> Self {
        Self::new(100).operators(GaOperators::Continuous)
    }

    /// Number of elites copied unchanged (default `ceil(0.05·pop)`).
    pub fn elite_count(mut self, n: usize) -> Self {
        self.elite_count = Some(n);
        self
    }
    /// Fraction of the non-elite children made by crossover (default 0.8).
    pub fn crossover_fraction(mut self, f: f64) -> Self {
        self.crossover_fraction = f;
        self
    }
    /// Variation operators (default [`GaOperators::Auto`]).
    pub fn operators(mut self, operators: GaOperators) -> Self {
        self.operators = operators;
        self
    }

    fn elites(&self) -> usize {
        self.elite_count
            .unwrap_or_else(|| (0.05 * self.population as f64).ceil() as usize)
    }

    /// MATLAB `fitscalingrank`: expectation `1/√rank`, scaled to sum to the number of parents.
    /// Rejected individuals get expectation 0 (unless all are rejected).
    fn rank_scaling(&mut self, n_parents: usize) {
        let n = self.population;
        let scores = &self.scores;
        self.order.clear();
        self.order.extend(0..n);
        self.order
            .sort_by(|&i, &j| scores[i].total_cmp(&scores[j]).then(i.cmp(&j)));
        self.expectation.clear();
        self.expectation.resize(n, 0.0);
        let mut sum = 0.0;
        for (r, &i) in self.order.iter().enumerate() {
            if scores[i].is_finite() {
                let e = 1.0 / ((r + 1) as f64).sqrt();
                self.expectation[i] = e;
                sum += e;
            }
        }
        if sum == 0.0 {
            self.expectation.iter_mut().for_each(|e| *e = 1.0);
            sum = n as f64;
        }
        let scale = n_parents as f64 / sum;
        self.expectation.iter_mut().for_each(|e| *e *= scale);
    }

    /// MATLAB `selectionstochunif`: one spin of a wheel with `n_parents` equally spaced
    /// pointers over the cumulative expectation.
    fn stochastic_uniform<R: Rng + ?Sized>(&mut self, n_parents: usize, rng: &mut R) {
        self.parents.clear();
        if n_parents == 0 {
            return;
        }
        let total: f64 = self.expectation.iter().sum();
        let step = total / n_parents as f64;
        let mut position = rng.random::<f64>() * step;
        let mut lowest = 0;
        let mut cumulative = self.expectation[0];
        for _ in 0..n_parents {
            while position >= cumulative && lowest + 1 < self.population {
                lowest += 1;
                cumulative += self.expectation[lowest];
            }
            self.parents.push(lowest);
            position += step;
        }
    }

    /// Adaptive-feasible mutation of `x` into `child` (see the crate docs).
    fn adaptive_feasible(&mut self, ctx: &mut Context<'_>, x_index: usize, child_row: usize) {
        let d = ctx.space.dimension();
        let rng = &mut ctx.rng;
        let delta = self.step_size;
        // One random column of a MADS-style random lower-triangular positive basis [B, −B].
        let m = (1.0 / delta.sqrt()).round().max(1.0);
        self.perm.clear();
        self.perm.extend(0..d);
        self.perm.shuffle(rng);
        let pivot = rng.random_range(0..d);
        let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
        self.direction.iter_mut().for_each(|v| *v = 0.0);
        self.direction[self.perm[pivot]] = sign * m;
        for r in pivot + 1..d {
            // integers strictly inside (−m, m)
            let k = m as i64 - 1;
            let v = if k > 0 {
                rng.random_range(-k..=k) as f64
            } else {
                0.0
            };
            self.direction[self.perm[r]] = sign * v;
        }
        let (lo, up) = (ctx.space.lower(), ctx.space.upper());
        let x = &self.pop[x_index * d..(x_index + 1) * d];
        let child = &mut self.next[child_row * d..(child_row + 1) * d];
        for i in 0..d {
            self.direction[i] *= delta * (up[i] - lo[i]);
        }
        // Near active constraints, half of the steps follow the tangent cone instead.
        if ctx.space.has_constraints() && rng.random::<bool>() {
            ctx.space.project_tangent(x, &mut self.direction);
        }
        for i in 0..d {
            child[i] = x[i] + self.direction[i];
        }
        ctx.space.round_integers(child);
        ctx.repair(child, x, &mut self.scratch);
    }
}

impl Algorithm for Ga {
    fn name(&self) -> &'static str {
        "GA"
    }

    fn population_size(&self) -> usize {
        self.population
    }

    fn initialise(&mut self, ctx: &mut Context<'_>) -> Result<(), Error> {
        let n = self.population;
        check_population("GA", n, 2)?;
        let e = self.elites();
        check(
            "elite_count",
            e as f64,
            e < n,
            "smaller than the population",
        )?;
        let f = self.crossover_fraction;
        check(
            "crossover_fraction",
            f,
            (0.0..=1.0).contains(&f),
            "in [0, 1]",
        )?;
        self.resolved = match self.operators {
            GaOperators::Auto if ctx.space.any_integer() => GaOperators::MI_LXPM,
            GaOperators::Auto => GaOperators::Continuous,
            other => other,
        };
        if let GaOperators::MixedInteger {
            laplace_b_real,
            laplace_b_integer,
            power_p_real,
            power_p_integer,
        } = self.resolved
        {
            for (name, v) in [
                ("laplace_b_real", laplace_b_real),
                ("laplace_b_integer", laplace_b_integer),
                ("power_p_real", power_p_real),
                ("power_p_integer", power_p_integer),
            ] {
                check(name, v, v.is_finite() && v > 0.0, "finite and > 0")?;
            }
        }
        let d = ctx.space.dimension();
        self.pop = vec![0.0; n * d];
        self.scores = vec![0.0; n];
        self.next = vec![0.0; n * d];
        self.next_scores = vec![0.0; n];
        self.direction = vec![0.0; d];
        self.scratch = vec![0.0; d];
        self.order = Vec::with_capacity(n);
        self.expectation = Vec::with_capacity(n);
        self.parents = Vec::with_capacity(2 * n);
        self.perm = Vec::with_capacity(d);
        self.best_history = Vec::with_capacity(ctx.planned_iterations.min(100_000) + 1);
        self.step_size = 1.0;
        ctx.sample_population(&mut self.pop)?;
        ctx.evaluator.evaluate_batch(&self.pop, &mut self.scores)?;
        self.best_history
            .push(self.scores.iter().copied().fold(f64::INFINITY, f64::min));
        Ok(())
    }

    fn iterate(&mut self, ctx: &mut Context<'_>) -> Result<(), Error> {
        let n = self.population;
        let d = ctx.space.dimension();
        let n_elite = self.elites();
        let n_xover = (self.crossover_fraction * (n - n_elite) as f64).round() as usize;
        let n_mut = n - n_elite - n_xover;
        let n_parents = 2 * n_xover + n_mut;

        // Adaptive-feasible step size: ×4 after an improving generation, ÷4 otherwise.
        let h = &self.best_history;
        if h.len() >= 2 {
            self.step_size = if h[h.len() - 1] < h[h.len() - 2] {
                (self.step_size * 4.0).min(1.0)
            } else {
                (self.step_size / 4.0).max(f64::EPSILON.sqrt())
            };
        }

        self.rank_scaling(n_parents);
        self.stochastic_uniform(n_parents, &mut ctx.rng);
        self.parents.shuffle(&mut ctx.rng);

        // Elites.
        for r in 0..n_elite {
            let i = self.order[r];
            self.next[r * d..(r + 1) * d].copy_from_slice(&self.pop[i * d..(i + 1) * d]);
            self.next_scores[r] = self.scores[i];
        }
        // Crossover children.
        for k in 0..n_xover {
            self.crossover_child(ctx, k, n_elite);
        }
        // Mutation children.
        for k in 0..n_mut {
            self.mutation_child(ctx, k, n_elite, n_xover);
        }
        ctx.evaluator
            .evaluate_batch(&self.next[n_elite * d..], &mut self.next_scores[n_elite..])?;
        std::mem::swap(&mut self.pop, &mut self.next);
        std::mem::swap(&mut self.scores, &mut self.next_scores);
        self.best_history
            .push(self.scores.iter().copied().fold(f64::INFINITY, f64::min));
        Ok(())
    }

    fn mean_fitness(&self) -> f64 {
        finite_mean(&self.scores)
    }
}

impl Ga {
    /// The current adaptive-feasible step size (1 at the start).
    pub fn step_size(&self) -> f64 {
        self.step_size
    }
    /// The current population (row-major `pop × d`) and its scores.
    pub fn population(&self) -> (&[f64], &[f64]) {
        (&self.pop, &self.scores)
    }

    /// Crossover child `k` (row `n_elite + k` of `next`) of the parents `2k`, `2k + 1`:
    /// Laplace crossover (mixed-integer operators) or uniform crossover, then repaired.
    fn crossover_child(&mut self, ctx: &mut Context<'_>, k: usize, n_elite: usize) {
        let d = ctx.space.dimension();
        let (p1, p2) = (self.parents[2 * k], self.parents[2 * k + 1]);
        let row = n_elite + k;
        let (x1, x2) = (
            &self.pop[p1 * d..(p1 + 1) * d],
            &self.pop[p2 * d..(p2 + 1) * d],
        );
        let child = &mut self.next[row * d..(row + 1) * d];
        match self.resolved {
            GaOperators::MixedInteger {
                laplace_b_real,
                laplace_b_integer,
                ..
            } => {
                for m in 0..d {
                    let b = if ctx.space.is_integer(m) {
                        laplace_b_integer
                    } else {
                        laplace_b_real
                    };
                    let u: f64 = ctx.rng.random();
                    let u = u.max(f64::MIN_POSITIVE);
                    let beta = if u <= 0.5 { -b * u.ln() } else { b * u.ln() };
                    child[m] = x1[m] + beta * (x1[m] - x2[m]).abs();
                }
                ctx.space.clamp(child);
                ctx.space.truncate_integers(child, &mut ctx.rng);
            }
            _ => {
                for m in 0..d {
                    child[m] = if ctx.rng.random::<bool>() {
                        x1[m]
                    } else {
                        x2[m]
                    };
                }
                ctx.space.round_integers(child);
            }
        }
        ctx.repair(child, x1, &mut self.scratch);
    }

    /// Mutation child `k` (row `n_elite + n_xover + k` of `next`) of parent `2 n_xover + k`:
    /// power mutation (mixed-integer operators) or the adaptive-feasible one.
    fn mutation_child(&mut self, ctx: &mut Context<'_>, k: usize, n_elite: usize, n_xover: usize) {
        let d = ctx.space.dimension();
        let p = self.parents[2 * n_xover + k];
        let row = n_elite + n_xover + k;
        match self.resolved {
            GaOperators::MixedInteger {
                power_p_real,
                power_p_integer,
                ..
            } => {
                let (lo, up) = (ctx.space.lower(), ctx.space.upper());
                let x = &self.pop[p * d..(p + 1) * d];
                let child = &mut self.next[row * d..(row + 1) * d];
                for m in 0..d {
                    let pw = if ctx.space.is_integer(m) {
                        power_p_integer
                    } else {
                        power_p_real
                    };
                    let s = ctx.rng.random::<f64>().powf(pw);
                    let r: f64 = ctx.rng.random();
                    let t = if up[m] > x[m] {
                        (x[m] - lo[m]) / (up[m] - x[m])
                    } else {
                        f64::INFINITY
                    };
                    child[m] = if t < r {
                        x[m] - s * (x[m] - lo[m])
                    } else {
                        x[m] + s * (up[m] - x[m])
                    };
                }
                ctx.space.clamp(child);
                ctx.space.truncate_integers(child, &mut ctx.rng);
                ctx.repair(child, x, &mut self.scratch);
            }
            _ => self.adaptive_feasible(ctx, p, row),
        }
    }
}
