//! The synthesis problem: design vector, targets and constraints, validated from a problem file.
//!
//! The design vector z holds the free initial coordinates (link lengths follow from them) and
//! then the free input values of the timing modes. [`SynthesisProblem::initial_coordinates`]
//! maps z to x0 and [`SynthesisProblem::target_inputs`] gives every target point's input phi.

use crate::kinematics::mechanism::{Driver, FourBarLoop, Grashof, Mechanism};
use crate::kinematics::motion::TransmissionAt;
use crate::kinematics::DyadJoint;
use crate::numeric::planar::{cross, point, Vec2};

/// What a design variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableKind {
    /// Initial coordinate `x0[index]`.
    Coordinate(usize),
    /// The free input offset (or start) of target `target`.
    Offset {
        /// The target.
        target: usize,
    },
    /// Free timing of target `target`: the first input (`index = 0`) or the step to point
    /// `index` from the one before.
    FreeInput {
        /// The target.
        target: usize,
        /// The point.
        index: usize,
    },
}

/// A design variable with its name and bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name: `P.x`, `target1.offset`, ...
    pub name: String,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Its value in the design as written (the problem file's coordinate, offset or timing;
    /// a `best.toml` writes the optimized ones, so that it starts where its run ended).
    pub initial: f64,
    /// What it is.
    pub kind: VariableKind,
}

/// What a target follows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Follows {
    /// Centre of body `body` relative to body `relative_to`, in the frame of body `frame` as
    /// it stood at the initial pose (None: the ground's; `frame = body`: the moving centrode).
    Icr {
        /// The body.
        body: usize,
        /// The body it is relative to.
        relative_to: usize,
        /// The frame the centre is expressed in.
        frame: Option<usize>,
    },
    /// Path of point `point`.
    Path {
        /// The point.
        point: usize,
    },
    /// Motion generation: the position of `point` and the absolute direction of the segment
    /// `a` -> `b` of one body (radians from the x axis); the angle error counts as `length`
    /// times the angle.
    Pose {
        /// The point.
        point: usize,
        /// The segment's first point.
        a: usize,
        /// Its second point.
        b: usize,
        /// Length that weighs the angle error (problem units).
        length: f64,
    },
    /// Function generation: the rotation of the segment `a` -> `b` from its initial pose
    /// against the input; the error counts as `length` times the angle.
    Angle {
        /// The segment's first point.
        a: usize,
        /// Its second point.
        b: usize,
        /// Length that weighs the angle error (problem units).
        length: f64,
    },
}

impl Follows {
    /// Residual entries per target point: 2 (a point or centre), 3 (pose), 1 (angle).
    pub fn entries(&self) -> usize {
        match self {
            Follows::Icr { .. } | Follows::Path { .. } => 2,
            Follows::Pose { .. } => 3,
            Follows::Angle { .. } => 1,
        }
    }

    /// Whether the target has a position part (all but `Angle`).
    pub fn has_position(&self) -> bool {
        !matches!(self, Follows::Angle { .. })
    }

    /// The body whose initial frame the target's points are in (None: the ground's; only a
    /// centre may be in another).
    pub fn frame(&self) -> Option<usize> {
        match *self {
            Follows::Icr { frame, .. } => frame,
            _ => None,
        }
    }

    /// Whether the target has an angle part (`Pose` and `Angle`).
    pub fn has_angle(&self) -> bool {
        matches!(self, Follows::Pose { .. } | Follows::Angle { .. })
    }
}

/// How the target points get their inputs (radians of phi unless `absolute`).
#[derive(Debug, Clone, PartialEq)]
pub enum InputModel {
    /// phi_i = base_i.
    Prescribed {
        /// The inputs.
        base: Vec<f64>,
    },
    /// `phi_i = base_i + z[var]`.
    Offset {
        /// The inputs less the offset.
        base: Vec<f64>,
        /// The offset's design variable.
        var: usize,
    },
    /// `phi_1 = z[first]`, `phi_i = phi_(i-1) + direction * z[first + i - 1]`.
    Free {
        /// The first of the target's design variables (first input, then steps).
        first: usize,
        /// +1 or -1: the sense in which the inputs advance.
        direction: f64,
    },
    /// Nearest point of the trajectory swept over `grid`.
    Nearest {
        /// The inputs swept.
        grid: Vec<f64>,
    },
    /// Samples of the motion between the inputs of target `of` (an assembly-only target that
    /// carries the assembly penalty there): input k is
    /// `(1 - s) phi_i + s phi_j` for `(i, j, s) = at[k]`, with the inputs phi of `of`.
    Between {
        /// The target whose inputs are interpolated (listed before this one).
        of: usize,
        /// (i, j, s) per sample.
        at: Vec<(usize, usize, f64)>,
    },
}

