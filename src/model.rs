//! The mechanism model: named points with initial coordinates, rigid bodies as lists of points,
//! the ground, the driver and the moving coordinates q.
//!
//! Two bodies that share a point are joined by a revolute joint there. Every fixed point belongs
//! to the ground (the body whose points are all fixed), so a body holding a fixed point is pinned
//! to the ground at it. The moving coordinates are `q = [x_i, y_i]` of the non-fixed points, in
//! file order; the full coordinate vector `x` holds every point (fixed ones stay at their initial
//! coordinates), and the design vector of synthesis is a selection of the initial coordinates
//! `x0`.

use std::path::Path;

use crate::error::ProblemError;
use crate::math::Vec2;
use crate::problem::{Problem, ProblemFile};

/// A named point.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub name: String,
    pub initial: Vec2,
    pub fixed: bool,
}

/// A rigid body: a name and its point indices, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: String,
    pub points: Vec<usize>,
}

/// The input of the mechanism.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Driver {
    /// Absolute rotation phi of the segment `from -> to` (two points of body `body`).
    Segment { from: usize, to: usize, body: usize },
    /// Rotation phi of body `body` relative to body `relative_to` (neither may be the ground's
    /// twin; relative to the ground it is the segment driver on the body's base pair).
    Relative { body: usize, relative_to: usize },
}

/// A revolute joint: a point shared by two or more bodies (the ground counts for fixed points).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub point: usize,
    pub bodies: Vec<usize>,
}

/// A validated mechanism.
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanism {
    pub title: String,
    pub points: Vec<Point>,
    pub bodies: Vec<Body>,
    /// Index of the ground body.
    pub ground: usize,
    pub driver: Driver,
    /// Point index of each moving coordinate pair, in q order.
    pub moving: Vec<usize>,
    /// For each point, its position in `moving` (None for fixed points).
    pub slot: Vec<Option<usize>>,
    /// Requested instant centres `(body, relative_to)`.
    pub icr_requests: Vec<(usize, usize)>,
    /// Input values of the analysis sweep, radians.
    pub analysis_phi: Vec<f64>,
}

impl Mechanism {
    /// Builds and validates the mechanism a problem file describes.
    pub fn from_problem(problem: &Problem) -> Result<Mechanism, ProblemError> {
        Self::from_file(&problem.path, &problem.file)
    }

