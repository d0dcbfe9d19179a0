//! A synthesis answer is the design saved: the written `best.toml` re-evaluates to the
//! reported objective (its timing included), the answer is feasible whenever a design the run
//! ended at is, and a run without a feasible design says so.

use std::path::{Path, PathBuf};

use centrode::optim::{is_feasible, Budget, Method, OptimizationProblem as _, Settings};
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

/// The text of shipped problem `name` with each `(from, to)` replaced (every `from` must be
/// in it, so that an edit cannot silently do nothing), and its path.
fn edited(name: &str, edits: &[(&str, &str)]) -> (PathBuf, String) {
    let path = problem_path(name);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{name} has no {from:?}");
        text = text.replace(from, to);
    }
    (path, text)
}

/// The synthesis problem of `text`, read as the file `path`.
fn synthesis_of(path: &Path, text: &str) -> SynthesisProblem {
    Problem::parse(path, text).unwrap().synthesis().unwrap()
}

/// The error that building the synthesis problem of `text` (read as `path`) gives.
fn synthesis_error(path: &Path, text: &str) -> String {
    Problem::parse(path, text)
        .unwrap()
        .synthesis()
        .unwrap_err()
        .to_string()
}

/// The knee four-bar with a pivot region and a transmission window: most penalized minima
/// lie outside the feasible set, and the best of them by F does not assemble everywhere.
fn constrained_knee() -> Problem {
    let (path, text) = edited(
        "knee_fourbar.toml",
        &[(
            "min_link_length = 10.0",
            "min_link_length = 10.0\npivot_region = { x = [-40, 40], y = [10, 60] }\n\
             transmission_angle_deg = [30, 150]",
        )],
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
    let (path, text) = edited(
        "knee_fourbar.toml",
        &[("min_link_length = 10.0", "min_link_length = 200.0")],
    );
    let sp = synthesis_of(&path, &text);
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
        "slider_crank.toml",
        "knee_slot.toml",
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
        // The same initial coordinates (a slide's pin as placed on its guide) and timing.
        let n_x = 2 * sp.mechanism().points.len();
        let (mut xa, mut xb) = (vec![0.0; n_x], vec![0.0; n_x]);
        again.initial_coordinates(&z, &mut xa);
        sp.initial_coordinates(&r.best_z, &mut xb);
        for (i, (a, b)) in xa.iter().zip(&xb).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                "{name}: coordinate {i} {a} against {b}"
            );
        }
        for (v, (a, b)) in again.variables().iter().zip(z.iter().zip(&r.best_z)) {
            if matches!(
                v.kind,
                centrode::synthesis::model::VariableKind::Coordinate(_)
            ) {
                continue;
            }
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
    let problem = Problem::load(&path).unwrap();
    let sp = problem.synthesis().unwrap();
    let (r, rep) = run(&sp, 2_000, 1);
    let text = written(&problem, &sp, &rep, &r.best_z);
    // Inputs that go backwards are an error naming the points.
    let p = Problem::parse(&path, &text).unwrap();
    let mut file = p.file.clone();
    let pts = points(&mut file);
    let last = pts[1].len() - 1;
    pts[1][last] = pts[0][last] - 1.0;
    let e = synthesis_error(&path, &toml::to_string(&file).unwrap());
    assert!(
        e.contains("points 1 and 2") && e.contains("max_input_step"),
        "{e}"
    );
    // An input on some points only is an error too.
    points(&mut file)[1].pop();
    let e = synthesis_error(&path, &toml::to_string(&file).unwrap());
    assert!(e.contains("for every point or for none"), "{e}");
}

#[test]
fn an_offset_outside_its_bounds_is_an_error() {
    let offset = |v: &str| {
        edited(
            "path_case3.toml",
            &[(
                "timing = \"offset\"",
                &format!("timing = \"offset\"\noffset = {v}"),
            )],
        )
    };
    let (path, text) = offset("400.0");
    let e = synthesis_error(&path, &text);
    assert!(
        e.contains("offset 400 lies outside offset_bounds [0, 360] (deg)"),
        "{e}"
    );
    let (path, text) = offset("40.0");
    let sp = synthesis_of(&path, &text);
    let z = sp.initial_design();
    let v = sp
        .variables()
        .iter()
        .position(|v| v.name == "target1.offset")
        .unwrap();
    assert!((z[v] - 40f64.to_radians()).abs() < 1e-15);
}

