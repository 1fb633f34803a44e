//! The per-axis caps of the leg-constrained 6-DoF MPC (`limits = "legs"`), chosen by fidelity
//! on training drives against the box MPC.
//!
//! In legs mode the six leg lengths are rows of one coupled QP, and each channel keeps its own
//! per-axis position limit as well (by default Table I's reach on every axis,
//! [`LEGS_AXES`]). Those caps decide how the channels share the legs' stroke: the wider the
//! sway and roll caps, the more of the stroke the lateral channel takes from the longitudinal
//! one. This search chooses them. A point `x ∈ [0, 1]⁶` (order `x, y, z, roll, pitch, yaw`)
//! stands for the caps
//!
//! ```text
//! cap_i = b_i + x_i · (LEGS_AXES_i − b_i)
//! ```
//!
//! between the box MPC's certified half-widths `b` (at `x = 0`) and the legs mode's full reach
//! (at `x = 1`). The accelerations: surge and pitch (the longitudinal channel, whose braking and
//! launch cues need them) keep the box MPC's acceleration limit `a_box`, and the other four
//! axes share the largest common limit `≤ a_box` with which the legs follow every motion inside
//! the caps at the base's velocity limit ([`mca_cueing::actuators::check_rates_only`], by
//! bisection to 1e-4); if no positive one is certified with surge and pitch at `a_box`, every
//! axis takes the largest common one ([`mca_cueing::legs::derive_acceleration`]). (One common
//! limit on all six axes cost the longitudinal channel its correlations as soon as any cap
//! widened: it lowers surge's and pitch's acceleration too.) At `x = 0` the caps and the rates
//! are the box MPC's, so the leg rows (certified away by the box) change nothing and the
//! candidate *is* the box MPC (the same horizons given): the search starts from a tie.
//!
//! The objective is the **worst** ratio to the box MPC over the training drives, the channels
//! each drive excites, and the four criteria of the issue's bar:
//!
//! ```text
//! J = max over drives d, channels c, of  max( E_f/E_f,box,  E_ω/E_ω,box,
//!                                             (1 − CC_f)/(1 − CC_f,box),  (1 − CC_ω)/(1 − CC_ω,box) )
//! ```
//!
//! (a term only where the box MPC's error is above zero and its correlation defined and below
//! one), so `J < 1` means better than the box MPC on every criterion of every training drive.
//! A candidate whose run has a violation, an infeasible step or a safety-envelope intervention
//! is rejected, as in the fidelity tuning ([`crate::fidelity`]).
//!
//! The channel tables were tuned for the box; in legs mode a channel with more room may want
//! other weights. [`LegsCapsProblem::with_channel_params`] appends fields of the channels'
//! tables (the names of [`Candidate::set`], searched as [`Param`]s) to the six caps, so the caps
//! and, say, the lateral channel's weights are searched together under the same objective.

use mca_cueing::actuators::{self, Bound};
use mca_cueing::sixdof::{self, LEGS_AXES, LimitsMode, SixDofConfig};
use mca_cueing::{Channel, CueingError, Metrics, Recording};
use mca_hexapod::Geometry;
use mca_metaheuristics::{Evaluation, Problem};

use crate::TuningError;
use crate::fidelity::{Candidate, Param, unsafe_run};

/// The axes that keep the box MPC's acceleration limit (surge and pitch; order `x, y, z, roll,
/// pitch, yaw`).
pub const KEEP_ACCELERATION: [usize; 2] = [0, 4];

/// Below this an error of the box MPC counts as "the drive does not excite it".
const EXCITED: f64 = 1e-9;

/// The box MPC's criteria on one drive and channel: `(E_f, E_ω, CC_f, CC_ω)`.
type Reference = (f64, f64, Option<f64>, Option<f64>);

