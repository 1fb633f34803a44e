//! Re-weighting (`Condensed::with_weights`, `Mpc::with_weights`, `MpcTemplate`) against fresh
//! builds with the new weights: the same QP data, the same closed loop (fast path, generic
//! path, softened fallback, both backends) and the same errors.

use mca_mpc::{
    Backend, Bounds, Condensed, Mpc, MpcError, MpcSettings, MpcTemplate, Plant, Reference, Weights,
};
use proptest::prelude::*;
use rand::{Rng, RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::common;
use common::{bounds, plant, random_plant, random_weights, weights};

fn inf_norm(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |a, b| a.max(b.abs()))
}

/// `‖a − b‖∞ ≤ tol · max(‖b‖∞, floor)`, with a message naming `what`.
fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64, floor: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = inf_norm(b.iter().copied()).max(floor);
    let diff = inf_norm(a.iter().zip(b).map(|(x, y)| x - y));
    assert!(
        diff <= tol * scale,
        "{what}: max difference {diff:e} > {tol:e} × {scale:e}"
    );
}

fn mat_entries(m: faer::MatRef<'_, f64>) -> Vec<f64> {
    (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)]))
        .collect()
}

/// H, g (constant and trajectory reference), lo, hi and A of `a` and `b` on random data.
fn assert_same_qp(a: &Condensed, b: &Condensed, rng: &mut impl Rng) {
    assert_eq!(a.weights(), b.weights());
    assert_close("H", &mat_entries(a.h()), &mat_entries(b.h()), 1e-10, 0.0);
    assert_eq!(mat_entries(a.a()), mat_entries(b.a()), "A");
    let (n, m) = (b.num_variables(), b.num_constraints());
    let (nx, nu, ny, np) = (b.nx(), b.nu(), b.ny(), b.np());
    let buf = || (vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    let (mut ga, mut la, mut ha) = buf();
    let (mut gb, mut lb, mut hb) = buf();
    for trial in 0..4 {
        let mut r =
            |k: usize| -> Vec<f64> { (0..k).map(|_| rng.random_range(-1.0..1.0)).collect() };
        let (x0, u_prev) = (r(nx), r(nu));
        let refs = if trial % 2 == 0 { r(ny) } else { r(np * ny) };
        let reference = if trial % 2 == 0 {
            Reference::Constant(&refs)
        } else {
            Reference::Trajectory(&refs)
        };
        a.fill(&x0, &u_prev, reference, &mut ga, &mut la, &mut ha)
            .unwrap();
        b.fill(&x0, &u_prev, reference, &mut gb, &mut lb, &mut hb)
            .unwrap();
        // g is a sum of terms of the size of H times the data: scale by ‖H‖ too.
        let floor = inf_norm(mat_entries(b.h()));
        assert_close("g", &ga, &gb, 1e-10, floor);
        // The bounds do not depend on the weights: computed from the same shared data.
        assert_eq!(la, lb, "lo");
        assert_eq!(ha, hb, "hi");
    }
}

/// Random plant, horizons (including `Nc = 1` and `Nc = Np`) and two sets of weights.
fn random_case(seed: u64) -> (Plant, usize, usize, Weights, Weights, Bounds) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let (nx, nu, ny) = (
        rng.random_range(1..6),
        rng.random_range(1..4),
        rng.random_range(1..5),
    );
    let p = random_plant(&mut rng, nx, nu, ny);
    let np = rng.random_range(1..40);
    let nc = match seed % 3 {
        0 => 1,
        1 => np,
        _ => rng.random_range(1..=np),
    };
    let w0 = random_weights(&mut rng, nu, ny);
    let w1 = random_weights(&mut rng, nu, ny);
    let mut b = Bounds::unbounded(nu, ny);
    b.u_min = vec![-1.0; nu];
    b.u_max = vec![1.0; nu];
    b.y_min[0] = -0.5;
    b.y_max[ny - 1] = 0.8;
    (p, np, nc, w0, w1, b)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// `with_weights` (once, and chained) equals `Condensed::new` with the new weights.
    #[test]
    fn condensed_with_weights_equals_a_fresh_build(seed in any::<u64>()) {
        let (p, np, nc, w0, w1, b) = random_case(seed);
        let base = Condensed::new(&p, np, nc, &w0, &b).unwrap();
        let re = base.with_weights(&w1).unwrap();
        let fresh = Condensed::new(&p, np, nc, &w1, &b).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5eed);
        assert_same_qp(&re, &fresh, &mut rng);
        prop_assert!(re.shares_prediction_with(&base));
        prop_assert!(!fresh.shares_prediction_with(&base));
        // back to the first weights, from the re-weighted problem (the basis is shared)
        let back = re.with_weights(&w0).unwrap();
        assert_same_qp(&back, &base, &mut rng);
        prop_assert!(back.shares_prediction_with(&base));
    }
}

