//! Second-order kinematics: accelerations per unit input, body angles and their rates, time
//! derivatives at an input speed, and centres in a moving body's frame (the moving centrode).

use centrode::analysis::{analyze, Analysis, AnalysisRequest, InputSpeed};
use centrode::numeric::planar::point;
use centrode::Mechanism;

use crate::common::{load_request, mech_request};

/// The paper's six-bar driven by link 6 relative to the moving link 3 (a relative driver).
fn relative_sixbar() -> (Mechanism, AnalysisRequest) {
    let text = std::fs::read_to_string(crate::common::problem_path("paper_sixbar.toml"))
        .unwrap()
        .replace(
            "segment = [\"P3\", \"P4\"]",
            "body = \"link6\"\nrelative_to = \"link3\"",
        );
    mech_request(&text)
}

fn cases() -> Vec<(&'static str, Mechanism, AnalysisRequest)> {
    let mut v: Vec<(&'static str, Mechanism, AnalysisRequest)> = [
        "paper_fourbar.toml",
        "paper_sixbar.toml",
        "crank_rocker.toml",
        "knee_sixbar.toml",
        "hoeken.toml",
        "slider_crank.toml",
    ]
    .into_iter()
    .map(|n| {
        let (m, r) = load_request(n);
        (n, m, r)
    })
    .collect();
    let block = crate::common::slider_block();
    let r = AnalysisRequest::degrees(-180.0, 180.0, 1.0);
    v.push(("slider block", block, r));
    let (m, r) = relative_sixbar();
    v.push(("paper_sixbar with a relative driver", m, r));
    let lengths = |from: f64, to: f64, n: usize| AnalysisRequest {
        phi: (0..=n)
            .map(|k| from + (to - from) * k as f64 / n as f64)
            .collect(),
        ..AnalysisRequest::default()
    };
    v.push((
        "actuated rocker",
        crate::common::actuated_rocker(),
        lengths(-0.6, 3.6, 84),
    ));
    v.push((
        "slide-driven slider-crank",
        crate::common::slide_driven_slider_crank(),
        lengths(-7.0, 12.0, 95),
    ));
    // The pin B at |O4 B| = 30 + s from the lever's pivot, 10 to 30 from O2 = (0, 10).
    v.push((
        "slide-driven Whitworth",
        crate::common::slide_driven_whitworth(),
        lengths(-19.0, -1.0, 90),
    ));
    v
}

/// Analyses at phi - h, phi, phi + h for every input of `phis`, with accelerations.
fn stencil(m: &Mechanism, phis: &[f64], h: f64) -> Analysis {
    let mut req = AnalysisRequest::default().with_accelerations();
    for &p in phis {
        req.phi.extend([p - h, p, p + h]);
    }
    analyze(m, &req)
}

#[test]
fn accelerations_are_the_derivatives_of_the_velocities() {
    let h = 1e-5;
    for (name, m, req) in cases() {
        let phis: Vec<f64> = req.phi.iter().copied().step_by(7).collect();
        let a = stencil(&m, &phis, h);
        let l = m.length_scale();
        let mut checked = 0;
        for k in 0..phis.len() {
            let (lo, mid, hi) = (3 * k, 3 * k + 1, 3 * k + 2);
            if !(a.sweep.has_velocity[lo] && a.sweep.has_velocity[hi]) {
                continue;
            }
            let Some(acc) = a.acceleration(mid) else {
                continue;
            };
            let (vl, vh) = (a.sweep.velocity(lo), a.sweep.velocity(hi));
            for i in 0..acc.len() {
                let fd = (vh[i] - vl[i]) / (2.0 * h);
                assert!(
                    (acc[i] - fd).abs() <= 1e-5 * l.max(acc[i].abs()),
                    "{name}: coordinate {i} at {} deg: {} against {fd}",
                    phis[k].to_degrees(),
                    acc[i]
                );
            }
            checked += 1;
        }
        assert!(
            checked >= phis.len() / 2,
            "{name}: only {checked} inputs checked"
        );
    }
}

