//! `centrode analyze`: sweep the input range, write analysis.csv and analysis.svg, print a
//! summary.

use std::path::Path;

use anyhow::{Context, Result};

use centrode::analysis::analyze;
use centrode::problem::Problem;
use centrode::report::view::View;
use centrode::report::{self, plot};

use super::{degrees, title_or};

/// Which extra files `analyze` writes.
#[derive(Debug, Clone, Copy, Default)]
pub struct Pages {
    /// analysis.html, the animated viewer.
    pub html: bool,
    /// analysis.png, the plot as a picture.
    pub png: bool,
}

/// `centrode analyze FILE --out DIR [--velocities] [--accelerations] [--angles] [--html]
/// [--png]`.
pub fn command(
    file: &Path,
    out: &Path,
    columns: report::CsvColumns,
    accelerations: bool,
    pages: Pages,
) -> Result<()> {
    let html = pages.html;
    let problem = Problem::load(file)?;
    let mech = problem.mechanism()?;
    let mut request = problem.analysis_request(&mech)?;
    request.accelerations = accelerations;
    let analysis = analyze(&mech, &request);
    let csv = report::Content::Stream(Box::new(|w| {
        report::write_analysis_csv(w, &mech, &request, &analysis, columns)
    }));
    let units = problem.file.units.as_deref().unwrap_or("");
    let svg = plot::analysis_plot(&mech, units, &request, &analysis)
        .map_err(|e| anyhow::anyhow!("plotting: {e}"))?;
    let mut files: Vec<(String, report::Content)> = vec![("analysis.csv".into(), csv)];
    if pages.png {
        let (name, png) = super::png_of("analysis.svg", &svg)?;
        files.push((name, png.into()));
    }
    files.insert(1, ("analysis.svg".into(), svg.into()));
    if html {
        let page = viewer_page(&problem, &mech, &request, &analysis);
        files.push(("analysis.html".into(), page.into()));
    }
    report::write_set(out, "analyze", &files)
        .with_context(|| format!("writing the results into {}", out.display()))?;
    let mut wrote: Vec<String> = files
        .iter()
        .map(|(name, _)| out.join(name).display().to_string())
        .collect();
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
    let last = wrote.pop().unwrap_or_default();
    say!("  wrote {} and {last}", wrote.join(", "));
    Ok(())
}

/// The viewer page of an analysis (centres swept again in the ground's frame if the request
/// gives one in another: the page shows both centrodes of every centre).
pub fn viewer_page(
    problem: &Problem,
    mech: &centrode::Mechanism,
    request: &centrode::analysis::AnalysisRequest,
    analysis: &centrode::analysis::Analysis,
) -> String {
    let units = problem.file.units.as_deref().unwrap_or("");
    if request.frames.iter().all(Option::is_none) {
        return View::of_analysis(mech, units, request, analysis).html();
    }
    let mut ground = request.clone();
    ground.frames.clear();
    let a = analyze(mech, &ground);
    View::of_analysis(mech, units, &ground, &a).html()
}

/// `centrode view FILE [--out PAGE]`.
pub fn view(file: &Path, out: Option<&Path>) -> Result<()> {
    let problem = Problem::load(file)?;
    let mech = problem.mechanism()?;
    let request = problem.analysis_request(&mech)?;
    let analysis = analyze(&mech, &request);
    let page = viewer_page(&problem, &mech, &request, &analysis);
    let path = out.map_or_else(|| file.with_extension("html"), Path::to_path_buf);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    report::write_atomic(&path, page.as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    say!("wrote {}", path.display());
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
