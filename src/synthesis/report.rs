//! One synthesis run and its report: the optimizer's result turned into what a designer reads
//! (the design by variable name, every target point's achieved point and error, whether the
//! design assembles everywhere), serialisable as `result.json`.

use indexmap::IndexMap;
use serde::Serialize;

use crate::analysis::{as_given, branch_of, Branch};
use crate::kinematics::Grashof;
use crate::optim::{self, Constrained, Method, OptimResult, Settings, StopReason};
use crate::synthesis::model::{Geometric, PoseCondition, VariableKind};
use crate::synthesis::objective::PointResult;
use crate::synthesis::{Evaluator, SynthOptions, SynthesisProblem};

/// One target point in the report.
#[derive(Debug, Clone, Serialize)]
pub struct PointReport {
    /// The target point, in the problem's length unit (none for an angle target).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<[f64; 2]>,
    /// The input at which it was matched, degrees.
    pub input_deg: f64,
    /// The achieved point (None where not assembled or at infinity).
    pub achieved: Option<[f64; 2]>,
    /// Distance from target to achieved point.
    pub error: Option<f64>,
    /// Pose and angle targets: the target angle, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_angle_deg: Option<f64>,
    /// The achieved angle, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub achieved_angle_deg: Option<f64>,
    /// Achieved less target angle, degrees in (-180, 180].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angle_error_deg: Option<f64>,
    /// Whether the design assembles at that input.
    pub assembled: bool,
}

/// One target in the report.
#[derive(Debug, Clone, Serialize)]
pub struct TargetReport {
    /// What it follows (`centre of shank relative to thigh`, `path of C`).
    pub name: String,
    /// Its weight.
    pub weight: f64,
    /// RMS of the point errors where assembled.
    pub rms_error: Option<f64>,
    /// Largest point error where assembled.
    pub max_error: Option<f64>,
    /// Pose and angle targets: RMS of the angle errors where assembled, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_angle_error_deg: Option<f64>,
    /// Largest angle error where assembled, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_angle_error_deg: Option<f64>,
    /// Every point.
    pub points: Vec<PointReport>,
}

/// A distinct local minimum of an `auto` run.
#[derive(Debug, Clone, Serialize)]
pub struct BasinReport {
    /// Its penalized objective.
    pub objective: f64,
    /// Local runs that ended in it.
    pub count: u64,
}

/// How sure an `auto` answer is: the Bayesian estimates of Boender and Rinnooy Kan from the
/// local runs that converged and the minima they found ([`crate::optim::Coverage`]).
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// Whether the expected number of minima rounds to the number found (no minimum is
    /// expected to be left unseen).
    pub confident: bool,
    /// The estimates behind it.
    pub coverage: crate::optim::Coverage,
    /// Where not confident: a budget (evaluations) at which the rule would hold if the runs
    /// found no new minimum, at the evaluations per run of this run.
    pub suggested_budget: Option<u64>,
}

impl Verdict {
    /// The verdict of `coverage` after `evaluations` evaluations.
    pub fn of(coverage: crate::optim::Coverage, evaluations: u64) -> Verdict {
        let confident = coverage.confident();
        let per_run = evaluations as f64 / coverage.runs.max(1) as f64;
        let suggested_budget = (!confident).then(|| {
            let need = per_run * coverage.runs_needed() as f64;
            ((need / 1000.0).ceil() as u64 * 1000).max(2 * evaluations.div_ceil(1000) * 1000)
        });
        Verdict {
            confident,
            coverage,
            suggested_budget,
        }
    }

    /// The verdict for a reader.
    pub fn line(&self) -> String {
        let c = &self.coverage;
        let estimate = match c.expected_minima {
            Some(e) => format!(
                "expected {e:.1} minima in all, {:.0} % of the space in basins not yet seen",
                100.0 * c.unexplored_share
            ),
            None => "too few runs for an estimate".into(),
        };
        let head = format!(
            "{} converged local runs in {} distinct minima; {estimate} (Boender and Rinnooy Kan)",
            c.runs, c.minima
        );
        match self.suggested_budget {
            None => format!("confident: {head}"),
            Some(b) => format!("likely more minima: {head}; rerun with --budget {b}"),
        }
    }
}

/// One constraint g <= 0 at the design.
#[derive(Debug, Clone, Serialize)]
pub struct ConstraintReport {
    /// What it is (`min_link_length A-B`, `pivot_region B.x lower`, ...).
    pub name: String,
    /// g at the design: its distance from the bound, negative inside (lengths in the
    /// problem's unit, angles in radians, transmission conditions as cosines).
    pub value: f64,
    /// The same distance from the bound in the constraint's own unit (`unit`): lengths in the
    /// problem's unit, angles (ternary angles, the transmission window) in degrees; negative
    /// inside.
    pub margin: f64,
    /// The unit of `margin` (`deg`, or the problem's unit of length; empty where the file
    /// names none).
    pub unit: String,
    /// Whether the design lies on its bound (|g| within 1e-6 of the length scale).
    pub active: bool,
    /// Whether the design breaks it (g above the feasibility tolerance).
    pub violated: bool,
}

