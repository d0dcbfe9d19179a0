//! One synthesis run and its report: the optimizer's result turned into what a designer reads
//! (the design by variable name, every target point's achieved point and error, whether the
//! design assembles everywhere), serialisable as `result.json`.

use indexmap::IndexMap;
use serde::Serialize;

use crate::optim::{self, Budget, Method, OptimResult, Settings, SettingsError, StopReason};
use crate::synthesis::objective::PointResult;
use crate::synthesis::{with_threads, Evaluator, SynthesisProblem};

/// What a synthesis run is: the method, its settings, the threads and the limits.
#[derive(Debug, Clone)]
pub struct SynthOptions {
    /// The optimizer.
    pub method: Method,
    /// Its settings (seed included).
    pub settings: Settings,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Evaluations, seconds, target and the interrupt flag.
    pub budget: Budget,
}

/// One target point in the report.
#[derive(Debug, Clone, Serialize)]
pub struct PointReport {
    /// The target point, in the problem's length unit.
    pub target: [f64; 2],
    /// The input at which it was matched, degrees.
    pub input_deg: f64,
    /// The achieved point (None where not assembled or at infinity).
    pub achieved: Option<[f64; 2]>,
    /// Distance from target to achieved point.
    pub error: Option<f64>,
    /// Whether the design assembles at that input.
    pub assembled: bool,
}

/// One target in the report.
#[derive(Debug, Clone, Serialize)]
pub struct TargetReport {
    /// What it follows (`centre of shank relative to thigh`, `path of C`).
    pub name: String,
    /// Its weight.
    pub weight: f64,
    /// RMS of the point errors where assembled.
    pub rms_error: Option<f64>,
    /// Largest point error where assembled.
    pub max_error: Option<f64>,
    /// Every point.
    pub points: Vec<PointReport>,
}

/// The report of a synthesis run (`result.json`).
#[derive(Debug, Clone, Serialize)]
pub struct SynthReport {
    /// The problem file, as given.
    pub problem: String,
    /// Its title.
    pub title: String,
    /// The optimizer's name.
    pub optimizer: String,
    /// Every optimizer setting used.
    pub settings: Settings,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Evaluations allowed.
    pub budget_evaluations: u64,
    /// The best design by variable name.
    pub design: IndexMap<String, f64>,
    /// Its penalized objective F.
    pub objective: f64,
    /// RMS point error over all assembled target points.
    pub rms_error: Option<f64>,
    /// Largest point error over all assembled target points.
    pub max_error: Option<f64>,
    /// Whether the design assembles at every target point.
    pub assembled_at_every_target: bool,
    /// Target points where it does not.
    pub unassembled_points: usize,
    /// A warning for the reader, if any.
    pub note: Option<String>,
    /// Per target.
    pub targets: Vec<TargetReport>,
    /// Objective evaluations.
    pub evaluations: u64,
    /// Of which with gradient.
    pub gradient_evaluations: u64,
    /// Wall-clock seconds of the optimization.
    pub wall_seconds: f64,
    /// Why it stopped.
    pub stop: StopReason,
    /// How the local runs ended.
    pub local_stops: std::collections::BTreeMap<StopReason, u64>,
    /// (evaluations, best objective, seconds) after each improvement.
    pub history: Vec<(u64, f64, f64)>,
}

/// Optimizes `sp` as `opts` say; `progress` is called with (evaluations, best objective).
pub fn synthesize(
    sp: &SynthesisProblem,
    opts: &SynthOptions,
    progress: Option<&(dyn Fn(u64, f64) + Sync)>,
) -> Result<OptimResult, SettingsError> {
    with_threads(opts.threads, || {
        optim::run(opts.method, sp, &opts.settings, &opts.budget, progress)
    })
}

/// The report of `result` on `sp`; `problem_path` names the problem file.
pub fn report(
    problem_path: &str,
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
        problem: problem_path.to_string(),
        title: sp.title.clone(),
        optimizer: result.optimizer.clone(),
        settings: opts.settings.clone(),
        threads: opts.threads,
        budget_evaluations: opts.budget.max_evaluations,
        design: sp
            .variables
            .iter()
            .zip(&result.best_z)
            .map(|(v, &z)| (v.name.clone(), z))
            .collect(),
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
        local_stops: result.local_stops.clone(),
        history: result.history.clone(),
    }
}

/// Root mean square (None for no values).
pub(crate) fn rms(v: &[f64]) -> Option<f64> {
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
