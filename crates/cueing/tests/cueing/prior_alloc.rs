//! `MpcCueing::step` with the washout prior on (λ > 0: the washout copy, its forward run over
//! the horizon, the input targets and the parametric fast path with them; with the washout
//! tail also its response, bound shift and gradient) allocates nothing,
//! counted by the per-thread counting allocator of `mca-test-support`.

use mca_cueing::{Channel, Recording};
use mca_cueing::{CueingAlgorithm, CueingConfig, MpcCueing, ReferenceMode};
use mca_test_support::alloc::allocations_in;

#[test]
fn prior_step_allocates_nothing() {
    use mca_cueing::config::PriorTail;
    let cases = [
        (ReferenceMode::DecayNext, PriorTail::Held),
        (ReferenceMode::Preview, PriorTail::Held),
        (ReferenceMode::DecayNext, PriorTail::Washout),
    ];
    for (reference, tail) in cases {
        let mut cfg = CueingConfig {
            np: 200,
            nc: 10,
            reference,
            ..CueingConfig::default()
        };
        if reference == ReferenceMode::Preview {
            cfg.excess_above = None;
            cfg.transient_hz = None;
        }
        cfg.washout_prior.lambda = 50.0;
        cfg.washout_prior.tail = tail;
        let mut mpc = MpcCueing::new(&cfg.validate().unwrap()).unwrap();
        let scenario = Recording::builtin(0.01)
            .unwrap()
            .channel(Channel::Longitudinal)
            .unwrap();
        if reference == ReferenceMode::Preview {
            mpc.load_preview(&scenario).unwrap();
        }
        let samples: Vec<_> = scenario.samples().collect();
        mpc.step(&samples[0]).unwrap(); // warm-up outside the counted region
        let (moved, n) = allocations_in(|| {
            let mut moved = 0.0f64;
            for s in &samples[1..1500] {
                moved = moved.max(mpc.step(s).unwrap().a_x.abs());
            }
            moved
        });
        assert!(mpc.prior().is_some());
        assert!(
            moved > 0.01,
            "{reference:?}, {tail:?}: the platform never moved"
        );
        assert_eq!(n, 0, "{reference:?}, {tail:?}: step allocated {n} times");
    }
}
