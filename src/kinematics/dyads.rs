//! Closed-form position and velocity analysis for topologies that decompose into dyads, the
//! fast path of the sweep (the general Newton/LM solver is the fallback).
//!
//! Starting from the fixed points, moving points are found one group at a time:
//! - driven segment with a known end: x_to = x_from + R(phi) d0, d0 = x0_to - x0_from;
//! - RRR dyad: p at distances r_a, r_b from known a, b: the intersection of two circles, on
//!   the side of the line a -> b where the pose has it (read from the initial pose and again
//!   after each step of the general solver; an assembly mode keeps its side until the circles
//!   become tangent). With e = b - a, t = (1 + (r_a^2 - r_b^2) / |e|^2) / 2 and
//!   s^2 = r_a^2 / |e|^2 - t^2: p = a + t e + side s J e;
//! - rigid attachment to two known points: x_p = x_a + c (x_b - x_a) with the complex ratio
//!   c = (x0_p - x0_a) / (x0_b - x0_a);
//! - driven segment i -> j with i at r_a from known a and j at r_b from known b: i lies on the
//!   circle (a, r_a) and on the circle (b - R(phi) d0, r_b), a dyad with a moving virtual point;
//! - linear actuator (an RPR dyad): p at r_a from known a and at the actuator's length
//!   L = L0 + s from its known other end b, the dyad with a radius that the input sets; its
//!   velocity per unit input solves (p - a).(v - v_a) = 0, (p - b).(v - v_b) = L;
//! - slide travel on a known guide (a, b): x_p = x_a + c (x_b - x_a) with
//!   c = ((x0_p - x0_a) . e0 + |e0| s) / |e0|^2, e0 = x0_b - x0_a.
//!
//! **One-parameter loop closure.** Where no group applies (the Watt six-bar driven by its
//! coupler, say), one distance |x_p - x_a| = r to a known point a is replaced by a virtual
//! input theta, x_p = x_a + R(theta) (x0_p - x0_a); the groups then reach every point and one
//! scalar equation g(x(theta, phi)) = 0 is left over. It is solved by Newton's method in theta,
//! theta <- theta - g / g_theta with g_theta = grad g . x_theta, from the caller's prediction.
//! Each virtual input that closes the rest gives one plan ([`DyadPlan::alternatives`]); a dyad
//! of a closure may align where the mechanism itself is regular, and another plan then serves.
//!
//! Velocities per unit input follow by differentiating each group: for a dyad,
//! (p - a).(v_p - v_a) = 0 and (p - b).(v_p - v_b) = 0, a 2 x 2 solve; the same formulas give
//! the tangent x_theta. With a closure, theta' = -(g_phi + grad g . x_phi) / g_theta and
//! xdot = x_phi + theta' x_theta.

use std::f64::consts::FRAC_PI_2;

use crate::kinematics::constraints::{ConstraintSet, Equation, InputKind};
use crate::numeric::lanes::{F64s, Points, Real, V2};
use crate::numeric::planar::{cross, max_abs, point, sin_cos_step, Vec2};

/// One closed-form group.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Group {
    /// x_to = x_from + R(phi) d0.
    Driven { from: usize, to: usize, d0: Vec2 },
    /// x_p = x_a + R(theta) d0: the virtual input of a loop closure.
    Rotated { p: usize, a: usize, d0: Vec2 },
    /// Circle-circle intersection (squared radii, 1 / min(r_a, r_b)^2).
    Dyad {
        p: usize,
        a: usize,
        b: usize,
        side: f64,
        ra2: f64,
        rb2: f64,
        inv_rmin2: f64,
    },
    /// x_p = x_a + c (x_b - x_a), complex product.
    Attach {
        p: usize,
        a: usize,
        b: usize,
        c: Vec2,
    },
    /// i on circle (a, r_a), j = i + R(phi) d0 on circle (b, r_b).
    DrivenDyad {
        i: usize,
        j: usize,
        a: usize,
        b: usize,
        side: f64,
        ra2: f64,
        rb2: f64,
        inv_rmin2: f64,
        d0: Vec2,
    },
    /// p on circle (a, r_a) and on circle (b, L0 + s): an actuator's free end.
    Stretched {
        p: usize,
        a: usize,
        b: usize,
        side: f64,
        ra2: f64,
        l0: f64,
        inv_rmin2: f64,
    },
    /// x_p = x_a + (c0 + s / |e0|) (x_b - x_a): a sliding point placed by its travel.
    Guided {
        p: usize,
        a: usize,
        b: usize,
        c0: f64,
        inv_n: f64,
    },
}

/// A dyad of a closed-form plan: point p at a fixed distance from the known point a, and
/// point q (p itself for an RRR dyad; the other end of the driven segment p -> q for a driven
/// dyad) at a fixed distance from the known point b. With u = x_p - x_a and w = x_q - x_b the
/// dyad is the triangle (a, p, b') with b' = x_b - (x_q - x_p), and it is singular (its two
/// circles tangent: a limit position, or a bifurcation where the branches cross) when the
/// triangle is flat, u x w = 0. [`DyadJoint::clearance`] measures how far it is from that.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DyadJoint {
    /// The joint at distance r_a from a.
    pub p: usize,
    /// The known point of p's link.
    pub a: usize,
    /// The joint at distance r_b from b (p for an RRR dyad).
    pub q: usize,
    /// The known point of q's link.
    pub b: usize,
}

impl DyadJoint {
    /// The dyad's clearance from alignment at pose x, in units of length: the height of the
    /// triangle (a, p, b') over its base, h = |u x w| / |u - w| (for an RRR dyad, the
    /// distance of the joint p from the line through a and b), with its gradient with respect
    /// to x_p, x_a, x_q and x_b (in that order; p = q adds two entries for one point).
    /// h = 0 exactly at the dyad's singular configurations. A base of zero length (b' on a)
    /// gives h = 0 and a zero gradient.
    pub fn clearance(&self, x: &[f64]) -> (f64, [(usize, Vec2); 4]) {
        let u = point(x, self.p) - point(x, self.a);
        let w = point(x, self.q) - point(x, self.b);
        let c = cross(u, w);
        let e = u - w;
        let n = e.norm();
        if n == 0.0 {
            let z = Vec2::zeros();
            return (0.0, [(self.p, z), (self.a, z), (self.q, z), (self.b, z)]);
        }
        let h = c.abs() / n;
        // dh/du = sign(c) (w.y, -w.x) / n - h e / n^2, dh/dw = sign(c) (-u.y, u.x) / n + h e / n^2.
        let s = c.signum();
        let gu = Vec2::new(w.y, -w.x) * (s / n) - e * (h / (n * n));
        let gw = Vec2::new(-u.y, u.x) * (s / n) + e * (h / (n * n));
        (
            h,
            [(self.p, gu), (self.a, -gu), (self.q, gw), (self.b, -gw)],
        )
    }
}

