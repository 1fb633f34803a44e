//! Python bindings of the `mca` workspace (the `mca._mca` extension module; the Python package
//! `mca` in `crates/py/python/mca` wraps it). Built with maturin against the stable ABI
//! (`abi3`, Python ≥ 3.9): `pip install ./crates/py`.
//!
//! The bindings are thin: every run goes through the same library functions as the `mca`
//! command (`mca_cueing::simulate`, `mca_cueing::simulate_washout`, `mca_cueing::sixdof::simulate`
//! and `sixdof::run`), so a Python run gives the same trajectory and metrics as `mca simulate` /
//! `mca simulate --channels all` on the same recording and configuration (crates/py/tests checks this to
//! 1e-12). Errors are raised as `mca.McaError` with the library's message. The runs release the
//! GIL.

mod compare;
mod omct;
mod tuning;

use mca_cueing::sixdof::{self, SixDofConfig, SixDofRun};
use mca_cueing::{
    Channel, ChannelDrive, CueingConfig, CueingError, Metrics, Trajectory, WashoutConfig,
};
use mca_hexapod::{Geometry, Pose};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    _mca,
    McaError,
    PyException,
    "An error of the mca library (bad input, configuration or recording); the message names what and where."
);

pub(crate) fn err(e: impl std::fmt::Display) -> PyErr {
    McaError::new_err(e.to_string())
}

pub(crate) fn cueing(e: CueingError) -> PyErr {
    err(e)
}

/// A vehicle recording in body axes (docs/model.md §8): `t` and up to nine motion columns
/// `a_x, a_y, a_z` (m/s², specific force without gravity), `w_roll, w_pitch, w_yaw` (rad/s),
/// `phi, theta, psi` (rad), resampled to `dt`.
#[pyclass(frozen, module = "mca._mca")]
pub(crate) struct Recording {
    pub(crate) motion: mca_cueing::Recording,
    /// The longitudinal channel's drive, made from the recording on first use (once: a run does
    /// not copy it).
    longitudinal: std::sync::OnceLock<ChannelDrive>,
}

const MOTION: [&str; 9] = [
    "a_x", "a_y", "a_z", "w_roll", "w_pitch", "w_yaw", "phi", "theta", "psi",
];

impl Recording {
    /// The longitudinal channel's drive of this recording
    /// ([`mca_cueing::Recording::channel`]).
    pub(crate) fn longitudinal(&self) -> PyResult<&ChannelDrive> {
        if let Some(s) = self.longitudinal.get() {
            return Ok(s);
        }
        let s = self.motion.channel(Channel::Longitudinal).map_err(cueing)?;
        Ok(self.longitudinal.get_or_init(|| s))
    }

    fn new(motion: mca_cueing::Recording) -> Self {
        Self {
            motion,
            longitudinal: std::sync::OnceLock::new(),
        }
    }
}

fn read_options(max_samples: usize, max_gap: f64) -> PyResult<mca_cueing::recording::ReadOptions> {
    let o = mca_cueing::recording::ReadOptions::default()
        .with_max_samples(max_samples)
        .with_max_gap(max_gap);
    o.validate().map_err(cueing)?;
    Ok(o)
}

#[pymethods]
impl Recording {
    /// A built-in drive: `"builtin"` (the 35 s longitudinal drive) or `"builtin-lap"` (the
    /// 85 s 6-DoF lap), sampled at `dt` (s).
    #[staticmethod]
    #[pyo3(signature = (name = "builtin", dt = 0.01))]
    fn builtin(name: &str, dt: f64) -> PyResult<Self> {
        match name {
            "builtin" => Ok(Self::new(
                mca_cueing::Recording::builtin(dt).map_err(cueing)?,
            )),
            "builtin-lap" => Ok(Self::new(
                mca_cueing::Recording::builtin_lap(dt).map_err(cueing)?,
            )),
            other => Err(err(format!(
                "no built-in drive {other:?}: the built-in drives are \"builtin\" and \"builtin-lap\""
            ))),
        }
    }

