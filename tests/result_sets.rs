//! Result sets under concurrency and interruption: two runs into one folder each commit a
//! complete set; an interrupted analysis leaves nothing behind.

use std::path::Path;
use std::process::{Command, Stdio};

/// A four-bar swept over `n` inputs (a long run: its table is written while the other runs).
fn long_problem(dir: &Path, n: usize) -> std::path::PathBuf {
    let text = crate::common::fourbar_with_b(
        4.0,
        &format!("{{ from = 0.0, to = 360.0, step = {} }}", 360.0 / n as f64),
    );
    let path = dir.join("long.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The files of `dir` whose names start with a dot, but for the lock.
fn hidden(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with('.') && n != ".lock")
        .collect()
}

/// Every file the manifest lists exists with the size it gives.
fn complete(dir: &Path) {
    let text = std::fs::read_to_string(dir.join("manifest.json")).expect("a manifest");
    let manifest: serde_json::Value = serde_json::from_str(&text).unwrap();
    let files = manifest["files"].as_array().unwrap();
    assert!(!files.is_empty());
    for f in files {
        let name = f["name"].as_str().unwrap();
        let size = std::fs::metadata(dir.join(name)).expect(name).len();
        assert_eq!(size, f["bytes"].as_u64().unwrap(), "{name}");
    }
}

#[test]
fn two_analyses_into_one_folder_both_commit_a_complete_set() {
    let dir = tempfile::tempdir().unwrap();
    let file = long_problem(dir.path(), 200_000);
    let out = dir.path().join("same");
    for _ in 0..3 {
        let run = || {
            Command::new(env!("CARGO_BIN_EXE_centrode"))
                .args([
                    "analyze",
                    file.to_str().unwrap(),
                    "--out",
                    out.to_str().unwrap(),
                ])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (a, b) = (run(), run());
        for child in [a, b] {
            let o = child.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        complete(&out);
        assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
    }
}

#[test]
fn an_interrupted_analysis_writes_nothing_and_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = long_problem(dir.path(), 5_000_000);
    let out = dir.path().join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args([
            "analyze",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupted once its table is being written (its staging folder holds the table).
    let started = loop {
        let staged = out.is_dir()
            && hidden(&out).iter().any(|s| {
                std::fs::metadata(out.join(s).join("analysis.csv")).is_ok_and(|m| m.len() > 0)
            });
        if staged {
            break true;
        }
        if child.try_wait().unwrap().is_some() {
            break false; // ended before it could be interrupted
        }
        std::thread::yield_now();
    };
    if !started {
        let o = child.wait_with_output().unwrap();
        panic!(
            "the analysis ended before the interrupt: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("interrupted: nothing written"), "{err}");
    assert!(!out.join("manifest.json").exists());
    assert!(!out.join("analysis.csv").exists());
    assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
}
