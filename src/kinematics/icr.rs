//! Instantaneous centres of rotation of any body relative to any other, by two independent
//! methods.
//!
//! **Aronhold-Kennedy.** Primary centres are the joints (a fixed point is the centre of its body
//! relative to the ground). The centres of three bodies i, j, k are collinear, so an unknown
//! centre I_ik lies on the line through I_im and I_mk for every body m with both known; two such
//! lines give it. A pin of body i sliding in a guide of body k (a slide) gives a line of I_ik
//! directly: the pin's velocity relative to k is along the guide, so the centre lies on the
//! normal to the guide through the pin, l = (e_x, e_y, -e . p) with e the guide's direction.
//! A prismatic pair's slider translates along the guide: their centre is primary, at infinity
//! normal to the guide, (-e_y, e_x, 0). In homogeneous coordinates the line through points P and Q is l = P x Q and
//! the meeting point of two lines is l1 x l2, a linear solve (the paper's Eq. 17, 24 and 25 are
//! instances, with the right-hand side x_P (y_Q - y_P) - y_P (x_Q - x_P) for the line through P
//! and Q) that stays finite when the lines are parallel: the centre is then at infinity, w = 0.
//! [`KennedyPlan`] finds, from the topology alone, the order in which secondary centres can be
//! found; at each pose the best-conditioned pair of candidate lines is used.
//!
//! **Velocity analysis.** With xdot from Phi_q xdot = -Phi_phi, body b moves with angular
//! velocity w_b = e x edot / |e|^2 (e its base segment) and v_b(p) = v_b(a) + w_b J (p - a). The
//! centre of i relative to j is the point where v_i = v_j: with dw = w_i - w_j and the relative
//! velocity v at a reference point c, p = c + J v / dw, in homogeneous form (c dw + J v, dw).
//! This covers linkages where Kennedy's theorem cannot reach every centre.
//!
//! A centre at infinity (relative translation) and a centre that is undefined (both bodies at
//! rest relative to each other at that input) are values of [`Icr`], never NaN.

use crate::kinematics::mechanism::Mechanism;
use crate::numeric::lanes::{F64s, Real, LANES, V3};
use crate::numeric::planar::{cross, perp, point, Vec2, Vec3};

/// An instant centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Icr {
    /// A point of the plane.
    Finite(Vec2),
    /// The relative motion is a translation perpendicular to `direction` (unit vector);
    /// the centre lies at infinity along `direction`.
    AtInfinity {
        /// Unit direction of the centre: the relative motion is a translation across it.
        direction: Vec2,
    },
    /// The two bodies are momentarily at rest relative to each other, or the configuration is
    /// singular: no centre is defined.
    Undefined,
}

impl Icr {
    /// The point, if finite.
    pub fn finite(&self) -> Option<Vec2> {
        match self {
            Icr::Finite(p) => Some(*p),
            _ => None,
        }
    }

    /// Classifies a normalised homogeneous point given in units of `length`.
    pub fn from_homogeneous(h: Vec3, length: f64) -> Icr {
        let xy = Vec2::new(h.x, h.y);
        let n = xy.norm();
        if !(h.x.is_finite() && h.y.is_finite() && h.z.is_finite()) || (n == 0.0 && h.z == 0.0) {
            Icr::Undefined
        } else if h.z.abs() <= FAR * n {
            Icr::AtInfinity { direction: xy / n }
        } else {
            Icr::Finite(xy / h.z * length)
        }
    }
}

/// A centre farther than 1/FAR length scales from the origin is at infinity.
pub const FAR: f64 = 1e-12;

/// Index of the unordered body pair (i, j) in an n x n table.
#[inline]
fn pair(n: usize, i: usize, j: usize) -> usize {
    if i < j {
        i * n + j
    } else {
        j * n + i
    }
}

/// One secondary centre: I_ik from the lines (I_im, I_mk) for the candidate bodies m, and
/// the normals of the slides between i and k.
#[derive(Debug, Clone, PartialEq)]
pub struct KennedyStep {
    /// The pair (i, k) whose centre this step finds.
    pub i: usize,
    /// Second body of the pair.
    pub k: usize,
    /// The third bodies j whose known centres (i, j), (j, k) give lines through it.
    pub candidates: Vec<usize>,
    /// The slides (indices into [`Mechanism::slides`]) whose pin is on one of the two bodies
    /// and whose guide is on the other: each gives the line of the guide's normal at the pin.
    pub slides: Vec<usize>,
}

/// The order in which Kennedy's theorem finds the centres of a topology.
#[derive(Debug, Clone, PartialEq)]
pub struct KennedyPlan {
    /// Number of bodies.
    pub n_bodies: usize,
    /// Primary centres: (i, j, point index), or for a prismatic pair's slider and guide
    /// [`PRISMATIC`] + the slide's index (the centre at infinity normal to the guide).
    pub primary: Vec<(usize, usize, usize)>,
    /// Secondary centres in the order they can be found.
    pub steps: Vec<KennedyStep>,
}

