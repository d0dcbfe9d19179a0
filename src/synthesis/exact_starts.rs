//! Exact solutions as starts: for a four-bar whose one target is a path with offset timing
//! (equal or given crank steps from a free start), the four-bars through five of its points
//! at their crank rotations ([`super::timed_path`]) are designs that meet those five exactly;
//! `auto` puts them in its first exploration sample beside the problem's own design, where
//! the ranking by F decides whether a race starts from them (on `path_case3` every one of
//! them reaches the best known value in 21 to 31 Levenberg-Marquardt evaluations,
//! docs/exact.md).
//!
//! Five-point subsets: for k = 0..min(8, N), the points k + floor(j N / 5) (mod N), j = 0..5,
//! in the order of their inputs; each defect-free four-bar inside the bounds gives a start,
//! its initial pose the four-bar at the subset's first point and its offset the one that puts
//! that point's input there.

use super::burmester::FourBar;
use super::model::{Follows, InputModel, SynthesisProblem, VariableKind};
use super::timed_path::{timed_path_four_bars, TimedPoint};
use crate::kinematics::Driver;

/// The mechanism's crank pivot, crank pin, rocker pin and rocker pivot (A, B, C, D), where it
/// is a four-bar of five points driven by a crank at the ground.
fn four_bar_points(sp: &SynthesisProblem) -> Option<[usize; 4]> {
    let m = sp.mechanism();
    if m.points.len() != 5 || m.bodies.len() != 4 {
        return None;
    }
    let loops = m.four_bar_loops();
    let l = loops.first()?;
    if l.bodies[0] != m.ground {
        return None;
    }
    let Driver::Segment { from, to, body } = m.driver else {
        return None;
    };
    let [j01, j12, j23, j30] = l.joints;
    let abcd = if body == l.bodies[1] {
        [j01, j12, j23, j30]
    } else if body == l.bodies[3] {
        [j30, j23, j12, j01]
    } else {
        return None;
    };
    (from == abcd[0] && to == abcd[1]).then_some(abcd)
}

/// The starts (design vectors) from the exact four-bars through five-point subsets of the
/// problem's path target; empty where the problem is not of that kind.
pub fn exact_starts(sp: &SynthesisProblem) -> Vec<Vec<f64>> {
    let Some(abcd) = four_bar_points(sp) else {
        return Vec::new();
    };
    // One target with points (the samples of the motion between its inputs aside).
    let mut targets = sp
        .targets()
        .iter()
        .enumerate()
        .filter(|(_, t)| !t.assembly_only);
    let (Some((ti, t)), None) = (targets.next(), targets.next()) else {
        return Vec::new();
    };
    let (Follows::Path { point: tracer }, InputModel::Offset { base, var }) =
        (t.follows, &t.inputs)
    else {
        return Vec::new();
    };
    let n = t.points.len();
    if n < 5 || abcd.contains(&tracer) {
        return Vec::new();
    }
    let (lo, hi) = sp.bounds();
    let z0 = sp.initial_design();
    let mut x0 = vec![0.0; 2 * sp.mechanism().points.len()];
    sp.design_coordinates(&z0, &mut x0);
    let mut starts = Vec::new();
    for k in 0..n.min(8) {
        let mut idx: Vec<usize> = (0..5).map(|j| (k + j * n / 5) % n).collect();
        idx.sort_by(|&a, &b| base[a].total_cmp(&base[b]));
        idx.dedup();
        if idx.len() != 5 {
            continue;
        }
        let five: [TimedPoint; 5] = std::array::from_fn(|j| TimedPoint {
            point: t.points[idx[j]],
            input: base[idx[j]] - base[idx[0]],
        });
        let Ok(found) = timed_path_four_bars(&five, 1) else {
            continue;
        };
        for f in found.four_bars.iter().filter(|f| f.defect_free()) {
            if let Some(z) = design(sp, ti, f, abcd, tracer, &x0, base[idx[0]], *var, &lo, &hi) {
                starts.push(z);
            }
        }
    }
    starts
}

/// The design vector of four-bar `f` (its points A, D, B, C, P in that order) in `sp`, the
/// offset of target `target` putting input `first` at its initial pose; None outside the
/// bounds.
#[allow(clippy::too_many_arguments)]
fn design(
    sp: &SynthesisProblem,
    target: usize,
    f: &FourBar,
    [a, b, c, d]: [usize; 4],
    tracer: usize,
    x0: &[f64],
    first: f64,
    var: usize,
    lo: &[f64],
    hi: &[f64],
) -> Option<Vec<f64>> {
    let xs = f.mechanism.initial_coordinates();
    let mut x = x0.to_vec();
    for (from, to) in [(0, a), (1, d), (2, b), (3, c), (4, tracer)] {
        x[2 * to] = xs[2 * from];
        x[2 * to + 1] = xs[2 * from + 1];
    }
    let t = &sp.targets()[target];
    let shift = if t.absolute {
        sp.driver_angle(&x).0
    } else {
        0.0
    };
    let mut z = sp.initial_design();
    for (i, v) in sp.variables().iter().enumerate() {
        z[i] = match v.kind {
            VariableKind::Coordinate(j) => x[j],
            VariableKind::Offset { .. } if i == var => {
                // phi = first + offset - shift = 0 at the initial pose, within the bounds.
                let raw = shift - first;
                let tau = std::f64::consts::TAU;
                raw + ((lo[i] - raw) / tau).ceil() * tau
            }
            _ => z[i],
        };
        if !(lo[i]..=hi[i]).contains(&z[i]) {
            return None;
        }
    }
    Some(z)
}
