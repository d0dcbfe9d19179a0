//! A fuzz campaign over the shipped problems: a fixed number of structured mutants (numbers
//! replaced by extreme values, lines dropped, duplicated or swapped, names made long or
//! unknown), each run through `check`, `analyze` and `synth` under a memory limit. It fails on
//! a panic, a crash or an abort (out of memory), a hang, NaN in a written file, or a run that
//! reports success without a complete result set.
//!
//! The per-run limit of 120 s is a hang guard, not a speed assertion: every run here is
//! bounded to seconds by `--budget` and `--seconds 2`.

use std::path::Path;
use std::process::Command;

use crate::common::Rng;

/// Values a number may be replaced with.
const EXTREMES: [&str; 14] = [
    "nan", "inf", "-inf", "1e308", "-1e308", "0.0", "1e-320", "1e300", "-1e9", "360000.5", "1e-45",
    "1e45", "-0.0", "7.0",
];

/// One mutant of `text`: one to three mutations drawn by `rng`.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let pick = |rng: &mut Rng, n: usize| (rng.uniform(0.0, n as f64) as usize).min(n - 1);
    for _ in 0..1 + pick(rng, 3) {
        let i = pick(rng, lines.len());
        match pick(rng, 5) {
            0 | 1 => {
                // A number of the line replaced.
                let line = &lines[i];
                let spans: Vec<(usize, usize)> = number_spans(line);
                if let Some(&(a, b)) = spans.get(pick(rng, spans.len().max(1))) {
                    let v = EXTREMES[pick(rng, EXTREMES.len())];
                    lines[i] = format!("{}{v}{}", &line[..a], &line[b..]);
                }
            }
            2 => {
                lines.remove(i);
            }
            3 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            _ => {
                // A quoted name made long or unknown.
                if let Some(a) = lines[i].find('"') {
                    if let Some(len) = lines[i][a + 1..].find('"') {
                        let name = if pick(rng, 2) == 0 {
                            "N".repeat(5000)
                        } else {
                            "nowhere".to_string()
                        };
                        let line = &lines[i];
                        lines[i] = format!("{}\"{name}\"{}", &line[..a], &line[a + 2 + len..]);
                    }
                }
            }
        }
        if lines.is_empty() {
            break;
        }
    }
    lines.join("\n") + "\n"
}

/// Byte ranges of the decimal numbers of a line (outside comments).
fn number_spans(line: &str) -> Vec<(usize, usize)> {
    let code = line.split('#').next().unwrap_or("");
    let b = code.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = (b[i].is_ascii_digit() || b[i] == b'-')
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let a = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b"._eE-+".contains(&b[i])) {
                i += 1;
            }
            if code[a..i].parse::<f64>().is_ok() {
                spans.push((a, i));
            }
        } else {
            i += 1;
        }
    }
    spans
}

/// Runs the program on `args` under a 2 GiB address-space limit and the hang guard; the
/// status code (None: killed by a signal), stdout and stderr.
fn run(args: &[&str]) -> (Option<i32>, String) {
    let o = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 2097152 && exec timeout 120 \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_centrode"))
        .args(args)
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into())
}

/// A set that `dir` holds is complete: the manifest lists files that exist with their sizes,
/// and no written table or report holds NaN.
fn complete_without_nan(dir: &Path, what: &str) {
    let text = std::fs::read_to_string(dir.join("manifest.json"))
        .unwrap_or_else(|_| panic!("{what}: success without a manifest"));
    let manifest: serde_json::Value = serde_json::from_str(&text).unwrap();
    for f in manifest["files"].as_array().unwrap() {
        let name = f["name"].as_str().unwrap();
        let size = std::fs::metadata(dir.join(name))
            .unwrap_or_else(|_| panic!("{what}: {name} listed, not written"))
            .len();
        assert_eq!(size, f["bytes"].as_u64().unwrap(), "{what}: {name}");
        if name.ends_with(".csv") || name.ends_with(".json") || name.ends_with(".toml") {
            let t = std::fs::read_to_string(dir.join(name)).unwrap();
            assert!(
                !t.contains("NaN") && !t.contains("nan,"),
                "{what}: NaN in {name}"
            );
        }
    }
}

#[test]
fn mutants_of_the_shipped_problems_end_cleanly() {
    let problems = [
        "knee_fourbar.toml",
        "path_case2.toml",
        "motion_fourbar.toml",
        "paper_sixbar.toml",
    ];
    let data = crate::common::problem_path("data");
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng::new(27);
    let (mut rejected, mut completed) = (0, 0);
    const CASES: usize = 200;
    for case in 0..CASES {
        let name = problems[case % problems.len()];
        let text = std::fs::read_to_string(crate::common::problem_path(name))
            .unwrap()
            .replace("file = \"data/", &format!("file = \"{}/", data.display()));
        let mutant = mutate(&text, &mut rng);
        let file = dir.path().join(format!("case{case}.toml"));
        std::fs::write(&file, &mutant).unwrap();
        let f = file.to_str().unwrap();
        let out = dir.path().join(format!("out{case}"));
        let o = out.to_str().unwrap();
        let synth = [
            "synth",
            f,
            "--out",
            o,
            "--quiet",
            "--budget",
            "200",
            "--seconds",
            "2",
        ];
        let analyze = ["analyze", f, "--out", o];
        for args in [&["check", f][..], &analyze[..], &synth[..]] {
            let what = format!("case {case} ({name}), {}", args[0]);
            let (code, err) = run(args);
            match code {
                Some(0) => {
                    if args[0] != "check" {
                        complete_without_nan(&out, &what);
                        completed += 1;
                    }
                }
                Some(2) => {
                    rejected += 1;
                    assert!(err.starts_with("error: "), "{what}: {err}");
                    assert!(
                        err.len() < 30_000,
                        "{what}: a message of {} bytes",
                        err.len()
                    );
                }
                Some(124) => panic!("{what}: no end within the hang guard\n{mutant}"),
                other => panic!("{what}: status {other:?}\n{err}\n{mutant}"),
            }
            if args[0] == "analyze" {
                let _ = std::fs::remove_dir_all(&out);
            }
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    eprintln!("{CASES} mutants: {rejected} runs rejected, {completed} complete sets");
    // The campaign exercises the checks, not only the happy path.
    assert!(rejected > CASES / 4, "only {rejected} rejections");
    assert!(completed > CASES / 4, "only {completed} complete runs");
}
