//! The one place where a run's limits are kept: the [`Budget`] (evaluations, seconds, target,
//! interrupt flag), the [`Tracker`] that counts a whole run's evaluations and keeps its best
//! design, and [`Counted`], the wrapper through which every local run evaluates, which checks
//! its share of evaluations and the interrupt before each evaluation and answers
//! [`Exhausted`] once either is used up.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use super::interface::{Constrained, Cost, Gradient, LeastSquares};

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
    /// Set (for example by a Ctrl-C handler of the application) to stop as soon as possible.
    pub interrupt: Arc<AtomicBool>,
    /// When the clock of `max_seconds` started (normally when the budget was made).
    pub started: Instant,
}

/// A budget that cannot bound a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BudgetError {
    /// No evaluation allowed.
    NoEvaluations,
    /// A time limit that is not a positive, finite number of seconds.
    Seconds(f64),
}

impl std::fmt::Display for BudgetError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BudgetError::NoEvaluations => write!(f, "the budget must be at least 1 evaluation"),
            BudgetError::Seconds(s) => {
                write!(
                    f,
                    "the time limit must be a positive number of seconds, got {s}"
                )
            }
        }
    }
}

impl std::error::Error for BudgetError {}

impl Budget {
    /// A validated budget for a run of `method`: `evaluations` (at least 1; None: the
    /// method's [`default_evaluations`](super::Method::default_evaluations)), `seconds` of
    /// wall clock if given (positive and finite), no target, its own interrupt flag; the
    /// clock starts now.
    ///
    /// ```
    /// use centrode::optim::{Budget, BudgetError, Method};
    ///
    /// let auto = Budget::new(Method::Auto, None, Some(30.0))?;
    /// assert_eq!((auto.max_evaluations, auto.max_seconds), (75_000, 30.0));
    /// assert_eq!(
    ///     Budget::new(Method::Auto, Some(0), None).unwrap_err(),
    ///     BudgetError::NoEvaluations
    /// );
    /// # Ok::<(), BudgetError>(())
    /// ```
    pub fn new(
        method: super::Method,
        evaluations: Option<u64>,
        seconds: Option<f64>,
    ) -> Result<Budget, BudgetError> {
        let max_evaluations = evaluations.unwrap_or(method.default_evaluations());
        if max_evaluations == 0 {
            return Err(BudgetError::NoEvaluations);
        }
        if let Some(s) = seconds.filter(|s| !(*s > 0.0 && s.is_finite())) {
            return Err(BudgetError::Seconds(s));
        }
        Ok(Budget {
            max_seconds: seconds.unwrap_or(f64::INFINITY),
            ..Budget::evaluations(max_evaluations)
        })
    }

    /// The same budget stopped by `interrupt` (a flag the application sets, on Ctrl-C say).
    pub fn with_interrupt(self, interrupt: Arc<AtomicBool>) -> Budget {
        Budget { interrupt, ..self }
    }

    /// The same budget, stopping once the best objective is at or below `target`.
    pub fn with_target(self, target: f64) -> Budget {
        Budget {
            target: Some(target),
            ..self
        }
    }

    /// A budget of `max_evaluations` evaluations, no time limit, no target.
    pub fn evaluations(max_evaluations: u64) -> Budget {
        Budget {
            max_evaluations,
            max_seconds: f64::INFINITY,
            target: None,
            interrupt: Arc::new(AtomicBool::new(false)),
            started: Instant::now(),
        }
    }

    /// Whether the interrupt flag is set.
    pub fn interrupted(&self) -> bool {
        self.interrupt.load(Ordering::Relaxed)
    }

    /// Whether `max_seconds` have passed since `started`.
    pub fn time_up(&self) -> bool {
        self.max_seconds.is_finite() && self.started.elapsed().as_secs_f64() >= self.max_seconds
    }

    /// The interrupt or the clock, if either says stop (checked before every evaluation, and
    /// by methods that may loop without evaluating).
    pub fn halt(&self) -> Option<StopReason> {
        if self.interrupted() {
            Some(StopReason::Interrupted)
        } else if self.time_up() {
            Some(StopReason::TimeBudget)
        } else {
            None
        }
    }
}

