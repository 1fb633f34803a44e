//! The OMCT (`mca_tuning::omct`) against independent computations:
//!
//! * the classical washout, linear below its limits, against its own transfer functions
//!   (`WashoutConfig::velocity_filter`, `tilt_filter`, `rotation_filter`) evaluated at `jω`,
//!   times the zero-order hold's half-sample delay `e^{−jωdt/2}` — within 1 % in gain and 1° in
//!   phase at all twelve OMCT frequencies, and a check that the hold's delay is
//!   significant there (without it the check fails); the same for the 6-DoF washout on every
//!   channel of `SixDofConfig::default()` (sway, roll, roll-to-sway, sway-to-roll,
//!   heave, yaw), whose vertical and yaw channels have no tilt;
//! * the body frame: the OMCT's lateral, vertical and yaw responses equal those of the 6-DoF
//!   platform itself (`sixdof::washout`, `sixdof::run`) fitted from its pose;
//! * a pure-gain system: the direct tests measure exactly the gain times the hold
//!   (`K·e^{−jωdt/2}·sinc(ωdt/2)`), the sensed tests exactly the gain, phase 0;
//! * the limit-activity report: no activity at the default amplitudes, activity and distortion
//!   once the amplitude reaches a limit (washout tilt-rate limiter and clip, MPC constraints);
//! * determinism over thread counts, and typed errors for bad settings.

use mca_cueing::config::{ValidatedWashout, WashoutConfig};
use mca_cueing::sixdof::SixDofConfig;
use mca_cueing::{
    Channel, ChannelSample, CueingAlgorithm, CueingConfig, CueingError, PlatformCommand, Recording,
    ReferenceMode, ValidatedConfig,
};
use mca_tuning::TuningError;
use mca_tuning::omct::{
    Axis, Omct, OmctProbe, OmctReport, OmctRun, OmctSettings, OmctTest, TestKind, hold_factor,
    omct_frequencies, omct_mpc, omct_six_dof_mpc, omct_six_dof_washout, omct_washout, ramp_factor,
};
use mca_vestibular::c64;

const G: f64 = 9.81;

/// The washout's analytic response of a direct or cross-coupling test of any channel,
/// continuous time, by the test's kind: translational `s_t·(jω·V + g_c·L)`, rotational
/// `s_r·jω·R`, translation-to-rotation `g·s_t·L`, rotation-to-translation `s_r·jω·R` (the
/// platform's `g·ρ` uncompensated) — e.g. surge, pitch, surge-to-pitch, pitch-to-surge, and
/// sway, roll, sway-to-roll, roll-to-sway; heave `s_t·jω·V` and yaw `s_r·jω·R` (`V = HP_t/s`,
/// `L = LP/g`, `R = HP_r/s`; `g_c = g` where the channel has tilt coordination, 0 on the
/// vertical channel), without the hold.
fn washout_analytic(w: &WashoutConfig, test: OmctTest, omega: f64) -> c64 {
    let jw = c64::new(0.0, omega);
    let v = w
        .velocity_filter()
        .unwrap()
        .frequency_response(omega)
        .unwrap();
    let l = w.tilt_filter().unwrap().frequency_response(omega).unwrap();
    let r = w
        .rotation_filter()
        .unwrap()
        .frequency_response(omega)
        .unwrap();
    let (st, sr) = (w.scaling.translational, w.scaling.rotational);
    let tilt = test.channel().has_tilt() && w.tilt.rate_max > 0.0;
    let g_c = if tilt { G } else { 0.0 };
    match test.kind() {
        TestKind::Translational => (jw * v + l * g_c) * st,
        TestKind::Rotational => jw * r * sr,
        TestKind::TranslationToRotation => l * (G * st),
        TestKind::RotationToTranslation => jw * r * sr,
        other => panic!("no analytic response for {other:?}"),
    }
}

/// Gain ratio − 1 and phase difference (degrees, wrapped to ±180) of `measured` against `want`.
fn errors(measured: c64, want: c64) -> (f64, f64) {
    let q = measured / want;
    (q.norm() - 1.0, q.im.atan2(q.re).to_degrees())
}

fn default_cfg() -> ValidatedConfig {
    CueingConfig::default().validate().unwrap()
}

fn washout_report(w: &WashoutConfig, settings: OmctSettings) -> OmctReport {
    omct_washout(&default_cfg(), &w.validate().unwrap(), settings).unwrap()
}

/// Worst gain and phase errors of the washout's tests of one kind against the analytic
/// response, with the hold (`with_hold`) or without.
fn worst_errors(
    w: &WashoutConfig,
    report: &OmctReport,
    sensed: bool,
    with_hold: bool,
) -> (f64, f64) {
    let dt = report.dt;
    let (mut eg, mut ep) = (0.0f64, 0.0f64);
    for test in report
        .tests()
        .into_iter()
        .filter(|t| t.is_sensed() == sensed)
    {
        for p in report.points_of(test) {
            let mut want = washout_analytic(w, test, p.frequency);
            if with_hold {
                // The continuous platform signal lags the samples by half a hold.
                let h = 0.5 * p.frequency * dt;
                want *= c64::new(h.cos(), -h.sin());
            }
            let (g, ph) = errors(p.response(), want);
            println!(
                "{:<22} ω = {:>7.4}: gain {:.6} (analytic {:.6}, {:+.3e}), phase {:+9.3}° ({:+.4}°), distortion {:.1e}, settling {:.1e}",
                test.id(),
                p.frequency,
                p.gain,
                want.norm(),
                g,
                p.phase_deg.unwrap(),
                ph,
                p.distortion.unwrap(),
                p.settling.unwrap()
            );
            eg = eg.max(g.abs());
            ep = ep.max(ph.abs());
        }
    }
    (eg, ep)
}

