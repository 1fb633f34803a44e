//! Runs the paper's three horizon pairs — trial-and-error (300, 3), GA (450, 9) and BOA (570, 18)
//! — on the built-in 35 s drive and prints a Table IV-style comparison (RMSE and correlation
//! coefficient of the sensed pitch rate and the sensed specific force), with the workspace use
//! and the per-step time.
//!
//! `cargo run --release --example cueing_builtin [-- --preview] [-- --clarabel]`

use mca::cueing::{Channel, Recording};
use mca::cueing::{CueingConfig, ReferenceMode, SolverKind, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let reference = if args.iter().any(|a| a == "--preview") {
        ReferenceMode::Preview
    } else {
        ReferenceMode::Constant
    };
    let solver = if args.iter().any(|a| a == "--clarabel") {
        SolverKind::Clarabel
    } else {
        SolverKind::Native
    };
    // The paper's controller (the study's fixed weights, no tilt split): Table IV's comparison.
    let base = CueingConfig {
        reference,
        solver,
        ..CueingConfig::paper()
    };
    let scenario = Recording::builtin(base.dt)?.channel(Channel::Longitudinal)?;
    println!(
        "built-in 35 s drive, {} samples, reference = {}, solver = {}",
        scenario.len(),
        reference.as_str(),
        solver.as_str()
    );
    println!(
        "{:<16} {:>9} {:>9} {:>9} {:>9} {:>7} {:>7} {:>7} {:>6} {:>6} {:>9} {:>9}",
        "method (Np,Nc)",
        "RMSE w^",
        "CC w^",
        "RMSE f^",
        "CC f^",
        "|x|/max",
        "|v|/max",
        "|th|/max",
        "viol",
        "infeas",
        "med us",
        "total ms"
    );
    for (label, np, nc) in [("TAE", 300, 3), ("GA", 450, 9), ("BOA", 570, 18)] {
        let cfg = CueingConfig {
            np,
            nc,
            ..base.clone()
        }
        .validate()?;
        let t0 = std::time::Instant::now();
        let sim = simulate(&cfg, &scenario)?;
        let total = t0.elapsed().as_secs_f64() * 1e3;
        let m = &sim.metrics;
        let cc = |c: Option<f64>| c.map_or("n/a".to_string(), |v| format!("{v:.4}"));
        println!(
            "{:<16} {:>9.4} {:>9} {:>9.4} {:>9} {:>7.3} {:>7.3} {:>7.3} {:>6} {:>6} {:>9.1} {:>9.1}",
            format!("{label} ({np},{nc})"),
            m.rmse_w_hat,
            cc(m.cc_w_hat),
            m.rmse_f_hat,
            cc(m.cc_f_hat),
            m.usage_x,
            m.usage_v,
            m.usage_theta,
            m.workspace_violations,
            m.infeasible_steps,
            m.step_us.median,
            total
        );
    }
    println!(
        "paper Table IV: TAE 0.0193/0.8140 0.4278/0.1860, GA 0.0096/0.9545 0.3443/0.4443, BOA 0.0075/0.9720 0.3348/0.5090"
    );
    Ok(())
}
