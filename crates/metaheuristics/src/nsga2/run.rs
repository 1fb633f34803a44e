//! One NSGA-II run: the population, its evaluation, variation and survival.

use super::hypervolume::{hypervolume_2d_sorted, hypervolume_unchecked};
use super::*;

/// Validated settings.
pub(super) struct Settings {
    pub(super) n: usize,
    pub(super) m: usize,
    pub(super) pc: f64,
    pub(super) eta_c: f64,
    pub(super) pm: f64,
    pub(super) eta_m: f64,
    pub(super) reference: Option<Vec<f64>>,
}

/// The state of one run. Rows `0..N` hold the parents, rows `N..2N` the children.
pub(super) struct Run<'a, P: MultiObjectiveProblem + ?Sized> {
    pub(super) space: &'a SearchSpace,
    pub(super) problem: &'a P,
    pub(super) s: Settings,
    pub(super) d: usize,
    pub(super) m: usize,
    pub(super) rng: Rng,
    pub(super) generation: usize,
    pub(super) evaluations: usize,
    pub(super) rejections: usize,
    pub(super) last_reason: String,
    /// Decision vectors, `2N × d`.
    pub(super) x: Vec<f64>,
    /// Objectives, `2N × M` (`+∞` for rejected rows).
    pub(super) f: Vec<f64>,
    /// Constraint violation, `2N` (0: accepted).
    pub(super) v: Vec<f64>,
    pub(super) rank: Vec<usize>,
    pub(super) crowd: Vec<f64>,
    pub(super) tiebreak: Vec<u64>,
    pub(super) sorter: Sorter,
    pub(super) results: Vec<Result<(), Rejection>>,
    pub(super) chosen: Vec<usize>,
    // Gather buffers for survival (N rows).
    pub(super) gx: Vec<f64>,
    pub(super) gf: Vec<f64>,
    pub(super) gv: Vec<f64>,
    pub(super) grank: Vec<usize>,
    pub(super) gcrowd: Vec<f64>,
    // Children scratch.
    pub(super) c1: Vec<f64>,
    pub(super) c2: Vec<f64>,
    pub(super) scratch: Vec<f64>,
    /// The current front (row indices into `0..N`), distinct, sorted.
    pub(super) front: Vec<usize>,
    pub(super) front_objectives: Vec<f64>,
}

impl<'a, P: MultiObjectiveProblem + ?Sized> Run<'a, P> {
    pub(super) fn new(space: &'a SearchSpace, problem: &'a P, s: Settings, seed: u64) -> Self {
        let (n, m, d) = (s.n, s.m, space.dimension());
        Self {
            space,
            problem,
            d,
            m,
            rng: Rng::seed_from_u64(seed),
            generation: 0,
            evaluations: 0,
            rejections: 0,
            last_reason: String::new(),
            x: vec![0.0; 2 * n * d],
            f: vec![0.0; 2 * n * m],
            v: vec![0.0; 2 * n],
            rank: vec![0; 2 * n],
            crowd: vec![0.0; 2 * n],
            tiebreak: vec![0; 2 * n],
            sorter: Sorter::default(),
            results: Vec::with_capacity(n),
            chosen: Vec::with_capacity(n),
            gx: vec![0.0; n * d],
            gf: vec![0.0; n * m],
            gv: vec![0.0; n],
            grank: vec![0; n],
            gcrowd: vec![0.0; n],
            c1: vec![0.0; d],
            c2: vec![0.0; d],
            scratch: vec![0.0; d],
            front: Vec::with_capacity(n),
            front_objectives: Vec::with_capacity(n * m),
            s,
        }
    }

