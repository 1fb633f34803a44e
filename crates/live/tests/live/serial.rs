//! The serial sink through a pseudo-terminal pair (`serialport::TTYPort::pair`): the sink opens
//! the pair's slave by its path, as it would `/dev/ttyUSB0`, and the test reads the master end.
//! What arrives is decoded independently — the COBS frames by `corncobs` 0.1 (Cliff L.
//! Biffle's implementation, not the `cobs` crate the sink encodes with), the text frames
//! parsed back with the template's mapping inverted — and must equal the commanded pose (legs)
//! to half a quantisation step. Also: the link-capacity check, the binary packets refused on
//! a byte stream, and no allocation per frame.

use mca_live::LiveError;
use mca_live::safety::Mode;
use mca_live::serial::{SerialSink, TTYPort, check_capacity};
use mca_live::sink::{
    COBS_CHANNEL_POSE, CobsPose, OutputFormat, PlatformOutput, Sink, Template, TextScale,
};
use mca_test_support::alloc::allocations_in;
use serialport::SerialPort;
use std::io::Read;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A pty pair: the slave's path (for the sink) and a thread reading the master into a channel.
fn pty() -> (String, mpsc::Receiver<Vec<u8>>, TTYPort) {
    let (mut master, slave) = TTYPort::pair().expect("a pseudo-terminal pair");
    let path = slave.name().expect("the slave has a path");
    master
        .set_timeout(Duration::from_millis(50))
        .expect("timeout");
    let mut reader = master.try_clone_native().expect("clone the master");
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut buf = [0u8; 4096];
        loop {
            match reader.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => {
                    if tx.send(buf[..n].to_vec()).is_err() {
                        break;
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
                Err(_) => break,
            }
        }
    });
    // The slave end stays open (returned) so that the line is not hung up between opens.
    (path, rx, slave)
}

/// Read from `rx` until `n` delimiters `delim` have arrived (or 5 s pass).
fn collect(rx: &mpsc::Receiver<Vec<u8>>, delim: u8, n: usize) -> Vec<u8> {
    let mut all = Vec::new();
    let end = Instant::now() + Duration::from_secs(5);
    while all.iter().filter(|&&b| b == delim).count() < n && Instant::now() < end {
        if let Ok(chunk) = rx.recv_timeout(Duration::from_millis(100)) {
            all.extend_from_slice(&chunk);
        }
    }
    all
}

/// Poses over the whole box and beyond it (clamped), each axis moving differently.
fn poses(scale: &TextScale, n: usize) -> Vec<[f64; 6]> {
    (0..n)
        .map(|k| {
            std::array::from_fn(|i| {
                let (lo, hi) = scale.pose[i];
                let s = (k as f64 * (0.37 + 0.11 * i as f64)).sin() * 1.1;
                0.5 * (lo + hi) + 0.5 * (hi - lo) * s
            })
        })
        .collect()
}

fn output(k: usize, pose: [f64; 6], legs: [f64; 6]) -> PlatformOutput {
    PlatformOutput {
        step: k as u64,
        t: k as f64 * 0.002,
        mode: Mode::Active,
        pose,
        legs,
        ..PlatformOutput::default()
    }
}

/// `v` in `[lo, hi]` back to the physical axis `[pmin, pmax]`.
fn unmap(v: f64, lo: f64, hi: f64, pmin: f64, pmax: f64) -> f64 {
    pmin + (v - lo) / (hi - lo) * (pmax - pmin)
}

#[test]
fn cobs_frames_through_a_pty_decode_to_the_commanded_pose() {
    let scale = TextScale::default();
    let (lo, hi) = (0i64, 4094i64); // knaufinator's firmware range
    let format = OutputFormat::Cobs(CobsPose::new((lo, hi), scale).unwrap());
    let (path, rx, _slave) = pty();
    let mut sink = SerialSink::open(&path, 115_200, format, Duration::from_millis(20)).unwrap();
    let n = 1000;
    let ps = poses(&scale, n);
    for (k, p) in ps.iter().enumerate() {
        sink.send(&output(k, *p, [1.0; 6])).unwrap();
    }
    let bytes = collect(&rx, 0, n);
    let frames: Vec<&[u8]> = bytes.split(|&b| b == 0).filter(|f| !f.is_empty()).collect();
    assert_eq!(frames.len(), n, "every frame arrives, none split or merged");
    let quantum: [f64; 6] = std::array::from_fn(|i| {
        let (a, b) = scale.pose[i];
        (b - a) / (hi - lo) as f64
    });
    let mut clamped = 0;
    for (k, (f, p)) in frames.iter().zip(&ps).enumerate() {
        let mut dec = [0u8; 32];
        // corncobs wants the frame with its terminating zero.
        let mut framed = f.to_vec();
        framed.push(0);
        let len = corncobs::decode_buf(&framed, &mut dec)
            .unwrap_or_else(|e| panic!("frame {k} does not decode: {e:?}"));
        assert_eq!(len, 13, "frame {k}: channel byte and six u16");
        assert_eq!(dec[0], COBS_CHANNEL_POSE);
        for i in 0..6 {
            let v = u16::from_le_bytes([dec[1 + 2 * i], dec[2 + 2 * i]]) as f64;
            assert!((lo as f64..=hi as f64).contains(&v));
            let (pmin, pmax) = scale.pose[i];
            let back = unmap(v, lo as f64, hi as f64, pmin, pmax);
            let want = p[i].clamp(pmin, pmax);
            if want != p[i] {
                clamped += 1;
            }
            assert!(
                (back - want).abs() <= 0.5 * quantum[i] * (1.0 + 1e-9),
                "frame {k} axis {i}: decoded {back}, commanded {} (quantum {})",
                p[i],
                quantum[i]
            );
        }
    }
    assert!(
        clamped > 0,
        "the sweep reaches beyond the box (clamping tested)"
    );
}

