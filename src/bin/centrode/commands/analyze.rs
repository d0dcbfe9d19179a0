//! `centrode analyze`: sweep the input range, write analysis.csv and analysis.svg, print a
//! summary.

use std::path::Path;

use anyhow::{Context, Result};

use centrode::problem::Problem;
use centrode::report::view::View;
use centrode::report::{self, plot, ResultSet, Streamed};

use super::{degrees, title_or};

/// Which extra files `analyze` writes.
#[derive(Debug, Clone, Copy, Default)]
pub struct Pages {
    /// analysis.html, the animated viewer.
    pub html: bool,
    /// analysis.png, the plot as a picture.
    pub png: bool,
    /// linkage.dxf, the linkage at its initial pose for CAD.
    pub dxf: bool,
    /// input.svg (input.png with `png`), the plots against the input.
    pub input: bool,
    /// The plot's window (None: automatic).
    pub view: Option<[f64; 4]>,
}

/// `centrode analyze FILE --out DIR [--velocities] [--accelerations] [--angles] [--html]
/// [--png]`. The analysis is streamed: analysis.csv is written as the sweep goes (no sweep is
/// held in memory), the plot and the viewer are drawn from its drawn inputs.
pub fn command(
    file: &Path,
    out: &Path,
    columns: report::CsvColumns,
    accelerations: bool,
    pages: Pages,
) -> Result<()> {
    let problem = Problem::load(file)?;
    problem.validate()?;
    let mech = problem.mechanism()?;
    let mut request = problem.analysis_request(&mech)?;
    request.accelerations = accelerations;
    let units = problem.file.units.as_deref().unwrap_or("");
    let writing = || format!("writing the results into {}", out.display());
    let mut set = ResultSet::create(out, "analyze").with_context(writing)?;
    let staging = set.staging().to_path_buf();
    let interrupt = super::interrupt_flag();
    let streamed = set.stream("analysis.csv", |w| {
        report::stream_analysis_until(Some((w, &staging)), &mech, &request, columns, &interrupt)
    });
    let Streamed { summary, drawn } = match streamed {
        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {
            anyhow::bail!("interrupted: nothing written into {}", out.display())
        }
        r => r.with_context(writing)?,
    };
    // A problem's synthesis targets drawn with its analysis (those in the ground's frame on
    // the plot; the viewer carries those in a body's frame with it).
    let sp = match problem.file.synthesis {
        Some(_) => Some(problem.synthesis()?),
        None => None,
    };
    let targets: Vec<(String, Vec<(f64, f64)>)> = sp
        .iter()
        .flat_map(|sp| sp.targets().iter())
        .filter(|t| !t.assembly_only && t.follows.has_position())
        .filter(|t| t.follows.frame().is_none())
        .map(|t| {
            (
                t.name.clone(),
                t.points.iter().map(|p| (p.x, p.y)).collect(),
            )
        })
        .collect();
    let svg = plot::analysis_plot(
        &mech, units, &request, &drawn, &summary, pages.view, &targets,
    )?;
    let mut files = vec!["analysis.csv", "analysis.svg"];
    let png = pages
        .png
        .then(|| super::png_of("analysis.svg", &svg))
        .transpose()?;
    set.add("analysis.svg", &svg.into()).with_context(writing)?;
    if let Some((name, png)) = png {
        set.add(&name, &png.into()).with_context(writing)?;
        files.push("analysis.png");
    }
    if pages.input {
        let title = title_or(&request.title, file);
        let targets = sp.as_ref().and_then(|sp| target_input_range(sp, &mech));
        let svg = report::input_plot::input_plot(
            &mech,
            units,
            &title,
            &drawn,
            summary.straight_line.as_ref(),
            targets,
        )?;
        if pages.png {
            let (name, png) = super::png_of("input.svg", &svg)?;
            set.add(&name, &png.into()).with_context(writing)?;
            files.push("input.png");
        }
        set.add("input.svg", &svg.into()).with_context(writing)?;
        files.push("input.svg");
    }
    if pages.dxf {
        let dxf = centrode::report::cad::linkage_dxf(&mech, units);
        set.add("linkage.dxf", &dxf.into()).with_context(writing)?;
        files.push("linkage.dxf");
    }
    if pages.html {
        let mut view = View::of_analysis(&mech, units, &request, &drawn);
        if let Some(sp) = &sp {
            view = view.with_problem_targets(sp);
            if let Some(map) = problem.input_map() {
                let theta0 = sp.driver_angle(&mech.initial_coordinates()).0;
                view = view.with_input_map(&map, theta0);
            }
        }
        let page = view.html();
        set.add("analysis.html", &page.into())
            .with_context(writing)?;
        files.push("analysis.html");
    }
    set.commit().with_context(writing)?;
    let mut wrote: Vec<String> = files
        .iter()
        .map(|name| out.join(name).display().to_string())
        .collect();
    let s = summary;
    // Inputs as the file gives them: degrees of an angle, or a length in its unit.
    let kind = mech.input_kind();
    let in_unit = match centrode::analysis::input_unit(kind, units) {
        "" => String::new(),
        u => format!(" {u}"),
    };
    let list_inputs = |v: &[f64]| {
        let shown: Vec<String> = v
            .iter()
            .take(8)
            .map(|d| format!("{}{in_unit}", degrees(*d)))
            .collect();
        if v.len() > 8 {
            format!("{}, ...", shown.join(", "))
        } else {
            shown.join(", ")
        }
    };
    say!("{}", title_or(&request.title, file));
    for line in super::geometry_lines(&mech, units) {
        say!("  {line}");
    }
    say!("  inputs assembled: {} of {}", s.assembled, s.inputs);
    if s.assembled_ranges.is_empty() {
        say!("  assembled input range: none");
    }
    for r in &s.assembled_ranges {
        say!(
            "  assembled input range: {} to {}{in_unit}",
            degrees(r.from),
            degrees(r.to)
        );
    }
    for end in &s.branch_ends {
        let name = |p: usize| mech.points[p].name.as_str();
        match end.dyad {
            Some((j, h)) => {
                let dyad = if j.p == j.q {
                    format!("the dyad {}-{}-{}", name(j.a), name(j.p), name(j.b))
                } else {
                    format!(
                        "the links {}-{} and {}-{}",
                        name(j.a),
                        name(j.p),
                        name(j.q),
                        name(j.b)
                    )
                };
                say!(
                    "  the branch ends after {}{in_unit}: {dyad} comes into line there (a limit position; clearance {}{})",
                    degrees(end.at),
                    centrode::error::significant(h, 3),
                    if units.is_empty() { String::new() } else { format!(" {units}") }
                );
            }
            None => say!(
                "  the branch ends after {}{in_unit} (a limit position)",
                degrees(end.at)
            ),
        }
    }
    if !s.other_mode.is_empty() {
        say!(
            "  assembles in another assembly mode (a dyad flipped; not followed; written assembled = false, other_mode = true) at {} input(s): {}",
            s.other_mode.len(),
            list_inputs(&s.other_mode)
        );
    }
    say!(
        "  largest residual 1/2|Phi|^2: {:.3e} (at {}{in_unit})",
        s.largest_residual.0,
        degrees(s.largest_residual.1)
    );
    for (r, &(i, j)) in request.centres.iter().enumerate() {
        let name = match request.frames.get(r).copied().flatten() {
            Some(f) => format!(
                "{} relative to {} (in the frame of {})",
                mech.bodies[i].name, mech.bodies[j].name, mech.bodies[f].name
            ),
            None => format!(
                "{} relative to {}",
                mech.bodies[i].name, mech.bodies[j].name
            ),
        };
        match s.at_infinity[r].as_slice() {
            [] => say!("  centre of {name}: no input with the centre at infinity"),
            v => say!(
                "  centre of {name}: at infinity at {} input(s): {}",
                v.len(),
                list_inputs(v)
            ),
        }
        if !s.undefined[r].is_empty() {
            say!(
                "  centre of {name}: undefined (relative rest or singular) at {}",
                list_inputs(&s.undefined[r])
            );
        }
    }
    let unit = if units.is_empty() {
        String::new()
    } else {
        format!(" {units}")
    };
    for (at, range) in &s.transmissions {
        let joint = &mech.points[at.point()].name;
        match range {
            Some([lo, hi]) => say!(
                "  transmission angle at {joint}: {:.2} to {:.2} deg over the assembled inputs (at {}{in_unit} and {}{in_unit}){}",
                lo.0.to_degrees(),
                hi.0.to_degrees(),
                degrees(lo.1),
                degrees(hi.1),
                if lo.0.to_degrees() < 30.0 || hi.0.to_degrees() > 150.0 {
                    "; outside 30 to 150 deg: near a dead centre"
                } else {
                    ""
                }
            ),
            None => say!("  transmission angle at {joint}: never assembled"),
        }
    }
    if let Some(fit) = &s.straight_line {
        for line in straight_line_lines(&mech, fit, units, &in_unit) {
            say!("  {line}");
        }
    }
    // A full turn of the input, assembled throughout: the strokes' share of it.
    let (lo, hi) = request
        .phi
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &p| {
            (a.min(p), b.max(p))
        });
    let full_turn = kind == centrode::kinematics::InputKind::Angle
        && s.assembled == s.inputs
        && hi - lo >= std::f64::consts::TAU - 1e-9;
    for (t, sl) in s.slides.iter().zip(&mech.slides) {
        let name = format!(
            "slide of {} on {}-{}",
            mech.points[sl.point].name, mech.points[sl.on.0].name, mech.points[sl.on.1].name
        );
        let Some(t) = t else {
            say!("  {name}: never assembled");
            continue;
        };
        say!(
            "  {name}: travel from {:.4} to {:.4}{unit} (stroke {:.4}{unit}) along the guide from the initial position, at {}{in_unit} and {}{in_unit} (the extremes of the inputs swept)",
            t.min.0 + 0.0,
            t.max.0 + 0.0,
            t.stroke(),
            degrees(t.min.1),
            degrees(t.max.1)
        );
        if let Some([lo, hi]) = sl.travel {
            let tol = 1e-9 * mech.length_scale();
            let (below, above) = (t.min.0 < lo - tol, t.max.0 > hi + tol);
            if below || above {
                let mut beyond = Vec::new();
                if below {
                    beyond.push(format!(
                        "to {:.4}{unit} at {}{in_unit}",
                        t.min.0,
                        degrees(t.min.1)
                    ));
                }
                if above {
                    beyond.push(format!(
                        "to {:.4}{unit} at {}{in_unit}",
                        t.max.0,
                        degrees(t.max.1)
                    ));
                }
                say!(
                    "  {name}: BEYOND its travel {} to {}{unit}: it goes {}",
                    lo,
                    hi,
                    beyond.join(" and ")
                );
            } else {
                say!("  {name}: within its travel {} to {}{unit}", lo, hi);
            }
        }
        // A slider on the ground's guide: its strokes' shares of the turn (a quick return
        // where they differ), as resolved by the inputs swept.
        if full_turn && t.stroke() > 0.0 && sl.guide == mech.ground {
            let (forward, back) = t.strokes_deg();
            let spacing = (hi - lo).to_degrees() / (s.inputs.max(2) - 1) as f64;
            say!(
                "  {name}: strokes over {} deg (out) and {} deg (back) of the input's turn, time ratio {:.2} (to the inputs swept, {} deg apart)",
                degrees(forward),
                degrees(back),
                forward.max(back) / forward.min(back),
                degrees(crate::commands::significant(spacing))
            );
        }
    }
    let last = wrote.pop().unwrap_or_default();
    say!("  wrote {} and {last}", wrote.join(", "));
    Ok(())
}

