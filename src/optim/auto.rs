//! `auto`: a strategy that uses the problem's structure and stops when the answer is
//! confirmed.
//!
//! 0. **The problem's own design** gets a full local solve first (SQP finished by
//!    Levenberg-Marquardt): the designer's start, often near a solution.
//! 1. **Exploration**: a Latin-hypercube sample of the box (half in the problem's start box,
//!    half over the bounds, the problem's own design and its exact starts, the
//!    [`OptimizationProblem::seeds`]), evaluated as one parallel batch and ranked by F.
//! 2. **Raced local solves** on the residual vector of F (every problem of this crate is a sum
//!    of squares, where Gauss-Newton steps converge fast, quadratically at a zero residual),
//!    from the best samples, in races of `race_width` starts: each stage gives the runs still
//!    in the race a larger share of evaluations (`probe`, then 4 `probe`, then `start_cap`);
//!    the better half goes on after the first stage, the best one after the second (with any
//!    run at least as good as the best minimum so far); a run that converges leaves the race
//!    with its minimum. The first two stages are Levenberg-Marquardt (cheap steps), the last
//!    SQP, a Gauss-Newton trust region whose quadratic programs keep the bounds and the
//!    linearised constraints, which converges in far fewer evaluations on the knee problems,
//!    finished by a short Levenberg-Marquardt run (4 `probe`), which converges quadratically
//!    where the residual vanishes, beyond the accuracy of SQP's quadratic programs. A sample used up, the next race starts from the next best; when all are used,
//!    a new sample is drawn.
//! 3. **Stopping rule**: the run stops when the Bayesian estimate of Boender and Rinnooy Kan
//!    says no minimum is left unseen (the expected number of minima, w (n - 1) / (n - w - 2)
//!    after n runs in w minima, rounds to w; see [`super::Coverage`]) and the best minimum has
//!    been found by `confirmations` converged starts (`converged`), when the best value has
//!    not improved over the last `stall_share` of the evaluations made (`stalled`), or at the
//!    budget, the time limit, the target or an interrupt; the budget and the time limit are
//!    upper bounds. With constraints, a tenth of the budget (at most `start_cap`) is kept for
//!    the polish.
//! 4. **Constrained polish**: with constraints g <= 0, SQP from the best design, whose last
//!    iterate holds the linearised constraints; it replaces the best design when it is feasible
//!    (max g within [`Constrained::feasibility_tolerance`]) and the best one is not, or when it
//!    is feasible and no worse. It uses what is left of the budget, and does not run after an
//!    interrupt or the time limit (the report then says which constraints are broken).
//!
//! Minima are told apart by value (relative 1e-6, absolute `basin_floor`), so a design and
//! its relabelings count once; the distinct minima with their counts are the run's `basins`.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::budget::Basin;
use super::settings::AutoSettings;
use super::{
    local, sampling, Budget, Constrained, Cost, Local, LocalRun, OptimizationProblem, Penalized,
    Settings, StopReason, Tracker, Workers,
};

