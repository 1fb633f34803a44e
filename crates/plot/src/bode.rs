//! The OMCT's Bode sheets: per test, gain over phase against frequency, one line per algorithm.

use crate::PlotError;
use crate::time::COLORS;
use mca_tuning::omct::{OmctReport, OmctTest};
use plotters::prelude::*;
use std::path::Path;

/// One point of a Bode line.
struct BodePoint {
    w: f64,
    gain: f64,
    phase: Option<f64>,
    /// No limit acted in the point's run.
    linear: bool,
}

/// The points of `test` of each report, one line each.
fn bode_points(test: OmctTest, series: &[(&str, &OmctReport)]) -> Vec<Vec<BodePoint>> {
    series
        .iter()
        .map(|(_, r)| {
            r.points_of(test)
                .map(|p| {
                    let linear = r.run_of(p).is_none_or(|x| x.is_linear());
                    BodePoint {
                        w: p.frequency,
                        gain: p.gain,
                        phase: p.phase_deg,
                        linear,
                    }
                })
                .collect()
        })
        .collect()
}

/// The axis ranges of a Bode sheet: frequencies, gains, phases.
struct BodeRanges {
    w: (f64, f64),
    g: (f64, f64),
    p: (f64, f64),
}

impl BodeRanges {
    /// Frequencies ×/÷ 1.25; gains a factor 2 either side (at least one decade); phases padded
    /// to multiples of 30°; fixed ranges where there is nothing to show.
    fn of(points: &[Vec<BodePoint>]) -> Self {
        let (mut w0, mut w1) = (f64::INFINITY, 0.0f64);
        let (mut g0, mut g1) = (f64::INFINITY, 0.0f64);
        let (mut p0, mut p1) = (f64::INFINITY, f64::NEG_INFINITY);
        for &BodePoint {
            w,
            gain: g,
            phase: p,
            ..
        } in points.iter().flatten()
        {
            w0 = w0.min(w);
            w1 = w1.max(w);
            if g > 0.0 && g.is_finite() {
                g0 = g0.min(g);
                g1 = g1.max(g);
            }
            if let Some(p) = p.filter(|p| p.is_finite()) {
                p0 = p0.min(p);
                p1 = p1.max(p);
            }
        }
        if !(w0.is_finite() && w1 > 0.0) {
            (w0, w1) = (0.1, 10.0);
        }
        if !(g0.is_finite() && g1 > 0.0) {
            (g0, g1) = (1e-3, 1.0);
        }
        if !(p0.is_finite() && p1.is_finite()) {
            (p0, p1) = (-90.0, 90.0);
        }
        let (w0, w1) = (w0 / 1.25, w1 * 1.25);
        let (mut g0, mut g1) = (g0 / 2.0, g1 * 2.0);
        if g1 / g0 < 10.0 {
            let mid = (g0 * g1).sqrt();
            (g0, g1) = (mid / 10f64.sqrt(), mid * 10f64.sqrt());
        }
        let (p0, p1) = (
            (p0 / 30.0).floor() * 30.0 - 15.0,
            (p1 / 30.0).ceil() * 30.0 + 15.0,
        );
        Self {
            w: (w0, w1),
            g: (g0, g1),
            p: (p0, p1),
        }
    }
}

/// A Bode point's marker: filled if linear, hollow where a limit acted.
fn marker(c: RGBColor, linear: bool) -> ShapeStyle {
    if linear {
        c.filled()
    } else {
        c.stroke_width(2)
    }
}

type PlotErr<'p> = dyn Fn(&dyn std::fmt::Display) -> PlotError + 'p;

