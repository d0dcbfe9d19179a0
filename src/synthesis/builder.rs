//! Building a [`SynthesisProblem`] in code: the free coordinates and their bounds, the targets
//! with their timing, the weights and the constraints, validated once by
//! [`SynthesisBuilder::build`]. A problem file's `[synthesis]` section is translated into these
//! calls ([`crate::problem::Problem::synthesis`]), so a file and code build the same problem.
//!
//! Inputs are phi, the driver's rotation from the initial pose (or, with
//! [`TargetRequest::absolute_inputs`], the driver's angle), in the target's angle unit
//! (degrees unless [`TargetRequest::radians`]); the model holds radians.
//!
//! ```
//! use centrode::kinematics::MechanismBuilder;
//! use centrode::synthesis::builder::{TargetRequest, Timing};
//! use centrode::synthesis::SynthesisProblem;
//!
//! let mech = MechanismBuilder::new()
//!     .fixed("A", 0.0, 0.0)
//!     .fixed("D", 40.0, 0.0)
//!     .point("B", 0.0, 10.0)
//!     .point("C", 35.0, 30.0)
//!     .point("P", 20.0, 35.0)
//!     .body("ground", ["A", "D"])
//!     .body("crank", ["A", "B"])
//!     .body("coupler", ["B", "C", "P"])
//!     .body("rocker", ["D", "C"])
//!     .drive_relative("crank", "ground")
//!     .build()?;
//! let problem = SynthesisProblem::builder(mech)
//!     .free(["B", "C", "P"])
//!     .bounds(-20.0, 60.0)
//!     .target(TargetRequest::path(
//!         "P",
//!         [[20.0, 35.0], [12.0, 33.0], [6.0, 28.0]],
//!         Timing::Prescribed(vec![0.0, 30.0, 60.0]),
//!     ))
//!     .build()?;
//! assert_eq!(problem.n(), 6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::error::{number, unknown_name, SynthesisError, SynthesisPart};
use crate::kinematics::builder::{MAX_COORDINATE, MAX_INPUT_DEG};
use crate::kinematics::icr::KennedyPlan;
use crate::kinematics::{Driver, FourBarLoop, Grashof, Mechanism};
use crate::numeric::planar::Vec2;
use crate::synthesis::model::{
    Constraints, Follows, InputModel, PoseCondition, SynthesisProblem, Target, Variable,
    VariableKind,
};

/// Largest weight (of a target, the assembly penalty, the constraints): the objective's terms
/// stay far from overflow and its relative changes meaningful.
pub const MAX_WEIGHT: f64 = 1e12;

/// The default largest step between the samples of the motion between target inputs, degrees.
pub const DEFAULT_MOTION_STEP_DEG: f64 = 2.0;

/// The most samples of the motion between target inputs a problem may ask for.
pub const MAX_MOTION_SAMPLES: usize = 100_000;

/// The default smallest dyad clearance, a share of the length scale L.
pub const DEFAULT_SINGULAR_MARGIN: f64 = 0.01;

/// The default largest input step of free timing, degrees.
pub const DEFAULT_MAX_INPUT_STEP_DEG: f64 = 30.0;

/// The largest step of free timing, degrees: a turn (the motion repeats).
pub const MAX_INPUT_STEP_DEG: f64 = 360.0;

/// The most points a target may have: every evaluation sweeps to each of them.
pub const MAX_TARGET_POINTS: usize = 10_000;

/// The most target points a problem may have in all its targets: an evaluation sweeps to each
/// of them (at this limit, one Levenberg-Marquardt evaluation of the knee six-bar, its Jacobian
/// included, takes 0.14 s: the margin by which a run may overrun `--seconds`).
pub const MAX_TOTAL_TARGET_POINTS: usize = 100_000;

/// The most design variables a problem may have (free coordinates and timing, free timing
/// adding one per point): the local methods solve dense systems of this size at every step,
/// so that a step stays well under a second and `--seconds` holds.
pub const MAX_DESIGN_VARIABLES: usize = 500;

/// The most targets a problem may have.
pub const MAX_TARGETS: usize = 1_000;

/// The farthest `assemble_over` may reach from the initial pose, degrees (three turns): every
/// evaluation checks the assembly every 2 degrees of it.
pub const MAX_ASSEMBLE_OVER_DEG: f64 = 1080.0;

/// The unit of a target's angles and inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AngleUnit {
    /// Degrees (the default).
    #[default]
    Degrees,
    /// Radians.
    Radians,
}

impl AngleUnit {
    fn to_rad(self, v: f64) -> f64 {
        match self {
            AngleUnit::Degrees => v.to_radians(),
            AngleUnit::Radians => v,
        }
    }

    fn of_rad(self, v: f64) -> f64 {
        match self {
            AngleUnit::Degrees => v.to_degrees(),
            AngleUnit::Radians => v,
        }
    }

    fn degrees(self, v: f64) -> f64 {
        match self {
            AngleUnit::Degrees => v,
            AngleUnit::Radians => v.to_degrees(),
        }
    }

    fn name(self) -> &'static str {
        match self {
            AngleUnit::Degrees => "deg",
            AngleUnit::Radians => "rad",
        }
    }
}

/// How a target's points get their inputs (values in the target's angle unit).
#[derive(Debug, Clone, PartialEq)]
pub enum Timing {
    /// Each point at its given input.
    Prescribed(Vec<f64>),
    /// The given inputs shifted by a free common offset.
    Offset {
        /// One input per point, before the offset.
        inputs: Vec<f64>,
        /// The offset of the design as written (default 0, or the nearest bound).
        offset: Option<f64>,
        /// Bounds of the offset (default [-180, 180] degrees).
        bounds: Option<[f64; 2]>,
    },
    /// Every input free: the first within `first_bounds`, each next one advancing from the one
    /// before by 0 to `max_step` (decreasing where `descending`).
    Free {
        /// The inputs of the design as written (default: the first at 0, steps of a tenth of
        /// `max_step`).
        inputs: Option<Vec<f64>>,
        /// Bounds of the first input (default [-180, 180] degrees).
        first_bounds: Option<[f64; 2]>,
        /// Largest step between consecutive inputs (default 30 degrees).
        max_step: Option<f64>,
        /// The inputs decrease point by point.
        descending: bool,
    },
    /// No inputs: each point is matched to the nearest point of the trajectory swept over
    /// these inputs.
    Nearest(Vec<f64>),
}

