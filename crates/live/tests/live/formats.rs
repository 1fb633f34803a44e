//! The public wire formats: byte-exact fixtures written from the published layouts (field by
//! field, never with the crate's own encoders), the axis and unit conversions to the body
//! axes of docs/model.md §8, encode → decode round trips, refusals of bad packets, no allocation per decode, and
//! fuzzing (no byte string makes a decoder panic).

use std::f64::consts::{FRAC_PI_2, PI};

use mca_cueing::channel::G;
use mca_live::formats::{
    self, F1Decoder, F1Encoder, OSO_ALL, OSO_HEADER, OSO_MAIN, OSO_TIME, OutSim2Decoder,
    OutSim2Encoder, OutSimDecoder, OutSimEncoder, XPlaneDecoder, XPlaneEncoder, XPlaneVersion,
};
use mca_live::{Decoder, Encoder, LiveError, Telemetry};
use mca_test_support::alloc::allocations_in;
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------
// Writing packets by hand, field by field in the order of the published structs.

#[derive(Default)]
struct Bytes(Vec<u8>);

impl Bytes {
    fn new() -> Self {
        Self::default()
    }
    fn raw(mut self, b: &[u8]) -> Self {
        self.0.extend_from_slice(b);
        self
    }
    fn u8(self, v: u8) -> Self {
        self.raw(&[v])
    }
    fn u16(self, v: u16) -> Self {
        self.raw(&v.to_le_bytes())
    }
    fn i16(self, v: i16) -> Self {
        self.raw(&v.to_le_bytes())
    }
    fn u32(self, v: u32) -> Self {
        self.raw(&v.to_le_bytes())
    }
    fn i32(self, v: i32) -> Self {
        self.raw(&v.to_le_bytes())
    }
    fn u64(self, v: u64) -> Self {
        self.raw(&v.to_le_bytes())
    }
    fn f32(self, v: f32) -> Self {
        self.raw(&v.to_le_bytes())
    }
    fn f32s(mut self, vs: &[f32]) -> Self {
        for v in vs {
            self = self.f32(*v);
        }
        self
    }
    fn zeros(self, n: usize) -> Self {
        self.raw(&vec![0; n])
    }
    fn done(self) -> Vec<u8> {
        self.0
    }
}

fn close3(got: [f64; 3], want: [f64; 3], tol: f64) {
    for i in 0..3 {
        assert!(
            (got[i] - want[i]).abs() <= tol,
            "component {i}: got {got:?}, want {want:?} (tolerance {tol})"
        );
    }
}

fn close2(got: [f64; 2], want: [f64; 2], tol: f64) {
    for i in 0..2 {
        assert!(
            (got[i] - want[i]).abs() <= tol,
            "component {i}: got {got:?}, want {want:?} (tolerance {tol})"
        );
    }
}

fn decode_one(d: &mut dyn Decoder, packet: &[u8]) -> Telemetry {
    match d.decode(packet) {
        Ok(Some(s)) => s,
        other => panic!("{}: expected a sample, got {other:?}", d.name()),
    }
}

fn sample(t: f64, a: [f64; 3], w: [f64; 3], attitude: Option<[f64; 2]>) -> Telemetry {
    Telemetry { t, a, w, attitude }
}

// ---------------------------------------------------------------------------------------------
// The registry the live loop and the CLI use.

#[test]
fn every_name_has_a_decoder_and_an_encoder_of_that_name() {
    for &name in formats::NAMES {
        let d = formats::decoder(name).unwrap_or_else(|| panic!("no decoder for {name}"));
        let e = formats::encoder(name).unwrap_or_else(|| panic!("no encoder for {name}"));
        assert_eq!(d.name(), name);
        assert_eq!(e.name(), name);
    }
    assert!(formats::decoder("generic-typo").is_none());
    assert!(formats::encoder("outsim3").is_none());
}

