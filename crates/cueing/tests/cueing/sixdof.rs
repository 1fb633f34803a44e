//! The 6-DoF path: the longitudinal channel through it is the longitudinal
//! controller, the lateral channel is its analogue, mirrored input gives mirrored commands, and
//! whatever comes in, no leg leaves its stroke and no axis its limit.

use mca_cueing::channel::Channel;
use mca_cueing::sixdof::{self, MIDSIZE_BOX, SixDofConfig, derive_box};
use mca_cueing::{CueingAlgorithm, CueingConfig, Metrics, MotionSample, MpcCueing, Recording};

const DT: f64 = 0.01;

/// A 6-DoF drive made from the built-in longitudinal one plus corners, a lane change and bumps.
fn synthetic(n: usize) -> Recording {
    let long = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let n = n.min(long.len());
    let t: Vec<f64> = (0..n).map(|k| k as f64 * DT).collect();
    let a_y: Vec<f64> = t
        .iter()
        .map(|&t| 4.0 * (0.4 * t).sin() + 1.5 * (1.7 * t).sin())
        .collect();
    let w_roll: Vec<f64> = t.iter().map(|&t| -0.02 * (0.4 * t).cos()).collect();
    let phi: Vec<f64> = t.iter().map(|&t| -0.05 * (0.4 * t).sin()).collect();
    let w_yaw: Vec<f64> = t.iter().map(|&t| 0.2 * (0.4 * t).sin()).collect();
    let a_z: Vec<f64> = t
        .iter()
        .map(|&t| {
            let b = (t - 6.0) / 0.15;
            -3.0 * (-b * b).exp() * (8.0 * t).sin()
        })
        .collect();
    Recording::from_columns(
        "synthetic",
        DT,
        0.0,
        [long.a()[..n].to_vec(), a_y, a_z],
        [w_roll, long.w()[..n].to_vec(), w_yaw],
        [Some(phi), Some(long.tilt().unwrap()[..n].to_vec()), None],
    )
    .unwrap()
}

fn quick() -> SixDofConfig {
    SixDofConfig::default().with_horizons(100, 4)
}

#[test]
fn the_default_box_is_derived_and_certified() {
    let b = derive_box(&mca_hexapod::Geometry::midsize(), sixdof::STROKE_MARGIN).unwrap();
    for k in 0..6 {
        assert!(
            MIDSIZE_BOX[k] <= b[k] && b[k] < MIDSIZE_BOX[k] * 1.01 + 1e-4,
            "{k}: {b:?}"
        );
    }
    // The box is the tuned shape scaled by one factor below 1 (the shape itself is not
    // certified on the midsize hexapod), to the 4-decimal rounding.
    let shape: [f64; 6] = std::array::from_fn(|i| sixdof::BOX_SHAPE[i] * sixdof::LEGS_AXES[i]);
    let s = MIDSIZE_BOX[0] / shape[0];
    assert!((0.9..1.0).contains(&s), "{s}");
    for k in 0..6 {
        assert!(
            (MIDSIZE_BOX[k] - s * shape[k]).abs() < 1.5e-4,
            "{k}: {MIDSIZE_BOX:?}"
        );
    }
    // The paper's study keeps Table I: the longitudinal-only default is not the 6-DoF box.
    let table_i = CueingConfig::default().limits;
    assert_eq!(
        (table_i.translation_max, table_i.rotation_max),
        (0.15, 0.1047)
    );
    SixDofConfig::default().validate().unwrap();
    // A box a little larger than the derived one is refused, naming the limits.
    let mut cfg = SixDofConfig::default();
    cfg[Channel::Lateral].limits.translation_max = 0.15;
    cfg[Channel::Lateral].limits.rotation_max = 0.1047;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("limits") && e.contains("certified"), "{e}");
}

