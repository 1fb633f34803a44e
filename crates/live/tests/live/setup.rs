//! `mca_live::setup` and `mca_live::bench_rig`: what the live commands set up from their
//! options, checked against what each option means.

use mca_cueing::sixdof::SixDofConfig;
use mca_cueing::{Channel, CueingConfig, ReferenceMode, SolverKind, WashoutConfig};
use mca_live::bench_rig::{Platform, game_drive, spawn_game};
use mca_live::rt::{LoopMode, SenderFilter};
use mca_live::setup::{
    self, Built, Chosen, DEFAULT_BAUD, DEFAULT_TEMPLATE, Destination, Overrides, read_config,
};
use mca_live::sink::{OutputFormat, OutputKind, TextScale};
use mca_live::{ChannelSet, LiveError, PlatformOutput};
use mca_test_support::error_chain as chain;
use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A file `name` with `text` in a fresh directory of this test process.
fn file(name: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mca-live-setup-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn destinations_parse_to_what_they_name_and_print_back() {
    let udp: Destination = "127.0.0.1:5555".parse().unwrap();
    assert_eq!(udp, Destination::Udp("127.0.0.1:5555".parse().unwrap()));
    assert_eq!(udp.to_string().parse::<Destination>().unwrap(), udp);
    let v6: Destination = "[::1]:7".parse().unwrap();
    assert_eq!(v6, Destination::Udp("[::1]:7".parse().unwrap()));
    let d = "serial:/dev/ttyUSB0".parse::<Destination>().unwrap();
    let default = Destination::Serial {
        path: "/dev/ttyUSB0".into(),
        baud: DEFAULT_BAUD,
    };
    assert_eq!(d, default);
    // The last `@` separates the baud rate: a path may hold one.
    let at = "serial:/dev/odd@name@9600".parse::<Destination>().unwrap();
    assert_eq!(
        at,
        Destination::Serial {
            path: "/dev/odd@name".into(),
            baud: 9600
        }
    );
    assert_eq!(at.to_string(), "serial port /dev/odd@name at 9600 baud");
    for (bad, says) in [
        (
            "serial:/dev/ttyUSB0@0",
            "`0` in `serial:/dev/ttyUSB0@0` is not a baud rate",
        ),
        (
            "serial:/dev/x@fast",
            "`fast` in `serial:/dev/x@fast` is not a baud rate",
        ),
        ("serial:@9600", "`serial:@9600` names no serial port"),
        ("serial:", "`serial:` names no serial port"),
        (
            "localhost:80",
            "`localhost:80` is neither IP:PORT (UDP) nor serial:PATH[@BAUD]",
        ),
    ] {
        let e = bad.parse::<Destination>().unwrap_err();
        assert!(matches!(e, LiveError::Arguments { .. }), "{bad}: {e:?}");
        assert!(e.to_string().starts_with(says), "{bad}: {e}");
    }
}

#[test]
fn a_serial_destination_refuses_a_rate_its_baud_rate_cannot_carry() {
    // A text frame of the default template is far more than 10 bytes: 300 baud carries 30
    // bytes a second, not a frame every 10 ms.
    let format =
        setup::output_format(OutputKind::Text, None, "0:65535", TextScale::default()).unwrap();
    let d = Destination::Serial {
        path: "/nonexistent/port".into(),
        baud: 300,
    };
    let e = d.open(format, 0.01).err().expect("refused");
    assert!(
        matches!(e, LiveError::Option { option: "--to", .. }),
        "{e:?}"
    );
    assert!(chain(&e).starts_with("--to: "), "{}", chain(&e));
}

#[test]
fn sender_filters_take_an_ip_with_or_without_a_port() {
    let ip: IpAddr = "192.168.1.7".parse().unwrap();
    assert_eq!(
        "192.168.1.7".parse::<SenderFilter>().unwrap(),
        SenderFilter::Only(ip, None)
    );
    assert_eq!(
        "192.168.1.7:20777".parse::<SenderFilter>().unwrap(),
        SenderFilter::Only(ip, Some(20777))
    );
    assert_eq!(
        "[::1]:9".parse::<SenderFilter>().unwrap(),
        SenderFilter::Only("::1".parse().unwrap(), Some(9))
    );
    let e = "game-pc".parse::<SenderFilter>().unwrap_err();
    assert_eq!(
        e.to_string(),
        "`game-pc` is neither an IP address nor IP:PORT"
    );
}

#[test]
fn output_formats_follow_the_kind_and_name_the_option_they_refuse() {
    let s = TextScale::default();
    assert!(matches!(
        setup::output_format(OutputKind::Pose, None, "0:1", s).unwrap(),
        OutputFormat::Pose
    ));
    assert!(matches!(
        setup::output_format(OutputKind::Legs, None, "not a range", s).unwrap(),
        OutputFormat::Legs
    ));
    let e = setup::output_format(OutputKind::Pose, Some("{x}"), "0:1", s).unwrap_err();
    assert_eq!(e.to_string(), "--template is only used with --output text");
    // The default template, parsed with the range, is what no --template gives.
    let OutputFormat::Text(t, _) =
        setup::output_format(OutputKind::Text, None, "0:1023", s).unwrap()
    else {
        panic!("text")
    };
    let expected = mca_live::Template::parse(DEFAULT_TEMPLATE, (0, 1023)).unwrap();
    assert_eq!(format!("{t:?}"), format!("{expected:?}"));
    for (kind, range, template, option) in [
        (OutputKind::Text, "9:1", None, "--range"),
        (OutputKind::Cobs, "x", None, "--range"),
        (OutputKind::Text, "0:10", Some("{nope}"), "--template"),
    ] {
        let e = setup::output_format(kind, template, range, s).unwrap_err();
        let LiveError::Option { option: o, .. } = e else {
            panic!("{e:?}")
        };
        assert_eq!(o, option);
    }
    assert!(matches!(
        setup::output_format(OutputKind::Cobs, None, "0:4095", s).unwrap(),
        OutputFormat::Cobs(_)
    ));
}

#[test]
fn run_options_check_their_ranges_and_keep_late_in_seconds() {
    let o = setup::run_options(LoopMode::LockStep, Some(3.0), true, 0.0, 2.5).unwrap();
    assert_eq!(o.mode, LoopMode::LockStep);
    assert_eq!(o.duration, Some(3.0));
    assert!(o.once);
    assert_eq!(o.status_every, 0.0);
    assert!((o.late_after - 2.5e-3).abs() < 1e-15);
    for d in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = setup::run_options(LoopMode::FixedRate, Some(d), false, 5.0, 1.0).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("--duration must be finite and > 0 s"),
            "{e}"
        );
    }
    let e = setup::run_options(LoopMode::FixedRate, None, false, -1.0, 1.0).unwrap_err();
    assert_eq!(e.to_string(), "--status-interval must be ≥ 0 s");
    let e = setup::run_options(LoopMode::FixedRate, None, false, 5.0, f64::NAN).unwrap_err();
    assert_eq!(e.to_string(), "--late-ms must be ≥ 0");
}