#[test]
fn body_rates_are_the_derivatives_of_the_body_angles() {
    let h = 1e-5;
    for (name, m, req) in cases() {
        let phis: Vec<f64> = req.phi.iter().copied().step_by(11).collect();
        let a = stencil(&m, &phis, h);
        let bodies = a.body_motion(&m);
        let mut checked = 0;
        for body in &bodies {
            for k in 0..phis.len() {
                let (lo, mid, hi) = (3 * k, 3 * k + 1, 3 * k + 2);
                let (Some(w), Some(al), Some(wl), Some(wh)) = (
                    body.omega[mid],
                    body.alpha[mid],
                    body.omega[lo],
                    body.omega[hi],
                ) else {
                    continue;
                };
                let dtheta = (body.angle[hi] - body.angle[lo]) / (2.0 * h);
                let domega = (wh - wl) / (2.0 * h);
                let b = &m.bodies[body.body].name;
                assert!(
                    (w - dtheta).abs() <= 1e-6 * w.abs().max(1.0),
                    "{name} {b}: omega {w} vs {dtheta}"
                );
                assert!(
                    (al - domega).abs() <= 1e-5 * al.abs().max(1.0),
                    "{name} {b}: alpha {al} vs {domega}"
                );
                checked += 1;
            }
        }
        // Inputs where a stencil point does not assemble are skipped: at least half of them
        // compared, for every body.
        assert!(
            checked >= bodies.len() * phis.len() / 2,
            "{name}: only {checked} of {} body-inputs compared",
            bodies.len() * phis.len()
        );
    }
}

#[test]
fn a_crank_turning_at_unit_rate_has_centripetal_acceleration_and_a_continuous_angle() {
    // crank_rocker: the crank A-B turns with the input, so x_B'' = -(x_B - x_A), omega = 1,
    // alpha = 0 and its angle is the input itself, through a full turn.
    let (m, req) = load_request("crank_rocker.toml");
    let a = analyze(&m, &req.clone().with_accelerations());
    let (pa, pb) = (m.point_index("A").unwrap(), m.point_index("B").unwrap());
    let crank = m.body_index("crank").unwrap();
    let motion = a.body_motion(&m);
    let cm = motion.iter().find(|b| b.body == crank).unwrap();
    for k in 0..a.sweep.len() {
        let x = a.sweep.pose(k);
        let acc = a.acceleration(k).unwrap();
        let expected = -(point(x, pb) - point(x, pa));
        assert!((point(acc, pb) - expected).norm() <= 1e-12);
        assert!((cm.omega[k].unwrap() - 1.0).abs() <= 1e-12);
        assert!(cm.alpha[k].unwrap().abs() <= 1e-12);
        assert!(
            (cm.angle[k] - a.sweep.phi[k]).abs() <= 1e-12,
            "angle {} at {}",
            cm.angle[k],
            a.sweep.phi[k]
        );
    }
}

/// The CSV's column `name` as numbers (None where empty).
fn column(csv: &str, name: &str) -> Vec<Option<f64>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let c = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    lines
        .map(|l| l.split(',').nth(c).unwrap().parse().ok())
        .collect()
}

#[test]
fn an_input_speed_turns_the_derivatives_into_time_derivatives() {
    let (m, req) = load_request("crank_rocker.toml");
    let req = req.with_accelerations();
    let cols = centrode::report::CsvColumns {
        velocities: true,
        angles: true,
    };
    let a = analyze(&m, &req);
    let per_input = String::from_utf8(centrode::report::analysis_csv(&m, &req, &a, cols)).unwrap();
    let mut timed = req.clone();
    timed.input_speed = Some(InputSpeed {
        speed: 2.0,
        acceleration: 3.0,
    });
    let in_time = String::from_utf8(centrode::report::analysis_csv(&m, &timed, &a, cols)).unwrap();
    for (v, acc) in [
        ("C_vx", "C_ax"),
        ("P_vy", "P_ay"),
        ("omega_rocker", "alpha_rocker"),
    ] {
        let (v1, a1) = (column(&per_input, v), column(&per_input, acc));
        let (v2, a2) = (column(&in_time, v), column(&in_time, acc));
        for k in 0..v1.len() {
            let (v1, a1, v2, a2) = (
                v1[k].unwrap(),
                a1[k].unwrap(),
                v2[k].unwrap(),
                a2[k].unwrap(),
            );
            assert!((v2 - 2.0 * v1).abs() <= 1e-12 * v1.abs().max(1.0), "{v}");
            assert!(
                (a2 - (4.0 * a1 + 3.0 * v1)).abs() <= 1e-12 * a1.abs().max(1.0),
                "{acc}"
            );
        }
    }
    // Angles do not depend on the speed.
    assert_eq!(
        column(&per_input, "angle_rocker"),
        column(&in_time, "angle_rocker")
    );
}

