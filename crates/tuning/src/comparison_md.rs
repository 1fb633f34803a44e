//! `compare.md` of `mca compare`: the algorithms and their configurations, one table per drive,
//! the wins and the pairwise tallies — rendered from the typed report
//! ([`CompareReport::markdown`]), so the Markdown and `compare.json` hold the same numbers.

use crate::comparison::{CompareReport, DriveResults, GroupTally, RowReport};
use crate::fidelity::Candidate;
use mca_cueing::{CueingConfig, ReferenceMode};
use std::fmt::Write;
use std::path::Path;

/// The split name of a validation drive ([`DriveResults::split`]).
pub const VALIDATION: &str = "validation";

/// `v` with `d` decimals, `—` if not finite.
fn f(v: f64, d: usize) -> String {
    if v.is_finite() {
        format!("{v:.d$}")
    } else {
        "—".into()
    }
}

/// A CC with 3 decimals, `n/a` if undefined.
fn o(v: Option<f64>) -> String {
    v.map_or("n/a".into(), |v| format!("{v:.3}"))
}

impl<'a> RowReport<'a> {
    /// The row `label` of `candidate` (read from `file`; `None`: a default), causal unless it
    /// reads the future.
    pub fn new(label: &'a str, candidate: &Candidate, causal: bool, file: Option<&Path>) -> Self {
        let configuration = match (file, candidate) {
            (Some(p), _) => format!("`{}`", p.display()),
            (None, Candidate::Mpc(c)) if c.reference == ReferenceMode::Preview => {
                "the first `--config` (or the default) with `reference = \"preview\"` (and no excess split)".into()
            }
            (None, Candidate::Mpc(c)) if *c == CueingConfig::paper() => {
                "`CueingConfig::paper()` (the study's fixed weights)".into()
            }
            (None, Candidate::Mpc(_)) => "`CueingConfig::default()`".into(),
            (None, Candidate::Washout { .. }) => "`WashoutConfig::default()`".into(),
        };
        Self {
            label,
            kind: match candidate {
                Candidate::Mpc(_) => "mpc",
                Candidate::Washout { .. } => "washout",
            },
            causal,
            file: file.map(|p| p.display().to_string()),
            config: candidate.to_toml_string(),
            configuration,
        }
    }
}

impl CompareReport<'_> {
    /// The number of validation drives.
    pub fn validation_drives(&self) -> usize {
        self.drives.iter().filter(|d| d.split == VALIDATION).count()
    }

    /// `compare.md`.
    pub fn markdown(&self) -> String {
        let mut md = String::from("# Cueing algorithms compared (`mca compare`)\n\n");
        let _ = write!(md, "Command: `mca {}`\n\n", self.command.join(" "));
        md.push_str(
            "Every algorithm runs in the same closed loop (plant, vestibular models, limits certified \
             against the legs, plausibility guard and safety envelope) as `mca simulate` and the tuning. f̂: sensed \
             specific force (m/s²), ω̂: sensed pitch rate (rad/s), RMSE and Pearson CC against the \
             scaled vehicle's; *above*: seconds with |ω̂ − ω̂_ref| above 3.6 °/s; *x*, *θ*: peak \
             |x|/x_max, |θ|/θ_max; *env.*, *inf.*, *viol.*: steps changed by the safety envelope, \
             infeasible-QP steps, samples outside the workspace or leg strokes; *step*: median \
             step time (µs). `preview` reads the future from the recording (offline upper bound, not \
             causal).\n\n",
        );
        md.push_str("| algorithm | configuration |\n|---|---|\n");
        for r in &self.rows {
            let _ = writeln!(md, "| {} | {} |", r.label, r.configuration);
        }
        md.push('\n');
        for d in &self.drives {
            drive_md(&mut md, d);
        }
        self.summary_md(&mut md);
        md
    }

    /// The summary: the wins of every algorithm and each causal MPC against each washout.
    fn summary_md(&self, md: &mut String) {
        let nv = self.validation_drives();
        let _ = write!(
            md,
            "## Summary\n\nWins: the number of drives on which an algorithm has the lowest RMSE among \
             the causal algorithms (the preview MPC excluded; ties count for each), on the {nv} \
             validation drives and on all {} drives.\n\n",
            self.drives.len()
        );
        md.push_str(
            "| algorithm | f̂ RMSE wins (validation) | ω̂ RMSE wins (validation) | f̂ RMSE wins (all) | ω̂ RMSE wins (all) |\n\
             |---|---:|---:|---:|---:|\n",
        );
        for w in self.wins {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                w.row, w.validation_rmse_f, w.validation_rmse_w, w.all_rmse_f, w.all_rmse_w
            );
        }
        md.push_str(
            "\nEach causal MPC against each washout: on how many drives the MPC has the lower f̂ \
             and ω̂ RMSE, a CC not lower, no more time above the threshold, and is safe by itself: no \
             workspace or leg violation and no fallback (infeasible step or safety-envelope \
             intervention; exit statuses 3 and 4).\n\n\
             | drives | MPC | washout | lower f̂ RMSE | lower ω̂ RMSE | f̂ CC ≥ | ω̂ CC ≥ | above ≤ | MPC safe |\n\
             |---|---|---|---:|---:|---:|---:|---:|---:|\n",
        );
        for GroupTally {
            tally: p,
            drives_group: g,
        } in self.pairs
        {
            let n = p.drives;
            let _ = writeln!(
                md,
                "| {g} ({n}) | {} | {} | {}/{n} | {}/{n} | {}/{n} | {}/{n} | {}/{n} | {}/{n} |",
                p.mpc,
                p.washout,
                p.lower_rmse_f,
                p.lower_rmse_w,
                p.cc_f_not_lower,
                p.cc_w_not_lower,
                p.time_above_not_more,
                p.mpc_safe
            );
        }
    }
}

/// One drive's table: every algorithm's numbers on it.
fn drive_md(md: &mut String, d: &DriveResults<'_>) {
    let _ = write!(
        md,
        "## {} ({}, {:.1} s, {} samples{})\n\n",
        d.name,
        d.split,
        d.duration_s,
        d.samples,
        if d.theta_recorded {
            ", vehicle pitch recorded"
        } else {
            ""
        }
    );
    md.push_str(
        "| algorithm | f̂ RMSE | f̂ CC | ω̂ RMSE | ω̂ CC | above (s) | x | θ | env. | inf. | viol. | step (µs) |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for c in d.results {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.row,
            f(c.rmse_f_hat, 4),
            o(c.cc_f_hat),
            f(c.rmse_w_hat, 5),
            o(c.cc_w_hat),
            f(c.time_above_w_threshold, 2),
            f(c.usage_x, 2),
            f(c.usage_theta, 2),
            c.envelope_steps,
            c.infeasible_steps,
            c.workspace_violations + c.leg_violations,
            f(c.step_us_median, 1)
        );
    }
    md.push('\n');
}
