//! The presets (`crates/cueing/presets/*.toml`, loaded with `include_str!`): each parses, gives
//! every field, validates, and equals its source — the paper's and the 6-DoF preset what the
//! code built before they were data (the Rust literals of `CueingConfig::paper` and
//! `sixdof::channel_default`, copied below once, at the time of the move; the 6-DoF longitudinal
//! and vertical tables since then the tunings' docs/tuning/v2/longitudinal-wm-seed6.toml and
//! vertical.toml), the longitudinal
//! default the tuning's `best.toml` it was adopted from (docs/tuning/v2/longitudinal-only-2-seed7.toml;
//! the default before it, the v1 literals below, is docs/tuning/v1/default-v1.toml) — to 3e-12
//! relative where a value on a search bound was written as the bound (the tuning left them up to
//! 2.3e-12 inside their bounds). The longitudinal default is the only configuration behind
//! `CueingConfig::default()`: the 6-DoF channels and the washout's platform do not read it.

use mca_cueing::Recording;
use mca_cueing::config::SIX_DOF_PRESET;
use mca_cueing::config::WashoutPriorConfig;
use mca_cueing::config::{DEFAULT_PRESET, PAPER_PRESET};
use mca_cueing::sixdof::{MIDSIZE_BOX, MIDSIZE_RATES, SixDofConfig};
use mca_cueing::{
    Channel, CueingConfig, Limits, PlatformConfig, ReferenceMode, Scaling, SolverKind,
    VestibularConfig, Weights, simulate,
};
use std::path::PathBuf;

/// `CueingConfig::default()` before the presets and before library v2 (its Rust literals; the
/// base of the old paper and 6-DoF literals, and docs/tuning/v1/default-v1.toml).
fn old_default() -> CueingConfig {
    CueingConfig {
        channel: Channel::Longitudinal,
        dt: 0.01,
        np: 570,
        nc: 18,
        reference: ReferenceMode::DecayNext,
        decay_tau: 77.64138162713488,
        decay_tau_w: Some(0.0020000000000005035),
        rotation_target_tau: Some(0.020000000000003643),
        excess_above: Some(0.5396611308954321),
        excess_tau: 0.31850510319659514,
        transient_hz: None,
        tilt_acceleration: Default::default(),
        solver: SolverKind::Native,
        scaling: Scaling::default(),
        vestibular: VestibularConfig::default(),
        limits: Limits {
            tilt_rate_max: Some(0.03854718258692448),
            plan_margin: 1e-3,
            ..Limits::paper()
        },
        weights: Weights {
            f_hat: 0.040351908592122586,
            w_hat: 1.8430791003878115,
            translation: 0.003162277660170507,
            velocity: 0.12291746399397917,
            rotation: 0.03490157272482915,
            acceleration: 1e-3,
            rotation_rate: 0.010000000000003804,
            d_acceleration: 1e-2,
            d_rotation_rate: 99.99999999993078,
            slack: 1e6,
            w_tilt: 0.9622998037608805,
            dw_tilt: 1.5499309506485885,
            w_rot: 999999.9999988241,
        },
        plausible: mca_cueing::Plausibility::default(),
        washout_prior: WashoutPriorConfig::default(),
    }
}

/// `CueingConfig::paper()` before the presets.
fn old_paper() -> CueingConfig {
    CueingConfig {
        reference: ReferenceMode::Constant,
        decay_tau: 1.0,
        decay_tau_w: None,
        rotation_target_tau: None,
        excess_above: None,
        excess_tau: 0.5,
        limits: Limits::paper(),
        weights: Weights {
            f_hat: 1.0,
            w_hat: 10.0,
            translation: 1.0,
            velocity: 0.1,
            rotation: 0.1,
            acceleration: 1e-3,
            rotation_rate: 300.0,
            d_acceleration: 1e-2,
            d_rotation_rate: 1.0,
            slack: 1e6,
            w_tilt: 0.0,
            dw_tilt: 1.0,
            w_rot: 0.0,
        },
        ..old_default()
    }
}

