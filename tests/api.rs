//! The library without the command line: building a mechanism in code, analysis requests,
//! the optimizer core (penalized objective, budget wrapper, stop reasons, settings) and the
//! optimizer settings of a problem file.

use std::path::Path;

use centrode::analysis::{analyze, AnalysisRequest};
use centrode::error::{MechanismError, Part};
use centrode::kinematics::{DriverByName, MechanismBuilder};
use centrode::optim::{
    self, Budget, Constrained, Cost, Gradient, LeastSquares, Method, OptimizationProblem,
    Penalized, Penalty, Settings, StopReason,
};
use centrode::problem::Problem as ProblemFile;
use centrode::synthesis::Evaluator;

use crate::common::{load_request, problem_path, synthesis};

fn crank_rocker() -> MechanismBuilder {
    crank_rocker_with_coupler(&["B", "C"])
}

/// The crank-rocker whose coupler holds `coupler` (B, C and perhaps a coupler point P at
/// (2, 3.5)).
fn crank_rocker_with_coupler(coupler: &[&str]) -> MechanismBuilder {
    let b = MechanismBuilder::new()
        .fixed("A", 0.0, 0.0)
        .fixed("D", 4.0, 0.0)
        .point("B", 0.0, 1.0)
        .point("C", 3.5, 3.0);
    let b = if coupler.contains(&"P") {
        b.point("P", 2.0, 3.5)
    } else {
        b
    };
    b.body("ground", ["A", "D"])
        .body("crank", ["A", "B"])
        .body("coupler", coupler.iter().copied())
        .body("rocker", ["D", "C"])
        .drive_relative("crank", "ground")
}

#[test]
fn a_mechanism_built_in_code_equals_the_same_problem_file() {
    let text = r#"
[points]
A = { x = 0.0, y = 0.0, fixed = true }
D = { x = 4.0, y = 0.0, fixed = true }
B = { x = 0.0, y = 1.0 }
C = { x = 3.5, y = 3.0 }
[bodies]
ground = ["A", "D"]
crank = ["A", "B"]
coupler = ["B", "C"]
rocker = ["D", "C"]
[driver]
body = "crank"
relative_to = "ground"
[analysis]
phi_deg = { from = 0.0, to = 360.0, step = 10.0 }
icr = [["coupler", "ground"]]
"#;
    let p = ProblemFile::parse(Path::new("m.toml"), text).unwrap();
    let from_file = p.mechanism().unwrap();
    let in_code = crank_rocker().build().unwrap();
    assert_eq!(from_file, in_code);
    let req_file = p.analysis_request(&from_file).unwrap();
    let req_code = AnalysisRequest::degrees(0.0, 360.0, 10.0).with_centre(2, 0);
    assert_eq!(req_file.phi, req_code.phi);
    assert_eq!(req_file.centres, req_code.centres);
    let a = analyze(&in_code, &req_code);
    assert_eq!(a.summary().assembled, 37);
    assert_eq!(a.pairs, vec![(2, 0)]);
}

#[test]
fn builder_errors_name_the_part_in_the_library_s_terms() {
    let e = crank_rocker()
        .body("extra", ["B", "Q"])
        .build()
        .unwrap_err();
    assert_eq!(
        e,
        MechanismError::Invalid {
            part: Part::Body("extra".into()),
            message: "unknown point \"Q\" (the points are \"A\", \"D\", \"B\", \"C\")".into()
        }
    );
    assert!(
        e.to_string().starts_with("body \"extra\": unknown point"),
        "{e}"
    );
    // A problem file shows the part as its entry.
    let in_file = centrode::ProblemError::from_mechanism(Path::new("f.toml"), e);
    assert!(
        in_file
            .to_string()
            .starts_with("f.toml: [bodies].extra: unknown point"),
        "{in_file}"
    );
    let e = crank_rocker().point("A", 1.0, 1.0).build().unwrap_err();
    assert!(e.to_string().contains("point \"A\"") && e.to_string().contains("twice"));
    let e = crank_rocker()
        .point("E", 1.0, 5.0)
        .body("free", ["C", "E"])
        .build();
    assert!(
        matches!(e, Err(MechanismError::Mobility { dof: 2, .. })),
        "{e:?}"
    );
    let e = crank_rocker()
        .driver(DriverByName::Invalid)
        .build()
        .unwrap_err();
    assert!(e.to_string().starts_with("driver:"), "{e}");
    let e = crank_rocker()
        .drive_segment("A", "C")
        .build()
        .unwrap_err()
        .to_string();
    assert!(e.contains("no moving body holds both"), "{e}");
}

#[test]
fn one_mechanism_serves_several_analysis_requests() {
    let (m, req) = load_request("paper_fourbar.toml");
    let full = analyze(&m, &req);
    let part = analyze(
        &m,
        &AnalysisRequest {
            title: String::new(),
            phi: req.phi[..10].to_vec(),
            ..AnalysisRequest::default()
        },
    );
    assert_eq!(part.sweep.len(), 10);
    assert!(part.centres.is_empty());
    assert_eq!(&full.sweep.x[..10 * full.sweep.n_x], &part.sweep.x[..]);
}

