//! The comparison table as Markdown and the convergence plot (`compare.md`,
//! `convergence.svg`).

use plotters::prelude::*;

use crate::report::FigureError;

use crate::optim::statistics::{best_at, median, Row};
use crate::optim::{Method, OptimResult};
use crate::report::plot::TAB10;

/// What a comparison ran, for the table's heading.
#[derive(Debug, Clone)]
pub struct CompareSetup {
    /// Runs per optimizer.
    pub runs: usize,
    /// First seed.
    pub seed: u64,
    /// Evaluations per run.
    pub budget: u64,
    /// Threads (0: all).
    pub threads: usize,
}

/// The table as Markdown.
pub fn markdown(
    title: &str,
    rows: &[Row],
    opts: &CompareSetup,
    tol: Option<f64>,
    gradient_cost: f64,
    interrupted: bool,
) -> String {
    let mut s = format!("# Optimizer comparison: {title}\n\n");
    s.push_str(&format!(
        "{} run(s) per optimizer, seeds {} to {}, budget {} objective evaluations per run, threads {}; success: objective <= {}; an evaluation with gradient costs {:.2} objective evaluations (measured).{}\n\n",
        opts.runs,
        opts.seed,
        opts.seed + opts.runs as u64 - 1,
        opts.budget,
        if opts.threads == 0 { "all".to_string() } else { opts.threads.to_string() },
        tol.map_or("(no tolerance set)".to_string(), |t| format!("{t:e}")),
        gradient_cost,
        if interrupted { "\n\n**Interrupted: the table covers the runs that finished.**" } else { "" }
    ));
    s.push_str("| optimizer | family | best | median | worst | success | median evals to success | median time to success (s) | median evals | median gradient evals | median cost (eval. equiv.) | median time (s) |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let opt = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |v| format!("{v:.p$}"));
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {:.4e} | {:.4e} | {:.4e} | {}/{} | {} | {} | {:.0} | {:.0} | {:.0} | {:.2} |\n",
            r.optimizer,
            r.family,
            r.best,
            r.median,
            r.worst,
            r.successes,
            r.runs,
            opt(r.median_evaluations_to_success, 0),
            opt(r.median_seconds_to_success, 2),
            r.median_evaluations,
            r.median_gradient_evaluations,
            r.median_cost,
            r.median_seconds
        ));
    }
    s
}