/// The closed-form plan of a topology, when it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct DyadPlan {
    groups: Vec<Group>,
    /// What the input measures (how the groups read it).
    input: InputKind,
    /// The unit of the input tolerances: 1 for an angle, the length scale for a length.
    input_unit: f64,
    /// The equation left over by a virtual input, solved by Newton's method in theta.
    closure: Option<Closure>,
}

/// The leftover equation of a loop closure.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Closure {
    eq: Equation,
    /// |x0_j - x0_i|^2 of a leftover distance.
    length2: f64,
}

/// Result of a closed-form solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DyadSolve {
    /// How far the pose is from a limit position (0 at one): the smallest |h| / r over the
    /// dyads and, with a closure, |g_theta| / (|grad g| |x_theta|).
    pub margin: f64,
    /// The virtual input theta (0 without a closure) and its rate d theta / d phi.
    pub theta: f64,
    pub theta_rate: f64,
}

/// Newton iterations allowed for a loop closure.
const CLOSURE_ITERATIONS: usize = 8;
/// Evaluations allowed to bracket and to locate a limit position in closed form.
const LIMIT_ITERATIONS: usize = 60;
/// A limit's input is located to this width of its bracket (radians; for a length input,
/// times the length scale, as the probe below) ...
const LIMIT_INPUT_TOLERANCE: f64 = 1e-14;
/// ... or until the squared dyad margin at its assembled side is below this.
const LIMIT_MARGIN2: f64 = 1e-20;
/// A dyad's limit is confirmed this far beyond it (radians), where its squared margin must
/// have fallen by at least this share of the slope it had on the way.
const LIMIT_PROBE: f64 = 1e-6;
const LIMIT_SLOPE_SHARE: f64 = 0.01;
/// A closure's fold is located to this motion of the points across its bracket in theta
/// (share of the length scale; phi is then exact to its square).
const LIMIT_POSITION_TOLERANCE: f64 = 1e-9;
/// A closure's fold is not looked for where a dyad of its plan comes this near its own limit
/// (squared margin): the plan there may hand over to another.
const LIMIT_DYAD_MARGIN2: f64 = 1e-6;
/// A closure has converged when its Newton step moves no point by more than this share of the
/// length scale: the step is then applied to first order (position error of its square) and
/// the velocity is that of the pass before it (error of the order of the step, which the
/// velocity centres amplify: 2e-12 keeps them within 1e-10 of Kennedy's, projectively, over the
/// paper's six-bar; with the septic predictor most steps still converge in one pass).
const CLOSURE_STEP: f64 = 2e-12;

/// How far the decomposition has got with one moving body.
#[derive(Debug, Clone, Copy, PartialEq)]
enum BodyState {
    /// At most one point known (the anchor, once there is one).
    Open(Option<usize>),
    /// A group has placed `second` using the body's own condition from `anchor` (its distance,
    /// or the driven segment): the pair holds the body, every other point follows.
    Held(usize, usize),
    /// Every point known and the body's rigidity accounted for.
    Done,
}

/// The decomposition in progress, body by body. A body's rigidity (2k - 3 conditions for k
/// points) is used exactly once: one distance from its first known point (by a dyad or a
/// virtual input) or its driven segment, then every other point by attachment to the pair.
/// Where other groups place two points of a body first, the distance between them is a
/// condition no group accounts for (a leftover: at most one, the loop closure's).
#[derive(Clone)]
struct Decomposition {
    known: Vec<bool>,
    bodies: Vec<BodyState>,
    groups: Vec<Group>,
    leftover: Vec<Equation>,
    /// A body determined twice over (no closed form describes it).
    failed: bool,
    /// Equations a group has accounted for beyond the bodies' (an actuator's length, a
    /// slide's alignment and travel).
    used: Vec<Equation>,
}

impl Decomposition {
    fn new(cs: &ConstraintSet) -> Decomposition {
        let mut d = Decomposition {
            known: cs.fixed.clone(),
            bodies: vec![BodyState::Open(None); cs.bodies.len()],
            groups: Vec::new(),
            leftover: Vec::new(),
            failed: false,
            used: Vec::new(),
        };
        d.settle(cs);
        d
    }

    /// The anchor of body `b` when exactly one of its points is known and its own condition
    /// is still free (not the driven body, whose condition is its segment).
    fn source(&self, cs: &ConstraintSet, b: usize) -> Option<usize> {
        match self.bodies[b] {
            BodyState::Open(Some(a)) if !cs.bodies[b].driven => Some(a),
            _ => None,
        }
    }

    /// Bodies of `p` that can give a distance from their anchor to `p`: (body, anchor).
    fn sources(&self, cs: &ConstraintSet, p: usize) -> Vec<(usize, usize)> {
        (0..cs.bodies.len())
            .filter(|&b| cs.bodies[b].points.contains(&p))
            .filter_map(|b| self.source(cs, b).map(|a| (b, a)))
            .collect()
    }

    /// Completes every body with two points known (attachments to the pair that holds it) and
    /// records the anchor of every body with one, until nothing changes.
    fn settle(&mut self, cs: &ConstraintSet) {
        loop {
            let mut progress = false;
            for (b, body) in cs.bodies.iter().enumerate() {
                if self.bodies[b] == BodyState::Done {
                    continue;
                }
                let known: Vec<usize> = body
                    .points
                    .iter()
                    .copied()
                    .filter(|&p| self.known[p])
                    .collect();
                let (a, s) = match self.bodies[b] {
                    BodyState::Held(a, s) => (a, s),
                    _ if known.len() >= 2 => {
                        let (a, s) = (known[0], known[1]);
                        if !(cs.fixed[a] && cs.fixed[s]) {
                            // The driven segment (two rows) placed by others is no leftover a
                            // closure can take.
                            self.failed |= body.driven;
                            self.leftover.push(Equation::Distance { i: a, j: s });
                        }
                        (a, s)
                    }
                    _ => {
                        self.bodies[b] = BodyState::Open(known.first().copied());
                        continue;
                    }
                };
                // A known point beyond the pair (not fixed with it) was placed twice.
                let all_fixed = cs.fixed[a] && cs.fixed[s];
                if known
                    .iter()
                    .any(|&c| c != a && c != s && !(all_fixed && cs.fixed[c]))
                {
                    self.failed = true;
                }
                for &p in &body.points {
                    if !self.known[p] {
                        self.groups.push(Group::Attach {
                            p,
                            a,
                            b: s,
                            c: Vec2::zeros(),
                        });
                        self.known[p] = true;
                    }
                }
                self.bodies[b] = BodyState::Done;
                progress = true;
            }
            if !progress {
                return;
            }
        }
    }

