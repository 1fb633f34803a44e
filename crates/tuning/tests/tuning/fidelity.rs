//! Controller tuning (issue 12, point 4): the optimisers find a known optimum of the fidelity
//! objective on a small case, and the tuned configuration round-trips through TOML.
//!
//! The case: one parameter, the MPC's pitch-rate input weight `w_pitch` on a log scale, over two
//! short training windows of the built-in drive at small horizons. The "known optimum" is an
//! independent brute-force grid search of the same objective (41 log-spaced values); the GA
//! and the BOA, with a small budget, must end within one grid step of it and no worse than the
//! grid's best value (up to the grid's resolution).

use mca_cueing::CueingConfig;
use mca_cueing::{Channel, Recording};
use mca_metaheuristics::{Boa, Ga, Problem, Runner};
use mca_tuning::fidelity::{Candidate, FidelityProblem, FidelitySettings, Param};

/// The built-in 35 s drive's longitudinal channel.
fn builtin_longitudinal() -> mca_cueing::ChannelDrive {
    Recording::builtin(0.01)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
}

/// The paper's MPC at small horizons (`Np` 80, `Nc` 3): cheap to score.
fn small_mpc() -> Candidate {
    Candidate::Mpc(CueingConfig {
        np: 80,
        nc: 3,
        ..CueingConfig::paper()
    })
}

fn problem() -> FidelityProblem {
    let builtin = builtin_longitudinal();
    // Two windows: the launch and the braking half of the drive (both start at rest is not
    // needed: the closed loop starts the platform at rest).
    let a = builtin.truncated(900).unwrap();
    let base = small_mpc();
    FidelityProblem::new(
        base,
        vec![Param::log("weights.rotation_rate", 1e-1, 1e4)],
        vec![a, builtin.truncated(1800).unwrap()],
        FidelitySettings::default(),
    )
    .unwrap()
}

fn fitness(p: &FidelityProblem, x: f64) -> f64 {
    let s = p.score(&[x]).unwrap();
    if s.accepted() {
        s.fitness()
    } else {
        f64::INFINITY
    }
}

#[test]
fn optimisers_find_the_grid_optimum() {
    let p = problem();
    let (lo, hi) = (Problem::bounds(&p).0[0], Problem::bounds(&p).1[0]);
    let n = 41;
    let step = (hi - lo) / (n - 1) as f64;
    let grid: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let x = lo + step * i as f64;
            (x, fitness(&p, x))
        })
        .collect();
    let (x_best, f_best) = grid
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(f_best.is_finite(), "no accepted grid point");
    // The objective is not flat: the grid's best is clearly better than its worst accepted.
    let f_worst = grid
        .iter()
        .map(|g| g.1)
        .filter(|f| f.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        f_worst > 1.05 * f_best,
        "flat objective: {f_best} .. {f_worst}"
    );
    let ga = Runner::new(&p)
        .max_iterations(12)
        .seed(3)
        .run(Ga::new(10))
        .unwrap();
    let boa = Runner::new(&p)
        .max_iterations(12)
        .seed(3)
        .run(Boa::paper(10))
        .unwrap();
    for (name, r) in [("GA", &ga), ("BOA", &boa)] {
        let x = r.best_point[0];
        assert!(
            (x - x_best).abs() <= 1.5 * step,
            "{name}: best log10(w_pitch) = {x}, grid optimum {x_best}"
        );
        assert!(
            r.best_fitness <= f_best * (1.0 + 1e-3),
            "{name}: {} vs grid {f_best}",
            r.best_fitness
        );
    }
}

#[test]
fn tuned_configuration_round_trips_through_toml() {
    let p = problem();
    let c = p.candidate(&[1.234]).unwrap();
    let Candidate::Mpc(cfg) = &c else {
        unreachable!()
    };
    let text = c.to_toml_string();
    let back = CueingConfig::from_toml_str(&text).unwrap();
    assert_eq!(&back, cfg);
    assert!((back.weights.rotation_rate - 10f64.powf(1.234)).abs() < 1e-9);
    // And the file simulates as is.
    back.validate().unwrap();
}

