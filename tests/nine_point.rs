//! The nine-point path synthesis family: its equations against an independent evaluation and
//! finite differences, its symmetries (dyad swap, Roberts cognates) mapping solutions to
//! solutions, monodromy against the kept generic start, and every four-bar through nine
//! points of a known four-bar's coupler curve.

use centrode::homotopy::parameter::ParametrizedSystem;
use centrode::homotopy::C64;
use centrode::synthesis::nine_point::{cognate, instance, random_member, relabel, NinePointSystem};

fn residual(v: &[C64], p: &[C64]) -> f64 {
    let mut f = vec![C64::new(0.0, 0.0); 24];
    let mut jac = vec![C64::new(0.0, 0.0); 24 * 24];
    NinePointSystem.evaluate(v, p, &mut f, &mut jac);
    f.iter().map(|c| c.norm()).fold(0.0, f64::max)
}

#[test]
fn the_equations_agree_with_the_polynomial_system_and_their_derivatives_with_differences() {
    let (p, v0) = random_member(3);
    assert!(
        residual(&v0, &p) < 1e-12,
        "the random member's solution: {}",
        residual(&v0, &p)
    );
    // At a point off the solution set.
    let v: Vec<C64> = v0
        .iter()
        .enumerate()
        .map(|(i, c)| c + C64::new(0.01 * i as f64, -0.02))
        .collect();
    let (mut f, mut jac) = (vec![C64::new(0.0, 0.0); 24], vec![C64::new(0.0, 0.0); 576]);
    NinePointSystem.evaluate(&v, &p, &mut f, &mut jac);
    let mut g = vec![C64::new(0.0, 0.0); 24];
    instance(&p).values(&v, &mut g);
    for i in 0..24 {
        assert!(
            (f[i] - g[i]).norm() < 1e-13,
            "equation {i}: {} vs {}",
            f[i],
            g[i]
        );
    }
    // Complex central differences in each unknown and along a parameter direction.
    let h = 1e-6;
    let mut compared = 0;
    for j in 0..24 {
        let (mut vp, mut vm) = (v.clone(), v.clone());
        vp[j] += h;
        vm[j] -= h;
        let (mut fp, mut fm) = (vec![C64::new(0.0, 0.0); 24], vec![C64::new(0.0, 0.0); 24]);
        let mut scratch = vec![C64::new(0.0, 0.0); 576];
        NinePointSystem.evaluate(&vp, &p, &mut fp, &mut scratch);
        NinePointSystem.evaluate(&vm, &p, &mut fm, &mut scratch);
        for i in 0..24 {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            assert!(
                (fd - jac[i * 24 + j]).norm() < 1e-7,
                "d{i}/d{j}: {fd} vs {}",
                jac[i * 24 + j]
            );
            compared += 1;
        }
    }
    let dp: Vec<C64> = (0..16)
        .map(|k| C64::new(0.3 - 0.05 * k as f64, 0.1))
        .collect();
    let mut along = vec![C64::new(0.0, 0.0); 24];
    NinePointSystem.parameter_derivative(&v, &p, &dp, &mut along);
    let shifted = |s: f64| -> Vec<C64> {
        let q: Vec<C64> = p.iter().zip(&dp).map(|(a, b)| a + b * s).collect();
        let (mut f, mut scratch) = (vec![C64::new(0.0, 0.0); 24], vec![C64::new(0.0, 0.0); 576]);
        NinePointSystem.evaluate(&v, &q, &mut f, &mut scratch);
        f
    };
    let (fp, fm) = (shifted(h), shifted(-h));
    for i in 0..24 {
        let fd = (fp[i] - fm[i]) / (2.0 * h);
        assert!(
            (fd - along[i]).norm() < 1e-7,
            "dF{i}/dp: {fd} vs {}",
            along[i]
        );
        compared += 1;
    }
    assert_eq!(compared, 24 * 24 + 24);
}