    /// Adds groups until every point is known (true) or no group applies (false).
    fn run(&mut self, cs: &ConstraintSet) -> bool {
        loop {
            if self.failed {
                return false;
            }
            if self.known.iter().all(|&k| k) {
                return true;
            }
            if self.driven(cs)
                || self.guided(cs)
                || self.dyad(cs)
                || self.stretched(cs)
                || self.driven_dyad(cs)
            {
                self.settle(cs);
                continue;
            }
            return false;
        }
    }

    /// The driven segment (from -> to) and its body.
    fn segment(cs: &ConstraintSet) -> Option<(usize, usize, usize)> {
        let b = cs.bodies.iter().position(|b| b.driven)?;
        cs.equations.iter().find_map(|e| match *e {
            Equation::SegmentRotation { i, j } => Some((b, i, j)),
            _ => None,
        })
    }

    /// The driven segment with one end known.
    fn driven(&mut self, cs: &ConstraintSet) -> bool {
        let Some((b, i, j)) = Self::segment(cs) else {
            return false;
        };
        if self.known[i] == self.known[j] || self.bodies[b] == BodyState::Done {
            return false;
        }
        let (from, to) = if self.known[i] { (i, j) } else { (j, i) };
        self.groups.push(Group::Driven {
            from,
            to,
            d0: Vec2::zeros(),
        });
        self.known[to] = true;
        self.bodies[b] = BodyState::Held(from, to);
        true
    }

    /// One point at known distances from the anchors of two of its bodies.
    fn dyad(&mut self, cs: &ConstraintSet) -> bool {
        for p in 0..self.known.len() {
            if self.known[p] {
                continue;
            }
            if let [(b1, a1), (b2, a2), ..] = self.sources(cs, p)[..] {
                self.groups.push(Group::Dyad {
                    p,
                    a: a1,
                    b: a2,
                    side: 1.0,
                    ra2: 0.0,
                    rb2: 0.0,
                    inv_rmin2: 0.0,
                });
                self.known[p] = true;
                self.bodies[b1] = BodyState::Held(a1, p);
                self.bodies[b2] = BodyState::Held(a2, p);
                return true;
            }
        }
        false
    }

    /// The driven segment, no point of its body known, with each end at a known distance from
    /// the anchor of another body.
    fn driven_dyad(&mut self, cs: &ConstraintSet) -> bool {
        let Some((db, i, j)) = Self::segment(cs) else {
            return false;
        };
        if self.bodies[db] != BodyState::Open(None) {
            return false;
        }
        let (si, sj) = (self.sources(cs, i), self.sources(cs, j));
        let pick = si.iter().find_map(|&(bi, a)| {
            sj.iter()
                .find(|&&(bj, _)| bj != bi)
                .map(|&(bj, b)| (bi, a, bj, b))
        });
        let Some((bi, a, bj, b)) = pick else {
            return false;
        };
        self.groups.push(Group::DrivenDyad {
            i,
            j,
            a,
            b,
            side: 1.0,
            ra2: 0.0,
            rb2: 0.0,
            inv_rmin2: 0.0,
            d0: Vec2::zeros(),
        });
        self.known[i] = true;
        self.known[j] = true;
        self.bodies[bi] = BodyState::Held(a, i);
        self.bodies[bj] = BodyState::Held(b, j);
        self.bodies[db] = BodyState::Held(i, j);
        true
    }

    /// An actuator with one end b known and the other, p, at a known distance from the
    /// anchor a of one of its bodies.
    fn stretched(&mut self, cs: &ConstraintSet) -> bool {
        let Some(eq @ Equation::Length { i, j }) = cs
            .equations
            .iter()
            .copied()
            .find(|e| matches!(e, Equation::Length { .. }))
        else {
            return false;
        };
        if self.used.contains(&eq) || self.known[i] == self.known[j] {
            return false;
        }
        let (p, b) = if self.known[i] { (j, i) } else { (i, j) };
        let Some(&(body, a)) = self.sources(cs, p).first() else {
            return false;
        };
        self.groups.push(Group::Stretched {
            p,
            a,
            b,
            side: 1.0,
            ra2: 0.0,
            l0: 0.0,
            inv_rmin2: 0.0,
        });
        self.known[p] = true;
        self.bodies[body] = BodyState::Held(a, p);
        self.used.push(eq);
        true
    }

    /// A slide driven by its travel whose guide points are known: its point follows (the
    /// travel and the alignment both accounted for).
    fn guided(&mut self, cs: &ConstraintSet) -> bool {
        let Some(travel @ Equation::Travel { p, a, b }) = cs
            .equations
            .iter()
            .copied()
            .find(|e| matches!(e, Equation::Travel { .. }))
        else {
            return false;
        };
        if self.used.contains(&travel) || self.known[p] || !(self.known[a] && self.known[b]) {
            return false;
        }
        self.groups.push(Group::Guided {
            p,
            a,
            b,
            c0: 0.0,
            inv_n: 0.0,
        });
        self.known[p] = true;
        self.used.push(travel);
        self.used.push(Equation::Slide { p, a, b });
        true
    }

    /// The conditions no group accounts for: the leftovers, a relative driver's equation, the
    /// sliding pairs' alignments and an actuator's length or a travel not placed by a group.
    fn left(&self, cs: &ConstraintSet) -> Vec<Equation> {
        let mut left = self.leftover.clone();
        left.extend(
            cs.equations
                .iter()
                .filter(|e| {
                    matches!(
                        e,
                        Equation::RelativeAngle { .. }
                            | Equation::Slide { .. }
                            | Equation::SlideAngle { .. }
                            | Equation::Length { .. }
                            | Equation::Travel { .. }
                    ) && !self.used.contains(e)
                })
                .copied(),
        );
        left
    }
}

