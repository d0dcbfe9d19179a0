//! `centrode analyze`: sweep the input range, write analysis.csv and analysis.svg, print a
//! summary.

use std::path::Path;

use anyhow::{Context, Result};

use centrode::analysis::analyze;
use centrode::problem::Problem;
use centrode::report::{self, plot};

use super::{degrees, title_or};

/// `centrode analyze FILE --out DIR [--velocities] [--accelerations] [--angles]`.
pub fn command(
    file: &Path,
    out: &Path,
    columns: report::CsvColumns,
    accelerations: bool,
) -> Result<()> {
    let problem = Problem::load(file)?;
    let mech = problem.mechanism()?;
    let mut request = problem.analysis_request(&mech)?;
    request.accelerations = accelerations;
    let analysis = analyze(&mech, &request);
    let csv = report::analysis_csv(&mech, &request, &analysis, columns);
    let svg = plot::analysis_plot(&mech, &request, &analysis)
        .map_err(|e| anyhow::anyhow!("plotting: {e}"))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let csv_path = out.join("analysis.csv");
    let svg_path = out.join("analysis.svg");
    report::write_atomic(&csv_path, &csv)
        .with_context(|| format!("writing {}", csv_path.display()))?;
    report::write_atomic(&svg_path, svg.as_bytes())
        .with_context(|| format!("writing {}", svg_path.display()))?;

    let s = analysis.summary();
    say!("{}", title_or(&request.title, file));
    say!("  inputs assembled: {} of {}", s.assembled, s.inputs);
    if s.assembled_ranges.is_empty() {
        say!("  assembled input range: none");
    }
    for r in &s.assembled_ranges {
        say!(
            "  assembled input range: {} to {} deg",
            degrees(r.from_deg),
            degrees(r.to_deg)
        );
    }
    say!(
        "  largest residual 1/2|Phi|^2: {:.3e} (at {} deg)",
        s.largest_residual.0,
        degrees(s.largest_residual.1)
    );
    for (r, &(i, j)) in analysis.pairs.iter().enumerate() {
        let name = format!(
            "{} relative to {}",
            mech.bodies[i].name, mech.bodies[j].name
        );
        match s.at_infinity[r].as_slice() {
            [] => say!("  centre of {name}: no input with the centre at infinity"),
            v => say!(
                "  centre of {name}: at infinity at {} input(s): {}",
                v.len(),
                list_degrees(v)
            ),
        }
        if !s.undefined[r].is_empty() {
            say!(
                "  centre of {name}: undefined (relative rest or singular) at {}",
                list_degrees(&s.undefined[r])
            );
        }
    }
    say!("  wrote {} and {}", csv_path.display(), svg_path.display());
    Ok(())
}

fn list_degrees(v: &[f64]) -> String {
    let shown: Vec<String> = v
        .iter()
        .take(8)
        .map(|d| format!("{} deg", degrees(*d)))
        .collect();
    if v.len() > 8 {
        format!("{}, ...", shown.join(", "))
    } else {
        shown.join(", ")
    }
}
