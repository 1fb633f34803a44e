//! The closed-loop controller with either backend: optimality, hard bounds, the softened fallback
//! and bad input.

use mca_mpc::{
    Backend, Bounds, Condensed, Mpc, MpcError, MpcSettings, Plant, QpStatus, RateSum, Reference,
    SoftPenalty, Weights,
};

const DT: f64 = 0.1;

fn backends() -> [Backend; 2] {
    [Backend::native(), Backend::clarabel()]
}

/// Double integrator: position and velocity, acceleration in; outputs `[p, v]`.
fn double_integrator() -> Plant {
    let a = faer::mat![[1.0, DT], [0.0, 1.0]];
    let b = faer::mat![[0.5 * DT * DT], [DT]];
    let c = faer::mat![[1.0, 0.0], [0.0, 1.0]];
    let d = faer::mat![[0.0], [0.0]];
    Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap()
}

/// A 3-state plant with D ≠ 0 (a washout-like output with feed-through) and two inputs.
fn mimo_with_feedthrough() -> Plant {
    let a = faer::mat![[0.95, 0.1, 0.0], [0.0, 0.9, 0.05], [0.0, 0.0, 1.0]];
    let b = faer::mat![[0.0, 0.1], [0.1, 0.0], [0.05, 0.02]];
    let c = faer::mat![[1.0, 0.0, 0.0], [0.0, 1.0, -0.5], [0.0, 0.0, 1.0]];
    let d = faer::mat![[0.0, 0.0], [0.5, 0.0], [0.0, 0.0]];
    Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap()
}

fn simulate_step(p: &Plant, x: &mut [f64], u: &[f64]) {
    let mut xn = vec![0.0; x.len()];
    p.step(x, u, &mut xn).unwrap();
    x.copy_from_slice(&xn);
}

#[test]
fn unconstrained_step_is_the_stationary_point() {
    for backend in backends() {
        let p = mimo_with_feedthrough();
        let w = Weights {
            q: vec![1.0, 2.0, 0.1],
            s: vec![0.01, 0.0],
            r: vec![0.1, 0.2],
        };
        let b = Bounds::unbounded(2, 3);
        let settings = MpcSettings {
            backend: backend.clone(),
            ..MpcSettings::default()
        };
        let mut mpc = Mpc::new(&p, 30, 5, &w, &b, &settings).unwrap();
        let x0 = [0.3, -0.2, 0.1];
        let u_prev = [0.05, -0.1];
        let r = [1.0, 0.5, 0.0];
        let out = mpc.step(&x0, &u_prev, Reference::Constant(&r)).unwrap();
        assert_eq!(out.report.status, QpStatus::Solved);
        assert!(!out.report.soft);
        let u = out.u.to_vec();
        // H z + g = 0 at the unconstrained optimum
        let z = mpc.moves().to_vec();
        let prob = mpc.problem();
        let n = prob.num_variables();
        let mut g = vec![0.0; n];
        prob.fill(
            &x0,
            &u_prev,
            Reference::Constant(&r),
            &mut g,
            &mut [],
            &mut [],
        )
        .unwrap();
        let h = prob.h();
        for i in 0..n {
            let grad: f64 = (0..n).map(|j| h[(i, j)] * z[j]).sum::<f64>() + g[i];
            assert!(
                grad.abs() < 1e-6 * (1.0 + g[i].abs()),
                "{}: grad[{i}] = {grad}",
                backend.name()
            );
        }
        for i in 0..2 {
            assert!((u[i] - u_prev[i] - z[i]).abs() < 1e-15);
        }
    }
}

