//! The synthesis objective F(z), its exact gradient, and a per-point report.
//!
//! F(z) = sum over target points of w * d^2 (assembled) or w * R^2 + mu * r / L^2 (not
//! assembled, r = 1/2 |Phi|^2 of the closest configuration), plus rho * sum max(0, g)^2 over the
//! constraints g <= 0 of the problem file.
//!
//! Gradient: at an assembled pose with term T(x), the pose depends on z through
//! Phi(q, x0, phi) = 0, so dq/dx0 = -Phi_q^-1 Phi_x0 and dq/dphi = -Phi_q^-1 Phi_phi. With the
//! adjoint lambda solving Phi_q^T lambda = dT/dq, dT/dx0 = (dT/dx)_fixed - Phi_x0^T lambda and
//! dT/dphi = -lambda^T Phi_phi; phi depends on z through the timing variables and, for absolute
//! inputs, through the initial driver angle. A centre's dT/dx comes from the Kennedy linear
//! systems differentiated in homogeneous coordinates. At a closest configuration (a stationary
//! point of r), the envelope theorem gives dr/dx0 = Phi_x0^T Phi and dr/dphi = Phi_phi^T Phi.

use crate::kinematics::icr::IcrSolver;
use crate::kinematics::sweep::{Sweep, Sweeper};
use crate::numeric::planar::{point, Vec2, Vec3};
use crate::synthesis::model::{Follows, InputModel, SynthesisProblem};
use crate::synthesis::targets::{
    add_frame_gradient, add_pair, frame_target, segment_angle, segment_rotation, wrap,
};

/// Smooth bounded squared distance between the homogeneous centre h (units of `length`) and
/// the target t: d^2 = R^2 |D|^2 / (R^2 h_w^2 + |D|^2) with D = L h_xy - h_w t, and its
/// gradient with respect to h. Equal to R^2 e^2 / (R^2 + e^2) for the Euclidean error e.
pub fn centre_distance2(h: Vec3, length: f64, t: Vec2, far: f64) -> (f64, Vec3) {
    let d = Vec2::new(length * h.x - h.z * t.x, length * h.y - h.z * t.y);
    let a = d.norm_squared();
    let b = far * far * h.z * h.z;
    let s = a + b;
    if s <= 0.0 {
        return (far * far, Vec3::zeros());
    }
    let d2 = far * far * a / s;
    let da = far * far * b / (s * s);
    let db = -far * far * a / (s * s);
    // a = |D|^2: da/dh_xy = 2 L D, da/dh_w = -2 D.t; b: db/dh_w = 2 R^2 h_w.
    let g = Vec3::new(
        da * 2.0 * length * d.x,
        da * 2.0 * length * d.y,
        da * (-2.0 * d.dot(&t)) + db * 2.0 * far * far * h.z,
    );
    (d2, g)
}

/// d (d^2) / d t of [`centre_distance2`]: -2 h_w D R^2 b / s^2 (the target moves D by -h_w).
pub fn centre_distance2_target_gradient(h: Vec3, length: f64, t: Vec2, far: f64) -> Vec2 {
    let d = Vec2::new(length * h.x - h.z * t.x, length * h.y - h.z * t.y);
    let a = d.norm_squared();
    let b = far * far * h.z * h.z;
    let s = a + b;
    if s <= 0.0 {
        return Vec2::zeros();
    }
    d * (-2.0 * h.z * far * far * b / (s * s))
}

/// The sample k of `range` with the least value `f(k)` (samples where `f` gives None are
/// skipped; the first of equal values wins), and that value.
pub(crate) fn nearest_sample(
    range: std::ops::Range<usize>,
    mut f: impl FnMut(usize) -> Option<f64>,
) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for k in range {
        if let Some(v) = f(k) {
            if best.is_none_or(|(b, _)| v < b) {
                best = Some((v, k));
            }
        }
    }
    best
}

/// What one target point achieved, for reports.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// The target point (zero for an angle target).
    pub target: Vec2,
    /// Whether the target has a point (all kinds but angle).
    pub has_position: bool,
    /// The target angle of a pose or angle target, radians.
    pub target_angle: Option<f64>,
    /// The achieved angle (None where not assembled).
    pub achieved_angle: Option<f64>,
    /// Achieved less target angle, wrapped into (-pi, pi].
    pub angle_error: Option<f64>,
    /// Input phi (radians) at which it was matched.
    pub phi: f64,
    /// The achieved point (None when not assembled, or the centre is at infinity).
    pub achieved: Option<Vec2>,
    /// Euclidean error (None when not assembled or at infinity).
    pub error: Option<f64>,
    /// Whether the design assembles at that input.
    pub assembled: bool,
}

