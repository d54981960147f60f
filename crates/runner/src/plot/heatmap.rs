//! The heat map: one statistic over two factors, with a colour bar.

use std::path::Path;

use anyhow::ensure;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::axes::nice_ticks;
use crate::plot::panel::tick_formatter;
use crate::plot::{Axis, FIGURE_HEIGHT, FIGURE_WIDTH, FONT, Scale, Ticked, draw_err};

/// A statistic over two factors.
#[derive(Debug, Clone)]
pub struct Heatmap {
    /// Figure title.
    pub title: String,
    /// The factor along x.
    pub x: Axis,
    /// The factor along y.
    pub y: Axis,
    /// What the colours show, with its unit (the colour bar's title).
    pub value_label: String,
    /// `(x value, y value, statistic)` per cell (categorical values are level indices).
    pub cells: Vec<(f64, f64, f64)>,
}

/// Viridis, sampled at nine points (matplotlib's table at 0, 1/8, ..., 1).
pub(super) const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The colour of `t` in [0, 1] on the viridis map.
pub(super) fn viridis(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = t * (VIRIDIS.len() - 1) as f64;
    let i = (f.floor() as usize).min(VIRIDIS.len() - 2);
    let u = f - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + u * (f64::from(q) - f64::from(p))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The edges of the cells around sorted distinct placed values: halfway between
/// neighbours, and as far again beyond the ends.
pub(super) fn cell_edges(levels: &[f64]) -> Vec<f64> {
    match levels {
        [] => Vec::new(),
        [v] => vec![v - 0.5, v + 0.5],
        _ => {
            let mut e = vec![levels[0] - 0.5 * (levels[1] - levels[0])];
            for w in levels.windows(2) {
                e.push(0.5 * (w[0] + w[1]));
            }
            let n = levels.len();
            e.push(levels[n - 1] + 0.5 * (levels[n - 1] - levels[n - 2]));
            e
        }
    }
}

/// Draws a heat map (PNG or SVG by the extension of `path`): one rectangle per cell,
/// coloured on the viridis map, its value written in it when there are at most 16 x 16
/// cells, and a colour bar. Cells without a value are grey.
pub fn plot_heatmap(path: &Path, map: &Heatmap) -> anyhow::Result<()> {
    ensure!(!map.cells.is_empty(), "nothing to draw: no cells");
    on_backend!(path, (FIGURE_WIDTH, FIGURE_HEIGHT), |root| draw_heatmap(
        &root, map
    ))
}

pub(super) fn distinct_sorted(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.filter(|v| v.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

pub(super) fn draw_heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &Heatmap,
) -> anyhow::Result<()> {
    let root = root
        .titled(
            &map.title,
            (FONT, crate::plot::title_size(root, &map.title, 26)),
        )
        .map_err(draw_err)?;
    let (w, _) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally(w * 86 / 100);
    let xs = distinct_sorted(map.cells.iter().map(|c| map.x.place(c.0)));
    let ys = distinct_sorted(map.cells.iter().map(|c| map.y.place(c.1)));
    let (xe, ye) = (cell_edges(&xs), cell_edges(&ys));
    let range = |axis: &Axis, e: &[f64]| match &axis.scale {
        Scale::Categorical(n) => (-0.5, n.len() as f64 - 0.5),
        _ => (e[0], e[e.len() - 1]),
    };
    let (x_range, y_range) = (range(&map.x, &xe), range(&map.y, &ye));
    let (lo, hi) = map
        .cells
        .iter()
        .map(|c| c.2)
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo > hi {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 0.5 * lo.abs().max(1e-3), hi + 0.5 * hi.abs().max(1e-3))
    } else {
        (lo, hi)
    };
    let t = |v: f64| (v - lo) / (hi - lo);

    let (x_coord, x_labels) = if xs.len() <= 16 {
        map.x.level_coord(x_range, &xs)
    } else {
        map.x.coord(x_range)
    };
    let (y_coord, y_labels) = if ys.len() <= 16 {
        map.y.level_coord(y_range, &ys)
    } else {
        map.y.coord(y_range)
    };
    let mut chart = ChartBuilder::on(&main)
        .margin(12)
        .x_label_area_size(55)
        .y_label_area_size(90)
        .build_cartesian_2d(x_coord, y_coord)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&map.x.label)
        .y_desc(&map.y.label)
        .x_label_formatter(&*x_labels)
        .y_label_formatter(&*y_labels)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .draw()
        .map_err(draw_err)?;
    let annotate = xs.len() <= 16 && ys.len() <= 16;
    let digits = tick_formatter((lo, hi));
    for (i, &x) in xs.iter().enumerate() {
        for (j, &y) in ys.iter().enumerate() {
            let v = map
                .cells
                .iter()
                .find(|c| map.x.place(c.0) == x && map.y.place(c.1) == y)
                .map_or(f64::NAN, |c| c.2);
            let span = |k: usize, e: &[f64], s: &Scale, v: f64| match s {
                Scale::Categorical(_) => (v - 0.5, v + 0.5),
                _ => (e[k], e[k + 1]),
            };
            let (x0, x1) = span(i, &xe, &map.x.scale, x);
            let (y0, y1) = span(j, &ye, &map.y.scale, y);
            let fill = if v.is_finite() {
                viridis(t(v))
            } else {
                RGBColor(200, 200, 200)
            };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (x1, y1)],
                    fill.filled(),
                )))
                .map_err(draw_err)?;
            if annotate {
                let text = if v.is_finite() {
                    digits(&v)
                } else {
                    "n/a".into()
                };
                let ink = if v.is_finite() && t(v) > 0.6 {
                    BLACK
                } else {
                    WHITE
                };
                let style = TextStyle::from((FONT, 15).into_font()).color(&ink).pos(
                    plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Center,
                    ),
                );
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (0.5 * (x0 + x1), 0.5 * (y0 + y1)),
                        style,
                    )))
                    .map_err(draw_err)?;
            }
        }
    }

    // The colour bar: a column of thin rectangles over [lo, hi].
    let bar_ticks = nice_ticks(lo, hi);
    let mut colour_bar = ChartBuilder::on(&bar)
        .margin_top(12)
        .margin_bottom(12 + 55)
        .margin_right(12)
        .y_label_area_size(0)
        .right_y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, Ticked::new((lo, hi), bar_ticks, Vec::new()))
        .map_err(draw_err)?;
    let bar_fmt = tick_formatter((lo, hi));
    colour_bar
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(&map.value_label)
        .y_label_formatter(&bar_fmt)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()
        .map_err(draw_err)?;
    let steps = 200;
    colour_bar
        .draw_series((0..steps).map(|k| {
            let a = lo + (hi - lo) * k as f64 / steps as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                viridis((k as f64 + 0.5) / steps as f64).filled(),
            )
        }))
        .map_err(draw_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(cell_edges(&[1.0, 2.0, 4.0]), [0.5, 1.5, 3.0, 5.0]);
    }
}
