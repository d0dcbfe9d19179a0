//! Every four-bar whose coupler point passes five points at prescribed crank rotations (path
//! generation with prescribed timing), by homotopy continuation: first the crank, then the
//! other dyad through the coupler poses the crank fixes (Burmester).
//!
//! In isotropic coordinates (a point (u, v) as u + iv and its conjugate), with the coupler
//! point at the origin at the first point and at delta_j at point j, the crank's ground pivot
//! a, its pin x at the first point and its rotation phi_j (|phi_j| = 1, prescribed), the pin
//! is at a + phi_j (x - a) and, on the coupler turned by theta_j, at delta_j + theta_j x:
//!
//!   theta_j x = w_j := (1 - phi_j) a + phi_j x - delta_j,
//!
//! and theta_j hat theta_j = 1 gives, for j = 1..4,
//!
//!   w_j hat w_j - x hat x = 0,
//!
//! four equations in (x, hat x, a, hat a), each bilinear in (x, a) and (hat x, hat a) (the
//! x hat x terms cancel as phi_j hat phi_j = 1): total degree 16, two-homogeneous count 6.
//! Each real crank fixes the coupler's poses (delta_j, arg theta_j); every other dyad through
//! those five poses is a rocker ([`super::burmester`]).

use super::burmester::{five_pose_dyads, four_bar, Dyad, FourBar, Pose};
use crate::homotopy::{solve, Polynomial, PolynomialSystem, SolveSettings, C64};
use crate::numeric::planar::Vec2;

/// A point of the path and the crank's rotation there from the first point, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedPoint {
    /// The point.
    pub point: Vec2,
    /// The crank's rotation from the first point.
    pub input: f64,
}

/// Every four-bar through five timed points, and the counts of the solve.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedPath {
    /// Paths of the cranks' solve (16, the total degree).
    pub paths: u64,
    /// Distinct finite nonsingular cranks (complex).
    pub finite: usize,
    /// Of those, certified by the alpha test.
    pub certified: usize,
    /// The real cranks.
    pub cranks: Vec<Dyad>,
    /// The four-bars: each real crank with each other real dyad through its poses (`crank`
    /// indexes `cranks`, `rocker` the dyads through that crank's poses).
    pub four_bars: Vec<FourBar>,
}

/// Why five timed points have no four-bars to give.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimedPathError {
    /// A point or an input is not finite.
    #[error("point {0} is not finite")]
    NotFinite(usize),
    /// Two points coincide.
    #[error("points {0} and {1} coincide")]
    Coincide(usize, usize),
}

/// Every four-bar whose coupler point passes `points` with the crank turned by their inputs
/// (`seed` draws the homotopies' gamma and chart).
pub fn timed_path_four_bars(
    points: &[TimedPoint; 5],
    seed: u64,
) -> Result<TimedPath, TimedPathError> {
    for (k, p) in points.iter().enumerate() {
        if !(p.point.x.is_finite() && p.point.y.is_finite() && p.input.is_finite()) {
            return Err(TimedPathError::NotFinite(k + 1));
        }
    }
    let origin = points[0].point;
    let scale = points
        .iter()
        .map(|p| (p.point - origin).norm())
        .fold(0.0, f64::max);
    for i in 0..5 {
        for j in i + 1..5 {
            if (points[i].point - points[j].point).norm() <= 1e-12 * scale {
                return Err(TimedPathError::Coincide(i + 1, j + 1));
            }
        }
    }
    // Unknowns (x, hat x, a, hat a).
    let e = |v: [u32; 4]| v.to_vec();
    let one = C64::new(1.0, 0.0);
    let polys = points[1..]
        .iter()
        .map(|p| {
            let d = (p.point - origin) / scale;
            let (d, dh) = (C64::new(d.x, d.y), C64::new(d.x, -d.y));
            let phi = C64::new(p.input.cos(), p.input.sin());
            let phih = phi.conj();
            let terms = vec![
                ((one - phi) * (one - phih), e([0, 0, 1, 1])),
                ((one - phi) * phih, e([0, 1, 1, 0])),
                (-(one - phi) * dh, e([0, 0, 1, 0])),
                (phi * (one - phih), e([1, 0, 0, 1])),
                (-phi * dh, e([1, 0, 0, 0])),
                (-d * (one - phih), e([0, 0, 0, 1])),
                (-d * phih, e([0, 1, 0, 0])),
                (d * dh, e([0, 0, 0, 0])),
            ];
            Polynomial::new(4, terms).expect("four unknowns")
        })
        .collect();
    let system = PolynomialSystem::new(polys).expect("square");
    let settings = SolveSettings {
        seed,
        ..SolveSettings::default()
    };
    let sols = solve(&system, &settings).expect("16 paths");
    let world = |c: C64| origin + Vec2::new(c.re, c.im) * scale;
    let mut cranks = Vec::new();
    let mut four_bars = Vec::new();
    for p in &sols.paths {
        let crate::homotopy::Endpoint::Finite {
            x: v,
            nonsingular: true,
            certificate,
            ..
        } = &p.endpoint
        else {
            continue;
        };
        let size = v.iter().map(|c| c.norm()).fold(0.0, f64::max);
        let real = (v[1] - v[0].conj()).norm() <= 1e-8 * (1.0 + size)
            && (v[3] - v[2].conj()).norm() <= 1e-8 * (1.0 + size);
        let x = v[0];
        if !real || x.norm() <= 1e-12 * (1.0 + size) {
            continue;
        }
        let (ground, moving) = (world(v[2]), world(x));
        if cranks
            .iter()
            .any(|c: &Dyad| (c.ground - ground).norm() + (c.moving - moving).norm() <= 1e-8 * scale)
        {
            continue; // a jumped path: the same crank twice
        }
        // The coupler's poses the crank fixes: theta_j = w_j / x.
        let mut poses = [Pose {
            point: origin,
            angle: 0.0,
        }; 5];
        for (j, q) in points.iter().enumerate().skip(1) {
            let d = (q.point - origin) / scale;
            let phi = C64::new(q.input.cos(), q.input.sin());
            let w = (one - phi) * v[2] + phi * x - C64::new(d.x, d.y);
            let theta = w / x;
            poses[j] = Pose {
                point: q.point,
                angle: theta.im.atan2(theta.re),
            };
        }
        let mut crank = Dyad {
            ground,
            moving,
            in_body: moving - origin,
            length: (moving - ground).norm(),
            error: 0.0,
            certified: certificate.is_some_and(|c| c.certified()),
        };
        crank.error = poses
            .iter()
            .map(|q| ((crank.moving_at(q) - ground).norm() - crank.length).abs())
            .fold(0.0, f64::max);
        let k = cranks.len();
        cranks.push(crank);
        let Ok(others) = five_pose_dyads(&poses, seed) else {
            continue;
        };
        for (r, other) in others.dyads.iter().enumerate() {
            if let Some(mut f) = four_bar(&poses, &crank, other) {
                (f.crank, f.rocker) = (k, r);
                four_bars.push(f);
            }
        }
    }
    Ok(TimedPath {
        paths: sols.bezout,
        finite: sols.distinct,
        certified: sols.certified,
        cranks,
        four_bars,
    })
}
