//! Dense LU factorisation with partial pivoting, in place on caller-owned memory, and the
//! normal equations of least squares for sparse rows.
//!
//! The position solver factorises the square Jacobian Phi_q at every Newton step. nalgebra's
//! decompositions take their matrix by value, which for dynamic sizes means an allocation per
//! step; this kernel works on a workspace the sweep owns, so a sweep allocates nothing. The
//! sizes of planar linkages (2 to 16 coordinates) are compiled with the size a constant, so
//! that their short loops unroll (the same operations in the same order: the same bits).

/// The matrix is singular to working precision: the pivot of column `column` is zero or
/// negligible against the largest entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singular {
    pub column: usize,
}

/// Calls `$f` with its size argument (the last) a constant for the small sizes of planar
/// linkages (two coordinates per moving point), so that the compiler unrolls the loops of
/// each; the same operations in the same order as for any other size. Used by the LU kernels
/// and the normal equations.
macro_rules! with_small_size {
    ($n:expr, $f:ident($($arg:expr),*)) => {
        match $n {
            2 => $f($($arg,)* 2),
            4 => $f($($arg,)* 4),
            6 => $f($($arg,)* 6),
            8 => $f($($arg,)* 8),
            10 => $f($($arg,)* 10),
            12 => $f($($arg,)* 12),
            14 => $f($($arg,)* 14),
            16 => $f($($arg,)* 16),
            n => $f($($arg,)* n),
        }
    };
}

/// Factorises the row-major n x n matrix `a` in place (L unit-lower and U upper), recording
/// the row permutation in `piv`.
pub fn lu_factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> Result<(), Singular> {
    with_small_size!(n, factor(a, piv))
}

#[inline(always)]
fn factor(a: &mut [f64], piv: &mut [usize], n: usize) -> Result<(), Singular> {
    debug_assert!(a.len() >= n * n && piv.len() >= n);
    let scale = a[..n * n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tiny = scale * 1e-13;
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN pivot counts as singular
        if !(best > tiny) {
            return Err(Singular { column: k });
        }
        piv[k] = p;
        if p != k {
            let (top, bottom) = a.split_at_mut(p * n);
            top[k * n..k * n + n].swap_with_slice(&mut bottom[..n]);
        }
        let d = 1.0 / a[k * n + k];
        let (top, bottom) = a.split_at_mut((k + 1) * n);
        let pivot_row = &top[k * n + k + 1..k * n + n];
        for row in bottom[..(n - k - 1) * n].chunks_exact_mut(n) {
            let f = row[k] * d;
            row[k] = f;
            if f != 0.0 {
                for (r, &u) in row[k + 1..].iter_mut().zip(pivot_row) {
                    *r -= f * u;
                }
            }
        }
    }
    Ok(())
}

/// Solves A x = b in place (`b` becomes x) with the factors of [`lu_factor`].
pub fn lu_solve(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    with_small_size!(n, solve(a, piv, b))
}

#[inline(always)]
fn solve(a: &[f64], piv: &[usize], b: &mut [f64], n: usize) {
    for k in 0..n {
        b.swap(k, piv[k]);
    }
    for i in 0..n {
        let row = &a[i * n..i * n + i];
        let s: f64 = row.iter().zip(&b[..i]).map(|(l, x)| l * x).sum();
        b[i] -= s;
    }
    for i in (0..n).rev() {
        let row = &a[i * n + i + 1..i * n + n];
        let s: f64 = row.iter().zip(&b[i + 1..n]).map(|(u, x)| u * x).sum();
        b[i] = (b[i] - s) / a[i * n + i];
    }
}

/// Solves A^T x = b in place with the factors of [`lu_factor`] (for adjoints).
pub fn lu_solve_transpose(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    with_small_size!(n, solve_transpose(a, piv, b))
}

