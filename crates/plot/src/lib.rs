//! SVG plots of motion-cueing runs, drawn with plotters' SVG backend: what `mca simulate`,
//! `compare`, `study`, `tune` and `omct` write beside their CSV and JSON.
//!
//! * [`sensations`], [`errors`], [`platform`]: the paper's Figs. 5–7 for any number of runs
//!   (sensed specific force and pitch rate against the reference; their errors; the platform's
//!   surge and pitch with the configured limits `±x_max`, `±θ_max` drawn dashed), and
//!   [`channel_sensations`] for one channel of a 6-DoF run;
//! * [`pareto`]: the front of a two-objective tuning with marked points;
//! * [`study`]: the other figures of `mca study` (the runs' convergence, the box plot of their
//!   best fitness, the drive's vehicle signals);
//! * [`bode`]: one Objective Motion Cueing Test sheet (gain over phase against frequency, one
//!   line per algorithm, hollow markers where a limit acted).
//!
//! Every series has its own [`style`] (colour, dash, marker and width all change from one
//! series to the next, so lines lying on each other stay distinguishable), and every legend
//! sits in a band beside the charts, never on the curves.
//!
//! ```no_run
//! use mca_cueing::{Channel, CueingConfig, Recording, simulate};
//! let cfg = CueingConfig::default().validate()?;
//! let sim = simulate(&cfg, &Recording::builtin(cfg.dt())?.channel(Channel::Longitudinal)?)?;
//! let runs = [mca_plot::Run::new(&sim.trajectory)];
//! mca_plot::sensations(std::path::Path::new("sensations.svg"), &runs)?;
//! mca_plot::platform(std::path::Path::new("platform.svg"), &runs, cfg.limits().into())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod bode;
pub mod study;
mod time;

pub use bode::bode;
pub use time::*;

use std::path::{Path, PathBuf};

/// What can go wrong drawing a plot.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The plotting backend refused to draw (the plot and its message).
    #[error("plot {plot}: {reason}")]
    Draw {
        /// The plot (its file or title).
        plot: String,
        /// The backend's message.
        reason: String,
    },
    /// A plot was given nothing to draw (the plot and what it lacks).
    #[error("{plot}: no {what}")]
    Empty {
        /// The plot.
        plot: String,
        /// What it was given none of (`runs`).
        what: &'static str,
    },
    /// The finished SVG could not be written.
    #[error("writing {}: {reason}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The backend's message.
        reason: String,
    },
}

impl PlotError {
    /// A drawing error of the plot written to `path`.
    fn draw(path: &Path, e: &dyn std::fmt::Display) -> Self {
        Self::Draw {
            plot: path.display().to_string(),
            reason: e.to_string(),
        }
    }

    /// A write error of `path`.
    fn write(path: &Path, e: &dyn std::fmt::Display) -> Self {
        Self::Write {
            path: path.to_path_buf(),
            reason: e.to_string(),
        }
    }
}
