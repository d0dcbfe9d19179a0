//! Length inputs: a linear actuator (the change of a distance between two bodies) and a
//! slide's travel, against their closed forms (positions, velocities per unit input, limit
//! positions), the closed-form path against the general solver, and the errors of malformed
//! length drivers.

use centrode::analysis::{analyze, AnalysisRequest};
use centrode::kinematics::sweep::{Sweep, Sweeper};
use centrode::kinematics::{InputKind, MechanismBuilder};

use crate::common::{actuated_rocker, slide_driven_slider_crank};

/// Inputs from `from` to `to` in steps of `step` (both ends).
fn lengths(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = ((to - from) / step).round() as usize;
    (0..=n).map(|k| from + k as f64 * step).collect()
}

#[test]
fn an_actuator_driven_rocker_follows_its_closed_form_to_its_limit_positions() {
    // O = 0, R on the circle of r = |OR| = sqrt(5); F = (5, -1) at d = sqrt(26); the actuator's
    // length L = sqrt(13) + s. By the cosine law at O, with psi = theta_R - theta_F:
    // L^2 = r^2 + d^2 - 2 r d cos psi, psi > 0 in the initial mode; d theta / ds =
    // L / (r d sin psi). The actuator reaches its limits at L = d - r and d + r.
    let m = actuated_rocker();
    assert_eq!(m.input_kind(), InputKind::Length);
    let r_idx = m.point_index("R").unwrap();
    let (r, d, l0) = (5f64.sqrt(), 26f64.sqrt(), 13f64.sqrt());
    let theta_f = (-1f64).atan2(5.0);
    let (lo, hi) = (d - r - l0, d + r - l0);
    let phis = lengths(-1.0, 4.0, 0.01);
    let a = analyze(
        &m,
        &AnalysisRequest {
            phi: phis.clone(),
            ..AnalysisRequest::default()
        },
    );
    let mut assembled = 0;
    for (k, &s) in phis.iter().enumerate() {
        let inside = s > lo + 1e-9 && s < hi - 1e-9;
        if s < lo - 1e-9 || s > hi + 1e-9 {
            assert!(
                !a.sweep.assembled[k],
                "s = {s} is beyond the actuator's reach"
            );
            continue;
        }
        if !inside {
            continue;
        }
        assert!(a.sweep.assembled[k], "s = {s}");
        assembled += 1;
        let len = l0 + s;
        let psi = ((r * r + d * d - len * len) / (2.0 * r * d)).acos();
        let theta = theta_f + psi;
        let x = a.sweep.pose(k);
        assert!(
            (x[2 * r_idx] - r * theta.cos()).abs() <= 1e-12 * 5.0,
            "s = {s}"
        );
        assert!(
            (x[2 * r_idx + 1] - r * theta.sin()).abs() <= 1e-12 * 5.0,
            "s = {s}"
        );
        let rate = len / (r * d * psi.sin());
        let v = a.sweep.velocity(k);
        // The rate grows without bound at the limits: compare relative to it.
        let tol = 1e-9 * (1.0 + rate.abs() * r);
        assert!(
            (v[2 * r_idx] + r * theta.sin() * rate).abs() <= tol,
            "s = {s}"
        );
        assert!(
            (v[2 * r_idx + 1] - r * theta.cos() * rate).abs() <= tol,
            "s = {s}"
        );
    }
    assert!(assembled > 400, "{assembled} assembled inputs");
    // The sweep walks in closed form: one plan, an RPR dyad, without a loop closure.
    let sweeper = Sweeper::new(&m);
    assert_eq!(sweeper.closed_form_plans().len(), 1);
    assert!(!sweeper.closed_form_plans()[0].has_closure());
}

