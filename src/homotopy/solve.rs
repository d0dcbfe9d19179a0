//! Every isolated solution of a square polynomial system by the total-degree homotopy: the
//! prod d_i paths tracked in parallel, their endpoints refined and classified, duplicates
//! (two paths at one nonsingular solution: a path jumped) counted.

use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use super::certify::{alpha_test_with, bombieri_weyl, Certificate};
use super::endgame::{cauchy_endgame, EndgameSettings};
use super::polynomial::PolynomialSystem;
use super::tracker::{
    refine, refine_converged, track_route, CoefficientHomotopy, Homotopy, PathEnd, Route,
    TotalDegreeHomotopy, TrackSettings,
};
use super::C64;

/// Settings of [`solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveSettings {
    /// Seed of gamma and the projective chart.
    pub seed: u64,
    /// The step control.
    pub track: TrackSettings,
    /// At most this many paths (the Bezout number must not exceed it).
    pub max_paths: u64,
    /// An endpoint with |z_0| / |z| below this is at infinity.
    pub infinity: f64,
    /// A finite endpoint whose Jacobian's condition number exceeds this is singular.
    pub singular_condition: f64,
    /// A finite solution is real where |Im x| <= this times (1 + |x|) (infinity norms).
    pub real_tolerance: f64,
    /// The Cauchy endgame for paths that do not end at a nonsingular solution (None: the
    /// last tracked point is classified as it is).
    pub endgame: Option<EndgameSettings>,
}

impl Default for SolveSettings {
    fn default() -> Self {
        SolveSettings {
            seed: 1,
            track: TrackSettings::default(),
            max_paths: 10_000_000,
            infinity: 1e-8,
            singular_condition: 1e10,
            real_tolerance: 1e-8,
            endgame: Some(EndgameSettings::default()),
        }
    }
}

/// Where a path ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Endpoint {
    /// A finite solution x of F.
    Finite {
        /// The solution (n entries).
        x: Vec<C64>,
        /// Its Jacobian is regular (condition number below the setting's bound).
        nonsingular: bool,
        /// The 1-norm condition number of the projective Jacobian there.
        condition: f64,
        /// |F(x)|_inf.
        residual: f64,
        /// Smale's alpha test at x (None where Df(x) is singular).
        certificate: Option<Certificate>,
        /// The winding number from the Cauchy endgame, where it ran and converged (1 at a
        /// simple root; c > 1 where c paths of one cycle meet: singular).
        winding: Option<usize>,
    },
    /// A solution at infinity (z_0 -> 0).
    AtInfinity,
    /// The path was given up at this t, away from infinity.
    Failed {
        /// Where.
        t: f64,
    },
}

/// One tracked path.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Its index among the start solutions.
    pub path: u64,
    /// Where it ended.
    pub endpoint: Endpoint,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
}

impl Solution {
    /// The finite solution, if the path ended at one.
    pub fn x(&self) -> Option<&[C64]> {
        match &self.endpoint {
            Endpoint::Finite { x, .. } => Some(x),
            _ => None,
        }
    }

    /// Whether it ended at a finite nonsingular solution.
    pub fn is_nonsingular(&self) -> bool {
        matches!(
            self.endpoint,
            Endpoint::Finite {
                nonsingular: true,
                ..
            }
        )
    }
}

/// A distinct real finite nonsingular solution: its real parts and whether it is certified.
#[derive(Debug, Clone, PartialEq)]
pub struct RealSolution {
    /// The solution (its imaginary parts below the real tolerance).
    pub x: Vec<f64>,
    /// Smale's alpha test certifies it.
    pub certified: bool,
}