#[test]
fn a_longitudinal_recording_gives_todays_trajectory() {
    let rec = Recording::builtin(DT).unwrap().truncated(1500).unwrap();
    let long = rec.channel(Channel::Longitudinal).unwrap();
    let cfg = quick().validate().unwrap();
    let lc = cfg.channel(Channel::Longitudinal).clone();
    let today = mca_cueing::simulate(&lc, &long).unwrap().trajectory;
    let run = sixdof::simulate(&cfg, &rec).unwrap();
    let six = run.trajectory(Channel::Longitudinal);
    assert_eq!(six.len(), today.len());
    let cols = |t: &mca_cueing::Trajectory| {
        vec![
            t.a_x_cmd.clone(),
            t.w_pitch_cmd.clone(),
            t.f_hat_ref.clone(),
            t.w_hat_ref.clone(),
            t.f_hat.clone(),
            t.w_hat.clone(),
            t.x.clone(),
            t.v.clone(),
            t.theta.clone(),
        ]
    };
    for (i, (a, b)) in cols(six).iter().zip(cols(&today)).enumerate() {
        for k in 0..a.len() {
            assert!(
                (a[k] - b[k]).abs() <= 1e-9,
                "column {i} row {k}: {} vs {}",
                a[k],
                b[k]
            );
        }
    }
    // The other channels had nothing to do.
    for c in [Channel::Lateral, Channel::Vertical, Channel::Yaw] {
        let t = run.trajectory(c);
        assert!(
            t.a_x_cmd
                .iter()
                .chain(&t.w_pitch_cmd)
                .all(|v| v.abs() < 1e-12)
        );
    }
    // The pose is the longitudinal plant's (x, θ) one step later.
    for k in 1..run.pose.len() {
        assert!((run.pose[k][0] - today.x[k]).abs() < 1e-12);
        assert!((run.pose[k][4] - today.theta[k]).abs() < 1e-12);
    }
    // One leg check on the same rows: the legs of the pose at `t_k` (row 0 neutral) span what
    // the one-channel run's hexapod check (the midsize geometry, the platform's too) found at
    // its rows `t_0 .. t_{N-1}`; the platform also checked the pose after the last step.
    let h = today.hexapod.as_ref().unwrap();
    let span = |rows: &[[f64; 6]]| {
        rows.iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &l| {
                (lo.min(l), hi.max(l))
            })
    };
    let (lo, hi) = span(&run.legs);
    assert!((lo - h.min_leg).abs() < 1e-12 && (hi - h.max_leg).abs() < 1e-12);
    let (lo, hi) = span(&run.legs[1..]);
    assert!(run.leg_range.0 <= lo && run.leg_range.1 >= hi);
    assert_eq!((run.leg_violations, h.violations), (0, 0));
}

#[test]
fn sway_and_roll_are_the_analogue_of_surge_and_pitch() {
    // With the longitudinal controller's settings (Table I, the same paper models on every
    // axis), the lateral channel fed a_y = a_x, φ = −θ, ω_φ = −ω_θ commands a_y = a_x and
    // ω_φ = −ω_θ.
    let long = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(1200)
        .unwrap();
    let mut base = CueingConfig {
        np: 100,
        nc: 4,
        ..CueingConfig::default()
    };
    // Rates that the legs allow on the sway/roll axes as well (Table I's positions there are
    // certified only with slower rates).
    (base.limits.velocity_max, base.limits.rotation_rate_max) = (0.5, 0.5);
    let lat_cfg = CueingConfig {
        channel: Channel::Lateral,
        ..base.clone()
    };
    let mut lon = MpcCueing::new(&base.validate().unwrap()).unwrap();
    let mut lat = MpcCueing::new(&lat_cfg.validate().unwrap()).unwrap();
    for s in long.samples() {
        let m = MotionSample {
            t: s.t,
            a: [0.0, s.a, 0.0],
            w: [-s.w, 0.0, 0.0],
            att: [-s.tilt.unwrap(), 0.0, 0.0],
            att_known: [true, false, false],
        };
        let a = lon.step(&s).unwrap();
        let b = lat.step(&Channel::Lateral.project(&m)).unwrap();
        let mut cmd = mca_cueing::MotionCommand::default();
        Channel::Lateral.write_command(&b, &mut cmd);
        assert!((cmd.a[1] - a.a_x).abs() < 1e-12, "t = {}", s.t);
        assert!((cmd.w[0] + a.w_pitch).abs() < 1e-12, "t = {}", s.t);
    }
}

