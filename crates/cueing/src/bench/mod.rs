//! The benches of `mca bench` and the QP export of `mca export-qp`.
//!
//! * The longitudinal bench ([`bench_qp`], its row [`QpRow`]) times the per-step QP of one
//!   longitudinal MPC (reference, `g`/bounds filled, QP solved) over the start of a drive, after
//!   timing its set-up; [`QpBenchPlan`] checks the command's flags.
//! * The 6-DoF bench ([`bench_six_dof`], its row [`SixDofRow`]) times one whole 6-DoF step
//!   ([`SixDof::step`](crate::sixdof::SixDof::step): four channel controllers, the pose
//!   integration and the inverse-kinematics check): the controllers are set up (timed), step
//!   over the first [`BenchPass::warmup`] samples of the drive untimed, are reset, then step over
//!   its first [`BenchPass::steps`] samples, each step timed.
//! * The export ([`QpExport::record`]) runs one longitudinal MPC in closed loop, recording each
//!   step's QP (`min ½ zᵀHz + gᵀz  s.t.  lo ≤ Az ≤ hi`) and solution, then runs the same loop
//!   again without recording to time its steps; [`QpExport::arrays`] are its `.npy` files
//!   ([`NpyArray`]), [`QpExport::meta`] its `meta.json`.
//!
//! The two rows are two JSON lines of `mca bench --json` (fields in declaration order), each
//! with what its timed steps needed to stay safe. Each run tells its progress to a
//! [`BenchProgress`] (`()` shows none).
//!
//! ```
//! use mca_cueing::bench::{self, BenchPass};
//! use mca_cueing::sixdof::SixDofConfig;
//! use mca_cueing::{Channel, CueingConfig, Recording};
//! let cfg = CueingConfig::default().validate()?.with_horizons(60, 3)?;
//! let row = bench::bench_qp(&cfg, &Recording::builtin(cfg.dt())?.channel(Channel::Longitudinal)?, 20, &mut ())?;
//! assert_eq!((row.np, row.nc, row.steps), (60, 3, 20));
//! let cfg = SixDofConfig::default().with_horizons(60, 3).validate()?;
//! let drive = Recording::builtin_lap(cfg.dt())?.truncated(40)?;
//! let pass = BenchPass::over(Some(20), 100, &drive)?;
//! assert_eq!((pass.steps, pass.warmup), (20, 40));
//! let row = bench::bench_six_dof(&cfg, &drive, pass, &mut ())?;
//! assert_eq!((row.np, row.nc, row.steps), (60, 3, 20));
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

mod export;
mod npy;
mod qp;
mod sixdof;

pub use export::{ExportMeta, QpExport};
pub use npy::NpyArray;
pub use qp::{LONGITUDINAL_HORIZONS, QpBenchPlan, QpRow, bench_qp, builtin_steps};
pub use sixdof::{BenchTiming, SIX_DOF_HORIZONS, SixDofRow, bench_six_dof};

pub use crate::config::parse_horizons;
use crate::error::CueingError;
use crate::recording::Recording;

/// How many steps the 6-DoF bench runs over a drive: the timed steps and the untimed warm-up
/// before them (both from the drive's start).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BenchPass {
    /// Timed steps.
    pub steps: usize,
    /// Untimed warm-up steps (the controllers are reset after them).
    pub warmup: usize,
}

impl BenchPass {
    /// The pass over `scenario`: `steps` timed steps (default: the whole drive; more than its
    /// samples is [`CueingError::BenchSteps`]) after `warmup` warm-up steps, shortened to the
    /// drive's samples (compare [`BenchPass::warmup`] with the `warmup` asked for to tell).
    pub fn over(
        steps: Option<usize>,
        warmup: usize,
        scenario: &Recording,
    ) -> Result<Self, CueingError> {
        let steps = check_steps(steps, scenario.len(), scenario.name())?;
        Ok(Self {
            steps: steps.unwrap_or(scenario.len()),
            warmup: warmup.min(scenario.len()),
        })
    }

    /// The note that the warm-up asked for (`--warmup`) was shortened to the drive, if it was.
    pub fn warmup_note(&self, asked: usize, scenario: &Recording) -> Option<String> {
        (self.warmup < asked).then(|| {
            format!(
                "note: --warmup {asked}: the warm-up runs over the start of the drive, so it is \
                 {} steps (the {} samples of {})",
                self.warmup,
                scenario.len(),
                scenario.name()
            )
        })
    }
}

/// Refuse more `steps` than a drive of `samples` samples named `name` has
/// ([`CueingError::BenchSteps`]): the steps run over it once.
fn check_steps(
    steps: Option<usize>,
    samples: usize,
    name: &str,
) -> Result<Option<usize>, CueingError> {
    match steps {
        Some(k) if k > samples => Err(CueingError::BenchSteps {
            steps: k,
            samples,
            scenario: name.to_string(),
        }),
        _ => Ok(steps),
    }
}

/// Refuse `--steps 0` ([`CueingError::StepsZero`]).
pub fn check_steps_given(steps: Option<usize>) -> Result<(), CueingError> {
    if steps == Some(0) {
        return Err(CueingError::StepsZero);
    }
    Ok(())
}

/// Which pass of a bench or an export a [`BenchProgress`] is told about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchPhase {
    /// The 6-DoF bench's untimed warm-up.
    Warmup,
    /// The export's recorded pass (each step's QP kept).
    Recording,
    /// The timed steps.
    Timed,
}

/// What a bench or an export tells about its progress (a progress line): each controller as
/// it is set up, each pass as it starts, with its number of steps, then each step of it. Each
/// call comes with the line to show, e.g. `bench: setting up Np=60 Nc=3`, then
/// `bench: Np=60 Nc=3 warm-up step` and `bench: Np=60 Nc=3 step` (`mca bench`), or
/// `export-qp: recording step` and `export-qp: timing step` (`mca export-qp`).
pub trait BenchProgress {
    /// A controller is being set up.
    fn setup(&mut self, _text: &str) {}
    /// A pass of `steps` steps starts.
    fn pass(&mut self, phase: BenchPhase, text: &str, steps: usize);
    /// A step of the current pass is done.
    fn step(&mut self);
}

/// No progress shown.
impl BenchProgress for () {
    fn pass(&mut self, _phase: BenchPhase, _text: &str, _steps: usize) {}
    fn step(&mut self) {}
}

/// The progress line of setting up the controller of horizons `np`, `nc` for `command`.
fn setup_text(command: &str, np: usize, nc: usize) -> String {
    format!("{command}: setting up Np={np} Nc={nc}")
}