impl Solutions {
    /// The distinct real nonsingular solutions in path order: |Im x| <= `tol` (1 + |x|) and
    /// none within 1e-8 (1 + |x|) of one before (infinity norms).
    pub fn real_solutions(&self, tol: f64) -> Vec<RealSolution> {
        let mut out: Vec<RealSolution> = Vec::new();
        for p in &self.paths {
            let Endpoint::Finite {
                x,
                nonsingular: true,
                certificate,
                ..
            } = &p.endpoint
            else {
                continue;
            };
            if !is_real(x, tol) {
                continue;
            }
            let size = x.iter().map(|c| c.norm()).fold(0.0, f64::max);
            let re: Vec<f64> = x.iter().map(|c| c.re).collect();
            let seen = out.iter().any(|y| {
                y.x.iter()
                    .zip(&re)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
                    <= 1e-8 * (1.0 + size)
            });
            if !seen {
                out.push(RealSolution {
                    x: re,
                    certified: certificate.is_some_and(|c| c.certified()),
                });
            }
        }
        out
    }
}

/// Every path of a solve, in path order, and the counts.
#[derive(Debug, Clone, PartialEq)]
pub struct Solutions {
    /// The paths.
    pub paths: Vec<Solution>,
    /// Paths tracked (the Bezout number of a total-degree solve, the start solutions of a
    /// parameter homotopy).
    pub bezout: u64,
    /// Paths at finite nonsingular solutions.
    pub nonsingular: usize,
    /// Paths at finite singular solutions.
    pub singular: usize,
    /// Paths at infinity.
    pub at_infinity: usize,
    /// Paths given up.
    pub failed: usize,
    /// Distinct finite nonsingular solutions (fewer than `nonsingular` where paths jumped).
    pub distinct: usize,
    /// Of those, real.
    pub real: usize,
    /// Of the distinct ones, certified by the alpha test (alpha < alpha_0).
    pub certified: usize,
}

/// Why a system was not solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// Too many paths.
    #[error("the total-degree homotopy has {bezout} paths, more than the limit of {limit}")]
    TooManyPaths {
        /// The Bezout number.
        bezout: u64,
        /// The setting.
        limit: u64,
    },
    /// The start and target systems, or the start solutions, do not fit together.
    #[error("{0}")]
    Shape(String),
}

/// A random point of the unit circle and a random complex vector, from `seed`.
fn gamma_and_chart(seed: u64, m: usize) -> (C64, Vec<C64>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let chart = (0..m)
        .map(|_| C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))
        .collect();
    (C64::new(angle.cos(), angle.sin()), chart)
}

/// Whether `x` is real to `tol`.
fn is_real(x: &[C64], tol: f64) -> bool {
    let size = x.iter().map(|c| c.norm()).fold(0.0, f64::max);
    x.iter().all(|c| c.im.abs() <= tol * (1.0 + size))
}

/// Every isolated solution of `system` by the total-degree homotopy (gamma trick, projective
/// chart), the paths in parallel on rayon's pool; the same result for any number of threads.
pub fn solve(system: &PolynomialSystem, settings: &SolveSettings) -> Result<Solutions, SolveError> {
    let bezout = system.bezout();
    if bezout > settings.max_paths {
        return Err(SolveError::TooManyPaths {
            bezout,
            limit: settings.max_paths,
        });
    }
    let n = system.n();
    let (gamma, chart) = gamma_and_chart(settings.seed, n + 1);
    let h = TotalDegreeHomotopy::new(system, gamma, chart);
    let norm = bombieri_weyl(system);
    let paths: Vec<Solution> = (0..bezout)
        .into_par_iter()
        .map(|k| follow(&h, system, norm, k, h.start(k), settings))
        .collect();
    Ok(summarize(paths, bezout, settings))
}