/// Side of p relative to the directed line a -> b (+1 left or on it, -1 right).
fn side_of(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    if cross(b - a, p - a) >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// Complex product c v.
#[inline(always)]
fn cmul<S: Real>(c: Vec2, v: V2<S>) -> V2<S> {
    let (cx, cy) = (S::splat(c.x), S::splat(c.y));
    V2::new(cx * v.x - cy * v.y, cx * v.y + cy * v.x)
}

/// Rotation by the angle whose (sin, cos) is `sc`.
#[inline(always)]
fn rot<S: Real>((s, c): (S, S), v: Vec2) -> V2<S> {
    let (vx, vy) = (S::splat(v.x), S::splat(v.y));
    V2::new(c * vx - s * vy, s * vx + c * vy)
}

/// The velocity of a dyad point p from those of its centres a and b:
/// (p - a).(v - v_a) = 0, (p - b).(v - v_b) = 0, with `inv_det` = 1 / ((p - a) x (p - b)).
#[inline(always)]
fn dyad_rate<S: Real>(m1: V2<S>, m2: V2<S>, inv_det: S, va: V2<S>, vb: V2<S>) -> V2<S> {
    let (r1, r2) = (m1.dot(va), m2.dot(vb));
    V2::new(
        (r1 * m2.y - r2 * m1.y) * inv_det,
        (m1.x * r2 - m2.x * r1) * inv_det,
    )
}

/// [`dyad_rate`] with (p - b).(v - v_b) = `rhs` (an actuator's length L for its rate per
/// unit extension).
#[inline(always)]
fn dyad_rate_with<S: Real>(
    m1: V2<S>,
    m2: V2<S>,
    inv_det: S,
    va: V2<S>,
    vb: V2<S>,
    rhs: S,
) -> V2<S> {
    let (r1, r2) = (m1.dot(va), m2.dot(vb) + rhs);
    V2::new(
        (r1 * m2.y - r2 * m1.y) * inv_det,
        (m1.x * r2 - m2.x * r1) * inv_det,
    )
}

/// Circle-circle intersection of (a, ra) and (b, rb) on `side` of a -> b: the point, the
/// squared margin h^2 / min(ra, rb)^2, the factors of its velocity (p - a, p - b and
/// 1 / ((p - a) x (p - b))) and whether the circles meet. With e = b - a, D = |e|^2,
/// A = ra^2 - rb^2 + D (= 2 t D) and K = 4 ra^2 D - A^2 (= 4 D^2 s^2):
/// p = a + (A e + side sqrt(K) J e) / (2 D), and (p - a) x (p - b) = side sqrt(K) / 2. The one
/// square root and the two divisions depend on D, A and K only, so they overlap.
#[allow(clippy::type_complexity)]
#[inline(always)]
fn circles<S: Real>(
    a: V2<S>,
    ra2: f64,
    b: V2<S>,
    rb2: f64,
    side: f64,
    inv_rmin2: f64,
) -> (V2<S>, S, V2<S>, V2<S>, S, S::Mask) {
    circles_with(a, ra2, b, S::splat(ra2 - rb2), side, inv_rmin2)
}

/// [`circles`] given `diff` = r_a^2 - r_b^2 (per lane: an actuator's radius varies with the
/// input).
#[allow(clippy::type_complexity)]
#[inline(always)]
fn circles_with<S: Real>(
    a: V2<S>,
    ra2: f64,
    b: V2<S>,
    diff: S,
    side: f64,
    inv_rmin2: f64,
) -> (V2<S>, S, V2<S>, V2<S>, S, S::Mask) {
    let e = b - a;
    let d = e.norm_squared();
    let big_a = diff + d;
    let k = S::splat(4.0 * ra2) * d - big_a * big_a;
    let meet = k.nonnegative_and_positive(d);
    let root = S::splat(side) * k.sqrt();
    let inv_2d = S::divide(0.5, d);
    let p = a + e.scale(big_a * inv_2d) + e.perp().scale(root * inv_2d);
    let (m1, m2) = (p - a, p - b);
    let inv_det = S::select(root.nonzero(), S::divide(2.0, root), S::splat(0.0));
    let margin2 = S::splat(0.5) * k * inv_2d * S::splat(inv_rmin2);
    (p, margin2, m1, m2, inv_det, meet)
}

impl DyadPlan {
    /// Decomposes the equations of `cs` (with initial pose `x0`) into closed-form plans: the
    /// one plan of a dyad decomposition, or one per choice of the virtual input that closes
    /// the rest (their dyads align at different inputs, so where one plan must hand over to the
    /// general solver another may not); none when the topology needs the general solver.
    pub fn alternatives(cs: &ConstraintSet, x0: &[f64]) -> Vec<DyadPlan> {
        let mut d = Decomposition::new(cs);
        let complete = d.run(cs);
        let mut plans = if complete {
            // Every condition must be accounted for (else the groups do not describe it).
            if !d.left(cs).is_empty() {
                return Vec::new();
            }
            vec![DyadPlan {
                groups: d.groups,
                input: cs.input,
                input_unit: 1.0,
                closure: None,
            }]
        } else if d.failed {
            Vec::new()
        } else {
            // A virtual input at each body with one known point (a rotation about it) that
            // closes the rest, with one condition left over.
            (0..cs.bodies.len())
                .filter_map(|b| {
                    let a = d.source(cs, b)?;
                    let p = cs.bodies[b].points.iter().copied().find(|&p| !d.known[p])?;
                    let mut t = d.clone();
                    t.groups.push(Group::Rotated {
                        p,
                        a,
                        d0: Vec2::zeros(),
                    });
                    t.known[p] = true;
                    t.bodies[b] = BodyState::Held(a, p);
                    t.settle(cs);
                    if !t.run(cs) {
                        return None;
                    }
                    match t.left(cs)[..] {
                        [left] if left.rows() == 1 => Some(DyadPlan {
                            groups: t.groups,
                            input: cs.input,
                            input_unit: 1.0,
                            closure: Some(Closure {
                                eq: left,
                                length2: 0.0,
                            }),
                        }),
                        _ => None,
                    }
                })
                .collect()
        };
        for plan in plans.iter_mut() {
            plan.set_initial_pose(x0);
        }
        plans
    }

    /// The dyads of the plan (in the plan's point indices), in solve order: each the joint
    /// solved from two known points at fixed distances, where the mechanism's position
    /// problem becomes singular when the dyad aligns.
    pub fn dyad_joints(&self) -> Vec<DyadJoint> {
        self.groups
            .iter()
            .filter_map(|g| match *g {
                Group::Dyad { p, a, b, .. } | Group::Stretched { p, a, b, .. } => {
                    Some(DyadJoint { p, a, q: p, b })
                }
                Group::DrivenDyad { i, j, a, b, .. } => Some(DyadJoint { p: i, a, q: j, b }),
                _ => None,
            })
            .collect()
    }

    /// Whether the plan needs a one-parameter loop closure.
    pub fn has_closure(&self) -> bool {
        self.closure.is_some()
    }

    /// Re-reads the link lengths, the driven segments, the attachment ratios and the assembly
    /// modes (dyad sides) from a new initial pose of the same topology.
    pub fn set_initial_pose(&mut self, x0: &[f64]) {
        let dist2 = |i: usize, j: usize| (point(x0, i) - point(x0, j)).norm_squared();
        let d0 = |from: usize, to: usize| point(x0, to) - point(x0, from);
        for g in self.groups.iter_mut() {
            match g {
                Group::Driven { from, to, d0: d } => *d = d0(*from, *to),
                Group::Rotated { p, a, d0: d } => *d = d0(*a, *p),
                Group::Dyad {
                    p,
                    a,
                    b,
                    ra2,
                    rb2,
                    inv_rmin2,
                    ..
                } => {
                    *ra2 = dist2(*p, *a);
                    *rb2 = dist2(*p, *b);
                    *inv_rmin2 = 1.0 / ra2.min(*rb2).max(1e-300);
                }
                Group::DrivenDyad {
                    i,
                    j,
                    a,
                    b,
                    ra2,
                    rb2,
                    inv_rmin2,
                    d0: d,
                    ..
                } => {
                    *d = d0(*i, *j);
                    *ra2 = dist2(*i, *a);
                    *rb2 = dist2(*j, *b);
                    *inv_rmin2 = 1.0 / ra2.min(*rb2).max(1e-300);
                }
                Group::Attach { p, a, b, c } => {
                    let (u0, e0) = (d0(*a, *p), d0(*a, *b));
                    let n = e0.norm_squared();
                    *c = Vec2::new(u0.dot(&e0) / n, cross(e0, u0) / n);
                }
                Group::Stretched {
                    p,
                    a,
                    b,
                    ra2,
                    l0,
                    inv_rmin2,
                    ..
                } => {
                    *ra2 = dist2(*p, *a);
                    let l2 = dist2(*p, *b);
                    *l0 = l2.sqrt();
                    *inv_rmin2 = 1.0 / ra2.min(l2).max(1e-300);
                }
                Group::Guided { p, a, b, c0, inv_n } => {
                    let (u0, e0) = (d0(*a, *p), d0(*a, *b));
                    let n = e0.norm_squared();
                    *c0 = u0.dot(&e0) / n;
                    *inv_n = 1.0 / n.sqrt();
                }
            }
        }
        self.input_unit = match self.input {
            InputKind::Angle => 1.0,
            InputKind::Length => crate::kinematics::mechanism::length_scale(x0),
        };
        if let Some(Closure {
            eq: Equation::Distance { i, j },
            length2,
        }) = self.closure.as_mut()
        {
            *length2 = dist2(*i, *j);
        }
        self.read_sides(x0);
    }

    /// Reads the dyad sides from an assembled pose x. The general solver calls for this after
    /// each of its steps: a dyad of a loop closure may pass through its aligned position (where
    /// the closed form hands over) while the mechanism moves on regularly; without a closure
    /// that is a limit position and the side does not change along a branch.
    pub fn read_sides(&mut self, x: &[f64]) {
        for g in self.groups.iter_mut() {
            match g {
                Group::Dyad { p, a, b, side, .. } | Group::Stretched { p, a, b, side, .. } => {
                    *side = side_of(point(x, *a), point(x, *b), point(x, *p));
                }
                Group::DrivenDyad {
                    i, j, a, b, side, ..
                } => {
                    // Virtual centre c = b - (x_j - x_i): the side of i from a -> c.
                    let c = point(x, *b) - (point(x, *j) - point(x, *i));
                    *side = side_of(point(x, *a), c, point(x, *i));
                }
                _ => {}
            }
        }
    }

    /// One pass through the groups at (phi, theta) given by their (sin, cos): positions, and
    /// the tangents d/dphi into `xp` when `PHI` and d/dtheta into `xt` when `THETA`. Returns
    /// the smallest squared dyad margin; a single input stops at a dyad that cannot close with
    /// its (negative) squared margin K / (4 D^2 min(r_a, r_b)^2) as the error, lanes go on
    /// with the margin -1 in the lanes that cannot.
    #[inline(always)]
    fn pass<S: Real, P: Points<S> + ?Sized, const PHI: bool, const THETA: bool>(
        &self,
        phi: (S, S),
        theta: (S, S),
        x: &mut P,
        xp: &mut P,
        xt: &mut P,
    ) -> Result<S, S> {
        let mut margin2 = S::splat(f64::INFINITY);
        for g in &self.groups {
            match *g {
                Group::Driven { from, to, d0 } => {
                    let rd = rot(phi, d0);
                    x.set(to, x.get(from) + rd);
                    if PHI {
                        xp.set(to, xp.get(from) + rd.perp());
                    }
                    if THETA {
                        xt.set(to, xt.get(from));
                    }
                }
                Group::Rotated { p, a, d0 } => {
                    let rd = rot(theta, d0);
                    x.set(p, x.get(a) + rd);
                    if PHI {
                        xp.set(p, xp.get(a));
                    }
                    if THETA {
                        xt.set(p, xt.get(a) + rd.perp());
                    }
                }
                Group::Attach { p, a, b, c } => {
                    x.set(p, x.get(a) + cmul(c, x.get(b) - x.get(a)));
                    if PHI {
                        xp.set(p, xp.get(a) + cmul(c, xp.get(b) - xp.get(a)));
                    }
                    if THETA {
                        xt.set(p, xt.get(a) + cmul(c, xt.get(b) - xt.get(a)));
                    }
                }
                Group::Dyad {
                    p,
                    a,
                    b,
                    side,
                    ra2,
                    rb2,
                    inv_rmin2,
                } => {
                    let (pp, m2, u1, u2, inv_det, meet) =
                        circles(x.get(a), ra2, x.get(b), rb2, side, inv_rmin2);
                    if S::stop(meet) {
                        return Err(m2);
                    }
                    x.set(p, pp);
                    if PHI {
                        xp.set(p, dyad_rate(u1, u2, inv_det, xp.get(a), xp.get(b)));
                    }
                    if THETA {
                        xt.set(p, dyad_rate(u1, u2, inv_det, xt.get(a), xt.get(b)));
                    }
                    margin2 = margin2.min(S::select(meet, m2, S::splat(-1.0)));
                }
                Group::DrivenDyad {
                    i,
                    j,
                    a,
                    b,
                    side,
                    ra2,
                    rb2,
                    inv_rmin2,
                    d0,
                } => {
                    let rd = rot(phi, d0);
                    let (pi, m2, u1, u2, inv_det, meet) =
                        circles(x.get(a), ra2, x.get(b) - rd, rb2, side, inv_rmin2);
                    if S::stop(meet) {
                        return Err(m2);
                    }
                    x.set(i, pi);
                    x.set(j, pi + rd);
                    if PHI {
                        let vc = xp.get(b) - rd.perp();
                        let vi = dyad_rate(u1, u2, inv_det, xp.get(a), vc);
                        xp.set(i, vi);
                        xp.set(j, vi + rd.perp());
                    }
                    if THETA {
                        let ti = dyad_rate(u1, u2, inv_det, xt.get(a), xt.get(b));
                        xt.set(i, ti);
                        xt.set(j, ti);
                    }
                    margin2 = margin2.min(S::select(meet, m2, S::splat(-1.0)));
                }
                Group::Stretched {
                    p,
                    a,
                    b,
                    side,
                    ra2,
                    l0,
                    inv_rmin2,
                } => {
                    // The input pair of a length is (s, 1).
                    let len = S::splat(l0) + phi.0;
                    let (pp, m2, u1, u2, inv_det, meet) = circles_with(
                        x.get(a),
                        ra2,
                        x.get(b),
                        S::splat(ra2) - len * len,
                        side,
                        inv_rmin2,
                    );
                    if S::stop(meet) {
                        return Err(m2);
                    }
                    x.set(p, pp);
                    if PHI {
                        // (p - b).(v - v_b) = L: the rate of |p - b|^2 / 2.
                        let vb = xp.get(b);
                        let v = dyad_rate_with(u1, u2, inv_det, xp.get(a), vb, len);
                        xp.set(p, v);
                    }
                    if THETA {
                        xt.set(p, dyad_rate(u1, u2, inv_det, xt.get(a), xt.get(b)));
                    }
                    margin2 = margin2.min(S::select(meet, m2, S::splat(-1.0)));
                }
                Group::Guided { p, a, b, c0, inv_n } => {
                    let (xa, e) = (x.get(a), x.get(b) - x.get(a));
                    let c = S::splat(c0) + phi.0 * S::splat(inv_n);
                    x.set(p, xa + e.scale(c));
                    if PHI {
                        let (va, ve) = (xp.get(a), xp.get(b) - xp.get(a));
                        xp.set(p, va + ve.scale(c) + e.scale(S::splat(inv_n)));
                    }
                    if THETA {
                        let (ta, te) = (xt.get(a), xt.get(b) - xt.get(a));
                        xt.set(p, ta + te.scale(c));
                    }
                }
            }
        }
        Ok(margin2)
    }

    /// [`DyadPlan::pass`] on one pose stored flat, `[x0, y0, x1, y1, ...]`.
    #[inline]
    fn pass_pose<const PHI: bool, const THETA: bool>(
        &self,
        phi: (f64, f64),
        theta: (f64, f64),
        x: &mut [f64],
        xp: &mut [f64],
        xt: &mut [f64],
    ) -> Result<f64, f64> {
        // Points as pairs: one bounds check per point.
        let (x, _) = x.as_chunks_mut::<2>();
        let (xp, _) = xp.as_chunks_mut::<2>();
        let (xt, _) = xt.as_chunks_mut::<2>();
        self.pass::<f64, _, PHI, THETA>(phi, theta, x, xp, xt)
    }

    /// Without a loop closure: positions and velocities at the input with (sin, cos) `sc`, as
    /// [`DyadPlan::solve`], returning the smallest squared dyad margin (None when a dyad
    /// cannot close).
    #[inline]
    pub fn pass_margin2(&self, sc: (f64, f64), x: &mut [f64], xdot: &mut [f64]) -> Option<f64> {
        debug_assert!(self.closure.is_none());
        self.pass_pose::<true, false>(sc, (0.0, 1.0), x, xdot, &mut [])
            .ok()
    }

    /// Without a loop closure: positions and velocities at `LANES` inputs at once, with
    /// (sin, cos) `sc`, on a block of poses whose fixed points are set; the same arithmetic as
    /// [`DyadPlan::pass_margin2`] lane by lane. Returns the squared margins, negative in a lane
    /// where a dyad cannot close (its values are then not to be used).
    pub fn pass_lanes(&self, sc: (F64s, F64s), x: &mut [V2<F64s>], xdot: &mut [V2<F64s>]) -> F64s {
        debug_assert!(self.closure.is_none());
        let unit = (F64s::splat(0.0), F64s::splat(1.0));
        self.pass::<F64s, _, true, false>(sc, unit, x, xdot, &mut [])
            .unwrap_or_else(|_| F64s::splat(-1.0))
    }

    /// Positions `x` and velocities per unit input `xdot` at the input phi whose (sin, cos) is
    /// `sc` (initial pose `x0`); None when a dyad
    /// cannot close or the loop closure does not converge (the design does not assemble there
    /// in this mode, or it is too near a limit position for the closed form).
    ///
    /// `x` and `xdot` must already hold the fixed points (their initial coordinates and zero
    /// velocity): only the moving points are written. With a closure, `theta` is the predicted
    /// virtual input, `length` the length scale and `xt` receives d x / d theta; without one
    /// both are ignored.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &self,
        x0: &[f64],
        sc: (f64, f64),
        theta: f64,
        length: f64,
        x: &mut [f64],
        xdot: &mut [f64],
        xt: &mut [f64],
    ) -> Option<DyadSolve> {
        let Some(closure) = self.closure else {
            let margin2 = self
                .pass_pose::<true, false>(sc, (0.0, 1.0), x, xdot, xt)
                .ok()?;
            return Some(DyadSolve {
                margin: margin2.sqrt(),
                theta: 0.0,
                theta_rate: 0.0,
            });
        };
        let mut theta = theta;
        let mut tsc = theta.sin_cos();
        let mut last = f64::INFINITY;
        let mut lever = 0.0;
        for it in 0..CLOSURE_ITERATIONS {
            let margin2 = self.pass_pose::<true, true>(sc, tsc, x, xdot, xt).ok()?;
            let (g, g_theta, g_phi, norms2) = closure.eval(x, x0, xt, xdot, sc);
            let step = g / g_theta;
            if !step.is_finite() || step.abs() >= 0.5 * last {
                return None;
            }
            if it == 0 {
                lever = max_abs(xt);
            }
            theta -= step;
            if step.abs() * lever <= CLOSURE_STEP * length {
                // Converged: the last step is applied to first order (the error left is of
                // its square) and the velocity comes from this pass's tangents (an error of
                // the order of the step itself).
                let rate = -g_phi / g_theta;
                if !rate.is_finite() {
                    return None;
                }
                for ((p, v), t) in x.iter_mut().zip(xdot.iter_mut()).zip(xt.iter()) {
                    *p -= step * t;
                    *v += rate * t;
                }
                let closure_margin = if norms2 > 0.0 {
                    g_theta.abs() / norms2.sqrt()
                } else {
                    0.0
                };
                return Some(DyadSolve {
                    margin: margin2.sqrt().min(closure_margin),
                    theta,
                    theta_rate: rate,
                });
            }
            tsc = sin_cos_step(tsc, theta, -step);
            last = step.abs();
        }
        None
    }

    /// Without a loop closure: the limit position of the branch ahead of an assembled input
    /// `phi`, within the signed input distance `reach`, where a dyad's circles become tangent.
    /// The squared margin F(phi) of the first dyad to fail (K / (4 D^2 r_min^2), positive
    /// where every dyad closes, negative beyond) is smooth with a simple root at a limit, so
    /// regula falsi (the Illinois variant) brackets it to rounding in a few passes. Leaves the
    /// pose at the root's assembled side in `x` (positions only) and returns its input; None
    /// when the plan still closes at `phi + reach` (no limit within reach) or not at `phi`, or
    /// where the root is not simple (circles that touch and part again: no limit).
    pub fn dyad_limit(&self, phi: f64, reach: f64, x: &mut [f64]) -> Option<f64> {
        debug_assert!(self.closure.is_none());
        let (tol, probe) = (
            LIMIT_INPUT_TOLERANCE * self.input_unit,
            LIMIT_PROBE * self.input_unit,
        );
        let mut f = |p: f64| match self.pass_pose::<false, false>(
            self.input.pair(p),
            (0.0, 1.0),
            x,
            &mut [],
            &mut [],
        ) {
            Ok(m2) | Err(m2) => m2,
        };
        let f0 = f(phi);
        let mut bracket = Bracket::new((phi, f0), (phi + reach, f(phi + reach)));
        if !(f0 > 0.0 && bracket.fb <= 0.0) {
            return None;
        }
        for _ in 0..LIMIT_ITERATIONS {
            if (bracket.b - bracket.a).abs() <= tol || bracket.fa <= LIMIT_MARGIN2 {
                break;
            }
            let c = bracket.next();
            let fc = f(c);
            bracket.narrow(c, fc, fc > 0.0);
        }
        let a = bracket.a;
        // A limit is a simple root: beyond it F falls with the slope it had on the way
        // (F(phi) / |phi_f - phi| over the bracket). Where the circles only touch and part
        // again (a change point, where a parallelogram goes flat) F has a double root, is
        // positive on both sides and the branch goes on: the general solver takes it through.
        let delta = probe * reach.signum();
        let slope = f0 / (a - phi).abs().max(probe);
        let beyond = f(a + delta);
        if beyond.is_nan() || beyond >= -LIMIT_SLOPE_SHARE * slope * probe {
            return None;
        }
        // The assembled end, evaluated last so that `x` holds its pose.
        (f(a) >= 0.0).then_some(a)
    }

    /// With a loop closure: the limit position (fold) of the branch through the assembled pose
    /// at (`phi`, `theta`) ahead within the signed input distance `reach`. Along the branch
    /// theta is a regular parameter where phi is not: phi(theta) solves g(theta, phi) = 0 (by
    /// Newton in phi, g_phi != 0 at a regular fold), and the fold is the root of
    /// r(theta) = d phi / d theta = -g_theta / g_phi, simple there (phi ~ phi_f - k (theta -
    /// theta_f)^2). From r at the start the fold is expected at theta_f - theta = 2 (phi_f -
    /// phi) / r; r is bracketed from there and its root found by regula falsi (Illinois).
    /// Leaves the fold pose in `x` (`xp`, `xt` receive d x / d phi and d x / d theta at fixed
    /// theta and phi, their fixed points zero) and returns its input phi_f; None when no fold
    /// is found within reach or a dyad of the plan comes near its own limit on the way (the
    /// branch may then go on with another plan: the general solver decides).
    #[allow(clippy::too_many_arguments)]
    pub fn closure_fold(
        &self,
        x0: &[f64],
        phi: f64,
        theta: f64,
        reach: f64,
        length: f64,
        x: &mut [f64],
        xp: &mut [f64],
        xt: &mut [f64],
    ) -> Option<f64> {
        let closure = self.closure?;
        let tol = CLOSURE_STEP * length;
        // phi(theta) by Newton from `guess`, with r = d phi / d theta and |x_theta| there.
        let mut branch = |t: f64, guess: f64| -> Option<(f64, f64, f64)> {
            let tsc = t.sin_cos();
            let mut p = guess;
            let mut last = f64::INFINITY;
            for _ in 0..CLOSURE_ITERATIONS {
                let sc = self.input.pair(p);
                let margin2 = self.pass_pose::<true, true>(sc, tsc, x, xp, xt).ok()?;
                if margin2 < LIMIT_DYAD_MARGIN2 {
                    return None;
                }
                let (g, gt, gp, _) = closure.eval(x, x0, xt, xp, sc);
                let step = g / gp;
                if !step.is_finite() || step.abs() >= 0.5 * last {
                    return None;
                }
                p -= step;
                if step.abs() * max_abs(xp) <= tol {
                    for (q, v) in x.iter_mut().zip(xp.iter()) {
                        *q -= step * v;
                    }
                    let r = -gt / gp;
                    return r.is_finite().then_some((p, r, max_abs(xt)));
                }
                last = step.abs();
            }
            None
        };
        let (p0, r0, _) = branch(theta, phi)?;
        if r0 == 0.0 {
            return None;
        }
        let dir = reach.signum();
        let ahead = |p: f64| (p - p0) * dir;
        // Theta moves towards the fold as phi moves in `dir`.
        let sign = dir * r0.signum();
        let mut span = (2.0 * reach.abs() / r0.abs()).min(FRAC_PI_2);
        // The far end of a bracket of the root of r from (theta, r0): r of the other sign.
        let mut far = None;
        for _ in 0..LIMIT_ITERATIONS {
            let t = theta + sign * span;
            match branch(t, p0 + 0.5 * r0 * sign * span) {
                Some((_, r, _)) if r * r0 <= 0.0 => {
                    far = Some((t, r));
                    break;
                }
                // Not yet past the fold: beyond reach means no fold within it.
                Some((p, _, _)) if ahead(p) > reach.abs() => return None,
                Some(_) => span *= 2.0,
                None => span *= 0.5,
            }
            if span > FRAC_PI_2 || span * r0.abs() < LIMIT_INPUT_TOLERANCE * self.input_unit {
                return None;
            }
        }
        let mut bracket = Bracket::new((theta, r0), far?);
        let mut best = None;
        for _ in 0..LIMIT_ITERATIONS {
            let t = bracket.next();
            let (p, r, lever) = branch(t, best.unwrap_or(p0))?;
            best = Some(p);
            if (bracket.b - bracket.a).abs() * lever <= LIMIT_POSITION_TOLERANCE * length {
                break;
            }
            bracket.narrow(t, r, r * r0 > 0.0);
        }
        let p = best?;
        (ahead(p) > 0.0 && ahead(p) <= reach.abs()).then_some(p)
    }

    /// The virtual input theta and its rate at a pose found by the general solver (None
    /// without a closure), theta within pi of `near`.
    pub fn parameter(&self, x: &[f64], xdot: &[f64], near: f64) -> Option<(f64, f64)> {
        self.closure.as_ref()?;
        self.groups.iter().find_map(|g| match *g {
            Group::Rotated { p, a, d0 } => {
                let u = point(x, p) - point(x, a);
                let du = point(xdot, p) - point(xdot, a);
                let angle = cross(d0, u).atan2(d0.dot(&u));
                let tau = std::f64::consts::TAU;
                let theta = near + (angle - near + std::f64::consts::PI).rem_euclid(tau)
                    - std::f64::consts::PI;
                Some((theta, cross(u, du) / u.norm_squared()))
            }
            _ => None,
        })
    }
}