#[inline(always)]
fn solve_transpose(a: &[f64], piv: &[usize], b: &mut [f64], n: usize) {
    // A = P^T L U, so A^T = U^T L^T P: solve U^T y = b, L^T w = y, x = P^T w.
    for i in 0..n {
        let mut s = b[i];
        for j in 0..i {
            s -= a[j * n + i] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= a[j * n + i] * b[j];
        }
        b[i] = s;
    }
    for k in (0..n).rev() {
        b.swap(k, piv[k]);
    }
}

/// Factorises the symmetric row-major n x n matrix `a` in place as L L^T (L in the lower
/// triangle, the upper triangle left as it was); fails at the first non-positive pivot, so
/// it also tests positive definiteness (a damped Newton matrix that is not is no model of a
/// minimum).
pub fn cholesky_factor(a: &mut [f64], n: usize) -> Result<(), Singular> {
    with_small_size!(n, cholesky(a))
}

#[inline(always)]
fn cholesky(a: &mut [f64], n: usize) -> Result<(), Singular> {
    debug_assert!(a.len() >= n * n);
    let scale = (0..n).fold(0.0f64, |m, i| m.max(a[i * n + i].abs()));
    let tiny = scale * 1e-14;
    for j in 0..n {
        let row_j = &mut a[j * n..j * n + n];
        let d = row_j[j] - row_j[..j].iter().map(|v| v * v).sum::<f64>();
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN pivot fails too
        if !(d > tiny) {
            return Err(Singular { column: j });
        }
        let d = d.sqrt();
        row_j[j] = d;
        for i in j + 1..n {
            let (upper, lower) = a.split_at_mut(i * n);
            let row_j = &upper[j * n..j * n + j + 1];
            let row_i = &mut lower[..n];
            let s: f64 = row_i[..j].iter().zip(&row_j[..j]).map(|(x, y)| x * y).sum();
            row_i[j] = (row_i[j] - s) / row_j[j];
        }
    }
    Ok(())
}

/// Solves A x = b in place (`b` becomes x) with the factor of [`cholesky_factor`].
pub fn cholesky_solve(a: &[f64], n: usize, b: &mut [f64]) {
    with_small_size!(n, cholesky_solve_of(a, b))
}

