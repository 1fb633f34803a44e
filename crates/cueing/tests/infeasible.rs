//! Integration tests of the infeasibility fallback of the MPC cueing controller (issue 5,
//! item 3: "it reports infeasible steps and never commands outside the workspace limits").
//!
//! The hard-constrained QP is forced into infeasibility by a vehicle signal far too strong for a
//! small platform seen through a short horizon: ±1 g steps of the vehicle, a 5 cm surge limit, a
//! 1 m/s² acceleration bound and `Np = 10` (0.1 s of look-ahead). The controller drives the
//! platform towards the surge limit and sees it too late to stop in time.
//!
//! For the surge channel the hard problem's feasibility has a closed form: `ẍ = a_x` with
//! `|a_x| ≤ a_max` and no jerk limit, so braking at `a_max` from step `k` on (an admissible input
//! sequence for any `Nc`) minimises every predicted `x_{k+j}` at once,
//! `x_{k+j} = x_k + v_k·j·dt − a_max·(j·dt)²/2` (exact under zero-order hold). The hard problem is
//! infeasible exactly when that braking trajectory leaves `|x| ≤ x_max` at some `j = 1..Np`
//! (pitch, velocity and inputs stay far from their limits here). That is the independent check of
//! the controller's `infeasible` flag.
//!
//! A mirror [`mca_mpc::Mpc`], built the way `MpcCueing::new` builds its own and fed the same
//! `(x_k, u_{k−1}, r_k)`, is the independent record of each step (softened or not, its slack
//! `StepReport::max_slack`, its move); the controller's own report (`StepDiagnostics::
//! max_slack`, the trajectory's `max_slack` column) must agree with it, and the closed loop's
//! own plant simulation gives the realised violations.

use mca_cueing::controller::mpc_weights_and_bounds;
use mca_cueing::{
    CueingAlgorithm, CueingConfig, CueingError, McaPlant, Metrics, MpcCueing, PlatformCommand,
    ReferenceGenerator, Scenario, SolverKind, StepDiagnostics, Trajectory, ValidatedConfig,
    VehicleSample, VestibularModels, run_closed_loop,
};
use mca_mpc::{Backend, Mpc, MpcSettings, Reference, SoftPenalty};

const DT: f64 = 0.01;
const NP: usize = 10;
const NC: usize = 2;
const X_MAX: f64 = 0.05;
const A_MAX: f64 = 1.0;

/// What the mirror MPC reported for one step (`None` in [`Probe::log`]: it returned an error).
#[derive(Clone, Copy, Debug)]
struct Mirror {
    soft: bool,
    max_slack: f64,
    u: [f64; 2],
}

/// `MpcCueing` plus a mirror `Mpc` stepped with the same data, logging both per step.
struct Probe {
    inner: MpcCueing,
    mirror: Mpc,
    reference: ReferenceGenerator,
    u_prev: [f64; 2],
    log: Vec<(StepDiagnostics, Option<Mirror>)>,
}

impl Probe {
    fn new(cfg: &ValidatedConfig) -> Self {
        let v = cfg.vestibular();
        let models = VestibularModels::from_presets(v.otolith, v.canal);
        let plant = McaPlant::new(&models, cfg.dt()).unwrap();
        let (weights, bounds) = mpc_weights_and_bounds(cfg);
        let settings = MpcSettings {
            backend: match cfg.solver() {
                SolverKind::Native => Backend::native(),
                SolverKind::Clarabel => Backend::clarabel(),
            },
            // As `MpcCueing::new`.
            soft: Some(SoftPenalty {
                l1: cfg.weights().slack,
                quadratic: 1.0,
            }),
            ..MpcSettings::default()
        };
        let mirror = Mpc::new(
            &plant.mpc_plant().unwrap(),
            cfg.np(),
            cfg.nc(),
            &weights,
            &bounds,
            &settings,
        )
        .unwrap();
        Self {
            inner: MpcCueing::new(cfg).unwrap(),
            mirror,
            reference: ReferenceGenerator::new(&models, *cfg.scaling(), cfg.dt()).unwrap(),
            u_prev: [0.0; 2],
            log: Vec::new(),
        }
    }
}

impl CueingAlgorithm for Probe {
    fn step(&mut self, s: &VehicleSample) -> Result<PlatformCommand, CueingError> {
        let x0 = self.inner.plant_state().to_vec();
        let [f_ref, w_ref] = self.reference.step(s)?;
        let r = [f_ref, w_ref, 0.0, 0.0, 0.0];
        let mirror = self
            .mirror
            .step(&x0, &self.u_prev, Reference::Constant(&r))
            .ok()
            .map(|o| Mirror {
                soft: o.report.soft,
                max_slack: o.report.max_slack,
                u: [o.u[0], o.u[1]],
            });
        let cmd = self.inner.step(s)?;
        self.u_prev = [cmd.a_x, cmd.w_pitch];
        self.log.push((self.inner.diagnostics(), mirror));
        Ok(cmd)
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.mirror.reset();
        self.reference.reset();
        self.u_prev = [0.0; 2];
        self.log.clear();
    }
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn diagnostics(&self) -> StepDiagnostics {
        self.inner.diagnostics()
    }
}

