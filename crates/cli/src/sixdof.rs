//! The 6-DoF commands (docs/six-dof-cli.md):
//!
//! * `mca simulate --channels all` — the 6-DoF closed loop ([`mca_cueing::sixdof::run`]) of the MPC or the
//!   classical washout over a 6-DoF recording: one `trajectory-<channel>.csv` per channel (its
//!   channel frame), `pose.csv` (body-frame pose and the six leg lengths per step),
//!   `metrics.json` and one SVG sheet per channel; `--write-config` writes the default
//!   [`SixDofConfig`](mca_cueing::sixdof::SixDofConfig) as TOML.
//! * `mca compare --channels all` — the 6-DoF MPC against the 6-DoF washout on one drive, per channel:
//!   `compare6.md` and `compare6.json`.
//! * `mca bench --channels all` — wall-clock time of one whole 6-DoF step ([`SixDof::step`]: four
//!   channel controllers, the pose integration and the inverse-kinematics check) per horizon
//!   pair, after a warm-up.
//!
//! Every command follows `simulate`'s conventions: output directories are checked before any
//! work and never overwritten without `--force` ([`crate::output`]), the cost is estimated up
//! front ([`crate::cost`]), long work shows progress, and the exit status tells whether the
//! platform stayed safe ([`mca_cueing::status`]): each channel's workspace violations,
//! infeasible and envelope steps and implausible samples, and the pose checks (positions
//! outside the certified box, legs outside their strokes) of the whole platform
//! ([`mca_cueing::simulate_runs::six_dof_safety`]).

use crate::cost::Check;
use crate::output::{self, Input, OnInterrupt};
use crate::progress::Status;
use crate::status::{self, Safety, SafetyReport};
use crate::{AlgorithmArg, ReadArgs, SimulateArgs, cost, plots};
use anyhow::{Result, bail};
use mca_cueing::bench::{self, BenchPass, SixDofRow};
use mca_cueing::drive::{DriveRead, DriveSource, ReadBound, check_keep, keep};
use mca_cueing::report::RunReport;
use mca_cueing::simulate_runs::{self as runs, COMPARE_SIX_DOF_FILES};
use mca_cueing::sixdof::{SixDofRun, ValidatedSixDof, build_config};
use mca_cueing::sixdof_bench;
use mca_cueing::summary;
use mca_cueing::{Channel, Recording, WashoutConfig};
use mca_tuning::run_cost;
use mca_tuning::sixdof_comparison::SixDofComparison;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The drive of a 6-DoF run.
#[derive(Debug, Clone)]
pub(crate) struct SixDrive {
    /// `builtin-lap` (the built-in 85 s 6-DoF lap), `builtin` (the built-in 35 s longitudinal drive,
    /// the other axes at rest) or a CSV recording (columns t and any of a_x, a_y, a_z, w_roll,
    /// w_pitch, w_yaw, phi, theta, psi; docs/six-dof-cli.md).
    pub(crate) scenario: String,
    /// Keep only the first N samples of the drive (quick runs).
    pub(crate) samples: Option<usize>,
    pub(crate) read: ReadArgs,
}

/// The 6-DoF controller configuration.
#[derive(Debug, Clone)]
pub(crate) struct SixConfigSource {
    /// 6-DoF configuration (TOML with [longitudinal], [lateral], [vertical], [yaw] tables; a
    /// missing table or field takes that channel's default; `mca simulate --channels all
    /// --write-config FILE` writes the default).
    pub(crate) config: Option<PathBuf>,
    /// Prediction horizon Np of every channel (default: the configuration's).
    pub(crate) np: Option<usize>,
    /// Control horizon Nc of every channel (default: the configuration's).
    pub(crate) nc: Option<usize>,
}

