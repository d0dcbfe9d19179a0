//! Position analysis: Newton-Raphson for speed and Levenberg-Marquardt for robustness
//! (the paper's Algorithm 1), on a reusable workspace.
//!
//! Newton solves Phi_q dq = -Phi. Levenberg-Marquardt minimises f(q) = 1/2 |Phi|^2 with the
//! gradient g = Phi_q^T Phi and the Gauss-Newton matrix H = Phi_q^T Phi_q: each iteration solves
//! (H + lambda I) s = -g, accepts the step when f decreases (lambda / 10) and otherwise rejects
//! it (lambda * 10). It stops when Phi vanishes (assembled), when |g| is below its tolerance (a
//! stationary point: the closest configuration of a design that cannot assemble), when the step
//! is negligible, when lambda overflows or after `lm_max_iterations`. All tolerances are scaled
//! by the design's length scale L, so a design in millimetres behaves like one in metres.

use crate::kinematics::constraints::ConstraintSet;
use crate::numeric::lu::{
    cholesky_factor, cholesky_solve, lu_factor, lu_solve, normal_equations, Singular,
};
use crate::numeric::planar::max_abs;

/// Solver settings (defaults suit double precision and designs of any size).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Newton iterations allowed for a corrector step.
    pub newton_max_iterations: usize,
    /// Levenberg-Marquardt iterations allowed.
    pub lm_max_iterations: usize,
    /// Step tolerance relative to L.
    pub step_tolerance: f64,
    /// Assembled when |Phi|_inf <= residual_tolerance * L^2.
    pub residual_tolerance: f64,
    /// Stationary when |g|_inf <= gradient_tolerance * L^3 ...
    pub gradient_tolerance: f64,
    /// ... or |g|_inf <= relative_gradient_tolerance * |Phi_q|_max * |Phi|_inf.
    pub relative_gradient_tolerance: f64,
    /// Initial lambda relative to the mean diagonal of H.
    pub lambda_initial: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            newton_max_iterations: 8,
            lm_max_iterations: 100,
            step_tolerance: 1e-13,
            residual_tolerance: 1e-10,
            gradient_tolerance: 1e-15,
            relative_gradient_tolerance: 1e-12,
            lambda_initial: 1e-3,
        }
    }
}

/// Why Levenberg-Marquardt stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LmStop {
    /// Phi vanished: the design assembles at this input.
    Assembled,
    /// The gradient vanished with Phi non-zero: a closest configuration.
    Stationary,
    /// The step became negligible.
    SmallStep,
    /// lambda grew without bound: no descent direction found.
    NoDescent,
    /// The iteration budget ran out.
    MaxIterations,
}

/// Result of a Levenberg-Marquardt solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmOutcome {
    /// 1/2 |Phi|^2 at the returned configuration.
    pub residual: f64,
    /// Iterations made.
    pub iterations: usize,
    /// Why it stopped.
    pub stop: LmStop,
    /// The damping at the end, relative to the mean diagonal of H (a warm start for a nearby
    /// solve).
    pub lambda: f64,
}

/// How a Levenberg-Marquardt solve starts: by default as Algorithm 1 (the Gauss-Newton
/// matrix, `lambda_initial` times the mean diagonal of H). A solve continued from the
/// closest configuration at a nearby input starts near a minimum with Phi != 0, where
/// Gauss-Newton converges only linearly: it can take the second-order term and the last
/// solve's damping from the first iteration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LmStart {
    /// H = Phi_q^T Phi_q + sum_k Phi_k d^2 Phi_k / dq^2 from the first iteration.
    pub second_order: bool,
    /// The initial lambda relative to the mean diagonal of H (at least 1e-6 of
    /// `lambda_initial`); None: `lambda_initial`.
    pub lambda: Option<f64>,
}

impl LmOutcome {
    /// Whether the configuration satisfies the constraints.
    pub fn assembled(&self) -> bool {
        self.stop == LmStop::Assembled
    }
}

/// Result of a Newton solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOutcome {
    /// Whether |Phi| fell below the tolerance.
    pub converged: bool,
    /// Iterations made.
    pub iterations: usize,
    /// Whether every correction was at most half the previous one (no wandering).
    pub contracting: bool,
}