/// The caps search over a set of training drives (a [`Problem`] of dimension 6).
#[derive(Debug)]
pub struct LegsCapsProblem {
    base: SixDofConfig,
    geometry: Geometry,
    box_axes: [f64; 6],
    velocity: f64,
    max_acceleration: f64,
    drives: Vec<Recording>,
    /// Per drive and channel: the box MPC's criteria, `None` if the drive does not excite it.
    reference: Vec<[Option<Reference>; 4]>,
    /// Per drive: the fraction of the legs' stroke the box MPC's run used (range).
    box_stroke: Vec<f64>,
    /// Channel-table fields searched after the six caps (channel, field).
    params: Vec<(Channel, Param)>,
}

/// A candidate's score: the objective and the caps it stands for.
#[derive(Clone, Debug, PartialEq)]
pub struct CapsScore {
    /// The per-axis caps (order `x, y, z, roll, pitch, yaw`; m, rad).
    pub caps: [f64; 6],
    /// The acceleration limits per axis (order `x, y, z, roll, pitch, yaw`; m/s², rad/s²).
    pub acceleration: [f64; 6],
    /// The objective (worst ratio to the box MPC), `None` if rejected.
    pub j: Option<f64>,
    /// Where the worst ratio is: drive, channel and criterion.
    pub worst: Option<String>,
    /// The largest range of leg stroke used over the training drives (fraction of the stroke).
    pub stroke: f64,
    /// Why it was rejected.
    pub rejected: Option<String>,
}

