//! Every optimizer on a smooth test function with a known optimum, on a constrained one (SQP),
//! and on the knee four-bar (a design that assembles over the whole flexion range).

use centrode::optim::testfns::Rosenbrock;
use centrode::optim::{self, Budget, Method, Settings};
use centrode::synthesis::{with_threads, Evaluator};

use crate::common::synthesis;

fn settings(seed: u64) -> Settings {
    Settings {
        seed,
        ..Settings::default()
    }
}

#[test]
fn every_optimizer_finds_the_rosenbrock_minimum() {
    let p = Rosenbrock {
        n: 2,
        constrained: false,
    };
    for method in Method::all() {
        let r = with_threads(2, || {
            optim::run(method, &p, &settings(3), &Budget::evaluations(20_000), None)
        })
        .unwrap();
        let tol = match method {
            Method::Global(optim::Global::Pso) => 1e-4,
            Method::Global(_) => 1e-6,
            _ => 1e-9,
        };
        assert!(
            r.best_f < tol,
            "{}: F = {} after {} evaluations",
            method.name(),
            r.best_f,
            r.evaluations
        );
        assert!(
            r.evaluations <= 20_000 + 4 * 1_000,
            "{} overran its budget: {}",
            method.name(),
            r.evaluations
        );
        assert!(r.best_z.iter().all(|&z| (-2.0..=2.0).contains(&z)));
        if method == Method::Global(optim::Global::De) {
            assert_eq!(r.gradient_evaluations, 0, "DE uses no gradient");
        }
    }
}

#[test]
fn sqp_keeps_a_linear_constraint_that_moves_the_rosenbrock_minimum() {
    // min Rosenbrock s.t. x + y <= 1.5: the optimum lies on x + y = 1.5; a dense search along
    // that line gives it independently.
    let p = Rosenbrock {
        n: 2,
        constrained: true,
    };
    let f = |x: f64| {
        let y = 1.5 - x;
        100.0 * (y - x * x).powi(2) + (1.0 - x).powi(2)
    };
    let mut best = (f64::INFINITY, 0.0);
    for k in 0..=400_000 {
        let x = -0.5 + 2.0 * k as f64 / 400_000.0;
        if f(x) < best.0 {
            best = (f(x), x);
        }
    }
    let r = optim::run(
        Method::parse("sqp").unwrap(),
        &p,
        &settings(1),
        &Budget::evaluations(3_000),
        None,
    )
    .unwrap();
    let (x, y) = (r.best_z[0], r.best_z[1]);
    assert!(x + y <= 1.5 + 1e-7, "constraint violated: {}", x + y);
    assert!(
        (r.best_f - best.0).abs() < 1e-6 * (1.0 + best.0),
        "SQP {} vs {}",
        r.best_f,
        best.0
    );
    assert!((x - best.1).abs() < 1e-3, "x = {x}, expected {}", best.1);
}

#[test]
fn every_optimizer_finds_a_knee_fourbar_that_assembles_over_the_whole_range() {
    let sp = synthesis("knee_fourbar.toml");
    let rms_of = |rows: &[centrode::synthesis::PointResult]| {
        (rows.iter().map(|p| p.error.unwrap().powi(2)).sum::<f64>() / rows.len() as f64).sqrt()
    };
    let initial_rms = rms_of(&Evaluator::new(&sp).report(&sp.initial_design()).1[0]);
    for method in Method::all() {
        let r = with_threads(2, || {
            optim::run(method, &sp, &settings(5), &Budget::evaluations(2_500), None)
        })
        .unwrap();
        let mut ev = Evaluator::new(&sp);
        let (f, rows) = ev.report(&r.best_z);
        // The optimizer's value may come from an evaluation with gradient, which computes the
        // centres with their Jacobians (the same centres to rounding, amplified where a
        // centre is far): equal to 1e-10.
        assert!(
            (f - r.best_f).abs() <= 1e-10 * (1.0 + f),
            "{}: reported best {} is the best's objective {f}",
            method.name(),
            r.best_f
        );
        assert!(
            rows[0].iter().all(|p| p.assembled),
            "{}: the best design must assemble at every target",
            method.name()
        );
        let rms = rms_of(&rows[0]);
        // Every method improves on the file's own design; those that converge within this
        // budget reach the best known minimum, 0.113567 mm (docs/results.md: every seed of
        // auto, SQP and the hybrids with L-BFGS).
        assert!(
            rms < initial_rms,
            "{}: RMS {rms} mm, the file's design {initial_rms} mm",
            method.name()
        );
        if ["auto", "sqp", "de+lbfgs", "cmaes+lbfgs"].contains(&method.name().as_str()) {
            assert!(
                (rms - 0.113567).abs() <= 1e-5,
                "{}: RMS {rms} mm",
                method.name()
            );
        }
    }
}

