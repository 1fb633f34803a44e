//! [`Mpc::set_output_shift`]: time-varying output bounds.

use super::{Mpc, MpcSettings};
use crate::condensed::{Bounds, Reference, Weights};
use crate::error::MpcError;
use crate::plant::Plant;

/// A double integrator (position, velocity; acceleration in), position and velocity out, the
/// position bounded by `±x_max` and the acceleration by ±1.
fn setup(x_max: f64, reduce_rows: bool) -> (Plant, Weights, Bounds, MpcSettings) {
    let dt = 0.1;
    let a = faer::mat![[1.0, dt], [0.0, 1.0]];
    let b = faer::mat![[0.5 * dt * dt], [dt]];
    let c = faer::mat![[1.0, 0.0], [0.0, 1.0]];
    let plant = Plant::strictly_proper(a.as_ref(), b.as_ref(), c.as_ref()).unwrap();
    let weights = Weights {
        q: vec![1.0, 0.0],
        s: vec![0.0],
        r: vec![0.1],
    };
    let mut bounds = Bounds::unbounded(1, 2);
    bounds.u_min = vec![-1.0];
    bounds.u_max = vec![1.0];
    bounds.y_min[0] = -x_max;
    bounds.y_max[0] = x_max;
    let settings = MpcSettings {
        reduce_rows,
        ..MpcSettings::default()
    };
    (plant, weights, bounds, settings)
}

/// A constant shift `s` is the same controller as one built with the bounds moved by `s`.
#[test]
fn a_constant_shift_equals_moved_bounds() {
    let (np, nc, s) = (40, 4, 0.3);
    let (plant, w, b, set) = setup(0.5, true);
    let mut shifted = Mpc::new(&plant, np, nc, &w, &b, &set).unwrap();
    shifted
        .set_output_shift(Some(&vec![s; np]))
        .expect("position rows are kept");
    let mut moved_b = b.clone();
    moved_b.y_min[0] += s;
    moved_b.y_max[0] += s;
    let mut moved = Mpc::new(&plant, np, nc, &w, &moved_b, &set).unwrap();
    let (mut x, mut u) = (vec![0.0, 0.0], vec![0.0]);
    let mut xn = vec![0.0; 2];
    let mut active = false;
    for k in 0..120 {
        // A reference beyond the shifted bound makes the bound active.
        let r = [if k < 60 { 2.0 } else { -2.0 }, 0.0];
        let a = shifted.step(&x, &u, Reference::Constant(&r)).unwrap().u[0];
        let bm = moved.step(&x, &u, Reference::Constant(&r)).unwrap().u[0];
        assert!((a - bm).abs() <= 1e-9, "step {k}: {a} vs {bm}");
        u[0] = a;
        plant.step(&x, &u, &mut xn).unwrap();
        x.copy_from_slice(&xn);
        assert!(
            x[0] <= 0.5 + s + 1e-9 && x[0] >= -0.5 + s - 1e-9,
            "step {k}: x = {}",
            x[0]
        );
        active |= (x[0] - (0.5 + s)).abs() < 1e-6;
    }
    assert!(active, "the shifted upper bound was never reached");
}

/// A shift that varies along the horizon bounds each predicted step by its own value, on the
/// generic path, and the unshifted bounds no longer hold where the shift raised them.
#[test]
fn a_time_varying_shift_bounds_each_step() {
    let (np, nc) = (30, 5);
    let (plant, w, b, set) = setup(0.2, true);
    let mut mpc = Mpc::new(&plant, np, nc, &w, &b, &set).unwrap();
    let shift: Vec<f64> = (0..np).map(|i| 0.02 * i as f64).collect();
    mpc.set_output_shift(Some(&shift)).unwrap();
    let x = [0.0, 0.0];
    let u = [0.0];
    mpc.step(&x, &u, Reference::Constant(&[5.0, 0.0])).unwrap();
    let du = mpc.moves().to_vec();
    let mut y = vec![0.0; np * 2];
    mpc.problem().predict(&x, &u, &du, &mut y).unwrap();
    let mut above = false;
    for i in 0..np {
        let p = y[i * 2];
        assert!(
            p <= 0.2 + shift[i] + 1e-9,
            "step {i}: {p} above {}",
            0.2 + shift[i]
        );
        above |= p > 0.2 + 1e-6;
    }
    assert!(
        above,
        "the shift never let the plan past the unshifted bound"
    );
    // Removing the shift restores the unshifted bounds.
    mpc.set_output_shift(None).unwrap();
    mpc.step(&x, &u, Reference::Constant(&[5.0, 0.0])).unwrap();
    let du = mpc.moves().to_vec();
    mpc.problem().predict(&x, &u, &du, &mut y).unwrap();
    assert!((0..np).all(|i| y[i * 2] <= 0.2 + 1e-9));
}

/// Bad shifts are typed errors: wrong length, NaN, a shifted row the presolve dropped.
#[test]
fn bad_shifts_are_refused() {
    let (np, nc) = (30, 3);
    let (plant, w, mut b, set) = setup(0.5, true);
    // The velocity bound: its rows beyond Nc are affine in the step, so the presolve drops them.
    b.y_min[1] = -0.3;
    b.y_max[1] = 0.3;
    let mut mpc = Mpc::new(&plant, np, nc, &w, &b, &set).unwrap();
    assert!(mpc.kept_rows().is_some(), "the presolve dropped nothing");
    let rows = np * 2;
    assert!(matches!(
        mpc.set_output_shift(Some(&vec![0.0; rows - 1])),
        Err(MpcError::Dimension { .. })
    ));
    let mut nan = vec![0.0; rows];
    nan[3] = f64::NAN;
    assert!(matches!(
        mpc.set_output_shift(Some(&nan)),
        Err(MpcError::NonFinite { index: 3, .. })
    ));
    // Shift the position rows only (channel 0 of each step): allowed.
    let pos: Vec<f64> = (0..rows)
        .map(|j| if j % 2 == 0 { 0.1 } else { 0.0 })
        .collect();
    mpc.set_output_shift(Some(&pos)).unwrap();
    // Shift every velocity row too: some of them are dropped.
    assert!(matches!(
        mpc.set_output_shift(Some(&vec![0.1; rows])),
        Err(MpcError::InvalidSetting { .. })
    ));
    // Without the presolve every row can be shifted.
    let (_, _, _, mut no_reduce) = setup(0.5, false);
    no_reduce.reduce_rows = false;
    let mut full = Mpc::new(&plant, np, nc, &w, &b, &no_reduce).unwrap();
    full.set_output_shift(Some(&vec![0.1; rows])).unwrap();
    full.step(&[0.0, 0.0], &[0.0], Reference::Constant(&[1.0, 0.0]))
        .unwrap();
}
