//! Constraint equations Phi(x, x0, phi) = 0 generated from the topology, with analytic
//! Jacobians with respect to the moving coordinates q, the input phi and the initial
//! coordinates x0 (the design variables of synthesis).
//!
//! Notation: `x_i` is the current position of point i, `x0_i` its initial position, `d = x_j - x_i`.
//! Each body with base pair (b0, b1) (see [`Mechanism::base_pair`]) and further points p gives
//! - distance (paper, Eq. 3-4 and 21): |x_b1 - x_b0|^2 - |x0_b1 - x0_b0|^2 = 0;
//! - for every further point p, with u = x_p - x_b0, e = x_b1 - x_b0 and the same with
//!   initial coordinates, the complex-product rigidity u * e0 - u0 * e = 0 (two equations:
//!   u / e = u0 / e0 as complex numbers, so p keeps its place in the body, with no mirror
//!   image). The equations are linear in x_p with the invertible block M(e0), so the Jacobian
//!   stays regular for any placement of p: on the line b0-b1 (a straight-line linkage's
//!   tracer), near it, or at a joint. (The paper's two distances from p to b0 and b1 lose
//!   rank when the three points are collinear.)
//!
//! Each sliding pair (point p on the line through the guide points a and b) adds
//! - alignment: (x_p - x_a) x (x_b - x_a) = 0, bilinear like the distance (and of degree 2
//!   in length), with no dependence on x0 or phi: the pin keeps to the line and turns freely;
//! - for a prismatic pair also the slider's fixed angle to the guide: the relative angle
//!   equation below with phi = 0, between the slider's base direction and b - a.
//!
//! The driver adds
//! - segment (paper, Eq. 6-7, times the segment's initial length s0 = |x0_to - x0_from|):
//!   s0 (x_to - x_from - R(phi) (x0_to - x0_from)) = 0 (replacing the segment's own distance
//!   equation);
//! - relative rotation of body b against body r with base directions e_b, e_r: writing
//!   u = e_b * conj(e_r) = (e_b . e_r, e_r x e_b) and u0 likewise,
//!   (R(phi) u0) x u / |u0| = 0, one equation.
//!
//! - a linear actuator between points i and j (on different bodies), the input s the change
//!   of their distance from L0 = |x0_j - x0_i|: |x_j - x_i|^2 - (L0 + s)^2 = 0;
//! - the travel s of a sliding point p along its guide (a, b) from its initial place, with
//!   e = x_b - x_a (|e| = |e0| on the guide's rigid body):
//!   |e0| ((x_p - x_a) . e / |e0|^2 - (x0_p - x0_a) . e0 / |e0|^2) - s = 0, scaled by |e0|:
//!   (x_p - x_a) . e - (x0_p - x0_a) . e0 - |e0| s = 0, bilinear like the alignment.
//!
//! The input enters an equation through a pair: (sin phi, cos phi) of an angle input, (s, 1)
//! of a length input ([`InputKind::pair`]).
//!
//! Every equation is homogeneous of degree 2 in length (the paper's driver, of degree 1, is
//! scaled by s0): the rows of Phi_q share one scale, so pivoting and every tolerance (relative
//! to L or L^2) behave alike whether a mechanism is written in metres or micrometres, and
//! 1/2 |Phi|^2 of a design that does not assemble scales as L^4 whatever the unit.
//!
//! Equations between fixed points only are identities and are left out.

use crate::kinematics::mechanism::{Driver, Mechanism};
use crate::numeric::lanes::{F64s, Real, LANES, V2};
use crate::numeric::planar::{cross, perp, point, rotate, Vec2};

/// What the input of a mechanism measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InputKind {
    /// An angle, radians (inside the library; degrees in files and reports).
    #[default]
    Angle,
    /// A length, in the mechanism's length unit: an actuator's extension or a slider's travel.
    Length,
}

impl InputKind {
    /// The pair through which the input u enters the equations: (sin u, cos u) for an angle,
    /// (u, 1) for a length.
    #[inline(always)]
    pub fn pair(self, u: f64) -> (f64, f64) {
        match self {
            InputKind::Angle => u.sin_cos(),
            InputKind::Length => (u, 1.0),
        }
    }

    /// Whether the input is a length.
    pub fn is_length(self) -> bool {
        self == InputKind::Length
    }
}

