//! Burmester's curves of four poses: every sampled dyad is rigid through the poses, the
//! curves pass through the crank-rocker's pivots and through the dyads of any fifth pose
//! (found independently by the five-pose homotopy).

use centrode::numeric::planar::Vec2;
use centrode::synthesis::burmester::{five_pose_dyads, Pose};
use centrode::synthesis::four_poses::four_pose_curves;

fn poses() -> [Pose; 5] {
    let sp =
        centrode::problem::Problem::load(std::path::Path::new("problems/motion_five_poses.toml"))
            .unwrap()
            .synthesis()
            .unwrap();
    let t = &sp.targets()[0];
    std::array::from_fn(|k| Pose {
        point: t.points[k],
        angle: t.angles[k],
    })
}

#[test]
fn every_sampled_dyad_is_rigid_and_the_curves_hold_the_dyads_of_a_fifth_pose() {
    let five = poses();
    let four = [five[0], five[1], five[2], five[3]];
    let curves = four_pose_curves(&four, 400, 5.0).unwrap();
    assert!(
        curves.points.len() >= 400,
        "{} samples",
        curves.points.len()
    );
    let spread = curves.window.1 / 5.0;
    for p in &curves.points {
        assert!(p.error <= 1e-9 * (spread + p.length), "{p:?}");
        assert!((p.circle - p.centre).norm() > 0.0);
    }
    // The lines are 2 * 5 * spread / 399 apart; the curve through a point has a sample within
    // a few of those (its circle point a little further: the curve maps with some gain).
    let near = |g: Vec2, m: Vec2| {
        curves
            .points
            .iter()
            .map(|p| (p.centre - g).norm().max((p.circle - m).norm()))
            .fold(f64::INFINITY, f64::min)
    };
    let h = 10.0 * spread / 399.0;
    // The crank-rocker's own dyads: (A, B) and (D, C).
    assert!(near(Vec2::new(0.0, 0.0), Vec2::new(0.0, 10.0)) < 3.0 * h);
    assert!(near(Vec2::new(40.0, 0.0), Vec2::new(35.0, 30.0)) < 3.0 * h);
    // Every dyad through five poses is one through their first four.
    let dyads = five_pose_dyads(&five, 1).unwrap().dyads;
    assert_eq!(dyads.len(), 4);
    let mut inside = 0;
    for d in &dyads {
        let (c, half) = curves.window;
        if (d.ground - c).amax() < half && (d.moving - c).amax() < half {
            assert!(near(d.ground, d.moving) < 3.0 * h, "{d:?}");
            inside += 1;
        }
    }
    assert!(inside >= 2, "{inside} of the five-pose dyads in the window");
}

#[test]
fn coincident_poses_are_refused() {
    let p = poses()[0];
    let e = four_pose_curves(&[p; 4], 10, 3.0).unwrap_err();
    assert_eq!(e.to_string(), "the poses coincide: no motion to guide");
}
