//! The live loop driven deterministically: a simulated clock, packets from memory at given
//! arrival times, the real [`mca_live::rt::run`]. No socket, no wall time.

use crate::common;
use mca_cueing::{Channel, Recording};

use common::*;
use mca_cueing::Limits;
use mca_live::rt::{LoopMode, RunOptions, Sampling, SimClock, run};
use mca_live::safety::Mode;
use mca_live::sink::{MemorySink, PlatformOutput};
use mca_live::source::MemorySource;
use mca_live::{Core, Source};
use std::sync::atomic::{AtomicBool, Ordering};

fn run_sim(
    core: &mut Core,
    packets: Vec<(f64, Vec<u8>)>,
    opts: RunOptions,
) -> (Vec<PlatformOutput>, mca_live::rt::Report) {
    let clock = SimClock::new();
    let mut src = MemorySource::timed(&clock, packets);
    let mut sink = MemorySink::default();
    let mut c = clock.clone();
    let stop = AtomicBool::new(false);
    let rep = run(
        core,
        &mut src,
        &mut sink,
        &mut c,
        None,
        &opts,
        &stop,
        &mut |_| {},
    )
    .unwrap();
    (sink.outputs, rep)
}

fn assert_same_as_offline(outs: &[PlatformOutput], off: &mca_cueing::Trajectory, tol: f64) {
    let active: Vec<_> = outs.iter().filter(|o| o.mode == Mode::Active).collect();
    // Beyond the recording the loop holds its last sample until the loss timeout.
    assert!(active.len() >= off.len(), "one active step per sample");
    for (k, o) in active.iter().take(off.len()).enumerate() {
        let (a, w) = (off.a_x_cmd[k], off.w_pitch_cmd[k]);
        assert!(
            (o.command.a[0] - a).abs() <= tol && (o.command.w[1] - w).abs() <= tol,
            "step {k}: live {:?} offline ({a}, {w})",
            o.command
        );
        if k + 1 < off.len() {
            // The offline plant integrates by its discretised matrices: round-off apart.
            assert!((o.pose[0] - off.x[k + 1]).abs() <= tol + 1e-12, "x at {k}");
            assert!(
                (o.pose[4] - off.theta[k + 1]).abs() <= tol + 1e-12,
                "theta at {k}"
            );
        }
    }
}

/// Lock-step: each sample one step; the commands are the offline closed loop's.
#[test]
fn lockstep_equals_the_offline_closed_loop() {
    let cfg = cfg();
    let s = lively(&cfg, 600);
    let off = offline(&cfg, &s);
    for sf in [false, true] {
        let mut core = core(&cfg, 0.0, 0.2);
        let pk: Vec<_> = packets(&s, sf)
            .into_iter()
            .enumerate()
            .map(|(k, p)| (k as f64 * 0.01, p))
            .collect();
        let opts = RunOptions {
            mode: LoopMode::LockStep,
            once: true,
            ..RunOptions::default()
        };
        let (outs, rep) = run_sim(&mut core, pk, opts);
        assert_same_as_offline(&outs, &off, if sf { 1e-9 } else { 0.0 });
        assert_eq!(rep.counters.accepted, 600);
        assert_eq!(rep.counters.losses, 1, "the end of the stream");
        assert_eq!(rep.counters.returns, 1);
        assert!(rep.finished);
        let last = outs.last().unwrap();
        assert_eq!(last.pose, [0.0; 6], "ends in the neutral pose");
    }
}

/// Fixed rate, telemetry at the same rate arriving a little before each tick: holding the
/// newest sample gives the offline commands too.
#[test]
fn fixed_rate_hold_at_matching_rates_equals_offline() {
    let cfg = cfg();
    let s = lively(&cfg, 400);
    let off = offline(&cfg, &s);
    let mut core = core(&cfg, 0.0, 0.2);
    let pk: Vec<_> = packets(&s, false)
        .into_iter()
        .enumerate()
        .map(|(k, p)| (k as f64 * 0.01 + 0.003, p))
        .collect();
    let opts = RunOptions {
        duration: Some(4.5),
        ..RunOptions::default()
    };
    let (outs, rep) = run_sim(&mut core, pk, opts);
    // Ticks at 0.01·k; the packet of sample k arrives at 0.01·k + 0.003 and is used at tick k+1.
    assert_same_as_offline(&outs, &off, 0.0);
    assert_eq!(rep.missed, 0);
    assert_eq!(rep.late, 0);
    assert_eq!(rep.counters.workspace + rep.counters.legs, 0);
}

