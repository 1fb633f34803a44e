//! The live loop through real UDP sockets on 127.0.0.1 (ephemeral ports): a recording sent by
//! the scenario sender into the loop gives the offline closed loop's commands; injected bad
//! packets are counted; a silent sender is followed by the neutral return. Assertions are on
//! counts and steps, never on wall time.

use crate::common;

use common::*;
use mca_cueing::ChannelDrive;
use mca_live::replay::{SendOptions, SendReport, send_scenario};
use mca_live::rt::{LoopMode, Report, RunOptions, SpinClock, run};
use mca_live::safety::Mode;
use mca_live::sink::{
    MemorySink, OutputFormat, OutputPacket, PlatformOutput, Sink, UdpSink, decode_output,
};
use mca_live::source::UdpSource;
use mca_live::{Core, LiveError, generic::GenericEncoder};
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// A UDP listener on an ephemeral port collecting binary output packets until `done` is set
/// and its socket is drained.
struct Listener {
    addr: SocketAddr,
    done: Arc<AtomicBool>,
    handle: std::thread::JoinHandle<Vec<OutputPacket>>,
}

impl Listener {
    fn new() -> Self {
        let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
        sock.set_read_timeout(Some(Duration::from_millis(50)))
            .unwrap();
        let addr = sock.local_addr().unwrap();
        let done = Arc::new(AtomicBool::new(false));
        let d = done.clone();
        let handle = std::thread::spawn(move || {
            let mut got = Vec::new();
            let mut buf = [0u8; 256];
            loop {
                match sock.recv(&mut buf) {
                    Ok(n) => got.push(decode_output(&buf[..n]).unwrap()),
                    Err(_) if d.load(Ordering::SeqCst) => break,
                    Err(_) => {}
                }
            }
            got
        });
        Self { addr, done, handle }
    }

    fn packets(self) -> Vec<OutputPacket> {
        self.done.store(true, Ordering::SeqCst);
        self.handle.join().unwrap()
    }
}

/// Sends to the listener and keeps a copy in memory.
struct Tee {
    udp: UdpSink,
    mem: MemorySink,
}

impl Sink for Tee {
    fn send(&mut self, out: &PlatformOutput) -> Result<(), LiveError> {
        self.mem.send(out)?;
        self.udp.send(out)
    }
}

/// One pass over the input in `mode`, without status lines.
fn once(mode: LoopMode) -> RunOptions {
    RunOptions {
        mode,
        once: true,
        status_every: 0.0,
        ..RunOptions::default()
    }
}

/// Send `scenario` in the generic format (specific force or acceleration form) to `addr` at
/// `speed` times real time, from a fresh socket.
fn send_generic(
    scenario: &ChannelDrive,
    specific_force: bool,
    speed: f64,
    addr: SocketAddr,
) -> SendReport {
    let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut enc = GenericEncoder::new(specific_force);
    let mut clock = SpinClock::default();
    let o = SendOptions {
        speed,
        ..SendOptions::default()
    };
    // The longitudinal drive as a recording: the other axes at rest.
    let z = || vec![0.0; scenario.len()];
    let recording = mca_cueing::Recording::from_columns(
        scenario.name(),
        scenario.dt(),
        scenario.t()[0],
        [scenario.a().to_vec(), z(), z()],
        [z(), scenario.w().to_vec(), z()],
        [None, scenario.tilt().map(<[f64]>::to_vec), None],
    )
    .unwrap();
    send_scenario(
        &recording,
        &mut enc,
        &sock,
        addr,
        &mut clock,
        &o,
        &AtomicBool::new(false),
    )
    .unwrap()
}

/// Run `core` on a UDP source fed by `feed` (given the source's address) in another thread.
fn run_udp(
    core: &mut Core,
    opts: RunOptions,
    to: SocketAddr,
    feed: impl FnOnce(SocketAddr) + Send + 'static,
) -> (Vec<PlatformOutput>, Report) {
    let mut src = UdpSource::bind("127.0.0.1:0".parse().unwrap()).unwrap();
    let addr = src.local_addr().unwrap();
    // The socket is bound: what the sender sends waits in its buffer until the loop reads.
    let sender = std::thread::spawn(move || feed(addr));
    let mut sink = Tee {
        udp: UdpSink::new(to, OutputFormat::Pose).unwrap(),
        mem: MemorySink::default(),
    };
    let stop = AtomicBool::new(false);
    let mut clock = SpinClock::new(Duration::from_micros(500));
    let rep = run(
        core,
        &mut src,
        &mut sink,
        &mut clock,
        None,
        &opts,
        &stop,
        &mut |_| {},
    );
    sender.join().unwrap();
    (sink.mem.outputs, rep.unwrap())
}