/// Evaluates designs of one synthesis problem on its own reusable buffers.
pub struct Evaluator<'a> {
    /// The problem evaluated.
    pub problem: &'a SynthesisProblem,
    pub(crate) sweeper: Sweeper,
    pub(crate) icr: IcrSolver,
    pub(crate) x0: Vec<f64>,
    /// The design's initial coordinates before the pins of slides are placed on their
    /// guides (what the chain rule through the placement reads).
    pub(crate) x0_raw: Vec<f64>,
    pub(crate) phis: Vec<f64>,
    pub(crate) starts: Vec<usize>,
    pub(crate) sweep: Sweep,
    /// Per sweep entry of a centre target, its normalised homogeneous Kennedy centre (units
    /// of the length scale; None where not found), from [`IcrSolver::kennedy_poses`] after
    /// each sweep; None for path targets.
    pub(crate) centres: Vec<Option<Vec3>>,
    pub(crate) gx: Vec<f64>,
    /// Explicit dT/dx0 of a term that depends on the initial pose itself (a centre in a moving
    /// frame, a rotation from the initial pose); consumed (and cleared) by the adjoint.
    pub(crate) gx0: Vec<f64>,
    pub(crate) dx0: Vec<f64>,
    pub(crate) dphi: Vec<f64>,
    /// Objective evaluations so far.
    pub evaluations: u64,
    /// Gradient evaluations so far.
    pub gradients: u64,
    pub(crate) exhausted_before: u64,
    /// Residual-vector workspace: a Jacobian row, pose-condition entries and their scratch.
    pub(crate) row: Vec<f64>,
    pub(crate) tbuf: Vec<f64>,
    pub(crate) tscratch: Vec<f64>,
    /// Whether the evaluation in progress is of the penalized F (the constraints enter as
    /// penalties) or of f (SQP's objective, constraints apart); set by each entry point.
    pub(crate) penalize: bool,
}

impl<'a> Evaluator<'a> {
    /// An evaluator with buffers sized for `problem`.
    pub fn new(problem: &'a SynthesisProblem) -> Evaluator<'a> {
        let mech = &problem.mech;
        let nx = mech.n_x();
        Evaluator {
            problem,
            sweeper: Sweeper::new(mech),
            icr: IcrSolver::for_pairs(
                mech,
                &problem
                    .targets
                    .iter()
                    .filter_map(|t| match t.follows {
                        Follows::Icr {
                            body, relative_to, ..
                        } => Some((body, relative_to)),
                        _ => None,
                    })
                    .collect::<Vec<_>>(),
            ),
            x0: vec![0.0; nx],
            x0_raw: vec![0.0; nx],
            phis: Vec::new(),
            starts: Vec::new(),
            sweep: Sweep::default(),
            centres: Vec::new(),
            gx: vec![0.0; nx],
            gx0: vec![0.0; nx],
            dx0: vec![0.0; nx],
            dphi: Vec::new(),
            evaluations: 0,
            gradients: 0,
            exhausted_before: 0,
            row: vec![0.0; problem.n()],
            tbuf: vec![0.0; problem.constraints.pose_conditions.len()],
            tscratch: vec![0.0; problem.constraints.pose_conditions.len()],
            penalize: true,
        }
    }

    /// Sweeps design z over every input its targets need.
    pub(crate) fn run(&mut self, z: &[f64]) -> f64 {
        let p = self.problem;
        p.design_coordinates(z, &mut self.x0_raw);
        self.x0.copy_from_slice(&self.x0_raw);
        p.place_pins(&mut self.x0);
        let (theta0, _) = p.driver_angle(&self.x0);
        self.phis.clear();
        self.starts.clear();
        for t in 0..p.targets.len() {
            self.starts.push(self.phis.len());
            p.target_inputs(t, z, theta0, &mut self.phis);
        }
        self.starts.push(self.phis.len());
        self.sweeper.set_design(&self.x0);
        self.exhausted_before = self.sweeper.solver.lm_exhausted;
        self.sweeper.run(&self.phis, &mut self.sweep);
        self.centres.clear();
        self.centres.resize(self.phis.len(), None);
        let (nx, length) = (self.sweep.n_x, self.sweeper.solver.length);
        for (t, tg) in p.targets.iter().enumerate() {
            if tg.points.is_empty() {
                continue; // assembly only: no centre is compared there
            }
            if let Follows::Icr {
                body, relative_to, ..
            } = tg.follows
            {
                let (s0, s1) = (self.starts[t], self.starts[t + 1]);
                self.icr.kennedy_poses(
                    &self.sweep.x[s0 * nx..s1 * nx],
                    length,
                    &[(body, relative_to)],
                    &mut self.centres[s0..s1],
                );
            }
        }
        theta0
    }

    /// The penalized objective F(z) = f(z) + P(g(z)) (the value every optimizer ranks by).
    pub fn objective(&mut self, z: &[f64]) -> f64 {
        self.evaluate(z, None, true)
    }

    /// F(z) and its gradient (written into `grad`).
    pub fn objective_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        self.evaluate(z, Some(grad), true)
    }

