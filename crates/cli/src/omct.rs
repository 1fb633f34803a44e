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
use crate::status::{self, Safety, SafetyReport};
use anyhow::{Result, bail};
use clap::Args;
use mca_cueing::config::WashoutConfig;
use mca_cueing::{Channel, ReferenceMode, SolverKind};
use mca_tuning::omct::{Axis, OmctReport, OmctSettings, OmctTest};
use mca_tuning::omct_plan::{self, OmctAlgorithms, OmctConfigs};
use mca_tuning::omct_report;
use mca_tuning::omct_run::{self, MeasuredLine, Totals};
use std::path::PathBuf;

/// `mca omct` arguments.
#[derive(Args, Debug)]
pub struct OmctArgs {
    /// The algorithms to test; `both` puts the MPC and the washout on one sheet per test.
    #[arg(long, value_enum, default_value = "both")]
    pub algorithm: OmctAlgorithms,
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

    a.algorithm
        .check(a.reference.len(), a.washout_config.is_some())?;
    let (mpc_wanted, washout_wanted) = (a.algorithm.mpc(), a.algorithm.washout());
    let channels = omct_plan::channels(&a.channels)?;
    let cf = OmctConfigs::read(a.config.as_deref(), a.solver, channels)?;
    // The closed loop of every channel tested, in `channels` order.
    let loops = cf.loops()?;
    if cf.legs() && !a.reference.is_empty() {
        bail!(
            "--reference is not supported with a limits = \"legs\" configuration (its MPC is \
             measured as configured, one coupled QP); set the reference in the file"
        );
    }
    let (mut lines, legs_six) = if cf.legs() {
        let (l, six) = cf.legs_lines()?;
        (if mpc_wanted { l } else { Vec::new() }, Some(six))
    } else if mpc_wanted {
        let note = &mut |n: String| eprintln!("{n}");
        (cf.mpc_lines(&a.reference, &loops, note)?, None)
    } else {
        (Vec::new(), None)
    };
    let wcfg = match &a.washout_config {
        Some(p) => crate::read_washout_config(p)?,
        None => WashoutConfig::default(),
    };
    if washout_wanted {
        lines.push(omct_run::washout_line(
            &wcfg,
            a.washout_config.as_deref(),
            legs_six,
        )?);
    }
    let omcts = omct_plan::omcts(&loops, &settings_of(&a))?;
    omct_plan::estimate(&omcts, &lines, cost::threads()).check(a.allow_expensive)?;
    let mut st = output::prepare(&a.out, &name_refs, &inputs, a.force)?;

    let status = Status::new("omct: starting");
    let ticker = status.ticker();
    let (reports, elapsed) = omct_run::measure(&omcts, &lines, &|s| status.set(s))?;
    drop(ticker);
    let axes: Vec<Axis> = omcts.iter().flat_map(|o| o.axes()).collect();
    let code = safety(&reports);
    let tests: Vec<OmctTest> = OmctTest::ALL
        .into_iter()
        .filter(|t| cf.channels.contains(&t.channel()))
        .collect();

    let texts: Vec<omct_report::Measured<'_>> = reports.iter().map(|m| m.measured()).collect();
    std::fs::write(st.path("omct.csv"), omct_report::omct_csv(&texts))?;
    let of = omct_run::RunOf {
        command: &std::env::args().skip(1).collect::<Vec<_>>(),
        washout_file: a.washout_config.as_deref(),
        washout: washout_wanted.then_some(&wcfg),
        elapsed,
        exit_status: code,
    };
    let json = omct_run::omct_file(&cf, (&omcts[0], &loops[0]), (&tests, &reports), &of);
    let json = mca_tuning::report_json("omct.json", &json)?;
    std::fs::write(st.path("omct.json"), serde_json::to_string_pretty(&json)?)?;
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

/// Safety (the exit status, each condition said on stderr) and linearity, per algorithm.
fn safety(reports: &[MeasuredLine<'_>]) -> i32 {
    let mut code = status::OK;
    for m in reports {
        let t = Totals::of(&m.report);
        let safety = Safety {
            workspace: t.workspace,
            legs: t.legs,
            infeasible: t.infeasible,
            envelope: t.envelope,
            implausible: t.implausible,
        };
        let who = format!("omct: {}", m.line.label);
        code = status::worst(code, safety.report(&who, t.steps));
        if let Some(w) = omct_report::limit_warning(&m.measured()) {
            eprintln!("{w}");
        }
    }
    code
}
