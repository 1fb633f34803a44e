//! What one weight-tuning candidate costs (issue 12, "speed of tuning"): scores a few weight
//! vectors of the fidelity objective over the training drives (`data/drives/train`), once with
//! the shared template (the weight-only search: prediction, constraint rows and presolve built
//! once) and once building every controller from scratch, and prints the wall time per
//! candidate and the scores (equal in both).
//!
//! `cargo run --release --example fidelity_candidate_cost [-- NP NC]`
//! (base: `reference = "decay"`, `decay_tau = 1e6`, `decay_tau_w = 0.05`,
//! `limits.tilt_rate_max = 3 °/s`; default horizons 570 × 18).

use mca::cueing::fidelity::{Candidate, FidelityProblem, FidelitySettings, Param};
use mca::cueing::{CueingConfig, ReferenceMode, Scenario};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (np, nc) = (
        args.first().copied().unwrap_or(570),
        args.get(1).copied().unwrap_or(18),
    );
    let mut base = CueingConfig {
        np,
        nc,
        reference: ReferenceMode::Decay,
        decay_tau: 1e6,
        decay_tau_w: Some(0.05),
        ..CueingConfig::default()
    };
    base.limits.tilt_rate_max = Some(3f64.to_radians());
    let mut drives = Vec::new();
    let mut paths: Vec<_> = std::fs::read_dir("data/drives/train")?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    paths.sort();
    for p in &paths {
        drives.push(Scenario::from_csv_path(p, base.dt)?);
    }
    let samples: usize = drives.iter().map(Scenario::len).sum();
    let s = FidelitySettings::default();
    let weights = vec![
        Param::log("weights.w_pitch", 1e-2, 1e4),
        Param::log("weights.w_tilt", 1e-3, 1e4),
    ];
    let shared = FidelityProblem::new(
        Candidate::Mpc(base.clone()),
        weights.clone(),
        drives.clone(),
        s,
    )?;
    let mut pinned = weights;
    pinned.push(Param::integer("np", np, np));
    let fresh = FidelityProblem::new(Candidate::Mpc(base), pinned, drives, s)?;
    println!(
        "{} training drives, {samples} samples, Np = {np}, Nc = {nc}",
        paths.len()
    );
    let points = [[2.5, 1.0], [0.0, 2.0], [1.0, -1.0], [3.0, 3.0]];
    for (name, p, with_np) in [("template", &shared, false), ("fresh", &fresh, true)] {
        let start = Instant::now();
        let mut out = Vec::new();
        for x in points {
            let mut v = x.to_vec();
            if with_np {
                v.push(np as f64);
            }
            let sc = p.score(&v)?;
            out.push(if sc.accepted() {
                format!("{:.4}+{:.4}", sc.e_f, sc.e_w)
            } else {
                "rejected".to_string()
            });
        }
        let per = start.elapsed().as_secs_f64() / points.len() as f64;
        println!(
            "{name:>8}: {:.3} s per candidate; scores {}",
            per,
            out.join(", ")
        );
    }
    Ok(())
}
