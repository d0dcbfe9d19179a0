//! `centrode synth`: optimize a problem file's design and write result.json, best.toml and
//! synthesis.svg.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use centrode::optim::{Budget, BudgetError};
use centrode::problem::Problem;
use centrode::report::view::View;
use centrode::report::{plot, write_set, Content};
use centrode::synthesis::report::{report, summary_lines};
use centrode::synthesis::{synthesize, SynthOptions};

use super::{interrupt_flag, parse_method, title_or};

/// The command line of `synth`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Problem file (TOML) with a [synthesis] section.
    pub file: PathBuf,
    /// Optimizer: auto (exploration, raced Levenberg-Marquardt, a stopping rule, a constrained
    /// polish), lbfgs, lm, sqp, nelder-mead (multi-start local methods), de, pso, cmaes
    /// (global), or GLOBAL+LOCAL such as de+lbfgs (global search, then local polish).
    #[arg(long, default_value = "auto")]
    pub optimizer: String,
    /// Starts of a multi-start local method (the file's design is the first; 0: as many
    /// as the budget allows) [default: the file's [synthesis.optimizer.multistart], else 0].
    #[arg(long)]
    pub starts: Option<usize>,
    /// Population of DE, PSO and CMA-ES (0: each method's automatic size) [default: the
    /// file's [synthesis.optimizer] tables, else 0].
    #[arg(long)]
    pub population: Option<usize>,
    /// Seed of every random choice [default: the file's [synthesis.optimizer].seed, else 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Objective evaluations allowed, an upper bound [default: 75000 for auto, which stops
    /// by its own rule, 20000 for the others].
    #[arg(long)]
    pub budget: Option<u64>,
    /// Wall-clock limit in seconds.
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Also write synthesis.html: the optimized mechanism animated over the target inputs,
    /// with the targets and the achieved points (one self-contained page).
    #[arg(long)]
    pub html: bool,
    /// Also write synthesis.png (the plot rendered by resvg).
    #[arg(long)]
    pub png: bool,
    /// Also write best.dxf: the optimized linkage at its initial pose for CAD (a layer per
    /// body, units from the file).
    #[arg(long)]
    pub dxf: bool,
    /// Also write errors.svg (and with --png errors.png): the error at every target point
    /// against the input.
    #[arg(long)]
    pub plot_input: bool,
    /// The plot's window, x0,x1,y0,y1 in the file's length unit [default: around the
    /// mechanism, its paths and its targets].
    #[arg(long, value_parser = super::parse_view, allow_hyphen_values = true)]
    pub view: Option<[f64; 4]>,
}

/// `centrode synth FILE ...`.
pub fn command(a: &Args) -> Result<()> {
    let method = parse_method("--optimizer", &a.optimizer)?;
    let budget = Budget::new(method, a.budget, a.seconds).map_err(|e| match e {
        BudgetError::NoEvaluations => anyhow::anyhow!("--budget: {e}"),
        BudgetError::Seconds(_) => anyhow::anyhow!("--seconds: {e}"),
    })?;
    let max_evaluations = budget.max_evaluations;
    let interrupt = interrupt_flag();
    let problem = Problem::load(&a.file)?;
    problem.validate()?;
    let sp = problem.synthesis()?;
    let mut settings = problem.optimizer_settings()?;
    if let Some(seed) = a.seed {
        settings.seed = seed;
    }
    if let Some(starts) = a.starts {
        settings.multistart.starts = starts;
    }
    if let Some(p) = a.population {
        settings = settings.with_population(p);
    }
    let opts = SynthOptions {
        method,
        settings,
        threads: a.threads,
        budget: budget.with_interrupt(interrupt),
    };
    let bar = (!a.quiet).then(|| {
        let b = indicatif::ProgressBar::new(max_evaluations);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{spinner} {prefix} [{bar:30}] {pos}/{len} evaluations, {elapsed} | best {msg}",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        b.set_prefix(method.name());
        b
    });
    let progress = |evals: u64, best: f64| {
        if let Some(b) = &bar {
            b.set_position(evals.min(max_evaluations));
            b.set_message(format!("{best:.6e}"));
        }
    };
    let result = synthesize(&sp, &opts, Some(&progress))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let mut rep = report(&a.file.display().to_string(), &sp, &result, &opts);
    let best = super::design_file(
        &problem,
        &sp,
        &result.best_z,
        &mut rep,
        &a.out.join("best.toml"),
    )?;
    let svg = plot::synthesis_plot(&sp, &result.best_z, &rep, a.view)?;
    let page = match (&best, a.html) {
        (Some(best), true) => Some(viewer_page(&a.out.join("best.toml"), best, &sp, &rep)?),
        _ => None,
    };
    let json = serde_json::to_string_pretty(&rep).context("serialising result.json")?;
    let mut files: Vec<(String, Content)> = vec![("result.json".into(), json.into())];
    let written = best.is_some();
    if let Some(best) = best {
        files.push(("best.toml".into(), best.into()));
    }
    if a.png {
        let (name, png) = super::png_of("synthesis.svg", &svg)?;
        files.push((name, png.into()));
    }
    files.push(("synthesis.svg".into(), svg.into()));
    if a.plot_input {
        let title = if sp.title().is_empty() {
            a.file.display().to_string()
        } else {
            sp.title().to_string()
        };
        let svg = centrode::report::input_plot::target_error_plot(&rep, sp.length_unit(), &title)?;
        if a.png {
            let (name, png) = super::png_of("errors.svg", &svg)?;
            files.push((name, png.into()));
        }
        files.push(("errors.svg".into(), svg.into()));
    }
    // The design as CAD where it loads as a problem (as best.toml is written).
    if a.dxf && written {
        let mut design = sp.mechanism().clone();
        let mut x0 = vec![0.0; design.n_x()];
        sp.initial_coordinates(&result.best_z, &mut x0);
        design.set_initial_coordinates(&x0);
        let dxf = centrode::report::cad::linkage_dxf(&design, sp.length_unit());
        files.push(("best.dxf".into(), dxf.into()));
    }
    if let Some(p) = page {
        files.push(("synthesis.html".into(), p.into()));
    }
    write_set(&a.out, "synth", &files)
        .with_context(|| format!("writing the results into {}", a.out.display()))?;
    // No file of an earlier run left beside this run's as if it were part of the set.
    for stale in [
        "best.toml",
        "synthesis.html",
        "synthesis.png",
        "best.dxf",
        "errors.svg",
        "errors.png",
    ] {
        let p = a.out.join(stale);
        if !files.iter().any(|(n, _)| n == stale) && p.exists() {
            std::fs::remove_file(&p)
                .with_context(|| format!("removing the stale {}", p.display()))?;
        }
    }
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    print_summary(&a.file, &a.out, &rep, &names);
    Ok(())
}

