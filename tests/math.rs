//! The numerical helpers of the hot loops against their plain definitions.

use centrode::math::{hermite_extrapolate, max_abs, max_abs_diff, sin_cos_step};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn hermite_extrapolation_is_exact_for_polynomials(
        c in proptest::collection::vec(-2.0f64..2.0, 8),
        h0 in 0.005f64..0.05, h1 in 0.005f64..0.05, h2 in 0.005f64..0.05, frac in -2.0f64..2.0,
        sign in prop_oneof![Just(1.0), Just(-1.0)],
    ) {
        // A septic from three earlier points, a quintic from two, a cubic from one, a line from
        // none, extrapolated up to twice the last step ahead (as the sweep predicts; farther
        // out the divided differences amplify rounding as (s / h)^7: a wrong coefficient errs
        // by far more than the tolerance, which allows for that rounding).
        let (h0, h1, h2) = (sign * h0, sign * h1, sign * h2);
        let s = frac * h0;
        let poly = |deg: usize, t: f64| (0..=deg).rev().fold(0.0, |a, k| a * t + c[k]);
        let slope = |deg: usize, t: f64| {
            (1..=deg).rev().fold(0.0, |a, k| a * t + k as f64 * c[k])
        };
        let at = |deg: usize, t: f64| (poly(deg, t), slope(deg, t));
        let earlier = |deg: usize| {
            let (f1, d1) = at(deg, -h0);
            let (f2, d2) = at(deg, -h0 - h1);
            let (f3, d3) = at(deg, -h0 - h1 - h2);
            [Some((f1, d1, h0)), Some((f2, d2, h1)), Some((f3, d3, h2))]
        };
        let p7 = hermite_extrapolate(at(7, 0.0), earlier(7), s);
        prop_assert!((p7 - poly(7, s)).abs() < 1e-8, "{} {}", p7, poly(7, s));
        let e5 = earlier(5);
        let p5 = hermite_extrapolate(at(5, 0.0), [e5[0], e5[1], None], s);
        prop_assert!((p5 - poly(5, s)).abs() < 1e-9, "{} {}", p5, poly(5, s));
        let p3 = hermite_extrapolate(at(3, 0.0), [earlier(3)[0], None, None], s);
        prop_assert!((p3 - poly(3, s)).abs() < 1e-9, "{} {}", p3, poly(3, s));
        let p1 = hermite_extrapolate(at(1, 0.0), [None, None, None], s);
        prop_assert!((p1 - poly(1, s)).abs() < 1e-12);
    }

    #[test]
    fn sin_cos_step_matches_sin_cos(angle in -10.0f64..10.0, delta in -0.08f64..0.08) {
        let (s, c) = sin_cos_step(angle.sin_cos(), angle + delta, delta);
        let (se, ce) = (angle + delta).sin_cos();
        // A few ulp: angle + delta itself is rounded, and so is the angle sum.
        prop_assert!((s - se).abs() < 2e-15 && (c - ce).abs() < 2e-15, "{s} {se} {c} {ce}");
    }

    #[test]
    fn lane_maxima_match_a_plain_fold(v in proptest::collection::vec(-1e3f64..1e3, 0..17),
                                      w in proptest::collection::vec(-1e3f64..1e3, 17)) {
        let plain = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        prop_assert_eq!(max_abs(&v), plain);
        let diff = v.iter().zip(&w).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        prop_assert_eq!(max_abs_diff(&v, &w), diff);
    }
}

#[test]
fn lane_maxima_pass_over_nan() {
    assert_eq!(max_abs(&[1.0, f64::NAN, -3.0]), 3.0);
    assert_eq!(max_abs(&[]), 0.0);
}

#[test]
fn hermite_extrapolation_error_falls_as_the_eighth_power_of_the_step() {
    // sin extrapolated one step ahead from three earlier points: error O(h^8); from two, O(h^6).
    let err = |h: f64, points: usize| {
        let at = |t: f64| (t.sin(), t.cos());
        let earlier = |k: f64| {
            let (f, d) = at(1.0 - k * h);
            Some((f, d, h))
        };
        let mut history = [earlier(1.0), earlier(2.0), earlier(3.0)];
        if points == 2 {
            history[2] = None;
        }
        let p = hermite_extrapolate(at(1.0), history, h);
        (p - (1.0 + h).sin()).abs()
    };
    for (points, lo, hi, h) in [(3, 7.5, 8.5, 0.16), (2, 5.5, 6.5, 0.04)] {
        let (e1, e2) = (err(h, points), err(h / 2.0, points));
        let order = (e1 / e2).log2();
        assert!(
            (lo..hi).contains(&order),
            "{points} points: order {order} ({e1:e}, {e2:e})"
        );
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
        let mut rng = crate::common::Rng(seed | 1);
        let jac: Vec<f64> = (0..n * n)
            .map(|_| if rng.uniform(0.0, 1.0) < density { rng.uniform(-3.0, 3.0) } else { 0.0 })
            .collect();
        let r: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let (mut g, mut h) = (vec![f64::NAN; n], vec![f64::NAN; n * n]);
        centrode::linalg::normal_equations(&jac, &r, n, &mut g, &mut h);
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
        let mut rng = crate::common::Rng(seed | 1);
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
        let ok = centrode::linalg::lu_factor(&mut lu, n, &mut piv).is_ok();
        prop_assert_eq!(ok, reference_lu(&mut lr, n, &mut pr));
        prop_assert!(!(ok && zero_column));
        if ok {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&lu), bits(&lr));
            prop_assert_eq!(&piv, &pr);
            let (mut x, mut xr) = (b.clone(), b.clone());
            centrode::linalg::lu_solve(&lu, n, &piv, &mut x);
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
            centrode::linalg::lu_solve_transpose(&lu, n, &piv, &mut y);
            let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
                * y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for j in 0..n {
                let r: f64 = (0..n).map(|i| a[i * n + j] * y[i]).sum::<f64>() - b[j];
                prop_assert!(r.abs() <= 1e-11 * n as f64 * scale.max(1.0), "column {} residual {}", j, r);
            }
        }
    }
}
