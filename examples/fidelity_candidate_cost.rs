//! What one weight-tuning candidate costs: scores a few weight
//! vectors of the fidelity objective over the training drives (`data/drives/train`), once with
//! the shared template (the weight-only search: prediction, constraint rows and presolve built
//! once) and once building every controller from scratch, and prints the wall time per
//! candidate and the scores (equal in both).
//!
//! Then it breaks the per-sample cost of one candidate (the first point, built from the
//! template) down into its parts, each the best of 5 passes over all drives (docs/performance.md,
//! "Per-step cost of the closed loop"): the whole closed loop (`ClosedLoop::run`), the
//! controller's `step` alone, what the runner adds around it (its own reference generator,
//! the plant simulation, the trajectory, the step timing), what the candidate's run
//! (`run_closed_loop`: the platform with one active channel, its hexapod check in every step)
//! and the metrics add, and, replayed in isolation, the reference generator, the safety
//! envelope and the plant simulation.
//!
//! `cargo run --release --example fidelity_candidate_cost [-- NP NC]`
//! (base: `reference = "decay"`, `decay_tau = 1e6`, `decay_tau_w = 0.05`,
//! `limits.tilt_rate_max = 3 °/s`; default horizons 570 × 18).

use mca::cueing::controller::CueingTemplate;
use mca::cueing::{Channel, Recording};
use mca::cueing::{
    ChannelDrive, ClosedLoop, CueingAlgorithm, CueingConfig, Envelope, McaPlant, Metrics, PlantSim,
    ReferenceGenerator, ReferenceMode, Trajectory, ValidatedConfig, VestibularModels,
    run_closed_loop,
};
use mca::tuning::fidelity::{Candidate, FidelityProblem, FidelitySettings, Param};
use std::time::Instant;

/// The shortest of `reps` timings of `f` (s).
fn best(reps: usize, mut f: impl FnMut() -> Res<()>) -> Res<f64> {
    let mut t = f64::INFINITY;
    for _ in 0..reps {
        let start = Instant::now();
        f()?;
        t = t.min(start.elapsed().as_secs_f64());
    }
    Ok(t)
}

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn main() -> Res<()> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (np, nc) = (
        args.first().copied().unwrap_or(570),
        args.get(1).copied().unwrap_or(18),
    );
    let mut base = CueingConfig {
        np,
        nc,
        reference: ReferenceMode::Decay,
        decay_tau: 1e6,
        decay_tau_w: Some(0.05),
        ..CueingConfig::default()
    };
    base.limits.tilt_rate_max = Some(3f64.to_radians());
    let mut drives = Vec::new();
    let mut paths: Vec<_> = std::fs::read_dir("data/drives/train")?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    paths.sort();
    for p in &paths {
        drives.push(Recording::from_csv_path(p, base.dt)?.channel(Channel::Longitudinal)?);
    }
    let samples: usize = drives.iter().map(ChannelDrive::len).sum();
    let s = FidelitySettings::default();
    let weights = vec![
        Param::log("weights.rotation_rate", 1e-2, 1e4),
        Param::log("weights.w_tilt", 1e-3, 1e4),
    ];
    let shared = FidelityProblem::new(
        Candidate::Mpc(base.clone()),
        weights.clone(),
        drives.clone(),
        s,
    )?;
    let mut pinned = weights;
    pinned.push(Param::integer("np", np, np));
    let fresh = FidelityProblem::new(Candidate::Mpc(base), pinned, drives, s)?;
    println!(
        "{} training drives, {samples} samples, Np = {np}, Nc = {nc}",
        paths.len()
    );
    let points = [[2.5, 1.0], [0.0, 2.0], [1.0, -1.0], [3.0, 3.0]];
    for (name, p, with_np) in [("template", &shared, false), ("fresh", &fresh, true)] {
        score_points(name, p, &points, with_np.then_some(np))?;
    }
    // The breakdown of one candidate (points[0], from the template).
    let Candidate::Mpc(c) = shared.candidate(&points[0])? else {
        unreachable!("an MPC candidate")
    };
    let t = Breakdown::measure(&c.validate()?, shared.drives(), 5)?;
    t.print(samples);
    Ok(())
}

/// Scores `points` on `p` (each with `np` appended when the problem pins it) and prints the
/// wall time per candidate and the scores.
fn score_points(
    name: &str,
    p: &FidelityProblem,
    points: &[[f64; 2]],
    np: Option<usize>,
) -> Res<()> {
    let start = Instant::now();
    let mut out = Vec::new();
    for x in points {
        let mut v = x.to_vec();
        if let Some(np) = np {
            v.push(np as f64);
        }
        let sc = p.score(&v)?;
        out.push(if sc.accepted() {
            format!("{:.4}+{:.4}", sc.e_f, sc.e_w)
        } else {
            "rejected".to_string()
        });
    }
    let per = start.elapsed().as_secs_f64() / points.len() as f64;
    println!(
        "{name:>8}: {:.3} s per candidate; scores {}",
        per,
        out.join(", ")
    );
    Ok(())
}

