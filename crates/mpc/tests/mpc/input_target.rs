//! Input targets (`Condensed::add_input_target`, `Mpc::step_with_targets`): the gradient is
//! that of the explicit cost with `Σ (u_j − ū_j)ᵀ S (u_j − ū_j)`, the parametric fast path with
//! targets agrees with the generic path along a closed loop that activates constraints and the
//! softened fallback, and a heavy input weight with targets reproduces the targets.

use mca_mpc::{Condensed, Mpc, MpcSettings, Reference, Weights};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::common;
use common::{bounds, plant, weights};

/// The explicit cost `(R − Y)ᵀQ(R − Y) + Σ_j (u_j − ū_j)ᵀS(u_j − ū_j) + ΔUᵀRΔU`.
#[allow(clippy::too_many_arguments)]
fn explicit_cost(
    pb: &Condensed,
    w: &Weights,
    x0: &[f64],
    u_prev: &[f64],
    r: &[f64],
    target: &[f64],
    du: &[f64],
) -> f64 {
    let (nu, ny, np, nc) = (pb.nu(), pb.ny(), pb.np(), pb.nc());
    let mut y = vec![0.0; np * ny];
    pb.predict(x0, u_prev, du, &mut y).unwrap();
    let mut j = 0.0;
    for i in 0..np {
        for c in 0..ny {
            let e = r[c] - y[i * ny + c];
            j += w.q[c] * e * e;
        }
    }
    let mut u = u_prev.to_vec();
    for l in 0..nc {
        for b in 0..nu {
            u[b] += du[l * nu + b];
            let e = u[b] - target[l * nu + b];
            j += w.s[b] * e * e + w.r[b] * du[l * nu + b] * du[l * nu + b];
        }
    }
    j
}

#[test]
fn target_gradient_is_the_explicit_costs() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let p = plant();
    let w = Weights {
        s: vec![0.3, 0.7],
        ..weights()
    };
    let (np, nc) = (25, 6);
    let pb = Condensed::new(&p, np, nc, &w, &bounds()).unwrap();
    let n = pb.num_variables();
    let m = pb.num_constraints();
    for trial in 0..20 {
        let x0: Vec<f64> = (0..3).map(|_| rng.random_range(-0.3..0.3)).collect();
        let u_prev: Vec<f64> = (0..2).map(|_| rng.random_range(-0.5..0.5)).collect();
        let r: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let target: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let (mut g, mut lo, mut hi) = (vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        pb.fill(
            &x0,
            &u_prev,
            Reference::Constant(&r),
            &mut g,
            &mut lo,
            &mut hi,
        )
        .unwrap();
        pb.add_input_target(&target, &mut g).unwrap();
        let j0 = explicit_cost(&pb, &w, &x0, &u_prev, &r, &target, &vec![0.0; n]);
        let du: Vec<f64> = (0..n).map(|_| rng.random_range(-0.5..0.5)).collect();
        let j1 = explicit_cost(&pb, &w, &x0, &u_prev, &r, &target, &du);
        let h = pb.h();
        let mut quad = 0.0;
        for i in 0..n {
            for k in 0..n {
                quad += 0.5 * du[i] * h[(i, k)] * du[k];
            }
        }
        let lin: f64 = g.iter().zip(&du).map(|(a, b)| a * b).sum();
        assert!(
            (j1 - j0 - quad - lin).abs() < 1e-9 * (1.0 + j1.abs()),
            "trial {trial}: ΔJ = {} vs ½ΔUᵀHΔU + gᵀΔU = {}",
            j1 - j0,
            quad + lin
        );
    }
    // Typed errors for bad targets.
    let mut g = vec![0.0; n];
    assert!(pb.add_input_target(&vec![0.0; n - 1], &mut g).is_err());
    let mut bad = vec![0.0; n];
    bad[3] = f64::NAN;
    assert!(pb.add_input_target(&bad, &mut g).is_err());
    // Zero targets add exactly nothing.
    let before = g.clone();
    pb.add_input_target(&vec![0.0; n], &mut g).unwrap();
    assert_eq!(before, g);
}

