//! `mca.omct`: the Objective Motion Cueing Test (`mca_tuning::omct`, `mca omct`).

use crate::{Config, Kind, cueing, err, json};
use mca_cueing::config::ValidatedConfig;
use mca_cueing::sixdof::SixDofConfig;
use mca_cueing::{Channel, CueingConfig, WashoutConfig};
use mca_tuning::omct::{Omct, OmctReport, OmctSettings};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The OMCT ([omct.md](../../docs/omct.md)) of the MPC of `config` (`algorithm="mpc"`) or of the
/// washout of `washout` (TOML text; `None` for the published values; `algorithm="washout"`)
/// on `channels` (default all four), as `mca omct`: one run per input axis and frequency
/// (`frequencies` in rad/s, default the twelve OMCT frequencies) through each channel's closed
/// loop. The longitudinal channel is the longitudinal `config` (default the `"default"` preset)
/// and the others the 6-DoF defaults, as `mca omct --config`; a 6-DoF `config` gives every
/// channel its own table. `amplitudes` sets the inputs' amplitudes by `mca omct`'s names
/// (`{"surge": 0.5, "pitch": 0.002, "sway": …, "roll": …, "heave": …, "yaw": …}`).
///
/// Returns the report as a dict (`mca_tuning::omct::OmctReport`: `"algorithm"`, `"settings"`,
/// `"dt"`, `"points"` — per test and frequency the gain, phase (°), distortion, settling and
/// the complex response — and `"runs"`, each run's limit activity and safety counts). Releases
/// the GIL.
#[pyfunction]
#[pyo3(signature = (config = None, algorithm = "mpc", washout = None, channels = None,
    frequencies = None, amplitudes = None))]
pub(crate) fn omct<'py>(
    py: Python<'py>,
    config: Option<&Config>,
    algorithm: &str,
    washout: Option<&str>,
    channels: Option<Vec<String>>,
    frequencies: Option<Vec<f64>>,
    amplitudes: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let wcfg = match (algorithm, washout) {
        ("washout", w) => Some(match w {
            Some(text) => WashoutConfig::from_toml_str(text).map_err(cueing)?,
            None => WashoutConfig::default(),
        }),
        ("mpc", None) => None,
        ("mpc", Some(_)) => return Err(err("washout= is only used with algorithm=\"washout\"")),
        (other, _) => {
            return Err(err(format!(
                "algorithm must be \"mpc\" or \"washout\", got {other:?}"
            )));
        }
    };
    let chans = channels_of(channels)?;
    let (long, six) = match config.map(|c| &c.kind) {
        None => (CueingConfig::default(), SixDofConfig::default()),
        Some(Kind::Longitudinal(c)) => ((**c).clone(), SixDofConfig::default()),
        Some(Kind::SixDof(s)) => (s.get(Channel::Longitudinal).clone(), (**s).clone()),
    };
    let six_valid = chans
        .iter()
        .any(|&c| c != Channel::Longitudinal)
        .then(|| six.validate())
        .transpose()
        .map_err(cueing)?;
    let loops: Vec<ValidatedConfig> = chans
        .iter()
        .map(|&c| match (c, &six_valid) {
            (Channel::Longitudinal, _) => long.validate().map_err(cueing),
            (c, Some(v)) => Ok(v.channel(c).clone()),
            (_, None) => Err(err(
                "internal: no 6-DoF configuration for a lateral channel",
            )),
        })
        .collect::<PyResult<_>>()?;
    let settings = settings_of(frequencies, amplitudes)?;
    let washout = wcfg.map(|w| w.validate()).transpose().map_err(cueing)?;
    let report = py
        .detach(|| -> Result<OmctReport, mca_tuning::TuningError> {
            let reports = loops
                .iter()
                .map(|l| {
                    let o = Omct::new(l, settings.clone())?;
                    match &washout {
                        None => o.measure_mpc(l, || {}),
                        Some(w) => o.measure_washout(w, || {}),
                    }
                })
                .collect::<Result<Vec<_>, _>>()?;
            OmctReport::merge(reports)
        })
        .map_err(err)?;
    json(py, &report)
}

/// The channels named (default: all), each once, in channel order.
fn channels_of(channels: Option<Vec<String>>) -> PyResult<Vec<Channel>> {
    let mut chans: Vec<Channel> = Vec::new();
    for name in channels.unwrap_or_else(|| Channel::ALL.iter().map(|c| c.name().into()).collect()) {
        let c = Channel::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| {
                err(format!(
                    "channel {name:?}: the channels are longitudinal, lateral, vertical, yaw"
                ))
            })?;
        if chans.contains(&c) {
            return Err(err(format!("channel {name:?} is given twice")));
        }
        chans.push(c);
    }
    if chans.is_empty() {
        return Err(err("no channel to test"));
    }
    chans.sort();
    Ok(chans)
}

/// The OMCT settings with the given frequencies and per-input amplitudes (the defaults
/// otherwise).
fn settings_of(
    frequencies: Option<Vec<f64>>,
    amplitudes: Option<&Bound<'_, PyDict>>,
) -> PyResult<OmctSettings> {
    let mut settings = OmctSettings::default();
    if let Some(f) = frequencies {
        settings.frequencies = f;
    }
    if let Some(a) = amplitudes {
        for (k, v) in a.iter() {
            let name: String = k.extract()?;
            let v: f64 = v.extract()?;
            *match name.as_str() {
                "surge" => &mut settings.surge_amplitude,
                "pitch" => &mut settings.pitch_amplitude,
                "sway" => &mut settings.sway_amplitude,
                "roll" => &mut settings.roll_amplitude,
                "heave" => &mut settings.heave_amplitude,
                "yaw" => &mut settings.yaw_amplitude,
                other => {
                    return Err(err(format!(
                        "amplitudes: no input {other:?}; the inputs are surge, pitch, sway, roll, heave, yaw"
                    )));
                }
            } = v;
        }
    }
    Ok(settings)
}