impl KennedyPlan {
    /// Primary centres from the joints, then secondary centres until no new one can be found.
    pub fn new(mech: &Mechanism) -> KennedyPlan {
        let n = mech.bodies.len();
        let mut known = vec![false; n * n];
        let mut primary = Vec::new();
        for joint in mech.joints() {
            for a in 0..joint.bodies.len() {
                for b in a + 1..joint.bodies.len() {
                    let (i, j) = (joint.bodies[a], joint.bodies[b]);
                    if !known[pair(n, i, j)] {
                        known[pair(n, i, j)] = true;
                        primary.push((i.min(j), i.max(j), joint.point));
                    }
                }
            }
        }
        // A prismatic pair: the slider's centre relative to the guide's body at infinity.
        for (s, sl) in mech.slides.iter().enumerate() {
            if let Some(slider) = sl.slider {
                let k = pair(n, slider, sl.guide);
                if !known[k] {
                    known[k] = true;
                    primary.push((slider.min(sl.guide), slider.max(sl.guide), PRISMATIC + s));
                }
            }
        }
        // The slides between each pair of bodies: the pin's bodies (the ground for a fixed pin)
        // against the guide's.
        let mut slide_lines = vec![Vec::new(); n * n];
        for (s, sl) in mech.slides.iter().enumerate() {
            for h in 0..n {
                let holds = mech.bodies[h].points.contains(&sl.point)
                    || (h == mech.ground && mech.points[sl.point].fixed);
                if holds && h != sl.guide {
                    slide_lines[pair(n, h, sl.guide)].push(s);
                }
            }
        }
        let mut steps = Vec::new();
        loop {
            let mut found = Vec::new();
            for i in 0..n {
                for k in i + 1..n {
                    if known[pair(n, i, k)] {
                        continue;
                    }
                    let candidates: Vec<usize> = (0..n)
                        .filter(|&m| {
                            m != i && m != k && known[pair(n, i, m)] && known[pair(n, m, k)]
                        })
                        .collect();
                    let slides = slide_lines[pair(n, i, k)].clone();
                    if candidates.len() + slides.len() >= 2 {
                        found.push(KennedyStep {
                            i,
                            k,
                            candidates,
                            slides,
                        });
                    }
                }
            }
            if found.is_empty() {
                break;
            }
            for s in &found {
                known[pair(n, s.i, s.k)] = true;
            }
            steps.extend(found);
        }
        KennedyPlan {
            n_bodies: n,
            primary,
            steps,
        }
    }

    /// The plan restricted to what the centres `pairs` need (the other steps are dropped).
    pub fn restricted_to(&self, pairs: &[(usize, usize)]) -> KennedyPlan {
        let n = self.n_bodies;
        let mut need = vec![false; n * n];
        for &(i, j) in pairs {
            need[pair(n, i, j)] = true;
        }
        // Walk the steps backwards: a needed centre needs its candidates' centres.
        for s in self.steps.iter().rev() {
            if need[pair(n, s.i, s.k)] {
                for &m in &s.candidates {
                    need[pair(n, s.i, m)] = true;
                    need[pair(n, m, s.k)] = true;
                }
            }
        }
        KennedyPlan {
            n_bodies: n,
            primary: self
                .primary
                .iter()
                .copied()
                .filter(|&(i, j, _)| need[pair(n, i, j)])
                .collect(),
            steps: self
                .steps
                .iter()
                .filter(|s| need[pair(n, s.i, s.k)])
                .cloned()
                .collect(),
        }
    }

    /// Whether the plan reaches the centre of (i, j).
    pub fn reaches(&self, i: usize, j: usize) -> bool {
        let (a, b) = (i.min(j), i.max(j));
        self.primary.iter().any(|&(x, y, _)| (x, y) == (a, b))
            || self.steps.iter().any(|s| (s.i, s.k) == (a, b))
    }
}

/// Kennedy and velocity centres of one mechanism, on reusable buffers.
#[derive(Debug, Clone)]
pub struct IcrSolver {
    /// The order in which Kennedy's theorem finds the centres.
    pub plan: KennedyPlan,
    base: Vec<(usize, usize)>,
    ground: usize,
    /// Normalised homogeneous centres (units of the length scale), per body pair.
    centres: Vec<Vec3>,
    known: Vec<bool>,
    /// d(centre)/dx for every pair, 3 x n_x row-major each (after `kennedy_with_jacobian`).
    jac: Vec<f64>,
    n_x: usize,
    line_a: Vec<f64>,
    line_b: Vec<f64>,
    raw: Vec<f64>,
    /// The plan's steps flattened: (pair of the centre found, range in `candidates`), and
    /// per candidate body m the pairs (i, m) and (m, k) of the line through them.
    flat_steps: Vec<(usize, std::ops::Range<usize>)>,
    /// Each candidate: (m, the two pairs, their joint points where primary); for a slide's
    /// line, m = [`SLIDE`] and the pairs hold the slide's index.
    flat_candidates: Vec<(usize, [usize; 2], [usize; 2])>,
    /// Each slide: (pin, guide points a and b).
    slides: Vec<(usize, usize, usize)>,
    /// The primary centres [`IcrSolver::kennedy`] stores, (pair, joint point): those asked for
    /// (every one for [`IcrSolver::new`]); the plan's steps read the others from the pose.
    primary_outputs: Vec<(usize, usize)>,
    /// The plan's other primary pairs, and whether they are marked known (after
    /// [`IcrSolver::kennedy_with_jacobian`], which stores them all).
    primary_internal: Vec<usize>,
    internal_known: bool,
    /// The plan for [`IcrSolver::kennedy_poses`]' lanes: per step, its two candidate lines'
    /// two centres each. None when a step has more than two candidates (ranked pose by pose).
    lane_steps: Option<Vec<[[Source; 2]; 2]>>,
    /// The steps' centres at LANES poses.
    lane_centres: Vec<V3<F64s>>,
    /// Where the pairs of the current [`IcrSolver::kennedy_poses`] call are read.
    lane_outputs: Vec<Option<Source>>,
}

