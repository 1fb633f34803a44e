//! The 6-DoF MPC against the 6-DoF washout on one drive, per channel (`mca compare --channels
//! all`): the typed report [`SixDofComparison`] (`compare6.json`) and its Markdown
//! ([`SixDofComparison::markdown`], `compare6.md`) and the summary it prints
//! ([`SixDofComparison::summary`]).

use crate::comparison::{MpcAgainstWashout, Verdict};
use mca_cueing::report::PoseChecks;
use mca_cueing::sixdof::{SixDofConfig, SixDofRun, ValidatedSixDof};
use mca_cueing::{Channel, Recording, WashoutConfig};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// The pose checks of both algorithms.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PosePair {
    /// The MPC's.
    pub mpc: PoseChecks,
    /// The washout's.
    pub washout: PoseChecks,
}

/// The comparison of an MPC run and a washout run of one 6-DoF configuration over one drive.
#[derive(Clone, Debug, Serialize)]
pub struct SixDofComparison<'a> {
    /// The command line (after `mca`).
    pub command: &'a [String],
    /// The drive's name.
    pub scenario: &'a str,
    /// Its number of samples.
    pub samples: usize,
    /// Its duration (s).
    #[serde(skip)]
    pub duration: f64,
    /// Sample time (s).
    pub dt: f64,
    /// The MPC run's name.
    pub mpc: &'a str,
    /// The washout run's name.
    pub washout: &'a str,
    /// Per channel (by name) both runs' metrics and who wins each criterion.
    pub channels: BTreeMap<&'static str, MpcAgainstWashout<'a>>,
    /// The pose checks of both runs.
    pub pose: PosePair,
    /// The 6-DoF configuration both ran.
    pub config: SixDofConfig,
    /// The washout's configuration.
    pub washout_config: &'a WashoutConfig,
    /// The exit status of the comparison (the worse of the two runs').
    pub exit_status: i32,
}

/// `1.2345` or `n/a`.
fn cc(v: Option<f64>) -> String {
    v.map_or("n/a".to_string(), |v| format!("{v:.4}"))
}

impl<'a> SixDofComparison<'a> {
    /// The comparison of `mpc` and `washout` (run with `cfg` and `washout_config` over
    /// `scenario` by `command`, ending with `exit_status`).
    pub fn new(
        command: &'a [String],
        scenario: &'a Recording,
        cfg: &ValidatedSixDof,
        washout_config: &'a WashoutConfig,
        (mpc, washout): (&'a SixDofRun, &'a SixDofRun),
        exit_status: i32,
    ) -> Self {
        let channels = Channel::ALL
            .iter()
            .map(|&c| {
                (
                    c.name(),
                    MpcAgainstWashout::new(mpc.metrics(c), washout.metrics(c)),
                )
            })
            .collect();
        Self {
            command,
            scenario: scenario.name(),
            samples: scenario.len(),
            duration: scenario.duration(),
            dt: cfg.dt(),
            mpc: &mpc.algorithm,
            washout: &washout.algorithm,
            channels,
            pose: PosePair {
                mpc: PoseChecks::of(mpc),
                washout: PoseChecks::of(washout),
            },
            config: cfg.config(),
            washout_config,
            exit_status,
        }
    }

