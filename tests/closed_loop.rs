//! The closed-loop outputs of the MPC-based MCA against an independent simulation of the plant.
//!
//! The runner simulates the ZOH-discretised MCA plant. Here the same applied commands are fed to
//! a hand-written continuous-time model — the platform integrators, the otolith as two cascaded
//! first-order lags with its lead, the canal as two cascaded first-order high-passes, realised
//! independently of `mca-vestibular`'s canonical form — integrated with classical RK4 at
//! `dt/20` under a zero-order hold. The outputs `y_k = C x_k + D u_k` at `t_k` must agree.

use mca::cueing::{Channel, Recording};
use mca::cueing::{
    ChannelDrive, ChannelSample, ClosedLoop, CueingAlgorithm, CueingConfig, MpcCueing, simulate,
};

const G: f64 = 9.81;

/// State: [x, v, θ, z1, z2, p1, p2] with
/// otolith: z1' = (f − z1)/τs, z2' = (z1 − z2)/τL, f̂ = K(z2 + τa z2');
/// canal:   w1 = ω − p1, p1' = w1/τa;  w2 = w1 − p2, p2' = w2/τ1;  ω̂ = w2.
struct Continuous {
    s: [f64; 7],
}

const K: f64 = 0.4;
const TAU_L: f64 = 5.3;
const TAU_S: f64 = 0.016;
const TAU_A_OTO: f64 = 13.2;
const TAU_1: f64 = 5.3;
const TAU_A_SCC: f64 = 30.0;

impl Continuous {
    fn deriv(s: &[f64; 7], u: [f64; 2]) -> [f64; 7] {
        let (a, w) = (u[0], u[1]);
        let f = a + G * s[2];
        let w1 = w - s[5];
        let w2 = w1 - s[6];
        [
            s[1],
            a,
            w,
            (f - s[3]) / TAU_S,
            (s[3] - s[4]) / TAU_L,
            w1 / TAU_A_SCC,
            w2 / TAU_1,
        ]
    }
    fn outputs(&self, u: [f64; 2]) -> [f64; 5] {
        let s = &self.s;
        let z2dot = (s[3] - s[4]) / TAU_L;
        let f_hat = K * (s[4] + TAU_A_OTO * z2dot);
        let w1 = u[1] - s[5];
        let w_hat = w1 - s[6];
        [f_hat, w_hat, s[0], s[1], s[2]]
    }
    fn advance(&mut self, u: [f64; 2], dt: f64, sub: usize) {
        let h = dt / sub as f64;
        for _ in 0..sub {
            let s = self.s;
            let k1 = Self::deriv(&s, u);
            let add = |a: &[f64; 7], b: &[f64; 7], c: f64| {
                let mut o = *a;
                for i in 0..7 {
                    o[i] += c * b[i];
                }
                o
            };
            let k2 = Self::deriv(&add(&s, &k1, 0.5 * h), u);
            let k3 = Self::deriv(&add(&s, &k2, 0.5 * h), u);
            let k4 = Self::deriv(&add(&s, &k3, h), u);
            for i in 0..7 {
                self.s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
}

fn compare(traj: &mca::cueing::Trajectory) -> [f64; 5] {
    let mut m = Continuous { s: [0.0; 7] };
    let mut worst = [0.0f64; 5];
    for k in 0..traj.len() {
        let u = [traj.a_x_cmd[k], traj.w_pitch_cmd[k]];
        let y = m.outputs(u);
        let ours = [
            traj.f_hat[k],
            traj.w_hat[k],
            traj.x[k],
            traj.v[k],
            traj.theta[k],
        ];
        for i in 0..5 {
            worst[i] = worst[i].max((y[i] - ours[i]).abs());
        }
        m.advance(u, traj.dt, 20);
    }
    worst
}

#[test]
fn closed_loop_matches_independent_continuous_simulation() {
    let cfg = CueingConfig {
        np: 300,
        nc: 3,
        ..CueingConfig::paper()
    }
    .validate()
    .unwrap();
    let scenario = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(1800)
        .unwrap();
    let sim = simulate(&cfg, &scenario).unwrap();
    let traj = &sim.trajectory;
    // The platform actually moves (the comparison is not trivially 0 = 0).
    let peak_x = traj.x.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let peak_th = traj.theta.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(peak_x > 1e-3 && peak_th > 1e-3, "x {peak_x}, θ {peak_th}");
    // Platform at rest at t0.
    assert_eq!((traj.x[0], traj.v[0], traj.theta[0]), (0.0, 0.0, 0.0));
    let worst = compare(traj);
    let tol = [1e-7, 1e-7, 1e-9, 1e-9, 1e-9];
    for i in 0..5 {
        assert!(worst[i] < tol[i], "output {i}: max deviation {}", worst[i]);
    }
    // Never outside the workspace; hexapod legs within range.
    assert_eq!(sim.metrics.workspace_violations, 0);
    assert_eq!(sim.metrics.hexapod.as_ref().unwrap().violations, 0);
}

#[test]
fn streaming_api_equals_offline_runner_and_rejects_nan_without_state_change() {
    let cfg = CueingConfig {
        np: 120,
        nc: 4,
        ..CueingConfig::paper()
    }
    .validate()
    .unwrap();
    let scenario = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(600)
        .unwrap();
    let mut mpc = MpcCueing::new(&cfg).unwrap();
    let traj = ClosedLoop::from_config(&cfg)
        .unwrap()
        .run(&mut mpc, &scenario)
        .unwrap();
    // Streaming, with a NaN sample injected every 50 steps.
    let mut live = MpcCueing::new(&cfg).unwrap();
    for k in 0..scenario.len() {
        let s = scenario.sample(k);
        if k % 50 == 25 {
            let state_before = live.plant_state().to_vec();
            let bad = ChannelSample { a: f64::NAN, ..s };
            assert!(live.step(&bad).is_err());
            assert_eq!(live.plant_state(), &state_before[..]);
            assert_eq!(live.steps(), k);
        }
        let c = live.step(&s).unwrap();
        assert!((c.a_x - traj.a_x_cmd[k]).abs() < 1e-9, "k={k}");
        assert!((c.w_pitch - traj.w_pitch_cmd[k]).abs() < 1e-9, "k={k}");
    }
}

mod workspace_property {
    use super::*;
    use mca::cueing::Metrics;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Whatever the vehicle does (here: random piecewise-constant acceleration up to
        /// ±12 m/s² and pitch rate up to ±0.5 rad/s, changing every 0.5 s), the commands and the
        /// platform states stay inside Table I and no output is non-finite.
        #[test]
        fn commands_and_states_stay_inside_the_workspace(
            levels in proptest::collection::vec((-12.0f64..12.0, -0.5f64..0.5), 8)
        ) {
            let cfg = CueingConfig { np: 60, nc: 3, ..CueingConfig::paper() }.validate().unwrap();
            let n = 400;
            let a: Vec<f64> = (0..n).map(|k| levels[k / 50].0).collect();
            let w: Vec<f64> = (0..n).map(|k| levels[k / 50].1).collect();
            let scenario = ChannelDrive::from_samples("random", cfg.dt(), 0.0, a, w, None).unwrap();
            let mut mpc = MpcCueing::new(&cfg).unwrap();
            let traj = ClosedLoop::from_config(&cfg).unwrap().run(&mut mpc, &scenario).unwrap();
            let m = Metrics::compute(&traj, cfg.limits());
            prop_assert_eq!(m.workspace_violations, 0);
            prop_assert!(traj.f_hat.iter().chain(&traj.w_hat).all(|v| v.is_finite()));
        }
    }
}