/// `sixdof::channel_default` before the presets: the old longitudinal default with the
/// channel's limits and its tuned controller (`sixdof::tuned_channel`), for the channels not
/// re-tuned since.
fn old_channel_default(channel: Channel) -> CueingConfig {
    let base = old_default();
    let (t, r) = channel.hexapod_axes();
    let mut limits = base.limits;
    let (rate, acc) = MIDSIZE_RATES;
    if let Some(t) = t {
        limits.translation_max = MIDSIZE_BOX[t.index()];
        limits.velocity_max = rate[t.index()];
        limits.acceleration_max = acc[t.index()];
    }
    if let Some(r) = r {
        limits.rotation_max = MIDSIZE_BOX[r.index()];
        limits.rotation_rate_max = rate[r.index()];
        limits.rotation_acceleration_max = acc[r.index()];
    }
    if !channel.has_tilt() {
        limits.tilt_rate_max = None;
    }
    let mut cfg = CueingConfig {
        channel,
        limits,
        rotation_target_tau: None,
        excess_above: None,
        reference: ReferenceMode::DecayNext,
        ..base
    };
    let w = &mut cfg.weights;
    match channel {
        // Re-tuned since the move (as the vertical table): compared with its tuning file.
        Channel::Longitudinal => unreachable!("the longitudinal table is its tuning file"),
        Channel::Lateral => {
            cfg.decay_tau = 1.906978484780401;
            cfg.decay_tau_w = Some(0.22449165289339038);
            cfg.limits.tilt_rate_max = Some(0.05);
            w.f_hat = 0.13243901205584108;
            w.w_hat = 4.835308112138647;
            w.translation = 1.1407671062555214;
            w.velocity = 0.022335559081309478;
            w.rotation = 0.45869911225870713;
            w.rotation_rate = 68.86863476124711;
            w.d_rotation_rate = 0.4567294751686804;
            w.w_tilt = 2.044559815324535;
            w.dw_tilt = 0.0160859310903911;
            w.w_rot = 9.434165622541126;
            cfg.washout_prior.lambda = 7719934.134842375;
        }
        Channel::Vertical => unreachable!("the vertical table is its tuning file"),
        Channel::Yaw => {
            cfg.decay_tau = 5.761693334964489;
            cfg.decay_tau_w = Some(0.17300371970851983);
            w.w_hat = 16.971999609711432;
            w.rotation = 0.001000000000000998;
            w.rotation_rate = 0.010000000000022538;
            w.d_rotation_rate = 5.616343169277313;
        }
    }
    cfg.washout_prior.washout.channel = channel;
    if !channel.has_tilt() {
        let w = &mut cfg.weights;
        (w.w_tilt, w.dw_tilt, w.w_rot) =
            (0.8636882209458739, 0.06215303127178859, 12064.17443731975);
    }
    cfg
}

/// Every number of `a` and `b` (as TOML values) equal to a relative `tol`, every other value
/// equal; the paths of the numbers that are not bit-identical are pushed to `moved` (each
/// table's keys in alphabetical order: a `toml::Table` keeps the fields' order).
fn compare(a: &toml::Value, b: &toml::Value, tol: f64, path: &str, moved: &mut Vec<String>) {
    use toml::Value as V;
    match (a, b) {
        (V::Table(x), V::Table(y)) => {
            let (mut kx, mut ky): (Vec<_>, Vec<_>) = (x.keys().collect(), y.keys().collect());
            kx.sort();
            ky.sort();
            assert_eq!(kx, ky, "{path}: the same fields");
            for k in kx {
                compare(&x[k], &y[k], tol, &format!("{path}.{k}"), moved);
            }
        }
        (V::Float(x), V::Float(y)) => {
            assert!(
                (x - y).abs() <= tol * x.abs().max(y.abs()),
                "{path}: {x} vs {y}"
            );
            if x != y {
                moved.push(path.trim_start_matches('.').to_string());
            }
        }
        (x, y) => assert_eq!(x, y, "{path}"),
    }
}

fn value(c: &impl serde::Serialize) -> toml::Value {
    toml::Value::try_from(c).unwrap()
}

/// The fields a preset's text gives, as dotted paths.
fn keys(v: &toml::Value, path: &str, out: &mut Vec<String>) {
    if let toml::Value::Table(t) = v {
        for (k, v) in t {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            out.push(p.clone());
            keys(v, &p, out);
        }
    }
}

