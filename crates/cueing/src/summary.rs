//! The printed summaries of a run: of a longitudinal run (`mca simulate`,
//! [`longitudinal_summary`]) and of a 6-DoF run (`mca simulate --channels all`): the
//! per-channel table of sensation errors, peaks and safety counts ([`channel_table`]) and the
//! whole summary with its headline, the pose checks and the step time ([`simulate_summary`]).
//! Lines end in `\n`.

use crate::report::{StepTiming, axis_names};
use crate::sixdof::{SixDofRun, ValidatedSixDof};
use crate::{Channel, ChannelDrive, Metrics, Recording, ValidatedConfig};
use std::fmt::Write;
use std::path::Path;

/// `1.2345` or `n/a`.
fn cc(v: Option<f64>) -> String {
    v.map_or("n/a".into(), |v| format!("{v:.4}"))
}

/// The per-channel table of `run`: a header, then one row per channel of [`Channel::ALL`] with
/// the RMSE and CC of the sensed specific force and rotation rate, the peak translation and
/// rotation with their use of the limit (`—` for the half a channel does not have) and the
/// workspace violations, infeasible and envelope steps.
pub fn channel_table(run: &SixDofRun) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<13} {:>11} {:>8} {:>11} {:>8} {:>16} {:>16} {:>5} {:>5} {:>5}",
        "channel",
        "f_hat RMSE",
        "f_hat CC",
        "w_hat RMSE",
        "w_hat CC",
        "peak trans (use)",
        "peak rot (use)",
        "viol",
        "inf",
        "env"
    );
    for c in Channel::ALL {
        let m = run.metrics(c);
        let (t, r) = axis_names(c);
        let peak = |name: Option<&str>, v: f64, u: f64| {
            name.map_or("—".to_string(), |_| format!("{v:.4} ({:.0}%)", 100.0 * u))
        };
        let _ = writeln!(
            s,
            "{:<13} {:>11.5} {:>8} {:>11.5} {:>8} {:>16} {:>16} {:>5} {:>5} {:>5}",
            c.name(),
            m.rmse_f_hat,
            cc(m.cc_f_hat),
            m.rmse_w_hat,
            cc(m.cc_w_hat),
            peak(t, m.peak_x, m.usage_x),
            peak(r, m.peak_theta, m.usage_theta),
            m.workspace_violations,
            m.infeasible_steps,
            m.envelope_steps
        );
    }
    s
}

/// The summary of one 6-DoF run of `cfg` on `scenario` written to `out`: a headline (the
/// washout filter, or the MPC with the longitudinal channel's horizons, solver and reference),
/// the [`channel_table`], the pose checks against the legs' stroke and the step time.
pub fn simulate_summary(
    washout: bool,
    cfg: &ValidatedSixDof,
    scenario: &Recording,
    run: &SixDofRun,
    out: &Path,
) -> String {
    let n = scenario.len();
    let act = cfg.geometry().actuators();
    let l = cfg.channel(Channel::Longitudinal);
    let mut s = if washout {
        format!(
            "{} ({n} samples), 6-DoF classical washout filter\n",
            scenario.name()
        )
    } else {
        format!(
            "{} ({n} samples), 6-DoF MPC, longitudinal Np={} Nc={}, {} solver, {} reference\n",
            scenario.name(),
            l.np(),
            l.nc(),
            l.solver().as_str(),
            l.reference().as_str()
        )
    };
    s.push_str(&channel_table(run));
    let t = StepTiming::of(&run.step_us);
    let _ = writeln!(
        s,
        "pose: {} cartesian violations, {} leg violations; legs {:.4}–{:.4} m (stroke {:.4}–{:.4} m)",
        run.cartesian_violations,
        run.leg_violations,
        run.leg_range.0,
        run.leg_range.1,
        act.min_length,
        act.max_length
    );
    let _ = writeln!(
        s,
        "6-DoF step time median {:.1} us, p90 {:.1} us, p99 {:.1} us, max {:.1} us; wrote {}",
        t.median,
        t.p90,
        t.p99,
        t.max,
        out.display()
    );
    s
}

/// The summary of one longitudinal run of `cfg` on `scenario` with metrics `m`, written to
/// `out`: a headline (the washout filter, or the MPC's horizons, solver and reference), the
/// sensation errors, the peaks with their use of the limits and the safety counts, the step
/// time.
pub fn longitudinal_summary(
    washout: bool,
    cfg: &ValidatedConfig,
    scenario: &ChannelDrive,
    m: &Metrics,
    out: &Path,
) -> String {
    let mut s = if washout {
        format!(
            "{} ({} samples), classical washout filter\n",
            scenario.name(),
            scenario.len()
        )
    } else {
        format!(
            "{} ({} samples), Np={} Nc={}, {} solver, {} reference\n",
            scenario.name(),
            scenario.len(),
            cfg.np(),
            cfg.nc(),
            cfg.solver().as_str(),
            cfg.reference().as_str()
        )
    };
    let _ = writeln!(
        s,
        "RMSE w_hat {:.5} rad/s (CC {}), RMSE f_hat {:.5} m/s^2 (CC {})",
        m.rmse_w_hat,
        cc(m.cc_w_hat),
        m.rmse_f_hat,
        cc(m.cc_f_hat)
    );
    let _ = writeln!(
        s,
        "peak |x| {:.4} m ({:.0}%), |v| {:.4} m/s ({:.1}%), |theta| {:.4} rad ({:.0}%); violations {}, infeasible steps {}, envelope steps {}, implausible samples {}, hexapod leg violations {}",
        m.peak_x,
        100.0 * m.usage_x,
        m.peak_v,
        100.0 * m.usage_v,
        m.peak_theta,
        100.0 * m.usage_theta,
        m.workspace_violations,
        m.infeasible_steps,
        m.envelope_steps,
        m.implausible_samples,
        m.hexapod.as_ref().map_or(0, |h| h.violations)
    );
    let _ = writeln!(
        s,
        "step time median {:.1} us, p99 {:.1} us, max {:.1} us; wrote {}",
        m.step_us.median,
        m.step_us.p99,
        m.step_us.max,
        out.display()
    );
    s
}
