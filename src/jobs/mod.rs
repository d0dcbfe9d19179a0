//! Command-line jobs: each reads a problem file, runs, and writes its result files atomically.

pub mod bench;
pub mod compare;
pub mod synth;
