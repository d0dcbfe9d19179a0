//! `[[synthesis.target]]` -> [`TargetRequest`]: what it follows, its rows (inline or from a
//! CSV file) and its timing, with the file's input map phi = input_scale * input +
//! input_offset applied.

use std::path::Path;

use crate::error::ProblemError;
use crate::problem::schema::{
    FollowsSpec, PhiSpec, RangeSpec, Reference, TargetSpec, Timing, Units,
};
use crate::problem::Problem;
use crate::synthesis::builder::{self, AngleUnit, TargetRequest};

/// The file's name of a timing mode.
fn timing_name(t: Timing) -> &'static str {
    match t {
        Timing::Prescribed => "prescribed",
        Timing::Offset => "offset",
        Timing::Free => "free",
        Timing::None => "none",
    }
}

/// A target's input map read backwards: the input as its file writes it,
/// (phi_u + theta0_u - offset) / scale, phi_u the input from the initial pose in the target's
/// angle unit and theta0_u the driver's initial angle where the inputs are absolute (else 0).
#[derive(Debug, Clone, PartialEq)]
pub struct InputMap {
    /// The input column's name (`flexion_deg`), or `input` where the columns are not named.
    pub name: String,
    /// `input_scale`.
    pub scale: f64,
    /// `input_offset`, in the target's angle unit.
    pub offset: f64,
    /// The target's angle unit is radians (else degrees).
    pub radians: bool,
    /// The inputs are absolute driver angles (`input_reference = "absolute"`).
    pub absolute: bool,
}

impl InputMap {
    /// The file's input at `phi_deg` (degrees from the initial pose) for a design whose
    /// driver starts at `theta0` radians (used only for absolute inputs).
    pub fn input(&self, phi_deg: f64, theta0: f64) -> f64 {
        let (phi, theta0) = if self.radians {
            (phi_deg.to_radians(), theta0)
        } else {
            (phi_deg, theta0.to_degrees())
        };
        let reference = if self.absolute { theta0 } else { 0.0 };
        (phi + reference - self.offset) / self.scale
    }

    /// The pair (a, b) of input = a phi_deg + b.
    pub fn affine(&self, theta0: f64) -> (f64, f64) {
        let b = self.input(0.0, theta0);
        (self.input(1.0, theta0) - b, b)
    }
}

/// [`crate::problem::Problem::input_map`].
pub fn input_map(problem: &Problem) -> Option<InputMap> {
    let s = problem.file.synthesis.as_ref()?;
    s.target.iter().find_map(|ts| {
        let named = ts
            .columns
            .as_ref()
            .and_then(|c| c.get(ts.follows.values()))
            .cloned();
        let mapped = ts.input_scale != 1.0
            || ts.input_offset != 0.0
            || ts.input_units == Units::Rad
            || ts.input_reference == Reference::Absolute;
        (ts.timing != Timing::None && (mapped || named.is_some())).then(|| InputMap {
            name: named.unwrap_or_else(|| "input".into()),
            scale: ts.input_scale,
            offset: ts.input_offset,
            radians: ts.input_units == Units::Rad,
            absolute: ts.input_reference == Reference::Absolute,
        })
    })
}

/// One `[[synthesis.target]]` as a builder's target request.
pub(super) fn request(
    problem: &Problem,
    t: usize,
    ts: &TargetSpec,
) -> Result<TargetRequest, ProblemError> {
    let entry = format!("[[synthesis.target]] {}", t + 1);
    let err = |m: String| ProblemError::invalid(&problem.path, entry.clone(), m);
    if !(ts.input_scale.is_finite() && ts.input_offset.is_finite()) || ts.input_scale == 0.0 {
        return Err(err(
            "input_scale must be finite and non-zero, input_offset finite".into(),
        ));
    }
    if ts.offset.is_some() && ts.timing != Timing::Offset {
        return Err(err(format!(
            "`offset` applies to timing \"offset\" only, not \"{}\"",
            timing_name(ts.timing)
        )));
    }
    let rows = target_rows(problem, &entry, ts, &err)?;
    let values = ts.follows.values();
    // phi (in input_units) of a row's input.
    let mapped = |r: &Vec<f64>| ts.input_scale * r[values] + ts.input_offset;
    let timing = match ts.timing {
        Timing::Prescribed => builder::Timing::Prescribed(rows.iter().map(mapped).collect()),
        Timing::Offset => builder::Timing::Offset {
            inputs: match ts.input_step {
                Some(step) => (0..rows.len())
                    .map(|i| ts.input_scale * step * i as f64)
                    .collect(),
                None => rows.iter().map(mapped).collect(),
            },
            offset: ts.offset,
            bounds: ts.offset_bounds,
        },
        Timing::Free => builder::Timing::Free {
            // The inputs as written (an input column).
            inputs: rows
                .iter()
                .all(|r| r.len() > values)
                .then(|| rows.iter().map(mapped).collect()),
            first_bounds: ts.offset_bounds,
            max_step: ts.max_input_step,
            descending: ts.input_scale < 0.0,
        },
        Timing::None => {
            let [from, to, step] = ts
                .sweep
                .ok_or_else(|| err("timing \"none\" needs `sweep = [from, to, step]`".into()))?;
            let grid = PhiSpec::Range(RangeSpec { from, to, step })
                .values()
                .map_err(|m| err(format!("sweep: {m}")))?;
            builder::Timing::Nearest(grid)
        }
    };
    let xy = || rows.iter().map(|r| [r[0], r[1]]);
    let (mut request, angle_length) = match &ts.follows {
        FollowsSpec::Icr {
            body,
            relative_to,
            frame,
        } => {
            let r = TargetRequest::centre(body, relative_to, xy(), timing);
            let r = match frame {
                Some(f) => r.in_frame(f),
                None => r,
            };
            (r, None)
        }
        FollowsSpec::Path { point } => (TargetRequest::path(point, xy(), timing), None),
        FollowsSpec::Pose {
            point,
            segment: s,
            angle_length,
        } => (
            TargetRequest::pose(
                point,
                [s[0].as_str(), s[1].as_str()],
                rows.iter().map(|r| [r[0], r[1], r[2]]),
                timing,
            ),
            *angle_length,
        ),
        FollowsSpec::Angle {
            segment: s,
            angle_length,
        } => (
            TargetRequest::angle(
                [s[0].as_str(), s[1].as_str()],
                rows.iter().map(|r| r[0]),
                timing,
            ),
            *angle_length,
        ),
    };
    request = request.weight(ts.weight).unit(match ts.input_units {
        Units::Deg => AngleUnit::Degrees,
        Units::Rad => AngleUnit::Radians,
    });
    if let Some(l) = angle_length {
        request = request.angle_length(l);
    }
    if ts.input_reference == Reference::Absolute {
        request = request.absolute_inputs();
    }
    Ok(request)
}