#[test]
fn the_penalized_wrapper_is_the_objective_and_f_plus_the_penalty() {
    let base = std::fs::read_to_string(problem_path("knee_fourbar.toml")).unwrap();
    let text = base.replace(
        "tolerance = 1.0",
        "tolerance = 1.0\nmax_link_length = 30.0\ntransmission_angle_deg = [60.0, 120.0]",
    );
    let sp = ProblemFile::parse(&problem_path("knee_fourbar.toml"), &text)
        .unwrap()
        .synthesis()
        .unwrap();
    let z = sp.initial_design();
    let mut ev = Evaluator::new(&sp);
    let big_f = ev.objective(&z);
    let mut pen = Penalized(Evaluator::new(&sp));
    assert_eq!(pen.cost(&z).to_bits(), big_f.to_bits());
    let mut g = vec![0.0; sp.n()];
    assert_eq!(pen.cost_and_gradient(&z, &mut g).to_bits(), big_f.to_bits());
    let m = pen.n_residuals();
    let mut r = vec![0.0; m];
    let fr = pen.residuals(&z, &mut r, None);
    assert!((fr - big_f).abs() <= 1e-12 * big_f, "{fr} vs {big_f}");
    // f and g apart: F = f + P(g), with a penalty that bites (the constraints are violated).
    let small_f = ev.cost(&z);
    let nc = ev.n_constraints();
    let (mut gv, mut gj) = (vec![0.0; nc], vec![0.0; nc * sp.n()]);
    ev.constraints(&z, &mut gv, &mut gj);
    let p = ev.penalty(&gv);
    assert!(p > 0.0, "the tight constraints are violated at the design");
    assert!(
        (small_f + p - big_f).abs() <= 1e-9 * big_f,
        "{small_f} + {p} vs {big_f}"
    );
    assert!(ev.n_residuals() < ev.n_penalized_residuals());
    assert_eq!(ev.penalized_cost(&z).to_bits(), big_f.to_bits());
}

/// A smooth bowl whose gradient is off by a factor: the line search cannot satisfy the
/// curvature and decrease conditions along a direction that is not one of descent. With
/// `WrongGradient(true)` the residual Jacobian is negated too, so that no method's model
/// describes F.
struct WrongGradient(bool);

struct WrongGradientEvaluator(bool);

impl OptimizationProblem for WrongGradient {
    type Evaluator<'a> = WrongGradientEvaluator;
    fn dim(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-2.0; 2], vec![2.0; 2])
    }
    fn initial(&self) -> Vec<f64> {
        vec![1.0, 1.0]
    }
    fn evaluator(&self) -> WrongGradientEvaluator {
        WrongGradientEvaluator(self.0)
    }
}

impl Cost for WrongGradientEvaluator {
    fn cost(&mut self, z: &[f64]) -> f64 {
        z[0] * z[0] + z[1] * z[1]
    }
}

impl Gradient for WrongGradientEvaluator {
    fn cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        // The negative of the true gradient: every "descent" direction climbs.
        grad[0] = -2.0 * z[0];
        grad[1] = -2.0 * z[1];
        self.cost(z)
    }
}

impl LeastSquares for WrongGradientEvaluator {
    fn n_residuals(&self) -> usize {
        2
    }
    fn residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64 {
        r.copy_from_slice(z);
        if let Some(j) = jac {
            let s = if self.0 { -1.0 } else { 1.0 };
            j.copy_from_slice(&[s, 0.0, 0.0, s]);
        }
        self.cost(z)
    }
}

impl Constrained for WrongGradientEvaluator {}

impl Penalty for WrongGradientEvaluator {
    fn penalized_cost(&mut self, z: &[f64]) -> f64 {
        self.cost(z)
    }
    fn penalized_cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        self.cost_and_gradient(z, grad)
    }
    fn n_penalized_residuals(&self) -> usize {
        2
    }
    fn penalized_residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64 {
        self.residuals(z, r, jac)
    }
}

#[test]
fn a_failed_line_search_is_reported_as_such_not_as_convergence() {
    let mut settings = Settings::default();
    settings.multistart.starts = 1;
    let r = optim::run(
        Method::parse("lbfgs").unwrap(),
        &WrongGradient(false),
        &settings,
        &Budget::evaluations(500),
        None,
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::LineSearchFailed, "{:?}", r.local_stops);
    assert_eq!(r.local_stops.get(&StopReason::LineSearchFailed), Some(&1));
    // Levenberg-Marquardt uses the residual Jacobian, which is right: it converges.
    let r = optim::run(
        Method::parse("lm").unwrap(),
        &WrongGradient(false),
        &settings,
        &Budget::evaluations(500),
        None,
    )
    .unwrap();
    assert!(r.stop.converged(), "{:?} {:?}", r.stop, r.local_stops);
    assert!(r.best_f < 1e-20, "{}", r.best_f);
}

#[test]
fn a_model_that_does_not_describe_the_objective_ends_in_a_failure_not_a_convergence() {
    let mut settings = Settings::default();
    settings.multistart.starts = 1;
    let run = |method: &str, wrong: bool| {
        optim::run(
            Method::parse(method).unwrap(),
            &WrongGradient(wrong),
            &settings,
            &Budget::evaluations(2000),
            None,
        )
        .unwrap()
    };
    // Levenberg-Marquardt's damped steps along -J^T r climb at every damping.
    // No local run improved on the problem's own design: every start ran, and the start's
    // run failed.
    let r = run("lm", true);
    assert_eq!(r.stop, StopReason::Finished);
    assert_eq!(
        r.local_stops.get(&StopReason::NoDescent),
        Some(&1),
        "{:?}",
        r.local_stops
    );
    assert_eq!(r.best_f, 2.0, "no step was accepted");
    // SQP's steps are rejected until its trust region collapses.
    let r = run("sqp", true);
    assert_eq!(
        r.local_stops.get(&StopReason::TrustRegionCollapsed),
        Some(&1),
        "{:?}",
        r.local_stops
    );
    // With the right Jacobian, both converge, each naming its test (SQP to the precision of
    // its quadratic programs, about 1e-8 of z).
    for (method, tol) in [("lm", 1e-20), ("sqp", 1e-14)] {
        let r = run(method, false);
        assert!(r.stop.converged(), "{method}: {:?}", r.stop);
        assert!(r.best_f < tol, "{method}: {}", r.best_f);
    }
}

#[test]
fn every_local_run_is_held_to_its_share_of_evaluations() {
    let sp = synthesis("knee_fourbar.toml");
    for name in ["lbfgs", "lm", "sqp", "nelder-mead"] {
        let mut settings = Settings::default();
        settings.multistart.start_cap = 50;
        let r = optim::run(
            Method::parse(name).unwrap(),
            &sp,
            &settings,
            &Budget::evaluations(400),
            None,
        )
        .unwrap();
        let runs: u64 = r.local_stops.values().sum();
        // The design itself, then rounds of four starts of at most 50 evaluations.
        assert!(
            r.evaluations <= 1 + runs * 50,
            "{name}: {} > 1 + {runs} * 50",
            r.evaluations
        );
        assert!(runs >= 8, "{name}: {runs} runs within 400 evaluations");
        assert!(
            r.local_stops.contains_key(&StopReason::EvaluationCap),
            "{name}"
        );
    }
}

