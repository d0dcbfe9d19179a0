//! SVG plots (plotters): the mechanism in its initial pose, paths and centre trajectories.

use plotters::prelude::*;

use crate::analysis::{AnalysisRequest, Summary};
use crate::kinematics::icr::Icr;
use crate::kinematics::mechanism::Mechanism;
use crate::kinematics::sweep::{Sweep, Sweeper};
use crate::numeric::planar::{point, Vec2};
use crate::report::drawn::Drawn;
use crate::report::exact::PixelMap;
use crate::report::FigureError;
use crate::synthesis::model::InputModel;
use crate::synthesis::{Evaluator, SynthReport, SynthesisProblem};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A polyline, broken where a value is missing.
    Line,
    /// Markers.
    Dots,
}

/// A named series of polylines (broken where the data is missing).
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text (empty: no entry).
    pub label: String,
    /// How it is drawn.
    pub style: Style,
    /// Its unbroken runs of points.
    pub pieces: Vec<Vec<(f64, f64)>>,
}

impl Series {
    /// A series built from optional points: `None` breaks the line.
    pub fn from_points(
        label: impl Into<String>,
        style: Style,
        pts: impl IntoIterator<Item = Option<(f64, f64)>>,
    ) -> Series {
        let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for p in pts {
            match p {
                Some(p) => pieces.last_mut().expect("non-empty").push(p),
                None => {
                    if !pieces.last().expect("non-empty").is_empty() {
                        pieces.push(Vec::new());
                    }
                }
            }
        }
        pieces.retain(|p| !p.is_empty());
        Series {
            label: label.into(),
            style,
            pieces,
        }
    }
}

/// Ten distinct colours (the tab10 palette), in their usual order.
pub(crate) const TAB10: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colours of the series of a mechanism plot (red first: the first centre stands out).
const PALETTE: [RGBColor; 8] = [
    TAB10[3], TAB10[2], TAB10[0], TAB10[1], TAB10[4], TAB10[5], TAB10[6], TAB10[9],
];

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Key {
    Line(RGBColor, u32),
    Dashed(RGBColor),
    Dot(RGBColor),
    Cross(RGBColor),
    Pivot,
    Joint,
    Region,
}

/// A mechanism figure: the mechanism at one pose over the paths of its points, centres,
/// targets and regions, in the problem's length unit, with the legend beside the data.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    /// Title (first line of the caption).
    pub title: String,
    /// Second line of the caption (the pose drawn, what is not assembled, ...).
    pub note: String,
    /// Unit of length for the axis titles (may be empty).
    pub units: String,
    /// The pose drawn.
    pub pose: Vec<f64>,
    /// Paths of the joints (grey, one legend entry).
    pub paths: Vec<Series>,
    /// Paths of tracer points (points on one body only: coupler curves), labelled.
    pub curves: Vec<Series>,
    /// Coloured series: centres (lines with markers), achieved trajectories, targets (dots).
    pub series: Vec<Series>,
    /// Lines from target points to achieved points.
    pub errors: Vec<((f64, f64), (f64, f64))>,
    /// Rectangles (pivot regions): ((x lo, y lo), (x hi, y hi)).
    pub regions: Vec<((f64, f64), (f64, f64))>,
    /// Poses of points at the ends of the assembled branch (crosses).
    pub branch_ends: Vec<(f64, f64)>,
    /// Draw a zoomed inset of the target region (the series with `Style::Dots` and the errors).
    pub inset: bool,
    /// The window to show, [x0, x1, y0, y1] in the length unit (None: around the mechanism,
    /// its paths and its targets); what lies outside is clipped and counted in the legend.
    pub view: Option<[f64; 4]>,
}

/// A line segment in data units.
type Segment = ((f64, f64), (f64, f64));

