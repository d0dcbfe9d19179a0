//! The results table of `docs/results.md`: the shipped synthesis problems and problems of the
//! same kinds built here (not in `problems/`), seeds 1 to 10, the default optimizer (`auto`)
//! and budget, on 2 threads. Each row gives the best known value, where it comes from, and how
//! many seeds reach it. The error is the RMS point error (in the problem's unit) or, for a
//! problem with angle targets only, the RMS angle error.
//!
//! Run with `cargo run --release --example results_table [NAME ...]` from the repository
//! (default: every case; names as in the table's first column).

use std::path::Path;
use std::time::Instant;

use centrode::analysis::{analyze, AnalysisRequest};
use centrode::kinematics::MechanismBuilder;
use centrode::optim::settings::AutoSettings;
use centrode::optim::{Budget, Method, StopReason};
use centrode::problem::Problem;
use centrode::synthesis::report::{report, stop_text};
use centrode::synthesis::{synthesize, SynthOptions};

/// Where a case's problem comes from.
enum Source {
    /// A shipped file, `problems/NAME.toml`.
    Shipped,
    /// Problem-file text built here, read as if it were `problems/NAME.toml` (so that data
    /// files resolve beside the shipped ones).
    Built(String),
}

/// One row of the table.
struct Case {
    name: &'static str,
    source: Source,
    /// The best known objective, and where it comes from.
    best_known: f64,
    origin: &'static str,
    /// A run reaches the best known value when its objective is at most
    /// best_known (1 + rel) + abs.
    rel: f64,
    abs: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let wanted: Vec<String> = std::env::args().skip(1).collect();
    let cases: Vec<Case> = cases()?
        .into_iter()
        .filter(|c| wanted.is_empty() || wanted.iter().any(|w| w == c.name))
        .collect();
    println!(
        "| problem | best known (source) | seeds reaching it | objective best / median / worst | RMS error best / median / worst | stops | wall time per run |"
    );
    println!("|---|---|---|---|---|---|---|");
    for case in &cases {
        let path = format!("problems/{}.toml", case.name);
        let problem = match &case.source {
            Source::Shipped => Problem::load(Path::new(&path))?,
            Source::Built(text) => Problem::parse(Path::new(&path), text)?,
        };
        let sp = problem.synthesis()?;
        let mut rows: Vec<(f64, f64, StopReason, f64)> = Vec::new();
        for seed in 1..=10u64 {
            let mut settings = problem.optimizer_settings()?;
            settings.seed = seed;
            let opts = SynthOptions {
                method: Method::Auto,
                settings,
                threads: 2,
                budget: Budget::evaluations(AutoSettings::DEFAULT_BUDGET),
            };
            let t = Instant::now();
            let result = synthesize(&sp, &opts, None)?;
            let seconds = t.elapsed().as_secs_f64();
            let rep = report(&path, &sp, &result, &opts);
            // An answer counts only if feasible.
            let objective = if rep.feasible {
                rep.objective
            } else {
                f64::INFINITY
            };
            // A function generator has angle errors only.
            let error = rep
                .rms_error
                .or(rep.rms_angle_error_deg)
                .unwrap_or(f64::NAN);
            rows.push((objective, error, rep.stop, seconds));
        }
        let sorted = |k: fn(&(f64, f64, StopReason, f64)) -> f64| {
            let mut v: Vec<f64> = rows.iter().map(k).collect();
            v.sort_by(f64::total_cmp);
            v
        };
        let (f, e, t) = (sorted(|r| r.0), sorted(|r| r.1), sorted(|r| r.3));
        let med = |v: &[f64]| 0.5 * (v[4] + v[5]);
        let reached = rows
            .iter()
            .filter(|r| r.0 <= case.best_known * (1.0 + case.rel) + case.abs)
            .count();
        let mut stops: Vec<&str> = rows.iter().map(|r| stop_text(r.2)).collect();
        stops.sort();
        stops.dedup();
        let angles_only = sp.targets().iter().all(|t| !t.follows.has_position());
        let units = if angles_only {
            " deg".to_string()
        } else if sp.length_unit().is_empty() {
            String::new()
        } else {
            format!(" {}", sp.length_unit())
        };
        println!(
            "| `{}` | {:.4e} ({}) | {reached} of 10 | {:.4e} / {:.4e} / {:.4e} | {:.4}{units} / {:.4}{units} / {:.4}{units} | {} | {:.1} to {:.1} s |",
            case.name,
            case.best_known,
            case.origin,
            f[0],
            med(&f),
            f[9],
            e[0],
            med(&e),
            e[9],
            stops.join("; "),
            t[0],
            t[9]
        );
    }
    Ok(())
}

