//! Every dyad that guides a body through five poses (Burmester's problem), by polynomial
//! homotopy continuation.
//!
//! Pose j places the body's frame at d_j (its reference point) rotated by theta_j (R_j).
//! A dyad is a ground pivot g and a moving pivot at m in the body's frame; its moving pivot
//! is at w_j = R_j m + d_j in pose j, and the dyad's link is rigid where
//! |w_j - g|^2 = |w_1 - g|^2, j = 2..5. As |R_j m| = |m|, each is bilinear in (g, m):
//!
//!   2 (R_j^T d_j - R_1^T d_1) . m - 2 (d_j - d_1) . g - 2 g^T (R_j - R_1) m
//!     + |d_j|^2 - |d_1|^2 = 0,
//!
//! four equations in four unknowns of total degree 2: sixteen paths of the total-degree
//! homotopy, of which at most four end at finite dyads (the Burmester points; the rest at
//! infinity). A generic system of the same monomials has six solutions (the two-homogeneous
//! Bezout number, bilinear in g and m); solved once, they start a parameter homotopy of six
//! paths to any instance, the default route. Coordinates are centred
//! on the poses and scaled by their spread before solving.

use crate::homotopy::{solve, solve_from, Polynomial, PolynomialSystem, SolveSettings, C64};
use crate::numeric::planar::{rotate, Vec2};

/// A pose of a body: its reference point and the direction of its frame's x axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// The reference point.
    pub point: Vec2,
    /// The frame's angle from the x axis, radians.
    pub angle: f64,
}

/// A dyad through the poses: its ground pivot, its moving pivot at the first pose (both in
/// the poses' coordinates) and how far from rigid it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dyad {
    /// The ground pivot.
    pub ground: Vec2,
    /// The moving pivot in the first pose.
    pub moving: Vec2,
    /// The moving pivot in the body's frame (relative to the reference point, unrotated).
    pub in_body: Vec2,
    /// The link's length |moving - ground|.
    pub length: f64,
    /// The largest | |w_j - g| - length | over the poses (rigid: rounding level).
    pub error: f64,
    /// Smale's alpha test certifies the solution of the (normalised) system it comes from.
    pub certified: bool,
}

impl Dyad {
    /// The moving pivot in pose `p`.
    pub fn moving_at(&self, p: &Pose) -> Vec2 {
        p.point + rotate(p.angle, self.in_body)
    }
}

/// The dyads of five poses and the counts of the solve.
#[derive(Debug, Clone, PartialEq)]
pub struct FivePoseDyads {
    /// The real finite dyads.
    pub dyads: Vec<Dyad>,
    /// Paths tracked (16 by the total degree, 6 from the generic member).
    pub paths: u64,
    /// Distinct finite nonsingular solutions (complex), at most 4.
    pub finite: usize,
    /// Of those, real.
    pub real: usize,
    /// Of the distinct finite ones, certified by the alpha test.
    pub certified: usize,
    /// Paths at infinity, singular or failed.
    pub other: usize,
}

/// Why five poses have no dyads to give.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BurmesterError {
    /// A pose is not finite.
    #[error("pose {0} is not finite")]
    NotFinite(usize),
    /// The poses all coincide.
    #[error("the poses coincide: no motion to guide")]
    NoMotion,
}

/// How the dyads are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// The total-degree homotopy: 16 paths.
    TotalDegree,
    /// The two-homogeneous linear-product homotopy of the groups (g) and (m): 6 paths.
    TwoHomogeneous,
    /// A parameter homotopy from a generic member of the family (random complex coefficients
    /// of the same monomials, solved once by the total-degree homotopy: 6 finite solutions,
    /// the two-homogeneous Bezout number of four bilinear equations): 6 paths.
    FromGeneric,
}

