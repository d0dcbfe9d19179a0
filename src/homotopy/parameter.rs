//! Parameter homotopies: a family of square systems F(x; p) whose coefficients depend on
//! parameters p, and the paths of its solutions as p moves along a segment
//!
//!   H(x, t) = F(x; (1 - t) p0 + t p1),   H_t = F_p(x; p(t)) (p1 - p0),
//!
//! tracked in projective coordinates: z = (z_0, z_1..z_n) with x = z_(1..n) / z_0 on a
//! random chart a . z = 1, and each equation of degree d homogenised as
//! H_i(z) = z_0^d F_i(z / z_0), whose derivatives are z_0^(d-1) dF_i/dx_j (j >= 1) and, by
//! Euler's identity, z_0^(d-1) (d F_i - sum_j x_j dF_i/dx_j) in z_0; paths through solutions
//! far from the origin at intermediate parameters stay bounded. For generic complex p0 and any p1 the segment misses the family's
//! discriminant for t in [0, 1) with probability one (it has real codimension two), so every
//! isolated solution at p1 is the end of a path from one at p0: once the family's generic
//! solutions are known, an instance costs one path per solution, not the Bezout number.

use super::tracker::{refine_converged, track, Homotopy, PathEnd, TrackSettings};
use super::C64;

/// A family of square polynomial systems F(x; p), x in C^n, p in C^k, with exact derivatives.
pub trait ParametrizedSystem: Sync {
    /// The number n of unknowns (and equations).
    fn unknowns(&self) -> usize;
    /// The number k of parameters.
    fn parameters(&self) -> usize;
    /// The total degree of each equation in x (n entries).
    fn degrees(&self) -> Vec<u32>;
    /// F(x; p) into `f` (n entries) and F_x into `jac` (row-major n x n).
    fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]);
    /// The derivative along the parameter direction `dp`: F_p(x; p) dp into `out`.
    fn parameter_derivative(&self, x: &[C64], p: &[C64], dp: &[C64], out: &mut [C64]);
}

/// The homotopy of a [`ParametrizedSystem`] along the segment from `from` to `to`, in
/// projective coordinates on the chart `chart` . z = 1.
pub struct ParameterHomotopy<'a, S: ParametrizedSystem> {
    system: &'a S,
    from: &'a [C64],
    to: &'a [C64],
    degrees: Vec<u32>,
    chart: Vec<C64>,
}

impl<'a, S: ParametrizedSystem> ParameterHomotopy<'a, S> {
    /// The segment from parameters `from` to `to` (each of the system's length; None
    /// otherwise) on a chart of n + 1 entries.
    pub fn new(system: &'a S, from: &'a [C64], to: &'a [C64], chart: Vec<C64>) -> Option<Self> {
        let k = system.parameters();
        let degrees = system.degrees();
        (from.len() == k
            && to.len() == k
            && degrees.len() == system.unknowns()
            && chart.len() == system.unknowns() + 1)
            .then_some(ParameterHomotopy {
                system,
                from,
                to,
                degrees,
                chart,
            })
    }

    /// Affine `x` as a point of the chart: (1, x) / (a . (1, x)).
    pub fn on_chart(&self, x: &[C64]) -> Vec<C64> {
        super::tracker::affine_on_chart(&self.chart, x)
    }
}

