//! Agreement of the native dual active-set solver with Clarabel and with a brute-force
//! active-set enumeration, on random strictly convex QPs (feasible, infeasible, degenerate),
//! warm-start sequences and bad input.

use faer::Mat;
use faer::prelude::Solve;
use mca_mpc::clarabel_backend::{ClarabelSettings, ClarabelSolver};
use mca_mpc::native::{NativeSettings, NativeSolver};
use mca_mpc::qp::objective;
use mca_mpc::{MpcError, QpSolver, QpStatus, Side};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

const INF: f64 = f64::INFINITY;

/// One QP instance.
#[derive(Clone, Debug)]
struct Qp {
    h: Mat<f64>,
    a: Mat<f64>,
    g: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// `H = BᵀB + δI`, well enough conditioned.
fn random_h(rng: &mut Xoshiro256PlusPlus, n: usize) -> Mat<f64> {
    let b = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    let delta = rng.random_range(0.1..1.0);
    Mat::from_fn(n, n, |i, j| {
        let mut s = if i == j { delta } else { 0.0 };
        for k in 0..n {
            s += b[(k, i)] * b[(k, j)];
        }
        s
    })
}

/// A feasible QP around a known point `z0`, with a mix of row kinds and degenerate rows.
fn feasible_qp(seed: u64, n: usize, m: usize) -> Qp {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let h = random_h(&mut rng, n);
    let mut a = Mat::from_fn(m, n, |_, _| rng.random_range(-1.0..1.0));
    // Degenerate rows: duplicates, scaled copies, zero rows, sums of two rows.
    for i in 0..m {
        if i > 0 {
            match rng.random_range(0..10) {
                0 => {
                    let src = rng.random_range(0..i);
                    for j in 0..n {
                        a[(i, j)] = a[(src, j)];
                    }
                }
                1 => {
                    let src = rng.random_range(0..i);
                    let s = rng.random_range(-3.0..3.0);
                    for j in 0..n {
                        a[(i, j)] = s * a[(src, j)];
                    }
                }
                2 => {
                    for j in 0..n {
                        a[(i, j)] = 0.0;
                    }
                }
                3 if i > 1 => {
                    let (p, q) = (rng.random_range(0..i), rng.random_range(0..i));
                    for j in 0..n {
                        a[(i, j)] = a[(p, j)] + a[(q, j)];
                    }
                }
                _ => {}
            }
        }
    }
    let z0: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut lo = vec![0.0; m];
    let mut hi = vec![0.0; m];
    // Equality rows must be consistent: allow at most a few, on independent-looking rows.
    let mut n_eq = 0;
    for i in 0..m {
        let c: f64 = (0..n).map(|j| a[(i, j)] * z0[j]).sum();
        let (l, u) = match rng.random_range(0..8) {
            0 => (c - rng.random_range(0.0..1.0), INF),
            1 => (-INF, c + rng.random_range(0.0..1.0)),
            2 => (-INF, INF),
            3 => (c - 1e-6, c + 1e-6),
            4 if n_eq + 1 < n => {
                n_eq += 1;
                (c, c)
            }
            _ => (
                c - rng.random_range(0.0..1.0),
                c + rng.random_range(0.0..1.0),
            ),
        };
        lo[i] = l;
        hi[i] = u;
    }
    // Pull the unconstrained optimum far away so that many rows are active.
    let far: Vec<f64> = (0..n).map(|_| rng.random_range(-5.0..5.0)).collect();
    let g: Vec<f64> = (0..n)
        .map(|i| -(0..n).map(|j| h[(i, j)] * far[j]).sum::<f64>())
        .collect();
    Qp { h, a, g, lo, hi }
}

/// A QP with contradicting rows: row `k` is a positive combination of rows `i` and `j` whose
/// bound cannot be met given theirs (possibly `i == j`, a plain duplicate with disjoint bounds).
fn infeasible_qp(seed: u64, n: usize, m: usize) -> Qp {
    let mut q = feasible_qp(seed, n, m.max(3));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x9e37_79b9);
    let m = q.lo.len();
    let i = rng.random_range(0..m);
    let j = rng.random_range(0..m);
    let k = loop {
        let k = rng.random_range(0..m);
        if k != i && k != j {
            break k;
        }
    };
    // Make rows i, j non-zero with finite upper bounds, and row k = a_i + a_j with a lower bound
    // above hi_i + hi_j.
    for r in [i, j] {
        if (0..n).all(|c| q.a[(r, c)] == 0.0) {
            q.a[(r, 0)] = 1.0;
        }
        q.lo[r] = -INF;
        q.hi[r] = rng.random_range(-1.0..1.0);
    }
    let gap = rng.random_range(0.01..1.0);
    for c in 0..n {
        q.a[(k, c)] = q.a[(i, c)] + if i == j { 0.0 } else { q.a[(j, c)] };
    }
    let bound = if i == j { q.hi[i] } else { q.hi[i] + q.hi[j] };
    q.lo[k] = bound + gap;
    q.hi[k] = INF;
    // Other rows may now clash too; that only makes it more infeasible.
    q
}

