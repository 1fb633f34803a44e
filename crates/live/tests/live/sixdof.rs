//! The live loop in six degrees of freedom, driven deterministically (simulated clock, packets
//! from memory, the real [`mca_live::rt::run`]): lock-step equals the offline 6-DoF closed loop
//! (`mca_cueing::sixdof::simulate`, what `mca simulate --channels all` runs) bit for bit, and so does the
//! replay of its nine-column recording; the neutral return lands every axis; the leg checks
//! count on all six legs from the whole pose; the 6-DoF axes survive the telemetry formats.

use mca_cueing::sixdof::{self, SixDofConfig, ValidatedSixDof};
use mca_cueing::{Channel, MotionCommand, MotionSample, PlatformCommand, Recording};
use mca_hexapod::{ActuatorLimits, Geometry};
use mca_live::generic::GenericEncoder;
use mca_live::record::{COLUMNS, Recorder};
use mca_live::replay::telemetry_of_motion;
use mca_live::rt::{LoopMode, Report, RunOptions, SimClock, run};
use mca_live::safety::{Mode, SafetySettings};
use mca_live::sink::{MemorySink, PlatformOutput};
use mca_live::source::{MemorySource, decoder_for, encoder_for, input_names};
use mca_live::{Controller, Core, CoreSettings, Encoder};
use std::sync::atomic::AtomicBool;

/// The shipped 6-DoF default with short horizons (fast in a debug build).
fn cfg6() -> ValidatedSixDof {
    SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap()
}

/// A drive that moves every axis from its first sample, with the attitude; `n` samples.
fn lively6(dt: f64, n: usize) -> Recording {
    let col = |f: &dyn Fn(f64) -> f64| (0..n).map(|k| f(k as f64 * dt)).collect::<Vec<_>>();
    Recording::from_columns(
        "lively6",
        dt,
        0.0,
        [
            col(&|t| 3.0 * (0.9 * t).sin() + 1.0),
            col(&|t| 2.5 * (0.7 * t).sin()),
            col(&|t| 0.8 * (5.0 * t).sin()),
        ],
        [
            col(&|t| 0.04 * (1.7 * t).cos()),
            col(&|t| 0.05 * (2.1 * t).cos()),
            col(&|t| 0.3 * (0.8 * t).sin()),
        ],
        [
            Some(col(&|t| 0.02 * (1.7 * t).sin())),
            Some(col(&|t| 0.01 * (2.1 * t).sin())),
            None,
        ],
    )
    .unwrap()
}

/// The same with only the lateral axes moving (sway and roll, strongly).
fn lateral_only(dt: f64, n: usize) -> Recording {
    let col = |f: &dyn Fn(f64) -> f64| (0..n).map(|k| f(k as f64 * dt)).collect::<Vec<_>>();
    let z = || vec![0.0; n];
    Recording::from_columns(
        "lateral",
        dt,
        0.0,
        [z(), col(&|t| 4.0 * (0.6 * t).sin()), z()],
        [col(&|t| 0.2 * (1.1 * t).cos()), z(), z()],
        [None, None, None],
    )
    .unwrap()
}

fn core6(cfg: &ValidatedSixDof, geometry: Geometry, timeout: f64) -> Core {
    Core::with_controller(
        Controller::mpc(cfg).unwrap(),
        decoder_for("generic").unwrap(),
        CoreSettings {
            safety: SafetySettings {
                ramp: 0.0,
                timeout,
                ..SafetySettings::default()
            },
            geometry,
            ..CoreSettings::default()
        },
    )
    .unwrap()
}

/// The generic packets (acceleration form) of `s`, one every `dt` from `t0`.
fn packets(s: &Recording, t0: f64) -> Vec<(f64, Vec<u8>)> {
    let mut enc = GenericEncoder::new(false);
    s.samples()
        .enumerate()
        .map(|(k, x)| {
            let mut b = Vec::new();
            enc.encode(&telemetry_of_motion(&x), &mut b).unwrap();
            (t0 + k as f64 * s.dt(), b)
        })
        .collect()
}

fn run_sim(
    core: &mut Core,
    packets: Vec<(f64, Vec<u8>)>,
    opts: RunOptions,
    rec: Option<&mut Recorder>,
) -> (Vec<PlatformOutput>, Report) {
    let clock = SimClock::new();
    let mut src = MemorySource::timed(&clock, packets);
    let mut sink = MemorySink::default();
    let mut c = clock.clone();
    let rep = run(
        core,
        &mut src,
        &mut sink,
        &mut c,
        rec,
        &opts,
        &AtomicBool::new(false),
        &mut |_| {},
    )
    .unwrap();
    (sink.outputs, rep)
}

