//! The plan of `mca omct`: which algorithm is measured on which channel with which validated
//! configuration ([`OmctLine`], one line of the Bode sheets per algorithm), how each line is
//! measured on the OMCTs of the channels tested ([`OmctLine::measure`]) and what the whole
//! measurement costs ([`estimate`]).
//!
//! * With the certified box every channel is its own closed loop: an MPC line holds one
//!   validated configuration per channel tested ([`OmctSubject::Mpc`]), the washout one
//!   washout configuration used on every channel ([`OmctSubject::Washout`]).
//! * With `limits = "legs"` the channels are one coupled QP, measured on the whole platform
//!   ([`crate::omct_six`]): the legs MPC ([`OmctSubject::LegsMpc`]) beside the box MPC of the
//!   shipped box default at the same horizons and solver ([`legs_box_default`],
//!   [`OmctLine::legs`]), and the 6-DoF washout on that platform ([`OmctSubject::LegsWashout`]).
//!
//! [`OmctConfigs`] holds what `--config` configures (a longitudinal configuration for the
//! longitudinal channel, or a 6-DoF one for every channel) and gives the validated closed loops
//! of the channels tested ([`channels`]), the MPC lines of the references asked for, and the
//! OMCTs of those loops ([`omcts`]).

use crate::cost::{self, Estimate};
use crate::error::{OmctProblem, TuningError};
use crate::omct::{Axis, Omct, OmctReport, OmctSettings, invalid};
use mca_cueing::sixdof::{LimitsMode, SixDofConfig, ValidatedSixDof};
use mca_cueing::{
    Channel, CueingConfig, CueingError, ReferenceMode, SolverKind, ValidatedConfig,
    ValidatedWashout,
};
use std::path::{Path, PathBuf};

/// Which algorithms `mca omct` measures (`--algorithm`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum OmctAlgorithms {
    /// The MPC-based MCA (once per `--reference`).
    Mpc,
    /// The classical washout filter.
    Washout,
    /// Both (default).
    Both,
}

impl OmctAlgorithms {
    /// The MPC is measured.
    pub fn mpc(self) -> bool {
        self != Self::Washout
    }

    /// The washout is measured.
    pub fn washout(self) -> bool {
        self != Self::Mpc
    }

    /// Refuse the flags of an algorithm not measured: references without the MPC, a washout
    /// configuration without the washout.
    ///
    /// # Errors
    /// [`OmctProblem::ReferenceWithoutMpc`], [`OmctProblem::WashoutConfigWithoutWashout`] (as
    /// [`TuningError::OmctPlan`]).
    pub fn check(self, references: usize, washout_config: bool) -> Result<(), TuningError> {
        if !self.mpc() && references > 0 {
            return Err(TuningError::OmctPlan(OmctProblem::ReferenceWithoutMpc));
        }
        if !self.washout() && washout_config {
            return Err(TuningError::OmctPlan(
                OmctProblem::WashoutConfigWithoutWashout,
            ));
        }
        Ok(())
    }
}

/// What a line of the OMCT measures.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum OmctSubject {
    /// The MPC: one validated configuration per channel tested, in the order of the OMCTs.
    Mpc(Vec<ValidatedConfig>),
    /// The classical washout, on every channel tested.
    Washout(ValidatedWashout),
    /// The 6-DoF MPC of a `limits = "legs"` configuration (one coupled QP, the leg-space
    /// envelope), measured on the whole platform; its channel configurations in the order of
    /// the OMCTs.
    LegsMpc(ValidatedSixDof, Vec<ValidatedConfig>),
    /// The 6-DoF washout on that platform (under the leg-space envelope).
    LegsWashout(ValidatedSixDof, ValidatedWashout),
}

/// One measured algorithm: its label (the legend of the Bode sheets, the `algorithm` of
/// `omct.csv` and `omct.json`) and what it measures.
#[derive(Clone, Debug)]
pub struct OmctLine {
    /// `mpc 570x18 (vehicle)`, `washout`, `mpc6 legs 300x3 (constant)`, …
    pub label: String,
    /// The algorithm and its configurations.
    pub subject: OmctSubject,
}

