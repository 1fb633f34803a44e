//! The leg-space envelope (`mca_cueing::leg_envelope`, `limits = "legs"`): every commanded
//! state is stoppable with every leg inside its stroke. Checked independently: the test
//! integrates the commands itself and simulates each state's braking path densely (sub-samples
//! within every held step) with its own braking policy and the exact inverse kinematics —
//! on the built-in drives, the library drives, garbage input, and a constructed state at the
//! edge moving outwards that the per-channel envelopes let through.

use mca_cueing::channel::Channel;
use mca_cueing::config::WashoutConfig;
use mca_cueing::sixdof::{self, BrakingState, SixDof, SixDofConfig, SixDofStep, ValidatedSixDof};
use mca_cueing::{CueingAlgorithm, MotionCommand, MotionSample, Recording};
use mca_hexapod::{Geometry, Pose};
use proptest::prelude::*;

const DT: f64 = 0.01;
/// Sub-samples per held step of the independent braking simulation.
const SUB: usize = 8;

fn legs(np: usize, nc: usize) -> ValidatedSixDof {
    SixDofConfig::from_toml_str("limits = \"legs\"\n")
        .unwrap()
        .with_horizons(np, nc)
        .validate()
        .unwrap()
}

/// The independent check: its own integration of the commands and its own braking path.
struct Checker {
    g: Geometry,
    dt: f64,
    a_max: [f64; 3],
    dw_max: [f64; 3],
    pos: [f64; 6],
    vel: [f64; 3],
    lo: f64,
    hi: f64,
}

impl Checker {
    fn new(cfg: &ValidatedSixDof) -> Self {
        let (mut a_max, mut dw_max) = ([0.0; 3], [0.0; 3]);
        for c in Channel::ALL {
            let l = cfg.channel(c).limits();
            assert!(
                l.jerk_max.is_none(),
                "the checker brakes without a jerk limit"
            );
            let (t, r) = c.hexapod_axes();
            if let Some(t) = t {
                a_max[t.index()] = l.acceleration_max;
            }
            if let Some(r) = r {
                dw_max[r.index() - 3] = l.rotation_acceleration_max * cfg.dt();
            }
        }
        let act = cfg.geometry().actuators();
        let m = sixdof::STROKE_MARGIN;
        Self {
            g: cfg.geometry().clone(),
            dt: cfg.dt(),
            a_max,
            dw_max,
            pos: [0.0; 6],
            vel: [0.0; 3],
            lo: act.min_length + m,
            hi: act.max_length - m,
        }
    }

    /// The legs at a body-frame pose: inside the true stroke, and (at samples) inside the
    /// checked one.
    fn legs_ok(&self, q: &[f64; 6], sample: bool) -> Result<(), String> {
        let act = self.g.actuators();
        let l = self.g.leg_lengths(&Pose::from_body_axes(q)).unwrap();
        let (lo, hi) = if sample {
            (self.lo - 1e-9, self.hi + 1e-9)
        } else {
            (act.min_length, act.max_length)
        };
        match l.iter().position(|&x| x < lo || x > hi) {
            Some(j) => Err(format!(
                "leg {} = {:.6} m outside [{lo:.6}, {hi:.6}] at {q:?} (sample: {sample})",
                j + 1,
                l[j]
            )),
            None => Ok(()),
        }
    }

    /// One held step from `(q, v)` with accelerations `a` and rates `w`, checked at `SUB`
    /// sub-samples (the last one a sample); returns the state at its end.
    fn held(
        &self,
        q: &[f64; 6],
        v: &[f64; 3],
        a: &[f64; 3],
        w: &[f64; 3],
    ) -> Result<([f64; 6], [f64; 3]), String> {
        let mut end = *q;
        for s in 1..=SUB {
            let tau = self.dt * s as f64 / SUB as f64;
            let mut p = *q;
            for k in 0..3 {
                p[k] += v[k] * tau + 0.5 * a[k] * tau * tau;
                p[3 + k] += w[k] * tau;
            }
            self.legs_ok(&p, s == SUB)?;
            end = p;
        }
        let mut v1 = *v;
        for k in 0..3 {
            v1[k] += a[k] * self.dt;
        }
        Ok((end, v1))
    }

