//! The output directory of a resumable experiment (`mca tune`, `mca study`) once opened
//! ([`crate::resume::open`]): the earlier results removed at the first write ([`ResultDir`]), the
//! ledger of the runs resumed ([`resumed`]), and the lines that say what happened
//! ([`Opening::note`], [`failed_runs_warning`], [`implausible_warning`]). The caller writes the
//! files and prints the lines.
//!
//! ```
//! use mca_tuning::results::failed_runs_warning;
//!
//! assert_eq!(failed_runs_warning(&[], 3, 4), None);
//! assert_eq!(
//!     failed_runs_warning(&["ga run 2".into()], 3, 4).unwrap(),
//!     "warning: 1 of 3 runs failed (ga run 2); their reasons are in runs.csv (exit status 4)"
//! );
//! ```

use crate::TuningError;
use crate::error::ResumeProblem;
use crate::ledger::{Entry, Ledger};
use crate::resume::Opening;
use std::path::{Path, PathBuf};

/// A resumed state file: its path and its JSON (whose `resume` record matched).
pub type State = (PathBuf, serde_json::Value);

/// An experiment's output directory with the earlier results to remove before the first file
/// is written (`--force`: all of them; `--resume`: those written again at the end).
#[derive(Clone, Debug, PartialEq)]
pub struct ResultDir {
    dir: PathBuf,
    stale: Vec<PathBuf>,
}

impl ResultDir {
    /// The directory `dir`, with the earlier results `stale`.
    pub fn new(dir: &Path, stale: Vec<PathBuf>) -> Self {
        Self {
            dir: dir.to_path_buf(),
            stale,
        }
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The earlier results still to remove.
    pub fn stale(&self) -> &[PathBuf] {
        &self.stale
    }

    /// Remove the earlier results (files or directories; one already gone is no error), once.
    ///
    /// # Errors
    /// [`TuningError::RemoveResult`] naming the first that cannot be removed (it and the ones
    /// after it stay to remove).
    pub fn clear_stale(&mut self) -> Result<(), TuningError> {
        while let Some(p) = self.stale.first() {
            let removed = if p.is_dir() {
                std::fs::remove_dir_all(p)
            } else {
                std::fs::remove_file(p)
            };
            match removed {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(source) => {
                    return Err(TuningError::RemoveResult {
                        path: p.display().to_string(),
                        source,
                    });
                }
            }
            self.stale.remove(0);
        }
        Ok(())
    }

    /// The path of the result `name` in the directory, once the earlier results are removed
    /// ([`ResultDir::clear_stale`]).
    ///
    /// # Errors
    /// As [`ResultDir::clear_stale`].
    pub fn path(&mut self, name: &str) -> Result<PathBuf, TuningError> {
        self.clear_stale()?;
        Ok(self.dir.join(name))
    }
}

impl Opening {
    /// The line to say before any work: `--resume` on the directory `dir` that holds nothing
    /// to continue.
    pub fn note(&self, dir: &Path) -> Option<String> {
        matches!(self, Opening::Fresh { resume_asked: true }).then(|| {
            format!(
                "--resume: {} holds no earlier results; starting from the first run",
                dir.display()
            )
        })
    }

    /// The output directory `dir` with its stale results, and the state file resumed (if
    /// any).
    ///
    /// # Errors
    /// The names of the earlier results, for [`Opening::Refuse`].
    pub fn into_parts(self, dir: &Path) -> Result<(ResultDir, Option<State>), Vec<String>> {
        match self {
            Opening::Refuse { old } => Err(old),
            Opening::Resume { path, state, stale } => {
                Ok((ResultDir::new(dir, stale), Some((path, state))))
            }
            Opening::Replace { stale } => Ok((ResultDir::new(dir, stale), None)),
            Opening::Fresh { .. } => Ok((ResultDir::new(dir, Vec::new()), None)),
        }
    }
}

/// The ledger of the state file resumed in `dir` (`None`: an empty ledger), read by `read`
/// ([`crate::resume::horizon_ledger`], [`crate::fidelity_runs::ledger`]), and the line that
/// says what it holds.
///
/// # Errors
/// [`TuningError::Resume`] naming `dir` if the recorded runs do not parse.
pub fn resumed<D: Entry, F: Entry<Key = D::Key>>(
    dir: &Path,
    state: Option<&State>,
    read: impl FnOnce(&str, &serde_json::Value) -> Result<Ledger<D, F>, ResumeProblem>,
) -> Result<(Ledger<D, F>, Option<String>), TuningError> {
    let Some((path, v)) = state else {
        return Ok((Ledger::default(), None));
    };
    let l = read(&path.display().to_string(), v).map_err(|problem| TuningError::Resume {
        dir: dir.display().to_string(),
        problem,
    })?;
    let line = format!(
        "--resume: {} completed and {} failed runs recorded in {}",
        l.done().count(),
        l.failed().count(),
        path.parent().unwrap_or(path).display()
    );
    Ok((l, Some(line)))
}

/// The warning for the failed runs named in `which` (e.g. `ga run 2`) of `total`, which end
/// the command with exit status `status` (`None` if no run failed).
pub fn failed_runs_warning(which: &[String], total: usize, status: i32) -> Option<String> {
    (!which.is_empty()).then(|| {
        format!(
            "warning: {} of {total} runs failed ({}); their reasons are in runs.csv (exit status \
             {status})",
            which.len(),
            which.join(", "),
        )
    })
}

/// The warning for the implausible samples of the tuning drives (`(name, count, samples)`;
/// those with a count only), which end the command with exit status `status` (`None` if no
/// drive has any).
pub fn implausible_warning(drives: &[(String, usize, usize)], status: i32) -> Option<String> {
    let bad: Vec<String> = drives
        .iter()
        .filter(|d| d.1 > 0)
        .map(|(name, n, len)| format!("{name}: {n} of {len}"))
        .collect();
    (!bad.is_empty()).then(|| {
        format!(
            "warning: tune: implausible vehicle samples, clipped or held by the plausibility \
             guard in every candidate's run ({}; exit status {status})",
            bad.join(", ")
        )
    })
}

/// A report as the pretty JSON text of `best.json` (its objects' keys sorted,
/// [`crate::report_json`]).
///
/// # Errors
/// [`TuningError::Serialise`] (cannot happen for the crate's reports).
pub fn pretty_json(
    what: &'static str,
    report: &impl serde::Serialize,
) -> Result<Vec<u8>, TuningError> {
    let v = crate::report_json(what, report)?;
    serde_json::to_string_pretty(&v)
        .map(String::into_bytes)
        .map_err(|e| TuningError::Serialise {
            what,
            error: e.to_string(),
        })
}

/// The files of an experiment's state, in the order written (name, contents).
pub type Files = Vec<(&'static str, Vec<u8>)>;
