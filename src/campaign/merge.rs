//! The merge of a campaign's results into `merged/`: per problem and budget the tables and
//! the convergence plot of `compare`; across problems the success rate and median per
//! optimizer, problem and budget, and performance and data profiles.
//!
//! Profiles (Dolan and More 2002; More and Wild 2009): an instance is a (problem, seed) pair
//! at one budget. A run converges at the first evaluation where its best objective passes
//! f <= f_L + tau (f_0 - f_L), f_0 the objective at the problem's own design, f_L the least
//! objective any run of that problem reached (every optimizer, seed and budget), tau the
//! campaign's `profile_tolerance`; t_s is that count of evaluations (infinite where it never
//! passes). The performance profile is rho_s(alpha) = share of instances with
//! t_s <= alpha min_s' t_s'; the data profile d_s(kappa) = share with t_s <= kappa (n + 1), n
//! the problem's design variables (kappa: budgets of n + 1 evaluations, a simplex gradient).
//! Only instances every optimizer has a result for enter the profiles.
//!
//! Everything is in manifest order and depends only on the result files, so the merge is the
//! same bytes whatever the shards, their order or restarts (wall times, which differ run to
//! run, are only in `timing.md`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::manifest::{Manifest, Task};
use super::run::{read_result, timing_path, TaskResult, TaskTiming};
use super::CampaignError;
use crate::optim::statistics::{family, median, summarise};
use crate::optim::{Method, OptimResult};
use crate::report::comparison::convergence_plot;
use crate::report::profiles::{profile_plot, Profile};

/// A file of `results/` that is not merged, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rejected {
    /// The file's name in `results/`.
    pub file: String,
    /// What is wrong with it.
    pub reason: String,
}

/// A merge: the files of `merged/` and what it found.
#[derive(Debug, Clone)]
pub struct Merged {
    /// (name relative to `merged/`, bytes).
    pub files: Vec<(String, Vec<u8>)>,
    /// Results merged.
    pub results: usize,
    /// Tasks without a result.
    pub missing: Vec<Task>,
    /// Files of `results/` not merged.
    pub rejected: Vec<Rejected>,
    /// Temporary files of killed runs in `results/` (harmless; removed when their task runs).
    pub temporaries: Vec<String>,
}

/// One row of `summary.csv` and of each `compare.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryRow {
    /// The problem's name.
    pub problem: String,
    /// Objective evaluations per run.
    pub budget: u64,
    /// The optimizer.
    pub optimizer: String,
    /// `gradient`, `derivative-free`, `hybrid` or `auto`.
    pub family: String,
    /// Runs with a result.
    pub runs: usize,
    /// Runs whose best reached the tolerance (empty where the problem has none).
    pub successes: Option<usize>,
    /// successes / runs.
    pub success_rate: Option<f64>,
    /// Best objective over the runs.
    pub best: f64,
    /// Median objective.
    pub median: f64,
    /// Worst objective.
    pub worst: f64,
    /// Median evaluations to reach the tolerance over the successful runs.
    pub median_evaluations_to_success: Option<f64>,
    /// Median evaluations.
    pub median_evaluations: f64,
    /// Median evaluations with gradient.
    pub median_gradient_evaluations: f64,
    /// Runs whose best design holds every constraint.
    pub feasible: usize,
}

/// One line of `runs.csv`.
#[derive(Debug, Clone, Serialize)]
struct RunLine<'a> {
    id: &'a str,
    optimizer: &'a str,
    seed: u64,
    best: f64,
    evaluations: u64,
    gradient_evaluations: u64,
    stop: crate::optim::StopReason,
    feasible: bool,
}

/// One line of `profiles.csv`.
#[derive(Debug, Clone, Serialize)]
struct ProfileLine<'a> {
    budget: u64,
    problem: &'a str,
    seed: u64,
    optimizer: &'a str,
    evaluations_to_converge: Option<u64>,
    performance_ratio: Option<f64>,
    simplex_gradients: Option<f64>,
}

fn csv<T: Serialize>(rows: &[T]) -> Result<Vec<u8>, CampaignError> {
    crate::report::csv_of(rows).map_err(|e| CampaignError::file(Path::new("merged"), e.to_string()))
}

/// A number for a table: 4 significant digits in scientific notation.
fn sci(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4e}")
    } else {
        "-".into()
    }
}

