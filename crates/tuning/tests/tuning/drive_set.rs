//! Drive sets: a directory expands to its CSV files in name order, each file once, the split
//! read from the directory; what names nothing is refused with the spec named.

use mca_cueing::{Channel, Recording};
use mca_tuning::TuningError;
use mca_tuning::drive_set::{Drive, Split, expand, is_builtin, push_unique, validation_indices};
use std::path::{Path, PathBuf};

#[test]
fn splits_follow_the_directory() {
    assert_eq!(
        Split::of(Path::new("data/drives/train/a.csv")),
        Split::Training
    );
    assert_eq!(
        Split::of(Path::new("/x/validation/b.csv")),
        Split::Validation
    );
    assert_eq!(Split::of(Path::new("/x/VAL/b.csv")), Split::Validation);
    assert_eq!(Split::of(Path::new("b.csv")), Split::Other);
    for s in [
        Split::Builtin,
        Split::BuiltinLap,
        Split::Training,
        Split::Validation,
        Split::Other,
    ] {
        assert_eq!(serde_json::to_value(s).unwrap(), s.as_str());
    }
    assert!(is_builtin("builtin-lap") && !is_builtin("builtin.csv"));
}

#[test]
fn directories_expand_to_their_csv_files() {
    let d = std::env::temp_dir().join(format!("mca-drive-set-{}", std::process::id()));
    let train = d.join("train");
    std::fs::create_dir_all(&train).unwrap();
    std::fs::write(train.join("b.csv"), "t,a_x,w_pitch\n").unwrap();
    std::fs::write(train.join("a.CSV"), "t,a_x,w_pitch\n").unwrap();
    std::fs::write(train.join("notes.txt"), "x").unwrap();
    let specs = expand(&[
        train.display().to_string(),
        "builtin".into(),
        train.join("b.csv").display().to_string(),
    ])
    .unwrap();
    assert_eq!(specs.len(), 3);
    assert_eq!(
        specs[0].path.as_deref(),
        Some(train.join("a.CSV").as_path())
    );
    assert_eq!(
        specs[1].path.as_deref(),
        Some(train.join("b.csv").as_path())
    );
    assert_eq!(specs[0].split, Split::Training);
    assert_eq!(
        (specs[2].path.as_deref(), specs[2].split),
        (None, Split::Builtin)
    );
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let e = expand(&[empty.display().to_string()]).unwrap_err();
    assert!(
        matches!(&e, TuningError::DriveSet { spec, reason }
            if *spec == empty.display().to_string() && reason.contains("no .csv file")),
        "{e}"
    );
    let nope = d.join("nope").display().to_string();
    assert!(
        matches!(expand(std::slice::from_ref(&nope)), Err(TuningError::DriveSet { spec, .. }) if spec == nope)
    );
    let _ = std::fs::remove_dir_all(&d);
}

fn drive(csv_name: &str, path: Option<&str>, split: Split) -> Drive {
    let scenario =
        Recording::from_csv_str("t,a_x,w_pitch\n0,0,0\n0.01,1,0\n0.02,0,0\n", 0.01, csv_name)
            .and_then(|r| r.channel(Channel::Longitudinal))
            .unwrap();
    Drive {
        scenario,
        path: path.map(PathBuf::from),
        split,
    }
}

#[test]
fn a_second_drive_of_a_name_is_refused_naming_both() {
    let mut set = Vec::new();
    push_unique(
        &mut set,
        drive("a", Some("x/train/a.csv"), Split::Training),
        "x/train/a.csv",
    )
    .unwrap();
    push_unique(&mut set, drive("b", None, Split::Builtin), "builtin").unwrap();
    let e = push_unique(
        &mut set,
        drive("a", Some("y/a.csv"), Split::Other),
        "y/a.csv",
    )
    .unwrap_err();
    assert!(matches!(e, TuningError::DuplicateDrive { .. }));
    assert_eq!(
        e.to_string(),
        "two drives are named `a` (x/train/a.csv and y/a.csv); rename one"
    );
    let e = push_unique(
        &mut set,
        drive("b", Some("z/b.csv"), Split::Other),
        "z/b.csv",
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "two drives are named `b` (builtin and z/b.csv); rename one"
    );
    assert_eq!(set.len(), 2, "a refused drive is not added");
}

#[test]
fn validation_drives_and_report_entries_follow_the_drives() {
    let set = [
        drive("t", Some("d/train/t.csv"), Split::Training),
        drive("v1", Some("d/validation/v1.csv"), Split::Validation),
        drive("b", None, Split::Builtin),
        drive("v2", Some("d/val/v2.csv"), Split::Validation),
    ];
    assert_eq!(validation_indices(&set), [1, 3]);
    assert!(validation_indices(&set[..1]).is_empty());
    let r = set[1].results(&[]);
    assert_eq!(
        (r.name, r.file.as_deref(), r.split, r.samples),
        ("v1", Some("d/validation/v1.csv"), "validation", 3)
    );
    assert!(!r.theta_recorded && (r.duration_s - set[1].scenario.duration()).abs() == 0.0);
    assert_eq!(
        (set[2].file(), set[2].results(&[]).split),
        (None, "builtin")
    );
}

#[test]
fn motion_drives_read_files_and_the_built_in_drives_as_6_dof_drives() {
    use mca_cueing::{Channel, Recording};
    let dir = std::env::temp_dir().join(format!("mca-motion-drives-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = "t,a_x,w_pitch\n0,0.5,0.01\n0.01,0.6,0.02\n0.02,0.7,0.0\n0.03,0.1,0.0\n";
    std::fs::write(dir.join("a.csv"), csv).unwrap();
    let specs = [
        dir.to_string_lossy().into_owned(),
        "builtin-lap".to_string(),
    ];
    let got = mca_tuning::drive_set::motion_drives(&specs, 0.01).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(got.len(), 2);
    // The 4-column file is its longitudinal channel, as the reader reads it.
    let want = Recording::from_csv_str(csv, 0.01, "a").unwrap();
    assert_eq!(got[0].a(0), want.a(0));
    assert_eq!(got[0].w(1), want.w(1));
    let long = got[0].channel(Channel::Longitudinal).unwrap();
    assert_eq!(long.len(), 4);
    assert_eq!(got[1].len(), Recording::builtin_lap(0.01).unwrap().len());
    // A path that does not exist is the drive set's typed error.
    let e = mca_tuning::drive_set::motion_drives(&["/no/such/dir".into()], 0.01).unwrap_err();
    assert!(matches!(e, mca_tuning::TuningError::DriveSet { .. }), "{e}");
}
