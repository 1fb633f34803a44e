//! Integration tests of the MPC cueing controller's infeasibility fallback and of the safety
//! envelope behind it: it reports infeasible steps and never commands outside the workspace
//! limits.
//!
//! # The contract
//!
//! Every command of [`MpcCueing`] is the hard QP's first move, or the softened fallback's, or
//! the envelope's braking command when both QPs fail, passed through
//! [`mca_cueing::Envelope::filter`]. So
//!
//! * `StepDiagnostics::infeasible` says whether the hard QP was infeasible (the softened QP was
//!   needed): it must equal a mirror [`mca_mpc::Mpc`] fed the same `(x_k, u_{k−1}, r_k)`, and
//!   an exact, independent feasibility test of the hard QP (below);
//! * `StepDiagnostics::envelope` says whether the envelope changed the command: when it is
//!   `false` the command is the mirror's first move (within 1e-6); when it is `true` the command
//!   is inside the admissible intervals of a mirror [`Envelope`] that committed the same
//!   commands, and it is what that mirror envelope makes of the mirror's move;
//! * the platform never leaves its workspace: **zero** violations of `|x| ≤ x_max`,
//!   `|v| ≤ v_max`, `|θ| ≤ θ_max` at every row of the closed loop's own plant simulation, and
//!   every command inside the input and rate limits (and the jerk limit where set).
//!
//! # The drives
//!
//! **Surge**: ±1 g steps of the vehicle, a 5 cm surge limit, a 1 m/s² acceleration bound and
//! `Np = 10`, `Nc = 2` (0.1 s of look-ahead). Without the envelope the controller would drive
//! the platform towards the surge limit, see it too late to stop and the softened fallback would
//! let it overshoot. The envelope keeps the platform stoppable: when the QP's 0.1 s plan would
//! leave the platform too fast to brake before the wall (which the horizon does not see), it
//! brakes instead (`envelope_steps > 0`). From a stoppable state the
//! hard QP is always feasible — braking at `a_max` is the closed-form witness of
//! [`brake_margin`], and the envelope's braking distance is at least that trajectory's
//! overshoot — so the closed-form test judges every step feasible and **no** step is flagged
//! infeasible. The test asserts exactly that (0 infeasible steps, the flag equal to
//! `brake_margin > 0` at every judged step).
//!
//! **Pitch** (the softened fallback still exercised): with `Nc = 2` the hard QP can only plan
//! two pitch-rate moves of at most `α_max·dt` and then hold the rate for the rest of the
//! horizon. If the previous plan reached the pitch limit at the end of its horizon with a held
//! rate `b`, the next step's plan must take `b·dt` off its last predicted pitch, and two braking
//! moves take off at most `(2Np − 1)·α_max·dt·dt`. With Table I's `α_max = 43.63 rad/s²` that
//! covers any `b ≤ 8.3 rad/s > ω_max`, and the hard QP stays recursively feasible; with a slow
//! pitch actuator, `α_max = 2 rad/s²`, only `b ≤ 0.38 rad/s`. A ±10 rad/s vehicle pitch rate
//! (plausible: the guard's bound) then leaves the platform pitching too fast to stop within two
//! moves, the hard QP is infeasible, and the softened QP's move is taken — while the envelope,
//! whose braking may use any number of moves, still admits it (on this drive at every
//! infeasible step; it brakes at other, feasible steps). There
//! the test asserts `infeasible_steps > 0`, agreement with the exact feasibility test, and zero
//! violations.
//!
//! # The independent feasibility test
//!
//! The hard QP's constraints decouple by channel: surge rows (`Δa_x`, `a_x`, `x`, `v`) involve
//! only the surge moves, pitch rows (`Δω_θ`, `ω_θ`, `θ`) only the pitch moves (the sensations
//! `f̂`, `ω̂` are unconstrained). With `Nc = 2` each channel has two unknowns, the inputs `u₀`
//! (over step 0) and `u₁` (held over steps `1..Np`), and under zero-order hold, exactly,
//!
//! ```text
//! θ_j = θ + dt·(u₀ + (j−1)·u₁)
//! v_j = v + dt·(u₀ + (j−1)·u₁)
//! x_j = x + v·j·dt + dt²·(u₀·(j − ½) + u₁·(j−1)²/2),        j = 1..Np.
//! ```
//!
//! For fixed `u₀` the admissible `u₁` form an interval `[L(u₀), H(u₀)]` (`L` a maximum and `H` a
//! minimum of affine functions), so `H − L` is concave and its maximum over the admissible `u₀`
//! (found by ternary search) is the channel's feasibility margin ([`two_move_margin`]).
//!
//! The closed loop's own plant simulation gives the realised states, and the mirror envelope's
//! exactly integrated state must agree with it.

