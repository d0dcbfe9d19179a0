//! `SynthesisProblem::builder`: a problem built in code is the problem its file describes, and
//! a wrong entry is named in the builder's own terms.

use centrode::error::{SynthesisError, SynthesisPart};
use centrode::kinematics::{Mechanism, MechanismBuilder};
use centrode::problem::Problem;
use centrode::synthesis::builder::{TargetRequest, Timing};
use centrode::synthesis::SynthesisProblem;

fn problem(name: &str) -> Problem {
    Problem::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("problems")
            .join(name),
    )
    .unwrap()
}

/// The four-bar of `problems/motion_fourbar.toml`.
fn motion_fourbar() -> Mechanism {
    MechanismBuilder::new()
        .fixed("A", 0.0, 0.0)
        .fixed("D", 42.0, 2.0)
        .point("B", 1.0, 11.0)
        .point("C", 33.0, 31.0)
        .point("P", 22.0, 33.0)
        .body("ground", ["A", "D"])
        .body("crank", ["A", "B"])
        .body("coupler", ["B", "C", "P"])
        .body("rocker", ["D", "C"])
        .drive_relative("crank", "ground")
        .build()
        .unwrap()
}

const POSES: [[f64; 3]; 6] = [
    [20.0, 35.0, 29.7448812969],
    [13.2668245470, 32.9016561008, 30.4412080259],
    [7.5146765860, 28.6350834039, 35.5628877798],
    [4.4572585832, 24.2049800999, 44.2173008387],
    [4.5842274490, 21.6019305173, 53.9262096141],
    [8.0371812896, 22.2840380610, 60.1131419425],
];

fn free_timing(max_step: f64) -> Timing {
    Timing::Free {
        inputs: None,
        first_bounds: None,
        max_step: Some(max_step),
        descending: false,
    }
}

/// The whole problem, compared by its debug text (every f64 printed to round-trip): the
/// variables with their bounds and kinds, the targets with their inputs, the constraints.
fn same(a: &SynthesisProblem, b: &SynthesisProblem) {
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}

#[test]
fn motion_generation_in_code_is_the_problem_of_its_file() {
    let file = problem("motion_fourbar.toml").synthesis().unwrap();
    let code = SynthesisProblem::builder(motion_fourbar())
        .title("Four-bar motion generation through six poses")
        .length_unit("mm")
        .free(["D", "B", "C", "P"])
        .bounds(-100.0, 100.0)
        .min_link_length(2.0)
        .target(TargetRequest::pose("P", ["B", "C"], POSES, free_timing(60.0)).angle_length(10.0))
        .build()
        .unwrap();
    same(&code, &file);
    // Something different is told apart.
    let other = SynthesisProblem::builder(motion_fourbar())
        .title("Four-bar motion generation through six poses")
        .length_unit("mm")
        .free(["D", "B", "C", "P"])
        .bounds(-100.0, 100.0)
        .min_link_length(2.0)
        .target(TargetRequest::pose("P", ["B", "C"], POSES, free_timing(60.0)).angle_length(9.0))
        .build()
        .unwrap();
    assert_ne!(format!("{other:?}"), format!("{file:?}"));
}

#[test]
fn a_knee_centrode_in_code_is_the_problem_of_its_file() {
    let p = problem("knee_fourbar.toml");
    let file = p.synthesis().unwrap();
    let text = std::fs::read_to_string(p.dir().join("data/knee_centrode_walker1988.csv")).unwrap();
    let (mut points, mut inputs) = (Vec::new(), Vec::new());
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = line.split(',').map(|s| s.trim().parse().unwrap()).collect();
        points.push([v[1], v[2]]);
        // phi = input_scale * input + input_offset = -flexion, as the file gives it.
        #[allow(clippy::neg_multiply)]
        inputs.push(-1.0 * v[0] + 0.0);
    }
    let code = SynthesisProblem::builder(p.mechanism().unwrap())
        .title(p.file.title.clone())
        .length_unit("mm")
        .free(["A", "B", "P1", "P2"])
        .bounds(-60.0, 60.0)
        .min_link_length(10.0)
        .penalty_weight(1.0)
        .far_distance(100.0)
        .tolerance(1.0)
        .target(TargetRequest::centre(
            "shank",
            "thigh",
            points,
            Timing::Prescribed(inputs),
        ))
        .build()
        .unwrap();
    same(&code, &file);
}

