//! The synthesis problem as an [`OptimizationProblem`], its evaluator's capabilities, and
//! batch evaluation.
//!
//! Each rayon worker owns one [`Evaluator`] (its sweeps reuse their buffers); every candidate's
//! input sweep runs sequentially with continuation. A candidate's value depends only on the
//! candidate, so results are bit-identical for any number of threads.
//!
//! The evaluator's [`Cost`], [`Gradient`] and [`LeastSquares`] are those of f, the target
//! terms with the assembly penalty; [`Constrained`] gives the geometric constraints and the
//! transmission-angle window at every target input; [`Penalty`] gives F = f + rho sum
//! max(0, g)^2, computed in one pass.

use crate::optim::{
    self, Budget, Constrained, Cost, Gradient, LeastSquares, Method, OptimResult,
    OptimizationProblem, Penalty, Settings, SettingsError,
};
use std::time::Instant;

use crate::synthesis::{Evaluator, SynthesisProblem};

impl OptimizationProblem for SynthesisProblem {
    type Evaluator<'a> = Evaluator<'a>;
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
    fn evaluator(&self) -> Evaluator<'_> {
        Evaluator::new(self)
    }
    fn seeds(&self) -> Vec<Vec<f64>> {
        super::exact_starts::exact_starts(self)
    }
}

impl Cost for Evaluator<'_> {
    fn cost(&mut self, z: &[f64]) -> f64 {
        self.evaluate(z, None, false)
    }
}

impl Gradient for Evaluator<'_> {
    fn cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        self.evaluate(z, Some(grad), false)
    }
}

impl LeastSquares for Evaluator<'_> {
    fn n_residuals(&self) -> usize {
        Evaluator::residual_len(self, false)
    }
    fn residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64 {
        Evaluator::residual_vector(self, z, r, jac, false)
    }
}

impl Constrained for Evaluator<'_> {
    fn n_constraints(&self) -> usize {
        Evaluator::constraint_count(self)
    }
    fn constraints(&mut self, z: &[f64], g: &mut [f64], jac: &mut [f64]) {
        Evaluator::constraint_values(self, z, g, jac)
    }
    fn penalty(&self, g: &[f64]) -> f64 {
        g.iter()
            .map(|v| self.problem.constraint_weight * v.max(0.0).powi(2))
            .sum()
    }
    /// 1e-9 of the design's length scale (lengths) or 1e-9 (angles, cosines), whichever is
    /// larger.
    fn feasibility_tolerance(&self) -> f64 {
        1e-9 * self.problem.length.max(1.0)
    }
    /// Assembled, on the branch of the initial pose, at every input of every target.
    fn assembles(&mut self, z: &[f64]) -> bool {
        self.run(z);
        self.sweep.assembled.iter().all(|&a| a)
    }
}

impl Penalty for Evaluator<'_> {
    fn penalized_cost(&mut self, z: &[f64]) -> f64 {
        self.evaluate(z, None, true)
    }
    fn penalized_cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        self.evaluate(z, Some(grad), true)
    }
    fn n_penalized_residuals(&self) -> usize {
        Evaluator::residual_len(self, true)
    }
    fn penalized_residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64 {
        Evaluator::residual_vector(self, z, r, jac, true)
    }
}

/// F(z) for every candidate, in parallel on the current rayon pool.
pub fn objectives(problem: &SynthesisProblem, candidates: &[Vec<f64>]) -> Vec<f64> {
    crate::optim::batch_values(problem, candidates)
}

/// [`objectives`], stopped when `interrupt` is set (checked before every candidate: at most
/// one candidate per thread is evaluated after it); None when stopped.
pub fn objectives_until(
    problem: &SynthesisProblem,
    candidates: &[Vec<f64>],
    interrupt: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Option<Vec<f64>> {
    let budget = crate::optim::Budget::evaluations(u64::MAX).with_interrupt(interrupt);
    let values = crate::optim::Workers::stopping(problem, &budget).values(candidates);
    values.into_iter().collect()
}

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

/// Runs `f` on a rayon pool of `threads` threads (0: one per core).
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

/// Measures c = time(F and gradient) / time(F) at the problem's design.
pub fn measure_gradient_cost(sp: &SynthesisProblem) -> f64 {
    let mut ev = Evaluator::new(sp);
    let z = sp.initial_design();
    let mut g = vec![0.0; sp.n()];
    // Alternate the two kinds in blocks until each has run for at least 0.3 s.
    let (mut tf, mut tg, mut nf, mut ng) = (0.0, 0.0, 0u32, 0u32);
    while tf < 0.3 || tg < 0.3 {
        let t = Instant::now();
        for _ in 0..20 {
            std::hint::black_box(ev.objective(&z));
        }
        tf += t.elapsed().as_secs_f64();
        nf += 20;
        let t = Instant::now();
        for _ in 0..20 {
            std::hint::black_box(ev.objective_and_gradient(&z, &mut g));
        }
        tg += t.elapsed().as_secs_f64();
        ng += 20;
    }
    let (tf, tg) = (tf / nf as f64, tg / ng as f64);
    (tg / tf.max(1e-12)).max(1.0)
}
