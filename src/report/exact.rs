//! Exact polylines in plotters' SVG: its backend rounds every coordinate to a whole pixel,
//! which stair-steps a curve (a 0.2 mm straight line, a 0.1 mm error). A figure marks where a
//! group of curves belongs in the drawing order with a tiny text element, writes the group
//! itself with two decimals of a pixel through the chart's own linear map, and [`put_exact`]
//! swaps each mark for its group once the SVG is complete.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::report::FigureError;

/// The chart type of the figures (an SVG of f64 axes).
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The text of the marks that [`put_exact`] replaces by exact polylines.
const EXACT_MARK: &str = "centrode-exact-polylines-";

/// The chart's map from data to (fractional) pixels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PixelMap {
    left: f64,
    width: f64,
    bottom: f64,
    height: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl PixelMap {
    /// The map of `chart`'s plotting area.
    pub(crate) fn of(chart: &Chart) -> PixelMap {
        let (xr, yr) = (chart.x_range(), chart.y_range());
        let (pxr, pyr) = chart.plotting_area().get_pixel_range();
        PixelMap {
            left: f64::from(pxr.start),
            width: f64::from(pxr.end - pxr.start),
            bottom: f64::from(pyr.end),
            height: f64::from(pyr.end - pyr.start),
            x: (xr.start, xr.end),
            y: (yr.start, yr.end),
        }
    }

    /// The pixel of data point `p`.
    pub(crate) fn pixel(&self, p: &(f64, f64)) -> (f64, f64) {
        (
            self.left + (p.0 - self.x.0) / (self.x.1 - self.x.0) * self.width,
            self.bottom - (p.1 - self.y.0) / (self.y.1 - self.y.0) * self.height,
        )
    }

    /// An SVG polyline through `pts` (data), in colour `c`, `w` pixels wide.
    pub(crate) fn polyline(&self, pts: &[(f64, f64)], c: RGBColor, w: u32) -> String {
        let points: Vec<String> = pts
            .iter()
            .map(|p| {
                let (x, y) = self.pixel(p);
                format!("{x:.2},{y:.2}")
            })
            .collect();
        format!(
            "<polyline fill=\"none\" stroke=\"#{:02X}{:02X}{:02X}\" stroke-width=\"{w}\" stroke-linejoin=\"round\" points=\"{}\"/>\n",
            c.0,
            c.1,
            c.2,
            points.join(" ")
        )
    }
}

/// Marks where group `groups.len()` belongs in `chart`'s drawing order and keeps the group
/// (nothing for an empty one).
pub(crate) fn mark(
    chart: &mut Chart,
    groups: &mut Vec<String>,
    group: String,
) -> Result<(), FigureError> {
    if group.is_empty() {
        return Ok(());
    }
    let (x, y) = (chart.x_range().start, chart.y_range().start);
    chart
        .draw_series(std::iter::once(Text::new(
            format!("{EXACT_MARK}{}", groups.len()),
            (x, y),
            ("sans-serif", 1),
        )))
        .map_err(|e| FigureError::Plot(e.to_string()))?;
    groups.push(group);
    Ok(())
}

/// Replaces each mark of group k (a text element) in `svg` by group k of polylines.
pub(crate) fn put_exact(svg: &mut String, groups: &[String]) {
    for (k, group) in groups.iter().enumerate().rev() {
        let mark = format!("{EXACT_MARK}{k}\n");
        let Some(at) = svg.find(&mark) else { continue };
        let (Some(start), Some(end)) = (svg[..at].rfind("<text"), svg[at..].find("</text>")) else {
            continue;
        };
        let end = at + end + "</text>".len();
        let end = if svg[end..].starts_with('\n') {
            end + 1
        } else {
            end
        };
        svg.replace_range(start..end, group);
    }
}
