//! What a design that does not assemble costs: 256 designs around the knee six-bar's own
//! (each variable moved by up to 2 % of its range; most do not assemble over the whole
//! flexion range) against the assembling design itself, one thread, with the position
//! solver's Levenberg-Marquardt statistics.
//!
//! Run with `cargo run --release --example nonassembling_cost` from the repository.

use std::path::Path;
use std::time::Instant;

use centrode::problem::Problem;
use centrode::synthesis::Evaluator;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sp = Problem::load(Path::new("problems/knee_sixbar.toml"))?.synthesis()?;
    let candidates = sp.perturbed_designs(256, 0.02, 0x2545_f491_4f6c_dd1d);
    let z0 = sp.initial_design();
    let mut ev = Evaluator::new(&sp);
    let mut unassembled = 0;
    for z in &candidates {
        let (_, rows) = ev.report(z);
        unassembled += rows.iter().flatten().filter(|r| !r.assembled).count();
    }
    let mut counted = Evaluator::new(&sp);
    for z in &candidates {
        counted.objective(z);
    }
    let (calls, iterations, capped) = counted.lm_statistics();
    let per = |v: u64| v as f64 / candidates.len() as f64;
    println!(
        "{} candidates, {unassembled} of {} target points not assembled",
        candidates.len(),
        candidates.len() * sp.targets()[0].points.len()
    );
    println!(
        "per candidate: {:.1} Levenberg-Marquardt calls, {:.1} iterations, {:.1} calls at the iteration cap",
        per(calls),
        per(iterations),
        per(capped)
    );
    // Seven rounds of both, alternating, so that the machine's drift affects both alike; the
    // fastest round of each is the least disturbed.
    let mut sink = 0.0;
    let (mut best_candidate, mut best_assembling) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..7 {
        let t = Instant::now();
        for z in &candidates {
            sink += ev.objective(z);
        }
        best_candidate = best_candidate.min(t.elapsed().as_secs_f64() / candidates.len() as f64);
        let t = Instant::now();
        for _ in 0..candidates.len() {
            sink += ev.objective(&z0);
        }
        best_assembling = best_assembling.min(t.elapsed().as_secs_f64() / candidates.len() as f64);
    }
    println!(
        "fastest of 7 rounds: {:.1} us per candidate, {:.1} us per assembling evaluation, ratio {:.1}",
        best_candidate * 1e6,
        best_assembling * 1e6,
        best_candidate / best_assembling
    );
    std::hint::black_box(sink);
    Ok(())
}
