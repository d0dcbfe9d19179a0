//! Polynomial homotopy continuation on systems with known solution counts (Katsura-n: 2^n;
//! cyclic-5: 70 of 120 paths; random dense systems: the Bezout number) and against solutions
//! found independently (closed-form roots, circle intersections).

use centrode::homotopy::{solve, Endpoint, Polynomial, PolynomialSystem, SolveSettings, C64};

/// A real polynomial in n variables from (coefficient, exponents) pairs.
fn poly(n: usize, terms: Vec<(f64, Vec<u32>)>) -> Polynomial {
    Polynomial::real(n, terms).unwrap()
}

use centrode::homotopy::families::{cyclic, katsura};

fn cyclic5() -> PolynomialSystem {
    cyclic(5)
}

/// |F(x)|_inf at every nonsingular endpoint is at rounding level of the system's size.
fn residuals_small(s: &PolynomialSystem, sols: &centrode::homotopy::Solutions) -> usize {
    let mut checked = 0;
    for p in &sols.paths {
        if let Endpoint::Finite {
            x,
            nonsingular: true,
            ..
        } = &p.endpoint
        {
            let mut f = vec![C64::new(0.0, 0.0); s.n()];
            s.values(x, &mut f);
            let size = x.iter().map(|c| c.norm()).fold(1.0, f64::max);
            let r = f.iter().map(|c| c.norm()).fold(0.0, f64::max);
            assert!(
                r <= 1e-10 * size.powi(s.degrees().iter().copied().max().unwrap() as i32),
                "path {}: residual {r}",
                p.path
            );
            checked += 1;
        }
    }
    checked
}

#[test]
fn katsura_systems_have_two_to_the_n_solutions_all_found() {
    for n in 2..=6 {
        let s = katsura(n);
        assert_eq!(s.bezout(), 1 << n);
        let sols = solve(&s, &SolveSettings::default()).unwrap();
        assert_eq!(sols.distinct, 1 << n, "katsura-{n}: {sols:?}");
        assert_eq!(sols.nonsingular, 1 << n);
        assert_eq!(
            sols.certified,
            1 << n,
            "katsura-{n}: every solution certified"
        );
        assert_eq!(residuals_small(&s, &sols), 1 << n);
    }
}

#[test]
fn cyclic_five_has_seventy_solutions_and_fifty_paths_at_infinity() {
    let s = cyclic5();
    assert_eq!(s.bezout(), 120);
    let sols = solve(&s, &SolveSettings::default()).unwrap();
    assert_eq!(
        sols.distinct, 70,
        "{} distinct, {} at infinity, {} failed, {} singular",
        sols.distinct, sols.at_infinity, sols.failed, sols.singular
    );
    assert_eq!(sols.nonsingular, 70);
    assert_eq!(sols.certified, 70);
    // The 50 others go to infinity (to singular points there, winding numbers 2, 5 and 10):
    // the endgame puts every one there.
    assert_eq!(sols.at_infinity, 50);
    assert_eq!(sols.singular + sols.failed, 0);
    assert_eq!(residuals_small(&s, &sols), 70);
    // Its real solutions: the 10 of x_i in {a, b} patterns (known for cyclic-5).
    assert_eq!(sols.real, 10, "{} real", sols.real);
}

#[test]
fn a_random_dense_system_has_its_bezout_number_of_solutions_whatever_the_threads() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let n = 3;
    // Dense of degrees 2, 3, 2: every monomial of degree <= d_i with a random coefficient.
    let mut polys = Vec::new();
    for &d in &[2u32, 3, 2] {
        let mut terms = Vec::new();
        for a in 0..=d {
            for b in 0..=d - a {
                for c in 0..=d - a - b {
                    terms.push((
                        C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)),
                        vec![a, b, c],
                    ));
                }
            }
        }
        polys.push(Polynomial::new(n, terms).unwrap());
    }
    let s = PolynomialSystem::new(polys).unwrap();
    assert_eq!(s.bezout(), 12);
    let sols = solve(&s, &SolveSettings::default()).unwrap();
    assert_eq!(
        (sols.distinct, sols.nonsingular, sols.certified),
        (12, 12, 12)
    );
    assert_eq!(residuals_small(&s, &sols), 12);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let again = one.install(|| solve(&s, &SolveSettings::default()).unwrap());
    assert_eq!(again, sols, "the same bits on one thread");
}

