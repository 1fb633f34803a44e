//! The exact row presolve (`mca_mpc::presolve`, `MpcSettings::reduce_rows`): which rows go, that
//! every dropped row really is the interpolation of its kept neighbours for arbitrary data, and
//! that the reduced controller applies the same inputs as the full one, with both backends,
//! through active constraints and the softened fallback.

use mca_mpc::presolve::kept_rows;
use mca_mpc::{Backend, Bounds, Condensed, Mpc, MpcSettings, Plant, Reference, Weights};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::common;
use common::{bounds, plant, weights};

/// `a_iᵀz − lo_i` (or `− hi_i` for a row without lower bound): with `lo_i = y_min − f_i(x0,
/// u_prev)` this is `y_i(z, x0, u_prev) − y_min`, the quantity the presolve claims is affine
/// along a dropped stretch.
fn output_values(p: &Condensed, z: &[f64], x0: &[f64], u_prev: &[f64], out: &mut [f64]) {
    let (n, m) = (p.num_variables(), p.num_constraints());
    let mut g = vec![0.0; n];
    let (mut lo, mut hi) = (vec![0.0; m], vec![0.0; m]);
    let r = vec![0.0; p.ny()];
    p.fill(
        x0,
        u_prev,
        Reference::Constant(&r),
        &mut g,
        &mut lo,
        &mut hi,
    )
    .unwrap();
    let a = p.a();
    for i in 0..m {
        let az: f64 = (0..n).map(|j| a[(i, j)] * z[j]).sum();
        out[i] = az - if lo[i].is_finite() { lo[i] } else { hi[i] };
    }
}

#[test]
fn velocity_tail_rows_go_and_every_dropped_row_is_an_interpolation() {
    let p = plant();
    let (np, nc) = (60, 5);
    let cond = Condensed::new(&p, np, nc, &weights(), &bounds()).unwrap();
    let keep = kept_rows(&cond).unwrap();
    let m = cond.num_constraints();
    let lay = cond.layout().clone();
    let y0 = lay.y_start(nc);
    let nyc = lay.y_channels.len();
    assert_eq!(nyc, 3);
    let kept: Vec<bool> = {
        let mut v = vec![false; m];
        keep.iter().for_each(|&i| v[i] = true);
        v
    };
    // input rows, position rows (quadratic tail) and lag rows (geometric) all stay
    assert!((0..y0).all(|i| kept[i]));
    for step in 0..np {
        assert!(kept[y0 + step * nyc], "position row at step {step} dropped");
        assert!(kept[y0 + step * nyc + 2], "tilt row at step {step} dropped");
    }
    // velocity: affine in the step once the input is held, so only the ends of the tail stay
    let vel_kept = (0..np).filter(|&s| kept[y0 + s * nyc + 1]).count();
    assert!(
        vel_kept <= nc + 2,
        "{vel_kept} velocity rows kept of {np} (Nc = {nc})"
    );
    assert_eq!(keep.len(), m - (np - vel_kept));
    // Independent check on random data: y_i(z, x0, u_prev) of a dropped row is the linear
    // interpolation of its kept neighbours (computed through Condensed::fill and A z).
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let n = cond.num_variables();
    let mut vals = vec![0.0; m];
    for _ in 0..20 {
        let z: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let x0: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let u0: Vec<f64> = (0..2).map(|_| rng.random_range(-1.0..1.0)).collect();
        output_values(&cond, &z, &x0, &u0, &mut vals);
        let row = |s: usize| y0 + s * nyc + 1;
        for s in 0..np {
            if kept[row(s)] {
                continue;
            }
            let a = (0..s).rev().find(|&t| kept[row(t)]).unwrap();
            let b = (s + 1..np).find(|&t| kept[row(t)]).unwrap();
            let t = (s - a) as f64 / (b - a) as f64;
            let interp = (1.0 - t) * vals[row(a)] + t * vals[row(b)];
            let scale = 1.0 + vals[row(a)].abs().max(vals[row(b)].abs());
            assert!(
                (vals[row(s)] - interp).abs() < 1e-10 * scale,
                "step {s}: {} vs {interp}",
                vals[row(s)]
            );
        }
    }
}

