//! A structured fuzz test: random mutations of the shipped problem files (numbers replaced by
//! extreme or non-finite values, lines deleted or duplicated) go through parsing, validation,
//! the analysis and the synthesis set-up. Each must give a result or an error, never a panic,
//! and an analysis that is accepted must be finite everywhere it reports a number.
//! (A message may quote a non-finite value the file gave.)

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use centrode::analysis::analyze;
use centrode::problem::Problem;
use proptest::prelude::*;

const NUMBERS: &[&str] = &[
    "0.0", "-0.0", "1e-320", "1e154", "1e308", "-1e300", "nan", "inf", "-inf", "1e-9", "3.0",
];

/// The byte ranges of the number literals of `text` (outside comments and strings).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let (mut i, mut in_str, mut in_comment) = (0, false, false);
    while i < b.len() {
        let c = b[i];
        if in_comment {
            in_comment = c != b'\n';
        } else if in_str {
            in_str = c != b'"';
        } else if c == b'#' {
            in_comment = true;
        } else if c == b'"' {
            in_str = true;
        } else if c.is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) {
            let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_digit() || b"._eE+-".contains(&b[j])) {
                j += 1;
            }
            spans.push((start, j));
            i = j;
            continue;
        }
        i += 1;
    }
    spans
}

#[derive(Debug, Clone)]
enum Mutation {
    Number { which: usize, by: usize },
    Delete { line: usize },
    Duplicate { line: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), 0..NUMBERS.len()).prop_map(|(which, by)| Mutation::Number { which, by }),
        1 => any::<usize>().prop_map(|line| Mutation::Delete { line }),
        1 => any::<usize>().prop_map(|line| Mutation::Duplicate { line }),
    ]
}

fn mutate(text: &str, m: &Mutation) -> String {
    match *m {
        Mutation::Number { which, by } => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[which % spans.len()];
            format!("{}{}{}", &text[..a], NUMBERS[by], &text[b..])
        }
        Mutation::Delete { line } | Mutation::Duplicate { line } => {
            let mut lines: Vec<&str> = text.lines().collect();
            let k = line % lines.len();
            if matches!(m, Mutation::Delete { .. }) {
                lines.remove(k);
            } else {
                lines.insert(k, lines[k]);
            }
            lines.join("\n")
        }
    }
}

/// Parses, validates and (when accepted, with at most 2000 inputs) analyses `text`.
fn exercise(path: &Path, text: &str) -> Result<(), String> {
    let p = Problem::parse(path, text).map_err(|e| e.to_string())?;
    let m = p.mechanism().map_err(|e| e.to_string())?;
    let r = p.analysis_request(&m).map_err(|e| e.to_string())?;
    if p.file.synthesis.is_some() {
        p.synthesis().map_err(|e| e.to_string())?;
    }
    if r.phi.len() <= 2000 {
        let a = analyze(&m, &r);
        for k in 0..a.sweep.len() {
            assert!(a.sweep.residual[k].is_finite(), "residual at input {k}");
            if a.sweep.assembled[k] {
                assert!(
                    a.sweep.pose(k).iter().all(|v| v.is_finite()),
                    "pose at input {k}"
                );
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_problem_files_give_a_result_or_an_error_never_a_panic(
        problem in prop::sample::select(vec![
            "knee_fourbar.toml", "knee_sixbar.toml", "paper_sixbar.toml", "path_case2.toml",
            "hoeken.toml", "motion_fourbar.toml", "function_fourbar.toml", "crank_rocker.toml",
            "slider_crank.toml", "knee_slot.toml", "whitworth.toml",
        ]),
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(problem);
        let mut text = std::fs::read_to_string(&path).unwrap();
        for m in &mutations {
            text = mutate(&text, m);
        }
        let outcome = catch_unwind(AssertUnwindSafe(|| exercise(&path, &text)));
        prop_assert!(outcome.is_ok(), "panicked on {problem} mutated by {mutations:?}");
        if let Ok(Err(message)) = outcome {
            prop_assert!(!message.is_empty());
        }
    }
}

#[test]
fn the_number_finder_finds_the_numbers_outside_comments_and_strings() {
    let text = "a = { x = -1.5e3, y = 2 } # 7\nb = \"P1\"\nc = [0.25, 3]";
    let found: Vec<&str> = number_spans(text)
        .iter()
        .map(|&(a, b)| &text[a..b])
        .collect();
    assert_eq!(found, ["-1.5e3", "2", "0.25", "3"]);
}
