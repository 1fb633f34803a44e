//! The built-in 6-DoF lap ([`Recording::builtin_lap`]): shape, realism and the
//! consistency of its vehicle model.

use mca_cueing::recording::lap::{
    LAP_BUMPS, LAP_CORNERS, LAP_DURATION, LAP_LANE_CHANGE, LapProfile, LapSpec, ROLL_GAIN,
};
use mca_cueing::{Channel, CueingError, Recording};

fn lap() -> Recording {
    Recording::builtin_lap(0.01).unwrap()
}

#[test]
fn length_dt_and_name() {
    for dt in [0.01, 0.005, 0.02, 0.1] {
        let s = Recording::builtin_lap(dt).unwrap();
        assert_eq!(s.len(), (LAP_DURATION / dt).round() as usize + 1, "dt={dt}");
        assert_eq!((s.dt(), s.name()), (dt, "builtin-lap"));
        assert!((s.duration() - LAP_DURATION).abs() < 1e-9);
        assert!((60.0..=90.0).contains(&s.duration()));
        assert_eq!(s.t()[0], 0.0);
        assert!(s.warnings().is_empty());
        assert_eq!(s.sample(0).att_known, [true; 3]);
    }
}

#[test]
fn speed_never_negative_and_ends_at_rest() {
    let s = lap();
    let p = LapProfile::new();
    let mut vmax = 0.0f64;
    for &t in s.t() {
        let v = p.speed(t);
        assert!(v >= 0.0, "t={t}: {v}");
        vmax = vmax.max(v);
    }
    assert!(vmax > 20.0 && vmax <= 30.0, "top speed {vmax}");
    // The speed is the integral of a_x: the trapezoidal sum of the samples agrees.
    let mut v = 0.0f64;
    let mut vmin = 0.0f64;
    for k in 1..s.len() {
        v += 0.5 * (s.a(0)[k - 1] + s.a(0)[k]) * s.dt();
        vmin = vmin.min(v);
        assert!((v - p.speed(s.t()[k])).abs() < 1e-3, "k={k}");
    }
    assert!(vmin > -1e-3, "{vmin}");
    // At rest at both ends: no acceleration, no turning, no motion of the body.
    assert!(p.speed(LAP_DURATION) < 1e-9);
    assert!(p.speed(LAP_DURATION - 3.0) < 1e-9);
    for k in [0, s.len() - 1] {
        let m = s.sample(k);
        for i in 0..3 {
            assert!(m.a[i].abs() < 1e-6, "k={k} a{i}={}", m.a[i]);
            assert!(m.w[i].abs() < 1e-6, "k={k} w{i}={}", m.w[i]);
        }
        assert!(m.att[0].abs() < 1e-6 && m.att[1].abs() < 1e-6);
    }
    // A launch from standstill.
    assert_eq!(p.speed(1.9), 0.0);
    assert!(s.a(0)[300] > 2.0);
}

#[test]
fn every_column_finite_and_realistic() {
    let s = lap();
    for m in s.samples() {
        m.validate().unwrap();
        assert!(m.a[0].abs() <= 7.0, "{m:?}");
        assert!(m.a[1].abs() <= 8.0, "{m:?}");
        assert!(m.a[0].hypot(m.a[1]) <= 8.0, "{m:?}");
        assert!(m.a[2].abs() <= 5.0, "{m:?}");
        assert!(m.att[0].abs() < 0.07 && m.att[1].abs() < 0.05, "{m:?}");
        assert!(m.w[0].abs() < 0.3 && m.w[1].abs() < 0.3, "{m:?}");
    }
    // Braking (−6 m/s²) and acceleration both present.
    assert!(s.a(0).iter().any(|&a| a < -5.5));
    assert!(s.a(0).iter().any(|&a| a > 2.5));
    // Every channel projects.
    for c in Channel::ALL {
        assert_eq!(s.channel(c).unwrap().len(), s.len());
    }
}

#[test]
fn lateral_acceleration_is_speed_times_yaw_rate() {
    let s = lap();
    let p = LapProfile::new();
    let mut psi = 0.0;
    for k in 0..s.len() {
        let t = s.t()[k];
        let (v, w) = (p.speed(t), s.w(2)[k]);
        assert_eq!(w, v * p.curvature(t), "k={k}");
        assert!(
            (s.a(1)[k] - v * w).abs() <= 1e-12 * (1.0 + s.a(1)[k].abs()),
            "k={k}"
        );
        // ψ is the integral of ω_ψ (trapezoid vs RK4).
        if k > 0 {
            psi += 0.5 * (s.w(2)[k - 1] + w) * s.dt();
            assert!((s.att(2).unwrap()[k] - psi).abs() < 1e-3, "k={k}");
        }
    }
}