    /// A CSV recording (header `t` and any of the nine motion columns), resampled to `dt`;
    /// `max_samples` and `max_gap` (s) bound what is read, as `mca simulate`'s flags do.
    #[staticmethod]
    #[pyo3(signature = (path, dt = 0.01, max_samples = 1_000_000, max_gap = 1.0))]
    fn from_csv(
        path: std::path::PathBuf,
        dt: f64,
        max_samples: usize,
        max_gap: f64,
    ) -> PyResult<Self> {
        let o = read_options(max_samples, max_gap)?;
        Ok(Self::new(
            mca_cueing::Recording::from_csv_path_with(&path, dt, &o).map_err(cueing)?,
        ))
    }

    /// A recording from CSV text (as [`Recording::from_csv`]), named `name`.
    #[staticmethod]
    #[pyo3(signature = (text, dt = 0.01, name = "recording", max_samples = 1_000_000, max_gap = 1.0))]
    fn from_csv_text(
        text: &str,
        dt: f64,
        name: &str,
        max_samples: usize,
        max_gap: f64,
    ) -> PyResult<Self> {
        let o = read_options(max_samples, max_gap)?;
        Ok(Self::new(
            mca_cueing::Recording::from_csv_str_with(text, dt, name, &o).map_err(cueing)?,
        ))
    }

    /// A recording from uniformly sampled arrays (one per motion column, all of one length;
    /// a missing acceleration or rate is zero, a missing attitude "not recorded"), the first
    /// sample at `t0`.
    #[staticmethod]
    #[pyo3(signature = (dt, t0 = 0.0, name = "arrays", **columns))]
    fn from_arrays(
        dt: f64,
        t0: f64,
        name: &str,
        columns: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut cols: [Option<Vec<f64>>; 9] = Default::default();
        if let Some(d) = columns {
            for (k, v) in d.iter() {
                let k: String = k.extract()?;
                let Some(i) = MOTION.iter().position(|c| *c == k) else {
                    return Err(err(format!(
                        "unknown column {k:?}; the motion columns are {}",
                        MOTION.join(", ")
                    )));
                };
                let a: PyReadonlyArray1<'_, f64> = v.extract().map_err(|_| {
                    err(format!(
                        "column {k:?} must be a one-dimensional float array"
                    ))
                })?;
                cols[i] = Some(a.as_slice()?.to_vec());
            }
        }
        let n = cols.iter().flatten().map(Vec::len).next().ok_or_else(|| {
            err("no motion column given (a_x, a_y, a_z, w_roll, w_pitch, w_yaw, phi, theta, psi)")
        })?;
        let mut take = |i: usize| cols[i].take().unwrap_or_else(|| vec![0.0; n]);
        let a = [take(0), take(1), take(2)];
        let w = [take(3), take(4), take(5)];
        let att = [cols[6].take(), cols[7].take(), cols[8].take()];
        Ok(Self::new(
            mca_cueing::Recording::from_columns(name, dt, t0, a, w, att).map_err(cueing)?,
        ))
    }

    /// The recording's name.
    #[getter]
    fn name(&self) -> &str {
        self.motion.name()
    }

    /// The sample time (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.motion.dt()
    }

    fn __len__(&self) -> usize {
        self.motion.len()
    }

    /// The columns as arrays: `t` and the nine motion columns (an attitude that was not
    /// recorded is absent).
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let m = &self.motion;
        d.set_item("t", PyArray1::from_slice(py, m.t()))?;
        for i in 0..3 {
            d.set_item(MOTION[i], PyArray1::from_slice(py, m.a(i)))?;
            d.set_item(MOTION[3 + i], PyArray1::from_slice(py, m.w(i)))?;
            if let Some(a) = m.att(i) {
                d.set_item(MOTION[6 + i], PyArray1::from_slice(py, a))?;
            }
        }
        Ok(d)
    }

    /// The warnings of reading it (e.g. resampling), as `mca simulate` prints them.
    fn warnings(&self) -> Vec<String> {
        self.motion.warnings().to_vec()
    }

    fn __repr__(&self) -> String {
        format!(
            "Recording({:?}, {} samples, dt={})",
            self.motion.name(),
            self.motion.len(),
            self.motion.dt()
        )
    }
}