/// A validated target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// What it follows, for reports.
    pub name: String,
    /// What it follows.
    pub follows: Follows,
    /// Weight w of its terms.
    pub weight: f64,
    /// The target points (zero for an angle target, which has none).
    pub points: Vec<Vec2>,
    /// The target angles of a pose or angle target, radians (empty otherwise).
    pub angles: Vec<f64>,
    /// How the points get their inputs.
    pub inputs: InputModel,
    /// Inputs are driver angles: phi = input - initial driver angle (which depends on x0).
    pub absolute: bool,
    /// The file gives its inputs in degrees (else radians): reports use the same unit.
    pub degrees: bool,
    /// No points: the inputs of `assemble_over`, where only the assembly penalty counts.
    pub assembly_only: bool,
}

impl Target {
    /// Whether the pose conditions (transmission window, dyad clearance) apply at its inputs:
    /// at every input but the samples of the motion between target inputs, where only the
    /// assembly on the branch counts.
    pub fn has_pose_conditions(&self) -> bool {
        !matches!(self.inputs, InputModel::Between { .. })
    }

    /// Number of inputs the sweep must visit for this target.
    pub fn n_inputs(&self) -> usize {
        match &self.inputs {
            InputModel::Nearest { grid } => grid.len(),
            InputModel::Between { at, .. } => at.len(),
            _ => self.points.len(),
        }
    }
}

/// Geometric and kinematic constraints g(z) <= 0 of the problem file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Constraints {
    /// Shortest distance between two joints of a body.
    pub min_link_length: Option<f64>,
    /// Longest distance between two joints of a body.
    pub max_link_length: Option<f64>,
    /// Radians: the smallest angle of a triangle of three joints of a body.
    pub min_ternary_angle: Option<f64>,
    /// Shortest distance between two points of a body (joints or not) whose distance the
    /// design changes: `separated` lists those pairs.
    pub min_separation: Option<f64>,
    /// The pairs of points of one body with a free initial coordinate between them (for
    /// `min_separation`).
    pub separated: Vec<(usize, usize)>,
    /// Per body, its joints: the points it shares with another body (a fixed point joins the
    /// ground). The link lengths and ternary angles are those between joints; points carried
    /// by one body only (tracers, markers) are not part of a link's geometry.
    pub link_joints: Vec<Vec<usize>>,
    /// Box ([x lo, x hi], [y lo, y hi]) of the fixed pivots.
    pub pivot_region: Option<([f64; 2], [f64; 2])>,
    /// Radians, [min, max].
    pub transmission_angle: Option<[f64; 2]>,
    /// Joints where the transmission angle is measured: (joint point, the other points of
    /// its two links, or a slide's pin), see [`Mechanism::transmissions`].
    pub transmission_joints: Vec<TransmissionAt>,
    /// Smallest clearance of every dyad from its singular configuration, in units of length
    /// (None: not required).
    pub singular_margin: Option<f64>,
    /// The conditions on the pose at every target input, in the order of their constraint
    /// values: the transmission window at each joint (lower, upper), then an actuator's
    /// length (lower, upper), then the clearance of each dyad.
    pub pose_conditions: Vec<PoseCondition>,
    /// Grashof class required of a four-bar loop: the loop, the position in it of the link
    /// that must be the shortest, and the class's name.
    pub grashof: Option<(FourBarLoop, usize, Grashof)>,
}

/// A condition g(x) <= 0 on the pose x at every target input where the design assembles
/// (where it does not, the assembly penalty stands in and the condition counts as held).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseCondition {
    /// The transmission angle mu where `at` says ([`TransmissionAt`]), at least `min`
    /// (radians): g = cos mu - cos min.
    TransmissionMin {
        /// Where it is measured.
        at: TransmissionAt,
        /// Radians.
        min: f64,
    },
    /// The transmission angle at most `max` (radians): g = cos max - cos mu.
    TransmissionMax {
        /// Where it is measured.
        at: TransmissionAt,
        /// Radians.
        max: f64,
    },
    /// The distance |x_j - x_i| of an actuator's mounting points at least `min` (units of
    /// length): g = min - |x_j - x_i|.
    LengthMin {
        /// One mounting point.
        i: usize,
        /// The other.
        j: usize,
        /// Units of length.
        min: f64,
    },
    /// The distance at most `max`: g = |x_j - x_i| - max.
    LengthMax {
        /// One mounting point.
        i: usize,
        /// The other.
        j: usize,
        /// Units of length.
        max: f64,
    },
    /// The dyad's clearance h from alignment ([`DyadJoint::clearance`]) at least `margin`
    /// (units of length): g = margin - h.
    Clearance {
        /// The dyad.
        dyad: DyadJoint,
        /// Units of length.
        margin: f64,
    },
}