#[test]
fn the_output_joint_of_a_ternary_coupler_has_a_transmission_angle() {
    // Crank-rocker with a coupler point: C joins the ternary coupler B-C-P and the rocker.
    let m = crate::common::load("crank_rocker.toml");
    let idx = |n: &str| m.point_index(n).unwrap();
    let (b, c, d) = (idx("B"), idx("C"), idx("D"));
    let joints = m.transmission_joints();
    assert!(
        joints
            .iter()
            .any(|&(j, p, q)| j == c && ((p, q) == (b, d) || (p, q) == (d, b))),
        "{joints:?}"
    );
    // At the initial pose: the angle between C->B = (-35, -20) and C->D = (5, -30).
    let a = centrode::analyze(&m, &centrode::AnalysisRequest::degrees(0.0, 0.0, 1.0));
    let t = a.transmission(&m);
    let at_c = t.iter().find(|t| t.at.point() == c).unwrap();
    let expected = ((-35.0f64 * 5.0 + 20.0 * 30.0) / (1625f64.sqrt() * 925f64.sqrt())).acos();
    assert!((at_c.angle[0].unwrap() - expected).abs() < 1e-12);
}

#[test]
fn a_dyad_clearance_and_its_gradient_match_the_geometry_and_finite_differences() {
    use centrode::kinematics::DyadJoint;
    // RRR dyad: the distance of p from the line through a and b.
    let x = [0.0, 0.0, 4.0, 0.0, 1.0, 3.0, 2.5, -1.0];
    let rrr = DyadJoint {
        p: 2,
        a: 0,
        q: 2,
        b: 1,
    };
    assert!((rrr.clearance(&x).0 - 3.0).abs() < 1e-15);
    // Driven dyad: the height of (a, p, b') with b' = b - (q - p).
    let driven = DyadJoint {
        p: 2,
        a: 0,
        q: 3,
        b: 1,
    };
    for d in [rrr, driven] {
        let (h, g) = d.clearance(&x);
        let mut grad = [0.0; 8];
        for (pt, v) in g {
            grad[2 * pt] += v.x;
            grad[2 * pt + 1] += v.y;
        }
        for c in 0..8 {
            let e = 1e-6;
            let (mut xp, mut xm) = (x, x);
            xp[c] += e;
            xm[c] -= e;
            let fd = (d.clearance(&xp).0 - d.clearance(&xm).0) / (2.0 * e);
            assert!(
                (fd - grad[c]).abs() < 1e-8,
                "{d:?} x[{c}]: {} vs {fd} (h = {h})",
                grad[c]
            );
        }
    }
}