    /// Builds and validates the mechanism of a parsed file; `path` is used in error messages.
    pub fn from_file(path: &Path, file: &ProblemFile) -> Result<Mechanism, ProblemError> {
        let err = |entry: String, msg: String| ProblemError::invalid(path, entry, msg);
        if file.points.is_empty() {
            return Err(err("[points]".into(), "no points are given".into()));
        }
        let mut points = Vec::with_capacity(file.points.len());
        for (name, p) in &file.points {
            if !(p.x.is_finite() && p.y.is_finite()) {
                return Err(err(
                    format!("[points].{name}"),
                    format!("coordinates must be finite (x = {}, y = {})", p.x, p.y),
                ));
            }
            points.push(Point {
                name: name.clone(),
                initial: Vec2::new(p.x, p.y),
                fixed: p.fixed,
            });
        }
        let point_index = |name: &str| points.iter().position(|p| p.name == name);

        let mut bodies = Vec::with_capacity(file.bodies.len());
        for (name, list) in &file.bodies {
            let entry = format!("[bodies].{name}");
            if list.len() < 2 {
                return Err(err(
                    entry,
                    format!("a body needs at least two points, it has {}", list.len()),
                ));
            }
            let mut idx = Vec::with_capacity(list.len());
            for pname in list {
                let i = point_index(pname)
                    .ok_or_else(|| err(entry.clone(), format!("unknown point \"{pname}\"")))?;
                if idx.contains(&i) {
                    return Err(err(entry, format!("point \"{pname}\" is listed twice")));
                }
                idx.push(i);
            }
            for a in 0..idx.len() {
                for b in a + 1..idx.len() {
                    let (pa, pb) = (&points[idx[a]], &points[idx[b]]);
                    let d = (pa.initial - pb.initial).norm();
                    if d <= 1e-12 * (1.0 + pa.initial.norm().max(pb.initial.norm())) {
                        return Err(err(
                            entry,
                            format!(
                                "points \"{}\" and \"{}\" coincide ({}, {}); a body's points must be distinct",
                                pa.name, pb.name, pa.initial.x, pa.initial.y
                            ),
                        ));
                    }
                }
            }
            bodies.push(Body {
                name: name.clone(),
                points: idx,
            });
        }
        if bodies.is_empty() {
            return Err(err("[bodies]".into(), "no bodies are given".into()));
        }

        // The ground: the one body whose points are all fixed.
        let grounds: Vec<usize> = (0..bodies.len())
            .filter(|&b| bodies[b].points.iter().all(|&p| points[p].fixed))
            .collect();
        let ground = match grounds.as_slice() {
            [] => return Err(err(
                "[bodies]".into(),
                "no ground: no body has only fixed points (mark the frame's points `fixed = true`)"
                    .into(),
            )),
            [g] => *g,
            [a, b, ..] => {
                return Err(err(
                    "[bodies]".into(),
                    format!(
                    "bodies \"{}\" and \"{}\" both have only fixed points; list the ground once",
                    bodies[*a].name, bodies[*b].name
                ),
                ))
            }
        };

        // Every point belongs to some body; two bodies share at most one point.
        for (i, p) in points.iter().enumerate() {
            if !bodies.iter().any(|b| b.points.contains(&i)) && !p.fixed {
                return Err(err(
                    format!("[points].{}", p.name),
                    "the point belongs to no body".into(),
                ));
            }
        }
        let holds =
            |b: usize, p: usize| bodies[b].points.contains(&p) || (b == ground && points[p].fixed);
        for a in 0..bodies.len() {
            for b in a + 1..bodies.len() {
                let shared: Vec<&str> = (0..points.len())
                    .filter(|&p| holds(a, p) && holds(b, p))
                    .map(|p| points[p].name.as_str())
                    .collect();
                if shared.len() > 1 {
                    return Err(err(
                        format!("[bodies].{}", bodies[b].name),
                        format!(
                            "shares more than one point with \"{}\" ({}): the two would be welded; make them one body",
                            bodies[a].name,
                            shared.join(", ")
                        ),
                    ));
                }
            }
        }
        let body_index = |entry: &str, name: &str| {
            bodies
                .iter()
                .position(|b| b.name == name)
                .ok_or_else(|| err(entry.into(), format!("unknown body \"{name}\"")))
        };

        let d = &file.driver;
        let driver = match (&d.segment, &d.body, &d.relative_to) {
            (Some(seg), None, None) => {
                if seg.len() != 2 {
                    return Err(err(
                        "[driver].segment".into(),
                        format!("a segment is two point names, got {}", seg.len()),
                    ));
                }
                let from = point_index(&seg[0])
                    .ok_or_else(|| err("[driver].segment".into(), format!("unknown point \"{}\"", seg[0])))?;
                let to = point_index(&seg[1])
                    .ok_or_else(|| err("[driver].segment".into(), format!("unknown point \"{}\"", seg[1])))?;
                let body = (0..bodies.len())
                    .find(|&b| b != ground && bodies[b].points.contains(&from) && bodies[b].points.contains(&to))
                    .ok_or_else(|| {
                        err(
                            "[driver].segment".into(),
                            format!("no moving body holds both \"{}\" and \"{}\"", seg[0], seg[1]),
                        )
                    })?;
                Driver::Segment { from, to, body }
            }
            (None, Some(bname), Some(rname)) => {
                let body = body_index("[driver].body", bname)?;
                let relative_to = body_index("[driver].relative_to", rname)?;
                if body == relative_to {
                    return Err(err("[driver]".into(), "a body cannot rotate relative to itself".into()));
                }
                if body == ground {
                    return Err(err(
                        "[driver].body".into(),
                        format!("\"{bname}\" is the ground; drive the other body relative to it"),
                    ));
                }
                if relative_to == ground {
                    let (from, to) = base_pair(&bodies[body], &points);
                    Driver::Segment { from, to, body }
                } else {
                    Driver::Relative { body, relative_to }
                }
            }
            _ => {
                return Err(err(
                    "[driver]".into(),
                    "give either `segment = [\"P\", \"Q\"]` or `body = \"...\"` with `relative_to = \"...\"`".into(),
                ))
            }
        };

        let mut icr_requests = Vec::with_capacity(file.analysis.icr.len());
        for (k, pair) in file.analysis.icr.iter().enumerate() {
            let entry = format!("[analysis].icr[{}]", k + 1);
            if pair.len() != 2 {
                return Err(err(
                    entry,
                    format!("a centre is [body, relative_to], got {} names", pair.len()),
                ));
            }
            let a = body_index(&entry, &pair[0])?;
            let b = body_index(&entry, &pair[1])?;
            if a == b {
                return Err(err(entry, "a body has no centre relative to itself".into()));
            }
            icr_requests.push((a, b));
        }
        let analysis_phi = file
            .analysis
            .phi_deg
            .values()
            .map_err(|m| err("[analysis].phi_deg".into(), m))?
            .into_iter()
            .map(f64::to_radians)
            .collect();

        let moving: Vec<usize> = (0..points.len()).filter(|&i| !points[i].fixed).collect();
        let mut slot = vec![None; points.len()];
        for (k, &p) in moving.iter().enumerate() {
            slot[p] = Some(k);
        }
        let mech = Mechanism {
            title: file.title.clone(),
            points,
            bodies,
            ground,
            driver,
            moving,
            slot,
            icr_requests,
            analysis_phi,
        };
        let coordinates = mech.n_q();
        let equations = crate::constraints::ConstraintSet::new(&mech).n_body_equations();
        let dof = coordinates as i64 - equations as i64;
        if dof != 1 {
            return Err(ProblemError::Mobility {
                path: path.to_path_buf(),
                dof,
                coordinates,
                equations,
            });
        }
        Ok(mech)
    }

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
fn base_pair(body: &Body, points: &[Point]) -> (usize, usize) {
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
