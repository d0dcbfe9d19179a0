//! `[synthesis]` -> [`SynthesisProblem`]: the section's entries translated into
//! [`SynthesisBuilder`] calls (the target points read from a CSV file or inline, the file's
//! input map applied), the builder's errors told of the file's entry;
//! `[synthesis.optimizer]` -> [`Settings`].

use crate::error::ProblemError;
use crate::optim::Settings;
use crate::problem::schema::SynthesisSpec;
use crate::problem::Problem;
use crate::synthesis::builder::SynthesisBuilder;
use crate::synthesis::model::SynthesisProblem;

mod targets;

pub use targets::{input_map, InputMap};

/// Validates the `[synthesis]` section of a problem file.
pub(super) fn build(problem: &Problem) -> Result<SynthesisProblem, ProblemError> {
    let mech = problem.mechanism()?;
    // The whole file is checked, so every command accepts and rejects the same files (the
    // design report sweeps `[analysis]`).
    crate::problem::analysis::request(problem, &mech)?;
    let spec = section(problem)?;
    let mut b = SynthesisProblem::builder(mech)
        .title(problem.file.title.clone())
        .length_unit(problem.file.units.clone().unwrap_or_default())
        .free(spec.free.iter().cloned())
        .bounds(spec.bounds[0], spec.bounds[1])
        .penalty_weight(spec.penalty_weight)
        .constraint_weight(spec.constraint_weight);
    for (key, bounds) in &spec.bounds_for {
        b = b.bounds_for(key.clone(), bounds[0], bounds[1]);
    }
    b = settings(b, spec);
    for (t, ts) in spec.target.iter().enumerate() {
        b = b.target(targets::request(problem, t, ts)?);
    }
    b.build()
        .map_err(|e| ProblemError::from_synthesis(&problem.path, e))
}

/// The optional settings and constraints of `[synthesis]`, those the file gives.
fn settings(mut b: SynthesisBuilder, spec: &SynthesisSpec) -> SynthesisBuilder {
    let given =
        |b: SynthesisBuilder, v: Option<f64>, f: fn(SynthesisBuilder, f64) -> SynthesisBuilder| {
            match v {
                Some(v) => f(b, v),
                None => b,
            }
        };
    b = given(b, spec.length_scale, SynthesisBuilder::length_scale);
    b = given(b, spec.far_distance, SynthesisBuilder::far_distance);
    b = given(b, spec.tolerance, SynthesisBuilder::tolerance);
    b = given(b, spec.motion_step_deg, SynthesisBuilder::motion_step_deg);
    b = given(b, spec.min_link_length, SynthesisBuilder::min_link_length);
    b = given(b, spec.max_link_length, SynthesisBuilder::max_link_length);
    b = given(b, spec.min_separation, SynthesisBuilder::min_separation);
    b = given(
        b,
        spec.min_ternary_angle_deg,
        SynthesisBuilder::min_ternary_angle_deg,
    );
    b = given(b, spec.singular_margin, SynthesisBuilder::singular_margin);
    if let Some(r) = spec.pivot_region {
        b = b.pivot_region(r.x, r.y);
    }
    if let Some([min, max]) = spec.transmission_angle_deg {
        b = b.transmission_angle_deg(min, max);
    }
    if let Some(a) = &spec.actuator {
        b = b.actuator_length(a.between.clone(), a.length);
    }
    if let Some([from, to]) = spec.assemble_over {
        b = b.assemble_over(from, to);
    }
    if let Some(class) = spec.grashof {
        b = b.grashof(class);
    }
    b
}

/// The optimizer settings of `[synthesis.optimizer]`, validated.
pub(super) fn optimizer_settings(problem: &Problem) -> Result<Settings, ProblemError> {
    let spec = section(problem)?;
    let settings = spec.optimizer.clone().unwrap_or_default();
    settings.validate().map_err(|e| {
        ProblemError::invalid(
            &problem.path,
            format!("[synthesis.optimizer.{}].{}", e.method, e.setting),
            e.message,
        )
    })?;
    Ok(settings)
}

fn section(problem: &Problem) -> Result<&SynthesisSpec, ProblemError> {
    problem.file.synthesis.as_ref().ok_or_else(|| {
        ProblemError::invalid(
            &problem.path,
            "[synthesis]",
            "the file has no [synthesis] section",
        )
    })
}
