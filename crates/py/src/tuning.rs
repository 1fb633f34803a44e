//! The tuning problems as Python objects: the fidelity objective of a candidate over a set of
//! drives (`mca_tuning::fidelity::FidelityProblem`, what `mca tune --tune …` minimises) and the
//! paper's horizon fitness (`mca_tuning::tuning::HorizonProblem`, what `mca tune` minimises).
//! An external optimiser (Optuna, `mca.optuna`) asks them for one candidate at a time.

use crate::{Config, Kind, Recording, cueing, err, json};
use mca_cueing::sixdof::SixDofConfig;
use mca_cueing::{Channel, ChannelDrive, CueingConfig, WashoutConfig};
use mca_tuning::fidelity::{
    Candidate, ErrorMeasure, FidelityProblem as Inner, FidelitySettings, Objective, Param, Target,
    target_params,
};
use mca_tuning::tuning::{Assessment, HorizonProblem as HorizonInner, TuningSettings};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn tuning(e: mca_tuning::TuningError) -> PyErr {
    err(e)
}

fn channel_of(name: &str) -> PyResult<Channel> {
    Channel::ALL
        .into_iter()
        .find(|c| c.name() == name)
        .ok_or_else(|| {
            err(format!(
                "channel = {name:?}: the channels are \"longitudinal\", \"lateral\", \"vertical\" and \"yaw\""
            ))
        })
}

/// One search variable from Python: `(name, lo, hi)` or `(name, lo, hi, scale)` with scale
/// `"linear"` (default), `"log"` or `"integer"`.
fn param(item: &Bound<'_, PyAny>) -> PyResult<Param> {
    let t: Vec<Bound<'_, PyAny>> = item.extract().map_err(|_| {
        err("a parameter is a tuple (name, lo, hi[, scale]) with scale \"linear\", \"log\" or \"integer\"")
    })?;
    if !(3..=4).contains(&t.len()) {
        return Err(err(format!(
            "a parameter is a tuple (name, lo, hi[, scale]); got {} items",
            t.len()
        )));
    }
    let name: String = t[0].extract()?;
    let scale: String = match t.get(3) {
        Some(s) => s.extract()?,
        None => "linear".into(),
    };
    Ok(match scale.as_str() {
        "linear" => Param::linear(&name, t[1].extract()?, t[2].extract()?),
        "log" => Param::log(&name, t[1].extract()?, t[2].extract()?),
        "integer" => Param::integer(&name, t[1].extract()?, t[2].extract()?),
        other => {
            return Err(err(format!(
                "parameter {name}: scale {other:?}: the scales are \"linear\", \"log\" and \"integer\""
            )));
        }
    })
}

fn params_of(items: &Bound<'_, PyList>) -> PyResult<Vec<Param>> {
    items.iter().map(|i| param(&i)).collect()
}

/// The fidelity objective of `mca tune --tune …` (mca_tuning::fidelity; docs/fidelity.md §1):
/// for a candidate `x` (in the search space: `log10` of a log-scaled parameter), the mean over
/// the drives of its f̂ and ω̂ RMSE normalised by the default washout's, plus the time-above
/// term; unsafe candidates are rejected (`J = inf`).
#[pyclass(frozen, module = "mca._mca")]
pub(crate) struct FidelityProblem {
    inner: Inner,
    channel: Option<Channel>,
}

