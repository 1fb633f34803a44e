//! Vehicle motion scenarios: the built-in 35 s longitudinal drive and the CSV readers
//! (longitudinal and 6-DoF).
//!
//! A [`Scenario`] is a uniformly sampled vehicle recording at `dt`: longitudinal acceleration
//! `a_x` (m/s², forward positive), body pitch rate `w_pitch` (rad/s, nose-up positive) and,
//! optionally, the body pitch angle `theta` (rad), which enters the vehicle's specific force
//! through tilt coordination, `f_x = a_x + g θ` (paper eq. 1).
//!
//! # The built-in drive ([`Scenario::builtin`])
//!
//! The paper's 35 s Rigs-of-Rods recording is not available, so we ship a synthetic drive of the
//! same kind. It is made in two steps, both deterministic:
//!
//! 1. **Longitudinal acceleration.** A piecewise profile of constant levels joined by raised-cosine
//!    transitions `a(t) = a₀ + (a₁ − a₀)(1 − cos(π s))/2`, `s = (t − t₀)/T`, so `a` is continuous
//!    and the jerk is bounded by `π|a₁ − a₀|/(2T)`. The transitions ([`BUILTIN_SEGMENTS`]) are:
//!    standstill until 2 s; launch to 3.5 m/s² over 0.8 s; a gear-shift dip to 1.0 m/s² at
//!    5.0 s (0.3 s) and back to 2.5 m/s² (0.3 s); easing off to cruise from 9.0 s (1.5 s);
//!    cruise at ≈ 20.7 m/s; braking to −3 m/s² at 16 s (1.0 s); release to −1 m/s² at 19 s
//!    (0.5 s); re-acceleration to 1.5 m/s² at 21 s (1.0 s), back to cruise at 24 s (1.0 s); a
//!    hard stop to −6 m/s² at 27 s (0.6 s), released over 0.25 s at the instant at which the
//!    vehicle speed (the exact integral of the profile) reaches zero, ≈ 29.62 s; standstill to
//!    35 s. The speed never becomes negative.
//! 2. **Body pitch** from a quarter-car–style pitch suspension model, a damped second-order
//!    system driven by the acceleration:
//!    `θ̈ + 2 ζ ωₙ θ̇ + ωₙ² θ = ωₙ² k_θ a_x` with `ωₙ = 2π·1.2 rad/s`, `ζ = 0.4`,
//!    `k_θ = 0.003 rad/(m/s²)` (≈ 1.7° of squat per g of acceleration; acceleration pitches the
//!    nose up, braking dives it). It is integrated with classical RK4 at `dt/10`, starting at
//!    rest; `w_pitch` is its state `θ̇` (exactly the derivative of `theta`). The hard-stop
//!    release excites the familiar pitch rebound.
//!
//! # CSV recordings ([`Scenario::from_csv_str`], [`Scenario::from_csv_path`])
//!
//! A header line with the columns `t,a_x,w_pitch` and optionally `theta`, in any order (other
//! columns are an error, so typos are caught); then one numeric row per sample, `t` in
//! seconds. Blank lines and lines starting with `#` are skipped; a UTF-8 byte order mark and
//! CRLF line ends are accepted. Times must increase strictly. The recording is resampled to
//! `dt` by linear interpolation onto `t₀ + k·dt` for all `k` with `t₀ + k·dt ≤ t_last`.
//!
//! The reader's work is bounded ([`ReadOptions`], used by the `*_with` variants; the plain
//! functions use the defaults):
//!
//! * **Bytes.** `*_path` functions read the file through [`crate::input::read_bounded`]: at
//!   most [`crate::input::MAX_RECORDING_BYTES`] (128 MiB; `mca --max-input-bytes`), devices
//!   refused, a FIFO read up to the cap ([`CueingError::InputTooLarge`],
//!   [`CueingError::NotAFile`]).
//! * **Length.** At most [`ReadOptions::max_samples`] samples after resampling (default
//!   [`MAX_SAMPLES`] = 1,000,000, ≈ 2.8 h at 100 Hz, 32 MB), computed in floating point and
//!   checked before anything is allocated ([`CueingError::CsvTooLong`]); allocation itself is
//!   fallible, so even a raised cap gives an error, never an abort.
//! * **Gaps.** Two consecutive rows further apart than [`ReadOptions::max_gap`] (default
//!   [`MAX_GAP`] = 1 s) are an error naming the line and the gap ([`CueingError::CsvGap`]):
//!   resampling would bridge the hole with a straight line. Accepted gaps larger than
//!   `max(10·dt, 1.5 × median row step)` ([`GAP_WARN_STEPS`], [`GAP_WARN_MEDIAN`]) and a median
//!   row step larger than `10·dt` are listed in [`Scenario::warnings`].
//! * **Units.** Whole-number time stamps whose median step is ≥ 1 and ≥ `max_gap` look like
//!   milliseconds (or µs, ns) and are an error saying so; raising `max_gap` above the step
//!   accepts them as seconds. Time stamps so large that double precision cannot resolve
//!   `dt/100` (|t| ≳ 4.5·10¹¹ s at 100 Hz) are an error too.
//!
//! A malformed line, a value that is not a finite number (`nan`, `inf`, `1e400`), a
//! non-increasing time, a missing or unknown column (shown with invisible characters escaped,
//! `\u{feff}`) or a file that is not UTF-8 is a [`CueingError`] naming the line (1-based,
//! counting comment and blank lines) and the column. Every finite value is read as it is, in
//! every column alike: the plausibility guard of the closed loop ([`crate::envelope`]) clips or
//! holds the implausible ones (`a_x = 1e308` and `theta = 1e308` alike) before any specific
//! force or filter sees them, and counts them (`implausible_samples`, exit status 5 of `mca`).
//!
//! # 6-DoF CSV recordings ([`MotionScenario::from_csv_str`](crate::motion::MotionScenario::from_csv_str), [`MotionScenario::from_csv_path`](crate::motion::MotionScenario::from_csv_path))
//!
//! The six-degree-of-freedom reader ([`crate::motion`]) reads the same kind of file with a larger column
//! set, [`MOTION_COLUMNS`], in any order. Body axes (docs/model.md §8): `x` forward, `y` right, `z`
//! down.
//!
//! | column | quantity | unit | positive |
//! |---|---|---|---|
//! | `t` | time (required) | s | — |
//! | `a_x` | longitudinal acceleration | m/s² | forward |
//! | `a_y` | lateral acceleration | m/s² | to the right (a right turn) |
//! | `a_z` | vertical acceleration about rest, **without gravity** | m/s² | down |
//! | `w_roll` | roll rate `ω_φ` | rad/s | right side down |
//! | `w_pitch` | pitch rate `ω_θ` | rad/s | nose up |
//! | `w_yaw` | yaw rate `ω_ψ` | rad/s | nose right |
//! | `phi` | roll angle `φ` | rad | right side down |
//! | `theta` | pitch angle `θ` | rad | nose up |
//! | `psi` | yaw angle (heading) `ψ` | rad | nose right |
//!
//! `t` is required, plus **any** non-empty subset of the others: a missing acceleration or rate
//! column is **zero**, a missing attitude column is "not recorded" (the channel then takes the
//! acceleration as the specific force, [`crate::motion`]). Roll and pitch enter the specific
//! force by tilt coordination, `f_x = a_x + g θ`, `f_y = a_y − g φ` (computed after the
//! plausibility guard, so a finite angle never overflows them). Everything else — comments,
//! BOM, CRLF, the typed errors with line and column, the limits of [`ReadOptions`], the gap and
//! unit checks, the resampling and the [warnings](crate::motion::MotionScenario::warnings) — is exactly the
//! longitudinal reader's. Today's longitudinal files (`t,a_x,w_pitch[,theta]`) are valid 6-DoF
//! files unchanged: their longitudinal channel
//! ([`MotionScenario::channel`](crate::motion::MotionScenario::channel)`(`[`Channel::Longitudinal`](crate::channel::Channel)`)`) is
//! bit for bit the [`Scenario`] of [`Scenario::from_csv_str`], which keeps accepting only those
//! four columns (an `a_y` there is an unknown column).
//!
//! ```
//! use mca_cueing::{Channel, MotionScenario, Scenario};
//! let csv = "t,a_x,w_pitch,theta\n0,0,0,0\n0.05,1,0.1,0.003\n0.1,1,0,0.003\n";
//! let six = MotionScenario::from_csv_str(csv, 0.01, "drive")?;
//! assert_eq!(six.channel(Channel::Longitudinal)?, Scenario::from_csv_str(csv, 0.01, "drive")?);
//! assert!(six.a(1).iter().all(|&v| v == 0.0) && six.att(0).is_none());
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::error::{CueingError, num, num_exact};