#[test]
fn a_design_that_jumps_a_gap_between_target_inputs_does_not_assemble_there() {
    // A knee four-bar found by a short run: its branch meets a limit near phi = -1.5 deg,
    // between the first two target inputs (0 and -5 deg), and continues beyond it on the
    // other assembly mode. Stepping from target to target the sweep jumped the gap; with the
    // samples of the motion between the targets it does not.
    let (path, base) = edited(
        "knee_fourbar.toml",
        &[
            (
                "A  = { x = 15.0, y = 20.0, fixed = true }",
                "A  = { x = 8.238162077871037, y = -7.901824842197511, fixed = true }",
            ),
            (
                "B  = { x = -15.0, y = 20.0, fixed = true }",
                "B  = { x = -59.65337916363549, y = 22.039360526824836, fixed = true }",
            ),
            (
                "P1 = { x = -10.0, y = -25.0 }",
                "P1 = { x = -8.383368565510747, y = -0.9383657667753671 }",
            ),
            (
                "P2 = { x = 12.0, y = -25.0 }",
                "P2 = { x = 0.8694752572523744, y = -4.731106366490157 }",
            ),
            ("bounds = [-60.0, 60.0]", "bounds = [-70.0, 70.0]"),
        ],
    );
    let unassembled = |text: &str| {
        let sp = synthesis_of(&path, text);
        let (_, points) = Evaluator::new(&sp).report(&sp.initial_design());
        points[0].iter().filter(|p| !p.assembled).count()
    };
    let targets_only = base.replace("tolerance = 1.0", "tolerance = 1.0\nmotion_step_deg = 0.0");
    assert_eq!(unassembled(&targets_only), 0);
    assert_eq!(unassembled(&base), 24);
    // An analysis at 1 degree agrees: the branch ends before -2 deg.
    let m = Problem::parse(&path, &base).unwrap().mechanism().unwrap();
    let a = centrode::analyze(&m, &centrode::AnalysisRequest::degrees(-5.0, 0.0, 1.0));
    assert_eq!(a.sweep.assembled, [false, false, false, false, true, true]);
}

#[test]
fn margins_are_in_their_constraints_units_and_the_report_warns_a_designer() {
    let problem = Problem::load(&problem_path("knee_fourbar.toml")).unwrap();
    let sp = problem.synthesis().unwrap();
    let (_, rep) = run(&sp, 75_000, 1);
    // The knee optimum has both short links at 10 mm and a 4.7 degree transmission angle.
    assert!(rep
        .warnings
        .iter()
        .any(|w| w.contains("transmission angle ranges from 4.7")));
    assert!(rep
        .warnings
        .iter()
        .any(|w| w.contains("links at min_link_length: A-B, P1-P2")));
    let c = rep
        .constraints
        .iter()
        .find(|c| c.name.starts_with("min_link_length A-B"))
        .unwrap();
    assert_eq!(c.unit, "mm");
    let sp = constrained_knee().synthesis().unwrap();
    let (_, rep) = run(&sp, 75_000, 1);
    let t = rep
        .constraints
        .iter()
        .find(|c| c.name.starts_with("transmission_angle lower"))
        .unwrap();
    assert_eq!(t.unit, "deg");
    // The margin is the angle's distance from the window's 30 degrees.
    let lo = rep.mechanism.transmission_angle_deg.unwrap()[0];
    let lowest = rep
        .constraints
        .iter()
        .filter(|c| c.name.starts_with("transmission_angle lower"))
        .map(|c| c.margin)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (lowest - (30.0 - lo)).abs() < 1e-6,
        "{lowest} vs {}",
        30.0 - lo
    );
    let v = rep.verdict.as_ref().unwrap();
    assert_eq!(v.coverage.minima, rep.basins.len());
}

#[test]
fn a_motion_step_that_asks_for_too_many_samples_is_an_error() {
    // Free timing whose steps may reach a full turn, sampled every 0.01 degrees: 36 000
    // samples per gap, 24 gaps.
    let (path, text) = edited(
        "knee_fourbar.toml",
        &[
            ("tolerance = 1.0", "tolerance = 1.0\nmotion_step_deg = 0.01"),
            (
                "timing = \"prescribed\"",
                "timing = \"free\"\nmax_input_step = 360.0",
            ),
        ],
    );
    let e = synthesis_error(&path, &text);
    assert!(
        e.contains("[synthesis].motion_step_deg") && e.contains("more than 100000 samples"),
        "{e}"
    );
}

