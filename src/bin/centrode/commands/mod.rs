//! The commands of the `centrode` program, one module each, and what they share: printing
//! that survives a closed pipe, the interrupt flag set by Ctrl-C, and progress bars.

/// println! that ends the program quietly when stdout is closed (`centrode check f | head`).
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($t)*).is_err() {
            std::process::exit(0)
        }
    }};
}

pub mod analyze;
pub mod bench;
pub mod campaign;
pub mod check;
pub mod compare;
pub mod exact;
pub mod synth;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use centrode::optim::Method;

/// The flag Ctrl-C sets, installed once for the whole program (the library only reads it).
pub fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        // Where no handler can be installed, Ctrl-C ends the program at once.
        let _ = ctrlc::set_handler(move || f.store(true, Ordering::Relaxed));
        flag
    })
    .clone()
}

/// Whether `text`, a problem file written as `path` (best.toml), loads as `centrode check`
/// would load it: its mechanism, analysis and synthesis sections. The optimizers can propose
/// a degenerate design (two points of a body driven together); such a file is not written.
pub fn loadable(path: &Path, text: &str) -> Result<(), String> {
    let p = centrode::Problem::parse(path, text).map_err(|e| e.to_string())?;
    let m = p.mechanism().map_err(|e| e.to_string())?;
    p.analysis_request(&m).map_err(|e| e.to_string())?;
    if p.file.synthesis.is_some() {
        p.synthesis().map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The design `z` of `sp` as the problem file `path` (best.toml), checked by reading it back
/// as a user would ([`centrode::problem::round_trip`]): Ok(None), with a warning in the
/// report, where the design is degenerate and does not load; an error where the file's own
/// design re-evaluates to another objective than the report's (nothing is then written); a
/// warning in the report where an analysis at fine steps follows another branch than the
/// target evaluation did.
pub fn design_file(
    problem: &centrode::Problem,
    sp: &centrode::SynthesisProblem,
    z: &[f64],
    rep: &mut centrode::synthesis::SynthReport,
    path: &Path,
) -> anyhow::Result<Option<String>> {
    use anyhow::Context;
    let text = problem
        .with_design(sp, z, rep)
        .context("writing best.toml")?;
    if let Err(why) = loadable(path, &text) {
        let say = format!(
            "the design is degenerate, {} is not written: {why}",
            path.display()
        );
        eprintln!("warning: {say}");
        rep.note = Some(match rep.note.take() {
            Some(n) => format!("{n}; {say}"),
            None => say,
        });
        return Ok(None);
    }
    let rt = centrode::problem::round_trip(path, &text, rep)
        .with_context(|| format!("reading back {}", path.display()))?;
    if !rt.objective_agrees {
        anyhow::bail!(
            "{} re-evaluates to objective {:e}, the run reported {:e}: the written design is \
             not the one evaluated (a bug; nothing is written)",
            path.display(),
            rt.objective,
            rt.reported
        );
    }
    let Some((at, d)) = rt.branch_mismatch else {
        return Ok(Some(text));
    };
    let unit = if sp.length_unit().is_empty() {
        String::new()
    } else {
        format!(" {}", sp.length_unit())
    };
    rep.warnings.push(if d.is_finite() {
        format!(
            "at phi = {at} deg an analysis of {} in steps of at most {} deg reaches another \
             pose than the target evaluation (by {d:.3e}{unit}): the motion passes a singular \
             configuration (a change point or bifurcation) between the target inputs, and the \
             plots and `analyze` follow another branch than the one evaluated",
            path.display(),
            centrode::problem::ROUND_TRIP_STEP_DEG
        )
    } else {
        format!(
            "at phi = {at} deg an analysis of {} in steps of at most {} deg and the target \
             evaluation disagree on whether the design assembles: the motion passes a \
             singular configuration between the target inputs",
            path.display(),
            centrode::problem::ROUND_TRIP_STEP_DEG
        )
    });
    rep.feasible = false;
    rep.branch_mismatch_deg = Some(at);
    // The header of the file is the report: written again with the warning.
    Ok(Some(
        problem
            .with_design(sp, z, rep)
            .context("writing best.toml")?,
    ))
}

/// The PNG of an SVG plot (`--png`), twice its size; warns when no font was found for the
/// text.
pub fn png_of(name: &str, svg: &str) -> anyhow::Result<(String, Vec<u8>)> {
    let png =
        centrode::report::png::render(svg, 2.0).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    if !png.fonts {
        eprintln!("warning: no system font found: {name} is drawn without its text");
    }
    Ok((name.replace(".svg", ".png"), png.bytes))
}

/// Parses an optimizer name, with the list of names in the error.
pub fn parse_method(option: &str, name: &str) -> anyhow::Result<Method> {
    Method::parse(name.trim()).ok_or_else(|| {
        anyhow::anyhow!(
            "{option}: unknown optimizer \"{name}\" (choose one of {})",
            Method::names()
        )
    })
}

/// A title, or the file's path where the problem has none.
pub fn title_or(title: &str, file: &std::path::Path) -> String {
    if title.is_empty() {
        file.display().to_string()
    } else {
        title.to_string()
    }
}

/// Degrees for display: rounded to 1e-9 deg, so that 118 does not print as
/// 118.00000000000001.
pub fn degrees(d: f64) -> f64 {
    centrode::analysis::as_given(d)
}

/// `v` to 6 significant digits (a spacing computed from a range, shown without noise).
pub fn significant(v: f64) -> f64 {
    centrode::error::significant(v, 6)
}

/// The lines that describe a mechanism's geometry as a designer reads it: its links (the
/// distances between each moving body's joints at the initial pose) and the Grashof class of
/// each four-bar loop, lengths in `units`.
pub fn geometry_lines(mech: &centrode::Mechanism, units: &str) -> Vec<String> {
    let unit = if units.is_empty() {
        String::new()
    } else {
        format!(" {units}")
    };
    let name = |p: usize| mech.points[p].name.as_str();
    let mut out: Vec<String> = mech
        .link_lengths()
        .into_iter()
        .map(|(b, i, j, d)| {
            format!(
                "link {} {}-{}: {}{unit}",
                mech.bodies[b].name,
                name(i),
                name(j),
                centrode::error::significant(d, 6)
            )
        })
        .collect();
    let x0 = mech.initial_coordinates();
    for l in mech.four_bar_loops() {
        let names: Vec<&str> = l
            .bodies
            .iter()
            .map(|&b| mech.bodies[b].name.as_str())
            .collect();
        out.push(format!(
            "four-bar loop {}: {}",
            names.join(", "),
            mech.grashof(&l, &x0).name()
        ));
    }
    out
}

/// `--view x0,x1,y0,y1`: four finite numbers with x0 < x1 and y0 < y1.
pub fn parse_view(text: &str) -> std::result::Result<[f64; 4], String> {
    let v: Vec<&str> = text.split(',').map(str::trim).collect();
    let [x0, x1, y0, y1] = v[..] else {
        return Err(format!(
            "give the window as x0,x1,y0,y1 (four numbers), got {} value(s)",
            v.len()
        ));
    };
    let num = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{s:?} is not a finite number"))
    };
    let w = [num(x0)?, num(x1)?, num(y0)?, num(y1)?];
    if w[0] >= w[1] || w[2] >= w[3] {
        return Err(format!(
            "x0 < x1 and y0 < y1 are needed, got x {} to {} and y {} to {}",
            w[0], w[1], w[2], w[3]
        ));
    }
    Ok(w)
}