#[test]
fn a_plant_without_integrated_outputs_keeps_every_row() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    for _ in 0..5 {
        // random stable dynamics, no eigenvalue at 1
        let a = faer::Mat::from_fn(3, 3, |i, j| {
            if i == j {
                rng.random_range(0.2..0.8)
            } else {
                rng.random_range(-0.1..0.1)
            }
        });
        let b = faer::Mat::from_fn(3, 2, |_, _| rng.random_range(-1.0..1.0));
        let c = faer::Mat::from_fn(3, 3, |_, _| rng.random_range(-1.0..1.0));
        let d = faer::Mat::<f64>::zeros(3, 2);
        let p = Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
        let cond = Condensed::new(&p, 40, 4, &weights(), &bounds()).unwrap();
        assert_eq!(kept_rows(&cond).unwrap().len(), cond.num_constraints());
        let mpc = Mpc::new(&p, 40, 4, &weights(), &bounds(), &MpcSettings::default()).unwrap();
        assert_eq!(mpc.solver_rows(), cond.num_constraints());
    }
}

/// Same closed loop with and without the presolve: same inputs and moves; the reported active
/// rows are rows of the full `A` that hold with equality. A kick at step 150 makes the hard QP
/// infeasible so the softened fallback runs too.
fn reduced_equals_full() {
    let (backend, tol) = (Backend::default(), 1e-8);
    let p = plant();
    let (np, nc) = (60, 6);
    let (w, b) = (weights(), bounds());
    let mk = |reduce_rows: bool| {
        let s = MpcSettings {
            backend: backend.clone(),
            reduce_rows,
            ..MpcSettings::default()
        };
        Mpc::new(&p, np, nc, &w, &b, &s).unwrap()
    };
    let (mut red, mut full) = (mk(true), mk(false));
    let m = full.problem().num_constraints();
    assert_eq!(full.solver_rows(), m);
    assert!(red.solver_rows() < m - 40, "{} of {m}", red.solver_rows());
    let (mut x, mut u, mut xn) = (vec![0.0; 3], vec![0.0; 2], vec![0.0; 3]);
    let (mut active, mut soft) = (0, 0);
    let nz = red.problem().num_variables();
    let (mut g, mut lo, mut hi) = (vec![0.0; nz], vec![0.0; m], vec![0.0; m]);
    for k in 0..200 {
        if k == 150 {
            x[1] = 0.6; // beyond the velocity bound, which one step cannot undo
        }
        let r = if k < 80 {
            [1.0, 0.0, 0.5]
        } else if k < 140 {
            [-1.0, 0.0, -0.5]
        } else {
            [0.0; 3]
        };
        let a = red.step(&x, &u, Reference::Constant(&r)).unwrap();
        let (ua, soft_a) = (a.u.to_vec(), a.report.soft);
        let bo = full.step(&x, &u, Reference::Constant(&r)).unwrap();
        assert_eq!(soft_a, bo.report.soft, "step {k}");
        for (ea, eb) in ua.iter().zip(bo.u) {
            assert!((ea - eb).abs() < tol, "step {k}: {ea} vs {eb}");
        }
        for (ea, eb) in red.moves().iter().zip(full.moves()) {
            assert!((ea - eb).abs() < tol, "step {k}: moves {ea} vs {eb}");
        }
        if !red.active_set().is_empty() {
            active += 1;
        }
        if !soft_a {
            red.problem()
                .fill(&x, &u, Reference::Constant(&r), &mut g, &mut lo, &mut hi)
                .unwrap();
            let zr = red.moves().to_vec();
            let am = red.problem().a();
            for ac in red.active_set() {
                let v: f64 = (0..nz).map(|j| am[(ac.row, j)] * zr[j]).sum();
                let bound = match ac.side {
                    mca_mpc::Side::Lower => lo[ac.row],
                    _ => hi[ac.row],
                };
                assert!(
                    (v - bound).abs() < 10.0 * tol,
                    "step {k}: row {} {v} vs {bound}",
                    ac.row
                );
            }
        }
        soft += usize::from(soft_a);
        u.copy_from_slice(&ua);
        p.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
    }
    assert!(active > 20, "constraints active in only {active} steps");
    assert!(soft >= 1, "the softened fallback never ran");
}

#[test]
fn reduced_controller_equals_full_controller_native() {
    reduced_equals_full();
}