/// A non-Grashof four-bar on A (0, 0) and D (4, 0): crank A-B 3 at 30 deg, coupler B-C 2,
/// rocker D-C 2.5, the crank driven. The crank's limits, where B, C and D are collinear
/// (extended), are theta = +-acos((9 + 16 - 4.5^2) / 24): phi = +-theta - 30 deg from the
/// initial pose.
fn limited_fourbar(target: &str) -> String {
    let b = (
        3.0 * 30f64.to_radians().cos(),
        3.0 * 30f64.to_radians().sin(),
    );
    let (d, l_bc, l_dc) = ((4.0f64, 0.0f64), 2.0f64, 2.5f64);
    // C on circle(B, 2) and circle(D, 2.5), on the side of the ground opposite the origin.
    let (dx, dy) = (d.0 - b.0, d.1 - b.1);
    let dist = dx.hypot(dy);
    let along = (l_bc * l_bc - l_dc * l_dc + dist * dist) / (2.0 * dist);
    let h = (l_bc * l_bc - along * along).sqrt();
    let c = (
        b.0 + along * dx / dist - h * dy / dist,
        b.1 + along * dy / dist + h * dx / dist,
    );
    format!(
        "units = \"mm\"\n[points]\nA = {{ x = 0.0, y = 0.0, fixed = true }}\n\
         D = {{ x = 4.0, y = 0.0, fixed = true }}\nB = {{ x = {:?}, y = {:?} }}\n\
         C = {{ x = {:?}, y = {:?} }}\n[bodies]\nground = [\"A\", \"D\"]\n\
         crank = [\"A\", \"B\"]\ncoupler = [\"B\", \"C\"]\nrocker = [\"D\", \"C\"]\n\
         [driver]\nbody = \"crank\"\nrelative_to = \"ground\"\n[synthesis]\n\
         free = [\"B\"]\nbounds = [-10.0, 10.0]\n{target}",
        b.0, b.1, c.0, c.1
    )
}

/// The crank's limit of [`limited_fourbar`], degrees.
fn crank_limit_deg() -> f64 {
    ((9.0 + 16.0 - 4.5f64 * 4.5) / 24.0).acos().to_degrees()
}

#[test]
fn the_branch_of_the_initial_pose_ends_at_the_dead_centres_and_a_crank_turns_fully() {
    let text = limited_fourbar(
        "[[synthesis.target]]\nkind = \"path\"\npoint = \"C\"\n\
         points = [[3.0, 2.0, 0.0], [3.0, 2.0, 10.0]]\ntiming = \"prescribed\"\n",
    );
    let design = Problem::parse(Path::new("limited.toml"), &text)
        .unwrap()
        .mechanism()
        .unwrap();
    let b = centrode::analysis::branch_of(&design).unwrap();
    assert!(!b.full_turn);
    let limit = crank_limit_deg();
    for (found, exact) in [(b.to_deg, limit - 30.0), (b.from_deg, -limit - 30.0)] {
        // Found to the last assembled hundredth of a degree before the limit.
        assert!(
            (found - exact).abs() <= 0.011 && found.abs() <= exact.abs(),
            "{found} vs {exact}"
        );
    }
    let crank = Problem::load(&problem_path("crank_rocker.toml")).unwrap();
    let b = centrode::analysis::branch_of(&crank.mechanism().unwrap()).unwrap();
    assert!(b.full_turn, "{b:?}");
}