#[test]
fn a_configuration_file_is_read_as_the_kind_it_is() {
    let six = file("six.toml", &SixDofConfig::default().to_toml_string());
    let long = file("long.toml", &CueingConfig::default().to_toml_string());
    assert_eq!(read_config(&six).unwrap(), Some(SixDofConfig::default()));
    assert_eq!(read_config(&long).unwrap(), None);
    // A 6-DoF file with a mistake in a channel table: the 6-DoF reader's error, naming it.
    let typo =
        SixDofConfig::default()
            .to_toml_string()
            .replacen("[lateral]", "[lateral]\nnp_typo = 3", 1);
    let typo = file("typo.toml", &typo);
    let e = read_config(&typo).unwrap_err();
    let LiveError::Config { context, .. } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(context, &format!("--config {}", typo.display()));
    assert!(chain(&e).contains("np_typo"), "{}", chain(&e));
    let junk = file("junk.toml", "np = \"many\"\n");
    let e = read_config(&junk).unwrap_err();
    assert!(
        e.to_string().ends_with("(read as a longitudinal configuration: it has no [longitudinal], [lateral], [vertical] or [yaw] table)"),
        "{e}"
    );
}

#[test]
fn the_channels_follow_the_file_and_a_contradicting_flag_is_refused() {
    let six = file("choose-six.toml", &SixDofConfig::default().to_toml_string());
    let long = file(
        "choose-long.toml",
        &CueingConfig::default().to_toml_string(),
    );
    let notes = std::cell::RefCell::new(Vec::new());
    let mut note = |n: String| notes.borrow_mut().push(n);
    assert!(matches!(
        setup::choose(None, None, &mut note).unwrap(),
        Chosen::Six(None)
    ));
    assert!(matches!(
        setup::choose(None, Some(ChannelSet::Longitudinal), &mut note).unwrap(),
        Chosen::Longitudinal
    ));
    assert!(matches!(
        setup::choose(Some(&six), Some(ChannelSet::Six), &mut note).unwrap(),
        Chosen::Six(Some(_))
    ));
    assert!(notes.borrow().is_empty());
    assert!(matches!(
        setup::choose(Some(&long), Some(ChannelSet::Longitudinal), &mut note).unwrap(),
        Chosen::Longitudinal
    ));
    assert!(
        notes.borrow().is_empty(),
        "--channels longitudinal chose it: no note"
    );
    assert!(matches!(
        setup::choose(Some(&long), None, &mut note).unwrap(),
        Chosen::Longitudinal
    ));
    let notes = notes.into_inner();
    assert_eq!(notes.len(), 1);
    assert!(
        notes[0].contains("cueing surge and pitch alone"),
        "{}",
        notes[0]
    );
    let e = setup::choose(Some(&six), Some(ChannelSet::Longitudinal), &mut |_| {}).unwrap_err();
    assert!(e.to_string().ends_with("is a 6-DoF configuration"), "{e}");
    let e = setup::choose(Some(&long), Some(ChannelSet::Six), &mut |_| {}).unwrap_err();
    assert!(e.to_string().ends_with("is a longitudinal one"), "{e}");
}