/// Gravitational acceleration (m/s²) used in tilt coordination, paper eq. (1): the vestibular
/// crate's [`mca_vestibular::thresholds::G`] (one source for the workspace).
pub const G: f64 = mca_vestibular::thresholds::G;

/// Default sample time of the study: 100 Hz.
pub const DEFAULT_DT: f64 = 0.01;

/// One vehicle sample: what a driving simulator hands the cueing algorithm every `dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleSample {
    /// Time stamp (s).
    pub t: f64,
    /// Longitudinal acceleration of the vehicle (m/s², forward positive).
    pub a_x: f64,
    /// Pitch rate of the vehicle body (rad/s, nose-up positive).
    pub w_pitch: f64,
    /// Pitch angle of the vehicle body (rad), if known; adds `g·θ` to the specific force.
    pub theta: Option<f64>,
}

impl VehicleSample {
    /// Check that every field is finite; names the first bad field.
    pub fn validate(&self) -> Result<(), CueingError> {
        let bad = |field: &'static str, value: f64| CueingError::NonFiniteSample {
            t: self.t,
            field,
            value,
        };
        if !self.t.is_finite() {
            return Err(bad("t", self.t));
        }
        if !self.a_x.is_finite() {
            return Err(bad("a_x", self.a_x));
        }
        if !self.w_pitch.is_finite() {
            return Err(bad("w_pitch", self.w_pitch));
        }
        if let Some(th) = self.theta {
            if !th.is_finite() {
                return Err(bad("theta", th));
            }
        }
        Ok(())
    }

    /// The vehicle's longitudinal specific force `f_x = a_x + g θ` (paper eq. 1); `a_x` alone
    /// when the pitch angle is unknown.
    pub fn specific_force(&self) -> f64 {
        self.a_x + G * self.theta.unwrap_or(0.0)
    }
}

/// A uniformly sampled vehicle recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    name: String,
    dt: f64,
    t: Vec<f64>,
    a_x: Vec<f64>,
    w_pitch: Vec<f64>,
    theta: Option<Vec<f64>>,
    warnings: Vec<String>,
}

/// One raised-cosine transition of the built-in acceleration profile:
/// `(start time s, duration s, target level m/s²)`. The last (hard-stop release) start time is
/// computed so that the vehicle comes to rest exactly; see the module docs.
pub const BUILTIN_SEGMENTS: [(f64, f64, f64); 9] = [
    (2.0, 0.8, 3.5),   // launch
    (5.0, 0.3, 1.0),   // gear-shift dip
    (5.3, 0.3, 2.5),   // second gear
    (9.0, 1.5, 0.0),   // reach cruise
    (16.0, 1.0, -3.0), // braking
    (19.0, 0.5, -1.0), // brake release
    (21.0, 1.0, 1.5),  // re-acceleration
    (24.0, 1.0, 0.0),  // cruise
    (27.0, 0.6, -6.0), // hard stop
];