/// The generic member of the five-pose family and its solutions, solved once.
fn generic_start() -> &'static (PolynomialSystem, Vec<Vec<C64>>) {
    static START: std::sync::OnceLock<(PolynomialSystem, Vec<Vec<C64>>)> =
        std::sync::OnceLock::new();
    START.get_or_init(|| {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x00b0_4e57_e400);
        let mut c = || C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let support: [[u32; 4]; 9] = [
            [0, 0, 0, 0],
            [1, 0, 0, 0],
            [0, 1, 0, 0],
            [0, 0, 1, 0],
            [0, 0, 0, 1],
            [1, 0, 1, 0],
            [1, 0, 0, 1],
            [0, 1, 1, 0],
            [0, 1, 0, 1],
        ];
        let polys = (0..4)
            .map(|_| {
                Polynomial::new(
                    4,
                    support
                        .iter()
                        .map(|e| (c(), e.to_vec()))
                        .collect::<Vec<_>>(),
                )
                .expect("four variables")
            })
            .collect();
        let start = PolynomialSystem::new(polys).expect("square");
        let sols = solve(&start, &SolveSettings::default()).expect("16 paths");
        let xs = sols
            .paths
            .iter()
            .filter(|p| p.is_nonsingular())
            .filter_map(|p| p.x().map(<[C64]>::to_vec))
            .collect();
        (start, xs)
    })
}

/// The poses' centre and spread (1 where they share their point), the scale their
/// coordinates are solved in; an error where a pose is not finite or they all coincide.
pub(crate) fn centre_and_scale(poses: &[Pose]) -> Result<(Vec2, f64), BurmesterError> {
    for (j, p) in poses.iter().enumerate() {
        if !(p.point.x.is_finite() && p.point.y.is_finite() && p.angle.is_finite()) {
            return Err(BurmesterError::NotFinite(j + 1));
        }
    }
    let centre = poses.iter().fold(Vec2::zeros(), |s, p| s + p.point) / poses.len() as f64;
    let spread = poses
        .iter()
        .map(|p| (p.point - centre).norm())
        .fold(0.0, f64::max);
    let turn = poses
        .iter()
        .map(|p| (p.angle - poses[0].angle).abs())
        .fold(0.0, f64::max);
    if spread == 0.0 && turn == 0.0 {
        return Err(BurmesterError::NoMotion);
    }
    Ok((centre, if spread > 0.0 { spread } else { 1.0 }))
}

/// Every real dyad through the five `poses` (`seed` draws the homotopy's gamma and chart),
/// by a parameter homotopy from the family's generic member ([`Route::FromGeneric`]).
pub fn five_pose_dyads(poses: &[Pose; 5], seed: u64) -> Result<FivePoseDyads, BurmesterError> {
    five_pose_dyads_by(poses, seed, Route::FromGeneric)
}

