//! One path of the total-degree homotopy in projective coordinates, from t = 0 to t = 1.
//!
//! Unknowns z in C^(n+1); equations H_i = (1 - t) gamma G^_i + t F^_i (i = 1..n),
//! G^_i = z_i^(d_i) - z_0^(d_i), and the chart a . z - 1. Along the path
//! H_z dz/dt = -H_t with H_t = F^ - gamma G^ (0 for the chart). A step of length h: the
//! classical Runge-Kutta predictor on this ODE, then Newton's method on H(., t + h) from the
//! prediction, accepted where it converges within [`TrackSettings::corrector_iterations`]
//! iterations contracting each time; otherwise h is halved. After
//! [`TrackSettings::grow_after`] accepted steps in a row h doubles (at most
//! [`TrackSettings::max_step`]).

use super::linear::{condition_1, lu_in_place, lu_solve};
use super::polynomial::PolynomialSystem;
use super::C64;

/// Step control of the tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSettings {
    /// The first step in t.
    pub initial_step: f64,
    /// The largest step in t.
    pub max_step: f64,
    /// Below this step in t the path is given up.
    pub min_step: f64,
    /// Newton iterations of the corrector.
    pub corrector_iterations: usize,
    /// The corrector's tolerance on |dz| / |z| (infinity norms).
    pub corrector_tolerance: f64,
    /// Accepted steps in a row before the step doubles.
    pub grow_after: usize,
    /// Steps (accepted or not) before the path is given up.
    pub max_steps: usize,
}

impl Default for TrackSettings {
    fn default() -> Self {
        TrackSettings {
            initial_step: 0.01,
            max_step: 0.1,
            min_step: 1e-13,
            corrector_iterations: 3,
            corrector_tolerance: 1e-10,
            grow_after: 3,
            max_steps: 20_000,
        }
    }
}

/// How a path ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PathEnd {
    /// It reached t = 1.
    Reached,
    /// The step fell below the minimum at this t (near a singular endpoint, or a
    /// near-singular point of the path).
    StepFailed(f64),
    /// The step budget ran out at this t.
    TooManySteps(f64),
}

/// A homotopy H(z, t) on projective coordinates z in C^m (its last row the chart), t from 0
/// to 1: what the tracker follows.
pub trait Homotopy: Sync {
    /// The number m of unknowns (and equations).
    fn size(&self) -> usize;
    /// Workspace entries [`Homotopy::evaluate`] needs.
    fn workspace(&self) -> usize;
    /// H(z, t) into `rhs` (or, with `dt`, H_t) and H_z into `jac` (row-major m x m), with
    /// `ws` of [`Homotopy::workspace`] entries. t is complex: the tracker follows real t in
    /// [0, 1], the endgame ([`super::endgame`]) circles t = 1 in the complex plane.
    fn evaluate(
        &self,
        z: &[C64],
        t: C64,
        rhs: &mut [C64],
        jac: &mut [C64],
        ws: &mut [C64],
        dt: bool,
    );
}

/// The homotopy from the total-degree start system to a target system, with its gamma and
/// chart.
pub struct TotalDegreeHomotopy<'a> {
    system: &'a PolynomialSystem,
    degrees: Vec<u32>,
    gamma: C64,
    chart: Vec<C64>,
}

/// The buffers of one path (allocated once per path; the steps allocate nothing).
struct Work {
    m: usize,
    ws: Vec<C64>,
    jac: Vec<C64>,
    lu: Vec<C64>,
    perm: Vec<usize>,
    rhs: Vec<C64>,
    scratch: Vec<C64>,
    k: [Vec<C64>; 4],
    tmp: Vec<C64>,
    next: Vec<C64>,
}

/// The end of one tracked path: z at the end, how it ended, the steps taken.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedPath {
    /// Projective coordinates at the end (on the chart).
    pub z: Vec<C64>,
    /// How it ended.
    pub end: PathEnd,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
}

fn inf_norm(v: &[C64]) -> f64 {
    v.iter().map(|c| c.norm()).fold(0.0, f64::max)
}

impl<'a> TotalDegreeHomotopy<'a> {
    /// The homotopy to `system` with `gamma` and the chart `a . z = 1` (`chart`: n + 1
    /// entries).
    pub fn new(system: &'a PolynomialSystem, gamma: C64, chart: Vec<C64>) -> Self {
        TotalDegreeHomotopy {
            system,
            degrees: system.degrees(),
            gamma,
            chart,
        }
    }

