//! The optimized mechanism as a problem file (`best.toml`).

use crate::problem::schema::{PointSpec, Timing, Units};
use crate::problem::Problem;
use crate::synthesis::problem::{Follows, InputModel};
use crate::synthesis::{SynthReport, SynthesisProblem};

/// The optimized mechanism as a problem file: points moved to the design, targets inline,
/// the file's `[analysis]` kept with the target centres added to its centres, and the design
/// report as a comment header.
pub(super) fn with_design(
    problem: &Problem,
    sp: &SynthesisProblem,
    z: &[f64],
    report: &SynthReport,
) -> Result<String, toml::ser::Error> {
    let mut file = problem.file.clone();
    let mut x0 = vec![0.0; sp.mech.n_x()];
    sp.initial_coordinates(z, &mut x0);
    for (i, (_, p)) in file.points.iter_mut().enumerate() {
        *p = PointSpec {
            x: x0[2 * i],
            y: x0[2 * i + 1],
            fixed: p.fixed,
        };
    }
    file.title = format!(
        "{} (optimized by centrode synth, objective {:.6e})",
        sp.title, report.objective
    );
    for t in &sp.targets {
        if let Follows::Icr {
            body,
            relative_to,
            frame,
        } = t.follows
        {
            let names = |b: usize| sp.mech.bodies[b].name.clone();
            let pair = match frame {
                None => {
                    crate::problem::schema::IcrSpec::Pair(vec![names(body), names(relative_to)])
                }
                Some(f) => {
                    crate::problem::schema::IcrSpec::Table(crate::problem::schema::IcrTable {
                        body: names(body),
                        relative_to: names(relative_to),
                        frame: Some(names(f)),
                    })
                }
            };
            if !file.analysis.icr.contains(&pair) {
                file.analysis.icr.push(pair);
            }
        }
    }
    if let Some(spec) = file.synthesis.as_mut() {
        for (ts, t) in spec.target.iter_mut().zip(&sp.targets) {
            // Inline points so the file stands alone; prescribed inputs back in file units.
            let to_units = |phi: f64| match ts.input_units {
                Units::Deg => phi.to_degrees(),
                Units::Rad => phi,
            };
            // Each row: the target's values (x, y; x, y, angle; or the angle, angles in the
            // file's angle unit) and, where the timing carries it, the input.
            let values = |i: usize| -> Vec<f64> {
                let p = t.points[i];
                match t.follows {
                    Follows::Pose { .. } => {
                        vec![p.x, p.y, crate::analysis::as_given(to_units(t.angles[i]))]
                    }
                    Follows::Angle { .. } => vec![crate::analysis::as_given(to_units(t.angles[i]))],
                    Follows::Icr { .. } | Follows::Path { .. } => vec![p.x, p.y],
                }
            };
            let with_input = |base: &[f64]| -> Vec<Vec<f64>> {
                (0..t.points.len())
                    .map(|i| {
                        let mut row = values(i);
                        row.push(crate::analysis::as_given(
                            (to_units(base[i]) - ts.input_offset) / ts.input_scale,
                        ));
                        row
                    })
                    .collect()
            };
            let pts: Vec<Vec<f64>> = match (&t.inputs, ts.timing) {
                (InputModel::Prescribed { base }, Timing::Prescribed) => with_input(base),
                (InputModel::Offset { base, .. }, Timing::Offset) if ts.input_step.is_none() => {
                    with_input(base)
                }
                _ => (0..t.points.len()).map(values).collect(),
            };
            ts.points = Some(pts);
            ts.file = None;
            ts.columns = None;
        }
    }
    let text = toml::to_string(&file)?;
    let header: String = crate::synthesis::report::summary_lines(report)
        .iter()
        .map(|l| format!("# {}\n", comment_text(l)))
        .collect();
    Ok(format!(
        "# Written by centrode synth from {}\n{header}{text}",
        comment_text(&problem.path.display().to_string())
    ))
}

/// Text for one TOML comment line: control characters (a newline in a path, say) escaped as
/// `\u{..}`, so the comment cannot end early and the file stays valid TOML.
fn comment_text(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                format!("\\u{{{:x}}}", c as u32)
            } else {
                c.to_string()
            }
        })
        .collect()
}
