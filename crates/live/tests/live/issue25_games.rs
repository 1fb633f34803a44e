//! Issue 25, deliverable 5: three more games' telemetry — Forza Data Out (`forza`), BeamNG's
//! MotionSim (`beamng`), the Codemasters rally titles with `extradata="3"` (`dirt`) — decoded
//! from packets built by an independent open-source implementation of each layout.
//!
//! Fixtures: `fixtures/make_issue25_games.py`, with the `RaceTelemetry` 4.4.6.post1 Python
//! package (PyPI; ctypes structures `RaceTelemetry/data_structures/FM7_struct.py` `SledData`
//! and `DashData`, `FH5_struct.py` `DashData`, `FM8_struct.py` `DashData`, `BNG_struct.py`
//! `MotionSim`, `Dirt_Rally_struct.py` `UDPPacket`); the field values it sets are in its
//! docstring and repeated where asserted below. What is asserted: the lengths each variant
//! has, the fields at the offsets of that implementation, and the conversion to §8 that
//! `docs/live-formats.md` states; and that our encoders write the fields where that
//! implementation puts them.

use mca_cueing::channel::G;
use mca_live::formats::{BeamNgDecoder, DirtDecoder, ForzaDecoder, decoder, encoder};
use mca_live::{Decoder, LiveError, Telemetry};

use crate::common;
use common::fixture;

fn close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol, "{what}[{i}]: got {g}, want {w}");
    }
}

fn sample(d: &mut dyn Decoder, p: &[u8]) -> Telemetry {
    d.decode(p)
        .unwrap_or_else(|e| panic!("{}: {e}", d.name()))
        .unwrap_or_else(|| panic!("{}: no motion sample", d.name()))
}

// ---------------------------------------------------------------------------------------------
// Forza Data Out.

#[test]
fn forza_sled_dash_horizon_and_motorsport_packets_decode_alike() {
    // Acceleration X, Y, Z = 1.5, -0.25, 3.0 (X right, Y up, Z forward); AngularVelocity X, Y,
    // Z = 0.02, 0.3, -0.05 (about right, up, forward); Pitch 0.04, Roll -0.03; 5000 ms.
    for (file, len) in [
        ("forza_sled.hex", 232),
        ("forza_dash.hex", 311),
        ("forza_fh5.hex", 324),
        ("forza_fm8.hex", 331),
    ] {
        let p = &fixture(file)[0];
        assert_eq!(p.len(), len, "{file}");
        let s = sample(&mut ForzaDecoder::new(), p);
        assert!((s.t - 5.0).abs() < 1e-12, "{file}: t {}", s.t);
        close(&s.a, &[3.0, 1.5, 0.25], 1e-6, "a");
        close(&s.w, &[0.05, -0.02, 0.3], 1e-6, "w");
        close(&s.attitude.unwrap(), &[0.03, -0.04], 1e-6, "attitude");
    }
    let two = fixture("forza_sled.hex");
    let s = sample(&mut ForzaDecoder::new(), &two[1]);
    assert!((s.t - 5.02).abs() < 1e-12);
}

#[test]
fn forza_menus_other_lengths_and_bad_values_are_told_apart() {
    let mut d = ForzaDecoder::new();
    let menu = &fixture("forza_menu.hex")[0];
    assert!(matches!(d.decode(menu), Ok(None)), "IsRaceOn 0: no motion");
    let sled = &fixture("forza_sled.hex")[0];
    // Another length: another game or format on the port, named (three in a row stop the run).
    let mut long = sled.clone();
    long.push(0);
    for p in [
        &sled[..100],
        &long[..],
        &fixture("beamng_motionsim.hex")[0][..],
    ] {
        match d.decode(p) {
            Err(LiveError::Misconfigured { fix, .. }) => {
                assert!(fix.contains("232 (Sled), 311 (Car Dash)"), "{fix}")
            }
            other => panic!("{} bytes: {other:?}", p.len()),
        }
    }
    let mut nan = sled.clone();
    nan[48..52].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(matches!(
        d.decode(&nan),
        Err(LiveError::NonFinite {
            field: "AngularVelocityY",
            ..
        })
    ));
}

#[test]
fn our_forza_encoder_writes_the_fields_where_race_telemetry_puts_them() {
    let p = &fixture("forza_sled.hex")[0];
    let s = sample(&mut ForzaDecoder::new(), p);
    let mut e = encoder("forza").unwrap();
    let mut buf = Vec::new();
    e.encode(&s, &mut buf).unwrap();
    assert_eq!(buf.len(), 232);
    assert_eq!(buf[..8], p[..8], "IsRaceOn, TimestampMS");
    // Acceleration, velocity (0 in both), angular velocity; Pitch, Roll (Yaw: ours starts at 0).
    assert_eq!(buf[20..56], p[20..56]);
    assert_eq!(buf[60..68], p[60..68]);
}

// ---------------------------------------------------------------------------------------------
// BeamNG MotionSim.

#[test]
fn beamng_motionsim_packets_decode() {
    // acc X, Y, Z = 2.0, -4.0, 0.5 (right, forward, up); rollPos, pitchPos = 0.03, -0.05;
    // rollVel, pitchVel, yawVel = 0.1, -0.2, 0.4.
    let p = &fixture("beamng_motionsim.hex")[0];
    assert_eq!(p.len(), 88);
    assert_eq!(&p[..4], b"BNG1");
    let mut d = BeamNgDecoder::new();
    let s = sample(&mut d, p);
    close(&s.a, &[-4.0, 2.0, -0.5], 1e-6, "a");
    close(&s.w, &[0.1, -0.2, 0.4], 1e-6, "w");
    close(&s.attitude.unwrap(), &[0.03, -0.05], 1e-6, "attitude");
    // No time stamp in the packet: the receive time, increasing.
    let s2 = sample(&mut d, p);
    assert!(s2.t >= s.t && s.t >= 0.0);
}

