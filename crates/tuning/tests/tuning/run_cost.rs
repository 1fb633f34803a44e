//! The cost checks of one `simulate` or `compare --channels all` run
//! (`mca_tuning::run_cost`): reading a drive refused above the memory limit before it is read,
//! and the compare's estimate as the sum of its two runs.

use mca_cueing::drive::ReadBound;
use mca_cueing::sixdof::build_config;
use mca_tuning::TuningError;
use mca_tuning::cost::{self, MAX_BYTES, SCENARIO_BYTES, SixOutputs};
use mca_tuning::run_cost::{
    MOTION_SAMPLE_BYTES, check_reading, check_six_dof_reading, compare_six_dof, simulate_six_dof,
};

/// The most samples held within the limit at `per_sample` bytes each.
fn most(per_sample: f64) -> usize {
    (MAX_BYTES / per_sample).floor() as usize
}

/// Refused just above the limit (not at it) unless allowed; the message names what is read and
/// the memory it would take.
#[test]
fn reading_is_refused_above_the_memory_limit() {
    let n = most(SCENARIO_BYTES);
    let at = ReadBound::Recording { max_samples: n };
    assert!(check_reading(at, SCENARIO_BYTES, false).is_ok());
    let over = ReadBound::Recording { max_samples: n + 1 };
    assert!(check_reading(over, SCENARIO_BYTES, true).is_ok());
    let e = check_reading(over, SCENARIO_BYTES, false).unwrap_err();
    let bytes = (n + 1) as f64 * SCENARIO_BYTES;
    assert!(matches!(e, TuningError::ReadingTooLarge { bytes: b, .. } if b == bytes));
    assert_eq!(
        e.to_string(),
        format!(
            "refusing to start: --max-samples {} lets the recording take up to {} before any \
             check; pass --allow-expensive as well",
            n + 1,
            cost::fmt_bytes(bytes)
        )
    );
    let lap = ReadBound::BuiltinLap {
        dt: 0.001,
        samples: n + 1,
    };
    let text = check_reading(lap, SCENARIO_BYTES, false)
        .unwrap_err()
        .to_string();
    assert!(
        text.starts_with(&format!(
            "refusing to start: the built-in lap at dt = 0.001 s has {} samples (",
            n + 1
        )),
        "{text}"
    );
}

/// A 6-DoF reading holds the ten columns of a recording, except the built-in longitudinal
/// drive, counted at its four columns.
#[test]
fn six_dof_reading_counts_ten_columns_but_for_the_builtin_drive() {
    let n = most(MOTION_SAMPLE_BYTES) + 1;
    assert!(n as f64 * SCENARIO_BYTES <= MAX_BYTES);
    let builtin = ReadBound::Builtin {
        dt: 1e-4,
        samples: n,
    };
    assert!(check_six_dof_reading(builtin, false).is_ok());
    for bound in [
        ReadBound::BuiltinLap {
            dt: 1e-4,
            samples: n,
        },
        ReadBound::Recording { max_samples: n },
    ] {
        assert!(check_six_dof_reading(bound, false).is_err(), "{bound:?}");
    }
}

/// The compare's estimate: the MPC's memory, the MPC's and the washout's time.
#[test]
fn the_compare_estimate_adds_the_washout_run() {
    let cfg = build_config(None, None, None).unwrap();
    let n = 5000;
    let mpc = cost::six_dof_mpc_of(&cfg, n, SixOutputs::Summary);
    let wo = cost::six_dof_washout(n, SixOutputs::Summary);
    let both = compare_six_dof(&cfg, n);
    assert_eq!(both.bytes, mpc.bytes);
    assert_eq!(both.seconds, mpc.seconds + wo.seconds);
    assert_eq!(
        both.detail,
        format!("{}, and 4 channel washout filters", mpc.detail)
    );
    assert!(
        simulate_six_dof(&cfg, false, n, true).seconds
            > simulate_six_dof(&cfg, false, n, false).seconds
    );
    assert_eq!(
        simulate_six_dof(&cfg, true, n, false).seconds,
        cost::six_dof_washout(n, SixOutputs::Csv).seconds
    );
}
