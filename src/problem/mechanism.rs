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
        let prismatic = match s.kind.as_deref() {
            None | Some("pin-in-slot") => false,
            Some("prismatic") => true,
            Some(other) => {
                return Err(ProblemError::from_mechanism(
                    &problem.path,
                    MechanismError::Invalid {
                        part: Part::Slide(k),
                        message: format!(
                            "unknown kind {other:?}; give \"pin-in-slot\" (the default: the point turns freely on the line) or \"prismatic\" (its body keeps its angle to the guide)"
                        ),
                    },
                ));
            }
        };
        if s.slider.is_some() && !prismatic {
            return Err(ProblemError::from_mechanism(
                &problem.path,
                MechanismError::Invalid {
                    part: Part::Slide(k),
                    message: "`slider` names the body of a prismatic pair; add kind = \"prismatic\" or leave it out".into(),
                },
            ));
        }
        b = if prismatic {
            b.prismatic(s.point.clone(), s.on.iter().cloned(), s.slider.as_deref())
        } else {
            b.slide(s.point.clone(), s.on.iter().cloned())
        };
        if let Some(t) = s.travel {
            b = b.travel(s.point.clone(), t);
        }
    }
    let d = &file.driver;
    let driver = match (&d.segment, &d.body, &d.relative_to, &d.distance, &d.slide) {
        (Some(seg), None, None, None, None) => DriverByName::Segment(seg.clone()),
        (None, Some(body), Some(relative_to), None, None) => DriverByName::Relative {
            body: body.clone(),
            relative_to: relative_to.clone(),
        },
        (None, None, None, Some(ends), None) => DriverByName::Distance(ends.clone()),
        (None, None, None, None, Some(point)) => DriverByName::Slide(point.clone()),
        _ => DriverByName::Invalid,
    };
    b.driver(driver)
        .build()
        .map_err(|e| ProblemError::from_mechanism(&problem.path, e))
}
