//! The command line end to end: `check` and `analyze` on the shipped problems.

use std::process::Command;

use crate::common::{fourbar_with_b, problem_path};

fn centrode(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

#[test]
fn check_describes_the_sixbar() {
    let p = problem_path("paper_sixbar.toml");
    let (ok, out, err) = centrode(&["check", p.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(
        out.contains("bodies (6)")
            && out.contains("joints (7)")
            && out.contains("degrees of freedom: 1"),
        "{out}"
    );
}

#[test]
fn analyze_writes_the_documented_csv_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let p = problem_path("paper_sixbar.toml");
    let out = dir.path().join("o");
    let (ok, stdout, err) = centrode(&[
        "analyze",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--velocities",
    ]);
    assert!(ok, "{err}");
    assert!(stdout.contains("inputs assembled: 361 of 361"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("analysis.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "phi_deg,P1_x,P1_y,P2_x,P2_y,P3_x,P3_y,P4_x,P4_y,P5_x,P5_y,\
P1_vx,P1_vy,P2_vx,P2_vy,P3_vx,P3_vy,P4_vx,P4_vy,P5_vx,P5_vy,\
icr_link3_link1_x,icr_link3_link1_y,icr_link6_link4_x,icr_link6_link4_y,icr_link6_link1_x,icr_link6_link1_y,residual,assembled,other_mode"
    );
    assert_eq!(csv.lines().count(), 362);
    // At phi = 0 (no rotation of the input) the linkage is in the file's own pose: every
    // point where the file puts it, a reference independent of the solver.
    let row0: Vec<&str> = csv.lines().nth(181).unwrap().split(',').collect();
    assert_eq!(row0[0], "0.0");
    let problem = centrode::problem::Problem::load(&p).unwrap();
    let names: Vec<&str> = header.split(',').collect();
    let mut compared = 0;
    for (name, spec) in &problem.file.points {
        for (axis, value) in [("x", spec.x), ("y", spec.y)] {
            let Some(col) = names.iter().position(|c| *c == format!("{name}_{axis}")) else {
                continue;
            };
            let got: f64 = row0[col].parse().unwrap();
            assert!(
                (got - value).abs() <= 1e-9,
                "{name}_{axis}: {got} against the file's {value}"
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 10, "the five moving points");
    assert_eq!(row0[row0.len() - 2..], ["true", "false"]);
    let svg = std::fs::read_to_string(out.join("analysis.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("centre of link6 relative to link1"));
}

#[test]
fn analyze_reports_limits_of_a_limited_fourbar() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("limits.toml");
    std::fs::write(
        &file,
        fourbar_with_b(10.0, "{ from = -180.0, to = 180.0, step = 1.0 }"),
    )
    .unwrap();
    let out = dir.path().join("o");
    let (ok, stdout, err) = centrode(&[
        "analyze",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        stdout.contains("assembled input range: -111 to 111 deg"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("analysis.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (residual_at, assembled_at) = (col("residual"), col("assembled"));
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let residual: f64 = f[residual_at].parse().unwrap();
        assert!(residual.is_finite());
        if f[assembled_at] == "false" {
            assert!(residual > 0.0, "{line}");
            assert_eq!(f[5], "", "no centre where not assembled: {line}");
        }
    }
}

#[test]
fn bench_prints_every_case_its_speed_ups_and_the_machine_ceiling() {
    let (ok, out, err) = centrode(&["bench", "--seconds", "0.001", "--threads", "2"]);
    assert!(ok, "{err}");
    for case in [
        "position solve (Newton), paper four-bar",
        "sweep of 360 inputs, paper four-bar, 1 centre",
        "sweep of 360 inputs, paper six-bar, 3 centres",
        "analysis of 360 inputs (Analyzer), paper four-bar, 1 centre",
        "analysis of 360 inputs (Analyzer), paper six-bar, 3 centres",
        "objective and gradient, knee_fourbar",
        "batch of 1024 candidates, knee_sixbar, 2 thread(s)",
        "batch of 1024 candidates, knee_fourbar, 2 thread(s), first after idling",
        "speed-up of 2 threads over 1",
        "on the first batch after the threads sat idle: knee_fourbar",
        "the machine's own ceiling for 2 threads",
    ] {
        assert!(out.contains(case), "{case} missing in:\n{out}");
    }
    assert!(!out.contains("NaN") && !out.contains("inf"), "{out}");
    if std::path::Path::new("/proc/stat").exists() {
        assert!(out.contains("(steal time): "), "{out}");
    }
    let (ok, _, err) = centrode(&["bench", "--problems", "/nonexistent", "--seconds", "0.001"]);
    assert!(
        !ok && err.contains("/nonexistent/paper_fourbar.toml is missing")
            && err.contains("--problems"),
        "{err}"
    );
    let (ok, _, err) = centrode(&["bench", "--threads", "0"]);
    assert!(!ok && err.contains("--threads must be at least 1"), "{err}");
}

#[test]
fn synth_reports_the_design_as_a_mechanism_and_how_sure_it_is_a_regression_guard_of_the_knee_answer(
) {
    // A regression guard: the RMS, limits and constraint lines are this program's own answer
    // on knee_fourbar (docs/results.md: the same minimum from every seed), pinned so that a
    // change of the answer is seen; they are not an independent reference.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let file = crate::common::problem_path("knee_fourbar.toml");
    let (ok, text, err) = centrode(&[
        "synth",
        file.to_str().unwrap(),
        "--quiet",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    for line in [
        "optimizer auto (seed 1)",
        "stopped: ",
        "converged local runs reached the best minimum",
        "(Boender and Rinnooy Kan)",
        "point error: RMS 0.113567 mm",
        "link thigh A-B: 10.000000 mm",
        "four-bar loop thigh, link_a, shank, link_b: non-grashof",
        "moves on the branch of its initial pose for the input phi from -141.95 to 217.13 deg",
        "linkage defects: none",
        "transmission angle over the target inputs",
        "all 29 constraints hold; on their bound: min_link_length A-B",
    ] {
        assert!(text.contains(line), "{line:?} missing in:\n{text}");
    }
    let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
    assert!(best.contains("# all 29 constraints hold"), "{best}");
    let p = centrode::problem::Problem::load(&out.join("best.toml")).unwrap();
    let original = centrode::problem::Problem::load(&file).unwrap();
    assert_eq!(
        p.file.analysis.phi_deg, original.file.analysis.phi_deg,
        "best.toml keeps the file's [analysis]"
    );
    let rep: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(rep["feasible"], true);
    assert!(rep["basins"][0]["count"].as_u64().unwrap() >= 3);
    assert_eq!(rep["mechanism"]["units"], "mm");
    assert_eq!(rep["mechanism"]["branch"]["full_turn"], false);
    assert_eq!(rep["defects"], serde_json::json!([]));
}

#[test]
fn synth_says_when_the_reported_design_is_none_of_the_minima_it_lists() {
    // A tight transmission window on the slider-crank: the penalized runs end outside it, so
    // their minima lie below any design that holds it; the report says which design it gives.
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(crate::common::problem_path("slider_crank.toml")).unwrap();
    let text = base.replace(
        "min_link_length = 5.0",
        "min_link_length = 5.0\ntransmission_angle_deg = [80.0, 100.0]",
    );
    assert_ne!(text, base);
    let file = dir.path().join("tight.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("o");
    let (ok, text, err) = centrode(&[
        "synth",
        file.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    let objective = result["objective"].as_f64().unwrap();
    let best_minimum = result["basins"][0]["objective"].as_f64().unwrap();
    assert!(
        best_minimum < objective * (1.0 - 1e-6),
        "{best_minimum} {objective}"
    );
    assert!(
        text.contains(&format!(
            "the design reported (objective {objective:.6e}) is the best that holds them"
        )),
        "{text}"
    );
    // Where the best minimum holds the constraints, no such line.
    let (ok, text, _) = centrode(&[
        "synth",
        crate::common::problem_path("slider_crank.toml")
            .to_str()
            .unwrap(),
        "--quiet",
        "--out",
        dir.path().join("p").to_str().unwrap(),
    ]);
    assert!(
        ok && !text.contains("the minima above break constraints"),
        "{text}"
    );
}

#[test]
fn the_readme_walkthrough_is_what_the_program_does() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let file = std::fs::read_to_string(root.join("problems/crank_rocker.toml")).unwrap();
    // The problem shown is the shipped file, comments of its header aside.
    let body = &file[file.find("title = ").unwrap()..];
    assert!(
        readme.contains(body.trim_end()),
        "README's crank-rocker differs from the file"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (ok, text, err) = centrode(&[
        "analyze",
        root.join("problems/crank_rocker.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    for line in text.lines().filter(|l| !l.contains("wrote")) {
        assert!(
            readme.contains(line),
            "README lacks the output line {line:?}"
        );
    }
    let csv = std::fs::read_to_string(out.join("analysis.csv")).unwrap();
    for row in csv
        .lines()
        .filter(|l| l.starts_with("phi_deg") || l.starts_with("0.0,") || l.starts_with("90.0,"))
    {
        assert!(readme.contains(row), "README lacks the CSV row {row:?}");
    }
}

#[test]
fn the_html_viewer_is_one_self_contained_page_with_the_sweep() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let problem = root.join("problems/paper_sixbar.toml");
    let (ok, text, err) = centrode(&[
        "analyze",
        problem.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--html",
    ]);
    assert!(ok, "{err}");
    assert!(text.contains("analysis.html"), "{text}");
    let page = std::fs::read_to_string(out.join("analysis.html")).unwrap();
    assert!(page.len() < 1_000_000, "{} bytes", page.len());
    // Nothing to fetch: no external scripts, styles, fonts or images (the SVG namespace is a
    // name, not an address that is loaded).
    let outside = page
        .replace("http://www.w3.org/2000/svg", "")
        .matches("http")
        .count();
    assert_eq!(outside, 0, "the page refers to the network");
    for tag in ["<script src", "<link", "@import", "url("] {
        assert!(!page.contains(tag), "{tag}");
    }
    // The embedded sweep: every input of the CSV, in order, with the same poses.
    let start = page.find("type=\"application/json\">").unwrap() + 24;
    let end = start + page[start..].find("</script>").unwrap();
    let view: serde_json::Value =
        serde_json::from_str(&page[start..end].replace("<\\/", "</")).unwrap();
    let csv = std::fs::read_to_string(out.join("analysis.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(view["phi_deg"].as_array().unwrap().len(), rows.len());
    assert_eq!(view["centres"].as_array().unwrap().len(), 3);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let names: Vec<&str> = view["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    let mut compared = 0;
    for (k, row) in rows.iter().enumerate() {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(
            view["phi_deg"][k].as_f64().unwrap(),
            cells[0].parse::<f64>().unwrap()
        );
        for (c, column) in header.iter().enumerate() {
            let Some((point, axis)) = column.rsplit_once('_') else {
                continue;
            };
            let Some(i) = names.iter().position(|n| *n == point) else {
                continue;
            };
            let slot = 2 * i + usize::from(axis == "y");
            if axis != "x" && axis != "y" {
                continue;
            }
            let drawn = view["x"][k][slot].as_f64().unwrap();
            let written: f64 = cells[c].parse().unwrap();
            assert!(
                (drawn - written).abs() <= 1e-9 * (1.0 + written.abs()),
                "row {k} {column}: {drawn} against {written}"
            );
            compared += 1;
        }
    }
    assert_eq!(
        compared,
        rows.len() * 10,
        "the five moving points of every row"
    );
    // `view` writes the same kind of page next to a problem file.
    let copy = dir.path().join("six.toml");
    std::fs::copy(&problem, &copy).unwrap();
    let (ok, _, err) = centrode(&["view", copy.to_str().unwrap()]);
    assert!(ok, "{err}");
    let viewed = std::fs::read_to_string(dir.path().join("six.html")).unwrap();
    assert!(viewed.contains("centrodeViewer"));
}

#[test]
fn plots_have_axis_titles_a_legend_and_a_png() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (ok, text, err) = centrode(&[
        "analyze",
        root.join("problems/crank_rocker.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--png",
    ]);
    assert!(ok, "{err}");
    assert!(text.contains("analysis.png"), "{text}");
    let svg = std::fs::read_to_string(out.join("analysis.svg")).unwrap();
    for s in [
        "x (mm)",
        "y (mm)",
        "coupler curve of P",
        "paths of the joints",
        "fixed pivot (ground)",
        "centre of coupler relative to ground",
        "assembled at 73 of 73 inputs",
    ] {
        assert!(svg.contains(s), "the analysis plot lacks {s:?}");
    }
    // A PNG of twice the SVG's size (1250 x 900).
    let png = std::fs::read(out.join("analysis.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    assert_eq!((be(&png[16..20]), be(&png[20..24])), (2500, 1800));
    // A double rocker beyond its range: the branch ends are marked.
    let watt = std::fs::read_to_string(root.join("problems/watt.toml"))
        .unwrap()
        .replace(
            "phi_deg = { from = -29.0, to = 57.0, step = 1.0 }",
            "phi_deg = { from = -60.0, to = 80.0, step = 1.0 }",
        );
    let file = dir.path().join("watt.toml");
    std::fs::write(&file, watt).unwrap();
    let (ok, _, err) = centrode(&[
        "analyze",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(out.join("analysis.svg")).unwrap();
    assert!(svg.contains("end of the assembled branch"));
    assert!(svg.contains("assembled at 87 of 141 inputs"));
}

#[test]
fn an_error_does_not_echo_unbounded_input() {
    let dir = tempfile::tempdir().unwrap();
    let long = "Q".repeat(100_000);
    let text = crate::common::fourbar_with_b(4.0, "{ from = 0.0, to = 10.0, step = 1.0 }").replace(
        "segment = [\"P1\", \"P2\"]",
        &format!("segment = [\"P1\", \"{long}\"]"),
    );
    let path = dir.path().join("long.toml");
    std::fs::write(&path, text).unwrap();
    let (ok, _, err) = centrode(&["check", path.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("[driver].segment"), "{err}");
    assert!(err.contains("more characters)"), "{err}");
    assert!(err.len() < 2_000, "{} bytes", err.len());
}

#[test]
fn analyze_and_synth_write_the_linkage_as_dxf_that_reads_back() {
    use dxf::entities::EntityType;
    let dir = tempfile::tempdir().unwrap();
    let (ok, out, err) = centrode(&[
        "analyze",
        "problems/crank_rocker.toml",
        "--dxf",
        "--out",
        dir.path().join("a").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("linkage.dxf"), "{out}");
    let d = dxf::Drawing::load_file(dir.path().join("a/linkage.dxf")).unwrap();
    assert_eq!(
        d.header.default_drawing_units,
        dxf::enums::Units::Millimeters
    );
    let layers: Vec<String> = d.layers().map(|l| l.name.clone()).collect();
    for l in ["ground", "crank", "coupler", "rocker", "joints", "labels"] {
        assert!(layers.iter().any(|n| n == l), "layer {l} in {layers:?}");
    }
    // The links as centre lines on their bodies' layers, with the file's lengths.
    let mut links: Vec<(String, f64)> = d
        .entities()
        .filter_map(|e| match &e.specific {
            EntityType::Line(l) if e.common.layer != "ground" => Some((
                e.common.layer.clone(),
                ((l.p2.x - l.p1.x).powi(2) + (l.p2.y - l.p1.y).powi(2)).sqrt(),
            )),
            _ => None,
        })
        .collect();
    links.sort_by(|a, b| a.0.cmp(&b.0));
    let want = [
        ("coupler", 1625f64.sqrt()),
        ("crank", 10.0),
        ("rocker", 925f64.sqrt()),
    ];
    assert_eq!(links.len(), 3, "{links:?}");
    for ((layer, len), (wl, wlen)) in links.iter().zip(want) {
        assert_eq!(layer, wl);
        assert!((len - wlen).abs() < 1e-12, "{layer}: {len} against {wlen}");
    }
    // Circles at the pivots A (0, 0) and D (40, 0) on the ground's layer and at the moving
    // joints B and C; the names as text.
    let circles: Vec<(String, f64, f64)> = d
        .entities()
        .filter_map(|e| match &e.specific {
            EntityType::Circle(c) => Some((e.common.layer.clone(), c.center.x, c.center.y)),
            _ => None,
        })
        .collect();
    for (layer, x, y) in [
        ("ground", 0.0, 0.0),
        ("ground", 40.0, 0.0),
        ("joints", 0.0, 10.0),
        ("joints", 35.0, 30.0),
    ] {
        assert!(
            circles.iter().any(|c| c.0 == layer && c.1 == x && c.2 == y),
            "a circle on {layer} at ({x}, {y}) in {circles:?}"
        );
    }
    let names: Vec<String> = d
        .entities()
        .filter_map(|e| match &e.specific {
            EntityType::Text(t) => Some(t.value.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(names, ["A", "D", "B", "C", "P"]);
    // synth --dxf: the best design, as its best.toml gives it.
    let (ok, _, err) = centrode(&[
        "synth",
        "problems/knee_fourbar.toml",
        "--quiet",
        "--dxf",
        "--budget",
        "3000",
        "--out",
        dir.path().join("s").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let best = centrode::problem::Problem::load(&dir.path().join("s/best.toml")).unwrap();
    let m = best.mechanism().unwrap();
    let d = dxf::Drawing::load_file(dir.path().join("s/best.dxf")).unwrap();
    let a = m.points[m.point_index("A").unwrap()].initial;
    // (DXF keeps about 12 significant digits.)
    assert!(d.entities().any(|e| matches!(&e.specific,
        EntityType::Circle(c) if e.common.layer == "thigh"
            && (c.center.x - a.x).abs() < 1e-9 && (c.center.y - a.y).abs() < 1e-9)));
}

#[test]
fn plot_input_draws_rotations_transmissions_and_velocity_ratios_against_the_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let (ok, printed, err) = centrode(&[
        "analyze",
        "problems/crank_rocker.toml",
        "--plot-input",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(printed.contains("input.svg"), "{printed}");
    let svg = std::fs::read_to_string(out.join("input.svg")).unwrap();
    for text in [
        "rotation of each body from its initial pose",
        "transmission angle (shaded: 30 to 150 deg)",
        "angular velocity (rad/rad)",
        "input phi (deg)",
        "crank",
        "coupler",
        "rocker",
        "at C",
    ] {
        assert!(svg.contains(text), "input.svg lacks {text:?}");
    }
    assert!(
        !svg.contains("least-squares line"),
        "no straight-line window, no panel"
    );
    // With a straight-line window, a fourth panel: the deviation, its largest value said as
    // the analysis prints it.
    let (ok, printed, err) = centrode(&[
        "analyze",
        "problems/hoeken.toml",
        "--plot-input",
        "--out",
        dir.path().join("h").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        printed.contains("within 0.09931 mm of its least-squares line"),
        "{printed}"
    );
    let svg = std::fs::read_to_string(dir.path().join("h/input.svg")).unwrap();
    assert!(
        svg.contains(
            "deviation of C from its least-squares line, 0 to 180 deg (largest 0.09931 mm)"
        ) && svg.contains("deviation (mm)"),
        "the deviation panel"
    );
    // A length driver's axis is in the file's unit, its rates per unit of it.
    let (ok, _, err) = centrode(&[
        "analyze",
        "problems/knee_actuator.toml",
        "--plot-input",
        "--out",
        dir.path().join("k").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(dir.path().join("k/input.svg")).unwrap();
    assert!(svg.contains("input s (mm)") && svg.contains("angular velocity (rad/mm)"));
    // (Tick labels are written on a line of their own between the text tags.)
    assert!(svg.contains(">\n0\n</text>"), "a zero tick is written 0");
    assert!(
        !svg.contains(">\n-0\n</text>") && !svg.contains(">\n-0.0\n</text>"),
        "no negative zero ticks"
    );
}

#[test]
fn view_sets_the_plot_s_window_and_clips_what_lies_outside() {
    let dir = tempfile::tempdir().unwrap();
    let svg_of = |args: &[&str], name: &str| {
        let out = dir.path().join(name);
        let mut all = vec![
            "analyze",
            "problems/crank_rocker.toml",
            "--out",
            out.to_str().unwrap(),
        ];
        all.extend_from_slice(args);
        let (ok, _, err) = centrode(&all);
        assert!(ok, "{err}");
        std::fs::read_to_string(out.join("analysis.svg")).unwrap()
    };
    // The crank's pivot A (0, 0) and pin B (0, 10) lie in the window, the rocker's D (40, 0)
    // and C (35, 30) and the coupler point P (20, 35) outside: their labels are left out.
    let label = |svg: &str, name: &str| svg.contains(&format!(">\n{name}\n</text>"));
    let full = svg_of(&[], "full");
    assert!(["A", "B", "C", "D", "P"].iter().all(|n| label(&full, n)));
    let part = svg_of(&["--view=-12,12,-12,14"], "part");
    assert!(label(&part, "A") && label(&part, "B"));
    assert!(!label(&part, "C") && !label(&part, "D") && !label(&part, "P"));
    for (bad, says) in [
        ("0,1,2", "four numbers"),
        ("1,0,0,1", "x0 < x1"),
        ("0,1,0,nan", "finite"),
    ] {
        let (ok, _, err) = centrode(&[
            "analyze",
            "problems/crank_rocker.toml",
            &format!("--view={bad}"),
            "--out",
            dir.path().join("bad").to_str().unwrap(),
        ]);
        assert!(!ok && err.contains(says), "{bad}: {err}");
    }
}

#[test]
fn analyze_says_why_a_branch_ends_and_where_the_other_circuit_assembles() {
    // A Grashof four-bar (ground 4, crank 3, coupler sqrt(17), rocker 2) driven by its
    // longer side link A-B, which only rocks: its branch ends where the coupler and the
    // rocker come into line (C on the line B-D), at -58 and 31 degrees to the inputs' step;
    // the other circuit (the rocker's other assembly mode) assembles near -180 and 180.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("rocking.toml");
    std::fs::write(
        &file,
        "[points]\nA = { x = 0.0, y = 0.0, fixed = true }\nD = { x = 4.0, y = 0.0, fixed = true }\n\
         B = { x = 0.0, y = 3.0 }\nC = { x = 4.0, y = 2.0 }\n[bodies]\nground = [\"A\", \"D\"]\n\
         crank = [\"A\", \"B\"]\ncoupler = [\"B\", \"C\"]\nrocker = [\"D\", \"C\"]\n[driver]\n\
         body = \"crank\"\nrelative_to = \"ground\"\n",
    )
    .unwrap();
    let (ok, stdout, err) = centrode(&[
        "analyze",
        file.to_str().unwrap(),
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        stdout.contains("assembled input range: -58 to 31 deg"),
        "{stdout}"
    );
    for end in ["-58", "31"] {
        assert!(
            stdout.contains(&format!(
                "the branch ends after {end} deg: the dyad B-C-D comes into line there"
            )),
            "{stdout}"
        );
    }
    assert!(
        stdout.contains("assembles in another assembly mode (a dyad flipped; not followed; written assembled = false, other_mode = true) at 90 input(s): -180 deg,"),
        "{stdout}"
    );
    // The CSV's other_mode column against the triangle inequality: with B on the crank
    // circle, the dyad B-C-D closes (in one mode or the other) where
    // |c - r| <= |B - D| <= c + r; off the branch it is the other mode. Within 0.05 (1.2 %
    // of the coupler) of a fold the closest configuration, which Levenberg-Marquardt follows
    // with a bounded number of iterations, may not yet have converged: those rows are not
    // compared.
    let csv = std::fs::read_to_string(dir.path().join("o").join("analysis.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (phi, assembled, other) = (col("phi_deg"), col("assembled"), col("other_mode"));
    let (c, r) = (17f64.sqrt(), 2.0);
    let (mut compared, mut flipped) = (0, 0);
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let t = (90.0 + f[phi].parse::<f64>().unwrap()).to_radians();
        let bd = ((3.0 * t.cos() - 4.0).powi(2) + (3.0 * t.sin()).powi(2)).sqrt();
        let closes = bd >= (c - r) + 1e-9 && bd <= c + r - 1e-9;
        let near_fold = (bd - (c + r)).abs() < 0.05 || (bd - (c - r)).abs() < 0.05;
        if near_fold {
            continue;
        }
        let expected = closes && f[assembled] == "false";
        assert_eq!(f[other] == "true", expected, "{line}");
        assert!(f[other] == "false" || f[other] == "true");
        compared += 1;
        flipped += usize::from(expected);
    }
    assert!(
        compared >= 340 && flipped >= 85,
        "{compared} rows, {flipped} flipped"
    );
    assert!(stdout.contains("four-bar loop ground, crank, coupler, rocker: crank-rocker"));
}

#[test]
fn a_motion_generation_plot_draws_the_target_and_achieved_orientations() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, _, err) = centrode(&[
        "synth",
        "problems/motion_fourbar.toml",
        "--quiet",
        "--budget",
        "3000",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(dir.path().join("synthesis.svg")).unwrap();
    assert!(
        svg.contains("target orientation: pose of P and B-C"),
        "legend"
    );
    assert!(
        svg.contains("achieved orientation: pose of P and B-C"),
        "legend"
    );
}

#[test]
fn an_analysis_draws_the_problem_s_synthesis_targets() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, _, err) = centrode(&[
        "analyze",
        "problems/knee_sixbar.toml",
        "--html",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(dir.path().join("analysis.svg")).unwrap();
    // (The legend wraps the long name.)
    assert!(svg.contains("synthesis target: centre of link6"));
    let page = std::fs::read_to_string(dir.path().join("analysis.html")).unwrap();
    // The view's targets: the file's 25 points, none achieved (no design is evaluated).
    let json = page
        .split("application/json\">")
        .nth(1)
        .unwrap()
        .split("</script>")
        .next()
        .unwrap();
    let v: serde_json::Value = serde_json::from_str(&json.replace("<\\/", "</")).unwrap();
    let t = &v["targets"][0];
    assert_eq!(t["points"].as_array().unwrap().len(), 25);
    assert!(t["achieved"]
        .as_array()
        .unwrap()
        .iter()
        .all(|a| a.is_null()));
}

#[test]
fn curves_are_written_to_a_hundredth_of_a_pixel() {
    // Hoeken's straight line deviates by 0.1 mm each way, under half a pixel at this plot's scale:
    // whole-pixel coordinates would stair-step it. Its coupler curve is written exact.
    let dir = tempfile::tempdir().unwrap();
    let (ok, _, err) = centrode(&[
        "analyze",
        "problems/hoeken.toml",
        "--plot-input",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    for name in ["analysis.svg", "input.svg"] {
        exact_polylines(
            &std::fs::read_to_string(dir.path().join(name)).unwrap(),
            name,
        );
    }
}

/// Every mark of `svg` replaced by its polylines, and over 100 of their points off the pixel
/// grid.
fn exact_polylines(svg: &str, name: &str) {
    assert!(
        !svg.contains("centrode-exact"),
        "{name}: every mark replaced"
    );
    let exact: Vec<&str> = svg
        .lines()
        .filter(|l| l.starts_with("<polyline") && l.contains("stroke-linejoin=\"round\""))
        .collect();
    assert!(!exact.is_empty());
    let fractional = exact
        .iter()
        .flat_map(|l| {
            l.split("points=\"")
                .nth(1)
                .unwrap()
                .trim_end_matches("\"/>")
                .split(' ')
        })
        .filter(|p| p.split(',').any(|v| !v.ends_with(".00")))
        .count();
    assert!(
        fractional > 100,
        "{name}: {fractional} points off the pixel grid"
    );
}

#[test]
fn the_targets_inset_states_its_magnification() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, _, err) = centrode(&[
        "synth",
        "problems/knee_slot.toml",
        "--quiet",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(dir.path().join("synthesis.svg")).unwrap();
    let caption = svg
        .split("targets, close up: ")
        .nth(1)
        .expect("an inset where the targets lie close together in a larger view");
    let times: f64 = caption.split(' ').next().unwrap().parse().unwrap();
    assert!(times >= 1.5, "{caption}");
    assert!(caption.starts_with(&format!("{times} times the main plot")));
}

#[test]
fn synth_plot_input_draws_each_target_point_s_error_against_the_input() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, printed, err) = centrode(&[
        "synth",
        "problems/knee_fourbar.toml",
        "--quiet",
        "--plot-input",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(printed.contains("errors.svg"), "{printed}");
    let svg = std::fs::read_to_string(dir.path().join("errors.svg")).unwrap();
    for text in [
        "error at each target point",
        "point error (mm)",
        "input phi (deg)",
        "centre of shank relative to thigh",
    ] {
        assert!(svg.contains(text), "errors.svg lacks {text:?}");
    }
    // One marker per target point (25), a circle each.
    assert_eq!(svg.matches("<circle").count(), 25);
}

#[test]
fn exact_writes_every_four_bar_through_five_poses_and_each_file_reproduces_them() {
    use centrode::numeric::planar::point;
    let dir = tempfile::tempdir().unwrap();
    let (ok, printed, err) = centrode(&[
        "exact",
        "problems/motion_five_poses.toml",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        printed.contains(
            "6 paths tracked, 4 finite dyads (4 certified by Smale's alpha test), 4 real"
        ),
        "{printed}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("solutions.json")).unwrap())
            .unwrap();
    let sols = json["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 12);
    // The poses as the problem gives them.
    let sp =
        centrode::problem::Problem::load(std::path::Path::new("problems/motion_five_poses.toml"))
            .unwrap()
            .synthesis()
            .unwrap();
    let t = &sp.targets()[0];
    let (mut checked, mut known) = (0, false);
    for s in sols.iter().filter(|s| s["defect_free"] == true) {
        let file = dir.path().join(s["file"].as_str().unwrap());
        let p = centrode::problem::Problem::load(&file).unwrap();
        let m = p.mechanism().unwrap();
        let request = p.analysis_request(&m).unwrap();
        assert_eq!(request.phi.len(), 5);
        let a = centrode::analysis::analyze(&m, &request);
        let idx = |n: &str| m.point_index(n).unwrap();
        let x0 = m.initial_coordinates();
        let dir_of = |x: &[f64]| {
            let v = point(x, idx("C")) - point(x, idx("B"));
            v.y.atan2(v.x)
        };
        for k in 0..5 {
            // analyze sorts nothing: row k is the k-th listed input.
            assert!(a.sweep.assembled[k], "{}: pose {k}", file.display());
            let x = a.sweep.pose(k);
            let e = (point(x, idx("P")) - t.points[k]).norm();
            assert!(
                e <= 1e-8 * m.length_scale(),
                "{}: pose {k} off by {e}",
                file.display()
            );
            let turned = dir_of(x) - dir_of(&x0) - (t.angles[k] - t.angles[0]);
            assert!(
                turned.sin().abs() <= 1e-8,
                "{}: pose {k} turned wrong",
                file.display()
            );
        }
        let a_pt = point(&x0, idx("A"));
        known |= a_pt.norm() < 1e-8
            && (point(&x0, idx("D")) - centrode::numeric::planar::Vec2::new(40.0, 0.0)).norm()
                < 1e-8;
        checked += 1;
    }
    assert!(
        checked >= 1 && known,
        "{checked} defect-free, the known four-bar among them: {known}"
    );
    // Problems exact cannot take, said as such.
    let (ok, _, err) = centrode(&[
        "exact",
        "problems/motion_fourbar.toml",
        "--out",
        dir.path().join("six").to_str().unwrap(),
    ]);
    assert!(
        !ok && err.contains(
            "has 6 poses; exact motion generation takes four (the curves of dyads) or five"
        ),
        "{err}"
    );
    let (ok, _, err) = centrode(&[
        "exact",
        "problems/knee_fourbar.toml",
        "--out",
        dir.path().join("k").to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("no pose or angle target"), "{err}");
}

#[test]
fn exact_function_generation_writes_four_bars_whose_rocker_turns_as_the_points_ask() {
    use centrode::numeric::planar::point;
    let dir = tempfile::tempdir().unwrap();
    let (ok, printed, err) = centrode(&[
        "exact",
        "problems/function_five_points.toml",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        printed.contains("5 precision points: 128 paths tracked"),
        "{printed}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("solutions.json")).unwrap())
            .unwrap();
    let sols = json["solutions"].as_array().unwrap();
    assert!(!sols.is_empty());
    // The targets: rocker rotation against crank input, from the first point.
    let rows: [[f64; 2]; 5] = [
        [2.0928114503, 1.4683045111],
        [16.2215009433, 12.3664424312],
        [35.0977500433, 30.0],
        [50.5856124000, 47.6335575688],
        [58.9343089748, 58.5316954889],
    ];
    let mut compared = 0;
    for s in sols.iter().filter(|s| s["defect_free"] == true) {
        let file = dir.path().join(s["file"].as_str().unwrap());
        let p = centrode::problem::Problem::load(&file).unwrap();
        let m = p.mechanism().unwrap();
        let request = p.analysis_request(&m).unwrap();
        let a = centrode::analysis::analyze(&m, &request);
        let (d, c) = (m.point_index("D").unwrap(), m.point_index("C").unwrap());
        let angle = |x: &[f64]| {
            let v = point(x, c) - point(x, d);
            v.y.atan2(v.x)
        };
        let x0 = m.initial_coordinates();
        for (k, r) in rows.iter().enumerate() {
            assert!((request.phi[k].to_degrees() - (r[1] - rows[0][1])).abs() < 1e-8);
            assert!(a.sweep.assembled[k]);
            let turned = (angle(a.sweep.pose(k)) - angle(&x0)).to_degrees();
            let want = r[0] - rows[0][0];
            assert!(
                (turned - want).abs() < 1e-6,
                "{}: point {k}: {turned} vs {want}",
                file.display()
            );
            compared += 1;
        }
    }
    assert!(compared >= 5, "{compared}");
    let (ok, _, err) = centrode(&[
        "exact",
        "problems/function_fourbar.toml",
        "--out",
        dir.path().join("seven").to_str().unwrap(),
    ]);
    assert!(
        !ok && err.contains(
            "has 7 precision points; exact function generation takes three, four or five"
        ),
        "{err}"
    );
}

/// Runs `centrode exact` on a path problem of `n` points: every written file loads, and
/// `centrode analyze` of each defect-free one meets the points to 1e-8 of its size; returns
/// solutions.json, the output, the files checked and whether the crank-rocker the points
/// came from (A (0, 0), D (40, 0), B (0, 10)) is among them.
fn exact_path_files(problem: &str, n: usize) -> (serde_json::Value, String, usize, bool) {
    use centrode::numeric::planar::{point, Vec2};
    let dir = tempfile::tempdir().unwrap();
    let (ok, printed, err) = centrode(&["exact", problem, "--out", dir.path().to_str().unwrap()]);
    assert!(ok, "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("solutions.json")).unwrap())
            .unwrap();
    let sp = centrode::problem::Problem::load(std::path::Path::new(problem))
        .unwrap()
        .synthesis()
        .unwrap();
    let targets = &sp.targets()[0].points;
    let (mut checked, mut known) = (0, false);
    for (k, s) in json["solutions"].as_array().unwrap().iter().enumerate() {
        let file = dir.path().join(s["file"].as_str().unwrap());
        assert_eq!(file, dir.path().join(format!("solution_{:03}.toml", k + 1)));
        let p = centrode::problem::Problem::load(&file).unwrap();
        p.validate().unwrap();
        if s["defect_free"] != true {
            continue;
        }
        let m = p.mechanism().unwrap();
        let request = p.analysis_request(&m).unwrap();
        assert_eq!(request.phi.len(), n);
        let a = centrode::analysis::analyze(&m, &request);
        let pp = m.point_index("P").unwrap();
        for j in 0..n {
            assert!(a.sweep.assembled[j], "{}: point {j}", file.display());
            let e = (point(a.sweep.pose(j), pp) - targets[j]).norm();
            assert!(
                e <= 1e-8 * m.length_scale(),
                "{}: point {j} off by {e}",
                file.display()
            );
        }
        let x0 = m.initial_coordinates();
        // The crank-rocker the points come from (to the points' rounding, 1e-10).
        known |= (point(&x0, 0) - Vec2::new(0.0, 0.0)).norm() < 1e-6
            && (point(&x0, 1) - Vec2::new(40.0, 0.0)).norm() < 1e-6
            && (point(&x0, 2) - Vec2::new(0.0, 10.0)).norm() < 1e-6;
        checked += 1;
    }
    (json, printed, checked, known)
}

#[test]
fn exact_finds_every_four_bar_through_nine_points_and_each_defect_free_file_passes_them() {
    let (json, printed, checked, known) = exact_path_files("problems/path_nine_points.toml", 9);
    assert_eq!(json["paths"], 1442);
    assert_eq!(json["classes"], 1442, "{printed}");
    assert_eq!(json["after_symmetry"], 8652);
    let real = json["real_solutions"].as_u64().unwrap();
    assert_eq!(real % 6, 0, "real solutions come in classes of six: {real}");
    assert_eq!(json["real_classes"].as_u64().unwrap() * 6, real);
    assert_eq!(json["solutions"].as_array().unwrap().len() as u64, real);
    assert!(checked >= 1 && known, "{printed}");
    assert!(
        printed.contains("1442 classes of cognates reached, 8652 solutions"),
        "{printed}"
    );
}

#[test]
fn exact_finds_every_four_bar_through_five_timed_points_and_each_defect_free_file_passes_them() {
    let (json, printed, checked, known) = exact_path_files("problems/path_five_timed.toml", 5);
    assert_eq!(json["paths"], 16);
    let cranks = json["real_cranks"].as_u64().unwrap();
    assert!(cranks >= 1 && cranks <= json["finite_cranks"].as_u64().unwrap());
    assert_eq!(json["defect_free"].as_u64().unwrap() as usize, checked);
    assert!(checked >= 1 && known, "{printed}");
}

#[test]
fn exact_samples_the_curves_of_four_poses_into_a_table_with_units() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, printed, err) = centrode(&[
        "exact",
        "problems/motion_four_poses.toml",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(dir.path().join("curves.csv")).unwrap();
    let mut rows = csv.lines();
    assert_eq!(
        rows.next().unwrap(),
        "centre_x_mm,centre_y_mm,circle_x_mm,circle_y_mm,length_mm"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("solutions.json")).unwrap())
            .unwrap();
    let mut n = 0;
    for r in rows {
        let v: Vec<f64> = r.split(',').map(|c| c.parse().unwrap()).collect();
        // The length column is the distance of the two pivots (to the printed digits).
        let l = ((v[0] - v[2]).powi(2) + (v[1] - v[3]).powi(2)).sqrt();
        assert!((l - v[4]).abs() <= 1e-9 * (1.0 + l), "{r}");
        n += 1;
    }
    assert_eq!(json["samples"], n);
    assert!(n >= 400, "{printed}");
    assert!(json["largest_link_error"].as_f64().unwrap() < 1e-9);
    // The plot: one marker per sample on each curve, the subtitle with the count and unit.
    let svg = std::fs::read_to_string(dir.path().join("curves.svg")).unwrap();
    assert!(
        svg.contains(&format!(
            "every dyad through the four poses: {n} sampled, on lines "
        )),
        "{}",
        &svg[..400]
    );
    assert!(svg.contains(" mm apart each way"));
    assert!(svg.matches("<circle").count() >= 2 * n);
}
