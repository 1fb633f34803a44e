//! Sets of drives for `mca tune --tune …` and `mca compare`: `--scenario` given several times,
//! each `builtin`, a CSV file or a directory (all its `*.csv` files, sorted by name), and the
//! split a drive belongs to, read from its directory (`train/` → training, `validation/` →
//! validation).

use crate::ReadArgs;
use crate::output::Input;
use anyhow::{Context, Result, bail};
use mca_cueing::scenario::ReadOptions;
use mca_cueing::{Channel, MotionScenario, Scenario};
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

    fn of(path: &Path) -> Self {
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

/// A loaded drive.
#[derive(Clone, Debug)]
pub struct Drive {
    /// The samples (named after the file stem, or `builtin`).
    pub scenario: Scenario,
    /// The file it came from (`None`: built-in).
    pub path: Option<PathBuf>,
    /// Its split.
    pub split: Split,
}

/// Expand `--scenario` values: `builtin`, a CSV file, or a directory (its `*.csv` files,
/// sorted). A directory without any CSV file is an error; so is a path that does not exist.
/// Each file is listed once (the first time it is named).
pub fn expand(specs: &[String]) -> Result<Vec<DriveSpec>> {
    let mut out: Vec<DriveSpec> = Vec::new();
    let mut push = |d: DriveSpec| {
        if !out.contains(&d) {
            out.push(d);
        }
    };
    for s in specs {
        if s == "builtin" || s == "builtin-lap" {
            push(DriveSpec {
                path: None,
                split: if s == "builtin" {
                    Split::Builtin
                } else {
                    Split::BuiltinLap
                },
            });
            continue;
        }
        let p = Path::new(s);
        if p.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("--scenario {s}: cannot read the directory"))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.is_file()
                        && f.extension()
                            .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("csv"))
                })
                .collect();
            if files.is_empty() {
                bail!(
                    "--scenario {s}: the directory holds no .csv file (a drive directory holds \
                     CSV recordings with columns t,a_x,w_pitch[,theta])"
                );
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
            bail!(
                "--scenario {s}: no such file or directory (give `builtin`, `builtin-lap`, a CSV file or a directory of them)"
            );
        }
    }
    Ok(out)
}

/// The inputs among `specs` (for the output-directory check): the files and the directories
/// named.
pub fn inputs<'a>(specs: &'a [String]) -> Vec<Input<'a>> {
    specs
        .iter()
        .filter(|s| s.as_str() != "builtin" && s.as_str() != "builtin-lap")
        .map(|s| ("--scenario", Path::new(s.as_str())))
        .collect()
}

/// Load the drives at `dt` (each bounded by `--max-samples`; `samples` keeps only the first N
/// samples of each). Two drives with the same name are an error (results are keyed by name).
pub fn load(
    specs: &[DriveSpec],
    read: &ReadArgs,
    dt: f64,
    samples: Option<usize>,
    allow_expensive: bool,
) -> Result<Vec<Drive>> {
    load_channel(specs, read, dt, samples, allow_expensive, None)
}

