//! The objective as a residual vector, F(z) = |r(z)|^2, with its Jacobian dr/dz (for
//! Gauss-Newton and Levenberg-Marquardt type optimizers), and the geometric constraints
//! g(z) <= 0 with their Jacobian (for SQP).
//!
//! Layout of r, per target: for every target point its entries, sqrt(w) (achieved - target)
//! (a centre uses the bounded error sqrt(w) R D / s, D = L h_xy - h_w t, s^2 = R^2 h_w^2 + |D|^2,
//! whose square is the bounded distance; a pose adds sqrt(w) l (theta - theta_t); an angle
//! target has that one entry) or, where the design does not assemble,
//! (sqrt(w R^2 + mu r / L^2), 0, ...); then one entry per pose condition (transmission window,
//! dyad clearance) and input.
//! A target without timing (`none`) has two entries per target point (its nearest sample) and,
//! per swept input, one penalty entry and the pose-condition entries; the samples of the motion
//! between target inputs have one penalty entry each. Last come the geometric
//! constraints, sqrt(rho) max(0, g).

use crate::numeric::planar::{point, Vec2, Vec3};
use crate::synthesis::model::{Follows, InputModel};
use crate::synthesis::objective::{nearest_sample, Evaluator};
use crate::synthesis::targets::{
    add_frame_gradient, add_pair, frame_target, segment_angle, segment_rotation, wrap,
};

/// What one entry of a residual vector r(z) measures ([`crate::synthesis::SynthesisProblem::residual_layout`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ResidualEntry {
    /// The target it belongs to (0-based); None for a geometric constraint.
    pub target: Option<usize>,
    /// The target point it measures (0-based); None for entries of a swept input.
    pub point: Option<usize>,
    /// The input it is evaluated at, as the index of the target's inputs (for a target with
    /// timing, that of its point; for one without, the swept input); None where the input is
    /// the target point's nearest sample, found anew at every evaluation, or there is none.
    pub input: Option<usize>,
    /// What it measures.
    pub kind: ResidualKind,
}

/// The kinds of residual entries, in the units of the problem (sqrt(w) times a length).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ResidualKind {
    /// sqrt(w) (achieved - target) along x; for a centre, the bounded error
    /// sqrt(w) R D_x / s (see the module's documentation: within a share (d / R)^2 / 2 of
    /// sqrt(w) times the distance d along x, for R the far distance). Where the design does not
    /// assemble at the input, the assembly penalty sqrt(w R^2 + mu r / L^2).
    X,
    /// The same along y (0 where the design does not assemble at the input).
    Y,
    /// sqrt(w) l (theta - theta_t): a segment's angle error times the target's length scale
    /// (the assembly penalty in its place, for an angle target, where the design does not
    /// assemble).
    Angle,
    /// A swept input's assembly penalty sqrt(mu r / L^2) (0 where it assembles).
    Assembly,
    /// A pose condition at the input, sqrt(rho) max(0, g), named as in reports.
    PoseCondition(String),
    /// A geometric constraint, sqrt(rho) max(0, g), named as in reports.
    Geometric(String),
}

impl crate::synthesis::SynthesisProblem {
    /// What each entry of the residual vector of F (`penalize`: with the pose-condition and
    /// geometric-constraint entries, as least-squares optimizers and Python's `residuals` see
    /// it) or of f measures, in the vector's order.
    pub fn residual_layout(&self, penalize: bool) -> Vec<ResidualEntry> {
        let conditions: Vec<String> = if penalize {
            self.constraints
                .pose_conditions
                .iter()
                .map(|c| c.name(&self.mech))
                .collect()
        } else {
            Vec::new()
        };
        let mut out = Vec::new();
        let mut put = |target: Option<usize>, point, input, kind| {
            out.push(ResidualEntry {
                target,
                point,
                input,
                kind,
            })
        };
        for (t, tg) in self.targets.iter().enumerate() {
            let kinds: &[ResidualKind] = match tg.follows {
                Follows::Path { .. } | Follows::Icr { .. } => &[ResidualKind::X, ResidualKind::Y],
                Follows::Pose { .. } => &[ResidualKind::X, ResidualKind::Y, ResidualKind::Angle],
                Follows::Angle { .. } => &[ResidualKind::Angle],
            };
            let swept = match &tg.inputs {
                InputModel::Nearest { grid } => Some(grid.len()),
                InputModel::Between { at, .. } => Some(at.len()),
                _ => None,
            };
            for i in 0..tg.points.len() {
                let input = swept.is_none().then_some(i);
                for kind in kinds {
                    put(Some(t), Some(i), input, kind.clone());
                }
                if swept.is_none() {
                    for c in &conditions {
                        put(
                            Some(t),
                            Some(i),
                            input,
                            ResidualKind::PoseCondition(c.clone()),
                        );
                    }
                }
            }
            if let Some(n) = swept {
                for k in 0..n {
                    put(Some(t), None, Some(k), ResidualKind::Assembly);
                    if tg.has_pose_conditions() {
                        for c in &conditions {
                            put(
                                Some(t),
                                None,
                                Some(k),
                                ResidualKind::PoseCondition(c.clone()),
                            );
                        }
                    }
                }
            }
        }
        if penalize {
            self.geometric_constraints(&self.x0_base, |_, _, what| {
                put(
                    None,
                    None,
                    None,
                    ResidualKind::Geometric(self.geometric_name(what)),
                )
            });
        }
        out
    }
}

