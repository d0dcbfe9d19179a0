//! The optimized mechanism as a problem file (`best.toml`).

use crate::problem::schema::{FollowsSpec, PointSpec, Timing, Units};
use crate::problem::Problem;
use crate::synthesis::model::{Follows, InputModel};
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
        // The scales the objective used, which would otherwise follow from the new design.
        spec.length_scale = Some(sp.length);
        spec.far_distance = Some(sp.far_distance);
        for (ts, t) in spec.target.iter_mut().zip(&sp.targets) {
            if let (
                Follows::Pose { length, .. } | Follows::Angle { length, .. },
                FollowsSpec::Pose { angle_length, .. } | FollowsSpec::Angle { angle_length, .. },
            ) = (t.follows, &mut ts.follows)
            {
                *angle_length = Some(length);
            }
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
            // The optimized timing goes into the file, so that loading it gives the design
            // that was evaluated: the offset of offset timing, the inputs of free timing.
            let pts: Vec<Vec<f64>> = match (&t.inputs, ts.timing) {
                (InputModel::Prescribed { base }, Timing::Prescribed) => with_input(base),
                (InputModel::Offset { base, var }, Timing::Offset) => {
                    ts.offset = Some(crate::analysis::as_given(to_units(z[*var])));
                    if ts.input_step.is_none() {
                        with_input(base)
                    } else {
                        (0..t.points.len()).map(values).collect()
                    }
                }
                (InputModel::Free { first, direction }, Timing::Free) => {
                    let mut phi = z[*first];
                    let mut base = vec![phi];
                    for i in 1..t.points.len() {
                        phi += direction * z[first + i];
                        base.push(phi);
                    }
                    with_input(&base)
                }
                _ => (0..t.points.len()).map(values).collect(),
            };
            // The column names stay where they name the values written (a knee's
            // `flexion_deg`, which the viewer shows beside phi).
            let width = pts.first().map_or(0, Vec::len);
            ts.columns = ts
                .columns
                .take()
                .filter(|c| c.len() == width && pts.iter().all(|r| r.len() == width));
            ts.points = Some(pts);
            ts.file = None;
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

/// What a written design gives when it is read back as a user would read it.
#[derive(Debug, Clone, PartialEq)]
pub struct RoundTrip {
    /// The objective F of the file's own design (its coordinates and timing), evaluated from
    /// the loaded file.
    pub objective: f64,
    /// The objective the report states.
    pub reported: f64,
    /// Whether the two agree to [`ROUND_TRIP_TOLERANCE`] relative, or below that to the
    /// round-off of the file's decimals: `1e-24 L^2` per target entry plus
    /// sum_i |dF/dz_i z_i| 4 eps (each written value off by 4 units in the last place).
    pub objective_agrees: bool,
    /// Where the target evaluation and an analysis of the loaded mechanism at fine steps
    /// (at most [`ROUND_TRIP_STEP_DEG`] apart, every target input among them) disagree: the
    /// first target input (degrees of phi) where one assembles and the other does not, or
    /// their poses differ by more than 1e-6 of the length scale, and that difference. None
    /// when they agree everywhere: the analysis, the plots and the viewer show the design
    /// that was evaluated.
    pub branch_mismatch: Option<(f64, f64)>,
}

/// Largest relative difference between a written design's objective and its report.
pub const ROUND_TRIP_TOLERANCE: f64 = 1e-9;

/// Units in the last place by which a written value may differ from the design's (the
/// shortest decimal that reads back to the same f64, and a timing through degrees and back).
const WRITTEN_VALUE_ULPS: f64 = 4.0;

/// Largest step of the analysis that a written design's target evaluation is checked against.
pub const ROUND_TRIP_STEP_DEG: f64 = 0.5;

/// Reads `text` (a design written by [`Problem::with_design`]) as the problem file `path`,
/// evaluates its own design and analyses its mechanism through the target inputs at fine
/// steps: the check that what `report` states is what the file gives.
pub fn round_trip(
    path: &std::path::Path,
    text: &str,
    report: &SynthReport,
) -> Result<RoundTrip, crate::error::ProblemError> {
    let problem = Problem::parse(path, text)?;
    let sp = problem.synthesis()?;
    let z = sp.initial_design();
    let mut ev = crate::synthesis::Evaluator::new(&sp);
    let mut gradient = vec![0.0; z.len()];
    let objective = ev.objective_and_gradient(&z, &mut gradient);
    let reported = report.objective;
    let entries: usize = sp.targets.iter().map(|t| t.n_inputs()).sum();
    // What the file's decimals can move F by: every written value off by a few units in the
    // last place (the timing goes through degrees), to first order; where a design is nearly
    // singular its objective is that sensitive.
    let precision: f64 = gradient
        .iter()
        .zip(&z)
        .map(|(g, v)| (g * v).abs() * WRITTEN_VALUE_ULPS * f64::EPSILON)
        .sum();
    let floor = 1e-24 * sp.length * sp.length * entries as f64 + precision;
    let objective_agrees = (objective - reported).abs()
        <= ROUND_TRIP_TOLERANCE * reported.abs().max(objective.abs()) + floor;
    // The target evaluation's poses (its sweep through the target inputs alone) against an
    // analysis that steps finely through them, from the initial pose.
    let mech = problem.mechanism()?;
    let phis = &ev.phis;
    let (lo, hi) = phis
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), &p| (a.min(p), b.max(p)));
    let step = ROUND_TRIP_STEP_DEG.to_radians();
    let n = ((hi - lo) / step).ceil().min(1e6) as usize;
    let mut request = crate::analysis::AnalysisRequest {
        phi: phis.to_vec(),
        ..Default::default()
    };
    request
        .phi
        .extend((0..=n).map(|k| lo + (hi - lo) * k as f64 / n.max(1) as f64));
    let analysis = crate::analysis::analyze(&mech, &request);
    let tol = 1e-6 * sp.length;
    let mut branch_mismatch = None;
    for (k, &phi) in phis.iter().enumerate() {
        let (a, b) = (ev.sweep.assembled[k], analysis.sweep.assembled[k]);
        let d = if a && b {
            let (xa, xb) = (ev.sweep.pose(k), analysis.sweep.pose(k));
            xa.iter()
                .zip(xb)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max)
        } else if a == b {
            0.0
        } else {
            f64::INFINITY
        };
        if d > tol {
            branch_mismatch = Some((crate::analysis::input_degrees(phi), d));
            break;
        }
    }
    Ok(RoundTrip {
        objective,
        reported,
        objective_agrees,
        branch_mismatch,
    })
}