fn error(b: centrode::synthesis::SynthesisBuilder) -> SynthesisError {
    b.build().unwrap_err()
}

#[test]
fn builder_errors_name_the_entry_in_the_builders_terms() {
    let base = || {
        SynthesisProblem::builder(motion_fourbar())
            .free(["B", "C"])
            .bounds(-100.0, 100.0)
    };
    let pose = |timing| TargetRequest::pose("P", ["B", "C"], POSES, timing);
    let e = error(base().free(["Q"]).target(pose(free_timing(60.0))));
    assert_eq!(e.part, SynthesisPart::Free(2));
    assert!(e.message.contains("\"Q\" is not a point"), "{e}");
    let e = error(base());
    assert_eq!(e.part, SynthesisPart::Targets);
    let e = error(base().target(TargetRequest::centre(
        "coupler",
        "grund",
        [[0.0, 0.0]],
        free_timing(30.0),
    )));
    assert_eq!(e.part, SynthesisPart::Target(0));
    assert!(
        e.message
            .contains("unknown body \"grund\"; did you mean \"ground\"?"),
        "{e}"
    );
    let e = error(
        base()
            .target(pose(free_timing(60.0)))
            .target(TargetRequest::path("P", [[1.0, 2.0]], free_timing(30.0)).in_frame("crank")),
    );
    assert_eq!(e.part, SynthesisPart::Target(1));
    assert!(
        e.message
            .contains("`frame` does not apply to a path target"),
        "{e}"
    );
    let e = error(base().target(pose(Timing::Prescribed(vec![0.0, 10.0]))));
    assert_eq!(e.part, SynthesisPart::Target(0));
    assert!(e.message.contains("2 inputs for 6 points"), "{e}");
    let e = error(
        base()
            .target(pose(free_timing(60.0)))
            .bounds_for("C.x", 40.0, 50.0),
    );
    assert_eq!(e.part, SynthesisPart::Point("C".into()));
    assert!(
        e.message
            .contains("initial C.x = 33 lies outside its bounds [40, 50]"),
        "{e}"
    );
    let e = error(
        base()
            .target(pose(free_timing(60.0)))
            .min_link_length(5.0)
            .max_link_length(4.0),
    );
    assert_eq!(e.part, SynthesisPart::Setting("max_link_length"));
    let e = error(
        SynthesisProblem::builder(motion_fourbar())
            .free(["B"])
            .target(pose(free_timing(60.0))),
    );
    assert_eq!(e.part, SynthesisPart::Bounds);
    // The file's translation names the same entry in the file's terms.
    assert_eq!(
        e.to_string(),
        "bounds: give the bounds of the free coordinates"
    );
}

#[test]
fn target_points_are_bounded_per_target_and_in_all() {
    use centrode::synthesis::builder::{MAX_TARGET_POINTS, MAX_TOTAL_TARGET_POINTS};
    let path = |n: usize| {
        let points: Vec<[f64; 2]> = (0..n).map(|i| [20.0, 30.0 + 1e-3 * i as f64]).collect();
        let inputs: Vec<f64> = (0..n).map(|i| 1e-3 * i as f64).collect();
        TargetRequest::path("P", points, Timing::Prescribed(inputs))
    };
    let base = || {
        SynthesisProblem::builder(motion_fourbar())
            .free(["B", "C"])
            .bounds(-100.0, 100.0)
    };
    let e = error(base().target(path(MAX_TARGET_POINTS + 1)));
    assert_eq!(e.part, SynthesisPart::Target(0));
    assert!(
        e.message
            .contains("10001 points; a target may have at most 10000"),
        "{e}"
    );
    let at_limit = (0..MAX_TOTAL_TARGET_POINTS / MAX_TARGET_POINTS)
        .fold(base(), |b, _| b.target(path(MAX_TARGET_POINTS)));
    assert!(
        at_limit.build().is_ok(),
        "100 000 points in all are allowed"
    );
    let over = (0..=MAX_TOTAL_TARGET_POINTS / MAX_TARGET_POINTS)
        .fold(base(), |b, _| b.target(path(MAX_TARGET_POINTS)));
    let e = error(over);
    assert_eq!(e.part, SynthesisPart::Targets);
    assert!(
        e.message
            .contains("110000 target points in all; at most 100000 are allowed"),
        "{e}"
    );
}