#[test]
fn a_mirrored_recording_gives_mirrored_commands() {
    let drive = synthetic(2500);
    let cfg = quick().validate().unwrap();
    let mut a = sixdof::mpc(&cfg).unwrap();
    let mut b = sixdof::mpc(&cfg).unwrap();
    let mut worst = 0.0f64;
    for s in drive.samples() {
        let u = a.step(&s).unwrap();
        let m = b.step(&s.mirrored_y()).unwrap().mirrored_y();
        for i in 0..3 {
            worst = worst
                .max((u.a[i] - m.a[i]).abs())
                .max((u.w[i] - m.w[i]).abs());
        }
        let (p, q) = (a.last().pose, b.last().pose);
        for (i, sign) in [1.0, -1.0, 1.0, -1.0, 1.0, -1.0].iter().enumerate() {
            assert!((p[i] - sign * q[i]).abs() < 1e-9, "pose {i} at t = {}", s.t);
        }
    }
    assert!(worst < 1e-9, "largest mirror mismatch {worst}");
    // And the lateral channel did move.
    let run = sixdof::simulate(&cfg, &drive).unwrap();
    assert!(run.metrics(Channel::Lateral).peak_x > 1e-3);
}

#[test]
fn the_synthetic_drive_is_cued_without_violations() {
    let drive = synthetic(3500);
    let cfg = quick().validate().unwrap();
    for run in [
        sixdof::simulate(&cfg, &drive).unwrap(),
        sixdof::run(
            &mut sixdof::washout(&cfg, &Default::default()).unwrap(),
            &drive,
            &cfg,
        )
        .unwrap(),
    ] {
        assert_eq!(run.leg_violations, 0, "{}", run.algorithm);
        assert_eq!(run.cartesian_violations, 0, "{}", run.algorithm);
        assert_eq!(run.violations(), 0, "{}", run.algorithm);
        let g = mca_hexapod::Geometry::midsize();
        let act = g.actuators();
        assert!(run.leg_range.0 >= act.min_length && run.leg_range.1 <= act.max_length);
        // The legs written are the inverse kinematics of the pose written.
        for k in (0..run.pose.len()).step_by(97) {
            let l = g
                .leg_lengths(&mca_hexapod::Pose::from_body_axes(&run.pose[k]))
                .unwrap();
            assert_eq!(l, run.legs[k]);
        }
        // Every channel with input moved.
        for c in Channel::ALL {
            let m = run.metrics(c);
            assert!(
                m.peak_x > 0.0 || m.peak_theta > 0.0,
                "{} {c}",
                run.algorithm
            );
        }
    }
}

#[test]
fn garbage_input_is_refused_and_the_platform_stays_inside() {
    let cfg = quick().validate().unwrap();
    let mut algo = sixdof::mpc(&cfg).unwrap();
    let mut s = MotionSample::rest(0.0);
    s.a[1] = f64::NAN;
    let e = algo.step(&s).unwrap_err().to_string();
    assert!(e.contains("a_y"), "{e}");
    // Huge finite values on every axis for 20 s: the guard and the envelopes keep every axis
    // and leg inside.
    let g = mca_hexapod::Geometry::midsize();
    for k in 0..2000 {
        let sign = if (k / 37) % 2 == 0 { 1.0 } else { -1.0 };
        let s = MotionSample {
            t: k as f64 * DT,
            a: [sign * 1e9, -sign * 1e6, sign * 50.0],
            w: [sign * 1e3, -sign * 30.0, sign * 1e8],
            att: [sign, -sign, 0.0],
            att_known: [true, true, true],
        };
        algo.step(&s).unwrap();
        let st = algo.last();
        assert!(!st.leg_violation && !st.cartesian_violation, "k = {k}");
        let l = g
            .leg_lengths(&mca_hexapod::Pose::from_body_axes(&st.pose))
            .unwrap();
        assert_eq!(l, st.legs);
    }
    // A table configuring another channel, and differing dt, are refused.
    let mut bad = SixDofConfig::default();
    bad[Channel::Yaw].channel = Channel::Lateral;
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .contains("yaw.channel")
    );
    let mut bad = SixDofConfig::default();
    bad[Channel::Vertical].dt = 0.02;
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .contains("vertical.dt")
    );
    // A tilt limit on a channel without tilt names the channel.
    let mut bad = SixDofConfig::default();
    bad[Channel::Vertical].limits.tilt_rate_max = Some(0.03);
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("vertical.limits.tilt_rate_max"), "{e}");
}

#[test]
fn the_six_dof_config_round_trips_through_toml() {
    let d = SixDofConfig::default();
    let back = SixDofConfig::from_toml_str(&d.to_toml_string()).unwrap();
    assert_eq!(back, d);
    // A partial file overrides only what it names.
    let p =
        SixDofConfig::from_toml_str("[lateral]\nnp = 300\n[yaw.limits]\nw_max = 1.0\n").unwrap();
    assert_eq!(p[Channel::Lateral].np, 300);
    assert_eq!(p[Channel::Yaw].limits.rotation_rate_max, 1.0);
    assert!(SixDofConfig::from_toml_str("[sideways]\nnp = 3\n").is_err());
}