    pub(super) fn initialise(&mut self) -> Result<(), Error> {
        let (n, d) = (self.s.n, self.d);
        let problem = self.problem;
        self.space
            .sample_population_with(&mut self.rng, &mut self.x[..n * d], &|y: &[f64]| {
                problem.cheap_feasible(y)
            })
            .map_err(|e| name_cheap_constraint(e, || problem.describe_cheap_constraints()))?;
        self.evaluate_rows(0, n)?;
        // Rank and crowding of P₀ for the first tournament.
        self.sorter
            .sort(&self.f[..n * self.m], &self.v[..n], self.m);
        for k in 0..self.sorter.front_count() {
            let front = self.sorter.front(k);
            for &i in front {
                self.rank[i] = k;
            }
            assign_crowding(
                &self.f,
                &self.v,
                self.m,
                front,
                &mut self.crowd,
                &mut self.chosen,
            );
        }
        self.update_front();
        Ok(())
    }

    /// Evaluates rows `from..to` in one parallel batch (order kept), then checks the results
    /// on the driver thread.
    pub(super) fn evaluate_rows(&mut self, from: usize, to: usize) -> Result<(), Error> {
        let (d, m) = (self.d, self.m);
        let problem = self.problem;
        let xs = &self.x[from * d..to * d];
        let fs = &mut self.f[from * m..to * m];
        xs.par_chunks(d)
            .zip(fs.par_chunks_mut(m))
            .map(|(x, f)| problem.evaluate(x, f))
            .collect_into_vec(&mut self.results);
        self.evaluations += to - from;
        for (k, result) in self.results.iter().enumerate() {
            let i = from + k;
            match result {
                Ok(()) => {
                    let row = &self.f[i * m..(i + 1) * m];
                    if let Some(&value) = row.iter().find(|v| !v.is_finite()) {
                        return Err(Error::NonFiniteFitness {
                            value,
                            point: self.x[i * d..(i + 1) * d].to_vec(),
                        });
                    }
                    self.v[i] = 0.0;
                }
                Err(rejection) => {
                    if rejection.violation.is_nan() || rejection.violation <= 0.0 {
                        return Err(Error::InvalidParameter {
                            name: "violation",
                            value: rejection.violation,
                            expected: "a rejection's violation must be > 0 (+∞: unknown degree)",
                        });
                    }
                    self.rejections += 1;
                    self.last_reason.clone_from(&rejection.reason);
                    self.v[i] = rejection.violation;
                    self.f[i * m..(i + 1) * m].fill(f64::INFINITY);
                }
            }
        }
        Ok(())
    }

    /// Binary tournament with the crowded-comparison operator over the parents `0..N`.
    pub(super) fn tournament(&mut self) -> usize {
        let n = self.s.n;
        let a = self.rng.random_range(0..n);
        let mut b = self.rng.random_range(0..n - 1);
        if b >= a {
            b += 1;
        }
        match self.rank[a].cmp(&self.rank[b]) {
            Ordering::Less => a,
            Ordering::Greater => b,
            Ordering::Equal => {
                if self.crowd[a] > self.crowd[b] {
                    a
                } else if self.crowd[b] > self.crowd[a] {
                    b
                } else if self.rng.random::<bool>() {
                    a
                } else {
                    b
                }
            }
        }
    }

    /// One generation: offspring, evaluation, survival.
    pub(super) fn step(&mut self) -> Result<(), Error> {
        let (n, d) = (self.s.n, self.d);
        let mut row = n;
        while row < 2 * n {
            let p1 = self.tournament();
            let p2 = self.tournament();
            self.make_children(p1, p2);
            self.x[row * d..(row + 1) * d].copy_from_slice(&self.c1);
            row += 1;
            if row < 2 * n {
                self.x[row * d..(row + 1) * d].copy_from_slice(&self.c2);
                row += 1;
            }
        }
        self.evaluate_rows(n, 2 * n)?;
        self.survive();
        self.update_front();
        Ok(())
    }

