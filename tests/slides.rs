//! Sliding pairs (pin in slot): the offset slider-crank and the Whitworth quick-return against
//! their closed forms (positions, velocities, centres, through the centre at infinity), the
//! closed-form path against the general solver, and the errors of malformed slides.

use centrode::analysis::{analyze, AnalysisRequest};
use centrode::kinematics::sweep::{Sweep, Sweeper};
use centrode::kinematics::{Icr, MechanismBuilder};
use centrode::numeric::planar::Vec2;

use crate::common::{degrees, load, problem_path, slider_block, whitworth};

#[test]
fn the_offset_slider_crank_follows_its_closed_form_through_a_full_turn() {
    // problems/slider_crank.toml: crank A-B of 10 from A = 0, B at 90 degrees; the slider C on
    // y = -5 at x_C = r cos t + sqrt(l^2 - (r sin t + e)^2), l^2 = 37^2 + 15^2, e = 5.
    let m = load("slider_crank.toml");
    let (b, c) = (m.point_index("B").unwrap(), m.point_index("C").unwrap());
    let (rod, ground) = (
        m.body_index("rod").unwrap(),
        m.body_index("ground").unwrap(),
    );
    let request = AnalysisRequest {
        phi: degrees(-180.0, 180.0, 1.0),
        ..AnalysisRequest::default()
    }
    .with_centre(rod, ground);
    let a = analyze(&m, &request);
    let (r, e, l2) = (10.0f64, 5.0f64, 37.0f64 * 37.0 + 15.0 * 15.0);
    let mut at_infinity = 0;
    for (k, &phi) in request.phi.iter().enumerate() {
        assert!(a.sweep.assembled[k], "input {k}");
        let t = std::f64::consts::FRAC_PI_2 + phi;
        let (s, co) = t.sin_cos();
        let root = (l2 - (r * s + e).powi(2)).sqrt();
        let xc = r * co + root;
        let x = a.sweep.pose(k);
        let close = |got: f64, want: f64, tol: f64, what: &str| {
            assert!(
                (got - want).abs() <= tol,
                "{what} at {:.0} deg: {got} against {want}",
                phi.to_degrees()
            );
        };
        close(x[2 * b], r * co, 1e-12 * 100.0, "B.x");
        close(x[2 * b + 1], r * s, 1e-12 * 100.0, "B.y");
        close(x[2 * c], xc, 1e-12 * 100.0, "C.x");
        close(x[2 * c + 1], -e, 1e-12 * 100.0, "C.y");
        // The slider's speed per radian of crank.
        let v = a.sweep.velocity(k);
        let vc = -r * s - (r * s + e) * r * co / root;
        close(v[2 * c], vc, 1e-9 * 100.0, "dC.x/dphi");
        close(v[2 * c + 1], 0.0, 1e-9 * 100.0, "dC.y/dphi");
        // The rod's centre: the crank's line A-B meets the guide's normal through C, at
        // (x_C, x_C tan t); at infinity along the crank where it stands normal to the guide.
        match a.centres_at(k)[0] {
            Icr::Finite(p) => {
                assert!(co.abs() > 1e-6, "finite at {:.0} deg", phi.to_degrees());
                let want = Vec2::new(xc, xc * s / co);
                let tol = 1e-9 * 100.0 * (1.0 + want.norm() / 100.0).powi(2);
                close(p.x, want.x, tol, "centre x");
                close(p.y, want.y, tol, "centre y");
            }
            Icr::AtInfinity { direction } => {
                at_infinity += 1;
                assert!(
                    co.abs() < 1e-9,
                    "at infinity at {:.0} deg",
                    phi.to_degrees()
                );
                assert!(direction.x.abs() < 1e-9 && (direction.y.abs() - 1.0).abs() < 1e-12);
            }
            Icr::Undefined => panic!("no centre at {:.0} deg", phi.to_degrees()),
        }
    }
    // At -180, 0 and 180 degrees the crank stands normal to the guide.
    assert_eq!(at_infinity, 3);
}

#[test]
fn the_slider_crank_s_closed_form_path_is_the_general_solver_s_answer() {
    for (m, plans) in [
        (load("slider_crank.toml"), true),
        (whitworth(), true),
        (load("knee_slot.toml"), true),
        (slider_block(), false),
    ] {
        same_as_the_general_solver(&m, plans);
    }
}