impl PoseCondition {
    /// g(x) and its gradient with respect to the points it involves (unused entries have a
    /// zero gradient).
    pub fn value(&self, x: &[f64]) -> (f64, [(usize, Vec2); 4]) {
        match *self {
            PoseCondition::TransmissionMin { at, min } => {
                let (c, g) = at.cos(x);
                (c - min.cos(), g)
            }
            PoseCondition::TransmissionMax { at, max } => {
                let (c, g) = at.cos(x);
                (max.cos() - c, g.map(|(p, v)| (p, -v)))
            }
            PoseCondition::Clearance { dyad, margin } => {
                let (h, g) = dyad.clearance(x);
                (margin - h, g.map(|(p, v)| (p, -v)))
            }
            PoseCondition::LengthMin { i, j, min } => {
                let (l, u) = length_and_direction(x, i, j);
                let z = Vec2::zeros();
                (min - l, [(i, u), (j, -u), (i, z), (j, z)])
            }
            PoseCondition::LengthMax { i, j, max } => {
                let (l, u) = length_and_direction(x, i, j);
                let z = Vec2::zeros();
                (l - max, [(i, -u), (j, u), (i, z), (j, z)])
            }
        }
    }

    /// Whether this is the upper transmission bound of the joint whose lower bound is
    /// `lower`: its gradient is then the negative of that one's.
    pub fn mirrors(&self, lower: &PoseCondition) -> bool {
        matches!(
            (self, lower),
            (
                PoseCondition::TransmissionMax { at, .. },
                PoseCondition::TransmissionMin { at: lower, .. },
            ) if at == lower
        ) || matches!(
            (self, lower),
            (
                PoseCondition::LengthMax { i, j, .. },
                PoseCondition::LengthMin { i: li, j: lj, .. },
            ) if i == li && j == lj
        )
    }

    /// Its name in reports, without the input (`transmission_angle lower at C`,
    /// `singular_margin of dyad B-C-D`).
    pub fn name(&self, mech: &Mechanism) -> String {
        let name = |p: usize| mech.points[p].name.as_str();
        match *self {
            PoseCondition::TransmissionMin { at, .. } => {
                format!("transmission_angle lower at {}", name(at.point()))
            }
            PoseCondition::TransmissionMax { at, .. } => {
                format!("transmission_angle upper at {}", name(at.point()))
            }
            PoseCondition::LengthMin { i, j, .. } => {
                format!("actuator length lower {}-{}", name(i), name(j))
            }
            PoseCondition::LengthMax { i, j, .. } => {
                format!("actuator length upper {}-{}", name(i), name(j))
            }
            PoseCondition::Clearance { dyad, .. } if dyad.p == dyad.q => format!(
                "singular_margin of dyad {}-{}-{}",
                name(dyad.a),
                name(dyad.p),
                name(dyad.b)
            ),
            PoseCondition::Clearance { dyad, .. } => format!(
                "singular_margin of links {}-{} and {}-{}",
                name(dyad.a),
                name(dyad.p),
                name(dyad.q),
                name(dyad.b)
            ),
        }
    }
}

/// |x_j - x_i| and its direction u = (x_j - x_i) / |x_j - x_i| (zero where the points
/// coincide: d|d|/dx_j = u).
fn length_and_direction(x: &[f64], i: usize, j: usize) -> (f64, Vec2) {
    let d = point(x, j) - point(x, i);
    let l = d.norm();
    (l, if l > 0.0 { d / l } else { Vec2::zeros() })
}

/// Which geometric constraint a value of [`SynthesisProblem::geometric_constraints`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Geometric {
    /// min_link_length - |x_b - x_a| <= 0 for two joints of a body.
    MinLength {
        /// First point.
        a: usize,
        /// Second point.
        b: usize,
    },
    /// |x_b - x_a| - max_link_length <= 0.
    MaxLength {
        /// First point.
        a: usize,
        /// Second point.
        b: usize,
    },
    /// min_separation - |x_b - x_a| <= 0 for two points of a body.
    Separation {
        /// First point.
        a: usize,
        /// Second point.
        b: usize,
    },
    /// min_ternary_angle - angle(q - at, r - at) <= 0 in a body of three or more joints.
    TernaryAngle {
        /// The vertex.
        at: usize,
        /// One side's point.
        q: usize,
        /// The other side's point.
        r: usize,
    },
    /// Grashof's condition of the required class: s + a - b - c <= 0 for the link s that must
    /// be the shortest of the loop and a the loop's other link at `other` (b, c the rest).
    Grashof {
        /// The other link's position in the loop.
        other: usize,
    },
    /// A fixed pivot's coordinate against a side of the pivot region.
    PivotRegion {
        /// The pivot.
        point: usize,
        /// 0: x, 1: y.
        coordinate: usize,
        /// The upper side (else the lower).
        upper: bool,
    },
}

