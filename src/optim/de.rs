//! Differential evolution, current-to-pbest/1/bin with dithered F, and the hybrid with an
//! L-BFGS polish of its best designs.
//!
//! Each generation's trial vectors are drawn sequentially from the seeded generator, then
//! evaluated as one parallel batch, so the result does not depend on the thread count.
//! Mutant v = x_i + F (x_pbest - x_i) + F (x_r1 - x_r2), x_pbest one of the best 10 %; binomial
//! crossover with CR = 0.9; a coordinate leaving the box is put halfway between its parent and
//! the violated bound.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{lbfgs, sampling, Budget, OptimResult, Settings, StopReason, Tracker};
use crate::synthesis::batch;
use crate::synthesis::SynthesisProblem;

/// Share of the budget the hybrid keeps for polishing its best members with L-BFGS.
pub const POLISH_SHARE: f64 = 0.5;

pub fn run(
    problem: &SynthesisProblem,
    settings: &Settings,
    budget: &Budget,
    progress: Option<&(dyn Fn(u64, f64) + Sync)>,
    polish: bool,
) -> OptimResult {
    let n = problem.n();
    let mut tracker = Tracker::new(budget, n, progress);
    let (lo, hi) = problem.bounds();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let np = if settings.population > 0 {
        settings.population
    } else {
        (10 * n).clamp(30, 200)
    };
    let de_budget = if polish {
        ((1.0 - POLISH_SHARE) * budget.max_evaluations as f64) as u64
    } else {
        budget.max_evaluations
    };

    // Half the population near the targets, half over the whole box, and the file's design.
    let (tlo, thi) = problem.target_box();
    let mut pop = sampling::latin_hypercube(np / 2, &tlo, &thi, &mut rng);
    pop.extend(sampling::latin_hypercube(np - np / 2, &lo, &hi, &mut rng));
    pop[0] = problem.initial_design();
    let mut fit = batch::objectives(problem, &pop);
    for (z, &f) in pop.iter().zip(&fit) {
        tracker.record(z, f, false);
    }
    let mut stop = StopReason::EvaluationBudget;
    let mut order: Vec<usize> = (0..np).collect();
    loop {
        if let Some(s) = tracker.should_stop() {
            stop = s;
            break;
        }
        if tracker.evaluations >= de_budget {
            break;
        }
        order.sort_by(|&a, &b| fit[a].total_cmp(&fit[b]));
        let top = ((np as f64 * 0.1).ceil() as usize).max(2);
        let take = ((de_budget - tracker.evaluations) as usize).min(np);
        let trials: Vec<Vec<f64>> = (0..take)
            .map(|i| {
                let f = rng.random_range(0.4..0.9);
                let pbest = order[rng.random_range(0..top)];
                let (mut r1, mut r2);
                loop {
                    r1 = rng.random_range(0..np);
                    if r1 != i {
                        break;
                    }
                }
                loop {
                    r2 = rng.random_range(0..np);
                    if r2 != i && r2 != r1 {
                        break;
                    }
                }
                let jrand = rng.random_range(0..n);
                (0..n)
                    .map(|j| {
                        let x = pop[i][j];
                        if j == jrand || rng.random::<f64>() < 0.9 {
                            let v = x + f * (pop[pbest][j] - x) + f * (pop[r1][j] - pop[r2][j]);
                            if v < lo[j] {
                                0.5 * (x + lo[j])
                            } else if v > hi[j] {
                                0.5 * (x + hi[j])
                            } else {
                                v
                            }
                        } else {
                            x
                        }
                    })
                    .collect()
            })
            .collect();
        let tf = batch::objectives(problem, &trials);
        for (i, (z, f)) in trials.into_iter().zip(tf).enumerate() {
            tracker.record(&z, f, false);
            if f <= fit[i] {
                pop[i] = z;
                fit[i] = f;
            }
        }
    }
    if polish
        && !matches!(
            stop,
            StopReason::Interrupted | StopReason::TargetReached | StopReason::TimeBudget
        )
    {
        // Polish the best distinct members, best first, in parallel rounds until the budget.
        order.sort_by(|&a, &b| fit[a].total_cmp(&fit[b]));
        let mut chosen: Vec<usize> = Vec::new();
        for &i in &order {
            let distinct = chosen.iter().all(|&c| {
                pop[c]
                    .iter()
                    .zip(&pop[i])
                    .any(|(a, b)| (a - b).abs() > 1e-6 * (1.0 + a.abs()))
            });
            if distinct {
                chosen.push(i);
            }
        }
        stop = StopReason::Converged;
        for group in chosen.chunks(lbfgs::ROUND) {
            if tracker.should_stop().is_some() {
                break;
            }
            let starts: Vec<Vec<f64>> = group.iter().map(|&i| pop[i].clone()).collect();
            if lbfgs::round(problem, &starts, lbfgs::START_CAP, budget, &mut tracker) {
                break;
            }
        }
        stop = tracker.should_stop().unwrap_or(stop);
    }
    tracker.finish(if polish { "de-lbfgs" } else { "de" }, stop)
}