#[derive(Clone)]
pub(crate) enum Kind {
    Longitudinal(Box<CueingConfig>),
    SixDof(Box<SixDofConfig>),
}

/// A cueing configuration: the longitudinal-only MPC (`CueingConfig`, docs/cueing.md) or the
/// 6-DoF MPC (`SixDofConfig`, one table per channel, docs/six-dof.md).
#[pyclass(frozen, module = "mca._mca")]
pub(crate) struct Config {
    pub(crate) kind: Kind,
}

/// Whether a TOML document is a 6-DoF configuration (`SixDofConfig::is_six_dof_toml`: channel
/// tables, `platform`, `[legs]`, `limits = "…"`).
fn is_six_dof(text: &str) -> PyResult<bool> {
    SixDofConfig::is_six_dof_toml(text).map_err(err)
}

#[pymethods]
impl Config {
    /// A preset by name: `"default"` (`CueingConfig::default()`, what `mca simulate` runs),
    /// `"paper"` (`CueingConfig::paper()`, the study's controller) or `"six-dof"`
    /// (`SixDofConfig::default()`, what `mca simulate --channels all` runs).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let kind = match name {
            "default" => Kind::Longitudinal(Box::default()),
            "paper" => Kind::Longitudinal(Box::new(CueingConfig::paper())),
            "six-dof" => Kind::SixDof(Box::default()),
            other => {
                return Err(err(format!(
                    "no preset {other:?}: the presets are \"default\", \"paper\" and \"six-dof\""
                )));
            }
        };
        Ok(Self { kind })
    }

    /// A configuration from TOML text: a 6-DoF one if every top-level key is a 6-DoF one (the
    /// channel tables `[longitudinal]`, `[lateral]`, `[vertical]`, `[yaw]`, `platform`,
    /// `[legs]`, `limits = "box" | "legs"`), else a longitudinal one; or as `six_dof` says.
    #[staticmethod]
    #[pyo3(signature = (text, six_dof = None))]
    fn from_toml(text: &str, six_dof: Option<bool>) -> PyResult<Self> {
        let six = match six_dof {
            Some(b) => b,
            None => is_six_dof(text)?,
        };
        let kind = if six {
            Kind::SixDof(Box::new(SixDofConfig::from_toml_str(text).map_err(cueing)?))
        } else {
            Kind::Longitudinal(Box::new(CueingConfig::from_toml_str(text).map_err(cueing)?))
        };
        Ok(Self { kind })
    }

    /// A configuration from a TOML file (read bounded, as `mca simulate --config` reads it).
    #[staticmethod]
    #[pyo3(signature = (path, six_dof = None))]
    fn from_file(path: std::path::PathBuf, six_dof: Option<bool>) -> PyResult<Self> {
        let cap = mca_cueing::input::max_input_bytes(mca_cueing::input::MAX_CONFIG_BYTES);
        let text =
            mca_cueing::input::read_bounded_string(&path, "configuration", cap).map_err(cueing)?;
        Self::from_toml(&text, six_dof)
    }

    /// A configuration from a dict of the TOML document's tables and fields (e.g.
    /// `{"np": 300, "nc": 3, "weights": {"f_hat": 2.0}}`; a missing field takes its default).
    #[staticmethod]
    #[pyo3(signature = (fields, six_dof = None))]
    fn from_dict(
        py: Python<'_>,
        fields: &Bound<'_, PyDict>,
        six_dof: Option<bool>,
    ) -> PyResult<Self> {
        let text: String = py
            .import("json")?
            .call_method1("dumps", (fields,))
            .map_err(|e| {
                err(format!(
                    "the dict is not plain data (numbers, strings, lists, dicts): {e}"
                ))
            })?
            .extract()?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(err)?;
        let t: toml::Value = serde_json::from_value(v)
            .map_err(|e| err(format!("the dict is not a TOML document: {e}")))?;
        let text = toml::to_string(&t)
            .map_err(|e| err(format!("the dict is not a TOML document: {e}")))?;
        Self::from_toml(&text, six_dof)
    }

    /// Whether this is a 6-DoF configuration.
    #[getter]
    fn is_six_dof(&self) -> bool {
        matches!(self.kind, Kind::SixDof(_))
    }

    /// The configuration as TOML (every field written out).
    fn to_toml(&self) -> String {
        match &self.kind {
            Kind::Longitudinal(c) => c.to_toml_string(),
            Kind::SixDof(c) => c.to_toml_string(),
        }
    }

    /// Check the configuration (every field in range, horizons, limits certified for the 6-DoF
    /// platform); raises `McaError` naming the first bad field.
    fn validate(&self) -> PyResult<()> {
        match &self.kind {
            Kind::Longitudinal(c) => c.validate().map(drop).map_err(cueing),
            Kind::SixDof(c) => c.validate().map(drop).map_err(cueing),
        }
    }

    fn __repr__(&self) -> String {
        match &self.kind {
            Kind::Longitudinal(c) => format!(
                "Config(longitudinal, Np={}, Nc={}, reference={})",
                c.np,
                c.nc,
                c.reference.as_str()
            ),
            Kind::SixDof(_) => "Config(six-dof)".into(),
        }
    }
}