/// The vehicle: at rest 0.5 s, `+a` for 2 s, coasting 2 s, `−a` for 2 s, coasting 2.5 s.
fn drive(a: f64) -> Scenario {
    let segments = [(50, 0.0), (200, a), (200, 0.0), (200, -a), (250, 0.0)];
    let a_x: Vec<f64> = segments
        .iter()
        .flat_map(|&(n, v)| std::iter::repeat_n(v, n))
        .collect();
    let n = a_x.len();
    Scenario::from_samples("infeasible", DT, 0.0, a_x, vec![0.0; n], None).unwrap()
}

fn config(solver: SolverKind, jerk_max: Option<f64>) -> ValidatedConfig {
    let mut c = CueingConfig {
        dt: DT,
        np: NP,
        nc: NC,
        solver,
        ..CueingConfig::default()
    };
    c.limits.x_max = X_MAX;
    c.limits.a_max = A_MAX;
    c.limits.jerk_max = jerk_max;
    c.validate().unwrap()
}

/// How far the surge limits are out of reach over the horizon from `(x, v)`: the larger of
/// `max_j x_{k+j} − x_max` when braking at `−a_max` (which minimises every `x_{k+j}`) and
/// `max_j −x_max − x_{k+j}` when braking at `+a_max`, over `j = 1..Np`. Positive: no admissible
/// input sequence keeps `|x| ≤ x_max`, the hard QP is infeasible. Negative: each wall alone can
/// be respected; as the walls are 10 cm apart and braking moves the platform at most
/// `a_max·(Np·dt)²/2 = 5 mm` away from coasting over the horizon, one of the two braking
/// sequences then clears both, so the surge limits are feasible.
fn brake_margin(x: f64, v: f64) -> f64 {
    (1..=NP)
        .map(|j| {
            let t = j as f64 * DT;
            let coast = x + v * t;
            let reach = 0.5 * A_MAX * t * t;
            (coast - reach - X_MAX).max(-X_MAX - (coast + reach))
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Largest violation of the state limits `|x| ≤ x_max`, `|v| ≤ v_max`, `|θ| ≤ θ_max` at row
/// `k` (0 if inside).
fn state_violation(tr: &Trajectory, cfg: &ValidatedConfig, k: usize) -> f64 {
    let l = cfg.limits();
    [
        tr.x[k].abs() - l.x_max,
        tr.v[k].abs() - l.v_max,
        tr.theta[k].abs() - l.theta_max,
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// Maximal runs `[start, end]` of consecutive infeasible steps.
fn infeasible_runs(flags: &[bool]) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for (k, &f) in flags.iter().enumerate() {
        match (f, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                runs.push((s, k - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push((s, flags.len() - 1));
    }
    runs
}

/// The checks shared by both backends; returns the runs of infeasible steps.
fn check_run(
    cfg: &ValidatedConfig,
    probe: &Probe,
    tr: &Trajectory,
    m: &Metrics,
) -> Vec<(usize, usize)> {
    let l = cfg.limits();
    let n = tr.len();
    assert_eq!(probe.log.len(), n);

    // (1) Infeasible steps are reported, consistently, and not every step is infeasible.
    let flagged = tr.infeasible.iter().filter(|f| **f).count();
    assert!(flagged > 0, "no step was reported infeasible");
    assert!(flagged < n / 4, "{flagged} of {n} steps infeasible");
    assert_eq!(m.infeasible_steps, flagged);
    for (k, (diag, mirror)) in probe.log.iter().enumerate() {
        assert_eq!(tr.infeasible[k], diag.infeasible, "step {k}");
        // The flag is "the hard QP was not solved" (the mirror needed its softened problem).
        let mirror = mirror.unwrap_or_else(|| panic!("step {k}: even the softened QP failed"));
        assert_eq!(diag.infeasible, mirror.soft, "step {k}: flag vs mirror");
        // The reported slack is the softened problem's (0 on a hard step).
        assert!(
            (diag.max_slack - mirror.max_slack).abs() <= 1e-9 * (1.0 + mirror.max_slack),
            "step {k}: reported slack {} vs mirror {}",
            diag.max_slack,
            mirror.max_slack
        );
        assert_eq!(
            tr.max_slack[k].to_bits(),
            diag.max_slack.to_bits(),
            "step {k}"
        );
        assert!(diag.infeasible || diag.max_slack == 0.0, "step {k}");
        // The command is the MPC's first move (projected onto the box within round-off).
        for (i, &u) in [tr.a_x_cmd[k], tr.w_pitch_cmd[k]].iter().enumerate() {
            let d = (u - mirror.u[i]).abs();
            assert!(
                d <= 1e-6,
                "step {k}, input {i}: command {u} vs MPC {}",
                mirror.u[i]
            );
        }
    }

    // (2) Every command inside the input and rate limits, including the first one from rest.
    let eps = |lim: f64| lim * (1.0 + 1e-12);
    let (mut a_prev, mut w_prev) = (0.0, 0.0);
    for k in 0..n {
        let (a, w) = (tr.a_x_cmd[k], tr.w_pitch_cmd[k]);
        assert!(a.is_finite() && w.is_finite(), "step {k}");
        assert!(a.abs() <= eps(l.a_max), "step {k}: a_x = {a}");
        assert!(w.abs() <= eps(l.w_max), "step {k}: ω = {w}");
        let alpha = (w - w_prev).abs() / DT;
        assert!(alpha <= eps(l.alpha_max), "step {k}: |Δω|/dt = {alpha}");
        if let Some(j) = l.jerk_max {
            let jerk = (a - a_prev).abs() / DT;
            assert!(jerk <= eps(j), "step {k}: |Δa_x|/dt = {jerk}");
        }
        (a_prev, w_prev) = (a, w);
    }
    assert!(m.peak_a_x <= l.a_max && m.peak_w_pitch <= l.w_max);

    // (4) A feasible step keeps the next platform state inside every limit (the hard QP bounds
    // y(k+1)); after an infeasible one the violation stays within the accepted slack.
    for k in 0..n - 1 {
        let viol = state_violation(tr, cfg, k + 1);
        let (_, mirror) = probe.log[k];
        let allowed = mirror.map_or(0.0, |r| r.max_slack);
        assert!(
            viol <= allowed + 1e-9,
            "row {}: violation {viol:e} after step {k} (infeasible: {}, slack {allowed:e})",
            k + 1,
            tr.infeasible[k],
        );
    }
    // The limits really were exceeded (so the check above is not vacuous), and only right after
    // infeasible steps.
    assert!(m.workspace_violations > 0);
    for k in 1..n {
        if state_violation(tr, cfg, k) > 0.0 {
            assert!(
                tr.infeasible[k - 1],
                "row {k} outside after a feasible step"
            );
        }
    }

    // (3) Each infeasible stretch ends; the drive finishes with a long feasible stretch back
    // inside the workspace.
    let runs = infeasible_runs(&tr.infeasible);
    let (_, last) = *runs.last().unwrap();
    assert!(last + 100 < n, "still infeasible at step {last} of {n}");
    for k in n - 100..n {
        assert!(
            !tr.infeasible[k] && state_violation(tr, cfg, k) == 0.0,
            "row {k}"
        );
    }
    runs
}

#[test]
fn infeasible_steps_are_flagged_and_commands_stay_in_bounds() {
    let cfg = config(SolverKind::Native, None);
    let mut probe = Probe::new(&cfg);
    let (tr, m) = run_closed_loop(&mut probe, &drive(10.0), &cfg).expect("no error");
    let runs = check_run(&cfg, &probe, &tr, &m);
    // One stretch when the vehicle accelerates, one when it brakes (each overshooting on its own
    // side), with feasible steps between them.
    assert!(runs.len() >= 2, "runs {runs:?}");
    assert!(runs.iter().any(|&(s, _)| tr.x[s] > 0.0) && runs.iter().any(|&(s, _)| tr.x[s] < 0.0));

    // The flag is exactly the closed-form infeasibility test (ties within 1e-9 m not judged).
    let mut judged = 0;
    for k in 0..tr.len() {
        let margin = brake_margin(tr.x[k], tr.v[k]);
        if margin.abs() > 1e-9 {
            judged += 1;
            assert_eq!(
                tr.infeasible[k],
                margin > 0.0,
                "step {k}: x = {}, v = {}, braking margin {margin:e}",
                tr.x[k],
                tr.v[k]
            );
        }
    }
    assert!(judged + 5 >= tr.len());

    // The softened fallback minimises the peak violation: over each infeasible stretch the
    // platform goes no further out than braking at a_max from where the stretch began,
    // |x_s| + v_s²/(2 a_max) (continuous-time peak, which bounds the sampled one).
    for &(s, e) in &runs {
        let (x, v) = (tr.x[s], tr.v[s]);
        let bound = x.abs()
            + if x * v > 0.0 {
                v * v / (2.0 * A_MAX)
            } else {
                0.0
            };
        let peak = (s..=(e + 1).min(tr.len() - 1))
            .map(|k| tr.x[k].abs())
            .fold(0.0, f64::max);
        assert!(peak > X_MAX, "stretch {s}..={e} never left the workspace");
        assert!(
            peak <= bound + 1e-9,
            "stretch {s}..={e}: peak |x| = {peak} beyond the braking bound {bound}"
        );
    }
}

#[test]
fn clarabel_with_a_jerk_limit_falls_back_the_same_way() {
    // A jerk limit makes braking slower still; the closed-form test (which assumes unlimited
    // jerk) is then only a sufficient condition for infeasibility.
    let cfg = config(SolverKind::Clarabel, Some(50.0));
    let mut probe = Probe::new(&cfg);
    let (tr, m) = run_closed_loop(&mut probe, &drive(10.0), &cfg).expect("no error");
    let runs = check_run(&cfg, &probe, &tr, &m);
    assert!(runs.len() >= 2, "runs {runs:?}");
    for k in 0..tr.len() {
        if brake_margin(tr.x[k], tr.v[k]) > 1e-9 {
            assert!(
                tr.infeasible[k],
                "step {k}: provably infeasible, not flagged"
            );
        }
    }
}