impl OmctLine {
    /// The MPC of `cfgs` (one per channel tested), labelled by the first channel's horizons and
    /// reference: `mpc NPxNC (reference)`.
    ///
    /// # Errors
    /// [`TuningError::InvalidOmctSetting`] if `cfgs` is empty (no channel tested).
    pub fn mpc(cfgs: Vec<ValidatedConfig>) -> Result<Self, TuningError> {
        let Some(first) = cfgs.first() else {
            return Err(invalid("channels", "none", "at least one channel to test"));
        };
        Ok(Self {
            label: format!(
                "mpc {}x{} ({})",
                first.np(),
                first.nc(),
                first.reference().as_str()
            ),
            subject: OmctSubject::Mpc(cfgs),
        })
    }

    /// The washout `w`: on every channel's own loop (`washout`), or on the legs platform
    /// `legs` (`washout6 legs`).
    pub fn washout(w: ValidatedWashout, legs: Option<ValidatedSixDof>) -> Self {
        match legs {
            Some(six) => Self {
                label: "washout6 legs".into(),
                subject: OmctSubject::LegsWashout(six, w),
            },
            None => Self {
                label: "washout".into(),
                subject: OmctSubject::Washout(w),
            },
        }
    }

    /// The two MPC lines of a `limits = "legs"` configuration `six`: its 6-DoF MPC on the
    /// whole platform (`mpc6 legs NPxNC (reference)`), and beside it the box MPC `boxed`
    /// (`mpc box NPxNC (reference)`, each channel its own closed loop); their channel
    /// configurations those of `channels`, in that order. `NPxNC` are the longitudinal
    /// channel's horizons of `six`.
    pub fn legs(six: &ValidatedSixDof, boxed: &ValidatedSixDof, channels: &[Channel]) -> [Self; 2] {
        let l = six.channel(Channel::Longitudinal);
        let (np, nc) = (l.np(), l.nc());
        let of = |v: &ValidatedSixDof| -> Vec<ValidatedConfig> {
            channels.iter().map(|&c| v.channel(c).clone()).collect()
        };
        [
            Self {
                label: format!("mpc6 legs {np}x{nc} ({})", l.reference().as_str()),
                subject: OmctSubject::LegsMpc(six.clone(), of(six)),
            },
            Self {
                label: format!(
                    "mpc box {np}x{nc} ({})",
                    boxed.channel(Channel::Longitudinal).reference().as_str()
                ),
                subject: OmctSubject::Mpc(of(boxed)),
            },
        ]
    }

    /// The MPC configurations of the channels (`None` for a washout line).
    pub fn mpc_configs(&self) -> Option<&[ValidatedConfig]> {
        match &self.subject {
            OmctSubject::Mpc(c) | OmctSubject::LegsMpc(_, c) => Some(c.as_slice()),
            OmctSubject::Washout(_) | OmctSubject::LegsWashout(..) => None,
        }
    }

    /// Measure this line on every OMCT of `omcts` (one per channel tested, in the order of the
    /// line's configurations) and merge the channels' reports ([`OmctReport::merge`]), calling
    /// `on_run` as each run starts.
    ///
    /// # Errors
    /// [`TuningError::InvalidOmctSetting`] if an MPC line has fewer configurations than
    /// `omcts`; the measurements' errors ([`Omct::measure_mpc`], …) and the merge's.
    pub fn measure(
        &self,
        omcts: &[Omct],
        on_run: impl Fn() + Sync,
    ) -> Result<OmctReport, TuningError> {
        let per_channel = omcts
            .iter()
            .enumerate()
            .map(|(i, o)| match &self.subject {
                OmctSubject::Mpc(cfgs) => match cfgs.get(i) {
                    Some(cfg) => o.measure_mpc(cfg, &on_run),
                    None => Err(invalid(
                        "channels",
                        cfgs.len(),
                        &format!("a configuration for each of the {} OMCTs", omcts.len()),
                    )),
                },
                OmctSubject::Washout(w) => o.measure_washout(w, &on_run),
                OmctSubject::LegsMpc(six, _) => o.measure_six_dof_mpc(six, &on_run),
                OmctSubject::LegsWashout(six, w) => o.measure_six_dof_washout(six, w, &on_run),
            })
            .collect::<Result<Vec<_>, _>>()?;
        OmctReport::merge(per_channel)
    }
}

/// The box MPC measured beside a `limits = "legs"` configuration `six`: the shipped box default
/// of the same platform ([`SixDofConfig::for_platform`] with [`LimitsMode::Box`]) with the
/// horizons `(np, nc)` and every channel's solver of `six` (to be validated).
pub fn legs_box_default(six: &SixDofConfig, (np, nc): (usize, usize)) -> SixDofConfig {
    let mut boxed = SixDofConfig::for_platform(six.platform, LimitsMode::Box).with_horizons(np, nc);
    for c in Channel::ALL {
        boxed.get_mut(c).solver = six.get(c).solver;
    }
    boxed
}

