//! The 6-DoF MPC with the certified box (`limits = "box"`, the shipped default) against the
//! coupled QP with leg-length constraints (`limits = "legs"`) on some drives: stroke use,
//! fidelity per channel, violations, the coupled QP's re-solves and fallbacks, step times.
//!
//! ```text
//! cargo run --release -p mca-cueing --example legs_vs_box -- [--np N --nc N] [--legs FILE.toml] \
//!     [--leg-envelope-off] builtin-lap | DRIVE.csv ...
//! ```
//!
//! Legs mode is reported twice, with the leg-space envelope (`legs`) and, for its cost, with
//! it switched off (`legs-` ; its commands are then not supervised), when `--leg-envelope-off`
//! is given.

use mca_cueing::Recording;
use mca_cueing::channel::Channel;
use mca_cueing::sixdof::{self, SixDofConfig, SixDofRun, ValidatedSixDof};
use mca_hexapod::{Geometry, Pose};

fn usage(r: &SixDofRun, g: &Geometry) -> (f64, f64) {
    // Range used over the whole stroke, and the largest one-sided use from neutral.
    let act = g.actuators();
    let (lo, hi) = r.leg_range;
    let n = g.leg_lengths(&Pose::NEUTRAL).unwrap();
    let mut side = 0.0f64;
    for l in &r.legs {
        for j in 0..6 {
            let u = if l[j] >= n[j] {
                (l[j] - n[j]) / (act.max_length - n[j])
            } else {
                (n[j] - l[j]) / (n[j] - act.min_length)
            };
            side = side.max(u);
        }
    }
    ((hi - lo) / (act.max_length - act.min_length), side)
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[((v.len() as f64 - 1.0) * p).round() as usize]
}

/// The calling thread's CPU time (s; `CLOCK_THREAD_CPUTIME_ID`): what a step costs on the
/// CPU, without the time the thread waited for a core (the machine is shared).
fn thread_cpu() -> f64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// A second pass over the drive (controllers reset) timing every step by the wall clock and
/// by the thread's CPU clock: `(wall µs, CPU µs)` per step.
fn timed_pass(
    algo: &mut sixdof::SixDof<mca_cueing::MpcCueing>,
    drive: &Recording,
) -> (Vec<f64>, Vec<f64>) {
    algo.reset();
    let (mut wall, mut cpu) = (
        Vec::with_capacity(drive.len()),
        Vec::with_capacity(drive.len()),
    );
    for k in 0..drive.len() {
        let s = drive.sample(k);
        let (t, c) = (std::time::Instant::now(), thread_cpu());
        algo.step(&s).unwrap();
        cpu.push((thread_cpu() - c) * 1e6);
        wall.push(t.elapsed().as_secs_f64() * 1e6);
    }
    (wall, cpu)
}

fn report(name: &str, cfg: &ValidatedSixDof, drive: &Recording, envelope_on: bool) {
    let t = std::time::Instant::now();
    let mut algo = sixdof::mpc(cfg).unwrap();
    algo.set_leg_envelope_enabled(envelope_on);
    let setup = t.elapsed().as_secs_f64() * 1e3;
    for (i, c) in Channel::ALL.iter().enumerate() {
        if cfg.channel(*c).reference() == mca_cueing::ReferenceMode::Preview {
            algo.channels_mut()[i]
                .load_preview(&drive.channel(*c).unwrap())
                .unwrap();
        }
    }
    let r = sixdof::run(&mut algo, drive, cfg).unwrap();
    let g = cfg.geometry();
    let (range, side) = usage(&r, g);
    let stats = algo.coupler().map(|c| c.stats());
    let env_stats = algo.leg_envelope().map(|e| e.stats());
    let (mut wall, mut cpu) = timed_pass(&mut algo, drive);
    let skip = wall.len().min(500);
    let (mut wall, mut cpu) = (wall.split_off(skip), cpu.split_off(skip));
    let (p50, p99) = (pct(&mut wall, 0.5), pct(&mut wall, 0.99));
    let (c50, c99, cmax) = (pct(&mut cpu, 0.5), pct(&mut cpu, 0.99), pct(&mut cpu, 1.0));
    let infeasible: usize = r.metrics.iter().map(|m| m.infeasible_steps).sum();
    let envelope: usize = r.metrics.iter().map(|m| m.envelope_steps).sum();
    println!(
        "{:<40} {:<5} legs {:.4}–{:.4} m  range {:5.1} %  one-sided {:5.1} %  leg viol {}  cart viol {}  \
         infeasible {}  envelope {}  step wall p50 {:.1} µs p99 {:.1} µs  CPU p50 {:.1} µs p99 {:.1} µs max {:.1} µs  set-up {:.0} ms",
        drive.name(),
        name,
        r.leg_range.0,
        r.leg_range.1,
        100.0 * range,
        100.0 * side,
        r.leg_violations,
        r.cartesian_violations,
        infeasible,
        envelope,
        p50,
        p99,
        c50,
        c99,
        cmax,
        setup
    );
    if let Some(s) = stats {
        println!("{:<40} {:<5} {:?}", "", name, s);
    }
    if let Some(s) = env_stats {
        println!(
            "{:<40} {:<5} leg envelope: {:?}, steps replaced {}, between samples δ̄ = {:.2} mm",
            "",
            name,
            s,
            r.leg_envelope_steps,
            1e3 * algo.leg_envelope().map_or(0.0, |e| e.between_samples())
        );
    }
    for c in Channel::ALL {
        let m = r.metrics(c);
        let cc = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.3}"));
        println!(
            "{:<40} {:<5} {:<12} f̂ RMSE {:.4} CC {:>6}  ω̂ RMSE {:.5} CC {:>6}",
            "",
            name,
            c.name(),
            m.rmse_f_hat,
            cc(m.cc_f_hat),
            m.rmse_w_hat,
            cc(m.cc_w_hat)
        );
    }
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut take = |flag: &str| -> Option<String> {
        let i = args.iter().position(|a| a == flag)?;
        let v = args.get(i + 1).cloned();
        args.drain(i..(i + 2).min(args.len()));
        v
    };
    let np = take("--np").map(|v| v.parse::<usize>().unwrap());
    let nc = take("--nc").map(|v| v.parse::<usize>().unwrap());
    let legs_file = take("--legs");
    let off = args.iter().position(|a| a == "--leg-envelope-off");
    if let Some(i) = off {
        args.remove(i);
    }
    let mut boxed = SixDofConfig::default();
    let mut legs = match legs_file {
        Some(f) => SixDofConfig::from_toml_path(f).unwrap(),
        None => SixDofConfig::from_toml_str("limits = \"legs\"\n").unwrap(),
    };
    if let (Some(np), Some(nc)) = (np, nc) {
        boxed = boxed.with_horizons(np, nc);
        legs = legs.with_horizons(np, nc);
    }
    let (b, l) = (boxed.validate().unwrap(), legs.validate().unwrap());
    for d in &args {
        let drive = if d == "builtin-lap" {
            Recording::builtin_lap(b.dt()).unwrap()
        } else {
            Recording::from_csv_path(d, b.dt()).unwrap()
        };
        report("box", &b, &drive, true);
        report("legs", &l, &drive, true);
        if off.is_some() {
            report("legs-", &l, &drive, false);
        }
    }
}