#[test]
fn roots_of_a_cubic_and_the_intersections_of_two_circles_are_the_closed_form_ones() {
    // (x - 1)(x - 2)(x + 3) = x^3 - 7x + 6.
    let s = PolynomialSystem::new(vec![poly(
        1,
        vec![(1.0, vec![3]), (-7.0, vec![1]), (6.0, vec![0])],
    )])
    .unwrap();
    let sols = solve(&s, &SolveSettings::default()).unwrap();
    let mut roots: Vec<f64> = sols
        .paths
        .iter()
        .filter_map(|p| p.x())
        .map(|x| {
            assert!(x[0].im.abs() < 1e-12);
            x[0].re
        })
        .collect();
    roots.sort_by(f64::total_cmp);
    assert_eq!(roots.len(), 3);
    for (r, e) in roots.iter().zip([-3.0, 1.0, 2.0]) {
        assert!((r - e).abs() < 1e-12, "{r} vs {e}");
    }
    // x^2 + y^2 = 25 and (x - 4)^2 + y^2 = 9: (4, +-3)... that is x = 4, y = +-3.
    let c1 = poly(
        2,
        vec![(1.0, vec![2, 0]), (1.0, vec![0, 2]), (-25.0, vec![0, 0])],
    );
    let c2 = poly(
        2,
        vec![
            (1.0, vec![2, 0]),
            (-8.0, vec![1, 0]),
            (1.0, vec![0, 2]),
            (7.0, vec![0, 0]),
        ],
    );
    let s = PolynomialSystem::new(vec![c1, c2]).unwrap();
    let sols = solve(&s, &SolveSettings::default()).unwrap();
    // Two circles meet in two affine points and in the two circular points at infinity.
    assert_eq!(sols.distinct, 2);
    assert_eq!(sols.real, 2);
    assert_eq!(sols.at_infinity + sols.singular + sols.failed, 2);
    let mut pts: Vec<(f64, f64)> = sols
        .paths
        .iter()
        .filter(|p| p.is_nonsingular())
        .map(|p| {
            let x = p.x().unwrap();
            (x[0].re, x[1].re)
        })
        .collect();
    pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    assert!(
        (pts[0].0 - 4.0).abs() < 1e-12 && (pts[0].1 + 3.0).abs() < 1e-12,
        "{pts:?}"
    );
    assert!(
        (pts[1].0 - 4.0).abs() < 1e-12 && (pts[1].1 - 3.0).abs() < 1e-12,
        "{pts:?}"
    );
}

