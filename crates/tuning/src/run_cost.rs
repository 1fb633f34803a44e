//! The cost checks of one run of `mca simulate` or `mca compare --channels all` ([`crate::cost`]'s
//! model): the memory reading its drive may take, checked before the drive is read
//! ([`check_reading`]), and the estimates of the runs.

use crate::TuningError;
use crate::cost::{self, Estimate, MAX_BYTES, SCENARIO_BYTES, SixOutputs};
use mca_cueing::drive::ReadBound;
use mca_cueing::sixdof::ValidatedSixDof;
use mca_cueing::{AlgorithmKind, ValidatedConfig};

/// Memory per sample of a recording being read with all ten columns (bytes): [`SCENARIO_BYTES`]
/// for four columns, scaled to ten.
pub const MOTION_SAMPLE_BYTES: f64 = SCENARIO_BYTES * 2.5;

/// Memory per sample of a longitudinal command's reading (bytes): the recording it reads
/// ([`MOTION_SAMPLE_BYTES`]: one recording type, its absent axes zero) and the longitudinal
/// channel's view of it ([`SCENARIO_BYTES`]), both held while the view is built.
pub const LONGITUDINAL_READ_BYTES: f64 = MOTION_SAMPLE_BYTES + SCENARIO_BYTES;

/// Refuse ([`TuningError::ReadingTooLarge`]) reading a drive whose `bound` at
/// `bytes_per_sample` ([`LONGITUDINAL_READ_BYTES`] for a longitudinal command,
/// [`MOTION_SAMPLE_BYTES`] for a 6-DoF one) may take more than [`MAX_BYTES`], unless `allow` (`--allow-expensive`).
pub fn check_reading(
    bound: ReadBound,
    bytes_per_sample: f64,
    allow: bool,
) -> Result<(), TuningError> {
    let bytes = bound.samples() as f64 * bytes_per_sample;
    if bytes > MAX_BYTES && !allow {
        return Err(TuningError::ReadingTooLarge { bound, bytes });
    }
    Ok(())
}

/// [`check_reading`] of a 6-DoF drive: the built-in longitudinal drive at [`SCENARIO_BYTES`]
/// per sample (its four columns), the lap and recordings at
/// [`MOTION_SAMPLE_BYTES`].
pub fn check_six_dof_reading(bound: ReadBound, allow: bool) -> Result<(), TuningError> {
    let per_sample = match bound {
        ReadBound::Builtin { .. } => SCENARIO_BYTES,
        _ => MOTION_SAMPLE_BYTES,
    };
    check_reading(bound, per_sample, allow)
}

/// The message of [`TuningError::ReadingTooLarge`].
pub(crate) fn reading_message(bound: &ReadBound, bytes: f64) -> String {
    let held = |what: &str, dt: f64, n: usize| {
        format!(
            "refusing to start: the built-in {what} at dt = {dt} s has {n} samples ({} to hold); \
             use a larger dt, or pass --allow-expensive",
            cost::fmt_bytes(bytes)
        )
    };
    match *bound {
        ReadBound::Builtin { dt, samples } => held("drive", dt, samples),
        ReadBound::BuiltinLap { dt, samples } => held("lap", dt, samples),
        ReadBound::Recording { max_samples } => format!(
            "refusing to start: --max-samples {max_samples} lets the recording take up to {} \
             before any check; pass --allow-expensive as well",
            cost::fmt_bytes(bytes)
        ),
    }
}

/// `mca simulate` of one longitudinal run of `algorithm` with `cfg` over `samples` samples.
pub fn simulate(algorithm: AlgorithmKind, cfg: &ValidatedConfig, samples: usize) -> Estimate {
    match algorithm {
        AlgorithmKind::Mpc => cost::simulate_mpc(cfg, samples),
        AlgorithmKind::Washout => cost::simulate_washout(samples),
    }
}

/// `mca simulate --channels all`: the 6-DoF MPC of `cfg` (`washout: false`) or the 6-DoF
/// washout over `samples` samples, with the SVG sheets unless `!plots`.
pub fn simulate_six_dof(
    cfg: &ValidatedSixDof,
    washout: bool,
    samples: usize,
    plots: bool,
) -> Estimate {
    let outputs = SixOutputs::files(plots);
    if washout {
        cost::six_dof_washout(samples, outputs)
    } else {
        cost::six_dof_mpc_of(cfg, samples, outputs)
    }
}

/// `mca compare --channels all`: the 6-DoF MPC of `cfg` and the 6-DoF washout over `samples`
/// samples, a summary written.
pub fn compare_six_dof(cfg: &ValidatedSixDof, samples: usize) -> Estimate {
    let mut e = cost::six_dof_mpc_of(cfg, samples, SixOutputs::Summary);
    e.seconds += cost::six_dof_washout(samples, SixOutputs::Summary).seconds;
    e.detail.push_str(", and 4 channel washout filters");
    e
}
