//! The comparison table as Markdown and the convergence plot (`compare.md`,
//! `convergence.svg`).

use plotters::prelude::*;

use crate::optim::compare::{best_at, median, Row};
use crate::optim::{Method, OptimResult};
use crate::report::plot::{legend_and_present, TAB10};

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

/// convergence.svg: median best objective against evaluations (log scales), with the band
/// between the runs' best and worst, one colour per optimizer.
pub fn convergence_plot(
    title: &str,
    results: &[(Method, Vec<OptimResult>)],
    budget: u64,
) -> Result<String, String> {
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
    if !(ylo.is_finite() && yhi.is_finite()) {
        ylo = 1e-12;
        yhi = 1.0;
    }
    let (ylo, yhi) = (ylo / 2.0, yhi * 2.0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 700)).into_drawing_area();
        let e = |x: &dyn std::fmt::Display| format!("plotting: {x}");
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{title}: best objective (median, band = best to worst run)"),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(
                (1f64..budget.max(2) as f64).log_scale(),
                (ylo..yhi).log_scale(),
            )
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("objective evaluations")
            .y_desc("best objective")
            .draw()
            .map_err(|x| e(&x))?;
        let palette = TAB10;
        for (k, (name, pts)) in curves.iter().enumerate() {
            if pts.is_empty() {
                continue;
            }
            let c = palette[k % palette.len()];
            let mut band: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.3)).collect();
            band.extend(pts.iter().rev().map(|p| (p.0, p.2)));
            chart
                .draw_series(std::iter::once(Polygon::new(band, c.mix(0.15).filled())))
                .map_err(|x| e(&x))?;
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.0, p.1)),
                    c.stroke_width(2),
                ))
                .map_err(|x| e(&x))?
                .label(name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        legend_and_present(&mut chart, &root)?;
    }
    Ok(svg)
}
