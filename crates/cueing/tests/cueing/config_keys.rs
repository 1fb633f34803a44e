//! The channel-neutral names of the configuration fields and their older longitudinal keys
//! (`mca_cueing::config::OLD_KEYS`): a file with the old keys and one with the new keys load to
//! equal configurations (limits, weights, the MPC settings, a 6-DoF channel table), a table that
//! gives both keys of one field is refused, what the configurations write has only the new keys,
//! and every TOML file under configs/ and docs/tuning/ still loads.

use mca_cueing::config::{OLD_KEYS, WashoutConfig, current_key};
use mca_cueing::sixdof::SixDofConfig;
use mca_cueing::{Channel, CueingConfig, CueingError};
use std::path::{Path, PathBuf};

/// The `[limits]` table with every renamed field off its default (values certified for the
/// midsize legs: below the presets' rates and positions).
const LIMITS_OLD: &str = "x_max = 0.1\nv_max = 0.5\na_max = 10.0\ntheta_max = 0.08\n\
                          w_max = 0.7\nalpha_max = 20.0\n";
const LIMITS_NEW: &str = "translation_max = 0.1\nvelocity_max = 0.5\nacceleration_max = 10.0\n\
                          rotation_max = 0.08\nrotation_rate_max = 0.7\n\
                          rotation_acceleration_max = 20.0\n";
const WEIGHTS_OLD: &str = "x = 1.5\nv = 2.5\ntheta = 3.5\na_x = 0.25\nw_pitch = 4.5\n\
                           da_x = 0.125\ndw_pitch = 5.5\n";
const WEIGHTS_NEW: &str = "translation = 1.5\nvelocity = 2.5\nrotation = 3.5\n\
                           acceleration = 0.25\nrotation_rate = 4.5\nd_acceleration = 0.125\n\
                           d_rotation_rate = 5.5\n";

fn parse_error(e: CueingError) -> String {
    match e {
        CueingError::ConfigParse(m) => m,
        e => panic!("not a parse error: {e:?}"),
    }
}

#[test]
fn old_and_new_limit_keys_load_to_equal_configurations() {
    let old = CueingConfig::from_toml_str(&format!("[limits]\n{LIMITS_OLD}")).unwrap();
    let new = CueingConfig::from_toml_str(&format!("[limits]\n{LIMITS_NEW}")).unwrap();
    assert_eq!(old, new);
    let l = new.limits;
    assert_eq!(
        [
            l.translation_max,
            l.velocity_max,
            l.acceleration_max,
            l.rotation_max,
            l.rotation_rate_max,
            l.rotation_acceleration_max
        ],
        [0.1, 0.5, 10.0, 0.08, 0.7, 20.0]
    );
    // Every renamed field was off the default, so each key was read.
    let d = CueingConfig::default().limits;
    assert!(l.translation_max != d.translation_max && l.rotation_max != d.rotation_max);
    new.validate().unwrap();
}

#[test]
fn old_and_new_weight_keys_load_to_equal_configurations() {
    let old = CueingConfig::from_toml_str(&format!("[weights]\n{WEIGHTS_OLD}")).unwrap();
    let new = CueingConfig::from_toml_str(&format!("[weights]\n{WEIGHTS_NEW}")).unwrap();
    assert_eq!(old, new);
    let w = new.weights;
    assert_eq!(
        [
            w.translation,
            w.velocity,
            w.rotation,
            w.acceleration,
            w.rotation_rate,
            w.d_acceleration,
            w.d_rotation_rate
        ],
        [1.5, 2.5, 3.5, 0.25, 4.5, 0.125, 5.5]
    );
    new.validate().unwrap();
}

#[test]
fn old_and_new_rotation_target_keys_load_to_equal_configurations() {
    for (old, new, want) in [
        (
            "pitch_target_tau = 0.75",
            "rotation_target_tau = 0.75",
            Some(0.75),
        ),
        (
            "pitch_target_tau = \"off\"",
            "rotation_target_tau = \"off\"",
            None,
        ),
    ] {
        let o = CueingConfig::from_toml_str(old).unwrap();
        let n = CueingConfig::from_toml_str(new).unwrap();
        assert_eq!(o, n);
        assert_eq!(n.rotation_target_tau, want);
        assert_eq!(n.mpc().rotation_target_tau, want);
    }
}

