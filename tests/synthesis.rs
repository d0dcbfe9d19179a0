//! Synthesis: the objective against a hand computation, thread-independence of batches and
//! optimizers, bad synthesis input, and the `synth` command end to end.

use std::process::Command;

use centrode::numeric::planar::{rotate, Vec2};
use centrode::optim::{self, Budget, Method, Settings};
use centrode::problem::Problem;
use centrode::synthesis::report::report;
use centrode::synthesis::{
    objectives, synthesize, with_threads, Evaluator, SynthOptions, SynthesisProblem,
};

use crate::common::{problem_path, synthesis, Rng};

const PAPER_FOURBAR_SYNTH: &str = r#"
title = "paper four-bar with targets"
[points]
A  = { x = 0.0, y = 0.0, fixed = true }
B  = { x = 3.0, y = 0.0, fixed = true }
P1 = { x = 0.0, y = 2.5 }
P2 = { x = 2.0, y = 2.5 }
[bodies]
link1 = ["A", "B"]
link2 = ["A", "P1"]
link3 = ["P1", "P2"]
link4 = ["B", "P2"]
[driver]
segment = ["P1", "P2"]
[synthesis]
free = ["P1"]
bounds = [-10.0, 10.0]
far_distance = 50.0
[[synthesis.target]]
kind = "icr"
body = "link3"
relative_to = "link1"
points = [[1.0, 5.0, 0.0], [2.0, 4.0, 30.0], [0.0, 6.0, -45.0]]
timing = "prescribed"
[[synthesis.target]]
kind = "path"
point = "P2"
weight = 2.0
points = [[2.0, 2.5, 10.0]]
timing = "prescribed"
"#;

fn parse(text: &str) -> SynthesisProblem {
    let p = Problem::parse(&problem_path("inline.toml"), text).unwrap();
    p.synthesis().unwrap()
}

#[test]
fn objective_of_the_paper_fourbar_equals_a_hand_computation() {
    let sp = parse(PAPER_FOURBAR_SYNTH);
    let mut ev = Evaluator::new(&sp);
    let f = ev.objective(&sp.initial_design());
    // By hand: P1 on circle (A, 2.5) and on circle (B - R(phi) d0, |P2 - B|), on the initial
    // branch; the centre is where lines A-P1 and B-P2 meet.
    let (a, b, d0) = (
        Vec2::new(0.0, 0.0),
        Vec2::new(3.0, 0.0),
        Vec2::new(2.0, 0.0),
    );
    let (r1, r2) = (2.5, (Vec2::new(2.0, 2.5) - b).norm());
    let pose = |phi_deg: f64| {
        let phi = phi_deg.to_radians();
        let c = b - rotate(phi, d0);
        let d = (c - a).norm();
        let along = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d);
        let h = (r1 * r1 - along * along).sqrt();
        let u = (c - a) / d;
        let n = Vec2::new(-u.y, u.x);
        // The initial pose has P1 = (0, 2.5), to the left of A -> C: the +n solution.
        let p1 = a + along * u + h * n;
        (p1, p1 + rotate(phi, d0))
    };
    let meet = |p: Vec2, q: Vec2, r: Vec2, s: Vec2| {
        let (d1, d2) = (q - p, s - r);
        let t = ((r - p).x * d2.y - (r - p).y * d2.x) / (d1.x * d2.y - d1.y * d2.x);
        p + t * d1
    };
    let r = 50.0f64;
    let mut expected = 0.0;
    for (tx, ty, phi) in [(1.0, 5.0, 0.0), (2.0, 4.0, 30.0), (0.0, 6.0, -45.0)] {
        let (p1, p2) = pose(phi);
        let c = meet(a, p1, b, p2);
        let e2 = (c - Vec2::new(tx, ty)).norm_squared();
        expected += r * r * e2 / (r * r + e2);
    }
    let (_, p2) = pose(10.0);
    expected += 2.0 * (p2 - Vec2::new(2.0, 2.5)).norm_squared();
    assert!(
        (f - expected).abs() < 1e-9 * expected,
        "objective {f} vs hand computation {expected}"
    );
}