/// The generic path (a trajectory reference: `Condensed::fill` + `QpSolver::solve` on the
/// gathered rows) gives the same moves with and without the presolve.
#[test]
fn trajectory_reference_reduced_equals_full() {
    let p = plant();
    let (np, nc) = (50, 5);
    let (w, b) = (weights(), bounds());
    let mk = |reduce_rows: bool| {
        let s = MpcSettings {
            reduce_rows,
            ..MpcSettings::default()
        };
        Mpc::new(&p, np, nc, &w, &b, &s).unwrap()
    };
    let (mut red, mut full) = (mk(true), mk(false));
    assert!(red.solver_rows() < full.solver_rows());
    let (mut x, mut u, mut xn) = (vec![0.0; 3], vec![0.0; 2], vec![0.0; 3]);
    let mut active = 0;
    for k in 0..120 {
        // a preview of a step up and back down
        let traj: Vec<f64> = (0..np)
            .flat_map(|i| {
                let t = k + i;
                let v = if (20..70).contains(&t) { 1.0 } else { -0.3 };
                [v, 0.0, 0.5 * v]
            })
            .collect();
        let a = red.step(&x, &u, Reference::Trajectory(&traj)).unwrap();
        let ua = a.u.to_vec();
        let f = full.step(&x, &u, Reference::Trajectory(&traj)).unwrap();
        for (ea, eb) in ua.iter().zip(f.u) {
            assert!((ea - eb).abs() < 1e-8, "step {k}: {ea} vs {eb}");
        }
        for (ea, eb) in red.moves().iter().zip(full.moves()) {
            assert!((ea - eb).abs() < 1e-8, "step {k}: moves {ea} vs {eb}");
        }
        active += usize::from(!red.active_set().is_empty());
        u.copy_from_slice(&ua);
        p.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
    }
    assert!(active > 10, "constraints active in only {active} steps");
}

/// Clarabel, reduced and full, along the native controller's closed loop. On this weakly
/// weighted problem the interior-point solution is itself only accurate to a few 1e-3 against
/// the native active-set solution (measured: 3.7e-3 for the full problem), so the reduced
/// problem must do as well as the full one, not better; a wrong row mapping gives errors of
/// order 0.1–1 or a failed step.
#[test]
fn reduced_clarabel_is_as_accurate_as_full_clarabel() {
    let p = plant();
    let (np, nc) = (60, 6);
    let (w, b) = (weights(), bounds());
    let mk = |backend: Backend, reduce_rows: bool| {
        let s = MpcSettings {
            backend,
            reduce_rows,
            ..MpcSettings::default()
        };
        Mpc::new(&p, np, nc, &w, &b, &s).unwrap()
    };
    let mut ctl = [
        mk(Backend::default(), false),
        mk(Backend::clarabel(), false),
        mk(Backend::clarabel(), true),
    ];
    assert!(ctl[2].solver_rows() < ctl[1].solver_rows());
    let (mut x, mut u, mut xn) = (vec![0.0; 3], vec![0.0; 2], vec![0.0; 3]);
    let mut worst = [0.0f64; 3];
    let mut soft = [0usize; 3];
    for k in 0..200 {
        if k == 150 {
            x[1] = 0.6;
        }
        let r = if k < 80 {
            [1.0, 0.0, 0.5]
        } else if k < 140 {
            [-1.0, 0.0, -0.5]
        } else {
            [0.0; 3]
        };
        let mut us = Vec::new();
        for (c, s) in ctl.iter_mut().zip(soft.iter_mut()) {
            let out = c.step(&x, &u, Reference::Constant(&r)).unwrap();
            *s += usize::from(out.report.soft);
            us.push(out.u.to_vec());
        }
        for i in 1..3 {
            for j in 0..2 {
                worst[i] = worst[i].max((us[i][j] - us[0][j]).abs());
            }
        }
        u.copy_from_slice(&us[0]);
        p.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
    }
    assert!(soft.iter().all(|&s| s >= 1), "softened steps {soft:?}");
    assert!(worst[1] < 1e-2, "full Clarabel vs native: {}", worst[1]);
    assert!(
        worst[2] <= 2.0 * worst[1].max(1e-6),
        "reduced Clarabel {} vs full Clarabel {} (both against native)",
        worst[2],
        worst[1]
    );
}

/// Random plants: a chain of `k` integrators on input 0 (position … velocity, all measured and
/// bounded, so some rows are affine in the step and some are not) next to a random stable
/// first-order state on input 1 (measured, bounded, with feed-through), random horizons,
/// weights and states. The presolved controller and the full one take the same first step:
/// the same status and fallback, the same move.
mod random_plants {
    use super::*;
    use proptest::prelude::*;

