//! Exact gradients of the synthesis objective against central finite differences, on random
//! designs that assemble everywhere, partly and (almost) nowhere, for every timing mode.

use std::path::Path;

use centrode::optim::Penalty;
use centrode::problem::Problem;
use centrode::synthesis::{Evaluator, SynthesisProblem};

use crate::common::{problem_path, synthesis, Rng};

/// z0 moved by up to `spread` of each coordinate's range, kept inside the bounds.
fn perturbed(z0: &[f64], lo: &[f64], hi: &[f64], spread: f64, rng: &mut Rng) -> Vec<f64> {
    (0..z0.len())
        .map(|i| (z0[i] + spread * (hi[i] - lo[i]) * rng.uniform(-1.0, 1.0)).clamp(lo[i], hi[i]))
        .collect()
}

fn synthesis_text(text: &str) -> SynthesisProblem {
    // Relative target files resolve against problems/.
    let p = Problem::parse(&problem_path("inline.toml"), text).unwrap();
    p.synthesis().unwrap()
}

/// Compares the gradient with central differences at `trials` random designs around the
/// file's design (relative spread `spread` of the bounds). Coordinates whose difference
/// quotient straddles a change of the assembled pattern are skipped; returns how many
/// components were compared and how many designs were fully assembled / not.
fn check(sp: &SynthesisProblem, trials: usize, spread: f64, seed: u64) -> (usize, usize, usize) {
    let mut rng = Rng::new(seed);
    let mut ev = Evaluator::new(sp);
    let (lo, hi) = sp.bounds();
    let z0 = sp.initial_design();
    let n = sp.n();
    let mut grad = vec![0.0; n];
    let (mut compared, mut full, mut partial) = (0, 0, 0);
    for _ in 0..trials {
        let z = perturbed(&z0, &lo, &hi, spread, &mut rng);
        let f = ev.objective_and_gradient(&z, &mut grad);
        assert!(f.is_finite() && grad.iter().all(|g| g.is_finite()));
        if !ev.closest_converged() {
            // The penalty gradient is exact at converged closest configurations only.
            continue;
        }
        let (_, rep) = ev.report(&z);
        let pattern = |rep: &Vec<Vec<centrode::synthesis::objective::PointResult>>| -> Vec<bool> {
            rep.iter().flatten().map(|r| r.assembled).collect()
        };
        let base = pattern(&rep);
        if base.iter().all(|&a| a) {
            full += 1;
        } else {
            partial += 1;
        }
        for i in 0..n {
            // Richardson-extrapolated central differences, (4 D(h/2) - D(h)) / 3: designs near
            // a limit position have large curvature.
            let h = 2e-6 * (1.0 + z[i].abs());
            let mut d = [0.0; 2];
            let mut same = true;
            for (k, hk) in [h, 0.5 * h].into_iter().enumerate() {
                let (mut zp, mut zm) = (z.clone(), z.clone());
                zp[i] += hk;
                zm[i] -= hk;
                let (fp, rp) = ev.report(&zp);
                let (fm, rm) = ev.report(&zm);
                same &= pattern(&rp) == base && pattern(&rm) == base;
                d[k] = (fp - fm) / (2.0 * hk);
            }
            if !same {
                continue;
            }
            let fd = (4.0 * d[1] - d[0]) / 3.0;
            let tol = 2e-5 * (1.0 + fd.abs().max(grad[i].abs())) + 1e-7 * f.abs();
            assert!(
                (fd - grad[i]).abs() < tol,
                "{}: d/d{} analytic {} vs central difference {fd} (f = {f})",
                sp.title(),
                sp.variables()[i].name,
                grad[i]
            );
            compared += 1;
        }
    }
    (compared, full, partial)
}

#[test]
fn knee_fourbar_gradient_matches_finite_differences() {
    let sp = synthesis("knee_fourbar.toml");
    let (c, full, partial) = check(&sp, 16, 0.25, 11);
    assert!(
        c > 60 && full > 0 && partial > 0,
        "compared {c}, assembled {full}, partly {partial}"
    );
}

