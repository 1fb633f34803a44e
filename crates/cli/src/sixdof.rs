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
//! platform stayed safe ([`crate::status`]): each channel's workspace violations, infeasible
//! and envelope steps and implausible samples, and the pose checks (positions outside the
//! certified box, legs outside their strokes) of the whole platform.

use crate::cost::Check;
use crate::output::{self, Input, OnInterrupt};
use crate::progress::Status;
use crate::status::{self, Safety};
use crate::{AlgorithmArg, ReadArgs, cost, plots};
use anyhow::{Context, Result, bail};
use mca_cueing::bench::{self, BenchPass, SixDofRow};
use mca_cueing::lap::check_lap_samples;
use mca_cueing::report::SixDofRunReport;
use mca_cueing::scenario::ReadOptions;
use mca_cueing::sixdof::{SixDofRun, ValidatedSixDof, build_config};
use mca_cueing::sixdof_bench;
use mca_cueing::summary;
use mca_cueing::{Channel, MotionScenario, WashoutConfig};
use mca_tuning::sixdof_comparison::SixDofComparison;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Memory per sample of a 6-DoF recording being read (bytes): the longitudinal reader's
/// [`cost::SCENARIO_BYTES`] for four columns, scaled to the ten of the 6-DoF reader.
const MOTION_SAMPLE_BYTES: f64 = cost::SCENARIO_BYTES * 2.5;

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

