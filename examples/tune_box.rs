//! Searches the shape of the 6-DoF position box by fidelity on a set of training drives under the
//! certificate (`mca_tuning::box_shape`), with the GA, and prints the best box, its rates, the
//! objective against the shipped box's, and a `--config` file for `mca compare --channels all`.
//!
//! `cargo run --release --example tune_box -- DIR [--pop N] [--iters N] [--seed S] [--out FILE]`
//!
//! `DIR` holds the training drives (`*.csv`, 6-DoF columns). Every candidate is certified by
//! construction; the objective is the mean normalised sensation error (see the module's docs).

use mca::cueing::MotionScenario;
use mca::cueing::sixdof::SixDofConfig;
use mca::metaheuristics::{Ga, Runner};
use mca::tuning::box_shape::BoxShapeProblem;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut dir, mut pop, mut iters, mut seed, mut out) = (None, 12, 8, 1u64, None);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut next = || it.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--pop" => pop = next()?.parse()?,
            "--iters" => iters = next()?.parse()?,
            "--seed" => seed = next()?.parse()?,
            "--out" => out = Some(next()?.clone()),
            d => dir = Some(d.to_string()),
        }
    }
    let dir = dir.ok_or("usage: tune_box DIR [--pop N] [--iters N] [--seed S] [--out FILE]")?;
    let base = SixDofConfig::default();
    let dt = base.validate()?.dt();
    let mut paths: Vec<_> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    paths.sort();
    let drives = paths
        .iter()
        .map(|p| MotionScenario::from_csv_path(p, dt))
        .collect::<Result<Vec<_>, _>>()?;
    println!("{} training drives from {dir}", drives.len());
    let t0 = std::time::Instant::now();
    let problem = BoxShapeProblem::new(base, drives)?;
    let reference = problem.score_base()?;
    println!(
        "shipped box {:?} (rates {:?}): J = {:?}",
        reference.half_widths, reference.rates, reference.j
    );
    let r = Runner::new(&problem)
        .seed(seed)
        .max_iterations(iters)
        .run(Ga::new(pop))?;
    let best = problem.score(&r.best_point)?;
    println!(
        "GA (pop {pop}, {iters} iterations, seed {seed}): {} evaluations, {:.0} s",
        r.evaluations,
        t0.elapsed().as_secs_f64()
    );
    println!("best point {:?}", r.best_point);
    println!(
        "best box {:?} (rates {:?}): J = {:?} ({:?} for the shipped box)",
        best.half_widths, best.rates, best.j, reference.j
    );
    let (cfg, _, _) = problem.candidate(&r.best_point)?;
    let text = cfg.to_toml_string();
    match out {
        Some(path) => {
            if std::path::Path::new(&path).exists() {
                return Err(format!("{path} exists: not overwritten").into());
            }
            std::fs::write(&path, text)?;
            println!("wrote {path}");
        }
        None => print!("{text}"),
    }
    Ok(())
}