#[test]
fn an_undefined_centre_costs_the_far_distance_squared_in_the_objective_and_its_residuals() {
    // A parallelogram flat at its start: A, P1, B and P2 on one line, so the lines A-P1 and
    // B-P2 of Aronhold-Kennedy coincide and the coupler's centre is undefined at input 0,
    // where the target asks for it. Its term is then the far distance squared, times the
    // target's weight, in the objective and (a second implementation) its residuals.
    let text = crate::common::fourbar_ad((2.0, 0.0), (6.0, 0.0), ["A", "B"], "[0.0]")
        + r#"
[synthesis]
free = ["C"]
bounds = [-10.0, 10.0]
far_distance = 7.0
[[synthesis.target]]
kind = "icr"
body = "coupler"
relative_to = "ground"
weight = 3.0
points = [[1.0, 1.0, 0.0]]
timing = "prescribed"
"#;
    use centrode::optim::Penalty;
    let sp = parse(&text);
    let mut ev = Evaluator::new(&sp);
    let z = sp.initial_design();
    let f = ev.objective(&z);
    let mut r = vec![0.0; ev.n_penalized_residuals()];
    let fr = ev.penalized_residuals(&z, &mut r, None);
    // The target's one residual first, then the constraints' (the flat pose breaks one).
    assert_eq!(r[0], 3f64.sqrt() * 7.0, "residuals {r:?}");
    let rest: f64 = r[1..].iter().map(|v| v * v).sum();
    assert!(
        (f - fr).abs() <= 1e-12 * f && (f - 3.0 * 49.0 - rest).abs() <= 1e-12 * f,
        "objective {f} vs |r|^2 {fr} of {r:?}"
    );
}

