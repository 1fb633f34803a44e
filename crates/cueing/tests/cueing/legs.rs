//! `limits = "legs"`: the 6-DoF MPC as one coupled QP with the leg lengths as constrained
//! outputs (`mca_cueing::legs`). The option parses and round-trips, the leg rows are the
//! inverse kinematics' linearisation (against finite differences) in the right frames, with the
//! legs out of reach the coupled QP is the four channel QPs, and no drive or garbage moves a
//! leg out of its stroke.

use mca_cueing::channel::Channel;
use mca_cueing::sixdof::{
    self, LEGS_ACCELERATION, LEGS_AXES, LimitsMode, SixDofConfig, SixDofRun, ValidatedSixDof,
};
use mca_cueing::{MotionCommand, PlatformCommand, Recording};
use mca_hexapod::{ActuatorLimits, Geometry, Pose, SymmetricLayout};
use proptest::prelude::*;

const DT: f64 = 0.01;

fn legs(np: usize, nc: usize) -> SixDofConfig {
    let mut c = SixDofConfig::from_toml_str("limits = \"legs\"\n").unwrap();
    c = c.with_horizons(np, nc);
    c
}

/// The midsize layout with a stroke nothing reaches (0.1–10 m).
fn long_legs() -> Geometry {
    let layout = SymmetricLayout {
        base_radius: 0.90,
        platform_radius: 0.60,
        base_pair_angle: 20f64.to_radians(),
        platform_pair_angle: 20f64.to_radians(),
    };
    let act = ActuatorLimits::new(0.1, 10.0, Some(1.0))
        .unwrap()
        .with_max_acceleration(Some(20.0))
        .unwrap();
    Geometry::symmetric(&layout, 0.85, act).unwrap()
}

#[test]
fn the_option_parses_defaults_and_round_trips() {
    // The default is the box and serialises as before the option (no `limits` key).
    let d = SixDofConfig::default();
    assert_eq!(d.limits, LimitsMode::Box);
    assert!(!d.to_toml_string().contains("limits ="));
    assert_eq!(SixDofConfig::from_toml_str("").unwrap(), d);
    // Legs mode: position limits not given are LEGS_AXES; given ones are kept.
    let c = SixDofConfig::from_toml_str(
        "limits = \"legs\"\n[legs]\nlin_margin = 0.004\n[lateral.limits]\nx_max = 0.1\n",
    )
    .unwrap();
    assert_eq!(c.limits, LimitsMode::Legs);
    assert_eq!(c.legs.lin_margin, 0.004);
    assert_eq!(
        c[Channel::Longitudinal].limits.translation_max,
        LEGS_AXES[0]
    );
    assert_eq!(c[Channel::Lateral].limits.translation_max, 0.1);
    assert_eq!(c[Channel::Lateral].limits.rotation_max, LEGS_AXES[3]);
    assert_eq!(c[Channel::Vertical].limits.translation_max, LEGS_AXES[2]);
    assert_eq!(c[Channel::Yaw].limits.rotation_max, LEGS_AXES[5]);
    let text = c.to_toml_string();
    assert_eq!(SixDofConfig::from_toml_str(&text).unwrap(), c, "{text}");
    let v = c.validate().unwrap();
    assert_eq!(v.limits_mode(), LimitsMode::Legs);
    assert_eq!(v.config(), c);
    // The legs box is not a certified box: the box mode refuses it.
    let mut as_box = c.clone();
    as_box.limits = LimitsMode::Box;
    assert!(as_box.validate().is_err());
    // Errors name what is wrong.
    for (toml, needle) in [
        ("limits = \"cube\"\n", "limits"),
        ("limits = \"legs\"\n[legs]\nmargin = 1.0\n", "margin"),
        (
            "limits = \"legs\"\n[legs]\nlin_margin = -1.0\n",
            "legs.lin_margin",
        ),
        ("limits = \"legs\"\n[lateral]\nnp = 300\n", "lateral.np"),
        (
            "limits = \"legs\"\n[yaw]\nsolver = \"clarabel\"\n",
            "yaw.solver",
        ),
    ] {
        let e = SixDofConfig::from_toml_str(toml)
            .and_then(|c| c.validate().map(|_| ()))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{toml}: {e}");
    }
}

