//! No allocation inside the live loop: a counting global allocator (`mca-test-support`'s,
//! counting per thread: here the loop's thread), and a sink that reads the count at its first
//! and last send of a run through ramp, cueing, a telemetry loss, the neutral return, a new ramp
//! and the final stop — with the UDP sink in the text form and the recorder writing.

use crate::common;

use common::*;
use mca_live::record::Recorder;
use mca_live::rt::{RunOptions, Sampling, SimClock, run};
use mca_live::sink::{OutputFormat, PlatformOutput, Sink, Template, TextScale, UdpSink};
use mca_live::source::MemorySource;
use mca_live::{CoreSettings, LiveError};
use mca_test_support::alloc::{assert_installed, thread_allocations};
use std::sync::atomic::AtomicBool;

/// Counts the allocations between its second and its last send.
struct Probe {
    inner: UdpSink,
    sends: u64,
    at_start: u64,
    at_end: u64,
    modes: [u64; 5],
}

impl Sink for Probe {
    fn send(&mut self, out: &PlatformOutput) -> Result<(), LiveError> {
        let r = self.inner.send(out);
        self.sends += 1;
        self.modes[out.mode as usize] += 1;
        let now = thread_allocations();
        if self.sends == 2 {
            self.at_start = now;
        }
        self.at_end = now;
        r
    }
}

#[test]
fn the_loop_does_not_allocate() {
    assert_installed();
    let cfg = cfg();
    let base = core(&cfg, 0.5, 0.2);
    let settings = CoreSettings {
        sampling: Sampling::Interpolate,
        ..base.settings().clone()
    };
    // The longitudinal core (the 6-DoF algorithm with one active channel) and the 6-DoF MPC.
    let long = mca_live::Core::new(
        &cfg,
        Box::new(mca_cueing::MpcCueing::new(&cfg).unwrap()),
        mca_live::decoder_for("generic").unwrap(),
        settings.clone(),
    )
    .unwrap();
    check(long, &cfg, "longitudinal");
    let six = mca_cueing::sixdof::SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let six = mca_live::Core::with_controller(
        mca_live::Controller::mpc(&six).unwrap(),
        mca_live::decoder_for("generic").unwrap(),
        settings,
    )
    .unwrap();
    check(six, &cfg, "six-dof");
}

/// Run `core` over ramp, cueing, a loss, the return, a new ramp and the stop, counting the
/// allocations of the loop's thread between its second and its last send.
fn check(mut core: mca_live::Core, cfg: &mca_cueing::ValidatedConfig, what: &str) {
    let s = lively(cfg, 1200);
    let pk: Vec<_> = packets(&s, false)
        .into_iter()
        .enumerate()
        .filter(|(k, _)| !(400..700).contains(k))
        .map(|(k, p)| (k as f64 * 0.01 + 0.004, p))
        .collect();
    let listener = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let template =
        Template::parse("A{l1}B{l2}C{l3}D{l4}E{l5}F{l6}X{x}P{pitch}\\n", (0, 65535)).unwrap();
    let mut probe = Probe {
        inner: UdpSink::new(
            listener.local_addr().unwrap(),
            OutputFormat::Text(template, TextScale::default()),
        )
        .unwrap(),
        sends: 0,
        at_start: 0,
        at_end: 0,
        modes: [0; 5],
    };
    let dir = std::env::temp_dir().join(format!("mca-live-alloc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("rec-{what}.csv"));
    let mut rec = Recorder::create(&path, 0.01, true, "alloc test").unwrap();
    let clock = SimClock::new();
    let mut src = MemorySource::timed(&clock, pk);
    let mut c = clock.clone();
    let opts = RunOptions {
        duration: Some(11.0),
        status_every: 1.0,
        ..RunOptions::default()
    };
    let mut statuses = 0;
    let rep = run(
        &mut core,
        &mut src,
        &mut probe,
        &mut c,
        Some(&mut rec),
        &opts,
        &AtomicBool::new(false),
        &mut |e| {
            if matches!(e, mca_live::rt::Event::Status(_)) {
                statuses += 1;
            }
        },
    )
    .unwrap();
    assert!(statuses >= 8);
    assert_eq!(rep.counters.losses, 1);
    assert!(
        probe.modes.iter().all(|&m| m > 0),
        "every mode ran: {:?}",
        probe.modes
    );
    assert_eq!(
        probe.at_end - probe.at_start,
        0,
        "{what}: allocations inside the loop over {} steps",
        probe.sends
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 25's paths: the sender lock and its notice, the X-Plane version check and the
/// misconfigured packets it ends with, the UDP source's sender address — no allocation per
/// packet.
#[test]
fn senders_notices_and_misconfigured_packets_do_not_allocate() {
    use mca_live::Source;
    assert_installed();
    let cfg = cfg();
    // X-Plane 12 packets of the moving built-in lap, read as X-Plane 11's.
    let lap = mca_cueing::Recording::builtin_lap(0.01).unwrap();
    let mut enc = mca_live::encoder_for("xplane", false).unwrap();
    let packets: Vec<Vec<u8>> = lap
        .samples()
        .skip(1000)
        .take(300)
        .map(|s| {
            let mut b = Vec::new();
            enc.encode(&mca_live::replay::telemetry_of_motion(&s), &mut b)
                .unwrap();
            b
        })
        .collect();
    let mut core = core_for(&cfg, "xplane11", 0.0, 0.5);
    let mut source = mca_live::source::UdpSource::bind("127.0.0.1:0".parse().unwrap()).unwrap();
    let to = source.local_addr().unwrap();
    let (a, b) = (
        std::net::UdpSocket::bind("127.0.0.1:0").unwrap(),
        std::net::UdpSocket::bind("127.0.0.1:0").unwrap(),
    );
    let mut buf = vec![0u8; mca_live::source::MAX_DATAGRAM];
    // Warm up: the first packet locks the sender in, the socket's modes are set.
    a.send_to(&packets[0], to).unwrap();
    let n = source
        .recv(&mut buf, Some(std::time::Duration::from_secs(1)))
        .unwrap()
        .unwrap();
    core.receive_from(&buf[..n], source.last_sender(), 0.0);
    let _ = source.recv(&mut buf, None);
    let mut allocated = 0;
    for (k, chunk) in packets[1..].chunks(20).enumerate() {
        for p in chunk {
            a.send_to(p, to).unwrap();
            b.send_to(p, to).unwrap();
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
        let before = thread_allocations();
        while let Ok(Some(n)) = source.recv(&mut buf, None) {
            core.receive_from(&buf[..n], source.last_sender(), 0.01 * k as f64);
            while core.take_notice().is_some() {}
        }
        allocated += thread_allocations() - before;
    }
    let c = core.counters();
    assert!(c.accepted > 5, "{c:?}");
    assert!(c.other_sender > 100, "{c:?}");
    assert!(
        c.misconfigured > 250,
        "the version check decided early: {c:?}"
    );
    assert_eq!(allocated, 0, "allocations while receiving");
}
