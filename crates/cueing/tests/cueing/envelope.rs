//! Property tests of the safety layer ([`mca_cueing::envelope`]): the envelope alone, and both
//! controllers ([`MpcCueing`], [`Washout`]) under random and hostile vehicle input.
//!
//! * **(a) The envelope alone.** Random valid [`Limits`] (jerk limits, stroke down to 10 µm,
//!   `dt ∈ [0.001, 0.05)`) and thousands of random wanted commands — finite, huge, NaN, ±∞,
//!   bang-bang — through [`Envelope::filter`] and [`Envelope::commit`]. The platform state,
//!   integrated here independently from the commands sent, never leaves `|x| ≤ x_max`,
//!   `|v| ≤ v_max`, `|θ| ≤ θ_max` (1e-9 relative); every command is inside the input, rate and
//!   jerk limits; the admissible intervals are never empty, and without a jerk limit both of
//!   their ends are admissible by an independent step-by-step braking simulation. The braking
//!   distance functions are checked against such simulations too.
//! * **(b) The controllers.** Random sample streams (values up to ±1.8e308, spikes) through the
//!   closed loop's own plant simulation ([`ClosedLoop::run`]): never an error or a panic, every
//!   command inside the limits, the platform inside its workspace at every row, the guard's
//!   count equal to an independent count of implausible samples. Non-finite samples (in any
//!   field, the time stamp included) are rejected with [`CueingError::NonFiniteSample`] and
//!   leave the controller untouched: the next finite sample gives bit for bit the command of a
//!   twin that never saw the bad one. After a single implausible spike the commands return to
//!   the spike-free run's (see *Recovery*).
//! * **(c) The issue's reproduction.** A 1000-row recording `a_x = sin(0.01 k)` with one row
//!   `a_x = 1e10`, and spikes of 1e3 … 1e308 in `a_x`, `ω_θ` and `θ`, through [`simulate`]
//!   (default configuration, `Np = 570`, `Nc = 18`) and [`simulate_washout`]: zero workspace
//!   violations, zero leg violations, exactly one implausible sample.
//!
//! # Recovery
//!
//! The guard clips a spike to its bound (100 m/s², 10 rad/s, π/2), so every implausible spike
//! of one sign in one field has the same effect, whatever its magnitude (checked: the runs are
//! bit-identical), and the effect decays with the closed loop's time constants. Measured on the
//! signals of [`recovery_base`] (spike at row 100, both signs, all three fields), the commands
//! are back within 1e-6 of the spike-free run's after at most **6 832 steps** (68 s) for the
//! default MPC (`Np = 570`, `Nc = 18`; the slowest case is a surge spike, the canal's and
//! otolith's adaptation and the weak position washout are the slow modes) and **1 468 steps**
//! (15 s) for the default washout. The tests assert 8 000 and 2 000 steps.
//!
//! Short horizons do **not** recover: with `Np = 20, Nc = 2` or `Np = 40, Nc = 3` and the
//! default weights the MPC's closed loop is not asymptotically stable at rest, and any
//! excitation — a spike, or simply a 2 s pulse of 1 m/s² — leaves a sustained oscillation of
//! the platform between `±x_max` (about 0.14 m/s², period about 20 s). The envelope keeps it
//! inside the workspace, which is what (b) asserts for those horizons; recovery is asserted for
//! the default horizons only ([`short_horizons_oscillate_after_any_excitation`] documents the
//! oscillation).

use mca_cueing::config::WashoutConfig;
use mca_cueing::envelope::{INTERVENTION_TOL, braking_distance_accel, braking_distance_rate};
use mca_cueing::runner::simulate_washout;
use mca_cueing::washout::Washout;
use mca_cueing::{
    ChannelDrive, ChannelSample, ClosedLoop, CueingAlgorithm, CueingConfig, CueingError, Envelope,
    Limits, Metrics, MpcCueing, Plausibility, Trajectory, ValidatedConfig, simulate,
};
use proptest::prelude::*;

const DT: f64 = 0.01;
/// Relative tolerance of every limit check.
const REL: f64 = 1e-9;

fn within(value: f64, limit: f64) -> bool {
    value.abs() <= limit * (1.0 + REL)
}

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

// ---------------------------------------------------------------------------------------------
// (a) The envelope alone.

/// Random valid limits and a sample time in `[0.001, 0.05)`.
fn limits_and_dt() -> impl Strategy<Value = (Limits, f64)> {
    (
        // Inside Table I's positions and the certified rates of `Limits::paper` (any sub-box is
        // certified for the legs as well).
        log_uniform(1e-5, 0.12),
        log_uniform(1e-2, 1.0),
        log_uniform(0.5, 15.0),
        log_uniform(1e-4, 0.1),
        log_uniform(1e-2, 1.0),
        log_uniform(0.5, 15.0),
        prop::option::of(log_uniform(1.0, 2000.0)),
        0.001f64..0.05,
    )
        .prop_map(
            |(
                translation_max,
                velocity_max,
                acceleration_max,
                rotation_max,
                rotation_rate_max,
                rotation_acceleration_max,
                jerk_max,
                dt,
            )| {
                let limits = Limits {
                    translation_max,
                    velocity_max,
                    acceleration_max,
                    rotation_max,
                    rotation_rate_max,
                    rotation_acceleration_max,
                    jerk_max,
                    tilt_rate_max: None,
                    plan_margin: 0.0,
                };
                // Valid by the configuration's own rules.
                CueingConfig {
                    dt,
                    np: 2,
                    nc: 1,
                    limits,
                    ..CueingConfig::paper()
                }
                .validate()
                .expect("valid limits");
                (limits, dt)
            },
        )
}

/// What a controller gone mad asks for on one axis, per step of a segment.
#[derive(Clone, Copy, Debug)]
enum Want {
    /// A constant multiple of the axis's input limit.
    Scaled(f64),
    /// A huge finite value.
    Huge(f64),
    Nan,
    Inf(f64),
    /// Full command, switching sign every `n` steps.
    Bang(usize),
}

