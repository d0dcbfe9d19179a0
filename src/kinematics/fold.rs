//! Limit positions located directly: the input's extreme along a branch, where the solution
//! curve of Phi(q, phi) = 0 folds back and Phi_q is singular.
//!
//! Newton on the extended system (Moore and Spence, 1980) in the 2n + 1 unknowns (q, v, phi),
//!   Phi(q, phi) = 0,   Phi_q(q, phi) v = 0,   l . v = 1,
//! with l the estimate of the null direction v it starts from. Its Jacobian
//!   [ Phi_q          0      Phi_phi    ]
//!   [ D_q(Phi_q v)   Phi_q  Phi_qphi v ]
//!   [ 0              l^T    0          ]
//! is regular at a quadratic fold (where the left null vector w of Phi_q has w . Phi_phi != 0),
//! so Newton converges quadratically to it, where step halving would need some thirty failed
//! corrector runs to bracket it to 1e-8. Every equation is at most quadratic in q (distances,
//! the bilinear relative angle; attachments and the segment driver are linear), so Phi_q is
//! linear in q and D_q(Phi_q v) = (Phi_q(q + e v) - Phi_q(q - e v)) / (2 e) holds exactly up to
//! rounding for any e; Phi_qphi v is a central difference in phi. Rows and unknowns are
//! scaled by the length scale L (Phi / L^2, Phi_q v / L, q / L) so the system is the same in
//! any unit.

use crate::kinematics::constraints::ConstraintSet;
use crate::numeric::lu::{lu_factor, lu_solve};
use crate::numeric::planar::max_abs;

/// Newton iterations allowed.
const MAX_ITERATIONS: usize = 12;

/// Reusable buffers of the extended system of one constraint set.
#[derive(Debug, Clone)]
pub struct FoldSolver {
    n: usize,
    phi_r: Vec<f64>,
    scratch: Vec<f64>,
    phi_v: Vec<f64>,
    phi_phi: Vec<f64>,
    jac: Vec<f64>,
    jac_plus: Vec<f64>,
    jac_minus: Vec<f64>,
    big: Vec<f64>,
    piv: Vec<usize>,
    rhs: Vec<f64>,
    v: Vec<f64>,
    l: Vec<f64>,
    x_shift: Vec<f64>,
    /// Newton iterations of the last [`FoldSolver::locate`] (its last evaluation included).
    iterations: usize,
}

impl FoldSolver {
    /// A workspace for `cs` (square: as many rows as moving coordinates).
    pub fn new(cs: &ConstraintSet) -> FoldSolver {
        let n = cs.n_q;
        let m = 2 * n + 1;
        FoldSolver {
            n,
            phi_r: vec![0.0; n],
            scratch: vec![0.0; n],
            phi_v: vec![0.0; n],
            phi_phi: vec![0.0; n],
            jac: vec![0.0; n * n],
            jac_plus: vec![0.0; n * n],
            jac_minus: vec![0.0; n * n],
            big: vec![0.0; m * m],
            piv: vec![0; m],
            rhs: vec![0.0; m],
            v: vec![0.0; n],
            l: vec![0.0; n],
            x_shift: vec![0.0; cs.n_x],
            iterations: 0,
        }
    }

