//! `centrode exact`: every solution of an exact synthesis problem by homotopy continuation.
//! Today: motion generation through five poses (Burmester), every real dyad paired into every
//! four-bar, each written as a problem file whose analysis meets the poses.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Context, Result};

use centrode::problem::Problem;
use centrode::report::ResultSet;
use centrode::synthesis::burmester::{five_pose_dyads, four_bars, FourBar, Pose};
use centrode::synthesis::model::Follows;

/// A number in a problem file or the table: 12 significant digits (no rounding noise).
fn num(v: f64) -> f64 {
    centrode::error::significant(v, 12) + 0.0
}

/// The problem file of four-bar `f` (its inputs at the poses as the analysis list).
fn solution_toml(f: &FourBar, k: usize, of: &Path, units: &str) -> String {
    let m = &f.mechanism;
    let x = m.initial_coordinates();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Exact solution {k} of {}: a four-bar through its five poses, driven by the crank A-B;\n\
         # [analysis] lists the crank inputs (deg) at which the coupler point P and the\n\
         # coupler meet the poses, in the poses' order. Written by centrode exact.",
        of.display()
    );
    let _ = writeln!(s, "title = \"Exact solution {k} of {}\"", of.display());
    if !units.is_empty() {
        let _ = writeln!(s, "units = \"{units}\"");
    }
    let _ = writeln!(s, "\n[points]");
    for (i, p) in m.points.iter().enumerate() {
        let fixed = if p.fixed { ", fixed = true" } else { "" };
        let _ = writeln!(
            s,
            "{} = {{ x = {:?}, y = {:?}{fixed} }}",
            p.name,
            num(x[2 * i]),
            num(x[2 * i + 1])
        );
    }
    let _ = writeln!(
        s,
        "\n[bodies]\nground = [\"A\", \"D\"]\ncrank = [\"A\", \"B\"]\ncoupler = [\"B\", \"C\", \"P\"]\nrocker = [\"D\", \"C\"]\n\n[driver]\nbody = \"crank\"\nrelative_to = \"ground\"\n\n[analysis]"
    );
    let inputs: Vec<String> = f
        .inputs
        .iter()
        .map(|v| format!("{:?}", num(v.to_degrees())))
        .collect();
    let _ = writeln!(s, "phi_deg = [{}]", inputs.join(", "));
    s
}