/// A validated synthesis problem, built by [`SynthesisProblem::builder`] (or from a problem
/// file's `[synthesis]` section); read through its accessors.
#[derive(Debug, Clone)]
pub struct SynthesisProblem {
    /// Free text shown in reports.
    pub(crate) title: String,
    /// Unit of length (empty where the file names none).
    pub(crate) units: String,
    /// The mechanism, as written.
    pub(crate) mech: Mechanism,
    /// Initial coordinates as written (the fixed part of x0).
    pub(crate) x0_base: Vec<f64>,
    /// The design variables, in z order.
    pub(crate) variables: Vec<Variable>,
    /// The targets.
    pub(crate) targets: Vec<Target>,
    /// Weight mu of the assembly penalty mu * (1/2 |Phi|^2) / L^2.
    pub(crate) penalty_weight: f64,
    /// Bound R of the smooth centre distance.
    pub(crate) far_distance: f64,
    /// Length scale L of the design as written (penalty units).
    pub(crate) length: f64,
    /// The constraints g(z) <= 0.
    pub(crate) constraints: Constraints,
    /// Weight rho of the constraint penalty rho max(0, g)^2.
    pub(crate) constraint_weight: f64,
    /// Objective counted as a success in comparisons.
    pub(crate) tolerance: Option<f64>,
    /// The slides (pin, guide points a and b) whose points are design variables: their pin is
    /// placed on the guide's line, at the foot of the design's point
    /// ([`crate::numeric::planar::foot_on_line`]).
    pub(crate) projected: Vec<(usize, usize, usize)>,
}

/// The gradients with respect to the design's p, a and b of a function whose gradient with
/// respect to the placed pin p' (the foot of p on the line a-b) is g: with u = p - a, e = b - a,
/// E = e e^T / |e|^2 and F = (e u^T + (u . e) I) / |e|^2 - 2 (u . e) e e^T / |e|^4
/// (d p' / d b), g_p = E g, g_b = F^T g, g_a = g - E g - F^T g.
fn pin_gradient(g: Vec2, p: Vec2, a: Vec2, b: Vec2) -> [Vec2; 3] {
    let (u, e) = (p - a, b - a);
    let ee = e.norm_squared();
    let (eg, ue) = (e.dot(&g), u.dot(&e));
    let gp = e * (eg / ee);
    let gb = (u * eg + g * ue) / ee - e * (2.0 * ue * eg / (ee * ee));
    [gp, g - gp - gb, gb]
}

impl SynthesisProblem {
    /// Free text shown in reports.
    pub fn title(&self) -> &str {
        &self.title
    }

    /// The unit of length (empty where none is named).
    pub fn length_unit(&self) -> &str {
        &self.units
    }

    /// The mechanism, as written.
    pub fn mechanism(&self) -> &Mechanism {
        &self.mech
    }

    /// The design variables, in z order.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The targets: those given, then the assembly-only ones (`assemble_over`, the samples of
    /// the motion between target inputs).
    pub fn targets(&self) -> &[Target] {
        &self.targets
    }

    /// Weight mu of the assembly penalty mu * (1/2 |Phi|^2) / L^2.
    pub fn penalty_weight(&self) -> f64 {
        self.penalty_weight
    }

    /// Bound R of the smooth centre distance.
    pub fn far_distance(&self) -> f64 {
        self.far_distance
    }

    /// Length scale L (penalty units).
    pub fn length_scale(&self) -> f64 {
        self.length
    }

    /// The constraints g(z) <= 0.
    pub fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    /// Weight rho of the constraint penalty rho max(0, g)^2.
    pub fn constraint_weight(&self) -> f64 {
        self.constraint_weight
    }

    /// Objective counted as a success in comparisons.
    pub fn tolerance(&self) -> Option<f64> {
        self.tolerance
    }

    /// Number of design variables.
    pub fn n(&self) -> usize {
        self.variables.len()
    }

