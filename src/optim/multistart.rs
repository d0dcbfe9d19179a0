//! Multi-start for local methods: starts spread by Latin hypercube, half over the problem's
//! start box and half over the bounds, run in parallel rounds of fixed size.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{
    lbfgs, lm, neldermead, sampling, sqp, Budget, Local, LocalRun, Objective, Settings, StopReason,
    Tracker,
};

/// Starts per parallel round (fixed, so results do not depend on the thread count).
pub const ROUND: usize = 4;

/// Evaluations a start may use when the number of starts is left to the budget.
pub const START_CAP: u64 = 1_000;

/// One local run of `method` from `z0` with at most `cap` evaluations.
pub fn local<P: Objective>(
    method: Local,
    problem: &P,
    z0: &[f64],
    cap: u64,
    budget: &Budget,
) -> LocalRun {
    match method {
        Local::Lbfgs => lbfgs::local(problem, z0, cap, budget),
        Local::Lm => lm::local(problem, z0, cap, budget),
        Local::Sqp => sqp::local(problem, z0, cap, budget),
        Local::NelderMead => neldermead::local(problem, z0, cap, budget),
    }
}

/// Runs `method` from each start (one parallel round, each within what is left of the
/// budget) and merges the runs in order; true when interrupted.
pub fn round<P: Objective>(
    method: Local,
    problem: &P,
    starts: &[Vec<f64>],
    cap: u64,
    budget: &Budget,
    tracker: &mut Tracker,
) -> bool {
    let remaining = tracker.remaining();
    let runs: Vec<LocalRun> = starts
        .par_iter()
        .enumerate()
        .map(|(i, z)| {
            let c = cap.min(remaining.saturating_sub(i as u64 * cap)).max(1);
            local(method, problem, z, c, budget)
        })
        .collect();
    let mut interrupted = false;
    for r in &runs {
        tracker.absorb(r);
        interrupted |= r.interrupted;
    }
    tracker.report();
    interrupted
}

/// Multi-start `method`: the problem's design first, then Latin-hypercube starts, until
/// `settings.starts` starts have run (0: until the budget is spent).
pub fn run<P: Objective>(
    method: Local,
    problem: &P,
    settings: &Settings,
    budget: &Budget,
    tracker: &mut Tracker,
) -> StopReason {
    let (lo, hi) = problem.bounds();
    let (tlo, thi) = problem.start_box();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let cap = if settings.starts == 0 {
        START_CAP
    } else {
        (budget.max_evaluations / settings.starts as u64).clamp(20, 5 * START_CAP)
    };
    let mut started = 0;
    while settings.starts == 0 || started < settings.starts {
        if let Some(s) = tracker.should_stop() {
            return s;
        }
        let size = if settings.starts == 0 {
            ROUND
        } else {
            ROUND.min(settings.starts - started)
        };
        let mut starts = sampling::latin_hypercube(size / 2 + size % 2, &tlo, &thi, &mut rng);
        starts.extend(sampling::latin_hypercube(size / 2, &lo, &hi, &mut rng));
        if started == 0 {
            starts[0] = problem.initial();
        }
        started += size;
        if round(method, problem, &starts, cap, budget, tracker) {
            return StopReason::Interrupted;
        }
    }
    tracker.should_stop().unwrap_or(StopReason::Converged)
}

/// Polishes `members` (best first; near-duplicates skipped) with `method` until the budget.
pub fn polish<P: Objective>(
    method: Local,
    problem: &P,
    members: &[Vec<f64>],
    budget: &Budget,
    tracker: &mut Tracker,
) -> StopReason {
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
            return s;
        }
        let starts: Vec<Vec<f64>> = group.iter().map(|z| (*z).clone()).collect();
        if round(method, problem, &starts, START_CAP, budget, tracker) {
            return StopReason::Interrupted;
        }
    }
    tracker.should_stop().unwrap_or(StopReason::Converged)
}