#[test]
fn the_report_names_the_linkage_defects_of_a_design() {
    // Without optimization (one evaluation), the report judges the file's own design.
    let report_of = |points: &str| {
        let text = limited_fourbar(&format!(
            "[[synthesis.target]]\nkind = \"path\"\npoint = \"C\"\npoints = {points}\n\
             timing = \"prescribed\"\n"
        ));
        let sp = synthesis_of(Path::new("limited.toml"), &text);
        run(&sp, 1, 1).1
    };
    let limit = crank_limit_deg() - 30.0;
    // On the branch, in order, far from its ends: no defect, no warning about a branch end.
    let rep = report_of("[[3.0, 2.0, -40.0], [3.0, 2.0, 0.0], [3.0, 2.0, 30.0]]");
    assert!(rep.defects.is_empty(), "{:?}", rep.defects);
    assert!(
        !rep.warnings.iter().any(|w| w.contains("branch ends")),
        "{:?}",
        rep.warnings
    );
    let b = rep.mechanism.branch.unwrap();
    assert!((b.to_deg - limit).abs() <= 0.011);
    // A point beyond the dead centre, and a motion that must reverse.
    let rep = report_of("[[3.0, 2.0, 0.0], [3.0, 2.0, 30.0], [3.0, 2.0, 10.0], [3.0, 2.0, 60.0]]");
    assert_eq!(rep.defects.len(), 2, "{:?}", rep.defects);
    assert!(
        rep.defects[0].starts_with("branch: target")
            && rep.defects[0].contains("point 4 at 60 deg off the branch"),
        "{:?}",
        rep.defects
    );
    assert!(rep.defects[1].starts_with("order: "), "{:?}", rep.defects);
    let lines = summary_lines(&rep);
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("LINKAGE DEFECTS: branch")),
        "{lines:#?}"
    );
    // A target 3 deg before the dead centre: warned.
    let near = format!("[[3.0, 2.0, 0.0], [3.0, 2.0, {:.3}]]", limit - 3.0);
    let rep = report_of(&near);
    assert!(rep.defects.is_empty(), "{:?}", rep.defects);
    assert!(
        rep.warnings
            .iter()
            .any(|w| w.starts_with("the branch ends (a dead centre) at")),
        "{:?}",
        rep.warnings
    );
}

/// Checks each reported angle of the first target of `file` at the file's design against
/// `angle` of the pose an analysis gives at the point's input (and the pose at the initial
/// coordinates), and its error against the target; returns how many were compared.
fn reported_angles_match_an_analysis(
    file: &str,
    angle: impl Fn(&centrode::Mechanism, &[f64], &[f64]) -> f64,
) -> usize {
    let problem = Problem::load(&problem_path(file)).unwrap();
    let sp = problem.synthesis().unwrap();
    let (_, points) = Evaluator::new(&sp).report(&sp.initial_design());
    let m = problem.mechanism().unwrap();
    let x0 = m.initial_coordinates();
    // An angle in [-pi, pi).
    let wrap = |a: f64| {
        (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    let mut compared = 0;
    for p in &points[0] {
        if !p.assembled {
            assert_eq!(p.achieved_angle, None);
            continue;
        }
        let a = centrode::analyze(
            &m,
            &centrode::AnalysisRequest {
                phi: vec![p.phi],
                ..Default::default()
            },
        );
        let want = angle(&m, a.sweep.pose(0), &x0);
        let got = p.achieved_angle.expect("the target's angle");
        assert!(
            wrap(got - want).abs() <= 1e-9,
            "{file}: {got} against {want}"
        );
        let err = p.angle_error.unwrap();
        let e = wrap(got - p.target_angle.unwrap());
        assert!((err - e).abs() <= 1e-12, "{file}: {err} against {e}");
        compared += 1;
    }
    compared
}

/// The direction of the segment from point `a` to point `b` at pose x.
fn direction(m: &centrode::Mechanism, x: &[f64], a: &str, b: &str) -> f64 {
    let (a, b) = (m.point_index(a).unwrap(), m.point_index(b).unwrap());
    (x[2 * b + 1] - x[2 * a + 1]).atan2(x[2 * b] - x[2 * a])
}

#[test]
fn a_pose_target_reports_the_coupler_angle_an_analysis_gives() {
    // The six poses of the motion generator at the file's design: each achieved angle is the
    // direction of B -> C in an analysis at the point's input, its error that less the target.
    let compared = reported_angles_match_an_analysis("motion_fourbar.toml", |m, x, _| {
        direction(m, x, "B", "C")
    });
    assert!(compared >= 5, "{compared} poses compared");
}

#[test]
fn an_angle_target_reports_the_rocker_s_rotation_an_analysis_gives() {
    // The function generator's seven points at the file's design: each achieved angle is the
    // rotation of D -> C from its direction at the initial pose, in an analysis at the
    // point's input, its error that less the target.
    let compared = reported_angles_match_an_analysis("function_fourbar.toml", |m, x, x0| {
        direction(m, x, "D", "C") - direction(m, x0, "D", "C")
    });
    assert!(compared >= 6, "{compared} points compared");
}