fn max_violation(q: &Qp, z: &[f64]) -> f64 {
    let (m, n) = (q.a.nrows(), q.a.ncols());
    let mut worst = 0.0_f64;
    for i in 0..m {
        let v: f64 = (0..n).map(|j| q.a[(i, j)] * z[j]).sum();
        worst = worst.max(q.lo[i] - v).max(v - q.hi[i]);
    }
    worst
}

/// KKT check of the native solution from its own multipliers: stationarity and signs.
fn kkt_residual(q: &Qp, s: &NativeSolver) -> f64 {
    let n = q.h.nrows();
    let z = s.solution();
    let mut r: Vec<f64> = (0..n)
        .map(|i| q.g[i] + (0..n).map(|j| q.h[(i, j)] * z[j]).sum::<f64>())
        .collect();
    for (ac, &l) in s.active_set().iter().zip(s.multipliers()) {
        match ac.side {
            Side::Upper => assert!(l >= -1e-9, "upper multiplier {l}"),
            Side::Lower => assert!(l <= 1e-9, "lower multiplier {l}"),
            Side::Equality => {}
        }
        for j in 0..n {
            r[j] += l * q.a[(ac.row, j)];
        }
    }
    r.iter().fold(0.0_f64, |a, b| a.max(b.abs()))
}