#[test]
fn beamng_outgauge_and_other_lengths_are_refused_naming_motionsim() {
    let p = &fixture("beamng_motionsim.hex")[0];
    let mut d = BeamNgDecoder::new();
    // OutGauge packets (92 bytes, 96 with the ID; time, then the car name "beam") on the port.
    for len in [92, 96] {
        let mut outgauge = vec![0u8; len];
        outgauge[4..8].copy_from_slice(b"beam");
        match d.decode(&outgauge) {
            Err(LiveError::Misconfigured { fix, .. }) => {
                assert!(
                    fix.contains("OutGauge") && fix.contains("enable MotionSim"),
                    "{fix}"
                )
            }
            other => panic!("{other:?}"),
        }
    }
    // Something else without the tag is malformed.
    assert!(matches!(
        d.decode(&[0u8; 92]),
        Err(LiveError::Malformed { .. })
    ));
    assert!(matches!(
        d.decode(&p[..40]),
        Err(LiveError::Truncated { expected: 88, .. })
    ));
    assert!(matches!(
        d.decode(&p[..2]),
        Err(LiveError::Truncated { .. })
    ));
    let mut long = p.clone();
    long.extend_from_slice(&[0; 4]);
    assert!(matches!(d.decode(&long), Err(LiveError::Malformed { .. })));
}

#[test]
fn our_beamng_encoder_writes_the_fields_where_race_telemetry_puts_them() {
    let p = &fixture("beamng_motionsim.hex")[0];
    let s = sample(&mut BeamNgDecoder::new(), p);
    let mut buf = Vec::new();
    encoder("beamng").unwrap().encode(&s, &mut buf).unwrap();
    assert_eq!(buf.len(), 88);
    assert_eq!(buf[..4], p[..4]);
    assert_eq!(buf[28..40], p[28..40], "accX, accY, accZ");
    assert_eq!(buf[52..60], p[52..60], "rollPos, pitchPos");
    assert_eq!(buf[64..76], p[64..76], "rollVel, pitchVel, yawVel");
}

// ---------------------------------------------------------------------------------------------
// DiRT, extradata="3".

#[test]
fn dirt_extradata3_packets_decode() {
    // gforce_lateral 0.4, gforce_longitudinal -0.6; level, then yawed 0.02 rad right in 0.05 s.
    let two = fixture("dirt_extradata3.hex");
    assert!(two.iter().all(|p| p.len() == 264));
    let mut d = DirtDecoder::new();
    let s = sample(&mut d, &two[0]);
    assert!((s.t - 12.0).abs() < 1e-12);
    close(&s.a, &[-0.6 * G, 0.4 * G, 0.0], 1e-5, "a");
    close(&s.attitude.unwrap(), &[0.0, 0.0], 1e-7, "attitude");
    assert_eq!(s.w, [0.0; 3], "the first packet has no rates");
    let s = sample(&mut d, &two[1]);
    close(
        &s.w,
        &[0.0, 0.0, 0.4],
        1e-4,
        "w: 0.02 rad in 0.05 s, nose right",
    );
    // Pitched nose up 0.05 rad: θ = 0.05, and gravity's component joins a_x.
    let p = &fixture("dirt_pitched.hex")[0];
    let s = sample(&mut DirtDecoder::new(), p);
    close(&s.attitude.unwrap(), &[0.0, 0.05], 1e-6, "attitude");
    close(
        &s.a,
        &[-0.6 * G - G * 0.05f64.sin(), 0.4 * G, 0.0],
        1e-5,
        "a",
    );
}

#[test]
fn dirt_other_lengths_name_extradata_3() {
    let p = &fixture("dirt_extradata3.hex")[0];
    let mut d = DirtDecoder::new();
    let mut long = p.clone();
    long.extend_from_slice(&[0; 4]);
    for q in [&p[..180], &long[..], &p[..64]] {
        match d.decode(q) {
            Err(LiveError::Misconfigured { fix, .. }) => {
                assert!(fix.contains("extradata=\"3\""), "{fix}")
            }
            other => panic!("{} bytes: {other:?}", q.len()),
        }
    }
    let mut zero = p.clone();
    zero[56..68].fill(0);
    assert!(matches!(d.decode(&zero), Err(LiveError::Malformed { .. })));
}

#[test]
fn our_dirt_encoder_writes_the_fields_where_race_telemetry_puts_them() {
    let p = &fixture("dirt_extradata3.hex")[0];
    let s = sample(&mut DirtDecoder::new(), p);
    let mut buf = Vec::new();
    encoder("dirt").unwrap().encode(&s, &mut buf).unwrap();
    assert_eq!(buf.len(), 264);
    assert_eq!(buf[..4], p[..4], "total_time");
    assert_eq!(buf[56..68], p[56..68], "pitch_vector (facing +Z, level)");
    assert_eq!(
        buf[136..144],
        p[136..144],
        "gforce_lateral, gforce_longitudinal"
    );
    // Our world axes are right-handed (right = +X), the fixture's left-handed (right = −X):
    // the decoder reads both the same.
    let mut d = DirtDecoder::new();
    let back = sample(&mut d, &buf);
    close(&back.a, &s.a, 1e-5, "a");
    close(
        &back.attitude.unwrap(),
        &s.attitude.unwrap(),
        1e-7,
        "attitude",
    );
}

#[test]
fn the_new_names_are_registered() {
    for n in ["forza", "beamng", "dirt"] {
        assert_eq!(decoder(n).unwrap().name(), n);
        assert_eq!(encoder(n).unwrap().name(), n);
    }
}
