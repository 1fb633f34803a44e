//! One platform: a single-channel run ([`simulate`], [`run_closed_loop`]) is the 6-DoF
//! platform with one active channel ([`SixDof::one_channel`]). Run over a whole 6-DoF
//! recording by the 6-DoF runner ([`sixdof::run`]) it gives the single-channel run of the
//! recording's channel bit for bit, and its pose counts are the single-channel hexapod check;
//! the full 6-DoF MPC whose other channels see no motion gives the same channel trajectory; the
//! hexapod check covers every pose of the trajectory; the loop allocates nothing per step.

use mca_cueing::config::{ValidatedPlatform, WashoutConfig};
use mca_cueing::sixdof::{self, ChannelSlot, SixDof, SixDofConfig, SixDofRun, Still};
use mca_cueing::trajectory::HexapodCheck;
use mca_cueing::{
    Channel, ChannelDrive, CueingAlgorithm, MpcCueing, PlatformConfig, Recording, Trajectory,
    Washout, run_closed_loop, simulate,
};
use mca_hexapod::{Geometry, Pose};
use mca_test_support::alloc::allocations_in;

const DT: f64 = 0.01;

/// Table I's longitudinal platform, the built-in drive's longitudinal channel and the default
/// washout inside that platform's limits.
fn washout_on_the_builtin_drive() -> (ValidatedPlatform, ChannelDrive, Washout) {
    let cfg = PlatformConfig::longitudinal().validate().unwrap();
    let drive = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let wo = Washout::new(&WashoutConfig::default().validate().unwrap(), DT)
        .unwrap()
        .with_limits(cfg.limits());
    (cfg, drive, wo)
}

/// Every recorded column of two trajectories, bit for bit (not the step times).
fn assert_same_rows(a: &Trajectory, b: &Trajectory) {
    assert_eq!(a.len(), b.len());
    let cols = |t: &Trajectory| {
        [
            t.t.clone(),
            t.a_x_cmd.clone(),
            t.w_pitch_cmd.clone(),
            t.f_hat_ref.clone(),
            t.w_hat_ref.clone(),
            t.f_hat.clone(),
            t.w_hat.clone(),
            t.x.clone(),
            t.v.clone(),
            t.theta.clone(),
            t.max_slack.clone(),
        ]
    };
    for (i, (x, y)) in cols(a).iter().zip(cols(b).iter()).enumerate() {
        for (k, (u, v)) in x.iter().zip(y).enumerate() {
            assert!(
                u.to_bits() == v.to_bits() || (u.is_nan() && v.is_nan()),
                "column {i}, row {k}: {u} vs {v}"
            );
        }
    }
    assert_eq!(a.iterations, b.iterations);
    assert_eq!(a.infeasible, b.infeasible);
    assert_eq!(a.envelope, b.envelope);
    assert_eq!(a.implausible, b.implausible);
}

/// The shortest and the longest leg of a 6-DoF run.
fn leg_range(run: &SixDofRun) -> (f64, f64) {
    run.legs
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &l| {
            (lo.min(l), hi.max(l))
        })
}

/// The hexapod check is the 6-DoF run's check of the poses of the trajectory's rows (`t_0`
/// neutral to `t_{N-1}`; the run also counts the pose after the last step).
fn assert_check_is_run(h: &HexapodCheck, run: &SixDofRun) {
    let (lo, hi) = leg_range(run);
    assert_eq!((h.min_leg, h.max_leg), (lo, hi));
    assert!(h.violations <= run.leg_violations);
    assert!(h.speed_violations <= run.leg_speed_violations);
    assert!(h.acceleration_violations <= run.leg_acceleration_violations);
    assert!(h.max_leg_speed <= run.leg_rate_peaks.0 && h.max_leg_speed > 0.0);
    assert!(h.max_leg_acceleration <= run.leg_rate_peaks.1);
}

#[test]
fn single_channel_run_is_the_one_channel_platform_of_the_six_dof_runner() {
    let rec = Recording::builtin_lap(DT).unwrap().truncated(1500).unwrap();
    let six = SixDofConfig::default().validate().unwrap();
    let geometry = Geometry::midsize();
    for c in [Channel::Longitudinal, Channel::Lateral] {
        let cfg = six.channel(c).clone();
        let single = simulate(&cfg, &rec.channel(c).unwrap()).unwrap();
        let mpc = ChannelSlot::Active(MpcCueing::new(&cfg).unwrap());
        let mut platform = SixDof::one_channel(&cfg, mpc, geometry.clone()).unwrap();
        assert_eq!(platform.active(), Channel::ALL.map(|d| d == c));
        let run = sixdof::run(&mut platform, &rec, &six).unwrap();
        assert_same_rows(&single.trajectory, run.trajectory(c));
        let h = single.trajectory.hexapod.as_ref().unwrap();
        assert_check_is_run(h, &run);
        assert_eq!(run.cartesian_violations, 0);
        assert_eq!(single.trajectory.position_box.unwrap().violations, 0);
        // The still channels command nothing: their axes stay at neutral exactly.
        for d in Channel::ALL.into_iter().filter(|&d| d != c) {
            let t = run.trajectory(d);
            assert!(
                t.a_x_cmd.iter().chain(&t.w_pitch_cmd).all(|&u| u == 0.0),
                "{d}"
            );
        }
        let (ta, ra) = c.hexapod_axes();
        let on = [ta.unwrap().index(), ra.unwrap().index()];
        for p in &run.pose {
            assert!((0..6).all(|i| on.contains(&i) || p[i] == 0.0), "{p:?}");
        }
        let m = &single.metrics;
        assert_eq!(m.rmse_w_hat.to_bits(), run.metrics(c).rmse_w_hat.to_bits());
        assert_eq!(m.workspace_violations, run.metrics(c).workspace_violations);
    }
}