/// The convergence plot: per optimizer, the median over runs of the best objective after each
/// number of evaluations (log-log), with the band from the best to the worst run; distinct
/// colours and markers, the tolerance as a dashed line, the legend beside the data.
/// The objective is a weighted sum of squared lengths: its axis is in `units`^2.
pub fn convergence_plot(
    title: &str,
    units: &str,
    results: &[(Method, Vec<OptimResult>)],
    budget: u64,
    tolerance: Option<f64>,
) -> Result<String, FigureError> {
    let grid: Vec<u64> = {
        let mut g: Vec<u64> = (0..=80)
            .map(|k| (10f64.powf(k as f64 / 80.0 * (budget.max(2) as f64).log10())).round() as u64)
            .collect();
        g.dedup();
        g
    };
    let mut curves = Vec::new();
    let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (m, runs) in results {
        let mut pts = Vec::new();
        for &e in &grid {
            let mut vals: Vec<f64> = runs
                .iter()
                .filter_map(|r| best_at(r, e))
                .filter(|v| v.is_finite() && *v > 0.0)
                .collect();
            if vals.len() < runs.len() || vals.is_empty() {
                continue;
            }
            let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let med = median(&mut vals);
            ylo = ylo.min(lo);
            yhi = yhi.max(hi);
            pts.push((e as f64, med, lo, hi));
        }
        curves.push((m.name(), pts));
    }
    if let Some(t) = tolerance.filter(|t| *t > 0.0 && t.is_finite()) {
        ylo = ylo.min(t);
        yhi = yhi.max(t);
    }
    if !(ylo.is_finite() && yhi.is_finite()) {
        ylo = 1e-12;
        yhi = 1.0;
    }
    let (ylo, yhi) = (ylo / 2.0, yhi * 2.0);
    let e = |x: &dyn std::fmt::Display| FigureError::Plot(x.to_string());
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1250, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let (data, side) = root.split_horizontally(950);
        let mut chart = ChartBuilder::on(&data)
            .caption(
                format!("{title}: best objective (median over runs, band: best to worst run)"),
                ("sans-serif", 18),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(85)
            .build_cartesian_2d(
                (1f64..budget.max(2) as f64).log_scale(),
                (ylo..yhi).log_scale(),
            )
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("objective evaluations")
            .y_desc(if units.is_empty() {
                "best objective F (length unit^2)".to_string()
            } else {
                format!("best objective F ({units}^2)")
            })
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(|x| e(&x))?;
        let mut keys: Vec<(String, RGBColor, usize)> = Vec::new();
        for (k, (name, pts)) in curves.iter().enumerate() {
            if pts.is_empty() {
                continue;
            }
            let c = series_colour(k);
            let mut band: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.3)).collect();
            band.extend(pts.iter().rev().map(|p| (p.0, p.2)));
            chart
                .draw_series(std::iter::once(Polygon::new(band, c.mix(0.12).filled())))
                .map_err(|x| e(&x))?;
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.0, p.1)),
                    c.stroke_width(2),
                ))
                .map_err(|x| e(&x))?;
            // A marker every eighth grid point, a different shape per optimizer.
            let every = (pts.len() / 8).max(1);
            for p in pts.iter().skip(k % every).step_by(every) {
                draw_marker(&mut chart, (p.0, p.1), k, c).map_err(|x| e(&x))?;
            }
            keys.push((name.clone(), c, k));
        }
        let tol = tolerance.filter(|t| *t > 0.0 && t.is_finite());
        if let Some(t) = tol {
            let dash: Vec<(f64, f64)> = (0..40)
                .flat_map(|i| {
                    let a = (budget.max(2) as f64).powf(i as f64 / 40.0);
                    let b = (budget.max(2) as f64).powf((i as f64 + 0.5) / 40.0);
                    [(a, t), (b, t)]
                })
                .collect();
            for seg in dash.chunks(2) {
                chart
                    .draw_series(LineSeries::new(seg.iter().copied(), BLACK.stroke_width(1)))
                    .map_err(|x| e(&x))?;
            }
        }
        // The legend beside the data.
        let mut y = 70;
        for (name, c, k) in &keys {
            side.draw(&PathElement::new(
                vec![(10, y + 8), (40, y + 8)],
                c.stroke_width(2),
            ))
            .map_err(|x| e(&x))?;
            draw_marker_px(&side, (25, y + 8), *k, *c).map_err(|x| e(&x))?;
            side.draw(&Text::new(name.clone(), (50, y), ("sans-serif", 14)))
                .map_err(|x| e(&x))?;
            y += 22;
        }
        if let Some(t) = tol {
            for i in 0..3 {
                side.draw(&PathElement::new(
                    vec![(10 + 11 * i, y + 8), (16 + 11 * i, y + 8)],
                    BLACK.stroke_width(1),
                ))
                .map_err(|x| e(&x))?;
            }
            side.draw(&Text::new(
                format!("tolerance {t:.3e}"),
                (50, y),
                ("sans-serif", 14),
            ))
            .map_err(|x| e(&x))?;
        }
        root.present().map_err(|x| e(&x))?;
    }
    Ok(svg)
}

/// The colour of series k: the ten of TAB10, then the same ten darkened, so that no two of
/// twenty series share one (with the marker shapes, k % 4, every pair differs further).
pub(crate) fn series_colour(k: usize) -> RGBColor {
    let RGBColor(r, g, b) = TAB10[k % TAB10.len()];
    if (k / TAB10.len()).is_multiple_of(2) {
        RGBColor(r, g, b)
    } else {
        let dark = |v: u8| (f64::from(v) * 0.55) as u8;
        RGBColor(dark(r), dark(g), dark(b))
    }
}

/// Marker shape k (circle, triangle, cross, square, repeating) at a data point.
pub(crate) fn draw_marker<
    DB: DrawingBackend,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    p: (f64, f64),
    k: usize,
    c: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    match k % 4 {
        0 => chart
            .draw_series(std::iter::once(Circle::new(p, 4, c.filled())))
            .map(|_| ()),
        1 => chart
            .draw_series(std::iter::once(TriangleMarker::new(p, 6, c.filled())))
            .map(|_| ()),
        2 => chart
            .draw_series(std::iter::once(Cross::new(p, 5, c.stroke_width(2))))
            .map(|_| ()),
        _ => chart
            .draw_series(std::iter::once(
                EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], c.filled()),
            ))
            .map(|_| ()),
    }
}

/// The same marker at a pixel position of the legend.
pub(crate) fn draw_marker_px<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    p: (i32, i32),
    k: usize,
    c: RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    match k % 4 {
        0 => area.draw(&Circle::new(p, 4, c.filled())),
        1 => area.draw(&TriangleMarker::new(p, 6, c.filled())),
        2 => area.draw(&Cross::new(p, 5, c.stroke_width(2))),
        _ => area.draw(&Rectangle::new(
            [(p.0 - 4, p.1 - 4), (p.0 + 4, p.1 + 4)],
            c.filled(),
        )),
    }
}