#[test]
fn knee_sixbar_gradient_matches_finite_differences() {
    let sp = synthesis("knee_sixbar.toml");
    let (c, full, partial) = check(&sp, 8, 0.03, 5);
    assert!(
        c > 60 && full > 0,
        "compared {c}, assembled {full}, partly {partial}"
    );
}

#[test]
fn path_gradients_with_absolute_and_offset_timing_match_finite_differences() {
    let (c2, ..) = check(&synthesis("path_case2.toml"), 10, 0.02, 3);
    let (c3, ..) = check(&synthesis("path_case3.toml"), 14, 0.004, 7);
    assert!(c2 > 40 && c3 > 40, "compared {c2} and {c3}");
}

#[test]
fn free_and_nearest_timing_and_constraints_gradients_match_finite_differences() {
    let base = std::fs::read_to_string(problem_path("knee_fourbar.toml")).unwrap();
    let head = &base[..base.find("[[synthesis.target]]").unwrap()];
    let head = head.replace("tolerance = 1.0", "tolerance = 1.0\nmax_link_length = 45.0\npivot_region = { x = [-60.0, 60.0], y = [0.0, 60.0] }\ntransmission_angle_deg = [40.0, 140.0]");
    let free = format!(
        "{head}[[synthesis.target]]\nkind = \"icr\"\nbody = \"shank\"\nrelative_to = \"thigh\"\npoints = [[3.9, -7.3], [4.5, -5.2], [5.5, -3.2], [6.6, -1.7]]\ntiming = \"free\"\ninput_scale = -1.0\nmax_input_step = 40.0\n\n[[synthesis.target]]\nkind = \"path\"\npoint = \"P1\"\nweight = 0.01\npoints = [[-10.0, -25.0], [-2.0, -24.0]]\ntiming = \"none\"\nsweep = [-90.0, 0.0, 5.0]\n"
    );
    let sp = synthesis_text(&free);
    let (c, ..) = check(&sp, 10, 0.05, 19);
    assert!(c > 60, "compared {c}");
}

#[test]
fn relative_driver_with_absolute_inputs_gradient_matches_finite_differences() {
    // Six-bar driven by link6 relative to link4 (a moving body), inputs as absolute angles.
    let base = std::fs::read_to_string(problem_path("knee_sixbar.toml")).unwrap();
    let text = base
        .replace(
            "relative_to = \"link1\"\n\n[analysis]",
            "relative_to = \"link4\"\n\n[analysis]",
        )
        .replace(
            "input_units = \"deg\"",
            "input_units = \"deg\"\ninput_reference = \"absolute\"\ninput_offset = 60.0",
        );
    let sp = synthesis_text(&text);
    assert!(Path::new(&problem_path("data/knee_centrode_walker1988.csv")).exists());
    let (c, ..) = check(&sp, 6, 0.02, 23);
    assert!(c > 40, "compared {c}");
}