/// Steps `mpcs` side by side on the same closed loop (the first one's input is applied); a kick
/// beyond the velocity bound at `kick` makes the hard QP infeasible. Every controller must give
/// the first one's input to 1e-9, its whole move sequence to 1e-7 and the same fallback flag.
/// Returns the numbers of steps with an active set and with the fallback.
fn lockstep(
    p: &Plant,
    mpcs: &mut [Mpc],
    steps: usize,
    kick: Option<(usize, usize)>,
) -> (usize, usize) {
    let (nx, nu, ny) = (p.nx(), p.nu(), p.ny());
    let mut x = vec![0.0; nx];
    let mut u = vec![0.0; nu];
    let mut xn = vec![0.0; nx];
    let (mut active, mut soft) = (0, 0);
    let mut u0 = vec![0.0; nu];
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let mut r = vec![0.0; ny];
    for k in 0..steps {
        if let Some((at, state)) = kick {
            if k == at {
                x[state] = 0.6;
            }
        }
        if k % 40 == 0 {
            r.iter_mut().for_each(|v| *v = rng.random_range(-1.5..1.5));
        }
        let mut soft0 = false;
        let mut active0 = false;
        let mut moves0 = Vec::new();
        for (i, mpc) in mpcs.iter_mut().enumerate() {
            let out = mpc.step(&x, &u, Reference::Constant(&r)).unwrap();
            let (ui, si) = (out.u.to_vec(), out.report.soft);
            if i == 0 {
                u0.copy_from_slice(&ui);
                soft0 = si;
                active0 = !mpc.active_set().is_empty();
                moves0 = mpc.moves().to_vec();
            } else {
                assert_eq!(si, soft0, "controller {i}, step {k}: fallback");
                for (a, b) in ui.iter().zip(&u0) {
                    assert!(
                        (a - b).abs() <= 1e-9,
                        "controller {i}, step {k}: {a} vs {b}"
                    );
                }
                // The whole move sequence too, to the solver's tolerance: the later moves of a
                // softened step sit within `primal_tol` (1e-9) of bounds that are active to
                // rounding, where two equally valid stops differ by ~1e-8. (The active sets
                // may differ by such a row, with a zero multiplier: not compared.)
                for (a, b) in mpc.moves().iter().zip(&moves0) {
                    assert!(
                        (a - b).abs() <= 1e-7,
                        "controller {i}, step {k}: ΔU {a} vs {b}"
                    );
                }
            }
        }
        active += usize::from(active0);
        soft += usize::from(soft0);
        u.copy_from_slice(&u0);
        p.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
    }
    (active, soft)
}

