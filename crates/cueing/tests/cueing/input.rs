use mca_cueing::CueingError;
use mca_cueing::error::fmt_bytes;
use mca_cueing::input::*;
use std::io::Write;
use std::path::Path;

fn temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("mca-input-unit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn devices_and_directories_are_refused() {
    for (p, kind) in [("/dev/zero", "a character device"), ("/", "a directory")] {
        let e = read_bounded(Path::new(p), "configuration", 1 << 20).unwrap_err();
        match &e {
            CueingError::NotAFile { kind: k, path, .. } => {
                assert_eq!((*k, path.as_str()), (kind, p), "{e}");
            }
            _ => panic!("{p}: {e}"),
        }
        assert!(e.to_string().contains(p), "{e}");
    }
}

#[test]
fn the_cap_is_exact_for_files() {
    let d = temp("cap");
    let p = d.join("f.csv");
    std::fs::write(&p, vec![b'x'; 1000]).unwrap();
    assert_eq!(read_bounded(&p, "scenario", 1000).unwrap().len(), 1000);
    let e = read_bounded(&p, "scenario", 999).unwrap_err();
    assert!(
        matches!(
            e,
            CueingError::InputTooLarge {
                size: Some(1000),
                cap: 999,
                ..
            }
        ),
        "{e}"
    );
    let m = e.to_string();
    assert!(
        m.contains("f.csv") && m.contains(CAP_FLAG) && m.contains("999"),
        "{m}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_endless_fifo_is_cut_at_the_cap() {
    let d = temp("fifo");
    let p = d.join("pipe");
    let made = std::process::Command::new("mkfifo")
        .arg(&p)
        .status()
        .unwrap();
    assert!(made.success());
    let w = p.clone();
    let writer = std::thread::spawn(move || {
        let mut f = std::fs::OpenOptions::new().write(true).open(&w).unwrap();
        let block = vec![b'0'; 1 << 16];
        let mut sent = 0u64;
        // Ends when the reader closes the pipe (EPIPE; SIGPIPE is ignored in Rust).
        while f.write_all(&block).is_ok() {
            sent += block.len() as u64;
        }
        sent
    });
    let e = read_bounded(&p, "scenario", 1 << 20).unwrap_err();
    assert!(
        matches!(
            e,
            CueingError::InputTooLarge {
                size: None,
                cap: 1_048_576,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("more than"), "{e}");
    let sent = writer.join().unwrap();
    // The reader stopped after cap + 1 bytes; the writer got at most a pipe buffer more.
    assert!(sent < (1 << 20) + (4 << 20), "{sent}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn non_utf8_text_names_the_offset() {
    let d = temp("utf8");
    let p = d.join("c.toml");
    std::fs::write(&p, b"ab\xffc").unwrap();
    let e = read_bounded_string(&p, "configuration", 100).unwrap_err();
    let chain = format!("{e}: {}", std::error::Error::source(&e).unwrap());
    assert!(
        chain.contains("offset 2") && chain.contains("c.toml"),
        "{chain}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sizes_are_readable() {
    assert_eq!(fmt_bytes(1000), "1000 bytes");
    assert_eq!(fmt_bytes(1 << 20), "1048576 bytes (1.0 MiB)");
}

#[test]
fn byte_counts_are_powers_of_1024() {
    assert_eq!(parse_bytes("300").unwrap(), 300);
    assert_eq!(parse_bytes("512MiB").unwrap(), 512 << 20);
    assert_eq!(parse_bytes("2g").unwrap(), 2 << 30);
    assert_eq!(parse_bytes("1 KiB").unwrap(), 1024);
    assert_eq!(parse_bytes(" 3 tb ").unwrap(), 3 << 40);
    assert_eq!(parse_bytes("64B").unwrap(), 64);
}

#[test]
fn a_bad_byte_count_names_the_text_and_the_problem() {
    use mca_cueing::error::ByteCountProblem as P;
    for (text, problem) in [
        ("0", P::Zero),
        ("MiB", P::NotANumber),
        ("1.5G", P::UnknownUnit(".5g".into())),
        ("3 parsecs", P::UnknownUnit("parsecs".into())),
        ("99999999999999999999", P::TooLarge),
        ("17000000000T", P::TooLarge),
    ] {
        match parse_bytes(text) {
            Err(CueingError::ByteCount {
                text: t,
                problem: p,
            }) => {
                assert_eq!((t.as_str(), p), (text, problem));
            }
            r => panic!("{text}: {r:?}"),
        }
    }
    assert_eq!(
        parse_bytes("3 parsecs").unwrap_err().to_string(),
        "unknown unit `parsecs` in `3 parsecs` (use KiB, MiB, GiB or TiB, or a number of bytes)"
    );
    assert_eq!(
        parse_bytes("17000000000T").unwrap_err().to_string(),
        "`17000000000T` is too large (at most 18446744073709551615 bytes)"
    );
}
