//! Particle swarm (argmin), derivative-free and global. argmin's swarm clamps particles to
//! the bounds; its generator is seeded, and each iteration's positions are evaluated as one
//! parallel batch (`bulk_cost`), so results do not depend on the thread count.

use std::cell::RefCell;

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::optim::budget::Exhausted;
use crate::optim::settings::PsoSettings;
use crate::optim::{OptimizationProblem, StopReason, Tracker, Workers};

struct Swarm<'p, 't, 'b, P: OptimizationProblem> {
    workers: Workers<'p, P>,
    tracker: RefCell<&'t mut Tracker<'b>>,
    share: u64,
    stop: RefCell<Option<StopReason>>,
}

impl<P: OptimizationProblem> CostFunction for &Swarm<'_, '_, '_, P> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.bulk_cost(std::slice::from_ref(z))?[0])
    }

    fn bulk_cost<Q>(&self, params: &[Q]) -> Result<Vec<f64>, Error>
    where
        Q: std::borrow::Borrow<Vec<f64>>,
    {
        // argmin's swarm has no budget of its own: a batch beyond the run's limits answers
        // the typed error `Exhausted`, which ends argmin's run; `stop` keeps the reason.
        let mut tracker = self.tracker.borrow_mut();
        let stop = tracker.should_stop().or_else(|| {
            (tracker.evaluations >= self.share).then_some(StopReason::EvaluationBudget)
        });
        if let Some(s) = stop {
            *self.stop.borrow_mut() = Some(s);
            return Err(Exhausted(s).into());
        }
        // A batch larger than what the budget has left is evaluated up to the budget, then
        // the run ends: the budget is an upper bound.
        let room = (self.share - tracker.evaluations).min(tracker.remaining()) as usize;
        let zs: Vec<Vec<f64>> = params
            .iter()
            .take(room)
            .map(|p| p.borrow().clone())
            .collect();
        let values = self.workers.values(&zs);
        tracker.record_batch(&zs, &values);
        if zs.len() < params.len() {
            *self.stop.borrow_mut() = Some(StopReason::EvaluationBudget);
            return Err(Exhausted(StopReason::EvaluationBudget).into());
        }
        // A batch the interrupt or the clock cut short ends the run.
        values
            .into_iter()
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| {
                let s = tracker.should_stop().unwrap_or(StopReason::Interrupted);
                *self.stop.borrow_mut() = Some(s);
                Exhausted(s).into()
            })
    }
}

/// Runs the swarm until `share` evaluations of the tracker are used; returns why it stopped
/// and the best design (argmin keeps the particles to itself).
pub(super) fn run<P: OptimizationProblem>(
    problem: &P,
    settings: &PsoSettings,
    seed: u64,
    share: u64,
    tracker: &mut Tracker,
) -> (StopReason, Vec<Vec<f64>>) {
    let n = problem.dim();
    let particles = super::population(settings.particles, (10 * n).clamp(30, 200));
    let bounds = problem.bounds();
    let budget = tracker.budget;
    let swarm = Swarm {
        workers: Workers::stopping(problem, budget),
        tracker: RefCell::new(tracker),
        share,
        stop: RefCell::new(None),
    };
    let solver = || -> Result<_, Error> {
        let mut s = ParticleSwarm::new(bounds, particles)
            .with_rng_generator(ChaCha8Rng::seed_from_u64(seed));
        if let Some(w) = settings.inertia {
            s = s.with_inertia_factor(w)?;
        }
        if let Some(c) = settings.cognitive {
            s = s.with_cognitive_factor(c)?;
        }
        if let Some(c) = settings.social {
            s = s.with_social_factor(c)?;
        }
        Ok(s)
    };
    let Ok(solver) = solver() else {
        // Validated settings are accepted by argmin; this is a safeguard.
        return (
            StopReason::SolverFailed,
            vec![swarm.tracker.into_inner().best_z.clone()],
        );
    };
    let iters = share / particles as u64 + 1;
    let result = Executor::new(&swarm, solver)
        .configure(|s| s.max_iters(iters))
        .run();
    let stop = swarm.stop.borrow().unwrap_or(StopReason::EvaluationBudget);
    let best = match &result {
        Ok(r) => r.state().get_best_param().map(|p| p.position.clone()),
        Err(_) => None,
    };
    let tracker = swarm.tracker.into_inner();
    let mut members = vec![tracker.best_z.clone()];
    members.extend(best);
    (stop, members)
}
