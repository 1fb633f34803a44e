//! The closed loops' observers (`StepObserver`): they see every step in order with what the
//! trajectory records, change nothing of the run, compose, and the observed loop allocates
//! nothing after its start (one channel and the 6-DoF platform, the MPC and the washout).

use mca_cueing::Channel;
use mca_cueing::config::WashoutConfig;
use mca_cueing::runner::{ClosedLoop, Step, StepObserver, Stepped};
use mca_cueing::sixdof::{self, SixDof, SixDofConfig, SixDofRun, ValidatedSixDof};
use mca_cueing::{
    CueingAlgorithm, CueingConfig, MpcCueing, Recording, Trajectory, ValidatedConfig, Washout,
};
use mca_test_support::alloc::Region;

/// Records what it sees into vectors sized at the start (so recording allocates nothing per
/// step) and counts the allocations of the loop from its start to its last step.
#[derive(Default)]
struct Log {
    steps: usize,
    before: Vec<usize>,
    after: Vec<usize>,
    step_us: Vec<f64>,
    region: Option<Region>,
    allocations: Option<u64>,
}

impl<A: Stepped + ?Sized> StepObserver<A> for Log {
    fn start(&mut self, _algo: &mut A, steps: usize) {
        self.steps = steps;
        self.before = Vec::with_capacity(steps);
        self.after = Vec::with_capacity(steps);
        self.step_us = Vec::with_capacity(steps);
        self.region = Some(Region::start());
    }
    fn before_step(&mut self, _algo: &mut A, index: usize, _sample: &A::Sample) {
        self.before.push(index);
    }
    fn after_step(&mut self, _algo: &mut A, step: &Step<'_, A>) {
        self.after.push(step.index);
        self.step_us.push(step.step_us);
        if step.index + 1 == self.steps {
            self.allocations = self.region.as_ref().map(Region::allocations);
        }
    }
}

impl Log {
    /// Every step seen once, in order, before and after, with the trajectory's step times; the
    /// loop allocated nothing after its start.
    fn check(&self, step_us: &[f64], who: &str) {
        let all: Vec<usize> = (0..self.steps).collect();
        assert_eq!(self.before, all, "{who}: before_step");
        assert_eq!(self.after, all, "{who}: after_step");
        assert_eq!(self.step_us, step_us, "{who}: step times");
        assert_eq!(
            self.allocations,
            Some(0),
            "{who}: the observed loop allocated"
        );
    }
}

/// The channel observer's own check of each step against the row the loop recorded.
struct Commands<'a>(&'a mut Vec<(f64, f64, usize)>);

impl<A: CueingAlgorithm + ?Sized> StepObserver<A> for Commands<'_> {
    fn after_step(&mut self, algo: &mut A, step: &Step<'_, A>) {
        let d = algo.diagnostics();
        assert_eq!(
            (step.diagnostics.iterations, step.diagnostics.envelope),
            (d.iterations, d.envelope)
        );
        self.0.push((
            step.command.a_x,
            step.command.w_pitch,
            step.diagnostics.iterations,
        ));
    }
}

/// Every column of two trajectories but the wall-clock step times.
fn same_but_times(a: &Trajectory, b: &Trajectory) {
    assert_eq!(
        Trajectory {
            step_us: vec![],
            ..a.clone()
        },
        Trajectory {
            step_us: vec![],
            ..b.clone()
        }
    );
}

/// The default longitudinal MPC at short horizons.
fn channel_config() -> ValidatedConfig {
    CueingConfig {
        np: 60,
        nc: 3,
        ..CueingConfig::default()
    }
    .validate()
    .unwrap()
}

fn channel_run<A: CueingAlgorithm>(algo: &mut A, who: &str) {
    let cfg = channel_config();
    let drive = Recording::builtin(cfg.dt())
        .unwrap()
        .channel(Channel::Longitudinal)
        .unwrap()
        .truncated(600)
        .unwrap();
    let cl = ClosedLoop::from_config(&cfg).unwrap();
    let plain = cl.run(algo, &drive).unwrap();
    let mut log = Log::default();
    let mut seen = Vec::with_capacity(drive.len());
    let observed = cl
        .run_observed(algo, &drive, &mut (&mut log, Commands(&mut seen)))
        .unwrap();
    same_but_times(&plain, &observed);
    log.check(&observed.step_us, who);
    let recorded: Vec<(f64, f64, usize)> = (0..observed.len())
        .map(|k| {
            (
                observed.a_x_cmd[k],
                observed.w_pitch_cmd[k],
                observed.iterations[k],
            )
        })
        .collect();
    assert_eq!(
        seen, recorded,
        "{who}: the commands seen are the recorded ones"
    );
    // The same through a trait object.
    let mut log = Log::default();
    let dynamic: &mut dyn StepObserver<A> = &mut log;
    let again = cl.run_observed(algo, &drive, dynamic).unwrap();
    same_but_times(&plain, &again);
    log.check(&again.step_us, who);
}

#[test]
fn a_channel_loop_shows_each_step_changes_nothing_and_allocates_nothing() {
    let cfg = channel_config();
    channel_run(&mut MpcCueing::new(&cfg).unwrap(), "MPC");
    let w = WashoutConfig::default().validate().unwrap();
    channel_run(
        &mut Washout::new(&w, cfg.dt())
            .unwrap()
            .with_limits(cfg.limits()),
        "washout",
    );
}

/// The 6-DoF observer's check of each step against the run: the pose the step reports is the
/// run's next row.
struct Poses<'a>(&'a mut Vec<[f64; 6]>);

impl<A: CueingAlgorithm> StepObserver<SixDof<A>> for Poses<'_> {
    fn after_step(&mut self, algo: &mut SixDof<A>, step: &Step<'_, SixDof<A>>) {
        let last = algo.last();
        assert_eq!(
            (step.diagnostics.pose, step.diagnostics.legs),
            (last.pose, last.legs)
        );
        self.0.push(step.diagnostics.pose);
    }
}

fn six_run<A: CueingAlgorithm>(algo: &mut SixDof<A>, cfg: &ValidatedSixDof, who: &str) {
    let drive = Recording::builtin_lap(cfg.dt())
        .unwrap()
        .truncated(600)
        .unwrap();
    let plain: SixDofRun = sixdof::run(algo, &drive, cfg).unwrap();
    let mut log = Log::default();
    let mut poses = Vec::with_capacity(drive.len());
    let observed =
        sixdof::run_observed(algo, &drive, cfg, &mut (&mut log, Poses(&mut poses))).unwrap();
    for (a, b) in plain.channels.iter().zip(&observed.channels) {
        same_but_times(a, b);
    }
    assert_eq!(
        (plain.pose, plain.legs),
        (observed.pose.clone(), observed.legs)
    );
    log.check(&observed.step_us, who);
    assert_eq!(poses[..poses.len() - 1], observed.pose[1..], "{who}: poses");
}

#[test]
fn a_six_dof_loop_shows_each_step_changes_nothing_and_allocates_nothing() {
    let boxed = SixDofConfig::default()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    six_run(&mut sixdof::mpc(&boxed).unwrap(), &boxed, "6-DoF MPC");
    let w = WashoutConfig::default();
    six_run(
        &mut sixdof::washout(&boxed, &w).unwrap(),
        &boxed,
        "6-DoF washout",
    );
    let legs = SixDofConfig::from_toml_str("limits = \"legs\"\n")
        .unwrap()
        .with_horizons(60, 3)
        .validate()
        .unwrap();
    six_run(&mut sixdof::mpc(&legs).unwrap(), &legs, "coupled MPC");
}
