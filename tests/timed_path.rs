//! Path generation through five points at prescribed crank rotations: the crank-rocker
//! recovered from its own timed coupler points (the points in closed form), every four-bar's
//! crank turning by the prescribed rotations, and the solutions' files reproducing the points.

use centrode::numeric::planar::Vec2;
use centrode::synthesis::timed_path::{timed_path_four_bars, TimedPoint};

use crate::nine_point::coupler_point;

fn timed(inputs_deg: [f64; 5]) -> [TimedPoint; 5] {
    std::array::from_fn(|k| TimedPoint {
        point: coupler_point(inputs_deg[k].to_radians()),
        input: (inputs_deg[k] - inputs_deg[0]).to_radians(),
    })
}

fn check(inputs_deg: [f64; 5]) {
    let points = timed(inputs_deg);
    let found = timed_path_four_bars(&points, 1).unwrap();
    assert_eq!(found.paths, 16);
    assert!(
        found.finite <= 6,
        "at most the two-homogeneous count: {}",
        found.finite
    );
    let size = 40.0;
    let b0 = Vec2::new(0.0, 10.0);
    // The crank-rocker's crank (A at the origin; its pin where B is at the first point's
    // input), and the crank-rocker itself among the defect-free four-bars.
    let pin = {
        let phi = inputs_deg[0].to_radians();
        Vec2::new(-b0.y * phi.sin(), b0.y * phi.cos())
    };
    assert!(
        found
            .cranks
            .iter()
            .any(|c| c.ground.norm() < 1e-8 * size && (c.moving - pin).norm() < 1e-8 * size),
        "{inputs_deg:?}: the crank-rocker's crank among {:?}",
        found.cranks
    );
    let mut known = false;
    for f in &found.four_bars {
        // The crank turns by the prescribed rotations (to whole turns).
        for k in 0..5 {
            let d = f.inputs[k] - points[k].input;
            assert!(
                d.sin().abs() < 1e-9 && d.cos() > 0.0,
                "input {k}: {} vs {}",
                f.inputs[k],
                points[k].input
            );
        }
        assert!(found.cranks[f.crank].error < 1e-9 * size);
        if f.defect_free() {
            assert!(f.point_error < 1e-8 * f.mechanism.length_scale());
        }
        let x = f.mechanism.initial_coordinates();
        known |= Vec2::new(x[0], x[1]).norm() < 1e-8 * size
            && (Vec2::new(x[2], x[3]) - Vec2::new(40.0, 0.0)).norm() < 1e-8 * size
            && f.defect_free();
    }
    assert!(
        known,
        "{inputs_deg:?}: the crank-rocker meets its own points in order"
    );
}

#[test]
fn the_crank_rocker_is_found_through_its_own_five_timed_points() {
    check([0.0, 40.0, 80.0, 120.0, 160.0]);
    check([10.0, 35.0, 95.0, 170.0, 250.0]);
}

#[test]
fn five_timed_points_refuse_coincident_points() {
    let mut points = timed([0.0, 40.0, 80.0, 120.0, 160.0]);
    points[3].point = points[1].point;
    let e = timed_path_four_bars(&points, 1).unwrap_err();
    assert_eq!(e.to_string(), "points 2 and 4 coincide");
}

fn synthesis(name: &str) -> centrode::synthesis::SynthesisProblem {
    centrode::problem::Problem::load(&crate::common::problem_path(name))
        .unwrap()
        .synthesis()
        .unwrap()
}

#[test]
fn path_case3_s_exact_starts_each_meet_five_of_its_points_on_one_branch() {
    use centrode::synthesis::exact_starts::exact_starts;
    let sp = synthesis("path_case3.toml");
    let starts = exact_starts(&sp);
    assert!(starts.len() >= 4, "{} starts", starts.len());
    let (lo, hi) = sp.bounds();
    let t = &sp.targets()[0];
    let tracer = sp.mechanism().point_index("C").unwrap();
    for z in &starts {
        assert!(z
            .iter()
            .zip(&lo)
            .zip(&hi)
            .all(|((v, l), h)| l <= v && v <= h));
        let mut x0 = vec![0.0; 2 * sp.mechanism().points.len()];
        sp.design_coordinates(z, &mut x0);
        let mut phi = Vec::new();
        sp.target_inputs(0, z, sp.driver_angle(&x0).0, &mut phi);
        let mut m = sp.mechanism().clone();
        m.set_initial_coordinates(&x0);
        let a = centrode::analysis::analyze(
            &m,
            &centrode::analysis::AnalysisRequest {
                phi,
                ..Default::default()
            },
        );
        let size = m.length_scale();
        let met = (0..t.points.len())
            .filter(|&k| a.sweep.assembled[k])
            .filter(|&k| {
                (centrode::numeric::planar::point(a.sweep.pose(k), tracer) - t.points[k]).norm()
                    <= 1e-8 * size
            })
            .count();
        assert!(met >= 5, "a start meets {met} of the 18 points");
    }
    // Problems of other kinds have none.
    assert!(exact_starts(&synthesis("knee_fourbar.toml")).is_empty());
    assert!(exact_starts(&synthesis("path_case2.toml")).is_empty());
}