/// Duration of the hard-stop release transition (s).
pub const BUILTIN_RELEASE: f64 = 0.25;
/// Duration of the built-in drive (s).
pub const BUILTIN_DURATION: f64 = 35.0;
/// Natural frequency of the built-in pitch suspension model (rad/s).
pub const PITCH_OMEGA_N: f64 = 2.0 * std::f64::consts::PI * 1.2;
/// Damping ratio of the built-in pitch suspension model.
pub const PITCH_ZETA: f64 = 0.4;
/// Static pitch gain of the built-in suspension model (rad per m/s²).
pub const PITCH_GAIN: f64 = 0.003;

/// The built-in acceleration profile as a list of transitions including the release.
fn builtin_transitions() -> Vec<(f64, f64, f64)> {
    let mut segs: Vec<(f64, f64, f64)> = BUILTIN_SEGMENTS.to_vec();
    // Exact speed at the end of the last listed transition: every raised-cosine transition from
    // a0 to a1 over T adds T (a0 + a1)/2; a hold at a adds a·duration.
    let mut v = 0.0;
    let mut level = 0.0;
    let mut t = 0.0;
    for &(t0, dur, a1) in &segs {
        v += level * (t0 - t) + dur * 0.5 * (level + a1);
        level = a1;
        t = t0 + dur;
    }
    // Hold at `level` (< 0) for h, then release to 0 over BUILTIN_RELEASE: v + level·h +
    // level·R/2 = 0.
    let hold = -(v + level * 0.5 * BUILTIN_RELEASE) / level;
    segs.push((t + hold, BUILTIN_RELEASE, 0.0));
    segs
}

fn profile_at(segs: &[(f64, f64, f64)], t: f64) -> f64 {
    let mut a = 0.0;
    for &(t0, dur, a1) in segs {
        if t < t0 {
            return a;
        }
        if t < t0 + dur {
            let s = (t - t0) / dur;
            return a + (a1 - a) * 0.5 * (1.0 - (std::f64::consts::PI * s).cos());
        }
        a = a1;
    }
    a
}

