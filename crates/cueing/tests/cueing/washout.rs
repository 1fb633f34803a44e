//! Integration tests of the classical washout filter: washout of a sustained step,
//! the tilt-rate limit, the steady-state specific force from tilt, the workspace on the
//! built-in scenario, bad parameters, NaN samples, reset and allocation-free stepping.

use mca_cueing::config::{DEFAULT_TILT_RATE_MAX, WashoutConfig};
use mca_cueing::runner::simulate_washout;
use mca_cueing::washout::Washout;
use mca_cueing::{Channel, Recording};
use mca_cueing::{
    ChannelSample, CueingAlgorithm, CueingConfig, CueingError, Metrics, run_closed_loop,
};
use mca_test_support::alloc::allocations_in;
use proptest::prelude::*;

const G: f64 = 9.81;
const DT: f64 = 0.01;

// ---------------------------------------------------------------------------------------------

fn step_sample(k: usize, a_x: f64) -> ChannelSample {
    ChannelSample {
        t: k as f64 * DT,
        a: a_x,
        w: 0.0,
        tilt: None,
    }
}

fn washout(cfg: &WashoutConfig) -> Washout {
    Washout::from_config(cfg, DT).unwrap()
}

/// The platform state integrated independently of the washout from its commands (ZOH).
#[derive(Default)]
struct Platform {
    x: f64,
    v: f64,
    theta: f64,
}

impl Platform {
    fn apply(&mut self, a: f64, w: f64) {
        self.x += DT * self.v + 0.5 * DT * DT * a;
        self.v += DT * a;
        self.theta += DT * w;
    }
}

/// Feed `n` samples of a sustained vehicle acceleration `a` (from rest) and return the
/// platform, the commands and the largest |tilt rate|.
fn run_step(cfg: &WashoutConfig, a: f64, n: usize) -> (Platform, Vec<(f64, f64)>, f64) {
    let mut w = washout(cfg);
    let mut p = Platform::default();
    let mut cmds = Vec::with_capacity(n);
    let mut max_tilt_rate = 0.0f64;
    for k in 0..n {
        let c = w.step(&step_sample(k, a)).unwrap();
        max_tilt_rate = max_tilt_rate.max(w.last_step().w_tilt.abs());
        p.apply(c.a_x, c.w_pitch);
        cmds.push((c.a_x, c.w_pitch));
    }
    (p, cmds, max_tilt_rate)
}

#[test]
fn third_order_step_returns_platform_to_neutral() {
    let cfg = WashoutConfig::default();
    assert_eq!(cfg.translational.order, 3);
    // 3 m/s² sustained: scaled 0.6 m/s², below the clip.
    let (p, cmds, _) = run_step(&cfg, 3.0, 8000);
    // The platform did move (the onset cue) ...
    let peak_a = cmds.iter().fold(0.0f64, |m, c| m.max(c.0.abs()));
    assert!(peak_a > 0.5, "onset cue {peak_a}");
    // ... and is back at the neutral position, at rest, after 80 s (ω_b = 0.25 rad/s).
    assert!(p.x.abs() < 1e-4, "x = {}", p.x);
    assert!(p.v.abs() < 1e-6, "v = {}", p.v);
}

#[test]
fn second_order_step_washes_out_velocity_but_keeps_offset() {
    let mut cfg = WashoutConfig::default();
    cfg.translational.order = 2;
    let a_s = 0.2 * 3.0;
    let (p, _, _) = run_step(&cfg, 3.0, 4000);
    assert!(p.v.abs() < 1e-9, "v = {}", p.v);
    // Final-value theorem: x_∞ = A / ω_t² (up to the O(dt²) trapezoid error).
    let om = cfg.translational.omega_n;
    let x_inf = a_s / (om * om);
    assert!((p.x - x_inf).abs() < 1e-4, "x = {} vs {x_inf}", p.x);
}

