//! The checks of an output directory before any work: no input inside it, no earlier results
//! unless `--force` (or `--resume`), and a writable directory.

use crate::OutputError;
use crate::interrupt::{cleanup_list, create_registered, deregister};
use std::io::Write;
use std::path::{Component, Path, PathBuf};

/// `p` made absolute with symbolic links resolved, also when (its tail) does not exist yet.
pub(crate) fn resolved(p: &Path) -> PathBuf {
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
///
/// # Errors
/// [`OutputError::InputInOutput`] naming the first such input and its flag.
pub fn check_inputs_outside(out: &Path, inputs: &[Input<'_>]) -> Result<(), OutputError> {
    let o = resolved(out);
    for (flag, input) in inputs {
        let i = resolved(input);
        if i.starts_with(&o) {
            return Err(OutputError::InputInOutput {
                out: out.to_path_buf(),
                input: input.to_path_buf(),
                flag: flag.to_string(),
                is: i == o,
            });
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
///
/// # Errors
/// [`OutputError::NotADirectory`], [`OutputError::CreateDir`] or [`OutputError::NotWritable`].
pub fn create_writable(out: &Path) -> Result<bool, OutputError> {
    if out.exists() && !out.is_dir() {
        return Err(OutputError::NotADirectory {
            out: out.to_path_buf(),
        });
    }
    let created = !out.exists();
    let mk = || std::fs::create_dir_all(out);
    if created {
        create_registered(out, true, mk)
    } else {
        mk()
    }
    .map_err(|source| OutputError::CreateDir {
        out: out.to_path_buf(),
        source,
    })?;
    let probe = out.join(format!(".mca-probe-{}", std::process::id()));
    let res = std::fs::File::create(&probe).and_then(|mut f| f.write_all(b"probe"));
    let _ = std::fs::remove_file(&probe);
    if let Err(source) = res {
        if created {
            let mut list = cleanup_list();
            let _ = std::fs::remove_dir(out);
            deregister(&mut list, out);
        }
        return Err(OutputError::NotWritable {
            out: out.to_path_buf(),
            source,
        });
    }
    Ok(created)
}

/// The checks every command that writes `names` into `out` makes before any work: inputs
/// outside `out`, no earlier results unless `force`.
///
/// # Errors
/// [`OutputError::InputInOutput`] or [`OutputError::HoldsResults`].
pub fn check(
    out: &Path,
    names: &[&str],
    inputs: &[Input<'_>],
    force: bool,
) -> Result<(), OutputError> {
    check_inputs_outside(out, inputs)?;
    let old = existing(out, names);
    if !old.is_empty() && !force {
        return Err(OutputError::HoldsResults {
            out: out.to_path_buf(),
            old,
        });
    }
    Ok(())
}

/// The refusal of an output directory that holds the earlier results `old` of a command that
/// can resume its runs (`tune`, `study`).
pub fn resumable_refusal(out: &Path, old: &[String]) -> OutputError {
    OutputError::HoldsResumable {
        out: out.to_path_buf(),
        old: old.to_vec(),
    }
}

/// [`check`] for a command that can resume its runs: earlier results are refused unless
/// `force` or `resume` ([`resumable_refusal`]).
///
/// # Errors
/// [`OutputError::InputInOutput`] or [`OutputError::HoldsResumable`].
pub fn check_resumable(
    out: &Path,
    names: &[&str],
    inputs: &[Input<'_>],
    force: bool,
    resume: bool,
) -> Result<(), OutputError> {
    check_inputs_outside(out, inputs)?;
    if !force && !resume {
        let old = existing(out, names);
        if !old.is_empty() {
            return Err(resumable_refusal(out, &old));
        }
    }
    Ok(())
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
        match check_inputs_outside(&d, &[("--scenario", &f)]) {
            Err(OutputError::InputInOutput {
                input, flag, is, ..
            }) => {
                assert_eq!((input, flag.as_str(), is), (f.clone(), "--scenario", false));
            }
            r => panic!("{r:?}"),
        }
        assert!(check_inputs_outside(&d.join("sub"), &[("--scenario", &f)]).is_ok());
        let e = check_inputs_outside(&f, &[("--scenario", &f)]).unwrap_err();
        assert!(e.to_string().contains(" is the input "), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn long_lists_are_shortened_with_their_length() {
        let names: Vec<String> = (1..=5).map(|i| format!("{i}.csv")).collect();
        assert_eq!(list(&names[..4]), "1.csv, 2.csv, 3.csv, 4.csv");
        assert_eq!(list(&names), "1.csv, 2.csv, 3.csv, … (5 files)");
    }

    #[test]
    fn earlier_results_are_named_in_the_refusals() {
        let d = std::env::temp_dir().join(format!("mca-out-old-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("b.json"), "{}").unwrap();
        let e = check(&d, &["a.csv", "b.json"], &[], false).unwrap_err();
        assert!(matches!(&e, OutputError::HoldsResults { old, .. } if old == &["b.json"]));
        assert!(e.to_string().contains("(b.json); pass --force"), "{e}");
        assert!(check(&d, &["a.csv", "b.json"], &[], true).is_ok());
        let e = check_resumable(&d, &["b.json"], &[], false, false).unwrap_err();
        assert!(e.to_string().contains("pass --resume"), "{e}");
        assert!(check_resumable(&d, &["b.json"], &[], false, true).is_ok());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_file_is_not_an_output_directory() {
        let f = std::env::temp_dir().join(format!("mca-out-file-{}", std::process::id()));
        std::fs::write(&f, "x").unwrap();
        match create_writable(&f) {
            Err(OutputError::NotADirectory { out }) => assert_eq!(out, f),
            r => panic!("{r:?}"),
        }
        let _ = std::fs::remove_file(&f);
    }
}