    /// The design vector of the problem file as written: its coordinates, and the timing it
    /// gives (an `offset`, the inputs of a free-timing target) or else the default one (the
    /// offset and the first free input at 0 within their bounds, free steps at a tenth of
    /// their range).
    pub fn initial_design(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.initial).collect()
    }

    /// A box around the targets for start designs: coordinates within twice the targets'
    /// extent of their centre (and within the bounds); timing variables keep their bounds.
    /// Most designs of a wide box cannot assemble; starts near the task are far likelier to.
    pub fn target_box(&self) -> (Vec<f64>, Vec<f64>) {
        let (mut lo, mut hi) = self.bounds();
        let pts: Vec<Vec2> = self
            .targets
            .iter()
            .filter(|t| t.follows.has_position())
            .flat_map(|t| t.points.iter().copied())
            .collect();
        let (mut a, mut b) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
        for p in &pts {
            a = a.inf(p);
            b = b.sup(p);
        }
        let c = (a + b) / 2.0;
        let half = 2.0 * (b - a).max().max(1e-9 * (1.0 + c.norm()));
        for (v, var) in self.variables.iter().enumerate() {
            if let VariableKind::Coordinate(i) = var.kind {
                let m = c[i % 2];
                let (l, h) = ((m - half).max(lo[v]), (m + half).min(hi[v]));
                if l < h {
                    lo[v] = l;
                    hi[v] = h;
                }
            }
        }
        (lo, hi)
    }

    /// Lower and upper bounds.
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.variables.iter().map(|v| v.lower).collect(),
            self.variables.iter().map(|v| v.upper).collect(),
        )
    }

    /// x0(z): the initial coordinates of design z.
    pub fn initial_coordinates(&self, z: &[f64], x0: &mut [f64]) {
        self.design_coordinates(z, x0);
        self.place_pins(x0);
    }

    /// Places the pins of the slides among the design variables on their guides, in the
    /// design's coordinates `x0` (what [`SynthesisProblem::design_coordinates`] gives).
    pub(crate) fn place_pins(&self, x0: &mut [f64]) {
        for &(p, a, b) in &self.projected {
            let q = crate::numeric::planar::foot_on_line(point(x0, p), point(x0, a), point(x0, b));
            x0[2 * p] = q.x;
            x0[2 * p + 1] = q.y;
        }
    }

    /// The initial coordinates as the design gives them, before the pins of slides are
    /// placed on their guides ([`SynthesisProblem::initial_coordinates`] places them).
    pub fn design_coordinates(&self, z: &[f64], x0: &mut [f64]) {
        x0.copy_from_slice(&self.x0_base);
        for (v, &zi) in self.variables.iter().zip(z) {
            if let VariableKind::Coordinate(i) = v.kind {
                x0[i] = zi;
            }
        }
    }

    /// The initial driver angle theta0(x0) and its gradient with respect to x0 (sparse: up to
    /// four points), for targets whose inputs are absolute driver angles; for a length
    /// driver its initial absolute value, the actuator's length |x0_to - x0_from| or the
    /// slide point's place along its guide (x0_p - x0_a) . e0 / |e0|.
    pub fn driver_angle(&self, x0: &[f64]) -> (f64, [(usize, Vec2); 4]) {
        let angle = |a: usize, b: usize| {
            let e = point(x0, b) - point(x0, a);
            let g = Vec2::new(-e.y, e.x) / e.norm_squared(); // d atan2(e) / d e
            (e.y.atan2(e.x), g)
        };
        match self.mech.driver {
            Driver::Segment { from, to, .. } => {
                let (th, g) = angle(from, to);
                (
                    th,
                    [
                        (from, -g),
                        (to, g),
                        (from, Vec2::zeros()),
                        (to, Vec2::zeros()),
                    ],
                )
            }
            Driver::Relative { body, relative_to } => {
                let (b0, b1) = self.mech.base_pair(body);
                let (r0, r1) = self.mech.base_pair(relative_to);
                let (tb, gb) = angle(b0, b1);
                let (tr, gr) = angle(r0, r1);
                (tb - tr, [(b0, -gb), (b1, gb), (r0, gr), (r1, -gr)])
            }
            Driver::Distance { from, to } => {
                let d = point(x0, to) - point(x0, from);
                let g = d / d.norm();
                let z = Vec2::zeros();
                (d.norm(), [(from, -g), (to, g), (from, z), (to, z)])
            }
            Driver::Travel { slide } => {
                let s = self.mech.slides[slide];
                let (p, a, b) = (s.point, s.on.0, s.on.1);
                let u = point(x0, p) - point(x0, a);
                let e = point(x0, b) - point(x0, a);
                let n = e.norm();
                let t = u.dot(&e) / n;
                // dt/du = e / |e|, dt/de = u / |e| - t e / |e|^2.
                let gu = e / n;
                let ge = u / n - t * e / (n * n);
                (t, [(p, gu), (a, -gu - ge), (b, ge), (p, Vec2::zeros())])
            }
        }
    }

    /// Inputs phi (radians from the initial pose) of target `t` for design z, given the initial
    /// driver angle `theta0`, appended to `out`, which holds the inputs of the targets before
    /// t (the samples between the inputs of a target are interpolated from them).
    pub fn target_inputs(&self, t: usize, z: &[f64], theta0: f64, out: &mut Vec<f64>) {
        let target = &self.targets[t];
        let shift = if target.absolute { theta0 } else { 0.0 };
        match &target.inputs {
            InputModel::Between { of, at } => {
                let start: usize = self.targets[..*of].iter().map(Target::n_inputs).sum();
                for &(i, j, s) in at {
                    let v = (1.0 - s) * out[start + i] + s * out[start + j];
                    out.push(v);
                }
            }
            InputModel::Prescribed { base } => out.extend(base.iter().map(|b| b - shift)),
            InputModel::Offset { base, var } => {
                out.extend(base.iter().map(|b| b + z[*var] - shift))
            }
            InputModel::Free { first, direction } => {
                let mut phi = z[*first];
                out.push(phi - shift);
                for i in 1..target.points.len() {
                    phi += direction * z[first + i];
                    out.push(phi - shift);
                }
            }
            InputModel::Nearest { grid } => out.extend_from_slice(grid),
        }
    }

    /// d phi_k / d z_v for point k of target t (without the theta0 part), as (variable, value)
    /// pairs; calls `f` for each.
    pub fn input_derivatives(&self, t: usize, k: usize, mut f: impl FnMut(usize, f64)) {
        match &self.targets[t].inputs {
            InputModel::Between { of, at } => {
                let (i, j, s) = at[k];
                self.own_input_derivatives(*of, i, &mut |v, d| f(v, (1.0 - s) * d));
                self.own_input_derivatives(*of, j, &mut |v, d| f(v, s * d));
            }
            _ => self.own_input_derivatives(t, k, &mut f),
        }
    }

    /// [`SynthesisProblem::input_derivatives`] of a target with inputs of its own (not
    /// samples between another's).
    fn own_input_derivatives(&self, t: usize, k: usize, f: &mut dyn FnMut(usize, f64)) {
        match &self.targets[t].inputs {
            InputModel::Prescribed { .. }
            | InputModel::Nearest { .. }
            | InputModel::Between { .. } => {}
            InputModel::Offset { var, .. } => f(*var, 1.0),
            InputModel::Free { first, direction } => {
                f(*first, 1.0);
                for i in 1..=k {
                    f(first + i, *direction);
                }
            }
        }
    }

    /// Geometric constraint values g(x0) <= 0 (link lengths, ternary angles, pivot region),
    /// with their gradients with respect to x0 as sparse (coordinate, value) lists.
    pub fn geometric_constraints(
        &self,
        x0: &[f64],
        mut f: impl FnMut(f64, &[(usize, f64)], Geometric),
    ) {
        let c = &self.constraints;
        let m = &self.mech;
        if c.min_link_length.is_some() || c.max_link_length.is_some() {
            for joints in &c.link_joints {
                for a in 0..joints.len() {
                    for b in a + 1..joints.len() {
                        let (pa, pb) = (joints[a], joints[b]);
                        let d = point(x0, pb) - point(x0, pa);
                        let len = d.norm().max(1e-300);
                        let g = d / len;
                        let grad = [
                            (2 * pa, -g.x),
                            (2 * pa + 1, -g.y),
                            (2 * pb, g.x),
                            (2 * pb + 1, g.y),
                        ];
                        if let Some(lmin) = c.min_link_length {
                            let neg = grad.map(|(i, v)| (i, -v));
                            f(lmin - len, &neg, Geometric::MinLength { a: pa, b: pb });
                        }
                        if let Some(lmax) = c.max_link_length {
                            f(len - lmax, &grad, Geometric::MaxLength { a: pa, b: pb });
                        }
                    }
                }
            }
        }
        if let Some(smin) = c.min_separation {
            for &(pa, pb) in &c.separated {
                let d = point(x0, pb) - point(x0, pa);
                let len = d.norm().max(1e-300);
                let g = d / len;
                let grad = [
                    (2 * pa, g.x),
                    (2 * pa + 1, g.y),
                    (2 * pb, -g.x),
                    (2 * pb + 1, -g.y),
                ];
                f(smin - len, &grad, Geometric::Separation { a: pa, b: pb });
            }
        }
        if let Some(amin) = c.min_ternary_angle {
            for joints in c.link_joints.iter().filter(|j| j.len() >= 3) {
                let n = joints.len();
                for a in 0..n {
                    for b in a + 1..n {
                        for cc in b + 1..n {
                            let tri = [joints[a], joints[b], joints[cc]];
                            for v in 0..3 {
                                let (p, q, r) = (tri[v], tri[(v + 1) % 3], tri[(v + 2) % 3]);
                                let (u, w) =
                                    (point(x0, q) - point(x0, p), point(x0, r) - point(x0, p));
                                let (cr, dt) = (cross(u, w), u.dot(&w));
                                let ang = cr.abs().atan2(dt);
                                // d ang = (dt d|cr| - |cr| d dt) / (cr^2 + dt^2).
                                let s = cr.signum();
                                let den = (cr * cr + dt * dt).max(1e-300);
                                let dcr_du = Vec2::new(w.y, -w.x) * s;
                                let dcr_dw = Vec2::new(-u.y, u.x) * s;
                                let ga_u = (dt * dcr_du - cr.abs() * w) / den;
                                let ga_w = (dt * dcr_dw - cr.abs() * u) / den;
                                let gp = -(ga_u + ga_w);
                                let grad = [
                                    (2 * p, -gp.x),
                                    (2 * p + 1, -gp.y),
                                    (2 * q, -ga_u.x),
                                    (2 * q + 1, -ga_u.y),
                                    (2 * r, -ga_w.x),
                                    (2 * r + 1, -ga_w.y),
                                ];
                                f(amin - ang, &grad, Geometric::TernaryAngle { at: p, q, r });
                            }
                        }
                    }
                }
            }
        }
        if let Some((l, s, _)) = &c.grashof {
            // Length of loop link k: between joints k-1 and k.
            let link = |k: usize| {
                let (a, b) = (l.joints[(k + 3) % 4], l.joints[k]);
                let d = point(x0, b) - point(x0, a);
                let len = d.norm().max(1e-300);
                (len, a, b, d / len)
            };
            let links: [(f64, usize, usize, Vec2); 4] = std::array::from_fn(link);
            for other in (0..4).filter(|&k| k != *s) {
                let mut g = 0.0;
                let mut grad = [(0, 0.0); 16];
                for (k, &(len, a, b, u)) in links.iter().enumerate() {
                    let sign = if k == *s || k == other { 1.0 } else { -1.0 };
                    g += sign * len;
                    grad[4 * k] = (2 * a, -sign * u.x);
                    grad[4 * k + 1] = (2 * a + 1, -sign * u.y);
                    grad[4 * k + 2] = (2 * b, sign * u.x);
                    grad[4 * k + 3] = (2 * b + 1, sign * u.y);
                }
                f(g, &grad, Geometric::Grashof { other });
            }
        }
        if let Some((rx, ry)) = c.pivot_region {
            for (i, p) in m.points.iter().enumerate() {
                if !p.fixed {
                    continue;
                }
                let side = |coordinate, upper| Geometric::PivotRegion {
                    point: i,
                    coordinate,
                    upper,
                };
                f(rx[0] - x0[2 * i], &[(2 * i, -1.0)], side(0, false));
                f(x0[2 * i] - rx[1], &[(2 * i, 1.0)], side(0, true));
                f(ry[0] - x0[2 * i + 1], &[(2 * i + 1, -1.0)], side(1, false));
                f(x0[2 * i + 1] - ry[1], &[(2 * i + 1, 1.0)], side(1, true));
            }
        }
    }
}

