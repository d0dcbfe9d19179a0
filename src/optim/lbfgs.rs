//! Multi-start L-BFGS (argmin, More-Thuente line search) with exact gradients.
//!
//! Bounds are kept by the smooth periodic map z = lo + (hi - lo) (1 + sin u) / 2, so argmin
//! works unconstrained in u while every evaluated design lies inside the box; dF/du = dF/dz *
//! (hi - lo) cos(u) / 2. Objective and gradient come from one sweep and are cached per point.

use std::cell::RefCell;

use argmin::core::{CostFunction, Error, Executor, Gradient};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{sampling, Budget, OptimResult, Settings, StopReason, Tracker};
use crate::synthesis::{Evaluator, SynthesisProblem};

/// Maps between the box and the unconstrained variables.
#[derive(Debug, Clone)]
pub struct BoxMap {
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

impl BoxMap {
    pub fn to_box(&self, u: &[f64], z: &mut [f64]) {
        for i in 0..u.len() {
            z[i] = self.lo[i] + (self.hi[i] - self.lo[i]) * 0.5 * (1.0 + u[i].sin());
        }
    }

    pub fn from_box(&self, z: &[f64]) -> Vec<f64> {
        (0..z.len())
            .map(|i| {
                (2.0 * (z[i] - self.lo[i]) / (self.hi[i] - self.lo[i]) - 1.0)
                    .clamp(-1.0, 1.0)
                    .asin()
            })
            .collect()
    }
}

/// Outcome of one local run.
pub struct LocalRun {
    pub best_z: Vec<f64>,
    pub best_f: f64,
    pub evaluations: u64,
    pub gradients: u64,
    /// (evaluations within this run, best objective) after each improvement.
    pub history: Vec<(u64, f64)>,
    pub interrupted: bool,
}

struct Local<'a, 'p> {
    ev: RefCell<Evaluator<'p>>,
    map: &'a BoxMap,
    cap: u64,
    budget: &'a Budget,
    state: RefCell<LocalState>,
}

struct LocalState {
    key: Vec<f64>,
    f: f64,
    grad_u: Vec<f64>,
    z: Vec<f64>,
    grad_z: Vec<f64>,
    run: LocalRun,
}

impl Local<'_, '_> {
    fn eval(&self, u: &[f64]) -> Result<(), Error> {
        let mut st = self.state.borrow_mut();
        if st.key.as_slice() == u && st.run.evaluations > 0 {
            return Ok(());
        }
        if st.run.evaluations >= self.cap {
            return Err(Error::msg("evaluation cap"));
        }
        if self
            .budget
            .interrupt
            .load(std::sync::atomic::Ordering::Relaxed)
        {
            st.run.interrupted = true;
            return Err(Error::msg("interrupted"));
        }
        let LocalState { z, grad_z, .. } = &mut *st;
        self.map.to_box(u, z);
        let f = self.ev.borrow_mut().objective_and_gradient(z, grad_z);
        let st = &mut *st;
        st.key.clear();
        st.key.extend_from_slice(u);
        st.f = f;
        for i in 0..u.len() {
            st.grad_u[i] = st.grad_z[i] * (self.map.hi[i] - self.map.lo[i]) * 0.5 * u[i].cos();
        }
        st.run.evaluations += 1;
        st.run.gradients += 1;
        if f < st.run.best_f {
            st.run.best_f = f;
            st.run.best_z.copy_from_slice(&st.z);
            st.run.history.push((st.run.evaluations, f));
        }
        Ok(())
    }
}

impl CostFunction for Local<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        self.eval(u)?;
        Ok(self.state.borrow().f)
    }
}

impl Gradient for Local<'_, '_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, u: &Vec<f64>) -> Result<Vec<f64>, Error> {
        self.eval(u)?;
        Ok(self.state.borrow().grad_u.clone())
    }
}

