//! Every four-bar function generator through three to five precision points (Freudenstein),
//! by homotopy continuation.
//!
//! With the ground pivots A, D at distance d, the crank A-B (length a) at angle phi and the
//! rocker D-C (length c) at psi from the ground line A -> D, the coupler |B - C| = b holds
//! where (Freudenstein's equation)
//!
//!   K1 cos psi - K2 cos phi + K3 = cos(phi - psi),
//!   K1 = d / a, K2 = d / c, K3 = (a^2 - b^2 + c^2 + d^2) / (2 a c).
//!
//! A precision point asks for the rotations (dphi_j, dpsi_j) from the start: phi_j = phi0 +
//! dphi_j, psi_j = psi0 + dpsi_j. With (c1, s1) = (cos phi0, sin phi0) and (c2, s2) likewise
//! for psi0, each point gives
//!
//!   K1 (c2 cos dpsi - s2 sin dpsi) - K2 (c1 cos dphi - s1 sin dphi) + K3
//!     - (c1 c2 + s1 s2) cos(dphi - dpsi) + (s1 c2 - c1 s2) sin(dphi - dpsi) = 0.
//!
//! Three points with phi0 and psi0 given are linear in K; four leave psi0 free (with
//! c2^2 + s2^2 = 1: five equations of degree 2, 32 paths); five leave both free (seven
//! equations, 128 paths). Each real solution with b^2 > 0 is a four-bar (a negative a or c is
//! the crank or rocker turned by half a turn: (-K1, K2, -K3, phi0 + pi) and (K1, -K2, -K3,
//! psi0 + pi) solve the same equations, so every four-bar is found 2^(free angles) times and
//! counted once).

use crate::homotopy::{solve, Polynomial, PolynomialSystem, SolveSettings};
use crate::numeric::planar::Vec2;

/// A precision point: the crank's and the rocker's rotations from the start, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrecisionPoint {
    /// dphi, the crank's rotation.
    pub input: f64,
    /// dpsi, the rocker's rotation.
    pub output: f64,
}

/// A function generator: start angles from the ground line and link lengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Generator {
    /// phi0, the crank's start angle from the ground line A -> D, radians.
    pub crank_angle: f64,
    /// psi0, the rocker's start angle from the ground line, radians.
    pub rocker_angle: f64,
    /// a = |A - B|.
    pub crank: f64,
    /// b = |B - C|.
    pub coupler: f64,
    /// c = |D - C|.
    pub rocker: f64,
    /// The largest |Freudenstein residual| over the points (rounding level).
    pub residual: f64,
    /// Certified by Smale's alpha test (always true for the linear three-point case).
    pub certified: bool,
}

/// The generators of precision points and the counts.
#[derive(Debug, Clone, PartialEq)]
pub struct Generators {
    /// The real four-bars.
    pub generators: Vec<Generator>,
    /// Paths tracked (0 for three points: a linear solve).
    pub paths: u64,
    /// Distinct finite nonsingular solutions (complex).
    pub finite: usize,
    /// Of those, real.
    pub real: usize,
    /// Real solutions that are no four-bar (b^2 <= 0, or K1 or K2 zero).
    pub not_four_bars: usize,
    /// Real solutions that repeat a four-bar: (-K1, K2, -K3, phi0 + pi) and (K1, -K2, -K3,
    /// psi0 + pi) are the same linkage (a or c negative), so each free start angle doubles
    /// the solutions of one four-bar (two for four points, four for five).
    pub repeats: usize,
}

/// Why the points have no generators to give.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FreudensteinError {
    /// Not three to five points.
    #[error("{0} precision points; exact function generation takes three, four or five")]
    Count(usize),
    /// A value is not finite.
    #[error("precision point {0} is not finite")]
    NotFinite(usize),
    /// Three points whose linear system is singular.
    #[error("the three precision points make a singular system (two alike?)")]
    Singular,
}