#[test]
fn an_interrupt_stops_every_optimizer_with_its_best_design_so_far() {
    use std::sync::atomic::Ordering;
    let sp = synthesis("knee_fourbar.toml");
    for method in Method::all() {
        let budget = Budget::evaluations(1_000_000);
        budget.interrupt.store(true, Ordering::Relaxed);
        let r = optim::run(method, &sp, &settings(1), &budget, None).unwrap();
        assert_eq!(r.stop, optim::StopReason::Interrupted, "{}", method.name());
        assert!(
            r.evaluations < 1_000,
            "{}: {} evaluations after an interrupt",
            method.name(),
            r.evaluations
        );
        assert!(
            r.best_f.is_finite() && r.evaluations >= 1,
            "{}",
            method.name()
        );
        assert_eq!(r.best_z.len(), sp.n());
    }
}

#[test]
fn the_time_limit_stops_every_optimizer_within_an_evaluation() {
    // Not a speed test: the limit must be checked inside every method (batches of the
    // population methods and line searches included), so a run given 0.05 s stops long before
    // its million evaluations.
    let sp = synthesis("knee_sixbar.toml");
    for method in Method::all() {
        let budget = Budget {
            max_seconds: 0.05,
            ..Budget::evaluations(1_000_000)
        };
        let r = optim::run(method, &sp, &settings(1), &budget, None).unwrap();
        assert_eq!(r.stop, optim::StopReason::TimeBudget, "{}", method.name());
        // Stopped by the limit, not by the count: short of the million evaluations (a count,
        // so no wall time is asserted).
        assert!(
            r.evaluations < 1_000_000,
            "{}: {} evaluations",
            method.name(),
            r.evaluations
        );
        assert!(r.best_f.is_finite(), "{}", method.name());
    }
}

/// Path case 3's four-bar at scale `k` (its points times k, fixed pivots A and B), its coupler
/// point C through the eighteen points times `target`, the crank angle in equal steps of 20
/// degrees from a free start, the bounds +-50 times `bounds`.
fn path_case3_at(k: f64, target: f64, bounds: f64) -> centrode::synthesis::SynthesisProblem {
    use centrode::kinematics::MechanismBuilder;
    use centrode::synthesis::builder::{TargetRequest, Timing};
    let mech = MechanismBuilder::new()
        .fixed("A", 0.0, 0.0)
        .fixed("B", k, 0.0)
        .point("P1", 0.2 * k, 0.0)
        .point("P2", 0.9 * k, 0.8 * k)
        .point("C", 0.3 * k, 0.9 * k)
        .body("ground", ["A", "B"])
        .body("crank", ["A", "P1"])
        .body("coupler", ["P1", "P2", "C"])
        .body("rocker", ["B", "P2"])
        .drive_relative("crank", "ground")
        .build()
        .unwrap();
    let text =
        std::fs::read_to_string(crate::common::problem_path("data/path_case3_points.csv")).unwrap();
    let points: Vec<[f64; 2]> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| {
            let (x, y) = l.split_once(',').unwrap();
            [
                target * x.parse::<f64>().unwrap(),
                target * y.parse::<f64>().unwrap(),
            ]
        })
        .collect();
    let inputs = (0..points.len()).map(|i| 20.0 * i as f64).collect();
    let timing = Timing::Offset {
        inputs,
        offset: None,
        bounds: Some([0.0, 360.0]),
    };
    centrode::synthesis::SynthesisProblem::builder(mech)
        .free(["A", "B", "P1", "P2", "C"])
        .bounds(-50.0 * bounds, 50.0 * bounds)
        .target(TargetRequest::path("C", points, timing).absolute_inputs())
        .build()
        .unwrap()
}