    /// Term of point i of target t at sweep entry k and its pose gradient (added into `gx`,
    /// an explicit initial-pose gradient into `gx0`, if wanted); None when the design is not
    /// assembled there.
    pub(crate) fn point_term(&mut self, t: usize, k: usize, i: usize, want: bool) -> Option<f64> {
        let p = self.problem;
        if !self.sweep.assembled[k] {
            return None;
        }
        let tg = &p.targets[t];
        let target = tg.points[i];
        let x = &self.sweep.x[k * self.sweep.n_x..(k + 1) * self.sweep.n_x];
        let far = p.far_distance;
        let w = tg.weight;
        match tg.follows {
            Follows::Path { point: pi } => {
                let e = point(x, pi) - target;
                if want {
                    self.gx[2 * pi] += w * 2.0 * e.x;
                    self.gx[2 * pi + 1] += w * 2.0 * e.y;
                }
                Some(w * e.norm_squared())
            }
            Follows::Icr {
                body,
                relative_to,
                frame,
            } => {
                let length = self.sweeper.solver.length;
                let h = if want {
                    self.icr.kennedy_with_jacobian(x, length);
                    self.icr.kennedy_homogeneous(body, relative_to)
                } else {
                    self.centres[k]
                };
                let Some(h) = h else {
                    return Some(w * far * far);
                };
                // A centre in a moving frame: the target carried into the ground.
                let carried = frame.map(|f| {
                    let pair = p.mech.base_pair(f);
                    (pair, frame_target(x, &self.x0, pair.0, pair.1, target))
                });
                let tt = carried.map_or(target, |(_, (tt, _))| tt);
                let (d2, gh) = centre_distance2(h, length, tt, far);
                if want {
                    let jac = self.icr.kennedy_jacobian(body, relative_to);
                    let nx = self.gx.len();
                    for c in 0..nx {
                        self.gx[c] +=
                            w * (gh.x * jac[c] + gh.y * jac[nx + c] + gh.z * jac[2 * nx + c]);
                    }
                    if let Some((pair, (_, mult))) = carried {
                        let gt = centre_distance2_target_gradient(h, length, tt, far);
                        add_frame_gradient(&mut self.gx, &mut self.gx0, pair, mult, gt, w);
                    }
                }
                Some(w * d2)
            }
            Follows::Pose {
                point: pi,
                a,
                b,
                length,
            } => {
                let e = point(x, pi) - target;
                let (theta, dtheta) = segment_angle(x, a, b);
                let da = wrap(theta - tg.angles[i]);
                let l2 = length * length;
                if want {
                    self.gx[2 * pi] += w * 2.0 * e.x;
                    self.gx[2 * pi + 1] += w * 2.0 * e.y;
                    add_pair(&mut self.gx, a, b, dtheta, w * l2 * 2.0 * da);
                }
                Some(w * (e.norm_squared() + l2 * da * da))
            }
            Follows::Angle { a, b, length } => {
                let (theta, de, de0) = segment_rotation(x, &self.x0, a, b);
                let da = wrap(theta - tg.angles[i]);
                let l2 = length * length;
                if want {
                    add_pair(&mut self.gx, a, b, de, w * l2 * 2.0 * da);
                    add_pair(&mut self.gx0, a, b, de0, w * l2 * 2.0 * da);
                }
                Some(w * l2 * da * da)
            }
        }
    }