/// The re-weighted controllers (from an `Mpc` and from its template) against `Mpc::new` with
/// the new weights: the common plant (the presolve drops rows, a kick forces the fallback),
/// parametric fast path on and off.
#[test]
fn mpc_with_weights_equals_a_fresh_controller_in_closed_loop() {
    let p = plant();
    let b = bounds();
    let w1 = Weights {
        q: vec![4.0, 0.5, 2.0],
        s: vec![1e-2, 0.0],
        r: vec![5e-2, 1e-3],
    };
    for parametric in [true, false] {
        let (np, nc) = (60, 10);
        let base = Mpc::new(&p, np, nc, &weights(), &b, &MpcSettings::default()).unwrap();
        let fresh = Mpc::new(&p, np, nc, &w1, &b, &MpcSettings::default()).unwrap();
        let re = base.with_weights(&w1).unwrap();
        let via_template = base.template().with_weights(&w1).unwrap();
        // the kept rows are reused (and are those of a fresh presolve)
        assert!(fresh.kept_rows().is_some());
        assert_eq!(re.kept_rows(), fresh.kept_rows());
        assert_eq!(via_template.solver_rows(), fresh.solver_rows());
        assert!(re.problem().shares_prediction_with(base.problem()));
        assert!(
            via_template
                .problem()
                .shares_prediction_with(base.problem())
        );
        assert_eq!(re.problem().weights(), &w1);
        let mut mpcs = [fresh, re, via_template];
        for m in &mut mpcs {
            m.set_parametric(parametric);
            assert_eq!(m.uses_parametric(), parametric);
        }
        let (active, soft) = lockstep(&p, &mut mpcs, 300, Some((200, 1)));
        assert!(active > 50, "constraints active in only {active} steps");
        assert!(soft >= 1, "the softened fallback never ran");
        let stats = mpcs[0].stats();
        assert!(mpcs.iter().all(|m| m.stats() == stats));
    }
}

/// A random plant (no row dropped, no fallback), several seeds, and a re-weighted copy of a
/// re-weighted copy.
#[test]
fn random_plants_reweighted_twice_equal_fresh_controllers() {
    let mut activity = 0;
    for seed in 0..6u64 {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(100 + seed);
        let (nx, nu, ny) = (3 + (seed as usize % 3), 1 + (seed as usize % 2), 3);
        let p = random_plant(&mut rng, nx, nu, ny);
        let (w0, w1, w2) = (
            random_weights(&mut rng, nu, ny),
            random_weights(&mut rng, nu, ny),
            random_weights(&mut rng, nu, ny),
        );
        let mut b = Bounds::unbounded(nu, ny);
        b.u_min = vec![-0.6; nu];
        b.u_max = vec![0.6; nu];
        b.du_min[0] = -0.2;
        b.du_max[0] = 0.2;
        b.y_min[0] = -0.7;
        b.y_max[0] = 0.7;
        b.y_max[1] = 0.9;
        let (np, nc) = (30 + 5 * seed as usize, 2 + seed as usize);
        let s = MpcSettings::default();
        let fresh = Mpc::new(&p, np, nc, &w2, &b, &s).unwrap();
        let base = Mpc::new(&p, np, nc, &w0, &b, &s).unwrap();
        let twice = base.with_weights(&w1).unwrap().with_weights(&w2).unwrap();
        assert!(twice.problem().shares_prediction_with(base.problem()));
        let mut rng2 = Xoshiro256PlusPlus::seed_from_u64(seed);
        assert_same_qp(twice.problem(), fresh.problem(), &mut rng2);
        let (active, _) = lockstep(&p, &mut [fresh, twice], 300, None);
        activity += active;
    }
    assert!(
        activity > 100,
        "constraints active in only {activity} steps"
    );
}

/// Same with the Clarabel backend (generic path only; its softened solver is built from the
/// kept soft rows).
#[test]
fn clarabel_backend_reweights_too() {
    let p = plant();
    let b = bounds();
    let s = MpcSettings {
        backend: Backend::clarabel(),
        ..MpcSettings::default()
    };
    let w1 = Weights {
        q: vec![4.0, 0.5, 2.0],
        s: vec![1e-2, 0.0],
        r: vec![5e-2, 1e-3],
    };
    let base = Mpc::new(&p, 40, 4, &weights(), &b, &s).unwrap();
    let mut fresh = Mpc::new(&p, 40, 4, &w1, &b, &s).unwrap();
    let mut re = base.with_weights(&w1).unwrap();
    assert_eq!(re.backend_name(), "clarabel");
    assert_eq!(re.kept_rows(), fresh.kept_rows());
    let mut x = vec![0.0; 3];
    let mut u = vec![0.0; 2];
    let mut xn = vec![0.0; 3];
    let mut soft = 0;
    for k in 0..120 {
        if k == 90 {
            x[1] = 0.6;
        }
        let r = if k < 60 {
            [1.0, 0.0, 0.5]
        } else {
            [-1.0, 0.0, 0.0]
        };
        let a = fresh.step(&x, &u, Reference::Constant(&r)).unwrap();
        let (ua, sa) = (a.u.to_vec(), a.report.soft);
        let bo = re.step(&x, &u, Reference::Constant(&r)).unwrap();
        assert_eq!(sa, bo.report.soft, "step {k}");
        for (ea, eb) in ua.iter().zip(bo.u) {
            assert!((ea - eb).abs() < 1e-6, "step {k}: {ea} vs {eb}");
        }
        soft += usize::from(sa);
        u.copy_from_slice(&ua);
        p.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
    }
    assert!(soft >= 1, "the softened fallback never ran");
}

