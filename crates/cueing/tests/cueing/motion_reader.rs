//! The CSV reader (`Recording::from_csv_*`): a longitudinal file read with all the motion
//! columns allowed and projected on the longitudinal channel is bit for bit what the
//! longitudinal columns only (`ColumnSet::Longitudinal`) give; all ten columns round-trip;
//! missing columns are zero or not recorded; bad input is a typed error naming the line and the
//! column.

use crate::{longitudinal, longitudinal_file};
use mca_cueing::recording::{MOTION_COLUMNS, ReadOptions};
use mca_cueing::{Channel, CueingError, Recording};

/// Longitudinal files: with and without `theta`, columns in other orders, irregular rows that
/// need resampling, comments, CRLF and a BOM, a warned gap.
fn longitudinal_files() -> Vec<(&'static str, String)> {
    let mut irregular = String::from("t,a_x,w_pitch,theta\n");
    let mut t = 0.0f64;
    for k in 0..200 {
        let x = k as f64;
        irregular.push_str(&format!(
            "{t},{},{},{}\n",
            (0.37 * x).sin() * 3.0,
            (0.11 * x).cos() * 0.2,
            (0.05 * x).sin() * 0.01
        ));
        t += 0.003 + 0.017 * ((1.3 * x).sin() * 0.5 + 0.5);
    }
    let no_theta: String = irregular
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n")
        .collect();
    vec![
        (
            "plain",
            "t,a_x,w_pitch\n0,0,0\n0.02,1,0.1\n0.05,2,-0.1\n".into(),
        ),
        (
            "theta",
            "theta,t,a_x,w_pitch\n0,0,0,0\n0.01,0.05,1.0,2.0\n\n0.02,0.1,1.0,2.0\n".into(),
        ),
        ("irregular", irregular),
        ("irregular-no-theta", no_theta),
        (
            "crlf-bom-comments",
            "\u{feff}# drive\r\nw_pitch,a_x,t\r\n0,0,0\r\n# mid\r\n0.1,1,0.013\r\n0.2,-1,0.031\r\n"
                .into(),
        ),
        (
            "gap",
            "t,a_x,w_pitch\n0,0,0\n0.01,1,0\n0.5,1,0\n0.51,0,0\n0.52,0,0\n".into(),
        ),
    ]
}

#[test]
fn longitudinal_files_project_to_the_longitudinal_columns_bit_for_bit() {
    for (name, csv) in longitudinal_files() {
        for dt in [0.01, 0.001, 0.05] {
            let old = longitudinal(&csv, dt, name, &ReadOptions::default());
            let new = Recording::from_csv_str(&csv, dt, name);
            let (old, new) = match (old, new) {
                (Ok(o), Ok(n)) => (o, n),
                (Err(a), Err(b)) => {
                    assert_eq!(a.to_string(), b.to_string(), "{name} dt={dt}");
                    continue;
                }
                (o, n) => panic!("{name} dt={dt}: {o:?} vs {n:?}"),
            };
            let lon = new.channel(Channel::Longitudinal).unwrap();
            assert_eq!(lon, old, "{name} dt={dt}");
            let bits = |c: &[f64]| c.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(lon.t()), bits(old.t()));
            assert_eq!(bits(lon.a()), bits(old.a()));
            assert_eq!(bits(lon.w()), bits(old.w()));
            assert_eq!(lon.tilt().map(bits), old.tilt().map(bits));
            assert_eq!(new.warnings(), old.warnings());
            // The other axes are zero, the other angles not recorded.
            for i in [1, 2] {
                assert!(new.a(i).iter().all(|&v| v == 0.0), "{name}");
            }
            for i in [0, 2] {
                assert!(new.w(i).iter().all(|&v| v == 0.0), "{name}");
                assert!(new.att(i).is_none(), "{name}");
            }
            assert_eq!(new.att(1).is_some(), old.tilt().is_some());
        }
    }
    // The gap file warns, and both column sets say the same.
    let (_, gap) = &longitudinal_files()[5];
    let s = Recording::from_csv_str(gap, 0.01, "gap").unwrap();
    assert!(
        s.warnings()[0].starts_with("line 4: gap of 0.49 s"),
        "{:?}",
        s.warnings()
    );
}

