//! `mca live --record FILE`: the vehicle samples of a run as a 6-DoF CSV that `mca simulate --channels all
//! --scenario` (and `mca send --scenario`) read.
//!
//! One row per controller step in which the controller ran (modes `ramp` and `active`), with
//! the sample the loop handed it **before** the start-up ramp's fade (the telemetry as held or
//! interpolated at the step): columns [`COLUMNS`], `t,a_x,a_y,a_z,w_roll,w_pitch,w_yaw,phi,theta`
//! (`phi`, `theta` 0 when the source sends no attitude), `t = (step − first step)·dt`, values
//! printed exactly (shortest round-trip form). While the telemetry was lost the loop does not
//! run the controller, so those steps have no row: a recording with a loss longer than 1 s
//! needs `--max-gap inf` to be read (the gap is then bridged by a straight line). With no loss
//! and `--ramp 0`, `mca simulate --channels all` on the recording gives the commands of the run to round-off
//! (1e-9; the reader's resampling onto `k·dt` returns a value to an ulp, and the tests check
//! it; of a longitudinal run: `mca simulate`, which reads the `t,a_x,w_pitch,theta` columns
//! and refuses the others): [`Recorder::create_longitudinal`] writes its four columns
//! [`LONGITUDINAL_COLUMNS`], `t,a_x,w_pitch,theta`.
//!
//! An existing file is never overwritten unless `force` (then it is replaced): the file is
//! created with `create_new`, so two runs cannot write the same file either.

use crate::error::LiveError;
use mca_cueing::MotionSample;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The columns of a recording (the names `mca simulate --channels all --scenario` reads).
pub const COLUMNS: [&str; 9] = [
    "t", "a_x", "a_y", "a_z", "w_roll", "w_pitch", "w_yaw", "phi", "theta",
];

/// The columns of a longitudinal run's recording ([`Recorder::create_longitudinal`]), the ones
/// `mca simulate --scenario` reads.
pub const LONGITUDINAL_COLUMNS: [&str; 4] = ["t", "a_x", "w_pitch", "theta"];

/// Writes the recording (buffered; no allocation per row).
#[derive(Debug)]
pub struct Recorder {
    path: PathBuf,
    out: BufWriter<File>,
    dt: f64,
    first: Option<u64>,
    rows: u64,
    longitudinal: bool,
}

impl Recorder {
    /// Create `path` for a run at sample time `dt` with the nine [`COLUMNS`]: refused if it
    /// exists, unless `force`. `comment` goes into a `#` line at the top (the reader skips it).
    pub fn create(path: &Path, dt: f64, force: bool, comment: &str) -> Result<Self, LiveError> {
        Self::open(path, dt, force, comment, false)
    }

    /// The same with the four [`LONGITUDINAL_COLUMNS`] that `mca simulate` reads (a run of a
    /// longitudinal controller, whose replay is `mca simulate`'s).
    pub fn create_longitudinal(
        path: &Path,
        dt: f64,
        force: bool,
        comment: &str,
    ) -> Result<Self, LiveError> {
        Self::open(path, dt, force, comment, true)
    }

    fn open(
        path: &Path,
        dt: f64,
        force: bool,
        comment: &str,
        longitudinal: bool,
    ) -> Result<Self, LiveError> {
        let mut o = OpenOptions::new();
        o.write(true);
        if force {
            o.create(true).truncate(true);
        } else {
            o.create_new(true);
        }
        let file = o.open(path).map_err(|source| {
            let context = if source.kind() == std::io::ErrorKind::AlreadyExists {
                format!(
                    "--record {} already exists; pass --force to replace it, or choose another file",
                    path.display()
                )
            } else {
                format!("cannot create --record {}", path.display())
            };
            LiveError::Io { context, source }
        })?;
        let mut out = BufWriter::with_capacity(1 << 16, file);
        let io = |source| write_error(path, source);
        for line in comment.lines() {
            writeln!(out, "# {line}").map_err(io)?;
        }
        let columns: &[&str] = if longitudinal {
            &LONGITUDINAL_COLUMNS
        } else {
            &COLUMNS
        };
        writeln!(out, "{}", columns.join(",")).map_err(io)?;
        Ok(Self {
            path: path.to_path_buf(),
            out,
            dt,
            first: None,
            rows: 0,
            longitudinal,
        })
    }

    /// Write the sample of controller step `step`.
    pub fn write(&mut self, step: u64, s: &MotionSample) -> Result<(), LiveError> {
        let first = *self.first.get_or_insert(step);
        let t = (step - first) as f64 * self.dt;
        let att = |i: usize| if s.att_known[i] { s.att[i] } else { 0.0 };
        if self.longitudinal {
            writeln!(self.out, "{t},{},{},{}", s.a[0], s.w[1], att(1))
        } else {
            writeln!(
                self.out,
                "{t},{},{},{},{},{},{},{},{}",
                s.a[0],
                s.a[1],
                s.a[2],
                s.w[0],
                s.w[1],
                s.w[2],
                att(0),
                att(1)
            )
        }
        .map_err(|source| write_error(&self.path, source))?;
        self.rows += 1;
        Ok(())
    }

    /// Rows written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flush everything to the file.
    pub fn finish(&mut self) -> Result<(), LiveError> {
        self.out
            .flush()
            .map_err(|source| write_error(&self.path, source))
    }
}

/// A failed write to the recording at `path`.
fn write_error(path: &Path, source: std::io::Error) -> LiveError {
    LiveError::Io {
        context: format!("cannot write {}", path.display()),
        source,
    }
}
