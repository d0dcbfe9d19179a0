//! `[points]`, `[bodies]`, `[[slides]]` and `[driver]` -> [`Mechanism`].

use crate::error::{MechanismError, Part, ProblemError};
use crate::kinematics::{DriverByName, Mechanism, MechanismBuilder};
use crate::problem::Problem;

/// Builds and validates the mechanism a problem file describes.
pub(super) fn build(problem: &Problem) -> Result<Mechanism, ProblemError> {
    let file = &problem.file;
    let mut b = MechanismBuilder::new();
    for (name, p) in &file.points {
        b = b.with_point(name.clone(), p.x, p.y, p.fixed);
    }
    for (name, list) in &file.bodies {
        b = b.body(name.clone(), list.iter().cloned());
    }
    for (k, s) in file.slides.iter().enumerate() {
        match s.kind.as_deref() {
            None | Some("pin-in-slot") => {}
            Some(other) => {
                let message = if other == "prismatic" {
                    "kind \"prismatic\" (the two bodies keeping their angle) is not supported yet; \
                     a pin in slot (`kind = \"pin-in-slot\"`, the default) turns freely"
                        .to_string()
                } else {
                    format!("unknown kind {:?}; the one kind is \"pin-in-slot\"", other)
                };
                return Err(ProblemError::from_mechanism(
                    &problem.path,
                    MechanismError::Invalid {
                        part: Part::Slide(k),
                        message,
                    },
                ));
            }
        }
        b = b.slide(s.point.clone(), s.on.iter().cloned());
    }
    let d = &file.driver;
    let driver = match (&d.segment, &d.body, &d.relative_to) {
        (Some(seg), None, None) => DriverByName::Segment(seg.clone()),
        (None, Some(body), Some(relative_to)) => DriverByName::Relative {
            body: body.clone(),
            relative_to: relative_to.clone(),
        },
        _ => DriverByName::Invalid,
    };
    b.driver(driver)
        .build()
        .map_err(|e| ProblemError::from_mechanism(&problem.path, e))
}
