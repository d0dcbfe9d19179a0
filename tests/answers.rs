//! A synthesis answer is the design saved: the written `best.toml` re-evaluates to the
//! reported objective (its timing included), the answer is feasible whenever a design the run
//! ended at is, and a run without a feasible design says so.

use std::path::Path;

use centrode::optim::{is_feasible, Budget, Method, Problem as _, Settings};
use centrode::problem::{round_trip, Problem};
use centrode::synthesis::report::{report, summary_lines};
use centrode::synthesis::{synthesize, Evaluator, SynthOptions, SynthReport, SynthesisProblem};

use crate::common::problem_path;

/// `auto` on 2 threads within `evaluations`, and its report.
fn run(
    sp: &SynthesisProblem,
    evaluations: u64,
    seed: u64,
) -> (centrode::optim::OptimResult, SynthReport) {
    let opts = SynthOptions {
        method: Method::Auto,
        settings: Settings {
            seed,
            ..Settings::default()
        },
        threads: 2,
        budget: Budget::evaluations(evaluations),
    };
    let r = synthesize(sp, &opts, None).unwrap();
    let rep = report("test", sp, &r, &opts);
    (r, rep)
}

/// The knee four-bar with a pivot region and a transmission window: most penalized minima
/// lie outside the feasible set, and the best of them by F does not assemble everywhere.
fn constrained_knee() -> Problem {
    let path = problem_path("knee_fourbar.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "min_link_length = 10.0",
        "min_link_length = 10.0\npivot_region = { x = [-40, 40], y = [10, 60] }\n\
         transmission_angle_deg = [30, 150]",
    );
    Problem::parse(&path, &text).unwrap()
}

#[test]
fn the_answer_is_feasible_where_a_feasible_design_was_reached() {
    let sp = constrained_knee().synthesis().unwrap();
    for seed in [1, 2] {
        let (r, rep) = run(&sp, 75_000, seed);
        assert!(r.feasible, "seed {seed}: F = {:e}", r.best_f);
        assert!(rep.feasible && rep.assembled_at_every_target, "seed {seed}");
        assert!(rep.constraints.iter().all(|c| !c.violated));
        let mut ev = sp.evaluator();
        assert!(is_feasible(&mut ev, &r.best_z));
        // The feasible optimum is 513.58 (SQP alone over 10 s finds the same); the best
        // design by F is infeasible at 385.35 and does not assemble at 22 of 30 inputs.
        assert!(
            (rep.objective - 513.579).abs() < 0.01,
            "seed {seed}: {}",
            rep.objective
        );
        assert!(rep.rms_error.unwrap() < 4.6);
    }
}

#[test]
fn a_run_without_a_feasible_design_says_so() {
    // Links of at least 200 mm between points within +-60 mm of the origin (170 mm apart at
    // most): no knee four-bar of these bounds is feasible.
    let path = problem_path("knee_fourbar.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("min_link_length = 10.0", "min_link_length = 200.0");
    let sp = Problem::parse(&path, &text).unwrap().synthesis().unwrap();
    let (r, rep) = run(&sp, 5_000, 1);
    assert!(!r.feasible);
    assert!(!rep.feasible);
    let lines = summary_lines(&rep);
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("NO FEASIBLE DESIGN FOUND")),
        "{lines:#?}"
    );
    assert!(lines.iter().any(|l| l.starts_with("CONSTRAINTS VIOLATED")));
}

/// The inline points of the first target of `f`.
fn points(f: &mut centrode::problem::ProblemFile) -> &mut Vec<Vec<f64>> {
    f.synthesis.as_mut().unwrap().target[0]
        .points
        .as_mut()
        .unwrap()
}

/// The problem's file with design `z` written as best.toml, read back.
fn written(problem: &Problem, sp: &SynthesisProblem, rep: &SynthReport, z: &[f64]) -> String {
    problem.with_design(sp, z, rep).unwrap()
}

