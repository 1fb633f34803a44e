//! `mca omct`: the Objective Motion Cueing Test of the MPC (with any reference predictors) and
//! the classical washout — gain, phase, distortion and limit activity of every test at every
//! frequency ([`mca_tuning::omct`]) on the longitudinal, lateral, vertical and yaw channels of
//! `--config` (a longitudinal configuration for the longitudinal channel, or a 6-DoF one); writes
//! `omct.csv`, `omct.json` and one Bode sheet per test (`<test>.svg`, one line per algorithm).
//! See `docs/omct.md`.

use crate::cost;
use crate::cost::Check;
use crate::output::{self, Input};
use crate::progress::Status;
use crate::status::{self, Safety};
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use mca_cueing::config::WashoutConfig;
use mca_cueing::sixdof::{LimitsMode, SixDofConfig, ValidatedSixDof};
use mca_cueing::{Channel, CueingConfig, ReferenceMode, SolverKind, ValidatedConfig};
use mca_tuning::omct::{
    AlgorithmReport, Axis, Omct, OmctFile, OmctReport, OmctSettings, OmctTest, TestReport,
};
use mca_tuning::omct_plan::{self, OmctLine};
use mca_tuning::omct_report;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Which algorithms `mca omct` measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AlgorithmsArg {
    /// The MPC-based MCA (once per `--reference`).
    Mpc,
    /// The classical washout filter.
    Washout,
    /// Both (default).
    Both,
}

/// `mca omct` arguments.
#[derive(Args, Debug)]
pub struct OmctArgs {
    /// The algorithms to test; `both` puts the MPC and the washout on one sheet per test.
    #[arg(long, value_enum, default_value = "both")]
    pub algorithm: AlgorithmsArg,
    /// The channels to test, comma-separated or repeated. Default: all four.
    ///
    /// Their tests: longitudinal: surge, pitch, pitch-to-surge, surge-to-pitch; lateral: sway,
    /// roll, roll-to-sway, sway-to-roll; vertical: heave; yaw: yaw.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub channels: Vec<Channel>,
    /// MPC configuration (TOML): a longitudinal one (docs/cueing.md) for the longitudinal
    /// channel — the others take `SixDofConfig::default()`'s tables — or a 6-DoF one
    /// (docs/six-dof.md; every top-level table a channel) for every channel. It also gives the
    /// closed loop every algorithm runs in on each channel (dt, vestibular models, limits).
    /// Default: `CueingConfig::default()` and `SixDofConfig::default()`.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Washout configuration (TOML, docs/washout.md). Default: `WashoutConfig::default()`.
    #[arg(long, value_name = "FILE")]
    pub washout_config: Option<PathBuf>,
    /// Reference over the MPC's horizon; comma-separated or repeated for one MPC line each
    /// (e.g. `constant,vehicle`). Default: the configuration's. `preview` reads each input Np
    /// samples ahead (offline; about 30× slower per step).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub reference: Vec<ReferenceMode>,
    /// QP backend of the MPC (default: the configuration's).
    #[arg(long, value_enum)]
    pub solver: Option<SolverKind>,
    /// Frequencies (rad/s), comma-separated, strictly increasing. Default: the twelve OMCT
    /// frequencies 10^(-1+0.2k), k = 0..11 (0.1 … 15.85 rad/s).
    #[arg(long, value_name = "W1,W2,…", value_delimiter = ',')]
    pub frequencies: Vec<f64>,
    /// Amplitude of the vehicle specific force of the surge runs (m/s²).
    #[arg(long, value_name = "M/S2", default_value_t = OmctSettings::default().surge_amplitude)]
    pub surge_amplitude: f64,
    /// Amplitude of the vehicle pitch angle of the pitch runs (rad).
    #[arg(long, value_name = "RAD", default_value_t = OmctSettings::default().pitch_amplitude)]
    pub pitch_amplitude: f64,
    /// Amplitude of the vehicle lateral specific force of the sway runs (m/s²).
    #[arg(long, value_name = "M/S2", default_value_t = OmctSettings::default().sway_amplitude)]
    pub sway_amplitude: f64,
    /// Amplitude of the vehicle roll angle of the roll runs (rad).
    #[arg(long, value_name = "RAD", default_value_t = OmctSettings::default().roll_amplitude)]
    pub roll_amplitude: f64,
    /// Amplitude of the vehicle vertical acceleration of the heave runs (m/s²).
    #[arg(long, value_name = "M/S2", default_value_t = OmctSettings::default().heave_amplitude)]
    pub heave_amplitude: f64,
    /// Amplitude of the vehicle yaw angle of the yaw runs (rad).
    #[arg(long, value_name = "RAD", default_value_t = OmctSettings::default().yaw_amplitude)]
    pub yaw_amplitude: f64,
    /// Run even if the estimated cost exceeds 1 GB of memory or 60 s.
    #[arg(long)]
    pub allow_expensive: bool,
    /// Replace the results an earlier `mca omct` left in the output directory.
    #[arg(long)]
    pub force: bool,
    /// Output directory (created if missing; refused if it holds results, unless --force).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// The files `mca omct` can write (a sheet per test of every channel; a run writes those of
/// the channels it tests, and `--force` replaces all of them).
fn files() -> Vec<String> {
    let mut f = vec!["omct.csv".to_string(), "omct.json".to_string()];
    f.extend(OmctTest::ALL.iter().map(|t| format!("{}.svg", t.id())));
    f
}

/// The validated configuration of a 6-DoF channel `c` (not the longitudinal one, which comes
/// from `--config`).
fn of_six(
    six: Option<&mca_cueing::sixdof::ValidatedSixDof>,
    c: Channel,
) -> Result<ValidatedConfig> {
    six.map(|v| v.channel(c).clone())
        .with_context(|| format!("the {c} channel needs the 6-DoF configuration"))
}

/// The configurations `mca omct` reads: a 6-DoF `--config` configures every channel, a
/// longitudinal one the longitudinal channel.
struct Configs<'a> {
    /// `--config` if it is a 6-DoF configuration.
    six_file: Option<&'a PathBuf>,
    /// `--config` if it is a longitudinal configuration.
    long_file: Option<&'a PathBuf>,
    /// The 6-DoF configuration (`--solver` applied).
    six: SixDofConfig,
    /// The longitudinal configuration (`--solver` applied).
    base: CueingConfig,
    /// The channels tested, sorted.
    channels: Vec<Channel>,
}

