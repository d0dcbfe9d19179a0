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

/// The summary's straight-line fit of `name`'s window (the file's `[analysis]
/// straight_line`).
fn fit_of(name: &str) -> centrode::analysis::straight_line::StraightLineFit {
    let (m, req) = load_request(name);
    let streamed =
        centrode::report::stream_analysis(None, &m, &req, centrode::report::CsvColumns::default())
            .unwrap();
    streamed
        .summary
        .straight_line
        .expect("the file has a straight-line window")
}

#[test]
fn hoeken_s_deviation_from_its_least_squares_line_is_that_of_the_closed_form_path() {
    // C independently: P1 on the crank circle, P2 where the circles about P1 (50) and B (40,
    // 0) (50) meet on the upper side, C = P1 + 2 (P2 - P1); the line by the SVD of the
    // centred positions (its normal the right singular vector of the smallest value).
    let mut pts = Vec::new();
    for k in 0..=90 {
        let t = (90.0 + 2.0 * k as f64).to_radians();
        let p1 = nalgebra::Vector2::new(20.0 * t.cos(), 20.0 * t.sin());
        let b = nalgebra::Vector2::new(40.0, 0.0);
        let d = b - p1;
        let dist = d.norm();
        let along = dist / 2.0; // equal radii
        let h = (50.0f64 * 50.0 - along * along).sqrt();
        let mid = p1 + d * (along / dist);
        let perp = nalgebra::Vector2::new(-d.y, d.x) / dist;
        let p2 = mid + perp * h;
        pts.push(p1 + (p2 - p1) * 2.0);
    }
    let n = pts.len() as f64;
    let c = pts.iter().fold(nalgebra::Vector2::zeros(), |s, p| s + p) / n;
    let a = nalgebra::DMatrix::from_fn(pts.len(), 2, |i, j| pts[i][j] - c[j]);
    let svd = a.svd(false, true);
    let v_t = svd.v_t.unwrap();
    let smallest = if svd.singular_values[0] < svd.singular_values[1] {
        0
    } else {
        1
    };
    let normal = nalgebra::Vector2::new(v_t[(smallest, 0)], v_t[(smallest, 1)]);
    let dev: Vec<f64> = pts.iter().map(|p| (p - c).dot(&normal)).collect();
    let max = dev.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let rms = (dev.iter().map(|d| d * d).sum::<f64>() / n).sqrt();
    let fit = fit_of("hoeken.toml");
    assert_eq!(fit.inputs, 91);
    assert_eq!(fit.not_assembled, 0);
    assert!(
        (fit.max_deviation.0 - max).abs() < 1e-9,
        "{} vs {max}",
        fit.max_deviation.0
    );
    assert!(
        (fit.rms_deviation - rms).abs() < 1e-9,
        "{} vs {rms}",
        fit.rms_deviation
    );
    let line = fit.line.unwrap();
    assert!((line.centre - c).norm() < 1e-9);
    assert!(line.direction.dot(&normal).abs() < 1e-12);
    // The deviation is about a tenth of a millimetre over 80 mm of travel.
    assert!(max > 0.05 && max < 0.15, "{max}");
    assert!((fit.travel - 80.0).abs() < 0.5, "{}", fit.travel);
}

#[test]
fn a_slider_s_pin_is_on_its_guide_to_rounding_and_the_window_s_bad_entries_are_named() {
    let base = std::fs::read_to_string(crate::common::problem_path("slider_crank.toml")).unwrap();
    let with = |window: &str| {
        base.replace(
            "phi_deg = { from = 0.0, to = 360.0, step = 5.0 }",
            &format!(
                "phi_deg = {{ from = 0.0, to = 360.0, step = 5.0 }}\nstraight_line = {window}"
            ),
        )
    };
    let (m, req) = crate::common::mech_request(&with(r#"{ point = "C", from = 0.0, to = 360.0 }"#));
    let s = centrode::report::stream_analysis(None, &m, &req, Default::default())
        .unwrap()
        .summary;
    let fit = s.straight_line.unwrap();
    let line = fit.line.unwrap();
    assert_eq!(fit.inputs, 73);
    assert!(
        fit.max_deviation.0 < 1e-12 * m.length_scale(),
        "{}",
        fit.max_deviation.0
    );
    assert!(line.direction.y.abs() < 1e-14 && (line.centre.y + 5.0).abs() < 1e-12);
    for (window, says) in [
        (r#"{ point = "Z", from = 0.0, to = 10.0 }"#, "unknown point"),
        (r#"{ point = "A", from = 0.0, to = 10.0 }"#, "is fixed"),
        (r#"{ point = "C", from = 10.0, to = 0.0 }"#, "from <= to"),
        (
            r#"{ point = "C", from = 1.0, to = 6.0 }"#,
            "holds 1 of the swept inputs",
        ),
        (r#"{ point = "C", from = 0.0 }"#, "missing field `to`"),
    ] {
        let p = centrode::problem::Problem::parse(std::path::Path::new("t.toml"), &with(window));
        let err = match p {
            Err(e) => e.to_string(),
            Ok(p) => {
                let m = p.mechanism().unwrap();
                p.analysis_request(&m).unwrap_err().to_string()
            }
        };
        assert!(err.contains(says), "{window}: {err}");
        assert!(
            err.contains("t.toml") && err.contains("straight_line"),
            "{window}: {err}"
        );
    }
}
