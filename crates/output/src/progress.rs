//! Progress of long work, also when stderr is not a terminal.
//!
//! On a terminal a spinner (or the caller's `indicatif` bar) is redrawn a few times a second;
//! otherwise, where `indicatif` hides itself (a pipe, a log file, CI), a plain line
//! `[mm:ss] status` is printed every few seconds (default 5 s; the environment variable
//! `MCA_PROGRESS_INTERVAL` sets it in seconds). Short work prints nothing: the first line comes
//! after one interval.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Default interval between plain progress lines (s).
pub const DEFAULT_INTERVAL: f64 = 5.0;

/// The interval between plain progress lines: `MCA_PROGRESS_INTERVAL` (s) or 5 s.
pub fn interval() -> Duration {
    std::env::var("MCA_PROGRESS_INTERVAL")
        .ok()
        .and_then(|s| s.trim().parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v > 0.0)
        .map_or(Duration::from_secs_f64(DEFAULT_INTERVAL), |v| {
            Duration::from_secs_f64(v.max(0.01))
        })
}

/// Whether stderr is a terminal (then `indicatif` draws; otherwise it hides itself).
pub fn stderr_is_terminal() -> bool {
    std::io::stderr().is_terminal()
}

/// A duration as `mm:ss`, or `h:mm:ss` from an hour on (whole seconds).
pub fn clock(d: Duration) -> String {
    let s = d.as_secs();
    if s >= 3600 {
        format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
    } else {
        format!("{:02}:{:02}", s / 60, s % 60)
    }
}

/// The time left for `len − pos` more items at the mean rate so far (`elapsed / pos` per item);
/// `None` before the first item or after the last. Tuning candidates arrive a generation at a
/// time: `indicatif`'s own estimate (a rate that decays while no item arrives) grows without
/// bound between two generations (an ETA of 5 h for a run of 10 min), the mean rate does not.
pub fn mean_rate_eta(pos: u64, len: u64, elapsed: Duration) -> Option<Duration> {
    (pos > 0 && pos < len).then(|| elapsed.mul_f64((len - pos) as f64 / pos as f64))
}

/// A background thread that shows `status()` while it lives: a spinner on a terminal, a
/// plain line every [`interval`] otherwise. Stopped (and the spinner cleared) on drop.
pub struct Ticker {
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
    spinner: Option<ProgressBar>,
}

impl Ticker {
    /// Start showing `status`.
    pub fn start(status: impl Fn() -> String + Send + 'static) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let spinner = stderr_is_terminal().then(|| {
            let s = ProgressBar::new_spinner();
            s.set_style(
                ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            s.enable_steady_tick(Duration::from_millis(200));
            s
        });
        let (flag, bar) = (stop.clone(), spinner.clone());
        let every = interval();
        let handle = std::thread::spawn(move || {
            let start = Instant::now();
            let mut next = every;
            let tick = Duration::from_millis(20);
            while !flag.load(Ordering::Relaxed) {
                std::thread::sleep(tick);
                match &bar {
                    Some(b) => b.set_message(status()),
                    None => {
                        let t = start.elapsed();
                        if t >= next && !flag.load(Ordering::Relaxed) {
                            eprintln!("[{}] {}", clock(t), status());
                            next = t + every;
                        }
                    }
                }
            }
        });
        Self {
            stop,
            handle: Some(handle),
            spinner,
        }
    }

    /// Print a line (above the spinner on a terminal).
    pub fn line(&self, text: &str) {
        match &self.spinner {
            Some(s) => s.println(text),
            None => eprintln!("{text}"),
        }
    }
}

impl Drop for Ticker {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
        if let Some(s) = &self.spinner {
            s.finish_and_clear();
        }
    }
}

/// A shared, cheap status for a [`Ticker`]: a phase text and a step counter.
#[derive(Clone, Debug, Default)]
pub struct Status {
    text: Arc<std::sync::Mutex<String>>,
    done: Arc<std::sync::atomic::AtomicUsize>,
    total: Arc<std::sync::atomic::AtomicUsize>,
}

