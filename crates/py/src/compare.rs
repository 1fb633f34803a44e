//! `mca.compare`: several algorithms over several drives, who wins (`mca compare` /
//! `mca compare --channels all`), with the criteria of `mca_tuning::comparison`.

use crate::{Config, Kind, Recording, Run, err, json, run_algorithm};
use mca_cueing::{Channel, CueingConfig, Metrics, WashoutConfig};
use mca_tuning::comparison::{PairTally, Sense, winners};
use mca_tuning::fidelity::Candidate;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// One compared algorithm.
struct Row {
    label: String,
    /// `None`: the washout of `washout`.
    config: Option<Kind>,
    washout: Option<WashoutConfig>,
}

/// One algorithm's metrics on one drive, per channel (one entry for a longitudinal run).
type Cell = Vec<(Channel, Metrics)>;

/// Compare cueing algorithms over `drives` (a `Recording` or a list): each MPC of `configs` (a
/// dict label → `Config`; default `{"MPC default": "default" preset, "MPC paper": "paper"
/// preset}`, or the `"six-dof"` preset for 6-DoF) and each washout of `washouts` (a dict
/// label → washout TOML text, `None` for the published values; default `{"washout default":
/// None}`), every one through the closed loop of `mca simulate` — as `mca compare` (longitudinal
/// configurations) or `mca compare --channels all` (6-DoF ones; `six_dof=True` picks the 6-DoF defaults).
///
/// Returns a dict: `"rows"` (label, kind), `"drives"` (per drive its name and per row the
/// metrics: `"metrics"`, or `"channels"` {channel: metrics} for 6-DoF), `"wins"` (per row and
/// channel on how many drives it has the lowest f̂ / ω̂ RMSE among all rows) and `"pairs"`
/// (each MPC against each washout per channel: `mca_tuning::comparison::PairTally`, the counts
/// of `compare.json`'s `pairs` over all drives).
#[pyfunction]
#[pyo3(signature = (drives, configs = None, washouts = None, six_dof = false))]
pub(crate) fn compare<'py>(
    py: Python<'py>,
    drives: &Bound<'py, PyAny>,
    configs: Option<&Bound<'py, PyDict>>,
    washouts: Option<&Bound<'py, PyDict>>,
    six_dof: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let recs: Vec<PyRef<'py, Recording>> = match drives.cast::<Recording>() {
        Ok(r) => vec![r.borrow()],
        Err(_) => drives
            .extract()
            .map_err(|_| err("drives is a Recording or a list of Recording"))?,
    };
    if recs.is_empty() {
        return Err(err("no drives to compare"));
    }
    let (rows, six) = rows_of(configs, washouts, six_dof)?;
    let cells = run_cells(py, &recs, &rows, six)?;
    let channels: Vec<Channel> = cells[0][0].iter().map(|(c, _)| *c).collect();
    let out = PyDict::new(py);
    out.set_item("rows", rows_list(py, &rows)?)?;
    out.set_item("drives", drives_list(py, &recs, &rows, &cells, six)?)?;
    out.set_item("wins", wins_list(py, &rows, &cells, &channels)?)?;
    out.set_item("pairs", pairs_list(py, &rows, &cells, &channels)?)?;
    Ok(out)
}

