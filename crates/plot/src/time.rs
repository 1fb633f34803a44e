//! Time plots of closed-loop runs in the style of the paper's Figs. 5–7 (sensations, errors,
//! platform), the Pareto front of a fidelity tuning, and the styles and panels they share. Every
//! function takes one or more trajectories (any cueing algorithm), so runs can be overlaid for
//! comparison.

use crate::PlotError;
use mca_cueing::Trajectory;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// The line colours of every plot (one per series, repeating): the ten colours of the
/// Tableau 10 palette, pairwise far apart (none is a shade of another).
pub const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// The colour of the platform-limit lines (`±x_max`, `±θ_max`, dashed): black, which no run
/// uses (the reference, also black but solid, is never drawn on a panel with limits).
pub const LIMIT_COLOR: RGBColor = RGBColor(0, 0, 0);

/// How a line is stroked: solid, or dashes of `on` pixels every `on + off`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    /// A solid line.
    Solid,
    /// Dashes.
    Dashed {
        /// Dash length (px).
        on: u32,
        /// Gap length (px).
        off: u32,
    },
    /// No line: the points alone (their markers).
    Off,
}

/// The marker drawn at a few points of a line (besides its colour and dash, so that lines lying
/// on each other stay distinguishable).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// No marker.
    None,
    /// A circle.
    Circle,
    /// A triangle.
    Triangle,
    /// A square.
    Square,
    /// A cross.
    Cross,
}

/// The stroke of one series: colour, width, dash and marker.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Style {
    /// Line colour.
    pub color: RGBColor,
    /// Line width (px).
    pub width: u32,
    /// Dash pattern.
    pub dash: Dash,
    /// Marker.
    pub mark: Mark,
}

const DASHES: [Dash; 4] = [
    Dash::Solid,
    Dash::Dashed { on: 10, off: 5 },
    Dash::Dashed { on: 3, off: 4 },
    Dash::Dashed { on: 18, off: 6 },
];
const MARKS: [Mark; 5] = [
    Mark::None,
    Mark::Circle,
    Mark::Triangle,
    Mark::Square,
    Mark::Cross,
];
const WIDTHS: [u32; 3] = [3, 2, 1];

/// The style of the `i`-th series of a plot: the colour, the dash pattern, the marker and the
/// width all change with `i` (colour, dash and marker with periods 10, 4 and 5: 20 distinct
/// styles, then they repeat), so two of the first ten series differ in more than their colour;
/// the first series are drawn widest (3, 3, 2, 2, then 1 px), so a later, narrower line stays
/// visible on top of an identical earlier one.
pub fn style(i: usize) -> Style {
    Style {
        color: COLORS[i % COLORS.len()],
        width: WIDTHS[(i / 2).min(WIDTHS.len() - 1)],
        dash: DASHES[i % DASHES.len()],
        mark: MARKS[i % MARKS.len()],
    }
}

/// The reference's style: thin solid black, drawn last (on top of the runs).
const REFERENCE: Style = Style {
    color: BLACK,
    width: 1,
    dash: Dash::Solid,
    mark: Mark::None,
};

/// The limit lines' style: thin dashed black.
const LIMIT: Style = Style {
    color: LIMIT_COLOR,
    width: 1,
    dash: Dash::Dashed { on: 6, off: 4 },
    mark: Mark::None,
};

/// One series of a panel.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (as many as `x`).
    pub y: Vec<f64>,
    /// How it is drawn.
    pub style: Style,
}

/// A symmetric limit drawn as two dashed lines at `±value`, named in the legend.
#[derive(Clone, Debug)]
pub struct Limit {
    /// The limit (> 0; lines at `±value`).
    pub value: f64,
    /// Legend text.
    pub label: String,
}

/// The platform limits drawn on the platform plots (from the configuration the command ran
/// with): surge `±x_max` (m) and pitch `±θ_max` (rad).
#[derive(Clone, Copy, Debug)]
pub struct PlatformLimits {
    /// Surge limit `x_max` (m).
    pub x_max: f64,
    /// Pitch limit `θ_max` (rad).
    pub theta_max: f64,
}