/// The perceptual error measure: every drive's normalised errors are the candidate's perceptual
/// RMS over the default washout's, recomputed here from the two closed loops' metrics; the
/// objective then differs from the RMSE one (the drives' errors are partly below threshold).
#[test]
fn perceptual_measure_normalises_by_the_washouts_perceptual_errors() {
    use mca_cueing::WashoutConfig;
    use mca_tuning::fidelity::ErrorMeasure;
    let builtin = builtin_longitudinal();
    let drives = vec![
        builtin.truncated(900).unwrap(),
        builtin.truncated(1800).unwrap(),
    ];
    let base = small_mpc();
    let params = vec![Param::log("weights.rotation_rate", 1e-1, 1e4)];
    let make = |error| {
        FidelityProblem::new(
            base.clone(),
            params.clone(),
            drives.clone(),
            FidelitySettings {
                error,
                ..FidelitySettings::default()
            },
        )
        .unwrap()
    };
    let (plain, perceptual) = (make(ErrorMeasure::Rmse), make(ErrorMeasure::Perceptual));
    let x = 1.5;
    let (sp, sq) = (plain.score(&[x]).unwrap(), perceptual.score(&[x]).unwrap());
    assert!(sp.accepted() && sq.accepted());
    let washout = Candidate::washout(WashoutConfig::default());
    for (d, (a, b)) in drives.iter().zip(sp.drives.iter().zip(&sq.drives)) {
        let w = washout.run(d).unwrap();
        let m = &b.metrics;
        assert!((b.n_f - m.perceptual_f_hat / w.perceptual_f_hat).abs() < 1e-12);
        assert!((b.n_w - m.perceptual_w_hat / w.perceptual_w_hat).abs() < 1e-12);
        assert!((a.n_f - m.rmse_f_hat / w.rmse_f_hat).abs() < 1e-12);
        // Below-threshold errors count less: the perceptual RMS is below the RMSE.
        assert!(m.perceptual_f_hat < m.rmse_f_hat && m.perceptual_w_hat < m.rmse_w_hat);
    }
    assert!((sp.fitness() - sq.fitness()).abs() > 1e-6);
}

/// The implausible samples of each drive are the candidate's plausibility guard's count, named
/// by drive with the drive's length: a clean drive counts 0, a spike is counted.
#[test]
fn implausible_samples_are_counted_per_drive() {
    let clean = Recording::builtin(0.01)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(100)
        .unwrap();
    let spiky = Recording::from_csv_str(
        "t,a_x,w_pitch\n0,0,0\n0.01,500,0\n0.02,0,0\n0.03,0,0\n",
        0.01,
        "spiky",
    )
    .and_then(|r| r.channel(Channel::Longitudinal))
    .unwrap();
    let base = Candidate::Mpc(CueingConfig::default());
    let counts = base.implausible_samples(&[clean.clone(), spiky.clone()]);
    assert_eq!(counts[0], (clean.name().to_string(), 0, 100));
    assert_eq!(counts[1].0, "spiky");
    assert_eq!(counts[1].2, spiky.len());
    assert_eq!(counts[1].1, base.plausible().implausible_samples(&spiky));
    assert!(counts[1].1 > 0, "a 500 m/s² step is implausible");
}

