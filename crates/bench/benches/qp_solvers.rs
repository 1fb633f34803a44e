//! Native dual active-set solver vs Clarabel on MPC-shaped QPs.
//!
//! The QP sequence comes from a closed loop on a small motion-platform-like plant (surge double
//! integrator and pitch integrator, 2 inputs), in Δu form with `Nc` moves over `Np` steps:
//! box rows on Δu, input rows (cumulative sums), and output rows `x, v, θ` at every prediction
//! step — at `(Np, Nc) = (570, 18)` that is n = 36 variables and m = 36 + 36 + 1710 = 1782
//! two-sided rows. The sequence is generated once with the native
//! solver, then replayed back to back (warm) by each backend.
//!
//! Run: `cargo bench -p mca-bench --bench qp_solvers`. Besides criterion's estimates it prints
//! median / p99 / max per-QP times of a plain replay loop (`QP_STATS=1` adds per-step work
//! counters, `QP_SMALL=1` skips the `(2000, 200)` case).

use criterion::{BenchmarkId, Criterion};
use faer::Mat;
use mca_mpc::clarabel_backend::{ClarabelSettings, ClarabelSolver};
use mca_mpc::native::{NativeSettings, NativeSolver};
use mca_mpc::{QpSolver, QpStatus};
use std::hint::black_box;
use std::time::{Duration, Instant};

const DT: f64 = 0.01;
const GRAV: f64 = 9.81;

/// The condensed problem: `H`, constraint rows, and the affine maps that give `g`, `lo`, `hi`
/// from the state `(x, v, θ, a_prev, ω_prev)` and the reference specific force.
struct Mpc {
    np: usize,
    nc: usize,
    h: Mat<f64>,
    a: Mat<f64>,
    /// Sensation rows `f(t) = a(t) + g θ(t)` (np × n), tracked with weight 1.
    gf: Mat<f64>,
    r_du: f64,
}

/// Simulates the plant for `np` steps from state `s = [x, v, θ, a, ω]` (inputs held at the
/// previous values plus the moves), returning outputs `x, v, θ, f` per step.
fn simulate(np: usize, nc: usize, s0: [f64; 5], du: &[f64], out: &mut [[f64; 4]]) {
    let [mut x, mut v, mut th, mut a, mut w] = s0;
    for t in 0..np {
        if t < nc {
            a += du[2 * t];
            w += du[2 * t + 1];
        }
        x += v * DT + 0.5 * a * DT * DT;
        v += a * DT;
        th += w * DT;
        out[t] = [x, v, th, a + GRAV * th];
    }
}

impl Mpc {
    fn new(np: usize, nc: usize) -> Self {
        let n = 2 * nc;
        let mut outs = vec![[0.0; 4]; np];
        // Columns of the prediction matrices by unit moves from the zero state.
        let mut gx = Mat::<f64>::zeros(3 * np, n);
        let mut gf = Mat::<f64>::zeros(np, n);
        let mut du = vec![0.0; n];
        for j in 0..n {
            du.iter_mut().for_each(|d| *d = 0.0);
            du[j] = 1.0;
            simulate(np, nc, [0.0; 5], &du, &mut outs);
            for t in 0..np {
                for k in 0..3 {
                    gx[(3 * t + k, j)] = outs[t][k];
                }
                gf[(t, j)] = outs[t][3];
            }
        }
        let r_du = 0.1;
        let q_pos = 1.0;
        // H = 2 (G_fᵀ G_f + q_pos G_xᵀ G_x (x rows only) + r I).
        let mut h = gf.transpose() * &gf;
        for j in 0..n {
            for i in 0..n {
                let mut s = 0.0;
                for t in 0..np {
                    s += gx[(3 * t, i)] * gx[(3 * t, j)];
                }
                h[(i, j)] = 2.0 * (h[(i, j)] + q_pos * s + if i == j { r_du } else { 0.0 });
            }
        }
        let m = 2 * n + 3 * np;
        let a = Mat::from_fn(m, n, |i, j| {
            if i < n {
                (i == j) as u8 as f64
            } else if i < 2 * n {
                let (t, k) = ((i - n) / 2, (i - n) % 2);
                ((j % 2 == k) && j / 2 <= t) as u8 as f64
            } else {
                gx[(i - 2 * n, j)]
            }
        });
        Self {
            np,
            nc,
            h,
            a,
            gf,
            r_du,
        }
    }