/// [`five_pose_dyads`] by the chosen route.
pub fn five_pose_dyads_by(
    poses: &[Pose; 5],
    seed: u64,
    route: Route,
) -> Result<FivePoseDyads, BurmesterError> {
    let (centre, scale) = centre_and_scale(poses)?;
    let d: Vec<Vec2> = poses.iter().map(|p| (p.point - centre) / scale).collect();
    let r = |j: usize| {
        let (s, c) = poses[j].angle.sin_cos();
        [[c, -s], [s, c]]
    };
    // Unknowns (g_x, g_y, m_x, m_y).
    let mut polys = Vec::with_capacity(4);
    let (r1, d1) = (r(0), d[0]);
    for j in 1..5 {
        let (rj, dj) = (r(j), d[j]);
        let rt = |rm: [[f64; 2]; 2], v: Vec2| {
            Vec2::new(
                rm[0][0] * v.x + rm[1][0] * v.y,
                rm[0][1] * v.x + rm[1][1] * v.y,
            )
        };
        let lin_m = (rt(rj, dj) - rt(r1, d1)) * 2.0;
        let lin_g = (dj - d1) * -2.0;
        let mut terms = vec![
            (dj.norm_squared() - d1.norm_squared(), vec![0, 0, 0, 0]),
            (lin_g.x, vec![1, 0, 0, 0]),
            (lin_g.y, vec![0, 1, 0, 0]),
            (lin_m.x, vec![0, 0, 1, 0]),
            (lin_m.y, vec![0, 0, 0, 1]),
        ];
        // -2 g^T (R_j - R_1) m.
        for a in 0..2 {
            for b in 0..2 {
                let k = -2.0 * (rj[a][b] - r1[a][b]);
                let mut e = vec![0, 0, 0, 0];
                e[a] = 1;
                e[2 + b] = 1;
                terms.push((k, e));
            }
        }
        polys.push(Polynomial::real(4, terms).expect("four variables"));
    }
    let system = PolynomialSystem::new(polys).expect("square");
    let settings = SolveSettings {
        seed,
        ..SolveSettings::default()
    };
    let sols = match route {
        Route::TotalDegree => solve(&system, &settings).expect("16 paths"),
        Route::TwoHomogeneous => {
            crate::homotopy::solve_multihomogeneous(&system, &[vec![0, 1], vec![2, 3]], &settings)
                .expect("two groups of two")
        }
        Route::FromGeneric => {
            let (start, starts) = generic_start();
            solve_from(start, starts, &system, &settings).expect("the family's shape")
        }
    };
    // The distinct real finite solutions, back in the poses' coordinates.
    let mut dyads: Vec<Dyad> = Vec::new();
    for r in sols.real_solutions(settings.real_tolerance) {
        let x = &r.x;
        let ground = centre + Vec2::new(x[0], x[1]) * scale;
        let in_body = Vec2::new(x[2], x[3]) * scale;
        let mut dyad = Dyad {
            ground,
            moving: Vec2::zeros(),
            in_body,
            length: 0.0,
            error: 0.0,
            certified: r.certified,
        };
        dyad.moving = dyad.moving_at(&poses[0]);
        dyad.length = (dyad.moving - ground).norm();
        dyad.error = poses
            .iter()
            .map(|q| ((dyad.moving_at(q) - ground).norm() - dyad.length).abs())
            .fold(0.0, f64::max);
        dyads.push(dyad);
    }
    Ok(FivePoseDyads {
        real: dyads.len(),
        dyads,
        paths: sols.bezout,
        finite: sols.distinct,
        certified: sols.certified,
        other: sols.at_infinity + sols.singular + sols.failed,
    })
}

/// A four-bar of two dyads through the poses: dyad `crank` driven relative to the ground,
/// dyad `rocker` the other side, the body the coupler.
#[derive(Debug, Clone, PartialEq)]
pub struct FourBar {
    /// The driven dyad (index into the dyads).
    pub crank: usize,
    /// The other dyad.
    pub rocker: usize,
    /// The crank's rotation from the first pose at each pose, radians, each taken within
    /// half a turn of the one before (the first 0).
    pub inputs: Vec<f64>,
    /// The inputs advance in one sense (no order defect of the crank's rotation).
    pub in_order: bool,
    /// The mechanism (ground pivots A, D; moving pivots B, C; the body's reference point P
    /// at the first pose).
    pub mechanism: crate::kinematics::Mechanism,
    /// Assembles at every pose's input on the branch of the first pose (no branch defect).
    pub on_one_branch: bool,
    /// Meets every pose there, to 1e-8 of the poses' size and 1e-8 rad (else it passes them
    /// in the other assembly mode: a circuit defect).
    pub meets_poses: bool,
    /// The largest distance of P from its pose over the poses where it assembles.
    pub point_error: f64,
    /// The largest error of the coupler's rotation over those poses, radians.
    pub angle_error: f64,
    /// The smallest and largest transmission angle (at the rocker pin C, between C-B and
    /// C-D, in [0, pi]) over the poses where it assembles, radians; None where it assembles
    /// at none.
    pub transmission: Option<(f64, f64)>,
}

impl FourBar {
    /// Free of order, branch and circuit defects: it passes the poses in order, on one
    /// branch, exactly.
    pub fn defect_free(&self) -> bool {
        self.in_order && self.on_one_branch && self.meets_poses
    }
}

