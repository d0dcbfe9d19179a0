//! The mechanism model: named points with initial coordinates, rigid bodies as lists of points,
//! the ground, the driver and the moving coordinates q.
//!
//! Two bodies that share a point are joined by a revolute joint there. Every fixed point belongs
//! to the ground (the body whose points are all fixed), so a body holding a fixed point is pinned
//! to the ground at it. The moving coordinates are `q = [x_i, y_i]` of the non-fixed points, in
//! file order; the full coordinate vector `x` holds every point (fixed ones stay at their initial
//! coordinates), and the design vector of synthesis is a selection of the initial coordinates
//! `x0`.

use crate::numeric::planar::Vec2;

/// A named point.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Its name in the problem file.
    pub name: String,
    /// Initial coordinates x0.
    pub initial: Vec2,
    /// Whether it is fixed to the ground.
    pub fixed: bool,
}

/// A rigid body: a name and its point indices, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Its name in the problem file.
    pub name: String,
    /// Its points (indices), in file order.
    pub points: Vec<usize>,
}

/// The input of the mechanism.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Driver {
    /// Absolute rotation phi of the segment `from -> to` (two points of body `body`).
    Segment {
        /// First point of the segment.
        from: usize,
        /// Second point.
        to: usize,
        /// The body holding both.
        body: usize,
    },
    /// Rotation phi of body `body` relative to body `relative_to` (neither may be the ground's
    /// twin; relative to the ground it is the segment driver on the body's base pair).
    Relative {
        /// The driven body.
        body: usize,
        /// The body it turns against.
        relative_to: usize,
    },
}

/// A revolute joint: a point shared by two or more bodies (the ground counts for fixed points).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The shared point.
    pub point: usize,
    /// The bodies joined there.
    pub bodies: Vec<usize>,
}

/// A validated mechanism.
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanism {
    /// The points, in file order.
    pub points: Vec<Point>,
    /// The bodies, in file order.
    pub bodies: Vec<Body>,
    /// Index of the ground body.
    pub ground: usize,
    /// The input.
    pub driver: Driver,
    /// Point index of each moving coordinate pair, in q order.
    pub moving: Vec<usize>,
    /// For each point, its position in `moving` (None for fixed points).
    pub slot: Vec<Option<usize>>,
}

impl Mechanism {
    /// Number of moving coordinates (2 per moving point).
    pub fn n_q(&self) -> usize {
        2 * self.moving.len()
    }

    /// Number of point coordinates (2 per point), the length of `x` and `x0`.
    pub fn n_x(&self) -> usize {
        2 * self.points.len()
    }

    /// The initial coordinates `x0` of every point.
    pub fn initial_coordinates(&self) -> Vec<f64> {
        self.points
            .iter()
            .flat_map(|p| [p.initial.x, p.initial.y])
            .collect()
    }

    /// Sets the initial coordinates from `x0` (length `n_x`).
    pub fn set_initial_coordinates(&mut self, x0: &[f64]) {
        for (i, p) in self.points.iter_mut().enumerate() {
            p.initial = Vec2::new(x0[2 * i], x0[2 * i + 1]);
        }
    }

    /// A length scale of the design: the largest distance of a point from the centroid
    /// (at least 1e-300), used to make tolerances scale-free.
    pub fn length_scale(&self) -> f64 {
        length_scale(&self.initial_coordinates())
    }

    /// The bodies that hold point `p`; for a fixed point the ground is included.
    pub fn bodies_of_point(&self, p: usize) -> Vec<usize> {
        let mut v: Vec<usize> = (0..self.bodies.len())
            .filter(|&b| self.bodies[b].points.contains(&p))
            .collect();
        if self.points[p].fixed && !v.contains(&self.ground) {
            v.push(self.ground);
        }
        v
    }

    /// Revolute joints: points held by two or more bodies.
    pub fn joints(&self) -> Vec<Joint> {
        (0..self.points.len())
            .filter_map(|p| {
                let bodies = self.bodies_of_point(p);
                (bodies.len() >= 2).then_some(Joint { point: p, bodies })
            })
            .collect()
    }

    /// The two points that define a body's orientation: the driver segment for the driven
    /// body, otherwise the body's fixed points first, then file order.
    pub fn base_pair(&self, body: usize) -> (usize, usize) {
        if let Driver::Segment { from, to, body: b } = self.driver {
            if b == body {
                return (from, to);
            }
        }
        base_pair(&self.bodies[body], &self.points)
    }

    /// Index of a point by name.
    pub fn point_index(&self, name: &str) -> Option<usize> {
        self.points.iter().position(|p| p.name == name)
    }

    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }
}

/// Fixed points first (they give linear equations), then file order.
pub(crate) fn base_pair(body: &Body, points: &[Point]) -> (usize, usize) {
    let mut order: Vec<usize> = body.points.clone();
    order.sort_by_key(|&p| !points[p].fixed);
    (order[0], order[1])
}

/// Largest distance of a point from the centroid of `x` (pairs of coordinates).
pub fn length_scale(x: &[f64]) -> f64 {
    let n = (x.len() / 2).max(1) as f64;
    let (mut cx, mut cy) = (0.0, 0.0);
    for p in x.chunks_exact(2) {
        cx += p[0];
        cy += p[1];
    }
    cx /= n;
    cy /= n;
    x.chunks_exact(2)
        .map(|p| ((p[0] - cx).powi(2) + (p[1] - cy).powi(2)).sqrt())
        .fold(1e-300, f64::max)
}
