//! Linear-algebra aliases and the planar helpers used throughout: the 90-degree rotation J,
//! the planar cross product and rotation by an angle. nalgebra is named here only.

pub use nalgebra::{DMatrix, DVector};

/// A planar vector or point.
pub type Vec2 = nalgebra::Vector2<f64>;
/// A point or line of the projective plane in homogeneous coordinates (x, y, w).
pub type Vec3 = nalgebra::Vector3<f64>;

/// J v: v rotated by +90 degrees, J (x, y) = (-y, x).
#[inline]
pub fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// The scalar cross product a x b = a_x b_y - a_y b_x.
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// R(phi) v: v rotated counter-clockwise by phi.
#[inline]
pub fn rotate(phi: f64, v: Vec2) -> Vec2 {
    let (s, c) = phi.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Point `i` of a flat coordinate array `[x0, y0, x1, y1, ...]`.
#[inline]
pub fn point(x: &[f64], i: usize) -> Vec2 {
    Vec2::new(x[2 * i], x[2 * i + 1])
}

/// Largest absolute entry of a slice (0 for an empty one).
#[inline]
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}
