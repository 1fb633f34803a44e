//! The condensed prediction and QP data against independent, naive computations.

use faer::Mat;
use mca_mpc::{Bounds, Condensed, MpcError, Plant, RateSum, Reference, Weights};
use proptest::prelude::*;

/// Random plant, horizons and data, from a flat vector of numbers in [-1, 1].
#[derive(Debug, Clone)]
struct Case {
    nx: usize,
    nu: usize,
    ny: usize,
    np: usize,
    nc: usize,
    vals: Vec<f64>,
}

fn case() -> impl Strategy<Value = Case> {
    (1usize..5, 1usize..3, 1usize..4, 1usize..20, 0usize..3).prop_flat_map(
        |(nx, nu, ny, np, kind)| {
            // kind 0: Nc = 1, 1: Nc = Np, 2: anything in between
            let nc = match kind {
                0 => Just(1usize).boxed(),
                1 => Just(np).boxed(),
                _ => (1..=np).boxed(),
            };
            let nvals = nx * nx + nx * nu + ny * nx + ny * nu + nx + nu + 20 * nu + 3 * ny + 2 * nu;
            (nc, proptest::collection::vec(-1.0f64..1.0, nvals)).prop_map(move |(nc, vals)| Case {
                nx,
                nu,
                ny,
                np,
                nc,
                vals,
            })
        },
    )
}

struct Built {
    plant: Plant,
    x0: Vec<f64>,
    u_prev: Vec<f64>,
    du: Vec<f64>,
    weights: Weights,
}

fn build(c: &Case) -> Built {
    let mut it = c.vals.iter().copied();
    let mut take = |k: usize| -> Vec<f64> { (0..k).map(|_| it.next().unwrap()).collect() };
    let (nx, nu, ny) = (c.nx, c.nu, c.ny);
    let av = take(nx * nx);
    let bv = take(nx * nu);
    let cv = take(ny * nx);
    let dv = take(ny * nu);
    // spectral radius ≤ 0.6·nx/nx-ish: scale A so the horizon does not blow up
    let a = Mat::from_fn(nx, nx, |i, j| 0.9 * av[i * nx + j] / nx as f64);
    let b = Mat::from_fn(nx, nu, |i, j| bv[i * nu + j]);
    let cm = Mat::from_fn(ny, nx, |i, j| cv[i * nx + j]);
    let d = Mat::from_fn(ny, nu, |i, j| dv[i * nu + j]);
    let plant = Plant::new(a.as_ref(), b.as_ref(), cm.as_ref(), d.as_ref()).unwrap();
    let x0 = take(nx);
    let u_prev = take(nu);
    let du = take(20 * nu)[..c.nc * nu].to_vec();
    let q: Vec<f64> = take(ny).iter().map(|v| v.abs() + 0.1).collect();
    let _ = take(2 * ny);
    let s: Vec<f64> = take(nu).iter().map(|v| v.abs()).collect();
    let r: Vec<f64> = take(nu).iter().map(|v| v.abs() + 0.01).collect();
    Built {
        plant,
        x0,
        u_prev,
        du,
        weights: Weights { q, s, r },
    }
}