/// Where the lanes kernel reads a centre: the joint point of a primary centre (from the
/// pose), or the result of an earlier step of the plan.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    Point(usize),
    Step(usize),
}

/// The step of the flattened plan that finds the centre of pair k, if any.
fn step_of(flat_steps: &[(usize, std::ops::Range<usize>)], k: usize) -> Option<Source> {
    flat_steps.iter().position(|s| s.0 == k).map(Source::Step)
}

/// Marks a candidate centre that is not a primary one (no joint point).
const NOT_PRIMARY: usize = usize::MAX;

/// Marks a candidate line that is a slide's normal, not a line through two centres.
const SLIDE: usize = usize::MAX;

/// The "point" of a primary centre at infinity, [`PRISMATIC`] + the index of the prismatic
/// pair's slide: the direction normal to its guide.
pub const PRISMATIC: usize = usize::MAX / 2;

/// Lines whose unit normals are closer than this are taken as one line.
const DEGENERATE: f64 = 1e-12;

impl IcrSolver {
    /// A solver for the centres of every pair of bodies.
    pub fn new(mech: &Mechanism) -> IcrSolver {
        Self::with_plan(mech, KennedyPlan::new(mech), None)
    }

    /// A solver that evaluates only what the centres `pairs` need (faster when few are asked);
    /// after [`IcrSolver::kennedy`] it answers for those pairs (None for a primary one not asked).
    pub fn for_pairs(mech: &Mechanism, pairs: &[(usize, usize)]) -> IcrSolver {
        Self::with_plan(
            mech,
            KennedyPlan::new(mech).restricted_to(pairs),
            Some(pairs),
        )
    }

    /// A solver on `plan` whose [`IcrSolver::kennedy`] answers for the centres `outputs`
    /// (None: every centre of the plan).
    fn with_plan(
        mech: &Mechanism,
        plan: KennedyPlan,
        outputs: Option<&[(usize, usize)]>,
    ) -> IcrSolver {
        let n = plan.n_bodies;
        // The joint point of a primary pair (NOT_PRIMARY for a secondary one).
        let point_of = |k: usize| {
            plan.primary
                .iter()
                .find(|&&(i, j, _)| pair(n, i, j) == k)
                .map_or(NOT_PRIMARY, |&(_, _, p)| p)
        };
        let mut flat_steps = Vec::with_capacity(plan.steps.len());
        let mut flat_candidates = Vec::new();
        for st in &plan.steps {
            let start = flat_candidates.len();
            flat_candidates.extend(st.candidates.iter().map(|&m| {
                let (a, b) = (pair(n, st.i, m), pair(n, m, st.k));
                (m, [a, b], [point_of(a), point_of(b)])
            }));
            flat_candidates.extend(
                st.slides
                    .iter()
                    .map(|&s| (SLIDE, [s, s], [NOT_PRIMARY, NOT_PRIMARY])),
            );
            flat_steps.push((pair(n, st.i, st.k), start..flat_candidates.len()));
        }
        let asked = |i: usize, j: usize| {
            outputs.is_none_or(|o| o.iter().any(|&(a, b)| pair(n, a, b) == pair(n, i, j)))
        };
        let (primary_outputs, primary_internal) =
            plan.primary
                .iter()
                .fold((Vec::new(), Vec::new()), |(mut o, mut int), &(i, j, p)| {
                    if asked(i, j) {
                        o.push((pair(n, i, j), p));
                    } else {
                        int.push(pair(n, i, j));
                    }
                    (o, int)
                });
        let source = |k: usize, p: usize| {
            if p != NOT_PRIMARY {
                Some(Source::Point(p))
            } else {
                step_of(&flat_steps, k)
            }
        };
        // With slides the centres are found pose by pose (slide lines and directions).
        let any_slide = !mech.slides.is_empty();
        let lane_steps = flat_steps
            .iter()
            .map(|(_, range)| match &flat_candidates[range.clone()] {
                [(_, pairs1, points1), (_, pairs2, points2)] => Some([
                    [
                        source(pairs1[0], points1[0])?,
                        source(pairs1[1], points1[1])?,
                    ],
                    [
                        source(pairs2[0], points2[0])?,
                        source(pairs2[1], points2[1])?,
                    ],
                ]),
                _ => None,
            })
            .collect::<Option<Vec<_>>>()
            .filter(|_| !any_slide);
        IcrSolver {
            lane_centres: vec![
                V3::new(F64s::splat(0.0), F64s::splat(0.0), F64s::splat(0.0));
                flat_steps.len()
            ],
            lane_steps,
            lane_outputs: Vec::new(),
            primary_outputs,
            primary_internal,
            internal_known: false,
            flat_steps,
            flat_candidates,
            slides: mech
                .slides
                .iter()
                .map(|s| (s.point, s.on.0, s.on.1))
                .collect(),
            base: (0..n).map(|b| mech.base_pair(b)).collect(),
            ground: mech.ground,
            plan,
            centres: vec![Vec3::zeros(); n * n],
            known: vec![false; n * n],
            jac: Vec::new(),
            n_x: mech.n_x(),
            line_a: vec![0.0; 3 * mech.n_x()],
            line_b: vec![0.0; 3 * mech.n_x()],
            raw: vec![0.0; 3 * mech.n_x()],
        }
    }

