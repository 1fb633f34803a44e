//! Searches the per-axis caps of the leg-constrained 6-DoF MPC (`limits = "legs"`) by fidelity
//! on a set of training drives against the box MPC (`mca_tuning::legs_caps`), with the GA, and
//! prints the best caps, the objective (the worst ratio to the box MPC over drives, channels
//! and criteria: below 1 beats it everywhere), the stroke used, and a `--config` file.
//!
//! `cargo run --release --example tune_legs -- DIR [--np N --nc N] [--pop N] [--iters N]
//! [--seed S] [--validate VDIR] [--point X1,…] [--lateral F1,…] [--report DIR]... [--out FILE]`
//!
//! `DIR` holds the training drives (`*.csv`, 6-DoF columns). The base is the shipped 6-DoF
//! default's channel tables in legs mode at the horizons `--np/--nc` (default 300×3, the
//! horizons the legs mode ships with, docs/six-dof.md §3b); the reference is the shipped default
//! at the same horizons (the box MPC: at 570×18 the 300×3 yaw channel alone is up to 5× worse
//! in ω̂ RMSE than the default's, whatever the caps). With `--validate`, the best point and the start
//! (`x = 0`: the box's caps and rates) are also scored on the drives of `VDIR`;
//! `--point` scores a given point instead of searching. `--lateral F1,F2,…` also searches
//! those fields of the lateral channel's table (names of `Candidate::set`, e.g.
//! `weights.w_hat,washout_prior.lambda`), each on a log scale within a decade of its value,
//! after the six caps (`--point` then takes 6 + fields values, the fields as log10).

use mca::cueing::Channel;
use mca::cueing::sixdof::{LimitsMode, SixDofConfig};
use mca::metaheuristics::{Ga, Runner};
use mca::tuning::drive_set::motion_drives;
use mca::tuning::fidelity::{Candidate, Param};
use mca::tuning::legs_caps::LegsCapsProblem;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// The command line.
struct Args {
    dir: String,
    pop: usize,
    iters: usize,
    seed: u64,
    np: usize,
    nc: usize,
    out: Option<String>,
    validate: Option<String>,
    point: Option<Vec<f64>>,
    report: Vec<String>,
    lateral: Vec<String>,
}

fn parse_args() -> Res<Args> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut dir, mut pop, mut iters, mut seed, mut out) = (None, 12, 6, 1u64, None);
    let (mut validate, mut point, mut np, mut nc) = (None, None::<Vec<f64>>, 300, 3);
    let (mut report, mut lateral) = (Vec::new(), Vec::new());
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut next = || it.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--pop" => pop = next()?.parse()?,
            "--iters" => iters = next()?.parse()?,
            "--seed" => seed = next()?.parse()?,
            "--np" => np = next()?.parse()?,
            "--nc" => nc = next()?.parse()?,
            "--out" => out = Some(next()?.clone()),
            "--validate" => validate = Some(next()?.clone()),
            "--report" => report.push(next()?.clone()),
            "--lateral" => lateral = next()?.split(',').map(str::to_string).collect(),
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
        "usage: tune_legs DIR [--np N --nc N] [--pop N] [--iters N] [--seed S] [--validate VDIR] \
         [--point X1,…] [--lateral F1,…] [--report DIR]... [--out FILE]",
    )?;
    Ok(Args {
        dir,
        pop,
        iters,
        seed,
        np,
        nc,
        out,
        validate,
        point,
        report,
        lateral,
    })
}

fn main() -> Res<()> {
    let a = parse_args()?;
    let reference = SixDofConfig::default().with_horizons(a.np, a.nc);
    let mut base = reference.clone();
    base.limits = LimitsMode::Legs;
    let dt = reference.validate()?.dt();
    let drives = motion_drives(std::slice::from_ref(&a.dir), dt)?;
    println!("{} training drives from {}", drives.len(), a.dir);
    let t0 = std::time::Instant::now();
    let table = Candidate::Mpc(base[Channel::Lateral].clone());
    let mut fields = Vec::new();
    for f in &a.lateral {
        let v = table.get(f).filter(|v| *v > 0.0).ok_or(format!(
            "--lateral {f}: not a positive tunable field of the lateral table"
        ))?;
        fields.push(Param::log(f, v / 10.0, v * 10.0));
    }
    let searched = |drives| -> Res<LegsCapsProblem> {
        Ok(LegsCapsProblem::new(base.clone(), &reference, drives)?
            .with_channel_params(Channel::Lateral, fields.clone())?)
    };
    let problem = searched(drives)?;
    // The start: the box's caps and the tables' own values.
    let mut x0 = vec![0.0; 6];
    x0.extend(
        fields
            .iter()
            .map(|p| table.get(&p.name).unwrap_or(1.0).log10()),
    );
    let start = problem.score(&x0)?;
    println!("start (x = 0: the box's caps): {start:?}");
    let best_point = match a.point {
        Some(p) => p,
        None => {
            let r = Runner::new(&problem)
                .seed(a.seed)
                .max_iterations(a.iters)
                .run(Ga::new(a.pop))?;
            println!(
                "GA (pop {}, {} iterations, seed {}): {} evaluations, {:.0} s",
                a.pop,
                a.iters,
                a.seed,
                r.evaluations,
                t0.elapsed().as_secs_f64()
            );
            r.best_point
        }
    };
    let best = problem.score(&best_point)?;
    let joined: Vec<_> = best_point.iter().map(|x| x.to_string()).collect();
    println!("best point {}", joined.join(","));
    println!("best: {best:?}");
    if let Some(vdir) = a.validate {
        let v = searched(motion_drives(std::slice::from_ref(&vdir), dt)?)?;
        println!(
            "validation ({} drives of {vdir}): best {:?}; start {:?}",
            v.drives().len(),
            v.score(&best_point)?,
            v.score(&x0)?
        );
    }
    for rdir in &a.report {
        let r = searched(motion_drives(std::slice::from_ref(rdir), dt)?)?;
        print_report(rdir, &r.per_drive(&best_point)?);
    }
    let (cfg, _, _) = problem.candidate(&best_point)?;
    let text = cfg.to_toml_string();
    match a.out {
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

/// A Markdown table of the per-drive ratios (below 1: the legs mode better than the box MPC).
fn print_report(dir: &str, rows: &[mca::tuning::legs_caps::DriveReport]) {
    use mca::cueing::Channel;
    println!(
        "\n{dir}: the legs mode against the box MPC (ratios; `—`: undefined or not excited)\n"
    );
    print!("| drive | stroke box → legs |");
    for c in Channel::ALL {
        print!(" {c} f̂ RMSE / ω̂ RMSE / f̂ 1−CC / ω̂ 1−CC |");
    }
    println!(" worst | violations |");
    println!("|---|---|{}---|---|", "---|".repeat(4));
    for r in rows {
        let f = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.3}"));
        print!(
            "| {} | {:.1} → {:.1} % |",
            r.drive,
            100.0 * r.box_stroke,
            100.0 * r.stroke
        );
        for row in &r.ratios {
            let cells: Vec<_> = row.iter().map(|v| f(*v)).collect();
            print!(" {} |", cells.join(" / "));
        }
        let worst = r
            .ratios
            .iter()
            .flatten()
            .flatten()
            .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        println!(" {worst:.4} | {} |", r.violations);
    }
}