/// One constraint equation (one or two rows).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Equation {
    /// |x_j - x_i|^2 - |x0_j - x0_i|^2 = 0.
    Distance {
        /// First point.
        i: usize,
        /// Second point.
        j: usize,
    },
    /// (x_p - x_a) * (x0_b - x0_a) - (x0_p - x0_a) * (x_b - x_a) = 0 (complex products).
    Attach {
        /// Base point of the body.
        a: usize,
        /// Second base point.
        b: usize,
        /// The attached point.
        p: usize,
    },
    /// s0 (x_j - x_i - R(phi) (x0_j - x0_i)) = 0 with s0 = |x0_j - x0_i|.
    SegmentRotation {
        /// The segment's first point.
        i: usize,
        /// Its second point.
        j: usize,
    },
    /// (x_p - x_a) x (x_b - x_a) = 0: point p on the line through a and b.
    Slide {
        /// The sliding point.
        p: usize,
        /// The guide's first point.
        a: usize,
        /// Its second point.
        b: usize,
    },
    /// u0 x u / |u0| = 0 with u = e_b * conj(e_r): [`Equation::RelativeAngle`] at phi = 0,
    /// the slider of a prismatic pair (base pair b0, b1) keeping its angle to the guide
    /// (r0, r1 = the guide points a, b).
    SlideAngle {
        /// Base pair of the slider.
        b0: usize,
        /// Its second point.
        b1: usize,
        /// The guide's first point.
        r0: usize,
        /// Its second point.
        r1: usize,
    },
    /// (R(phi) u0) x u / |u0| = 0 with u = e_b * conj(e_r).
    RelativeAngle {
        /// Base pair of the driven body.
        b0: usize,
        /// Its second point.
        b1: usize,
        /// Base pair of the body it turns against.
        r0: usize,
        /// Its second point.
        r1: usize,
    },
    /// |x_j - x_i|^2 - (|x0_j - x0_i| + s)^2 = 0: a linear actuator's length, s the input.
    Length {
        /// One end of the actuator.
        i: usize,
        /// The other end.
        j: usize,
    },
    /// (x_p - x_a) . (x_b - x_a) - (x0_p - x0_a) . (x0_b - x0_a) - |x0_b - x0_a| s = 0: the
    /// travel s of a sliding point along its guide, the input.
    Travel {
        /// The sliding point.
        p: usize,
        /// The guide's first point.
        a: usize,
        /// Its second point.
        b: usize,
    },
}

