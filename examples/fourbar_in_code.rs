//! A four-bar built in code, swept over a turn of its crank, then synthesized so that its
//! coupler point passes through five points, all in code: no problem file, no TOML.
//!
//! Run with `cargo run --release --example fourbar_in_code`.

use centrode::analysis::{analyze, AnalysisRequest};
use centrode::kinematics::MechanismBuilder;
use centrode::optim::{Budget, Local, Method, Settings};
use centrode::synthesis::builder::{TargetRequest, Timing};
use centrode::synthesis::model::VariableKind;
use centrode::synthesis::report::in_file_units;
use centrode::synthesis::{synthesize, SynthOptions, SynthesisProblem};

/// The four-bar with pivots A and D, joints B and C and coupler point P at `[a, d, b, c, p]`.
fn fourbar(
    [a, d, b, c, p]: [[f64; 2]; 5],
) -> Result<centrode::kinematics::Mechanism, centrode::error::MechanismError> {
    MechanismBuilder::new()
        .fixed("A", a[0], a[1])
        .fixed("D", d[0], d[1])
        .point("B", b[0], b[1])
        .point("C", c[0], c[1])
        .point("P", p[0], p[1])
        .body("ground", ["A", "D"])
        .body("crank", ["A", "B"])
        .body("coupler", ["B", "C", "P"])
        .body("rocker", ["D", "C"])
        .drive_relative("crank", "ground")
        .build()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A crank-rocker (lengths in mm): ground A-D 40, crank A-B 10, coupler B-C with a coupler
    // point P off the line B-C, rocker D-C.
    let mech = fourbar([
        [0.0, 0.0],
        [40.0, 0.0],
        [0.0, 10.0],
        [35.0, 30.0],
        [20.0, 35.0],
    ])?;

    // Sweep a full turn of the crank in steps of 5 degrees, with the coupler's instant centre.
    let coupler = mech.body_index("coupler").ok_or("no coupler")?;
    let ground = mech.body_index("ground").ok_or("no ground")?;
    let request = AnalysisRequest::degrees(0.0, 360.0, 5.0).with_centre(coupler, ground);
    let analysis = analyze(&mech, &request);
    let summary = analysis.summary();
    println!(
        "sweep: {} of {} inputs assembled, largest residual {:.1e}",
        summary.assembled, summary.inputs, summary.largest_residual.0
    );
    let p = mech.point_index("P").ok_or("no P")?;
    let at = |k: usize| {
        let x = analysis.sweep.pose(k);
        (x[2 * p], x[2 * p + 1])
    };
    println!(
        "coupler point at 0, 90, 180 deg: {:.3?}, {:.3?}, {:.3?}",
        at(0),
        at(18),
        at(36)
    );

    // Synthesis: move the pivots and joints so that P passes through five points of the
    // analysed curve in order (free timing, steps of at most 90 degrees), starting from a
    // perturbed design.
    let target: Vec<[f64; 2]> = [0, 8, 16, 24, 32]
        .iter()
        .map(|&k| {
            let (x, y) = at(k);
            [x, y]
        })
        .collect();
    let start = fourbar([
        [1.0, -1.0],
        [41.0, 1.0],
        [0.5, 10.5],
        [34.0, 31.0],
        [21.0, 34.0],
    ])?;
    let timing = Timing::Free {
        inputs: None,
        first_bounds: None,
        max_step: Some(90.0),
        descending: false,
    };
    let sp = SynthesisProblem::builder(start)
        .length_unit("mm")
        .free(["A", "D", "B", "C", "P"])
        .bounds(-20.0, 60.0)
        .target(TargetRequest::path("P", target, timing))
        .build()?;
    let opts = SynthOptions {
        method: Method::Multistart(Local::Lm),
        settings: Settings::default(),
        threads: 0,
        // Stop once the path is matched to rounding (F in mm^2).
        budget: Budget::new(Method::Multistart(Local::Lm), Some(20_000), None)?.with_target(1e-20),
    };
    let result = synthesize(&sp, &opts, None)?;
    println!(
        "synthesis ({}): objective {:.3e} mm^2 after {} evaluations, stopped: {}",
        result.optimizer,
        result.best_f,
        result.evaluations,
        centrode::synthesis::report::stop_text(result.stop)
    );
    // The design in the file's units: coordinates in mm, the free inputs in degrees.
    for (v, &z) in sp.variables().iter().zip(&result.best_z) {
        let value = in_file_units(&sp, v.kind, z);
        let unit = match v.kind {
            VariableKind::Coordinate(_) => "mm",
            _ => "deg",
        };
        println!("  {:<14} {value:.4} {unit}", v.name);
    }
    Ok(())
}