#[test]
fn six_dof_mpc_without_other_motion_is_the_longitudinal_run() {
    let lap = Recording::builtin_lap(DT).unwrap().truncated(1500).unwrap();
    let n = lap.len();
    let zero = || vec![0.0; n];
    let surge_only = Recording::from_columns(
        "surge-only",
        DT,
        lap.t()[0],
        [lap.a(0).to_vec(), zero(), zero()],
        [zero(), lap.w(1).to_vec(), zero()],
        [None, lap.att(1).map(<[f64]>::to_vec), None],
    )
    .unwrap();
    let six = SixDofConfig::default().validate().unwrap();
    let cfg = six.channel(Channel::Longitudinal);
    let single = simulate(cfg, &surge_only.channel(Channel::Longitudinal).unwrap()).unwrap();
    let run = sixdof::simulate(&six, &surge_only).unwrap();
    assert_same_rows(&single.trajectory, run.trajectory(Channel::Longitudinal));
    // The other channels' MPCs see no motion and command none: the same poses.
    for c in &Channel::ALL[1..] {
        let t = run.trajectory(*c);
        let peak = t
            .a_x_cmd
            .iter()
            .chain(&t.w_pitch_cmd)
            .fold(0.0f64, |m, u| m.max(u.abs()));
        assert!(peak <= 1e-12, "{c}: |u| = {peak}");
    }
    let h = single.trajectory.hexapod.as_ref().unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12;
    let (lo, hi) = leg_range(&run);
    assert!(
        close(h.min_leg, lo) && close(h.max_leg, hi),
        "{h:?} vs {lo}, {hi}"
    );
    assert!(h.violations <= run.leg_violations && h.max_leg_speed <= run.leg_rate_peaks.0 + 1e-12);
}

#[test]
fn hexapod_check_covers_every_pose_of_the_trajectory() {
    let (cfg, drive, mut wo) = washout_on_the_builtin_drive();
    let (traj, m) = run_closed_loop(&mut wo, &drive, &cfg).unwrap();
    let h = traj.hexapod.as_ref().unwrap();
    assert_eq!(m.hexapod.as_ref(), Some(h));
    let g = Geometry::midsize();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..traj.len() {
        let mut body = [0.0; 6];
        (body[0], body[4]) = (traj.x[k], traj.theta[k]);
        for l in g.leg_lengths(&Pose::from_body_axes(&body)).unwrap() {
            (lo, hi) = (lo.min(l), hi.max(l));
        }
    }
    // The plant's states and the platform's integrated pose agree to round-off.
    assert!(
        h.min_leg <= lo + 1e-12 && h.max_leg >= hi - 1e-12,
        "{h:?} vs {lo}, {hi}"
    );
    assert!(hi - lo > 0.05, "the drive moves the legs");
    assert_eq!(h.violations, 0);
}

#[test]
fn single_channel_run_allocates_nothing_per_step() {
    let (cfg, drive, mut wo) = washout_on_the_builtin_drive();
    let mut count = |n: usize| {
        let d = drive.truncated(n).unwrap();
        let (traj, runs) = allocations_in(|| run_closed_loop(&mut wo, &d, &cfg).unwrap().0);
        let metrics = allocations_in(|| mca_cueing::Metrics::compute(&traj, cfg.limits())).1;
        (runs, metrics)
    };
    let (short, long) = (count(200), count(2000));
    // The loop's buffers are made at its start; only the metrics' statistics may grow theirs.
    assert!(
        long.0 - short.0 <= long.1 - short.1,
        "allocations grow with the drive's length: {short:?} vs {long:?}"
    );
}

#[test]
fn still_commands_zero_and_validates_its_sample() {
    let mut s = Still;
    let sample = mca_cueing::ChannelSample {
        t: 0.0,
        a: 1.0,
        w: 0.5,
        tilt: None,
    };
    assert_eq!(s.step(&sample).unwrap(), Default::default());
    let bad = mca_cueing::ChannelSample {
        a: f64::NAN,
        ..sample
    };
    assert!(s.step(&bad).is_err());
}

/// An algorithm that breaks its contract at step 5: a non-finite command.
struct Broken(usize);

impl CueingAlgorithm for Broken {
    fn step(
        &mut self,
        _: &mca_cueing::ChannelSample,
    ) -> Result<mca_cueing::PlatformCommand, mca_cueing::CueingError> {
        self.0 += 1;
        let a_x = if self.0 > 5 { f64::NAN } else { 0.0 };
        Ok(mca_cueing::PlatformCommand { a_x, w_pitch: 0.0 })
    }
    fn reset(&mut self) {
        self.0 = 0;
    }
    fn name(&self) -> &str {
        "broken"
    }
}

#[test]
fn a_non_finite_command_stops_the_run_naming_the_algorithm_and_the_sample() {
    let cfg = PlatformConfig::longitudinal().validate().unwrap();
    let drive = Recording::builtin(DT)
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap();
    let e = run_closed_loop(&mut Broken(0), &drive, &cfg).unwrap_err();
    assert!(
        matches!(&e, mca_cueing::CueingError::Stream { index: 5, reason, .. }
            if reason == "algorithm broken returned a non-finite command"),
        "{e}"
    );
}