impl Status {
    /// A status showing `text`.
    pub fn new(text: impl Into<String>) -> Self {
        let s = Self::default();
        s.set(text);
        s
    }

    /// Show `text` (and no counter).
    pub fn set(&self, text: impl Into<String>) {
        *self.text.lock().unwrap_or_else(|e| e.into_inner()) = text.into();
        self.total.store(0, Ordering::Relaxed);
    }

    /// Show `text` and a counter `done/total` from 0.
    pub fn count(&self, text: impl Into<String>, total: usize) {
        self.set(text);
        self.done.store(0, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
    }

    /// Advance the counter.
    pub fn inc(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }

    /// The text shown.
    pub fn render(&self) -> String {
        let text = self.text.lock().unwrap_or_else(|e| e.into_inner()).clone();
        let total = self.total.load(Ordering::Relaxed);
        if total == 0 {
            text
        } else {
            let done = self.done.load(Ordering::Relaxed);
            format!(
                "{text} {done}/{total} ({:.0}%)",
                100.0 * done as f64 / total as f64
            )
        }
    }

    /// A [`Ticker`] showing this status.
    pub fn ticker(&self) -> Ticker {
        let s = self.clone();
        Ticker::start(move || s.render())
    }
}

/// Counts the steps of a closed loop on a [`Status`] ([`Status::steps`]): once the algorithm is
/// set up and reset (the loop's start), the status shows the text and `done/steps`.
#[derive(Debug)]
pub struct StepCount {
    status: Status,
    text: String,
}

impl Status {
    /// An observer of a closed loop that counts its steps here under `text`
    /// ([`mca_cueing::StepObserver`]).
    pub fn steps(&self, text: impl Into<String>) -> StepCount {
        StepCount {
            status: self.clone(),
            text: text.into(),
        }
    }
}

impl<A: mca_cueing::Stepped + ?Sized> mca_cueing::StepObserver<A> for StepCount {
    fn start(&mut self, _algo: &mut A, steps: usize) {
        self.status.count(self.text.as_str(), steps);
    }
    fn after_step(&mut self, _algo: &mut A, _step: &mca_cueing::Step<'_, A>) {
        self.status.inc();
    }
}

/// The progress line of `mca bench` and `mca export-qp`.
impl mca_cueing::bench::BenchProgress for Status {
    fn setup(&mut self, text: &str) {
        self.set(text);
    }

    fn pass(&mut self, _phase: mca_cueing::bench::BenchPhase, text: &str, steps: usize) {
        self.count(text, steps);
    }

    fn step(&mut self) {
        self.inc();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eta_is_the_mean_rate_and_stays_put_between_generations() {
        // 40 of 610 done in 20 s: 570 more at 0.5 s each.
        let eta = |t| mean_rate_eta(40, 610, Duration::from_secs(t)).unwrap();
        assert_eq!(eta(20), Duration::from_secs(285));
        // Waiting 30 s more for the next generation lengthens the estimate in proportion to
        // the elapsed time (1.5×), not without bound.
        assert_eq!(eta(50), Duration::from_secs_f64(50.0 * 570.0 / 40.0));
        assert_eq!(mean_rate_eta(0, 610, Duration::from_secs(5)), None);
        assert_eq!(mean_rate_eta(610, 610, Duration::from_secs(5)), None);
    }

    #[test]
    fn the_clock_shows_hours_only_from_an_hour_on() {
        let c = |s| clock(Duration::from_secs_f64(s));
        assert_eq!(c(0.0), "00:00");
        assert_eq!(c(61.9), "01:01");
        assert_eq!(c(3599.0), "59:59");
        assert_eq!(c(3600.0), "1:00:00");
        assert_eq!(c(36000.0 + 62.0), "10:01:02");
    }

    #[test]
    fn the_status_shows_its_counter_only_while_counting() {
        let s = Status::new("simulate: setting up");
        assert_eq!(s.render(), "simulate: setting up");
        s.count("simulate: step", 3);
        s.inc();
        assert_eq!(s.render(), "simulate: step 1/3 (33%)");
        s.set("writing");
        assert_eq!(s.render(), "writing");
    }
}