/// The washout's measured OMCT equals its analytic frequency response within 1 % in
/// gain and 1° in phase at all twelve frequencies (direct and cross-coupling tests, the hold's
/// half-sample delay included); the measured runs are linear (no clip, no rate limit, no
/// envelope).
#[test]
fn washout_omct_equals_its_transfer_functions() {
    for (name, w) in [
        (
            "default (3rd-order surge, 2nd-order pitch)",
            WashoutConfig::default(),
        ),
        ("2nd-order surge, 1st-order pitch", {
            let mut w = WashoutConfig::default();
            w.translational.order = 2;
            w.rotational.order = 1;
            w.rotational.omega_n = 0.5;
            w
        }),
    ] {
        let report = washout_report(&w, OmctSettings::default());
        assert!(report.is_linear(), "{name}: {:?}", report.runs);
        assert_eq!(report.points.len(), 8 * 12);
        let (eg, ep) = worst_errors(&w, &report, false, true);
        println!("{name}: worst gain error {eg:.2e}, worst phase error {ep:.4}°");
        assert!(eg < 0.01 && ep < 1.0, "{name}: {eg} {ep}");
        // In fact the agreement is far better: the remaining error is the hold's sinc factors
        // and aliasing, O((ω dt)²).
        assert!(eg < 5e-3 && ep < 0.1, "{name}: {eg} {ep}");
        // Where the loop is linear the sensed tests equal the direct ones but for the sampling
        // convention: against the analytic response without the hold delay.
        let (sg, sp) = worst_errors(&w, &report, true, false);
        println!("{name}: sensed tests, worst gain error {sg:.2e}, worst phase error {sp:.4}°");
        assert!(sg < 0.01 && sp < 1.0, "{name}: {sg} {sp}");
        assert!(
            report.max_distortion() < 1e-3,
            "{}",
            report.max_distortion()
        );
        assert!(report.max_settling() < 1e-3, "{}", report.max_settling());
    }
}

/// The hold's half-sample delay is significant at the OMCT frequencies: compared with the bare
/// transfer functions the check fails (4.5° at 15.85 rad/s and 100 Hz), and the failure is the
/// delay, `ωdt/2`.
#[test]
fn washout_without_the_hold_delay_misses_the_tolerance() {
    let w = WashoutConfig::default();
    let settings = OmctSettings {
        frequencies: vec![omct_frequencies()[11]],
        ..OmctSettings::default()
    };
    let report = washout_report(&w, settings);
    let (_, ep) = worst_errors(&w, &report, false, false);
    let delay = (0.5 * omct_frequencies()[11] * report.dt).to_degrees();
    assert!(ep > 1.0, "{ep}");
    assert!((ep - delay).abs() < 0.05, "{ep} vs {delay}");
}

/// A pure-gain system: platform surge acceleration `K_t·f_v`, pitch rate `K_r·ω_v`.
#[derive(Clone, Debug)]
struct PureGain {
    k_t: f64,
    k_r: f64,
}

impl CueingAlgorithm for PureGain {
    fn step(&mut self, s: &ChannelSample) -> Result<PlatformCommand, CueingError> {
        Ok(PlatformCommand {
            a_x: self.k_t * s.specific_force(),
            w_pitch: self.k_r * s.w,
        })
    }
    fn reset(&mut self) {}
    fn name(&self) -> &str {
        "pure-gain"
    }
}

impl OmctProbe for PureGain {}

