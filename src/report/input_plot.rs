//! Plots against the input: what a designer reads off a sweep besides the linkage in the
//! plane. Three panels over the input (degrees, or the length unit of a length driver): each
//! moving body's rotation from its initial pose (deg), the transmission angle at each
//! transmission joint with the 30 to 150 degree window shaded, and each body's angular
//! velocity per unit input (the velocity ratio, rad/rad or rad per length unit); inputs off
//! the branch of the initial pose are left out and the branch ends marked. With a
//! straight-line window (`[analysis] straight_line`) a fourth panel gives the point's deviation
//! from its least-squares line over the window (the length unit); a synthesis problem's target
//! inputs are shaded grey.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::analysis::straight_line::StraightLineFit;
use crate::analysis::{analyze, input_unit, shown_input, AnalysisRequest};
use crate::kinematics::mechanism::Mechanism;
use crate::numeric::planar::Vec2;
use crate::report::drawn::Drawn;
use crate::report::exact::{self, PixelMap};
use crate::report::plot::TAB10;
use crate::report::FigureError;

const WIDTH: u32 = 1250;
/// The height of the plot against the input: a title and 340 px per panel.
const fn height(panels: u32) -> u32 {
    80 + 340 * panels
}
const PALETTE: [RGBColor; 8] = [
    TAB10[0], TAB10[3], TAB10[2], TAB10[1], TAB10[4], TAB10[5], TAB10[6], TAB10[9],
];

/// One panel over the input: its caption, axes (x0..x1 against lo..hi, 5 % padded above and
/// below) and a light grid with noise-free ticks.
fn panel<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    caption: &str,
    (x0, x1): (f64, f64),
    (lo, hi): (f64, f64),
    x_desc: &str,
    y_desc: &str,
) -> Result<
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    FigureError,
> {
    let e = |x: &dyn std::fmt::Display| FigureError::Plot(x.to_string());
    let pad = 0.05 * (hi - lo).max(1e-9);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(RGBColor(235, 235, 235))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&|v| tick(*v, x1 - x0))
        .y_label_formatter(&|v| tick(*v, hi - lo))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(|x| e(&x))?;
    Ok(chart)
}

/// The panel's legend of its labelled series, upper right.
pub(crate) fn legend<'a, 'b: 'a>(chart: &mut exact::Chart<'a, 'b>) -> Result<(), FigureError> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(200, 200, 200))
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|x| FigureError::Plot(x.to_string()))
}

/// A tick label without rounding noise: 6 significant digits, and 0 for a value within
/// 1e-9 of the axis's span of it (not `-0.0`).
pub(crate) fn tick(v: f64, span: f64) -> String {
    let v = if v.abs() <= 1e-9 * span.abs() { 0.0 } else { v };
    format!("{}", crate::error::significant(v, 6))
}

/// One curve: its label and its values per drawn input (None: left out).
struct Curve {
    label: String,
    y: Vec<Option<f64>>,
}

