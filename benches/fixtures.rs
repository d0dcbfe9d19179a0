//! Fixtures shared by the criterion benchmarks and the integration tests: the shipped problems.

#![allow(dead_code)]

use std::path::PathBuf;

use centrode::kinematics::Mechanism;
use centrode::problem::Problem;
use centrode::synthesis::SynthesisProblem;

/// Seed of the designs around a shipped problem's own.
pub const CANDIDATE_SEED: u64 = 0x2545_f491_4f6c_dd1d;

/// A shipped problem file.
pub fn shipped(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(name)
}

/// A shipped problem, parsed.
pub fn problem(name: &str) -> Problem {
    Problem::load(&shipped(name)).expect("shipped problem parses")
}

/// A shipped mechanism.
pub fn mechanism(name: &str) -> Mechanism {
    problem(name).mechanism().expect("shipped problem is valid")
}

/// A shipped mechanism with its requested centres.
pub fn mechanism_and_centres(name: &str) -> (Mechanism, Vec<(usize, usize)>) {
    let p = problem(name);
    let m = p.mechanism().expect("shipped problem is valid");
    let r = p.analysis_request(&m).expect("shipped analysis is valid");
    (m, r.centres)
}

/// A shipped synthesis problem.
pub fn synthesis(name: &str) -> SynthesisProblem {
    problem(name)
        .synthesis()
        .expect("shipped synthesis problem is valid")
}

/// 360 inputs of one degree, -180 to 179.
pub fn revolution() -> Vec<f64> {
    (0..360).map(|k| (k as f64 - 180.0).to_radians()).collect()
}

/// `n` designs around the problem's own (+-2 % of each range).
pub fn candidates(sp: &SynthesisProblem, n: usize) -> Vec<Vec<f64>> {
    sp.perturbed_designs(n, 0.02, CANDIDATE_SEED)
}
