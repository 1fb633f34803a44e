//! The run of `mca compare` once its flags are read: the platform it compares on
//! ([`platform`]), the inputs of the 6-DoF comparison ([`six_inputs`]), every contender run on
//! every drive ([`run_all`]) and the summary it prints ([`summary`]).

use crate::comparison::{Cell, Standings};
use crate::contenders::Contender;
use crate::drive_set::{Drive, expand_scenarios};
use crate::error::TuningError;
use mca_cueing::platform_choice::{Platform, choose};
use mca_cueing::{Channel, ChannelDrive, Metrics};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The platform `mca compare` runs ([`mca_cueing::platform_choice::choose`]): `channels` as
/// given, the `--config` files, the `--scenario` drives (directories expanded; `builtin-lap`
/// as itself).
///
/// # Errors
/// A drive that does not expand ([`TuningError::ScenarioFlag`]); the choice's.
pub fn platform(
    channels: &[Channel],
    configs: &[PathBuf],
    scenarios: &[String],
) -> Result<Platform, TuningError> {
    let configs: Vec<&Path> = configs.iter().map(PathBuf::as_path).collect();
    let mut drives: Vec<String> = Vec::new();
    for s in scenarios {
        if s == "builtin-lap" {
            drives.push(s.clone());
            continue;
        }
        for d in expand_scenarios(std::slice::from_ref(s))? {
            drives.push(
                d.path
                    .map_or_else(|| "builtin".to_string(), |p| p.display().to_string()),
            );
        }
    }
    let refs: Vec<&str> = drives.iter().map(String::as_str).collect();
    Ok(choose(channels, &configs, &refs)?)
}

/// The one drive, MPC configuration and washout of the 6-DoF comparison: `scenarios`
/// (none: `builtin-lap`), at most one of `configs` and of `washouts`.
///
/// # Errors
/// [`TuningError::SixCompare`]: several drives, a directory, several configurations.
pub fn six_inputs(
    scenarios: &[String],
    configs: &[PathBuf],
    washouts: &[PathBuf],
) -> Result<(String, Option<PathBuf>, Option<PathBuf>), TuningError> {
    let refused = |reason: String| Err(TuningError::SixCompare { reason });
    let lap = ["builtin-lap".to_string()];
    let given = if scenarios.is_empty() {
        &lap
    } else {
        scenarios
    };
    let [scenario] = given else {
        return refused(format!(
            "the 6-DoF comparison runs one drive (--scenario builtin-lap|builtin|FILE), got {}",
            given.join(", ")
        ));
    };
    if Path::new(scenario).is_dir() {
        return refused(format!(
            "the 6-DoF comparison runs one drive: --scenario {scenario} is a directory"
        ));
    }
    if configs.len() > 1 || washouts.len() > 1 {
        return refused(
            "the 6-DoF comparison compares one MPC configuration with one washout: give at most \
             one --config and one --washout-config"
                .into(),
        );
    }
    Ok((
        scenario.clone(),
        configs.first().cloned(),
        washouts.first().cloned(),
    ))
}

/// Run every row on every one of `drives` drives, each row at its own `dt` (`by_dt`: the
/// drives keyed by the bits of the `dt`): `cells[drive][row]`. Before each run `progress` gets
/// a line (`compare: run k/N: LABEL on DRIVE (n samples)`); after it `on_run` gets its name
/// (`compare: LABEL on DRIVE`), metrics and samples.
///
/// # Errors
/// [`TuningError::CompareRun`] naming the row and the drive.
pub fn run_all(
    rows: &[Contender],
    by_dt: &BTreeMap<u64, Vec<Drive>>,
    drives: usize,
    progress: &mut dyn FnMut(String),
    on_run: &mut dyn FnMut(&str, &Metrics, usize),
) -> Result<Vec<Vec<Cell>>, TuningError> {
    let total = rows.len() * drives;
    let mut cells: Vec<Vec<Cell>> = Vec::with_capacity(drives);
    let mut k = 0;
    for di in 0..drives {
        let mut line = Vec::with_capacity(rows.len());
        for r in rows {
            k += 1;
            let drive: &ChannelDrive = &by_dt[&r.dt().to_bits()][di].scenario;
            progress(format!(
                "compare: run {k}/{total}: {} on {} ({} samples)",
                r.label,
                drive.name(),
                drive.len()
            ));
            let m = r
                .candidate
                .run(drive)
                .map_err(|source| TuningError::CompareRun {
                    label: r.label.clone(),
                    drive: drive.name().to_string(),
                    source: Box::new(source),
                })?;
            on_run(
                &format!("compare: {} on {}", r.label, drive.name()),
                &m,
                drive.len(),
            );
            line.push(Cell::of(&r.label, m));
        }
        cells.push(line);
    }
    Ok(cells)
}

/// The summary `mca compare` prints: `algorithms` compared on `drives` drives (`nv` of them
/// validation drives) into `out`, and each causal algorithm's wins on the validation drives, or
/// (none among them) on all. One line each, each ending in a newline.
pub fn summary(
    out: &Path,
    algorithms: usize,
    (drives, nv): (usize, usize),
    standings: &Standings,
) -> String {
    let mut s = format!(
        "compared {algorithms} algorithms on {drives} drives ({nv} validation) → {}\n",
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
        s += &format!(
            "  {:<36} lowest f̂ RMSE on {f}/{n} {which}, lowest ω̂ RMSE on {r}/{n}\n",
            w.row
        );
    }
    s
}