    /// SBX + polynomial mutation + rounding + repair of the parents `p1`, `p2` into `c1`, `c2`.
    pub(super) fn make_children(&mut self, p1: usize, p2: usize) {
        let d = self.d;
        let (lo, up) = (self.space.lower(), self.space.upper());
        let (x1, x2) = (&self.x[p1 * d..(p1 + 1) * d], &self.x[p2 * d..(p2 + 1) * d]);
        self.c1.copy_from_slice(x1);
        self.c2.copy_from_slice(x2);
        let rng = &mut self.rng;
        if rng.random::<f64>() < self.s.pc {
            let e1 = self.s.eta_c + 1.0;
            for i in 0..d {
                if rng.random::<f64>() >= 0.5 || (x1[i] - x2[i]).abs() <= SBX_EPS {
                    continue;
                }
                let (y1, y2) = if x1[i] < x2[i] {
                    (x1[i], x2[i])
                } else {
                    (x2[i], x1[i])
                };
                let (l, u) = (lo[i], up[i]);
                let r: f64 = rng.random();
                let spread = |beta: f64| {
                    let alpha = 2.0 - beta.powf(-e1);
                    if r <= 1.0 / alpha {
                        (r * alpha).powf(1.0 / e1)
                    } else {
                        (1.0 / (2.0 - r * alpha)).powf(1.0 / e1)
                    }
                };
                let bq1 = spread(1.0 + 2.0 * (y1 - l) / (y2 - y1));
                let bq2 = spread(1.0 + 2.0 * (u - y2) / (y2 - y1));
                let lower_child = (0.5 * ((y1 + y2) - bq1 * (y2 - y1))).clamp(l, u);
                let upper_child = (0.5 * ((y1 + y2) + bq2 * (y2 - y1))).clamp(l, u);
                if rng.random::<f64>() < 0.5 {
                    self.c1[i] = upper_child;
                    self.c2[i] = lower_child;
                } else {
                    self.c1[i] = lower_child;
                    self.c2[i] = upper_child;
                }
            }
        }
        for child in [&mut self.c1, &mut self.c2] {
            polynomial_mutation(child, lo, up, self.s.pm, self.s.eta_m, rng);
            self.space.round_integers(child);
        }
        let problem = self.problem;
        let cheap = |y: &[f64]| problem.cheap_feasible(y);
        self.space
            .repair_with(&mut self.c1, x1, &mut self.scratch, &cheap);
        self.space
            .repair_with(&mut self.c2, x2, &mut self.scratch, &cheap);
    }

    /// Elitist survival of `N` out of the `2N` rows into rows `0..N`, with ranks and crowding.
    pub(super) fn survive(&mut self) {
        let (n, d, m) = (self.s.n, self.d, self.m);
        self.sorter.sort(&self.f, &self.v, m);
        self.chosen.clear();
        for k in 0..self.sorter.front_count() {
            let front = self.sorter.front(k);
            for &i in front {
                self.rank[i] = k;
            }
            // `front` (the reported front) is rebuilt after survival: free as index scratch.
            assign_crowding(&self.f, &self.v, m, front, &mut self.crowd, &mut self.front);
            if self.chosen.len() + front.len() <= n {
                self.chosen.extend_from_slice(front);
                if self.chosen.len() == n {
                    break;
                }
            } else {
                // The front that does not fit: largest crowding first, ties at random.
                let start = self.chosen.len();
                self.chosen.extend_from_slice(front);
                for &i in &self.chosen[start..] {
                    self.tiebreak[i] = self.rng.random();
                }
                let (crowd, tiebreak) = (&self.crowd, &self.tiebreak);
                self.chosen[start..].sort_unstable_by(|&a, &b| {
                    crowd[b]
                        .total_cmp(&crowd[a])
                        .then(tiebreak[a].cmp(&tiebreak[b]))
                        .then(a.cmp(&b))
                });
                self.chosen.truncate(n);
                break;
            }
        }
        for (r, &i) in self.chosen.iter().enumerate() {
            self.gx[r * d..(r + 1) * d].copy_from_slice(&self.x[i * d..(i + 1) * d]);
            self.gf[r * m..(r + 1) * m].copy_from_slice(&self.f[i * m..(i + 1) * m]);
            self.gv[r] = self.v[i];
            self.grank[r] = self.rank[i];
            self.gcrowd[r] = self.crowd[i];
        }
        self.x[..n * d].copy_from_slice(&self.gx);
        self.f[..n * m].copy_from_slice(&self.gf);
        self.v[..n].copy_from_slice(&self.gv);
        self.rank[..n].copy_from_slice(&self.grank);
        self.crowd[..n].copy_from_slice(&self.gcrowd);
    }

