//! The Cartesian limits the safety envelope enforces imply the leg limits: every pose of the
//! default workspace box (`|x| ≤ x_max`, `|θ| ≤ θ_max`, paper Table I) puts every leg of the
//! crate's hexapod (`Geometry::midsize()`) inside its stroke. So "zero workspace violations"
//! carries over to "zero leg violations" for the default limits and geometry.

use mca_cueing::Limits;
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
            let x = l.x_max * (2.0 * i as f64 / n as f64 - 1.0);
            let th = l.theta_max * (2.0 * j as f64 / n as f64 - 1.0);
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