/// A link: the distance between two points of a body.
#[derive(Debug, Clone, Serialize)]
pub struct LinkReport {
    /// The body.
    pub body: String,
    /// Its two points.
    pub points: [String; 2],
    /// The distance, in the problem's unit.
    pub length: f64,
}

/// A four-bar loop of the design.
#[derive(Debug, Clone, Serialize)]
pub struct LoopReport {
    /// Its bodies in loop order, the ground first where it is in the loop.
    pub bodies: Vec<String>,
    /// Their lengths between the loop's joints.
    pub lengths: Vec<f64>,
    /// Grashof's class.
    pub grashof: Grashof,
}

/// The design as a mechanism.
#[derive(Debug, Clone, Serialize)]
pub struct DesignReport {
    /// The unit of length (empty where the file names none).
    pub units: String,
    /// Per body, the distances between its joints (and its base pair), and from each of its
    /// other points to its base pair.
    pub links: Vec<LinkReport>,
    /// The four-bar loops and their Grashof class.
    pub four_bar_loops: Vec<LoopReport>,
    /// The branch of the initial pose: the inputs phi over which the design moves from it
    /// without leaving its branch; None where the initial pose does not assemble.
    pub branch: Option<Branch>,
    /// Smallest and largest transmission angle (degrees) over the target inputs, at the
    /// joints of two moving binary links and at the pins of slides.
    pub transmission_angle_deg: Option<[f64; 2]>,
    /// Per slide, its pin's travel along the guide over the inputs the design was swept at
    /// (empty without slides).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub slides: Vec<SlideReport>,
    /// The actuator of an `actuator` constraint: its points and its shortest and longest
    /// length over the target inputs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorReport>,
}

/// An actuator's length over the target inputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActuatorReport {
    /// `F-R`.
    pub name: String,
    /// Shortest and longest length over the assembled target inputs (units of length).
    pub length: Option<[f64; 2]>,
    /// The window it must keep to.
    pub window: [f64; 2],
}

/// A slide's travel in the design report.
#[derive(Debug, Clone, Serialize)]
pub struct SlideReport {
    /// `C on G1-G2`.
    pub name: String,
    /// Least and greatest travel along the guide from the design's initial position (towards
    /// the guide's second point positive), over the assembled inputs swept; None where none
    /// assembles.
    pub travel: Option<[f64; 2]>,
    /// Greatest less least travel.
    pub stroke: Option<f64>,
    /// The travel the slide allows ([`crate::kinematics::mechanism::Slide::travel`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limits: Option<[f64; 2]>,
}

/// How close (degrees) a branch end may come to a target input before the report warns: a
/// dead centre there makes the motion sensitive and the transmission poor.
pub const BRANCH_END_MARGIN_DEG: f64 = 5.0;

/// The classical defects of design z's linkage (Chase and Mirth, 1993), one sentence each:
/// branch or circuit (a target input off the branch of the initial pose, beyond a dead centre
/// or on another circuit) and order (a target's points reached in their order only if the
/// input reverses, or spread over more than a turn); `inputs` are each target's inputs
/// (radians from the initial pose), by target.
fn linkage_defects(
    sp: &SynthesisProblem,
    branch: Option<Branch>,
    inputs: &[(usize, Vec<f64>)],
) -> Vec<String> {
    let mut out = Vec::new();
    let Some(b) = branch else {
        out.push("branch: the initial pose does not assemble".to_string());
        return out;
    };
    for (t, phis) in inputs {
        let name = &sp.targets[*t].name;
        let off: Vec<String> = phis
            .iter()
            .enumerate()
            .filter(|(_, &p)| {
                let d = p.to_degrees();
                let slack = Branch::RESOLUTION_DEG;
                !b.full_turn && (d < b.from_deg - slack || d > b.to_deg + slack)
            })
            .map(|(k, &p)| format!("point {} at {} deg", k + 1, fmt_deg(p.to_degrees())))
            .collect();
        if !off.is_empty() {
            out.push(format!(
                "branch: target {name}'s {} off the branch of the initial pose ({} to {} deg): \
                 beyond a dead centre or on another circuit",
                off.join(", "),
                fmt_deg(b.from_deg),
                fmt_deg(b.to_deg)
            ));
        }
        if phis.len() >= 3 {
            let steps: Vec<f64> = phis.windows(2).map(|w| w[1] - w[0]).collect();
            let up = steps.iter().all(|&s| s >= 0.0);
            let down = steps.iter().all(|&s| s <= 0.0);
            if !up && !down {
                out.push(format!(
                    "order: target {name}'s points are reached in their order only if the \
                     input reverses"
                ));
            }
        }
        let span = phis.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - phis.iter().copied().fold(f64::INFINITY, f64::min);
        if span.to_degrees() > 360.0 + 1e-9 {
            out.push(format!(
                "order: target {name}'s inputs span {} deg, more than a turn",
                fmt_deg(span.to_degrees())
            ));
        }
    }
    out
}