#[pymethods]
impl FidelityProblem {
    /// The problem over `drives` (a list of `Recording`). The base candidate is `config` (an
    /// MPC; default the `"default"` preset; a 6-DoF configuration gives its `channel` table), or
    /// the washout of `washout` (TOML text; `""` for the published values) when `washout` is
    /// given. The search variables are `params` (a list of `(name, lo, hi[, scale])`) or, if
    /// not given, those of the `targets` (`mca tune --tune` names: `"weights"`, `"predictor"`,
    /// `"tilt"`, `"pitch-target"`, `"excess"`, `"transient"`, `"horizons"`, `"prior"`,
    /// `"washout"`; default `["weights"]`, or `["washout"]` for a washout). `channel` (default
    /// longitudinal) projects the drives on one channel, as `mca tune --channel` (a washout base
    /// then runs in that channel's box). The objective settings are those of `mca tune`'s flags.
    #[new]
    #[pyo3(signature = (drives, config = None, washout = None, targets = None, params = None,
        channel = None, lambda_above = 10.0, objective = "sum", margin = 0.0, error = "rmse",
        normalise_by = None, best_of_default = false))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the keyword arguments of a Python constructor"
    )]
    fn new(
        py: Python<'_>,
        drives: Vec<PyRef<'_, Recording>>,
        config: Option<&Config>,
        washout: Option<&str>,
        targets: Option<Vec<String>>,
        params: Option<&Bound<'_, PyList>>,
        channel: Option<&str>,
        lambda_above: f64,
        objective: &str,
        margin: f64,
        error: &str,
        normalise_by: Option<&str>,
        best_of_default: bool,
    ) -> PyResult<Self> {
        let channel = channel.map(channel_of).transpose()?;
        let on = channel.unwrap_or(Channel::Longitudinal);
        let base = base_of(washout, config, channel, on)?;
        let params = params_or_targets(params, targets, &base)?;
        let scenarios = drives
            .iter()
            .map(|r| match channel {
                None => r.longitudinal().cloned(),
                Some(c) => r.motion.channel(c).map_err(cueing),
            })
            .collect::<PyResult<Vec<ChannelDrive>>>()?;
        let settings = FidelitySettings {
            lambda_above,
            objective: match objective {
                "sum" => Objective::Sum,
                "worst" => Objective::Worst,
                "worst-mean" => Objective::WorstMean,
                o => {
                    return Err(err(format!(
                        "objective = {o:?}: \"sum\", \"worst\" or \"worst-mean\""
                    )));
                }
            },
            margin,
            normalise_by: normalise_by
                .map(|t| {
                    WashoutConfig::from_toml_str(t)
                        .map(|w| WashoutConfig { channel: on, ..w })
                        .map_err(cueing)
                })
                .transpose()?,
            best_of_default,
            error: match error {
                "rmse" => ErrorMeasure::Rmse,
                "perceptual" => ErrorMeasure::Perceptual,
                e => return Err(err(format!("error = {e:?}: \"rmse\" or \"perceptual\""))),
            },
        };
        let inner = py
            .detach(|| Inner::new(base, params, scenarios, settings))
            .map_err(tuning)?;
        Ok(Self { inner, channel })
    }

    /// The search variables' names (dotted configuration fields).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.params().iter().map(|p| p.name.clone()).collect()
    }

    /// Each variable's search range `(lo, hi)` in the search space (`log10` for a log scale).
    #[getter]
    fn bounds(&self) -> Vec<(f64, f64)> {
        self.inner
            .params()
            .iter()
            .map(Param::search_bounds)
            .collect()
    }

    /// Each variable's scale: `"linear"`, `"log"` or `"integer"`.
    #[getter]
    fn scales(&self) -> Vec<&'static str> {
        self.inner
            .params()
            .iter()
            .map(|p| match (p.integer, p.log) {
                (true, _) => "integer",
                (false, true) => "log",
                (false, false) => "linear",
            })
            .collect()
    }

    /// The drives' names.
    #[getter]
    fn drives(&self) -> Vec<String> {
        self.inner
            .drives()
            .iter()
            .map(|d| d.name().to_string())
            .collect()
    }

    /// Per drive the default washout's `(f̂ RMSE, ω̂ RMSE)` that every error is normalised by.
    #[getter]
    fn baseline(&self) -> Vec<(f64, f64)> {
        self.inner.baseline().to_vec()
    }

    /// The configuration values of a point `x` of the search space, by name.
    fn values(&self, x: Vec<f64>) -> PyResult<Vec<(String, f64)>> {
        self.check(&x)?;
        Ok(self
            .inner
            .params()
            .iter()
            .zip(&x)
            .map(|(p, &xi)| (p.name.clone(), p.value(xi)))
            .collect())
    }

    /// The score of `x`: a dict `{"accepted", "rejected", "fitness", "e_f", "e_w", "worst",
    /// "drives": [{"drive", "n_f", "n_w", "above", "metrics"}]}` (`fitness` is the objective
    /// `J`, `inf` for a rejected candidate). Releases the GIL.
    fn score<'py>(&self, py: Python<'py>, x: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        self.check(&x)?;
        let s = py.detach(|| self.inner.score(&x)).map_err(tuning)?;
        let d = PyDict::new(py);
        d.set_item("accepted", s.accepted())?;
        d.set_item("rejected", s.rejected.clone())?;
        d.set_item("fitness", s.fitness())?;
        d.set_item("e_f", s.e_f)?;
        d.set_item("e_w", s.e_w)?;
        d.set_item("worst", s.worst)?;
        d.set_item("drives", json(py, &s.drives)?)?;
        Ok(d)
    }

    /// The configuration of `x` as TOML, as `mca tune` writes `best.toml` (with `channel`: that
    /// channel's table of a 6-DoF configuration).
    fn candidate_toml(&self, x: Vec<f64>) -> PyResult<String> {
        self.check(&x)?;
        let c = self.inner.candidate(&x).map_err(tuning)?;
        c.to_toml_for(self.channel).map_err(tuning)
    }

    fn __repr__(&self) -> String {
        format!(
            "FidelityProblem({} variables: {}; {} drives)",
            self.inner.params().len(),
            self.names().join(", "),
            self.inner.drives().len()
        )
    }
}

