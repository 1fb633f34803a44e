//! One channel's view of a recording: the channel-frame signal a single-channel controller, the
//! metrics and the tuning work on.
//!
//! A [`ChannelDrive`] is what [`Recording::channel`](crate::recording::Recording::channel) makes
//! of a [`Recording`](crate::recording::Recording) for one cueing channel
//! ([`Channel::project`](crate::channel::Channel::project) of every sample), uniformly sampled at
//! `dt`, in the **channel frame** (docs/model.md §8, [`crate::channel`]): the vehicle's
//! acceleration `a` along the channel's translation axis (m/s²), its rate `w` about the
//! channel's rotation axis (rad/s) and, for a tilt-coordinated channel whose recording has the
//! attitude, the channel's tilt angle `tilt` (rad), which enters the specific force
//! `f = a + g_c ρ` (on the longitudinal channel `f_x = a_x + g θ`, paper eq. 1). A
//! [`ChannelSample`] is one of its samples.
//!
//! A channel-frame signal synthesised directly (the OMCT's sine inputs, a test's step) is built
//! with [`ChannelDrive::from_samples`]; drives are read and built as recordings
//! ([`crate::recording`]: the CSV reader, the built-in drive, the lap).
//!
//! ```
//! use mca_cueing::{Channel, Recording};
//! let csv = "t,a_y,phi\n0,0,0\n0.05,1,-0.003\n0.1,1,-0.003\n";
//! let lateral = Recording::from_csv_str(csv, 0.01, "drive")?.channel(Channel::Lateral)?;
//! assert_eq!((lateral.name(), lateral.len()), ("drive-lateral", 11));
//! // The channel frame: a = a_y, the tilt ρ = −φ.
//! assert_eq!((lateral.a()[10], lateral.tilt().unwrap()[10]), (1.0, 0.003));
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::channel::G;
use crate::error::CueingError;

/// One sample of a channel's drive (module docs): what a single-channel cueing algorithm
/// consumes every `dt`, in the channel frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelSample {
    /// Time stamp (s).
    pub t: f64,
    /// The vehicle's acceleration along the channel's translation axis (m/s²).
    pub a: f64,
    /// The vehicle's rate about the channel's rotation axis (rad/s).
    pub w: f64,
    /// The channel's tilt angle (rad), if known; adds `g·tilt` to the specific force.
    pub tilt: Option<f64>,
}

impl ChannelSample {
    /// Check that every field is finite; names the first bad field by the longitudinal
    /// channel's column (`t`, `a_x`, `w_pitch`, `theta`).
    pub fn validate(&self) -> Result<(), CueingError> {
        let bad = |field: &'static str, value: f64| CueingError::NonFiniteSample {
            t: self.t,
            field,
            value,
        };
        if !self.t.is_finite() {
            return Err(bad("t", self.t));
        }
        if !self.a.is_finite() {
            return Err(bad("a_x", self.a));
        }
        if !self.w.is_finite() {
            return Err(bad("w_pitch", self.w));
        }
        if let Some(th) = self.tilt {
            if !th.is_finite() {
                return Err(bad("theta", th));
            }
        }
        Ok(())
    }

    /// The vehicle's specific force along the channel's translation axis, `f = a + g·tilt`
    /// (paper eq. 1 on the longitudinal channel); `a` alone when the tilt is unknown. (A channel
    /// without tilt coordination never has a tilt, [`crate::channel::Channel::project`].)
    pub fn specific_force(&self) -> f64 {
        self.a + G * self.tilt.unwrap_or(0.0)
    }
}

/// The checks shared by the constructors of uniformly sampled drives,
/// [`ChannelDrive::from_samples`] and
/// [`Recording::from_columns`](crate::recording::Recording::from_columns), before their columns:
/// `dt` finite and > 0, the start time `t0` finite, at least 2 samples (`n`); errors are
/// [`CueingError::InvalidScenario`].
pub(crate) fn check_uniform(dt: f64, t0: f64, n: usize) -> Result<(), CueingError> {
    let invalid = |reason: String| CueingError::InvalidScenario { reason };
    if !(dt.is_finite() && dt > 0.0) {
        return Err(invalid(format!("dt must be finite and > 0, got {dt}")));
    }
    if !t0.is_finite() {
        return Err(invalid(format!("start time must be finite, got {t0}")));
    }
    if n < 2 {
        return Err(invalid(format!("need at least 2 samples, got {n}")));
    }
    Ok(())
}