#[test]
fn a_recording_through_udp_gives_the_offline_commands() {
    let cfg = cfg();
    let s = lively(&cfg, 800);
    let off = offline(&cfg, &s);
    let listen = Listener::new();
    let to = listen.addr;
    let mut core = core(&cfg, 0.0, 1.0);
    let opts = once(LoopMode::LockStep);
    let (outs, rep) = run_udp(&mut core, opts, to, move |addr| {
        // Ten times real time: 1 ms between packets.
        let r = send_generic(&s, true, 10.0, addr);
        assert_eq!(r.packets, 800);
    });
    let c = rep.counters;
    assert_eq!(
        (c.packets, c.accepted, c.missing, c.out_of_order),
        (800, 800, 0, 0),
        "{c:?}"
    );
    let active: Vec<_> = outs.iter().filter(|o| o.mode == Mode::Active).collect();
    assert_eq!(active.len(), 800);
    for (k, o) in active.iter().enumerate() {
        assert!(
            (o.command.a[0] - off.a_x_cmd[k]).abs() <= 1e-9,
            "a_x at {k}"
        );
        assert!(
            (o.command.w[1] - off.w_pitch_cmd[k]).abs() <= 1e-9,
            "w at {k}"
        );
    }
    // What the platform received: the same poses, in order, each step once.
    let got = listen.packets();
    assert_eq!(got.len(), outs.len(), "every output arrived");
    for (p, o) in got.iter().zip(&outs) {
        assert_eq!(
            (p.seq as u64, p.values, p.mode),
            (o.step, o.pose, o.mode as u8)
        );
    }
    for (k, p) in got
        .iter()
        .filter(|p| p.mode == Mode::Active as u8)
        .enumerate()
    {
        if k + 1 < off.len() {
            assert!((p.values[0] - off.x[k + 1]).abs() <= 1e-9);
            assert!((p.values[4] - off.theta[k + 1]).abs() <= 1e-9);
        }
    }
    assert_eq!(got.last().unwrap().values, [0.0; 6], "back at neutral");
}

#[test]
fn injected_faults_through_udp_are_counted() {
    let cfg = cfg();
    let s = lively(&cfg, 400);
    let pk = packets(&s, false);
    let listen = Listener::new();
    let to = listen.addr;
    let mut core = core(&cfg, 0.0, 1.0);
    let opts = once(LoopMode::LockStep);
    let (outs, rep) = run_udp(&mut core, opts, to, move |addr| {
        let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
        let send = |p: &[u8]| {
            sock.send_to(p, addr).unwrap();
            std::thread::sleep(Duration::from_micros(300));
        };
        let mut k = 0;
        while k < pk.len() {
            match k % 40 {
                // Dropped on the way: never sent.
                3 => {}
                // Reordered: k+1 before k.
                7 => {
                    send(&pk[k + 1]);
                    send(&pk[k]);
                    k += 1;
                }
                11 => {
                    send(&pk[k]);
                    send(b"\x00\x01garbage");
                }
                17 => {
                    send(&pk[k]);
                    send(&pk[k][..30]);
                }
                23 => {
                    send(&pk[k]);
                    let mut p = pk[k].clone();
                    p[48..56].copy_from_slice(&f64::NAN.to_le_bytes());
                    send(&p);
                }
                _ => send(&pk[k]),
            }
            k += 1;
        }
    });
    let c = rep.counters;
    // 400 samples: 10 dropped, 10 reorders (the late one of each dropped), 10 garbage,
    // 10 truncated, 10 NaN.
    assert_eq!(c.packets, 400 - 10 + 30, "{c:?}");
    assert_eq!(c.accepted, 400 - 10 - 10);
    assert_eq!(
        (c.malformed, c.truncated, c.non_finite, c.out_of_order),
        (10, 10, 10, 10)
    );
    assert_eq!(c.missing, 10, "the dropped ones");
    assert_eq!(c.workspace + c.legs, 0);
    let got = listen.packets();
    assert_eq!(got.len(), outs.len());
}

#[test]
fn a_silent_sender_is_followed_by_the_neutral_return() {
    let cfg = cfg();
    let s = lively(&cfg, 300);
    let listen = Listener::new();
    let to = listen.addr;
    // Generous, so that a loaded machine stalling the sender is not a loss.
    let timeout = 1.0;
    let mut core = core(&cfg, 0.5, timeout);
    let opts = once(LoopMode::FixedRate);
    let (outs, rep) = run_udp(&mut core, opts, to, move |addr| {
        send_generic(&s, false, 2.0, addr);
    });
    let c = rep.counters;
    assert_eq!(c.accepted, 300);
    assert_eq!((c.losses, c.returns), (1, 1));
    assert_eq!(c.workspace + c.legs + c.envelope, 0);
    // The return began once the timeout passed after the last packet, and took its planned
    // duration plus the zero command: counted in steps, not wall time.
    let first = outs
        .iter()
        .position(|o| o.mode == Mode::Stopping || o.mode == Mode::Returning);
    let first = first.unwrap();
    let ret_steps = outs[first..].len();
    let planned = core.neutral_return().duration();
    assert!(
        ret_steps as f64 <= planned / 0.01 + 2.0,
        "{ret_steps} steps, planned {planned} s"
    );
    assert!(planned <= 10.0 + 1e-9);
    assert_eq!(outs.last().unwrap().pose, [0.0; 6]);
    let got = listen.packets();
    assert_eq!(got.len(), outs.len());
    assert_eq!(got.last().unwrap().values, [0.0; 6]);
}
