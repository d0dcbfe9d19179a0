//! The `centrode` command line.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

use centrode::analysis::analyze;
use centrode::model::{Driver, Mechanism};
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
    println!(
        "{}",
        if mech.title.is_empty() {
            file.display().to_string()
        } else {
            mech.title.clone()
        }
    );
    println!("  inputs assembled: {} of {}", s.assembled, s.inputs);
    if s.assembled_ranges.is_empty() {
        println!("  assembled input range: none");
    }
    for r in &s.assembled_ranges {
        println!(
            "  assembled input range: {} to {} deg",
            r.from_deg, r.to_deg
        );
    }
    println!(
        "  largest residual 1/2|Phi|^2: {:.3e} (at {} deg)",
        s.largest_residual.0, s.largest_residual.1
    );
    for (r, &(i, j)) in mech.icr_requests.iter().enumerate() {
        let name = format!(
            "{} relative to {}",
            mech.bodies[i].name, mech.bodies[j].name
        );
        match s.at_infinity[r].as_slice() {
            [] => println!("  centre of {name}: no input with the centre at infinity"),
            v => println!(
                "  centre of {name}: at infinity at {} input(s): {}",
                v.len(),
                list_degrees(v)
            ),
        }
        if !s.undefined[r].is_empty() {
            println!(
                "  centre of {name}: undefined (relative rest or singular) at {}",
                list_degrees(&s.undefined[r])
            );
        }
    }
    println!("  wrote {} and {}", csv_path.display(), svg_path.display());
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
    println!("{}: valid", file.display());
    if !mech.title.is_empty() {
        println!("title: {}", mech.title);
    }
    println!("points ({}):", mech.points.len());
    for p in &mech.points {
        println!(
            "  {:<8} ({}, {}){}",
            p.name,
            p.initial.x,
            p.initial.y,
            if p.fixed { "  fixed" } else { "" }
        );
    }
    println!("bodies ({}):", mech.bodies.len());
    for (b, body) in mech.bodies.iter().enumerate() {
        let names: Vec<&str> = body
            .points
            .iter()
            .map(|&p| mech.points[p].name.as_str())
            .collect();
        println!(
            "  {:<8} [{}]{}",
            body.name,
            names.join(", "),
            if b == mech.ground { "  ground" } else { "" }
        );
    }
    println!("joints ({}):", mech.joints().len());
    for j in mech.joints() {
        let names: Vec<&str> = j
            .bodies
            .iter()
            .map(|&b| mech.bodies[b].name.as_str())
            .collect();
        println!(
            "  {:<8} joins {}",
            mech.points[j.point].name,
            names.join(", ")
        );
    }
    match mech.driver {
        Driver::Segment { from, to, body } => println!(
            "driver: absolute rotation of segment {}-{} (body {})",
            mech.points[from].name, mech.points[to].name, mech.bodies[body].name
        ),
        Driver::Relative { body, relative_to } => println!(
            "driver: rotation of {} relative to {}",
            mech.bodies[body].name, mech.bodies[relative_to].name
        ),
    }
    let cs = centrode::constraints::ConstraintSet::new(&mech);
    println!(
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
        Ok(()) => println!("initial configuration: regular (the driver moves every moving point)"),
        Err(_) => {
            println!("initial configuration: singular Jacobian (a limit or dead-centre position)")
        }
    }
    let plan = centrode::icr::KennedyPlan::new(&mech);
    let n = mech.bodies.len();
    println!(
        "instant centres: {} primary, {} found by Kennedy's theorem, {} of {} in all (the rest by velocity analysis)",
        plan.primary.len(),
        plan.steps.len(),
        plan.primary.len() + plan.steps.len(),
        n * (n - 1) / 2
    );
    println!(
        "analysis: {} input value(s), {} requested centre(s)",
        mech.analysis_phi.len(),
        mech.icr_requests.len()
    );
    Ok(())
}