#[test]
fn steady_state_specific_force_comes_from_tilt() {
    let cfg = WashoutConfig::default();
    for a in [-4.0, 1.0, 3.0] {
        let (p, cmds, _) = run_step(&cfg, a, 8000);
        let last = cmds.last().unwrap();
        // No surge acceleration or pitch rate left, the tilt supplies g·θ = s_t·a.
        assert!(last.0.abs() < 1e-6 && last.1.abs() < 1e-9, "{last:?}");
        let f = last.0 + G * p.theta;
        assert!((f - 0.2 * a).abs() < 1e-6, "a = {a}: f = {f}");
    }
}

#[test]
fn tilt_rate_never_exceeds_its_limit_and_limit_is_reached() {
    let cfg = WashoutConfig::default();
    // A hard 8 m/s² step: scaled 1.6, clipped to 0.9; the fast low-pass asks for far more
    // than 3 °/s of tilt rate.
    let (p, cmds, max_rate) = run_step(&cfg, 8.0, 3000);
    assert!(
        max_rate <= DEFAULT_TILT_RATE_MAX * (1.0 + 1e-12),
        "{max_rate}"
    );
    assert!(
        max_rate >= DEFAULT_TILT_RATE_MAX * (1.0 - 1e-12),
        "limiter never engaged"
    );
    // With no vehicle rotation the whole pitch rate is tilt rate.
    assert!(
        cmds.iter()
            .all(|c| c.1.abs() <= DEFAULT_TILT_RATE_MAX * (1.0 + 1e-12))
    );
    // The tilt settles at the clipped specific force.
    assert!((G * p.theta - cfg.limits.f_max).abs() < 1e-6, "{}", p.theta);
}

#[test]
fn washout_internal_platform_matches_independent_integration() {
    let cfg = WashoutConfig::default();
    let s = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let mut w = washout(&cfg);
    let mut p = Platform::default();
    for smp in s.samples() {
        let c = w.step(&smp).unwrap();
        p.apply(c.a_x, c.w_pitch);
    }
    let q = w.platform();
    assert!((q.x - p.x).abs() < 1e-12 && (q.v - p.v).abs() < 1e-12);
    assert!((q.theta - p.theta).abs() < 1e-12);
    assert!((q.theta - q.theta_tilt - q.theta_rot).abs() < 1e-15);
}

/// Closed loop on the built-in scenario through the crate's runner and metrics (what
/// `mca simulate --algorithm washout` reports). Prints the Table IV numbers (run with
/// `--nocapture` to see them).
#[test]
fn builtin_scenario_closed_loop_stays_in_workspace() {
    let cfg = CueingConfig::paper().validate().unwrap();
    let scenario = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let mut w = washout(&WashoutConfig::default());
    let (traj, m): (_, Metrics) = run_closed_loop(&mut w, &scenario, &cfg).unwrap();
    println!(
        "washout builtin: rmse_w_hat = {:.6} rad/s, cc_w_hat = {:?}, rmse_f_hat = {:.6} m/s², \
         cc_f_hat = {:?}, peak |x| = {:.4} m, peak |v| = {:.4} m/s, peak |θ| = {:.4} rad, \
         peak |a_x| = {:.3}, peak |ω| = {:.4}, peak α = {:.3}, violations = {}, \
         time above ω threshold = {:.2} s, hexapod = {:?}, counters = {:?}, step µs = {:?}",
        m.rmse_w_hat,
        m.cc_w_hat,
        m.rmse_f_hat,
        m.cc_f_hat,
        m.peak_x,
        m.peak_v,
        m.peak_theta,
        m.peak_a_x,
        m.peak_w_pitch,
        m.peak_alpha,
        m.workspace_violations,
        m.time_above_w_threshold,
        m.hexapod,
        w.counters(),
        m.step_us,
    );
    assert_eq!(traj.len(), scenario.len());
    assert_eq!(m.algorithm, "washout");
    // The runner's plant agrees with the washout's own integration of its commands.
    let q = w.platform();
    let n = traj.len() - 1;
    let last_x = traj.x[n] + DT * traj.v[n] + 0.5 * DT * DT * traj.a_x_cmd[n];
    assert!((last_x - q.x).abs() < 1e-9, "{last_x} vs {}", q.x);
    // The truth on the built-in drive with the default parameters: inside Table I.
    assert_eq!(m.workspace_violations, 0, "{m:?}");
    assert!(m.peak_x <= 0.15 && m.peak_theta <= 0.1047);
    // The tilt bound f_max/g holds.
    let bound = w.params().tilt_bound().unwrap();
    assert!(m.peak_theta <= bound + 0.02);
    // Sensation tracking is meaningful (positive correlation with the reference).
    assert!(
        m.cc_f_hat.unwrap() > 0.5 && m.cc_w_hat.unwrap() > 0.0,
        "{m:?}"
    );
    // The platform is back near neutral at the end of the drive (5 s of standstill).
    assert!(traj.x[n].abs() < 0.05 && traj.theta[n].abs() < 0.02);
}