/// The sweep (closed form where `plans`) against the general solver alone over a full turn.
fn same_as_the_general_solver(m: &centrode::Mechanism, plans: bool) {
    let m = m.clone();
    let phis = degrees(-180.0, 180.0, 0.5);
    let mut fast = Sweeper::new(&m);
    // The slider-crank's rod turns about B and closes on the slide; the Whitworth lever about
    // O4, closing on the pin; the slotted knee's link about A (the driven shank then placed),
    // closing on the pin; a prismatic block leaves two equations: no plan.
    assert_eq!(
        !fast.closed_form_plans().is_empty(),
        plans,
        "{}: {} plans",
        m.points.len(),
        fast.closed_form_plans().len()
    );
    let mut general = Sweeper::new(&m);
    general.without_closed_form();
    let (mut a, mut b) = (Sweep::default(), Sweep::default());
    fast.run(&phis, &mut a);
    general.run(&phis, &mut b);
    if plans {
        let assembled = a.assembled.iter().filter(|&&v| v).count();
        assert!(
            fast.stats().closed_form_steps * 2 > assembled,
            "{} closed-form steps for {assembled} assembled inputs",
            fast.stats().closed_form_steps
        );
    }
    assert_eq!(a.assembled, b.assembled);
    let size = m.length_scale();
    let mut compared = 0;
    for k in 0..phis.len() {
        if !a.assembled[k] {
            continue;
        }
        compared += 1;
        for (p, q) in a.pose(k).iter().zip(b.pose(k)) {
            assert!((p - q).abs() <= 1e-12 * size, "input {k}: {p} against {q}");
        }
        for (p, q) in a.velocity(k).iter().zip(b.velocity(k)) {
            assert!((p - q).abs() <= 1e-9 * size, "input {k}: {p} against {q}");
        }
    }
    // The slider-cranks and the block turn through the whole circle, the slotted knee through
    // 150 degrees of it.
    assert!(
        compared * 5 >= phis.len() * 2,
        "{}: {compared} of {} inputs compared",
        m.points.len(),
        phis.len()
    );
}

#[test]
fn the_whitworth_lever_and_the_pin_s_relative_centre_follow_their_closed_forms() {
    let m = whitworth();
    let (b, s) = (m.point_index("B").unwrap(), m.point_index("S").unwrap());
    let (crank, lever) = (
        m.body_index("crank").unwrap(),
        m.body_index("lever").unwrap(),
    );
    let request = AnalysisRequest {
        phi: degrees(-180.0, 180.0, 1.0),
        ..AnalysisRequest::default()
    }
    .with_centre(crank, lever)
    .with_centre(lever, m.ground);
    let a = analyze(&m, &request);
    for (k, &phi) in request.phi.iter().enumerate() {
        assert!(a.sweep.assembled[k], "input {k}");
        let t = std::f64::consts::FRAC_PI_2 + phi;
        let pin = Vec2::new(0.0, 10.0) + 20.0 * Vec2::new(t.cos(), t.sin());
        let u = pin / pin.norm();
        let x = a.sweep.pose(k);
        let got = |p: usize| Vec2::new(x[2 * p], x[2 * p + 1]);
        assert!((got(b) - pin).norm() <= 1e-12 * 50.0, "B at input {k}");
        assert!((got(s) - 50.0 * u).norm() <= 1e-12 * 50.0, "S at input {k}");
        // Crank relative to lever: on the line O2-O4 (x = 0, Kennedy) and on the normal to the
        // slot through the pin: B + t perp(u) with B.x + t (-u.y) = 0.
        let n = Vec2::new(-u.y, u.x);
        let centres = a.centres_at(k);
        if n.x.abs() > 1e-6 {
            let want = pin - n * (pin.x / n.x);
            let p = centres[0].finite().expect("finite");
            let tol = 1e-9 * 50.0 * (1.0 + want.norm() / 50.0).powi(2);
            assert!(
                (p - want).norm() <= tol,
                "input {k}: {p:?} against {want:?}"
            );
        }
        assert_eq!(
            centres[1],
            Icr::Finite(Vec2::zeros()),
            "the lever turns about O4"
        );
    }
}