impl Scenario {
    /// Build a scenario from uniformly sampled columns (validated: equal lengths ≥ 2, finite
    /// values, `dt > 0`).
    pub fn from_samples(
        name: impl Into<String>,
        dt: f64,
        t0: f64,
        a_x: Vec<f64>,
        w_pitch: Vec<f64>,
        theta: Option<Vec<f64>>,
    ) -> Result<Self, CueingError> {
        let invalid = |reason: String| CueingError::InvalidScenario { reason };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid(format!("dt must be finite and > 0, got {dt}")));
        }
        if !t0.is_finite() {
            return Err(invalid(format!("start time must be finite, got {t0}")));
        }
        let n = a_x.len();
        if n < 2 {
            return Err(invalid(format!("need at least 2 samples, got {n}")));
        }
        if w_pitch.len() != n {
            return Err(invalid(format!(
                "w_pitch has {} samples, a_x has {n}",
                w_pitch.len()
            )));
        }
        if let Some(th) = &theta {
            if th.len() != n {
                return Err(invalid(format!(
                    "theta has {} samples, a_x has {n}",
                    th.len()
                )));
            }
        }
        let cols: [(&str, Option<&Vec<f64>>); 3] = [
            ("a_x", Some(&a_x)),
            ("w_pitch", Some(&w_pitch)),
            ("theta", theta.as_ref()),
        ];
        for (cname, col) in cols {
            if let Some(col) = col {
                if let Some((k, v)) = col.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(invalid(format!("{cname}[{k}] = {v} is not finite")));
                }
            }
        }
        let t = (0..n).map(|k| t0 + k as f64 * dt).collect();
        Ok(Self {
            name: name.into(),
            dt,
            t,
            a_x,
            w_pitch,
            theta,
            warnings: Vec::new(),
        })
    }

    /// The built-in 35 s longitudinal drive sampled at `dt` (see the module docs for how it is
    /// made). Samples at `t_k = k·dt` for `k = 0..=round(35/dt)`.
    ///
    /// ```
    /// let s = mca_cueing::Scenario::builtin(0.01).unwrap();
    /// assert_eq!(s.len(), 3501);
    /// assert!(s.theta().is_some());
    /// ```
    pub fn builtin(dt: f64) -> Result<Self, CueingError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(CueingError::InvalidScenario {
                reason: format!("built-in scenario needs 0 < dt ≤ 0.1, got {dt}"),
            });
        }
        let segs = builtin_transitions();
        let n = (BUILTIN_DURATION / dt).round() as usize + 1;
        let sub = 10usize;
        let h = dt / sub as f64;
        let (wn, zeta, k) = (PITCH_OMEGA_N, PITCH_ZETA, PITCH_GAIN);
        let deriv = |t: f64, th: f64, w: f64| -> (f64, f64) {
            let a = profile_at(&segs, t);
            (w, wn * wn * (k * a - th) - 2.0 * zeta * wn * w)
        };
        let mut a_x = Vec::with_capacity(n);
        let mut w_pitch = Vec::with_capacity(n);
        let mut theta = Vec::with_capacity(n);
        let (mut th, mut w) = (0.0f64, 0.0f64);
        for i in 0..n {
            let t = i as f64 * dt;
            a_x.push(profile_at(&segs, t));
            theta.push(th);
            w_pitch.push(w);
            for j in 0..sub {
                let ts = t + j as f64 * h;
                let (k1t, k1w) = deriv(ts, th, w);
                let (k2t, k2w) = deriv(ts + 0.5 * h, th + 0.5 * h * k1t, w + 0.5 * h * k1w);
                let (k3t, k3w) = deriv(ts + 0.5 * h, th + 0.5 * h * k2t, w + 0.5 * h * k2w);
                let (k4t, k4w) = deriv(ts + h, th + h * k3t, w + h * k3w);
                th += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
                w += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
            }
        }
        Self::from_samples("builtin", dt, 0.0, a_x, w_pitch, Some(theta))
    }

    /// Read a CSV recording from text and resample it to `dt`, with the default
    /// [`ReadOptions`] (at most [`MAX_SAMPLES`] samples, gaps of at most [`MAX_GAP`] s); see
    /// the module docs.
    ///
    /// ```
    /// let csv = "t,w_pitch,a_x\n0.0,0.0,0.0\n0.02,0.1,1.0\n";
    /// let s = mca_cueing::Scenario::from_csv_str(csv, 0.01, "demo").unwrap();
    /// assert_eq!(s.len(), 3);
    /// assert!((s.a_x()[1] - 0.5).abs() < 1e-12);
    /// ```
    pub fn from_csv_str(text: &str, dt: f64, name: &str) -> Result<Self, CueingError> {
        Self::from_csv_str_with(text, dt, name, &ReadOptions::default())
    }

    /// Read a CSV recording from text and resample it to `dt`, with explicit limits
    /// ([`ReadOptions`]: the largest number of samples after resampling and the largest gap
    /// between consecutive rows). Gaps that are accepted but notable are listed in
    /// [`Scenario::warnings`].
    ///
    /// ```
    /// use mca_cueing::scenario::ReadOptions;
    /// use mca_cueing::{CueingError, Scenario};
    ///
    /// // A 3 s hole between the second and the third row.
    /// let csv = "t,a_x,w_pitch\n0,0,0\n0.5,1,0\n3.5,1,0\n4,0,0\n";
    /// let e = Scenario::from_csv_str(csv, 0.01, "holey").unwrap_err();
    /// assert!(matches!(e, CueingError::CsvGap { line: 4, .. }), "{e}");
    /// // Accept it explicitly: it is bridged by a straight line and reported.
    /// let opts = ReadOptions::default().with_max_gap(5.0);
    /// let s = Scenario::from_csv_str_with(csv, 0.01, "holey", &opts).unwrap();
    /// assert_eq!(s.len(), 401);
    /// assert!(s.warnings()[0].starts_with("line 4: gap of 3 s"), "{:?}", s.warnings());
    /// // A cap on the resampled length, checked before anything is allocated.
    /// let opts = ReadOptions::default().with_max_gap(5.0).with_max_samples(100);
    /// let e = Scenario::from_csv_str_with(csv, 0.01, "holey", &opts).unwrap_err();
    /// assert!(matches!(e, CueingError::CsvTooLong { line: 5, max_samples: 100, .. }), "{e}");
    /// ```
    pub fn from_csv_str_with(
        text: &str,
        dt: f64,
        name: &str,
        opts: &ReadOptions,
    ) -> Result<Self, CueingError> {
        let (mut cols, warnings) = read_columns(text, dt, name, opts, &LONGITUDINAL)?;
        let mut take = |which: usize| cols[which].take().unwrap_or_default();
        Ok(Scenario {
            name: name.to_string(),
            dt,
            t: take(0),
            a_x: take(1),
            w_pitch: take(2),
            theta: cols[3].take(),
            warnings,
        })
    }

    /// Read a CSV recording from a file and resample it to `dt`, with the default
    /// [`ReadOptions`].
    pub fn from_csv_path(path: impl AsRef<std::path::Path>, dt: f64) -> Result<Self, CueingError> {
        Self::from_csv_path_with(path, dt, &ReadOptions::default())
    }

    /// Read a CSV recording from a file and resample it to `dt`, with explicit limits
    /// ([`ReadOptions`]). The scenario is named after the file stem.
    pub fn from_csv_path_with(
        path: impl AsRef<std::path::Path>,
        dt: f64,
        opts: &ReadOptions,
    ) -> Result<Self, CueingError> {
        let (text, name) = read_file(path.as_ref())?;
        Self::from_csv_str_with(&text, dt, &name, opts)
    }

    /// Keep only the first `n` samples (at least 2). Useful for short benchmark runs.
    /// The reader's [`warnings`](Scenario::warnings) are kept.
    pub fn truncated(&self, n: usize) -> Result<Self, CueingError> {
        let n = n.min(self.len());
        let mut s = Self::from_samples(
            self.name.clone(),
            self.dt,
            self.t[0],
            self.a_x[..n].to_vec(),
            self.w_pitch[..n].to_vec(),
            self.theta.as_ref().map(|t| t[..n].to_vec()),
        )?;
        s.warnings = self.warnings.clone();
        Ok(s)
    }

    /// The same recording with these reader warnings (the 6-DoF reader's, for a projected
    /// channel, [`crate::motion::MotionScenario::channel`]).
    pub fn with_warnings(mut self, warnings: Vec<String>) -> Self {
        self.warnings = warnings;
        self
    }

    /// What the CSV reader found notable but accepted, one message per line (at most
    /// [`MAX_GAP_WARNINGS`] gaps and a summary): gaps between rows larger than
    /// `max(10·dt, 1.5 × median row step)` and a median row step larger than `10·dt`. Each
    /// names the line, e.g. `line 4: gap of 3 s since the previous row (t = 1 -> 4) is bridged
    /// by a straight line …`. Empty for the built-in drive and [`Scenario::from_samples`].
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Name (`"builtin"` or the CSV file stem).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Sample time (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// `true` if there are no samples (never, for a validated scenario).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Duration `t_last − t_0` (s).
    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
    }
    /// Sample times.
    pub fn t(&self) -> &[f64] {
        &self.t
    }
    /// Vehicle longitudinal acceleration (m/s²).
    pub fn a_x(&self) -> &[f64] {
        &self.a_x
    }
    /// Vehicle pitch rate (rad/s).
    pub fn w_pitch(&self) -> &[f64] {
        &self.w_pitch
    }
    /// Vehicle pitch angle (rad), if recorded.
    pub fn theta(&self) -> Option<&[f64]> {
        self.theta.as_deref()
    }
    /// Sample `k` (panics if `k ≥ len()`, like slice indexing).
    pub fn sample(&self, k: usize) -> VehicleSample {
        VehicleSample {
            t: self.t[k],
            a_x: self.a_x[k],
            w_pitch: self.w_pitch[k],
            theta: self.theta.as_ref().map(|th| th[k]),
        }
    }
    /// Iterate over the samples.
    pub fn samples(&self) -> impl Iterator<Item = VehicleSample> + '_ {
        (0..self.len()).map(|k| self.sample(k))
    }
}

