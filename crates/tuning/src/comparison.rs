//! Who wins: the criteria by which two cueing algorithms' [`Metrics`] are compared over a drive,
//! and the typed outcomes the comparison commands report.
//!
//! * [`Criterion`]: the four sensation criteria (RMSE and Pearson CC of the sensed specific
//!   force `f̂` and angular rate `ω̂` against the scaled vehicle's), each with its [`Sense`]
//!   (lower or higher is better);
//! * [`verdict`]: one MPC against one washout on one criterion ([`Verdict`]: `mpc`, `washout`,
//!   `tie`, or `n/a` where either value is undefined) — the 6-DoF comparison per channel;
//! * [`winners`]: the best of several algorithms on one criterion (ties all win) — the wins
//!   table of the comparison over the drives;
//! * [`PairTally`]: one MPC against one washout over a set of drives — on how many it has the
//!   lower RMSE, a CC not lower, no more time above the rate threshold, and a safe run;
//! * [`Standings`]: who wins a comparison over drives ([`Cell`]s of several algorithms): the
//!   RMSE wins of each causal algorithm and the [`PairTally`]s, on the validation drives and on
//!   all (`mca compare`);
//! * [`Sense::best`]: the bar of several runs on one criterion (the lowest RMSE, the highest
//!   CC) — the washout bar the fidelity tuning normalises by ([`crate::fidelity`]).
//!
//! ```
//! use mca_tuning::comparison::{Criterion, Sense, Verdict, winners};
//!
//! assert_eq!(Criterion::RmseF.sense(), Sense::Lower);
//! assert_eq!(Criterion::CcW.key(), "cc_w_hat");
//! assert_eq!(Verdict::NotApplicable.to_string(), "n/a");
//! // The smallest RMSE wins; equal ones all win.
//! assert_eq!(winners(Sense::Lower, &[0.3, 0.1, 0.1]), [1, 2]);
//! assert_eq!(Sense::Higher.best([0.2, 0.9, 0.5]), 0.9);
//! ```

use mca_cueing::Metrics;
use serde::Serialize;

/// Which way a criterion improves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    /// Lower is better (an error).
    Lower,
    /// Higher is better (a correlation).
    Higher,
}

impl Sense {
    /// Whether `a` is strictly better than `b`.
    pub fn beats(self, a: f64, b: f64) -> bool {
        match self {
            Sense::Lower => a < b,
            Sense::Higher => a > b,
        }
    }

    /// The best of `values` (`+∞` for none if lower is better, `−∞` if higher; NaN ignored).
    pub fn best(self, values: impl IntoIterator<Item = f64>) -> f64 {
        match self {
            Sense::Lower => values.into_iter().fold(f64::INFINITY, f64::min),
            Sense::Higher => values.into_iter().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// A sensation criterion of a run's [`Metrics`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// RMSE of the sensed specific force (`rmse_f_hat`).
    RmseF,
    /// Pearson CC of the sensed specific force (`cc_f_hat`).
    CcF,
    /// RMSE of the sensed angular rate (`rmse_w_hat`).
    RmseW,
    /// Pearson CC of the sensed angular rate (`cc_w_hat`).
    CcW,
}

impl Criterion {
    /// The four, in report order: `f̂` RMSE, `f̂` CC, `ω̂` RMSE, `ω̂` CC.
    pub const ALL: [Criterion; 4] = [
        Criterion::RmseF,
        Criterion::CcF,
        Criterion::RmseW,
        Criterion::CcW,
    ];

    /// The [`Metrics`] field (and report key) it reads.
    pub fn key(self) -> &'static str {
        match self {
            Criterion::RmseF => "rmse_f_hat",
            Criterion::CcF => "cc_f_hat",
            Criterion::RmseW => "rmse_w_hat",
            Criterion::CcW => "cc_w_hat",
        }
    }

    /// Which way it improves.
    pub fn sense(self) -> Sense {
        match self {
            Criterion::RmseF | Criterion::RmseW => Sense::Lower,
            Criterion::CcF | Criterion::CcW => Sense::Higher,
        }
    }

    /// Its value in `m` (`None` where undefined: the CC of a sensation that does not vary).
    pub fn value(self, m: &Metrics) -> Option<f64> {
        match self {
            Criterion::RmseF => Some(m.rmse_f_hat),
            Criterion::CcF => m.cc_f_hat,
            Criterion::RmseW => Some(m.rmse_w_hat),
            Criterion::CcW => m.cc_w_hat,
        }
    }
}

/// Who wins a criterion between an MPC and a washout.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// The MPC is better.
    #[serde(rename = "mpc")]
    Mpc,
    /// The washout is better.
    #[serde(rename = "washout")]
    Washout,
    /// Equal values.
    #[serde(rename = "tie")]
    Tie,
    /// Undefined (or not finite) for either.
    #[serde(rename = "n/a")]
    NotApplicable,
}