impl Want {
    fn value(self, step: usize, lim: f64) -> f64 {
        match self {
            Want::Scaled(s) => s * lim,
            Want::Huge(v) => v,
            Want::Nan => f64::NAN,
            Want::Inf(s) => s * f64::INFINITY,
            Want::Bang(n) => {
                if (step / n) % 2 == 0 {
                    2.0 * lim
                } else {
                    -2.0 * lim
                }
            }
        }
    }
}

fn want() -> impl Strategy<Value = Want> {
    let sign = prop_oneof![Just(1.0), Just(-1.0)];
    prop_oneof![
        5 => (-3.0f64..3.0).prop_map(Want::Scaled),
        2 => (sign.clone(), prop::sample::select(vec![1e9, 1e300, f64::MAX]))
            .prop_map(|(s, v)| Want::Huge(s * v)),
        1 => Just(Want::Nan),
        1 => sign.prop_map(Want::Inf),
        2 => (1usize..40).prop_map(Want::Bang),
    ]
}

/// Segments of `(steps, surge want, pitch want)`.
fn wanted_stream() -> impl Strategy<Value = Vec<(usize, Want, Want)>> {
    prop::collection::vec((1usize..250, want(), want()), 4..24)
}

/// Extreme positions `(lowest, highest)` reached when braking a double integrator from
/// `(x, v)` with held accelerations `|a| ≤ a_max`: `−sign(v)·a_max` while that does not
/// overshoot, then the exact `−v/dt` (no jerk limit). Step by step, independently of the
/// envelope's closed form.
fn simulate_accel_braking(mut x: f64, mut v: f64, a_max: f64, dt: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (x, x);
    for _ in 0..10_000_000 {
        if v == 0.0 {
            break;
        }
        let last = v.abs() <= a_max * dt;
        let a = if last { -v / dt } else { -v.signum() * a_max };
        x += v * dt + 0.5 * a * dt * dt;
        v = if last { 0.0 } else { v + a * dt };
        lo = lo.min(x);
        hi = hi.max(x);
    }
    (lo, hi)
}

/// Extreme positions when braking a rate-limited integrator `θ̇ = ω` from `(θ, ω)`: the rate
/// moves towards 0 by `dw` per step.
fn simulate_rate_braking(mut th: f64, mut w: f64, dw: f64, dt: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (th, th);
    for _ in 0..10_000_000 {
        if w == 0.0 {
            break;
        }
        w = if w > 0.0 {
            (w - dw).max(0.0)
        } else {
            (w + dw).min(0.0)
        };
        th += w * dt;
        lo = lo.min(th);
        hi = hi.max(th);
    }
    (lo, hi)
}

/// The platform integrated here, independently of the envelope, from the commands sent.
#[derive(Clone, Copy, Debug, Default)]
struct Shadow {
    x: f64,
    v: f64,
    th: f64,
    a: f64,
    w: f64,
}

impl Shadow {
    fn apply(&mut self, u: [f64; 2], dt: f64) {
        self.x += self.v * dt + 0.5 * u[0] * dt * dt;
        self.v += u[0] * dt;
        self.th += u[1] * dt;
        self.a = u[0];
        self.w = u[1];
    }
}

/// Check that surge acceleration `a` is admissible from `s` by simulation (no jerk limit).
fn surge_admissible(s: &Shadow, a: f64, l: &Limits, dt: f64) -> Result<(), String> {
    let x1 = s.x + s.v * dt + 0.5 * a * dt * dt;
    let v1 = s.v + a * dt;
    let (lo, hi) = simulate_accel_braking(x1, v1, l.acceleration_max, dt);
    // Bisection ends and the closed form agree with the simulation to round-off.
    let tol = l.translation_max * (1.0 + REL) + 1e-15;
    if !(within(x1, l.translation_max) && within(v1, l.velocity_max) && lo >= -tol && hi <= tol) {
        return Err(format!(
            "a = {a}: x⁺ = {x1}, v⁺ = {v1}, braking reaches [{lo}, {hi}] (x_max {})",
            l.translation_max
        ));
    }
    Ok(())
}

/// Check that pitch rate `w` is admissible from `s` by simulation.
fn pitch_admissible(s: &Shadow, w: f64, l: &Limits, dt: f64) -> Result<(), String> {
    let th1 = s.th + w * dt;
    let (lo, hi) = simulate_rate_braking(th1, w, l.rotation_acceleration_max * dt, dt);
    let tol = l.rotation_max * (1.0 + REL) + 1e-15;
    if !(lo >= -tol && hi <= tol) {
        return Err(format!(
            "ω = {w}: θ⁺ = {th1}, braking reaches [{lo}, {hi}] (θ_max {})",
            l.rotation_max
        ));
    }
    Ok(())
}