#[test]
fn five_poses_of_a_known_four_bar_give_back_both_of_its_dyads_and_only_rigid_ones() {
    use centrode::numeric::planar::{point, Vec2};
    use centrode::synthesis::burmester::{five_pose_dyads, Pose};
    // The crank-rocker A (0, 0), D (40, 0), B (0, 10), C (35, 30), coupler point P (20, 35):
    // its coupler's poses (P and the direction of B -> C) at crank inputs 0, 40, ..., 160.
    let (m, _) = crate::common::load_request("crank_rocker.toml");
    let phis: Vec<f64> = (0..5).map(|k| (40.0 * k as f64).to_radians()).collect();
    let request = centrode::analysis::AnalysisRequest {
        phi: phis,
        ..Default::default()
    };
    let a = centrode::analysis::analyze(&m, &request);
    let idx = |n: &str| m.point_index(n).unwrap();
    let poses: Vec<Pose> = (0..5)
        .map(|k| {
            assert!(a.sweep.assembled[k]);
            let x = a.sweep.pose(k);
            let (b, c) = (point(x, idx("B")), point(x, idx("C")));
            Pose {
                point: point(x, idx("P")),
                angle: (c.y - b.y).atan2(c.x - b.x),
            }
        })
        .collect();
    let poses: [Pose; 5] = poses.try_into().unwrap();
    let found = five_pose_dyads(&poses, 1).unwrap();
    // Six paths from the family's generic member (its two-homogeneous Bezout number), and the
    // same dyads as the sixteen of the total-degree homotopy.
    assert_eq!(found.paths, 6);
    let by_degree = centrode::synthesis::burmester::five_pose_dyads_by(
        &poses,
        1,
        centrode::synthesis::burmester::Route::TotalDegree,
    )
    .unwrap();
    assert_eq!(by_degree.paths, 16);
    assert_eq!(
        (by_degree.finite, by_degree.real),
        (found.finite, found.real)
    );
    for d in &found.dyads {
        assert!(
            by_degree
                .dyads
                .iter()
                .any(|e| (e.ground - d.ground).norm() < 1e-9 * 40.0
                    && (e.in_body - d.in_body).norm() < 1e-9 * 40.0),
            "{d:?} not found by the total degree"
        );
    }
    assert!(
        found.finite <= 4 && found.real >= 2 && found.real.is_multiple_of(2),
        "{found:?}"
    );
    // The two-homogeneous linear-product start system: 6 paths, the same dyads.
    let by_groups = centrode::synthesis::burmester::five_pose_dyads_by(
        &poses,
        1,
        centrode::synthesis::burmester::Route::TwoHomogeneous,
    )
    .unwrap();
    assert_eq!(by_groups.paths, 6);
    assert_eq!(
        (by_groups.finite, by_groups.real),
        (found.finite, found.real)
    );
    for d in &found.dyads {
        assert!(
            by_groups
                .dyads
                .iter()
                .any(|e| (e.ground - d.ground).norm() < 1e-9 * 40.0
                    && (e.in_body - d.in_body).norm() < 1e-9 * 40.0),
            "{d:?} not found by the two-homogeneous start"
        );
    }
    // Every path accounted for once: no two paths at one dyad (a jumped path).
    assert_eq!(found.finite + found.other, 6, "{found:?}");
    assert_eq!(by_degree.finite + by_degree.other, 16, "{by_degree:?}");
    println!(
        "five poses: {} finite dyads, {} real",
        found.finite, found.real
    );
    assert_eq!(found.certified, found.finite);
    for d in &found.dyads {
        assert!(d.certified);
        assert!(
            d.error <= 1e-9 * 40.0,
            "a dyad off its circle by {}",
            d.error
        );
    }
    let has = |g: Vec2, w: Vec2| {
        found
            .dyads
            .iter()
            .any(|d| (d.ground - g).norm() < 1e-8 && (d.moving - w).norm() < 1e-8)
    };
    assert!(
        has(Vec2::new(0.0, 0.0), Vec2::new(0.0, 10.0)),
        "the crank A-B: {:?}",
        found.dyads
    );
    assert!(
        has(Vec2::new(40.0, 0.0), Vec2::new(35.0, 30.0)),
        "the rocker D-C: {:?}",
        found.dyads
    );
    // Paired into four-bars, either dyad driving: 4 x 3 = 12 with four real dyads; the known
    // one driven by A-B
    // meets the poses at its own inputs 0, 40, ..., 160 deg, and every four-bar that meets
    // them on one branch meets them exactly (its analysis at those inputs).
    let bars = centrode::synthesis::burmester::four_bars(&poses, &found.dyads);
    assert_eq!(bars.len(), found.real * (found.real - 1));
    let known = bars
        .iter()
        .find(|f| {
            let (a, b) = (&found.dyads[f.crank], &found.dyads[f.rocker]);
            a.ground.norm() < 1e-8 && (b.ground - Vec2::new(40.0, 0.0)).norm() < 1e-8
        })
        .expect("the known four-bar");
    assert!(known.defect_free() && known.point_error <= 1e-9 * 40.0 && known.angle_error <= 1e-9);
    // Each four-bar meets the poses where it is said to, and misses them by more than
    // rounding (the other circuit) where it is not.
    let (mut meet, mut miss) = (0, 0);
    for f in bars.iter().filter(|f| f.on_one_branch) {
        if f.meets_poses {
            assert!(
                f.point_error <= 1e-8 * 80.0 && f.angle_error <= 1e-8,
                "{f:?}"
            );
            meet += 1;
        } else {
            assert!(f.point_error > 1e-6 || f.angle_error > 1e-6, "{f:?}");
            miss += 1;
        }
    }
    println!("four-bars on one branch: {meet} meet the poses, {miss} in the other circuit");
    assert!(meet >= 1);
    for (k, v) in known.inputs.iter().enumerate() {
        assert!(
            (v.to_degrees() - 40.0 * k as f64).abs() < 1e-7,
            "{:?}",
            known.inputs
        );
    }
}