    /// The best-conditioned pair of candidate lines for step `s`: (c1, c2, centre), c1 and c2
    /// the two lines' places among the step's candidates, the centre unnormalised
    /// (homogeneous coordinates are defined up to scale). Lines and their meeting point are
    /// compared through squared norms, so no square root is taken: the conditioning of a pair
    /// is sin^2 of the angle between the lines, |l1 x l2|^2 / (|l1|^2 |l2|^2).
    ///
    /// With `pose` = (x, 1 / L), primary centres are read from the pose itself (as
    /// (x / L, y / L, 1), what [`IcrSolver::kennedy`] stores), not from memory; slides' lines
    /// are always read from the pose `at` = (x, 1 / L).
    #[inline(always)]
    fn best_lines(
        &self,
        step: usize,
        pose: Option<(&[f64], f64)>,
        at: (&[f64], f64),
    ) -> Option<(usize, usize, Vec3)> {
        let candidates = &self.flat_candidates[self.flat_steps[step].1.clone()];
        // The common case, two candidate lines: no ranking (and no division) needed.
        let best = if let [c1, c2] = candidates {
            let (l1, n1) = self.line(c1, pose, at);
            let (l2, n2) = self.line(c2, pose, at);
            let (c, distinct) = meet(l1, n1, l2, n2);
            (n1 > 0.0 && n2 > 0.0 && distinct).then_some((0, 1, c))
        } else {
            const MAX_LINES: usize = 6;
            let zero = V3::new(0.0, 0.0, 0.0);
            let mut lines = [(0usize, zero, 0.0f64); MAX_LINES];
            let mut len = 0;
            for (m, cand) in candidates.iter().enumerate() {
                let (l, n2) = self.line(cand, pose, at);
                if n2 > 0.0 {
                    lines[len] = (m, l, n2);
                    len += 1;
                    if len == MAX_LINES {
                        break;
                    }
                }
            }
            let mut best: Option<(f64, usize, usize, V3<f64>)> = None;
            for a in 0..len {
                for b in a + 1..len {
                    let c = lines[a].1.cross(lines[b].1);
                    let sin2 = c.norm_squared() / (lines[a].2 * lines[b].2);
                    if sin2 > DEGENERATE * DEGENERATE && best.is_none_or(|(bs, ..)| sin2 > bs) {
                        best = Some((sin2, lines[a].0, lines[b].0, c));
                    }
                }
            }
            best.map(|(_, m1, m2, c)| (m1, m2, c))
        };
        best.map(|(m1, m2, c)| (m1, m2, vec3(scale_pow2(c))))
    }

    /// The candidate line: through the centres of its pairs a and b, or a slide's normal at
    /// the pin (at pose `at`), and its squared norm; norm 0 when a centre is unknown or the two
    /// coincide (no line).
    #[inline(always)]
    fn line(
        &self,
        &(m, pairs, points): &(usize, [usize; 2], [usize; 2]),
        pose: Option<(&[f64], f64)>,
        (x, inv): (&[f64], f64),
    ) -> (V3<f64>, f64) {
        if m == SLIDE {
            let (l, _) = self.slide_line(pairs[0], x, inv);
            return (l, l.norm_squared());
        }
        let centre = |k: usize, p: usize| match pose {
            Some((x, _)) if p != NOT_PRIMARY && p >= PRISMATIC => {
                (v3(self.prismatic_direction(p - PRISMATIC, x).0), true)
            }
            Some((x, inv)) if p != NOT_PRIMARY => {
                (V3::new(x[2 * p] * inv, x[2 * p + 1] * inv, 1.0), true)
            }
            _ => (v3(self.centres[k]), self.known[k]),
        };
        let ((ca, ka), (cb, kb)) = (centre(pairs[0], points[0]), centre(pairs[1], points[1]));
        let (l, l2, distinct) = line_through(ca, cb);
        (l, if ka && kb && distinct { l2 } else { 0.0 })
    }