/// A pure gain measures its gain: exactly `K` with phase 0 on the sensed tests (both sides at the
/// sample instants through the same models), and exactly `K` times the zero-order hold
/// `e^{−jωdt/2}·sinc(ωdt/2)` on the direct tests (the continuous platform signal); the surge
/// input does not pitch the platform (no response, no phase).
#[test]
fn a_pure_gain_measures_its_gain() {
    let (k_t, k_r) = (0.4, 0.7);
    let cfg = default_cfg();
    let omct = Omct::new(&cfg, OmctSettings::default()).unwrap();
    let report = omct.measure(|_| Ok(PureGain { k_t, k_r })).unwrap();
    assert_eq!(report.algorithm, "pure-gain");
    // Nothing limits a pure gain (it does leave the workspace at low frequencies: it has no
    // washout; the simulated plant is unbounded and linear).
    assert!(report.is_linear());
    assert!(!report.is_safe());
    let dt = cfg.dt();
    for (i, &w) in omct_frequencies().iter().enumerate() {
        let hold = hold_factor(w, dt);
        let at = |t| report.point(t, i).unwrap();
        for (test, k) in [
            (OmctTest::Surge, k_t),
            (OmctTest::Pitch, k_r),
            (OmctTest::PitchToSurge, k_r),
        ] {
            let p = at(test);
            assert!(
                (p.response() - hold * k).norm() < 1e-9 * k,
                "{test:?} {w}: {p:?}"
            );
            // Gain K·sinc(ωdt/2), phase −ωdt/2: the hold, nothing else.
            assert!((p.gain - k * (0.5 * w * dt).sin() / (0.5 * w * dt)).abs() < 1e-9);
            assert!((p.phase_deg.unwrap() + (0.5 * w * dt).to_degrees()).abs() < 1e-7);
            assert!(p.distortion.unwrap() < 1e-9, "{test:?} {w}: {p:?}");
        }
        for (test, k) in [(OmctTest::SensedSurge, k_t), (OmctTest::SensedPitch, k_r)] {
            let p = at(test);
            assert!((p.gain - k).abs() < 1e-9 * k, "{test:?} {w}: {p:?}");
            assert!(p.phase_deg.unwrap().abs() < 1e-7, "{test:?} {w}: {p:?}");
        }
        // The platform's otolith sees g·θ(t), linear within each step, the vehicle's the held
        // g·θ_v(t_k): equal to O((ω dt)²).
        let p = at(OmctTest::SensedPitchToSurge);
        let (eg, ep) = errors(p.response(), c64::new(k_r, 0.0));
        assert!(eg.abs() < 3e-3 && ep.abs() < 0.6, "{w}: {eg} {ep}");
        for test in [OmctTest::SurgeToPitch, OmctTest::SensedSurgeToPitch] {
            let p = at(test);
            assert_eq!(p.gain, 0.0, "{test:?}");
            assert!(p.phase_deg.is_none() && p.distortion.is_none() && p.settling.is_none());
        }
    }
}

/// Large amplitudes drive the washout into its tilt-rate limiter and clip: the run reports the
/// activity, the response becomes a describing function and its distortion shows it.
#[test]
fn washout_limits_are_reported_and_distort() {
    let w = WashoutConfig::default();
    let settings = OmctSettings {
        frequencies: vec![1.0, 5.0],
        surge_amplitude: 20.0, // f_s = 4 m/s² > f_max = 0.9: clipped
        ..OmctSettings::default()
    };
    let report = washout_report(&w, settings);
    let surge: Vec<_> = report
        .runs
        .iter()
        .filter(|r| r.input == Axis::Surge)
        .collect();
    for r in &surge {
        assert!(r.limited_steps > 0, "{r:?}");
        assert!(r.peak_limit_usage >= 1.0, "{r:?}");
        assert!(!r.is_linear());
    }
    let d = report
        .point(OmctTest::Surge, 0)
        .unwrap()
        .distortion
        .unwrap();
    assert!(d > 0.05, "distortion {d}");
    // The pitch runs kept their small amplitude and stay linear.
    for r in report.runs.iter().filter(|r| r.input == Axis::Pitch) {
        assert!(r.is_linear(), "{r:?}");
    }
    assert!(!report.is_linear());
}

/// The MPC (the default configuration, whatever its tuning) at small amplitudes: no constraint
/// of its QP at its bound anywhere over the horizon, no envelope, no fallback — then the
/// receding-horizon law is linear, so the measured response does not depend on the amplitude
/// (doubling it changes nothing but rounding) and is undistorted; with a surge amplitude that
/// needs more than the stroke, its constraints act, and the distortion shows it.
#[test]
fn mpc_constraint_activity_is_reported() {
    let cfg = default_cfg();
    let small = OmctSettings {
        frequencies: vec![0.631, 3.98],
        surge_amplitude: 0.05,
        pitch_amplitude: 0.001,
        ..OmctSettings::default()
    };
    let report = omct_mpc(&cfg, small.clone()).unwrap();
    println!("{:?}", report.runs);
    assert!(report.is_linear(), "{:?}", report.runs);
    for r in &report.runs {
        assert!(
            r.peak_limit_usage > 0.0 && r.peak_limit_usage < 1.0 - 1e-6,
            "{r:?}"
        );
    }
    assert!(
        report.max_distortion() < 1e-3,
        "{}",
        report.max_distortion()
    );
    assert!(report.max_settling() < 1e-2, "{}", report.max_settling());
    let double = OmctSettings {
        surge_amplitude: 0.1,
        pitch_amplitude: 0.002,
        ..small.clone()
    };
    let report2 = omct_mpc(&cfg, double).unwrap();
    assert!(report2.is_linear(), "{:?}", report2.runs);
    for (p, q) in report.points.iter().zip(&report2.points) {
        let scale = p.gain.max(1e-6);
        assert!(
            (p.response() - q.response()).norm() < 1e-6 * scale,
            "{:?} {}: {p:?} vs {q:?}",
            p.test,
            p.frequency
        );
    }

    let big = OmctSettings {
        frequencies: vec![0.631],
        surge_amplitude: 40.0,
        ..small
    };
    let report = omct_mpc(&cfg, big).unwrap();
    let r = &report.runs[0];
    println!("{r:?}");
    assert_eq!(r.input, Axis::Surge);
    assert!(
        r.limited_steps > 0 && r.peak_limit_usage >= 1.0 - 1e-6,
        "{r:?}"
    );
    assert!(r.peak_limit.is_some(), "{r:?}");
    let d = report
        .point(OmctTest::Surge, 0)
        .unwrap()
        .distortion
        .unwrap();
    assert!(d > 0.01, "distortion {d}");
}

