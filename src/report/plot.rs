//! SVG plots (plotters): the mechanism in its initial pose, paths and centre trajectories.

use plotters::prelude::*;

use crate::analysis::{Analysis, AnalysisRequest};
use crate::kinematics::icr::Icr;
use crate::kinematics::mechanism::Mechanism;
use crate::numeric::planar::point;
use crate::synthesis::problem::InputModel;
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

/// Draws the legend (upper right, on a light box) and writes the picture.
pub(crate) fn legend_and_present<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    root: &DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged,
    Y: Ranged,
{
    let e = |x: &dyn std::fmt::Display| format!("plotting: {x}");
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))
}

/// Draws the mechanism at pose `x` (bodies in grey, fixed points as triangles) together with
/// `series` (points farther than `clip` times the mechanism's size are left out) and returns
/// the SVG text.
pub fn mechanism_plot(
    title: &str,
    mech: &Mechanism,
    x: &[f64],
    series: &[Series],
    faint: &[Series],
) -> Result<String, String> {
    // View: the mechanism and the series, clipped to a box around the mechanism.
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let grow = |p: (f64, f64), lo: &mut (f64, f64), hi: &mut (f64, f64)| {
        lo.0 = lo.0.min(p.0);
        lo.1 = lo.1.min(p.1);
        hi.0 = hi.0.max(p.0);
        hi.1 = hi.1.max(p.1);
    };
    for i in 0..mech.points.len() {
        let p = point(x, i);
        grow((p.x, p.y), &mut lo, &mut hi);
    }
    let size = (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-9);
    let centre = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    let clip = 2.5 * size;
    let inside = |p: &(f64, f64)| (p.0 - centre.0).abs() <= clip && (p.1 - centre.1).abs() <= clip;
    let clipped: Vec<Series> = series
        .iter()
        .chain(faint.iter())
        .map(|s| {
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
    for s in &clipped {
        for p in s.pieces.iter().flatten() {
            grow(*p, &mut lo, &mut hi);
        }
    }
    let half = 0.55 * (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-9);
    let c = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    let (xr, yr) = ((c.0 - half)..(c.0 + half), (c.1 - half)..(c.1 + half));

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 900)).into_drawing_area();
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(xr, yr)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|x| e(&x))?;
        let n_main = series.len();
        for (k, s) in clipped.iter().enumerate() {
            let is_faint = k >= n_main;
            let color = if is_faint {
                RGBColor(170, 170, 170)
            } else {
                PALETTE[k % PALETTE.len()]
            };
            let mut first = true;
            for piece in &s.pieces {
                let labelled = first && !s.label.is_empty();
                first = false;
                match s.style {
                    Style::Line => {
                        let a = chart
                            .draw_series(LineSeries::new(
                                piece.iter().copied(),
                                color.stroke_width(2),
                            ))
                            .map_err(|x| e(&x))?;
                        if labelled {
                            a.label(s.label.clone()).legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                            });
                        }
                    }
                    Style::Dots => {
                        let a = chart
                            .draw_series(piece.iter().map(|p| Circle::new(*p, 3, color.filled())))
                            .map_err(|x| e(&x))?;
                        if labelled {
                            a.label(s.label.clone())
                                .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
                        }
                    }
                }
            }
        }
        // The mechanism.
        for body in &mech.bodies {
            let mut pts: Vec<(f64, f64)> = body
                .points
                .iter()
                .map(|&p| (x[2 * p], x[2 * p + 1]))
                .collect();
            if pts.len() > 2 {
                pts.push(pts[0]);
            }
            chart
                .draw_series(LineSeries::new(pts, BLACK.stroke_width(3)))
                .map_err(|x| e(&x))?;
        }
        for (i, p) in mech.points.iter().enumerate() {
            let q = (x[2 * i], x[2 * i + 1]);
            if p.fixed {
                chart
                    .draw_series(std::iter::once(TriangleMarker::new(q, 9, BLACK.filled())))
                    .map_err(|x| e(&x))?;
            } else {
                chart
                    .draw_series(std::iter::once(Circle::new(q, 4, WHITE.filled())))
                    .map_err(|x| e(&x))?;
                chart
                    .draw_series(std::iter::once(Circle::new(q, 4, BLACK.stroke_width(2))))
                    .map_err(|x| e(&x))?;
            }
            chart
                .draw_series(std::iter::once(Text::new(
                    p.name.clone(),
                    (q.0, q.1),
                    ("sans-serif", 15),
                )))
                .map_err(|x| e(&x))?;
        }
        legend_and_present(&mut chart, &root)?;
    }
    Ok(svg)
}

/// The analysis plot: initial pose, joint paths (grey) and centre trajectories (colours).
pub fn analysis_plot(
    mech: &Mechanism,
    request: &AnalysisRequest,
    analysis: &Analysis,
) -> Result<String, String> {
    let s = &analysis.sweep;
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by(|&a, &b| s.phi[a].total_cmp(&s.phi[b]));
    let paths: Vec<Series> = mech
        .moving
        .iter()
        .map(|&p| {
            Series::from_points(
                String::new(),
                Style::Line,
                order
                    .iter()
                    .map(|&k| s.assembled[k].then(|| (s.pose(k)[2 * p], s.pose(k)[2 * p + 1]))),
            )
        })
        .collect();
    let centres: Vec<Series> = analysis
        .pairs
        .iter()
        .enumerate()
        .map(|(r, &(i, j))| {
            Series::from_points(
                format!(
                    "centre of {} relative to {}",
                    mech.bodies[i].name, mech.bodies[j].name
                ),
                Style::Line,
                order.iter().map(|&k| match analysis.centres[k][r] {
                    Icr::Finite(p) => Some((p.x, p.y)),
                    _ => None,
                }),
            )
        })
        .collect();
    let title = if request.title.is_empty() {
        "centrode analysis".to_string()
    } else {
        request.title.clone()
    };
    mechanism_plot(&title, mech, &mech.initial_coordinates(), &centres, &paths)
}

/// The synthesis plot: targets, achieved points and trajectories, the mechanism.
pub fn synthesis_plot(
    sp: &SynthesisProblem,
    z: &[f64],
    report: &SynthReport,
) -> Result<String, String> {
    let mut ev = Evaluator::new(sp);
    let mut series = Vec::new();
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
    let title = format!(
        "{}: objective {:.4e}",
        if sp.title.is_empty() {
            "synthesis"
        } else {
            &sp.title
        },
        report.objective
    );
    mechanism_plot(&title, &sp.mech, &x0, &series, &[]).map_err(|e| format!("plotting: {e}"))
}