/// The QP's leg Jacobian is the exact inverse kinematics' at neutral (central differences),
/// and its linearisation about a pose is exact there with an error quadratic in the distance.
#[test]
fn the_leg_rows_are_the_inverse_kinematics_linearisation() {
    let cfg = legs(60, 3).validate().unwrap();
    let algo = sixdof::mpc(&cfg).unwrap();
    let coupler = algo.coupler().expect("legs mode couples MPC channels");
    let g = Geometry::midsize();
    let j = coupler.jacobian();
    let h = 1e-6;
    for a in 0..6 {
        let mut p = [0.0; 6];
        p[a] = h;
        let up = g.leg_lengths(&Pose::from_array(p)).unwrap();
        p[a] = -h;
        let dn = g.leg_lengths(&Pose::from_array(p)).unwrap();
        for leg in 0..6 {
            let fd = (up[leg] - dn[leg]) / (2.0 * h);
            assert!(
                (fd - j[leg][a]).abs() < 1e-7,
                "leg {leg} axis {a}: {fd} vs {}",
                j[leg][a]
            );
        }
    }
    // About a displaced pose the offset is exact and the error shrinks like |d|².
    let around = [0.05, -0.03, 0.02, 0.02, -0.03, 0.04];
    let exact = |p: &[f64; 6]| g.leg_lengths(&Pose::from_array(*p)).unwrap();
    assert_eq!(
        coupler.linearised(&around, &around).unwrap(),
        exact(&around)
    );
    let dir = [0.01, 0.02, -0.01, 0.01, 0.005, -0.01];
    let err = |s: f64| {
        let p: [f64; 6] = std::array::from_fn(|a| around[a] + s * dir[a]);
        let lin = coupler.linearised(&p, &around).unwrap();
        let ex = exact(&p);
        (0..6).map(|l| (lin[l] - ex[l]).abs()).fold(0.0, f64::max)
    };
    // J is the neutral one, so about a displaced pose the error is first order in |d| (the
    // chord) plus second order: it shrinks at least linearly, and is small.
    assert!(err(1.0) < 2e-3, "{}", err(1.0));
    for sc in [0.5, 0.25, 0.125] {
        assert!(
            err(sc) <= 1.5 * sc * err(1.0),
            "{sc}: {} vs {}",
            err(sc),
            err(1.0)
        );
    }
    // About neutral (where J is exact) it is second order.
    let err0 = |s: f64| {
        let p: [f64; 6] = std::array::from_fn(|a| s * dir[a]);
        let lin = coupler.linearised(&p, &[0.0; 6]).unwrap();
        let ex = exact(&p);
        (0..6).map(|l| (lin[l] - ex[l]).abs()).fold(0.0, f64::max)
    };
    let ratio = err0(1.0) / err0(0.5);
    assert!((3.5..4.5).contains(&ratio), "{ratio}");
}