/// The compared rows: the MPCs of `configs` (or the defaults), then the washouts of `washouts`
/// (or the default one), every label once; and whether they are 6-DoF configurations.
fn rows_of(
    configs: Option<&Bound<'_, PyDict>>,
    washouts: Option<&Bound<'_, PyDict>>,
    six_dof: bool,
) -> PyResult<(Vec<Row>, bool)> {
    let mut rows: Vec<Row> = Vec::new();
    match configs {
        Some(d) => {
            for (k, v) in d.iter() {
                let label: String = k.extract()?;
                let c: PyRef<'_, Config> = v
                    .extract()
                    .map_err(|_| err(format!("configs[{label:?}] is not a Config")))?;
                rows.push(Row {
                    label,
                    config: Some(c.kind.clone()),
                    washout: None,
                });
            }
        }
        None if six_dof => rows.push(Row {
            label: "MPC default".into(),
            config: Some(Kind::SixDof(Box::default())),
            washout: None,
        }),
        None => {
            rows.push(Row {
                label: "MPC default".into(),
                config: Some(Kind::Longitudinal(Box::default())),
                washout: None,
            });
            rows.push(Row {
                label: "MPC paper".into(),
                config: Some(Kind::Longitudinal(Box::new(CueingConfig::paper()))),
                washout: None,
            });
        }
    }
    let six = rows
        .first()
        .is_some_and(|r| matches!(r.config, Some(Kind::SixDof(_))));
    if six_dof && !six {
        return Err(err("six_dof=True but the configs are longitudinal"));
    }
    if rows
        .iter()
        .any(|r| matches!(r.config, Some(Kind::SixDof(_))) != six)
    {
        return Err(err(
            "configs mixes longitudinal and 6-DoF configurations: compare one kind at a time",
        ));
    }
    match washouts {
        Some(d) => {
            for (k, v) in d.iter() {
                let label: String = k.extract()?;
                let w = match v.extract::<Option<String>>()? {
                    None => WashoutConfig::default(),
                    Some(text) => WashoutConfig::from_toml_str(&text)
                        .map_err(|e| err(format!("washouts[{label:?}]: {e}")))?,
                };
                rows.push(Row {
                    label,
                    config: None,
                    washout: Some(w),
                });
            }
        }
        None => rows.push(Row {
            label: "washout default".into(),
            config: None,
            washout: Some(WashoutConfig::default()),
        }),
    }
    if let Some((i, r)) = rows
        .iter()
        .enumerate()
        .find(|(i, r)| rows[..*i].iter().any(|q| q.label == r.label))
    {
        return Err(err(format!(
            "two rows are labelled {:?} (row {i})",
            r.label
        )));
    }
    Ok((rows, six))
}

/// `cells[drive][row]`: each row's metrics on each drive, through the closed loop of
/// `mca compare` (`six`: `mca compare --channels all`).
fn run_cells(
    py: Python<'_>,
    recs: &[PyRef<'_, Recording>],
    rows: &[Row],
    six: bool,
) -> PyResult<Vec<Vec<Cell>>> {
    // The closed loop of the washout rows: the 6-DoF default platform (as `mca compare --channels all`); a
    // longitudinal washout runs in its channel's preset platform (`Candidate::run`, as
    // `mca compare`).
    let six_loop = match rows.iter().find_map(|r| r.config.as_ref()) {
        Some(k @ Kind::SixDof(_)) => k.clone(),
        _ => Kind::SixDof(Box::default()),
    };
    // cells[drive][row]
    let mut cells: Vec<Vec<Cell>> = Vec::with_capacity(recs.len());
    for rec in recs {
        let mut line = Vec::with_capacity(rows.len());
        for r in rows {
            let cell: Cell = if six {
                let kind = r.config.as_ref().unwrap_or(&six_loop);
                match run_algorithm(py, kind, rec, r.washout.as_ref())?.0 {
                    Run::SixDof(run, _) => Channel::ALL
                        .into_iter()
                        .map(|c| (c, run.metrics(c).clone()))
                        .collect(),
                    Run::Longitudinal(_) => {
                        return Err(err("internal: a 6-DoF configuration ran longitudinally"));
                    }
                }
            } else {
                let cand = match (&r.config, r.washout) {
                    (Some(Kind::Longitudinal(c)), _) => Candidate::Mpc((**c).clone()),
                    (_, Some(w)) => Candidate::washout(w),
                    _ => return Err(err("internal: a row is an MPC or a washout")),
                };
                let scenario = rec.longitudinal()?;
                let m = py
                    .detach(|| cand.run(scenario))
                    .map_err(|e| err(format!("{} on drive {}: {e}", r.label, rec.motion.name())))?;
                vec![(Channel::Longitudinal, m)]
            };
            line.push(cell);
        }
        cells.push(line);
    }
    Ok(cells)
}

/// Each row's label and kind.
fn rows_list<'py>(py: Python<'py>, rows: &[Row]) -> PyResult<Bound<'py, PyList>> {
    let rows_py = PyList::empty(py);
    for r in rows {
        let d = PyDict::new(py);
        d.set_item("label", &r.label)?;
        d.set_item("kind", if r.config.is_some() { "mpc" } else { "washout" })?;
        rows_py.append(d)?;
    }
    Ok(rows_py)
}

