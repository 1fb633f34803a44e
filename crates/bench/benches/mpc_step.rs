//! Per-step cost of the MPC (fill g / bounds + warm-started QP solve) and set-up cost, on an
//! MCA-like plant (7 states, 2 inputs, 5 outputs of which 3 constrained) over the paper's horizons.
//!
//! The per-step bench replays a recorded closed-loop sequence `(x0, u_prev, reference)` back to
//! back, so the warm start sees what it would see in the loop. After criterion, a plain replay
//! prints the median, p99 and max per-step time and how often constraints were active.
//!
//! Run: `cargo bench -p mca-bench --bench mpc_step`; `MPC_REWEIGHT_ONLY=1` prints only what a
//! weight-tuning candidate costs (`Mpc::new` against `Mpc::with_weights`).

use criterion::{BenchmarkId, Criterion};
use faer::Mat;
use mca_mpc::{Backend, Bounds, Condensed, Mpc, MpcSettings, Plant, Reference, Weights};
use std::hint::black_box;
use std::time::{Duration, Instant};

#[path = "common/mca_plants.rs"]
mod mca_plants;
use mca_plants::{
    bounds, mca_like_plant, mca_tilt_plant, reference, tilt_bounds, tilt_weights, weights,
};

const HORIZONS: [(usize, usize); 5] = [(300, 3), (450, 9), (570, 18), (1000, 50), (2000, 200)];
const RECORD_STEPS: usize = 1000;

struct Record {
    x: Vec<[f64; 7]>,
    u: Vec<[f64; 2]>,
    r: Vec<[f64; 5]>,
    active_steps: usize,
    soft_steps: usize,
}

fn record(plant: &Plant, mpc: &mut Mpc) -> Record {
    let mut x = [0.0; 7];
    let mut u = [0.0; 2];
    let mut xn = [0.0; 7];
    let mut rec = Record {
        x: Vec::new(),
        u: Vec::new(),
        r: Vec::new(),
        active_steps: 0,
        soft_steps: 0,
    };
    for k in 0..RECORD_STEPS {
        let r = reference(k);
        rec.x.push(x);
        rec.u.push(u);
        rec.r.push(r);
        let out = mpc.step(&x, &u, Reference::Constant(&r)).unwrap();
        if out.report.soft {
            rec.soft_steps += 1;
        }
        u.copy_from_slice(out.u);
        if !mpc.active_set().is_empty() {
            rec.active_steps += 1;
        }
        plant.step(&x, &u, &mut xn).unwrap();
        x = xn;
    }
    rec
}

/// Native settings; `MPC_REFRESH=f` and `MPC_SCREEN_TOL=t` override the screening knobs;
/// `MPC_SUBSPACE=1` switches the optional subspace screening tier on.
fn settings() -> MpcSettings {
    MpcSettings {
        backend: Backend::Native(native_settings()),
        reduce_rows: reduce_rows(),
        ..MpcSettings::default()
    }
}

fn native_settings() -> mca_mpc::native::NativeSettings {
    let mut ns = mca_mpc::native::NativeSettings::default()
        .subspace_screening(std::env::var("MPC_SUBSPACE").is_ok_and(|v| v == "1"));
    if let Some(v) = std::env::var("MPC_REFRESH")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        ns = ns.refresh_fraction(v);
    }
    if let Some(v) = std::env::var("MPC_SCREEN_TOL")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        ns = ns.screen_tol(v);
    }
    ns
}

/// `MPC_NO_REDUCE=1` switches the exact row presolve off (`MpcSettings::reduce_rows`).
fn reduce_rows() -> bool {
    std::env::var("MPC_NO_REDUCE").map_or(true, |v| v != "1")
}

/// One controller per horizon with its recorded closed loop, built once and shared by the
/// benches.
struct Case {
    np: usize,
    nc: usize,
    mpc: Mpc,
    rec: Record,
    setup_ms: f64,
}

/// The horizons to run: `MPC_HORIZONS=570x18,2000x200` selects some, default all.
fn horizons() -> Vec<(usize, usize)> {
    match std::env::var("MPC_HORIZONS") {
        Ok(v) => v
            .split(',')
            .filter_map(|h| {
                let (a, b) = h.split_once('x')?;
                Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
            })
            .collect(),
        Err(_) => HORIZONS.to_vec(),
    }
}

