//! `centrode synth`: optimize a problem file's design and write result.json, best.toml and
//! synthesis.svg.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{Context, Result};
use indexmap::IndexMap;
use serde::Serialize;

use crate::optim::{self, Budget, Method, OptimResult, Settings};
use crate::plot::{self, Series, Style};
use crate::problem::{PhiSpec, PointSpec, Problem, RangeSpec};
use crate::report::write_atomic;
use crate::synthesis::design::{Follows, InputModel};
use crate::synthesis::objective::PointResult;
use crate::synthesis::spec::{Timing, Units};
use crate::synthesis::{batch, Evaluator, SynthesisProblem};

/// Options of a synthesis run.
#[derive(Debug, Clone)]
pub struct SynthOptions {
    pub method: Method,
    pub settings: Settings,
    pub threads: usize,
    pub max_evaluations: u64,
    pub max_seconds: f64,
    pub out: PathBuf,
    pub progress: bool,
}

/// One target point in result.json.
#[derive(Debug, Clone, Serialize)]
pub struct PointReport {
    pub target: [f64; 2],
    pub input_deg: f64,
    pub achieved: Option<[f64; 2]>,
    pub error: Option<f64>,
    pub assembled: bool,
}

/// One target in result.json.
#[derive(Debug, Clone, Serialize)]
pub struct TargetReport {
    pub name: String,
    pub weight: f64,
    pub rms_error: Option<f64>,
    pub max_error: Option<f64>,
    pub points: Vec<PointReport>,
}

/// result.json.
#[derive(Debug, Clone, Serialize)]
pub struct SynthReport {
    pub problem: String,
    pub title: String,
    pub optimizer: String,
    pub settings: Settings,
    pub threads: usize,
    pub budget_evaluations: u64,
    pub design: IndexMap<String, f64>,
    pub objective: f64,
    /// RMS and maximum point error over all assembled target points.
    pub rms_error: Option<f64>,
    pub max_error: Option<f64>,
    pub assembled_at_every_target: bool,
    pub unassembled_points: usize,
    pub note: Option<String>,
    pub targets: Vec<TargetReport>,
    pub evaluations: u64,
    pub gradient_evaluations: u64,
    pub wall_seconds: f64,
    pub stop: optim::StopReason,
    pub history: Vec<(u64, f64, f64)>,
}

/// Builds the report of design z.
pub fn report(
    problem_path: &Path,
    sp: &SynthesisProblem,
    result: &OptimResult,
    opts: &SynthOptions,
) -> SynthReport {
    let mut ev = Evaluator::new(sp);
    let (f, points) = ev.report(&result.best_z);
    let mut all_err = Vec::new();
    let mut unassembled = 0;
    let targets: Vec<TargetReport> = sp
        .targets
        .iter()
        .zip(&points)
        .map(|(t, rows)| {
            let errs: Vec<f64> = rows.iter().filter_map(|r| r.error).collect();
            unassembled += rows.iter().filter(|r| !r.assembled).count();
            all_err.extend(&errs);
            TargetReport {
                name: t.name.clone(),
                weight: t.weight,
                rms_error: rms(&errs),
                max_error: errs.iter().copied().reduce(f64::max),
                points: rows.iter().map(point_report).collect(),
            }
        })
        .collect();
    let assembled = unassembled == 0;
    SynthReport {
        problem: problem_path.display().to_string(),
        title: sp.mech.title.clone(),
        optimizer: result.optimizer.clone(),
        settings: opts.settings.clone(),
        threads: opts.threads,
        budget_evaluations: opts.max_evaluations,
        design: sp.variables.iter().zip(&result.best_z).map(|(v, &z)| (v.name.clone(), z)).collect(),
        objective: f,
        rms_error: rms(&all_err),
        max_error: all_err.iter().copied().reduce(f64::max),
        assembled_at_every_target: assembled,
        unassembled_points: unassembled,
        note: (!assembled).then(|| {
            format!("the best design found does not assemble at {unassembled} target point(s): no design found assembles over every target")
        }),
        targets,
        evaluations: result.evaluations,
        gradient_evaluations: result.gradient_evaluations,
        wall_seconds: result.seconds,
        stop: result.stop,
        history: result.history.clone(),
    }
}

fn rms(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt())
}

fn point_report(r: &PointResult) -> PointReport {
    PointReport {
        target: [r.target.x, r.target.y],
        input_deg: r.phi.to_degrees(),
        achieved: r.achieved.map(|a| [a.x, a.y]),
        error: r.error,
        assembled: r.assembled,
    }
}