#[test]
fn every_optimizer_ends_within_its_budget_on_extreme_scales() {
    // The mechanism at 1e-45 of its targets' scale (where L-BFGS's arithmetic overflowed and
    // its line search proposed a NaN design, on which the sweep never ended), and the whole
    // problem at 1e-45 and at 1e45.
    let problems = [
        ("mechanism at 1e-45", path_case3_at(1e-45, 1.0, 1.0)),
        ("all at 1e-45", path_case3_at(1e-45, 1e-45, 1e-45)),
        ("all at 1e45", path_case3_at(1e45, 1e45, 1e45)),
    ];
    for (name, sp) in &problems {
        for method in Method::all() {
            let r = with_threads(2, || {
                optim::run(method, sp, &settings(1), &Budget::evaluations(300), None)
            })
            .unwrap();
            let what = format!("{name}, {}", method.name());
            assert!(r.evaluations <= 300, "{what}: {}", r.evaluations);
            assert!(r.best_f.is_finite(), "{what}: {}", r.best_f);
            assert!(r.best_z.iter().all(|v| v.is_finite()), "{what}");
        }
    }
}

/// A problem that sets its budget's interrupt flag at its `at`-th objective evaluation and
/// counts every evaluation (any form: cost, gradient, residuals, penalized), so a test sees
/// how many an optimizer makes after the flag is set.
struct Tripwire<'p, P> {
    inner: &'p P,
    flag: std::sync::Arc<std::sync::atomic::AtomicBool>,
    at: u64,
    count: std::sync::atomic::AtomicU64,
}

struct TripwireEvaluator<'t, E> {
    inner: E,
    flag: &'t std::sync::atomic::AtomicBool,
    at: u64,
    count: &'t std::sync::atomic::AtomicU64,
}

impl<E> TripwireEvaluator<'_, E> {
    fn tick(&self) {
        use std::sync::atomic::Ordering;
        if self.count.fetch_add(1, Ordering::SeqCst) + 1 == self.at {
            self.flag.store(true, Ordering::SeqCst);
        }
    }
}

impl<P: optim::OptimizationProblem> optim::OptimizationProblem for Tripwire<'_, P> {
    type Evaluator<'a>
        = TripwireEvaluator<'a, P::Evaluator<'a>>
    where
        Self: 'a;
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.inner.bounds()
    }
    fn initial(&self) -> Vec<f64> {
        self.inner.initial()
    }
    fn start_box(&self) -> (Vec<f64>, Vec<f64>) {
        self.inner.start_box()
    }
    fn evaluator(&self) -> Self::Evaluator<'_> {
        TripwireEvaluator {
            inner: self.inner.evaluator(),
            flag: &self.flag,
            at: self.at,
            count: &self.count,
        }
    }
}

impl<E: optim::interface::Cost> optim::interface::Cost for TripwireEvaluator<'_, E> {
    fn cost(&mut self, z: &[f64]) -> f64 {
        self.tick();
        self.inner.cost(z)
    }
}

impl<E: optim::interface::Gradient> optim::interface::Gradient for TripwireEvaluator<'_, E> {
    fn cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        self.tick();
        self.inner.cost_and_gradient(z, grad)
    }
}

