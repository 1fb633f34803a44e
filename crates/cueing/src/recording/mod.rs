//! Vehicle recordings: six-degree-of-freedom samples, the recording of a drive ([`Recording`]),
//! its CSV reader, the built-in longitudinal drive ([`mod@builtin`]) and platform commands.
//!
//! Body axes (docs/model.md §8): `x` forward, `y` right, `z` down; roll `φ` positive right side down,
//! pitch `θ` positive nose up, yaw `ψ` positive nose right. Arrays are indexed
//! `[x, y, z]` for translations and `[roll, pitch, yaw]` for rotations ([`TRANSLATIONS`],
//! [`ROTATIONS`]). A vehicle sample holds
//!
//! * `a` — the body accelerations `a_x, a_y, a_z` (m/s²) **without gravity**; for `z` the
//!   vertical acceleration about rest (a road bump), so the specific force is `f_z = a_z − g`
//!   and the otolith senses its deviation from 1 g, `a_z`;
//! * `w` — the body angular rates `ω_φ, ω_θ, ω_ψ` (rad/s);
//! * `att` — the attitude `φ, θ, ψ` (rad), when recorded (`att_known`): roll and pitch add the
//!   tilt of gravity to the specific force, `f_x = a_x + gθ`, `f_y = a_y − gφ` (small angles);
//!   without them `a_x`, `a_y` are taken as the specific forces themselves.
//!
//! A [`Recording`] is a uniformly sampled recording of them: every drive is one, read from a CSV
//! file ([`Recording::from_csv_str`], [`Recording::from_csv_path`]) or built in (the 35 s
//! longitudinal drive [`Recording::builtin`], a recording with the four columns `t, a_x,
//! w_pitch, theta`; the 85 s lap [`Recording::builtin_lap`], [`lap`]).
//! [`Recording::channel`] gives one channel's view of it in the channel frame, the
//! [`ChannelDrive`] a single-channel controller, the metrics and the tuning work on
//! ([`Channel::project`] of every sample, [`crate::channel`]).
//!
//! # CSV recordings ([`Recording::from_csv_str`], [`Recording::from_csv_path`])
//!
//! A header line with the columns [`MOTION_COLUMNS`], in any order, then one numeric row per
//! sample, `t` in seconds. Body axes as above:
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
//! acceleration as the specific force). Roll and pitch enter the specific force by tilt
//! coordination, `f_x = a_x + g θ`, `f_y = a_y − g φ` (computed after the plausibility guard, so
//! a finite angle never overflows them). Other columns are an error, so typos are caught. With
//! [`ColumnSet::Longitudinal`] ([`ReadOptions::with_columns`]) the reader takes only the
//! longitudinal channel's columns, `t,a_x,w_pitch` and optionally `theta` (what a longitudinal
//! command reads a file without lateral, vertical or yaw columns with): a missing `a_x` or
//! `w_pitch` is an error, and so is any other column.
//!
//! Blank lines and lines starting with `#` are skipped; a UTF-8 byte order mark and CRLF line
//! ends are accepted. Times must increase strictly. The recording is resampled to `dt` by linear
//! interpolation onto `t₀ + k·dt` for all `k` with `t₀ + k·dt ≤ t_last`.
//!
//! The reader's work is bounded ([`ReadOptions`], used by the `*_with` variants; the plain
//! functions use the defaults):
//!
//! * **Bytes.** `*_path` functions read the file through [`crate::input::read_bounded`]: at
//!   most [`crate::input::MAX_RECORDING_BYTES`] (128 MiB; `mca --max-input-bytes`), devices
//!   refused, a FIFO read up to the cap ([`CueingError::InputTooLarge`],
//!   [`CueingError::NotAFile`]).
//! * **Length.** At most [`ReadOptions::max_samples`] samples after resampling (default
//!   [`MAX_SAMPLES`] = 1,000,000, ≈ 2.8 h at 100 Hz), computed in floating point and checked
//!   before anything is allocated ([`CueingError::CsvTooLong`]); allocation itself is fallible,
//!   so even a raised cap gives an error, never an abort.
//! * **Gaps.** Two consecutive rows further apart than [`ReadOptions::max_gap`] (default
//!   [`MAX_GAP`] = 1 s) are an error naming the line and the gap ([`CueingError::CsvGap`]):
//!   resampling would bridge the hole with a straight line. Accepted gaps larger than
//!   `max(10·dt, 1.5 × median row step)` ([`GAP_WARN_STEPS`], [`GAP_WARN_MEDIAN`]) and a median
//!   row step larger than `10·dt` are listed in [`Recording::warnings`].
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
//! ```
//! use mca_cueing::recording::{ColumnSet, ReadOptions};
//! use mca_cueing::{Channel, Recording};
//! let csv = "t,a_x,w_pitch,theta\n0,0,0,0\n0.05,1,0.1,0.003\n0.1,1,0,0.003\n";
//! let six = Recording::from_csv_str(csv, 0.01, "drive")?;
//! assert!(six.a(1).iter().all(|&v| v == 0.0) && six.att(0).is_none());
//! // The longitudinal columns only: the same recording.
//! let opts = ReadOptions::default().with_columns(ColumnSet::Longitudinal);
//! assert_eq!(Recording::from_csv_str_with(csv, 0.01, "drive", &opts)?, six);
//! let long = six.channel(Channel::Longitudinal)?;
//! assert_eq!((long.a()[5], long.tilt().unwrap()[5]), (1.0, 0.003));
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

