//! Sparse multivariate polynomials with complex coefficients and their homogenised evaluation
//! with exact derivatives.
//!
//! A polynomial in x = (x_1, ..., x_n) is a sum of terms c x^e; of total degree d, its
//! homogenisation in z = (z_0, ..., z_n) is f^(z) = sum c z_0^(d - |e|) z^e, with
//! f(x) = f^(1, x). Its derivative in z_j is sum c e_j z_j^(e_j - 1) prod_(l != j) z_l^(e_l),
//! formed from prefix and suffix products (no division, so exact at z_j = 0).

use super::C64;

/// One term: coefficient and exponents of x_1..x_n.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// The coefficient.
    pub coef: C64,
    /// The exponent of each of the n variables.
    pub exps: Vec<u32>,
}

/// A polynomial in n variables.
#[derive(Debug, Clone, PartialEq)]
pub struct Polynomial {
    n: usize,
    terms: Vec<Term>,
    degree: u32,
}

/// Why a polynomial or a system cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolynomialError {
    /// A term's exponents do not number the variables.
    #[error("term {term} has {got} exponents for {n} variables")]
    Exponents {
        /// The term (from 1).
        term: usize,
        /// Its number of exponents.
        got: usize,
        /// The number of variables.
        n: usize,
    },
    /// A coefficient is not finite.
    #[error("term {term} has a coefficient that is not finite")]
    Coefficient {
        /// The term (from 1).
        term: usize,
    },
    /// A system is not square, or a polynomial is in another number of variables.
    #[error("{0}")]
    Shape(String),
    /// A polynomial is constant (no solution or every point).
    #[error("equation {0} is constant")]
    Constant(usize),
}

impl Polynomial {
    /// The polynomial sum of `terms` (coefficient, exponents of the n variables); terms with a
    /// zero coefficient are dropped.
    pub fn new(
        n: usize,
        terms: impl IntoIterator<Item = (C64, Vec<u32>)>,
    ) -> Result<Polynomial, PolynomialError> {
        let mut out = Vec::new();
        for (k, (coef, exps)) in terms.into_iter().enumerate() {
            if exps.len() != n {
                return Err(PolynomialError::Exponents {
                    term: k + 1,
                    got: exps.len(),
                    n,
                });
            }
            if !(coef.re.is_finite() && coef.im.is_finite()) {
                return Err(PolynomialError::Coefficient { term: k + 1 });
            }
            if coef != C64::new(0.0, 0.0) {
                out.push(Term { coef, exps });
            }
        }
        let degree = out
            .iter()
            .map(|t| t.exps.iter().sum::<u32>())
            .max()
            .unwrap_or(0);
        Ok(Polynomial {
            n,
            terms: out,
            degree,
        })
    }

    /// A polynomial of real coefficients.
    pub fn real(
        n: usize,
        terms: impl IntoIterator<Item = (f64, Vec<u32>)>,
    ) -> Result<Polynomial, PolynomialError> {
        Polynomial::new(n, terms.into_iter().map(|(c, e)| (C64::new(c, 0.0), e)))
    }

    /// The total degree.
    pub fn degree(&self) -> u32 {
        self.degree
    }

    /// The terms.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// The value at affine x (n entries).
    pub fn value(&self, x: &[C64]) -> C64 {
        self.terms
            .iter()
            .map(|t| {
                t.exps
                    .iter()
                    .zip(x)
                    .fold(t.coef, |p, (&e, &xi)| p * xi.powu(e))
            })
            .sum()
    }
}

/// A square system of n polynomials in n variables.
#[derive(Debug, Clone, PartialEq)]
pub struct PolynomialSystem {
    n: usize,
    polys: Vec<Polynomial>,
    /// The largest degree of any variable in any term (the powers table's size).
    max_power: u32,
}

impl PolynomialSystem {
    /// The system of `polys`, each in as many variables as there are polynomials.
    pub fn new(polys: Vec<Polynomial>) -> Result<PolynomialSystem, PolynomialError> {
        let n = polys.len();
        if n == 0 {
            return Err(PolynomialError::Shape("a system needs an equation".into()));
        }
        if let Some(i) = polys.iter().position(|p| p.n != n) {
            return Err(PolynomialError::Shape(format!(
                "equation {} is in {} variables; the system has {n} equations",
                i + 1,
                polys[i].n
            )));
        }
        if let Some(i) = polys.iter().position(|p| p.degree == 0) {
            return Err(PolynomialError::Constant(i + 1));
        }
        let max_power = polys.iter().map(|p| p.degree).max().unwrap_or(1);
        Ok(PolynomialSystem {
            n,
            polys,
            max_power,
        })
    }

    /// The number of variables (and of equations).
    pub fn n(&self) -> usize {
        self.n
    }

    /// The equations.
    pub fn polynomials(&self) -> &[Polynomial] {
        &self.polys
    }

    /// The degrees d_i.
    pub fn degrees(&self) -> Vec<u32> {
        self.polys.iter().map(|p| p.degree).collect()
    }

    /// The Bezout number prod d_i (saturating).
    pub fn bezout(&self) -> u64 {
        self.polys
            .iter()
            .fold(1u64, |b, p| b.saturating_mul(u64::from(p.degree)))
    }

