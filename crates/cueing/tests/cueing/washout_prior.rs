//! The washout prior (`mca_cueing::prior`): λ = 0 is the MPC without the prior, bit for bit;
//! a huge λ reproduces the washout through the same closed loop (commands and sensations to
//! 1e-6) on drives where the QP's constraints let it; a middle λ lies between; configuration
//! errors are typed and name the field.

use mca_cueing::config::WashoutConfig;
use mca_cueing::runner::simulate_washout;
use mca_cueing::{Channel, Recording};
use mca_cueing::{ChannelDrive, CueingConfig, CueingError, Trajectory, simulate};

const DT: f64 = 0.01;

/// A library drive's longitudinal channel (library v2 drives have all nine columns).
fn read(path: &std::path::Path) -> ChannelDrive {
    mca_cueing::Recording::from_csv_path(path, DT)
        .and_then(|r| r.channel(mca_cueing::Channel::Longitudinal))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn drive(rel: &str) -> ChannelDrive {
    read(std::path::Path::new(&format!(
        "{}/../../{rel}",
        env!("CARGO_MANIFEST_DIR")
    )))
}

/// Largest absolute difference of commands and sensations between two runs.
fn max_diff(a: &Trajectory, b: &Trajectory) -> f64 {
    assert_eq!(a.t.len(), b.t.len());
    let pairs = [
        (&a.a_x_cmd, &b.a_x_cmd),
        (&a.w_pitch_cmd, &b.w_pitch_cmd),
        (&a.f_hat, &b.f_hat),
        (&a.w_hat, &b.w_hat),
    ];
    pairs
        .iter()
        .flat_map(|(x, y)| x.iter().zip(y.iter()).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

fn rmse(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt()
}

#[test]
fn lambda_zero_is_todays_mpc_bit_for_bit() {
    let base = CueingConfig::default();
    // λ = 0 with another washout: the prior is off, whatever its washout.
    let mut off = base.clone();
    off.washout_prior.washout.tilt.rate_max = 0.02;
    off.washout_prior.washout.translational.omega_n = 1.0;
    assert_eq!(off.washout_prior.lambda, 0.0);
    let scenario = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let a = simulate(&base.validate().unwrap(), &scenario)
        .unwrap()
        .trajectory;
    let b = simulate(&off.validate().unwrap(), &scenario)
        .unwrap()
        .trajectory;
    for (x, y) in [
        (&a.a_x_cmd, &b.a_x_cmd),
        (&a.w_pitch_cmd, &b.w_pitch_cmd),
        (&a.f_hat, &b.f_hat),
        (&a.w_hat, &b.w_hat),
        (&a.x, &b.x),
        (&a.theta, &b.theta),
    ] {
        assert!(
            x.iter()
                .zip(y.iter())
                .all(|(p, q)| p.to_bits() == q.to_bits()),
            "λ = 0 changed the run"
        );
    }
    // The default configuration's TOML does not mention the prior (old files load the same).
    assert!(!base.to_toml_string().contains("washout_prior"));
}

/// Drives of both libraries (and the built-in drive's first seconds) on which the washout's
/// commands stay inside the QP's constraints at every step, held tail included.
///
/// The MPC holds its input after the `Nc` moves (eq. 11); at the default `(570, 18)` a washout
/// surge acceleration still non-zero at `k + Nc − 1`, held for the remaining 5.5 s, leaves the
/// stroke bounds, and the QP bends its plan (docs/cueing.md §3c). At `np = 100` the tail is
/// 0.8 s and binds only on the emergency stops and the hardest launches.
const DEFAULT_HORIZON_DRIVES: [(&str, usize); 4] = [
    (
        "data/drives/train/hwfet_cruise_grade_joints.csv",
        usize::MAX,
    ),
    ("builtin", 200),
    ("data/drives/train/udds_stop_and_go.csv", 900),
    ("data/drives/validation/wltc_low_stop_and_go.csv", 1050),
];
const SHORT_HORIZON_DRIVES: [&str; 4] = [
    "data/drives/validation/wltc_low_stop_and_go.csv",
    "data/drives/validation/cmap4108468_real_hard_brake_hump.csv",
    "data/drives-v2/validation/wltc_low_urban_corners.csv",
    "data/drives-v2/train/udds_stop_and_go_rough.csv",
];

fn assert_limit(cfg: &CueingConfig, s: &ChannelDrive) {
    let v = cfg.validate().unwrap();
    let params = WashoutConfig::default().validate().unwrap();
    let mpc = simulate(&v, s).unwrap();
    let wo = simulate_washout(&v, &params, s).unwrap();
    let d = max_diff(&mpc.trajectory, &wo.trajectory);
    assert!(
        d < 1e-6,
        "{} at ({}, {}): λ = {:e} differs from the washout by {d:e}",
        s.name(),
        cfg.np,
        cfg.nc,
        cfg.washout_prior.lambda
    );
    assert_eq!(mpc.metrics.envelope_steps, wo.metrics.envelope_steps);
    assert_eq!(mpc.metrics.infeasible_steps, 0);
}

#[test]
fn huge_lambda_reproduces_the_washout_at_the_default_horizons() {
    let mut cfg = CueingConfig::default();
    cfg.washout_prior.lambda = 1e12;
    for (d, n) in DEFAULT_HORIZON_DRIVES {
        let s = if d == "builtin" {
            Recording::builtin(DT)
                .unwrap()
                .channel(Channel::Longitudinal)
                .unwrap()
        } else {
            drive(d)
        };
        assert_limit(&cfg, &s.truncated(n).unwrap());
    }
}

#[test]
fn huge_lambda_reproduces_the_washout_with_a_short_tail() {
    let mut cfg = CueingConfig {
        np: 100,
        ..CueingConfig::default()
    };
    cfg.washout_prior.lambda = 1e12;
    for d in SHORT_HORIZON_DRIVES {
        assert_limit(&cfg, &drive(d));
    }
}

/// Where the held tail binds, the limit is not the washout: the built-in drive at the default
/// horizons parts from it (the QP's stroke bounds), although it stays close in fidelity.
#[test]
fn where_the_tail_binds_the_limit_stays_near_the_washout() {
    let mut cfg = CueingConfig::default();
    cfg.washout_prior.lambda = 1e12;
    let v = cfg.validate().unwrap();
    let s = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let mpc = simulate(&v, &s).unwrap();
    let wo = simulate_washout(&v, &WashoutConfig::default().validate().unwrap(), &s).unwrap();
    assert!(max_diff(&mpc.trajectory, &wo.trajectory) > 1e-3);
    let (a, b) = (
        rmse(&mpc.trajectory.f_hat, &mpc.trajectory.f_hat_ref),
        rmse(&wo.trajectory.f_hat, &wo.trajectory.f_hat_ref),
    );
    assert!((a - b).abs() < 0.05 * b, "f̂ RMSE {a} vs the washout's {b}");
}

/// With the washout tail (`washout_prior.tail = "washout"`) the plan after the `Nc` moves is
/// the washout's own, so a huge λ reproduces the washout at the default horizons on the drives
/// where the held tail binds: the whole built-in drive (compare the test above), an emergency
/// stop on a rough road, and the lateral channel (tilt acceleration shared) of a rough drive
/// with lane changes. Where the washout's own plan leaves the stroke (a corner, where the
/// washout needs its safety envelope), the limit plans inside it instead and needs no envelope.
#[test]
fn huge_lambda_with_the_washout_tail_reproduces_the_washout_at_the_default_horizons() {
    use mca_cueing::config::{PriorTail, TiltAcceleration};
    use mca_cueing::sixdof::SixDofConfig;
    let mut cfg = CueingConfig::default();
    cfg.washout_prior.lambda = 1e12;
    cfg.washout_prior.tail = PriorTail::Washout;
    let builtin = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    assert_limit(&cfg, &builtin);
    assert_limit(
        &cfg,
        &drive("data/drives-v2/train/udds_emergency_stop_rough.csv")
            .truncated(1500)
            .unwrap(),
    );
    let lateral = |rel: &str, n: usize| {
        let path = format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"));
        Recording::from_csv_path(&path, DT)
            .unwrap()
            .channel(Channel::Lateral)
            .unwrap()
            .truncated(n)
            .unwrap()
    };
    let mut lat = SixDofConfig::default()[Channel::Lateral].clone();
    lat.washout_prior.lambda = 1e12;
    lat.washout_prior.tail = PriorTail::Washout;
    lat.tilt_acceleration = TiltAcceleration::Shared;
    let v = lat.validate().unwrap();
    let params = lat.washout_prior.washout.validate().unwrap();
    let both = |s: &ChannelDrive| {
        let mpc = simulate(&v, s).unwrap();
        let wo = simulate_washout(&v, &params, s).unwrap();
        assert_eq!(mpc.metrics.infeasible_steps, 0);
        (mpc, wo)
    };
    let (mpc, wo) = both(&lateral(
        "data/drives-v2/validation/cmap4108468_urban_lane_change_rough.csv",
        2000,
    ));
    let d = max_diff(&mpc.trajectory, &wo.trajectory);
    assert!(d < 1e-6, "lateral: {d:e}");
    let (mpc, wo) = both(&lateral(
        "data/drives-v2/validation/cmap4108468_rural_corners.csv",
        2500,
    ));
    assert!(
        wo.metrics.envelope_steps > 0,
        "the washout needs its envelope here"
    );
    assert_eq!(mpc.metrics.envelope_steps, 0);
}

/// The washout tail needs a prior (λ > 0) and is refused with the leg constraints, by name.
#[test]
fn washout_tail_configuration_errors_name_the_field() {
    use mca_cueing::config::PriorTail;
    use mca_cueing::sixdof::SixDofConfig;
    let mut cfg = CueingConfig::default();
    cfg.washout_prior.tail = PriorTail::Washout;
    assert!(invalid_field(&cfg).contains("washout_prior.tail"));
    let mut six = SixDofConfig::from_toml_str("limits = \"legs\"\n").unwrap();
    six[Channel::Lateral].washout_prior.lambda = 1.0;
    six[Channel::Lateral].washout_prior.tail = PriorTail::Washout;
    let e = six.validate().unwrap_err().to_string();
    assert!(e.contains("lateral.washout_prior.tail"), "{e}");
    // Written only when it is not the default, and read back.
    cfg.washout_prior.lambda = 2.0;
    let text = cfg.to_toml_string();
    assert!(text.contains("tail = \"washout\""), "{text}");
    assert_eq!(CueingConfig::from_toml_str(&text).unwrap(), cfg);
    cfg.washout_prior.tail = PriorTail::Held;
    assert!(!cfg.to_toml_string().contains("tail"));
}

#[test]
fn middle_lambdas_move_from_the_mpc_to_the_washout() {
    let s = drive("data/drives/validation/wltc_low_stop_and_go.csv");
    let base = CueingConfig::default().validate().unwrap();
    let wo = simulate_washout(&base, &WashoutConfig::default().validate().unwrap(), &s)
        .unwrap()
        .trajectory;
    let mpc = simulate(&base, &s).unwrap().trajectory;
    // Distance of the commands to the washout's: shrinking as λ grows.
    let dist =
        |t: &Trajectory| rmse(&t.a_x_cmd, &wo.a_x_cmd) + rmse(&t.w_pitch_cmd, &wo.w_pitch_cmd);
    let mut last = dist(&mpc);
    assert!(last > 1e-3, "the MPC already is the washout ({last})");
    let mut seen = Vec::new();
    for lambda in [1e-1, 1e1, 1e3, 1e5] {
        let mut cfg = CueingConfig::default();
        cfg.washout_prior.lambda = lambda;
        let t = simulate(&cfg.validate().unwrap(), &s).unwrap().trajectory;
        let d = dist(&t);
        seen.push((lambda, d));
        assert!(
            d <= last * (1.0 + 1e-9),
            "not monotone: {seen:?} (MPC {})",
            dist(&mpc)
        );
        last = d;
    }
    assert!(
        last < 0.1 * dist(&mpc),
        "λ = 1e5 still far from the washout: {seen:?}"
    );
}

fn invalid_field(cfg: &CueingConfig) -> String {
    match cfg.validate() {
        Err(CueingError::InvalidConfig { field, .. }) => field,
        other => panic!("expected InvalidConfig, got {other:?}"),
    }
}

#[test]
fn prior_configuration_errors_name_the_field() {
    for bad in [-1.0, f64::NAN, f64::INFINITY, 1e16] {
        let mut c = CueingConfig::default();
        c.washout_prior.lambda = bad;
        assert_eq!(invalid_field(&c), "washout_prior.lambda", "λ = {bad}");
    }
    let mut c = CueingConfig::default();
    c.washout_prior.washout.tilt.omega_n = -2.0;
    assert_eq!(invalid_field(&c), "washout_prior.washout.tilt.omega_n");
    // The washout's scaling must be the configuration's, once the prior is on.
    let mut c = CueingConfig::default();
    c.washout_prior.washout.scaling.translational = 0.3;
    assert!(
        c.validate().is_ok(),
        "λ = 0: the washout's scaling does not matter"
    );
    c.washout_prior.lambda = 1.0;
    assert_eq!(
        invalid_field(&c),
        "washout_prior.washout.scaling.translational"
    );
    // Its channel too (a channel default's prior washout is its own channel's).
    let mut c = mca_cueing::sixdof::channel_default(mca_cueing::Channel::Lateral);
    assert!(c.validate().is_ok());
    c.washout_prior.lambda = 1.0;
    c.washout_prior.washout.channel = mca_cueing::Channel::Longitudinal;
    assert_eq!(invalid_field(&c), "washout_prior.washout.channel");
    c.washout_prior.washout.channel = mca_cueing::Channel::Lateral;
    assert!(c.validate().is_ok());
    // TOML: unknown fields refused, the table round-trips.
    let e = CueingConfig::from_toml_str("[washout_prior]\nlamda = 1.0\n").unwrap_err();
    assert!(e.to_string().contains("lamda"), "{e}");
    let c = CueingConfig::from_toml_str("[washout_prior]\nlambda = 2.5\n").unwrap();
    assert_eq!(c.washout_prior.lambda, 2.5);
    let back = CueingConfig::from_toml_str(&c.to_toml_string()).unwrap();
    assert_eq!(back, c);
}

/// Not a check: prints, per library drive, how far λ = 1e12 is from the washout (run with
/// `--ignored --nocapture` to choose the drives of `LIMIT_DRIVES`).
#[test]
#[ignore]
fn survey_the_limit() {
    // PRIOR_CHANNEL=lateral: the 6-DoF default's lateral table on the 6-DoF drives (library v2).
    let channel = match std::env::var("PRIOR_CHANNEL").as_deref() {
        Ok("lateral") => Channel::Lateral,
        _ => Channel::Longitudinal,
    };
    let mut cfg = match channel {
        Channel::Lateral => mca_cueing::sixdof::SixDofConfig::default()[Channel::Lateral].clone(),
        _ => CueingConfig::default(),
    };
    cfg.washout_prior.lambda = std::env::var("PRIOR_LAMBDA").map_or(1e12, |v| v.parse().unwrap());
    cfg.np = std::env::var("PRIOR_NP").map_or(cfg.np, |v| v.parse().unwrap());
    if std::env::var("PRIOR_TAIL").is_ok_and(|v| v == "washout") {
        cfg.washout_prior.tail = mca_cueing::config::PriorTail::Washout;
    }
    if std::env::var("PRIOR_SHARED").is_ok() {
        cfg.tilt_acceleration = mca_cueing::config::TiltAcceleration::Shared;
    }
    let v = cfg.validate().unwrap();
    let params = cfg.washout_prior.washout.validate().unwrap();
    let root = format!("{}/../..", env!("CARGO_MANIFEST_DIR"));
    let mut paths = vec![];
    let dirs: &[&str] = match channel {
        Channel::Lateral => &["data/drives-v2/train", "data/drives-v2/validation"],
        _ => &[
            "data/drives/train",
            "data/drives/validation",
            "data/drives-v2/train",
            "data/drives-v2/validation",
        ],
    };
    for dir in dirs {
        let mut v: Vec<_> = std::fs::read_dir(format!("{root}/{dir}"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "csv"))
            .collect();
        v.sort();
        paths.extend(v);
    }
    let mut scenarios = vec![];
    if channel == Channel::Longitudinal {
        scenarios.push(
            Recording::builtin(DT)
                .unwrap()
                .channel(Channel::Longitudinal)
                .unwrap(),
        );
        scenarios.extend(paths.iter().map(|p| read(p)));
    } else {
        scenarios.extend(paths.iter().map(|p| {
            Recording::from_csv_path(p, DT)
                .and_then(|r| r.channel(channel))
                .unwrap()
        }));
    }
    for s in &scenarios {
        let mpc = simulate(&v, s).unwrap();
        let wo = simulate_washout(&v, &params, s).unwrap();
        let t = &mpc.trajectory;
        let w = &wo.trajectory;
        let first = (0..t.t.len()).find(|&k| {
            (t.a_x_cmd[k] - w.a_x_cmd[k]).abs() + (t.w_pitch_cmd[k] - w.w_pitch_cmd[k]).abs() > 1e-6
        });
        println!(
            "{:40} max diff {:.3e}  first step off {:?}  infeasible {}  envelope {} (washout {})  f̂ RMSE {:.6} vs washout {:.6}",
            s.name(),
            max_diff(t, w),
            first,
            mpc.metrics.infeasible_steps,
            mpc.metrics.envelope_steps,
            wo.metrics.envelope_steps,
            rmse(&t.f_hat, &t.f_hat_ref),
            rmse(&w.f_hat, &w.f_hat_ref),
        );
    }
}

/// A 6-DoF channel table that only sets `lambda` pulls towards its own channel's washout (the
/// default prior's washout follows the channel); naming another channel is refused by name.
#[test]
fn six_dof_channel_prior_uses_its_channels_washout() {
    use mca_cueing::{Channel, sixdof::SixDofConfig};
    let six = SixDofConfig::from_toml_str("[lateral.washout_prior]\nlambda = 1.0\n").unwrap();
    assert_eq!(
        six[Channel::Lateral].washout_prior.washout.channel,
        Channel::Lateral
    );
    assert_eq!(
        six[Channel::Yaw].washout_prior.washout.channel,
        Channel::Yaw
    );
    six.validate().unwrap();
    // Off (λ = 0), the default prior is not written, on any channel; on (the lateral default),
    // it is, with its channel.
    let d = SixDofConfig::default();
    for c in Channel::ALL {
        let text = d.get(c).to_toml_string();
        assert_eq!(
            text.contains("washout_prior"),
            d.get(c).washout_prior.lambda > 0.0,
            "{c}"
        );
    }
    assert!(d[mca_cueing::Channel::Lateral].washout_prior.lambda > 0.0);
    assert_eq!(
        d[mca_cueing::Channel::Lateral]
            .washout_prior
            .washout
            .channel,
        Channel::Lateral
    );
    let bad = SixDofConfig::from_toml_str(
        "[lateral.washout_prior]\nlambda = 1.0\n[lateral.washout_prior.washout]\nchannel = \"yaw\"\n",
    )
    .unwrap();
    match bad.validate() {
        Err(CueingError::InvalidConfig { field, .. }) => {
            assert_eq!(field, "lateral.washout_prior.washout.channel")
        }
        other => panic!("expected the channel refused, got {other:?}"),
    }
}

/// The tilt split's inputs must share the pitch-acceleration limit for the limit to be the
/// washout: on a rough road the washout changes its roll rate faster than either half of the
/// limit allows one input (`tilt_acceleration = "split"` then parts from it within a few samples),
/// while with `"shared"` the QP's only bound is the platform's, on the sum, and a huge λ
/// reproduces the washout (the lateral channel of a rough validation drive, at a short tail so
/// that the stroke bounds do not bind).
#[test]
fn shared_tilt_acceleration_lets_the_limit_follow_the_washout_on_a_rough_road() {
    use mca_cueing::config::TiltAcceleration;
    use mca_cueing::{Channel, Recording, sixdof::SixDofConfig};
    let path = format!(
        "{}/../../data/drives-v2/validation/cmap4108468_rough_slow.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let s = Recording::from_csv_path(&path, DT)
        .unwrap()
        .channel(Channel::Lateral)
        .unwrap()
        .truncated(600)
        .unwrap();
    let mut cfg = SixDofConfig::default()[Channel::Lateral].clone();
    (cfg.np, cfg.nc) = (100, 50);
    cfg.washout_prior.lambda = 1e12;
    let params = cfg.washout_prior.washout.validate().unwrap();
    let run = |t: TiltAcceleration| {
        let c = CueingConfig {
            tilt_acceleration: t,
            ..cfg.clone()
        };
        let v = c.validate().unwrap();
        let mpc = simulate(&v, &s).unwrap();
        let wo = simulate_washout(&v, &params, &s).unwrap();
        assert_eq!(mpc.metrics.infeasible_steps, 0);
        max_diff(&mpc.trajectory, &wo.trajectory)
    };
    let shared = run(TiltAcceleration::Shared);
    assert!(shared < 1e-6, "shared: {shared:e}");
    let split = run(TiltAcceleration::Split);
    assert!(split > 1e-3, "split: {split:e}");
}

/// `tilt_acceleration = "shared"` needs the tilt split; refused by name without it.
#[test]
fn shared_tilt_acceleration_needs_the_tilt_split() {
    let mut cfg = CueingConfig::paper();
    cfg.tilt_acceleration = mca_cueing::config::TiltAcceleration::Shared;
    assert_eq!(invalid_field(&cfg), "tilt_acceleration");
    let text = "tilt_acceleration = \"shared\"\n";
    let c = CueingConfig::from_toml_str(text).unwrap();
    assert_eq!(
        c.tilt_acceleration,
        mca_cueing::config::TiltAcceleration::Shared
    );
    c.validate().unwrap();
    // The default is not written (configurations written before the option stay as they were).
    assert!(
        !CueingConfig::default()
            .to_toml_string()
            .contains("tilt_acceleration")
    );
    assert!(
        c.to_toml_string()
            .contains("tilt_acceleration = \"shared\"")
    );
}

/// The washout tail's prediction against a second computation, after some steps of a drive:
/// its response `y^tail` against the step responses of the condensed problem (`Σ_j S_{i−j}
/// Δo_j`, `o_j = u^wo_j − u^wo_{Nc−1}` for `j ≥ Nc`), the bound shift (`−y^tail` on the
/// constrained outputs), and the targets: beyond the prior's own `ū`, they must carry the
/// gradient `2GᵀQy^tail` with the dense `G` (`−2Tᵀ(S + λS_p)E = 2GᵀQy`).
#[test]
fn washout_tail_matches_the_dense_prediction() {
    use mca_cueing::config::PriorTail;
    use mca_cueing::{CueingAlgorithm, MpcCueing};
    for tilt_split in [false, true] {
        let mut cfg = CueingConfig {
            np: 60,
            nc: 7,
            ..CueingConfig::default()
        };
        cfg.washout_prior.lambda = 3.0;
        cfg.washout_prior.tail = PriorTail::Washout;
        cfg.limits.tilt_rate_max = if tilt_split { Some(0.05) } else { None };
        let v = cfg.validate().unwrap();
        let mut mpc = MpcCueing::new(&v).unwrap();
        let s = drive("data/drives-v2/train/udds_emergency_stop_rough.csv");
        for smp in s.samples().take(700) {
            mpc.step(&smp).unwrap();
        }
        let p = mpc.condensed().clone();
        let prior = mpc.prior().unwrap();
        let (nu, ny, np, nc) = (p.nu(), p.ny(), p.np(), p.nc());
        let wo = prior.washout_inputs();
        assert_eq!(wo.len(), (np + 1) * nu);
        let o = |j: usize, i: usize| {
            if j < nc {
                0.0
            } else {
                wo[j * nu + i] - wo[(nc - 1) * nu + i]
            }
        };
        // y(k+i) = Σ_{j ≤ i} S_{i−j} Δo_j.
        let mut dense = vec![0.0; np * ny];
        for i in 1..=np {
            for j in nc..=i {
                let sr = p.step_response(i - j).unwrap();
                for c in 0..ny {
                    for b in 0..nu {
                        let d = o(j, b) - if j > 0 { o(j - 1, b) } else { 0.0 };
                        dense[(i - 1) * ny + c] += sr[c * nu + b] * d;
                    }
                }
            }
        }
        let y = prior.tail_response().unwrap();
        let scale = dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 1e-4, "the drive moves the tail ({scale:e})");
        for (a, b) in y.iter().zip(&dense) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + scale), "{a} vs {b}");
        }
        let yc = &p.layout().y_channels;
        let shift = prior.output_shift().unwrap();
        for i in 0..np {
            for (c, &ch) in yc.iter().enumerate() {
                assert_eq!(shift[i * yc.len() + c], -y[i * ny + ch]);
            }
        }
        // The targets beyond the prior's own ū = (1 − s/s̃)·u^wo carry 2GᵀQy.
        let w = cfg.weights;
        let own = if tilt_split {
            vec![w.acceleration, w.w_tilt, w.rotation_rate]
        } else {
            vec![w.acceleration, w.rotation_rate]
        };
        let raised = &p.weights().s;
        let extra: Vec<f64> = (0..nc * nu)
            .map(|k| prior.targets()[k] - (1.0 - own[k % nu] / raised[k % nu]) * wo[k])
            .collect();
        let mut grad = vec![0.0; nc * nu];
        p.add_input_target(&extra, &mut grad).unwrap();
        let g = p.prediction_matrix();
        let q = &p.weights().q;
        for (col, a) in grad.iter().enumerate() {
            let b: f64 = (0..np * ny).map(|r| g[(r, col)] * q[r % ny] * y[r]).sum();
            assert!(
                (a - 2.0 * b).abs() <= 1e-7 * (1.0 + b.abs()),
                "{a} vs {}",
                2.0 * b
            );
        }
    }
}