impl From<&mca_cueing::config::Limits> for PlatformLimits {
    fn from(l: &mca_cueing::config::Limits) -> Self {
        Self {
            x_max: l.translation_max,
            theta_max: l.rotation_max,
        }
    }
}

/// A run and its legend text.
pub struct Run<'a> {
    /// Legend text naming the algorithm (see [`algorithm_label`]).
    pub label: String,
    /// The closed-loop run.
    pub trajectory: &'a Trajectory,
}

impl<'a> Run<'a> {
    /// `trajectory` with the legend text [`algorithm_label`] makes of its algorithm's name.
    pub fn new(trajectory: &'a Trajectory) -> Self {
        Self {
            label: algorithm_label(&trajectory.algorithm),
            trajectory,
        }
    }
}

/// The legend text of an algorithm's name: `mpc-570x18` → `MPC (Np=570, Nc=18)`,
/// `mpc6-570x18-lateral` → `6-DoF MPC (Np=570, Nc=18)`, `washout` → `washout`, `washout6…` →
/// `6-DoF washout`; any other name as it is.
pub fn algorithm_label(name: &str) -> String {
    let horizons = |rest: &str| -> Option<String> {
        let hz = rest.split('-').next()?;
        let (np, nc) = hz.split_once('x')?;
        let (np, nc): (usize, usize) = (np.parse().ok()?, nc.parse().ok()?);
        Some(format!("(Np={np}, Nc={nc})"))
    };
    if let Some(rest) = name.strip_prefix("mpc6-") {
        if let Some(h) = horizons(rest) {
            return format!("6-DoF MPC {h}");
        }
    } else if let Some(rest) = name.strip_prefix("mpc-") {
        if let Some(h) = horizons(rest) {
            return format!("MPC {h}");
        }
    } else if name.starts_with("washout6") {
        return "6-DoF washout".into();
    }
    name.to_string()
}

/// The axes and the limit lines of one panel.
pub struct Axes<'s> {
    /// Panel title.
    pub title: &'s str,
    /// Abscissa label.
    pub x_desc: &'s str,
    /// Ordinate label.
    pub y_desc: &'s str,
    /// Limit lines, if any.
    pub limit: Option<Limit>,
    /// The least width of the legend band (px), so that the panels of one sheet share their
    /// time axis; 0 for the width the labels need.
    pub min_legend: u32,
}

/// Legend font size (px), row height and the width of a legend's line sample.
const LEGEND_FONT: u32 = 13;
const LEGEND_ROW: i32 = 20;
const LEGEND_SAMPLE: i32 = 36;

/// The width of the legend band for these labels (an estimate of the text width: 7 px per
/// character at 13 px).
fn legend_width(labels: &[&str]) -> u32 {
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
    20 + LEGEND_SAMPLE as u32 + 10 + 7 * chars + 10
}

pub(crate) fn plot_err(what: &str) -> impl Fn(&dyn std::fmt::Display) -> PlotError + '_ {
    move |e| PlotError::Draw {
        plot: what.to_string(),
        reason: e.to_string(),
    }
}

/// Draws `points` in backend pixels with `style` (its dash; no markers) on `area`.
fn draw_path<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    points: &[(i32, i32)],
    style: Style,
    what: &str,
) -> Result<(), PlotError> {
    let err = plot_err(what);
    let stroke = style.color.stroke_width(style.width);
    match style.dash {
        Dash::Off => Ok(()),
        Dash::Solid => area
            .draw(&PathElement::new(points.to_vec(), stroke))
            .map_err(|e| err(&e)),
        Dash::Dashed { on, off } => area
            .draw(&DashedPathElement::new(
                points.iter().copied(),
                on as i32,
                off as i32,
                stroke,
            ))
            .map_err(|e| err(&e)),
    }
}