/// The analytic workspace bound of the second-order surge filter (ζ_t ≥ 1): |x| ≤ f_max/ω_t²,
/// checked on the runner's independently simulated plant.
#[test]
fn second_order_position_bound_holds_on_builtin() {
    let cfg = CueingConfig::paper().validate().unwrap();
    let scenario = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let mut wc = WashoutConfig::default();
    wc.translational.order = 2;
    let mut w = washout(&wc);
    let (traj, m) = run_closed_loop(&mut w, &scenario, &cfg).unwrap();
    let om = wc.translational.omega_n;
    let bound = wc.limits.f_max / (om * om);
    println!("washout order 2 builtin: {m:?}");
    assert!(m.peak_x <= bound + 1e-4, "{} > {bound}", m.peak_x);
    // The velocity is washed out at the final standstill.
    let n = traj.len() - 1;
    assert!(traj.v[n].abs() < 1e-3);
    assert_eq!(m.workspace_violations, 0);
}

/// Without the limiting stage the washout's own commands would leave the workspace on the hard
/// stop (peak |x| beyond 0.15 m); the envelope brakes instead, the platform stays inside, and
/// the metrics report the interventions.
#[test]
fn without_clip_the_envelope_brakes_and_reports_it() {
    let cfg = CueingConfig::paper().validate().unwrap();
    let scenario = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let mut wc = WashoutConfig::default();
    wc.limits.f_max = 100.0;
    wc.translational.order = 2;
    wc.translational.omega_n = 1.5;
    let mut w = washout(&wc);
    let (_, m) = run_closed_loop(&mut w, &scenario, &cfg).unwrap();
    assert_eq!(m.workspace_violations, 0, "{m:?}");
    assert!(m.envelope_steps > 0, "{m:?}");
    // It used the workspace up to the limit (so the envelope really was needed).
    assert!(
        m.peak_x > 0.99 * 0.15 || m.peak_theta > 0.99 * 0.1047,
        "{m:?}"
    );
    // The same filters with the envelope's limits lifted leave the Table I box: the check above
    // is not vacuous.
    let mut free = washout(&wc).with_limits(&mca_cueing::Limits {
        translation_max: 1e3,
        velocity_max: 1e3,
        rotation_max: 1.5,
        ..mca_cueing::Limits::default()
    });
    let (_, m_free) = run_closed_loop(&mut free, &scenario, &cfg).unwrap();
    assert!(m_free.workspace_violations > 0, "{m_free:?}");
    assert_eq!(m_free.envelope_steps, 0);
}

