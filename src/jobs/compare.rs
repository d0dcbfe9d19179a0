//! `centrode compare`: every optimizer N times with different seeds under one budget, with a
//! fair count of cost, a table (compare.md, compare.csv, runs.csv), a convergence plot
//! (convergence.svg) and each optimizer's best design as a problem file.
//!
//! Cost: objective evaluations, gradient evaluations, and the measured cost of an evaluation
//! with gradient in objective-evaluation equivalents (c = time(F and gradient) / time(F) on
//! the problem's design), so a run costs (evaluations - gradients) + c * gradients. The search
//! itself counts evaluations only, so results do not depend on the timing.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result};
use plotters::prelude::*;
use serde::Serialize;

use crate::jobs::synth::{self, SynthOptions};
use crate::optim::{self, Budget, Method, OptimResult, Settings};
use crate::problem::Problem;
use crate::report::write_atomic;
use crate::synthesis::{batch, Evaluator, SynthesisProblem};

/// Options of a comparison.
#[derive(Debug, Clone)]
pub struct CompareOptions {
    pub methods: Vec<Method>,
    pub runs: usize,
    pub budget: u64,
    pub seed: u64,
    pub threads: usize,
    pub tolerance: Option<f64>,
    pub gradient_cost: Option<f64>,
    pub out: PathBuf,
    pub progress: bool,
}

/// One optimizer's row of the table.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub optimizer: String,
    pub family: String,
    pub runs: usize,
    pub best: f64,
    pub median: f64,
    pub worst: f64,
    pub successes: usize,
    pub median_evaluations_to_success: Option<f64>,
    pub median_seconds_to_success: Option<f64>,
    pub median_evaluations: f64,
    pub median_gradient_evaluations: f64,
    pub median_cost: f64,
    pub median_seconds: f64,
}

fn family(m: &Method) -> &'static str {
    match m {
        Method::Multistart(l) if l.uses_gradients() => "gradient",
        Method::Multistart(_) | Method::Global(_) => "derivative-free",
        Method::Hybrid(..) => "hybrid",
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// First (evaluations, seconds) at which a run's best reached `tol`.
fn time_to(r: &OptimResult, tol: f64) -> Option<(u64, f64)> {
    r.history.iter().find(|h| h.1 <= tol).map(|h| (h.0, h.2))
}

/// Measures c = time(F and gradient) / time(F) at the problem's design.
pub fn measure_gradient_cost(sp: &SynthesisProblem) -> f64 {
    let mut ev = Evaluator::new(sp);
    let z = sp.initial_design();
    let mut g = vec![0.0; sp.n()];
    // Alternate the two kinds in blocks until each has run for at least 0.3 s.
    let (mut tf, mut tg, mut nf, mut ng) = (0.0, 0.0, 0u32, 0u32);
    while tf < 0.3 || tg < 0.3 {
        let t = Instant::now();
        for _ in 0..20 {
            std::hint::black_box(ev.objective(&z));
        }
        tf += t.elapsed().as_secs_f64();
        nf += 20;
        let t = Instant::now();
        for _ in 0..20 {
            std::hint::black_box(ev.objective_and_gradient(&z, &mut g));
        }
        tg += t.elapsed().as_secs_f64();
        ng += 20;
    }
    let (tf, tg) = (tf / nf as f64, tg / ng as f64);
    (tg / tf.max(1e-12)).max(1.0)
}

/// The summary row of one optimizer's runs.
pub fn summarise(m: &Method, runs: &[OptimResult], tol: Option<f64>, gradient_cost: f64) -> Row {
    let mut fs: Vec<f64> = runs.iter().map(|r| r.best_f).collect();
    let best = fs.iter().copied().fold(f64::INFINITY, f64::min);
    let worst = fs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let med = median(&mut fs);
    let hits: Vec<(u64, f64)> = tol.map_or(Vec::new(), |t| {
        runs.iter().filter_map(|r| time_to(r, t)).collect()
    });
    let mut he: Vec<f64> = hits.iter().map(|h| h.0 as f64).collect();
    let mut hs: Vec<f64> = hits.iter().map(|h| h.1).collect();
    let mut ev: Vec<f64> = runs.iter().map(|r| r.evaluations as f64).collect();
    let mut gr: Vec<f64> = runs.iter().map(|r| r.gradient_evaluations as f64).collect();
    let mut cost: Vec<f64> = runs
        .iter()
        .map(|r| {
            (r.evaluations - r.gradient_evaluations) as f64
                + gradient_cost * r.gradient_evaluations as f64
        })
        .collect();
    let mut secs: Vec<f64> = runs.iter().map(|r| r.seconds).collect();
    Row {
        optimizer: m.name(),
        family: family(m).into(),
        runs: runs.len(),
        best,
        median: med,
        worst,
        successes: hits.len(),
        median_evaluations_to_success: (!he.is_empty()).then(|| median(&mut he)),
        median_seconds_to_success: (!hs.is_empty()).then(|| median(&mut hs)),
        median_evaluations: median(&mut ev),
        median_gradient_evaluations: median(&mut gr),
        median_cost: median(&mut cost),
        median_seconds: median(&mut secs),
    }
}

/// The table as Markdown.
pub fn markdown(
    title: &str,
    rows: &[Row],
    opts: &CompareOptions,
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

fn csv_of<T: Serialize>(rows: &[T]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    Ok(w.into_inner()?)
}

#[derive(Serialize)]
struct RunRow {
    optimizer: String,
    seed: u64,
    best: f64,
    evaluations: u64,
    gradient_evaluations: u64,
    seconds: f64,
    stop: optim::StopReason,
}

/// Best-so-far of a run after `e` evaluations.
fn best_at(r: &OptimResult, e: u64) -> Option<f64> {
    r.history
        .iter()
        .take_while(|h| h.0 <= e)
        .last()
        .map(|h| h.1)
}

/// convergence.svg: median best objective against evaluations (log scales), with the band
/// between the runs' best and worst, one colour per optimizer.
pub fn convergence_plot(
    title: &str,
    results: &[(Method, Vec<OptimResult>)],
    budget: u64,
) -> Result<String> {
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
        let e = |x: &dyn std::fmt::Display| anyhow::anyhow!("plotting: {x}");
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
        let palette = [
            RGBColor(31, 119, 180),
            RGBColor(255, 127, 14),
            RGBColor(44, 160, 44),
            RGBColor(214, 39, 40),
            RGBColor(148, 103, 189),
            RGBColor(140, 86, 75),
            RGBColor(227, 119, 194),
            RGBColor(127, 127, 127),
            RGBColor(188, 189, 34),
            RGBColor(23, 190, 207),
        ];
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
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))?;
    }
    Ok(svg)
}