impl Timing {
    /// The name a problem file uses for this timing.
    pub fn name(&self) -> &'static str {
        match self {
            Timing::Prescribed(_) => "prescribed",
            Timing::Offset { .. } => "offset",
            Timing::Free { .. } => "free",
            Timing::Nearest(_) => "none",
        }
    }
}

/// What a requested target follows, by the names of the mechanism's points and bodies.
#[derive(Debug, Clone, PartialEq)]
enum Follow {
    Centre {
        body: String,
        relative_to: String,
        frame: Option<String>,
    },
    Path {
        point: String,
    },
    Pose {
        point: String,
        segment: [String; 2],
    },
    Angle {
        segment: [String; 2],
    },
}

/// A target to add to a [`SynthesisBuilder`]: what it follows, its points and their timing.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetRequest {
    follows: Follow,
    points: Vec<[f64; 2]>,
    angles: Vec<f64>,
    count: usize,
    timing: Timing,
    weight: f64,
    unit: AngleUnit,
    absolute: bool,
    frame_given: bool,
    angle_length: Option<f64>,
}

impl TargetRequest {
    fn new(follows: Follow, points: Vec<[f64; 2]>, angles: Vec<f64>, timing: Timing) -> Self {
        let count = points.len().max(angles.len());
        TargetRequest {
            follows,
            points,
            angles,
            count,
            timing,
            weight: 1.0,
            unit: AngleUnit::Degrees,
            absolute: false,
            frame_given: false,
            angle_length: None,
        }
    }

    /// The instant centre of `body` relative to `relative_to` through `points` (in the
    /// ground's frame; see [`TargetRequest::in_frame`]).
    pub fn centre(
        body: &str,
        relative_to: &str,
        points: impl IntoIterator<Item = [f64; 2]>,
        timing: Timing,
    ) -> Self {
        let follows = Follow::Centre {
            body: body.into(),
            relative_to: relative_to.into(),
            frame: None,
        };
        Self::new(follows, points.into_iter().collect(), Vec::new(), timing)
    }

    /// The path of the moving point `point` through `points`.
    pub fn path(point: &str, points: impl IntoIterator<Item = [f64; 2]>, timing: Timing) -> Self {
        let follows = Follow::Path {
            point: point.into(),
        };
        Self::new(follows, points.into_iter().collect(), Vec::new(), timing)
    }

    /// Motion generation: `point` through the positions and the segment's direction through
    /// the angles of `poses` (`[x, y, angle]`, the angle from the x axis).
    pub fn pose(
        point: &str,
        segment: [&str; 2],
        poses: impl IntoIterator<Item = [f64; 3]>,
        timing: Timing,
    ) -> Self {
        let follows = Follow::Pose {
            point: point.into(),
            segment: segment.map(String::from),
        };
        let (points, angles) = poses.into_iter().map(|p| ([p[0], p[1]], p[2])).unzip();
        Self::new(follows, points, angles, timing)
    }

    /// Function generation: the segment's rotation from its initial pose through `angles`.
    pub fn angle(
        segment: [&str; 2],
        angles: impl IntoIterator<Item = f64>,
        timing: Timing,
    ) -> Self {
        let follows = Follow::Angle {
            segment: segment.map(String::from),
        };
        Self::new(follows, Vec::new(), angles.into_iter().collect(), timing)
    }

    /// A centre target's points are in the frame of `body` as it stands at the initial pose
    /// (`body` = the centre's own body: the moving centrode).
    pub fn in_frame(mut self, body: &str) -> Self {
        self.frame_given = true;
        if let Follow::Centre { frame, .. } = &mut self.follows {
            *frame = Some(body.into());
        }
        self
    }

    /// The weight w of the target's terms (default 1).
    pub fn weight(mut self, w: f64) -> Self {
        self.weight = w;
        self
    }

    /// The length that weighs the angle error of a pose or angle target (default: the
    /// problem's length scale).
    pub fn angle_length(mut self, length: f64) -> Self {
        self.angle_length = Some(length);
        self
    }

    /// The target's angles and inputs are in radians (default degrees).
    pub fn radians(mut self) -> Self {
        self.unit = AngleUnit::Radians;
        self
    }

    /// The target's angles and inputs are in `unit`.
    pub fn unit(mut self, unit: AngleUnit) -> Self {
        self.unit = unit;
        self
    }

    /// The inputs are the driver's angle (of its segment from the x axis, or of its body
    /// relative to the other body's base direction), not its rotation from the initial pose.
    pub fn absolute_inputs(mut self) -> Self {
        self.absolute = true;
        self
    }
}

/// The constraints on a design, each off unless set (lengths in the mechanism's unit).
#[derive(Debug, Clone, Default, PartialEq)]
struct Limits {
    min_link_length: Option<f64>,
    max_link_length: Option<f64>,
    min_separation: Option<f64>,
    min_ternary_angle_deg: Option<f64>,
    pivot_region: Option<([f64; 2], [f64; 2])>,
    transmission_angle_deg: Option<[f64; 2]>,
    /// An actuator's two mounting points and its length window.
    actuator: Option<([String; 2], [f64; 2])>,
    singular_margin: Option<f64>,
    grashof: Option<Grashof>,
}

/// Builds a validated [`SynthesisProblem`] (see the [module](self) example).
#[derive(Debug, Clone)]
pub struct SynthesisBuilder {
    mech: Mechanism,
    title: String,
    units: String,
    free: Vec<String>,
    bounds: Option<[f64; 2]>,
    bounds_for: Vec<(String, [f64; 2])>,
    targets: Vec<TargetRequest>,
    assemble_over: Option<[f64; 2]>,
    motion_step_deg: Option<f64>,
    length_scale: Option<f64>,
    penalty_weight: f64,
    constraint_weight: f64,
    far_distance: Option<f64>,
    tolerance: Option<f64>,
    limits: Limits,
}

impl SynthesisProblem {
    /// A builder of a synthesis problem on `mech`.
    pub fn builder(mech: Mechanism) -> SynthesisBuilder {
        SynthesisBuilder {
            mech,
            title: String::new(),
            units: String::new(),
            free: Vec::new(),
            bounds: None,
            bounds_for: Vec::new(),
            targets: Vec::new(),
            assemble_over: None,
            motion_step_deg: None,
            length_scale: None,
            penalty_weight: 1.0,
            constraint_weight: 1e3,
            far_distance: None,
            tolerance: None,
            limits: Limits::default(),
        }
    }
}