impl FidelityProblem {
    fn check(&self, x: &[f64]) -> PyResult<()> {
        let n = self.inner.params().len();
        if x.len() != n {
            return Err(err(format!(
                "a point has {n} values (one per variable: {}), got {}",
                self.names().join(", "),
                x.len()
            )));
        }
        Ok(())
    }
}

/// The paper's horizon fitness `J(Np, Nc) = J_MCA + w_com·J_com` (eq. 16–18; what `mca tune`
/// minimises with the BOA and the GA) of the MPC of `config` over one recording.
#[pyclass(frozen, module = "mca._mca")]
pub(crate) struct HorizonProblem {
    inner: HorizonInner,
}

#[pymethods]
impl HorizonProblem {
    /// The problem over `recording` (its longitudinal channel) with the MPC of `config`
    /// (default `"paper"`, the study's controller) and `settings` (a dict of
    /// `TuningSettings` fields, e.g. `{"w_com": 0.05, "np_range": [5, 2000]}`; default the
    /// study's).
    #[new]
    #[pyo3(signature = (recording, config = None, settings = None))]
    fn new(
        py: Python<'_>,
        recording: &Recording,
        config: Option<&Config>,
        settings: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let cfg = match config.map(|c| &c.kind) {
            None => CueingConfig::paper(),
            Some(Kind::Longitudinal(c)) => (**c).clone(),
            Some(Kind::SixDof(_)) => {
                return Err(err(
                    "the horizon fitness is the paper's longitudinal one: give a longitudinal config",
                ));
            }
        };
        let cfg = cfg.validate().map_err(cueing)?;
        let settings = match settings {
            None => TuningSettings::default(),
            Some(d) => {
                let text: String = py.import("json")?.call_method1("dumps", (d,))?.extract()?;
                // Fields not given keep their defaults.
                let mut v = serde_json::to_value(TuningSettings::default()).map_err(err)?;
                let given: serde_json::Value = serde_json::from_str(&text).map_err(err)?;
                let (Some(o), Some(g)) = (v.as_object_mut(), given.as_object()) else {
                    return Err(err("settings is a dict of TuningSettings fields"));
                };
                for (k, x) in g {
                    if !o.contains_key(k) {
                        return Err(err(format!(
                            "settings: no field {k:?}; the fields are {}",
                            o.keys().cloned().collect::<Vec<_>>().join(", ")
                        )));
                    }
                    o.insert(k.clone(), x.clone());
                }
                serde_json::from_value(v).map_err(|e| err(format!("settings: {e}")))?
            }
        };
        let scenario = recording.longitudinal()?.clone();
        Ok(Self {
            inner: HorizonInner::new(&cfg, scenario, settings).map_err(tuning)?,
        })
    }

    /// `((Np_min, Np_max), (Nc_min, Nc_max))`; a candidate also needs `Nc ≤ Np`.
    #[getter]
    fn bounds(&self) -> ((usize, usize), (usize, usize)) {
        let s = self.inner.settings();
        (s.np_range, s.nc_range)
    }

