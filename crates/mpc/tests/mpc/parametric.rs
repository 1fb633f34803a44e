//! The parametric fast path (`NativeSolver::solve_shifted`, used by `Mpc::step` for a constant
//! reference) against the generic path (`Condensed::fill` + `QpSolver::solve`): same solution,
//! same active set, on single QPs and along closed loops that activate constraints.

use faer::Mat;
use mca_mpc::native::{NativeSettings, NativeSolver};
use mca_mpc::{Mpc, MpcSettings, QpSolver, Reference};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::common;
use common::{bounds, plant, weights};

#[test]
fn solve_shifted_equals_solve_on_random_qps() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let (n, m) = (6, 20);
    let r = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    let h = Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| r[(k, i)] * r[(k, j)]).sum::<f64>() + if i == j { 0.5 } else { 0.0 }
    });
    let a = Mat::from_fn(m, n, |_, _| rng.random_range(-1.0..1.0));
    let mut plain = NativeSolver::new(h.as_ref(), a.as_ref(), NativeSettings::default()).unwrap();
    let mut shifted = plain.clone();
    let mut mw = vec![0.0; m];
    for trial in 0..50 {
        let g: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let lo: Vec<f64> = (0..m)
            .map(|i| {
                if i % 5 == 0 {
                    f64::NEG_INFINITY
                } else {
                    rng.random_range(-1.0..-0.1)
                }
            })
            .collect();
        let hi: Vec<f64> = (0..m).map(|_| rng.random_range(0.1..1.0)).collect();
        let ip = plain.solve(&g, &lo, &hi).unwrap();
        // w₀ = −L⁻¹g, blo = lo − M w₀, bhi = hi − M w₀
        let mut w0: Vec<f64> = g.iter().map(|v| -v).collect();
        shifted.apply_l_inv(&mut w0).unwrap();
        shifted.constraint_values(&w0, &mut mw).unwrap();
        let blo: Vec<f64> = lo.iter().zip(&mw).map(|(l, c)| l - c).collect();
        let bhi: Vec<f64> = hi.iter().zip(&mw).map(|(h, c)| h - c).collect();
        let is = shifted.solve_shifted(&w0, &blo, &bhi).unwrap();
        assert_eq!(ip.status, is.status, "trial {trial}");
        for (a, b) in plain.solution().iter().zip(shifted.solution()) {
            assert!((a - b).abs() < 1e-9, "trial {trial}: {a} vs {b}");
        }
        assert!((ip.objective - is.objective).abs() < 1e-9 * (1.0 + ip.objective.abs()));
        let mut sa: Vec<_> = plain.active_set().to_vec();
        let mut sb: Vec<_> = shifted.active_set().to_vec();
        sa.sort_by_key(|c| c.row);
        sb.sort_by_key(|c| c.row);
        assert_eq!(sa, sb, "trial {trial}");
    }
    // bad data is a typed error, not a panic
    assert!(
        shifted
            .solve_shifted(&[0.0; 5], &[0.0; 20], &[1.0; 20])
            .is_err()
    );
    assert!(
        shifted
            .solve_shifted(&[f64::NAN; 6], &[0.0; 20], &[1.0; 20])
            .is_err()
    );
    assert!(
        shifted
            .solve_shifted(&[0.0; 6], &[1.0; 20], &[0.0; 20])
            .is_err()
    );
    assert!(shifted.apply_l_inv(&mut [0.0; 3]).is_err());
    assert!(shifted.constraint_values(&[0.0; 6], &mut [0.0; 3]).is_err());
}