/// Rotational channel: a sustained vehicle pitch-rate step `W` (scaled `w_s = s_r W`). With the
/// second-order high-pass (ζ = 1) the rotational pitch is `w_s t e^{−ω_r t}` and returns to zero;
/// with the first-order one it settles at `w_s/ω_r`.
#[test]
fn rotational_channel_step_responses() {
    let om = 1.0;
    let w_s = 0.5 * 0.2;
    let mut cfg = WashoutConfig::default();
    cfg.rotational.omega_n = om;
    let mut w = washout(&cfg);
    let smp = |k: usize| ChannelSample {
        t: k as f64 * DT,
        a: 0.0,
        w: 0.2,
        tilt: None,
    };
    for k in 0..3000 {
        w.step(&smp(k)).unwrap();
        let t = (k + 1) as f64 * DT;
        let exact = w_s * t * (-om * t).exp();
        assert!((w.platform().theta_rot - exact).abs() < 1e-10, "k = {k}");
        // No specific force, so no tilt.
        assert_eq!(w.platform().theta_tilt, 0.0);
    }
    assert!(w.platform().theta.abs() < 1e-10);
    cfg.rotational.order = 1;
    let mut w = washout(&cfg);
    for k in 0..3000 {
        w.step(&smp(k)).unwrap();
    }
    assert!((w.platform().theta_rot - w_s / om).abs() < 1e-10);
}

#[test]
fn simulate_washout_matches_runner_and_checks_scaling() {
    let cfg = CueingConfig::paper().validate().unwrap();
    let scenario = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(1200)
        .unwrap();
    let params = WashoutConfig::default().validate().unwrap();
    let sim = simulate_washout(&cfg, &params, &scenario).unwrap();
    let mut w = Washout::new(&params, DT).unwrap();
    let (traj, m) = run_closed_loop(&mut w, &scenario, &cfg).unwrap();
    assert_eq!(sim.trajectory.x, traj.x);
    assert_eq!(sim.metrics.rmse_f_hat, m.rmse_f_hat);
    let mut other = WashoutConfig::default();
    other.scaling.rotational = 0.4;
    let e = simulate_washout(&cfg, &other.validate().unwrap(), &scenario).unwrap_err();
    assert_eq!(field_of(e), "scaling.rotational");
}

fn field_of(e: CueingError) -> String {
    match e {
        CueingError::InvalidConfig { field, .. } => field,
        e => panic!("unexpected error {e}"),
    }
}

#[test]
fn bad_parameters_are_typed_errors_naming_the_field() {
    let base = WashoutConfig::default();
    type Setter = fn(&mut WashoutConfig);
    let cases: Vec<(&str, Setter)> = vec![
        ("translational.omega_n", |c| c.translational.omega_n = 0.0),
        ("translational.omega_n", |c| {
            c.translational.omega_n = f64::NAN
        }),
        ("translational.zeta", |c| c.translational.zeta = -0.5),
        ("translational.omega_b", |c| c.translational.omega_b = -1.0),
        ("translational.order", |c| c.translational.order = 4),
        ("tilt.omega_n", |c| c.tilt.omega_n = -2.0),
        ("tilt.zeta", |c| c.tilt.zeta = f64::NAN),
        ("tilt.rate_max", |c| c.tilt.rate_max = -0.01),
        ("tilt.rate_max", |c| c.tilt.rate_max = f64::INFINITY),
        ("rotational.omega_n", |c| c.rotational.omega_n = 0.0),
        ("rotational.zeta", |c| c.rotational.zeta = -1.0),
        ("rotational.order", |c| c.rotational.order = 0),
        ("limits.f_max", |c| c.limits.f_max = -0.1),
        ("limits.w_max", |c| c.limits.w_max = f64::NAN),
        ("scaling.translational", |c| c.scaling.translational = -0.2),
        ("scaling.rotational", |c| c.scaling.rotational = f64::NAN),
    ];
    for (field, set) in &cases {
        let mut c = base;
        set(&mut c);
        assert_eq!(&field_of(c.validate().unwrap_err()), field);
    }
    // ω_b is irrelevant (but must still be a number) for the second-order filter.
    let mut c = base;
    c.translational.order = 2;
    c.translational.omega_b = 0.0;
    assert!(c.validate().is_ok());
    // dt is checked by the constructor.
    let p = base.validate().unwrap();
    for dt in [0.0, -0.01, f64::NAN, 0.5] {
        assert_eq!(field_of(Washout::new(&p, dt).unwrap_err()), "dt");
    }
}

