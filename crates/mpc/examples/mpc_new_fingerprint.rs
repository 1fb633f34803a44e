//! Fingerprint and set-up time of `Mpc::new` on the MCA-like plants of the `mpc_step` bench
//! (`crates/bench/benches/mpc_step.rs`; `nu = 2, ny = 5` and the tilt-split `nu = 3, ny = 6`).
//!
//! For each plant, horizon and path (parametric / generic) it prints a hash of the bits of `H`,
//! of every input of a 1,000-step closed loop (a kick beyond the velocity bound at step 700
//! exercises the softened fallback where it is infeasible) and of the last move sequence. It
//! uses only API that predates `Mpc::with_weights`, so the same file (with the plants it includes
//! from `crates/bench/benches/common/mca_plants.rs`) runs against an older crate: two identical outputs mean
//! `Mpc::new` is unchanged bit for bit.
//!
//! ```sh
//! cargo run --release -p mca-mpc --example mpc_new_fingerprint
//! # set-up time instead: medians of 50 builds (10 from Np = 1000 on)
//! MPC_TIME=300x3,570x18,1000x50,2000x200 cargo run --release -p mca-mpc --example mpc_new_fingerprint
//! ```

use mca_mpc::{Mpc, MpcSettings, Reference};
use std::hash::{Hash, Hasher};

#[path = "../../bench/benches/common/mca_plants.rs"]
mod mca_plants;
use mca_plants::{
    bounds, mca_like_plant, mca_tilt_plant, reference, tilt_bounds, tilt_weights, weights,
};

fn main() {
    if let Ok(hs) = std::env::var("MPC_TIME") {
        for (name, plant, w, b) in [
            ("nu2", mca_like_plant(), weights(), bounds()),
            ("nu3", mca_tilt_plant(), tilt_weights(), tilt_bounds()),
        ] {
            for h in hs.split(',') {
                let (np, nc) = h.split_once('x').unwrap();
                let (np, nc): (usize, usize) = (np.parse().unwrap(), nc.parse().unwrap());
                let reps = if np >= 1000 { 10 } else { 50 };
                let mut t: Vec<f64> = (0..reps)
                    .map(|_| {
                        let t0 = std::time::Instant::now();
                        std::hint::black_box(
                            Mpc::new(&plant, np, nc, &w, &b, &MpcSettings::default()).unwrap(),
                        );
                        t0.elapsed().as_secs_f64() * 1e3
                    })
                    .collect();
                t.sort_by(f64::total_cmp);
                println!(
                    "{name} ({np},{nc}) Mpc::new median {:.3} ms over {reps}",
                    t[(reps - 1) / 2]
                );
            }
        }
        return;
    }
    for (name, plant, w, b) in [
        ("nu2", mca_like_plant(), weights(), bounds()),
        ("nu3", mca_tilt_plant(), tilt_weights(), tilt_bounds()),
    ] {
        for (np, nc) in [(300usize, 3usize), (570, 18), (1000, 50)] {
            for parametric in [true, false] {
                let mut mpc = Mpc::new(&plant, np, nc, &w, &b, &MpcSettings::default()).unwrap();
                mpc.set_parametric(parametric);
                let mut h = std::collections::hash_map::DefaultHasher::new();
                for j in 0..mpc.problem().h().ncols() {
                    for i in 0..mpc.problem().h().nrows() {
                        mpc.problem().h()[(i, j)].to_bits().hash(&mut h);
                    }
                }
                let (nx, nu, ny) = (plant.nx(), plant.nu(), plant.ny());
                let (mut x, mut u, mut xn) = (vec![0.0; nx], vec![0.0; nu], vec![0.0; nx]);
                let mut soft = 0;
                for k in 0..1000 {
                    if k == 700 {
                        x[1] = 1.3;
                    } // beyond the velocity bound: the fallback
                    let mut r = reference(k).to_vec();
                    r.resize(ny, 0.0);
                    let out = mpc.step(&x, &u, Reference::Constant(&r)).unwrap();
                    soft += usize::from(out.report.soft);
                    u.copy_from_slice(out.u);
                    for v in &u {
                        v.to_bits().hash(&mut h);
                    }
                    plant.step(&x, &u, &mut xn).unwrap();
                    x.copy_from_slice(&xn);
                }
                for v in mpc.moves() {
                    v.to_bits().hash(&mut h);
                }
                println!(
                    "{name} ({np},{nc}) parametric={parametric} soft_steps={soft} rows={} hash={:016x}",
                    mpc.solver_rows(),
                    h.finish()
                );
            }
        }
    }
}