/// Bad weights give the errors of a fresh build: `Condensed::new`'s for invalid weights, the
/// backend's for a singular `H`.
#[test]
fn bad_weights_give_the_errors_of_a_fresh_build() {
    let p = plant();
    let b = bounds();
    let s = MpcSettings::default();
    let base = Mpc::new(&p, 30, 5, &weights(), &b, &s).unwrap();
    let template = base.template();
    let mut bad = Vec::new();
    let mut w = weights();
    w.q[1] = -1.0;
    bad.push(w);
    let mut w = weights();
    w.r[0] = f64::NAN;
    bad.push(w);
    let mut w = weights();
    w.s = vec![0.0; 3];
    bad.push(w);
    let mut w = weights();
    w.q.pop();
    bad.push(w);
    // H = 0 exactly: not positive definite
    bad.push(Weights {
        q: vec![0.0; 3],
        s: vec![0.0; 2],
        r: vec![0.0; 2],
    });
    for w in &bad {
        let fresh_c = Condensed::new(&p, 30, 5, w, &b);
        let re_c = base.problem().with_weights(w);
        let fresh = Mpc::new(&p, 30, 5, w, &b, &s).unwrap_err();
        let re = base.with_weights(w).unwrap_err();
        let via_template = template.with_weights(w).unwrap_err();
        // (Debug strings: the NaN weight makes `==` false even for equal errors)
        let same = |a: &MpcError, b: &MpcError| format!("{a:?}") == format!("{b:?}");
        assert!(same(&re, &fresh), "{w:?}: {re:?} vs {fresh:?}");
        assert!(
            same(&via_template, &fresh),
            "{w:?}: {via_template:?} vs {fresh:?}"
        );
        match (fresh_c, re_c) {
            (Ok(_), Ok(_)) => assert!(matches!(fresh, MpcError::InvalidHessian { .. })),
            (Err(a), Err(b)) => assert!(same(&a, &b), "{w:?}: {a:?} vs {b:?}"),
            (a, b) => panic!("{w:?}: fresh {a:?} vs re-weighted {b:?}"),
        }
    }
    // Singular but not zero: no S, no R and no weight on the tilt, the only output input 1
    // reaches — the rows of H for input 1 vanish.
    let w = Weights {
        q: vec![1.0, 1.0, 0.0],
        s: vec![0.0, 0.0],
        r: vec![0.0, 0.0],
    };
    let fresh = Mpc::new(&p, 30, 5, &w, &b, &s).unwrap_err();
    let re = base.with_weights(&w).unwrap_err();
    assert!(
        matches!(fresh, MpcError::InvalidHessian { .. }),
        "{fresh:?}"
    );
    assert!(matches!(re, MpcError::InvalidHessian { .. }), "{re:?}");
    // the base controller is untouched by the failed attempts
    let mut again = base.with_weights(&weights()).unwrap();
    let out = again
        .step(&[0.0; 3], &[0.0; 2], Reference::Constant(&[0.2, 0.0, 0.0]))
        .unwrap();
    assert!(out.report.status.is_solved());
}