/// A 50 Hz and a 333 Hz game with jittered arrivals: the loop steps at 100 Hz regardless,
/// held or interpolated, and stays inside its limits.
#[test]
fn telemetry_rate_is_independent_of_the_loop_rate() {
    let cfg = cfg();
    for (rate, sampling) in [
        (50.0, Sampling::Hold),
        (50.0, Sampling::Interpolate),
        (333.0, Sampling::Hold),
    ] {
        let s = Recording::builtin(1.0 / rate)
            .unwrap()
            .channel(Channel::Longitudinal)
            .unwrap();
        let n = (8.0 * rate) as usize;
        let s = s.truncated(n).unwrap();
        let pk: Vec<_> = packets(&s, false)
            .into_iter()
            .enumerate()
            .map(|(k, p)| {
                let jitter = 0.3 / rate * ((k * 7919 % 13) as f64 / 13.0);
                (k as f64 / rate + jitter, p)
            })
            .collect();
        let base = core(&cfg, 0.5, 0.3);
        let mut core = mca_live::Core::new(
            &cfg,
            Box::new(mca_cueing::MpcCueing::new(&cfg).unwrap()),
            mca_live::decoder_for("generic").unwrap(),
            mca_live::CoreSettings {
                sampling,
                ..base.settings().clone()
            },
        )
        .unwrap();
        let opts = RunOptions {
            duration: Some(8.0),
            ..RunOptions::default()
        };
        let (outs, rep) = run_sim(&mut core, pk, opts);
        let cueing = outs.iter().filter(|o| o.mode != Mode::Stopping).count();
        assert!(
            (795..=805).contains(&cueing),
            "{rate} Hz: {cueing} steps before the stop"
        );
        assert_eq!(rep.counters.accepted as usize, n, "{rate} Hz");
        assert_eq!(rep.counters.losses, 0);
        assert_eq!(rep.counters.workspace + rep.counters.legs, 0);
        // The platform moved.
        assert!(outs.iter().any(|o| o.pose[0].abs() > 1e-3), "{rate} Hz");
        if sampling == Sampling::Interpolate {
            // Interpolated commands change smoothly between 50 Hz packets: no step of the
            // pitch-rate command above the rate limit (the envelope would clip it anyway), and
            // fewer repeated samples than with the hold.
            assert!(
                outs.windows(2)
                    .all(|w| (w[1].command.w[1] - w[0].command.w[1]).abs()
                        <= Limits::default().rotation_acceleration_max * 0.01 * (1.0 + 1e-9))
            );
        }
    }
}

/// The limits every command and pose of a run must keep.
fn check_limits(outs: &[PlatformOutput]) {
    let l = Limits::default();
    let mut prev = [0.0f64; 2];
    for o in outs {
        let (a, w) = (o.command.a[0], o.command.w[1]);
        assert!(
            a.abs() <= l.acceleration_max && w.abs() <= l.rotation_rate_max,
            "step {}",
            o.step
        );
        assert!(
            (w - prev[1]).abs() <= l.rotation_acceleration_max * 0.01 * (1.0 + 1e-9),
            "pitch acceleration at step {}",
            o.step
        );
        assert!(
            o.pose[0].abs() <= l.translation_max * (1.0 + 1e-9),
            "x at {}",
            o.step
        );
        assert!(
            o.pose[4].abs() <= l.rotation_max * (1.0 + 1e-9),
            "θ at {}",
            o.step
        );
        prev = [a, w];
    }
}