#[test]
fn the_dyad_swap_and_the_roberts_cognate_map_solutions_to_solutions_in_a_group_of_six() {
    let mut images = 0;
    for seed in 1..6 {
        let (p, v) = random_member(seed);
        let w = cognate(&v, &p).unwrap();
        assert!(
            residual(&w, &p) < 1e-10,
            "seed {seed}: cognate residual {}",
            residual(&w, &p)
        );
        let w2 = cognate(&w, &p).unwrap();
        assert!(
            residual(&w2, &p) < 1e-9,
            "seed {seed}: second cognate {}",
            residual(&w2, &p)
        );
        let s = relabel(&v, &p).unwrap();
        assert!(residual(&s, &p) < 1e-12);
        let orbit = centrode::homotopy::monodromy::orbit(
            &v,
            &p,
            &centrode::synthesis::nine_point::actions(),
            1e-8,
            64,
        );
        assert_eq!(
            orbit.len(),
            6,
            "seed {seed}: the orbit of a generic solution"
        );
        for o in &orbit {
            assert!(residual(o, &p) < 1e-9);
            images += 1;
        }
        // The cognate is another four-bar (its ground pivot b' and moving pivot x' differ).
        assert!((w[0] - v[0]).norm() > 1e-6);
    }
    assert_eq!(images, 30);
}

use centrode::numeric::planar::Vec2;
use centrode::synthesis::nine_point::{generic_start, nine_point_four_bars, NinePoint};

/// The crank-rocker of problems/crank_rocker.toml: ground pivots A, D, crank pin B, rocker
/// pin C, coupler point P.
const A0: Vec2 = Vec2::new(0.0, 0.0);
const D0: Vec2 = Vec2::new(40.0, 0.0);
const B0: Vec2 = Vec2::new(0.0, 10.0);
const C0: Vec2 = Vec2::new(35.0, 30.0);
const P0: Vec2 = Vec2::new(20.0, 35.0);

fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The coupler point of the four-bar (ground pivots a, d, crank pin b, rocker pin c, coupler
/// point p) with the crank turned by `phi` from its initial pose, in closed form (the rocker
/// pin at the intersection of two circles, on the initial pose's side of B-D).
pub(crate) fn coupler_point_of(bar: [Vec2; 5], phi: f64) -> Vec2 {
    pins_and_point(bar, phi).2
}

/// The crank pin, rocker pin and coupler point of [`coupler_point_of`].
fn pins_and_point(bar: [Vec2; 5], phi: f64) -> (Vec2, Vec2, Vec2) {
    let [a0, d0, b0, c0, p0] = bar;
    let (bc, dc) = ((c0 - b0).norm(), (c0 - d0).norm());
    let r = b0 - a0;
    let b = a0
        + Vec2::new(
            r.x * phi.cos() - r.y * phi.sin(),
            r.x * phi.sin() + r.y * phi.cos(),
        );
    let bd = d0 - b;
    let l = bd.norm();
    let along = (bc * bc - dc * dc + l * l) / (2.0 * l);
    let off = (bc * bc - along * along).sqrt();
    let u = bd / l;
    let n = Vec2::new(-u.y, u.x);
    let side = cross(d0 - b0, c0 - b0).signum();
    let c = b + u * along + n * (off * side);
    // P in the coupler's frame (B, B->C), placed again.
    let (e0, e1) = ((c0 - b0) / bc, (c - b) / bc);
    let q = p0 - b0;
    let (s, t) = (q.dot(&e0), cross(e0, q));
    (b, c, b + e1 * s + Vec2::new(-e1.y, e1.x) * t)
}

/// [`coupler_point_of`] the crank-rocker.
pub(crate) fn coupler_point(phi: f64) -> Vec2 {
    coupler_point_of([A0, D0, B0, C0, P0], phi)
}

fn nine_points() -> [Vec2; 9] {
    std::array::from_fn(|k| coupler_point((40.0 * k as f64).to_radians()))
}

fn solved() -> &'static NinePoint {
    static SOLVED: std::sync::OnceLock<NinePoint> = std::sync::OnceLock::new();
    SOLVED.get_or_init(|| {
        nine_point_four_bars(&nine_points(), generic_start(), &Default::default()).unwrap()
    })
}