    /// The verdict on `(np, nc)`: `{"Accepted": {"np", "nc", "terms", "j_mca", "j_com",
    /// "fitness", …}}` or `{"Rejected": {"rejection", "steps_simulated"}}`. Releases the GIL.
    fn assess<'py>(&self, py: Python<'py>, np: usize, nc: usize) -> PyResult<Bound<'py, PyAny>> {
        let a = py.detach(|| self.inner.assess(np, nc)).map_err(tuning)?;
        json(py, &a)
    }

    /// The configuration of `(np, nc)` as TOML (the base configuration with those horizons).
    fn candidate_toml(&self, np: usize, nc: usize) -> PyResult<String> {
        let c = self.inner.candidate_config(np, nc).map_err(tuning)?;
        Ok(c.config().to_toml_string())
    }

    /// `J(Np, Nc)`, or `inf` for a rejected pair.
    fn fitness(&self, py: Python<'_>, np: usize, nc: usize) -> PyResult<f64> {
        let a = py.detach(|| self.inner.assess(np, nc)).map_err(tuning)?;
        Ok(match a {
            Assessment::Accepted(b) => b.fitness,
            Assessment::Rejected { .. } => f64::INFINITY,
        })
    }
}

/// The candidate the search starts from: the washout of `washout` (on channel `on`; with
/// `channel`, in that channel's box), or the MPC of `config` (or the default) on `channel`.
fn base_of(
    washout: Option<&str>,
    config: Option<&Config>,
    channel: Option<Channel>,
    on: Channel,
) -> PyResult<Candidate> {
    Ok(match (washout, config) {
        (Some(_), Some(_)) => {
            return Err(err(
                "give config= (an MPC base) or washout= (a washout base), not both",
            ));
        }
        (Some(text), None) => {
            let w = Candidate::washout(WashoutConfig {
                channel: on,
                ..WashoutConfig::from_toml_str(text).map_err(cueing)?
            });
            // On a 6-DoF channel in its box, as `mca tune --channel`.
            match channel {
                Some(c) => w.on_channel(c).map_err(tuning)?,
                None => w,
            }
        }
        (None, cfg) => Candidate::Mpc(match (cfg.map(|c| &c.kind), channel) {
            (None, None) => CueingConfig::default(),
            (None, Some(c)) => SixDofConfig::default().get(c).clone(),
            (Some(Kind::Longitudinal(c)), None | Some(Channel::Longitudinal)) => (**c).clone(),
            (Some(Kind::Longitudinal(_)), Some(c)) => {
                return Err(err(format!(
                    "channel = {:?} needs a 6-DoF config (or none): a longitudinal \
                     configuration configures the longitudinal channel",
                    c.name()
                )));
            }
            (Some(Kind::SixDof(s)), c) => s.get(c.unwrap_or(Channel::Longitudinal)).clone(),
        }),
    })
}

/// The search variables: `params` as given, or those of the `targets` (default: the base's
/// weights or washout), each once.
fn params_or_targets(
    params: Option<&Bound<'_, PyList>>,
    targets: Option<Vec<String>>,
    base: &Candidate,
) -> PyResult<Vec<Param>> {
    Ok(match (params, targets) {
        (Some(_), Some(_)) => return Err(err("give params= or targets=, not both")),
        (Some(p), None) => params_of(p)?,
        (None, t) => {
            let t = t.unwrap_or_else(|| {
                vec![match *base {
                    Candidate::Mpc(_) => "weights".into(),
                    Candidate::Washout { .. } => "washout".into(),
                }]
            });
            let mut v: Vec<Param> = Vec::new();
            for name in &t {
                let target = Target::from_name(name).ok_or_else(|| {
                    err(format!(
                        "targets: no target {name:?}; the targets are {}",
                        Target::ALL.map(Target::as_str).join(", ")
                    ))
                })?;
                for p in target_params(target, base).map_err(tuning)? {
                    if !v.iter().any(|q| q.name == p.name) {
                        v.push(p);
                    }
                }
            }
            v
        }
    })
}