    /// The centre at infinity of prismatic pair s: (n, 0) with n = (-e_y, e_x) / |e| and
    /// e = x_b - x_a (normal to the guide), and d n / d e = (R90 - n u^T) / |e| with
    /// u = e / |e|, as [[dn_x/de_x, dn_x/de_y], [dn_y/de_x, dn_y/de_y]] (the third row is 0).
    #[inline(always)]
    fn prismatic_direction(&self, s: usize, x: &[f64]) -> (Vec3, [[f64; 2]; 2]) {
        let (_, a, b) = self.slides[s];
        let e = point(x, b) - point(x, a);
        let len = e.norm();
        let n = Vec2::new(-e.y, e.x) / len;
        let u = e / len;
        // R90 = [[0, -1], [1, 0]].
        let d = [
            [(0.0 - n.x * u.x) / len, (-1.0 - n.x * u.y) / len],
            [(1.0 - n.y * u.x) / len, (0.0 - n.y * u.y) / len],
        ];
        (Vec3::new(n.x, n.y, 0.0), d)
    }

    /// The normal to slide s's guide at its pin, l = (e_x, e_y, -e . p / L) in the scaled
    /// coordinates (x / L, y / L, 1) of the centres (e = x_b - x_a, p the pin), and its
    /// derivatives: d l / d x_b = -d l / d x_a = [[1, 0], [0, 1], [-p_x / L, -p_y / L]],
    /// d l_z / d x_p = -e / L.
    #[inline(always)]
    fn slide_line(&self, s: usize, x: &[f64], inv: f64) -> (V3<f64>, [Vec2; 2]) {
        let (p, a, b) = self.slides[s];
        let e = point(x, b) - point(x, a);
        let q = point(x, p) * inv;
        (V3::new(e.x, e.y, -(e.x * q.x + e.y * q.y)), [q, e * inv])
    }

    /// Like [`IcrSolver::kennedy`], and also the Jacobian of every normalised homogeneous centre
    /// with respect to the pose x (product rule through the cross products and normalisations).
    pub fn kennedy_with_jacobian(&mut self, x: &[f64], length: f64) {
        let n = self.plan.n_bodies;
        let nx = self.n_x;
        let stride = 3 * nx;
        self.jac.clear();
        self.jac.resize(n * n * stride, 0.0);
        self.known.fill(false);
        self.internal_known = true;
        for &(i, j, p) in &self.plan.primary {
            if p >= PRISMATIC {
                let s = p - PRISMATIC;
                let (_, a, b) = self.slides[s];
                let (h, d) = self.prismatic_direction(s, x);
                let k = pair(n, i, j);
                let row = &mut self.jac[k * stride..(k + 1) * stride];
                row.fill(0.0);
                for r in 0..2 {
                    for c in 0..2 {
                        row[r * nx + 2 * b + c] += d[r][c];
                        row[r * nx + 2 * a + c] -= d[r][c];
                    }
                }
                self.centres[k] = h;
                self.known[k] = true;
                continue;
            }
            let q = point(x, p) / length;
            let v = Vec3::new(q.x, q.y, 1.0);
            let k = pair(n, i, j);
            self.raw.fill(0.0);
            self.raw[2 * p] = 1.0 / length;
            self.raw[nx + 2 * p + 1] = 1.0 / length;
            self.centres[k] = normalise(
                v,
                &self.raw,
                &mut self.jac[k * stride..(k + 1) * stride],
                nx,
            );
            self.known[k] = true;
        }
        let inv = 1.0 / length;
        for si in 0..self.plan.steps.len() {
            let s = &self.plan.steps[si];
            let (si_i, si_k) = (s.i, s.k);
            let Some((c1, c2, _)) = self.best_lines(si, None, (x, inv)) else {
                continue;
            };
            let start = self.flat_steps[si].1.start;
            let mut lines = [Vec3::zeros(); 2];
            for (slot, c) in [c1, c2].into_iter().enumerate() {
                let (m, pairs, _) = self.flat_candidates[start + c];
                let l = if m == SLIDE {
                    let (l, [q, e]) = self.slide_line(pairs[0], x, inv);
                    let (p, a, b) = self.slides[pairs[0]];
                    self.raw.fill(0.0);
                    for (pt, sign) in [(b, 1.0), (a, -1.0)] {
                        self.raw[2 * pt] += sign;
                        self.raw[nx + 2 * pt + 1] += sign;
                        self.raw[2 * nx + 2 * pt] -= sign * q.x;
                        self.raw[2 * nx + 2 * pt + 1] -= sign * q.y;
                    }
                    self.raw[2 * nx + 2 * p] -= e.x;
                    self.raw[2 * nx + 2 * p + 1] -= e.y;
                    vec3(l)
                } else {
                    let (a, b) = (pair(n, si_i, m), pair(n, m, si_k));
                    let (ca, cb) = (self.centres[a], self.centres[b]);
                    cross_jacobian(
                        ca,
                        &self.jac[a * stride..(a + 1) * stride],
                        cb,
                        &self.jac[b * stride..(b + 1) * stride],
                        &mut self.raw,
                        nx,
                    );
                    ca.cross(&cb)
                };
                let out = if slot == 0 {
                    &mut self.line_a
                } else {
                    &mut self.line_b
                };
                let mut tmp = std::mem::take(out);
                lines[slot] = normalise(l, &self.raw, &mut tmp, nx);
                if slot == 0 {
                    self.line_a = tmp;
                } else {
                    self.line_b = tmp;
                }
            }
            let c = lines[0].cross(&lines[1]);
            cross_jacobian(
                lines[0],
                &self.line_a,
                lines[1],
                &self.line_b,
                &mut self.raw,
                nx,
            );
            let k = pair(n, si_i, si_k);
            self.centres[k] = normalise(
                c,
                &self.raw,
                &mut self.jac[k * stride..(k + 1) * stride],
                nx,
            );
            self.known[k] = true;
        }
    }

