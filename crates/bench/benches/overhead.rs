//! Optimiser overhead per evaluation on a cheap objective (10-D sphere, ~10 ns per call):
//! the reported throughput is objective calls per second including all bookkeeping.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mca_metaheuristics::functions::{Benchmark, TestFunction};
use mca_metaheuristics::{Boa, BoaSchedule, Ga, Runner};
use std::hint::black_box;
use std::time::Duration;

fn overhead(c: &mut Criterion) {
    let p = Benchmark::new(TestFunction::Sphere, 10);
    let mut g = c.benchmark_group("overhead_per_evaluation");
    g.sample_size(20).measurement_time(Duration::from_secs(3));
    // 30 individuals, 100 iterations.
    g.throughput(Throughput::Elements(30 * 101));
    g.bench_function("boa_synchronous", |b| {
        b.iter(|| {
            Runner::new(black_box(&p))
                .max_iterations(100)
                .seed(1)
                .run(Boa::new(30))
                .unwrap()
        })
    });
    g.bench_function("boa_sequential", |b| {
        b.iter(|| {
            Runner::new(black_box(&p))
                .max_iterations(100)
                .seed(1)
                .run(Boa::new(30).schedule(BoaSchedule::Sequential))
                .unwrap()
        })
    });
    // 30 initial + 100 × (30 − 2 elites).
    g.throughput(Throughput::Elements(30 + 100 * 28));
    g.bench_function("ga", |b| {
        b.iter(|| {
            Runner::new(black_box(&p))
                .max_iterations(100)
                .seed(1)
                .run(Ga::new(30))
                .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, overhead);
criterion_main!(benches);
