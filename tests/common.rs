//! Helpers shared by the integration tests.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use centrode::analysis::AnalysisRequest;
use centrode::kinematics::Mechanism;
use centrode::problem::Problem;
use centrode::synthesis::SynthesisProblem;

#[path = "../benches/fixtures.rs"]
mod fixtures;
pub use fixtures::{mechanism_and_centres, revolution};

/// Path of a file in `problems/`.
pub fn problem_path(name: &str) -> PathBuf {
    fixtures::shipped(name)
}

/// The file names of the shipped problems (`problems/*.toml`), sorted.
pub fn shipped_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(problem_path(""))
        .expect("problems/ is readable")
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            name.ends_with(".toml").then_some(name)
        })
        .collect();
    names.sort();
    names
}

/// Loads a shipped problem's mechanism.
pub fn load(name: &str) -> Mechanism {
    fixtures::mechanism(name)
}

/// Loads a shipped problem's mechanism and analysis request.
pub fn load_request(name: &str) -> (Mechanism, AnalysisRequest) {
    let p = fixtures::problem(name);
    let m = p.mechanism().expect("shipped problem is valid");
    let r = p.analysis_request(&m).expect("shipped analysis is valid");
    (m, r)
}

/// Loads a shipped synthesis problem.
pub fn synthesis(name: &str) -> SynthesisProblem {
    fixtures::synthesis(name)
}

/// The mechanism with every initial coordinate multiplied by `k`.
pub fn scaled(m: &Mechanism, k: f64) -> Mechanism {
    let mut m = m.clone();
    for p in &mut m.points {
        p.initial *= k;
    }
    m
}

/// Builds a mechanism from TOML text.
pub fn mech(text: &str) -> Mechanism {
    mech_request(text).0
}

/// Builds a mechanism and its analysis request from TOML text.
pub fn mech_request(text: &str) -> (Mechanism, AnalysisRequest) {
    let p = Problem::parse(Path::new("test.toml"), text).expect("test problem parses");
    let m = p.mechanism().expect("test problem is valid");
    let r = p.analysis_request(&m).expect("test analysis is valid");
    (m, r)
}

/// The paper's six-bar with P5 moved to x = 15: it no longer turns round, and has limit
/// positions on both sides of its initial pose.
pub fn limited_sixbar() -> Mechanism {
    let text = std::fs::read_to_string(problem_path("paper_sixbar.toml"))
        .unwrap()
        .replace("P5 = { x = 25.37229,", "P5 = { x = 15.0,");
    mech(&text)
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

/// A four-bar on the ground pivots A (0, 0) and D (4, 0) with moving joints B and C, the
/// segment `driver` driven.
pub fn fourbar_ad(b: (f64, f64), c: (f64, f64), driver: [&str; 2], phi: &str) -> String {
    format!(
        r#"
[points]
A = {{ x = 0.0, y = 0.0, fixed = true }}
D = {{ x = 4.0, y = 0.0, fixed = true }}
B = {{ x = {:?}, y = {:?} }}
C = {{ x = {:?}, y = {:?} }}
[bodies]
ground = ["A", "D"]
crank = ["A", "B"]
coupler = ["B", "C"]
rocker = ["D", "C"]
[driver]
segment = ["{}", "{}"]
[analysis]
phi_deg = {phi}
"#,
        b.0, b.1, c.0, c.1, driver[0], driver[1]
    )
}

/// Uniform draws for random designs in tests, from the generator the optimizers use
/// (ChaCha8, seeded).
pub struct Rng(rand_chacha::ChaCha8Rng);

impl Rng {
    /// The generator seeded by `seed`.
    pub fn new(seed: u64) -> Rng {
        use rand::SeedableRng;
        Rng(rand_chacha::ChaCha8Rng::seed_from_u64(seed))
    }

    /// A draw from [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        use rand::Rng as _;
        lo + (hi - lo) * self.0.random::<f64>()
    }
}

/// The Whitworth quick-return: the crank O2-B (20, about O2 = (0, 10)) drives the slotted
/// lever O4-S (about O4 = 0) through the pin B in the lever's slot; the lever turns fully.
pub fn whitworth() -> Mechanism {
    centrode::kinematics::MechanismBuilder::new()
        .fixed("O4", 0.0, 0.0)
        .fixed("O2", 0.0, 10.0)
        .point("B", 0.0, 30.0)
        .point("S", 0.0, 50.0)
        .body("ground", ["O4", "O2"])
        .body("crank", ["O2", "B"])
        .body("lever", ["O4", "S"])
        .slide("B", ["O4", "S"])
        .drive_relative("crank", "ground")
        .build()
        .expect("a mechanism of one degree of freedom")
}

