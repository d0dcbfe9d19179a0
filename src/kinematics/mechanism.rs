//! The mechanism model: named points with initial coordinates, rigid bodies as lists of points,
//! the ground, the driver and the moving coordinates q.
//!
//! Two bodies that share a point are joined by a revolute joint there. Every fixed point belongs
//! to the ground (the body whose points are all fixed), so a body holding a fixed point is pinned
//! to the ground at it. The moving coordinates are `q = [x_i, y_i]` of the non-fixed points, in
//! file order; the full coordinate vector `x` holds every point (fixed ones stay at their initial
//! coordinates), and the design vector of synthesis is a selection of the initial coordinates
//! `x0`.

use crate::kinematics::constraints::InputKind;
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
    /// A linear actuator between points `from` and `to` (of different bodies): the input is
    /// the change s of their distance from its initial value.
    Distance {
        /// One end (the cylinder's mount).
        from: usize,
        /// The other end (the rod's).
        to: usize,
    },
    /// The travel s of sliding pair `slide` (an index into [`Mechanism::slides`]): its point's
    /// displacement along the guide from its initial place, positive from the first guide
    /// point towards the second.
    Travel {
        /// The sliding pair.
        slide: usize,
    },
}

impl Driver {
    /// What the input measures: an angle for the rotations, a length for an actuator or a
    /// slide's travel.
    pub fn input_kind(&self) -> InputKind {
        match self {
            Driver::Segment { .. } | Driver::Relative { .. } => InputKind::Angle,
            Driver::Distance { .. } | Driver::Travel { .. } => InputKind::Length,
        }
    }
}

/// A sliding pair: point `point`, held by one or more bodies, moves along the line through
/// the guide points `on` of body `guide`: a pin in a slot, turning freely about it, or with
/// `slider` a prismatic pair, whose body keeps its angle to the guide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slide {
    /// The sliding point.
    pub point: usize,
    /// Two points of the guide's body that the line passes through.
    pub on: (usize, usize),
    /// The body that carries the guide (the ground for fixed guide points).
    pub guide: usize,
    /// For a prismatic pair, the slider: the one body that holds `point`, which translates
    /// along the guide without turning against it.
    pub slider: Option<usize>,
    /// The travel the pair allows, [min, max] along the guide from the initial position
    /// (positive towards the second guide point; None: unlimited). Analyses and designs
    /// report where the motion goes beyond it.
    pub travel: Option<[f64; 2]>,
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
    /// The sliding pairs, in the order given.
    pub slides: Vec<Slide>,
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

    /// What the input measures.
    pub fn input_kind(&self) -> InputKind {
        self.driver.input_kind()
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

    /// The links as a designer lists them: per body (file order, the ground's among them), the
    /// distance at the initial pose between every two of its joints (points it shares with
    /// another body, slide pins and an actuator's ends), as (body, a, b, length).
    pub fn link_lengths(&self) -> Vec<(usize, usize, usize, f64)> {
        let joint = |p: usize| {
            self.bodies_of_point(p).len() >= 2
                || self.slides.iter().any(|s| s.point == p)
                || matches!(self.driver, Driver::Distance { from, to } if from == p || to == p)
        };
        let mut out = Vec::new();
        for (b, body) in self.bodies.iter().enumerate() {
            let js: Vec<usize> = body.points.iter().copied().filter(|&p| joint(p)).collect();
            for i in 0..js.len() {
                for k in i + 1..js.len() {
                    let d = (self.points[js[k]].initial - self.points[js[i]].initial).norm();
                    out.push((b, js[i], js[k], d));
                }
            }
        }
        out
    }

    /// The bodies other than the ground, in file order.
    pub fn moving_bodies(&self) -> Vec<usize> {
        (0..self.bodies.len())
            .filter(|&b| b != self.ground)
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

    /// The points' names, in file order.
    pub fn point_names(&self) -> impl Iterator<Item = &str> {
        self.points.iter().map(|p| p.name.as_str())
    }

    /// The bodies' names, in file order.
    pub fn body_names(&self) -> impl Iterator<Item = &str> {
        self.bodies.iter().map(|b| b.name.as_str())
    }
}

/// Fixed points first (they give linear equations), then file order.
pub(crate) fn base_pair(body: &Body, points: &[Point]) -> (usize, usize) {
    // The body's points with the fixed ones first, each group in file order (no allocation:
    // called per pose).
    let fixed = |want: bool| {
        body.points
            .iter()
            .copied()
            .filter(move |&p| points[p].fixed == want)
    };
    let mut order = fixed(true).chain(fixed(false));
    let first = order.next().unwrap_or(0);
    (first, order.next().unwrap_or(first))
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

/// A closed loop of four bodies joined at four distinct points: a four-bar loop.
#[derive(Debug, Clone, PartialEq)]
pub struct FourBarLoop {
    /// The bodies in loop order; the ground first where it is in the loop.
    pub bodies: [usize; 4],
    /// The joint between body k and body k+1 (mod 4).
    pub joints: [usize; 4],
}

/// Grashof's classification of a four-bar loop by its link lengths s <= p <= q <= l.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Grashof {
    /// s + l < p + q, the shortest link is the ground: both links at the ground turn fully.
    DoubleCrank,
    /// s + l < p + q, the shortest link is next to the ground: it turns fully, its opposite
    /// rocks.
    CrankRocker,
    /// s + l < p + q, the shortest link is opposite the ground: the coupler turns fully
    /// relative to the others, the links at the ground rock.
    DoubleRocker,
    /// s + l < p + q in a loop without the ground.
    Grashof,
    /// s + l = p + q: the loop passes a flat position where it may change branch.
    ChangePoint,
    /// s + l > p + q: no link turns fully (triple rocker).
    NonGrashof,
}

impl Grashof {
    /// The class's name, as in a problem file's `grashof` key (`crank-rocker`).
    pub fn name(self) -> &'static str {
        match self {
            Grashof::DoubleCrank => "double-crank",
            Grashof::CrankRocker => "crank-rocker",
            Grashof::DoubleRocker => "double-rocker",
            Grashof::Grashof => "grashof",
            Grashof::ChangePoint => "change-point",
            Grashof::NonGrashof => "non-grashof",
        }
    }
}