impl SynthesisBuilder {
    /// Free text shown in reports.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = title.into();
        self
    }

    /// The unit of length shown with every length reported (`"mm"`).
    pub fn length_unit(mut self, unit: impl Into<String>) -> Self {
        self.units = unit.into();
        self
    }

    /// Free initial coordinates: point names (both coordinates) or `"P.x"` / `"P.y"`.
    pub fn free<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.free.extend(names.into_iter().map(Into::into));
        self
    }

    /// The bounds of every free coordinate.
    pub fn bounds(mut self, lower: f64, upper: f64) -> Self {
        self.bounds = Some([lower, upper]);
        self
    }

    /// The bounds of one free coordinate (`"P.x"`) or point (`"P"`), replacing the default.
    pub fn bounds_for(mut self, name: impl Into<String>, lower: f64, upper: f64) -> Self {
        self.bounds_for.push((name.into(), [lower, upper]));
        self
    }

    /// Adds a target.
    pub fn target(mut self, target: TargetRequest) -> Self {
        self.targets.push(target);
        self
    }

    /// The input must turn through `[from, to]` degrees of phi on the initial pose's branch.
    pub fn assemble_over(mut self, from_deg: f64, to_deg: f64) -> Self {
        self.assemble_over = Some([from_deg, to_deg]);
        self
    }

    /// The largest step, degrees of the input, between the samples of the motion between
    /// consecutive target inputs (0: the target inputs alone; default 2).
    pub fn motion_step_deg(mut self, step: f64) -> Self {
        self.motion_step_deg = Some(step);
        self
    }

    /// The length scale L (default: the largest distance of a point from the centroid).
    pub fn length_scale(mut self, length: f64) -> Self {
        self.length_scale = Some(length);
        self
    }

    /// The weight mu of the assembly penalty mu (1/2 |Phi|^2) / L^2 (default 1).
    pub fn penalty_weight(mut self, w: f64) -> Self {
        self.penalty_weight = w;
        self
    }

    /// The weight rho of the constraint penalty rho max(0, g)^2 (default 1e3).
    pub fn constraint_weight(mut self, w: f64) -> Self {
        self.constraint_weight = w;
        self
    }

    /// The bound R of the smooth distance of a centre (default 10 L).
    pub fn far_distance(mut self, r: f64) -> Self {
        self.far_distance = Some(r);
        self
    }

    /// The objective counted as a success in comparisons.
    pub fn tolerance(mut self, f: f64) -> Self {
        self.tolerance = Some(f);
        self
    }

    /// The shortest distance between two joints of a body.
    pub fn min_link_length(mut self, l: f64) -> Self {
        self.limits.min_link_length = Some(l);
        self
    }

    /// The longest distance between two joints of a body.
    pub fn max_link_length(mut self, l: f64) -> Self {
        self.limits.max_link_length = Some(l);
        self
    }

    /// The shortest distance between two points of a body that the design moves.
    pub fn min_separation(mut self, l: f64) -> Self {
        self.limits.min_separation = Some(l);
        self
    }

    /// The smallest angle, degrees, of a triangle of three joints of a body.
    pub fn min_ternary_angle_deg(mut self, a: f64) -> Self {
        self.limits.min_ternary_angle_deg = Some(a);
        self
    }

    /// The box the fixed pivots must stay in.
    pub fn pivot_region(mut self, x: [f64; 2], y: [f64; 2]) -> Self {
        self.limits.pivot_region = Some((x, y));
        self
    }

    /// The window of the transmission angles at every target input, degrees.
    pub fn transmission_angle_deg(mut self, min: f64, max: f64) -> Self {
        self.limits.transmission_angle_deg = Some([min, max]);
        self
    }

    /// A linear actuator between the points `between` (of different bodies; the design may
    /// move them): its length |x_b - x_a| within `length` = [min, max] at every target input,
    /// the stroke it must make and the lengths it can take.
    pub fn actuator_length(mut self, between: [impl Into<String>; 2], length: [f64; 2]) -> Self {
        let [a, b] = between;
        self.limits.actuator = Some(([a.into(), b.into()], length));
        self
    }

    /// The smallest clearance of every dyad from its singular configuration (0: off;
    /// default 0.01 L).
    pub fn singular_margin(mut self, margin: f64) -> Self {
        self.limits.singular_margin = Some(margin);
        self
    }

    /// The Grashof class required of the four-bar loop with the ground.
    pub fn grashof(mut self, class: Grashof) -> Self {
        self.limits.grashof = Some(class);
        self
    }

    /// Validates everything and builds the problem.
    pub fn build(self) -> Result<SynthesisProblem, SynthesisError> {
        let mech = &self.mech;
        if mech.input_kind().is_length() {
            return Err(err(
                SynthesisPart::Targets,
                "the mechanism is driven by a length (an actuator or a slide's travel), which synthesis does not take yet: synthesize it driven by a rotation (with `actuator` to keep an actuator's length within its range) and analyze the result driven by the actuator",
            ));
        }
        let bounds = self.bounds.ok_or_else(|| {
            err(
                SynthesisPart::Bounds,
                "give the bounds of the free coordinates",
            )
        })?;
        check_bounds(SynthesisPart::Bounds, bounds)?;
        let x0_base = mech.initial_coordinates();
        let mut variables = self.free_variables(bounds)?;
        let length = match self.length_scale {
            None => mech.length_scale(),
            Some(l) if l.is_finite() && l > 0.0 && l <= MAX_COORDINATE => l,
            Some(l) => {
                return Err(err(
                    SynthesisPart::Setting("length_scale"),
                    format!(
                        "must be positive and at most {MAX_COORDINATE:e}, got {}",
                        number(l)
                    ),
                ))
            }
        };
        let penalty_weight = non_negative("penalty_weight", self.penalty_weight)?;
        let constraint_weight = non_negative("constraint_weight", self.constraint_weight)?;
        let far_distance = match self.far_distance {
            Some(r) if !(r.is_finite() && r > 0.0 && r <= MAX_COORDINATE) => {
                return Err(err(
                    SynthesisPart::Setting("far_distance"),
                    format!("must be positive and at most {MAX_COORDINATE:e}, got {r}"),
                ))
            }
            Some(r) => r,
            None => 10.0 * length,
        };
        if let Some(t) = self.tolerance {
            non_negative("tolerance", t)?;
        }
        if self.targets.is_empty() {
            return Err(err(SynthesisPart::Targets, "no targets"));
        }
        if self.targets.len() > MAX_TARGETS {
            return Err(err(
                SynthesisPart::Targets,
                format!(
                    "{} targets; at most {MAX_TARGETS} are allowed",
                    self.targets.len()
                ),
            ));
        }
        let total: usize = self.targets.iter().map(|t| t.count).sum();
        if total > MAX_TOTAL_TARGET_POINTS {
            return Err(err(
                SynthesisPart::Targets,
                format!(
                    "{total} target points in all; at most {MAX_TOTAL_TARGET_POINTS} are allowed"
                ),
            ));
        }
        let mut targets = Vec::new();
        for (t, request) in self.targets.iter().enumerate() {
            let target = target(mech, length, t, request, &mut variables)
                .map_err(|message| err(SynthesisPart::Target(t), message))?;
            targets.push(target);
        }
        if variables.len() > MAX_DESIGN_VARIABLES {
            return Err(err(
                SynthesisPart::Targets,
                format!(
                    "{} design variables (free coordinates, and the timing: free timing adds \
                     one per point); at most {MAX_DESIGN_VARIABLES} are allowed",
                    variables.len()
                ),
            ));
        }
        if let Some(range) = self.assemble_over {
            targets.push(assemble_over(mech, range)?);
        }
        let step = match self.motion_step_deg {
            None => DEFAULT_MOTION_STEP_DEG,
            Some(d) if d.is_finite() && d >= 0.0 && (d == 0.0 || d >= 0.01) => d,
            Some(d) => {
                return Err(err(
                    SynthesisPart::Setting("motion_step_deg"),
                    format!(
                        "must be 0 (off) or at least 0.01 degrees, got {}",
                        number(d)
                    ),
                ))
            }
        };
        if step > 0.0 {
            let mut samples = 0;
            for t in 0..self.targets.len() {
                if let Some(b) = between(&targets, t, &variables, step.to_radians()) {
                    samples += b.n_inputs();
                    targets.push(b);
                }
                if samples > MAX_MOTION_SAMPLES {
                    return Err(err(
                        SynthesisPart::Setting("motion_step_deg"),
                        format!(
                            "{} degrees gives more than {MAX_MOTION_SAMPLES} samples of the \
                             motion between the target inputs; choose a larger step",
                            number(step)
                        ),
                    ));
                }
            }
        }
        let mut constraints = constraints(mech, &self.limits, length)?;
        if constraints.min_separation.is_some() {
            let mut free = vec![false; mech.points.len()];
            for v in &variables {
                if let VariableKind::Coordinate(i) = v.kind {
                    free[i / 2] = true;
                }
            }
            for body in &mech.bodies {
                for (i, &a) in body.points.iter().enumerate() {
                    for &b in &body.points[i + 1..] {
                        if free[a] || free[b] {
                            constraints.separated.push((a, b));
                        }
                    }
                }
            }
        }
        // Slides with a point among the design variables: their pin is placed on the guide.
        let is_free = |p: usize| {
            variables
                .iter()
                .any(|v| matches!(v.kind, VariableKind::Coordinate(c) if c / 2 == p))
        };
        let projected: Vec<(usize, usize, usize)> = self
            .mech
            .slides
            .iter()
            .filter(|s| is_free(s.point) || is_free(s.on.0) || is_free(s.on.1))
            .map(|s| (s.point, s.on.0, s.on.1))
            .collect();
        for (k, s) in self.mech.slides.iter().enumerate() {
            let placed = |p: usize| {
                projected
                    .iter()
                    .any(|q| q.0 == p && q != &(s.point, s.on.0, s.on.1))
            };
            if projected.iter().any(|q| q.0 == s.point)
                && self
                    .mech
                    .slides
                    .iter()
                    .filter(|t| t.point == s.point)
                    .count()
                    > 1
            {
                return Err(err(
                    SynthesisPart::FreeList,
                    format!(
                        "\"{}\" slides on more than one guide; the points of such slides cannot be design variables",
                        self.mech.points[s.point].name
                    ),
                ));
            }
            if projected.iter().any(|q| q == &(s.point, s.on.0, s.on.1))
                && (placed(s.on.0) || placed(s.on.1))
            {
                return Err(err(
                    SynthesisPart::FreeList,
                    format!(
                        "a guide point of slide {} is the pin of another slide with a point among the design variables; they cannot be placed one on the other",
                        k + 1
                    ),
                ));
            }
        }
        Ok(SynthesisProblem {
            projected,
            title: self.title,
            units: self.units,
            mech: self.mech,
            x0_base,
            variables,
            targets,
            penalty_weight,
            far_distance,
            length,
            constraints,
            constraint_weight,
            tolerance: self.tolerance,
        })
    }

    /// The coordinate variables, each with its bounds, the initial design inside them.
    fn free_variables(&self, bounds: [f64; 2]) -> Result<Vec<Variable>, SynthesisError> {
        let mech = &self.mech;
        let mut variables: Vec<Variable> = Vec::new();
        let x0 = mech.initial_coordinates();
        for (k, name) in self.free.iter().enumerate() {
            let part = SynthesisPart::Free(k);
            let (p, c) = parse_coordinate(mech, name).ok_or_else(|| {
                err(
                    part.clone(),
                    format!("\"{name}\" is not a point or a coordinate (\"P\", \"P.x\", \"P.y\")"),
                )
            })?;
            for c in c.map_or(vec![0, 1], |c| vec![c]) {
                let index = 2 * p + c;
                let name = format!("{}.{}", mech.points[p].name, ["x", "y"][c]);
                if variables
                    .iter()
                    .any(|v| v.kind == VariableKind::Coordinate(index))
                {
                    return Err(err(part, format!("coordinate {name} is listed twice")));
                }
                variables.push(Variable {
                    name,
                    lower: bounds[0],
                    upper: bounds[1],
                    initial: x0[index],
                    kind: VariableKind::Coordinate(index),
                });
            }
        }
        if variables.is_empty() {
            return Err(err(SynthesisPart::FreeList, "no free coordinates"));
        }
        for (key, b) in &self.bounds_for {
            let part = SynthesisPart::BoundsFor(key.clone());
            let b = check_bounds(part.clone(), *b)?;
            let (p, c) = parse_coordinate(mech, key).ok_or_else(|| {
                err(
                    part.clone(),
                    format!("\"{key}\" is not a point or a coordinate"),
                )
            })?;
            let mut hit = false;
            for v in variables.iter_mut() {
                if let VariableKind::Coordinate(i) = v.kind {
                    if i / 2 == p && c.is_none_or(|c| i % 2 == c) {
                        v.lower = b[0];
                        v.upper = b[1];
                        hit = true;
                    }
                }
            }
            if !hit {
                return Err(err(part, format!("\"{key}\" is not free")));
            }
        }
        for v in &variables {
            if let VariableKind::Coordinate(i) = v.kind {
                if x0[i] < v.lower || x0[i] > v.upper {
                    return Err(err(
                        SynthesisPart::Point(mech.points[i / 2].name.clone()),
                        format!(
                            "initial {} = {} lies outside its bounds [{}, {}]",
                            v.name, x0[i], v.lower, v.upper
                        ),
                    ));
                }
            }
        }
        Ok(variables)
    }
}