#[test]
fn toml_round_trip_and_unknown_fields() {
    let d = WashoutConfig::default();
    let text = d.to_toml_string();
    assert_eq!(WashoutConfig::from_toml_str(&text).unwrap(), d);
    assert_eq!(WashoutConfig::from_toml_str("").unwrap(), d);
    match WashoutConfig::from_toml_str("[tilt]\nrat_max = 0.1\n").unwrap_err() {
        CueingError::ConfigParse(m) => assert!(m.contains("rat_max"), "{m}"),
        e => panic!("{e}"),
    }
    assert!(WashoutConfig::from_toml_str("bogus = 1\n").is_err());
    let c = WashoutConfig::from_toml_str(
        "[scaling]\ntranslational = 0.3\n[rotational]\norder = 1\nomega_n = 0.5\n",
    )
    .unwrap();
    assert_eq!((c.scaling.translational, c.scaling.rotational), (0.3, 0.5));
    assert_eq!((c.rotational.order, c.rotational.omega_n), (1, 0.5));
}

#[test]
fn published_defaults() {
    let d = WashoutConfig::default();
    assert_eq!((d.scaling.translational, d.scaling.rotational), (0.2, 0.5));
    assert_eq!(d.translational.order, 3);
    assert_eq!(
        (
            d.translational.omega_n,
            d.translational.zeta,
            d.translational.omega_b
        ),
        (2.5, 1.0, 0.25)
    );
    assert_eq!((d.tilt.omega_n, d.tilt.zeta), (5.0, 1.0));
    assert!((d.tilt.rate_max.to_degrees() - 3.0).abs() < 1e-12);
    assert_eq!(
        (d.rotational.order, d.rotational.omega_n, d.rotational.zeta),
        (2, 1.0, 1.0)
    );
}

#[test]
fn nan_sample_is_an_error_and_leaves_state_untouched() {
    let mut w = washout(&WashoutConfig::default());
    for k in 0..50 {
        w.step(&step_sample(k, 2.0)).unwrap();
    }
    let mut twin = w.clone();
    let before = (w.platform(), w.counters(), w.last_step());
    let bad = [
        ChannelSample {
            a: f64::NAN,
            ..step_sample(50, 0.0)
        },
        ChannelSample {
            w: f64::INFINITY,
            ..step_sample(50, 0.0)
        },
        ChannelSample {
            tilt: Some(f64::NAN),
            ..step_sample(50, 0.0)
        },
        ChannelSample {
            t: f64::NAN,
            ..step_sample(50, 0.0)
        },
    ];
    let fields = ["a_x", "w_pitch", "theta", "t"];
    for (s, f) in bad.iter().zip(fields) {
        match w.step(s).unwrap_err() {
            CueingError::NonFiniteSample { field, .. } => assert_eq!(field, f),
            e => panic!("{e}"),
        }
    }
    assert_eq!((w.platform(), w.counters(), w.last_step()), before);
    // And the stream continues exactly as if the bad samples had never come.
    for k in 50..300 {
        let s = step_sample(k, 2.0);
        assert_eq!(w.step(&s).unwrap(), twin.step(&s).unwrap());
    }
}

#[test]
fn reset_restores_the_initial_behaviour() {
    let s = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let mut w = washout(&WashoutConfig::default());
    let first: Vec<_> = s
        .samples()
        .take(1500)
        .map(|x| w.step(&x).unwrap())
        .collect();
    assert!(w.platform().theta.abs() > 0.0);
    w.reset();
    assert_eq!(w.platform(), Default::default());
    assert_eq!(w.counters().steps, 0);
    let again: Vec<_> = s
        .samples()
        .take(1500)
        .map(|x| w.step(&x).unwrap())
        .collect();
    assert_eq!(first, again);
    assert_eq!(w.name(), "washout");
    assert_eq!(w.diagnostics().iterations, 0);
    assert!(!w.diagnostics().infeasible);
}