#[test]
fn slides_in_a_problem_file_are_checked_and_named_in_the_error() {
    let base = std::fs::read_to_string(problem_path("slider_crank.toml")).unwrap();
    let cases = [
        (
            "on = [\"G1\", \"G2\"]",
            "on = [\"G1\", \"G1\"]",
            "`on` names \"G1\" twice",
        ),
        (
            "on = [\"G1\", \"G2\"]",
            "on = [\"G1\", \"Q\"]",
            "unknown point \"Q\"",
        ),
        (
            "on = [\"G1\", \"G2\"]",
            "on = [\"G1\", \"B\"]",
            "no body holds both guide points \"G1\" and \"B\"",
        ),
        (
            "on = [\"G1\", \"G2\"]",
            "on = [\"G1\"]",
            "`on` is two point names (the guide's line), got 1",
        ),
        (
            "C = { x = 37.0, y = -5.0 }",
            "C = { x = 37.0, y = -4.5 }",
            "\"C\" is 0.5 off the line through \"G1\" and \"G2\" at the initial pose; put it on the guide (its foot there is x = 37, y = -5)",
        ),
        (
            "on = [\"G1\", \"G2\"]",
            "on = [\"G1\", \"G2\"]\nkind = \"prismatic\"\nslider = \"crank\"",
            "the slider \"crank\" does not hold \"C\"",
        ),
        (
            "on = [\"G1\", \"G2\"]",
            "on = [\"G1\", \"G2\"]\nkind = \"slot\"",
            "unknown kind \"slot\"; give \"pin-in-slot\"",
        ),
        (
            "on = [\"G1\", \"G2\"]",
            "on = [\"G1\", \"G2\"]\nstroke = [0.0, 1.0]",
            "unknown field `stroke`",
        ),
        (
            "point = \"C\"",
            "point = \"G1\"",
            "\"G1\" is a guide point itself",
        ),
        (
            "[driver]",
            "[[slides]]\npoint = \"C\"\non = [\"G2\", \"G1\"]\n\n[driver]",
            "\"C\" already slides on \"ground\"",
        ),
    ];
    for (from, to, want) in cases {
        assert!(base.contains(from), "{from}");
        let text = base.replacen(from, to, 1);
        let err = centrode::problem::Problem::parse(&problem_path("slider_crank.toml"), &text)
            .and_then(|p| p.mechanism().map(|_| ()))
            .expect_err(want);
        let msg = err.to_string();
        assert!(msg.contains(want), "{to}: {msg}");
        assert!(msg.contains("slider_crank.toml"), "{msg}");
        if !want.contains("field") {
            let entry = if want.contains("already") {
                "[[slides]] 2 (line"
            } else {
                "[[slides]] 1 (line"
            };
            assert!(msg.contains(entry), "{msg}");
        }
    }
    // Guide points that coincide (fixed points belong to the ground, listed or not).
    let text = base
        .replace("G2 = { x = 80.0,", "G2 = { x = -20.0,")
        .replace(
            "ground = [\"A\", \"G1\", \"G2\"]",
            "ground = [\"A\", \"G1\"]",
        );
    let err = centrode::problem::Problem::parse(&problem_path("slider_crank.toml"), &text)
        .and_then(|p| p.mechanism().map(|_| ()))
        .expect_err("coincident guide points");
    let line = base.lines().position(|l| l == "[[slides]]").unwrap() + 1;
    assert!(
        err.to_string().contains(&format!(
            "[[slides]] 1 (line {line}): the guide points \"G1\" and \"G2\" coincide (-20, -5)"
        )),
        "{err}"
    );
    // A slide that leaves the mechanism without motion is a mobility error.
    let locked = base.replace(
        "[driver]",
        "[[slides]]\npoint = \"P\"\non = [\"G1\", \"G2\"]\n\n[driver]",
    );
    let locked = locked.replace("P = { x = 18.5, y = 8.0 }", "P = { x = 18.5, y = -5.0 }");
    let err = centrode::problem::Problem::parse(&problem_path("slider_crank.toml"), &locked)
        .and_then(|p| p.mechanism().map(|_| ()))
        .expect_err("locked");
    assert!(
        err.to_string().contains(
            "the mechanism has 0 degree(s) of freedom (6 moving coordinates, 4 rigid-body and 2 sliding equations)"
        ),
        "{err}"
    );
}