fn err(part: SynthesisPart, message: impl Into<String>) -> SynthesisError {
    SynthesisError {
        part,
        message: message.into(),
    }
}

/// `[lo, hi]`, finite, within the coordinate limit and increasing.
fn check_bounds(part: SynthesisPart, b: [f64; 2]) -> Result<[f64; 2], SynthesisError> {
    if !(b[0].is_finite() && b[1].is_finite()) {
        Err(err(
            part,
            format!("bounds [{}, {}] must be finite", b[0], b[1]),
        ))
    } else if b[0].abs().max(b[1].abs()) > MAX_COORDINATE {
        Err(err(
            part,
            format!(
                "bounds [{}, {}] reach beyond {MAX_COORDINATE:e}, the largest coordinate a \
                 mechanism may use",
                number(b[0]),
                number(b[1])
            ),
        ))
    } else if b[0] >= b[1] {
        Err(err(
            part,
            format!("bounds [{}, {}] are inverted or empty", b[0], b[1]),
        ))
    } else {
        Ok(b)
    }
}

/// A finite value >= 0 and at most [`MAX_WEIGHT`].
fn non_negative(setting: &'static str, v: f64) -> Result<f64, SynthesisError> {
    if (0.0..=MAX_WEIGHT).contains(&v) {
        Ok(v)
    } else {
        Err(err(
            SynthesisPart::Setting(setting),
            format!(
                "must be finite, non-negative and at most {MAX_WEIGHT:e}, got {}",
                number(v)
            ),
        ))
    }
}