#[test]
fn batch_results_are_identical_for_one_and_two_threads() {
    let sp = synthesis("knee_sixbar.toml");
    let (lo, hi) = sp.bounds();
    let mut rng = Rng::new(42);
    let designs: Vec<Vec<f64>> = (0..48)
        .map(|k| {
            let z0 = sp.initial_design();
            (0..sp.n())
                .map(|i| {
                    if k % 2 == 0 {
                        rng.uniform(lo[i], hi[i])
                    } else {
                        z0[i] + rng.uniform(-1.0, 1.0)
                    }
                })
                .collect()
        })
        .collect();
    let one = with_threads(1, || objectives(&sp, &designs));
    let two = with_threads(2, || objectives(&sp, &designs));
    assert!(one
        .iter()
        .zip(&two)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    assert!(one.iter().all(|f| f.is_finite()));
}

#[test]
fn workers_kept_across_batches_give_every_candidate_its_fresh_value_in_order() {
    let sp = synthesis("knee_fourbar.toml");
    let (lo, hi) = sp.bounds();
    let mut rng = Rng::new(7);
    let designs: Vec<Vec<f64>> = (0..101)
        .map(|_| (0..sp.n()).map(|i| rng.uniform(lo[i], hi[i])).collect())
        .collect();
    // One fresh evaluator per candidate: the reference.
    let fresh: Vec<u64> = designs
        .iter()
        .map(|z| Evaluator::new(&sp).objective(z).to_bits())
        .collect();
    for threads in [1, 2, 3] {
        with_threads(threads, || {
            let workers = optim::Workers::new(&sp);
            assert!(workers.values(&[]).is_empty());
            // Batches of several sizes, in another order, then all of them, on the same workers.
            for (start, end) in [(0, 1), (60, 101), (3, 40), (0, 101)] {
                let got: Vec<u64> = workers
                    .values(&designs[start..end])
                    .iter()
                    .map(|f| f.expect("a batch without a budget evaluates all").to_bits())
                    .collect();
                assert_eq!(got, fresh[start..end], "{threads} threads, {start}..{end}");
            }
            // Inside a parallel job of the same pool (as multi-start runs its optimizers).
            use rayon::prelude::*;
            let nested: Vec<Vec<Option<f64>>> = (0..2)
                .into_par_iter()
                .map(|_| workers.values(&designs))
                .collect();
            for got in nested {
                let bits: Vec<u64> = got.iter().map(|f| f.map_or(0, f64::to_bits)).collect();
                assert_eq!(bits, fresh, "{threads} threads, nested");
            }
        });
    }
}

#[test]
fn optimizers_give_the_same_result_for_any_thread_count() {
    let sp = synthesis("knee_fourbar.toml");
    for method in [
        Method::parse("lbfgs").unwrap(),
        Method::parse("de").unwrap(),
        Method::parse("de+lbfgs").unwrap(),
    ] {
        let mut settings = Settings {
            seed: 9,
            ..Settings::default()
        };
        settings.multistart.starts = 6;
        let run = |threads| {
            with_threads(threads, || {
                optim::run(method, &sp, &settings, &Budget::evaluations(900), None)
            })
            .unwrap()
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a.best_f.to_bits(), b.best_f.to_bits(), "{}", method.name());
        assert_eq!(a.best_z, b.best_z);
        assert_eq!(a.evaluations, b.evaluations);
        assert!(
            a.evaluations <= 900,
            "{} respects its budget",
            method.name()
        );
        let (lo, hi) = sp.bounds();
        assert!(a
            .best_z
            .iter()
            .zip(lo.iter().zip(&hi))
            .all(|(z, (l, h))| z >= l && z <= h));
    }
}

fn synth_fails(text: &str, csv: Option<&str>, expect: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, text).unwrap();
    if let Some(c) = csv {
        std::fs::write(dir.path().join("t.csv"), c).unwrap();
    }
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args([
            "synth",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--budget",
            "10",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "must fail: {expect:?}");
    assert!(!out.exists(), "nothing written");
    assert!(err.contains("bad.toml"), "{err}");
    for e in expect {
        assert!(err.contains(e), "expected {e:?} in {err}");
    }
}

#[test]
fn bad_synthesis_input_is_reported_with_its_entry() {
    let good = PAPER_FOURBAR_SYNTH;
    synth_fails(
        &good.replace("free = [\"P1\"]", "free = [\"Q\"]"),
        None,
        &["[synthesis].free[1]", "\"Q\""],
    );
    synth_fails(
        &format!("{good}\n[synthesis.optimizer.cmaes]\nsigma0 = -1.0\n"),
        None,
        &["[synthesis.optimizer.cmaes].sigma0", "positive", "-1"],
    );
    synth_fails(
        &good.replace("bounds = [-10.0, 10.0]", "bounds = [10.0, -10.0]"),
        None,
        &["[synthesis].bounds", "inverted"],
    );
    synth_fails(
        &good.replace("bounds = [-10.0, 10.0]", "bounds = [-10.0, nan]"),
        None,
        &["[synthesis].bounds", "finite"],
    );
    synth_fails(
        &good.replace("bounds = [-10.0, 10.0]", "bounds = [1.0, 10.0]"),
        None,
        &["[points].P1", "outside its bounds"],
    );
    synth_fails(
        &good.replace("relative_to = \"link1\"", "relative_to = \"frame\""),
        None,
        &["[[synthesis.target]] 1", "unknown body \"frame\""],
    );
    synth_fails(
        &good.replace("point = \"P2\"", "point = \"P7\""),
        None,
        &["[[synthesis.target]] 2", "unknown point \"P7\""],
    );
    synth_fails(
        &good.replace("weight = 2.0", "weight = -2.0"),
        None,
        &["[[synthesis.target]] 2", "weight"],
    );
    synth_fails(
        &good.replace("points = [[2.0, 2.5, 10.0]]", "points = [[2.0, 2.5]]"),
        None,
        &[
            "[[synthesis.target]] 2",
            "timing \"prescribed\" needs 3 (x, y, input)",
        ],
    );
    let with_file = good.replace("points = [[2.0, 2.5, 10.0]]", "file = \"t.csv\"");
    synth_fails(&with_file, Some("x,y,phi\n"), &["t.csv", "no data rows"]);
    synth_fails(
        &with_file,
        Some("x,y,phi\n1,2,3\n1,oops,3\n"),
        &["t.csv", "line 3", "\"oops\" is not a number"],
    );
    synth_fails(
        &with_file,
        Some("x,y\n1,2\n"),
        &["t.csv", "needs 3 columns"],
    );
    synth_fails(
        &with_file.replace("file = \"t.csv\"", "file = \"missing.csv\""),
        None,
        &["missing.csv", "cannot read"],
    );
    // Pose and angle targets.
    let motion =
        std::fs::read_to_string(crate::common::problem_path("motion_fourbar.toml")).unwrap();
    synth_fails(
        &motion.replace("segment = [\"B\", \"C\"]", "segment = [\"A\", \"C\"]"),
        None,
        &["[[synthesis.target]] 1", "two points of one moving body"],
    );
    synth_fails(
        &motion.replace("segment = [\"B\", \"C\"]", "segment = [\"B\"]"),
        None,
        &[
            "line 36",
            "a pose target: invalid length 1, expected an array of length 2 in `segment`",
        ],
    );
    synth_fails(
        &motion.replace("segment = [\"B\", \"C\"]          # the coupler's direction, degrees from the x axis\n", ""),
        None,
        &["line 36", "a pose target: missing field `segment`"],
    );
    synth_fails(
        &motion.replace("angle_length = 10.0", "angle_length = -1.0"),
        None,
        &["[[synthesis.target]] 1", "angle_length must be positive"],
    );
    synth_fails(
        &motion.replace(
            "[4.5842274490, 21.6019305173, 53.9262096141]",
            "[4.5842274490, 21.6019305173]",
        ),
        None,
        &["[[synthesis.target]] 1", "point 5 has 2 values", "needs 3"],
    );
    synth_fails(
        &motion.replace("kind = \"pose\"", "kind = \"path\""),
        None,
        &[
            "line 36",
            "a path target: unknown field `segment`, expected one of `point`, `weight`",
        ],
    );
    // A misspelt key of a target's kind: the kind's nearest key.
    synth_fails(
        &good.replace("relative_to = \"link1\"", "relativeto = \"link1\""),
        None,
        &[
            "an icr target: unknown field `relativeto`",
            "(did you mean `relative_to`?)",
        ],
    );
    synth_fails(
        &motion.replace("kind = \"pose\"", "kind = \"poses\""),
        None,
        &[
            "line 37",
            "unknown variant `poses`, expected one of `icr`, `path`, `pose`, `angle`",
        ],
    );
    synth_fails(
        &good.replace(
            "relative_to = \"link1\"",
            "relative_to = \"link1\"\nframe = \"link9\"",
        ),
        None,
        &[
            "[[synthesis.target]] 1",
            "`frame`: unknown body \"link9\"; did you mean \"link1\" or \"link2\" or \"link3\"?",
        ],
    );
    synth_fails(
        &good.replace("timing = \"prescribed\"\n[[", "timing = \"sometimes\"\n[["),
        None,
        &["unknown variant", "sometimes"],
    );
}

/// Runs the `centrode` program; panics with its error output if it fails.
fn centrode(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn synth_writes_result_best_problem_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let file = problem_path("knee_fourbar.toml");
    centrode(&[
        "synth",
        file.to_str().unwrap(),
        "--starts",
        "4",
        "--seed",
        "1",
        "--threads",
        "2",
        "--budget",
        "3000",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let rep: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(rep["assembled_at_every_target"], true, "{}", rep["note"]);
    assert!(
        rep["rms_error"].as_f64().unwrap() < 2.0,
        "rms {}",
        rep["rms_error"]
    );
    assert_eq!(rep["design"].as_object().unwrap().len(), 8);
    assert_eq!(rep["targets"][0]["points"].as_array().unwrap().len(), 25);
    let json = &rep;
    for key in [
        "design",
        "objective",
        "rms_error",
        "max_error",
        "targets",
        "evaluations",
        "gradient_evaluations",
        "wall_seconds",
        "optimizer",
        "settings",
        "assembled_at_every_target",
    ] {
        assert!(json.get(key).is_some(), "result.json lacks {key}");
    }
    assert_eq!(json["settings"]["seed"], 1);
    assert_eq!(json["settings"]["multistart"]["starts"], 4);
    assert_eq!(json["settings"]["de"]["cr"], 0.9);
    let objective = json["objective"].as_f64().unwrap();
    // best.toml is a problem file that analyze accepts, and it reproduces the objective.
    let best = out.join("best.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args([
            "analyze",
            best.to_str().unwrap(),
            "--out",
            dir.path().join("a").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bp = Problem::load(&best).unwrap();
    let bsp = bp.synthesis().unwrap();
    let f = Evaluator::new(&bsp).objective(&bsp.initial_design());
    assert!(
        (f - objective).abs() <= 1e-6 * (1.0 + objective),
        "{f} vs {objective}"
    );
    let svg = std::fs::read_to_string(out.join("synthesis.svg")).unwrap();
    assert!(svg.contains("target: centre of shank relative to thigh"));
    assert!(
        svg.contains("RMS error") && svg.contains(" mm"),
        "the title gives the RMS error in mm"
    );
    assert!(svg.contains("error: target to achieved point"));
}

#[test]
fn a_design_that_cannot_assemble_is_reported_as_such() {
    // The four-bar whose coupler turns only within about +-111 degrees, barely free, asked
    // for 170 degrees.
    let text = PAPER_FOURBAR_SYNTH
        .replace(
            "B  = { x = 3.0, y = 0.0, fixed = true }",
            "B  = { x = 10.0, y = 0.0, fixed = true }",
        )
        .replace("bounds = [-10.0, 10.0]", "bounds = [-0.01, 0.01]")
        .replace("free = [\"P1\"]", "free = [\"P1.x\"]")
        .replace(
            "[[2.0, 2.5, 10.0]]",
            "[[2.0, 2.5, 10.0], [1.0, 1.0, 170.0]]",
        );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("p.toml");
    std::fs::write(&file, &text).unwrap();
    let sp = parse(&text);
    let mut ev = Evaluator::new(&sp);
    let (f, rows) = ev.report(&sp.initial_design());
    assert!(f.is_finite() && rows[1].iter().any(|r| !r.assembled));
    let opts = SynthOptions {
        method: Method::Global(centrode::optim::Global::De),
        settings: Settings {
            seed: 2,
            ..Settings::default()
        }
        .with_population(12),
        threads: 1,
        budget: Budget::evaluations(200),
    };
    let result = synthesize(&sp, &opts, None).unwrap();
    let rep = report(&file.display().to_string(), &sp, &result, &opts);
    assert!(!rep.assembled_at_every_target);
    assert!(rep
        .note
        .as_deref()
        .unwrap_or("")
        .contains("does not assemble"));
}

#[test]
fn compare_writes_its_tables_plot_and_best_designs_reproducibly() {
    #[derive(serde::Deserialize)]
    struct Row {
        optimizer: String,
        best: f64,
        median: f64,
        worst: f64,
        successes: usize,
        median_evaluations: f64,
        median_gradient_evaluations: f64,
        median_cost: f64,
    }
    let dir = tempfile::tempdir().unwrap();
    let file = problem_path("knee_fourbar.toml");
    let run = |out: std::path::PathBuf, threads: usize| -> Vec<Row> {
        centrode(&[
            "compare",
            file.to_str().unwrap(),
            "--optimizers",
            "lbfgs,cmaes+lbfgs,nelder-mead",
            "--runs",
            "2",
            "--budget",
            "400",
            "--seed",
            "4",
            "--threads",
            &threads.to_string(),
            "--tolerance",
            "5.0",
            "--gradient-cost",
            "1.5",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        csv::Reader::from_path(out.join("compare.csv"))
            .unwrap()
            .deserialize()
            .collect::<Result<_, _>>()
            .unwrap()
    };
    let (a, b) = (run(dir.path().join("a"), 1), run(dir.path().join("b"), 2));
    assert_eq!(a.len(), 3);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(
            (x.best.to_bits(), x.median.to_bits(), x.successes),
            (y.best.to_bits(), y.median.to_bits(), y.successes),
            "{}",
            x.optimizer
        );
        assert_eq!(
            x.median_cost,
            x.median_evaluations - x.median_gradient_evaluations
                + 1.5 * x.median_gradient_evaluations
        );
    }
    let out = dir.path().join("a");
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    assert!(
        md.contains("| lbfgs | gradient |")
            && md.contains("| cmaes+lbfgs | hybrid |")
            && md.contains("| nelder-mead | derivative-free |")
    );
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    assert!(csv.starts_with("optimizer,family,runs,best,median,worst,successes"));
    assert_eq!(
        std::fs::read_to_string(out.join("runs.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 3 * 2
    );
    // Each row's best, median and worst are those of its two runs in runs.csv.
    #[derive(serde::Deserialize)]
    struct Run {
        optimizer: String,
        best: f64,
    }
    let runs: Vec<Run> = csv::Reader::from_path(out.join("runs.csv"))
        .unwrap()
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap();
    for row in &a {
        let f: Vec<f64> = runs
            .iter()
            .filter(|r| r.optimizer == row.optimizer)
            .map(|r| r.best)
            .collect();
        assert_eq!(f.len(), 2, "{}", row.optimizer);
        let (lo, hi) = (f[0].min(f[1]), f[0].max(f[1]));
        assert_eq!((row.best, row.worst), (lo, hi), "{}", row.optimizer);
        assert_eq!(row.median, 0.5 * (f[0] + f[1]), "{}", row.optimizer);
    }
    assert!(std::fs::read_to_string(out.join("convergence.svg"))
        .unwrap()
        .contains("cmaes+lbfgs"));
    for name in [
        "best_lbfgs.toml",
        "best_cmaes+lbfgs.toml",
        "best_nelder-mead.toml",
    ] {
        let p = Problem::load(&out.join(name)).unwrap();
        p.mechanism().unwrap();
    }
}

#[test]
fn synthesis_magnitudes_are_bounded() {
    let good = PAPER_FOURBAR_SYNTH;
    synth_fails(
        &good.replace("bounds = [-10.0, 10.0]", "bounds = [-1e308, 1e308]"),
        None,
        &["[synthesis].bounds", "beyond 1e50"],
    );
    synth_fails(
        &good.replace("weight = 2.0", "weight = 1e300"),
        None,
        &["[[synthesis.target]] 2", "at most 1e12"],
    );
    synth_fails(
        &good.replace(
            "points = [[2.0, 2.5, 10.0]]",
            "points = [[1e308, 2.5, 10.0]]",
        ),
        None,
        &["[[synthesis.target]] 2", "beyond 1e50"],
    );
}

#[test]
fn best_toml_of_pose_and_angle_targets_reproduces_the_objective() {
    // The rows of a pose (x, y, angle) and an angle target (angle, input) go back into
    // best.toml in the file's units: the optimized file evaluates to the reported objective.
    for name in ["motion_fourbar.toml", "function_fourbar.toml"] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let file = crate::common::problem_path(name);
        synth_quietly(&file, &out, &["--budget", "3000", "--seed", "3"]);
        let rep: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap())
                .unwrap();
        let objective = rep["objective"].as_f64().unwrap();
        let bsp = Problem::load(&out.join("best.toml"))
            .unwrap()
            .synthesis()
            .unwrap();
        let original = crate::common::synthesis(name);
        assert_eq!(
            bsp.targets()[0].angles.len(),
            original.targets()[0].angles.len()
        );
        for (a, b) in bsp.targets()[0]
            .angles
            .iter()
            .zip(&original.targets()[0].angles)
        {
            assert!((a - b).abs() <= 1e-12, "{name}: target angle {a} vs {b}");
        }
        // The design of result.json (coordinates in mm, free inputs in degrees): best.toml
        // holds the coordinates, the free timing stays a design variable.
        let z: Vec<f64> = bsp
            .variables()
            .iter()
            .map(|v| {
                let d = rep["design"][&v.name].as_f64().unwrap();
                match v.kind {
                    centrode::synthesis::model::VariableKind::Coordinate(_) => d,
                    _ => d.to_radians(),
                }
            })
            .collect();
        let x0 = bsp.initial_design();
        for (v, (a, b)) in bsp.variables().iter().zip(z.iter().zip(&x0)) {
            if let centrode::synthesis::model::VariableKind::Coordinate(_) = v.kind {
                assert!(
                    (a - b).abs() <= 1e-9 * (1.0 + a.abs()),
                    "{name}: {} {a} vs {b}",
                    v.name
                );
            }
        }
        let f = Evaluator::new(&bsp).objective(&z);
        assert!(
            (f - objective).abs() <= 1e-6 * (1.0 + objective),
            "{name}: {f} vs {objective}"
        );
    }
}

#[test]
fn best_toml_stays_valid_for_a_problem_path_with_a_newline() {
    let dir = tempfile::tempdir().unwrap();
    let odd = dir.path().join("two\nlines");
    std::fs::create_dir_all(&odd).unwrap();
    let file = odd.join("p.toml");
    std::fs::write(&file, PAPER_FOURBAR_SYNTH).unwrap();
    let out = dir.path().join("out");
    synth_quietly(&file, &out, &["--budget", "200"]);
    let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
    assert!(
        best.lines().next().unwrap().contains("two\\u{a}lines"),
        "{best}"
    );
    Problem::parse(&out.join("best.toml"), &best).expect("best.toml is valid TOML");
}

#[test]
fn best_toml_gives_the_inputs_back_as_the_file_gave_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let file = crate::common::problem_path("function_fourbar.toml");
    synth_quietly(&file, &out, &["--budget", "300"]);
    let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
    for row in ["[0.0, 0.0]", "[13.3435452802, 10.0]", "[60.0, 60.0]"] {
        assert!(best.contains(row), "best.toml lacks {row}: {best}");
    }
    assert!(!best.contains("[-0.0,"), "{best}");
}

/// Runs `centrode synth FILE --out OUT --quiet` with `extra` arguments; panics with its error
/// output if it fails.
fn synth_quietly(file: &std::path::Path, out: &std::path::Path, extra: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args([
            "synth",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn hostile_input_is_rejected_before_work_starts() {
    let data = crate::common::problem_path("data");
    let read = |name: &str| {
        std::fs::read_to_string(crate::common::problem_path(name))
            .unwrap()
            .replace("file = \"data/", &format!("file = \"{}/", data.display()))
    };
    let knee = read("knee_fourbar.toml");
    let function = read("function_fourbar.toml");
    let case3 = read("path_case3.toml");
    // A device read whole would fill the memory.
    synth_fails(
        &knee.replace(
            &format!("file = \"{}/knee_centrode_walker1988.csv\"", data.display()),
            "file = \"/dev/zero\"",
        ),
        None,
        &[
            "[[synthesis.target]] 1",
            "/dev/zero: cannot read target file: not a regular file",
        ],
    );
    // Inputs that the file's map sends beyond a thousand turns (the sweep would walk there).
    synth_fails(
        &function.replace(
            "timing = \"prescribed\"",
            "timing = \"prescribed\"\ninput_scale = 1e300",
        ),
        None,
        &[
            "[[synthesis.target]] 1",
            "is beyond 360000 deg (a thousand turns)",
        ],
    );
    synth_fails(
        &case3.replace(
            "timing = \"offset\"",
            "timing = \"offset\"\ninput_scale = -1e9",
        ),
        None,
        &[
            "[[synthesis.target]] 1",
            "the input of point 2 (-2e10 deg) is beyond 360000 deg",
        ],
    );
    synth_fails(
        &case3.replace("input_step = 20.0", "input_step = 1e308"),
        None,
        &["[[synthesis.target]] 1", "is not finite"],
    );
    synth_fails(
        &knee.replace(
            "[synthesis]\n",
            "[synthesis]\nassemble_over = [-360000.0, 360000.0]\n",
        ),
        None,
        &[
            "[synthesis].assemble_over",
            "beyond 1080 degrees (three turns)",
        ],
    );
    // More design variables than a local method's dense step can take in a second.
    let many: Vec<String> = (0..600)
        .map(|i| format!("[{}, {}]", 4.0 + 0.001 * i as f64, -7.0 + 0.001 * i as f64))
        .collect();
    let start = knee.find("file = ").unwrap();
    let end = knee.find("input_units").unwrap();
    let free = format!(
        "{}points = [{}]\ntiming = \"free\"\ninput_scale = -1.0\nmax_input_step = 0.1\n{}",
        &knee[..start],
        many.join(", "),
        &knee[end..]
    );
    synth_fails(
        &free,
        None,
        &["[synthesis].target", "608 design variables", "at most 500"],
    );
    // What check and analyze reject, synth rejects.
    synth_fails(
        &knee.replace(
            "phi_deg = { from = -120.0, to = 0.0, step = 1.0 }",
            "phi_deg = [nan, 1.0]",
        ),
        None,
        &["[analysis].phi_deg", "not finite"],
    );
}

#[test]
fn the_residual_layout_names_every_entry_of_the_residual_vector() {
    use centrode::optim::{Constrained, LeastSquares, Penalty};
    use centrode::synthesis::{Evaluator, ResidualKind};
    let mut cases: Vec<(String, centrode::synthesis::SynthesisProblem)> = [
        "function_fourbar.toml",
        "knee_fourbar.toml",
        "knee_sixbar.toml",
        "motion_fourbar.toml",
        "path_case2.toml",
        "path_case3.toml",
    ]
    .iter()
    .map(|n| (n.to_string(), synthesis(n)))
    .collect();
    // Without timing (swept inputs), and with geometric and pose conditions that bite.
    for (name, from, to) in [
        (
            "path_case2 without timing",
            "timing = \"prescribed\"\ninput_units = \"rad\"\ninput_reference = \"absolute\"",
            "timing = \"none\"\nsweep = [-180.0, 180.0, 5.0]\ninput_reference = \"initial\"",
        ),
        (
            "knee_fourbar with tight constraints",
            "tolerance = 1.0",
            "tolerance = 1.0\nmax_link_length = 30.0\ntransmission_angle_deg = [60.0, 120.0]",
        ),
    ] {
        let file = if name.starts_with("path") {
            "path_case2.toml"
        } else {
            "knee_fourbar.toml"
        };
        let text = std::fs::read_to_string(problem_path(file)).unwrap();
        assert!(text.contains(from), "{name}");
        let sp = Problem::parse(&problem_path(file), &text.replace(from, to))
            .unwrap()
            .synthesis()
            .unwrap();
        cases.push((name.to_string(), sp));
    }
    let mut kinds_seen = std::collections::BTreeSet::new();
    for (name, sp) in &cases {
        let z = sp.initial_design();
        let mut ev = Evaluator::new(sp);
        let layout = sp.residual_layout(true);
        assert_eq!(layout.len(), ev.n_penalized_residuals(), "{name}");
        assert_eq!(sp.residual_layout(false).len(), ev.n_residuals(), "{name}");
        let mut r = vec![0.0; layout.len()];
        ev.penalized_residuals(&z, &mut r, None);
        let (_, results) = ev.report(&z);
        // Constraint values by name, to check the condition entries against g.
        let mut g = vec![0.0; ev.n_constraints()];
        let mut gj = vec![0.0; g.len() * sp.n()];
        ev.constraints(&z, &mut g, &mut gj);
        let by_name: std::collections::HashMap<String, f64> =
            sp.constraint_names().into_iter().zip(g).collect();
        let sr = sp.constraint_weight().sqrt();
        for (e, &v) in layout.iter().zip(&r) {
            kinds_seen.insert(
                format!("{:?}", e.kind)
                    .split('(')
                    .next()
                    .unwrap()
                    .to_string(),
            );
            let close = |want: f64| (v - want).abs() <= 1e-9 * (1.0 + want.abs());
            match &e.kind {
                ResidualKind::X | ResidualKind::Y => {
                    let (t, i) = (e.target.unwrap(), e.point.unwrap());
                    let tg = &sp.targets()[t];
                    let p = &results[t][i];
                    let (Some(a), true) = (p.achieved, p.assembled) else {
                        continue;
                    };
                    let c = usize::from(e.kind == ResidualKind::Y);
                    let want = tg.weight.sqrt() * (a[c] - p.target[c]);
                    // A centre's error is bounded: within (d / R)^2 / 2 of the distance.
                    let d = p.error.unwrap();
                    let share = 0.5 * (d / sp.far_distance()).powi(2) + 1e-9;
                    assert!(
                        (v - want).abs() <= share * want.abs() + 1e-9,
                        "{name}: {e:?} is {v}, the report's error {want}"
                    );
                }
                ResidualKind::PoseCondition(c) => {
                    let (t, k) = (e.target.unwrap(), e.input.unwrap());
                    let g = by_name[&format!("{c}, target {} input {}", t + 1, k + 1)];
                    assert!(close(sr * g.max(0.0)), "{name}: {e:?} is {v}, g {g}");
                }
                ResidualKind::Geometric(c) => {
                    let g = by_name[c];
                    assert!(close(sr * g.max(0.0)), "{name}: {e:?} is {v}, g {g}");
                }
                ResidualKind::Angle | ResidualKind::Assembly => {}
            }
        }
    }
    for kind in ["X", "Y", "Angle", "Assembly", "PoseCondition", "Geometric"] {
        assert!(kinds_seen.contains(kind), "no {kind} entry in any case");
    }
}
