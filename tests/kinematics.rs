//! Position analysis: initial configuration, closed-form four-bar, limit positions, branch
//! tracking, rigidity of bodies with many points, relative drivers, robustness.

use centrode::kinematics::sweep::{Sweep, Sweeper};
use centrode::numeric::planar::{cross, point, rotate, Vec2};

use crate::common::{
    degrees, fourbar_ad, fourbar_with_b, limited_sixbar, load, load_request, mech, mech_request,
    scaled, Rng,
};

fn sweep(m: &centrode::Mechanism, phis: &[f64]) -> Sweep {
    let mut s = Sweeper::new(m);
    let mut out = Sweep::default();
    s.run(phis, &mut out);
    out
}

#[test]
fn phi_zero_gives_the_initial_configuration() {
    for name in ["paper_fourbar.toml", "paper_sixbar.toml"] {
        let m = load(name);
        let phis = [0.3, 0.0, -0.2];
        let s = sweep(&m, &phis);
        assert!(s.assembled[1]);
        let x0 = m.initial_coordinates();
        for (a, b) in s.pose(1).iter().zip(&x0) {
            assert_eq!(a, b, "{name}: phi = 0 must return the initial pose exactly");
        }
    }
}

/// P1 on the circle (A, r1) and on the circle (B - R(phi) d0, r2): the two intersections.
fn closed_form(phi: f64, a: Vec2, b: Vec2, r1: f64, r2: f64, d0: Vec2) -> Option<[Vec2; 2]> {
    let c = b - rotate(phi, d0);
    let d = (c - a).norm();
    if d > r1 + r2 || d < (r1 - r2).abs() {
        return None;
    }
    let along = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d);
    let h = (r1 * r1 - along * along).max(0.0).sqrt();
    let u = (c - a) / d;
    let n = Vec2::new(-u.y, u.x);
    Some([a + along * u + h * n, a + along * u - h * n])
}

#[test]
fn paper_fourbar_matches_closed_form_circle_intersection() {
    let m = load("paper_fourbar.toml");
    let phis = degrees(-180.0, 180.0, 1.0);
    let s = sweep(&m, &phis);
    let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(3.0, 0.0));
    let (p1, p2) = (Vec2::new(0.0, 2.5), Vec2::new(2.0, 2.5));
    let (r1, r2, d0) = ((p1 - a).norm(), (p2 - b).norm(), p2 - p1);
    // The branch: the side of the line A -> C on which P1 lies, from the initial pose.
    let side0 = cross(b - d0 - a, p1 - a).signum();
    for (k, &phi) in phis.iter().enumerate() {
        let sols =
            closed_form(phi, a, b, r1, r2, d0).expect("the paper's four-bar always assembles");
        let c = b - rotate(phi, d0);
        let p1_exact = if cross(c - a, sols[0] - a).signum() == side0 {
            sols[0]
        } else {
            sols[1]
        };
        let p2_exact = p1_exact + rotate(phi, d0);
        assert!(s.assembled[k]);
        let x = s.pose(k);
        let err = (point(x, 2) - p1_exact)
            .norm()
            .max((point(x, 3) - p2_exact).norm());
        assert!(err < 1e-10, "phi = {} deg: error {err}", phi.to_degrees());
    }
}

#[test]
fn limit_fourbar_assembles_only_between_its_limits() {
    let (m, req) = mech_request(&fourbar_with_b(
        10.0,
        "{ from = -180.0, to = 180.0, step = 1.0 }",
    ));
    let phis = req.phi.clone();
    let s = sweep(&m, &phis);
    let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0));
    let (r1, r2, d0) = (2.5, (Vec2::new(2.0, 2.5) - b).norm(), Vec2::new(2.0, 0.0));
    let mut n_out = 0;
    for (k, &phi) in phis.iter().enumerate() {
        let exists = closed_form(phi, a, b, r1, r2, d0).is_some();
        assert_eq!(s.assembled[k], exists, "phi = {} deg", phi.to_degrees());
        assert!(s.residual[k].is_finite());
        assert!(s.pose(k).iter().all(|v| v.is_finite()));
        if !exists {
            n_out += 1;
            assert!(
                s.residual[k] > 0.0,
                "phi = {} deg: residual {}",
                phi.to_degrees(),
                s.residual[k]
            );
        }
    }
    assert!(
        n_out > 100,
        "the limits are near +-111 deg, {n_out} inputs beyond"
    );
}

#[test]
fn coarse_steps_land_on_the_same_branch_as_fine_steps() {
    for name in ["paper_fourbar.toml", "paper_sixbar.toml"] {
        let m = load(name);
        let fine = sweep(&m, &degrees(-180.0, 180.0, 1.0));
        let coarse_phis = degrees(-180.0, 180.0, 45.0);
        let coarse = sweep(&m, &coarse_phis);
        for (k, _) in coarse_phis.iter().enumerate() {
            let kf = k * 45;
            let err = coarse
                .pose(k)
                .iter()
                .zip(fine.pose(kf))
                .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
            assert!(err < 1e-9, "{name}: pose {k} differs by {err}");
        }
    }
}