/// The stacked plant's leg outputs are `J` times the hexapod pose that the channels' commands
/// produce (through `Channel::write_command` and `Pose::from_body_axes`, as `SixDof::step`
/// integrates them): every channel input in the right frame and sign.
#[test]
fn the_stacked_leg_outputs_follow_the_channel_frames() {
    let cfg = legs(40, 2).validate().unwrap();
    let algo = sixdof::mpc(&cfg).unwrap();
    let coupler = algo.coupler().unwrap();
    let p = coupler.problem();
    let (nx, nu, ny, np) = (p.nx(), p.nu(), p.ny(), p.np());
    let j = coupler.jacobian();
    // Channel input layout: 3, 3, 2, 2 (the longitudinal and lateral tilt splits).
    let nus: Vec<usize> = Channel::ALL
        .iter()
        .map(|&c| {
            if cfg.channel(c).limits().tilt_rate_max.is_some() {
                3
            } else {
                2
            }
        })
        .collect();
    assert_eq!(nus.iter().sum::<usize>(), nu);
    let mut off = 0;
    for (c, &n) in Channel::ALL.iter().zip(&nus) {
        for input in 0..n {
            let mut du = vec![0.0; p.num_variables()];
            du[off + input] = 0.3;
            let mut y = vec![0.0; np * ny];
            p.predict(&vec![0.0; nx], &vec![0.0; nu], &du, &mut y)
                .unwrap();
            // The same command integrated as the platform integrates it.
            let pc = if input == 0 {
                PlatformCommand {
                    a_x: 0.3,
                    w_pitch: 0.0,
                }
            } else {
                PlatformCommand {
                    a_x: 0.0,
                    w_pitch: 0.3,
                }
            };
            let mut cmd = MotionCommand::default();
            c.write_command(&pc, &mut cmd);
            let (mut q, mut v) = ([0.0; 6], [0.0; 3]);
            let mut moved = false;
            for i in 0..np {
                for k in 0..3 {
                    q[k] += v[k] * DT + 0.5 * cmd.a[k] * DT * DT;
                    v[k] += cmd.a[k] * DT;
                    q[3 + k] += cmd.w[k] * DT;
                }
                let hp = Pose::from_body_axes(&q).to_array();
                for leg in 0..6 {
                    let want: f64 = (0..6).map(|a| j[leg][a] * hp[a]).sum();
                    let got = y[i * ny + ny - 6 + leg];
                    assert!(
                        (want - got).abs() <= 1e-12 + 1e-9 * want.abs(),
                        "{c} input {input} step {i} leg {leg}: {got} vs {want}"
                    );
                    moved |= want.abs() > 1e-6;
                }
            }
            // The unused halves (vertical rotation, yaw translation) move no leg; the rest do.
            let unused = matches!((c, input), (Channel::Vertical, 1) | (Channel::Yaw, 0));
            assert_eq!(moved, !unused, "{c} input {input}");
        }
        off += n;
    }
}

fn run(cfg: &ValidatedSixDof, drive: &Recording) -> SixDofRun {
    sixdof::simulate(cfg, drive).unwrap()
}

/// With the legs out of reach (a 0.1–10 m stroke) the coupled QP is the four channel QPs: the
/// same commands on every channel to 1e-9 along the built-in lap.
#[test]
fn with_the_legs_out_of_reach_the_coupled_qp_is_the_channel_qps() {
    let g = long_legs();
    let mut base = SixDofConfig::default().with_horizons(100, 4);
    // The same channel limits in both modes: the certified box.
    let mut coupled = base.clone();
    coupled.limits = LimitsMode::Legs;
    base.limits = LimitsMode::Box;
    let (b, l) = (
        base.validate_for(&g).unwrap(),
        coupled.validate_for(&g).unwrap(),
    );
    let drive = Recording::builtin_lap(DT).unwrap().truncated(2500).unwrap();
    let (rb, rl) = (run(&b, &drive), run(&l, &drive));
    let mut largest = 0.0f64;
    for c in Channel::ALL {
        let (tb, tl) = (rb.trajectory(c), rl.trajectory(c));
        for k in 0..tb.len() {
            for (x, y) in [
                (tb.a_x_cmd[k], tl.a_x_cmd[k]),
                (tb.w_pitch_cmd[k], tl.w_pitch_cmd[k]),
            ] {
                assert!((x - y).abs() <= 1e-9, "{c} step {k}: {x} vs {y}");
                largest = largest.max(x.abs());
            }
        }
    }
    assert!(largest > 0.1, "the drive moved nothing ({largest})");
    let mut algo = sixdof::mpc(&l).unwrap();
    sixdof::run(&mut algo, &drive, &l).unwrap();
    let st = algo.coupler().unwrap().stats();
    assert_eq!((st.fallbacks, st.unverified), (0, 0), "{st:?}");
}

