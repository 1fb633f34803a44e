//! The OMCT (`mca_cueing::omct`) against independent computations:
//!
//! * the classical washout, linear below its limits, against its own transfer functions
//!   (`WashoutConfig::velocity_filter`, `tilt_filter`, `rotation_filter`) evaluated at `jω`,
//!   times the zero-order hold's half-sample delay `e^{−jωdt/2}` — within 1 % in gain and 1° in
//!   phase at all twelve OMCT frequencies (issue 15), and a check that the hold's delay is
//!   significant there (without it the check fails);
//! * a pure-gain system: the direct tests measure exactly the gain times the hold
//!   (`K·e^{−jωdt/2}·sinc(ωdt/2)`), the sensed tests exactly the gain, phase 0;
//! * the limit-activity report: no activity at the default amplitudes, activity and distortion
//!   once the amplitude reaches a limit (washout tilt-rate limiter and clip, MPC constraints);
//! * determinism over thread counts, and typed errors for bad settings.

use mca_cueing::omct::{
    Axis, Omct, OmctProbe, OmctReport, OmctSettings, OmctTest, hold_factor, omct_frequencies,
    omct_mpc, omct_washout,
};
use mca_cueing::washout::{WashoutConfig, WashoutParams};
use mca_cueing::{
    CueingAlgorithm, CueingConfig, CueingError, PlatformCommand, ReferenceMode, ValidatedConfig,
    VehicleSample,
};
use mca_vestibular::c64;

const G: f64 = 9.81;

/// The washout's analytic response of a direct or cross-coupling test, continuous time:
/// `s_t·(jω·V + g·L)`, `s_r·jω·R`, `g·s_t·L`, `s_r·jω·R` for surge, pitch, surge-to-pitch,
/// pitch-to-surge (`V = HP_t/s`, `L = LP/g`, `R = HP_r/s`), without the hold.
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
    match test {
        OmctTest::Surge | OmctTest::SensedSurge => (jw * v + l * G) * st,
        OmctTest::Pitch | OmctTest::SensedPitch => jw * r * sr,
        OmctTest::SurgeToPitch | OmctTest::SensedSurgeToPitch => l * (G * st),
        OmctTest::PitchToSurge | OmctTest::SensedPitchToSurge => jw * r * sr,
        _ => unreachable!("longitudinal tests only"),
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
    for test in OmctTest::LONGITUDINAL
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

/// Issue 15: the washout's measured OMCT equals its analytic frequency response within 1 % in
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
    fn step(&mut self, s: &VehicleSample) -> Result<PlatformCommand, CueingError> {
        Ok(PlatformCommand {
            a_x: self.k_t * s.specific_force(),
            w_pitch: self.k_r * s.w_pitch,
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
        Err(CueingError::InvalidOmctSetting { field, .. }) => field,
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
                limits: mca_cueing::washout::InputLimits {
                    f_max: -1.0,
                    w_max: 1.0,
                },
                ..WashoutConfig::default()
            }
            .validate()
            .map(|_: WashoutParams| unreachable!())
            .unwrap_err())
        })
        .unwrap_err();
    assert!(e.to_string().contains("limits.f_max"), "{e}");
}
