//! The synthesis problem: design vector, targets and constraints, validated from a problem file.
//!
//! The design vector z holds the free initial coordinates (link lengths follow from them) and
//! then the free input values of the timing modes. [`SynthesisProblem::initial_coordinates`]
//! maps z to x0 and [`SynthesisProblem::target_inputs`] gives every target point's input phi.

use std::path::Path;

use crate::error::ProblemError;
use crate::math::{cross, point, Vec2};
use crate::model::{Driver, Mechanism};
use crate::problem::Problem;
use crate::synthesis::spec::{Reference, SynthesisSpec, TargetKind, TargetSpec, Timing, Units};

/// What a design variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableKind {
    /// Initial coordinate `x0[index]`.
    Coordinate(usize),
    /// The free input offset (or start) of target `target`.
    Offset { target: usize },
    /// Free timing of target `target`: the first input (`index = 0`) or the step to point
    /// `index` from the one before.
    FreeInput { target: usize, index: usize },
}

/// A design variable with its name and bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub lower: f64,
    pub upper: f64,
    pub kind: VariableKind,
}

/// What a target follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Follows {
    /// Centre of body `body` relative to body `relative_to`.
    Icr { body: usize, relative_to: usize },
    /// Path of point `point`.
    Path { point: usize },
}

/// How the target points get their inputs (radians of phi unless `absolute`).
#[derive(Debug, Clone, PartialEq)]
pub enum InputModel {
    /// phi_i = base_i.
    Prescribed { base: Vec<f64> },
    /// `phi_i = base_i + z[var]`.
    Offset { base: Vec<f64>, var: usize },
    /// `phi_1 = z[first]`, `phi_i = phi_(i-1) + direction * z[first + i - 1]`.
    Free { first: usize, direction: f64 },
    /// Nearest point of the trajectory swept over `grid`.
    Nearest { grid: Vec<f64> },
}

/// A validated target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub name: String,
    pub follows: Follows,
    pub weight: f64,
    pub points: Vec<Vec2>,
    pub inputs: InputModel,
    /// Inputs are driver angles: phi = input - initial driver angle (which depends on x0).
    pub absolute: bool,
}

impl Target {
    /// Number of inputs the sweep must visit for this target.
    pub fn n_inputs(&self) -> usize {
        match &self.inputs {
            InputModel::Nearest { grid } => grid.len(),
            _ => self.points.len(),
        }
    }
}

/// Geometric and kinematic constraints g(z) <= 0 of the problem file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Constraints {
    pub min_link_length: Option<f64>,
    pub max_link_length: Option<f64>,
    /// Radians.
    pub min_ternary_angle: Option<f64>,
    pub pivot_region: Option<([f64; 2], [f64; 2])>,
    /// Radians, [min, max].
    pub transmission_angle: Option<[f64; 2]>,
    /// Joints where the transmission angle is measured: (joint point, other point of the
    /// first binary link, other point of the second).
    pub transmission_joints: Vec<(usize, usize, usize)>,
}

/// A validated synthesis problem.
#[derive(Debug, Clone)]
pub struct SynthesisProblem {
    pub mech: Mechanism,
    /// Initial coordinates as written (the fixed part of x0).
    pub x0_base: Vec<f64>,
    pub variables: Vec<Variable>,
    pub targets: Vec<Target>,
    /// Weight mu of the assembly penalty mu * (1/2 |Phi|^2) / L^2.
    pub penalty_weight: f64,
    /// Bound R of the smooth centre distance.
    pub far_distance: f64,
    /// Length scale L of the design as written (penalty units).
    pub length: f64,
    pub constraints: Constraints,
    pub constraint_weight: f64,
    pub tolerance: Option<f64>,
    pub spec: SynthesisSpec,
}

