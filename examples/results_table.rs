//! The results table of `docs/results.md`: every shipped synthesis problem, seeds 1 to 10,
//! the default optimizer (`auto`) and budget, on 2 threads. The error is the RMS point error
//! (in the problem's unit) or, for a problem with angle targets only, the RMS angle error.
//!
//! Run with `cargo run --release --example results_table [PROBLEM.toml ...]` from the
//! repository (default: the shipped synthesis problems).

use std::path::Path;
use std::time::Instant;

use centrode::optim::settings::AutoSettings;
use centrode::optim::{Budget, Method};
use centrode::problem::Problem;
use centrode::synthesis::report::report;
use centrode::synthesis::{synthesize, SynthOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        files = [
            "path_case2",
            "path_case3",
            "knee_fourbar",
            "knee_sixbar",
            "motion_fourbar",
            "function_fourbar",
        ]
        .iter()
        .map(|n| format!("problems/{n}.toml"))
        .collect();
    }
    println!("| problem | runs | objective best / median / worst | RMS error best / median / worst | runs in the best basin | stops | wall time per run |");
    println!("|---|---|---|---|---|---|---|");
    for file in &files {
        let problem = Problem::load(Path::new(file))?;
        let sp = problem.synthesis()?;
        let mut rows = Vec::new();
        for seed in 1..=10u64 {
            let mut settings = problem.optimizer_settings()?;
            settings.seed = seed;
            let opts = SynthOptions {
                method: Method::Auto,
                settings,
                threads: 2,
                budget: Budget::evaluations(AutoSettings::DEFAULT_BUDGET),
            };
            let t = Instant::now();
            let result = synthesize(&sp, &opts, None)?;
            let seconds = t.elapsed().as_secs_f64();
            let rep = report(file, &sp, &result, &opts);
            let in_best = rep.basins.first().map_or(0, |b| b.count);
            rows.push((
                rep.objective,
                // A function generator has angle errors only.
                rep.rms_error
                    .or(rep.rms_angle_error_deg)
                    .unwrap_or(f64::NAN),
                in_best,
                rep.stop,
                seconds,
            ));
        }
        let sorted = |k: fn(&(f64, f64, u64, centrode::optim::StopReason, f64)) -> f64| {
            let mut v: Vec<f64> = rows.iter().map(k).collect();
            v.sort_by(f64::total_cmp);
            v
        };
        let (f, e, t) = (sorted(|r| r.0), sorted(|r| r.1), sorted(|r| r.4));
        let med = |v: &[f64]| 0.5 * (v[4] + v[5]);
        let mut stops: Vec<String> = rows
            .iter()
            .map(|r| centrode::synthesis::report::stop_text(r.3).to_string())
            .collect();
        stops.sort();
        stops.dedup();
        let angles_only = sp.targets.iter().all(|t| !t.follows.has_position());
        let units = if angles_only {
            " deg".to_string()
        } else if sp.units.is_empty() {
            String::new()
        } else {
            format!(" {}", sp.units)
        };
        println!(
            "| `{}` | 10 | {:.4e} / {:.4e} / {:.4e} | {:.4}{units} / {:.4}{units} / {:.4}{units} | {} | {} | {:.1} to {:.1} s |",
            Path::new(file).file_stem().and_then(|s| s.to_str()).unwrap_or(file),
            f[0],
            med(&f),
            f[9],
            e[0],
            med(&e),
            e[9],
            rows.iter().map(|r| r.2.to_string()).collect::<Vec<_>>().join(", "),
            stops.join("; "),
            t[0],
            t[9]
        );
    }
    Ok(())
}