/// 1/2 |Phi|^2 below this share of L^4 (the square of the position solver's assembly
/// tolerance, |Phi| <= 1e-10 L^2) counts as zero in the residual vector: such a pose closes
/// the loops, on another assembly mode.
const RESIDUAL_ROUND_OFF: f64 = 1e-20;

impl Evaluator<'_> {
    /// Number of pose conditions per input (two per transmission joint, one per dyad
    /// clearance).
    fn n_pose_conditions(&self) -> usize {
        self.problem.constraints.pose_conditions.len()
    }

    /// Transmission entries per input in the residual vector of F (none in that of f, where
    /// they are constraints).
    fn n_pose_entries(&self, penalize: bool) -> usize {
        if penalize {
            self.n_pose_conditions()
        } else {
            0
        }
    }

    /// Number of geometric constraints.
    fn n_geometric(&self) -> usize {
        let mut n = 0;
        self.problem
            .geometric_constraints(&self.problem.x0_base, |_, _, _| n += 1);
        n
    }

    /// Number of constraints g(z) <= 0: the geometric ones and the pose conditions at every
    /// input of the targets that have them.
    pub(crate) fn constraint_count(&self) -> usize {
        let inputs: usize = self
            .problem
            .targets
            .iter()
            .filter(|t| t.has_pose_conditions())
            .map(|t| t.n_inputs())
            .sum();
        self.n_geometric() + self.n_pose_conditions() * inputs
    }

    /// Length m of the residual vector of F (`penalize`) or f.
    pub(crate) fn residual_len(&self, penalize: bool) -> usize {
        let nt = self.n_pose_entries(penalize);
        let mut m = 0;
        for t in &self.problem.targets {
            m += t.follows.entries() * t.points.len();
            m += match &t.inputs {
                InputModel::Nearest { grid } => grid.len() * (1 + nt),
                InputModel::Between { at, .. } => at.len(),
                _ => t.points.len() * nt,
            };
        }
        m + if penalize { self.n_geometric() } else { 0 }
    }

    /// Turns dT/dx0 (in `dx0`) and dT/dphi of input i of target t into the row dT/dz.
    fn chain_to_design(&mut self, t: usize, i: usize, dphi: f64, row: &mut [f64]) {
        let p = self.problem;
        row.fill(0.0);
        p.chain_input(t, i, dphi, &self.x0, &mut self.dx0, row);
        p.chain_coordinates(&self.dx0, row, &self.x0_raw);
    }

    /// Row of a pose scalar whose pose gradient is in `gx`, at assembled entry k.
    fn pose_row(&mut self, t: usize, i: usize, k: usize, row: &mut [f64]) {
        self.dx0.fill(0.0);
        let dphi = self.adjoint(k);
        self.chain_to_design(t, i, dphi, row);
    }

    /// sqrt(base + scale 1/2|Phi|^2) at non-assembled entry k, and its row.
    fn penalty_entry(
        &mut self,
        t: usize,
        i: usize,
        k: usize,
        base: f64,
        scale: f64,
        row: Option<&mut [f64]>,
    ) -> f64 {
        // A residual at round-off (an exact pose of another assembly mode) is zero: its
        // square root has no derivative there.
        let res = self.sweep.residual[k];
        let res = if res <= RESIDUAL_ROUND_OFF * self.problem.length.powi(4) {
            0.0
        } else {
            res
        };
        let a = base + scale * res;
        let r = a.max(0.0).sqrt();
        if let Some(row) = row {
            self.dx0.fill(0.0);
            let dphi = self.penalty_gradient(k, scale);
            self.chain_to_design(t, i, dphi, row);
            let f = if r > 0.0 { 0.5 / r } else { 0.0 };
            for v in row.iter_mut() {
                *v *= f;
            }
        }
        r
    }

    /// The residual entries of point i of target t at assembled entry k (their number is
    /// the target's [`Follows::entries`]) and, with `which = Some(c)`, entry c's pose gradient
    /// in `gx` (and its explicit initial-pose gradient in `gx0`).
    fn point_entries(&mut self, t: usize, k: usize, i: usize, which: Option<usize>) -> [f64; 3] {
        let p = self.problem;
        let tg = &p.targets[t];
        let target = tg.points[i];
        let sw = tg.weight.sqrt();
        let nx = self.sweep.n_x;
        let x = &self.sweep.x[k * nx..(k + 1) * nx];
        if which.is_some() {
            self.gx.fill(0.0);
            self.gx0.fill(0.0);
        }
        match tg.follows {
            Follows::Path { point: pi } => {
                let e = point(x, pi) - target;
                if let Some(c) = which {
                    self.gx[2 * pi + c] = sw;
                }
                [sw * e.x, sw * e.y, 0.0]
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
                match which {
                    Some(c @ (0 | 1)) => self.gx[2 * pi + c] = sw,
                    Some(_) => add_pair(&mut self.gx, a, b, dtheta, sw * length),
                    None => {}
                }
                [sw * e.x, sw * e.y, sw * length * da]
            }
            Follows::Angle { a, b, length } => {
                let (theta, de, de0) = segment_rotation(x, &self.x0, a, b);
                let da = wrap(theta - tg.angles[i]);
                if which.is_some() {
                    add_pair(&mut self.gx, a, b, de, sw * length);
                    add_pair(&mut self.gx0, a, b, de0, sw * length);
                }
                [sw * length * da, 0.0, 0.0]
            }
            Follows::Icr {
                body,
                relative_to,
                frame,
            } => {
                let length = self.sweeper.solver.length;
                let far = p.far_distance;
                let h = if which.is_some() {
                    self.icr.kennedy_with_jacobian(x, length);
                    self.icr.kennedy_homogeneous(body, relative_to)
                } else {
                    self.centres[k]
                };
                let Some(h) = h else {
                    return [sw * far, 0.0, 0.0];
                };
                let carried = frame.map(|f| {
                    let pair = p.mech.base_pair(f);
                    (pair, frame_target(x, &self.x0, pair.0, pair.1, target))
                });
                let target = carried.map_or(target, |(_, (tt, _))| tt);
                let d = Vec2::new(length * h.x - h.z * target.x, length * h.y - h.z * target.y);
                let s = (far * far * h.z * h.z + d.norm_squared()).sqrt();
                let sign = if h.z < 0.0 { -1.0 } else { 1.0 };
                if s == 0.0 {
                    return [0.0, 0.0, 0.0];
                }
                let e = d * (sign * far / s);
                if let Some(c) = which {
                    // e_c = sign R D_c / s; dD_c/dh: L on h_c, -t_c on h_w; ds/dh = (D L, -D.t + R^2 h_w) / s.
                    let ds = Vec3::new(
                        d.x * length,
                        d.y * length,
                        -d.dot(&target) + far * far * h.z,
                    ) / s;
                    let mut dd = Vec3::zeros();
                    dd[c] = length;
                    dd.z = -target[c];
                    let ge = (dd / s - ds * (d[c] / (s * s))) * (sign * far * sw);
                    let jac = self.icr.kennedy_jacobian(body, relative_to);
                    for col in 0..nx {
                        self.gx[col] =
                            ge.x * jac[col] + ge.y * jac[nx + col] + ge.z * jac[2 * nx + col];
                    }
                    if let Some((pair, (_, mult))) = carried {
                        // de_c/dT_j = -sign R sw h_w (delta_cj / s - D_c D_j / s^3).
                        let mut gt = -d * (d[c] / (s * s * s));
                        gt[c] += 1.0 / s;
                        let gt = gt * (-sign * far * sw * h.z);
                        add_frame_gradient(&mut self.gx, &mut self.gx0, pair, mult, gt, 1.0);
                    }
                }
                [sw * e.x, sw * e.y, 0.0]
            }
        }
    }

    /// Pose-condition entries sqrt(rho) max(0, g) at assembled entry k; with
    /// `which = Some(j)`, entry j's pose gradient in `gx`.
    fn pose_condition_entries(&mut self, k: usize, out: &mut [f64], which: Option<usize>) {
        let p = self.problem;
        let sr = p.constraint_weight.sqrt();
        let nx = self.sweep.n_x;
        let x = &self.sweep.x[k * nx..(k + 1) * nx];
        if which.is_some() {
            self.gx.fill(0.0);
        }
        for (idx, c) in p.constraints.pose_conditions.iter().enumerate() {
            let (viol, g) = c.value(x);
            out[idx] = sr * viol.max(0.0);
            if which == Some(idx) && viol > 0.0 {
                for (pt, gv) in g {
                    self.gx[2 * pt] += sr * gv.x;
                    self.gx[2 * pt + 1] += sr * gv.y;
                }
            }
        }
    }

    /// r(z) of F (`penalize`) or f into `r` (length `n_residuals(penalize)`) and, if given,
    /// the row-major Jacobian dr/dz (m x n). Returns |r|^2, which equals F (or f).
    pub(crate) fn residual_vector(
        &mut self,
        z: &[f64],
        r: &mut [f64],
        mut jac: Option<&mut [f64]>,
        penalize: bool,
    ) -> f64 {
        self.penalize = penalize;
        let p = self.problem;
        let n = p.n();
        self.evaluations += 1;
        if jac.is_some() {
            self.gradients += 1;
        }
        self.run(z);
        let pen = p.penalty_weight / (p.length * p.length);
        let far2 = p.far_distance * p.far_distance;
        let nt = self.n_pose_entries(penalize);
        // Workspace buffers of the evaluator (no allocation per evaluation).
        let mut tbuf_all = std::mem::take(&mut self.tbuf);
        let tbuf = &mut tbuf_all[..nt];
        let mut row = std::mem::take(&mut self.row);
        let mut m = 0;
        let put = |m: &mut usize,
                   jac: &mut Option<&mut [f64]>,
                   row: &[f64],
                   value: f64,
                   r: &mut [f64]| {
            r[*m] = value;
            if let Some(j) = jac.as_deref_mut() {
                j[*m * n..(*m + 1) * n].copy_from_slice(row);
            }
            *m += 1;
        };
        let want = jac.is_some();
        for t in 0..p.targets.len() {
            let tg = &p.targets[t];
            let (s0, s1) = (self.starts[t], self.starts[t + 1]);
            // A grid, or samples between another target's inputs: an entry per swept input.
            let nearest = matches!(
                tg.inputs,
                InputModel::Nearest { .. } | InputModel::Between { .. }
            );
            let ne = tg.follows.entries();
            for i in 0..tg.points.len() {
                let k = if nearest {
                    let best = nearest_sample(s0..s1, |k| {
                        self.sweep.assembled[k].then(|| {
                            let e = self.point_entries(t, k, i, None);
                            e.iter().map(|v| v * v).sum::<f64>()
                        })
                    });
                    match best {
                        Some((_, k)) => Some(k),
                        None => {
                            row.fill(0.0);
                            put(&mut m, &mut jac, &row, tg.weight.sqrt() * p.far_distance, r);
                            for _ in 1..ne {
                                put(&mut m, &mut jac, &row, 0.0, r);
                            }
                            continue;
                        }
                    }
                } else {
                    Some(s0 + i)
                };
                let k = k.expect("set above");
                if self.sweep.assembled[k] {
                    let e = self.point_entries(t, k, i, None);
                    for (c, &ec) in e[..ne].iter().enumerate() {
                        if want {
                            self.point_entries(t, k, i, Some(c));
                            self.pose_row(t, i, k, &mut row);
                        }
                        put(&mut m, &mut jac, &row, ec, r);
                    }
                } else {
                    let v = self.penalty_entry(
                        t,
                        i,
                        k,
                        tg.weight * far2,
                        pen,
                        want.then_some(&mut row[..]),
                    );
                    put(&mut m, &mut jac, &row, v, r);
                    row.fill(0.0);
                    for _ in 1..ne {
                        put(&mut m, &mut jac, &row, 0.0, r);
                    }
                }
                if !nearest && nt > 0 {
                    self.pose_condition_rows(t, i, k, tbuf, &mut row, &mut m, r, &mut jac, n);
                }
            }
            if nearest {
                for (i, k) in (s0..s1).enumerate() {
                    if self.sweep.assembled[k] {
                        row.fill(0.0);
                        put(&mut m, &mut jac, &row, 0.0, r);
                    } else {
                        let v = self.penalty_entry(t, i, k, 0.0, pen, want.then_some(&mut row[..]));
                        put(&mut m, &mut jac, &row, v, r);
                    }
                    if nt > 0 && tg.has_pose_conditions() {
                        self.pose_condition_rows(t, i, k, tbuf, &mut row, &mut m, r, &mut jac, n);
                    }
                }
            }
        }
        if penalize {
            let sr = p.constraint_weight.sqrt();
            let mut x0 = std::mem::take(&mut self.x0);
            p.initial_coordinates(z, &mut x0);
            let raw = &self.x0_raw;
            p.geometric_constraints(&x0, |g, grad_g, _| {
                row.fill(0.0);
                if g > 0.0 && want {
                    p.chain_sparse(grad_g, sr, &mut row, raw);
                }
                put(&mut m, &mut jac, &row, sr * g.max(0.0), r);
            });
            self.x0 = x0;
        }
        debug_assert_eq!(m, r.len());
        self.tbuf = tbuf_all;
        self.row = row;
        r[..m].iter().map(|v| v * v).sum()
    }

    #[allow(clippy::too_many_arguments)]
    fn pose_condition_rows(
        &mut self,
        t: usize,
        i: usize,
        k: usize,
        tbuf: &mut [f64],
        row: &mut [f64],
        m: &mut usize,
        r: &mut [f64],
        jac: &mut Option<&mut [f64]>,
        n: usize,
    ) {
        tbuf.fill(0.0);
        let assembled = self.sweep.assembled[k];
        if assembled {
            self.pose_condition_entries(k, tbuf, None);
        }
        for q in 0..tbuf.len() {
            row.fill(0.0);
            if assembled && tbuf[q] > 0.0 && jac.is_some() {
                let mut scratch = std::mem::take(&mut self.tscratch);
                self.pose_condition_entries(k, &mut scratch[..tbuf.len()], Some(q));
                self.tscratch = scratch;
                self.pose_row(t, i, k, row);
            }
            r[*m] = tbuf[q];
            if let Some(j) = jac.as_deref_mut() {
                j[*m * n..(*m + 1) * n].copy_from_slice(row);
            }
            *m += 1;
        }
    }

    /// Geometric constraints g(z) <= 0 into `g` and their Jacobian dg/dz (row-major) into `jac`.
    pub(crate) fn constraint_values(&mut self, z: &[f64], g: &mut [f64], jac: &mut [f64]) {
        let p = self.problem;
        let n = p.n();
        p.design_coordinates(z, &mut self.x0_raw);
        self.x0.copy_from_slice(&self.x0_raw);
        p.place_pins(&mut self.x0);
        jac.fill(0.0);
        let mut k = 0;
        let raw = &self.x0_raw;
        p.geometric_constraints(&self.x0, |v, grad_g, _| {
            g[k] = v;
            p.chain_sparse(grad_g, 1.0, &mut jac[k * n..(k + 1) * n], raw);
            k += 1;
        });
        let conditions = &p.constraints.pose_conditions;
        if conditions.is_empty() {
            return;
        }
        // The pose conditions at every target input (satisfied where not assembled, where
        // the assembly penalty stands in): the transmission window, the dyads' clearance.
        self.run(z);
        let mut row = std::mem::take(&mut self.row);
        for t in 0..p.targets.len() {
            if !p.targets[t].has_pose_conditions() {
                continue;
            }
            for (i, e) in (self.starts[t]..self.starts[t + 1]).enumerate() {
                for (ci, c) in conditions.iter().enumerate() {
                    if !self.sweep.assembled[e] {
                        g[k] = -1.0;
                        k += 1;
                        continue;
                    }
                    let nx = self.sweep.n_x;
                    let (v, grads) = c.value(&self.sweep.x[e * nx..(e + 1) * nx]);
                    g[k] = v;
                    // An upper transmission bound's row is the lower bound's, negated: one
                    // adjoint solve for both.
                    if ci > 0 && c.mirrors(&conditions[ci - 1]) {
                        let (done, this) = jac.split_at_mut(k * n);
                        for (d, s) in this[..n].iter_mut().zip(&done[(k - 1) * n..]) {
                            *d = -s;
                        }
                        k += 1;
                        continue;
                    }
                    self.gx.fill(0.0);
                    for (pt, gv) in grads {
                        self.gx[2 * pt] += gv.x;
                        self.gx[2 * pt + 1] += gv.y;
                    }
                    self.pose_row(t, i, e, &mut row);
                    jac[k * n..(k + 1) * n].copy_from_slice(&row[..n]);
                    k += 1;
                }
            }
        }
        self.row = row;
    }
}