/// Default cap on the length of a CSV scenario after resampling: 1,000,000 samples (≈ 2.8 h at
/// 100 Hz, 32 MB for the four columns of the longitudinal reader, 80 MB for the ten of the
/// 6-DoF reader). Raise it with [`ReadOptions::with_max_samples`]
/// (`mca --max-samples`).
pub const MAX_SAMPLES: usize = 1_000_000;

/// Default largest gap (s) between two consecutive CSV rows; a larger hole is an error
/// ([`CueingError::CsvGap`]) rather than a silent straight line. Raise it with
/// [`ReadOptions::with_max_gap`] (`mca --max-gap`).
pub const MAX_GAP: f64 = 1.0;

/// A gap between rows is reported in [`Scenario::warnings`] when it exceeds `GAP_WARN_STEPS · dt`
/// (and [`GAP_WARN_MEDIAN`] times the median row step, so that a regular but coarse recording
/// does not warn on every row).
pub const GAP_WARN_STEPS: f64 = 10.0;

/// See [`GAP_WARN_STEPS`].
pub const GAP_WARN_MEDIAN: f64 = 1.5;

/// At most this many gaps are listed one by one in [`Scenario::warnings`]; the rest are
/// summarised in one more message.
pub const MAX_GAP_WARNINGS: usize = 20;

/// Limits of the CSV readers ([`Scenario::from_csv_str_with`], [`Scenario::from_csv_path_with`],
/// and the 6-DoF [`MotionScenario::from_csv_str_with`](crate::motion::MotionScenario::from_csv_str_with), [`MotionScenario::from_csv_path_with`](crate::motion::MotionScenario::from_csv_path_with)).
///
/// Both bound what a recording can make the reader do: `max_samples` the memory and time of the
/// resampling (checked before anything is allocated), `max_gap` how long a hole in the recording
/// may be bridged by linear interpolation.
///
/// ```
/// use mca_cueing::scenario::{ReadOptions, MAX_GAP, MAX_SAMPLES};
///
/// let d = ReadOptions::default();
/// assert_eq!((d.max_samples, d.max_gap), (MAX_SAMPLES, MAX_GAP));
/// let o = ReadOptions::default().with_max_samples(5_000_000).with_max_gap(f64::INFINITY);
/// assert!(o.validate().is_ok());
/// assert!(ReadOptions::default().with_max_gap(0.0).validate().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Largest number of samples after resampling (≥ 2). Default [`MAX_SAMPLES`].
    pub max_samples: usize,
    /// Largest accepted gap between consecutive rows (s, > 0; `f64::INFINITY` accepts any).
    /// Default [`MAX_GAP`].
    pub max_gap: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            max_samples: MAX_SAMPLES,
            max_gap: MAX_GAP,
        }
    }
}

impl ReadOptions {
    /// Set [`ReadOptions::max_samples`].
    pub fn with_max_samples(mut self, max_samples: usize) -> Self {
        self.max_samples = max_samples;
        self
    }

    /// Set [`ReadOptions::max_gap`] (s).
    pub fn with_max_gap(mut self, max_gap: f64) -> Self {
        self.max_gap = max_gap;
        self
    }

    /// Check the options ([`CueingError::InvalidReadOption`]): `max_samples ≥ 2`,
    /// `max_gap > 0` (not NaN; infinity allowed).
    pub fn validate(&self) -> Result<(), CueingError> {
        if self.max_samples < 2 {
            return Err(CueingError::InvalidReadOption {
                field: "max_samples",
                value: self.max_samples.to_string(),
                reason: "a scenario needs at least 2 samples".into(),
            });
        }
        if self.max_gap.is_nan() || self.max_gap <= 0.0 {
            return Err(CueingError::InvalidReadOption {
                field: "max_gap",
                value: num(self.max_gap),
                reason: "must be > 0 s (inf accepts any gap)".into(),
            });
        }
        Ok(())
    }
}

/// The column set of a CSV reader: the names in the reader's order (`t` first) and which are
/// required.
pub(crate) struct Columns {
    names: &'static [&'static str],
    /// The first `required` names must be present.
    required: usize,
    /// At least one name after `t` must be present (the 6-DoF reader).
    need_motion: bool,
    /// The header the reader expects, for the message about a file without one.
    expected: &'static str,
    /// The allowed names, for the unknown-column message.
    allowed: &'static str,
}

/// The longitudinal reader's columns ([`Scenario::from_csv_str`]).
const LONGITUDINAL: Columns = Columns {
    names: &["t", "a_x", "w_pitch", "theta"],
    required: 3,
    need_motion: false,
    expected: "a header `t,a_x,w_pitch[,theta]`",
    allowed: "t, a_x, w_pitch, theta",
};