impl Mechanism {
    /// The four-bar loops of the topology (each once).
    pub fn four_bar_loops(&self) -> Vec<FourBarLoop> {
        let nb = self.bodies.len();
        let joints = self.joints();
        // The points where two bodies meet.
        let shared = |a: usize, b: usize| {
            joints
                .iter()
                .filter(|j| j.bodies.contains(&a) && j.bodies.contains(&b))
                .map(|j| j.point)
                .next()
        };
        let mut out: Vec<FourBarLoop> = Vec::new();
        for b0 in 0..nb {
            for b1 in 0..nb {
                for b2 in 0..nb {
                    for b3 in 0..nb {
                        let bs = [b0, b1, b2, b3];
                        if (0..4).any(|i| (i + 1..4).any(|k| bs[i] == bs[k])) {
                            continue;
                        }
                        let js: Vec<Option<usize>> =
                            (0..4).map(|k| shared(bs[k], bs[(k + 1) % 4])).collect();
                        let Some(js) = js.into_iter().collect::<Option<Vec<usize>>>() else {
                            continue;
                        };
                        if (0..4).any(|i| (i + 1..4).any(|k| js[i] == js[k])) {
                            continue;
                        }
                        let mut sorted = bs;
                        sorted.sort_unstable();
                        if out.iter().any(|l| {
                            let mut s = l.bodies;
                            s.sort_unstable();
                            s == sorted
                        }) {
                            continue;
                        }
                        // Rotate so the ground (or the lowest body) comes first.
                        let first = bs
                            .iter()
                            .position(|&b| b == self.ground)
                            .unwrap_or_else(|| (0..4).min_by_key(|&k| bs[k]).unwrap_or(0));
                        out.push(FourBarLoop {
                            bodies: std::array::from_fn(|k| bs[(first + k) % 4]),
                            joints: std::array::from_fn(|k| js[(first + k) % 4]),
                        });
                    }
                }
            }
        }
        out
    }

    /// Length of each link of a loop at coordinates `x`: body k spans joints k-1 and k.
    pub fn loop_lengths(&self, l: &FourBarLoop, x: &[f64]) -> [f64; 4] {
        std::array::from_fn(|k| {
            let (a, b) = (l.joints[(k + 3) % 4], l.joints[k]);
            (crate::numeric::planar::point(x, a) - crate::numeric::planar::point(x, b)).norm()
        })
    }