pub(crate) fn json<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let s = serde_json::to_string(v).map_err(err)?;
    py.import("json")?.call_method1("loads", (s,))
}

/// The trajectory's columns (those of `trajectory.csv`) as arrays; the vectors are moved into
/// the arrays, not copied (a short column — the step times of a run without a solver — padded).
fn trajectory(py: Python<'_>, t: Trajectory) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let n = t.len();
    let f = |v: Vec<f64>| PyArray1::from_vec(py, v);
    let pad = |mut v: Vec<f64>| {
        v.resize(n, 0.0);
        PyArray1::from_vec(py, v)
    };
    let flag = |mut v: Vec<bool>| {
        v.resize(n, false);
        PyArray1::from_vec(py, v)
    };
    let mut it: Vec<u64> = t.iterations.iter().map(|&k| k as u64).collect();
    it.resize(n, 0);
    d.set_item("t", f(t.t))?;
    d.set_item("a_x_cmd", f(t.a_x_cmd))?;
    d.set_item("w_pitch_cmd", f(t.w_pitch_cmd))?;
    d.set_item("f_hat_ref", f(t.f_hat_ref))?;
    d.set_item("w_hat_ref", f(t.w_hat_ref))?;
    d.set_item("f_hat", f(t.f_hat))?;
    d.set_item("w_hat", f(t.w_hat))?;
    d.set_item("x", f(t.x))?;
    d.set_item("v", f(t.v))?;
    d.set_item("theta", f(t.theta))?;
    d.set_item("step_us", pad(t.step_us))?;
    d.set_item("iterations", PyArray1::from_vec(py, it))?;
    d.set_item("infeasible", flag(t.infeasible))?;
    d.set_item("max_slack", pad(t.max_slack))?;
    d.set_item("envelope", flag(t.envelope))?;
    d.set_item("implausible", flag(t.implausible))?;
    Ok(d)
}

fn channel_run<'py>(py: Python<'py>, t: &Trajectory, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("trajectory", trajectory(py, t.clone())?)?;
    d.set_item("metrics", json(py, m)?)?;
    Ok(d)
}

fn rows6<'py>(py: Python<'py>, rows: &[[f64; 6]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    Ok(PyArray1::from_vec(py, flat)
        .reshape([rows.len(), 6])?
        .into_any())
}

