//! Bad problem files: each gives a clear error naming the file and the entry, a non-zero exit
//! and no output files.

use std::path::Path;
use std::process::Command;

use crate::common::fourbar_with_b;

/// Runs `centrode analyze` on `text`; returns stderr after checking the failure contract.
fn fails(text: &str, expect: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .arg("analyze")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "must fail: {text}");
    assert!(!Path::new(&out).exists(), "nothing may be written");
    assert!(stderr.contains("bad.toml"), "names the file: {stderr}");
    for e in expect {
        assert!(stderr.contains(e), "expected {e:?} in: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

fn good() -> String {
    fourbar_with_b(3.0, "{ from = -10.0, to = 10.0, step = 1.0 }")
}

#[test]
fn toml_syntax_error_gives_line_and_column() {
    let text = good().replace("link2 = [\"A\", \"P1\"]", "link2 = [\"A\", \"P1\"");
    let e = fails(&text, &["line"]);
    // The array left open on its line is found at the start of the next one.
    let open = text
        .lines()
        .position(|l| l.trim_end().ends_with("link2 = [\"A\", \"P1\""))
        .unwrap()
        + 1;
    assert!(
        e.contains(&format!("TOML parse error at line {}, column 1", open + 1)),
        "{e}"
    );
}

#[test]
fn unknown_key_is_rejected() {
    fails(
        &good().replace("[driver]", "[driver]\nspeed = 3.0"),
        &["unknown field", "speed"],
    );
    fails(
        &good().replace(
            "P1 = { x = 0.0, y = 2.5 }",
            "P1 = { x = 0.0, y = 2.5, z = 1.0 }",
        ),
        &["unknown field", "z"],
    );
}

#[test]
fn body_naming_an_unknown_point() {
    fails(
        &good().replace("link3 = [\"P1\", \"P2\"]", "link3 = [\"P1\", \"P9\"]"),
        &["[bodies].link3", "unknown point \"P9\""],
    );
}

#[test]
fn duplicate_names() {
    fails(
        &good().replace(
            "P2 = { x = 2.0, y = 2.5 }",
            "P2 = { x = 2.0, y = 2.5 }\nP2 = { x = 1.0, y = 2.5 }",
        ),
        &["duplicate key"],
    );
    fails(
        &good().replace(
            "link4 = [\"B\", \"P2\"]",
            "link4 = [\"B\", \"P2\"]\nlink4 = [\"A\", \"P2\"]",
        ),
        &["duplicate key"],
    );
}

#[test]
fn non_finite_or_missing_coordinates() {
    fails(
        &good().replace("P1 = { x = 0.0, y = 2.5 }", "P1 = { x = nan, y = 2.5 }"),
        &["[points].P1", "finite"],
    );
    fails(
        &good().replace("P1 = { x = 0.0, y = 2.5 }", "P1 = { x = inf, y = 2.5 }"),
        &["[points].P1", "finite"],
    );
    fails(
        &good().replace("P1 = { x = 0.0, y = 2.5 }", "P1 = { x = 0.0 }"),
        &["missing field", "y"],
    );
}

#[test]
fn body_with_fewer_than_two_points() {
    fails(
        &good().replace(
            "link3 = [\"P1\", \"P2\"]",
            "link3 = [\"P1\"]\nlink5 = [\"P1\", \"P2\"]",
        ),
        &["[bodies].link3", "at least two points"],
    );
}

#[test]
fn coincident_points_in_one_body() {
    fails(
        &good().replace("P2 = { x = 2.0, y = 2.5 }", "P2 = { x = 0.0, y = 2.5 }"),
        &["[bodies].link3", "coincide"],
    );
}

#[test]
fn no_ground() {
    fails(
        &good().replace(
            "B  = { x = 3.0, y = 0.0, fixed = true }",
            "B  = { x = 3.0, y = 0.0 }",
        ),
        &["no ground"],
    );
}

#[test]
fn driver_on_unknown_points() {
    fails(
        &good().replace("segment = [\"P1\", \"P2\"]", "segment = [\"P1\", \"Q\"]"),
        &["[driver].segment", "unknown point \"Q\""],
    );
    fails(
        &good().replace("segment = [\"P1\", \"P2\"]", "segment = [\"A\", \"P2\"]"),
        &["[driver].segment", "no moving body"],
    );
    fails(
        &good().replace(
            "segment = [\"P1\", \"P2\"]",
            "body = \"link9\"\nrelative_to = \"link1\"",
        ),
        &["[driver].body", "unknown body"],
    );
}

#[test]
fn mobility_other_than_one_says_the_count() {
    // Remove the rocker: two degrees of freedom.
    let text = good().replace("link4 = [\"B\", \"P2\"]\n", "");
    fails(
        &text,
        &[
            "2 degree(s) of freedom",
            "4 moving coordinates",
            "2 rigid-body equations",
        ],
    );
    // Add a brace from A to P2: zero.
    let text = good().replace(
        "link4 = [\"B\", \"P2\"]",
        "link4 = [\"B\", \"P2\"]\nbrace = [\"A\", \"P2\"]",
    );
    fails(&text, &["0 degree(s) of freedom"]);
}

#[test]
fn icr_request_naming_an_unknown_body() {
    fails(
        &good().replace(
            "icr = [[\"link3\", \"link1\"]]",
            "icr = [[\"link3\", \"frame\"]]",
        ),
        &["[analysis].icr[1]", "unknown body \"frame\""],
    );
}

#[test]
fn bad_phi_range() {
    fails(
        &fourbar_with_b(3.0, "{ from = 0.0, to = 10.0, step = 0.0 }"),
        &["[analysis].phi_deg", "step is zero"],
    );
    fails(
        &fourbar_with_b(3.0, "{ from = 0.0, to = 10.0, step = -1.0 }"),
        &["[analysis].phi_deg", "goes away"],
    );
    fails(&fourbar_with_b(3.0, "[]"), &["[analysis].phi_deg", "empty"]);
}

#[test]
fn missing_file() {
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args(["check", "no/such/file.toml"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no/such/file.toml"));
}

#[test]
fn magnitudes_that_would_overflow_or_hang_are_refused_with_their_limit() {
    // Coordinates whose squares overflow.
    fails(
        &good().replace("P1 = { x = 0.0, y = 2.5 }", "P1 = { x = 1e154, y = 2.5 }"),
        &["[points].P1", "beyond 1e50", "larger unit"],
    );
    // Inputs a billion turns away: the sweep would walk there.
    fails(
        &fourbar_with_b(3.0, "[1e20]"),
        &["[analysis].phi_deg", "360000"],
    );
    // Range values that are not distinct in floating point.
    fails(
        &fourbar_with_b(3.0, "{ from = 1e17, to = 1.00000000000001e17, step = 1.0 }"),
        &["[analysis].phi_deg", "360000"],
    );
    fails(
        &fourbar_with_b(3.0, "{ from = 100.0, to = 100.0000000001, step = 1e-12 }"),
        &["[analysis].phi_deg", "not be distinct"],
    );
    fails(
        &fourbar_with_b(3.0, "{ from = -1e300, to = 1e300, step = 1e299 }"),
        &["[analysis].phi_deg", "360000"],
    );
}

#[test]
fn check_validates_the_synthesis_section_and_names_a_segment_of_one_point() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let knee = std::fs::read_to_string(root.join("problems/knee_fourbar.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("data")).unwrap();
    std::fs::copy(
        root.join("problems/data/knee_centrode_walker1988.csv"),
        dir.path().join("data/knee_centrode_walker1988.csv"),
    )
    .unwrap();
    let check = |text: &str| {
        let file = dir.path().join("bad.toml");
        std::fs::write(&file, text).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
            .arg("check")
            .arg(&file)
            .output()
            .unwrap();
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    let (ok, _) = check(&knee);
    assert!(ok);
    for (text, expect) in [
        (
            knee.replace(
                "free = [\"A\", \"B\", \"P1\", \"P2\"]",
                "free = [\"A\", \"Q9\"]",
            ),
            "[synthesis].free[2]",
        ),
        (
            knee.replace("bounds = [-60.0, 60.0]", "bounds = [60.0, -60.0]"),
            "[synthesis].bounds",
        ),
        (
            knee.replace("data/knee_centrode_walker1988.csv", "data/missing.csv"),
            "missing.csv",
        ),
    ] {
        let (ok, err) = check(&text);
        assert!(!ok, "check must refuse: {expect}");
        assert!(err.contains(expect) && err.contains("bad.toml"), "{err}");
    }
    let seg = good().replace("segment = [\"P1\", \"P2\"]", "segment = [\"P1\", \"P1\"]");
    fails(&seg, &["[driver].segment", "names \"P1\" twice"]);
}

#[test]
fn unknown_names_and_keys_get_a_suggestion() {
    fails(
        &good().replace("link3 = [\"P1\", \"P2\"]", "link3 = [\"P1\", \"p2\"]"),
        &[
            "[bodies].link3",
            "unknown point \"p2\"",
            "did you mean \"P2\"?",
        ],
    );
    fails(
        &good().replace(
            "icr = [[\"link3\", \"link1\"]]",
            "icr = [[\"link3\", \"lnik1\"]]",
        ),
        &["unknown body \"lnik1\"", "did you mean \"link1\"?"],
    );
    fails(
        &good().replace(
            "A  = { x = 0.0, y = 0.0, fixed = true }",
            "A  = { x = 0.0, y = 0.0, fixd = true }",
        ),
        &["unknown field `fixd`", "did you mean `fixed`?"],
    );
    // Far from every known name: the known names are listed instead.
    fails(
        &good().replace("link3 = [\"P1\", \"P2\"]", "link3 = [\"P1\", \"Q77\"]"),
        &["unknown point \"Q77\" (the points are \"A\", \"B\", \"P1\", \"P2\")"],
    );
}

#[test]
fn a_missing_section_is_named_not_blamed_on_line_one() {
    let text = good().replace("[driver]\nsegment = [\"P1\", \"P2\"]\n", "");
    let e = fails(&text, &["the file has no [driver] section"]);
    assert!(!e.contains("line 1"), "{e}");
}

#[test]
fn names_with_control_characters_are_refused() {
    fails(
        &good()
            .replace("P1 = {", "\"P\\n1\" = {")
            .replace("\"P1\"", "\"P\\n1\""),
        &["[points].P\\n1", "control character U+000A"],
    );
    fails(
        &good().replace("link2 = [", "\"link\\t2\" = ["),
        &["[bodies].link\\t2", "control character U+0009"],
    );
}

#[test]
fn a_mechanism_too_small_for_its_squares_is_refused() {
    let tiny = good()
        .replace("x = 2.0, y = 2.5", "x = 2e-60, y = 2.5e-60")
        .replace("x = 0.0, y = 2.5", "x = 0.0, y = 2.5e-60")
        .replace("x = 3.0, y = 0.0", "x = 3e-60, y = 0.0");
    fails(&tiny, &["[points]", "below 1e-50"]);
}

#[test]
fn an_invalid_entry_is_named_with_its_line() {
    // The text starts with an empty line: [bodies] is line 7, link3 line 10.
    fails(
        &good().replace("link3 = [\"P1\", \"P2\"]", "link3 = [\"P1\", \"P9\"]"),
        &["[bodies].link3 (line 10): unknown point \"P9\""],
    );
    fails(
        &good().replace("P2 = { x = 2.0, y = 2.5 }", "P2 = { x = inf, y = 2.5 }"),
        &["[points].P2 (line 6): coordinates must be finite"],
    );
}

/// Whatever one command rejects, every command rejects with the same message.
#[test]
fn every_command_rejects_a_bad_file_with_the_same_message() {
    let data = crate::common::problem_path("data");
    let knee = std::fs::read_to_string(crate::common::problem_path("knee_fourbar.toml"))
        .unwrap()
        .replace("file = \"data/", &format!("file = \"{}/", data.display()));
    let mutants = [
        // the mechanism
        knee.replace("P1 = { x = -10.0", "P1 = { x = nan"),
        // [analysis]
        knee.replace(
            "phi_deg = { from = -120.0, to = 0.0, step = 1.0 }",
            "phi_deg = [nan, 1.0]",
        ),
        knee.replace("icr = [[\"shank\", \"thigh\"]]", "icr = [[\"shank\"]]"),
        // [synthesis], which analyze and view do not use but reject as the others do
        knee.replace("min_link_length = 10.0", "min_link_length = -10.0"),
        knee.replace(
            "body = \"shank\"\nrelative_to = \"thigh\"\nfile",
            "body = \"shnak\"\nrelative_to = \"thigh\"\nfile",
        ),
        format!("{knee}\n[synthesis.optimizer.cmaes]\nsigma0 = -1.0\n"),
    ];
    for (k, text) in mutants.iter().enumerate() {
        assert_ne!(text, &knee, "mutant {k} changes the file");
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("bad.toml");
        std::fs::write(&file, text).unwrap();
        let f = file.to_str().unwrap();
        let out = dir.path().join("out");
        let o = out.to_str().unwrap();
        let page = dir.path().join("page.html");
        let commands: [Vec<&str>; 5] = [
            vec!["check", f],
            vec!["analyze", f, "--out", o],
            vec!["synth", f, "--out", o, "--quiet", "--budget", "10"],
            vec![
                "compare", f, "--out", o, "--quiet", "--budget", "10", "--runs", "1",
            ],
            vec!["view", f, "--out", page.to_str().unwrap()],
        ];
        let mut messages = Vec::new();
        for args in &commands {
            let r = std::process::Command::new(env!("CARGO_BIN_EXE_centrode"))
                .args(args)
                .output()
                .unwrap();
            assert!(!r.status.success(), "mutant {k}: {} accepted it", args[0]);
            messages.push(String::from_utf8_lossy(&r.stderr).to_string());
        }
        for (args, m) in commands.iter().zip(&messages) {
            assert_eq!(m, &messages[0], "mutant {k}: {} says otherwise", args[0]);
        }
        assert!(
            !out.exists() && !page.exists(),
            "mutant {k}: something written"
        );
    }
}