#[test]
fn transmission_angles_are_reported_at_joints_of_two_binary_links() {
    // The knee four-bar: every joint of two moving links joins binary links.
    let (m, req) = load_request("knee_fourbar.toml");
    let a = analyze(&m, &req);
    let t = a.transmission(&m);
    assert!(!t.is_empty());
    for tr in &t {
        let centrode::kinematics::motion::TransmissionAt::Joint {
            joint: j,
            a: p,
            b: q,
        } = tr.at
        else {
            panic!("no slide: {:?}", tr.at);
        };
        for k in 0..a.sweep.len() {
            let x = a.sweep.pose(k);
            let (u, v) = (point(x, p) - point(x, j), point(x, q) - point(x, j));
            let expected = (u.dot(&v) / (u.norm() * v.norm())).clamp(-1.0, 1.0).acos();
            assert!((tr.angle[k].unwrap() - expected).abs() <= 1e-7);
        }
    }
}

/// Polyline length of the finite centres of request r.
fn arc_length(a: &Analysis, r: usize) -> f64 {
    let pts: Vec<_> = (0..a.sweep.len())
        .filter_map(|k| a.centres_at(k)[r].finite())
        .collect();
    pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

#[test]
fn fixed_and_moving_centrodes_roll_on_each_other_without_slipping() {
    let (m, req) = load_request("knee_fourbar.toml");
    let (shank, thigh) = (
        m.body_index("shank").unwrap(),
        m.body_index("thigh").unwrap(),
    );
    let x0 = m.initial_coordinates();
    let mut fine = AnalysisRequest::default()
        .with_centre(shank, thigh)
        .with_centre_in(shank, thigh, Some(shank))
        .with_centre_in(shank, thigh, Some(thigh));
    let (lo, hi) = req
        .phi
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &p| (a.min(p), b.max(p)));
    let n = 4000;
    fine.phi = (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect();
    let a = analyze(&m, &fine);
    assert!(a.sweep.assembled.iter().all(|&x| x));
    let (fixed, moving) = (arc_length(&a, 0), arc_length(&a, 1));
    assert!(fixed > 1.0, "the fixed centrode has length {fixed}");
    assert!(
        (fixed - moving).abs() <= 1e-4 * fixed,
        "fixed {fixed} vs moving {moving}"
    );
    // The thigh is the ground: its frame is the ground's.
    assert!((arc_length(&a, 2) - fixed).abs() <= 1e-12 * fixed);
    // At the initial pose both centrodes touch (the same point), and elsewhere the moving
    // centrode's point, carried by the shank, is the fixed one.
    let p0 = a.sweep.phi.iter().position(|&p| p.abs() < 1e-12);
    let k = p0.expect("the initial pose (input 0) is among the inputs");
    let (f, mv) = (
        a.centres_at(k)[0].finite().unwrap(),
        a.centres_at(k)[1].finite().unwrap(),
    );
    assert!((f - mv).norm() <= 1e-9);
    let (b0, b1) = m.base_pair(shank);
    let mut compared = 0;
    for k in (0..a.sweep.len()).step_by(97) {
        let x = a.sweep.pose(k);
        let (Some(f), Some(mv)) = (a.centres_at(k)[0].finite(), a.centres_at(k)[1].finite()) else {
            continue;
        };
        compared += 1;
        // Carry the moving-frame point with the shank: the same complex ratio to its base pair.
        let (e0, e) = (point(&x0, b1) - point(&x0, b0), point(x, b1) - point(x, b0));
        let c = mv - point(&x0, b0);
        let ratio = (
            c.dot(&e0) / e0.norm_squared(),
            centrode::numeric::planar::cross(e0, c) / e0.norm_squared(),
        );
        let carried = point(x, b0) + ratio.0 * e + ratio.1 * centrode::numeric::planar::perp(e);
        assert!((carried - f).norm() <= 1e-9 * m.length_scale(), "input {k}");
    }
    // The knee's centre is finite over its whole flexion: every sampled input compared.
    assert_eq!(compared, a.sweep.len().div_ceil(97));
}

#[test]
fn centre_frames_and_input_speeds_are_read_from_the_file_and_checked() {
    let text = std::fs::read_to_string(crate::common::problem_path("knee_fourbar.toml")).unwrap();
    let with = |icr: &str, extra: &str| {
        text.replace(
            "icr = [[\"shank\", \"thigh\"]]",
            &format!("icr = {icr}\n{extra}"),
        )
    };
    let ok = with(
        r#"[["shank", "thigh"], { body = "shank", relative_to = "thigh", frame = "shank" }]"#,
        "input_speed = 2.0",
    );
    let (m, req) = mech_request(&ok);
    assert_eq!(req.centres.len(), 2);
    assert_eq!(req.frame(0), None);
    assert_eq!(req.frame(1), m.body_index("shank"));
    assert_eq!(
        req.input_speed,
        Some(InputSpeed {
            speed: 2.0,
            acceleration: 0.0
        })
    );
    let parse = |t: &str| {
        let p = centrode::problem::Problem::parse(std::path::Path::new("knee.toml"), t)?;
        let m = p.mechanism()?;
        p.analysis_request(&m).map(|_| ())
    };
    for (t, entry, what) in [
        (
            with(
                r#"[{ body = "shank", relative_to = "thigh", frame = "femur" }]"#,
                "",
            ),
            "[analysis].icr[1]",
            "unknown body \"femur\"",
        ),
        (
            with(r#"[["shank", "thigh"]]"#, "input_acceleration = 1.0"),
            "[analysis].input_acceleration",
            "needs input_speed",
        ),
    ] {
        let e = parse(&t).unwrap_err().to_string();
        assert!(
            e.contains("knee.toml") && e.contains(entry) && e.contains(what),
            "{e}"
        );
    }
}

#[test]
fn a_slider_s_transmission_angle_is_the_rod_against_the_guide_s_normal_with_its_gradient() {
    // The offset slider-crank: at the pin C on the rod B-C, mu = the angle between C->B and
    // the guide's normal (90 degrees with the rod along the guide); sin(mu - 90) is the rod's
    // slope against the guide, (y_B - y_C) / l.
    use centrode::kinematics::motion::TransmissionAt;
    let (m, _) = load_request("slider_crank.toml");
    let req = AnalysisRequest::degrees(-180.0, 180.0, 3.0);
    let a = analyze(&m, &req);
    let t = a.transmission(&m);
    let (b, c) = (m.point_index("B").unwrap(), m.point_index("C").unwrap());
    let at = t
        .iter()
        .find(|t| matches!(t.at, TransmissionAt::Slide { .. }))
        .expect("a slide's transmission angle");
    assert_eq!(at.at.point(), c);
    let l = (37.0f64 * 37.0 + 15.0 * 15.0).sqrt();
    for k in 0..a.sweep.len() {
        let x = a.sweep.pose(k);
        let slope = (x[2 * b + 1] - x[2 * c + 1]) / l;
        // u = B - C against n = perp(G2 - G1) = (0, 100) direction: cos mu = u_y / |u|.
        let mu = at.angle[k].unwrap();
        assert!(
            (mu.cos() - slope).abs() < 1e-12,
            "input {k}: {mu} against {slope}"
        );
        // The gradient of cos mu against central differences.
        let (cval, grad) = at.at.cos(x);
        assert!((cval - slope).abs() < 1e-12);
        let h = 1e-6;
        for (p, g) in grad {
            for comp in 0..2 {
                let mut xp = x.to_vec();
                let mut xm = x.to_vec();
                xp[2 * p + comp] += h;
                xm[2 * p + comp] -= h;
                let fd = (at.at.cos(&xp).0 - at.at.cos(&xm).0) / (2.0 * h);
                assert!(
                    (fd - g[comp]).abs() < 1e-7,
                    "input {k} point {p}: {} against {fd}",
                    g[comp]
                );
            }
        }
    }
}
