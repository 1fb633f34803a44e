//! `DiscreteFilter::step` and `filter_into` allocate nothing (checked with a counting allocator
//! that counts per thread, so only the measured code's own allocations count).
#![allow(unsafe_code)] // a GlobalAlloc impl is unsafe by definition; test-only

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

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
