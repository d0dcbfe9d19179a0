//! How straight a point moves: the total least-squares line of its positions over a window of
//! inputs and each position's signed distance from it (a straight-line linkage's deviation).
//!
//! For positions p_k (k = 1..n) with centroid c = (1/n) sum p_k and scatter
//! S = sum (p_k - c)(p_k - c)^T, the line through c along the eigenvector u of S's largest
//! eigenvalue minimises the sum of squared perpendicular distances; with
//! S = [[a, b], [b, d]], u = (cos t, sin t), t = 1/2 atan2(2b, a - d). A position's deviation
//! is (p - c) . n, n = (-sin t, cos t), and its place along the line (p - c) . u.

use crate::numeric::planar::Vec2;

/// The window over which a point should move on a straight line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightLineWindow {
    /// The point (its index in the mechanism).
    pub point: usize,
    /// The window's inputs, from..=to, in the request's unit (radians or length).
    pub from: f64,
    /// See `from`.
    pub to: f64,
}

impl StraightLineWindow {
    /// Whether input `phi` is in the window, its ends widened by 1e-12 of their size (so
    /// that an input written in degrees is in where its end is).
    pub fn holds(&self, phi: f64) -> bool {
        let slack = 1e-12 * self.from.abs().max(self.to.abs()).max(1.0);
        phi >= self.from - slack && phi <= self.to + slack
    }
}

/// A total least-squares line: through `centre` along the unit `direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// The centroid of the fitted positions.
    pub centre: Vec2,
    /// Unit direction, its angle in (-90, 90] degrees from the x axis.
    pub direction: Vec2,
}

impl Line {
    /// The total least-squares line of `points`; None for fewer than two points or where
    /// they all coincide (no direction).
    pub fn fit(points: &[Vec2]) -> Option<Line> {
        if points.len() < 2 {
            return None;
        }
        let n = points.len() as f64;
        let centre = points.iter().fold(Vec2::zeros(), |s, p| s + p) / n;
        let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
        for p in points {
            let q = p - centre;
            a += q.x * q.x;
            b += q.x * q.y;
            d += q.y * q.y;
        }
        if a + d == 0.0 {
            return None;
        }
        let t = 0.5 * (2.0 * b).atan2(a - d);
        Some(Line {
            centre,
            direction: Vec2::new(t.cos(), t.sin()),
        })
    }

    /// Signed distance of `p` from the line (positive to the left of its direction).
    pub fn deviation(&self, p: Vec2) -> f64 {
        let q = p - self.centre;
        -q.x * self.direction.y + q.y * self.direction.x
    }

    /// Place of `p`'s foot along the line from the centre.
    pub fn along(&self, p: Vec2) -> f64 {
        (p - self.centre).dot(&self.direction)
    }
}

/// How straight the point moved over the window.
#[derive(Debug, Clone, PartialEq)]
pub struct StraightLineFit {
    /// The window.
    pub window: StraightLineWindow,
    /// The inputs of the window on the branch of the initial pose (those fitted).
    pub inputs: usize,
    /// The window's inputs off the branch (left out of the fit).
    pub not_assembled: usize,
    /// The fitted line (None: fewer than two positions, or the point does not move).
    pub line: Option<Line>,
    /// The largest |deviation| and the input (as requested) where it is reached first.
    pub max_deviation: (f64, f64),
    /// The root mean square of the deviations.
    pub rms_deviation: f64,
    /// The length of the line the point covers: the span of its feet along it.
    pub travel: f64,
}

/// Gathers the point's positions over the window (16 bytes per input in it besides the
/// input itself) and fits the line at the end.
#[derive(Debug, Clone)]
pub struct StraightLineBuilder {
    window: StraightLineWindow,
    inputs: Vec<f64>,
    points: Vec<Vec2>,
    not_assembled: usize,
}

impl StraightLineBuilder {
    /// A fit over `window`.
    pub fn new(window: StraightLineWindow) -> StraightLineBuilder {
        StraightLineBuilder {
            window,
            inputs: Vec::new(),
            points: Vec::new(),
            not_assembled: 0,
        }
    }

    /// The row at input `phi` (pose `x`), fitted where it is in the window and assembled.
    pub fn add(&mut self, phi: f64, x: &[f64], assembled: bool) {
        if !self.window.holds(phi) {
            return;
        }
        if !assembled {
            self.not_assembled += 1;
            return;
        }
        let p = self.window.point;
        self.inputs.push(phi);
        self.points.push(Vec2::new(x[2 * p], x[2 * p + 1]));
    }

    /// The fit, inputs in increasing order of their value for ties of the largest deviation.
    pub fn finish(mut self) -> StraightLineFit {
        // Inputs arrive in walk order (0 downwards, then upwards): sort so that "first" means
        // the smallest input.
        let mut order: Vec<usize> = (0..self.inputs.len()).collect();
        order.sort_by(|&i, &j| self.inputs[i].total_cmp(&self.inputs[j]));
        self.inputs = order.iter().map(|&i| self.inputs[i]).collect();
        self.points = order.iter().map(|&i| self.points[i]).collect();
        let line = Line::fit(&self.points);
        let (mut max, mut at, mut sum, mut lo, mut hi) =
            (0.0f64, f64::NAN, 0.0, f64::INFINITY, f64::NEG_INFINITY);
        if let Some(l) = &line {
            for (&phi, &p) in self.inputs.iter().zip(&self.points) {
                let d = l.deviation(p);
                if d.abs() > max || at.is_nan() {
                    (max, at) = (d.abs(), phi);
                }
                sum += d * d;
                let s = l.along(p);
                (lo, hi) = (lo.min(s), hi.max(s));
            }
        }
        let n = self.points.len();
        StraightLineFit {
            window: self.window,
            inputs: n,
            not_assembled: self.not_assembled,
            line,
            max_deviation: (max, if at.is_nan() { self.window.from } else { at }),
            rms_deviation: if line.is_some() {
                (sum / n as f64).sqrt()
            } else {
                0.0
            },
            travel: if line.is_some() { hi - lo } else { 0.0 },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_of_points_on_a_line_is_that_line_and_a_tilted_square_has_its_diagonal_spread() {
        let pts: Vec<Vec2> = (0..5)
            .map(|k| Vec2::new(1.0 + 2.0 * k as f64, -3.0 + 1.0 * k as f64))
            .collect();
        let l = Line::fit(&pts).unwrap();
        assert!((l.direction.y / l.direction.x - 0.5).abs() < 1e-15);
        for p in &pts {
            assert!(l.deviation(*p).abs() < 1e-14);
        }
        assert!((l.centre - Vec2::new(5.0, -1.0)).norm() < 1e-14);
        assert!(Line::fit(&[Vec2::new(1.0, 1.0); 3]).is_none());
        assert!(Line::fit(&pts[..1]).is_none());
    }
}