    /// The accepted rank-0 parents, each decision vector once, sorted by objectives.
    pub(super) fn update_front(&mut self) {
        let (n, d, m) = (self.s.n, self.d, self.m);
        self.front.clear();
        self.front
            .extend((0..n).filter(|&i| self.rank[i] == 0 && self.v[i] == 0.0));
        let (x, f) = (&self.x, &self.f);
        self.front.sort_unstable_by(|&a, &b| {
            lexicographic(&f[a * m..(a + 1) * m], &f[b * m..(b + 1) * m])
                .then_with(|| lexicographic(&x[a * d..(a + 1) * d], &x[b * d..(b + 1) * d]))
                .then(a.cmp(&b))
        });
        self.front.dedup_by(|a, b| {
            x[*a * d..(*a + 1) * d]
                .iter()
                .zip(&x[*b * d..(*b + 1) * d])
                .all(|(p, q)| p.to_bits() == q.to_bits())
        });
        self.front_objectives.clear();
        for &i in &self.front {
            self.front_objectives
                .extend_from_slice(&f[i * m..(i + 1) * m]);
        }
    }

    /// The hypervolume of the current front w.r.t. the reference point (if one was given).
    fn front_hypervolume(&self) -> Option<f64> {
        self.s.reference.as_deref().map(|r| {
            if self.m == 2 {
                // The front is sorted by f₁ and mutually non-dominated: one sweep.
                hypervolume_2d_sorted(&self.front_objectives, r)
            } else {
                hypervolume_unchecked(&self.front_objectives, self.m, r)
            }
        })
    }
}

impl<P: MultiObjectiveProblem + ?Sized> Drive<MultiObjective> for Run<'_, P> {
    fn initialise(&mut self) -> Result<(), Error> {
        Run::initialise(self)
    }
    fn iterate(&mut self) -> Result<(), Error> {
        self.generation += 1;
        self.step()
    }
    fn counts(&self) -> Counts {
        Counts {
            iteration: self.generation,
            evaluations: self.evaluations,
            cache_hits: 0,
            rejections: self.rejections,
        }
    }
    fn info(&self) -> GenerationInfo<'_> {
        GenerationInfo {
            record: GenerationRecord {
                generation: self.generation,
                evaluations: self.evaluations,
                rejections: self.rejections,
                front_size: self.front.len(),
                hypervolume: self.front_hypervolume(),
            },
            front_objectives: &self.front_objectives,
        }
    }
    fn no_result(&self) -> Option<Error> {
        self.front.is_empty().then(|| Error::AllRejected {
            evaluations: self.evaluations,
            last_reason: self.last_reason.clone(),
        })
    }
}

/// Polynomial mutation (Deb's bounded form) of every variable with probability `pm`.
pub(super) fn polynomial_mutation(
    x: &mut [f64],
    lo: &[f64],
    up: &[f64],
    pm: f64,
    eta: f64,
    rng: &mut Rng,
) {
    let e1 = eta + 1.0;
    for i in 0..x.len() {
        if rng.random::<f64>() >= pm {
            continue;
        }
        let (l, u) = (lo[i], up[i]);
        if u <= l {
            continue;
        }
        let y = x[i];
        let (d1, d2) = ((y - l) / (u - l), (u - y) / (u - l));
        let r: f64 = rng.random();
        let dq = if r <= 0.5 {
            let val = 2.0 * r + (1.0 - 2.0 * r) * (1.0 - d1).powf(e1);
            val.powf(1.0 / e1) - 1.0
        } else {
            let val = 2.0 * (1.0 - r) + 2.0 * (r - 0.5) * (1.0 - d2).powf(e1);
            1.0 - val.powf(1.0 / e1)
        };
        x[i] = (y + dq * (u - l)).clamp(l, u);
    }
}