#[test]
fn left_and_right_corners_and_the_lane_change() {
    let s = lap();
    let a_y = s.a(1);
    assert!(a_y.iter().any(|&a| a > 3.0), "no right corner");
    assert!(a_y.iter().any(|&a| a < -3.0), "no left corner");
    assert!(LAP_CORNERS.iter().any(|c| c.3 > 0.0) && LAP_CORNERS.iter().any(|c| c.3 < 0.0));
    // The double lane change: left first, then back; heading back to where it was.
    let (t0, period, pause, _) = LAP_LANE_CHANGE;
    let at = |t: f64| (t / s.dt()).round() as usize;
    assert!(a_y[at(t0 + 0.25 * period)] < -3.0);
    assert!(a_y[at(t0 + 0.75 * period)] > 3.0);
    assert!(a_y[at(t0 + period + pause + 0.25 * period)] > 3.0);
    let psi = s.att(2).unwrap();
    let before = psi[at(t0 - 0.1)];
    let after = psi[at(t0 + 2.0 * period + pause + 0.1)];
    assert!((after - before).abs() < 1e-3, "{before} -> {after}");
    // Braking into corner 2: strong deceleration while the curvature builds.
    let t2 = LAP_CORNERS[1].0;
    assert!(s.a(0)[at(t2 - 0.5)] < -3.0);
    assert!(s.a(0)[at(t2 + 0.3)] < -0.5 && a_y[at(t2 + 0.3)] < -0.1);
}

#[test]
fn roll_is_out_of_the_corner() {
    let s = lap();
    let (a_y, phi) = (s.a(1), s.att(0).unwrap());
    for &(t0, ramp, hold, _) in &LAP_CORNERS {
        // Late in the hold the roll mode has settled: φ ≈ −k_φ a_y.
        let k = ((t0 + ramp + 0.9 * hold) / s.dt()).round() as usize;
        assert!(a_y[k].abs() > 3.0);
        assert!(
            phi[k] * a_y[k] < 0.0,
            "t0={t0}: φ={} a_y={}",
            phi[k],
            a_y[k]
        );
        assert!((phi[k] + ROLL_GAIN * a_y[k]).abs() < 0.1 * ROLL_GAIN * a_y[k].abs());
    }
    // w_roll is the derivative of φ, w_pitch that of θ.
    let th = s.att(1).unwrap();
    for k in 1..s.len() - 1 {
        let dphi = (phi[k + 1] - phi[k - 1]) / (2.0 * s.dt());
        let dth = (th[k + 1] - th[k - 1]) / (2.0 * s.dt());
        assert!((dphi - s.w(0)[k]).abs() < 2e-3, "k={k}");
        assert!((dth - s.w(1)[k]).abs() < 5e-3, "k={k}");
    }
}

#[test]
fn bumps_are_felt_vertically_and_in_pitch() {
    let s = lap();
    let a_z = s.a(2);
    assert!(a_z.iter().any(|&a| a.abs() > 1.0));
    let at = |t: f64| (t / s.dt()).round() as usize;
    let first = LAP_BUMPS[0].0;
    // Nothing before the first bump; going up over it is a_z < 0 (up) first.
    assert!(a_z[..at(first)].iter().all(|&a| a == 0.0));
    let k = (at(first)..s.len()).find(|&k| a_z[k].abs() > 0.1).unwrap();
    assert!(a_z[k] < 0.0, "{}", a_z[k]);
    // A small pitch excitation over the bumps (the car cruises: no a_x there).
    let w_pitch = &s.w(1)[at(first)..at(first + 5.0)];
    assert!(w_pitch.iter().any(|w| w.abs() > 0.01));
    assert!(s.a(0)[at(first)..at(first + 5.0)].iter().all(|&a| a == 0.0));
}

#[test]
fn deterministic() {
    assert_eq!(lap(), lap());
    assert_eq!(
        Recording::builtin_lap(0.02).unwrap(),
        Recording::builtin_lap(0.02).unwrap()
    );
}