/// Every four-bar through `points` with ground length `d`; `start` gives (phi0, psi0) where
/// three or four points leave them fixed (four points use phi0 only).
pub fn function_generators(
    points: &[PrecisionPoint],
    d: f64,
    start: (f64, f64),
    seed: u64,
) -> Result<Generators, FreudensteinError> {
    let n = points.len();
    if !(3..=5).contains(&n) {
        return Err(FreudensteinError::Count(n));
    }
    if let Some(k) = points
        .iter()
        .position(|p| !(p.input.is_finite() && p.output.is_finite()))
    {
        return Err(FreudensteinError::NotFinite(k + 1));
    }
    // Per point, the coefficients of K1 (on c2, s2), K2 (on c1, s1), and the cross terms.
    let rows: Vec<[f64; 6]> = points
        .iter()
        .map(|p| {
            let dd = p.input - p.output;
            [
                p.output.cos(),
                p.output.sin(),
                p.input.cos(),
                p.input.sin(),
                dd.cos(),
                dd.sin(),
            ]
        })
        .collect();
    let residual = |g: [f64; 5]| {
        // g = (K1, K2, K3, phi0, psi0)
        points
            .iter()
            .map(|p| {
                let (phi, psi) = (g[3] + p.input, g[4] + p.output);
                (g[0] * psi.cos() - g[1] * phi.cos() + g[2] - (phi - psi).cos()).abs()
            })
            .fold(0.0, f64::max)
    };
    let mut found: Vec<([f64; 5], bool)> = Vec::new();
    let mut paths = 0u64;
    let finite;
    if n == 3 {
        let (c1, s1, c2, s2) = (start.0.cos(), start.0.sin(), start.1.cos(), start.1.sin());
        let m = nalgebra::Matrix3::from_fn(|i, j| {
            let r = rows[i];
            [c2 * r[0] - s2 * r[1], -(c1 * r[2] - s1 * r[3]), 1.0][j]
        });
        let rhs = nalgebra::Vector3::from_fn(|i, _| {
            let r = rows[i];
            (c1 * c2 + s1 * s2) * r[4] - (s1 * c2 - c1 * s2) * r[5]
        });
        let k = m.lu().solve(&rhs).ok_or(FreudensteinError::Singular)?;
        found.push(([k[0], k[1], k[2], start.0, start.1], true));
        finite = 1;
    } else {
        // Unknowns: K1, K2, K3, c2, s2 (four points) and c1, s1 (five).
        let free_phi = n == 5;
        let v = if free_phi { 7 } else { 5 };
        let (k1, k2, k3, c2, s2, c1, s1) = (0, 1, 2, 3, 4, 5, 6);
        let e = |vars: &[usize]| {
            let mut x = vec![0u32; v];
            for &i in vars {
                x[i] += 1;
            }
            x
        };
        let (fc1, fs1) = (start.0.cos(), start.0.sin());
        let mut polys = Vec::new();
        for r in &rows {
            let mut t: Vec<(f64, Vec<u32>)> =
                vec![(r[0], e(&[k1, c2])), (-r[1], e(&[k1, s2])), (1.0, e(&[k3]))];
            if free_phi {
                t.extend([
                    (-r[2], e(&[k2, c1])),
                    (r[3], e(&[k2, s1])),
                    (-r[4], e(&[c1, c2])),
                    (-r[4], e(&[s1, s2])),
                    (r[5], e(&[s1, c2])),
                    (-r[5], e(&[c1, s2])),
                ]);
            } else {
                t.extend([
                    (-(fc1 * r[2] - fs1 * r[3]), e(&[k2])),
                    (-r[4] * fc1 + r[5] * fs1, e(&[c2])),
                    (-r[4] * fs1 - r[5] * fc1, e(&[s2])),
                ]);
            }
            polys.push(Polynomial::real(v, t).expect("v exponents"));
        }
        polys.push(
            Polynomial::real(
                v,
                [(1.0, e(&[c2, c2])), (1.0, e(&[s2, s2])), (-1.0, e(&[]))],
            )
            .expect("v exponents"),
        );
        if free_phi {
            polys.push(
                Polynomial::real(
                    v,
                    [(1.0, e(&[c1, c1])), (1.0, e(&[s1, s1])), (-1.0, e(&[]))],
                )
                .expect("v exponents"),
            );
        }
        let system = PolynomialSystem::new(polys).expect("square");
        let settings = SolveSettings {
            seed,
            ..SolveSettings::default()
        };
        let sols = solve(&system, &settings).expect("at most 128 paths");
        paths = sols.bezout;
        finite = sols.distinct;
        for r in sols.real_solutions(settings.real_tolerance) {
            let re = &r.x;
            let phi0 = if free_phi {
                re[s1].atan2(re[c1])
            } else {
                start.0
            };
            found.push((
                [re[k1], re[k2], re[k3], phi0, re[s2].atan2(re[c2])],
                r.certified,
            ));
        }
    }
    let real = found.len();
    let mut generators = Vec::new();
    let mut invalid = 0;
    for (g, certified) in found {
        let [kk1, kk2, kk3, phi0, psi0] = g;
        if kk1 == 0.0 || kk2 == 0.0 {
            invalid += 1;
            continue;
        }
        let (a, c) = (d / kk1, d / kk2);
        let b2 = a * a + c * c + d * d - 2.0 * a * c * kk3;
        if b2 <= 0.0 || !b2.is_finite() {
            invalid += 1;
            continue;
        }
        let half = |v: f64, x: f64| if v < 0.0 { x + std::f64::consts::PI } else { x };
        let g = Generator {
            crank_angle: half(a, phi0),
            rocker_angle: half(c, psi0),
            crank: a.abs(),
            coupler: b2.sqrt(),
            rocker: c.abs(),
            residual: residual(g),
            certified,
        };
        // A half turn of the crank's or the rocker's start angle with the signs of (K1, K3) or
        // (K2, K3) is one four-bar (a or c negative).
        let same = |h: &Generator| {
            let turn = |x: f64, y: f64| (x - y).sin().abs() + ((x - y).cos() - 1.0).abs();
            (h.crank - g.crank).abs() + (h.coupler - g.coupler).abs() + (h.rocker - g.rocker).abs()
                <= 1e-8 * d
                && turn(h.crank_angle, g.crank_angle) <= 1e-8
                && turn(h.rocker_angle, g.rocker_angle) <= 1e-8
        };
        if !generators.iter().any(same) {
            generators.push(g);
        }
    }
    Ok(Generators {
        not_four_bars: invalid,
        repeats: real - invalid - generators.len(),
        generators,
        paths,
        finite,
        real,
    })
}