/// Time of the MPC's limit check per analysed step, per entry of its `m × n` constraint matrix
/// (s): the QP data filled and `A·ΔU` (measured: 34 µs per step at 570×18 with the tilt split,
/// `m·n = 127 008`).
pub const CHECK_SECONDS_PER_MN: f64 = 0.3e-9;

/// How much a coupled legs-mode step costs against the sum of its four channel MPC steps
/// (the coupled step measured ~10× the four channel steps' sum, docs/six-dof.md §3b, 300×3 on
/// the lap: ~100 µs against ~10 µs).
pub const LEGS_COST_FACTOR: f64 = 10.0;

/// What the runs of an OMCT cost, summed run by run.
#[derive(Default)]
struct Tally {
    /// Time on one thread (s).
    seconds: f64,
    /// The largest controller's bytes.
    bytes: f64,
    /// The longest run's samples.
    samples: usize,
    /// Controller steps.
    steps: f64,
}

impl Tally {
    /// Add one run of `line` on the OMCT `omct` (the `i`-th channel tested) at `omega`.
    fn add(&mut self, line: &OmctLine, i: usize, omct: &Omct, omega: f64) {
        let plan = omct.plan(omega);
        let n = plan.samples();
        match &line.subject {
            OmctSubject::Mpc(cfgs) => {
                let Some(cfg) = cfgs.get(i) else {
                    return;
                };
                let preview = cfg.reference() == ReferenceMode::Preview;
                let n = n + if preview { cfg.np() } else { 0 };
                let (s, b) = cost::mpc_run(cfg, n);
                let (nv, m) = cost::Shape::of(cfg).dims();
                // The check fills the step's QP data again: for the preview reference that
                // costs about another generic-path step.
                let per_mn = CHECK_SECONDS_PER_MN
                    + if preview {
                        cost::PREVIEW_SECONDS_PER_MN
                    } else {
                        0.0
                    };
                self.seconds += s + plan.analysis as f64 * per_mn * (nv * m);
                self.steps += n as f64;
                self.bytes = self.bytes.max(b);
                self.samples = self.samples.max(n);
            }
            OmctSubject::Washout(_) => {
                self.seconds += cost::washout_run(n);
                self.samples = self.samples.max(n);
            }
            OmctSubject::LegsMpc(six, _) => {
                for c in Channel::ALL {
                    let (s, b) = cost::mpc_run(six.channel(c), n);
                    self.seconds += LEGS_COST_FACTOR * s;
                    self.bytes = self.bytes.max(b);
                }
                self.steps += n as f64;
                self.samples = self.samples.max(n);
            }
            OmctSubject::LegsWashout(..) => {
                self.seconds += 4.0 * cost::washout_run(n);
                self.samples = self.samples.max(n);
            }
        }
    }
}

/// Time and memory of the OMCT of `lines` on `omcts` over `threads` worker threads: every run
/// (settling, analysis, a preview MPC's lookahead) of every algorithm on every axis of the
/// channels tested; for the MPC also a controller set-up per run and the limit check of each
/// analysed step ([`CHECK_SECONDS_PER_MN`]).
pub fn estimate(omcts: &[Omct], lines: &[OmctLine], threads: usize) -> Estimate {
    let threads = threads as f64;
    let mut t = Tally::default();
    let mut runs = 0usize;
    for line in lines {
        for (i, omct) in omcts.iter().enumerate() {
            for (_axis, &w) in omct
                .axes()
                .flat_map(|x| omct.settings().frequencies.iter().map(move |w| (x, w)))
            {
                runs += 1;
                t.add(line, i, omct, w);
            }
        }
    }
    Estimate {
        bytes: cost::BASE_BYTES + threads * (t.bytes + t.samples as f64 * cost::SAMPLE_BYTES),
        seconds: t.seconds / threads,
        steps: t.steps,
        samples: t.samples,
        detail: format!(
            "{} algorithm(s) × {} runs ({} at {} frequencies) on {threads} threads",
            lines.len(),
            runs / lines.len().max(1),
            omcts
                .iter()
                .flat_map(|o| o.axes())
                .map(Axis::as_str)
                .collect::<Vec<_>>()
                .join(", "),
            omcts.first().map_or(0, |o| o.settings().frequencies.len())
        ),
    }
}