/// The viewer page of the optimized mechanism (`best`, the text of best.toml): swept over the
/// target inputs and a tenth of their span beyond (at most 361 inputs), with every centre a
/// target follows and the targets themselves.
fn viewer_page(
    path: &Path,
    best: &str,
    sp: &centrode::synthesis::SynthesisProblem,
    rep: &centrode::synthesis::SynthReport,
) -> Result<String> {
    use centrode::synthesis::model::Follows;
    let problem = Problem::parse(path, best).context("reading back best.toml")?;
    let mech = problem.mechanism()?;
    let inputs = rep
        .targets
        .iter()
        .flat_map(|t| t.points.iter().map(|p| p.input_deg));
    let (lo, hi) = inputs.fold((0.0f64, 0.0f64), |(a, b), d| (a.min(d), b.max(d)));
    let margin = 0.1 * (hi - lo).max(10.0);
    let (lo, hi) = (lo - margin, hi + margin);
    let steps = 360usize;
    let mut request = centrode::analysis::AnalysisRequest {
        title: rep.title.clone(),
        phi: (0..=steps)
            .map(|k| (lo + (hi - lo) * k as f64 / steps as f64).to_radians())
            .collect(),
        ..Default::default()
    };
    for t in sp.targets() {
        if let Follows::Icr {
            body, relative_to, ..
        } = t.follows
        {
            if !request.centres.contains(&(body, relative_to)) {
                request = request.with_centre(body, relative_to);
            }
        }
    }
    let drawn = centrode::report::drawn::Drawn::of(&centrode::analysis::analyze(&mech, &request));
    let units = problem.file.units.as_deref().unwrap_or("");
    let mut view = View::of_analysis(&mech, units, &request, &drawn).with_targets(sp, rep);
    if let Some(map) = problem.input_map() {
        let theta0 = sp.driver_angle(&mech.initial_coordinates()).0;
        view = view.with_input_map(&map, theta0);
    }
    Ok(view.html())
}

fn print_summary(file: &Path, out: &Path, rep: &centrode::synthesis::SynthReport, files: &[&str]) {
    say!("{}", title_or(&rep.title, file));
    for l in summary_lines(rep) {
        say!("  {l}");
    }
    let names: Vec<&String> = rep.design.keys().collect();
    let width = names.iter().map(|n| n.len()).max().unwrap_or(0);
    for (name, v) in &rep.design {
        let unit = rep.design_units.get(name).map_or("", String::as_str);
        say!("  {}", format!("{name:<width$} {v:.6} {unit}").trim_end());
    }
    let (last, rest) = files.split_last().map_or(("", &[][..]), |(l, r)| (*l, r));
    say!("  wrote {}/{} and {last}", out.display(), rest.join(", "));
}