/// Runs `auto`; returns why it stopped.
pub(super) fn run<P: OptimizationProblem>(
    problem: &P,
    settings: &Settings,
    budget: &Budget,
    tracker: &mut Tracker,
) -> StopReason {
    let a = &settings.auto;
    let n = problem.dim();
    let (lo, hi) = problem.bounds();
    let (tlo, thi) = problem.start_box();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let workers = Workers::stopping(problem, budget);
    let sample_size = (a.samples_per_variable * n).clamp(32, 4096);
    let mut queue: Vec<Vec<f64>> = Vec::new();
    let mut first_sample = true;
    if let Some(s) = own_design(problem, settings, budget, tracker) {
        return s;
    }
    let mut last_improvement = (tracker.evaluations, tracker.best_f);
    // With constraints, the polish keeps a tenth of the budget (at most `start_cap`): an answer
    // must be feasible, and the races' penalized best rarely is to 1e-9.
    let reserve = if problem.evaluator().n_constraints() > 0 {
        (budget.max_evaluations / 10).min(a.start_cap)
    } else {
        0
    };
    let stop = loop {
        if let Some(s) = tracker.should_stop() {
            break s;
        }
        if tracker.remaining() <= reserve {
            break StopReason::EvaluationBudget;
        }
        if queue.is_empty() {
            // Exploration: a new sample, ranked by F.
            let mut zs = sampling::latin_hypercube(sample_size / 2, &tlo, &thi, &mut rng);
            zs.extend(sampling::latin_hypercube(
                sample_size - sample_size / 2,
                &lo,
                &hi,
                &mut rng,
            ));
            if first_sample {
                zs[0] = problem.initial();
                // The problem's exact starts next to its own design.
                if a.exact_starts {
                    for (k, z) in problem.seeds().into_iter().enumerate() {
                        if k + 1 < zs.len() && z.len() == n {
                            zs[k + 1] = z;
                        }
                    }
                }
                first_sample = false;
            }
            let take = (tracker.remaining().saturating_sub(reserve) as usize).min(zs.len());
            zs.truncate(take);
            let fs = workers.values(&zs);
            tracker.record_batch(&zs, &fs);
            // Only evaluated samples start races (a stopped batch leaves some unevaluated).
            let mut order: Vec<(usize, f64)> = fs
                .iter()
                .enumerate()
                .filter_map(|(i, f)| f.map(|f| (i, f)))
                .collect();
            order.sort_by(|a, b| b.1.total_cmp(&a.1));
            // Best last, so that `pop` takes the best.
            queue = order.into_iter().map(|(i, _)| zs[i].clone()).collect();
            continue;
        }
        let width = a.race_width.min(queue.len());
        let starts: Vec<Vec<f64>> = (0..width).filter_map(|_| queue.pop()).collect();
        if let Some(s) = race(problem, settings, budget, tracker, starts, reserve) {
            break s;
        }
        if tracker.best_f < last_improvement.1 - a.improvement * last_improvement.1.abs() {
            last_improvement = (tracker.evaluations, tracker.best_f);
        }
        // Stop by evidence: Boender and Rinnooy Kan's rule says no minimum is left unseen,
        // and the best minimum was found by `confirmations` runs.
        if let Some(best) = tracker.basins.first() {
            if best.count >= a.confirmations as u64
                && best.objective <= tracker.best_f
                && super::Coverage::of(&tracker.basins).confident()
            {
                break StopReason::Confident;
            }
        }
        let since = tracker.evaluations - last_improvement.0;
        if since as f64 >= a.stall_share * tracker.evaluations as f64
            && tracker.local_stops.values().sum::<u64>() >= 2 * a.race_width as u64
        {
            break StopReason::Stalled;
        }
    };
    // The polish stays within the budget: not after an interrupt, the time limit or the last
    // evaluation.
    if !matches!(stop, StopReason::Interrupted | StopReason::TimeBudget) && tracker.remaining() > 0
    {
        polish(problem, settings, budget, tracker);
    }
    stop
}

/// The problem's own design gets a full local solve before any race (SQP finished by
/// Levenberg-Marquardt, as a race's last stage, with `start_cap` evaluations): a start the
/// designer chose, often near a solution where it does not yet assemble, which the races'
/// probes could lose to better-ranked samples. Some(reason) when the run must stop.
fn own_design<P: OptimizationProblem>(
    problem: &P,
    settings: &Settings,
    budget: &Budget,
    tracker: &mut Tracker,
) -> Option<StopReason> {
    let a = &settings.auto;
    let cap = a.start_cap.min(tracker.remaining());
    if let Some(s) = tracker.should_stop() {
        return Some(s);
    }
    if cap == 0 {
        return None;
    }
    let finish = (4 * a.probe).min(cap / 4);
    let r = sqp_finished(
        problem,
        settings,
        &problem.initial(),
        cap - finish,
        finish,
        budget,
    );
    tracker.absorb(&r);
    if r.stop == StopReason::Interrupted {
        return Some(StopReason::Interrupted);
    }
    if r.stop.converged() {
        note_minimum(settings, tracker, &r);
    }
    tracker.report();
    None
}

