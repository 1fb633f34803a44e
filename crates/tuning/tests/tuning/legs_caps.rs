//! The legs-mode caps search: the start point is the box MPC (a tie, J = 1), a wider point's
//! objective is the worst ratio computed here a second way from the runs, and bad settings are
//! typed errors.

use mca_cueing::sixdof::{self, LEGS_AXES, LimitsMode, SixDofConfig};
use mca_cueing::{Channel, Recording};
use mca_metaheuristics::{Evaluation, Problem};
use mca_tuning::TuningError;
use mca_tuning::fidelity::Param;
use mca_tuning::legs_caps::LegsCapsProblem;

/// The first 8 s of the built-in lap (longitudinal and lateral motion).
fn drives() -> Vec<Recording> {
    let lap = Recording::builtin_lap(0.01).unwrap();
    vec![lap.truncated(800).unwrap()]
}

/// The box MPC at short horizons (the set-up of the long ones costs seconds), and the same
/// tables in legs mode.
fn configs() -> (SixDofConfig, SixDofConfig) {
    let reference = SixDofConfig::default().with_horizons(150, 4);
    let mut base = reference.clone();
    base.limits = LimitsMode::Legs;
    (base, reference)
}

#[test]
fn the_start_is_the_box_mpc_and_a_wider_point_is_scored_by_its_worst_ratio() {
    let (base, reference) = configs();
    let drives = drives();
    let p = LegsCapsProblem::new(base, &reference, drives.clone()).unwrap();
    // x = 0: the box's caps and acceleration, so the legs mode gives the box MPC's run.
    let start = p.score(&[0.0; 6]).unwrap();
    assert_eq!(&start.caps, p.box_axes());
    assert_eq!(start.caps, *reference.validate().unwrap().half_widths());
    let box_a = reference
        .validate()
        .unwrap()
        .channel(Channel::Longitudinal)
        .limits()
        .acceleration_max;
    assert_eq!(start.acceleration, [box_a; 6]);
    let j = start.j.unwrap();
    assert!((j - 1.0).abs() < 1e-6, "J = {j} at the start");

    // A wider point: caps between the box and LEGS_AXES, a lower certified acceleration, and J
    // the worst ratio of the criteria, computed again here from the two runs.
    let x = [0.5, 1.0, 0.3, 0.8, 0.2, 0.6];
    let (cfg, caps, a) = p.candidate(&x).unwrap();
    for i in 0..6 {
        let want = p.box_axes()[i] + x[i] * (LEGS_AXES[i] - p.box_axes()[i]);
        assert!((caps[i] - want).abs() < 1e-12, "axis {i}");
    }
    // Surge and pitch keep the box's acceleration where that is certified (it is here), the
    // others share a lower one, and the configuration validates (the legs follow them).
    let box_a = reference
        .validate()
        .unwrap()
        .channel(Channel::Longitudinal)
        .limits()
        .acceleration_max;
    assert_eq!([a[0], a[4]], [box_a; 2], "{a:?}");
    assert!(
        a.iter().all(|&v| v > 0.0 && v <= box_a),
        "{a:?} against the box's {box_a}"
    );
    assert!([1, 2, 3, 5].iter().all(|&i| a[i] == a[1]), "{a:?}");
    let legs = sixdof::simulate(&cfg.validate().unwrap(), &drives[0]).unwrap();
    let boxed = sixdof::simulate(&reference.validate().unwrap(), &drives[0]).unwrap();
    assert_eq!(legs.violations(), 0);
    let mut worst = f64::NEG_INFINITY;
    for c in Channel::ALL {
        let (m, r) = (legs.metrics(c), boxed.metrics(c));
        for (e, re) in [(m.rmse_f_hat, r.rmse_f_hat), (m.rmse_w_hat, r.rmse_w_hat)] {
            if re > 1e-9 {
                worst = worst.max(e / re);
            }
        }
        for (cc, rc) in [(m.cc_f_hat, r.cc_f_hat), (m.cc_w_hat, r.cc_w_hat)] {
            if let (Some(cc), Some(rc)) = (cc, rc) {
                worst = worst.max((1.0 - cc) / (1.0 - rc));
            }
        }
    }
    let s = p.score(&x).unwrap();
    assert!(
        (s.j.unwrap() - worst).abs() < 1e-12,
        "{s:?} against {worst}"
    );
    assert!(matches!(p.evaluate(&x), Evaluation::Fitness(v) if v == s.j.unwrap()));
    // The per-drive report holds the same ratios: its largest is J, its stroke the score's.
    let rows = p.per_drive(&x).unwrap();
    assert_eq!(rows.len(), 1);
    let largest = rows[0]
        .ratios
        .iter()
        .flatten()
        .flatten()
        .fold(f64::MIN, |a, &b| a.max(b));
    assert_eq!(largest, s.j.unwrap());
    assert_eq!(rows[0].stroke, s.stroke);
    assert_eq!(rows[0].violations, 0);
}