    #[derive(Debug, Clone)]
    struct Case {
        chain: usize,
        pole: f64,
        np: usize,
        nc: usize,
        q: Vec<f64>,
        x0: Vec<f64>,
        u0: Vec<f64>,
        r: Vec<f64>,
        ylim: Vec<f64>,
    }

    fn case() -> impl Strategy<Value = Case> {
        (1usize..=3, -0.9f64..0.95, 3usize..80).prop_flat_map(|(chain, pole, np)| {
            let ny = chain + 1;
            (
                Just(chain),
                Just(pole),
                Just(np),
                1usize..=np.min(12),
                prop::collection::vec(0.01f64..10.0, ny),
                prop::collection::vec(-0.3f64..0.3, ny),
                prop::collection::vec(-0.5f64..0.5, 2),
                prop::collection::vec(-2.0f64..2.0, ny),
                prop::collection::vec(0.4f64..3.0, ny),
            )
                .prop_map(|(chain, pole, np, nc, q, x0, u0, r, ylim)| Case {
                    chain,
                    pole,
                    np,
                    nc,
                    q,
                    x0,
                    u0,
                    r,
                    ylim,
                })
        })
    }

    fn build(c: &Case) -> Plant {
        let (k, dt) = (c.chain, 0.1_f64);
        let nx = k + 1;
        // states 0..k: x_0 = position, x_{k-1} = the integrator driven by u_0 (exact ZOH of
        // a pure integrator chain: x⁺ = e^{N dt} x + ∫ e^{N s} ds B)
        let fact = |n: usize| (1..=n).product::<usize>() as f64;
        let a = faer::Mat::from_fn(nx, nx, |i, j| {
            if i < k && j < k && j >= i {
                dt.powi((j - i) as i32) / fact(j - i)
            } else if i == k && j == k {
                c.pole
            } else {
                0.0
            }
        });
        let b = faer::Mat::from_fn(nx, 2, |i, j| match (i < k, j) {
            (true, 0) => dt.powi((k - i) as i32) / fact(k - i),
            (false, 1) => 1.0 - c.pole,
            _ => 0.0,
        });
        let cm = faer::Mat::from_fn(nx, nx, |i, j| if i == j { 1.0 } else { 0.0 });
        let d = faer::Mat::from_fn(nx, 2, |i, j| if i == k && j == 1 { 0.3 } else { 0.0 });
        Plant::new(a.as_ref(), b.as_ref(), cm.as_ref(), d.as_ref()).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn presolved_step_equals_full_step(c in case()) {
            let p = build(&c);
            let ny = c.chain + 1;
            let w = Weights { q: c.q.clone(), s: vec![1e-3; 2], r: vec![1e-2; 2] };
            let mut b = Bounds::unbounded(2, ny);
            b.u_min = vec![-1.0; 2];
            b.u_max = vec![1.0; 2];
            b.du_min = vec![-0.3; 2];
            b.du_max = vec![0.3; 2];
            b.y_min = c.ylim.iter().map(|v| -v).collect();
            b.y_max = c.ylim.clone();
            let mk = |reduce_rows: bool| {
                let s = MpcSettings { reduce_rows, ..MpcSettings::default() };
                Mpc::new(&p, c.np, c.nc, &w, &b, &s).unwrap()
            };
            let (mut red, mut full) = (mk(true), mk(false));
            let cond = Condensed::new(&p, c.np, c.nc, &w, &b).unwrap();
            prop_assert_eq!(red.solver_rows(), kept_rows(&cond).unwrap().len());
            // the integrator driven directly by u_0 is affine in the step once the input is
            // held, so something goes whenever the tail is long enough
            if c.np >= c.nc + 3 {
                prop_assert!(red.solver_rows() < full.solver_rows());
            }
            let ra = red.step(&c.x0, &c.u0, Reference::Constant(&c.r));
            let fa = full.step(&c.x0, &c.u0, Reference::Constant(&c.r));
            match (ra, fa) {
                (Ok(a), Ok(f)) => {
                    prop_assert_eq!(a.report.soft, f.report.soft);
                    for (x, y) in a.u.iter().zip(f.u) {
                        prop_assert!((x - y).abs() < 1e-7, "{} vs {}", x, y);
                    }
                }
                (Err(_), Err(_)) => {}
                (a, f) => prop_assert!(false, "reduced {:?} vs full {:?}", a.is_ok(), f.is_ok()),
            }
        }
    }
}
