//! Linear-algebra aliases and the planar helpers used throughout: the 90-degree rotation J,
//! the planar cross product and rotation by an angle. nalgebra is named here only.

pub use nalgebra::{DMatrix, DVector};

/// A planar vector or point.
pub type Vec2 = nalgebra::Vector2<f64>;
/// A point or line of the projective plane in homogeneous coordinates (x, y, w).
pub type Vec3 = nalgebra::Vector3<f64>;

/// J v: v rotated by +90 degrees, J (x, y) = (-y, x).
#[inline]
pub fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// Point p against the line through a and b (e = b - a): its coordinate along the line from
/// a, (p - a) . e / |e|, and its signed distance from the line, (p - a) x e / |e|.
#[inline]
pub fn along_and_off(p: Vec2, a: Vec2, b: Vec2) -> (f64, f64) {
    let (u, e) = (p - a, b - a);
    let n = e.norm();
    (u.dot(&e) / n, cross(u, e) / n)
}

/// The foot of p on the line through a and b: a + ((p - a) . e / |e|^2) e, e = b - a.
#[inline]
pub fn foot_on_line(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let e = b - a;
    a + e * ((p - a).dot(&e) / e.norm_squared())
}

/// The scalar cross product a x b = a_x b_y - a_y b_x.
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// R(phi) v: v rotated counter-clockwise by phi.
#[inline]
pub fn rotate(phi: f64, v: Vec2) -> Vec2 {
    let (s, c) = phi.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Point `i` of a flat coordinate array `[x0, y0, x1, y1, ...]`.
#[inline]
pub fn point(x: &[f64], i: usize) -> Vec2 {
    Vec2::new(x[2 * i], x[2 * i + 1])
}

/// The right singular vector of the smallest singular value of the row-major n x n matrix
/// `a` (unit length, its largest entry positive) and that singular value relative to the
/// largest: the direction of the null space of a (nearly) singular Jacobian. Allocates (an
/// SVD): for rare events, not for hot loops. The matrix is scaled by a power of two (exactly)
/// to entries of order 1, and the SVD's sweeps are capped: on entries near the bottom of the
/// floating-point range it may otherwise never converge. Where it does not (or a is zero or
/// not finite), the direction is zero.
pub(crate) fn null_direction(a: &[f64], n: usize) -> (DVector<f64>, f64) {
    let a = &a[..n * n];
    let big = max_abs(a);
    if !(big.is_finite() && big > 0.0) {
        return (DVector::zeros(n), 0.0);
    }
    let scale = (2.0f64).powi(-(big.log2().round() as i32));
    let m = DMatrix::from_row_slice(n, n, a) * scale;
    let sweeps = 100 * n.max(1);
    let Some(svd) = nalgebra::SVD::try_new(m, false, true, 5.0 * f64::EPSILON, sweeps) else {
        return (DVector::zeros(n), 0.0);
    };
    let Some(v_t) = svd.v_t else {
        return (DVector::zeros(n), 0.0);
    };
    let (k, smin) =
        svd.singular_values
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |b, (i, &s)| if s < b.1 { (i, s) } else { b },
            );
    let smax = svd.singular_values.max();
    let mut v: DVector<f64> = v_t.row(k).transpose();
    let big = v
        .iter()
        .fold(0.0f64, |b, &x| if x.abs() > b.abs() { x } else { b });
    if big < 0.0 {
        v = -v;
    }
    (v, if smax > 0.0 { smin / smax } else { 0.0 })
}

/// Largest absolute entry of a slice (0 for an empty one; NaN entries are passed over).
#[inline]
pub(crate) fn max_abs(v: &[f64]) -> f64 {
    let (pairs, rest) = v.as_chunks::<2>();
    let mut m = [0.0f64; 2];
    for p in pairs {
        lane_max(&mut m, [p[0].abs(), p[1].abs()]);
    }
    finish_lanes(m, rest.first().map(|r| r.abs()))
}

/// Largest absolute difference max_i |a_i - b_i| of two slices of one length.
#[inline]
pub(crate) fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    let b = &b[..a.len()];
    let ((pa, ra), (pb, _)) = (a.as_chunks::<2>(), b.as_chunks::<2>());
    let mut m = [0.0f64; 2];
    for (p, q) in pa.iter().zip(pb) {
        lane_max(&mut m, [(p[0] - q[0]).abs(), (p[1] - q[1]).abs()]);
    }
    finish_lanes(m, ra.first().map(|r| (r - b[a.len() - 1]).abs()))
}

/// m_l = max(m_l, v_l) in two independent lanes (no serial chain of comparisons; a packed
/// maximum where the target has one). NaN entries of v leave m unchanged.
#[inline(always)]
pub(crate) fn lane_max(m: &mut [f64; 2], v: [f64; 2]) {
    for l in 0..2 {
        if v[l] > m[l] {
            m[l] = v[l];
        }
    }
}

/// The larger of the two lanes and an odd last entry.
#[inline(always)]
pub(crate) fn finish_lanes(mut m: [f64; 2], last: Option<f64>) -> f64 {
    if let Some(a) = last {
        lane_max(&mut m, [a, 0.0]);
    }
    if m[1] > m[0] {
        m[1]
    } else {
        m[0]
    }
}

