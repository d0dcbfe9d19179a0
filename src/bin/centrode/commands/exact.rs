//! `centrode exact`: every solution of an exact synthesis problem by homotopy continuation.
//! Motion generation through five poses (Burmester: every real dyad, paired into every
//! four-bar) and function generation through three to five precision points (Freudenstein),
//! each four-bar written as a problem file whose analysis meets the targets.

use std::path::Path;

use anyhow::{bail, Context, Result};

use centrode::problem::Problem;
use centrode::report::ResultSet;
use centrode::synthesis::burmester::FourBar;
use centrode::synthesis::burmester::{five_pose_dyads, four_bars, Pose};
use centrode::synthesis::freudenstein::{self, function_generators, PrecisionPoint};
use centrode::synthesis::model::{Follows, InputModel};

/// A number in a problem file or the table: 12 significant digits (no rounding noise).
fn num(v: f64) -> f64 {
    centrode::error::significant(v, 12) + 0.0
}

/// The problem file of exact solution `k` of `of`: mechanism `m` (its initial pose the first
/// target's, driven by its body `crank` relative to `ground`), `what` it does, its `inputs`
/// (radians) listed as the analysis. Written through the file's own schema (so any point
/// name is quoted as TOML needs).
fn solution_toml(
    m: &centrode::Mechanism,
    inputs: &[f64],
    k: usize,
    of: &Path,
    units: &str,
    what: &str,
) -> Result<String> {
    use centrode::problem::schema::{AnalysisSpec, DriverSpec, PointSpec};
    use centrode::problem::{PhiSpec, ProblemFile};
    let x = m.initial_coordinates();
    let file = ProblemFile {
        title: format!("Exact solution {k} of {}", of.display()),
        units: (!units.is_empty()).then(|| units.to_string()),
        points: m
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let spec = PointSpec {
                    x: num(x[2 * i]),
                    y: num(x[2 * i + 1]),
                    fixed: p.fixed,
                };
                (p.name.clone(), spec)
            })
            .collect(),
        bodies: m
            .bodies
            .iter()
            .map(|b| {
                let names = b.points.iter().map(|&p| m.points[p].name.clone()).collect();
                (b.name.clone(), names)
            })
            .collect(),
        slides: Vec::new(),
        driver: DriverSpec {
            segment: None,
            body: Some("crank".into()),
            relative_to: Some("ground".into()),
            distance: None,
            slide: None,
        },
        analysis: AnalysisSpec {
            phi_deg: Some(PhiSpec::List(
                inputs.iter().map(|v| num(v.to_degrees())).collect(),
            )),
            ..AnalysisSpec::default()
        },
        synthesis: None,
    };
    let header: String = format!(
        "Exact solution {k} of {}: {what}.\n\
         [analysis] lists the crank inputs (deg) at which it meets the targets, in their\n\
         order. Written by centrode exact.",
        of.display()
    )
    .lines()
    .map(|l| format!("# {l}\n"))
    .collect();
    Ok(format!("{header}{}", toml::to_string(&file)?))
}