impl Equation {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        match self {
            Equation::Distance { .. }
            | Equation::RelativeAngle { .. }
            | Equation::SlideAngle { .. }
            | Equation::Slide { .. }
            | Equation::Length { .. }
            | Equation::Travel { .. } => 1,
            Equation::Attach { .. } | Equation::SegmentRotation { .. } => 2,
        }
    }

    /// Value and local derivatives at (x, x0, phi), given sc = (sin phi, cos phi); the derivatives with respect to x0 only
    /// when `with_x0` (the position solver does not need them).
    #[inline]
    pub fn local(&self, x: &[f64], x0: &[f64], sc: (f64, f64), with_x0: bool) -> Local {
        self.evaluate::<true>(x, x0, sc, with_x0)
    }

    /// The value of each row at (x, x0, phi), given sc = (sin phi, cos phi): the `val` of
    /// [`Equation::local`], bit for bit, without the derivatives.
    #[inline(always)]
    pub fn value(&self, x: &[f64], x0: &[f64], sc: (f64, f64)) -> ([f64; 2], usize) {
        let l = self.evaluate::<false>(x, x0, sc, false);
        (l.val, l.rows)
    }

    /// Values and, with `DERIVATIVES`, the local derivatives (those in x0 only when
    /// `with_x0`): one text for both, so the values agree bit for bit.
    #[inline(always)]
    fn evaluate<const DERIVATIVES: bool>(
        &self,
        x: &[f64],
        x0: &[f64],
        sc: (f64, f64),
        with_x0: bool,
    ) -> Local {
        let mut l = Local::default();
        let with_x0 = DERIVATIVES && with_x0;
        match *self {
            Equation::Distance { i, j } => {
                let d = point(x, j) - point(x, i);
                let d0 = point(x0, j) - point(x0, i);
                l.rows = 1;
                l.val[0] = d.norm_squared() - d0.norm_squared();
                l.set_points(&[i, j]);
                if DERIVATIVES {
                    l.gx[0][0] = (-2.0 * d).into();
                    l.gx[0][1] = (2.0 * d).into();
                }
                if with_x0 {
                    l.g0[0][0] = (2.0 * d0).into();
                    l.g0[0][1] = (-2.0 * d0).into();
                }
            }
            Equation::Attach { a, b, p } => {
                let u = point(x, p) - point(x, a);
                let e = point(x, b) - point(x, a);
                let u0 = point(x0, p) - point(x0, a);
                let e0 = point(x0, b) - point(x0, a);
                let f = cmul(u, e0) - cmul(u0, e);
                l.rows = 2;
                l.val = [f.x, f.y];
                l.set_points(&[a, b, p]);
                // d(M(w) v)/dv = M(w); M(w) = [[wx, -wy], [wy, wx]].
                let m = |w: Vec2| [[w.x, -w.y], [w.y, w.x]];
                let (me0, mu0, mu, me) = (m(e0), m(u0), m(u), m(e));
                for r in 0..2 * usize::from(DERIVATIVES) {
                    for c in 0..2 {
                        // f = M(e0) u - M(u0) e with u = x_p - x_a, e = x_b - x_a.
                        l.gx[r][2][c] = me0[r][c];
                        l.gx[r][1][c] = -mu0[r][c];
                        l.gx[r][0][c] = -me0[r][c] + mu0[r][c];
                        // f = M(u) e0 - M(e) u0 with e0 = x0_b - x0_a, u0 = x0_p - x0_a.
                        if with_x0 {
                            l.g0[r][1][c] = mu[r][c];
                            l.g0[r][2][c] = -me[r][c];
                            l.g0[r][0][c] = -mu[r][c] + me[r][c];
                        }
                    }
                }
            }
            Equation::Slide { p, a, b } => {
                let u = point(x, p) - point(x, a);
                let e = point(x, b) - point(x, a);
                l.rows = 1;
                l.val[0] = cross(u, e);
                l.set_points(&[p, a, b]);
                if DERIVATIVES {
                    // d(u x e)/du = (e_y, -e_x), d(u x e)/de = (-u_y, u_x).
                    let gu = Vec2::new(e.y, -e.x);
                    let ge = Vec2::new(-u.y, u.x);
                    l.gx[0][0] = gu.into();
                    l.gx[0][1] = (-gu - ge).into();
                    l.gx[0][2] = ge.into();
                }
            }
            Equation::Length { i, j } => {
                let d = point(x, j) - point(x, i);
                let d0 = point(x0, j) - point(x0, i);
                let l0 = d0.norm();
                let len = l0 + sc.0;
                l.rows = 1;
                l.val[0] = d.norm_squared() - len * len;
                l.set_points(&[i, j]);
                if DERIVATIVES {
                    l.gx[0][0] = (-2.0 * d).into();
                    l.gx[0][1] = (2.0 * d).into();
                    l.gphi[0] = -2.0 * len;
                }
                if with_x0 {
                    // d L0 / d x0_j = d0 / L0.
                    let g = -2.0 * len / l0 * d0;
                    l.g0[0][0] = (-g).into();
                    l.g0[0][1] = g.into();
                }
            }
            Equation::Travel { p, a, b } => {
                let u = point(x, p) - point(x, a);
                let e = point(x, b) - point(x, a);
                let u0 = point(x0, p) - point(x0, a);
                let e0 = point(x0, b) - point(x0, a);
                let n0 = e0.norm();
                l.rows = 1;
                l.val[0] = u.dot(&e) - u0.dot(&e0) - n0 * sc.0;
                l.set_points(&[p, a, b]);
                if DERIVATIVES {
                    l.gx[0][0] = e.into();
                    l.gx[0][1] = (-e - u).into();
                    l.gx[0][2] = u.into();
                    l.gphi[0] = -n0;
                }
                if with_x0 {
                    // d/du0 = -e0, d/de0 = -u0 - s e0 / |e0| (d|e0| / de0 = e0 / |e0|).
                    let ge0 = -u0 - sc.0 / n0 * e0;
                    l.g0[0][0] = (-e0).into();
                    l.g0[0][1] = (e0 - ge0).into();
                    l.g0[0][2] = ge0.into();
                }
            }
            Equation::SegmentRotation { i, j } => {
                let d = point(x, j) - point(x, i);
                let d0 = point(x0, j) - point(x0, i);
                let (s, c) = sc;
                let rd0 = Vec2::new(c * d0.x - s * d0.y, s * d0.x + c * d0.y);
                let s0 = d0.norm();
                let v = d - rd0;
                l.rows = 2;
                l.val = [s0 * v.x, s0 * v.y];
                l.set_points(&[i, j]);
                if !DERIVATIVES {
                    return l;
                }
                let rm = [[c, -s], [s, c]];
                // d(s0 v)/dx0_j = v (d0 / s0)^T - s0 R, and the opposite for x0_i.
                let (vv, u0) = ([v.x, v.y], [d0.x / s0, d0.y / s0]);
                for r in 0..2 {
                    for k in 0..2 {
                        let id = if r == k { s0 } else { 0.0 };
                        l.gx[r][0][k] = -id;
                        l.gx[r][1][k] = id;
                        if with_x0 {
                            let g = s0 * rm[r][k] - vv[r] * u0[k];
                            l.g0[r][0][k] = g;
                            l.g0[r][1][k] = -g;
                        }
                    }
                }
                let jr = perp(rd0) * s0;
                l.gphi = [-jr.x, -jr.y];
            }
            Equation::RelativeAngle { b0, b1, r0, r1 }
            | Equation::SlideAngle { b0, b1, r0, r1 } => {
                // A prismatic slider's angle is the relative angle at phi = 0 (no phi term).
                let slide = matches!(self, Equation::SlideAngle { .. });
                let eb = point(x, b1) - point(x, b0);
                let er = point(x, r1) - point(x, r0);
                let eb0 = point(x0, b1) - point(x0, b0);
                let er0 = point(x0, r1) - point(x0, r0);
                let u = Vec2::new(eb.dot(&er), cross(er, eb));
                let u0 = Vec2::new(eb0.dot(&er0), cross(er0, eb0));
                let n0 = u0.norm();
                let (s, c) = if slide { (0.0, 1.0) } else { sc };
                let w = Vec2::new(c * u0.x - s * u0.y, s * u0.x + c * u0.y) / n0;
                let g = cross(w, u);
                l.rows = 1;
                l.val[0] = g;
                l.set_points(&[b0, b1, r0, r1]);
                if !DERIVATIVES {
                    return l;
                }
                // g = w x u = w . (-J u): dg/du = (w_y, -w_x) ... written as alpha, beta.
                let (al, be) = (-w.y, w.x); // dg/du_x, dg/du_y
                let gb = al * er + be * perp(er); // dg/de_b
                let gr = al * eb - be * perp(eb); // dg/de_r
                l.gx[0][0] = (-gb).into();
                l.gx[0][1] = gb.into();
                l.gx[0][2] = (-gr).into();
                l.gx[0][3] = gr.into();
                if with_x0 {
                    // dg/du0 = -R^T J u / |u0| - g u0 / |u0|^2.
                    let gu0 = -{
                        let pu = perp(u);
                        Vec2::new(c * pu.x + s * pu.y, -s * pu.x + c * pu.y)
                    } / n0
                        - g * u0 / (n0 * n0);
                    let gb0 = gu0.x * er0 + gu0.y * perp(er0);
                    let gr0 = gu0.x * eb0 - gu0.y * perp(eb0);
                    l.g0[0][0] = (-gb0).into();
                    l.g0[0][1] = gb0.into();
                    l.g0[0][2] = (-gr0).into();
                    l.g0[0][3] = gr0.into();
                }
                l.gphi[0] = if slide { 0.0 } else { cross(perp(w), u) };
            }
        }
        l
    }
}