#[test]
fn overrides_set_what_they_name_and_say_what_a_reference_turns_off() {
    let base = SixDofConfig::default();
    let mut ch = base.get(Channel::Lateral).clone();
    let mut notes = Vec::new();
    Overrides::default().apply(&mut ch, Channel::Lateral, &mut |n| notes.push(n));
    assert_eq!(
        &ch,
        base.get(Channel::Lateral),
        "no override changes nothing"
    );
    let o = Overrides {
        np: Some(40),
        nc: Some(4),
        solver: Some(SolverKind::Clarabel),
        reference: None,
    };
    o.apply(&mut ch, Channel::Lateral, &mut |n| notes.push(n));
    assert_eq!((ch.np, ch.nc, ch.solver), (40, 4, SolverKind::Clarabel));
    assert!(notes.is_empty());
    ch.transient_hz = Some(0.5);
    let r = Overrides {
        reference: Some(ReferenceMode::Vehicle),
        ..Overrides::default()
    };
    r.apply(&mut ch, Channel::Lateral, &mut |n| notes.push(n));
    assert_eq!(ch.reference, ReferenceMode::Vehicle);
    assert_eq!(ch.transient_hz, None);
    assert_eq!(notes.len(), 1);
    assert!(
        notes[0].starts_with("note: --reference vehicle on the lateral channel: ")
            && notes[0].contains("transient_hz"),
        "{}",
        notes[0]
    );
}