/// A point name (both coordinates) or `P.x` / `P.y`.
fn parse_coordinate(mech: &Mechanism, s: &str) -> Option<(usize, Option<usize>)> {
    if let Some(p) = mech.point_index(s) {
        return Some((p, None));
    }
    let (name, c) = s.rsplit_once('.')?;
    let p = mech.point_index(name)?;
    match c {
        "x" => Some((p, Some(0))),
        "y" => Some((p, Some(1))),
        _ => None,
    }
}

/// One target: what it follows, its points and how they get their inputs; the message of
/// what is wrong otherwise.
fn target(
    mech: &Mechanism,
    length: f64,
    t: usize,
    request: &TargetRequest,
    variables: &mut Vec<Variable>,
) -> Result<Target, String> {
    let (follows, name) = follows(mech, length, request)?;
    if !(0.0..=MAX_WEIGHT).contains(&request.weight) {
        return Err(format!(
            "weight must be finite, non-negative and at most {MAX_WEIGHT:e}, got {}",
            number(request.weight)
        ));
    }
    if request.count == 0 {
        return Err("no target points".into());
    }
    if request.count > MAX_TARGET_POINTS {
        return Err(format!(
            "{} points; a target may have at most {MAX_TARGET_POINTS}",
            request.count
        ));
    }
    for (i, p) in request.points.iter().enumerate() {
        check_value(i, p[0])?;
        check_value(i, p[1])?;
    }
    for (i, &a) in request.angles.iter().enumerate() {
        check_value(i, a)?;
    }
    let unit = request.unit;
    let points = match follows {
        Follows::Angle { .. } => vec![Vec2::zeros(); request.count],
        _ => request
            .points
            .iter()
            .map(|p| Vec2::new(p[0], p[1]))
            .collect(),
    };
    let angles = request.angles.iter().map(|&a| unit.to_rad(a)).collect();
    let inputs = input_model(t, request, variables)?;
    if request.absolute && matches!(request.timing, Timing::Nearest(_)) {
        return Err("timing \"none\" sweeps phi; use input_reference = \"initial\"".into());
    }
    Ok(Target {
        name,
        follows,
        weight: request.weight,
        points,
        angles,
        inputs,
        absolute: request.absolute,
        degrees: unit == AngleUnit::Degrees,
        assembly_only: false,
    })
}

/// A target value: finite and within the coordinate limit.
fn check_value(i: usize, v: f64) -> Result<(), String> {
    if !v.is_finite() {
        Err(format!("point {} is not finite", i + 1))
    } else if v.abs() > MAX_COORDINATE {
        Err(format!(
            "point {} has a value beyond {MAX_COORDINATE:e}, the largest coordinate a mechanism \
             may use",
            i + 1
        ))
    } else {
        Ok(())
    }
}