impl<'a> Configs<'a> {
    fn read(a: &'a OmctArgs, channels: Vec<Channel>) -> Result<Self> {
        let longitudinal = channels.contains(&Channel::Longitudinal);
        let six_file = match &a.config {
            Some(p) if crate::platform::is_six_dof_config(p)? => Some(p),
            _ => None,
        };
        let long_file = a.config.as_ref().filter(|_| six_file.is_none());
        if !longitudinal && long_file.is_some() {
            bail!(
                "--config is a longitudinal configuration, for the longitudinal channel, which \
                 --channels leaves out (a 6-DoF configuration configures every channel)"
            );
        }
        let mut six = match six_file {
            Some(p) => SixDofConfig::from_toml_path(p)?,
            None => SixDofConfig::default(),
        };
        let mut base = match (long_file, six_file) {
            (Some(p), _) => crate::read_config(p, None)?,
            (None, Some(_)) => six[Channel::Longitudinal].clone(),
            (None, None) => CueingConfig::default(),
        };
        if let Some(s) = a.solver {
            base.solver = s;
        }
        if let Some(s) = a.solver {
            for c in Channel::ALL {
                six.get_mut(c).solver = s;
            }
        }
        Ok(Self {
            six_file,
            long_file,
            six,
            base,
            channels,
        })
    }

    fn longitudinal(&self) -> bool {
        self.channels.contains(&Channel::Longitudinal)
    }

    fn six_dof_wanted(&self) -> bool {
        self.legs() || self.channels.iter().any(|&c| c != Channel::Longitudinal)
    }

    /// `--config` is a 6-DoF configuration with `limits = "legs"`: every channel is measured
    /// on the whole platform (`mca_tuning::omct_six`).
    fn legs(&self) -> bool {
        self.six_file.is_some() && self.six.limits == LimitsMode::Legs
    }

    fn six_what(&self) -> String {
        self.six_file
            .map_or("the default 6-DoF configuration".into(), |p| {
                format!("--config {}", p.display())
            })
    }

    fn config_what(&self) -> String {
        self.six_file
            .or(self.long_file)
            .map_or("the default configuration".into(), |p| {
                format!("--config {}", p.display())
            })
    }