/// Adds `json` as solutions.json to `set` and commits the set into `out`.
fn commit_with_summary(mut set: ResultSet, json: &serde_json::Value, out: &Path) -> Result<()> {
    let writing = || format!("writing the results into {}", out.display());
    set.add(
        "solutions.json",
        &serde_json::to_string_pretty(json)?.into(),
    )
    .with_context(writing)?;
    set.commit().with_context(writing)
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
    let angles = sp
        .targets()
        .iter()
        .find(|t| matches!(t.follows, Follows::Angle { .. }));
    if let (None, Some(t)) = (poses.first(), angles) {
        return function_generation(file, out, seed, &problem, t);
    }
    let path = sp
        .targets()
        .iter()
        .find(|t| matches!(t.follows, Follows::Path { .. }));
    if let (None, Some(t)) = (poses.first(), path) {
        return path_generation(file, out, seed, &problem, t);
    }
    let Some(t) = poses.first() else {
        bail!(
            "{}: no pose or angle target: exact synthesis solves motion generation through five \
             poses (kind = \"pose\", Burmester) and function generation through three to five \
             precision points (kind = \"angle\", Freudenstein) and path generation through five \
             points at prescribed crank rotations or nine with free timing (kind = \"path\")",
            file.display()
        );
    };
    if t.points.len() == 4 {
        return four_poses(file, out, &problem, t);
    }
    if t.points.len() != 5 {
        bail!(
            "{}: [[synthesis.target]] {} has {} poses; exact motion generation takes four (the \
             curves of dyads) or five (Burmester's problem: more have none in general)",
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
    bars.sort_by(ranking);
    let writing = || format!("writing the results into {}", out.display());
    let mut set = ResultSet::create(out, "exact").with_context(writing)?;
    let mut entries = Vec::new();
    for (k, f) in bars.iter().enumerate() {
        let name = format!("solution_{:03}.toml", k + 1);
        let what =
            "a four-bar through its five poses, driven by the crank A-B, its coupler carrying P";
        set.add(
            &name,
            &solution_toml(&f.mechanism, &f.inputs, k + 1, file, units, what)?.into(),
        )
        .with_context(writing)?;
        let m = &f.mechanism;
        let grashof = grashof(m);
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
            "transmission_deg": f.transmission.map(|(a, b)| [num(a.to_degrees()), num(b.to_degrees())]),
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
    commit_with_summary(set, &json, out)?;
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
        let class = grashof(&f.mechanism).unwrap_or_default();
        let defects = defects(f);
        say!(
            "  solution_{:03}: crank {:.4}{unit}, rocker {:.4}{unit}, {class}{}, {}",
            k + 1,
            found.dyads[f.crank].length,
            found.dyads[f.rocker].length,
            transmission_text(f),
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

/// Function generation through the angle target `t`'s three to five precision points
/// (Freudenstein): every four-bar on the file's ground pivots, driven by its crank.
fn function_generation(
    file: &Path,
    out: &Path,
    seed: u64,
    problem: &Problem,
    t: &centrode::synthesis::model::Target,
) -> Result<()> {
    use centrode::kinematics::Driver;
    use centrode::numeric::planar::point;
    use centrode::synthesis::model::InputModel;
    let mech = problem.mechanism()?;
    let units = problem.file.units.as_deref().unwrap_or("");
    let refuse =
        |why: &str| anyhow::anyhow!("{}: [[synthesis.target]] {}: {why}", file.display(), t.name);
    let Follows::Angle { a, b, .. } = t.follows else {
        unreachable!("an angle target")
    };
    let InputModel::Prescribed { base } = &t.inputs else {
        return Err(refuse(
            "exact function generation needs timing = \"prescribed\" (each point's crank input)",
        ));
    };
    let n = t.angles.len();
    if !(3..=5).contains(&n) {
        return Err(refuse(&format!(
            "has {n} precision points; exact function generation takes three, four or five (Freudenstein)"
        )));
    }
    // The crank: the driver's segment from its ground pivot; the rocker: the target's segment
    // from its fixed point.
    let (pa, pb) = match mech.driver {
        Driver::Segment { from, to, .. } if mech.points[from].fixed => (from, to),
        _ => {
            return Err(refuse(
                "the driver must be a crank turning about a ground pivot",
            ))
        }
    };
    let (pd, pc) = if mech.points[a].fixed { (a, b) } else { (b, a) };
    if !mech.points[pd].fixed || mech.points[pc].fixed || pd == pa || mech.bodies.len() != 4 {
        return Err(refuse(
            "exact function generation takes a four-bar whose angle target is its rocker (a ground pivot to a moving pin)",
        ));
    }
    let x0 = mech.initial_coordinates();
    let (ga, gd) = (point(&x0, pa), point(&x0, pd));
    let ground = gd - ga;
    let beta = ground.y.atan2(ground.x);
    let dir = |v: centrode::numeric::planar::Vec2| v.y.atan2(v.x) - beta;
    // The start angles at the first point, as the file's design stands (used by three and
    // four points).
    let start = (
        dir(point(&x0, pb) - ga) + base[0],
        dir(point(&x0, pc) - gd) + t.angles[0],
    );
    let points: Vec<PrecisionPoint> = (0..n)
        .map(|k| PrecisionPoint {
            input: base[k] - base[0],
            output: t.angles[k] - t.angles[0],
        })
        .collect();
    let found = function_generators(&points, ground.norm(), start, seed)
        .map_err(|e| refuse(&e.to_string()))?;
    let inputs: Vec<f64> = points.iter().map(|p| p.input).collect();
    let writing = || format!("writing the results into {}", out.display());
    let mut set = ResultSet::create(out, "exact").with_context(writing)?;
    let (na, nd) = (mech.points[pa].name.as_str(), mech.points[pd].name.as_str());
    let bars = freudenstein::four_bars(&found.generators, (na, ga), (nd, gd), &points);
    let mut entries = Vec::new();
    let mut lines = Vec::new();
    for (k, f) in bars.iter().enumerate() {
        let (g, m, meets) = (&f.generator, &f.mechanism, f.meets_points);
        let name = format!("solution_{:03}.toml", k + 1);
        let what = format!("a four-bar function generator through its {n} precision points");
        set.add(
            &name,
            &solution_toml(m, &inputs, k + 1, file, units, &what)?.into(),
        )
        .with_context(writing)?;
        let grashof = grashof(m);
        entries.push(serde_json::json!({
            "file": name,
            "crank": num(g.crank), "coupler": num(g.coupler), "rocker": num(g.rocker),
            "ground": num(ground.norm()),
            "crank_angle_deg": num(g.crank_angle.to_degrees()),
            "rocker_angle_deg": num(g.rocker_angle.to_degrees()),
            "grashof": grashof,
            "certified": g.certified,
            "on_one_branch": f.on_one_branch,
            "meets_points": meets,
            "defect_free": meets,
            "angle_error_deg": f.angle_error.to_degrees(),
        }));
        let unit = if units.is_empty() {
            String::new()
        } else {
            format!(" {units}")
        };
        lines.push(format!(
            "  {name}: crank {:.4}{unit}, coupler {:.4}{unit}, rocker {:.4}{unit}, {}, {}",
            g.crank,
            g.coupler,
            g.rocker,
            grashof.as_deref().unwrap_or(""),
            if meets {
                "meets the points on one branch"
            } else if f.on_one_branch {
                "defects: circuit"
            } else {
                "defects: branch"
            }
        ));
    }
    let json = serde_json::json!({
        "problem": file.display().to_string(),
        "kind": format!("function generation, {n} precision points (Freudenstein)"),
        "seed": seed,
        "paths": found.paths,
        "finite_solutions": found.finite,
        "real_solutions": found.real,
        "four_bars": found.generators.len(),
        "not_four_bars": found.not_four_bars,
        "repeats": found.repeats,
        "defect_free": entries.iter().filter(|e| e["defect_free"] == true).count(),
        "solutions": entries,
    });
    commit_with_summary(set, &json, out)?;
    let sp = problem.synthesis()?;
    say!("{}", super::title_or(sp.title(), file));
    say!(
        "  {n} precision points: {} paths tracked, {} finite solutions, {} real; {} four-bars ({} real solutions repeat one: a half turn of a start angle), {} not a four-bar",
        found.paths, found.finite, found.real, found.generators.len(), found.repeats, found.not_four_bars
    );
    for l in lines {
        say!("{l}");
    }
    say!(
        "  wrote {} (solution_NNN.toml and solutions.json)",
        out.display()
    );
    Ok(())
}

/// The order the four-bars are written in: defect-free first, then by size.
fn ranking(a: &FourBar, b: &FourBar) -> std::cmp::Ordering {
    b.defect_free().cmp(&a.defect_free()).then(
        a.mechanism
            .length_scale()
            .total_cmp(&b.mechanism.length_scale()),
    )
}

/// The defects of a four-bar through targets (order, branch, circuit), empty where none.
fn defects(f: &FourBar) -> Vec<&'static str> {
    [
        (!f.in_order, "order"),
        (!f.on_one_branch, "branch"),
        (f.on_one_branch && !f.meets_poses, "circuit"),
    ]
    .iter()
    .filter(|d| d.0)
    .map(|d| d.1)
    .collect()
}

/// ", transmission A to B deg" over the targets where it assembles (empty where it assembles
/// at none).
fn transmission_text(f: &FourBar) -> String {
    f.transmission.map_or(String::new(), |(a, b)| {
        format!(
            ", transmission {:.1} to {:.1} deg",
            a.to_degrees(),
            b.to_degrees()
        )
    })
}

/// The Grashof class of a four-bar's loop at its initial pose.
fn grashof(m: &centrode::Mechanism) -> Option<String> {
    let x0 = m.initial_coordinates();
    m.four_bar_loops()
        .first()
        .map(|l| m.grashof(l, &x0).name().to_string())
}

/// Path generation through the path target `t`'s nine points with free timing (Alt's
/// problem, Wampler, Morgan and Sommese): every four-bar whose coupler point passes them.
fn path_generation(
    file: &Path,
    out: &Path,
    seed: u64,
    problem: &Problem,
    t: &centrode::synthesis::model::Target,
) -> Result<()> {
    use centrode::synthesis::nine_point::{generic_start, nine_point_four_bars};
    let units = problem.file.units.as_deref().unwrap_or("");
    let refuse =
        |why: &str| anyhow::anyhow!("{}: [[synthesis.target]] {}: {why}", file.display(), t.name);
    if let InputModel::Prescribed { base } = &t.inputs {
        return timed_path_generation(file, out, seed, problem, t, base);
    }
    if t.points.len() != 9 {
        return Err(refuse(&format!(
            "has {} points; exact path generation takes nine (with free timing fewer leave a family of four-bars, more have none in general)",
            t.points.len()
        )));
    }
    let nine: [centrode::numeric::planar::Vec2; 9] = std::array::from_fn(|k| t.points[k]);
    let found = nine_point_four_bars(&nine, generic_start(), &Default::default())
        .map_err(|e| refuse(&e.to_string()))?;
    let mut bars: Vec<_> = found.four_bars.iter().collect();
    bars.sort_by(|a, b| ranking(&a.four_bar, &b.four_bar));
    let listed: Vec<(&FourBar, Option<usize>, bool)> = bars
        .iter()
        .map(|f| (&f.four_bar, Some(f.class), f.certified))
        .collect();
    let what = "a four-bar whose coupler point P passes the nine points, driven by the crank A-B";
    let (set, entries, lines) = write_four_bars(out, file, units, what, &listed)?;
    let classes_with_real = {
        let mut c: Vec<usize> = found.four_bars.iter().map(|f| f.class).collect();
        c.dedup();
        c.len()
    };
    let defect_free = bars.iter().filter(|f| f.four_bar.defect_free()).count();
    let json = serde_json::json!({
        "problem": file.display().to_string(),
        "kind": "path generation, nine points, free timing (Alt; Wampler, Morgan and Sommese)",
        "paths": found.paths,
        "finite_paths": found.finite_paths,
        "classes": found.classes,
        "after_symmetry": found.solutions,
        "certified": found.certified,
        "real_solutions": found.real,
        "real_classes": classes_with_real,
        "four_bars": bars.len(),
        "defect_free": defect_free,
        "solutions": entries,
    });
    commit_with_summary(set, &json, out)?;
    let sp = problem.synthesis()?;
    say!("{}", super::title_or(sp.title(), file));
    say!(
        "  nine points: {} paths tracked from the generic start, {} classes of cognates reached, {} solutions after the symmetry ({} certified by Smale's alpha test), {} real in {} classes",
        found.paths, found.classes, found.solutions, found.certified, found.real, classes_with_real
    );
    say!(
        "  four-bars (each linkage driven by either dyad): {}, {} free of order, branch and circuit defects",
        bars.len(),
        defect_free
    );
    print_four_bars(&lines, defect_free, out);
    Ok(())
}

/// Prints the defect-free four-bars' lines (first in the ranking), then how many more.
fn print_four_bars(lines: &[String], defect_free: usize, out: &Path) {
    for l in &lines[..defect_free] {
        say!("{l}");
    }
    if lines.len() > defect_free {
        say!(
            "  solution_{:03}.toml ... solution_{:03}.toml: the {} with defects (listed in solutions.json)",
            defect_free + 1,
            lines.len(),
            lines.len() - defect_free
        );
    }
    say!(
        "  wrote {} (solution_NNN.toml and solutions.json)",
        out.display()
    );
}

/// Writes each of `bars` (four-bar, its class of cognates if any, certified) as
/// solution_NNN.toml into a new result set in `out`; returns the set (to commit with its
/// solutions.json), the JSON entries and the printed lines.
fn write_four_bars(
    out: &Path,
    file: &Path,
    units: &str,
    what: &str,
    bars: &[(&FourBar, Option<usize>, bool)],
) -> Result<(ResultSet, Vec<serde_json::Value>, Vec<String>)> {
    let writing = || format!("writing the results into {}", out.display());
    let mut set = ResultSet::create(out, "exact").with_context(writing)?;
    let mut entries = Vec::new();
    let mut lines = Vec::new();
    let unit = if units.is_empty() {
        String::new()
    } else {
        format!(" {units}")
    };
    for (k, (f, class, certified)) in bars.iter().enumerate() {
        let name = format!("solution_{:03}.toml", k + 1);
        set.add(
            &name,
            &solution_toml(&f.mechanism, &f.inputs, k + 1, file, units, what)?.into(),
        )
        .with_context(writing)?;
        let x = f.mechanism.initial_coordinates();
        let pt = |i: usize| [num(x[2 * i]), num(x[2 * i + 1])];
        let link = |i: usize, j: usize| {
            num(((x[2 * i] - x[2 * j]).powi(2) + (x[2 * i + 1] - x[2 * j + 1]).powi(2)).sqrt())
        };
        let d = defects(f);
        let mut entry = serde_json::json!({
            "file": name,
            "A": pt(0), "D": pt(1), "B": pt(2), "C": pt(3),
            "crank": link(0, 2), "coupler": link(2, 3), "rocker": link(1, 3), "ground": link(0, 1),
            "inputs_deg": f.inputs.iter().map(|v| num(v.to_degrees())).collect::<Vec<_>>(),
            "grashof": grashof(&f.mechanism),
            "certified": certified,
            "in_order": f.in_order,
            "on_one_branch": f.on_one_branch,
            "meets_points": f.meets_poses,
            "defect_free": f.defect_free(),
            "point_error": f.point_error,
            "transmission_deg": f.transmission.map(|(a, b)| [num(a.to_degrees()), num(b.to_degrees())]),
            "size": num(f.mechanism.length_scale()),
        });
        if let Some(c) = class {
            entry["class"] = serde_json::json!(c + 1);
        }
        entries.push(entry);
        lines.push(format!(
            "  {name}: {}crank {:.4}{unit}, coupler {:.4}{unit}, rocker {:.4}{unit}, ground {:.4}{unit}, {}{}, {}",
            class.map_or(String::new(), |c| format!("class {}, ", c + 1)),
            link(0, 2),
            link(2, 3),
            link(1, 3),
            link(0, 1),
            grashof(&f.mechanism).unwrap_or_default(),
            transmission_text(f),
            if d.is_empty() {
                "meets the points in order".to_string()
            } else {
                format!("defects: {}", d.join(", "))
            }
        ));
    }
    Ok((set, entries, lines))
}

/// Path generation through the path target `t`'s five points at its prescribed crank
/// rotations: every four-bar whose coupler point passes them with that timing.
fn timed_path_generation(
    file: &Path,
    out: &Path,
    seed: u64,
    problem: &Problem,
    t: &centrode::synthesis::model::Target,
    base: &[f64],
) -> Result<()> {
    use centrode::synthesis::timed_path::{timed_path_four_bars, TimedPoint};
    let units = problem.file.units.as_deref().unwrap_or("");
    let refuse =
        |why: &str| anyhow::anyhow!("{}: [[synthesis.target]] {}: {why}", file.display(), t.name);
    if t.points.len() != 5 {
        return Err(refuse(&format!(
            "has {} points; exact path generation with prescribed timing takes five (fewer leave a family of four-bars, more have none in general)",
            t.points.len()
        )));
    }
    let five: [TimedPoint; 5] = std::array::from_fn(|k| TimedPoint {
        point: t.points[k],
        input: base[k] - base[0],
    });
    let found = timed_path_four_bars(&five, seed).map_err(|e| refuse(&e.to_string()))?;
    let mut bars: Vec<&FourBar> = found.four_bars.iter().collect();
    bars.sort_by(|a, b| ranking(a, b));
    let listed: Vec<(&FourBar, Option<usize>, bool)> = bars
        .iter()
        .map(|f| (*f, None, found.cranks[f.crank].certified))
        .collect();
    let what = "a four-bar whose coupler point P passes the five points at their crank rotations, driven by the crank A-B";
    let (set, entries, lines) = write_four_bars(out, file, units, what, &listed)?;
    let defect_free = bars.iter().filter(|f| f.defect_free()).count();
    let json = serde_json::json!({
        "problem": file.display().to_string(),
        "kind": "path generation, five points, prescribed timing",
        "seed": seed,
        "paths": found.paths,
        "finite_cranks": found.finite,
        "certified_cranks": found.certified,
        "real_cranks": found.cranks.len(),
        "four_bars": bars.len(),
        "defect_free": defect_free,
        "solutions": entries,
    });
    commit_with_summary(set, &json, out)?;
    let sp = problem.synthesis()?;
    say!("{}", super::title_or(sp.title(), file));
    say!(
        "  five timed points: {} paths tracked, {} finite cranks ({} certified by Smale's alpha test), {} real",
        found.paths, found.finite, found.certified, found.cranks.len()
    );
    say!(
        "  four-bars (each real crank with each other dyad through the coupler poses it fixes): {}, {} free of order, branch and circuit defects",
        bars.len(),
        defect_free
    );
    print_four_bars(&lines, defect_free, out);
    Ok(())
}

/// Motion generation through the pose target `t`'s four poses: the centre-point and
/// circle-point curves (every dyad through them), sampled, as curves.csv.
fn four_poses(
    file: &Path,
    out: &Path,
    problem: &Problem,
    t: &centrode::synthesis::model::Target,
) -> Result<()> {
    use centrode::synthesis::four_poses::four_pose_curves;
    use std::fmt::Write as _;
    let units = problem.file.units.as_deref().unwrap_or("");
    let four: [Pose; 4] = std::array::from_fn(|k| Pose {
        point: t.points[k],
        angle: t.angles[k],
    });
    let (lines, reach) = (400, 5.0);
    let curves = four_pose_curves(&four, lines, reach)
        .map_err(|e| anyhow::anyhow!("{}: [[synthesis.target]] {}: {e}", file.display(), t.name))?;
    let u = if units.is_empty() {
        String::new()
    } else {
        format!("_{units}")
    };
    let mut csv = format!("centre_x{u},centre_y{u},circle_x{u},circle_y{u},length{u}\n");
    for p in &curves.points {
        let _ = writeln!(
            csv,
            "{},{},{},{},{}",
            num(p.centre.x),
            num(p.centre.y),
            num(p.circle.x),
            num(p.circle.y),
            num(p.length)
        );
    }
    let writing = || format!("writing the results into {}", out.display());
    let mut set = ResultSet::create(out, "exact").with_context(writing)?;
    set.add("curves.csv", &csv.into()).with_context(writing)?;
    let title = super::title_or(problem.synthesis()?.title(), file);
    let svg = centrode::report::curves_plot::curves_plot(&title, units, &four, &curves)
        .map_err(|e| anyhow::anyhow!("curves.svg: {e}"))?;
    set.add("curves.svg", &svg.into()).with_context(writing)?;
    let (c, half) = curves.window;
    let json = serde_json::json!({
        "problem": file.display().to_string(),
        "kind": "motion generation, four poses (Burmester's centre-point and circle-point curves, sampled)",
        "samples": curves.points.len(),
        "lines_each_way": curves.lines,
        "window": { "centre": [num(c.x), num(c.y)], "half_width": num(half) },
        "largest_link_error": curves.points.iter().map(|p| p.error).fold(0.0, f64::max),
    });
    commit_with_summary(set, &json, out)?;
    let sp = problem.synthesis()?;
    let unit = if units.is_empty() {
        String::new()
    } else {
        format!(" {units}")
    };
    say!("{}", super::title_or(sp.title(), file));
    say!(
        "  four poses: every dyad through them lies on the centre-point curve (its ground pivot) and the circle-point curve (its moving pivot)"
    );
    say!(
        "  sampled along {} lines each way over {:.4}{unit} around ({:.4}, {:.4}): {} dyads",
        curves.lines,
        2.0 * half,
        c.x,
        c.y,
        curves.points.len()
    );
    say!(
        "  wrote {} (curves.csv: each dyad's centre and circle points and length; curves.svg; solutions.json)",
        out.display()
    );
    Ok(())
}