/// What a 6-DoF `mca simulate` runs (built from its flags, [`crate::platform`]).
#[derive(Debug)]
pub(crate) struct SixSimulate {
    pub(crate) scenario: SixDrive,
    pub(crate) config: SixConfigSource,
    /// Cueing algorithm of every channel: the MPC or the classical washout.
    pub(crate) algorithm: AlgorithmArg,
    /// TOML file with the washout filter's parameters (docs/washout.md), used on every channel
    /// (no tilt on the vertical and yaw channels); only with `--algorithm washout`.
    pub(crate) washout_config: Option<PathBuf>,
    /// Do not write the SVG sheets.
    pub(crate) no_plots: bool,
    /// Write the default 6-DoF configuration as TOML to FILE (never over an existing file)
    /// and exit.
    pub(crate) write_config: Option<PathBuf>,
    /// Run even if the estimated cost exceeds 1 GB of memory or 60 s.
    pub(crate) allow_expensive: bool,
    /// Replace the results an earlier run left in the output directory.
    pub(crate) force: bool,
    /// Output directory (created if missing; refused if it holds results, unless --force).
    pub(crate) out: Option<PathBuf>,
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
        (!matches!(self.scenario.as_str(), "builtin" | "builtin-lap"))
            .then(|| PathBuf::from(&self.scenario))
    }

    /// Read the drive at `dt` (bounded by `--max-samples`), print the reader's warnings and
    /// truncate it to `--samples`.
    fn load(&self, dt: f64, allow_expensive: bool) -> Result<MotionScenario> {
        if self.samples.is_some_and(|n| n < 2) {
            bail!("--samples must be ≥ 2");
        }
        let s = match self.scenario.as_str() {
            "builtin-lap" => {
                let n = check_lap_samples(dt, self.read.max_samples)?;
                if n as f64 * MOTION_SAMPLE_BYTES > cost::MAX_BYTES && !allow_expensive {
                    bail!(
                        "refusing to start: the built-in lap at dt = {dt} s has {n} samples ({} \
                         to hold); use a larger dt, or pass --allow-expensive",
                        cost::fmt_bytes(n as f64 * MOTION_SAMPLE_BYTES)
                    );
                }
                MotionScenario::builtin_lap(dt)?
            }
            "builtin" => MotionScenario::from_longitudinal(&self.read.load(
                "builtin",
                dt,
                allow_expensive,
            )?),
            path => {
                let opts = ReadOptions::default()
                    .with_max_samples(self.read.max_samples)
                    .with_max_gap(self.read.max_gap);
                opts.validate()?;
                let bytes = self.read.max_samples as f64 * MOTION_SAMPLE_BYTES;
                if bytes > cost::MAX_BYTES && !allow_expensive {
                    bail!(
                        "refusing to start: --max-samples {} lets the recording take up to {} \
                         before any check; pass --allow-expensive as well",
                        self.read.max_samples,
                        cost::fmt_bytes(bytes)
                    );
                }
                let s = MotionScenario::from_csv_path_with(path, dt, &opts)?;
                for w in s.warnings() {
                    eprintln!("warning: scenario {}: {w}", s.name());
                }
                s
            }
        };
        Ok(match self.samples {
            Some(n) => s.truncated(n)?,
            None => s,
        })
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

/// The washout of `path` (or the default), validated, with the scaling every channel's loop
/// uses (the reference the washout is measured against).
fn washout_config(path: Option<&Path>, cfg: &ValidatedSixDof) -> Result<WashoutConfig> {
    let w = match path {
        Some(p) => crate::read_washout_config(p)?,
        None => WashoutConfig::default(),
    };
    let what = path.map_or("the default washout".to_string(), |p| {
        format!("--washout-config {}", p.display())
    });
    w.validate().with_context(|| what.clone())?;
    cfg.check_washout_scaling(&w, &what)?;
    Ok(w)
}

/// Run the 6-DoF MPC (`washout: None`) or washout over `scenario`, counting steps on `status`;
/// the run and the set-up time (ms).
fn run_algorithm(
    cfg: &ValidatedSixDof,
    washout: Option<&WashoutConfig>,
    scenario: &MotionScenario,
    status: &Status,
    who: &str,
) -> Result<(SixDofRun, f64)> {
    match washout {
        None => {
            let l = cfg.channel(Channel::Longitudinal);
            status.set(format!(
                "{who}: setting up the 4 channel MPCs (Np={}, Nc={})",
                l.np(),
                l.nc()
            ));
            let mut count = status.steps(format!("{who}: MPC 6-DoF step"));
            Ok(sixdof_bench::run_mpc(cfg, scenario, &mut count)?)
        }
        Some(w) => {
            status.set(format!(
                "{who}: washout 6-DoF over {} samples",
                scenario.len()
            ));
            Ok(sixdof_bench::run_washout(cfg, w, scenario)?)
        }
    }
}

/// What a 6-DoF run needed to stay safe, reported on stderr per channel and for the pose
/// checks; the most severe exit status.
fn report(run: &SixDofRun, who: &str, samples: usize) -> i32 {
    let mut code = status::OK;
    for c in Channel::ALL {
        code = status::worst(
            code,
            Safety::of(run.metrics(c)).report(&format!("{who} ({c} channel)"), samples),
        );
    }
    let pose = Safety {
        workspace: run.cartesian_violations,
        legs: run.leg_violations,
        ..Safety::default()
    };
    status::worst(code, pose.report(&format!("{who} (pose)"), samples))
}

/// Every file `simulate --channels all` can write (the SVGs also with `--no-plots`: `--force` replaces an
/// earlier run's results as a whole, and without it they count as results).
fn simulate6_files() -> Vec<String> {
    let mut v: Vec<String> = Channel::ALL
        .iter()
        .map(|c| format!("trajectory-{c}.csv"))
        .collect();
    v.push("pose.csv".into());
    v.push("metrics.json".into());
    v.extend(Channel::ALL.iter().map(|c| format!("sensations-{c}.svg")));
    v
}

/// The files of `simulate --channels all`: the trajectories, `pose.csv`, the plots (unless
/// `--no-plots`) and `metrics.json`.
fn write_simulate6(
    st: &mut output::Staging,
    a: &SixSimulate,
    cfg: &ValidatedSixDof,
    wcfg: Option<&WashoutConfig>,
    scenario: &MotionScenario,
    (run, setup_ms): (&SixDofRun, f64),
    status: &Status,
) -> Result<()> {
    for c in Channel::ALL {
        status.set(format!("simulate: writing trajectory-{c}.csv"));
        let mut w = st.create(&format!("trajectory-{c}.csv"))?;
        run.trajectory(c).write_csv(&mut w)?;
        w.flush()?;
    }
    status.set("simulate: writing pose.csv");
    {
        let mut w = st.create("pose.csv")?;
        run.write_pose_csv(&mut w)?;
        w.flush()?;
    }
    if !a.no_plots {
        status.set("simulate: writing the plots");
        for c in Channel::ALL {
            let path = st.path(&format!("sensations-{c}.svg"));
            let limits = Some(cfg.channel(c).limits().into());
            plots::channel_sensations(&path, c, &[plots::Run::new(run.trajectory(c))], limits)?;
        }
    }
    let report = SixDofRunReport::new(a.algorithm, cfg, wcfg, scenario, run, setup_ms);
    std::fs::write(
        st.path("metrics.json"),
        serde_json::to_string_pretty(&report)?,
    )?;
    Ok(())
}

/// `mca simulate` of the four channels.
pub(crate) fn run_simulate(a: SixSimulate) -> Result<i32> {
    if let Some(p) = &a.write_config {
        return crate::platform::write_default_config(p, crate::platform::Platform::SixDof);
    }
    let Some(out) = a.out.as_deref() else {
        bail!("--out is required");
    };
    output::install_interrupt(OnInterrupt::Exit)?;
    if a.washout_config.is_some() && a.algorithm != AlgorithmArg::Washout {
        bail!("--washout-config is only used with --algorithm washout");
    }
    let cfg = a.config.build()?;
    let wcfg = match a.algorithm {
        AlgorithmArg::Washout => Some(washout_config(a.washout_config.as_deref(), &cfg)?),
        AlgorithmArg::Mpc => None,
    };
    let scenario_path = a.scenario.path();
    let inputs = run_inputs(
        a.config.inputs(),
        scenario_path.as_deref(),
        a.washout_config.as_deref(),
    );
    let files = simulate6_files();
    let names: Vec<&str> = files.iter().map(String::as_str).collect();
    output::check(out, &names, &inputs, a.force)?;
    let scenario = a.scenario.load(cfg.dt(), a.allow_expensive)?;
    let n = scenario.len();
    match &wcfg {
        None => cost::six_dof_mpc_of(&cfg, n, cost::SixOutputs::files(!a.no_plots)),
        Some(_) => cost::six_dof_washout(n, cost::SixOutputs::files(!a.no_plots)),
    }
    .check(a.allow_expensive)?;
    let mut st = output::prepare(out, &names, &inputs, a.force)?;

    let status = Status::new("simulate: setting up");
    let ticker = status.ticker();
    let (run, setup_ms) = run_algorithm(&cfg, wcfg.as_ref(), &scenario, &status, "simulate")?;
    write_simulate6(
        &mut st,
        &a,
        &cfg,
        wcfg.as_ref(),
        &scenario,
        (&run, setup_ms),
        &status,
    )?;
    st.commit()?;
    drop(ticker);
    let washout = a.algorithm == AlgorithmArg::Washout;
    print!(
        "{}",
        summary::simulate_summary(washout, &cfg, &scenario, &run, out)
    );
    Ok(report(&run, "simulate", n))
}

/// The files `compare --channels all` writes.
const COMPARE6_FILES: [&str; 2] = ["compare6.md", "compare6.json"];

/// `mca compare --channels all`.
pub(crate) fn run_compare(a: SixCompare) -> Result<i32> {
    output::install_interrupt(OnInterrupt::Exit)?;
    let cfg = a.config.build()?;
    let wcfg = washout_config(a.washout_config.as_deref(), &cfg)?;
    let scenario_path = a.scenario.path();
    let inputs = run_inputs(
        a.config.inputs(),
        scenario_path.as_deref(),
        a.washout_config.as_deref(),
    );
    output::check(&a.out, &COMPARE6_FILES, &inputs, a.force)?;
    let scenario = a.scenario.load(cfg.dt(), a.allow_expensive)?;
    let n = scenario.len();
    let mut e = cost::six_dof_mpc_of(&cfg, n, cost::SixOutputs::Summary);
    e.seconds += cost::six_dof_washout(n, cost::SixOutputs::Summary).seconds;
    e.detail.push_str(", and 4 channel washout filters");
    e.check(a.allow_expensive)?;
    let mut st = output::prepare(&a.out, &COMPARE6_FILES, &inputs, a.force)?;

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