/// Replay passes over the recorded loop (`MPC_REPEATS`, default 2).
fn repeats() -> usize {
    std::env::var("MPC_REPEATS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2)
}

fn cases(plant: &Plant) -> Vec<Case> {
    horizons()
        .iter()
        .map(|&(np, nc)| {
            let t0 = Instant::now();
            let mut mpc = Mpc::new(plant, np, nc, &weights(), &bounds(), &settings()).unwrap();
            // MPC_GENERIC=1: the generic path (fill + QpSolver::solve), for comparison.
            mpc.set_parametric(std::env::var_os("MPC_GENERIC").is_none());
            let setup_ms = t0.elapsed().as_secs_f64() * 1e3;
            let rec = record(plant, &mut mpc);
            Case {
                np,
                nc,
                mpc,
                rec,
                setup_ms,
            }
        })
        .collect()
}

fn bench_step(c: &mut Criterion, cases: &mut [Case]) {
    let mut group = c.benchmark_group("mpc_step_native");
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(3));
    group.warm_up_time(Duration::from_secs(1));
    for case in cases.iter_mut() {
        let (np, nc) = (case.np, case.nc);
        let (mpc, rec) = (&mut case.mpc, &case.rec);
        let mut i = 0usize;
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("Np{np}_Nc{nc}")),
            &(np, nc),
            |bch, _| {
                bch.iter(|| {
                    let k = i % RECORD_STEPS;
                    i += 1;
                    let out = mpc
                        .step(&rec.x[k], &rec.u[k], Reference::Constant(&rec.r[k]))
                        .unwrap();
                    black_box(out.u[0]);
                })
            },
        );
    }
    group.finish();
}

fn bench_setup(c: &mut Criterion) {
    let plant = mca_like_plant();
    let mut group = c.benchmark_group("mpc_setup");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(3));
    group.warm_up_time(Duration::from_millis(500));
    for (np, nc) in horizons() {
        group.bench_with_input(
            BenchmarkId::new("condensed", format!("Np{np}_Nc{nc}")),
            &(np, nc),
            |bch, &(np, nc)| {
                bch.iter(|| {
                    black_box(Condensed::new(&plant, np, nc, &weights(), &bounds()).unwrap())
                })
            },
        );
    }
    group.finish();
}

