//! The figures of `mca study` that are not runs of a controller: Fig. 2, the convergence of
//! the GA and BOA runs ([`convergence`]); Fig. 3, the box plot of their best fitness
//! ([`boxplot`]); Fig. 4, the vehicle signals of the drive ([`reference()`]).

use crate::PlotError;
use crate::time::plot_err;
use mca_cueing::ChannelDrive;
use mca_tuning::horizon_runs;
use mca_tuning::study::{Algo, RunRecord};
use plotters::prelude::*;
use std::path::Path;

/// A titled panel: title, y label, points.
type Panel<'a> = (&'a str, &'a str, Vec<(f64, f64)>);

/// Fig. 2: best fitness per iteration of every run, GA and BOA side by side (one style per run:
/// colour, dash, marker and width, see [`crate::style`]; the legend beside each panel).
pub fn convergence(path: &Path, runs: &[RunRecord]) -> Result<(), PlotError> {
    let err2 = plot_err("fig2");
    let root = SVGBackend::new(path, (1400, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err2(&e))?;
    let panels = root.split_evenly((1, 2));
    for (area, algo) in panels.iter().zip([Algo::Ga, Algo::Boa]) {
        let series: Vec<crate::Series> = runs
            .iter()
            .filter(|r| r.algo == algo)
            .enumerate()
            .map(|(i, r)| {
                let pts = r.convergence.iter().filter(|c| c.best.is_finite());
                crate::Series {
                    label: format!("run {}", r.run + 1),
                    x: pts.clone().map(|c| c.iteration as f64).collect(),
                    y: pts.map(|c| c.best).collect(),
                    style: crate::style(i),
                }
            })
            .collect();
        let title = format!("{} convergence", algo.as_str().to_uppercase());
        let axes = crate::Axes {
            title: &title,
            x_desc: "iteration",
            y_desc: "best fitness J",
            limit: None,
            min_legend: 0,
        };
        crate::panel(area, &axes, &series, None)?;
    }
    root.present().map_err(|e| err2(&e))?;
    Ok(())
}

/// Quartiles by linear interpolation (type 7).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 < sorted.len() {
        sorted[i] + f * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

/// Fig. 3: box plot (median, quartiles, whiskers to the extreme values within 1.5 IQR, outliers)
/// of the runs' best fitness.
pub fn boxplot(path: &Path, runs: &[RunRecord]) -> Result<(), PlotError> {
    let err3 = plot_err("fig3");
    let root = SVGBackend::new(path, (700, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err3(&e))?;
    let data: Vec<(Algo, Vec<f64>)> = [Algo::Ga, Algo::Boa]
        .into_iter()
        .map(|a| {
            let mut v = horizon_runs::fitness_of(runs, a);
            v.sort_by(f64::total_cmp);
            (a, v)
        })
        .collect();
    let all: Vec<f64> = data.iter().flat_map(|(_, v)| v.iter().cloned()).collect();
    if all.is_empty() {
        return Err(PlotError::Empty {
            plot: "fig3".into(),
            what: "runs",
        });
    }
    let lo = all.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = all.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let pad = ((hi - lo) * 0.1).max(1e-6);
    let mut chart = ChartBuilder::on(&root)
        .caption("Best fitness of the runs", ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..2f64, (lo - pad)..(hi + pad))
        .map_err(|e| err3(&e))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_label_formatter(&|_| String::new())
        .y_desc("best fitness J")
        .draw()
        .map_err(|e| err3(&e))?;
    for (k, (algo, v)) in data.iter().enumerate() {
        let c = 0.5 + k as f64;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{} ({} runs)", algo.as_str().to_uppercase(), v.len()),
                (c - 0.15, lo - 0.6 * pad),
                ("sans-serif", 16),
            )))
            .map_err(|e| err3(&e))?;
        if v.is_empty() {
            continue;
        }
        let (q1, med, q3) = (quantile(v, 0.25), quantile(v, 0.5), quantile(v, 0.75));
        let iqr = q3 - q1;
        let wlo = v
            .iter()
            .cloned()
            .find(|&x| x >= q1 - 1.5 * iqr)
            .unwrap_or(q1);
        let whi = v
            .iter()
            .rev()
            .cloned()
            .find(|&x| x <= q3 + 1.5 * iqr)
            .unwrap_or(q3);
        let color = Palette99::pick(k).to_rgba();
        let w = 0.2;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(c - w, q1), (c + w, q3)],
                color.mix(0.3).filled(),
            )))
            .map_err(|e| err3(&e))?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(c - w, q1), (c + w, q3)],
                color.stroke_width(2),
            )))
            .map_err(|e| err3(&e))?;
        for seg in [
            vec![(c - w, med), (c + w, med)],
            vec![(c, q3), (c, whi)],
            vec![(c, q1), (c, wlo)],
            vec![(c - w / 2.0, whi), (c + w / 2.0, whi)],
            vec![(c - w / 2.0, wlo), (c + w / 2.0, wlo)],
        ] {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    seg,
                    BLACK.stroke_width(2),
                )))
                .map_err(|e| err3(&e))?;
        }
        chart
            .draw_series(
                v.iter()
                    .filter(|&&x| x < wlo || x > whi)
                    .map(|&x| Cross::new((c, x), 5, RED.stroke_width(2))),
            )
            .map_err(|e| err3(&e))?;
    }
    root.present().map_err(|e| err3(&e))?;
    Ok(())
}

/// Fig. 4: the vehicle signals (longitudinal acceleration and pitch rate).
pub fn reference(path: &Path, scenario: &ChannelDrive) -> Result<(), PlotError> {
    let err4 = plot_err("fig4");
    let root = SVGBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err4(&e))?;
    let panels = root.split_evenly((2, 1));
    let samples: Vec<_> = scenario.samples().collect();
    let series: [Panel<'_>; 2] = [
        (
            "(a) vehicle longitudinal acceleration",
            "a_x (m/s²)",
            samples.iter().map(|s| (s.t, s.a)).collect(),
        ),
        (
            "(b) vehicle pitch rate",
            "ω_θ (rad/s)",
            samples.iter().map(|s| (s.t, s.w)).collect(),
        ),
    ];
    for (area, (title, ylab, pts)) in panels.iter().zip(series) {
        let t0 = pts.first().map_or(0.0, |p| p.0);
        let t1 = pts.last().map_or(1.0, |p| p.0).max(t0 + 1e-6);
        let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let pad = ((hi - lo) * 0.08).max(1e-9);
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
            .map_err(|e| err4(&e))?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(ylab)
            .draw()
            .map_err(|e| err4(&e))?;
        chart
            .draw_series(LineSeries::new(pts, BLUE.stroke_width(2)))
            .map_err(|e| err4(&e))?;
    }
    root.present().map_err(|e| err4(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::quantile;

    #[test]
    fn quantiles_interpolate_linearly_between_order_statistics() {
        let v = [1.0, 2.0, 4.0, 8.0, 16.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 0.5), 4.0);
        assert_eq!(quantile(&v, 1.0), 16.0);
        // h = 4 · 0.25 = 1: the second value; h = 4 · 0.75 = 3: the fourth.
        assert_eq!(quantile(&v, 0.25), 2.0);
        assert_eq!(quantile(&v, 0.75), 8.0);
        // h = 4 · 0.6 = 2.4: 4 + 0.4 · (8 − 4).
        assert!((quantile(&v, 0.6) - 5.6).abs() < 1e-12);
        assert_eq!(quantile(&[3.0], 0.5), 3.0);
    }
}
