//! The `centrode` command line.

use std::io::Write;
use std::path::{Path, PathBuf};

/// println! that ends the program quietly when stdout is closed (`centrode check f | head`).
macro_rules! say {
    ($($t:tt)*) => {
        if writeln!(std::io::stdout(), $($t)*).is_err() {
            std::process::exit(0)
        }
    };
}
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

use centrode::analysis::analyze;
use centrode::jobs::compare::{self, CompareOptions};
use centrode::jobs::synth::{self, SynthOptions};
use centrode::model::{Driver, Mechanism};
use centrode::optim::{Method, Settings};
use centrode::problem::Problem;
use centrode::{plot, report};

#[derive(Parser)]
#[command(
    name = "centrode",
    version,
    about = "Planar mechanism analysis and synthesis in nodal coordinates"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Sweep the input range: poses, instant centres, residuals (writes analysis.csv and analysis.svg).
    Analyze {
        /// Problem file (TOML).
        file: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Add each moving point's velocity per unit input (<point>_vx, <point>_vy).
        #[arg(long)]
        velocities: bool,
    },
    /// Optimize the design of a problem file's [synthesis] section (writes result.json,
    /// best.toml and synthesis.svg).
    Synth {
        /// Problem file (TOML) with a [synthesis] section.
        file: PathBuf,
        /// Optimizer: lbfgs, lm, sqp, nelder-mead (multi-start local methods), de, pso, cmaes
        /// (global), or GLOBAL+LOCAL such as de+lbfgs (global search, then local polish).
        #[arg(long, default_value = "lbfgs")]
        optimizer: String,
        /// Starts of multi-start L-BFGS (the file's design is the first; 0: as many as the
        /// budget allows).
        #[arg(long, default_value_t = 0)]
        starts: usize,
        /// Population of DE (0: 10 per variable, 30 to 200).
        #[arg(long, default_value_t = 0)]
        population: usize,
        /// Seed of every random choice.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Objective evaluations allowed.
        #[arg(long, default_value_t = 20_000)]
        budget: u64,
        /// Wall-clock limit in seconds.
        #[arg(long)]
        seconds: Option<f64>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Run every optimizer several times under one budget and compare them (writes
    /// compare.md, compare.csv, runs.csv, convergence.svg and best_<optimizer>.toml).
    Compare {
        /// Problem file (TOML) with a [synthesis] section.
        file: PathBuf,
        /// Comma-separated optimizers (default: all single methods and the hybrids with L-BFGS).
        #[arg(long, value_delimiter = ',')]
        optimizers: Option<Vec<String>>,
        /// Runs per optimizer (seeds S, S+1, ...).
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Objective evaluations per run.
        #[arg(long, default_value_t = 5_000)]
        budget: u64,
        /// First seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Objective counted as success (default: the problem file's tolerance).
        #[arg(long)]
        tolerance: Option<f64>,
        /// Cost of an evaluation with gradient in objective evaluations (default: measured).
        #[arg(long)]
        gradient_cost: Option<f64>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress display.
        #[arg(long)]
        quiet: bool,
    },
    /// Measure throughput (position solves, sweeps with centres, objective and gradient
    /// evaluations, candidate batches on 1 and N threads) and print a table.
    Bench {
        /// Thread count compared with one thread on candidate batches.
        #[arg(long, default_value_t = 2)]
        threads: usize,
        /// Seconds of measurement per case.
        #[arg(long, default_value_t = 1.0)]
        seconds: f64,
    },
    /// Validate a problem file and print what it describes.
    Check {
        /// Problem file (TOML).
        file: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Analyze {
            file,
            out,
            velocities,
        } => run_analyze(&file, &out, velocities),
        Command::Check { file } => run_check(&file),
        Command::Bench { threads, seconds } => run_bench(threads, seconds),
        Command::Compare {
            file,
            optimizers,
            runs,
            budget,
            seed,
            threads,
            tolerance,
            gradient_cost,
            out,
            quiet,
        } => run_compare(
            &file,
            optimizers,
            runs,
            budget,
            seed,
            threads,
            tolerance,
            gradient_cost,
            out,
            quiet,
        ),
        Command::Synth {
            file,
            optimizer,
            starts,
            population,
            seed,
            threads,
            budget,
            seconds,
            out,
            quiet,
        } => run_synth(
            &file, &optimizer, starts, population, seed, threads, budget, seconds, out, quiet,
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn load(file: &Path) -> Result<(Problem, Mechanism)> {
    let problem = Problem::load(file)?;
    let mech = Mechanism::from_problem(&problem)?;
    Ok((problem, mech))
}

fn run_analyze(file: &Path, out: &Path, velocities: bool) -> Result<()> {
    let (_, mech) = load(file)?;
    let analysis = analyze(&mech, &mech.analysis_phi);
    let csv = report::analysis_csv(&mech, &analysis, velocities);
    let svg =
        plot::analysis_plot(&mech, &analysis).map_err(|e| anyhow::anyhow!("plotting: {e}"))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let csv_path = out.join("analysis.csv");
    let svg_path = out.join("analysis.svg");
    report::write_atomic(&csv_path, &csv)
        .with_context(|| format!("writing {}", csv_path.display()))?;
    report::write_atomic(&svg_path, svg.as_bytes())
        .with_context(|| format!("writing {}", svg_path.display()))?;

    let s = analysis.summary();
    say!(
        "{}",
        if mech.title.is_empty() {
            file.display().to_string()
        } else {
            mech.title.clone()
        }
    );
    say!("  inputs assembled: {} of {}", s.assembled, s.inputs);
    if s.assembled_ranges.is_empty() {
        say!("  assembled input range: none");
    }
    for r in &s.assembled_ranges {
        say!(
            "  assembled input range: {} to {} deg",
            r.from_deg,
            r.to_deg
        );
    }
    say!(
        "  largest residual 1/2|Phi|^2: {:.3e} (at {} deg)",
        s.largest_residual.0,
        s.largest_residual.1
    );
    for (r, &(i, j)) in mech.icr_requests.iter().enumerate() {
        let name = format!(
            "{} relative to {}",
            mech.bodies[i].name, mech.bodies[j].name
        );
        match s.at_infinity[r].as_slice() {
            [] => say!("  centre of {name}: no input with the centre at infinity"),
            v => say!(
                "  centre of {name}: at infinity at {} input(s): {}",
                v.len(),
                list_degrees(v)
            ),
        }
        if !s.undefined[r].is_empty() {
            say!(
                "  centre of {name}: undefined (relative rest or singular) at {}",
                list_degrees(&s.undefined[r])
            );
        }
    }
    say!("  wrote {} and {}", csv_path.display(), svg_path.display());
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn run_synth(
    file: &Path,
    optimizer: &str,
    starts: usize,
    population: usize,
    seed: u64,
    threads: usize,
    budget: u64,
    seconds: Option<f64>,
    out: PathBuf,
    quiet: bool,
) -> Result<()> {
    let method = Method::parse(optimizer).with_context(|| {
        format!(
            "--optimizer {optimizer}: unknown optimizer (choose one of {})",
            Method::names()
        )
    })?;
    if budget == 0 {
        anyhow::bail!("--budget must be at least 1");
    }
    if let Some(s) = seconds {
        if !(s > 0.0) {
            anyhow::bail!("--seconds must be positive, got {s}");
        }
    }
    let opts = SynthOptions {
        method,
        settings: Settings {
            seed,
            starts,
            population,
        },
        threads,
        max_evaluations: budget,
        max_seconds: seconds.unwrap_or(f64::INFINITY),
        out: out.clone(),
        progress: !quiet,
    };
    let rep = synth::run(file, &opts)?;
    say!(
        "{}",
        if rep.title.is_empty() {
            file.display().to_string()
        } else {
            rep.title.clone()
        }
    );
    say!(
        "  optimizer {} (seed {}): objective {:.6e} after {} evaluations ({} with gradient) in {:.1} s, stopped: {:?}",
        rep.optimizer, seed, rep.objective, rep.evaluations, rep.gradient_evaluations, rep.wall_seconds, rep.stop
    );
    let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    say!(
        "  point error: RMS {}, max {}",
        fmt(rep.rms_error),
        fmt(rep.max_error)
    );
    if rep.assembled_at_every_target {
        say!("  assembled at every target point");
    } else {
        say!(
            "  NOT assembled at {} target point(s)",
            rep.unassembled_points
        );
    }
    for (name, v) in &rep.design {
        say!("  {name:<12} {v:.6}");
    }
    say!(
        "  wrote {}/result.json, best.toml and synthesis.svg",
        out.display()
    );
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn run_compare(
    file: &Path,
    optimizers: Option<Vec<String>>,
    runs: usize,
    budget: u64,
    seed: u64,
    threads: usize,
    tolerance: Option<f64>,
    gradient_cost: Option<f64>,
    out: PathBuf,
    quiet: bool,
) -> Result<()> {
    let methods = match optimizers {
        None => Method::all(),
        Some(names) => names
            .iter()
            .map(|n| {
                Method::parse(n.trim()).with_context(|| {
                    format!(
                        "--optimizers: unknown optimizer \"{n}\" (choose from {})",
                        Method::names()
                    )
                })
            })
            .collect::<Result<Vec<_>>>()?,
    };
    if runs == 0 || budget == 0 {
        anyhow::bail!("--runs and --budget must be at least 1");
    }
    if let Some(t) = tolerance {
        if !(t.is_finite() && t >= 0.0) {
            anyhow::bail!("--tolerance must be finite and non-negative, got {t}");
        }
    }
    if let Some(c) = gradient_cost {
        if !(c.is_finite() && c > 0.0) {
            anyhow::bail!("--gradient-cost must be positive, got {c}");
        }
    }
    let opts = CompareOptions {
        methods,
        runs,
        budget,
        seed,
        threads,
        tolerance,
        gradient_cost,
        out: out.clone(),
        progress: !quiet,
    };
    let rows = compare::run(file, &opts)?;
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap_or_default();
    say!("{md}");
    say!(
        "wrote {}/compare.md, compare.csv, runs.csv, convergence.svg and {} best_*.toml",
        out.display(),
        rows.len()
    );
    Ok(())
}

fn run_bench(threads: usize, seconds: f64) -> Result<()> {
    if threads == 0 {
        anyhow::bail!("--threads must be at least 1");
    }
    if !(seconds > 0.0 && seconds.is_finite()) {
        anyhow::bail!("--seconds must be positive, got {seconds}");
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let ticks = centrode::jobs::bench::cpu_ticks();
    let (lines, speedups) = centrode::jobs::bench::run(threads, seconds)?;
    let ceiling = centrode::jobs::bench::machine_ceiling(threads, seconds)?;
    let stolen = centrode::jobs::bench::steal_share(ticks, centrode::jobs::bench::cpu_ticks());
    say!(
        "centrode {} bench on {cores} core(s), {seconds} s per case",
        env!("CARGO_PKG_VERSION")
    );
    say!(
        "{}",
        centrode::jobs::bench::table(&lines, threads, &speedups, ceiling)
    );
    if let Some(share) = stolen {
        say!(
            "CPU time taken by the hypervisor for others during the run (steal time): {:.1} %",
            100.0 * share
        );
    }
    Ok(())
}

fn list_degrees(v: &[f64]) -> String {
    let shown: Vec<String> = v.iter().take(8).map(|d| format!("{d} deg")).collect();
    if v.len() > 8 {
        format!("{}, ...", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

fn run_check(file: &Path) -> Result<()> {
    let (_, mech) = load(file)?;
    say!("{}: valid", file.display());
    if !mech.title.is_empty() {
        say!("title: {}", mech.title);
    }
    say!("points ({}):", mech.points.len());
    for p in &mech.points {
        say!(
            "  {:<8} ({}, {}){}",
            p.name,
            p.initial.x,
            p.initial.y,
            if p.fixed { "  fixed" } else { "" }
        );
    }
    say!("bodies ({}):", mech.bodies.len());
    for (b, body) in mech.bodies.iter().enumerate() {
        let names: Vec<&str> = body
            .points
            .iter()
            .map(|&p| mech.points[p].name.as_str())
            .collect();
        say!(
            "  {:<8} [{}]{}",
            body.name,
            names.join(", "),
            if b == mech.ground { "  ground" } else { "" }
        );
    }
    say!("joints ({}):", mech.joints().len());
    for j in mech.joints() {
        let names: Vec<&str> = j
            .bodies
            .iter()
            .map(|&b| mech.bodies[b].name.as_str())
            .collect();
        say!(
            "  {:<8} joins {}",
            mech.points[j.point].name,
            names.join(", ")
        );
    }
    match mech.driver {
        Driver::Segment { from, to, body } => say!(
            "driver: absolute rotation of segment {}-{} (body {})",
            mech.points[from].name,
            mech.points[to].name,
            mech.bodies[body].name
        ),
        Driver::Relative { body, relative_to } => say!(
            "driver: rotation of {} relative to {}",
            mech.bodies[body].name,
            mech.bodies[relative_to].name
        ),
    }
    let cs = centrode::constraints::ConstraintSet::new(&mech);
    say!(
        "degrees of freedom: 1 ({} moving coordinates, {} rigid-body equations, {} with the driver)",
        mech.n_q(),
        cs.n_body_equations(),
        cs.n_rows
    );
    let mut solver =
        centrode::position::PositionSolver::new(&cs, mech.length_scale(), Default::default());
    let x0 = mech.initial_coordinates();
    let mut xdot = vec![0.0; mech.n_x()];
    match solver.velocity(&cs, &x0, &x0, 0.0, &mut xdot) {
        Ok(()) => say!("initial configuration: regular (the driver moves every moving point)"),
        Err(_) => {
            say!("initial configuration: singular Jacobian (a limit or dead-centre position)")
        }
    }
    let plan = centrode::icr::KennedyPlan::new(&mech);
    let n = mech.bodies.len();
    say!(
        "instant centres: {} primary, {} found by Kennedy's theorem, {} of {} in all (the rest by velocity analysis)",
        plan.primary.len(),
        plan.steps.len(),
        plan.primary.len() + plan.steps.len(),
        n * (n - 1) / 2
    );
    say!(
        "analysis: {} input value(s), {} requested centre(s)",
        mech.analysis_phi.len(),
        mech.icr_requests.len()
    );
    Ok(())
}