#[test]
fn built_controllers_cue_the_channels_of_their_configuration() {
    let six = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let b = Built::six(&six, None).unwrap();
    assert_eq!(b.channels, ChannelSet::Six);
    assert_eq!(b.dt, six.dt());
    assert_eq!(b.controller.active(), [true; 4]);
    assert_eq!(&b.geometry, six.geometry());
    let w = Built::six(&six, Some(&WashoutConfig::default())).unwrap();
    assert_ne!(w.controller.name(), b.controller.name());
    let mut long = CueingConfig::default();
    (long.np, long.nc) = (60, 3);
    let long = long.validate().unwrap();
    let l = Built::longitudinal(&long, None).unwrap();
    assert_eq!(l.channels, ChannelSet::Longitudinal);
    assert_eq!(l.controller.active(), [true, false, false, false]);
    assert_eq!(l.dt, long.dt());
    let lw = Built::longitudinal(&long, Some(&WashoutConfig::default())).unwrap();
    assert_eq!(lw.controller.active(), [true, false, false, false]);
}

#[test]
fn the_udp_platform_counts_every_output_its_sink_sends() {
    let done = Arc::new(AtomicBool::new(false));
    let mut platform = Platform::udp(done.clone()).unwrap();
    assert!(
        platform
            .to
            .parse::<SocketAddr>()
            .unwrap()
            .ip()
            .is_loopback()
    );
    let mut sink = platform.sink(OutputFormat::Pose).unwrap();
    assert!(
        platform.sink(OutputFormat::Pose).is_err(),
        "the sink is taken once"
    );
    for step in 0..7 {
        sink.send(&PlatformOutput {
            step,
            ..PlatformOutput::default()
        })
        .unwrap();
    }
    std::thread::sleep(Duration::from_millis(100));
    done.store(true, Ordering::SeqCst);
    assert_eq!(platform.finish(), (7, 0));
}

#[cfg(unix)]
#[test]
fn the_pty_platform_counts_cobs_frames_and_refuses_datagram_packets() {
    let done = Arc::new(AtomicBool::new(false));
    let e = Platform::pty(&OutputFormat::Pose, 115_200, 0.01, done.clone()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "--serial-pty needs --output cobs or --output text"
    );
    let format =
        setup::output_format(OutputKind::Cobs, None, "0:4095", TextScale::default()).unwrap();
    let mut platform = Platform::pty(&format, 115_200, 0.01, done.clone()).unwrap();
    assert!(
        platform.to.ends_with("(pseudo-terminal, 115200 baud)"),
        "{}",
        platform.to
    );
    let mut sink = platform.sink(format).unwrap();
    for step in 0..5 {
        sink.send(&PlatformOutput {
            step,
            ..PlatformOutput::default()
        })
        .unwrap();
    }
    std::thread::sleep(Duration::from_millis(200));
    done.store(true, Ordering::SeqCst);
    drop(sink);
    assert_eq!(platform.finish(), (5, 0), "five whole frames, none damaged");
}

#[test]
fn the_stand_in_game_sends_its_drive_until_done() {
    let lap = game_drive(false, 100.0).unwrap();
    assert!((lap.duration() - mca_cueing::recording::lap::LAP_DURATION).abs() < 0.02);
    let long = game_drive(true, 50.0).unwrap();
    assert!((long.dt() - 0.02).abs() < 1e-12);
    let listen = UdpSocket::bind("127.0.0.1:0").unwrap();
    listen
        .set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    let done = Arc::new(AtomicBool::new(false));
    let game = spawn_game(lap, 1.0, listen.local_addr().unwrap(), done.clone());
    let mut buf = [0u8; 2048];
    let mut got = 0u64;
    let start = Instant::now();
    while got < 10 && start.elapsed() < Duration::from_secs(5) {
        if listen.recv(&mut buf).is_ok() {
            got += 1;
        }
    }
    assert_eq!(got, 10, "the game's first packets arrive");
    done.store(true, Ordering::SeqCst);
    let sent = game.join().unwrap().unwrap();
    assert!(sent >= got, "sent {sent}, received {got}");
    assert!(
        sent < 10_000,
        "stopped by done, not by the repeated drive: {sent}"
    );
}
