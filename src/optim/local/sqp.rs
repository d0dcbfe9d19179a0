//! Trust-region SQP whose quadratic subproblems clarabel solves, from one start.
//!
//! At z, with the residual Jacobian J, the gradient g = 2 J^T r and the Gauss-Newton Hessian
//! H = 2 J^T J, the step d solves the elastic QP
//!   min 1/2 d^T H d + g^T d + nu sum e
//!   s.t. c(z) + A d <= e, e >= 0, max(lo - z, -D) <= d <= min(hi - z, D),
//! with the constraints c(z) <= 0 of the problem linearised (A = dc/dz) rather than penalised,
//! the bounds exact, and a box trust region D (a share delta of each variable's range). The
//! elastic slacks e keep the QP feasible. A step is accepted on the l1 merit
//! F + nu sum max(0, c) when actual/predicted decrease > 0.1; delta grows (x2) on good steps at
//! the trust-region edge and shrinks (/4) on poor ones. nu follows the QP multipliers. The
//! initial and largest trust regions are [`SqpSettings`]. A run converges on a step below 1e-14
//! of the ranges or a predicted decrease below 1e-15 (1 + F); it fails when the trust region
//! collapses (below 1e-12) after poor steps or failed QPs.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};

use super::clamp_into;
use crate::optim::budget::Counted;
use crate::optim::settings::SqpSettings;
use crate::optim::{Budget, Constrained, LeastSquares, LocalRun, OptimizationProblem, StopReason};

fn violation(c: &[f64]) -> f64 {
    c.iter().map(|v| v.max(0.0)).sum()
}