impl LegsCapsProblem {
    /// The search from `base` (a legs-mode 6-DoF configuration: its channel tables, horizons,
    /// velocity limits and `[legs]` settings are kept; only the position and acceleration limits
    /// change) against `reference` (a box-mode configuration, the box MPC) over `drives`.
    ///
    /// # Errors
    /// [`TuningError::InvalidSetting`] for a base not in legs mode, a reference not in box mode,
    /// two hexapods or time steps, or no drive; the cueing errors of either configuration or of
    /// the reference's runs; [`TuningError::UnusableScenario`] for a drive on which the
    /// reference excites no channel, or on which it is itself unsafe.
    pub fn new(
        base: SixDofConfig,
        reference: &SixDofConfig,
        drives: Vec<Recording>,
    ) -> Result<Self, TuningError> {
        let bad = |field: &'static str, value: String, reason: &str| TuningError::InvalidSetting {
            field,
            value,
            reason: reason.into(),
        };
        if base.limits != LimitsMode::Legs {
            let v = format!("{:?}", base.limits);
            return Err(bad("limits", v, "the caps are searched for the legs mode"));
        }
        if reference.limits != LimitsMode::Box {
            let v = format!("{:?}", reference.limits);
            return Err(bad("reference.limits", v, "the reference is a box MPC"));
        }
        if drives.is_empty() {
            return Err(bad("drives", "0".into(), "at least one training drive"));
        }
        let (valid, boxed) = (base.validate()?, reference.validate()?);
        if valid.geometry_preset() != boxed.geometry_preset() || valid.dt() != boxed.dt() {
            let v = format!("{:?}", boxed.geometry_preset());
            return Err(bad(
                "reference",
                v,
                "the same hexapod and time step as the base",
            ));
        }
        let lo = boxed.channel(Channel::Longitudinal).limits();
        let mut out = Self {
            geometry: valid.geometry().clone(),
            box_axes: *boxed.half_widths(),
            velocity: valid.channel(Channel::Longitudinal).limits().velocity_max,
            max_acceleration: lo.acceleration_max.min(lo.rotation_acceleration_max),
            base,
            drives,
            reference: Vec::new(),
            box_stroke: Vec::new(),
            params: Vec::new(),
        };
        let act = boxed.geometry().actuators();
        let stroke = act.max_length - act.min_length;
        for d in &out.drives {
            let run = sixdof::simulate(&boxed, d)?;
            if let Some(why) = run_problem(&run) {
                return Err(TuningError::UnusableScenario {
                    scenario: d.name().to_string(),
                    reason: format!("the box MPC itself has {why}"),
                });
            }
            let per = Channel::ALL.map(|c| criteria(run.metrics(c)));
            if per.iter().all(Option::is_none) {
                return Err(TuningError::UnusableScenario {
                    scenario: d.name().to_string(),
                    reason: "the box MPC's sensation errors are 0 on every channel".into(),
                });
            }
            out.reference.push(per);
            out.box_stroke
                .push((run.leg_range.1 - run.leg_range.0) / stroke);
        }
        Ok(out)
    }

    /// Also search the fields `params` of `channel`'s table (appended to the point after the
    /// six caps and any earlier channel's fields, in this order; names of [`Candidate::set`]).
    ///
    /// # Errors
    /// [`TuningError::InvalidSetting`] for a field the channel's MPC table does not have or
    /// bounds that are not a range.
    pub fn with_channel_params(
        mut self,
        channel: Channel,
        params: Vec<Param>,
    ) -> Result<Self, TuningError> {
        let table = Candidate::Mpc(self.base[channel].clone());
        for p in params {
            let (lo, hi) = p.search_bounds();
            if table.get(&p.name).is_none() || !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(TuningError::InvalidSetting {
                    field: "params",
                    value: format!("{channel} {}", p.name),
                    reason: "a tunable field of the channel's MPC table with finite bounds".into(),
                });
            }
            self.params.push((channel, p));
        }
        Ok(self)
    }

    /// The configuration of the search point `x`, its caps and its acceleration limits.
    ///
    /// # Errors
    /// A wrong length, a cap coordinate outside `[0, 1]` or a field outside its search bounds
    /// ([`TuningError::InvalidSetting`]); the certification's errors.
    pub fn candidate(&self, x: &[f64]) -> Result<(SixDofConfig, [f64; 6], [f64; 6]), TuningError> {
        let bad = |reason: &str| TuningError::InvalidSetting {
            field: "x",
            value: format!("{x:?}"),
            reason: reason.into(),
        };
        if x.len() != 6 + self.params.len() {
            return Err(bad("six caps and one value per channel field"));
        }
        let (x, fields) = x.split_at(6);
        let x: [f64; 6] = x.try_into().map_err(|_| bad("six values"))?;
        if x.iter().any(|v| !(0.0..=1.0).contains(v)) {
            return Err(bad("each in [0, 1]"));
        }
        let caps = std::array::from_fn(|i| {
            self.box_axes[i] + x[i] * (LEGS_AXES[i] - self.box_axes[i]).max(0.0)
        });
        let a = self.accelerations(&caps)?;
        let mut cfg = self.base.clone();
        cfg.set_axis_limits(&caps, ([self.velocity; 6], a));
        for ((channel, p), &v) in self.params.iter().zip(fields) {
            let (lo, hi) = p.search_bounds();
            if !(lo..=hi).contains(&v) {
                return Err(bad("each channel field inside its search bounds"));
            }
            let mut table = Candidate::Mpc(cfg[*channel].clone());
            table.set(&p.name, p.value(v))?;
            if let Candidate::Mpc(t) = table {
                cfg[*channel] = t;
            }
        }
        Ok((cfg, caps, a))
    }

    /// The acceleration limits for the caps `caps` (the module's docs).
    fn accelerations(&self, caps: &[f64; 6]) -> Result<[f64; 6], CueingError> {
        let dt = self.base[Channel::Longitudinal].dt;
        let a_box = self.max_acceleration;
        let with = |other: f64| {
            std::array::from_fn(|i| {
                if KEEP_ACCELERATION.contains(&i) {
                    a_box
                } else {
                    other
                }
            })
        };
        let certified = |a: &[f64; 6]| -> Result<bool, CueingError> {
            let mut l = actuators::uniform_limits(caps, self.velocity, 0.0);
            for lim in l.iter_mut().filter(|l| l.bound == Bound::Acceleration) {
                lim.value = a[lim.axis.index()];
            }
            Ok(actuators::check_rates_only(&self.geometry, &l, dt)?.is_none())
        };
        if certified(&with(a_box))? {
            return Ok(with(a_box));
        }
        let (mut lo, mut hi) = (0.0, a_box);
        while hi - lo > 1e-4 * a_box {
            let mid = 0.5 * (lo + hi);
            if certified(&with(mid))? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        if lo > 0.0 {
            return Ok(with(lo));
        }
        let a = mca_cueing::legs::derive_acceleration(&self.geometry, caps, self.velocity, dt)?;
        Ok([a.min(a_box); 6])
    }

    /// The training drives.
    pub fn drives(&self) -> &[Recording] {
        &self.drives
    }

    /// The box MPC's certified half-widths (the caps at `x = 0`).
    pub fn box_axes(&self) -> &[f64; 6] {
        &self.box_axes
    }

    /// Score the point `x` over every training drive (stops at the first unsafe run).
    ///
    /// # Errors
    /// Those of [`LegsCapsProblem::candidate`]; a closed-loop failure that is not the
    /// candidate's fault.
    pub fn score(&self, x: &[f64]) -> Result<CapsScore, TuningError> {
        let (cfg, caps, acceleration) = self.candidate(x)?;
        let mut out = CapsScore {
            caps,
            acceleration,
            j: None,
            worst: None,
            stroke: 0.0,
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
        let act = valid.geometry().actuators();
        let stroke = act.max_length - act.min_length;
        let mut worst = (f64::NEG_INFINITY, String::new());
        for (d, reference) in self.drives.iter().zip(&self.reference) {
            let run = sixdof::simulate(&valid, d)?;
            if let Some(why) = run_problem(&run) {
                out.rejected = Some(format!("{why} on drive `{}`", d.name()));
                return Ok(out);
            }
            out.stroke = out.stroke.max((run.leg_range.1 - run.leg_range.0) / stroke);
            for (c, r) in Channel::ALL.into_iter().zip(reference) {
                let (Some(r), Some(m)) = (r, criteria(run.metrics(c))) else {
                    continue;
                };
                for (ratio, what) in ratios(&m, r) {
                    if ratio > worst.0 {
                        worst = (ratio, format!("{} {c} {what}", d.name()));
                    }
                }
            }
        }
        if worst.0.is_finite() {
            out.j = Some(worst.0);
            out.worst = Some(worst.1);
        }
        Ok(out)
    }
}

/// One drive of [`LegsCapsProblem::per_drive`]: the candidate against the box MPC.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveReport {
    /// The drive's name.
    pub drive: String,
    /// The range of leg stroke the box MPC used (fraction of the stroke).
    pub box_stroke: f64,
    /// The range of leg stroke the candidate used.
    pub stroke: f64,
    /// Per channel (order of [`Channel::ALL`]): the ratios of the criteria to the box MPC's
    /// (`f RMSE`, `w RMSE`, `f CC`, `w CC`, each `None` where it is undefined or the channel is
    /// not excited).
    pub ratios: [[Option<f64>; 4]; 4],
    /// Leg and Cartesian violations of the candidate's run.
    pub violations: usize,
}

