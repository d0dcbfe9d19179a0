//! Bodies whose points lie on one line (the straight-line linkages of Hoeken, Chebyshev and
//! Watt): regular Jacobians, the same poses from the closed form and the general solver,
//! rigid bodies, and the straight segments they are known for.

use centrode::kinematics::position::PositionSolver;
use centrode::kinematics::sweep::{Sweep, Sweeper};
use centrode::numeric::planar::point;
use centrode::Mechanism;

use crate::common::{load_request, mech};

/// The sweep of the request with the closed-form plans (`closed_form`) or without.
fn sweep(m: &Mechanism, phis: &[f64], closed_form: bool) -> (Sweep, usize) {
    let mut s = Sweeper::new(m);
    if !closed_form {
        s.without_closed_form();
    }
    let mut out = Sweep::default();
    s.run(phis, &mut out);
    (out, s.stats().closed_form_steps)
}

/// Every assembled, with a velocity, residual at rounding level and every body's point
/// distances those of the initial pose.
fn check_rigid_everywhere(name: &str, m: &Mechanism, s: &Sweep) {
    let l = m.length_scale();
    let x0 = m.initial_coordinates();
    let mut sweeper = Sweeper::new(m);
    for k in 0..s.len() {
        assert!(
            s.assembled[k],
            "{name}: not assembled at {} deg",
            s.phi[k].to_degrees()
        );
        assert!(
            s.has_velocity[k],
            "{name}: no velocity at {} deg",
            s.phi[k].to_degrees()
        );
        let x = s.pose(k).to_vec();
        let r = sweeper.residual_value(&x, s.phi[k]);
        assert!(
            r <= 1e-24 * l.powi(4),
            "{name}: residual {r:e} at {} deg",
            s.phi[k].to_degrees()
        );
        for body in &m.bodies {
            for (a, &i) in body.points.iter().enumerate() {
                for &j in &body.points[a + 1..] {
                    let d = (point(&x, i) - point(&x, j)).norm();
                    let d0 = (point(&x0, i) - point(&x0, j)).norm();
                    assert!(
                        (d - d0).abs() <= 1e-12 * l,
                        "{name}: body {} distance {}-{} is {d} instead of {d0}",
                        body.name,
                        m.points[i].name,
                        m.points[j].name
                    );
                }
            }
        }
    }
}

#[test]
fn straight_line_linkages_assemble_over_their_range_with_rigid_collinear_bodies() {
    for name in ["hoeken.toml", "chebyshev.toml", "watt.toml"] {
        let (m, req) = load_request(name);
        let (fast, closed) = sweep(&m, &req.phi, true);
        assert!(closed > 0, "{name}: the closed form never served");
        check_rigid_everywhere(name, &m, &fast);
        let (general, none) = sweep(&m, &req.phi, false);
        assert_eq!(none, 0);
        check_rigid_everywhere(name, &m, &general);
        for k in 0..fast.len() {
            for (a, b) in fast.pose(k).iter().zip(general.pose(k)) {
                assert!(
                    (a - b).abs() <= 1e-10 * m.length_scale(),
                    "{name}: paths differ"
                );
            }
        }
    }
}

