//! Lines with bands: the summary figure of a results folder (a metric's mean with its
//! confidence interval, the 5-95 % band of the runs and the largest run, over the
//! probabilities of wheel lift and exceedance with their Wilson intervals).

use std::path::Path;

use anyhow::ensure;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use polars::prelude::DataFrame;

use crate::plot::heatmap::distinct_sorted;
use crate::plot::panel::{free_corner, tick_formatter};
use crate::plot::{
    Axis, FIGURE_HEIGHT, FIGURE_WIDTH, FONT, Scale, Ticked, color, draw_err, f64_column,
    factor_texts, padded_range,
};
use crate::stats::{Z95, mean_interval, successes, wilson_interval};

/// One design cell's statistics as the summary figure draws them (NaN where missing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellStats {
    /// The factor's value on the x axis (a categorical level's index).
    pub x: f64,
    /// Successful runs.
    pub n: u64,
    /// Mean of the metric over the runs.
    pub mean: f64,
    /// Standard deviation of the metric (ddof 1).
    pub std: f64,
    /// 5 % quantile of the runs.
    pub p05: f64,
    /// 95 % quantile of the runs.
    pub p95: f64,
    /// Largest run.
    pub max: f64,
    /// Share of runs in which a wheel lifted.
    pub p_wheel_lift: f64,
    /// Share of runs whose `lltr_max` exceeded the threshold.
    pub p_exceed: f64,
}

/// A line of the summary figure: a label (empty for the only line) and its cells, sorted
/// by x.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Legend text, e.g. `tank.cargo = rigid`.
    pub label: String,
    /// Cells in x order.
    pub cells: Vec<CellStats>,
}

/// The summary figure of a results folder.
#[derive(Debug, Clone)]
pub struct SummaryFigure {
    /// Figure title.
    pub title: String,
    /// The factor along x.
    pub x: Axis,
    /// Label of the metric's axis, with its unit.
    pub metric_label: String,
    /// What `p_exceed` counts, e.g. `P(lltr_max > 0.6)`.
    pub exceed_label: String,
    /// Whether each point pools the cells at its x (the runs counted together; the 5-95 %
    /// band then spans the lowest p05 to the highest p95 of those cells).
    pub pooled: bool,
    /// One line per level of the second factor (or a single line).
    pub lines: Vec<Line>,
}

/// The lines of a summary figure from summary rows `rows` (all when `None`): the cells of
/// `metric` (`lltr_max`, `lltr_front_mean`, ...) against `x`, one line per combination of
/// the `by` factors' values (names or rounded numbers) in order of first appearance.
pub fn summary_lines(
    summary: &DataFrame,
    rows: &[usize],
    x: &Axis,
    by: &[String],
    metric: &str,
) -> anyhow::Result<Vec<Line>> {
    let xs = x.values(summary)?;
    let col = |suffix: &str| f64_column(summary, &format!("{metric}_{suffix}"));
    let (mean, std, p05, p95, max) = (
        col("mean")?,
        col("std")?,
        col("p05")?,
        col("p95")?,
        col("max")?,
    );
    let n = f64_column(summary, "n")?;
    let lift = f64_column(summary, "p_wheel_lift")?;
    let exceed = f64_column(summary, "p_exceed")?;
    let by_texts: Vec<Vec<String>> = by
        .iter()
        .map(|k| factor_texts(summary, k))
        .collect::<anyhow::Result<_>>()?;
    let mut lines: Vec<Line> = Vec::new();
    for &r in rows {
        let label = by
            .iter()
            .zip(&by_texts)
            .map(|(k, t)| format!("{k} = {}", t[r]))
            .collect::<Vec<_>>()
            .join(", ");
        let cell = CellStats {
            x: xs[r],
            n: if n[r].is_finite() { n[r] as u64 } else { 0 },
            mean: mean[r],
            std: std[r],
            p05: p05[r],
            p95: p95[r],
            max: max[r],
            p_wheel_lift: lift[r],
            p_exceed: exceed[r],
        };
        match lines.iter_mut().find(|l| l.label == label) {
            Some(l) => l.cells.push(cell),
            None => lines.push(Line {
                label,
                cells: vec![cell],
            }),
        }
    }
    for l in &mut lines {
        l.cells.sort_by(|a, b| a.x.total_cmp(&b.x));
    }
    Ok(lines)
}

