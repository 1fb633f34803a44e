//! The loop's clocks: the real one ([`SpinClock`], sleep then spin to each deadline) and a
//! simulated one for deterministic tests ([`SimClock`]), behind [`Clock`].

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// A monotonic clock in seconds, and a way to wait for a time on it.
pub trait Clock {
    /// Seconds since the clock's start.
    fn now(&self) -> f64;
    /// Return once `now() ≥ t` (at once if it already is).
    fn sleep_until(&mut self, t: f64);
}

/// The real clock: sleeps until [`SpinClock::spin`] before the deadline, then spins.
#[derive(Clone, Copy, Debug)]
pub struct SpinClock {
    start: Instant,
    /// How long before a deadline the sleep ends and the busy wait begins.
    pub spin: Duration,
}

impl SpinClock {
    /// A clock starting now with a busy wait of `spin` before each deadline.
    pub fn new(spin: Duration) -> Self {
        Self {
            start: Instant::now(),
            spin,
        }
    }
}

impl Default for SpinClock {
    fn default() -> Self {
        Self::new(Duration::from_micros(1000))
    }
}

impl Clock for SpinClock {
    fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
    fn sleep_until(&mut self, t: f64) {
        let target = self.start + Duration::from_secs_f64(t.max(0.0));
        let now = Instant::now();
        if target <= now {
            return;
        }
        let left = target - now;
        if left > self.spin {
            std::thread::sleep(left - self.spin);
        }
        while Instant::now() < target {
            std::hint::spin_loop();
        }
    }
}

/// A simulated clock for deterministic tests: `sleep_until` jumps to the time. Clones share
/// the time (a [`crate::source::MemorySource`] delivers packets by it).
#[derive(Clone, Debug, Default)]
pub struct SimClock {
    bits: Arc<AtomicU64>,
}

impl SimClock {
    /// A clock at 0.
    pub fn new() -> Self {
        Self::default()
    }
    /// Set the time (never backwards).
    pub fn set(&self, t: f64) {
        if t > self.now() {
            self.bits.store(t.to_bits(), Ordering::SeqCst);
        }
    }
    /// Advance by `dt` seconds.
    pub fn advance(&self, dt: f64) {
        self.set(self.now() + dt);
    }
}

impl Clock for SimClock {
    fn now(&self) -> f64 {
        f64::from_bits(self.bits.load(Ordering::SeqCst))
    }
    fn sleep_until(&mut self, t: f64) {
        self.set(t);
    }
}