/// Reusable buffers for the position and velocity solves of one mechanism.
#[derive(Debug, Clone)]
pub struct PositionSolver {
    /// Tolerances and iteration limits.
    pub settings: SolverSettings,
    n: usize,
    n_x: usize,
    /// Length scale L of the current design.
    pub length: f64,
    pub(crate) phi: Vec<f64>,
    pub(crate) jac: Vec<f64>,
    pub(crate) lu: Vec<f64>,
    pub(crate) piv: Vec<usize>,
    /// Whether `lu` holds the factors of Phi_q at the last velocity solve.
    pub(crate) lu_valid: bool,
    dq: Vec<f64>,
    grad: Vec<f64>,
    h: Vec<f64>,
    x_trial: Vec<f64>,
    phi_trial: Vec<f64>,
    /// Levenberg-Marquardt calls so far (statistics).
    pub lm_calls: u64,
    /// Levenberg-Marquardt iterations so far (all solves).
    pub lm_iterations: u64,
    /// Calls that ran out of iterations.
    pub lm_exhausted: u64,
}

impl PositionSolver {
    /// A workspace for the constraint set `cs`, with length scale `length`.
    pub fn new(cs: &ConstraintSet, length: f64, settings: SolverSettings) -> PositionSolver {
        let n = cs.n_q;
        debug_assert_eq!(cs.n_rows, n, "the driven system must be square");
        PositionSolver {
            settings,
            n,
            n_x: cs.n_x,
            length,
            phi: vec![0.0; n],
            jac: vec![0.0; n * n],
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            lu_valid: false,
            dq: vec![0.0; n],
            grad: vec![0.0; n],
            h: vec![0.0; n * n],
            x_trial: vec![0.0; cs.n_x],
            phi_trial: vec![0.0; n],
            lm_calls: 0,
            lm_iterations: 0,
            lm_exhausted: 0,
        }
    }

    /// Newton-Raphson from `x` at input `phi`; `x` is updated in place. Converged means the
    /// last correction was below the step tolerance (or Phi vanished to working precision) and
    /// Phi is below its tolerance; the LU factors of Phi_q at the converged x are then kept for
    /// [`PositionSolver::velocity_from_factors`].
    pub fn newton(
        &mut self,
        cs: &ConstraintSet,
        x: &mut [f64],
        x0: &[f64],
        phi: f64,
        max_iterations: usize,
    ) -> NewtonOutcome {
        let tol_x = self.settings.step_tolerance * self.length;
        let tol_f = self.settings.residual_tolerance * self.length * self.length;
        let sc = cs.input.pair(phi);
        let mut prev = f64::INFINITY;
        let mut last_step = f64::INFINITY;
        self.lu_valid = false;
        let fail = |it, contracting| NewtonOutcome {
            converged: false,
            iterations: it,
            contracting,
        };
        for it in 0..=max_iterations {
            cs.residual_and_jacobian_sc(x, x0, sc, &mut self.phi, &mut self.jac);
            if !self.phi.iter().all(|v| v.is_finite()) {
                return fail(it, false);
            }
            if self.factor_jacobian().is_err() {
                return fail(it, false);
            }
            let fmax = max_abs(&self.phi);
            if fmax <= tol_f && (last_step <= tol_x || fmax <= 1e-6 * tol_f) {
                self.lu_valid = true;
                return NewtonOutcome {
                    converged: true,
                    iterations: it,
                    contracting: true,
                };
            }
            if it == max_iterations {
                break;
            }
            let step = self.correct(cs, x);
            if it > 0 && step > 0.5 * prev && step > tol_x {
                if step > 1e3 * tol_x {
                    return fail(it + 1, false);
                }
                // At the round-off floor: accept if Phi is small at the next evaluation.
                last_step = 0.0;
            } else {
                last_step = step;
            }
            prev = step;
        }
        fail(max_iterations, true)
    }

    /// LU factors of the Jacobian in `jac` into `lu`/`piv`.
    fn factor_jacobian(&mut self) -> Result<(), Singular> {
        self.lu.copy_from_slice(&self.jac);
        lu_factor(&mut self.lu, self.n, &mut self.piv)
    }

    /// One Newton correction with the current factors: Phi_q dq = -Phi, x += dq; returns
    /// |dq|_inf.
    fn correct(&mut self, cs: &ConstraintSet, x: &mut [f64]) -> f64 {
        for (d, p) in self.dq.iter_mut().zip(&self.phi) {
            *d = -p;
        }
        lu_solve(&self.lu, self.n, &self.piv, &mut self.dq);
        cs.add_q(x, &self.dq, 1.0);
        max_abs(&self.dq)
    }

