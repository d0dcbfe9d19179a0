//! The optimized mechanism as a problem file (`best.toml`).

use crate::problem::schema::{PhiSpec, PointSpec, RangeSpec, Timing, Units};
use crate::problem::Problem;
use crate::synthesis::problem::{Follows, InputModel};
use crate::synthesis::{SynthReport, SynthesisProblem};

/// The optimized mechanism as a problem file: points moved to the design, targets inline,
/// the analysis range covering the target inputs and the target centres requested.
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
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for t in &report.targets {
        for p in &t.points {
            lo = lo.min(p.input_deg);
            hi = hi.max(p.input_deg);
        }
    }
    if lo.is_finite() && hi.is_finite() {
        let (from, to) = (lo.floor(), hi.ceil().max(lo.floor() + 1.0));
        file.analysis.phi_deg = PhiSpec::Range(RangeSpec {
            from,
            to,
            step: 1.0,
        });
    }
    file.analysis.icr = sp
        .targets
        .iter()
        .filter_map(|t| match t.follows {
            Follows::Icr { body, relative_to } => Some(vec![
                sp.mech.bodies[body].name.clone(),
                sp.mech.bodies[relative_to].name.clone(),
            ]),
            Follows::Path { .. } => None,
        })
        .collect();
    if let Some(spec) = file.synthesis.as_mut() {
        for (ts, t) in spec.target.iter_mut().zip(&sp.targets) {
            // Inline points so the file stands alone; prescribed inputs back in file units.
            let to_units = |phi: f64| match ts.input_units {
                Units::Deg => phi.to_degrees(),
                Units::Rad => phi,
            };
            let pts: Vec<Vec<f64>> = match (&t.inputs, ts.timing) {
                (InputModel::Prescribed { base }, Timing::Prescribed) => t
                    .points
                    .iter()
                    .zip(base)
                    .map(|(p, b)| vec![p.x, p.y, (to_units(*b) - ts.input_offset) / ts.input_scale])
                    .collect(),
                (InputModel::Offset { base, .. }, Timing::Offset) if ts.input_step.is_none() => t
                    .points
                    .iter()
                    .zip(base)
                    .map(|(p, b)| vec![p.x, p.y, (to_units(*b) - ts.input_offset) / ts.input_scale])
                    .collect(),
                _ => t.points.iter().map(|p| vec![p.x, p.y]).collect(),
            };
            ts.points = Some(pts);
            ts.file = None;
            ts.columns = None;
        }
    }
    let text = toml::to_string(&file)?;
    Ok(format!(
        "# Written by centrode synth from {}\n{text}",
        problem.path.display()
    ))
}