fn six_dof_result<'py>(
    py: Python<'py>,
    r: &SixDofRun,
    setup_ms: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("algorithm", &r.algorithm)?;
    let ch = PyDict::new(py);
    for c in Channel::ALL {
        ch.set_item(c.name(), channel_run(py, r.trajectory(c), r.metrics(c))?)?;
    }
    d.set_item("channels", ch)?;
    d.set_item("pose", rows6(py, &r.pose)?)?;
    d.set_item("legs", rows6(py, &r.legs)?)?;
    d.set_item("step_us", PyArray1::from_slice(py, &r.step_us))?;
    d.set_item("leg_violations", r.leg_violations)?;
    d.set_item("leg_speed_violations", r.leg_speed_violations)?;
    d.set_item("leg_acceleration_violations", r.leg_acceleration_violations)?;
    d.set_item("cartesian_violations", r.cartesian_violations)?;
    d.set_item("leg_range", r.leg_range)?;
    d.set_item("leg_rate_peaks", r.leg_rate_peaks)?;
    d.set_item("violations", r.violations())?;
    d.set_item("setup_ms", setup_ms)?;
    Ok(d)
}

/// Run the cueing in closed loop over `recording` (the library's `simulate`; `mca simulate`
/// for a longitudinal configuration, `mca simulate --channels all` for a 6-DoF one). `config` defaults to
/// the `"default"` preset; `algorithm` is `"mpc"` or `"washout"` (the classical washout, in the
/// closed loop of `config`, with `washout` TOML text or the published values). Returns a dict:
/// longitudinal `{"algorithm", "trajectory", "metrics", "setup_ms"}`; 6-DoF `{"algorithm",
/// "channels": {channel: {"trajectory", "metrics"}}, "pose", "legs", …}`.
#[pyfunction]
#[pyo3(signature = (recording, config = None, algorithm = "mpc", washout = None))]
fn simulate<'py>(
    py: Python<'py>,
    recording: &Recording,
    config: Option<&Config>,
    algorithm: &str,
    washout: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = config.map_or(Kind::Longitudinal(Box::default()), |c| c.kind.clone());
    let wcfg = match (algorithm, washout) {
        ("washout", Some(text)) => Some(WashoutConfig::from_toml_str(text).map_err(cueing)?),
        ("washout", None) => Some(WashoutConfig::default()),
        ("mpc", None) => None,
        ("mpc", Some(_)) => return Err(err("washout= is only used with algorithm=\"washout\"")),
        (other, _) => {
            return Err(err(format!(
                "algorithm must be \"mpc\" or \"washout\", got {other:?}"
            )));
        }
    };
    let (run, run_ms) = run_algorithm(py, &kind, recording, wcfg.as_ref())?;
    let d = match run {
        Run::Longitudinal(sim) => {
            let d = PyDict::new(py);
            d.set_item("algorithm", algorithm)?;
            let sim = *sim;
            d.set_item("metrics", json(py, &sim.metrics)?)?;
            d.set_item("setup_ms", sim.setup_ms)?;
            d.set_item("trajectory", trajectory(py, sim.trajectory)?)?;
            d
        }
        Run::SixDof(run, setup_ms) => six_dof_result(py, &run, setup_ms)?,
    };
    // The library's own wall time (validation, set-up and closed loop; not the copy of the
    // recording or the conversion to Python objects): the binding's overhead is measured against it
    // (scripts/py_overhead.py).
    d.set_item("run_ms", run_ms)?;
    Ok(d)
}

/// One closed-loop run of one algorithm.
pub(crate) enum Run {
    /// A longitudinal configuration's run (`mca simulate`).
    Longitudinal(Box<mca_cueing::Simulation>),
    /// A 6-DoF configuration's run (`mca simulate --channels all`) and its set-up time (ms).
    SixDof(Box<SixDofRun>, f64),
}