    /// Simplified (chord) Newton: corrections with the factors of Phi_q left by the last
    /// converged solve or velocity analysis (at a nearby pose), residual evaluations only, then
    /// one factorisation of Phi_q at the converged x for the velocity. Falls back to nothing:
    /// the caller runs [`PositionSolver::newton`] when this does not converge.
    pub fn chord_newton(
        &mut self,
        cs: &ConstraintSet,
        x: &mut [f64],
        x0: &[f64],
        phi: f64,
        max_iterations: usize,
    ) -> NewtonOutcome {
        let fail = |it| NewtonOutcome {
            converged: false,
            iterations: it,
            contracting: false,
        };
        if !self.lu_valid {
            return fail(0);
        }
        let tol_x = self.settings.step_tolerance * self.length;
        let tol_f = self.settings.residual_tolerance * self.length * self.length;
        let sc = cs.input.pair(phi);
        let mut prev = f64::INFINITY;
        for it in 1..=max_iterations {
            cs.residual_sc(x, x0, sc, &mut self.phi);
            if !self.phi.iter().all(|v| v.is_finite()) {
                return fail(it);
            }
            let step = self.correct(cs, x);
            if it > 1 && step > 0.5 * prev {
                // Contracting too slowly for a chord iteration: let full Newton finish.
                return fail(it);
            }
            prev = step;
            if step <= tol_x {
                // Factor Phi_q at the converged pose (for the velocity) and check Phi.
                cs.residual_and_jacobian_sc(x, x0, sc, &mut self.phi, &mut self.jac);
                self.lu_valid = self.factor_jacobian().is_ok();
                let converged = self.lu_valid && max_abs(&self.phi) <= tol_f;

                return NewtonOutcome {
                    converged,
                    iterations: it,
                    contracting: converged,
                };
            }
        }
        fail(max_iterations)
    }

    /// Velocity analysis reusing the factors of Phi_q that a converged [`PositionSolver::newton`]
    /// left at this x (otherwise a full [`PositionSolver::velocity`]).
    pub fn velocity_from_factors(
        &mut self,
        cs: &ConstraintSet,
        x: &[f64],
        x0: &[f64],
        phi: f64,
        xdot: &mut [f64],
    ) -> Result<(), Singular> {
        if !self.lu_valid {
            return self.velocity(cs, x, x0, phi, xdot);
        }
        self.velocity_solve(cs, x, x0, phi, xdot);
        Ok(())
    }

    /// xdot from Phi_q xdot_q = -Phi_phi with the factors in the workspace.
    fn velocity_solve(
        &mut self,
        cs: &ConstraintSet,
        x: &[f64],
        x0: &[f64],
        phi: f64,
        xdot: &mut [f64],
    ) {
        cs.jacobian_phi(x, x0, phi, &mut self.dq);
        for v in self.dq.iter_mut() {
            *v = -*v;
        }
        lu_solve(&self.lu, self.n, &self.piv, &mut self.dq);
        xdot[..self.n_x].fill(0.0);
        cs.add_q(xdot, &self.dq, 1.0);
    }

    /// Levenberg-Marquardt (the paper's Algorithm 1 with stopping rules) from `x` at input `phi`;
    /// `x` becomes the best configuration found.
    pub fn levenberg_marquardt(
        &mut self,
        cs: &ConstraintSet,
        x: &mut [f64],
        x0: &[f64],
        phi: f64,
    ) -> LmOutcome {
        self.levenberg_marquardt_from(cs, x, x0, phi, LmStart::default())
    }