impl LegsCapsProblem {
    /// The candidate `x` on every drive: stroke used and every ratio to the box MPC, for a
    /// per-drive report (the objective is the largest of all these ratios).
    ///
    /// # Errors
    /// Those of [`LegsCapsProblem::candidate`] and [`SixDofConfig::validate`]; a closed-loop
    /// failure.
    pub fn per_drive(&self, x: &[f64]) -> Result<Vec<DriveReport>, TuningError> {
        let (cfg, _, _) = self.candidate(x)?;
        let valid = cfg.validate()?;
        let act = valid.geometry().actuators();
        let stroke = act.max_length - act.min_length;
        let mut out = Vec::with_capacity(self.drives.len());
        for ((d, reference), &box_stroke) in self
            .drives
            .iter()
            .zip(&self.reference)
            .zip(&self.box_stroke)
        {
            let run = sixdof::simulate(&valid, d)?;
            let ratios = std::array::from_fn(|k| {
                let c = Channel::ALL[k];
                let mut row = [None; 4];
                if let (Some(r), Some(m)) = (&reference[k], criteria(run.metrics(c))) {
                    for (ratio, what) in ratios(&m, r) {
                        let i = ["f RMSE", "w RMSE", "f CC", "w CC"]
                            .iter()
                            .position(|w| *w == what)
                            .unwrap_or(0);
                        row[i] = Some(ratio);
                    }
                }
                row
            });
            out.push(DriveReport {
                drive: d.name().to_string(),
                box_stroke,
                stroke: (run.leg_range.1 - run.leg_range.0) / stroke,
                ratios,
                violations: run.violations(),
            });
        }
        Ok(out)
    }
}

