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

/// The horizon overrides are refused by the flag that breaks `Nc ≤ Np`, with the other
/// horizon taken from the configuration `of`; overrides that fit, and none at all, pass.
#[test]
fn horizon_flags_name_the_flag() {
    use mca_cueing::config::check_horizon_flags;
    let msg = |np, nc| {
        check_horizon_flags(np, nc, (100, 10), "the default configuration")
            .map_err(|e| e.to_string())
    };
    assert_eq!(
        msg(Some(0), None).unwrap_err(),
        "--np 0: a horizon must be ≥ 1"
    );
    assert_eq!(
        msg(Some(5), Some(0)).unwrap_err(),
        "--nc 0: a horizon must be ≥ 1"
    );
    assert!(
        msg(Some(5), Some(6))
            .unwrap_err()
            .starts_with("--nc 6 exceeds --np 5:")
    );
    let e = msg(Some(5), None).unwrap_err();
    assert!(
        e.contains("Nc = 10 of the default configuration: give --nc ≤ 5"),
        "{e}"
    );
    let e = msg(None, Some(101)).unwrap_err();
    assert!(
        e.contains("Np = 100 of the default configuration: give --np ≥ 101"),
        "{e}"
    );
    assert!(msg(Some(10), None).is_ok() && msg(None, Some(100)).is_ok());
    // No override: a configuration's own Nc > Np is validate()'s to refuse, not the flags'.
    assert!(check_horizon_flags(None, None, (3, 9), "x").is_ok());
    assert!(matches!(
        check_horizon_flags(Some(2), None, (3, 9), "x"),
        Err(CueingError::HorizonFlags {
            np: Some(2),
            nc: None,
            config_np: 3,
            config_nc: 9,
            ..
        })
    ));
}

/// The built-in drive's length at `dt` is the length of the drive built, and each check
/// refuses exactly above its bound, naming the count.
#[test]
fn builtin_drive_checks_count_its_samples() {
    use mca_cueing::recording::{
        BUILTIN_DURATION, MAX_SAMPLES, builtin_len, check_builtin_len, check_builtin_samples,
        check_builtin_steps,
    };
    for dt in [0.01, 0.02, 0.05] {
        let n = mca_cueing::Recording::builtin(dt)
            .expect("built-in drive")
            .len();
        assert_eq!(builtin_len(dt), n);
        assert_eq!(check_builtin_samples(dt, n).expect("at the cap"), n);
        assert!(matches!(
            check_builtin_samples(dt, n - 1),
            Err(CueingError::BuiltinSamples { samples, max_samples, .. })
                if samples == n && max_samples == n - 1
        ));
        assert!(check_builtin_steps(n, dt).is_ok());
        let e = check_builtin_steps(n + 1, dt).expect_err("one step too many");
        assert!(e.to_string().ends_with(&format!("give at most {n}")), "{e}");
        assert_eq!(check_builtin_len(dt).expect("small"), n);
    }
    let dt = BUILTIN_DURATION / MAX_SAMPLES as f64; // MAX_SAMPLES + 1 samples
    let e = check_builtin_len(dt).expect_err("above MAX_SAMPLES");
    assert!(matches!(e, CueingError::BuiltinTooLong { samples, .. } if samples == MAX_SAMPLES + 1));
    assert!(
        e.to_string()
            .contains(&format!("(more than {MAX_SAMPLES})")),
        "{e}"
    );
}

/// A 6-DoF configuration built with horizon overrides has them on every channel; an override
/// that breaks a channel's `Nc ≤ Np` names that channel of the file; a box that is not
/// certified names the file and the limits above the default box, with the validation error
/// as the source.
#[test]
fn six_dof_build_names_the_channel_and_the_box() {
    use mca_cueing::sixdof::build_config;
    use std::error::Error as _;
    let cfg = build_config(None, Some(40), Some(4)).expect("the default, shorter");
    for c in Channel::ALL {
        assert_eq!((cfg.channel(c).np(), cfg.channel(c).nc()), (40, 4), "{c}");
    }
    let mut six = SixDofConfig::default();
    six.get_mut(Channel::Lateral).limits.translation_max = 0.5;
    let p = file("box.toml", &six.to_toml_string());
    let e = build_config(Some(&p), None, None).expect_err("a box that is not certified");
    let text = e.to_string();
    let source = e.source().expect("the validation error").to_string();
    let CueingError::SixDofInvalid {
        config, above_box, ..
    } = e
    else {
        panic!("not SixDofInvalid: {text}");
    };
    assert_eq!(config, format!("--config {}", p.display()));
    assert_eq!(above_box, six.above_default_box());
    assert!(above_box[0].starts_with("lateral.limits.translation_max = 0.5 is above the default"));
    assert_eq!(text, format!("{config} ({})", above_box.join(", ")));
    assert!(source.contains("`limits`"), "{source}");
    let e = build_config(Some(&p), Some(2), None).expect_err("Np below every channel's Nc");
    let CueingError::HorizonFlags { of, .. } = &e else {
        panic!("not HorizonFlags: {e}");
    };
    assert_eq!(
        of,
        &format!("the longitudinal channel of --config {}", p.display())
    );
}