#[test]
fn a_slide_driven_slider_crank_follows_its_closed_form_and_stops_at_its_limit_position() {
    // C = (37 + s, -5) on the guide; B on the circle of 10 about A = 0 and on the circle of
    // l = sqrt(1594) about C, on the side the initial pose has it (left of A -> C). Crank and
    // rod stretch into line at |AC| = l + 10 and fold onto each other at |AC| = l - 10: beyond
    // those travels the slider moves the crank no further, limit positions where the
    // crank-driven slider-crank passes its dead centres.
    let m = slide_driven_slider_crank();
    let (b, c) = (m.point_index("B").unwrap(), m.point_index("C").unwrap());
    let l = 1594f64.sqrt();
    let s_max = ((l + 10.0).powi(2) - 25.0).sqrt() - 37.0;
    let s_min = ((l - 10.0).powi(2) - 25.0).sqrt() - 37.0;
    let phis = lengths(-10.0, 20.0, 0.05);
    let a = analyze(
        &m,
        &AnalysisRequest {
            phi: phis.clone(),
            ..AnalysisRequest::default()
        },
    );
    for (k, &s) in phis.iter().enumerate() {
        if s > s_max || s < s_min {
            assert!(
                !a.sweep.assembled[k],
                "s = {s} is beyond the limits {s_min}, {s_max}"
            );
            continue;
        }
        assert!(a.sweep.assembled[k], "s = {s}");
        let xc = 37.0 + s;
        let (dx, dy) = (xc, -5.0);
        let dd = dx * dx + dy * dy;
        // Circle (A, 10) and (C, l): B = t e + h J e with e = C - A.
        let t = (1.0 + (100.0 - l * l) / dd) / 2.0;
        let h = (100.0 / dd - t * t).max(0.0).sqrt();
        let (bx, by) = (t * dx - h * dy, t * dy + h * dx);
        let x = a.sweep.pose(k);
        assert!((x[2 * c] - xc).abs() <= 1e-12 * 100.0, "s = {s}");
        assert!((x[2 * c + 1] + 5.0).abs() <= 1e-12 * 100.0, "s = {s}");
        if s < s_max - 1e-3 && s > s_min + 1e-3 {
            assert!(
                (x[2 * b] - bx).abs() <= 1e-10 * 100.0,
                "s = {s}: {} against {bx}",
                x[2 * b]
            );
            assert!((x[2 * b + 1] - by).abs() <= 1e-10 * 100.0, "s = {s}");
            let v = a.sweep.velocity(k);
            assert!(
                (v[2 * c] - 1.0).abs() <= 1e-12,
                "the slider moves at unit rate"
            );
            assert!(v[2 * c + 1].abs() <= 1e-12);
            // B stays on its circle and at the rod's length: v_B . B = 0 and
            // (v_B - v_C) . (B - C) = 0.
            let (vb, vby) = (v[2 * b], v[2 * b + 1]);
            assert!((vb * bx + vby * by).abs() <= 1e-9 * 100.0, "s = {s}");
            assert!(((vb - 1.0) * (bx - xc) + vby * (by + 5.0)).abs() <= 1e-9 * 100.0);
        }
    }
    // The sweep ends at the limit positions: the assembled inputs are those between them.
    let first = phis.iter().position(|&s| s >= s_min).unwrap();
    let last = phis.iter().rposition(|&s| s <= s_max).unwrap();
    assert!(a.sweep.assembled[first] && a.sweep.assembled[last]);
    assert!(!a.sweep.assembled[first - 1] && !a.sweep.assembled[last + 1]);
}

#[test]
fn length_drivers_walk_in_closed_form_as_the_general_solver_does() {
    for (m, phis) in [
        (actuated_rocker(), lengths(-0.7, 3.7, 0.02)),
        (slide_driven_slider_crank(), lengths(-7.4, 12.6, 0.05)),
    ] {
        let mut fast = Sweeper::new(&m);
        assert!(!fast.closed_form_plans().is_empty());
        let mut general = Sweeper::new(&m);
        general.without_closed_form();
        let (mut a, mut b) = (Sweep::default(), Sweep::default());
        fast.run(&phis, &mut a);
        general.run(&phis, &mut b);
        assert!(fast.stats().closed_form_steps * 2 > phis.len());
        assert_eq!(a.assembled, b.assembled);
        let size = m.length_scale();
        assert!(a.assembled.iter().all(|&v| v));
        for k in 0..phis.len() {
            for (p, q) in a.pose(k).iter().zip(b.pose(k)) {
                assert!((p - q).abs() <= 1e-12 * size, "input {k}: {p} against {q}");
            }
            for (p, q) in a.velocity(k).iter().zip(b.velocity(k)) {
                assert!((p - q).abs() <= 1e-8 * size, "input {k}: {p} against {q}");
            }
        }
    }
}

