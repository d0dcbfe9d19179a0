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

/// Largest absolute entry of a slice (0 for an empty one; NaN entries are passed over).
#[inline]
pub fn max_abs(v: &[f64]) -> f64 {
    max_abs_by(v.len(), |i| v[i])
}

/// Largest absolute difference max_i |a_i - b_i| of two slices of one length.
#[inline]
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    let b = &b[..a.len()];
    max_abs_by(a.len(), |i| a[i] - b[i])
}

/// max_i |f(i)| over 0..n, in two independent lanes (no serial chain of comparisons).
#[inline]
fn max_abs_by(n: usize, f: impl Fn(usize) -> f64) -> f64 {
    let (mut m0, mut m1) = (0.0f64, 0.0f64);
    let mut i = 0;
    while i + 1 < n {
        let (a, b) = (f(i).abs(), f(i + 1).abs());
        if a > m0 {
            m0 = a;
        }
        if b > m1 {
            m1 = b;
        }
        i += 2;
    }
    if i < n {
        let a = f(i).abs();
        if a > m0 {
            m0 = a;
        }
    }
    if m1 > m0 {
        m1
    } else {
        m0
    }
}

/// (sin, cos) of angle + delta from `sc`, the (sin, cos) of angle, by the angle-sum formulas
/// with the Taylor polynomials of sin delta (to delta^11) and cos delta (to delta^12), whose
/// truncation is below 1e-25 for |delta| <= 0.05; for a larger step, `sin_cos` of `new_angle`
/// (= angle + delta). The rounding error is a few ulp per call.
#[inline]
pub fn sin_cos_step((s, c): (f64, f64), new_angle: f64, delta: f64) -> (f64, f64) {
    if delta.abs() > 0.05 {
        return new_angle.sin_cos();
    }
    let d2 = delta * delta;
    let term = |k: f64, inner: f64| 1.0 - d2 * (1.0 / k) * inner;
    let sd = delta * term(6.0, term(20.0, term(42.0, term(72.0, term(110.0, 1.0)))));
    let cd = term(
        2.0,
        term(12.0, term(30.0, term(56.0, term(90.0, term(132.0, 1.0))))),
    );
    (s * cd + c * sd, c * cd - s * sd)
}