#[test]
fn nine_points_of_a_crank_rockers_coupler_curve_give_every_class_and_the_three_cognates() {
    let s = solved();
    assert_eq!(s.paths, 1442);
    assert_eq!(
        s.classes, 1442,
        "{} of {} paths finite",
        s.finite_paths, s.paths
    );
    assert_eq!(s.solutions, 8652);
    assert_eq!(
        s.real % 6,
        0,
        "real solutions come in classes of six: {}",
        s.real
    );
    // The known four-bar and its two Roberts cognates: the third ground pivot O makes the
    // triangle A D O similar to the coupler triangle B C P.
    let z = |v: Vec2| centrode::homotopy::C64::new(v.x, v.y);
    let o = z(A0) + (z(D0) - z(A0)) * (z(P0) - z(B0)) / (z(C0) - z(B0));
    let o = Vec2::new(o.re, o.im);
    let size = 40.0;
    let grounds = |f: &centrode::synthesis::burmester::FourBar| {
        let x = f.mechanism.initial_coordinates();
        (Vec2::new(x[0], x[1]), Vec2::new(x[2], x[3]))
    };
    let has = |g1: Vec2, g2: Vec2| {
        s.four_bars
            .iter()
            .filter(|f| {
                let (a, d) = grounds(&f.four_bar);
                ((a - g1).norm() < 1e-8 * size && (d - g2).norm() < 1e-8 * size)
                    || ((a - g2).norm() < 1e-8 * size && (d - g1).norm() < 1e-8 * size)
            })
            .count()
    };
    // Each linkage twice (driven by either dyad).
    assert_eq!(has(A0, D0), 2, "the known four-bar");
    assert_eq!(has(A0, o), 2, "the cognate at A (O = {o:?})");
    assert_eq!(has(D0, o), 2, "the cognate at D");
    // The known four-bar driven by its crank: its pins, and it meets the points in order.
    let known = s
        .four_bars
        .iter()
        .find(|f| {
            let x = f.four_bar.mechanism.initial_coordinates();
            (Vec2::new(x[0], x[1]) - A0).norm() < 1e-8 * size
                && (Vec2::new(x[4], x[5]) - B0).norm() < 1e-8 * size
        })
        .expect("driven by A-B");
    let x = known.four_bar.mechanism.initial_coordinates();
    assert!((Vec2::new(x[6], x[7]) - C0).norm() < 1e-8 * size);
    assert!(known.four_bar.defect_free(), "{:?}", known.four_bar.inputs);
    for (k, v) in known.four_bar.inputs.iter().enumerate() {
        assert!(
            (v - (40.0 * k as f64).to_radians()).abs() < 1e-9,
            "input {k}: {v}"
        );
    }
    // Its transmission angle at C over the nine points, against the closed form.
    let mu = |k: usize| {
        let (b, c, _) = pins_and_point([A0, D0, B0, C0, P0], (40.0 * k as f64).to_radians());
        let (u, v) = (b - c, D0 - c);
        cross(u, v).abs().atan2(u.dot(&v))
    };
    let (lo, hi) = (0..9)
        .map(mu)
        .fold((f64::INFINITY, 0.0f64), |(a, b), m| (a.min(m), b.max(m)));
    let (tlo, thi) = known.four_bar.transmission.unwrap();
    assert!(
        (tlo - lo).abs() < 1e-9 && (thi - hi).abs() < 1e-9,
        "{tlo} {thi} vs {lo} {hi}"
    );
}