/// Degrees for a sentence: rounded to 0.01.
fn fmt_deg(d: f64) -> String {
    format!("{}", as_given((d * 100.0).round() / 100.0))
}

/// The report of a synthesis run (`result.json`).
#[derive(Debug, Clone, Serialize)]
pub struct SynthReport {
    /// The problem file, as given.
    pub problem: String,
    /// Its title.
    pub title: String,
    /// The optimizer's name.
    pub optimizer: String,
    /// Every optimizer setting used.
    pub settings: Settings,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Evaluations allowed.
    pub budget_evaluations: u64,
    /// The best design by variable name, in the file's units (coordinates in its unit of
    /// length, inputs in its angle unit).
    pub design: IndexMap<String, f64>,
    /// The unit of each design variable (empty where the file names no unit of length).
    pub design_units: IndexMap<String, String>,
    /// Its penalized objective F.
    pub objective: f64,
    /// RMS point error over all assembled target points.
    pub rms_error: Option<f64>,
    /// Largest point error over all assembled target points.
    pub max_error: Option<f64>,
    /// RMS angle error over the assembled points of pose and angle targets, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_angle_error_deg: Option<f64>,
    /// Largest angle error over them, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_angle_error_deg: Option<f64>,
    /// Whether the design assembles at every target point.
    pub assembled_at_every_target: bool,
    /// Target points where it does not.
    pub unassembled_points: usize,
    /// A warning for the reader, if any.
    pub note: Option<String>,
    /// What a designer would fix or check in the design, one sentence each.
    pub warnings: Vec<String>,
    /// The classical defects of the linkage (branch or circuit, order), one sentence each;
    /// empty when it has none.
    pub defects: Vec<String>,
    /// Where reading the written design back found the analysis at fine steps on another
    /// branch than the target evaluation: the input, degrees (see
    /// [`crate::problem::RoundTrip`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub branch_mismatch_deg: Option<f64>,
    /// Per target.
    pub targets: Vec<TargetReport>,
    /// Objective evaluations.
    pub evaluations: u64,
    /// Of which with gradient.
    pub gradient_evaluations: u64,
    /// Wall-clock seconds of the optimization.
    pub wall_seconds: f64,
    /// Why it stopped.
    pub stop: StopReason,
    /// How the local runs ended.
    pub local_stops: std::collections::BTreeMap<StopReason, u64>,
    /// `auto`: the distinct local minima found, best first, with how many runs ended in each.
    pub basins: Vec<BasinReport>,
    /// `auto`: how sure the answer is, from how the local runs fell into the minima.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdict: Option<Verdict>,
    /// Whether the design is feasible: it assembles at every target input and satisfies every
    /// constraint (bounds hold by construction). When false, the run found no feasible design
    /// and this is the assembling design that violates its constraints least.
    pub feasible: bool,
    /// The constraints at the design.
    pub constraints: Vec<ConstraintReport>,
    /// The design as a mechanism.
    pub mechanism: DesignReport,
    /// (evaluations, best objective, seconds) after each improvement.
    pub history: Vec<(u64, f64, f64)>,
}

