//! Answers that do not depend on the unit of length, and sweeps that start at a singular pose.
//!
//! Every equation is homogeneous of degree 2 in length and every tolerance is relative to the
//! mechanism's length scale, so a mechanism written in metres, millimetres or micrometres must
//! assemble at the same inputs with poses that scale with it.

use centrode::analysis::{analyze, Analysis};

use crate::common::{fourbar_ad, load_request, mech_request, scaled, shipped_names};

/// Asserts that `b` is `a` scaled by `k`: the same assembled inputs, poses to `tol` of the
/// length scale, residuals of the closest configurations scaled by k^4.
fn assert_scales(name: &str, a: &Analysis, b: &Analysis, k: f64, tol: f64) {
    assert_eq!(
        a.sweep.assembled, b.sweep.assembled,
        "{name} scaled by {k:e}: not assembled at the same inputs"
    );
    let l = a.length;
    for i in 0..a.sweep.len() {
        let (pa, pb) = (a.sweep.pose(i), b.sweep.pose(i));
        if a.sweep.assembled[i] {
            let err = pa
                .iter()
                .zip(pb)
                .map(|(u, v)| (v / k - u).abs())
                .fold(0.0, f64::max);
            assert!(
                err <= tol * l,
                "{name} scaled by {k:e}, input {i}: poses differ by {err:e} of {l}"
            );
        } else {
            let (ra, rb) = (a.sweep.residual[i], b.sweep.residual[i] / k.powi(4));
            assert!(
                (ra - rb).abs() <= 1e-6 * ra.max(1e-20 * l.powi(4)),
                "{name} scaled by {k:e}, input {i}: residual {ra:e} vs {rb:e} scaled"
            );
        }
    }
}

#[test]
fn every_shipped_problem_gives_the_same_answer_in_any_unit_of_length() {
    let names = shipped_names();
    assert!(names.len() >= 10, "shipped problems: {names:?}");
    for name in &names {
        let (m, r) = load_request(name);
        let base = analyze(&m, &r);
        for k in [1e-9, 1e9] {
            // A length input scales with the mechanism; an angle does not.
            let mut rk = r.clone();
            if m.input_kind().is_length() {
                rk.phi.iter_mut().for_each(|s| *s *= k);
            }
            let other = analyze(&scaled(&m, k), &rk);
            assert_scales(name, &base, &other, k, 1e-12);
        }
    }
}

#[test]
fn the_sweeper_takes_the_same_steps_in_any_unit_of_length() {
    // Scaled by a power of two every length is scaled exactly, so each decision of the sweep
    // (closed form or general solver, a step accepted or rejected, a hand-over near a fold)
    // must be the same: the steps, the closed-form steps and the rejections are counted.
    use centrode::kinematics::{Sweep, Sweeper};
    let mut closed_form = 0;
    for name in &shipped_names() {
        let (m, r) = load_request(name);
        let stats = |k: f64| {
            let mut phis = r.phi.clone();
            if m.input_kind().is_length() {
                phis.iter_mut().for_each(|s| *s *= k);
            }
            let mut sweeper = Sweeper::new(&scaled(&m, k));
            let mut out = Sweep::default();
            sweeper.run(&phis, &mut out);
            sweeper.stats()
        };
        let base = stats(1.0);
        closed_form += base.closed_form_steps;
        for k in [2f64.powi(-30), 2f64.powi(30)] {
            assert_eq!(stats(k), base, "{name} scaled by {k:e}");
        }
    }
    assert!(closed_form > 0, "no closed-form step compared");
    // A length driver walked to both its limits (an extension is a length: it scales too),
    // from its initial pose up and down.
    let m = crate::common::actuated_rocker();
    for phis in [lengths(0.0, 4.0, 0.01), lengths(0.0, -1.0, -0.01)] {
        let run = |k: f64| {
            let mut sweeper = Sweeper::new(&scaled(&m, k));
            let mut out = Sweep::default();
            let scaled_phis: Vec<f64> = phis.iter().map(|s| s * k).collect();
            sweeper.run(&scaled_phis, &mut out);
            (sweeper.stats(), out.assembled)
        };
        let base = run(1.0);
        assert!(base.1.iter().any(|&a| !a), "a limit is reached");
        for k in [2f64.powi(-30), 2f64.powi(30)] {
            let (stats, assembled) = run(k);
            assert_eq!(stats, base.0, "the actuated rocker scaled by {k:e}");
            assert!(
                assembled == base.1,
                "the actuated rocker scaled by {k:e}: assembled at other inputs"
            );
        }
    }
}