impl Verdict {
    /// `mpc`, `washout`, `tie` or `n/a`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Mpc => "mpc",
            Verdict::Washout => "washout",
            Verdict::Tie => "tie",
            Verdict::NotApplicable => "n/a",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Who wins `criterion` between the MPC's metrics `mpc` and the washout's `washout`.
pub fn verdict(criterion: Criterion, mpc: &Metrics, washout: &Metrics) -> Verdict {
    match (criterion.value(mpc), criterion.value(washout)) {
        (Some(m), Some(w)) if m.is_finite() && w.is_finite() => {
            let sense = criterion.sense();
            if sense.beats(m, w) {
                Verdict::Mpc
            } else if sense.beats(w, m) {
                Verdict::Washout
            } else {
                Verdict::Tie
            }
        }
        _ => Verdict::NotApplicable,
    }
}

/// The verdicts of the four criteria ([`Criterion::ALL`]) between an MPC and a washout.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Verdicts {
    /// On the `f̂` RMSE.
    pub rmse_f_hat: Verdict,
    /// On the `f̂` CC.
    pub cc_f_hat: Verdict,
    /// On the `ω̂` RMSE.
    pub rmse_w_hat: Verdict,
    /// On the `ω̂` CC.
    pub cc_w_hat: Verdict,
}

impl Verdicts {
    /// The MPC's metrics `mpc` against the washout's `washout`.
    pub fn of(mpc: &Metrics, washout: &Metrics) -> Self {
        let v = |c| verdict(c, mpc, washout);
        Self {
            rmse_f_hat: v(Criterion::RmseF),
            cc_f_hat: v(Criterion::CcF),
            rmse_w_hat: v(Criterion::RmseW),
            cc_w_hat: v(Criterion::CcW),
        }
    }

    /// In the order of [`Criterion::ALL`].
    pub fn in_order(&self) -> [Verdict; 4] {
        [
            self.rmse_f_hat,
            self.cc_f_hat,
            self.rmse_w_hat,
            self.cc_w_hat,
        ]
    }
}

/// An MPC and a washout on one drive (or channel): both runs' metrics and who wins each
/// criterion.
#[derive(Clone, Debug, Serialize)]
pub struct MpcAgainstWashout<'a> {
    /// The MPC's metrics.
    pub mpc: &'a Metrics,
    /// The washout's metrics.
    pub washout: &'a Metrics,
    /// Who wins each criterion.
    pub winner: Verdicts,
}

impl<'a> MpcAgainstWashout<'a> {
    /// The MPC's `mpc` against the washout's `washout`.
    pub fn new(mpc: &'a Metrics, washout: &'a Metrics) -> Self {
        Self {
            mpc,
            washout,
            winner: Verdicts::of(mpc, washout),
        }
    }
}

/// The indices of `values` that are best in `sense` (ties all win; a NaN never does).
pub fn winners(sense: Sense, values: &[f64]) -> Vec<usize> {
    let best = sense.best(values.iter().copied());
    (0..values.len())
        .filter(|&i| !sense.beats(best, values[i]) && !values[i].is_nan())
        .collect()
}

