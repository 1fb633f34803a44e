//! The CSV reader's limits and messages: bounded work
//! (`ReadOptions::max_samples`, checked before allocating), gaps (`max_gap` errors, warnings),
//! time stamps in the wrong unit, huge time stamps, BOMs and invisible characters, header line
//! numbers after comments, overflow in the specific force, UTF-8, and what `Io` says.

use crate::{longitudinal, longitudinal_file};
use mca_cueing::recording::{MAX_GAP, MAX_GAP_WARNINGS, MAX_SAMPLES, ReadOptions};
use mca_cueing::{ChannelDrive, CueingConfig, CueingError, WashoutConfig};

const DT: f64 = 0.01;

fn read(csv: &str) -> Result<ChannelDrive, CueingError> {
    read_with(csv, &ReadOptions::default())
}

fn read_with(csv: &str, opts: &ReadOptions) -> Result<ChannelDrive, CueingError> {
    longitudinal(csv, DT, "x", opts)
}

/// `t,a_x,w_pitch` rows at the given times, `a_x = t`.
fn csv_at(times: &[f64]) -> String {
    let mut s = String::from("t,a_x,w_pitch\n");
    for t in times {
        s.push_str(&format!("{t},{t},0\n"));
    }
    s
}

fn csv_line_column(e: &CueingError) -> (u64, &str) {
    match e {
        CueingError::Csv { line, column, .. } => (*line, column.as_str()),
        e => panic!("expected a CSV error, got {e:?}"),
    }
}

#[test]
fn defaults_are_the_documented_constants() {
    let d = ReadOptions::default();
    assert_eq!(d.max_samples, MAX_SAMPLES);
    assert_eq!(d.max_gap, MAX_GAP);
    assert_eq!(MAX_SAMPLES, 1_000_000);
    assert_eq!(MAX_GAP, 1.0);
    let o = ReadOptions::default().with_max_samples(7).with_max_gap(2.5);
    assert_eq!((o.max_samples, o.max_gap), (7, 2.5));
}

#[test]
fn invalid_options_name_the_field() {
    for (o, field) in [
        (ReadOptions::default().with_max_samples(1), "max_samples"),
        (ReadOptions::default().with_max_gap(0.0), "max_gap"),
        (ReadOptions::default().with_max_gap(f64::NAN), "max_gap"),
        (ReadOptions::default().with_max_gap(-1.0), "max_gap"),
    ] {
        let e = read_with(&csv_at(&[0.0, 0.01]), &o).unwrap_err();
        match &e {
            CueingError::InvalidReadOption { field: f, .. } => assert_eq!(*f, field),
            e => panic!("{e:?}"),
        }
        assert!(
            e.to_string()
                .starts_with(&format!("scenario reader option `{field}` = ")),
            "{e}"
        );
    }
    // Infinity accepts any gap.
    assert!(
        read_with(
            &csv_at(&[0.0, 5.0]),
            &ReadOptions::default().with_max_gap(f64::INFINITY)
        )
        .is_ok()
    );
}

#[test]
fn millisecond_time_stamps_are_named() {
    // 10,001 rows at t = 0, 10, 20, … (a 100 Hz recording in milliseconds): used to become
    // 10,000,001 samples.
    let times: Vec<f64> = (0..=10_000).map(|i| 10.0 * i as f64).collect();
    let csv = csv_at(&times);
    let e = read(&csv).unwrap_err();
    assert_eq!(csv_line_column(&e), (3, "t"));
    let msg = e.to_string();
    assert!(
        msg.starts_with(
            "scenario CSV line 3, column `t`: time stamps look like milliseconds (median step \
             10 between rows, 10001 rows spanning 100000): t must be in seconds"
        ),
        "{msg}"
    );
    assert!(
        msg.contains("max_gap") && msg.contains("--max-gap"),
        "{msg}"
    );
    // Microseconds.
    let times: Vec<f64> = (0..=100).map(|i| 10_000.0 * i as f64).collect();
    let msg = read(&csv_at(&times)).unwrap_err().to_string();
    assert!(
        msg.contains("look like microseconds (median step 10000"),
        "{msg}"
    );

    // If the rows really are that far apart and the gap limit is raised, the length cap
    // speaks instead: 100000 s at 100 Hz is 10,000,001 samples.
    let times: Vec<f64> = (0..=10_000).map(|i| 10.0 * i as f64).collect();
    let e = read_with(&csv_at(&times), &ReadOptions::default().with_max_gap(20.0)).unwrap_err();
    match &e {
        CueingError::CsvTooLong {
            line,
            samples,
            max_samples,
            ..
        } => {
            assert_eq!(*line, 10_002);
            assert_eq!(*samples, 10_000_001.0);
            assert_eq!(*max_samples, MAX_SAMPLES);
        }
        e => panic!("{e:?}"),
    }
    assert_eq!(
        e.to_string(),
        "scenario CSV line 10002, column `t`: the recording spans 100000 s, which resampled at \
         dt = 0.01 s gives 1.0000001e7 samples, more than max_samples = 1000000; raise \
         max_samples (ReadOptions::max_samples, `mca --max-samples`) or use a larger dt"
    );
    // ... and with both raised (to a size this test can afford) it is read.
    let times: Vec<f64> = (0..=100).map(|i| 10.0 * i as f64).collect();
    let s = read_with(&csv_at(&times), &ReadOptions::default().with_max_gap(20.0)).unwrap();
    assert_eq!(s.len(), 100_001);
    assert!((s.a()[12_345] - 123.45).abs() < 1e-9);
}

