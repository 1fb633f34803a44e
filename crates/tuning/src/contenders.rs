//! The algorithms `mca compare` runs on every drive ([`contenders`]): the default MPC, the
//! paper's MPC (the study's fixed weights, `CueingConfig::paper()`), the given MPC
//! configurations, the preview MPC of the first of them (offline), the default washout and the
//! given washouts; a configuration equal to one already compared is compared once, and every
//! label is unique (it is a key of `compare.json`).
//!
//! ```
//! use mca_tuning::contenders::short_name;
//! use std::path::PathBuf;
//!
//! let all = [PathBuf::from("a/best.toml"), PathBuf::from("b/best.toml"), PathBuf::from("c/x.toml")];
//! assert_eq!(short_name(&all[0], &all), "a/best");
//! assert_eq!(short_name(&all[2], &all), "x");
//! ```

use crate::comparison::{Cell, CompareReport, Entrant, RowReport, Standings};
use crate::drive_set::Drive;
use crate::error::TuningError;
use crate::fidelity::Candidate;
use mca_cueing::{CueingConfig, ReferenceMode, WashoutConfig};
use std::path::{Path, PathBuf};

/// One compared algorithm.
#[derive(Clone, Debug)]
pub struct Contender {
    /// Its label (unique among the contenders).
    pub label: String,
    /// The MPC's or the washout's configuration.
    pub candidate: Candidate,
    /// Causal (not `preview`).
    pub causal: bool,
    /// The file it came from (`None`: a default).
    pub file: Option<PathBuf>,
}

impl Contender {
    /// `"mpc"` or `"washout"`.
    pub fn kind(&self) -> &'static str {
        match self.candidate {
            Candidate::Mpc(_) => "mpc",
            Candidate::Washout { .. } => "washout",
        }
    }

    /// Its sample time: the MPC's, or the default configuration's for a washout.
    pub fn dt(&self) -> f64 {
        match &self.candidate {
            Candidate::Mpc(c) => c.dt,
            Candidate::Washout { .. } => CueingConfig::default().dt,
        }
    }

    /// As the standings see it.
    pub fn entrant(&self) -> Entrant<'_> {
        Entrant {
            label: &self.label,
            mpc: self.kind() == "mpc",
            causal: self.causal,
        }
    }

    fn new(
        label: impl Into<String>,
        candidate: Candidate,
        causal: bool,
        file: Option<&Path>,
    ) -> Self {
        Self {
            label: label.into(),
            candidate,
            causal,
            file: file.map(Path::to_path_buf),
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
pub fn short_name(p: &Path, all: &[PathBuf]) -> String {
    let s = stem(p);
    if all.iter().filter(|q| stem(q) == s).count() < 2 {
        return s;
    }
    match p.parent().and_then(|d| d.file_name()) {
        Some(d) => format!("{}/{s}", d.to_string_lossy()),
        None => s,
    }
}

/// Make the labels unique: a repeated one (two different files of one name) names its file,
/// and is numbered (` (2)`, ` (3)`, …) only if that is not unique either.
pub fn unique_labels(rows: &mut [Contender]) {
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

/// The contenders of the MPC files `configs` and washout files `washouts`, read with
/// `read_mpc` and `read_washout` (in the order given, each validated when read), with the
/// preview MPC unless `!preview`. A file equal to a contender before it is compared once,
/// said through `note`.
///
/// # Errors
/// The readers'; [`TuningError::Config`] naming a file that does not validate.
pub fn contenders<E: From<TuningError>>(
    (configs, washouts): (&[PathBuf], &[PathBuf]),
    preview: bool,
    read_mpc: &mut dyn FnMut(&Path) -> Result<CueingConfig, E>,
    read_washout: &mut dyn FnMut(&Path) -> Result<WashoutConfig, E>,
    note: &mut dyn FnMut(String),
) -> Result<Vec<Contender>, E> {
    let mut rows = vec![
        Contender::new(
            "MPC default",
            Candidate::Mpc(CueingConfig::default()),
            true,
            None,
        ),
        Contender::new(
            "MPC paper",
            Candidate::Mpc(CueingConfig::paper()),
            true,
            None,
        ),
    ];
    let files: Vec<PathBuf> = configs.iter().chain(washouts).cloned().collect();
    let invalid = |flag: &str, p: &Path| {
        let context = format!("{flag} {}", p.display());
        move |source| TuningError::Config { context, source }
    };
    let mut first: Option<(String, CueingConfig)> = None;
    for p in configs {
        let c = read_mpc(p)?;
        c.validate().map_err(invalid("--config", p))?;
        let name = short_name(p, &files);
        if first.is_none() {
            first = Some((name.clone(), c.clone()));
        }
        let same = rows
            .iter()
            .find(|r| matches!(&r.candidate, Candidate::Mpc(x) if *x == c));
        if let Some(same) = same {
            note(format!(
                "note: --config {} is the same configuration as `{}`: compared once",
                p.display(),
                same.label
            ));
            if let Some((n, _)) = first.as_mut().filter(|(_, f)| *f == c) {
                *n = same.label.trim_start_matches("MPC ").to_string();
            }
            continue;
        }
        let causal = c.reference != ReferenceMode::Preview;
        rows.push(Contender::new(
            format!("MPC {name}"),
            Candidate::Mpc(c),
            causal,
            Some(p),
        ));
    }
    if preview {
        let (name, c) = first.unwrap_or_else(|| ("default".into(), CueingConfig::default()));
        // The excess split is a predictor's: the preview knows the future.
        let (c, _) = c.with_reference(ReferenceMode::Preview);
        let label = format!("MPC {name}, preview (offline)");
        rows.push(Contender::new(label, Candidate::Mpc(c), false, None));
    }
    let default = Candidate::washout(WashoutConfig::default());
    rows.push(Contender::new("washout default", default, true, None));
    for p in washouts {
        let w = read_washout(p)?;
        w.validate().map_err(invalid("--washout-config", p))?;
        let same = rows
            .iter()
            .find(|r| matches!(&r.candidate, Candidate::Washout { washout, .. } if *washout == w));
        if let Some(same) = same {
            note(format!(
                "note: --washout-config {} is the same configuration as `{}`: compared once",
                p.display(),
                same.label
            ));
            continue;
        }
        let label = format!("washout {}", short_name(p, &files));
        rows.push(Contender::new(label, Candidate::washout(w), true, Some(p)));
    }
    unique_labels(&mut rows);
    Ok(rows)
}

/// The typed report of `compare.json` and `compare.md`: the command line `command`, the
/// contenders `rows`, each drive with its results (`cells[drive][row]`, the drives in the order
/// of `drives`), the `standings` and the run's exit status.
pub fn compare_report<'a>(
    command: &'a [String],
    rows: &'a [Contender],
    drives: &'a [Drive],
    cells: &'a [Vec<Cell>],
    standings: &'a Standings,
    exit_status: i32,
) -> CompareReport<'a> {
    CompareReport {
        command,
        rows: rows
            .iter()
            .map(|r| RowReport::new(&r.label, &r.candidate, r.causal, r.file.as_deref()))
            .collect(),
        drives: drives
            .iter()
            .zip(cells)
            .map(|(d, c)| d.results(c))
            .collect(),
        wins: &standings.wins,
        pairs: &standings.pairs,
        exit_status,
    }
}
