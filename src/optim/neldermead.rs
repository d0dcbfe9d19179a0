//! Nelder-Mead (argmin) from one start, derivative-free, in the box coordinates of
//! [`super::lbfgs::BoxMap`] (every evaluated design lies inside the bounds).

use std::cell::RefCell;

use argmin::core::{CostFunction, Error, Executor};

use argmin::solver::neldermead::NelderMead;

use super::lbfgs::BoxMap;
use super::{Budget, LocalRun, Objective, Worker};

struct Local<'a, W> {
    worker: RefCell<W>,
    map: &'a BoxMap,
    cap: u64,
    budget: &'a Budget,
    z: RefCell<Vec<f64>>,
    run: RefCell<LocalRun>,
}

impl<W: Worker> CostFunction for &Local<'_, W> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        // argmin's Nelder-Mead unwraps some cost results, so the cap and an interrupt answer
        // +inf (no evaluation) instead of an error; the iteration limit ends the run.
        let mut run = self.run.borrow_mut();
        if run.evaluations >= self.cap {
            return Ok(f64::INFINITY);
        }
        if self.budget.interrupted() {
            run.interrupted = true;
            return Ok(f64::INFINITY);
        }
        let mut z = self.z.borrow_mut();
        self.map.to_box(u, &mut z);
        let f = self.worker.borrow_mut().value(&z);
        run.record(&z, f, false);
        Ok(f)
    }
}

/// Initial simplex size in the unconstrained coordinates (radians of the sine map).
pub const SIMPLEX_SIZE: f64 = 0.3;

/// One Nelder-Mead run from z_start with at most `cap` evaluations.
pub fn local<P: Objective>(problem: &P, z_start: &[f64], cap: u64, budget: &Budget) -> LocalRun {
    let (lo, hi) = problem.bounds();
    let map = BoxMap { lo, hi };
    let n = z_start.len();
    let u0 = map.from_box(z_start);
    let mut simplex = vec![u0.clone()];
    for i in 0..n {
        let mut u = u0.clone();
        u[i] += SIMPLEX_SIZE;
        simplex.push(u);
    }
    let loc = Local {
        worker: RefCell::new(problem.worker()),
        map: &map,
        cap,
        budget,
        z: RefCell::new(vec![0.0; n]),
        run: RefCell::new(LocalRun::new(z_start)),
    };
    if let Ok(solver) = NelderMead::new(simplex).with_sd_tolerance(1e-14) {
        let _ = Executor::new(&loc, solver)
            .configure(|s| s.max_iters(cap))
            .run();
    }
    loc.run.into_inner()
}
