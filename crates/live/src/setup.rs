//! What `mca live` and `mca bench-live` set up before the loop runs, from their options: the
//! platform's [`Destination`] and its sink, the sender filter (`--from`), the output encoding
//! ([`output_format`]), the loop's [`RunOptions`] ([`run_options`]) and the controller of a
//! configuration file ([`read_config`], [`choose`], [`Built`], [`ControllerSpec`]).
//!
//! Every check names the option it refuses, in the words the command prints.
//!
//! ```
//! use mca_live::setup::{DEFAULT_BAUD, Destination};
//!
//! let d: Destination = "serial:/dev/ttyUSB0".parse()?;
//! assert_eq!(d, Destination::Serial { path: "/dev/ttyUSB0".into(), baud: DEFAULT_BAUD });
//! assert_eq!(d.to_string(), "serial port /dev/ttyUSB0 at 115200 baud");
//! assert!("serial:/dev/ttyUSB0@0".parse::<Destination>().is_err());
//! # Ok::<(), mca_live::LiveError>(())
//! ```

use crate::controller::ChannelAlgorithm;
use crate::error::LiveError;
use crate::rt::{LoopMode, RunOptions, SenderFilter};
use crate::serial::{SerialSink, check_capacity};
use crate::sink::{CobsPose, OutputFormat, OutputKind, Sink, Template, TextScale, UdpSink};
use crate::{ChannelSet, Controller};
use mca_cueing::sixdof::{SixDofConfig, ValidatedSixDof};
use mca_cueing::{
    AlgorithmKind, Channel, CueingConfig, CueingError, MpcCueing, ReferenceMode, SolverKind,
    ValidatedConfig, Washout, WashoutConfig,
};
use mca_hexapod::Geometry;
use std::net::SocketAddr;
use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

/// The default text template (`--output text`).
pub const DEFAULT_TEMPLATE: &str = "A{l1}B{l2}C{l3}D{l4}E{l5}F{l6}\\n";

/// Baud rate of `--to serial:PATH` without `@BAUD`.
pub const DEFAULT_BAUD: u32 = 115_200;

fn arguments(reason: String) -> LiveError {
    LiveError::Arguments { reason }
}

/// `--to`: the platform controller's UDP address or serial port.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Destination {
    /// One datagram per step.
    Udp(SocketAddr),
    /// One frame per step on a serial port.
    Serial {
        /// The device, e.g. `/dev/ttyUSB0` or `COM3`.
        path: String,
        /// Its baud rate (8N1).
        baud: u32,
    },
}

impl std::fmt::Display for Destination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Destination::Udp(a) => write!(f, "{a}"),
            Destination::Serial { path, baud } => write!(f, "serial port {path} at {baud} baud"),
        }
    }
}

impl FromStr for Destination {
    type Err = LiveError;

    /// `IP:PORT` (UDP) or `serial:PATH[@BAUD]` (a baud rate above 0; default
    /// [`DEFAULT_BAUD`]).
    fn from_str(s: &str) -> Result<Self, LiveError> {
        let Some(rest) = s.strip_prefix("serial:") else {
            return s.parse::<SocketAddr>().map(Destination::Udp).map_err(|_| {
                arguments(format!(
                    "`{s}` is neither IP:PORT (UDP) nor serial:PATH[@BAUD] (e.g. \
                     serial:/dev/ttyUSB0@115200)"
                ))
            });
        };
        let (path, baud) = match rest.rsplit_once('@') {
            Some((p, b)) => (
                p,
                b.parse::<u32>().ok().filter(|&b| b > 0).ok_or_else(|| {
                    arguments(format!("`{b}` in `{s}` is not a baud rate (e.g. 115200)"))
                })?,
            ),
            None => (rest, DEFAULT_BAUD),
        };
        if path.is_empty() {
            return Err(arguments(format!(
                "`{s}` names no serial port: serial:/dev/ttyUSB0@115200"
            )));
        }
        Ok(Destination::Serial {
            path: path.to_string(),
            baud,
        })
    }
}

impl Destination {
    /// The sink for `format` at the loop's `dt`: a UDP sink, or a serial sink whose link's
    /// capacity is checked first (refused as `--to`) and whose write is given one step.
    ///
    /// # Errors
    /// A rate the baud rate cannot carry; a socket or port that does not open.
    pub fn open(&self, format: OutputFormat, dt: f64) -> Result<Box<dyn Sink>, LiveError> {
        Ok(match self {
            Destination::Udp(a) => Box::new(UdpSink::new(*a, format)?),
            Destination::Serial { path, baud } => {
                check_capacity(&format, *baud, 1.0 / dt).map_err(|e| LiveError::Option {
                    option: "--to",
                    source: Box::new(e),
                })?;
                Box::new(SerialSink::open(
                    path,
                    *baud,
                    format,
                    Duration::from_secs_f64(dt),
                )?)
            }
        })
    }
}