/// Telemetry stops for 6 s in the middle of a drive: after the timeout the platform returns
/// to neutral, inside the return limits, within the documented time, exactly; when the packets
/// come back a new ramp starts from neutral.
#[test]
fn telemetry_loss_returns_to_neutral_and_resumes() {
    let cfg = cfg();
    let s = lively(&cfg, 1400);
    let pk: Vec<_> = packets(&s, false)
        .into_iter()
        .enumerate()
        // Samples 500..1100 are never sent (6 s of silence).
        .filter(|(k, _)| !(500..1100).contains(k))
        .map(|(k, p)| (k as f64 * 0.01, p))
        .collect();
    let timeout = 0.25;
    let mut core = core(&cfg, 1.0, timeout);
    let opts = RunOptions {
        duration: Some(16.0),
        ..RunOptions::default()
    };
    let (outs, rep) = run_sim(&mut core, pk, opts);
    check_limits(&outs);
    assert_eq!(rep.counters.losses, 2, "the gap, then the end");
    assert_eq!(rep.counters.returns, 2);
    assert_eq!(
        rep.counters.workspace + rep.counters.legs + rep.counters.envelope,
        0
    );
    // The last packet before the gap arrives at 4.99 s; the loss is seen at the first step
    // after 4.99 + timeout.
    let first_ret = outs.iter().position(|o| o.mode == Mode::Returning).unwrap();
    let t_loss = outs[first_ret].t;
    assert!(
        t_loss > 4.99 + timeout && t_loss <= 4.99 + timeout + 0.01 + 1e-9,
        "{t_loss}"
    );
    let back = outs[first_ret..]
        .iter()
        .position(|o| o.mode == Mode::Idle)
        .unwrap()
        + first_ret;
    let ret_time = outs[back].t - t_loss;
    let ret = mca_live::safety::ReturnLimits::default();
    assert!(ret_time <= ret.max_time + 0.02, "return took {ret_time} s");
    // Exactly neutral and at rest once returned.
    assert_eq!(outs[back].pose, [0.0; 6]);
    // The return keeps its gentle limits (surge acceleration, pitch rate) up to the rounding
    // of the discrete path.
    let ret_steps = &outs[first_ret..back];
    let peak_a = ret_steps
        .iter()
        .fold(0.0f64, |m, o| m.max(o.command.a[0].abs()));
    let peak_w = ret_steps
        .iter()
        .fold(0.0f64, |m, o| m.max(o.command.w[1].abs()));
    // (or the platform's own acceleration and pitch rate at the loss, which the path starts
    // from and brings down)
    let start = &outs[first_ret - 1].command;
    assert!(peak_a <= ret.accel.max(start.a[0].abs()) * 1.05, "{peak_a}");
    assert!(peak_w <= ret.rate.max(start.w[1].abs()) * 1.05, "{peak_w}");
    // Packets resume at 11.0 s: a fresh ramp from neutral, then cueing again.
    let ramp = outs
        .iter()
        .position(|o| o.mode == Mode::Ramp && o.t > 10.0)
        .unwrap();
    assert!((outs[ramp].t - 11.0).abs() <= 0.011, "{}", outs[ramp].t);
    assert!(outs[ramp + 100..].iter().any(|o| o.mode == Mode::Active));
}

/// Garbage, truncated, non-finite, wrong-version, reordered and duplicated packets are counted
/// and dropped; the good ones drive the loop.
#[test]
fn bad_packets_are_counted_and_dropped() {
    let cfg = cfg();
    let s = lively(&cfg, 300);
    let good = packets(&s, false);
    let mut pk: Vec<(f64, Vec<u8>)> = Vec::new();
    let (mut garbage, mut truncated, mut nonfinite, mut version) = (0, 0, 0, 0);
    let mut reordered = 0;
    let mut k = 0;
    while k < good.len() {
        let t = k as f64 * 0.01;
        if k % 50 == 10 && k + 1 < good.len() {
            // Swap two packets: k+1 arrives before k.
            pk.push((t, good[k + 1].clone()));
            pk.push((t + 0.001, good[k].clone()));
            reordered += 1;
            k += 2;
            continue;
        }
        pk.push((t, good[k].clone()));
        match k % 50 {
            20 => {
                pk.push((t + 0.002, b"hello, rig".to_vec()));
                garbage += 1;
            }
            25 => {
                pk.push((t + 0.002, good[k][..40].to_vec()));
                truncated += 1;
            }
            30 => {
                let mut p = good[k].clone();
                p[24..32].copy_from_slice(&f64::NAN.to_le_bytes());
                p[16..24].copy_from_slice(&(t + 0.005).to_le_bytes());
                pk.push((t + 0.002, p));
                nonfinite += 1;
            }
            35 => {
                let mut p = good[k].clone();
                p[4] = 9;
                pk.push((t + 0.002, p));
                version += 1;
            }
            40 => {
                pk.push((t + 0.002, good[k].clone())); // duplicate
                reordered += 1;
            }
            _ => {}
        }
        k += 1;
    }
    let mut core = core(&cfg, 0.0, 0.2);
    let opts = RunOptions {
        mode: LoopMode::LockStep,
        once: true,
        ..RunOptions::default()
    };
    let n = pk.len();
    let (outs, rep) = run_sim(&mut core, pk, opts);
    let c = rep.counters;
    assert_eq!(c.packets as usize, n);
    assert_eq!(c.malformed, garbage);
    assert_eq!(c.unsupported, version, "another version is counted as such");
    assert_eq!(c.truncated, truncated);
    assert_eq!(c.non_finite, nonfinite);
    assert_eq!(c.out_of_order, reordered);
    assert_eq!(
        c.accepted as usize,
        300 - 6,
        "the six late ones of the swaps are dropped"
    );
    // The swapped-out samples were counted missing, then found late: none missing overall.
    assert_eq!(c.missing, 0);
    check_limits(&outs);
}