    /// Grashof's class of a loop at coordinates `x`; equality within `1e-9` of the longest
    /// link is a change point.
    pub fn grashof(&self, l: &FourBarLoop, x: &[f64]) -> Grashof {
        let len = self.loop_lengths(l, x);
        let mut order = [0usize, 1, 2, 3];
        order.sort_by(|&a, &b| len[a].total_cmp(&len[b]));
        let (s, p, q, lg) = (len[order[0]], len[order[1]], len[order[2]], len[order[3]]);
        let slack = (p + q) - (s + lg);
        if slack.abs() <= 1e-9 * lg {
            return Grashof::ChangePoint;
        }
        if slack < 0.0 {
            return Grashof::NonGrashof;
        }
        if l.bodies[0] != self.ground {
            return Grashof::Grashof;
        }
        match order[0] {
            0 => Grashof::DoubleCrank,
            1 | 3 => Grashof::CrankRocker,
            _ => Grashof::DoubleRocker,
        }
    }

    /// The dyads of the closed-form plan of the mechanism without its passenger points (the
    /// plan the sweep solves by), in this mechanism's point indices; empty where the topology
    /// has no plan or needs a loop closure (whose dyads may align where the mechanism itself is
    /// regular).
    pub fn dyad_joints(&self) -> Vec<crate::kinematics::DyadJoint> {
        use crate::kinematics::dyads::DyadPlan;
        use crate::kinematics::passengers::Passengers;
        let passengers = Passengers::of(self);
        let core = passengers.as_ref().map_or(self, |p| &p.core);
        let cs = crate::kinematics::ConstraintSet::new(core);
        let plans = DyadPlan::alternatives(&cs, &core.initial_coordinates());
        let Some(plan) = plans.first().filter(|p| !p.has_closure()) else {
            return Vec::new();
        };
        let point = |k: usize| passengers.as_ref().map_or(k, |p| p.core_points[k]);
        plan.dyad_joints()
            .into_iter()
            .map(|d| crate::kinematics::DyadJoint {
                p: point(d.p),
                a: point(d.a),
                q: point(d.q),
                b: point(d.b),
            })
            .collect()
    }

    /// Where transmission angles are defined: the [`Mechanism::transmission_joints`], then
    /// the pin of every slide (pin in slot) held by one moving link only, with one other
    /// joint (the slider-crank's rod).
    pub fn transmissions(&self) -> Vec<crate::kinematics::motion::TransmissionAt> {
        use crate::kinematics::motion::TransmissionAt;
        let mut out: Vec<TransmissionAt> = self
            .transmission_joints()
            .into_iter()
            .map(|(joint, a, b)| TransmissionAt::Joint { joint, a, b })
            .collect();
        for s in self.slides.iter().filter(|s| s.slider.is_none()) {
            let holders = self.bodies_of_point(s.point);
            if let [b] = holders[..] {
                // The link's one other joint (a coupler point it carries does not count).
                let joints: Vec<usize> = self.bodies[b]
                    .points
                    .iter()
                    .copied()
                    .filter(|&p| p != s.point && self.bodies_of_point(p).len() >= 2)
                    .collect();
                if let (true, [a]) = (b != self.ground, joints.as_slice()) {
                    out.push(TransmissionAt::Slide {
                        pin: s.point,
                        a: *a,
                        g1: s.on.0,
                        g2: s.on.1,
                    });
                }
            }
        }
        out
    }

    /// Joints where a transmission angle is defined: (joint, the other point of its first
    /// link, the other point of its second). These are the joints of exactly two moving
    /// binary links, and the joint of every dyad of the closed-form plan (between the links
    /// to its two known points), so the output joint of a four-bar loop has one whatever else
    /// its links carry.
    pub fn transmission_joints(&self) -> Vec<(usize, usize, usize)> {
        let mut out = Vec::new();
        for j in self.joints() {
            let binaries: Vec<usize> = j
                .bodies
                .iter()
                .copied()
                .filter(|&b| b != self.ground && self.bodies[b].points.len() == 2)
                .collect();
            if j.bodies.len() == 2 && binaries.len() == 2 {
                let other = |b: usize| {
                    self.bodies[b]
                        .points
                        .iter()
                        .copied()
                        .find(|&p| p != j.point)
                };
                if let (Some(a), Some(b)) = (other(binaries[0]), other(binaries[1])) {
                    out.push((j.point, a, b));
                }
            }
        }
        // The joint of each dyad of the closed-form plan, between the links to its two known
        // points: the output joint of a four-bar loop whatever else its links carry (a
        // coupler point, a third joint).
        for d in self.dyad_joints() {
            let known = out
                .iter()
                .any(|&(j, a, b)| j == d.p && ((a, b) == (d.a, d.b) || (a, b) == (d.b, d.a)));
            if d.p == d.q && !known {
                out.push((d.p, d.a, d.b));
            }
        }
        out
    }
}