/// The three single objectives, recomputed from the per-drive results by hand: `Sum` is the
/// mean ratios summed, `Worst` the largest drive term `s(d)`, `WorstMean` the mean of the largest
/// and the average `s(d)`; the default washout itself scores exactly 1 under both minimax forms.
#[test]
fn the_single_objectives_follow_their_formulas() {
    use mca_cueing::WashoutConfig;
    use mca_tuning::fidelity::Objective;
    let builtin = builtin_longitudinal();
    let drives = vec![
        builtin.truncated(900).unwrap(),
        builtin.truncated(1800).unwrap(),
        builtin.clone(),
    ];
    let mpc = small_mpc();
    let make = |base: &Candidate, params: Vec<Param>, objective| {
        FidelityProblem::new(
            base.clone(),
            params,
            drives.clone(),
            FidelitySettings {
                objective,
                ..FidelitySettings::default()
            },
        )
        .unwrap()
    };
    let w_pitch = || vec![Param::log("weights.rotation_rate", 1e-1, 1e4)];
    let washout = Candidate::washout(WashoutConfig::default());
    let cc = |d: &mca_cueing::ChannelDrive| {
        let m = washout.run(d).unwrap();
        (m.cc_f_hat.unwrap(), m.cc_w_hat.unwrap())
    };
    let lambda = FidelitySettings::default().lambda_above;
    let x = [1.5];
    let s = make(&mpc, w_pitch(), Objective::Sum).score(&x).unwrap();
    assert!(s.accepted());
    let terms: Vec<f64> = s
        .drives
        .iter()
        .zip(&drives)
        .map(|(r, d)| {
            let (cf, cw) = cc(d);
            let gap = |c: Option<f64>, b: f64| 1.0 + (b - c.unwrap()).max(0.0);
            (r.n_f)
                .max(r.n_w + lambda * r.above)
                .max(gap(r.metrics.cc_f_hat, cf))
                .max(gap(r.metrics.cc_w_hat, cw))
        })
        .collect();
    let n = drives.len() as f64;
    let sum = s
        .drives
        .iter()
        .map(|r| r.n_f + r.n_w + lambda * r.above)
        .sum::<f64>()
        / n;
    let worst = terms.iter().cloned().fold(0.0, f64::max);
    let mean = terms.iter().sum::<f64>() / n;
    assert!(
        (s.fitness() - sum).abs() < 1e-12,
        "{} vs {sum}",
        s.fitness()
    );
    let w = make(&mpc, w_pitch(), Objective::Worst).score(&x).unwrap();
    assert!(
        (w.fitness() - worst).abs() < 1e-12,
        "{} vs {worst}",
        w.fitness()
    );
    let wm = make(&mpc, w_pitch(), Objective::WorstMean)
        .score(&x)
        .unwrap();
    let want = 0.5 * (worst + mean);
    assert!(
        (wm.fitness() - want).abs() < 1e-12,
        "{} vs {want}",
        wm.fitness()
    );
    // The drives differ, so the mean term is not the worst one: the forms tell apart.
    assert!(mean < worst - 1e-6, "{mean} {worst}");
    // The default washout, normalised by itself: every drive term is 1.
    let zeta = WashoutConfig::default().tilt.zeta;
    for objective in [Objective::Worst, Objective::WorstMean] {
        let p = make(
            &washout,
            vec![Param::linear("tilt.zeta", 1.0, 2.0)],
            objective,
        );
        let j = p.score(&[zeta]).unwrap().fitness();
        assert!((j - 1.0).abs() < 1e-12, "{objective:?}: {j}");
    }
}

/// An MPC candidate of a 6-DoF channel is normalised by the washout on that channel's own
/// platform — the certified box — exactly as `mca compare --channels all` runs it
/// (`sixdof::washout` over the whole recording), not by the washout on Table I's limits: on
/// the built-in drive the two differ (the box's washout needs its envelope), and the
/// normaliser is the 6-DoF run's to 1e-12.
#[test]
fn a_six_dof_channel_is_normalised_by_the_washout_in_its_box() {
    use mca_cueing::WashoutConfig;
    use mca_cueing::sixdof::{self, SixDofConfig};
    let recording = Recording::builtin(0.01).unwrap();
    let six = SixDofConfig::default();
    let cfg = six.validate().unwrap();
    let run = sixdof::run(
        &mut sixdof::washout(&cfg, &WashoutConfig::default()).unwrap(),
        &recording,
        &cfg,
    )
    .unwrap();
    let bar = run.metrics(Channel::Longitudinal);
    let long = six.get(Channel::Longitudinal).clone();
    let p = FidelityProblem::new(
        Candidate::Mpc(long),
        vec![Param::log("weights.rotation_rate", 1e-2, 1e6)],
        vec![recording.channel(Channel::Longitudinal).unwrap()],
        FidelitySettings::default(),
    )
    .unwrap();
    let (bf, bw) = p.baseline()[0];
    assert!(
        (bf - bar.rmse_f_hat).abs() < 1e-12,
        "{bf} vs {}",
        bar.rmse_f_hat
    );
    assert!(
        (bw - bar.rmse_w_hat).abs() < 1e-12,
        "{bw} vs {}",
        bar.rmse_w_hat
    );
    // Table I's washout (the longitudinal-only platform) is another one here.
    let table_i = Candidate::washout(WashoutConfig::default())
        .run(&recording.channel(Channel::Longitudinal).unwrap())
        .unwrap();
    assert!(bar.envelope_steps > 0 && table_i.envelope_steps == 0);
    assert!(
        (table_i.rmse_f_hat - bf).abs() > 1e-3,
        "{} {bf}",
        table_i.rmse_f_hat
    );
}