/// The channels of `--channels` (`given`; none: all four), sorted.
///
/// # Errors
/// [`OmctProblem::ChannelTwice`]: a channel given twice.
pub fn channels(given: &[Channel]) -> Result<Vec<Channel>, TuningError> {
    let mut channels: Vec<Channel> = Vec::new();
    for &c in given {
        if channels.contains(&c) {
            return Err(TuningError::OmctPlan(OmctProblem::ChannelTwice(c)));
        }
        channels.push(c);
    }
    if channels.is_empty() {
        channels = Channel::ALL.to_vec();
    }
    channels.sort();
    Ok(channels)
}

/// One OMCT with `settings` per closed loop of `loops` (one per channel tested).
///
/// # Errors
/// The settings' ([`Omct::new`]); [`OmctProblem::DtMismatch`]: the loops' sample times differ.
pub fn omcts(loops: &[ValidatedConfig], settings: &OmctSettings) -> Result<Vec<Omct>, TuningError> {
    let omcts: Vec<Omct> = loops
        .iter()
        .map(|l| Omct::new(l, settings.clone()))
        .collect::<Result<_, _>>()?;
    if let Some(l) = loops.iter().find(|l| l.dt() != loops[0].dt()) {
        return Err(TuningError::OmctPlan(OmctProblem::DtMismatch {
            channel: l.channel(),
            dt: l.dt(),
            first: loops[0].channel(),
            first_dt: loops[0].dt(),
        }));
    }
    Ok(omcts)
}

/// The configurations `mca omct` measures: a 6-DoF `--config` configures every channel, a
/// longitudinal one the longitudinal channel (the others take the default 6-DoF tables).
#[derive(Clone, Debug)]
pub struct OmctConfigs {
    /// `--config` if it is a 6-DoF configuration.
    pub six_file: Option<PathBuf>,
    /// `--config` if it is a longitudinal configuration.
    pub long_file: Option<PathBuf>,
    /// The 6-DoF configuration (the solver applied).
    pub six: SixDofConfig,
    /// The longitudinal configuration (the solver applied).
    pub base: CueingConfig,
    /// The channels tested, sorted ([`channels`]).
    pub channels: Vec<Channel>,
}

/// `what` for a message: `--config FILE`, else `default`.
fn named(file: Option<&Path>, default: &str) -> String {
    file.map_or(default.into(), |p| format!("--config {}", p.display()))
}

impl OmctConfigs {
    /// Whether a longitudinal configuration file (`long_file`) may be given for `channels`:
    /// only when they include the longitudinal channel.
    ///
    /// # Errors
    /// [`OmctProblem::LongitudinalLeftOut`].
    pub fn check_long_file(long_file: bool, channels: &[Channel]) -> Result<(), TuningError> {
        if long_file && !channels.contains(&Channel::Longitudinal) {
            return Err(TuningError::OmctPlan(OmctProblem::LongitudinalLeftOut));
        }
        Ok(())
    }

    /// The configurations read (`six` from `six_file`, `base` from `long_file` or the 6-DoF
    /// configuration's longitudinal table), with `solver` on every channel.
    pub fn new(
        (six_file, mut six): (Option<PathBuf>, SixDofConfig),
        (long_file, mut base): (Option<PathBuf>, CueingConfig),
        solver: Option<SolverKind>,
        channels: Vec<Channel>,
    ) -> Self {
        if let Some(s) = solver {
            base.solver = s;
            for c in Channel::ALL {
                six.get_mut(c).solver = s;
            }
        }
        Self {
            six_file,
            long_file,
            six,
            base,
            channels,
        }
    }

    /// Whether the longitudinal channel is tested.
    pub fn longitudinal(&self) -> bool {
        self.channels.contains(&Channel::Longitudinal)
    }

    /// Whether the 6-DoF configuration is used: a channel other than the longitudinal one is
    /// tested, or the configuration is `limits = "legs"`.
    pub fn six_dof_wanted(&self) -> bool {
        self.legs() || self.channels.iter().any(|&c| c != Channel::Longitudinal)
    }

    /// `--config` is a 6-DoF configuration with `limits = "legs"`: every channel is measured
    /// on the whole platform ([`crate::omct_six`]).
    pub fn legs(&self) -> bool {
        self.six_file.is_some() && self.six.limits == LimitsMode::Legs
    }

    fn six_what(&self) -> String {
        named(self.six_file.as_deref(), "the default 6-DoF configuration")
    }

