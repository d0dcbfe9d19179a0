//! The geometry of the target kinds beyond a point's path and a centre in the ground: a
//! centre in a moving body's frame, a segment's absolute angle (motion generation) and its
//! rotation from the initial pose (function generation), with their derivatives.
//!
//! Points are complex numbers where that is shorter: M(c) is the 2 x 2 matrix of
//! multiplication by c, [[c_x, -c_y], [c_y, c_x]].
//!
//! **Centre in a frame.** A centre p found in the ground, compared with a target t given in
//! the frame of body F (base pair f0, f1) as F stood at the initial pose, is compared in the
//! ground with the target carried by F: T = x_f0 + e (t - x0_f0) / e0, e = x_f1 - x_f0 and
//! e0 = x0_f1 - x0_f0 (a rigid motion, so |p - T| is the distance in F's frame). With
//! w = t - x0_f0 and g = w / e0: dT/dx_f1 = M(g), dT/dx_f0 = I - M(g),
//! dT/dx0_f0 = M(e (w - e0) / e0^2) and dT/dx0_f1 = M(-e w / e0^2).
//!
//! **Angles.** The direction of a segment a -> b, theta = atan2(e), e = x_b - x_a, has
//! d theta / d e = J e / |e|^2 (J e = (-e_y, e_x)); its rotation from the initial pose,
//! atan2(e0 x e, e0 . e), has the same derivative in e and -J e0 / |e0|^2 in e0. Errors are
//! wrapped into (-pi, pi].

use crate::numeric::planar::{cross, perp, point, Vec2};

/// Complex product.
fn cmul(a: Vec2, b: Vec2) -> Vec2 {
    Vec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

/// Complex quotient a / b.
fn cdiv(a: Vec2, b: Vec2) -> Vec2 {
    let n = b.norm_squared();
    Vec2::new(a.x * b.x + a.y * b.y, a.y * b.x - a.x * b.y) / n
}

/// M(c)^T v: the gradient with respect to u of v . (c u).
pub(crate) fn mul_transpose(c: Vec2, v: Vec2) -> Vec2 {
    Vec2::new(c.x * v.x + c.y * v.y, -c.y * v.x + c.x * v.y)
}

/// The target `t` of a centre in the frame with base pair (f0, f1), carried into the ground
/// at pose x: T and the multipliers c of dT = M(c) d(point) for x_f1, x0_f0 and x0_f1
/// (dT/dx_f0 = I - M(c_f1)).
pub(crate) fn frame_target(
    x: &[f64],
    x0: &[f64],
    f0: usize,
    f1: usize,
    t: Vec2,
) -> (Vec2, [Vec2; 3]) {
    let e = point(x, f1) - point(x, f0);
    let e0 = point(x0, f1) - point(x0, f0);
    let w = t - point(x0, f0);
    let g = cdiv(w, e0);
    let e02 = cmul(e0, e0);
    let c0 = cdiv(cmul(e, w - e0), e02);
    let c1 = -cdiv(cmul(e, w), e02);
    (point(x, f0) + cmul(e, g), [g, c0, c1])
}

/// Adds `scale` times the gradient of a scalar s(T) with ds/dT = `gt` into the pose gradient
/// `gx` and the explicit initial-coordinate gradient `gx0`, for [`frame_target`]'s T.
pub(crate) fn add_frame_gradient(
    gx: &mut [f64],
    gx0: &mut [f64],
    (f0, f1): (usize, usize),
    c: [Vec2; 3],
    gt: Vec2,
    scale: f64,
) {
    let g1 = mul_transpose(c[0], gt);
    let g0 = gt - g1;
    let h0 = mul_transpose(c[1], gt);
    let h1 = mul_transpose(c[2], gt);
    for (p, v) in [(f0, g0), (f1, g1)] {
        gx[2 * p] += scale * v.x;
        gx[2 * p + 1] += scale * v.y;
    }
    for (p, v) in [(f0, h0), (f1, h1)] {
        gx0[2 * p] += scale * v.x;
        gx0[2 * p + 1] += scale * v.y;
    }
}

/// Wraps an angle into (-pi, pi].
pub fn wrap(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - tau * (a / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// Direction of the segment a -> b at x (radians) and d theta / d x_b (= -d theta / d x_a).
pub(crate) fn segment_angle(x: &[f64], a: usize, b: usize) -> (f64, Vec2) {
    let e = point(x, b) - point(x, a);
    (e.y.atan2(e.x), perp(e) / e.norm_squared().max(1e-300))
}

/// Rotation of the segment a -> b from x0 to x (radians in (-pi, pi]), d / d x_b and
/// d / d x0_b (the derivatives in x_a and x0_a are their negatives).
pub(crate) fn segment_rotation(x: &[f64], x0: &[f64], a: usize, b: usize) -> (f64, Vec2, Vec2) {
    let e = point(x, b) - point(x, a);
    let e0 = point(x0, b) - point(x0, a);
    (
        cross(e0, e).atan2(e0.dot(&e)),
        perp(e) / e.norm_squared().max(1e-300),
        -perp(e0) / e0.norm_squared().max(1e-300),
    )
}

/// Adds `scale * d` to the gradient of the pair (a: -d, b: +d) in `g`.
pub(crate) fn add_pair(g: &mut [f64], a: usize, b: usize, d: Vec2, scale: f64) {
    g[2 * b] += scale * d.x;
    g[2 * b + 1] += scale * d.y;
    g[2 * a] -= scale * d.x;
    g[2 * a + 1] -= scale * d.y;
}
