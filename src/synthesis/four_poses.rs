//! The dyads through four poses: Burmester's centre-point and circle-point curves, sampled.
//!
//! With the notation of [`super::burmester`], a dyad's ground pivot g and moving pivot m (in
//! the body's frame) keep |R_j m + d_j - g| constant over the poses where, for j = 2..4,
//!
//!   a_j(g) . m = b_j(g),   a_j(g) = 2 (R_j^T d_j - R_1^T d_1) - 2 (R_j - R_1)^T g,
//!                          b_j(g) = 2 (d_j - d_1) . g - |d_j|^2 + |d_1|^2,
//!
//! three equations linear in m for a given g: they have a solution m where
//! det [a_j(g) | b_j(g)] = 0, a cubic in g (each entry is linear in g): the centre-point
//! curve, and m(g) (least squares of the consistent system) traces the circle-point curve.
//! Sampled along lines g_y = const and g_x = const over a window around the poses: on each, the
//! cubic's coefficients from four values (exact: it is a cubic) and its real roots as the
//! eigenvalues of the companion matrix.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

use super::burmester::{centre_and_scale, BurmesterError, Pose};
use crate::numeric::planar::{rotate, Vec2};

/// A dyad through the four poses: its ground pivot (a centre point) and its moving pivot in
/// the first pose (a circle point), in the poses' coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// The ground pivot.
    pub centre: Vec2,
    /// The moving pivot in the first pose.
    pub circle: Vec2,
    /// The link's length.
    pub length: f64,
    /// The largest | |w_j - g| - length | over the poses (rigid: rounding level).
    pub error: f64,
}

/// The sampled curves.
#[derive(Debug, Clone, PartialEq)]
pub struct FourPoseCurves {
    /// The samples, first along the lines g_y = const (in order of g_y, then g_x), then along
    /// g_x = const.
    pub points: Vec<CurvePoint>,
    /// The window sampled: its centre and half width.
    pub window: (Vec2, f64),
    /// Lines sampled in each direction.
    pub lines: usize,
}

/// The linear system of m at ground pivot g (normalised coordinates): rows a_j, right-hand
/// sides b_j.
fn system(r: &[Matrix2<f64>; 4], d: &[Vector2<f64>; 4], g: Vector2<f64>) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    for j in 1..4 {
        let a = (r[j].transpose() * d[j] - r[0].transpose() * d[0]) * 2.0
            - (r[j] - r[0]).transpose() * g * 2.0;
        let b = 2.0 * (d[j] - d[0]).dot(&g) - d[j].norm_squared() + d[0].norm_squared();
        m[(j - 1, 0)] = a.x;
        m[(j - 1, 1)] = a.y;
        m[(j - 1, 2)] = b;
    }
    m
}

/// The real roots of c0 + c1 s + c2 s^2 + c3 s^3 (lower degree where the leading
/// coefficients vanish against the others).
fn real_roots(c: [f64; 4]) -> Vec<f64> {
    let size = c.iter().map(|v| v.abs()).fold(0.0, f64::max);
    if size == 0.0 {
        return Vec::new();
    }
    let degree = (0..4)
        .rev()
        .find(|&k| c[k].abs() > 1e-12 * size)
        .unwrap_or(0);
    if degree == 0 {
        return Vec::new();
    }
    // The companion matrix of the monic polynomial.
    let n = degree;
    let mut comp = nalgebra::DMatrix::<f64>::zeros(n, n);
    for i in 1..n {
        comp[(i, i - 1)] = 1.0;
    }
    for i in 0..n {
        comp[(i, n - 1)] = -c[i] / c[n];
    }
    comp.complex_eigenvalues()
        .iter()
        .filter(|z| z.im.abs() <= 1e-9 * (1.0 + z.re.abs()))
        .map(|z| z.re)
        .collect()
}

/// The centre-point and circle-point curves of four poses, sampled along `lines` lines in
/// each direction over the square of half width `reach` times the poses' spread around their
/// centre.
pub fn four_pose_curves(
    poses: &[Pose; 4],
    lines: usize,
    reach: f64,
) -> Result<FourPoseCurves, BurmesterError> {
    let (centre, scale) = centre_and_scale(poses)?;
    let d: [Vector2<f64>; 4] = std::array::from_fn(|j| {
        let v = (poses[j].point - centre) / scale;
        Vector2::new(v.x, v.y)
    });
    let r: [Matrix2<f64>; 4] = std::array::from_fn(|j| {
        let (s, c) = poses[j].angle.sin_cos();
        Matrix2::new(c, -s, s, c)
    });
    let det = |g: Vector2<f64>| system(&r, &d, g).determinant();
    let mut points = Vec::new();
    let steps = lines.max(2);
    for axis in [1usize, 0] {
        for k in 0..steps {
            let c = -reach + 2.0 * reach * k as f64 / (steps - 1) as f64;
            let at = |s: f64| {
                if axis == 1 {
                    Vector2::new(s, c)
                } else {
                    Vector2::new(c, s)
                }
            };
            // The cubic along the line from its values at s = -1, 0, 1, 2.
            let (f0, f1, f2, f3) = (det(at(-1.0)), det(at(0.0)), det(at(1.0)), det(at(2.0)));
            // Newton's divided differences to monomial coefficients.
            let c0 = f1;
            let c3 = (f3 - 3.0 * f2 + 3.0 * f1 - f0) / 6.0;
            let c2 = (f2 + f0 - 2.0 * f1) / 2.0;
            let c1 = f2 - f1 - c2 - c3;
            let mut roots = real_roots([c0, c1, c2, c3]);
            roots.sort_by(f64::total_cmp);
            for s in roots.into_iter().filter(|s| s.abs() <= reach) {
                let g = at(s);
                let sys = system(&r, &d, g);
                let a = sys.fixed_view::<3, 2>(0, 0).into_owned();
                let b: Vector3<f64> = sys.column(2).into_owned();
                let Some(m) = (a.transpose() * a)
                    .try_inverse()
                    .map(|inv| inv * a.transpose() * b)
                else {
                    continue;
                };
                let ground = centre + Vec2::new(g.x, g.y) * scale;
                let in_body = Vec2::new(m.x, m.y) * scale;
                let moving_at = |p: &Pose| p.point + rotate(p.angle, in_body);
                let circle = moving_at(&poses[0]);
                let length = (circle - ground).norm();
                let error = poses
                    .iter()
                    .map(|p| ((moving_at(p) - ground).norm() - length).abs())
                    .fold(0.0, f64::max);
                points.push(CurvePoint {
                    centre: ground,
                    circle,
                    length,
                    error,
                });
            }
        }
    }
    Ok(FourPoseCurves {
        points,
        window: (centre, reach * scale),
        lines: steps,
    })
}