fn solvers(q: &Qp) -> (NativeSolver, ClarabelSolver) {
    // Half of the random cases (by the parity of m + n) also run the optional subspace
    // screening tier, so both check paths are held to the same answers.
    let screen = (q.a.nrows() + q.a.ncols()) % 2 == 0;
    let settings = NativeSettings::default().subspace_screening(screen);
    let nat = NativeSolver::new(q.h.as_ref(), q.a.as_ref(), settings).expect("native set-up");
    let cla = ClarabelSolver::new(q.h.as_ref(), q.a.as_ref(), ClarabelSettings::default())
        .expect("clarabel set-up");
    (nat, cla)
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

proptest! {
    #![proptest_config(config(128, 0x5eed_0001))]

    #[test]
    fn feasible_qps_agree(seed in any::<u64>(), n in 1usize..10, m in 0usize..30) {
        let q = feasible_qp(seed, n, m);
        let (mut nat, mut cla) = solvers(&q);
        let a = nat.solve(&q.g, &q.lo, &q.hi).unwrap();
        let b = cla.solve(&q.g, &q.lo, &q.hi).unwrap();
        prop_assert_eq!(a.status, QpStatus::Solved);
        prop_assert_eq!(b.status, QpStatus::Solved);
        prop_assert!(max_violation(&q, nat.solution()) <= 1e-8,
            "violation {}", max_violation(&q, nat.solution()));
        prop_assert!(rel_close(a.objective, b.objective, 1e-6),
            "objective native {} clarabel {}", a.objective, b.objective);
        let obj = objective(q.h.as_ref(), &q.g, nat.solution());
        prop_assert!(rel_close(a.objective, obj, 1e-9));
        prop_assert!(kkt_residual(&q, &nat) <= 1e-7, "kkt {}", kkt_residual(&q, &nat));
    }

    #[test]
    fn infeasible_qps_detected(seed in any::<u64>(), n in 1usize..8, m in 3usize..20) {
        let q = infeasible_qp(seed, n, m);
        let (mut nat, mut cla) = solvers(&q);
        let a = nat.solve(&q.g, &q.lo, &q.hi).unwrap();
        let b = cla.solve(&q.g, &q.lo, &q.hi).unwrap();
        prop_assert_eq!(a.status, QpStatus::Infeasible);
        prop_assert_eq!(b.status, QpStatus::Infeasible);
    }

    #[test]
    fn warm_sequence_equals_cold(seed in any::<u64>(), n in 2usize..10, m in 5usize..40) {
        let q = feasible_qp(seed, n, m);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed.wrapping_add(7));
        let dg: Vec<f64> = (0..n).map(|_| rng.random_range(-0.2..0.2)).collect();
        let db: Vec<f64> = (0..m).map(|_| rng.random_range(-0.02..0.02)).collect();
        let (mut warm, _) = solvers(&q);
        let mut cold = NativeSolver::new(q.h.as_ref(), q.a.as_ref(),
            NativeSettings::default().warm_start(false)).unwrap();
        let (mut g, mut lo, mut hi) = (q.g.clone(), q.lo.clone(), q.hi.clone());
        for _ in 0..25 {
            for (gi, d) in g.iter_mut().zip(&dg) { *gi += d; }
            for i in 0..m {
                // Shift both sides by the same amount: stays feasible around z0 + shift.
                if lo[i] != hi[i] { lo[i] += db[i]; hi[i] += db[i]; }
            }
            let a = warm.solve(&g, &lo, &hi).unwrap();
            let b = cold.solve(&g, &lo, &hi).unwrap();
            prop_assert_eq!(a.status, b.status);
            if a.status == QpStatus::Solved {
                prop_assert!(rel_close(a.objective, b.objective, 1e-9),
                    "warm {} cold {}", a.objective, b.objective);
                for (x, y) in warm.solution().iter().zip(cold.solution()) {
                    prop_assert!((x - y).abs() <= 1e-6 * (1.0 + x.abs()), "{x} vs {y}");
                }
                let qq = Qp { h: q.h.clone(), a: q.a.clone(), g: g.clone(), lo: lo.clone(), hi: hi.clone() };
                prop_assert!(max_violation(&qq, warm.solution()) <= 1e-8);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Brute force: enumerate every assignment of (inactive / lower / upper) to the rows, solve the
// equality-constrained QP by its KKT system, keep the best primal-feasible point.
// ---------------------------------------------------------------------------------------------

fn brute_force(q: &Qp) -> Option<(f64, Vec<f64>)> {
    let (m, n) = (q.a.nrows(), q.a.ncols());
    let mut best: Option<(f64, Vec<f64>)> = None;
    let total = 3usize.pow(m as u32);
    for code in 0..total {
        let mut c = code;
        let mut rows = Vec::new();
        let mut b = Vec::new();
        let mut ok = true;
        for i in 0..m {
            let s = c % 3;
            c /= 3;
            match s {
                1 if q.lo[i].is_finite() => {
                    rows.push(i);
                    b.push(q.lo[i]);
                }
                2 if q.hi[i].is_finite() && q.hi[i] != q.lo[i] => {
                    rows.push(i);
                    b.push(q.hi[i]);
                }
                0 => {}
                _ => ok = false,
            }
        }
        if !ok || rows.len() > n {
            continue;
        }
        let k = rows.len();
        let dim = n + k;
        let kkt = Mat::from_fn(dim, dim, |r, s| match (r < n, s < n) {
            (true, true) => q.h[(r, s)],
            (true, false) => q.a[(rows[s - n], r)],
            (false, true) => q.a[(rows[r - n], s)],
            (false, false) => 0.0,
        });
        let rhs = Mat::from_fn(dim, 1, |r, _| if r < n { -q.g[r] } else { b[r - n] });
        let sol = kkt.full_piv_lu().solve(&rhs);
        // Residual check (singular systems give garbage).
        let mut res = 0.0_f64;
        for r in 0..dim {
            let mut s = -rhs[(r, 0)];
            for t in 0..dim {
                s += kkt[(r, t)] * sol[(t, 0)];
            }
            res = res.max(s.abs());
        }
        let finite = (0..dim).all(|r| sol[(r, 0)].is_finite());
        if !finite || res.is_nan() || res >= 1e-9 {
            continue;
        }
        let z: Vec<f64> = (0..n).map(|i| sol[(i, 0)]).collect();
        if max_violation(q, &z) > 1e-9 {
            continue;
        }
        let obj = objective(q.h.as_ref(), &q.g, &z);
        if best.as_ref().is_none_or(|(bo, _)| obj < *bo) {
            best = Some((obj, z));
        }
    }
    best
}

proptest! {
    #![proptest_config(config(96, 0x5eed_0002))]

    #[test]
    fn matches_brute_force(seed in any::<u64>(), n in 1usize..4, m in 1usize..7) {
        let q = feasible_qp(seed, n, m);
        let (mut nat, _) = solvers(&q);
        let a = nat.solve(&q.g, &q.lo, &q.hi).unwrap();
        prop_assert_eq!(a.status, QpStatus::Solved);
        let (obj, z) = brute_force(&q).expect("a feasible QP has a KKT point");
        prop_assert!(rel_close(a.objective, obj, 1e-8), "native {} brute {}", a.objective, obj);
        for (x, y) in nat.solution().iter().zip(&z) {
            prop_assert!((x - y).abs() <= 1e-6 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
}

/// A degenerate vertex: box `z ≤ 1` plus `Σz ≤ n` and duplicated box rows, all active at
/// `z = 1`; more active rows than variables.
#[test]
fn degenerate_vertex_many_active() {
    let n = 6;
    let m = 2 * n + 1;
    let h = Mat::from_fn(n, n, |i, j| if i == j { 2.0 } else { 0.1 });
    let a = Mat::from_fn(m, n, |i, j| {
        if i < n {
            (i == j) as u8 as f64
        } else if i < 2 * n {
            2.0 * ((i - n == j) as u8 as f64)
        } else {
            1.0
        }
    });
    let mut lo = vec![-INF; m];
    let mut hi = vec![1.0; m];
    for i in n..2 * n {
        hi[i] = 2.0;
        lo[i] = -2.0;
    }
    hi[2 * n] = n as f64;
    lo[2 * n] = -INF;
    let g = vec![-100.0; n];
    let q = Qp { h, a, g, lo, hi };
    let (mut nat, mut cla) = solvers(&q);
    let x = nat.solve(&q.g, &q.lo, &q.hi).unwrap();
    let y = cla.solve(&q.g, &q.lo, &q.hi).unwrap();
    assert_eq!(x.status, QpStatus::Solved);
    assert_eq!(y.status, QpStatus::Solved);
    for v in nat.solution() {
        assert!((v - 1.0).abs() < 1e-12);
    }
    assert!(rel_close(x.objective, y.objective, 1e-6));
    assert!(nat.active_set().len() <= n);
    assert!(kkt_residual(&q, &nat) < 1e-9);
}

/// MPC-like structure at a moderate size: box rows on z, cumulative-sum rows, dense rows.
#[test]
fn mpc_like_problem_agrees() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(42);
    let n = 24;
    let dense = 200;
    let m = 2 * n + dense;
    let h = random_h(&mut rng, n);
    let a = Mat::from_fn(m, n, |i, j| {
        if i < n {
            (i == j) as u8 as f64
        } else if i < 2 * n {
            ((j <= i - n) && (j % 2 == (i - n) % 2)) as u8 as f64
        } else {
            ((i * 31 + j * 17) % 13) as f64 / 13.0 - 0.4
        }
    });
    let mut lo = vec![-0.3; m];
    let mut hi = vec![0.3; m];
    for i in n..2 * n {
        lo[i] = -1.0;
        hi[i] = 1.0;
    }
    for i in 2 * n..m {
        lo[i] = -0.5;
        hi[i] = 0.5;
    }
    let (_, mut cla) = solvers(&Qp {
        h: h.clone(),
        a: a.clone(),
        g: vec![],
        lo: vec![],
        hi: vec![],
    });
    let mut nat = NativeSolver::new(
        h.as_ref(),
        a.as_ref(),
        NativeSettings::default().subspace_screening(true),
    )
    .unwrap();
    // The dense rows have low rank: the subspace screening tier is in use.
    assert!(nat.screening_rank() > 0);
    let mut evaluated = 0;
    for step in 0..20 {
        let g: Vec<f64> = (0..n)
            .map(|i| 10.0 * ((step as f64) * 0.3 + i as f64).sin())
            .collect();
        let x = nat.solve(&g, &lo, &hi).unwrap();
        let y = cla.solve(&g, &lo, &hi).unwrap();
        assert_eq!(x.status, QpStatus::Solved);
        assert_eq!(y.status, QpStatus::Solved);
        assert!(
            rel_close(x.objective, y.objective, 1e-6),
            "step {step}: {} vs {}",
            x.objective,
            y.objective
        );
        let q = Qp {
            h: h.clone(),
            a: a.clone(),
            g: g.clone(),
            lo: lo.clone(),
            hi: hi.clone(),
        };
        assert!(max_violation(&q, nat.solution()) <= 1e-8);
        evaluated += nat.stats().rows_evaluated;
    }
    assert!(evaluated > 0);
}

#[test]
fn unconstrained_and_free_rows() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let h = random_h(&mut rng, 4);
    let a = Mat::from_fn(3, 4, |i, j| (i + j) as f64);
    let g = vec![1.0, -2.0, 0.5, 3.0];
    let mut empty = NativeSolver::new(
        h.as_ref(),
        Mat::<f64>::zeros(0, 4).as_ref(),
        NativeSettings::default(),
    )
    .unwrap();
    let e = empty.solve(&g, &[], &[]).unwrap();
    let (mut nat, mut cla) = solvers(&Qp {
        h: h.clone(),
        a,
        g: vec![],
        lo: vec![],
        hi: vec![],
    });
    let x = nat.solve(&g, &[-INF; 3], &[INF; 3]).unwrap();
    let y = cla.solve(&g, &[-INF; 3], &[INF; 3]).unwrap();
    assert_eq!(e.status, QpStatus::Solved);
    assert_eq!(x.status, QpStatus::Solved);
    assert_eq!(y.status, QpStatus::Solved);
    // H z = −g.
    for i in 0..4 {
        let r: f64 = g[i] + (0..4).map(|j| h[(i, j)] * nat.solution()[j]).sum::<f64>();
        assert!(r.abs() < 1e-12);
    }
    assert!(rel_close(x.objective, e.objective, 1e-14));
    assert!(rel_close(x.objective, y.objective, 1e-9));
    assert!(nat.active_set().is_empty());
}

fn bad_input_cases<S: QpSolver>(s: &mut S) {
    let (n, m) = (s.num_variables(), s.num_constraints());
    let g = vec![0.0; n];
    let lo = vec![-1.0; m];
    let hi = vec![1.0; m];
    assert!(matches!(
        s.solve(&g[..n - 1], &lo, &hi),
        Err(MpcError::Dimension { .. })
    ));
    assert!(matches!(
        s.solve(&g, &lo[..m - 1], &hi),
        Err(MpcError::Dimension { .. })
    ));
    assert!(matches!(
        s.solve(&g, &lo, &hi[..m - 1]),
        Err(MpcError::Dimension { .. })
    ));
    let mut gn = g.clone();
    gn[1] = f64::NAN;
    assert!(matches!(
        s.solve(&gn, &lo, &hi),
        Err(MpcError::NonFinite { index: 1, .. })
    ));
    gn[1] = INF;
    assert!(matches!(
        s.solve(&gn, &lo, &hi),
        Err(MpcError::NonFinite { .. })
    ));
    let mut l2 = lo.clone();
    l2[2] = f64::NAN;
    assert!(matches!(
        s.solve(&g, &l2, &hi),
        Err(MpcError::NonFinite { index: 2, .. })
    ));
    l2[2] = INF;
    assert!(matches!(
        s.solve(&g, &l2, &hi),
        Err(MpcError::NonFinite { .. })
    ));
    let mut h2 = hi.clone();
    h2[0] = f64::NAN;
    assert!(matches!(
        s.solve(&g, &lo, &h2),
        Err(MpcError::NonFinite { index: 0, .. })
    ));
    h2[0] = -2.0;
    assert!(matches!(
        s.solve(&g, &lo, &h2),
        Err(MpcError::InvertedBounds { row: 0, .. })
    ));
    // Still usable after errors.
    assert_eq!(s.solve(&g, &lo, &hi).unwrap().status, QpStatus::Solved);
}

#[test]
fn bad_input_is_a_typed_error() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let h = random_h(&mut rng, 3);
    let a = Mat::from_fn(4, 3, |i, j| ((i * 3 + j) % 5) as f64 - 2.0);
    let (mut nat, mut cla) = solvers(&Qp {
        h: h.clone(),
        a: a.clone(),
        g: vec![],
        lo: vec![],
        hi: vec![],
    });
    bad_input_cases(&mut nat);
    bad_input_cases(&mut cla);

    let ns = || NativeSettings::default();
    let cs = || ClarabelSettings::default();
    let non_square = Mat::<f64>::zeros(3, 2);
    let mut non_sym = h.clone();
    non_sym[(0, 1)] += 1e-3;
    let indefinite = Mat::from_fn(3, 3, |i, j| if i == j { 1.0 - i as f64 } else { 0.0 });
    let mut nan_h = h.clone();
    nan_h[(2, 2)] = f64::NAN;
    for bad in [&non_square, &non_sym, &indefinite] {
        assert!(matches!(
            NativeSolver::new(bad.as_ref(), a.as_ref(), ns()),
            Err(MpcError::InvalidHessian { .. })
        ));
        assert!(matches!(
            ClarabelSolver::new(bad.as_ref(), a.as_ref(), cs()),
            Err(MpcError::InvalidHessian { .. })
        ));
    }
    assert!(matches!(
        NativeSolver::new(nan_h.as_ref(), a.as_ref(), ns()),
        Err(MpcError::NonFinite { .. })
    ));
    let a_wrong = Mat::<f64>::zeros(4, 2);
    assert!(matches!(
        NativeSolver::new(h.as_ref(), a_wrong.as_ref(), ns()),
        Err(MpcError::Dimension { .. })
    ));
    assert!(matches!(
        ClarabelSolver::new(h.as_ref(), a_wrong.as_ref(), cs()),
        Err(MpcError::Dimension { .. })
    ));
    let mut a_nan = a.clone();
    a_nan[(1, 1)] = f64::NEG_INFINITY;
    assert!(matches!(
        NativeSolver::new(h.as_ref(), a_nan.as_ref(), ns()),
        Err(MpcError::NonFinite { .. })
    ));
    assert!(matches!(
        ClarabelSolver::new(h.as_ref(), a_nan.as_ref(), cs()),
        Err(MpcError::NonFinite { .. })
    ));
}

#[test]
fn reset_gives_cold_start() {
    let q = feasible_qp(99, 8, 30);
    let (mut nat, _) = solvers(&q);
    let first = nat.solve(&q.g, &q.lo, &q.hi).unwrap();
    let again = nat.solve(&q.g, &q.lo, &q.hi).unwrap();
    // Warm start from the optimal working set needs no working-set change.
    assert_eq!(again.iterations, 0);
    nat.reset();
    let cold = nat.solve(&q.g, &q.lo, &q.hi).unwrap();
    assert_eq!(cold.iterations, first.iterations);
    assert!(rel_close(cold.objective, first.objective, 1e-12));
}