#[test]
fn malformed_length_drivers_are_refused_with_the_entry_named() {
    let base = || {
        MechanismBuilder::new()
            .fixed("O", 0.0, 0.0)
            .fixed("F", 5.0, -1.0)
            .point("R", 2.0, 1.0)
            .body("ground", ["O", "F"])
            .body("rocker", ["O", "R"])
    };
    let err = |b: MechanismBuilder| b.build().unwrap_err().to_string();
    let e = err(base().drive_distance("O", "F"));
    assert!(e.contains("both on body \"ground\""), "{e}");
    let e = err(base().drive_distance("O", "R"));
    assert!(e.contains("both on body \"rocker\""), "{e}");
    let e = err(base().drive_distance("R", "R"));
    assert!(e.contains("twice"), "{e}");
    let e = err(base().drive_distance("F", "X"));
    assert!(e.contains("unknown point \"X\""), "{e}");
    let e = err(base().drive_slide("R"));
    assert!(e.contains("no [[slides]]"), "{e}");
    let e = err(MechanismBuilder::new()
        .fixed("O", 0.0, 0.0)
        .fixed("F", 5.0, 0.0)
        .point("R", 2.0, 1.0)
        .point("S", 2.0, 1.0)
        .body("ground", ["O", "F"])
        .body("rocker", ["O", "R"])
        .body("link", ["S", "F"])
        .drive_distance("R", "S"));
    assert!(e.contains("coincide"), "{e}");
}

#[test]
fn the_powered_knee_s_centre_follows_the_knee_centrode_over_its_stroke() {
    // problems/knee_actuator.toml: the actuator holds |F - R| = L0 + s at every input, the
    // knee assembles over the whole stroke, and the shank's centre traces the knee's fixed
    // centrode (problems/data/knee_centrode_walker1988.csv, 0 to 120 degrees of flexion):
    // every data point within 2.2 mm of the traced curve.
    let (m, request) = crate::common::load_request("knee_actuator.toml");
    assert_eq!(m.input_kind(), InputKind::Length);
    let a = analyze(&m, &request);
    assert!(a.sweep.assembled.iter().all(|&v| v));
    let (f, r) = (m.point_index("F").unwrap(), m.point_index("R").unwrap());
    let l0 = (m.points[r].initial - m.points[f].initial).norm();
    let mut curve = Vec::new();
    for (k, &s) in request.phi.iter().enumerate() {
        let x = a.sweep.pose(k);
        let len = ((x[2 * r] - x[2 * f]).powi(2) + (x[2 * r + 1] - x[2 * f + 1]).powi(2)).sqrt();
        assert!((len - (l0 + s)).abs() <= 1e-9 * l0, "s = {s}: length {len}");
        match a.centres_at(k)[0] {
            centrode::kinematics::Icr::Finite(p) => curve.push(p),
            other => panic!("s = {s}: centre {other:?}"),
        }
    }
    let data = std::fs::read_to_string(crate::common::problem_path(
        "data/knee_centrode_walker1988.csv",
    ))
    .unwrap();
    let mut worst: f64 = 0.0;
    let mut points = 0;
    for line in data
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("flexion"))
    {
        let v: Vec<f64> = line.split(',').map(|t| t.trim().parse().unwrap()).collect();
        let p = centrode::numeric::planar::Vec2::new(v[1], v[2]);
        // Distance to the polyline of the traced centres.
        let d = curve
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0], w[1]);
                let t = ((p - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
                (a + (b - a) * t - p).norm()
            })
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(d);
        points += 1;
    }
    assert_eq!(points, 25);
    assert!(
        worst <= 2.2,
        "a data point {worst} mm from the traced centrode"
    );
}