/// Where a point's label goes (its text's top-left corner, data units): of eight places
/// around the point at `offset`, the one whose text box keeps farthest from the drawn
/// `segments` (the up-right place when nothing is near), so that links do not cover it.
fn label_place(q: (f64, f64), name: &str, offset: f64, segments: &[Segment]) -> (f64, f64) {
    // The text box: about 0.75 offset per character wide, 1.3 offsets high, hanging from its
    // top-left corner.
    let (w, h) = (
        0.75 * offset * name.chars().count().max(1) as f64,
        1.3 * offset,
    );
    let candidates = [
        (offset, 1.6 * offset),
        (offset, -0.4 * offset),
        (-offset - w, 1.6 * offset),
        (-offset - w, -0.4 * offset),
        (-0.5 * w, 2.4 * offset),
        (-0.5 * w, -1.2 * offset),
        (1.4 * offset, 0.6 * offset),
        (-1.4 * offset - w, 0.6 * offset),
    ];
    let dist = |p: (f64, f64), (a, b): Segment| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let l2 = dx * dx + dy * dy;
        let t = if l2 > 0.0 {
            (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
    };
    // A box's clearance: the least distance of its centre and corners from the segments.
    let clearance = |(ox, oy): (f64, f64)| {
        let (x0, y1) = (q.0 + ox, q.1 + oy);
        let probes = [
            (x0 + 0.5 * w, y1 - 0.5 * h),
            (x0, y1),
            (x0 + w, y1),
            (x0, y1 - h),
            (x0 + w, y1 - h),
        ];
        probes
            .iter()
            .flat_map(|&p| segments.iter().map(move |&s| dist(p, s)))
            .fold(f64::INFINITY, f64::min)
    };
    // The first place is kept unless another is clearly clearer.
    let first = clearance(candidates[0]);
    if first >= 0.5 * h {
        return (q.0 + candidates[0].0, q.1 + candidates[0].1);
    }
    let best = candidates
        .iter()
        .copied()
        .max_by(|a, b| clearance(*a).total_cmp(&clearance(*b)))
        .unwrap_or(candidates[0]);
    (q.0 + best.0, q.1 + best.1)
}

/// The pieces of the polyline `pts` inside the window (x0, x1, y0, y1): each segment cut
/// to it (Liang-Barsky), consecutive inside parts joined, the polyline split where it leaves.
fn clip_polyline(
    pts: &[(f64, f64)],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    let near = |a: (f64, f64), b: (f64, f64)| a == b;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut keep = true;
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - y0),
            (dy, y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    keep = false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !keep || t0 > t1 {
            open = false;
            continue;
        }
        let pa = (a.0 + t0 * dx, a.1 + t0 * dy);
        let pb = (a.0 + t1 * dx, a.1 + t1 * dy);
        match out.last_mut() {
            Some(last) if open && last.last().is_some_and(|&l| near(l, pa)) => last.push(pb),
            _ => out.push(vec![pa, pb]),
        }
        // The piece goes on only where the segment ends inside.
        open = t1 >= 1.0;
    }
    if pts.len() == 1 && pts[0].0 >= x0 && pts[0].0 <= x1 && pts[0].1 >= y0 && pts[0].1 <= y1 {
        out.push(vec![pts[0]]);
    }
    out
}

/// The plot's pixel layout: the data area on the left, the legend (and inset) on the right.
const WIDTH: u32 = 1250;
const HEIGHT: u32 = 900;
const DATA: u32 = 900;