    /// The braking path from the state after a command (pose `q`, speeds `v`, the command's
    /// rates `w`): every axis at its maximum deceleration until rest, densely checked.
    fn stoppable(&self, q: &[f64; 6], v: &[f64; 3], w: &[f64; 3]) -> Result<usize, String> {
        let (mut q, mut v, mut w) = (*q, *v, *w);
        for n in 0..100_000 {
            if v.iter().all(|x| x.abs() <= 1e-12) && w.iter().all(|&x| x == 0.0) {
                return Ok(n);
            }
            let a: [f64; 3] =
                std::array::from_fn(|k| (-v[k] / self.dt).clamp(-self.a_max[k], self.a_max[k]));
            for k in 0..3 {
                w[k] -= w[k].clamp(-self.dw_max[k], self.dw_max[k]);
            }
            (q, v) = self.held(&q, &v, &a, &w)?;
        }
        Err("not at rest after 100 000 braking steps".into())
    }

    /// Check one 6-DoF step: the commanded step itself (densely), the pose against the
    /// algorithm's, and the new state's braking path.
    fn step(&mut self, st: &SixDofStep) -> Result<usize, String> {
        let mut cmd = MotionCommand::default();
        for c in Channel::ALL {
            c.write_command(&st.commands[c.index()], &mut cmd);
        }
        let (q, v) = self.held(&self.pos, &self.vel, &cmd.a, &cmd.w)?;
        (self.pos, self.vel) = (q, v);
        for k in 0..6 {
            if (q[k] - st.pose[k]).abs() > 1e-9 {
                return Err(format!(
                    "pose {k}: {} vs the algorithm's {}",
                    q[k], st.pose[k]
                ));
            }
        }
        self.stoppable(&q, &v, &cmd.w)
    }
}

/// Run `algo` over `drive`, checking every step independently; returns (leg envelope steps,
/// longest braking path).
fn run_checked<A: CueingAlgorithm>(
    algo: &mut SixDof<A>,
    cfg: &ValidatedSixDof,
    drive: &Recording,
) -> Result<(usize, usize), String> {
    let samples: Vec<MotionSample> = drive.samples().collect();
    run_samples(algo, cfg, drive.name(), &samples)
}

fn run_samples<A: CueingAlgorithm>(
    algo: &mut SixDof<A>,
    cfg: &ValidatedSixDof,
    name: &str,
    samples: &[MotionSample],
) -> Result<(usize, usize), String> {
    algo.reset();
    let mut chk = Checker::new(cfg);
    let (mut replaced, mut longest) = (0, 0);
    for (k, s) in samples.iter().enumerate() {
        algo.step(s).map_err(|e| e.to_string())?;
        let st = *algo.last();
        if st.leg_violation {
            return Err(format!("{name} step {k}: leg violation {:?}", st.legs));
        }
        longest = longest.max(chk.step(&st).map_err(|e| format!("{name} step {k}: {e}"))?);
        replaced += usize::from(st.leg_envelope);
    }
    Ok((replaced, longest))
}

/// A recording of samples (uniform, from 0).
fn scenario_of(name: &str, samples: &[MotionSample]) -> Recording {
    let col = |f: &dyn Fn(&MotionSample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    Recording::from_columns(
        name,
        DT,
        0.0,
        [col(&|s| s.a[0]), col(&|s| s.a[1]), col(&|s| s.a[2])],
        [col(&|s| s.w[0]), col(&|s| s.w[1]), col(&|s| s.w[2])],
        [None, None, None],
    )
    .unwrap()
}

fn library() -> Vec<Recording> {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/drives6");
    let mut drives = vec![];
    for split in ["train", "validation"] {
        let mut files: Vec<_> = std::fs::read_dir(dir.join(split))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "csv"))
            .collect();
        files.sort();
        for f in files {
            drives.push(Recording::from_csv_path(&f, DT).unwrap());
        }
    }
    assert_eq!(drives.len(), 6);
    drives
}

/// The built-in drives and the library drives, in legs mode: every commanded state stoppable
/// with every leg inside its stroke by the independent dense check, for the coupled MPC and
/// for the washout (whose per-axis limits alone do not keep the legs in).
#[test]
fn every_drive_is_stoppable_inside_the_strokes() {
    let cfg = legs(300, 3);
    let mut drives = vec![
        Recording::builtin_lap(DT).unwrap(),
        Recording::builtin(DT).unwrap(),
    ];
    drives.extend(library());
    let mut mpc = sixdof::mpc(&cfg).unwrap();
    let mut wo = sixdof::washout(&cfg, &WashoutConfig::default()).unwrap();
    for d in &drives {
        let (replaced, longest) = run_checked(&mut mpc, &cfg, d).unwrap();
        let st = mpc.leg_envelope().unwrap().stats();
        assert_eq!(st.unrecoverable, 0, "{}: {st:?}", d.name());
        assert_eq!(st.interventions, replaced, "{}", d.name());
        eprintln!(
            "{} mpc: {st:?}, longest braking path {longest} steps",
            d.name()
        );
        let (replaced, longest) = run_checked(&mut wo, &cfg, d).unwrap();
        let st = wo.leg_envelope().unwrap().stats();
        assert_eq!(st.unrecoverable, 0, "{}: {st:?}", d.name());
        eprintln!(
            "{} washout: {st:?} ({replaced} replaced), longest braking path {longest} steps",
            d.name()
        );
    }
}

