//! Writing results: a staging directory moved into place as a whole ([`Staging`]), and single
//! files written through a temporary name ([`write_atomic`], [`render_atomic`]).

use crate::OutputError;
use crate::check::{Input, check, create_writable};
use crate::interrupt::{cleanup_list, create_registered, deregister, register};
use std::io::Write;
use std::path::{Path, PathBuf};

/// [`check`], then create `out` and check it is writable; returns the staging area.
///
/// `names` are *all* the files the command can write (its results, whichever options it ran
/// with): without `force` any of them in `out` is refused, with `force` [`Staging::commit`]
/// replaces all of them, so no file of an earlier run of the command stays beside the new ones.
///
/// # Errors
/// Those of [`check`] and [`create_writable`], or [`OutputError::Create`] for the staging
/// directory.
pub fn prepare(
    out: &Path,
    names: &[&str],
    inputs: &[Input<'_>],
    force: bool,
) -> Result<Staging, OutputError> {
    check(out, names, inputs, force)?;
    let created = create_writable(out)?;
    Staging::new(out, names, force, created)
}

/// Files are written into a hidden staging directory inside the output directory and moved into
/// place only when everything succeeded, so a failed run leaves no output that looks complete.
pub struct Staging {
    out: PathBuf,
    dir: PathBuf,
    files: Vec<String>,
    /// Every file the command can write ([`prepare`]'s `names`).
    results: Vec<String>,
    force: bool,
    committed: bool,
    created_out: bool,
}

/// An entry of `dir` named `name` exists (a dangling symbolic link included).
fn present(dir: &Path, name: &str) -> bool {
    std::fs::symlink_metadata(dir.join(name)).is_ok()
}

/// Move `from` to `to` for each pair, in order; on an error, move the ones already moved back
/// (best effort) and return it.
fn move_all(pairs: &[(PathBuf, PathBuf)]) -> Result<(), OutputError> {
    for (i, (from, to)) in pairs.iter().enumerate() {
        if let Err(source) = std::fs::rename(from, to) {
            for (f, t) in pairs[..i].iter().rev() {
                let _ = std::fs::rename(t, f);
            }
            return Err(OutputError::Move {
                path: to.clone(),
                source,
            });
        }
    }
    Ok(())
}

/// The entries of `names` without repetitions, in order.
fn unique<'a>(names: impl Iterator<Item = &'a String>) -> Vec<&'a String> {
    names.fold(Vec::new(), |mut v, n| {
        if !v.contains(&n) {
            v.push(n);
        }
        v
    })
}

impl Staging {
    fn new(
        out: &Path,
        results: &[&str],
        force: bool,
        created_out: bool,
    ) -> Result<Self, OutputError> {
        let dir = out.join(format!(".mca-partial-{}", std::process::id()));
        create_registered(&dir, false, || std::fs::create_dir_all(&dir)).map_err(|source| {
            OutputError::Create {
                path: dir.clone(),
                source,
            }
        })?;
        Ok(Self {
            out: out.to_path_buf(),
            dir,
            files: Vec::new(),
            results: results.iter().map(|n| n.to_string()).collect(),
            force,
            committed: false,
            created_out,
        })
    }

    /// The staging path of output file `name`.
    pub fn path(&mut self, name: &str) -> PathBuf {
        self.files.push(name.to_string());
        self.dir.join(name)
    }

    /// Create output file `name` in the staging directory.
    ///
    /// # Errors
    /// [`OutputError::Create`].
    pub fn create(&mut self, name: &str) -> Result<std::io::BufWriter<std::fs::File>, OutputError> {
        let p = self.path(name);
        let f =
            std::fs::File::create(&p).map_err(|source| OutputError::Create { path: p, source })?;
        Ok(std::io::BufWriter::new(f))
    }