impl Figure {
    /// The SVG of the figure.
    pub fn svg(&self, mech: &Mechanism) -> Result<String, FigureError> {
        let e = |x: &dyn std::fmt::Display| FigureError::Plot(x.to_string());
        let x = &self.pose;
        // The view: the mechanism at its pose and the paths of its points, and the series
        // that lie near it; points farther out are clipped (and counted in the legend).
        let mut bb = Bounds::default();
        for i in 0..mech.points.len() {
            let p = point(x, i);
            bb.grow((p.x, p.y));
        }
        for s in self.paths.iter().chain(&self.curves) {
            for p in s.pieces.iter().flatten() {
                bb.grow(*p);
            }
        }
        for s in self.series.iter().filter(|s| s.style == Style::Dots) {
            for p in s.pieces.iter().flatten() {
                bb.grow(*p);
            }
        }
        for (a, b) in &self.regions {
            bb.grow(*a);
            bb.grow(*b);
        }
        if let Some([x0, x1, y0, y1]) = self.view {
            bb = Bounds {
                lo: (x0, y0),
                hi: (x1, y1),
            };
        }
        let size = bb.size();
        let mid = bb.mid();
        let clip = if self.view.is_some() { 0.5 } else { 1.5 } * size;
        let inside = |p: &(f64, f64)| (p.0 - mid.0).abs() <= clip && (p.1 - mid.1).abs() <= clip;
        let mut clipped_counts = Vec::new();
        let series: Vec<Series> = self
            .series
            .iter()
            .map(|s| {
                let out = s.pieces.iter().flatten().filter(|p| !inside(p)).count();
                clipped_counts.push(out);
                Series::from_points(
                    s.label.clone(),
                    s.style,
                    s.pieces.iter().flat_map(|pc| {
                        pc.iter()
                            .map(|p| inside(p).then_some(*p))
                            .chain(std::iter::once(None))
                    }),
                )
            })
            .collect();
        if self.view.is_none() {
            for s in &series {
                for p in s.pieces.iter().flatten() {
                    bb.grow(*p);
                }
            }
        }
        // Square data units: the spans follow the plotting area's aspect.
        // Margins and label areas of the data chart (pixels).
        let (top, bottom, side_pad, x_labels, y_labels) = (60u32, 10u32, 10u32, 50u32, 70u32);
        let (pw, ph) = (
            (DATA - 2 * side_pad - y_labels) as f64,
            (HEIGHT - top - bottom - x_labels) as f64,
        );
        let half = 0.53 * (bb.hi.0 - bb.lo.0).max(bb.hi.1 - bb.lo.1).max(1e-9);
        let c = bb.mid();
        let (hx, hy) = if pw >= ph {
            (half * pw / ph, half)
        } else {
            (half, half * ph / pw)
        };
        let (xr, yr) = ((c.0 - hx)..(c.0 + hx), (c.1 - hy)..(c.1 + hy));
        let unit = if self.units.is_empty() {
            String::new()
        } else {
            format!(" ({})", self.units)
        };
        let label_offset = 0.012 * 2.0 * half;

        // The exact polylines, by group (see `mark_exact`).
        let mut exact: Vec<String> = Vec::new();
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
            root.fill(&WHITE).map_err(|x| e(&x))?;
            root.draw(&Text::new(self.title.clone(), (20, 12), ("sans-serif", 22)))
                .map_err(|x| e(&x))?;
            if !self.note.is_empty() {
                root.draw(&Text::new(
                    self.note.clone(),
                    (20, 40),
                    ("sans-serif", 15).into_font().color(&RGBColor(80, 80, 80)),
                ))
                .map_err(|x| e(&x))?;
            }
            let (data, side) = root.split_horizontally(DATA);
            let data = data.margin(top, bottom, side_pad, side_pad);
            let mut chart = ChartBuilder::on(&data)
                .x_label_area_size(x_labels)
                .y_label_area_size(y_labels)
                .build_cartesian_2d(xr.clone(), yr.clone())
                .map_err(|x| e(&x))?;
            chart
                .configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(RGBColor(235, 235, 235))
                .x_desc(format!("x{unit}"))
                .y_desc(format!("y{unit}"))
                .label_style(("sans-serif", 13))
                .axis_desc_style(("sans-serif", 15))
                .draw()
                .map_err(|x| e(&x))?;
            let mut keys: Vec<(String, Key)> = Vec::new();
            // Everything is clipped to the window: lines cut at its edge, markers and labels
            // outside left out (plotters would pin them to the edge).
            let window = (xr.start, xr.end, yr.start, yr.end);
            let inside = |p: &(f64, f64)| {
                p.0 >= window.0 && p.0 <= window.1 && p.1 >= window.2 && p.1 <= window.3
            };
            let clip = |pts: &[(f64, f64)]| clip_polyline(pts, window);
            // Curves are written as exact polylines (two decimals of a pixel; plotters rounds
            // to whole pixels, which makes a 0.2 mm straight line stair-step): each group is
            // marked where it belongs in the drawing order and put in place afterwards.
            let map = PixelMap::of(&chart);
            let polyline = |pts: &[(f64, f64)], c: RGBColor, w: u32| map.polyline(pts, c, w);
            // The mark of group `exact.len()`, drawn now, replaced by its polylines later.
            macro_rules! mark_exact {
                ($group:expr) => {{
                    crate::report::exact::mark(&mut chart, &mut exact, $group)?;
                }};
            }
            // Regions.
            for (a, b) in &self.regions {
                let c =
                    |p: &(f64, f64)| (p.0.clamp(window.0, window.1), p.1.clamp(window.2, window.3));
                let (a, b) = (c(a), c(b));
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [a, b],
                        RGBColor(44, 160, 44).mix(0.08).filled(),
                    )))
                    .map_err(|x| e(&x))?;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [a, b],
                        RGBColor(44, 160, 44).stroke_width(1),
                    )))
                    .map_err(|x| e(&x))?;
            }
            if !self.regions.is_empty() {
                keys.push(("pivot region".into(), Key::Region));
            }
            // Paths: joints grey, tracer points' coupler curves in colour.
            let grey = RGBColor(175, 175, 175);
            mark_exact!(self
                .paths
                .iter()
                .flat_map(|s| s.pieces.iter().flat_map(|p| clip(p)))
                .map(|piece| polyline(&piece, grey, 1))
                .collect());
            if self.paths.iter().any(|s| !s.pieces.is_empty()) {
                keys.push(("paths of the joints".into(), Key::Line(grey, 1)));
            }
            let curve_colour = RGBColor(31, 119, 180);
            for s in &self.curves {
                mark_exact!(s
                    .pieces
                    .iter()
                    .flat_map(|p| clip(p))
                    .map(|piece| polyline(&piece, curve_colour, 2))
                    .collect());
                if !s.pieces.is_empty() {
                    keys.push((s.label.clone(), Key::Line(curve_colour, 2)));
                }
            }
            // Error lines.
            for (a, b) in &self.errors {
                for piece in clip(&[*a, *b]) {
                    chart
                        .draw_series(LineSeries::new(piece, RGBColor(60, 60, 60).stroke_width(1)))
                        .map_err(|x| e(&x))?;
                }
            }
            // Guides under the bodies: the line through the guide points, over them and the
            // sliding point, drawn as a slot.
            let slot = RGBColor(150, 150, 150);
            for sl in &mech.slides {
                let pt = |i: usize| Vec2::new(x[2 * i], x[2 * i + 1]);
                let (a, b, p) = (pt(sl.on.0), pt(sl.on.1), pt(sl.point));
                let dir = b - a;
                let t = (p - a).dot(&dir) / dir.norm_squared();
                let pad = 2.0 * label_offset / dir.norm();
                let (t0, t1) = (t.min(0.0) - pad, t.max(1.0) + pad);
                let ends = [a + dir * t0, a + dir * t1].map(|v| (v.x, v.y));
                for piece in clip(&ends) {
                    chart
                        .draw_series(LineSeries::new(piece.clone(), slot.stroke_width(7)))
                        .map_err(|x| e(&x))?;
                    chart
                        .draw_series(LineSeries::new(piece, WHITE.stroke_width(3)))
                        .map_err(|x| e(&x))?;
                }
            }
            if !mech.slides.is_empty() {
                keys.push(("guide (a pin slides in it)".into(), Key::Line(slot, 7)));
            }
            // A linear actuator: its rod into a cylinder at the first point, 60 % of the
            // length drawn.
            if let crate::kinematics::Driver::Distance { from, to } = mech.driver {
                let (a, b) = (
                    Vec2::new(x[2 * from], x[2 * from + 1]),
                    Vec2::new(x[2 * to], x[2 * to + 1]),
                );
                let cylinder = RGBColor(122, 92, 46);
                for piece in clip(&[(a.x, a.y), (b.x, b.y)]) {
                    chart
                        .draw_series(LineSeries::new(piece, RGBColor(85, 85, 85).stroke_width(3)))
                        .map_err(|x| e(&x))?;
                }
                let c = a + (b - a) * 0.6;
                for piece in clip(&[(a.x, a.y), (c.x, c.y)]) {
                    chart
                        .draw_series(LineSeries::new(piece, cylinder.stroke_width(9)))
                        .map_err(|x| e(&x))?;
                }
                keys.push((
                    "linear actuator (cylinder and rod)".into(),
                    Key::Line(cylinder, 9),
                ));
            }
            // The mechanism: moving bodies as bars or outlines, the ground as pivot symbols.
            for (b, body) in mech.bodies.iter().enumerate() {
                if b == mech.ground {
                    continue;
                }
                let mut pts: Vec<(f64, f64)> = body
                    .points
                    .iter()
                    .map(|&p| (x[2 * p], x[2 * p + 1]))
                    .collect();
                if pts.len() > 2 {
                    pts.push(pts[0]);
                }
                // A plate is filled where the window holds it whole.
                if pts.len() > 3 && pts.iter().all(inside) {
                    chart
                        .draw_series(std::iter::once(Polygon::new(
                            pts.clone(),
                            RGBColor(122, 166, 214).mix(0.2).filled(),
                        )))
                        .map_err(|x| e(&x))?;
                }
                for piece in clip(&pts) {
                    chart
                        .draw_series(LineSeries::new(piece, BLACK.stroke_width(3)))
                        .map_err(|x| e(&x))?;
                }
            }
            // Coloured series on top of the mechanism, so a centre at a pivot stays visible.
            for (colour_index, (s, out)) in series.iter().zip(&clipped_counts).enumerate() {
                let colour = PALETTE[colour_index % PALETTE.len()];
                let mut label = s.label.clone();
                if *out > 0 {
                    label.push_str(&format!(" ({out} beyond the view)"));
                }
                for piece in s.pieces.iter().flat_map(|p| clip(p)) {
                    let piece = &piece;
                    match s.style {
                        Style::Line => {
                            mark_exact!(polyline(piece, colour, 2));
                            // Small markers: a trajectory that stays at one point shows.
                            chart
                                .draw_series(
                                    piece
                                        .iter()
                                        .step_by((piece.len() / 40).max(1))
                                        .map(|p| Circle::new(*p, 2, colour.filled())),
                                )
                                .map_err(|x| e(&x))?;
                        }
                        Style::Dots => {
                            chart
                                .draw_series(
                                    piece.iter().map(|p| Circle::new(*p, 4, colour.filled())),
                                )
                                .map_err(|x| e(&x))?;
                        }
                    }
                }
                if !label.is_empty() && !s.pieces.is_empty() {
                    keys.push((
                        label,
                        match s.style {
                            Style::Line => Key::Line(colour, 2),
                            Style::Dots => Key::Dot(colour),
                        },
                    ));
                } else if !label.is_empty() {
                    keys.push((format!("{label}: nothing in the view"), Key::Dashed(colour)));
                }
            }
            if !self.errors.is_empty() {
                keys.push((
                    "error: target to achieved point".into(),
                    Key::Line(RGBColor(60, 60, 60), 1),
                ));
            }
            for p in self.branch_ends.iter().filter(|p| inside(p)) {
                chart
                    .draw_series(std::iter::once(Cross::new(
                        *p,
                        6,
                        RGBColor(176, 0, 32).stroke_width(2),
                    )))
                    .map_err(|x| e(&x))?;
            }
            if !self.branch_ends.is_empty() {
                keys.push((
                    "end of the assembled branch (limit position)".into(),
                    Key::Cross(RGBColor(176, 0, 32)),
                ));
            }
            // A fixed point no moving body turns about (a guide's end, say) is a point of the
            // ground, not a pivot.
            let pivot = |i: usize| {
                mech.bodies
                    .iter()
                    .enumerate()
                    .any(|(b, body)| b != mech.ground && body.points.contains(&i))
                    || mech.slides.iter().any(|s| s.point == i)
                    || matches!(mech.driver, crate::kinematics::Driver::Distance { from, to } if from == i || to == i)
            };
            // The drawn lines the labels keep clear of: the bodies' outlines, the guides and
            // an actuator at this pose.
            let at_pose = |i: usize| (x[2 * i], x[2 * i + 1]);
            let mut segments: Vec<Segment> = Vec::new();
            for (b, body) in mech.bodies.iter().enumerate() {
                if b == mech.ground {
                    continue;
                }
                let n = body.points.len();
                for k in 0..n {
                    if n == 2 && k == 1 {
                        break;
                    }
                    segments.push((at_pose(body.points[k]), at_pose(body.points[(k + 1) % n])));
                }
            }
            for sl in &mech.slides {
                segments.push((at_pose(sl.on.0), at_pose(sl.on.1)));
            }
            if let crate::kinematics::Driver::Distance { from, to } = mech.driver {
                segments.push((at_pose(from), at_pose(to)));
            }
            let mut ground_points = false;
            for (i, p) in mech.points.iter().enumerate() {
                let q = (x[2 * i], x[2 * i + 1]);
                if !inside(&q) {
                    continue;
                }
                if p.fixed && !pivot(i) {
                    ground_points = true;
                    chart
                        .draw_series(std::iter::once(Circle::new(q, 3, BLACK.filled())))
                        .map_err(|x| e(&x))?;
                } else if p.fixed {
                    chart
                        .draw_series(std::iter::once(TriangleMarker::new(q, 9, BLACK.filled())))
                        .map_err(|x| e(&x))?;
                    // Hatching under the pivot: the ground.
                    let d = label_offset * 0.9;
                    chart
                        .draw_series(LineSeries::new(
                            [(q.0 - d, q.1 - 0.9 * d), (q.0 + d, q.1 - 0.9 * d)],
                            BLACK.stroke_width(2),
                        ))
                        .map_err(|x| e(&x))?;
                } else {
                    chart
                        .draw_series(std::iter::once(Circle::new(q, 4, WHITE.filled())))
                        .map_err(|x| e(&x))?;
                    chart
                        .draw_series(std::iter::once(Circle::new(q, 4, BLACK.stroke_width(2))))
                        .map_err(|x| e(&x))?;
                }
                let at = label_place(q, &p.name, label_offset, &segments);
                chart
                    .draw_series(std::iter::once(Text::new(
                        p.name.clone(),
                        at,
                        ("sans-serif", 15),
                    )))
                    .map_err(|x| e(&x))?;
            }
            if ground_points {
                keys.insert(0, ("point of the ground".into(), Key::Dot(BLACK)));
            }
            keys.insert(0, ("moving joint".into(), Key::Joint));
            keys.insert(0, ("fixed pivot (ground)".into(), Key::Pivot));
            keys.insert(0, ("body".into(), Key::Line(BLACK, 3)));
            // The legend beside the data.
            draw_keys(&side, &keys)?;
            // The inset: the targets close up.
            if self.inset {
                let mut tb = Bounds::default();
                for s in series.iter().filter(|s| s.style == Style::Dots) {
                    for p in s.pieces.iter().flatten() {
                        tb.grow(*p);
                    }
                }
                for (a, b) in &self.errors {
                    tb.grow(*a);
                    tb.grow(*b);
                }
                // Drawn where it magnifies at least 1.5 times (its plotting area is about 265
                // pixels high; the caption states the scale it has).
                let h = 0.6 * tb.size().max(1e-9);
                if tb.size() > 0.0 && (265.0 / (2.0 * h)) / (ph / (2.0 * hy)) >= 1.5 {
                    let m = tb.mid();
                    let inset = side.margin(HEIGHT - 330, 20, 10, 20);
                    inset.fill(&WHITE).map_err(|x| e(&x))?;
                    let mut ic = ChartBuilder::on(&inset)
                        .margin_top(24)
                        .x_label_area_size(25)
                        .y_label_area_size(45)
                        .build_cartesian_2d((m.0 - h)..(m.0 + h), (m.1 - h)..(m.1 + h))
                        .map_err(|x| e(&x))?;
                    // Its scale against the main plot's: pixels per unit of length in each.
                    let (_, ipy) = ic.plotting_area().get_pixel_range();
                    let magnified =
                        (f64::from(ipy.end - ipy.start) / (2.0 * h)) / (ph / (2.0 * hy));
                    inset
                        .draw(&Text::new(
                            format!(
                                "targets, close up: {} times the main plot's scale",
                                crate::error::significant(magnified, 2)
                            ),
                            (45, 2),
                            ("sans-serif", 14),
                        ))
                        .map_err(|x| e(&x))?;
                    ic.configure_mesh()
                        .light_line_style(WHITE.mix(0.0))
                        .bold_line_style(RGBColor(235, 235, 235))
                        .label_style(("sans-serif", 11))
                        .draw()
                        .map_err(|x| e(&x))?;
                    for (a, b) in &self.errors {
                        ic.draw_series(LineSeries::new(
                            [*a, *b],
                            RGBColor(60, 60, 60).stroke_width(1),
                        ))
                        .map_err(|x| e(&x))?;
                    }
                    for (k, s) in series.iter().enumerate() {
                        let colour = PALETTE[k % PALETTE.len()];
                        for piece in &s.pieces {
                            match s.style {
                                Style::Line => {
                                    ic.draw_series(LineSeries::new(
                                        piece.iter().copied(),
                                        colour.stroke_width(2),
                                    ))
                                    .map_err(|x| e(&x))?;
                                }
                                Style::Dots => {
                                    ic.draw_series(
                                        piece.iter().map(|p| Circle::new(*p, 3, colour.filled())),
                                    )
                                    .map_err(|x| e(&x))?;
                                }
                            }
                        }
                    }
                }
            }
            root.present().map_err(|x| e(&x))?;
        }
        crate::report::exact::put_exact(&mut svg, &exact);
        Ok(svg)
    }
}