/// The default 6-DoF configuration's longitudinal channel of the default washout over
/// `recording`, as `mca compare --channels all` runs it (`sixdof::washout`).
fn six_dof_washout(recording: &Recording) -> mca_cueing::metrics::Metrics {
    use mca_cueing::WashoutConfig;
    use mca_cueing::sixdof::{self, SixDofConfig};
    let cfg = SixDofConfig::default().validate().unwrap();
    let mut washout = sixdof::washout(&cfg, &WashoutConfig::default()).unwrap();
    let run = sixdof::run(&mut washout, recording, &cfg).unwrap();
    run.metrics(Channel::Longitudinal).clone()
}

/// `a` and `b` agree to 1e-12 in every error, correlation, threshold time and safety count.
fn same_metrics(a: &mca_cueing::metrics::Metrics, b: &mca_cueing::metrics::Metrics) {
    let reals = |m: &mca_cueing::metrics::Metrics| {
        [
            m.rmse_f_hat,
            m.rmse_w_hat,
            m.perceptual_f_hat,
            m.perceptual_w_hat,
            m.cc_f_hat.unwrap_or(f64::NAN),
            m.cc_w_hat.unwrap_or(f64::NAN),
            m.time_above_w_threshold,
            m.peak_x,
            m.peak_theta,
        ]
    };
    for (x, y) in reals(a).into_iter().zip(reals(b)) {
        assert!((x - y).abs() < 1e-12, "{x} vs {y}");
    }
    let counts = |m: &mca_cueing::metrics::Metrics| {
        (
            m.samples,
            m.envelope_steps,
            m.workspace_violations,
            m.infeasible_steps,
        )
    };
    assert_eq!(counts(a), counts(b));
}

/// The washout base of `mca tune --tune washout --channel longitudinal` runs in the 6-DoF
/// longitudinal channel's box, as `mca compare --channels all` runs the washout it is judged
/// as: scored by the tuning on the first 4 s of the built-in drive, its metrics are the 6-DoF
/// run's; over the whole drive too, where the box's washout needs its safety envelope (so the
/// tuning rejects it, naming the envelope) and Table I's does not.
#[test]
fn a_six_dof_washout_candidate_runs_in_its_box() {
    use mca_cueing::WashoutConfig;
    use mca_tuning::fidelity_setup::base_on_channel;
    let default = WashoutConfig::default();
    let base = base_on_channel(Candidate::washout(default), Some(Channel::Longitudinal)).unwrap();
    let params = || vec![Param::linear("tilt.zeta", 1.0, 2.0)];
    let problem = |d: mca_cueing::ChannelDrive| {
        FidelityProblem::new(base.clone(), params(), vec![d], FidelitySettings::default()).unwrap()
    };
    let full = Recording::builtin(0.01).unwrap();
    let short = full.truncated(400).unwrap();
    let s = problem(short.channel(Channel::Longitudinal).unwrap())
        .score(&[default.tilt.zeta])
        .unwrap();
    assert!(s.accepted(), "{:?}", s.rejected);
    same_metrics(&s.drives[0].metrics, &six_dof_washout(&short));
    // The whole drive: the box's envelope acts, Table I's platform needs none.
    let whole = full.channel(Channel::Longitudinal).unwrap();
    let in_box = base.run(&whole).unwrap();
    same_metrics(&in_box, &six_dof_washout(&full));
    let table_i = Candidate::washout(default).run(&whole).unwrap();
    assert!(in_box.envelope_steps > 0 && table_i.envelope_steps == 0);
    assert!((in_box.rmse_f_hat - table_i.rmse_f_hat).abs() > 1e-3);
    let s = problem(whole).score(&[default.tilt.zeta]).unwrap();
    let why = s.rejected.unwrap_or_default();
    assert!(why.contains("safety-envelope"), "{why}");
}