/// SQP from `z` with `cap` evaluations, then Levenberg-Marquardt with `finish` from its best:
/// SQP's steps are as accurate as its quadratic programs (about 1e-8 relative), and
/// Levenberg-Marquardt finishes quadratically at a zero residual.
fn sqp_finished<P: OptimizationProblem>(
    problem: &P,
    settings: &Settings,
    z: &[f64],
    cap: u64,
    finish: u64,
    budget: &Budget,
) -> LocalRun {
    let r = local::run(Local::Sqp, problem, settings, z, cap, budget);
    if r.stop == StopReason::Interrupted || finish == 0 {
        return r;
    }
    let polish = local::run(Local::Lm, problem, settings, &r.best_z, finish, budget);
    chain(r, polish)
}

/// The local method of each stage of a race.
const METHODS: [Local; 3] = [Local::Lm, Local::Lm, Local::Sqp];

/// One race of local solves from `starts`; Some(reason) if the run must stop.
fn race<P: OptimizationProblem>(
    problem: &P,
    settings: &Settings,
    budget: &Budget,
    tracker: &mut Tracker,
    starts: Vec<Vec<f64>>,
    reserve: u64,
) -> Option<StopReason> {
    let a = &settings.auto;
    let caps = [a.probe, 4 * a.probe, a.start_cap];
    let mut runners: Vec<Vec<f64>> = starts;
    for (stage, &cap) in caps.iter().enumerate() {
        if let Some(s) = tracker.should_stop() {
            return Some(s);
        }
        let remaining = tracker.remaining().saturating_sub(reserve);
        if remaining == 0 {
            return None;
        }
        // Each runner's cap, within what is left of the budget (fewer runners where less
        // than one evaluation each is left).
        runners.truncate(remaining.min(runners.len() as u64) as usize);
        let width = runners.len() as u64;
        let share = remaining / width.max(1);
        // Where the budget limits the stage, SQP and its finish share what is left.
        let limited = share < cap + 4 * a.probe;
        let cap = cap.min(share);
        let runs: Vec<LocalRun> = runners
            .par_iter()
            .with_max_len(1)
            .map(|z| {
                if METHODS[stage] != Local::Sqp {
                    return local::run(METHODS[stage], problem, settings, z, cap, budget);
                }
                let finish = (4 * a.probe).min(cap / 4);
                let sqp_cap = if limited { cap - finish } else { cap };
                sqp_finished(problem, settings, z, sqp_cap, finish, budget)
            })
            .collect();
        let last = stage + 1 == caps.len();
        let mut going: Vec<(f64, Vec<f64>)> = Vec::new();
        for r in &runs {
            if r.stop == StopReason::Interrupted {
                tracker.absorb(r);
                return Some(StopReason::Interrupted);
            }
            // A probe that ran out of its stage's share is still racing: its counters go to
            // the tracker, but not its stop reason, unless it is the last stage.
            let finished = r.stop != StopReason::EvaluationCap || last;
            if finished {
                tracker.absorb(r);
                if r.stop.converged() {
                    note_minimum(settings, tracker, r);
                }
            } else {
                tracker.absorb_progress(r);
                going.push((r.best_f, r.best_z.clone()));
            }
        }
        tracker.report();
        if going.is_empty() {
            return None;
        }
        going.sort_by(|x, y| x.0.total_cmp(&y.0));
        let best_minimum = tracker
            .basins
            .first()
            .map_or(f64::INFINITY, |b| b.objective);
        // Half the runners go on after the first stage, the best one after the second.
        let keep = if stage == 0 {
            going.len().div_ceil(2)
        } else {
            1
        };
        runners = going
            .into_iter()
            .enumerate()
            .filter(|(i, (f, _))| *i < keep || *f <= best_minimum)
            .map(|(_, (_, z))| z)
            .collect();
    }
    None
}