#[test]
fn closed_loop_respects_every_bound_and_backends_agree() {
    let p = mimo_with_feedthrough();
    let w = Weights {
        q: vec![1.0, 1.0, 0.01],
        s: vec![0.0, 0.0],
        r: vec![0.01, 0.01],
    };
    let mut b = Bounds::unbounded(2, 3);
    b.du_min = vec![-0.2, -0.1];
    b.du_max = vec![0.2, 0.1];
    b.u_min = vec![-1.0, -0.5];
    b.u_max = vec![1.0, 0.5];
    b.y_min[2] = -0.3;
    b.y_max[2] = 0.3;
    b.y_max[0] = 0.8;
    let mut runs = Vec::new();
    for backend in backends() {
        let settings = MpcSettings {
            backend,
            ..MpcSettings::default()
        };
        let mut mpc = Mpc::new(&p, 40, 6, &w, &b, &settings).unwrap();
        let mut x = vec![0.0; 3];
        let mut u = vec![0.0; 2];
        let mut y = vec![0.0; 3];
        let mut us = Vec::new();
        let mut active_seen = false;
        for k in 0..120 {
            let r = if (k / 30) % 2 == 0 {
                [1.5, -1.0, 0.0]
            } else {
                [-1.0, 1.0, 0.0]
            };
            let out = mpc.step(&x, &u, Reference::Constant(&r)).unwrap();
            assert!(
                !out.report.soft,
                "feasible problem must not need the fallback"
            );
            let un = out.u.to_vec();
            for i in 0..2 {
                assert!(un[i] >= b.u_min[i] - 1e-7 && un[i] <= b.u_max[i] + 1e-7);
                let du = un[i] - u[i];
                assert!(du >= b.du_min[i] - 1e-7 && du <= b.du_max[i] + 1e-7);
                if (un[i].abs() - b.u_max[i]).abs() < 1e-6 {
                    active_seen = true;
                }
            }
            u = un;
            simulate_step(&p, &mut x, &u);
            p.output(&x, &u, &mut y).unwrap();
            // predicted y(k+1) was constrained, and the model is exact: the bound holds
            assert!(y[0] <= 0.8 + 1e-6, "y0 = {}", y[0]);
            assert!(y[2].abs() <= 0.3 + 1e-6, "y2 = {}", y[2]);
            if (y[0] - 0.8).abs() < 1e-6 || (y[2].abs() - 0.3).abs() < 1e-6 {
                active_seen = true;
            }
            us.extend_from_slice(&u);
        }
        assert!(active_seen, "the scenario should activate a bound");
        assert_eq!(mpc.stats().steps, 120);
        assert_eq!(mpc.stats().soft_fallbacks, 0);
        runs.push(us);
    }
    for (a, c) in runs[0].iter().zip(&runs[1]) {
        assert!((a - c).abs() < 1e-4, "native {a} vs clarabel {c}");
    }
}