/// What a 6-DoF `mca compare` runs.
#[derive(Debug)]
pub(crate) struct SixCompare {
    pub(crate) scenario: SixDrive,
    pub(crate) config: SixConfigSource,
    /// TOML file with the washout filter's parameters (default: the published values).
    pub(crate) washout_config: Option<PathBuf>,
    /// Run even if the estimated cost exceeds 1 GB of memory or 60 s.
    pub(crate) allow_expensive: bool,
    /// Replace the results an earlier 6-DoF compare left in the output directory.
    pub(crate) force: bool,
    /// Output directory (created if missing; refused if it holds results, unless --force).
    pub(crate) out: PathBuf,
}

/// What a 6-DoF `mca bench` runs.
#[derive(Debug)]
pub(crate) struct SixBench {
    /// Comma-separated horizons NPxNC, set on every channel.
    pub(crate) horizons: String,
    /// Timed 6-DoF steps per horizon (default and at most: the whole drive).
    pub(crate) steps: Option<usize>,
    /// Untimed steps over the start of the drive before the timed pass (the controllers are
    /// reset in between).
    pub(crate) warmup: usize,
    pub(crate) scenario: SixDrive,
    /// 6-DoF configuration (TOML); its horizons are replaced by each --horizons pair.
    pub(crate) config: Option<PathBuf>,
    /// Print one JSON object per horizon instead of a table.
    pub(crate) json: bool,
    /// Run even if the estimated cost exceeds 1 GB of memory or 60 s.
    pub(crate) allow_expensive: bool,
}

impl SixDrive {
    /// The CSV file, if the scenario is one (an input the output directory may not hold).
    fn path(&self) -> Option<PathBuf> {
        DriveSource::parse(&self.scenario)
            .path()
            .map(Path::to_path_buf)
    }

    /// Read the drive at `dt` ([`DriveRead`]: bounded by `--max-samples`, its memory checked
    /// first), print the reader's warnings and truncate it to `--samples`.
    fn load(&self, dt: f64, allow_expensive: bool) -> Result<Recording> {
        check_keep(self.samples)?;
        let source = DriveSource::parse(&self.scenario);
        let read = DriveRead::new(source, dt, self.read.options())?;
        run_cost::check_six_dof_reading(read.bound(), allow_expensive)?;
        let s = read.read()?;
        if !matches!(read.bound(), ReadBound::BuiltinLap { .. }) {
            for w in s.warnings() {
                eprintln!("warning: scenario {}: {w}", s.name());
            }
        }
        Ok(keep(s, self.samples)?)
    }
}

impl SixConfigSource {
    fn inputs(&self) -> Vec<Input<'_>> {
        self.config
            .iter()
            .map(|p| ("--config", p.as_path()))
            .collect()
    }

    /// The configuration from the file (or the default) with the horizon overrides, validated.
    fn build(&self) -> Result<ValidatedSixDof> {
        Ok(build_config(self.config.as_deref(), self.np, self.nc)?)
    }
}

/// Run the 6-DoF MPC (`washout: None`) or washout over `scenario`, counting steps on `status`;
/// the run and the set-up time (ms).
fn run_algorithm(
    cfg: &ValidatedSixDof,
    washout: Option<&WashoutConfig>,
    scenario: &Recording,
    status: &Status,
    who: &str,
) -> Result<(SixDofRun, f64)> {
    let Some(w) = washout else {
        let l = cfg.channel(Channel::Longitudinal);
        let (np, nc) = (l.np(), l.nc());
        status.set(format!(
            "{who}: setting up the 4 channel MPCs (Np={np}, Nc={nc})"
        ));
        let mut count = status.steps(format!("{who}: MPC 6-DoF step"));
        return Ok(sixdof_bench::run_mpc(cfg, scenario, &mut count)?);
    };
    let n = scenario.len();
    status.set(format!("{who}: washout 6-DoF over {n} samples"));
    Ok(sixdof_bench::run_washout(cfg, w, scenario)?)
}

/// What a 6-DoF run needed to stay safe, reported on stderr per channel and for the pose
/// checks; the most severe exit status.
fn report(run: &SixDofRun, who: &str, samples: usize) -> i32 {
    status::report_parts(&runs::six_dof_safety(run), who, samples)
}

