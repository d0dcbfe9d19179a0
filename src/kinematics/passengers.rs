//! Passenger points: points carried by one body and joined to nothing else (a coupler's
//! tracer, the outline of a shank, markers on a link).
//!
//! A passenger p of a body with base pair (a, b) keeps its place in the body through the
//! complex ratio w = (x0_p - x0_a) / (x0_b - x0_a) of the initial pose, so at every pose
//!
//!   x_p = x_a + w (x_b - x_a)   (complex product),
//!
//! and its two rows of Phi (the rigidity equation of [`Equation::Attach`], linear in x_p with
//! an invertible block) vanish exactly there. Phi_q is block lower triangular,
//! [[A, 0], [B, M]], with the passengers' 2 x 2 blocks M(e0) on the diagonal, so:
//! - positions and velocities: the mechanism without its passengers (the core) is solved, then
//!   the passengers are placed by the formula above (the same for rates, with fixed points at
//!   rate zero);
//! - a design that does not assemble has the same closest configurations: for any core pose
//!   the passengers' rows can be zeroed, so min |Phi|^2 = min |Phi_core|^2;
//! - a pose term T(x) has the total derivative of the core's adjoint with the pulled-back
//!   gradient dT/dx_b += conj(w) g, dT/dx_a += (1 - conj(w)) g for g = dT/dx_p, plus the
//!   explicit dependence of w on the initial pose: with G_w = conj(x_b - x_a) g,
//!   G_u0 = G_w / conj(e0) and G_e0 = -conj(w) G_u0 (u0 = x0_p - x0_a, e0 = x0_b - x0_a).
//!
//! The work of a pose then grows linearly with the number of passengers instead of with the
//! cube of the number of coordinates.
//!
//! [`Equation::Attach`]: crate::kinematics::constraints::Equation::Attach

use crate::kinematics::mechanism::{Body, Driver, Mechanism, Slide};
use crate::numeric::planar::{point, Vec2};

/// One passenger point and the base pair of its body (indices of the mechanism's points).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passenger {
    /// The passenger.
    pub point: usize,
    /// The body's first base point.
    pub a: usize,
    /// Its second base point.
    pub b: usize,
    /// w = (x0_p - x0_a) / (x0_b - x0_a) of the current design.
    w: Vec2,
    /// e0 = x0_b - x0_a of the current design.
    e0: Vec2,
}

/// A mechanism split into its core and its passenger points.
#[derive(Debug, Clone)]
pub struct Passengers {
    /// The mechanism without its passengers (points and bodies in file order).
    pub core: Mechanism,
    /// Core point k is point `core_points[k]` of the mechanism.
    pub core_points: Vec<usize>,
    /// The passengers, in file order.
    pub list: Vec<Passenger>,
    /// Whether the core's points come first (`core_points[k] == k`): their coordinates are
    /// then one copy.
    core_first: bool,
}

