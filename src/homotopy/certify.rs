//! Smale's alpha test of an approximate solution, as alphaCertified does it, in floating point.
//!
//! For a square system f and a point x with Df(x) regular, let
//! beta = |Df(x)^(-1) f(x)| (the Newton step) and
//! gamma = sup_(k >= 2) |Df(x)^(-1) D^k f(x) / k!|^(1/(k-1)).
//! Where alpha = beta gamma < (13 - 3 sqrt 17) / 4 ~ 0.1577, Newton's method from x converges
//! quadratically to a solution xi with |x - xi| <= 2 beta (Smale; Blum, Cucker, Shub and
//! Smale, ch. 8). gamma is bounded above (Shub and Smale) by
//!
//!   gamma <= mu(f, x) D^(3/2) / (2 |x|_1),
//!   mu(f, x) = max(1, |f| |Df(x)^(-1) Delta(x)|),  Delta = diag(d_i^(1/2) |x|_1^(d_i - 1)),
//!
//! with |x|_1 = (1 + sum |x_i|^2)^(1/2), D = max d_i, |f| the Bombieri-Weyl norm
//! (|f_i|^2 = sum |c_a|^2 a! (d_i - |a|)! / d_i! over f_i's terms c_a x^a) and operator
//! norms of the 2-norm (bounded here by the Frobenius norm, which only enlarges the bound).
//! Two solutions certified with alpha < 0.03 are distinct where |x - y| > 2 (beta_x + beta_y).
//!
//! Unlike alphaCertified's exact rational arithmetic, these are computed in floating point:
//! the bound's own rounding (relative 1e-13 or so for the systems here) is not carried.

use super::linear::{lu_in_place, lu_solve};
use super::polynomial::PolynomialSystem;
use super::C64;

/// Smale's alpha_0 = (13 - 3 sqrt 17) / 4.
pub const ALPHA_0: f64 = 0.157_670_780_786_754_6;

/// The outcome of the alpha test at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate {
    /// |Df(x)^(-1) f(x)|_2.
    pub beta: f64,
    /// The upper bound of gamma.
    pub gamma: f64,
    /// beta gamma.
    pub alpha: f64,
}

impl Certificate {
    /// alpha below alpha_0: Newton's method from x converges to a solution within 2 beta.
    pub fn certified(&self) -> bool {
        self.alpha < ALPHA_0
    }
}

/// The Bombieri-Weyl norm of the system (the 2-norm of its equations' norms).
pub fn bombieri_weyl(system: &PolynomialSystem) -> f64 {
    let ln_fact = |k: u32| (1..=k).map(|v| f64::from(v).ln()).sum::<f64>();
    system
        .polynomials()
        .iter()
        .map(|p| {
            let d = p.degree();
            p.terms()
                .iter()
                .map(|t| {
                    let a: u32 = t.exps.iter().sum();
                    let w = t.exps.iter().map(|&e| ln_fact(e)).sum::<f64>() + ln_fact(d - a)
                        - ln_fact(d);
                    t.coef.norm_sqr() * w.exp()
                })
                .sum::<f64>()
        })
        .sum::<f64>()
        .sqrt()
}

/// The alpha test of `system` at affine `x`; None where Df(x) is singular or x not finite.
pub fn alpha_test(system: &PolynomialSystem, x: &[C64]) -> Option<Certificate> {
    alpha_test_with(system, bombieri_weyl(system), x)
}

/// [`alpha_test`] with the system's Bombieri-Weyl norm computed once by the caller (a solve
/// tests every endpoint against the same system).
pub fn alpha_test_with(
    system: &PolynomialSystem,
    bombieri_weyl: f64,
    x: &[C64],
) -> Option<Certificate> {
    let n = system.n();
    let m = n + 1;
    let zero = C64::new(0.0, 0.0);
    let mut z = vec![C64::new(1.0, 0.0); m];
    z[1..].copy_from_slice(x);
    let (mut f, mut jh) = (vec![zero; n], vec![zero; n * m]);
    let mut ws = vec![zero; system.workspace()];
    system.evaluate_homogeneous(&z, &mut f, &mut jh, &mut ws);
    // The affine Jacobian: the homogeneous one without the z_0 column.
    let mut lu = vec![zero; n * n];
    for i in 0..n {
        for j in 0..n {
            lu[i * n + j] = jh[i * m + j + 1];
        }
    }
    let mut perm = vec![0; n];
    if !lu_in_place(&mut lu, n, &mut perm) {
        return None;
    }
    let mut scratch = vec![zero; n];
    let mut step = f.clone();
    lu_solve(&lu, n, &perm, &mut step, &mut scratch);
    let beta = step.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    let x1 = (1.0 + x.iter().map(|c| c.norm_sqr()).sum::<f64>()).sqrt();
    let degrees = system.degrees();
    // |Df^(-1) Delta|_F: column j of Df^(-1) scaled by Delta_j.
    let mut frob = 0.0;
    let mut col = vec![zero; n];
    for (j, &d) in degrees.iter().enumerate() {
        col.iter_mut().for_each(|c| *c = zero);
        col[j] = C64::new(1.0, 0.0);
        lu_solve(&lu, n, &perm, &mut col, &mut scratch);
        let delta = f64::from(d).sqrt() * x1.powi(d as i32 - 1);
        frob += col.iter().map(|c| c.norm_sqr()).sum::<f64>() * delta * delta;
    }
    let mu = (bombieri_weyl * frob.sqrt()).max(1.0);
    let big_d = f64::from(*degrees.iter().max()?);
    let gamma = mu * big_d.powf(1.5) / (2.0 * x1);
    let alpha = beta * gamma;
    (alpha.is_finite() && beta.is_finite()).then_some(Certificate { beta, gamma, alpha })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::homotopy::Polynomial;

    #[test]
    fn the_gamma_bound_holds_for_a_cubic_and_a_root_is_certified_where_a_far_point_is_not() {
        // f = x^3 - 7 x + 6 = (x - 1)(x - 2)(x + 3); exactly,
        // gamma(x) = max(|f''/(2 f')|, |f'''/(6 f')|^(1/2)).
        let p = Polynomial::real(1, [(1.0, vec![3]), (-7.0, vec![1]), (6.0, vec![0])]).unwrap();
        let s = PolynomialSystem::new(vec![p]).unwrap();
        for x in [1.0f64, 2.0 + 1e-9, -3.0, 0.3, 5.0] {
            let fp = 3.0 * x * x - 7.0;
            let exact = (6.0 * x / (2.0 * fp)).abs().max((1.0 / fp).abs().sqrt());
            let c = alpha_test(&s, &[C64::new(x, 0.0)]).unwrap();
            assert!(
                c.gamma >= exact,
                "x = {x}: bound {} below gamma {exact}",
                c.gamma
            );
        }
        assert!(alpha_test(&s, &[C64::new(1.0 + 1e-12, 0.0)])
            .unwrap()
            .certified());
        assert!(!alpha_test(&s, &[C64::new(1.4, 0.0)]).unwrap().certified());
        // f' = 0 at x = sqrt(7/3): no certificate.
        assert!(
            alpha_test(&s, &[C64::new((7.0f64 / 3.0).sqrt(), 0.0)]).is_none_or(|c| !c.certified())
        );
    }
}