/// The plausibility bounds, in an MPC's and in a washout's configuration (one struct).
#[test]
fn old_and_new_plausibility_keys_load_to_equal_configurations() {
    let old = "[plausible]\na_max = 50.0\nw_max = 5.0\ntheta_max = 1.0\n";
    let new = "[plausible]\nacceleration_max = 50.0\nrotation_rate_max = 5.0\ntilt_max = 1.0\n";
    let (o, n) = (
        CueingConfig::from_toml_str(old).unwrap(),
        CueingConfig::from_toml_str(new).unwrap(),
    );
    assert_eq!(o, n);
    let p = n.plausible;
    assert_eq!(
        (p.acceleration_max, p.rotation_rate_max, p.tilt_max),
        (50.0, 5.0, 1.0)
    );
    assert_ne!(p, mca_cueing::Plausibility::default());
    n.validate().unwrap();
    let (o, n) = (
        WashoutConfig::from_toml_str(old).unwrap(),
        WashoutConfig::from_toml_str(new).unwrap(),
    );
    assert_eq!(o, n);
    assert_eq!(n.plausible.tilt_max, 1.0);
}

/// A 6-DoF channel table is merged onto its channel's default: the old keys are read there too
/// (the default writes the new ones).
#[test]
fn old_and_new_keys_of_a_six_dof_table_load_to_equal_configurations() {
    let table = |limits: &str, weights: &str, target: &str| {
        format!("[lateral]\n{target}\n[lateral.limits]\n{limits}[lateral.weights]\n{weights}")
    };
    let old = SixDofConfig::from_toml_str(&table(
        "x_max = 0.05\ntheta_max = 0.05\n",
        WEIGHTS_OLD,
        "pitch_target_tau = 0.5",
    ))
    .unwrap();
    let new = SixDofConfig::from_toml_str(&table(
        "translation_max = 0.05\nrotation_max = 0.05\n",
        WEIGHTS_NEW,
        "rotation_target_tau = 0.5",
    ))
    .unwrap();
    assert_eq!(old, new);
    let lat = new.get(Channel::Lateral);
    assert_eq!(
        (lat.limits.translation_max, lat.limits.rotation_max),
        (0.05, 0.05)
    );
    assert_eq!(lat.weights.rotation_rate, 4.5);
    assert_eq!(lat.rotation_target_tau, Some(0.5));
    // The other channels keep their defaults.
    let d = SixDofConfig::default();
    for c in [Channel::Longitudinal, Channel::Vertical, Channel::Yaw] {
        assert_eq!(new.get(c), d.get(c));
    }
    new.validate().unwrap();
}

/// Both keys of one field (old and new) in a table: refused, naming the field, in every table
/// that has renamed fields and in a 6-DoF channel table.
#[test]
fn a_field_given_by_its_old_and_its_new_key_is_refused() {
    let cases = [
        "[limits]\nx_max = 0.1\ntranslation_max = 0.1\n",
        "[limits]\nalpha_max = 20.0\nrotation_acceleration_max = 20.0\n",
        "[weights]\nw_pitch = 1.0\nrotation_rate = 2.0\n",
        "[weights]\nx = 1.0\ntranslation = 1.0\n",
        "pitch_target_tau = 0.5\nrotation_target_tau = 0.5\n",
    ];
    for text in cases {
        let m = parse_error(CueingConfig::from_toml_str(text).unwrap_err());
        assert!(m.contains("duplicate field"), "{text}: {m}");
        let six = text
            .replace("[limits]", "[yaw.limits]")
            .replace("[weights]", "[yaw.weights]");
        let six = if six.starts_with('[') {
            six
        } else {
            format!("[yaw]\n{six}")
        };
        let m = parse_error(SixDofConfig::from_toml_str(&six).unwrap_err());
        assert!(
            m.contains("duplicate field") && m.contains("[yaw]"),
            "{six}: {m}"
        );
    }
    // Every pair of OLD_KEYS is refused so (each in its table).
    for (old, new) in OLD_KEYS {
        let text = match (old.split_once('.'), new.split_once('.')) {
            (Some((t, o)), Some((_, n))) => format!("[{t}]\n{o} = 1.0\n{n} = 1.0\n"),
            _ => format!("{old} = 1.0\n{new} = 1.0\n"),
        };
        let m = parse_error(CueingConfig::from_toml_str(&text).unwrap_err());
        assert!(m.contains("duplicate field"), "{text}: {m}");
    }
}

