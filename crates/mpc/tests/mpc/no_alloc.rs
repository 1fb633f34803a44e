//! `Mpc::step` (fill + native solve, hard and softened) allocates nothing: counted by the
//! per-thread counting allocator of `mca-test-support`, so the test harness's other threads
//! cannot disturb it.

use mca_mpc::{Backend, Bounds, Mpc, MpcSettings, Plant, Reference, Weights};
use mca_test_support::alloc::allocations_in;

#[test]
fn step_allocates_nothing_with_the_native_backend() {
    let dt = 0.1;
    let a = faer::mat![[1.0, dt], [0.0, 1.0]];
    let b = faer::mat![[0.5 * dt * dt], [dt]];
    let c = faer::mat![[1.0, 0.0], [0.0, 1.0]];
    let plant = Plant::strictly_proper(a.as_ref(), b.as_ref(), c.as_ref()).unwrap();
    let w = Weights {
        q: vec![1.0, 0.1],
        s: vec![0.0],
        r: vec![0.01],
    };
    let mut bnd = Bounds::unbounded(1, 2);
    bnd.u_min[0] = -1.0;
    bnd.u_max[0] = 1.0;
    bnd.y_min[1] = -1.0;
    bnd.y_max[1] = 1.0;
    let settings = MpcSettings {
        backend: Backend::native(),
        ..MpcSettings::default()
    };
    let mut mpc = Mpc::new(&plant, 60, 6, &w, &bnd, &settings).unwrap();
    let traj = vec![0.5; 120];
    // start infeasible (v = 3) so that the softened path runs too, then track
    let mut x = [0.0, 3.0];
    let mut u = [0.0];
    let mut xn = [0.0; 2];
    // one warm-up step outside the counted region
    let _ = mpc.step(&x, &u, Reference::Constant(&[0.0, 0.0])).unwrap();
    let (soft, n) = allocations_in(|| {
        let mut soft = 0;
        for k in 0..100 {
            let r = if k % 2 == 0 {
                Reference::Constant(&[2.0, 0.0])
            } else {
                Reference::Trajectory(&traj)
            };
            let out = mpc.step(&x, &u, r).unwrap();
            soft += usize::from(out.report.soft);
            u[0] = out.u[0];
            plant.step(&x, &u, &mut xn).unwrap();
            x = xn;
        }
        soft
    });
    assert!(soft > 0, "the softened path should have run");
    assert_eq!(n, 0, "step allocated {n} times");
}
