//! The small test plant shared by `parametric.rs` and `presolve.rs`.
#![allow(dead_code)] // each test crate uses part of it

use mca_mpc::{Bounds, Plant, Weights};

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
