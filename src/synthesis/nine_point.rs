//! Every four-bar whose coupler point passes nine given points (Alt's nine-point path
//! synthesis problem, free timing), by a parameter homotopy from the family's generic
//! solutions, which monodromy finds once (Wampler, Morgan and Sommese, 1992: 1442 classes of
//! Roberts cognates, 8652 solutions counting the relabelling of the dyads).
//!
//! Isotropic coordinates: a point (u, v) is the pair (u + iv, u - iv), so a real point has
//! hat x = conj x, and a rotation by theta multiplies x by e^(i theta), hat x by its inverse.
//! The coupler point is at the origin in the first pose, at delta_j in pose j = 1..8, its
//! body turned by theta_j = 1 + gamma_j (hat theta_j = 1 + hat gamma_j). One dyad has its
//! ground pivot at a and its moving pivot at x (first pose); the moving pivot is at
//! delta_j + theta_j x in pose j and the link is rigid where
//! |delta_j + theta_j x - a|^2 = |x - a|^2, which expands to
//!
//!   E_j = hat gamma_j hat x (delta_j - a) + gamma_j x (hat delta_j - hat a)
//!         + delta_j (hat x - hat a) + hat delta_j (x - a) + delta_j hat delta_j = 0,
//!
//! the same for the other dyad (y, b), and the rotation is one, theta_j hat theta_j = 1:
//!
//!   gamma_j hat gamma_j + gamma_j + hat gamma_j = 0.
//!
//! 24 cubic equations in the 24 unknowns (x, hat x, a, hat a, y, hat y, b, hat b, gamma_1..8,
//! hat gamma_1..8), with the 16 parameters (delta_1..8, hat delta_1..8). Two symmetries act
//! on the solutions for all parameters: swapping the dyads, and passing to a Roberts cognate
//! (the four-bar on the same coupler curve whose coupler turns with the first crank: its
//! first dyad the parallelogram a, a - x; its coupler rotation
//! theta'_j = (delta_j + theta_j x - a) / (x - a); its other ground pivot, the Roberts point,
//! (a y - x b) / (y - x), and moving pivot -(x - a) y / (y - x)). They generate a group of
//! order six, so each class is tracked once and its six solutions follow.

use std::sync::OnceLock;

use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use super::burmester::{four_bar, Dyad, FourBar, Pose};
use crate::homotopy::monodromy::PointSet;
use crate::homotopy::monodromy::{monodromy_solve, orbit, Action, Monodromy, MonodromySettings};
use crate::homotopy::parameter::{
    chart, track_segment, track_segment_on, ParametrizedSystem, SegmentEnd,
};
use crate::homotopy::tracker::TrackSettings;
use crate::homotopy::{Polynomial, PolynomialSystem, C64};
use crate::numeric::planar::Vec2;

/// Unknowns: x, hat x, a, hat a, y, hat y, b, hat b, then gamma_1..8, hat gamma_1..8.
const X: usize = 0;
const A: usize = 2;
const Y: usize = 4;
const B: usize = 6;
const G: usize = 8;
const GH: usize = 16;
/// Unknowns and parameters.
const N: usize = 24;
const K: usize = 16;

/// The nine-point family F(v; delta) (the module's equations).
#[derive(Debug, Clone, Copy, Default)]
pub struct NinePointSystem;

/// The dyad equation E_j of dyad (x at `xi`, its ground pivot at `ai`) and its derivatives:
/// value, d/d(x, hat x, a, hat a, gamma_j, hat gamma_j), d/d(delta_j, hat delta_j).
fn dyad_equation(
    v: &[C64],
    xi: usize,
    ai: usize,
    j: usize,
    d: C64,
    dh: C64,
) -> (C64, [C64; 6], [C64; 2]) {
    let (x, xh, a, ah) = (v[xi], v[xi + 1], v[ai], v[ai + 1]);
    let (g, gh) = (v[G + j], v[GH + j]);
    let value = gh * xh * (d - a) + g * x * (dh - ah) + d * (xh - ah) + dh * (x - a) + d * dh;
    let dv = [
        g * (dh - ah) + dh,
        gh * (d - a) + d,
        -gh * xh - dh,
        -g * x - d,
        x * (dh - ah),
        xh * (d - a),
    ];
    let dp = [gh * xh + xh - ah + dh, g * x + x - a + d];
    (value, dv, dp)
}