use mca_cueing::controller::mpc_weights_and_bounds;
use mca_cueing::{
    ChannelDrive, ChannelSample, CueingAlgorithm, CueingConfig, CueingError, Envelope, McaPlant,
    Metrics, MpcCueing, PlatformCommand, ReferenceGenerator, SolverKind, StepDiagnostics,
    Trajectory, ValidatedConfig, VestibularModels, run_closed_loop,
};
use mca_mpc::{Mpc, MpcSettings, Reference, SoftPenalty};

const DT: f64 = 0.01;
const NP: usize = 10;
const NC: usize = 2;
const X_MAX: f64 = 0.05;
const A_MAX: f64 = 1.0;

/// What the mirror MPC reported for one step (`None` in [`Step::mirror`]: it returned an error).
#[derive(Clone, Copy, Debug)]
struct Mirror {
    soft: bool,
    max_slack: f64,
    u: [f64; 2],
}

/// One logged step: the controller's diagnostics, the mirror MPC, and the mirror envelope
/// before the command.
#[derive(Clone, Copy, Debug)]
struct Step {
    diag: StepDiagnostics,
    mirror: Option<Mirror>,
    /// Admissible surge and pitch intervals of the mirror envelope.
    surge: (f64, f64),
    pitch: (f64, f64),
    /// What the mirror envelope makes of the mirror's move (or of its braking command).
    filtered: ([f64; 2], bool),
    /// Mirror envelope state `[x, v, θ]` before the command.
    state: [f64; 3],
}

/// `MpcCueing` plus a mirror `Mpc` and a mirror `Envelope`, stepped with the same data.
struct Probe {
    inner: MpcCueing,
    mirror: Mpc,
    envelope: Envelope,
    reference: ReferenceGenerator,
    u_prev: [f64; 2],
    log: Vec<Step>,
}

impl Probe {
    fn new(cfg: &ValidatedConfig) -> Self {
        let v = cfg.vestibular();
        let models = VestibularModels::from_presets(v.otolith, v.canal);
        let plant = McaPlant::new(&models, cfg.dt()).unwrap();
        let (weights, bounds) = mpc_weights_and_bounds(cfg);
        let settings = MpcSettings {
            backend: cfg.solver().backend(),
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
            envelope: Envelope::new(cfg.limits(), cfg.dt()),
            reference: ReferenceGenerator::new(&models, *cfg.scaling(), cfg.dt())
                .unwrap()
                .with_plausibility(*cfg.plausible()),
            u_prev: [0.0; 2],
            log: Vec::new(),
        }
    }
}