#[test]
fn bad_settings_are_typed_errors() {
    let (base, reference) = configs();
    let e = LegsCapsProblem::new(reference.clone(), &reference, drives()).unwrap_err();
    assert!(
        matches!(
            e,
            TuningError::InvalidSetting {
                field: "limits",
                ..
            }
        ),
        "{e}"
    );
    let e = LegsCapsProblem::new(base.clone(), &base, drives()).unwrap_err();
    assert!(
        matches!(
            e,
            TuningError::InvalidSetting {
                field: "reference.limits",
                ..
            }
        ),
        "{e}"
    );
    let e = LegsCapsProblem::new(base.clone(), &reference, vec![]).unwrap_err();
    assert!(
        matches!(
            e,
            TuningError::InvalidSetting {
                field: "drives",
                ..
            }
        ),
        "{e}"
    );
    let p = LegsCapsProblem::new(base, &reference, drives()).unwrap();
    for x in [vec![0.5; 5], vec![0.5, 0.5, 0.5, 0.5, 0.5, 1.5]] {
        let e = p.candidate(&x).unwrap_err();
        assert!(
            matches!(e, TuningError::InvalidSetting { field: "x", .. }),
            "{e}"
        );
    }
}

#[test]
fn channel_fields_are_searched_after_the_caps() {
    let (base, reference) = configs();
    let lat = base[Channel::Lateral].weights.rotation_rate;
    let p = LegsCapsProblem::new(base.clone(), &reference, drives())
        .unwrap()
        .with_channel_params(
            Channel::Lateral,
            vec![Param::log(
                "weights.rotation_rate",
                lat / 100.0,
                lat * 100.0,
            )],
        )
        .unwrap();
    assert_eq!(p.dimension(), 7);
    let (lo, hi) = p.bounds();
    assert!(
        (lo[6] - (lat / 100.0).log10()).abs() < 1e-12
            && (hi[6] - (lat * 100.0).log10()).abs() < 1e-12
    );
    // The seventh coordinate sets the lateral table's field (log scale) and nothing else.
    let x = [0.5, 1.0, 0.3, 0.8, 0.2, 0.6, (lat * 10.0).log10()];
    let (cfg, _, _) = p.candidate(&x).unwrap();
    let want = lat * 10.0;
    assert!((cfg[Channel::Lateral].weights.rotation_rate - want).abs() < 1e-9 * want);
    let plain = LegsCapsProblem::new(base, &reference, drives()).unwrap();
    let (mut other, _, _) = plain.candidate(&x[..6]).unwrap();
    other[Channel::Lateral].weights.rotation_rate = cfg[Channel::Lateral].weights.rotation_rate;
    assert_eq!(other, cfg);
    // At the table's own value the score is the six-cap score.
    let mut at_base = x;
    at_base[6] = lat.log10();
    let (a, b) = (p.score(&at_base).unwrap(), plain.score(&x[..6]).unwrap());
    assert!(
        (a.j.unwrap() - b.j.unwrap()).abs() < 1e-9 * b.j.unwrap(),
        "{a:?} {b:?}"
    );
    // Outside the field's bounds, a wrong length, an unknown field: typed errors.
    let mut out = x;
    out[6] = (lat * 1000.0).log10();
    for bad in [&out[..], &x[..6]] {
        let e = p.candidate(bad).unwrap_err();
        assert!(
            matches!(e, TuningError::InvalidSetting { field: "x", .. }),
            "{e}"
        );
    }
    let e = plain
        .with_channel_params(
            Channel::Lateral,
            vec![Param::linear("weights.nope", 0.0, 1.0)],
        )
        .unwrap_err();
    assert!(
        matches!(
            e,
            TuningError::InvalidSetting {
                field: "params",
                ..
            }
        ),
        "{e}"
    );
}