/// One SQP run from z_start with at most `cap` evaluations. The objective is the evaluator's
/// own f (constraints apart); designs are ranked by the penalized F = f + P(g).
pub(super) fn run<P: OptimizationProblem>(
    problem: &P,
    settings: &SqpSettings,
    z_start: &[f64],
    cap: u64,
    budget: &Budget,
) -> LocalRun {
    let mut w = Counted::new(problem.evaluator(), z_start, cap, budget);
    let (lo, hi) = problem.bounds();
    let n = z_start.len();
    let m = w.inner.n_residuals();
    let nc = w.inner.n_constraints();
    let mut z = clamp_into(z_start, &lo, &hi);
    w.accept(&z);
    let (mut r, mut jac) = (vec![0.0; m], vec![0.0; m * n]);
    let (mut c, mut a) = (vec![0.0; nc], vec![0.0; nc * n]);
    let (mut ct, mut at) = (vec![0.0; nc], vec![0.0; nc * n]);
    let mut rt = vec![0.0; m];
    let mut delta = settings.initial_trust_region;
    let mut nu: f64 = 1.0;
    // Whether the last shrink of the trust region followed a failed QP (rather than a poor
    // step): what a collapse is reported as.
    let mut qp_failed = false;
    let Ok(qp_settings) = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(settings.qp_max_iter)
        .build()
    else {
        return w.finish(StopReason::SolverFailed);
    };
    let stop = 'outer: loop {
        let f = match w.residuals_and_constraints(&z, &mut r, Some(&mut jac), &mut c, &mut a) {
            Ok(f) => f,
            Err(e) => break e.0,
        };
        let g: Vec<f64> = (0..n)
            .map(|v| (0..m).map(|i| 2.0 * jac[i * n + v] * r[i]).sum())
            .collect();
        loop {
            if let Err(e) = w.admit(&z) {
                break 'outer e.0;
            }
            if delta < 1e-12 {
                break 'outer if qp_failed {
                    StopReason::QpFailed
                } else {
                    StopReason::TrustRegionCollapsed
                };
            }
            // P: upper triangle of H (and zeros for the slacks); q = [g; nu].
            let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
            let mut trace = 0.0;
            for i in 0..n {
                trace += (0..m)
                    .map(|k| 2.0 * jac[k * n + i] * jac[k * n + i])
                    .sum::<f64>();
            }
            let reg = 1e-10 * (trace / n as f64).max(1e-300);
            for i in 0..n {
                for j in i..n {
                    let mut v: f64 = (0..m).map(|k| 2.0 * jac[k * n + i] * jac[k * n + j]).sum();
                    if i == j {
                        v += reg;
                    }
                    if v != 0.0 {
                        pi.push(i);
                        pj.push(j);
                        pv.push(v);
                    }
                }
            }
            // A satisfied constraint whose linearisation is zero (a pose condition where the
            // design does not assemble, say) holds for every d: it leaves the QP.
            let keep: Vec<usize> = (0..nc)
                .filter(|&k| c[k] >= 0.0 || a[k * n..(k + 1) * n].iter().any(|&v| v != 0.0))
                .collect();
            let nk = keep.len();
            let nv = n + nk;
            let pmat = CscMatrix::new_from_triplets(nv, nv, pi, pj, pv);
            let mut q = g.clone();
            q.extend(std::iter::repeat_n(nu, nk));
            // Rows: A d - e <= -c; -e <= 0; d <= ub; -d <= -lb.
            let (mut ai, mut aj, mut av, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let mut row = 0;
            for (s, &k) in keep.iter().enumerate() {
                for v in 0..n {
                    if a[k * n + v] != 0.0 {
                        ai.push(row);
                        aj.push(v);
                        av.push(a[k * n + v]);
                    }
                }
                ai.push(row);
                aj.push(n + s);
                av.push(-1.0);
                b.push(-c[k]);
                row += 1;
            }
            for s in 0..nk {
                ai.push(row);
                aj.push(n + s);
                av.push(-1.0);
                b.push(0.0);
                row += 1;
            }
            for v in 0..n {
                let span = hi[v] - lo[v];
                let (lb, ub) = (
                    (lo[v] - z[v]).max(-delta * span),
                    (hi[v] - z[v]).min(delta * span),
                );
                ai.push(row);
                aj.push(v);
                av.push(1.0);
                b.push(ub);
                row += 1;
                ai.push(row);
                aj.push(v);
                av.push(-1.0);
                b.push(-lb);
                row += 1;
            }
            let amat = CscMatrix::new_from_triplets(row, nv, ai, aj, av);
            let cones = [NonnegativeConeT(row)];
            let Ok(mut qp) = DefaultSolver::new(&pmat, &q, &amat, &b, &cones, qp_settings.clone())
            else {
                break 'outer StopReason::QpFailed;
            };
            qp.solve();
            qp_failed = !matches!(
                qp.solution.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            );
            if qp_failed {
                delta *= 0.25;
                continue;
            }
            let d: Vec<f64> = qp.solution.x[..n].to_vec();
            let e: Vec<f64> = qp.solution.x[n..].iter().map(|v| v.max(0.0)).collect();
            let ymax = qp.solution.z[..nk]
                .iter()
                .fold(0.0f64, |s, v| s.max(v.abs()));
            nu = nu.max(2.0 * ymax).max(1.0);
            let hd: f64 = {
                let mut s = 0.0;
                for k in 0..m {
                    let jd: f64 = (0..n).map(|v| jac[k * n + v] * d[v]).sum();
                    s += 2.0 * jd * jd;
                }
                s
            };
            let gd: f64 = (0..n).map(|v| g[v] * d[v]).sum();
            let pred = -(0.5 * hd + gd) + nu * (violation(&c) - e.iter().sum::<f64>());
            let zt: Vec<f64> = (0..n).map(|v| (z[v] + d[v]).clamp(lo[v], hi[v])).collect();
            let step = (0..n)
                .map(|v| d[v].abs() / (hi[v] - lo[v]))
                .fold(0.0, f64::max);
            if step <= 1e-14 {
                break 'outer StopReason::ConvergedStep;
            }
            if pred <= 1e-15 * (1.0 + f) {
                // No decrease predicted: at a KKT point of the model when the step is inside
                // the trust region; where the region binds, the QP's precision (about 1e-8 of
                // its scale) may hide the decrease of a smaller step: shrink.
                if step < 0.5 * delta {
                    break 'outer StopReason::ConvergedModel;
                }
                delta *= 0.25;
                continue;
            }
            let ft = match w.residuals_and_constraints(&zt, &mut rt, None, &mut ct, &mut at) {
                Ok(f) => f,
                Err(e) => break 'outer e.0,
            };
            let actual = (f + nu * violation(&c)) - (ft + nu * violation(&ct));
            let rho = actual / pred;
            if rho < 0.25 {
                delta *= 0.25;
            } else if rho > 0.75 && step >= 0.99 * delta {
                delta = (2.0 * delta).min(settings.max_trust_region);
            }
            if rho > 0.1 {
                z = zt;
                w.accept(&z);
                break;
            }
        }
    };
    w.finish(stop)
}
