//! The `centrode` command line: parses the arguments and runs one of [`commands`].

#[macro_use]
mod commands;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
        /// Starts of a multi-start local method (the file's design is the first; 0: as many
        /// as the budget allows) [default: the file's [synthesis.optimizer.multistart], else 0].
        #[arg(long)]
        starts: Option<usize>,
        /// Population of DE, PSO and CMA-ES (0: each method's automatic size) [default: the
        /// file's [synthesis.optimizer] tables, else 0].
        #[arg(long)]
        population: Option<usize>,
        /// Seed of every random choice [default: the file's [synthesis.optimizer].seed, else 1].
        #[arg(long)]
        seed: Option<u64>,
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
        /// Directory of the shipped problems the cases run on.
        #[arg(long, default_value = "problems")]
        problems: PathBuf,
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
        } => commands::analyze::command(&file, &out, velocities),
        Command::Check { file } => commands::check::command(&file),
        Command::Bench {
            threads,
            seconds,
            problems,
        } => commands::bench::command(&problems, threads, seconds),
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
        } => commands::compare::command(&commands::compare::Args {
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
        }),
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
        } => commands::synth::command(&commands::synth::Args {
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
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