#[test]
fn every_real_nine_point_four_bar_passes_the_points_with_rigid_links() {
    let s = solved();
    let points = nine_points();
    let mut checked = 0;
    for f in &s.four_bars {
        let size = f.four_bar.mechanism.length_scale();
        assert!(
            f.dyad_error < 1e-9 * size,
            "class {}: {} (size {size})",
            f.class,
            f.dyad_error
        );
        if f.four_bar.defect_free() {
            assert!(f.four_bar.point_error < 1e-8 * 40.0);
        }
        let x = f.four_bar.mechanism.initial_coordinates();
        assert!((Vec2::new(x[8], x[9]) - points[0]).norm() < 1e-12 * 40.0);
        checked += 1;
    }
    assert_eq!(checked, s.real);
    assert!(checked >= 6);
}

#[test]
fn monodromy_from_one_kept_class_finds_only_classes_the_kept_start_has() {
    use centrode::synthesis::nine_point::{extend_by_monodromy, GenericStart};
    let kept = generic_start();
    assert_eq!(kept.solutions.len(), 1442);
    // Every kept solution solves the base system (the rotations recovered from the file).
    for v in &kept.solutions {
        assert!(residual(v, &kept.parameters) < 1e-8);
    }
    // From the last kept class alone, with loops of another seed than the kept start's.
    let one = GenericStart {
        parameters: kept.parameters.clone(),
        solutions: vec![kept.solutions[1441].clone()],
    };
    let m = extend_by_monodromy(&one, 77, Some(60), 5);
    assert!(
        m.solutions.len() >= 60,
        "{} classes in {} loops",
        m.solutions.len(),
        m.loops
    );
    assert_eq!(m.orbit_solutions, 6 * m.solutions.len());
    let actions = centrode::synthesis::nine_point::actions();
    let mut matched = 0;
    for v in &m.solutions {
        let orbit = centrode::homotopy::monodromy::orbit(v, &kept.parameters, &actions, 1e-8, 64);
        let size = v.iter().map(|c| c.norm()).fold(0.0, f64::max);
        let found = kept.solutions.iter().any(|k| {
            orbit.iter().any(|o| {
                o.iter()
                    .zip(k)
                    .map(|(a, b)| (a - b).norm())
                    .fold(0.0, f64::max)
                    < 1e-7 * (1.0 + size)
            })
        });
        assert!(found, "a class monodromy found is not in the kept start");
        matched += 1;
    }
    assert_eq!(matched, m.solutions.len());
}

#[test]
fn nine_points_at_uneven_inputs_of_another_crank_rocker_give_every_class_and_it() {
    let bar = [
        Vec2::new(0.0, 0.0),
        Vec2::new(50.0, 5.0),
        Vec2::new(5.0, 12.0),
        Vec2::new(40.0, 35.0),
        Vec2::new(15.0, 45.0),
    ];
    let inputs = [0.0, 30.0, 75.0, 110.0, 160.0, 200.0, 250.0, 290.0, 330.0];
    let points: [Vec2; 9] =
        std::array::from_fn(|k| coupler_point_of(bar, f64::to_radians(inputs[k])));
    let s = nine_point_four_bars(&points, generic_start(), &Default::default()).unwrap();
    assert_eq!(
        s.classes, 1442,
        "{} of {} paths finite",
        s.finite_paths, s.paths
    );
    assert_eq!(s.solutions, 8652);
    let size = 50.0;
    let known = s.four_bars.iter().find(|f| {
        let x = f.four_bar.mechanism.initial_coordinates();
        (0..4).all(|i| (Vec2::new(x[2 * i], x[2 * i + 1]) - bar[i]).norm() < 1e-8 * size)
    });
    let known = known.expect("the crank-rocker among the real solutions");
    assert!(known.four_bar.defect_free());
    for (k, v) in known.four_bar.inputs.iter().enumerate() {
        assert!((v - inputs[k].to_radians()).abs() < 1e-9, "input {k}: {v}");
    }
}