impl ParametrizedSystem for NinePointSystem {
    fn unknowns(&self) -> usize {
        N
    }

    fn parameters(&self) -> usize {
        K
    }

    fn degrees(&self) -> Vec<u32> {
        let mut d = vec![3; 16];
        d.extend([2; 8]);
        d
    }

    fn evaluate(&self, v: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
        jac.iter_mut().for_each(|c| *c = C64::new(0.0, 0.0));
        for j in 0..8 {
            let (d, dh) = (p[j], p[8 + j]);
            for (row, (xi, ai)) in [(j, (X, A)), (8 + j, (Y, B))] {
                let (value, dv, _) = dyad_equation(v, xi, ai, j, d, dh);
                f[row] = value;
                let r = &mut jac[row * N..(row + 1) * N];
                r[xi] = dv[0];
                r[xi + 1] = dv[1];
                r[ai] = dv[2];
                r[ai + 1] = dv[3];
                r[G + j] = dv[4];
                r[GH + j] = dv[5];
            }
            let (g, gh) = (v[G + j], v[GH + j]);
            let row = 16 + j;
            f[row] = g * gh + g + gh;
            jac[row * N + G + j] = gh + 1.0;
            jac[row * N + GH + j] = g + 1.0;
        }
    }

    fn parameter_derivative(&self, v: &[C64], p: &[C64], dp: &[C64], out: &mut [C64]) {
        for j in 0..8 {
            let (d, dh) = (p[j], p[8 + j]);
            for (row, (xi, ai)) in [(j, (X, A)), (8 + j, (Y, B))] {
                let (_, _, e) = dyad_equation(v, xi, ai, j, d, dh);
                out[row] = e[0] * dp[j] + e[1] * dp[8 + j];
            }
            out[16 + j] = C64::new(0.0, 0.0);
        }
    }
}

/// The instance at parameters `p` as a polynomial system (the same equations, for Smale's
/// alpha test and as an independent evaluation).
pub fn instance(p: &[C64]) -> PolynomialSystem {
    let one = C64::new(1.0, 0.0);
    let mono = |vars: &[usize]| {
        let mut e = vec![0u32; N];
        vars.iter().for_each(|&i| e[i] += 1);
        e
    };
    let mut polys = Vec::with_capacity(N);
    for (xi, ai) in [(X, A), (Y, B)] {
        for j in 0..8 {
            let (d, dh) = (p[j], p[8 + j]);
            let terms = vec![
                (d, mono(&[GH + j, xi + 1])),
                (-one, mono(&[GH + j, xi + 1, ai])),
                (dh, mono(&[G + j, xi])),
                (-one, mono(&[G + j, xi, ai + 1])),
                (d, mono(&[xi + 1])),
                (-d, mono(&[ai + 1])),
                (dh, mono(&[xi])),
                (-dh, mono(&[ai])),
                (d * dh, mono(&[])),
            ];
            polys.push(Polynomial::new(N, terms).expect("24 exponents"));
        }
    }
    for j in 0..8 {
        let terms = vec![
            (one, mono(&[G + j, GH + j])),
            (one, mono(&[G + j])),
            (one, mono(&[GH + j])),
        ];
        polys.push(Polynomial::new(N, terms).expect("24 exponents"));
    }
    PolynomialSystem::new(polys).expect("square")
}

/// Swaps the two dyads.
pub fn relabel(v: &[C64], _p: &[C64]) -> Option<Vec<C64>> {
    let mut w = v.to_vec();
    for i in 0..4 {
        w.swap(X + i, Y + i);
    }
    Some(w)
}

/// The Roberts cognate whose coupler turns with the first crank (the module's formulas);
/// None where x = a or y = x.
pub fn cognate(v: &[C64], p: &[C64]) -> Option<Vec<C64>> {
    let mut w = vec![C64::new(0.0, 0.0); N];
    for h in 0..2 {
        let (x, a, y, b) = (v[X + h], v[A + h], v[Y + h], v[B + h]);
        if x == a || y == x {
            return None;
        }
        w[X + h] = a - x;
        w[A + h] = a;
        w[Y + h] = -(x - a) * y / (y - x);
        w[B + h] = (a * y - x * b) / (y - x);
    }
    for j in 0..8 {
        w[G + j] = (p[j] + v[G + j] * v[X]) / (v[X] - v[A]);
        w[GH + j] = (p[8 + j] + v[GH + j] * v[X + 1]) / (v[X + 1] - v[A + 1]);
    }
    Some(w)
}

