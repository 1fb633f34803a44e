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

use crate::cost::{self, Estimate};
use crate::error::TuningError;
use crate::omct::{Axis, Omct, OmctReport, invalid};
use mca_cueing::sixdof::{LimitsMode, SixDofConfig, ValidatedSixDof};
use mca_cueing::{Channel, ReferenceMode, ValidatedConfig, ValidatedWashout};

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