/// (sin, cos) of angle + delta from `sc`, the (sin, cos) of angle, by the angle-sum formulas
/// with the Taylor polynomials of sin delta (to delta^11) and cos delta (to delta^12), whose
/// truncation is below 1e-25 for |delta| <= 0.05; for a larger step, `sin_cos` of `new_angle`
/// (= angle + delta). The rounding error is a few ulp per call.
#[inline]
pub(crate) fn sin_cos_step((s, c): (f64, f64), new_angle: f64, delta: f64) -> (f64, f64) {
    if delta.abs() > 0.05 {
        return new_angle.sin_cos();
    }
    let d2 = delta * delta;
    let term = |k: f64, inner: f64| 1.0 - d2 * (1.0 / k) * inner;
    let sd = delta * term(6.0, term(20.0, term(42.0, term(72.0, term(110.0, 1.0)))));
    let cd = term(
        2.0,
        term(12.0, term(30.0, term(56.0, term(90.0, term(132.0, 1.0))))),
    );
    (s * cd + c * sd, c * cd - s * sd)
}

/// Hermite extrapolation of a function f of one variable from its value and derivative at the
/// current point, (f, f'), and at up to three earlier ones, `history` = [(f, f', h0), (f, f', h1),
/// (f, f', h2)] (h0 the step from the first earlier point to the current one, h1 the step
/// before, h2 the one before that), to the offset s from the current point. With all three, the
/// septic in Newton form on the nodes 0, 0, -h0, -h0, -H, -H, -G, -G (H = h0 + h1, G = H + h2):
/// p(s) = f + f' s + q2 s^2 + q3 s^2 w + q4 s^2 w^2 + q5 s^2 w^2 u + q6 s^2 w^2 u^2
///        + q7 s^2 w^2 u^2 v
/// with w = s + h0, u = s + H, v = s + G and the q the confluent divided differences (exact for
/// polynomials of degree 7, error O(s^8)); with two, the quintic (the terms to q5, degree 5);
/// with one, the cubic on 0, 0, -h0, -h0 (degree 3); linear without history (or with a zero
/// step).
pub(crate) fn hermite_extrapolate(
    (fc, dc): (f64, f64),
    history: [Option<(f64, f64, f64)>; 3],
    s: f64,
) -> f64 {
    let linear = fc + s * dc;
    let Some((f1, d1, h0)) = history[0] else {
        return linear;
    };
    if h0 == 0.0 {
        return linear;
    }
    // Every node difference is -h0, -h1 or -H.
    let i0 = -1.0 / h0;
    let g1 = (f1 - fc) * i0;
    let q2 = (g1 - dc) * i0;
    let q2b = (d1 - g1) * i0;
    let q3 = (q2b - q2) * i0;
    let s2 = s * s;
    let w = s + h0;
    let Some((f2, d2, h1)) = history[1] else {
        return linear + s2 * (q2 + w * q3);
    };
    let big_h = h0 + h1;
    if h1 == 0.0 || big_h == 0.0 {
        return linear + s2 * (q2 + w * q3);
    }
    let (i1, ih) = (-1.0 / h1, -1.0 / big_h);
    let g2 = (f2 - f1) * i1;
    let q2c = (g2 - d1) * i1;
    let q2d = (d2 - g2) * i1;
    let q3b = (q2c - q2b) * ih;
    let q3c = (q2d - q2c) * i1;
    let q4 = (q3b - q3) * ih;
    let q4b = (q3c - q3b) * ih;
    let q5 = (q4b - q4) * ih;
    let u = s + big_h;
    let quintic = |q5: f64| linear + s2 * (q2 + w * (q3 + w * (q4 + u * q5)));
    let Some((f3, d3, h2)) = history[2] else {
        return quintic(q5);
    };
    let (h12, big_g) = (h1 + h2, big_h + h2);
    if h2 == 0.0 || h12 == 0.0 || big_g == 0.0 {
        return quintic(q5);
    }
    // The node differences beyond: -h2, -(h1 + h2) and -G.
    let (i2, i12, ig) = (-1.0 / h2, -1.0 / h12, -1.0 / big_g);
    let g3 = (f3 - f2) * i2;
    let q2e = (g3 - d2) * i2;
    let q2f = (d3 - g3) * i2;
    let q3d = (q2e - q2d) * i12;
    let q3e = (q2f - q2e) * i2;
    let q4c = (q3d - q3c) * i12;
    let q4d = (q3e - q3d) * i12;
    let q5b = (q4c - q4b) * ig;
    let q5c = (q4d - q4c) * i12;
    let q6 = (q5b - q5) * ig;
    let q6b = (q5c - q5b) * ig;
    let q7 = (q6b - q6) * ig;
    quintic(q5 + u * (q6 + (s + big_g) * q7))
}

#[cfg(test)]
mod tests {
    //! The numerical helpers of the hot loops against their plain definitions.

    use super::*;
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
}