#[test]
fn dt_out_of_range_is_an_error() {
    for dt in [0.0, -0.01, 0.1000001, 1.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(
                Recording::builtin_lap(dt),
                Err(CueingError::InvalidScenario { .. })
            ),
            "dt={dt}"
        );
    }
}

/// FNV-1a (64 bit) over the little-endian bits of every sample, column by column (`a_x, a_y,
/// a_z, w_roll, w_pitch, w_yaw, phi, theta, psi`), and the sums of squares per column.
fn checksum(s: &Recording) -> (u64, Vec<f64>) {
    let mut cols: Vec<&[f64]> = vec![s.a(0), s.a(1), s.a(2), s.w(0), s.w(1), s.w(2)];
    for i in 0..3 {
        cols.push(s.att(i).unwrap());
    }
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut sums = Vec::new();
    for c in &cols {
        let mut sum = 0.0f64;
        for &v in c.iter() {
            sum += v * v;
            for b in v.to_bits().to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        sums.push(sum);
    }
    (h, sums)
}

/// `builtin_lap` is bit for bit what it was before the model was parameterised by `LapSpec`:
/// the constants below were printed by the implementation of commit bd89600 (the hard-coded
/// tables), running this `checksum` and `{:?}` of the samples, before the refactoring.
#[test]
fn bit_for_bit_the_pre_lap_spec_output() {
    let expected: [(f64, usize, u64, [f64; 9]); 3] = [
        (
            0.01,
            8501,
            0x5ddc_f667_9fc0_6740,
            [
                25615.30000000008,
                55798.63166498427,
                295.05529139856804,
                2.6787185808783853,
                0.548369408035779,
                214.4395512117255,
                3.6256024305437604,
                0.23847787133490636,
                5407.437733903096,
            ],
        ),
        (
            0.02,
            4251,
            0x9b1d_b8e1_39a0_52fb,
            [
                12807.651371169955,
                27899.315833238008,
                150.2907616611537,
                1.3393593257935454,
                0.2741681661490209,
                107.21977560930767,
                1.812801216800117,
                0.11923893563738194,
                2703.718976084766,
            ],
        ),
        (
            0.005,
            17001,
            0xaad7_ae95_1342_4060,
            [
                51230.600000000115,
                111597.26332977541,
                582.2122980078356,
                5.357437153000761,
                1.096738857623766,
                428.8791024226085,
                7.2512048607050845,
                0.4769557431965653,
                10814.875249165043,
            ],
        ),
    ];
    for (dt, n, hash, sums) in expected {
        let s = Recording::builtin_lap(dt).unwrap();
        assert_eq!(s.len(), n, "dt={dt}");
        let (h, ss) = checksum(&s);
        assert_eq!(ss, sums, "dt={dt}");
        assert_eq!(h, hash, "dt={dt}: {h:#018x}");
    }
    // A few exact samples at dt = 0.01.
    let s = lap();
    let m = s.sample(1234);
    assert_eq!(m.a, [0.0, 0.6568425670774223, -0.0]);
    assert_eq!(
        m.w,
        [
            -0.012435693484185618,
            -5.769449013712874e-6,
            0.03647099206426553
        ]
    );
    assert_eq!(
        m.att,
        [
            -0.0012414318312621202,
            -4.5768357627845754e-7,
            0.004204530984169564
        ]
    );
    let m = s.sample(4321);
    assert_eq!(m.a, [0.0, -1.772082340030106, -0.0]);
    assert_eq!(
        m.w,
        [
            0.03529709350693323,
            7.814795502248347e-6,
            -0.0818135891057297
        ]
    );
    assert_eq!(
        m.att,
        [
            0.002909357742385883,
            -2.2597114178434477e-7,
            -0.5441346197850018
        ]
    );
    let m = s.sample(5120);
    assert_eq!(m.a, [0.0, 0.0, 1.0504747647836683]);
    assert_eq!(m.w, [0.0002783560405317819, 0.042402643822801823, 0.0]);
    assert_eq!(
        m.att,
        [
            -6.563349138408263e-5,
            0.007532866057962186,
            -0.5353390647455205
        ]
    );
    // The spec route is the same function.
    assert_eq!(
        Recording::from_lap_spec(&LapSpec::builtin(), 0.01).unwrap(),
        s
    );
    assert_eq!(
        LapProfile::from_spec(&LapSpec::builtin()).unwrap(),
        LapProfile::new()
    );
}
