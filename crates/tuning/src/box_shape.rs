//! The shape of the 6-DoF position box, chosen by fidelity on training drives under the
//! certificate (docs/six-dof.md §3, "The platform as a whole").
//!
//! Every direction in the six half-widths gives a certified box: a search variable
//! `x ∈ [X_MIN, 1]⁶` is a *shape* `x_i · LEGS_AXES_i` (fractions of the per-axis reach the legs
//! mode uses, 0.15 m and 0.1047 rad), and the candidate box is the largest certified box of that
//! shape ([`mca_cueing::sixdof::derive_box_along`]: `s · shape`, `s ≤ 1`, by bisection), with
//! the rates the defaults would take for it ([`PlatformDefaults::box_rates`]). So every
//! candidate is certified by construction, and the search is over directions only. The shipped
//! default's shape ([`mca_cueing::sixdof::BOX_SHAPE`]) is a point this search chose
//! (docs/six-dof.md §3).
//!
//! The objective is the mean, over the training drives and the channels each drive excites, of
//! the channel's normalised sensation errors `(E_f/E_f,w + E_ω/E_ω,w)/2` (a term only where the
//! drive excites it: yaw has no specific force, heave no rotation), where `E_·,w` are the default
//! washout's errors **with the base configuration's box** on that drive: the normalisers do not
//! move with the candidate. A candidate whose run
//! has a violation, an infeasible step or a safety-envelope intervention is rejected, as in the
//! fidelity tuning ([`crate::fidelity`]).

use mca_cueing::sixdof::{self, LEGS_AXES, PlatformDefaults, SixDofConfig};
use mca_cueing::{Channel, CueingError, Recording, WashoutConfig};
use mca_hexapod::Geometry;
use mca_metaheuristics::{Evaluation, Problem};

use crate::TuningError;
use crate::fidelity::unsafe_run;

/// Per-axis `(velocity, acceleration)` limits (order `x, y, z, roll, pitch, yaw`).
pub type Rates = ([f64; 6], [f64; 6]);

/// The smallest fraction of an axis's reach a shape may take (a box must not pin an axis).
pub const X_MIN: f64 = 0.05;

/// Below this a sensation error of the washout counts as "the drive does not excite it".
const EXCITED: f64 = 1e-9;

/// The box-shape search over a set of training drives (a [`Problem`] of dimension 6).
#[derive(Debug)]
pub struct BoxShapeProblem {
    base: SixDofConfig,
    geometry: Geometry,
    drives: Vec<Recording>,
    /// Per drive and channel: the washout's `(E_f, E_ω)` with the base box, `None` if the drive
    /// does not excite the channel.
    baseline: Vec<[Option<(f64, f64)>; 4]>,
}

/// A candidate's score: the objective and the box it stands for.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxScore {
    /// The certified box (order `x, y, z, roll, pitch, yaw`; m, rad).
    pub half_widths: [f64; 6],
    /// Its rates (`(velocity, acceleration)`).
    pub rates: Rates,
    /// The objective (mean normalised error), `None` if rejected.
    pub j: Option<f64>,
    /// Why it was rejected.
    pub rejected: Option<String>,
}

impl BoxShapeProblem {
    /// The search from `base` (a box-mode 6-DoF configuration; its channel tables are kept, only
    /// the position, rate and acceleration limits change) over `drives`.
    ///
    /// # Errors
    /// [`TuningError::InvalidSetting`] for a legs-mode base or no drive; the cueing errors of
    /// the base configuration or of the washout's runs; [`TuningError::UnusableScenario`] for a
    /// drive that excites no channel.
    pub fn new(base: SixDofConfig, drives: Vec<Recording>) -> Result<Self, TuningError> {
        if base.limits != sixdof::LimitsMode::Box {
            return Err(TuningError::InvalidSetting {
                field: "limits",
                value: format!("{:?}", base.limits),
                reason: "the box shape is searched for the box mode".into(),
            });
        }
        if drives.is_empty() {
            return Err(TuningError::InvalidSetting {
                field: "drives",
                value: "0".into(),
                reason: "at least one training drive".into(),
            });
        }
        let valid = base.validate()?;
        let geometry = valid.geometry().clone();
        let mut baseline = Vec::with_capacity(drives.len());
        for d in &drives {
            let mut w = sixdof::washout(&valid, &WashoutConfig::default())?;
            let run = sixdof::run(&mut w, d, &valid)?;
            let per = Channel::ALL.map(|c| {
                let m = run.metrics(c);
                (m.rmse_f_hat > EXCITED || m.rmse_w_hat > EXCITED)
                    .then_some((m.rmse_f_hat, m.rmse_w_hat))
            });
            if per.iter().all(Option::is_none) {
                return Err(TuningError::UnusableScenario {
                    scenario: d.name().to_string(),
                    reason: "the washout's sensation errors are 0 on every channel".into(),
                });
            }
            baseline.push(per);
        }
        Ok(Self {
            base,
            geometry,
            drives,
            baseline,
        })
    }