/// The results of `dir/results/` checked against the manifest.
fn collect(
    dir: &Path,
    manifest: &Manifest,
) -> (BTreeMap<String, TaskResult>, Vec<Rejected>, Vec<String>) {
    let by_id: BTreeMap<&str, &Task> = manifest.tasks.iter().map(|t| (t.id.as_str(), t)).collect();
    let mut results = BTreeMap::new();
    let mut rejected = Vec::new();
    let mut temporaries = Vec::new();
    let mut names: Vec<String> = std::fs::read_dir(dir.join("results"))
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    for name in names {
        if name.starts_with('.') && name.contains(".json.tmp") {
            temporaries.push(name);
            continue;
        }
        let reject = |reason: String| Rejected {
            file: name.clone(),
            reason,
        };
        let Some(id) = name.strip_suffix(".json") else {
            rejected.push(reject(
                "not a result file (results are <task id>.json)".into(),
            ));
            continue;
        };
        let Some(task) = by_id.get(id) else {
            rejected.push(reject(
                "no task of this campaign has this id (a result of another plan, or foreign)"
                    .into(),
            ));
            continue;
        };
        let r = match read_result(&dir.join("results").join(&name)) {
            Ok(r) => r,
            Err(e) => {
                rejected.push(reject(e));
                continue;
            }
        };
        let hash = &manifest.problems[task.problem].hash;
        let mismatch = if r.id != task.id {
            Some(format!("it holds the result of task {}", r.id))
        } else if &r.problem != hash
            || r.optimizer != task.optimizer
            || r.seed != task.seed
            || r.budget != task.budget
        {
            Some("its problem, optimizer, seed or budget is not its task's".to_string())
        } else if r.best.is_some_and(|b| !b.is_finite())
            || r.history.iter().any(|h| !h.1.is_finite())
        {
            Some("it holds a value that is not finite".to_string())
        } else {
            None
        };
        match mismatch {
            Some(m) => rejected.push(reject(m)),
            None => {
                results.insert(task.id.clone(), r);
            }
        }
    }
    (results, rejected, temporaries)
}

/// An [`OptimResult`] of a task's result, for the statistics and plots `compare` uses (no
/// wall time).
fn as_optim(r: &TaskResult) -> OptimResult {
    OptimResult {
        optimizer: r.optimizer.clone(),
        best_z: r.design.clone(),
        best_f: r.best_f(),
        evaluations: r.evaluations,
        gradient_evaluations: r.gradient_evaluations,
        seconds: 0.0,
        stop: r.stop,
        local_stops: BTreeMap::new(),
        basins: Vec::new(),
        coverage: None,
        history: r.history.iter().map(|h| (h.0, h.1, 0.0)).collect(),
        feasible: r.feasible,
    }
}