/// A bracket [a, b] of a simple root of a scalar function, with its values there, narrowed by
/// regula falsi (the Illinois variant: the end kept twice in a row has its value halved, so
/// that the bracket closes from both sides, superlinearly).
#[derive(Debug, Clone, Copy)]
struct Bracket {
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
    /// The end replaced last: +1 for a, -1 for b.
    last: i8,
}

impl Bracket {
    fn new((a, fa): (f64, f64), (b, fb): (f64, f64)) -> Bracket {
        Bracket {
            a,
            fa,
            b,
            fb,
            last: 0,
        }
    }

    /// The next point: the secant's root, or the midpoint where that is not inside.
    fn next(&self) -> f64 {
        let c = self.b - self.fb * (self.b - self.a) / (self.fb - self.fa);
        if (c - self.a).is_finite() && (c - self.a) * (self.b - c) > 0.0 {
            c
        } else {
            0.5 * (self.a + self.b)
        }
    }

    /// Replaces the end on c's side (`a_side`: the side of a) by (c, fc).
    fn narrow(&mut self, c: f64, fc: f64, a_side: bool) {
        if a_side {
            (self.a, self.fa) = (c, fc);
            if self.last == 1 {
                self.fb *= 0.5;
            }
            self.last = 1;
        } else {
            (self.b, self.fb) = (c, fc);
            if self.last == -1 {
                self.fa *= 0.5;
            }
            self.last = -1;
        }
    }
}

