//! Finds the nine-point family's generic solutions by monodromy and writes them as the start
//! the library keeps (`src/synthesis/nine_point_start.txt`):
//!
//!   cargo run --release --example nine_point_start -- [FILE] [--seed N] [--target N]
//!       [--stall N] [--from START]
//!
//! It stops at `--target` classes or when `--stall` loops (5) in a row find nothing new;
//! `--from` continues from a start written before.

use std::time::Instant;

use centrode::synthesis::nine_point::{
    extend_by_monodromy, parse_start, start_by_monodromy, write_start, GenericStart,
};

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut file, mut seed, mut target, mut stall, mut from) = (None, 1u64, None, 5, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--seed" => seed = args.next().and_then(|s| s.parse().ok()).expect("--seed N"),
            "--target" => target = args.next().and_then(|s| s.parse().ok()),
            "--stall" => stall = args.next().and_then(|s| s.parse().ok()).expect("--stall N"),
            "--from" => from = args.next(),
            _ => file = Some(a),
        }
    }
    let started = Instant::now();
    let m = match from {
        Some(f) => {
            let text = std::fs::read_to_string(&f).expect("reading the start");
            extend_by_monodromy(&parse_start(&text).expect("a start"), seed, target, stall)
        }
        None => start_by_monodromy(seed, target, stall),
    };
    let seconds = started.elapsed().as_secs_f64();
    eprintln!(
        "{} classes ({} solutions) in {} loops, {} paths ({} given up), {:?}, {seconds:.1} s on {} threads",
        m.solutions.len(),
        m.orbit_solutions,
        m.loops,
        m.paths,
        m.failed,
        m.stopped,
        rayon::current_num_threads()
    );
    let text = write_start(&GenericStart {
        parameters: m.parameters.clone(),
        solutions: m.solutions.clone(),
    });
    match file {
        Some(f) => std::fs::write(&f, text).expect("writing the start"),
        None => print!("{text}"),
    }
}