#[test]
fn a_length_driver_takes_its_inputs_in_the_file_s_length_unit_and_says_so() {
    let path = crate::common::problem_path("knee_actuator.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let parse = |t: &str| {
        let p = centrode::problem::Problem::parse(&path, t).unwrap();
        let m = p.mechanism().unwrap();
        p.analysis_request(&m)
            .map(|r| r.phi)
            .map_err(|e| e.to_string())
    };
    let input = "input = { from = -99.0, to = 0.0, step = 0.5 }";
    assert!(text.contains(input));
    // The inputs as written: millimetres, no conversion.
    let phi = parse(&text).unwrap();
    assert_eq!((phi.len(), phi[0], phi[198]), (199, -99.0, 0.0));
    let e = parse(&text.replace(input, "phi_deg = { from = -99.0, to = 0.0, step = 0.5 }"))
        .unwrap_err();
    assert!(
        e.contains("[analysis].phi_deg") && e.contains("in mm"),
        "{e}"
    );
    let e = parse(&text.replace(input, "")).unwrap_err();
    assert!(
        e.contains("[analysis].input") && e.contains("missing"),
        "{e}"
    );
    let e =
        parse(&text.replace(input, "input = { from = -1e9, to = 0.0, step = 1.0 }")).unwrap_err();
    assert!(e.contains("beyond") && e.contains("mm"), "{e}");
    // An angle driver refuses a length input.
    let angle = text.replace(
        "distance = [\"F\", \"R\"]",
        "body = \"shank\"\nrelative_to = \"thigh\"",
    );
    let e = parse(&angle).unwrap_err();
    assert!(
        e.contains("[analysis].input") && e.contains("phi_deg"),
        "{e}"
    );
    // Both driver forms at once, or a slide driver without slides.
    let both = text.replace(
        "distance = [\"F\", \"R\"]",
        "distance = [\"F\", \"R\"]\nsegment = [\"P1\", \"P2\"]",
    );
    let p = centrode::problem::Problem::parse(&path, &both).unwrap();
    let e = p.mechanism().unwrap_err().to_string();
    assert!(e.contains("[driver]") && e.contains("distance"), "{e}");
    let slide = text.replace("distance = [\"F\", \"R\"]", "slide = \"R\"");
    let p = centrode::problem::Problem::parse(&path, &slide).unwrap();
    let e = p.mechanism().unwrap_err().to_string();
    assert!(
        e.contains("[driver].slide") && e.contains("no [[slides]]"),
        "{e}"
    );
}