/// Why a run, or one local run, stopped: each way a run can end has its own reason, and the
/// `Converged*` reasons name the test that held ([`StopReason::converged`]).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The (projected) gradient vanished: L-BFGS's `tolerance_grad`, Levenberg-Marquardt's
    /// |P(J^T r)|_inf <= 1e-14 (1 + F).
    ConvergedGradient,
    /// A step moved no variable by more than the method's step tolerance
    /// (Levenberg-Marquardt's `xtol`, SQP's 1e-14 of each range), or the smallest step the
    /// largest damping allows did.
    ConvergedStep,
    /// A step lowered the objective by at most the method's share (Levenberg-Marquardt's
    /// `ftol`, L-BFGS's `tolerance_cost`).
    ConvergedDecrease,
    /// SQP: the quadratic model predicts no decrease of the merit function (a KKT point of the
    /// linearised problem).
    ConvergedModel,
    /// Nelder-Mead: the simplex's values spread less than `sd_tolerance`.
    ConvergedSimplex,
    /// The objective is exactly zero.
    ConvergedZero,
    /// Levenberg-Marquardt: no step lowered the objective up to the largest damping while
    /// the steps were still above `xtol` (a wrong Jacobian or a non-smooth objective).
    NoDescent,
    /// SQP: the trust region shrank below 1e-12 of the ranges without an accepted step.
    TrustRegionCollapsed,
    /// SQP: the quadratic programs failed (clarabel found no solution) until the trust region
    /// collapsed, or one could not be set up.
    QpFailed,
    /// The line search found no acceptable step (L-BFGS).
    LineSearchFailed,
    /// The method could not go on (a singular system at every damping, a solver that could
    /// not be built).
    SolverFailed,
    /// A local run used the evaluations it was given.
    EvaluationCap,
    /// A local run reached its iteration limit.
    IterationLimit,
    /// The run's evaluations are used.
    EvaluationBudget,
    /// The run's seconds are used.
    TimeBudget,
    /// The best objective reached the target.
    TargetReached,
    /// The interrupt flag was set.
    Interrupted,
    /// `auto`: the stopping rule's evidence holds (no minimum left unseen, the best one
    /// found by `confirmations` runs).
    Confident,
    /// `auto`: the best value did not improve over the last share of the work
    /// (`stall_share`).
    Stalled,
    /// A multi-start or a global method whose best design no local run found: every start or
    /// generation it was given ran.
    Finished,
}

impl StopReason {
    /// Whether a local run that ended so ended at a local minimum (a convergence test held).
    pub fn converged(self) -> bool {
        matches!(
            self,
            StopReason::ConvergedGradient
                | StopReason::ConvergedStep
                | StopReason::ConvergedDecrease
                | StopReason::ConvergedModel
                | StopReason::ConvergedSimplex
                | StopReason::ConvergedZero
        )
    }
}

/// Best design found and the counters of a run.
#[derive(Debug, Clone, Serialize)]
pub struct OptimResult {
    /// The method's name (`lbfgs`, `de+lbfgs`, ...).
    pub optimizer: String,
    /// The best design.
    pub best_z: Vec<f64>,
    /// Its penalized objective F.
    pub best_f: f64,
    /// Objective evaluations.
    pub evaluations: u64,
    /// Of which with gradient.
    pub gradient_evaluations: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Why the run stopped.
    pub stop: StopReason,
    /// How the local runs ended (reason -> count); empty for a global method alone.
    pub local_stops: BTreeMap<StopReason, u64>,
    /// `auto`: the distinct local minima found, best first.
    pub basins: Vec<Basin>,
    /// `auto`: how much of the space its local runs have seen.
    pub coverage: Option<Coverage>,
    /// (evaluations, best objective, seconds) after each improvement.
    pub history: Vec<(u64, f64, f64)>,
    /// Whether `best_z` is feasible: it assembles wherever the problem needs it to and holds
    /// every constraint ([`is_feasible`](super::interface::is_feasible)). When false, no design
    /// the run ended at was, and `best_z` is the assembling design that violates its
    /// constraints least (or, where none assembles, the best by F).
    pub feasible: bool,
}