/// Draws the summary figure (PNG or SVG by the extension of `path`): the top panel the
/// metric's mean with its 95 % confidence interval (a shaded band; Student's t with n - 1
/// degrees of freedom), the 5-95 % band of the runs (lighter) and the largest run (dashed);
/// the bottom panel P(wheel lift) (solid) and the exceedance probability (dashed) with
/// their Wilson 95 % intervals. One colour per line; on a categorical axis the lines are
/// drawn as offset markers with bars.
pub fn plot_summary_figure(path: &Path, fig: &SummaryFigure) -> anyhow::Result<()> {
    ensure!(
        fig.lines.iter().any(|l| !l.cells.is_empty()),
        "nothing to draw: no cells"
    );
    on_backend!(path, (FIGURE_WIDTH, FIGURE_HEIGHT), |root| draw_summary(
        &root, fig
    ))
}

/// A band between two curves, as a closed polygon (points with a non-finite coordinate
/// left out).
pub(super) fn band(lower: &[(f64, f64)], upper: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let ok = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut v: Vec<(f64, f64)> = lower.iter().filter(ok).copied().collect();
    v.extend(upper.iter().rev().filter(ok).copied());
    v
}

/// A legend entry: its text and how its glyph is drawn.
#[derive(Clone, Copy)]
pub(super) enum Glyph {
    Line(RGBColor),
    Dashed(RGBColor),
    Band(RGBColor, f64),
    LineOnBand(RGBColor, f64),
}

pub(super) fn legend_entry<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, RangedCoordf64>>,
    label: &str,
    glyph: Glyph,
) -> anyhow::Result<()> {
    let anno = chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
        .map_err(draw_err)?;
    anno.label(label).legend(move |(x, y)| {
        let e = EmptyElement::at((x, y));
        match glyph {
            Glyph::Line(c) => {
                e + PathElement::new(vec![(0, 0), (24, 0)], c.stroke_width(3))
                    + Rectangle::new([(0, 0), (0, 0)], TRANSPARENT)
            }
            Glyph::Dashed(c) => {
                e + PathElement::new(vec![(0, 0), (8, 0)], c.stroke_width(2))
                    + Rectangle::new([(14, -1), (22, 1)], c.filled())
            }
            Glyph::Band(c, a) => {
                e + PathElement::new(vec![(0, 0), (0, 0)], TRANSPARENT)
                    + Rectangle::new([(0, -6), (24, 6)], c.mix(a).filled())
            }
            Glyph::LineOnBand(c, a) => {
                e + PathElement::new(vec![(0, 0), (24, 0)], c.stroke_width(3))
                    + Rectangle::new([(0, -6), (24, 6)], c.mix(a).filled())
            }
        }
    });
    Ok(())
}

pub(super) const GREY: RGBColor = RGBColor(90, 90, 90);
pub(super) const RUNS_ALPHA: f64 = 0.13;
pub(super) const CI_ALPHA: f64 = 0.38;
pub(super) const WILSON_ALPHA: f64 = 0.16;

