//! Building and validating a [`Mechanism`] from named points, bodies and a driver, in code or
//! from a problem file.
//!
//! Validation runs section by section: the points (finite coordinates), the bodies (known,
//! distinct, not coincident points), the ground (exactly one body of fixed points), the joints
//! (every moving point in a body, no two bodies welded by two shared points), the sliding
//! pairs, the driver, and the mobility (moving coordinates less rigid-body and sliding
//! equations = 1). Every error names the part
//! at fault in the library's terms ([`Part`]: a point, a body, the driver); a problem file
//! shows it as its entry (`[bodies].link3`, `[driver].segment`).
//!
//! ```
//! use centrode::kinematics::MechanismBuilder;
//!
//! let mech = MechanismBuilder::new()
//!     .fixed("A", 0.0, 0.0)
//!     .fixed("D", 4.0, 0.0)
//!     .point("B", 0.0, 2.0)
//!     .point("C", 4.0, 3.0)
//!     .body("ground", ["A", "D"])
//!     .body("crank", ["A", "B"])
//!     .body("coupler", ["B", "C"])
//!     .body("rocker", ["D", "C"])
//!     .drive_relative("crank", "ground")
//!     .build()
//!     .unwrap();
//! assert_eq!(mech.n_q(), 4);
//! ```

use crate::error::{number, unknown_name, MechanismError, Part};
use crate::kinematics::constraints::ConstraintSet;
use crate::kinematics::mechanism::{base_pair, Body, Driver, Mechanism, Point, Slide};
use crate::numeric::planar::Vec2;

/// Largest coordinate magnitude a mechanism may use (in its own unit): the constraint
/// residuals and tolerances involve the fourth power of lengths, which must stay finite.
pub const MAX_COORDINATE: f64 = 1e50;

/// Largest input value, degrees (a thousand turns either way from the initial pose): the sweep
/// walks to every input, so its work grows with the angle.
pub const MAX_INPUT_DEG: f64 = 360_000.0;

/// Smallest span of a mechanism's points (its length scale L): below it, squares and products
/// of lengths (L^4 in 1/2 |Phi|^2) would underflow.
pub const MIN_SIZE: f64 = 1e-50;

/// The input of a mechanism under construction, by names.
#[derive(Debug, Clone, PartialEq)]
pub enum DriverByName {
    /// Absolute rotation of the segment from the first point to the second.
    Segment(Vec<String>),
    /// Rotation of body `body` relative to body `relative_to`.
    Relative {
        /// The driven body.
        body: String,
        /// The body it turns against (the ground for a crank).
        relative_to: String,
    },
    /// A linear actuator between two points of different bodies: the input is the change of
    /// their distance.
    Distance(Vec<String>),
    /// The travel of the sliding pair whose point this is.
    Slide(String),
    /// The driver is incompletely or inconsistently given (a problem file with both forms or
    /// neither); building reports it.
    Invalid,
}

/// Named points, bodies and a driver, validated into a [`Mechanism`] by [`build`](Self::build).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MechanismBuilder {
    points: Vec<(String, Vec2, bool)>,
    bodies: Vec<(String, Vec<String>)>,
    /// Point, guide points and, for a prismatic pair, its slider's name (None: the one body
    /// that holds the point).
    slides: Vec<(String, Vec<String>, Option<Option<String>>)>,
    /// The travel limits of the slides, by their points.
    travels: Vec<(String, [f64; 2])>,
    driver: Option<DriverByName>,
}

impl MechanismBuilder {
    /// An empty mechanism.
    pub fn new() -> MechanismBuilder {
        MechanismBuilder::default()
    }

    /// Adds a moving point with its initial coordinates.
    pub fn point(mut self, name: impl Into<String>, x: f64, y: f64) -> Self {
        self.points.push((name.into(), Vec2::new(x, y), false));
        self
    }