#[test]
fn a_slide_on_the_body_of_its_own_guide_is_refused() {
    let err = MechanismBuilder::new()
        .fixed("A", 0.0, 0.0)
        .fixed("D", 4.0, 0.0)
        .point("B", 0.0, 1.0)
        .point("C", 2.0, 1.0)
        .point("E", 4.0, 1.0)
        .body("ground", ["A", "D"])
        .body("crank", ["A", "B"])
        .body("coupler", ["B", "C", "E"])
        .body("rocker", ["D", "E"])
        .slide("C", ["B", "E"])
        .drive_relative("crank", "ground")
        .build()
        .expect_err("C is on the coupler");
    assert!(
        err.to_string()
            .contains("\"C\" belongs to \"coupler\", the body of its own guide"),
        "{err}"
    );
}

#[test]
fn free_points_of_a_slide_place_the_pin_on_its_guide() {
    // The pin C and the guide's point G1 among the design variables: every design's C stands
    // at the foot of its design point on the design's guide, so the initial pose assembles.
    let base = std::fs::read_to_string(problem_path("slider_crank.toml")).unwrap();
    let text = base.replace(
        "free = [\"A\", \"B\", \"P\"]",
        "free = [\"A\", \"B\", \"P\", \"C\", \"G1\"]",
    );
    assert_ne!(text, base);
    let sp = centrode::problem::Problem::parse(&problem_path("slider_crank.toml"), &text)
        .unwrap()
        .synthesis()
        .unwrap();
    let m = sp.mechanism();
    let (c, g1, g2) = (
        m.point_index("C").unwrap(),
        m.point_index("G1").unwrap(),
        m.point_index("G2").unwrap(),
    );
    let names: Vec<&str> = sp.variables().iter().map(|v| v.name.as_str()).collect();
    let at = |n: &str| names.iter().position(|&v| v == n).unwrap();
    let mut z = sp.initial_design();
    z[at("C.y")] += 3.0;
    z[at("G1.y")] -= 4.0;
    let mut x0 = vec![0.0; m.n_x()];
    sp.initial_coordinates(&z, &mut x0);
    let p = |i: usize| Vec2::new(x0[2 * i], x0[2 * i + 1]);
    let e = p(g2) - p(g1);
    let off = centrode::numeric::planar::cross(p(c) - p(g1), e) / e.norm();
    assert!(off.abs() < 1e-12, "C is {off} off its guide");
    assert_eq!(p(g1).y, -9.0, "the guide moves with its point");
    // The design's C is moved along the guide to the foot of (37, -2).
    let foot = p(g1) + e * ((Vec2::new(37.0, -2.0) - p(g1)).dot(&e) / e.norm_squared());
    assert!((p(c) - foot).norm() < 1e-12);
    // The analysis of such a design starts assembled and stays so.
    let design = centrode::analysis::check_design(m, &x0);
    assert_eq!(design, Ok(()));
}

#[test]
fn the_slider_s_stroke_and_quick_return_follow_their_closed_forms() {
    // Offset slider-crank (crank r = 10, rod l, offset e = 5): the slider's extremes where crank
    // and rod stand in line, x = sqrt((l +- r)^2 - e^2), at crank angles -asin(e / (l + r))
    // (extended) and 180 - asin(e / (l - r)) (folded); phi is the crank angle less 90 degrees.
    let m = load("slider_crank.toml");
    let request = AnalysisRequest {
        phi: degrees(0.0, 360.0, 0.01),
        ..AnalysisRequest::default()
    };
    let s = analyze(&m, &request).summary_of(&m);
    let t = s.slides[0].expect("assembled");
    let (l, r, e) = ((37.0f64 * 37.0 + 15.0 * 15.0).sqrt(), 10.0f64, 5.0f64);
    let (ext, fold) = (
        ((l + r).powi(2) - e * e).sqrt(),
        ((l - r).powi(2) - e * e).sqrt(),
    );
    assert!((t.max.0 - (ext - 37.0)).abs() < 1e-6, "{t:?}");
    assert!((t.min.0 - (fold - 37.0)).abs() < 1e-6, "{t:?}");
    assert!((t.stroke() - (ext - fold)).abs() < 2e-6);
    let at = |theta: f64| (theta.to_degrees() - 90.0).rem_euclid(360.0);
    let (th_ext, th_fold) = (
        -(e / (l + r)).asin(),
        std::f64::consts::PI - (e / (l - r)).asin(),
    );
    assert!(
        (t.max.1 - at(th_ext)).abs() <= 0.01,
        "{} against {}",
        t.max.1,
        at(th_ext)
    );
    assert!(
        (t.min.1 - at(th_fold)).abs() <= 0.01,
        "{} against {}",
        t.min.1,
        at(th_fold)
    );
    let (out, back) = t.strokes_deg();
    let want = (at(th_ext) - at(th_fold)).rem_euclid(360.0);
    assert!(
        (out - want).abs() <= 0.02 && (out + back - 360.0).abs() < 1e-9,
        "{out} {back}"
    );
    // A quick return: the offset makes the strokes unequal (about 183.9 and 176.1 degrees).
    assert!(out > 183.0 && back < 177.0, "{out} {back}");
    // Without slides a summary has no travel; streamed, the same as stored.
    assert!(analyze(&m, &request).summary().slides.is_empty());
}