/// The files of `simulate --channels all`: the trajectories, `pose.csv`, the plots (unless
/// `--no-plots`) and `metrics.json` (`report`).
fn write_simulate6(
    st: &mut output::Staging,
    cfg: &ValidatedSixDof,
    run: &SixDofRun,
    report: &RunReport<'_>,
    plots: bool,
    status: &Status,
) -> Result<()> {
    for c in Channel::ALL {
        status.set(format!("simulate: writing trajectory-{c}.csv"));
        let mut w = st.create(&format!("trajectory-{c}.csv"))?;
        run.trajectory(c).write_csv(&mut w)?;
        w.flush()?;
    }
    status.set("simulate: writing pose.csv");
    let mut w = st.create("pose.csv")?;
    run.write_pose_csv(&mut w)?;
    w.flush()?;
    drop(w);
    if plots {
        status.set("simulate: writing the plots");
        for c in Channel::ALL {
            let path = st.path(&format!("sensations-{c}.svg"));
            let limits = Some(cfg.channel(c).limits().into());
            plots::channel_sensations(&path, c, &[plots::Run::new(run.trajectory(c))], limits)?;
        }
    }
    let json = serde_json::to_string_pretty(report)?;
    std::fs::write(st.path("metrics.json"), json)?;
    Ok(())
}

/// `mca simulate` of the four channels (`scenario`: the drive chosen).
pub(crate) fn run_simulate(a: SimulateArgs, scenario: String) -> Result<i32> {
    let c = &a.controller;
    runs::refuse_longitudinal_flags(c.solver.is_some(), c.reference.is_some())?;
    if let Some(p) = &a.write_config {
        return crate::platform::write_default_config(p, crate::platform::Platform::SixDof);
    }
    let Some(out) = a.out.as_deref() else {
        bail!("--out is required");
    };
    output::install_interrupt(OnInterrupt::Exit)?;
    runs::check_washout_flag(a.washout_config.is_some(), a.algorithm)?;
    let (config, drive) = (
        &c.config,
        SixDrive {
            scenario,
            samples: a.samples,
            read: a.read.clone(),
        },
    );
    let cfg = SixConfigSource {
        config: config.clone(),
        np: a.np,
        nc: a.nc,
    }
    .build()?;
    let washout = a.algorithm == AlgorithmArg::Washout;
    let wcfg = match washout {
        true => Some(runs::six_dof_washout(a.washout_config.as_deref(), &cfg)?),
        false => None,
    };
    let scenario_path = drive.path();
    let configs = config.iter().map(|p| ("--config", p.as_path())).collect();
    let inputs = run_inputs(
        configs,
        scenario_path.as_deref(),
        a.washout_config.as_deref(),
    );
    let files = runs::simulate_six_dof_files();
    let names: Vec<&str> = files.iter().map(String::as_str).collect();
    output::check(out, &names, &inputs, a.force)?;
    let scenario = drive.load(cfg.dt(), a.allow_expensive)?;
    let n = scenario.len();
    run_cost::simulate_six_dof(&cfg, washout, n, !a.no_plots).check(a.allow_expensive)?;
    let mut st = output::prepare(out, &names, &inputs, a.force)?;

    let status = Status::new("simulate: setting up");
    let ticker = status.ticker();
    let (run, setup_ms) = run_algorithm(&cfg, wcfg.as_ref(), &scenario, &status, "simulate")?;
    let w = wcfg.as_ref();
    let metrics = RunReport::six_dof(a.algorithm, &cfg, w, &scenario, &run, setup_ms);
    write_simulate6(&mut st, &cfg, &run, &metrics, !a.no_plots, &status)?;
    st.commit()?;
    drop(ticker);
    print!(
        "{}",
        summary::simulate_summary(washout, &cfg, &scenario, &run, out)
    );
    Ok(report(&run, "simulate", n))
}

