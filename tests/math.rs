//! The numerical helpers of the hot loops against their plain definitions.

use centrode::math::{max_abs, max_abs_diff, sin_cos_step};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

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