/// The values of equation `e` at `LANES` poses at once (points read by `p`), with the initial
/// pose `x0` and the inputs' (sin, cos): the operations of [`Equation::value`] lane by lane, so
/// every lane holds the bits that one pose's `value` gives (tested).
#[inline(always)]
fn lane_values(
    e: &Equation,
    p: impl Fn(usize) -> V2<F64s>,
    x0: &[f64],
    (s, c): (F64s, F64s),
) -> ([F64s; 2], usize) {
    let splat = |v: f64| F64s::splat(v);
    let zero = splat(0.0);
    match *e {
        Equation::Distance { i, j } => {
            let d = p(j) - p(i);
            let d0 = point(x0, j) - point(x0, i);
            ([d.norm_squared() - splat(d0.norm_squared()), zero], 1)
        }
        Equation::Attach { a, b, p: q } => {
            let u = p(q) - p(a);
            let e = p(b) - p(a);
            let u0 = point(x0, q) - point(x0, a);
            let e0 = point(x0, b) - point(x0, a);
            let (e0x, e0y, u0x, u0y) = (splat(e0.x), splat(e0.y), splat(u0.x), splat(u0.y));
            // cmul(u, e0) - cmul(u0, e).
            let fx = (u.x * e0x - u.y * e0y) - (u0x * e.x - u0y * e.y);
            let fy = (u.x * e0y + u.y * e0x) - (u0x * e.y + u0y * e.x);
            ([fx, fy], 2)
        }
        Equation::Slide { p: q, a, b } => {
            let u = p(q) - p(a);
            let e = p(b) - p(a);
            ([u.x * e.y - u.y * e.x, zero], 1)
        }
        Equation::Length { i, j } => {
            let d = p(j) - p(i);
            let len = splat((point(x0, j) - point(x0, i)).norm()) + s;
            ([d.norm_squared() - len * len, zero], 1)
        }
        Equation::Travel { p: q, a, b } => {
            let u = p(q) - p(a);
            let e = p(b) - p(a);
            let u0 = point(x0, q) - point(x0, a);
            let e0 = point(x0, b) - point(x0, a);
            (
                [u.dot(e) - splat(u0.dot(&e0)) - splat(e0.norm()) * s, zero],
                1,
            )
        }
        Equation::SegmentRotation { i, j } => {
            let d = p(j) - p(i);
            let d0 = point(x0, j) - point(x0, i);
            let rd0x = c * splat(d0.x) - s * splat(d0.y);
            let rd0y = s * splat(d0.x) + c * splat(d0.y);
            let s0 = splat(d0.norm());
            ([s0 * (d.x - rd0x), s0 * (d.y - rd0y)], 2)
        }
        Equation::RelativeAngle { b0, b1, r0, r1 } | Equation::SlideAngle { b0, b1, r0, r1 } => {
            let (s, c) = match e {
                Equation::SlideAngle { .. } => (F64s::splat(0.0), F64s::splat(1.0)),
                _ => (s, c),
            };
            let eb = p(b1) - p(b0);
            let er = p(r1) - p(r0);
            let eb0 = point(x0, b1) - point(x0, b0);
            let er0 = point(x0, r1) - point(x0, r0);
            let ux = eb.dot(er);
            let uy = er.x * eb.y - er.y * eb.x;
            let u0 = Vec2::new(eb0.dot(&er0), cross(er0, eb0));
            let n0 = u0.norm();
            let wx = (c * splat(u0.x) - s * splat(u0.y)).map(|v| v / n0);
            let wy = (s * splat(u0.x) + c * splat(u0.y)).map(|v| v / n0);
            ([wx * uy - wy * ux, zero], 1)
        }
    }
}