    /// The Newton iterations the last [`FoldSolver::locate`] took: its evaluations of the
    /// extended system, the converged one included (Newton's convergence is quadratic near a
    /// quadratic fold, so a few from a pose near it).
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Newton from the pose `x` (all coordinates) at `phi`, with `v0` (per moving coordinate,
    /// not zero) the estimate of the null direction, for length scale `length`. On success `x`
    /// holds the fold pose and its input is returned; None when Newton does not converge
    /// within its iterations (no quadratic fold near: `x` is then undefined).
    pub fn locate(
        &mut self,
        cs: &ConstraintSet,
        x0: &[f64],
        x: &mut [f64],
        mut phi: f64,
        v0: &[f64],
        length: f64,
    ) -> Option<f64> {
        let n = self.n;
        let m = 2 * n + 1;
        let l = length;
        self.iterations = 0;
        let norm = v0.iter().map(|a| a * a).sum::<f64>().sqrt();
        if n == 0 || !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        for i in 0..n {
            self.v[i] = v0[i] / norm;
            self.l[i] = self.v[i];
        }
        let mut last_step = f64::INFINITY;
        for _ in 0..MAX_ITERATIONS {
            self.iterations += 1;
            cs.residual_and_jacobian(x, x0, phi, &mut self.phi_r, &mut self.jac);
            // Phi_q v and the second block's derivatives.
            for r in 0..n {
                self.phi_v[r] = (0..n).map(|c| self.jac[r * n + c] * self.v[c]).sum();
            }
            let residual = max_abs(&self.phi_r) / (l * l);
            let null = max_abs(&self.phi_v) / l;
            if !(residual.is_finite() && null.is_finite()) {
                return None;
            }
            if residual <= 1e-13 && null <= 1e-10 && last_step <= 1e-9 {
                return Some(phi);
            }
            cs.jacobian_phi(x, x0, phi, &mut self.phi_phi);
            // D_q(Phi_q v): exact central difference of the (linear in q) Jacobian along v.
            self.shifted_jacobian(cs, x0, x, phi, l, true);
            self.shifted_jacobian(cs, x0, x, phi, l, false);
            let big = &mut self.big;
            big.fill(0.0);
            for r in 0..n {
                for c in 0..n {
                    let j = self.jac[r * n + c];
                    let d = (self.jac_plus[r * n + c] - self.jac_minus[r * n + c]) / (2.0 * l);
                    // Row r: Phi / L^2 against q / L; row n + r: Phi_q v / L.
                    big[r * m + c] = j / l;
                    big[(n + r) * m + c] = d;
                    big[(n + r) * m + n + c] = j / l;
                }
                big[r * m + 2 * n] = self.phi_phi[r] / (l * l);
            }
            // Phi_qphi v by a central difference in phi.
            let e = 1e-6;
            cs.residual_and_jacobian(x, x0, phi + e, &mut self.scratch, &mut self.jac_plus);
            cs.residual_and_jacobian(x, x0, phi - e, &mut self.scratch, &mut self.jac_minus);
            for r in 0..n {
                let d: f64 = (0..n)
                    .map(|c| (self.jac_plus[r * n + c] - self.jac_minus[r * n + c]) * self.v[c])
                    .sum();
                big[(n + r) * m + 2 * n] = d / (2.0 * e * l);
            }
            for c in 0..n {
                big[2 * n * m + n + c] = self.l[c];
            }
            // Right-hand side: -F, scaled like the rows.
            for r in 0..n {
                self.rhs[r] = -self.phi_r[r] / (l * l);
                self.rhs[n + r] = -self.phi_v[r] / l;
            }
            self.rhs[2 * n] = 1.0 - (0..n).map(|c| self.l[c] * self.v[c]).sum::<f64>();
            if lu_factor(big, m, &mut self.piv).is_err() {
                return None;
            }
            lu_solve(big, m, &self.piv, &mut self.rhs);
            cs.add_q(x, &self.rhs[..n], l);
            for c in 0..n {
                self.v[c] += self.rhs[n + c];
            }
            phi += self.rhs[2 * n];
            last_step = max_abs(&self.rhs);
            if !last_step.is_finite() {
                return None;
            }
        }
        None
    }

    /// |cos| of the angle between the null direction of the last [`FoldSolver::locate`] and
    /// `u` (per moving coordinate).
    pub fn null_cosine(&self, u: &[f64]) -> f64 {
        let dot: f64 = self.v.iter().zip(u).map(|(a, b)| a * b).sum();
        let nv = self.v.iter().map(|a| a * a).sum::<f64>().sqrt();
        let nu = u.iter().map(|a| a * a).sum::<f64>().sqrt();
        if nv > 0.0 && nu > 0.0 {
            (dot / (nv * nu)).abs()
        } else {
            0.0
        }
    }

    /// Phi_q at x + e v (`plus`) or x - e v, e = L, into `jac_plus` / `jac_minus`.
    fn shifted_jacobian(
        &mut self,
        cs: &ConstraintSet,
        x0: &[f64],
        x: &[f64],
        phi: f64,
        l: f64,
        plus: bool,
    ) {
        let e = if plus { l } else { -l };
        self.x_shift.copy_from_slice(x);
        cs.add_q(&mut self.x_shift, &self.v, e);
        let out = if plus {
            &mut self.jac_plus
        } else {
            &mut self.jac_minus
        };
        cs.residual_and_jacobian(&self.x_shift, x0, phi, &mut self.scratch, out);
    }
}