/// Plain replay: per-step percentiles, set-up of the whole controller, activity of the
/// constraints.
fn replay_report(plant: &Plant, cases: &mut [Case]) {
    println!();
    println!(
        "replay of a {RECORD_STEPS}-step closed loop, native backend, per step = fill + solve (warm)"
    );
    println!(
        "{:>12} {:>6} {:>6} {:>6} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9} {:>6} {:>6} {:>6} {:>9} {:>9}",
        "(Np,Nc)",
        "n",
        "m",
        "m_solv",
        "median_us",
        "p99_us",
        "max_us",
        "setup_ms",
        "cond_ms",
        "active%",
        "soft",
        "it_med",
        "it_p99",
        "best_med",
        "best_p99"
    );
    for case in cases.iter_mut() {
        let (np, nc, setup_ms) = (case.np, case.nc, case.setup_ms);
        let t0 = Instant::now();
        let cond = Condensed::new(plant, np, nc, &weights(), &bounds()).unwrap();
        let cond_ms = t0.elapsed().as_secs_f64() * 1e3;
        let t1 = Instant::now();
        let keep = if reduce_rows() {
            mca_mpc::presolve::kept_rows(&cond).unwrap()
        } else {
            (0..cond.num_constraints()).collect()
        };
        let presolve_ms = t1.elapsed().as_secs_f64() * 1e3;
        let a_kept = faer::Mat::from_fn(keep.len(), cond.num_variables(), |i, j| {
            cond.a()[(keep[i], j)]
        });
        let t1 = Instant::now();
        let hard = mca_mpc::native::NativeSolver::new(cond.h(), a_kept.as_ref(), native_settings())
            .unwrap();
        let hard_ms = t1.elapsed().as_secs_f64() * 1e3;
        eprintln!(
            "({np},{nc}) set-up parts: presolve {presolve_ms:.1} ms ({} of {} rows kept), \
             hard native solver {hard_ms:.1} ms (screening rank {})",
            keep.len(),
            cond.num_constraints(),
            hard.screening_rank(),
        );
        drop(hard);
        let (mpc, rec) = (&mut case.mpc, &case.rec);
        let mut times = Vec::with_capacity(repeats() * RECORD_STEPS);
        let mut iters = Vec::with_capacity(repeats() * RECORD_STEPS);
        let (mut evals, mut refreshes) = (0usize, 0usize);
        for _ in 0..repeats() {
            for k in 0..RECORD_STEPS {
                let t = Instant::now();
                let out = mpc
                    .step(&rec.x[k], &rec.u[k], Reference::Constant(&rec.r[k]))
                    .unwrap();
                black_box(out.u[0]);
                times.push(t.elapsed().as_secs_f64() * 1e6);
                iters.push(out.report.iterations);
                if let Some(st) = mpc.native_stats() {
                    evals += st.rows_evaluated;
                    refreshes += st.refreshes;
                }
            }
        }
        // Per step, the fastest of the passes: robust to preemption on a loaded machine.
        let mut best: Vec<f64> = (0..RECORD_STEPS)
            .map(|k| {
                (0..repeats())
                    .map(|r| times[r * RECORD_STEPS + k])
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        best.sort_by(f64::total_cmp);
        times.sort_by(f64::total_cmp);
        iters.sort_unstable();
        let nsteps = (repeats() * RECORD_STEPS) as f64;
        eprintln!(
            "({np},{nc}): per step {:.1} rows evaluated exactly, {:.3} full refreshes, mean {:.2} us",
            evals as f64 / nsteps,
            refreshes as f64 / nsteps,
            times.iter().sum::<f64>() / times.len() as f64
        );
        let pct = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
        println!(
            "{:>12} {:>6} {:>6} {:>6} {:>10.2} {:>10.2} {:>10.2} {:>10.1} {:>9.1} {:>9.1} {:>6} {:>6} {:>6} {:>9.2} {:>9.2}",
            format!("({np},{nc})"),
            cond.num_variables(),
            cond.num_constraints(),
            mpc.solver_rows(),
            pct(0.5),
            pct(0.99),
            times[times.len() - 1],
            setup_ms,
            cond_ms,
            100.0 * rec.active_steps as f64 / RECORD_STEPS as f64,
            rec.soft_steps,
            iters[iters.len() / 2],
            iters[(iters.len() - 1) * 99 / 100],
            best[(RECORD_STEPS - 1) / 2],
            best[(RECORD_STEPS - 1) * 99 / 100]
        );
    }
}

/// Data filling alone (no solve) at each horizon, on the recorded sequence.
fn bench_fill(c: &mut Criterion, cases: &[Case]) {
    let mut group = c.benchmark_group("mpc_fill_only");
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(2));
    group.warm_up_time(Duration::from_millis(500));
    for case in cases {
        let (np, nc, rec) = (case.np, case.nc, &case.rec);
        let prob = case.mpc.problem();
        let (n, m) = (prob.num_variables(), prob.num_constraints());
        let (mut g, mut lo, mut hi) = (vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        let mut i = 0usize;
        group.bench_function(
            BenchmarkId::from_parameter(format!("Np{np}_Nc{nc}")),
            |bch| {
                bch.iter(|| {
                    let k = i % RECORD_STEPS;
                    i += 1;
                    prob.fill(
                        &rec.x[k],
                        &rec.u[k],
                        Reference::Constant(&rec.r[k]),
                        &mut g,
                        &mut lo,
                        &mut hi,
                    )
                    .unwrap();
                    black_box(lo[m - 1]);
                })
            },
        );
    }
    group.finish();
}

/// The plants of the re-weighting measurements: name, plant, weights, bounds.
fn reweight_plants() -> Vec<(&'static str, Plant, Weights, Bounds)> {
    vec![
        ("nu2ny5", mca_like_plant(), weights(), bounds()),
        ("nu3ny6", mca_tilt_plant(), tilt_weights(), tilt_bounds()),
    ]
}

/// Horizons of the re-weighting measurements (`MPC_REWEIGHT_HORIZONS`, default 300x3,570x18).
fn reweight_horizons() -> Vec<(usize, usize)> {
    match std::env::var("MPC_REWEIGHT_HORIZONS") {
        Ok(v) => v
            .split(',')
            .filter_map(|h| {
                let (a, b) = h.split_once('x')?;
                Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
            })
            .collect(),
        Err(_) => vec![(300, 3), (570, 18)],
    }
}

/// Weight candidates as a log-scaled tuner proposes them: every weight of `base` times
/// `10^u`, `u` uniform in [−1, 1] (zeros stay zero), from a fixed seed.
fn candidates(base: &Weights, k: usize) -> Vec<Weights> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(2024);
    let mut scale = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .map(|x| x * 10f64.powf(rng.random_range(-1.0..1.0)))
            .collect()
    };
    (0..k)
        .map(|_| Weights {
            q: scale(&base.q),
            s: scale(&base.s),
            r: scale(&base.r),
        })
        .collect()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[(v.len() - 1) / 2]
}