/// The legend: one line per entry, a sample and the text, top to bottom.
fn draw_keys<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    keys: &[(String, Key)],
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    let e = |x: &dyn std::fmt::Display| FigureError::Plot(x.to_string());
    let (x0, mut y) = (10i32, 80i32);
    for (text, key) in keys {
        let (sx, sy) = (x0, y + 8);
        match *key {
            Key::Line(c, w) => area.draw(&PathElement::new(
                vec![(sx, sy), (sx + 28, sy)],
                c.stroke_width(w),
            )),
            Key::Dashed(c) => area.draw(&PathElement::new(
                vec![(sx, sy), (sx + 10, sy)],
                c.stroke_width(2),
            )),
            Key::Dot(c) => area.draw(&Circle::new((sx + 14, sy), 4, c.filled())),
            Key::Cross(c) => area.draw(&Cross::new((sx + 14, sy), 6, c.stroke_width(2))),
            Key::Pivot => area.draw(&TriangleMarker::new((sx + 14, sy), 9, BLACK.filled())),
            Key::Joint => area.draw(&Circle::new((sx + 14, sy), 4, BLACK.stroke_width(2))),
            Key::Region => area.draw(&Rectangle::new(
                [(sx + 2, sy - 6), (sx + 26, sy + 6)],
                RGBColor(44, 160, 44).stroke_width(1),
            )),
        }
        .map_err(|x| e(&x))?;
        // Long entries wrap at about 42 characters.
        let mut line = String::new();
        let mut lines = Vec::new();
        for word in text.split(' ') {
            if !line.is_empty() && line.len() + word.len() > 42 {
                lines.push(std::mem::take(&mut line));
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        lines.push(line);
        for (i, l) in lines.iter().enumerate() {
            area.draw(&Text::new(
                l.clone(),
                (sx + 36, y + 1 + 17 * i as i32),
                ("sans-serif", 14),
            ))
            .map_err(|x| e(&x))?;
        }
        y += 17 * lines.len() as i32 + 6;
    }
    Ok(())
}

/// A bounding box.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    lo: (f64, f64),
    hi: (f64, f64),
}