#[test]
fn a_parameter_homotopy_from_a_generic_katsura_reaches_every_katsura_solution() {
    use centrode::homotopy::solve_from;
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for n in [3, 4] {
        let target = katsura(n);
        // The same monomials with random complex coefficients: a generic member of the family.
        let generic = PolynomialSystem::new(
            target
                .polynomials()
                .iter()
                .map(|p| {
                    let terms: Vec<(C64, Vec<u32>)> = p
                        .terms()
                        .iter()
                        .map(|t| {
                            (
                                C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)),
                                t.exps.clone(),
                            )
                        })
                        .collect();
                    Polynomial::new(n + 1, terms).unwrap()
                })
                .collect(),
        )
        .unwrap();
        let first = solve(&generic, &SolveSettings::default()).unwrap();
        assert_eq!(first.distinct, 1 << n);
        let starts: Vec<Vec<C64>> = first
            .paths
            .iter()
            .filter(|p| p.is_nonsingular())
            .map(|p| p.x().unwrap().to_vec())
            .collect();
        let sols = solve_from(&generic, &starts, &target, &SolveSettings::default()).unwrap();
        assert_eq!(sols.bezout, 1 << n);
        assert_eq!(
            (sols.distinct, sols.certified),
            (1 << n, 1 << n),
            "katsura-{n}"
        );
        assert_eq!(residuals_small(&target, &sols), 1 << n);
    }
    // Shapes that do not fit are errors.
    let bad = solve_from(
        &katsura(3),
        &[vec![C64::new(0.0, 0.0); 2]],
        &katsura(3),
        &SolveSettings::default(),
    );
    assert!(
        matches!(bad, Err(centrode::homotopy::SolveError::Shape(ref m)) if m.contains("start solution 1 has 2 entries")),
        "{bad:?}"
    );
    let bad = solve_from(&katsura(3), &[], &cyclic(4), &SolveSettings::default());
    assert!(matches!(bad, Err(centrode::homotopy::SolveError::Shape(_))));
}

#[test]
fn three_four_and_five_precision_points_of_a_known_four_bar_give_it_back() {
    use centrode::numeric::planar::point;
    use centrode::synthesis::freudenstein::{function_generators, PrecisionPoint};
    // The crank-rocker A (0, 0), D (40, 0), B (0, 10), C (35, 30): crank 10, coupler
    // sqrt(35^2 + 20^2), rocker sqrt(5^2 + 30^2), phi0 = 90 deg, psi0 = atan2(30, -5); its
    // rocker's rotation at crank inputs 0, 30, ..., 120 deg from an analysis.
    let (m, _) = crate::common::load_request("crank_rocker.toml");
    let phis: Vec<f64> = (0..5).map(|k| (30.0 * k as f64).to_radians()).collect();
    let a = centrode::analysis::analyze(
        &m,
        &centrode::analysis::AnalysisRequest {
            phi: phis.clone(),
            ..Default::default()
        },
    );
    let (d, c) = (m.point_index("D").unwrap(), m.point_index("C").unwrap());
    let angle = |k: usize| {
        let v = point(a.sweep.pose(k), c) - point(a.sweep.pose(k), d);
        v.y.atan2(v.x)
    };
    let pts: Vec<PrecisionPoint> = (0..5)
        .map(|k| PrecisionPoint {
            input: phis[k],
            output: angle(k) - angle(0),
        })
        .collect();
    let (phi0, psi0) = (90f64.to_radians(), 30f64.atan2(-5.0));
    let known = |g: &centrode::synthesis::freudenstein::Generator| {
        (g.crank - 10.0).abs() < 1e-8
            && (g.coupler - 1625f64.sqrt()).abs() < 1e-8
            && (g.rocker - 925f64.sqrt()).abs() < 1e-8
            && (g.crank_angle - phi0).sin().abs() < 1e-9
            && (g.rocker_angle - psi0).sin().abs() < 1e-9
    };
    for (n, paths) in [(3usize, 0u64), (4, 32), (5, 128)] {
        let found = function_generators(&pts[..n], 40.0, (phi0, psi0), 1).unwrap();
        assert_eq!(found.paths, paths, "{n} points");
        assert!(found.generators.iter().any(known), "{n} points: {found:?}");
        for g in &found.generators {
            assert!(g.residual < 1e-9, "{n} points: {g:?}");
        }
        println!(
            "{n} points: {} finite, {} real, {} four-bars, {} repeats",
            found.finite,
            found.real,
            found.generators.len(),
            found.repeats
        );
        // Every real solution a four-bar, each found twice per free start angle (a half turn
        // of the crank or the rocker with the signs of K).
        let copies = [1, 2, 4][n - 3];
        assert_eq!(
            found.real,
            copies * found.generators.len() + found.not_four_bars,
            "{found:?}"
        );
    }
    assert!(function_generators(&pts[..2], 40.0, (phi0, psi0), 1).is_err());
}