/// The tracer's coordinate `axis` (0: x, 1: y) over the inputs from `from` to `to` degrees:
/// (smallest, largest) of it and the span of the other coordinate.
fn straightness(name: &str, tracer: &str, axis: usize, from: f64, to: f64) -> (f64, f64, f64) {
    let (m, req) = load_request(name);
    let (s, _) = sweep(&m, &req.phi, true);
    let p = m.point_index(tracer).unwrap();
    let (mut lo, mut hi, mut olo, mut ohi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for k in 0..s.len() {
        let d = s.phi[k].to_degrees();
        if d < from - 1e-9 || d > to + 1e-9 {
            continue;
        }
        let c = point(s.pose(k), p);
        let (v, o) = if axis == 0 { (c.x, c.y) } else { (c.y, c.x) };
        lo = lo.min(v);
        hi = hi.max(v);
        olo = olo.min(o);
        ohi = ohi.max(o);
    }
    (lo, hi, ohi - olo)
}

#[test]
fn the_tracers_move_along_their_straight_segments() {
    // Hoeken: y within 0.2 mm of 80 mm while x runs 80 mm (crank 0 to 180 deg); the textbook
    // deviation of these proportions is 0.2 % of the stroke.
    let (lo, hi, run) = straightness("hoeken.toml", "C", 1, 0.0, 180.0);
    assert!(lo >= 80.0 - 1e-9 && hi <= 80.2, "Hoeken: y in [{lo}, {hi}]");
    assert!(run >= 79.99, "Hoeken: stroke {run}");
    // Chebyshev: y within 0.1 mm of 40 mm over a stroke of 37 mm.
    let (lo, hi, run) = straightness("chebyshev.toml", "P", 1, -16.0, 38.0);
    assert!(lo >= 39.99 && hi <= 40.1, "Chebyshev: y in [{lo}, {hi}]");
    assert!(run >= 37.0, "Chebyshev: stroke {run}");
    // Watt: x within 0.02 mm of 40 mm over a stroke of 17 mm about the middle.
    let (lo, hi, run) = straightness("watt.toml", "P", 0, -13.0, 13.0);
    assert!(lo >= 39.98 && hi <= 40.02, "Watt: x in [{lo}, {hi}]");
    assert!(run >= 17.0, "Watt: stroke {run}");
}

/// A four-bar whose coupler B-C carries P at `t` along it and `h` off it (in units of |BC|).
fn coupler_point(t: f64, h: f64) -> String {
    // B = (0, 10), C = (35, 30): BC = (35, 20), its normal (-20, 35).
    let (px, py) = (35.0 * t - 20.0 * h, 10.0 + 20.0 * t + 35.0 * h);
    format!(
        r#"
title = "coupler point"
[points]
A = {{ x = 0.0, y = 0.0, fixed = true }}
D = {{ x = 40.0, y = 0.0, fixed = true }}
B = {{ x = 0.0, y = 10.0 }}
C = {{ x = 35.0, y = 30.0 }}
P = {{ x = {px:?}, y = {py:?} }}
[bodies]
ground = ["A", "D"]
crank = ["A", "B"]
coupler = ["B", "C", "P"]
rocker = ["D", "C"]
[driver]
body = "crank"
relative_to = "ground"
[analysis]
phi_deg = {{ from = 0.0, to = 360.0, step = 10.0 }}
"#
    )
}

#[test]
fn any_placement_of_a_third_point_keeps_the_jacobian_regular() {
    // On the line (inside, at an end's extension, beyond), nearly on it, and off it: the
    // initial Jacobian is regular and its smallest pivot does not collapse with the height.
    let phis: Vec<f64> = (0..36).map(|k| (10.0 * k as f64).to_radians()).collect();
    let (reference, _) = sweep(&mech(&coupler_point(0.5, 0.3)), &phis, true);
    for (t, h) in [
        (0.5, 0.0),
        (2.0, 0.0),
        (-1.0, 0.0),
        (0.5, 1e-9),
        (0.5, -1e-7),
        (0.5, 0.3),
    ] {
        let m = mech(&coupler_point(t, h));
        let x0 = m.initial_coordinates();
        let mut s = Sweeper::new(&m);
        let mut xdot = vec![0.0; x0.len()];
        let cs = s.cs.clone();
        let solver: &mut PositionSolver = &mut s.solver;
        assert!(
            solver.velocity(&cs, &x0, &x0, 0.0, &mut xdot).is_ok(),
            "t = {t}, h = {h}: singular"
        );
        for closed_form in [true, false] {
            let (out, _) = sweep(&m, &phis, closed_form);
            check_rigid_everywhere(&format!("t = {t}, h = {h}"), &m, &out);
            // B and C do not depend on where P is.
            for k in 0..out.len() {
                for i in [2, 3] {
                    let e = (point(out.pose(k), i) - point(reference.pose(k), i)).norm();
                    assert!(e <= 1e-9, "t = {t}, h = {h}: joint {i} moved by {e}");
                }
            }
        }
    }
}