/// The shipped 6-DoF MPC against the 6-DoF washout on a drive: on each channel of `channels`,
/// lower RMSE and higher CC of the channel's sensed specific force and rate; no violation,
/// fallback or envelope action on any channel. Returns both runs' per-channel metrics.
fn beats_the_washout(
    drive: &Recording,
    channels: &[Channel],
    what: &str,
) -> Vec<(Channel, Metrics, Metrics)> {
    let cfg = SixDofConfig::default().validate().unwrap();
    let mpc = sixdof::simulate(&cfg, drive).unwrap();
    let wo = sixdof::run(
        &mut sixdof::washout(&cfg, &Default::default()).unwrap(),
        drive,
        &cfg,
    )
    .unwrap();
    assert_eq!(mpc.violations(), 0, "{what}");
    let mut out = Vec::new();
    for c in Channel::ALL {
        let (m, w) = (mpc.metrics(c), wo.metrics(c));
        out.push((c, m.clone(), w.clone()));
        assert_eq!((m.infeasible_steps, m.envelope_steps), (0, 0), "{what} {c}");
        if !channels.contains(&c) {
            continue;
        }
        if c.translation().is_some() {
            assert!(
                m.rmse_f_hat < w.rmse_f_hat,
                "{what} {c}: f̂ RMSE {} vs {}",
                m.rmse_f_hat,
                w.rmse_f_hat
            );
            assert!(
                m.cc_f_hat.unwrap() > w.cc_f_hat.unwrap(),
                "{what} {c}: f̂ CC"
            );
        }
        if c.rotation().is_some() {
            assert!(
                m.rmse_w_hat < w.rmse_w_hat,
                "{what} {c}: ω̂ RMSE {} vs {}",
                m.rmse_w_hat,
                w.rmse_w_hat
            );
            assert!(
                m.cc_w_hat.unwrap() > w.cc_w_hat.unwrap(),
                "{what} {c}: ω̂ CC"
            );
        }
    }
    out
}

/// The built-in 6-DoF lap (no tuning of the lateral, vertical and yaw tables saw it): the shipped
/// 6-DoF MPC beats the 6-DoF washout on the lateral, vertical and yaw channels on every
/// criterion. Its longitudinal channel, tuned on library v2's realistic drives and the two
/// built-in drives, does not on this smooth synthetic lap (f̂ RMSE 3 % above the washout's,
/// docs/fidelity.md §3): only its ω̂ RMSE is checked to be lower.
#[test]
fn the_default_beats_the_washout_on_the_lap_except_longitudinal_specific_force() {
    let lap = Recording::builtin_lap(SixDofConfig::default()[Channel::Longitudinal].dt).unwrap();
    let runs = beats_the_washout(
        &lap,
        &[Channel::Lateral, Channel::Vertical, Channel::Yaw],
        "lap",
    );
    let (_, m, w) = &runs[0];
    assert_eq!(runs[0].0, Channel::Longitudinal);
    assert!(m.rmse_w_hat < w.rmse_w_hat);
}

/// Two validation drives of library v2 (realistic: road, ride, powertrain, IMU; no tuning saw
/// them), one rough and one smooth: the shipped 6-DoF MPC beats the washout on every criterion
/// of the longitudinal, vertical and yaw channels (the lateral channel meets that bar on 5 of
/// the 9 validation drives, docs/fidelity.md §3, and is checked there, not here).
#[test]
fn the_default_beats_the_washout_on_realistic_validation_drives() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/drives-v2/validation");
    for name in ["cmap4108468_rough_slow", "wltc_low_urban_corners"] {
        let drive = Recording::from_csv_path(dir.join(format!("{name}.csv")), 0.01).unwrap();
        beats_the_washout(
            &drive,
            &[Channel::Longitudinal, Channel::Vertical, Channel::Yaw],
            name,
        );
    }
}