/// A run's first safety problem (violations, infeasible steps, envelope interventions).
fn run_problem(run: &sixdof::SixDofRun) -> Option<String> {
    let legs = run.violations();
    Channel::ALL
        .into_iter()
        .find_map(|c| unsafe_run(run.metrics(c)))
        .or_else(|| (legs > 0).then(|| format!("{legs} violations")))
}

/// A channel's criteria, `None` if the run leaves both sensations without error.
fn criteria(m: &Metrics) -> Option<Reference> {
    (m.rmse_f_hat > EXCITED || m.rmse_w_hat > EXCITED).then_some((
        m.rmse_f_hat,
        m.rmse_w_hat,
        m.cc_f_hat,
        m.cc_w_hat,
    ))
}

/// The ratios of a candidate's criteria to the reference's, where the reference's is defined:
/// RMSEs above zero, correlations defined and below one (`1 − CC` compared).
fn ratios(m: &Reference, r: &Reference) -> Vec<(f64, &'static str)> {
    let mut out = Vec::with_capacity(4);
    for (e, re, what) in [(m.0, r.0, "f RMSE"), (m.1, r.1, "w RMSE")] {
        if re > EXCITED {
            out.push((e / re, what));
        }
    }
    for (cc, rc, what) in [(m.2, r.2, "f CC"), (m.3, r.3, "w CC")] {
        if let (Some(cc), Some(rc)) = (cc, rc)
            && rc < 1.0 - 1e-12
        {
            out.push(((1.0 - cc) / (1.0 - rc), what));
        }
    }
    out
}

impl Problem for LegsCapsProblem {
    fn dimension(&self) -> usize {
        6 + self.params.len()
    }

    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let (mut lo, mut hi) = (vec![0.0; 6], vec![1.0; 6]);
        for (_, p) in &self.params {
            let (l, h) = p.search_bounds();
            lo.push(l);
            hi.push(h);
        }
        (lo, hi)
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        match self.score(x) {
            Ok(CapsScore { j: Some(j), .. }) => Evaluation::Fitness(j),
            Ok(CapsScore { rejected, .. }) => Evaluation::Rejected {
                reason: rejected.unwrap_or_else(|| "no criterion defined".into()),
            },
            Err(e) => Evaluation::Rejected {
                reason: e.to_string(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ratios_compare_rmses_and_one_minus_the_correlations() {
        let r = (0.2, 0.01, Some(0.8), Some(0.5));
        let m = (0.1, 0.02, Some(0.9), Some(0.75));
        let got = ratios(&m, &r);
        let want = [
            (0.5, "f RMSE"),
            (2.0, "w RMSE"),
            (0.5, "f CC"),
            (0.5, "w CC"),
        ];
        assert_eq!(got.len(), 4);
        for ((g, gw), (w, ww)) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{gw}: {g} against {w}");
            assert_eq!(*gw, ww);
        }
        // Undefined or perfect reference correlations and unexcited errors give no term.
        let r = (0.0, 0.01, None, Some(1.0));
        assert_eq!(ratios(&m, &r).len(), 1);
    }
}