#[test]
fn text_frames_through_a_pty_parse_back_to_the_commanded_legs() {
    let scale = TextScale::default();
    let range = (0i64, 1023i64);
    let t = Template::parse(
        "A<Axis1a>B<Axis2a>C<Axis3a>D<Axis4a>E<Axis5a>F<Axis6a>\\n",
        range,
    )
    .unwrap();
    let (path, rx, _slave) = pty();
    let mut sink = SerialSink::open(
        &path,
        115_200,
        OutputFormat::Text(t, scale),
        Duration::from_millis(20),
    )
    .unwrap();
    let (lmin, lmax) = scale.legs;
    let n = 500;
    let legs: Vec<[f64; 6]> = (0..n)
        .map(|k| {
            std::array::from_fn(|i| {
                lmin + (lmax - lmin) * (0.5 + 0.5 * (k as f64 * 0.05 + i as f64).sin())
            })
        })
        .collect();
    for (k, l) in legs.iter().enumerate() {
        sink.send(&output(k, [0.0; 6], *l)).unwrap();
    }
    let bytes = collect(&rx, b'\n', n);
    // A pty's line discipline may turn "\n" into "\r\n" on the master side: accept both.
    let text = String::from_utf8(bytes).unwrap().replace("\r\n", "\n");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), n);
    let q = (lmax - lmin) / (range.1 - range.0) as f64;
    for (k, (line, l)) in lines.iter().zip(&legs).enumerate() {
        // "A512B731…F12": split at the letters A–F.
        let vals: Vec<f64> = line
            .split(['A', 'B', 'C', 'D', 'E', 'F'])
            .skip(1)
            .map(|s| {
                s.parse::<f64>()
                    .unwrap_or_else(|_| panic!("line {k}: `{line}`"))
            })
            .collect();
        assert_eq!(vals.len(), 6, "line {k}: `{line}`");
        for i in 0..6 {
            let back = unmap(vals[i], 0.0, 1023.0, lmin, lmax);
            assert!(
                (back - l[i]).abs() <= 0.5 * q * (1.0 + 1e-9),
                "line {k} leg {i}: {back} vs {}",
                l[i]
            );
        }
    }
}

#[test]
fn the_link_capacity_is_checked_against_the_rate() {
    let scale = TextScale::default();
    let cobs = OutputFormat::Cobs(CobsPose::new((0, 4094), scale).unwrap());
    assert_eq!(cobs.max_len(), 15);
    // 15 bytes × 10 bits × 500 Hz = 75 000 ≤ 115 200; 1000 Hz = 150 000 > 115 200.
    check_capacity(&cobs, 115_200, 500.0).unwrap();
    let e = check_capacity(&cobs, 115_200, 1000.0).unwrap_err();
    assert!(e.to_string().contains("150000"), "{e}");
    let text = OutputFormat::Text(
        Template::parse("A{l1}B{l2}C{l3}D{l4}E{l5}F{l6}\\n", (0, 65535)).unwrap(),
        scale,
    );
    assert_eq!(text.max_len(), 37);
    check_capacity(&text, 115_200, 250.0).unwrap();
    assert!(check_capacity(&text, 115_200, 500.0).is_err());
    check_capacity(&text, 230_400, 500.0).unwrap();
    // Negative ends count their sign.
    let signed = Template::parse("{x:-1000:1000};", (0, 1)).unwrap();
    assert_eq!(signed.max_len(), 6);
}

#[test]
fn binary_packets_and_bad_ranges_are_refused() {
    let (path, _rx, _slave) = pty();
    for f in [OutputFormat::Pose, OutputFormat::Legs] {
        match SerialSink::open(&path, 115_200, f, Duration::from_millis(10)) {
            Err(LiveError::InvalidConfig {
                field: "output", ..
            }) => {}
            other => panic!("expected the binary packet refused, got {other:?}"),
        }
    }
    for r in [(0, 65536), (-1, 100), (5, 5)] {
        assert!(CobsPose::new(r, TextScale::default()).is_err(), "{r:?}");
    }
    match SerialSink::open(
        "/nonexistent/tty",
        115_200,
        OutputFormat::Cobs(CobsPose::new((0, 4094), TextScale::default()).unwrap()),
        Duration::from_millis(10),
    ) {
        Err(e @ LiveError::Io { .. }) => assert!(e.to_string().contains("/nonexistent/tty")),
        other => panic!("expected an open error, got {other:?}"),
    }
}

#[test]
fn a_frame_is_sent_without_allocating() {
    let scale = TextScale::default();
    let (path, rx, _slave) = pty();
    let mut sink = SerialSink::open(
        &path,
        115_200,
        OutputFormat::Cobs(CobsPose::new((0, 65535), scale).unwrap()),
        Duration::from_millis(20),
    )
    .unwrap();
    let ps = poses(&scale, 200);
    sink.send(&output(0, ps[0], [1.0; 6])).unwrap();
    let ((), n) = allocations_in(|| {
        for (k, p) in ps.iter().enumerate().skip(1) {
            sink.send(&output(k, *p, [1.0; 6])).unwrap();
        }
    });
    assert_eq!(n, 0, "allocations while sending 199 frames");
    let bytes = collect(&rx, 0, 200);
    assert_eq!(bytes.iter().filter(|&&b| b == 0).count(), 200);
}