/// The report of `result` on `sp`; `problem_path` names the problem file.
pub fn report(
    problem_path: &str,
    sp: &SynthesisProblem,
    result: &OptimResult,
    opts: &SynthOptions,
) -> SynthReport {
    let mut ev = Evaluator::new(sp);
    let (f, points) = ev.report(&result.best_z);
    let mut all_err = Vec::new();
    let mut all_angle = Vec::new();
    let mut unassembled = 0;
    let targets: Vec<TargetReport> = sp
        .targets
        .iter()
        .zip(&points)
        .filter(|(t, _)| !t.assembly_only)
        .map(|(t, rows)| {
            let errs: Vec<f64> = rows.iter().filter_map(|r| r.error).collect();
            let angle_errs: Vec<f64> = rows
                .iter()
                .filter_map(|r| r.angle_error.map(|a| a.abs().to_degrees()))
                .collect();
            unassembled += rows.iter().filter(|r| !r.assembled).count();
            all_err.extend(&errs);
            all_angle.extend(&angle_errs);
            TargetReport {
                name: t.name.clone(),
                weight: t.weight,
                rms_error: rms(&errs),
                max_error: errs.iter().copied().reduce(f64::max),
                rms_angle_error_deg: rms(&angle_errs),
                max_angle_error_deg: angle_errs.iter().copied().reduce(f64::max),
                points: rows.iter().map(point_report).collect(),
            }
        })
        .collect();
    let assembled = unassembled == 0;
    // Each target's inputs (radians from the initial pose), from the report's evaluation.
    let inputs: Vec<(usize, Vec<f64>)> = (0..sp.targets.len())
        .filter(|&t| !sp.targets[t].points.is_empty())
        .map(|t| (t, ev.phis[ev.starts[t]..ev.starts[t + 1]].to_vec()))
        .collect();
    let mechanism = design_report(sp, &mut ev, &result.best_z);
    let defects = linkage_defects(sp, mechanism.branch, &inputs);
    let constraints = constraint_report(sp, &mut ev, &result.best_z);
    // Feasible by the optimizer's own test: a mechanism at every target input and at the
    // samples of the motion between them, holding every constraint.
    let feasible = optim::is_feasible(&mut ev, &result.best_z);
    SynthReport {
        problem: problem_path.to_string(),
        title: sp.title.clone(),
        optimizer: result.optimizer.clone(),
        settings: opts.settings.clone(),
        threads: opts.threads,
        budget_evaluations: opts.budget.max_evaluations,
        design: sp
            .variables
            .iter()
            .zip(&result.best_z)
            .map(|(v, &z)| (v.name.clone(), in_file_units(sp, v.kind, z)))
            .collect(),
        design_units: sp
            .variables
            .iter()
            .map(|v| (v.name.clone(), unit_of(sp, v.kind).to_string()))
            .collect(),
        objective: f,
        rms_error: rms(&all_err),
        max_error: all_err.iter().copied().reduce(f64::max),
        rms_angle_error_deg: rms(&all_angle),
        max_angle_error_deg: all_angle.iter().copied().reduce(f64::max),
        assembled_at_every_target: assembled,
        unassembled_points: unassembled,
        note: (!assembled).then(|| {
            format!("the best design found does not assemble at {unassembled} target point(s): no design found assembles over every target")
        }),
        warnings: design_warnings(sp, &result.best_z, &mechanism, &constraints, &inputs),
        defects,
        branch_mismatch_deg: None,
        targets,
        evaluations: result.evaluations,
        gradient_evaluations: result.gradient_evaluations,
        wall_seconds: result.seconds,
        stop: result.stop,
        local_stops: result.local_stops.clone(),
        basins: result
            .basins
            .iter()
            .map(|b| BasinReport {
                objective: b.objective,
                count: b.count,
            })
            .collect(),
        verdict: result
            .coverage
            .map(|c| Verdict::of(c, result.evaluations)),
        feasible,
        constraints,
        mechanism,
        history: result.history.clone(),
    }
}

/// A design variable's value in the file's units: coordinates as they are, inputs in the
/// target's angle unit.
pub fn in_file_units(sp: &SynthesisProblem, kind: VariableKind, z: f64) -> f64 {
    match kind {
        VariableKind::Coordinate(_) => z,
        VariableKind::Offset { target } | VariableKind::FreeInput { target, .. } => {
            if sp.targets[target].degrees {
                z.to_degrees()
            } else {
                z
            }
        }
    }
}

/// The unit of a design variable: the unit of length, or the target's angle unit.
fn unit_of(sp: &SynthesisProblem, kind: VariableKind) -> &str {
    match kind {
        VariableKind::Coordinate(_) => &sp.units,
        VariableKind::Offset { target } | VariableKind::FreeInput { target, .. } => {
            if sp.targets[target].degrees {
                "deg"
            } else {
                "rad"
            }
        }
    }
}

