//! The generic telemetry packet against byte-exact fixtures built from its documented table,
//! and its refusals.

use mca_live::generic::{GenericDecoder, GenericEncoder};
use mca_live::{Decoder, Encoder, LiveError, Telemetry};

/// The documented layout, written out by hand: magic, version, flags, seq, reserved, t, the
/// three values, the three rates, optionally φ, θ.
fn fixture(
    flags: u16,
    seq: u32,
    t: f64,
    v: [f64; 3],
    w: [f64; 3],
    att: Option<[f64; 2]>,
) -> Vec<u8> {
    let mut p = vec![0x4D, 0x43, 0x41, 0x54, 0x01, 0x00];
    p.extend_from_slice(&[(flags & 0xff) as u8, (flags >> 8) as u8]);
    p.extend_from_slice(&[
        seq as u8,
        (seq >> 8) as u8,
        (seq >> 16) as u8,
        (seq >> 24) as u8,
    ]);
    p.extend_from_slice(&[0, 0, 0, 0]);
    for x in [t].iter().chain(&v).chain(&w).chain(att.iter().flatten()) {
        p.extend_from_slice(&x.to_bits().to_le_bytes());
    }
    p
}

#[test]
fn acceleration_form_byte_exact() {
    let s = Telemetry {
        t: 12.25,
        a: [1.5, -0.25, 0.125],
        w: [0.01, -0.02, 0.03],
        attitude: None,
    };
    let mut buf = Vec::new();
    let mut enc = GenericEncoder::default();
    enc.encode(&s, &mut buf).unwrap();
    let want = fixture(0, 0, 12.25, s.a, s.w, None);
    assert_eq!(buf, want);
    assert_eq!(buf.len(), 72);
    // t = 12.25 is 0x4028800000000000: its little-endian bytes at offset 16.
    assert_eq!(&buf[16..24], &[0, 0, 0, 0, 0, 0x80, 0x28, 0x40]);
    assert_eq!(GenericDecoder.decode(&want).unwrap(), Some(s));
    // The sequence number counts packets.
    enc.encode(&s, &mut buf).unwrap();
    assert_eq!(&buf[8..12], &[1, 0, 0, 0]);
}

#[test]
fn attitude_and_specific_force_byte_exact() {
    let g = 9.81;
    let (phi, theta) = (0.02, -0.05);
    let s = Telemetry {
        t: 0.5,
        a: [2.0, -1.0, 0.5],
        w: [0.1, 0.2, -0.3],
        attitude: Some([phi, theta]),
    };
    // The specific force f = a − g_body, g_body = g (−sin θ, sin φ cos θ, cos φ cos θ)
    // (for small angles §8's f_x = a_x + gθ, f_y = a_y − gφ, f_z = a_z − g).
    let f = [
        2.0 + g * theta.sin(),
        -1.0 - g * phi.sin() * theta.cos(),
        0.5 - g * phi.cos() * theta.cos(),
    ];
    assert!((f[0] - (2.0 + g * theta)).abs() < 2e-3 && (f[1] - (-1.0 - g * phi)).abs() < 2e-3);
    let want = fixture(0b11, 0, 0.5, f, s.w, Some([phi, theta]));
    let mut buf = Vec::new();
    GenericEncoder::new(true).encode(&s, &mut buf).unwrap();
    assert_eq!(buf, want);
    assert_eq!(buf.len(), 88);
    assert_eq!(&buf[6..8], &[3, 0]);
    let d = GenericDecoder.decode(&want).unwrap().unwrap();
    for i in 0..3 {
        assert!((d.a[i] - s.a[i]).abs() < 1e-14, "{i}: {:?}", d.a);
    }
    assert_eq!(d.w, s.w);
    assert_eq!(d.attitude, Some([phi, theta]));
    // At rest a specific-force sender sends f_z = −g: acceleration 0.
    let rest = fixture(1, 7, 3.0, [0.0, 0.0, -g], [0.0; 3], None);
    let d = GenericDecoder.decode(&rest).unwrap().unwrap();
    assert_eq!(d.a, [0.0, 0.0, 0.0]);
    assert_eq!(d.longitudinal().a, 0.0);
    assert_eq!(d.longitudinal().tilt, None);
}

#[test]
fn refusals_are_typed() {
    let good = fixture(2, 0, 1.0, [0.0; 3], [0.0; 3], Some([0.0, 0.0]));
    let mut d = GenericDecoder;
    // Truncated: shorter than the header, shorter than the flags say.
    for n in [0, 5, 40, 72, 87] {
        match d.decode(&good[..n]) {
            Err(LiveError::Truncated { len, expected, .. }) => {
                assert_eq!(len, n);
                assert_eq!(expected, if n < 8 { 72 } else { 88 });
            }
            other => panic!("{n} bytes: {other:?}"),
        }
    }
    // Longer than the flags say.
    let mut long = good.clone();
    long.push(0);
    assert!(matches!(d.decode(&long), Err(LiveError::Malformed { .. })));
    // Wrong magic, unknown flags.
    let mut bad = good.clone();
    bad[0] = b'X';
    let e = d.decode(&bad).unwrap_err();
    assert!(e.to_string().contains("magic"), "{e}");
    let mut bad = good.clone();
    bad[6] = 0x04;
    assert!(matches!(d.decode(&bad), Err(LiveError::Malformed { .. })));
    // Another version.
    let mut bad = good.clone();
    bad[4] = 2;
    assert!(matches!(
        d.decode(&bad),
        Err(LiveError::UnsupportedVersion { version: 2, .. })
    ));
    // Non-finite values, named.
    for (off, field) in [(16, "t"), (24, "a_x"), (64, "w_yaw"), (80, "theta")] {
        let mut bad = good.clone();
        bad[off..off + 8].copy_from_slice(&f64::INFINITY.to_le_bytes());
        match d.decode(&bad) {
            Err(LiveError::NonFinite { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    // The encoder refuses a non-finite sample.
    let s = Telemetry {
        t: f64::NAN,
        ..Telemetry::default()
    };
    assert!(
        GenericEncoder::default()
            .encode(&s, &mut Vec::new())
            .is_err()
    );
}

proptest::proptest! {
    /// Any bytes: never a panic; any finite sample: an exact round trip.
    #[test]
    fn never_panics_and_round_trips(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..120),
                                    t in -1e6f64..1e6, a in -100f64..100.0, w in -10f64..10.0, th in -1.0f64..1.0) {
        let _ = GenericDecoder.decode(&bytes);
        let s = Telemetry { t, a: [a, -a, 0.5 * a], w: [w, -w, 0.1], attitude: Some([0.1 * th, th]) };
        let mut buf = Vec::new();
        GenericEncoder::default().encode(&s, &mut buf).unwrap();
        proptest::prop_assert_eq!(GenericDecoder.decode(&buf).unwrap(), Some(s));
    }
}
