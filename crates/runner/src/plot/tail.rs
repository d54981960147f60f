//! The tail curve of a subset study: `P(Y >= y)` on a log scale with its band and the
//! threshold.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;

use super::{FIGURE_HEIGHT, FIGURE_WIDTH, FONT, draw_err};
use crate::stats::Z95;
use slosh_sampler::analysis::subset::TailPoint;

/// Draws the tail curve `P(Y >= y)` (log scale) with its 95 % band `P exp(-+1.96 cov)` and
/// the threshold `y*`.
pub fn draw_tail(
    path: &Path,
    title: &str,
    metric: &str,
    tail: &[TailPoint],
    threshold: f64,
) -> Result<()> {
    let points: Vec<&TailPoint> = tail
        .iter()
        .filter(|t| t.y.is_finite() && t.probability > 0.0 && t.cov.is_finite())
        .collect();
    anyhow::ensure!(!points.is_empty(), "no point of the tail curve to draw");
    crate::plot::prepare(path)?;
    super::write_figure(path, |tmp| {
        draw_points(tmp, title, metric, &points, threshold)
    })
}

fn draw_points(
    path: &Path,
    title: &str,
    metric: &str,
    points: &[&TailPoint],
    threshold: f64,
) -> Result<()> {
    let band = |t: &TailPoint, sign: f64| (t.probability * (sign * Z95 * t.cov).exp()).min(1.0);
    let (mut x0, mut x1) = points
        .iter()
        .fold((threshold, threshold), |(a, b), t| (a.min(t.y), b.max(t.y)));
    let pad = ((x1 - x0) * 0.05).max(1e-9);
    x0 -= pad;
    x1 += pad;
    let y0 = points
        .iter()
        .map(|t| band(t, -1.0))
        .fold(1.0f64, f64::min)
        .max(1e-300)
        * 0.5;
    let root = BitMapBackend::new(path, (FIGURE_WIDTH, FIGURE_HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 28))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(100)
        .build_cartesian_2d(x0..x1, (y0..1.2f64).log_scale())
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(format!("y ({metric})"))
        .y_desc(format!("P({metric} >= y)"))
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 20))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(draw_err)?;
    let blue = RGBColor(31, 119, 180);
    let red = RGBColor(214, 39, 40);
    let mut outline: Vec<(f64, f64)> = points.iter().map(|t| (t.y, band(t, 1.0))).collect();
    outline.extend(points.iter().rev().map(|t| (t.y, band(t, -1.0))));
    chart
        .draw_series(std::iter::once(Polygon::new(outline, blue.mix(0.2))))
        .map_err(draw_err)?
        .label("95 % band, P exp(-+1.96 c.o.v.)")
        .legend(move |(x, y)| {
            Rectangle::new([(x, y - 6), (x + 20, y + 6)], blue.mix(0.2).filled())
        });
    chart
        .draw_series(LineSeries::new(
            points.iter().map(|t| (t.y, t.probability)),
            blue.stroke_width(2),
        ))
        .map_err(draw_err)?
        .label("subset simulation estimate")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], blue.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            [(threshold, y0), (threshold, 1.2)],
            red.stroke_width(2),
        ))
        .map_err(draw_err)?
        .label(format!("threshold y* = {threshold}"))
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], red.stroke_width(2)));
    chart
        .configure_series_labels()
        .label_font((FONT, 18))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerLeft)
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)?;
    Ok(())
}