/// Run `first` followed by `then` from its best design, as one run: counters and history in
/// sequence, the better best design, `first`'s stop reason unless `then` was interrupted.
fn chain(first: LocalRun, then: LocalRun) -> LocalRun {
    let mut r = first;
    let base = r.evaluations;
    r.evaluations += then.evaluations;
    r.gradients += then.gradients;
    for &(e, f) in &then.history {
        if r.history.last().is_none_or(|&(_, b)| f < b) {
            r.history.push((base + e, f));
        }
    }
    if then.best_f < r.best_f {
        r.best_f = then.best_f;
        r.best_z = then.best_z;
        r.last_z = then.last_z;
    }
    if then.stop == StopReason::Interrupted {
        r.stop = StopReason::Interrupted;
    }
    r
}

/// Files a finished run's end point under its basin.
fn note_minimum(settings: &Settings, tracker: &mut Tracker, r: &LocalRun) {
    let floor = settings.auto.basin_floor;
    // One minimum by value: the same design and its relabelings (two links of the same role
    // swapped, the same linkage with its initial pose elsewhere on its motion) reach the same
    // objective, while distinct minima with objectives within 1e-6 of each other are as good
    // as one for the answer.
    let same = |b: &Basin| {
        (b.objective - r.best_f).abs() <= 1e-6 * b.objective.abs().max(r.best_f.abs()) + floor
    };
    match tracker.basins.iter_mut().find(|b| same(b)) {
        Some(b) => {
            b.count += 1;
            if r.best_f < b.objective {
                b.objective = r.best_f;
                b.design.copy_from_slice(&r.best_z);
            }
        }
        None => tracker.basins.push(Basin {
            objective: r.best_f,
            count: 1,
            design: r.best_z.clone(),
        }),
    }
    tracker
        .basins
        .sort_by(|x, y| x.objective.total_cmp(&y.objective));
}

/// Largest constraint value at `z` (-inf without constraints).
pub(crate) fn max_violation<E: Constrained>(ev: &mut E, z: &[f64]) -> f64 {
    let nc = ev.n_constraints();
    if nc == 0 {
        return f64::NEG_INFINITY;
    }
    let (mut g, mut jac) = (vec![0.0; nc], vec![0.0; nc * z.len()]);
    ev.constraints(z, &mut g, &mut jac);
    g.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// SQP from the best design and, where that is not feasible, from the best designs of the
/// other distinct minima too (up to `race_width` starts in all, in parallel): the penalized
/// minima lie just outside the feasible set, and the one nearest a feasible design is not
/// always the best by F. The best feasible last iterate replaces the best design when that
/// is not feasible, or when it is no worse.
fn polish<P: OptimizationProblem>(
    problem: &P,
    settings: &Settings,
    budget: &Budget,
    tracker: &mut Tracker,
) {
    let mut ev = problem.evaluator();
    if ev.n_constraints() == 0 {
        return;
    }
    let best = tracker.best_z.clone();
    let best_feasible = super::is_feasible(&mut ev, &best);
    let mut starts = vec![best.clone()];
    // Where the best design is not feasible, the other minima are starts too.
    for b in tracker.basins.iter().filter(|_| !best_feasible) {
        if starts.len() >= settings.auto.race_width {
            break;
        }
        if !starts.contains(&b.design) {
            starts.push(b.design.clone());
        }
    }
    let share = tracker.remaining() / starts.len() as u64;
    let cap = settings.auto.start_cap.min(share);
    if cap == 0 {
        return;
    }
    let runs: Vec<LocalRun> = starts
        .par_iter()
        .with_max_len(1)
        .map(|z| local::run(Local::Sqp, problem, settings, z, cap, budget))
        .collect();
    let mut found: Option<(f64, Vec<f64>)> = None;
    for r in &runs {
        tracker.absorb(r);
        if super::is_feasible(&mut ev, &r.last_z) {
            let f = Penalized(problem.evaluator()).cost(&r.last_z);
            if found.as_ref().is_none_or(|(b, _)| f < *b) {
                found = Some((f, r.last_z.clone()));
            }
        }
    }
    if let Some((f, z)) = found {
        if !best_feasible || f <= tracker.best_f {
            tracker.replace_best(&z, f);
        }
    }
}

impl AutoSettings {
    /// Budget the CLI gives `auto` when none is named: an upper bound, the stopping rule ends
    /// the run sooner.
    pub const DEFAULT_BUDGET: u64 = 75_000;
}