    /// The validated configuration of every channel tested, in `channels` order, from the
    /// longitudinal configuration `long` and the 6-DoF one `six` (validated together: their box
    /// is certified as one).
    fn validate(&self, long: &CueingConfig, six: &SixDofConfig) -> Result<Vec<ValidatedConfig>> {
        let six_valid = if self.six_dof_wanted() {
            Some(six.validate().with_context(|| self.six_what())?)
        } else {
            None
        };
        let mut loops = Vec::new();
        for &c in &self.channels {
            loops.push(match c {
                Channel::Longitudinal if !self.legs() => {
                    long.validate().with_context(|| self.config_what())?
                }
                c => of_six(six_valid.as_ref(), c)?,
            });
        }
        Ok(loops)
    }

    /// The configurations of every channel tested with the reference `r` (each channel's
    /// fields not defined for it turned off, said on stderr).
    fn with_reference(&self, r: ReferenceMode) -> Result<Vec<ValidatedConfig>> {
        let mut six_r = self.six.clone();
        let mut long_r = self.base.clone();
        let mut notes = Vec::new();
        for &c in &self.channels {
            let slot = if c == Channel::Longitudinal {
                &mut long_r
            } else {
                six_r.get_mut(c)
            };
            let (cfg, off) = slot.clone().with_reference(r);
            if !off.is_empty() {
                notes.push(format!("{c}: {}", off.join(", ")));
            }
            *slot = cfg;
        }
        if !notes.is_empty() {
            eprintln!(
                "note: --reference {}: turned off (not defined for this reference \
                 mode): {}",
                r.as_str(),
                notes.join("; ")
            );
        }
        self.validate(&long_r, &six_r)
    }
}

/// The channels of `--channels` (default all four), sorted; one given twice is refused.
fn channels_of(given: &[Channel]) -> Result<Vec<Channel>> {
    let mut channels: Vec<Channel> = Vec::new();
    for &c in given {
        if channels.contains(&c) {
            bail!("--channels {c} is given twice");
        }
        channels.push(c);
    }
    if channels.is_empty() {
        channels = Channel::ALL.to_vec();
    }
    channels.sort();
    Ok(channels)
}

/// One MPC line per `--reference` (one with the configurations' own if none is given).
fn mpc_lines(a: &OmctArgs, cf: &Configs<'_>, loops: &[ValidatedConfig]) -> Result<Vec<OmctLine>> {
    let refs: Vec<Option<ReferenceMode>> = if a.reference.is_empty() {
        vec![None]
    } else {
        a.reference.iter().map(|&r| Some(r)).collect()
    };
    let mut lines = Vec::new();
    for (i, &r) in refs.iter().enumerate() {
        if refs[..i].contains(&r) {
            bail!(
                "--reference {} is given twice",
                r.map_or("", ReferenceMode::as_str)
            );
        }
        let cfgs = match r {
            None => loops.to_vec(),
            Some(r) => cf.with_reference(r)?,
        };
        lines.push(OmctLine::mpc(cfgs)?);
    }
    Ok(lines)
}

/// The lines of a `limits = "legs"` configuration ([`OmctLine::legs`]): its 6-DoF MPC on the
/// whole platform, and beside it the box MPC ([`omct_plan::legs_box_default`]).
fn legs_lines(cf: &Configs<'_>) -> Result<(Vec<OmctLine>, ValidatedSixDof)> {
    let six = cf.six.validate().with_context(|| cf.six_what())?;
    let l = six.channel(Channel::Longitudinal);
    let boxed = omct_plan::legs_box_default(&cf.six, (l.np(), l.nc()))
        .validate()
        .context("the box default at the legs configuration's horizons")?;
    let lines = OmctLine::legs(&six, &boxed, &cf.channels).to_vec();
    Ok((lines, six))
}

/// The OMCT settings of the flags.
fn settings_of(a: &OmctArgs) -> OmctSettings {
    let mut settings = OmctSettings {
        surge_amplitude: a.surge_amplitude,
        pitch_amplitude: a.pitch_amplitude,
        sway_amplitude: a.sway_amplitude,
        roll_amplitude: a.roll_amplitude,
        heave_amplitude: a.heave_amplitude,
        yaw_amplitude: a.yaw_amplitude,
        ..OmctSettings::default()
    };
    if !a.frequencies.is_empty() {
        settings.frequencies = a.frequencies.clone();
    }
    settings
}

