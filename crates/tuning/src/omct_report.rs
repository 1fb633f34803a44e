//! The OMCT's reports as text: `omct.csv` ([`omct_csv`], one row per test, algorithm and
//! frequency), the warning that a limit acted ([`limit_warning`]) and the summary of
//! `mca omct` ([`summary`]: each algorithm, then one table per direct and cross-coupling test).

use crate::omct::{Axis, OmctReport, OmctSettings, OmctTest};
use mca_cueing::Channel;
use std::fmt::Write;
use std::path::Path;

/// An algorithm measured: its label, report and wall time (s).
#[derive(Clone, Copy, Debug)]
pub struct Measured<'a> {
    /// The algorithm's label (`mpc`, `washout`, `mpc (preview)`, …).
    pub label: &'a str,
    /// Its report on every channel tested.
    pub report: &'a OmctReport,
    /// Its wall time (s).
    pub seconds: f64,
}

/// The columns of `omct.csv`.
pub const OMCT_CSV_COLUMNS: &str = "test,algorithm,frequency_rad_s,gain,gain_db,phase_deg,\
    distortion,settling,re,im,input,amplitude,limited_steps,peak_limit_usage,peak_limit,\
    envelope_steps,infeasible_steps,workspace_violations,channel";

/// `omct.csv`: the header [`OMCT_CSV_COLUMNS`], then one row per point of each report in
/// order (floats in `{:e}` form; the gain in dB and the phase to 4 decimals, empty when
/// undefined; the run's columns `NaN`/0 for a point without a run).
pub fn omct_csv(reports: &[Measured<'_>]) -> Vec<u8> {
    let mut w = String::new();
    let _ = writeln!(w, "{OMCT_CSV_COLUMNS}");
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:e}"));
    for m in reports {
        let r = m.report;
        for p in &r.points {
            let run = r.run_of(p);
            let _ = writeln!(
                w,
                "{},{},{},{:e},{},{},{},{},{:e},{:e},{},{},{},{},{},{},{},{},{}",
                p.test.id(),
                m.label,
                p.frequency,
                p.gain,
                if p.gain > 0.0 {
                    format!("{:.4}", p.gain_db())
                } else {
                    String::new()
                },
                p.phase_deg.map_or(String::new(), |v| format!("{v:.4}")),
                opt(p.distortion),
                opt(p.settling),
                p.re,
                p.im,
                p.test.input().as_str(),
                run.map_or(f64::NAN, |x| x.amplitude),
                run.map_or(0, |x| x.limited_steps),
                run.map_or(f64::NAN, |x| x.peak_limit_usage),
                run.and_then(|x| x.peak_limit.clone()).unwrap_or_default(),
                run.map_or(0, |x| x.envelope_steps),
                run.map_or(0, |x| x.infeasible_steps),
                run.map_or(0, |x| x.workspace_violations),
                p.test.channel(),
            );
        }
    }
    w.into_bytes()
}

/// The warning (`warning: omct: LABEL: a limit acted …`) when a limit acted in some of the
/// runs of `m`: their points are describing functions of the amplitude; `None` when none did.
pub fn limit_warning(m: &Measured<'_>) -> Option<String> {
    let r = m.report;
    let limited: Vec<_> = r.runs.iter().filter(|x| x.limited_steps > 0).collect();
    let first = limited.first()?;
    let window: usize = limited.iter().map(|x| x.plan.analysis).sum();
    let steps: usize = limited.iter().map(|x| x.limited_steps).sum();
    Some(format!(
        "warning: omct: {}: a limit acted in {} of {} runs ({steps} of their {window} \
         analysed steps; e.g. its limit `{}` acted in the {} run at the input frequency \
         ω = {:.4} rad/s): those points are describing functions of the amplitude, not \
         the linear response; lower the input's amplitude (--{}-amplitude) to measure \
         the linear one",
        m.label,
        limited.len(),
        r.runs.len(),
        first.peak_limit.as_deref().unwrap_or("a limit"),
        first.input.as_str(),
        first.frequency,
        first.input.as_str(),
    ))
}

/// What the summary is of: the channels, the tests, the settings and axes measured, the total
/// wall time (s) and the output directory.
#[derive(Clone, Copy, Debug)]
pub struct SummaryOf<'a> {
    /// The channels tested.
    pub channels: &'a [Channel],
    /// The tests of those channels.
    pub tests: &'a [OmctTest],
    /// The settings (frequencies, amplitudes).
    pub settings: &'a OmctSettings,
    /// The axes driven.
    pub axes: &'a [Axis],
    /// The total wall time (s).
    pub elapsed: f64,
    /// The output directory.
    pub out: &'a Path,
}

/// The summary of `mca omct` (lines ending in `\n`): a headline, one line per algorithm
/// (linear or not, the peak limit use, the largest distortion and settling), then for each
/// direct and cross-coupling test its description and a table of gain and phase per
/// frequency and algorithm (`—` where undefined).
pub fn summary(reports: &[Measured<'_>], of: &SummaryOf<'_>) -> String {
    let join = |v: Vec<String>| v.join(", ");
    let mut s = String::new();
    let _ = writeln!(
        s,
        "OMCT of {} on the {} channel{} at {} frequencies (amplitudes {}) in {:.1} s → {}",
        join(reports.iter().map(|m| m.label.to_string()).collect()),
        join(of.channels.iter().map(|c| c.name().to_string()).collect()),
        if of.channels.len() > 1 { "s" } else { "" },
        of.settings.frequencies.len(),
        join(
            of.axes
                .iter()
                .map(|&x| format!("{} {} {}", x.as_str(), of.settings.amplitude(x), x.unit()))
                .collect()
        ),
        of.elapsed,
        of.out.display()
    );
    for m in reports {
        let r = m.report;
        let peak = r
            .runs
            .iter()
            .max_by(|x, y| x.peak_limit_usage.total_cmp(&y.peak_limit_usage));
        let _ = writeln!(
            s,
            "  {}: {:.1} s, {}, peak limit use {:.2}{}, max distortion {:.1e}, max settling {:.1e}",
            m.label,
            m.seconds,
            if r.is_linear() {
                "linear (no limit acted)"
            } else {
                "LIMITS ACTED (describing function)"
            },
            peak.map_or(0.0, |p| p.peak_limit_usage),
            peak.and_then(|p| p.peak_limit.as_ref())
                .map_or(String::new(), |l| format!(" ({l})")),
            r.max_distortion(),
            r.max_settling()
        );
    }
    for &test in of.tests.iter().filter(|t| !t.is_sensed()) {
        s.push_str(&test_table(reports, test, of.settings));
    }
    s
}

/// One test's table of the summary: a blank line, its description, the header and a row per
/// frequency.
fn test_table(reports: &[Measured<'_>], test: OmctTest, settings: &OmctSettings) -> String {
    let mut s = format!("\n{}\n", test.description());
    let mut head = String::from("| ω (rad/s) |");
    let mut rule = String::from("|---:|");
    for m in reports {
        head.push_str(&format!(" {} gain | phase (°) |", m.label));
        rule.push_str("---:|---:|");
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for (i, w) in settings.frequencies.iter().enumerate() {
        let mut row = format!("| {w:.3} |");
        for m in reports {
            match m.report.point(test, i) {
                Some(p) => row.push_str(&format!(
                    " {:.4} | {} |",
                    p.gain,
                    p.phase_deg.map_or("—".into(), |v| format!("{v:.1}"))
                )),
                None => row.push_str(" — | — |"),
            }
        }
        let _ = writeln!(s, "{row}");
    }
    s
}
