//! Levenberg-Marquardt on the residual vector of the penalized objective, from one start (the
//! project's own; bounds by projection).
//!
//! With r(z), J = dr/dz and F = |r|^2: solve (J^T J + lambda diag(J^T J)) s = -J^T r, try
//! z' = P(z + s) (P the projection on the box), accept when F decreases; lambda follows
//! Nielsen's update by the gain ratio rho (actual against predicted decrease): times
//! max(1/3, 1 - (2 rho - 1)^3) on success, times 2, 4, 8, ... on failures in a row. Stops on a
//! small step or decrease (`xtol`, `ftol`), a vanishing projected gradient, a zero residual, a
//! failed step below `xtol` where |P(J^T r)|_inf <= 1e-6 max_a sum_i |J_ia r_i| (converged to
//! round-off), no descent otherwise (up to the largest damping or below `xtol`), or the
//! evaluation cap; each with its own [`StopReason`].

use super::clamp_into;
use crate::numeric::lu::{lu_factor, lu_solve};
use crate::optim::budget::Counted;
use crate::optim::settings::LmSettings;
use crate::optim::{Budget, LeastSquares, LocalRun, OptimizationProblem, Penalized, StopReason};

/// One Levenberg-Marquardt run from z_start with at most `cap` evaluations.
pub(super) fn run<P: OptimizationProblem>(
    problem: &P,
    settings: &LmSettings,
    z_start: &[f64],
    cap: u64,
    budget: &Budget,
) -> LocalRun {
    let mut w = Counted::new(Penalized(problem.evaluator()), z_start, cap, budget);
    let (lo, hi) = problem.bounds();
    let n = z_start.len();
    let m = w.inner.n_residuals();
    let mut z = clamp_into(z_start, &lo, &hi);
    let (mut r, mut jac, mut rt) = (vec![0.0; m], vec![0.0; m * n], vec![0.0; m]);
    let (mut h, mut lu, mut g, mut s, mut zt) = (
        vec![0.0; n * n],
        vec![0.0; n * n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut piv = vec![0; n];
    let (factor, max_damping) = (settings.damping_factor, settings.max_damping);
    let mut lambda = settings.initial_damping;
    let mut nu = 2.0;
    let stop = 'outer: loop {
        let f = match w.residuals(&z, &mut r, Some(&mut jac)) {
            Ok(f) => f,
            Err(e) => break e.0,
        };
        for a in 0..n {
            g[a] = (0..m).map(|i| jac[i * n + a] * r[i]).sum();
            for b in a..n {
                let v: f64 = (0..m).map(|i| jac[i * n + a] * jac[i * n + b]).sum();
                h[a * n + b] = v;
                h[b * n + a] = v;
            }
        }
        // Projected gradient: components pushing out of the box at an active bound vanish.
        let pg = (0..n)
            .map(|i| {
                if (z[i] <= lo[i] && g[i] > 0.0) || (z[i] >= hi[i] && g[i] < 0.0) {
                    0.0
                } else {
                    g[i].abs()
                }
            })
            .fold(0.0, f64::max);
        if f == 0.0 {
            break StopReason::ConvergedZero;
        }
        if pg <= 1e-14 * (1.0 + f) {
            break StopReason::ConvergedGradient;
        }
        loop {
            if let Err(e) = w.admit(&z) {
                break 'outer e.0;
            }
            let scale = (0..n).map(|i| h[i * n + i]).fold(0.0, f64::max).max(1e-300);
            lu.copy_from_slice(&h);
            for i in 0..n {
                lu[i * n + i] += lambda * h[i * n + i].max(1e-12 * scale);
                s[i] = -g[i];
            }
            if lu_factor(&mut lu, n, &mut piv).is_err() {
                lambda *= factor;
                if lambda > max_damping {
                    break 'outer StopReason::SolverFailed;
                }
                continue;
            }
            lu_solve(&lu, n, &piv, &mut s);
            for i in 0..n {
                zt[i] = (z[i] + s[i]).clamp(lo[i], hi[i]);
            }
            let step = (0..n)
                .map(|i| (zt[i] - z[i]).abs() / (1.0 + z[i].abs()))
                .fold(0.0, f64::max);
            let ft = match w.residuals(&zt, &mut rt, None) {
                Ok(f) => f,
                Err(e) => break 'outer e.0,
            };
            // Predicted decrease of |r + J d|^2 for the projected step d.
            let mut pred = 0.0;
            for i in 0..m {
                let jd: f64 = (0..n).map(|c| jac[i * n + c] * (zt[c] - z[c])).sum();
                pred += r[i] * r[i] - (r[i] + jd) * (r[i] + jd);
            }
            if ft < f {
                let rho = if pred > 0.0 { (f - ft) / pred } else { 1.0 };
                // Nielsen's update: shrink smoothly with the gain ratio, restart the growth.
                lambda = (lambda * (1.0 / 3.0f64).max(1.0 - (2.0 * rho - 1.0).powi(3))).max(1e-12);
                nu = 2.0;
                z.copy_from_slice(&zt);
                if step <= settings.xtol {
                    break 'outer StopReason::ConvergedStep;
                }
                if f - ft <= settings.ftol * f {
                    break 'outer StopReason::ConvergedDecrease;
                }
                break;
            }
            lambda *= nu;
            nu *= 2.0;
            // A failed step below the step tolerance where the gradient is at the round-off
            // of its own terms: z is a minimum to round-off. Otherwise (a gradient that says
            // descend, steps that climb) the model does not describe F: no descent.
            if step <= settings.xtol || lambda > max_damping {
                // The scale of the gradient's terms, max_a sum_i |J_ia r_i|.
                let terms = (0..n)
                    .map(|a| (0..m).map(|i| (jac[i * n + a] * r[i]).abs()).sum::<f64>())
                    .fold(0.0, f64::max);
                break 'outer if step <= settings.xtol && pg <= 1e-6 * terms {
                    StopReason::ConvergedStep
                } else {
                    StopReason::NoDescent
                };
            }
        }
    };
    w.finish(stop)
}