/// One OMCT per channel tested; their sample times must agree.
fn omcts_of(loops: &[ValidatedConfig], settings: &OmctSettings) -> Result<Vec<Omct>> {
    let omcts: Vec<Omct> = loops
        .iter()
        .map(|l| Omct::new(l, settings.clone()))
        .collect::<Result<_, _>>()?;
    if let Some(l) = loops.iter().find(|l| l.dt() != loops[0].dt()) {
        bail!(
            "the {} channel's dt = {} s differs from the {} channel's {} s (a longitudinal \
             --config tests the other channels with their 6-DoF defaults, which share one \
             sample time: keep their dt, or give a 6-DoF --config with one dt for every channel)",
            l.channel(),
            l.dt(),
            loops[0].channel(),
            loops[0].dt()
        );
    }
    Ok(omcts)
}

/// `mca omct`.
pub fn run(a: OmctArgs) -> Result<i32> {
    output::install_interrupt(output::OnInterrupt::Exit)?;
    let mut inputs: Vec<Input<'_>> = Vec::new();
    if let Some(p) = &a.config {
        inputs.push(("--config", p));
    }
    if let Some(p) = &a.washout_config {
        inputs.push(("--washout-config", p));
    }
    let names = files();
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    output::check(&a.out, &name_refs, &inputs, a.force)?;

    let mpc_wanted = a.algorithm != AlgorithmsArg::Washout;
    let washout_wanted = a.algorithm != AlgorithmsArg::Mpc;
    if !mpc_wanted && !a.reference.is_empty() {
        bail!("--reference applies to the MPC; it is not used with --algorithm washout");
    }
    if !washout_wanted && a.washout_config.is_some() {
        bail!("--washout-config is not used with --algorithm mpc");
    }
    let cf = Configs::read(&a, channels_of(&a.channels)?)?;
    // The closed loop of every channel tested, in `channels` order.
    let loops = cf.validate(&cf.base, &cf.six)?;
    if cf.legs() && !a.reference.is_empty() {
        bail!(
            "--reference is not supported with a limits = \"legs\" configuration (its MPC is \
             measured as configured, one coupled QP); set the reference in the file"
        );
    }
    let (mut lines, legs_six) = if cf.legs() {
        let (l, six) = legs_lines(&cf)?;
        (if mpc_wanted { l } else { Vec::new() }, Some(six))
    } else if mpc_wanted {
        (mpc_lines(&a, &cf, &loops)?, None)
    } else {
        (Vec::new(), None)
    };
    let wcfg = match &a.washout_config {
        Some(p) => crate::read_washout_config(p)?,
        None => WashoutConfig::default(),
    };
    if washout_wanted {
        lines.push(washout_line(&a, &wcfg, legs_six)?);
    }
    let omcts = omcts_of(&loops, &settings_of(&a))?;
    omct_plan::estimate(&omcts, &lines, cost::threads()).check(a.allow_expensive)?;
    let mut st = output::prepare(&a.out, &name_refs, &inputs, a.force)?;

    let (reports, elapsed) = measure(&omcts, &lines)?;
    let axes: Vec<Axis> = omcts.iter().flat_map(|o| o.axes()).collect();
    let code = safety(&reports);
    let tests: Vec<OmctTest> = OmctTest::ALL
        .into_iter()
        .filter(|t| cf.channels.contains(&t.channel()))
        .collect();

    let texts = measured(&reports);
    std::fs::write(st.path("omct.csv"), omct_report::omct_csv(&texts))?;
    write_json(
        &mut st,
        &a,
        &cf,
        &wcfg,
        (&omcts[0], &loops[0]),
        (&tests, &reports, elapsed),
        code,
    )?;
    // Bode sheets.
    let series: Vec<(&str, &OmctReport)> = texts.iter().map(|m| (m.label, m.report)).collect();
    for &test in &tests {
        mca_plot::bode(&st.path(&format!("{}.svg", test.id())), test, &series)?;
    }
    st.commit()?;

    let of = omct_report::SummaryOf {
        channels: &cf.channels,
        tests: &tests,
        settings: omcts[0].settings(),
        axes: &axes,
        elapsed,
        out: &a.out,
    };
    print!("{}", omct_report::summary(&texts, &of));
    Ok(code)
}

/// The washout's line: the validated `wcfg` on the channel loops, or on the legs platform
/// `legs_six` when the configuration is `limits = "legs"`.
fn washout_line(
    a: &OmctArgs,
    wcfg: &WashoutConfig,
    legs_six: Option<ValidatedSixDof>,
) -> Result<OmctLine> {
    let w = wcfg.validate().with_context(|| match &a.washout_config {
        Some(p) => format!("--washout-config {}", p.display()),
        None => "the default washout".into(),
    })?;
    Ok(OmctLine::washout(w, legs_six))
}

