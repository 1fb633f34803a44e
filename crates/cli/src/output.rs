//! Output directories: never overwrite results or inputs, stage files until everything
//! succeeded, check `--out` before the work starts, and clean up on error and on Ctrl-C.
//!
//! * [`prepare`] refuses an output directory that holds an input of the command (`--scenario`,
//!   `--config`, …) or, without `--force`, any of the files the command writes; it creates the
//!   directory and checks that it is writable *before* any simulation runs.
//! * [`Staging`] (simulate, compare, export-qp, omct) writes into
//!   `DIR/.mca-partial-<pid>/` and moves the files into `DIR` only when all of them were
//!   written; with `--force` the command's earlier results in `DIR` — every file it can write,
//!   also those this run does not (the SVGs `simulate --channels all --no-plots` skips) — are replaced as a
//!   whole ([`Staging::commit`]), a user's other files are kept. On an error (drop) or a Ctrl-C
//!   the staging directory is removed, and so is `DIR` if this command created it and it is
//!   still empty.
//! * [`write_atomic`] (tune, study) writes one file through a temporary name and a rename; these
//!   commands keep a ledger in `DIR` to resume from, so `--force` removes their earlier results
//!   (`tune::RESULT_FILES`) at the first write instead of staging.
//! * [`install_interrupt`]: the handler of SIGINT (Ctrl-C), SIGTERM and SIGHUP alike (`ctrlc`'s
//!   `termination` feature). Every staging directory and temporary file is registered while it
//!   exists, and the handler removes them before the process exits (status 130 for all three
//!   signals); a move into place in progress is finished first, so `DIR` never holds a
//!   half-moved result set. The budget guard (crate::budget) stops a command the same way
//!   ([`stop_as_interrupted`], [`remove_partial_and_exit`]), with status 1.

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

/// Exit status of an interrupted command: 128 + SIGINT, also after a SIGTERM or a SIGHUP (the
/// handler is told no signal number, and one status for "interrupted" is simpler to script).
pub const INTERRUPTED: i32 = 130;

/// Paths to remove if the process is interrupted: staging directories and temporary files
/// (`false`), and output directories this process created, removed only if empty (`true`).
static CLEANUP: Mutex<Vec<(PathBuf, bool)>> = Mutex::new(Vec::new());

fn cleanup_list() -> MutexGuard<'static, Vec<(PathBuf, bool)>> {
    CLEANUP.lock().unwrap_or_else(|e| e.into_inner())
}

fn register(p: &Path) {
    cleanup_list().push((p.to_path_buf(), false));
}

/// Run `create` (which makes `p`) and register `p` under one hold of the lock, so an interrupt
/// arriving in between cannot miss it: the handler takes the same lock, so it sees either
/// nothing created or `p` registered. `p` is registered before `create` runs, so a partial
/// creation is removed too.
fn create_registered<T>(
    p: &Path,
    if_empty: bool,
    create: impl FnOnce() -> std::io::Result<T>,
) -> std::io::Result<T> {
    let mut list = cleanup_list();
    list.push((p.to_path_buf(), if_empty));
    let r = create();
    if r.is_err() {
        deregister(&mut list, p);
    }
    r
}

fn deregister(list: &mut Vec<(PathBuf, bool)>, p: &Path) {
    list.retain(|(q, _)| q != p);
}

/// Remove a staging directory or temporary file; retried, since the main thread may be
/// creating a file in it at the same moment.
fn remove_path(p: &Path) {
    for _ in 0..50 {
        let r = if p.is_dir() {
            std::fs::remove_dir_all(p)
        } else {
            std::fs::remove_file(p)
        };
        match r {
            Ok(()) => return,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return,
            Err(_) => std::thread::sleep(std::time::Duration::from_millis(10)),
        }
    }
}

/// What the first Ctrl-C does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnInterrupt {
    /// Remove the staging files and exit at once (simulate, bench, export-qp).
    Exit,
    /// Set the flag so that the command finishes its current evaluations and keeps the
    /// completed runs (tune, study); a second Ctrl-C exits at once.
    Finish,
}

/// The installed handler's mode and flag.
static FLAG: OnceLock<(OnInterrupt, Arc<AtomicBool>)> = OnceLock::new();