/// Runs the same closed loop with both paths (a kick at step 150 makes the hard QP infeasible,
/// so the softened fallback runs); returns the numbers of steps with an active set and of
/// softened steps.
fn closed_loop_agreement(np: usize, nc: usize) -> (usize, usize) {
    let p = plant();
    let (w, b) = (weights(), bounds());
    let mut fast = Mpc::new(&p, np, nc, &w, &b, &MpcSettings::default()).unwrap();
    let mut slow = Mpc::new(&p, np, nc, &w, &b, &MpcSettings::default()).unwrap();
    assert!(fast.uses_parametric());
    slow.set_parametric(false);
    assert!(!slow.uses_parametric());
    let mut x = vec![0.0; 3];
    let mut u = vec![0.0; 2];
    let mut xn = vec![0.0; 3];
    let (mut active, mut soft) = (0, 0);
    for k in 0..200 {
        if k == 150 {
            x[1] = 0.6; // beyond the velocity bound 0.4, which one step cannot undo
        }
        let r = if k < 80 {
            [1.0, 0.0, 0.5]
        } else if k < 140 {
            [-1.0, 0.0, -0.5]
        } else {
            [0.0, 0.0, 0.0]
        };
        let a = fast.step(&x, &u, Reference::Constant(&r)).unwrap();
        let (ua, soft_a) = (a.u.to_vec(), a.report.soft);
        let bo = slow.step(&x, &u, Reference::Constant(&r)).unwrap();
        assert_eq!(soft_a, bo.report.soft, "step {k}");
        for (ea, eb) in ua.iter().zip(bo.u) {
            assert!((ea - eb).abs() < 1e-7, "step {k}: {ea} vs {eb}");
        }
        for (ea, eb) in fast.moves().iter().zip(slow.moves()) {
            assert!((ea - eb).abs() < 1e-7, "step {k}: moves {ea} vs {eb}");
        }
        if !fast.active_set().is_empty() {
            active += 1;
        }
        if soft_a {
            soft += 1;
        }
        u.copy_from_slice(&ua);
        p.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
    }
    (active, soft)
}

#[test]
fn mpc_parametric_path_matches_generic_path_in_closed_loop() {
    for (np, nc) in [(40, 4), (60, 10)] {
        let (active, soft) = closed_loop_agreement(np, nc);
        assert!(
            active > 20,
            "({np},{nc}): constraints active in only {active} steps"
        );
        assert!(soft >= 1, "({np},{nc}): the softened fallback never ran");
    }
}

#[test]
fn trajectory_reference_and_bad_input_still_work_with_parametric_on() {
    let p = plant();
    let mut mpc = Mpc::new(&p, 30, 5, &weights(), &bounds(), &MpcSettings::default()).unwrap();
    assert!(mpc.uses_parametric());
    let traj = vec![0.2; 30 * 3];
    let out = mpc
        .step(&[0.0; 3], &[0.0; 2], Reference::Trajectory(&traj))
        .unwrap();
    assert!(out.report.status.is_solved());
    assert!(
        mpc.step(
            &[f64::NAN, 0.0, 0.0],
            &[0.0; 2],
            Reference::Constant(&[0.0; 3])
        )
        .is_err()
    );
    assert!(
        mpc.step(&[0.0; 3], &[0.0; 2], Reference::Constant(&[0.0; 2]))
            .is_err()
    );
    assert!(
        mpc.step(
            &[0.0; 3],
            &[0.0; 2],
            Reference::Constant(&[0.0, f64::INFINITY, 0.0])
        )
        .is_err()
    );
    // the Clarabel backend has no parametric path
    let settings = MpcSettings {
        backend: mca_mpc::Backend::clarabel(),
        ..MpcSettings::default()
    };
    let mut c = Mpc::new(&p, 30, 5, &weights(), &bounds(), &settings).unwrap();
    assert!(!c.uses_parametric());
    c.set_parametric(true);
    assert!(!c.uses_parametric());
}

/// The fast path recovers only the first move during `step`; `moves` recovers the rest later,
/// and it is the sequence of the last *successful* step even after a failed one.
#[test]
fn moves_after_a_failed_step_are_those_of_the_last_successful_step() {
    let p = plant();
    let settings = MpcSettings {
        soft: None,
        ..MpcSettings::default()
    };
    let mk = || Mpc::new(&p, 30, 5, &weights(), &bounds(), &settings).unwrap();
    let (mut a, mut b) = (mk(), mk());
    let r = [0.3, 0.0, 0.1];
    let x_ok = [0.1, 0.05, 0.0];
    let ua = a
        .step(&x_ok, &[0.0; 2], Reference::Constant(&r))
        .unwrap()
        .u
        .to_vec();
    b.step(&x_ok, &[0.0; 2], Reference::Constant(&r)).unwrap();
    let expected = b.moves().to_vec();
    assert!(expected.iter().any(|v| v.abs() > 1e-6));
    // far beyond the velocity bound: the hard QP is infeasible, no fallback → an error
    assert!(
        a.step(&[0.0, 5.0, 0.0], &ua, Reference::Constant(&r))
            .is_err()
    );
    for (x, y) in a.moves().iter().zip(&expected) {
        assert!((x - y).abs() < 1e-12, "{x} vs {y}");
    }
}