    /// [`PositionSolver::levenberg_marquardt`] from a chosen start (see [`LmStart`]).
    pub fn levenberg_marquardt_from(
        &mut self,
        cs: &ConstraintSet,
        x: &mut [f64],
        x0: &[f64],
        phi: f64,
        start: LmStart,
    ) -> LmOutcome {
        let n = self.n;
        let l = self.length;
        let sc = cs.input.pair(phi);
        let tol_f = self.settings.residual_tolerance * l * l;
        let tol_g = self.settings.gradient_tolerance * l * l * l;
        let tol_x = self.settings.step_tolerance * l;
        let relative_lambda = start.lambda.map_or(self.settings.lambda_initial, |r| {
            r.max(1e-6 * self.settings.lambda_initial)
        });
        let mut lambda = -1.0;
        let mut mean_diag = 1.0;
        let mut f = 0.0;
        let mut stop = LmStop::MaxIterations;
        let mut iterations = 0;
        let mut need_jacobian = true;
        // Gauss-Newton converges slowly to a minimum with Phi != 0; once progress is slow, the
        // second-order term sum Phi_k d2Phi_k/dq2 is added to H (damped Newton).
        let mut second_order = start.second_order;
        let mut last_size = f64::INFINITY;
        while iterations < self.settings.lm_max_iterations {
            iterations += 1;
            if need_jacobian {
                cs.residual_and_jacobian_sc(x, x0, sc, &mut self.phi, &mut self.jac);
                f = 0.5 * self.phi.iter().map(|v| v * v).sum::<f64>();
                if max_abs(&self.phi) <= tol_f {
                    stop = LmStop::Assembled;
                    break;
                }
                normal_equations(&self.jac, &self.phi, n, &mut self.grad, &mut self.h);
                if second_order {
                    cs.add_second_order_sc(x, x0, sc, &self.phi, &mut self.h);
                }
                // Stationary: the gradient vanishes absolutely, or relative to |J| |Phi| (the
                // residual is orthogonal to the range of J to working precision).
                let jmax = max_abs(&self.jac);
                if max_abs(&self.grad)
                    <= tol_g
                        .max(self.settings.relative_gradient_tolerance * jmax * max_abs(&self.phi))
                {
                    stop = LmStop::Stationary;
                    break;
                }
                if lambda < 0.0 {
                    mean_diag = ((0..n).map(|i| self.h[i * n + i]).sum::<f64>() / n.max(1) as f64)
                        .max(1e-300);
                    lambda = relative_lambda * mean_diag;
                }
            }
            self.lu.copy_from_slice(&self.h);
            for i in 0..n {
                self.lu[i * n + i] += lambda;
                self.dq[i] = -self.grad[i];
            }
            // H + lambda I must be positive definite for the step to descend (H with the
            // second-order term need not be): otherwise more damping.
            if cholesky_factor(&mut self.lu, n).is_err() {
                lambda *= 10.0;
                need_jacobian = false;
                continue;
            }
            cholesky_solve(&self.lu, n, &mut self.dq);
            self.x_trial.copy_from_slice(x);
            cs.add_q(&mut self.x_trial, &self.dq, 1.0);
            cs.residual_sc(&self.x_trial, x0, sc, &mut self.phi_trial);
            let fp = 0.5 * self.phi_trial.iter().map(|v| v * v).sum::<f64>();
            if fp < f {
                // Gain ratio rho = actual / predicted decrease, predicted = (lambda |s|^2 - g.s) / 2
                // for (H + lambda I) s = -g: lambda moves by factors of 10 only when the model
                // is good (rho > 3/4) or poor (rho < 1/4), which avoids the accept-reject
                // ping-pong of the plain rule.
                let predicted = predicted_decrease(lambda, &self.grad[..n], &self.dq[..n]);
                let rho = if predicted > 0.0 {
                    (f - fp) / predicted
                } else {
                    1.0
                };
                x.copy_from_slice(&self.x_trial);
                // A Newton step (the second-order term in, next to no damping, the model
                // right) that is small and a hundredth of the one before: the iteration
                // converges quadratically, and the error left is of order |s|^2 / L, below
                // the step tolerance, without another Jacobian to confirm it.
                let size = max_abs(&self.dq);
                let quadratic = second_order
                    && lambda <= 1e-6 * mean_diag
                    && rho > 0.75
                    && size <= 1e-7 * l
                    && size <= 0.01 * last_size;
                last_size = size;
                if rho > 0.75 {
                    lambda /= 10.0;
                } else if rho < 0.25 {
                    lambda *= 10.0;
                }
                need_jacobian = true;
                let stalled = f - fp <= 1e-15 * f;
                if fp > 0.25 * f && iterations >= 3 {
                    second_order = true;
                }
                if size <= tol_x || stalled || quadratic {
                    cs.residual_sc(x, x0, sc, &mut self.phi);
                    f = fp;
                    stop = if max_abs(&self.phi) <= tol_f {
                        LmStop::Assembled
                    } else {
                        LmStop::SmallStep
                    };
                    break;
                }
            } else {
                // f unchanged to rounding by a step within sqrt(eps) L: the round-off floor of a
                // minimum, which more damping cannot get below. The terms of each row are of
                // order L^2, so f = 1/2 |Phi|^2 is computed to about eps L^2 sum |Phi_k|.
                let floor = f64::EPSILON
                    * (8.0 * f + l * l * self.phi.iter().map(|v| v.abs()).sum::<f64>());
                if fp - f <= floor && max_abs(&self.dq) <= 1e-7 * l {
                    stop = LmStop::SmallStep;
                    break;
                }
                // The step overshot. Phi is a polynomial of degree 2 in x, so along it
                // Phi(x + t s) = Phi + t a + t^2 c exactly, with a = Phi_q s and c = Phi(x + s)
                // - Phi - a: the quartic 1/2 |Phi(x + t s)|^2 has its first minimum at some t in
                // (0, 1), where the iteration goes instead of being lost (in a curved valley
                // every other step would otherwise be rejected). Then more damping.
                if let Some(t) = self.quartic_minimum(n) {
                    self.x_trial.copy_from_slice(x);
                    cs.add_q(&mut self.x_trial, &self.dq, t);
                    cs.residual_sc(&self.x_trial, x0, sc, &mut self.phi_trial);
                    let ft = 0.5 * self.phi_trial.iter().map(|v| v * v).sum::<f64>();
                    if ft < f {
                        x.copy_from_slice(&self.x_trial);
                        last_size = t * max_abs(&self.dq);
                        lambda *= 10.0;
                        need_jacobian = true;
                        if ft > 0.25 * f && iterations >= 3 {
                            second_order = true;
                        }
                        if t * max_abs(&self.dq) <= tol_x || f - ft <= 1e-15 * f {
                            f = ft;
                            stop = LmStop::SmallStep;
                            break;
                        }
                        continue;
                    }
                }
                lambda *= 10.0;
                need_jacobian = false;
                if lambda > 1e30 * l.powi(4) || max_abs(&self.dq) <= tol_x * 1e-3 {
                    stop = LmStop::NoDescent;
                    break;
                }
            }
        }
        if stop == LmStop::MaxIterations {
            cs.residual_sc(x, x0, sc, &mut self.phi);
            f = 0.5 * self.phi.iter().map(|v| v * v).sum::<f64>();
        }
        self.lu_valid = false;
        self.lm_calls += 1;
        self.lm_iterations += iterations as u64;
        self.lm_exhausted += (stop == LmStop::MaxIterations) as u64;
        LmOutcome {
            residual: f,
            iterations,
            stop,
            lambda: if lambda < 0.0 {
                relative_lambda
            } else {
                lambda / mean_diag
            },
        }
    }

