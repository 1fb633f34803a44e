//! The 6-DoF bench and the timed 6-DoF runs (`mca_cueing::sixdof_bench`): a bench row's safety
//! counts are those of an independent run of the same controller over the same drive (the
//! warm-up and the reset leave no trace), its timing is ordered and covers every channel, its
//! pass follows the drive's length; and the configuration helpers the commands build on
//! (`SixDofConfig::set_horizons`, `SixDofConfig::above_default_box`).

use mca_cueing::channel::Channel;
use mca_cueing::sixdof::{self, MIDSIZE_BOX, SixDofConfig};
use mca_cueing::sixdof_bench::{self, BenchPass, BenchPhase, BenchProgress};
use mca_cueing::{CueingError, MotionScenario};

const DT: f64 = 0.01;
const N: usize = 300;

/// A 6-DoF drive of smooth surge, sway and yaw with implausible spikes (clipped by the
/// plausibility guard) on the lateral and yaw channels: rows 50 and 120 (a_y) and 80 (w_yaw).
fn spiky() -> MotionScenario {
    let t: Vec<f64> = (0..N).map(|k| k as f64 * DT).collect();
    let a_x: Vec<f64> = t.iter().map(|&t| 2.0 * (0.8 * t).sin()).collect();
    let mut a_y: Vec<f64> = t.iter().map(|&t| 1.5 * (1.1 * t).sin()).collect();
    let mut w_yaw: Vec<f64> = t.iter().map(|&t| 0.1 * (0.5 * t).sin()).collect();
    a_y[50] = 300.0;
    a_y[120] = -250.0;
    w_yaw[80] = 25.0;
    MotionScenario::from_columns(
        "spiky",
        DT,
        0.0,
        [a_x, a_y, vec![0.0; N]],
        [vec![0.0; N], vec![0.0; N], w_yaw],
        [None, None, None],
    )
    .unwrap()
}

fn cfg() -> sixdof::ValidatedSixDof {
    SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap()
}

/// Records the passes and counts the steps it is told about.
#[derive(Default)]
struct Log {
    passes: Vec<(BenchPhase, usize)>,
    steps: Vec<usize>,
}

impl BenchProgress for Log {
    fn pass(&mut self, phase: BenchPhase, steps: usize) {
        self.passes.push((phase, steps));
        self.steps.push(0);
    }
    fn step(&mut self) {
        *self.steps.last_mut().unwrap() += 1;
    }
}

#[test]
fn bench_counts_equal_an_independent_run() {
    let (cfg, drive) = (cfg(), spiky());
    let pass = BenchPass::over(None, 200, &drive).unwrap();
    let mut log = Log::default();
    let row = sixdof_bench::bench_mpc(&cfg, &drive, pass, &mut log).unwrap();
    let run = sixdof::simulate(&cfg, &drive).unwrap();
    let sum = |f: fn(&mca_cueing::Metrics) -> usize| -> usize {
        Channel::ALL.iter().map(|&c| f(run.metrics(c))).sum()
    };
    let counts = (
        row.infeasible_steps,
        row.envelope_steps,
        row.implausible_samples,
        row.leg_violations,
        row.cartesian_violations,
    );
    let independent = (
        sum(|m| m.infeasible_steps),
        sum(|m| m.envelope_steps),
        sum(|m| m.implausible_samples),
        run.leg_violations,
        run.cartesian_violations,
    );
    assert_eq!(counts, independent);
    // The three spikes are each flagged once, on their own channel.
    assert_eq!(row.implausible_samples, 3);
    assert_eq!(
        (row.np, row.nc, row.steps, row.warmup, row.scenario.as_str()),
        (60, 3, N, 200, "spiky")
    );
    assert_eq!(
        log.passes,
        [(BenchPhase::Warmup, 200), (BenchPhase::Timed, N)]
    );
    assert_eq!(log.steps, [200, N]);
}

