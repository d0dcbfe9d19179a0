//! Optimizers over a design vector, behind one interface.
//!
//! A problem implements [`Objective`] (bounds, a start design, and per-thread [`Worker`]s that
//! evaluate F(z), its gradient, its residual vector r(z) with F = |r|^2 and Jacobian, and
//! constraints g(z) <= 0). Every optimizer respects the bounds, stops on an evaluation budget,
//! a time budget, a target objective or an interrupt flag, and reports the same counters
//! through a [`Tracker`]. Randomness comes from a seeded ChaCha generator; population methods
//! evaluate each generation as one parallel batch and local methods run their starts in rounds
//! of fixed size, so a seed gives the same result for any number of threads.
//!
//! Gradient-based: L-BFGS (argmin), Levenberg-Marquardt on the residual vector, SQP with
//! clarabel quadratic programs. Derivative-free: Nelder-Mead and particle swarm (argmin),
//! differential evolution and CMA-ES. Local methods run as multi-start; `global+local` runs a
//! global method on half the budget and polishes its best designs with the local one.

pub mod cmaes;
pub mod de;
pub mod lbfgs;
pub mod lm;
pub mod multistart;
pub mod neldermead;
pub mod pso;
pub mod sampling;
pub mod sqp;
pub mod testfns;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, TryLockError};
use std::time::Instant;

use crossbeam_utils::CachePadded;
use rayon::prelude::*;
use serde::Serialize;

/// What an optimizer needs of a problem.
pub trait Objective: Sync {
    type Worker<'a>: Worker + Send
    where
        Self: 'a;
    /// Number of variables.
    fn dim(&self) -> usize;
    /// Lower and upper bounds.
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// The design to start from.
    fn initial(&self) -> Vec<f64>;
    /// A sub-box where random starts are likelier to be good (default: the bounds).
    fn start_box(&self) -> (Vec<f64>, Vec<f64>) {
        self.bounds()
    }
    /// A fresh evaluator (one per thread).
    fn worker(&self) -> Self::Worker<'_>;
}

/// Evaluates one problem on its own buffers.
pub trait Worker {
    /// F(z).
    fn value(&mut self, z: &[f64]) -> f64;
    /// F(z) and its gradient.
    fn value_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64;
    /// Length of the residual vector.
    fn n_residuals(&self) -> usize;
    /// r(z) with F = |r|^2 and, if asked, the Jacobian (row-major m x n); returns F.
    fn residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64;
    /// Number of constraints g(z) <= 0 that SQP treats as constraints.
    fn n_constraints(&self) -> usize {
        0
    }
    /// g(z) and its Jacobian (row-major).
    fn constraints(&mut self, _z: &[f64], _g: &mut [f64], _jac: &mut [f64]) {}
    /// Leave the constraints out of F (SQP handles them itself).
    fn separate_constraints(&mut self) {}
    /// The penalty F adds for constraint values g (so F = F_separate + penalty).
    fn constraint_penalty(&self, _g: &[f64]) -> f64 {
        0.0
    }
}

/// F for every candidate, in parallel on the current rayon pool (see [`Workers::values`]).
pub fn batch_values<P: Objective>(problem: &P, candidates: &[Vec<f64>]) -> Vec<f64> {
    Workers::new(problem).values(candidates)
}

/// One worker per thread of the current rayon pool, kept from batch to batch: a batch creates
/// no evaluator, and each thread keeps its own warm buffers. A worker is made by the thread
/// that first runs it (its buffers come from that thread's allocations) and sits on cache lines
/// of its own, so that two threads never write to one line.
pub struct Workers<'a, P: Objective + 'a> {
    problem: &'a P,
    slots: Vec<CachePadded<Mutex<Option<P::Worker<'a>>>>>,
}