/// One L-BFGS run from z_start with at most `cap` evaluations.
pub fn local(problem: &SynthesisProblem, z_start: &[f64], cap: u64, budget: &Budget) -> LocalRun {
    let (lo, hi) = problem.bounds();
    let map = BoxMap { lo, hi };
    let n = z_start.len();
    let u0 = map.from_box(z_start);
    let loc = Local {
        ev: RefCell::new(Evaluator::new(problem)),
        map: &map,
        cap,
        budget,
        state: RefCell::new(LocalState {
            key: Vec::new(),
            f: f64::INFINITY,
            grad_u: vec![0.0; n],
            z: vec![0.0; n],
            grad_z: vec![0.0; n],
            run: LocalRun {
                best_z: z_start.to_vec(),
                best_f: f64::INFINITY,
                evaluations: 0,
                gradients: 0,
                history: Vec::new(),
                interrupted: false,
            },
        }),
    };
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), 10)
        .with_tolerance_grad(1e-12)
        .and_then(|s| s.with_tolerance_cost(1e-15));
    if let Ok(solver) = solver {
        // The run ends by convergence, by its cap or by an interrupt; the best point is kept
        // by `eval` either way, so the executor's own result is not needed.
        let _ = Executor::new(&loc, solver)
            .configure(|s| s.param(u0).max_iters(10_000))
            .run();
    }
    loc.state.into_inner().run
}

impl<'a, 'p> CostFunction for &Local<'a, 'p> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        (*self).cost(u)
    }
}

impl<'a, 'p> Gradient for &Local<'a, 'p> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, u: &Vec<f64>) -> Result<Vec<f64>, Error> {
        (*self).gradient(u)
    }
}

/// Starts per parallel round (fixed, so results do not depend on the thread count).
pub const ROUND: usize = 4;

/// Evaluations a start may use when the number of starts is left to the budget.
pub const START_CAP: u64 = 1_000;

/// Runs L-BFGS from each of `starts` (one parallel round), each with at most `cap`
/// evaluations and within what is left of the budget, and merges the runs in order.
/// Returns true when a run was interrupted.
pub fn round(
    problem: &SynthesisProblem,
    starts: &[Vec<f64>],
    cap: u64,
    budget: &Budget,
    tracker: &mut Tracker,
) -> bool {
    let remaining = tracker.remaining();
    let runs: Vec<LocalRun> = starts
        .par_iter()
        .enumerate()
        .map(|(i, z)| {
            // Later starts of a round get what is left after the earlier ones' caps.
            let c = cap.min(remaining.saturating_sub(i as u64 * cap)).max(1);
            local(problem, z, c, budget)
        })
        .collect();
    let mut interrupted = false;
    for r in runs {
        tracker.absorb(r.evaluations, r.gradients, &r.best_z, r.best_f, &r.history);
        interrupted |= r.interrupted;
    }
    tracker.report();
    interrupted
}

/// Multi-start L-BFGS: the file's design, then Latin-hypercube starts, half near the
/// targets and half over the whole box, in rounds of [`ROUND`] run in parallel, until
/// `settings.starts` starts have run (0: until the budget is spent).
pub fn multistart(
    problem: &SynthesisProblem,
    settings: &Settings,
    budget: &Budget,
    progress: Option<&(dyn Fn(u64, f64) + Sync)>,
) -> OptimResult {
    let n = problem.n();
    let mut tracker = Tracker::new(budget, n, progress);
    let (lo, hi) = problem.bounds();
    let (tlo, thi) = problem.target_box();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let cap = if settings.starts == 0 {
        START_CAP
    } else {
        (budget.max_evaluations / settings.starts as u64).clamp(20, 5 * START_CAP)
    };
    let mut started = 0;
    let mut stop = StopReason::Converged;
    while settings.starts == 0 || started < settings.starts {
        if let Some(s) = tracker.should_stop() {
            stop = s;
            break;
        }
        let size = if settings.starts == 0 {
            ROUND
        } else {
            ROUND.min(settings.starts - started)
        };
        let mut starts = sampling::latin_hypercube(size / 2 + size % 2, &tlo, &thi, &mut rng);
        starts.extend(sampling::latin_hypercube(size / 2, &lo, &hi, &mut rng));
        if started == 0 {
            starts[0] = problem.initial_design();
        }
        started += size;
        if round(problem, &starts, cap, budget, &mut tracker) {
            stop = StopReason::Interrupted;
            break;
        }
    }
    if stop == StopReason::Converged {
        stop = tracker.should_stop().unwrap_or(StopReason::Converged);
    }
    tracker.finish("lbfgs", stop)
}
