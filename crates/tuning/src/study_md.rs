//! `study.md` of `mca study`: the paper's section IV — Table III beside the paper's with mean,
//! standard deviation and a rank-sum test, the horizons found, Table IV and BOA's improvements
//! beside the paper's, and the figure links — as markdown.

use crate::horizon_runs::{self, AlgoSummary};
use crate::ledger::FailedRun;
use crate::study::{
    Algo, ControllerRow, RunRecord, StudySettings, improvement_percent, mean_std, paper, rank_sum,
};
use crate::tuning::HorizonProblem;
use mca_metaheuristics::EvalCache;
use std::fmt::Write as _;

/// An optional value to 4 decimals, `—` if absent.
fn opt(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{x:.4}"))
}

/// The inputs of `study.md` ([`StudyMd::render`]).
pub struct StudyMd<'a> {
    /// The budget.
    pub s: &'a StudySettings,
    /// What the budget is (`the paper's budget`, `REDUCED budget (--quick)`, …).
    pub budget_note: &'a str,
    /// The horizon problem tuned.
    pub problem: &'a HorizonProblem,
    /// The completed runs.
    pub runs: &'a [RunRecord],
    /// The trial-and-error run.
    pub tae: Option<&'a RunRecord>,
    /// The failed runs.
    pub failed: &'a [FailedRun],
    /// Table IV's rows.
    pub table4: &'a [ControllerRow],
    /// Notes under Table IV (the washout's, the figures').
    pub washout_note: &'a str,
    /// The memo cache the runs shared.
    pub cache: &'a EvalCache,
    /// Wall time of the study (s).
    pub wall: f64,
    /// Wall time of its tuning runs (s).
    pub tuning_wall: f64,
}

/// A value to 4 decimals, `—` if not finite.
fn num4(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "—".into()
    }
}