    fn config_what(&self) -> String {
        let file = self.six_file.as_deref().or(self.long_file.as_deref());
        named(file, "the default configuration")
    }

    /// The validated closed loop of every channel tested, in `channels` order, from the
    /// configurations held.
    ///
    /// # Errors
    /// [`TuningError::Config`] naming the configuration that does not validate.
    pub fn loops(&self) -> Result<Vec<ValidatedConfig>, TuningError> {
        self.validate(&self.base, &self.six)
    }

    /// The loops of the longitudinal configuration `long` and the 6-DoF one `six` (validated
    /// together: their box is certified as one).
    fn validate(
        &self,
        long: &CueingConfig,
        six: &SixDofConfig,
    ) -> Result<Vec<ValidatedConfig>, TuningError> {
        let context = |what: String| {
            move |source: CueingError| TuningError::Config {
                context: what,
                source,
            }
        };
        let six_valid = if self.six_dof_wanted() {
            Some(six.validate().map_err(context(self.six_what()))?)
        } else {
            None
        };
        let mut loops = Vec::new();
        for &c in &self.channels {
            loops.push(match c {
                Channel::Longitudinal if !self.legs() => {
                    long.validate().map_err(context(self.config_what()))?
                }
                c => match &six_valid {
                    Some(v) => v.channel(c).clone(),
                    None => return Err(TuningError::OmctPlan(OmctProblem::NoSixDof(c))),
                },
            });
        }
        Ok(loops)
    }

    /// The loops of every channel tested with the reference `r`; the fields a channel's
    /// configuration does not define for it are turned off, said through `note`.
    ///
    /// # Errors
    /// As [`OmctConfigs::loops`].
    pub fn with_reference(
        &self,
        r: ReferenceMode,
        note: &mut dyn FnMut(String),
    ) -> Result<Vec<ValidatedConfig>, TuningError> {
        let mut six_r = self.six.clone();
        let mut long_r = self.base.clone();
        let mut notes = Vec::new();
        for &c in &self.channels {
            let slot = if c == Channel::Longitudinal {
                &mut long_r
            } else {
                six_r.get_mut(c)
            };
            let (cfg, off) = slot.clone().with_reference(r);
            if !off.is_empty() {
                notes.push(format!("{c}: {}", off.join(", ")));
            }
            *slot = cfg;
        }
        if !notes.is_empty() {
            note(format!(
                "note: --reference {}: turned off (not defined for this reference mode): {}",
                r.as_str(),
                notes.join("; ")
            ));
        }
        self.validate(&long_r, &six_r)
    }

    /// One MPC line per reference of `references` (`--reference`; none: one line of `loops`,
    /// the configurations' own references).
    ///
    /// # Errors
    /// [`OmctProblem::ReferenceTwice`]; the loops' ([`OmctConfigs::with_reference`]).
    pub fn mpc_lines(
        &self,
        references: &[ReferenceMode],
        loops: &[ValidatedConfig],
        note: &mut dyn FnMut(String),
    ) -> Result<Vec<OmctLine>, TuningError> {
        if references.is_empty() {
            return Ok(vec![OmctLine::mpc(loops.to_vec())?]);
        }
        let mut lines = Vec::new();
        for (i, &r) in references.iter().enumerate() {
            if references[..i].contains(&r) {
                return Err(TuningError::OmctPlan(OmctProblem::ReferenceTwice(r)));
            }
            lines.push(OmctLine::mpc(self.with_reference(r, note)?)?);
        }
        Ok(lines)
    }

    /// The lines of a `limits = "legs"` configuration ([`OmctLine::legs`]): its 6-DoF MPC on
    /// the whole platform, and beside it the box MPC ([`legs_box_default`]); and the validated
    /// 6-DoF configuration.
    ///
    /// # Errors
    /// [`TuningError::Config`]: the configuration or the box default does not validate.
    pub fn legs_lines(&self) -> Result<(Vec<OmctLine>, ValidatedSixDof), TuningError> {
        let six = self.six.validate().map_err(|source| TuningError::Config {
            context: self.six_what(),
            source,
        })?;
        let l = six.channel(Channel::Longitudinal);
        let boxed = legs_box_default(&self.six, (l.np(), l.nc()))
            .validate()
            .map_err(|source| TuningError::Config {
                context: "the box default at the legs configuration's horizons".into(),
                source,
            })?;
        let lines = OmctLine::legs(&six, &boxed, &self.channels).to_vec();
        Ok((lines, six))
    }
}