/// Every case of the table: the shipped problems, then the built ones.
fn cases() -> Result<Vec<Case>, Box<dyn std::error::Error>> {
    let shipped = |name, best_known, origin, rel, abs| Case {
        name,
        source: Source::Shipped,
        best_known,
        origin,
        rel,
        abs,
    };
    let knee = std::fs::read_to_string("problems/knee_fourbar.toml")?;
    let constrained = knee.replace(
        "min_link_length = 10.0",
        "min_link_length = 10.0\npivot_region = { x = [-40, 40], y = [10, 60] }\n\
         transmission_angle_deg = [30, 150]",
    );
    if constrained == knee {
        return Err("problems/knee_fourbar.toml has no `min_link_length = 10.0` to extend".into());
    }
    Ok(vec![
        shipped(
            "path_case2",
            7.4158e-7,
            "this project; the literature's best is about 1.9e-6",
            1e-3,
            0.0,
        ),
        shipped(
            "path_case3",
            9.0289e-3,
            "this project; the literature's best is about 1.6e-2, a 9e-3 mechanism is known",
            1e-3,
            0.0,
        ),
        shipped("knee_fourbar", 3.2244e-1, "this project", 1e-3, 0.0),
        shipped(
            "knee_sixbar",
            3.3186e-6,
            "this project, best of its runs",
            1e-3,
            0.0,
        ),
        shipped(
            "motion_fourbar",
            0.0,
            "exact: poses of a known four-bar, rounded to 1e-10",
            0.0,
            1e-18,
        ),
        shipped("function_fourbar", 4.3258e-4, "this project", 1e-3, 0.0),
        Case {
            name: "knee_constrained",
            source: Source::Built(constrained),
            best_known: 5.13579e2,
            origin: "this project; SQP alone over 10 s finds the same",
            rel: 1e-4,
            abs: 0.0,
        },
        Case {
            name: "recovered_prescribed",
            source: Source::Built(recovery_problem("prescribed")?),
            best_known: 0.0,
            origin: "exact: a known four-bar's coupler points",
            rel: 0.0,
            abs: 1e-18,
        },
        Case {
            name: "recovered_free",
            source: Source::Built(recovery_problem("free")?),
            best_known: 0.0,
            origin: "exact: a known four-bar's coupler points, timing free",
            rel: 0.0,
            abs: 1e-18,
        },
        Case {
            name: "semicircle",
            source: Source::Built(path_problem(
                &(0..7)
                    .map(|k| {
                        let a = (30.0 * k as f64).to_radians();
                        [10.0 * a.cos(), 10.0 * a.sin(), 20.0 * k as f64]
                    })
                    .collect::<Vec<_>>(),
                "timing = \"prescribed\"\ninput_units = \"deg\"",
                "",
            )),
            best_known: 1.2337e-4,
            origin: "this project, best of its runs",
            rel: 1e-3,
            abs: 0.0,
        },
        Case {
            name: "straight_line",
            source: Source::Built(path_problem(
                &(0..6)
                    .map(|k| [20.0, 20.0 + 5.0 * k as f64, 0.0])
                    .collect::<Vec<_>>(),
                "timing = \"free\"",
                "grashof = \"crank-rocker\"\n",
            )),
            best_known: 0.0,
            origin: "exact: its runs reach 1e-27",
            rel: 0.0,
            abs: 1e-18,
        },
    ])
}