/// Draws `style`'s marker centred at pixel `p` on `area`.
fn draw_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    p: (i32, i32),
    style: Style,
    what: &str,
) -> Result<(), PlotError> {
    let err = plot_err(what);
    let c = style.color;
    let r = 4;
    match style.mark {
        Mark::None => Ok(()),
        Mark::Circle => area
            .draw(&Circle::new(p, r, c.filled()))
            .map_err(|e| err(&e)),
        Mark::Triangle => area
            .draw(&TriangleMarker::new(p, r + 1, c.filled()))
            .map_err(|e| err(&e)),
        Mark::Square => area
            .draw(&Rectangle::new(
                [(p.0 - r, p.1 - r), (p.0 + r, p.1 + r)],
                c.filled(),
            ))
            .map_err(|e| err(&e)),
        Mark::Cross => area
            .draw(&Cross::new(p, r, c.stroke_width(2)))
            .map_err(|e| err(&e)),
    }
}

/// The panel's axes ranges `(x0, x1, lo, hi)`: the finite points of every series and the
/// limit lines, the values padded by 8 % (a default where there is nothing to show).
fn data_range(
    axes: &Axes<'_>,
    series: &[Series],
    reference: Option<&Series>,
) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut lo, mut hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in series.iter().chain(reference) {
        for (&x, &y) in s.x.iter().zip(&s.y) {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    if let Some(l) = &axes.limit {
        lo = lo.min(-l.value);
        hi = hi.max(l.value);
    }
    if !(x0.is_finite() && x1.is_finite()) {
        (x0, x1) = (0.0, 1.0);
    } else if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-9);
    (x0, x1, lo - pad, hi + pad)
}

/// The legend's entries: the reference first, the series, the limit lines last.
fn legend_entries<'a>(
    axes: &'a Axes<'_>,
    series: &'a [Series],
    reference: Option<&'a Series>,
) -> Vec<(&'a str, Style)> {
    let mut entries: Vec<(&str, Style)> =
        series.iter().map(|s| (s.label.as_str(), s.style)).collect();
    if let Some(r) = reference {
        entries.insert(0, (r.label.as_str(), r.style));
    }
    if let Some(l) = &axes.limit {
        entries.push((l.label.as_str(), LIMIT));
    }
    entries
}

/// One panel: the plotting area on the left, the legend in a band of its own on the right (it
/// never covers a curve); the limit lines, if any, dashed black at `±limit`.
pub fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    axes: &Axes<'_>,
    series: &[Series],
    reference: Option<&Series>,
) -> Result<(), PlotError> {
    let title = axes.title;
    let err = plot_err(title);
    let (x0, x1, lo, hi) = data_range(axes, series, reference);
    let entries = legend_entries(axes, series, reference);
    let labels: Vec<&str> = entries.iter().map(|e| e.0).collect();
    let (w, _) = area.dim_in_pixel();
    let band = legend_width(&labels).max(axes.min_legend).min(w / 2);
    let (plot_area, legend_area) = area.split_horizontally(w - band);

    let mut chart = ChartBuilder::on(&plot_area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, lo..hi)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .draw()
        .map_err(|e| err(&e))?;
    let inner = chart.plotting_area().strip_coord_spec();
    let to_px = |x: f64, y: f64| {
        let (px, py) = chart.backend_coord(&(x, y));
        let (ox, oy) = inner.get_base_pixel();
        (px - ox, py - oy)
    };
    let draw = |s: &Series, k: usize| -> Result<(), PlotError> {
        let pts: Vec<(i32, i32)> =
            s.x.iter()
                .zip(&s.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(&x, &y)| to_px(x, y))
                .collect();
        draw_path(&inner, &pts, s.style, title)?;
        if s.style.mark != Mark::None && !pts.is_empty() {
            // About 16 markers per line, shifted by series so that markers of lines lying on
            // each other do not coincide.
            let step = (pts.len() / 16).max(1);
            let shift = (k * step / 5) % step;
            for p in pts.iter().skip(shift).step_by(step) {
                draw_mark(&inner, *p, s.style, title)?;
            }
        }
        Ok(())
    };
    if let Some(l) = &axes.limit {
        for v in [l.value, -l.value] {
            draw_path(&inner, &[to_px(x0, v), to_px(x1, v)], LIMIT, title)?;
        }
    }
    for (k, s) in series.iter().enumerate() {
        draw(s, k)?;
    }
    if let Some(r) = reference {
        draw(r, series.len())?;
    }

    // The legend, in its own band, its top at the plotting area's top.
    let top = inner.get_base_pixel().1 - area.get_base_pixel().1;
    legend(&legend_area, top, &entries, title)
}