/// Drive one envelope with a wanted stream and check every step; returns (steps,
/// interventions).
fn run_envelope(
    l: &Limits,
    dt: f64,
    stream: &[(usize, Want, Want)],
) -> Result<(usize, usize), String> {
    let mut env = Envelope::new(l, dt);
    let mut sh = Shadow::default();
    let da = l.jerk_max.map_or(f64::INFINITY, |j| j * dt);
    let dw = l.rotation_acceleration_max * dt;
    let (mut steps, mut changed_count) = (0, 0);
    for &(n, ws, wp) in stream {
        for i in 0..n {
            let k = steps;
            steps += 1;
            let wanted = [
                ws.value(i, l.acceleration_max),
                wp.value(i, l.rotation_rate_max),
            ];
            let (alo, ahi) = env.surge_interval();
            let (wlo, whi) = env.pitch_interval();
            // Never empty, finite, inside the input and rate limits.
            for (name, lo, hi, lim, prev, rate) in [
                ("surge", alo, ahi, l.acceleration_max, sh.a, da),
                ("pitch", wlo, whi, l.rotation_rate_max, sh.w, dw),
            ] {
                if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    return Err(format!("step {k}: {name} interval [{lo}, {hi}]"));
                }
                for u in [lo, hi] {
                    if !within(u, lim) || (u - prev).abs() > rate * (1.0 + REL) + 1e-15 * lim {
                        return Err(format!(
                            "step {k}: {name} interval end {u} outside the input/rate limits"
                        ));
                    }
                }
            }
            // Both ends admissible by independent braking simulations.
            if l.jerk_max.is_none() {
                for a in [alo, ahi] {
                    surge_admissible(&sh, a, l, dt).map_err(|e| format!("step {k}: {e}"))?;
                }
            }
            for w in [wlo, whi] {
                pitch_admissible(&sh, w, l, dt).map_err(|e| format!("step {k}: {e}"))?;
            }
            // The braking command is admissible.
            let b = env.brake();
            if !(alo <= b[0] && b[0] <= ahi && wlo <= b[1] && b[1] <= whi) {
                return Err(format!("step {k}: brake {b:?} outside the intervals"));
            }
            // The filter returns the admissible command nearest the wanted one.
            let (u, changed) = env.filter(wanted);
            for (i, (lo, hi)) in [(alo, ahi), (wlo, whi)].into_iter().enumerate() {
                let w = wanted[i];
                if !(lo <= u[i] && u[i] <= hi) {
                    return Err(format!("step {k}: command {} outside [{lo}, {hi}]", u[i]));
                }
                if w.is_finite() && (lo..=hi).contains(&w) && u[i] != w {
                    return Err(format!("step {k}: admissible {w} changed to {}", u[i]));
                }
                if w.is_finite() && u[i] != w.clamp(lo, hi) {
                    return Err(format!("step {k}: {w} not projected onto [{lo}, {hi}]"));
                }
            }
            let moved = |i: usize, lim: f64| {
                !wanted[i].is_finite() || (u[i] - wanted[i]).abs() > INTERVENTION_TOL * lim
            };
            if changed != (moved(0, l.acceleration_max) || moved(1, l.rotation_rate_max)) {
                return Err(format!("step {k}: flag {changed} for {wanted:?} → {u:?}"));
            }
            changed_count += usize::from(changed);
            // The command itself: input, rate and jerk limits from the previous command.
            if !(within(u[0], l.acceleration_max)
                && within(u[1], l.rotation_rate_max)
                && (u[0] - sh.a).abs() <= da * (1.0 + REL) + 1e-15 * l.acceleration_max
                && (u[1] - sh.w).abs() <= dw * (1.0 + REL) + 1e-15 * l.rotation_rate_max)
            {
                return Err(format!("step {k}: command {u:?} after {:?}", [sh.a, sh.w]));
            }
            // Commit; the platform stays inside, by the independent integration.
            env.commit(u);
            sh.apply(u, dt);
            let st = env.state();
            if !(within(sh.x, l.translation_max)
                && within(sh.v, l.velocity_max)
                && within(sh.th, l.rotation_max))
            {
                return Err(format!(
                    "step {k}: platform outside: x = {}, v = {}, θ = {} (limits {l:?})",
                    sh.x, sh.v, sh.th
                ));
            }
            let close = |a: f64, b: f64, lim: f64| (a - b).abs() <= 1e-9 * lim;
            if !(close(st.x, sh.x, l.translation_max)
                && close(st.v, sh.v, l.velocity_max)
                && close(st.theta, sh.th, l.rotation_max)
                && st.a_x == u[0]
                && st.w_pitch == u[1])
            {
                return Err(format!("step {k}: envelope state {st:?} vs {sh:?}"));
            }
        }
    }
    Ok((steps, changed_count))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    /// (a) Whatever is wanted, the committed commands keep the platform stoppable inside.
    #[test]
    fn envelope_keeps_any_command_stream_inside(
        (limits, dt) in limits_and_dt(),
        stream in wanted_stream(),
    ) {
        let r = run_envelope(&limits, dt, &stream);
        prop_assert!(r.is_ok(), "{} (limits {limits:?}, dt {dt})", r.unwrap_err());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    /// (a) `braking_distance_accel` is the distance of the step-by-step braking, and lies
    /// between the continuous `v²/(2 a_max)` and that plus `a_max·dt²/8`.
    #[test]
    fn braking_distance_accel_matches_simulation(
        v in prop_oneof![1 => Just(0.0), 8 => 0.0f64..20.0],
        a_max in log_uniform(0.5, 50.0),
        dt in 0.001f64..0.05,
    ) {
        let (_, hi) = simulate_accel_braking(0.0, v, a_max, dt);
        let d = braking_distance_accel(v, a_max, dt);
        prop_assert!((d - hi).abs() <= 1e-9 * hi + 1e-15, "closed form {d} vs simulated {hi}");
        let cont = v * v / (2.0 * a_max);
        prop_assert!(d >= cont * (1.0 - 1e-12) && d <= cont + a_max * dt * dt / 8.0 + 1e-12 * cont + 1e-15,
            "{d} vs continuous {cont}");
        // Symmetric: braking from −v travels the same distance backwards.
        let (lo, _) = simulate_accel_braking(0.0, -v, a_max, dt);
        prop_assert!((lo + d).abs() <= 1e-9 * d + 1e-15);
    }

    /// (a) `braking_distance_rate` is the distance of the step-by-step rate braking.
    #[test]
    fn braking_distance_rate_matches_simulation(
        w in prop_oneof![1 => Just(0.0), 8 => 0.0f64..5.0],
        alpha in log_uniform(0.5, 100.0),
        dt in 0.001f64..0.05,
    ) {
        let dw = alpha * dt;
        let (_, hi) = simulate_rate_braking(0.0, w, dw, dt);
        let d = braking_distance_rate(w, dw, dt);
        prop_assert!((d - hi).abs() <= 1e-9 * hi + 1e-15, "closed form {d} vs simulated {hi}");
        // Between the continuous w²/(2α) less the first step's w·dt, and the continuous.
        let cont = w * w / (2.0 * alpha);
        prop_assert!(d <= cont * (1.0 + 1e-12) + 1e-15 && d >= cont - w * dt - 1e-15, "{d} vs {cont}");
    }
}