/// Lengths from `from` by `step` to `to` (both ends).
fn lengths(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step).round() as usize;
    (0..=n).map(|k| from + k as f64 * step).collect()
}

#[test]
fn a_parallelogram_turns_through_its_flat_poses_at_every_scale() {
    let full = "{ from = -180.0, to = 180.0, step = 1.0 }";
    // Upright at the start, and flat at the start (all four links on one line).
    for (b, c) in [((0.0, 2.0), (4.0, 2.0)), ((2.0, 0.0), (6.0, 0.0))] {
        let (m, r) = mech_request(&fourbar_ad(b, c, ["A", "B"], full));
        let base = analyze(&m, &r);
        let n = base.sweep.assembled.iter().filter(|&&a| a).count();
        assert_eq!(n, 361, "start {b:?} {c:?}: assembled at {n} of 361");
        for k in [1e-9, 1e9, 1e12] {
            let other = analyze(&scaled(&m, k), &r);
            assert_scales("parallelogram", &base, &other, k, 1e-9);
        }
    }
}

#[test]
fn a_sweep_from_a_toggle_steps_off_it_straight_to_an_input_within_a_step() {
    // The toggle rocker below starts singular; an input nearer than the largest step is
    // reached by the one step off the singular pose (Levenberg-Marquardt at that input), at
    // every scale.
    use centrode::kinematics::{Sweep, Sweeper};
    let (m, _) = mech_request(&fourbar_ad((0.6, 0.8), (2.4, 3.2), ["D", "C"], "[0.0]"));
    for k in [1.0, 2f64.powi(-30), 2f64.powi(30)] {
        for deg in [0.5, 2.0] {
            let mut sweeper = Sweeper::new(&scaled(&m, k));
            let mut out = Sweep::default();
            sweeper.run(&[f64::to_radians(deg)], &mut out);
            assert!(out.assembled[0], "scale {k:e}, {deg} deg");
            assert_eq!(sweeper.stats().steps, 1, "scale {k:e}, {deg} deg");
        }
    }
}

#[test]
fn a_sweep_from_a_toggle_leaves_it_on_the_side_where_the_design_moves() {
    // Crank A-B (1), coupler B-C (3) and A collinear: the driven rocker D-C (|DC| = sqrt(12.8))
    // starts at its limit. Turning it on (positive phi) reaches the other limit, where
    // |AC| = 2: the rocker's direction there is 150.05 deg against 116.57 at the start.
    let (m, r) = mech_request(&fourbar_ad(
        (0.6, 0.8),
        (2.4, 3.2),
        ["D", "C"],
        "{ from = -20.0, to = 40.0, step = 2.0 }",
    ));
    let limit = (1.786f64).atan2(-3.1).to_degrees() - (3.2f64).atan2(-1.6).to_degrees();
    assert!((33.0..34.0).contains(&limit), "{limit}");
    for k in [1.0, 1e-9, 1e9] {
        let a = analyze(&scaled(&m, k), &r);
        for i in 0..a.sweep.len() {
            let deg = r.phi[i].to_degrees();
            let inside = (-1e-9..limit).contains(&deg);
            assert_eq!(
                a.sweep.assembled[i], inside,
                "scale {k:e}: input {deg} deg assembled = {}",
                a.sweep.assembled[i]
            );
            if inside {
                // The crank keeps its length: the pose is a real one, not a closest one.
                let x = a.sweep.pose(i);
                let ab = ((x[4] - x[0]).powi(2) + (x[5] - x[1]).powi(2)).sqrt();
                assert!(
                    (ab - k).abs() <= 1e-9 * k,
                    "scale {k:e}, {deg} deg: |AB| = {ab}"
                );
            } else {
                assert!(a.sweep.residual[i] > 1e-6 * k.powi(4), "{deg} deg");
            }
        }
    }
}