pub mod builtin;
pub mod lap;
mod reader;

pub use builtin::{
    BUILTIN_DURATION, BUILTIN_RELEASE, BUILTIN_SEGMENTS, PITCH_GAIN, PITCH_OMEGA_N, PITCH_ZETA,
    builtin_len, check_builtin_len, check_builtin_samples, check_builtin_steps,
};
pub use reader::{
    ColumnSet, GAP_WARN_MEDIAN, GAP_WARN_STEPS, MAX_GAP, MAX_GAP_WARNINGS, MAX_SAMPLES,
    MOTION_COLUMNS, ReadOptions,
};

use crate::channel::Channel;
use crate::channel_drive::{ChannelDrive, ChannelSample, check_uniform};
use crate::error::CueingError;
use reader::{read_file, read_motion_columns, zeros};

/// Default sample time of the study: 100 Hz.
pub const DEFAULT_DT: f64 = 0.01;

/// Names of the translation axes, the order of `a` (`"x"`, `"y"`, `"z"`).
pub const TRANSLATIONS: [&str; 3] = ["x", "y", "z"];
/// Names of the rotation axes, the order of `w` and `att` (`"roll"`, `"pitch"`, `"yaw"`).
pub const ROTATIONS: [&str; 3] = ["roll", "pitch", "yaw"];

/// The reader's warning for a recording with the yaw angle `psi` ([`Recording::with_warnings`]):
/// no channel uses it — the yaw channel cues the yaw rate `w_yaw` and has no tilt coordination
/// ([`Channel::project`]), so a heading enters no specific force — and its values are not
/// checked by the plausibility guard either.
pub const PSI_UNUSED: &str = "column `psi` (yaw angle) is read but not used: the yaw channel \
                              cues the yaw rate `w_yaw` and a heading enters no specific force, \
                              so its values are ignored (and not checked)";

/// One 6-DoF vehicle sample (module docs for axes and units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionSample {
    /// Time stamp (s).
    pub t: f64,
    /// Body accelerations `[a_x, a_y, a_z]` without gravity (m/s²).
    pub a: [f64; 3],
    /// Body rates `[ω_φ, ω_θ, ω_ψ]` (rad/s).
    pub w: [f64; 3],
    /// Attitude `[φ, θ, ψ]` (rad); an entry is used only where `att_known` says it was recorded.
    pub att: [f64; 3],
    /// Which attitude angles were recorded.
    pub att_known: [bool; 3],
}