#[test]
fn whole_seconds_at_one_hertz_are_fine_once_max_gap_is_raised() {
    // Integer time stamps 1 s apart could be milliseconds at 1 kHz; with the gap limit raised
    // above the step the user says they are seconds.
    let times: Vec<f64> = (0..=5).map(f64::from).collect();
    assert!(read(&csv_at(&times)).is_err());
    let s = read_with(&csv_at(&times), &ReadOptions::default().with_max_gap(1.5)).unwrap();
    assert_eq!(s.len(), 501);
    // Non-integer time stamps 1 s apart are taken as seconds.
    let times: Vec<f64> = (0..=5).map(|i| 0.5 + i as f64).collect();
    assert_eq!(read(&csv_at(&times)).unwrap().len(), 501);
}

#[test]
fn huge_spans_are_typed_errors_not_aborts() {
    for t1 in [1e12, 1e17, 1e300, f64::MAX] {
        let csv = csv_at(&[0.0, t1]);
        // Default: the gap.
        let e = read(&csv).unwrap_err();
        match &e {
            CueingError::CsvGap {
                line,
                gap,
                prev_t,
                t,
                max_gap,
            } => {
                assert_eq!((*line, *gap, *prev_t, *t, *max_gap), (3, t1, 0.0, t1, 1.0));
            }
            e => panic!("{e:?}"),
        }
        let msg = e.to_string();
        // The gap to 12 significant digits, the time stamps exactly.
        let gap_text = if t1 == f64::MAX {
            "1.79769313486e308".to_string()
        } else {
            format!("{t1:e}")
        };
        assert!(
            msg.starts_with(&format!(
                "scenario CSV line 3, column `t`: gap of {gap_text} s since the previous row \
                 (t = 0 -> {t1:e}) exceeds max_gap = 1 s"
            )),
            "{msg}"
        );
        assert!(msg.contains("--max-gap") && msg.len() < 400, "{msg}");
        // Any gap accepted: the length cap.
        let any_gap = ReadOptions::default().with_max_gap(f64::INFINITY);
        let e = read_with(&csv, &any_gap).unwrap_err();
        assert!(
            matches!(
                e,
                CueingError::CsvTooLong {
                    line: 3,
                    max_samples: MAX_SAMPLES,
                    ..
                }
            ),
            "{e:?}"
        );
        // No cap at all: still an error, before allocating anything.
        let no_cap = any_gap.with_max_samples(usize::MAX);
        let e = read_with(&csv, &no_cap).unwrap_err();
        match t1 {
            1e300 | f64::MAX => assert!(matches!(e, CueingError::CsvTooLong { .. }), "{e:?}"),
            _ => {
                assert_eq!(csv_line_column(&e), (3, "t"));
                assert!(e.to_string().contains("too large to resample at dt"), "{e}");
            }
        }
    }
    // A span that overflows to infinity.
    let csv = csv_at(&[-1.7e308, 1.7e308]);
    let no_limits = ReadOptions::default()
        .with_max_gap(f64::INFINITY)
        .with_max_samples(usize::MAX);
    let e = read_with(&csv, &no_limits).unwrap_err();
    match e {
        CueingError::CsvTooLong { samples, .. } => assert_eq!(samples, f64::INFINITY),
        e => panic!("{e:?}"),
    }
}