impl FromStr for SenderFilter {
    type Err = LiveError;

    /// `--from`: an IP (any port) or IP:PORT.
    fn from_str(s: &str) -> Result<Self, LiveError> {
        if let Ok(a) = s.parse::<SocketAddr>() {
            return Ok(SenderFilter::Only(a.ip(), Some(a.port())));
        }
        s.parse::<std::net::IpAddr>()
            .map(|ip| SenderFilter::Only(ip, None))
            .map_err(|_| arguments(format!("`{s}` is neither an IP address nor IP:PORT")))
    }
}

/// The encoding of `--output kind` (`--template` for text, default [`DEFAULT_TEMPLATE`];
/// `--range LO:HI` for text and COBS), the text values scaled by `scale`.
///
/// # Errors
/// A template given with another output; a range or template that does not parse.
pub fn output_format(
    kind: OutputKind,
    template: Option<&str>,
    range: &str,
    scale: TextScale,
) -> Result<OutputFormat, LiveError> {
    if template.is_some() && kind != OutputKind::Text {
        return Err(arguments(
            "--template is only used with --output text".into(),
        ));
    }
    let refused = |option: &'static str| {
        move |e: crate::sink::TemplateError| LiveError::Option {
            option,
            source: Box::new(e),
        }
    };
    Ok(match kind {
        OutputKind::Pose => OutputFormat::Pose,
        OutputKind::Legs => OutputFormat::Legs,
        OutputKind::Text => {
            let r = crate::sink::parse_range(range, None).map_err(refused("--range"))?;
            let t = Template::parse(template.unwrap_or(DEFAULT_TEMPLATE), r)
                .map_err(refused("--template"))?;
            OutputFormat::Text(t, scale)
        }
        OutputKind::Cobs => {
            let r = crate::sink::parse_range(range, None).map_err(refused("--range"))?;
            let cobs = CobsPose::new(r, scale).map_err(|e| LiveError::Option {
                option: "--range",
                source: Box::new(e),
            })?;
            OutputFormat::Cobs(cobs)
        }
    })
}

/// The loop's options: `--duration` (finite, above 0), `--status-interval` (s, ≥ 0) and
/// `--late-ms` (ms, ≥ 0, kept in seconds).
///
/// # Errors
/// A value out of its range, naming the option.
pub fn run_options(
    mode: LoopMode,
    duration: Option<f64>,
    once: bool,
    status_interval: f64,
    late_ms: f64,
) -> Result<RunOptions, LiveError> {
    if let Some(d) = duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(arguments(format!(
                "--duration must be finite and > 0 s, got {}",
                mca_cueing::error::num(d)
            )));
        }
    }
    if !(status_interval.is_finite() && status_interval >= 0.0) {
        return Err(arguments("--status-interval must be ≥ 0 s".into()));
    }
    if !(late_ms.is_finite() && late_ms >= 0.0) {
        return Err(arguments("--late-ms must be ≥ 0".into()));
    }
    Ok(RunOptions {
        mode,
        duration,
        once,
        status_every: status_interval,
        late_after: late_ms * 1e-3,
    })
}

/// What kind of configuration the file `p` (`--config`) holds: a 6-DoF one (`Ok(Some)`), a
/// longitudinal one (`Ok(None)`), or neither: the error of the reader of the kind it looks
/// like (a file with a channel table is a 6-DoF configuration with a mistake).
///
/// # Errors
/// [`LiveError::Config`] naming the file and the reading.
pub fn read_config(p: &Path) -> Result<Option<SixDofConfig>, LiveError> {
    let six = match SixDofConfig::from_toml_path(p) {
        Ok(c) => return Ok(Some(c)),
        Err(e) => e,
    };
    match CueingConfig::from_toml_path(p) {
        Ok(_) => Ok(None),
        // A channel table is an unknown field of the longitudinal format: the file is a 6-DoF
        // configuration, and the 6-DoF reader's error is the one that names its mistake.
        Err(CueingError::ConfigParse(m))
            if Channel::ALL
                .iter()
                .any(|c| m.contains(&format!("unknown field `{}`", c.name()))) =>
        {
            Err(LiveError::Config {
                context: format!("--config {}", p.display()),
                source: six,
            })
        }
        Err(e) => Err(LiveError::Config {
            context: format!(
                "--config {} (read as a longitudinal configuration: it has no [longitudinal], \
                 [lateral], [vertical] or [yaw] table)",
                p.display()
            ),
            source: e,
        }),
    }
}