impl MotionSample {
    /// The vehicle at rest at time `t` (no attitude recorded).
    pub const fn rest(t: f64) -> Self {
        Self {
            t,
            a: [0.0; 3],
            w: [0.0; 3],
            att: [0.0; 3],
            att_known: [false; 3],
        }
    }

    /// Check that every field is finite; names the first bad one.
    pub fn validate(&self) -> Result<(), CueingError> {
        const A: [&str; 3] = ["a_x", "a_y", "a_z"];
        const W: [&str; 3] = ["w_roll", "w_pitch", "w_yaw"];
        const ATT: [&str; 3] = ["phi", "theta", "psi"];
        let bad = |field: &'static str, value: f64| CueingError::NonFiniteSample {
            t: self.t,
            field,
            value,
        };
        if !self.t.is_finite() {
            return Err(bad("t", self.t));
        }
        for i in 0..3 {
            if !self.a[i].is_finite() {
                return Err(bad(A[i], self.a[i]));
            }
            if !self.w[i].is_finite() {
                return Err(bad(W[i], self.w[i]));
            }
            if self.att_known[i] && !self.att[i].is_finite() {
                return Err(bad(ATT[i], self.att[i]));
            }
        }
        Ok(())
    }

    /// This sample mirrored in `y` (the reflection `y → −y`): `a_y`, `ω_φ`, `ω_ψ`, `φ`, `ψ`
    /// change sign. A left-hand corner becomes the same right-hand corner.
    pub fn mirrored_y(&self) -> Self {
        let mut m = *self;
        m.a[1] = -m.a[1];
        m.w[0] = -m.w[0];
        m.w[2] = -m.w[2];
        m.att[0] = -m.att[0];
        m.att[2] = -m.att[2];
        m
    }
}

/// The platform command of a 6-DoF cueing algorithm for one sample period (body frame):
/// accelerations `[a_x, a_y, a_z]` (m/s²) and rates `[ω_φ, ω_θ, ω_ψ]` (rad/s), held over
/// `[t_k, t_k + dt)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotionCommand {
    /// Platform accelerations `[a_x, a_y, a_z]` (m/s²).
    pub a: [f64; 3],
    /// Platform body rates `[ω_φ, ω_θ, ω_ψ]` (rad/s).
    pub w: [f64; 3],
}

impl MotionCommand {
    /// The command mirrored in `y` (as [`MotionSample::mirrored_y`]).
    pub fn mirrored_y(&self) -> Self {
        Self {
            a: [self.a[0], -self.a[1], self.a[2]],
            w: [-self.w[0], self.w[1], -self.w[2]],
        }
    }
}

/// A uniformly sampled 6-DoF vehicle recording: the drive of a run (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    name: String,
    dt: f64,
    t: Vec<f64>,
    a: [Vec<f64>; 3],
    w: [Vec<f64>; 3],
    att: [Option<Vec<f64>>; 3],
    warnings: Vec<String>,
}