/// The plot of `mech`'s drawn inputs against the input, as SVG; `title` heads it, `units`
/// names the length unit.
pub fn input_plot(
    mech: &Mechanism,
    units: &str,
    title: &str,
    drawn: &Drawn,
    straight: Option<&StraightLineFit>,
    targets: Option<(f64, f64)>,
) -> Result<String, FigureError> {
    let e = |x: &dyn std::fmt::Display| FigureError::Plot(x.to_string());
    // The drawn inputs analysed again with the bodies' rotations and rates.
    let request = AnalysisRequest {
        phi: drawn.rows.iter().map(|r| r.phi).collect(),
        angles: true,
        ..AnalysisRequest::default()
    };
    let a = analyze(mech, &request);
    let kind = mech.input_kind();
    let xs: Vec<f64> = request.phi.iter().map(|&p| shown_input(kind, p)).collect();
    let ok = &a.sweep.assembled;
    let bodies = a.body_motion(mech);
    let name = |b: usize| mech.bodies[b].name.clone();
    let rotations: Vec<Curve> = bodies
        .iter()
        .map(|m| Curve {
            label: name(m.body),
            y: (0..xs.len())
                .map(|k| ok[k].then(|| m.angle[k].to_degrees()))
                .collect(),
        })
        .collect();
    let rates: Vec<Curve> = bodies
        .iter()
        .map(|m| Curve {
            label: name(m.body),
            y: (0..xs.len())
                .map(|k| m.omega[k].filter(|_| ok[k]))
                .collect(),
        })
        .collect();
    let transmissions: Vec<Curve> = a
        .transmission(mech)
        .into_iter()
        .map(|t| Curve {
            label: format!("at {}", mech.points[t.at.point()].name),
            y: t.angle.iter().map(|v| v.map(f64::to_degrees)).collect(),
        })
        .collect();
    // The straight-line point's deviation from its fitted line, in the window.
    let deviation: Vec<Curve> = straight
        .and_then(|f| f.line.map(|l| (f, l)))
        .map(|(f, l)| {
            let p = f.window.point;
            Curve {
                label: mech.points[p].name.clone(),
                y: drawn
                    .rows
                    .iter()
                    .map(|r| {
                        (r.assembled && f.window.holds(r.phi))
                            .then(|| l.deviation(Vec2::new(r.x[2 * p], r.x[2 * p + 1])))
                    })
                    .collect(),
            }
        })
        .into_iter()
        .collect();
    let unit = input_unit(kind, units);
    let x_desc = match (kind.is_length(), unit) {
        (false, _) => "input phi (deg)".to_string(),
        (true, "") => "input s (length unit)".to_string(),
        (true, u) => format!("input s ({u})"),
    };
    let rate_unit = match (kind.is_length(), unit) {
        (false, _) => "rad/rad".to_string(),
        (true, "") => "rad per unit length".to_string(),
        (true, u) => format!("rad/{u}"),
    };
    // Branch ends: where the assembled run starts or stops between two drawn inputs.
    let ends: Vec<f64> = (1..xs.len())
        .filter(|&k| ok[k] != ok[k - 1])
        .map(|k| if ok[k] { xs[k] } else { xs[k - 1] })
        .collect();
    let (x0, x1) = match (xs.first(), xs.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        (Some(&a), _) => (a - 1.0, a + 1.0),
        _ => (-1.0, 1.0),
    };
    // Exact polylines by group (see [`exact`]).
    let mut groups: Vec<String> = Vec::new();
    let mut svg = String::new();
    {
        let panels = 3 + u32::from(!deviation.is_empty());
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height(panels))).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        root.draw(&Text::new(title.to_string(), (20, 12), ("sans-serif", 22)))
            .map_err(|x| e(&x))?;
        let assembled = ok.iter().filter(|&&v| v).count();
        root.draw(&Text::new(
            format!(
                "against the input: {assembled} of {} drawn inputs on the branch of the initial pose{}{}",
                xs.len(),
                if ends.is_empty() { "" } else { "; red lines: branch ends" },
                if targets.is_some() { "; shaded grey: the synthesis targets' inputs" } else { "" }
            ),
            (20, 40),
            ("sans-serif", 15).into_font().color(&RGBColor(80, 80, 80)),
        ))
        .map_err(|x| e(&x))?;
        let body = root.margin(70, 10, 10, 10);
        let mut specs: Vec<(String, String, &[Curve], bool)> = vec![
            (
                "rotation of each body from its initial pose".into(),
                "rotation (deg)".into(),
                &rotations,
                false,
            ),
            (
                "transmission angle (shaded: 30 to 150 deg)".into(),
                "transmission angle (deg)".into(),
                &transmissions,
                true,
            ),
            (
                "angular velocity per unit input (velocity ratio)".into(),
                format!("angular velocity ({rate_unit})"),
                &rates,
                false,
            ),
        ];
        if let (Some(f), false) = (straight, deviation.is_empty()) {
            let length = if units.is_empty() {
                "length unit"
            } else {
                units
            };
            let shown = |v: f64| crate::analysis::as_given(shown_input(kind, v));
            specs.push((
                format!(
                    "deviation of {} from its least-squares line, {} to {}{} (largest {} {length})",
                    mech.points[f.window.point].name,
                    shown(f.window.from),
                    shown(f.window.to),
                    if unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {unit}")
                    },
                    crate::error::significant(f.max_deviation.0, 4)
                ),
                format!("deviation ({length})"),
                &deviation,
                false,
            ));
        }
        let panels = body.split_evenly((specs.len(), 1));
        for (area, (caption, y_desc, curves, window)) in panels.iter().zip(specs) {
            let caption = caption.as_str();
            let values = curves.iter().flat_map(|c| c.y.iter().flatten().copied());
            let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            if window {
                (lo, hi) = (lo.min(0.0), hi.max(180.0));
            }
            if !lo.is_finite() {
                (lo, hi) = (-1.0, 1.0);
            }
            let pad = 0.05 * (hi - lo).max(1e-9);
            let mut chart = panel(area, caption, (x0, x1), (lo, hi), &x_desc, &y_desc)?;
            if let Some((a, b)) = targets {
                let (a, b) = (a.max(x0), b.min(x1));
                if a <= b {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(a, lo - pad), (b, hi + pad)],
                            RGBColor(0, 0, 0).mix(0.07).filled(),
                        )))
                        .map_err(|x| e(&x))?;
                }
            }
            if window {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, 30.0), (x1, 150.0)],
                        RGBColor(44, 160, 44).mix(0.08).filled(),
                    )))
                    .map_err(|x| e(&x))?;
                for b in [30.0, 150.0] {
                    chart
                        .draw_series(LineSeries::new(
                            [(x0, b), (x1, b)],
                            RGBColor(44, 160, 44).stroke_width(1),
                        ))
                        .map_err(|x| e(&x))?;
                }
            }
            for &x in &ends {
                chart
                    .draw_series(LineSeries::new(
                        [(x, lo - pad), (x, hi + pad)],
                        RGBColor(176, 0, 32).stroke_width(1),
                    ))
                    .map_err(|x| e(&x))?;
            }
            for (i, c) in curves.iter().enumerate() {
                let colour = PALETTE[i % PALETTE.len()];
                // Contiguous runs of values, one line each.
                let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
                for (k, v) in c.y.iter().enumerate() {
                    match v {
                        Some(v) => pieces.last_mut().unwrap().push((xs[k], *v)),
                        None if !pieces.last().unwrap().is_empty() => pieces.push(Vec::new()),
                        None => {}
                    }
                }
                // The legend's entry (an empty series), then the curve as exact polylines.
                chart
                    .draw_series(LineSeries::new(
                        std::iter::empty::<(f64, f64)>(),
                        colour.stroke_width(2),
                    ))
                    .map_err(|x| e(&x))?
                    .label(c.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                let map = PixelMap::of(&chart);
                let group: String = pieces
                    .iter()
                    .filter(|p| !p.is_empty())
                    .map(|p| map.polyline(p, colour, 2))
                    .collect();
                exact::mark(&mut chart, &mut groups, group)?;
            }
            if !curves.is_empty() {
                legend(&mut chart)?;
            } else {
                chart
                    .draw_series(std::iter::once(Text::new(
                        "none in this mechanism",
                        (x0, 0.0),
                        ("sans-serif", 14),
                    )))
                    .map_err(|x| e(&x))?;
            }
        }
        root.present().map_err(|x| e(&x))?;
    }
    exact::put_exact(&mut svg, &groups);
    Ok(svg)
}

