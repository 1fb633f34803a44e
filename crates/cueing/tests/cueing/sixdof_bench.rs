//! The timed 6-DoF runs (`mca_cueing::sixdof_bench`): the same runs as the untimed ones; and the
//! configuration helpers the commands build on (`SixDofConfig::set_horizons`,
//! `SixDofConfig::above_default_box`).

use mca_cueing::Recording;
use mca_cueing::channel::Channel;
use mca_cueing::sixdof::{self, MIDSIZE_BOX, SixDofConfig};
use mca_cueing::sixdof_bench;

const DT: f64 = 0.01;
pub(crate) const N: usize = 300;

/// A 6-DoF drive of smooth surge, sway and yaw with implausible spikes (clipped by the
/// plausibility guard) on the lateral and yaw channels: rows 50 and 120 (a_y) and 80 (w_yaw).
pub(crate) fn spiky() -> Recording {
    let t: Vec<f64> = (0..N).map(|k| k as f64 * DT).collect();
    let a_x: Vec<f64> = t.iter().map(|&t| 2.0 * (0.8 * t).sin()).collect();
    let mut a_y: Vec<f64> = t.iter().map(|&t| 1.5 * (1.1 * t).sin()).collect();
    let mut w_yaw: Vec<f64> = t.iter().map(|&t| 0.1 * (0.5 * t).sin()).collect();
    a_y[50] = 300.0;
    a_y[120] = -250.0;
    w_yaw[80] = 25.0;
    Recording::from_columns(
        "spiky",
        DT,
        0.0,
        [a_x, a_y, vec![0.0; N]],
        [vec![0.0; N], vec![0.0; N], w_yaw],
        [None, None, None],
    )
    .unwrap()
}

pub(crate) fn cfg() -> sixdof::ValidatedSixDof {
    SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap()
}

#[test]
fn timed_runs_are_the_runs() {
    let (cfg, drive) = (cfg(), spiky());
    let (mpc, setup_ms) = sixdof_bench::run_mpc(&cfg, &drive, &mut ()).unwrap();
    let plain = sixdof::simulate(&cfg, &drive).unwrap();
    assert!(setup_ms > 0.0);
    for c in Channel::ALL {
        assert_eq!(mpc.trajectory(c).x, plain.trajectory(c).x, "{c}");
    }
    let w = mca_cueing::WashoutConfig::default();
    let (wo, _) = sixdof_bench::run_washout(&cfg, &w, &drive).unwrap();
    let plain = sixdof::run(&mut sixdof::washout(&cfg, &w).unwrap(), &drive, &cfg).unwrap();
    for c in Channel::ALL {
        assert_eq!(wo.trajectory(c).x, plain.trajectory(c).x, "{c}");
    }
}

#[test]
fn set_horizons_sets_only_what_is_given() {
    let mut c = SixDofConfig::default();
    let nc: Vec<_> = Channel::ALL.iter().map(|&ch| c.get(ch).nc).collect();
    c.set_horizons(Some(77), None);
    for (i, ch) in Channel::ALL.into_iter().enumerate() {
        assert_eq!((c.get(ch).np, c.get(ch).nc), (77, nc[i]), "{ch}");
    }
    c.set_horizons(None, Some(4));
    assert!(
        Channel::ALL
            .iter()
            .all(|&ch| c.get(ch).np == 77 && c.get(ch).nc == 4)
    );
}

#[test]
fn above_default_box_names_each_limit_above_it() {
    let mut c = SixDofConfig::default();
    assert!(c.above_default_box().is_empty());
    c.get_mut(Channel::Lateral).limits.translation_max = 0.5;
    c.get_mut(Channel::Yaw).limits.rotation_max = 1.0;
    // The lateral channel's translation is the hexapod's y (index 1), the yaw's rotation ψ (5).
    assert_eq!(
        c.above_default_box(),
        [
            format!(
                "lateral.limits.translation_max = 0.5 is above the default {}",
                MIDSIZE_BOX[1]
            ),
            format!(
                "yaw.limits.rotation_max = 1 is above the default {}",
                MIDSIZE_BOX[5]
            ),
        ]
    );
}
