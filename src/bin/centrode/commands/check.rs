//! `centrode check`: validate a problem file and print what it describes.

use std::path::Path;

use anyhow::Result;

use centrode::kinematics::icr::KennedyPlan;
use centrode::kinematics::position::PositionSolver;
use centrode::kinematics::{ConstraintSet, Driver};
use centrode::problem::Problem;

/// `centrode check FILE`.
pub fn command(file: &Path) -> Result<()> {
    let problem = Problem::load(file)?;
    problem.validate()?;
    let mech = problem.mechanism()?;
    let request = problem.analysis_request(&mech)?;
    // The [synthesis] section and its target files, as synth would read them (no sweep).
    let synthesis = match problem.file.synthesis {
        Some(_) => {
            let sp = problem.synthesis()?;
            problem.optimizer_settings()?;
            Some(sp)
        }
        None => None,
    };
    say!("{}: valid", file.display());
    if !request.title.is_empty() {
        say!("title: {}", request.title);
    }
    say!("points ({}):", mech.points.len());
    for p in &mech.points {
        say!(
            "  {:<8} ({}, {}){}",
            p.name,
            p.initial.x,
            p.initial.y,
            if p.fixed { "  fixed" } else { "" }
        );
    }
    say!("bodies ({}):", mech.bodies.len());
    for (b, body) in mech.bodies.iter().enumerate() {
        let names: Vec<&str> = body
            .points
            .iter()
            .map(|&p| mech.points[p].name.as_str())
            .collect();
        say!(
            "  {:<8} [{}]{}",
            body.name,
            names.join(", "),
            if b == mech.ground { "  ground" } else { "" }
        );
    }
    say!("joints ({}):", mech.joints().len());
    for j in mech.joints() {
        let names: Vec<&str> = j
            .bodies
            .iter()
            .map(|&b| mech.bodies[b].name.as_str())
            .collect();
        say!(
            "  {:<8} joins {}",
            mech.points[j.point].name,
            names.join(", ")
        );
    }
    if !mech.slides.is_empty() {
        say!("slides ({}):", mech.slides.len());
        for s in &mech.slides {
            let holders: Vec<&str> = (0..mech.bodies.len())
                .filter(|&b| {
                    mech.bodies[b].points.contains(&s.point)
                        || (b == mech.ground && mech.points[s.point].fixed)
                })
                .map(|b| mech.bodies[b].name.as_str())
                .collect();
            let kind = match s.slider {
                Some(b) => format!(
                    "prismatic: {} keeps its angle to the guide",
                    mech.bodies[b].name
                ),
                None => "pin in slot".to_string(),
            };
            let kind = match s.travel {
                Some([lo, hi]) => format!("{kind}; travel {lo} to {hi}"),
                None => kind,
            };
            say!(
                "  {:<8} of {} slides on {}-{} of {} ({kind})",
                mech.points[s.point].name,
                holders.join(", "),
                mech.points[s.on.0].name,
                mech.points[s.on.1].name,
                mech.bodies[s.guide].name
            );
        }
    }
    match mech.driver {
        Driver::Segment { from, to, body } => say!(
            "driver: absolute rotation of segment {}-{} (body {})",
            mech.points[from].name,
            mech.points[to].name,
            mech.bodies[body].name
        ),
        Driver::Relative { body, relative_to } => say!(
            "driver: rotation of {} relative to {}",
            mech.bodies[body].name,
            mech.bodies[relative_to].name
        ),
        Driver::Distance { from, to } => say!(
            "driver: linear actuator {}-{} (the input is its extension from its initial length {}{})",
            mech.points[from].name,
            mech.points[to].name,
            centrode::error::significant(
                (mech.points[to].initial - mech.points[from].initial).norm(),
                6
            ),
            problem.file.units.as_deref().map(|u| format!(" {u}")).unwrap_or_default()
        ),
        Driver::Travel { slide } => {
            let s = mech.slides[slide];
            say!(
                "driver: travel of {} along {}-{}",
                mech.points[s.point].name,
                mech.points[s.on.0].name,
                mech.points[s.on.1].name
            )
        }
    }
    let geometry = super::geometry_lines(&mech, problem.file.units.as_deref().unwrap_or(""));
    if !geometry.is_empty() {
        say!("geometry:");
        for line in geometry {
            say!("  {line}");
        }
    }
    let cs = ConstraintSet::new(&mech);
    let sliding = cs.n_sliding_equations();
    if sliding == 0 {
        say!(
            "degrees of freedom: 1 ({} moving coordinates, {} rigid-body equations, {} with the driver)",
            mech.n_q(),
            cs.n_body_equations(),
            cs.n_rows
        );
    } else {
        say!(
            "degrees of freedom: 1 ({} moving coordinates, {} rigid-body and {} sliding equations, {} with the driver)",
            mech.n_q(),
            cs.n_body_equations() - sliding,
            sliding,
            cs.n_rows
        );
    }
    let mut solver = PositionSolver::new(&cs, mech.length_scale(), Default::default());
    let x0 = mech.initial_coordinates();
    let mut xdot = vec![0.0; mech.n_x()];
    match solver.velocity(&cs, &x0, &x0, 0.0, &mut xdot) {
        Ok(()) => say!("initial configuration: regular (the driver moves every moving point)"),
        Err(_) => {
            say!("initial configuration: singular Jacobian (a limit or dead-centre position)")
        }
    }
    let plan = KennedyPlan::new(&mech);
    let n = mech.bodies.len();
    say!(
        "instant centres: {} primary, {} found by Kennedy's theorem, {} of {} in all (the rest by velocity analysis)",
        plan.primary.len(),
        plan.steps.len(),
        plan.primary.len() + plan.steps.len(),
        n * (n - 1) / 2
    );
    say!(
        "analysis: {} input value(s), {} requested centre(s)",
        request.phi.len(),
        request.centres.len()
    );
    if let Some(sp) = synthesis {
        let points: usize = sp.targets().iter().map(|t| t.points.len()).sum();
        say!(
            "synthesis: {} design variable(s), {} target(s) with {points} point(s), {} constraint(s)",
            sp.n(),
            sp.targets().iter().filter(|t| !t.assembly_only).count(),
            sp.constraint_names().len()
        );
    }
    Ok(())
}
