//! Drive sets: a directory expands to its CSV files in name order, each file once, the split
//! read from the directory; what names nothing is refused with the spec named.

use mca_tuning::TuningError;
use mca_tuning::drive_set::{Split, expand, is_builtin};
use std::path::Path;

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