/// Step-by-step simulation: u(k+j) = u_prev + Σ_{l ≤ min(j, Nc-1)} Δu_l, y(k+i) = C x + D u.
fn simulate(p: &Plant, np: usize, nc: usize, x0: &[f64], u_prev: &[f64], du: &[f64]) -> Vec<f64> {
    let (nx, nu, ny) = (p.nx(), p.nu(), p.ny());
    let mut x = x0.to_vec();
    let mut u = u_prev.to_vec();
    let mut xn = vec![0.0; nx];
    let mut y = vec![0.0; ny];
    let mut out = Vec::new();
    let input_at = |j: usize| -> Vec<f64> {
        let mut v = u_prev.to_vec();
        for l in 0..=j.min(nc - 1) {
            for b in 0..nu {
                v[b] += du[l * nu + b];
            }
        }
        v
    };
    for j in 0..np {
        u.copy_from_slice(&input_at(j));
        p.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
        let u_next = input_at(j + 1);
        p.output(&x, &u_next, &mut y).unwrap();
        out.extend_from_slice(&y);
    }
    out
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn prediction_equals_simulation(c in case()) {
        let bt = build(&c);
        let bounds = Bounds::unbounded(c.nu, c.ny);
        let prob = Condensed::new(&bt.plant, c.np, c.nc, &bt.weights, &bounds).unwrap();
        let sim = simulate(&bt.plant, c.np, c.nc, &bt.x0, &bt.u_prev, &bt.du);
        let mut y = vec![0.0; c.np * c.ny];
        prob.predict(&bt.x0, &bt.u_prev, &bt.du, &mut y).unwrap();
        // dense G as a second route: Y = f + G ΔU
        let g = prob.prediction_matrix();
        let mut f = vec![0.0; c.np * c.ny];
        prob.free_response(&bt.x0, &bt.u_prev, &mut f).unwrap();
        for r in 0..c.np * c.ny {
            let mut gy = f[r];
            for k in 0..c.nc * c.nu {
                gy += g[(r, k)] * bt.du[k];
            }
            prop_assert!(close(y[r], sim[r], 1e-10), "row {r}: predict {} vs sim {}", y[r], sim[r]);
            prop_assert!(close(gy, sim[r], 1e-10), "row {r}: f+G dU {} vs sim {}", gy, sim[r]);
        }
    }

    #[test]
    fn hessian_and_gradient_match_dense_formula(c in case(), traj in any::<bool>()) {
        let bt = build(&c);
        let (nu, ny, np, nc) = (c.nu, c.ny, c.np, c.nc);
        let bounds = Bounds::unbounded(nu, ny);
        let prob = Condensed::new(&bt.plant, np, nc, &bt.weights, &bounds).unwrap();
        let g = prob.prediction_matrix();
        let n = nc * nu;
        // dense Q, S, R, T
        let qd = Mat::from_fn(np * ny, np * ny, |i, j| if i == j { bt.weights.q[i % ny] } else { 0.0 });
        let sd = Mat::from_fn(n, n, |i, j| if i == j { bt.weights.s[i % nu] } else { 0.0 });
        let rd = Mat::from_fn(n, n, |i, j| if i == j { bt.weights.r[i % nu] } else { 0.0 });
        let t = Mat::from_fn(n, n, |i, j| if i % nu == j % nu && j / nu <= i / nu { 1.0 } else { 0.0 });
        let h_ref = (g.transpose() * &qd * &g + &rd + t.transpose() * &sd * &t) * faer::Scale(2.0);
        let h = prob.h();
        for i in 0..n {
            for j in 0..n {
                prop_assert!(close(h[(i, j)], h_ref[(i, j)], 1e-9), "H({i},{j}) {} vs {}", h[(i, j)], h_ref[(i, j)]);
            }
        }
        // reference: constant or a trajectory
        let rc: Vec<f64> = (0..ny).map(|c| 0.3 * c as f64 - 0.2).collect();
        let rt: Vec<f64> = (0..np * ny).map(|k| ((k as f64) * 0.37).sin()).collect();
        let rref: Vec<f64> = if traj { rt.clone() } else { (0..np * ny).map(|k| rc[k % ny]).collect() };
        let reference = if traj { Reference::Trajectory(&rt) } else { Reference::Constant(&rc) };
        let mut f = vec![0.0; np * ny];
        prob.free_response(&bt.x0, &bt.u_prev, &mut f).unwrap();
        let e = Mat::from_fn(np * ny, 1, |i, _| f[i] - rref[i]);
        let ubar = Mat::from_fn(n, 1, |i, _| bt.u_prev[i % nu]);
        let g_ref = (g.transpose() * &qd * &e + t.transpose() * &sd * &ubar) * faer::Scale(2.0);
        let m = prob.num_constraints();
        let (mut gv, mut lo, mut hi) = (vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        prob.fill(&bt.x0, &bt.u_prev, reference, &mut gv, &mut lo, &mut hi).unwrap();
        for i in 0..n {
            prop_assert!(close(gv[i], g_ref[(i, 0)], 1e-9), "g[{i}] {} vs {}", gv[i], g_ref[(i, 0)]);
        }
    }

    #[test]
    fn constraint_rows_are_inputs_and_predicted_outputs(c in case()) {
        let bt = build(&c);
        let (nu, ny, np, nc) = (c.nu, c.ny, c.np, c.nc);
        let mut bounds = Bounds::unbounded(nu, ny);
        bounds.du_min[0] = -0.5;
        bounds.du_max[0] = 0.7;
        bounds.u_max[nu - 1] = 2.0;
        bounds.y_min[0] = -1.5;
        bounds.y_max[ny - 1] = 1.25;
        // A rate sum over every input, and (with two inputs) one over the last alone.
        bounds.du_sums.push(RateSum { inputs: (0..nu).collect(), min: -0.3, max: 0.4 });
        if nu > 1 {
            bounds.du_sums.push(RateSum { inputs: vec![nu - 1], min: f64::NEG_INFINITY, max: 0.2 });
        }
        let prob = Condensed::new(&bt.plant, np, nc, &bt.weights, &bounds).unwrap();
        let lay = prob.layout().clone();
        let n = nc * nu;
        let m = prob.num_constraints();
        let nsum = bounds.du_sums.len();
        prop_assert_eq!(lay.du_sums, nsum);
        prop_assert_eq!(m, nc * (lay.du_channels.len() + nsum + lay.u_channels.len()) + np * lay.y_channels.len());
        let (mut gv, mut lo, mut hi) = (vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        let rc = vec![0.0; ny];
        prob.fill(&bt.x0, &bt.u_prev, Reference::Constant(&rc), &mut gv, &mut lo, &mut hi).unwrap();
        let a = prob.a();
        let az: Vec<f64> = (0..m).map(|i| (0..n).map(|k| a[(i, k)] * bt.du[k]).sum()).collect();
        let mut y = vec![0.0; np * ny];
        prob.predict(&bt.x0, &bt.u_prev, &bt.du, &mut y).unwrap();
        let mut row = 0;
        for j in 0..nc {
            for &ch in &lay.du_channels {
                prop_assert!(close(az[row], bt.du[j * nu + ch], 1e-12));
                prop_assert_eq!((lo[row], hi[row]), (bounds.du_min[ch], bounds.du_max[ch]));
                row += 1;
            }
        }
        prop_assert_eq!(row, lay.sum_start(nc));
        for j in 0..nc {
            for sum in &bounds.du_sums {
                let v: f64 = sum.inputs.iter().map(|&i| bt.du[j * nu + i]).sum();
                prop_assert!(close(az[row], v, 1e-12));
                prop_assert_eq!((lo[row], hi[row]), (sum.min, sum.max));
                row += 1;
            }
        }
        prop_assert_eq!(row, lay.u_start(nc));
        for j in 0..nc {
            for &ch in &lay.u_channels {
                let u: f64 = bt.u_prev[ch] + (0..=j).map(|l| bt.du[l * nu + ch]).sum::<f64>();
                // row value + u_prev = u; bounds shifted by u_prev
                prop_assert!(close(az[row] + bt.u_prev[ch], u, 1e-12));
                prop_assert!(close(hi[row] + bt.u_prev[ch], bounds.u_max[ch], 1e-12));
                row += 1;
            }
        }
        for i in 0..np {
            for &ch in &lay.y_channels {
                // a_row·ΔU − lo_row = y − y_min  (same for the upper side)
                if bounds.y_min[ch].is_finite() {
                    prop_assert!(close(az[row] - lo[row], y[i * ny + ch] - bounds.y_min[ch], 1e-10));
                } else {
                    prop_assert_eq!(lo[row], f64::NEG_INFINITY);
                }
                if bounds.y_max[ch].is_finite() {
                    prop_assert!(close(az[row] - hi[row], y[i * ny + ch] - bounds.y_max[ch], 1e-10));
                } else {
                    prop_assert_eq!(hi[row], f64::INFINITY);
                }
                row += 1;
            }
        }
        prop_assert_eq!(row, m);
    }
}

fn double_integrator() -> Plant {
    let dt = 0.1;
    let a = faer::mat![[1.0, dt], [0.0, 1.0]];
    let b = faer::mat![[0.5 * dt * dt], [dt]];
    let c = faer::mat![[1.0, 0.0], [0.0, 1.0]];
    let d = faer::mat![[0.0], [0.0]];
    Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap()
}

fn weights() -> Weights {
    Weights {
        q: vec![1.0, 0.1],
        s: vec![0.0],
        r: vec![0.01],
    }
}

#[test]
fn bad_horizons_and_settings_are_typed_errors() {
    let p = double_integrator();
    let b = Bounds::unbounded(1, 2);
    let w = weights();
    assert_eq!(
        Condensed::new(&p, 5, 6, &w, &b).unwrap_err(),
        MpcError::InvalidHorizon { np: 5, nc: 6 }
    );
    assert_eq!(
        Condensed::new(&p, 5, 0, &w, &b).unwrap_err(),
        MpcError::InvalidHorizon { np: 5, nc: 0 }
    );
    let mut wq = w.clone();
    wq.q = vec![1.0];
    assert!(matches!(
        Condensed::new(&p, 5, 2, &wq, &b),
        Err(MpcError::Dimension { .. })
    ));
    let mut wn = w.clone();
    wn.r[0] = f64::NAN;
    assert!(matches!(
        Condensed::new(&p, 5, 2, &wn, &b),
        Err(MpcError::InvalidWeight { .. })
    ));
    let mut wneg = w.clone();
    wneg.q[1] = -1.0;
    assert!(matches!(
        Condensed::new(&p, 5, 2, &wneg, &b),
        Err(MpcError::InvalidWeight { .. })
    ));
    let mut inv = b.clone();
    inv.y_min[1] = 2.0;
    inv.y_max[1] = 1.0;
    assert!(matches!(
        Condensed::new(&p, 5, 2, &w, &inv),
        Err(MpcError::InvertedBounds { row: 1, .. })
    ));
    let mut nanb = b.clone();
    nanb.u_max[0] = f64::NAN;
    assert!(matches!(
        Condensed::new(&p, 5, 2, &w, &nanb),
        Err(MpcError::NonFinite { .. })
    ));
    let mut short = b.clone();
    short.du_min.clear();
    assert!(matches!(
        Condensed::new(&p, 5, 2, &w, &short),
        Err(MpcError::Dimension { .. })
    ));
    // Rate sums: inputs in range, distinct, at least one; bounds neither NaN nor inverted.
    let sum = |inputs: Vec<usize>, min: f64, max: f64| {
        let mut s = b.clone();
        s.du_sums.push(RateSum { inputs, min, max });
        Condensed::new(&p, 5, 2, &w, &s).map(|_| ())
    };
    assert!(sum(vec![0], -1.0, 1.0).is_ok());
    for (inputs, what) in [
        (vec![], "no input"),
        (vec![1], "out of range"),
        (vec![0, 0], "repeated"),
    ] {
        match sum(inputs, -1.0, 1.0) {
            Err(MpcError::InvalidSetting { name, reason }) => {
                assert_eq!(name, "du_sums[0].inputs");
                assert!(reason.contains(what), "{reason}");
            }
            other => panic!("{other:?}"),
        }
    }
    assert!(matches!(
        sum(vec![0], 1.0, -1.0),
        Err(MpcError::InvertedBounds { ref what, .. }) if what == "du_sums[0]"
    ));
    assert!(matches!(
        sum(vec![0], f64::NAN, 1.0),
        Err(MpcError::NonFinite { .. })
    ));
}

#[test]
fn bad_step_data_are_typed_errors() {
    let p = double_integrator();
    let mut b = Bounds::unbounded(1, 2);
    b.y_max[1] = 1.0;
    let prob = Condensed::new(&p, 6, 2, &weights(), &b).unwrap();
    let m = prob.num_constraints();
    let (mut g, mut lo, mut hi) = (vec![0.0; 2], vec![0.0; m], vec![0.0; m]);
    let r = [0.0, 0.0];
    assert!(
        prob.fill(
            &[0.0, 0.0],
            &[0.0],
            Reference::Constant(&r),
            &mut g,
            &mut lo,
            &mut hi
        )
        .is_ok()
    );
    let nan = prob.fill(
        &[f64::NAN, 0.0],
        &[0.0],
        Reference::Constant(&r),
        &mut g,
        &mut lo,
        &mut hi,
    );
    assert!(matches!(nan, Err(MpcError::NonFinite { index: 0, .. })));
    let inf_u = prob.fill(
        &[0.0, 0.0],
        &[f64::INFINITY],
        Reference::Constant(&r),
        &mut g,
        &mut lo,
        &mut hi,
    );
    assert!(matches!(inf_u, Err(MpcError::NonFinite { .. })));
    let nan_r = prob.fill(
        &[0.0, 0.0],
        &[0.0],
        Reference::Constant(&[0.0, f64::NAN]),
        &mut g,
        &mut lo,
        &mut hi,
    );
    assert!(matches!(nan_r, Err(MpcError::NonFinite { index: 1, .. })));
    let short_traj = prob.fill(
        &[0.0, 0.0],
        &[0.0],
        Reference::Trajectory(&[0.0; 11]),
        &mut g,
        &mut lo,
        &mut hi,
    );
    assert!(matches!(short_traj, Err(MpcError::Dimension { .. })));
    let bad_x = prob.fill(
        &[0.0],
        &[0.0],
        Reference::Constant(&r),
        &mut g,
        &mut lo,
        &mut hi,
    );
    assert!(matches!(bad_x, Err(MpcError::Dimension { .. })));
    let mut short_lo = vec![0.0; m - 1];
    let bad_buf = prob.fill(
        &[0.0, 0.0],
        &[0.0],
        Reference::Constant(&r),
        &mut g,
        &mut short_lo,
        &mut hi,
    );
    assert!(matches!(bad_buf, Err(MpcError::Dimension { .. })));
}

#[test]
fn rows_with_no_finite_bound_are_dropped() {
    let p = double_integrator();
    let mut b = Bounds::unbounded(1, 2);
    let prob = Condensed::new(&p, 10, 3, &weights(), &b).unwrap();
    assert_eq!(prob.num_constraints(), 0);
    b.y_max[1] = 1.0;
    b.u_min[0] = -2.0;
    let prob = Condensed::new(&p, 10, 3, &weights(), &b).unwrap();
    assert_eq!(prob.num_constraints(), 3 + 10);
    assert_eq!(prob.layout().y_channels, vec![1]);
}
