//! `[analysis]` -> [`AnalysisRequest`].

use crate::analysis::AnalysisRequest;
use crate::error::ProblemError;
use crate::kinematics::Mechanism;
use crate::problem::Problem;

/// The input values (degrees in the file, radians in the request) and the requested centres.
pub(super) fn request(
    problem: &Problem,
    mech: &Mechanism,
) -> Result<AnalysisRequest, ProblemError> {
    let path = &problem.path;
    let analysis = &problem.file.analysis;
    let mut centres = Vec::with_capacity(analysis.icr.len());
    for (k, pair) in analysis.icr.iter().enumerate() {
        let entry = format!("[analysis].icr[{}]", k + 1);
        if pair.len() != 2 {
            return Err(ProblemError::invalid(
                path,
                entry,
                format!("a centre is [body, relative_to], got {} names", pair.len()),
            ));
        }
        let body = |name: &str| {
            mech.body_index(name).ok_or_else(|| {
                ProblemError::invalid(path, entry.clone(), format!("unknown body \"{name}\""))
            })
        };
        let (a, b) = (body(&pair[0])?, body(&pair[1])?);
        if a == b {
            return Err(ProblemError::invalid(
                path,
                entry,
                "a body has no centre relative to itself",
            ));
        }
        centres.push((a, b));
    }
    let phi = analysis
        .phi_deg
        .values()
        .map_err(|m| ProblemError::invalid(path, "[analysis].phi_deg", m))?
        .into_iter()
        .map(f64::to_radians)
        .collect();
    Ok(AnalysisRequest {
        title: problem.file.title.clone(),
        phi,
        centres,
    })
}