/// One MPC against one washout over a set of drives: on how many drives the MPC is at least as
/// good on each count.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PairTally {
    /// The MPC's label.
    pub mpc: String,
    /// The washout's label.
    pub washout: String,
    /// Drives counted.
    pub drives: usize,
    /// Drives where the MPC's `f̂` RMSE is strictly lower.
    pub lower_rmse_f: usize,
    /// Drives where the MPC's `ω̂` RMSE is strictly lower.
    pub lower_rmse_w: usize,
    /// Drives where the MPC's `f̂` CC is not lower (an undefined washout CC counts; an
    /// undefined MPC CC against a defined one does not).
    pub cc_f_not_lower: usize,
    /// The same for `ω̂`.
    pub cc_w_not_lower: usize,
    /// Drives where the MPC spends no more time above the rate threshold.
    pub time_above_not_more: usize,
    /// Drives where the MPC's run has no workspace or leg violation, infeasible step or
    /// envelope step.
    pub mpc_safe: usize,
}

impl PairTally {
    /// An empty tally of `mpc` against `washout`.
    pub fn new(mpc: &str, washout: &str) -> Self {
        Self {
            mpc: mpc.to_string(),
            washout: washout.to_string(),
            ..Self::default()
        }
    }

    /// Count one drive: the MPC's metrics `m` against the washout's `w`.
    pub fn add(&mut self, m: &Metrics, w: &Metrics) {
        let not_lower = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => a >= b,
            (_, None) => true,
            (None, Some(_)) => false,
        };
        self.drives += 1;
        self.lower_rmse_f += usize::from(m.rmse_f_hat < w.rmse_f_hat);
        self.lower_rmse_w += usize::from(m.rmse_w_hat < w.rmse_w_hat);
        self.cc_f_not_lower += usize::from(not_lower(m.cc_f_hat, w.cc_f_hat));
        self.cc_w_not_lower += usize::from(not_lower(m.cc_w_hat, w.cc_w_hat));
        self.time_above_not_more +=
            usize::from(m.time_above_w_threshold <= w.time_above_w_threshold);
        let legs = m.hexapod.as_ref().map_or(0, |h| h.violations);
        self.mpc_safe +=
            usize::from(m.workspace_violations + legs + m.infeasible_steps + m.envelope_steps == 0);
    }
}

/// The numbers of one algorithm on one drive (`mca compare`'s table row; `compare.json`'s
/// `results`).
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    /// The algorithm's label.
    pub row: String,
    /// RMSE of the sensed specific force.
    pub rmse_f_hat: f64,
    /// Its CC.
    pub cc_f_hat: Option<f64>,
    /// RMSE of the sensed angular rate.
    pub rmse_w_hat: f64,
    /// Its CC.
    pub cc_w_hat: Option<f64>,
    /// Seconds above the rate threshold.
    pub time_above_w_threshold: f64,
    /// Peak `|x|/x_max`.
    pub usage_x: f64,
    /// Peak `|θ|/θ_max`.
    pub usage_theta: f64,
    /// Steps changed by the safety envelope.
    pub envelope_steps: usize,
    /// Infeasible-QP steps.
    pub infeasible_steps: usize,
    /// Samples outside the workspace.
    pub workspace_violations: usize,
    /// Samples with a leg outside its limits.
    pub leg_violations: usize,
    /// Implausible vehicle samples.
    pub implausible_samples: usize,
    /// Median step time (µs).
    pub step_us_median: f64,
    /// The run's metrics.
    pub metrics: Metrics,
}

impl Cell {
    /// The cell of algorithm `row`'s run with metrics `m`.
    pub fn of(row: &str, m: Metrics) -> Self {
        Self {
            row: row.to_string(),
            rmse_f_hat: m.rmse_f_hat,
            cc_f_hat: m.cc_f_hat,
            rmse_w_hat: m.rmse_w_hat,
            cc_w_hat: m.cc_w_hat,
            time_above_w_threshold: m.time_above_w_threshold,
            usage_x: m.usage_x,
            usage_theta: m.usage_theta,
            envelope_steps: m.envelope_steps,
            infeasible_steps: m.infeasible_steps,
            workspace_violations: m.workspace_violations,
            leg_violations: m.hexapod.as_ref().map_or(0, |h| h.violations),
            implausible_samples: m.implausible_samples,
            step_us_median: m.step_us.median,
            metrics: m,
        }
    }
}

