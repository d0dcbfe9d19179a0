//! Analytic constraint Jacobians (Phi_q, Phi_phi, Phi_x0) against central finite differences,
//! at random poses and designs (property tests).

use centrode::kinematics::constraints::ConstraintSet;
use proptest::prelude::*;

use crate::common::{load, mech, problem_path};

fn four_point_relative() -> centrode::Mechanism {
    // A coupler with four points and a driver relative to a moving body: every equation kind.
    mech(
        r#"
[points]
A  = { x = 0.0, y = 0.0, fixed = true }
B  = { x = 3.0, y = 0.3, fixed = true }
P1 = { x = 0.2, y = 2.5 }
P2 = { x = 2.0, y = 2.7 }
C  = { x = 1.0, y = 4.0 }
D  = { x = 2.5, y = 3.5 }
[bodies]
ground = ["A", "B"]
crank = ["A", "P1"]
coupler = ["P1", "P2", "C", "D"]
rocker = ["B", "P2"]
[driver]
body = "coupler"
relative_to = "rocker"
"#,
    )
}

fn mechanisms() -> Vec<centrode::Mechanism> {
    let relative = {
        let text = std::fs::read_to_string(problem_path("paper_sixbar.toml")).unwrap();
        mech(&text.replace(
            "segment = [\"P3\", \"P4\"]",
            "body = \"link6\"\nrelative_to = \"link4\"",
        ))
    };
    vec![
        load("paper_fourbar.toml"),
        load("paper_sixbar.toml"),
        four_point_relative(),
        relative,
        load("slider_crank.toml"),
        crate::common::whitworth(),
        crate::common::slider_block(),
        crate::common::actuated_rocker(),
        crate::common::slide_driven_slider_crank(),
        crate::common::slide_driven_whitworth(),
    ]
}

/// sum_k w_k d^2 Phi_k / dq^2 ([`ConstraintSet::add_second_order`]) against central
/// differences of Phi_q^T w.
fn check_second_order(
    cs: &ConstraintSet,
    x: &[f64],
    x0: &[f64],
    phi: f64,
    w: &[f64],
) -> Result<(), TestCaseError> {
    let (n, nq) = (cs.n_rows, cs.n_q);
    let mut hess = vec![0.0; nq * nq];
    cs.add_second_order(x, x0, phi, w, &mut hess);
    let grad = |x: &[f64]| {
        let (mut f, mut jq) = (vec![0.0; n], vec![0.0; n * nq]);
        cs.residual_and_jacobian(x, x0, phi, &mut f, &mut jq);
        (0..nq)
            .map(|c| (0..n).map(|r| w[r] * jq[r * nq + c]).sum::<f64>())
            .collect::<Vec<f64>>()
    };
    let h = 1e-6;
    for (p, s) in cs.slot.iter().enumerate() {
        let Some(s) = s else { continue };
        for c in 0..2 {
            let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
            xp[2 * p + c] += h;
            xm[2 * p + c] -= h;
            let (gp, gm) = (grad(&xp), grad(&xm));
            for r in 0..nq {
                let fd = (gp[r] - gm[r]) / (2.0 * h);
                let an = hess[r * nq + 2 * s + c];
                prop_assert!(
                    (fd - an).abs() < 1e-6 * (1.0 + fd.abs()),
                    "H[{r}][{}]: fd {fd} analytic {an}",
                    2 * s + c
                );
            }
        }
    }
    Ok(())
}