    /// The start solution of index `k` in mixed radix (d_1, ..., d_n): the roots of unity
    /// x_i = exp(2 pi i k_i / d_i), as z = (1, x) / (a . (1, x)).
    pub fn start(&self, mut k: u64) -> Vec<C64> {
        let n = self.degrees.len();
        let mut z = vec![C64::new(1.0, 0.0); n + 1];
        for (i, &d) in self.degrees.iter().enumerate() {
            let ki = k % u64::from(d);
            k /= u64::from(d);
            let angle = std::f64::consts::TAU * ki as f64 / f64::from(d);
            z[i + 1] = C64::new(angle.cos(), angle.sin());
        }
        onto_chart(&self.chart, &mut z);
        z
    }
}

/// Affine `x` as a point of the chart a . z = 1: (1, x) / (a . (1, x)).
pub(crate) fn affine_on_chart(chart: &[C64], x: &[C64]) -> Vec<C64> {
    let mut z = Vec::with_capacity(x.len() + 1);
    z.push(C64::new(1.0, 0.0));
    z.extend_from_slice(x);
    onto_chart(chart, &mut z);
    z
}

/// Scales `z` onto the chart a . z = 1.
pub(crate) fn onto_chart(chart: &[C64], z: &mut [C64]) {
    let s: C64 = z.iter().zip(chart).map(|(a, b)| a * b).sum();
    z.iter_mut().for_each(|v| *v /= s);
}

impl Homotopy for TotalDegreeHomotopy<'_> {
    fn size(&self) -> usize {
        self.degrees.len() + 1
    }

    fn workspace(&self) -> usize {
        let n = self.degrees.len();
        n + n * (n + 1) + self.system.workspace()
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
        let n = self.degrees.len();
        let m = n + 1;
        let (f, rest) = ws.split_at_mut(n);
        let (jf, sys) = rest.split_at_mut(n * m);
        self.system.evaluate_homogeneous(z, f, jf, sys);
        let g = self.gamma * (1.0 - t);
        for i in 0..n {
            let d = self.degrees[i];
            let zi = z[i + 1];
            let (zi_d1, z0_d1) = (zi.powu(d - 1), z[0].powu(d - 1));
            let gi = zi_d1 * zi - z0_d1 * z[0];
            for j in 0..m {
                jac[i * m + j] = jf[i * m + j] * t;
            }
            jac[i * m + i + 1] += g * zi_d1 * f64::from(d);
            jac[i * m] -= g * z0_d1 * f64::from(d);
            rhs[i] = if dt {
                f[i] - self.gamma * gi
            } else {
                g * gi + f[i] * t
            };
        }
        chart_row(&self.chart, z, n, rhs, jac, dt);
    }
}

/// The chart's row a . z - 1 (H_t: 0) as row `n` of `rhs` and `jac` (m = n + 1 columns).
pub(crate) fn chart_row(
    chart: &[C64],
    z: &[C64],
    n: usize,
    rhs: &mut [C64],
    jac: &mut [C64],
    dt: bool,
) {
    let m = n + 1;
    jac[n * m..n * m + m].copy_from_slice(&chart[..m]);
    let on_chart: C64 = z.iter().zip(chart).map(|(a, b)| a * b).sum();
    rhs[n] = if dt {
        C64::new(0.0, 0.0)
    } else {
        on_chart - 1.0
    };
}

/// The coefficient-parameter homotopy H = (1 - t) F0^ + t F1^ between two systems of the same
/// degrees (F0 a generic member of a family with known solutions, F1 the instance), on a
/// projective chart: the paths start at F0's solutions.
pub struct CoefficientHomotopy<'a> {
    start: &'a PolynomialSystem,
    target: &'a PolynomialSystem,
    chart: Vec<C64>,
}

impl<'a> CoefficientHomotopy<'a> {
    /// The homotopy from `start` to `target` (the same number of equations, equation by
    /// equation of the same degree) on the chart `a . z = 1`; None where their shapes differ.
    pub fn new(
        start: &'a PolynomialSystem,
        target: &'a PolynomialSystem,
        chart: Vec<C64>,
    ) -> Option<Self> {
        (start.n() == target.n()
            && start.degrees() == target.degrees()
            && chart.len() == start.n() + 1)
            .then_some(CoefficientHomotopy {
                start,
                target,
                chart,
            })
    }

    /// Affine `x` as a point of the chart: (1, x) / (a . (1, x)).
    pub fn on_chart(&self, x: &[C64]) -> Vec<C64> {
        affine_on_chart(&self.chart, x)
    }
}