    /// The configuration of the search point `x` (six fractions of [`LEGS_AXES`]) and its box
    /// and rates.
    ///
    /// # Errors
    /// A wrong length or a value outside `[X_MIN, 1]` ([`TuningError::InvalidSetting`]); the
    /// derivations' errors.
    pub fn candidate(&self, x: &[f64]) -> Result<(SixDofConfig, [f64; 6], Rates), TuningError> {
        let bad = |reason: &str| TuningError::InvalidSetting {
            field: "x",
            value: format!("{x:?}"),
            reason: reason.into(),
        };
        let x: [f64; 6] = x.try_into().map_err(|_| bad("six values"))?;
        if x.iter().any(|v| !(X_MIN..=1.0).contains(v)) {
            return Err(bad("each in [X_MIN, 1]"));
        }
        let shape = std::array::from_fn(|i| x[i] * LEGS_AXES[i]);
        let half_widths = sixdof::derive_box_along(&self.geometry, &shape, sixdof::STROKE_MARGIN)?;
        let rates = PlatformDefaults::box_rates(&self.geometry, &half_widths, self.dt())?;
        let mut cfg = self.base.clone();
        cfg.set_axis_limits(&half_widths, rates);
        Ok((cfg, half_widths, rates))
    }

    fn dt(&self) -> f64 {
        self.base[Channel::Longitudinal].dt
    }

    /// The training drives.
    pub fn drives(&self) -> &[Recording] {
        &self.drives
    }

    /// Score the point `x` over every training drive (stops at the first unsafe run).
    ///
    /// # Errors
    /// Those of [`BoxShapeProblem::candidate`]; a closed-loop failure that is not the
    /// candidate's fault.
    pub fn score(&self, x: &[f64]) -> Result<BoxScore, TuningError> {
        let (cfg, half_widths, rates) = self.candidate(x)?;
        self.score_config(&cfg, half_widths, rates)
    }

    /// The objective of the base configuration itself (its own box: the reference).
    ///
    /// # Errors
    /// A closed-loop failure.
    pub fn score_base(&self) -> Result<BoxScore, TuningError> {
        let v = self.base.validate()?;
        let axes = *v.half_widths();
        let rates = Channel::ALL.iter().fold(([0.0; 6], [0.0; 6]), |mut r, &c| {
            let l = &self.base[c].limits;
            let (t, q) = c.hexapod_axes();
            if let Some(t) = t {
                (r.0[t.index()], r.1[t.index()]) = (l.velocity_max, l.acceleration_max);
            }
            if let Some(q) = q {
                (r.0[q.index()], r.1[q.index()]) =
                    (l.rotation_rate_max, l.rotation_acceleration_max);
            }
            r
        });
        self.score_config(&self.base, axes, rates)
    }

    fn score_config(
        &self,
        cfg: &SixDofConfig,
        half_widths: [f64; 6],
        rates: Rates,
    ) -> Result<BoxScore, TuningError> {
        let mut out = BoxScore {
            half_widths,
            rates,
            j: None,
            rejected: None,
        };
        let valid = match cfg.validate() {
            Ok(v) => v,
            Err(e @ CueingError::InvalidConfig { .. }) => {
                out.rejected = Some(format!("invalid candidate: {e}"));
                return Ok(out);
            }
            Err(e) => return Err(e.into()),
        };
        let (mut sum, mut n) = (0.0, 0usize);
        for (d, base) in self.drives.iter().zip(&self.baseline) {
            let run = sixdof::simulate(&valid, d)?;
            let legs = run.violations();
            let unsafe_channel = Channel::ALL
                .into_iter()
                .find(|&c| unsafe_run(run.metrics(c)).is_some());
            if legs > 0 || unsafe_channel.is_some() {
                let why = unsafe_channel
                    .and_then(|c| unsafe_run(run.metrics(c)))
                    .unwrap_or_else(|| format!("{legs} violations"));
                out.rejected = Some(format!("{why} on drive `{}`", d.name()));
                return Ok(out);
            }
            for (c, b) in Channel::ALL.into_iter().zip(base) {
                let Some((bf, bw)) = *b else { continue };
                let m = run.metrics(c);
                // The terms the drive excites on this channel (yaw has no specific force, heave
                // no rotation).
                let terms = [(m.rmse_f_hat, bf), (m.rmse_w_hat, bw)]
                    .into_iter()
                    .filter(|&(_, b)| b > EXCITED)
                    .map(|(e, b)| e / b);
                let (s, k) = terms.fold((0.0, 0usize), |(s, k), t| (s + t, k + 1));
                sum += s / k as f64;
                n += 1;
            }
        }
        out.j = Some(sum / n as f64);
        Ok(out)
    }
}

impl Problem for BoxShapeProblem {
    fn dimension(&self) -> usize {
        6
    }

    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![X_MIN; 6], vec![1.0; 6])
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        match self.score(x) {
            Ok(BoxScore { j: Some(j), .. }) => Evaluation::Fitness(j),
            Ok(BoxScore { rejected, .. }) => Evaluation::Rejected {
                reason: rejected.unwrap_or_default(),
            },
            Err(e) => Evaluation::Rejected {
                reason: e.to_string(),
            },
        }
    }
}