    /// The first minimum in (0, 1) of f(t) = 1/2 |Phi + t a + t^2 c|^2 along the step s in `dq`
    /// (a = Phi_q s with the Jacobian in `jac`, c = Phi(x + s) - Phi - a from the trial
    /// residual in `phi_trial`), or None if f does not descend at 0. f'(t) is the cubic
    /// Phi.a + (a.a + 2 Phi.c) t + 3 a.c t^2 + 2 c.c t^3; its first sign change from
    /// negative is bracketed on a grid of eighths and bisected.
    fn quartic_minimum(&self, n: usize) -> Option<f64> {
        let (mut pa, mut aa, mut pc, mut ac, mut cc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for r in 0..n {
            let a: f64 = (0..n).map(|k| self.jac[r * n + k] * self.dq[k]).sum();
            let c = self.phi_trial[r] - self.phi[r] - a;
            pa += self.phi[r] * a;
            aa += a * a;
            pc += self.phi[r] * c;
            ac += a * c;
            cc += c * c;
        }
        let df = |t: f64| pa + t * ((aa + 2.0 * pc) + t * (3.0 * ac + t * 2.0 * cc));
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN: no descent
        if !(pa < 0.0) {
            return None;
        }
        let mut lo = 0.0;
        let mut hi = (1..=8).map(|k| k as f64 / 8.0).find(|&t| {
            let up = df(t) >= 0.0;
            if !up {
                lo = t;
            }
            up
        })?;
        for _ in 0..30 {
            let mid = 0.5 * (lo + hi);
            if df(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let t = 0.5 * (lo + hi);
        (t > 0.0 && t < 1.0).then_some(t)
    }

    /// Velocity analysis at an assembled configuration: solves Phi_q xdot_q = -Phi_phi and
    /// writes the velocity per unit input of every point into `xdot` (zero for fixed points).
    /// The LU factors of Phi_q stay in the workspace for sensitivity solves.
    pub fn velocity(
        &mut self,
        cs: &ConstraintSet,
        x: &[f64],
        x0: &[f64],
        phi: f64,
        xdot: &mut [f64],
    ) -> Result<(), Singular> {
        cs.residual_and_jacobian(x, x0, phi, &mut self.phi, &mut self.jac);
        self.lu_valid = false;
        self.factor_jacobian()?;
        self.lu_valid = true;
        self.velocity_solve(cs, x, x0, phi, xdot);
        Ok(())
    }

    /// Acceleration analysis per unit input at an assembled configuration with velocities
    /// `xdot`: solves Phi_q q'' = -gamma ([`ConstraintSet::acceleration_terms`]) and writes
    /// d^2 x / d phi^2 of every point into `xddot` (zero for fixed points). The factors of
    /// Phi_q at x stay in the workspace.
    pub fn acceleration(
        &mut self,
        cs: &ConstraintSet,
        x: &[f64],
        x0: &[f64],
        phi: f64,
        xdot: &[f64],
        xddot: &mut [f64],
    ) -> Result<(), Singular> {
        cs.residual_and_jacobian(x, x0, phi, &mut self.phi, &mut self.jac);
        self.lu_valid = false;
        self.factor_jacobian()?;
        self.lu_valid = true;
        cs.acceleration_terms(x, x0, phi, xdot, &mut self.dq);
        for v in self.dq.iter_mut() {
            *v = -*v;
        }
        lu_solve(&self.lu, self.n, &self.piv, &mut self.dq);
        xddot[..self.n_x].fill(0.0);
        cs.add_q(xddot, &self.dq, 1.0);
        Ok(())
    }

    /// The factors of Phi_q from the last successful [`PositionSolver::velocity`] call.
    pub fn factors(&self) -> Option<(&[f64], &[usize])> {
        self.lu_valid.then_some((&self.lu[..], &self.piv[..]))
    }

    /// 1/2 |Phi|^2 at (x, x0, phi).
    pub fn residual_value(&mut self, cs: &ConstraintSet, x: &[f64], x0: &[f64], phi: f64) -> f64 {
        cs.residual(x, x0, phi, &mut self.phi);
        0.5 * self.phi.iter().map(|v| v * v).sum::<f64>()
    }
}

/// The decrease f - m(s) that the Gauss-Newton model m(s) = f + g.s + 1/2 s^T H s predicts
/// for the damped step (H + lambda I) s = -g: since s^T H s = -g.s - lambda |s|^2, it is
/// (lambda |s|^2 - g.s) / 2, positive for H + lambda I positive definite.
fn predicted_decrease(lambda: f64, grad: &[f64], step: &[f64]) -> f64 {
    let gs: f64 = grad.iter().zip(step).map(|(g, s)| g * s).sum();
    let ss: f64 = step.iter().map(|s| s * s).sum();
    0.5 * (lambda * ss - gs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_predicted_decrease_is_the_models_decrease() {
        // H = B^T B + I (positive definite), g and lambda fixed; the model's decrease
        // -(g.s + 1/2 s^T H s) computed directly from H.
        let n = 4;
        let b: Vec<f64> = (0..n * n)
            .map(|k| ((k * 7 + 3) % 11) as f64 / 5.0 - 1.0)
            .collect();
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                h[i * n + j] = (0..n).map(|k| b[k * n + i] * b[k * n + j]).sum::<f64>();
            }
            h[i * n + i] += 1.0;
        }
        let g = [0.3, -1.2, 0.7, 2.0];
        for lambda in [1e-3, 0.5, 20.0] {
            let mut lu = h.clone();
            for i in 0..n {
                lu[i * n + i] += lambda;
            }
            cholesky_factor(&mut lu, n).unwrap();
            let mut s: Vec<f64> = g.iter().map(|v| -v).collect();
            cholesky_solve(&lu, n, &mut s);
            let shs: f64 = (0..n)
                .map(|i| s[i] * (0..n).map(|j| h[i * n + j] * s[j]).sum::<f64>())
                .sum();
            let gs: f64 = g.iter().zip(&s).map(|(a, b)| a * b).sum();
            let direct = -(gs + 0.5 * shs);
            let predicted = predicted_decrease(lambda, &g, &s);
            assert!(
                (predicted - direct).abs() <= 1e-12 * direct,
                "lambda {lambda}: {predicted} vs {direct}"
            );
            assert!(predicted > 0.0);
        }
    }
}
