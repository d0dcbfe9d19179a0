//! Instant centres: Kennedy against velocity analysis and against finite differences of
//! positions, over whole sweeps; centres at infinity and relative rest.

use centrode::kinematics::icr::{Icr, IcrSolver, KennedyPlan};
use centrode::kinematics::sweep::{Sweep, Sweeper};
use centrode::numeric::planar::{Vec2, Vec3};
use centrode::Mechanism;

use crate::common::{load, load_request, mech, mech_request};

fn sweep(m: &Mechanism, phis: &[f64]) -> (Sweep, f64) {
    let mut s = Sweeper::new(m);
    let mut out = Sweep::default();
    s.run(phis, &mut out);
    (out, s.solver.length)
}

/// Distance between two normalised homogeneous points, up to sign.
fn projective_distance(a: Vec3, b: Vec3) -> f64 {
    (a - b).norm().min((a + b).norm())
}

/// The named shipped mechanisms, the slider-crank and the Whitworth quick-return (slides).
fn with_slides<const N: usize>(names: [&'static str; N]) -> Vec<(&'static str, Mechanism)> {
    let mut v: Vec<(&'static str, Mechanism)> = names.iter().map(|&n| (n, load(n))).collect();
    v.push(("slider_crank.toml", load("slider_crank.toml")));
    v.push(("whitworth", crate::common::whitworth()));
    v.push(("slider block", crate::common::slider_block()));
    v
}

fn all_pairs(m: &Mechanism) -> Vec<(usize, usize)> {
    let n = m.bodies.len();
    (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .collect()
}

#[test]
fn kennedy_reaches_every_centre_of_both_paper_mechanisms_and_the_slider_mechanisms() {
    for (name, m) in with_slides(["paper_fourbar.toml", "paper_sixbar.toml"]) {
        let plan = KennedyPlan::new(&m);
        for (i, j) in all_pairs(&m) {
            assert!(plan.reaches(i, j), "{name}: ({i}, {j})");
        }
    }
}

#[test]
fn kennedy_centres_match_velocity_analysis_over_whole_sweeps() {
    for (name, m) in with_slides(["paper_fourbar.toml", "paper_sixbar.toml"]) {
        // The crank's full turn in steps of 1 degree, past 0 and 180 (the slider-crank's rod
        // centre at infinity) and a step off them.
        let phi: Vec<f64> = (-180..=180)
            .map(|d| f64::from(d).to_radians())
            .chain([0.5f64.to_radians()])
            .collect();
        let req = centrode::analysis::AnalysisRequest {
            phi,
            ..Default::default()
        };
        let (s, length) = sweep(&m, &req.phi);
        let mut icr = IcrSolver::new(&m);
        let mut worst: f64 = 0.0;
        for k in 0..s.len() {
            assert!(s.assembled[k] && s.has_velocity[k]);
            icr.kennedy(s.pose(k), length);
            for (i, j) in all_pairs(&m) {
                let hk = icr.kennedy_homogeneous(i, j).expect("Kennedy reaches it");
                // A slider block at the end of its stroke rests relative to the guide: no
                // velocity centre (Kennedy's at infinity is its limit).
                let Some(hv) = icr.velocity_homogeneous(i, j, s.pose(k), s.velocity(k), length)
                else {
                    assert_eq!(name, "slider block", "({i}, {j}) at input {k}");
                    continue;
                };
                worst = worst.max(projective_distance(hk, hv));
                if let (Icr::Finite(a), Icr::Finite(b)) = (
                    Icr::from_homogeneous(hk, length),
                    Icr::from_homogeneous(hv, length),
                ) {
                    let tol = 1e-9 * length * (1.0 + (a.norm() / length).powi(2));
                    assert!(
                        (a - b).norm() < tol,
                        "{name} phi {k}: ({i},{j}) {a:?} vs {b:?}"
                    );
                }
            }
        }
        assert!(worst < 1e-10, "{name}: worst projective distance {worst}");
    }
}

#[test]
fn kennedy_centres_match_finite_differences_of_positions() {
    // Five-point central differences of the sweep give the velocities independently of the
    // velocity analysis; the centre is where both bodies' velocity fields agree.
    for (name, m) in with_slides(["paper_fourbar.toml", "paper_sixbar.toml"]) {
        let h = 1e-3;
        let base: Vec<f64> = (-180..180)
            .step_by(7)
            .map(|d| (d as f64).to_radians())
            .collect();
        let mut phis = Vec::new();
        for &p in &base {
            phis.extend([p, p - 2.0 * h, p - h, p + h, p + 2.0 * h]);
        }
        let (s, length) = sweep(&m, &phis);
        let mut icr = IcrSolver::new(&m);
        for b in 0..base.len() {
            let k = 5 * b;
            let n_x = m.n_x();
            let xd: Vec<f64> = (0..n_x)
                .map(|c| {
                    let f = |o: usize| s.pose(k + o)[c];
                    (f(1) - 8.0 * f(2) + 8.0 * f(3) - f(4)) / (12.0 * h)
                })
                .collect();
            icr.kennedy(s.pose(k), length);
            for (i, j) in all_pairs(&m) {
                let hk = icr.kennedy_homogeneous(i, j).unwrap();
                let Some(hf) = icr.velocity_homogeneous(i, j, s.pose(k), &xd, length) else {
                    assert_eq!(name, "slider block", "({i}, {j}) at {k}");
                    continue;
                };
                let d = projective_distance(hk, hf);
                assert!(
                    d < 1e-9,
                    "{name} at {} deg, ({i},{j}): {d}",
                    base[b].to_degrees()
                );
            }
        }
    }
}

#[test]
fn paper_sixbar_centres_use_the_corrected_kennedy_lines() {
    // The paper's Eq. 24 and 25 with the corrected sign, written out by hand at the initial pose.
    let m = load("paper_sixbar.toml");
    let x = m.initial_coordinates();
    let p = |i: usize| Vec2::new(x[2 * i], x[2 * i + 1]);
    let (a, b, p1, p2, p3, p4, p5) = (p(0), p(1), p(2), p(3), p(4), p(5), p(6));
    let solve = |r1: (Vec2, Vec2), r2: (Vec2, Vec2)| {
        // Line through P and Q: (yQ - yP) x - (xQ - xP) y = xP (yQ - yP) - yP (xQ - xP).
        let row = |(pp, qq): (Vec2, Vec2)| {
            (
                (qq.y - pp.y),
                -(qq.x - pp.x),
                pp.x * (qq.y - pp.y) - pp.y * (qq.x - pp.x),
            )
        };
        let (a1, b1, c1) = row(r1);
        let (a2, b2, c2) = row(r2);
        let det = a1 * b2 - a2 * b1;
        Vec2::new((c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det)
    };
    let p13 = solve((a, p1), (b, p2));
    let p46 = solve((p4, p5), (p3, p2));
    let p16 = solve((b, p46), (p3, p13));
    let mut icr = IcrSolver::new(&m);
    let length = m.length_scale();
    icr.kennedy(&x, length);
    let got = |i, j| icr.kennedy_centre(i, j, length).unwrap().finite().unwrap();
    assert!((got(2, 0) - p13).norm() < 1e-10);
    assert!((got(5, 3) - p46).norm() < 1e-10);
    assert!((got(5, 0) - p16).norm() < 1e-10);
}

#[test]
fn parallelogram_coupler_centre_is_at_infinity() {
    let (m, req) = mech_request(
        r#"
[points]
A  = { x = 0.0, y = 0.0, fixed = true }
B  = { x = 3.0, y = 0.0, fixed = true }
P1 = { x = 0.0, y = 2.0 }
P2 = { x = 3.0, y = 2.0 }
[bodies]
ground = ["A", "B"]
crank = ["A", "P1"]
coupler = ["P1", "P2"]
rocker = ["B", "P2"]
[driver]
body = "crank"
relative_to = "ground"
[analysis]
phi_deg = [0.0, 30.0, -45.0]
icr = [["coupler", "ground"]]
"#,
    );
    let phis = req.phi.clone();
    let (s, length) = sweep(&m, &phis);
    let mut icr = IcrSolver::new(&m);
    for k in 0..phis.len() {
        assert!(s.assembled[k]);
        icr.kennedy(s.pose(k), length);
        let crank_dir = Vec2::new(-(phis[k].sin()), phis[k].cos());
        for c in [
            icr.kennedy_centre(2, 0, length).unwrap(),
            icr.velocity_centre(2, 0, s.pose(k), s.velocity(k), length),
        ] {
            match c {
                Icr::AtInfinity { direction } => {
                    assert!(direction.dot(&crank_dir).abs() > 1.0 - 1e-9)
                }
                other => panic!("expected a centre at infinity, got {other:?}"),
            }
        }
    }
    let a = centrode::analysis::analyze(&m, &req);
    let csv = String::from_utf8(centrode::report::analysis_csv(
        &m,
        &req,
        &a,
        Default::default(),
    ))
    .unwrap();
    for line in csv.lines().skip(1) {
        assert!(
            line.contains(",,"),
            "a centre at infinity leaves its fields empty: {line}"
        );
        assert!(!line.contains("NaN") && !line.contains("inf"));
    }
}

#[test]
fn a_centre_kennedy_leaves_undefined_comes_from_the_velocity_analysis() {
    // centre_from: Kennedy's centre where it is defined, otherwise the velocity analysis's
    // (and Undefined without a velocity).
    let m = load("paper_sixbar.toml");
    let (s, length) = sweep(&m, &[0.3]);
    let (x, xdot) = (s.pose(0), s.velocity(0));
    let icr = IcrSolver::new(&m);
    let mut compared = 0;
    for (i, j) in all_pairs(&m) {
        let by_velocity = icr.velocity_centre(i, j, x, xdot, length);
        if by_velocity == Icr::Undefined {
            continue;
        }
        for kennedy in [None, Some(Icr::Undefined)] {
            assert_eq!(
                icr.centre_from(kennedy, i, j, x, Some(xdot), length),
                by_velocity,
                "({i}, {j}) from {kennedy:?}"
            );
            assert_eq!(
                icr.centre_from(kennedy, i, j, x, None, length),
                Icr::Undefined
            );
        }
        let given = Icr::Finite(Vec2::new(1.0, 2.0));
        assert_eq!(
            icr.centre_from(Some(given), i, j, x, Some(xdot), length),
            given
        );
        compared += 1;
    }
    assert!(compared >= 10, "{compared} pairs compared");
}

#[test]
fn rocker_at_rest_has_no_velocity_centre_but_keeps_its_kennedy_centre() {
    // Crank A-P1 and coupler P1-P2 are collinear at phi = 0: the rocker B-P2 is momentarily at
    // rest relative to the ground; its centre is the pivot B, which Kennedy still gives.
    let m = mech(
        r#"
[points]
A  = { x = 0.0, y = 0.0, fixed = true }
B  = { x = 3.0, y = 2.0, fixed = true }
P1 = { x = 1.0, y = 0.0 }
P2 = { x = 3.0, y = 0.0 }
[bodies]
ground = ["A", "B"]
crank = ["A", "P1"]
coupler = ["P1", "P2"]
rocker = ["B", "P2"]
[driver]
body = "crank"
relative_to = "ground"
"#,
    );
    let (s, length) = sweep(&m, &[0.0]);
    let mut icr = IcrSolver::new(&m);
    icr.kennedy(s.pose(0), length);
    assert_eq!(
        icr.velocity_centre(3, 0, s.pose(0), s.velocity(0), length),
        Icr::Undefined
    );
    let c = icr.centre(3, 0, s.pose(0), Some(s.velocity(0)), length);
    assert_eq!(c, Icr::Finite(Vec2::new(3.0, 2.0)));
}

#[test]
fn a_solver_for_some_pairs_answers_them_as_the_full_solver_does() {
    // A restricted solver stores only the centres asked for (primary or secondary) and reads
    // the other primaries from the pose: its answers must be the full solver's, also after a
    // Jacobian evaluation (which stores every primary) and back.
    for name in ["paper_fourbar.toml", "paper_sixbar.toml"] {
        let (m, req) = load_request(name);
        let (s, length) = sweep(&m, &req.phi);
        let pairs = all_pairs(&m);
        // One primary pair (a joint) and the last secondary one.
        let plan = KennedyPlan::new(&m);
        let (pi, pj, _) = plan.primary[0];
        let last = plan.steps.last().expect("a secondary centre");
        let asked = [(pj, pi), (last.k, last.i)];
        let mut full = IcrSolver::new(&m);
        let mut some = IcrSolver::for_pairs(&m, &asked);
        for k in 0..s.len() {
            if k % 7 == 3 {
                some.kennedy_with_jacobian(s.pose(k), length);
            }
            full.kennedy(s.pose(k), length);
            some.kennedy(s.pose(k), length);
            for &(i, j) in &asked {
                assert_eq!(
                    some.kennedy_homogeneous(i, j),
                    full.kennedy_homogeneous(i, j),
                    "{name}, input {k}, pair ({i}, {j})"
                );
            }
            // A primary pair not asked for is not answered (not a stale value).
            for &(i, j) in &pairs {
                let is_primary = plan
                    .primary
                    .iter()
                    .any(|&(a, b, _)| (a, b) == (i.min(j), i.max(j)));
                if is_primary && !asked.iter().any(|&(a, b)| (a.min(b), a.max(b)) == (i, j)) {
                    assert_eq!(some.kennedy_homogeneous(i, j), None, "{name}: ({i}, {j})");
                }
            }
        }
    }
}

#[test]
fn centres_of_many_poses_equal_the_pose_by_pose_centres_bit_for_bit() {
    // `kennedy_poses` evaluates four poses at once where it can and falls back pose by pose
    // where some lane's lines are degenerate: both must give exactly the single-pose values.
    // A pose with a joint moved onto a fixed pivot (no line through the two) forces the
    // fallback in the middle of a block; 361 + 1 poses leave a partial last block.
    let bits = |c: Option<Vec3>| c.map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]);
    for name in ["paper_fourbar.toml", "paper_sixbar.toml"] {
        let (m, req) = load_request(name);
        let (s, length) = sweep(&m, &req.phi);
        let mut poses = s.x.clone();
        let n_x = s.n_x;
        let plan = KennedyPlan::new(&m);
        // A degenerate pose at index 5: the second joint of the first step's first line on
        // the first fixed pivot.
        let (_, _, p0) = plan.primary[0];
        let (_, _, p1) = plan.primary[2];
        let mut bad = poses[5 * n_x..6 * n_x].to_vec();
        bad[2 * p1] = bad[2 * p0];
        bad[2 * p1 + 1] = bad[2 * p0 + 1];
        poses[5 * n_x..6 * n_x].copy_from_slice(&bad);
        poses.extend_from_slice(&bad);
        let n = poses.len() / n_x;
        let requests = req.centres.clone();
        let every = all_pairs(&m);
        let cases: [(IcrSolver, &[(usize, usize)]); 3] = [
            (IcrSolver::for_pairs(&m, &requests), &requests),
            (IcrSolver::new(&m), &every),
            // Asked for the requests only, answering every pair (None where not stored).
            (IcrSolver::for_pairs(&m, &requests), &every),
        ];
        for (case, (mut solver, pairs)) in cases.into_iter().enumerate() {
            let mut single = solver.clone();
            let mut out = vec![None; n * pairs.len()];
            solver.kennedy_poses(&poses, length, pairs, &mut out);
            let mut degenerate = 0;
            for k in 0..n {
                single.kennedy(&poses[k * n_x..(k + 1) * n_x], length);
                for (p, &(i, j)) in pairs.iter().enumerate() {
                    let want = single.kennedy_homogeneous(i, j);
                    degenerate += usize::from(want.is_none());
                    assert_eq!(
                        bits(out[k * pairs.len() + p]),
                        bits(want),
                        "{name}, case {case}, pose {k}, pair ({i}, {j})"
                    );
                }
            }
            assert!(
                degenerate > 0,
                "{name}, case {case}: the degenerate pose has no centre"
            );
        }
    }
}

#[test]
fn kennedy_jacobians_match_finite_differences_of_the_pose() {
    // d(normalised centre)/dx by the product rule (slides' normals included) against central
    // differences, at poses of the sweep and off it; the slider block also with its guide
    // inclined (no component of the guide's direction or normal zero).
    let mut mechanisms = with_slides(["paper_fourbar.toml", "paper_sixbar.toml"]);
    mechanisms.push((
        "inclined slider block",
        crate::common::slider_block_turned(30.0),
    ));
    mechanisms.push((
        "inclined slider block listed in another order",
        crate::common::slider_block_reordered(30.0),
    ));
    for (name, m) in mechanisms {
        let phis: Vec<f64> = (-170..180)
            .step_by(23)
            .map(|d| f64::from(d).to_radians())
            .collect();
        let (s, length) = sweep(&m, &phis);
        let mut icr = IcrSolver::new(&m);
        let pairs = all_pairs(&m);
        let n_x = m.n_x();
        let h = 1e-6 * length;
        let mut compared = 0;
        for k in 0..s.len() {
            let x = s.pose(k).to_vec();
            icr.kennedy_with_jacobian(&x, length);
            let base: Vec<Option<Vec3>> = pairs
                .iter()
                .map(|&(i, j)| icr.kennedy_homogeneous(i, j))
                .collect();
            let jac: Vec<Vec<f64>> = pairs
                .iter()
                .map(|&(i, j)| icr.kennedy_jacobian(i, j).to_vec())
                .collect();
            for c in 0..n_x {
                let at = |t: f64, icr: &mut IcrSolver| {
                    let mut xp = x.clone();
                    xp[c] += t;
                    icr.kennedy(&xp, length);
                    pairs
                        .iter()
                        .map(|&(i, j)| icr.kennedy_homogeneous(i, j))
                        .collect::<Vec<_>>()
                };
                let (plus, minus) = (at(h, &mut icr), at(-h, &mut icr));
                for (p, &(i, j)) in pairs.iter().enumerate() {
                    let (Some(b), Some(a), Some(z)) = (base[p], plus[p], minus[p]) else {
                        continue;
                    };
                    // The same sign as the base point (homogeneous points are defined up to it).
                    let align = |v: Vec3| if v.dot(&b) < 0.0 { -v } else { v };
                    let fd = (align(a) - align(z)) / (2.0 * h);
                    for r in 0..3 {
                        let an = jac[p][r * n_x + c];
                        assert!(
                            (fd[r] - an).abs() <= 1e-5 * (1.0 + an.abs()) / length,
                            "{name} pose {k}, ({i},{j}) row {r} column {c}: {an} against {fd}",
                            fd = fd[r]
                        );
                    }
                    compared += 1;
                }
            }
        }
        assert!(compared > 100, "{name}: {compared}");
    }
}

#[test]
fn a_homogeneous_point_is_finite_at_infinity_or_undefined_as_its_coordinates_say() {
    let of = |x: f64, y: f64, z: f64| Icr::from_homogeneous(Vec3::new(x, y, z), 2.0);
    // Finite: (x, y) / z in units of the length.
    assert_eq!(of(2.0, 4.0, 2.0), Icr::Finite(Vec2::new(2.0, 4.0)));
    // At infinity where z is below FAR of |(x, y)|: the unit direction.
    assert_eq!(
        of(3.0, 0.0, 0.0),
        Icr::AtInfinity {
            direction: Vec2::new(1.0, 0.0)
        }
    );
    assert_eq!(
        of(0.0, -2.0, 1e-13),
        Icr::AtInfinity {
            direction: Vec2::new(0.0, -1.0)
        }
    );
    // Undefined: the zero point, and any coordinate not finite (each one alone).
    assert_eq!(of(0.0, 0.0, 0.0), Icr::Undefined);
    for bad in [f64::NAN, f64::INFINITY] {
        assert_eq!(of(bad, 1.0, 1.0), Icr::Undefined);
        assert_eq!(of(1.0, bad, 1.0), Icr::Undefined);
        assert_eq!(of(1.0, 1.0, bad), Icr::Undefined);
    }
}