    /// Penalty of the pose conditions (transmission window, dyad clearance) at sweep entry k
    /// (assembled), rho sum max(0, g)^2, gradient into `gx`.
    pub(crate) fn pose_condition_term(&mut self, k: usize, want: bool) -> f64 {
        let p = self.problem;
        if !self.penalize {
            return 0.0; // constraints of SQP's, not part of F
        }
        let x = &self.sweep.x[k * self.sweep.n_x..(k + 1) * self.sweep.n_x];
        let rho = p.constraint_weight;
        let mut f = 0.0;
        for c in &p.constraints.pose_conditions {
            let (viol, g) = c.value(x);
            if viol > 0.0 {
                f += rho * viol * viol;
                if want {
                    for (pt, gv) in g {
                        self.gx[2 * pt] += rho * 2.0 * viol * gv.x;
                        self.gx[2 * pt + 1] += rho * 2.0 * viol * gv.y;
                    }
                }
            }
        }
        f
    }

    /// Adds the total derivative of a pose term with pose gradient `gx` (consumed) at
    /// assembled entry k into `dx0` and returns dT/dphi (see [`Sweeper::pose_gradient`]).
    pub(crate) fn adjoint(&mut self, k: usize) -> f64 {
        let nx = self.sweep.n_x;
        let phi = self.sweep.phi[k];
        let x = &self.sweep.x[k * nx..(k + 1) * nx];
        let dphi = self
            .sweeper
            .pose_gradient(x, phi, &mut self.gx, &mut self.dx0);
        if dphi.is_some() {
            for (d, g) in self.dx0.iter_mut().zip(&self.gx0) {
                *d += g;
            }
        }
        self.gx0.fill(0.0);
        dphi.unwrap_or(0.0) // singular pose: no sensitivity (measure zero)
    }

    /// Adds the derivative of `scale * 1/2 |Phi|^2` at (non-assembled) entry k into `dx0`;
    /// returns its phi derivative.
    pub(crate) fn penalty_gradient(&mut self, k: usize, scale: f64) -> f64 {
        let nx = self.sweep.n_x;
        let phi = self.sweep.phi[k];
        let x = &self.sweep.x[k * nx..(k + 1) * nx];
        self.sweeper.residual_gradient(x, phi, scale, &mut self.dx0)
    }

    /// F(z) (`penalize`) or f(z), and its gradient if asked.
    pub(crate) fn evaluate(&mut self, z: &[f64], grad: Option<&mut [f64]>, penalize: bool) -> f64 {
        self.penalize = penalize;
        let p = self.problem;
        let want = grad.is_some();
        self.evaluations += 1;
        if want {
            self.gradients += 1;
        }
        self.run(z);
        self.dx0.fill(0.0);
        self.dphi.clear();
        self.dphi.resize(self.phis.len(), 0.0);
        let pen = p.penalty_weight / (p.length * p.length);
        let far2 = p.far_distance * p.far_distance;
        let mut f = 0.0;
        for t in 0..p.targets.len() {
            let tg = &p.targets[t];
            let (s0, s1) = (self.starts[t], self.starts[t + 1]);
            match &tg.inputs {
                InputModel::Nearest { .. } | InputModel::Between { .. } => {
                    for i in 0..tg.points.len() {
                        let best = nearest_sample(s0..s1, |k| self.point_term(t, k, i, false));
                        match best {
                            Some((v, k)) => {
                                f += v;
                                if want {
                                    self.gx.fill(0.0);
                                    self.point_term(t, k, i, true);
                                    self.adjoint(k);
                                }
                            }
                            None => f += tg.weight * far2,
                        }
                    }
                    // Every swept input (a grid fixed in phi, or samples that move with the
                    // inputs they lie between): the assembly penalty and the pose conditions.
                    for k in s0..s1 {
                        if self.sweep.assembled[k] {
                            if !tg.has_pose_conditions() {
                                continue;
                            }
                            let term = self.pose_condition_term(k, false);
                            f += term;
                            if want && term > 0.0 {
                                self.gx.fill(0.0);
                                self.pose_condition_term(k, true);
                                self.dphi[k] += self.adjoint(k);
                            }
                        } else {
                            f += pen * self.sweep.residual[k];
                            if want {
                                self.dphi[k] += self.penalty_gradient(k, pen);
                            }
                        }
                    }
                }
                _ => {
                    for (i, k) in (s0..s1).enumerate() {
                        if want {
                            self.gx.fill(0.0);
                        }
                        match self.point_term(t, k, i, want) {
                            Some(v) => {
                                f += v + self.pose_condition_term(k, want);
                                if want {
                                    self.dphi[k] += self.adjoint(k);
                                }
                            }
                            None => {
                                f += tg.weight * far2 + pen * self.sweep.residual[k];
                                if want {
                                    self.dphi[k] += self.penalty_gradient(k, pen);
                                }
                            }
                        }
                    }
                }
            }
        }
        // Geometric constraints on x0.
        let rho = p.constraint_weight;
        let x0 = std::mem::take(&mut self.x0);
        let dx0 = &mut self.dx0;
        let geometric = self.penalize;
        p.geometric_constraints(&x0, |g, grad_g, _| {
            if geometric && g > 0.0 {
                f += rho * g * g;
                if want {
                    for &(c, v) in grad_g {
                        dx0[c] += rho * 2.0 * g * v;
                    }
                }
            }
        });
        if let Some(grad) = grad {
            // Chain phi derivatives into timing variables and the initial driver angle.
            grad.fill(0.0);
            for t in 0..p.targets.len() {
                for (i, k) in (self.starts[t]..self.starts[t + 1]).enumerate() {
                    p.chain_input(t, i, self.dphi[k], &x0, &mut self.dx0, grad);
                }
            }
            p.chain_coordinates(&self.dx0, grad, &self.x0_raw);
        }
        self.x0 = x0;
        if f.is_finite() {
            f
        } else {
            f64::MAX
        }
    }

