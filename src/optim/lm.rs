//! Levenberg-Marquardt on the residual vector, from one start (the project's own; bounds by
//! projection).
//!
//! With r(z), J = dr/dz and F = |r|^2: solve (J^T J + lambda diag(J^T J)) s = -J^T r, try
//! z' = P(z + s) (P the projection on the box), accept when F decreases; lambda moves by
//! factors of 10 by the gain ratio (actual against predicted decrease). Stops on a small
//! projected step, a vanishing gradient, a lambda without descent, or the evaluation cap.

use super::{Budget, LocalRun, Objective, Worker};
use crate::linalg::{lu_factor, lu_solve};

/// One Levenberg-Marquardt run from z_start with at most `cap` evaluations.
pub fn local<P: Objective>(problem: &P, z_start: &[f64], cap: u64, budget: &Budget) -> LocalRun {
    let mut w = problem.worker();
    let (lo, hi) = problem.bounds();
    let n = z_start.len();
    let m = w.n_residuals();
    let mut run = LocalRun::new(z_start);
    let mut z: Vec<f64> = (0..n).map(|i| z_start[i].clamp(lo[i], hi[i])).collect();
    let (mut r, mut jac, mut rt) = (vec![0.0; m], vec![0.0; m * n], vec![0.0; m]);
    let (mut h, mut lu, mut g, mut s, mut zt) = (
        vec![0.0; n * n],
        vec![0.0; n * n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut piv = vec![0; n];
    let mut lambda = 1e-3;
    'outer: while run.evaluations < cap {
        if budget.interrupted() {
            run.interrupted = true;
            break;
        }
        let f = w.residuals(&z, &mut r, Some(&mut jac));
        run.record(&z, f, true);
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
        if pg <= 1e-14 * (1.0 + f) || f == 0.0 {
            break;
        }
        loop {
            if run.evaluations >= cap {
                break 'outer;
            }
            let scale = (0..n).map(|i| h[i * n + i]).fold(0.0, f64::max).max(1e-300);
            lu.copy_from_slice(&h);
            for i in 0..n {
                lu[i * n + i] += lambda * h[i * n + i].max(1e-12 * scale);
                s[i] = -g[i];
            }
            if lu_factor(&mut lu, n, &mut piv).is_err() {
                lambda *= 10.0;
                continue;
            }
            lu_solve(&lu, n, &piv, &mut s);
            for i in 0..n {
                zt[i] = (z[i] + s[i]).clamp(lo[i], hi[i]);
            }
            let step = (0..n)
                .map(|i| (zt[i] - z[i]).abs() / (1.0 + z[i].abs()))
                .fold(0.0, f64::max);
            let ft = w.residuals(&zt, &mut rt, None);
            run.record(&zt, ft, false);
            // Predicted decrease of |r + J d|^2 for the projected step d.
            let mut pred = 0.0;
            for i in 0..m {
                let jd: f64 = (0..n).map(|c| jac[i * n + c] * (zt[c] - z[c])).sum();
                pred += r[i] * r[i] - (r[i] + jd) * (r[i] + jd);
            }
            if ft < f {
                let rho = if pred > 0.0 { (f - ft) / pred } else { 1.0 };
                if rho > 0.75 {
                    lambda = (lambda / 10.0).max(1e-12);
                } else if rho < 0.25 {
                    lambda *= 10.0;
                }
                z.copy_from_slice(&zt);
                if step <= 1e-13 || f - ft <= 1e-15 * f {
                    break 'outer;
                }
                break;
            }
            lambda *= 10.0;
            if lambda > 1e16 || step <= 1e-15 {
                break 'outer;
            }
        }
    }
    run
}