/// Draws a legend (a framed list of line samples and labels) on `band`, from `top` (px).
fn legend<DB: DrawingBackend>(
    band: &DrawingArea<DB, plotters::coord::Shift>,
    top: i32,
    entries: &[(&str, Style)],
    what: &str,
) -> Result<(), PlotError> {
    let err = plot_err(what);
    let height = LEGEND_ROW * entries.len() as i32 + 10;
    let right = band.dim_in_pixel().0 as i32 - 10;
    band.draw(&Rectangle::new(
        [(10, top), (right, top + height)],
        BLACK.stroke_width(1),
    ))
    .map_err(|e| err(&e))?;
    for (i, (label, st)) in entries.iter().enumerate() {
        let y = top + 5 + LEGEND_ROW * i as i32 + LEGEND_ROW / 2;
        let (a, b) = (20, 20 + LEGEND_SAMPLE);
        draw_path(band, &[(a, y), (b, y)], *st, what)?;
        draw_mark(band, ((a + b) / 2, y), *st, what)?;
        band.draw(&Text::new(
            label.to_string(),
            (b + 10, y),
            TextStyle::from(("sans-serif", LEGEND_FONT).into_font())
                .pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// A panel of the time axis.
struct TimePanel<'s> {
    title: &'s str,
    y_desc: &'s str,
    series: Vec<Series>,
    reference: Option<Series>,
    limit: Option<Limit>,
}

fn two_panels(path: &Path, top: TimePanel<'_>, bottom: TimePanel<'_>) -> Result<(), PlotError> {
    let root = SVGBackend::new(path, (1250, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| PlotError::draw(path, &e))?;
    let areas = root.split_evenly((2, 1));
    // One legend width for both panels (the widest), so that their time axes line up.
    let labels = |p: &TimePanel<'_>| -> Vec<String> {
        let mut v: Vec<String> = p.series.iter().map(|s| s.label.clone()).collect();
        v.extend(p.reference.iter().map(|s| s.label.clone()));
        v.extend(p.limit.iter().map(|l| l.label.clone()));
        v
    };
    let all: Vec<String> = labels(&top).into_iter().chain(labels(&bottom)).collect();
    let min_legend = legend_width(&all.iter().map(String::as_str).collect::<Vec<_>>());
    for (area, p) in areas.iter().zip([top, bottom]) {
        let axes = Axes {
            title: p.title,
            x_desc: "t (s)",
            y_desc: p.y_desc,
            limit: p.limit,
            min_legend,
        };
        panel(area, &axes, &p.series, p.reference.as_ref())?;
    }
    root.present().map_err(|e| PlotError::write(path, &e))?;
    Ok(())
}

/// A column of a trajectory.
type Pick = fn(&Trajectory) -> &Vec<f64>;

/// One series per run (its label, the `i`-th style).
fn per_run(runs: &[Run<'_>], pick: Pick) -> Vec<Series> {
    runs.iter()
        .enumerate()
        .map(|(i, r)| Series {
            label: r.label.clone(),
            x: r.trajectory.t.clone(),
            y: pick(r.trajectory).clone(),
            style: style(i),
        })
        .collect()
}

/// The first run's reference.
fn reference(runs: &[Run<'_>], pick_ref: Pick) -> Option<Series> {
    runs.first().map(|r| Series {
        label: "reference".into(),
        x: r.trajectory.t.clone(),
        y: pick_ref(r.trajectory).clone(),
        style: REFERENCE,
    })
}

fn sensed(
    title: &'static str,
    y_desc: &'static str,
    runs: &[Run<'_>],
    pick: Pick,
    pick_ref: Pick,
) -> TimePanel<'static> {
    TimePanel {
        title,
        y_desc,
        series: per_run(runs, pick),
        reference: reference(runs, pick_ref),
        limit: None,
    }
}

/// A platform panel (no reference) with its limit lines.
fn moved(
    title: &'static str,
    y_desc: &'static str,
    runs: &[Run<'_>],
    pick: Pick,
    limit: Option<Limit>,
) -> TimePanel<'static> {
    TimePanel {
        title,
        y_desc,
        series: per_run(runs, pick),
        reference: None,
        limit,
    }
}

/// The legend text of a limit line.
fn limit(name: &str, value: f64, unit: &str) -> Limit {
    Limit {
        value,
        label: format!("±{name} = {value:.4} {unit}"),
    }
}

/// Fig. 5: sensed pitch rate and sensed specific force of the platform user against the
/// reference (the first run's reference is drawn).
pub fn sensations(path: &Path, runs: &[Run<'_>]) -> Result<(), PlotError> {
    two_panels(
        path,
        sensed(
            "Sensed pitch rate",
            "w_hat (rad/s)",
            runs,
            |r| &r.w_hat,
            |r| &r.w_hat_ref,
        ),
        sensed(
            "Sensed specific force (x)",
            "f_hat (m/s^2)",
            runs,
            |r| &r.f_hat,
            |r| &r.f_hat_ref,
        ),
    )
}

/// The SVG sheet of one channel: for the longitudinal channel [`sensations`] (the paper's
/// Fig. 5); for the others the same two panels in the channel's own terms (sensed roll or yaw
/// rate and sensed lateral or vertical specific force against the reference), the heave and the
/// yaw angle in place of the sensation the channel does not cue, with the channel's limits
/// (`limits`: its `x_max` is the heave limit, its `theta_max` the yaw limit) as dashed lines.
pub fn channel_sensations(
    path: &Path,
    c: mca_cueing::Channel,
    runs: &[Run<'_>],
    limits: Option<PlatformLimits>,
) -> Result<(), PlotError> {
    use mca_cueing::Channel;
    let w = |title| sensed(title, "w_hat (rad/s)", runs, |r| &r.w_hat, |r| &r.w_hat_ref);
    let f = |title| sensed(title, "f_hat (m/s^2)", runs, |r| &r.f_hat, |r| &r.f_hat_ref);
    let (top, bottom) = match c {
        Channel::Longitudinal => return sensations(path, runs),
        Channel::Lateral => (
            w("Sensed roll rate (channel frame: -roll)"),
            f("Sensed specific force (y)"),
        ),
        Channel::Vertical => (
            moved(
                "Platform heave",
                "z (m, down)",
                runs,
                |r| &r.x,
                limits.map(|l| limit("z_max", l.x_max, "m")),
            ),
            f("Sensed specific force (z, about 1 g)"),
        ),
        _ => (
            w("Sensed yaw rate"),
            moved(
                "Platform yaw",
                "psi (rad)",
                runs,
                |r| &r.theta,
                limits.map(|l| limit("psi_max", l.theta_max, "rad")),
            ),
        ),
    };
    two_panels(path, top, bottom)
}

/// Fig. 6: sensation errors `ω̂ − ω̂_ref` and `f̂ − f̂_ref`.
pub fn errors(path: &Path, runs: &[Run<'_>]) -> Result<(), PlotError> {
    let mk = |title, y_desc, pick: fn(&Trajectory) -> (&Vec<f64>, &Vec<f64>)| TimePanel {
        title,
        y_desc,
        series: runs
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let (a, b) = pick(r.trajectory);
                Series {
                    label: r.label.clone(),
                    x: r.trajectory.t.clone(),
                    y: a.iter().zip(b).map(|(x, y)| x - y).collect(),
                    style: style(i),
                }
            })
            .collect(),
        reference: None,
        limit: None,
    };
    two_panels(
        path,
        mk(
            "Sensed pitch-rate error",
            "w_hat - w_hat_ref (rad/s)",
            |r| (&r.w_hat, &r.w_hat_ref),
        ),
        mk(
            "Sensed specific-force error",
            "f_hat - f_hat_ref (m/s^2)",
            |r| (&r.f_hat, &r.f_hat_ref),
        ),
    )
}

/// Fig. 7: platform pitch angle and surge displacement, with the platform limits `±θ_max` and
/// `±x_max` (of the configuration the runs used) as dashed lines.
pub fn platform(path: &Path, runs: &[Run<'_>], limits: PlatformLimits) -> Result<(), PlotError> {
    two_panels(
        path,
        moved(
            "Platform pitch",
            "theta (rad)",
            runs,
            |r| &r.theta,
            Some(limit("theta_max", limits.theta_max, "rad")),
        ),
        moved(
            "Platform surge",
            "x (m)",
            runs,
            |r| &r.x,
            Some(limit("x_max", limits.x_max, "m")),
        ),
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
pub fn pareto(path: &Path, front: &[(f64, f64)], markers: &[Marker]) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError::draw(path, e);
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
    let front_style = Style {
        color: COLORS[0],
        width: 1,
        dash: Dash::Solid,
        mark: Mark::Circle,
    };
    let marker_style = |i: usize| Style {
        color: COLORS[(i + 1) % COLORS.len()],
        width: 1,
        dash: Dash::Off,
        mark: Mark::Triangle,
    };
    let mut labels = vec![format!("NSGA-II front ({} points)", front.len())];
    labels.extend(
        markers
            .iter()
            .map(|m| format!("{} ({:.3}, {:.3})", m.label, m.point.0, m.point.1)),
    );
    let mut entries: Vec<(&str, Style)> = vec![(labels[0].as_str(), front_style)];
    entries.extend(
        labels[1..]
            .iter()
            .enumerate()
            .map(|(i, l)| (l.as_str(), marker_style(i))),
    );
    let band = legend_width(&labels.iter().map(String::as_str).collect::<Vec<_>>());
    let root = SVGBackend::new(path, (900 + band, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (plot_area, legend_area) = root.split_horizontally(900);
    let mut chart = ChartBuilder::on(&plot_area)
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
    let c = front_style.color;
    chart
        .draw_series(LineSeries::new(sorted.iter().copied(), c.stroke_width(1)))
        .map_err(|e| err(&e))?;
    chart
        .draw_series(sorted.iter().map(|&p| Circle::new(p, 4, c.filled())))
        .map_err(|e| err(&e))?;
    for (i, m) in markers.iter().enumerate() {
        let col = marker_style(i).color;
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                m.point,
                8,
                col.filled(),
            )))
            .map_err(|e| err(&e))?;
    }
    let top = chart.plotting_area().get_base_pixel().1;
    legend(&legend_area, top, &entries, "pareto")?;
    root.present().map_err(|e| PlotError::write(path, &e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `<polyline>`s of an SVG as (stroke colour, points in pixels).
    fn polylines(svg: &str) -> Vec<(String, Vec<(f64, f64)>)> {
        svg.split("<polyline")
            .skip(1)
            .map(|el| {
                let attr = |name: &str| -> String {
                    let key = format!("{name}=\"");
                    let i = el.find(&key).expect(name) + key.len();
                    el[i..i + el[i..].find('"').unwrap()].to_string()
                };
                let pts = attr("points")
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect();
                (attr("stroke"), pts)
            })
            .collect()
    }

    /// The `<text>`s of an SVG as (content, x).
    fn texts(svg: &str) -> Vec<(String, f64)> {
        svg.split("<text")
            .skip(1)
            .map(|el| {
                let i = el.find("x=\"").unwrap() + 3;
                let x = el[i..i + el[i..].find('"').unwrap()].parse().unwrap();
                let body = &el[el.find('>').unwrap() + 1..el.find("</text>").unwrap()];
                (body.trim().to_string(), x)
            })
            .collect()
    }

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    /// A run of `n` samples whose every column is `amp · sin(2π t / 4 s)` (extremes ±amp exactly
    /// at t = 1 s and 3 s).
    fn run(name: &str, amp_x: f64, amp_theta: f64) -> Trajectory {
        let t: Vec<f64> = (0..401).map(|k| k as f64 * 0.01).collect();
        let wave = |a: f64| -> Vec<f64> {
            t.iter()
                .map(|&t| a * (std::f64::consts::FRAC_PI_2 * t).sin())
                .collect()
        };
        Trajectory {
            algorithm: name.into(),
            dt: 0.01,
            x: wave(amp_x),
            theta: wave(amp_theta),
            f_hat: wave(0.5),
            f_hat_ref: wave(0.7),
            w_hat: wave(0.02),
            w_hat_ref: wave(0.03),
            t,
            ..Trajectory::default()
        }
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("mca-plots-{}-{name}.svg", std::process::id()))
    }

    const LIMITS: PlatformLimits = PlatformLimits {
        x_max: 0.15,
        theta_max: 0.1047,
    };

    #[test]
    fn legends_sit_beside_the_curves_never_on_them() {
        let (a, b) = (run("mpc-570x18", 0.1, 0.05), run("washout", 0.12, 0.04));
        let runs = [Run::new(&a), Run::new(&b)];
        for (name, svg_of) in [
            (
                "sensations",
                sensations as fn(&Path, &[Run<'_>]) -> Result<(), PlotError>,
            ),
            ("errors", errors),
            ("platform", |p: &Path, r: &[Run<'_>]| platform(p, r, LIMITS)),
        ] {
            let path = tmp(name);
            svg_of(&path, &runs).unwrap();
            let svg = std::fs::read_to_string(&path).unwrap();
            let _ = std::fs::remove_file(&path);
            // The curves span the whole time axis, so their rightmost point is the plotting
            // area's right edge.
            let right = polylines(&svg)
                .iter()
                .filter(|(_, pts)| pts.len() > 100)
                .flat_map(|(_, pts)| pts.iter().map(|p| p.0))
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(right.is_finite(), "{name}: no curve found");
            let mut labels = 0;
            for (text, x) in texts(&svg) {
                if ["MPC (Np=570, Nc=18)", "washout", "reference"].contains(&text.as_str())
                    || text.starts_with('±')
                {
                    labels += 1;
                    assert!(
                        x > right,
                        "{name}: legend text {text:?} at x = {x}, inside the plot (right edge {right})"
                    );
                }
            }
            let per_panel = if name == "sensations" { 3 } else { 2 };
            let limits = if name == "platform" { 1 } else { 0 };
            assert_eq!(labels, 2 * (per_panel + limits), "{name}: legend entries");
        }
    }

    #[test]
    fn platform_limits_are_drawn_at_the_configured_values() {
        // The surge and the pitch of this run touch ±x_max and ±θ_max exactly: the limit lines
        // must run through the curve's extreme pixels.
        let r = run("mpc-570x18", LIMITS.x_max, LIMITS.theta_max);
        let path = tmp("limits");
        platform(&path, &[Run::new(&r)], LIMITS).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        let lines = polylines(&svg);
        let curve = hex(style(0).color);
        let mut panels = 0;
        for (lo_y, hi_y) in [(0.0, 360.0), (360.0, 720.0)] {
            let inside = |y: f64| (lo_y..hi_y).contains(&y);
            let data: Vec<f64> = lines
                .iter()
                .filter(|(c, pts)| *c == curve && pts.len() > 100 && inside(pts[0].1))
                .flat_map(|(_, pts)| pts.iter().map(|p| p.1))
                .collect();
            assert!(
                !data.is_empty(),
                "no curve in the panel at y {lo_y}..{hi_y}"
            );
            let (top, bottom) = data
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
                    (a.min(y), b.max(y))
                });
            let x_span = |pts: &[(f64, f64)]| {
                let (a, b) = pts
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                        (a.min(p.0), b.max(p.0))
                    });
                b - a
            };
            let width = lines
                .iter()
                .filter(|(c, pts)| *c == curve && pts.len() > 100 && inside(pts[0].1))
                .map(|(_, pts)| x_span(pts))
                .fold(0.0, f64::max);
            // The horizontal limit-coloured lines across (nearly) the whole plot, by their
            // height: dashes of one line share it. Tick marks and the legend's sample are short.
            let mut by_y: Vec<(f64, Vec<(f64, f64)>)> = Vec::new();
            for (c, pts) in &lines {
                if *c != hex(LIMIT_COLOR)
                    || !inside(pts[0].1)
                    || pts.iter().any(|p| p.1 != pts[0].1)
                {
                    continue;
                }
                match by_y.iter_mut().find(|(y, _)| *y == pts[0].1) {
                    Some((_, v)) => v.extend(pts),
                    None => by_y.push((pts[0].1, pts.clone())),
                }
            }
            let limit_ys: Vec<f64> = by_y
                .iter()
                .filter(|(_, pts)| x_span(pts) > 0.9 * width)
                .map(|(y, _)| *y)
                .collect();
            assert!(
                limit_ys.iter().any(|&y| (y - top).abs() <= 1.0)
                    && limit_ys.iter().any(|&y| (y - bottom).abs() <= 1.0),
                "limit lines at {limit_ys:?}, the curve's extremes at {top} and {bottom}"
            );
            panels += 1;
        }
        assert_eq!(panels, 2);
        let t = texts(&svg);
        assert!(t.iter().any(|(s, _)| s == "±x_max = 0.1500 m"), "{t:?}");
        assert!(
            t.iter().any(|(s, _)| s == "±theta_max = 0.1047 rad"),
            "{t:?}"
        );
    }

    #[test]
    fn series_differ_in_more_than_their_colour() {
        for i in 0..10 {
            for j in i + 1..10 {
                let (a, b) = (style(i), style(j));
                assert_ne!(a.color, b.color, "series {i} and {j}");
                assert!(
                    a.dash != b.dash || a.mark != b.mark,
                    "series {i} and {j} differ only in colour"
                );
            }
        }
        for i in 0..20 {
            for j in i + 1..20 {
                assert_ne!(style(i), style(j), "series {i} and {j}");
            }
        }
    }

    #[test]
    fn no_two_colours_are_near_equal() {
        let d = |a: RGBColor, b: RGBColor| {
            let c = |x: u8, y: u8| (f64::from(x) - f64::from(y)).powi(2);
            (c(a.0, b.0) + c(a.1, b.1) + c(a.2, b.2)).sqrt()
        };
        let mut all = COLORS.to_vec();
        all.push(BLACK);
        for (i, &a) in all.iter().enumerate() {
            for &b in &all[i + 1..] {
                assert!(d(a, b) > 60.0, "{a:?} and {b:?} are {:.0} apart", d(a, b));
            }
        }
    }

    #[test]
    fn legend_texts_name_the_algorithm() {
        assert_eq!(algorithm_label("mpc-570x18"), "MPC (Np=570, Nc=18)");
        assert_eq!(
            algorithm_label("mpc6-60x3-lateral"),
            "6-DoF MPC (Np=60, Nc=3)"
        );
        assert_eq!(algorithm_label("washout"), "washout");
        assert_eq!(algorithm_label("washout6-yaw"), "6-DoF washout");
        assert_eq!(algorithm_label("mpc-bad"), "mpc-bad");
    }
}
