//! Optimizers over a synthesis problem's design vector, behind one interface.
//!
//! Every optimizer respects the bounds, stops on an evaluation budget, a time budget, a target
//! objective or an interrupt flag, and reports the same counters through a [`Tracker`].
//! Randomness comes from a seeded ChaCha generator; population methods evaluate each
//! generation as one parallel batch, and multi-start runs its starts in fixed rounds, so a seed
//! gives the same result for any thread count.

pub mod de;
pub mod lbfgs;
pub mod sampling;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use crate::synthesis::SynthesisProblem;

/// When to stop.
#[derive(Debug, Clone)]
pub struct Budget {
    /// Objective evaluations (a gradient evaluation also counts its objective).
    pub max_evaluations: u64,
    /// Wall-clock seconds.
    pub max_seconds: f64,
    /// Stop once the best objective is at or below this.
    pub target: Option<f64>,
    /// Set (for example by Ctrl-C) to stop as soon as possible.
    pub interrupt: Arc<AtomicBool>,
}

impl Budget {
    pub fn evaluations(max_evaluations: u64) -> Budget {
        Budget {
            max_evaluations,
            max_seconds: f64::INFINITY,
            target: None,
            interrupt: Arc::new(AtomicBool::new(false)),
        }
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    Converged,
    EvaluationBudget,
    TimeBudget,
    TargetReached,
    Interrupted,
}

/// Best design found and the counters of a run.
#[derive(Debug, Clone, Serialize)]
pub struct OptimResult {
    pub optimizer: String,
    pub best_z: Vec<f64>,
    pub best_f: f64,
    pub evaluations: u64,
    pub gradient_evaluations: u64,
    pub seconds: f64,
    pub stop: StopReason,
    /// (evaluations, best objective) after each improvement.
    pub history: Vec<(u64, f64)>,
}

/// Counts evaluations, keeps the best design, checks the budget and reports progress.
pub struct Tracker<'a> {
    pub budget: &'a Budget,
    start: Instant,
    pub evaluations: u64,
    pub gradients: u64,
    pub best_f: f64,
    pub best_z: Vec<f64>,
    pub history: Vec<(u64, f64)>,
    progress: Option<&'a (dyn Fn(u64, f64) + Sync)>,
}

impl<'a> Tracker<'a> {
    pub fn new(
        budget: &'a Budget,
        n: usize,
        progress: Option<&'a (dyn Fn(u64, f64) + Sync)>,
    ) -> Tracker<'a> {
        Tracker {
            budget,
            start: Instant::now(),
            evaluations: 0,
            gradients: 0,
            best_f: f64::INFINITY,
            best_z: vec![0.0; n],
            history: Vec::new(),
            progress,
        }
    }

    /// Records one evaluated design.
    pub fn record(&mut self, z: &[f64], f: f64, gradient: bool) {
        self.evaluations += 1;
        if gradient {
            self.gradients += 1;
        }
        if f < self.best_f {
            self.best_f = f;
            self.best_z.copy_from_slice(z);
            self.history.push((self.evaluations, f));
        }
        if let Some(p) = self.progress {
            p(self.evaluations, self.best_f);
        }
    }

    /// Merges a run made elsewhere (a local search on its own evaluator): its counters, its
    /// best design and its history, shifted by the evaluations before it.
    pub fn absorb(
        &mut self,
        evaluations: u64,
        gradients: u64,
        best_z: &[f64],
        best_f: f64,
        history: &[(u64, f64)],
    ) {
        let base = self.evaluations;
        self.evaluations += evaluations;
        self.gradients += gradients;
        if best_f < self.best_f {
            self.best_f = best_f;
            self.best_z.copy_from_slice(best_z);
        }
        for &(e, f) in history {
            if self.history.last().is_none_or(|&(_, b)| f < b) {
                self.history.push((base + e, f));
            }
        }
    }

    /// Calls the progress callback with the current counters.
    pub fn report(&self) {
        if let Some(p) = self.progress {
            p(self.evaluations, self.best_f);
        }
    }

    /// Evaluations left in the budget.
    pub fn remaining(&self) -> u64 {
        self.budget.max_evaluations.saturating_sub(self.evaluations)
    }

    /// Why to stop now, if at all.
    pub fn should_stop(&self) -> Option<StopReason> {
        if self.budget.interrupt.load(Ordering::Relaxed) {
            Some(StopReason::Interrupted)
        } else if self.budget.target.is_some_and(|t| self.best_f <= t) {
            Some(StopReason::TargetReached)
        } else if self.evaluations >= self.budget.max_evaluations {
            Some(StopReason::EvaluationBudget)
        } else if self.start.elapsed().as_secs_f64() >= self.budget.max_seconds {
            Some(StopReason::TimeBudget)
        } else {
            None
        }
    }

    pub fn finish(self, optimizer: &str, stop: StopReason) -> OptimResult {
        OptimResult {
            optimizer: optimizer.to_string(),
            best_z: self.best_z,
            best_f: self.best_f,
            evaluations: self.evaluations,
            gradient_evaluations: self.gradients,
            seconds: self.start.elapsed().as_secs_f64(),
            stop,
            history: self.history,
        }
    }
}

/// The optimizers centrode offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Multi-start L-BFGS (argmin) with exact gradients.
    Lbfgs,
    /// Differential evolution (rand/1/bin with dither).
    De,
    /// Differential evolution, then L-BFGS polish of its best designs.
    DeLbfgs,
}

impl Method {
    pub const ALL: [Method; 3] = [Method::Lbfgs, Method::De, Method::DeLbfgs];

    pub fn name(&self) -> &'static str {
        match self {
            Method::Lbfgs => "lbfgs",
            Method::De => "de",
            Method::DeLbfgs => "de-lbfgs",
        }
    }

    pub fn parse(s: &str) -> Option<Method> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// Settings common to all optimizers.
#[derive(Debug, Clone, Serialize)]
pub struct Settings {
    pub seed: u64,
    /// Starts of multi-start methods (the file's design is the first; 0: as many as the
    /// budget allows).
    pub starts: usize,
    /// Population size of DE (0: automatic, 10 per variable, at least 30).
    pub population: usize,
}

/// Runs `method` on `problem` from the file's design.
pub fn run(
    method: Method,
    problem: &SynthesisProblem,
    settings: &Settings,
    budget: &Budget,
    progress: Option<&(dyn Fn(u64, f64) + Sync)>,
) -> OptimResult {
    match method {
        Method::Lbfgs => lbfgs::multistart(problem, settings, budget, progress),
        Method::De => de::run(problem, settings, budget, progress, false),
        Method::DeLbfgs => de::run(problem, settings, budget, progress, true),
    }
}