/// Checks all three Jacobians of `cs` at (x, x0, phi) against central differences.
fn check(
    cs: &ConstraintSet,
    x: &[f64],
    x0: &[f64],
    phi: f64,
    scale: f64,
) -> Result<(), TestCaseError> {
    let (n, nq, nx) = (cs.n_rows, cs.n_q, cs.n_x);
    // A step relative to the design's size: the rows are of degree 2 in length, and a fixed
    // step on a large design leaves the differences to rounding.
    let h = 1e-6 * scale.max(1.0);
    let mut f = vec![0.0; n];
    let mut jq = vec![0.0; n * nq];
    cs.residual_and_jacobian(x, x0, phi, &mut f, &mut jq);
    let mut jphi = vec![0.0; n];
    cs.jacobian_phi(x, x0, phi, &mut jphi);
    let mut jz = vec![0.0; n * nx];
    cs.jacobian_x0(x, x0, phi, &mut jz);
    // The residual alone is the same, bit for bit, and Phi is a polynomial of degree 2 in x
    // (Levenberg-Marquardt's line search relies on it): along any step its third difference
    // vanishes.
    let mut r = vec![0.0; n];
    cs.residual(x, x0, phi, &mut r);
    prop_assert!(r.iter().zip(&f).all(|(a, b)| a.to_bits() == b.to_bits()));
    let step: Vec<f64> = (0..nx).map(|i| 0.1 * ((i * 7 % 5) as f64 - 2.0)).collect();
    let at = |t: f64| {
        let mut xt = x.to_vec();
        cs.add_q(&mut xt, &step[..nq], t);
        let mut out = vec![0.0; n];
        cs.residual(&xt, x0, phi, &mut out);
        out
    };
    let (r1, r2, r3) = (at(1.0), at(2.0), at(3.0));
    for k in 0..n {
        // The third difference of a quadratic vanishes.
        let d3 = r3[k] - 3.0 * r2[k] + 3.0 * r1[k] - r[k];
        let size = r3[k].abs() + r2[k].abs() + r1[k].abs() + r[k].abs();
        prop_assert!(
            d3.abs() <= 1e-12 * (1.0 + size),
            "row {k}: third difference {d3}"
        );
    }
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let tol = |a: f64| 1e-6 * (1.0 + a.abs());
    // Phi_q: perturb the moving coordinates of x.
    for (p, s) in cs.slot.iter().enumerate() {
        let Some(s) = s else { continue };
        for c in 0..2 {
            let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
            xp[2 * p + c] += h;
            xm[2 * p + c] -= h;
            cs.residual(&xp, x0, phi, &mut fp);
            cs.residual(&xm, x0, phi, &mut fm);
            for r in 0..n {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                let an = jq[r * nq + 2 * s + c];
                prop_assert!(
                    (fd - an).abs() < tol(fd),
                    "Phi_q[{r}][{}]: fd {fd} analytic {an}",
                    2 * s + c
                );
            }
        }
    }
    // Phi_phi.
    cs.residual(x, x0, phi + h, &mut fp);
    cs.residual(x, x0, phi - h, &mut fm);
    for r in 0..n {
        let fd = (fp[r] - fm[r]) / (2.0 * h);
        prop_assert!(
            (fd - jphi[r]).abs() < tol(fd),
            "Phi_phi[{r}]: fd {fd} analytic {}",
            jphi[r]
        );
    }
    // Phi_x0: a fixed point's current position moves with its initial one.
    for p in 0..nx / 2 {
        for c in 0..2 {
            let (mut zp, mut zm) = (x0.to_vec(), x0.to_vec());
            zp[2 * p + c] += h;
            zm[2 * p + c] -= h;
            let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
            if cs.fixed[p] {
                xp[2 * p + c] += h;
                xm[2 * p + c] -= h;
            }
            cs.residual(&xp, &zp, phi, &mut fp);
            cs.residual(&xm, &zm, phi, &mut fm);
            for r in 0..n {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                let an = jz[r * nx + 2 * p + c];
                prop_assert!(
                    (fd - an).abs() < tol(fd),
                    "Phi_x0[{r}][{}]: fd {fd} analytic {an}",
                    2 * p + c
                );
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(72))]
    #[test]
    fn constraint_jacobians_match_finite_differences(
        which in 0usize..1000,
        noise in prop::collection::vec(-1.0f64..1.0, 28),
        dz in prop::collection::vec(-0.5f64..0.5, 28),
        phi in -3.2f64..3.2,
    ) {
        // Every mechanism of the list, whatever its length.
        let all = mechanisms();
        let m = &all[which % all.len()];
        let cs = ConstraintSet::new(m);
        let scale = m.length_scale();
        let x0: Vec<f64> = m.initial_coordinates().iter().zip(&dz).map(|(v, d)| v + d * scale * 0.2).collect();
        let mut x = x0.clone();
        for (p, s) in cs.slot.iter().enumerate() {
            if s.is_some() {
                x[2 * p] += noise[2 * p] * scale;
                x[2 * p + 1] += noise[2 * p + 1] * scale;
            }
        }
        check(&cs, &x, &x0, phi, scale)?;
        let w: Vec<f64> = (0..cs.n_rows).map(|r| noise[(r * 5) % 28]).collect();
        check_second_order(&cs, &x, &x0, phi, &w)?;
    }
}
