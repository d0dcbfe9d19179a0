//! Multi-start for local methods: starts spread by Latin hypercube, half over the problem's
//! start box and half over the bounds, run in parallel rounds of fixed size.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{
    local, sampling, Budget, Local, LocalRun, OptimizationProblem, Settings, StopReason, Tracker,
};

/// Starts per parallel round (fixed, so results do not depend on the thread count).
const ROUND: usize = 4;

/// Runs `method` from each start (one parallel round, each within what is left of the
/// budget) and merges the runs in order; true when interrupted.
fn round<P: OptimizationProblem>(
    method: Local,
    problem: &P,
    settings: &Settings,
    starts: &[Vec<f64>],
    cap: u64,
    budget: &Budget,
    tracker: &mut Tracker,
) -> bool {
    let remaining = tracker.remaining();
    // A start beyond what the budget has left is not run: the budget is an upper bound.
    let caps: Vec<u64> = (0..starts.len() as u64)
        .map(|i| cap.min(remaining.saturating_sub(i * cap)))
        .collect();
    let runs: Vec<LocalRun> = starts
        .par_iter()
        .zip(&caps)
        .filter(|(_, &c)| c > 0)
        .map(|(z, &c)| local::run(method, problem, settings, z, c, budget))
        .collect();
    let mut interrupted = false;
    for r in &runs {
        tracker.absorb(r);
        interrupted |= r.stop == StopReason::Interrupted;
    }
    tracker.report();
    interrupted
}

/// Multi-start `method`: the problem's design first, then Latin-hypercube starts, until
/// `settings.multistart.starts` starts have run (0: until the budget is spent). When every
/// start ran, the reason is how the run that found the best design ended (`Finished` if the
/// problem's own design, evaluated before any start, stayed the best).
pub(super) fn run<P: OptimizationProblem>(
    method: Local,
    problem: &P,
    settings: &Settings,
    budget: &Budget,
    tracker: &mut Tracker,
) -> StopReason {
    let (lo, hi) = problem.bounds();
    let (tlo, thi) = problem.start_box();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let (n_starts, start_cap) = (settings.multistart.starts, settings.multistart.start_cap);
    let cap = if n_starts == 0 {
        start_cap
    } else {
        (budget.max_evaluations / n_starts as u64).clamp(20.min(start_cap), 5 * start_cap)
    };
    let mut started = 0;
    while n_starts == 0 || started < n_starts {
        if let Some(s) = tracker.should_stop() {
            return s;
        }
        let size = if n_starts == 0 {
            ROUND
        } else {
            ROUND.min(n_starts - started)
        };
        let mut starts = sampling::latin_hypercube(size / 2 + size % 2, &tlo, &thi, &mut rng);
        starts.extend(sampling::latin_hypercube(size / 2, &lo, &hi, &mut rng));
        if started == 0 {
            starts[0] = problem.initial();
        }
        started += size;
        if round(method, problem, settings, &starts, cap, budget, tracker) {
            return StopReason::Interrupted;
        }
    }
    tracker
        .should_stop()
        .unwrap_or(tracker.best_local_stop.unwrap_or(StopReason::Finished))
}

/// Polishes `members` (best first; near-duplicates skipped) with `method`, `start_cap`
/// evaluations each; None when all are polished with budget left, else why it stopped.
pub(super) fn polish<P: OptimizationProblem>(
    method: Local,
    problem: &P,
    settings: &Settings,
    members: &[Vec<f64>],
    budget: &Budget,
    tracker: &mut Tracker,
) -> Option<StopReason> {
    let mut chosen: Vec<&Vec<f64>> = Vec::new();
    for m in members {
        let distinct = chosen.iter().all(|c| {
            c.iter()
                .zip(m)
                .any(|(a, b)| (a - b).abs() > 1e-6 * (1.0 + a.abs()))
        });
        if distinct {
            chosen.push(m);
        }
    }
    for group in chosen.chunks(ROUND) {
        if let Some(s) = tracker.should_stop() {
            return Some(s);
        }
        let starts: Vec<Vec<f64>> = group.iter().map(|z| (*z).clone()).collect();
        let cap = settings.multistart.start_cap;
        if round(method, problem, settings, &starts, cap, budget, tracker) {
            return Some(StopReason::Interrupted);
        }
    }
    tracker.should_stop()
}
