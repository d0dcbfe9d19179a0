//! Closed-form position and velocity analysis for topologies that decompose into dyads, the
//! fast path of the sweep (the general Newton/LM solver is the fallback).
//!
//! Starting from the fixed points, moving points are found one group at a time:
//! - driven segment with a known end: x_to = x_from + R(phi) (x0_to - x0_from);
//! - RRR dyad: p at distances r_a, r_b from known a, b: the intersection of two circles, on
//!   the side of the line a -> b where the initial pose has it (an assembly mode keeps its side
//!   until the circles become tangent, a limit position);
//! - rigid attachment to two known points: x_p = x_a + c (x_b - x_a) with the complex ratio
//!   c = (x0_p - x0_a) / (x0_b - x0_a);
//! - driven segment i -> j with i at r_a from known a and j at r_b from known b: i lies on the
//!   circle (a, r_a) and on the circle (b - R(phi) d0, r_b), a dyad with a moving virtual point.
//!
//! Velocities per unit input follow by differentiating each group: for a dyad,
//! (p - a).(v_p - v_a) = 0 and (p - b).(v_p - v_b) = 0, a 2 x 2 solve.

use crate::constraints::{ConstraintSet, Equation};
use crate::math::{cross, perp, point, Vec2};

/// One closed-form group.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Group {
    Driven {
        from: usize,
        to: usize,
    },
    Dyad {
        p: usize,
        a: usize,
        b: usize,
        side: f64,
        ra: f64,
        rb: f64,
    },
    Attach {
        p: usize,
        a: usize,
        b: usize,
        c: Vec2,
    },
    DrivenDyad {
        i: usize,
        j: usize,
        a: usize,
        b: usize,
        side: f64,
        ra: f64,
        rb: f64,
    },
}

/// The closed-form plan of a topology, when it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct DyadPlan {
    groups: Vec<Group>,
}

/// Result of a closed-form solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DyadSolve {
    /// Smallest |h| / r over the dyads: how far the pose is from a limit position (0 at one).
    pub margin: f64,
}

impl DyadPlan {
    /// Decomposes the equations of `cs` (with initial pose `x0`) into closed-form groups;
    /// None when some points need the general solver.
    pub fn new(cs: &ConstraintSet, x0: &[f64]) -> Option<DyadPlan> {
        let np = cs.fixed.len();
        let mut known: Vec<bool> = cs.fixed.clone();
        let mut used = vec![false; cs.equations.len()];
        let mut groups = Vec::new();
        let side = |a: usize, b: usize, p: usize| {
            let s = cross(point(x0, b) - point(x0, a), point(x0, p) - point(x0, a));
            if s >= 0.0 {
                1.0
            } else {
                -1.0
            }
        };
        // Distances from p to known points not yet used: (equation, other point).
        let distances = |p: usize, known: &[bool], used: &[bool]| -> Vec<(usize, usize)> {
            cs.equations
                .iter()
                .enumerate()
                .filter(|(e, _)| !used[*e])
                .filter_map(|(e, eq)| match *eq {
                    Equation::Distance { i, j } if i == p && known[j] => Some((e, j)),
                    Equation::Distance { i, j } if j == p && known[i] => Some((e, i)),
                    _ => None,
                })
                .collect()
        };
        loop {
            if (0..np).all(|p| known[p]) {
                break;
            }
            let mut progress = false;
            for (e, eq) in cs.equations.iter().enumerate() {
                if used[e] {
                    continue;
                }
                match *eq {
                    Equation::SegmentRotation { i, j } if known[i] != known[j] => {
                        let (from, to) = if known[i] { (i, j) } else { (j, i) };
                        groups.push(Group::Driven { from, to });
                        used[e] = true;
                        known[to] = true;
                        progress = true;
                    }
                    Equation::Attach { a, b, p } if known[a] && known[b] && !known[p] => {
                        groups.push(Group::Attach {
                            p,
                            a,
                            b,
                            c: Vec2::zeros(),
                        });
                        used[e] = true;
                        known[p] = true;
                        progress = true;
                    }
                    _ => {}
                }
            }
            if progress {
                continue;
            }
            for p in 0..np {
                if known[p] {
                    continue;
                }
                let d = distances(p, &known, &used);
                if d.len() >= 2 {
                    let ((e1, a), (e2, b)) = (d[0], d[1]);
                    groups.push(Group::Dyad {
                        p,
                        a,
                        b,
                        side: side(a, b, p),
                        ra: 0.0,
                        rb: 0.0,
                    });
                    used[e1] = true;
                    used[e2] = true;
                    known[p] = true;
                    progress = true;
                    break;
                }
            }
            if progress {
                continue;
            }
            for (e, eq) in cs.equations.iter().enumerate() {
                if let (false, Equation::SegmentRotation { i, j }) = (used[e], *eq) {
                    if known[i] || known[j] {
                        continue;
                    }
                    let (di, dj) = (distances(i, &known, &used), distances(j, &known, &used));
                    if let (Some(&(ei, a)), Some(&(ej, b))) = (di.first(), dj.first()) {
                        // Virtual point c0 = b - d0 at phi = 0: the side of i from a -> c.
                        let c0 = point(x0, b) - (point(x0, j) - point(x0, i));
                        let s = cross(c0 - point(x0, a), point(x0, i) - point(x0, a));
                        groups.push(Group::DrivenDyad {
                            i,
                            j,
                            a,
                            b,
                            side: if s >= 0.0 { 1.0 } else { -1.0 },
                            ra: 0.0,
                            rb: 0.0,
                        });
                        used[e] = true;
                        used[ei] = true;
                        used[ej] = true;
                        known[i] = true;
                        known[j] = true;
                        progress = true;
                        break;
                    }
                }
            }
            if !progress {
                return None;
            }
        }
        // Every equation must be accounted for (else the groups do not describe the system).
        if !used.iter().all(|&u| u) {
            return None;
        }
        let mut plan = DyadPlan { groups };
        plan.set_initial_pose(x0);
        Some(plan)
    }

