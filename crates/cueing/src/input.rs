//! Bounded reads of input files: every file the library (and the `mca` command) reads — scenario
//! and 6-DoF recordings, configurations, a tune's or study's state — goes through
//! [`read_bounded`], which
//!
//! * **refuses what is not a file or a FIFO**: character and block devices (`/dev/zero`,
//!   `/dev/urandom`, a terminal), sockets and directories are a [`CueingError::NotAFile`]
//!   naming the path and what it is, checked before the path is opened (opening some devices
//!   has side effects) and again on the opened file;
//! * **reads a FIFO up to the cap**: a named pipe or a shell's process substitution
//!   (`--scenario <(gunzip -c drive.csv.gz)`) is read until its writer closes it, at most
//!   cap + 1 bytes (`Read::take`), so an endless writer is an error after at most the cap,
//!   never unbounded memory;
//! * **caps the byte count**: a regular file larger than the cap is refused from its size
//!   before any byte is read; a file that grows while it is read, or a FIFO, is refused as soon
//!   as the cap is exceeded ([`CueingError::InputTooLarge`], naming the file, its size or "more
//!   than N bytes", and the flag that raises the cap).
//!
//! The caps: [`MAX_RECORDING_BYTES`] (128 MiB) for recordings and a tune's or study's state
//! files, consistent with the reader's default of 1,000,000 samples
//! ([`crate::recording::MAX_SAMPLES`]: a recording of a million rows is about 40 MB with the
//! longitudinal columns and 100 MB with ten 6-DoF columns at six decimals) and with the 1 GB
//! memory budget of the `mca` commands: the reader holds the text and every parsed row, up to
//! about 4.7 bytes per byte of file for the densest rows (a 91 MB file of 7 million rows
//! measured 424 MB), so 128 MiB stay below about 650 MB; [`MAX_CONFIG_BYTES`] (1 MiB) for TOML
//! configurations, which are a few hundred bytes. [`set_max_input_bytes`] (`mca --max-input-bytes`) replaces both for the
//! whole process.
//!
//! Memory is allocated fallibly in chunks, so even a raised cap gives an error, never an abort.

use crate::error::{ByteCountProblem, CueingError};
use std::io::Read;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Default cap of a recording (scenario or 6-DoF CSV) and of a tune's or study's state file:
/// 128 MiB.
pub const MAX_RECORDING_BYTES: u64 = 128 << 20;

/// Default cap of a TOML configuration (cueing, 6-DoF, washout): 1 MiB.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// Parse a byte count (`--max-input-bytes`): a whole number, optionally followed by `K`/`KiB`,
/// `M`/`MiB`, `G`/`GiB` or `T`/`TiB` (powers of 1024; case-insensitive, `B` allowed: `512MiB`,
/// `2G`, `300000000`).
///
/// # Errors
/// [`CueingError::ByteCount`]: no leading number, an unknown unit, 0, or more than `u64::MAX`.
///
/// ```
/// use mca_cueing::input::parse_bytes;
/// assert_eq!(parse_bytes("512MiB").unwrap(), 512 << 20);
/// ```
pub fn parse_bytes(s: &str) -> Result<u64, CueingError> {
    let refused = |problem| CueingError::ByteCount {
        text: s.to_string(),
        problem,
    };
    let t = s.trim();
    let split = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    if num.is_empty() {
        return Err(refused(ByteCountProblem::NotANumber));
    }
    let shift = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 0,
        "k" | "kb" | "kib" => 10,
        "m" | "mb" | "mib" => 20,
        "g" | "gb" | "gib" => 30,
        "t" | "tb" | "tib" => 40,
        u => return Err(refused(ByteCountProblem::UnknownUnit(u.to_string()))),
    };
    let n: u64 = num
        .parse()
        .map_err(|_| refused(ByteCountProblem::TooLarge))?;
    if n == 0 {
        return Err(refused(ByteCountProblem::Zero));
    }
    n.checked_mul(1u64 << shift)
        .ok_or_else(|| refused(ByteCountProblem::TooLarge))
}

/// The command-line flag that raises the caps (named in [`CueingError::InputTooLarge`]).
pub const CAP_FLAG: &str = "--max-input-bytes";

/// The process-wide cap set by [`set_max_input_bytes`]; 0 when none is set.
static OVERRIDE: AtomicU64 = AtomicU64::new(0);

/// Replace every default cap with `cap` bytes for the rest of the process (`None` restores the
/// defaults). A cap of 0 is treated as `None` (an empty file is never a valid input).
pub fn set_max_input_bytes(cap: Option<u64>) {
    OVERRIDE.store(cap.unwrap_or(0), Ordering::SeqCst);
}

