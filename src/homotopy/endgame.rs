//! The Cauchy endgame: the end z(1) of a path whose endpoint is singular (a solution of
//! multiplicity above one, finite or at infinity), where the tracker slows down and the
//! last Newton steps lose half the digits or more.
//!
//! Near t = 1 a path is a branch of a Puiseux series: with s^c = 1 - t (c the winding
//! number) z(s) = sum_k a_k s^k is analytic in s, and z(1) = a_0. Once around t = 1 on the
//! circle |1 - t| = r turns s by 1/c of a turn, so the path is back at its start after c
//! loops, and by Cauchy's integral formula a_0 = (1 / 2 pi i) (contour integral of z(s) / s
//! ds). The trapezoid rule on the c M points at equal angles (M per loop) is the mean of z
//! there; it integrates s^k exactly for every k not a multiple of c M, so its error is
//! |a_(cM)| r^M + ... The radius shrinks geometrically (r, lambda r, lambda^2 r, ...), the
//! path followed along the real axis between radii, until two estimates agree.
//!
//! On the projective chart a . z = 1 the mean of points of the chart is on the chart, and a
//! path to infinity has z_0(1) = 0 like any other coordinate: the endgame tells a singular
//! solution at infinity from a finite one by |z_0| of its estimate.

use super::tracker::{track_route, Homotopy, PathEnd, Route, TrackSettings};
use super::C64;

/// Settings of [`cauchy_endgame`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndgameSettings {
    /// The first radius r = 1 - t where the endgame starts.
    pub start: f64,
    /// The ratio lambda of consecutive radii.
    pub ratio: f64,
    /// Points M per loop (the trapezoid rule's samples).
    pub samples: usize,
    /// At most this many loops before a path is taken not to close (winding number).
    pub max_winding: usize,
    /// Below this radius the endgame stops, unconverged.
    pub min_radius: f64,
    /// Two estimates agree where they differ by at most this times |z| (infinity norms).
    pub tolerance: f64,
    /// A loop closes where it ends within this times |z| of its start.
    pub closing: f64,
}

impl Default for EndgameSettings {
    fn default() -> Self {
        EndgameSettings {
            start: 0.1,
            ratio: 0.25,
            samples: 8,
            max_winding: 16,
            min_radius: 1e-12,
            tolerance: 1e-11,
            closing: 1e-7,
        }
    }
}

/// The endgame's estimate of a path's end.
#[derive(Debug, Clone, PartialEq)]
pub struct EndgameEstimate {
    /// z(1) on the chart.
    pub z: Vec<C64>,
    /// The winding number c (loops before the path closed).
    pub winding: usize,
    /// The radius of the last loops.
    pub radius: f64,
    /// Two consecutive estimates agreed within the tolerance.
    pub converged: bool,
    /// Steps accepted along the way.
    pub steps: usize,
}

fn inf_norm(v: &[C64]) -> f64 {
    v.iter().map(|c| c.norm()).fold(0.0, f64::max)
}

fn distance(a: &[C64], b: &[C64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
}

/// The Cauchy endgame of `h` from `z`, a point of the path at t = 1 - `settings.start`:
/// the last estimate (converged or not), None where no loops closed.
pub fn cauchy_endgame(
    h: &impl Homotopy,
    z: Vec<C64>,
    settings: &EndgameSettings,
    track: &TrackSettings,
) -> Option<EndgameEstimate> {
    // Each arc and each step inward is smooth in s (an arc turns s by 1 / (c M) of a turn):
    // long first steps, the corrector's tolerance as along the path.
    let track = &TrackSettings {
        initial_step: track.initial_step.max(0.25),
        max_step: track.max_step.max(1.0),
        ..*track
    };
    let mut z = z;
    let mut r = settings.start;
    let mut steps = 0usize;
    let mut last: Option<EndgameEstimate> = None;
    loop {
        // Where the loops fail (a branch point of another path inside the circle) or do not
        // close, the radius shrinks and they are tried again.
        if let Some((estimate, winding)) = loops(h, &z, r, settings, track, &mut steps) {
            if let Some(previous) = &last {
                if previous.winding == winding
                    && distance(&estimate, &previous.z) <= settings.tolerance * inf_norm(&estimate)
                {
                    return Some(EndgameEstimate {
                        z: estimate,
                        winding,
                        radius: r,
                        converged: true,
                        steps,
                    });
                }
            }
            last = Some(EndgameEstimate {
                z: estimate,
                winding,
                radius: r,
                converged: false,
                steps,
            });
        }
        let next = r * settings.ratio;
        if next < settings.min_radius {
            return last;
        }
        let inward = track_route(h, z, &Route::real(1.0 - r, 1.0 - next), track);
        steps += inward.steps;
        if inward.end != PathEnd::Reached {
            return last;
        }
        z = inward.z;
        r = next;
    }
}

/// The loops about t = 1 at radius `r` from `z` (at t = 1 - r) until the path closes: the
/// mean of the samples and the winding number; None where a loop fails or it does not close.
fn loops(
    h: &impl Homotopy,
    z: &[C64],
    r: f64,
    settings: &EndgameSettings,
    track: &TrackSettings,
    steps: &mut usize,
) -> Option<(Vec<C64>, usize)> {
    let m = settings.samples.max(3);
    let mut sum = vec![C64::new(0.0, 0.0); z.len()];
    let mut here = z.to_vec();
    let arc = std::f64::consts::TAU / m as f64;
    for winding in 1..=settings.max_winding {
        for j in 0..m {
            sum.iter_mut().zip(&here).for_each(|(s, v)| *s += v);
            let route = Route::Arc {
                radius: r,
                from: arc * j as f64,
                to: arc * (j + 1) as f64,
            };
            let path = track_route(h, here, &route, track);
            *steps += path.steps;
            if path.end != PathEnd::Reached {
                return None;
            }
            here = path.z;
        }
        if distance(&here, z) <= settings.closing * inf_norm(z) {
            let count = (winding * m) as f64;
            return Some((sum.into_iter().map(|s| s / count).collect(), winding));
        }
    }
    None
}