/// A function generator as a mechanism, checked by an analysis at the precision points.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionFourBar {
    /// The generator.
    pub generator: Generator,
    /// The four-bar: ground pivots as named, moving pins B and C, driven by its crank at the
    /// first precision point.
    pub mechanism: crate::kinematics::Mechanism,
    /// Assembles at every point's input on the branch of the first (no branch defect).
    pub on_one_branch: bool,
    /// The largest error of the rocker's rotation over the points, radians (0 where it does
    /// not assemble on one branch).
    pub angle_error: f64,
    /// On one branch, the rocker's rotation within 1e-8 rad of every point's (else it passes
    /// them in the other assembly mode: a circuit defect).
    pub meets_points: bool,
}

/// Each of `generators` built on the ground pivots `crank_pivot` and `rocker_pivot` (name
/// and position; angles from the line between them) and analysed at `points`' inputs.
pub fn four_bars(
    generators: &[Generator],
    crank_pivot: (&str, Vec2),
    rocker_pivot: (&str, Vec2),
    points: &[PrecisionPoint],
) -> Vec<FunctionFourBar> {
    use crate::numeric::planar::point;
    let ((na, ga), (nd, gd)) = (crank_pivot, rocker_pivot);
    let ground = gd - ga;
    let beta = ground.y.atan2(ground.x);
    let turn = |r: f64, angle: f64| Vec2::new(r * (beta + angle).cos(), r * (beta + angle).sin());
    let inputs: Vec<f64> = points.iter().map(|p| p.input).collect();
    let mut out = Vec::new();
    for g in generators {
        let (b, c) = (
            ga + turn(g.crank, g.crank_angle),
            gd + turn(g.rocker, g.rocker_angle),
        );
        let built = crate::kinematics::MechanismBuilder::new()
            .fixed(na, ga.x, ga.y)
            .fixed(nd, gd.x, gd.y)
            .point("B", b.x, b.y)
            .point("C", c.x, c.y)
            .body("ground", [na, nd])
            .body("crank", [na, "B"])
            .body("coupler", ["B", "C"])
            .body("rocker", [nd, "C"])
            .drive_relative("crank", "ground")
            .build();
        let Ok(mechanism) = built else { continue };
        let request = crate::analysis::AnalysisRequest {
            phi: inputs.clone(),
            ..Default::default()
        };
        let analysis = crate::analysis::analyze(&mechanism, &request);
        // The rocker D -> C's direction (points 1 and 3 as built).
        let rocker = |x: &[f64]| {
            let v = point(x, 3) - point(x, 1);
            v.y.atan2(v.x)
        };
        let x0 = mechanism.initial_coordinates();
        let on_one_branch = (0..points.len()).all(|j| analysis.sweep.assembled[j]);
        let mut angle_error = 0.0f64;
        if on_one_branch {
            for (j, p) in points.iter().enumerate() {
                let d = rocker(analysis.sweep.pose(j)) - rocker(&x0) - p.output;
                angle_error = angle_error.max(d.sin().atan2(d.cos()).abs());
            }
        }
        out.push(FunctionFourBar {
            generator: *g,
            mechanism,
            on_one_branch,
            angle_error,
            meets_points: on_one_branch && angle_error <= 1e-8,
        });
    }
    out
}