/// Install the handler of Ctrl-C, SIGTERM and SIGHUP (once per process) and return its flag.
pub fn install_interrupt(mode: OnInterrupt) -> Result<Arc<AtomicBool>> {
    if let Some((_, f)) = FLAG.get() {
        return Ok(f.clone());
    }
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    ctrlc::set_handler(move || {
        let again = f.swap(true, Ordering::SeqCst);
        if mode == OnInterrupt::Finish && !again {
            eprintln!("\ninterrupted: finishing the current evaluations, keeping completed runs …");
            return;
        }
        remove_partial_and_exit("\ninterrupted: partial output removed", INTERRUPTED);
    })
    .context("cannot install the Ctrl-C handler")?;
    let _ = FLAG.set((mode, flag.clone()));
    Ok(flag)
}

/// Remove every registered staging directory and temporary file (and the output directories
/// this process created, if still empty), print `message` and exit with `code`: what an
/// interrupt does, also used by the budget guard (crate::budget).
pub fn remove_partial_and_exit(message: &str, code: i32) -> ! {
    // Waits for a move into place in progress (it holds the lock), then removes what is
    // staged; the process exits while holding the lock, so nothing is staged after this.
    let list = cleanup_list();
    for (p, _) in list.iter().filter(|(_, if_empty)| !if_empty) {
        remove_path(p);
    }
    for (p, _) in list.iter().filter(|(_, if_empty)| *if_empty) {
        let _ = std::fs::remove_dir(p);
    }
    eprintln!("{message}");
    std::process::exit(code);
}

/// Stop the command as a first interrupt does: with [`OnInterrupt::Finish`] (tune, study) set
/// the flag and return `true` (the command finishes its current evaluations and returns);
/// otherwise return `false` (the caller then calls [`remove_partial_and_exit`]).
pub fn stop_as_interrupted() -> bool {
    match FLAG.get() {
        Some((OnInterrupt::Finish, f)) => {
            f.store(true, Ordering::SeqCst);
            true
        }
        _ => false,
    }
}

/// `p` made absolute with symbolic links resolved, also when (its tail) does not exist yet.
fn resolved(p: &Path) -> PathBuf {
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    // Lexically normalise first (`a/../b`), then resolve the longest existing ancestor.
    let mut norm = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                norm.pop();
            }
            Component::CurDir => {}
            c => norm.push(c),
        }
    }
    let mut tail = Vec::new();
    let mut head = norm.as_path();
    loop {
        if let Ok(c) = head.canonicalize() {
            let mut out = c;
            for t in tail.iter().rev() {
                out.push(t);
            }
            return out;
        }
        match (head.file_name(), head.parent()) {
            (Some(name), Some(parent)) => {
                tail.push(name.to_os_string());
                head = parent;
            }
            _ => return norm,
        }
    }
}

/// An input of the command, with the flag that named it (for messages).
pub type Input<'a> = (&'a str, &'a Path);

