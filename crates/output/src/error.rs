//! The error type of `mca-output`.

use crate::check::list;
use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong when checking an output directory or writing into it.
///
/// An OS error is the [`std::error::Error::source`] and not repeated in the message, so a chain
/// printer shows it once: `cannot create output directory out: Permission denied (os error 13)`.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OutputError {
    /// The handler of Ctrl-C, SIGTERM and SIGHUP could not be installed.
    #[error("cannot install the Ctrl-C handler")]
    Handler(#[source] ctrlc::Error),
    /// The output directory is, or holds, an input of the command.
    #[error(
        "--out {} {} the input {} ({flag}): an output directory may not hold the command's \
         inputs (its results could replace them); choose another --out",
        out.display(), if *is { "is" } else { "contains" }, input.display()
    )]
    InputInOutput {
        /// The output directory, as given.
        out: PathBuf,
        /// The input, as given.
        input: PathBuf,
        /// The flag that named the input (`--scenario`, `--config`, …).
        flag: String,
        /// Whether the input is the output directory itself (else it is inside it).
        is: bool,
    },
    /// The output directory exists and is not a directory.
    #[error("--out {} exists and is not a directory", out.display())]
    NotADirectory {
        /// The output path.
        out: PathBuf,
    },
    /// The output directory could not be created.
    #[error("cannot create output directory {}", out.display())]
    CreateDir {
        /// The output directory.
        out: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The output directory is not writable (a probe file could not be written).
    #[error("cannot write into output directory {}", out.display())]
    NotWritable {
        /// The output directory.
        out: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The output directory holds earlier results and `--force` was not given.
    #[error(
        "--out {} already holds results ({}); pass --force to replace them, or choose another \
         directory",
        out.display(), list(old)
    )]
    HoldsResults {
        /// The output directory.
        out: PathBuf,
        /// The earlier results found there.
        old: Vec<String>,
    },
    /// The output directory of a command that can resume its runs holds earlier results and
    /// neither `--resume` nor `--force` was given.
    #[error(
        "--out {} already holds results ({}); pass --resume to continue its runs, --force to \
         replace them, or choose another directory",
        out.display(), list(old)
    )]
    HoldsResumable {
        /// The output directory.
        out: PathBuf,
        /// The earlier results found there.
        old: Vec<String>,
    },
    /// Results of the command appeared in the output directory while it ran (without
    /// `--force`): they are not overwritten.
    #[error(
        "--out {} gained results during the run ({}); not overwritten (pass --force to replace \
         them)",
        out.display(), list(old)
    )]
    GainedResults {
        /// The output directory.
        out: PathBuf,
        /// The results that appeared.
        old: Vec<String>,
    },
    /// `--force` would replace a result, but a directory of that name is in the way.
    #[error(
        "--force: {} is a directory, not a result of this command; remove or rename it",
        path.display()
    )]
    DirectoryInTheWay {
        /// The directory.
        path: PathBuf,
    },
    /// A staging directory, a staged file or a temporary file could not be created.
    #[error("cannot create {}", path.display())]
    Create {
        /// The path.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A file could not be written (or moved to its final name).
    #[error("cannot write {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A staged file could not be moved into the output directory (what was moved is moved
    /// back).
    #[error("cannot move {} into place", path.display())]
    Move {
        /// The destination.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
}
