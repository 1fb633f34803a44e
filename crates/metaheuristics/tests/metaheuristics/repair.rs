//! Property tests of the search space: sampling and repair always give feasible points.

use mca_metaheuristics::{LinearConstraint, SearchSpace};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

fn space(integer: bool) -> SearchSpace {
    SearchSpace::new(
        3,
        vec![5.0, 2.0, -3.0],
        vec![2000.0, 200.0, 3.0],
        Some(vec![integer; 3]),
        vec![
            LinearConstraint::less_equal(3, 1, 0),
            LinearConstraint {
                a: vec![1.0, 1.0, 10.0],
                b: 900.0,
            },
        ],
    )
    .unwrap()
}

proptest! {
    #[test]
    fn repair_towards_a_feasible_anchor_is_feasible(
        seed in 0u64..1000,
        x in prop::collection::vec(-3000.0f64..3000.0, 3),
        integer in any::<bool>(),
    ) {
        let s = space(integer);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut anchors = vec![0.0; 3 * 4];
        s.sample_population(&mut rng, &mut anchors).unwrap();
        for a in anchors.chunks(3) {
            prop_assert!(s.is_feasible(a), "{:?}", a);
            let mut y = x.clone();
            s.clamp(&mut y);
            s.round_integers(&mut y);
            let before = y.clone();
            let mut scratch = vec![0.0; 3];
            s.repair(&mut y, a, &mut scratch);
            prop_assert!(s.is_feasible(&y), "{:?} from {:?} towards {:?}", y, before, a);
            if s.is_feasible(&before) {
                prop_assert_eq!(&y, &before);
            }
        }
    }
}