/// |r|^2 equals F and 2 J^T r equals the (finite-difference tested) gradient.
fn check_residuals(sp: &SynthesisProblem, trials: usize, spread: f64, seed: u64) {
    let mut rng = Rng::new(seed);
    let mut ev = Evaluator::new(sp);
    let (lo, hi) = sp.bounds();
    let z0 = sp.initial_design();
    let n = sp.n();
    let m = ev.n_penalized_residuals();
    let (mut r, mut jac, mut grad) = (vec![0.0; m], vec![0.0; m * n], vec![0.0; n]);
    let (mut columns, mut entries) = (0, 0);
    for _ in 0..trials {
        let z = perturbed(&z0, &lo, &hi, spread, &mut rng);
        let f = ev.objective_and_gradient(&z, &mut grad);
        let fr = ev.penalized_residuals(&z, &mut r, Some(&mut jac));
        assert!(
            (f - fr).abs() <= 1e-10 * (1.0 + f),
            "{}: F {f} vs |r|^2 {fr}",
            sp.title()
        );
        for v in 0..n {
            let g: f64 = (0..m).map(|i| 2.0 * jac[i * n + v] * r[i]).sum();
            assert!(
                (g - grad[v]).abs() <= 1e-7 * (1.0 + grad[v].abs()),
                "{}: 2 J^T r [{v}] {g} vs gradient {}",
                sp.title(),
                grad[v]
            );
        }
        if !ev.closest_converged() {
            continue;
        }
        // And one column of J against Richardson central differences where nothing switches.
        let v = 0;
        let h = 2e-6 * (1.0 + z[v].abs());
        let mut cols = Vec::new();
        let mut values = Vec::new();
        for hk in [h, 0.5 * h] {
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[v] += hk;
            zm[v] -= hk;
            let (mut rp, mut rm) = (vec![0.0; m], vec![0.0; m]);
            ev.penalized_residuals(&zp, &mut rp, None);
            ev.penalized_residuals(&zm, &mut rm, None);
            cols.push(
                (0..m)
                    .map(|i| (rp[i] - rm[i]) / (2.0 * hk))
                    .collect::<Vec<f64>>(),
            );
            values.push((rp, rm));
        }
        let scale = (0..m).fold(0.0f64, |a, i| a.max(jac[i * n + v].abs()));
        columns += 1;
        for i in 0..m {
            let fd = (4.0 * cols[1][i] - cols[0][i]) / 3.0;
            let smooth = values.iter().all(|(rp, rm)| {
                (rp[i].signum() == rm[i].signum() || rp[i].abs() + rm[i].abs() < 1e-12)
                    && (rp[i] - r[i]).abs() < 1e-3 * (1.0 + r[i].abs())
            });
            if smooth {
                entries += 1;
                assert!(
                    (fd - jac[i * n + v]).abs() <= 1e-5 * (1.0 + scale),
                    "{}: J[{i}][{v}] {} vs {fd}",
                    sp.title(),
                    jac[i * n + v]
                );
            }
        }
    }
    // Half the trials or more give a column to compare, most of its entries smooth there.
    assert!(
        columns * 2 >= trials && entries * 2 > columns * m,
        "{}: {columns} columns of {trials} trials, {entries} of {} entries compared",
        sp.title(),
        columns * m
    );
}

#[test]
fn residual_vector_and_jacobian_agree_with_objective_and_gradient() {
    check_residuals(&synthesis("knee_fourbar.toml"), 8, 0.2, 31);
    check_residuals(&synthesis("knee_sixbar.toml"), 4, 0.03, 37);
    check_residuals(&synthesis("path_case3.toml"), 6, 0.004, 41);
    let base = std::fs::read_to_string(problem_path("knee_fourbar.toml")).unwrap();
    let head = &base[..base.find("[[synthesis.target]]").unwrap()];
    let head = head.replace(
        "tolerance = 1.0",
        "tolerance = 1.0\nmax_link_length = 45.0\ntransmission_angle_deg = [60.0, 120.0]",
    );
    let text = format!(
        "{head}[[synthesis.target]]\nkind = \"icr\"\nbody = \"shank\"\nrelative_to = \"thigh\"\npoints = [[3.9, -7.3], [4.5, -5.2], [5.5, -3.2]]\ntiming = \"free\"\ninput_scale = -1.0\n\n[[synthesis.target]]\nkind = \"path\"\npoint = \"P1\"\nweight = 0.01\npoints = [[-10.0, -25.0], [-2.0, -24.0]]\ntiming = \"none\"\nsweep = [-90.0, 0.0, 10.0]\n"
    );
    check_residuals(&synthesis_text(&text), 8, 0.1, 43);
}

