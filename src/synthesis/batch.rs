//! Parallel evaluation of candidate designs.
//!
//! Each rayon worker owns one [`Evaluator`] (its sweeps reuse their buffers); every candidate's
//! input sweep runs sequentially with continuation. A candidate's value depends only on the
//! candidate, so results are bit-identical for any number of threads.

use rayon::prelude::*;

use crate::synthesis::{Evaluator, SynthesisProblem};

/// F(z) for every candidate, in parallel on the current rayon pool.
pub fn objectives(problem: &SynthesisProblem, candidates: &[Vec<f64>]) -> Vec<f64> {
    candidates
        .par_iter()
        .map_init(|| Evaluator::new(problem), |ev, z| ev.objective(z))
        .collect()
}

/// Runs `f` on a rayon pool of `threads` threads (0: rayon's default).
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}