/// Per drive its name, its length and each row's metrics (per channel for 6-DoF).
fn drives_list<'py>(
    py: Python<'py>,
    recs: &[PyRef<'_, Recording>],
    rows: &[Row],
    cells: &[Vec<Cell>],
    six: bool,
) -> PyResult<Bound<'py, PyList>> {
    let metric = |di: usize, ri: usize, ci: usize| metric_of(cells, di, ri, ci);
    let drives_py = PyList::empty(py);
    for (di, rec) in recs.iter().enumerate() {
        let d = PyDict::new(py);
        d.set_item("name", rec.motion.name())?;
        d.set_item("samples", rec.motion.len())?;
        let results = PyList::empty(py);
        for (ri, r) in rows.iter().enumerate() {
            let e = PyDict::new(py);
            e.set_item("row", &r.label)?;
            if six {
                let ch = PyDict::new(py);
                for (ci, (c, _)) in cells[di][ri].iter().enumerate() {
                    ch.set_item(c.name(), json(py, metric(di, ri, ci))?)?;
                }
                e.set_item("channels", ch)?;
            } else {
                e.set_item("metrics", json(py, metric(di, ri, 0))?)?;
            }
            results.append(e)?;
        }
        d.set_item("results", results)?;
        drives_py.append(d)?;
    }
    Ok(drives_py)
}

/// Per row and channel, on how many drives the row has the lowest f̂ and ω̂ RMSE of all rows.
fn wins_list<'py>(
    py: Python<'py>,
    rows: &[Row],
    cells: &[Vec<Cell>],
    channels: &[Channel],
) -> PyResult<Bound<'py, PyList>> {
    let metric = |di: usize, ri: usize, ci: usize| metric_of(cells, di, ri, ci);
    let wins = PyList::empty(py);
    let all: Vec<usize> = (0..rows.len()).collect();
    for (ri, r) in rows.iter().enumerate() {
        for (ci, c) in channels.iter().enumerate() {
            let (mut wf, mut ww) = (0usize, 0usize);
            for di in 0..cells.len() {
                let f: Vec<f64> = all.iter().map(|&i| metric(di, i, ci).rmse_f_hat).collect();
                let w: Vec<f64> = all.iter().map(|&i| metric(di, i, ci).rmse_w_hat).collect();
                wf += usize::from(winners(Sense::Lower, &f).contains(&ri));
                ww += usize::from(winners(Sense::Lower, &w).contains(&ri));
            }
            let d = PyDict::new(py);
            d.set_item("row", &r.label)?;
            d.set_item("channel", c.name())?;
            d.set_item("lowest_rmse_f", wf)?;
            d.set_item("lowest_rmse_w", ww)?;
            wins.append(d)?;
        }
    }
    Ok(wins)
}

/// Each MPC against each washout per channel, over all drives ([`PairTally`]).
fn pairs_list<'py>(
    py: Python<'py>,
    rows: &[Row],
    cells: &[Vec<Cell>],
    channels: &[Channel],
) -> PyResult<Bound<'py, PyList>> {
    let metric = |di: usize, ri: usize, ci: usize| metric_of(cells, di, ri, ci);
    let pairs = PyList::empty(py);
    for (mi, m) in rows.iter().enumerate().filter(|(_, r)| r.config.is_some()) {
        for (wi, w) in rows.iter().enumerate().filter(|(_, r)| r.config.is_none()) {
            for (ci, c) in channels.iter().enumerate() {
                let mut p = PairTally::new(&m.label, &w.label);
                for di in 0..cells.len() {
                    p.add(metric(di, mi, ci), metric(di, wi, ci));
                }
                let d = json(py, &p)?;
                d.set_item("channel", c.name())?;
                pairs.append(d)?;
            }
        }
    }
    Ok(pairs)
}

/// The metrics of row `ri` on drive `di`, channel entry `ci`.
fn metric_of(cells: &[Vec<Cell>], di: usize, ri: usize, ci: usize) -> &Metrics {
    &cells[di][ri][ci].1
}