/// The result does not depend on the number of threads (the runs are independent and collected
/// in order).
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let w = WashoutConfig::default();
    let settings = OmctSettings {
        frequencies: omct_frequencies()[6..].to_vec(),
        ..OmctSettings::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| washout_report(&w, settings.clone()))
    };
    assert_eq!(run(1), run(3));
}

/// The MPC with each reference predictor runs through the OMCT (one frequency): finite
/// responses, and a run in which no limit acted is undistorted (the law is linear then).
#[test]
fn mpc_predictors_run() {
    for reference in ["preview", "decay", "vehicle"] {
        let mode: ReferenceMode =
            toml::from_str::<CueingConfig>(&format!("reference = \"{reference}\""))
                .unwrap()
                .reference;
        let (cfg, _) = CueingConfig::default().with_reference(mode);
        let cfg = cfg.validate().unwrap();
        let settings = OmctSettings {
            frequencies: vec![omct_frequencies()[11]],
            surge_amplitude: 0.05,
            pitch_amplitude: 0.001,
            settle_min: 20.0,
            analysis_min: 5.0,
            ..OmctSettings::default()
        };
        let report = omct_mpc(&cfg, settings).unwrap();
        println!("{reference}: {:?}", report.runs);
        for r in &report.runs {
            if reference == "preview" {
                // The input outlasts the analysis window by the horizon.
                assert_eq!(r.plan.tail, cfg.np());
            }
            if r.is_linear() {
                for p in report
                    .points_of(OmctTest::Surge)
                    .chain(report.points_of(OmctTest::Pitch))
                {
                    if p.test.input() == r.input {
                        assert!(p.distortion.unwrap() < 1e-3, "{reference}: {p:?}");
                    }
                }
            }
        }
        for p in &report.points {
            assert!(p.gain.is_finite(), "{reference}: {p:?}");
        }
    }
}

