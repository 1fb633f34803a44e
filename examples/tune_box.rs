//! Searches the shape of the 6-DoF position box by fidelity on a set of training drives under the
//! certificate (`mca_tuning::box_shape`), with the GA, and prints the best box, its rates, the
//! objective against the base configuration's box, and a `--config` file for
//! `mca compare --channels all`.
//!
//! `cargo run --release --example tune_box -- DIR [--pop N] [--iters N] [--seed S] [--out FILE]
//! [--validate VDIR] [--point X1,…,X6] [--base FILE]`
//!
//! `DIR` holds the training drives (`*.csv`, 6-DoF columns); the base is the shipped 6-DoF
//! default or the 6-DoF configuration `--base FILE` (its channel tables are kept; its box and the
//! default washout on it give the reference and the normalisers: the search that chose the
//! default's box ran from `docs/tuning/v2/six-dof-table-i-box.toml`, the default of the time);
//! with `--validate`, the base and the best box are also scored on the drives of `VDIR` (the
//! choice between them is made there);
//! `--point` scores a given search point (six fractions of the per-axis reach) instead of searching. Every candidate is certified by
//! construction; the objective is the mean normalised sensation error (see the module's docs).

use mca::cueing::sixdof::SixDofConfig;
use mca::metaheuristics::{Ga, Runner};
use mca::tuning::box_shape::BoxShapeProblem;
use mca::tuning::drive_set::motion_drives;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut dir, mut pop, mut iters, mut seed, mut out) = (None, 12, 8, 1u64, None);
    let (mut validate, mut point, mut base_file) = (None, None::<Vec<f64>>, None);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut next = || it.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--pop" => pop = next()?.parse()?,
            "--iters" => iters = next()?.parse()?,
            "--seed" => seed = next()?.parse()?,
            "--out" => out = Some(next()?.clone()),
            "--validate" => validate = Some(next()?.clone()),
            "--base" => base_file = Some(next()?.clone()),
            "--point" => {
                point = Some(
                    next()?
                        .split(',')
                        .map(str::parse)
                        .collect::<Result<_, _>>()?,
                )
            }
            d => dir = Some(d.to_string()),
        }
    }
    let dir = dir.ok_or(
        "usage: tune_box DIR [--pop N] [--iters N] [--seed S] [--out FILE] [--validate VDIR] \
         [--point X1,…,X6] [--base FILE]",
    )?;
    let base = match &base_file {
        Some(f) => SixDofConfig::from_toml_str(&std::fs::read_to_string(f)?)?,
        None => SixDofConfig::default(),
    };
    let dt = base.validate()?.dt();
    let drives = motion_drives(std::slice::from_ref(&dir), dt)?;
    println!("{} training drives from {dir}", drives.len());
    let t0 = std::time::Instant::now();
    let problem = BoxShapeProblem::new(base.clone(), drives)?;
    let reference = problem.score_base()?;
    println!(
        "base box {:?} (rates {:?}): J = {:?}",
        reference.half_widths, reference.rates, reference.j
    );
    let best_point = match point {
        Some(p) => p,
        None => {
            let r = Runner::new(&problem)
                .seed(seed)
                .max_iterations(iters)
                .run(Ga::new(pop))?;
            println!(
                "GA (pop {pop}, {iters} iterations, seed {seed}): {} evaluations, {:.0} s",
                r.evaluations,
                t0.elapsed().as_secs_f64()
            );
            r.best_point
        }
    };
    let best = problem.score(&best_point)?;
    println!(
        "best point {}",
        best_point
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(",")
    );
    println!(
        "best box {:?} (rates {:?}): J = {:?} ({:?} for the base box)",
        best.half_widths, best.rates, best.j, reference.j
    );
    if let Some(vdir) = validate {
        let v = BoxShapeProblem::new(base, motion_drives(std::slice::from_ref(&vdir), dt)?)?;
        println!(
            "validation ({} drives of {vdir}): J = {:?} for the best box, {:?} for the base box",
            v.drives().len(),
            v.score(&best_point)?.j,
            v.score_base()?.j
        );
    }
    let (cfg, _, _) = problem.candidate(&best_point)?;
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