/// The cap in effect for an input whose default cap is `default`: the one set by
/// [`set_max_input_bytes`], else `default`.
pub fn max_input_bytes(default: u64) -> u64 {
    match OVERRIDE.load(Ordering::SeqCst) {
        0 => default,
        n => n,
    }
}

/// Bytes read per step (and allocated at most ahead of the data).
const CHUNK: usize = 64 << 10;

/// What a path is, when it is neither a regular file nor a FIFO.
fn refused_kind(ft: &std::fs::FileType) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    if ft.is_file() || ft.is_fifo() {
        None
    } else if ft.is_dir() {
        Some("a directory")
    } else if ft.is_char_device() {
        Some("a character device")
    } else if ft.is_block_device() {
        Some("a block device")
    } else if ft.is_socket() {
        Some("a socket")
    } else {
        Some("not a regular file")
    }
}

/// Read at most `cap` bytes of the file at `path` (`what` names it in errors: `"scenario"`,
/// `"configuration"`): a regular file or a FIFO, refused if larger than `cap`
/// (module docs).
///
/// ```
/// use mca_cueing::{CueingError, input::read_bounded};
/// let e = read_bounded("/dev/zero".as_ref(), "scenario", 1 << 20).unwrap_err();
/// assert!(matches!(e, CueingError::NotAFile { kind: "a character device", .. }), "{e}");
/// let p = std::env::temp_dir().join(format!("mca-doc-bounded-{}", std::process::id()));
/// std::fs::write(&p, b"0123456789").unwrap();
/// assert_eq!(read_bounded(&p, "scenario", 10).unwrap(), b"0123456789");
/// let e = read_bounded(&p, "scenario", 9).unwrap_err();
/// assert!(matches!(e, CueingError::InputTooLarge { size: Some(10), cap: 9, .. }), "{e}");
/// std::fs::remove_file(&p).unwrap();
/// ```
pub fn read_bounded(path: &Path, what: &'static str, cap: u64) -> Result<Vec<u8>, CueingError> {
    let shown = || path.display().to_string();
    let io = |source: std::io::Error| CueingError::Io {
        what,
        path: shown(),
        source,
    };
    let not_a_file = |kind: &'static str| CueingError::NotAFile {
        what,
        path: shown(),
        kind,
    };
    let too_large = |size: Option<u64>| CueingError::InputTooLarge {
        what,
        path: shown(),
        size,
        cap,
        flag: CAP_FLAG,
    };
    // Before opening: opening a device (a tape, a watchdog) can have side effects.
    let meta = std::fs::metadata(path).map_err(io)?;
    if let Some(kind) = refused_kind(&meta.file_type()) {
        return Err(not_a_file(kind));
    }
    if meta.is_file() && meta.len() > cap {
        return Err(too_large(Some(meta.len())));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    // Again on the opened file: the path may have been replaced in between.
    let meta = file.metadata().map_err(io)?;
    if let Some(kind) = refused_kind(&meta.file_type()) {
        return Err(not_a_file(kind));
    }
    let expected = if meta.is_file() { meta.len() } else { 0 };
    if expected > cap {
        return Err(too_large(Some(expected)));
    }
    let mut buf: Vec<u8> = Vec::new();
    let alloc = |n: u64| {
        std::io::Error::new(
            std::io::ErrorKind::OutOfMemory,
            format!("cannot allocate {n} bytes to read it"),
        )
    };
    // A regular file's size is known: one allocation (plus one byte to see growth).
    let first = usize::try_from(expected.saturating_add(1)).map_err(|_| io(alloc(expected)))?;
    buf.try_reserve_exact(first)
        .map_err(|_| io(alloc(expected)))?;
    let mut src = file.take(cap.saturating_add(1));
    let mut chunk = vec![0u8; CHUNK];
    loop {
        let n = match src.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(io(e)),
        };
        buf.try_reserve(n)
            .map_err(|_| io(alloc(buf.len() as u64 + n as u64)))?;
        buf.extend_from_slice(&chunk[..n]);
        if buf.len() as u64 > cap {
            // A regular file that grew while it was read reports its size; a FIFO has none.
            let size = if meta.is_file() {
                std::fs::metadata(path)
                    .ok()
                    .map(|m| m.len())
                    .filter(|&l| l > cap)
            } else {
                None
            };
            return Err(too_large(size));
        }
    }
    Ok(buf)
}

/// [`read_bounded`], then the bytes as UTF-8 text (an error naming the offset of the first
/// invalid byte otherwise).
pub fn read_bounded_string(
    path: &Path,
    what: &'static str,
    cap: u64,
) -> Result<String, CueingError> {
    let bytes = read_bounded(path, what, cap)?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        CueingError::Io {
            what,
            path: path.display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "not UTF-8 text (byte {:#04x} at offset {at})",
                    e.as_bytes()[at]
                ),
            ),
        }
    })
}