/// U(a, b) = (a . b, b x a): the complex product a * conj(b), the relative direction of two
/// base directions.
#[inline]
fn conj_product(a: Vec2, b: Vec2) -> Vec2 {
    Vec2::new(a.dot(&b), cross(b, a))
}

/// The relative angle's reference w = R(phi) u0 / |u0|, u0 = U(e_b0, e_r0) of the two base
/// directions at the initial pose, given (sin phi, cos phi).
#[inline]
fn relative_reference(
    x0: &[f64],
    (b0, b1): (usize, usize),
    (r0, r1): (usize, usize),
    (s, c): (f64, f64),
) -> Vec2 {
    let u0 = conj_product(point(x0, b1) - point(x0, b0), point(x0, r1) - point(x0, r0));
    Vec2::new(c * u0.x - s * u0.y, s * u0.x + c * u0.y) / u0.norm()
}

/// Complex product of two planar vectors.
#[inline]
fn cmul(a: Vec2, b: Vec2) -> Vec2 {
    Vec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

/// Value and derivatives of one equation: `gx[row][k]` is d(row)/d(x of `pts[k]`),
/// `g0[row][k]` d(row)/d(x0 of `pts[k]`), `gphi[row]` d(row)/d(phi).
#[derive(Debug, Clone, Copy, Default)]
pub struct Local {
    /// Rows of the equation (1 or 2).
    pub rows: usize,
    /// Value of each row.
    pub val: [f64; 2],
    /// Points the equation involves.
    pub npts: usize,
    /// Their indices (the first `npts`).
    pub pts: [usize; 4],
    /// d(row)/d(x of each point), per row.
    pub gx: [[[f64; 2]; 4]; 2],
    /// d(row)/d(x0 of each point), per row.
    pub g0: [[[f64; 2]; 4]; 2],
    /// d(row)/dphi.
    pub gphi: [f64; 2],
}

impl Local {
    fn set_points(&mut self, p: &[usize]) {
        self.npts = p.len();
        self.pts[..p.len()].copy_from_slice(p);
    }
}

/// The points of one moving body, as the closed-form planner sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPoints {
    /// The body's points, its base pair first.
    pub points: Vec<usize>,
    /// Whether it is the driven segment's body (its base pair is then held by
    /// [`Equation::SegmentRotation`], not by a distance).
    pub driven: bool,
}

/// The constraint equations of a mechanism.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintSet {
    /// The equations, driver last.
    pub equations: Vec<Equation>,
    /// First row of each equation.
    pub first_row: Vec<usize>,
    /// Total number of rows.
    pub n_rows: usize,
    /// Rows added by the driver, net of the distance it replaces (1).
    driver_rows: usize,
    /// What the input measures (how it enters the equations).
    pub input: InputKind,
    /// The moving bodies (the ground left out), each with its base pair first.
    pub bodies: Vec<BodyPoints>,
    /// q column of each point coordinate pair (None for fixed points).
    pub slot: Vec<Option<usize>>,
    /// Whether each point is fixed.
    pub fixed: Vec<bool>,
    /// Moving coordinates.
    pub n_q: usize,
    /// Point coordinates (two per point).
    pub n_x: usize,
}

impl ConstraintSet {
    /// Generates the equations of `mech` from its topology (see the module documentation).
    pub fn new(mech: &Mechanism) -> ConstraintSet {
        let fixed: Vec<bool> = mech.points.iter().map(|p| p.fixed).collect();
        let all_fixed = |ps: &[usize]| ps.iter().all(|&p| fixed[p]);
        let mut eqs = Vec::new();
        let mut bodies = Vec::new();
        let driven_segment = match mech.driver {
            Driver::Segment { from, to, body } => Some((body, from, to)),
            _ => None,
        };
        for (b, body) in mech.bodies.iter().enumerate() {
            if b == mech.ground {
                continue;
            }
            let (b0, b1) = mech.base_pair(b);
            let rest: Vec<usize> = body
                .points
                .iter()
                .copied()
                .filter(|&p| p != b0 && p != b1)
                .collect();
            match driven_segment {
                Some((db, from, to)) if db == b => {
                    eqs.push(Equation::SegmentRotation { i: from, j: to })
                }
                _ => {
                    if !all_fixed(&[b0, b1]) {
                        eqs.push(Equation::Distance { i: b0, j: b1 })
                    }
                }
            }
            for &p in &rest {
                if !all_fixed(&[b0, b1, p]) {
                    eqs.push(Equation::Attach { a: b0, b: b1, p });
                }
            }
            let mut points = vec![b0, b1];
            points.extend_from_slice(&rest);
            bodies.push(BodyPoints {
                points,
                driven: driven_segment.is_some_and(|(db, _, _)| db == b),
            });
        }
        for s in &mech.slides {
            if !all_fixed(&[s.point, s.on.0, s.on.1]) {
                eqs.push(Equation::Slide {
                    p: s.point,
                    a: s.on.0,
                    b: s.on.1,
                });
            }
            if let Some(slider) = s.slider {
                let (b0, b1) = mech.base_pair(slider);
                eqs.push(Equation::SlideAngle {
                    b0,
                    b1,
                    r0: s.on.0,
                    r1: s.on.1,
                });
            }
        }
        match mech.driver {
            Driver::Relative { body, relative_to } => {
                let (b0, b1) = mech.base_pair(body);
                let (r0, r1) = mech.base_pair(relative_to);
                eqs.push(Equation::RelativeAngle { b0, b1, r0, r1 });
            }
            Driver::Distance { from, to } => eqs.push(Equation::Length { i: from, j: to }),
            Driver::Travel { slide } => {
                let s = mech.slides[slide];
                eqs.push(Equation::Travel {
                    p: s.point,
                    a: s.on.0,
                    b: s.on.1,
                });
            }
            Driver::Segment { .. } => {}
        }
        let mut first_row = Vec::with_capacity(eqs.len());
        let mut n_rows = 0;
        for e in &eqs {
            first_row.push(n_rows);
            n_rows += e.rows();
        }
        ConstraintSet {
            equations: eqs,
            first_row,
            n_rows,
            driver_rows: 1,
            input: mech.driver.input_kind(),
            bodies,
            slot: mech.slot.clone(),
            fixed,
            n_q: mech.n_q(),
            n_x: mech.n_x(),
        }
    }