/// The offset slider-crank of `problems/slider_crank.toml` with a slider block C-D (D = C + 8
/// along the guide) in a prismatic pair with the ground's guide G1-G2 (D slides; the block
/// keeps its angle), the rod joined to the block at C.
pub fn slider_block() -> Mechanism {
    slider_block_turned(0.0)
}

/// [`slider_block`] turned by `degrees` about A (its guide no longer along an axis).
pub fn slider_block_turned(degrees: f64) -> Mechanism {
    slider_block_listed(degrees, false)
}

/// [`slider_block_turned`] with its points listed in another order (the guide's last, G2
/// before G1) and its guide taken from G2 to G1: no index of a slide's point is what it is
/// in the block's first listing.
pub fn slider_block_reordered(degrees: f64) -> Mechanism {
    slider_block_listed(degrees, true)
}

fn slider_block_listed(degrees: f64, reordered: bool) -> Mechanism {
    let (s, c) = degrees.to_radians().sin_cos();
    // (name, fixed, place before the turn), in the block's first listing.
    let points = [
        ("A", true, (0.0, 0.0)),
        ("G1", true, (-20.0, -5.0)),
        ("G2", true, (80.0, -5.0)),
        ("B", false, (0.0, 10.0)),
        ("C", false, (37.0, -5.0)),
        ("D", false, (45.0, -3.0)),
    ];
    let (order, guide) = if reordered {
        ([5, 3, 0, 4, 2, 1], ["G2", "G1"])
    } else {
        ([0, 1, 2, 3, 4, 5], ["G1", "G2"])
    };
    let mut builder = centrode::kinematics::MechanismBuilder::new();
    for i in order {
        let (name, fixed, (x, y)) = points[i];
        let (x, y) = (c * x - s * y, s * x + c * y);
        builder = if fixed {
            builder.fixed(name, x, y)
        } else {
            builder.point(name, x, y)
        };
    }
    builder
        .body("ground", ["A", "G1", "G2"])
        .body("crank", ["A", "B"])
        .body("rod", ["B", "C"])
        .body("block", ["C", "D"])
        .prismatic("C", guide, Some("block"))
        .drive_relative("crank", "ground")
        .build()
        .expect("a mechanism of one degree of freedom")
}

/// The inputs from `from` to `to` degrees in steps of `step` (both ends), in radians.
pub fn degrees(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step).round() as usize;
    (0..=n)
        .map(|k| (from + k as f64 * step).to_radians())
        .collect()
}

/// A rocker O-R (about O = 0, |OR| = sqrt(5)) driven by a linear actuator from the ground's
/// mount F = (5, -1) to R = (2, 1): the input is the actuator's extension.
pub fn actuated_rocker() -> Mechanism {
    centrode::kinematics::MechanismBuilder::new()
        .fixed("O", 0.0, 0.0)
        .fixed("F", 5.0, -1.0)
        .point("R", 2.0, 1.0)
        .body("ground", ["O", "F"])
        .body("rocker", ["O", "R"])
        .drive_distance("F", "R")
        .build()
        .expect("a mechanism of one degree of freedom")
}

/// The offset slider-crank of `problems/slider_crank.toml` (crank A-B 10, rod B-C sqrt(1594), the pin
/// C on the guide y = -5) driven by the slider's travel along the guide.
pub fn slide_driven_slider_crank() -> Mechanism {
    centrode::kinematics::MechanismBuilder::new()
        .fixed("A", 0.0, 0.0)
        .fixed("G1", -20.0, -5.0)
        .fixed("G2", 80.0, -5.0)
        .point("B", 0.0, 10.0)
        .point("C", 37.0, -5.0)
        .body("ground", ["A", "G1", "G2"])
        .body("crank", ["A", "B"])
        .body("rod", ["B", "C"])
        .slide("C", ["G1", "G2"])
        .drive_slide("C")
        .build()
        .expect("a mechanism of one degree of freedom")
}

/// The Whitworth of [`whitworth`] driven by its pin's travel along the turning lever (a travel
/// on a moving guide).
pub fn slide_driven_whitworth() -> Mechanism {
    centrode::kinematics::MechanismBuilder::new()
        .fixed("O4", 0.0, 0.0)
        .fixed("O2", 0.0, 10.0)
        .point("B", 0.0, 30.0)
        .point("S", 0.0, 50.0)
        .body("ground", ["O4", "O2"])
        .body("crank", ["O2", "B"])
        .body("lever", ["O4", "S"])
        .slide("B", ["O4", "S"])
        .drive_slide("B")
        .build()
        .expect("a mechanism of one degree of freedom")
}