/// The controller `mca live` builds: the 6-DoF one of a configuration (or of the default), or
/// the longitudinal channel alone.
#[derive(Debug)]
pub enum Chosen {
    /// Every channel, of this 6-DoF configuration (`None`: the default one).
    Six(Option<Box<SixDofConfig>>),
    /// The longitudinal channel alone, of the longitudinal `--config` (or the default).
    Longitudinal,
}

/// The controller of `--config` (read with [`read_config`]) and `--channels`: what the file is
/// decides, a `--channels` that contradicts it is refused, and a longitudinal file without
/// `--channels` is said through `note`.
///
/// # Errors
/// The file's; `--channels` against the kind of file.
pub fn choose(
    config: Option<&Path>,
    channels: Option<ChannelSet>,
    note: &mut dyn FnMut(String),
) -> Result<Chosen, LiveError> {
    let Some(p) = config else {
        return Ok(match channels {
            Some(ChannelSet::Longitudinal) => Chosen::Longitudinal,
            _ => Chosen::Six(None),
        });
    };
    match (read_config(p)?, channels) {
        (Some(_), Some(ChannelSet::Longitudinal)) => Err(arguments(format!(
            "--channels longitudinal needs a longitudinal --config (mca simulate's format); \
             {} is a 6-DoF configuration",
            p.display()
        ))),
        (None, Some(ChannelSet::Six)) => Err(arguments(format!(
            "--channels six needs a 6-DoF --config ([longitudinal], [lateral], [vertical], \
             [yaw] tables, mca simulate --channels all --write-config); {} is a longitudinal one",
            p.display()
        ))),
        (Some(c), _) => Ok(Chosen::Six(Some(Box::new(c)))),
        (None, _) => {
            if channels.is_none() {
                note(format!(
                    "note: --config {} is a longitudinal configuration: cueing surge and pitch \
                     alone (the other axes stay at neutral)",
                    p.display()
                ));
            }
            Ok(Chosen::Longitudinal)
        }
    }
}

/// The options that override every channel's configuration: `--np`, `--nc`, `--solver`,
/// `--reference` (`None`: the configuration's).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Overrides {
    /// Prediction horizon Np.
    pub np: Option<usize>,
    /// Control horizon Nc.
    pub nc: Option<usize>,
    /// QP backend.
    pub solver: Option<SolverKind>,
    /// Reference over the prediction horizon.
    pub reference: Option<ReferenceMode>,
}

impl Overrides {
    /// Set the overrides on the `c` channel's configuration `ch`; a reference mode turns off
    /// what it does not define, said through `note`. The horizons are not checked here (the
    /// configuration's `validate` does, or the caller against the flags).
    pub fn apply(&self, ch: &mut CueingConfig, c: Channel, note: &mut dyn FnMut(String)) {
        if let Some(np) = self.np {
            ch.np = np;
        }
        if let Some(nc) = self.nc {
            ch.nc = nc;
        }
        if let Some(s) = self.solver {
            ch.solver = s;
        }
        if let Some(r) = self.reference {
            let (with, off) = ch.clone().with_reference(r);
            if !off.is_empty() {
                note(format!(
                    "note: --reference {} on the {c} channel: {} turned off (not defined for \
                     this reference mode)",
                    with.reference.as_str(),
                    off.join(", ")
                ));
            }
            *ch = with;
        }
    }
}

/// A live controller, ready for a [`crate::Core`], with what the commands around it need.
#[derive(Debug)]
pub struct Built {
    /// The controller.
    pub controller: Controller,
    /// The text form's pose ranges (`±` per axis, order x, y, z, roll, pitch, yaw).
    pub scale: TextScale,
    /// The channels it cues: six, or the longitudinal one alone (a longitudinal configuration).
    pub channels: ChannelSet,
    /// Its sample time (s).
    pub dt: f64,
    /// The hexapod the legs are checked on (a 6-DoF configuration's `platform`).
    pub geometry: Geometry,
}

impl Built {
    /// The 6-DoF controller of `cfg`: the channel MPCs, or with `washout` the washout on every
    /// channel.
    ///
    /// # Errors
    /// The controller's ([`Controller::mpc`], [`Controller::washout`]).
    pub fn six(cfg: &ValidatedSixDof, washout: Option<&WashoutConfig>) -> Result<Self, LiveError> {
        let controller = match washout {
            None => Controller::mpc(cfg)?,
            Some(w) => Controller::washout(cfg, w)?,
        };
        Ok(Self {
            controller,
            scale: TextScale::of_box(cfg.half_widths(), cfg.geometry()),
            channels: ChannelSet::Six,
            dt: cfg.dt(),
            geometry: cfg.geometry().clone(),
        })
    }