    /// Rows of the sliding pairs (alignments and prismatic angles), among the body rows.
    pub fn n_sliding_equations(&self) -> usize {
        self.equations
            .iter()
            .filter(|e| matches!(e, Equation::Slide { .. } | Equation::SlideAngle { .. }))
            .count()
    }

    /// Rows that constrain the bodies (total rows less the driver's net one).
    pub fn n_body_equations(&self) -> usize {
        self.n_rows - self.driver_rows
    }

    /// Phi(x, x0, phi) into `out` (length `n_rows`).
    pub fn residual(&self, x: &[f64], x0: &[f64], phi: f64, out: &mut [f64]) {
        self.residual_sc(x, x0, self.input.pair(phi), out);
    }

    /// [`ConstraintSet::residual`] given sc = (sin phi, cos phi) (for solvers that evaluate
    /// many configurations at one input).
    pub fn residual_sc(&self, x: &[f64], x0: &[f64], sc: (f64, f64), out: &mut [f64]) {
        for (e, &r0) in self.equations.iter().zip(&self.first_row) {
            let (val, rows) = e.value(x, x0, sc);
            out[r0..r0 + rows].copy_from_slice(&val[..rows]);
        }
    }

    /// 1/2 |Phi|^2 at `LANES` poses at once (`rows`, the mechanism's coordinates each), given
    /// each input's (sin, cos): per lane the bits of [`ConstraintSet::residual_sc`] followed
    /// by 1/2 of the sum of squares in row order.
    pub fn residual_values_lanes(
        &self,
        rows: &[&[f64]; LANES],
        x0: &[f64],
        sc: [(f64, f64); LANES],
    ) -> [f64; LANES] {
        let p = |i: usize| {
            V2::new(
                F64s(std::array::from_fn(|l| rows[l][2 * i])),
                F64s(std::array::from_fn(|l| rows[l][2 * i + 1])),
            )
        };
        let sc = (
            F64s(std::array::from_fn(|l| sc[l].0)),
            F64s(std::array::from_fn(|l| sc[l].1)),
        );
        let mut sum = F64s::splat(0.0);
        for e in &self.equations {
            let (val, n) = lane_values(e, p, x0, sc);
            for v in &val[..n] {
                sum = sum + *v * *v;
            }
        }
        (F64s::splat(0.5) * sum).0
    }

    /// Phi and the row-major Jacobian Phi_q (n_rows x n_q) at (x, x0, phi).
    pub fn residual_and_jacobian(
        &self,
        x: &[f64],
        x0: &[f64],
        phi: f64,
        out: &mut [f64],
        jq: &mut [f64],
    ) {
        self.residual_and_jacobian_sc(x, x0, self.input.pair(phi), out, jq);
    }

    /// [`ConstraintSet::residual_and_jacobian`] given sc = (sin phi, cos phi).
    pub fn residual_and_jacobian_sc(
        &self,
        x: &[f64],
        x0: &[f64],
        sc: (f64, f64),
        out: &mut [f64],
        jq: &mut [f64],
    ) {
        let n_q = self.n_q;
        jq[..self.n_rows * n_q].fill(0.0);
        for (e, &r0) in self.equations.iter().zip(&self.first_row) {
            let l = e.local(x, x0, sc, false);
            for r in 0..l.rows {
                out[r0 + r] = l.val[r];
                let row = &mut jq[(r0 + r) * n_q..(r0 + r + 1) * n_q];
                for k in 0..l.npts {
                    if let Some(s) = self.slot[l.pts[k]] {
                        row[2 * s] += l.gx[r][k][0];
                        row[2 * s + 1] += l.gx[r][k][1];
                    }
                }
            }
        }
    }