/// The two generators of the symmetry group (order six).
pub fn actions() -> [Action<'static>; 2] {
    [&relabel, &cognate]
}

/// A random member of the family and one of its solutions: random complex dyads and
/// rotations, and for each j the delta_j, hat delta_j that satisfy both dyad equations (their
/// difference is linear in them; the first is then a quadratic in delta_j).
pub fn random_member(seed: u64) -> (Vec<C64>, Vec<C64>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut c = || C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    let mut v: Vec<C64> = (0..N).map(|_| c()).collect();
    let mut p = vec![C64::new(0.0, 0.0); K];
    for j in 0..8 {
        let g = v[G + j];
        let gh = -g / (g + 1.0);
        v[GH + j] = gh;
        let (x, xh, a, ah) = (v[X], v[X + 1], v[A], v[A + 1]);
        let (y, yh, b, bh) = (v[Y], v[Y + 1], v[B], v[B + 1]);
        // E1 - E2 = c1 delta + c2 hat delta + c0.
        let c1 = gh * (xh - yh) + (xh - ah) - (yh - bh);
        let c2 = g * (x - y) + (x - a) - (y - b);
        let c0 = -gh * xh * a + gh * yh * b - g * x * ah + g * y * bh;
        let (alpha, beta) = (-c1 / c2, -c0 / c2);
        // E1 = u delta + w hat delta + delta hat delta + k.
        let u = gh * xh + xh - ah;
        let w = g * x + x - a;
        let k = -gh * xh * a - g * x * ah;
        let (qa, qb, qc) = (alpha, u + w * alpha + beta, w * beta + k);
        let d = (-qb + (qb * qb - qa * qc * 4.0).sqrt()) / (qa * 2.0);
        p[j] = d;
        p[8 + j] = alpha * d + beta;
    }
    (p, v)
}

/// The family's generic solutions: base parameters and one solution of each class.
#[derive(Debug, Clone, PartialEq)]
pub struct GenericStart {
    /// The base parameters (delta_1..8, hat delta_1..8).
    pub parameters: Vec<C64>,
    /// One solution of each class of six.
    pub solutions: Vec<Vec<C64>>,
}

/// The rotations gamma_j, hat gamma_j of dyads (x, a), (y, b) at parameters `p`: both dyad
/// equations are linear in them (Cramer's rule); None where they are dependent.
fn rotations(v: &mut [C64], p: &[C64]) -> Option<()> {
    for j in 0..8 {
        let (d, dh) = (p[j], p[8 + j]);
        let row = |xi: usize, ai: usize| {
            let (x, xh, a, ah) = (v[xi], v[xi + 1], v[ai], v[ai + 1]);
            // hat gamma coefficient, gamma coefficient, right-hand side.
            (
                xh * (d - a),
                x * (dh - ah),
                -(d * (xh - ah) + dh * (x - a) + d * dh),
            )
        };
        let (p1, q1, r1) = row(X, A);
        let (p2, q2, r2) = row(Y, B);
        let det = p1 * q2 - p2 * q1;
        if det.norm() == 0.0 {
            return None;
        }
        v[GH + j] = (r1 * q2 - r2 * q1) / det;
        v[G + j] = (p1 * r2 - p2 * r1) / det;
    }
    Some(())
}

/// The text of a generic start: a `parameters` line of 32 numbers (real and imaginary parts
/// of delta_1..8, hat delta_1..8), then per class a `solution` line of 16 (x, hat x, a,
/// hat a, y, hat y, b, hat b); the rotations follow from them.
pub fn write_start(start: &GenericStart) -> String {
    let line = |tag: &str, v: &[C64]| {
        let nums: Vec<String> = v
            .iter()
            .flat_map(|c| [c.re, c.im])
            .map(|f| format!("{f:e}"))
            .collect();
        format!("{tag} {}\n", nums.join(" "))
    };
    let mut s = String::from(
        "# The nine-point family's generic solutions, found by monodromy (centrode::synthesis::nine_point).\n",
    );
    s += &line("parameters", &start.parameters);
    for v in &start.solutions {
        s += &line("solution", &v[..8]);
    }
    s
}