pub(super) fn draw_summary<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &SummaryFigure,
) -> anyhow::Result<()> {
    let root = root
        .titled(
            &fig.title,
            (FONT, crate::plot::title_size(root, &fig.title, 26)),
        )
        .map_err(draw_err)?;
    let (_, h) = root.dim_in_pixel();
    let (top, bottom) = root.split_vertically(h * 58 / 100);
    let categorical = matches!(fig.x.scale, Scale::Categorical(_));
    let many = fig.lines.len() > 1;
    // On a categorical axis each line is shifted a little so that their bars do not overlap.
    let dodge = |i: usize| {
        if categorical && many {
            0.5 * (i as f64 + 0.5) / fig.lines.len() as f64 - 0.25
        } else {
            0.0
        }
    };
    let placed = |l: &Line, i: usize, f: &dyn Fn(&CellStats) -> f64| -> Vec<(f64, f64)> {
        l.cells
            .iter()
            .map(|c| (fig.x.place(c.x) + dodge(i), f(c)))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect()
    };
    let all_x: Vec<f64> = fig
        .lines
        .iter()
        .flat_map(|l| l.cells.iter().map(|c| fig.x.place(c.x)))
        .collect();
    let x_range = fig.x.range(&all_x);
    let levels = distinct_sorted(all_x.iter().copied());

    // --- top panel: the metric ---
    let ci = |c: &CellStats| mean_interval(c.mean, c.std, c.n);
    let values: Vec<f64> = fig
        .lines
        .iter()
        .flat_map(|l| {
            l.cells.iter().flat_map(|c| {
                let (lo, hi) = ci(c).unwrap_or((c.mean, c.mean));
                [c.p05, c.p95, c.max, c.mean, lo, hi]
            })
        })
        .collect();
    let y_range = padded_range(&values);
    let mut occupied: Vec<Vec<(f64, f64)>> = Vec::new();
    for (i, l) in fig.lines.iter().enumerate() {
        for f in [
            (&|c: &CellStats| c.p05) as &dyn Fn(&CellStats) -> f64,
            &|c: &CellStats| c.p95,
            &|c: &CellStats| c.max,
            &|c: &CellStats| c.mean,
        ] {
            occupied.push(placed(l, i, f));
        }
    }
    let mut entries: Vec<(String, Glyph)> = Vec::new();
    if many {
        for (i, l) in fig.lines.iter().enumerate() {
            entries.push((l.label.clone(), Glyph::Line(color(i))));
        }
    }
    let style = if many { GREY } else { color(0) };
    let [mean_text, runs_text, max_text] = if categorical {
        [
            "mean (dot), 95 % CI (dark bar, Student t)",
            "5-95 % of runs (light bar)",
            "largest run (tick)",
        ]
    } else if fig.pooled {
        [
            "mean of the runs, 95 % CI (Student t)",
            "lowest p05 to highest p95 of the cells",
            "largest run",
        ]
    } else {
        ["mean, 95 % CI (Student t)", "5-95 % of runs", "largest run"]
    };
    entries.push((mean_text.into(), Glyph::LineOnBand(style, CI_ALPHA)));
    entries.push((runs_text.into(), Glyph::Band(style, RUNS_ALPHA)));
    entries.push((max_text.into(), Glyph::Dashed(style)));
    // The bottom panel's legend, placed first: both panels keep the same width, so that
    // their x axes line up.
    let wilson = |p: f64, n: u64| {
        if p.is_finite() {
            wilson_interval(successes(p, n), n, Z95)
        } else {
            None
        }
    };
    let mut bottom_occupied: Vec<Vec<(f64, f64)>> = Vec::new();
    for (i, l) in fig.lines.iter().enumerate() {
        for f in [
            (&|c: &CellStats| c.p_wheel_lift) as &dyn Fn(&CellStats) -> f64,
            &|c: &CellStats| c.p_exceed,
            &|c: &CellStats| wilson(c.p_wheel_lift, c.n).map_or(f64::NAN, |w| w.1),
            &|c: &CellStats| wilson(c.p_exceed, c.n).map_or(f64::NAN, |w| w.1),
            &|c: &CellStats| wilson(c.p_wheel_lift, c.n).map_or(f64::NAN, |w| w.0),
            &|c: &CellStats| wilson(c.p_exceed, c.n).map_or(f64::NAN, |w| w.0),
        ] {
            bottom_occupied.push(placed(l, i, f));
        }
    }
    let (lift_text, exceed_text) = if categorical {
        (
            "P(wheel lift) (dot), Wilson 95 % (bar)".to_string(),
            format!("{} (ring), Wilson 95 % (bar)", fig.exceed_label),
        )
    } else {
        (
            "P(wheel lift), Wilson 95 %".to_string(),
            format!("{}, Wilson 95 %", fig.exceed_label),
        )
    };
    let bottom_entries = vec![
        (lift_text, Glyph::LineOnBand(style, WILSON_ALPHA)),
        (exceed_text, Glyph::Dashed(style)),
    ];
    let bottom_pos = legend_corner(
        &bottom,
        x_range,
        (-0.02, 1.02),
        &bottom_occupied,
        &bottom_entries,
    );
    let legend_pos = legend_corner(&top, x_range, y_range, &occupied, &entries);
    let side = side_px(&top, legend_pos.as_ref(), &entries).max(side_px(
        &bottom,
        bottom_pos.as_ref(),
        &bottom_entries,
    ));
    let (top_plot, top_side) = top.split_horizontally(top.dim_in_pixel().0 - side);
    let (bottom_plot, bottom_side) = bottom.split_horizontally(bottom.dim_in_pixel().0 - side);
    let mut chart = panel_chart(
        &top_plot,
        &fig.x,
        x_range,
        y_range,
        &fig.metric_label,
        &levels,
    )?;
    for (i, l) in fig.lines.iter().enumerate() {
        let c = color(i);
        let p05 = placed(l, i, &|c| c.p05);
        let p95 = placed(l, i, &|c| c.p95);
        let lo = placed(l, i, &|c| ci(c).map_or(f64::NAN, |v| v.0));
        let hi = placed(l, i, &|c| ci(c).map_or(f64::NAN, |v| v.1));
        let mean = placed(l, i, &|c| c.mean);
        let max = placed(l, i, &|c| c.max);
        if categorical {
            let w = 0.06;
            for cell in &l.cells {
                let x = fig.x.place(cell.x) + dodge(i);
                if cell.p05.is_finite() && cell.p95.is_finite() {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - w, cell.p05), (x + w, cell.p95)],
                            c.mix(RUNS_ALPHA * 1.6).filled(),
                        )))
                        .map_err(draw_err)?;
                }
                if let Some((a, b)) = ci(cell) {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - w * 0.55, a), (x + w * 0.55, b)],
                            c.mix(CI_ALPHA * 1.6).filled(),
                        )))
                        .map_err(draw_err)?;
                }
                if cell.max.is_finite() {
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            vec![(x - w * 1.3, cell.max), (x + w * 1.3, cell.max)],
                            c.stroke_width(2),
                        )))
                        .map_err(draw_err)?;
                }
            }
            chart
                .draw_series(mean.iter().map(|&p| Circle::new(p, 5, c.filled())))
                .map_err(draw_err)?;
        } else {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    band(&p05, &p95),
                    c.mix(RUNS_ALPHA).filled(),
                )))
                .map_err(draw_err)?;
            chart
                .draw_series(std::iter::once(Polygon::new(
                    band(&lo, &hi),
                    c.mix(CI_ALPHA).filled(),
                )))
                .map_err(draw_err)?;
            chart
                .draw_series(LineSeries::new(mean.iter().copied(), c.stroke_width(2)))
                .map_err(draw_err)?;
            chart
                .draw_series(mean.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .map_err(draw_err)?;
            chart
                .draw_series(DashedLineSeries::new(
                    max.iter().copied(),
                    8,
                    5,
                    c.stroke_width(2),
                ))
                .map_err(draw_err)?;
        }
    }
    draw_legend(&mut chart, legend_pos, &top_side, entries)?;

    // --- bottom panel: probabilities with Wilson intervals ---
    let (entries, legend_pos) = (bottom_entries, bottom_pos);
    let mut chart = panel_chart(
        &bottom_plot,
        &fig.x,
        x_range,
        (-0.02, 1.02),
        "probability (-)",
        &levels,
    )?;
    for (i, l) in fig.lines.iter().enumerate() {
        let c = color(i);
        for (k, f) in [
            (&|c: &CellStats| c.p_wheel_lift) as &dyn Fn(&CellStats) -> f64,
            &|c: &CellStats| c.p_exceed,
        ]
        .into_iter()
        .enumerate()
        {
            let p = placed(l, i, f);
            let lo = placed(l, i, &|c| wilson(f(c), c.n).map_or(f64::NAN, |w| w.0));
            let hi = placed(l, i, &|c| wilson(f(c), c.n).map_or(f64::NAN, |w| w.1));
            if categorical {
                let shift = if k == 0 { -0.025 } else { 0.025 };
                for ((a, b), m) in lo.iter().zip(&hi).zip(&p) {
                    let x = a.0 + shift;
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            vec![(x, a.1), (x, b.1)],
                            c.stroke_width(2),
                        )))
                        .map_err(draw_err)?;
                    if k == 0 {
                        chart
                            .draw_series(std::iter::once(Circle::new((x, m.1), 5, c.filled())))
                            .map_err(draw_err)?;
                    } else {
                        chart
                            .draw_series(std::iter::once(Circle::new(
                                (x, m.1),
                                5,
                                c.stroke_width(2),
                            )))
                            .map_err(draw_err)?;
                    }
                }
            } else {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        band(&lo, &hi),
                        c.mix(if k == 0 {
                            WILSON_ALPHA
                        } else {
                            WILSON_ALPHA * 0.6
                        })
                        .filled(),
                    )))
                    .map_err(draw_err)?;
                if k == 0 {
                    chart
                        .draw_series(LineSeries::new(p.iter().copied(), c.stroke_width(2)))
                        .map_err(draw_err)?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(
                            p.iter().copied(),
                            8,
                            5,
                            c.stroke_width(2),
                        ))
                        .map_err(draw_err)?;
                }
                chart
                    .draw_series(p.iter().map(|&q| Circle::new(q, 3, c.filled())))
                    .map_err(draw_err)?;
            }
        }
    }
    draw_legend(&mut chart, legend_pos, &bottom_side, entries)?;
    Ok(())
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Ticked, RangedCoordf64>>;