impl<'a, P: Objective> Workers<'a, P> {
    /// Room for one worker per thread of the current pool; each is made when first used.
    pub fn new(problem: &'a P) -> Workers<'a, P> {
        let slots = (0..rayon::current_num_threads().max(1))
            .map(|_| CachePadded::new(Mutex::new(None)))
            .collect();
        Workers { problem, slots }
    }

    /// F for every candidate, in input order. One rayon job per worker claims runs of
    /// unevaluated candidates until none is left, each run a quarter of what is left divided by
    /// the number of jobs (guided self-scheduling: few claims on the shared counter, single
    /// candidates at the end), so the threads share the work to the last candidate whatever
    /// the candidates cost, and a job that starts late (its thread busy elsewhere) finds
    /// nothing left and returns. A job uses the first worker that no other job holds (batches
    /// may run at once from parallel jobs), or a fresh one if all are held. A candidate's value
    /// depends on the candidate only, so the result is the same for any number of threads.
    pub fn values(&self, candidates: &[Vec<f64>]) -> Vec<f64> {
        let next = CachePadded::new(AtomicUsize::new(0));
        let n = self.slots.len();
        let parts: Vec<Vec<(usize, f64)>> = (0..n)
            .into_par_iter()
            .with_max_len(1)
            .map(|job| {
                if next.load(Ordering::Relaxed) >= candidates.len() {
                    return Vec::new();
                }
                let take = |worker: &mut P::Worker<'a>| {
                    let mut mine = Vec::new();
                    while let Some(run) = claim(&next, candidates.len(), n) {
                        for k in run {
                            mine.push((k, worker.value(&candidates[k])));
                        }
                    }
                    mine
                };
                let free = (0..n).find_map(|i| match self.slots[(job + i) % n].try_lock() {
                    Ok(slot) => Some(slot),
                    Err(TryLockError::Poisoned(p)) => Some(p.into_inner()),
                    Err(TryLockError::WouldBlock) => None,
                });
                match free {
                    Some(mut slot) => take(slot.get_or_insert_with(|| self.problem.worker())),
                    None => take(&mut self.problem.worker()),
                }
            })
            .collect();
        let mut values = vec![0.0; candidates.len()];
        for (k, v) in parts.into_iter().flatten() {
            values[k] = v;
        }
        values
    }
}

/// The next run of the `len` items counted by `next` for one of `jobs` jobs: a quarter of what
/// is left divided by `jobs`, at least one; None when every item is claimed.
fn claim(next: &AtomicUsize, len: usize, jobs: usize) -> Option<std::ops::Range<usize>> {
    let mut start = next.load(Ordering::Relaxed);
    loop {
        if start >= len {
            return None;
        }
        let end = start + ((len - start) / (4 * jobs)).max(1);
        match next.compare_exchange_weak(start, end, Ordering::Relaxed, Ordering::Relaxed) {
            Ok(_) => return Some(start..end),
            Err(now) => start = now,
        }
    }
}

/// When to stop.
#[derive(Debug, Clone)]
pub struct Budget {
    /// Objective evaluations (an evaluation with gradient counts as one, and is also counted
    /// as a gradient evaluation).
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

    pub fn interrupted(&self) -> bool {
        self.interrupt.load(Ordering::Relaxed)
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
    /// (evaluations, best objective, seconds) after each improvement.
    pub history: Vec<(u64, f64, f64)>,
}

/// Counts evaluations, keeps the best design, checks the budget and reports progress.
pub struct Tracker<'a> {
    pub budget: &'a Budget,
    start: Instant,
    pub evaluations: u64,
    pub gradients: u64,
    pub best_f: f64,
    pub best_z: Vec<f64>,
    pub history: Vec<(u64, f64, f64)>,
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

    fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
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
            self.history.push((self.evaluations, f, self.elapsed()));
        }
    }

    /// Merges a local run made on its own worker: counters, best design and history.
    pub fn absorb(&mut self, run: &LocalRun) {
        let base = self.evaluations;
        self.evaluations += run.evaluations;
        self.gradients += run.gradients;
        if run.best_f < self.best_f {
            self.best_f = run.best_f;
            self.best_z.copy_from_slice(&run.best_z);
        }
        let t = self.elapsed();
        for &(e, f) in &run.history {
            if self.history.last().is_none_or(|&(_, b, _)| f < b) {
                self.history.push((base + e, f, t));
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
        if self.budget.interrupted() {
            Some(StopReason::Interrupted)
        } else if self.budget.target.is_some_and(|t| self.best_f <= t) {
            Some(StopReason::TargetReached)
        } else if self.evaluations >= self.budget.max_evaluations {
            Some(StopReason::EvaluationBudget)
        } else if self.elapsed() >= self.budget.max_seconds {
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

/// Outcome of one local run on its own worker.
#[derive(Debug, Clone)]
pub struct LocalRun {
    pub best_z: Vec<f64>,
    pub best_f: f64,
    pub evaluations: u64,
    pub gradients: u64,
    /// (evaluations within this run, best objective) after each improvement.
    pub history: Vec<(u64, f64)>,
    pub interrupted: bool,
}

impl LocalRun {
    pub fn new(z: &[f64]) -> LocalRun {
        LocalRun {
            best_z: z.to_vec(),
            best_f: f64::INFINITY,
            evaluations: 0,
            gradients: 0,
            history: Vec::new(),
            interrupted: false,
        }
    }

    /// Records one evaluation of the local run.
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
    }
}

/// Local methods (run from a start; multi-start from many).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Local {
    Lbfgs,
    Lm,
    Sqp,
    NelderMead,
}

/// Global methods (population based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Global {
    De,
    Pso,
    Cmaes,
}

/// An optimizer: a multi-start local method, a global method, or a global method polished by
/// a local one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    Multistart(Local),
    Global(Global),
    Hybrid(Global, Local),
}