#[test]
fn separated_constraints_and_their_jacobian_match_the_penalised_objective() {
    use centrode::optim::{Constrained, Cost};
    let base = std::fs::read_to_string(problem_path("knee_fourbar.toml")).unwrap();
    let geometric = "tolerance = 1.0\nmax_link_length = 45.0\npivot_region = { x = [-60.0, 60.0], y = [-30.0, 60.0] }";
    let text = base.replace(
        "tolerance = 1.0",
        &format!("{geometric}\ntransmission_angle_deg = [50.0, 130.0]"),
    );
    let sp = synthesis_text(&text);
    let sp_geometric = synthesis_text(&base.replace("tolerance = 1.0", geometric));
    let mut full = Evaluator::new(&sp);
    let mut sep = Evaluator::new(&sp);
    let n = sp.n();
    let nc = sep.n_constraints();
    // The 25 target inputs 5 degrees apart (the two samples of the motion in each gap carry
    // the assembly penalty alone).
    let inputs: usize = sp
        .targets()
        .iter()
        .filter(|t| t.has_pose_conditions())
        .map(|t| t.n_inputs())
        .sum();
    assert_eq!(inputs, 25);
    assert_eq!(
        sp.targets().iter().map(|t| t.n_inputs()).sum::<usize>(),
        25 + 24 * 2
    );
    let joints = sp.constraints().transmission_joints.len();
    assert_eq!(joints, 2, "P1 and P2 join moving binary links");
    let dyads = sp_geometric.constraints().pose_conditions.len();
    assert_eq!(dyads, 1, "the clearance of the knee's one (driven) dyad");
    assert_eq!(
        nc,
        Evaluator::new(&sp_geometric).n_constraints() + 2 * joints * inputs,
        "two transmission conditions per joint and input, besides the clearance"
    );
    let (mut g, mut jac) = (vec![0.0; nc], vec![0.0; nc * n]);
    let mut rng = Rng::new(77);
    let (lo, hi) = sp.bounds();
    let z0 = sp.initial_design();
    let mut checked = 0;
    for _ in 0..6 {
        let z = perturbed(&z0, &lo, &hi, 0.05, &mut rng);
        let f = full.objective(&z);
        let fs = sep.cost(&z);
        sep.constraints(&z, &mut g, &mut jac);
        let pen = sep.penalty(&g);
        assert!(
            (f - (fs + pen)).abs() <= 1e-9 * (1.0 + f),
            "F {f} vs f {fs} + penalty {pen}"
        );
        for v in 0..n {
            let h = 1e-6 * (1.0 + z[v].abs());
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[v] += h;
            zm[v] -= h;
            let (mut gp, mut gm, mut scratch) = (vec![0.0; nc], vec![0.0; nc], vec![0.0; nc * n]);
            sep.constraints(&zp, &mut gp, &mut scratch);
            sep.constraints(&zm, &mut gm, &mut scratch);
            for k in 0..nc {
                if gp[k] == -1.0 || gm[k] == -1.0 || g[k] == -1.0 {
                    continue; // not assembled there
                }
                let fd = (gp[k] - gm[k]) / (2.0 * h);
                assert!(
                    (fd - jac[k * n + v]).abs() <= 1e-5 * (1.0 + fd.abs()),
                    "dg[{k}]/dz[{v}]: {} vs {fd}",
                    jac[k * n + v]
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 500, "checked {checked}");
}

/// The knee four-bar with a moving-centrode target (the centre in the shank's frame, which
/// depends on the design's initial pose) beside the fixed one.
fn moving_centrode_problem() -> SynthesisProblem {
    let base = std::fs::read_to_string(problem_path("knee_fourbar.toml")).unwrap();
    let head = &base[..base.find("[[synthesis.target]]").unwrap()];
    let text = format!(
        "{head}[[synthesis.target]]\nkind = \"icr\"\nbody = \"shank\"\nrelative_to = \"thigh\"\npoints = [[3.9, -7.3, 0.0], [4.5, -5.2, -20.0], [5.5, -3.2, -40.0]]\ntiming = \"prescribed\"\n\n[[synthesis.target]]\nkind = \"icr\"\nbody = \"shank\"\nrelative_to = \"thigh\"\nframe = \"shank\"\npoints = [[3.0, -8.0, 0.0], [4.0, -6.0, -20.0], [4.5, -4.0, -40.0], [5.0, -2.0, -60.0]]\ntiming = \"offset\"\n"
    );
    synthesis_text(&text)
}

#[test]
fn pose_angle_and_moving_centrode_gradients_match_finite_differences() {
    let (cm, ..) = check(&synthesis("motion_fourbar.toml"), 10, 0.02, 53);
    let (cf, ..) = check(&synthesis("function_fourbar.toml"), 10, 0.05, 59);
    let (cc, ..) = check(&moving_centrode_problem(), 10, 0.1, 61);
    assert!(
        cm > 60 && cf > 20 && cc > 40,
        "compared {cm}, {cf} and {cc}"
    );
}

#[test]
fn pose_angle_and_moving_centrode_residuals_agree_with_the_objective() {
    check_residuals(&synthesis("motion_fourbar.toml"), 6, 0.02, 67);
    check_residuals(&synthesis("function_fourbar.toml"), 6, 0.05, 71);
    check_residuals(&moving_centrode_problem(), 6, 0.1, 73);
}

/// A body's passenger points (here 60 on the shank and 20 on a link, carried and joined to
/// nothing) change neither the objective nor its gradient, but for the span that scales the
/// penalty: the solver works on the mechanism without them, and the link constraints are
/// between joints.
#[test]
fn passenger_points_leave_objective_and_gradient_unchanged() {
    let base = std::fs::read_to_string(problem_path("knee_fourbar.toml")).unwrap();
    let mut rng = Rng::new(41);
    let mut extra = String::new();
    let (mut shank, mut link) = (String::new(), String::new());
    for i in 0..80 {
        let (x, y) = (rng.uniform(-20.0, 20.0), rng.uniform(-50.0, 10.0));
        extra.push_str(&format!("Q{i} = {{ x = {x}, y = {y} }}\n"));
        let list = if i < 60 { &mut shank } else { &mut link };
        list.push_str(&format!(", \"Q{i}\""));
    }
    let text = base
        .replace("\n[bodies]", &format!("{extra}\n[bodies]"))
        .replace(
            "shank = [\"P1\", \"P2\"]",
            &format!("shank = [\"P1\", \"P2\"{shank}]"),
        )
        .replace(
            "link_a = [\"A\", \"P1\"]",
            &format!("link_a = [\"A\", \"P1\"{link}]"),
        );
    assert!(text.contains("\"Q59\"]") && text.contains("\"Q79\"]"));
    let without = synthesis("knee_fourbar.toml");
    // The penalty is scaled by the file's span, which the extra points widen: both get the
    // same length scale.
    assert!(synthesis_text(&text).length_scale() > without.length_scale());
    assert!(text.contains("[synthesis]\n"));
    let with = synthesis_text(&text.replace(
        "[synthesis]\n",
        &format!("[synthesis]\nlength_scale = {:?}\n", without.length_scale()),
    ));
    assert_eq!(with.length_scale(), without.length_scale());
    assert_eq!(with.n(), without.n());
    let (mut ea, mut eb) = (Evaluator::new(&with), Evaluator::new(&without));
    let (lo, hi) = without.bounds();
    let z0 = without.initial_design();
    let n = without.n();
    let (mut ga, mut gb) = (vec![0.0; n], vec![0.0; n]);
    let mut partly = 0;
    for _ in 0..12 {
        let z = perturbed(&z0, &lo, &hi, 0.25, &mut rng);
        let fa = ea.objective_and_gradient(&z, &mut ga);
        let fb = eb.objective_and_gradient(&z, &mut gb);
        assert!((fa - fb).abs() <= 1e-9 * (1.0 + fb), "F {fa} vs {fb}");
        for i in 0..n {
            assert!(
                (ga[i] - gb[i]).abs() <= 1e-7 * (1.0 + gb[i].abs()),
                "dF/dz{i} {} vs {}",
                ga[i],
                gb[i]
            );
        }
        partly += (fb > 1e3) as usize;
    }
    assert!(partly > 0, "some designs do not assemble everywhere");
}

#[test]
fn a_slider_crank_path_gradient_matches_finite_differences() {
    // The slide's alignment enters the adjoint through Phi_q alone (it has no x0 or phi term).
    let (c, full, _) = check(&synthesis("slider_crank.toml"), 12, 0.05, 29);
    assert!(c > 50 && full > 0, "compared {c}, assembled {full}");
}

#[test]
fn free_points_of_a_slide_gradient_matches_finite_differences() {
    // The pin and a guide point free: the gradient passes through the pin's placement on the
    // guide (the foot of the design's point).
    let base = std::fs::read_to_string(problem_path("slider_crank.toml")).unwrap();
    let text = base.replace(
        "free = [\"A\", \"B\", \"P\"]",
        "free = [\"A\", \"B\", \"P\", \"C\", \"G1\", \"G2.y\"]",
    );
    assert_ne!(text, base);
    let sp = synthesis_text(&text);
    let (c, full, _) = check(&sp, 12, 0.05, 31);
    assert!(c > 80 && full > 0, "compared {c}, assembled {full}");
}

#[test]
fn a_pin_in_slot_knee_centre_gradient_matches_finite_differences() {
    // The shank's centre by Kennedy's theorem from the link's line and the slot's normal at
    // the pin, with the slot's points and the pin free (placed on the design's slot).
    let (c, _, partial) = check(&synthesis("knee_slot.toml"), 8, 0.03, 37);
    assert!(
        c > 60 && partial > 0,
        "compared {c}, partly assembled {partial}"
    );
    // Around a design that assembles at every target (a synthesized one, as its best.toml
    // wrote it: the pin exactly on the slot).
    let base = std::fs::read_to_string(problem_path("knee_slot.toml")).unwrap();
    let mut text = base.clone();
    for (from, to) in [
        (
            "A  = { x = 15.0, y = 20.0,",
            "A  = { x = 9.055645084728148, y = 1.449472429148289,",
        ),
        (
            "G1 = { x = -18.825, y = -18.05,",
            "G1 = { x = 1.3572695772627545, y = 2.729735359096418,",
        ),
        (
            "G2 = { x = -1.175, y = -31.95,",
            "G2 = { x = 5.336163685977511, y = 6.2777441238568095,",
        ),
        (
            "P1 = { x = -10.0, y = -25.0 }",
            "P1 = { x = -4.586392528435558, y = -2.5702712934062326 }",
        ),
        (
            "P2 = { x = 12.0, y = -25.0 }",
            "P2 = { x = 3.0153583152100922, y = -9.067454076083825 }",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let (c, full, _) = check(&synthesis_text(&text), 8, 0.002, 41);
    assert!(c > 60 && full > 0, "compared {c}, assembled {full}");
}

#[test]
fn a_slider_s_transmission_window_gradient_matches_finite_differences() {
    // The window at the slide's pin C (the rod against the guide's normal) as pose conditions.
    let base = std::fs::read_to_string(problem_path("slider_crank.toml")).unwrap();
    let text = base.replace(
        "min_link_length = 5.0",
        "min_link_length = 5.0\ntransmission_angle_deg = [75.0, 105.0]",
    );
    assert_ne!(text, base);
    let sp = synthesis_text(&text);
    assert!(
        sp.constraint_names()
            .iter()
            .any(|n| n.starts_with("transmission_angle lower at C")),
        "{:?}",
        sp.constraint_names()
    );
    let (c, full, _) = check(&sp, 10, 0.05, 43);
    assert!(c > 50 && full > 0, "compared {c}, assembled {full}");
}