/// The columns of a 6-DoF recording, in the reader's order: `t`, the accelerations, the rates
/// and the attitude ([`MotionScenario::from_csv_str`](crate::motion::MotionScenario::from_csv_str); module docs for units and signs).
pub const MOTION_COLUMNS: [&str; 10] = [
    "t", "a_x", "a_y", "a_z", "w_roll", "w_pitch", "w_yaw", "phi", "theta", "psi",
];

/// The 6-DoF reader's columns.
pub(crate) const MOTION: Columns = Columns {
    names: &MOTION_COLUMNS,
    required: 1,
    need_motion: true,
    expected: "a header with `t` and any of `a_x, a_y, a_z, w_roll, w_pitch, w_yaw, phi, \
               theta, psi`",
    allowed: "t, a_x, a_y, a_z, w_roll, w_pitch, w_yaw, phi, theta, psi",
};

/// The largest number of columns of any reader.
const MAX_COLUMNS: usize = MOTION_COLUMNS.len();

/// Text from a file for an error message: invisible and control characters escaped
/// (`\u{feff}`, `\t`, `\u{a0}`), at most 40 characters.
fn shown(s: &str) -> String {
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i == 40 {
            out.push('…');
            break;
        }
        let esc = c.escape_debug();
        if esc.len() == 1 || matches!(c, '"' | '\'' | '\\') {
            out.push(c);
        } else {
            out.extend(esc);
        }
    }
    out
}

/// The bytes of a CSV file as text; not UTF-8 is a [`CueingError::Csv`] naming the line.
fn utf8_text(bytes: Vec<u8>) -> Result<String, CueingError> {
    if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
        return Err(CueingError::Csv {
            line: 1,
            column: "*".into(),
            reason: "the file is UTF-16 (it starts with a UTF-16 byte order mark): save it as \
                     UTF-8"
                .into(),
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        CueingError::Csv {
            line,
            column: "*".into(),
            reason: format!(
                "not valid UTF-8 (byte {:#04x} at offset {at}): save the file as UTF-8",
                bytes[at]
            ),
        }
    })
}

/// The rows of a CSV recording as read, before resampling.
struct Recording {
    /// The reader's column set.
    spec: &'static Columns,
    /// 1-based file line of each row.
    lines: Vec<u64>,
    /// One column per name of `spec` (empty when absent), `t` first.
    cols: Vec<Vec<f64>>,
    /// Which of `spec`'s columns the file has.
    present: Vec<bool>,
}

/// The resampled columns of a recording: `t` and one per name of the reader's column set
/// (`None` when absent from the file).
pub(crate) type Resampled = Vec<Option<Vec<f64>>>;

/// Read, check and resample a recording with one reader's column set; the columns and the
/// reader's warnings.
pub(crate) fn read_columns(
    text: &str,
    dt: f64,
    name: &str,
    opts: &ReadOptions,
    spec: &'static Columns,
) -> Result<(Resampled, Vec<String>), CueingError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(CueingError::InvalidScenario {
            reason: format!("dt must be finite and > 0, got {dt}"),
        });
    }
    opts.validate()?;
    // A UTF-8 byte order mark (Excel writes one) is not part of the first column's name.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let rec = Recording::parse(text, name, spec)?;
    let mut warnings = Vec::new();
    let n = rec.check_times(dt, name, opts, &mut warnings)?;
    Ok((rec.resample(name, dt, n)?, warnings))
}

/// The text of a CSV file and the name of its recording (the file stem).
pub(crate) fn read_file(path: &std::path::Path) -> Result<(String, String), CueingError> {
    let cap = crate::input::max_input_bytes(crate::input::MAX_RECORDING_BYTES);
    let bytes = crate::input::read_bounded(path, "scenario", cap)?;
    let text = utf8_text(bytes)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "csv".into());
    Ok((text, name))
}

/// A zero column of `n` samples, allocated fallibly.
pub(crate) fn zeros(name: &str, n: usize) -> Result<Vec<f64>, CueingError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|e| CueingError::InvalidScenario {
            reason: format!("`{name}`: cannot allocate {n} samples: {e}"),
        })?;
    v.resize(n, 0.0);
    Ok(v)
}