/// The optimized mechanism as a problem file: points moved to the design, targets inline,
/// the analysis range covering the target inputs and the target centres requested.
pub fn best_problem(
    problem: &Problem,
    sp: &SynthesisProblem,
    z: &[f64],
    report: &SynthReport,
) -> Result<String> {
    let mut file = problem.file.clone();
    let mut x0 = vec![0.0; sp.mech.n_x()];
    sp.initial_coordinates(z, &mut x0);
    for (i, (_, p)) in file.points.iter_mut().enumerate() {
        *p = PointSpec {
            x: x0[2 * i],
            y: x0[2 * i + 1],
            fixed: p.fixed,
        };
    }
    file.title = format!(
        "{} (optimized by centrode synth, objective {:.6e})",
        sp.mech.title, report.objective
    );
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for t in &report.targets {
        for p in &t.points {
            lo = lo.min(p.input_deg);
            hi = hi.max(p.input_deg);
        }
    }
    if lo.is_finite() && hi.is_finite() {
        let (from, to) = (lo.floor(), hi.ceil().max(lo.floor() + 1.0));
        file.analysis.phi_deg = PhiSpec::Range(RangeSpec {
            from,
            to,
            step: 1.0,
        });
    }
    file.analysis.icr = sp
        .targets
        .iter()
        .filter_map(|t| match t.follows {
            Follows::Icr { body, relative_to } => Some(vec![
                sp.mech.bodies[body].name.clone(),
                sp.mech.bodies[relative_to].name.clone(),
            ]),
            Follows::Path { .. } => None,
        })
        .collect();
    if let Some(spec) = file.synthesis.as_mut() {
        for (ts, t) in spec.target.iter_mut().zip(&sp.targets) {
            // Inline points so the file stands alone; prescribed inputs back in file units.
            let to_units = |phi: f64| match ts.input_units {
                Units::Deg => phi.to_degrees(),
                Units::Rad => phi,
            };
            let pts: Vec<Vec<f64>> = match (&t.inputs, ts.timing) {
                (InputModel::Prescribed { base }, Timing::Prescribed) => t
                    .points
                    .iter()
                    .zip(base)
                    .map(|(p, b)| vec![p.x, p.y, (to_units(*b) - ts.input_offset) / ts.input_scale])
                    .collect(),
                (InputModel::Offset { base, .. }, Timing::Offset) if ts.input_step.is_none() => t
                    .points
                    .iter()
                    .zip(base)
                    .map(|(p, b)| vec![p.x, p.y, (to_units(*b) - ts.input_offset) / ts.input_scale])
                    .collect(),
                _ => t.points.iter().map(|p| vec![p.x, p.y]).collect(),
            };
            ts.points = Some(pts);
            ts.file = None;
            ts.columns = None;
        }
    }
    let text = toml::to_string(&file).context("writing best.toml")?;
    Ok(format!(
        "# Written by centrode synth from {}\n{text}",
        problem.path.display()
    ))
}

/// The synthesis plot: targets, achieved points and trajectories, the mechanism.
pub fn synthesis_plot(sp: &SynthesisProblem, z: &[f64], report: &SynthReport) -> Result<String> {
    let mut ev = Evaluator::new(sp);
    let mut series = Vec::new();
    for (t, tr) in sp.targets.iter().zip(&report.targets) {
        series.push(Series::from_points(
            format!("target: {}", t.name),
            Style::Dots,
            t.points.iter().map(|p| Some((p.x, p.y))),
        ));
        let (lo, hi) = tr
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.input_deg), b.max(p.input_deg))
            });
        let (lo, hi) = if let InputModel::Nearest { grid } = &t.inputs {
            grid.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), g| {
                    (a.min(g.to_degrees()), b.max(g.to_degrees()))
                })
        } else {
            (lo, hi)
        };
        if lo.is_finite() && hi > lo {
            let n = 400;
            let phis: Vec<f64> = (0..=n)
                .map(|k| (lo + (hi - lo) * k as f64 / n as f64).to_radians())
                .collect();
            let idx = sp.targets.iter().position(|x| x == t).unwrap_or(0);
            let traj = ev.trajectory(z, idx, &phis);
            series.push(Series::from_points(
                format!("achieved: {}", t.name),
                Style::Line,
                traj.into_iter().map(|p| p.map(|p| (p.x, p.y))),
            ));
        }
    }
    let mut x0 = vec![0.0; sp.mech.n_x()];
    sp.initial_coordinates(z, &mut x0);
    let title = format!(
        "{}: objective {:.4e}",
        if sp.mech.title.is_empty() {
            "synthesis"
        } else {
            &sp.mech.title
        },
        report.objective
    );
    plot::mechanism_plot(&title, &sp.mech, &x0, &series, &[])
        .map_err(|e| anyhow::anyhow!("plotting: {e}"))
}

/// Runs the whole job.
pub fn run(file: &Path, opts: &SynthOptions) -> Result<SynthReport> {
    let problem = Problem::load(file)?;
    let sp = SynthesisProblem::from_problem(&problem)?;
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        // A second handler cannot be installed (tests call run twice): then Ctrl-C just kills.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let budget = Budget {
        max_evaluations: opts.max_evaluations,
        max_seconds: opts.max_seconds,
        target: None,
        interrupt: interrupt.clone(),
    };
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new(opts.max_evaluations);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {prefix} [{bar:30}] {pos}/{len} evaluations, {elapsed} | best {msg}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        b.set_prefix(opts.method.name());
        Some(b)
    } else {
        None
    };
    let progress = |evals: u64, best: f64| {
        if let Some(b) = &bar {
            b.set_position(evals.min(opts.max_evaluations));
            b.set_message(format!("{best:.6e}"));
        }
    };
    let result = batch::with_threads(opts.threads, || {
        optim::run(opts.method, &sp, &opts.settings, &budget, Some(&progress))
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let rep = report(file, &sp, &result, opts);
    let best = best_problem(&problem, &sp, &result.best_z, &rep)?;
    let svg = synthesis_plot(&sp, &result.best_z, &rep)?;
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;
    let json = serde_json::to_string_pretty(&rep).context("serialising result.json")?;
    for (name, bytes) in [
        ("result.json", json.as_bytes()),
        ("best.toml", best.as_bytes()),
        ("synthesis.svg", svg.as_bytes()),
    ] {
        let p = opts.out.join(name);
        write_atomic(&p, bytes).with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(rep)
}