/// A state at the edge moving outwards: a pose with a leg 1 mm inside the checked stroke and
/// every axis moving so as to lengthen it is not stoppable (the braking path leaves the
/// stroke), the same pose at rest is, and the verdict agrees with the independent check.
#[test]
fn a_state_at_the_edge_moving_outwards_is_caught() {
    let cfg = legs(60, 3);
    let algo = sixdof::mpc(&cfg).unwrap();
    let env = algo.leg_envelope().unwrap();
    let chk = Checker::new(&cfg);
    let g = cfg.geometry();
    // The longest leg at a heave `z` (body frame).
    let at = |z: f64| {
        let l = g
            .leg_lengths(&Pose::from_body_axes(&[0.0, 0.0, z, 0.0, 0.0, 0.0]))
            .unwrap();
        l.iter().fold(f64::MIN, |a, &b| a.max(b))
    };
    // The sign of heave that lengthens the legs, then the heave where the longest leg is 1 mm
    // inside the checked stroke.
    let up: f64 = if at(0.01) > at(0.0) { 1.0 } else { -1.0 };
    let (mut lo, mut hi) = (0.0, 0.3);
    assert!(at(up * hi) > env.stroke().1);
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if at(up * m) < env.stroke().1 - 1e-3 {
            lo = m;
        } else {
            hi = m;
        }
    }
    let z = up * lo;
    let rest = BrakingState {
        pose: [0.0, 0.0, z, 0.0, 0.0, 0.0],
        ..BrakingState::default()
    };
    assert!(env.check(&rest).unwrap().stoppable);
    chk.stoppable(&rest.pose, &rest.vel, &rest.rate).unwrap();
    let moving = BrakingState {
        vel: [0.0, 0.0, up * 0.2],
        ..rest
    };
    let v = env.check(&moving).unwrap();
    assert!(!v.stoppable, "{v:?}");
    assert!(
        chk.stoppable(&moving.pose, &moving.vel, &moving.rate)
            .is_err()
    );
    // Moving inwards it is.
    let back = BrakingState {
        vel: [0.0, 0.0, -up * 0.2],
        ..rest
    };
    assert!(env.check(&back).unwrap().stoppable);
}

/// A drive that pushes every translation to its own limit at once: in legs mode the washout's
/// per-axis envelopes let the platform leave the strokes — with the leg-space envelope off the
/// legs leave them — and with it on every state is stoppable inside (independent check) and
/// the replaced steps are counted.
#[test]
fn the_envelope_catches_what_the_channel_envelopes_let_through() {
    let cfg = legs(60, 3);
    let n = 600;
    let mut samples = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * DT;
        // Sustained specific force on every translation: the washout's high-pass sends each
        // axis towards its limit together.
        let a = if t < 1.5 { 6.0 } else { 0.0 };
        samples.push(MotionSample {
            t,
            a: [a, a, -a],
            w: [0.6 * a.signum(), 0.6 * a.signum(), 0.6 * a.signum()],
            att: [0.0; 3],
            att_known: [false; 3],
        });
    }
    let drive = scenario_of("edge", &samples);
    let mut wo = sixdof::washout(&cfg, &WashoutConfig::default()).unwrap();
    wo.set_leg_envelope_enabled(false);
    let off = sixdof::run(&mut wo, &drive, &cfg).unwrap();
    assert!(
        off.leg_violations > 0,
        "the drive must push a leg out without the envelope"
    );
    wo.set_leg_envelope_enabled(true);
    let (replaced, _) = run_checked(&mut wo, &cfg, &drive).unwrap();
    assert!(replaced > 0);
    let on = sixdof::run(&mut wo, &drive, &cfg).unwrap();
    assert_eq!(on.leg_violations, 0);
    assert_eq!(on.leg_envelope_steps, replaced);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, ..ProptestConfig::default() })]

    /// Garbage up to 1e12 on every axis, in legs mode, for the coupled MPC and the washout:
    /// no leg violation, and every commanded state stoppable inside the strokes by the
    /// independent dense check.
    #[test]
    fn garbage_leaves_every_state_stoppable(
        rows in proptest::collection::vec(proptest::array::uniform9(crate::sixdof::any_input::wild()), 1..25),
        hold in 1usize..25,
    ) {
        let cfg = legs(60, 3);
        let mut samples = Vec::new();
        for r in &rows {
            for _ in 0..hold {
                samples.push(MotionSample {
                    t: samples.len() as f64 * DT,
                    a: [r[0], r[1], r[2]],
                    w: [r[3], r[4], r[5]],
                    att: [r[6], r[7], r[8]],
                    att_known: [true, true, true],
                });
            }
        }
        let mut mpc = sixdof::mpc(&cfg).unwrap();
        run_samples(&mut mpc, &cfg, "garbage", &samples).map_err(TestCaseError::fail)?;
        let mut wo = sixdof::washout(&cfg, &WashoutConfig::default()).unwrap();
        run_samples(&mut wo, &cfg, "garbage", &samples).map_err(TestCaseError::fail)?;
        prop_assert_eq!(wo.leg_envelope().unwrap().stats().unrecoverable, 0);
    }
}

