//! Issue 25: F1 25, misconfiguration, drop reasons, one sender, SimTools-style templates.
//!
//! Fixtures of independent open-source implementations, written by `fixtures/make_issue25.py`:
//! - `fixtures/f1_25_motion.hex`: two `PacketMotionData` of the `f1-packets` 2025.1.1 Python
//!   package (PyPI; `f1/packets.py`, `PacketHeader`, `CarMotionData`, `PacketMotionData`), format
//!   2025, player car 3, level, g-forces (lat 0.2, long 0.5, vert 1.0), 50 ms apart, the second
//!   yawed 0.025 rad to the right.
//! - `fixtures/f1_26_motion.hex`: the same from `f1-packets` 2026.1.1 (format 2026: 24 cars,
//!   `int16` g-forces, 1325 bytes).
//! - `fixtures/lfs_outsim_id.hex`, `lfs_outsim2_d.hex`, `lfs_outsim2_e.hex`: `OutSimPack` with
//!   `ID = 7` and `OutSimPack2` with `OutSim Opts` d (header, time, main) and e (ID, time, main),
//!   68 bytes each, from `lfs-insim` 0.9.0 (PyPI; `lfs_insim/packets/_outsim.py`, `OutSimPack`,
//!   `OutSimPack2`, `OSO`): `AngVel` (0, 0, −0.5), `Pitch` 0.05, `Roll` 0.02, `Accel` (1, 2, 0),
//!   `Time` 1000, 1010, 1020 ms.

use mca_cueing::channel::G;
use mca_live::formats::F1Decoder;
use mca_live::rt::Received;
use mca_live::{Decoder, LiveError};

use crate::common;
use common::fixture;

// ---------------------------------------------------------------------------------------------
// 1. F1 25 accepted, unsupported versions named.

#[test]
fn f1_25_packets_of_f1_packets_decode() {
    let packets = fixture("f1_25_motion.hex");
    assert_eq!(packets[0].len(), 1349);
    let mut d = F1Decoder::new();
    let first = d.decode(&packets[0]).unwrap().expect("a motion sample");
    assert!((first.t - 10.0).abs() < 1e-6);
    // f = g (long, lat, −vert), level: a = f + g_body = g (0.5, 0.2, 0).
    for (got, want) in first.a.iter().zip([0.5 * G, 0.2 * G, 0.0]) {
        assert!((got - want).abs() < 1e-5, "{:?}", first.a);
    }
    assert_eq!(first.w, [0.0; 3]);
    let second = d.decode(&packets[1]).unwrap().expect("a motion sample");
    // 0.025 rad to the right in 50 ms: ω_z = 0.5 rad/s (the int16 vectors: to 1e-2).
    assert!((second.w[2] - 0.5).abs() < 1e-2, "{:?}", second.w);
    assert!(second.w[0].abs() < 1e-3 && second.w[1].abs() < 1e-3);
}