/// Every field that the configuration writes is in the preset's text (so reading the preset
/// never falls back on a default: a 6-DoF table is complete on its own).
fn assert_complete(text: &str, cfg: &CueingConfig, table: Option<&str>) {
    let root: toml::Value = toml::from_str(text).unwrap();
    let given = match table {
        Some(t) => root.get(t).unwrap().clone(),
        None => root,
    };
    let (mut want, mut have) = (Vec::new(), Vec::new());
    keys(&value(cfg), "", &mut want);
    keys(&given, "", &mut have);
    for k in want {
        assert!(
            have.contains(&k),
            "{table:?}: the preset does not give `{k}`"
        );
    }
}

#[test]
fn the_presets_are_complete_and_valid() {
    assert_complete(DEFAULT_PRESET, &CueingConfig::default(), None);
    assert_complete(PAPER_PRESET, &CueingConfig::paper(), None);
    let six = SixDofConfig::default();
    for c in Channel::ALL {
        assert_complete(SIX_DOF_PRESET, six.get(c), Some(c.name()));
    }
    CueingConfig::default().validate().unwrap();
    CueingConfig::paper().validate().unwrap();
    six.validate().unwrap();
    // The 6-DoF preset reads back as itself through the user path (merge onto the preset).
    assert_eq!(SixDofConfig::from_toml_str(SIX_DOF_PRESET).unwrap(), six);
    assert_eq!(SixDofConfig::from_toml_str("").unwrap(), six);
    // An empty file is the longitudinal default.
    assert_eq!(
        CueingConfig::from_toml_str("").unwrap(),
        CueingConfig::default()
    );
}

/// How far the tuning left a value inside the search bound it was rounded to (relative; the
/// largest is the 6-DoF longitudinal `weights.velocity`, 0.0010000000000029675).
const TOL: f64 = 3e-12;

#[test]
fn the_presets_are_the_old_literals() {
    let mut moved = Vec::new();
    let tuned =
        CueingConfig::from_toml_path(repo().join("docs/tuning/v2/longitudinal-only-2-seed7.toml"))
            .unwrap();
    compare(
        &value(&CueingConfig::default()),
        &value(&tuned),
        TOL,
        "",
        &mut moved,
    );
    // Exactly the values on a search bound were rounded (to the bound).
    assert_eq!(
        moved,
        [
            "decay_tau_w",
            "rotation_target_tau",
            "weights.d_rotation_rate"
        ]
    );
    // The default before library v2, kept as a file, is the v1 literals.
    let mut moved = Vec::new();
    let v1 = CueingConfig::from_toml_path(repo().join("docs/tuning/v1/default-v1.toml")).unwrap();
    compare(&value(&v1), &value(&old_default()), TOL, "", &mut moved);
    assert_eq!(
        moved,
        [
            "decay_tau_w",
            "rotation_target_tau",
            "weights.d_rotation_rate",
            "weights.rotation_rate",
        ]
    );
    assert_eq!(CueingConfig::paper(), old_paper());
    assert_eq!(Weights::paper(), old_paper().weights);
    assert_eq!(Weights::default(), CueingConfig::default().weights);
    assert_eq!(Limits::default(), CueingConfig::default().limits);
    // The 6-DoF preset: the longitudinal table the tuning's `best.toml` it was adopted from,
    // the other channels the literals.
    let six = SixDofConfig::default();
    let mut moved = Vec::new();
    let tuned =
        SixDofConfig::from_toml_path(repo().join("docs/tuning/v2/longitudinal-wm-seed6.toml"))
            .unwrap();
    let vertical =
        SixDofConfig::from_toml_path(repo().join("docs/tuning/v2/vertical.toml")).unwrap();
    for c in Channel::ALL {
        let want = match c {
            Channel::Longitudinal => tuned.get(c).clone(),
            Channel::Vertical => vertical.get(c).clone(),
            _ => old_channel_default(c),
        };
        compare(&value(six.get(c)), &value(&want), TOL, c.name(), &mut moved);
    }
    assert_eq!(
        moved,
        [
            "longitudinal.weights.velocity",
            "longitudinal.weights.w_hat",
            "longitudinal.weights.w_tilt",
            "vertical.decay_tau",
            "vertical.weights.translation",
            "vertical.weights.velocity",
            "yaw.weights.rotation",
            "yaw.weights.rotation_rate"
        ]
    );
}

