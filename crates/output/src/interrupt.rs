//! The interrupt handler and the registry of partial output it removes.
//!
//! Every staging directory and temporary file is registered while it exists (and every output
//! directory this process created, removed only if still empty); the handler of SIGINT, SIGTERM
//! and SIGHUP ([`install_interrupt`]) removes them before the process exits.

use crate::OutputError;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

/// Exit status of an interrupted command: 128 + SIGINT, also after a SIGTERM or a SIGHUP (the
/// handler is told no signal number, and one status for "interrupted" is simpler to script).
pub const INTERRUPTED: i32 = 130;

/// Paths to remove if the process is interrupted: staging directories and temporary files
/// (`false`), and output directories this process created, removed only if empty (`true`).
static CLEANUP: Mutex<Vec<(PathBuf, bool)>> = Mutex::new(Vec::new());

/// The registry, locked (a poisoned lock is taken over: the list stays valid).
pub(crate) fn cleanup_list() -> MutexGuard<'static, Vec<(PathBuf, bool)>> {
    CLEANUP.lock().unwrap_or_else(|e| e.into_inner())
}

/// Register a temporary path, removed on an interrupt.
pub(crate) fn register(p: &Path) {
    cleanup_list().push((p.to_path_buf(), false));
}

/// Run `create` (which makes `p`) and register `p` under one hold of the lock, so an interrupt
/// arriving in between cannot miss it: the handler takes the same lock, so it sees either
/// nothing created or `p` registered. `p` is registered before `create` runs, so a partial
/// creation is removed too.
pub(crate) fn create_registered<T>(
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

/// Remove `p` from the (locked) registry.
pub(crate) fn deregister(list: &mut Vec<(PathBuf, bool)>, p: &Path) {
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
///
/// # Errors
/// [`OutputError::Handler`] if another handler was installed by other means.
pub fn install_interrupt(mode: OnInterrupt) -> Result<Arc<AtomicBool>, OutputError> {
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
    .map_err(OutputError::Handler)?;
    let _ = FLAG.set((mode, flag.clone()));
    Ok(flag)
}

/// Remove every registered staging directory and temporary file (and the output directories
/// this process created, if still empty), print `message` and exit with `code`: what an
/// interrupt does, also used by the budget guard (`mca_tuning::budget`).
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