/// `mca compare --channels all`.
pub(crate) fn run_compare(a: SixCompare) -> Result<i32> {
    output::install_interrupt(OnInterrupt::Exit)?;
    let cfg = a.config.build()?;
    let wcfg = runs::six_dof_washout(a.washout_config.as_deref(), &cfg)?;
    let scenario_path = a.scenario.path();
    let inputs = run_inputs(
        a.config.inputs(),
        scenario_path.as_deref(),
        a.washout_config.as_deref(),
    );
    output::check(&a.out, &COMPARE_SIX_DOF_FILES, &inputs, a.force)?;
    let scenario = a.scenario.load(cfg.dt(), a.allow_expensive)?;
    let n = scenario.len();
    run_cost::compare_six_dof(&cfg, n).check(a.allow_expensive)?;
    let mut st = output::prepare(&a.out, &COMPARE_SIX_DOF_FILES, &inputs, a.force)?;

    let status = Status::new("compare: setting up");
    let ticker = status.ticker();
    let (mpc, _) = run_algorithm(&cfg, None, &scenario, &status, "compare MPC")?;
    let (wo, _) = run_algorithm(&cfg, Some(&wcfg), &scenario, &status, "compare washout")?;
    drop(ticker);
    let code = status::worst(
        report(&mpc, "compare MPC", n),
        report(&wo, "compare washout", n),
    );

    let cmd: Vec<String> = std::env::args().skip(1).collect();
    let report = SixDofComparison::new(&cmd, &scenario, &cfg, &wcfg, (&mpc, &wo), code);
    std::fs::write(st.path("compare6.md"), report.markdown())?;
    std::fs::write(
        st.path("compare6.json"),
        serde_json::to_string_pretty(&report)?,
    )?;
    st.commit()?;
    print!("{}", report.summary(&a.out));
    Ok(code)
}

/// `mca bench --channels all`.
pub(crate) fn run_bench(a: SixBench) -> Result<i32> {
    output::install_interrupt(OnInterrupt::Exit)?;
    let horizons = bench::parse_horizons(&a.horizons)?;
    bench::check_steps_given(a.steps)?;
    let cfgs: Vec<ValidatedSixDof> = horizons
        .iter()
        .map(|&(np, nc)| build_config(a.config.as_deref(), Some(np), Some(nc)))
        .collect::<Result<_, _>>()?;
    let scenario = a.scenario.load(cfgs[0].dt(), a.allow_expensive)?;
    let pass = BenchPass::over(a.steps, a.warmup, &scenario)?;
    if let Some(note) = pass.warmup_note(a.warmup, &scenario) {
        eprintln!("{note}");
    }
    let sets: Vec<Vec<_>> = cfgs.iter().map(|c| c.channels().iter().collect()).collect();
    cost::bench(&sets, pass.steps + pass.warmup, scenario.len()).check(a.allow_expensive)?;
    let status = Status::new("bench");
    let ticker = status.ticker();
    if !a.json {
        println!("{}", SixDofRow::table_header(pass, &scenario, &cfgs[0]));
    }
    let mut code = status::OK;
    for cfg in &cfgs {
        let row = bench::bench_six_dof(cfg, &scenario, pass, &mut status.clone())?;
        let safety = Safety {
            workspace: row.cartesian_violations,
            legs: row.leg_violations,
            infeasible: row.infeasible_steps,
            envelope: row.envelope_steps,
            implausible: row.implausible_samples,
        };
        match a.json {
            true => println!("{}", serde_json::to_string(&row)?),
            false => println!("{}", row.table_line()),
        }
        let who = format!("bench {}x{}", row.np, row.nc);
        code = status::worst(code, safety.report(&who, pass.steps));
    }
    drop(ticker);
    if !a.json {
        println!("{}", SixDofRow::TABLE_NOTE);
    }
    Ok(code)
}

/// The files a run reads (the configuration's, `--scenario`, `--washout-config`): what its
/// outputs must not overwrite.
fn run_inputs<'a>(
    mut inputs: Vec<Input<'a>>,
    scenario: Option<&'a Path>,
    washout: Option<&'a Path>,
) -> Vec<Input<'a>> {
    inputs.extend(scenario.map(|p| ("--scenario", p)));
    inputs.extend(washout.map(|p| ("--washout-config", p)));
    inputs
}