impl<E: optim::interface::LeastSquares> optim::interface::LeastSquares
    for TripwireEvaluator<'_, E>
{
    fn n_residuals(&self) -> usize {
        self.inner.n_residuals()
    }
    fn residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64 {
        self.tick();
        self.inner.residuals(z, r, jac)
    }
}

impl<E: optim::interface::Constrained> optim::interface::Constrained for TripwireEvaluator<'_, E> {
    fn n_constraints(&self) -> usize {
        self.inner.n_constraints()
    }
    fn constraints(&mut self, z: &[f64], g: &mut [f64], jac: &mut [f64]) {
        self.inner.constraints(z, g, jac)
    }
    fn penalty(&self, g: &[f64]) -> f64 {
        self.inner.penalty(g)
    }
    fn feasibility_tolerance(&self) -> f64 {
        self.inner.feasibility_tolerance()
    }
    fn assembles(&mut self, z: &[f64]) -> bool {
        self.inner.assembles(z)
    }
}

impl<E: optim::interface::Penalty> optim::interface::Penalty for TripwireEvaluator<'_, E> {
    fn penalized_cost(&mut self, z: &[f64]) -> f64 {
        self.tick();
        self.inner.penalized_cost(z)
    }
    fn penalized_cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        self.tick();
        self.inner.penalized_cost_and_gradient(z, grad)
    }
    fn n_penalized_residuals(&self) -> usize {
        self.inner.n_penalized_residuals()
    }
    fn penalized_residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64 {
        self.tick();
        self.inner.penalized_residuals(z, r, jac)
    }
}

#[test]
fn after_an_interrupt_mid_run_every_optimizer_makes_at_most_one_evaluation_per_thread() {
    // The stop is checked before every evaluation, inside batches, line searches and local
    // runs alike: once the flag is set (here by the evaluation that trips it, in the middle of
    // a run), each of the two threads may finish the evaluation it has begun, and the run
    // evaluates nothing more (the final feasibility checks are constraint evaluations, not
    // objective evaluations).
    use std::sync::atomic::{AtomicU64, Ordering};
    let sp = synthesis("knee_sixbar.toml");
    for method in Method::all() {
        for at in [1, 37, 400] {
            let budget = Budget::evaluations(1_000_000);
            let wire = Tripwire {
                inner: &sp,
                flag: budget.interrupt.clone(),
                at,
                count: AtomicU64::new(0),
            };
            let r =
                with_threads(2, || optim::run(method, &wire, &settings(1), &budget, None)).unwrap();
            let made = wire.count.load(Ordering::SeqCst);
            assert_eq!(
                r.stop,
                optim::StopReason::Interrupted,
                "{} at {at}",
                method.name()
            );
            assert!(
                made <= at + 1,
                "{} tripped at evaluation {at}: {made} evaluations in all",
                method.name()
            );
            assert_eq!(
                r.evaluations,
                made,
                "{}: the run counts what it made",
                method.name()
            );
            assert!(r.best_f.is_finite(), "{}", method.name());
        }
    }
}

#[test]
fn a_batch_stopped_by_its_interrupt_returns_nothing_and_one_not_stopped_every_value() {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let sp = synthesis("knee_fourbar.toml");
    let cands = sp.perturbed_designs(300, 0.02, 7);
    let all = centrode::synthesis::objectives(&sp, &cands);
    let running = Arc::new(AtomicBool::new(false));
    let until = with_threads(2, || {
        centrode::synthesis::objectives_until(&sp, &cands, running.clone())
    });
    assert_eq!(
        until.as_deref(),
        Some(&all[..]),
        "the same values when not stopped"
    );
    let stopped = Arc::new(AtomicBool::new(true));
    assert_eq!(
        with_threads(2, || centrode::synthesis::objectives_until(
            &sp, &cands, stopped
        )),
        None
    );
}
