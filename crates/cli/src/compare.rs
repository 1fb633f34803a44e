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
use crate::status::{self, Safety, SafetyReport};
use crate::{ReadArgs, cost};
use anyhow::Result;
use clap::Args;
use mca_cueing::ValidatedConfig;
use mca_tuning::compare_run;
use mca_tuning::comparison::{Entrant, Standings};
use mca_tuning::contenders::{Contender as Row, compare_report, contenders};
use mca_tuning::drive_set::{Drive, validation_indices};
use mca_tuning::fidelity::Candidate;
use std::collections::BTreeMap;
use std::path::PathBuf;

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

/// The 6-DoF comparison of `mca compare`'s flags: one drive, one MPC configuration, one washout
/// ([`compare_run::six_inputs`]).
fn six_compare(a: CompareArgs) -> Result<crate::sixdof::SixCompare> {
    let (scenario, config, washout_config) =
        compare_run::six_inputs(&a.scenario, &a.config, &a.washout_config)?;
    Ok(crate::sixdof::SixCompare {
        scenario: crate::sixdof::SixDrive {
            scenario,
            samples: a.samples,
            read: a.read,
        },
        config: crate::sixdof::SixConfigSource {
            config,
            np: None,
            nc: None,
        },
        washout_config,
        allow_expensive: a.allow_expensive,
        force: a.force,
        out: a.out,
    })
}

/// `mca compare`.
pub fn run(a: CompareArgs) -> Result<i32> {
    let channels: Vec<mca_cueing::Channel> = a.channels.iter().flatten().copied().collect();
    if compare_run::platform(&channels, &a.config, &a.scenario)? == Platform::SixDof {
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
            Candidate::Washout { .. } => None,
        })
        .collect::<Result<_, _>>()?;
    let washouts = rows.len() - mpcs.len();
    cost::compare(&mpcs, washouts, &samples).check(a.allow_expensive)?;
    let mut st = output::prepare(&a.out, &FILES, &inputs, a.force)?;

    let status = Status::new("compare: starting");
    let ticker = status.ticker();
    let mut code = status::OK;
    let cells = compare_run::run_all(
        &rows,
        &by_dt,
        drives0.len(),
        &mut |s| status.set(s),
        &mut |who, m, n| code = status::worst(code, Safety::of(m).report(who, n)),
    )?;
    drop(ticker);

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
    let of = (drives0.len(), nv);
    print!(
        "{}",
        compare_run::summary(&a.out, rows.len(), of, &standings)
    );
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
