//! Docs whose printed outputs are tested: every fenced block in README.md and docs/*.md that
//! follows a marker
//!
//! - `<!-- output: centrode ARGS -->` is the program's standard output for ARGS, and
//! - `<!-- file: PATH after: centrode ARGS -->` is the file PATH that ARGS writes,
//!
//! run in a scratch folder that sees `problems/` (so `--out out` prints `out/...` as in the
//! docs). The block's lines must appear in that order, each the line right after the one
//! before unless a line `...` stands between them (any lines there), indentation aside;
//! durations (`in 2.1 s`) are masked, as the one figure that varies from machine to machine. A change of the output
//! fails here until the docs follow it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A marked block: where it is, the command, the file it shows (None: standard output) and
/// its lines.
struct Block {
    at: String,
    command: String,
    file: Option<String>,
    lines: Vec<String>,
}

fn blocks(path: &Path) -> Vec<Block> {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i].trim();
        let marker = l
            .strip_prefix("<!-- ")
            .and_then(|m| m.strip_suffix(" -->"))
            .filter(|m| m.starts_with("output: ") || m.starts_with("file: "));
        let Some(m) = marker else {
            i += 1;
            continue;
        };
        let (command, file) = if let Some(c) = m.strip_prefix("output: ") {
            (c.to_string(), None)
        } else {
            let rest = m.strip_prefix("file: ").unwrap();
            let (f, c) = rest
                .split_once(" after: ")
                .expect("file: PATH after: COMMAND");
            (c.to_string(), Some(f.to_string()))
        };
        let at = format!("{}:{}", path.display(), i + 1);
        // The fenced block that follows.
        let start = (i + 1..lines.len())
            .find(|&k| !lines[k].trim().is_empty())
            .filter(|&k| lines[k].starts_with("```"))
            .unwrap_or_else(|| panic!("{at}: a marker must be followed by a fenced block"));
        let end = (start + 1..lines.len())
            .find(|&k| lines[k].starts_with("```"))
            .unwrap_or_else(|| panic!("{at}: the block does not close"));
        out.push(Block {
            at,
            command,
            file,
            lines: lines[start + 1..end]
                .iter()
                .map(|s| s.to_string())
                .collect(),
        });
        i = end + 1;
    }
    out
}

/// `in 2.1 s` -> `in <T> s`: the duration of a run; the indentation left out (a quoted line
/// of an indented report).
fn mask(line: &str) -> String {
    let words: Vec<&str> = line.trim().split(' ').collect();
    let mut out: Vec<String> = words.iter().map(|w| w.to_string()).collect();
    for k in 1..words.len().saturating_sub(1) {
        let unit = words[k + 1].trim_end_matches([',', ';', ')']);
        if words[k - 1] == "in" && unit == "s" && words[k].parse::<f64>().is_ok() {
            out[k] = "<T>".into();
        }
    }
    out.join(" ")
}

/// Whether `expected` (with `...` gaps) appears in `actual`, and where it stops matching.
fn matches(expected: &[String], actual: &[String]) -> Result<(), String> {
    let mut pos: Option<usize> = None;
    let mut gap = true;
    for e in expected {
        if e.trim() == "..." {
            gap = true;
            continue;
        }
        let e = mask(e);
        let from = pos.map_or(0, |p| p + 1);
        let found = if gap {
            (from..actual.len()).find(|&k| mask(&actual[k]) == e)
        } else {
            (from < actual.len() && mask(&actual[from]) == e).then_some(from)
        };
        match found {
            Some(k) => pos = Some(k),
            None => {
                let near = actual.get(from).map_or("(end of output)", |s| s.as_str());
                return Err(format!("expected {e:?}, the program has {near:?} there"));
            }
        }
        gap = false;
    }
    Ok(())
}

fn run(command: &str, dir: &Path) -> (String, bool) {
    let args: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(args[0], "centrode", "{command}: commands are the program's");
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args(&args[1..])
        .current_dir(dir)
        .output()
        .unwrap();
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        o.status.success(),
    )
}

#[test]
fn every_printed_output_in_the_docs_is_what_the_program_prints() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    // One scratch folder per command, run once.
    let mut runs: HashMap<String, (tempfile::TempDir, String)> = HashMap::new();
    let mut checked = 0;
    let mut failures = Vec::new();
    for f in &files {
        for b in blocks(f) {
            let (dir, stdout) = runs.entry(b.command.clone()).or_insert_with(|| {
                let dir = tempfile::tempdir().unwrap();
                std::os::unix::fs::symlink(root.join("problems"), dir.path().join("problems"))
                    .unwrap();
                let (stdout, ok) = run(&b.command, dir.path());
                assert!(ok, "{}: `{}` failed", b.at, b.command);
                (dir, stdout)
            });
            let actual: Vec<String> = match &b.file {
                None => stdout.lines().map(str::to_string).collect(),
                Some(p) => std::fs::read_to_string(dir.path().join(p))
                    .unwrap_or_else(|e| panic!("{}: {p}: {e}", b.at))
                    .lines()
                    .map(str::to_string)
                    .collect(),
            };
            if let Err(e) = matches(&b.lines, &actual) {
                failures.push(format!("{} (`{}`): {e}", b.at, b.command));
            }
            checked += 1;
        }
    }
    assert!(
        failures.is_empty(),
        "docs that drifted:\n{}",
        failures.join("\n")
    );
    assert!(checked >= 4, "{checked} marked blocks");
}

#[test]
fn the_docs_runner_fails_on_a_drifted_line_and_passes_gaps() {
    let actual: Vec<String> = ["a", "b in 2.5 s", "c", "d"].map(String::from).to_vec();
    let ok = |e: &[&str]| {
        matches(
            &e.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
            &actual,
        )
    };
    assert!(ok(&["a", "b in 0.7 s", "...", "d"]).is_ok());
    assert!(ok(&["c", "d"]).is_ok());
    assert!(ok(&["a", "c"]).is_err(), "c is not the line after a");
    assert!(ok(&["a", "...", "e"]).is_err());
    assert!(
        ok(&["b in 2.5 m"]).is_err(),
        "only durations in seconds are masked"
    );
}