impl SynthesisProblem {
    /// Chains dT/dphi = `dphi` of input i of target t into `grad` (the target's timing
    /// variables, by [`SynthesisProblem::input_derivatives`]) and, for absolute inputs
    /// (phi = input - theta0(x0)), into `dx0` (-dphi dtheta0/dx0).
    pub(crate) fn chain_input(
        &self,
        t: usize,
        i: usize,
        dphi: f64,
        x0: &[f64],
        dx0: &mut [f64],
        grad: &mut [f64],
    ) {
        if dphi == 0.0 {
            return;
        }
        self.input_derivatives(t, i, |v, dv| grad[v] += dphi * dv);
        if self.targets[t].absolute {
            let (_, dtheta) = self.driver_angle(x0);
            for (pt, g) in dtheta {
                dx0[2 * pt] -= dphi * g.x;
                dx0[2 * pt + 1] -= dphi * g.y;
            }
        }
    }

    /// Adds dT/dx0 (in `dx0`) into `grad` at the coordinate variables.
    ///
    /// `raw` holds the design's coordinates ([`SynthesisProblem::design_coordinates`]): where
    /// a slide's pin is placed on its guide, its gradient passes through the placement.
    pub(crate) fn chain_coordinates(&self, dx0: &[f64], grad: &mut [f64], raw: &[f64]) {
        if self.projected.is_empty() {
            for (v, var) in self.variables.iter().enumerate() {
                if let VariableKind::Coordinate(c) = var.kind {
                    grad[v] += dx0[c];
                }
            }
            return;
        }
        for (v, var) in self.variables.iter().enumerate() {
            if let VariableKind::Coordinate(c) = var.kind {
                if !self.projected.iter().any(|s| s.0 == c / 2) {
                    grad[v] += dx0[c];
                }
            }
        }
        for &(p, a, b) in &self.projected {
            self.chain_pin(point(dx0, p), (p, a, b), grad, raw);
        }
    }