#[test]
fn paper_mechanisms_assemble_over_a_full_revolution() {
    for name in ["paper_fourbar.toml", "paper_sixbar.toml"] {
        let (m, req) = load_request(name);
        let s = sweep(&m, &req.phi);
        assert_eq!(s.len(), 361);
        assert!(s.assembled.iter().all(|&a| a), "{name}");
        // -180 and +180 are the same input, reached from both sides of the revolution.
        let err = s
            .pose(0)
            .iter()
            .zip(s.pose(360))
            .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
        assert!(err < 1e-9, "{name}: the revolution does not close ({err})");
    }
}

#[test]
fn a_body_with_four_points_stays_rigid() {
    let m = mech(
        r#"
[points]
A  = { x = 0.0, y = 0.0, fixed = true }
B  = { x = 3.0, y = 0.0, fixed = true }
P1 = { x = 0.0, y = 1.0 }
P2 = { x = 2.0, y = 2.5 }
C  = { x = 1.0, y = 4.0 }
D  = { x = 2.5, y = 3.5 }
[bodies]
ground = ["A", "B"]
crank = ["A", "P1"]
coupler = ["P1", "P2", "C", "D"]
rocker = ["B", "P2"]
[driver]
body = "crank"
relative_to = "ground"
"#,
    );
    let phis = degrees(-180.0, 180.0, 5.0);
    let s = sweep(&m, &phis);
    let x0 = m.initial_coordinates();
    let ids = [2, 3, 4, 5];
    for k in 0..phis.len() {
        assert!(s.assembled[k]);
        let x = s.pose(k);
        for a in 0..4 {
            for b in a + 1..4 {
                let d = (point(x, ids[a]) - point(x, ids[b])).norm();
                let d0 = (point(&x0, ids[a]) - point(&x0, ids[b])).norm();
                assert!(
                    (d - d0).abs() < 1e-10,
                    "distance {a}-{b} changed by {}",
                    d - d0
                );
                for c in b + 1..4 {
                    let area = cross(
                        point(x, ids[b]) - point(x, ids[a]),
                        point(x, ids[c]) - point(x, ids[a]),
                    );
                    let area0 = cross(
                        point(&x0, ids[b]) - point(&x0, ids[a]),
                        point(&x0, ids[c]) - point(&x0, ids[a]),
                    );
                    assert!(
                        (area - area0).abs() < 1e-9,
                        "triangle {a}{b}{c} flipped or deformed"
                    );
                }
            }
        }
        // The crank turns by phi.
        let ang = point(x, 2).y.atan2(point(x, 2).x) - 1f64.atan2(0.0);
        let diff = (ang - phis[k] + 3.0 * std::f64::consts::PI)
            .rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        assert!(diff.abs() < 1e-10, "crank angle off by {diff}");
    }
}