impl Default for Bounds {
    fn default() -> Self {
        Bounds {
            lo: (f64::INFINITY, f64::INFINITY),
            hi: (f64::NEG_INFINITY, f64::NEG_INFINITY),
        }
    }
}

impl Bounds {
    fn grow(&mut self, p: (f64, f64)) {
        if p.0.is_finite() && p.1.is_finite() {
            self.lo = (self.lo.0.min(p.0), self.lo.1.min(p.1));
            self.hi = (self.hi.0.max(p.0), self.hi.1.max(p.1));
        }
    }
    fn size(&self) -> f64 {
        if self.lo.0.is_finite() {
            (self.hi.0 - self.lo.0).max(self.hi.1 - self.lo.1)
        } else {
            0.0
        }
    }
    fn mid(&self) -> (f64, f64) {
        if self.lo.0.is_finite() {
            ((self.lo.0 + self.hi.0) / 2.0, (self.lo.1 + self.hi.1) / 2.0)
        } else {
            (0.0, 0.0)
        }
    }
}

/// Paths of the moving points over poses (whether assembled, the pose; assembled only drawn),
/// split into joints' paths and tracer points' coupler curves.
fn point_paths(mech: &Mechanism, poses: &[(bool, &[f64])]) -> (Vec<Series>, Vec<Series>) {
    let joints: Vec<usize> = mech.joints().iter().map(|j| j.point).collect();
    let (mut paths, mut curves) = (Vec::new(), Vec::new());
    for &p in &mech.moving {
        let pts = poses
            .iter()
            .map(|&(assembled, x)| assembled.then(|| (x[2 * p], x[2 * p + 1])));
        if joints.contains(&p) {
            paths.push(Series::from_points(String::new(), Style::Line, pts));
        } else {
            curves.push(Series::from_points(
                format!("coupler curve of {}", mech.points[p].name),
                Style::Line,
                pts,
            ));
        }
    }
    (paths, curves)
}