/// Reads [`write_start`]'s text, the rotations recovered and each solution refined by
/// Newton's method.
pub fn parse_start(text: &str) -> Result<GenericStart, String> {
    let mut parameters = None;
    let mut solutions = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut words = line.split_whitespace();
        let tag = words.next().unwrap_or("");
        let nums: Result<Vec<f64>, _> = words.map(str::parse::<f64>).collect();
        let nums = nums.map_err(|e| format!("line {}: {e}", k + 1))?;
        let complex: Vec<C64> = nums.chunks(2).map(|c| C64::new(c[0], c[1])).collect();
        match (tag, nums.len()) {
            ("parameters", 32) => parameters = Some(complex),
            ("solution", 16) => solutions.push(complex),
            _ => {
                return Err(format!(
                    "line {}: expected `parameters` and 32 numbers or `solution` and 16",
                    k + 1
                ))
            }
        }
    }
    let parameters = parameters.ok_or("no `parameters` line")?;
    let mut out = Vec::with_capacity(solutions.len());
    for (k, s) in solutions.into_iter().enumerate() {
        let mut v = s;
        v.resize(N, C64::new(0.0, 0.0));
        rotations(&mut v, &parameters).ok_or(format!("solution {}: dependent rotations", k + 1))?;
        let end = track_segment(
            &NinePointSystem,
            &v,
            &parameters,
            &parameters,
            &TrackSettings::default(),
            true,
        );
        out.push(
            end.x
                .ok_or(format!("solution {}: Newton's method fails there", k + 1))?,
        );
    }
    Ok(GenericStart {
        parameters,
        solutions: out,
    })
}

/// The generic start by monodromy from a random member (seed `seed`), until `target`
/// classes are known or `stall` loops in a row find nothing new.
pub fn start_by_monodromy(seed: u64, target: Option<usize>, stall: usize) -> Monodromy {
    let (p, v) = random_member(seed);
    let start = GenericStart {
        parameters: p,
        solutions: vec![v],
    };
    extend_by_monodromy(&start, seed, target, stall)
}

/// More of the generic start: monodromy loops from `start`'s classes (seed `seed`).
pub fn extend_by_monodromy(
    start: &GenericStart,
    seed: u64,
    target: Option<usize>,
    stall: usize,
) -> Monodromy {
    let settings = MonodromySettings {
        seed,
        target,
        stall_loops: stall,
        ..MonodromySettings::default()
    };
    monodromy_solve(
        &NinePointSystem,
        &start.parameters,
        &start.solutions,
        &actions(),
        &settings,
    )
}

/// The generic start kept in the repository (`nine_point_start.txt`: 1442 classes found by
/// `cargo run --release --example nine_point_start`), read once.
pub fn generic_start() -> &'static GenericStart {
    static START: OnceLock<GenericStart> = OnceLock::new();
    START.get_or_init(|| {
        parse_start(include_str!("nine_point_start.txt"))
            .expect("the generic start kept in the repository")
    })
}

/// A real four-bar through the nine points.
#[derive(Debug, Clone, PartialEq)]
pub struct NinePointFourBar {
    /// The four-bar (driven by its first dyad), its inputs at the points and its defects.
    pub four_bar: FourBar,
    /// Its class of cognates (index into the classes reached; the cognates and the
    /// relabelled ones share it).
    pub class: usize,
    /// Smale's alpha test certifies its solution (of the normalised system).
    pub certified: bool,
    /// The largest | |w_j - g| - length | of its two dyads over the points.
    pub dyad_error: f64,
}

/// Every four-bar through nine points and the counts of the solve.
#[derive(Debug, Clone, PartialEq)]
pub struct NinePoint {
    /// Paths tracked (one per class of the generic start).
    pub paths: usize,
    /// Paths that ended at a nonsingular solution.
    pub finite_paths: usize,
    /// Paths given up at first (or at one class with another) and tracked again, finer.
    pub retried: usize,
    /// Paths along other routes (through a random complex point), for the classes the
    /// segment's paths did not reach.
    pub detours: usize,
    /// Distinct classes reached.
    pub classes: usize,
    /// Distinct solutions (the classes' orbits: six each).
    pub solutions: usize,
    /// Of those, certified by the alpha test.
    pub certified: usize,
    /// Of those, real.
    pub real: usize,
    /// The real ones as four-bars (each linkage twice, driven by either dyad), in class
    /// order.
    pub four_bars: Vec<NinePointFourBar>,
}

/// Why nine points have no four-bars to give.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NinePointError {
    /// A point is not finite.
    #[error("point {0} is not finite")]
    NotFinite(usize),
    /// Two points coincide.
    #[error("points {0} and {1} coincide")]
    Coincide(usize, usize),
}