/// Samples lost on the way (no timeout: a few 10 ms holes) are estimated from the time stamps.
#[test]
fn lost_samples_are_estimated_from_the_time_stamps() {
    let cfg = cfg();
    let s = lively(&cfg, 500);
    let pk: Vec<_> = packets(&s, false)
        .into_iter()
        .enumerate()
        .filter(|(k, _)| k % 37 != 5 && !(200..203).contains(k))
        .map(|(k, p)| (k as f64 * 0.01, p))
        .collect();
    let lost = 500 - pk.len();
    let mut core = core(&cfg, 0.0, 0.2);
    let opts = RunOptions {
        duration: Some(5.5),
        ..RunOptions::default()
    };
    let (_, rep) = run_sim(&mut core, pk, opts);
    assert_eq!(rep.counters.missing as usize, lost);
    assert_eq!(
        rep.counters.losses, 1,
        "only the end of the stream is a loss"
    );
}

/// A source that raises the stop flag (Ctrl-C) once the clock passes a time.
struct CtrlC<'a> {
    inner: MemorySource,
    clock: SimClock,
    at: f64,
    stop: &'a AtomicBool,
}

impl Source for CtrlC<'_> {
    fn recv(
        &mut self,
        buf: &mut [u8],
        wait: Option<std::time::Duration>,
    ) -> Result<Option<usize>, mca_live::LiveError> {
        use mca_live::rt::Clock;
        if self.clock.now() >= self.at {
            self.stop.store(true, Ordering::SeqCst);
        }
        self.inner.recv(buf, wait)
    }
}

/// Ctrl-C while cueing: the platform returns to neutral inside its limits, then the loop ends.
#[test]
fn ctrl_c_returns_to_neutral_then_exits() {
    let cfg = cfg();
    let s = lively(&cfg, 2000);
    let clock = SimClock::new();
    let pk: Vec<_> = packets(&s, false)
        .into_iter()
        .enumerate()
        .map(|(k, p)| (k as f64 * 0.01, p))
        .collect();
    let stop = AtomicBool::new(false);
    let mut src = CtrlC {
        inner: MemorySource::timed(&clock, pk),
        clock: clock.clone(),
        at: 6.0,
        stop: &stop,
    };
    let mut core = core(&cfg, 1.0, 0.2);
    let mut sink = MemorySink::default();
    let mut c = clock.clone();
    let rep = run(
        &mut core,
        &mut src,
        &mut sink,
        &mut c,
        None,
        &RunOptions::default(),
        &stop,
        &mut |_| {},
    )
    .unwrap();
    assert!(rep.finished);
    let outs = &sink.outputs;
    check_limits(outs);
    let first = outs.iter().position(|o| o.mode == Mode::Stopping).unwrap();
    assert!((outs[first].t - 6.0).abs() < 0.011);
    // Ends at neutral, well before the stream would have ended (20 s), and within the
    // longest return.
    let last = outs.last().unwrap();
    assert_eq!(last.pose, [0.0; 6]);
    assert!(last.t - outs[first].t <= 10.02, "{}", last.t);
    assert_eq!(rep.counters.losses, 0);
    assert_eq!(rep.counters.returns, 1);
}

/// The start-up ramp fades the controller in: a drive that starts at speed (1 m/s² and a
/// pitch at once) gives a gentle first second.
#[test]
fn start_up_ramp_fades_in() {
    let cfg = cfg();
    let s = lively(&cfg, 600);
    let pk: Vec<_> = packets(&s, false)
        .into_iter()
        .enumerate()
        .map(|(k, p)| (k as f64 * 0.01, p))
        .collect();
    let peak = |ramp: f64| {
        let mut core = core(&cfg, ramp, 0.2);
        let opts = RunOptions {
            mode: LoopMode::LockStep,
            once: true,
            ..RunOptions::default()
        };
        let (outs, _) = run_sim(&mut core, pk.clone(), opts);
        assert_eq!(
            outs[0].mode,
            if ramp > 0.0 { Mode::Ramp } else { Mode::Active }
        );
        outs[..20]
            .iter()
            .fold(0.0f64, |m, o| m.max(o.command.a[0].abs()))
    };
    let (ramped, abrupt) = (peak(2.0), peak(0.0));
    assert!(ramped < 0.05 * abrupt, "ramped {ramped}, abrupt {abrupt}");
}