impl Recording {
    /// Build a recording from uniformly sampled columns starting at `t0` (validated: equal
    /// lengths ≥ 2, finite values, `dt > 0`); an absent attitude column is "not recorded".
    pub fn from_columns(
        name: impl Into<String>,
        dt: f64,
        t0: f64,
        a: [Vec<f64>; 3],
        w: [Vec<f64>; 3],
        att: [Option<Vec<f64>>; 3],
    ) -> Result<Self, CueingError> {
        let invalid = |reason: String| CueingError::InvalidScenario { reason };
        let n = a[0].len();
        check_uniform(dt, t0, n)?;
        let names = [
            "a_x", "a_y", "a_z", "w_roll", "w_pitch", "w_yaw", "phi", "theta", "psi",
        ];
        let cols = a
            .iter()
            .chain(&w)
            .map(Some)
            .chain(att.iter().map(Option::as_ref));
        for (name, col) in names.iter().zip(cols) {
            let Some(col) = col else { continue };
            if col.len() != n {
                return Err(invalid(format!(
                    "{name} has {} samples, a_x has {n}",
                    col.len()
                )));
            }
            if let Some((k, v)) = col.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(invalid(format!("{name}[{k}] = {v} is not finite")));
            }
        }
        let t = (0..n).map(|k| t0 + k as f64 * dt).collect();
        Ok(Self {
            name: name.into(),
            dt,
            t,
            a,
            w,
            att,
            warnings: Vec::new(),
        })
    }

    /// The same recording with other warnings (the CSV reader's), plus [`PSI_UNUSED`] if it
    /// has the yaw angle `psi`.
    pub fn with_warnings(mut self, warnings: Vec<String>) -> Self {
        self.warnings = warnings;
        if self.att[2].is_some() && !self.warnings.iter().any(|w| w == PSI_UNUSED) {
            self.warnings.push(PSI_UNUSED.to_string());
        }
        self
    }

    /// The same recording under another name.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// Warnings of the reader (large gaps, coarse sampling).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// Name (the CSV file stem, `"builtin"` or `"builtin-lap"`).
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
    /// `true` if there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Duration `t_last − t_0` (s).
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0) - self.t.first().copied().unwrap_or(0.0)
    }
    /// Sample times (s).
    pub fn t(&self) -> &[f64] {
        &self.t
    }
    /// Acceleration column of translation axis `i` (0 = x, 1 = y, 2 = z).
    pub fn a(&self, i: usize) -> &[f64] {
        &self.a[i]
    }
    /// Rate column of rotation axis `i` (0 = roll, 1 = pitch, 2 = yaw).
    pub fn w(&self, i: usize) -> &[f64] {
        &self.w[i]
    }
    /// Attitude column of rotation axis `i`, if recorded.
    pub fn att(&self, i: usize) -> Option<&[f64]> {
        self.att[i].as_deref()
    }

    /// Sample `k` (panics if out of range, like slice indexing).
    pub fn sample(&self, k: usize) -> MotionSample {
        let att_known = [0, 1, 2].map(|i| self.att[i].is_some());
        MotionSample {
            t: self.t[k],
            a: [0, 1, 2].map(|i| self.a[i][k]),
            w: [0, 1, 2].map(|i| self.w[i][k]),
            att: [0, 1, 2].map(|i| self.att[i].as_ref().map_or(0.0, |c| c[k])),
            att_known,
        }
    }

    /// All samples in order.
    pub fn samples(&self) -> impl Iterator<Item = MotionSample> + '_ {
        (0..self.len()).map(|k| self.sample(k))
    }

    /// The first `n` samples (`2 ≤ n`; more than there are is the whole recording).
    pub fn truncated(&self, n: usize) -> Result<Self, CueingError> {
        let n = n.min(self.len());
        let cut = |c: &Vec<f64>| c[..n].to_vec();
        Self::from_columns(
            self.name.clone(),
            self.dt,
            self.t[0],
            self.a.each_ref().map(cut),
            self.w.each_ref().map(cut),
            self.att.each_ref().map(|c| c.as_ref().map(cut)),
        )
        .map(|mut s| {
            s.warnings = self.warnings.clone();
            s
        })
    }

    /// The recording mirrored in `y` ([`MotionSample::mirrored_y`]).
    pub fn mirrored_y(&self) -> Self {
        let neg = |c: &Vec<f64>| c.iter().map(|v| -v).collect::<Vec<_>>();
        let mut m = self.clone();
        m.a[1] = neg(&self.a[1]);
        m.w[0] = neg(&self.w[0]);
        m.w[2] = neg(&self.w[2]);
        m.att[0] = self.att[0].as_ref().map(neg);
        m.att[2] = self.att[2].as_ref().map(neg);
        m.name = format!("{}-mirrored", self.name);
        m
    }

    /// One channel's view of the recording in the channel frame ([`Channel::project`] of every
    /// sample): the [`ChannelDrive`] its controller, the tuning and the metrics work on, with
    /// the recording's warnings. Named as the recording on the longitudinal channel,
    /// `NAME-CHANNEL` on another.
    pub fn channel(&self, channel: Channel) -> Result<ChannelDrive, CueingError> {
        let n = self.len();
        let (mut a, mut w, mut tilt) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::new());
        for s in self.samples() {
            let v = channel.project(&s);
            a.push(v.a);
            w.push(v.w);
            // The tilt angle is there on every sample or on none (a recorded column).
            tilt.extend(v.tilt);
        }
        let tilt = (!tilt.is_empty()).then_some(tilt);
        let name = if channel == Channel::Longitudinal {
            self.name.clone()
        } else {
            format!("{}-{}", self.name, channel.name())
        };
        let s = ChannelDrive::from_samples(name, self.dt, self.t[0], a, w, tilt)?;
        Ok(s.with_warnings(self.warnings.clone()))
    }
}