/// The built-in drives in legs mode: no leg out of its stroke or beyond its speed and
/// acceleration (exact inverse kinematics, every step), no axis beyond its own limit, every
/// plan verified — and the legs use more of their stroke than the box lets them.
#[test]
fn the_built_in_drives_keep_every_leg_inside() {
    let cfg = legs(150, 5).validate().unwrap();
    let boxed = SixDofConfig::default()
        .with_horizons(150, 5)
        .validate()
        .unwrap();
    let lap = Recording::builtin_lap(DT).unwrap();
    let long = Recording::builtin(DT).unwrap();
    for drive in [&lap, &long] {
        let mut algo = sixdof::mpc(&cfg).unwrap();
        let r = sixdof::run(&mut algo, drive, &cfg).unwrap();
        assert_eq!(
            (r.leg_violations, r.cartesian_violations),
            (0, 0),
            "{}",
            drive.name()
        );
        let st = algo.coupler().unwrap().stats();
        assert_eq!(st.unverified, 0, "{}: {st:?}", drive.name());
        let rb = run(&boxed, drive);
        let g = Geometry::midsize();
        let usage = |r: &SixDofRun| {
            let (lo, hi) = r.leg_range;
            g.stroke_usage(&[lo, hi, lo, hi, lo, hi])
                .iter()
                .fold(0.0f64, |a, &b| a.max(b))
        };
        if std::ptr::eq(drive, &lap) {
            assert!(
                usage(&r) > usage(&rb),
                "{}: legs {:?} vs box {:?}",
                drive.name(),
                r.leg_range,
                rb.leg_range
            );
        }
    }
}

use crate::sixdof::any_input::{drive_garbage, wild};

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, failure_persistence: None, ..ProptestConfig::default() })]

    /// Whatever finite motion comes in, on every axis, no commanded pose puts a leg out of its
    /// stroke or beyond its speed or acceleration, and no axis beyond its limit, in legs mode.
    #[test]
    fn no_finite_input_moves_a_leg_out(
        rows in proptest::collection::vec(proptest::array::uniform9(wild()), 1..30),
        hold in 1usize..25,
    ) {
        let cfg = legs(60, 3).validate().unwrap();
        drive_garbage(&cfg, &rows, hold)?;
    }
}

/// `LEGS_ACCELERATION` is the derived limit, rounded down (and below the box mode's, which is
/// certified over the smaller certified box only).
#[test]
fn the_legs_acceleration_is_derived_and_certified() {
    let g = Geometry::midsize();
    let a = mca_cueing::legs::derive_acceleration(&g, &LEGS_AXES, sixdof::SIX_DOF_VELOCITY, DT)
        .unwrap();
    eprintln!("derived legs acceleration {a}");
    assert!(
        (LEGS_ACCELERATION..LEGS_ACCELERATION * 1.02 + 0.01).contains(&a),
        "{LEGS_ACCELERATION} vs derived {a}"
    );
    assert!(a < sixdof::MIDSIZE_RATES.1[0], "{a}");
}

/// `legs.stride = k` constrains the legs at the predicted steps 1, the multiples of `k` and
/// `Np` only: the QP has 6 leg rows fewer per step left out (counted independently of the
/// sampling code), the default is 5, and a stride of 0 or beyond `Np` is refused by name.
#[test]
fn the_leg_rows_are_sampled_with_the_stride() {
    let (np, nc) = (60, 3);
    let rows = |stride: usize| {
        let mut c = legs(np, nc);
        c.legs.stride = stride;
        let v = c.validate().unwrap();
        let algo = sixdof::mpc(&v).unwrap();
        algo.coupler().unwrap().solver_rows()
    };
    assert_eq!(legs(np, nc).legs.stride, 5);
    let all = rows(1);
    for k in [2, 5, 7, np] {
        let sampled = (1..=np)
            .filter(|i| *i == 1 || i % k == 0 || *i == np)
            .count();
        assert_eq!(all - rows(k), 6 * (np - sampled), "stride {k}");
    }
    for bad in [0, np + 1] {
        let mut c = legs(np, nc);
        c.legs.stride = bad;
        let e = c
            .validate()
            .and_then(|v| sixdof::mpc(&v).map(|_| ()))
            .unwrap_err()
            .to_string();
        assert!(e.contains("legs.stride"), "{bad}: {e}");
    }
}
