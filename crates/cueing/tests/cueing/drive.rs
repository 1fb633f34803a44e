//! The drive of a run by its `--scenario` name (`mca_cueing::drive`): what reading may hold,
//! known and checked before the drive is read, and the drive read.

use mca_cueing::drive::{
    DriveSource, LongitudinalRead, ReadBound, SixDofRead, check_keep, keep, keep_motion,
};
use mca_cueing::lap::lap_len;
use mca_cueing::scenario::ReadOptions;
use mca_cueing::{Channel, CueingError, MotionScenario, Scenario};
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
/// has that length.
#[test]
fn the_builtin_drive_is_measured_before_it_is_read() {
    for dt in [0.01, 0.02] {
        let read = LongitudinalRead::new(DriveSource::Builtin, dt, ReadOptions::default()).unwrap();
        let Some(ReadBound::Builtin { samples, .. }) = read.bound() else {
            panic!("{:?}", read.bound());
        };
        assert_eq!(read.read(false).unwrap().len(), samples);
        assert_eq!(Scenario::builtin(dt).unwrap().len(), samples);
    }
    let small = ReadOptions::default().with_max_samples(100);
    let e = LongitudinalRead::new(DriveSource::Builtin, 0.01, small).unwrap_err();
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
/// the file is opened (this one does not exist).
#[test]
fn a_recording_is_bounded_by_max_samples_and_options_are_checked_first() {
    let src = DriveSource::parse("/nonexistent/drive.csv");
    let opts = ReadOptions::default().with_max_samples(1234);
    let read = LongitudinalRead::new(src.clone(), 0.01, opts).unwrap();
    assert_eq!(
        read.bound(),
        Some(ReadBound::Recording { max_samples: 1234 })
    );
    assert_eq!(read.bound().unwrap().samples(), 1234);
    assert!(matches!(read.read(false), Err(CueingError::Io { .. })));
    let bad = ReadOptions::default().with_max_gap(0.0);
    assert!(matches!(
        LongitudinalRead::new(src.clone(), 0.01, bad),
        Err(CueingError::InvalidReadOption { .. })
    ));
    assert!(matches!(
        SixDofRead::new(src, 0.01, bad),
        Err(CueingError::InvalidReadOption { .. })
    ));
}

/// The lap's longitudinal channel is the lap's, refused once built above `--max-samples`.
#[test]
fn the_laps_longitudinal_channel() {
    let read = LongitudinalRead::new(DriveSource::BuiltinLap, 0.02, ReadOptions::default());
    let read = read.unwrap();
    assert_eq!(read.bound(), None);
    let lap = MotionScenario::builtin_lap(0.02).unwrap();
    let s = read.read(false).unwrap();
    assert_eq!(s.a_x(), lap.channel(Channel::Longitudinal).unwrap().a_x());
    let small = ReadOptions::default().with_max_samples(100);
    let e = LongitudinalRead::new(DriveSource::BuiltinLap, 0.02, small)
        .unwrap()
        .read(false)
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "the built-in lap at dt = 0.02 s has {} samples, more than --max-samples = 100",
            lap_len(0.02)
        )
    );
    let CueingError::LapChannelSamples { samples, .. } = e else {
        panic!("{e}");
    };
    assert_eq!(samples, lap.len());
}

/// The 6-DoF reading: the lap's bound is its length before it is built (refused above
/// `--max-samples`), and `builtin` is the longitudinal drive with the other axes at rest.
#[test]
fn six_dof_drives() {
    let read = SixDofRead::new(DriveSource::BuiltinLap, 0.02, ReadOptions::default()).unwrap();
    assert_eq!(
        read.bound(),
        ReadBound::BuiltinLap {
            dt: 0.02,
            samples: lap_len(0.02)
        }
    );
    assert_eq!(read.read().unwrap().len(), lap_len(0.02));
    let small = ReadOptions::default().with_max_samples(100);
    assert!(matches!(
        SixDofRead::new(DriveSource::BuiltinLap, 0.02, small),
        Err(CueingError::LapSamples { .. })
    ));
    let read = SixDofRead::new(DriveSource::Builtin, 0.01, ReadOptions::default()).unwrap();
    let m = read.read().unwrap();
    assert_eq!(read.bound().samples(), m.len());
    let s = Scenario::builtin(0.01).unwrap();
    assert_eq!(m.channel(Channel::Longitudinal).unwrap().a_x(), s.a_x());
    assert!(
        m.channel(Channel::Lateral)
            .unwrap()
            .a_x()
            .iter()
            .all(|&a| a == 0.0)
    );
}

#[test]
fn samples_kept() {
    assert!(matches!(
        check_keep(Some(1)),
        Err(CueingError::KeepSamples { samples: 1 })
    ));
    assert!(check_keep(Some(2)).is_ok() && check_keep(None).is_ok());
    let s = Scenario::builtin(0.01).unwrap();
    assert_eq!(keep(s.clone(), Some(10)).unwrap().len(), 10);
    assert_eq!(keep(s.clone(), None).unwrap().len(), s.len());
    let m = MotionScenario::from_longitudinal(&s);
    assert_eq!(keep_motion(m.clone(), Some(7)).unwrap().len(), 7);
    assert_eq!(keep_motion(m, None).unwrap().len(), s.len());
}