#[test]
fn settings_are_validated_with_the_entry_named() {
    let mut s = Settings::default();
    s.de.cr = 1.5;
    let e = s.validate().unwrap_err();
    assert_eq!(
        e.to_string(),
        "[synthesis.optimizer.de].cr: must lie in [0, 1], got 1.5"
    );
    let sp = synthesis("knee_fourbar.toml");
    let r = optim::run(
        Method::parse("de").unwrap(),
        &sp,
        &s,
        &Budget::evaluations(100),
        None,
    );
    assert!(r.is_err(), "a run refuses invalid settings");
    let mut s = Settings::default();
    s.lbfgs.memory = 0;
    assert!(s
        .validate()
        .unwrap_err()
        .to_string()
        .contains("lbfgs].memory"));
    let mut s = Settings::default();
    s.hybrid.global_share = -0.1;
    assert!(s.validate().is_err());
}

#[test]
fn optimizer_settings_come_from_the_problem_file_and_change_the_run() {
    let path = problem_path("knee_fourbar.toml");
    let base = std::fs::read_to_string(&path).unwrap();
    let with = |table: &str| ProblemFile::parse(&path, &format!("{base}\n{table}")).unwrap();
    let p = with(
        "[synthesis.optimizer]\nseed = 7\n[synthesis.optimizer.de]\ncr = 0.3\npopulation = 40\n",
    );
    let s = p.optimizer_settings().unwrap();
    assert_eq!((s.seed, s.de.cr, s.de.population), (7, 0.3, 40));
    assert_eq!(
        s.lbfgs,
        Settings::default().lbfgs,
        "the rest keeps its defaults"
    );
    let sp = p.synthesis().unwrap();
    let run = |s: &Settings| {
        optim::run(
            Method::parse("de").unwrap(),
            &sp,
            s,
            &Budget::evaluations(400),
            None,
        )
        .unwrap()
    };
    let (a, b) = (
        run(&s),
        run(&Settings {
            seed: 7,
            ..Settings::default()
        }),
    );
    assert_ne!(
        a.best_z, b.best_z,
        "CR and the population change DE's search"
    );
    let e = with("[synthesis.optimizer.de]\ncr = 2.0\n")
        .optimizer_settings()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("knee_fourbar.toml") && e.contains("[synthesis.optimizer.de].cr"),
        "{e}"
    );
    let e = ProblemFile::parse(
        &path,
        &format!("{base}\n[synthesis.optimizer.de]\ncrossover = 0.5\n"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("unknown field") && e.contains("crossover"),
        "{e}"
    );
}

#[test]
fn the_documented_optimizer_settings_are_the_defaults() {
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/problem-files.md"),
    )
    .unwrap();
    let start = doc
        .find("```toml\n[synthesis.optimizer]")
        .expect("the settings block");
    let block = &doc[start + 8..];
    let block = &block[..block.find("```").unwrap()];
    let path = problem_path("knee_fourbar.toml");
    let base = std::fs::read_to_string(&path).unwrap();
    let p = ProblemFile::parse(&path, &format!("{base}\n{block}")).unwrap();
    assert_eq!(p.optimizer_settings().unwrap(), Settings::default());
}

#[test]
fn four_bar_loops_and_their_grashof_class() {
    use centrode::kinematics::Grashof;
    let m = crank_rocker().build().unwrap();
    let loops = m.four_bar_loops();
    assert_eq!(loops.len(), 1);
    assert_eq!(loops[0].bodies[0], m.ground, "the ground first");
    let x = m.initial_coordinates();
    let len = m.loop_lengths(&loops[0], &x);
    let mut sorted = len;
    sorted.sort_by(f64::total_cmp);
    assert!(
        (sorted[0] - 1.0).abs() < 1e-12,
        "the crank is the shortest: {len:?}"
    );
    assert_eq!(m.grashof(&loops[0], &x), Grashof::CrankRocker);
    // The same lengths with the crank as the ground: a double crank.
    let dc = MechanismBuilder::new()
        .fixed("A", 0.0, 0.0)
        .fixed("B", 0.0, 1.0)
        .point("D", 4.0, 0.0)
        .point("C", 3.5, 3.0)
        .body("ground", ["A", "B"])
        .body("a", ["A", "D"])
        .body("b", ["D", "C"])
        .body("c", ["B", "C"])
        .drive_relative("a", "ground")
        .build()
        .unwrap();
    let l = &dc.four_bar_loops()[0];
    assert_eq!(
        dc.grashof(l, &dc.initial_coordinates()),
        Grashof::DoubleCrank
    );
    // The paper's Watt six-bar has two four-bar loops.
    let (six, _) = load_request("paper_sixbar.toml");
    assert_eq!(six.four_bar_loops().len(), 2);
}