    /// Evaluates z and reports every target point (allocates; for results, not for search).
    pub fn report(&mut self, z: &[f64]) -> (f64, Vec<Vec<PointResult>>) {
        let f = self.objective(z);
        let p = self.problem;
        let length = self.sweeper.solver.length;
        let mut out = Vec::new();
        for (t, tg) in p.targets.iter().enumerate() {
            let (s0, s1) = (self.starts[t], self.starts[t + 1]);
            let mut rows = Vec::new();
            for (i, &tp) in tg.points.iter().enumerate() {
                let k = match tg.inputs {
                    InputModel::Nearest { .. } => {
                        nearest_sample(s0..s1, |k| self.point_term(t, k, i, false))
                            .map_or(s0, |(_, k)| k)
                    }
                    _ => s0 + i,
                };
                let a = self.achieved(tg.follows, k, length);
                let angle = self.achieved_angle(tg.follows, k);
                let target_angle = tg.angles.get(i).copied();
                rows.push(PointResult {
                    target: tp,
                    has_position: tg.follows.has_position(),
                    target_angle,
                    achieved_angle: angle,
                    angle_error: angle.zip(target_angle).map(|(a, t)| wrap(a - t)),
                    phi: self.sweep.phi[k],
                    achieved: a,
                    error: a.map(|a| (a - tp).norm()),
                    assembled: self.sweep.assembled[k],
                });
            }
            out.push(rows);
        }
        (f, out)
    }

    /// Trajectory of target t's quantity over `phis` for design z (plots): None where not
    /// assembled or at infinity (or for an angle target, which has no point).
    pub fn trajectory(&mut self, z: &[f64], t: usize, phis: &[f64]) -> Vec<Option<Vec2>> {
        let p = self.problem;
        p.initial_coordinates(z, &mut self.x0);
        self.sweeper.set_design(&self.x0);
        self.sweeper.run(phis, &mut self.sweep);
        let length = self.sweeper.solver.length;
        (0..phis.len())
            .map(|k| self.achieved(p.targets[t].follows, k, length))
            .collect()
    }

    /// The point or centre `follows` names at sweep entry k (a centre in its frame); None
    /// where not assembled, at infinity or for an angle target.
    fn achieved(&mut self, follows: Follows, k: usize, length: f64) -> Option<Vec2> {
        if !self.sweep.assembled[k] {
            return None;
        }
        let x = self.sweep.pose(k);
        match follows {
            Follows::Path { point: pi } | Follows::Pose { point: pi, .. } => Some(point(x, pi)),
            Follows::Icr {
                body,
                relative_to,
                frame,
            } => {
                self.icr.kennedy(x, length);
                let c = self.icr.kennedy_centre(body, relative_to, length)?;
                let c = match frame {
                    Some(f) => crate::analysis::in_frame(&self.problem.mech, f, &self.x0, x, c),
                    None => c,
                };
                c.finite()
            }
            Follows::Angle { .. } => None,
        }
    }