/// Every solution of `target` from those of `start` (a generic member of the same family:
/// equation by equation the same degrees; `start_solutions` its finite solutions, affine) by
/// the coefficient-parameter homotopy (1 - t) F0 + t F1, one path per start solution.
pub fn solve_from(
    start: &PolynomialSystem,
    start_solutions: &[Vec<C64>],
    target: &PolynomialSystem,
    settings: &SolveSettings,
) -> Result<Solutions, SolveError> {
    let n = target.n();
    let (_, chart) = gamma_and_chart(settings.seed, n + 1);
    let h = CoefficientHomotopy::new(start, target, chart).ok_or_else(|| {
        SolveError::Shape(format!(
            "the start system (degrees {:?}) and the target (degrees {:?}) differ",
            start.degrees(),
            target.degrees()
        ))
    })?;
    if let Some(k) = start_solutions.iter().position(|x| x.len() != n) {
        return Err(SolveError::Shape(format!(
            "start solution {} has {} entries for {n} unknowns",
            k + 1,
            start_solutions[k].len()
        )));
    }
    let norm = bombieri_weyl(target);
    let paths: Vec<Solution> = start_solutions
        .par_iter()
        .enumerate()
        .map(|(k, x)| follow(&h, target, norm, k as u64, h.on_chart(x), settings))
        .collect();
    Ok(summarize(paths, start_solutions.len() as u64, settings))
}

/// Path `k` of `h` from `start` (on its chart), its endpoint refined and classified against
/// `target`; where it does not end at a nonsingular solution, the Cauchy endgame from
/// t = 1 - r (the endgame's first radius) decides it.
pub(crate) fn follow(
    h: &impl Homotopy,
    target: &PolynomialSystem,
    bombieri_weyl: f64,
    k: u64,
    start: Vec<C64>,
    settings: &SolveSettings,
) -> Solution {
    // Tracked to the endgame's start, then on to t = 1.
    let t_e = settings.endgame.map_or(1.0, |e| 1.0 - e.start);
    let first = track_route(h, start, &Route::real(0.0, t_e), &settings.track);
    let (mut steps, mut rejected) = (first.steps, first.rejected);
    let (tracked, at_endgame, t_end, reached) = match first.end {
        PathEnd::Reached if t_e < 1.0 => {
            let rest = track_route(h, first.z.clone(), &Route::real(t_e, 1.0), &settings.track);
            steps += rest.steps;
            rejected += rest.rejected;
            let (t, reached) = match rest.end {
                PathEnd::Reached => (1.0, true),
                PathEnd::StepFailed(tau) | PathEnd::TooManySteps(tau) => {
                    (t_e + tau * (1.0 - t_e), false)
                }
            };
            (rest.z, Some(first.z), t, reached)
        }
        PathEnd::Reached => (first.z, None, 1.0, true),
        PathEnd::StepFailed(tau) | PathEnd::TooManySteps(tau) => (first.z, None, tau * t_e, false),
    };
    let mut endpoint = classify(h, target, bombieri_weyl, tracked, t_end, reached, settings);
    let decided = matches!(
        endpoint,
        Endpoint::Finite {
            nonsingular: true,
            ..
        }
    ) || (reached && endpoint == Endpoint::AtInfinity);
    if let (false, Some(z), Some(e)) = (decided, at_endgame, settings.endgame) {
        if let Some(end) = cauchy_endgame(h, z, &e, &settings.track).filter(|e| e.converged) {
            steps += end.steps;
            endpoint = endgame_endpoint(h, target, bombieri_weyl, end.z, end.winding, settings);
        }
    }
    Solution {
        path: k,
        endpoint,
        steps,
        rejected,
    }
}

/// The endpoint `z` of a path that ended at `t_end` (`reached`: at t = 1), refined where near
/// t = 1 and classified.
fn classify(
    h: &impl Homotopy,
    target: &PolynomialSystem,
    bombieri_weyl: f64,
    tracked: Vec<C64>,
    t_end: f64,
    reached: bool,
    settings: &SolveSettings,
) -> Endpoint {
    let near_end = reached || t_end > 0.9;
    let mut z = tracked.clone();
    let size = |z: &[C64]| z.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let condition = if near_end {
        refine(h, &mut z, 8)
    } else {
        f64::INFINITY
    };
    // Keep the tracked point where refining left the chart or blew up.
    if !size(&z).is_finite() {
        z = tracked;
    }
    let z0 = z[0].norm() / size(&z);
    let singular = condition > settings.singular_condition;
    if z0 < settings.infinity || (!near_end && z0 < 1e-4) {
        Endpoint::AtInfinity
    } else if !near_end || !(reached || singular) {
        // Given up away from t = 1, or near it at a well-conditioned point: not trusted.
        Endpoint::Failed { t: t_end }
    } else {
        finite(target, bombieri_weyl, &z, condition, singular, None)
    }
}