/// The bound between samples is below the stroke margin on both geometries' legs-mode
/// defaults (so the checked stroke `[L_min + m, L_max − m]` also keeps the continuous path
/// inside the true stroke), and matches its formula recomputed here.
#[test]
fn the_bound_between_samples_is_inside_the_margin() {
    for platform in ["midsize", "simona"] {
        let cfg =
            SixDofConfig::from_toml_str(&format!("limits = \"legs\"\nplatform = \"{platform}\"\n"))
                .unwrap()
                .validate()
                .unwrap();
        let algo = sixdof::mpc(&cfg).unwrap();
        let env = algo.leg_envelope().unwrap();
        let g = cfg.geometry();
        let r_b = g
            .platform_joints()
            .iter()
            .map(|b| (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt())
            .fold(0.0, f64::max);
        let (mut t2, mut w) = (0.0, 0.0);
        for c in Channel::ALL {
            let l = cfg.channel(c).limits();
            let (ta, ra) = c.hexapod_axes();
            if ta.is_some() {
                let d = l.velocity_max * DT / 2.0 + l.acceleration_max * DT * DT / 8.0;
                t2 += d * d;
            }
            if ra.is_some() {
                w += l.rotation_rate_max;
            }
        }
        let expected: f64 = f64::sqrt(t2) + r_b * w * DT / 2.0;
        eprintln!("{platform}: δ̄ = {:.3} mm", 1e3 * env.between_samples());
        assert!((env.between_samples() - expected).abs() < 1e-12);
        assert!(env.between_samples() < sixdof::STROKE_MARGIN, "{platform}");
        // The box needs no leg envelope (the per-channel envelopes and the certificate).
        let boxed = SixDofConfig::from_toml_str(&format!("platform = \"{platform}\"\n"))
            .unwrap()
            .validate()
            .unwrap();
        assert!(sixdof::mpc(&boxed).unwrap().leg_envelope().is_none());
    }
}

/// A legs-mode 6-DoF step allocates nothing, the leg-space envelope's checks and
/// interventions included (the washout on the drive the envelope must catch, and the coupled
/// MPC on the lap).
#[test]
fn a_supervised_step_allocates_nothing() {
    use mca_test_support::alloc::allocations_in;
    let cfg = legs(60, 3);
    let edge: Vec<MotionSample> = (0..400)
        .map(|k| {
            let a = if k < 150 { 6.0 } else { 0.0 };
            MotionSample {
                t: k as f64 * DT,
                a: [a, a, -a],
                w: [0.6 * a.signum(); 3],
                att: [0.0; 3],
                att_known: [false; 3],
            }
        })
        .collect();
    let mut wo = sixdof::washout(&cfg, &WashoutConfig::default()).unwrap();
    wo.step(&edge[0]).unwrap();
    let (replaced, n) = allocations_in(|| {
        let mut replaced = 0;
        for s in &edge[1..] {
            wo.step(s).unwrap();
            replaced += usize::from(wo.last().leg_envelope);
        }
        replaced
    });
    assert!(replaced > 0, "the envelope never acted");
    assert_eq!(n, 0, "washout: {n} allocations");
    let lap: Vec<MotionSample> = Recording::builtin_lap(DT)
        .unwrap()
        .samples()
        .take(1500)
        .collect();
    let mut mpc = sixdof::mpc(&cfg).unwrap();
    mpc.step(&lap[0]).unwrap();
    mpc.step(&lap[1]).unwrap();
    let ((), n) = allocations_in(|| {
        for s in &lap[2..] {
            mpc.step(s).unwrap();
        }
    });
    assert_eq!(n, 0, "coupled MPC: {n} allocations");
}