/// How much of the space a multi-start has seen, by the Bayesian estimates of Boender and
/// Rinnooy Kan (1987, Mathematical Programming 37): after n local runs that ended in w
/// distinct minima, with a uniform prior on the number of minima and on their basins' relative
/// sizes, the posterior expected number of minima is w (n - 1) / (n - w - 2) (for n > w + 2)
/// and the expected share of the space in the basins of minima not yet found is
/// w (w + 1) / (n (n - 1)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Coverage {
    /// Local runs that ended in a minimum (n).
    pub runs: u64,
    /// Distinct minima they found (w).
    pub minima: usize,
    /// Expected number of minima in all (None while n <= w + 2: no estimate yet).
    pub expected_minima: Option<f64>,
    /// Expected share of the space in the basins of unseen minima (1 before two runs).
    pub unexplored_share: f64,
}

impl Coverage {
    /// The estimates for `basins`.
    pub fn of(basins: &[Basin]) -> Coverage {
        let n = basins.iter().map(|b| b.count).sum::<u64>();
        let w = basins.len();
        let (nf, wf) = (n as f64, w as f64);
        Coverage {
            runs: n,
            minima: w,
            expected_minima: (n > w as u64 + 2).then(|| wf * (nf - 1.0) / (nf - wf - 2.0)),
            unexplored_share: if n >= 2 {
                (wf * (wf + 1.0) / (nf * (nf - 1.0))).min(1.0)
            } else {
                1.0
            },
        }
    }

    /// Boender and Rinnooy Kan's optimal stopping rule for the number of minima: the
    /// expected number of minima rounds to the number found.
    pub fn confident(&self) -> bool {
        self.expected_minima
            .is_some_and(|e| e < self.minima as f64 + 0.5)
    }

    /// Local runs after which the rule would hold if no new minimum were found: the least n
    /// with w (w + 1) / (n - w - 2) < 1/2, n = 2 w (w + 1) + w + 3.
    pub fn runs_needed(&self) -> u64 {
        let w = self.minima as u64;
        2 * w * (w + 1) + w + 3
    }
}

/// A local minimum and how many local runs ended in it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Basin {
    /// Its penalized objective (the best of the runs that found it).
    pub objective: f64,
    /// Local runs that ended in it.
    pub count: u64,
    /// Its design.
    pub design: Vec<f64>,
}

/// Counts a run's evaluations, keeps the best design, checks the budget and reports progress.
pub struct Tracker<'a> {
    /// The run's limits.
    pub budget: &'a Budget,
    start: Instant,
    /// Evaluations so far.
    pub evaluations: u64,
    /// Of which with gradient.
    pub gradients: u64,
    /// Best objective so far.
    pub best_f: f64,
    /// Best design so far.
    pub best_z: Vec<f64>,
    /// How the local run that found the best design ended.
    pub best_local_stop: Option<StopReason>,
    /// How the local runs ended.
    pub local_stops: BTreeMap<StopReason, u64>,
    /// The distinct local minima found (`auto`).
    pub basins: Vec<Basin>,
    /// (evaluations, best objective, seconds) after each improvement.
    pub history: Vec<(u64, f64, f64)>,
    /// The best design of every finished local run, with its F: the candidates for the answer
    /// when the best design by F is not feasible.
    pub ends: Vec<(f64, Vec<f64>)>,
    progress: Option<&'a (dyn Fn(u64, f64) + Sync)>,
}