/// Links, four-bar loops, the assembled input range and the transmission angles of design z
/// (`ev` holds the sweep of its last evaluation of z).
fn design_report(sp: &SynthesisProblem, ev: &mut Evaluator, z: &[f64]) -> DesignReport {
    let mut x0 = vec![0.0; sp.mech.n_x()];
    sp.initial_coordinates(z, &mut x0);
    let m = &sp.mech;
    let name = |p: usize| m.points[p].name.clone();
    // The distances between each body's joints (and its base pair) first, then from every
    // other point to its body's base pair, which fix its place in the body.
    let mut links = Vec::new();
    for joints_only in [true, false] {
        for (bi, body) in m.bodies.iter().enumerate() {
            let joints = &sp.constraints.link_joints[bi];
            let (b0, b1) = m.base_pair(bi);
            let base = |p: usize| p == b0 || p == b1;
            let key = |p: usize| base(p) || joints.contains(&p);
            for i in 0..body.points.len() {
                for k in i + 1..body.points.len() {
                    let (p, q) = (body.points[i], body.points[k]);
                    let wanted = if joints_only {
                        key(p) && key(q)
                    } else {
                        (base(p) && !key(q)) || (base(q) && !key(p))
                    };
                    if !wanted {
                        continue;
                    }
                    let d = crate::numeric::planar::point(&x0, p)
                        - crate::numeric::planar::point(&x0, q);
                    links.push(LinkReport {
                        body: body.name.clone(),
                        points: [name(p), name(q)],
                        length: d.norm(),
                    });
                }
            }
        }
    }
    let four_bar_loops = m
        .four_bar_loops()
        .iter()
        .map(|l| LoopReport {
            bodies: l.bodies.iter().map(|&b| m.bodies[b].name.clone()).collect(),
            lengths: m.loop_lengths(l, &x0).to_vec(),
            grashof: m.grashof(l, &x0),
        })
        .collect();
    let transmission_angle_deg = ev
        .transmission_range(&m.transmissions())
        .map(|(lo, hi)| [lo.to_degrees(), hi.to_degrees()]);
    let slides = m
        .slides
        .iter()
        .map(|s| {
            let travel = ev.slide_travel((s.point, s.on.0, s.on.1), &x0);
            SlideReport {
                name: format!(
                    "{} on {}-{}",
                    m.points[s.point].name, m.points[s.on.0].name, m.points[s.on.1].name
                ),
                travel: travel.map(|(lo, hi)| [lo, hi]),
                stroke: travel.map(|(lo, hi)| hi - lo),
                limits: s.travel,
            }
        })
        .collect();
    let conditions = &sp.constraints.pose_conditions;
    let actuator = conditions.iter().find_map(|c| match *c {
        PoseCondition::LengthMin { i, j, min } => {
            let max = conditions.iter().find_map(|d| match *d {
                PoseCondition::LengthMax { max, .. } => Some(max),
                _ => None,
            })?;
            Some(ActuatorReport {
                name: format!("{}-{}", m.points[i].name, m.points[j].name),
                length: ev.length_range(i, j).map(|(lo, hi)| [lo, hi]),
                window: [min, max],
            })
        }
        _ => None,
    });
    let mut design = m.clone();
    design.set_initial_coordinates(&x0);
    DesignReport {
        actuator,
        units: sp.units.clone(),
        links,
        four_bar_loops,
        branch: branch_of(&design),
        transmission_angle_deg,
        slides,
    }
}

/// The transmission window a designer keeps to, degrees.
pub const GOOD_TRANSMISSION_DEG: [f64; 2] = [30.0, 150.0];

/// What a designer would fix in design z: a branch end within [`BRANCH_END_MARGIN_DEG`] of a
/// target input, a transmission angle outside [`GOOD_TRANSMISSION_DEG`] over the target
/// inputs, links on their length bounds, pivots on the edge of their region, coordinates on
/// their bounds.
fn design_warnings(
    sp: &SynthesisProblem,
    z: &[f64],
    mechanism: &DesignReport,
    constraints: &[ConstraintReport],
    inputs: &[(usize, Vec<f64>)],
) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(b) = mechanism.branch.filter(|b| !b.full_turn) {
        let near: Vec<String> = [b.from_deg, b.to_deg]
            .into_iter()
            .filter(|&end| {
                inputs
                    .iter()
                    .flat_map(|(_, p)| p)
                    .any(|&p| (p.to_degrees() - end).abs() <= BRANCH_END_MARGIN_DEG)
            })
            .map(|end| format!("{end} deg"))
            .collect();
        if !near.is_empty() {
            out.push(format!(
                "the branch ends (a dead centre) at {}, within {BRANCH_END_MARGIN_DEG} deg of a \
                 target input: the motion is sensitive there",
                near.join(" and ")
            ));
        }
    }
    if let Some([lo, hi]) = mechanism.transmission_angle_deg {
        let [a, b] = GOOD_TRANSMISSION_DEG;
        if lo < a || hi > b {
            out.push(format!(
                "the transmission angle ranges from {lo:.1} to {hi:.1} deg over the target \
                 inputs, outside {a} to {b} deg: the output joint is near a dead centre \
                 (require a window with transmission_angle_deg)"
            ));
        }
    }
    let on_bound = |prefix: &str| -> Vec<String> {
        constraints
            .iter()
            .filter(|c| c.active && !c.violated && c.name.starts_with(prefix))
            .map(|c| c.name[prefix.len()..].trim().to_string())
            .collect()
    };
    for (prefix, what) in [
        ("min_link_length", "links at min_link_length"),
        ("max_link_length", "links at max_link_length"),
        ("pivot_region", "pivots on the edge of pivot_region"),
    ] {
        let items = on_bound(prefix);
        if !items.is_empty() {
            out.push(format!(
                "{what}: {} (the optimum may lie beyond the bound)",
                items.join(", ")
            ));
        }
    }
    let at_bounds: Vec<&str> = sp
        .variables
        .iter()
        .zip(z)
        .filter(|(v, &x)| {
            matches!(v.kind, VariableKind::Coordinate(_))
                && (x - v.lower).min(v.upper - x) <= 1e-9 * (v.upper - v.lower)
        })
        .map(|(v, _)| v.name.as_str())
        .collect();
    if !at_bounds.is_empty() {
        out.push(format!(
            "coordinates on their bounds: {} (widen `bounds` to see whether the optimum lies \
             beyond)",
            at_bounds.join(", ")
        ));
    }
    out
}