/// The body-frame commands of an offline 6-DoF run, per step.
fn offline_commands(run: &sixdof::SixDofRun) -> Vec<MotionCommand> {
    (0..run.channels[0].len())
        .map(|k| {
            let mut m = MotionCommand::default();
            for c in Channel::ALL {
                let tr = run.trajectory(c);
                c.write_command(
                    &PlatformCommand {
                        a_x: tr.a_x_cmd[k],
                        w_pitch: tr.w_pitch_cmd[k],
                    },
                    &mut m,
                );
            }
            m
        })
        .collect()
}

/// Lock-step over a 6-DoF stream gives the commands and poses of `sixdof::simulate` exactly,
/// on every axis; its recording (nine columns) replays offline to the same commands (to 1e-9:
/// the reader's resampling returns a value to an ulp); the loss at the end returns every axis
/// to neutral exactly.
#[test]
fn lockstep_six_dof_equals_simulate6_and_its_recording_replays() {
    let cfg = cfg6();
    let s = lively6(cfg.dt(), 500);
    let off = sixdof::simulate(&cfg, &s).unwrap();
    let want = offline_commands(&off);
    let dir = std::env::temp_dir().join(format!("mca-live-six-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("rec6.csv");
    let mut rec = Recorder::create(&path, cfg.dt(), true, "six-dof test").unwrap();
    let mut core = core6(&cfg, Geometry::midsize(), 0.2);
    let opts = RunOptions {
        mode: LoopMode::LockStep,
        once: true,
        ..RunOptions::default()
    };
    let (outs, rep) = run_sim(&mut core, packets(&s, 0.0), opts, Some(&mut rec));
    let active: Vec<_> = outs.iter().filter(|o| o.mode == Mode::Active).collect();
    assert_eq!(active.len(), 500);
    let mut moved = [0.0f64; 6];
    for (k, o) in active.iter().enumerate() {
        assert_eq!(o.command, want[k], "command at step {k}");
        if k + 1 < 500 {
            // The pose after step k is the offline pose at t_{k+1}, on all six axes.
            assert_eq!(o.pose, off.pose[k + 1], "pose at step {k}");
            assert_eq!(o.legs, off.legs[k + 1], "legs at step {k}");
        }
        for i in 0..6 {
            moved[i] = moved[i].max(o.pose[i].abs());
        }
    }
    assert!(
        moved.iter().all(|&m| m > 1e-4),
        "every axis moved: {moved:?}"
    );
    let c = rep.counters;
    assert_eq!((c.accepted, c.losses, c.returns), (500, 1, 1));
    assert_eq!(
        (c.workspace, c.legs, c.leg_rates, c.envelope, c.infeasible),
        (0, 0, 0, 0, 0)
    );
    assert!(rep.finished);
    assert_eq!(outs.last().unwrap().pose, [0.0; 6], "every axis at neutral");
    assert_eq!(outs.last().unwrap().command, MotionCommand::default());
    // The recording: the nine columns, one row per step, and the same commands offline.
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with(&format!("# six-dof test\n{}\n", COLUMNS.join(","))));
    let replay = Recording::from_csv_str(&text, cfg.dt(), "rec6").unwrap();
    assert_eq!(replay.len(), 500);
    // The reader resamples onto t_k = k·dt by linear interpolation between rows: a row that
    // falls on the grid comes back exactly or as `v_{k-1} + 1·(v_k − v_{k-1})`, within an ulp
    // or two of the neighbouring values (all below 5 here: 1e-14). The commands then agree to
    // round-off (1e-9).
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-14;
    for k in 0..500 {
        let (r, o) = (replay.sample(k), s.sample(k));
        assert_eq!(r.att_known, o.att_known);
        for i in 0..3 {
            assert!(close(r.a[i], o.a[i]) && close(r.w[i], o.w[i]), "row {k}");
            assert!(close(r.att[i], o.att[i]), "row {k}");
        }
    }
    let again = offline_commands(&sixdof::simulate(&cfg, &replay).unwrap());
    for (k, (g, w)) in again.iter().zip(&want).enumerate() {
        for i in 0..3 {
            assert!(
                (g.a[i] - w.a[i]).abs() <= 1e-9 && (g.w[i] - w.w[i]).abs() <= 1e-9,
                "replayed command at step {k}: {g:?} vs {w:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The same stream through a longitudinal-only core (one active channel of the same 6-DoF
/// algorithm): the lateral, vertical and yaw axes never leave neutral, and the longitudinal
/// commands are those of the 6-DoF run's longitudinal channel (the channels are independent).
#[test]
fn a_longitudinal_core_moves_surge_and_pitch_only() {
    let cfg = cfg6();
    let s = lively6(cfg.dt(), 300);
    let off = sixdof::simulate(&cfg, &s).unwrap();
    let long = cfg.channel(Channel::Longitudinal);
    let mut core = Core::new(
        long,
        Box::new(mca_cueing::MpcCueing::new(long).unwrap()),
        decoder_for("generic").unwrap(),
        CoreSettings {
            safety: SafetySettings {
                ramp: 0.0,
                timeout: 0.2,
                ..SafetySettings::default()
            },
            ..CoreSettings::default()
        },
    )
    .unwrap();
    assert_eq!(core.controller().active(), [true, false, false, false]);
    let opts = RunOptions {
        mode: LoopMode::LockStep,
        once: true,
        ..RunOptions::default()
    };
    let (outs, rep) = run_sim(&mut core, packets(&s, 0.0), opts, None);
    let tr = off.trajectory(Channel::Longitudinal);
    let active: Vec<_> = outs.iter().filter(|o| o.mode == Mode::Active).collect();
    assert_eq!(active.len(), 300);
    for (k, o) in active.iter().enumerate() {
        assert_eq!(
            (o.command.a[0], o.command.w[1]),
            (tr.a_x_cmd[k], tr.w_pitch_cmd[k])
        );
        for i in [1, 2, 3, 5] {
            assert_eq!(o.pose[i], 0.0, "axis {i} at step {k}");
        }
    }
    assert!(active.iter().any(|o| o.pose[0].abs() > 1e-3));
    assert_eq!(rep.counters.returns, 1);
}

/// A geometry with the midsize joints and other actuators.
fn with_actuators(a: ActuatorLimits) -> Geometry {
    let m = Geometry::midsize();
    Geometry::from_joints(
        *m.base_joints(),
        *m.platform_joints(),
        m.neutral_height(),
        a,
    )
    .unwrap()
}

/// A lateral-only stream (sway and roll; surge, pitch, heave and yaw at rest) run by a
/// controller certified for the midsize hexapod on a rig whose actuators have a 1 cm stroke
/// about neutral: the loop's leg check, on the whole pose, counts exactly the steps at which a
/// leg is outside that stroke (recomputed here from the poses sent); the midsize rig counts
/// none. A rig with slow actuators (2 cm/s) counts the leg-rate steps.
#[test]
fn leg_checks_count_on_every_axis() {
    let cfg = cfg6();
    let s = lateral_only(cfg.dt(), 600);
    let neutral = Geometry::midsize().neutral_leg_lengths()[0];
    let tight =
        with_actuators(ActuatorLimits::new(neutral - 0.005, neutral + 0.005, None).unwrap());
    let opts = RunOptions {
        mode: LoopMode::LockStep,
        once: true,
        ..RunOptions::default()
    };
    let run_on = |g: Geometry| {
        let mut core = core6(&cfg, g, 0.2);
        run_sim(&mut core, packets(&s, 0.0), opts, None)
    };
    let (outs, rep) = run_on(tight.clone());
    let act = tight.actuators();
    let mut out_of_stroke = 0;
    let mut lateral = 0.0f64;
    for o in &outs {
        let legs = tight
            .leg_lengths(&mca_hexapod::Pose::from_body_axes(&o.pose))
            .unwrap();
        assert_eq!(o.legs, legs);
        out_of_stroke += u64::from(
            legs.iter()
                .any(|&l| l < act.min_length || l > act.max_length),
        );
        lateral = lateral.max(o.pose[1].abs()).max(o.pose[3].abs());
    }
    assert!(lateral > 0.01, "the lateral axes moved: {lateral}");
    assert!(out_of_stroke > 50, "{out_of_stroke}");
    assert_eq!(rep.counters.legs, out_of_stroke);
    assert_eq!(rep.counters.leg_rates, 0, "no rate limits on this rig");
    assert_eq!(rep.counters.workspace, 0, "the axes kept their limits");

    let (_, rep) = run_on(Geometry::midsize());
    assert_eq!((rep.counters.legs, rep.counters.leg_rates), (0, 0));

    let m = Geometry::midsize();
    let slow = with_actuators(
        ActuatorLimits::new(
            m.actuators().min_length,
            m.actuators().max_length,
            Some(0.02),
        )
        .unwrap(),
    );
    let (outs, rep) = run_on(slow);
    let dt = cfg.dt();
    let speed = |k: usize| {
        (0..6)
            .map(|i| (outs[k].legs[i] - outs[k - 1].legs[i]).abs() / dt)
            .fold(0.0, f64::max)
    };
    let clearly = (1..outs.len()).filter(|&k| speed(k) > 0.0202).count() as u64;
    let possibly = (1..outs.len()).filter(|&k| speed(k) > 0.0198).count() as u64;
    assert!(clearly > 20, "{clearly}");
    assert!(
        (clearly..=possibly).contains(&rep.counters.leg_rates),
        "{} leg-rate steps, {clearly}..={possibly} by finite differences",
        rep.counters.leg_rates
    );
    assert!(rep.counters.legs >= rep.counters.leg_rates);
}

/// What `mca send` puts in a packet comes back as the 6-DoF sample: every acceleration, rate
/// and the attitude, bit for bit through the generic packet (both forms within 1e-12 for the
/// specific force's conversion), and within each game format's resolution (f32; F1 sends no
/// rates and no a_z resolution beyond its g-force int16s, so it is checked as the formats
/// tests do, on a steady turn, elsewhere).
#[test]
fn six_dof_axes_round_trip_through_the_formats() {
    let sample = |k: u32| {
        let t = 3.0 + f64::from(k) * 0.01;
        MotionSample {
            t,
            a: [1.5 * t.sin(), -2.5 * t.cos(), 0.7 * (2.0 * t).sin()],
            w: [0.11, -0.07, 0.3],
            att: [0.03, -0.02, 0.0],
            att_known: [true, true, false],
        }
    };
    for sf in [false, true] {
        let mut e = GenericEncoder::new(sf);
        let mut d = decoder_for("generic").unwrap();
        let mut buf = Vec::new();
        for k in 0..50 {
            let s = sample(k);
            e.encode(&telemetry_of_motion(&s), &mut buf).unwrap();
            let got = d.decode(&buf).unwrap().unwrap().motion();
            if sf {
                for i in 0..3 {
                    assert!((got.a[i] - s.a[i]).abs() < 1e-12, "a[{i}]");
                }
                assert_eq!((got.w, got.att, got.att_known), (s.w, s.att, s.att_known));
            } else {
                assert_eq!(got, s);
            }
        }
    }
    // Game formats (f32 fields); orientation formats hold a steady turn: constant attitude
    // and the body rates of a constant yaw rate at that attitude.
    let (psi_dot, phi, theta) = (0.4_f64, 0.05_f64, -0.03_f64);
    let turn = |k: u32| MotionSample {
        w: [
            -psi_dot * theta.sin(),
            psi_dot * phi.sin() * theta.cos(),
            psi_dot * phi.cos() * theta.cos(),
        ],
        att: [phi, theta, 0.0],
        ..sample(k)
    };
    for name in input_names() {
        // F1 and DiRT differentiate their rates; DiRT has no vertical acceleration.
        if name == "generic" || name == "f1" || name == "dirt" {
            continue;
        }
        let mut e = encoder_for(name, false).unwrap();
        let mut d = decoder_for(name).unwrap();
        let mut buf = Vec::new();
        for k in 0..100 {
            let s = turn(k);
            e.encode(&telemetry_of_motion(&s), &mut buf).unwrap();
            let Some(got) = d.decode(&buf).unwrap() else {
                continue;
            };
            let got = got.motion();
            for i in 0..3 {
                assert!((got.a[i] - s.a[i]).abs() < 1e-4, "{name} a[{i}]");
                assert!((got.w[i] - s.w[i]).abs() < 1e-5, "{name} w[{i}]");
            }
            for i in 0..2 {
                assert!((got.att[i] - s.att[i]).abs() < 1e-4, "{name} att[{i}]");
            }
            assert_eq!(got.att_known, [true, true, false], "{name}");
        }
    }
}
