//! Named polynomial systems with known solution counts, the homotopy's test and benchmark
//! cases: Katsura-n (2^n solutions, all finite: the Bezout number) and cyclic-n (cyclic-5:
//! 70 isolated solutions of 120 paths).

use super::polynomial::{Polynomial, PolynomialSystem};

/// The exponents of the product of `vars` (repeats multiply) in `n` variables.
fn monomial(n: usize, vars: &[usize]) -> Vec<u32> {
    let mut e = vec![0; n];
    for &v in vars {
        e[v] += 1;
    }
    e
}

/// Katsura-n: n + 1 unknowns x_0..x_n with sum_(l=-n..n) x_|l| = 1 and, for m = 0..n-1,
/// sum_(l=-n..n) x_|l| x_|m-l| = x_m (x_k = 0 for k > n): 2^n solutions.
pub fn katsura(n: usize) -> PolynomialSystem {
    let v = n + 1;
    let ni = n as i64;
    let mut polys = Vec::with_capacity(v);
    let mut linear = vec![(-1.0, vec![0; v])];
    for l in -ni..=ni {
        linear.push((1.0, monomial(v, &[l.unsigned_abs() as usize])));
    }
    polys.push(Polynomial::real(v, linear).expect("n + 1 exponents"));
    for m in 0..ni {
        let mut terms = vec![(-1.0, monomial(v, &[m as usize]))];
        for l in -ni..=ni {
            let k = (m - l).unsigned_abs() as usize;
            if k <= n {
                terms.push((1.0, monomial(v, &[l.unsigned_abs() as usize, k])));
            }
        }
        polys.push(Polynomial::real(v, terms).expect("n + 1 exponents"));
    }
    PolynomialSystem::new(polys).expect("square")
}

/// Cyclic-n: the cyclic sums sum_i x_i x_(i+1) ... x_(i+k-1) vanish for k = 1..n-1 and
/// x_1 x_2 ... x_n = 1 (indices mod n).
pub fn cyclic(n: usize) -> PolynomialSystem {
    let mut polys = Vec::with_capacity(n);
    for k in 1..n {
        let terms = (0..n).map(|i| {
            let vars: Vec<usize> = (0..k).map(|j| (i + j) % n).collect();
            (1.0, monomial(n, &vars))
        });
        polys.push(Polynomial::real(n, terms).expect("n exponents"));
    }
    polys.push(Polynomial::real(n, [(1.0, vec![1; n]), (-1.0, vec![0; n])]).expect("n exponents"));
    PolynomialSystem::new(polys).expect("square")
}