impl StudyMd<'_> {
    /// The whole `study.md`.
    pub fn render(&self) -> String {
        let mut m = String::new();
        self.header(&mut m);
        self.table3(&mut m);
        self.failures(&mut m);
        self.horizons(&mut m);
        self.table4(&mut m);
        self.improvements(&mut m);
        figures_md(&mut m);
        m
    }

    /// The title, the settings and the cost of the tuning.
    fn header(&self, m: &mut String) {
        let (s, problem) = (self.s, self.problem);
        let fs = problem.settings();
        let _ = writeln!(m, "# Horizon-tuning study (paper section IV)\n");
        let _ = writeln!(
            m,
            "ChannelDrive `{}` ({} samples, dt = {} s); {} runs of GA and BOA, population {}, {} GA \
             generations, {} candidates per run (the BOA gets the same candidate budget) — {}. \
             Fitness eq. 16–18 with w_com = {}, cost model {:?}, threshold rule `{}`, J_com ≤ Max: {}. \
             QP backend `{}`.\n",
            problem.scenario().name(),
            problem.scenario().len(),
            problem.config().dt(),
            s.runs,
            s.population,
            s.iterations,
            s.candidate_budget(),
            self.budget_note,
            fs.w_com,
            fs.cost,
            fs.threshold_rule.label(),
            fs.j_com_max.map_or("none".into(), |v| v.to_string()),
            problem.config().solver().as_str(),
        );
        let evals: usize = self.runs.iter().map(|r| r.evaluations).sum::<usize>()
            + self.tae.map_or(0, |t| t.evaluations);
        let hits: usize = self.runs.iter().map(|r| r.cache_hits).sum();
        let (wall, tuning_wall) = (self.wall, self.tuning_wall);
        let _ = writeln!(
            m,
            "Wall time {wall:.1} s ({tuning_wall:.1} s tuning); {evals} simulations, {hits} cache hits \
             ({:.1} % of candidates), {} distinct points, {:.1} simulations/s.\n",
            100.0 * hits as f64 / (evals + hits).max(1) as f64,
            self.cache.len(),
            evals as f64 / tuning_wall.max(1e-9)
        );
    }

    /// Table III (ours beside the paper's), mean and standard deviation, the rank-sum test.
    fn table3(&self, m: &mut String) {
        let (runs, failed) = (self.runs, self.failed);
        let _ = writeln!(m, "## Table III — best fitness of each run\n");
        let _ = writeln!(
            m,
            "| run | GA (ours) | BOA (ours) | GA (paper) | BOA (paper) |"
        );
        let _ = writeln!(m, "|---:|---:|---:|---:|---:|");
        let ga = horizon_runs::fitness_of(runs, Algo::Ga);
        let boa = horizon_runs::fitness_of(runs, Algo::Boa);
        let ours = |algo: Algo, i: usize| -> String {
            if let Some(r) = runs.iter().find(|r| r.algo == algo && r.run == i) {
                format!("{:.4}", r.fitness)
            } else if failed.iter().any(|f| f.algo == algo && f.run == i) {
                "failed".into()
            } else {
                String::new()
            }
        };
        for i in 0..self.s.runs.max(10) {
            let cell = |v: Option<&f64>| v.map_or("".into(), |x| format!("{x:.4}"));
            let _ = writeln!(
                m,
                "| {} | {} | {} | {} | {} |",
                i + 1,
                ours(Algo::Ga, i),
                ours(Algo::Boa, i),
                cell(paper::TABLE3_GA.get(i)),
                cell(paper::TABLE3_BOA.get(i)),
            );
        }
        let (gm, gs) = mean_std(&ga);
        let (bm, bs) = mean_std(&boa);
        let (pgm, pgs) = mean_std(&paper::TABLE3_GA);
        let (pbm, pbs) = mean_std(&paper::TABLE3_BOA);
        let _ = writeln!(
            m,
            "| mean | {} | {} | {pgm:.4} | {pbm:.4} |\n| std | {} | {} | {pgs:.4} | {pbs:.4} |\n",
            num4(gm),
            num4(bm),
            num4(gs),
            num4(bs)
        );
        if let Some(t) = rank_sum(&boa, &ga) {
            let _ = writeln!(
                m,
                "Wilcoxon rank-sum (Mann–Whitney) test, BOA vs GA: W = {:.1}, U = {:.1}, two-sided p = {:.4} \
                 ({}; {} tied groups). The same test on the paper's Table III: p = {:.2e}.\n",
                t.w,
                t.u,
                t.p_value,
                if t.exact {
                    "exact"
                } else {
                    "normal approximation with tie correction"
                },
                t.tie_groups,
                rank_sum(&paper::TABLE3_BOA, &paper::TABLE3_GA).map_or(f64::NAN, |p| p.p_value),
            );
        }
    }

    /// The failed runs and their reasons.
    fn failures(&self, m: &mut String) {
        if self.failed.is_empty() {
            return;
        }
        let _ = writeln!(
            m,
            "**{} run(s) failed** (no feasible candidate found); the statistics are over the \
             completed runs:\n",
            self.failed.len()
        );
        for f in self.failed {
            let _ = writeln!(
                m,
                "- {} run {} (`run` {} in runs.csv, seed {}): {}",
                f.algo.as_str().to_uppercase(),
                f.run + 1,
                f.run,
                f.seed,
                f.reason
            );
        }
        let _ = writeln!(m);
    }

    /// The horizons found by each method beside the paper's, and the trial-and-error pair.
    fn horizons(&self, m: &mut String) {
        let _ = writeln!(m, "## Horizons found\n");
        let _ = writeln!(m, "| method | best (Np, Nc) | all runs | paper |");
        let _ = writeln!(m, "|---|---|---|---|");
        for (algo, p) in [
            (Algo::Ga, paper::GA_HORIZONS),
            (Algo::Boa, paper::BOA_HORIZONS),
        ] {
            let sm = AlgoSummary::of(self.runs, algo);
            let all: Vec<String> = sm
                .horizons
                .iter()
                .map(|(a, b)| format!("({a}, {b})"))
                .collect();
            let _ = writeln!(
                m,
                "| {} | {} | {} | ({}, {}) |",
                algo.as_str().to_uppercase(),
                match (sm.best_np, sm.best_nc) {
                    (Some(np), Some(nc)) => format!("({np}, {nc})"),
                    _ => "— (no completed run)".into(),
                },
                all.join(" "),
                p.0,
                p.1
            );
        }
        if let Some(t) = self.tae {
            let _ = writeln!(
                m,
                "\nTrial and error (300, 3): J = {:.4} (J_MCA {:.4}, J_com {:.1}).\n",
                t.fitness, t.j_mca, t.j_com
            );
        }
    }

    /// Table IV (ours, then the paper's rows) and the washout's note.
    fn table4(&self, m: &mut String) {
        let _ = writeln!(m, "## Table IV — sensation RMSE and correlation\n");
        let _ = writeln!(
            m,
            "| controller | RMSE ω̂ (rad/s) | CC ω̂ | RMSE f̂ (m/s²) | CC f̂ | workspace violations | median step (µs) |"
        );
        let _ = writeln!(m, "|---|---:|---:|---:|---:|---:|---:|");
        for r in self.table4 {
            let _ = writeln!(
                m,
                "| {} | {:.4} | {} | {:.4} | {} | {} | {:.0} |",
                r.label,
                r.rmse_w_hat,
                opt(r.cc_w_hat),
                r.rmse_f_hat,
                opt(r.cc_f_hat),
                r.workspace_violations,
                r.median_step_us
            );
        }
        for (i, l) in ["TAE (300, 3)", "GA (450, 9)", "BOA (570, 18)"]
            .iter()
            .enumerate()
        {
            let _ = writeln!(
                m,
                "| paper: {l} | {:.4} | {:.4} | {:.4} | {:.4} | | |",
                paper::RMSE_W[i],
                paper::CC_W[i],
                paper::RMSE_F[i],
                paper::CC_F[i]
            );
        }
        if !self.washout_note.is_empty() {
            let _ = writeln!(m, "\n{}", self.washout_note);
        }
    }

    /// BOA's improvements over GA and trial and error, beside the paper's.
    fn improvements(&self, m: &mut String) {
        let find = |p: &str| self.table4.iter().find(|r| r.label.starts_with(p));
        let (Some(t), Some(g), Some(b)) = (find("TAE"), find("GA"), find("BOA")) else {
            return;
        };
        let _ = writeln!(
            m,
            "\nImprovements of BOA (per cent, `100·(old − new)/old`):\n"
        );
        let _ = writeln!(m, "| | ours | paper |\n|---|---:|---:|");
        let rows = [
            (
                "RMSE ω̂ vs GA",
                improvement_percent(g.rmse_w_hat, b.rmse_w_hat),
                paper::IMPROVEMENTS[0],
            ),
            (
                "RMSE ω̂ vs TAE",
                improvement_percent(t.rmse_w_hat, b.rmse_w_hat),
                paper::IMPROVEMENTS[1],
            ),
            (
                "RMSE f̂ vs GA",
                improvement_percent(g.rmse_f_hat, b.rmse_f_hat),
                paper::IMPROVEMENTS[2],
            ),
            (
                "RMSE f̂ vs TAE",
                improvement_percent(t.rmse_f_hat, b.rmse_f_hat),
                paper::IMPROVEMENTS[3],
            ),
        ];
        for (l, o, p) in rows {
            let _ = writeln!(m, "| {l} | {o:.2} | {p:.2} |");
        }
    }
}

/// The links to the figures.
fn figures_md(m: &mut String) {
    let _ = writeln!(m, "\n## Figures\n");
    for (f, cap) in [
        (
            "fig2_convergence.svg",
            "Fig. 2 — convergence (best fitness per iteration, every run)",
        ),
        (
            "fig3_boxplot.svg",
            "Fig. 3 — box plot of the best fitness of the runs",
        ),
        (
            "fig4_reference.svg",
            "Fig. 4 — the vehicle signals (reference)",
        ),
        (
            "fig5_sensations.svg",
            "Fig. 5 — sensed pitch rate and specific force",
        ),
        ("fig6_errors.svg", "Fig. 6 — sensation errors"),
        ("fig7_platform.svg", "Fig. 7 — platform motion"),
    ] {
        let _ = writeln!(m, "- [{cap}]({f})");
    }
}