/// Complex product.
#[inline]
fn cmul(a: Vec2, b: Vec2) -> Vec2 {
    Vec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

/// Complex conjugate.
#[inline]
fn conj(a: Vec2) -> Vec2 {
    Vec2::new(a.x, -a.y)
}

/// Complex quotient a / b (b not zero).
#[inline]
fn cdiv(a: Vec2, b: Vec2) -> Vec2 {
    cmul(a, conj(b)) / b.norm_squared()
}

impl Passengers {
    /// The passengers of `mech`: moving points held by exactly one body, not one of its base
    /// pair and not a driver's point. None when there are none.
    pub fn of(mech: &Mechanism) -> Option<Passengers> {
        let n = mech.points.len();
        let mut count = vec![0usize; n];
        let mut body_of = vec![usize::MAX; n];
        for (bi, body) in mech.bodies.iter().enumerate() {
            for &p in &body.points {
                count[p] += 1;
                body_of[p] = bi;
            }
        }
        let driver_points: Vec<usize> = match mech.driver {
            Driver::Segment { from, to, .. } => vec![from, to],
            Driver::Relative { body, relative_to } => {
                let (b0, b1) = mech.base_pair(body);
                let (r0, r1) = mech.base_pair(relative_to);
                vec![b0, b1, r0, r1]
            }
            Driver::Distance { from, to } => vec![from, to],
            // The travel's points are the slide's, kept below.
            Driver::Travel { .. } => Vec::new(),
        };
        // The points of a sliding pair stay in the core, with their equation.
        let slide_points: Vec<usize> = mech
            .slides
            .iter()
            .flat_map(|s| {
                // A prismatic pair's equations read the slider's base pair too.
                let base = s.slider.map(|b| mech.base_pair(b));
                [s.point, s.on.0, s.on.1]
                    .into_iter()
                    .chain(base.into_iter().flat_map(|(a, b)| [a, b]))
            })
            .collect();
        let mut list = Vec::new();
        let mut passenger = vec![false; n];
        for p in 0..n {
            if mech.points[p].fixed
                || count[p] != 1
                || driver_points.contains(&p)
                || slide_points.contains(&p)
            {
                continue;
            }
            let body = body_of[p];
            let (a, b) = mech.base_pair(body);
            if p == a || p == b {
                continue;
            }
            passenger[p] = true;
            list.push(Passenger {
                point: p,
                a,
                b,
                w: Vec2::zeros(),
                e0: Vec2::zeros(),
            });
        }
        if list.is_empty() {
            return None;
        }
        let core_points: Vec<usize> = (0..n).filter(|&p| !passenger[p]).collect();
        let mut index = vec![usize::MAX; n];
        for (k, &p) in core_points.iter().enumerate() {
            index[p] = k;
        }
        let points = core_points
            .iter()
            .map(|&p| mech.points[p].clone())
            .collect();
        let bodies = mech
            .bodies
            .iter()
            .map(|b| Body {
                name: b.name.clone(),
                points: b
                    .points
                    .iter()
                    .filter(|&&p| !passenger[p])
                    .map(|&p| index[p])
                    .collect(),
            })
            .collect();
        let driver = match mech.driver {
            Driver::Segment { from, to, body } => Driver::Segment {
                from: index[from],
                to: index[to],
                body,
            },
            Driver::Distance { from, to } => Driver::Distance {
                from: index[from],
                to: index[to],
            },
            d @ (Driver::Relative { .. } | Driver::Travel { .. }) => d,
        };
        let moving: Vec<usize> = core_points
            .iter()
            .enumerate()
            .filter(|(_, &p)| !mech.points[p].fixed)
            .map(|(k, _)| k)
            .collect();
        let mut slot = vec![None; core_points.len()];
        for (s, &k) in moving.iter().enumerate() {
            slot[k] = Some(s);
        }
        let slides = mech
            .slides
            .iter()
            .map(|s| Slide {
                point: index[s.point],
                on: (index[s.on.0], index[s.on.1]),
                guide: s.guide,
                slider: s.slider,
                travel: s.travel,
            })
            .collect();
        let core = Mechanism {
            points,
            bodies,
            ground: mech.ground,
            driver,
            moving,
            slot,
            slides,
        };
        let mut passengers = Passengers {
            core,
            core_first: core_points.iter().enumerate().all(|(k, &p)| k == p),
            core_points,
            list,
        };
        for (p, b) in passengers.core.bodies.iter().zip(&mech.bodies) {
            debug_assert!(p.points.len() >= 2, "body {} keeps its base pair", b.name);
        }
        passengers.set_design(&mech.initial_coordinates());
        Some(passengers)
    }

    /// Number of coordinates of the core.
    pub fn core_n_x(&self) -> usize {
        2 * self.core_points.len()
    }

    /// Takes the passengers' ratios w from the initial coordinates `x0` of the mechanism
    /// (every base pair is distinct: the builder refuses coincident points of one body).
    pub fn set_design(&mut self, x0: &[f64]) {
        for p in self.list.iter_mut() {
            let a = point(x0, p.a);
            p.e0 = point(x0, p.b) - a;
            p.w = cdiv(point(x0, p.point) - a, p.e0);
        }
    }

    /// The core's coordinates of the mechanism's `x`.
    pub fn gather(&self, x: &[f64], core: &mut [f64]) {
        for (k, &p) in self.core_points.iter().enumerate() {
            core[2 * k] = x[2 * p];
            core[2 * k + 1] = x[2 * p + 1];
        }
    }

    /// The mechanism's coordinates (or rates) from the core's: x_p = x_a + w (x_b - x_a).
    pub fn expand(&self, core: &[f64], x: &mut [f64]) {
        if self.core_first {
            x[..core.len()].copy_from_slice(core);
            // The base points are core points, read where they were not just written.
            for p in &self.list {
                let a = point(core, p.a);
                let xp = a + cmul(p.w, point(core, p.b) - a);
                x[2 * p.point] = xp.x;
                x[2 * p.point + 1] = xp.y;
            }
            return;
        }
        for (k, &p) in self.core_points.iter().enumerate() {
            x[2 * p] = core[2 * k];
            x[2 * p + 1] = core[2 * k + 1];
        }
        for p in &self.list {
            let a = point(x, p.a);
            let xp = a + cmul(p.w, point(x, p.b) - a);
            x[2 * p.point] = xp.x;
            x[2 * p.point + 1] = xp.y;
        }
    }

    /// Pulls a pose gradient `gx` of the mechanism back onto the core's points: each
    /// passenger's entries move onto its base points (and are zeroed), and the explicit
    /// dependence of its place on the initial pose is added into `dx0` (the mechanism's
    /// coordinates), at pose `x`.
    pub fn pull_back(&self, x: &[f64], gx: &mut [f64], dx0: &mut [f64]) {
        for p in &self.list {
            let g = point(gx, p.point);
            if g.x == 0.0 && g.y == 0.0 {
                continue;
            }
            let gb = cmul(conj(p.w), g);
            let ga = g - gb;
            add(gx, p.a, ga);
            add(gx, p.b, gb);
            gx[2 * p.point] = 0.0;
            gx[2 * p.point + 1] = 0.0;
            let e = point(x, p.b) - point(x, p.a);
            let gw = cmul(conj(e), g);
            let gu0 = cdiv(gw, conj(p.e0));
            let ge0 = -cmul(conj(p.w), gu0);
            add(dx0, p.point, gu0);
            add(dx0, p.b, ge0);
            add(dx0, p.a, -(gu0 + ge0));
        }
    }
}

#[inline]
fn add(v: &mut [f64], i: usize, g: Vec2) {
    v[2 * i] += g.x;
    v[2 * i + 1] += g.y;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::MechanismBuilder;

    fn coupler_with_tracers() -> Mechanism {
        coupler_with_tracers_in(["A", "B", "P1", "P2", "C", "D"])
    }

    /// A four-bar A-P1-P2-B with tracers C and D on its coupler, its points in `order`.
    fn coupler_with_tracers_in(order: [&str; 6]) -> Mechanism {
        let place = |name: &str| match name {
            "A" => (0.0, 0.0),
            "B" => (4.0, 0.0),
            "P1" => (1.0, 1.0),
            "P2" => (3.5, 2.0),
            "C" => (2.0, 4.0),
            _ => (2.5, 1.5),
        };
        let mut b = MechanismBuilder::new();
        for name in order {
            let (x, y) = place(name);
            b = if matches!(name, "A" | "B") {
                b.fixed(name, x, y)
            } else {
                b.point(name, x, y)
            };
        }
        b.body("ground", ["A", "B"])
            .body("crank", ["A", "P1"])
            .body("coupler", ["P1", "P2", "C", "D"])
            .body("rocker", ["B", "P2"])
            .drive_relative("crank", "ground")
            .build()
            .expect("valid")
    }

    #[test]
    fn tracers_are_passengers_and_placed_exactly() {
        let m = coupler_with_tracers();
        let p = Passengers::of(&m).expect("C and D are passengers");
        let names: Vec<&str> = p
            .list
            .iter()
            .map(|q| m.points[q.point].name.as_str())
            .collect();
        assert_eq!(names, ["C", "D"]);
        assert_eq!(p.core.points.len(), 4);
        let x0 = m.initial_coordinates();
        let mut core = vec![0.0; p.core_n_x()];
        p.gather(&x0, &mut core);
        let mut x = vec![0.0; m.n_x()];
        p.expand(&core, &mut x);
        for (a, b) in x.iter().zip(&x0) {
            assert!((a - b).abs() <= 1e-15 * 4.0, "{a} vs {b}");
        }
    }

    #[test]
    fn passengers_listed_before_core_points_are_placed_exactly() {
        // A tracer first and one between the core's points: the core is not the mechanism's
        // leading coordinates, so expand scatters it point by point.
        let m = coupler_with_tracers_in(["C", "A", "B", "P1", "D", "P2"]);
        let p = Passengers::of(&m).expect("C and D are passengers");
        assert!(!p.core_first);
        let x0 = m.initial_coordinates();
        let mut core = vec![0.0; p.core_n_x()];
        p.gather(&x0, &mut core);
        // Every entry written: a buffer of NaN comes back as the pose.
        let mut x = vec![f64::NAN; m.n_x()];
        p.expand(&core, &mut x);
        for (i, (a, b)) in x.iter().zip(&x0).enumerate() {
            assert!((a - b).abs() <= 1e-15 * 4.0, "coordinate {i}: {a} vs {b}");
        }
    }

    /// The pulled-back gradient of T(x) = c . x at a pose obtained by a rigid motion of the
    /// core equals finite differences of T(expand(core, w(x0))) in the core pose and in x0.
    #[test]
    fn pull_back_matches_finite_differences() {
        let m = coupler_with_tracers();
        let mut p = Passengers::of(&m).expect("passengers");
        let mut x0 = m.initial_coordinates();
        let c: Vec<f64> = (0..m.n_x())
            .map(|i| ((i * 7 + 3) % 5) as f64 - 2.0)
            .collect();
        // A core pose that is not the initial one.
        let mut core: Vec<f64> = vec![0.0; p.core_n_x()];
        p.gather(&x0, &mut core);
        for (i, v) in core.iter_mut().enumerate() {
            *v += 0.1 * ((i as f64) * 1.3).sin();
        }
        let t = |p: &Passengers, core: &[f64]| {
            let mut x = vec![0.0; m.n_x()];
            p.expand(core, &mut x);
            x.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>()
        };
        let mut x = vec![0.0; m.n_x()];
        p.expand(&core, &mut x);
        let mut g = c.clone();
        let mut dx0 = vec![0.0; m.n_x()];
        p.pull_back(&x, &mut g, &mut dx0);
        let mut g_core = vec![0.0; p.core_n_x()];
        p.gather(&g, &mut g_core);
        let h = 1e-6;
        for i in 0..core.len() {
            let (mut up, mut dn) = (core.clone(), core.clone());
            up[i] += h;
            dn[i] -= h;
            let fd = (t(&p, &up) - t(&p, &dn)) / (2.0 * h);
            assert!(
                (fd - g_core[i]).abs() <= 1e-8,
                "core {i}: {fd} vs {}",
                g_core[i]
            );
        }
        for i in 0..x0.len() {
            let orig = x0[i];
            x0[i] = orig + h;
            p.set_design(&x0);
            let up = t(&p, &core);
            x0[i] = orig - h;
            p.set_design(&x0);
            let dn = t(&p, &core);
            x0[i] = orig;
            p.set_design(&x0);
            let fd = (up - dn) / (2.0 * h);
            assert!((fd - dx0[i]).abs() <= 1e-8, "x0 {i}: {fd} vs {}", dx0[i]);
        }
    }
}