#[test]
fn analyze_writes_a_length_input_column_and_prints_the_inputs_in_the_file_s_unit() {
    let out = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args(["analyze", "problems/knee_actuator.toml", "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}");
    assert!(
        stdout.contains("assembled input range: -99 to 0 mm"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.path().join("analysis.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("input,P1_x,"), "{header}");
    let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[0], "-99.0");
}

#[test]
fn the_actuator_s_length_window_is_a_constraint_with_its_exact_gradient() {
    use centrode::optim::{Constrained, Cost};
    use centrode::synthesis::Evaluator;
    // problems/knee_actuator_mount.toml with a window the initial design breaks (its actuator
    // spans about 118 to 217 mm over the targets): the two conditions per target input, their
    // Jacobian against central differences, and the penalised objective their sum.
    let base =
        std::fs::read_to_string(crate::common::problem_path("knee_actuator_mount.toml")).unwrap();
    let window = "length = [115.0, 225.0]";
    assert!(base.contains(window));
    let text = base.replace(window, "length = [130.0, 200.0]");
    let path = crate::common::problem_path("knee_actuator_mount.toml");
    let sp = centrode::problem::Problem::parse(&path, &text)
        .unwrap()
        .synthesis()
        .unwrap();
    let names = sp.constraint_names();
    let lower: Vec<usize> = (0..names.len())
        .filter(|&k| names[k].starts_with("actuator length lower F-R"))
        .collect();
    let upper = names
        .iter()
        .filter(|n| n.starts_with("actuator length upper F-R"))
        .count();
    assert_eq!((lower.len(), upper), (25, 25), "one pair per target input");
    let mut sep = Evaluator::new(&sp);
    let mut full = Evaluator::new(&sp);
    let (n, nc) = (sp.n(), sep.n_constraints());
    let (mut g, mut jac) = (vec![0.0; nc], vec![0.0; nc * n]);
    let z = sp.initial_design();
    sep.constraints(&z, &mut g, &mut jac);
    assert!(
        lower.iter().any(|&k| g[k] > 0.0),
        "the window is broken at some input"
    );
    let f = full.objective(&z);
    let (fs, pen) = (sep.cost(&z), sep.penalty(&g));
    assert!(pen > 0.0 && (f - (fs + pen)).abs() <= 1e-9 * (1.0 + f));
    let rows: Vec<usize> = (0..nc)
        .filter(|&k| names[k].starts_with("actuator"))
        .collect();
    for v in 0..n {
        let h = 1e-6 * (1.0 + z[v].abs());
        let (mut zp, mut zm) = (z.clone(), z.clone());
        zp[v] += h;
        zm[v] -= h;
        let (mut gp, mut gm, mut scratch) = (vec![0.0; nc], vec![0.0; nc], vec![0.0; nc * n]);
        sep.constraints(&zp, &mut gp, &mut scratch);
        sep.constraints(&zm, &mut gm, &mut scratch);
        for &k in &rows {
            let fd = (gp[k] - gm[k]) / (2.0 * h);
            let an = jac[k * n + v];
            assert!(
                (fd - an).abs() <= 1e-5 * (1.0 + fd.abs()),
                "dg[{k}]/dz[{v}]: {an} vs {fd}"
            );
        }
    }
}

#[test]
fn synth_reports_the_actuator_s_lengths_as_an_analysis_of_its_best_design_gives() {
    let out = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args(["synth", "problems/knee_actuator_mount.toml", "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}");
    assert!(stdout.contains("all 79 constraints hold"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("result.json")).unwrap())
            .unwrap();
    let a = &json["mechanism"]["actuator"];
    assert_eq!(a["name"], "F-R");
    let (lo, hi) = (
        a["length"][0].as_f64().unwrap(),
        a["length"][1].as_f64().unwrap(),
    );
    assert!(115.0 <= lo && hi <= 225.0, "{lo} to {hi}");
    // The best design, analyzed at the target inputs (0 to 120 degrees of flexion in steps
    // of 5), gives those lengths.
    let best = centrode::problem::Problem::load(&out.path().join("best.toml")).unwrap();
    let m = best.mechanism().unwrap();
    let request = AnalysisRequest::degrees(-120.0, 0.0, 5.0);
    let an = analyze(&m, &request);
    let (f, r) = (m.point_index("F").unwrap(), m.point_index("R").unwrap());
    let lengths: Vec<f64> = (0..an.sweep.len())
        .map(|k| {
            let x = an.sweep.pose(k);
            ((x[2 * r] - x[2 * f]).powi(2) + (x[2 * r + 1] - x[2 * f + 1]).powi(2)).sqrt()
        })
        .collect();
    let (alo, ahi) = lengths
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &l| {
            (a.min(l), b.max(l))
        });
    assert!(
        (alo - lo).abs() <= 1e-9 * hi && (ahi - hi).abs() <= 1e-9 * hi,
        "{alo} {ahi} against {lo} {hi}"
    );
}

#[test]
fn synthesis_of_a_length_driven_mechanism_is_refused_with_the_way_round() {
    let path = crate::common::problem_path("knee_actuator.toml");
    let text = std::fs::read_to_string(&path).unwrap()
        + "\n[synthesis]\nfree = [\"R\"]\nbounds = [-80.0, 80.0]\n\n[[synthesis.target]]\nkind = \"path\"\npoint = \"R\"\npoints = [[-15.0, -55.0], [-10.0, -50.0]]\ntiming = \"free\"\n";
    let e = centrode::problem::Problem::parse(&path, &text)
        .unwrap()
        .synthesis()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("driven by a length") && e.contains("`actuator`"),
        "{e}"
    );
}