/// A random complex polynomial in `n` unknowns with the given monomials.
fn random_poly(n: usize, monomials: &[Vec<u32>], rng: &mut impl rand::Rng) -> Polynomial {
    Polynomial::new(
        n,
        monomials.iter().map(|e| {
            (
                C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)),
                e.clone(),
            )
        }),
    )
    .unwrap()
}

#[test]
fn the_linear_product_start_finds_every_solution_of_generic_multilinear_systems_in_fewer_paths() {
    use centrode::homotopy::{multihomogeneous_bezout, solve_multihomogeneous};
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    // Four bilinear equations in (x1, x2) and (y1, y2), generic: C(4, 2) = 6 solutions; the
    // total degree has 16 paths.
    let mut bilinear = vec![vec![0u32; 4]];
    for i in 0..2 {
        let mut e = vec![0; 4];
        e[i] = 1;
        bilinear.push(e.clone());
        let mut f = vec![0; 4];
        f[2 + i] = 1;
        bilinear.push(f);
        for j in 0..2 {
            let mut g = vec![0; 4];
            g[i] = 1;
            g[2 + j] = 1;
            bilinear.push(g);
        }
    }
    let s = PolynomialSystem::new(
        (0..4)
            .map(|_| random_poly(4, &bilinear, &mut rng))
            .collect(),
    )
    .unwrap();
    let groups = [vec![0, 1], vec![2, 3]];
    assert_eq!(multihomogeneous_bezout(&s, &groups), 6);
    let by_groups = solve_multihomogeneous(&s, &groups, &SolveSettings::default()).unwrap();
    assert_eq!(by_groups.bezout, 6);
    assert_eq!(
        (by_groups.distinct, by_groups.nonsingular),
        (6, 6),
        "{by_groups:?}"
    );
    assert_eq!(residuals_small(&s, &by_groups), 6);
    let by_degree = solve(&s, &SolveSettings::default()).unwrap();
    assert_eq!((by_degree.bezout, by_degree.distinct), (16, 6));
    // The same six solutions.
    for x in by_groups.paths.iter().filter_map(|p| p.x()) {
        assert!(by_degree.paths.iter().filter_map(|p| p.x()).any(|y| {
            x.iter()
                .zip(y)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
                < 1e-8
        }));
    }
    // Three equations of degree one in x and two in (y, z) — (1, 2) each: choosing the x
    // group for one equation (3 ways, degree 1) and (y, z) for the other two (2 x 2): 12;
    // the total degree 27.
    let mut mono = Vec::new();
    for a in 0..=1u32 {
        for b in 0..=2u32 {
            for c in 0..=(2 - b) {
                mono.push(vec![a, b, c]);
            }
        }
    }
    let t =
        PolynomialSystem::new((0..3).map(|_| random_poly(3, &mono, &mut rng)).collect()).unwrap();
    let groups = [vec![0], vec![1, 2]];
    assert_eq!(multihomogeneous_bezout(&t, &groups), 12);
    let by_groups = solve_multihomogeneous(&t, &groups, &SolveSettings::default()).unwrap();
    let by_degree = solve(&t, &SolveSettings::default()).unwrap();
    assert_eq!(by_degree.bezout, 27);
    assert_eq!(by_groups.distinct, 12, "{} of 12", by_groups.distinct);
    assert_eq!(by_degree.distinct, 12);
    assert_eq!(residuals_small(&t, &by_groups), by_groups.nonsingular);
}

#[test]
fn a_partition_that_misses_or_repeats_an_unknown_is_refused() {
    use centrode::homotopy::solve_multihomogeneous;
    let s = katsura(2);
    let e = solve_multihomogeneous(&s, &[vec![0], vec![1]], &SolveSettings::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown 2 is in 0 groups (each must be in one)"
    );
    let e = solve_multihomogeneous(&s, &[vec![0, 1], vec![1, 2]], &SolveSettings::default())
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown 1 is in 2 groups (each must be in one)"
    );
}