/// Bad settings are typed errors naming the setting, never panics.
#[test]
fn bad_settings_are_errors() {
    let cfg = default_cfg();
    let field = |s: OmctSettings| match Omct::new(&cfg, s) {
        Err(TuningError::InvalidOmctSetting { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    let base = OmctSettings::default;
    let with = |f: Vec<f64>| OmctSettings {
        frequencies: f,
        ..base()
    };
    assert_eq!(field(with(vec![])), "frequencies");
    assert_eq!(field(with(vec![1.0, 0.5])), "frequencies");
    assert_eq!(field(with(vec![1.0, 1.0])), "frequencies");
    assert_eq!(field(with(vec![f64::NAN])), "frequencies");
    assert_eq!(field(with(vec![-1.0])), "frequencies");
    assert_eq!(field(with(vec![200.0])), "frequencies"); // < 4 samples per period at 100 Hz
    assert_eq!(field(with(vec![1e-4])), "frequencies"); // a run of millions of samples
    assert_eq!(
        field(OmctSettings {
            surge_amplitude: 0.0,
            ..base()
        }),
        "surge_amplitude"
    );
    assert_eq!(
        field(OmctSettings {
            pitch_amplitude: f64::INFINITY,
            ..base()
        }),
        "pitch_amplitude"
    );
    assert_eq!(
        field(OmctSettings {
            analysis_periods: 1,
            ..base()
        }),
        "analysis_periods"
    );
    assert_eq!(
        field(OmctSettings {
            settle_min: -1.0,
            ..base()
        }),
        "settle_min"
    );
    let msg = Omct::new(&cfg, with(vec![1.0, 0.5]))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("frequencies") && msg.contains("increase"),
        "{msg}"
    );
    // A factory's error comes back as it is.
    let omct = Omct::new(&cfg, with(vec![1.0])).unwrap();
    let e = omct
        .measure(|_| -> Result<PureGain, CueingError> {
            Err(WashoutConfig {
                limits: mca_cueing::config::InputLimits {
                    f_max: -1.0,
                    w_max: 1.0,
                },
                ..WashoutConfig::default()
            }
            .validate()
            .map(|_: ValidatedWashout| unreachable!())
            .unwrap_err())
        })
        .unwrap_err();
    assert!(e.to_string().contains("limits.f_max"), "{e}");
}

/// The 6-DoF washout (`sixdof::washout`: the default washout on every channel of
/// `SixDofConfig::default()`, each with its channel's limits) against its transfer functions,
/// channel by channel: the sway, roll, roll-to-sway and sway-to-roll tests are the lateral
/// channel's, heave the vertical channel's (no tilt: `s_t·HP_t`), yaw the yaw channel's; all 20
/// tests at all twelve frequencies, linear, within 1 % and 1° (in fact the same 0.5 % and 0.1°
/// as the longitudinal channel), the sensed ones without the hold's delay.
#[test]
fn six_dof_washout_omct_equals_its_transfer_functions() {
    let cfg = SixDofConfig::default().validate().unwrap();
    for (name, w) in [
        ("default", WashoutConfig::default()),
        ("2nd-order translation, 1st-order rotation", {
            let mut w = WashoutConfig::default();
            w.translational.order = 2;
            w.rotational.order = 1;
            w.rotational.omega_n = 0.5;
            w
        }),
    ] {
        let report = omct_six_dof_washout(
            &cfg,
            &w.validate().unwrap(),
            &Channel::ALL,
            OmctSettings::default(),
        )
        .unwrap();
        assert!(report.is_linear(), "{name}: {:?}", report.runs);
        assert_eq!(report.tests(), OmctTest::ALL.to_vec());
        assert_eq!(report.points.len(), 20 * 12);
        assert_eq!(report.runs.len(), 6 * 12);
        for c in Channel::ALL {
            let mut only = report.clone();
            only.points.retain(|p| p.test.channel() == c);
            let (eg, ep) = worst_errors(&w, &only, false, true);
            println!("{name}, {c}: worst gain error {eg:.2e}, worst phase error {ep:.4}°");
            assert!(eg < 0.01 && ep < 1.0, "{name} {c}: {eg} {ep}");
            assert!(eg < 5e-3 && ep < 0.1, "{name} {c}: {eg} {ep}");
            let (sg, sp) = worst_errors(&w, &only, true, false);
            println!("{name}, {c}: sensed, worst gain error {sg:.2e}, worst phase error {sp:.4}°");
            assert!(sg < 0.01 && sp < 1.0, "{name} {c}: {sg} {sp}");
        }
        assert!(
            report.max_distortion() < 1e-3,
            "{}",
            report.max_distortion()
        );
        assert!(report.max_settling() < 1e-3, "{}", report.max_settling());
    }
}

/// The lateral washout's cross-coupling tests are not copies of the direct ones: without tilt
/// coordination (`tilt.rate_max = 0`) the sway-to-roll response vanishes and the sway response
/// loses the tilt path (at 0.1 rad/s it is the translational high-pass alone, far below the
/// tilt's 0.2), and both still equal their transfer functions.
#[test]
fn lateral_washout_without_tilt_has_no_sway_to_roll() {
    let cfg = SixDofConfig::default().validate().unwrap();
    let mut w = WashoutConfig::default();
    w.tilt.rate_max = 0.0;
    let report = omct_six_dof_washout(
        &cfg,
        &w.validate().unwrap(),
        &[Channel::Lateral],
        OmctSettings {
            frequencies: vec![0.1, 1.0, 10.0],
            ..OmctSettings::default()
        },
    )
    .unwrap();
    assert!(report.is_linear(), "{:?}", report.runs);
    for p in report.points_of(OmctTest::SwayToRoll) {
        assert_eq!(p.gain, 0.0, "{p:?}");
    }
    for p in report.points_of(OmctTest::SensedSwayToRoll) {
        assert_eq!(p.gain, 0.0, "{p:?}");
    }
    let sway = report.point(OmctTest::Sway, 0).unwrap();
    assert!(sway.gain < 0.01, "{sway:?}");
    let mut rest = report.clone();
    rest.points
        .retain(|p| p.test.kind() != TestKind::TranslationToRotation);
    let (eg, ep) = worst_errors(&w, &rest, false, true);
    assert!(eg < 5e-3 && ep < 0.1, "{eg} {ep}");
}

/// Least-squares phasor `Y` of `y_k ≈ c₀ + Re(Y e^{jωt_k})` over `range` (the test's own fit:
/// normal equations solved by Cramer's rule).
fn phasor(y: &[f64], range: std::ops::Range<usize>, omega: f64, dt: f64) -> c64 {
    let mut m = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for k in range {
        let (s, c) = (omega * k as f64 * dt).sin_cos();
        let phi = [c, s, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += phi[i] * phi[j];
            }
            b[i] += phi[i] * y[k];
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    let column = |j: usize| {
        let mut mj = m;
        for i in 0..3 {
            mj[i][j] = b[i];
        }
        det(&mj) / d
    };
    c64::new(column(0), -column(1))
}

/// The body frame: each 6-DoF test measured by the OMCT (channel frame, `Channel::project`'s
/// signs) equals the response of the 6-DoF washout platform itself (`sixdof::washout` run by
/// `sixdof::run` on the body-frame sinusoid of the axis, all four channels stepping) fitted
/// from its body-frame pose `[x, y, z, φ, θ, ψ]` at the sample instants: the rotations'
/// angles (`H_rot = sinc²(ωdt/2)·Φ_p/Φ_v`), the translations' specific force
/// `f = q̈ + g_c·(tilt angle)` in the body frame (`f_y = ÿ − gφ`, `f_z` = `z̈`, `f_x = ẍ + gθ`,
/// `q̈` from the sampled position, `−ω²Q`), and the cross tests against `−gφ_v` and
/// `−f_y,v/g` (the body-frame roll that would supply `f_y`). At 1 and 2.5 rad/s, where the
/// sampled position's aliasing is below 10⁻³.
#[test]
fn six_dof_tests_equal_the_platform_pose_in_the_body_frame() {
    let cfg = SixDofConfig::default().validate().unwrap();
    let wcfg = WashoutConfig::default();
    let settings = OmctSettings {
        frequencies: vec![1.0, 2.512],
        ..OmctSettings::default()
    };
    let report = omct_six_dof_washout(
        &cfg,
        &wcfg.validate().unwrap(),
        &Channel::ALL,
        settings.clone(),
    )
    .unwrap();
    let dt = cfg.dt();
    let mut platform = mca_cueing::sixdof::washout(&cfg, &wcfg).unwrap();
    // Body-frame pose indices and the sign of gravity in each translation's specific force:
    // f_x = ẍ + gθ, f_y = ÿ − gφ, f_z = z̈ (no tilt).
    let tilt_of = |axis: Axis| match axis {
        Axis::Surge => Some((4usize, G)),
        Axis::Sway => Some((3, -G)),
        _ => None,
    };
    let pose_index = |axis: Axis| match axis {
        Axis::Surge => 0,
        Axis::Sway => 1,
        Axis::Heave => 2,
        Axis::Roll => 3,
        Axis::Pitch => 4,
        _ => 5,
    };
    let mut checked = 0;
    for (i, &omega) in settings.frequencies.iter().enumerate() {
        let plan = settings.plan(omega, dt);
        let n = plan.samples();
        for axis in Axis::ALL {
            let amp = settings.amplitude(axis);
            let samples: Vec<_> = (0..n)
                .map(|k| axis.vehicle_sample(amp, omega, k as f64 * dt))
                .collect();
            let col = |f: &dyn Fn(&mca_cueing::MotionSample) -> f64| -> Vec<f64> {
                samples.iter().map(f).collect()
            };
            let scenario = Recording::from_columns(
                format!("{}-{omega}", axis.as_str()),
                dt,
                0.0,
                [col(&|s| s.a[0]), col(&|s| s.a[1]), col(&|s| s.a[2])],
                [col(&|s| s.w[0]), col(&|s| s.w[1]), col(&|s| s.w[2])],
                [None, None, None],
            )
            .unwrap();
            let run = mca_cueing::sixdof::run(&mut platform, &scenario, &cfg).unwrap();
            assert_eq!(run.violations(), 0, "{axis:?} {omega}");
            let window = plan.window();
            let pose = |j: usize| -> Vec<f64> { run.pose.iter().map(|q| q[j]).collect() };
            let fit = |y: &[f64]| phasor(y, window.clone(), omega, dt);
            let sine = |a: f64| c64::new(0.0, -a);
            let mut check = |test: OmctTest, measured: c64| {
                let want = report.point(test, i).unwrap().response();
                let err = (measured - want).norm() / want.norm().max(1e-3);
                println!(
                    "{:<14} ω = {omega:.3}: OMCT {:.5} ∠ {:+.2}°, pose {:.5} ∠ {:+.2}°, rel. diff {err:.1e}",
                    test.id(),
                    want.norm(),
                    want.arg().to_degrees(),
                    measured.norm(),
                    measured.arg().to_degrees()
                );
                assert!(err < 1e-3, "{test:?} {omega}: {err}");
                checked += 1;
            };
            let ramp = ramp_factor(omega, dt);
            if axis.is_rotation() {
                // Platform angle against the vehicle's `amp·sin ωt` (the same sign convention
                // in the body frame as the vehicle's).
                let rho = fit(&pose(pose_index(axis))) * ramp;
                let direct = OmctTest::ALL
                    .into_iter()
                    .find(|t| {
                        t.input() == axis && t.kind() == TestKind::Rotational && !t.is_sensed()
                    })
                    .unwrap();
                check(direct, rho / sine(amp));
                if let Some(t) = OmctTest::ALL.into_iter().find(|t| {
                    t.input() == axis
                        && t.kind() == TestKind::RotationToTranslation
                        && !t.is_sensed()
                }) {
                    // f = q̈ + (±g)·tilt angle, against the gravity component (±g)·ρ_v.
                    let tr = match axis {
                        Axis::Pitch => Axis::Surge,
                        _ => Axis::Sway,
                    };
                    let (ti, gs) = tilt_of(tr).unwrap();
                    let f = fit(&pose(pose_index(tr))) * (-omega * omega)
                        + fit(&pose(ti)) * (gs * ramp);
                    check(t, f / sine(gs * amp));
                }
            } else {
                let q = fit(&pose(pose_index(axis))) * (-omega * omega);
                let tilt = tilt_of(axis);
                let f = match tilt {
                    Some((ti, gs)) => q + fit(&pose(ti)) * (gs * ramp),
                    None => q,
                };
                let direct = OmctTest::ALL
                    .into_iter()
                    .find(|t| {
                        t.input() == axis && t.kind() == TestKind::Translational && !t.is_sensed()
                    })
                    .unwrap();
                check(direct, f / sine(amp));
                if let Some((ti, gs)) = tilt {
                    // The tilt angle against the one that would supply f_v: (±g)·ρ = f_v.
                    let t = OmctTest::ALL
                        .into_iter()
                        .find(|t| {
                            t.input() == axis
                                && t.kind() == TestKind::TranslationToRotation
                                && !t.is_sensed()
                        })
                        .unwrap();
                    check(t, fit(&pose(ti)) * ramp / sine(amp / gs));
                }
            }
        }
    }
    assert_eq!(checked, 2 * 10);
}

/// A pure gain on every channel of the 6-DoF default: the direct and cross tests measure
/// exactly the gain times the hold, the sensed ones exactly the gain (the vertical channel's
/// otolith and the roll and yaw canals included); without tilt (vertical, yaw) there is no
/// cross test at all.
#[test]
fn a_pure_gain_measures_its_gain_on_every_channel() {
    let (k_t, k_r) = (0.4, 0.7);
    let cfg = SixDofConfig::default().validate().unwrap();
    let settings = OmctSettings {
        frequencies: vec![0.251, 3.981],
        ..OmctSettings::default()
    };
    for c in Channel::ALL {
        let omct = Omct::new(cfg.channel(c), settings.clone()).unwrap();
        assert_eq!(omct.channel(), c);
        let report = omct.measure(|_| Ok(PureGain { k_t, k_r })).unwrap();
        assert!(report.is_linear());
        assert_eq!(report.channels(), vec![c]);
        let tests = report.tests();
        assert_eq!(tests, OmctTest::of(c).collect::<Vec<_>>());
        assert_eq!(tests.len(), if c.has_tilt() { 8 } else { 2 });
        let dt = cfg.dt();
        for (i, &w) in settings.frequencies.iter().enumerate() {
            for test in &tests {
                let p = report.point(*test, i).unwrap();
                let k = match test.kind() {
                    TestKind::Translational => k_t,
                    TestKind::TranslationToRotation => continue,
                    _ => k_r,
                };
                if test.is_sensed() {
                    if test.kind() == TestKind::RotationToTranslation {
                        continue; // the otolith's ramp against held samples, checked above
                    }
                    assert!((p.gain - k).abs() < 1e-9 * k, "{test:?} {w}: {p:?}");
                    assert!(p.phase_deg.unwrap().abs() < 1e-7, "{test:?} {w}: {p:?}");
                } else {
                    let want = hold_factor(w, dt) * k;
                    assert!(
                        (p.response() - want).norm() < 1e-9 * k,
                        "{test:?} {w}: {p:?}"
                    );
                }
            }
        }
    }
}

/// The 6-DoF MPC (`SixDofConfig::default()`'s tuned channels) at the default amplitudes — the
/// lateral inputs at a tenth of theirs: with its washout prior the lateral channel follows the
/// washout's sway, whose held plan meets the stroke bound at the default sway amplitude (a
/// describing function there, docs/omct.md) — is linear on the lateral and yaw channels and on
/// heave at the high frequency (no constraint at its bound over the horizon, no envelope, no
/// fallback, largest use below 0.8), undistorted and settled, and the response is the same at
/// half the amplitudes (to 10⁻⁶ relative: the law is linear there). The vertical table plans on
/// its heave stroke at the low frequency at any amplitude (its plan's held tail reaches the
/// bound; checked at the default amplitude and a half and a quarter of it): a describing
/// function there, safe. Its merged report has every test.
#[test]
fn six_dof_mpc_is_linear_at_the_default_amplitudes() {
    let cfg = SixDofConfig::default().validate().unwrap();
    let d = OmctSettings::default();
    let settings = OmctSettings {
        frequencies: vec![0.398, 15.849],
        sway_amplitude: 0.1 * d.sway_amplitude,
        roll_amplitude: 0.1 * d.roll_amplitude,
        ..OmctSettings::default()
    };
    let channels = [Channel::Lateral, Channel::Vertical, Channel::Yaw];
    let report = omct_six_dof_mpc(&cfg, &channels, settings.clone()).unwrap();
    let half = OmctSettings {
        sway_amplitude: 0.5 * settings.sway_amplitude,
        roll_amplitude: 0.5 * settings.roll_amplitude,
        heave_amplitude: 0.5 * d.heave_amplitude,
        yaw_amplitude: 0.5 * d.yaw_amplitude,
        ..settings.clone()
    };
    let small = omct_six_dof_mpc(&cfg, &channels, half).unwrap();
    for (r, q) in report.runs.iter().zip(&small.runs) {
        assert_eq!(q.amplitude, 0.5 * r.amplitude, "{:?}", r.input);
    }
    // The low-frequency heave runs: on the stroke bound at every amplitude tried.
    let quarter = OmctSettings {
        heave_amplitude: 0.25 * d.heave_amplitude,
        ..settings.clone()
    };
    let tiny = omct_six_dof_mpc(&cfg, &[Channel::Vertical], quarter).unwrap();
    let low_heave = |r: &OmctRun| r.input == Axis::Heave && r.frequency < 1.0;
    for r in report.runs.iter().chain(&small.runs).chain(&tiny.runs) {
        assert!(r.is_safe(), "{r:?}");
        if low_heave(r) {
            assert!(!r.is_linear() && r.peak_limit_usage > 0.99, "{r:?}");
        }
    }
    for (p, q) in report.points.iter().zip(&small.points) {
        assert_eq!((p.test, p.frequency), (q.test, q.frequency));
        if low_heave(report.run_of(p).unwrap()) {
            continue;
        }
        assert!(
            (p.response() - q.response()).norm() < 1e-6 * p.gain.max(1e-6),
            "{:?} {}: {p:?} vs {q:?}",
            p.test,
            p.frequency
        );
        // Below 0.5 % harmonic distortion (measured 0.22 %, on the lateral channel with its
        // prior, at a tenth of the sway amplitude), and settled.
        assert!(p.distortion.unwrap() < 5e-3, "{p:?}");
        assert!(p.settling.unwrap() < 1e-2, "{p:?}");
    }
    for r in report.runs.iter().filter(|r| !low_heave(r)) {
        println!(
            "{:?} {:.3}: peak {:.3} ({:?})",
            r.input, r.frequency, r.peak_limit_usage, r.peak_limit
        );
        assert!(r.is_linear(), "{r:?}");
        // The lateral prior's plan ends near the stroke bound (its held tail after Nc), at any
        // amplitude: there only "no constraint at its bound" is asserted.
        let lateral = matches!(r.input, Axis::Sway | Axis::Roll);
        assert!(lateral || r.peak_limit_usage < 0.8, "{r:?}");
    }
    assert_eq!(report.points.len(), 12 * 2);
    for p in &report.points {
        assert!(p.gain.is_finite() && p.gain > 0.0, "{p:?}");
    }
}

/// Mismatches are typed errors: an axis or an MPC of another channel, merging reports of one
/// channel twice, of different sample times or of none; a bad new amplitude names its field.
#[test]
fn channel_mismatches_are_errors() {
    let cfg = SixDofConfig::default().validate().unwrap();
    let settings = OmctSettings {
        frequencies: vec![1.0],
        ..OmctSettings::default()
    };
    let lateral = Omct::new(cfg.channel(Channel::Lateral), settings.clone()).unwrap();
    let field = |e: TuningError| match e {
        TuningError::InvalidOmctSetting { field, .. } => field,
        other => panic!("{other:?}"),
    };
    assert_eq!(field(lateral.input(Axis::Surge, 1.0).unwrap_err()), "axis");
    assert_eq!(
        field(
            lateral
                .measure_mpc(cfg.channel(Channel::Yaw), || {})
                .unwrap_err()
        ),
        "channel"
    );
    let w = WashoutConfig::default().validate().unwrap();
    let one = lateral.measure_washout(&w, || {}).unwrap();
    assert_eq!(
        field(OmctReport::merge(vec![one.clone(), one.clone()]).unwrap_err()),
        "channels"
    );
    assert_eq!(field(OmctReport::merge(vec![]).unwrap_err()), "channels");
    let mut other_dt = one.clone();
    other_dt.dt = 0.02;
    assert_eq!(
        field(OmctReport::merge(vec![one.clone(), other_dt]).unwrap_err()),
        "dt"
    );
    for (name, s) in [
        (
            "sway_amplitude",
            OmctSettings {
                sway_amplitude: 0.0,
                ..settings.clone()
            },
        ),
        (
            "roll_amplitude",
            OmctSettings {
                roll_amplitude: f64::NAN,
                ..settings.clone()
            },
        ),
        (
            "heave_amplitude",
            OmctSettings {
                heave_amplitude: -1.0,
                ..settings.clone()
            },
        ),
        (
            "yaw_amplitude",
            OmctSettings {
                yaw_amplitude: f64::INFINITY,
                ..settings.clone()
            },
        ),
    ] {
        assert_eq!(
            field(Omct::new(cfg.channel(Channel::Lateral), s).unwrap_err()),
            name
        );
    }
    // The washout of a longitudinal configuration measured on the lateral channel takes the
    // lateral channel (as sixdof::washout does): the same responses as a lateral one.
    let lat = WashoutConfig {
        channel: Channel::Lateral,
        ..WashoutConfig::default()
    }
    .validate()
    .unwrap();
    assert_eq!(lateral.measure_washout(&lat, || {}).unwrap(), one);
}

/// With `limits = "legs"` the OMCT runs the whole platform (the coupled QP): on one axis at an
/// amplitude where no leg row binds, the coupled MPC's responses are those of the same channel
/// MPC alone in its own closed loop (a second, independent computation: four small QPs
/// against one stacked one) to 1e-6, on every axis; no leg leaves its stroke; and the library
/// function takes the whole-platform path for a legs configuration.
#[test]
fn legs_mode_omct_runs_the_coupled_qp_and_matches_the_channel_qps_where_no_leg_binds() {
    let legs = SixDofConfig::from_toml_str("limits = \"legs\"\n")
        .unwrap()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    let settings = OmctSettings {
        frequencies: vec![1.0, 10.0],
        surge_amplitude: 0.05,
        sway_amplitude: 0.05,
        heave_amplitude: 0.03,
        ..OmctSettings::default()
    };
    for c in Channel::ALL {
        let o = Omct::new(legs.channel(c), settings.clone()).unwrap();
        let coupled = o.measure_six_dof_mpc(&legs, || {}).unwrap();
        let alone = o.measure_mpc(legs.channel(c), || {}).unwrap();
        assert!(coupled.runs.iter().all(|r| r.leg_violations == 0), "{c}");
        assert_eq!(coupled.points.len(), alone.points.len());
        for (p, q) in coupled.points.iter().zip(&alone.points) {
            assert_eq!((p.test, p.frequency), (q.test, q.frequency));
            let d = (p.response() - q.response()).norm();
            assert!(
                d <= 1e-6 * q.gain.max(1e-3),
                "{c} {:?} at {}: {} vs {}",
                p.test,
                p.frequency,
                p.gain,
                q.gain
            );
        }
    }
    let lib =
        mca_tuning::omct::omct_six_dof_mpc(&legs, &[Channel::Vertical], settings.clone()).unwrap();
    let direct = Omct::new(legs.channel(Channel::Vertical), settings)
        .unwrap()
        .measure_six_dof_mpc(&legs, || {})
        .unwrap();
    assert_eq!(lib.points, direct.points);
    assert!(lib.algorithm.starts_with("mpc6"), "{}", lib.algorithm);
}