/// Runs the 1,000-step closed loop of `record` with `mpc`, timing every step; returns the
/// applied inputs and the per-step times (µs).
fn timed_loop(
    plant: &Plant,
    mpc: &mut Mpc,
    r_of: impl Fn(usize) -> Vec<f64>,
) -> (Vec<f64>, Vec<f64>) {
    let (nx, nu) = (plant.nx(), plant.nu());
    let (mut x, mut u, mut xn) = (vec![0.0; nx], vec![0.0; nu], vec![0.0; nx]);
    let mut inputs = Vec::with_capacity(RECORD_STEPS * nu);
    let mut times = Vec::with_capacity(RECORD_STEPS);
    for k in 0..RECORD_STEPS {
        let r = r_of(k);
        let t = Instant::now();
        let out = mpc.step(&x, &u, Reference::Constant(&r)).unwrap();
        times.push(t.elapsed().as_secs_f64() * 1e6);
        u.copy_from_slice(out.u);
        inputs.extend_from_slice(&u);
        plant.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
    }
    (inputs, times)
}

/// `MPC_REWEIGHT_ONLY=1`: what a weight-tuning candidate costs. Per plant and horizon,
/// `MPC_REWEIGHT_REPS` (default 20) log-scaled weight candidates, each built with `Mpc::new`
/// and with `Mpc::with_weights` from one base controller (medians; the first re-weighting also
/// builds the per-channel basis and is shown apart), the condensed part alone, and the
/// per-step time of the 1,000-step closed loop of both controllers of the first candidate;
/// `max_du` is the largest difference of their inputs over the loop; the rounding floors of
/// that comparison: `max_gen` for the fresh controller on its generic path, `max_3w` for a
/// fresh controller with every weight times 3 (the same optimum, `H` and `g` rounded anew).
fn reweight_report() {
    let reps: usize = std::env::var("MPC_REWEIGHT_REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    println!();
    println!(
        "weight-tuning candidate: Mpc::new vs Mpc::with_weights (median of {reps} candidates)"
    );
    println!(
        "{:>8} {:>10} {:>4} {:>5} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8}",
        "plant",
        "(Np,Nc)",
        "n",
        "m_sv",
        "new_ms",
        "rew_ms",
        "first_ms",
        "tmpl_ms",
        "cnew_ms",
        "crew_ms",
        "step_new",
        "step_rew",
        "max_du",
        "max_gen",
        "max_3w"
    );
    let s = settings();
    for (name, plant, w0, b) in reweight_plants() {
        let ny = plant.ny();
        let r_of = |k: usize| {
            let mut r = reference(k).to_vec();
            r.resize(ny, 0.0);
            r
        };
        for (np, nc) in reweight_horizons() {
            let cands = candidates(&w0, reps);
            let ms = |t: Instant| t.elapsed().as_secs_f64() * 1e3;
            let mut t_new = Vec::new();
            for w in &cands {
                let t = Instant::now();
                black_box(Mpc::new(&plant, np, nc, w, &b, &s).unwrap());
                t_new.push(ms(t));
            }
            let base = Mpc::new(&plant, np, nc, &w0, &b, &s).unwrap();
            let t = Instant::now();
            black_box(base.with_weights(&cands[0]).unwrap());
            let first = ms(t);
            let mut t_re = Vec::new();
            for w in &cands {
                let t = Instant::now();
                black_box(base.with_weights(w).unwrap());
                t_re.push(ms(t));
            }
            let template = base.template();
            let mut t_tm = Vec::new();
            for w in &cands {
                let t = Instant::now();
                black_box(template.with_weights(w).unwrap());
                t_tm.push(ms(t));
            }
            let (mut c_new, mut c_re) = (Vec::new(), Vec::new());
            for w in &cands {
                let t = Instant::now();
                black_box(Condensed::new(&plant, np, nc, w, &b).unwrap());
                c_new.push(ms(t));
                let t = Instant::now();
                black_box(base.problem().with_weights(w).unwrap());
                c_re.push(ms(t));
            }
            // The weight-independent parts `with_weights` skips (stderr).
            let cond = Condensed::new(&plant, np, nc, &w0, &b).unwrap();
            let kept = mca_mpc::presolve::kept_rows(&cond).unwrap();
            let (mut t_pre, mut t_soft) = (Vec::new(), Vec::new());
            for _ in 0..reps {
                let t = Instant::now();
                black_box(mca_mpc::presolve::kept_rows(&cond).unwrap());
                t_pre.push(ms(t));
                let t = Instant::now();
                black_box(cond.soften(&mca_mpc::SoftPenalty::default()).unwrap());
                t_soft.push(ms(t));
            }
            let (presolve_ms, soften_ms) = (median(&mut t_pre), median(&mut t_soft));
            let a_kept = Mat::from_fn(kept.len(), cond.num_variables(), |i, j| {
                cond.a()[(kept[i], j)]
            });
            let mut t_solver = Vec::new();
            for w in &cands {
                let c = cond.with_weights(w).unwrap();
                let t = Instant::now();
                black_box(
                    mca_mpc::native::NativeSolver::new(c.h(), a_kept.as_ref(), native_settings())
                        .unwrap(),
                );
                t_solver.push(ms(t));
            }
            eprintln!(
                "{name} ({np},{nc}): presolve {presolve_ms:.3} ms ({} of {} rows kept), \
                 softened problem {soften_ms:.3} ms, hard NativeSolver::new {:.3} ms (medians)",
                kept.len(),
                cond.num_constraints(),
                median(&mut t_solver)
            );
            let mut fresh = Mpc::new(&plant, np, nc, &cands[0], &b, &s).unwrap();
            let mut re = base.with_weights(&cands[0]).unwrap();
            let (u_a, mut st_a) = timed_loop(&plant, &mut fresh, r_of);
            let (u_b, mut st_b) = timed_loop(&plant, &mut re, r_of);
            // The noise floor: the same fresh controller on the generic path.
            let mut generic = Mpc::new(&plant, np, nc, &cands[0], &b, &s).unwrap();
            generic.set_parametric(false);
            let (u_c, _) = timed_loop(&plant, &mut generic, r_of);
            let max_diff = |u: &[f64]| {
                u_a.iter()
                    .zip(u)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            };
            // And the floor of a different rounding of H and g: every weight times 3 (the same
            // optimum; no softened step in this loop, whose penalty is not scaled).
            let w3 = Weights {
                q: cands[0].q.iter().map(|v| 3.0 * v).collect(),
                s: cands[0].s.iter().map(|v| 3.0 * v).collect(),
                r: cands[0].r.iter().map(|v| 3.0 * v).collect(),
            };
            let mut tripled = Mpc::new(&plant, np, nc, &w3, &b, &s).unwrap();
            let (u_d, _) = timed_loop(&plant, &mut tripled, r_of);
            let (max_du, max_gen, max_3w) = (max_diff(&u_b), max_diff(&u_c), max_diff(&u_d));
            assert!(
                max_du <= 1e-6,
                "{name} ({np},{nc}): inputs differ by {max_du:e}"
            );
            println!(
                "{:>8} {:>10} {:>4} {:>5} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.2} {:>9.2} {:>8.1e} {:>8.1e} {:>8.1e}",
                name,
                format!("({np},{nc})"),
                base.problem().num_variables(),
                base.solver_rows(),
                median(&mut t_new),
                median(&mut t_re),
                first,
                median(&mut t_tm),
                median(&mut c_new),
                median(&mut c_re),
                median(&mut st_a),
                median(&mut st_b),
                max_du,
                max_gen,
                max_3w
            );
        }
    }
}

/// Criterion: `Mpc::new` against `Mpc::with_weights` per plant and horizon.
fn bench_reweight(c: &mut Criterion) {
    let mut group = c.benchmark_group("mpc_reweight");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(3));
    group.warm_up_time(Duration::from_millis(500));
    let s = settings();
    for (name, plant, w0, b) in reweight_plants() {
        for (np, nc) in reweight_horizons() {
            let cands = candidates(&w0, 16);
            let id = format!("{name}_Np{np}_Nc{nc}");
            let mut i = 0usize;
            group.bench_function(BenchmarkId::new("new", &id), |bch| {
                bch.iter(|| {
                    i += 1;
                    black_box(Mpc::new(&plant, np, nc, &cands[i % 16], &b, &s).unwrap())
                })
            });
            let base = Mpc::new(&plant, np, nc, &w0, &b, &s).unwrap();
            group.bench_function(BenchmarkId::new("with_weights", &id), |bch| {
                bch.iter(|| {
                    i += 1;
                    black_box(base.with_weights(&cands[i % 16]).unwrap())
                })
            });
        }
    }
    group.finish();
}

/// Runs the criterion groups, then the plain replay report.
fn main() {
    if std::env::var_os("MPC_REWEIGHT_ONLY").is_some() {
        reweight_report();
        return;
    }
    let plant = mca_like_plant();
    let mut cases = cases(&plant);
    if std::env::var_os("MPC_REPLAY_ONLY").is_some() {
        replay_report(&plant, &mut cases);
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench_step(&mut c, &mut cases);
    bench_fill(&mut c, &cases);
    bench_setup(&mut c);
    bench_reweight(&mut c);
    c.final_summary();
    replay_report(&plant, &mut cases);
}