impl<'a> Tracker<'a> {
    /// A tracker for designs of `n` variables.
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
            best_local_stop: None,
            local_stops: BTreeMap::new(),
            basins: Vec::new(),
            history: Vec::new(),
            ends: Vec::new(),
            progress,
        }
    }

    fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Records one evaluated design.
    pub fn record(&mut self, z: &[f64], f: f64, gradient: bool) {
        let counters = (&mut self.evaluations, &mut self.gradients);
        if count_and_keep_best(
            counters,
            (&mut self.best_f, &mut self.best_z),
            z,
            f,
            gradient,
        ) {
            self.best_local_stop = None;
            self.history.push((self.evaluations, f, self.elapsed()));
        }
    }

    /// Merges a local run made on its own evaluator: counters, best design, history and how
    /// it ended.
    pub fn absorb(&mut self, run: &LocalRun) {
        *self.local_stops.entry(run.stop).or_insert(0) += 1;
        if run.best_f.is_finite() {
            self.ends.push((run.best_f, run.best_z.clone()));
        }
        self.absorb_progress(run);
    }

    /// Merges the counters, best design and history of a local run that is not over (it
    /// goes on from its best design), leaving its stop uncounted.
    pub fn absorb_progress(&mut self, run: &LocalRun) {
        let base = self.evaluations;
        self.evaluations += run.evaluations;
        self.gradients += run.gradients;
        if run.best_f < self.best_f {
            self.best_f = run.best_f;
            self.best_z.copy_from_slice(&run.best_z);
            self.best_local_stop = Some(run.stop);
        }
        let t = self.elapsed();
        for &(e, f) in &run.history {
            if self.history.last().is_none_or(|&(_, b, _)| f < b) {
                self.history.push((base + e, f, t));
            }
        }
    }

    /// Records a batch's designs and their values, those evaluated (see
    /// [`Workers::values`](super::Workers::values)).
    pub fn record_batch(&mut self, zs: &[Vec<f64>], fs: &[Option<f64>]) {
        for (z, f) in zs.iter().zip(fs) {
            if let Some(f) = *f {
                self.record(z, f, false);
            }
        }
        self.report();
    }

    /// Calls the progress callback with the current counters.
    pub fn report(&self) {
        if let Some(p) = self.progress {
            p(self.evaluations, self.best_f);
        }
    }

    /// Replaces the best design by `z` with objective `f` (a constrained polish whose feasible
    /// result is the answer even where a penalized design scored lower).
    pub fn replace_best(&mut self, z: &[f64], f: f64) {
        self.best_f = f;
        self.best_z.copy_from_slice(z);
        let t = self.elapsed();
        self.history.push((self.evaluations, f, t));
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
        } else if self.budget.time_up() {
            Some(StopReason::TimeBudget)
        } else {
            None
        }
    }

    /// The result of the run, stopped for `stop`, its best design feasible or not.
    pub fn finish(self, optimizer: &str, stop: StopReason, feasible: bool) -> OptimResult {
        OptimResult {
            optimizer: optimizer.to_string(),
            best_z: self.best_z,
            best_f: self.best_f,
            evaluations: self.evaluations,
            gradient_evaluations: self.gradients,
            seconds: self.start.elapsed().as_secs_f64(),
            stop,
            local_stops: self.local_stops,
            coverage: (!self.basins.is_empty()).then(|| Coverage::of(&self.basins)),
            basins: self.basins,
            history: self.history,
            feasible,
        }
    }
}

/// Counts an evaluation (and a gradient evaluation) and keeps (f, z) if f is below the best;
/// true when it is.
fn count_and_keep_best(
    (evaluations, gradients): (&mut u64, &mut u64),
    (best_f, best_z): (&mut f64, &mut Vec<f64>),
    z: &[f64],
    f: f64,
    gradient: bool,
) -> bool {
    *evaluations += 1;
    if gradient {
        *gradients += 1;
    }
    let better = f < *best_f;
    if better {
        *best_f = f;
        best_z.copy_from_slice(z);
    }
    better
}

/// Outcome of one local run on its own evaluator.
#[derive(Debug, Clone)]
pub struct LocalRun {
    /// Best design of the run.
    pub best_z: Vec<f64>,
    /// Its objective.
    pub best_f: f64,
    /// Evaluations of the run.
    pub evaluations: u64,
    /// Of which with gradient.
    pub gradients: u64,
    /// (evaluations within this run, best objective) after each improvement.
    pub history: Vec<(u64, f64)>,
    /// Why it stopped.
    pub stop: StopReason,
    /// The last iterate the method accepted (its answer; SQP's may be feasible where the
    /// best by F is not).
    pub last_z: Vec<f64>,
}

/// A local run's evaluations or the interrupt are used up: stop with this reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Exhausted(pub StopReason);

impl std::fmt::Display for Exhausted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "local run stopped: {:?}", self.0)
    }
}

impl std::error::Error for Exhausted {}

/// An evaluator as seen by one local run: every evaluation is first admitted (the run's cap
/// of evaluations not reached, the interrupt flag not set), then recorded (counters, best
/// design, history).
pub struct Counted<'b, E> {
    /// The evaluator.
    pub inner: E,
    cap: u64,
    budget: &'b Budget,
    run: LocalRun,
    accepted: bool,
}

