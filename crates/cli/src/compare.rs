//! `mca compare`: the cueing algorithms side by side on a set of drives — the default MPC, each
//! given MPC configuration, the MPC with the offline `preview` reference, the default washout
//! and each given washout — through the same closed loop and metrics as the tuning
//! ([`mca_tuning::fidelity::Candidate::run`]). Writes `compare.md` (one table per drive and a
//! summary of the wins on the validation drives) and `compare.json`.

use crate::cost::Check;
use crate::drives;
use crate::output::{self, Input};
use crate::platform::Platform;
use crate::progress::Status;
use crate::status::{self, Safety};
use crate::{ReadArgs, cost};
use anyhow::{Context, Result, bail};
use clap::Args;
use mca_cueing::{Scenario, ValidatedConfig};
use mca_tuning::comparison::{Cell, Entrant, Standings};
use mca_tuning::contenders::{Contender as Row, compare_report, contenders};
use mca_tuning::drive_set::{Drive, validation_indices};
use mca_tuning::fidelity::Candidate;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The drives compared when no `--scenario` is given.
pub const DEFAULT_SCENARIOS: [&str; 3] = ["builtin", "data/drives/train", "data/drives/validation"];

/// The files `compare` writes.
const FILES: [&str; 2] = ["compare.md", "compare.json"];

/// `mca compare` arguments.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// An MPC configuration (TOML) to compare; repeat for several. The default MPC
    /// (`CueingConfig::default()`) and the paper's (`CueingConfig::paper()`) are always
    /// compared.
    #[arg(long, value_name = "FILE")]
    pub config: Vec<PathBuf>,
    /// A washout configuration (TOML) to compare; repeat for several. The default washout is
    /// always compared.
    #[arg(long, value_name = "FILE")]
    pub washout_config: Vec<PathBuf>,
    /// Drives: `builtin`, a CSV file or a directory of them (repeat). A file in a `train/`
    /// directory is a training drive, in `validation/` a validation drive. Default: builtin,
    /// data/drives/train and data/drives/validation (relative to the current directory).
    #[arg(long, value_name = "builtin|FILE|DIR")]
    pub scenario: Vec<String>,
    /// The channels: `longitudinal`, or `all` (the 6-DoF controller against the 6-DoF washout,
    /// per channel: compare6.md, compare6.json). Default: as the configurations, else the
    /// drives, say (a 6-DoF `--config`, `builtin-lap` or a recording with lateral, vertical or
    /// yaw columns: all).
    #[arg(long, value_name = "longitudinal|all", value_parser = crate::platform::parse_channel, value_delimiter = ',')]
    pub channels: Vec<Vec<mca_cueing::Channel>>,
    /// Leave out the MPC with the offline `preview` reference (its generic path is about 50×
    /// slower per step than the causal predictors').
    #[arg(long)]
    pub no_preview: bool,
    /// Keep only the first N samples of each drive (for quick experiments).
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Run even if the estimated cost exceeds 1 GB of memory or 60 s.
    #[arg(long)]
    pub allow_expensive: bool,
    /// Replace the results an earlier compare left in the output directory.
    #[arg(long)]
    pub force: bool,
    /// Output directory (created if missing; refused if it holds results, unless --force).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// The compared algorithms of the flags ([`contenders`]).
fn rows(a: &CompareArgs) -> Result<Vec<Row>> {
    contenders(
        (&a.config, &a.washout_config),
        !a.no_preview,
        &mut |p| crate::read_config(p, None),
        &mut crate::read_washout_config,
        &mut |n| eprintln!("{n}"),
    )
}