/// The plot area of a panel `area` (without its label areas and margins), in pixels.
fn plot_px<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> (u32, u32) {
    let (w, h) = area.dim_in_pixel();
    (w.saturating_sub(90 + 24), h.saturating_sub(55 + 24))
}

/// The corner of a panel where its legend crosses none of the polylines `occupied`, or
/// `None` when every corner is taken (the legend then goes beside the panel: the y axis is
/// never stretched to make room for it).
pub(super) fn legend_corner<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x_range: (f64, f64),
    y_range: (f64, f64),
    occupied: &[Vec<(f64, f64)>],
    entries: &[(String, Glyph)],
) -> Option<SeriesLabelPosition> {
    let chars = entries
        .iter()
        .map(|e| e.0.chars().count())
        .max()
        .unwrap_or(0);
    free_corner(
        occupied,
        entries.len(),
        chars,
        x_range,
        y_range,
        plot_px(area),
    )
}

/// The width (px) of the strip beside panel `area` that holds its legend when it has no
/// corner (0 when it has one).
pub(super) fn side_px<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    corner: Option<&SeriesLabelPosition>,
    entries: &[(String, Glyph)],
) -> u32 {
    let (w, _) = area.dim_in_pixel();
    match corner {
        Some(_) => 0,
        None => {
            let chars = entries
                .iter()
                .map(|e| e.0.chars().count())
                .max()
                .unwrap_or(0);
            (chars as u32 * 8 + 70).min(w / 3)
        }
    }
}