/// The template is `Send + Sync`: one per horizon, shared by threads building re-weighted
/// controllers, gives what a fresh build gives.
#[test]
fn template_is_shared_between_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<MpcTemplate>();
    assert_send_sync::<Condensed>();
    let p = plant();
    let b = bounds();
    let s = MpcSettings::default();
    let problem = Condensed::new(&p, 50, 8, &weights(), &b).unwrap();
    let template = MpcTemplate::new(problem, &s).unwrap();
    assert_eq!(
        template.kept_rows(),
        Mpc::new(&p, 50, 8, &weights(), &b, &s).unwrap().kept_rows()
    );
    let candidates: Vec<Weights> = (0..4)
        .map(|i| Weights {
            q: vec![1.0 + i as f64, 0.1, 1.0],
            s: vec![1e-3, 1e-3 * (i + 1) as f64],
            r: vec![1e-2, 1e-2 / (i + 1) as f64],
        })
        .collect();
    let moves: Vec<Vec<f64>> = std::thread::scope(|sc| {
        let handles: Vec<_> = candidates
            .iter()
            .map(|w| {
                let t = &template;
                sc.spawn(move || {
                    let mut mpc = t.with_weights(w).unwrap();
                    mpc.step(
                        &[0.1, 0.0, 0.0],
                        &[0.0; 2],
                        Reference::Constant(&[0.4, 0.0, 0.2]),
                    )
                    .unwrap();
                    mpc.moves().to_vec()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (w, mv) in candidates.iter().zip(&moves) {
        let mut fresh = Mpc::new(&p, 50, 8, w, &b, &s).unwrap();
        fresh
            .step(
                &[0.1, 0.0, 0.0],
                &[0.0; 2],
                Reference::Constant(&[0.4, 0.0, 0.2]),
            )
            .unwrap();
        for (a, e) in mv.iter().zip(fresh.moves()) {
            assert!((a - e).abs() < 1e-9, "{a} vs {e}");
        }
    }
    // build() is the template's own controller
    let mut own = template.build().unwrap();
    let mut fresh = Mpc::new(&p, 50, 8, &weights(), &b, &s).unwrap();
    let r = [0.4, 0.0, 0.2];
    let a = own
        .step(&[0.0; 3], &[0.0; 2], Reference::Constant(&r))
        .unwrap()
        .u
        .to_vec();
    let e = fresh
        .step(&[0.0; 3], &[0.0; 2], Reference::Constant(&r))
        .unwrap();
    assert_eq!(a, e.u, "same weights, same data: bit for bit");
}

/// One controller per candidate is enough for several drives: after `reset` a controller
/// gives, bit for bit, the inputs of a fresh one (only its statistics keep counting).
#[test]
fn reset_controller_replays_a_fresh_one_bit_for_bit() {
    let p = plant();
    let b = bounds();
    let run = |mpc: &mut Mpc, seed: u64| -> Vec<f64> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut x = vec![0.0; 3];
        let mut u = vec![0.0; 2];
        let mut xn = vec![0.0; 3];
        let mut r = [0.0; 3];
        let mut out = Vec::new();
        for k in 0..250 {
            if k % 30 == 0 {
                r.iter_mut().for_each(|v| *v = rng.random_range(-1.5..1.5));
            }
            if k == 180 {
                x[1] = 0.6; // the fallback
            }
            let s = mpc.step(&x, &u, Reference::Constant(&r)).unwrap();
            u.copy_from_slice(s.u);
            out.extend_from_slice(&u);
            p.step(&x, &u, &mut xn).unwrap();
            x.copy_from_slice(&xn);
        }
        out
    };
    let base = Mpc::new(&p, 60, 10, &weights(), &b, &MpcSettings::default()).unwrap();
    let w1 = Weights {
        q: vec![4.0, 0.5, 2.0],
        s: vec![1e-2, 0.0],
        r: vec![5e-2, 1e-3],
    };
    let mut reused = base.with_weights(&w1).unwrap();
    let first = run(&mut reused, 1);
    reused.reset();
    let second = run(&mut reused, 2);
    let mut fresh = base.with_weights(&w1).unwrap();
    assert_eq!(run(&mut fresh, 2), second);
    assert_ne!(first, second);
}