impl<'b, E> Counted<'b, E> {
    /// A run of at most `cap` evaluations from `z_start`.
    pub fn new(inner: E, z_start: &[f64], cap: u64, budget: &'b Budget) -> Self {
        Counted {
            inner,
            cap,
            budget,
            accepted: false,
            run: LocalRun {
                best_z: z_start.to_vec(),
                best_f: f64::INFINITY,
                evaluations: 0,
                gradients: 0,
                history: Vec::new(),
                // Set by `finish`.
                stop: StopReason::Finished,
                last_z: z_start.to_vec(),
            },
        }
    }

    /// Whether another evaluation may be made: the run's cap, the interrupt and the clock.
    ///
    /// A design with a non-finite entry (a method's arithmetic overflowed) is never evaluated:
    /// the run ends as [`StopReason::SolverFailed`].
    pub fn admit(&self, z: &[f64]) -> Result<(), Exhausted> {
        if z.iter().any(|v| !v.is_finite()) {
            Err(Exhausted(StopReason::SolverFailed))
        } else if self.run.evaluations >= self.cap {
            Err(Exhausted(StopReason::EvaluationCap))
        } else {
            self.halt()
        }
    }

    /// The interrupt and the clock only (for a method answering from a cache).
    pub fn halt(&self) -> Result<(), Exhausted> {
        match self.budget.halt() {
            Some(reason) => Err(Exhausted(reason)),
            None => Ok(()),
        }
    }

    /// Evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.run.evaluations
    }

    /// Records an evaluation of `z` with objective `f` (made outside the wrappers below).
    pub fn record(&mut self, z: &[f64], f: f64, gradient: bool) {
        let run = &mut self.run;
        let counters = (&mut run.evaluations, &mut run.gradients);
        if count_and_keep_best(counters, (&mut run.best_f, &mut run.best_z), z, f, gradient) {
            run.history.push((run.evaluations, f));
        }
    }

    /// Marks `z` as the method's current iterate.
    pub fn accept(&mut self, z: &[f64]) {
        self.run.last_z.copy_from_slice(z);
        self.accepted = true;
    }

    /// The run's outcome, stopped for `stop`. A method that never called `accept` answers its
    /// best design.
    pub fn finish(mut self, stop: StopReason) -> LocalRun {
        self.run.stop = stop;
        if !self.accepted {
            self.run.last_z.copy_from_slice(&self.run.best_z);
        }
        self.run
    }
}

impl<E: Cost> Counted<'_, E> {
    /// f(z), once admitted.
    pub fn cost(&mut self, z: &[f64]) -> Result<f64, Exhausted> {
        self.admit(z)?;
        let f = self.inner.cost(z);
        self.record(z, f, false);
        Ok(f)
    }
}

impl<E: Gradient> Counted<'_, E> {
    /// f(z) and its gradient, once admitted.
    pub fn cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> Result<f64, Exhausted> {
        self.admit(z)?;
        let f = self.inner.cost_and_gradient(z, grad);
        self.record(z, f, true);
        Ok(f)
    }
}

impl<E: LeastSquares> Counted<'_, E> {
    /// r(z) and, if asked, its Jacobian, once admitted; returns f = |r|^2.
    pub fn residuals(
        &mut self,
        z: &[f64],
        r: &mut [f64],
        jac: Option<&mut [f64]>,
    ) -> Result<f64, Exhausted> {
        self.admit(z)?;
        let gradient = jac.is_some();
        let f = self.inner.residuals(z, r, jac);
        self.record(z, f, gradient);
        Ok(f)
    }
}

impl<E: LeastSquares + Constrained> Counted<'_, E> {
    /// r(z) (with its Jacobian if asked) and g(z) with its Jacobian, once admitted; returns
    /// f = |r|^2 and records the penalized F = f + P(g), by which every method's designs are
    /// ranked.
    pub fn residuals_and_constraints(
        &mut self,
        z: &[f64],
        r: &mut [f64],
        jac: Option<&mut [f64]>,
        g: &mut [f64],
        g_jac: &mut [f64],
    ) -> Result<f64, Exhausted> {
        self.admit(z)?;
        let gradient = jac.is_some();
        let f = self.inner.residuals(z, r, jac);
        self.inner.constraints(z, g, g_jac);
        let penalized = f + self.inner.penalty(g);
        self.record(z, penalized, gradient);
        Ok(f)
    }
}