    /// Re-reads the assembly modes (dyad sides), the link lengths and the attachment ratios
    /// from a new initial pose of the same topology.
    pub fn set_initial_pose(&mut self, x0: &[f64]) {
        let sign = |s: f64| if s >= 0.0 { 1.0 } else { -1.0 };
        let dist = |i: usize, j: usize| (point(x0, i) - point(x0, j)).norm();
        for g in self.groups.iter_mut() {
            match g {
                Group::Dyad {
                    p,
                    a,
                    b,
                    side,
                    ra,
                    rb,
                } => {
                    *side = sign(cross(
                        point(x0, *b) - point(x0, *a),
                        point(x0, *p) - point(x0, *a),
                    ));
                    *ra = dist(*p, *a);
                    *rb = dist(*p, *b);
                }
                Group::DrivenDyad {
                    i,
                    j,
                    a,
                    b,
                    side,
                    ra,
                    rb,
                } => {
                    let c0 = point(x0, *b) - (point(x0, *j) - point(x0, *i));
                    *side = sign(cross(c0 - point(x0, *a), point(x0, *i) - point(x0, *a)));
                    *ra = dist(*i, *a);
                    *rb = dist(*j, *b);
                }
                Group::Attach { p, a, b, c } => {
                    let (u0, e0) = (point(x0, *p) - point(x0, *a), point(x0, *b) - point(x0, *a));
                    let n = e0.norm_squared();
                    *c = Vec2::new(u0.dot(&e0) / n, cross(e0, u0) / n);
                }
                Group::Driven { .. } => {}
            }
        }
    }

    /// Circle-circle intersection of (a, ra) and (c, rc) on `side` of a -> c, its velocity
    /// from va and vc, and the margin |h| / min(ra, rc). None when the circles do not meet.
    fn circles(
        a: Vec2,
        ra: f64,
        c: Vec2,
        rc: f64,
        side: f64,
        va: Vec2,
        vc: Vec2,
    ) -> Option<(Vec2, Vec2, f64)> {
        let ac = c - a;
        let d2 = ac.norm_squared();
        if d2 == 0.0 {
            return None;
        }
        let d = d2.sqrt();
        let along = (ra * ra - rc * rc + d2) / (2.0 * d);
        let h2 = ra * ra - along * along;
        if !(h2 >= 0.0) {
            return None;
        }
        let h = h2.sqrt();
        let u = ac / d;
        let p = a + along * u + side * h * perp(u);
        // (p - a).(v - va) = 0, (p - c).(v - vc) = 0.
        let (m1, m2) = (p - a, p - c);
        let det = cross(m1, m2);
        let (r1, r2) = (m1.dot(&va), m2.dot(&vc));
        let v = if det != 0.0 {
            Vec2::new((r1 * m2.y - r2 * m1.y) / det, (m1.x * r2 - m2.x * r1) / det)
        } else {
            Vec2::zeros()
        };
        Some((p, v, h / ra.min(rc).max(1e-300)))
    }

    /// Positions `x` and velocities `xdot` (fixed points as in `x0`) at input phi; None when
    /// a dyad cannot close (the design does not assemble there in this mode).
    pub fn solve(
        &self,
        x0: &[f64],
        phi: f64,
        x: &mut [f64],
        xdot: &mut [f64],
    ) -> Option<DyadSolve> {
        x.copy_from_slice(x0);
        xdot.fill(0.0);
        let set = |x: &mut [f64], i: usize, v: Vec2| {
            x[2 * i] = v.x;
            x[2 * i + 1] = v.y;
        };
        let mut margin = f64::INFINITY;
        let (s, c) = phi.sin_cos();
        let rot = |v: Vec2| Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y);
        for g in &self.groups {
            match *g {
                Group::Driven { from, to } => {
                    let rd = rot(point(x0, to) - point(x0, from));
                    set(x, to, point(x, from) + rd);
                    set(xdot, to, point(xdot, from) + perp(rd));
                }
                Group::Attach { p, a, b, c } => {
                    let mul = |v: Vec2| Vec2::new(c.x * v.x - c.y * v.y, c.x * v.y + c.y * v.x);
                    set(x, p, point(x, a) + mul(point(x, b) - point(x, a)));
                    set(
                        xdot,
                        p,
                        point(xdot, a) + mul(point(xdot, b) - point(xdot, a)),
                    );
                }
                Group::Dyad {
                    p,
                    a,
                    b,
                    side,
                    ra,
                    rb,
                } => {
                    let (pp, vp, m) = Self::circles(
                        point(x, a),
                        ra,
                        point(x, b),
                        rb,
                        side,
                        point(xdot, a),
                        point(xdot, b),
                    )?;
                    set(x, p, pp);
                    set(xdot, p, vp);
                    margin = margin.min(m);
                }
                Group::DrivenDyad {
                    i,
                    j,
                    a,
                    b,
                    side,
                    ra,
                    rb,
                } => {
                    let rd = rot(point(x0, j) - point(x0, i));
                    let cc = point(x, b) - rd;
                    let vc = point(xdot, b) - perp(rd);
                    let (pi, vi, m) =
                        Self::circles(point(x, a), ra, cc, rb, side, point(xdot, a), vc)?;
                    set(x, i, pi);
                    set(xdot, i, vi);
                    set(x, j, pi + rd);
                    set(xdot, j, vi + perp(rd));
                    margin = margin.min(m);
                }
            }
        }
        Some(DyadSolve { margin })
    }
}
