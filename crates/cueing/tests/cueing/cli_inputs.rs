//! The readers and checks the `mca` command calls for its inputs: configuration files given to
//! the wrong option, horizon overrides, the built-in drives' sizes.

use mca_cueing::config::{A_WASHOUT, ONE_CHANNEL};
use mca_cueing::sixdof::{SixDofConfig, read_channel_config};
use mca_cueing::{Channel, CueingConfig, CueingError, WashoutConfig};
use std::path::PathBuf;

/// A file `name` in a fresh temporary directory of this test, holding `text`.
fn file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mca-cli-inputs-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write the file");
    p
}

/// A 6-DoF configuration where one channel's (or a washout's) is read is refused with the
/// hint naming the file, the table found and what the option takes; with a channel, that
/// channel's table is read instead.
#[test]
fn six_dof_file_for_one_channel_gets_the_hint() {
    let mut six = SixDofConfig::default();
    six.get_mut(Channel::Lateral).np = 123;
    let p = file("six.toml", &six.to_toml_string());
    for (e, takes) in [
        (CueingConfig::read(&p).map(|_| ()), ONE_CHANNEL),
        (WashoutConfig::read(&p).map(|_| ()), A_WASHOUT),
    ] {
        let e = e.expect_err("a 6-DoF file is not one channel's");
        let text = e.to_string();
        let CueingError::SixDofConfigGiven {
            path,
            table,
            parse,
            takes: t,
        } = e
        else {
            panic!("not SixDofConfigGiven: {text}");
        };
        assert_eq!((path.as_str(), t), (p.to_str().unwrap(), takes));
        assert!(Channel::ALL.iter().any(|c| c.name() == table), "{table}");
        assert!(
            parse
                .to_string()
                .contains(&format!("unknown field `{table}`")),
            "{parse}"
        );
        let hint = format!(
            "\nhint: {} is a 6-DoF configuration ([longitudinal]",
            p.display()
        );
        assert!(
            text.starts_with(&parse.to_string()) && text.contains(&hint),
            "{text}"
        );
        assert!(
            text.ends_with(&format!("this option takes {takes}")),
            "{text}"
        );
    }
    let (lat, table) = read_channel_config(&p, Some(Channel::Lateral)).expect("its [lateral]");
    assert_eq!((lat.np, table), (123, Some(Channel::Lateral)));
    assert!(matches!(
        read_channel_config(&p, None),
        Err(CueingError::SixDofConfigGiven { .. })
    ));
}

/// A one-channel file reads as itself (no table named), and an unknown field that is not a
/// channel keeps its plain parse error.
#[test]
fn one_channel_file_reads_plainly() {
    let cfg = CueingConfig {
        np: 77,
        ..CueingConfig::default()
    };
    let p = file("one.toml", &cfg.to_toml_string());
    let (read, table) = read_channel_config(&p, Some(Channel::Yaw)).expect("one channel's file");
    assert_eq!((read.np, table), (77, None));
    let q = file("typo.toml", "npp = 3\n");
    let e = CueingConfig::read(&q).expect_err("unknown field");
    assert!(
        matches!(e, CueingError::ConfigParse(ref m) if m.contains("npp")),
        "{e}"
    );
}