/// `centrode view FILE [--out PAGE]`.
pub fn view(file: &Path, out: Option<&Path>) -> Result<()> {
    let problem = Problem::load(file)?;
    problem.validate()?;
    let mech = problem.mechanism()?;
    let request = problem.analysis_request(&mech)?;
    let columns = report::CsvColumns::default();
    let Streamed { drawn, .. } =
        report::stream_analysis(None, &mech, &request, columns).context("analysing")?;
    let units = problem.file.units.as_deref().unwrap_or("");
    let page = View::of_analysis(&mech, units, &request, &drawn).html();
    let path = out.map_or_else(|| file.with_extension("html"), Path::to_path_buf);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    report::write_atomic(&path, page.as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    say!("wrote {}", path.display());
    Ok(())
}

/// What `analyze` says of a straight-line fit: the deviation from the least-squares line, the
/// travel along it and the line itself.
fn straight_line_lines(
    mech: &centrode::Mechanism,
    fit: &centrode::analysis::straight_line::StraightLineFit,
    units: &str,
    in_unit: &str,
) -> Vec<String> {
    let kind = mech.input_kind();
    let shown = |v: f64| degrees(centrode::analysis::shown_input(kind, v));
    let w = fit.window;
    let unit = if units.is_empty() {
        String::new()
    } else {
        format!(" {units}")
    };
    let sig = |v: f64| centrode::error::significant(v, 4);
    let head = format!(
        "straight line of {} from {}{in_unit} to {}{in_unit}",
        mech.points[w.point].name,
        shown(w.from),
        shown(w.to)
    );
    let mut lines = Vec::new();
    match fit.line {
        None if fit.inputs < 2 => lines.push(format!(
            "{head}: {} of its inputs assembled, too few for a line",
            fit.inputs
        )),
        None => lines.push(format!("{head}: the point does not move")),
        Some(l) => {
            let share = fit.max_deviation.0 / fit.travel;
            lines.push(format!(
                "{head}: within {}{unit} of its least-squares line (largest at {}{in_unit}; RMS {}{unit}) over {} inputs and {}{unit} of travel ({} of it)",
                sig(fit.max_deviation.0),
                shown(fit.max_deviation.1),
                sig(fit.rms_deviation),
                fit.inputs,
                sig(fit.travel),
                if share.is_finite() { format!("{:.2e}", share) } else { "all".into() }
            ));
            // To a millionth of a degree (a line along x shows 0, not 4e-15).
            let angle = (l.direction.y.atan2(l.direction.x).to_degrees() * 1e6).round() / 1e6 + 0.0;
            lines.push(format!(
                "  the line: through ({}, {}){unit} at {} deg to the x axis",
                centrode::error::significant(l.centre.x, 6),
                centrode::error::significant(l.centre.y, 6),
                centrode::error::significant(angle, 4)
            ));
        }
    }
    if fit.not_assembled > 0 {
        lines.push(format!(
            "  {} input(s) of the window off the branch of the initial pose, left out of the fit",
            fit.not_assembled
        ));
    }
    lines
}

/// The smallest and largest input (degrees) of the synthesis targets at the problem's own
/// design (the file's initial coordinates and timing), those that are not a sweep's grid or
/// assembly-only; None where there are none.
fn target_input_range(
    sp: &centrode::synthesis::SynthesisProblem,
    mech: &centrode::Mechanism,
) -> Option<(f64, f64)> {
    use centrode::synthesis::model::InputModel;
    let z = sp.initial_design();
    let theta0 = sp.driver_angle(&mech.initial_coordinates()).0;
    let mut inputs = Vec::new();
    let mut range: Option<(f64, f64)> = None;
    for (t, target) in sp.targets().iter().enumerate() {
        let start = inputs.len();
        sp.target_inputs(t, &z, theta0, &mut inputs);
        if target.assembly_only || matches!(target.inputs, InputModel::Nearest { .. }) {
            continue;
        }
        for &phi in &inputs[start..] {
            let d = phi.to_degrees();
            range = Some(range.map_or((d, d), |(a, b)| (a.min(d), b.max(d))));
        }
    }
    range
}