#[inline(always)]
fn cholesky_solve_of(a: &[f64], b: &mut [f64], n: usize) {
    for i in 0..n {
        let s: f64 = a[i * n..i * n + i]
            .iter()
            .zip(&b[..i])
            .map(|(l, x)| l * x)
            .sum();
        b[i] = (b[i] - s) / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
}

/// The normal equations of least squares: g = J^T r and H = J^T J for the row-major n x n
/// matrix J, row by row over the nonzero entries of each row (a constraint row touches a few
/// points only: O(n k^2) for k nonzeros per row instead of O(n^3)). Each entry is summed over
/// the rows in increasing order, as the dense product sums it, with the zero products left out
/// (which does not change a sum): the result is the dense product's, bit for bit.
pub fn normal_equations(jac: &[f64], r: &[f64], n: usize, grad: &mut [f64], h: &mut [f64]) {
    with_small_size!(n, normal_equations_of(jac, r, grad, h))
}

#[inline(always)]
fn normal_equations_of(jac: &[f64], r: &[f64], grad: &mut [f64], h: &mut [f64], n: usize) {
    grad[..n].fill(0.0);
    h[..n * n].fill(0.0);
    // A row's nonzero columns; constraint rows have at most a few (a distance: four).
    const MAX_NONZEROS: usize = 16;
    let mut cols = [0usize; MAX_NONZEROS];
    for (i, row) in jac[..n * n].chunks_exact(n).enumerate() {
        let (mut k, mut dense) = (0, false);
        for (c, &v) in row.iter().enumerate() {
            if v != 0.0 {
                if k == MAX_NONZEROS {
                    dense = true;
                    break;
                }
                cols[k] = c;
                k += 1;
            }
        }
        if dense {
            // A dense row: every column.
            for (a, &ja) in row.iter().enumerate() {
                grad[a] += ja * r[i];
                for (b, &jb) in row.iter().enumerate().skip(a) {
                    h[a * n + b] += ja * jb;
                }
            }
            continue;
        }
        for (ia, &a) in cols[..k].iter().enumerate() {
            let ja = row[a];
            grad[a] += ja * r[i];
            for &b in &cols[ia..k] {
                h[a * n + b] += ja * row[b];
            }
        }
    }
    for a in 0..n {
        for b in a + 1..n {
            h[b * n + a] = h[a * n + b];
        }
    }
}

#[cfg(test)]
mod tests {
    //! The kernels against the textbook algorithms, bit for bit.

    use super::*;
    use proptest::prelude::*;

    /// Uniform draws from the generator the optimizers use (ChaCha8, seeded).
    struct Rng(rand_chacha::ChaCha8Rng);

    impl Rng {
        fn new(seed: u64) -> Rng {
            use rand::SeedableRng;
            Rng(rand_chacha::ChaCha8Rng::seed_from_u64(seed))
        }

        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            use rand::Rng as _;
            lo + (hi - lo) * self.0.random::<f64>()
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        #[test]
        fn normal_equations_equal_the_dense_products_bit_for_bit(
            n in 1usize..20,
            seed in any::<u64>(),
            density in 0.05f64..1.0,
        ) {
            // Random rows, mostly sparse (and some denser than the sparse path's limit).
            let mut rng = Rng::new(seed);
            let jac: Vec<f64> = (0..n * n)
                .map(|_| if rng.uniform(0.0, 1.0) < density { rng.uniform(-3.0, 3.0) } else { 0.0 })
                .collect();
            let r: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let (mut g, mut h) = (vec![f64::NAN; n], vec![f64::NAN; n * n]);
            normal_equations(&jac, &r, n, &mut g, &mut h);
            for a in 0..n {
                let ga = (0..n).fold(0.0, |s, i| s + jac[i * n + a] * r[i]);
                prop_assert_eq!(g[a].to_bits(), ga.to_bits(), "g[{}]", a);
                for b in 0..n {
                    let hab = (0..n).fold(0.0, |s, i| s + jac[i * n + a] * jac[i * n + b]);
                    prop_assert_eq!(h[a * n + b].to_bits(), hab.to_bits(), "h[{}][{}]", a, b);
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        #[test]
        fn cholesky_solves_positive_definite_systems_and_rejects_indefinite_ones(
            n in 1usize..18,
            seed in any::<u64>(),
            shift in -2.0f64..2.0,
        ) {
            // A = B^T B + shift * I: positive definite for shift > 0, indefinite when shift
            // is below -(smallest eigenvalue of B^T B).
            let mut rng = Rng::new(seed);
            let b: Vec<f64> = (0..n * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let mut a = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    a[i * n + j] = (0..n).map(|k| b[k * n + i] * b[k * n + j]).sum::<f64>();
                }
                a[i * n + i] += shift;
            }
            let rhs: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let mut l = a.clone();
            let factored = cholesky_factor(&mut l, n).is_ok();
            // The reference: positive definite iff every leading minor's LU pivot (no
            // pivoting) is positive; the smallest pivot met says how near singular it is.
            let mut u = a.clone();
            let mut pd = true;
            let mut smallest = f64::INFINITY;
            let scale = (0..n).fold(0.0f64, |m, i| m.max(a[i * n + i].abs())).max(1e-300);
            for k in 0..n {
                smallest = smallest.min(u[k * n + k]);
                if u[k * n + k] <= 1e-14 * n as f64 {
                    pd = false;
                    break;
                }
                for i in k + 1..n {
                    let f = u[i * n + k] / u[k * n + k];
                    for j in k..n {
                        u[i * n + j] -= f * u[k * n + j];
                    }
                }
            }
            if shift > 1e-6 {
                prop_assert!(factored);
            }
            // Where the two disagree the matrix is singular to rounding: a factored matrix
            // has no pivot clearly negative, a rejected one none clearly positive.
            let rounding = 1e-9 * scale;
            if factored {
                prop_assert!(pd || smallest >= -rounding, "factored with pivot {}", smallest);
                let mut x = rhs.clone();
                cholesky_solve(&l, n, &mut x);
                for i in 0..n {
                    let ax: f64 = (0..n).map(|j| a[i * n + j] * x[j]).sum();
                    let scale = 1.0 + (0..n).map(|j| (a[i * n + j] * x[j]).abs()).sum::<f64>();
                    prop_assert!((ax - rhs[i]).abs() <= 1e-9 * scale, "row {}: {} vs {}", i, ax, rhs[i]);
                }
            } else {
                prop_assert!(!pd || smallest <= rounding, "rejected with every pivot at least {}", smallest);
            }
        }
    }

    /// The textbook LU factorisation with partial pivoting (first largest pivot, rows swapped,
    /// multipliers in place) and its solve, written plainly: the reference for the kernel, which
    /// must give the same bits at every size (sizes of linkages are compiled unrolled).
    fn reference_lu(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
        let tiny = a.iter().fold(0.0f64, |m, v| m.max(v.abs())) * 1e-13;
        for k in 0..n {
            let mut p = k;
            for i in k + 1..n {
                if a[i * n + k].abs() > a[p * n + k].abs() {
                    p = i;
                }
            }
            #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN pivot counts as singular
            if !(a[p * n + k].abs() > tiny) {
                return false;
            }
            piv[k] = p;
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            let d = 1.0 / a[k * n + k];
            for i in k + 1..n {
                let f = a[i * n + k] * d;
                a[i * n + k] = f;
                if f != 0.0 {
                    for j in k + 1..n {
                        a[i * n + j] -= f * a[k * n + j];
                    }
                }
            }
        }
        true
    }

    fn reference_solve(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
        for k in 0..n {
            b.swap(k, piv[k]);
        }
        for i in 0..n {
            let s: f64 = (0..i).map(|j| a[i * n + j] * b[j]).sum();
            b[i] -= s;
        }
        for i in (0..n).rev() {
            let s: f64 = (i + 1..n).map(|j| a[i * n + j] * b[j]).sum();
            b[i] = (b[i] - s) / a[i * n + i];
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn lu_factor_and_solve_equal_the_textbook_algorithm_bit_for_bit(
            n in 1usize..19,
            seed in any::<u64>(),
            zero_column in any::<bool>(),
        ) {
            let mut rng = Rng::new(seed);
            let mut a: Vec<f64> = (0..n * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            if zero_column {
                // Singular: the kernel must say so where the reference does.
                let c = (seed % n as u64) as usize;
                for i in 0..n {
                    a[i * n + c] = 0.0;
                }
            }
            let b: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let (mut lu, mut piv) = (a.clone(), vec![0; n]);
            let (mut lr, mut pr) = (a.clone(), vec![0; n]);
            let ok = lu_factor(&mut lu, n, &mut piv).is_ok();
            prop_assert_eq!(ok, reference_lu(&mut lr, n, &mut pr));
            prop_assert!(!(ok && zero_column));
            if ok {
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                prop_assert_eq!(bits(&lu), bits(&lr));
                prop_assert_eq!(&piv, &pr);
                let (mut x, mut xr) = (b.clone(), b.clone());
                lu_solve(&lu, n, &piv, &mut x);
                reference_solve(&lr, n, &pr, &mut xr);
                prop_assert_eq!(bits(&x), bits(&xr));
                // And it solves the system (backward error of partial pivoting).
                let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
                    * x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for i in 0..n {
                    let r: f64 = (0..n).map(|j| a[i * n + j] * x[j]).sum::<f64>() - b[i];
                    prop_assert!(r.abs() <= 1e-11 * n as f64 * scale.max(1.0), "row {} residual {}", i, r);
                }
                // The transposed system A^T y = b from the same factors.
                let mut y = b.clone();
                lu_solve_transpose(&lu, n, &piv, &mut y);
                let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
                    * y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for j in 0..n {
                    let r: f64 = (0..n).map(|i| a[i * n + j] * y[i]).sum::<f64>() - b[j];
                    prop_assert!(r.abs() <= 1e-11 * n as f64 * scale.max(1.0), "column {} residual {}", j, r);
                }
            }
        }
    }
}
