//! NSGA-II cost: a whole ZDT1 run at the standard budget (population 100, 250 generations,
//! 30 variables; the objective costs ~30 ns, so this is the optimiser's own overhead) in rayon
//! pools of 1 and 2 threads, and the fast non-dominated sort of the `2N = 200` merged
//! population (`O(M N²)`), the dominant cost of a generation.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use mca_metaheuristics::functions::{Zdt, ZdtBenchmark};
use mca_metaheuristics::{Nsga2, Runner, non_dominated_fronts};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;
use std::time::Duration;

fn nsga2(c: &mut Criterion) {
    let mut g = c.benchmark_group("nsga2");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    let zdt1 = ZdtBenchmark::new(Zdt::Zdt1, 30);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("zdt1_pop100_gen250_threads{threads}"), |b| {
            b.iter(|| {
                pool.install(|| {
                    Runner::multi_objective(&zdt1)
                        .max_iterations(250)
                        .seed(1)
                        .run(Nsga2::new(100))
                        .unwrap()
                })
            })
        });
    }
    // 200 random bi-objective points (a merged population early in a run: many fronts).
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let random: Vec<f64> = (0..400).map(|_| rng.random::<f64>()).collect();
    // 200 points of one front (late in a run: every pair is compared, nothing dominates).
    let front: Vec<f64> = (0..200)
        .flat_map(|i| {
            let t = i as f64 / 199.0;
            [t, 1.0 - t.sqrt()]
        })
        .collect();
    g.bench_function("sort_200_random", |b| {
        b.iter(|| non_dominated_fronts(black_box(&random), 2).unwrap())
    });
    g.bench_function("sort_200_one_front", |b| {
        b.iter(|| non_dominated_fronts(black_box(&front), 2).unwrap())
    });
    g.finish();
}

criterion_group!(benches, nsga2);
criterion_main!(benches);
