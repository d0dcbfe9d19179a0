//! Dense complex linear systems in place: LU with partial pivoting on a row-major matrix held
//! in a caller's buffer (no allocation), and the condition-number estimate used to classify
//! endpoints.

use super::C64;

/// Factors the row-major n x n matrix `a` in place (L below the diagonal with unit diagonal,
/// U on and above it), the row permutation in `perm`. Returns false where a pivot is exactly
/// zero (singular to working precision).
pub fn lu_in_place(a: &mut [C64], n: usize, perm: &mut [usize]) -> bool {
    for (i, p) in perm.iter_mut().enumerate().take(n) {
        *p = i;
    }
    for k in 0..n {
        let (mut best, mut at) = (0.0, k);
        for i in k..n {
            let v = a[i * n + k].norm();
            if v > best {
                (best, at) = (v, i);
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        if at != k {
            for j in 0..n {
                a.swap(k * n + j, at * n + j);
            }
            perm.swap(k, at);
        }
        let pivot = a[k * n + k];
        for i in k + 1..n {
            let l = a[i * n + k] / pivot;
            a[i * n + k] = l;
            if l != C64::new(0.0, 0.0) {
                for j in k + 1..n {
                    let u = a[k * n + j];
                    a[i * n + j] -= l * u;
                }
            }
        }
    }
    true
}

/// Solves (P^T L U) x = b with the factors of [`lu_in_place`]: `b` is overwritten by x
/// (`scratch`: n entries).
pub fn lu_solve(lu: &[C64], n: usize, perm: &[usize], b: &mut [C64], scratch: &mut [C64]) {
    for i in 0..n {
        scratch[i] = b[perm[i]];
    }
    for i in 0..n {
        let mut s = scratch[i];
        for j in 0..i {
            s -= lu[i * n + j] * scratch[j];
        }
        scratch[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = scratch[i];
        for j in i + 1..n {
            s -= lu[i * n + j] * scratch[j];
        }
        scratch[i] = s / lu[i * n + i];
    }
    b[..n].copy_from_slice(&scratch[..n]);
}

/// The 1-norm condition number ||A||_1 ||A^(-1)||_1 of the matrix whose factors are `lu`
/// (`a` the matrix itself), A^(-1) formed column by column (`col`, `scratch`: n entries).
pub fn condition_1(
    a: &[C64],
    lu: &[C64],
    n: usize,
    perm: &[usize],
    col: &mut [C64],
    scratch: &mut [C64],
) -> f64 {
    let norm1 = |column: &dyn Fn(usize) -> C64| (0..n).map(|i| column(i).norm()).sum::<f64>();
    let a_norm = (0..n).map(|j| norm1(&|i| a[i * n + j])).fold(0.0, f64::max);
    let mut inv_norm = 0.0f64;
    for j in 0..n {
        col.iter_mut().for_each(|c| *c = C64::new(0.0, 0.0));
        col[j] = C64::new(1.0, 0.0);
        lu_solve(lu, n, perm, col, scratch);
        inv_norm = inv_norm.max(col.iter().map(|c| c.norm()).sum());
    }
    a_norm * inv_norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_complex_system_is_solved_and_its_condition_is_that_of_a_diagonal() {
        let c = |re: f64, im: f64| C64::new(re, im);
        let a = vec![c(0.0, 1.0), c(2.0, 0.0), c(1.0, -1.0), c(3.0, 0.5)];
        let x = [c(1.0, 2.0), c(-0.5, 0.25)];
        let mut b = vec![a[0] * x[0] + a[1] * x[1], a[2] * x[0] + a[3] * x[1]];
        let mut lu = a.clone();
        let mut perm = [0; 2];
        assert!(lu_in_place(&mut lu, 2, &mut perm));
        let mut s = [C64::new(0.0, 0.0); 2];
        lu_solve(&lu, 2, &perm, &mut b, &mut s);
        assert!((b[0] - x[0]).norm() < 1e-14 && (b[1] - x[1]).norm() < 1e-14);
        let d = vec![c(1e-6, 0.0), c(0.0, 0.0), c(0.0, 0.0), c(0.0, 2.0)];
        let mut lu = d.clone();
        assert!(lu_in_place(&mut lu, 2, &mut perm));
        let mut col = [C64::new(0.0, 0.0); 2];
        let k = condition_1(&d, &lu, 2, &perm, &mut col, &mut s);
        assert!((k - 2e6).abs() < 1e-3, "{k}");
        let mut zero = vec![C64::new(0.0, 0.0); 4];
        assert!(!lu_in_place(&mut zero, 2, &mut perm));
    }
}