#[test]
fn the_file_readers_agree_too() {
    let dir = std::env::temp_dir().join(format!("mca-motion-reader-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (_, csv) = &longitudinal_files()[2];
    let path = dir.join("lap-one.csv");
    std::fs::write(&path, csv).unwrap();
    let old = longitudinal_file(&path, 0.01, &ReadOptions::default()).unwrap();
    let new = Recording::from_csv_path(&path, 0.01).unwrap();
    assert_eq!(new.name(), "lap-one");
    assert_eq!(new.channel(Channel::Longitudinal).unwrap(), old);
    let opts = ReadOptions::default().with_max_samples(10);
    let e = Recording::from_csv_path_with(&path, 0.01, &opts).unwrap_err();
    assert!(
        matches!(
            e,
            CueingError::CsvTooLong {
                max_samples: 10,
                ..
            }
        ),
        "{e}"
    );
    let missing = dir.join("missing.csv");
    assert!(matches!(
        Recording::from_csv_path(&missing, 0.01),
        Err(CueingError::Io { .. })
    ));
    std::fs::write(&path, b"t,a_y\n0,0\n0.01,\xff\n").unwrap();
    let e = Recording::from_csv_path(&path, 0.01).unwrap_err();
    assert!(matches!(e, CueingError::Csv { line: 3, .. }), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The value of column `c` (index in `MOTION_COLUMNS`, ≥ 1) at row `k`.
fn value(c: usize, k: usize) -> f64 {
    let x = k as f64;
    match c {
        1..=3 => (c as f64) * 0.5 + 0.25 * x,
        4..=6 => (c as f64) * 0.01 - 0.005 * x,
        _ => (c as f64) * 0.001 + 0.0005 * x,
    }
}

#[test]
fn a_full_file_round_trips() {
    // The columns in a scrambled order, rows exactly at dt: no interpolation.
    let order = [9, 3, 0, 7, 1, 5, 8, 2, 6, 4];
    let mut csv = order.map(|c| MOTION_COLUMNS[c]).join(",") + "\n";
    for k in 0..6 {
        let row: Vec<String> = order
            .iter()
            .map(|&c| {
                if c == 0 {
                    format!("{}", k as f64 * 0.5)
                } else {
                    value(c, k).to_string()
                }
            })
            .collect();
        csv += &(row.join(",") + "\n");
    }
    let s = Recording::from_csv_str(&csv, 0.5, "full").unwrap();
    assert_eq!((s.len(), s.name(), s.dt()), (6, "full", 0.5));
    // The only warning: the yaw angle is read but not used.
    assert_eq!(s.warnings(), [mca_cueing::recording::PSI_UNUSED]);
    for k in 0..6 {
        assert_eq!(s.t()[k], k as f64 * 0.5);
        for i in 0..3 {
            assert_eq!(s.a(i)[k], value(1 + i, k), "a{i}[{k}]");
            assert_eq!(s.w(i)[k], value(4 + i, k), "w{i}[{k}]");
            assert_eq!(s.att(i).unwrap()[k], value(7 + i, k), "att{i}[{k}]");
        }
        let m = s.sample(k);
        assert_eq!(m.att_known, [true; 3]);
    }
    // Resampled at a finer dt: linear interpolation of every column.
    let f = Recording::from_csv_str(&csv, 0.25, "full").unwrap();
    assert_eq!(f.len(), 11);
    let mid = |c: usize| 0.5 * (value(c, 1) + value(c, 2));
    assert!((f.a(1)[3] - mid(2)).abs() < 1e-12);
    assert!((f.w(2)[3] - mid(6)).abs() < 1e-12);
    assert!((f.att(0).unwrap()[3] - mid(7)).abs() < 1e-12);
    // The lateral channel sees a_y and −φ.
    let lat = s.channel(Channel::Lateral).unwrap();
    assert_eq!(lat.a(), s.a(1));
    assert_eq!(lat.tilt().unwrap()[2], -value(7, 2));
}

#[test]
fn a_subset_file_gives_zeros_and_unrecorded_angles() {
    let csv = "psi,a_z,t,w_roll\n0.1,-2,0,0.5\n0.2,-1,0.01,0.25\n0.3,0,0.02,0\n";
    let s = Recording::from_csv_str(csv, 0.01, "sub").unwrap();
    assert_eq!(s.len(), 3);
    assert_eq!(s.a(2), &[-2.0, -1.0, 0.0]);
    assert_eq!(s.w(0), &[0.5, 0.25, 0.0]);
    assert_eq!(s.att(2).unwrap(), &[0.1, 0.2, 0.3]);
    for i in [0, 1] {
        assert_eq!(s.a(i), &[0.0; 3]);
        assert_eq!(s.w(i + 1), &[0.0; 3]);
        assert!(s.att(i).is_none());
    }
    assert_eq!(s.sample(1).att_known, [false, false, true]);
    // Only one motion column.
    let one = Recording::from_csv_str("t,w_yaw\n0,1\n1,2\n", 0.5, "one").unwrap();
    assert_eq!(one.w(2), &[1.0, 1.5, 2.0]);
    assert_eq!(one.a(0), &[0.0; 3]);
}

fn err_of(csv: &str) -> CueingError {
    Recording::from_csv_str(csv, 0.01, "bad").unwrap_err()
}

fn csv_at(e: &CueingError) -> (u64, &str, &str) {
    match e {
        CueingError::Csv {
            line,
            column,
            reason,
        } => (*line, column.as_str(), reason.as_str()),
        e => panic!("not a Csv error: {e}"),
    }
}

fn header_of(e: &CueingError) -> (u64, &str) {
    match e {
        CueingError::CsvHeader { line, reason } => (*line, reason.as_str()),
        e => panic!("not a CsvHeader error: {e}"),
    }
}

#[test]
fn bad_input_is_a_typed_error_naming_line_and_column() {
    // Unknown column, with the allowed names.
    let e = err_of("# c\nt,a_y,roll\n0,0,0\n");
    let (line, reason) = header_of(&e);
    assert_eq!(line, 2);
    assert_eq!(
        reason,
        "unknown column 3 `roll` (allowed: t, a_x, a_y, a_z, w_roll, w_pitch, w_yaw, phi, \
         theta, psi)"
    );
    // A case mismatch and invisible characters are hinted at.
    assert!(
        header_of(&err_of("t,A_y\n"))
            .1
            .contains("case-sensitive: `a_y`?")
    );
    assert!(
        header_of(&err_of("t,a_y\u{200b}\n"))
            .1
            .contains("`a_y\\u{200b}`")
    );
    // Duplicate.
    let e = err_of("t,phi,a_y,phi\n0,0,0,0\n");
    assert_eq!(header_of(&e), (1, "column `phi` appears twice"));
    // Missing t; t alone.
    assert_eq!(
        header_of(&err_of("a_y,phi\n0,0\n")),
        (1, "missing required column `t`")
    );
    assert!(
        header_of(&err_of("t\n0\n1\n"))
            .1
            .starts_with("no motion column")
    );
    assert!(
        header_of(&err_of(""))
            .1
            .starts_with("file is empty (expected a header with `t`")
    );
    // NaN.
    let e = err_of("t,a_y,w_yaw\n0,0,0\n0.01,0,NaN\n");
    let (line, column, reason) = csv_at(&e);
    assert_eq!((line, column), (3, "w_yaw"));
    assert!(reason.contains("not finite"), "{reason}");
    // Not a number; wrong field count.
    assert_eq!(csv_at(&err_of("t,a_z\n0,0\n0.01,x\n")).1, "a_z");
    assert_eq!(csv_at(&err_of("t,a_z\n0,0\n0.01\n")).1, "*");
    // Non-increasing time.
    let e = err_of("t,psi\n0,0\n0.02,0\n# c\n0.02,0\n");
    let (line, column, reason) = csv_at(&e);
    assert_eq!((line, column), (5, "t"));
    assert!(reason.contains("does not increase"), "{reason}");
    // Finite angles are read as they are, however large: the plausibility guard
    // clips them before a_y − g·phi or a_x + g·theta is formed.
    let s = Recording::from_csv_str("t,a_y,phi\n0,0,0\n0.01,-1.7e308,1e307\n", 0.01, "x").unwrap();
    assert_eq!(s.att(0).unwrap(), [0.0, 1e307]);
    let s = Recording::from_csv_str("t,a_x,theta\n0,1.7e308,1e307\n0.01,0,0\n", 0.01, "x").unwrap();
    assert_eq!(s.att(1).unwrap()[0], 1e307);
    // Gap, too long, too short, ms-looking time stamps: the longitudinal columns' errors.
    assert!(matches!(
        err_of("t,a_y\n0,0\n0.5,1\n3.5,1\n"),
        CueingError::CsvGap { line: 4, .. }
    ));
    assert!(matches!(
        err_of("t,a_y\n0,0\n"),
        CueingError::InvalidScenario { .. }
    ));
    let e = err_of("t,a_y\n0,0\n10,0\n20,0\n30,0\n");
    assert!(csv_at(&e).2.contains("milliseconds"), "{e}");
    let opts = ReadOptions::default().with_max_samples(5);
    let e = Recording::from_csv_str_with("t,a_y\n0,0\n0.5,0\n", 0.01, "x", &opts).unwrap_err();
    assert!(matches!(e, CueingError::CsvTooLong { line: 3, .. }), "{e}");
    assert!(matches!(
        Recording::from_csv_str("t,a_y\n0,0\n1,0\n", 0.0, "x"),
        Err(CueingError::InvalidScenario { .. })
    ));
}

#[test]
fn the_longitudinal_columns_reject_the_other_channels_columns() {
    let e = longitudinal(
        "t,a_x,w_pitch,a_y\n0,0,0,0\n",
        0.01,
        "x",
        &ReadOptions::default(),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "scenario CSV header (line 1): unknown column 4 `a_y` (allowed: t, a_x, w_pitch, theta)"
    );
}
