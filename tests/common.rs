//! Helpers shared by the integration tests.

use std::path::{Path, PathBuf};

use centrode::model::Mechanism;
use centrode::problem::Problem;
use centrode::synthesis::SynthesisProblem;

/// Path of a file in `problems/`.
pub fn problem_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(name)
}

/// Loads a shipped problem.
pub fn load(name: &str) -> Mechanism {
    let p = Problem::load(&problem_path(name)).expect("shipped problem parses");
    Mechanism::from_problem(&p).expect("shipped problem is valid")
}

/// Loads a shipped synthesis problem.
pub fn synthesis(name: &str) -> SynthesisProblem {
    let p = Problem::load(&problem_path(name)).expect("shipped problem parses");
    SynthesisProblem::from_problem(&p).expect("shipped synthesis problem is valid")
}

/// Builds a mechanism from TOML text.
pub fn mech(text: &str) -> Mechanism {
    let p = Problem::parse(Path::new("test.toml"), text).expect("test problem parses");
    Mechanism::from_problem(&p).expect("test problem is valid")
}

/// The paper's four-bar with fixed pivot B moved to (bx, 0).
pub fn fourbar_with_b(bx: f64, phi: &str) -> String {
    format!(
        r#"
[points]
A  = {{ x = 0.0, y = 0.0, fixed = true }}
B  = {{ x = {bx:?}, y = 0.0, fixed = true }}
P1 = {{ x = 0.0, y = 2.5 }}
P2 = {{ x = 2.0, y = 2.5 }}
[bodies]
link1 = ["A", "B"]
link2 = ["A", "P1"]
link3 = ["P1", "P2"]
link4 = ["B", "P2"]
[driver]
segment = ["P1", "P2"]
[analysis]
phi_deg = {phi}
icr = [["link3", "link1"]]
"#
    )
}

/// A small deterministic generator (xorshift) for random designs in tests.
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}
