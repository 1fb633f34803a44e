//! SVG plots of closed-loop runs in the style of the paper's Figs. 5–7, with plotters' SVG
//! backend. Every function takes one or more trajectories (any cueing algorithm), so runs can be
//! overlaid for comparison.

use anyhow::{Context, Result};
use mca_cueing::Trajectory;
use plotters::prelude::*;
use std::path::Path;

/// The line colours of every plot (one per series, repeating).
pub(crate) const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// One series of a panel.
struct Series<'a> {
    label: String,
    t: &'a [f64],
    y: Vec<f64>,
    color: RGBColor,
}

fn panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    title: &str,
    y_label: &str,
    series: &[Series<'_>],
) -> Result<()> {
    let (mut t0, mut t1, mut lo, mut hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in series {
        for (&t, &y) in s.t.iter().zip(&s.y) {
            t0 = t0.min(t);
            t1 = t1.max(t);
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if !(t0.is_finite() && t1.is_finite()) {
        (t0, t1) = (0.0, 1.0);
    } else if t1 <= t0 {
        t1 = t0 + 1.0;
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-9);
    let (lo, hi) = (lo - pad, hi + pad);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, lo..hi)
        .map_err(|e| anyhow::anyhow!("plot {title}: {e}"))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_label)
        .draw()
        .map_err(|e| anyhow::anyhow!("plot {title}: {e}"))?;
    for s in series {
        let color = s.color;
        chart
            .draw_series(LineSeries::new(
                s.t.iter().copied().zip(s.y.iter().copied()),
                color.stroke_width(1),
            ))
            .map_err(|e| anyhow::anyhow!("plot {title}: {e}"))?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| anyhow::anyhow!("plot {title}: {e}"))?;
    Ok(())
}

fn two_panels(
    path: &Path,
    top: (&str, &str, Vec<Series<'_>>),
    bottom: (&str, &str, Vec<Series<'_>>),
) -> Result<()> {
    let root = SVGBackend::new(path, (1000, 720)).into_drawing_area();
    root.fill(&WHITE)
        .map_err(|e| anyhow::anyhow!("plot {}: {e}", path.display()))?;
    let areas = root.split_evenly((2, 1));
    panel(&areas[0], top.0, top.1, &top.2)?;
    panel(&areas[1], bottom.0, bottom.1, &bottom.2)?;
    root.present()
        .map_err(|e| anyhow::anyhow!("plot {}: {e}", path.display()))
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// A column of a trajectory.
type Pick = fn(&Trajectory) -> &Vec<f64>;

/// One series per run (its algorithm's label and colour).
fn per_run<'a>(runs: &[&'a Trajectory], pick: Pick) -> Vec<Series<'a>> {
    runs.iter()
        .enumerate()
        .map(|(i, r)| Series {
            label: r.algorithm.clone(),
            t: &r.t,
            y: pick(r).clone(),
            color: COLORS[i % COLORS.len()],
        })
        .collect()
}

/// The first run's reference (black), then one series per run.
fn with_reference<'a>(runs: &[&'a Trajectory], pick: Pick, pick_ref: Pick) -> Vec<Series<'a>> {
    let mut v = vec![Series {
        label: "reference".into(),
        t: &runs[0].t,
        y: pick_ref(runs[0]).clone(),
        color: BLACK,
    }];
    v.extend(per_run(runs, pick));
    v
}

/// Fig. 5: sensed pitch rate and sensed specific force of the platform user against the
/// reference (the first trajectory's reference is drawn).
pub fn sensations(path: &Path, runs: &[&Trajectory]) -> Result<()> {
    let mk = |pick: Pick, pick_ref: Pick| with_reference(runs, pick, pick_ref);
    two_panels(
        path,
        (
            "Sensed pitch rate",
            "w_hat (rad/s)",
            mk(|r| &r.w_hat, |r| &r.w_hat_ref),
        ),
        (
            "Sensed specific force (x)",
            "f_hat (m/s^2)",
            mk(|r| &r.f_hat, |r| &r.f_hat_ref),
        ),
    )
}

