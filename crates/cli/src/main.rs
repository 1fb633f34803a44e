//! The `mca` command: simulate the MPC-based motion cueing algorithm, benchmark its QPs and
//! export them for peer solvers. See `docs/cli.md`.

mod npy;
mod plots;
mod study;
mod tune;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};
use mca_cueing::{
    CueingAlgorithm, CueingConfig, MpcCueing, ReferenceMode, Scenario, SolverKind, ValidatedConfig,
    metrics::TimingStats, simulate,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    name = "mca",
    version,
    about = "Model-predictive motion cueing: simulate, benchmark and export the MPC-based MCA"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the MCA in closed loop over a scenario; write trajectory.csv, metrics.json and SVG plots.
    Simulate(SimulateArgs),
    /// Time the per-step QP (bounds and g filled, QP solved) on the real MCA plant and built-in drive.
    BenchQp(BenchArgs),
    /// Export the QPs a closed-loop run solved as NumPy .npy files for peer solvers.
    ExportQp(ExportArgs),
    /// Tune the horizons (Np, Nc) with BOA or GA, or evaluate the trial-and-error pair (300, 3).
    Tune(tune::TuneArgs),
    /// Reproduce the paper's study: seeded GA and BOA runs, Tables III–IV, Figs. 2–7.
    Study(study::StudyArgs),
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum SolverArg {
    /// The workspace's dense dual active-set solver.
    Native,
    /// The Clarabel interior-point solver.
    Clarabel,
}

impl From<SolverArg> for SolverKind {
    fn from(s: SolverArg) -> Self {
        match s {
            SolverArg::Native => SolverKind::Native,
            SolverArg::Clarabel => SolverKind::Clarabel,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ReferenceArg {
    /// Hold the current reference over the horizon (causal, default).
    Constant,
    /// Read the future reference from the recording (offline).
    Preview,
}

impl From<ReferenceArg> for ReferenceMode {
    fn from(r: ReferenceArg) -> Self {
        match r {
            ReferenceArg::Constant => ReferenceMode::Constant,
            ReferenceArg::Preview => ReferenceMode::Preview,
        }
    }
}

/// Options shared by the commands that build a controller.
#[derive(Args, Debug, Clone)]
struct ControllerArgs {
    /// TOML configuration file (see docs/cueing.md); flags given here override it.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// QP backend (default: the configuration's, else native).
    #[arg(long, value_enum)]
    solver: Option<SolverArg>,
    /// Reference over the prediction horizon (default: the configuration's, else constant).
    #[arg(long, value_enum)]
    reference: Option<ReferenceArg>,
}

#[derive(Args, Debug)]
struct SimulateArgs {
    /// `builtin` for the built-in 35 s drive, or a CSV file with columns t,a_x,w_pitch[,theta].
    #[arg(long, default_value = "builtin")]
    scenario: String,
    /// Prediction horizon Np (default: the configuration's, else 570).
    #[arg(long)]
    np: Option<usize>,
    /// Control horizon Nc (default: the configuration's, else 18).
    #[arg(long)]
    nc: Option<usize>,
    #[command(flatten)]
    controller: ControllerArgs,
    /// Cueing algorithm: the MPC-based MCA or the classical washout filter (the baseline).
    #[arg(long, value_enum, default_value = "mpc")]
    algorithm: AlgorithmArg,
    /// TOML file with the washout filter's parameters (see docs/washout.md); only with
    /// `--algorithm washout`. Default: the published values.
    #[arg(long, value_name = "FILE")]
    washout_config: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum AlgorithmArg {
    /// The MPC-based motion cueing algorithm (the paper's).
    Mpc,
    /// The classical washout filter (Reid & Nahon), the field's baseline.
    Washout,
}

#[derive(Args, Debug)]
struct BenchArgs {
    /// Comma-separated horizons NPxNC.
    #[arg(long, default_value = "300x3,450x9,570x18,2000x200")]
    horizons: String,
    /// Closed-loop steps per horizon on the built-in drive (at most its 3501 samples).
    #[arg(long, default_value_t = 3501)]
    steps: usize,
    /// Print one JSON object per horizon instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    controller: ControllerArgs,
}

#[derive(Args, Debug)]
struct ExportArgs {
    /// Prediction horizon Np.
    #[arg(long)]
    np: usize,
    /// Control horizon Nc.
    #[arg(long)]
    nc: usize,
    /// Closed-loop steps to export (at most the 3501 samples of the built-in drive).
    #[arg(long, default_value_t = 500)]
    steps: usize,
    /// Export only the rows the solver works on (the output rows implied by others, which
    /// the MPC's exact presolve drops, left out): the same QPs with fewer rows.
    #[arg(long)]
    reduced: bool,
    #[command(flatten)]
    controller: ControllerArgs,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

fn main() {
    let cli = Cli::parse();
    let res = match cli.command {
        Command::Simulate(a) => cmd_simulate(a),
        Command::BenchQp(a) => cmd_bench(a),
        Command::ExportQp(a) => cmd_export(a),
        Command::Tune(a) => tune::run(a),
        Command::Study(a) => study::run(a),
    };
    if let Err(e) = res {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// Configuration from the file (or defaults) with the command-line overrides, validated.
fn build_config(
    c: &ControllerArgs,
    np: Option<usize>,
    nc: Option<usize>,
) -> Result<ValidatedConfig> {
    let mut cfg = match &c.config {
        Some(p) => CueingConfig::from_toml_path(p)?,
        None => CueingConfig::default(),
    };
    if let Some(np) = np {
        cfg.np = np;
    }
    if let Some(nc) = nc {
        cfg.nc = nc;
    }
    if let Some(s) = c.solver {
        cfg.solver = s.into();
    }
    if let Some(r) = c.reference {
        cfg.reference = r.into();
    }
    Ok(cfg.validate()?)
}

fn load_scenario(spec: &str, dt: f64) -> Result<Scenario> {
    if spec == "builtin" {
        Ok(Scenario::builtin(dt)?)
    } else {
        Ok(Scenario::from_csv_path(spec, dt)?)
    }
}

/// Files are written into a hidden staging directory inside the output directory and moved into
/// place only when everything succeeded, so a failed run leaves no output that looks complete.
struct Staging {
    out: PathBuf,
    dir: PathBuf,
    files: Vec<String>,
    committed: bool,
}

impl Staging {
    fn new(out: &Path) -> Result<Self> {
        std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create output directory {}", out.display()))?;
        let dir = out.join(format!(".mca-partial-{}", std::process::id()));
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        Ok(Self {
            out: out.to_path_buf(),
            dir,
            files: Vec::new(),
            committed: false,
        })
    }
    fn path(&mut self, name: &str) -> PathBuf {
        self.files.push(name.to_string());
        self.dir.join(name)
    }
    fn create(&mut self, name: &str) -> Result<std::io::BufWriter<std::fs::File>> {
        let p = self.path(name);
        let f =
            std::fs::File::create(&p).with_context(|| format!("cannot create {}", p.display()))?;
        Ok(std::io::BufWriter::new(f))
    }
    fn commit(mut self) -> Result<()> {
        for f in &self.files {
            let dst = self.out.join(f);
            std::fs::rename(self.dir.join(f), &dst)
                .with_context(|| format!("cannot move {} into place", dst.display()))?;
        }
        self.committed = true;
        let _ = std::fs::remove_dir(&self.dir);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

fn cmd_simulate(a: SimulateArgs) -> Result<()> {
    let cfg = build_config(&a.controller, a.np, a.nc)?;
    let scenario = load_scenario(&a.scenario, cfg.dt())?;
    if a.washout_config.is_some() && a.algorithm != AlgorithmArg::Washout {
        anyhow::bail!("--washout-config is only used with --algorithm washout");
    }
    let sim = match a.algorithm {
        AlgorithmArg::Mpc => simulate(&cfg, &scenario)?,
        AlgorithmArg::Washout => {
            let wcfg = match &a.washout_config {
                Some(p) => mca_cueing::WashoutConfig::from_toml_path(p)?,
                None => mca_cueing::WashoutConfig::default(),
            };
            mca_cueing::simulate_washout(&cfg, &wcfg.validate()?, &scenario)?
        }
    };
    let algorithm = match a.algorithm {
        AlgorithmArg::Mpc => "mpc",
        AlgorithmArg::Washout => "washout",
    };
    let mut st = Staging::new(&a.out)?;
    {
        use std::io::Write;
        let mut w = st.create("trajectory.csv")?;
        sim.trajectory.write_csv(&mut w)?;
        w.flush()?;
    }
    let runs = [&sim.trajectory];
    plots::sensations(&st.path("sensations.svg"), &runs)?;
    plots::errors(&st.path("errors.svg"), &runs)?;
    plots::platform(&st.path("platform.svg"), &runs)?;
    let m = &sim.metrics;
    let json = serde_json::json!({
        "algorithm": algorithm,
        "scenario": scenario.name(),
        "samples": scenario.len(),
        "np": cfg.np(),
        "nc": cfg.nc(),
        "solver": cfg.solver().as_str(),
        "reference": cfg.reference().as_str(),
        "setup_ms": sim.setup_ms,
        "metrics": m,
        "config": cfg.config(),
    });
    std::fs::write(
        st.path("metrics.json"),
        serde_json::to_string_pretty(&json)?,
    )?;
    st.commit()?;
    let cc = |c: Option<f64>| c.map_or("n/a".into(), |v| format!("{v:.4}"));
    if a.algorithm == AlgorithmArg::Washout {
        println!(
            "{} ({} samples), classical washout filter",
            scenario.name(),
            scenario.len()
        );
    } else {
        println!(
            "{} ({} samples), Np={} Nc={}, {} solver, {} reference",
            scenario.name(),
            scenario.len(),
            cfg.np(),
            cfg.nc(),
            cfg.solver().as_str(),
            cfg.reference().as_str()
        );
    }
    println!(
        "RMSE w_hat {:.5} rad/s (CC {}), RMSE f_hat {:.5} m/s^2 (CC {})",
        m.rmse_w_hat,
        cc(m.cc_w_hat),
        m.rmse_f_hat,
        cc(m.cc_f_hat)
    );
    println!(
        "peak |x| {:.4} m ({:.0}%), |v| {:.4} m/s ({:.1}%), |theta| {:.4} rad ({:.0}%); violations {}, infeasible steps {}, hexapod leg violations {}",
        m.peak_x,
        100.0 * m.usage_x,
        m.peak_v,
        100.0 * m.usage_v,
        m.peak_theta,
        100.0 * m.usage_theta,
        m.workspace_violations,
        m.infeasible_steps,
        m.hexapod.as_ref().map_or(0, |h| h.violations)
    );
    println!(
        "step time median {:.1} us, p99 {:.1} us, max {:.1} us; wrote {}",
        m.step_us.median,
        m.step_us.p99,
        m.step_us.max,
        a.out.display()
    );
    Ok(())
}

fn parse_horizons(s: &str) -> Result<Vec<(usize, usize)>> {
    s.split(',')
        .map(|h| {
            let h = h.trim();
            let (np, nc) = h
                .split_once(['x', 'X'])
                .ok_or_else(|| anyhow!("--horizons: `{h}` is not of the form NPxNC"))?;
            let np: usize = np
                .parse()
                .map_err(|_| anyhow!("--horizons: bad Np `{np}` in `{h}`"))?;
            let nc: usize = nc
                .parse()
                .map_err(|_| anyhow!("--horizons: bad Nc `{nc}` in `{h}`"))?;
            Ok((np, nc))
        })
        .collect()
}

fn cmd_bench(a: BenchArgs) -> Result<()> {
    let horizons = parse_horizons(&a.horizons)?;
    if a.steps == 0 {
        bail!("--steps must be ≥ 1");
    }
    // Validate every horizon before running any.
    let cfgs: Vec<ValidatedConfig> = horizons
        .iter()
        .map(|&(np, nc)| build_config(&a.controller, Some(np), Some(nc)))
        .collect::<Result<_>>()?;
    let scenario = Scenario::builtin(cfgs[0].dt())?;
    let steps = a.steps.min(scenario.len());
    if !a.json {
        println!(
            "{:>6} {:>5} {:>5} {:>6} {:>6} {:>10} {:>10} {:>10} {:>10} {:>6}  ({} steps, {} solver, {} reference)",
            "Np",
            "Nc",
            "n",
            "m",
            "m_solv",
            "setup ms",
            "median us",
            "p99 us",
            "max us",
            "iters",
            steps,
            cfgs[0].solver().as_str(),
            cfgs[0].reference().as_str()
        );
    }
    for cfg in &cfgs {
        let t0 = Instant::now();
        let mut mpc = MpcCueing::new(cfg)?;
        if cfg.reference() == ReferenceMode::Preview {
            mpc.load_preview(&scenario)?;
        }
        let setup_ms = t0.elapsed().as_secs_f64() * 1e3;
        let mut times = Vec::with_capacity(steps);
        let mut iters = Vec::with_capacity(steps);
        for k in 0..steps {
            let s = scenario.sample(k);
            let t = Instant::now();
            mpc.step(&s)?;
            times.push(t.elapsed().as_secs_f64() * 1e6);
            iters.push(mpc.diagnostics().iterations as f64);
        }
        let ts = TimingStats::from_samples(&times);
        let it = TimingStats::from_samples(&iters);
        // rows the solver works on (the implied rows dropped by the MPC's presolve)
        let m_solver = mpc
            .kept_rows()
            .map_or(mpc.condensed().num_constraints(), |k| k.len());
        let (n, m) = (
            mpc.condensed().num_variables(),
            mpc.condensed().num_constraints(),
        );
        if a.json {
            println!(
                "{}",
                serde_json::json!({
                    "np": cfg.np(), "nc": cfg.nc(), "n": n, "m": m, "m_solver": m_solver,
                    "setup_ms": setup_ms, "median_us": ts.median, "p99_us": ts.p99,
                    "max_us": ts.max, "iterations_median": it.median,
                    "solver": cfg.solver().as_str(), "reference": cfg.reference().as_str(),
                    "steps": steps,
                })
            );
        } else {
            println!(
                "{:>6} {:>5} {:>5} {:>6} {:>6} {:>10.2} {:>10.2} {:>10.2} {:>10.2} {:>6}",
                cfg.np(),
                cfg.nc(),
                n,
                m,
                m_solver,
                setup_ms,
                ts.median,
                ts.p99,
                ts.max,
                it.median
            );
        }
    }
    Ok(())
}

fn cmd_export(a: ExportArgs) -> Result<()> {
    use std::io::Write;
    let cfg = build_config(&a.controller, Some(a.np), Some(a.nc))?;
    if a.steps == 0 {
        bail!("--steps must be ≥ 1");
    }
    let scenario = Scenario::builtin(cfg.dt())?;
    let steps = a.steps.min(scenario.len());
    let mut mpc = MpcCueing::new(&cfg)?;
    if cfg.reference() == ReferenceMode::Preview {
        mpc.load_preview(&scenario)?;
    }
    let n = mpc.condensed().num_variables();
    let m_full = mpc.condensed().num_constraints();
    let rows: Vec<usize> = match (a.reduced, mpc.kept_rows()) {
        (true, Some(k)) => k.to_vec(),
        _ => (0..m_full).collect(),
    };
    let m = rows.len();
    let (mut g, mut lo, mut hi, mut z) = (
        Vec::with_capacity(steps * n),
        Vec::with_capacity(steps * m),
        Vec::with_capacity(steps * m),
        Vec::with_capacity(steps * n),
    );
    let mut step_us = Vec::with_capacity(steps);
    let mut objective = Vec::with_capacity(steps);
    let mut infeasible = Vec::new();
    mpc.set_record_qp(true);
    for k in 0..steps {
        let s = scenario.sample(k);
        mpc.step(&s)?;
        let d = mpc.diagnostics();
        if d.infeasible {
            infeasible.push(k);
        }
        let (gk, lk, hk) = mpc.last_qp();
        g.extend_from_slice(gk);
        lo.extend(rows.iter().map(|&i| lk[i]));
        hi.extend(rows.iter().map(|&i| hk[i]));
        z.extend_from_slice(mpc.last_solution());
        objective.push(d.objective);
    }
    // Time the same closed loop again without recording: the recording fills `g, lo, hi`
    // explicitly, which the native solver's parametric fast path never needs. The run is
    // deterministic, so it solves exactly the QPs exported above.
    mpc.reset();
    mpc.set_record_qp(false);
    for k in 0..steps {
        let s = scenario.sample(k);
        let t = Instant::now();
        mpc.step(&s)?;
        step_us.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let h = mpc.condensed().h();
    let am = mpc.condensed().a();
    let hflat: Vec<f64> = (0..n * n).map(|k| h[(k / n, k % n)]).collect();
    let aflat: Vec<f64> = (0..m * n).map(|k| am[(rows[k / n], k % n)]).collect();
    let mut st = Staging::new(&a.out)?;
    let arrays: [(&str, &[f64], usize, Option<usize>); 8] = [
        ("H.npy", &hflat, n, Some(n)),
        ("A.npy", &aflat, m, Some(n)),
        ("g.npy", &g, steps, Some(n)),
        ("lo.npy", &lo, steps, Some(m)),
        ("hi.npy", &hi, steps, Some(m)),
        ("z.npy", &z, steps, Some(n)),
        ("step_us.npy", &step_us, steps, None),
        ("objective.npy", &objective, steps, None),
    ];
    for (name, data, rows, cols) in arrays {
        let mut w = st.create(name)?;
        npy::write_npy(&mut w, data, rows, cols)?;
        w.flush()?;
    }
    let meta = serde_json::json!({
        "problem": "min 0.5 z'Hz + g'z  s.t.  lo <= A z <= hi (one row of g, lo, hi, z per step)",
        "np": cfg.np(), "nc": cfg.nc(), "n": n, "m": m, "steps": steps,
        "m_full": m_full, "reduced": m < m_full,
        "rows": "A, lo, hi hold the rows of the full condensed problem listed in rows.json (all of them unless reduced)",
        "dt": cfg.dt(), "scenario": scenario.name(),
        "solver": cfg.solver().as_str(), "reference": cfg.reference().as_str(),
        "step_us": "wall-clock time of the whole controller step (reference, g/lo/hi filled, QP solved)",
        "infeasible_steps": infeasible,
        "config": cfg.config(),
    });
    std::fs::write(st.path("meta.json"), serde_json::to_string_pretty(&meta)?)?;
    std::fs::write(st.path("rows.json"), serde_json::to_string(&rows)?)?;
    st.commit()?;
    println!(
        "exported {steps} QPs (n = {n}, m = {m} of {m_full} rows) of Np={} Nc={} to {}",
        cfg.np(),
        cfg.nc(),
        a.out.display()
    );
    Ok(())
}