/// Every constraint at design z, named, with its margin.
fn constraint_report(
    sp: &SynthesisProblem,
    ev: &mut Evaluator,
    z: &[f64],
) -> Vec<ConstraintReport> {
    let nc = ev.n_constraints();
    if nc == 0 {
        return Vec::new();
    }
    let (mut g, mut jac) = (vec![0.0; nc], vec![0.0; nc * z.len()]);
    ev.constraints(z, &mut g, &mut jac);
    let tol = ev.feasibility_tolerance();
    let active = 1e-6 * sp.length.max(1.0);
    // Each value in its constraint's unit: the geometric ones, then the pose conditions at
    // every input of the targets that have them.
    let mut x0 = vec![0.0; sp.mech.n_x()];
    sp.initial_coordinates(z, &mut x0);
    let mut units: Vec<fn(f64) -> (f64, bool)> = Vec::new();
    sp.geometric_constraints(&x0, |_, _, kind| {
        units.push(match kind {
            Geometric::TernaryAngle { .. } => |g: f64| (g.to_degrees(), true),
            _ => |g: f64| (g, false),
        })
    });
    let conditions = &sp.constraints.pose_conditions;
    let margin_of = |k: usize, g: f64| -> (f64, bool) {
        if k < units.len() {
            return units[k](g);
        }
        match conditions[(k - units.len()) % conditions.len()] {
            // From g back to the angle mu: the margin is min - mu (and mu - max).
            PoseCondition::TransmissionMin { min, .. } => {
                let mu = (g + min.cos()).clamp(-1.0, 1.0).acos();
                ((min - mu).to_degrees(), true)
            }
            PoseCondition::TransmissionMax { max, .. } => {
                let mu = (max.cos() - g).clamp(-1.0, 1.0).acos();
                ((mu - max).to_degrees(), true)
            }
            PoseCondition::Clearance { .. }
            | PoseCondition::LengthMin { .. }
            | PoseCondition::LengthMax { .. } => (g, false),
        }
    };
    sp.constraint_names()
        .into_iter()
        .zip(g)
        .enumerate()
        .map(|(k, (name, value))| {
            let (margin, degrees) = margin_of(k, value);
            ConstraintReport {
                name,
                value,
                margin,
                unit: if degrees {
                    "deg".into()
                } else {
                    sp.units.clone()
                },
                active: value.abs() <= active,
                violated: value > tol,
            }
        })
        .collect()
}

/// Root mean square (None for no values).
pub(crate) fn rms(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt())
}

fn point_report(r: &PointResult) -> PointReport {
    PointReport {
        target: r.has_position.then_some([r.target.x, r.target.y]),
        // Inputs and target angles as the file gave them (no noise of the trip through
        // radians: -15, not -14.999999999999998).
        input_deg: crate::analysis::input_degrees(r.phi),
        achieved: r.achieved.map(|a| [a.x, a.y]),
        error: r.error,
        target_angle_deg: r.target_angle.map(crate::analysis::input_degrees),
        achieved_angle_deg: r.achieved_angle.map(f64::to_degrees),
        angle_error_deg: r.angle_error.map(f64::to_degrees),
        assembled: r.assembled,
    }
}

/// A margin with its unit, if any, to four significant digits.
fn with_unit_short(v: f64, unit: &str) -> String {
    let n = if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    };
    if unit.is_empty() {
        n
    } else {
        format!("{n} {unit}")
    }
}

/// Number with the unit of length, if any.
fn with_unit(v: f64, units: &str) -> String {
    if units.is_empty() {
        format!("{v:.6}")
    } else {
        format!("{v:.6} {units}")
    }
}

