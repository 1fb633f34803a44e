//! Runs the 6-DoF MPC and the 6-DoF classical washout on a 6-DoF drive and prints, per channel,
//! the RMSE and correlation of the sensed specific force and rate, the workspace use and the
//! pose-check counts.
//!
//! `cargo run --release --example sixdof [-- DRIVE.csv] [-- --config SIX.toml]`

use mca::cueing::Recording;
use mca::cueing::channel::Channel;
use mca::cueing::sixdof::{self, SixDofConfig, SixDofRun};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut cfg = SixDofConfig::default();
    let mut drive: Option<String> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--config" => cfg = SixDofConfig::from_toml_path(it.next().ok_or("--config FILE")?)?,
            path => drive = Some(path.to_string()),
        }
    }
    let cfg = cfg.validate()?;
    let scenario = match drive {
        Some(p) => Recording::from_csv_path(&p, cfg.dt())?,
        None => Recording::builtin_lap(cfg.dt())?,
    };
    println!(
        "{}: {} samples, box {:?}",
        scenario.name(),
        scenario.len(),
        cfg.half_widths()
    );
    let mpc = sixdof::simulate(&cfg, &scenario)?;
    let wo = sixdof::run(
        &mut sixdof::washout(&cfg, &Default::default())?,
        &scenario,
        &cfg,
    )?;
    println!(
        "{:<13} {:>9} {:>9} {:>7} {:>7} {:>9} {:>9} {:>7} {:>7}",
        "channel", "f RMSE", "(wo)", "f CC", "(wo)", "w RMSE", "(wo)", "w CC", "(wo)"
    );
    let cc = |v: Option<f64>| v.map_or("—".to_string(), |c| format!("{c:.3}"));
    for c in Channel::ALL {
        let (m, w) = (mpc.metrics(c), wo.metrics(c));
        println!(
            "{:<13} {:>9.4} {:>9.4} {:>7} {:>7} {:>9.5} {:>9.5} {:>7} {:>7}",
            c.name(),
            m.rmse_f_hat,
            w.rmse_f_hat,
            cc(m.cc_f_hat),
            cc(w.cc_f_hat),
            m.rmse_w_hat,
            w.rmse_w_hat,
            cc(m.cc_w_hat),
            cc(w.cc_w_hat)
        );
    }
    for r in [&mpc, &wo] {
        summary(r);
    }
    Ok(())
}

fn summary(r: &SixDofRun) {
    let mut us = r.step_us.clone();
    us.sort_by(f64::total_cmp);
    println!(
        "{}: leg violations {}, cartesian {}, workspace {}, legs {:.4}–{:.4} m, step median {:.2} µs",
        r.algorithm,
        r.leg_violations,
        r.cartesian_violations,
        r.violations(),
        r.leg_range.0,
        r.leg_range.1,
        us[us.len() / 2]
    );
    for c in Channel::ALL {
        let m = r.metrics(c);
        println!(
            "  {:<13} use x {:.2} θ {:.2}, envelope {}, infeasible {}, above threshold {:.2} s",
            c.name(),
            m.usage_x,
            m.usage_theta,
            m.envelope_steps,
            m.infeasible_steps,
            m.time_above_w_threshold
        );
    }
}