    /// Move every staged file into the output directory. With `--force`, every earlier result
    /// of the command in `DIR` (any of [`prepare`]'s `names`, also those this run did not write)
    /// is first moved aside into `DIR/.mca-replaced-<pid>/`, then the new files are moved in and
    /// the old ones deleted; if a move fails, what was moved is moved back. Files of `DIR` that
    /// are not among the command's results are never touched. Without `--force`, a result that
    /// appeared in `DIR` during the run is refused rather than overwritten.
    ///
    /// The Ctrl-C handler waits for the move to finish (it takes the same lock), so an
    /// interrupt never leaves `DIR` with half of the old and half of the new results.
    ///
    /// # Errors
    /// [`OutputError::GainedResults`], [`OutputError::DirectoryInTheWay`],
    /// [`OutputError::Create`] (the directory of the replaced results) or [`OutputError::Move`].
    pub fn commit(mut self) -> Result<(), OutputError> {
        let mut list = cleanup_list();
        let staged = unique(self.files.iter());
        let old: Vec<&String> = unique(self.results.iter().chain(staged.iter().copied()))
            .into_iter()
            .filter(|n| present(&self.out, n))
            .collect();
        if !old.is_empty() && !self.force {
            return Err(OutputError::GainedResults {
                out: self.out.clone(),
                old: old.iter().map(|n| n.to_string()).collect(),
            });
        }
        for n in &old {
            let p = self.out.join(n);
            if std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_dir()) {
                return Err(OutputError::DirectoryInTheWay { path: p });
            }
        }
        let aside = self
            .out
            .join(format!(".mca-replaced-{}", std::process::id()));
        if !old.is_empty() {
            std::fs::create_dir_all(&aside).map_err(|source| OutputError::Create {
                path: aside.clone(),
                source,
            })?;
        }
        let away: Vec<(PathBuf, PathBuf)> = old
            .iter()
            .map(|n| (self.out.join(n), aside.join(n)))
            .collect();
        let into: Vec<(PathBuf, PathBuf)> = staged
            .iter()
            .map(|n| (self.dir.join(n), self.out.join(n)))
            .collect();
        let moved = move_all(&away).and_then(|()| {
            move_all(&into).inspect_err(|_| {
                for (f, t) in away.iter().rev() {
                    let _ = std::fs::rename(t, f);
                }
            })
        });
        if !old.is_empty() {
            if moved.is_ok() {
                let _ = std::fs::remove_dir_all(&aside);
            } else {
                // Empty unless moving back failed too; then it holds the earlier results.
                let _ = std::fs::remove_dir(&aside);
            }
        }
        moved?;
        self.committed = true;
        let _ = std::fs::remove_dir(&self.dir);
        deregister(&mut list, &self.dir);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let mut list = cleanup_list();
            let _ = std::fs::remove_dir_all(&self.dir);
            deregister(&mut list, &self.dir);
            if self.created_out {
                // Only succeeds if it is still empty.
                let _ = std::fs::remove_dir(&self.out);
            }
        }
    }
}

/// The file name of `path` (empty if it has none), for a temporary name beside it.
fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Rename `tmp` to `path` under the registry's lock once `res` is `Ok`; remove `tmp` on an
/// error, and deregister it either way.
fn finish<E: From<OutputError>>(tmp: &Path, path: &Path, res: Result<(), E>) -> Result<(), E> {
    let mut list = cleanup_list();
    let res = res.and_then(|()| {
        std::fs::rename(tmp, path).map_err(|source| {
            E::from(OutputError::Write {
                path: path.to_path_buf(),
                source,
            })
        })
    });
    if res.is_err() {
        let _ = std::fs::remove_file(tmp);
    }
    deregister(&mut list, tmp);
    res
}

/// Write a file via a temporary name and a rename, so a reader never sees half a file (the
/// temporary file is removed on a Ctrl-C).
///
/// # Errors
/// [`OutputError::Create`] or [`OutputError::Write`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = path.with_file_name(format!(
        ".{}.mca-partial-{}",
        file_name(path),
        std::process::id()
    ));
    let res = create_registered(&tmp, false, || std::fs::File::create(&tmp))
        .map_err(|source| OutputError::Create {
            path: tmp.clone(),
            source,
        })
        .and_then(|mut f| {
            f.write_all(bytes).map_err(|source| OutputError::Write {
                path: tmp.clone(),
                source,
            })
        });
    finish(&tmp, path, res)
}