#[test]
fn step_allocates_nothing() {
    let s = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let samples: Vec<ChannelSample> = s.samples().collect();
    let mut w = washout(&WashoutConfig::default());
    let (acc, n) = allocations_in(|| {
        let mut acc = 0.0;
        for smp in &samples {
            let c = w.step(smp).unwrap();
            acc += c.a_x + c.w_pitch;
        }
        // The error path of a NaN sample allocates nothing either.
        let _ = w.step(&ChannelSample {
            a: f64::NAN,
            ..samples[0]
        });
        acc
    });
    assert_eq!(n, 0, "the washout's step allocated {n} times");
    assert!(acc.is_finite());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    /// For any bounded input stream the commands are finite, the tilt rate respects its limit
    /// and, with the critically damped tilt filter, the tilt angle respects f_max/g.
    #[test]
    fn invariants_on_random_streams(
        seq in prop::collection::vec((-15.0f64..15.0, -1.0f64..1.0, -0.2f64..0.2), 50..400),
        rate in 0.01f64..0.2,
        f_max in 0.1f64..2.0,
    ) {
        let mut cfg = WashoutConfig::default();
        cfg.tilt.rate_max = rate;
        cfg.limits.f_max = f_max;
        let mut w = washout(&cfg);
        for (k, (a, om, th)) in seq.iter().enumerate() {
            let s = ChannelSample { t: k as f64 * DT, a: *a, w: *om, tilt: Some(*th) };
            let c = w.step(&s).unwrap();
            prop_assert!(c.a_x.is_finite() && c.w_pitch.is_finite());
            let info = w.last_step();
            prop_assert!(info.w_tilt.abs() <= rate * (1.0 + 1e-12));
            prop_assert!(info.f_scaled.abs() <= f_max);
            prop_assert!(w.platform().theta_tilt.abs() <= f_max / G * (1.0 + 1e-9) + 1e-15);
        }
    }
}

/// Side-by-side comparison with the MPC cueing on the built-in drive (slow: runs the MPC).
/// `cargo test -p mca-cueing --test cueing -- --ignored --nocapture washout::compare_with_mpc`
#[test]
#[ignore = "runs the MPC over the 35 s drive; a comparison, not a check"]
fn compare_with_mpc() {
    let scenario = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let mut rows = Vec::new();
    let base = CueingConfig::paper().validate().unwrap();
    let mut w = washout(&WashoutConfig::default());
    let (_, m) = run_closed_loop(&mut w, &scenario, &base).unwrap();
    rows.push(("washout".to_string(), m));
    for (np, nc) in [(300, 3), (570, 18)] {
        let cfg = base.with_horizons(np, nc).unwrap();
        let sim = mca_cueing::simulate(&cfg, &scenario).unwrap();
        rows.push((format!("MPC Np={np} Nc={nc}"), sim.metrics));
    }
    println!("| algorithm | RMSE ω̂ | CC ω̂ | RMSE f̂ | CC f̂ | peak |x| | peak |θ| | violations |");
    for (name, m) in rows {
        println!(
            "| {name} | {:.5} | {:.4} | {:.5} | {:.4} | {:.4} | {:.4} | {} |",
            m.rmse_w_hat,
            m.cc_w_hat.unwrap_or(f64::NAN),
            m.rmse_f_hat,
            m.cc_f_hat.unwrap_or(f64::NAN),
            m.peak_x,
            m.peak_theta,
            m.workspace_violations
        );
    }
}

// ---- moved from src/washout.rs
use mca_cueing::config::TranslationalHighPass;
use mca_cueing::washout::*;
use mca_vestibular::TransferFunction;

fn sample(a_x: f64, w_pitch: f64) -> ChannelSample {
    ChannelSample {
        t: 0.0,
        a: a_x,
        w: w_pitch,
        tilt: None,
    }
}

/// The exact ZOH channel reproduces the continuous step response of the surge velocity
/// filter at the sample times: for HP₂ with ζ = 1, `v(t) = A t e^{−ωt}`.
#[test]
fn velocity_channel_matches_analytic_step_response() {
    let mut cfg = WashoutConfig::default();
    cfg.translational.order = 2;
    cfg.limits.f_max = 10.0;
    let p = cfg.validate().unwrap();
    let mut w = Washout::new(&p, 0.01).unwrap();
    let a = 0.2 * 1.5; // scaled step
    let om = cfg.translational.omega_n;
    for k in 1..=500 {
        w.step(&sample(1.5, 0.0)).unwrap();
        let t = k as f64 * 0.01;
        let v = a * t * (-om * t).exp();
        assert!((w.platform().v - v).abs() < 1e-12, "k={k}");
    }
}