/// `--record`: the recording is a scenario CSV; the offline closed loop on it gives the live
/// run's commands. An existing file is refused unless forced.
#[test]
fn the_recording_replays_offline_to_the_same_commands() {
    use mca_live::record::Recorder;
    let cfg = cfg();
    let s = lively(&cfg, 500);
    let pk: Vec<_> = packets(&s, false)
        .into_iter()
        .enumerate()
        .map(|(k, p)| (k as f64 * 0.01 + 0.002, p))
        .collect();
    let dir = std::env::temp_dir().join(format!("mca-live-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.csv");
    let _ = std::fs::remove_file(&path);
    let mut rec =
        Recorder::create_longitudinal(&path, 0.01, false, "mca live test\nsecond line").unwrap();
    let mut core = core(&cfg, 0.0, 0.2);
    let clock = SimClock::new();
    let mut src = MemorySource::timed(&clock, pk);
    let mut sink = MemorySink::default();
    let mut c = clock.clone();
    let opts = RunOptions {
        once: true,
        ..RunOptions::default()
    };
    let stop = AtomicBool::new(false);
    run(
        &mut core,
        &mut src,
        &mut sink,
        &mut c,
        Some(&mut rec),
        &opts,
        &stop,
        &mut |_| {},
    )
    .unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("# mca live test\n# second line\nt,a_x,w_pitch,theta\n"));
    let replay = Recording::from_csv_str(&text, 0.01, "run")
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    // Every cueing step has its row: the 500 samples (the first held from t = 0.002 to the
    // first tick) plus the steps holding the last one until the timeout.
    let cueing: Vec<_> = sink
        .outputs
        .iter()
        .filter(|o| matches!(o.mode, Mode::Ramp | Mode::Active))
        .collect();
    assert_eq!(replay.len(), cueing.len());
    let off = offline(&cfg, &replay);
    for (k, o) in cueing.iter().enumerate() {
        assert_eq!(o.command.a[0], off.a_x_cmd[k], "step {k}");
        assert_eq!(o.command.w[1], off.w_pitch_cmd[k], "step {k}");
    }
    // Never overwritten without force.
    let e = Recorder::create(&path, 0.01, false, "").unwrap_err();
    assert!(e.to_string().contains("already exists"), "{e}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
    Recorder::create(&path, 0.01, true, "").unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every game format through the loop: `mca send --format F` into `mca live --input F`. The
/// samples arrive (f32 formats round them; F1 derives its rates from the angles) and drive
/// the controller inside its limits, close to the generic run.
#[test]
fn every_format_drives_the_loop() {
    use mca_live::replay::telemetry_of;
    let cfg = cfg();
    let s = lively(&cfg, 400);
    let off = offline(&cfg, &s);
    for name in mca_live::source::input_names() {
        let mut enc = mca_live::encoder_for(name, false).unwrap();
        let pk: Vec<_> = s
            .samples()
            .enumerate()
            .map(|(k, x)| {
                let mut b = Vec::new();
                enc.encode(&telemetry_of(&x), &mut b).unwrap();
                (k as f64 * 0.01, b)
            })
            .collect();
        let mut core = mca_live::Core::new(
            &cfg,
            Box::new(mca_cueing::MpcCueing::new(&cfg).unwrap()),
            mca_live::decoder_for(name).unwrap(),
            mca_live::CoreSettings {
                safety: mca_live::safety::SafetySettings {
                    ramp: 0.0,
                    timeout: 0.2,
                    ..Default::default()
                },
                ..Default::default()
            },
        )
        .unwrap();
        let opts = RunOptions {
            mode: LoopMode::LockStep,
            once: true,
            ..RunOptions::default()
        };
        let (outs, rep) = run_sim(&mut core, pk, opts);
        assert_eq!(rep.counters.accepted, 400, "{name}: {:?}", rep.counters);
        check_limits(&outs);
        let active: Vec<_> = outs.iter().filter(|o| o.mode == Mode::Active).collect();
        let worst = active
            .iter()
            .zip(&off.a_x_cmd)
            .map(|(o, a)| (o.command.a[0] - a).abs())
            .fold(0.0f64, f64::max);
        let peak = off.a_x_cmd.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        // F1 sends no rates: its decoder differentiates the angles (one packet of lag), and the
        // MPC's rotation input follows the pitch rate's lead sample (decay-next since commit
        // 0a2fd82): 10.1 % of the peak measured with the tests' controller.
        // DiRT differentiates its rates the same way (3.3 % measured).
        let tol = if name == "f1" || name == "dirt" {
            0.15
        } else {
            0.02
        };
        assert!(
            worst <= tol * peak,
            "{name}: surge command off by {worst} (peak {peak})"
        );
    }
}