    /// The Jacobian (3 x n_x, row-major) of the homogeneous centre of (i, j) from the last
    /// [`IcrSolver::kennedy_with_jacobian`] call.
    pub fn kennedy_jacobian(&self, i: usize, j: usize) -> &[f64] {
        let k = pair(self.plan.n_bodies, i, j);
        let stride = 3 * self.n_x;
        &self.jac[k * stride..(k + 1) * stride]
    }

    /// Evaluates every centre the Kennedy plan reaches at pose `x` (length scale `length`).
    #[inline]
    pub fn kennedy(&mut self, x: &[f64], length: f64) {
        let inv = 1.0 / length;
        // Primary centres (x/L, y/L, 1), of order one: those asked for are stored, the steps
        // read the others from the pose; every secondary of the plan is written below before a
        // later step reads it.
        let (points, _) = x.as_chunks::<2>();
        for &(k, p) in &self.primary_outputs {
            if p >= PRISMATIC {
                self.centres[k] = self.prismatic_direction(p - PRISMATIC, x).0;
                self.known[k] = true;
                continue;
            }
            let q = points[p];
            self.centres[k] = Vec3::new(q[0] * inv, q[1] * inv, 1.0);
            self.known[k] = true;
        }
        if self.internal_known {
            for &k in &self.primary_internal {
                self.known[k] = false;
            }
            self.internal_known = false;
        }
        for si in 0..self.flat_steps.len() {
            let found = self
                .best_lines(si, Some((x, inv)), (x, inv))
                .map(|(_, _, c)| c);
            let k = self.flat_steps[si].0;
            self.known[k] = found.is_some();
            if let Some(c) = found {
                self.centres[k] = c;
            }
        }
    }

    /// The normalised homogeneous Kennedy centres (units of `length`) of `pairs` at every pose
    /// of `poses` (rows of n_x coordinates) into `out`: `out[k * pairs.len() + p]` (`out` holds
    /// one entry per pose and pair), None where not found. The same values, bit for bit, as
    /// [`IcrSolver::kennedy`] at each pose followed by [`IcrSolver::kennedy_homogeneous`]:
    /// computed four poses at a time by the same operations (the plan's steps with two
    /// candidate lines each, found in every lane), pose by pose where a line is degenerate in
    /// some lane or a step must rank more candidates. Afterwards the single-pose results
    /// ([`IcrSolver::kennedy_centre`]) are not defined.
    pub fn kennedy_poses(
        &mut self,
        poses: &[f64],
        length: f64,
        pairs: &[(usize, usize)],
        out: &mut [Option<Vec3>],
    ) {
        self.kennedy_poses_as::<true>(poses, length, pairs, out);
    }

    /// [`IcrSolver::kennedy_poses`] without the normalisation: the homogeneous centres as
    /// [`IcrSolver::kennedy`] stores them, bit for bit, so that [`Icr::from_homogeneous`] of
    /// each gives [`IcrSolver::kennedy_centre`] at its pose.
    pub fn kennedy_poses_stored(
        &mut self,
        poses: &[f64],
        length: f64,
        pairs: &[(usize, usize)],
        out: &mut [Option<Vec3>],
    ) {
        self.kennedy_poses_as::<false>(poses, length, pairs, out);
    }

    fn kennedy_poses_as<const NORMALISED: bool>(
        &mut self,
        poses: &[f64],
        length: f64,
        pairs: &[(usize, usize)],
        out: &mut [Option<Vec3>],
    ) {
        let (n_x, nb, np) = (self.n_x, self.plan.n_bodies, pairs.len());
        let n = poses.len() / n_x.max(1);
        assert_eq!(out.len(), n * np, "one output per pose and pair");
        if out.is_empty() {
            return;
        }
        // Where each pair is read: a primary centre only where [`IcrSolver::kennedy`] stores it.
        self.lane_outputs.clear();
        for &(i, j) in pairs {
            let k = pair(nb, i, j);
            let src = match self.primary_outputs.iter().find(|&&(q, _)| q == k) {
                Some(&(_, p)) => Some(Source::Point(p)),
                None => step_of(&self.flat_steps, k),
            };
            self.lane_outputs.push(src);
        }
        let inv = 1.0 / length;
        let steps = self.lane_steps.take();
        for start in (0..n).step_by(LANES) {
            let lanes = LANES.min(n - start);
            let found = steps.as_deref().is_some_and(|steps| {
                // The last block repeats its last pose in the lanes beyond the end.
                let rows: [&[f64]; LANES] = std::array::from_fn(|l| {
                    let k = (start + l).min(n - 1);
                    &poses[k * n_x..(k + 1) * n_x]
                });
                self.kennedy_lanes::<NORMALISED>(
                    steps,
                    &rows,
                    inv,
                    &mut out[start * np..(start + lanes) * np],
                )
            });
            if !found {
                for k in start..start + lanes {
                    self.kennedy(&poses[k * n_x..(k + 1) * n_x], length);
                    for (p, &(i, j)) in pairs.iter().enumerate() {
                        out[k * np + p] = match NORMALISED {
                            true => self.kennedy_homogeneous(i, j),
                            false => self.stored(pair(nb, i, j)),
                        };
                    }
                }
            }
        }
        self.lane_steps = steps;
    }