    fn n(&self) -> usize {
        2 * self.nc
    }

    /// Fills `g`, `lo`, `hi` for state `s` and a reference specific force held over the horizon.
    fn fill(&self, s: [f64; 5], f_ref: f64, g: &mut [f64], lo: &mut [f64], hi: &mut [f64]) {
        let (np, n) = (self.np, self.n());
        let mut free = vec![[0.0; 4]; np];
        simulate(np, self.nc, s, &vec![0.0; n], &mut free);
        for j in 0..n {
            let mut acc = 0.0;
            for t in 0..np {
                acc += self.gf[(t, j)] * (free[t][3] - f_ref);
                acc += self.a[(2 * n + 3 * t, j)] * free[t][0];
            }
            g[j] = 2.0 * acc;
        }
        let _ = self.r_du;
        for i in 0..n {
            let lim = if i % 2 == 0 {
                0.5
            } else {
                43.63 * DT * 0.01745
            };
            lo[i] = -lim;
            hi[i] = lim;
        }
        for i in 0..n {
            let (lim, prev) = if i % 2 == 0 {
                (35.0, s[3])
            } else {
                (2.35, s[4])
            };
            lo[n + i] = -lim - prev;
            hi[n + i] = lim - prev;
        }
        for t in 0..np {
            let lims = [0.15, 1.5, 0.1047];
            for k in 0..3 {
                let i = 2 * n + 3 * t + k;
                lo[i] = -lims[k] - free[t][k];
                hi[i] = lims[k] - free[t][k];
            }
        }
    }
}

/// A closed-loop QP sequence (g, lo, hi) of `steps` steps with the native solver.
fn sequence(mpc: &Mpc, steps: usize) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let (n, m) = (mpc.n(), mpc.a.nrows());
    let mut qp = NativeSolver::new(mpc.h.as_ref(), mpc.a.as_ref(), NativeSettings::default())
        .expect("valid QP");
    let mut s = [0.0; 5];
    let mut seq = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * DT;
        // Launch, cruise, braking: a smooth specific-force profile.
        let f_ref = 2.0 * (0.8 * t).sin() + if t > 1.0 { -1.5 } else { 0.0 };
        let (mut g, mut lo, mut hi) = (vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        mpc.fill(s, f_ref, &mut g, &mut lo, &mut hi);
        let info = qp.solve(&g, &lo, &hi).expect("valid data");
        assert_eq!(info.status, QpStatus::Solved, "step {k}");
        let du = [qp.solution()[0], qp.solution()[1]];
        let [x, v, th, a, w] = s;
        let a = a + du[0];
        let w = w + du[1];
        s = [
            x + v * DT + 0.5 * a * DT * DT,
            v + a * DT,
            th + w * DT,
            a,
            w,
        ];
        seq.push((g, lo, hi));
    }
    seq
}

fn percentiles(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    (q(0.5), q(0.99), *v.last().unwrap())
}

fn replay_stats<S: QpSolver>(qp: &mut S, seq: &[(Vec<f64>, Vec<f64>, Vec<f64>)], label: &str) {
    let mut times = Vec::with_capacity(seq.len());
    let mut iters = 0usize;
    let mut max_iters = 0usize;
    let mut active = 0usize;
    let mut not_solved = 0usize;
    for (g, lo, hi) in seq {
        let t0 = Instant::now();
        let info = qp.solve(g, lo, hi).expect("valid data");
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        iters += info.iterations;
        max_iters = max_iters.max(info.iterations);
        not_solved += (info.status != QpStatus::Solved) as usize;
        active += qp.active_set().len();
    }
    println!("{label}: max iterations {max_iters}, not solved {not_solved}");
    let (med, p99, max) = percentiles(times);
    println!(
        "{label}: {} QPs, median {med:.2} µs, p99 {p99:.2} µs, max {max:.2} µs, \
         mean iterations {:.2}, mean active rows {:.2}",
        seq.len(),
        iters as f64 / seq.len() as f64,
        active as f64 / seq.len() as f64
    );
}