/// The analysis plot from its drawn inputs and summary: the initial pose, the joints' paths
/// (grey), coupler curves (blue), the centres' trajectories and the ends of the assembled
/// branch.
pub fn analysis_plot(
    mech: &Mechanism,
    units: &str,
    request: &AnalysisRequest,
    drawn: &Drawn,
    summary: &Summary,
    view: Option<[f64; 4]>,
    targets: &[(String, Vec<(f64, f64)>)],
) -> Result<String, FigureError> {
    let rows = &drawn.rows;
    let poses: Vec<(bool, &[f64])> = rows.iter().map(|r| (r.assembled, &r.x[..])).collect();
    let (paths, curves) = point_paths(mech, &poses);
    let series: Vec<Series> = request
        .centres
        .iter()
        .enumerate()
        .map(|(r, &(i, j))| {
            let frame = match request.frame(r) {
                Some(f) => format!(" in the frame of {}", mech.bodies[f].name),
                None => String::new(),
            };
            Series::from_points(
                format!(
                    "centre of {} relative to {}{frame}",
                    mech.bodies[i].name, mech.bodies[j].name
                ),
                Style::Line,
                rows.iter().map(|row| match row.centres[r] {
                    Icr::Finite(p) => Some((p.x, p.y)),
                    _ => None,
                }),
            )
        })
        .collect();
    // Ends of the branch: the last assembled pose next to an input that does not assemble
    // (both are drawn, next to each other).
    let mut branch_ends = Vec::new();
    for w in rows.windows(2) {
        if w[0].assembled != w[1].assembled {
            let x = if w[0].assembled { &w[0].x } else { &w[1].x };
            for &p in &mech.moving {
                branch_ends.push((x[2 * p], x[2 * p + 1]));
            }
        }
    }
    let ranges: Vec<String> = summary
        .assembled_ranges
        .iter()
        .map(
            |r| match crate::analysis::input_unit(mech.input_kind(), units) {
                "" => format!("{} to {}", r.from, r.to),
                u => format!("{} to {} {u}", r.from, r.to),
            },
        )
        .collect();
    let note = format!(
        "initial pose (input 0); assembled at {} of {} inputs{}",
        summary.assembled,
        summary.inputs,
        if ranges.is_empty() {
            String::new()
        } else {
            format!(" ({})", ranges.join(", "))
        }
    );
    Figure {
        title: if request.title.is_empty() {
            "centrode analysis".to_string()
        } else {
            request.title.clone()
        },
        note,
        units: units.to_string(),
        pose: mech.initial_coordinates(),
        paths,
        curves,
        series: series
            .into_iter()
            .chain(targets.iter().map(|(name, pts)| {
                Series::from_points(
                    format!("synthesis target: {name}"),
                    Style::Dots,
                    pts.iter().map(|&p| Some(p)),
                )
            }))
            .collect(),
        branch_ends,
        view,
        ..Figure::default()
    }
    .svg(mech)
}