#[test]
fn bench_row_timing_is_ordered_and_names_every_channel() {
    let (cfg, drive) = (cfg(), spiky());
    let pass = BenchPass::over(Some(120), 30, &drive).unwrap();
    let row = sixdof_bench::bench_mpc(&cfg, &drive, pass, &mut ()).unwrap();
    let t = row.timing;
    assert!(0.0 < t.median_us && t.median_us <= t.p90_us, "{t:?}");
    assert!(t.p90_us <= t.p99_us && t.p99_us <= t.max_us, "{t:?}");
    let names: Vec<_> = row.channel_median_us.keys().copied().collect();
    let mut expected: Vec<_> = Channel::ALL.iter().map(|c| c.name()).collect();
    expected.sort_unstable();
    assert_eq!(names, expected);
    // A channel's step is part of the whole step, and they all run in it.
    let channels: f64 = row.channel_median_us.values().sum();
    assert!(channels <= t.max_us * 4.0, "{row:?}");
    assert!(row.setup_ms > 0.0);
    let l = cfg.channel(Channel::Longitudinal);
    assert_eq!(
        (row.solver, row.reference),
        (l.solver().as_str(), l.reference().as_str())
    );
    // The JSON line: flat timing, every field named.
    let v = serde_json::to_value(&row).unwrap();
    for k in ["median_us", "p90_us", "p99_us", "max_us", "steps", "warmup"] {
        assert!(v.get(k).is_some(), "{k} missing from {v}");
    }
    assert_eq!(v["steps"], 120);
}

#[test]
fn bench_pass_follows_the_drive() {
    let drive = spiky();
    assert_eq!(
        BenchPass::over(None, 10, &drive).unwrap(),
        BenchPass {
            steps: N,
            warmup: 10
        }
    );
    assert_eq!(BenchPass::over(Some(N), N + 5, &drive).unwrap().warmup, N);
    let e = BenchPass::over(Some(N + 1), 0, &drive).unwrap_err();
    assert!(
        matches!(&e, CueingError::BenchSteps { steps, samples, scenario }
            if (*steps, *samples, scenario.as_str()) == (N + 1, N, "spiky")),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .starts_with("--steps 301 exceeds the 300 samples of spiky")
    );
}

#[test]
fn timed_runs_are_the_runs() {
    let (cfg, drive) = (cfg(), spiky());
    let (mpc, setup_ms) = sixdof_bench::run_mpc(&cfg, &drive, &mut ()).unwrap();
    let plain = sixdof::simulate(&cfg, &drive).unwrap();
    assert!(setup_ms > 0.0);
    for c in Channel::ALL {
        assert_eq!(mpc.trajectory(c).x, plain.trajectory(c).x, "{c}");
    }
    let w = mca_cueing::WashoutConfig::default();
    let (wo, _) = sixdof_bench::run_washout(&cfg, &w, &drive).unwrap();
    let plain = sixdof::run(&mut sixdof::washout(&cfg, &w).unwrap(), &drive, &cfg).unwrap();
    for c in Channel::ALL {
        assert_eq!(wo.trajectory(c).x, plain.trajectory(c).x, "{c}");
    }
}

#[test]
fn set_horizons_sets_only_what_is_given() {
    let mut c = SixDofConfig::default();
    let nc: Vec<_> = Channel::ALL.iter().map(|&ch| c.get(ch).nc).collect();
    c.set_horizons(Some(77), None);
    for (i, ch) in Channel::ALL.into_iter().enumerate() {
        assert_eq!((c.get(ch).np, c.get(ch).nc), (77, nc[i]), "{ch}");
    }
    c.set_horizons(None, Some(4));
    assert!(
        Channel::ALL
            .iter()
            .all(|&ch| c.get(ch).np == 77 && c.get(ch).nc == 4)
    );
}

#[test]
fn above_default_box_names_each_limit_above_it() {
    let mut c = SixDofConfig::default();
    assert!(c.above_default_box().is_empty());
    c.get_mut(Channel::Lateral).limits.x_max = 0.5;
    c.get_mut(Channel::Yaw).limits.theta_max = 1.0;
    // The lateral channel's translation is the hexapod's y (index 1), the yaw's rotation ψ (5).
    assert_eq!(
        c.above_default_box(),
        [
            format!(
                "lateral.limits.x_max = 0.5 is above the default {}",
                MIDSIZE_BOX[1]
            ),
            format!(
                "yaw.limits.theta_max = 1 is above the default {}",
                MIDSIZE_BOX[5]
            ),
        ]
    );
}
