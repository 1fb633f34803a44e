//! `mca_live::setup::ControllerSpec` and `mca_live::session`: the controller of the live
//! commands' options, and the checks and the sender of `mca send` and `mca bench-live`.

use mca_cueing::sixdof::SixDofConfig;
use mca_cueing::{AlgorithmKind, Channel, CueingConfig, CueingError, Recording, SolverKind};
use mca_live::session::{BenchSpec, LoopSettings, SendSpec};
use mca_live::setup::{ControllerSpec, Overrides};
use mca_live::{ChannelSet, LiveError, OutputKind};
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// A file `name` with `text` in a fresh directory of this test process.
fn file(name: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mca-live-session-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn spec(config: Option<&Path>, np: usize, nc: usize) -> ControllerSpec<'_> {
    ControllerSpec {
        config,
        channels: None,
        overrides: Overrides {
            np: Some(np),
            nc: Some(nc),
            ..Overrides::default()
        },
        algorithm: AlgorithmKind::Mpc,
        washout_config: None,
    }
}

#[test]
fn the_overrides_set_every_channel_and_their_horizons_are_checked_per_channel() {
    let mut notes = Vec::new();
    let s = ControllerSpec {
        overrides: Overrides {
            solver: Some(SolverKind::Clarabel),
            ..spec(None, 60, 3).overrides
        },
        ..spec(None, 60, 3)
    };
    let cfg = s.six_config(None, &mut |n| notes.push(n)).unwrap();
    for c in Channel::ALL {
        let ch = cfg.channel(c);
        assert_eq!(
            (ch.np(), ch.nc(), ch.solver()),
            (60, 3, SolverKind::Clarabel),
            "{c}"
        );
    }
    // Only --nc, above a channel's Np: refused naming the channel and the configuration.
    let mut six = SixDofConfig::default();
    six.get_mut(Channel::Lateral).np = 5;
    let p = file("six.toml", &six.to_toml_string());
    let only_nc = ControllerSpec {
        overrides: Overrides {
            nc: Some(8),
            ..Overrides::default()
        },
        ..spec(Some(&p), 1, 1)
    };
    let e = only_nc.six_config(Some(six), &mut |_| {}).unwrap_err();
    let text = e.to_string();
    assert!(
        matches!(e, LiveError::Cueing(CueingError::HorizonFlags { .. })),
        "{text}"
    );
    assert!(
        text.contains(&format!("the lateral channel of --config {}", p.display())),
        "{text}"
    );
}

#[test]
fn the_file_and_the_flags_choose_the_controller() {
    let long = file("long.toml", &CueingConfig::default().to_toml_string());
    let mut notes = Vec::new();
    let b = spec(Some(&long), 60, 3)
        .build(&mut |n| notes.push(n))
        .unwrap();
    assert_eq!(b.channels, ChannelSet::Longitudinal);
    assert_eq!(b.controller.active(), [true, false, false, false]);
    assert!(
        notes
            .iter()
            .any(|n| n.contains("is a longitudinal configuration")),
        "{notes:?}"
    );
    let six = spec(None, 60, 3).build(&mut |_| {}).unwrap();
    assert_eq!(
        (six.channels, six.controller.active()),
        (ChannelSet::Six, [true; 4])
    );
    let w = ControllerSpec {
        algorithm: AlgorithmKind::Washout,
        ..spec(None, 60, 3)
    };
    let w = w.build(&mut |_| {}).unwrap();
    assert_ne!(w.controller.name(), six.controller.name());
    // A washout file without the washout is refused before anything is read.
    let stray = ControllerSpec {
        washout_config: Some(Path::new("/nonexistent/w.toml")),
        ..spec(None, 60, 3)
    };
    let e = stray.build(&mut |_| {}).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--washout-config is only used with --algorithm washout"
    );
    // With the washout, the missing file is the error.
    let missing = ControllerSpec {
        algorithm: AlgorithmKind::Washout,
        ..stray
    };
    let e = missing.build(&mut |_| {}).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/w.toml"), "{e}");
}

fn send_spec(to: std::net::SocketAddr) -> SendSpec<'static> {
    SendSpec {
        to,
        format: "generic",
        specific_force: false,
        rate: 1000.0,
        speed: 1.0,
        repeat: 2,
        duration: None,
    }
}

#[test]
fn the_sender_checks_its_options_in_order() {
    let to = "127.0.0.1:9".parse().unwrap();
    let err = |s: SendSpec<'_>| s.encoder().map(|_| ()).unwrap_err().to_string();
    let slow = SendSpec {
        rate: 5.0,
        repeat: 0,
        ..send_spec(to)
    };
    assert_eq!(err(slow), "--rate must be in [10, 10000] Hz, got 5");
    let never = SendSpec {
        repeat: 0,
        ..send_spec(to)
    };
    assert_eq!(err(never), "--repeat must be ≥ 1");
    let sf = SendSpec {
        format: "outsim",
        specific_force: true,
        ..send_spec(to)
    };
    assert_eq!(
        err(sf),
        "--specific-force is only used with --format generic"
    );
    assert!(send_spec(to).encoder().is_ok());
}

/// Every sample of every repeat arrives, and the report counts what was sent.
#[test]
fn the_sender_sends_every_sample_of_every_repeat() {
    let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
    rx.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let s = send_spec(rx.local_addr().unwrap());
    let lap = Recording::builtin_lap(1e-3).unwrap().truncated(15).unwrap();
    let mut said = Vec::new();
    let mut enc = s.encoder().unwrap();
    let r = s
        .send(enc.as_mut(), &lap, &AtomicBool::new(false), &mut |l| {
            said.push(l)
        })
        .unwrap();
    assert_eq!((r.packets, r.errors), (30, 0));
    let mut buf = [0u8; 2048];
    for k in 0..30 {
        rx.recv(&mut buf)
            .unwrap_or_else(|e| panic!("datagram {k}: {e}"));
    }
    assert_eq!(said.len(), 1);
    assert!(said[0].starts_with("send: builtin-lap (15 samples at 1000 Hz, 0.0 s, 2 times) to"));
    assert!(r.line().starts_with("sent 30 packets in "), "{}", r.line());
}

#[test]
fn the_bench_checks_its_duration_and_telemetry_rate() {
    let ok = BenchSpec {
        duration: 5.0,
        telemetry_rate: 100.0,
        output: OutputKind::Pose,
        range: "0:65535",
        serial_pty: false,
        baud: 115_200,
        json: false,
        settings: LoopSettings {
            safety: Default::default(),
            spin_us: 1000,
            late_ms: 1.0,
            status_interval: 5.0,
            rt_priority: None,
        },
    };
    assert!(ok.check().is_ok());
    for d in [0.0, -1.0, 3600.5, f64::NAN] {
        let e = BenchSpec { duration: d, ..ok }.check().unwrap_err();
        assert_eq!(e.to_string(), "--duration must be in (0, 3600] s");
    }
    for r in [5.0, 1000.5, f64::INFINITY] {
        let e = BenchSpec {
            telemetry_rate: r,
            ..ok
        };
        let e = e.check().unwrap_err();
        assert_eq!(e.to_string(), "--telemetry-rate must be in [10, 1000] Hz");
    }
}
