//! The [`Evaluator`]: parallel, cached, counted evaluation of a population of a single-objective
//! [`Problem`].

use crate::Error;
use crate::cache::{Cached, EvalCache};
use crate::problem::{Evaluation, Problem};
use rayon::prelude::*;
use std::collections::HashMap;

/// Evaluates batches of points: in parallel with rayon (order kept), through the memo cache for
/// all-integer problems, counting objective calls, hits and rejections and tracking the best
/// accepted point.
pub struct Evaluator<'a> {
    problem: &'a dyn Problem,
    dimension: usize,
    cache: Option<&'a EvalCache>,
    evaluations: usize,
    cache_hits: usize,
    rejections: usize,
    pub(super) last_reason: String,
    best_point: Vec<f64>,
    best_fitness: f64,
    // Scratch reused between batches.
    results: Vec<Evaluation>,
    pending: Vec<usize>,
    duplicate_of: Vec<usize>,
    batch_keys: HashMap<Vec<i64>, usize>,
}

/// Marks "not a duplicate" in `duplicate_of`.
const NONE: usize = usize::MAX;

impl<'a> Evaluator<'a> {
    pub(super) fn new(
        problem: &'a dyn Problem,
        dimension: usize,
        cache: Option<&'a EvalCache>,
    ) -> Self {
        Self {
            problem,
            dimension,
            cache,
            evaluations: 0,
            cache_hits: 0,
            rejections: 0,
            last_reason: String::new(),
            best_point: vec![0.0; dimension],
            best_fitness: f64::INFINITY,
            results: Vec::new(),
            pending: Vec::new(),
            duplicate_of: Vec::new(),
            batch_keys: HashMap::new(),
        }
    }

    /// Evaluates the points stored row-major in `points` (`n × d`) into `fitness` (`n`).
    ///
    /// Rejected points get `+∞`. A rejected point never becomes the best.
    ///
    /// # Errors
    /// [`Error::NonFiniteFitness`] for the first (lowest-index) point whose objective value is
    /// NaN or infinite.
    pub fn evaluate_batch(&mut self, points: &[f64], fitness: &mut [f64]) -> Result<(), Error> {
        let d = self.dimension;
        let n = fitness.len();
        debug_assert_eq!(points.len(), n * d);
        let problem = self.problem;
        self.pending.clear();
        self.duplicate_of.clear();
        self.duplicate_of.resize(n, NONE);
        match self.cache {
            None => self.pending.extend(0..n),
            Some(cache) => {
                self.batch_keys.clear();
                let map = cache.lock();
                let mut hits = 0;
                for i in 0..n {
                    let key: Vec<i64> = points[i * d..(i + 1) * d]
                        .iter()
                        .map(|&v| v.round() as i64)
                        .collect();
                    if let Some(c) = map.get(&key) {
                        hits += 1;
                        fitness[i] = match c {
                            Cached::Fitness(f) => *f,
                            Cached::Rejected(_) => f64::INFINITY,
                        };
                    } else if let Some(&j) = self.batch_keys.get(&key) {
                        hits += 1;
                        self.duplicate_of[i] = j;
                    } else {
                        self.batch_keys.insert(key, i);
                        self.pending.push(i);
                    }
                }
                drop(map);
                self.cache_hits += hits;
                cache.add_hits(hits);
            }
        }
        // The only parallel part: pure objective calls, collected in order.
        if self.pending.len() == 1 {
            let i = self.pending[0];
            self.results.clear();
            self.results
                .push(problem.evaluate(&points[i * d..(i + 1) * d]));
        } else {
            self.pending
                .par_iter()
                .map(|&i| problem.evaluate(&points[i * d..(i + 1) * d]))
                .collect_into_vec(&mut self.results);
        }
        self.evaluations += self.pending.len();
        for (k, &i) in self.pending.iter().enumerate() {
            let x = &points[i * d..(i + 1) * d];
            let f = match &self.results[k] {
                Evaluation::Fitness(f) => {
                    if !f.is_finite() {
                        return Err(Error::NonFiniteFitness {
                            value: *f,
                            point: x.to_vec(),
                        });
                    }
                    *f
                }
                Evaluation::Rejected { reason } => {
                    self.rejections += 1;
                    self.last_reason.clone_from(reason);
                    f64::INFINITY
                }
            };
            fitness[i] = f;
            if let Some(cache) = self.cache {
                let key: Vec<i64> = x.iter().map(|&v| v.round() as i64).collect();
                let value = match &self.results[k] {
                    Evaluation::Fitness(f) => Cached::Fitness(*f),
                    Evaluation::Rejected { reason } => Cached::Rejected(reason.clone()),
                };
                cache.lock().insert(key, value);
            }
        }
        for i in 0..n {
            if self.duplicate_of[i] != NONE {
                fitness[i] = fitness[self.duplicate_of[i]];
            }
        }
        for i in 0..n {
            if fitness[i] < self.best_fitness {
                self.best_fitness = fitness[i];
                self.best_point.copy_from_slice(&points[i * d..(i + 1) * d]);
            }
        }
        Ok(())
    }

    /// Objective calls made so far in this run.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
    /// Cache hits so far in this run.
    pub fn cache_hits(&self) -> usize {
        self.cache_hits
    }
    /// Rejected objective calls so far in this run.
    pub fn rejections(&self) -> usize {
        self.rejections
    }
    /// Best accepted fitness so far (`+∞` if none).
    pub fn best_fitness(&self) -> f64 {
        self.best_fitness
    }
    /// Best accepted point so far (meaningless while [`Evaluator::best_fitness`] is `+∞`).
    pub fn best_point(&self) -> &[f64] {
        &self.best_point
    }
}
