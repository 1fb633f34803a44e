//! The built-in 35 s drive (shape, rest, its pitch rate the derivative of its pitch, bad `dt`),
//! longitudinal CSV recordings (any column order, resampling, errors naming the line and the
//! column) and the sample check naming the field.

use crate::longitudinal;
use mca_cueing::recording::{PITCH_GAIN, ReadOptions};
use mca_cueing::{Channel, ChannelSample, CueingError, Recording};

#[test]
fn builtin_has_expected_shape_and_comes_to_rest() {
    let s = Recording::builtin(0.01)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    assert_eq!(s.len(), 3501);
    assert!((s.duration() - 35.0).abs() < 1e-9);
    // Exact trapezoidal integral of a_x: speed never negative (beyond discretisation noise)
    // and ≈ 0 at the end.
    let mut v = 0.0f64;
    let mut vmin = 0.0f64;
    let mut vmax = 0.0f64;
    for k in 1..s.len() {
        v += 0.5 * (s.a()[k - 1] + s.a()[k]) * s.dt();
        vmin = vmin.min(v);
        vmax = vmax.max(v);
    }
    assert!(v.abs() < 1e-3, "final speed {v}");
    assert!(vmin > -1e-3, "speed went negative: {vmin}");
    assert!(vmax > 15.0 && vmax < 30.0, "top speed {vmax}");
    // Standstill at the start and end.
    assert_eq!(s.a()[0], 0.0);
    assert!(s.a()[s.len() - 1].abs() < 1e-12);
}

#[test]
fn builtin_pitch_rate_is_derivative_of_pitch() {
    let s = Recording::builtin(0.01)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let th = s.tilt().unwrap();
    let w = s.w();
    // Central difference of θ matches θ̇ to O(dt²).
    for k in 1..s.len() - 1 {
        let d = (th[k + 1] - th[k - 1]) / (2.0 * s.dt());
        assert!((d - w[k]).abs() < 2e-3, "k={k}: {d} vs {}", w[k]);
    }
    // Squat under acceleration, dive under braking: static gain k_θ.
    let k_launch = (4.5 / 0.01) as usize;
    assert!((th[k_launch] - PITCH_GAIN * 3.5).abs() < 1e-4);
    let k_brake = (18.5 / 0.01) as usize;
    assert!((th[k_brake] + PITCH_GAIN * 3.0).abs() < 1e-4);
}

#[test]
fn builtin_rejects_bad_dt() {
    assert!(Recording::builtin(0.0).is_err());
    assert!(Recording::builtin(f64::NAN).is_err());
}

#[test]
fn csv_any_order_and_resampling() {
    let csv = "# comment\ntheta,t,a_x,w_pitch\n0,0,0,0\n0.1,0.05,1.0,2.0\n\n0.1,0.1,1.0,2.0\n";
    let s = longitudinal(csv, 0.01, "x", &ReadOptions::default()).unwrap();
    assert_eq!(s.len(), 11);
    assert!((s.a()[2] - 0.4).abs() < 1e-12);
    assert!((s.w()[3] - 1.2).abs() < 1e-12);
    assert!((s.tilt().unwrap()[1] - 0.02).abs() < 1e-12);
    assert!((s.a()[10] - 1.0).abs() < 1e-12);
}

fn err_of(csv: &str) -> CueingError {
    longitudinal(csv, 0.01, "x", &ReadOptions::default()).unwrap_err()
}

#[test]
fn csv_errors_name_line_and_column() {
    match err_of("t,a_x,w_pitch\n0,0,0\n0.01,abc,0\n") {
        CueingError::Csv { line, column, .. } => {
            assert_eq!(line, 3);
            assert_eq!(column, "a_x");
        }
        e => panic!("{e}"),
    }
    match err_of("t,a_x,w_pitch\n0,0,0\n0.01,0,NaN\n") {
        CueingError::Csv { line, column, .. } => {
            assert_eq!(line, 3);
            assert_eq!(column, "w_pitch");
        }
        e => panic!("{e}"),
    }
    match err_of("t,a_x,w_pitch\n0,0,0\n0.02,0,0\n0.02,0,0\n") {
        CueingError::Csv { line, column, .. } => {
            assert_eq!(line, 4);
            assert_eq!(column, "t");
        }
        e => panic!("{e}"),
    }
    match err_of("t,a_x,w_pitch\n0,0,0\n0.02,0\n") {
        CueingError::Csv { line, column, .. } => {
            assert_eq!(line, 3);
            assert_eq!(column, "*");
        }
        e => panic!("{e}"),
    }
    assert!(matches!(
        err_of("t,a_x\n0,0\n1,1\n"),
        CueingError::CsvHeader { .. }
    ));
    assert!(matches!(
        err_of("t,a_x,w_pitch,foo\n"),
        CueingError::CsvHeader { .. }
    ));
    assert!(matches!(err_of(""), CueingError::CsvHeader { .. }));
    assert!(matches!(
        err_of("t,a_x,w_pitch\n0,0,0\n"),
        CueingError::InvalidScenario { .. }
    ));
}

#[test]
fn sample_validation_names_field() {
    let s = ChannelSample {
        t: 0.0,
        a: 1.0,
        w: f64::NAN,
        tilt: None,
    };
    match s.validate().unwrap_err() {
        CueingError::NonFiniteSample { field, .. } => assert_eq!(field, "w_pitch"),
        e => panic!("{e}"),
    }
}