/// The target's rows `[x, y]` or `[x, y, input]`, from its CSV file or inline.
pub(super) fn target_rows(
    problem: &Problem,
    entry: &str,
    ts: &TargetSpec,
    err: &impl Fn(String) -> ProblemError,
) -> Result<Vec<Vec<f64>>, ProblemError> {
    let needs_input =
        ts.timing == Timing::Prescribed || (ts.timing == Timing::Offset && ts.input_step.is_none());
    let values = ts.follows.values();
    // Free timing may give the inputs of its start design: `columns` naming an input column.
    let given_input =
        ts.timing == Timing::Free && ts.columns.as_ref().is_some_and(|c| c.len() > values);
    let rows = match (&ts.file, &ts.points) {
        (Some(f), None) => {
            let p = problem.dir().join(f);
            read_csv(
                &p,
                entry,
                ts.columns.as_deref(),
                values,
                needs_input || given_input,
            )
            .map_err(|e| match e {
                ProblemError::Invalid { entry, message, .. } => ProblemError::Invalid {
                    path: problem.path.clone(),
                    entry,
                    message: format!("{}: {message}", p.display()),
                },
                e => e,
            })?
        }
        (None, Some(pts)) => {
            let want = values + needs_input as usize;
            for (i, r) in pts.iter().enumerate() {
                if r.len() < want {
                    let names = ["angle", "x, y", "x, y, angle"][values.clamp(1, 3) - 1];
                    return Err(err(format!(
                        "point {} has {} values; this target with timing \"{}\" needs {want} ({names}{})",
                        i + 1,
                        r.len(),
                        timing_name(ts.timing),
                        if needs_input { ", input" } else { "" }
                    )));
                }
                if let Some(c) = ts.columns.as_ref().filter(|c| c.len() != r.len()) {
                    return Err(err(format!(
                        "point {} has {} values but `columns` names {} ({}); with inline points `columns` names their values",
                        i + 1,
                        r.len(),
                        c.len(),
                        c.join(", ")
                    )));
                }
                if r.iter().any(|v| !v.is_finite()) {
                    return Err(err(format!("point {} is not finite", i + 1)));
                }
                if r.iter()
                    .any(|v| v.abs() > crate::kinematics::builder::MAX_COORDINATE)
                {
                    return Err(err(format!(
                        "point {} has a value beyond {:e}, the largest coordinate a mechanism may use",
                        i + 1,
                        crate::kinematics::builder::MAX_COORDINATE
                    )));
                }
            }
            pts.clone()
        }
        (Some(_), Some(_)) => return Err(err("give either `file` or `points`, not both".into())),
        (None, None) => {
            return Err(err(
                "give the target points: `file = \"...csv\"` or `points = [[x, y], ...]`".into(),
            ))
        }
    };
    if rows.is_empty() {
        return Err(err("no target points".into()));
    }
    if ts.timing == Timing::Free {
        let with = rows.iter().filter(|r| r.len() > values).count();
        if with != 0 && with != rows.len() {
            return Err(err(format!(
                "{with} of {} points give an input: with free timing give the start design's \
                 inputs for every point or for none",
                rows.len()
            )));
        }
    }
    Ok(rows)
}

/// Reads target rows from CSV text: `columns` picks x, y and optionally the input.
pub(super) fn read_csv(
    path: &Path,
    entry: &str,
    columns: Option<&[String]>,
    values: usize,
    want_input: bool,
) -> Result<Vec<Vec<f64>>, ProblemError> {
    let bad = |m: String| ProblemError::invalid(path, entry, m);
    let text = crate::problem::read_bounded(path, crate::problem::MAX_FILE_BYTES)
        .map_err(|e| bad(format!("cannot read target file: {e}")))?;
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
    let want = values + want_input as usize;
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
            "this target needs {want} columns ({}{}), the file gives {}",
            ["angle", "x, y", "x, y, angle"][values.clamp(1, 3) - 1],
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
            if v.abs() > crate::kinematics::builder::MAX_COORDINATE {
                return Err(bad(format!(
                    "line {line}: {v} is beyond {:e}, the largest value a target may use",
                    crate::kinematics::builder::MAX_COORDINATE
                )));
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
