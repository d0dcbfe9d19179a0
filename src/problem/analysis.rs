//! `[analysis]` -> [`AnalysisRequest`].

use crate::analysis::straight_line::StraightLineWindow;
use crate::analysis::{AnalysisRequest, InputSpeed};
use crate::error::{unknown_name, ProblemError};
use crate::kinematics::InputKind;
use crate::kinematics::Mechanism;
use crate::problem::schema::{default_phi, IcrSpec, InputLimit, StraightLineSpec};

/// A length input reaches at most this many times the mechanism's size from the initial
/// pose (the sweep walks there in steps of a few percent of it).
pub const MAX_LENGTH_INPUT_SIZES: f64 = 1000.0;
use crate::problem::Problem;

/// The input values (degrees in the file, radians in the request) and the requested centres.
pub(super) fn request(
    problem: &Problem,
    mech: &Mechanism,
) -> Result<AnalysisRequest, ProblemError> {
    let path = &problem.path;
    let analysis = &problem.file.analysis;
    let mut centres = Vec::with_capacity(analysis.icr.len());
    let mut frames = Vec::with_capacity(analysis.icr.len());
    for (k, spec) in analysis.icr.iter().enumerate() {
        let entry = format!("[analysis].icr[{}]", k + 1);
        let (first, second, frame) = match spec {
            IcrSpec::Pair(pair) if pair.len() == 2 => (&pair[0], &pair[1], None),
            IcrSpec::Pair(pair) => {
                return Err(ProblemError::invalid(
                    path,
                    entry,
                    format!("a centre is [body, relative_to], got {} names", pair.len()),
                ))
            }
            IcrSpec::Table(t) => (&t.body, &t.relative_to, t.frame.as_ref()),
        };
        let body = |name: &str| {
            mech.body_index(name).ok_or_else(|| {
                let names = mech.body_names();
                ProblemError::invalid(path, entry.clone(), unknown_name("body", name, names))
            })
        };
        let (a, b) = (body(first)?, body(second)?);
        let frame = match frame {
            Some(f) => Some(body(f)?).filter(|&f| f != mech.ground),
            None => None,
        };
        frames.push(frame);
        if a == b {
            return Err(ProblemError::invalid(
                path,
                entry,
                "a body has no centre relative to itself",
            ));
        }
        centres.push((a, b));
    }
    let finite = |key: &str, v: Option<f64>| match v {
        Some(v) if !v.is_finite() => Err(ProblemError::invalid(
            path,
            format!("[analysis].{key}"),
            format!("must be a finite number, got {v}"),
        )),
        _ => Ok(v),
    };
    let speed = finite("input_speed", analysis.input_speed)?;
    let acceleration = finite("input_acceleration", analysis.input_acceleration)?;
    let input_speed = match (speed, acceleration) {
        (Some(speed), a) => Some(InputSpeed {
            speed,
            acceleration: a.unwrap_or(0.0),
        }),
        (None, Some(_)) => {
            return Err(ProblemError::invalid(
                path,
                "[analysis].input_acceleration",
                "needs input_speed (rad/s) as well",
            ))
        }
        (None, None) => None,
    };
    let phi = match mech.input_kind() {
        InputKind::Angle => {
            if analysis.input.is_some() {
                return Err(ProblemError::invalid(
                    path,
                    "[analysis].input",
                    "is for a length driver (`distance` or `slide`); this driver turns: give phi_deg in degrees",
                ));
            }
            analysis
                .phi_deg
                .clone()
                .unwrap_or_else(default_phi)
                .values()
                .map_err(|m| ProblemError::invalid(path, "[analysis].phi_deg", m))?
                .into_iter()
                .map(f64::to_radians)
                .collect()
        }
        InputKind::Length => {
            let unit = problem.file.units.as_deref().unwrap_or("");
            let in_unit = if unit.is_empty() {
                "the file's length unit".to_string()
            } else {
                unit.to_string()
            };
            if analysis.phi_deg.is_some() {
                return Err(ProblemError::invalid(
                    path,
                    "[analysis].phi_deg",
                    format!("the driver is a length (`distance` or `slide`): give its inputs as `input = {{ from = .., to = .., step = .. }}` in {in_unit}"),
                ));
            }
            let Some(spec) = &analysis.input else {
                return Err(ProblemError::invalid(
                    path,
                    "[analysis].input",
                    format!("missing: the driver is a length (`distance` or `slide`); give its inputs as `input = {{ from = .., to = .., step = .. }}` in {in_unit}, 0 at the initial pose"),
                ));
            };
            let limit = InputLimit {
                max: MAX_LENGTH_INPUT_SIZES * mech.length_scale(),
                unit,
                meaning: "a thousand times the mechanism's size",
            };
            spec.values_within(limit)
                .map_err(|m| ProblemError::invalid(path, "[analysis].input", m))?
        }
    };
    let straight_line = match &analysis.straight_line {
        Some(spec) => Some(straight_line(problem, mech, spec, &phi)?),
        None => None,
    };
    Ok(AnalysisRequest {
        title: problem.file.title.clone(),
        phi,
        centres,
        frames,
        accelerations: false,
        angles: false,
        input_speed,
        straight_line,
    })
}

/// `[analysis].straight_line` checked: a moving point, a finite window from <= to in the
/// file's input unit holding at least three of the swept inputs `phi` (request units).
fn straight_line(
    problem: &Problem,
    mech: &Mechanism,
    spec: &StraightLineSpec,
    phi: &[f64],
) -> Result<StraightLineWindow, ProblemError> {
    let err = |m: String| ProblemError::invalid(&problem.path, "[analysis].straight_line", m);
    let point = mech.point_index(&spec.point).ok_or_else(|| {
        let names = mech.points.iter().map(|p| p.name.as_str());
        err(unknown_name("point", &spec.point, names))
    })?;
    if mech.points[point].fixed {
        return Err(err(format!(
            "point {} is fixed: give a moving point",
            spec.point
        )));
    }
    if !(spec.from.is_finite() && spec.to.is_finite()) || spec.from > spec.to {
        return Err(err(format!(
            "needs finite from <= to, got from = {} and to = {}",
            spec.from, spec.to
        )));
    }
    let (from, to) = match mech.input_kind() {
        InputKind::Angle => (spec.from.to_radians(), spec.to.to_radians()),
        InputKind::Length => (spec.from, spec.to),
    };
    let window = StraightLineWindow { point, from, to };
    let held = phi.iter().filter(|&&p| window.holds(p)).count();
    if held < 3 {
        return Err(err(format!(
            "the window from {} to {} holds {held} of the swept inputs; a line needs at least 3",
            spec.from, spec.to
        )));
    }
    Ok(window)
}