/// Without `--channel` (the longitudinal-only `mca tune --tune washout`) the washout base stays
/// on its channel's preset platform, Table I's limits: its runs are those of the washout in
/// `PlatformConfig::preset(Longitudinal)`'s closed loop, and it is normalised by itself there.
#[test]
fn a_longitudinal_only_washout_candidate_runs_on_table_i() {
    use mca_cueing::WashoutConfig;
    use mca_cueing::config::PlatformConfig;
    use mca_cueing::runner::simulate_washout;
    use mca_tuning::fidelity_setup::base_on_channel;
    let default = WashoutConfig::default();
    let base = base_on_channel(Candidate::washout(default), None).unwrap();
    assert_eq!(base, Candidate::washout(default));
    let preset = PlatformConfig {
        scaling: default.scaling,
        plausible: default.plausible,
        ..PlatformConfig::preset(Channel::Longitudinal)
    }
    .validate()
    .unwrap();
    let whole = builtin_longitudinal();
    let want = simulate_washout(&preset, &default.validate().unwrap(), &whole)
        .unwrap()
        .metrics;
    same_metrics(&base.run(&whole).unwrap(), &want);
    assert_eq!(want.envelope_steps, 0);
    let p = FidelityProblem::new(
        base,
        vec![Param::linear("tilt.zeta", 1.0, 2.0)],
        vec![whole],
        FidelitySettings::default(),
    )
    .unwrap();
    let s = p.score(&[default.tilt.zeta]).unwrap();
    assert!(s.accepted() && (s.e_f - 1.0).abs() < 1e-12, "{s:?}");
    same_metrics(&s.drives[0].metrics, &want);
}

/// The washout points of an MPC tuning on the 6-DoF longitudinal channel run where its
/// normaliser runs the washout, on the MPC's platform (the box): on drives where the box's
/// washout needs no envelope its errors are the normaliser's (ratios 1: `e_f = 1`, `e_ω = 1 +
/// λ·above`) and its score — threshold term and `J` — is that of the washout candidate on the
/// MPC's platform; on the whole built-in drive it needs the envelope as the 6-DoF run does, so
/// it is rejected there (Table I's washout is not), and NSGA-II's reference point stays finite.
#[test]
fn an_mpc_tunings_washout_points_run_on_its_platform() {
    use mca_cueing::WashoutConfig;
    use mca_tuning::fidelity_runs::{Baselines, score_candidate};
    use mca_tuning::fidelity_setup::{base_on_channel, default_mpc};
    let long = Some(Channel::Longitudinal);
    let mpc = base_on_channel(Candidate::Mpc(default_mpc(long)), long).unwrap();
    let Candidate::Mpc(cfg) = &mpc else {
        unreachable!()
    };
    let whole = builtin_longitudinal();
    let drives = vec![whole.truncated(300).unwrap(), whole.truncated(400).unwrap()];
    let s = FidelitySettings::default();
    let p = FidelityProblem::new(
        mpc.clone(),
        vec![Param::log("weights.rotation_rate", 1e-2, 1e6)],
        drives.clone(),
        s,
    )
    .unwrap();
    let b = Baselines::score(&mpc, None, &drives, s).unwrap();
    let d = &b.default_washout;
    assert!(d.accepted(), "{:?}", d.rejected);
    assert!((d.e_f - 1.0).abs() < 1e-12, "{}", d.e_f);
    for (r, &(bf, bw)) in d.drives.iter().zip(p.baseline()) {
        assert!((r.metrics.rmse_f_hat - bf).abs() < 1e-12);
        assert!((r.metrics.rmse_w_hat - bw).abs() < 1e-12);
        assert!((r.n_f - 1.0).abs() < 1e-12 && (r.n_w - 1.0).abs() < 1e-12);
    }
    let above = d.drives.iter().map(|r| r.above).sum::<f64>() / drives.len() as f64;
    let threshold = s.lambda_above * above;
    assert!((d.e_w - 1.0 - threshold).abs() < 1e-12, "{}", d.e_w);
    let on_mpc = Candidate::Washout {
        washout: WashoutConfig::default(),
        platform: Some(cfg.platform()),
    };
    let want = score_candidate(&on_mpc, &drives, s).unwrap();
    assert!((d.j - want.j).abs() < 1e-12 && (d.e_w - want.e_w).abs() < 1e-12);
    assert_eq!(b.reference(), [2.0, 2.0 * d.e_w.max(1.0)]);
    // The whole drive: the box's washout needs its envelope, as in the 6-DoF run.
    let full = Recording::builtin(0.01).unwrap();
    let steps = six_dof_washout(&full).envelope_steps;
    let b = Baselines::score(&mpc, None, std::slice::from_ref(&whole), s).unwrap();
    let why = b.default_washout.rejected.clone().unwrap_or_default();
    assert!(
        why.starts_with(&format!("{steps} safety-envelope interventions")),
        "{why}"
    );
    let table_i = score_candidate(&Candidate::washout(WashoutConfig::default()), &[whole], s);
    assert!(table_i.unwrap().accepted());
    assert!(b.reference().iter().all(|v| v.is_finite()));
}