#[test]
fn every_shipped_answer_reloads_to_its_reported_objective_and_branch() {
    for name in [
        "knee_fourbar.toml",
        "path_case2.toml",
        "path_case3.toml",
        "motion_fourbar.toml",
        "function_fourbar.toml",
    ] {
        let problem = Problem::load(&problem_path(name)).unwrap();
        let sp = problem.synthesis().unwrap();
        let (r, rep) = run(&sp, 75_000, 1);
        let text = written(&problem, &sp, &rep, &r.best_z);
        let rt = round_trip(&problem_path(name), &text, &rep).unwrap();
        assert!(
            rt.objective_agrees,
            "{name}: reloaded {:e}, reported {:e}",
            rt.objective, rt.reported
        );
        assert_eq!(rt.branch_mismatch, None, "{name}");
        // The file's own design is the optimized one, timing included.
        let again = Problem::parse(&problem_path(name), &text)
            .unwrap()
            .synthesis()
            .unwrap();
        let z = again.initial_design();
        assert_eq!(z.len(), r.best_z.len());
        for (v, (a, b)) in again.variables.iter().zip(z.iter().zip(&r.best_z)) {
            assert!(
                (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                "{name}: {} {a} against {b}",
                v.name
            );
        }
    }
}

#[test]
fn random_designs_with_every_timing_reload_to_their_objective() {
    // Free timing (motion), offset with a step (path case 3), prescribed (knee): random
    // designs around the file's, through best.toml and back.
    for name in [
        "motion_fourbar.toml",
        "path_case3.toml",
        "knee_fourbar.toml",
    ] {
        let problem = Problem::load(&problem_path(name)).unwrap();
        let sp = problem.synthesis().unwrap();
        let (r, rep0) = run(&sp, 1, 1);
        assert_eq!(r.evaluations, 1);
        for (i, z) in sp.perturbed_designs(8, 0.05, 7).into_iter().enumerate() {
            let mut rep = rep0.clone();
            rep.objective = Evaluator::new(&sp).objective(&z);
            let text = written(&problem, &sp, &rep, &z);
            let rt = round_trip(Path::new(&problem_path(name)), &text, &rep).unwrap();
            assert!(
                rt.objective_agrees,
                "{name} design {i}: reloaded {:e}, reported {:e}",
                rt.objective, rt.reported
            );
        }
    }
}

#[test]
fn a_file_whose_design_is_not_the_reported_one_is_caught() {
    let name = "path_case2.toml";
    let problem = Problem::load(&problem_path(name)).unwrap();
    let sp = problem.synthesis().unwrap();
    let (r, mut rep) = run(&sp, 3_000, 1);
    let text = written(&problem, &sp, &rep, &r.best_z);
    rep.objective *= 1.0 + 1e-6;
    let rt = round_trip(&problem_path(name), &text, &rep).unwrap();
    assert!(!rt.objective_agrees);
}

#[test]
fn free_timing_inputs_in_a_file_are_the_start_design() {
    let path = problem_path("motion_fourbar.toml");
    let base = std::fs::read_to_string(&path).unwrap();
    let sp = Problem::parse(&path, &base).unwrap().synthesis().unwrap();
    let problem = Problem::parse(&path, &base).unwrap();
    let (r, rep) = run(&sp, 2_000, 1);
    let text = written(&problem, &sp, &rep, &r.best_z);
    // Inputs that go backwards are an error naming the points.
    let p = Problem::parse(&path, &text).unwrap();
    let mut file = p.file.clone();
    let pts = points(&mut file);
    let last = pts[1].len() - 1;
    pts[1][last] = pts[0][last] - 1.0;
    let bad = toml::to_string(&file).unwrap();
    let e = Problem::parse(&path, &bad)
        .unwrap()
        .synthesis()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("points 1 and 2") && e.contains("max_input_step"),
        "{e}"
    );
    // An input on some points only is an error too.
    points(&mut file)[1].pop();
    let bad = toml::to_string(&file).unwrap();
    let e = Problem::parse(&path, &bad)
        .unwrap()
        .synthesis()
        .unwrap_err()
        .to_string();
    assert!(e.contains("for every point or for none"), "{e}");
}

#[test]
fn an_offset_outside_its_bounds_is_an_error() {
    let path = problem_path("path_case3.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("timing = \"offset\"", "timing = \"offset\"\noffset = 400.0");
    let e = Problem::parse(&path, &text)
        .unwrap()
        .synthesis()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("offset 400 lies outside offset_bounds [0, 360] (deg)"),
        "{e}"
    );
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("timing = \"offset\"", "timing = \"offset\"\noffset = 40.0");
    let sp = Problem::parse(&path, &text).unwrap().synthesis().unwrap();
    let z = sp.initial_design();
    let v = sp
        .variables
        .iter()
        .position(|v| v.name == "target1.offset")
        .unwrap();
    assert!((z[v] - 40f64.to_radians()).abs() < 1e-15);
}
