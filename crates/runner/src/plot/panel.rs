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
    let Layout {
        corner,
        side_px,
        y_range,
    } = layout(series, legend, x_range, y_range, plot_px, w);
    let (plot_area, side) = area.split_horizontally(w - side_px);
    let mut builder = ChartBuilder::on(&plot_area);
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
    match corner {
        Some(pos) if legend && !series.is_empty() => {
            chart
                .configure_series_labels()
                .position(pos)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 16))
                .draw()
                .map_err(draw_err)?;
        }
        Some(_) => {}
        None => draw_side_legend(&side, series, 12 + caption_px as i32)?,
    }
    Ok(())
}

/// Where a panel's legend goes.
#[derive(Debug)]
pub(super) struct Layout {
    /// The corner of the plot it is drawn in, or `None` when it is drawn beside the plot.
    pub(super) corner: Option<SeriesLabelPosition>,
    /// The width (px) kept beside the plot for it.
    pub(super) side_px: u32,
    /// The y range drawn: the data's.
    pub(super) y_range: (f64, f64),
}

/// The legend goes in a corner that no line passes through; when every corner is taken it
/// goes beside the plot (`w` px wide in all), so that the y axis still fits the data: the
/// y range is never stretched for a legend.
pub(super) fn layout(
    series: &[Series<'_>],
    legend: bool,
    x_range: (f64, f64),
    y_range: (f64, f64),
    plot_px: (u32, u32),
    w: u32,
) -> Layout {
    let corner = if legend && !series.is_empty() {
        free_corner_of(series, x_range, y_range, plot_px)
    } else {
        Some(SeriesLabelPosition::UpperRight)
    };
    Layout {
        side_px: match corner {
            Some(_) => 0,
            None => legend_px(series).min(w / 3),
        },
        corner,
        y_range,
    }
}

/// The width (px) of a legend of `series` drawn beside a plot.
fn legend_px(series: &[Series<'_>]) -> u32 {
    let chars = series
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    chars as u32 * 9 + 60
}

/// A legend of `series` in `area` (beside the plot), its box's top `top` px down.
fn draw_side_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series<'_>],
    top: i32,
) -> anyhow::Result<()> {
    let (w, _) = area.dim_in_pixel();
    let height = series.len() as i32 * 20 + 12;
    area.draw(&Rectangle::new(
        [(0, top), (w as i32 - 8, top + height)],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_err)?;
    for (i, s) in series.iter().enumerate() {
        let y = top + 16 + 20 * i as i32;
        area.draw(&PathElement::new(
            vec![(8, y), (32, y)],
            s.color.stroke_width(3),
        ))
        .map_err(draw_err)?;
        area.draw(&Text::new(
            s.label.to_string(),
            (40, y - 9),
            (FONT, 16).into_font().color(&BLACK),
        ))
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

/// The first corner of the plot area (upper right, upper left, lower right, lower left)
/// where a legend of `series` crosses no line, if any.
pub(super) fn free_corner_of(
    series: &[Series<'_>],
    x: (f64, f64),
    y: (f64, f64),
    plot_px: (u32, u32),
) -> Option<SeriesLabelPosition> {
    let chars = series
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    let occupied: Vec<Vec<(f64, f64)>> = series.iter().map(|s| s.points.clone()).collect();
    free_corner(&occupied, series.len(), chars, x, y, plot_px)
}

/// A legend's height as a share of the plot's (16 px text: 20 px per entry, a border).
fn legend_height(entries: usize, plot_px: (u32, u32)) -> f64 {
    ((entries as f64 * 20.0 + 24.0) / f64::from(plot_px.1.max(1))).min(0.9)
}

/// The first corner where a legend of `entries` lines of up to `chars` characters crosses
/// none of the polylines `occupied`.
pub(super) fn free_corner(
    occupied: &[Vec<(f64, f64)>],
    entries: usize,
    chars: usize,
    x: (f64, f64),
    y: (f64, f64),
    plot_px: (u32, u32),
) -> Option<SeriesLabelPosition> {
    use SeriesLabelPosition::{LowerLeft, LowerRight, UpperLeft, UpperRight};
    // Approximate legend box for 16 px text: 20 px per entry, a 30 px sample line.
    let w = ((chars as f64 * 9.0 + 60.0) / f64::from(plot_px.0.max(1))).min(1.0);
    let h = legend_height(entries, plot_px);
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
        return Some(pos);
    }
    None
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
    fn a_full_panel_keeps_its_axis_to_the_data_and_its_legend_beside() {
        // Three short panels of a response figure, each with a legend of four entries:
        // every corner of a panel 140 px high is taken by curves from edge to edge.
        let line = |label: &'static str, pts: Vec<(f64, f64)>| Series {
            label,
            points: pts,
            color: color(0),
            markers: false,
        };
        let s = [
            line("fy (modal)", vec![(0.0, 0.0), (5.0, 78.0), (10.0, 2.0)]),
            line(
                "fy (reference a)",
                vec![(0.0, 80.0), (5.0, 1.0), (10.0, 79.0)],
            ),
            line("fz (modal)", vec![(0.0, 40.0), (10.0, 40.0)]),
            line("fz (reference a)", vec![(0.0, 41.0), (10.0, 39.0)]),
        ];
        let y = crate::plot::padded_range(s.iter().flat_map(|l| l.points.iter().map(|p| &p.1)));
        let l = layout(&s, true, (0.0, 10.0), y, (1096, 140), 1200);
        assert!(l.corner.is_none(), "{l:?}");
        assert!(l.side_px > 0);
        // The drawn range is the data's, with the 5 % margin only.
        assert_eq!(l.y_range, y);
        assert!(
            (y.0 - -4.0).abs() < 1e-9 && (y.1 - 84.0).abs() < 1e-9,
            "{y:?}"
        );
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
        let pos = free_corner_of(&s, (0.0, 1.0), (0.0, 1.0), (1000, 600));
        assert!(matches!(pos, Some(SeriesLabelPosition::UpperLeft)));
        // Lines along the top and bottom edges take every corner: none is free (a panel
        // and the summary figure then draw their legend beside the plot).
        let s = [
            line(vec![(0.0, 0.99), (1.0, 0.99)]),
            line(vec![(0.0, 0.01), (1.0, 0.01)]),
        ];
        assert!(free_corner_of(&s, (0.0, 1.0), (0.0, 1.0), (1000, 600)).is_none());
        let l = layout(&s, true, (0.0, 1.0), (0.0, 1.0), (1000, 600), 1100);
        assert!(l.corner.is_none(), "{l:?}");
        assert!(l.side_px > 60 && l.side_px <= 1100 / 3, "{l:?}");
    }
}
