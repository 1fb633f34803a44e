//! `Mpc::step` (fill + native solve, hard and softened) allocates nothing: counted by a global
//! allocator that counts per thread, so the test harness's other threads cannot disturb it.

// A counting global allocator needs `unsafe impl GlobalAlloc`; it only forwards to `System`.
#![allow(unsafe_code)]

use mca_mpc::{Backend, Bounds, Mpc, MpcSettings, Plant, Reference, Weights};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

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

// ---- a per-thread counting allocator -------------------------------------------------------
// Counts are kept per thread: only allocations made on the thread inside `allocations_in` are
// counted, so the test harness's other threads (its main thread, other tests) cannot make the
// count flaky. The code under test is single-threaded (no rayon in this crate's hot path), so
// nothing it does escapes the count.

thread_local! {
    /// `Some(n)`: this thread is being measured and has allocated `n` times so far; `None`: not
    /// measured. `const`-initialised and without a destructor, so reaching it from inside the
    /// allocator never allocates (no lazy initialisation, no destructor registration).
    static ALLOCATIONS: Cell<Option<usize>> = const { Cell::new(None) };
}

/// Counts one allocation if the current thread is being measured. `try_with`, not `with`: the
/// allocator must never panic, not even while a thread's locals are being torn down.
fn record_allocation() {
    let _ = ALLOCATIONS.try_with(|n| {
        if let Some(k) = n.get() {
            n.set(Some(k + 1));
        }
    });
}

/// Runs `f` and returns its result with the number of heap allocations (`alloc`,
/// `alloc_zeroed`, `realloc`) made on the current thread while it ran.
fn allocations_in<R>(f: impl FnOnce() -> R) -> (R, usize) {
    /// Stops measuring even if `f` panics, so a failed assertion is reported normally.
    struct Stop;
    impl Drop for Stop {
        fn drop(&mut self) {
            let _ = ALLOCATIONS.try_with(|n| n.set(None));
        }
    }
    ALLOCATIONS.with(|n| n.set(Some(0)));
    let stop = Stop;
    let result = f();
    let count = ALLOCATIONS.with(|n| n.get()).unwrap_or(0);
    drop(stop);
    (result, count)
}

struct Counting;

// SAFETY: every call is forwarded unchanged to the system allocator; we only count.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        record_allocation();
        // SAFETY: the caller upholds `GlobalAlloc::alloc`'s contract, which `System` shares.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        record_allocation();
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        record_allocation();
        // SAFETY: `ptr` came from this allocator, i.e. from `System`; the caller upholds the rest.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator, i.e. from `System`, with this `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter itself: it sees an allocation made on the measuring thread, and it does not see
/// the allocations another thread makes meanwhile (the cause of the old flaky failures).
#[test]
fn the_counter_sees_this_threads_allocations_and_no_other_threads() {
    let (boxed, n) = allocations_in(|| black_box(Box::new(black_box(7_u64))));
    assert_eq!((*boxed, n), (7, 1), "one Box::new is one allocation");
    let (grown, n) = allocations_in(|| {
        let mut v: Vec<u64> = Vec::with_capacity(1);
        v.extend([1, 2, 3, 4]);
        black_box(v)
    });
    assert_eq!((grown.len(), n), (4, 2), "with_capacity then one realloc");

    let stop = AtomicBool::new(false);
    let elsewhere = AtomicUsize::new(0);
    std::thread::scope(|s| {
        s.spawn(|| {
            while !stop.load(Ordering::Relaxed) {
                black_box(vec![0_u8; 64]);
                elsewhere.fetch_add(1, Ordering::Relaxed);
            }
        });
        let start = elsewhere.load(Ordering::Relaxed);
        let ((), n) = allocations_in(|| {
            while elsewhere.load(Ordering::Relaxed) < start + 1000 {
                std::hint::spin_loop();
            }
        });
        stop.store(true, Ordering::Relaxed);
        assert_eq!(n, 0, "another thread's 1000 allocations were counted here");
    });
}
