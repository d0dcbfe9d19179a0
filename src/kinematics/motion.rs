//! Body angles, angular velocities and accelerations, and transmission angles, from the
//! points' positions and their derivatives per unit input.
//!
//! A body's orientation is that of its base pair, e = x_b1 - x_b0 (see
//! [`Mechanism::base_pair`]). Its rotation from the initial pose is
//! theta = atan2(e0 x e, e0 . e), continued along a sweep; with e' and e'' the derivatives
//! per unit input, omega = d theta / d phi = (e x e') / |e|^2 and
//! alpha = d omega / d phi = (e x e'') / |e|^2 - 2 omega (e . e') / |e|^2.
//! The transmission angle at a joint j of two binary links to a and b is the angle between
//! x_a - x_j and x_b - x_j, in [0, pi].

use crate::kinematics::mechanism::Mechanism;
use crate::numeric::planar::{cross, point, Vec2};

/// A body's base direction e = x_b1 - x_b0 in the coordinates `x`.
pub fn base_direction(mech: &Mechanism, body: usize, x: &[f64]) -> Vec2 {
    let (b0, b1) = mech.base_pair(body);
    point(x, b1) - point(x, b0)
}

/// Rotation from the direction `e0` to `e`, radians in (-pi, pi].
pub fn rotation(e0: Vec2, e: Vec2) -> f64 {
    cross(e0, e).atan2(e0.dot(&e))
}

/// Angular velocity per unit input of a direction e moving at e': (e x e') / |e|^2.
pub fn angular_rate(e: Vec2, de: Vec2) -> f64 {
    cross(e, de) / e.norm_squared()
}

/// Angular acceleration per unit input: (e x e'') / |e|^2 - 2 omega (e . e') / |e|^2.
pub fn angular_acceleration(e: Vec2, de: Vec2, dde: Vec2) -> f64 {
    let n = e.norm_squared();
    (cross(e, dde) - 2.0 * angular_rate(e, de) * e.dot(&de)) / n
}

/// Cosine of the transmission angle at joint j between the links to a and b, and its
/// gradient with respect to x_j, x_a and x_b.
pub fn transmission_cos(x: &[f64], j: usize, a: usize, b: usize) -> (f64, [Vec2; 3]) {
    let (u, v) = (point(x, a) - point(x, j), point(x, b) - point(x, j));
    let (nu, nv) = (u.norm().max(1e-300), v.norm().max(1e-300));
    let c = u.dot(&v) / (nu * nv);
    let gu = v / (nu * nv) - c * u / (nu * nu);
    let gv = u / (nu * nv) - c * v / (nv * nv);
    (c, [-(gu + gv), gu, gv])
}

/// The transmission angle at joint j between the links to a and b, radians in [0, pi].
pub fn transmission_angle(x: &[f64], j: usize, a: usize, b: usize) -> f64 {
    let (u, v) = (point(x, a) - point(x, j), point(x, b) - point(x, j));
    cross(u, v).abs().atan2(u.dot(&v))
}