/// Every four-bar of two of `dyads`, driven by either (each ordered pair: the first drives),
/// with its inputs at the poses and its defects, checked by an analysis of the mechanism at
/// those inputs.
pub fn four_bars(poses: &[Pose; 5], dyads: &[Dyad]) -> Vec<FourBar> {
    let mut out = Vec::new();
    for i in 0..dyads.len() {
        for j in (0..dyads.len()).filter(|&j| j != i) {
            if let Some(mut f) = four_bar(poses, &dyads[i], &dyads[j]) {
                (f.crank, f.rocker) = (i, j);
                out.push(f);
            }
        }
    }
    out
}

/// The four-bar of dyad `a` (driven relative to the ground) and dyad `b` through `poses`
/// (any number, the first its initial pose), its inputs and defects checked by an analysis
/// at those inputs; None where the dyads share a pivot (no four-bar) or it cannot be built.
/// Its `crank` and `rocker` indices are 0 and 1.
pub fn four_bar(poses: &[Pose], a: &Dyad, b: &Dyad) -> Option<FourBar> {
    let first_pose = poses.first()?;
    if (a.ground - b.ground).norm() < 1e-9 * (1.0 + a.length + b.length)
        || (a.in_body - b.in_body).norm() < 1e-9 * (1.0 + a.length + b.length)
    {
        return None; // one pivot shared: no four-bar
    }
    let angle = |p: &Pose| {
        let v = a.moving_at(p) - a.ground;
        v.y.atan2(v.x)
    };
    let mut inputs = vec![0.0; poses.len()];
    let first = angle(first_pose);
    for k in 1..poses.len() {
        let raw = angle(&poses[k]) - first;
        let prev = inputs[k - 1];
        let turns = ((prev - raw) / std::f64::consts::TAU).round();
        inputs[k] = raw + turns * std::f64::consts::TAU;
    }
    let steps: Vec<f64> = inputs.windows(2).map(|w| w[1] - w[0]).collect();
    let in_order = steps.iter().all(|&s| s > 0.0) || steps.iter().all(|&s| s < 0.0);
    let mechanism = crate::kinematics::MechanismBuilder::new()
        .fixed("A", a.ground.x, a.ground.y)
        .fixed("D", b.ground.x, b.ground.y)
        .point("B", a.moving.x, a.moving.y)
        .point("C", b.moving.x, b.moving.y)
        .point("P", first_pose.point.x, first_pose.point.y)
        .body("ground", ["A", "D"])
        .body("crank", ["A", "B"])
        .body("coupler", ["B", "C", "P"])
        .body("rocker", ["D", "C"])
        .drive_relative("crank", "ground")
        .build()
        .ok()?;
    let request = crate::analysis::AnalysisRequest {
        phi: inputs.clone(),
        ..Default::default()
    };
    let analysis = crate::analysis::analyze(&mechanism, &request);
    let (pb, pc, pp) = (2, 3, 4);
    let direction = |x: &[f64]| {
        let v = crate::numeric::planar::point(x, pc) - crate::numeric::planar::point(x, pb);
        v.y.atan2(v.x)
    };
    let x0 = mechanism.initial_coordinates();
    let (mut point_error, mut angle_error, mut on_one_branch) = (0.0f64, 0.0f64, true);
    let mut transmission: Option<(f64, f64)> = None;
    for (k, pose) in poses.iter().enumerate() {
        if !analysis.sweep.assembled[k] {
            on_one_branch = false;
            continue;
        }
        let x = analysis.sweep.pose(k);
        let mu = crate::kinematics::motion::transmission_angle(x, pc, pb, 1);
        transmission = Some(transmission.map_or((mu, mu), |(a, b)| (a.min(mu), b.max(mu))));
        let p = crate::numeric::planar::point(x, pp);
        point_error = point_error.max((p - pose.point).norm());
        let turned = direction(x) - direction(&x0);
        let want = pose.angle - first_pose.angle;
        let d = (turned - want).sin().atan2((turned - want).cos());
        angle_error = angle_error.max(d.abs());
    }
    let size = mechanism.length_scale();
    let meets_poses = on_one_branch && point_error <= 1e-8 * size && angle_error <= 1e-8;
    Some(FourBar {
        crank: 0,
        rocker: 1,
        inputs,
        in_order,
        mechanism,
        on_one_branch,
        meets_poses,
        point_error,
        angle_error,
        transmission,
    })
}