/// The endpoint from the Cauchy endgame's estimate `z` with winding number `winding`: at
/// infinity where |z_0| is below the setting; else finite, refined by Newton's method where
/// the winding number is 1, singular where it is above 1 or the Jacobian is.
fn endgame_endpoint(
    h: &impl Homotopy,
    target: &PolynomialSystem,
    bombieri_weyl: f64,
    mut z: Vec<C64>,
    winding: usize,
    settings: &SolveSettings,
) -> Endpoint {
    let size = |z: &[C64]| z.iter().map(|c| c.norm()).fold(0.0, f64::max);
    if z[0].norm() < settings.infinity * size(&z) {
        return Endpoint::AtInfinity;
    }
    // Newton's method only where it converges quadratically: at a simple, well-conditioned
    // root (near a singular one it would move the estimate off by the root's conditioning).
    let (mut condition, _) = refine_converged(h, &mut z, 0);
    if winding == 1 && condition <= settings.singular_condition {
        let mut refined = z.clone();
        let (c, _) = refine_converged(h, &mut refined, 8);
        if size(&refined).is_finite() && refined[0].norm() >= settings.infinity * size(&refined) {
            z = refined;
            condition = c;
        }
    }
    let singular = winding > 1 || condition > settings.singular_condition;
    finite(
        target,
        bombieri_weyl,
        &z,
        condition,
        singular,
        Some(winding),
    )
}

/// The finite endpoint at `z` (chart coordinates) with its residual and alpha test.
fn finite(
    target: &PolynomialSystem,
    bombieri_weyl: f64,
    z: &[C64],
    condition: f64,
    singular: bool,
    winding: Option<usize>,
) -> Endpoint {
    let x: Vec<C64> = z[1..].iter().map(|v| v / z[0]).collect();
    let mut f = vec![C64::new(0.0, 0.0); target.n()];
    target.values(&x, &mut f);
    let residual = f.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let certificate = if singular {
        None
    } else {
        alpha_test_with(target, bombieri_weyl, &x)
    };
    Endpoint::Finite {
        x,
        nonsingular: !singular,
        condition,
        residual,
        certificate,
        winding,
    }
}

/// The counts of a solve's paths.
pub(crate) fn summarize(paths: Vec<Solution>, bezout: u64, settings: &SolveSettings) -> Solutions {
    let count = |f: &dyn Fn(&Solution) -> bool| paths.iter().filter(|s| f(s)).count();
    let nonsingular = count(&|s| s.is_nonsingular());
    let singular = count(&|s| {
        matches!(
            s.endpoint,
            Endpoint::Finite {
                nonsingular: false,
                ..
            }
        )
    });
    let at_infinity = count(&|s| s.endpoint == Endpoint::AtInfinity);
    let failed = count(&|s| matches!(s.endpoint, Endpoint::Failed { .. }));
    // Distinct nonsingular solutions: each compared with those kept (relative 1e-8).
    let mut kept: Vec<&[C64]> = Vec::new();
    let mut certified = 0;
    for s in paths.iter().filter(|s| s.is_nonsingular()) {
        let x = s.x().expect("finite");
        let size = x.iter().map(|c| c.norm()).fold(0.0, f64::max);
        let same = |y: &&[C64]| {
            x.iter()
                .zip(y.iter())
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
                <= 1e-8 * (1.0 + size)
        };
        if !kept.iter().any(same) {
            kept.push(x);
            if matches!(&s.endpoint, Endpoint::Finite { certificate: Some(c), .. } if c.certified())
            {
                certified += 1;
            }
        }
    }
    let real = kept
        .iter()
        .filter(|x| is_real(x, settings.real_tolerance))
        .count();
    Solutions {
        bezout,
        nonsingular,
        singular,
        at_infinity,
        failed,
        distinct: kept.len(),
        real,
        certified,
        paths,
    }
}
