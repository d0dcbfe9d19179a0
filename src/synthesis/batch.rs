//! The synthesis problem as an optimizer [`Objective`], and thread pools.
//!
//! Each rayon worker owns one [`Evaluator`] (its sweeps reuse their buffers); every candidate's
//! input sweep runs sequentially with continuation. A candidate's value depends only on the
//! candidate, so results are bit-identical for any number of threads.

use crate::optim::{Objective, Worker};
use crate::synthesis::{Evaluator, SynthesisProblem};

impl Objective for SynthesisProblem {
    type Worker<'a> = Evaluator<'a>;
    fn dim(&self) -> usize {
        self.n()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        SynthesisProblem::bounds(self)
    }
    fn initial(&self) -> Vec<f64> {
        self.initial_design()
    }
    fn start_box(&self) -> (Vec<f64>, Vec<f64>) {
        self.target_box()
    }
    fn worker(&self) -> Evaluator<'_> {
        Evaluator::new(self)
    }
}

impl Worker for Evaluator<'_> {
    fn value(&mut self, z: &[f64]) -> f64 {
        self.objective(z)
    }
    fn value_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        self.objective_and_gradient(z, grad)
    }
    fn n_residuals(&self) -> usize {
        Evaluator::n_residuals(self)
    }
    fn residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64 {
        Evaluator::residuals(self, z, r, jac)
    }
    fn n_constraints(&self) -> usize {
        Evaluator::n_constraints(self)
    }
    fn constraints(&mut self, z: &[f64], g: &mut [f64], jac: &mut [f64]) {
        Evaluator::constraints(self, z, g, jac)
    }
    fn separate_constraints(&mut self) {
        self.geometric_penalty = false;
    }
    fn constraint_penalty(&self, g: &[f64]) -> f64 {
        g.iter()
            .map(|v| self.problem.constraint_weight * v.max(0.0).powi(2))
            .sum()
    }
}

/// F(z) for every candidate, in parallel on the current rayon pool.
pub fn objectives(problem: &SynthesisProblem, candidates: &[Vec<f64>]) -> Vec<f64> {
    crate::optim::batch_values(problem, candidates)
}

/// Runs `f` on a rayon pool of `threads` threads (0: one per core).
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}