#[test]
fn grashof_classes_of_random_four_bars_are_those_of_their_link_lengths() {
    use centrode::kinematics::Grashof;
    // Grashof's condition from the lengths of the links (s + l against p + q) and which link
    // is the shortest (the ground: a double crank; next to it: a crank-rocker; the coupler:
    // a double rocker), computed here from the points, against the loop's class; and a
    // change point (s + l = p + q) built exactly.
    let mut rng = crate::common::Rng::new(0x51ab);
    let mut seen = std::collections::BTreeMap::new();
    let dist = |p: (f64, f64), q: (f64, f64)| (p.0 - q.0).hypot(p.1 - q.1);
    let four_bar = |d: (f64, f64), b: (f64, f64), c: (f64, f64)| {
        MechanismBuilder::new()
            .fixed("A", 0.0, 0.0)
            .fixed("D", d.0, d.1)
            .point("B", b.0, b.1)
            .point("C", c.0, c.1)
            .body("ground", ["A", "D"])
            .body("crank", ["A", "B"])
            .body("coupler", ["B", "C"])
            .body("rocker", ["D", "C"])
            .drive_relative("crank", "ground")
            .build()
            .unwrap()
    };
    for _ in 0..400 {
        let d = (rng.uniform(1.0, 6.0), 0.0);
        let b = (rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0));
        let c = (rng.uniform(-4.0, 8.0), rng.uniform(-4.0, 4.0));
        let m = four_bar(d, b, c);
        let links = [
            ("ground", dist((0.0, 0.0), d)),
            ("crank", dist((0.0, 0.0), b)),
            ("coupler", dist(b, c)),
            ("rocker", dist(d, c)),
        ];
        let mut sorted = links;
        sorted.sort_by(|x, y| x.1.total_cmp(&y.1));
        let slack = (sorted[1].1 + sorted[2].1) - (sorted[0].1 + sorted[3].1);
        if slack.abs() <= 1e-6 * sorted[3].1 {
            continue;
        }
        let want = if slack < 0.0 {
            Grashof::NonGrashof
        } else {
            match sorted[0].0 {
                "ground" => Grashof::DoubleCrank,
                "coupler" => Grashof::DoubleRocker,
                _ => Grashof::CrankRocker,
            }
        };
        let l = &m.four_bar_loops()[0];
        let got = m.grashof(l, &m.initial_coordinates());
        assert_eq!(got, want, "links {links:?}");
        *seen.entry(format!("{want:?}")).or_insert(0) += 1;
    }
    assert_eq!(seen.len(), 4, "classes met: {seen:?}");
    assert!(seen.values().all(|&n| n >= 10), "classes met: {seen:?}");
    // A parallelogram: s + l = p + q exactly.
    let m = four_bar((4.0, 0.0), (0.0, 2.0), (4.0, 2.0));
    let l = &m.four_bar_loops()[0];
    assert_eq!(m.grashof(l, &m.initial_coordinates()), Grashof::ChangePoint);
}

/// A four-bar path target generated by a known crank-rocker: 9 points at 40 degrees apart.
fn generated_path_problem(timing: &str) -> String {
    let m = crank_rocker_with_coupler(&["B", "C", "P"]).build().unwrap();
    let a = analyze(&m, &AnalysisRequest::degrees(0.0, 320.0, 40.0));
    assert_eq!(a.summary().assembled, 9);
    let p = m.point_index("P").unwrap();
    let points: Vec<String> = (0..9)
        .map(|k| {
            let x = a.sweep.pose(k);
            format!("[{:.15}, {:.15}, {}]", x[2 * p], x[2 * p + 1], 40 * k)
        })
        .collect();
    format!(
        r#"
[points]
A = {{ x = 0.1, y = -0.1, fixed = true }}
D = {{ x = 4.1, y = 0.15, fixed = true }}
B = {{ x = 0.05, y = 1.05 }}
C = {{ x = 3.4, y = 3.1 }}
P = {{ x = 2.1, y = 3.4 }}
[bodies]
ground = ["A", "D"]
crank = ["A", "B"]
coupler = ["B", "C", "P"]
rocker = ["D", "C"]
[driver]
body = "crank"
relative_to = "ground"
[synthesis]
free = ["A", "D", "B", "C", "P"]
bounds = [-2.0, 6.0]
[[synthesis.target]]
kind = "path"
point = "P"
timing = "{timing}"
max_input_step = 60.0
points = [{}]
"#,
        points.join(", ")
    )
}

#[test]
fn auto_recovers_a_known_four_bar_from_its_path() {
    for timing in ["prescribed", "free"] {
        let p = ProblemFile::parse(Path::new("generated.toml"), &generated_path_problem(timing))
            .unwrap();
        let sp = p.synthesis().unwrap();
        let r = auto_on_two_threads(&sp, 300_000);
        assert!(
            r.best_f <= 1e-20,
            "{timing}: F = {:e} ({:?})",
            r.best_f,
            r.stop
        );
        assert!(
            matches!(r.stop, StopReason::Confident | StopReason::Stalled),
            "{:?}",
            r.stop
        );
        assert!(!r.basins.is_empty() && r.basins[0].objective <= 1e-20);
    }
}

/// The report of the default optimizer (`auto`, 2 threads) on `sp` within `evaluations`.
fn auto_report(
    sp: &centrode::synthesis::SynthesisProblem,
    evaluations: u64,
) -> centrode::synthesis::SynthReport {
    let opts = centrode::synthesis::SynthOptions {
        method: Method::Auto,
        settings: Settings::default(),
        threads: 2,
        budget: Budget::evaluations(evaluations),
    };
    let r = centrode::synthesis::synthesize(sp, &opts, None).unwrap();
    centrode::synthesis::report::report("knee", sp, &r, &opts)
}

/// The report says the design holds every constraint (naming the violated ones otherwise).
fn assert_feasible(rep: &centrode::synthesis::SynthReport) {
    let violated: Vec<_> = rep.constraints.iter().filter(|c| c.violated).collect();
    assert!(rep.feasible, "violated: {violated:?}");
}

#[test]
fn auto_returns_a_design_inside_the_pivot_region() {
    let path = problem_path("knee_fourbar.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "tolerance = 1.0",
        "tolerance = 1.0\npivot_region = { x = [-40.0, 40.0], y = [10.0, 60.0] }",
    );
    let p = ProblemFile::parse(&path, &text).unwrap();
    let sp = p.synthesis().unwrap();
    let rep = auto_report(&sp, 60_000);
    assert_feasible(&rep);
    for name in ["A", "B"] {
        let (x, y) = (
            rep.design[&format!("{name}.x")],
            rep.design[&format!("{name}.y")],
        );
        let tol = 1e-9 * sp.length_scale();
        assert!(
            (-40.0 - tol..=40.0 + tol).contains(&x) && (10.0 - tol..=60.0 + tol).contains(&y),
            "{name} at ({x}, {y})"
        );
    }
    assert!(rep
        .constraints
        .iter()
        .any(|c| c.name == "pivot_region A.y lower"));
    assert_eq!(rep.mechanism.four_bar_loops.len(), 1);
    assert_eq!(rep.mechanism.links.len(), 4);
}