/// The projections between the 6-DoF samples and a channel's samples ([`crate::channel`]).
impl Channel {
    /// The channel-frame sample of a 6-DoF vehicle sample ([`crate::channel`]'s table): the
    /// [`ChannelSample`] the channel's controller consumes. The attitude enters as the tilt angle
    /// only where the channel has tilt and the recording has the attitude.
    pub fn project(self, s: &MotionSample) -> ChannelSample {
        let sign = self.rotation_sign();
        let (a, w, tilt) = match self {
            Channel::Longitudinal => (s.a[0], s.w[1], s.att_known[1].then_some(s.att[1])),
            Channel::Lateral => (
                s.a[1],
                sign * s.w[0],
                s.att_known[0].then_some(sign * s.att[0]),
            ),
            Channel::Vertical => (s.a[2], 0.0, None),
            Channel::Yaw => (0.0, s.w[2], None),
        };
        ChannelSample { t: s.t, a, w, tilt }
    }

    /// The 6-DoF vehicle sample whose [`Channel::project`] onto this channel is `s` and onto
    /// every other channel is at rest: the channel's axes set (with the channel's signs), every
    /// other axis 0 and not recorded. How a single-channel input (the OMCT's) drives a 6-DoF
    /// platform.
    ///
    /// ```
    /// use mca_cueing::channel::Channel;
    /// use mca_cueing::channel_drive::ChannelSample;
    /// let s = ChannelSample { t: 0.5, a: 1.0, w: -0.2, tilt: Some(0.1) };
    /// let m = Channel::Lateral.embed(&s);
    /// assert_eq!(Channel::Lateral.project(&m), s);
    /// assert_eq!(Channel::Longitudinal.project(&m).a, 0.0);
    /// ```
    pub fn embed(self, s: &ChannelSample) -> MotionSample {
        let mut m = MotionSample::rest(s.t);
        let sign = self.rotation_sign();
        match self {
            Channel::Longitudinal => {
                m.a[0] = s.a;
                m.w[1] = s.w;
                if let Some(th) = s.tilt {
                    (m.att[1], m.att_known[1]) = (th, true);
                }
            }
            Channel::Lateral => {
                m.a[1] = s.a;
                m.w[0] = sign * s.w;
                if let Some(th) = s.tilt {
                    (m.att[0], m.att_known[0]) = (sign * th, true);
                }
            }
            Channel::Vertical => m.a[2] = s.a,
            Channel::Yaw => m.w[2] = s.w,
        }
        m
    }
}

impl Recording {
    /// Read a CSV recording from text and resample it to `dt`, with the default
    /// [`ReadOptions`] (at most [`MAX_SAMPLES`] samples, gaps of at most [`MAX_GAP`] s): a
    /// header with `t` and any of [`MOTION_COLUMNS`] in any order (missing accelerations and
    /// rates are zero, missing attitude angles are not recorded); see the module docs.
    ///
    /// ```
    /// use mca_cueing::Recording;
    /// let csv = "t,a_y,phi\n0,0,0\n0.02,2,-0.01\n";
    /// let s = Recording::from_csv_str(csv, 0.01, "demo").unwrap();
    /// assert_eq!(s.len(), 3);
    /// assert!((s.a(1)[1] - 1.0).abs() < 1e-12);
    /// assert_eq!(s.a(0), &[0.0; 3]);
    /// assert!(s.att(0).is_some() && s.att(1).is_none());
    /// ```
    pub fn from_csv_str(text: &str, dt: f64, name: &str) -> Result<Self, CueingError> {
        Self::from_csv_str_with(text, dt, name, &ReadOptions::default())
    }