/// The centre (reachable by Kennedy's theorem) or the moving point a target follows, and the
/// target's name for reports.
fn follows(
    mech: &Mechanism,
    scale: f64,
    request: &TargetRequest,
) -> Result<(Follows, String), String> {
    let body = |n: &str, key: &str| -> Result<usize, String> {
        mech.body_index(n)
            .ok_or_else(|| format!("`{key}`: {}", unknown_name("body", n, mech.body_names())))
    };
    let kind = match request.follows {
        Follow::Centre { .. } => "icr",
        Follow::Path { .. } => "path",
        Follow::Pose { .. } => "pose",
        Follow::Angle { .. } => "angle",
    };
    if request.frame_given && kind != "icr" {
        return Err(format!("`frame` does not apply to a {kind} target"));
    }
    if request.angle_length.is_some() && matches!(kind, "icr" | "path") {
        return Err(format!("`angle_length` does not apply to a {kind} target"));
    }
    let moving_point = |n: &str| -> Result<usize, String> {
        let p = mech
            .point_index(n)
            .ok_or_else(|| unknown_name("point", n, mech.point_names()))?;
        if mech.points[p].fixed {
            return Err(format!("point \"{n}\" is fixed; its path is a point"));
        }
        Ok(p)
    };
    // A segment of two points of one moving body, and the length weighing its angle.
    let segment = |[a, b]: &[String; 2]| -> Result<(usize, usize, f64), String> {
        let idx = |n: &String| {
            mech.point_index(n).ok_or_else(|| {
                format!(
                    "`segment`: {}",
                    unknown_name("point", n, mech.point_names())
                )
            })
        };
        let (pa, pb) = (idx(a)?, idx(b)?);
        if pa == pb {
            return Err(format!("`segment` names \"{a}\" twice"));
        }
        let shared = mech.bodies.iter().enumerate().any(|(i, body)| {
            i != mech.ground && body.points.contains(&pa) && body.points.contains(&pb)
        });
        if !shared {
            return Err(format!(
                "`segment` [\"{a}\", \"{b}\"] must be two points of one moving body"
            ));
        }
        let length = request.angle_length.unwrap_or(scale);
        if !(length.is_finite() && length > 0.0) {
            return Err(format!(
                "angle_length must be positive and finite, got {length}"
            ));
        }
        Ok((pa, pb, length))
    };
    match &request.follows {
        Follow::Centre {
            body: b,
            relative_to: r,
            frame,
        } => {
            let (b, r) = (body(b, "body")?, body(r, "relative_to")?);
            let (bn, rn) = (&mech.bodies[b].name, &mech.bodies[r].name);
            if b == r {
                return Err("a body has no centre relative to itself".into());
            }
            if !KennedyPlan::new(mech).reaches(b, r) {
                return Err(format!(
                    "the centre of {bn} relative to {rn} is not reachable by Kennedy's \
                     theorem, which synthesis needs for exact gradients"
                ));
            }
            let frame = match frame {
                Some(f) => Some(body(f, "frame")?).filter(|&f| f != mech.ground),
                None => None,
            };
            let name = match frame {
                Some(f) => format!(
                    "centre of {bn} relative to {rn} in the frame of {}",
                    mech.bodies[f].name
                ),
                None => format!("centre of {bn} relative to {rn}"),
            };
            let follows = Follows::Icr {
                body: b,
                relative_to: r,
                frame,
            };
            Ok((follows, name))
        }
        Follow::Path { point } => {
            let p = moving_point(point)?;
            Ok((Follows::Path { point: p }, format!("path of {point}")))
        }
        Follow::Pose { point, segment: s } => {
            let p = moving_point(point)?;
            let (a, b, length) = segment(s)?;
            let name = format!(
                "pose of {point} and {}-{}",
                mech.points[a].name, mech.points[b].name
            );
            let follows = Follows::Pose {
                point: p,
                a,
                b,
                length,
            };
            Ok((follows, name))
        }
        Follow::Angle { segment: s } => {
            let (a, b, length) = segment(s)?;
            let name = format!(
                "rotation of {}-{}",
                mech.points[a].name, mech.points[b].name
            );
            Ok((Follows::Angle { a, b, length }, name))
        }
    }
}

/// How the target's points get their inputs (radians of phi), adding the timing variables.
fn input_model(
    t: usize,
    request: &TargetRequest,
    variables: &mut Vec<Variable>,
) -> Result<InputModel, String> {
    let unit = request.unit;
    let n = request.count;
    // Every input phi within MAX_INPUT_DEG of the initial pose (the sweep walks to each).
    let within_turns = |values: &[f64], what: &dyn Fn(usize) -> String| -> Result<(), String> {
        match values
            .iter()
            .position(|&v| unit.degrees(v).abs() > MAX_INPUT_DEG)
        {
            Some(i) => Err(format!(
                "{} ({} {}) is beyond {MAX_INPUT_DEG} deg (a thousand turns) from the initial \
                 pose",
                what(i),
                number(values[i]),
                unit.name()
            )),
            None => Ok(()),
        }
    };
    let count = |what: &str, inputs: &[f64]| -> Result<(), String> {
        if inputs.len() != n {
            return Err(format!(
                "{} {what} for {n} points: give one per point",
                inputs.len()
            ));
        }
        if let Some(i) = inputs.iter().position(|v| !v.is_finite()) {
            return Err(format!("the input of point {} is not finite", i + 1));
        }
        within_turns(inputs, &|i| format!("the input of point {}", i + 1))
    };
    let bounds_of = |b: Option<[f64; 2]>, key: &str| -> Result<[f64; 2], String> {
        let pi = std::f64::consts::PI;
        let b = b
            .map(|b| [unit.to_rad(b[0]), unit.to_rad(b[1])])
            .unwrap_or([-pi, pi]);
        if !(b[0].is_finite() && b[1].is_finite()) || b[0] >= b[1] {
            return Err(format!(
                "{key} [{}, {}] must be finite and increasing",
                b[0], b[1]
            ));
        }
        Ok(b)
    };
    Ok(match &request.timing {
        Timing::Prescribed(inputs) => {
            count("inputs", inputs)?;
            InputModel::Prescribed {
                base: inputs.iter().map(|&v| unit.to_rad(v)).collect(),
            }
        }
        Timing::Offset {
            inputs,
            offset,
            bounds,
        } => {
            count("inputs", inputs)?;
            let base = inputs.iter().map(|&v| unit.to_rad(v)).collect();
            let b = bounds_of(*bounds, "offset_bounds")?;
            let reach = inputs.iter().fold(0.0f64, |m, v| m.max(v.abs()))
                + unit.of_rad(b[0]).abs().max(unit.of_rad(b[1]).abs());
            within_turns(&[reach], &|_| {
                "the largest input with the largest offset of offset_bounds".to_string()
            })?;
            let initial = match offset {
                None => 0.0f64.clamp(b[0], b[1]),
                Some(o) => {
                    let o_rad = unit.to_rad(*o);
                    if !(b[0]..=b[1]).contains(&o_rad) {
                        return Err(format!(
                            "offset {} lies outside offset_bounds [{}, {}] ({})",
                            number(*o),
                            number(unit.of_rad(b[0])),
                            number(unit.of_rad(b[1])),
                            unit.name()
                        ));
                    }
                    o_rad
                }
            };
            variables.push(Variable {
                name: format!("target{}.offset", t + 1),
                lower: b[0],
                upper: b[1],
                initial,
                kind: VariableKind::Offset { target: t },
            });
            InputModel::Offset {
                base,
                var: variables.len() - 1,
            }
        }
        Timing::Free {
            inputs,
            first_bounds,
            max_step,
            descending,
        } => {
            let b = bounds_of(*first_bounds, "offset_bounds")?;
            let first = variables.len();
            let max_step = match max_step {
                Some(s) => unit.to_rad(*s),
                None => DEFAULT_MAX_INPUT_STEP_DEG.to_radians(),
            };
            if !(max_step.is_finite() && max_step > 0.0) {
                return Err("max_input_step must be positive".into());
            }
            if max_step > MAX_INPUT_STEP_DEG.to_radians() * (1.0 + 1e-12) {
                return Err(format!(
                    "max_input_step ({} {}) is more than a turn ({MAX_INPUT_STEP_DEG} deg)",
                    number(unit.of_rad(max_step)),
                    unit.name()
                ));
            }
            // The farthest the inputs can go: the first at a bound, every step the largest.
            let reach = unit.of_rad(b[0].abs().max(b[1].abs()) + (n - 1) as f64 * max_step);
            within_turns(&[reach], &|_| {
                format!("the farthest input ({n} points, steps up to max_input_step from offset_bounds)")
            })?;
            // The inputs as written, else 0 and a tenth of the largest step.
            let given: Option<Vec<f64>> = match inputs {
                Some(g) => {
                    count("inputs", g)?;
                    Some(g.iter().map(|&v| unit.to_rad(v)).collect())
                }
                None => None,
            };
            let direction = if *descending { -1.0 } else { 1.0 };
            let first_value = match &given {
                Some(g) => {
                    if !(b[0]..=b[1]).contains(&g[0]) {
                        return Err(format!(
                            "the first point's input {} lies outside offset_bounds [{}, {}] ({})",
                            number(unit.of_rad(g[0])),
                            number(unit.of_rad(b[0])),
                            number(unit.of_rad(b[1])),
                            unit.name()
                        ));
                    }
                    g[0]
                }
                None => 0.0f64.clamp(b[0], b[1]),
            };
            variables.push(Variable {
                name: format!("target{}.input1", t + 1),
                lower: b[0],
                upper: b[1],
                initial: first_value,
                kind: VariableKind::FreeInput {
                    target: t,
                    index: 0,
                },
            });
            for i in 1..n {
                let step = match &given {
                    Some(g) => {
                        let step = direction * (g[i] - g[i - 1]);
                        // Round-off of decimal inputs: a step a hair outside its bounds is on
                        // them.
                        let slack = 1e-12 * (1.0 + g[i].abs().max(g[i - 1].abs()));
                        if !(-slack..=max_step + slack).contains(&step) {
                            return Err(format!(
                                "points {} and {}: with free timing the inputs advance by 0 to \
                                 max_input_step = {} {} (in the sense of input_scale), here by {}",
                                i,
                                i + 1,
                                number(unit.of_rad(max_step)),
                                unit.name(),
                                number(unit.of_rad(step))
                            ));
                        }
                        step.clamp(0.0, max_step)
                    }
                    None => 0.1 * max_step,
                };
                variables.push(Variable {
                    name: format!("target{}.step{}", t + 1, i + 1),
                    lower: 0.0,
                    upper: max_step,
                    initial: step,
                    kind: VariableKind::FreeInput {
                        target: t,
                        index: i,
                    },
                });
            }
            InputModel::Free { first, direction }
        }
        Timing::Nearest(grid) => {
            if grid.is_empty() {
                return Err("no inputs to sweep".into());
            }
            if let Some(i) = grid.iter().position(|v| !v.is_finite()) {
                return Err(format!("swept input {} is not finite", i + 1));
            }
            within_turns(grid, &|i| format!("swept input {}", i + 1))?;
            InputModel::Nearest {
                grid: grid.iter().map(|&v| unit.to_rad(v)).collect(),
            }
        }
    })
}

