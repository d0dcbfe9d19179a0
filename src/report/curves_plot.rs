//! The plot of Burmester's curves of four poses: the sampled centre points (ground pivots)
//! and circle points (moving pivots at the first pose) of every dyad through the poses, with
//! the poses themselves (their points, numbered, and the direction of the body's frame), on
//! equal axes in the problem's length unit.

use plotters::prelude::*;

use crate::numeric::planar::Vec2;
use crate::report::input_plot::{legend, tick};
use crate::report::plot::TAB10;
use crate::report::FigureError;
use crate::synthesis::burmester::Pose;
use crate::synthesis::four_poses::FourPoseCurves;

const SIZE: u32 = 900;

/// The curves of `poses` as SVG, titled `title`, lengths in `units`.
pub fn curves_plot(
    title: &str,
    units: &str,
    poses: &[Pose; 4],
    curves: &FourPoseCurves,
) -> Result<String, FigureError> {
    let e = |x: &dyn std::fmt::Display| FigureError::Plot(x.to_string());
    let (c, half) = curves.window;
    let (x0, x1, y0, y1) = (c.x - half, c.x + half, c.y - half, c.y + half);
    let unit = if units.is_empty() {
        String::new()
    } else {
        format!(" ({units})")
    };
    let spread = poses
        .iter()
        .map(|p| (p.point - c).norm())
        .fold(0.0, f64::max)
        .max(half / 20.0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (SIZE, SIZE + 60)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        root.draw(&Text::new(title.to_string(), (20, 12), ("sans-serif", 22)))
            .map_err(|x| e(&x))?;
        root.draw(&Text::new(
            format!(
                "every dyad through the four poses: {} sampled, on lines {}{} apart each way",
                curves.points.len(),
                tick(2.0 * half / (curves.lines.max(2) - 1) as f64, half),
                if units.is_empty() {
                    String::new()
                } else {
                    format!(" {units}")
                }
            ),
            (20, 40),
            ("sans-serif", 15).into_font().color(&RGBColor(80, 80, 80)),
        ))
        .map_err(|x| e(&x))?;
        let body = root.margin(60, 0, 0, 0);
        let mut chart = ChartBuilder::on(&body)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(RGBColor(235, 235, 235))
            .x_desc(format!("x{unit}"))
            .y_desc(format!("y{unit}"))
            .x_label_formatter(&|v| tick(*v, half))
            .y_label_formatter(&|v| tick(*v, half))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .draw()
            .map_err(|x| e(&x))?;
        let (centre, circle) = (TAB10[0], TAB10[3]);
        chart
            .draw_series(
                curves
                    .points
                    .iter()
                    .map(|p| Circle::new((p.centre.x, p.centre.y), 2, centre.filled())),
            )
            .map_err(|x| e(&x))?
            .label("centre points (ground pivots)")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, centre.filled()));
        chart
            .draw_series(
                curves
                    .points
                    .iter()
                    .map(|p| Circle::new((p.circle.x, p.circle.y), 2, circle.filled())),
            )
            .map_err(|x| e(&x))?
            .label("circle points (moving pivots, first pose)")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, circle.filled()));
        // The poses: the point, numbered, and the frame's direction.
        let arm = 0.25 * spread;
        for (k, p) in poses.iter().enumerate() {
            let tip = p.point + Vec2::new(p.angle.cos(), p.angle.sin()) * arm;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    [(p.point.x, p.point.y), (tip.x, tip.y)],
                    BLACK.stroke_width(2),
                )))
                .map_err(|x| e(&x))?;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (p.point.x, p.point.y),
                    5,
                    BLACK.filled(),
                )))
                .map_err(|x| e(&x))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{}", k + 1),
                    (p.point.x, p.point.y),
                    ("sans-serif", 16),
                )))
                .map_err(|x| e(&x))?;
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                Vec::<(f64, f64)>::new(),
                BLACK.stroke_width(2),
            )))
            .map_err(|x| e(&x))?
            .label("the poses (point and frame direction)")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        legend(&mut chart)?;
        root.present().map_err(|x| e(&x))?;
    }
    Ok(svg)
}