/// Merges the campaign in `dir` (its manifest `manifest`).
pub fn merge(dir: &Path, manifest: &Manifest) -> Result<Merged, CampaignError> {
    let (results, rejected, temporaries) = collect(dir, manifest);
    let missing: Vec<Task> = manifest
        .tasks
        .iter()
        .filter(|t| !results.contains_key(&t.id))
        .cloned()
        .collect();
    let methods: Vec<Method> = manifest
        .optimizers
        .iter()
        .map(|o| {
            Method::parse(o).ok_or_else(|| {
                CampaignError::file(
                    &dir.join(super::MANIFEST),
                    format!("unknown optimizer \"{o}\""),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut summary: Vec<SummaryRow> = Vec::new();
    let mut profile_lines: Vec<(usize, ProfileLine)> = Vec::new();
    // Each task's result by (problem, optimizer, seed, budget).
    let by_run: BTreeMap<(usize, &str, u64, u64), &TaskResult> = manifest
        .tasks
        .iter()
        .filter_map(|t| {
            let r = results.get(&t.id)?;
            Some(((t.problem, t.optimizer.as_str(), t.seed, t.budget), r))
        })
        .collect();
    let result_of = |p: usize, o: &str, seed: u64, b: u64| by_run.get(&(p, o, seed, b)).copied();
    for (p, entry) in manifest.problems.iter().enumerate() {
        // f_L over every run of the problem.
        let f_low = results
            .values()
            .filter(|r| r.problem == entry.hash)
            .map(TaskResult::best_f)
            .fold(f64::INFINITY, f64::min);
        for &b in &manifest.budgets {
            let mut rows = Vec::new();
            let mut runs_lines = Vec::new();
            let mut plotted: Vec<(Method, Vec<OptimResult>)> = Vec::new();
            for (m, o) in methods.iter().zip(&manifest.optimizers) {
                let runs: Vec<&TaskResult> = manifest
                    .seeds
                    .iter()
                    .filter_map(|&s| result_of(p, o, s, b))
                    .collect();
                for r in &runs {
                    runs_lines.push(RunLine {
                        id: &r.id,
                        optimizer: o,
                        seed: r.seed,
                        best: r.best_f(),
                        evaluations: r.evaluations,
                        gradient_evaluations: r.gradient_evaluations,
                        stop: r.stop,
                        feasible: r.feasible,
                    });
                }
                if runs.is_empty() {
                    continue;
                }
                let optim: Vec<OptimResult> = runs.iter().map(|r| as_optim(r)).collect();
                let row = summarise(m, &optim, entry.tolerance, 1.0);
                rows.push(SummaryRow {
                    problem: entry.name.clone(),
                    budget: b,
                    optimizer: o.clone(),
                    family: family(m).into(),
                    runs: runs.len(),
                    successes: entry.tolerance.map(|_| row.successes),
                    success_rate: entry
                        .tolerance
                        .map(|_| row.successes as f64 / runs.len() as f64),
                    best: row.best,
                    median: row.median,
                    worst: row.worst,
                    median_evaluations_to_success: row.median_evaluations_to_success,
                    median_evaluations: row.median_evaluations,
                    median_gradient_evaluations: row.median_gradient_evaluations,
                    feasible: runs.iter().filter(|r| r.feasible).count(),
                });
                plotted.push((*m, optim));
                // The profiles' convergence counts.
                let target =
                    f_low + manifest.profile_tolerance * (entry.initial_objective - f_low).max(0.0);
                for r in &runs {
                    let t = r.history.iter().find(|h| h.1 <= target).map(|h| h.0);
                    profile_lines.push((
                        p,
                        ProfileLine {
                            budget: b,
                            problem: &entry.name,
                            seed: r.seed,
                            optimizer: o,
                            evaluations_to_converge: t,
                            performance_ratio: None,
                            simplex_gradients: t.map(|t| t as f64 / (entry.variables + 1) as f64),
                        },
                    ));
                }
            }
            let folder = format!("{}/budget_{b}", entry.name);
            files.push((
                format!("{folder}/compare.md"),
                problem_markdown(manifest, entry, b, &rows).into_bytes(),
            ));
            files.push((format!("{folder}/compare.csv"), csv(&rows)?));
            files.push((format!("{folder}/runs.csv"), csv(&runs_lines)?));
            let svg = convergence_plot(
                &format!("{} ({b} evaluations)", title_of(entry)),
                &entry.length_unit,
                &plotted,
                b,
                entry.tolerance,
            )
            .map_err(|e| CampaignError::file(&dir.join("merged"), e.to_string()))?;
            files.push((format!("{folder}/convergence.svg"), svg.into_bytes()));
            summary.extend(rows);
        }
    }
    // Performance ratios: only instances every optimizer has a result for.
    let mut profiles_csv: Vec<ProfileLine> = Vec::new();
    for &b in &manifest.budgets {
        let mut instances: BTreeMap<(usize, u64), Vec<usize>> = BTreeMap::new();
        for (k, (p, line)) in profile_lines.iter().enumerate() {
            if line.budget == b {
                instances.entry((*p, line.seed)).or_default().push(k);
            }
        }
        let complete: Vec<Vec<usize>> = instances
            .into_values()
            .filter(|ks| ks.len() == manifest.optimizers.len())
            .collect();
        let mut performance: Vec<Profile> = manifest
            .optimizers
            .iter()
            .map(|o| Profile::new(o))
            .collect();
        let mut data: Vec<Profile> = manifest
            .optimizers
            .iter()
            .map(|o| Profile::new(o))
            .collect();
        for ks in &complete {
            let best = ks
                .iter()
                .filter_map(|&k| profile_lines[k].1.evaluations_to_converge)
                .min();
            for &k in ks {
                let line = &mut profile_lines[k].1;
                let s = manifest
                    .optimizers
                    .iter()
                    .position(|o| o == line.optimizer)
                    .unwrap_or(0);
                line.performance_ratio = match (line.evaluations_to_converge, best) {
                    (Some(t), Some(m)) => Some(t as f64 / m.max(1) as f64),
                    _ => None,
                };
                performance[s].values.push(line.performance_ratio);
                data[s].values.push(line.simplex_gradients);
            }
        }
        let n = complete.len();
        let caption = format!(
            "{n} instances (problem, seed) at {b} evaluations; converged: f <= f_L + {} (f_0 - f_L)",
            manifest.profile_tolerance
        );
        files.push((
            format!("performance_{b}.svg"),
            profile_plot(
                &format!("Performance profile, {caption}"),
                "log2 of the performance ratio alpha",
                &performance,
                true,
            )
            .map_err(|e| CampaignError::file(&dir.join("merged"), e.to_string()))?
            .into_bytes(),
        ));
        files.push((
            format!("data_{b}.svg"),
            profile_plot(
                &format!("Data profile, {caption}"),
                "budget kappa (simplex gradients, n + 1 evaluations)",
                &data,
                false,
            )
            .map_err(|e| CampaignError::file(&dir.join("merged"), e.to_string()))?
            .into_bytes(),
        ));
    }
    for &b in &manifest.budgets {
        profiles_csv.extend(
            profile_lines
                .iter()
                .filter(|l| l.1.budget == b)
                .map(|l| l.1.clone()),
        );
    }
    files.push(("profiles.csv".into(), csv(&profiles_csv)?));
    files.push(("summary.csv".into(), csv(&summary)?));
    files.push((
        "summary.md".into(),
        summary_markdown(manifest, &summary, &missing, &rejected, results.len()).into_bytes(),
    ));
    files.push(("missing.csv".into(), csv(&missing)?));
    files.push(("rejected.csv".into(), csv(&rejected)?));
    files.push((
        "timing.md".into(),
        timing_markdown(dir, manifest, &results).into_bytes(),
    ));
    Ok(Merged {
        files,
        results: results.len(),
        missing,
        rejected,
        temporaries,
    })
}

fn title_of(entry: &super::manifest::ProblemEntry) -> String {
    if entry.title.is_empty() {
        entry.name.clone()
    } else {
        entry.title.clone()
    }
}

/// A problem's table at one budget, as `compare.md` (without the wall times).
fn problem_markdown(
    manifest: &Manifest,
    entry: &super::manifest::ProblemEntry,
    budget: u64,
    rows: &[SummaryRow],
) -> String {
    let unit = if entry.length_unit.is_empty() {
        "length unit".to_string()
    } else {
        entry.length_unit.clone()
    };
    let mut s = format!("# Optimizer comparison: {}\n\n", title_of(entry));
    s.push_str(&format!(
        "Campaign runs: {} seed(s) per optimizer ({}), budget {budget} objective evaluations per run, {} thread(s) per run; success: objective <= {}; objective F in {unit}^2. Problem {} (SHA-256 {}).\n\n",
        manifest.seeds.len(),
        seed_text(&manifest.seeds),
        manifest.threads,
        entry.tolerance.map_or("(no tolerance set)".to_string(), |t| format!("{t:e}")),
        entry.source,
        &entry.hash[..16]
    ));
    s.push_str("| optimizer | family | runs | best | median | worst | success | median evals to success | median evals | median gradient evals | feasible |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.0} | {:.0} | {}/{} |\n",
            r.optimizer,
            r.family,
            r.runs,
            sci(r.best),
            sci(r.median),
            sci(r.worst),
            r.successes
                .map_or("-".into(), |k| format!("{k}/{}", r.runs)),
            r.median_evaluations_to_success
                .map_or("-".into(), |v| format!("{v:.0}")),
            r.median_evaluations,
            r.median_gradient_evaluations,
            r.feasible,
            r.runs
        ));
    }
    s
}

fn seed_text(seeds: &[u64]) -> String {
    let contiguous = seeds.windows(2).all(|w| w[1] == w[0] + 1);
    match (seeds.first(), seeds.last()) {
        (Some(a), Some(b)) if contiguous && seeds.len() > 2 => format!("seeds {a} to {b}"),
        _ => format!(
            "seeds {}",
            seeds
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The tables across problems: per budget, each optimizer's successes and median on each
/// problem and its success rate over all; then what is missing or rejected.
fn summary_markdown(
    manifest: &Manifest,
    rows: &[SummaryRow],
    missing: &[Task],
    rejected: &[Rejected],
    merged: usize,
) -> String {
    let mut s = String::from("# Campaign summary\n\n");
    s.push_str(&format!(
        "{} problem(s), {} optimizer(s), {}, budgets {}: {} tasks, {merged} merged, {} missing, {} rejected file(s).\n\n",
        manifest.problems.len(),
        manifest.optimizers.len(),
        seed_text(&manifest.seeds),
        manifest.budgets.iter().map(u64::to_string).collect::<Vec<_>>().join(", "),
        manifest.tasks.len(),
        missing.len(),
        rejected.len()
    ));
    if !missing.is_empty() {
        s.push_str("**Incomplete: the tables cover the tasks with results; missing.csv lists the others.**\n\n");
    }
    for &b in &manifest.budgets {
        s.push_str(&format!("## {b} evaluations per run\n\nEach cell: successes / runs, median objective.\n\n| optimizer |"));
        for e in &manifest.problems {
            s.push_str(&format!(" {} |", e.name));
        }
        s.push_str(" success rate |\n|---|");
        for _ in &manifest.problems {
            s.push_str("---|");
        }
        s.push_str("---|\n");
        for o in &manifest.optimizers {
            s.push_str(&format!("| {o} |"));
            let (mut hits, mut runs) = (0usize, 0usize);
            for e in &manifest.problems {
                match rows
                    .iter()
                    .find(|r| r.budget == b && &r.optimizer == o && r.problem == e.name)
                {
                    Some(r) => {
                        if let Some(k) = r.successes {
                            hits += k;
                            runs += r.runs;
                        }
                        s.push_str(&format!(
                            " {}, {} |",
                            r.successes
                                .map_or("-".into(), |k| format!("{k}/{}", r.runs)),
                            sci(r.median)
                        ));
                    }
                    None => s.push_str(" no result |"),
                }
            }
            if runs > 0 {
                s.push_str(&format!(" {:.0} % |\n", 100.0 * hits as f64 / runs as f64));
            } else {
                s.push_str(" - |\n");
            }
        }
        s.push('\n');
    }
    if !missing.is_empty() {
        s.push_str(&format!("## Missing ({})\n\n| task | problem | optimizer | seed | budget |\n|---|---|---|---|---|\n", missing.len()));
        for t in missing.iter().take(50) {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} |\n",
                t.id, manifest.problems[t.problem].name, t.optimizer, t.seed, t.budget
            ));
        }
        if missing.len() > 50 {
            s.push_str(&format!(
                "\n... and {} more in missing.csv\n",
                missing.len() - 50
            ));
        }
        s.push('\n');
    }
    if !rejected.is_empty() {
        s.push_str("## Rejected files of results/\n\n| file | reason |\n|---|---|\n");
        for r in rejected {
            s.push_str(&format!("| {} | {} |\n", r.file, r.reason));
        }
        s.push('\n');
    }
    s
}

/// Median wall time per problem, budget and optimizer (the only merged file that differs
/// from one run to another).
fn timing_markdown(
    dir: &Path,
    manifest: &Manifest,
    results: &BTreeMap<String, TaskResult>,
) -> String {
    let mut s = String::from("# Wall times\n\nMedian seconds per run from timings/ (they differ from run to run and host to host; every other merged file depends only on the results).\n\n| problem | budget | optimizer | runs timed | median (s) |\n|---|---|---|---|---|\n");
    for (p, e) in manifest.problems.iter().enumerate() {
        for &b in &manifest.budgets {
            for o in &manifest.optimizers {
                let mut secs: Vec<f64> = manifest
                    .tasks
                    .iter()
                    .filter(|t| {
                        t.problem == p
                            && t.budget == b
                            && &t.optimizer == o
                            && results.contains_key(&t.id)
                    })
                    .filter_map(|t| {
                        let text = std::fs::read_to_string(timing_path(dir, &t.id)).ok()?;
                        serde_json::from_str::<TaskTiming>(&text)
                            .ok()
                            .map(|t| t.seconds)
                    })
                    .collect();
                if secs.is_empty() {
                    continue;
                }
                let n = secs.len();
                s.push_str(&format!(
                    "| {} | {b} | {o} | {n} | {:.3} |\n",
                    e.name,
                    median(&mut secs)
                ));
            }
        }
    }
    s
}