    /// Adds a point fixed to the ground.
    pub fn fixed(mut self, name: impl Into<String>, x: f64, y: f64) -> Self {
        self.points.push((name.into(), Vec2::new(x, y), true));
        self
    }

    /// Adds a point, fixed or not.
    pub fn with_point(mut self, name: impl Into<String>, x: f64, y: f64, fixed: bool) -> Self {
        self.points.push((name.into(), Vec2::new(x, y), fixed));
        self
    }

    /// Adds a rigid body made of the named points.
    pub fn body<S: Into<String>>(
        mut self,
        name: impl Into<String>,
        points: impl IntoIterator<Item = S>,
    ) -> Self {
        self.bodies
            .push((name.into(), points.into_iter().map(Into::into).collect()));
        self
    }

    /// Adds a sliding pair (pin in slot): `point` moves along the line through the guide
    /// points `on` (two points of one body, the guide's, that does not hold `point`) and
    /// turns freely about it. The point must lie on that line in the initial pose.
    pub fn slide<S: Into<String>>(
        mut self,
        point: impl Into<String>,
        on: impl IntoIterator<Item = S>,
    ) -> Self {
        self.slides
            .push((point.into(), on.into_iter().map(Into::into).collect(), None));
        self
    }

    /// Limits the travel of the slide of `point` to [min, max] along its guide from the
    /// initial position (positive towards the second guide point): an end stop, reported
    /// where a motion goes beyond it.
    pub fn travel(mut self, point: impl Into<String>, travel: [f64; 2]) -> Self {
        self.travels.push((point.into(), travel));
        self
    }

    /// Adds a prismatic pair: body `slider`, which holds `point`, translates along the line
    /// through the guide points `on` (two points of another body) without turning against
    /// that body; `slider` None means the one body that holds `point`. The point must lie on
    /// the line in the initial pose.
    pub fn prismatic<S: Into<String>>(
        mut self,
        point: impl Into<String>,
        on: impl IntoIterator<Item = S>,
        slider: Option<&str>,
    ) -> Self {
        self.slides.push((
            point.into(),
            on.into_iter().map(Into::into).collect(),
            Some(slider.map(str::to_string)),
        ));
        self
    }

    /// Drives the absolute rotation of the segment `from -> to` (two points of one body).
    pub fn drive_segment(mut self, from: impl Into<String>, to: impl Into<String>) -> Self {
        self.driver = Some(DriverByName::Segment(vec![from.into(), to.into()]));
        self
    }

    /// Drives the rotation of `body` relative to `relative_to`.
    pub fn drive_relative(
        mut self,
        body: impl Into<String>,
        relative_to: impl Into<String>,
    ) -> Self {
        self.driver = Some(DriverByName::Relative {
            body: body.into(),
            relative_to: relative_to.into(),
        });
        self
    }

    /// Drives the distance between `from` and `to` (points of different bodies): a linear
    /// actuator, the input its extension from the initial distance.
    pub fn drive_distance(mut self, from: impl Into<String>, to: impl Into<String>) -> Self {
        self.driver = Some(DriverByName::Distance(vec![from.into(), to.into()]));
        self
    }

    /// Drives the travel of the sliding pair of `point` along its guide (positive from the
    /// guide's first point towards its second).
    pub fn drive_slide(mut self, point: impl Into<String>) -> Self {
        self.driver = Some(DriverByName::Slide(point.into()));
        self
    }

    /// Sets the driver.
    pub fn driver(mut self, driver: DriverByName) -> Self {
        self.driver = Some(driver);
        self
    }

