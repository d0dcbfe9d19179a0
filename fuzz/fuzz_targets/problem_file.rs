//! Problem files from libFuzzer's mutations: parsing, validation of every section, the
//! synthesis set-up and (for at most 1000 inputs) the analysis must give a result or an error,
//! never a panic, a hang or a non-finite number where the analysis reports one.
//!
//! `cargo +nightly fuzz run problem_file fuzz/corpus/problem_file problems` from the
//! repository (the shipped problems are the seeds).

#![no_main]

use std::path::Path;

use centrode::analysis::analyze;
use centrode::problem::Problem;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(problem) = Problem::parse(Path::new("fuzz.toml"), text) else {
        return;
    };
    let Ok(mech) = problem.mechanism() else {
        return;
    };
    let Ok(request) = problem.analysis_request(&mech) else {
        return;
    };
    if problem.file.synthesis.is_some() {
        let _ = problem.synthesis();
        let _ = problem.optimizer_settings();
    }
    if request.phi.len() <= 1000 {
        let a = analyze(&mech, &request);
        for k in 0..a.sweep.len() {
            assert!(a.sweep.residual[k].is_finite(), "residual at input {k}");
            if a.sweep.assembled[k] {
                assert!(a.sweep.pose(k).iter().all(|v| v.is_finite()), "pose at input {k}");
            }
        }
    }
});