/// The synthesis plot: the optimized mechanism drawn at the input of its first target point,
/// the targets, the achieved trajectories and points with the error lines, the pivot region,
/// an inset on the targets, the RMS error in the title.
pub fn synthesis_plot(
    sp: &SynthesisProblem,
    z: &[f64],
    report: &SynthReport,
    view: Option<[f64; 4]>,
) -> Result<String, FigureError> {
    let mut ev = Evaluator::new(sp);
    let mut series = Vec::new();
    let mut errors = Vec::new();
    // Angle targets (function generation) have no point to draw.
    for (t, tr) in sp
        .targets
        .iter()
        .zip(&report.targets)
        .filter(|(t, _)| t.follows.has_position())
    {
        series.push(Series::from_points(
            format!("target: {}", t.name),
            Style::Dots,
            t.points.iter().map(|p| Some((p.x, p.y))),
        ));
        for p in &tr.points {
            if let (Some(a), Some(b)) = (p.target, p.achieved) {
                errors.push(((a[0], a[1]), (b[0], b[1])));
            }
        }
        // Motion generation: each target's orientation and the achieved one, as short lines
        // from the points along the segment's direction (as long as the angle's weighing
        // length, at least 4 % of the design's size).
        if let crate::synthesis::model::Follows::Pose { length, .. } = t.follows {
            let l = length.max(0.04 * sp.length);
            let tick = |at: Option<[f64; 2]>, deg: Option<f64>| match (at, deg) {
                (Some(p), Some(d)) => {
                    let (sn, cs) = d.to_radians().sin_cos();
                    vec![
                        Some((p[0], p[1])),
                        Some((p[0] + l * cs, p[1] + l * sn)),
                        None,
                    ]
                }
                _ => Vec::new(),
            };
            // The achieved under the target, so that both show where they differ.
            let of = |p: &crate::synthesis::report::PointReport, achieved: bool| {
                if achieved {
                    tick(p.achieved, p.achieved_angle_deg)
                } else {
                    tick(p.target, p.target_angle_deg)
                }
            };
            for (what, achieved) in [("achieved", true), ("target", false)] {
                series.push(Series::from_points(
                    format!("{what} orientation: {}", t.name),
                    Style::Line,
                    tr.points.iter().flat_map(|p| of(p, achieved)),
                ));
            }
        }
        let (lo, hi) = tr
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.input_deg), b.max(p.input_deg))
            });
        let (lo, hi) = if let InputModel::Nearest { grid } = &t.inputs {
            grid.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), g| {
                    (a.min(g.to_degrees()), b.max(g.to_degrees()))
                })
        } else {
            (lo, hi)
        };
        if lo.is_finite() && hi > lo {
            let n = 400;
            let phis: Vec<f64> = (0..=n)
                .map(|k| (lo + (hi - lo) * k as f64 / n as f64).to_radians())
                .collect();
            let idx = sp.targets.iter().position(|x| x == t).unwrap_or(0);
            let traj = ev.trajectory(z, idx, &phis);
            series.push(Series::from_points(
                format!("achieved: {}", t.name),
                Style::Line,
                traj.into_iter().map(|p| p.map(|p| (p.x, p.y))),
            ));
        }
    }
    let mut x0 = vec![0.0; sp.mech.n_x()];
    sp.initial_coordinates(z, &mut x0);
    // The pose drawn: at the first assembled target point, so the mechanism sits on its task.
    let at = report
        .targets
        .iter()
        .flat_map(|t| t.points.iter())
        .find(|p| p.assembled)
        .map(|p| p.input_deg);
    let mut sweeper = Sweeper::new(&sp.mech);
    sweeper.set_design(&x0);
    let inputs: Vec<f64> = report
        .targets
        .iter()
        .flat_map(|t| t.points.iter().map(|p| p.input_deg))
        .collect();
    let (lo, hi) = inputs
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), &d| (a.min(d), b.max(d)));
    let n = 360;
    let mut phis: Vec<f64> = (0..=n)
        .map(|k| (lo + (hi - lo) * k as f64 / n as f64).to_radians())
        .collect();
    if let Some(a) = at {
        phis.push(a.to_radians());
    }
    let mut sweep = Sweep::default();
    sweeper.run(&phis, &mut sweep);
    let poses: Vec<(bool, &[f64])> = (0..=n)
        .map(|k| (sweep.assembled[k], sweep.pose(k)))
        .collect();
    let (paths, curves) = point_paths(&sp.mech, &poses);
    let pose = match at {
        Some(_) if sweep.assembled[n + 1] => sweep.pose(n + 1).to_vec(),
        _ => x0.clone(),
    };
    let units = if sp.units.is_empty() {
        String::new()
    } else {
        format!(" {}", sp.units)
    };
    let title = format!(
        "{}: {}",
        if sp.title.is_empty() {
            "synthesis"
        } else {
            &sp.title
        },
        match (report.rms_error, report.rms_angle_error_deg) {
            (Some(r), _) => format!("RMS error {r:.4}{units}"),
            (None, Some(a)) => format!("RMS angle error {a:.4} deg"),
            _ => format!("objective {:.4e}", report.objective),
        }
    );
    let note = match at {
        Some(a) if sweep.assembled[n + 1] => format!(
            "drawn at phi = {} deg (the first target point); objective {:.4e}",
            // To 0.01 degree: an optimized input's further digits say nothing in a title.
            crate::analysis::as_given((a * 100.0).round() / 100.0),
            report.objective
        ),
        _ => format!(
            "drawn at its initial pose; objective {:.4e}",
            report.objective
        ),
    };
    let regions = sp
        .constraints
        .pivot_region
        .map(|(x, y)| vec![((x[0], y[0]), (x[1], y[1]))])
        .unwrap_or_default();
    Figure {
        title,
        note,
        units: sp.units.clone(),
        pose,
        paths,
        curves,
        series,
        errors,
        regions,
        inset: true,
        view,
        ..Figure::default()
    }
    .svg(&sp.mech)
}