#[test]
fn f1_26_and_f1_22_are_unsupported_versions_and_counted_so() {
    let f1_26 = fixture("f1_26_motion.hex");
    assert_eq!(f1_26[0].len(), 1325);
    let mut d = F1Decoder::new();
    let e = d.decode(&f1_26[0]).unwrap_err();
    assert!(
        matches!(e, LiveError::UnsupportedVersion { version: 2026, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("2025"), "{e}");
    // F1 22's header has no m_gameYear: a format before 2023 is unsupported, whatever follows.
    let mut f1_22 = fixture("f1_25_motion.hex")[0].clone();
    f1_22[..2].copy_from_slice(&2022u16.to_le_bytes());
    assert!(matches!(
        d.decode(&f1_22),
        Err(LiveError::UnsupportedVersion { version: 2022, .. })
    ));
    // A later year that keeps the layout is decoded.
    let mut later = fixture("f1_25_motion.hex")[0].clone();
    later[..2].copy_from_slice(&2027u16.to_le_bytes());
    assert!(F1Decoder::new().decode(&later).unwrap().is_some());

    let cfg = common::cfg();
    let mut core = common::core_for(&cfg, "f1", 0.0, 0.5);
    assert_eq!(
        core.receive(&f1_26[0], 0.0),
        Received::Dropped("unsupported version")
    );
    assert_eq!(
        core.receive(&f1_22, 0.01),
        Received::Dropped("unsupported version")
    );
    let c = core.counters();
    assert_eq!((c.unsupported, c.malformed, c.accepted), (2, 0, 0));
}

// ---------------------------------------------------------------------------------------------
// 2. Misconfiguration: the X-Plane version and the OutSim options checked against the packets.

/// One `DATA*` packet written field by field (X-Plane's data output, as read by ArduPilot's
/// `SIM_XPlane.cpp`): sets 1 (time), 4 (g-loads: normal 1 at rest), 16 (`rates` as given),
/// 17 (pitch, roll, true heading in degrees).
fn xplane_packet(t: f32, rates: [f32; 3], pitch: f32, roll: f32, heading: f32) -> Vec<u8> {
    let mut p = b"DATA*".to_vec();
    let mut record = |index: i32, values: [f32; 8]| {
        p.extend_from_slice(&index.to_le_bytes());
        for v in values {
            p.extend_from_slice(&v.to_le_bytes());
        }
    };
    let b = -999.0;
    record(1, [t, t, t, t, b, b, b, b]);
    record(4, [0.0, 0.0, b, b, 1.0, 0.0, 0.0, b]);
    record(16, [rates[0], rates[1], rates[2], b, b, b, b, b]);
    record(17, [pitch, roll, heading, heading, b, b, b, b]);
    p
}

/// 1 s at 100 Hz of an aircraft rolling, pitching and turning (φ = 10° sin 2t, θ = 5° sin 1.4t,
/// ψ̇ = 20°/s), as X-Plane 12 (`v12`: P, Q, R in deg/s) or X-Plane 11 (Q, P, R in rad/s) sends it.
fn manoeuvre(v12: bool, still: bool) -> Vec<Vec<u8>> {
    let k = if still { 0.0 } else { 1.0 };
    (0..100)
        .map(|i| {
            let t = 0.01 * f64::from(i);
            let (phi, phi_dot) = (k * 0.1745 * (2.0 * t).sin(), k * 0.349 * (2.0 * t).cos());
            let (theta, theta_dot) = (k * 0.0873 * (1.4 * t).sin(), k * 0.1222 * (1.4 * t).cos());
            let psi_dot = k * 20f64.to_radians();
            let psi = (1.0 + psi_dot * t).rem_euclid(std::f64::consts::TAU);
            let p = phi_dot - psi_dot * theta.sin();
            let q = theta_dot * phi.cos() + psi_dot * phi.sin() * theta.cos();
            let r = -theta_dot * phi.sin() + psi_dot * phi.cos() * theta.cos();
            let rates = if v12 {
                [p, q, r].map(|x| x.to_degrees() as f32)
            } else {
                [q as f32, p as f32, r as f32]
            };
            xplane_packet(
                t as f32,
                rates,
                theta.to_degrees() as f32,
                phi.to_degrees() as f32,
                psi.to_degrees() as f32,
            )
        })
        .collect()
}

/// The index of the first misconfigured packet and its fix, after checking that every packet
/// before it decoded.
fn first_misconfigured(input: &str, packets: &[Vec<u8>]) -> Option<(usize, &'static str)> {
    let mut d = mca_live::decoder_for(input).unwrap();
    for (i, p) in packets.iter().enumerate() {
        match d.decode(p) {
            Ok(Some(_)) => {}
            Err(LiveError::Misconfigured { format, fix }) => {
                assert_eq!(format, input);
                // Every later packet too.
                for q in &packets[i..] {
                    assert!(matches!(d.decode(q), Err(LiveError::Misconfigured { .. })));
                }
                return Some((i, fix));
            }
            other => panic!("{input}, packet {i}: {other:?}"),
        }
    }
    None
}

#[test]
fn xplane_version_is_identified_from_the_packets() {
    let (xp12, xp11) = (manoeuvre(true, false), manoeuvre(false, false));
    // The right input: never refused, and the rates are right.
    assert_eq!(first_misconfigured("xplane", &xp12), None);
    assert_eq!(first_misconfigured("xplane11", &xp11), None);
    let mut d = mca_live::decoder_for("xplane").unwrap();
    let s = d.decode(&xp12[0]).unwrap().unwrap();
    assert!((s.w[0] - 0.349).abs() < 1e-4 && (s.w[2] - 20f64.to_radians()).abs() < 1e-3);
    // XP12 read as XP11 (rates 57× too large) and XP11 as XP12 (57× too small): refused within
    // CHECK_PACKETS + 1 packets, naming the other input.
    let (i, fix) = first_misconfigured("xplane11", &xp12).expect("XP12 as xplane11 detected");
    assert!(
        i <= mca_live::formats::xplane::CHECK_PACKETS as usize + 1,
        "{i}"
    );
    assert!(fix.ends_with("use --input xplane"), "{fix}");
    let (i, fix) = first_misconfigured("xplane", &xp11).expect("XP11 as xplane detected");
    assert!(
        i <= mca_live::formats::xplane::CHECK_PACKETS as usize + 1,
        "{i}"
    );
    assert!(fix.ends_with("use --input xplane11"), "{fix}");
    // At rest both readings agree: nothing is decided.
    assert_eq!(
        first_misconfigured("xplane11", &manoeuvre(true, true)),
        None
    );
}

#[test]
fn xplane_encoders_round_trip_the_built_in_lap_without_a_false_alarm() {
    let lap = mca_cueing::Recording::builtin_lap(0.01).unwrap();
    for name in ["xplane", "xplane11"] {
        let mut e = mca_live::encoder_for(name, false).unwrap();
        let mut d = mca_live::decoder_for(name).unwrap();
        let mut buf = Vec::new();
        for s in lap.samples() {
            e.encode(&mca_live::replay::telemetry_of_motion(&s), &mut buf)
                .unwrap();
            assert!(d.decode(&buf).unwrap().is_some(), "{name} at t = {}", s.t);
        }
    }
}

#[test]
fn a_misconfigured_input_stops_the_loop_at_neutral() {
    use mca_live::rt::{Notice, RunOptions, SimClock, run};
    let cfg = common::cfg();
    let mut core = common::core_for(&cfg, "xplane11", 0.0, 0.5);
    let clock = SimClock::new();
    let packets: Vec<(f64, Vec<u8>)> = manoeuvre(true, false)
        .into_iter()
        .enumerate()
        .map(|(i, p)| (0.01 * i as f64, p))
        .collect();
    let mut source = mca_live::source::MemorySource::timed(&clock, packets);
    let mut sink = mca_live::sink::MemorySink::default();
    let mut notices = Vec::new();
    let rep = run(
        &mut core,
        &mut source,
        &mut sink,
        &mut clock.clone(),
        None,
        &RunOptions {
            duration: Some(30.0),
            ..RunOptions::default()
        },
        &std::sync::atomic::AtomicBool::new(false),
        &mut |e| {
            if let mca_live::rt::Event::Notice(n) = e {
                notices.push(n);
            }
        },
    )
    .unwrap();
    assert!(rep.finished);
    assert!(rep.elapsed < 15.0, "stopped early: {}", rep.elapsed);
    let fix = core.stopped_misconfigured().expect("stopped for it");
    assert!(fix.contains("--input xplane"), "{fix}");
    assert!(rep.counters.misconfigured >= u64::from(mca_live::rt::MISCONFIGURED_STOP));
    assert!(matches!(
        notices[0],
        Notice::Misconfigured {
            format: "xplane11",
            ..
        }
    ));
    assert!(notices.contains(&Notice::StoppingMisconfigured));
    assert_eq!(sink.outputs.last().unwrap().pose, [0.0; 6], "at neutral");
}

#[test]
fn outsim_options_are_checked_against_the_packets_of_lfs_insim() {
    let classic_id = fixture("lfs_outsim_id.hex");
    let pack2_d = fixture("lfs_outsim2_d.hex");
    let pack2_e = fixture("lfs_outsim2_e.hex");
    let decode = |name: &str, p: &[u8]| mca_live::decoder_for(name).unwrap().decode(p);
    // Each read with its own options gives the same sample.
    let want = decode("outsim:id", &classic_id[0]).unwrap().unwrap();
    assert_eq!(want.t, 1.0);
    let [phi, theta] = want.attitude.unwrap();
    assert!((phi - 0.02).abs() < 1e-7 && (theta - 0.05).abs() < 1e-7);
    assert!((want.w[2] - 0.5 * 0.02f64.cos() * 0.05f64.cos()).abs() < 1e-3);
    assert_eq!(decode("outsim2:d", &pack2_d[0]).unwrap().unwrap(), want);
    assert_eq!(decode("outsim2:e", &pack2_e[0]).unwrap().unwrap(), want);
    assert_eq!(
        decode("outsim", &classic_id[0][..64]).unwrap().unwrap(),
        want
    );
    // The wrong options are refused, naming the option that reads them.
    let refused = |name: &str, p: &[u8]| match decode(name, p) {
        Err(LiveError::Misconfigured { fix, .. }) => fix,
        other => panic!("{name}: {other:?}"),
    };
    let fix = refused("outsim", &classic_id[0]);
    assert!(
        fix.contains("--input outsim:id") && fix.contains("--input outsim2:e"),
        "{fix}"
    );
    assert_eq!(refused("outsim", &pack2_e[0]), fix, "the same ambiguity");
    assert!(refused("outsim", &pack2_d[0]).contains("--input outsim2:"));
    assert!(refused("outsim2:e", &pack2_d[0]).contains("LFST"));
    assert!(refused("outsim2:d", &pack2_e[0]).contains("LFST"));
    assert!(refused("outsim:id", &classic_id[0][..64]).contains("--input outsim"));
}

// ---------------------------------------------------------------------------------------------
// 3. Every dropped packet counted by its reason.

#[test]
fn every_drop_is_counted_by_its_reason() {
    use mca_live::generic::GenericEncoder;
    use mca_live::{Encoder, Telemetry};
    let cfg = common::cfg();
    let mut core = common::core(&cfg, 0.0, 0.5);
    let mut enc = GenericEncoder::default();
    let packet = |t: f64, a: f64| {
        let mut b = Vec::new();
        GenericEncoder::default()
            .encode(
                &Telemetry {
                    t,
                    a: [a, 0.0, 0.0],
                    ..Telemetry::default()
                },
                &mut b,
            )
            .unwrap();
        b
    };
    let mut good = Vec::new();
    enc.encode(&Telemetry::default(), &mut good).unwrap();
    let a: std::net::SocketAddr = "127.0.0.1:5000".parse().unwrap();
    let b: std::net::SocketAddr = "127.0.0.1:5001".parse().unwrap();
    let from = |core: &mut mca_live::Core, p: &[u8], s, now| core.receive_from(p, Some(s), now);
    assert_eq!(
        from(&mut core, &packet(1.0, 0.0), a, 0.0),
        Received::Accepted
    );
    assert_eq!(
        from(&mut core, &good[..10], a, 0.01),
        Received::Dropped("truncated")
    );
    let mut bad_magic = packet(1.1, 0.0);
    bad_magic[0] = b'X';
    assert_eq!(
        from(&mut core, &bad_magic, a, 0.02),
        Received::Dropped("malformed")
    );
    // a_x (offset 24 of the generic packet) NaN.
    let mut nan = packet(1.2, 0.0);
    nan[24..32].copy_from_slice(&f64::NAN.to_le_bytes());
    assert_eq!(
        from(&mut core, &nan, a, 0.03),
        Received::Dropped("non-finite")
    );
    let mut v2 = packet(1.3, 0.0);
    v2[4] = 2;
    assert_eq!(
        from(&mut core, &v2, a, 0.04),
        Received::Dropped("unsupported version")
    );
    assert_eq!(
        from(&mut core, &packet(0.5, 0.0), a, 0.05),
        Received::Dropped("out of order")
    );
    assert_eq!(
        from(&mut core, &packet(1.4, 0.0), b, 0.06),
        Received::Dropped("other sender")
    );
    let c = *core.counters();
    assert_eq!(
        c.drop_reasons().map(|(_, n)| n),
        [1, 1, 1, 1, 0, 1, 1],
        "{:?}",
        c.drop_reasons()
    );
    assert_eq!(c.dropped(), 6);
    assert_eq!(c.packets, 7);
    // The names are the ones Received::Dropped gives.
    let names = c.drop_reasons().map(|(name, _)| name);
    for r in [
        "truncated",
        "malformed",
        "non-finite",
        "unsupported version",
        "out of order",
        "other sender",
    ] {
        assert!(names.contains(&r), "{r}");
    }
}

// ---------------------------------------------------------------------------------------------
// 4. One sender; a send that is refused.

#[test]
fn the_first_sender_is_locked_in_until_its_telemetry_is_lost() {
    use mca_live::rt::{Notice, SenderFilter};
    let cfg = common::cfg();
    let mut core = common::core(&cfg, 0.0, 0.5);
    let packets = common::packets(&common::drive(&cfg, 200), false);
    let a: std::net::SocketAddr = "10.0.0.2:20777".parse().unwrap();
    let b: std::net::SocketAddr = "10.0.0.3:20777".parse().unwrap();
    assert_eq!(
        core.receive_from(&packets[0], Some(a), 0.0),
        Received::Accepted
    );
    assert_eq!(core.sender(), Some(a));
    // Another sender, interleaved: dropped, told once.
    for k in 1..20 {
        let now = 0.01 * k as f64;
        assert_eq!(
            core.receive_from(&packets[k], Some(b), now),
            Received::Dropped("other sender")
        );
        assert_eq!(
            core.receive_from(&packets[k], Some(a), now),
            Received::Accepted
        );
    }
    assert_eq!(core.counters().other_sender, 19);
    assert_eq!(
        core.take_notice(),
        Some(Notice::OtherSender {
            from: b,
            locked: Some(a)
        })
    );
    assert_eq!(core.take_notice(), None, "told once");
    // A's telemetry lost (0.5 s): the next sender is taken (a restarted game, a new port).
    assert_eq!(
        core.receive_from(&packets[20], Some(b), 1.0),
        Received::Accepted
    );
    assert_eq!(core.sender(), Some(b));
    assert_eq!(
        core.receive_from(&packets[21], Some(a), 1.01),
        Received::Dropped("other sender")
    );

    // --from: only that address (any port with an IP alone).
    let mut core = common::core(&cfg, 0.0, 0.5);
    core.set_sender(SenderFilter::Only(b.ip(), None));
    assert_eq!(
        core.receive_from(&packets[0], Some(a), 0.0),
        Received::Dropped("other sender")
    );
    assert_eq!(
        core.take_notice(),
        Some(Notice::OtherSender {
            from: a,
            locked: None
        })
    );
    let b2: std::net::SocketAddr = "10.0.0.3:5555".parse().unwrap();
    assert_eq!(
        core.receive_from(&packets[1], Some(b2), 0.01),
        Received::Accepted
    );
    let mut core = common::core(&cfg, 0.0, 0.5);
    core.set_sender(SenderFilter::Only(b.ip(), Some(b.port())));
    assert_eq!(
        core.receive_from(&packets[0], Some(b2), 0.0),
        Received::Dropped("other sender")
    );
    assert_eq!(
        core.receive_from(&packets[1], Some(b), 0.01),
        Received::Accepted
    );
}

#[test]
fn two_udp_senders_on_one_port_are_not_mixed() {
    use mca_live::Source;
    use mca_live::source::UdpSource;
    let mut source = UdpSource::bind("127.0.0.1:0".parse().unwrap()).unwrap();
    let to = source.local_addr().unwrap();
    let cfg = common::cfg();
    let mut core = common::core(&cfg, 0.0, 0.5);
    let packets = common::packets(&common::drive(&cfg, 20), false);
    let game = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let other = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut buf = [0u8; 2048];
    for (k, p) in packets.iter().enumerate() {
        game.send_to(p, to).unwrap();
        other.send_to(p, to).unwrap();
        for _ in 0..2 {
            let n = source
                .recv(&mut buf, Some(std::time::Duration::from_secs(1)))
                .unwrap()
                .expect("a datagram");
            core.receive_from(&buf[..n], source.last_sender(), 0.01 * k as f64);
        }
    }
    let c = core.counters();
    assert_eq!((c.accepted, c.other_sender, c.out_of_order), (20, 20, 0));
    assert_eq!(core.sender(), Some(game.local_addr().unwrap()));
}

#[test]
fn a_send_to_a_port_nobody_listens_on_is_reported() {
    use mca_live::rt::Notice;
    use mca_live::sink::{OutputFormat, PlatformOutput, Sink, UdpSink};
    // A port that was free a moment ago: nothing listens there.
    let to = std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap();
    let mut sink = UdpSink::new(to, OutputFormat::Pose).unwrap();
    let cfg = common::cfg();
    let mut core = common::core(&cfg, 0.0, 0.5);
    let mut refused = 0;
    for _ in 0..20 {
        if let Err(e) = sink.send(&PlatformOutput::default()) {
            core.send_failed(&e);
            refused += 1;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // ICMP port unreachable comes back as "connection refused" on the next send.
    assert!(refused >= 5, "{refused} of 20 refused");
    let c = core.counters();
    assert_eq!((c.send_errors, c.send_refused), (refused, refused));
    assert_eq!(
        core.take_notice(),
        Some(Notice::SendFailed {
            to: Some(to),
            kind: std::io::ErrorKind::ConnectionRefused
        })
    );
    assert_eq!(core.take_notice(), None);
}

// ---------------------------------------------------------------------------------------------
// 7. SimTools- and X-Sim-style output strings in the text template.

#[test]
fn simtools_and_xsim_output_strings_are_accepted() {
    use mca_live::sink::{Template, TemplateError, TextScale};
    let scale = TextScale::default();
    // Legs across the midsize stroke (0.85–1.25 m): 0, ¼, ½, ¾, 1 and the middle.
    let legs = [0.85, 0.95, 1.05, 1.15, 1.25, 1.05];
    let render = |t: &str, range| {
        let mut buf = Vec::new();
        Template::parse(t, range)
            .unwrap_or_else(|e| panic!("{t}: {e}"))
            .render(&[0.0; 6], &legs, &scale, &mut buf);
        buf
    };
    // SimTools (an Arduino sketch's "A<Axis1a>B<Axis2a>…X", 8-bit decimal) = our own placeholders.
    let simtools = "A<Axis1a>B<Axis2a>C<Axis3a>D<Axis4a>E<Axis5a>F<Axis6a>X";
    assert_eq!(render(simtools, (0, 255)), b"A0B64C128D191E255F128X");
    assert_eq!(
        render(simtools, (0, 255)),
        render("A{l1}B{l2}C{l3}D{l4}E{l5}F{l6}X", (0, 255))
    );
    // SMC3's "[A<Axis1a>][B<Axis2a>][C<Axis3a>]" at 10 bits.
    assert_eq!(
        render("[A<Axis1a>][B<Axis2a>][C<Axis3a>]", (0, 1023)),
        b"[A0][B256][C512]"
    );
    // X-Sim: ~255~ a literal byte, ~a01~ an axis (either case), ~13~ CR.
    assert_eq!(
        render("~255~~255~~a01~~A06~~10~~13~", (0, 1023)),
        [&[255u8, 255][..], b"0512", b"\n\r"].concat()
    );
    // `<` and `~` that start no placeholder stay literal: the existing templates are unchanged.
    assert_eq!(render("<A{l1}>~x~", (0, 4095)), b"<A0>~x~");
    // Axes that are no leg, and a byte above 255, are refused with typed errors.
    for (t, at) in [
        ("<Axis7a>", 0),
        ("X<Axis1b>", 1),
        ("~a07~", 0),
        ("<Axis0a>", 0),
    ] {
        match Template::parse(t, (0, 255)) {
            Err(TemplateError::UnknownAxis { at: got, .. }) => assert_eq!(got, at, "{t}"),
            other => panic!("{t}: {other:?}"),
        }
    }
    assert!(matches!(
        Template::parse("<Axis1a>~256~", (0, 255)),
        Err(TemplateError::BadByte { at: 8, .. })
    ));
    // Literal bytes alone are no placeholder.
    assert_eq!(
        Template::parse("~255~~13~", (0, 255)),
        Err(TemplateError::NoPlaceholder)
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]

    /// No template text makes the parser or the renderer panic: fragments of every placeholder
    /// syntax, in any order, with arbitrary characters between them.
    #[test]
    fn arbitrary_templates_never_panic(
        parts in proptest::collection::vec(
            proptest::prop_oneof![
                proptest::strategy::Just("<Axis".to_string()),
                proptest::strategy::Just("~a0".to_string()),
                proptest::strategy::Just("~".to_string()),
                proptest::strategy::Just("{l1".to_string()),
                proptest::strategy::Just("}".to_string()),
                proptest::strategy::Just(">".to_string()),
                "[0-9a-zA-Z<>~{}:\\\\é]{0,4}",
            ],
            0..12,
        ),
        legs in proptest::array::uniform6(-10.0f64..10.0),
    ) {
        let t: String = parts.concat();
        if let Ok(tpl) = mca_live::sink::Template::parse(&t, (0, 1023)) {
            let mut buf = Vec::new();
            tpl.render(&[0.0; 6], &legs, &mca_live::sink::TextScale::default(), &mut buf);
        }
    }
}