/// Samples of the motion between the inputs of target t, at most `step` radians apart (an
/// assembly-only target); None for a target without gaps wider than `step` or whose inputs
/// are a grid. Prescribed and offset inputs keep their order, so the samples lie between
/// neighbours in ascending order; free inputs advance point by point by at most their steps'
/// upper bound, and every gap gets the samples that bound needs.
fn between(targets: &[Target], t: usize, variables: &[Variable], step: f64) -> Option<Target> {
    let tg = &targets[t];
    let mut at = Vec::new();
    // A gap of more than a turn is sampled as a turn (the motion repeats).
    let turn = 2.0 * std::f64::consts::PI;
    let mut fill = |i: usize, j: usize, gap: f64| {
        let n = (gap.abs().min(turn) / step).ceil() as usize;
        for m in 1..n {
            at.push((i, j, m as f64 / n as f64));
        }
    };
    match &tg.inputs {
        InputModel::Prescribed { base } | InputModel::Offset { base, .. } => {
            let mut order: Vec<usize> = (0..base.len()).collect();
            order.sort_by(|&a, &b| base[a].total_cmp(&base[b]));
            for w in order.windows(2) {
                fill(w[0], w[1], base[w[1]] - base[w[0]]);
            }
        }
        InputModel::Free { first, .. } => {
            for i in 1..tg.points.len() {
                fill(i - 1, i, variables[first + i].upper);
            }
        }
        InputModel::Nearest { .. } | InputModel::Between { .. } => {}
    }
    (!at.is_empty()).then(|| Target {
        name: format!("motion between the inputs of {}", tg.name),
        follows: tg.follows,
        weight: tg.weight,
        points: Vec::new(),
        angles: Vec::new(),
        inputs: InputModel::Between { of: t, at },
        absolute: tg.absolute,
        degrees: tg.degrees,
        assembly_only: true,
    })
}

/// `assemble_over = [from, to]`: a target without points whose inputs, every 2 degrees from
/// `from` to `to`, add the assembly penalty where the design does not assemble.
fn assemble_over(mech: &Mechanism, range: [f64; 2]) -> Result<Target, SynthesisError> {
    let part = SynthesisPart::Setting("assemble_over");
    if !(range[0].is_finite() && range[1].is_finite()) || range[0] >= range[1] {
        return Err(err(
            part,
            format!(
                "[{}, {}] must be finite and increasing (degrees)",
                range[0], range[1]
            ),
        ));
    }
    if range[0] < -MAX_ASSEMBLE_OVER_DEG || range[1] > MAX_ASSEMBLE_OVER_DEG {
        return Err(err(
            part,
            format!(
                "[{}, {}] reaches beyond {MAX_ASSEMBLE_OVER_DEG} degrees (three turns) from the \
                 initial pose",
                number(range[0]),
                number(range[1])
            ),
        ));
    }
    if range[0] > 0.0 || range[1] < 0.0 {
        return Err(err(
            part,
            format!(
                "[{}, {}] must contain 0, the initial pose, from which the branch is followed",
                range[0], range[1]
            ),
        ));
    }
    let n = ((range[1] - range[0]) / 2.0).ceil().max(1.0) as usize;
    let grid = (0..=n)
        .map(|k| (range[0] + (range[1] - range[0]) * k as f64 / n as f64).to_radians())
        .collect();
    Ok(Target {
        name: format!("assembly over {} to {} deg", range[0], range[1]),
        follows: Follows::Path {
            point: mech.moving[0],
        },
        weight: 0.0,
        points: Vec::new(),
        angles: Vec::new(),
        inputs: InputModel::Nearest { grid },
        absolute: false,
        degrees: true,
        assembly_only: true,
    })
}