    /// The longitudinal channel alone of `cfg` on the midsize hexapod: its MPC, or with
    /// `washout` the washout (validated, at `cfg`'s sample time and limits).
    ///
    /// # Errors
    /// The washout's validation; the controller's ([`Controller::longitudinal`]).
    pub fn longitudinal(
        cfg: &ValidatedConfig,
        washout: Option<&WashoutConfig>,
    ) -> Result<Self, LiveError> {
        let geometry = Geometry::midsize();
        let algo: ChannelAlgorithm = match washout {
            None => Box::new(MpcCueing::new(cfg)?),
            Some(w) => Box::new(Washout::new(&w.validate()?, cfg.dt())?.with_limits(cfg.limits())),
        };
        Ok(Self {
            controller: Controller::longitudinal(cfg, algo, &geometry)?,
            scale: TextScale::new(cfg.limits(), &geometry),
            channels: ChannelSet::Longitudinal,
            dt: cfg.dt(),
            geometry,
        })
    }
}

/// What builds the controller of `mca live` and `mca bench-live`: `--config`, `--channels`,
/// the overrides of every channel, `--algorithm` and `--washout-config`.
#[derive(Clone, Copy, Debug)]
pub struct ControllerSpec<'a> {
    /// `--config` (`None`: the default 6-DoF configuration, or the longitudinal default).
    pub config: Option<&'a Path>,
    /// `--channels` (`None`: what `config` is).
    pub channels: Option<ChannelSet>,
    /// `--np`, `--nc`, `--solver`, `--reference`.
    pub overrides: Overrides,
    /// `--algorithm`.
    pub algorithm: AlgorithmKind,
    /// `--washout-config` (with [`AlgorithmKind::Washout`] only; `None`: the default washout).
    pub washout_config: Option<&'a Path>,
}

impl ControllerSpec<'_> {
    /// The controller: the 6-DoF one ([`ControllerSpec::six_config`]), or the longitudinal
    /// channel alone (a longitudinal `--config` or `--channels longitudinal`; built with
    /// [`mca_cueing::config::build_config`]); notes on the configuration through `note`.
    ///
    /// # Errors
    /// A `--washout-config` without the washout; the configuration's ([`choose`], the horizon
    /// flags, validation) and the controller's.
    pub fn build(&self, note: &mut dyn FnMut(String)) -> Result<Built, LiveError> {
        if self.washout_config.is_some() && self.algorithm != AlgorithmKind::Washout {
            return Err(arguments(
                "--washout-config is only used with --algorithm washout".into(),
            ));
        }
        let chosen = choose(self.config, self.channels, note)?;
        // The washout of --algorithm washout (`None`: the MPC), read once the configuration is.
        let washout = || -> Result<Option<WashoutConfig>, LiveError> {
            Ok(match (self.algorithm, self.washout_config) {
                (AlgorithmKind::Mpc, _) => None,
                (AlgorithmKind::Washout, Some(p)) => Some(WashoutConfig::from_toml_path(p)?),
                (AlgorithmKind::Washout, None) => Some(WashoutConfig::default()),
            })
        };
        match chosen {
            Chosen::Six(six) => {
                let cfg = self.six_config(six.map(|c| *c), note)?;
                Built::six(&cfg, washout()?.as_ref())
            }
            Chosen::Longitudinal => {
                let o = &self.overrides;
                let build = mca_cueing::config::build_config;
                let cfg = build(self.config, (o.np, o.nc), o.solver, o.reference, note)?;
                Built::longitudinal(&cfg, washout()?.as_ref())
            }
        }
    }

    /// The 6-DoF configuration `six` (`None`: the default) with the overrides on every
    /// channel (each channel's horizons checked against `--np`/`--nc` first), validated;
    /// notes through `note`.
    ///
    /// # Errors
    /// [`CueingError::HorizonFlags`] naming the channel and the file; the validation's, as
    /// [`LiveError::Config`] naming the configuration.
    pub fn six_config(
        &self,
        six: Option<SixDofConfig>,
        note: &mut dyn FnMut(String),
    ) -> Result<ValidatedSixDof, LiveError> {
        let what = self
            .config
            .map_or("the default 6-DoF configuration".to_string(), |p| {
                format!("--config {}", p.display())
            });
        let o = &self.overrides;
        let mut cfg = six.unwrap_or_default();
        for c in Channel::ALL {
            let ch = cfg.get(c);
            let of = format!("the {c} channel of {what}");
            mca_cueing::config::check_horizon_flags(o.np, o.nc, (ch.np, ch.nc), &of)?;
            o.apply(cfg.get_mut(c), c, note);
        }
        cfg.validate().map_err(|source| LiveError::Config {
            context: what,
            source,
        })
    }
}