    /// The angle a pose or angle target follows at sweep entry k (radians; None where not
    /// assembled or for the other kinds).
    fn achieved_angle(&self, follows: Follows, k: usize) -> Option<f64> {
        if !self.sweep.assembled[k] {
            return None;
        }
        let x = self.sweep.pose(k);
        match follows {
            Follows::Pose { a, b, .. } => Some(segment_angle(x, a, b).0),
            Follows::Angle { a, b, .. } => Some(segment_rotation(x, &self.x0, a, b).0),
            _ => None,
        }
    }

    /// Least and greatest travel of a slide's pin (pin, a, b) along its guide over the
    /// assembled entries of the last sweep, from its place at the initial pose `x0`: s =
    /// (p - a) . e / |e| less its initial value; None without assembled entries.
    pub(crate) fn slide_travel(
        &self,
        (p, a, b): (usize, usize, usize),
        x0: &[f64],
    ) -> Option<(f64, f64)> {
        let at = |x: &[f64]| crate::analysis::slide_position(x, (p, a, b));
        let s0 = at(x0);
        (0..self.sweep.len())
            .filter(|&k| self.sweep.assembled[k])
            .map(|k| at(self.sweep.pose(k)) - s0)
            .fold(None, |r: Option<(f64, f64)>, s| {
                Some(r.map_or((s, s), |(lo, hi)| (lo.min(s), hi.max(s))))
            })
    }

    /// Smallest and largest transmission angle (radians) at `joints` over the assembled
    /// entries of the last sweep; None without joints or assembled entries.
    pub(crate) fn transmission_range(
        &self,
        joints: &[crate::kinematics::motion::TransmissionAt],
    ) -> Option<(f64, f64)> {
        let mut range: Option<(f64, f64)> = None;
        for k in 0..self.sweep.len() {
            if !self.sweep.assembled[k] {
                continue;
            }
            for at in joints {
                let mu = at.cos(self.sweep.pose(k)).0.clamp(-1.0, 1.0).acos();
                range = Some(range.map_or((mu, mu), |(lo, hi)| (lo.min(mu), hi.max(mu))));
            }
        }
        range
    }

    /// Shortest and longest distance |x_j - x_i| over the assembled inputs of the last
    /// evaluation (an actuator's length range); None where none assembles.
    pub(crate) fn length_range(&self, i: usize, j: usize) -> Option<(f64, f64)> {
        let mut range: Option<(f64, f64)> = None;
        for k in 0..self.sweep.len() {
            if !self.sweep.assembled[k] {
                continue;
            }
            let x = self.sweep.pose(k);
            let l = (point(x, j) - point(x, i)).norm();
            range = Some(range.map_or((l, l), |(lo, hi)| (lo.min(l), hi.max(l))));
        }
        range
    }

    /// Statistics of the position solver's Levenberg-Marquardt over this evaluator's life:
    /// (calls, iterations, calls that ran out of iterations).
    pub fn lm_statistics(&self) -> (u64, u64, u64) {
        let s = &self.sweeper.solver;
        (s.lm_calls, s.lm_iterations, s.lm_exhausted)
    }

    /// Whether every closest configuration of the last evaluation was converged (so the
    /// penalty gradient Phi_x0^T Phi is exact); false when one ran out of iterations.
    pub fn closest_converged(&self) -> bool {
        self.sweeper.solver.lm_exhausted == self.exhausted_before
    }
}

#[cfg(test)]
mod tests {
    use super::nearest_sample;

    #[test]
    fn the_nearest_sample_is_the_least_value_the_first_of_equals_skipping_none() {
        let values = [Some(3.0), None, Some(1.0), Some(2.0), Some(1.0), None];
        assert_eq!(nearest_sample(0..6, |k| values[k]), Some((1.0, 2)));
        // Within a sub-range, and the least value last.
        assert_eq!(nearest_sample(3..5, |k| values[k]), Some((1.0, 4)));
        assert_eq!(nearest_sample(0..2, |k| values[k]), Some((3.0, 0)));
        assert_eq!(nearest_sample(5..6, |k| values[k]), None);
        assert_eq!(nearest_sample(0..0, |k| values[k]), None);
    }
}