#[test]
fn outsim2_takes_its_options_in_the_name() {
    assert!(formats::decoder("outsim2:d").is_some());
    assert!(formats::decoder("outsim2:0x1ff").is_some());
    assert!(formats::encoder("outsim2:8").is_some());
    assert!(
        formats::decoder("outsim2:4").is_none(),
        "no OSO_MAIN, no motion"
    );
    assert!(
        formats::decoder("outsim2:3ff").is_none(),
        "bit 0x200 is not LFS's"
    );
    assert!(formats::decoder("outsim2:zz").is_none());
    assert_eq!(formats::outsim2_len(OSO_ALL), 280);
    assert_eq!(
        formats::outsim2_len(0xff),
        272,
        "OutSimPack.txt: 'ff' gives 272 bytes"
    );
    assert_eq!(formats::outsim2_len(OSO_HEADER | OSO_TIME | OSO_MAIN), 68);
    assert!(matches!(
        OutSim2Decoder::new(OSO_TIME),
        Err(LiveError::InvalidConfig { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Live for Speed OutSim (docs/InSim.txt `OutSimPack`, docs/OutSimPack.txt `OutSimPack2`).

/// `OutSimMain`: AngVel, Heading, Pitch, Roll, Accel, Vel, Pos (LFS axes X right, Y forward,
/// Z up).
#[derive(Clone, Copy, Default)]
struct LfsMain {
    ang_vel: [f32; 3],
    heading: f32,
    pitch: f32,
    roll: f32,
    accel: [f32; 3],
    vel: [f32; 3],
    pos: [i32; 3],
}

fn lfs_main(b: Bytes, m: &LfsMain) -> Bytes {
    b.f32s(&m.ang_vel)
        .f32(m.heading)
        .f32(m.pitch)
        .f32(m.roll)
        .f32s(&m.accel)
        .f32s(&m.vel)
        .i32(m.pos[0])
        .i32(m.pos[1])
        .i32(m.pos[2])
}

/// `OutSimPack`: Time, OutSimMain, [ID].
fn outsim_pack(time_ms: u32, m: &LfsMain, id: Option<i32>) -> Vec<u8> {
    let b = lfs_main(Bytes::new().u32(time_ms), m);
    match id {
        Some(id) => b.i32(id).done(),
        None => b.done(),
    }
}

fn outsim(m: &LfsMain) -> Telemetry {
    decode_one(&mut OutSimDecoder::new(), &outsim_pack(2000, m, None))
}

#[test]
fn outsim_literal_bytes() {
    // Time 1000 ms; AngVel (0, 0, −0.5); Heading 0; Pitch 0; Roll 0; Accel (0, 2, 0);
    // Vel (0, 20, 0); Pos (1 m, 2 m, 0); ID 7. Floats: 0.5 = 3f000000, 2 = 40000000, 20 = 41a00000.
    #[rustfmt::skip]
    let packet: [u8; 68] = [
        0xe8, 0x03, 0x00, 0x00,                                                 // Time
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xbf, // AngVel
        0x00, 0x00, 0x00, 0x00,                                                 // Heading
        0x00, 0x00, 0x00, 0x00,                                                 // Pitch
        0x00, 0x00, 0x00, 0x00,                                                 // Roll
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x00, // Accel
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xa0, 0x41, 0x00, 0x00, 0x00, 0x00, // Vel
        0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x00, 0x00, // Pos
        0x07, 0x00, 0x00, 0x00,                                                 // ID
    ];
    let s = decode_one(&mut OutSimDecoder::with_id(), &packet);
    assert_eq!(s.t, 1.0);
    // Facing north (heading 0), accelerating forward at 2 m/s², turning right at 0.5 rad/s.
    close3(s.a, [2.0, 0.0, 0.0], 1e-12);
    close3(s.w, [0.0, 0.0, 0.5], 1e-12);
    assert_eq!(s.attitude, Some([0.0, 0.0]));
    // The same pack without its ID.
    let short = decode_one(&mut OutSimDecoder::new(), &packet[..64]);
    assert_eq!(short, s);
    // 68 bytes to `outsim` are ambiguous (OutSimPack2 Opts e is 68 bytes too), 64 to
    // `outsim:id` have no ID: both refused, naming the option.
    assert!(matches!(
        OutSimDecoder::new().decode(&packet),
        Err(LiveError::Misconfigured { fix, .. }) if fix.contains("outsim:id") && fix.contains("outsim2:e")
    ));
    assert!(matches!(
        OutSimDecoder::with_id().decode(&packet[..64]),
        Err(LiveError::Misconfigured {
            format: "outsim:id",
            ..
        })
    ));
}

#[test]
fn outsim_at_rest_level_is_zero() {
    let s = outsim(&LfsMain {
        heading: 1.2,
        ..LfsMain::default()
    });
    close3(s.a, [0.0; 3], 1e-12);
    close3(s.w, [0.0; 3], 1e-12);
    close2(s.attitude.unwrap(), [0.0, 0.0], 1e-12);
}

#[test]
fn outsim_forward_acceleration_whatever_the_heading() {
    // Heading is anticlockwise from above from world +Y: −π/2 faces east (+X), +π/2 west, π south.
    for (heading, accel) in [
        (0.0f32, [0.0f32, 3.0, 0.0]),
        (-FRAC_PI_2 as f32, [3.0, 0.0, 0.0]),
        (FRAC_PI_2 as f32, [-3.0, 0.0, 0.0]),
        (PI as f32, [0.0, -3.0, 0.0]),
    ] {
        let s = outsim(&LfsMain {
            heading,
            accel,
            ..LfsMain::default()
        });
        close3(s.a, [3.0, 0.0, 0.0], 1e-6);
    }
    // Braking facing east.
    let s = outsim(&LfsMain {
        heading: -FRAC_PI_2 as f32,
        accel: [-4.0, 0.0, 0.0],
        ..LfsMain::default()
    });
    close3(s.a, [-4.0, 0.0, 0.0], 1e-6);
}

#[test]
fn outsim_right_turn_is_positive_yaw_rate_and_rightward_acceleration() {
    // Facing east, turning right (clockwise from above: AngVel.z < 0), the centripetal
    // acceleration points south (−Y).
    let s = outsim(&LfsMain {
        heading: -FRAC_PI_2 as f32,
        ang_vel: [0.0, 0.0, -0.4],
        accel: [0.0, -5.0, 0.0],
        ..LfsMain::default()
    });
    close3(s.w, [0.0, 0.0, 0.4], 1e-6);
    close3(s.a, [0.0, 5.0, 0.0], 1e-6);
}

#[test]
fn outsim_nose_up_and_right_side_down() {
    // Pitch anticlockwise from the right: nose up; a pitch rate about the right axis (+X when
    // facing north).
    let s = outsim(&LfsMain {
        pitch: 0.1,
        ang_vel: [0.2, 0.0, 0.0],
        ..LfsMain::default()
    });
    let [phi, theta] = s.attitude.unwrap();
    assert!((theta - 0.1).abs() < 1e-7 && phi.abs() < 1e-12);
    // The world X axis is the body's right axis tilted by the pitch: the rate is all pitch.
    close3(s.w, [0.0, 0.2, 0.0], 1e-6);
    // Still on a slope: LFS's Accel has no gravity, so a = 0.
    close3(s.a, [0.0; 3], 1e-12);
    // Roll anticlockwise seen from the front: right side down; a roll rate about +Y.
    let s = outsim(&LfsMain {
        roll: 0.05,
        ang_vel: [0.0, 0.3, 0.0],
        ..LfsMain::default()
    });
    let [phi, theta] = s.attitude.unwrap();
    assert!((phi - 0.05).abs() < 1e-7 && theta.abs() < 1e-12);
    close3(s.w, [0.3, 0.0, 0.0], 1e-6);
}

#[test]
fn outsim_rotates_world_vectors_into_body_axes() {
    // Facing east and banked right side down by 30°, a world-up acceleration is, in body axes,
    // up-and-left: a_y = −sin 30°, a_z = −cos 30° (z down).
    let roll = 30f64.to_radians();
    let s = outsim(&LfsMain {
        heading: -FRAC_PI_2 as f32,
        roll: roll as f32,
        accel: [0.0, 0.0, 1.0],
        ..LfsMain::default()
    });
    close3(s.a, [0.0, -roll.sin(), -roll.cos()], 1e-6);
}

/// `OutSimPack2` with `OutSim Opts 1ff`: LFST, ID, Time, Main, Inputs, Drive, Distance,
/// Wheels[4], Extra 1.
fn outsim2_full(time_ms: u32, m: &LfsMain) -> Vec<u8> {
    let mut b = lfs_main(Bytes::new().raw(b"LFST").i32(7).u32(time_ms), m)
        .f32s(&[0.8, 0.0, -0.1, 0.0, 0.0]) // Throttle, Brake, InputSteer, Clutch, Handbrake
        .u8(3) // Gear: 2nd
        .u8(0)
        .u8(0)
        .u8(0)
        .f32(600.0) // EngineAngVel
        .f32(250.0) // MaxTorqueAtVel
        .f32(1234.5) // CurrentLapDist
        .f32(1200.0); // IndexedDistance
    for _ in 0..4 {
        b = b
            .f32s(&[0.05, 0.0, 100.0, 200.0, 3000.0, 40.0, 0.01]) // SuspDeflect … LeanRelToRoad
            .u8(30) // AirTemp
            .u8(10) // SlipFraction
            .u8(1) // Touching
            .u8(0) // Sp3
            .f32s(&[0.02, 0.03]); // SlipRatio, TanSlipAngle
    }
    b.f32(1.5).f32(0.0).done() // SteerTorque, Spare
}

#[test]
fn outsim2_full_pack_decodes_the_main_block() {
    let m = LfsMain {
        ang_vel: [0.0, 0.0, -0.25],
        accel: [0.0, 1.5, 0.0],
        vel: [0.0, 30.0, 0.0],
        ..LfsMain::default()
    };
    let packet = outsim2_full(4321, &m);
    assert_eq!(packet.len(), 280);
    let s = decode_one(&mut OutSim2Decoder::new(OSO_ALL).unwrap(), &packet);
    assert_eq!(s.t, 4.321);
    close3(s.a, [1.5, 0.0, 0.0], 1e-12);
    close3(s.w, [0.0, 0.0, 0.25], 1e-12);
    // Through the registry, and with the classic decoder's hint.
    let s2 = decode_one(formats::decoder("outsim2").unwrap().as_mut(), &packet);
    assert_eq!(s2, s);
    match OutSimDecoder::new().decode(&packet) {
        Err(LiveError::Misconfigured { fix, .. }) => assert!(fix.contains("outsim2"), "{fix}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn outsim2_partial_options() {
    let m = LfsMain {
        pitch: -0.05,
        ..LfsMain::default()
    };
    // OutSim Opts d: LFST, Time, Main = 68 bytes.
    let packet = lfs_main(Bytes::new().raw(b"LFST").u32(500), &m).done();
    let mut d = formats::decoder("outsim2:d").unwrap();
    let s = decode_one(d.as_mut(), &packet);
    assert_eq!(s.t, 0.5);
    assert!((s.attitude.unwrap()[1] + 0.05).abs() < 1e-7);
    // No header where the options have one: other options of the same length.
    let mut bad = packet.clone();
    bad[0] = b'X';
    assert!(matches!(
        d.decode(&bad),
        Err(LiveError::Misconfigured { .. })
    ));
    assert!(matches!(
        d.decode(&packet[..67]),
        Err(LiveError::Truncated {
            len: 67,
            expected: 68,
            ..
        })
    ));
    // Main only: the time is the receive time.
    let packet = lfs_main(Bytes::new(), &m).done();
    let s = decode_one(&mut OutSim2Decoder::new(OSO_MAIN).unwrap(), &packet);
    assert!(s.t >= 0.0 && s.t < 60.0);
}

#[test]
fn outsim_refusals() {
    let good = outsim_pack(0, &LfsMain::default(), None);
    let mut d = OutSimDecoder::new();
    assert!(matches!(
        d.decode(&good[..63]),
        Err(LiveError::Truncated {
            format: "outsim",
            len: 63,
            expected: 64
        })
    ));
    assert!(matches!(d.decode(&[]), Err(LiveError::Truncated { .. })));
    let mut long = good.clone();
    long.push(0);
    assert!(matches!(d.decode(&long), Err(LiveError::Malformed { .. })));
    let nan = outsim_pack(
        0,
        &LfsMain {
            heading: f32::NAN,
            ..LfsMain::default()
        },
        None,
    );
    assert!(matches!(
        d.decode(&nan),
        Err(LiveError::NonFinite {
            field: "Heading",
            ..
        })
    ));
    let inf = outsim_pack(
        0,
        &LfsMain {
            accel: [0.0, f32::INFINITY, 0.0],
            ..LfsMain::default()
        },
        None,
    );
    assert!(matches!(
        d.decode(&inf),
        Err(LiveError::NonFinite {
            field: "Accel.y",
            ..
        })
    ));
}

#[test]
fn outsim_encoder_writes_the_published_layout() {
    // First sample: heading 0 (north). Body (x fwd, y right, z down) → LFS (X right, Y fwd, Z up).
    let s = sample(1.5, [1.0, 2.0, 3.0], [0.1, 0.2, 0.3], Some([0.0, 0.0]));
    let mut buf = Vec::new();
    OutSimEncoder::new().encode(&s, &mut buf).unwrap();
    let want = outsim_pack(
        1500,
        &LfsMain {
            ang_vel: [0.2, 0.1, -0.3],
            heading: 0.0,
            pitch: 0.0,
            roll: 0.0,
            accel: [2.0, 1.0, -3.0],
            vel: [0.0; 3],
            pos: [0; 3],
        },
        None,
    );
    assert_eq!(buf, want);
    OutSimEncoder::with_id(9).encode(&s, &mut buf).unwrap();
    assert_eq!(buf.len(), 68);
    assert_eq!(&buf[64..], &9i32.to_le_bytes());
    // OutSimPack2 with OutSim Opts d: LFST, Time, Main.
    OutSim2Encoder::new(OSO_HEADER | OSO_TIME | OSO_MAIN)
        .unwrap()
        .encode(&s, &mut buf)
        .unwrap();
    assert_eq!(&buf[..4], b"LFST");
    assert_eq!(&buf[4..], &want[..64]);
    OutSim2Encoder::new(OSO_ALL)
        .unwrap()
        .encode(&s, &mut buf)
        .unwrap();
    assert_eq!(buf.len(), 280);
}

#[test]
fn outsim_encoder_integrates_the_heading() {
    // 1 s of a 0.5 rad/s right turn at 100 Hz: heading −0.5 rad (clockwise).
    let mut e = OutSimEncoder::new();
    let mut buf = Vec::new();
    for k in 0..=100 {
        let s = sample(
            f64::from(k) * 0.01,
            [0.0; 3],
            [0.0, 0.0, 0.5],
            Some([0.0, 0.0]),
        );
        e.encode(&s, &mut buf).unwrap();
    }
    let heading = f32::from_le_bytes(buf[16..20].try_into().unwrap());
    assert!((f64::from(heading) + 0.5).abs() < 1e-6, "{heading}");
}

// ---------------------------------------------------------------------------------------------
// F1 23 / F1 24 motion packet (PacketHeader + CarMotionData[22]).

#[derive(Clone, Copy)]
struct Car {
    forward: [f64; 3],
    right: [f64; 3],
    g_lat: f32,
    g_long: f32,
    g_vert: f32,
}

const LEVEL_NORTH: Car = Car {
    // World X east, Y up, Z north (one handedness; the decoder must not care).
    forward: [0.0, 0.0, 1.0],
    right: [1.0, 0.0, 0.0],
    g_lat: 0.0,
    g_long: 0.0,
    g_vert: 1.0,
};

fn normalised(v: [f64; 3]) -> [i16; 3] {
    v.map(|c| (c * 32767.0).round() as i16)
}

fn f1_header(b: Bytes, format: u16, id: u8, uid: u64, t: f32, player: u8) -> Bytes {
    b.u16(format) // m_packetFormat
        .u8((format % 100) as u8) // m_gameYear
        .u8(1) // m_gameMajorVersion
        .u8(5) // m_gameMinorVersion
        .u8(1) // m_packetVersion
        .u8(id) // m_packetId
        .u64(uid) // m_sessionUID
        .f32(t) // m_sessionTime
        .u32(77) // m_frameIdentifier
        .u32(78) // m_overallFrameIdentifier
        .u8(player) // m_playerCarIndex
        .u8(255) // m_secondaryPlayerCarIndex
}

fn f1_car(b: Bytes, c: &Car) -> Bytes {
    let [fx, fy, fz] = normalised(c.forward);
    let [rx, ry, rz] = normalised(c.right);
    b.f32s(&[100.0, 5.0, -200.0]) // m_worldPosition
        .f32s(&[0.0, 0.0, 50.0]) // m_worldVelocity
        .i16(fx)
        .i16(fy)
        .i16(fz)
        .i16(rx)
        .i16(ry)
        .i16(rz)
        .f32(c.g_lat)
        .f32(c.g_long)
        .f32(c.g_vert)
        .f32s(&[0.3, -0.2, 0.1]) // m_yaw, m_pitch, m_roll (not read)
}

/// A motion packet with the player's car at index `player` and the other 21 zero.
fn f1_motion(format: u16, uid: u64, t: f32, player: u8, car: &Car) -> Vec<u8> {
    let mut b = f1_header(Bytes::new(), format, 0, uid, t, player);
    for i in 0..22 {
        b = if i == usize::from(player) {
            f1_car(b, car)
        } else {
            b.zeros(60)
        };
    }
    b.done()
}

fn f1(car: &Car) -> Telemetry {
    decode_one(&mut F1Decoder::new(), &f1_motion(2024, 1, 10.0, 3, car))
}

/// `v` rotated about the vertical (world Y) by `angle`, clockwise from above in the
/// X-east/Z-north world.
fn yaw_right(v: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    [v[0] * c + v[2] * s, v[1], -v[0] * s + v[2] * c]
}

#[test]
fn f1_packet_layout_offsets() {
    let packet = f1_motion(2024, 0xdead_beef, 12.25, 3, &LEVEL_NORTH);
    assert_eq!(packet.len(), 1349);
    assert_eq!(&packet[0..2], &[0xe8, 0x07]); // 2024
    assert_eq!(packet[6], 0); // motion
    assert_eq!(packet[27], 3); // player car
    // Car 3's m_worldForwardDirZ at 29 + 3·60 + 28.
    assert_eq!(
        &packet[29 + 180 + 28..29 + 180 + 30],
        &32767i16.to_le_bytes()
    );
    let s = decode_one(&mut F1Decoder::new(), &packet);
    assert_eq!(s.t, 12.25);
}

#[test]
fn f1_at_rest_level_is_zero() {
    let s = f1(&LEVEL_NORTH);
    close3(s.a, [0.0; 3], 1e-9);
    close3(s.w, [0.0; 3], 0.0);
    close2(s.attitude.unwrap(), [0.0, 0.0], 1e-9);
}

#[test]
fn f1_forward_acceleration_and_braking() {
    let s = f1(&Car {
        g_long: 0.5,
        ..LEVEL_NORTH
    });
    close3(s.a, [0.5 * G, 0.0, 0.0], 1e-6);
    let east = Car {
        forward: [1.0, 0.0, 0.0],
        right: [0.0, 0.0, -1.0],
        g_long: -3.0,
        ..LEVEL_NORTH
    };
    close3(f1(&east).a, [-3.0 * G, 0.0, 0.0], 1e-5);
}

#[test]
fn f1_nose_up_and_right_side_down_at_rest() {
    // Nose up 0.2 rad on a slope: forward has a +Y (up) component; at rest the accelerometer
    // reads g along the tilted up axis and sin θ forward.
    let theta: f64 = 0.2;
    let s = f1(&Car {
        forward: [0.0, theta.sin(), theta.cos()],
        g_long: theta.sin() as f32,
        g_vert: theta.cos() as f32,
        ..LEVEL_NORTH
    });
    close2(s.attitude.unwrap(), [0.0, theta], 1e-4);
    close3(s.a, [0.0; 3], 2e-3);
    // Right side down 0.1 rad: the right vector points below the horizon.
    let phi: f64 = 0.1;
    let s = f1(&Car {
        right: [phi.cos(), -phi.sin(), 0.0],
        g_lat: -phi.sin() as f32,
        g_vert: phi.cos() as f32,
        ..LEVEL_NORTH
    });
    close2(s.attitude.unwrap(), [phi, 0.0], 1e-4);
    close3(s.a, [0.0; 3], 2e-3);
}

#[test]
fn f1_right_turn_from_two_packets() {
    // 0.5 rad/s to the right for 50 ms, pulling 0.3 g to the right.
    let (rate, dt) = (0.5, 0.05);
    let turn = |angle: f64| Car {
        forward: yaw_right(LEVEL_NORTH.forward, angle),
        right: yaw_right(LEVEL_NORTH.right, angle),
        g_lat: 0.3,
        ..LEVEL_NORTH
    };
    let mut d = F1Decoder::new();
    let first = decode_one(&mut d, &f1_motion(2024, 5, 20.0, 0, &turn(0.0)));
    assert_eq!(first.w, [0.0; 3], "no previous packet: no rate");
    let second = decode_one(
        &mut d,
        &f1_motion(2024, 5, (20.0 + dt) as f32, 0, &turn(rate * dt)),
    );
    close3(second.w, [0.0, 0.0, rate], 2e-3);
    close3(second.a, [0.0, 0.3 * G, 0.0], 1e-5);
    // A new session resets the rate; so does a flashback (time going back) and a long gap.
    let other = decode_one(&mut d, &f1_motion(2024, 6, 20.1, 0, &turn(0.05)));
    assert_eq!(other.w, [0.0; 3]);
    let back = decode_one(&mut d, &f1_motion(2024, 6, 15.0, 0, &turn(0.0)));
    assert_eq!(back.w, [0.0; 3]);
    let gap = decode_one(&mut d, &f1_motion(2024, 6, 16.0, 0, &turn(0.1)));
    assert_eq!(gap.w, [0.0; 3]);
}

#[test]
fn f1_does_not_depend_on_the_world_handedness() {
    // The same right turn written in a right-handed world (X east, Y up, Z south).
    let to_rh = |v: [f64; 3]| [v[0], v[1], -v[2]];
    let (rate, dt) = (-0.8, 0.02);
    let mut lh = F1Decoder::new();
    let mut rh = F1Decoder::new();
    let mut out = Vec::new();
    for (k, pitch) in [(0, 0.05f64), (1, 0.05)] {
        let angle = rate * dt * f64::from(k);
        let fwd = yaw_right([0.0, pitch.sin(), pitch.cos()], angle);
        let right = yaw_right([1.0, 0.0, 0.0], angle);
        let t = (30.0 + dt * f64::from(k)) as f32;
        let car = Car {
            forward: fwd,
            right,
            g_lat: -0.2,
            g_long: 0.1,
            g_vert: 0.9,
        };
        let a = decode_one(&mut lh, &f1_motion(2024, 1, t, 0, &car));
        let car_rh = Car {
            forward: to_rh(fwd),
            right: to_rh(right),
            ..car
        };
        let b = decode_one(&mut rh, &f1_motion(2024, 1, t, 0, &car_rh));
        out.push((a, b));
    }
    for (a, b) in &out {
        close3(a.a, b.a, 1e-9);
        close3(a.w, b.w, 1e-9);
        close2(a.attitude.unwrap(), b.attitude.unwrap(), 1e-9);
    }
    let (last, _) = out[1];
    assert!(
        (last.w[2] - rate * 0.05f64.cos()).abs() < 5e-3,
        "left turn: {:?}",
        last.w
    );
}

#[test]
fn f1_other_packets_and_refusals() {
    let mut d = F1Decoder::new();
    // Car telemetry (id 6, 1352 bytes) and Motion Ex (id 13, 237 bytes): no motion sample.
    for (id, len) in [(6u8, 1352usize), (13, 237), (1, 753)] {
        let p = f1_header(Bytes::new(), 2024, id, 1, 1.0, 0)
            .zeros(len - 29)
            .done();
        assert!(matches!(d.decode(&p), Ok(None)), "packet id {id}");
    }
    // Spectating: no player car.
    assert!(matches!(
        d.decode(&f1_motion(2024, 1, 1.0, 255, &LEVEL_NORTH)),
        Ok(None)
    ));
    // F1 23 has the same layout.
    assert!(
        d.decode(&f1_motion(2023, 1, 1.0, 0, &LEVEL_NORTH))
            .unwrap()
            .is_some()
    );
    let good = f1_motion(2024, 1, 1.0, 0, &LEVEL_NORTH);
    assert!(matches!(
        d.decode(&good[..28]),
        Err(LiveError::Truncated { expected: 29, .. })
    ));
    assert!(matches!(
        d.decode(&good[..1000]),
        Err(LiveError::Truncated {
            len: 1000,
            expected: 1349,
            ..
        })
    ));
    let mut long = good.clone();
    long.push(0);
    assert!(matches!(d.decode(&long), Err(LiveError::Malformed { .. })));
    let f1_22 = f1_motion(2022, 1, 1.0, 0, &LEVEL_NORTH);
    assert!(matches!(
        d.decode(&f1_22),
        Err(LiveError::UnsupportedVersion { version: 2022, .. })
    ));
    let mut bad_index = good.clone();
    bad_index[27] = 22;
    assert!(matches!(
        d.decode(&bad_index),
        Err(LiveError::Malformed { .. })
    ));
    let nan = f1_motion(
        2024,
        1,
        1.0,
        0,
        &Car {
            g_lat: f32::NAN,
            ..LEVEL_NORTH
        },
    );
    assert!(matches!(
        d.decode(&nan),
        Err(LiveError::NonFinite {
            field: "m_gForceLateral",
            ..
        })
    ));
    let nan_t = f1_motion(2024, 1, f32::INFINITY, 0, &LEVEL_NORTH);
    assert!(matches!(
        d.decode(&nan_t),
        Err(LiveError::NonFinite {
            field: "m_sessionTime",
            ..
        })
    ));
    let zero = f1_motion(
        2024,
        1,
        1.0,
        0,
        &Car {
            forward: [0.0; 3],
            ..LEVEL_NORTH
        },
    );
    assert!(matches!(d.decode(&zero), Err(LiveError::Malformed { .. })));
    let parallel = f1_motion(
        2024,
        1,
        1.0,
        0,
        &Car {
            right: [0.0, 0.0, 1.0],
            ..LEVEL_NORTH
        },
    );
    assert!(matches!(
        d.decode(&parallel),
        Err(LiveError::Malformed { .. })
    ));
}

#[test]
fn f1_encoder_writes_the_published_layout() {
    let s = sample(12.5, [2.0, 0.0, 0.0], [0.0; 3], Some([0.0, 0.0]));
    let mut buf = Vec::new();
    F1Encoder::new().encode(&s, &mut buf).unwrap();
    let mut want = Bytes::new()
        .u16(2024)
        .u8(24)
        .u8(1)
        .u8(0)
        .u8(1)
        .u8(0)
        .u64(0x0061_636d)
        .f32(12.5)
        .u32(0)
        .u32(0)
        .u8(0)
        .u8(255)
        .zeros(24) // position, velocity
        .i16(0)
        .i16(0)
        .i16(32767) // forward: north = +Z
        .i16(32767)
        .i16(0)
        .i16(0) // right: east = +X
        .f32(0.0) // lateral
        .f32((2.0 / G) as f32) // longitudinal
        .f32(1.0) // vertical: 1 g at rest
        .f32s(&[0.0, 0.0, 0.0]); // yaw, pitch, roll
    want = want.zeros(21 * 60);
    assert_eq!(buf, want.done());
}

// ---------------------------------------------------------------------------------------------
// X-Plane DATA (ArduPilot SIM_XPlane.cpp): "DATA" + byte + records of index + 8 floats.

const NONE8: [f32; 8] = [-999.0; 8];

fn record(b: Bytes, index: i32, values: [f32; 8]) -> Bytes {
    b.i32(index).f32s(&values)
}

fn g_load(normal: f32, axial: f32, side: f32) -> [f32; 8] {
    [0.2, 150.0, -999.0, -999.0, normal, axial, side, -999.0]
}

fn rates(a: f32, b: f32, c: f32) -> [f32; 8] {
    [a, b, c, -999.0, -999.0, -999.0, -999.0, -999.0]
}

fn attitude_deg(pitch: f32, roll: f32, heading: f32) -> [f32; 8] {
    [
        pitch,
        roll,
        heading,
        heading + 2.0,
        -999.0,
        -999.0,
        -999.0,
        -999.0,
    ]
}

fn xplane_packet(g: [f32; 8], w: [f32; 8], att: [f32; 8]) -> Vec<u8> {
    let b = Bytes::new().raw(b"DATA").u8(b'*');
    let b = record(b, 3, NONE8); // speeds: ignored
    let b = record(b, 4, g);
    let b = record(b, 16, w);
    let b = record(b, 17, att);
    record(b, 1, [1.0, 2.0, 33.5, 4.0, -999.0, 6.0, 7.0, 8.0]).done()
}

fn xplane12(g: [f32; 8], w: [f32; 8], att: [f32; 8]) -> Telemetry {
    decode_one(
        &mut XPlaneDecoder::new(XPlaneVersion::V12),
        &xplane_packet(g, w, att),
    )
}

#[test]
fn xplane_literal_header_and_record() {
    // 44 41 54 41 2a = "DATA*", then index 4 and the floats of a level aircraft at rest.
    #[rustfmt::skip]
    let packet = [
        [0x44, 0x41, 0x54, 0x41, 0x2a].as_slice(),
        &[0x04, 0x00, 0x00, 0x00],                                                   // set 4
        &[0, 0, 0, 0, 0, 0, 0, 0, 0x00, 0xc0, 0x79, 0xc4, 0x00, 0xc0, 0x79, 0xc4],   // Mach, VVI, −999, −999
        &[0x00, 0x00, 0x80, 0x3f, 0, 0, 0, 0, 0, 0, 0, 0, 0x00, 0xc0, 0x79, 0xc4],   // 1, 0, 0, −999
        &[0x10, 0x00, 0x00, 0x00],                                                   // set 16
        &[0; 32],
        &[0x11, 0x00, 0x00, 0x00],                                                   // set 17
        &[0; 32],
    ]
    .concat();
    let s = decode_one(&mut XPlaneDecoder::new(XPlaneVersion::V12), &packet);
    close3(s.a, [0.0; 3], 1e-12);
    close3(s.w, [0.0; 3], 0.0);
    assert_eq!(s.attitude, Some([0.0, 0.0]));
}

#[test]
fn xplane_at_rest_level_is_zero_and_time_is_set_1() {
    let s = xplane12(
        g_load(1.0, 0.0, 0.0),
        rates(0.0, 0.0, 0.0),
        attitude_deg(0.0, 0.0, 270.0),
    );
    close3(s.a, [0.0; 3], 1e-12);
    assert_eq!(s.t, 33.5);
}

#[test]
fn xplane_forward_acceleration() {
    let s = xplane12(
        g_load(1.0, 0.3, 0.0),
        rates(0.0, 0.0, 0.0),
        attitude_deg(0.0, 0.0, 90.0),
    );
    close3(s.a, [0.3 * G, 0.0, 0.0], 1e-6);
}

#[test]
fn xplane_nose_up_and_right_wing_down_at_rest() {
    let th = 5f32.to_radians();
    let s = xplane12(
        g_load(th.cos(), th.sin(), 0.0),
        rates(0.0, 0.0, 0.0),
        attitude_deg(5.0, 0.0, 0.0),
    );
    let [phi, theta] = s.attitude.unwrap();
    assert!(theta > 0.0 && (theta - 5f64.to_radians()).abs() < 1e-7 && phi == 0.0);
    close3(s.a, [0.0; 3], 1e-5);
    let ph = 10f32.to_radians();
    let s = xplane12(
        g_load(ph.cos(), 0.0, -ph.sin()),
        rates(0.0, 0.0, 0.0),
        attitude_deg(0.0, 10.0, 0.0),
    );
    let [phi, _] = s.attitude.unwrap();
    assert!(phi > 0.0 && (phi - 10f64.to_radians()).abs() < 1e-7);
    close3(s.a, [0.0; 3], 1e-5);
}

#[test]
fn xplane_right_turn_and_rate_order_per_version() {
    // X-Plane 12: P, Q, R in deg/s.
    let s = xplane12(
        g_load(1.2, 0.0, 0.0),
        rates(1.0, 2.0, 20.0),
        attitude_deg(0.0, 30.0, 0.0),
    );
    close3(
        s.w,
        [1f64.to_radians(), 2f64.to_radians(), 20f64.to_radians()],
        1e-7,
    );
    assert!(s.w[2] > 0.0);
    // X-Plane 11: Q, P, R in rad/s.
    let packet = xplane_packet(
        g_load(1.0, 0.0, 0.0),
        rates(0.1, 0.2, 0.3),
        attitude_deg(0.0, 0.0, 0.0),
    );
    let s = decode_one(&mut XPlaneDecoder::new(XPlaneVersion::V11), &packet);
    close3(s.w, [0.2, 0.1, 0.3], 1e-7);
}

#[test]
fn xplane_refusals_and_packets_without_motion() {
    let mut d = XPlaneDecoder::new(XPlaneVersion::V12);
    assert!(matches!(d.decode(b"DAT"), Err(LiveError::Truncated { .. })));
    let good = xplane_packet(
        g_load(1.0, 0.0, 0.0),
        rates(0.0, 0.0, 0.0),
        attitude_deg(0.0, 0.0, 0.0),
    );
    assert!(matches!(
        d.decode(&good[..5 + 36 + 10]),
        Err(LiveError::Truncated {
            len: 51,
            expected: 77,
            ..
        })
    ));
    assert!(matches!(
        d.decode(b"DATA*"),
        Err(LiveError::Truncated { expected: 41, .. })
    ));
    let mut bad = good.clone();
    bad[0] = b'R';
    assert!(matches!(d.decode(&bad), Err(LiveError::Malformed { .. })));
    // Only speeds selected: well-formed, no motion.
    let speeds = record(Bytes::new().raw(b"DATA*"), 3, NONE8).done();
    assert!(matches!(d.decode(&speeds), Ok(None)));
    // Set 16 missing.
    let partial = record(
        record(Bytes::new().raw(b"DATA*"), 4, g_load(1.0, 0.0, 0.0)),
        17,
        NONE8,
    )
    .done();
    match d.decode(&partial) {
        Err(LiveError::Malformed { detail, .. }) => assert!(detail.contains("16"), "{detail}"),
        other => panic!("{other:?}"),
    }
    let nan = xplane_packet(
        g_load(f32::NAN, 0.0, 0.0),
        rates(0.0, 0.0, 0.0),
        attitude_deg(0.0, 0.0, 0.0),
    );
    assert!(matches!(
        d.decode(&nan),
        Err(LiveError::NonFinite {
            field: "g-load normal",
            ..
        })
    ));
    // Without set 1 the time is the receive time.
    let no_time = record(
        record(
            record(Bytes::new().raw(b"DATA\0"), 4, g_load(1.0, 0.0, 0.0)),
            16,
            rates(0.0, 0.0, 0.0),
        ),
        17,
        attitude_deg(0.0, 0.0, 0.0),
    )
    .done();
    let s = decode_one(&mut d, &no_time);
    assert!(s.t >= 0.0 && s.t < 60.0);
}

#[test]
fn xplane_encoder_writes_the_published_layout() {
    let s = sample(2.0, [0.0; 3], [0.0, 0.0, 0.1], Some([0.0, 0.0]));
    let mut buf = Vec::new();
    XPlaneEncoder::new(XPlaneVersion::V12)
        .encode(&s, &mut buf)
        .unwrap();
    let b = Bytes::new().raw(b"DATA*");
    let b = record(b, 1, [2.0, 2.0, 2.0, 2.0, -999.0, -999.0, -999.0, -999.0]);
    let b = record(b, 4, [0.0, 0.0, -999.0, -999.0, 1.0, 0.0, 0.0, -999.0]);
    let b = record(b, 16, rates(0.0, 0.0, 0.1f64.to_degrees() as f32));
    let b = record(b, 17, [0.0, 0.0, 0.0, 0.0, -999.0, -999.0, -999.0, -999.0]);
    assert_eq!(buf, b.done());
    XPlaneEncoder::new(XPlaneVersion::V11)
        .encode(&s, &mut buf)
        .unwrap();
    assert_eq!(
        &buf[5 + 36 * 2 + 4..5 + 36 * 2 + 16],
        &Bytes::new().f32s(&[0.0, 0.0, 0.1]).done()[..]
    );
}

// ---------------------------------------------------------------------------------------------
// Round trips: encode → decode gives the sample back.

/// A sample stream: accelerations and rates that vary, a constant bank and pitch with the body
/// rates of a steady turn at that attitude (so an orientation-carrying format can hold both).
fn steady_turn(k: u32, psi_dot: f64, phi: f64, theta: f64) -> Telemetry {
    let t = 5.0 + f64::from(k) * 0.01;
    let w = [
        -psi_dot * theta.sin(),
        psi_dot * phi.sin() * theta.cos(),
        psi_dot * phi.cos() * theta.cos(),
    ];
    let a = [
        2.0 * (t * 1.3).sin(),
        3.0 * (t * 0.7).cos(),
        0.5 * (t * 2.1).sin(),
    ];
    sample(t, a, w, Some([phi, theta]))
}

fn round_trip(name: &str, samples: &[Telemetry], tol_a: f64, tol_w: f64, skip_first_rate: bool) {
    let mut e = formats::encoder(name).unwrap();
    let mut d = formats::decoder(name).unwrap();
    let mut buf = Vec::new();
    for (k, s) in samples.iter().enumerate() {
        e.encode(s, &mut buf).unwrap();
        let got = decode_one(d.as_mut(), &buf);
        assert!((got.t - s.t).abs() < 1e-3, "{name} t: {} vs {}", got.t, s.t);
        close3(got.a, s.a, tol_a);
        if !(skip_first_rate && k == 0) {
            close3(got.w, s.w, tol_w);
        }
        close2(
            got.attitude.unwrap(),
            s.attitude.unwrap_or([0.0, 0.0]),
            1e-4,
        );
    }
}

#[test]
fn round_trips_of_every_format() {
    let turn: Vec<_> = (0..200).map(|k| steady_turn(k, 0.4, 0.08, -0.03)).collect();
    for name in ["outsim", "outsim2", "outsim2:d", "xplane", "xplane11"] {
        round_trip(name, &turn, 1e-5, 1e-6, false);
    }
    // F1 carries no rates: they come back from the orientation, to the int16 quantisation.
    round_trip("f1", &turn, 2e-3, 5e-3, true);
}

#[test]
fn f1_round_trip_without_attitude_keeps_the_rates() {
    let mut e = F1Encoder::new();
    let mut d = F1Decoder::new();
    let mut buf = Vec::new();
    for k in 0..100 {
        let t = f64::from(k) * 0.02;
        let s = sample(
            t,
            [1.0, -2.0, 0.3],
            [0.1, -0.05, 0.3 * (t * 2.0).sin()],
            None,
        );
        e.encode(&s, &mut buf).unwrap();
        let got = decode_one(&mut d, &buf);
        close3(got.a, s.a, 2e-3);
        if k > 0 {
            close3(got.w, s.w, 5e-3);
        }
    }
}

#[test]
fn encoders_refuse_non_finite_samples() {
    for &name in formats::NAMES {
        let mut e = formats::encoder(name).unwrap();
        let bad = sample(0.0, [f64::NAN, 0.0, 0.0], [0.0; 3], None);
        assert!(
            matches!(
                e.encode(&bad, &mut Vec::new()),
                Err(LiveError::NonFinite { .. })
            ),
            "{name}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// No allocation per decode (and none per encode once the buffer has grown).

#[test]
fn decoding_and_encoding_do_not_allocate() {
    let s = steady_turn(3, 0.2, 0.05, 0.02);
    for &name in formats::NAMES {
        let mut e = formats::encoder(name).unwrap();
        let mut d = formats::decoder(name).unwrap();
        let mut buf = Vec::with_capacity(2048);
        e.encode(&s, &mut buf).unwrap();
        d.decode(&buf).unwrap();
        let ((), n) = allocations_in(|| {
            for k in 0..50 {
                let s = steady_turn(4 + k, 0.2, 0.05, 0.02);
                e.encode(&s, &mut buf).unwrap();
                assert!(d.decode(&buf).unwrap().is_some());
            }
        });
        assert_eq!(n, 0, "{name}: {n} allocations in 50 encode + decode");
    }
    // A well-formed packet without motion does not allocate either.
    let mut d = F1Decoder::new();
    let other = f1_header(Bytes::new(), 2024, 6, 1, 1.0, 0)
        .zeros(1323)
        .done();
    assert_eq!(
        allocations_in(|| assert!(d.decode(&other).unwrap().is_none())).1,
        0
    );
}

// ---------------------------------------------------------------------------------------------
// Fuzzing: no byte string makes a decoder panic.

fn all_decoders() -> Vec<Box<dyn Decoder>> {
    let mut v: Vec<_> = formats::NAMES
        .iter()
        .map(|n| formats::decoder(n).unwrap())
        .collect();
    v.push(formats::decoder("outsim2:d").unwrap());
    v.push(formats::decoder("outsim2:8").unwrap());
    v.push(formats::decoder("outsim2:e").unwrap());
    v
}

fn check_sample_or_error(r: Result<Option<Telemetry>, LiveError>) {
    if let Ok(Some(s)) = r {
        assert!(
            s.validate("fuzz").is_ok(),
            "a decoder returned a non-finite sample: {s:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..1500)) {
        for mut d in all_decoders() {
            check_sample_or_error(d.decode(&bytes));
        }
    }

    #[test]
    fn arbitrary_outsim_sized_packets_never_panic(
        bytes in proptest::collection::vec(any::<u8>(), 64..=68),
        full in proptest::collection::vec(any::<u8>(), 276),
    ) {
        check_sample_or_error(OutSimDecoder::new().decode(&bytes));
        check_sample_or_error(OutSimDecoder::with_id().decode(&bytes));
        let lfst = [b"LFST".as_slice(), &bytes[4..]].concat();
        check_sample_or_error(OutSimDecoder::new().decode(&lfst));
        check_sample_or_error(OutSim2Decoder::new(0xd).unwrap().decode(&lfst));
        check_sample_or_error(OutSim2Decoder::new(0xe).unwrap().decode(&lfst));
        let pack2 = [b"LFST".as_slice(), &full].concat();
        check_sample_or_error(OutSim2Decoder::new(OSO_ALL).unwrap().decode(&pack2));
    }

    #[test]
    fn arbitrary_f1_motion_packets_never_panic(
        rest in proptest::collection::vec(any::<u8>(), 1349 - 7),
        player in prop_oneof![Just(0u8), 0u8..=255],
        format in prop_oneof![Just(2024u16), Just(2023u16), Just(2025), Just(2026), any::<u16>()],
        twice in any::<bool>(),
        cut in prop_oneof![Just(0usize), 0usize..100],
    ) {
        let mut p = Bytes::new().u16(format).raw(&[24, 1, 0, 1, 0]).raw(&rest).done();
        p[27] = player;
        p.truncate(p.len() - cut);
        let mut d = F1Decoder::new();
        check_sample_or_error(d.decode(&p));
        if twice {
            p[40] ^= 0x55;
            check_sample_or_error(d.decode(&p));
        }
    }

    #[test]
    fn arbitrary_xplane_records_never_panic(
        records in proptest::collection::vec(
            (prop_oneof![Just(1i32), Just(4), Just(16), Just(17), any::<i32>()],
             proptest::collection::vec(any::<u32>(), 8)),
            0..8),
        tail in 0usize..36,
    ) {
        let mut b = Bytes::new().raw(b"DATA*");
        for (index, values) in &records {
            b = b.i32(*index);
            for v in values {
                b = b.f32(f32::from_bits(*v));
            }
        }
        let mut p = b.done();
        p.extend(std::iter::repeat_n(0u8, tail));
        for v in [XPlaneVersion::V11, XPlaneVersion::V12] {
            // Twice, and with the records' bytes perturbed, through one decoder: the version
            // check's state across packets.
            let mut d = XPlaneDecoder::new(v);
            check_sample_or_error(d.decode(&p));
            check_sample_or_error(d.decode(&p));
            let mut q = p.clone();
            for (i, b) in q.iter_mut().enumerate().skip(5) {
                *b ^= (i as u8).wrapping_mul(37);
            }
            check_sample_or_error(d.decode(&q));
        }
    }

    #[test]
    fn encoded_samples_decode_back(
        a in proptest::array::uniform3(-60.0f64..60.0),
        w in proptest::array::uniform3(-3.0f64..3.0),
        phi in -0.6f64..0.6,
        theta in -0.6f64..0.6,
        t in 0.0f64..3600.0,
    ) {
        let s = sample(t, a, w, Some([phi, theta]));
        for name in ["outsim", "outsim:id", "outsim2", "xplane", "xplane11", "f1"] {
            let mut buf = Vec::new();
            formats::encoder(name).unwrap().encode(&s, &mut buf).unwrap();
            let got = decode_one(formats::decoder(name).unwrap().as_mut(), &buf);
            let tol = 1e-5 * (1.0 + a.iter().fold(0.0f64, |m, v| m.max(v.abs())));
            if name == "f1" {
                // Attitude through int16 direction vectors; rates need two packets.
                close3(got.a, s.a, tol + 3e-3);
                close2(got.attitude.unwrap(), [phi, theta], 2e-4);
            } else {
                close3(got.a, s.a, tol);
                close3(got.w, s.w, 1e-5);
                close2(got.attitude.unwrap(), [phi, theta], 1e-6);
            }
            prop_assert!((got.t - t).abs() < 1e-3, "{name}: t {} for {t}", got.t);
        }
    }
}