impl Recording {
    /// Header and rows: every value finite, times strictly increasing, at least two rows. (The
    /// tilt-coordinated specific forces are formed after the plausibility guard, which bounds
    /// the angles: a finite angle is kept here however large.)
    fn parse(text: &str, name: &str, spec: &'static Columns) -> Result<Self, CueingError> {
        let known = spec.names;
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i as u64 + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header)) = lines.next() else {
            let n = text.lines().count() as u64;
            let what = if n == 0 {
                "file is empty"
            } else {
                "file holds only blank and comment lines"
            };
            return Err(CueingError::CsvHeader {
                line: n + 1,
                reason: format!("{what} (expected {})", spec.expected),
            });
        };
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let idx = Self::columns(&names, header_line, spec)?;
        let ncols = names.len();
        let idx = &idx[..known.len()];
        let present: Vec<bool> = idx.iter().map(Option::is_some).collect();
        let mut rec = Recording {
            spec,
            lines: Vec::new(),
            cols: vec![Vec::new(); known.len()],
            present,
        };
        let mut fields: Vec<&str> = Vec::with_capacity(ncols);
        for (line, l) in lines {
            fields.clear();
            fields.extend(l.split(',').map(str::trim));
            if fields.len() != ncols {
                return Err(CueingError::Csv {
                    line,
                    column: "*".into(),
                    reason: format!("expected {ncols} fields, found {}", fields.len()),
                });
            }
            let row = Self::row(&fields, line, idx, known)?;
            if let Some(&p) = rec.cols[0].last() {
                if row[0] <= p {
                    return Err(CueingError::Csv {
                        line,
                        column: "t".into(),
                        reason: format!(
                            "time {} does not increase (previous {})",
                            num_exact(row[0]),
                            num_exact(p)
                        ),
                    });
                }
            }
            rec.lines.push(line);
            for (which, col) in rec.cols.iter_mut().enumerate() {
                if rec.present[which] {
                    col.push(row[which]);
                }
            }
        }
        let rows = rec.lines.len();
        if rows < 2 {
            return Err(CueingError::InvalidScenario {
                reason: format!("`{name}` has {rows} data rows; need at least 2"),
            });
        }
        Ok(rec)
    }

    /// Which column of the header `names` (at line `header_line`) holds each of `spec`'s
    /// names: every name known and once, the required ones present, a motion column if `spec`
    /// needs one.
    fn columns(
        names: &[&str],
        header_line: u64,
        spec: &'static Columns,
    ) -> Result<[Option<usize>; MAX_COLUMNS], CueingError> {
        let known = spec.names;
        let header_err = |reason: String| CueingError::CsvHeader {
            line: header_line,
            reason,
        };
        let mut idx: [Option<usize>; MAX_COLUMNS] = [None; MAX_COLUMNS];
        for (c, nm) in names.iter().enumerate() {
            let Some(which) = known.iter().position(|k| k == nm) else {
                let shown_nm = shown(nm);
                let hint = if nm.is_empty() {
                    " (an empty name: a stray comma?)".to_string()
                } else if shown_nm != *nm {
                    " (it contains invisible characters, shown escaped)".to_string()
                } else if let Some(k) = known.iter().find(|k| k.eq_ignore_ascii_case(nm)) {
                    format!(" (names are case-sensitive: `{k}`?)")
                } else {
                    String::new()
                };
                return Err(header_err(format!(
                    "unknown column {} `{shown_nm}`{hint} (allowed: {})",
                    c + 1,
                    spec.allowed
                )));
            };
            if idx[which].is_some() {
                return Err(header_err(format!("column `{nm}` appears twice")));
            }
            idx[which] = Some(c);
        }
        for (which, req) in known.iter().enumerate().take(spec.required) {
            if idx[which].is_none() {
                return Err(header_err(format!("missing required column `{req}`")));
            }
        }
        if spec.need_motion && idx[1..known.len()].iter().all(Option::is_none) {
            return Err(header_err(format!(
                "no motion column: need `t` and at least one of {}",
                known[1..].join(", ")
            )));
        }
        Ok(idx)
    }

    /// The values of one data row (`fields`, at `line`) in `spec` order, each a finite number.
    fn row(
        fields: &[&str],
        line: u64,
        idx: &[Option<usize>],
        known: &[&str],
    ) -> Result<[f64; MAX_COLUMNS], CueingError> {
        let mut row = [0.0f64; MAX_COLUMNS];
        for (which, slot) in idx.iter().enumerate() {
            let Some(c) = *slot else { continue };
            let s = fields[c];
            let err = |reason: String| CueingError::Csv {
                line,
                column: known[which].into(),
                reason,
            };
            let v: f64 = s
                .parse()
                .map_err(|_| err(format!("`{}` is not a number", shown(s))))?;
            if !v.is_finite() {
                return Err(err(format!("`{}` is not finite (reads as {v})", shown(s))));
            }
            row[which] = v;
        }
        Ok(row)
    }

    /// Time stamps in a smaller unit than seconds: whole-number time stamps, rows ≥ 1 apart
    /// (median `median`, over `span`), which the default gap limit would reject anyway.
    fn not_in_a_smaller_unit(
        &self,
        median: f64,
        span: f64,
        opts: &ReadOptions,
    ) -> Result<(), CueingError> {
        let t = &self.cols[0];
        let rows = t.len();
        if rows >= 3
            && median >= 1.0
            && median >= opts.max_gap
            && t.iter().all(|v| v.fract() == 0.0)
        {
            let unit = if median < 1e3 {
                "milliseconds"
            } else if median < 1e6 {
                "microseconds"
            } else {
                "nanoseconds"
            };
            return Err(CueingError::Csv {
                line: self.lines[1],
                column: "t".into(),
                reason: format!(
                    "time stamps look like {unit} (median step {} between rows, {rows} rows \
                     spanning {}): t must be in seconds; if the rows really are {} s apart, \
                     raise max_gap above that (ReadOptions::max_gap, `mca --max-gap`)",
                    num(median),
                    num(span),
                    num(median)
                ),
            });
        }
        Ok(())
    }

    /// `t₀ + k·dt` must be representable: double precision resolves about |t|·2⁻⁵² s.
    fn resolvable(&self, dt: f64) -> Result<(), CueingError> {
        let t = &self.cols[0];
        let last = t.len() - 1;
        let (big_line, big_t) = if t[0].abs() >= t[last].abs() {
            (self.lines[0], t[0])
        } else {
            (self.lines[last], t[last])
        };
        let resolution = big_t.abs() * f64::EPSILON;
        if resolution > 1e-2 * dt {
            return Err(CueingError::Csv {
                line: big_line,
                column: "t".into(),
                reason: format!(
                    "time stamp {} s is too large to resample at dt = {} s (double precision \
                     resolves only {} s there): subtract the start time",
                    num_exact(big_t),
                    num(dt),
                    num(resolution)
                ),
            });
        }
        Ok(())
    }

    /// The gaps between rows (`steps`, median `median`) above max(GAP_WARN_STEPS·dt,
    /// GAP_WARN_MEDIAN × median) as warnings (the first MAX_GAP_WARNINGS, then a count), and a
    /// warning if the rows themselves are that far apart.
    fn warn_gaps(&self, steps: &[f64], median: f64, dt: f64, warnings: &mut Vec<String>) {
        let t = &self.cols[0];
        let warn_above = (GAP_WARN_STEPS * dt).max(GAP_WARN_MEDIAN * median);
        let mut count = 0usize;
        let mut largest = (0.0f64, 0u64);
        for (i, &d) in steps.iter().enumerate() {
            if d <= warn_above {
                continue;
            }
            count += 1;
            if d > largest.0 {
                largest = (d, self.lines[i + 1]);
            }
            if count <= MAX_GAP_WARNINGS {
                warnings.push(format!(
                    "line {}: gap of {} s since the previous row (t = {} -> {}) is bridged by a \
                     straight line (gaps above max({GAP_WARN_STEPS}·dt, {GAP_WARN_MEDIAN} × \
                     median row step) = {} s are reported)",
                    self.lines[i + 1],
                    num(d),
                    num_exact(t[i]),
                    num_exact(t[i + 1]),
                    num(warn_above)
                ));
            }
        }
        if count > MAX_GAP_WARNINGS {
            warnings.push(format!(
                "… and {} more gaps above {} s (the largest {} s, at line {})",
                count - MAX_GAP_WARNINGS,
                num(warn_above),
                num(largest.0),
                largest.1
            ));
        }
        if median > GAP_WARN_STEPS * dt {
            warnings.push(format!(
                "rows are {} s apart (median), more than {GAP_WARN_STEPS}·dt = {} s: the \
                 resampled signal is a straight line between them",
                num(median),
                num(GAP_WARN_STEPS * dt)
            ));
        }
    }

    /// Check the time stamps against `dt` and the options; the number of samples after
    /// resampling (2 ≤ n ≤ `max_samples`). Notable gaps are pushed onto `warnings`.
    fn check_times(
        &self,
        dt: f64,
        name: &str,
        opts: &ReadOptions,
        warnings: &mut Vec<String>,
    ) -> Result<usize, CueingError> {
        let t = &self.cols[0];
        let rows = t.len();
        let last = rows - 1;
        let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let median = {
            let mut s = steps.clone();
            let mid = s.len() / 2;
            *s.select_nth_unstable_by(mid, f64::total_cmp).1
        };
        let span = t[last] - t[0];
        self.not_in_a_smaller_unit(median, span, opts)?;
        if let Some(i) = steps.iter().position(|&d| d > opts.max_gap) {
            return Err(CueingError::CsvGap {
                line: self.lines[i + 1],
                gap: steps[i],
                prev_t: t[i],
                t: t[i + 1],
                max_gap: opts.max_gap,
            });
        }
        // The resampled length, in floating point so that no span can overflow it, checked
        // before anything is allocated.
        let samples = (span / dt + 1e-9).floor() + 1.0;
        if samples.is_nan() || samples > opts.max_samples as f64 {
            return Err(CueingError::CsvTooLong {
                line: self.lines[last],
                span,
                dt,
                samples,
                max_samples: opts.max_samples,
            });
        }
        if samples < 2.0 {
            return Err(CueingError::InvalidScenario {
                reason: format!(
                    "`{name}` spans {} s, shorter than one dt = {} s",
                    num(span),
                    num(dt)
                ),
            });
        }
        self.resolvable(dt)?;
        self.warn_gaps(&steps, median, dt, warnings);
        // 2 ≤ samples ≤ max_samples: exact in usize.
        Ok(samples as usize)
    }

    /// Linear interpolation onto `t₀ + k·dt`, `k < n`; every value (and the specific forces)
    /// checked finite, naming the rows it came from. `t` and every column the file has.
    fn resample(self, name: &str, dt: f64, n: usize) -> Result<Resampled, CueingError> {
        let alloc = |e: std::collections::TryReserveError| CueingError::InvalidScenario {
            reason: format!("`{name}`: cannot allocate {n} samples: {e}"),
        };
        let known = self.spec.names;
        let mut out: Resampled = Vec::with_capacity(known.len());
        for which in 0..known.len() {
            out.push(if which == 0 || self.present[which] {
                let mut v = Vec::new();
                v.try_reserve_exact(n).map_err(alloc)?;
                Some(v)
            } else {
                None
            });
        }
        let rt = &self.cols[0];
        let lines = &self.lines;
        let t0 = rt[0];
        let mut j = 0usize;
        for k in 0..n {
            let tk = t0 + k as f64 * dt;
            while j + 2 < rt.len() && rt[j + 1] < tk {
                j += 1;
            }
            let (ta, tb) = (rt[j], rt[j + 1]);
            let s = ((tk - ta) / (tb - ta)).clamp(0.0, 1.0);
            let lerp = |c: &[f64], which: usize| -> Result<f64, CueingError> {
                let (a, b) = (c[j], c[j + 1]);
                let d = b - a;
                // `a + s (b − a)` unless `b − a` overflows; the convex combination cannot
                // (but for rounding at the very edge of the range, which is reported).
                let v = if d.is_finite() {
                    a + s * d
                } else {
                    (1.0 - s) * a + s * b
                };
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(CueingError::Csv {
                        line: lines[j + 1],
                        column: known[which].into(),
                        reason: format!(
                            "interpolating between line {} ({}) and this line ({}) overflows",
                            lines[j],
                            num(a),
                            num(b)
                        ),
                    })
                }
            };
            let mut row = [0.0f64; MAX_COLUMNS];
            row[0] = tk;
            for which in 1..known.len() {
                if self.present[which] {
                    row[which] = lerp(&self.cols[which], which)?;
                }
            }
            for (col, v) in out.iter_mut().zip(row) {
                if let Some(col) = col {
                    col.push(v);
                }
            }
        }
        Ok(out)
    }
}