/// A target's name and its (input, value) points.
type Track = (String, Vec<(f64, f64)>);

/// The error at every target point of a synthesis report against its input (degrees): one
/// panel of point errors (the length unit) and, where a target has angles, one of angle
/// errors (degrees, achieved less target), each target a line with its points marked; points
/// where the design does not assemble are left out.
pub fn target_error_plot(
    report: &crate::synthesis::SynthReport,
    units: &str,
    title: &str,
) -> Result<String, FigureError> {
    let e = |x: &dyn std::fmt::Display| FigureError::Plot(x.to_string());
    // Per target, (input, value) at its assembled points where `value` gives one.
    let tracks = |value: fn(&crate::synthesis::report::PointReport) -> Option<f64>| -> Vec<Track> {
        report
            .targets
            .iter()
            .map(|t| {
                let pts = t
                    .points
                    .iter()
                    .filter(|p| p.assembled)
                    .filter_map(|p| value(p).map(|v| (p.input_deg, v)))
                    .collect();
                (t.name.clone(), pts)
            })
            .filter(|(_, p): &Track| !p.is_empty())
            .collect()
    };
    let points = tracks(|p| p.error);
    let angles = tracks(|p| p.angle_error_deg);
    let unit = if units.is_empty() {
        "length unit"
    } else {
        units
    };
    let panels: Vec<(&str, String, &Vec<Track>)> = [
        (
            "error at each target point",
            format!("point error ({unit})"),
            &points,
        ),
        (
            "angle error at each target point (achieved less target)",
            "angle error (deg)".to_string(),
            &angles,
        ),
    ]
    .into_iter()
    .filter(|(_, _, c)| !c.is_empty())
    .collect();
    let all = panels
        .iter()
        .flat_map(|(_, _, c)| c.iter().flat_map(|(_, p)| p.iter()));
    let (x0, x1) = all
        .clone()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (x0, x1) = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else {
        (x0.min(0.0) - 1.0, x1.max(0.0) + 1.0)
    };
    let height = 110 + 360 * panels.len().max(1) as u32;
    let mut groups: Vec<String> = Vec::new();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        root.draw(&Text::new(title.to_string(), (20, 12), ("sans-serif", 22)))
            .map_err(|x| e(&x))?;
        root.draw(&Text::new(
            "the synthesized design's error at every target point, against the input",
            (20, 40),
            ("sans-serif", 15).into_font().color(&RGBColor(80, 80, 80)),
        ))
        .map_err(|x| e(&x))?;
        let body = root.margin(70, 10, 10, 10);
        let areas = body.split_evenly((panels.len().max(1), 1));
        for (area, (caption, y_desc, curves)) in areas.iter().zip(&panels) {
            let vals = curves.iter().flat_map(|(_, p)| p.iter().map(|q| q.1));
            let (lo, hi) = vals.fold((0.0f64, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            let hi = if hi > lo { hi } else { lo + 1.0 };
            let mut chart = panel(area, caption, (x0, x1), (lo, hi), "input phi (deg)", y_desc)?;
            for (i, (name, pts)) in curves.iter().enumerate() {
                let colour = PALETTE[i % PALETTE.len()];
                let mut pts = pts.clone();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                chart
                    .draw_series(LineSeries::new(
                        std::iter::empty::<(f64, f64)>(),
                        colour.stroke_width(2),
                    ))
                    .map_err(|x| e(&x))?
                    .label(name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                let line = PixelMap::of(&chart).polyline(&pts, colour, 2);
                exact::mark(&mut chart, &mut groups, line)?;
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                    .map_err(|x| e(&x))?;
            }
            legend(&mut chart)?;
        }
        root.present().map_err(|x| e(&x))?;
    }
    exact::put_exact(&mut svg, &groups);
    Ok(svg)
}