    /// Adds d/dz of a function with the sparse gradient `dx0` (coordinate, value) with
    /// respect to x0, times `scale`, into `grad` ([`SynthesisProblem::chain_coordinates`]).
    pub(crate) fn chain_sparse(
        &self,
        dx0: &[(usize, f64)],
        scale: f64,
        grad: &mut [f64],
        raw: &[f64],
    ) {
        for &(c, d) in dx0 {
            match self.projected.iter().find(|s| s.0 == c / 2) {
                Some(&slide) => {
                    let mut g = Vec2::zeros();
                    g[c % 2] = scale * d;
                    self.chain_pin(g, slide, grad, raw);
                }
                None => {
                    for (v, var) in self.variables.iter().enumerate() {
                        if var.kind == VariableKind::Coordinate(c) {
                            grad[v] += scale * d;
                        }
                    }
                }
            }
        }
    }

    /// The gradient `g` with respect to a placed pin, passed to the design's p, a and b.
    fn chain_pin(&self, g: Vec2, (p, a, b): (usize, usize, usize), grad: &mut [f64], raw: &[f64]) {
        let parts = pin_gradient(g, point(raw, p), point(raw, a), point(raw, b));
        for (q, gq) in [p, a, b].into_iter().zip(parts) {
            for (v, var) in self.variables.iter().enumerate() {
                if let VariableKind::Coordinate(c) = var.kind {
                    if c / 2 == q {
                        grad[v] += gq[c % 2];
                    }
                }
            }
        }
    }