/// The platform of the longitudinal presets is `PlatformConfig::longitudinal()` (but the two
/// MPC options of the `[limits]` table), the washout's closed loop.
#[test]
fn the_longitudinal_presets_share_the_longitudinal_platform() {
    let mpc_free = |c: &CueingConfig| {
        let mut p = c.platform();
        p.limits.tilt_rate_max = None;
        p.limits.plan_margin = 0.0;
        p
    };
    assert_eq!(
        mpc_free(&CueingConfig::default()),
        PlatformConfig::longitudinal()
    );
    assert_eq!(
        mpc_free(&CueingConfig::paper()),
        PlatformConfig::longitudinal()
    );
    assert_eq!(
        CueingConfig::paper().platform(),
        PlatformConfig::longitudinal()
    );
    // Parts and back.
    let d = CueingConfig::default();
    let (p, m) = d.clone().into_parts();
    assert_eq!(CueingConfig::from_parts(p, m), d);
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn configs() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../configs")
}

/// The files users pick in configs/ are the presets (links to them) or load and validate.
#[test]
fn the_shipped_files_load() {
    let d = CueingConfig::from_toml_path(configs().join("default.toml")).unwrap();
    assert_eq!(d, CueingConfig::default());
    let p = CueingConfig::from_toml_path(configs().join("paper.toml")).unwrap();
    assert_eq!(p, CueingConfig::paper());
    let s = SixDofConfig::from_toml_path(configs().join("six-dof.toml")).unwrap();
    assert_eq!(s, SixDofConfig::default());
    for f in ["fidelity-beyond.toml", "preview-tuned.toml"] {
        CueingConfig::from_toml_path(configs().join(f))
            .unwrap()
            .validate()
            .unwrap();
    }
}

/// The intermediate files of the longitudinal default's tuning chain (docs/tuning/v1/) still
/// load and validate.
#[test]
fn the_tuning_chain_files_load() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/tuning/v1");
    for f in [
        "fidelity-start.toml",
        "fidelity-stage2.toml",
        "fidelity-stage5-start.toml",
        "fidelity-stage5a.toml",
        "preview-start.toml",
    ] {
        CueingConfig::from_toml_path(dir.join(f))
            .unwrap()
            .validate()
            .unwrap();
    }
}

#[test]
fn the_default_is_causal_with_the_tilt_split_and_the_paper_is_not() {
    let d = CueingConfig::default();
    assert_eq!(d.reference, ReferenceMode::DecayNext);
    // Below the 3.6 °/s pitch-rate threshold.
    assert!(d.limits.tilt_rate_max.unwrap() < 3.6_f64.to_radians());
    assert!(d.excess_above.is_some() && d.rotation_target_tau.is_some());
    let p = CueingConfig::paper();
    assert_eq!(p.reference, ReferenceMode::Constant);
    assert_eq!(p.limits.tilt_rate_max, None);
    assert_eq!((p.excess_above, p.rotation_target_tau), (None, None));
    assert_eq!((d.np, d.nc, d.dt), (p.np, p.nc, p.dt));
}

#[test]
fn the_default_runs_the_builtin_drive_safely() {
    let cfg = CueingConfig::default().validate().unwrap();
    let sim = simulate(
        &cfg,
        &Recording::builtin(cfg.dt())
            .unwrap()
            .channel(Channel::Longitudinal)
            .unwrap(),
    )
    .unwrap();
    let m = &sim.metrics;
    assert_eq!(m.workspace_violations, 0);
    assert_eq!(m.infeasible_steps, 0);
    assert_eq!(m.envelope_steps, 0);
    assert_eq!(m.hexapod.as_ref().unwrap().violations, 0);
    assert!(m.peak_w_pitch <= cfg.limits().rotation_rate_max + 1e-9);
}