#[test]
fn time_stamps_too_large_for_dt_are_named() {
    // Epoch-like times far in the future: the spacing of doubles there is 1.2e-4 s.
    let csv = csv_at(&[1e12, 1e12 + 0.5, 1e12 + 1.0]);
    let e = read(&csv).unwrap_err();
    assert_eq!(csv_line_column(&e), (4, "t"));
    assert!(
        e.to_string()
            .contains("time stamp 1.000000000001e12 s is too large to resample at dt = 0.01 s"),
        "{e}"
    );
    // Unix time stamps in seconds are fine.
    let t0 = 1.7e9;
    let s = read(&csv_at(&[t0, t0 + 0.5, t0 + 1.0])).unwrap();
    assert_eq!(s.len(), 101);
    assert!(s.t().windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn a_three_second_hole_is_an_error_then_a_warning() {
    let mut times: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
    times.extend((0..=100).map(|i| 4.0 + i as f64 * 0.01));
    let csv = csv_at(&times);
    let e = read(&csv).unwrap_err();
    assert!(
        matches!(
            e,
            CueingError::CsvGap {
                line: 103,
                gap: 3.0,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "scenario CSV line 103, column `t`: gap of 3 s since the previous row (t = 1 -> 4) \
         exceeds max_gap = 1 s; a hole this long would be bridged by a straight line: fill or \
         split the recording, or raise max_gap (ReadOptions::max_gap, `mca --max-gap`) to \
         accept it"
    );
    let s = read_with(&csv, &ReadOptions::default().with_max_gap(3.5)).unwrap();
    assert_eq!(s.len(), 501);
    assert_eq!(s.warnings().len(), 1, "{:?}", s.warnings());
    assert_eq!(
        s.warnings()[0],
        "line 103: gap of 3 s since the previous row (t = 1 -> 4) is bridged by a straight line \
         (gaps above max(10·dt, 1.5 × median row step) = 0.1 s are reported)"
    );
    // The hole really is a straight line (a_x = t at both ends).
    let a = s.a()[250]; // t = 2.5, halfway between (1, 1) and (4, 4)
    assert!((a - 2.5).abs() < 1e-9, "{a}");
    // Truncation keeps the warnings.
    assert_eq!(s.truncated(10).unwrap().warnings(), s.warnings());
}

#[test]
fn small_gaps_warn_only_above_ten_dt() {
    // 100 Hz rows with holes of 0.05 s (not notable) and 0.2 s (notable).
    let mut times: Vec<f64> = (0..=50).map(|i| i as f64 * 0.01).collect();
    times.extend((0..=50).map(|i| 0.55 + i as f64 * 0.01));
    times.extend((0..=50).map(|i| 1.25 + i as f64 * 0.01));
    let s = read(&csv_at(&times)).unwrap();
    assert_eq!(s.warnings().len(), 1, "{:?}", s.warnings());
    assert!(
        s.warnings()[0]
            .starts_with("line 104: gap of 0.2 s since the previous row (t = 1.05 -> 1.25)"),
        "{:?}",
        s.warnings()
    );
    // A regular 5 Hz recording: one warning about the spacing, none per row.
    let times: Vec<f64> = (0..=50).map(|i| i as f64 * 0.2).collect();
    let s = read(&csv_at(&times)).unwrap();
    assert_eq!(
        s.warnings(),
        [
            "rows are 0.2 s apart (median), more than 10·dt = 0.1 s: the resampled signal is a \
          straight line between them"
        ]
    );
    // A clean 100 Hz recording: no warnings.
    let times: Vec<f64> = (0..=300).map(|i| i as f64 * 0.01).collect();
    assert!(read(&csv_at(&times)).unwrap().warnings().is_empty());
}

#[test]
fn many_gaps_are_summarised() {
    let mut times = Vec::new();
    let mut t = 0.0;
    for _ in 0..(MAX_GAP_WARNINGS + 5) {
        for _ in 0..20 {
            times.push(t);
            t += 0.01;
        }
        t += 0.5;
    }
    let s = read(&csv_at(&times)).unwrap();
    assert_eq!(
        s.warnings().len(),
        MAX_GAP_WARNINGS + 1,
        "{:?}",
        s.warnings()
    );
    let last = s.warnings().last().unwrap();
    assert!(
        last.starts_with("… and 4 more gaps above 0.1 s (the largest 0.51"),
        "{last}"
    );
}

#[test]
fn bom_is_stripped_and_invisible_characters_are_escaped() {
    let s = read("\u{feff}t,a_x,w_pitch\n0,0,0\n0.01,1,0\n").unwrap();
    assert_eq!(s.len(), 2);
    // With CRLF line ends too (Excel).
    let s = read("\u{feff}t,a_x,w_pitch\r\n0,0,0\r\n0.01,1,0\r\n").unwrap();
    assert_eq!(s.a(), [0.0, 1.0]);
    // A second BOM is a character of the name: shown escaped.
    let e = read("\u{feff}\u{feff}t,a_x,w_pitch\n0,0,0\n0.01,1,0\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "scenario CSV header (line 1): unknown column 1 `\\u{feff}t` (it contains invisible \
         characters, shown escaped) (allowed: t, a_x, w_pitch, theta)"
    );
    // A zero-width space inside a name.
    let e = read("t,a_x,w_pitch,the\u{200b}ta\n").unwrap_err();
    assert!(matches!(e, CueingError::CsvHeader { line: 1, .. }), "{e:?}");
    assert!(
        e.to_string().contains("unknown column 4 `the\\u{200b}ta`"),
        "{e}"
    );
    // Case and stray commas get a hint.
    let e = read("t,A_x,w_pitch\n").unwrap_err().to_string();
    assert!(
        e.contains("`A_x` (names are case-sensitive: `a_x`?)"),
        "{e}"
    );
    let e = read("t,a_x,w_pitch,\n").unwrap_err().to_string();
    assert!(
        e.contains("unknown column 4 `` (an empty name: a stray comma?)"),
        "{e}"
    );
    // Invisible characters in a value are escaped too, and long values cut.
    let e = read("t,a_x,w_pitch\n0,0,0\n0.01,1\u{a0}\u{200b},0\n").unwrap_err();
    assert_eq!(csv_line_column(&e), (3, "a_x"));
    assert!(
        e.to_string()
            .ends_with("`1\\u{a0}\\u{200b}` is not a number"),
        "{e}"
    );
    let long = "9".repeat(5000) + "x";
    let e = read(&format!("t,a_x,w_pitch\n0,0,0\n0.01,{long},0\n")).unwrap_err();
    assert!(e.to_string().len() < 200, "{e}");
}

#[test]
fn header_line_is_right_after_comments() {
    let e = read("# recorded 2024\n# by rig 3\n\nt,a_x\n0,0\n1,1\n").unwrap_err();
    assert!(matches!(e, CueingError::CsvHeader { line: 4, .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "scenario CSV header (line 4): missing required column `w_pitch`"
    );
    let e = read("# x\nt,a_x,w_pitch,a_x\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "scenario CSV header (line 2): column `a_x` appears twice"
    );
    let e = read("").unwrap_err();
    assert_eq!(
        e.to_string(),
        "scenario CSV header (line 1): file is empty (expected a header `t,a_x,w_pitch[,theta]`)"
    );
    let e = read("# only\n\n# comments\n").unwrap_err();
    assert!(matches!(e, CueingError::CsvHeader { line: 4, .. }), "{e:?}");
    assert!(
        e.to_string().contains("only blank and comment lines"),
        "{e}"
    );
    // Data lines after comments keep their file line numbers.
    let e = read("# a\n# b\nt,a_x,w_pitch\n0,0,0\n# c\n0.01,zz,0\n").unwrap_err();
    assert_eq!(csv_line_column(&e), (6, "a_x"));
    assert_eq!(
        e.to_string(),
        "scenario CSV line 6, column `a_x`: `zz` is not a number"
    );
}

#[test]
fn extreme_values_name_line_and_column() {
    // a_x from +max to -max: the difference overflows; the interpolation does not.
    let s = read("t,a_x,w_pitch\n0,0,0\n0.01,1.797e308,0\n0.02,-1.797e308,0\n").unwrap();
    assert_eq!(s.a(), [0.0, 1.797e308, -1.797e308]);
    let s = read("t,a_x,w_pitch\n0,1.797e308,0\n0.02,-1.797e308,0\n").unwrap();
    assert_eq!(s.a()[1], 0.0);
    assert!(s.a().iter().all(|v| v.is_finite()));
    // Every finite value is read as it is, theta as a_x: the plausibility guard
    // clips it before the specific force a_x + g·theta is formed.
    let s = read("t,a_x,w_pitch,theta\n0,0,0,0\n0.01,1.797e308,0,1e307\n0.02,0,0,1e308\n").unwrap();
    assert_eq!(s.tilt().unwrap(), [0.0, 1e307, 1e308]);
    assert_eq!(s.a()[1], 1.797e308);
    // Values that read as infinity.
    let e = read("t,a_x,w_pitch\n0,0,0\n0.01,0,1e400\n").unwrap_err();
    assert_eq!(csv_line_column(&e), (3, "w_pitch"));
    assert_eq!(
        e.to_string(),
        "scenario CSV line 3, column `w_pitch`: `1e400` is not finite (reads as inf)"
    );
    // Tiny values are fine.
    let s = read("t,a_x,w_pitch\n0,5e-324,0\n0.01,-5e-324,1e-300\n").unwrap();
    assert!(s.a().iter().chain(s.w()).all(|v| v.is_finite()));
}

#[test]
fn utf8_problems_name_the_line() {
    let dir = std::env::temp_dir().join(format!("mca-scenario-reader-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("latin1.csv");
    std::fs::write(&p, b"t,a_x,w_pitch\n0,0,0\n0.01,1,0\n# caf\xe9\n").unwrap();
    let e = longitudinal_file(&p, DT, &ReadOptions::default()).unwrap_err();
    assert_eq!(csv_line_column(&e), (4, "*"));
    assert_eq!(
        e.to_string(),
        "scenario CSV line 4, column `*`: not valid UTF-8 (byte 0xe9 at offset 34): save the \
         file as UTF-8"
    );
    let p = dir.join("utf16.csv");
    let utf16: Vec<u8> = [0xff, 0xfe]
        .into_iter()
        .chain("t,a_x,w_pitch\n".encode_utf16().flat_map(u16::to_le_bytes))
        .collect();
    std::fs::write(&p, utf16).unwrap();
    let e = longitudinal_file(&p, DT, &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("the file is UTF-16"), "{e}");
    // A UTF-8 file with a BOM read from disk.
    let p = dir.join("bom.csv");
    std::fs::write(&p, "\u{feff}t,a_x,w_pitch\n0,0,0\n0.01,1,0\n").unwrap();
    let s = longitudinal_file(&p, DT, &ReadOptions::default()).unwrap();
    assert_eq!(s.name(), "bom");
    let s = longitudinal_file(&p, DT, &ReadOptions::default().with_max_gap(0.5)).unwrap();
    assert_eq!(s.len(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn io_errors_say_what_was_read_and_give_the_os_error_once() {
    use std::error::Error as _;
    let missing = std::env::temp_dir().join("mca-definitely-missing-dir/none.csv");
    let e = longitudinal_file(&missing, DT, &ReadOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("cannot read scenario {}", missing.display())
    );
    let source = e.source().expect("the OS error is the source");
    assert!(source.downcast_ref::<std::io::Error>().is_some());
    // A chain printer (anyhow's `{:#}`, as the CLI does) shows the OS text exactly once.
    let chain = format!("{e}: {source}");
    assert_eq!(chain.matches(&source.to_string()).count(), 1);

    let toml = std::env::temp_dir().join("mca-definitely-missing-dir/c.toml");
    let e = CueingConfig::from_toml_path(&toml).unwrap_err();
    assert!(
        matches!(
            e,
            CueingError::Io {
                what: "configuration",
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        format!("cannot read configuration {}", toml.display())
    );
    let e = WashoutConfig::from_toml_path(&toml).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("cannot read configuration {}", toml.display())
    );
}

#[test]
fn existing_messages_are_unchanged() {
    let e = read("t,a_x,w_pitch\n0,0,0\n0.02,0,0\n0.02,0,0\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "scenario CSV line 4, column `t`: time 0.02 does not increase (previous 0.02)"
    );
    let e = read("t,a_x,w_pitch\n0,0,0\n0.02,0\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "scenario CSV line 3, column `*`: expected 3 fields, found 2"
    );
    let e = read("t,a_x,w_pitch\n0,0,0\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid scenario: `x` has 1 data rows; need at least 2"
    );
    let e = read("t,a_x,w_pitch\n0,0,0\n0.005,0,0\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid scenario: `x` spans 0.005 s, shorter than one dt = 0.01 s"
    );
}