impl CueingAlgorithm for Probe {
    fn step(&mut self, s: &ChannelSample) -> Result<PlatformCommand, CueingError> {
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
        let env = &self.envelope;
        let st = env.state();
        let wanted = mirror.map_or_else(|| env.brake(), |m| m.u);
        let step = Step {
            diag: StepDiagnostics::default(),
            mirror,
            surge: env.surge_interval(),
            pitch: env.pitch_interval(),
            filtered: env.filter(wanted),
            state: [st.x, st.v, st.theta],
        };
        let cmd = self.inner.step(s)?;
        self.envelope.commit([cmd.a_x, cmd.w_pitch]);
        self.u_prev = [cmd.a_x, cmd.w_pitch];
        self.log.push(Step {
            diag: self.inner.diagnostics(),
            ..step
        });
        Ok(cmd)
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.mirror.reset();
        self.envelope.reset();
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

/// Piecewise-constant columns: `(count, value)` segments.
fn segments(segs: &[(usize, f64)]) -> Vec<f64> {
    segs.iter()
        .flat_map(|&(n, v)| std::iter::repeat_n(v, n))
        .collect()
}

/// The surge drive: at rest 0.5 s, `+a` for 2 s, coasting 2 s, `−a` for 2 s, coasting 2.5 s.
fn surge_drive(a: f64) -> ChannelDrive {
    let a_x = segments(&[(50, 0.0), (200, a), (200, 0.0), (200, -a), (250, 0.0)]);
    let n = a_x.len();
    ChannelDrive::from_samples("infeasible-surge", DT, 0.0, a_x, vec![0.0; n], None).unwrap()
}

/// The pitch drive: vehicle pitch rate 0 for 0.5 s, `+w` for 0.5 s, 0 for 0.5 s, `−w` for
/// 0.5 s, 0 for 2.5 s.
fn pitch_drive(w: f64) -> ChannelDrive {
    let w_pitch = segments(&[(50, 0.0), (50, w), (50, 0.0), (50, -w), (250, 0.0)]);
    let n = w_pitch.len();
    ChannelDrive::from_samples("infeasible-pitch", DT, 0.0, vec![0.0; n], w_pitch, None).unwrap()
}

fn config(solver: SolverKind, edit: impl FnOnce(&mut CueingConfig)) -> ValidatedConfig {
    let mut c = CueingConfig {
        dt: DT,
        np: NP,
        nc: NC,
        solver,
        ..CueingConfig::paper()
    };
    edit(&mut c);
    c.validate().unwrap()
}

/// The surge configuration: 5 cm stroke, 1 m/s², optional jerk limit.
fn surge_config(solver: SolverKind, jerk_max: Option<f64>) -> ValidatedConfig {
    config(solver, |c| {
        c.limits.translation_max = X_MAX;
        c.limits.acceleration_max = A_MAX;
        c.limits.jerk_max = jerk_max;
    })
}

/// How far the surge limits are out of reach over the horizon from `(x, v)`: the larger of
/// `max_j x_{k+j} − x_max` when braking at `−a_max` (which minimises every `x_{k+j}`) and
/// `max_j −x_max − x_{k+j}` when braking at `+a_max`, over `j = 1..Np`. Positive: no admissible
/// input sequence keeps `|x| ≤ x_max`, the hard QP is infeasible. Negative: each wall alone can
/// be respected; as the walls are 10 cm apart and braking moves the platform at most
/// `a_max·(Np·dt)²/2 = 5 mm` away from coasting over the horizon, one of the two braking
/// sequences then clears both, so the surge limits are feasible. (Valid without a jerk limit.)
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

/// One output row of a two-move channel: `lo ≤ c + p·u₀ + q·u₁ ≤ hi` with `p, q ≥ 0`.
#[derive(Clone, Copy, Debug)]
struct Row {
    c: f64,
    p: f64,
    q: f64,
    lo: f64,
    hi: f64,
}

/// Feasibility margin of a channel with two moves (`Nc = 2`): inputs `u₀ ∈ [u_prev ± du] ∩
/// [±u_max]`, `u₁ ∈ [u₀ ± du] ∩ [±u_max]` and output rows. Returns `max_{u₀} (H(u₀) − L(u₀))`
/// (units of `u₁`; negative: infeasible), where `[L, H]` is the admissible `u₁` interval for
/// `u₀` (see the module docs).
fn two_move_margin(u_prev: f64, du: f64, u_max: f64, rows: &[Row]) -> f64 {
    // Rows with q = 0 (the first prediction step) bound u₀ alone.
    let mut a = (u_prev - du).max(-u_max);
    let mut b = (u_prev + du).min(u_max);
    for r in rows.iter().filter(|r| r.q == 0.0) {
        if r.p > 0.0 {
            a = a.max((r.lo - r.c) / r.p);
            b = b.min((r.hi - r.c) / r.p);
        } else if r.c < r.lo || r.c > r.hi {
            return f64::NEG_INFINITY;
        }
    }
    if a > b {
        return b - a;
    }
    let gap = |u0: f64| {
        let mut lo = (u0 - du).max(-u_max);
        let mut hi = (u0 + du).min(u_max);
        for r in rows.iter().filter(|r| r.q > 0.0) {
            lo = lo.max((r.lo - r.c - r.p * u0) / r.q);
            hi = hi.min((r.hi - r.c - r.p * u0) / r.q);
        }
        hi - lo
    };
    let (mut l, mut h) = (a, b);
    for _ in 0..200 {
        let m1 = l + (h - l) / 3.0;
        let m2 = h - (h - l) / 3.0;
        if gap(m1) < gap(m2) {
            l = m1;
        } else {
            h = m2;
        }
    }
    gap(0.5 * (l + h)).max(gap(a)).max(gap(b))
}

/// Feasibility margins `(surge, pitch)` of the hard QP at row `k` (exact for `Nc = 2`; see the
/// module docs), relative to the channel's input bound.
fn hard_margins(cfg: &ValidatedConfig, tr: &Trajectory, k: usize) -> (f64, f64) {
    assert_eq!(cfg.nc(), 2, "the exact test assumes two moves");
    let l = cfg.limits();
    let (x, v, th) = (tr.x[k], tr.v[k], tr.theta[k]);
    let (a_prev, w_prev) = if k == 0 {
        (0.0, 0.0)
    } else {
        (tr.a_x_cmd[k - 1], tr.w_pitch_cmd[k - 1])
    };
    let mut surge = Vec::new();
    let mut pitch = Vec::new();
    for j in 1..=cfg.np() {
        let jf = j as f64;
        let held = jf - 1.0;
        pitch.push(Row {
            c: th,
            p: DT,
            q: DT * held,
            lo: -l.rotation_max,
            hi: l.rotation_max,
        });
        surge.push(Row {
            c: v,
            p: DT,
            q: DT * held,
            lo: -l.velocity_max,
            hi: l.velocity_max,
        });
        surge.push(Row {
            c: x + v * jf * DT,
            p: DT * DT * (jf - 0.5),
            q: DT * DT * held * held / 2.0,
            lo: -l.translation_max,
            hi: l.translation_max,
        });
    }
    let da = l.jerk_max.map_or(f64::INFINITY, |j| j * DT);
    (
        two_move_margin(a_prev, da, l.acceleration_max, &surge) / l.acceleration_max,
        two_move_margin(
            w_prev,
            l.rotation_acceleration_max * DT,
            l.rotation_rate_max,
            &pitch,
        ) / l.rotation_rate_max,
    )
}

/// Largest relative violation of the state limits `|x| ≤ x_max`, `|v| ≤ v_max`, `|θ| ≤ θ_max`
/// of `[x, v, θ]` (≤ 0 if inside).
fn violation(cfg: &ValidatedConfig, s: [f64; 3]) -> f64 {
    let l = cfg.limits();
    [
        s[0].abs() / l.translation_max - 1.0,
        s[1].abs() / l.velocity_max - 1.0,
        s[2].abs() / l.rotation_max - 1.0,
    ]
    .into_iter()
    .fold(f64::NEG_INFINITY, f64::max)
}

fn row_state(tr: &Trajectory, k: usize) -> [f64; 3] {
    [tr.x[k], tr.v[k], tr.theta[k]]
}

/// What one run did.
#[derive(Debug, Default)]
struct Summary {
    infeasible: usize,
    envelope: usize,
    /// Infeasible steps whose softened move the envelope let through unchanged.
    soft_commanded: usize,
}

/// The checks shared by every drive.
fn check_run(cfg: &ValidatedConfig, probe: &Probe, tr: &Trajectory, m: &Metrics) -> Summary {
    let l = cfg.limits();
    let n = tr.len();
    assert_eq!(probe.log.len(), n);
    let mut sum = Summary::default();

    // (1) The flags are consistent and agree with the mirror MPC and the mirror envelope.
    for (k, st) in probe.log.iter().enumerate() {
        let diag = st.diag;
        assert_eq!(tr.infeasible[k], diag.infeasible, "step {k}");
        assert_eq!(tr.envelope[k], diag.envelope, "step {k}");
        assert_eq!(
            tr.max_slack[k].to_bits(),
            diag.max_slack.to_bits(),
            "step {k}"
        );
        let cmd = [tr.a_x_cmd[k], tr.w_pitch_cmd[k]];
        match st.mirror {
            Some(mirror) => {
                // The flag is "the hard QP was not solved" (the mirror needed its softened QP).
                assert_eq!(diag.infeasible, mirror.soft, "step {k}: flag vs mirror");
                assert!(
                    (diag.max_slack - mirror.max_slack).abs() <= 1e-9 * (1.0 + mirror.max_slack),
                    "step {k}: reported slack {} vs mirror {}",
                    diag.max_slack,
                    mirror.max_slack
                );
                assert!(diag.infeasible || diag.max_slack == 0.0, "step {k}");
                if !diag.envelope {
                    // The command is the MPC's first move (projected within round-off).
                    for i in 0..2 {
                        let d = (cmd[i] - mirror.u[i]).abs();
                        assert!(
                            d <= 1e-6,
                            "step {k}, input {i}: command {} vs MPC {}",
                            cmd[i],
                            mirror.u[i]
                        );
                    }
                    sum.soft_commanded += usize::from(diag.infeasible);
                }
            }
            None => {
                // Both QPs failed: the controller braked.
                assert!(diag.infeasible, "step {k}: the mirror failed, no flag");
            }
        }
        // The mirror envelope, fed the mirror's move, decides the same and sends the same.
        let (u_env, changed) = st.filtered;
        assert_eq!(
            diag.envelope, changed,
            "step {k}: envelope flag vs mirror envelope"
        );
        for i in 0..2 {
            assert!(
                (cmd[i] - u_env[i]).abs() <= 1e-6,
                "step {k}, input {i}: command {} vs mirror envelope {}",
                cmd[i],
                u_env[i]
            );
        }
        // Every command is inside the admissible intervals (not only the changed ones).
        for (i, (lo, hi)) in [st.surge, st.pitch].into_iter().enumerate() {
            assert!(lo <= hi, "step {k}, input {i}: empty interval [{lo}, {hi}]");
            assert!(
                lo <= cmd[i] && cmd[i] <= hi,
                "step {k}, input {i}: command {} outside [{lo}, {hi}] (envelope: {})",
                cmd[i],
                diag.envelope
            );
        }
        // The mirror envelope's exactly integrated state is the closed loop's plant state.
        for (i, (&a, b)) in st.state.iter().zip(row_state(tr, k)).enumerate() {
            assert!(
                (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                "row {k}, state {i}: envelope {a} vs plant {b}"
            );
        }
        sum.infeasible += usize::from(diag.infeasible);
        sum.envelope += usize::from(diag.envelope);
    }
    assert_eq!(m.infeasible_steps, sum.infeasible);
    assert_eq!(m.envelope_steps, sum.envelope);
    assert_eq!(m.implausible_samples, 0);

    // (2) Every command inside the input and rate limits, including the first one from rest.
    let eps = |lim: f64| lim * (1.0 + 1e-12);
    let (mut a_prev, mut w_prev) = (0.0, 0.0);
    for k in 0..n {
        let (a, w) = (tr.a_x_cmd[k], tr.w_pitch_cmd[k]);
        assert!(a.is_finite() && w.is_finite(), "step {k}");
        assert!(a.abs() <= eps(l.acceleration_max), "step {k}: a_x = {a}");
        assert!(w.abs() <= eps(l.rotation_rate_max), "step {k}: ω = {w}");
        let alpha = (w - w_prev).abs() / DT;
        assert!(
            alpha <= eps(l.rotation_acceleration_max),
            "step {k}: |Δω|/dt = {alpha}"
        );
        if let Some(j) = l.jerk_max {
            let jerk = (a - a_prev).abs() / DT;
            assert!(jerk <= eps(j), "step {k}: |Δa_x|/dt = {jerk}");
        }
        (a_prev, w_prev) = (a, w);
    }
    assert!(m.peak_a_x <= eps(l.acceleration_max) && m.peak_w_pitch <= eps(l.rotation_rate_max));
    assert!(m.peak_alpha <= eps(l.rotation_acceleration_max));

    // (3) Zero workspace violations, at every row and after the last command (the mirror
    // envelope's state), and no leg out of range.
    assert_eq!(m.workspace_violations, 0);
    for k in 0..n {
        let viol = violation(cfg, row_state(tr, k));
        assert!(
            viol <= 1e-9,
            "row {k}: relative violation {viol:e} (infeasible: {}, envelope: {})",
            tr.infeasible[k],
            tr.envelope[k]
        );
    }
    let e = probe.envelope.state();
    assert!(violation(cfg, [e.x, e.v, e.theta]) <= 1e-9);
    assert_eq!(m.hexapod.as_ref().map(|h| h.violations), Some(0));

    // (4) The envelope did work on these drives (so the checks above are not vacuous).
    assert!(sum.envelope > 0, "the envelope never intervened");

    // (5) Recovery: the drive ends with 100 steps of neither fallback nor envelope.
    for k in n - 100..n {
        assert!(!tr.infeasible[k] && !tr.envelope[k], "step {k}");
    }
    sum
}

#[test]
fn surge_drive_stays_feasible_and_the_envelope_brakes() {
    let cfg = surge_config(SolverKind::Native, None);
    let mut probe = Probe::new(&cfg);
    let (tr, m) = run_closed_loop(&mut probe, &surge_drive(10.0), &cfg).expect("no error");
    let sum = check_run(&cfg, &probe, &tr, &m);
    // The envelope brakes at a few steps (asserted in `check_run`); the hard QP never fails.
    assert_eq!(sum.infeasible, 0, "{sum:?}");
    // The platform uses its stroke on both sides (the envelope does not just freeze it).
    let peak_pos = tr.x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let peak_neg = tr.x.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        peak_pos > 0.9 * X_MAX && peak_neg < -0.9 * X_MAX,
        "{peak_pos} {peak_neg}"
    );

    // The flag is exactly the closed-form infeasibility test (ties within 1e-9 m not judged):
    // every judged step is feasible, because the envelope keeps the platform stoppable.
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
    assert!(judged + 5 >= tr.len(), "judged {judged} of {}", tr.len());
    // So does the exact two-move test of both channels.
    check_exact_feasibility(&cfg, &tr);
}

#[test]
fn clarabel_with_a_jerk_limit_stays_inside_the_same_way() {
    // A jerk limit makes braking slower still: the envelope simulates the jerk-limited braking
    // profile, and the exact two-move test includes the `Δa_x` bound.
    let cfg = surge_config(SolverKind::Clarabel, Some(50.0));
    let mut probe = Probe::new(&cfg);
    let (tr, m) = run_closed_loop(&mut probe, &surge_drive(10.0), &cfg).expect("no error");
    let sum = check_run(&cfg, &probe, &tr, &m);
    assert_eq!(sum.infeasible, 0, "{sum:?}");
    check_exact_feasibility(&cfg, &tr);
}

/// The infeasible flag equals the exact two-move feasibility test of the hard QP at every step
/// where its margin is clear of the solver's tolerance (1e-6 of the input bound); returns the
/// number of provably infeasible steps.
fn check_exact_feasibility(cfg: &ValidatedConfig, tr: &Trajectory) -> usize {
    let mut judged = 0;
    let mut infeasible = 0;
    for k in 0..tr.len() {
        let (ms, mp) = hard_margins(cfg, tr, k);
        if ms.abs() > 1e-6 && mp.abs() > 1e-6 {
            judged += 1;
            let inf = ms < 0.0 || mp < 0.0;
            infeasible += usize::from(inf);
            assert_eq!(
                tr.infeasible[k], inf,
                "step {k}: surge margin {ms:e}, pitch margin {mp:e}"
            );
        }
    }
    assert!(judged + 5 >= tr.len(), "judged {judged} of {}", tr.len());
    infeasible
}

#[test]
fn pitch_drive_exercises_the_softened_fallback_inside_the_envelope() {
    // A slow pitch actuator (see the module docs), otherwise Table I.
    let cfg = config(SolverKind::Native, |c| {
        c.limits.rotation_acceleration_max = 2.0
    });
    let mut probe = Probe::new(&cfg);
    let (tr, m) = run_closed_loop(&mut probe, &pitch_drive(10.0), &cfg).expect("no error");
    let sum = check_run(&cfg, &probe, &tr, &m);
    assert!(sum.infeasible > 0, "{sum:?}");
    assert!(sum.infeasible < tr.len() / 4, "{sum:?}");
    // The softened fallback's own move is commanded at some infeasible steps (the envelope
    // admits it), so the fallback itself is exercised, not only the envelope.
    assert!(sum.soft_commanded > 0, "{sum:?}");
    // The hard QP's infeasibility is the pitch channel's, and provable.
    let provable = check_exact_feasibility(&cfg, &tr);
    assert!(provable > 0);
    for k in 0..tr.len() {
        if tr.infeasible[k] {
            let (ms, mp) = hard_margins(&cfg, &tr, k);
            assert!(ms >= -1e-6 && mp < 1e-6, "step {k}: margins {ms:e} {mp:e}");
        }
    }
    // The softened QP planned violations (its slack is positive) that never happened.
    assert!(tr.max_slack.iter().any(|&s| s > 1e-6));
    // The pitch really was driven to its limit.
    assert!(m.usage_theta > 0.9, "usage θ {}", m.usage_theta);
}