/// Reads target rows from CSV text: `columns` picks x, y and optionally the input.
fn read_csv(
    path: &Path,
    entry: &str,
    columns: Option<&[String]>,
    want_input: bool,
) -> Result<Vec<Vec<f64>>, ProblemError> {
    let bad = |m: String| ProblemError::invalid(path, entry, m);
    let text =
        std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read target file: {e}")))?;
    // Lines starting with '#' are comments (provenance notes); keep the original line numbers.
    let mut line_of = Vec::new();
    let mut kept = String::with_capacity(text.len());
    for (i, l) in text.lines().enumerate() {
        if !l.trim_start().starts_with('#') && !l.trim().is_empty() {
            line_of.push(i + 1);
            kept.push_str(l);
            kept.push('\n');
        }
    }
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(kept.as_bytes());
    let headers = rdr
        .headers()
        .map_err(|e| bad(format!("malformed CSV header: {e}")))?
        .clone();
    let want = if want_input { 3 } else { 2 };
    let idx: Vec<usize> = match columns {
        Some(cols) => cols
            .iter()
            .map(|c| {
                headers.iter().position(|h| h == c).ok_or_else(|| {
                    bad(format!(
                        "column \"{c}\" not in the header ({})",
                        headers.iter().collect::<Vec<_>>().join(", ")
                    ))
                })
            })
            .collect::<Result<_, _>>()?,
        None => (0..want.min(headers.len())).collect(),
    };
    if idx.len() < want {
        return Err(bad(format!(
            "timing needs {want} columns (x, y{}), the file gives {}",
            if want_input { ", input" } else { "" },
            idx.len()
        )));
    }
    let mut rows = Vec::new();
    for (n, rec) in rdr.records().enumerate() {
        let line = line_of.get(n + 1).copied().unwrap_or(n + 2);
        let rec = rec.map_err(|e| bad(format!("line {line}: {e}")))?;
        let mut row = Vec::with_capacity(want);
        for &i in idx.iter().take(want) {
            let s = rec
                .get(i)
                .ok_or_else(|| bad(format!("line {line}: missing field {}", i + 1)))?;
            let v: f64 = s
                .parse()
                .map_err(|_| bad(format!("line {line}: \"{s}\" is not a number")))?;
            if !v.is_finite() {
                return Err(bad(format!("line {line}: {v} is not finite")));
            }
            row.push(v);
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(bad("the target file has no data rows".into()));
    }
    Ok(rows)
}

impl SynthesisProblem {
    /// Validates the `[synthesis]` section of a problem file.
    pub fn from_problem(problem: &Problem) -> Result<SynthesisProblem, ProblemError> {
        let path = &problem.path;
        let mech = Mechanism::from_problem(problem)?;
        let spec = problem.file.synthesis.clone().ok_or_else(|| {
            ProblemError::invalid(path, "[synthesis]", "the file has no [synthesis] section")
        })?;
        let err = |entry: String, m: String| ProblemError::invalid(path, entry, m);
        let check_bounds = |entry: String, b: [f64; 2]| {
            if !(b[0].is_finite() && b[1].is_finite()) {
                Err(err(
                    entry,
                    format!("bounds [{}, {}] must be finite", b[0], b[1]),
                ))
            } else if b[0] >= b[1] {
                Err(err(
                    entry,
                    format!("bounds [{}, {}] are inverted or empty", b[0], b[1]),
                ))
            } else {
                Ok(b)
            }
        };
        check_bounds("[synthesis].bounds".into(), spec.bounds)?;

        // Free coordinates.
        let x0_base = mech.initial_coordinates();
        let mut variables: Vec<Variable> = Vec::new();
        let parse_coord = |s: &str| -> Option<(usize, Option<usize>)> {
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
        };
        for (k, name) in spec.free.iter().enumerate() {
            let entry = format!("[synthesis].free[{}]", k + 1);
            let (p, c) = parse_coord(name).ok_or_else(|| {
                err(
                    entry.clone(),
                    format!("\"{name}\" is not a point or a coordinate (\"P\", \"P.x\", \"P.y\")"),
                )
            })?;
            for c in c.map_or(vec![0, 1], |c| vec![c]) {
                let index = 2 * p + c;
                if variables
                    .iter()
                    .any(|v| v.kind == VariableKind::Coordinate(index))
                {
                    return Err(err(
                        entry.clone(),
                        format!(
                            "coordinate {}.{} is listed twice",
                            mech.points[p].name,
                            ["x", "y"][c]
                        ),
                    ));
                }
                variables.push(Variable {
                    name: format!("{}.{}", mech.points[p].name, ["x", "y"][c]),
                    lower: spec.bounds[0],
                    upper: spec.bounds[1],
                    kind: VariableKind::Coordinate(index),
                });
            }
        }
        if variables.is_empty() {
            return Err(err("[synthesis].free".into(), "no free coordinates".into()));
        }
        for (key, b) in &spec.bounds_for {
            let entry = format!("[synthesis].bounds_for.\"{key}\"");
            let b = check_bounds(entry.clone(), *b)?;
            let (p, c) = parse_coord(key).ok_or_else(|| {
                err(
                    entry.clone(),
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
                return Err(err(entry, format!("\"{key}\" is not free")));
            }
        }
        for v in &variables {
            if let VariableKind::Coordinate(i) = v.kind {
                let x = x0_base[i];
                if x < v.lower || x > v.upper {
                    return Err(err(
                        format!("[points].{}", mech.points[i / 2].name),
                        format!(
                            "initial {} = {x} lies outside its bounds [{}, {}]",
                            v.name, v.lower, v.upper
                        ),
                    ));
                }
            }
        }

        let length = mech.length_scale();
        let positive = |entry: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(err(
                    entry.into(),
                    format!("must be finite and non-negative, got {v}"),
                ))
            }
        };
        let penalty_weight = positive("[synthesis].penalty_weight", spec.penalty_weight)?;
        let constraint_weight = positive("[synthesis].constraint_weight", spec.constraint_weight)?;
        let far_distance = match spec.far_distance {
            Some(r) if !(r.is_finite() && r > 0.0) => {
                return Err(err(
                    "[synthesis].far_distance".into(),
                    format!("must be positive, got {r}"),
                ))
            }
            Some(r) => r,
            None => 10.0 * length,
        };
        if let Some(t) = spec.tolerance {
            positive("[synthesis].tolerance", t)?;
        }

        // Targets.
        if spec.target.is_empty() {
            return Err(err("[synthesis].target".into(), "no targets".into()));
        }
        let mut targets = Vec::new();
        for (t, ts) in spec.target.iter().enumerate() {
            targets.push(Self::target(problem, &mech, t, ts, &mut variables)?);
        }

        // Constraints.
        let mut constraints = Constraints {
            min_link_length: spec
                .min_link_length
                .map(|v| positive("[synthesis].min_link_length", v))
                .transpose()?,
            max_link_length: spec
                .max_link_length
                .map(|v| positive("[synthesis].max_link_length", v))
                .transpose()?,
            min_ternary_angle: spec
                .min_ternary_angle_deg
                .map(|v| positive("[synthesis].min_ternary_angle_deg", v).map(f64::to_radians))
                .transpose()?,
            pivot_region: spec
                .pivot_region
                .map(|r| {
                    Ok::<_, ProblemError>((
                        check_bounds("[synthesis].pivot_region.x".into(), r.x)?,
                        check_bounds("[synthesis].pivot_region.y".into(), r.y)?,
                    ))
                })
                .transpose()?,
            transmission_angle: spec
                .transmission_angle_deg
                .map(|w| {
                    check_bounds("[synthesis].transmission_angle_deg".into(), w)
                        .map(|w| [w[0].to_radians(), w[1].to_radians()])
                })
                .transpose()?,
            transmission_joints: Vec::new(),
        };
        if let (Some(a), Some(b)) = (constraints.min_link_length, constraints.max_link_length) {
            if a >= b {
                return Err(err(
                    "[synthesis].max_link_length".into(),
                    format!("{b} is not above min_link_length = {a}"),
                ));
            }
        }
        if constraints.transmission_angle.is_some() {
            for j in mech.joints() {
                let binaries: Vec<usize> = j
                    .bodies
                    .iter()
                    .copied()
                    .filter(|&b| b != mech.ground && mech.bodies[b].points.len() == 2)
                    .collect();
                if j.bodies.len() == 2 && binaries.len() == 2 {
                    let other = |b: usize| {
                        mech.bodies[b]
                            .points
                            .iter()
                            .copied()
                            .find(|&p| p != j.point)
                            .expect("binary")
                    };
                    constraints.transmission_joints.push((
                        j.point,
                        other(binaries[0]),
                        other(binaries[1]),
                    ));
                }
            }
            if constraints.transmission_joints.is_empty() {
                return Err(err(
                    "[synthesis].transmission_angle_deg".into(),
                    "no joint joins two moving binary links, so no transmission angle is defined"
                        .into(),
                ));
            }
        }
        Ok(SynthesisProblem {
            mech,
            x0_base,
            variables,
            targets,
            penalty_weight,
            far_distance,
            length,
            constraints,
            constraint_weight,
            tolerance: spec.tolerance,
            spec,
        })
    }

    fn target(
        problem: &Problem,
        mech: &Mechanism,
        t: usize,
        ts: &TargetSpec,
        variables: &mut Vec<Variable>,
    ) -> Result<Target, ProblemError> {
        let path = &problem.path;
        let entry = format!("[[synthesis.target]] {}", t + 1);
        let err = |m: String| ProblemError::invalid(path, entry.clone(), m);
        let body = |name: &Option<String>, key: &str| -> Result<usize, ProblemError> {
            let n = name
                .as_ref()
                .ok_or_else(|| err(format!("an icr target needs `{key}`")))?;
            mech.body_index(n)
                .ok_or_else(|| err(format!("unknown body \"{n}\" in `{key}`")))
        };
        let (follows, name) = match ts.kind {
            TargetKind::Icr => {
                let (b, r) = (
                    body(&ts.body, "body")?,
                    body(&ts.relative_to, "relative_to")?,
                );
                if b == r {
                    return Err(err("a body has no centre relative to itself".into()));
                }
                if !crate::icr::KennedyPlan::new(mech).reaches(b, r) {
                    return Err(err(format!(
                        "the centre of {} relative to {} is not reachable by Kennedy's theorem, which synthesis needs for exact gradients",
                        mech.bodies[b].name, mech.bodies[r].name
                    )));
                }
                (
                    Follows::Icr {
                        body: b,
                        relative_to: r,
                    },
                    format!(
                        "centre of {} relative to {}",
                        mech.bodies[b].name, mech.bodies[r].name
                    ),
                )
            }
            TargetKind::Path => {
                let n = ts
                    .point
                    .as_ref()
                    .ok_or_else(|| err("a path target needs `point`".into()))?;
                let p = mech
                    .point_index(n)
                    .ok_or_else(|| err(format!("unknown point \"{n}\"")))?;
                if mech.points[p].fixed {
                    return Err(err(format!("point \"{n}\" is fixed; its path is a point")));
                }
                (Follows::Path { point: p }, format!("path of {n}"))
            }
        };
        if !(ts.weight.is_finite() && ts.weight >= 0.0) {
            return Err(err(format!(
                "weight must be finite and non-negative, got {}",
                ts.weight
            )));
        }
        if !(ts.input_scale.is_finite() && ts.input_offset.is_finite()) || ts.input_scale == 0.0 {
            return Err(err(
                "input_scale must be finite and non-zero, input_offset finite".into(),
            ));
        }
        let needs_input = ts.timing == Timing::Prescribed
            || (ts.timing == Timing::Offset && ts.input_step.is_none());
        let rows: Vec<Vec<f64>> = match (&ts.file, &ts.points) {
            (Some(f), None) => {
                let p = problem.dir().join(f);
                read_csv(&p, &entry, ts.columns.as_deref(), needs_input).map_err(|e| match e {
                    ProblemError::Invalid { entry, message, .. } => ProblemError::Invalid {
                        path: path.clone(),
                        entry,
                        message: format!("{}: {message}", p.display()),
                    },
                    e => e,
                })?
            }
            (None, Some(pts)) => {
                let want = if needs_input { 3 } else { 2 };
                for (i, r) in pts.iter().enumerate() {
                    if r.len() < want {
                        return Err(err(format!(
                            "point {} has {} values; timing {:?} needs {want}",
                            i + 1,
                            r.len(),
                            ts.timing
                        )));
                    }
                    if r.iter().any(|v| !v.is_finite()) {
                        return Err(err(format!("point {} is not finite", i + 1)));
                    }
                }
                pts.clone()
            }
            (Some(_), Some(_)) => {
                return Err(err("give either `file` or `points`, not both".into()))
            }
            (None, None) => {
                return Err(err(
                    "give the target points: `file = \"...csv\"` or `points = [[x, y], ...]`"
                        .into(),
                ))
            }
        };
        if rows.is_empty() {
            return Err(err("no target points".into()));
        }
        let to_rad = |v: f64| match ts.input_units {
            Units::Deg => v.to_radians(),
            Units::Rad => v,
        };
        let points: Vec<Vec2> = rows.iter().map(|r| Vec2::new(r[0], r[1])).collect();
        let mapped = |input: f64| to_rad(ts.input_scale * input + ts.input_offset);
        let offset_bounds = |default: [f64; 2]| -> Result<[f64; 2], ProblemError> {
            let b = ts
                .offset_bounds
                .map(|b| [to_rad(b[0]), to_rad(b[1])])
                .unwrap_or(default);
            if !(b[0].is_finite() && b[1].is_finite()) || b[0] >= b[1] {
                return Err(err(format!(
                    "offset_bounds [{}, {}] must be finite and increasing",
                    b[0], b[1]
                )));
            }
            Ok(b)
        };
        let pi = std::f64::consts::PI;
        let inputs = match ts.timing {
            Timing::Prescribed => InputModel::Prescribed {
                base: rows.iter().map(|r| mapped(r[2])).collect(),
            },
            Timing::Offset => {
                let base: Vec<f64> = match ts.input_step {
                    Some(step) => (0..rows.len())
                        .map(|i| to_rad(ts.input_scale * step * i as f64))
                        .collect(),
                    None => rows.iter().map(|r| mapped(r[2])).collect(),
                };
                let b = offset_bounds([-pi, pi])?;
                variables.push(Variable {
                    name: format!("target{}.offset", t + 1),
                    lower: b[0],
                    upper: b[1],
                    kind: VariableKind::Offset { target: t },
                });
                InputModel::Offset {
                    base,
                    var: variables.len() - 1,
                }
            }
            Timing::Free => {
                let b = offset_bounds([-pi, pi])?;
                let first = variables.len();
                let max_step = to_rad(ts.max_input_step.unwrap_or(match ts.input_units {
                    Units::Deg => 30.0,
                    Units::Rad => 30f64.to_radians(),
                }));
                if !(max_step.is_finite() && max_step > 0.0) {
                    return Err(err("max_input_step must be positive".into()));
                }
                variables.push(Variable {
                    name: format!("target{}.input1", t + 1),
                    lower: b[0],
                    upper: b[1],
                    kind: VariableKind::FreeInput {
                        target: t,
                        index: 0,
                    },
                });
                for i in 1..rows.len() {
                    variables.push(Variable {
                        name: format!("target{}.step{}", t + 1, i + 1),
                        lower: 0.0,
                        upper: max_step,
                        kind: VariableKind::FreeInput {
                            target: t,
                            index: i,
                        },
                    });
                }
                InputModel::Free {
                    first,
                    direction: ts.input_scale.signum(),
                }
            }
            Timing::None => {
                let [from, to, step] = ts.sweep.ok_or_else(|| {
                    err("timing \"none\" needs `sweep = [from, to, step]`".into())
                })?;
                let spec =
                    crate::problem::PhiSpec::Range(crate::problem::RangeSpec { from, to, step });
                let vals = spec.values().map_err(|m| err(format!("sweep: {m}")))?;
                InputModel::Nearest {
                    grid: vals.into_iter().map(to_rad).collect(),
                }
            }
        };
        let absolute = ts.input_reference == Reference::Absolute;
        if absolute && ts.timing == Timing::None {
            return Err(err(
                "timing \"none\" sweeps phi; use input_reference = \"initial\"".into(),
            ));
        }
        Ok(Target {
            name,
            follows,
            weight: ts.weight,
            points,
            inputs,
            absolute,
        })
    }

    /// Number of design variables.
    pub fn n(&self) -> usize {
        self.variables.len()
    }

    /// The design vector of the problem file as written (timing variables at the middle of
    /// their bounds, free steps at a tenth of their range).
    pub fn initial_design(&self) -> Vec<f64> {
        self.variables
            .iter()
            .map(|v| match v.kind {
                VariableKind::Coordinate(i) => self.x0_base[i],
                VariableKind::Offset { .. } => 0.0f64.clamp(v.lower, v.upper),
                VariableKind::FreeInput { index: 0, .. } => 0.0f64.clamp(v.lower, v.upper),
                VariableKind::FreeInput { .. } => v.lower + 0.1 * (v.upper - v.lower),
            })
            .collect()
    }

    /// A box around the targets for start designs: coordinates within twice the targets'
    /// extent of their centre (and within the bounds); timing variables keep their bounds.
    /// Most designs of a wide box cannot assemble; starts near the task are far likelier to.
    pub fn target_box(&self) -> (Vec<f64>, Vec<f64>) {
        let (mut lo, mut hi) = self.bounds();
        let pts: Vec<Vec2> = self
            .targets
            .iter()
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
        x0.copy_from_slice(&self.x0_base);
        for (v, &zi) in self.variables.iter().zip(z) {
            if let VariableKind::Coordinate(i) = v.kind {
                x0[i] = zi;
            }
        }
    }

    /// The initial driver angle theta0(x0) and its gradient with respect to x0 (sparse: up to
    /// four points), for targets whose inputs are absolute driver angles.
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
        }
    }

    /// Inputs phi (radians from the initial pose) of target `t` for design z, given the initial
    /// driver angle `theta0`, appended to `out`.
    pub fn target_inputs(&self, t: usize, z: &[f64], theta0: f64, out: &mut Vec<f64>) {
        let target = &self.targets[t];
        let shift = if target.absolute { theta0 } else { 0.0 };
        match &target.inputs {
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
            InputModel::Prescribed { .. } | InputModel::Nearest { .. } => {}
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
    pub fn geometric_constraints(&self, x0: &[f64], mut f: impl FnMut(f64, &[(usize, f64)])) {
        let c = &self.constraints;
        let m = &self.mech;
        if c.min_link_length.is_some() || c.max_link_length.is_some() {
            for body in &m.bodies {
                for a in 0..body.points.len() {
                    for b in a + 1..body.points.len() {
                        let (pa, pb) = (body.points[a], body.points[b]);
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
                            f(lmin - len, &neg);
                        }
                        if let Some(lmax) = c.max_link_length {
                            f(len - lmax, &grad);
                        }
                    }
                }
            }
        }
        if let Some(amin) = c.min_ternary_angle {
            for body in m.bodies.iter().filter(|b| b.points.len() >= 3) {
                let n = body.points.len();
                for a in 0..n {
                    for b in a + 1..n {
                        for cc in b + 1..n {
                            let tri = [body.points[a], body.points[b], body.points[cc]];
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
                                f(amin - ang, &grad);
                            }
                        }
                    }
                }
            }
        }
        if let Some((rx, ry)) = c.pivot_region {
            for (i, p) in m.points.iter().enumerate() {
                if !p.fixed {
                    continue;
                }
                f(rx[0] - x0[2 * i], &[(2 * i, -1.0)]);
                f(x0[2 * i] - rx[1], &[(2 * i, 1.0)]);
                f(ry[0] - x0[2 * i + 1], &[(2 * i + 1, -1.0)]);
                f(x0[2 * i + 1] - ry[1], &[(2 * i + 1, 1.0)]);
            }
        }
    }
}
