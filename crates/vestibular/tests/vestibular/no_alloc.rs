//! `DiscreteFilter::step` and `filter_into` allocate nothing (checked with the counting allocator
//! of `mca-test-support`, which counts per thread, so only the measured code's own allocations
//! count).

use mca_test_support::alloc::allocations_in;
use mca_vestibular::{CanalModel, OtolithModel};

#[test]
fn streaming_step_and_filter_into_do_not_allocate() {
    let mut oto = OtolithModel::paper().filter(0.01).unwrap();
    let mut scc = CanalModel::telban_cardullo().filter(0.01).unwrap();
    let input: Vec<f64> = (0..1000).map(|k| (k as f64 * 0.01).sin()).collect();
    let mut out = vec![0.0; input.len()];
    let (acc, n) = allocations_in(|| {
        let mut acc = 0.0;
        for &u in &input {
            acc += oto.step(u).unwrap() + scc.step(u).unwrap();
        }
        // Errors are allocation-free too (no String context).
        assert!(oto.step(f64::NAN).is_err());
        oto.filter_into(&input, &mut out).unwrap();
        oto.reset();
        acc
    });
    assert_eq!(n, 0, "hot path allocated {n} times");
    assert!(acc.is_finite() && out.iter().all(|y| y.is_finite()));
}