/// The report for a reader, line by line: the outcome, how sure it is, the design as a
/// mechanism and its constraints (the summary of `synth` and the header of `best.toml`).
pub fn summary_lines(rep: &SynthReport) -> Vec<String> {
    let u = &rep.mechanism.units;
    let mut out = Vec::new();
    let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| with_unit(v, u));
    out.push(format!(
        "optimizer {} (seed {}): objective {:.6e} after {} evaluations ({} with gradient) in {:.1} s, stopped: {}",
        rep.optimizer,
        rep.settings.seed,
        rep.objective,
        rep.evaluations,
        rep.gradient_evaluations,
        rep.wall_seconds,
        stop_text(rep.stop)
    ));
    if let Some(v) = &rep.verdict {
        out.push(v.line());
    }
    if let Some(best) = rep.basins.first() {
        let runs: u64 = rep.basins.iter().map(|b| b.count).sum();
        out.push(format!(
            "{} of {} converged local runs reached the best minimum; {} distinct minima ({})",
            best.count,
            runs,
            rep.basins.len(),
            rep.basins
                .iter()
                .take(4)
                .map(|b| format!("{:.4e} x{}", b.objective, b.count))
                .collect::<Vec<_>>()
                .join(", ")
                + if rep.basins.len() > 4 { ", ..." } else { "" }
        ));
        // The penalized runs can end just outside the constraints, below the objective of
        // any design that holds them: the design reported is then none of these minima.
        // (Within 1e-6, as minima are told apart, it is the best minimum moved onto its bound.)
        let tol = 1e-6 * rep.objective.abs().max(best.objective.abs());
        if best.objective < rep.objective - tol {
            out.push(format!(
                "the minima above break constraints (the runs' penalty lets them step over a bound); the design reported (objective {:.6e}) is {}, found by SQP from them",
                rep.objective,
                if rep.feasible {
                    "the best that holds them"
                } else {
                    "the one nearest to holding them"
                }
            ));
        }
    }
    if rep.rms_error.is_some() || rep.rms_angle_error_deg.is_none() {
        out.push(format!(
            "point error: RMS {}, max {}",
            fmt(rep.rms_error),
            fmt(rep.max_error)
        ));
    }
    if let (Some(r), Some(m)) = (rep.rms_angle_error_deg, rep.max_angle_error_deg) {
        out.push(format!("angle error: RMS {r:.6} deg, max {m:.6} deg"));
    }
    if !rep.feasible {
        let penalties = Method::parse(&rep.optimizer).is_some_and(|m| !m.holds_constraints());
        out.push(if let Some(at) = rep.branch_mismatch_deg {
            format!(
                "NOT FEASIBLE: the motion passes a singular configuration near phi = {at} deg \
                 (see the warning)"
            )
        } else if penalties && rep.assembled_at_every_target {
            format!(
                "NOT FEASIBLE: {} keeps the constraints as penalties, and the design breaks \
                 them by the margins below (auto and sqp hold them)",
                rep.optimizer
            )
        } else {
            "NO FEASIBLE DESIGN FOUND: this is the design closest to one (see below)".into()
        });
    }
    for w in &rep.warnings {
        out.push(format!("WARNING: {w}"));
    }
    if rep.assembled_at_every_target {
        out.push("assembled at every target point".into());
    } else {
        out.push(format!(
            "NOT assembled at {} target point(s)",
            rep.unassembled_points
        ));
    }
    for l in rep.mechanism.links.iter().take(SUMMARY_LINKS) {
        out.push(format!(
            "link {} {}-{}: {}",
            l.body,
            l.points[0],
            l.points[1],
            with_unit(l.length, u)
        ));
    }
    if rep.mechanism.links.len() > SUMMARY_LINKS {
        out.push(format!(
            "... and {} more distances in result.json",
            rep.mechanism.links.len() - SUMMARY_LINKS
        ));
    }
    for l in &rep.mechanism.four_bar_loops {
        out.push(format!(
            "four-bar loop {}: {}",
            l.bodies.join(", "),
            l.grashof.name()
        ));
    }
    out.push(match rep.mechanism.branch {
        None => "the initial pose does not assemble".to_string(),
        Some(b) if b.full_turn => {
            "the input turns fully on the branch of the initial pose".to_string()
        }
        Some(b) => format!(
            "moves on the branch of its initial pose for the input phi from {} to {} deg, where \
             dead centres end it",
            b.from_deg, b.to_deg
        ),
    });
    out.push(if rep.defects.is_empty() {
        "linkage defects: none (every target on the branch of the initial pose, in order)"
            .to_string()
    } else {
        format!("LINKAGE DEFECTS: {}", rep.defects.join("; "))
    });
    if let Some([lo, hi]) = rep.mechanism.transmission_angle_deg {
        out.push(format!(
            "transmission angle over the target inputs: {lo:.2} to {hi:.2} deg"
        ));
    }
    let unit = if rep.mechanism.units.is_empty() {
        String::new()
    } else {
        format!(" {}", rep.mechanism.units)
    };
    for s in &rep.mechanism.slides {
        match (s.travel, s.stroke) {
            (Some([lo, hi]), Some(stroke)) => {
                let limits = match s.limits {
                    Some([a, b])
                        if lo < a - 1e-9 * a.abs().max(1.0) || hi > b + 1e-9 * b.abs().max(1.0) =>
                    {
                        format!("; BEYOND its travel {a} to {b}{unit}")
                    }
                    Some([a, b]) => format!("; within its travel {a} to {b}{unit}"),
                    None => String::new(),
                };
                out.push(format!(
                    "slide of {}: travel over the inputs swept from {:.4} to {:.4}{unit} (stroke {stroke:.4}{unit}){limits}",
                    s.name,
                    lo + 0.0,
                    hi + 0.0
                ))
            }
            _ => out.push(format!("slide of {}: never assembled", s.name)),
        }
    }
    if let Some(a) = &rep.mechanism.actuator {
        let [wlo, whi] = a.window;
        match a.length {
            Some([lo, hi]) => out.push(format!(
                "actuator {}: length over the target inputs from {lo:.4} to {hi:.4}{unit} (stroke {:.4}{unit}), window {wlo} to {whi}{unit}",
                a.name,
                hi - lo
            )),
            None => out.push(format!("actuator {}: never assembled", a.name)),
        }
    }
    if !rep.constraints.is_empty() {
        let mut worst: Vec<_> = rep.constraints.iter().filter(|c| c.violated).collect();
        worst.sort_by(|a, b| b.value.total_cmp(&a.value));
        let violated = listed(
            worst
                .iter()
                .map(|c| format!("{} by {}", c.name, with_unit_short(c.margin, &c.unit)))
                .collect(),
            "more (see result.json)",
        );
        let active = listed(
            rep.constraints
                .iter()
                .filter(|c| c.active && !c.violated)
                .map(|c| c.name.clone())
                .collect(),
            "more",
        );
        if violated.is_empty() {
            out.push(format!(
                "all {} constraints hold{}",
                rep.constraints.len(),
                if active.is_empty() {
                    String::new()
                } else {
                    format!("; on their bound: {active}")
                }
            ));
        } else {
            out.push(format!("CONSTRAINTS VIOLATED: {violated}"));
        }
    }
    out
}