impl Homotopy for CoefficientHomotopy<'_> {
    fn size(&self) -> usize {
        self.start.n() + 1
    }

    fn workspace(&self) -> usize {
        let n = self.start.n();
        2 * (n + n * (n + 1)) + self.start.workspace().max(self.target.workspace())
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
        let n = self.start.n();
        let m = n + 1;
        let (f0, rest) = ws.split_at_mut(n);
        let (j0, rest) = rest.split_at_mut(n * m);
        let (f1, rest) = rest.split_at_mut(n);
        let (j1, sys) = rest.split_at_mut(n * m);
        self.start.evaluate_homogeneous(z, f0, j0, sys);
        self.target.evaluate_homogeneous(z, f1, j1, sys);
        for i in 0..n {
            for j in 0..m {
                jac[i * m + j] = j0[i * m + j] * (1.0 - t) + j1[i * m + j] * t;
            }
            rhs[i] = if dt {
                f1[i] - f0[i]
            } else {
                f0[i] * (1.0 - t) + f1[i] * t
            };
        }
        chart_row(&self.chart, z, n, rhs, jac, dt);
    }
}

impl Work {
    fn new(h: &impl Homotopy) -> Work {
        let m = h.size();
        let zero = C64::new(0.0, 0.0);
        Work {
            m,
            ws: vec![zero; h.workspace()],
            jac: vec![zero; m * m],
            lu: vec![zero; m * m],
            perm: vec![0; m],
            rhs: vec![zero; m],
            scratch: vec![zero; m],
            k: [vec![zero; m], vec![zero; m], vec![zero; m], vec![zero; m]],
            tmp: vec![zero; m],
            next: vec![zero; m],
        }
    }

    /// H (or H_t) and H_z at (z, t).
    fn evaluate(&mut self, h: &impl Homotopy, z: &[C64], t: C64, dt: bool) {
        h.evaluate(z, t, &mut self.rhs, &mut self.jac, &mut self.ws, dt);
    }
}

/// dz/dtau = dz/dt dt/dtau at (z, t(tau)) into `w.k[slot]`; false where H_z is singular.
fn velocity(
    h: &impl Homotopy,
    z: &[C64],
    (t, dt_dtau): (C64, C64),
    w: &mut Work,
    slot: usize,
) -> bool {
    w.evaluate(h, z, t, true);
    w.lu.copy_from_slice(&w.jac);
    if !lu_in_place(&mut w.lu, w.m, &mut w.perm) {
        return false;
    }
    lu_solve(&w.lu, w.m, &w.perm, &mut w.rhs, &mut w.scratch);
    for i in 0..w.m {
        w.k[slot][i] = -w.rhs[i] * dt_dtau;
    }
    true
}

/// Newton's method on H(., t) from `z` (in place): true where it converged, contracting
/// at every iteration, within `iterations`.
fn correct(
    h: &impl Homotopy,
    z: &mut [C64],
    t: C64,
    w: &mut Work,
    iterations: usize,
    tol: f64,
) -> bool {
    let mut last = f64::INFINITY;
    for _ in 0..iterations {
        w.evaluate(h, z, t, false);
        w.lu.copy_from_slice(&w.jac);
        if !lu_in_place(&mut w.lu, w.m, &mut w.perm) {
            return false;
        }
        lu_solve(&w.lu, w.m, &w.perm, &mut w.rhs, &mut w.scratch);
        let step = inf_norm(&w.rhs);
        for i in 0..w.m {
            z[i] -= w.rhs[i];
        }
        if !step.is_finite() || step > 0.5 * last {
            return false;
        }
        if step <= tol * inf_norm(z).max(1e-300) {
            return true;
        }
        last = step;
    }
    false
}

/// A route of t through the complex plane, parametrized by tau in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Route {
    /// t = from + tau (to - from).
    Segment {
        /// t at tau = 0.
        from: C64,
        /// t at tau = 1.
        to: C64,
    },
    /// t = 1 - radius exp(i (from + tau (to - from))): an arc about t = 1 (angles in radians).
    Arc {
        /// The distance from t = 1.
        radius: f64,
        /// The angle at tau = 0.
        from: f64,
        /// The angle at tau = 1.
        to: f64,
    },
}

impl Route {
    /// The real segment from t = `from` to t = `to`.
    pub fn real(from: f64, to: f64) -> Route {
        Route::Segment {
            from: C64::new(from, 0.0),
            to: C64::new(to, 0.0),
        }
    }

    /// t(tau) and dt/dtau.
    pub fn at(&self, tau: f64) -> (C64, C64) {
        match *self {
            Route::Segment { from, to } => (from + (to - from) * tau, to - from),
            Route::Arc { radius, from, to } => {
                let e = C64::from_polar(radius, from + tau * (to - from));
                (C64::new(1.0, 0.0) - e, -e * C64::new(0.0, to - from))
            }
        }
    }
}