/// Runs the comparison; returns the rows.
pub fn run(file: &Path, opts: &CompareOptions) -> Result<Vec<Row>> {
    let problem = Problem::load(file)?;
    let sp = SynthesisProblem::from_problem(&problem)?;
    let tol = opts.tolerance.or(sp.tolerance);
    let gradient_cost = match opts.gradient_cost {
        Some(c) => c,
        None => batch::with_threads(opts.threads, || measure_gradient_cost(&sp)),
    };
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let multi = indicatif::MultiProgress::with_draw_target(if opts.progress {
        indicatif::ProgressDrawTarget::stderr()
    } else {
        indicatif::ProgressDrawTarget::hidden()
    });
    let style =
        indicatif::ProgressStyle::with_template("{prefix:>14} [{bar:24}] {pos}/{len} runs | {msg}")
            .expect("valid template")
            .progress_chars("=> ");
    let bars: Vec<indicatif::ProgressBar> = opts
        .methods
        .iter()
        .map(|m| {
            let b = multi.add(indicatif::ProgressBar::new(opts.runs as u64));
            b.set_style(style.clone());
            b.set_prefix(m.name());
            b
        })
        .collect();
    let mut results: Vec<(Method, Vec<OptimResult>)> = Vec::new();
    let mut interrupted = false;
    'all: for (m, bar) in opts.methods.iter().zip(&bars) {
        let mut runs = Vec::new();
        for k in 0..opts.runs {
            let budget = Budget {
                max_evaluations: opts.budget,
                max_seconds: f64::INFINITY,
                target: None,
                interrupt: interrupt.clone(),
            };
            let settings = Settings {
                seed: opts.seed + k as u64,
                starts: 0,
                population: 0,
            };
            let best_so_far = runs
                .iter()
                .map(|r: &OptimResult| r.best_f)
                .fold(f64::INFINITY, f64::min);
            let progress = |e: u64, f: f64| {
                bar.set_message(format!(
                    "run {}: {e} evals, best {:.4e}",
                    k + 1,
                    f.min(best_so_far)
                ))
            };
            let r = batch::with_threads(opts.threads, || {
                optim::run(*m, &sp, &settings, &budget, Some(&progress))
            });
            if r.stop == optim::StopReason::Interrupted {
                interrupted = true;
                if !runs.is_empty() {
                    results.push((*m, runs));
                }
                break 'all;
            }
            runs.push(r);
            bar.inc(1);
        }
        let best = runs.iter().map(|r| r.best_f).fold(f64::INFINITY, f64::min);
        bar.finish_with_message(format!("best {best:.4e}"));
        results.push((*m, runs));
    }
    let rows: Vec<Row> = results
        .iter()
        .map(|(m, runs)| summarise(m, runs, tol, gradient_cost))
        .collect();
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;
    let title = if sp.mech.title.is_empty() {
        file.display().to_string()
    } else {
        sp.mech.title.clone()
    };
    let md = markdown(&title, &rows, opts, tol, gradient_cost, interrupted);
    let mut run_rows = Vec::new();
    for (m, runs) in &results {
        let name = m.name();
        for (k, r) in runs.iter().enumerate() {
            run_rows.push(RunRow {
                optimizer: name.clone(),
                seed: opts.seed + k as u64,
                best: r.best_f,
                evaluations: r.evaluations,
                gradient_evaluations: r.gradient_evaluations,
                seconds: r.seconds,
                stop: r.stop,
            });
        }
    }
    let svg = convergence_plot(&title, &results, opts.budget)?;
    let writes: Vec<(String, Vec<u8>)> = vec![
        ("compare.md".into(), md.into_bytes()),
        ("compare.csv".into(), csv_of(&rows)?),
        ("runs.csv".into(), csv_of(&run_rows)?),
        ("convergence.svg".into(), svg.into_bytes()),
    ];
    for (name, bytes) in writes {
        let p = opts.out.join(&name);
        write_atomic(&p, &bytes).with_context(|| format!("writing {}", p.display()))?;
    }
    // Each optimizer's best design as a problem file.
    for (m, runs) in &results {
        let Some(best) = runs.iter().min_by(|a, b| a.best_f.total_cmp(&b.best_f)) else {
            continue;
        };
        let sopts = SynthOptions {
            method: *m,
            settings: Settings {
                seed: opts.seed,
                starts: 0,
                population: 0,
            },
            threads: opts.threads,
            max_evaluations: opts.budget,
            max_seconds: f64::INFINITY,
            out: opts.out.clone(),
            progress: false,
        };
        let rep = synth::report(file, &sp, best, &sopts);
        let text = synth::best_problem(&problem, &sp, &best.best_z, &rep)?;
        let p = opts
            .out
            .join(format!("best_{}.toml", m.name().replace('+', "_")));
        write_atomic(&p, text.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(rows)
}