#[test]
fn min_separation_keeps_every_moved_pair_of_a_body_apart() {
    // A shank marker Q (a passenger point, free) must stay 12 mm from both shank joints, and
    // the joints from each other; the plain optimum has the shank at 10.4 mm.
    let path = problem_path("knee_fourbar.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace(
            "P2 = { x = 12.0, y = -25.0 }",
            "P2 = { x = 12.0, y = -25.0 }\nQ = { x = 0.0, y = -40.0 }",
        )
        .replace(
            "shank = [\"P1\", \"P2\"]",
            "shank = [\"P1\", \"P2\", \"Q\"]",
        )
        .replace(
            "free = [\"A\", \"B\", \"P1\", \"P2\"]",
            "free = [\"A\", \"B\", \"P1\", \"P2\", \"Q\"]",
        )
        .replace("tolerance = 1.0", "tolerance = 1.0\nmin_separation = 12.0");
    let p = ProblemFile::parse(&path, &text).unwrap();
    let sp = p.synthesis().unwrap();
    let names = sp.constraint_names();
    for pair in ["A-B", "A-P1", "P1-P2", "P1-Q", "P2-Q", "B-P2"] {
        assert!(
            names.contains(&format!("min_separation {pair}")),
            "{pair} in {names:?}"
        );
    }
    let rep = auto_report(&sp, 40_000);
    assert_feasible(&rep);
    let at = |n: &str| (rep.design[&format!("{n}.x")], rep.design[&format!("{n}.y")]);
    for (a, b) in [("P1", "P2"), ("P1", "Q"), ("P2", "Q")] {
        let ((xa, ya), (xb, yb)) = (at(a), at(b));
        let d = (xa - xb).hypot(ya - yb);
        assert!(d >= 12.0 - 1e-9 * sp.length_scale(), "{a}-{b} {d} mm");
    }
    assert!(rep
        .constraints
        .iter()
        .any(|c| c.name == "min_separation P1-P2" && c.active));
}

#[test]
fn grashof_class_and_assembly_range_are_constraints_that_hold() {
    use centrode::kinematics::Grashof;
    let path = problem_path("knee_fourbar.toml");
    let base = std::fs::read_to_string(&path).unwrap();
    let with = |extra: &str| {
        ProblemFile::parse(
            &path,
            &base.replace("tolerance = 1.0", &format!("tolerance = 1.0\n{extra}")),
        )
        .unwrap()
    };
    let p = with("assemble_over = [-130.0, 10.0]\ngrashof = \"double-rocker\"");
    let sp = p.synthesis().unwrap();
    let rep = auto_report(&sp, 60_000);
    assert!(rep.feasible);
    let class = rep.mechanism.four_bar_loops[0].grashof;
    assert!(
        matches!(class, Grashof::DoubleRocker | Grashof::ChangePoint),
        "{class:?}"
    );
    let branch = rep.mechanism.branch.unwrap();
    assert!(
        branch.full_turn || (branch.from_deg <= -130.0 && branch.to_deg >= 10.0),
        "{branch:?}"
    );
    assert_eq!(
        rep.targets.len(),
        1,
        "the assembly range is no target of the report"
    );
    let grashof = rep
        .constraints
        .iter()
        .filter(|c| c.name.starts_with("grashof"))
        .count();
    assert_eq!(grashof, 3);
    let err = |extra: &str| with(extra).synthesis().unwrap_err().to_string();
    assert!(err("grashof = \"crank-rocker\"").contains("the driver on a link at the ground"));
    let unknown = ProblemFile::parse(
        &path,
        &base.replace("tolerance = 1.0", "tolerance = 1.0\ngrashof = \"rocking\""),
    )
    .unwrap_err()
    .to_string();
    assert!(
        unknown.contains("unknown class \"rocking\" (choose crank-rocker")
            && unknown.contains("knee_fourbar.toml")
            && unknown.contains("line "),
        "{unknown}"
    );
    assert!(err("assemble_over = [10.0, 20.0]").contains("must contain 0"));
}

#[test]
fn a_budget_is_validated_once_with_each_method_s_default() {
    use centrode::optim::BudgetError;
    let auto = Budget::new(Method::Auto, None, None).unwrap();
    assert_eq!(
        auto.max_evaluations,
        centrode::optim::settings::AutoSettings::DEFAULT_BUDGET
    );
    assert!(auto.max_seconds.is_infinite() && auto.target.is_none());
    let lbfgs = Method::parse("lbfgs").unwrap();
    assert_eq!(
        Budget::new(lbfgs, None, None).unwrap().max_evaluations,
        20_000
    );
    let b = Budget::new(lbfgs, Some(7), Some(2.5)).unwrap();
    assert_eq!((b.max_evaluations, b.max_seconds), (7, 2.5));
    assert_eq!(
        Budget::new(lbfgs, Some(0), None).unwrap_err(),
        BudgetError::NoEvaluations
    );
    for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
        let e = Budget::new(Method::Auto, None, Some(bad)).unwrap_err();
        assert!(matches!(e, BudgetError::Seconds(_)), "{bad}: {e:?}");
        assert!(e.to_string().contains("positive number of seconds"), "{e}");
    }
}

#[test]
fn auto_keeps_to_its_budget() {
    let sp = synthesis("knee_fourbar.toml");
    for budget in [1, 7, 100, 1_000, 5_000] {
        let r = optim::run(
            Method::Auto,
            &sp,
            &Settings::default(),
            &Budget::evaluations(budget),
            None,
        )
        .unwrap();
        assert!(
            r.evaluations <= budget,
            "{} evaluations for a budget of {budget}",
            r.evaluations
        );
        assert!(r.best_f.is_finite());
    }
}