/// The best-of-`reps` wall times (s, over all drives) of the parts of one candidate.
struct Breakdown {
    reps: usize,
    setup: f64,
    closed: f64,
    step: f64,
    checks: f64,
    metrics: f64,
    reference: f64,
    envelope: f64,
    sim: f64,
}

impl Breakdown {
    fn measure(cfg: &ValidatedConfig, drives: &[ChannelDrive], reps: usize) -> Res<Self> {
        let template = CueingTemplate::new(cfg)?;
        let mut mpc = template.controller(cfg)?;
        let setup = best(reps, || {
            std::hint::black_box(template.controller(cfg)?);
            Ok(())
        })?;
        let cl = ClosedLoop::from_config(cfg)?;
        let mut trajs = Vec::new();
        let closed = best(reps, || {
            trajs.clear();
            for d in drives {
                trajs.push(cl.run(&mut mpc, d)?);
            }
            Ok(())
        })?;
        let step = best(reps, || {
            for d in drives {
                mpc.reset();
                for s in d.samples() {
                    std::hint::black_box(mpc.step(&s)?);
                }
            }
            Ok(())
        })?;
        // The candidate's run: the closed loop on the platform with one active channel, its
        // pose check in every step, and the metrics.
        let platform = best(reps, || {
            for d in drives {
                std::hint::black_box(run_closed_loop(&mut mpc, d, cfg)?);
            }
            Ok(())
        })?;
        let checks = platform - closed;
        let metrics = best(reps, || {
            for t in &trajs {
                std::hint::black_box(Metrics::compute(t, cfg.limits()));
            }
            Ok(())
        })?;
        let (reference, envelope, sim) = Self::replayed(cfg, drives, &trajs, reps)?;
        Ok(Self {
            reps,
            setup,
            closed,
            step,
            checks,
            metrics,
            reference,
            envelope,
            sim,
        })
    }

    /// The reference generator, the safety envelope and the plant simulation replayed alone.
    fn replayed(
        cfg: &ValidatedConfig,
        drives: &[ChannelDrive],
        trajs: &[Trajectory],
        reps: usize,
    ) -> Res<(f64, f64, f64)> {
        let v = cfg.vestibular();
        let models = VestibularModels::from_presets(v.otolith, v.canal);
        let reference = best(reps, || {
            for d in drives {
                let mut r = ReferenceGenerator::new(&models, *cfg.scaling(), cfg.dt())?
                    .with_plausibility(*cfg.plausible());
                for s in d.samples() {
                    std::hint::black_box(r.step(&s)?);
                }
            }
            Ok(())
        })?;
        let envelope = best(reps, || {
            for t in trajs {
                let mut env = Envelope::new(cfg.limits(), cfg.dt());
                for k in 0..t.len() {
                    let (u, changed) = env.filter([t.a_x_cmd[k], t.w_pitch_cmd[k]]);
                    std::hint::black_box(changed);
                    env.commit(u);
                }
            }
            Ok(())
        })?;
        let plant = McaPlant::new(&models, cfg.dt())?;
        let sim = best(reps, || {
            for t in trajs {
                let mut sim = PlantSim::new(plant.discrete());
                let mut y = [0.0; mca::cueing::plant::NY];
                for k in 0..t.len() {
                    let u = [t.a_x_cmd[k], t.w_pitch_cmd[k]];
                    sim.output(&u, &mut y);
                    sim.advance(&u);
                }
                std::hint::black_box(y);
            }
            Ok(())
        })?;
        Ok((reference, envelope, sim))
    }

    fn print(&self, samples: usize) {
        let us = |s: f64| s * 1e6 / samples as f64;
        println!(
            "per-sample cost of one candidate (best of {}, {samples} samples):",
            self.reps
        );
        println!(
            "  closed loop (ClosedLoop::run)     {:6.3} µs",
            us(self.closed)
        );
        println!(
            "    controller step (MpcCueing)     {:6.3} µs",
            us(self.step)
        );
        println!(
            "    runner around it                {:6.3} µs",
            us(self.closed - self.step)
        );
        println!(
            "  platform + metrics (run_closed_loop − ClosedLoop::run) {:6.3} µs",
            us(self.checks)
        );
        println!(
            "    of which the metrics            {:6.3} µs",
            us(self.metrics)
        );
        println!(
            "  set-up (controller from template) {:6.3} µs  ({:.2} ms per candidate)",
            us(self.setup),
            self.setup * 1e3
        );
        println!(
            "  candidate total                   {:6.3} µs",
            us(self.closed + self.checks + self.setup)
        );
        println!("  parts replayed alone (in the controller step and the runner, each once):");
        println!(
            "    reference generator             {:6.3} µs",
            us(self.reference)
        );
        println!(
            "    safety envelope filter + commit {:6.3} µs",
            us(self.envelope)
        );
        println!(
            "    plant simulation (output, step) {:6.3} µs",
            us(self.sim)
        );
    }
}
