//! L-BFGS (argmin, More-Thuente line search) with exact gradients, from one start.
//!
//! Bounds are kept by the smooth periodic map z = lo + (hi - lo) (1 + sin u) / 2, so argmin
//! works unconstrained in u while every evaluated design lies inside the box; dF/du = dF/dz *
//! (hi - lo) cos(u) / 2. Objective and gradient come from one evaluation, cached per point.

use std::cell::RefCell;

use argmin::core::{CostFunction, Error, Executor, Gradient};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;

use super::{Budget, LocalRun, Objective, Worker};

/// Maps between the box and unconstrained variables.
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

    /// dz/du.
    pub fn slope(&self, u: &[f64], i: usize) -> f64 {
        (self.hi[i] - self.lo[i]) * 0.5 * u[i].cos()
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

struct Local<'a, W> {
    worker: RefCell<W>,
    map: &'a BoxMap,
    cap: u64,
    budget: &'a Budget,
    state: RefCell<State>,
}

struct State {
    key: Vec<f64>,
    f: f64,
    grad_u: Vec<f64>,
    z: Vec<f64>,
    grad_z: Vec<f64>,
    run: LocalRun,
}

impl<W: Worker> Local<'_, W> {
    fn eval(&self, u: &[f64]) -> Result<(), Error> {
        let mut st = self.state.borrow_mut();
        if st.key.as_slice() == u && st.run.evaluations > 0 {
            return Ok(());
        }
        if st.run.evaluations >= self.cap {
            return Err(Error::msg("evaluation cap"));
        }
        if self.budget.interrupted() {
            st.run.interrupted = true;
            return Err(Error::msg("interrupted"));
        }
        let st = &mut *st;
        self.map.to_box(u, &mut st.z);
        let f = self
            .worker
            .borrow_mut()
            .value_and_gradient(&st.z, &mut st.grad_z);
        st.key.clear();
        st.key.extend_from_slice(u);
        st.f = f;
        for i in 0..u.len() {
            st.grad_u[i] = st.grad_z[i] * self.map.slope(u, i);
        }
        st.run.record(&st.z, f, true);
        Ok(())
    }
}

impl<W: Worker> CostFunction for &Local<'_, W> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        self.eval(u)?;
        Ok(self.state.borrow().f)
    }
}

impl<W: Worker> Gradient for &Local<'_, W> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, u: &Vec<f64>) -> Result<Vec<f64>, Error> {
        self.eval(u)?;
        Ok(self.state.borrow().grad_u.clone())
    }
}

/// One L-BFGS run from z_start with at most `cap` evaluations.
pub fn local<P: Objective>(problem: &P, z_start: &[f64], cap: u64, budget: &Budget) -> LocalRun {
    let (lo, hi) = problem.bounds();
    let map = BoxMap { lo, hi };
    let n = z_start.len();
    let u0 = map.from_box(z_start);
    let loc = Local {
        worker: RefCell::new(problem.worker()),
        map: &map,
        cap,
        budget,
        state: RefCell::new(State {
            key: Vec::new(),
            f: f64::INFINITY,
            grad_u: vec![0.0; n],
            z: vec![0.0; n],
            grad_z: vec![0.0; n],
            run: LocalRun::new(z_start),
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