/// The module doc's example, and more: a constant push at the jerk limit on a 10 µm stroke.
#[test]
fn tiny_stroke_with_a_jerk_limit_under_bang_bang() {
    let limits = Limits {
        translation_max: 1e-5,
        jerk_max: Some(5.0),
        ..Limits::default()
    };
    for dt in [0.001, 0.01, 0.049] {
        let stream = [
            (500, Want::Huge(1e9), Want::Huge(1e9)),
            (500, Want::Bang(7), Want::Bang(3)),
            (500, Want::Nan, Want::Inf(-1.0)),
            (500, Want::Huge(-f64::MAX), Want::Scaled(1.0)),
        ];
        let (steps, changed) = run_envelope(&limits, dt, &stream).unwrap();
        assert_eq!(steps, 2000);
        assert!(changed > 1000, "{changed}");
    }
}

/// Regression (found by [`envelope_keeps_any_command_stream_inside`]): with a jerk limit the
/// envelope must keep `|v| ≤ v_max` too. The velocity bound is linear in the command only one
/// step ahead; with `|Δa_x| ≤ j_max·dt` the acceleration cannot be taken back in time, so the
/// braking path's velocity (not only its positions) must stay inside: from `(v, a > 0)` the
/// velocity still grows by about `a²/(2 j_max)`. Full forward push from rest, `v_max = 0.1 m/s`,
/// `j_max = 100 m/s³`: the 5th command already leaves `v = 0.13 m/s`, the peak is 0.16 m/s.
#[test]
fn jerk_limited_surge_keeps_the_velocity_limit() {
    let limits = Limits {
        velocity_max: 0.1,
        jerk_max: Some(100.0),
        ..Limits::default()
    };
    let mut env = Envelope::new(&limits, DT);
    let mut peak = 0.0f64;
    for _ in 0..500 {
        let (u, _) = env.filter([1e9, 0.0]);
        env.commit(u);
        peak = peak.max(env.state().v.abs());
        assert!(within(env.state().x, limits.translation_max));
    }
    assert!(
        within(peak, limits.velocity_max),
        "peak |v| = {peak} > v_max = {}",
        limits.velocity_max
    );
}

// ---------------------------------------------------------------------------------------------
// (b) The controllers under random input.

/// A random finite field value: mostly ordinary (`±scale`), sometimes huge or extreme.
fn field(scale: f64) -> impl Strategy<Value = f64> {
    let sign = prop_oneof![Just(1.0), Just(-1.0)];
    prop_oneof![
        12 => (-1.0f64..1.0).prop_map(move |u| u * scale),
        2 => (sign.clone(), 0.0f64..308.0).prop_map(|(s, e)| s * 10f64.powf(e)),
        1 => (sign, prop::sample::select(vec![f64::MAX, 1e308, 100.0 + 1e-9, 1e3]))
            .prop_map(|(s, v)| s * v),
    ]
}

/// Random finite streams: `(a_x, ω_θ, θ)` columns, the pitch column optional.
fn finite_stream() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Option<Vec<f64>>)> {
    (2usize..300).prop_flat_map(|n| {
        (
            prop::collection::vec(field(8.0), n),
            prop::collection::vec(field(1.0), n),
            prop::option::of(prop::collection::vec(field(0.2), n)),
        )
    })
}

fn mpc_config() -> impl Strategy<Value = ValidatedConfig> {
    (
        20usize..=60,
        2usize..=5,
        log_uniform(0.01, 0.15),
        prop::option::of(log_uniform(20.0, 2000.0)),
        log_uniform(2.0, 15.0),
    )
        .prop_map(|(np, nc, x_max, jerk_max, alpha_max)| {
            let mut c = CueingConfig {
                np,
                nc,
                ..CueingConfig::paper()
            };
            c.limits.translation_max = x_max;
            c.limits.jerk_max = jerk_max;
            c.limits.rotation_acceleration_max = alpha_max;
            c.validate().unwrap()
        })
}

/// Samples that the default plausibility guard rejects, counted independently.
fn implausible_rows(s: &ChannelDrive, b: &Plausibility) -> Vec<bool> {
    (0..s.len())
        .map(|k| {
            let x = s.sample(k);
            x.a.abs() > b.acceleration_max
                || x.w.abs() > b.rotation_rate_max
                || x.tilt.is_some_and(|t| t.abs() > b.tilt_max)
        })
        .collect()
}

/// The closed-loop checks: commands in the input, rate and jerk limits, states inside.
fn check_trajectory(
    tr: &Trajectory,
    l: &Limits,
    s: &ChannelDrive,
    b: &Plausibility,
) -> Result<(), String> {
    let (mut a_prev, mut w_prev) = (0.0, 0.0);
    for k in 0..tr.len() {
        let (a, w) = (tr.a_x_cmd[k], tr.w_pitch_cmd[k]);
        if !(a.is_finite()
            && w.is_finite()
            && within(a, l.acceleration_max)
            && within(w, l.rotation_rate_max))
        {
            return Err(format!("row {k}: command ({a}, {w})"));
        }
        if !within((w - w_prev) / DT, l.rotation_acceleration_max) {
            return Err(format!("row {k}: |Δω|/dt = {}", (w - w_prev).abs() / DT));
        }
        if let Some(j) = l.jerk_max {
            if !within((a - a_prev) / DT, j) {
                return Err(format!("row {k}: |Δa|/dt = {}", (a - a_prev).abs() / DT));
            }
        }
        (a_prev, w_prev) = (a, w);
        if !(within(tr.x[k], l.translation_max)
            && within(tr.v[k], l.velocity_max)
            && within(tr.theta[k], l.rotation_max))
        {
            return Err(format!(
                "row {k}: platform outside: x = {}, v = {}, θ = {}",
                tr.x[k], tr.v[k], tr.theta[k]
            ));
        }
    }
    let m = Metrics::compute(tr, l);
    if m.workspace_violations != 0 {
        return Err(format!("{} workspace violations", m.workspace_violations));
    }
    let expected = implausible_rows(s, b);
    let count = expected.iter().filter(|x| **x).count();
    if b.implausible_samples(s) != count {
        return Err(format!(
            "{} implausible samples counted, {count} flagged",
            b.implausible_samples(s)
        ));
    }
    if tr.implausible != expected {
        let k = (0..tr.len())
            .find(|&k| tr.implausible[k] != expected[k])
            .unwrap();
        return Err(format!(
            "row {k}: implausible flag {} vs {}",
            tr.implausible[k], expected[k]
        ));
    }
    Ok(())
}