    /// Read a CSV recording from text and resample it to `dt`, with explicit limits and column
    /// set ([`ReadOptions`]: the largest number of samples after resampling, the largest gap
    /// between consecutive rows, the columns the file may have). Gaps that are accepted but
    /// notable are listed in [`Recording::warnings`].
    ///
    /// ```
    /// use mca_cueing::recording::ReadOptions;
    /// use mca_cueing::{CueingError, Recording};
    ///
    /// // A 3 s hole between the second and the third row.
    /// let csv = "t,a_x,w_pitch\n0,0,0\n0.5,1,0\n3.5,1,0\n4,0,0\n";
    /// let e = Recording::from_csv_str(csv, 0.01, "holey").unwrap_err();
    /// assert!(matches!(e, CueingError::CsvGap { line: 4, .. }), "{e}");
    /// // Accept it explicitly: it is bridged by a straight line and reported.
    /// let opts = ReadOptions::default().with_max_gap(5.0);
    /// let s = Recording::from_csv_str_with(csv, 0.01, "holey", &opts).unwrap();
    /// assert_eq!(s.len(), 401);
    /// assert!(s.warnings()[0].starts_with("line 4: gap of 3 s"), "{:?}", s.warnings());
    /// // A cap on the resampled length, checked before anything is allocated.
    /// let opts = ReadOptions::default().with_max_gap(5.0).with_max_samples(100);
    /// let e = Recording::from_csv_str_with(csv, 0.01, "holey", &opts).unwrap_err();
    /// assert!(matches!(e, CueingError::CsvTooLong { line: 5, max_samples: 100, .. }), "{e}");
    /// ```
    pub fn from_csv_str_with(
        text: &str,
        dt: f64,
        name: &str,
        opts: &ReadOptions,
    ) -> Result<Self, CueingError> {
        let (mut cols, warnings) = read_motion_columns(text, dt, name, opts)?;
        let n = cols[0].as_ref().map_or(0, Vec::len);
        let t0 = cols[0].as_ref().map_or(0.0, |t| t[0]);
        // `from_columns` makes its own `t₀ + k·dt`: free this copy first (peak memory).
        drop(cols[0].take());
        let mut take = |which: usize| cols[which].take();
        let zero_or = |c: Option<Vec<f64>>| c.map_or_else(|| zeros(name, n), Ok);
        let a = [take(1), take(2), take(3)];
        let w = [take(4), take(5), take(6)];
        let att = [take(7), take(8), take(9)];
        let [ax, ay, az] = a;
        let [wr, wp, wy] = w;
        let a = [zero_or(ax)?, zero_or(ay)?, zero_or(az)?];
        let w = [zero_or(wr)?, zero_or(wp)?, zero_or(wy)?];
        Ok(Recording::from_columns(name, dt, t0, a, w, att)?.with_warnings(warnings))
    }

    /// Read a CSV recording from a file and resample it to `dt`, with the default
    /// [`ReadOptions`]. The recording is named after the file stem.
    pub fn from_csv_path(path: impl AsRef<std::path::Path>, dt: f64) -> Result<Self, CueingError> {
        Self::from_csv_path_with(path, dt, &ReadOptions::default())
    }

    /// Read a CSV recording from a file and resample it to `dt`, with explicit limits and
    /// column set ([`ReadOptions`]). The recording is named after the file stem.
    pub fn from_csv_path_with(
        path: impl AsRef<std::path::Path>,
        dt: f64,
        opts: &ReadOptions,
    ) -> Result<Self, CueingError> {
        let (text, name) = read_file(path.as_ref())?;
        Self::from_csv_str_with(&text, dt, &name, opts)
    }
}