impl<S: ParametrizedSystem> Homotopy for ParameterHomotopy<'_, S> {
    fn size(&self) -> usize {
        self.system.unknowns() + 1
    }

    fn workspace(&self) -> usize {
        let n = self.system.unknowns();
        2 * self.system.parameters() + 3 * n + n * n
    }

    fn evaluate(
        &self,
        z: &[C64],
        t: C64,
        rhs: &mut [C64],
        jac: &mut [C64],
        ws: &mut [C64],
        dt: bool,
    ) {
        let (n, k) = (self.system.unknowns(), self.system.parameters());
        let m = n + 1;
        let (p, rest) = ws.split_at_mut(k);
        let (dp, rest) = rest.split_at_mut(k);
        let (x, rest) = rest.split_at_mut(n);
        let (f, rest) = rest.split_at_mut(n);
        let (fp, rest) = rest.split_at_mut(n);
        let jx = &mut rest[..n * n];
        for i in 0..k {
            p[i] = self.from[i] * (1.0 - t) + self.to[i] * t;
            dp[i] = self.to[i] - self.from[i];
        }
        let z0 = z[0];
        for j in 0..n {
            x[j] = z[j + 1] / z0;
        }
        self.system.evaluate(x, p, f, jx);
        if dt {
            self.system.parameter_derivative(x, p, dp, fp);
        }
        for i in 0..n {
            let d = self.degrees[i];
            let z0d1 = z0.powu(d.saturating_sub(1));
            let row = &mut jac[i * m..(i + 1) * m];
            let mut euler = f[i] * f64::from(d);
            for j in 0..n {
                let a = jx[i * n + j];
                row[j + 1] = a * z0d1;
                euler -= a * x[j];
            }
            row[0] = euler * z0d1;
            rhs[i] = if dt { fp[i] } else { f[i] } * z0d1 * z0;
        }
        super::tracker::chart_row(&self.chart, z, n, rhs, jac, dt);
    }
}

/// The end of a path along a parameter segment.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentEnd {
    /// The solution at the segment's end, refined by Newton's method (None where the path
    /// was given up, or ended at infinity, at a singular point or not finite).
    pub x: Option<Vec<C64>>,
    /// The 1-norm condition number of the projective Jacobian there (infinite where it was
    /// given up; 0 where not refined).
    pub condition: f64,
    /// The last refining Newton step relative to |z| (rounding level where it converged; 0
    /// where not refined, infinite where given up).
    pub newton_step: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Where in t in [0, 1] the path ended (1 where it reached the end; else where it was
    /// given up).
    pub t: f64,
}

/// A chart of n + 1 random entries drawn from `seed` (deterministic).
pub fn chart(n: usize, seed: u64) -> Vec<C64> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..=n)
        .map(|_| C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))
        .collect()
}

/// Follows solution `x` of F(.; from) to F(.; to); refined at the end where `refine_end`.
pub fn track_segment<S: ParametrizedSystem>(
    system: &S,
    x: &[C64],
    from: &[C64],
    to: &[C64],
    settings: &TrackSettings,
    refine_end: bool,
) -> SegmentEnd {
    track_segment_on(
        system,
        x,
        from,
        to,
        settings,
        refine_end,
        chart(system.unknowns(), 0xc4a7),
    )
}

/// [`track_segment`] on the projective chart `chart` . z = 1 (n + 1 entries): the same path
/// (a chart only chooses coordinates on it), another representation, where one chart makes
/// the coordinates of a path near infinity poorly scaled.
pub fn track_segment_on<S: ParametrizedSystem>(
    system: &S,
    x: &[C64],
    from: &[C64],
    to: &[C64],
    settings: &TrackSettings,
    refine_end: bool,
    chart: Vec<C64>,
) -> SegmentEnd {
    let failed = |steps, t| SegmentEnd {
        x: None,
        condition: f64::INFINITY,
        newton_step: f64::INFINITY,
        steps,
        t,
    };
    let n = system.unknowns();
    let Some(h) = ParameterHomotopy::new(system, from, to, chart) else {
        return failed(0, 0.0);
    };
    if x.len() != n {
        return failed(0, 0.0);
    }
    let path = track(&h, h.on_chart(x), settings);
    match path.end {
        PathEnd::Reached => {}
        PathEnd::StepFailed(t) | PathEnd::TooManySteps(t) => return failed(path.steps, t),
    }
    let mut z = path.z;
    let (condition, newton_step) = if refine_end {
        refine_converged(&h, &mut z, 6)
    } else {
        (0.0, 0.0)
    };
    let size = z.iter().map(|c| c.norm()).fold(0.0, f64::max);
    if !(size.is_finite() && condition.is_finite()) || z[0].norm() <= 1e-12 * size {
        return failed(path.steps, 1.0);
    }
    SegmentEnd {
        x: Some(z[1..].iter().map(|v| v / z[0]).collect()),
        condition,
        newton_step,
        steps: path.steps,
        t: 1.0,
    }
}