/// Let `f` write a file at a temporary path, then move it to `path` (the temporary file is
/// removed on an error or a Ctrl-C).
///
/// # Errors
/// `f`'s error, or [`OutputError::Write`] (converted into `E`) if the rename fails.
pub fn render_atomic<E: From<OutputError>>(
    path: &Path,
    f: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    // Keep the extension (plotters picks nothing from it, but a reader might).
    let tmp = path.with_file_name(format!(
        ".mca-partial-{}-{}",
        std::process::id(),
        file_name(path)
    ));
    register(&tmp);
    let res = f(&tmp);
    finish(&tmp, path, res)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    fn fresh(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mca-out-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn force_replaces_every_earlier_result_and_keeps_other_files() {
        let d = fresh("force");
        std::fs::create_dir_all(&d).unwrap();
        for (n, text) in [
            ("a.csv", "old a"),
            ("b.svg", "old b"),
            ("notes.txt", "mine"),
        ] {
            std::fs::write(d.join(n), text).unwrap();
        }
        let results = ["a.csv", "b.svg", "c.json"];
        // Without --force the earlier results are refused.
        assert!(prepare(&d, &results, &[], false).is_err());
        let mut st = prepare(&d, &results, &[], true).unwrap();
        std::fs::write(st.path("a.csv"), "new a").unwrap();
        std::fs::write(st.path("c.json"), "new c").unwrap();
        st.commit().unwrap();
        assert_eq!(names(&d), ["a.csv", "c.json", "notes.txt"]);
        assert_eq!(std::fs::read_to_string(d.join("a.csv")).unwrap(), "new a");
        assert_eq!(
            std::fs::read_to_string(d.join("notes.txt")).unwrap(),
            "mine"
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_result_that_appears_during_the_run_is_not_overwritten() {
        let d = fresh("race");
        let mut st = prepare(&d, &["a.csv"], &[], false).unwrap();
        std::fs::write(st.path("a.csv"), "new").unwrap();
        std::fs::write(d.join("a.csv"), "someone else's").unwrap();
        let e = st.commit().unwrap_err();
        assert!(matches!(&e, OutputError::GainedResults { old, .. } if old == &["a.csv"]));
        assert!(e.to_string().contains("(a.csv)"), "{e}");
        assert_eq!(
            std::fs::read_to_string(d.join("a.csv")).unwrap(),
            "someone else's"
        );
        assert_eq!(names(&d), ["a.csv"]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_failed_move_restores_the_earlier_results() {
        let d = fresh("undo");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("a.csv"), "old a").unwrap();
        std::fs::write(d.join("b.csv"), "old b").unwrap();
        let mut st = prepare(&d, &["a.csv", "b.csv"], &[], true).unwrap();
        std::fs::write(st.path("a.csv"), "new a").unwrap();
        // Registered but never written: its move fails after a.csv's.
        let _ = st.path("b.csv");
        match st.commit() {
            Err(OutputError::Move { path, .. }) => assert_eq!(path, d.join("b.csv")),
            r => panic!("{r:?}"),
        }
        assert_eq!(names(&d), ["a.csv", "b.csv"]);
        assert_eq!(std::fs::read_to_string(d.join("a.csv")).unwrap(), "old a");
        assert_eq!(std::fs::read_to_string(d.join("b.csv")).unwrap(), "old b");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_dropped_staging_removes_what_it_created() {
        let d = fresh("drop");
        let mut st = prepare(&d, &["a.csv"], &[], false).unwrap();
        std::fs::write(st.path("a.csv"), "half").unwrap();
        drop(st);
        assert!(!d.exists());
    }

    #[test]
    fn atomic_writes_leave_the_file_and_no_temporary() {
        let d = fresh("atomic");
        std::fs::create_dir_all(&d).unwrap();
        write_atomic(&d.join("best.json"), b"{}").unwrap();
        write_atomic(&d.join("best.json"), b"{\"a\":1}").unwrap();
        assert_eq!(names(&d), ["best.json"]);
        assert_eq!(std::fs::read(d.join("best.json")).unwrap(), b"{\"a\":1}");
        render_atomic::<OutputError>(&d.join("p.svg"), |p| {
            std::fs::write(p, "<svg/>").map_err(|source| OutputError::Write {
                path: p.to_path_buf(),
                source,
            })
        })
        .unwrap();
        assert_eq!(names(&d), ["best.json", "p.svg"]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_failed_render_leaves_neither_file_nor_temporary() {
        let d = fresh("render");
        std::fs::create_dir_all(&d).unwrap();
        let r = render_atomic(&d.join("p.svg"), |p| {
            std::fs::write(p, "half").unwrap();
            Err(OutputError::DirectoryInTheWay {
                path: p.to_path_buf(),
            })
        });
        assert!(matches!(r, Err(OutputError::DirectoryInTheWay { .. })));
        assert!(names(&d).is_empty(), "{:?}", names(&d));
        // A missing directory: the temporary file cannot be created.
        let e = write_atomic(&d.join("none/best.json"), b"{}").unwrap_err();
        assert!(matches!(e, OutputError::Create { .. }), "{e:?}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
