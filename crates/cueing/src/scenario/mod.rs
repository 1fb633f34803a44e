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

mod reader;

pub use reader::{
    GAP_WARN_MEDIAN, GAP_WARN_STEPS, MAX_GAP, MAX_GAP_WARNINGS, MAX_SAMPLES, MOTION_COLUMNS,
    ReadOptions,
};
pub(crate) use reader::{MOTION, read_columns, read_file, zeros};

use crate::error::CueingError;
use reader::LONGITUDINAL;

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

/// Samples of the built-in drive at `dt` (known before it is built).
pub fn builtin_len(dt: f64) -> usize {
    ((BUILTIN_DURATION / dt).round() as usize).saturating_add(1)
}

/// The samples of the built-in drive at `dt`, refused ([`CueingError::BuiltinSamples`]) above
/// `max_samples` (`--max-samples`).
pub fn check_builtin_samples(dt: f64, max_samples: usize) -> Result<usize, CueingError> {
    let samples = builtin_len(dt);
    if samples > max_samples {
        return Err(CueingError::BuiltinSamples {
            duration: BUILTIN_DURATION,
            dt,
            samples,
            max_samples,
        });
    }
    Ok(samples)
}

/// The samples of the built-in drive at `dt`, refused ([`CueingError::BuiltinTooLong`]) above
/// [`MAX_SAMPLES`]: a drive too long to build without `--allow-expensive` (checked before
/// building it).
pub fn check_builtin_len(dt: f64) -> Result<usize, CueingError> {
    let samples = builtin_len(dt);
    if samples > MAX_SAMPLES {
        return Err(CueingError::BuiltinTooLong {
            duration: BUILTIN_DURATION,
            max_samples: MAX_SAMPLES,
            dt,
            samples,
        });
    }
    Ok(samples)
}

/// Refuse ([`CueingError::BuiltinSteps`]) more `steps` than the built-in drive has samples at
/// `dt` (the steps run over it once), rather than cap them silently.
pub fn check_builtin_steps(steps: usize, dt: f64) -> Result<(), CueingError> {
    let samples = builtin_len(dt);
    if steps > samples {
        return Err(CueingError::BuiltinSteps {
            duration: BUILTIN_DURATION,
            steps,
            samples,
            dt,
        });
    }
    Ok(())
}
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