    /// The plan's `steps` at the LANES poses `rows` (1 / length scale `inv`), and the
    /// normalised centres of the current outputs into `out` (one row of outputs per pose, as
    /// many as `out` holds); false, with nothing written, when some step's lines are
    /// degenerate in some lane.
    #[inline(always)]
    fn kennedy_lanes<const NORMALISED: bool>(
        &mut self,
        steps: &[[[Source; 2]; 2]],
        rows: &[&[f64]; LANES],
        inv: f64,
        out: &mut [Option<Vec3>],
    ) -> bool {
        #[inline(always)]
        fn read(src: Source, rows: &[&[f64]; LANES], inv: f64, centres: &[V3<F64s>]) -> V3<F64s> {
            match src {
                Source::Point(p) => V3::new(
                    F64s(std::array::from_fn(|l| rows[l][2 * p] * inv)),
                    F64s(std::array::from_fn(|l| rows[l][2 * p + 1] * inv)),
                    F64s::splat(1.0),
                ),
                Source::Step(s) => centres[s],
            }
        }
        let read = |src: Source, centres: &[V3<F64s>]| read(src, rows, inv, centres);
        for (s, [[a1, b1], [a2, b2]]) in steps.iter().enumerate() {
            let centres = &self.lane_centres;
            let (l1, n1, d1) = line_through(read(*a1, centres), read(*b1, centres));
            let (l2, n2, d2) = line_through(read(*a2, centres), read(*b2, centres));
            let (c, d) = meet(l1, n1, l2, n2);
            if !F64s::all(F64s::and(F64s::and(d1, d2), d)) {
                return false;
            }
            self.lane_centres[s] = scale_pow2(c);
        }
        let np = self.lane_outputs.len();
        for (p, src) in self.lane_outputs.iter().enumerate() {
            let Some(src) = *src else {
                for row in out.chunks_exact_mut(np) {
                    row[p] = None;
                }
                continue;
            };
            let h = read(src, &self.lane_centres);
            let h = if NORMALISED { normalised(h) } else { h };
            for (l, row) in out.chunks_exact_mut(np).enumerate() {
                row[p] = Some(Vec3::new(h.x.0[l], h.y.0[l], h.z.0[l]));
            }
        }
        true
    }

    /// The Kennedy centre of (i, j) from the last [`IcrSolver::kennedy`] call, if found.
    pub fn kennedy_centre(&self, i: usize, j: usize, length: f64) -> Option<Icr> {
        self.stored(pair(self.plan.n_bodies, i, j))
            .map(|c| Icr::from_homogeneous(c, length))
    }

    /// The homogeneous centre of pair k from the last evaluation, if found.
    #[inline]
    fn stored(&self, k: usize) -> Option<Vec3> {
        self.known[k].then(|| self.centres[k])
    }

    /// Normalised homogeneous Kennedy centre of (i, j), in units of the length scale.
    #[inline]
    pub fn kennedy_homogeneous(&self, i: usize, j: usize) -> Option<Vec3> {
        self.stored(pair(self.plan.n_bodies, i, j))
            .map(|c| vec3(normalised(v3(c))))
    }

    /// Angular velocity per unit input of body b and the velocity of its base point.
    fn motion(&self, b: usize, x: &[f64], xdot: &[f64]) -> (f64, Vec2, Vec2) {
        if b == self.ground {
            return (0.0, Vec2::zeros(), Vec2::zeros());
        }
        let (p0, p1) = self.base[b];
        let e = point(x, p1) - point(x, p0);
        let edot = point(xdot, p1) - point(xdot, p0);
        (
            cross(e, edot) / e.norm_squared(),
            point(x, p0),
            point(xdot, p0),
        )
    }

    /// Normalised homogeneous velocity centre of body i relative to body j, in units of
    /// `length`; None when both bodies are at rest relative to each other.
    pub fn velocity_homogeneous(
        &self,
        i: usize,
        j: usize,
        x: &[f64],
        xdot: &[f64],
        length: f64,
    ) -> Option<Vec3> {
        let (wi, ai, vai) = self.motion(i, x, xdot);
        let (wj, aj, vaj) = self.motion(j, x, xdot);
        // Reference point: the base point of i; relative velocity there.
        let c = ai;
        let v = vai - (vaj + wj * perp(c - aj));
        let dw = wi - wj;
        // Velocity scale: the fastest point of the mechanism.
        let mut scale: f64 = 0.0;
        for p in xdot.chunks_exact(2) {
            scale = scale.max(p[0].abs()).max(p[1].abs());
        }
        let scale = scale / length + wi.abs().max(wj.abs());
        let vl = v / length;
        if vl.norm().max(dw.abs()) <= 1e-12 * scale {
            return None;
        }
        let cl = c / length;
        let pv = perp(vl);
        let h = Vec3::new(cl.x * dw + pv.x, cl.y * dw + pv.y, dw);
        Some(h / h.norm())
    }