/// `mca compare`.
/// The platform `mca compare` runs ([`crate::platform::choose`]) over its drives (directories
/// expanded).
fn platform(a: &CompareArgs) -> Result<Platform> {
    let channels: Vec<mca_cueing::Channel> = a.channels.iter().flatten().copied().collect();
    let configs: Vec<&Path> = a.config.iter().map(PathBuf::as_path).collect();
    let mut drives: Vec<String> = Vec::new();
    for s in &a.scenario {
        if s == "builtin-lap" {
            drives.push(s.clone());
            continue;
        }
        for d in drives::expand(std::slice::from_ref(s))? {
            drives.push(
                d.path
                    .map_or_else(|| "builtin".to_string(), |p| p.display().to_string()),
            );
        }
    }
    let refs: Vec<&str> = drives.iter().map(String::as_str).collect();
    crate::platform::choose(&channels, &configs, &refs)
}

/// The 6-DoF comparison of `mca compare`'s flags: one drive, one MPC configuration, one washout.
fn six_compare(a: CompareArgs) -> Result<crate::sixdof::SixCompare> {
    let lap = ["builtin-lap".to_string()];
    let given: &[String] = if a.scenario.is_empty() {
        &lap
    } else {
        &a.scenario
    };
    let [scenario] = given else {
        bail!(
            "the 6-DoF comparison runs one drive (--scenario builtin-lap|builtin|FILE), got {}",
            given.join(", ")
        );
    };
    if Path::new(scenario).is_dir() {
        bail!("the 6-DoF comparison runs one drive: --scenario {scenario} is a directory");
    }
    if a.config.len() > 1 || a.washout_config.len() > 1 {
        bail!(
            "the 6-DoF comparison compares one MPC configuration with one washout: give at most \
             one --config and one --washout-config"
        );
    }
    Ok(crate::sixdof::SixCompare {
        scenario: crate::sixdof::SixDrive {
            scenario: scenario.clone(),
            samples: a.samples,
            read: a.read,
        },
        config: crate::sixdof::SixConfigSource {
            config: a.config.into_iter().next(),
            np: None,
            nc: None,
        },
        washout_config: a.washout_config.into_iter().next(),
        allow_expensive: a.allow_expensive,
        force: a.force,
        out: a.out,
    })
}

pub fn run(a: CompareArgs) -> Result<i32> {
    if platform(&a)? == Platform::SixDof {
        return crate::sixdof::run_compare(six_compare(a)?);
    }
    output::install_interrupt(output::OnInterrupt::Exit)?;
    let defaulted = a.scenario.is_empty();
    let scen: Vec<String> = if defaulted {
        DEFAULT_SCENARIOS.iter().map(|s| s.to_string()).collect()
    } else {
        a.scenario.clone()
    };
    let mut inputs: Vec<Input<'_>> = drives::inputs(&scen);
    for p in &a.config {
        inputs.push(("--config", p));
    }
    for p in &a.washout_config {
        inputs.push(("--washout-config", p));
    }
    output::check(&a.out, &FILES, &inputs, a.force)?;
    let rows = rows(&a)?;
    let by_dt = load_drives(&a, &scen, defaulted, &rows)?;
    let drives0 = &by_dt[&rows[0].dt().to_bits()];
    let samples: Vec<usize> = drives0.iter().map(|d| d.scenario.len()).collect();
    // Each MPC row over the drives resampled to its own dt.
    let mpcs: Vec<(ValidatedConfig, Vec<usize>)> = rows
        .iter()
        .filter_map(|r| match &r.candidate {
            Candidate::Mpc(c) => Some(c.validate().map(|c| {
                (
                    c,
                    by_dt[&r.dt().to_bits()]
                        .iter()
                        .map(|d| d.scenario.len())
                        .collect(),
                )
            })),
            Candidate::Washout(_) => None,
        })
        .collect::<Result<_, _>>()?;
    let washouts = rows.len() - mpcs.len();
    cost::compare(&mpcs, washouts, &samples).check(a.allow_expensive)?;
    let mut st = output::prepare(&a.out, &FILES, &inputs, a.force)?;

    let (cells, code) = run_all(&rows, &by_dt, drives0.len())?;

    // Summary: wins among the causal rows; MPC against washout, pairwise.
    let entrants: Vec<Entrant<'_>> = rows.iter().map(Row::entrant).collect();
    let standings = Standings::of(&entrants, &cells, &validation_indices(drives0));

    let cmd: Vec<String> = std::env::args().skip(1).collect();
    let report = compare_report(&cmd, &rows, drives0, &cells, &standings, code);
    std::fs::write(st.path("compare.md"), report.markdown())?;
    let json = mca_tuning::report_json("compare.json", &report)?;
    std::fs::write(
        st.path("compare.json"),
        serde_json::to_string_pretty(&json)?,
    )?;
    st.commit()?;
    let nv = report.validation_drives();
    print_summary(&a.out, rows.len(), drives0.len(), nv, &standings);
    Ok(code)
}