#[test]
fn softened_problem_equals_hard_problem_when_feasible() {
    for backend in backends() {
        let p = double_integrator();
        let w = Weights {
            q: vec![1.0, 0.0],
            s: vec![0.0],
            r: vec![0.05],
        };
        let mut b = Bounds::unbounded(1, 2);
        b.u_min[0] = -2.0;
        b.u_max[0] = 2.0;
        b.y_min[1] = -0.5;
        b.y_max[1] = 0.5;
        b.y_max[0] = 1.2;
        let prob = Condensed::new(&p, 30, 4, &w, &b).unwrap();
        let soft = prob.soften(&SoftPenalty::default()).unwrap();
        let mut hard = backend.build(prob.h(), prob.a()).unwrap();
        let mut ssolver = backend.build(soft.h(), soft.a()).unwrap();
        let n = prob.num_variables();
        let m = prob.num_constraints();
        let (mut g, mut lo, mut hi) = (vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        let (mut gs, mut los, mut his) = (
            vec![0.0; soft.num_variables()],
            vec![0.0; soft.num_constraints()],
            vec![0.0; soft.num_constraints()],
        );
        // reference far beyond the bounds: the velocity and position bounds are active
        prob.fill(
            &[0.0, 0.3],
            &[0.0],
            Reference::Constant(&[5.0, 0.0]),
            &mut g,
            &mut lo,
            &mut hi,
        )
        .unwrap();
        let hi_info = hard.solve(&g, &lo, &hi).unwrap();
        assert_eq!(hi_info.status, QpStatus::Solved);
        assert!(!hard.active_set().is_empty() || backend.name() == "clarabel");
        soft.fill_from_hard(&g, &lo, &hi, &mut gs, &mut los, &mut his)
            .unwrap();
        let si = ssolver.solve(&gs, &los, &his).unwrap();
        assert_eq!(si.status, QpStatus::Solved);
        let zs = ssolver.solution();
        for k in 0..n {
            assert!(
                (zs[k] - hard.solution()[k]).abs() < 1e-5,
                "{}: z[{k}] soft {} hard {}",
                backend.name(),
                zs[k],
                hard.solution()[k]
            );
        }
        for &e in &zs[n..] {
            assert!(e.abs() < 1e-6, "slack {e} should be zero");
        }
        assert!((si.objective - hi_info.objective).abs() < 1e-5 * (1.0 + hi_info.objective.abs()));
    }
}

#[test]
fn infeasible_state_uses_the_softened_problem_and_recovers() {
    for backend in backends() {
        let p = double_integrator();
        let w = Weights {
            q: vec![0.0, 1.0],
            s: vec![0.0],
            r: vec![0.01],
        };
        let mut b = Bounds::unbounded(1, 2);
        b.u_min[0] = -1.0;
        b.u_max[0] = 1.0;
        b.du_min[0] = -0.5;
        b.du_max[0] = 0.5;
        b.y_min[1] = -1.0;
        b.y_max[1] = 1.0;
        let settings = MpcSettings {
            backend: backend.clone(),
            ..MpcSettings::default()
        };
        let mut mpc = Mpc::new(&p, 40, 3, &w, &b, &settings).unwrap();
        // v = 3 m/s, beyond what |a| ≤ 1 can bring under 1 m/s in one step
        let mut x = vec![0.0, 3.0];
        let mut u = vec![0.0];
        let mut softs = 0;
        let mut last_soft = 0;
        for k in 0..80 {
            let out = mpc.step(&x, &u, Reference::Constant(&[0.0, 0.0])).unwrap();
            let rep = out.report;
            assert!(out.u[0].is_finite());
            assert!(
                out.u[0] >= -1.0 - 1e-7 && out.u[0] <= 1.0 + 1e-7,
                "u = {}",
                out.u[0]
            );
            assert!((out.u[0] - u[0]).abs() <= 0.5 + 1e-7);
            if k == 0 {
                assert!(
                    rep.soft,
                    "{}: first step must need the fallback",
                    backend.name()
                );
                assert_eq!(rep.hard_status, QpStatus::Infeasible);
                assert_eq!(rep.status, QpStatus::Solved);
                assert!(rep.max_slack > 1.5, "slack {}", rep.max_slack);
            }
            if rep.soft {
                softs += 1;
                last_soft = k;
            }
            u = out.u.to_vec();
            simulate_step(&p, &mut x, &u);
        }
        assert_eq!(mpc.stats().soft_fallbacks, softs);
        assert!(
            softs >= 15,
            "needs ≥ 20 braking steps at 0.1 m/s per step, got {softs}"
        );
        assert!(
            last_soft < 40,
            "should recover feasibility, last soft step {last_soft}"
        );
        assert!(x[1].abs() <= 1.0 + 1e-6, "final v = {}", x[1]);
    }
}

#[test]
fn infeasible_without_fallback_is_an_error() {
    let p = double_integrator();
    let w = Weights {
        q: vec![0.0, 1.0],
        s: vec![0.0],
        r: vec![0.01],
    };
    let mut b = Bounds::unbounded(1, 2);
    b.u_min[0] = -1.0;
    b.u_max[0] = 1.0;
    b.y_max[1] = 1.0;
    let settings = MpcSettings {
        soft: None,
        ..MpcSettings::default()
    };
    let mut mpc = Mpc::new(&p, 20, 2, &w, &b, &settings).unwrap();
    let err = mpc
        .step(&[0.0, 3.0], &[0.0], Reference::Constant(&[0.0, 0.0]))
        .unwrap_err();
    assert!(
        matches!(err, MpcError::SolveFailed { step: 0, .. }),
        "{err}"
    );
    // an input already outside its bounds beyond the Δu reach: even the softened problem is
    // infeasible, and that is an error, not a clamp
    let mut b2 = b.clone();
    b2.du_min[0] = -0.1;
    b2.du_max[0] = 0.1;
    let mut mpc = Mpc::new(&p, 20, 2, &w, &b2, &MpcSettings::default()).unwrap();
    let err = mpc
        .step(&[0.0, 0.0], &[3.0], Reference::Constant(&[0.0, 0.0]))
        .unwrap_err();
    assert!(matches!(err, MpcError::SolveFailed { .. }), "{err}");
}

#[test]
fn bad_input_is_a_typed_error() {
    for backend in backends() {
        let p = double_integrator();
        let settings = MpcSettings {
            backend: backend.clone(),
            ..MpcSettings::default()
        };
        // all weights zero: H = 0 is not positive definite
        let zero = Weights {
            q: vec![0.0, 0.0],
            s: vec![0.0],
            r: vec![0.0],
        };
        let b = Bounds::unbounded(1, 2);
        assert!(
            matches!(
                Mpc::new(&p, 10, 2, &zero, &b, &settings),
                Err(MpcError::InvalidHessian { .. })
            ),
            "{}",
            backend.name()
        );
        let w = Weights {
            q: vec![1.0, 0.0],
            s: vec![0.0],
            r: vec![0.1],
        };
        assert!(matches!(
            Mpc::new(&p, 10, 11, &w, &b, &settings),
            Err(MpcError::InvalidHorizon { .. })
        ));
        let mut mpc = Mpc::new(&p, 10, 2, &w, &b, &settings).unwrap();
        let r = [0.0, 0.0];
        assert!(matches!(
            mpc.step(&[f64::NAN, 0.0], &[0.0], Reference::Constant(&r)),
            Err(MpcError::NonFinite { .. })
        ));
        assert!(matches!(
            mpc.step(&[0.0, 0.0], &[0.0, 1.0], Reference::Constant(&r)),
            Err(MpcError::Dimension { .. })
        ));
        assert!(matches!(
            mpc.step(&[0.0, 0.0], &[0.0], Reference::Trajectory(&[0.0; 3])),
            Err(MpcError::Dimension { .. })
        ));
        assert!(matches!(
            mpc.step(
                &[0.0, 0.0],
                &[0.0],
                Reference::Constant(&[f64::INFINITY, 0.0])
            ),
            Err(MpcError::NonFinite { .. })
        ));
        assert!(matches!(
            Mpc::new(
                &p,
                10,
                2,
                &w,
                &b,
                &MpcSettings {
                    soft: Some(SoftPenalty {
                        l1: f64::NAN,
                        quadratic: 1.0
                    }),
                    backend: backend.clone(),
                    reduce_rows: true,
                }
            ),
            // validated even though no output is constrained (no softened problem is built)
            Err(MpcError::InvalidSetting { .. })
        ));
        let mut bc = b.clone();
        bc.y_max[0] = 1.0;
        assert!(matches!(
            Mpc::new(
                &p,
                10,
                2,
                &w,
                &bc,
                &MpcSettings {
                    soft: Some(SoftPenalty {
                        l1: -1.0,
                        quadratic: 1.0
                    }),
                    backend,
                    reduce_rows: true,
                }
            ),
            Err(MpcError::InvalidSetting { .. })
        ));
        // the controller still works after the errors
        assert!(
            mpc.step(&[0.0, 0.0], &[0.0], Reference::Constant(&r))
                .is_ok()
        );
    }
}

#[test]
fn trajectory_reference_equal_to_constant_gives_the_same_move() {
    for backend in backends() {
        let p = mimo_with_feedthrough();
        let w = Weights {
            q: vec![1.0, 2.0, 0.1],
            s: vec![0.01, 0.0],
            r: vec![0.1, 0.2],
        };
        let mut b = Bounds::unbounded(2, 3);
        b.u_max = vec![0.3, 0.3];
        let settings = MpcSettings {
            backend,
            ..MpcSettings::default()
        };
        let mut mpc = Mpc::new(&p, 25, 4, &w, &b, &settings).unwrap();
        let r = [1.0, -0.5, 0.2];
        let traj: Vec<f64> = (0..25).flat_map(|_| r).collect();
        let u1 = mpc
            .step(&[0.1, 0.0, 0.0], &[0.0, 0.1], Reference::Constant(&r))
            .unwrap()
            .u
            .to_vec();
        let u2 = mpc
            .step(&[0.1, 0.0, 0.0], &[0.0, 0.1], Reference::Trajectory(&traj))
            .unwrap()
            .u
            .to_vec();
        for i in 0..2 {
            assert!((u1[i] - u2[i]).abs() < 1e-7);
        }
    }
}

/// A rate sum ([`RateSum`]) bounds the sum of two inputs' increments at every move: on a plant
/// whose acceleration is the sum of its two inputs, asked to move fast, every planned move sits
/// inside the sum's bound and the first on it (not on either input's wider box), both backends
/// agree, and without the row the same problem moves the sum further.
#[test]
fn rate_sum_bounds_the_sum_of_increments() {
    let a = faer::mat![[1.0, DT], [0.0, 1.0]];
    let h = 0.5 * DT * DT;
    let b = faer::mat![[h, h], [DT, DT]];
    let c = faer::mat![[1.0, 0.0], [0.0, 1.0]];
    let d = faer::mat![[0.0, 0.0], [0.0, 0.0]];
    let p = Plant::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref()).unwrap();
    let w = Weights {
        q: vec![10.0, 0.1],
        s: vec![1e-3, 2e-3],
        r: vec![1e-3, 1e-3],
    };
    let mut free = Bounds::unbounded(2, 2);
    free.du_min = vec![-1.0; 2];
    free.du_max = vec![1.0; 2];
    free.u_min = vec![-5.0; 2];
    free.u_max = vec![5.0; 2];
    let mut summed = free.clone();
    summed.du_sums.push(RateSum {
        inputs: vec![0, 1],
        min: -0.3,
        max: 0.3,
    });
    let (x0, u_prev, r) = ([-1.0, 0.0], [0.1, -0.05], [0.0, 0.0]);
    let mut firsts = Vec::new();
    for backend in backends() {
        let settings = MpcSettings {
            backend,
            ..MpcSettings::default()
        };
        let mut mpc = Mpc::new(&p, 20, 4, &w, &summed, &settings).unwrap();
        let out = mpc.step(&x0, &u_prev, Reference::Constant(&r)).unwrap();
        assert_eq!(out.report.status, QpStatus::Solved);
        let u = out.u.to_vec();
        let moves = mpc.moves().to_vec();
        for j in 0..4 {
            let s = moves[2 * j] + moves[2 * j + 1];
            assert!(s.abs() <= 0.3 + 1e-9, "move {j}: {s}");
        }
        let first = (u[0] - u_prev[0]) + (u[1] - u_prev[1]);
        assert!((first - 0.3).abs() < 1e-6, "{first}");
        firsts.push(u);
        let mut unsummed = Mpc::new(&p, 20, 4, &w, &free, &settings).unwrap();
        let out = unsummed
            .step(&x0, &u_prev, Reference::Constant(&r))
            .unwrap();
        let first = (out.u[0] - u_prev[0]) + (out.u[1] - u_prev[1]);
        assert!(first > 0.3 + 0.1, "{first}");
    }
    for (a, b) in firsts[0].iter().zip(&firsts[1]) {
        assert!((a - b).abs() < 1e-6, "{:?}", firsts);
    }
}