/// `centrode exact FILE --out DIR`.
pub fn command(file: &Path, out: &Path, seed: u64) -> Result<()> {
    let problem = Problem::load(file)?;
    problem.validate()?;
    if problem.file.synthesis.is_none() {
        bail!(
            "{}: no [synthesis] section: exact synthesis takes the targets of one",
            file.display()
        );
    }
    let sp = problem.synthesis()?;
    let units = problem.file.units.as_deref().unwrap_or("");
    let poses: Vec<&centrode::synthesis::model::Target> = sp
        .targets()
        .iter()
        .filter(|t| matches!(t.follows, Follows::Pose { .. }))
        .collect();
    let Some(t) = poses.first() else {
        bail!(
            "{}: no pose target ([[synthesis.target]] kind = \"pose\"): exact synthesis solves \
             motion generation through five poses (Burmester); path and function generation are \
             not yet exact problems",
            file.display()
        );
    };
    if t.points.len() != 5 {
        bail!(
            "{}: [[synthesis.target]] {} has {} poses; exact motion generation takes five \
             (Burmester's problem: fewer leave a curve of dyads, more have none in general)",
            file.display(),
            t.name,
            t.points.len()
        );
    }
    let five: [Pose; 5] = std::array::from_fn(|k| Pose {
        point: t.points[k],
        angle: t.angles[k],
    });
    let found = five_pose_dyads(&five, seed).with_context(|| format!("{}", file.display()))?;
    let mut bars = four_bars(&five, &found.dyads);
    // Defect-free first, then by size.
    bars.sort_by(|a, b| {
        b.defect_free().cmp(&a.defect_free()).then(
            a.mechanism
                .length_scale()
                .total_cmp(&b.mechanism.length_scale()),
        )
    });
    let writing = || format!("writing the results into {}", out.display());
    let mut set = ResultSet::create(out, "exact").with_context(writing)?;
    let mut entries = Vec::new();
    for (k, f) in bars.iter().enumerate() {
        let name = format!("solution_{:03}.toml", k + 1);
        set.add(&name, &solution_toml(f, k + 1, file, units).into())
            .with_context(writing)?;
        let m = &f.mechanism;
        let x0 = m.initial_coordinates();
        let grashof = m
            .four_bar_loops()
            .first()
            .map(|l| m.grashof(l, &x0).name().to_string());
        let d = |i: usize| &found.dyads[i];
        entries.push(serde_json::json!({
            "file": name,
            "crank": { "ground": [num(d(f.crank).ground.x), num(d(f.crank).ground.y)], "moving": [num(d(f.crank).moving.x), num(d(f.crank).moving.y)], "length": num(d(f.crank).length), "certified": d(f.crank).certified },
            "rocker": { "ground": [num(d(f.rocker).ground.x), num(d(f.rocker).ground.y)], "moving": [num(d(f.rocker).moving.x), num(d(f.rocker).moving.y)], "length": num(d(f.rocker).length), "certified": d(f.rocker).certified },
            "inputs_deg": f.inputs.iter().map(|v| num(v.to_degrees())).collect::<Vec<_>>(),
            "grashof": grashof,
            "in_order": f.in_order,
            "on_one_branch": f.on_one_branch,
            "meets_poses": f.meets_poses,
            "defect_free": f.defect_free(),
            "point_error": f.point_error,
            "angle_error_deg": f.angle_error.to_degrees(),
            "size": num(m.length_scale()),
        }));
    }
    let json = serde_json::json!({
        "problem": file.display().to_string(),
        "kind": "motion generation, five poses (Burmester)",
        "seed": seed,
        "paths": found.paths,
        "finite_dyads": found.finite,
        "certified_dyads": found.certified,
        "real_dyads": found.real,
        "paths_elsewhere": found.other,
        "four_bars": bars.len(),
        "defect_free": bars.iter().filter(|f| f.defect_free()).count(),
        "solutions": entries,
    });
    set.add(
        "solutions.json",
        &serde_json::to_string_pretty(&json)?.into(),
    )
    .with_context(writing)?;
    set.commit().with_context(writing)?;
    say!("{}", super::title_or(sp.title(), file));
    say!(
        "  five poses: {} paths tracked, {} finite dyads ({} certified by Smale's alpha test), {} real ({} paths at infinity or singular)",
        found.paths,
        found.finite,
        found.certified,
        found.real,
        found.other
    );
    say!(
        "  four-bars of two real dyads (either driving): {}, {} free of order, branch and circuit defects",
        bars.len(),
        bars.iter().filter(|f| f.defect_free()).count()
    );
    let unit = if units.is_empty() {
        String::new()
    } else {
        format!(" {units}")
    };
    for (k, f) in bars.iter().enumerate() {
        let m = &f.mechanism;
        let x0 = m.initial_coordinates();
        let class = m
            .four_bar_loops()
            .first()
            .map_or("", |l| m.grashof(l, &x0).name());
        let defects: Vec<&str> = [
            (!f.in_order, "order"),
            (!f.on_one_branch, "branch"),
            (f.on_one_branch && !f.meets_poses, "circuit"),
        ]
        .iter()
        .filter(|d| d.0)
        .map(|d| d.1)
        .collect();
        say!(
            "  solution_{:03}: crank {:.4}{unit}, rocker {:.4}{unit}, {class}, {}",
            k + 1,
            found.dyads[f.crank].length,
            found.dyads[f.rocker].length,
            if defects.is_empty() {
                "meets the poses in order".to_string()
            } else {
                format!("defects: {}", defects.join(", "))
            }
        );
    }
    say!(
        "  wrote {} (solution_001.toml ... solution_{:03}.toml and solutions.json)",
        out.display(),
        bars.len()
    );
    Ok(())
}
