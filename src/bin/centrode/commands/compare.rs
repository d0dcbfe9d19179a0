//! `centrode compare`: every optimizer N times with different seeds under one budget, with a
//! fair count of cost, a table (compare.md, compare.csv, runs.csv), a convergence plot
//! (convergence.svg) and each optimizer's best design as a problem file.
//!
//! Cost: objective evaluations, gradient evaluations, and the measured cost of an evaluation
//! with gradient in objective-evaluation equivalents (c = time(F and gradient) / time(F) on
//! the problem's design), so a run costs (evaluations - gradients) + c * gradients. The search
//! itself counts evaluations only, so results do not depend on the timing.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use centrode::optim::statistics::{summarise, Row, RunRow};
use centrode::optim::{self, Budget, Method, OptimResult, Settings, StopReason};
use centrode::problem::Problem;
use centrode::report::comparison::{convergence_plot, markdown, CompareSetup};
use centrode::report::{csv_of, write_set};
use centrode::synthesis::report::report;
use centrode::synthesis::{measure_gradient_cost, with_threads, SynthOptions};

use super::{interrupt_flag, parse_method, title_or};

/// Options of a comparison.
#[derive(Debug, Clone)]
struct CompareOptions {
    methods: Vec<Method>,
    runs: usize,
    budget: u64,
    seed: u64,
    threads: usize,
    tolerance: Option<f64>,
    gradient_cost: Option<f64>,
    out: PathBuf,
    progress: bool,
    png: bool,
}

/// The command line of `compare`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Problem file (TOML) with a [synthesis] section.
    pub file: PathBuf,
    /// Comma-separated optimizers (default: all single methods and the hybrids with L-BFGS).
    #[arg(long, value_delimiter = ',')]
    pub optimizers: Option<Vec<String>>,
    /// Runs per optimizer (seeds S, S+1, ...).
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Objective evaluations per run.
    #[arg(long, default_value_t = 5_000)]
    pub budget: u64,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Objective counted as success (default: the problem file's tolerance).
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Cost of an evaluation with gradient in objective evaluations (default: measured).
    #[arg(long)]
    pub gradient_cost: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// No progress display.
    #[arg(long)]
    pub quiet: bool,
    /// Also write convergence.png (the plot rendered by resvg).
    #[arg(long)]
    pub png: bool,
}

/// `centrode compare FILE ...`.
pub fn command(a: &Args) -> Result<()> {
    let methods = match &a.optimizers {
        None => Method::all(),
        Some(names) => names
            .iter()
            .map(|n| parse_method("--optimizers", n))
            .collect::<Result<Vec<_>>>()?,
    };
    if a.runs == 0 || a.budget == 0 {
        anyhow::bail!("--runs and --budget must be at least 1");
    }
    if let Some(t) = a.tolerance {
        if !(t.is_finite() && t >= 0.0) {
            anyhow::bail!("--tolerance must be finite and non-negative, got {t}");
        }
    }
    if let Some(c) = a.gradient_cost {
        if !(c.is_finite() && c > 0.0) {
            anyhow::bail!("--gradient-cost must be positive, got {c}");
        }
    }
    let opts = CompareOptions {
        methods,
        runs: a.runs,
        budget: a.budget,
        seed: a.seed,
        threads: a.threads,
        tolerance: a.tolerance,
        gradient_cost: a.gradient_cost,
        out: a.out.clone(),
        progress: !a.quiet,
        png: a.png,
    };
    let rows = run(&a.file, &opts)?;
    let md = std::fs::read_to_string(a.out.join("compare.md")).unwrap_or_default();
    say!("{md}");
    say!(
        "wrote {}/compare.md, compare.csv, runs.csv, convergence.svg{} and {} best_*.toml",
        a.out.display(),
        if a.png { ", convergence.png" } else { "" },
        rows.len()
    );
    Ok(())
}

/// Runs the comparison and writes its files; returns the rows.
fn run(file: &Path, opts: &CompareOptions) -> Result<Vec<Row>> {
    let interrupt = interrupt_flag();
    let problem = Problem::load(file)?;
    problem.validate()?;
    let sp = problem.synthesis()?;
    let base = problem.optimizer_settings()?;
    let tol = opts.tolerance.or(sp.tolerance());
    let gradient_cost = match opts.gradient_cost {
        Some(c) => c,
        None => with_threads(opts.threads, || measure_gradient_cost(&sp)),
    };
    let multi = indicatif::MultiProgress::with_draw_target(if opts.progress {
        indicatif::ProgressDrawTarget::stderr()
    } else {
        indicatif::ProgressDrawTarget::hidden()
    });
    let style =
        indicatif::ProgressStyle::with_template("{prefix:>14} [{bar:24}] {pos}/{len} runs | {msg}")
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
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
            let budget = Budget::new(*m, Some(opts.budget), None)
                .map_err(|e| anyhow::anyhow!("--budget: {e}"))?
                .with_interrupt(interrupt.clone());
            let settings = Settings {
                seed: opts.seed + k as u64,
                ..base.clone()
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
            let r = with_threads(opts.threads, || {
                optim::run(*m, &sp, &settings, &budget, Some(&progress))
            })?;
            if r.stop == StopReason::Interrupted {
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
    if results.is_empty() {
        anyhow::bail!(
            "interrupted before any run finished: nothing written into {}",
            opts.out.display()
        );
    }
    let rows: Vec<Row> = results
        .iter()
        .map(|(m, runs)| summarise(m, runs, tol, gradient_cost))
        .collect();
    let title = title_or(sp.title(), file);
    let setup = CompareSetup {
        runs: opts.runs,
        seed: opts.seed,
        budget: opts.budget,
        threads: opts.threads,
    };
    let md = markdown(&title, &rows, &setup, tol, gradient_cost, interrupted);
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
    let svg = convergence_plot(&title, sp.length_unit(), &results, opts.budget, tol)?;
    let mut writes: Vec<(String, Vec<u8>)> = vec![
        ("compare.md".into(), md.into_bytes()),
        ("compare.csv".into(), csv_of(&rows)?),
        ("runs.csv".into(), csv_of(&run_rows)?),
    ];
    if opts.png {
        writes.push(super::png_of("convergence.svg", &svg)?);
    }
    writes.push(("convergence.svg".into(), svg.into_bytes()));
    // Each optimizer's best design as a problem file.
    for (m, runs) in &results {
        let Some(best) = runs.iter().min_by(|a, b| a.best_f.total_cmp(&b.best_f)) else {
            continue;
        };
        let sopts = SynthOptions {
            method: *m,
            settings: Settings {
                seed: opts.seed,
                ..base.clone()
            },
            threads: opts.threads,
            budget: Budget::evaluations(opts.budget),
        };
        let mut rep = report(&file.display().to_string(), &sp, best, &sopts);
        // The optimizer's name as `--optimizer` takes it (`best_cmaes+lbfgs.toml`).
        let name = format!("best_{}.toml", m.name());
        let p = opts.out.join(&name);
        if let Some(text) = super::design_file(&problem, &sp, &best.best_z, &mut rep, &p)? {
            writes.push((name, text.into_bytes()));
        }
    }
    write_set(
        &opts.out,
        "compare",
        &writes
            .into_iter()
            .map(|(n, b)| (n, b.into()))
            .collect::<Vec<_>>(),
    )
    .with_context(|| format!("writing the results into {}", opts.out.display()))?;
    Ok(rows)
}