/// Tracks the path of `h` from start solution `z` (t = 0) to t = 1.
pub fn track(hom: &impl Homotopy, z: Vec<C64>, s: &TrackSettings) -> TrackedPath {
    track_route(hom, z, &Route::real(0.0, 1.0), s)
}

/// Tracks the path of `h` from `z` (a solution at t(0)) along `route` to t(1); where it
/// ends early, [`PathEnd`] holds the route's parameter tau there (t itself on the segment
/// from 0 to 1).
pub fn track_route(
    hom: &impl Homotopy,
    mut z: Vec<C64>,
    route: &Route,
    s: &TrackSettings,
) -> TrackedPath {
    let mut w = Work::new(hom);
    let m = w.m;
    let (mut tau, mut h) = (0.0f64, s.initial_step);
    let (mut steps, mut rejected, mut run) = (0usize, 0usize, 0usize);
    while tau < 1.0 {
        if steps + rejected >= s.max_steps {
            return TrackedPath {
                z,
                end: PathEnd::TooManySteps(tau),
                steps,
                rejected,
            };
        }
        let h_now = h.min(1.0 - tau);
        let tau_next = if h_now == 1.0 - tau { 1.0 } else { tau + h_now };
        // The Runge-Kutta prediction from (z, tau) to tau_next.
        let mut ok = velocity(hom, &z, route.at(tau), &mut w, 0);
        for (slot, frac) in [(1usize, 0.5), (2, 0.5), (3, 1.0)] {
            if !ok {
                break;
            }
            for i in 0..m {
                w.tmp[i] = z[i] + w.k[slot - 1][i] * (frac * h_now);
            }
            let tmp = std::mem::take(&mut w.tmp);
            ok = velocity(hom, &tmp, route.at(tau + frac * h_now), &mut w, slot);
            w.tmp = tmp;
        }
        if ok {
            for i in 0..m {
                w.next[i] = z[i]
                    + (w.k[0][i] + w.k[1][i] * 2.0 + w.k[2][i] * 2.0 + w.k[3][i]) * (h_now / 6.0);
            }
            let mut next = std::mem::take(&mut w.next);
            ok = correct(
                hom,
                &mut next,
                route.at(tau_next).0,
                &mut w,
                s.corrector_iterations,
                s.corrector_tolerance,
            );
            if ok {
                std::mem::swap(&mut z, &mut next);
            }
            w.next = next;
        }
        if ok {
            tau = tau_next;
            steps += 1;
            run += 1;
            if run >= s.grow_after {
                h = (2.0 * h).min(s.max_step);
                run = 0;
            }
        } else {
            rejected += 1;
            run = 0;
            h *= 0.5;
            if h < s.min_step {
                return TrackedPath {
                    z,
                    end: PathEnd::StepFailed(tau),
                    steps,
                    rejected,
                };
            }
        }
    }
    TrackedPath {
        z,
        end: PathEnd::Reached,
        steps,
        rejected,
    }
}

/// Newton's method on the target system (t = 1) from `z` in place, up to `iterations`
/// or until the step is below 1e-15 |z|; returns the 1-norm condition number of the
/// Jacobian at the end (infinite where it is singular).
pub fn refine(h: &impl Homotopy, z: &mut [C64], iterations: usize) -> f64 {
    refine_converged(h, z, iterations).0
}

/// [`refine`], also returning the last Newton step relative to |z| (infinity norms): at
/// rounding level where Newton's method converged, whatever the condition number.
pub fn refine_converged(h: &impl Homotopy, z: &mut [C64], iterations: usize) -> (f64, f64) {
    let mut w = Work::new(h);
    let mut last = f64::INFINITY;
    for _ in 0..iterations {
        w.evaluate(h, z, C64::new(1.0, 0.0), false);
        w.lu.copy_from_slice(&w.jac);
        if !lu_in_place(&mut w.lu, w.m, &mut w.perm) {
            return (f64::INFINITY, f64::INFINITY);
        }
        lu_solve(&w.lu, w.m, &w.perm, &mut w.rhs, &mut w.scratch);
        let step = inf_norm(&w.rhs);
        for i in 0..w.m {
            z[i] -= w.rhs[i];
        }
        last = step / inf_norm(z).max(1e-300);
        if step <= 1e-15 * inf_norm(z) {
            break;
        }
    }
    w.evaluate(h, z, C64::new(1.0, 0.0), false);
    w.lu.copy_from_slice(&w.jac);
    if !lu_in_place(&mut w.lu, w.m, &mut w.perm) {
        return (f64::INFINITY, last);
    }
    let condition = condition_1(&w.jac, &w.lu, w.m, &w.perm, &mut w.tmp, &mut w.scratch);
    (condition, last)
}