/// Third-order surge position of a step: `x(t) = A·L⁻¹{1/((s+ω_b)(s+ω)²)}` at the samples,
/// up to the O(dt²) trapezoid error of integrating the sampled velocity.
#[test]
fn third_order_position_matches_analytic() {
    let mut cfg = WashoutConfig::default();
    cfg.limits.f_max = 10.0;
    let p = cfg.validate().unwrap();
    let mut w = Washout::new(&p, 0.01).unwrap();
    let (om, b) = (cfg.translational.omega_n, cfg.translational.omega_b);
    let a = 0.2;
    // Partial fractions of 1/((s+b)(s+ω)²).
    let c1 = 1.0 / ((om - b) * (om - b));
    let x_exact =
        |t: f64| a * (c1 * (-b * t).exp() - c1 * (-om * t).exp() - t * (-om * t).exp() / (om - b));
    let mut worst = 0.0f64;
    for k in 1..=3000 {
        w.step(&sample(1.0, 0.0)).unwrap();
        let t = k as f64 * 0.01;
        worst = worst.max((w.platform().x - x_exact(t)).abs());
    }
    assert!(worst < 5e-5, "worst position error {worst}");
}

/// Why the surge channel is discretised as a velocity filter: holding the output of the
/// exactly discretised high-pass `HP_t,2(s)` itself leaves a velocity drift of about
/// `A·dt/2` after a step `A` (Euler–Maclaurin: the left Riemann sum of the step response,
/// which starts at 1, exceeds its zero integral by `dt/2`), whereas our command returns the
/// velocity to zero.
#[test]
fn naive_zoh_high_pass_drifts_velocity_filter_does_not() {
    let t = TranslationalHighPass::default();
    let hp = TransferFunction::new(
        vec![1.0, 0.0, 0.0],
        vec![1.0, 2.0 * t.zeta * t.omega_n, t.omega_n * t.omega_n],
    )
    .unwrap();
    let dt = 0.01;
    let mut naive = hp.state_space().discretize(dt).unwrap().filter().unwrap();
    let mut v_naive = 0.0;
    for _ in 0..4000 {
        v_naive += dt * naive.step(1.0).unwrap();
    }
    assert!((v_naive - dt / 2.0).abs() < 1e-4, "naive drift {v_naive}");

    let mut cfg = WashoutConfig::default();
    cfg.translational.order = 2;
    cfg.limits.f_max = 10.0;
    cfg.scaling.translational = 1.0;
    let mut w = Washout::from_config(&cfg, dt).unwrap();
    for _ in 0..4000 {
        w.step(&sample(1.0, 0.0)).unwrap();
    }
    assert!(w.platform().v.abs() < 1e-12, "{}", w.platform().v);
}

#[test]
fn scale_clip_handles_zero_scale_and_overflow() {
    assert_eq!(scale_clip(0.0, f64::INFINITY, 1.0), (0.0, false));
    assert_eq!(scale_clip(0.2, 1e308 * 10.0, 1.0), (1.0, true));
    assert_eq!(scale_clip(0.5, -4.0, 1.0), (-1.0, true));
    assert_eq!(scale_clip(0.5, 1.0, 1.0), (0.5, false));
}

#[test]
fn clones_step_identically() {
    let p = WashoutConfig::default().validate().unwrap();
    let mut a = Washout::new(&p, 0.01).unwrap();
    let mut b = a.clone();
    for k in 0..200 {
        let s = sample((k as f64 * 0.05).sin(), 0.1 * (k as f64 * 0.03).cos());
        assert_eq!(a.step(&s).unwrap(), b.step(&s).unwrap());
    }
}