/// Whether v is real: hat z = conj z for each pair, to `tol` (1 + |v|).
fn is_real(v: &[C64], tol: f64) -> bool {
    let size = v.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let pair = |i: usize, j: usize| (v[j] - v[i].conj()).norm() <= tol * (1.0 + size);
    (0..4).all(|k| pair(2 * k, 2 * k + 1)) && (0..8).all(|j| pair(G + j, GH + j))
}

/// Every four-bar whose coupler point passes `points` (free timing), by the parameter
/// homotopy from `start`'s classes, each path's end expanded to its six solutions.
pub fn nine_point_four_bars(
    points: &[Vec2; 9],
    start: &GenericStart,
    track: &TrackSettings,
) -> Result<NinePoint, NinePointError> {
    for (k, p) in points.iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return Err(NinePointError::NotFinite(k + 1));
        }
    }
    let spread = points
        .iter()
        .map(|p| (p - points[0]).norm())
        .fold(0.0, f64::max);
    for i in 0..9 {
        for j in i + 1..9 {
            if (points[i] - points[j]).norm() <= 1e-12 * spread {
                return Err(NinePointError::Coincide(i + 1, j + 1));
            }
        }
    }
    let scale = spread;
    let delta: Vec<C64> = points[1..]
        .iter()
        .map(|p| {
            let d = (p - points[0]) / scale;
            C64::new(d.x, d.y)
        })
        .collect();
    let mut target: Vec<C64> = delta.clone();
    target.extend(delta.iter().map(|c| c.conj()));
    let converged = |e: &SegmentEnd| e.x.is_some() && e.newton_step <= 1e-10;
    let p0 = &start.parameters;
    // Attempt 0 tracks a path with `track`; each later one the same path (the same segment)
    // with steps five times finer in t and on another chart.
    let direct = |v: &[C64], attempt: u64| -> Option<Vec<C64>> {
        let end = if attempt == 0 {
            track_segment(&NinePointSystem, v, p0, &target, track, true)
        } else {
            let fine = 5f64.powi(attempt as i32);
            let settings = TrackSettings {
                initial_step: track.initial_step / fine,
                max_step: track.max_step / fine,
                min_step: track.min_step.min(1e-15),
                max_steps: track.max_steps.max(20_000 * fine as usize),
                ..*track
            };
            track_segment_on(
                &NinePointSystem,
                v,
                p0,
                &target,
                &settings,
                true,
                chart(N, attempt),
            )
        };
        let ok = converged(&end);
        end.x.filter(|_| ok)
    };
    const ATTEMPTS: u64 = 3;
    // Each path's end and the attempts it took.
    let mut ends: Vec<(Option<Vec<C64>>, u64)> = start
        .solutions
        .par_iter()
        .map(|v| {
            let mut a = 0;
            let mut end = direct(v, 0);
            while end.is_none() && a + 1 < ATTEMPTS {
                a += 1;
                end = direct(v, a);
            }
            (end, a)
        })
        .collect();
    // Two paths of the segment at one class: one jumped. Both are tracked again, finer, until
    // the classes are distinct or the attempts run out.
    let same = 1e-8;
    let owners = |ends: &[(Option<Vec<C64>>, u64)]| {
        let mut seen = PointSet::new(N, same, 1);
        let mut first: Vec<usize> = Vec::new();
        let mut owner = vec![None; ends.len()];
        for (k, e) in ends.iter().enumerate() {
            let Some(v) = &e.0 else { continue };
            if let Some(c) = seen.find(v) {
                owner[k] = Some(first[c]);
                continue;
            }
            for m in orbit(v, &target, &actions(), same, 64) {
                seen.insert_tagged(m, first.len());
            }
            first.push(k);
        }
        owner
    };
    for _ in 0..ATTEMPTS {
        let mut again: Vec<usize> = Vec::new();
        for (k, o) in owners(&ends).iter().enumerate() {
            if let Some(f) = *o {
                again.extend([f, k]);
            }
        }
        again.sort_unstable();
        again.dedup();
        again.retain(|&k| ends[k].1 + 1 < ATTEMPTS);
        if again.is_empty() {
            break;
        }
        let redone: Vec<(usize, Option<Vec<C64>>)> = again
            .par_iter()
            .map(|&k| (k, direct(&start.solutions[k], ends[k].1 + 1)))
            .collect();
        for (k, e) in redone {
            ends[k].1 += 1;
            if e.is_some() {
                ends[k].0 = e;
            }
        }
    }
    let retried = ends.iter().filter(|e| e.1 > 0).count();
    let finite_paths = ends.iter().filter(|e| e.0.is_some()).count();
    // The classes reached, each expanded to its orbit.
    let mut seen = PointSet::new(N, same, 1);
    let mut classes: Vec<Vec<Vec<C64>>> = Vec::new();
    let add = |v: &[C64], seen: &mut PointSet, classes: &mut Vec<Vec<Vec<C64>>>| {
        if seen.contains(v) {
            return false;
        }
        let members = orbit(v, &target, &actions(), same, 64);
        members.iter().for_each(|m| seen.insert(m.clone()));
        classes.push(members);
        true
    };
    for v in ends.iter().filter_map(|e| e.0.as_deref()) {
        add(v, &mut seen, &mut classes);
    }
    // The classes not reached are the ends of the paths given up. Any other route from p0 to
    // the target also carries the start's classes onto all of the target's (a bijection,
    // differing from the segment's by a monodromy loop), and fails on other paths: the
    // classes of a route through a random complex point are added, route after route, until
    // every class is reached.
    let mut detours = 0;
    for route in 1..=3u64 {
        if classes.len() >= start.solutions.len() {
            break;
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(route);
        let via: Vec<C64> = (0..K)
            .map(|i| {
                (p0[i] + target[i]) * 0.5
                    + C64::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5))
            })
            .collect();
        let found: Vec<Option<Vec<C64>>> = start
            .solutions
            .par_iter()
            .map(|v| {
                let leg = track_segment(&NinePointSystem, v, p0, &via, track, false);
                let end = leg
                    .x
                    .map(|y| track_segment(&NinePointSystem, &y, &via, &target, track, true));
                end.filter(converged).and_then(|e| e.x)
            })
            .collect();
        detours += found.len();
        for v in found.into_iter().flatten() {
            add(&v, &mut seen, &mut classes);
        }
    }
    let system = instance(&target);
    let norm = crate::homotopy::certify::bombieri_weyl(&system);
    let solutions: usize = classes.iter().map(Vec::len).sum();
    let certified_flags: Vec<Vec<bool>> = classes
        .par_iter()
        .map(|members| {
            members
                .iter()
                .map(|m| {
                    crate::homotopy::certify::alpha_test_with(&system, norm, m)
                        .is_some_and(|c| c.certified())
                })
                .collect()
        })
        .collect();
    let certified = certified_flags.iter().flatten().filter(|&&c| c).count();
    let world = |c: C64| points[0] + Vec2::new(c.re, c.im) * scale;
    let mut real = 0;
    let mut four_bars = Vec::new();
    for (class, members) in classes.iter().enumerate() {
        for (m, v) in members.iter().enumerate() {
            if !is_real(v, 1e-8) {
                continue;
            }
            real += 1;
            let mut poses = vec![Pose {
                point: points[0],
                angle: 0.0,
            }];
            for j in 0..8 {
                let theta = v[G + j].re + 1.0;
                let theta = C64::new(theta, v[G + j].im);
                poses.push(Pose {
                    point: points[j + 1],
                    angle: theta.im.atan2(theta.re),
                });
            }
            let dyad = |xi: usize, ai: usize| {
                let (ground, moving) = (world(v[ai]), world(v[xi]));
                let mut d = Dyad {
                    ground,
                    moving,
                    in_body: moving - points[0],
                    length: (moving - ground).norm(),
                    error: 0.0,
                    certified: certified_flags[class][m],
                };
                d.error = poses
                    .iter()
                    .map(|q| ((d.moving_at(q) - ground).norm() - d.length).abs())
                    .fold(0.0, f64::max);
                d
            };
            let (da, db) = (dyad(X, A), dyad(Y, B));
            if let Some(f) = four_bar(&poses, &da, &db) {
                four_bars.push(NinePointFourBar {
                    four_bar: f,
                    class,
                    certified: certified_flags[class][m],
                    dyad_error: da.error.max(db.error),
                });
            }
        }
    }
    Ok(NinePoint {
        paths: start.solutions.len(),
        finite_paths,
        retried,
        detours,
        classes: classes.len(),
        solutions,
        certified,
        real,
        four_bars,
    })
}