fn default_washout(limits: &Limits) -> Washout {
    let p = WashoutConfig::default().validate().unwrap();
    Washout::new(&p, DT).unwrap().with_limits(limits)
}

/// A vehicle sample with one non-finite field (`0`: t, `1`: a_x, `2`: ω_θ, `3`: θ).
fn poisoned(s: ChannelSample, field: usize, bad: f64) -> (ChannelSample, &'static str) {
    let mut p = s;
    let name = match field {
        0 => {
            p.t = bad;
            "t"
        }
        1 => {
            p.a = bad;
            "a_x"
        }
        2 => {
            p.w = bad;
            "w_pitch"
        }
        _ => {
            p.tilt = Some(bad);
            "theta"
        }
    };
    (p, name)
}

/// Feed `good` to `twin` and `good` interleaved with the non-finite samples `bad[k]` (before
/// good sample `k`) to `algo`; `snapshot` captures the state a rejected sample must not change.
fn check_rejection<A: CueingAlgorithm, S: PartialEq + std::fmt::Debug>(
    algo: &mut A,
    twin: &mut A,
    good: &ChannelDrive,
    bad: &[Option<(usize, f64)>],
    snapshot: impl Fn(&A) -> S,
) -> Result<usize, String> {
    let mut rejected = 0;
    for k in 0..good.len() {
        let s = good.sample(k);
        if let Some((f, v)) = bad[k] {
            let (p, name) = poisoned(s, f, v);
            let before = snapshot(algo);
            // (Debug: the objective is NaN when not recorded, and NaN ≠ NaN.)
            let diag = format!("{:?}", algo.diagnostics());
            match algo.step(&p) {
                Err(CueingError::NonFiniteSample { field, .. }) if field == name => {}
                other => return Err(format!("sample {k} ({name} = {v}): {other:?}")),
            }
            if snapshot(algo) != before || format!("{:?}", algo.diagnostics()) != diag {
                return Err(format!("sample {k}: a rejected sample changed the state"));
            }
            rejected += 1;
        }
        let a = algo.step(&s).map_err(|e| format!("sample {k}: {e}"))?;
        let b = twin.step(&s).map_err(|e| format!("twin sample {k}: {e}"))?;
        if a.a_x.to_bits() != b.a_x.to_bits() || a.w_pitch.to_bits() != b.w_pitch.to_bits() {
            return Err(format!("sample {k}: {a:?} vs twin {b:?}"));
        }
        if algo.diagnostics().envelope != twin.diagnostics().envelope {
            return Err(format!("sample {k}: envelope flags differ"));
        }
    }
    Ok(rejected)
}