impl Closure {
    /// The leftover equation g at pose x: (g, grad g . xt, g_phi + grad g . xp, |grad g|^2 |xt|^2)
    /// over the equation's points (the closure's margin is |grad g . xt| / (|grad g| |xt|)).
    #[inline]
    fn eval(
        &self,
        x: &[f64],
        x0: &[f64],
        xt: &[f64],
        xp: &[f64],
        sc: (f64, f64),
    ) -> (f64, f64, f64, f64) {
        if let Equation::Distance { i, j } = self.eq {
            // g = |x_j - x_i|^2 - |x0_j - x0_i|^2, grad g = 2 (x_j - x_i) (-1, +1).
            let d = point(x, j) - point(x, i);
            let (ti, tj) = (point(xt, i), point(xt, j));
            let gt = 2.0 * d.dot(&(tj - ti));
            let gp = 2.0 * d.dot(&(point(xp, j) - point(xp, i)));
            let norms2 = 8.0 * d.norm_squared() * (ti.norm_squared() + tj.norm_squared());
            return (d.norm_squared() - self.length2, gt, gp, norms2);
        }
        let l = self.eq.local(x, x0, sc, false);
        let (mut gt, mut gp, mut gg, mut tt) = (0.0, l.gphi[0], 0.0, 0.0);
        for k in 0..l.npts {
            let p = l.pts[k];
            let gk = Vec2::from(l.gx[0][k]);
            let (t, v) = (point(xt, p), point(xp, p));
            gt += gk.dot(&t);
            gp += gk.dot(&v);
            gg += gk.norm_squared();
            tt += t.norm_squared();
        }
        (l.val[0], gt, gp, gg * tt)
    }
}