/// [`load`] for one cueing channel: without a channel, longitudinal recordings as [`load`]
/// does; with one, 6-DoF recordings projected on the channel ([`MotionScenario::channel`]; a
/// longitudinal recording projected on the longitudinal channel is bit for bit what the
/// longitudinal reader gives). `builtin` is the built-in 35 s drive and `builtin-lap` the 85 s
/// lap ([`MotionScenario::builtin_lap`]) either way: without a channel, the lap's longitudinal
/// channel.
pub fn load_channel(
    specs: &[DriveSpec],
    read: &ReadArgs,
    dt: f64,
    samples: Option<usize>,
    allow_expensive: bool,
    channel: Option<Channel>,
) -> Result<Vec<Drive>> {
    let mut out: Vec<Drive> = Vec::with_capacity(specs.len());
    if samples.is_some_and(|n| n < 2) {
        bail!("--samples must be ≥ 2");
    }
    for d in specs {
        let spec = d
            .path
            .as_ref()
            .map_or_else(|| d.split.as_str().to_string(), |p| p.display().to_string());
        let lap = d.path.is_none() && d.split == Split::BuiltinLap;
        let s = if let Some(channel) = channel.or(lap.then_some(Channel::Longitudinal)) {
            let m = match (&d.path, d.split) {
                (None, Split::Builtin) => MotionScenario::from_longitudinal(
                    &read
                        .load("builtin", dt, allow_expensive)
                        .with_context(|| format!("drive {spec}"))?,
                ),
                (path, _) => load_motion(read, path.as_deref(), dt)
                    .with_context(|| format!("drive {spec}"))?,
            };
            let m = match samples {
                Some(n) => m.truncated(n)?,
                None => m,
            };
            m.channel(channel)?
        } else {
            let s = read
                .load(&spec, dt, allow_expensive)
                .with_context(|| format!("drive {spec}"))?;
            match samples {
                Some(n) => s.truncated(n)?,
                None => s,
            }
        };
        if let Some(o) = out.iter().find(|o| o.scenario.name() == s.name()) {
            bail!(
                "two drives are named `{}` ({} and {}); rename one",
                s.name(),
                o.path
                    .as_ref()
                    .map_or("builtin".into(), |p| p.display().to_string()),
                spec
            );
        }
        out.push(Drive {
            scenario: s,
            path: d.path.clone(),
            split: d.split,
        });
    }
    Ok(out)
}

/// Read a 6-DoF recording (`None`: the built-in lap) within `--max-samples` / `--max-gap`,
/// printing the reader's warnings on stderr.
pub fn load_motion(read: &ReadArgs, path: Option<&Path>, dt: f64) -> Result<MotionScenario> {
    let opts = ReadOptions::default()
        .with_max_samples(read.max_samples)
        .with_max_gap(read.max_gap);
    opts.validate()?;
    let m = match path {
        None => {
            let m = MotionScenario::builtin_lap(dt)?;
            if m.len() > read.max_samples {
                bail!(
                    "the built-in lap at dt = {dt} s has {} samples, more than --max-samples = {}",
                    m.len(),
                    read.max_samples
                );
            }
            m
        }
        Some(p) => MotionScenario::from_csv_path_with(p, dt, &opts)?,
    };
    for w in m.warnings() {
        eprintln!("warning: scenario {}: {w}", m.name());
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_follow_the_directory() {
        assert_eq!(
            Split::of(Path::new("data/drives/train/a.csv")),
            Split::Training
        );
        assert_eq!(
            Split::of(Path::new("/x/validation/b.csv")),
            Split::Validation
        );
        assert_eq!(Split::of(Path::new("b.csv")), Split::Other);
    }

    #[test]
    fn directories_expand_to_their_csv_files() {
        let d = std::env::temp_dir().join(format!("mca-drives-unit-{}", std::process::id()));
        let train = d.join("train");
        std::fs::create_dir_all(&train).unwrap();
        std::fs::write(train.join("b.csv"), "t,a_x,w_pitch\n").unwrap();
        std::fs::write(train.join("a.CSV"), "t,a_x,w_pitch\n").unwrap();
        std::fs::write(train.join("notes.txt"), "x").unwrap();
        let specs = expand(&[
            train.display().to_string(),
            "builtin".into(),
            train.join("b.csv").display().to_string(),
        ])
        .unwrap();
        assert_eq!(specs.len(), 3);
        assert_eq!(
            specs[0].path.as_deref(),
            Some(train.join("a.CSV").as_path())
        );
        assert_eq!(specs[0].split, Split::Training);
        assert_eq!(specs[2].split, Split::Builtin);
        let empty = d.join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        let e = expand(&[empty.display().to_string()]).unwrap_err();
        assert!(e.to_string().contains("no .csv file"), "{e}");
        assert!(expand(&[d.join("nope").display().to_string()]).is_err());
        let _ = std::fs::remove_dir_all(&d);
    }
}