/// The gain chart (ratio, log axis) of a Bode sheet.
fn draw_gain<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    test: OmctTest,
    points: &[Vec<BodePoint>],
    r: &BodeRanges,
    err: &PlotErr<'_>,
) -> Result<(), PlotError> {
    let title = format!("OMCT {} — gain", test.description());
    let mut gain = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 17))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(65)
        .build_cartesian_2d((r.w.0..r.w.1).log_scale(), (r.g.0..r.g.1).log_scale())
        .map_err(|e| err(&e))?;
    gain.configure_mesh()
        .x_desc("ω (rad/s)")
        .y_desc("gain |H| (ratio)")
        .y_label_formatter(&|v| {
            // Gains below 10⁻³ (e.g. a third-order high-pass at 0.1 rad/s) in exponent form.
            if *v >= 1e-3 {
                format!("{v:.3}")
            } else {
                format!("{v:.0e}")
            }
        })
        .x_label_formatter(&|v| format!("{v:.2}"))
        .draw()
        .map_err(|e| err(&e))?;
    for (i, pts) in points.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        let shown = || pts.iter().filter(|p| p.gain > 0.0 && p.gain.is_finite());
        let line: Vec<(f64, f64)> = shown().map(|p| (p.w, p.gain)).collect();
        gain.draw_series(LineSeries::new(line, c.stroke_width(2)))
            .map_err(|e| err(&e))?;
        gain.draw_series(shown().map(|p| Circle::new((p.w, p.gain), 4, marker(c, p.linear))))
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// The phase chart (degrees) of a Bode sheet.
fn draw_phase<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    points: &[Vec<BodePoint>],
    r: &BodeRanges,
    err: &PlotErr<'_>,
) -> Result<(), PlotError> {
    let mut phase = ChartBuilder::on(area)
        .caption("phase", ("sans-serif", 15))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(65)
        .build_cartesian_2d((r.w.0..r.w.1).log_scale(), r.p.0..r.p.1)
        .map_err(|e| err(&e))?;
    phase
        .configure_mesh()
        .x_desc("ω (rad/s)")
        .y_desc("phase (°)")
        .x_label_formatter(&|v| format!("{v:.2}"))
        .draw()
        .map_err(|e| err(&e))?;
    for (i, pts) in points.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        let line: Vec<(f64, f64)> = pts
            .iter()
            .filter_map(|p| p.phase.map(|ph| (p.w, ph)))
            .collect();
        phase
            .draw_series(LineSeries::new(line, c.stroke_width(2)))
            .map_err(|e| err(&e))?;
        phase
            .draw_series(pts.iter().filter_map(|p| {
                p.phase
                    .map(|ph| Circle::new((p.w, ph), 4, marker(c, p.linear)))
            }))
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// The legend panel: one entry per algorithm, then what the markers mean.
fn draw_legend<DB: DrawingBackend>(
    legend: &DrawingArea<DB, plotters::coord::Shift>,
    series: &[(&str, &OmctReport)],
    err: &PlotErr<'_>,
) -> Result<(), PlotError> {
    let font = ("sans-serif", 14).into_font();
    let mut y = 60;
    for (i, (label, _)) in series.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        legend
            .draw(&PathElement::new(vec![(8, y), (36, y)], c.stroke_width(2)))
            .map_err(|e| err(&e))?;
        legend
            .draw(&Circle::new((22, y), 4, c.filled()))
            .map_err(|e| err(&e))?;
        legend
            .draw(&Text::new(label.to_string(), (44, y - 8), font.clone()))
            .map_err(|e| err(&e))?;
        y += 26;
    }
    let small = ("sans-serif", 12).into_font();
    for (k, note) in [
        "filled marker: linear point",
        "hollow marker: a limit acted",
        "(describing function)",
    ]
    .into_iter()
    .enumerate()
    {
        legend
            .draw(&Text::new(note, (8, y + 10 + 18 * k as i32), small.clone()))
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// One Bode sheet: gain (ratio, log axis) over phase (degrees), log frequency, one line per
/// algorithm; a point whose run had a limit acting is drawn hollow. The legend is a panel of its
/// own to the right of the charts, so that it never covers a curve.
pub fn bode(path: &Path, test: OmctTest, series: &[(&str, &OmctReport)]) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError::draw(path, e);
    let points = bode_points(test, series);
    let ranges = BodeRanges::of(&points);
    let root = SVGBackend::new(path, (1160, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (charts, legend) = root.split_horizontally(900);
    let (top, bottom) = charts.split_vertically(380);
    draw_gain(&top, test, &points, &ranges, &err)?;
    draw_legend(&legend, series, &err)?;
    draw_phase(&bottom, &points, &ranges, &err)?;
    root.present().map_err(|e| PlotError::write(path, &e))?;
    Ok(())
}
