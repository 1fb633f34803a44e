//! The MCA-like plants, weights, bounds and reference shared by `benches/mpc_step.rs` and
//! `examples/mpc_new_fingerprint.rs` (included by `#[path]`; a subdirectory, so Cargo does not
//! take it for a bench). It uses only API that predates `Mpc::with_weights`.

use faer::Mat;
use mca_mpc::{Bounds, Plant, Weights};

const DT: f64 = 0.01;

/// Zero-order-hold discretisation by a scaled Taylor series of `exp([[A, B], [0, 0]] dt)`.
fn c2d(a: &Mat<f64>, b: &Mat<f64>, dt: f64) -> (Mat<f64>, Mat<f64>) {
    let (nx, nu) = (a.nrows(), b.ncols());
    let n = nx + nu;
    let squarings = 6;
    let h = dt / f64::from(1u32 << squarings);
    let m = Mat::from_fn(n, n, |i, j| {
        if i < nx && j < nx {
            a[(i, j)] * h
        } else if i < nx {
            b[(i, j - nx)] * h
        } else {
            0.0
        }
    });
    let mut e = Mat::<f64>::identity(n, n);
    let mut term = Mat::<f64>::identity(n, n);
    for k in 1..20 {
        term = (&term * &m) * faer::Scale(1.0 / k as f64);
        e += &term;
    }
    for _ in 0..squarings {
        e = &e * &e;
    }
    (
        Mat::from_fn(nx, nx, |i, j| e[(i, j)]),
        Mat::from_fn(nx, nu, |i, j| e[(i, nx + j)]),
    )
}

/// Surge/pitch platform (x, v, θ), otolith (2 states, driven by a + gθ) and canal (2 states,
/// biproper, D = 1) with the paper's parameters. Outputs [f̂, ω̂, x, v, θ].
pub fn mca_like_plant() -> Plant {
    let g = 9.81;
    let (k, tl, ts, ta) = (0.4, 5.3, 0.016, 13.2);
    let (t1, tac) = (5.3, 30.0);
    let mut a = Mat::<f64>::zeros(7, 7);
    let mut b = Mat::<f64>::zeros(7, 2);
    a[(0, 1)] = 1.0; // ẋ = v
    b[(1, 0)] = 1.0; // v̇ = a
    b[(2, 1)] = 1.0; // θ̇ = ω
    // otolith: x3' = x4, x4' = (−x3 − (τL+τs) x4 + a + gθ)/(τL τs)
    a[(3, 4)] = 1.0;
    a[(4, 3)] = -1.0 / (tl * ts);
    a[(4, 4)] = -(tl + ts) / (tl * ts);
    a[(4, 2)] = g / (tl * ts);
    b[(4, 0)] = 1.0 / (tl * ts);
    // canal: x5' = x6, x6' = (−x5 − (τa+τ1) x6 + ω)/(τa τ1)
    a[(5, 6)] = 1.0;
    a[(6, 5)] = -1.0 / (tac * t1);
    a[(6, 6)] = -(tac + t1) / (tac * t1);
    b[(6, 1)] = 1.0 / (tac * t1);
    let (ad, bd) = c2d(&a, &b, DT);
    let mut c = Mat::<f64>::zeros(5, 7);
    let mut d = Mat::<f64>::zeros(5, 2);
    c[(0, 3)] = k;
    c[(0, 4)] = k * ta;
    c[(1, 5)] = -1.0;
    c[(1, 6)] = -(tac + t1);
    d[(1, 1)] = 1.0;
    c[(2, 0)] = 1.0;
    c[(3, 1)] = 1.0;
    c[(4, 2)] = 1.0;
    Plant::new(ad.as_ref(), bd.as_ref(), c.as_ref(), d.as_ref()).unwrap()
}

/// The tilt-split variant (as `mca-cueing`'s `limits.tilt_rate_max`): inputs
/// `[a_x, ω_tilt, ω_rot]`, `θ̇ = ω_tilt + ω_rot` (the canal sees both), outputs
/// `[f̂, ω̂, x, v, θ, ω_tilt + ω_rot]`; 7 states, 3 inputs, 6 outputs of which 4 constrained.
pub fn mca_tilt_plant() -> Plant {
    let p = mca_like_plant();
    let (a, b, c, d) = (p.a(), p.b(), p.c(), p.d());
    // ZOH of the split input is the pitch-rate column twice (the same continuous column).
    let b3 = Mat::from_fn(7, 3, |i, j| b[(i, j.min(1))]);
    let c6 = Mat::from_fn(6, 7, |i, j| if i < 5 { c[(i, j)] } else { 0.0 });
    let d6 = Mat::from_fn(6, 3, |i, j| match i {
        5 => f64::from(u8::from(j > 0)),
        _ => d[(i, j.min(1))],
    });
    Plant::new(a, b3.as_ref(), c6.as_ref(), d6.as_ref()).unwrap()
}

pub fn tilt_weights() -> Weights {
    Weights {
        q: vec![10.0, 10.0, 1.0, 0.1, 1.0, 0.0],
        s: vec![1e-3, 1e-3, 1e-1],
        r: vec![1e-2, 1e-2, 1e-2],
    }
}

/// Table I bounds for the tilt-split plant: tilt rate within 0.05 rad/s (about 3 °/s), the
/// total pitch rate within the paper's 2.35 rad/s, the acceleration limit split 1 : 3.
pub fn tilt_bounds() -> Bounds {
    let b2 = bounds();
    let dw = 43.63 * DT;
    let mut b = Bounds::unbounded(3, 6);
    b.u_min = vec![-35.0, -0.05, -2.35];
    b.u_max = vec![35.0, 0.05, 2.35];
    b.du_min[1] = -0.25 * dw;
    b.du_max[1] = 0.25 * dw;
    b.du_min[2] = -0.75 * dw;
    b.du_max[2] = 0.75 * dw;
    for c in 2..5 {
        b.y_min[c] = b2.y_min[c];
        b.y_max[c] = b2.y_max[c];
    }
    b.y_min[5] = -2.35;
    b.y_max[5] = 2.35;
    b
}

pub fn weights() -> Weights {
    Weights {
        q: vec![10.0, 10.0, 1.0, 0.1, 1.0],
        s: vec![1e-3, 1e-3],
        r: vec![1e-2, 1e-2],
    }
}

/// Table I of the paper, with the velocity bound at 1 m/s instead of 15 so it matters.
pub fn bounds() -> Bounds {
    let mut b = Bounds::unbounded(2, 5);
    b.u_min = vec![-35.0, -2.35];
    b.u_max = vec![35.0, 2.35];
    b.du_min[1] = -43.63 * DT;
    b.du_max[1] = 43.63 * DT;
    b.y_min[2] = -0.15;
    b.y_max[2] = 0.15;
    b.y_min[3] = -1.0;
    b.y_max[3] = 1.0;
    b.y_min[4] = -0.1047;
    b.y_max[4] = 0.1047;
    b
}

/// Sensed specific-force reference: launch, cruise, braking, stop, in 10 s (1000 steps).
pub fn reference(k: usize) -> [f64; 5] {
    let t = k as f64 * DT;
    let f = if t < 2.0 {
        3.0
    } else if t < 4.0 {
        0.0
    } else if t < 6.0 {
        -5.0
    } else if t < 6.5 {
        2.0
    } else {
        0.0
    };
    let w = if (4.0..4.5).contains(&t) { -0.1 } else { 0.0 };
    [f * 0.4, w, 0.0, 0.0, 0.0]
}