/// The keys a configuration writes are its fields' names: no old key in a written file, and
/// every old key names a field that is written.
#[test]
fn written_configurations_have_only_the_new_keys() {
    let mut written = Vec::new();
    let one = toml::from_str::<toml::Table>(&CueingConfig::default().to_toml_string()).unwrap();
    dotted(&one, "", &mut written);
    for (old, new) in OLD_KEYS {
        assert!(!written.contains(&old.to_string()), "{old} written");
        assert!(written.contains(&new.to_string()), "{new} not written");
        assert_eq!(current_key(old), new);
        assert_eq!(current_key(new), new);
    }
    let six = SixDofConfig::default().to_toml_string();
    let six: toml::Table = toml::from_str(&six).unwrap();
    let mut written = Vec::new();
    dotted(&six, "", &mut written);
    for c in Channel::ALL {
        for (old, new) in OLD_KEYS {
            assert!(
                !written.contains(&format!("{c}.{old}")),
                "{c}.{old} written"
            );
            assert!(written.contains(&format!("{c}.{new}")), "{c}.{new}");
        }
    }
    assert_eq!(current_key("weights.f_hat"), "weights.f_hat");
}

fn dotted(t: &toml::Table, path: &str, out: &mut Vec<String>) {
    for (k, v) in t {
        let p = if path.is_empty() {
            k.clone()
        } else {
            format!("{path}.{k}")
        };
        if let toml::Value::Table(t) = v {
            dotted(t, &p, out);
        }
        out.push(p);
    }
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tomls(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            tomls(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
}

/// Every TOML file under configs/ and docs/tuning/ (the historical tuning chains keep their old
/// keys) loads as what it is — a 6-DoF configuration, a washout or a one-channel MPC — and an
/// MPC file reads back equal from what it writes (the new keys).
#[test]
fn every_shipped_and_historical_configuration_loads() {
    let mut files = Vec::new();
    tomls(&repo().join("configs"), &mut files);
    tomls(&repo().join("docs/tuning"), &mut files);
    files.sort();
    let (mut six, mut washouts, mut mpcs, mut old_keys) = (0, 0, 0, 0);
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let table: toml::Table = toml::from_str(&text).unwrap();
        let name = f.display();
        if SixDofConfig::is_six_dof_toml(&text).unwrap() {
            let c = SixDofConfig::from_toml_path(f).unwrap_or_else(|e| panic!("{name}: {e}"));
            let back = SixDofConfig::from_toml_str(&c.to_toml_string()).unwrap();
            assert_eq!(back, c, "{name}");
            six += 1;
        } else if ["translational", "tilt", "rotational"]
            .iter()
            .any(|k| table.contains_key(*k))
        {
            WashoutConfig::from_toml_path(f).unwrap_or_else(|e| panic!("{name}: {e}"));
            washouts += 1;
        } else {
            let c = CueingConfig::from_toml_path(f).unwrap_or_else(|e| panic!("{name}: {e}"));
            let back = CueingConfig::from_toml_str(&c.to_toml_string()).unwrap();
            assert_eq!(back, c, "{name}");
            mpcs += 1;
        }
        let mut keys = Vec::new();
        dotted(&table, "", &mut keys);
        let old = OLD_KEYS.iter().any(|(o, _)| {
            keys.iter().any(|k| {
                // A washout's `limits.w_max` is its own field, not an old key.
                !k.contains("washout") && (k == o || k.ends_with(&format!(".{o}")))
            })
        });
        // The files the repository ships (configs/) have the new keys only.
        if f.starts_with(repo().join("configs")) && !text.contains("[translational]") {
            assert!(!old, "{name} has an old key");
        }
        old_keys += usize::from(old);
    }
    assert!(
        six >= 10 && washouts >= 5 && mpcs >= 10,
        "{six} {washouts} {mpcs}"
    );
    // The historical files do use the old keys: the aliases are what loads them.
    assert!(old_keys >= 20, "{old_keys}");
}