/// Every 6-DoF drive of the library, and the built-in lap: the shipped default keeps every
/// leg in its stroke and every axis in its limit, without fallback.
#[test]
fn every_library_drive_is_cued_inside_the_platform() {
    let cfg = SixDofConfig::default().validate().unwrap();
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/drives6");
    let mut drives = vec![Recording::builtin_lap(cfg.dt()).unwrap()];
    for split in ["train", "validation"] {
        let mut files: Vec<_> = std::fs::read_dir(dir.join(split))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "csv"))
            .collect();
        files.sort();
        for f in files {
            drives.push(Recording::from_csv_path(&f, cfg.dt()).unwrap());
        }
    }
    assert_eq!(drives.len(), 7);
    for d in &drives {
        let run = sixdof::simulate(&cfg, d).unwrap();
        assert_eq!(
            (
                run.leg_violations,
                run.cartesian_violations,
                run.violations()
            ),
            (0, 0, 0),
            "{}",
            d.name()
        );
        for c in Channel::ALL {
            let m = run.metrics(c);
            assert_eq!(
                (m.infeasible_steps, m.envelope_steps),
                (0, 0),
                "{} {c}",
                d.name()
            );
        }
    }
}

pub(crate) mod any_input {
    use super::*;
    use proptest::prelude::*;

    /// A value anywhere from tiny to absurd, either sign.
    pub(crate) fn wild() -> impl Strategy<Value = f64> {
        prop_oneof![-20.0..20.0f64, -1e12..1e12f64, Just(0.0), -1e3..1e3f64]
    }

    /// Runs the 6-DoF MPC of `cfg` on `rows` (nine values: `a`, `w`, attitude), each held for
    /// `hold` steps, and fails at the first step with a leg or Cartesian violation.
    pub(crate) fn drive_garbage(
        cfg: &mca_cueing::sixdof::ValidatedSixDof,
        rows: &[[f64; 9]],
        hold: usize,
    ) -> Result<(), TestCaseError> {
        let mut algo = sixdof::mpc(cfg).unwrap();
        let mut k = 0usize;
        for r in rows {
            for _ in 0..hold {
                let s = MotionSample {
                    t: k as f64 * DT,
                    a: [r[0], r[1], r[2]],
                    w: [r[3], r[4], r[5]],
                    att: [r[6], r[7], r[8]],
                    att_known: [true, true, true],
                };
                algo.step(&s).unwrap();
                let st = algo.last();
                prop_assert!(
                    !st.leg_violation && !st.cartesian_violation,
                    "step {k}: {:?} {:?}",
                    st.pose,
                    st.legs
                );
                k += 1;
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Whatever finite motion comes in, on every axis, every commanded pose keeps every leg
        /// in its stroke and every axis inside its limit (the guard, the per-channel envelopes
        /// and the certified box together).
        #[test]
        fn no_finite_input_moves_the_platform_out(
            rows in proptest::collection::vec(proptest::array::uniform9(wild()), 1..40),
            hold in 1usize..25,
        ) {
            let cfg = SixDofConfig::default().with_horizons(60, 3).validate().unwrap();
            drive_garbage(&cfg, &rows, hold)?;
        }
    }
}

/// A channel table that names a reference mode without the default's predictor options (the
/// longitudinal default's frequency split) drops those options, as `with_reference` does; naming
/// both is refused by field.
#[test]
fn a_reference_mode_drops_the_default_predictor_options_it_lacks() {
    assert!(
        SixDofConfig::default()[Channel::Longitudinal]
            .transient_hz
            .is_some()
    );
    let p = SixDofConfig::from_toml_str("[longitudinal]\nreference = \"constant\"\n").unwrap();
    assert_eq!(p[Channel::Longitudinal].transient_hz, None);
    p.validate().unwrap();
    let both = SixDofConfig::from_toml_str(
        "[longitudinal]\nreference = \"constant\"\ntransient_hz = 0.5\n",
    )
    .unwrap();
    match both.validate() {
        Err(mca_cueing::CueingError::InvalidConfig { field, .. }) => {
            assert_eq!(field, "longitudinal.transient_hz")
        }
        other => panic!("expected transient_hz refused, got {other:?}"),
    }
}

#[test]
fn a_channel_describes_the_parts_it_has() {
    for c in Channel::ALL {
        let parts = c.parts();
        assert_eq!(
            parts.contains("tilt-coordinated"),
            c.has_tilt(),
            "{c}: {parts}"
        );
        assert_eq!(
            parts.contains("no tilt coordination"),
            !c.has_tilt(),
            "{c}: {parts}"
        );
        assert_eq!(
            parts.contains("no rotation"),
            c.rotation().is_none(),
            "{c}: {parts}"
        );
        assert_eq!(
            parts.contains("no translation"),
            c.translation().is_none(),
            "{c}: {parts}"
        );
    }
}