#[test]
fn a_prismatic_slider_block_translates_with_the_slider_and_keeps_its_angle() {
    // The slider-crank's pin C carries a block C-D in a prismatic pair with the guide: D stays
    // at C + (8, 2), the block's centre relative to the ground is at infinity normal to the
    // guide, and the rod's centre is that of the pin-in-slot slider-crank.
    let m = slider_block();
    let (c, d) = (m.point_index("C").unwrap(), m.point_index("D").unwrap());
    let (rod, block, ground) = (
        m.body_index("rod").unwrap(),
        m.body_index("block").unwrap(),
        m.ground,
    );
    let request = AnalysisRequest {
        phi: degrees(-180.0, 180.0, 1.0),
        ..AnalysisRequest::default()
    }
    .with_centre(rod, ground)
    .with_centre(block, ground)
    .with_centre(rod, block);
    let a = analyze(&m, &request);
    let plain = load("slider_crank.toml");
    let pin = analyze(
        &plain,
        &AnalysisRequest {
            centres: vec![(plain.body_index("rod").unwrap(), plain.ground)],
            frames: Vec::new(),
            ..request.clone()
        },
    );
    let pc = plain.point_index("C").unwrap();
    for k in 0..request.phi.len() {
        assert!(a.sweep.assembled[k], "input {k}");
        let x = a.sweep.pose(k);
        let xp = pin.sweep.pose(k);
        assert!((x[2 * c] - xp[2 * pc]).abs() < 1e-10 && (x[2 * c + 1] + 5.0).abs() < 1e-10);
        assert!((x[2 * d] - x[2 * c] - 8.0).abs() < 1e-10, "input {k}");
        assert!(
            (x[2 * d + 1] - x[2 * c + 1] - 2.0).abs() < 1e-10,
            "input {k}"
        );
        let centres = a.centres_at(k);
        match centres[1] {
            Icr::AtInfinity { direction } => {
                assert!(direction.x.abs() < 1e-12 && (direction.y.abs() - 1.0).abs() < 1e-12)
            }
            other => panic!("the block translates: {other:?}"),
        }
        let joint = centres[2].finite().expect("the joint C");
        assert!((joint - Vec2::new(x[2 * c], x[2 * c + 1])).norm() < 1e-12 * 100.0);
        match (centres[0], pin.centres_at(k)[0]) {
            (Icr::Finite(p), Icr::Finite(q)) => {
                assert!(
                    (p - q).norm() <= 1e-9 * (1.0 + q.norm()),
                    "input {k}: {p:?} {q:?}"
                )
            }
            (Icr::AtInfinity { .. }, Icr::AtInfinity { .. }) => {}
            other => panic!("input {k}: {other:?}"),
        }
    }
    // In a file: kind = "prismatic", with the slider named where the point has two bodies.
    let base = std::fs::read_to_string(problem_path("slider_crank.toml")).unwrap();
    let text = base
        .replace(
            "P = { x = 18.5, y = 8.0 }",
            "P = { x = 18.5, y = 8.0 }\nD = { x = 45.0, y = -3.0 }",
        )
        .replace(
            "rod = [\"B\", \"C\", \"P\"]",
            "rod = [\"B\", \"C\", \"P\"]\nblock = [\"C\", \"D\"]",
        )
        .replace(
            "on = [\"G1\", \"G2\"]",
            "on = [\"G1\", \"G2\"]\nkind = \"prismatic\"\nslider = \"block\"",
        );
    let parse = |t: &str| {
        centrode::problem::Problem::parse(&problem_path("slider_crank.toml"), t)
            .and_then(|p| p.mechanism())
    };
    let m = parse(&text).expect("a slider block");
    assert_eq!(m.slides[0].slider, m.body_index("block"));
    for (from, to, want) in [
        (
            "slider = \"block\"",
            "",
            "\"C\" belongs to \"rod\", \"block\": name the slider",
        ),
        (
            "slider = \"block\"",
            "slider = \"crank\"",
            "the slider \"crank\" does not hold \"C\"",
        ),
        (
            "slider = \"block\"",
            "slider = \"blok\"",
            "unknown body \"blok\"",
        ),
        (
            "kind = \"prismatic\"\n",
            "",
            "`slider` names the body of a prismatic pair",
        ),
    ] {
        let err = parse(&text.replace(from, to)).expect_err(want).to_string();
        assert!(err.contains(want) && err.contains("[[slides]] 1"), "{err}");
    }
}