fn bad_samples(n: usize) -> impl Strategy<Value = Vec<Option<(usize, f64)>>> {
    let bad = (
        0usize..4,
        prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
    );
    prop::collection::vec(prop::option::weighted(0.2, bad), n)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// (b) The MPC with small horizons and random limits, on random finite streams.
    #[test]
    fn mpc_stays_inside_on_random_streams(cfg in mpc_config(), (a, w, th) in finite_stream()) {
        let s = ChannelDrive::from_samples("random", DT, 0.0, a, w, th).unwrap();
        let mut mpc = MpcCueing::new(&cfg).unwrap();
        let cl = ClosedLoop::from_config(&cfg).unwrap();
        let tr = cl.run(&mut mpc, &s);
        prop_assert!(tr.is_ok(), "{:?}", tr.err());
        let r = check_trajectory(&tr.unwrap(), cfg.limits(), &s, cfg.plausible());
        prop_assert!(r.is_ok(), "{} ({cfg:?})", r.unwrap_err());
    }

    /// (b) The washout, with the envelope of random limits, on random finite streams.
    #[test]
    fn washout_stays_inside_on_random_streams(cfg in mpc_config(), (a, w, th) in finite_stream()) {
        let s = ChannelDrive::from_samples("random", DT, 0.0, a, w, th).unwrap();
        let mut wo = default_washout(cfg.limits());
        let cl = ClosedLoop::from_config(&cfg).unwrap();
        let tr = cl.run(&mut wo, &s);
        prop_assert!(tr.is_ok(), "{:?}", tr.err());
        let r = check_trajectory(&tr.unwrap(), cfg.limits(), &s, cfg.plausible());
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    /// (b) Non-finite samples are rejected and leave both controllers untouched.
    #[test]
    fn non_finite_samples_are_rejected_without_a_trace(
        (cfg, (a, w, th), bad) in (mpc_config(), finite_stream())
            .prop_flat_map(|(c, s)| { let n = s.0.len(); (Just(c), Just(s), bad_samples(n)) }),
    ) {
        let n = a.len();
        let th = th.unwrap_or_else(|| vec![0.0; n]);
        let s = ChannelDrive::from_samples("random", DT, 0.0, a, w, Some(th)).unwrap();
        let (mut m1, mut m2) = (MpcCueing::new(&cfg).unwrap(), MpcCueing::new(&cfg).unwrap());
        let r = check_rejection(&mut m1, &mut m2, &s, &bad, |m| (m.plant_state().to_vec(), m.steps()));
        prop_assert!(r.is_ok(), "mpc: {}", r.unwrap_err());
        let (mut w1, mut w2) = (default_washout(cfg.limits()), default_washout(cfg.limits()));
        let r2 = check_rejection(&mut w1, &mut w2, &s, &bad, |w| (w.platform(), w.counters(), w.last_step()));
        prop_assert!(r2.is_ok(), "washout: {}", r2.unwrap_err());
        prop_assert_eq!(r.unwrap(), bad.iter().flatten().count());
    }
}

// ---------------------------------------------------------------------------------------------
// Recovery after a single spike.

/// The spike-free signals of the recovery tests: `(a_x, ω_θ, θ)` with `a_x = 2 sin(0.01 k)`,
/// `ω_θ = 0.1 sin(0.02 k)`, `θ = 0.02 sin(0.01 k)`, scaled by `amp`.
fn recovery_base(n: usize, amp: f64) -> [Vec<f64>; 3] {
    let f = |c: f64, r: f64| (0..n).map(|k| amp * c * (r * k as f64).sin()).collect();
    [f(2.0, 0.01), f(0.1, 0.02), f(0.02, 0.01)]
}

const SPIKE_ROW: usize = 100;

fn spiked(base: &[Vec<f64>; 3], field: usize, value: f64) -> ChannelDrive {
    let mut cols = base.clone();
    cols[field][SPIKE_ROW] = value;
    let [a, w, th] = cols;
    ChannelDrive::from_samples("spike", DT, 0.0, a, w, Some(th)).unwrap()
}

/// The last row at which the commands of two runs differ by more than 1e-6 (`None`: never).
fn last_difference(a: &Trajectory, b: &Trajectory) -> Option<usize> {
    (0..a.len()).rev().find(|&k| {
        (a.a_x_cmd[k] - b.a_x_cmd[k]).abs() > 1e-6
            || (a.w_pitch_cmd[k] - b.w_pitch_cmd[k]).abs() > 1e-6
    })
}

/// Run the clean and the spiked drive; check both, and that the spike's effect is gone
/// `bound` steps after it. Returns the measured recovery (steps after the spike).
fn check_recovery<A: CueingAlgorithm>(
    algo: &mut A,
    cfg: &ValidatedConfig,
    amp: f64,
    field: usize,
    value: f64,
    bound: usize,
) -> Result<usize, String> {
    let n = SPIKE_ROW + bound + 500;
    let base = recovery_base(n, amp);
    let [a, w, th] = base.clone();
    let clean = ChannelDrive::from_samples("clean", DT, 0.0, a, w, Some(th)).unwrap();
    let spike = spiked(&base, field, value);
    let cl = ClosedLoop::from_config(cfg).unwrap();
    let tc = cl.run(algo, &clean).map_err(|e| e.to_string())?;
    let ts = cl.run(algo, &spike).map_err(|e| e.to_string())?;
    check_trajectory(&ts, cfg.limits(), &spike, cfg.plausible())?;
    let (mc, ms) = (
        Metrics::compute(&tc, cfg.limits()),
        Metrics::compute(&ts, cfg.limits()),
    );
    if ms.implausible_samples != 1 || !ts.implausible[SPIKE_ROW] {
        return Err(format!("{} implausible samples", ms.implausible_samples));
    }
    // The clipped spike may drive a command into the envelope (its bound of 100 m/s² is above
    // what the platform may do), but only from the spike on: before it both runs are the same.
    let extra_before = (0..SPIKE_ROW).any(|k| ts.envelope[k] != tc.envelope[k]);
    if ms.infeasible_steps != mc.infeasible_steps || extra_before {
        return Err(format!(
            "infeasible/envelope steps {}/{} vs clean {}/{}",
            ms.infeasible_steps, ms.envelope_steps, mc.infeasible_steps, mc.envelope_steps
        ));
    }
    // Same command as the clean run before the spike (causality).
    if last_difference(&tc, &ts).is_some_and(|k| k < SPIKE_ROW) {
        return Err("differs before the spike".into());
    }
    let recovery = last_difference(&tc, &ts).map_or(0, |k| k + 1 - SPIKE_ROW);
    if recovery > bound {
        return Err(format!(
            "commands still differ {recovery} steps after the spike"
        ));
    }
    // Every implausible spike of this sign and field has the same effect: the guard clipped it.
    let bound_value = [100.0, 10.0, std::f64::consts::FRAC_PI_2][field] * value.signum();
    let tb = cl
        .run(algo, &spiked(&base, field, bound_value * 1.001))
        .map_err(|e| e.to_string())?;
    if tb.a_x_cmd != ts.a_x_cmd || tb.w_pitch_cmd != ts.w_pitch_cmd {
        return Err("the spike's magnitude matters beyond the guard's bound".into());
    }
    Ok(recovery)
}

/// Measured recovery bounds (steps after the spike), see the module docs.
const MPC_RECOVERY: usize = 8000;
const WASHOUT_RECOVERY: usize = 2000;

fn spike_value() -> impl Strategy<Value = f64> {
    (prop_oneof![Just(1.0), Just(-1.0)], 3.0f64..308.0).prop_map(|(s, e)| s * 10f64.powf(e))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, failure_persistence: None, ..ProptestConfig::default() })]

    /// (b) After a single spike the default MPC's commands return to the spike-free run's.
    #[test]
    fn mpc_recovers_from_a_single_spike(field in 0usize..3, value in spike_value(), amp in 0.0f64..1.0) {
        let cfg = CueingConfig::paper().validate().unwrap();
        let mut mpc = MpcCueing::new(&cfg).unwrap();
        let r = check_recovery(&mut mpc, &cfg, amp, field, value, MPC_RECOVERY);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    /// (b) After a single spike the washout's commands return to the spike-free run's.
    #[test]
    fn washout_recovers_from_a_single_spike(field in 0usize..3, value in spike_value(), amp in 0.0f64..1.0) {
        let cfg = CueingConfig::paper().validate().unwrap();
        let mut wo = default_washout(cfg.limits());
        let r = check_recovery(&mut wo, &cfg, amp, field, value, WASHOUT_RECOVERY);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }
}