/// A panel's chart with its mesh drawn.
pub(super) fn panel_chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    x: &Axis,
    x_range: (f64, f64),
    y_range: (f64, f64),
    y_label: &str,
    levels: &[f64],
) -> anyhow::Result<Chart<'a, DB>> {
    // A log axis over a few levels is labelled at the levels (the round ticks of a range
    // under a decade or two miss most of them).
    let (x_coord, x_labels) = if x.scale == Scale::Log && (2..=10).contains(&levels.len()) {
        x.level_coord(x_range, levels)
    } else {
        x.coord(x_range)
    };
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(55)
        .y_label_area_size(90)
        .build_cartesian_2d(x_coord, y_range.0..y_range.1)
        .map_err(draw_err)?;
    let y_fmt = tick_formatter(y_range);
    chart
        .configure_mesh()
        .x_desc(&x.label)
        .y_desc(y_label)
        .x_label_formatter(&*x_labels)
        .y_label_formatter(&y_fmt)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .max_light_lines(4)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    Ok(chart)
}

/// Draws the legend in its corner of `chart`, or, with no corner, in `side` (the strip
/// beside the panel), at the height of the panel's top.
pub(super) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    pos: Option<SeriesLabelPosition>,
    side: &DrawingArea<DB, Shift>,
    entries: Vec<(String, Glyph)>,
) -> anyhow::Result<()> {
    let Some(pos) = pos else {
        // An empty chart on the strip carries the legend (plotters draws series labels only
        // inside a chart).
        let mut legend = ChartBuilder::on(side)
            .margin(12)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(draw_err)?;
        for (label, glyph) in entries {
            legend_entry(&mut legend, &label, glyph)?;
        }
        legend
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()
            .map_err(draw_err)?;
        return Ok(());
    };
    for (label, glyph) in entries {
        legend_entry(chart, &label, glyph)?;
    }
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_support::{assert_png, out_dir};
    use crate::plot::{Heatmap, plot_heatmap};
    use crate::study::Factor;
    use polars::prelude::{Column, DataFrame};
    #[test]
    fn a_long_title_is_drawn_smaller_to_fit_the_figure() {
        crate::plot::ensure_font().unwrap();
        let mut buf = vec![0u8; (FIGURE_WIDTH * FIGURE_HEIGHT * 3) as usize];
        let root =
            BitMapBackend::with_buffer(&mut buf, (FIGURE_WIDTH, FIGURE_HEIGHT)).into_drawing_area();
        let short = "scale: lltr_max against maneuver.radius (1 run per cell)";
        assert_eq!(crate::plot::title_size(&root, short, 26), 26);
        let long = "scale-1e7: lltr_max against maneuver.radius (pooled over tank.fill and \
                    maneuver.deceleration: 10000 cells per point, 1 run per cell)";
        let size = crate::plot::title_size(&root, long, 26);
        assert!(size < 26, "{size}");
        let (w, _) = root
            .estimate_text_size(long, &(FONT, size).into_text_style(&root))
            .unwrap();
        assert!(w + 24 <= FIGURE_WIDTH, "{w} px at {size} px");
    }

    #[test]
    fn summary_figure_is_a_png() {
        let (_keep, dir) = out_dir();
        let mut fill = Vec::new();
        let mut cov = Vec::new();
        let mut mean = Vec::new();
        let mut max = Vec::new();
        for &c in &[0.0, 0.05, 0.1] {
            // Written in descending x to check the sort.
            for &f in &[0.9, 0.7, 0.5, 0.3, 0.1] {
                fill.push(f);
                cov.push(c);
                let m = 0.4 + 0.3 * (f - 0.5f64).powi(2) + c;
                mean.push(Some(m));
                max.push(if f == 0.7 && c == 0.1 {
                    None
                } else {
                    Some(m + 0.1)
                });
            }
        }
        let n = fill.len();
        let mut cols = vec![
            Column::new("tank.fill".into(), fill),
            Column::new("maneuver.speed_cov".into(), cov),
            Column::new("n".into(), vec![20u64; n]),
            Column::new("lltr_max_mean".into(), mean.clone()),
            Column::new("lltr_max_max".into(), max),
        ];
        let shifted =
            |d: f64| -> Vec<Option<f64>> { mean.iter().map(|m| m.map(|m| m + d)).collect() };
        cols.push(Column::new("lltr_max_std".into(), vec![Some(0.05); n]));
        cols.push(Column::new("lltr_max_p05".into(), shifted(-0.08)));
        cols.push(Column::new("lltr_max_p95".into(), shifted(0.08)));
        let p: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
        cols.push(Column::new("p_wheel_lift".into(), p.clone()));
        cols.push(Column::new(
            "p_exceed".into(),
            p.iter().map(|p| p * 0.5).collect::<Vec<_>>(),
        ));
        let df = DataFrame::new(n, cols).unwrap();
        let fill_axis = Axis::of(&Factor {
            key: "tank.fill".into(),
            labels: None,
            log_spaced: false,
        });
        assert_eq!(fill_axis.label, "tank.fill (-)");
        let rows: Vec<usize> = (0..n).collect();
        let lines = summary_lines(
            &df,
            &rows,
            &fill_axis,
            &["maneuver.speed_cov".to_owned()],
            "lltr_max",
        )
        .unwrap();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0].label, "maneuver.speed_cov = 0");
        // Sorted by x although written in descending x.
        assert!(lines[0].cells.windows(2).all(|w| w[0].x < w[1].x));
        let fig = SummaryFigure {
            title: "LLTR against fill level".into(),
            x: fill_axis.clone(),
            metric_label: "lltr_max (-)".into(),
            exceed_label: "P(lltr_max > 0.6)".into(),
            pooled: false,
            lines,
        };
        for name in ["summary.png", "summary.svg"] {
            let path = dir.join(name);
            plot_summary_figure(&path, &fig).unwrap();
            if name.ends_with("png") {
                assert_png(&path);
            } else {
                let text = std::fs::read_to_string(&path).unwrap();
                assert!(
                    text.starts_with("<svg width=\"1200\" height=\"800\""),
                    "{name}"
                );
            }
        }
        let map = Heatmap {
            title: "map".into(),
            x: fill_axis,
            y: Axis::of(&Factor {
                key: "maneuver.speed_cov".into(),
                labels: None,
                log_spaced: false,
            }),
            value_label: "lltr_max_mean (-)".into(),
            cells: (0..n)
                .map(|r| {
                    let c = |k: &str| f64_column(&df, k).unwrap()[r];
                    (c("tank.fill"), c("maneuver.speed_cov"), c("lltr_max_mean"))
                })
                .collect(),
        };
        plot_heatmap(&dir.join("map.png"), &map).unwrap();
        assert_png(&dir.join("map.png"));
        assert!(plot_heatmap(&dir.join("map.jpg"), &map).is_err());
        let missing = Axis {
            key: "nope".into(),
            label: "nope".into(),
            scale: Scale::Linear,
        };
        assert!(summary_lines(&df, &rows, &missing, &[], "lltr_max").is_err());
    }
}
