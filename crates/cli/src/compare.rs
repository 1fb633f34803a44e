//! `mca compare`: the cueing algorithms side by side on a set of drives — the default MPC, each
//! given MPC configuration, the MPC with the offline `preview` reference, the default washout
//! and each given washout — through the same closed loop and metrics as the tuning
//! ([`mca_tuning::fidelity::Candidate::run`]). Writes `compare.md` (one table per drive and a
//! summary of the wins on the validation drives) and `compare.json`.

use crate::cost::Check;
use crate::drives::{self, Drive, Split};
use crate::output::{self, Input};
use crate::platform::Platform;
use crate::progress::Status;
use crate::status::{self, Safety};
use crate::{ReadArgs, cost};
use anyhow::{Context, Result, bail};
use clap::Args;
use mca_cueing::{CueingConfig, ReferenceMode, Scenario, ValidatedConfig, WashoutConfig};
use mca_tuning::comparison::{Cell, CompareReport, DriveResults, Entrant, RowReport, Standings};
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

/// One compared algorithm.
#[derive(Clone, Debug)]
struct Row {
    label: String,
    candidate: Candidate,
    /// Causal (not `preview`).
    causal: bool,
    /// The file it came from (`None`: a default).
    file: Option<PathBuf>,
}

impl Row {
    fn kind(&self) -> &'static str {
        match self.candidate {
            Candidate::Mpc(_) => "mpc",
            Candidate::Washout(_) => "washout",
        }
    }
    fn dt(&self) -> f64 {
        match &self.candidate {
            Candidate::Mpc(c) => c.dt,
            Candidate::Washout(_) => CueingConfig::default().dt,
        }
    }
}

fn stem(p: &Path) -> String {
    p.file_stem().map_or_else(
        || p.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

/// A short name of `p` among `all`: its file stem, or `parent/stem` if another file has the
/// same stem (e.g. two tunings' `best.toml`, an MPC's and a washout's).
fn short_name(p: &Path, all: &[PathBuf]) -> String {
    let s = stem(p);
    if all.iter().filter(|q| stem(q) == s).count() < 2 {
        return s;
    }
    match p.parent().and_then(|d| d.file_name()) {
        Some(d) => format!("{}/{s}", d.to_string_lossy()),
        None => s,
    }
}

/// Labels are keys: a repeated one (two different files of one name) names its file, and is
/// numbered only if that is not unique either.
fn unique_labels(rows: &mut [Row]) {
    for i in 1..rows.len() {
        if rows[..i].iter().any(|r| r.label == rows[i].label) {
            if let Some(p) = rows[i].file.clone() {
                let kind = if rows[i].kind() == "mpc" {
                    "MPC"
                } else {
                    "washout"
                };
                rows[i].label = format!("{kind} {}", p.display());
            }
        }
        let mut k = 2;
        let base = rows[i].label.clone();
        while rows[..i].iter().any(|r| r.label == rows[i].label) {
            rows[i].label = format!("{base} ({k})");
            k += 1;
        }
    }
}

/// The rows: default MPC, the paper's MPC (the study's fixed weights, `CueingConfig::paper()`),
/// the given MPCs, the preview MPC, default washout, given washouts.
fn rows(a: &CompareArgs) -> Result<Vec<Row>> {
    let mut rows = vec![
        Row {
            label: "MPC default".into(),
            candidate: Candidate::Mpc(CueingConfig::default()),
            causal: true,
            file: None,
        },
        Row {
            label: "MPC paper".into(),
            candidate: Candidate::Mpc(CueingConfig::paper()),
            causal: true,
            file: None,
        },
    ];
    let mut first: Option<(String, CueingConfig)> = None;
    let files: Vec<PathBuf> = a.config.iter().chain(&a.washout_config).cloned().collect();
    for p in &a.config {
        let c = crate::read_config(p, None)?;
        c.validate()
            .with_context(|| format!("--config {}", p.display()))?;
        let causal = c.reference != ReferenceMode::Preview;
        let name = short_name(p, &files);
        if first.is_none() {
            first = Some((name.clone(), c.clone()));
        }
        if let Some(same) = rows
            .iter()
            .find(|r| matches!(&r.candidate, Candidate::Mpc(x) if *x == c))
        {
            eprintln!(
                "note: --config {} is the same configuration as `{}`: compared once",
                p.display(),
                same.label
            );
            if let Some((n, _)) = first.as_mut().filter(|(_, f)| *f == c) {
                *n = same.label.trim_start_matches("MPC ").to_string();
            }
            continue;
        }
        rows.push(Row {
            label: format!("MPC {name}"),
            candidate: Candidate::Mpc(c),
            causal,
            file: Some(p.clone()),
        });
    }
    if !a.no_preview {
        let (name, c) = first.unwrap_or_else(|| ("default".into(), CueingConfig::default()));
        // The excess split is a predictor's: the preview knows the future.
        let (c, _) = c.with_reference(ReferenceMode::Preview);
        rows.push(Row {
            label: format!("MPC {name}, preview (offline)"),
            candidate: Candidate::Mpc(c),
            causal: false,
            file: None,
        });
    }
    rows.push(Row {
        label: "washout default".into(),
        candidate: Candidate::Washout(WashoutConfig::default()),
        causal: true,
        file: None,
    });
    for p in &a.washout_config {
        let w = crate::read_washout_config(p)?;
        w.validate()
            .with_context(|| format!("--washout-config {}", p.display()))?;
        if let Some(same) = rows
            .iter()
            .find(|r| matches!(&r.candidate, Candidate::Washout(x) if *x == w))
        {
            eprintln!(
                "note: --washout-config {} is the same configuration as `{}`: compared once",
                p.display(),
                same.label
            );
            continue;
        }
        rows.push(Row {
            label: format!("washout {}", short_name(p, &files)),
            candidate: Candidate::Washout(w),
            causal: true,
            file: Some(p.clone()),
        });
    }
    unique_labels(&mut rows);
    Ok(rows)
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
    let entrants: Vec<Entrant<'_>> = rows
        .iter()
        .map(|r| Entrant {
            label: &r.label,
            mpc: r.kind() == "mpc",
            causal: r.causal,
        })
        .collect();
    let standings = Standings::of(&entrants, &cells, &validation_drives(drives0));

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

/// The indices of the validation drives.
fn validation_drives(drives: &[Drive]) -> Vec<usize> {
    (0..drives.len())
        .filter(|&i| drives[i].split == Split::Validation)
        .collect()
}

/// The typed report of `compare.json` and `compare.md`.
fn compare_report<'a>(
    cmd: &'a [String],
    rows: &'a [Row],
    drives0: &'a [Drive],
    cells: &'a [Vec<Cell>],
    standings: &'a Standings,
    code: i32,
) -> CompareReport<'a> {
    CompareReport {
        command: cmd,
        rows: rows
            .iter()
            .map(|r| RowReport::new(&r.label, &r.candidate, r.causal, r.file.as_deref()))
            .collect(),
        drives: drives0
            .iter()
            .zip(cells)
            .map(|(d, c)| DriveResults {
                name: d.scenario.name(),
                file: d.path.as_ref().map(|p| p.display().to_string()),
                split: d.split.as_str(),
                samples: d.scenario.len(),
                duration_s: d.scenario.duration(),
                theta_recorded: d.scenario.theta().is_some(),
                results: c,
            })
            .collect(),
        wins: &standings.wins,
        pairs: &standings.pairs,
        exit_status: code,
    }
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