    /// Validates the description and builds the mechanism.
    pub fn build(&self) -> Result<Mechanism, MechanismError> {
        let (points, size) = self.validate_points()?;
        let bodies = self.validate_bodies(&points, size)?;
        let ground = find_ground(&bodies, &points)?;
        check_joints(&bodies, &points, ground)?;
        let slides = self.validate_slides(&bodies, &points, ground, size)?;
        let driver = self.validate_driver(&bodies, &points, ground, &slides)?;
        let moving: Vec<usize> = (0..points.len()).filter(|&i| !points[i].fixed).collect();
        let mut slot = vec![None; points.len()];
        for (k, &p) in moving.iter().enumerate() {
            slot[p] = Some(k);
        }
        let mech = Mechanism {
            points,
            bodies,
            ground,
            driver,
            moving,
            slot,
            slides,
        };
        check_mobility(&mech)?;
        Ok(mech)
    }

    /// `[points]`: at least one, named (see [`check_name`]), with finite coordinates within
    /// [`MAX_COORDINATE`].
    /// Returns the points and their span (their length scale).
    fn validate_points(&self) -> Result<(Vec<Point>, f64), MechanismError> {
        if self.points.is_empty() {
            return Err(invalid(Part::Points, "no points are given"));
        }
        let mut points = Vec::with_capacity(self.points.len());
        for (name, p, fixed) in &self.points {
            check_name(Part::Point(name.clone()), name)?;
            if !(p.x.is_finite() && p.y.is_finite()) {
                return Err(invalid(
                    Part::Point(name.clone()),
                    format!("coordinates must be finite (x = {}, y = {})", p.x, p.y),
                ));
            }
            if p.x.abs().max(p.y.abs()) > MAX_COORDINATE {
                return Err(invalid(
                    Part::Point(name.clone()),
                    format!(
                        "coordinates beyond {MAX_COORDINATE:e} (x = {}, y = {}): their squares and products would overflow; choose a larger unit",
                        number(p.x),
                        number(p.y)
                    ),
                ));
            }
            if points.iter().any(|q: &Point| &q.name == name) {
                return Err(invalid(
                    Part::Point(name.clone()),
                    "the name is given twice",
                ));
            }
            points.push(Point {
                name: name.clone(),
                initial: *p,
                fixed: *fixed,
            });
        }
        let size = span(&points);
        if points.len() > 1 && size < MIN_SIZE {
            return Err(invalid(
                Part::Points,
                if size <= 1e-300 {
                    "all points are at one place".to_string()
                } else {
                    format!(
                        "the points span {size:e}, below {MIN_SIZE:e}: their squares and products would underflow; choose a smaller unit"
                    )
                },
            ));
        }
        Ok((points, size))
    }