/// One compared algorithm, as the standings need it.
#[derive(Clone, Copy, Debug)]
pub struct Entrant<'a> {
    /// Its label.
    pub label: &'a str,
    /// An MPC (else a washout).
    pub mpc: bool,
    /// Causal (a `preview` MPC is not: it reads the future, it is not ranked).
    pub causal: bool,
}

/// A causal algorithm's wins: on how many drives it has the lowest RMSE among the causal
/// algorithms (ties count for each), on the validation drives and on all.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct RowWins {
    /// The algorithm's label.
    pub row: String,
    /// Lowest `f̂` RMSE, validation drives.
    pub validation_rmse_f: usize,
    /// Lowest `ω̂` RMSE, validation drives.
    pub validation_rmse_w: usize,
    /// Lowest `f̂` RMSE, all drives.
    pub all_rmse_f: usize,
    /// Lowest `ω̂` RMSE, all drives.
    pub all_rmse_w: usize,
}

/// An MPC-against-washout tally with the drives it counts.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct GroupTally {
    /// The tally.
    #[serde(flatten)]
    pub tally: PairTally,
    /// `validation` or `all`.
    pub drives_group: &'static str,
}

/// Who wins a comparison over drives.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Standings {
    /// Each causal algorithm's wins, in the entrants' order.
    pub wins: Vec<RowWins>,
    /// Each causal MPC against each washout, on the validation drives, then on all.
    pub pairs: Vec<GroupTally>,
}

impl Standings {
    /// The standings of `entrants` from `cells[drive][entrant]`; `validation`: the indices of
    /// the validation drives.
    pub fn of(entrants: &[Entrant<'_>], cells: &[Vec<Cell>], validation: &[usize]) -> Self {
        let groups: [(&'static str, Vec<usize>); 2] = [
            ("validation", validation.to_vec()),
            ("all", (0..cells.len()).collect()),
        ];
        let causal: Vec<usize> = (0..entrants.len())
            .filter(|&i| entrants[i].causal)
            .collect();
        let lowest = |line: &[Cell], key: fn(&Cell) -> f64| -> Vec<usize> {
            let values: Vec<f64> = causal.iter().map(|&i| key(&line[i])).collect();
            winners(Sense::Lower, &values)
                .into_iter()
                .map(|k| causal[k])
                .collect()
        };
        let mut wins = vec![[0usize; 4]; entrants.len()];
        for (g, (_, set)) in groups.iter().enumerate() {
            for &di in set {
                for i in lowest(&cells[di], |c| c.rmse_f_hat) {
                    wins[i][2 * g] += 1;
                }
                for i in lowest(&cells[di], |c| c.rmse_w_hat) {
                    wins[i][2 * g + 1] += 1;
                }
            }
        }
        let mut pairs = Vec::new();
        for (group, set) in &groups {
            for (mi, m) in entrants
                .iter()
                .enumerate()
                .filter(|(_, e)| e.mpc && e.causal)
            {
                for (wi, w) in entrants.iter().enumerate().filter(|(_, e)| !e.mpc) {
                    let mut p = PairTally::new(m.label, w.label);
                    for &di in set {
                        p.add(&cells[di][mi].metrics, &cells[di][wi].metrics);
                    }
                    pairs.push(GroupTally {
                        tally: p,
                        drives_group: group,
                    });
                }
            }
        }
        Self {
            wins: causal
                .iter()
                .map(|&i| RowWins {
                    row: entrants[i].label.to_string(),
                    validation_rmse_f: wins[i][0],
                    validation_rmse_w: wins[i][1],
                    all_rmse_f: wins[i][2],
                    all_rmse_w: wins[i][3],
                })
                .collect(),
            pairs,
        }
    }
}

/// An algorithm in `compare.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RowReport<'a> {
    /// Its label.
    pub label: &'a str,
    /// `mpc` or `washout`.
    pub kind: &'static str,
    /// Causal (not `preview`).
    pub causal: bool,
    /// The file of its configuration (`None`: a default).
    pub file: Option<String>,
    /// Its configuration (TOML).
    pub config: String,
    /// Where its configuration comes from, for `compare.md` (a file, or which default).
    #[serde(skip)]
    pub configuration: String,
}

/// A drive in `compare.json`, with every algorithm's results on it.
#[derive(Clone, Debug, Serialize)]
pub struct DriveResults<'a> {
    /// The drive's name.
    pub name: &'a str,
    /// Its file (`None`: built in).
    pub file: Option<String>,
    /// Its split (`training`, `validation`, …).
    pub split: &'static str,
    /// Samples.
    pub samples: usize,
    /// Duration (s).
    pub duration_s: f64,
    /// Whether the recording holds the vehicle's pitch.
    pub theta_recorded: bool,
    /// Each algorithm's results, in the rows' order.
    pub results: &'a [Cell],
}