    /// The comparison of `channel`.
    pub fn channel(&self, channel: Channel) -> &MpcAgainstWashout<'a> {
        &self.channels[channel.name()]
    }

    /// Per channel (in [`Channel::ALL`] order) the MPC's verdicts against the washout, in the
    /// order of [`crate::comparison::Criterion::ALL`].
    pub fn winners(&self) -> Vec<(Channel, [Verdict; 4])> {
        Channel::ALL
            .iter()
            .map(|&c| (c, self.channel(c).winner.in_order()))
            .collect()
    }

    /// `compare6.md`: the per-channel table of both algorithms, the winners and the pose checks.
    pub fn markdown(&self) -> String {
        let mut md =
            String::from("# 6-DoF MPC and washout compared (`mca compare --channels all`)\n\n");
        let _ = write!(md, "Command: `mca {}`\n\n", self.command.join(" "));
        let _ = write!(
            md,
            "Drive {} ({} samples, {:.1} s). Both algorithms run per channel in the same 6-DoF \
             closed loop (`mca simulate --channels all`). Per channel, in its channel frame: f̂ the sensed specific \
             force (m/s²), ω̂ the sensed angular rate (rad/s), RMSE and Pearson CC against the \
             scaled vehicle's; the winner has the lower RMSE or the higher CC (*n/a*: undefined, \
             e.g. the CC of a sensation the channel does not cue). *viol.*, *inf.*, *env.*: \
             workspace violations, infeasible-QP steps and safety-envelope steps of the channel.\n\n",
            self.scenario, self.samples, self.duration
        );
        md.push_str(
            "| channel | algorithm | f̂ RMSE | f̂ CC | ω̂ RMSE | ω̂ CC | viol. | inf. | env. |\n\
             |---|---|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for c in Channel::ALL {
            let pair = self.channel(c);
            for (name, m) in [("MPC", pair.mpc), ("washout", pair.washout)] {
                let _ = writeln!(
                    md,
                    "| {c} | {name} | {:.5} | {} | {:.5} | {} | {} | {} | {} |",
                    m.rmse_f_hat,
                    cc(m.cc_f_hat),
                    m.rmse_w_hat,
                    cc(m.cc_w_hat),
                    m.workspace_violations,
                    m.infeasible_steps,
                    m.envelope_steps
                );
            }
        }
        md.push_str(
            "\n## Winners\n\n| channel | f̂ RMSE | f̂ CC | ω̂ RMSE | ω̂ CC |\n|---|---|---|---|---|\n",
        );
        for (c, w) in self.winners() {
            let _ = writeln!(md, "| {c} | {} | {} | {} | {} |", w[0], w[1], w[2], w[3]);
        }
        let (m, w) = (&self.pose.mpc, &self.pose.washout);
        let _ = writeln!(
            md,
            "\nPose checks: MPC {} cartesian / {} leg violations, washout {} / {}.",
            m.cartesian_violations, m.leg_violations, w.cartesian_violations, w.leg_violations
        );
        md
    }

    /// The summary on stdout (lines ending in `\n`): the drive, then per channel the MPC's and
    /// the washout's RMSE and CC of both sensations (`MPC / washout`) and the winners, then
    /// where `compare6.md` went in `out`.
    pub fn summary(&self, out: &Path) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} ({} samples): 6-DoF MPC ({}) vs washout",
            self.scenario, self.samples, self.mpc
        );
        let _ = writeln!(
            s,
            "{:<13} {:>17} {:>17} {:>17} {:>17}   winners: f_hat RMSE, f_hat CC, w_hat RMSE, w_hat CC",
            "channel", "f_hat RMSE", "f_hat CC", "w_hat RMSE", "w_hat CC"
        );
        let pair = |m: String, w: String| format!("{m} / {w}");
        for (c, wins) in self.winners() {
            let p = self.channel(c);
            let (mm, mw) = (p.mpc, p.washout);
            let _ = writeln!(
                s,
                "{:<13} {:>17} {:>17} {:>17} {:>17}   {}, {}, {}, {}",
                c.name(),
                pair(
                    format!("{:.4}", mm.rmse_f_hat),
                    format!("{:.4}", mw.rmse_f_hat)
                ),
                pair(cc(mm.cc_f_hat), cc(mw.cc_f_hat)),
                pair(
                    format!("{:.5}", mm.rmse_w_hat),
                    format!("{:.5}", mw.rmse_w_hat)
                ),
                pair(cc(mm.cc_w_hat), cc(mw.cc_w_hat)),
                wins[0],
                wins[1],
                wins[2],
                wins[3]
            );
        }
        let _ = writeln!(
            s,
            "(MPC/washout); wrote {}",
            out.join("compare6.md").display()
        );
        s
    }
}