#[cfg(test)]
mod tests {
    use super::Bracket;

    /// Narrows `b` on f until it is `tol` wide; the number of evaluations it took.
    fn solve(mut b: Bracket, f: impl Fn(f64) -> f64, tol: f64) -> (Bracket, usize) {
        let mut n = 0;
        while (b.b - b.a).abs() > tol && b.fa != 0.0 && n < 200 {
            let c = b.next();
            let fc = f(c);
            n += 1;
            if fc == 0.0 {
                return (Bracket::new((c, fc), (c, fc)), n);
            }
            b.narrow(c, fc, fc.signum() == b.fa.signum());
        }
        (b, n)
    }

    #[test]
    fn a_secant_step_lands_on_the_root_of_a_line() {
        // f(x) = 2 (x - 1) on [0, 3]: the secant through (0, -2) and (3, 4) meets 0 at 1.
        let b = Bracket::new((0.0, -2.0), (3.0, 4.0));
        assert_eq!(b.next(), 1.0);
        // Where the secant's root is not finite (equal values at the ends) or falls outside
        // (here at 0, left of [1, 2]), the midpoint.
        let flat = Bracket::new((0.0, 1.0), (3.0, 1.0));
        assert_eq!(flat.next(), 1.5);
        let outside = Bracket::new((1.0, 1.0), (2.0, 2.0));
        assert_eq!(outside.next(), 1.5);
    }

