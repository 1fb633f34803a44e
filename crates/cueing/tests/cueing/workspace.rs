//! The Cartesian limits the safety envelope enforces imply the leg limits: every pose of the
//! default workspace box (`|x| ≤ x_max`, `|θ| ≤ θ_max`, paper Table I) puts every leg of the
//! crate's hexapod (`Geometry::midsize()`) inside its stroke. So "zero workspace violations"
//! carries over to "zero leg violations" for the default limits and geometry.
//!
//! And the workspace rule is one: the horizon tuner rejects a candidate at exactly the rows the
//! metrics count as violations.

use mca_cueing::metrics::workspace_violation;
use mca_cueing::{Limits, Metrics, Trajectory};
use mca_hexapod::{Geometry, Pose};

#[test]
fn default_box_is_inside_the_leg_strokes() {
    let l = Limits::default();
    let g = Geometry::midsize();
    let act = g.actuators();
    let n = 40;
    let mut margin = f64::INFINITY;
    for i in 0..=n {
        for j in 0..=n {
            let x = l.translation_max * (2.0 * i as f64 / n as f64 - 1.0);
            let th = l.rotation_max * (2.0 * j as f64 / n as f64 - 1.0);
            for len in g.leg_lengths(&Pose::surge_pitch(x, th)).unwrap() {
                margin = margin.min(len - act.min_length).min(act.max_length - len);
            }
        }
    }
    assert!(
        margin > 0.0,
        "a pose of the box leaves a leg stroke by {}",
        -margin
    );
}

/// A deterministic xorshift draw in `[0, 1)`.
fn unit(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// A value of either sign: mostly well inside `limit`, sometimes just inside the tolerance
/// (`1 + 10⁻¹⁰`), just outside (`1 + 10⁻⁸`) or far out.
fn near(seed: &mut u64, limit: f64) -> f64 {
    let r = unit(seed);
    let s = if r < 0.9 {
        unit(seed) * 0.9
    } else if r < 0.95 {
        1.0 + 1e-10
    } else if r < 0.975 {
        1.0 + 1e-8
    } else {
        1.0 + unit(seed)
    };
    if unit(seed) < 0.5 {
        -s * limit
    } else {
        s * limit
    }
}

/// The workspace rule ([`workspace_violation`], by which the horizon tuner of `mca-tuning`
/// rejects a candidate) is the rule of [`Metrics::compute`]: on trajectories whose states, commands, pitch accelerations and jerks
/// straddle their limits, the rows it flags are exactly the violations the metrics count, with
/// and without a jerk limit.
#[test]
fn the_tuner_and_the_metrics_share_one_workspace_rule() {
    let seed = &mut 0x2545_f491_4f6c_dd1d_u64;
    let dt = 0.01;
    let mut flagged_total = [0usize; 2];
    for (case, jerk_max) in [None, Some(400.0)].into_iter().enumerate() {
        let l = Limits {
            jerk_max,
            ..Limits::paper()
        };
        for _ in 0..50 {
            let n = 40;
            let mut tr = Trajectory::with_capacity("rule", dt, n);
            let (mut a, mut w) = (0.0f64, 0.0f64);
            for k in 0..n {
                // Mostly increments from the last command, so that α and the jerk straddle their
                // limits too; sometimes a command drawn against its own limit.
                a = if unit(seed) < 0.2 {
                    near(seed, l.acceleration_max)
                } else {
                    (a + near(seed, 400.0) * dt).clamp(-30.0, 30.0)
                };
                w = if unit(seed) < 0.2 {
                    near(seed, l.rotation_rate_max)
                } else {
                    (w + near(seed, l.rotation_acceleration_max) * dt).clamp(-2.0, 2.0)
                };
                let states = [
                    near(seed, l.translation_max),
                    near(seed, l.velocity_max),
                    near(seed, l.rotation_max),
                ];
                tr.push_row(k as f64 * dt, [a, w], [0.0; 2], [0.0; 2], states);
            }
            let flagged = (0..n)
                .filter(|&k| workspace_violation(&tr, k, &l).is_some())
                .count();
            let m = Metrics::compute(&tr, &l);
            assert_eq!(flagged, m.workspace_violations, "jerk_max {jerk_max:?}");
            flagged_total[case] += flagged;
        }
    }
    // Both cases saw violations, and some rows only for the jerk.
    assert!(flagged_total[0] > 0 && flagged_total[1] > flagged_total[0]);
}