    /// Adds sum_k w_k d^2 Phi_k / dq^2 to the row-major n_q x n_q matrix `h` (the second-order
    /// part of the Hessian of 1/2 |Phi|^2 when w = Phi). Distance equations have the constant
    /// Hessian 2 [[I, -I], [-I, I]]; the relative angle is bilinear in the two base directions;
    /// the other equations are linear in x.
    pub fn add_second_order(&self, x: &[f64], x0: &[f64], phi: f64, w: &[f64], h: &mut [f64]) {
        self.add_second_order_sc(x, x0, self.input.pair(phi), w, h);
    }

    /// [`ConstraintSet::add_second_order`] given sc = (sin phi, cos phi).
    pub fn add_second_order_sc(
        &self,
        _x: &[f64],
        x0: &[f64],
        sc: (f64, f64),
        w: &[f64],
        h: &mut [f64],
    ) {
        let n = self.n_q;
        let slot = |p: usize| self.slot[p];
        let mut add = |p: usize, a: usize, q: usize, b: usize, v: f64| {
            if let (Some(sp), Some(sq)) = (slot(p), slot(q)) {
                h[(2 * sp + a) * n + 2 * sq + b] += v;
            }
        };
        for (e, &r0) in self.equations.iter().zip(&self.first_row) {
            let wk = w[r0];
            match *e {
                Equation::Distance { i, j } | Equation::Length { i, j } => {
                    for c in 0..2 {
                        add(i, c, i, c, 2.0 * wk);
                        add(j, c, j, c, 2.0 * wk);
                        add(i, c, j, c, -2.0 * wk);
                        add(j, c, i, c, -2.0 * wk);
                    }
                }
                Equation::RelativeAngle {
                    b0,
                    b1,
                    r0: q0,
                    r1: q1,
                }
                | Equation::SlideAngle {
                    b0,
                    b1,
                    r0: q0,
                    r1: q1,
                } => {
                    // A slide's angle is the relative angle at phi = 0.
                    let sc = match e {
                        Equation::SlideAngle { .. } => (0.0, 1.0),
                        _ => sc,
                    };
                    let wv = relative_reference(x0, (b0, b1), (q0, q1), sc);
                    let (al, be) = (-wv.y, wv.x);
                    let m = [[al, -be], [be, al]];
                    for (p, sp) in [(b0, -1.0), (b1, 1.0)] {
                        for (q, sq) in [(q0, -1.0), (q1, 1.0)] {
                            for a in 0..2 {
                                for b in 0..2 {
                                    let v = wk * sp * sq * m[a][b];
                                    add(p, a, q, b, v);
                                    add(q, b, p, a, v);
                                }
                            }
                        }
                    }
                }
                Equation::Slide { p, a, b } => {
                    // u x e = du^T C de with C = [[0, 1], [-1, 0]], u = x_p - x_a,
                    // e = x_b - x_a: the blocks (p, b) C, (p, a) -C, (a, b) -C and their
                    // transposes ((a, a): C + C^T = 0).
                    let c = [[0.0, 1.0], [-1.0, 0.0]];
                    for (q, r, sign) in [(p, b, 1.0), (p, a, -1.0), (a, b, -1.0)] {
                        for i in 0..2 {
                            for j in 0..2 {
                                let v = wk * sign * c[i][j];
                                add(q, i, r, j, v);
                                add(r, j, q, i, v);
                            }
                        }
                    }
                }
                Equation::Travel { p, a, b } => {
                    // u . e with u = x_p - x_a, e = x_b - x_a: the blocks (p, b) I, (p, a) -I,
                    // (a, b) -I and their transposes, and (a, a) 2 I.
                    for (q, r, sign) in [(p, b, 1.0), (p, a, -1.0), (a, b, -1.0), (a, a, 1.0)] {
                        for c in 0..2 {
                            add(q, c, r, c, wk * sign);
                            add(r, c, q, c, wk * sign);
                        }
                    }
                }
                Equation::Attach { .. } | Equation::SegmentRotation { .. } => {}
            }
        }
    }