/// The drives at every sample time the rows use (key: the bits of `dt`).
fn load_drives(
    a: &CompareArgs,
    scen: &[String],
    defaulted: bool,
    rows: &[Row],
) -> Result<BTreeMap<u64, Vec<Drive>>> {
    let specs = drives::expand(scen).map_err(|e| {
        if defaulted {
            e.context(
                "the default drives (builtin, data/drives/train, data/drives/validation) are \
                 relative to the current directory: run from the repository root or pass \
                 --scenario",
            )
        } else {
            e
        }
    })?;
    let mut by_dt: BTreeMap<u64, Vec<Drive>> = BTreeMap::new();
    for r in rows {
        let dt = r.dt();
        if let std::collections::btree_map::Entry::Vacant(e) = by_dt.entry(dt.to_bits()) {
            e.insert(drives::load(
                &specs,
                &a.read,
                dt,
                a.samples,
                a.allow_expensive,
            )?);
        }
    }
    Ok(by_dt)
}

/// Run every row on every drive (each at its own `dt`): `cells[drive][row]`, and the worst
/// exit status of the runs (each said on stderr).
fn run_all(
    rows: &[Row],
    by_dt: &BTreeMap<u64, Vec<Drive>>,
    drives: usize,
) -> Result<(Vec<Vec<Cell>>, i32)> {
    let status = Status::new("compare: starting");
    let ticker = status.ticker();
    let total = rows.len() * drives;
    let mut code = status::OK;
    let mut cells: Vec<Vec<Cell>> = Vec::with_capacity(drives);
    let mut k = 0;
    for di in 0..drives {
        let mut line = Vec::with_capacity(rows.len());
        for r in rows {
            k += 1;
            let drive: &Scenario = &by_dt[&r.dt().to_bits()][di].scenario;
            status.set(format!(
                "compare: run {k}/{total}: {} on {} ({} samples)",
                r.label,
                drive.name(),
                drive.len()
            ));
            let m = r
                .candidate
                .run(drive)
                .with_context(|| format!("{} on drive {}", r.label, drive.name()))?;
            let who = format!("compare: {} on {}", r.label, drive.name());
            code = status::worst(code, Safety::of(&m).report(&who, drive.len()));
            line.push(Cell::of(&r.label, m));
        }
        cells.push(line);
    }
    drop(ticker);
    Ok((cells, code))
}

/// The summary on stdout: the wins on the validation drives, or (none among them) on all.
fn print_summary(out: &Path, algorithms: usize, drives: usize, nv: usize, standings: &Standings) {
    println!(
        "compared {algorithms} algorithms on {drives} drives ({nv} validation) → {}",
        out.join("compare.md").display()
    );
    let (n, which) = if nv > 0 {
        (nv, "validation drives")
    } else {
        (drives, "drives (none is a validation drive)")
    };
    for w in &standings.wins {
        let (f, r) = if nv > 0 {
            (w.validation_rmse_f, w.validation_rmse_w)
        } else {
            (w.all_rmse_f, w.all_rmse_w)
        };
        println!(
            "  {:<36} lowest f̂ RMSE on {f}/{n} {which}, lowest ω̂ RMSE on {r}/{n}",
            w.row
        );
    }
}
