//! The performance target: the built-in 35 s drive simulated at (Np, Nc) = (570, 18) with the
//! default configuration (`CueingConfig::default()`, reference `decay-next`) — controller set-up
//! plus 3501 closed-loop steps — in under 35 ms; also at (300, 3) and (450, 9).
//!
//! `cargo bench -p mca-bench --bench closed_loop`

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use mca_cueing::{Channel, Recording};
use mca_cueing::{ClosedLoop, CueingConfig, MpcCueing};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("builtin_35s");
    group.sample_size(10);
    for (np, nc) in [(300, 3), (450, 9), (570, 18)] {
        let cfg = CueingConfig {
            np,
            nc,
            ..CueingConfig::default()
        }
        .validate()
        .unwrap();
        let scenario = Recording::builtin(cfg.dt())
            .unwrap()
            .channel(Channel::Longitudinal)
            .unwrap();
        let cl = ClosedLoop::from_config(&cfg).unwrap();
        group.bench_function(format!("setup+run {np}x{nc}"), |b| {
            b.iter(|| {
                let mut mpc = MpcCueing::new(&cfg).unwrap();
                black_box(cl.run(&mut mpc, &scenario).unwrap())
            })
        });
        let mut mpc = MpcCueing::new(&cfg).unwrap();
        group.bench_function(format!("run only {np}x{nc}"), |b| {
            b.iter(|| black_box(cl.run(&mut mpc, &scenario).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