/// Run the MPC of `kind` (`washout = None`) or the washout of `washout` in the closed loop of
/// `kind` over `recording`, through the library functions `mca simulate` / `simulate --channels all` call;
/// with the wall time (ms) of the library's work alone (validation, set-up, closed loop).
/// Releases the GIL.
pub(crate) fn run_algorithm(
    py: Python<'_>,
    kind: &Kind,
    recording: &Recording,
    washout: Option<&WashoutConfig>,
) -> PyResult<(Run, f64)> {
    match kind {
        Kind::Longitudinal(c) => {
            let scenario = recording.longitudinal()?;
            let (sim, ms) = py
                .detach(|| {
                    let start = std::time::Instant::now();
                    let cfg = c.validate()?;
                    let sim = match washout {
                        None => mca_cueing::simulate(&cfg, scenario),
                        Some(w) => mca_cueing::simulate_washout(&cfg, &w.validate()?, scenario),
                    }?;
                    Ok::<_, CueingError>((sim, start.elapsed().as_secs_f64() * 1e3))
                })
                .map_err(cueing)?;
            Ok((Run::Longitudinal(Box::new(sim)), ms))
        }
        Kind::SixDof(c) => {
            let start = std::time::Instant::now();
            let cfg = c.validate().map_err(cueing)?;
            let scenario = &recording.motion;
            let (run, setup_ms) = py
                .detach(|| -> Result<(SixDofRun, f64), CueingError> {
                    match washout {
                        None => {
                            let mpcs = sixdof::channel_mpcs(&cfg, Some(scenario))?;
                            let setup = start.elapsed().as_secs_f64() * 1e3;
                            let mut algo = cfg.platform(sixdof::mpc_name(&cfg), mpcs)?;
                            Ok((sixdof::run(&mut algo, scenario, &cfg)?, setup))
                        }
                        Some(w) => {
                            let mut algo = sixdof::washout(&cfg, w)?;
                            let setup = start.elapsed().as_secs_f64() * 1e3;
                            Ok((sixdof::run(&mut algo, scenario, &cfg)?, setup))
                        }
                    }
                })
                .map_err(cueing)?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            Ok((Run::SixDof(Box::new(run), setup_ms), ms))
        }
    }
}

/// A hexapod (Stewart platform) geometry.
#[pyclass(frozen, module = "mca._mca")]
struct Hexapod {
    geometry: Geometry,
}

fn pose6(p: PyReadonlyArray1<'_, f64>) -> PyResult<[f64; 6]> {
    let s = p.as_slice()?;
    <[f64; 6]>::try_from(s).map_err(|_| err(format!("a pose has 6 values, got {}", s.len())))
}

#[pymethods]
impl Hexapod {
    /// The workspace's midsize hexapod (docs/hexapod.md), the geometry every leg check uses.
    #[staticmethod]
    fn midsize() -> Self {
        Self {
            geometry: Geometry::midsize(),
        }
    }

    /// The six leg lengths (m) at a pose `[x, y, z, φ, θ, ψ]` (m, rad) in the vehicle's body
    /// axes (x forward, y right, z down; docs/model.md §8); raises `McaError` if a leg is outside
    /// its stroke and `check` is true.
    #[pyo3(signature = (pose, check = true))]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray1<'_, f64>,
        check: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = Pose::from_body_axes(&pose6(pose)?);
        let l = if check {
            self.geometry.inverse_kinematics(&p)
        } else {
            self.geometry.leg_lengths(&p)
        }
        .map_err(err)?;
        Ok(PyArray1::from_slice(py, &l))
    }

    /// The pose `[x, y, z, φ, θ, ψ]` (body axes) of six leg lengths (m), by Newton's method
    /// from `guess` (default neutral).
    #[pyo3(signature = (legs, guess = None))]
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        legs: PyReadonlyArray1<'_, f64>,
        guess: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let l = pose6(legs)?;
        let g = match guess {
            Some(g) => Pose::from_body_axes(&pose6(g)?),
            None => Pose::NEUTRAL,
        };
        let p = self.geometry.forward_kinematics(&l, &g).map_err(err)?;
        Ok(PyArray1::from_slice(py, &p.to_body_axes()))
    }

    /// The leg stroke `(min, max)` (m).
    #[getter]
    fn stroke(&self) -> (f64, f64) {
        let a = self.geometry.actuators();
        (a.min_length, a.max_length)
    }
}

/// The extension module `mca._mca`.
#[pymodule]
fn _mca(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("McaError", m.py().get_type::<McaError>())?;
    m.add_class::<Recording>()?;
    m.add_class::<Config>()?;
    m.add_class::<Hexapod>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add_function(wrap_pyfunction!(omct::omct, m)?)?;
    m.add_class::<tuning::FidelityProblem>()?;
    m.add_class::<tuning::HorizonProblem>()?;
    Ok(())
}