/// One channel's drive: a uniformly sampled channel-frame signal (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelDrive {
    name: String,
    dt: f64,
    t: Vec<f64>,
    a: Vec<f64>,
    w: Vec<f64>,
    tilt: Option<Vec<f64>>,
    warnings: Vec<String>,
}

impl ChannelDrive {
    /// Build a channel's drive from uniformly sampled channel-frame columns starting at `t0`
    /// (validated: equal lengths ≥ 2, finite values, `dt > 0`): the acceleration `a`, the rate
    /// `w` and, if known, the tilt angle `tilt` (module docs).
    pub fn from_samples(
        name: impl Into<String>,
        dt: f64,
        t0: f64,
        a: Vec<f64>,
        w: Vec<f64>,
        tilt: Option<Vec<f64>>,
    ) -> Result<Self, CueingError> {
        let invalid = |reason: String| CueingError::InvalidScenario { reason };
        let n = a.len();
        check_uniform(dt, t0, n)?;
        if w.len() != n {
            return Err(invalid(format!("w has {} samples, a has {n}", w.len())));
        }
        if let Some(th) = &tilt {
            if th.len() != n {
                return Err(invalid(format!("tilt has {} samples, a has {n}", th.len())));
            }
        }
        let cols: [(&str, Option<&Vec<f64>>); 3] =
            [("a", Some(&a)), ("w", Some(&w)), ("tilt", tilt.as_ref())];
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
            a,
            w,
            tilt,
            warnings: Vec::new(),
        })
    }

    /// Keep only the first `n` samples (at least 2). Useful for short benchmark runs.
    /// The reader's [`warnings`](ChannelDrive::warnings) are kept.
    pub fn truncated(&self, n: usize) -> Result<Self, CueingError> {
        let n = n.min(self.len());
        let mut s = Self::from_samples(
            self.name.clone(),
            self.dt,
            self.t[0],
            self.a[..n].to_vec(),
            self.w[..n].to_vec(),
            self.tilt.as_ref().map(|t| t[..n].to_vec()),
        )?;
        s.warnings = self.warnings.clone();
        Ok(s)
    }

    /// The same drive with these warnings (its recording's,
    /// [`crate::recording::Recording::channel`]).
    pub fn with_warnings(mut self, warnings: Vec<String>) -> Self {
        self.warnings = warnings;
        self
    }

    /// What the CSV reader found notable but accepted in the recording, one message per line
    /// ([`crate::recording::Recording::warnings`]). Empty for the built-in drive and
    /// [`ChannelDrive::from_samples`].
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Name: the recording's (`"builtin"`, `"builtin-lap"` or the CSV file stem) on the
    /// longitudinal channel, `NAME-CHANNEL` on another (`"builtin-lap-lateral"`).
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
    /// `true` if there are no samples (never, for a validated drive).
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
    /// The vehicle's acceleration along the channel's translation axis (m/s²).
    pub fn a(&self) -> &[f64] {
        &self.a
    }
    /// The vehicle's rate about the channel's rotation axis (rad/s).
    pub fn w(&self) -> &[f64] {
        &self.w
    }
    /// The channel's tilt angle (rad), if the recording has it.
    pub fn tilt(&self) -> Option<&[f64]> {
        self.tilt.as_deref()
    }
    /// Sample `k` (panics if `k ≥ len()`, like slice indexing).
    pub fn sample(&self, k: usize) -> ChannelSample {
        ChannelSample {
            t: self.t[k],
            a: self.a[k],
            w: self.w[k],
            tilt: self.tilt.as_ref().map(|th| th[k]),
        }
    }
    /// Iterate over the samples.
    pub fn samples(&self) -> impl Iterator<Item = ChannelSample> + '_ {
        (0..self.len()).map(|k| self.sample(k))
    }
}