#[test]
fn fast_path_with_targets_matches_generic_path_in_closed_loop() {
    let p = plant();
    let (np, nc) = (40, 5);
    let w = Weights {
        s: vec![0.5, 0.5],
        ..weights()
    };
    let b = bounds();
    let mut fast = Mpc::new(&p, np, nc, &w, &b, &MpcSettings::default()).unwrap();
    fast.enable_input_targets().unwrap();
    assert!(fast.uses_parametric());
    let mut slow = Mpc::new(&p, np, nc, &w, &b, &MpcSettings::default()).unwrap();
    slow.set_parametric(false);
    let mut x = vec![0.0; 3];
    let mut u = vec![0.0; 2];
    let mut xn = vec![0.0; 3];
    let mut target = vec![0.0; nc * 2];
    let (mut active, mut soft, mut moved) = (0, 0, 0.0f64);
    for k in 0..220 {
        if k == 150 {
            x[1] = 0.6; // beyond the velocity bound: the softened fallback runs
        }
        for l in 0..nc {
            let t = (k + l) as f64 * 0.05;
            target[l * 2] = 1.5 * t.sin();
            target[l * 2 + 1] = 0.8 * (0.7 * t).cos();
        }
        let r = [0.2, 0.0, 0.1];
        let a = fast
            .step_with_targets(&x, &u, Reference::Constant(&r), &target)
            .unwrap();
        let (ua, soft_a) = (a.u.to_vec(), a.report.soft);
        let bo = slow
            .step_with_targets(&x, &u, Reference::Constant(&r), &target)
            .unwrap();
        assert_eq!(soft_a, bo.report.soft, "step {k}");
        for (ea, eb) in ua.iter().zip(bo.u) {
            assert!((ea - eb).abs() < 1e-7, "step {k}: {ea} vs {eb}");
        }
        for (ea, eb) in fast.moves().iter().zip(slow.moves()) {
            assert!((ea - eb).abs() < 1e-7, "step {k}: moves {ea} vs {eb}");
        }
        active += usize::from(!fast.active_set().is_empty());
        soft += usize::from(soft_a);
        moved = moved.max((ua[0] - u[0]).abs());
        u.copy_from_slice(&ua);
        p.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
    }
    assert!(active > 20, "constraints active in only {active} steps");
    assert!(soft >= 1, "the softened fallback never ran");
    assert!(moved > 0.05, "the targets never moved the input ({moved})");
}

#[test]
fn heavy_input_weight_with_targets_reproduces_feasible_targets() {
    let p = plant();
    let (np, nc) = (30, 5);
    let mut b = bounds();
    // Only the input bounds: any target inside them is reachable.
    b.y_min = vec![f64::NEG_INFINITY; 3];
    b.y_max = vec![f64::INFINITY; 3];
    b.du_min = vec![f64::NEG_INFINITY; 2];
    b.du_max = vec![f64::INFINITY; 2];
    let w = Weights {
        s: vec![1e10, 1e10],
        ..weights()
    };
    let mut mpc = Mpc::new(&p, np, nc, &w, &b, &MpcSettings::default()).unwrap();
    mpc.enable_input_targets().unwrap();
    let target: Vec<f64> = (0..nc * 2).map(|i| 0.1 * i as f64 - 0.4).collect();
    let out = mpc
        .step_with_targets(
            &[0.1, -0.2, 0.05],
            &[0.3, -0.1],
            Reference::Constant(&[1.0, 0.0, 0.2]),
            &target,
        )
        .unwrap();
    for b in 0..2 {
        assert!(
            (out.u[b] - target[b]).abs() < 1e-7,
            "input {b}: {} vs target {}",
            out.u[b],
            target[b]
        );
    }
    let mut u = [0.3, -0.1];
    for (l, du) in mpc.moves().chunks(2).enumerate() {
        for b in 0..2 {
            u[b] += du[b];
            assert!(
                (u[b] - target[l * 2 + b]).abs() < 1e-7,
                "move {l} input {b}"
            );
        }
    }
}

#[test]
fn step_after_enabling_targets_is_the_plain_step() {
    let p = plant();
    let (w, b) = (weights(), bounds());
    let mut plain = Mpc::new(&p, 40, 5, &w, &b, &MpcSettings::default()).unwrap();
    let mut with = Mpc::new(&p, 40, 5, &w, &b, &MpcSettings::default()).unwrap();
    with.enable_input_targets().unwrap();
    let zeros = vec![0.0; 10];
    let mut x = vec![0.0; 3];
    let mut u = vec![0.0; 2];
    let mut xn = vec![0.0; 3];
    for k in 0..100 {
        let r = [if k < 50 { 1.0 } else { -1.0 }, 0.0, 0.2];
        let a = plain
            .step(&x, &u, Reference::Constant(&r))
            .unwrap()
            .u
            .to_vec();
        let bz = with
            .step_with_targets(&x, &u, Reference::Constant(&r), &zeros)
            .unwrap()
            .u
            .to_vec();
        let c = with
            .step(&x, &u, Reference::Constant(&r))
            .unwrap()
            .u
            .to_vec();
        for i in 0..2 {
            assert!(
                (a[i] - bz[i]).abs() < 1e-9,
                "step {k}: {} vs {}",
                a[i],
                bz[i]
            );
            assert!((a[i] - c[i]).abs() < 1e-9, "step {k}: {} vs {}", a[i], c[i]);
        }
        u.copy_from_slice(&a);
        p.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
    }
}
