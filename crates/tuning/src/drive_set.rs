//! Sets of drives for the fidelity tuning and the comparison: each drive spec `builtin`,
//! `builtin-lap`, a CSV file or a directory (all its `*.csv` files, sorted by name), and the
//! [`Split`] a drive belongs to, read from its directory (`train/` → training, `validation/` →
//! validation); the loaded [`Drive`]s, each name once, and their entries in `compare.json`.

use crate::comparison::{Cell, DriveResults};
use crate::error::TuningError;
use mca_cueing::{ChannelDrive, Recording};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Which set a drive belongs to (by its directory).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// The built-in 35 s longitudinal drive (`builtin`).
    Builtin,
    /// The built-in 85 s 6-DoF lap (`builtin-lap`).
    #[serde(rename = "builtin-lap")]
    BuiltinLap,
    /// A file in a directory named `train` (or `training`).
    Training,
    /// A file in a directory named `validation` (or `val`).
    Validation,
    /// Any other file.
    Other,
}

impl Split {
    /// `builtin`, `builtin-lap`, `training`, `validation` or `other`.
    pub fn as_str(self) -> &'static str {
        match self {
            Split::Builtin => "builtin",
            Split::BuiltinLap => "builtin-lap",
            Split::Training => "training",
            Split::Validation => "validation",
            Split::Other => "other",
        }
    }

    /// The split of a recording at `path`, by the name of its directory.
    pub fn of(path: &Path) -> Self {
        let dir = path
            .parent()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().to_lowercase());
        match dir.as_deref() {
            Some("train" | "training") => Split::Training,
            Some("validation" | "val") => Split::Validation,
            _ => Split::Other,
        }
    }
}

/// One drive to load: `None` for a built-in drive (which: its split), else a CSV file.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveSpec {
    /// The CSV file (`None`: the built-in drive of [`DriveSpec::split`]).
    pub path: Option<PathBuf>,
    /// Its split.
    pub split: Split,
}

/// Whether `spec` names a built-in drive (`builtin`, `builtin-lap`) rather than a file.
pub fn is_builtin(spec: &str) -> bool {
    spec == "builtin" || spec == "builtin-lap"
}

/// Expand drive specs: `builtin`, `builtin-lap`, a CSV file, or a directory (its `*.csv` files,
/// sorted). Each file is listed once (the first time it is named).
///
/// # Errors
/// [`TuningError::DriveSet`] for a path that does not exist, a directory that cannot be read
/// or holds no CSV file.
pub fn expand(specs: &[String]) -> Result<Vec<DriveSpec>, TuningError> {
    let mut out: Vec<DriveSpec> = Vec::new();
    let mut push = |d: DriveSpec| {
        if !out.contains(&d) {
            out.push(d);
        }
    };
    let refuse = |spec: &str, reason: String| TuningError::DriveSet {
        spec: spec.to_string(),
        reason,
    };
    for s in specs {
        if is_builtin(s) {
            let split = if s == "builtin" {
                Split::Builtin
            } else {
                Split::BuiltinLap
            };
            push(DriveSpec { path: None, split });
            continue;
        }
        let p = Path::new(s);
        if p.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| refuse(s, format!("cannot read the directory: {e}")))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.is_file()
                        && f.extension()
                            .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("csv"))
                })
                .collect();
            if files.is_empty() {
                return Err(refuse(
                    s,
                    "the directory holds no .csv file (a drive directory holds CSV recordings \
                     with columns t,a_x,w_pitch[,theta])"
                        .into(),
                ));
            }
            files.sort();
            for f in files {
                let split = Split::of(&f);
                push(DriveSpec {
                    path: Some(f),
                    split,
                });
            }
        } else if p.exists() {
            push(DriveSpec {
                path: Some(p.to_path_buf()),
                split: Split::of(p),
            });
        } else {
            return Err(refuse(
                s,
                "no such file or directory (give `builtin`, `builtin-lap`, a CSV file or a \
                 directory of them)"
                    .into(),
            ));
        }
    }
    Ok(out)
}

/// [`expand`] of `--scenario` values: a value that does not expand is
/// [`TuningError::ScenarioFlag`], naming the flag.
///
/// # Errors
/// [`TuningError::ScenarioFlag`]; any other of [`expand`]'s.
pub fn expand_scenarios(specs: &[String]) -> Result<Vec<DriveSpec>, TuningError> {
    expand(specs).map_err(|e| match e {
        TuningError::DriveSet { spec, reason } => TuningError::ScenarioFlag { spec, reason },
        e => e,
    })
}

/// Read drive specs ([`expand`]) as 6-DoF drives at the sample time `dt`: a CSV file as a 6-DoF
/// recording (a 4-column one is its longitudinal channel), `builtin-lap` the built-in lap,
/// `builtin` the built-in 35 s drive on the longitudinal channel. What the box-shape and
/// legs-caps searches read their training and validation drives with.
///
/// # Errors
/// Those of [`expand`]; a recording or built-in drive that does not read
/// ([`TuningError::Cueing`]).
pub fn motion_drives(specs: &[String], dt: f64) -> Result<Vec<Recording>, TuningError> {
    expand(specs)?
        .into_iter()
        .map(|d| {
            Ok(match (d.path, d.split) {
                (Some(p), _) => Recording::from_csv_path(p, dt)?,
                (None, Split::BuiltinLap) => Recording::builtin_lap(dt)?,
                (None, _) => Recording::builtin(dt)?,
            })
        })
        .collect()
}

/// A loaded drive: its samples, the file they came from and its split.
#[derive(Clone, Debug)]
pub struct Drive {
    /// The samples (named after the file stem, or `builtin`).
    pub scenario: ChannelDrive,
    /// The file it came from (`None`: built-in).
    pub path: Option<PathBuf>,
    /// Its split.
    pub split: Split,
}

impl Drive {
    /// Its file as written in reports (`None`: built in).
    pub fn file(&self) -> Option<String> {
        self.path.as_ref().map(|p| p.display().to_string())
    }

    /// Its entry in `compare.json`: what the drive is, with each algorithm's `results` (in the
    /// rows' order).
    pub fn results<'a>(&'a self, results: &'a [Cell]) -> DriveResults<'a> {
        DriveResults {
            name: self.scenario.name(),
            file: self.file(),
            split: self.split.as_str(),
            samples: self.scenario.len(),
            duration_s: self.scenario.duration(),
            theta_recorded: self.scenario.tilt().is_some(),
            results,
        }
    }
}

/// Add `drive` (loaded from `spec`) to `set`: results are keyed by the drive's name, so a second
/// drive of a name already in the set is refused.
///
/// # Errors
/// [`TuningError::DuplicateDrive`] naming both drives.
pub fn push_unique(set: &mut Vec<Drive>, drive: Drive, spec: &str) -> Result<(), TuningError> {
    let name = drive.scenario.name();
    if let Some(o) = set.iter().find(|o| o.scenario.name() == name) {
        return Err(TuningError::DuplicateDrive {
            name: name.to_string(),
            first: o.file().unwrap_or_else(|| "builtin".into()),
            second: spec.to_string(),
        });
    }
    set.push(drive);
    Ok(())
}

/// The indices of the validation drives of `drives` (the drives a comparison's verdict is on).
pub fn validation_indices(drives: &[Drive]) -> Vec<usize> {
    (0..drives.len())
        .filter(|&i| drives[i].split == Split::Validation)
        .collect()
}