/// The Grashof class required: the four-bar loop with the ground and the position in it of
/// the link that must be the shortest.
fn grashof(
    mech: &Mechanism,
    class: Grashof,
) -> Result<(FourBarLoop, usize, Grashof), SynthesisError> {
    let part = SynthesisPart::Setting("grashof");
    let loops: Vec<FourBarLoop> = mech
        .four_bar_loops()
        .into_iter()
        .filter(|l| l.bodies[0] == mech.ground)
        .collect();
    let [l] = loops.as_slice() else {
        return Err(err(
            part,
            format!(
                "needs exactly one four-bar loop with the ground; this mechanism has {}",
                loops.len()
            ),
        ));
    };
    let driven = match mech.driver {
        Driver::Segment { body, .. } => body,
        Driver::Relative { body, .. } => body,
        Driver::Distance { .. } | Driver::Travel { .. } => {
            return Err(err(
                part,
                "a Grashof class needs a rotation driver; this mechanism is driven by a length",
            ))
        }
    };
    let shortest = match class {
        Grashof::DoubleCrank => 0,
        Grashof::DoubleRocker => 2,
        Grashof::CrankRocker => match l.bodies.iter().position(|&b| b == driven) {
            Some(k @ (1 | 3)) => k,
            _ => {
                return Err(err(
                    part,
                    "\"crank-rocker\" needs the driver on a link at the ground (the crank)",
                ))
            }
        },
        other => {
            return Err(err(
                part,
                format!(
                    "\"{}\" cannot be required (choose crank-rocker, double-crank or \
                     double-rocker)",
                    other.name()
                ),
            ))
        }
    };
    Ok((l.clone(), shortest, class))
}

/// The geometric and kinematic constraints, in radians where they are given in degrees.
fn constraints(
    mech: &Mechanism,
    limits: &Limits,
    scale: f64,
) -> Result<Constraints, SynthesisError> {
    let length =
        |setting: &'static str, v: Option<f64>| v.map(|v| non_negative(setting, v)).transpose();
    let mut c = Constraints {
        min_link_length: length("min_link_length", limits.min_link_length)?,
        max_link_length: length("max_link_length", limits.max_link_length)?,
        min_separation: length("min_separation", limits.min_separation)?,
        separated: Vec::new(),
        min_ternary_angle: length("min_ternary_angle_deg", limits.min_ternary_angle_deg)?
            .map(f64::to_radians),
        pivot_region: limits
            .pivot_region
            .map(|(x, y)| {
                Ok::<_, SynthesisError>((
                    check_bounds(SynthesisPart::Setting("pivot_region.x"), x)?,
                    check_bounds(SynthesisPart::Setting("pivot_region.y"), y)?,
                ))
            })
            .transpose()?,
        transmission_angle: limits
            .transmission_angle_deg
            .map(|w| {
                check_bounds(SynthesisPart::Setting("transmission_angle_deg"), w)
                    .map(|w| [w[0].to_radians(), w[1].to_radians()])
            })
            .transpose()?,
        link_joints: mech
            .bodies
            .iter()
            .map(|b| {
                b.points
                    .iter()
                    .copied()
                    .filter(|&p| {
                        // A slide's pin joins its body to the guide's.
                        mech.bodies_of_point(p).len() >= 2
                            || mech.slides.iter().any(|s| s.point == p)
                    })
                    .collect()
            })
            .collect(),
        transmission_joints: Vec::new(),
        singular_margin: None,
        pose_conditions: Vec::new(),
        grashof: limits.grashof.map(|g| grashof(mech, g)).transpose()?,
    };
    if let (Some(a), Some(b)) = (c.min_link_length, c.max_link_length) {
        if a >= b {
            return Err(err(
                SynthesisPart::Setting("max_link_length"),
                format!("{b} is not above min_link_length = {a}"),
            ));
        }
    }
    if let Some([min, max]) = c.transmission_angle {
        c.transmission_joints = mech.transmissions();
        if c.transmission_joints.is_empty() {
            return Err(err(
                SynthesisPart::Setting("transmission_angle_deg"),
                "no joint of two moving links closes a dyad or joins two binary links, so no \
                 transmission angle is defined",
            ));
        }
        for &at in &c.transmission_joints {
            c.pose_conditions
                .push(PoseCondition::TransmissionMin { at, min });
            c.pose_conditions
                .push(PoseCondition::TransmissionMax { at, max });
        }
    }
    if let Some((names, [min, max])) = &limits.actuator {
        let part = SynthesisPart::Setting("actuator");
        let find = |n: &str| {
            mech.point_index(n).ok_or_else(|| {
                err(
                    part.clone(),
                    crate::error::unknown_name("point", n, mech.point_names()),
                )
            })
        };
        let (i, j) = (find(&names[0])?, find(&names[1])?);
        if i == j {
            return Err(err(
                part,
                format!("names \"{}\" twice; an actuator joins two points", names[0]),
            ));
        }
        if let Some(b) = (0..mech.bodies.len())
            .find(|&b| mech.bodies_of_point(i).contains(&b) && mech.bodies_of_point(j).contains(&b))
        {
            return Err(err(
                part,
                format!(
                    "\"{}\" and \"{}\" are both on body \"{}\", whose distance is fixed; an actuator joins points of two different bodies",
                    names[0], names[1], mech.bodies[b].name
                ),
            ));
        }
        let [min, max] = check_bounds(SynthesisPart::Setting("actuator.length"), [*min, *max])?;
        if min < 0.0 {
            return Err(err(
                SynthesisPart::Setting("actuator.length"),
                format!("the shortest length {} is negative", number(min)),
            ));
        }
        c.pose_conditions
            .push(PoseCondition::LengthMin { i, j, min });
        c.pose_conditions
            .push(PoseCondition::LengthMax { i, j, max });
    }
    let margin = match limits.singular_margin {
        Some(m) => non_negative("singular_margin", m)?,
        None => DEFAULT_SINGULAR_MARGIN * scale,
    };
    if margin > 0.0 {
        c.singular_margin = Some(margin);
        let dyads = mech.dyad_joints();
        c.pose_conditions.extend(
            dyads
                .into_iter()
                .map(|dyad| PoseCondition::Clearance { dyad, margin }),
        );
    }
    Ok(c)
}