/// Refuse an output directory that is, or holds, one of the inputs.
pub fn check_inputs_outside(out: &Path, inputs: &[Input<'_>]) -> Result<()> {
    let o = resolved(out);
    for (flag, input) in inputs {
        let i = resolved(input);
        if i.starts_with(&o) {
            bail!(
                "--out {} {} the input {} ({flag}): an output directory may not hold the \
                 command's inputs (its results could replace them); choose another --out",
                out.display(),
                if i == o { "is" } else { "contains" },
                input.display()
            );
        }
    }
    Ok(())
}

/// The files among `names` that already exist in `out`.
pub fn existing(out: &Path, names: &[&str]) -> Vec<String> {
    names
        .iter()
        .filter(|n| out.join(n).exists())
        .map(|n| n.to_string())
        .collect()
}

/// Shorten a list of file names for a message.
pub fn list(names: &[String]) -> String {
    if names.len() <= 4 {
        names.join(", ")
    } else {
        format!("{}, … ({} files)", names[..3].join(", "), names.len())
    }
}

/// Create `out` (if missing) and check it is a writable directory; returns whether it was
/// created here.
pub fn create_writable(out: &Path) -> Result<bool> {
    if out.exists() && !out.is_dir() {
        bail!("--out {} exists and is not a directory", out.display());
    }
    let created = !out.exists();
    let mk = || std::fs::create_dir_all(out);
    if created {
        create_registered(out, true, mk)
    } else {
        mk()
    }
    .with_context(|| format!("cannot create output directory {}", out.display()))?;
    let probe = out.join(format!(".mca-probe-{}", std::process::id()));
    let res = std::fs::File::create(&probe).and_then(|mut f| f.write_all(b"probe"));
    let _ = std::fs::remove_file(&probe);
    if let Err(e) = res {
        if created {
            let mut list = cleanup_list();
            let _ = std::fs::remove_dir(out);
            deregister(&mut list, out);
        }
        return Err(e)
            .with_context(|| format!("cannot write into output directory {}", out.display()));
    }
    Ok(created)
}

/// The checks every command that writes `names` into `out` makes before any work: inputs
/// outside `out`, no earlier results unless `force`.
pub fn check(out: &Path, names: &[&str], inputs: &[Input<'_>], force: bool) -> Result<()> {
    check_inputs_outside(out, inputs)?;
    let old = existing(out, names);
    if !old.is_empty() && !force {
        bail!(
            "--out {} already holds results ({}); pass --force to replace them, or choose \
             another directory",
            out.display(),
            list(&old)
        );
    }
    Ok(())
}

/// The refusal of an output directory that holds the earlier results `old` of a command that
/// can resume its runs (`tune`, `study`).
pub fn resumable_refusal(out: &Path, old: &[String]) -> anyhow::Error {
    anyhow::anyhow!(
        "--out {} already holds results ({}); pass --resume to continue its runs, --force to \
         replace them, or choose another directory",
        out.display(),
        list(old)
    )
}

/// [`check`] for a command that can resume its runs: earlier results are refused unless
/// `force` or `resume` ([`resumable_refusal`]).
pub fn check_resumable(
    out: &Path,
    names: &[&str],
    inputs: &[Input<'_>],
    force: bool,
    resume: bool,
) -> Result<()> {
    check_inputs_outside(out, inputs)?;
    if !force && !resume {
        let old = existing(out, names);
        if !old.is_empty() {
            return Err(resumable_refusal(out, &old));
        }
    }
    Ok(())
}

/// [`check`], then create `out` and check it is writable; returns the staging area.
///
/// `names` are *all* the files the command can write (its results, whichever options it ran
/// with): without `force` any of them in `out` is refused, with `force` [`Staging::commit`]
/// replaces all of them, so no file of an earlier run of the command stays beside the new ones.
pub fn prepare(out: &Path, names: &[&str], inputs: &[Input<'_>], force: bool) -> Result<Staging> {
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
fn move_all(pairs: &[(PathBuf, PathBuf)]) -> Result<()> {
    for (i, (from, to)) in pairs.iter().enumerate() {
        if let Err(e) = std::fs::rename(from, to) {
            for (f, t) in pairs[..i].iter().rev() {
                let _ = std::fs::rename(t, f);
            }
            return Err(e).with_context(|| format!("cannot move {} into place", to.display()));
        }
    }
    Ok(())
}

impl Staging {
    fn new(out: &Path, results: &[&str], force: bool, created_out: bool) -> Result<Self> {
        let dir = out.join(format!(".mca-partial-{}", std::process::id()));
        create_registered(&dir, false, || std::fs::create_dir_all(&dir))
            .with_context(|| format!("cannot create {}", dir.display()))?;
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
    pub fn create(&mut self, name: &str) -> Result<std::io::BufWriter<std::fs::File>> {
        let p = self.path(name);
        let f =
            std::fs::File::create(&p).with_context(|| format!("cannot create {}", p.display()))?;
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
    pub fn commit(mut self) -> Result<()> {
        let mut list = cleanup_list();
        let mut staged: Vec<&String> = Vec::new();
        for f in &self.files {
            if !staged.contains(&f) {
                staged.push(f);
            }
        }
        let old: Vec<&String> = self
            .results
            .iter()
            .chain(staged.iter().copied())
            .filter(|n| present(&self.out, n))
            .fold(Vec::new(), |mut v, n| {
                if !v.contains(&n) {
                    v.push(n);
                }
                v
            });
        if !old.is_empty() && !self.force {
            let names: Vec<String> = old.iter().map(|n| n.to_string()).collect();
            bail!(
                "--out {} gained results during the run ({}); not overwritten (pass --force to \
                 replace them)",
                self.out.display(),
                self::list(&names)
            );
        }
        for n in &old {
            let p = self.out.join(n);
            if std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_dir()) {
                bail!(
                    "--force: {} is a directory, not a result of this command; remove or rename \
                     it",
                    p.display()
                );
            }
        }
        let aside = self
            .out
            .join(format!(".mca-replaced-{}", std::process::id()));
        if !old.is_empty() {
            std::fs::create_dir_all(&aside)
                .with_context(|| format!("cannot create {}", aside.display()))?;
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

/// Write a file via a temporary name and a rename, so a reader never sees half a file (the
/// temporary file is removed on a Ctrl-C).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.mca-partial-{}", std::process::id()));
    let res = (|| -> Result<()> {
        let mut f = create_registered(&tmp, false, || std::fs::File::create(&tmp))
            .with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(bytes)
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        Ok(())
    })();
    let mut list = cleanup_list();
    let res = res.and_then(|()| {
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
    });
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    deregister(&mut list, &tmp);
    res
}

/// Let `f` write a file at a temporary path, then move it to `path` (the temporary file is
/// removed on an error or a Ctrl-C).
pub fn render_atomic<E: Into<anyhow::Error>>(
    path: &Path,
    f: impl FnOnce(&Path) -> std::result::Result<(), E>,
) -> Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Keep the extension (plotters picks nothing from it, but a reader might).
    let tmp = path.with_file_name(format!(".mca-partial-{}-{name}", std::process::id()));
    register(&tmp);
    let res = f(&tmp).map_err(Into::into);
    let mut list = cleanup_list();
    let res = res.and_then(|()| {
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
    });
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    deregister(&mut list, &tmp);
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolved_handles_missing_tails_and_dots() {
        let base = std::env::temp_dir().canonicalize().unwrap();
        let p = resolved(&base.join("mca-none-such/a/../b"));
        assert_eq!(p, base.join("mca-none-such/b"));
    }

    #[test]
    fn inputs_inside_the_output_are_refused() {
        let d = std::env::temp_dir().join(format!("mca-out-unit-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let f = d.join("in.csv");
        std::fs::write(&f, "x").unwrap();
        assert!(check_inputs_outside(&d, &[("--scenario", &f)]).is_err());
        assert!(check_inputs_outside(&d.join("sub"), &[("--scenario", &f)]).is_ok());
        assert!(check_inputs_outside(&f, &[("--scenario", &f)]).is_err());
        let _ = std::fs::remove_dir_all(&d);
    }

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn force_replaces_every_earlier_result_and_keeps_other_files() {
        let d = std::env::temp_dir().join(format!("mca-out-force-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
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
        let d = std::env::temp_dir().join(format!("mca-out-race-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let mut st = prepare(&d, &["a.csv"], &[], false).unwrap();
        std::fs::write(st.path("a.csv"), "new").unwrap();
        std::fs::write(d.join("a.csv"), "someone else's").unwrap();
        let e = st.commit().unwrap_err();
        assert!(format!("{e:#}").contains("a.csv"), "{e:#}");
        assert_eq!(
            std::fs::read_to_string(d.join("a.csv")).unwrap(),
            "someone else's"
        );
        assert_eq!(names(&d), ["a.csv"]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_failed_move_restores_the_earlier_results() {
        let d = std::env::temp_dir().join(format!("mca-out-undo-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("a.csv"), "old a").unwrap();
        std::fs::write(d.join("b.csv"), "old b").unwrap();
        let mut st = prepare(&d, &["a.csv", "b.csv"], &[], true).unwrap();
        std::fs::write(st.path("a.csv"), "new a").unwrap();
        // Registered but never written: its move fails after a.csv's.
        let _ = st.path("b.csv");
        assert!(st.commit().is_err());
        assert_eq!(names(&d), ["a.csv", "b.csv"]);
        assert_eq!(std::fs::read_to_string(d.join("a.csv")).unwrap(), "old a");
        assert_eq!(std::fs::read_to_string(d.join("b.csv")).unwrap(), "old b");
        let _ = std::fs::remove_dir_all(&d);
    }
}