#[test]
fn every_constraint_has_its_name() {
    let path = problem_path("knee_fourbar.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "tolerance = 1.0",
        "tolerance = 1.0\nmax_link_length = 45.0\nmin_ternary_angle_deg = 5.0\npivot_region = { x = [-60.0, 60.0], y = [-30.0, 60.0] }\ntransmission_angle_deg = [30.0, 150.0]\nassemble_over = [-130.0, 10.0]\ngrashof = \"double-rocker\"",
    );
    let sp = ProblemFile::parse(&path, &text)
        .unwrap()
        .synthesis()
        .unwrap();
    let names = sp.constraint_names();
    assert_eq!(names.len(), Evaluator::new(&sp).n_constraints());
    for kind in [
        "min_link_length",
        "max_link_length",
        "pivot_region",
        "transmission_angle",
        "grashof",
    ] {
        assert!(
            names.iter().any(|n| n.starts_with(kind)),
            "no {kind} in {names:?}"
        );
    }
}

#[test]
fn auto_recovers_a_knee_four_bar_from_its_fixed_and_moving_centrodes() {
    // Both centrodes of the shipped knee four-bar at flexion 0 to 80 deg: the fixed one in the
    // thigh (the ground) and the moving one in the shank's frame, which depends on the
    // design's own initial pose. The search starts 2 mm away from it.
    let text = std::fs::read_to_string(problem_path("knee_fourbar.toml")).unwrap();
    let p = ProblemFile::parse(Path::new("knee.toml"), &text).unwrap();
    let m = p.mechanism().unwrap();
    let (shank, thigh) = (
        m.body_index("shank").unwrap(),
        m.body_index("thigh").unwrap(),
    );
    let mut req = centrode::analysis::AnalysisRequest::default()
        .with_centre(shank, thigh)
        .with_centre_in(shank, thigh, Some(shank));
    req.phi = (0..=8).map(|k| -(10.0 * k as f64).to_radians()).collect();
    let a = centrode::analysis::analyze(&m, &req);
    let rows = |r: usize| -> String {
        (0..req.phi.len())
            .map(|k| {
                let c = a.centres_at(k)[r].finite().expect("finite centres");
                format!("[{:.15}, {:.15}, {}]", c.x, c.y, 10 * k)
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let head = &text[..text.find("[[synthesis.target]]").unwrap()];
    let head = head
        .replace("A  = { x = 15.0, y = 20.0", "A  = { x = 16.0, y = 21.0")
        .replace(
            "P1 = { x = -10.0, y = -25.0 }",
            "P1 = { x = -11.0, y = -24.0 }",
        )
        .replace(
            "P2 = { x = 12.0, y = -25.0 }",
            "P2 = { x = 13.0, y = -26.5 }",
        );
    let target = |frame: &str, pts: String| {
        format!("[[synthesis.target]]\nkind = \"icr\"\nbody = \"shank\"\nrelative_to = \"thigh\"\n{frame}points = [{pts}]\ntiming = \"prescribed\"\ninput_scale = -1.0\n\n")
    };
    let problem = format!(
        "{head}{}{}",
        target("", rows(0)),
        target("frame = \"shank\"\n", rows(1))
    );
    let sp = ProblemFile::parse(Path::new("generated.toml"), &problem)
        .unwrap()
        .synthesis()
        .unwrap();
    let r = auto_on_two_threads(&sp, 200_000);
    assert!(r.best_f <= 1e-20, "F = {:e} ({:?})", r.best_f, r.stop);
}

#[test]
fn auto_recovers_the_motion_generation_four_bar() {
    let sp = crate::common::synthesis("motion_fourbar.toml");
    let r = auto_on_two_threads(&sp, 100_000);
    // The poses are rounded to 1e-10 mm and deg: F at the known design is about 1e-21.
    assert!(r.best_f <= 1e-19, "F = {:e} ({:?})", r.best_f, r.stop);
}

/// The default optimizer on 2 threads with `budget` evaluations.
fn auto_on_two_threads(
    sp: &centrode::synthesis::SynthesisProblem,
    budget: u64,
) -> centrode::optim::OptimResult {
    centrode::synthesis::with_threads(2, || {
        optim::run(
            Method::Auto,
            sp,
            &Settings::default(),
            &Budget::evaluations(budget),
            None,
        )
    })
    .unwrap()
}

/// Every field of two analyses, compared by their debug text (every f64 printed to round-trip).
fn same_analysis(a: &centrode::analysis::Analysis, b: &centrode::analysis::Analysis, what: &str) {
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "{what}");
}

#[test]
fn an_analyzer_reused_across_requests_gives_each_fresh_analysis_bit_for_bit() {
    use centrode::analysis::{Analysis, Analyzer};
    for name in [
        "crank_rocker.toml",
        "paper_sixbar.toml",
        "knee_sixbar.toml",
        "watt.toml",
        "hoeken.toml",
    ] {
        let (m, r) = load_request(name);
        let mut requests = vec![
            r.clone(),
            r.clone().with_accelerations().with_angles(),
            AnalysisRequest {
                centres: Vec::new(),
                frames: Vec::new(),
                ..r.clone()
            },
            // Inputs in no order, with repeats, and a longer list than before.
            AnalysisRequest {
                phi: [0.3, -0.2, 0.3, 1.0, -1.5, 0.0, 2.5]
                    .into_iter()
                    .chain(r.phi.iter().rev().copied())
                    .collect(),
                ..r.clone()
            },
        ];
        // A centre of every moving body relative to the ground, in the frame of another.
        let ground = m.ground;
        let moving: Vec<usize> = m.moving_bodies();
        for (n, &b) in moving.iter().enumerate() {
            requests[2] =
                requests[2]
                    .clone()
                    .with_centre_in(b, ground, Some(moving[(n + 1) % moving.len()]));
        }
        requests.push(r.clone());
        let mut analyzer = Analyzer::new(&m);
        let mut kept = Analysis::default();
        for (i, request) in requests.iter().enumerate() {
            let fresh = analyze(&m, request);
            analyzer.analyze_into(request, &mut kept);
            same_analysis(&fresh, &kept, &format!("{name}, request {i}"));
            if request.angles {
                assert_eq!(fresh.angles.len(), fresh.sweep.len() * moving.len());
            } else {
                assert!(fresh.angles.is_empty(), "{name}: angles only when asked");
            }
        }
    }
}

#[test]
fn an_analysis_of_centres_alone_gives_the_general_paths_poses_residuals_and_centres() {
    // Centres in the ground's frame without angles or accelerations take rows as stored; with
    // angles asked, rows go in walk order through the general path. Both must agree bit for bit.
    for name in [
        "crank_rocker.toml",
        "paper_sixbar.toml",
        "knee_sixbar.toml",
        "watt.toml",
        "hoeken.toml",
    ] {
        let (m, r) = load_request(name);
        let mut request = AnalysisRequest {
            frames: Vec::new(),
            centres: Vec::new(),
            ..AnalysisRequest::degrees(-200.0, 200.0, 0.7)
        };
        for b in m.moving_bodies() {
            request = request.with_centre(b, m.ground);
        }
        request.centres.extend(r.centres.iter().copied());
        request.frames.resize(request.centres.len(), None);
        let simple = analyze(&m, &request);
        let general = analyze(&m, &request.clone().with_angles());
        assert!(simple.summary().assembled > 0, "{name}");
        assert_eq!(
            format!("{:?}", simple.sweep),
            format!("{:?}", general.sweep),
            "{name}"
        );
        assert_eq!(
            format!("{:?}", simple.centres),
            format!("{:?}", general.centres),
            "{name}"
        );
        assert_eq!(simple.pairs, general.pairs, "{name}");
        assert_eq!(simple.frames, general.frames, "{name}");
    }
}

#[test]
fn body_rotations_computed_afterwards_are_those_computed_during_the_sweep() {
    for name in ["crank_rocker.toml", "paper_sixbar.toml", "knee_sixbar.toml"] {
        let (m, r) = load_request(name);
        let without = analyze(&m, &r).body_motion(&m);
        let with = analyze(&m, &r.clone().with_angles()).body_motion(&m);
        assert!(!with.is_empty());
        assert_eq!(format!("{without:?}"), format!("{with:?}"), "{name}");
    }
}

#[test]
fn paths_of_many_designs_are_each_designs_own_analysis_on_any_number_of_threads() {
    use centrode::analysis::paths;
    use centrode::synthesis::with_threads;
    for name in ["crank_rocker.toml", "paper_sixbar.toml", "knee_sixbar.toml"] {
        let (m, r) = load_request(name);
        let x0 = m.initial_coordinates();
        // Designs around the file's own, some of which do not assemble everywhere.
        let designs: Vec<f64> = (0..37)
            .flat_map(|d| {
                x0.iter()
                    .enumerate()
                    .map(move |(i, v)| v + 0.08 * ((d * 7 + i * 3) as f64).sin() * (1.0 + v.abs()))
                    .collect::<Vec<_>>()
            })
            .collect();
        let one = with_threads(1, || paths(&m, &designs, &r.phi)).unwrap();
        let two = with_threads(2, || paths(&m, &designs, &r.phi)).unwrap();
        assert_eq!(one, two, "{name}: the same on 1 and 2 threads");
        let n_x = x0.len();
        let mut partly = 0;
        for (d, design) in designs.chunks(n_x).enumerate() {
            let mut md = m.clone();
            md.set_initial_coordinates(design);
            let a = analyze(
                &md,
                &AnalysisRequest {
                    centres: vec![],
                    frames: vec![],
                    ..r.clone()
                },
            );
            let n = r.phi.len();
            assert_eq!(
                &one.x[d * n * n_x..(d + 1) * n * n_x],
                &a.sweep.x[..],
                "{name}, design {d}"
            );
            assert_eq!(&one.assembled[d * n..(d + 1) * n], &a.sweep.assembled[..]);
            partly += usize::from(a.sweep.assembled.iter().any(|&a| !a));
        }
        eprintln!("{name}: {partly} of 37 designs do not assemble everywhere");
    }
    // A design that cannot be swept is named.
    let (m, r) = load_request("crank_rocker.toml");
    let mut designs = m.initial_coordinates();
    designs.extend(m.initial_coordinates());
    let n_x = m.initial_coordinates().len();
    designs[n_x + 3] = f64::NAN;
    let e = paths(&m, &designs, &r.phi).unwrap_err();
    assert_eq!(e.design, 1);
    assert!(
        e.to_string()
            .contains("design 1: D.y = NaN is not a finite coordinate"),
        "{e}"
    );
    let b = m.point_index("B").unwrap();
    let a = m.point_index("A").unwrap();
    let mut coincide = m.initial_coordinates();
    coincide[2 * b] = coincide[2 * a];
    coincide[2 * b + 1] = coincide[2 * a + 1];
    let e = paths(&m, &coincide, &r.phi).unwrap_err();
    assert!(
        e.to_string()
            .contains("points \"A\" and \"B\" of body \"crank\" coincide"),
        "{e}"
    );
    let e = paths(&m, &designs[..n_x + 1], &r.phi).unwrap_err();
    assert!(
        e.to_string().contains("not a whole number of designs"),
        "{e}"
    );
}

#[test]
fn paths_stopped_by_their_interrupt_return_nothing() {
    use std::sync::atomic::AtomicBool;
    let (m, r) = load_request("crank_rocker.toml");
    let designs: Vec<f64> = (0..50).flat_map(|_| m.initial_coordinates()).collect();
    let stopped = AtomicBool::new(true);
    assert_eq!(
        centrode::analysis::paths_until(&m, &designs, &r.phi, &stopped).unwrap(),
        None
    );
    let running = AtomicBool::new(false);
    assert_eq!(
        centrode::analysis::paths_until(&m, &designs, &r.phi, &running).unwrap(),
        Some(centrode::analysis::paths(&m, &designs, &r.phi).unwrap())
    );
}

#[test]
fn residuals_four_poses_at_a_time_are_those_of_one_pose_bit_for_bit() {
    use centrode::kinematics::Sweeper;
    // Poses that are not solutions (every equation kind away from zero): every shipped
    // mechanism, passengers and both driver kinds among them, and a prismatic slider block,
    // at inputs in any order.
    let mut mechanisms: Vec<(String, centrode::Mechanism)> = Vec::new();
    for entry in std::fs::read_dir(problem_path("")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        mechanisms.push((name.clone(), load_request(&name).0));
    }
    mechanisms.push(("slider block".into(), crate::common::slider_block()));
    for (name, m) in mechanisms {
        let x0 = m.initial_coordinates();
        let n = 23;
        let phis: Vec<f64> = (0..n)
            .map(|k| ((k * 37 % n) as f64 - 11.0) * 0.31)
            .collect();
        let poses: Vec<f64> = (0..n)
            .flat_map(|k| {
                x0.iter()
                    .enumerate()
                    .map(move |(i, v)| v + 0.3 * ((k * 11 + i * 5) as f64).sin() * (1.0 + v.abs()))
                    .collect::<Vec<_>>()
            })
            .collect();
        let mut sweeper = Sweeper::new(&m);
        let mut lanes = vec![0.0; n];
        sweeper.residual_values(&poses, &phis, &mut lanes);
        let n_x = x0.len();
        for k in 0..n {
            let one = sweeper.residual_value(&poses[k * n_x..(k + 1) * n_x], phis[k]);
            assert!(one > 0.0, "{name}: a pose that is not a solution");
            assert_eq!(
                lanes[k].to_bits(),
                one.to_bits(),
                "{name}, pose {k}: {} vs {one}",
                lanes[k]
            );
        }
    }
}

#[test]
fn the_residual_at_an_input_of_the_last_sweep_is_that_input_s_even_where_another_is_asked() {
    use centrode::kinematics::{Sweep, Sweeper};
    // residual_value_of_input keeps the (sin, cos) the sweep computed at input k only when
    // k's input is the one asked: asked at another input it is the residual there.
    let mut compared = 0;
    for name in [
        "crank_rocker.toml",
        "knee_fourbar.toml",
        "paper_sixbar.toml",
    ] {
        let m = load_request(name).0;
        let l4 = m.length_scale().powi(4);
        let phis: Vec<f64> = (0..12).map(|k| 0.05 * k as f64).collect();
        let mut sweeper = Sweeper::new(&m);
        let mut out = Sweep::default();
        sweeper.run(&phis, &mut out);
        for k in 0..phis.len() {
            if !out.assembled[k] {
                continue;
            }
            let x = out.pose(k);
            let at_k = sweeper.residual_value_of_input(x, k, phis[k]);
            assert_eq!(at_k.to_bits(), sweeper.residual_value(x, phis[k]).to_bits());
            assert!(at_k <= 1e-20 * l4, "{name}, input {k}: {at_k:e}");
            let other = phis[k] + 0.3;
            let there = sweeper.residual_value_of_input(x, k, other);
            assert_eq!(
                there.to_bits(),
                sweeper.residual_value(x, other).to_bits(),
                "{name}, input {k} asked at {other}"
            );
            assert!(
                there > 1e-8 * l4,
                "{name}, input {k}: the pose solves at {other}"
            );
            compared += 1;
        }
    }
    assert!(compared >= 30, "{compared} inputs compared");
}

#[test]
fn a_sweeper_s_design_is_the_one_it_was_given_and_its_pose_at_zero() {
    use centrode::kinematics::{Sweep, Sweeper};
    let m = load_request("paper_sixbar.toml").0;
    let x0 = m.initial_coordinates();
    let mut sweeper = Sweeper::new(&m);
    assert_eq!(sweeper.initial_coordinates(), &x0[..]);
    // Another design: every moving point moved; the design's pose at input 0 is itself.
    let mut x1 = x0.clone();
    for &p in &m.moving {
        x1[2 * p] += 0.25;
        x1[2 * p + 1] -= 0.5;
    }
    sweeper.set_design(&x1);
    assert_eq!(sweeper.initial_coordinates(), &x1[..]);
    let mut out = Sweep::default();
    sweeper.run(&[0.0], &mut out);
    assert!(out.assembled[0]);
    assert_eq!(out.pose(0), &x1[..]);
}

#[test]
fn a_summary_names_the_inputs_that_assemble_only_in_another_assembly_mode() {
    use centrode::analysis::{AnalysedRow, SummaryBuilder, OTHER_MODE_RESIDUAL};
    // Rows as a sweep walks them (0 upwards, then downwards): assembled on the branch at 0
    // and 10 degrees; off it at 20 (residual 1e-25: the other mode assembles) and 30 (a
    // residual of 1e-3: no pose there); off it at -10 with a residual just above the bound.
    let m = crate::common::load("crank_rocker.toml");
    let l4 = m.length_scale().powi(4);
    let x = m.initial_coordinates();
    let rows = [
        (0.0, true, 0.0),
        (10.0, true, 0.0),
        (20.0, false, 1e-25),
        (30.0, false, 1e-3),
        (-10.0, false, 2.0 * OTHER_MODE_RESIDUAL * l4),
    ];
    let mut b = SummaryBuilder::new(rows.len(), 0).for_mechanism(&m);
    for (k, &(deg, assembled, residual)) in rows.iter().enumerate() {
        b.add(&AnalysedRow {
            k,
            phi: f64::to_radians(deg),
            x: &x,
            xdot: None,
            xddot: None,
            residual,
            assembled,
            centres: &[],
            ground_centres: &[],
            angles: &[],
        });
    }
    let s = b.finish();
    assert_eq!(s.other_mode, vec![20.0]);
    assert_eq!(s.assembled, 2);
    // The crank-rocker's one transmission joint, at its initial pose on both assembled rows.
    assert_eq!(s.transmissions.len(), 1);
    let [lo, hi] = s.transmissions[0].1.unwrap();
    assert_eq!(lo.0, hi.0);
}