/// The washout of a 6-DoF run must share every channel's scaling; the refusal names the
/// washout and the first channel that differs.
#[test]
fn washout_scaling_must_match_the_channels() {
    let cfg = SixDofConfig::default().validate().expect("default");
    let w = WashoutConfig::default();
    cfg.check_washout_scaling(&w, "the default washout")
        .expect("the same scaling");
    let mut other = w;
    other.scaling.translational *= 2.0;
    let e = cfg
        .check_washout_scaling(&other, "--washout-config w.toml")
        .expect_err("differs");
    let text = e.to_string();
    let CueingError::WashoutScaling {
        washout,
        channel,
        washout_scaling,
        channel_scaling,
    } = e
    else {
        panic!("not WashoutScaling: {text}");
    };
    assert_eq!(
        (washout.as_str(), channel.as_str()),
        ("--washout-config w.toml", "longitudinal")
    );
    assert_eq!(washout_scaling.0, 2.0 * channel_scaling.0);
    assert!(
        text.starts_with("--washout-config w.toml: its scaling ("),
        "{text}"
    );
}

/// The one-channel configuration with overrides: the horizons, solver and reference given are
/// those of the validated configuration; a reference that turns fields off says which through
/// the note; an override against the file's horizon names the file.
#[test]
fn one_channel_build_applies_the_overrides() {
    use mca_cueing::config::build_config;
    use mca_cueing::{ReferenceMode, SolverKind};
    let mut notes = Vec::new();
    let cfg = build_config(
        None,
        (Some(60), Some(3)),
        Some(SolverKind::Clarabel),
        Some(ReferenceMode::Vehicle),
        &mut |n| notes.push(n),
    )
    .expect("valid overrides");
    assert_eq!(
        (cfg.np(), cfg.nc(), cfg.solver()),
        (60, 3, SolverKind::Clarabel)
    );
    assert_eq!(cfg.reference(), ReferenceMode::Vehicle);
    let (_, off) = CueingConfig::default().with_reference(ReferenceMode::Vehicle);
    assert_eq!(notes.len(), 1);
    assert!(
        notes[0].starts_with("note: --reference vehicle: "),
        "{}",
        notes[0]
    );
    assert!(notes[0].contains(&off.join(", ")), "{}", notes[0]);
    let p = file(
        "horizons.toml",
        &CueingConfig {
            np: 50,
            nc: 5,
            ..CueingConfig::default()
        }
        .to_toml_string(),
    );
    let e = build_config(Some(&p), (None, Some(51)), None, None, &mut |_| {}).expect_err("Nc > Np");
    assert_eq!(
        e.to_string(),
        format!(
            "--nc 51 exceeds the prediction horizon Np = 50 of --config {}: give --np ≥ 51 too",
            p.display()
        )
    );
}

/// The built-in lap's length at `dt` is that of the lap built, and the `--max-samples` check
/// refuses exactly above it, before building.
#[test]
fn lap_check_counts_its_samples() {
    use mca_cueing::recording::lap::{LAP_DURATION, check_lap_samples, lap_len};
    let dt = 0.05;
    let n = mca_cueing::Recording::builtin_lap(dt).expect("lap").len();
    assert_eq!(
        (lap_len(dt), check_lap_samples(dt, n).expect("at the cap")),
        (n, n)
    );
    let e = check_lap_samples(dt, n - 1).expect_err("one sample too many");
    assert_eq!(
        e.to_string(),
        format!(
            "the built-in {LAP_DURATION} s lap at dt = {dt} s has {n} samples, more than \
             --max-samples = {}; raise --max-samples or use a larger dt",
            n - 1
        )
    );
    // A dt whose lap no memory holds is refused by its count, before anything is built.
    let e = check_lap_samples(1e-9, mca_cueing::recording::MAX_SAMPLES).expect_err("huge");
    assert!(matches!(e, CueingError::LapSamples { samples, .. } if samples == lap_len(1e-9)));
    assert!(lap_len(1e-9) > 80_000_000_000);
}