    #[test]
    fn illinois_closes_a_convex_bracket_from_both_sides_superlinearly() {
        // x^2 - 2 on [0, 2]: plain regula falsi keeps the end at 2 for ever and closes on
        // sqrt 2 from one side only (the bracket stays about 0.6 wide); halving the value of
        // the end kept twice moves it, and the bracket shrinks to 1e-12 in a few steps.
        let f = |x: f64| x * x - 2.0;
        let (b, n) = solve(Bracket::new((0.0, f(0.0)), (2.0, f(2.0))), f, 1e-12);
        assert!((b.b - b.a).abs() <= 1e-12, "[{}, {}] after {n}", b.a, b.b);
        assert!((b.a - 2f64.sqrt()).abs() <= 1e-12 && (b.b - 2f64.sqrt()).abs() <= 1e-12);
        assert!(n <= 12, "{n} evaluations");
        // The end kept twice has its value halved: narrowing a twice halves fb once.
        let mut h = Bracket::new((0.0, -2.0), (2.0, 2.0));
        h.narrow(0.5, -1.75, true);
        assert_eq!(h.fb, 2.0);
        h.narrow(1.0, -1.0, true);
        assert_eq!(h.fb, 1.0);
        h.narrow(1.5, 0.25, false);
        assert_eq!((h.fa, h.fb, h.b), (-1.0, 0.25, 1.5));
    }
}