#[test]
fn an_aligned_slider_crank_passes_its_dead_centres_with_the_slider_at_rest() {
    // No offset: crank, rod and guide in line at phi = -90 and 90 degrees (crank along the
    // guide). The sweep passes through both, the slider's speed vanishes there, the stroke is
    // twice the crank, and the strokes take half a turn each.
    let base = std::fs::read_to_string(problem_path("slider_crank.toml")).unwrap();
    let mut text = base.clone();
    for (from, to) in [
        ("G1 = { x = -20.0, y = -5.0,", "G1 = { x = -20.0, y = 0.0,"),
        ("G2 = { x = 80.0, y = -5.0,", "G2 = { x = 80.0, y = 0.0,"),
        ("C = { x = 37.0, y = -5.0 }", "C = { x = 37.0, y = 0.0 }"),
    ] {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let m = centrode::problem::Problem::parse(&problem_path("slider_crank.toml"), &text)
        .unwrap()
        .mechanism()
        .unwrap();
    let c = m.point_index("C").unwrap();
    let request = AnalysisRequest {
        phi: degrees(-180.0, 180.0, 1.0),
        ..AnalysisRequest::default()
    };
    let a = analyze(&m, &request);
    assert!(
        a.sweep.assembled.iter().all(|&v| v),
        "every input assembles"
    );
    for (k, &phi) in request.phi.iter().enumerate() {
        let v = a.sweep.velocity(k)[2 * c];
        // dx_C/dphi = -r sin t (1 + r cos t / sqrt(l^2 - r^2 sin^2 t)), t = 90 deg + phi.
        let t = std::f64::consts::FRAC_PI_2 + phi;
        let l2 = 37.0f64 * 37.0 + 10.0 * 10.0;
        let want = -10.0 * t.sin() * (1.0 + 10.0 * t.cos() / (l2 - 100.0 * t.sin().powi(2)).sqrt());
        assert!(
            (v - want).abs() < 1e-9 * 100.0,
            "{:.0} deg: {v} against {want}",
            phi.to_degrees()
        );
        if (phi.to_degrees().abs() - 90.0).abs() < 1e-9 {
            assert!(
                v.abs() < 1e-9,
                "at rest at {:.0} deg: {v}",
                phi.to_degrees()
            );
        }
    }
    let t = a.summary_of(&m).slides[0].unwrap();
    assert!((t.stroke() - 20.0).abs() < 1e-9, "{}", t.stroke());
    assert_eq!(t.strokes_deg(), (180.0, 180.0));
}

#[test]
fn the_synthesis_report_gives_each_slide_s_travel_as_an_analysis_of_its_design_does() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args([
            "synth",
            problem_path("slider_crank.toml").to_str().unwrap(),
            "--quiet",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = String::from_utf8_lossy(&run.stdout).to_string();
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    let slide = &result["mechanism"]["slides"][0];
    assert_eq!(slide["name"], "C on G1-G2");
    let [lo, hi] = [0, 1].map(|i| slide["travel"][i].as_f64().unwrap());
    let stroke = slide["stroke"].as_f64().unwrap();
    assert_eq!(stroke, hi - lo);
    assert!(
        text.contains(&format!(
            "slide of C on G1-G2: travel over the inputs swept from {lo:.4} to {hi:.4} mm (stroke {stroke:.4} mm)"
        )),
        "{text}"
    );
    // The design of best.toml analysed finely over the targets' inputs (0 to 330 degrees):
    // the report's extremes were sampled every 2 degrees at most, so they lie within the fine
    // ones and within a 2-degree sample's error of them.
    let best = centrode::problem::Problem::load(&out.join("best.toml")).unwrap();
    let m = best.mechanism().unwrap();
    let fine = analyze(
        &m,
        &AnalysisRequest {
            phi: degrees(0.0, 330.0, 0.01),
            ..AnalysisRequest::default()
        },
    )
    .summary_of(&m);
    let t = fine.slides[0].unwrap();
    assert!(
        t.min.0 <= lo + 1e-9 && hi <= t.max.0 + 1e-9,
        "{t:?} against {lo} {hi}"
    );
    assert!(
        lo - t.min.0 < 0.01 && t.max.0 - hi < 0.01,
        "{t:?} against {lo} {hi}"
    );
}

#[test]
fn the_stroke_analyze_prints_is_that_of_the_table_it_writes() {
    let dir = tempfile::tempdir().unwrap();
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args([
            "analyze",
            problem_path("slider_crank.toml").to_str().unwrap(),
        ])
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(run.status.success());
    let text = String::from_utf8_lossy(&run.stdout).to_string();
    let table = std::fs::read_to_string(dir.path().join("analysis.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|&h| h == "C_x").unwrap();
    // The guide runs along +x from G1 to G2 and C starts at x = 37.
    let travel: Vec<f64> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(col).unwrap().parse::<f64>().unwrap() - 37.0)
        .collect();
    let lo = travel.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = travel.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let line = format!(
        "slide of C on G1-G2: travel from {lo:.4} to {hi:.4} mm (stroke {:.4} mm)",
        hi - lo
    );
    assert!(text.contains(&line), "{line:?} in\n{text}");
}

#[test]
fn a_slide_s_travel_limits_are_checked_and_reported_held_or_broken() {
    // The offset slider-crank's pin travels from -7.4956 to 12.6729 mm over a turn.
    let path = problem_path("slider_crank.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let on = "on = [\"G1\", \"G2\"]";
    assert!(text.contains(on));
    let with = |travel: &str| text.replacen(on, &format!("{on}\ntravel = {travel}"), 1);
    let dir = tempfile::tempdir().unwrap();
    let analyze_text = |t: &str| {
        let file = dir.path().join("slider.toml");
        // The problem's data files (none here) resolve beside it.
        std::fs::write(&file, t).unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_centrode"))
            .args(["analyze"])
            .arg(&file)
            .arg("--out")
            .arg(dir.path().join("out"))
            .output()
            .unwrap();
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (ok, out, _) = analyze_text(&with("[-8.0, 13.0]"));
    assert!(ok && out.contains("within its travel -8 to 13 mm"), "{out}");
    let (ok, out, _) = analyze_text(&with("[-5.0, 10.0]"));
    assert!(ok, "{out}");
    assert!(
        out.contains("BEYOND its travel -5 to 10 mm: it goes to -7.4956 mm at 80 deg and to 12.6729 mm at 265 deg"),
        "{out}"
    );
    // The initial position may be either end of the travel.
    for (travel, says) in [
        (
            "[0.0, 13.0]",
            "BEYOND its travel 0 to 13 mm: it goes to -7.4956 mm at 80 deg",
        ),
        (
            "[-8.0, 0.0]",
            "BEYOND its travel -8 to 0 mm: it goes to 12.6729 mm at 265 deg",
        ),
    ] {
        let (ok, out, err) = analyze_text(&with(travel));
        assert!(ok && out.contains(says), "{travel}: {out}{err}");
    }
    for (travel, says) in [
        ("[5.0, 1.0]", "is empty"),
        ("[1.0, 5.0]", "leaves out the initial position"),
        ("[-1.0, inf]", "must be finite"),
    ] {
        let (ok, _, err) = analyze_text(&with(travel));
        assert!(
            !ok && err.contains("[[slides]] 1") && err.contains(says),
            "{travel}: {err}"
        );
    }
    // A travel for a point that slides on no guide, in code.
    let e = MechanismBuilder::new()
        .fixed("A", 0.0, 0.0)
        .fixed("B", 4.0, 0.0)
        .point("C", 1.0, 2.0)
        .point("D", 4.0, 3.0)
        .body("ground", ["A", "B"])
        .body("crank", ["A", "C"])
        .body("coupler", ["C", "D"])
        .body("rocker", ["B", "D"])
        .travel("C", [-1.0, 1.0])
        .drive_segment("A", "C")
        .build()
        .unwrap_err()
        .to_string();
    assert!(e.contains("slides on no guide"), "{e}");
}
