//! Loading a set's drives (`mca_tuning::drive_load`): within the reader's limits, on one
//! channel or longitudinal, each name once, every error naming the drive.

use mca_cueing::recording::{ColumnSet, ReadOptions};
use mca_cueing::{Channel, Recording};
use mca_test_support::error_chain as chain;
use mca_tuning::TuningError;
use mca_tuning::drive_load::{ReadLimits, load_channel, load_motion};
use mca_tuning::drive_set::{DriveSpec, Split, expand};
use std::path::PathBuf;

/// A file `name` with `text` in a fresh directory of this test process.
fn file(name: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mca-drive-load-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const LIMITS: ReadLimits = ReadLimits {
    max_samples: 100_000,
    max_gap: 1.0,
};

/// The reader a longitudinal command would pass: the built-in drive or a CSV file (the
/// longitudinal columns only) at `dt`.
fn reader(
    dt: f64,
) -> impl FnMut(&str) -> Result<Recording, Box<dyn std::error::Error + Send + Sync>> {
    move |spec| {
        Ok(if spec == "builtin" {
            Recording::builtin(dt)?
        } else {
            let opts = ReadOptions::default().with_columns(ColumnSet::Longitudinal);
            Recording::from_csv_path_with(spec, dt, &opts)?
        })
    }
}

fn specs(s: &[&str]) -> Vec<DriveSpec> {
    expand(&s.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap()
}

#[test]
fn a_longitudinal_recording_on_its_channel_is_what_the_longitudinal_reader_gives() {
    let csv = "t,a_x,w_pitch\n0,0,0\n0.01,0.5,0.01\n0.02,1.0,0.02\n0.03,0.5,0\n";
    let p = file("drive.csv", csv);
    let set = specs(&[p.to_str().unwrap(), "builtin"]);
    let dt = 0.01;
    let mut warn = |w: String| panic!("no warning expected: {w}");
    let on = load_channel(
        &set,
        (LIMITS, dt, None),
        Some(Channel::Longitudinal),
        &mut reader(dt),
        &mut warn,
    )
    .unwrap();
    let plain = load_channel(&set, (LIMITS, dt, None), None, &mut reader(dt), &mut warn).unwrap();
    assert_eq!(on.len(), 2);
    for (a, b) in on.iter().zip(&plain) {
        assert_eq!(a.scenario.name(), b.scenario.name());
        assert_eq!(a.scenario.a(), b.scenario.a());
        assert_eq!(a.scenario.w(), b.scenario.w());
        assert_eq!((a.path.as_ref(), a.split), (b.path.as_ref(), b.split));
    }
    // `samples` keeps the first N of each.
    let two = load_channel(
        &set,
        (LIMITS, dt, Some(2)),
        None,
        &mut reader(dt),
        &mut warn,
    )
    .unwrap();
    assert!(two.iter().all(|d| d.scenario.len() == 2));
}

#[test]
fn the_lap_is_its_longitudinal_channel_without_a_channel_and_refused_above_the_cap() {
    let dt = 0.01;
    let set = specs(&["builtin-lap"]);
    assert_eq!(set[0].split, Split::BuiltinLap);
    let got = load_channel(&set, (LIMITS, dt, None), None, &mut reader(dt), &mut |_| {}).unwrap();
    let lap = Recording::builtin_lap(dt)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    assert_eq!(got[0].scenario.a(), lap.a());
    let small = ReadLimits {
        max_samples: 100,
        ..LIMITS
    };
    let e = load_channel(
        &set,
        (small, dt, None),
        Some(Channel::Yaw),
        &mut reader(dt),
        &mut |_| {},
    )
    .unwrap_err();
    assert!(
        matches!(&e, TuningError::Drive { spec, .. } if spec == "builtin-lap"),
        "{e}"
    );
    assert_eq!(
        chain(&e),
        "drive builtin-lap: the built-in lap at dt = 0.01 s has 8501 samples, more than \
         --max-samples = 100"
    );
    let e = load_motion(small, None, dt, &mut |_| {}).unwrap_err();
    assert!(
        matches!(
            e,
            TuningError::LapTooLong {
                samples: 8501,
                max_samples: 100,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn a_drive_that_does_not_read_is_named_and_few_samples_are_refused() {
    let dt = 0.01;
    let bad = file("bad.csv", "t,a_x,w_pitch\n0,0,0\n0.01,abc,0\n");
    let set = specs(&[bad.to_str().unwrap()]);
    for channel in [None, Some(Channel::Lateral)] {
        let e = load_channel(
            &set,
            (LIMITS, dt, None),
            channel,
            &mut reader(dt),
            &mut |_| {},
        )
        .unwrap_err();
        let text = chain(&e);
        assert!(
            text.starts_with(&format!("drive {}: scenario CSV line 3", bad.display())),
            "{text}"
        );
    }
    let e = load_channel(
        &set,
        (LIMITS, dt, Some(1)),
        None,
        &mut reader(dt),
        &mut |_| {},
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "--samples must be ≥ 2");
    let bad_gap = ReadLimits {
        max_gap: -1.0,
        ..LIMITS
    };
    let e = load_motion(bad_gap, Some(&bad), dt, &mut |_| {}).unwrap_err();
    assert!(e.to_string().contains("max_gap"), "{e}");
    // Two drives of one name: the second is refused, naming both.
    let other = std::env::temp_dir().join(format!("mca-drive-load-b-{}", std::process::id()));
    std::fs::create_dir_all(&other).unwrap();
    let good = "t,a_x,w_pitch\n0,0,0\n0.01,0,0\n";
    std::fs::write(other.join("bad.csv"), good).unwrap();
    std::fs::write(&bad, good).unwrap();
    let twice = specs(&[
        bad.to_str().unwrap(),
        other.join("bad.csv").to_str().unwrap(),
    ]);
    let e = load_channel(
        &twice,
        (LIMITS, dt, None),
        None,
        &mut reader(dt),
        &mut |_| {},
    )
    .unwrap_err();
    assert!(matches!(e, TuningError::DuplicateDrive { .. }), "{e}");
}
