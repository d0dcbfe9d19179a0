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
        /// Add each moving point's velocity (<point>_vx, <point>_vy) and, with --angles, each
        /// body's angular velocity (omega_<body>): per unit input, or in time at the file's
        /// [analysis].input_speed.
        #[arg(long)]
        velocities: bool,
        /// Add accelerations (<point>_ax, <point>_ay; alpha_<body> with --angles) and the
        /// velocities.
        #[arg(long)]
        accelerations: bool,
        /// Add each moving body's rotation from its initial pose (angle_<body>, deg) and the
        /// transmission angle of each joint of two moving binary links (transmission_<joint>,
        /// deg).
        #[arg(long)]
        angles: bool,
        /// Also write analysis.html: the mechanism animated over the sweep (one
        /// self-contained page).
        #[arg(long)]
        html: bool,
        /// Also write analysis.png (the plot rendered by resvg).
        #[arg(long)]
        png: bool,
        /// Also write linkage.dxf: the linkage at its initial pose for CAD (a layer per
        /// body, units from the file).
        #[arg(long)]
        dxf: bool,
        /// Also write input.svg (and with --png input.png): the bodies' rotations, the
        /// transmission angles and the velocity ratios against the input.
        #[arg(long)]
        plot_input: bool,
        /// The plot's window, x0,x1,y0,y1 in the file's length unit [default: around the
        /// mechanism and its paths].
        #[arg(long, value_parser = commands::parse_view, allow_hyphen_values = true)]
        view: Option<[f64; 4]>,
    },
    /// Write the animated HTML viewer of a problem file's analysis (a best.toml of synth
    /// included) without the CSV and plot.
    View {
        /// Problem file (TOML).
        file: PathBuf,
        /// The page to write [default: FILE with the extension .html].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Optimize the design of a problem file's [synthesis] section (writes result.json,
    /// best.toml and synthesis.svg).
    Synth(commands::synth::Args),
    /// Run every optimizer several times under one budget and compare them (writes
    /// compare.md, compare.csv, runs.csv, convergence.svg and best_<optimizer>.toml).
    Compare(commands::compare::Args),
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
    /// Every exact solution of a problem's targets by homotopy continuation: four or five
    /// poses (Burmester), three to five precision points of function generation
    /// (Freudenstein), five timed or nine free path points (writes solution_NNN.toml and
    /// solutions.json).
    Exact {
        /// Problem file (TOML) whose targets make a square system.
        file: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Seed of the homotopy's random gamma and chart.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Campaigns: problems x optimizers x seeds x budgets planned as tasks with stable ids,
    /// run by shards of a job array (Slurm, or any runner with an index), merged into one
    /// comparison.
    #[command(subcommand)]
    Campaign(commands::campaign::Args),
    /// Validate a problem file and print what it describes.
    Check {
        /// Problem file (TOML).
        file: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Ctrl-C from the first instant of a long command: the flag is installed before any work.
    if matches!(
        cli.command,
        Command::Synth(_) | Command::Compare(_) | Command::Analyze { .. } | Command::Campaign(_)
    ) {
        commands::interrupt_flag();
    }
    let result = match cli.command {
        Command::Analyze {
            file,
            out,
            velocities,
            accelerations,
            angles,
            html,
            png,
            dxf,
            plot_input,
            view,
        } => commands::analyze::command(
            &file,
            &out,
            centrode::report::CsvColumns { velocities, angles },
            accelerations,
            commands::analyze::Pages {
                html,
                png,
                dxf,
                input: plot_input,
                view,
            },
        ),
        Command::View { file, out } => commands::analyze::view(&file, out.as_deref()),
        Command::Check { file } => commands::check::command(&file),
        Command::Exact { file, out, seed } => commands::exact::command(&file, &out, seed),
        Command::Bench {
            threads,
            seconds,
            problems,
        } => commands::bench::command(&problems, threads, seconds),
        Command::Compare(args) => commands::compare::command(&args),
        Command::Synth(args) => commands::synth::command(&args),
        Command::Campaign(args) => commands::campaign::command(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", centrode::error::bounded(&format!("{e:#}")));
            ExitCode::from(2)
        }
    }
}