fn main() {
    let mut c = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .configure_from_args();
    let only_small = std::env::var_os("QP_SMALL").is_some();
    for &(np, nc, steps, with_clarabel) in
        &[(570usize, 18usize, 400usize, true), (2000, 200, 300, false)]
    {
        if only_small && np > 570 {
            continue;
        }
        let mpc = Mpc::new(np, nc);
        let seq = sequence(&mpc, steps);
        let label = format!("Np{np}_Nc{nc}_n{}_m{}", mpc.n(), mpc.a.nrows());
        let mut group = c.benchmark_group("qp_replay");
        let mut native =
            NativeSolver::new(mpc.h.as_ref(), mpc.a.as_ref(), NativeSettings::default())
                .expect("valid QP");
        let mut k = 0usize;
        group.bench_function(BenchmarkId::new("native_warm", &label), |b| {
            b.iter(|| {
                let (g, lo, hi) = &seq[k % seq.len()];
                k += 1;
                black_box(native.solve(g, lo, hi).expect("valid data"))
            })
        });
        if with_clarabel {
            // Cold starts are far too slow at the largest size to sample them.
            let mut cold = NativeSolver::new(
                mpc.h.as_ref(),
                mpc.a.as_ref(),
                NativeSettings::default().warm_start(false),
            )
            .expect("valid QP");
            let mut k = 0usize;
            group.bench_function(BenchmarkId::new("native_cold", &label), |b| {
                b.iter(|| {
                    let (g, lo, hi) = &seq[k % seq.len()];
                    k += 1;
                    black_box(cold.solve(g, lo, hi).expect("valid data"))
                })
            });
            let mut cla =
                ClarabelSolver::new(mpc.h.as_ref(), mpc.a.as_ref(), ClarabelSettings::default())
                    .expect("valid QP");
            let mut k = 0usize;
            group.sample_size(10);
            group.bench_function(BenchmarkId::new("clarabel", &label), |b| {
                b.iter(|| {
                    let (g, lo, hi) = &seq[k % seq.len()];
                    k += 1;
                    black_box(cla.solve(g, lo, hi).expect("valid data"))
                })
            });
        }
        group.finish();
        let mut native =
            NativeSolver::new(mpc.h.as_ref(), mpc.a.as_ref(), NativeSettings::default())
                .expect("valid QP");
        println!("{label}: screening rank {}", native.screening_rank());
        if std::env::var_os("QP_STATS").is_some() {
            for (k, (g, lo, hi)) in seq.iter().enumerate() {
                let info = native.solve(g, lo, hi).expect("valid data");
                let st = native.stats();
                println!(
                    "step {k}: it {} active {} checks {} rows {} refreshes {}",
                    info.iterations,
                    native.active_set().len(),
                    st.checks,
                    st.rows_evaluated,
                    st.refreshes
                );
            }
            native.reset();
        }
        replay_stats(
            &mut native,
            &seq,
            &format!("native warm {label} (first pass)"),
        );
        replay_stats(
            &mut native,
            &seq,
            &format!("native warm {label} (second pass)"),
        );
        if with_clarabel {
            let mut cold = NativeSolver::new(
                mpc.h.as_ref(),
                mpc.a.as_ref(),
                NativeSettings::default().warm_start(false),
            )
            .expect("valid QP");
            replay_stats(&mut cold, &seq, &format!("native cold {label}"));
            let mut cla =
                ClarabelSolver::new(mpc.h.as_ref(), mpc.a.as_ref(), ClarabelSettings::default())
                    .expect("valid QP");
            replay_stats(&mut cla, &seq[..40], &format!("clarabel {label}"));
        }
    }
    c.final_summary();
}