    /// The second derivative of Phi along the motion with the accelerations left out,
    /// gamma = d^2 Phi / d phi^2 - Phi_q q'' at (x, phi) with velocities per unit input `xdot`,
    /// into `out`: the accelerations then solve Phi_q q'' = -gamma. Per equation, with
    /// v = xdot:
    /// - distance: 2 |v_j - v_i|^2;
    /// - attachment: 0 (linear in x);
    /// - slide, u x e: 2 u' x e';
    /// - actuator, |d|^2 - (L0 + s)^2: 2 |v_j - v_i|^2 - 2;
    /// - travel, u . e - u0 . e0 - |e0| s: 2 u' . e';
    /// - driven segment, Phi = s0 (d - R(phi) d0): + s0 R(phi) d0;
    /// - relative angle g = w x u, w = R(phi) u0 / |u0| (w' = J w, w'' = -w), u = U(e_b, e_r)
    ///   bilinear: -w x u + 2 (J w) x u' + 2 w x U(e_b', e_r'), u' = U(e_b', e_r) + U(e_b, e_r');
    /// - a prismatic slider's angle (w constant): 2 w x U(e_b', e_r').
    pub fn acceleration_terms(
        &self,
        x: &[f64],
        x0: &[f64],
        phi: f64,
        xdot: &[f64],
        out: &mut [f64],
    ) {
        for (e, &r0) in self.equations.iter().zip(&self.first_row) {
            match *e {
                Equation::Distance { i, j } => {
                    let dv = point(xdot, j) - point(xdot, i);
                    out[r0] = 2.0 * dv.norm_squared();
                }
                Equation::Length { i, j } => {
                    let dv = point(xdot, j) - point(xdot, i);
                    out[r0] = 2.0 * dv.norm_squared() - 2.0;
                }
                Equation::Travel { p, a, b } => {
                    let du = point(xdot, p) - point(xdot, a);
                    let de = point(xdot, b) - point(xdot, a);
                    out[r0] = 2.0 * du.dot(&de);
                }
                Equation::Attach { .. } => {
                    out[r0] = 0.0;
                    out[r0 + 1] = 0.0;
                }
                Equation::Slide { p, a, b } => {
                    let du = point(xdot, p) - point(xdot, a);
                    let de = point(xdot, b) - point(xdot, a);
                    out[r0] = 2.0 * cross(du, de);
                }
                Equation::SegmentRotation { i, j } => {
                    let d0 = point(x0, j) - point(x0, i);
                    let rd0 = rotate(phi, d0) * d0.norm();
                    out[r0] = rd0.x;
                    out[r0 + 1] = rd0.y;
                }
                Equation::SlideAngle {
                    b0,
                    b1,
                    r0: q0,
                    r1: q1,
                } => {
                    // w constant (phi = 0): only the bilinear term, 2 w x U(e_b', e_r').
                    let vb = point(xdot, b1) - point(xdot, b0);
                    let vr = point(xdot, q1) - point(xdot, q0);
                    let w = relative_reference(x0, (b0, b1), (q0, q1), (0.0, 1.0));
                    out[r0] = 2.0 * cross(w, conj_product(vb, vr));
                }
                Equation::RelativeAngle {
                    b0,
                    b1,
                    r0: q0,
                    r1: q1,
                } => {
                    let eb = point(x, b1) - point(x, b0);
                    let er = point(x, q1) - point(x, q0);
                    let vb = point(xdot, b1) - point(xdot, b0);
                    let vr = point(xdot, q1) - point(xdot, q0);
                    let w = relative_reference(x0, (b0, b1), (q0, q1), phi.sin_cos());
                    let u = conj_product(eb, er);
                    let du = conj_product(vb, er) + conj_product(eb, vr);
                    out[r0] = -cross(w, u)
                        + 2.0 * cross(perp(w), du)
                        + 2.0 * cross(w, conj_product(vb, vr));
                }
            }
        }
    }

    /// Phi_phi, the derivative of the constraints with respect to the input, into `out`.
    pub fn jacobian_phi(&self, x: &[f64], x0: &[f64], phi: f64, out: &mut [f64]) {
        let sc = self.input.pair(phi);
        for (e, &r0) in self.equations.iter().zip(&self.first_row) {
            let l = e.local(x, x0, sc, false);
            out[r0..r0 + l.rows].copy_from_slice(&l.gphi[..l.rows]);
        }
    }

    /// Phi_z (n_rows x n_x, row-major): the derivative with respect to the initial coordinates
    /// x0 of every point, counting that a fixed point's current position is its initial one.
    pub fn jacobian_x0(&self, x: &[f64], x0: &[f64], phi: f64, out: &mut [f64]) {
        let sc = self.input.pair(phi);
        let n_x = self.n_x;
        out[..self.n_rows * n_x].fill(0.0);
        for (e, &r0) in self.equations.iter().zip(&self.first_row) {
            let l = e.local(x, x0, sc, true);
            for r in 0..l.rows {
                let row = &mut out[(r0 + r) * n_x..(r0 + r + 1) * n_x];
                for k in 0..l.npts {
                    let p = l.pts[k];
                    for c in 0..2 {
                        let mut g = l.g0[r][k][c];
                        if self.fixed[p] {
                            g += l.gx[r][k][c];
                        }
                        row[2 * p + c] += g;
                    }
                }
            }
        }
    }

    /// x += scale dq on the moving entries of the full coordinate vector x (dq per moving
    /// coordinate).
    pub fn add_q(&self, x: &mut [f64], dq: &[f64], scale: f64) {
        for (p, s) in self.slot.iter().enumerate() {
            if let Some(s) = s {
                x[2 * p] += scale * dq[2 * s];
                x[2 * p + 1] += scale * dq[2 * s + 1];
            }
        }
    }

    /// Reads q from the full coordinate vector x.
    pub fn gather_q(&self, x: &[f64], q: &mut [f64]) {
        for (p, s) in self.slot.iter().enumerate() {
            if let Some(s) = s {
                q[2 * s] = x[2 * p];
                q[2 * s + 1] = x[2 * p + 1];
            }
        }
    }
}
