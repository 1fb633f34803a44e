//! The small test plant shared by `parametric.rs` and `presolve.rs`.
#![allow(dead_code)] // each test crate uses part of it

use mca_mpc::{Bounds, Plant, Weights};
use rand::RngExt;

pub const DT: f64 = 0.05;

/// Position, velocity (double integrator of input 0) and a lagged tilt driven by input 1, with
/// feed-through on the tilt output.
pub fn plant() -> Plant {
    let a = faer::mat![[1.0, DT, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.9]];
    let b = faer::mat![[0.5 * DT * DT, 0.0], [DT, 0.0], [0.0, 0.1]];
    let c = faer::mat![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let d = faer::mat![[0.0, 0.0], [0.0, 0.0], [0.0, 0.5]];
    Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap()
}

pub fn weights() -> Weights {
    Weights {
        q: vec![10.0, 0.1, 1.0],
        s: vec![1e-3, 1e-3],
        r: vec![1e-2, 1e-2],
    }
}

pub fn bounds() -> Bounds {
    let mut b = Bounds::unbounded(2, 3);
    b.u_min = vec![-2.0, -1.0];
    b.u_max = vec![2.0, 1.0];
    b.du_min[1] = -0.2;
    b.du_max[1] = 0.2;
    b.y_min[0] = -0.5;
    b.y_max[0] = 0.5;
    b.y_min[1] = -0.4;
    b.y_max[1] = 0.4;
    b.y_max[2] = 0.3;
    b
}

/// A random stable plant with feed-through: `nx` states, `nu` inputs, `ny` outputs, `A` scaled to
/// spectral radius ≤ 0.95 (a Gershgorin bound), entries of `B`, `C`, `D` uniform in [−1, 1].
pub fn random_plant(rng: &mut impl rand::Rng, nx: usize, nu: usize, ny: usize) -> Plant {
    let mut u = |r: usize, c: usize| faer::Mat::from_fn(r, c, |_, _| rng.random_range(-1.0..1.0));
    let a = u(nx, nx);
    let row_sum = (0..nx)
        .map(|i| (0..nx).map(|j| f64::abs(a[(i, j)])).sum::<f64>())
        .fold(0.0, f64::max);
    let a = faer::Mat::from_fn(nx, nx, |i, j| 0.95 * a[(i, j)] / row_sum.max(1e-9));
    let (b, c, d) = (u(nx, nu), u(ny, nx), u(ny, nu));
    Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap()
}

/// Random weights: `q` in [0, 2] with every third output weight 0, `s` in [0, 0.1], `r` in
/// [0.01, 0.5] (so `H` stays positive definite).
pub fn random_weights(rng: &mut impl rand::Rng, nu: usize, ny: usize) -> Weights {
    Weights {
        q: (0..ny)
            .map(|c| {
                if c % 3 == 2 {
                    0.0
                } else {
                    rng.random_range(0.0..2.0)
                }
            })
            .collect(),
        s: (0..nu).map(|_| rng.random_range(0.0..0.1)).collect(),
        r: (0..nu).map(|_| rng.random_range(0.01..0.5)).collect(),
    }
}