impl Local {
    pub const ALL: [Local; 4] = [Local::Lbfgs, Local::Lm, Local::Sqp, Local::NelderMead];
    pub fn name(&self) -> &'static str {
        match self {
            Local::Lbfgs => "lbfgs",
            Local::Lm => "lm",
            Local::Sqp => "sqp",
            Local::NelderMead => "nelder-mead",
        }
    }
    /// Whether the method uses derivatives.
    pub fn uses_gradients(&self) -> bool {
        !matches!(self, Local::NelderMead)
    }
}

impl Global {
    pub const ALL: [Global; 3] = [Global::De, Global::Pso, Global::Cmaes];
    pub fn name(&self) -> &'static str {
        match self {
            Global::De => "de",
            Global::Pso => "pso",
            Global::Cmaes => "cmaes",
        }
    }
}

impl Method {
    /// Every single method and the hybrids of every global method with L-BFGS.
    pub fn all() -> Vec<Method> {
        let mut v: Vec<Method> = Local::ALL.into_iter().map(Method::Multistart).collect();
        v.extend(Global::ALL.into_iter().map(Method::Global));
        v.extend(
            Global::ALL
                .into_iter()
                .map(|g| Method::Hybrid(g, Local::Lbfgs)),
        );
        v
    }

    pub fn name(&self) -> String {
        match self {
            Method::Multistart(l) => l.name().to_string(),
            Method::Global(g) => g.name().to_string(),
            Method::Hybrid(g, l) => format!("{}+{}", g.name(), l.name()),
        }
    }

    /// Parses `lbfgs`, `de`, `de+lbfgs`, ...
    pub fn parse(s: &str) -> Option<Method> {
        let local = |s: &str| Local::ALL.into_iter().find(|l| l.name() == s);
        let global = |s: &str| Global::ALL.into_iter().find(|g| g.name() == s);
        match s.split_once('+') {
            Some((g, l)) => Some(Method::Hybrid(global(g)?, local(l)?)),
            None => local(s)
                .map(Method::Multistart)
                .or_else(|| global(s).map(Method::Global)),
        }
    }

    /// The names `parse` accepts, for messages.
    pub fn names() -> String {
        let mut v: Vec<String> = Local::ALL.iter().map(|l| l.name().to_string()).collect();
        v.extend(Global::ALL.iter().map(|g| g.name().to_string()));
        v.push("GLOBAL+LOCAL (e.g. de+lbfgs, cmaes+sqp)".into());
        v.join(", ")
    }
}

/// Settings common to all optimizers.
#[derive(Debug, Clone, Serialize)]
pub struct Settings {
    pub seed: u64,
    /// Starts of multi-start methods (the problem's design is the first; 0: as many as the
    /// budget allows).
    pub starts: usize,
    /// Population size of population methods (0: automatic).
    pub population: usize,
}

/// Share of the budget a hybrid gives its global method.
pub const GLOBAL_SHARE: f64 = 0.5;

/// Runs `method` on `problem`.
pub fn run<P: Objective>(
    method: Method,
    problem: &P,
    settings: &Settings,
    budget: &Budget,
    progress: Option<&(dyn Fn(u64, f64) + Sync)>,
) -> OptimResult {
    let name = method.name();
    let mut tracker = Tracker::new(budget, problem.dim(), progress);
    // The problem's own design is the first evaluation, so that even a run interrupted at once
    // reports a real design.
    let z0 = problem.initial();
    let f0 = problem.worker().value(&z0);
    tracker.record(&z0, f0, false);
    let stop = match method {
        Method::Multistart(l) => multistart::run(l, problem, settings, budget, &mut tracker),
        Method::Global(g) => global(g, problem, settings, budget.max_evaluations, &mut tracker).0,
        Method::Hybrid(g, l) => {
            let share = (GLOBAL_SHARE * budget.max_evaluations as f64) as u64;
            let (stop, members) = global(g, problem, settings, share, &mut tracker);
            if matches!(
                stop,
                StopReason::Interrupted | StopReason::TargetReached | StopReason::TimeBudget
            ) {
                stop
            } else {
                // Polish the global method's best designs; any budget left goes to the local
                // method's own multi-start.
                match multistart::polish(l, problem, &members, budget, &mut tracker) {
                    StopReason::Converged => {
                        multistart::run(l, problem, settings, budget, &mut tracker)
                    }
                    s => s,
                }
            }
        }
    };
    tracker.finish(&name, stop)
}

/// Runs a global method with `share` evaluations; returns why it stopped and its final
/// members, best first.
fn global<P: Objective>(
    g: Global,
    problem: &P,
    settings: &Settings,
    share: u64,
    tracker: &mut Tracker,
) -> (StopReason, Vec<Vec<f64>>) {
    match g {
        Global::De => de::run(problem, settings, share, tracker),
        Global::Pso => pso::run(problem, settings, share, tracker),
        Global::Cmaes => cmaes::run(problem, settings, share, tracker),
    }
}