    /// `n` designs around the initial one: each variable moved by up to `share` of its range
    /// (uniform, from the optimizers' generator, ChaCha8, seeded by `seed`), clamped to the
    /// bounds.
    pub fn perturbed_designs(&self, n: usize, share: f64, seed: u64) -> Vec<Vec<f64>> {
        use rand::{Rng, SeedableRng};
        let (lo, hi) = self.bounds();
        let z0 = self.initial_design();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                (0..z0.len())
                    .map(|i| {
                        let u: f64 = rng.random();
                        (z0[i] + share * (hi[i] - lo[i]) * (2.0 * u - 1.0)).clamp(lo[i], hi[i])
                    })
                    .collect()
            })
            .collect()
    }
}

impl SynthesisProblem {
    /// Names of the constraints g(z) <= 0 in the order of the evaluator's constraint values:
    /// the geometric ones, then the pose conditions (the transmission-angle window, two per
    /// joint, and the dyads' clearance) at every target input.
    pub fn constraint_names(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.geometric_constraints(&self.x0_base, |_, _, what| {
            out.push(self.geometric_name(what))
        });
        for (t, tg) in self.targets.iter().enumerate() {
            if !tg.has_pose_conditions() {
                continue;
            }
            for i in 0..tg.n_inputs() {
                for c in &self.constraints.pose_conditions {
                    out.push(format!(
                        "{}, target {} input {}",
                        c.name(&self.mech),
                        t + 1,
                        i + 1
                    ));
                }
            }
        }
        out
    }

    /// A geometric constraint's name in reports (`min_link_length A-B`).
    pub fn geometric_name(&self, what: Geometric) -> String {
        let name = |p: usize| self.mech.points[p].name.as_str();
        match what {
            Geometric::MinLength { a, b } => {
                format!("min_link_length {}-{}", name(a), name(b))
            }
            Geometric::MaxLength { a, b } => {
                format!("max_link_length {}-{}", name(a), name(b))
            }
            Geometric::Separation { a, b } => {
                format!("min_separation {}-{}", name(a), name(b))
            }
            Geometric::TernaryAngle { at, q, r } => format!(
                "min_ternary_angle at {} ({}-{}-{})",
                name(at),
                name(q),
                name(at),
                name(r)
            ),
            Geometric::Grashof { other } => {
                let (l, s, class) = self.constraints.grashof.as_ref().expect("set");
                let body = |k: usize| self.mech.bodies[l.bodies[k]].name.as_str();
                let rest: Vec<&str> = (0..4)
                    .filter(|&k| k != *s && k != other)
                    .map(body)
                    .collect();
                format!(
                    "grashof {}: {} + {} <= {} + {}",
                    class.name(),
                    body(*s),
                    body(other),
                    rest[0],
                    rest[1]
                )
            }
            Geometric::PivotRegion {
                point,
                coordinate,
                upper,
            } => format!(
                "pivot_region {}.{} {}",
                name(point),
                ["x", "y"][coordinate],
                if upper { "upper" } else { "lower" }
            ),
        }
    }
}