    /// Velocity-analysis centre of body i relative to body j at pose x with velocity xdot.
    pub fn velocity_centre(&self, i: usize, j: usize, x: &[f64], xdot: &[f64], length: f64) -> Icr {
        self.velocity_homogeneous(i, j, x, xdot, length)
            .map_or(Icr::Undefined, |h| Icr::from_homogeneous(h, length))
    }

    /// The reported centre: Kennedy's where the plan reaches it, otherwise the velocity
    /// analysis (which needs `xdot`); Undefined when neither gives one.
    pub fn centre(&self, i: usize, j: usize, x: &[f64], xdot: Option<&[f64]>, length: f64) -> Icr {
        self.centre_from(self.kennedy_centre(i, j, length), i, j, x, xdot, length)
    }

    /// [`IcrSolver::centre`] given the Kennedy centre `kennedy` of (i, j) at pose x (from
    /// [`IcrSolver::kennedy_poses_stored`], say, through [`Icr::from_homogeneous`]).
    pub fn centre_from(
        &self,
        kennedy: Option<Icr>,
        i: usize,
        j: usize,
        x: &[f64],
        xdot: Option<&[f64]>,
        length: f64,
    ) -> Icr {
        match kennedy {
            Some(c) if c != Icr::Undefined => c,
            _ => xdot.map_or(Icr::Undefined, |v| self.velocity_centre(i, j, x, v, length)),
        }
    }
}

/// d(a x b) = da x b + a x db, column by column (Jacobians 3 x nx, row-major).
fn cross_jacobian(a: Vec3, ja: &[f64], b: Vec3, jb: &[f64], out: &mut [f64], nx: usize) {
    for c in 0..nx {
        let da = Vec3::new(ja[c], ja[nx + c], ja[2 * nx + c]);
        let db = Vec3::new(jb[c], jb[nx + c], jb[2 * nx + c]);
        let d = da.cross(&b) + a.cross(&db);
        out[c] = d.x;
        out[nx + c] = d.y;
        out[2 * nx + c] = d.z;
    }
}

/// v / |v| and its Jacobian (I - n n^T) / |v| * jv.
fn normalise(v: Vec3, jv: &[f64], out: &mut [f64], nx: usize) -> Vec3 {
    let norm = v.norm();
    let u = v / norm;
    for c in 0..nx {
        let d = Vec3::new(jv[c], jv[nx + c], jv[2 * nx + c]);
        let p = (d - u * u.dot(&d)) / norm;
        out[c] = p.x;
        out[nx + c] = p.y;
        out[2 * nx + c] = p.z;
    }
    u
}

/// The line a x b through the homogeneous points a and b, its squared norm, and whether the
/// points are distinct: |a x b|^2 > DEGENERATE^2 |a|^2 |b|^2.
#[inline(always)]
fn line_through<S: Real>(a: V3<S>, b: V3<S>) -> (V3<S>, S, S::Mask) {
    let l = a.cross(b);
    let l2 = l.norm_squared();
    let floor = S::splat(DEGENERATE * DEGENERATE) * a.norm_squared() * b.norm_squared();
    (l, l2, l2.greater(floor))
}

/// The meeting point l1 x l2 of two lines of squared norms n1 and n2, and whether the lines
/// are distinct: |l1 x l2|^2 > DEGENERATE^2 n1 n2 (sin^2 of their angle above DEGENERATE^2).
#[inline(always)]
fn meet<S: Real>(l1: V3<S>, n1: S, l2: V3<S>, n2: S) -> (V3<S>, S::Mask) {
    let c = l1.cross(l2);
    let floor = S::splat(DEGENERATE * DEGENERATE) * n1 * n2;
    (c, c.norm_squared().greater(floor))
}

/// c scaled by a power of two so that its largest component lies in [1, 2) (c itself when
/// that component is zero, subnormal or not finite): exact, and keeps magnitudes bounded
/// along deep plans.
#[inline(always)]
fn scale_pow2<S: Real>(c: V3<S>) -> V3<S> {
    c.scale(c.max_abs().binade_scale())
}

/// c / |c|.
#[inline(always)]
fn normalised<S: Real>(c: V3<S>) -> V3<S> {
    c.scale(S::divide(1.0, c.norm_squared().sqrt()))
}

#[inline(always)]
fn v3(c: Vec3) -> V3<f64> {
    V3::new(c.x, c.y, c.z)
}

#[inline(always)]
fn vec3(c: V3<f64>) -> Vec3 {
    Vec3::new(c.x, c.y, c.z)
}
