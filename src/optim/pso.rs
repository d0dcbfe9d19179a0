//! Particle swarm (argmin), derivative-free and global. argmin's swarm clamps particles to
//! the bounds; its generator is seeded, and each iteration's positions are evaluated as one
//! parallel batch (`bulk_cost`), so results do not depend on the thread count.

use std::cell::RefCell;

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::{Objective, Settings, StopReason, Tracker, Workers};

struct Swarm<'p, 't, 'b, P: Objective> {
    workers: Workers<'p, P>,
    tracker: RefCell<&'t mut Tracker<'b>>,
    share: u64,
    stop: RefCell<Option<StopReason>>,
}

impl<P: Objective> CostFunction for &Swarm<'_, '_, '_, P> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.bulk_cost(&[z.clone()])?[0])
    }

    fn bulk_cost<Q>(&self, params: &[Q]) -> Result<Vec<f64>, Error>
    where
        Q: std::borrow::Borrow<Vec<f64>>,
    {
        let mut tracker = self.tracker.borrow_mut();
        if let Some(s) = tracker.should_stop() {
            *self.stop.borrow_mut() = Some(s);
            return Err(Error::msg("stop"));
        }
        if tracker.evaluations >= self.share {
            *self.stop.borrow_mut() = Some(StopReason::EvaluationBudget);
            return Err(Error::msg("share used"));
        }
        let zs: Vec<Vec<f64>> = params.iter().map(|p| p.borrow().clone()).collect();
        let fs = self.workers.values(&zs);
        for (z, &f) in zs.iter().zip(&fs) {
            tracker.record(z, f, false);
        }
        tracker.report();
        Ok(fs)
    }
}

/// Runs the swarm until `share` evaluations of the tracker are used; returns why it stopped
/// and the best design (argmin keeps the particles to itself).
pub fn run<P: Objective>(
    problem: &P,
    settings: &Settings,
    share: u64,
    tracker: &mut Tracker,
) -> (StopReason, Vec<Vec<f64>>) {
    let n = problem.dim();
    let particles = if settings.population > 0 {
        settings.population.max(4)
    } else {
        (10 * n).clamp(30, 200)
    };
    let bounds = problem.bounds();
    let swarm = Swarm {
        workers: Workers::new(problem),
        tracker: RefCell::new(tracker),
        share,
        stop: RefCell::new(None),
    };
    let solver = ParticleSwarm::new(bounds, particles)
        .with_rng_generator(ChaCha8Rng::seed_from_u64(settings.seed));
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
