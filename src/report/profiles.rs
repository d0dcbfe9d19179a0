//! Performance and data profiles as step plots (`performance_<budget>.svg`,
//! `data_<budget>.svg` of a campaign's merge): per optimizer, the share of instances solved
//! within each ratio or budget.

use plotters::prelude::*;

use super::comparison::{draw_marker, draw_marker_px, series_colour};
use super::FigureError;

/// One optimizer's values over the instances: a performance ratio or a budget in simplex
/// gradients, None where the run never converged.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The optimizer.
    pub name: String,
    /// One value per instance.
    pub values: Vec<Option<f64>>,
}

impl Profile {
    /// A profile of no instances yet.
    pub fn new(name: &str) -> Profile {
        Profile {
            name: name.to_string(),
            values: Vec::new(),
        }
    }

    /// The step function: (x, share of instances with value <= x) at each distinct value.
    pub fn steps(&self) -> Vec<(f64, f64)> {
        let n = self.values.len().max(1) as f64;
        let mut v: Vec<f64> = self.values.iter().flatten().copied().collect();
        v.sort_by(f64::total_cmp);
        let mut out: Vec<(f64, f64)> = Vec::new();
        for (k, x) in v.iter().enumerate() {
            let share = (k + 1) as f64 / n;
            match out.last_mut() {
                Some(last) if last.0 == *x => last.1 = share,
                _ => out.push((*x, share)),
            }
        }
        out
    }
}

/// The plot of `profiles`; `log2`: the x axis is log2 of the value (performance ratios,
/// from 1), else the value itself (from 0).
pub fn profile_plot(
    title: &str,
    x_desc: &str,
    profiles: &[Profile],
    log2: bool,
) -> Result<String, FigureError> {
    let e = |x: &dyn std::fmt::Display| FigureError::Plot(x.to_string());
    let map = |x: f64| if log2 { x.max(1.0).log2() } else { x };
    let x_max = profiles
        .iter()
        .flat_map(|p| p.values.iter().flatten())
        .map(|&x| map(x))
        .fold(1.0, f64::max)
        * 1.05;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1100, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let (data, side) = root.split_horizontally(850);
        let mut chart = ChartBuilder::on(&data)
            .caption(title, ("sans-serif", 15))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..x_max, 0f64..1.02)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("share of instances solved")
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(|x| e(&x))?;
        for (k, p) in profiles.iter().enumerate() {
            let c = series_colour(k);
            // Steps: flat at the share reached, up at each value, on to the axis's end.
            let mut line = vec![(0.0, 0.0)];
            let mut share = 0.0;
            for (x, s) in p.steps() {
                let x = map(x);
                line.push((x, share));
                line.push((x, s));
                share = s;
            }
            line.push((x_max, share));
            chart
                .draw_series(LineSeries::new(line.iter().copied(), c.stroke_width(2)))
                .map_err(|x| e(&x))?;
            for (x, s) in p.steps().iter().step_by((p.steps().len() / 6).max(1)) {
                draw_marker(&mut chart, (map(*x), *s), k, c).map_err(|x| e(&x))?;
            }
        }
        let mut y = 70;
        for (k, p) in profiles.iter().enumerate() {
            let c = series_colour(k);
            side.draw(&PathElement::new(
                vec![(10, y + 8), (40, y + 8)],
                c.stroke_width(2),
            ))
            .map_err(|x| e(&x))?;
            draw_marker_px(&side, (25, y + 8), k, c).map_err(|x| e(&x))?;
            let solved = p.values.iter().flatten().count();
            side.draw(&Text::new(
                format!("{} ({solved}/{} solved)", p.name, p.values.len()),
                (50, y),
                ("sans-serif", 14),
            ))
            .map_err(|x| e(&x))?;
            y += 22;
        }
        root.present().map_err(|x| e(&x))?;
    }
    Ok(svg)
}
