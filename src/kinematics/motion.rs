//! Body angles, angular velocities and accelerations, and transmission angles, from the
//! points' positions and their derivatives per unit input.
//!
//! A body's orientation is that of its base pair, e = x_b1 - x_b0 (see
//! [`Mechanism::base_pair`]). Its rotation from the initial pose is
//! theta = atan2(e0 x e, e0 . e), continued along a sweep; with e' and e'' the derivatives
//! per unit input, omega = d theta / d phi = (e x e') / |e|^2 and
//! alpha = d omega / d phi = (e x e'') / |e|^2 - 2 omega (e . e') / |e|^2.
//! The transmission angle at a joint j of two binary links to a and b is the angle between
//! x_a - x_j and x_b - x_j, in [0, pi]; at a slide's pin p on a binary link to a, the angle
//! between x_a - x_p and the guide's normal perp(x_g2 - x_g1) (90 degrees with the link along
//! the guide: the slider's rocker is the normal, pivoted at infinity).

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

/// Where a transmission angle is measured ([`Mechanism::transmissions`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransmissionAt {
    /// At joint `joint` of two binary links to `a` and `b`.
    Joint {
        /// The joint.
        joint: usize,
        /// The other point of its first link.
        a: usize,
        /// The other point of its second link.
        b: usize,
    },
    /// At a slide's pin `pin` on the binary link to `a`, against the normal of the guide
    /// through `g1` and `g2`.
    Slide {
        /// The pin.
        pin: usize,
        /// The other point of its link.
        a: usize,
        /// The guide's first point.
        g1: usize,
        /// Its second point.
        g2: usize,
    },
}

impl TransmissionAt {
    /// The point it is measured at (the joint or the pin).
    pub fn point(&self) -> usize {
        match *self {
            TransmissionAt::Joint { joint, .. } => joint,
            TransmissionAt::Slide { pin, .. } => pin,
        }
    }

    /// Its cosine at pose `x` and the gradient with respect to the points it involves.
    pub fn cos(&self, x: &[f64]) -> (f64, [(usize, Vec2); 4]) {
        match *self {
            TransmissionAt::Joint { joint, a, b } => {
                let (c, g) = transmission_cos(x, joint, a, b);
                (c, [(joint, g[0]), (a, g[1]), (b, g[2]), (b, Vec2::zeros())])
            }
            TransmissionAt::Slide { pin, a, g1, g2 } => {
                // c = u . n / (|u| |n|), u = x_a - x_p, n = perp(e) = (-e_y, e_x), e = x_g2 - x_g1.
                let u = point(x, a) - point(x, pin);
                let e = point(x, g2) - point(x, g1);
                let n = Vec2::new(-e.y, e.x);
                let (nu, nn) = (u.norm().max(1e-300), n.norm().max(1e-300));
                let c = u.dot(&n) / (nu * nn);
                let gu = n / (nu * nn) - c * u / (nu * nu);
                let gn = u / (nu * nn) - c * n / (nn * nn);
                // dn / de = [[0, -1], [1, 0]]: dc/de = (gn_y, -gn_x).
                let ge = Vec2::new(gn.y, -gn.x);
                (c, [(pin, -gu), (a, gu), (g1, -ge), (g2, ge)])
            }
        }
    }

    /// The angle at pose `x`, radians in [0, pi].
    pub fn angle(&self, x: &[f64]) -> f64 {
        match *self {
            TransmissionAt::Joint { joint, a, b } => transmission_angle(x, joint, a, b),
            TransmissionAt::Slide { pin, a, g1, g2 } => {
                let u = point(x, a) - point(x, pin);
                let e = point(x, g2) - point(x, g1);
                let n = Vec2::new(-e.y, e.x);
                cross(u, n).abs().atan2(u.dot(&n))
            }
        }
    }
}

/// The transmission angle at joint j between the links to a and b, radians in [0, pi].
pub fn transmission_angle(x: &[f64], j: usize, a: usize, b: usize) -> f64 {
    let (u, v) = (point(x, a) - point(x, j), point(x, b) - point(x, j));
    cross(u, v).abs().atan2(u.dot(&v))
}
