//! Parallel speed-up of the population evaluation on an expensive objective (~0.5 ms per call),
//! with rayon pools of 1 and 2 threads (`ThreadPool::install`). Speed-up = time(1) / time(2).
//!
//! Two objectives: `Expensive` burns CPU (the real speed-up on 2 free cores), `Sleepy` sleeps
//! 2 ms (independent of other load on the machine: it measures how much of a run is serial
//! driver work, i.e. the best speed-up the runner allows).
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use mca_metaheuristics::{Boa, Evaluation, Ga, Problem, Runner};
use std::hint::black_box;
use std::time::Duration;

/// A sphere made expensive by a dependent floating-point loop.
struct Expensive;
impl Problem for Expensive {
    fn dimension(&self) -> usize {
        4
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-10.0; 4], vec![10.0; 4])
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let mut acc = 0.0f64;
        for k in 0..150_000 {
            acc = (acc + black_box(k as f64) * 1e-9).sin();
        }
        Evaluation::Fitness(x.iter().map(|v| v * v).sum::<f64>() + 1e-12 * acc.abs())
    }
}

/// The same sphere, made slow by sleeping (no CPU use).
struct Sleepy;
impl Problem for Sleepy {
    fn dimension(&self) -> usize {
        4
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-10.0; 4], vec![10.0; 4])
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        std::thread::sleep(Duration::from_millis(2));
        Evaluation::Fitness(x.iter().map(|v| v * v).sum::<f64>())
    }
}

fn parallel(c: &mut Criterion) {
    let mut g = c.benchmark_group("parallel_speedup");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("boa_pop16_iters3_threads{threads}"), |b| {
            b.iter(|| {
                pool.install(|| {
                    Runner::new(&Expensive)
                        .max_iterations(3)
                        .seed(1)
                        .run(Boa::new(16))
                        .unwrap()
                })
            })
        });
        g.bench_function(format!("ga_pop16_iters3_threads{threads}"), |b| {
            b.iter(|| {
                pool.install(|| {
                    Runner::new(&Expensive)
                        .max_iterations(3)
                        .seed(1)
                        .run(Ga::new(16))
                        .unwrap()
                })
            })
        });
        g.bench_function(format!("boa_sleep2ms_pop16_iters3_threads{threads}"), |b| {
            b.iter(|| {
                pool.install(|| {
                    Runner::new(&Sleepy)
                        .max_iterations(3)
                        .seed(1)
                        .run(Boa::new(16))
                        .unwrap()
                })
            })
        });
    }
    g.finish();
}

criterion_group!(benches, parallel);
criterion_main!(benches);