/// The SVG sheet of one channel: for the longitudinal channel `plots::sensations` (the paper's
/// Fig. 5); for the others the same two panels in the channel's own terms (sensed roll or yaw
/// rate and sensed lateral or vertical specific force against the reference), the heave and the
/// yaw angle in place of the sensation the channel does not cue.
pub fn channel_sensations(path: &Path, c: mca_cueing::Channel, runs: &[&Trajectory]) -> Result<()> {
    if c == mca_cueing::Channel::Longitudinal {
        return sensations(path, runs);
    }
    let w = with_reference(runs, |r| &r.w_hat, |r| &r.w_hat_ref);
    let f = with_reference(runs, |r| &r.f_hat, |r| &r.f_hat_ref);
    let (top, bottom) = match c {
        mca_cueing::Channel::Lateral => (
            (
                "Sensed roll rate (channel frame: -roll)",
                "w_hat (rad/s)",
                w,
            ),
            ("Sensed specific force (y)", "f_hat (m/s^2)", f),
        ),
        mca_cueing::Channel::Vertical => (
            ("Platform heave", "z (m, down)", per_run(runs, |r| &r.x)),
            ("Sensed specific force (z, about 1 g)", "f_hat (m/s^2)", f),
        ),
        _ => (
            ("Sensed yaw rate", "w_hat (rad/s)", w),
            ("Platform yaw", "psi (rad)", per_run(runs, |r| &r.theta)),
        ),
    };
    two_panels(path, top, bottom)
}

/// Fig. 6: sensation errors `ω̂ − ω̂_ref` and `f̂ − f̂_ref`.
pub fn errors(path: &Path, runs: &[&Trajectory]) -> Result<()> {
    let mk = |pick: fn(&Trajectory) -> (&Vec<f64>, &Vec<f64>)| {
        runs.iter()
            .enumerate()
            .map(|(i, r)| {
                let (a, b) = pick(r);
                Series {
                    label: r.algorithm.clone(),
                    t: &r.t,
                    y: a.iter().zip(b).map(|(x, y)| x - y).collect(),
                    color: COLORS[i % COLORS.len()],
                }
            })
            .collect::<Vec<_>>()
    };
    two_panels(
        path,
        (
            "Sensed pitch-rate error",
            "w_hat - w_hat_ref (rad/s)",
            mk(|r| (&r.w_hat, &r.w_hat_ref)),
        ),
        (
            "Sensed specific-force error",
            "f_hat - f_hat_ref (m/s^2)",
            mk(|r| (&r.f_hat, &r.f_hat_ref)),
        ),
    )
}

/// Fig. 7: platform pitch angle and surge displacement.
pub fn platform(path: &Path, runs: &[&Trajectory]) -> Result<()> {
    let mk = |pick: fn(&Trajectory) -> &Vec<f64>| {
        runs.iter()
            .enumerate()
            .map(|(i, r)| Series {
                label: r.algorithm.clone(),
                t: &r.t,
                y: pick(r).clone(),
                color: COLORS[i % COLORS.len()],
            })
            .collect::<Vec<_>>()
    };
    two_panels(
        path,
        ("Platform pitch", "theta (rad)", mk(|r| &r.theta)),
        ("Platform surge", "x (m)", mk(|r| &r.x)),
    )
}

/// A labelled point drawn on the Pareto plot (e.g. the default washout's).
pub struct Marker {
    /// Legend text.
    pub label: String,
    /// `(e_f, e_ω)`.
    pub point: (f64, f64),
}

/// The Pareto front of `mca tune --algo nsga2`: `front` as `(e_f, e_ω)` points joined in
/// order of `e_f`, and `markers` (the washouts' points) on the same axes.
pub fn pareto(path: &Path, front: &[(f64, f64)], markers: &[Marker]) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("plot {}: {e}", path.display());
    let all: Vec<(f64, f64)> = front
        .iter()
        .copied()
        .chain(markers.iter().map(|m| m.point))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in &all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if all.is_empty() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| ((hi - lo) * 0.08).max(1e-3 * hi.abs().max(1.0));
    let (px, py) = (pad(x0, x1), pad(y0, y1));
    let root = SVGBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Pareto front over the training drives (1 = the default washout)",
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("e_f: specific-force RMSE / washout's, mean over drives")
        .y_desc("e_w: pitch-rate RMSE / washout's + lambda * time above threshold")
        .draw()
        .map_err(|e| err(&e))?;
    let mut sorted: Vec<(f64, f64)> = front.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let c = COLORS[0];
    chart
        .draw_series(LineSeries::new(sorted.iter().copied(), c.stroke_width(1)))
        .map_err(|e| err(&e))?;
    chart
        .draw_series(sorted.iter().map(|&p| Circle::new(p, 4, c.filled())))
        .map_err(|e| err(&e))?
        .label(format!("NSGA-II front ({} points)", front.len()))
        .legend(move |(x, y)| Circle::new((x + 9, y), 4, c.filled()));
    for (i, m) in markers.iter().enumerate() {
        let col = COLORS[(i + 1) % COLORS.len()];
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                m.point,
                8,
                col.filled(),
            )))
            .map_err(|e| err(&e))?
            .label(format!("{} ({:.3}, {:.3})", m.label, m.point.0, m.point.1))
            .legend(move |(x, y)| TriangleMarker::new((x + 9, y), 6, col.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present()
        .map_err(|e| err(&e))
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