/// The finite endpoints of `sols` with their winding numbers.
fn finite_ends(sols: &centrode::homotopy::Solutions) -> Vec<(Vec<C64>, bool, Option<usize>)> {
    sols.paths
        .iter()
        .filter_map(|p| match &p.endpoint {
            Endpoint::Finite {
                x,
                nonsingular,
                winding,
                ..
            } => Some((x.clone(), *nonsingular, *winding)),
            _ => None,
        })
        .collect()
}

#[test]
fn the_endgame_gives_double_and_triple_roots_to_full_precision_with_their_winding_numbers() {
    // (x - 2)^2 = 0, y^2 = 4: every one of the 4 paths ends at (2, 2) or (2, -2), each a
    // double root reached by a cycle of two paths.
    let double = PolynomialSystem::new(vec![
        poly(
            2,
            vec![(1.0, vec![2, 0]), (-4.0, vec![1, 0]), (4.0, vec![0, 0])],
        ),
        poly(2, vec![(1.0, vec![0, 2]), (-4.0, vec![0, 0])]),
    ])
    .unwrap();
    // (x - 2)^3 = 0, y = x: a triple root, the 3 paths one cycle. (A root shared with the
    // start system, x = 1, would be a path x = 1 of winding number 1.)
    let triple = PolynomialSystem::new(vec![
        poly(
            2,
            vec![
                (1.0, vec![3, 0]),
                (-6.0, vec![2, 0]),
                (12.0, vec![1, 0]),
                (-8.0, vec![0, 0]),
            ],
        ),
        poly(2, vec![(1.0, vec![0, 1]), (-1.0, vec![1, 0])]),
    ])
    .unwrap();
    for (system, paths, winding, ys) in
        [(&double, 4, 2, vec![2.0, -2.0]), (&triple, 3, 3, vec![2.0])]
    {
        let sols = solve(system, &SolveSettings::default()).unwrap();
        let ends = finite_ends(&sols);
        assert_eq!(ends.len(), paths, "{sols:?}");
        assert_eq!(sols.singular, paths);
        for (x, nonsingular, w) in &ends {
            assert!(!nonsingular);
            assert_eq!(*w, Some(winding), "{x:?}");
            assert!((x[0] - C64::new(2.0, 0.0)).norm() < 1e-11, "x = {}", x[0]);
            let error = ys
                .iter()
                .map(|&y| (x[1] - C64::new(y, 0.0)).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(error < 1e-11, "y = {}", x[1]);
        }
    }
}

#[test]
fn the_endgame_puts_a_singular_point_at_infinity_at_infinity() {
    // x^2 - y = 0 and x^2 - y = 1 never meet: all 4 paths go to the point (0 : 0 : 1) at
    // infinity, where the two conics are tangent (multiplicity 4).
    let parallel = PolynomialSystem::new(vec![
        poly(2, vec![(1.0, vec![2, 0]), (-1.0, vec![0, 1])]),
        poly(
            2,
            vec![(1.0, vec![2, 0]), (-1.0, vec![0, 1]), (-1.0, vec![0, 0])],
        ),
    ])
    .unwrap();
    let sols = solve(&parallel, &SolveSettings::default()).unwrap();
    assert_eq!(sols.at_infinity, 4, "{sols:?}");
}

#[test]
fn a_routes_derivative_is_its_finite_difference_and_an_arc_circles_t_equals_one() {
    use centrode::homotopy::tracker::Route;
    let routes = [
        Route::real(0.0, 1.0),
        Route::Segment {
            from: C64::new(0.3, -0.2),
            to: C64::new(0.9, 0.4),
        },
        Route::Arc {
            radius: 0.1,
            from: 0.5,
            to: 1.3,
        },
    ];
    let mut compared = 0;
    for route in &routes {
        for k in 1..10 {
            let tau = k as f64 / 10.0;
            let h = 1e-6;
            let fd = (route.at(tau + h).0 - route.at(tau - h).0) / (2.0 * h);
            let (t, dt) = route.at(tau);
            assert!(
                (fd - dt).norm() <= 1e-8 * (1.0 + dt.norm()),
                "{route:?} at {tau}"
            );
            if let Route::Arc { radius, .. } = route {
                assert!(((t - 1.0).norm() - radius).abs() < 1e-15);
            }
            compared += 1;
        }
    }
    assert_eq!(compared, 27);
    // The real route from 0 to 1 is t itself.
    assert_eq!(Route::real(0.0, 1.0).at(0.25).0, C64::new(0.25, 0.0));
}
