//! Which platform a command runs (`platform_choice`): `--channels` first, then the `--config`
//! files, then the drives; the errors name the option and the file.

use mca_cueing::platform_choice::{
    Platform, choose, choose_one, is_six_dof_config, parse_channels, recording_has_other_channels,
};
use mca_cueing::sixdof::SixDofConfig;
use mca_cueing::{Channel, CueingConfig, CueingError};
use std::path::{Path, PathBuf};

/// A file `name` in a fresh temporary directory of this test, holding `text`.
fn file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mca-platform-choice-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write the file");
    p
}

#[test]
fn channels_decide_first_and_only_one_or_all_four_run() {
    let six = file("first-six.toml", &SixDofConfig::default().to_toml_string());
    // `--channels longitudinal` wins over a 6-DoF configuration and the lap.
    let c = choose(&[Channel::Longitudinal], &[six.as_path()], &["builtin-lap"]);
    assert_eq!(c.expect("chosen"), Platform::Longitudinal);
    let all = [
        Channel::Yaw,
        Channel::Longitudinal,
        Channel::Vertical,
        Channel::Lateral,
    ];
    assert_eq!(
        choose(&all, &[], &["builtin"]).expect("all four"),
        Platform::SixDof
    );
    // Repeated names are one channel.
    let twice = [Channel::Longitudinal, Channel::Longitudinal];
    assert_eq!(
        choose(&twice, &[], &[]).expect("one"),
        Platform::Longitudinal
    );
    let e = choose(&[Channel::Yaw, Channel::Lateral], &[], &[]).expect_err("a subset");
    assert!(
        matches!(&e, CueingError::ChannelSubset { channels } if channels == "lateral,yaw"),
        "{e}"
    );
    assert!(e.to_string().starts_with("--channels lateral,yaw: "), "{e}");
}

#[test]
fn a_config_decides_before_the_drives_and_two_kinds_are_refused() {
    let six = file("six.toml", &SixDofConfig::default().to_toml_string());
    let long = file("long.toml", &CueingConfig::default().to_toml_string());
    assert!(is_six_dof_config(&six).expect("reads"));
    assert!(!is_six_dof_config(&long).expect("reads"));
    let c = choose(&[], &[long.as_path()], &["builtin-lap"]).expect("chosen");
    assert_eq!(c, Platform::Longitudinal);
    assert_eq!(
        choose(&[], &[six.as_path()], &["builtin"]).expect("chosen"),
        Platform::SixDof
    );
    let e = choose(&[], &[six.as_path(), six.as_path(), long.as_path()], &[]).expect_err("mixed");
    let CueingError::MixedConfigs { first, other } = &e else {
        panic!("not MixedConfigs: {e}");
    };
    assert_eq!((first.as_str(), other.as_str()), (path(&six), path(&long)));
    let bad = file("bad.toml", "np = [");
    let e = is_six_dof_config(&bad).expect_err("not TOML");
    assert_eq!(
        e.to_string(),
        format!("--config {}: not TOML", bad.display())
    );
    // A file that is not there does not decide (the command's reader says it is missing).
    assert!(!is_six_dof_config(Path::new("/nonexistent/c.toml")).expect("no file"));
}

fn path(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

#[test]
fn a_recording_with_another_channel_s_column_runs_six_dof() {
    let long = file(
        "long.csv",
        "# comment, a_y\n\nt,a_x,w_pitch,theta\n0,0,0,0\n",
    );
    let lat = file("lat.csv", "# a drive\n t , a_x , a_y \n0,0,0\n");
    let empty = file("empty.csv", "# only comments\n");
    assert!(!recording_has_other_channels(&long).expect("reads"));
    assert!(recording_has_other_channels(&lat).expect("reads"));
    assert!(!recording_has_other_channels(&empty).expect("reads"));
    let (l, lp) = (path(&long), path(&lat));
    assert_eq!(
        choose(&[], &[], &["builtin", l]).expect("chosen"),
        Platform::Longitudinal
    );
    assert_eq!(
        choose(&[], &[], &[l, lp]).expect("chosen"),
        Platform::SixDof
    );
    // One drive: the platform's default drive when none is given.
    let none: &[Vec<Channel>] = &[];
    let one = choose_one(none, None, None).expect("chosen");
    assert_eq!(one, (Platform::Longitudinal, "builtin".to_string()));
    let all = [parse_channels("all").expect("all")];
    let one = choose_one(&all, None, None).expect("chosen");
    assert_eq!(one, (Platform::SixDof, "builtin-lap".to_string()));
    let one = choose_one(none, None, Some(lp)).expect("chosen");
    assert_eq!(one, (Platform::SixDof, lp.to_string()));
}

#[test]
fn channel_values_parse_and_a_wrong_one_names_the_channels() {
    assert_eq!(parse_channels("all").expect("all"), Channel::ALL.to_vec());
    assert_eq!(parse_channels("yaw").expect("yaw"), vec![Channel::Yaw]);
    let e = parse_channels("pitch").expect_err("not a channel");
    assert!(
        e.starts_with("\"pitch\": the channels are longitudinal"),
        "{e}"
    );
}

/// `--write-config`'s text reads back as the default configuration of its platform, and says
/// which one it is.
#[test]
fn the_default_config_text_reads_back_as_the_default() {
    let six = Platform::SixDof.default_config_toml();
    assert!(
        six.starts_with("# mca simulate --channels all --write-config"),
        "{six}"
    );
    let back = SixDofConfig::from_toml_str(&six).expect("6-DoF TOML");
    assert_eq!(
        back.to_toml_string(),
        SixDofConfig::default().to_toml_string()
    );
    assert!(SixDofConfig::is_six_dof_toml(&six).expect("TOML"));
    let long = Platform::Longitudinal.default_config_toml();
    let back = CueingConfig::from_toml_str(&long).expect("longitudinal TOML");
    assert_eq!(
        back.to_toml_string(),
        CueingConfig::default().to_toml_string()
    );
    assert!(!SixDofConfig::is_six_dof_toml(&long).expect("TOML"));
    assert_eq!(
        (Platform::SixDof.name(), Platform::Longitudinal.name()),
        ("6-DoF", "longitudinal")
    );
}
