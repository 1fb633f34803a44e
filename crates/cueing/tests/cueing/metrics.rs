use mca_cueing::config::Limits;
use mca_cueing::metrics::*;
use mca_cueing::trajectory::Trajectory;

#[test]
fn rmse_and_pearson_known_values() {
    assert!((rmse(&[1.0, -1.0], &[0.0, 0.0]) - 1.0).abs() < 1e-15);
    assert!((rmse(&[3.0, 0.0, 0.0, 0.0], &[0.0; 4]) - 1.5).abs() < 1e-15);
    let a = [1.0, 2.0, 3.0, 4.0];
    let b = [4.0, 3.0, 2.0, 1.0];
    assert!((pearson(&a, &b).unwrap() + 1.0).abs() < 1e-12);
    // Independent two-pass computation on a less trivial pair.
    let x = [0.3, -1.2, 2.5, 0.7, 1.1];
    let y = [0.1, -0.7, 1.9, 1.5, 0.2];
    let n = 5.0;
    let mx: f64 = x.iter().sum::<f64>() / n;
    let my: f64 = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>() / n - mx * my;
    let sx = (x.iter().map(|a| a * a).sum::<f64>() / n - mx * mx).sqrt();
    let sy = (y.iter().map(|a| a * a).sum::<f64>() / n - my * my).sqrt();
    assert!((pearson(&x, &y).unwrap() - sxy / (sx * sy)).abs() < 1e-12);
}

#[test]
fn timing_stats_nearest_rank() {
    let s: Vec<f64> = (1..=200).map(f64::from).collect();
    let t = TimingStats::from_samples(&s);
    assert_eq!(t.median, 100.5);
    assert_eq!(t.p99, 198.0);
    assert_eq!(t.max, 200.0);
    assert_eq!(TimingStats::from_samples(&[]), TimingStats::default());
}

#[test]
fn violations_and_threshold_time_are_counted() {
    let mut tr = Trajectory::with_capacity("test", 0.01, 4);
    for k in 0..4 {
        let x = if k == 2 { 0.2 } else { 0.0 };
        let err = if k >= 1 { 0.1 } else { 0.0 };
        tr.push_row(
            k as f64 * 0.01,
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, err],
            [x, 0.0, 0.0],
        );
        tr.step_us.push(1.0);
        tr.iterations.push(0);
        tr.infeasible.push(k == 3);
    }
    let m = Metrics::compute(&tr, &Limits::default());
    assert_eq!(m.workspace_violations, 1);
    assert!((m.time_above_w_threshold - 0.03).abs() < 1e-12);
    assert_eq!(m.infeasible_steps, 1);
    assert!((m.usage_x - 0.2 / 0.15).abs() < 1e-12);
    assert!(m.to_json().contains("rmse_w_hat"));
    // The perceptual ω̂ error: 0.1 > 3.6 °/s on 3 of 4 samples, by an independent formula.
    let p = SUBTHRESHOLD_WEIGHT * PITCH_RATE_THRESHOLD + (0.1 - PITCH_RATE_THRESHOLD);
    assert!((m.perceptual_w_hat - (3.0 * p * p / 4.0).sqrt()).abs() < 1e-15);
    assert_eq!(m.perceptual_f_hat, 0.0);
}

#[test]
fn perceptual_error_is_continuous_odd_and_weighted() {
    let (tau, beta) = (0.17, SUBTHRESHOLD_WEIGHT);
    for e in [0.0, 0.01, 0.1, 0.17, 0.2, 1.0, 5.0] {
        assert_eq!(
            perceptual_error(-e, tau, beta),
            -perceptual_error(e, tau, beta)
        );
    }
    // Continuous at the threshold, slope β below and 1 above it.
    let at = perceptual_error(tau, tau, beta);
    assert!((perceptual_error(tau + 1e-9, tau, beta) - at).abs() < 2e-9);
    assert!((perceptual_error(0.1, tau, beta) - beta * 0.1).abs() < 1e-15);
    assert!((perceptual_error(1.17, tau, beta) - (at + 1.0)).abs() < 1e-12);
    // β = 1 is the plain error, so the perceptual RMS is the RMSE.
    let (a, b) = ([0.3, -0.05, 0.9, 0.0], [0.0, 0.1, -0.2, 0.01]);
    assert!((perceptual_rms(&a, &b, tau, 1.0) - rmse(&a, &b)).abs() < 1e-15);
    assert!(perceptual_rms(&a, &b, tau, beta) < rmse(&a, &b));
}