/// Distances printed in a summary (all are in `result.json`).
const SUMMARY_LINKS: usize = 24;

/// Constraints named in one line of a summary.
const SUMMARY_CONSTRAINTS: usize = 8;

/// The first [`SUMMARY_CONSTRAINTS`] items joined by commas, then how many were left out.
fn listed(items: Vec<String>, more: &str) -> String {
    let n = items.len();
    let mut s = items
        .into_iter()
        .take(SUMMARY_CONSTRAINTS)
        .collect::<Vec<_>>()
        .join(", ");
    if n > SUMMARY_CONSTRAINTS {
        s.push_str(&format!(" and {} {more}", n - SUMMARY_CONSTRAINTS));
    }
    s
}

/// A stop reason for a reader.
pub fn stop_text(s: StopReason) -> &'static str {
    match s {
        StopReason::ConvergedGradient => "converged: the gradient vanished",
        StopReason::ConvergedStep => "converged: the step vanished",
        StopReason::ConvergedDecrease => "converged: the decrease vanished",
        StopReason::ConvergedModel => "converged: no decrease predicted by the quadratic model",
        StopReason::ConvergedSimplex => "converged: the simplex collapsed",
        StopReason::ConvergedZero => "converged: the objective is zero",
        StopReason::NoDescent => "no descent at the largest damping",
        StopReason::TrustRegionCollapsed => "the trust region collapsed",
        StopReason::QpFailed => "the quadratic programs failed",
        StopReason::EvaluationBudget => "evaluation budget used",
        StopReason::TimeBudget => "time limit reached",
        StopReason::TargetReached => "target reached",
        StopReason::Interrupted => "interrupted",
        StopReason::EvaluationCap => "a local run used its evaluations",
        StopReason::IterationLimit => "iteration limit",
        StopReason::LineSearchFailed => "line search failed",
        StopReason::SolverFailed => "the solver could not go on",
        StopReason::Confident => "no minimum left unseen by the stopping rule",
        StopReason::Finished => "every start ran",
        StopReason::Stalled => "no improvement over the last half of the work",
    }
}