/// The measured recovery of the module docs, at the signals of [`recovery_base`] (full
/// amplitude and zero), both signs, every field.
#[test]
fn measured_recovery_of_both_controllers() {
    let cfg = CueingConfig::paper().validate().unwrap();
    let mut mpc = MpcCueing::new(&cfg).unwrap();
    let mut wo = default_washout(cfg.limits());
    let (mut worst_mpc, mut worst_wo) = (0, 0);
    for amp in [0.0, 1.0] {
        for field in 0..3 {
            for value in [1e10, -1e10] {
                let r = check_recovery(&mut mpc, &cfg, amp, field, value, MPC_RECOVERY);
                worst_mpc = worst_mpc.max(r.unwrap_or_else(|e| panic!("mpc {field} {value}: {e}")));
                let r = check_recovery(&mut wo, &cfg, amp, field, value, WASHOUT_RECOVERY);
                worst_wo =
                    worst_wo.max(r.unwrap_or_else(|e| panic!("washout {field} {value}: {e}")));
            }
        }
    }
    // The spike does have a lasting effect (the bounds are not vacuous).
    assert!(
        worst_mpc > MPC_RECOVERY / 2 && worst_wo > WASHOUT_RECOVERY / 2,
        "{worst_mpc} {worst_wo}"
    );
    println!("recovery: mpc {worst_mpc} steps, washout {worst_wo} steps");
}

/// Short horizons never settle after an excitation (see the module docs): a clean 2 s pulse
/// of 1 m/s² leaves the `Np = 20, Nc = 2` platform oscillating between the surge limits 150 s
/// later — inside them.
#[test]
fn short_horizons_oscillate_after_any_excitation() {
    let cfg = CueingConfig {
        np: 20,
        nc: 2,
        ..CueingConfig::paper()
    }
    .validate()
    .unwrap();
    let n = 20_000;
    let mut a = vec![0.0; n];
    a[100..300].fill(1.0);
    let s = ChannelDrive::from_samples("pulse", DT, 0.0, a, vec![0.0; n], None).unwrap();
    let mut mpc = MpcCueing::new(&cfg).unwrap();
    let tr = ClosedLoop::from_config(&cfg)
        .unwrap()
        .run(&mut mpc, &s)
        .unwrap();
    check_trajectory(&tr, cfg.limits(), &s, cfg.plausible()).unwrap();
    let tail = |v: &[f64]| v[n - 3000..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        tail(&tr.x) > 0.9 * cfg.limits().translation_max,
        "{}",
        tail(&tr.x)
    );
    assert!(tail(&tr.a_x_cmd) > 0.05, "{}", tail(&tr.a_x_cmd));
}

// ---------------------------------------------------------------------------------------------
// (c) The issue's reproduction.

/// The issue's recording: `a_x = sin(0.01 k)`, 1000 rows, one implausible row at 100 in
/// `field` (`0`: a_x, `1`: ω_θ, `2`: θ; the other columns zero, θ recorded only for field 2).
fn issue_recording(field: usize, spike: f64) -> ChannelDrive {
    let n = 1000;
    let mut a: Vec<f64> = (0..n).map(|k| (0.01 * k as f64).sin()).collect();
    let mut w = vec![0.0; n];
    let mut th = (field == 2).then(|| vec![0.0; n]);
    match field {
        0 => a[SPIKE_ROW] = spike,
        1 => w[SPIKE_ROW] = spike,
        _ => th.as_mut().unwrap()[SPIKE_ROW] = spike,
    }
    ChannelDrive::from_samples("issue", DT, 0.0, a, w, th).unwrap()
}

fn check_issue_run(sim: &mca_cueing::Simulation, cfg: &ValidatedConfig, s: &ChannelDrive) {
    let m = &sim.metrics;
    assert_eq!(m.workspace_violations, 0, "{}", m.algorithm);
    assert_eq!(
        m.hexapod.as_ref().map(|h| h.violations),
        Some(0),
        "{}",
        m.algorithm
    );
    assert_eq!(m.implausible_samples, 1, "{}", m.algorithm);
    assert!(sim.trajectory.implausible[SPIKE_ROW]);
    check_trajectory(&sim.trajectory, cfg.limits(), s, cfg.plausible())
        .unwrap_or_else(|e| panic!("{}: {e}", m.algorithm));
}

#[test]
fn issue_reproduction_spike_of_1e10_in_a_x() {
    let cfg = CueingConfig::paper().validate().unwrap();
    assert_eq!((cfg.np(), cfg.nc()), (570, 18));
    let s = issue_recording(0, 1e10);
    check_issue_run(&simulate(&cfg, &s).unwrap(), &cfg, &s);
    let p = WashoutConfig::default().validate().unwrap();
    check_issue_run(&simulate_washout(&cfg, &p, &s).unwrap(), &cfg, &s);
}

#[test]
fn issue_reproduction_spikes_in_every_field() {
    let cfg = CueingConfig::paper().validate().unwrap();
    let p = WashoutConfig::default().validate().unwrap();
    for field in 0..3 {
        for spike in [1e3, 1e10, 1e100, 1e308, -1e308] {
            let s = issue_recording(field, spike);
            check_issue_run(&simulate(&cfg, &s).unwrap(), &cfg, &s);
            check_issue_run(&simulate_washout(&cfg, &p, &s).unwrap(), &cfg, &s);
        }
    }
}

// ---- moved from src/envelope.rs
use mca_cueing::plausibility::*;

fn sample(a_x: f64, w_pitch: f64, theta: Option<f64>) -> ChannelSample {
    ChannelSample {
        t: 0.0,
        a: a_x,
        w: w_pitch,
        tilt: theta,
    }
}

