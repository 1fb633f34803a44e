//! The drive of a run by its `--scenario` name (`mca_cueing::drive`): what reading may hold,
//! known and checked before the drive is read, and the drive read.

use mca_cueing::drive::{DriveRead, DriveSource, ReadBound, check_keep, keep};
use mca_cueing::recording::lap::lap_len;
use mca_cueing::recording::{ColumnSet, ReadOptions};
use mca_cueing::{Channel, CueingError, Recording};
use std::path::Path;

#[test]
fn sources_by_name() {
    assert_eq!(DriveSource::parse("builtin"), DriveSource::Builtin);
    assert_eq!(DriveSource::parse("builtin-lap"), DriveSource::BuiltinLap);
    let r = DriveSource::parse("data/x.csv");
    assert_eq!(r.path(), Some(Path::new("data/x.csv")));
    assert_eq!(DriveSource::Builtin.path(), None);
    assert_eq!(DriveSource::BuiltinLap.path(), None);
}

/// The bound of the built-in drive is its length, known before it is built; the drive read
/// has that length and is the built-in recording.
#[test]
fn the_builtin_drive_is_measured_before_it_is_read() {
    for dt in [0.01, 0.02] {
        let read = DriveRead::new(DriveSource::Builtin, dt, ReadOptions::default()).unwrap();
        let ReadBound::Builtin { samples, .. } = read.bound() else {
            panic!("{:?}", read.bound());
        };
        let m = read.read().unwrap();
        assert_eq!(m.len(), samples);
        assert_eq!(m, Recording::builtin(dt).unwrap());
    }
    let small = ReadOptions::default().with_max_samples(100);
    let e = DriveRead::new(DriveSource::Builtin, 0.01, small).unwrap_err();
    assert!(
        matches!(
            e,
            CueingError::BuiltinSamples {
                samples: 3501,
                max_samples: 100,
                ..
            }
        ),
        "{e}"
    );
}

/// A recording is bounded by `--max-samples` only, and bad reader options are refused before
/// the file is opened (this one does not exist), and before the built-in drive is built; the
/// lap takes none of them but `--max-samples`.
#[test]
fn a_recording_is_bounded_by_max_samples_and_options_are_checked_first() {
    let src = DriveSource::parse("/nonexistent/drive.csv");
    let opts = ReadOptions::default().with_max_samples(1234);
    let read = DriveRead::new(src.clone(), 0.01, opts).unwrap();
    assert_eq!(read.bound(), ReadBound::Recording { max_samples: 1234 });
    assert_eq!(read.bound().samples(), 1234);
    assert!(matches!(read.read(), Err(CueingError::Io { .. })));
    let bad = ReadOptions::default().with_max_gap(0.0);
    for src in [src, DriveSource::Builtin] {
        assert!(matches!(
            DriveRead::new(src, 0.01, bad),
            Err(CueingError::InvalidReadOption { .. })
        ));
    }
    assert!(DriveRead::new(DriveSource::BuiltinLap, 0.01, bad).is_ok());
}

/// The lap's bound is its length before it is built (refused above `--max-samples`); its
/// longitudinal channel is the lap's.
#[test]
fn the_lap() {
    let read = DriveRead::new(DriveSource::BuiltinLap, 0.02, ReadOptions::default()).unwrap();
    assert_eq!(
        read.bound(),
        ReadBound::BuiltinLap {
            dt: 0.02,
            samples: lap_len(0.02)
        }
    );
    let lap = Recording::builtin_lap(0.02).unwrap();
    assert_eq!(read.read().unwrap(), lap);
    let small = ReadOptions::default().with_max_samples(100);
    let e = DriveRead::new(DriveSource::BuiltinLap, 0.02, small).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "the built-in 85 s lap at dt = 0.02 s has {} samples, more than --max-samples = \
             100; raise --max-samples or use a larger dt",
            lap.len()
        )
    );
    assert!(matches!(e, CueingError::LapSamples { samples, .. } if samples == lap.len()));
}

/// A file is read with the options' column set: the longitudinal columns refuse a lateral one.
#[test]
fn a_file_is_read_with_the_column_set() {
    let dir = std::env::temp_dir().join(format!("mca-drive-read-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lateral.csv");
    std::fs::write(&path, "t,a_x,w_pitch,a_y\n0,0,0,0\n0.01,1,0,2\n").unwrap();
    let src = DriveSource::parse(path.to_str().unwrap());
    let read = DriveRead::new(src, 0.01, ReadOptions::default()).unwrap();
    let m = read.read().unwrap();
    assert_eq!((m.a(0)[1], m.a(1)[1]), (1.0, 2.0));
    let e = read
        .with_columns(ColumnSet::Longitudinal)
        .read()
        .unwrap_err();
    assert!(e.to_string().contains("unknown column 4 `a_y`"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn samples_kept() {
    assert!(matches!(
        check_keep(Some(1)),
        Err(CueingError::KeepSamples { samples: 1 })
    ));
    assert!(check_keep(Some(2)).is_ok() && check_keep(None).is_ok());
    let m = Recording::builtin(0.01).unwrap();
    assert_eq!(keep(m.clone(), Some(7)).unwrap().len(), 7);
    assert_eq!(keep(m.clone(), None).unwrap(), m);
    // Kept, then projected: the channel's first samples.
    let lon = m.channel(Channel::Longitudinal).unwrap();
    let kept = keep(m, Some(10)).unwrap();
    assert_eq!(
        kept.channel(Channel::Longitudinal).unwrap(),
        lon.truncated(10).unwrap()
    );
}