    /// `[bodies]`: each at least two known, distinct points that do not coincide.
    /// Points closer than 1e-12 of the mechanism's `size` coincide, whatever the unit.
    fn validate_bodies(&self, points: &[Point], size: f64) -> Result<Vec<Body>, MechanismError> {
        let mut bodies: Vec<Body> = Vec::with_capacity(self.bodies.len());
        for (name, list) in &self.bodies {
            check_name(Part::Body(name.clone()), name)?;
            let entry = Part::Body(name.clone());
            if bodies.iter().any(|b| &b.name == name) {
                return Err(invalid(entry, "the name is given twice"));
            }
            if list.len() < 2 {
                return Err(invalid(
                    entry,
                    format!("a body needs at least two points, it has {}", list.len()),
                ));
            }
            let mut idx = Vec::with_capacity(list.len());
            for pname in list {
                let i = point_index(points, pname).ok_or_else(|| {
                    invalid(
                        entry.clone(),
                        unknown_name("point", pname, point_names(points)),
                    )
                })?;
                if idx.contains(&i) {
                    return Err(invalid(entry, format!("point \"{pname}\" is listed twice")));
                }
                idx.push(i);
            }
            for a in 0..idx.len() {
                for b in a + 1..idx.len() {
                    let (pa, pb) = (&points[idx[a]], &points[idx[b]]);
                    let d = (pa.initial - pb.initial).norm();
                    if d <= 1e-12 * size {
                        return Err(invalid(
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
            return Err(invalid(Part::Bodies, "no bodies are given"));
        }
        Ok(bodies)
    }

    /// `[[slides]]`: each a known point and two known, distinct guide points of one body (the
    /// ground for fixed points) that does not hold the point, the point on their line at the
    /// initial pose (within 1e-9 of the mechanism's size), no pair given twice.
    fn validate_slides(
        &self,
        bodies: &[Body],
        points: &[Point],
        ground: usize,
        size: f64,
    ) -> Result<Vec<Slide>, MechanismError> {
        let holds =
            |b: usize, p: usize| bodies[b].points.contains(&p) || (b == ground && points[p].fixed);
        let mut slides: Vec<Slide> = Vec::with_capacity(self.slides.len());
        for (k, (pname, on, prismatic)) in self.slides.iter().enumerate() {
            let entry = Part::Slide(k);
            let find = |name: &str| {
                point_index(points, name).ok_or_else(|| {
                    invalid(
                        entry.clone(),
                        unknown_name("point", name, point_names(points)),
                    )
                })
            };
            let point = find(pname)?;
            if on.len() != 2 {
                return Err(invalid(
                    entry,
                    format!(
                        "`on` is two point names (the guide's line), got {}",
                        on.len()
                    ),
                ));
            }
            let (a, b) = (find(&on[0])?, find(&on[1])?);
            if a == b {
                return Err(invalid(
                    entry,
                    format!(
                        "`on` names \"{}\" twice; a guide is a line through two distinct points",
                        on[0]
                    ),
                ));
            }
            let (pa, pb) = (points[a].initial, points[b].initial);
            let e = pb - pa;
            if e.norm() <= 1e-12 * size {
                return Err(invalid(
                    entry,
                    format!(
                        "the guide points \"{}\" and \"{}\" coincide ({}, {}): they give no line",
                        on[0],
                        on[1],
                        number(pa.x),
                        number(pa.y)
                    ),
                ));
            }
            if point == a || point == b {
                return Err(invalid(
                    entry,
                    format!("\"{pname}\" is a guide point itself; it would slide on its own line"),
                ));
            }
            let guides: Vec<usize> = (0..bodies.len())
                .filter(|&g| holds(g, a) && holds(g, b))
                .collect();
            let guide = match guides.as_slice() {
                [g] => *g,
                [] => {
                    return Err(invalid(
                        entry,
                        format!(
                            "no body holds both guide points \"{}\" and \"{}\"",
                            on[0], on[1]
                        ),
                    ))
                }
                _ => {
                    return Err(invalid(
                        entry,
                        format!(
                            "more than one body holds both guide points \"{}\" and \"{}\"",
                            on[0], on[1]
                        ),
                    ))
                }
            };
            if holds(guide, point) {
                return Err(invalid(
                    entry,
                    format!(
                        "\"{pname}\" belongs to \"{}\", the body of its own guide; a slide joins two bodies",
                        bodies[guide].name
                    ),
                ));
            }
            let p = points[point].initial;
            let (_, off) = crate::numeric::planar::along_and_off(p, pa, pb);
            if off.abs() > 1e-9 * size {
                // The foot of the point on the line, to 12 digits (within the tolerance of 1e-9 of
                // the size).
                let foot = crate::numeric::planar::foot_on_line(p, pa, pb);
                return Err(invalid(
                    entry,
                    format!(
                        "\"{pname}\" is {} off the line through \"{}\" and \"{}\" at the initial pose; put it on the guide (its foot there is x = {}, y = {})",
                        number(crate::error::significant(off.abs(), 6)),
                        on[0],
                        on[1],
                        number(crate::error::significant(foot.x, 12)),
                        number(crate::error::significant(foot.y, 12))
                    ),
                ));
            }
            let same = |s: &Slide| {
                s.point == point && (s.on == (a, b) || s.on == (b, a) || s.guide == guide)
            };
            if slides.iter().any(same) {
                return Err(invalid(
                    entry,
                    format!("\"{pname}\" already slides on \"{}\"", bodies[guide].name),
                ));
            }
            let slider = match prismatic {
                None => None,
                Some(named) => {
                    let holders: Vec<usize> =
                        (0..bodies.len()).filter(|&h| holds(h, point)).collect();
                    let slider = match named {
                        Some(name) => {
                            let b = bodies.iter().position(|b| &b.name == name).ok_or_else(|| {
                                invalid(
                                    entry.clone(),
                                    unknown_name("body", name, bodies.iter().map(|b| b.name.as_str())),
                                )
                            })?;
                            if !holders.contains(&b) {
                                return Err(invalid(
                                    entry,
                                    format!("the slider \"{name}\" does not hold \"{pname}\""),
                                ));
                            }
                            b
                        }
                        None => match holders.as_slice() {
                            [h] => *h,
                            _ => {
                                return Err(invalid(
                                    entry,
                                    format!(
                                        "\"{pname}\" belongs to {}: name the slider (`slider = \"...\"`), the body that keeps its angle to the guide",
                                        holders
                                            .iter()
                                            .map(|&h| format!("\"{}\"", bodies[h].name))
                                            .collect::<Vec<_>>()
                                            .join(", ")
                                    ),
                                ))
                            }
                        },
                    };
                    if slider == ground {
                        return Err(invalid(
                            entry,
                            format!(
                                "the slider would be the ground; make \"{}\" hold the point and the ground the guide",
                                bodies[guide].name
                            ),
                        ));
                    }
                    Some(slider)
                }
            };
            let travel = match self
                .travels
                .iter()
                .filter(|(n, _)| n == pname)
                .collect::<Vec<_>>()[..]
            {
                [] => None,
                [(_, [lo, hi])] => {
                    let (lo, hi) = (*lo, *hi);
                    if !(lo.is_finite() && hi.is_finite()) {
                        return Err(invalid(
                            entry,
                            format!("`travel` = [{lo}, {hi}] must be finite"),
                        ));
                    }
                    if lo >= hi {
                        return Err(invalid(
                            entry,
                            format!(
                                "`travel` = [{}, {}] is empty; give [min, max] with min < max",
                                number(lo),
                                number(hi)
                            ),
                        ));
                    }
                    if lo > 0.0 || hi < 0.0 {
                        return Err(invalid(
                            entry,
                            format!(
                                "`travel` = [{}, {}] leaves out the initial position (0): it is measured along the guide from there",
                                number(lo),
                                number(hi)
                            ),
                        ));
                    }
                    Some([lo, hi])
                }
                _ => {
                    return Err(invalid(
                        entry,
                        format!("the travel of \"{pname}\" is given twice"),
                    ))
                }
            };
            slides.push(Slide {
                point,
                on: (a, b),
                guide,
                slider,
                travel,
            });
        }
        if let Some((name, _)) = self
            .travels
            .iter()
            .find(|(n, _)| !self.slides.iter().any(|(p, _, _)| p == n))
        {
            return Err(invalid(
                Part::Points,
                format!("a travel is given for \"{name}\", which slides on no guide"),
            ));
        }
        Ok(slides)
    }

    /// `[driver]`: a segment of one moving body, a body relative to another, an actuator
    /// between two bodies or a slide's travel.
    fn validate_driver(
        &self,
        bodies: &[Body],
        points: &[Point],
        ground: usize,
        slides: &[Slide],
    ) -> Result<Driver, MechanismError> {
        let body_index = |entry: Part, name: &str| {
            bodies.iter().position(|b| b.name == name).ok_or_else(|| {
                let names = bodies.iter().map(|b| b.name.as_str());
                invalid(entry, unknown_name("body", name, names))
            })
        };
        match &self.driver {
            Some(DriverByName::Segment(seg)) => {
                let entry = Part::DriverSegment;
                if seg.len() != 2 {
                    return Err(invalid(
                        entry.clone(),
                        format!("a segment is two point names, got {}", seg.len()),
                    ));
                }
                let find = |name: &str| {
                    point_index(points, name)
                        .ok_or_else(|| invalid(entry.clone(), unknown_name("point", name, point_names(points))))
                };
                let (from, to) = (find(&seg[0])?, find(&seg[1])?);
                if from == to {
                    return Err(invalid(
                        entry.clone(),
                        format!(
                            "names \"{}\" twice; a segment joins two distinct points of one body",
                            seg[0]
                        ),
                    ));
                }
                let body = (0..bodies.len())
                    .find(|&b| {
                        b != ground && bodies[b].points.contains(&from) && bodies[b].points.contains(&to)
                    })
                    .ok_or_else(|| {
                        invalid(
                            entry.clone(),
                            format!("no moving body holds both \"{}\" and \"{}\"", seg[0], seg[1]),
                        )
                    })?;
                Ok(Driver::Segment { from, to, body })
            }
            Some(DriverByName::Relative { body: bname, relative_to: rname }) => {
                let body = body_index(Part::DriverBody, bname)?;
                let relative_to = body_index(Part::DriverReference, rname)?;
                if body == relative_to {
                    return Err(invalid(Part::Driver, "a body cannot rotate relative to itself"));
                }
                if body == ground {
                    return Err(invalid(
                        Part::DriverBody,
                        format!("\"{bname}\" is the ground; drive the other body relative to it"),
                    ));
                }
                if relative_to == ground {
                    let (from, to) = base_pair(&bodies[body], points);
                    Ok(Driver::Segment { from, to, body })
                } else {
                    Ok(Driver::Relative { body, relative_to })
                }
            }
            Some(DriverByName::Distance(ends)) => {
                let entry = Part::DriverDistance;
                if ends.len() != 2 {
                    return Err(invalid(
                        entry,
                        format!("an actuator is two point names, got {}", ends.len()),
                    ));
                }
                let find = |name: &str| {
                    point_index(points, name).ok_or_else(|| {
                        invalid(entry.clone(), unknown_name("point", name, point_names(points)))
                    })
                };
                let (from, to) = (find(&ends[0])?, find(&ends[1])?);
                if from == to {
                    return Err(invalid(
                        entry,
                        format!("names \"{}\" twice; an actuator joins two distinct points", ends[0]),
                    ));
                }
                let holds =
                    |b: usize, p: usize| bodies[b].points.contains(&p) || (b == ground && points[p].fixed);
                if let Some(b) = (0..bodies.len())
                    .find(|&b| holds(b, from) && holds(b, to))
                    .map(|b| &bodies[b])
                {
                    return Err(invalid(
                        entry,
                        format!(
                            "\"{}\" and \"{}\" are both on body \"{}\", whose distance is fixed; an actuator joins points of two different bodies",
                            ends[0], ends[1], b.name
                        ),
                    ));
                }
                let d = (points[to].initial - points[from].initial).norm();
                if d <= 1e-9 * span(points) {
                    return Err(invalid(
                        entry,
                        format!(
                            "\"{}\" and \"{}\" coincide at the initial pose; an actuator has a length",
                            ends[0], ends[1]
                        ),
                    ));
                }
                Ok(Driver::Distance { from, to })
            }
            Some(DriverByName::Slide(name)) => {
                let entry = Part::DriverSlide;
                let p = point_index(points, name).ok_or_else(|| {
                    invalid(entry.clone(), unknown_name("point", name, point_names(points)))
                })?;
                let slide = slides.iter().position(|s| s.point == p).ok_or_else(|| {
                    invalid(
                        entry.clone(),
                        if slides.is_empty() {
                            format!("\"{name}\" slides on no guide: the mechanism has no [[slides]]")
                        } else {
                            let names: Vec<String> = slides
                                .iter()
                                .map(|s| format!("\"{}\"", points[s.point].name))
                                .collect();
                            format!(
                                "\"{name}\" slides on no guide; the sliding points are {}",
                                names.join(", ")
                            )
                        },
                    )
                })?;
                Ok(Driver::Travel { slide })
            }
            Some(DriverByName::Invalid) | None => Err(invalid(
                Part::Driver,
                "give one of `segment = [\"P\", \"Q\"]`, `body = \"...\"` with `relative_to = \"...\"`, `distance = [\"P\", \"Q\"]` (a linear actuator) or `slide = \"P\"` (a slide's travel)",
            )),
        }
    }
}

fn invalid(part: Part, message: impl Into<String>) -> MechanismError {
    MechanismError::Invalid {
        part,
        message: message.into(),
    }
}

/// The length scale of the points' initial coordinates (`mechanism::length_scale`).
fn span(points: &[Point]) -> f64 {
    let x0: Vec<f64> = points
        .iter()
        .flat_map(|p| [p.initial.x, p.initial.y])
        .collect();
    crate::kinematics::mechanism::length_scale(&x0)
}

fn point_names(points: &[Point]) -> impl Iterator<Item = &str> {
    points.iter().map(|p| p.name.as_str())
}

fn point_index(points: &[Point], name: &str) -> Option<usize> {
    points.iter().position(|p| p.name == name)
}

/// The ground: the one body whose points are all fixed.
fn find_ground(bodies: &[Body], points: &[Point]) -> Result<usize, MechanismError> {
    let grounds: Vec<usize> = (0..bodies.len())
        .filter(|&b| bodies[b].points.iter().all(|&p| points[p].fixed))
        .collect();
    match grounds.as_slice() {
        [] => Err(invalid(
            Part::Bodies,
            "no ground: no body has only fixed points (mark the frame's points `fixed = true`)",
        )),
        [g] => Ok(*g),
        [a, b, ..] => Err(invalid(
            Part::Bodies,
            format!(
                "bodies \"{}\" and \"{}\" both have only fixed points; list the ground once",
                bodies[*a].name, bodies[*b].name
            ),
        )),
    }
}

/// Every moving point belongs to a body; two bodies share at most one point.
fn check_joints(bodies: &[Body], points: &[Point], ground: usize) -> Result<(), MechanismError> {
    for (i, p) in points.iter().enumerate() {
        if !bodies.iter().any(|b| b.points.contains(&i)) && !p.fixed {
            return Err(invalid(
                Part::Point(p.name.clone()),
                "the point belongs to no body",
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
                return Err(invalid(
                    Part::Body(bodies[b].name.clone()),
                    format!(
                        "shares more than one point with \"{}\" ({}): the two would be welded; make them one body",
                        bodies[a].name,
                        shared.join(", ")
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// One degree of freedom: moving coordinates less rigid-body equations.
fn check_mobility(mech: &Mechanism) -> Result<(), MechanismError> {
    let coordinates = mech.n_q();
    let cs = ConstraintSet::new(mech);
    let equations = cs.n_body_equations();
    let sliding = cs.n_sliding_equations();
    let dof = coordinates as i64 - equations as i64;
    if dof != 1 {
        return Err(MechanismError::Mobility {
            dof,
            coordinates,
            equations,
            sliding,
        });
    }
    Ok(())
}

/// A point's or body's name: not empty and without control characters (a newline or tab in a
/// name would break every line-based output: the summary, plot labels, CSV readers).
fn check_name(part: Part, name: &str) -> Result<(), MechanismError> {
    if name.is_empty() {
        let whole = match part {
            Part::Point(_) => Part::Points,
            _ => Part::Bodies,
        };
        return Err(invalid(whole, "a name is empty"));
    }
    if let Some(c) = name.chars().find(|c| c.is_control()) {
        return Err(invalid(
            part,
            format!(
                "the name holds the control character U+{:04X}; use letters, digits and punctuation",
                c as u32
            ),
        ));
    }
    Ok(())
}