#[test]
fn relative_driver_turns_one_moving_body_against_another() {
    let text = std::fs::read_to_string(crate::common::problem_path("paper_sixbar.toml")).unwrap();
    let text = text.replace(
        "segment = [\"P3\", \"P4\"]",
        "body = \"link6\"\nrelative_to = \"link4\"",
    );
    let m = mech(&text);
    let phis = degrees(-20.0, 20.0, 2.0);
    let s = sweep(&m, &phis);
    let x0 = m.initial_coordinates();
    let ang = |x: &[f64], i: usize, j: usize| {
        let d = point(x, j) - point(x, i);
        d.y.atan2(d.x)
    };
    // link6 base pair (P3, P4) = points 4, 5; link4 base pair (B, P2) = points 1, 3.
    let rel0 = ang(&x0, 4, 5) - ang(&x0, 1, 3);
    for k in 0..phis.len() {
        assert!(s.assembled[k], "phi = {}", phis[k]);
        let rel = ang(s.pose(k), 4, 5) - ang(s.pose(k), 1, 3) - rel0;
        let diff = (rel - phis[k] + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        assert!(diff.abs() < 1e-10, "relative rotation off by {diff}");
    }
}

#[test]
fn no_closed_form_step_is_rejected_walking_to_a_limit_either_way() {
    // The closed form locates a limit ahead before it steps there, walking up or down: every
    // shipped problem over its inputs forward and reversed, and the limited six-bar from 0 over
    // two turns each way in steps of 0.5 and 2 degrees, with no closed-form step rejected.
    let names = crate::common::shipped_names();
    let mut walks: Vec<(String, centrode::Mechanism, Vec<f64>)> = Vec::new();
    for name in &names {
        let (m, r) = load_request(name);
        let mut down = r.phi.clone();
        down.reverse();
        walks.push((format!("{name} forward"), m.clone(), r.phi));
        walks.push((format!("{name} reversed"), m, down));
    }
    for step in [0.5, 2.0, -0.5, -2.0] {
        let n = (720.0 / f64::abs(step)) as usize;
        let phis = (0..n).map(|k| f64::to_radians(k as f64 * step)).collect();
        walks.push((format!("limited six-bar by {step}"), limited_sixbar(), phis));
    }
    let mut steps = 0;
    for (what, m, phis) in &walks {
        let mut sweeper = Sweeper::new(m);
        let mut out = Sweep::default();
        sweeper.run(phis, &mut out);
        let stats = sweeper.stats();
        assert_eq!(stats.rejected, 0, "{what}: {stats:?}");
        steps += stats.closed_form_steps;
    }
    assert!(
        walks.len() >= 40 && steps > 10_000,
        "{steps} closed-form steps"
    );
}

#[test]
fn regression_guard_the_relative_knee_six_bar_hands_over_between_plans_in_closed_form() {
    // Driven relative to a moving body, the knee six-bar's closed form has two plans and hands
    // over between them where one nears its limit, the new plan's loop angle started from the
    // first-order prediction theta + (dtheta / dphi) dphi. Measured: the general solver takes
    // 18 of 1439 steps at 0.25 degrees and 5 of 359 at 1 degree (a guard: more is a
    // regression in the hand-over, which still gives the same poses through the general
    // solver).
    let text = std::fs::read_to_string(crate::common::problem_path("knee_sixbar.toml"))
        .unwrap()
        .replace(
            "relative_to = \"link1\"\n\n[analysis]",
            "relative_to = \"link4\"\n\n[analysis]",
        );
    let m = mech(&text);
    for (step, most) in [(0.25, 18), (1.0, 5)] {
        let n = (360.0 / step) as usize;
        let phis: Vec<f64> = (0..n)
            .map(|k| f64::to_radians(k as f64 * step - 180.0))
            .collect();
        let mut sweeper = Sweeper::new(&m);
        let mut out = Sweep::default();
        sweeper.run(&phis, &mut out);
        let stats = sweeper.stats();
        assert!(
            out.assembled.iter().all(|&a| a),
            "by {step} degrees: not assembled everywhere"
        );
        assert!(
            stats.steps - stats.closed_form_steps <= most,
            "by {step} degrees: {stats:?}"
        );
    }
}

#[test]
fn random_designs_give_finite_results() {
    let mut rng = Rng::new(0x9e3779b97f4a7c15);
    let base = load("paper_sixbar.toml");
    let phis = degrees(-180.0, 180.0, 10.0);
    let mut sweeper = Sweeper::new(&base);
    let mut out = Sweep::default();
    for _ in 0..40 {
        let x0: Vec<f64> = (0..base.n_x()).map(|_| rng.uniform(-30.0, 30.0)).collect();
        sweeper.set_design(&x0);
        sweeper.run(&phis, &mut out);
        assert!(out
            .x
            .iter()
            .chain(&out.xdot)
            .chain(&out.residual)
            .all(|v| v.is_finite()));
        assert!(out.residual.iter().all(|&r| r >= 0.0));
        let k0 = phis.iter().position(|&p| p == 0.0).unwrap();
        assert!(out.assembled[k0]);
    }
}

#[test]
fn a_single_large_step_does_not_jump_over_the_limit() {
    // Asked straight for 150 degrees, the sweep must find the limit near 111 degrees on the
    // way and report 150 as not assembled, not land on some other solution.
    let (m, req) = mech_request(&fourbar_with_b(10.0, "[150.0, -150.0, 100.0]"));
    let s = sweep(&m, &req.phi);
    assert_eq!(s.assembled, vec![false, false, true]);
    assert!(s.residual[0] > 0.0 && s.residual[1] > 0.0);
}

#[test]
fn closed_form_dyads_agree_with_the_general_solver() {
    use centrode::kinematics::icr::IcrSolver;
    // A crank-driven four-bar whose coupler carries two more points: driven segment, dyad
    // and rigid attachment.
    let crank = std::fs::read_to_string(crate::common::problem_path("paper_fourbar.toml"))
        .unwrap()
        .replace(
            "segment = [\"P1\", \"P2\"]",
            "body = \"link2\"\nrelative_to = \"link1\"",
        )
        .replace("P1 = { x = 0.0, y = 2.5 }", "P1 = { x = 0.0, y = 1.0 }")
        .replace(
            "P2 = { x = 2.0, y = 2.5 }",
            "P2 = { x = 2.0, y = 2.5 }\nC = { x = 1.0, y = 4.0 }\nD = { x = 2.5, y = 3.5 }",
        )
        .replace(
            "link3 = [\"P1\", \"P2\"]",
            "link3 = [\"P1\", \"P2\", \"C\", \"D\"]",
        );
    // The six-bar driven by the rotation of link 6 relative to the moving link 3: a loop
    // closure whose leftover equation is the relative angle, not a distance.
    let relative = std::fs::read_to_string(crate::common::problem_path("paper_sixbar.toml"))
        .unwrap()
        .replace(
            "segment = [\"P3\", \"P4\"]",
            "body = \"link6\"\nrelative_to = \"link3\"",
        );
    let cases = [
        load("paper_fourbar.toml"),
        mech(&crank),
        load("paper_sixbar.toml"),
        mech(&relative),
    ];
    for (c, m) in cases.iter().enumerate() {
        let phis = degrees(-180.0, 180.0, 1.0);
        let mut fast = Sweeper::new(m);
        let mut general = Sweeper::new(m);
        general.without_closed_form();
        let plan = fast
            .closed_form_plans()
            .first()
            .expect("a closed-form plan");
        // The six-bars need the one-parameter loop closure, with alternative virtual inputs.
        assert_eq!(plan.has_closure(), c >= 2, "case {c}");
        if c >= 2 {
            assert!(
                fast.closed_form_plans().len() >= 2,
                "case {c}: {} plans",
                fast.closed_form_plans().len()
            );
        }
        let (mut a, mut b) = (Sweep::default(), Sweep::default());
        fast.run(&phis, &mut a);
        general.run(&phis, &mut b);
        assert!(
            fast.stats().closed_form_steps > 300,
            "case {c}: {} closed-form steps",
            fast.stats().closed_form_steps
        );
        assert_eq!(a.assembled, b.assembled);
        let mut icr = IcrSolver::new(m);
        let length = fast.solver.length;
        for k in 0..phis.len() {
            let dx = a
                .pose(k)
                .iter()
                .zip(b.pose(k))
                .fold(0.0f64, |e, (p, q)| e.max((p - q).abs()));
            assert!(
                dx < 1e-12 * length.max(1.0),
                "case {c}, input {k}: positions differ by {dx}"
            );
            let dv = a
                .velocity(k)
                .iter()
                .zip(b.velocity(k))
                .fold(0.0f64, |e, (p, q)| e.max((p - q).abs()));
            assert!(
                dv < 1e-9 * length.max(1.0),
                "case {c}, input {k}: velocities differ by {dv}"
            );
            let n = m.bodies.len();
            for i in 0..n {
                for j in i + 1..n {
                    icr.kennedy(a.pose(k), length);
                    let ha = icr.kennedy_homogeneous(i, j).unwrap();
                    icr.kennedy(b.pose(k), length);
                    let hb = icr.kennedy_homogeneous(i, j).unwrap();
                    let d = (ha - hb).norm().min((ha + hb).norm());
                    assert!(
                        d < 1e-9,
                        "case {c}, input {k}: centre ({i}, {j}) differs by {d}"
                    );
                }
            }
        }
    }
}

#[test]
fn loop_closure_hands_over_at_the_limit_positions_of_a_six_bar() {
    // With P5 moved the paper's six-bar no longer turns round: the closed form must find
    // the same branch ends as the general solver and agree with it wherever it assembles.
    let m = limited_sixbar();
    let phis = degrees(-180.0, 180.0, 1.0);
    let mut fast = Sweeper::new(&m);
    let mut general = Sweeper::new(&m);
    general.without_closed_form();
    let (mut a, mut b) = (Sweep::default(), Sweep::default());
    fast.run(&phis, &mut a);
    general.run(&phis, &mut b);
    let assembled = a.assembled.iter().filter(|&&x| x).count();
    assert!(
        assembled > 100 && assembled < phis.len(),
        "{assembled} inputs assemble: the variant must have limit positions"
    );
    assert_eq!(a.assembled, b.assembled);
    assert!(
        fast.stats().closed_form_steps > 150,
        "{} of {} steps in closed form",
        fast.stats().closed_form_steps,
        fast.stats().steps
    );
    let length = fast.solver.length;
    for k in (0..phis.len()).filter(|&k| a.assembled[k]) {
        let dx = a
            .pose(k)
            .iter()
            .zip(b.pose(k))
            .fold(0.0f64, |e, (p, q)| e.max((p - q).abs()));
        assert!(dx < 1e-12 * length, "input {k}: positions differ by {dx}");
    }
}

#[test]
fn batch_closed_form_equals_the_step_by_step_sweep() {
    // Without a loop closure the sweep evaluates every input in closed form up front and
    // accepts the poses in order under the conditions of a single closed-form step: the result
    // must be the step-by-step sweep's, bit for bit, also where it hands over to the general
    // solver (limit positions, large input gaps, designs that do not assemble).
    let mut inputs = degrees(-180.0, 180.0, 1.0);
    // Unordered, with repeats, zero twice and gaps larger than the largest step.
    let mut scattered: Vec<f64> = [0.0, 50.0, -3.0, 0.0, 7.5, 7.5, -120.0, 33.3, 170.0, -1.0]
        .iter()
        .map(|d: &f64| d.to_radians())
        .collect();
    scattered.extend(degrees(60.0, 90.0, 0.25));
    // Fine steps from 0 to beyond the limit near 111.11 degrees of `limited`: the dyad margin
    // decides there where the closed form hands over.
    let fine = degrees(0.0, 112.0, 0.005);
    let limited = mech(&fourbar_with_b(10.0, "[0.0]"));
    let mut rng = Rng::new(0x2545_f491_4f6c_dd1d);
    let mut cases = vec![
        (load("paper_fourbar.toml"), None),
        (limited.clone(), None),
        (load("knee_fourbar.toml"), None),
    ];
    for _ in 0..30 {
        let base = load("paper_fourbar.toml");
        let x0: Vec<f64> = (0..base.n_x()).map(|_| rng.uniform(-5.0, 5.0)).collect();
        cases.push((base, Some(x0)));
    }
    inputs.extend_from_slice(&scattered);
    let mut handed_over = 0;
    for (c, (m, design)) in cases.iter().enumerate() {
        for phis in [&inputs, &scattered, &fine] {
            let mut batch = Sweeper::new(m);
            let mut steps = Sweeper::new(m);
            steps.settings.batch_closed_form = false;
            assert!(
                batch
                    .closed_form_plans()
                    .first()
                    .is_some_and(|p| !p.has_closure()),
                "case {c}: a plan without closure"
            );
            if let Some(x0) = design {
                batch.set_design(x0);
                steps.set_design(x0);
            }
            let (mut a, mut b) = (Sweep::default(), Sweep::default());
            batch.run(phis, &mut a);
            steps.run(phis, &mut b);
            assert_eq!(a, b, "case {c}");
            assert_eq!(
                (
                    batch.stats().steps,
                    batch.stats().closed_form_steps,
                    batch.stats().rejected
                ),
                (
                    steps.stats().steps,
                    steps.stats().closed_form_steps,
                    steps.stats().rejected
                ),
                "case {c}"
            );
            if batch.stats().closed_form_steps < batch.stats().steps {
                handed_over += 1;
            }
        }
    }
    // The cases must exercise the hand-over to the general solver.
    assert!(handed_over >= 5, "{handed_over} sweeps handed over");
}

/// The crank-rocker A(0,0)-B-C-D(4,0) with crank 1, coupler 3 and rocker sqrt(12.8), driven
/// by its rocker from the pose where crank and coupler are stretched out (B = (0.6, 0.8),
/// C = (2.4, 3.2)); the other limit, folded (|AC| = 2), has C = (0.9, sqrt(3.19)) and
/// B = -C / 2.
fn toggle_rocker() -> String {
    fourbar_ad((0.6, 0.8), (2.4, 3.2), ["D", "C"], "[30.0]")
}

#[test]
fn the_fold_solver_finds_a_limit_position_from_a_pose_before_it() {
    use centrode::kinematics::constraints::ConstraintSet;
    use centrode::kinematics::fold::FoldSolver;
    let base = mech(&toggle_rocker());
    let c_fold = Vec2::new(0.9, 3.19f64.sqrt());
    let limit = (c_fold.y.atan2(c_fold.x - 4.0) - 3.2f64.atan2(-1.6)).to_degrees();
    for start_deg in [30.0, 33.0, 33.4] {
        // Scaled by a power of two every length is exact: the extended system, scaled by the
        // length, takes the same Newton steps in any unit.
        let mut counts = Vec::new();
        for k in [1.0, 2f64.powi(-20), 2f64.powi(20)] {
            let m = scaled(&base, k);
            let cs = ConstraintSet::new(&m);
            let x0 = m.initial_coordinates();
            let s = sweep(&m, &[f64::to_radians(start_deg)]);
            assert!(s.assembled[0]);
            let mut x = s.pose(0).to_vec();
            // The null direction estimated by the tangent, per moving coordinate.
            let v0: Vec<f64> = m
                .moving
                .iter()
                .flat_map(|&p| [s.velocity(0)[2 * p], s.velocity(0)[2 * p + 1]])
                .collect();
            let mut fold = FoldSolver::new(&cs);
            let phi = fold
                .locate(
                    &cs,
                    &x0,
                    &mut x,
                    start_deg.to_radians(),
                    &v0,
                    m.length_scale(),
                )
                .expect("the fold is found");
            counts.push(fold.iterations());
            // The null direction found is the kernel of Phi_q at the fold (its right singular
            // vector of the least singular value, from nalgebra's SVD): cosine 1 with it,
            // 0 with the next one.
            let n = cs.n_q;
            let (mut r, mut jac) = (vec![0.0; n], vec![0.0; n * n]);
            cs.residual_and_jacobian(&x, &x0, phi, &mut r, &mut jac);
            let svd = nalgebra::DMatrix::from_row_slice(n, n, &jac).svd(false, true);
            let vt = svd.v_t.expect("V^T asked for");
            let order = {
                let mut o: Vec<usize> = (0..n).collect();
                o.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
                o
            };
            let row = |i: usize| -> Vec<f64> { (0..n).map(|c| vt[(i, c)]).collect() };
            let (kernel, next) = (
                fold.null_cosine(&row(order[0])),
                fold.null_cosine(&row(order[1])),
            );
            assert!(
                (kernel - 1.0).abs() < 1e-9 && next < 1e-6,
                "from {start_deg}, scaled by {k:e}: cosines {kernel} and {next}"
            );
            assert!(
                (phi.to_degrees() - limit).abs() < 1e-9,
                "from {start_deg}, scaled by {k:e}: {} vs {limit}",
                phi.to_degrees()
            );
            let c = point(&x, 3) / k;
            let b = point(&x, 2) / k;
            assert!((c - c_fold).norm() < 1e-9, "C at the fold: {c:?}");
            // Folded: the coupler over the crank, A between B and C at distance 1 from B.
            assert!((b + c_fold / 2.0).norm() < 1e-9, "B at the fold: {b:?}");
        }
        // Newton on the extended system converges quadratically: 7, 6 and 5 evaluations from
        // 30, 33 and 33.4 degrees (an inexact Jacobian of the system converges, slower).
        assert!(
            counts[0] <= 7 && counts.iter().all(|&c| c == counts[0]),
            "from {start_deg}: {counts:?} Newton iterations at scales 1, 2^-20, 2^20"
        );
    }
}

#[test]
fn the_closed_form_finds_a_dyad_limit_where_the_fold_solver_does() {
    // The toggle rocker's folded limit (|AC| = 2, C and B known exactly), located by the
    // plan's regula falsi on the dyad margin from poses before it.
    let m = mech(&toggle_rocker());
    let c_fold = Vec2::new(0.9, 3.19f64.sqrt());
    let limit = (c_fold.y.atan2(c_fold.x - 4.0) - 3.2f64.atan2(-1.6)).to_degrees();
    let plan = Sweeper::new(&m).closed_form_plans()[0].clone();
    assert!(!plan.has_closure());
    for start_deg in [30.0, 33.0, 33.4] {
        let s = sweep(&m, &[f64::to_radians(start_deg)]);
        let mut x = s.pose(0).to_vec();
        let reach = 10f64.to_radians();
        let phi = plan
            .dyad_limit(start_deg.to_radians(), reach, &mut x)
            .expect("the limit is found");
        assert!(
            (phi.to_degrees() - limit).abs() < 1e-10,
            "from {start_deg}: {} vs {limit}",
            phi.to_degrees()
        );
        // The pose on the assembled side of the bracket: near a limit the pose moves with the
        // square root of the input, so an input within 1e-14 places it within about 1e-7.
        assert!(
            (point(&x, 3) - c_fold).norm() < 1e-6,
            "C: {:?}",
            point(&x, 3)
        );
        assert!(
            (point(&x, 2) + c_fold / 2.0).norm() < 1e-6,
            "B: {:?}",
            point(&x, 2)
        );
        // Not within a reach that ends before it, nor behind.
        let short = (limit - start_deg - 0.01).to_radians();
        assert_eq!(plan.dyad_limit(start_deg.to_radians(), short, &mut x), None);
        assert_eq!(
            plan.dyad_limit(start_deg.to_radians(), -reach, &mut x),
            None
        );
    }
}

#[test]
fn the_closed_form_finds_a_loop_closure_fold_where_the_fold_solver_does() {
    // The paper's six-bar with P5 moved has limit positions, and its closed form a loop
    // closure: at the last input before each gap of a 1-degree sweep, the fold of the plan
    // in use (along its virtual input) must be the extended system's (Moore-Spence) fold.
    use centrode::kinematics::constraints::ConstraintSet;
    use centrode::kinematics::fold::FoldSolver;
    let m = limited_sixbar();
    let phis = degrees(-180.0, 180.0, 1.0);
    let s = sweep(&m, &phis);
    let sweeper = Sweeper::new(&m);
    let cs = ConstraintSet::new(&m);
    let x0 = m.initial_coordinates();
    let length = m.length_scale();
    let mut found = 0;
    for k in 0..phis.len() - 1 {
        // The branch ends between input k and the next one in the walk's direction.
        let dir = if phis[k] >= 0.0 { 1.0 } else { -1.0 };
        let next = if dir > 0.0 { k + 1 } else { k.wrapping_sub(1) };
        if next >= phis.len() || !s.assembled[k] || s.assembled[next] {
            continue;
        }
        let v0: Vec<f64> = m
            .moving
            .iter()
            .flat_map(|&p| [s.velocity(k)[2 * p], s.velocity(k)[2 * p + 1]])
            .collect();
        let mut x_ref = s.pose(k).to_vec();
        let reference = FoldSolver::new(&cs)
            .locate(&cs, &x0, &mut x_ref, phis[k], &v0, length)
            .expect("the extended system finds the fold");
        for plan in sweeper
            .closed_form_plans()
            .iter()
            .filter(|p| p.has_closure())
        {
            let mut plan = plan.clone();
            plan.read_sides(s.pose(k));
            let Some((theta, _)) = plan.parameter(s.pose(k), s.velocity(k), 0.0) else {
                continue;
            };
            let mut x = s.pose(k).to_vec();
            let (mut xp, mut xt) = (vec![0.0; x.len()], vec![0.0; x.len()]);
            let reach = dir * 2f64.to_radians();
            let Some(phi_f) =
                plan.closure_fold(&x0, phis[k], theta, reach, length, &mut x, &mut xp, &mut xt)
            else {
                continue;
            };
            assert!(
                (phi_f - reference).abs() < 1e-11,
                "input {k}: {phi_f} vs {reference}"
            );
            let dx = x
                .iter()
                .zip(&x_ref)
                .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
            assert!(dx < 1e-7 * length, "input {k}: poses differ by {dx}");
            found += 1;
        }
    }
    assert!(found >= 2, "{found} folds located in closed form");
}

#[test]
fn a_closest_configuration_continued_with_newton_steps_is_the_same_minimum_sooner() {
    use centrode::kinematics::constraints::ConstraintSet;
    use centrode::kinematics::position::{LmStart, PositionSolver, SolverSettings};
    // The paper's four-bar with B at 8 (not Grashof: 2 + 8 > 2.5 + 6.5): turned by 150 to
    // 170 degrees the coupler cannot assemble; the closest configuration moves with the input.
    let m = mech(&fourbar_with_b(8.0, "[0.0]"));
    let cs = ConstraintSet::new(&m);
    let x0 = m.initial_coordinates();
    let mut solver = PositionSolver::new(&cs, m.length_scale(), SolverSettings::default());
    let mut x = x0.clone();
    let first = solver.levenberg_marquardt(&cs, &mut x, &x0, 150f64.to_radians());
    assert!(!first.assembled() && first.residual > 1e-3, "{first:?}");
    let (mut plain_its, mut warm_its) = (0, 0);
    let mut lambda = first.lambda;
    let (mut xa, mut xb) = (x.clone(), x.clone());
    for deg in [155.0, 160.0, 165.0, 170.0] {
        let phi = f64::to_radians(deg);
        let plain = solver.levenberg_marquardt(&cs, &mut xa, &x0, phi);
        let start = LmStart {
            second_order: true,
            lambda: Some(lambda),
        };
        let warm = solver.levenberg_marquardt_from(&cs, &mut xb, &x0, phi, start);
        lambda = warm.lambda;
        assert!(!plain.assembled() && !warm.assembled());
        assert!(
            (plain.residual - warm.residual).abs() <= 1e-9 * plain.residual,
            "{deg} deg: {plain:?} vs {warm:?}"
        );
        plain_its += plain.iterations;
        warm_its += warm.iterations;
    }
    assert!(
        warm_its < plain_its,
        "warm {warm_its} vs plain {plain_its} iterations"
    );
    // A guard of the solver's efficiency, counted (10, 28 and 16 iterations here): the
    // damping's start, the gain ratio, the round-off floor and the line search along the
    // quartic change how fast it gets there, not where.
    assert!(
        first.iterations <= 10 && plain_its <= 28 && warm_its <= 16,
        "{} first, {plain_its} plain, {warm_its} warm iterations",
        first.iterations
    );
    assert!(
        lambda > 0.0 && lambda.is_finite(),
        "the damping handed on: {lambda}"
    );
}

#[test]
fn levenberg_marquardt_takes_the_same_steps_in_any_unit_of_length() {
    use centrode::kinematics::constraints::ConstraintSet;
    use centrode::kinematics::position::{LmOutcome, PositionSolver, SolverSettings};
    // Every tolerance, the damping and the round-off floor are relative to the length scale or
    // to H; scaled by a power of two every length is exact, so each step must be the same:
    // the iterations, the stop and the damping handed on, the residual scaled by k^4. Cases:
    // the non-Grashof four-bar where it cannot assemble (150 to 170 degrees, a minimum with
    // Phi != 0) and where it can (from its initial pose, far), the paper's six-bar far away.
    let cases = [
        (
            mech(&fourbar_with_b(8.0, "[0.0]")),
            vec![150.0, 160.0, 170.0, 60.0],
        ),
        (load("paper_sixbar.toml"), vec![90.0, 200.0]),
        (mech(&toggle_rocker()), vec![33.49, 33.5, 33.6, 40.0]),
    ];
    let solve = |m: &centrode::Mechanism, deg: f64| -> LmOutcome {
        let cs = ConstraintSet::new(m);
        let x0 = m.initial_coordinates();
        let mut solver = PositionSolver::new(&cs, m.length_scale(), SolverSettings::default());
        let mut x = x0.clone();
        solver.levenberg_marquardt(&cs, &mut x, &x0, deg.to_radians())
    };
    let mut minima = 0;
    for (m, inputs) in &cases {
        for &deg in inputs {
            let base = solve(m, deg);
            minima += !base.assembled() as usize;
            for k in [2f64.powi(-30), 2f64.powi(30)] {
                let other = solve(&scaled(m, k), deg);
                let same = other.iterations == base.iterations
                    && other.stop == base.stop
                    && other.lambda == base.lambda
                    && (other.residual / k.powi(4) - base.residual).abs()
                        <= 1e-12 * base.residual.max(1e-300);
                assert!(same, "{deg} deg scaled by {k:e}: {other:?} vs {base:?}");
            }
        }
    }
    assert!(minima >= 3, "{minima} closest configurations compared");
}

#[test]
fn from_a_nearby_pose_levenberg_marquardt_converges_like_newton() {
    use centrode::kinematics::constraints::ConstraintSet;
    use centrode::kinematics::position::{PositionSolver, SolverSettings};
    // Started a few thousandths of the length from an assembly the damping (a thousandth of
    // H's mean diagonal at first, divided by 10 after each good step) is negligible, so LM
    // converges quadratically like Newton from the same start, and hands on less damping
    // than it started with.
    let mut rng = Rng::new(7);
    let mut compared = 0;
    for name in ["paper_sixbar.toml", "knee_sixbar.toml", "knee_fourbar.toml"] {
        let m = load(name);
        let cs = ConstraintSet::new(&m);
        let x0 = m.initial_coordinates();
        let l = m.length_scale();
        let settings = SolverSettings::default();
        let mut solver = PositionSolver::new(&cs, l, settings);
        for deg in [5.0, 15.0, 25.0] {
            let s = sweep(&m, &[f64::to_radians(deg)]);
            if !s.assembled[0] {
                continue;
            }
            let mut start = s.pose(0).to_vec();
            for &p in &m.moving {
                start[2 * p] += 3e-3 * l * rng.uniform(-1.0, 1.0);
                start[2 * p + 1] += 3e-3 * l * rng.uniform(-1.0, 1.0);
            }
            let mut xn = start.clone();
            let newton = solver.newton(&cs, &mut xn, &x0, deg.to_radians(), 50);
            let mut xl = start.clone();
            let lm = solver.levenberg_marquardt(&cs, &mut xl, &x0, deg.to_radians());
            assert!(newton.converged && lm.assembled(), "{name} {deg} deg");
            assert!(
                lm.iterations <= newton.iterations + 1,
                "{name} {deg} deg: {} LM iterations, {} Newton corrections",
                lm.iterations,
                newton.iterations
            );
            assert!(
                lm.lambda < settings.lambda_initial,
                "{name} {deg} deg: damping handed on {} from {}",
                lm.lambda,
                settings.lambda_initial
            );
            compared += 1;
        }
    }
    assert!(compared >= 6, "{compared} starts compared");
}

#[test]
fn regression_guard_levenberg_marquardt_from_the_initial_pose_and_continued() {
    use centrode::kinematics::constraints::ConstraintSet;
    use centrode::kinematics::position::{LmStart, PositionSolver, SolverSettings};
    // Every shipped problem driven by an angle, solved from its initial pose at every 10
    // degrees, each solve continued 3 degrees further from where it ended with the damping
    // it handed on: closest configurations where the design cannot assemble, assemblies far
    // from the start. 9230 iterations in all when measured, asserted as an upper bound (a
    // guard of the solver's efficiency: the damping's updates and the switch to the
    // second-order term change how fast a solve gets there, not where).
    let names = crate::common::shipped_names();
    let (mut total, mut solves, mut minima) = (0, 0, 0);
    for name in &names {
        let m = load(name);
        if m.input_kind().is_length() {
            continue;
        }
        let cs = ConstraintSet::new(&m);
        let x0 = m.initial_coordinates();
        let mut solver = PositionSolver::new(&cs, m.length_scale(), SolverSettings::default());
        for k in 0..36 {
            let deg = -180.0 + 10.0 * f64::from(k);
            let mut x = x0.clone();
            let first = solver.levenberg_marquardt(&cs, &mut x, &x0, f64::to_radians(deg));
            let start = LmStart {
                second_order: false,
                lambda: Some(first.lambda),
            };
            let phi = f64::to_radians(deg + 3.0);
            let next = solver.levenberg_marquardt_from(&cs, &mut x, &x0, phi, start);
            total += first.iterations + next.iterations;
            solves += 2;
            minima += usize::from(!first.assembled());
        }
    }
    assert!(
        solves >= 1400 && minima >= 50,
        "{solves} solves, {minima} minima"
    );
    assert!(total <= 9230, "{total} iterations in {solves} solves");
}

#[test]
fn positions_alone_are_the_full_sweeps_poses_bit_for_bit() {
    // Batches that break at limits and gaps, on both sides of 0, inputs in no order, a
    // sweeper reused after a full sweep and before one, with and without passengers.
    let gaps = mech(&fourbar_with_b(
        5.0,
        "{ from = -180.0, to = 180.0, step = 1.0 }",
    ));
    let mut cases = vec![
        ("four-bar with gaps", gaps),
        ("limited six-bar", limited_sixbar()),
    ];
    for name in [
        "crank_rocker.toml",
        "chebyshev.toml",
        "hoeken.toml",
        "paper_fourbar.toml",
        "paper_sixbar.toml",
        "knee_sixbar.toml",
        "watt.toml",
    ] {
        cases.push((name, load(name)));
    }
    let mut shuffled = degrees(-180.0, 180.0, 0.5);
    let mut rng = Rng::new(7);
    for i in (1..shuffled.len()).rev() {
        let j = (rng.uniform(0.0, (i + 1) as f64) as usize).min(i);
        shuffled.swap(i, j);
    }
    for (name, m) in &cases {
        let n_x = m.initial_coordinates().len();
        let mut sweeper = Sweeper::new(m);
        for (i, phis) in [
            degrees(-180.0, 180.0, 1.0),
            shuffled.clone(),
            degrees(0.0, 360.0, 0.25),
        ]
        .iter()
        .enumerate()
        {
            let mut x = vec![f64::NAN; phis.len() * n_x];
            let mut assembled = vec![false; phis.len()];
            sweeper.run_positions(phis, &mut x, &mut assembled);
            let full = sweep(m, phis);
            assert_eq!(assembled, full.assembled, "{name}, inputs {i}");
            assert!(
                assembled.iter().any(|&a| a),
                "{name}, inputs {i}: assembles somewhere"
            );
            for k in (0..phis.len()).filter(|&k| assembled[k]) {
                let same = x[k * n_x..(k + 1) * n_x]
                    .iter()
                    .zip(full.pose(k))
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "{name}, inputs {i}, input {k}: the pose differs");
            }
            // And a full sweep after positions alone is still the fresh one.
            let mut again = Sweep::default();
            sweeper.run(phis, &mut again);
            assert_eq!(
                format!("{again:?}"),
                format!("{full:?}"),
                "{name}, inputs {i}"
            );
        }
    }
}
