//! The box-shape search: every candidate box is the largest certified one of its shape (and its
//! configuration validates), the objective is the mean normalised error computed here a second
//! way from the 6-DoF runs, and bad settings are typed errors.

use mca_cueing::sixdof::{self, LEGS_AXES, LimitsMode, SixDofConfig};
use mca_cueing::{Channel, Recording, WashoutConfig};
use mca_hexapod::{Geometry, InscribedBoxSettings};
use mca_metaheuristics::{Evaluation, Problem};
use mca_tuning::TuningError;
use mca_tuning::box_shape::{BoxShapeProblem, X_MIN};

/// Two 8 s windows of the built-in lap: its start (longitudinal and lateral motion) and the
/// stretch with its first heave (from 50 s).
fn drives() -> Vec<Recording> {
    let lap = Recording::builtin_lap(0.01).unwrap();
    let late = Recording::from_columns(
        "lap-51s",
        0.01,
        0.0,
        std::array::from_fn(|i| lap.a(i)[5000..5800].to_vec()),
        std::array::from_fn(|i| lap.w(i)[5000..5800].to_vec()),
        [None, None, None],
    )
    .unwrap();
    vec![lap.truncated(800).unwrap(), late]
}

/// The shipped 6-DoF default at short horizons (the set-up of the long ones costs seconds).
fn base() -> SixDofConfig {
    SixDofConfig::default().with_horizons(150, 4)
}

#[test]
fn every_candidate_is_the_largest_certified_box_of_its_shape() {
    let p = BoxShapeProblem::new(base(), drives()).unwrap();
    let g = Geometry::midsize();
    let settings = InscribedBoxSettings {
        stroke_margin: sixdof::STROKE_MARGIN,
        ..InscribedBoxSettings::default()
    };
    // (Each point costs a few dozen certificates.)
    for x in [[1.0; 6], [0.2, 1.0, 0.1, 0.9, 0.4, X_MIN]] {
        let (cfg, h, rates) = p.candidate(&x).unwrap();
        // Certified, and inside the shape on every axis.
        assert!(g.check_box(&h, &settings).unwrap().is_certified(), "{x:?}");
        let shape: [f64; 6] = std::array::from_fn(|i| x[i] * LEGS_AXES[i]);
        assert!(h.iter().zip(&shape).all(|(a, b)| *a <= *b), "{h:?}");
        // The largest (to the bisection's 1e-3 and the 4-decimal rounding): unless the box is
        // the shape itself, 1 % more along the shape is not certified.
        let s = h[0] / shape[0];
        if s < 0.99 {
            let more = shape.map(|w| w * (s * 1.01 + 2e-4 / w));
            assert!(
                !g.check_box(&more, &settings).unwrap().is_certified(),
                "{x:?}: {h:?} is not the largest"
            );
        }
        // Its configuration validates (the rates are certified with the box) and has the box.
        let v = cfg.validate().unwrap();
        assert_eq!(v.half_widths(), &h);
        assert_eq!(rates.0, [sixdof::SIX_DOF_VELOCITY; 6]);
        assert!(rates.1[0] > 0.0);
    }
}

#[test]
fn the_objective_is_the_mean_normalised_error() {
    let drives = drives();
    let p = BoxShapeProblem::new(base(), drives.clone()).unwrap();
    // A second computation from the runs: the MPC and the washout on the shipped box.
    let v = base().validate().unwrap();
    let (mut sum, mut n) = (0.0, 0);
    for d in &drives {
        let mpc = sixdof::simulate(&v, d).unwrap();
        let mut w = sixdof::washout(&v, &WashoutConfig::default()).unwrap();
        let wash = sixdof::run(&mut w, d, &v).unwrap();
        for c in Channel::ALL {
            let (m, b) = (mpc.metrics(c), wash.metrics(c));
            let mut terms = Vec::new();
            if b.rmse_f_hat > 1e-9 {
                terms.push(m.rmse_f_hat / b.rmse_f_hat);
            }
            if b.rmse_w_hat > 1e-9 {
                terms.push(m.rmse_w_hat / b.rmse_w_hat);
            }
            if !terms.is_empty() {
                sum += terms.iter().sum::<f64>() / terms.len() as f64;
                n += 1;
            }
        }
    }
    // Both drives excite several channels, the second one heave.
    assert!(n >= 5, "{n} channel terms");
    let base = p.score_base().unwrap();
    let j = base.j.unwrap();
    assert!(
        (j - sum / n as f64).abs() < 1e-12,
        "{j} vs {}",
        sum / n as f64
    );
    assert_eq!(&base.half_widths, v.half_widths());
}

#[test]
fn bad_settings_are_typed_errors() {
    let p = BoxShapeProblem::new(base(), drives()).unwrap();
    for x in [vec![0.5; 5], vec![0.0; 6], vec![1.5; 6], vec![f64::NAN; 6]] {
        match p.candidate(&x) {
            Err(TuningError::InvalidSetting { field, .. }) => assert_eq!(field, "x"),
            other => panic!("{x:?}: {other:?}"),
        }
        assert!(matches!(p.evaluate(&x), Evaluation::Rejected { .. }));
    }
    let legs = SixDofConfig::for_platform(sixdof::GeometryPreset::Midsize, LimitsMode::Legs);
    assert!(matches!(
        BoxShapeProblem::new(legs, drives()),
        Err(TuningError::InvalidSetting {
            field: "limits",
            ..
        })
    ));
    assert!(matches!(
        BoxShapeProblem::new(SixDofConfig::default(), Vec::new()),
        Err(TuningError::InvalidSetting {
            field: "drives",
            ..
        })
    ));
    // A drive that excites nothing cannot normalise the objective.
    let still = Recording::from_columns(
        "still",
        0.01,
        0.0,
        std::array::from_fn(|_| vec![0.0; 300]),
        std::array::from_fn(|_| vec![0.0; 300]),
        [None, None, None],
    )
    .unwrap();
    assert!(matches!(
        BoxShapeProblem::new(SixDofConfig::default(), vec![still]),
        Err(TuningError::UnusableScenario { .. })
    ));
    assert!(
        sixdof::derive_box_along(&Geometry::midsize(), &[0.1, 0.1, 0.0, 0.1, 0.1, 0.1], 0.01)
            .is_err()
    );
}
