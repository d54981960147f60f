//! One panel of lines with axes, grid and a legend placed away from the data: the piece
//! that the time history and the line charts share.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{FONT, draw_err};

/// A line series to draw in one panel.
pub(super) struct Series<'a> {
    pub(super) label: &'a str,
    pub(super) points: Vec<(f64, f64)>,
    pub(super) color: RGBColor,
    pub(super) markers: bool,
}

/// Draw one panel (axes, grid, series and legend) into `area`.
#[allow(clippy::too_many_arguments)]
pub(super) fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: Option<&str>,
    x_label: &str,
    y_label: &str,
    x_range: (f64, f64),
    y_range: (f64, f64),
    series: &[Series<'_>],
    legend: bool,
) -> anyhow::Result<()> {
    // Plot area without the label areas and margins (see below).
    let (w, h) = area.dim_in_pixel();
    let caption_px = if caption.is_some() { 36 } else { 0 };
    let plot_px = (
        w.saturating_sub(80 + 24),
        h.saturating_sub(50 + 24 + caption_px),
    );
    let (legend_pos, y_range) = if legend && !series.is_empty() {
        place_legend(series, x_range, y_range, plot_px)
    } else {
        (SeriesLabelPosition::UpperRight, y_range)
    };
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80);
    if let Some(c) = caption {
        builder.caption(c, (FONT, 22));
    }
    let mut chart = builder
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(draw_err)?;
    let x_fmt = tick_formatter(x_range);
    let y_fmt = tick_formatter(y_range);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .max_light_lines(4)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    for s in series {
        let c = s.color;
        let line = LineSeries::new(s.points.iter().copied(), c.stroke_width(2));
        let line = if s.markers { line.point_size(4) } else { line };
        let drawn = chart.draw_series(line).map_err(draw_err)?;
        if legend {
            drawn.label(s.label).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
            });
        }
    }
    if legend && !series.is_empty() {
        chart
            .configure_series_labels()
            .position(legend_pos)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 16))
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Tick labels with as many decimals as the tick spacing needs, and no "-0.0".
pub(super) fn tick_formatter((lo, hi): (f64, f64)) -> impl Fn(&f64) -> String {
    // Plotters puts about ten ticks on an axis.
    let step = (hi - lo).abs() / 10.0;
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10()).ceil().clamp(0.0, 8.0) as usize
    } else {
        1
    };
    move |v: &f64| {
        let s = format!("{v:.decimals$}");
        if s.parse::<f64>() == Ok(0.0) {
            format!("{:.decimals$}", 0.0)
        } else {
            s
        }
    }
}

/// Where the legend goes: the first corner of the plot area (upper right, upper
/// left, lower right, lower left) that no line passes through. When every corner is
/// taken, the y range is stretched upwards so that the legend sits above the data.
/// Returns the position and the (possibly stretched) y range.
pub(super) fn place_legend(
    series: &[Series<'_>],
    x: (f64, f64),
    y: (f64, f64),
    plot_px: (u32, u32),
) -> (SeriesLabelPosition, (f64, f64)) {
    let chars = series
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    let occupied: Vec<Vec<(f64, f64)>> = series.iter().map(|s| s.points.clone()).collect();
    place_legend_box(&occupied, series.len(), chars, x, y, plot_px)
}

/// As [`place_legend`], for a legend of `entries` lines of up to `chars` characters over
/// the polylines `occupied`.
pub(super) fn place_legend_box(
    occupied: &[Vec<(f64, f64)>],
    entries: usize,
    chars: usize,
    x: (f64, f64),
    y: (f64, f64),
    plot_px: (u32, u32),
) -> (SeriesLabelPosition, (f64, f64)) {
    use SeriesLabelPosition::{LowerLeft, LowerRight, UpperLeft, UpperRight};
    // Approximate legend box for 16 px text: 20 px per entry, a 30 px sample line.
    let w = ((chars as f64 * 9.0 + 60.0) / f64::from(plot_px.0.max(1))).min(1.0);
    let h = ((entries as f64 * 20.0 + 24.0) / f64::from(plot_px.1.max(1))).min(0.9);
    let in_box = |pos: &SeriesLabelPosition, u: f64, v: f64| match pos {
        UpperRight => u > 1.0 - w && v > 1.0 - h,
        UpperLeft => u < w && v > 1.0 - h,
        LowerRight => u > 1.0 - w && v < h,
        _ => u < w && v < h,
    };
    let norm = |p: (f64, f64)| ((p.0 - x.0) / (x.1 - x.0), (p.1 - y.0) / (y.1 - y.0));
    'corners: for pos in [UpperRight, UpperLeft, LowerRight, LowerLeft] {
        for points in occupied {
            // Sample along each segment so a line crossing the box counts too.
            for seg in points.windows(2) {
                let (a, b) = (norm(seg[0]), norm(seg[1]));
                for k in 0..=8 {
                    let f = f64::from(k) / 8.0;
                    if in_box(&pos, a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)) {
                        continue 'corners;
                    }
                }
            }
            if let [p] = points[..] {
                let (u, v) = norm(p);
                if in_box(&pos, u, v) {
                    continue 'corners;
                }
            }
        }
        return (pos, y);
    }
    let span = (y.1 - y.0) / (1.0 - h);
    (UpperRight, (y.0, y.0 + span))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::color;

    #[test]
    fn tick_labels_have_no_negative_zero() {
        let f = tick_formatter((-1.1, 1.1));
        assert_eq!(f(&-0.0000001), "0.0");
        assert_eq!(f(&-0.4), "-0.4");
        assert_eq!(tick_formatter((0.0, 0.05))(&0.025), "0.025");
        assert_eq!(tick_formatter((0.0, 600.0))(&120.0), "120");
    }

    #[test]
    fn legend_avoids_the_data() {
        let line = |pts: Vec<(f64, f64)>| Series {
            label: "a label",
            points: pts,
            color: color(0),
            markers: false,
        };
        // A rising line leaves the upper left corner free.
        let s = [line(vec![(0.0, 0.0), (1.0, 1.0)])];
        let (pos, y) = place_legend(&s, (0.0, 1.0), (0.0, 1.0), (1000, 600));
        assert!(matches!(pos, SeriesLabelPosition::UpperLeft));
        assert_eq!(y, (0.0, 1.0));
        // Lines along the top and bottom edges take every corner: stretch upwards.
        let s = [
            line(vec![(0.0, 0.99), (1.0, 0.99)]),
            line(vec![(0.0, 0.01), (1.0, 0.01)]),
        ];
        let (pos, y) = place_legend(&s, (0.0, 1.0), (0.0, 1.0), (1000, 600));
        assert!(matches!(pos, SeriesLabelPosition::UpperRight));
        assert!(y.1 > 1.05);
    }
}