    /// Workspace entries [`PolynomialSystem::evaluate_homogeneous`] needs.
    pub fn workspace(&self) -> usize {
        let m = self.n + 1;
        m * (self.max_power as usize + 1) + 2 * (m + 1)
    }

    /// The homogenised system at z (n + 1 entries, z_0 first): values in `f` (n) and the
    /// Jacobian in `jac` (row-major n x (n + 1)), with `ws` of [`PolynomialSystem::workspace`]
    /// entries.
    pub fn evaluate_homogeneous(&self, z: &[C64], f: &mut [C64], jac: &mut [C64], ws: &mut [C64]) {
        let m = self.n + 1;
        let stride = self.max_power as usize + 1;
        let (pows, rest) = ws.split_at_mut(m * stride);
        let (prefix, suffix) = rest.split_at_mut(m + 1);
        let one = C64::new(1.0, 0.0);
        for j in 0..m {
            pows[j * stride] = one;
            for k in 1..stride {
                pows[j * stride + k] = pows[j * stride + k - 1] * z[j];
            }
        }
        let zero = C64::new(0.0, 0.0);
        for (i, p) in self.polys.iter().enumerate() {
            let row = &mut jac[i * m..(i + 1) * m];
            row.iter_mut().for_each(|v| *v = zero);
            let mut value = zero;
            for t in &p.terms {
                let e0 = p.degree - t.exps.iter().sum::<u32>();
                let exp = |j: usize| if j == 0 { e0 } else { t.exps[j - 1] };
                let power = |j: usize| pows[j * stride + exp(j) as usize];
                prefix[0] = one;
                for j in 0..m {
                    prefix[j + 1] = prefix[j] * power(j);
                }
                suffix[m] = one;
                for j in (0..m).rev() {
                    suffix[j] = suffix[j + 1] * power(j);
                }
                value += t.coef * prefix[m];
                for (j, r) in row.iter_mut().enumerate() {
                    let e = exp(j);
                    if e > 0 {
                        let d = pows[j * stride + e as usize - 1] * f64::from(e);
                        *r += t.coef * prefix[j] * d * suffix[j + 1];
                    }
                }
            }
            f[i] = value;
        }
    }

    /// The affine values F(x) (n entries each).
    pub fn values(&self, x: &[C64], f: &mut [C64]) {
        for (fi, p) in f.iter_mut().zip(&self.polys) {
            *fi = p.value(x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_homogenised_jacobian_is_its_finite_differences_and_at_z0_one_the_affine_value() {
        let p1 = Polynomial::new(
            2,
            [
                (C64::new(1.0, 0.5), vec![2, 1]),
                (C64::new(-3.0, 0.0), vec![0, 1]),
                (C64::new(0.0, 2.0), vec![0, 0]),
            ],
        )
        .unwrap();
        let p2 = Polynomial::real(
            2,
            [(1.0, vec![1, 1]), (2.0, vec![1, 0]), (-1.0, vec![0, 0])],
        )
        .unwrap();
        let s = PolynomialSystem::new(vec![p1, p2]).unwrap();
        assert_eq!(s.degrees(), vec![3, 2]);
        assert_eq!(s.bezout(), 6);
        let z = [C64::new(0.7, -0.2), C64::new(0.3, 0.9), C64::new(-1.1, 0.4)];
        let mut ws = vec![C64::new(0.0, 0.0); s.workspace()];
        let (mut f, mut j) = ([C64::new(0.0, 0.0); 2], [C64::new(0.0, 0.0); 6]);
        s.evaluate_homogeneous(&z, &mut f, &mut j, &mut ws);
        for k in 0..3 {
            let h = 1e-6;
            let (mut zp, mut zm) = (z, z);
            zp[k] += C64::new(h, 0.0);
            zm[k] -= C64::new(h, 0.0);
            let (mut fp, mut fm, mut jj) = (
                [C64::new(0.0, 0.0); 2],
                [C64::new(0.0, 0.0); 2],
                [C64::new(0.0, 0.0); 6],
            );
            s.evaluate_homogeneous(&zp, &mut fp, &mut jj, &mut ws);
            s.evaluate_homogeneous(&zm, &mut fm, &mut jj, &mut ws);
            for i in 0..2 {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (fd - j[i * 3 + k]).norm() < 1e-8,
                    "{i} {k}: {fd} vs {}",
                    j[i * 3 + k]
                );
            }
        }
        // At z_0 = 1 the homogenised value is the affine one.
        let w = [C64::new(1.0, 0.0), z[1], z[2]];
        s.evaluate_homogeneous(&w, &mut f, &mut j, &mut ws);
        let mut g = [C64::new(0.0, 0.0); 2];
        s.values(&w[1..], &mut g);
        assert!((f[0] - g[0]).norm() < 1e-14 && (f[1] - g[1]).norm() < 1e-14);
        assert!(matches!(
            Polynomial::real(2, [(1.0, vec![1])]),
            Err(PolynomialError::Exponents {
                term: 1,
                got: 1,
                n: 2
            })
        ));
        let constant = Polynomial::real(1, [(1.0, vec![0])]).unwrap();
        assert_eq!(
            PolynomialSystem::new(vec![constant]),
            Err(PolynomialError::Constant(1))
        );
    }
}