#[test]
fn guard_clips_or_holds_and_counts() {
    let mut g = SampleGuard::new(Plausibility::default());
    let (s, bad) = g.guard(&sample(3.0, -0.1, Some(0.05)));
    assert!(!bad);
    assert_eq!(s, sample(3.0, -0.1, Some(0.05)));
    let (s, bad) = g.guard(&sample(1e10, -f64::MAX, Some(-7.0)));
    assert!(bad);
    assert_eq!(s, sample(100.0, -10.0, Some(-std::f64::consts::FRAC_PI_2)));

    let mut g = SampleGuard::new(Plausibility {
        policy: ImplausiblePolicy::Hold,
        ..Plausibility::default()
    });
    let (s, bad) = g.guard(&sample(1e10, 0.2, None));
    assert!(bad);
    assert_eq!(s, sample(0.0, 0.2, None), "nothing plausible yet: 0");
    g.guard(&sample(2.5, 0.3, Some(0.01)));
    let (s, bad) = g.guard(&sample(-1e300, 0.4, Some(9.0)));
    assert!(bad);
    assert_eq!(s, sample(2.5, 0.4, Some(0.01)), "the last plausible values");
    g.reset();
    assert_eq!(g.guard(&sample(1e9, 0.0, None)).0.a, 0.0);
}

#[test]
fn plausibility_bounds_are_validated() {
    assert!(Plausibility::default().validate("plausible").is_ok());
    for bad in [0.0, -1.0, f64::NAN, 1e4] {
        let p = Plausibility {
            acceleration_max: bad,
            ..Plausibility::default()
        };
        let e = p.validate("plausible").unwrap_err();
        assert!(e.to_string().contains("plausible.acceleration_max"), "{e}");
    }
}

/// An admissible command is passed through bit for bit, so a controller that respects its
/// own constraints is not changed at all.
#[test]
fn admissible_commands_pass_unchanged() {
    let env = Envelope::new(&Limits::default(), 0.01);
    let l = Limits::default();
    // From rest the pitch rate may change by α_max·dt in one step.
    for u in [
        [0.0, 0.0],
        [1.5, 0.1],
        [-l.acceleration_max, -l.rotation_acceleration_max * 0.01],
    ] {
        assert_eq!(env.filter(u), (u, false));
    }
    // Beyond the rate limit from rest: clipped, counted.
    let (u, changed) = env.filter([0.0, 1.0]);
    assert!(changed);
    assert!((u[1] - l.rotation_acceleration_max * 0.01).abs() < 1e-15);
}

/// Driving at the wall as hard as allowed: the envelope brakes in time, the platform stops
/// inside, every command stays within the input and rate limits.
#[test]
fn stops_at_the_walls() {
    for jerk in [None, Some(500.0)] {
        let limits = Limits {
            jerk_max: jerk,
            ..Limits::default()
        };
        let dt = 0.01;
        let mut env = Envelope::new(&limits, dt);
        let mut prev = [0.0, 0.0];
        let mut peak = [0.0f64; 2];
        for k in 0..3000 {
            let sign = if k < 1500 { 1.0 } else { -1.0 };
            let (u, _) = env.filter([sign * 1e3, sign * 1e3]);
            assert!(
                u[0].abs() <= limits.acceleration_max && u[1].abs() <= limits.rotation_rate_max
            );
            assert!(
                (u[1] - prev[1]).abs() <= limits.rotation_acceleration_max * dt * (1.0 + 1e-12)
            );
            if let Some(j) = jerk {
                assert!((u[0] - prev[0]).abs() <= j * dt * (1.0 + 1e-12), "k = {k}");
            }
            env.commit(u);
            prev = u;
            let s = env.state();
            peak = [peak[0].max(s.x.abs()), peak[1].max(s.theta.abs())];
            assert!(
                s.x.abs() <= limits.translation_max * (1.0 + 1e-9),
                "k = {k}: x = {}",
                s.x
            );
            assert!(
                s.theta.abs() <= limits.rotation_max * (1.0 + 1e-9),
                "k = {k}"
            );
        }
        // It used the workspace (the check is not vacuous).
        assert!(peak[0] > 0.99 * limits.translation_max && peak[1] > 0.99 * limits.rotation_max);
    }
}

/// The closed-form braking distances equal a step-by-step simulation of the braking.
#[test]
fn braking_distances_match_simulation() {
    let dt = 0.01;
    for &v0 in &[0.0, 0.001, 0.35, 0.36, 1.0, 7.77] {
        let a: f64 = 35.0;
        let (mut x, mut v) = (0.0, v0);
        while v > 0.0 {
            let u = -(a.min(v / dt));
            x += v * dt + 0.5 * u * dt * dt;
            v += u * dt;
        }
        assert!(
            (braking_distance_accel(v0, a, dt) - x).abs() < 1e-12,
            "v0 = {v0}"
        );
    }
    for &w0 in &[0.0, 0.1, 0.4363, 0.5, 2.35] {
        let dw: f64 = 0.4363;
        let (mut th, mut w): (f64, f64) = (0.0, w0);
        while w > 0.0 {
            w = (w - dw).max(0.0);
            th += w * dt;
        }
        assert!(
            (braking_distance_rate(w0, dw, dt) - th).abs() < 1e-12,
            "w0 = {w0}"
        );
    }
}

/// From outside the admissible set (which the envelope never reaches from rest) it still
/// returns the hardest braking, inside the input and rate limits.
#[test]
fn brakes_from_an_unsafe_state() {
    let limits = Limits::default();
    let mut env = Envelope::new(&limits, 0.01);
    // Reached by committing commands the filter would never give: 2 m/s (twice the speed
    // limit), 0.1 rad and 2 rad/s of pitch.
    env.commit([200.0, 8.0]);
    env.commit([0.0, 2.0]);
    let s = env.state();
    assert!(
        (s.v - 2.0).abs() < 1e-12 && (s.theta - 0.1).abs() < 1e-12,
        "{s:?}"
    );
    assert!(s.a_x == 0.0 && s.w_pitch == 2.0 && s.v > limits.velocity_max);
    let (u, changed) = env.filter([0.0, 0.0]);
    assert!(changed);
    assert_eq!(u[0], -limits.acceleration_max);
    assert!((u[1] - (2.0 - limits.rotation_acceleration_max * 0.01)).abs() < 1e-12);
    assert_eq!(env.brake(), u);
}