/// `compare.json` of `mca compare` (written through `serde_json::Value`: keys sorted).
#[derive(Clone, Debug, Serialize)]
pub struct CompareReport<'a> {
    /// The command line's arguments.
    pub command: &'a [String],
    /// The algorithms.
    pub rows: Vec<RowReport<'a>>,
    /// The drives and the results.
    pub drives: Vec<DriveResults<'a>>,
    /// [`Standings::wins`].
    pub wins: &'a [RowWins],
    /// [`Standings::pairs`].
    pub pairs: &'a [GroupTally],
    /// The command's exit status.
    pub exit_status: i32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use mca_cueing::{Channel, Recording};
    use mca_cueing::{CueingConfig, WashoutConfig, simulate, simulate_washout};

    /// The default MPC's and the default washout's metrics on the start of the built-in drive.
    fn runs() -> (Metrics, Metrics) {
        let cfg = CueingConfig::default().validate().unwrap();
        let drive = Recording::builtin(cfg.dt())
            .unwrap()
            .channel(Channel::Longitudinal)
            .unwrap()
            .truncated(600)
            .unwrap();
        let m = simulate(&cfg, &drive).unwrap().metrics;
        let params = WashoutConfig::default().validate().unwrap();
        let w = simulate_washout(&cfg, &params, &drive).unwrap().metrics;
        (m, w)
    }

    #[test]
    fn the_verdict_follows_each_criterions_sense() {
        let (m, w) = runs();
        for c in Criterion::ALL {
            let v = verdict(c, &m, &w);
            match (c.value(&m), c.value(&w)) {
                (Some(a), Some(b)) => {
                    let mpc_better = match c.sense() {
                        Sense::Lower => a < b,
                        Sense::Higher => a > b,
                    };
                    assert_eq!(v == Verdict::Mpc, mpc_better, "{c:?}: {a} vs {b}");
                    assert_eq!(v == Verdict::Tie, a == b, "{c:?}");
                }
                _ => assert_eq!(v, Verdict::NotApplicable, "{c:?}"),
            }
            // The same run against itself ties, and swapping the runs swaps the winner.
            assert!(matches!(
                verdict(c, &m, &m),
                Verdict::Tie | Verdict::NotApplicable
            ));
            let mirrored = match v {
                Verdict::Mpc => Verdict::Washout,
                Verdict::Washout => Verdict::Mpc,
                other => other,
            };
            assert_eq!(verdict(c, &w, &m), mirrored, "{c:?}");
        }
        // The four verdicts together, in the criteria's order.
        let all = Verdicts::of(&m, &w).in_order();
        for (c, v) in Criterion::ALL.iter().zip(all) {
            assert_eq!(verdict(*c, &m, &w), v, "{c:?}");
        }
        let report = serde_json::to_value(MpcAgainstWashout::new(&m, &w)).unwrap();
        assert_eq!(
            report["winner"]["cc_w_hat"],
            verdict(Criterion::CcW, &m, &w).as_str()
        );
        // An undefined CC is no verdict.
        let mut undefined = m.clone();
        undefined.cc_w_hat = None;
        assert_eq!(
            verdict(Criterion::CcW, &undefined, &w),
            Verdict::NotApplicable
        );
        assert_eq!(
            serde_json::to_string(&Verdict::NotApplicable).unwrap(),
            "\"n/a\""
        );
    }

    #[test]
    fn winners_share_ties_and_skip_nan() {
        assert_eq!(winners(Sense::Lower, &[2.0, 1.0, 1.0, 3.0]), [1, 2]);
        assert_eq!(winners(Sense::Higher, &[0.5, 0.9, f64::NAN]), [1]);
        assert_eq!(winners(Sense::Lower, &[f64::NAN, 4.0]), [1]);
        assert!(winners(Sense::Lower, &[]).is_empty());
        assert_eq!(Sense::Lower.best([3.0, f64::NAN, 2.0]), 2.0);
    }

    #[test]
    fn a_tally_counts_each_drive_once_per_count() {
        let (m, w) = runs();
        let mut t = PairTally::new("MPC", "washout");
        t.add(&m, &w);
        t.add(&w, &m);
        assert_eq!(t.drives, 2);
        // Strictly lower RMSE at most once of the two orders, at least once unless equal.
        let lower =
            usize::from(m.rmse_f_hat < w.rmse_f_hat) + usize::from(w.rmse_f_hat < m.rmse_f_hat);
        assert_eq!(t.lower_rmse_f, lower);
        // "Not more" holds in at least one of the two orders.
        assert!(t.time_above_not_more >= 1);
        let mut same = PairTally::new("a", "b");
        same.add(&m, &m);
        assert_eq!(same.lower_rmse_f + same.lower_rmse_w, 0);
        assert_eq!(same.time_above_not_more, 1);
    }

    #[test]
    fn the_standings_rank_only_causal_rows_and_share_ties() {
        let (m, w) = runs();
        let mut perfect = m.clone();
        perfect.rmse_f_hat = 0.0;
        perfect.rmse_w_hat = 0.0;
        let entrants = [
            Entrant {
                label: "mpc",
                mpc: true,
                causal: true,
            },
            Entrant {
                label: "preview",
                mpc: true,
                causal: false,
            },
            Entrant {
                label: "washout",
                mpc: false,
                causal: true,
            },
        ];
        // Drive 0 (validation): the preview MPC is best, but it is not ranked. Drive 1: the
        // MPC and the washout are equal (ties win for each).
        let cells = vec![
            vec![
                Cell::of("mpc", m.clone()),
                Cell::of("preview", perfect.clone()),
                Cell::of("washout", w.clone()),
            ],
            vec![
                Cell::of("mpc", m.clone()),
                Cell::of("preview", perfect),
                Cell::of("washout", m.clone()),
            ],
        ];
        let s = Standings::of(&entrants, &cells, &[0]);
        let rows: Vec<&str> = s.wins.iter().map(|w| w.row.as_str()).collect();
        assert_eq!(rows, ["mpc", "washout"]);
        let f0 = usize::from(m.rmse_f_hat <= w.rmse_f_hat);
        let f0w = usize::from(w.rmse_f_hat <= m.rmse_f_hat);
        assert_eq!(s.wins[0].validation_rmse_f, f0);
        assert_eq!(s.wins[1].validation_rmse_f, f0w);
        assert_eq!(s.wins[0].all_rmse_f, f0 + 1);
        assert_eq!(s.wins[1].all_rmse_f, f0w + 1);
        // One causal MPC against one washout, per group.
        assert_eq!(s.pairs.len(), 2);
        assert_eq!(
            (s.pairs[0].drives_group, s.pairs[0].tally.drives),
            ("validation", 1)
        );
        assert_eq!(
            (s.pairs[1].drives_group, s.pairs[1].tally.drives),
            ("all", 2)
        );
        let mut t = PairTally::new("mpc", "washout");
        t.add(&m, &w);
        t.add(&m, &m);
        assert_eq!(s.pairs[1].tally, t);
    }
}