/// A free four-bar path problem (every point free in [-50, 50], the crank driven) through
/// `points` ([x, y, input]; the input is used by prescribed timing only), with the target's
/// timing lines and extra `[synthesis]` lines.
fn path_problem(points: &[[f64; 3]], timing: &str, extra: &str) -> String {
    let rows: Vec<String> = points
        .iter()
        .map(|p| {
            if timing.contains("prescribed") {
                format!("[{:?}, {:?}, {:?}]", p[0], p[1], p[2])
            } else {
                format!("[{:?}, {:?}]", p[0], p[1])
            }
        })
        .collect();
    format!(
        r#"title = "Four-bar path through {} points"
[points]
A  = {{ x = 0.0, y = 0.0, fixed = true }}
B  = {{ x = 10.0, y = 0.0, fixed = true }}
P1 = {{ x = 2.0, y = 0.0 }}
P2 = {{ x = 9.0, y = 8.0 }}
C  = {{ x = 3.0, y = 9.0 }}
[bodies]
ground = ["A", "B"]
crank = ["A", "P1"]
coupler = ["P1", "P2", "C"]
rocker = ["B", "P2"]
[driver]
body = "crank"
relative_to = "ground"
[synthesis]
free = ["A", "B", "P1", "P2", "C"]
bounds = [-50.0, 50.0]
{extra}
[[synthesis.target]]
kind = "path"
point = "C"
points = [{}]
{timing}
"#,
        points.len(),
        rows.join(", ")
    )
}

/// A known crank-rocker's coupler point at nine inputs 40 degrees apart, to be found again from
/// a start away from it, with `timing` "prescribed" or "free".
fn recovery_problem(timing: &str) -> Result<String, Box<dyn std::error::Error>> {
    let m = MechanismBuilder::new()
        .fixed("A", 0.0, 0.0)
        .fixed("D", 4.0, 0.0)
        .point("B", 0.0, 1.0)
        .point("C", 3.5, 3.0)
        .point("P", 2.0, 3.5)
        .body("ground", ["A", "D"])
        .body("crank", ["A", "B"])
        .body("coupler", ["B", "C", "P"])
        .body("rocker", ["D", "C"])
        .drive_relative("crank", "ground")
        .build()?;
    let a = analyze(&m, &AnalysisRequest::degrees(0.0, 320.0, 40.0));
    let p = m.point_index("P").ok_or("no point P")?;
    if a.summary().assembled != 9 {
        return Err("the known four-bar does not assemble at its nine inputs".into());
    }
    let points: Vec<String> = (0..9)
        .map(|k| {
            let x = a.sweep.pose(k);
            format!("[{:.15}, {:.15}, {}]", x[2 * p], x[2 * p + 1], 40 * k)
        })
        .collect();
    Ok(format!(
        r#"title = "A known four-bar's coupler points, timing {timing}"
[points]
A = {{ x = 0.1, y = -0.1, fixed = true }}
D = {{ x = 4.1, y = 0.15, fixed = true }}
B = {{ x = 0.05, y = 1.05 }}
C = {{ x = 3.4, y = 3.1 }}
P = {{ x = 2.1, y = 3.4 }}
[bodies]
ground = ["A", "D"]
crank = ["A", "B"]
coupler = ["B", "C", "P"]
rocker = ["D", "C"]
[driver]
body = "crank"
relative_to = "ground"
[synthesis]
free = ["A", "D", "B", "C", "P"]
bounds = [-2.0, 6.0]
[[synthesis.target]]
kind = "path"
point = "P"
timing = "{timing}"
max_input_step = 60.0
points = [{}]
"#,
        points.join(", ")
    ))
}
