//! Every generic solution of a parametrized family by monodromy: the known solutions at base
//! parameters p0 are carried around loops p0 -> p1 -> p2 -> p0 through random complex
//! parameters; a loop permutes the solutions (the monodromy group of an irreducible family
//! acts transitively), so endpoints not known before are new solutions. Loops repeat until
//! the count reaches a target or stops growing for a number of loops.
//!
//! Where the family has a symmetry (a group acting on the solutions for every parameter,
//! e.g. relabelling the two dyads of a four-bar or passing to a Roberts cognate), each
//! orbit is tracked once: a new endpoint adds its whole orbit (the closure of the generators)
//! to the known solutions and one representative to those tracked. Paths run in parallel
//! (rayon); the new solutions are taken in path order, so the result does not depend on the
//! number of threads.

use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use super::parameter::{track_segment, ParametrizedSystem};
use super::tracker::TrackSettings;
use super::C64;

/// A generator of the symmetry group: the image of solution `x` at parameters `p` (None
/// where it is not defined there, e.g. a division by zero).
pub type Action<'a> = &'a (dyn Fn(&[C64], &[C64]) -> Option<Vec<C64>> + Sync);

/// Settings of [`monodromy_solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonodromySettings {
    /// Seed of the loops' parameters.
    pub seed: u64,
    /// The step control.
    pub track: TrackSettings,
    /// Stop when this many orbits are known (None: only by the stall rule).
    pub target: Option<usize>,
    /// Stop after this many loops in a row found nothing new.
    pub stall_loops: usize,
    /// Stop after this many loops.
    pub max_loops: usize,
    /// Two solutions are the same where they differ by at most this times 1 + |x|
    /// (infinity norms).
    pub same: f64,
    /// An endpoint is taken where the last refining Newton step is below this relative to
    /// |z| (Newton's method converged: a nonsingular solution, however far from the origin and
    /// so however large its condition number).
    pub converged: f64,
}

impl Default for MonodromySettings {
    fn default() -> Self {
        MonodromySettings {
            seed: 1,
            track: TrackSettings::default(),
            target: None,
            stall_loops: 5,
            max_loops: 1000,
            same: 1e-8,
            converged: 1e-10,
        }
    }
}

/// What a monodromy solve found.
#[derive(Debug, Clone, PartialEq)]
pub struct Monodromy {
    /// The base parameters.
    pub parameters: Vec<C64>,
    /// One solution of each orbit, in the order found.
    pub solutions: Vec<Vec<C64>>,
    /// The number of solutions in all the orbits.
    pub orbit_solutions: usize,
    /// Loops run.
    pub loops: usize,
    /// Paths tracked around loops.
    pub paths: usize,
    /// Of those, given up (or ended at a singular point).
    pub failed: usize,
    /// Why it stopped.
    pub stopped: Stop,
}

/// Why a monodromy solve stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The target count was reached.
    Target,
    /// `stall_loops` loops in a row found nothing new.
    Stalled,
    /// `max_loops` loops ran.
    MaxLoops,
}

/// A set of points of C^n with look-up to a relative tolerance: kept sorted by a random real
/// projection, so a look-up compares only the points whose projections are near.
pub(crate) struct PointSet {
    weights: Vec<f64>,
    keys: Vec<(f64, usize)>,
    points: Vec<Vec<C64>>,
    tags: Vec<usize>,
    same: f64,
}

fn size(x: &[C64]) -> f64 {
    x.iter().map(|c| c.norm()).fold(0.0, f64::max)
}

impl PointSet {
    /// An empty set of points of C^n; two are the same within `same` (1 + |x|).
    pub(crate) fn new(n: usize, same: f64, seed: u64) -> PointSet {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x05e7_0f90_1475);
        PointSet {
            weights: (0..2 * n).map(|_| rng.random_range(0.5..1.0)).collect(),
            keys: Vec::new(),
            points: Vec::new(),
            tags: Vec::new(),
            same,
        }
    }

    fn key(&self, x: &[C64]) -> f64 {
        x.iter()
            .enumerate()
            .map(|(i, c)| self.weights[2 * i] * c.re + self.weights[2 * i + 1] * c.im)
            .sum()
    }

    /// Whether a point within the tolerance of `x` is in the set.
    pub(crate) fn contains(&self, x: &[C64]) -> bool {
        self.find(x).is_some()
    }

    /// The tag of a point within the tolerance of `x`, if one is in the set.
    pub(crate) fn find(&self, x: &[C64]) -> Option<usize> {
        let tol = self.same * (1.0 + size(x));
        // |key(x) - key(y)| <= sum of the weights (<= 1 each) times |x - y|_inf.
        let reach = tol * self.weights.len() as f64;
        let k = self.key(x);
        let lo = self.keys.partition_point(|e| e.0 < k - reach);
        self.keys[lo..]
            .iter()
            .take_while(|e| e.0 <= k + reach)
            .find(|e| {
                let y = &self.points[e.1];
                x.iter().zip(y).all(|(a, b)| (a - b).norm() <= tol)
            })
            .map(|e| self.tags[e.1])
    }

    /// Adds `x` (whether or not it is there), tagged by its index.
    pub(crate) fn insert(&mut self, x: Vec<C64>) {
        self.insert_tagged(x, self.points.len());
    }

    /// Adds `x` with `tag`.
    pub(crate) fn insert_tagged(&mut self, x: Vec<C64>, tag: usize) {
        let k = self.key(&x);
        let at = self.keys.partition_point(|e| e.0 < k);
        self.keys.insert(at, (k, self.points.len()));
        self.points.push(x);
        self.tags.push(tag);
    }

    /// The number of points.
    pub(crate) fn len(&self) -> usize {
        self.points.len()
    }
}