/// `omct.json`: the command, channels, configurations, settings, tests and every algorithm's
/// report.
fn write_json(
    st: &mut output::Staging,
    a: &OmctArgs,
    cf: &Configs<'_>,
    wcfg: &WashoutConfig,
    (omct, first_loop): (&Omct, &ValidatedConfig),
    (tests, reports, elapsed): (&[OmctTest], &[Measured<'_>], f64),
    code: i32,
) -> Result<()> {
    let json = OmctFile {
        command: &std::env::args().skip(1).collect::<Vec<_>>(),
        channels: cf.channels.iter().map(|c| c.name()).collect(),
        config_file: cf.long_file.map(|p| p.display().to_string()),
        config: cf.longitudinal().then(|| cf.base.to_toml_string()),
        six_dof_config_file: cf.six_file.map(|p| p.display().to_string()),
        six_dof_config: cf.six_dof_wanted().then(|| cf.six.to_toml_string()),
        washout_config_file: a.washout_config.as_ref().map(|p| p.display().to_string()),
        washout_config: (a.algorithm != AlgorithmsArg::Mpc).then(|| wcfg.to_toml_string()),
        settings: omct.settings(),
        dt: first_loop.dt(),
        tests: tests.iter().map(|&t| TestReport::of(t)).collect(),
        algorithms: reports
            .iter()
            .map(|(line, r, secs)| AlgorithmReport::new(&line.label, line.mpc_configs(), r, *secs))
            .collect(),
        wall_seconds: elapsed,
        exit_status: code,
    };
    let json = mca_tuning::report_json("omct.json", &json)?;
    std::fs::write(st.path("omct.json"), serde_json::to_string_pretty(&json)?)?;
    Ok(())
}

/// An algorithm measured: its line, report and wall time (s).
type Measured<'a> = (&'a OmctLine, OmctReport, f64);

/// Measure every algorithm of `lines` on every channel of `omcts`: its report and wall time
/// each, and the total wall time.
fn measure<'a>(omcts: &[Omct], lines: &'a [OmctLine]) -> Result<(Vec<Measured<'a>>, f64)> {
    let status = Status::new("omct: starting");
    let ticker = status.ticker();
    let axes: usize = omcts.iter().map(|o| o.axes().count()).sum();
    let runs_per_line = axes * omcts[0].settings().frequencies.len();
    let total = runs_per_line * lines.len();
    let started = AtomicUsize::new(0);
    let start = std::time::Instant::now();
    let mut reports: Vec<Measured<'a>> = Vec::new();
    for line in lines {
        let t0 = std::time::Instant::now();
        let progress = || {
            let k = started.fetch_add(1, Ordering::Relaxed) + 1;
            status.set(format!("omct: {}: {k}/{total} runs started", line.label));
        };
        let report = line
            .measure(omcts, progress)
            .with_context(|| format!("OMCT of {}", line.label))?;
        reports.push((line, report, t0.elapsed().as_secs_f64()));
    }
    let elapsed = start.elapsed().as_secs_f64();
    drop(ticker);

    Ok((reports, elapsed))
}

/// Safety (the exit status, each condition said on stderr) and linearity, per algorithm.
fn safety(reports: &[Measured<'_>]) -> i32 {
    let mut code = status::OK;
    for (line, r, _) in reports {
        let sum = |f: fn(&mca_tuning::omct::OmctRun) -> usize| r.runs.iter().map(f).sum();
        let safety = Safety {
            workspace: sum(|x| x.workspace_violations),
            legs: sum(|x| x.leg_violations),
            infeasible: sum(|x| x.infeasible_steps),
            envelope: sum(|x| x.envelope_steps),
            implausible: sum(|x| x.implausible_samples),
        };
        let steps: usize = r.runs.iter().map(|x| x.plan.samples()).sum();
        code = status::worst(code, safety.report(&format!("omct: {}", line.label), steps));
        let m = omct_report::Measured {
            label: &line.label,
            report: r,
            seconds: 0.0,
        };
        if let Some(w) = omct_report::limit_warning(&m) {
            eprintln!("{w}");
        }
    }

    code
}

/// The reports as the text reports see them.
fn measured<'a>(reports: &'a [Measured<'_>]) -> Vec<omct_report::Measured<'a>> {
    reports
        .iter()
        .map(|(line, r, secs)| omct_report::Measured {
            label: &line.label,
            report: r,
            seconds: *secs,
        })
        .collect()
}