/// The orbit of `x` under the group the `actions` generate (at most `limit` points; `x`
/// first), each point's image under each generator taken until nothing is new.
pub fn orbit(x: &[C64], p: &[C64], actions: &[Action], same: f64, limit: usize) -> Vec<Vec<C64>> {
    let mut set = PointSet::new(x.len(), same, 7);
    set.insert(x.to_vec());
    let mut out = vec![x.to_vec()];
    let mut next = 0;
    while next < out.len() && out.len() < limit {
        let y = out[next].clone();
        next += 1;
        for act in actions {
            if let Some(z) = act(&y, p) {
                let finite = z.iter().all(|c| c.re.is_finite() && c.im.is_finite());
                if finite && z.len() == x.len() && !set.contains(&z) {
                    set.insert(z.clone());
                    out.push(z);
                }
            }
        }
    }
    out
}

/// Every solution of F(.; p0) that monodromy reaches from `start` (solutions at `p0`), one
/// per orbit of the group the `actions` generate.
pub fn monodromy_solve<S: ParametrizedSystem>(
    system: &S,
    p0: &[C64],
    start: &[Vec<C64>],
    actions: &[Action],
    settings: &MonodromySettings,
) -> Monodromy {
    let n = system.unknowns();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(settings.seed);
    let mut known = PointSet::new(n, settings.same, settings.seed);
    let mut reps: Vec<Vec<C64>> = Vec::new();
    let add = |x: &[C64], known: &mut PointSet, reps: &mut Vec<Vec<C64>>| {
        if known.contains(x) {
            return;
        }
        for y in orbit(x, p0, actions, settings.same, 1 << 16) {
            if !known.contains(&y) {
                known.insert(y);
            }
        }
        reps.push(x.to_vec());
    };
    for x in start.iter().filter(|x| x.len() == n) {
        add(x, &mut known, &mut reps);
    }
    let scale = p0.iter().map(|c| c.norm()).sum::<f64>() / p0.len().max(1) as f64;
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let (mut loops, mut paths, mut failed, mut stall) = (0, 0, 0, 0);
    let stopped = loop {
        if settings.target.is_some_and(|t| reps.len() >= t) {
            break Stop::Target;
        }
        if stall >= settings.stall_loops {
            break Stop::Stalled;
        }
        if loops >= settings.max_loops || reps.is_empty() {
            break Stop::MaxLoops;
        }
        let mut point = || -> Vec<C64> {
            (0..p0.len())
                .map(|_| C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * scale)
                .collect()
        };
        let (p1, p2) = (point(), point());
        let legs: [(&[C64], &[C64]); 3] = [(p0, &p1), (&p1, &p2), (&p2, p0)];
        let ends: Vec<Option<Vec<C64>>> = reps
            .par_iter()
            .map(|x| {
                let mut x = x.clone();
                for (k, (from, to)) in legs.iter().enumerate() {
                    let end = track_segment(system, &x, from, to, &settings.track, k == 2);
                    x = end.x?;
                    if k == 2 && end.newton_step > settings.converged {
                        return None;
                    }
                }
                Some(x)
            })
            .collect();
        loops += 1;
        paths += ends.len();
        let before = reps.len();
        for end in ends {
            match end {
                Some(x) => add(&x, &mut known, &mut reps),
                None => failed += 1,
            }
        }
        stall = if reps.len() > before { 0 } else { stall + 1 };
    };
    Monodromy {
        parameters: p0.to_vec(),
        orbit_solutions: known.len(),
        solutions: reps,
        loops,
        paths,
        failed,
        stopped,
    }
}
