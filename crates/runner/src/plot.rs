//! PNG figures drawn with plotters, with an embedded font.
//!
//! Plotters' `ab_glyph` text backend knows no system fonts, so the crate ships
//! DejaVu Sans (`assets/DejaVuSans.ttf`, licence in `assets/DejaVuSans-LICENSE.txt`)
//! and registers it as the `sans-serif` family before the first figure is drawn:
//! text renders the same on a machine without any fonts installed.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Once;

use anyhow::{Context, anyhow, bail, ensure};
use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::{DataFrame, DataType};

/// Width of every figure (px).
pub const FIGURE_WIDTH: u32 = 1200;
/// Height of every figure (px).
pub const FIGURE_HEIGHT: u32 = 800;

/// The font family of every figure (registered by `ensure_font`).
pub(crate) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Distinguishable line colours (matplotlib's tab10), cycled when there are more
/// series.
const PALETTE: [RGBColor; 10] = [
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

/// Colour `i` of the palette (cycled).
pub(crate) fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Register the embedded font once per process.
pub(crate) fn ensure_font() -> anyhow::Result<()> {
    let mut ok = true;
    REGISTER.call_once(|| {
        ok = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok();
    });
    // A failure can only come from a corrupt embedded font: report it on the call
    // that tried (later calls then fail at the first text drawn).
    ensure!(ok, "the embedded font could not be loaded");
    Ok(())
}

/// Plotters errors carry the backend error type; flatten them into anyhow.
pub(crate) fn draw_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e}")
}

/// An axis range covering the finite values, padded by 5 %, never empty.
fn padded_range<'a>(values: impl IntoIterator<Item = &'a f64>) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(1.0) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Points with both coordinates finite (plotters draws NaN as garbage).
fn finite_points(xs: &[f64], ys: &[f64]) -> Vec<(f64, f64)> {
    xs.iter()
        .zip(ys)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(&x, &y)| (x, y))
        .collect()
}

fn prepare(path: &Path) -> anyhow::Result<()> {
    ensure_font()?;
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
    {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    ensure!(
        path.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png")),
        "figure path {} must end in .png",
        path.display()
    );
    Ok(())
}

/// A line series to draw in one panel.
struct Series<'a> {
    label: &'a str,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    markers: bool,
}

/// Draw one panel (axes, grid, series and legend) into `area`.
#[allow(clippy::too_many_arguments)]
fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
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
fn tick_formatter((lo, hi): (f64, f64)) -> impl Fn(&f64) -> String {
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
fn place_legend(
    series: &[Series<'_>],
    x: (f64, f64),
    y: (f64, f64),
    plot_px: (u32, u32),
) -> (SeriesLabelPosition, (f64, f64)) {
    use SeriesLabelPosition::{LowerLeft, LowerRight, UpperLeft, UpperRight};
    // Approximate legend box for 16 px text: 20 px per entry, a 30 px sample line.
    let chars = series
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    let w = ((chars as f64 * 9.0 + 60.0) / f64::from(plot_px.0.max(1))).min(1.0);
    let h = ((series.len() as f64 * 20.0 + 24.0) / f64::from(plot_px.1.max(1))).min(0.9);
    let in_box = |pos: &SeriesLabelPosition, u: f64, v: f64| match pos {
        UpperRight => u > 1.0 - w && v > 1.0 - h,
        UpperLeft => u < w && v > 1.0 - h,
        LowerRight => u > 1.0 - w && v < h,
        _ => u < w && v < h,
    };
    let norm = |p: (f64, f64)| ((p.0 - x.0) / (x.1 - x.0), (p.1 - y.0) / (y.1 - y.0));
    'corners: for pos in [UpperRight, UpperLeft, LowerRight, LowerLeft] {
        for s in series {
            // Sample along each segment so a line crossing the box counts too.
            for seg in s.points.windows(2) {
                let (a, b) = (norm(seg[0]), norm(seg[1]));
                for k in 0..=8 {
                    let f = f64::from(k) / 8.0;
                    if in_box(&pos, a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)) {
                        continue 'corners;
                    }
                }
            }
            if let [p] = s.points[..] {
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

/// Time history like the paper's Fig. 5: top panel the four suspension forces (kN) FL, FR, RL, RR against t (s); bottom panel LLTR front and rear (0..1) against t.
///
/// `forces` are plotted as given and must already be in kN. The LLTR axis spans
/// 0..1, widened if the data leave that interval. All slices must have the length
/// of `t`.
pub fn plot_history(
    path: &Path,
    title: &str,
    t: &[f64],
    forces: [&[f64]; 4],
    lltr_front: &[f64],
    lltr_rear: &[f64],
) -> anyhow::Result<()> {
    let n = t.len();
    for (name, s) in ["FL", "FR", "RL", "RR"].iter().zip(forces) {
        ensure!(
            s.len() == n,
            "force {name} has {} samples, t has {n}",
            s.len()
        );
    }
    ensure!(
        lltr_front.len() == n && lltr_rear.len() == n,
        "LLTR series have {} and {} samples, t has {n}",
        lltr_front.len(),
        lltr_rear.len()
    );
    prepare(path)?;
    let root = BitMapBackend::new(path, (FIGURE_WIDTH, FIGURE_HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let root = root.titled(title, (FONT, 28)).map_err(draw_err)?;
    let panels = root.split_evenly((2, 1));

    let t_range = padded_range(t);
    let force_series: Vec<Series<'_>> = ["FL", "FR", "RL", "RR"]
        .into_iter()
        .zip(forces)
        .enumerate()
        .map(|(i, (label, f))| Series {
            label,
            points: finite_points(t, f),
            color: color(i),
            markers: false,
        })
        .collect();
    let f_range = padded_range(forces.iter().flat_map(|f| f.iter()));
    draw_panel(
        &panels[0],
        Some("Suspension forces"),
        "t (s)",
        "Suspension force (kN)",
        t_range,
        f_range,
        &force_series,
        true,
    )?;

    let lltr_series = [
        Series {
            label: "LLTR front",
            points: finite_points(t, lltr_front),
            color: color(0),
            markers: false,
        },
        Series {
            label: "LLTR rear",
            points: finite_points(t, lltr_rear),
            color: color(3),
            markers: false,
        },
    ];
    let (lo, hi) = lltr_front
        .iter()
        .chain(lltr_rear)
        .filter(|v| v.is_finite())
        .fold((0.0f64, 1.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    draw_panel(
        &panels[1],
        Some("Lateral load transfer ratio"),
        "t (s)",
        "LLTR (-)",
        t_range,
        (lo, hi),
        &lltr_series,
        true,
    )?;
    root.present().map_err(draw_err)?;
    Ok(())
}

/// A numeric column of `df` as f64 values (null → NaN).
fn f64_column(df: &DataFrame, name: &str) -> anyhow::Result<Vec<f64>> {
    let c = df
        .column(name)
        .with_context(|| format!("summary has no column {name:?}"))?;
    ensure!(
        c.dtype().is_primitive_numeric(),
        "column {name:?} is not numeric ({})",
        c.dtype()
    );
    let c = c.cast(&DataType::Float64)?;
    Ok(c.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

/// The levels of a factor column with a sort key: numbers sort by value, names (a
/// categorical factor's string column) by first appearance.
fn level_column(df: &DataFrame, name: &str) -> anyhow::Result<Vec<(OrdF64, String)>> {
    let c = df
        .column(name)
        .with_context(|| format!("summary has no column {name:?}"))?;
    if c.dtype() == &DataType::String {
        let mut order: Vec<String> = Vec::new();
        let values: Vec<String> = c
            .str()?
            .iter()
            .map(|v| v.unwrap_or("null").to_string())
            .collect();
        Ok(values
            .into_iter()
            .map(|v| {
                let i = order.iter().position(|o| *o == v).unwrap_or_else(|| {
                    order.push(v.clone());
                    order.len() - 1
                });
                (OrdF64(i as f64), v)
            })
            .collect())
    } else {
        Ok(f64_column(df, name)?
            .into_iter()
            .map(|v| (OrdF64(v), format!("{v}")))
            .collect())
    }
}

/// A summary figure: for each of `y_columns` (e.g. ["lltr_max_mean", "lltr_max_max"]) a panel against column `x`; one line per combination of the other factor levels (legend "key=value, ..."), points + lines, sorted by x.
///
/// Panels are stacked vertically (two columns when there are more than three). Rows
/// with a null or non-finite value are left out of that panel. With no other
/// factors there is a single line per panel and no legend.
pub fn plot_summary(
    path: &Path,
    title: &str,
    summary: &DataFrame,
    x: &str,
    other_factors: &[String],
    y_columns: &[(&str, &str)], /* (column, axis label with units) */
) -> anyhow::Result<()> {
    if y_columns.is_empty() {
        bail!("plot_summary needs at least one y column");
    }
    let xs = f64_column(summary, x)?;
    let keys: Vec<Vec<(OrdF64, String)>> = other_factors
        .iter()
        .map(|f| level_column(summary, f))
        .collect::<anyhow::Result<_>>()?;
    let ys: Vec<Vec<f64>> = y_columns
        .iter()
        .map(|(c, _)| f64_column(summary, c))
        .collect::<anyhow::Result<_>>()?;

    // Group rows by the other factors' levels; the f64 bit patterns are exact keys,
    // and sorting by value gives legends in level order.
    let mut groups: BTreeMap<Vec<(OrdF64, String)>, Vec<usize>> = BTreeMap::new();
    for row in 0..summary.height() {
        let key: Vec<(OrdF64, String)> = keys.iter().map(|k| k[row].clone()).collect();
        groups.entry(key).or_default().push(row);
    }
    let labels: Vec<String> = groups
        .keys()
        .map(|key| {
            other_factors
                .iter()
                .zip(key)
                .map(|(name, v)| format!("{name}={}", v.1))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();

    prepare(path)?;
    let root = BitMapBackend::new(path, (FIGURE_WIDTH, FIGURE_HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let root = root.titled(title, (FONT, 28)).map_err(draw_err)?;
    let n = y_columns.len();
    let (rows, cols) = if n <= 3 { (n, 1) } else { (n.div_ceil(2), 2) };
    let panels = root.split_evenly((rows, cols));

    let x_range = padded_range(&xs);
    for (p, ((_, y_label), y)) in y_columns.iter().zip(&ys).enumerate() {
        let series: Vec<Series<'_>> = groups
            .values()
            .zip(&labels)
            .enumerate()
            .map(|(i, (rows, label))| {
                let mut points: Vec<(f64, f64)> = rows
                    .iter()
                    .map(|&r| (xs[r], y[r]))
                    .filter(|(a, b)| a.is_finite() && b.is_finite())
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    label: label.as_str(),
                    points,
                    color: color(i),
                    markers: true,
                }
            })
            .collect();
        let y_range = padded_range(series.iter().flat_map(|s| s.points.iter().map(|p| &p.1)));
        draw_panel(
            &panels[p],
            None,
            x,
            y_label,
            x_range,
            y_range,
            &series,
            !other_factors.is_empty(),
        )?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// f64 with a total order, for grouping keys.
#[derive(Clone, Copy, Debug)]
struct OrdF64(f64);

impl PartialEq for OrdF64 {
    fn eq(&self, other: &Self) -> bool {
        self.0.total_cmp(&other.0).is_eq()
    }
}
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Generic multi-series line chart (used by reports): series = (label, xs, ys).
///
/// Each series' xs and ys must have the same length; points with a non-finite
/// coordinate are skipped. The legend is drawn when any label is non-empty.
pub fn plot_lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
) -> anyhow::Result<()> {
    line_chart(path, title, x_label, y_label, series, false)
}

/// As [`plot_lines`], with a marker at every point (for summaries of a few levels).
pub fn plot_lines_with_markers(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
) -> anyhow::Result<()> {
    line_chart(path, title, x_label, y_label, series, true)
}

fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
    markers: bool,
) -> anyhow::Result<()> {
    for (label, xs, ys) in series {
        ensure!(
            xs.len() == ys.len(),
            "series {label:?} has {} x values and {} y values",
            xs.len(),
            ys.len()
        );
    }
    prepare(path)?;
    let root = BitMapBackend::new(path, (FIGURE_WIDTH, FIGURE_HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let root = root.titled(title, (FONT, 28)).map_err(draw_err)?;
    let drawn: Vec<Series<'_>> = series
        .iter()
        .enumerate()
        .map(|(i, (label, xs, ys))| Series {
            label: label.as_str(),
            points: finite_points(xs, ys),
            color: color(i),
            markers,
        })
        .collect();
    let x_range = padded_range(drawn.iter().flat_map(|s| s.points.iter().map(|p| &p.0)));
    let y_range = padded_range(drawn.iter().flat_map(|s| s.points.iter().map(|p| &p.1)));
    let legend = series.iter().any(|(l, _, _)| !l.is_empty());
    draw_panel(
        &root, None, x_label, y_label, x_range, y_range, &drawn, legend,
    )?;
    root.present().map_err(draw_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars::prelude::{Column, DataFrame};

    /// Where test figures go: `SLOSH_TEST_FIGURES` (kept for inspection) or a
    /// temporary directory.
    fn out_dir() -> (Option<tempfile::TempDir>, std::path::PathBuf) {
        match std::env::var_os("SLOSH_TEST_FIGURES") {
            Some(d) => {
                std::fs::create_dir_all(&d).unwrap();
                (None, d.into())
            }
            None => {
                let t = tempfile::tempdir().unwrap();
                let p = t.path().to_path_buf();
                (Some(t), p)
            }
        }
    }

    fn assert_png(path: &Path) {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(
            &bytes[..8],
            b"\x89PNG\r\n\x1a\n",
            "{} is not a PNG",
            path.display()
        );
        assert!(
            bytes.len() > 10_000,
            "{} is only {} bytes",
            path.display(),
            bytes.len()
        );
    }

    #[test]
    fn history_figure_is_a_png() {
        let (_keep, dir) = out_dir();
        let t: Vec<f64> = (0..=500).map(|i| i as f64 * 0.02).collect();
        let wave = |a: f64, ph: f64| -> Vec<f64> {
            t.iter().map(|&t| 40.0 + a * (0.8 * t + ph).sin()).collect()
        };
        let (fl, fr, rl, rr) = (
            wave(15.0, 0.0),
            wave(-15.0, 0.0),
            wave(20.0, 0.3),
            wave(-20.0, 0.3),
        );
        let front: Vec<f64> = t.iter().map(|&t| 0.35 * (0.8 * t).sin().abs()).collect();
        let rear: Vec<f64> = t
            .iter()
            .map(|&t| 0.5 * (0.8 * t + 0.3).sin().abs())
            .collect();
        let path = dir.join("history.png");
        plot_history(
            &path,
            "Run 17: double lane change, fill 0.5",
            &t,
            [&fl, &fr, &rl, &rr],
            &front,
            &rear,
        )
        .unwrap();
        assert_png(&path);
        assert!(
            plot_history(
                &dir.join("bad.png"),
                "x",
                &t,
                [&fl, &fr, &rl, &rr[..3]],
                &front,
                &rear
            )
            .is_err()
        );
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
        let df = DataFrame::new(
            n,
            vec![
                Column::new("tank.fill".into(), fill),
                Column::new("maneuver.speed_cov".into(), cov),
                Column::new("lltr_max_mean".into(), mean),
                Column::new("lltr_max_max".into(), max),
            ],
        )
        .unwrap();
        let path = dir.join("summary.png");
        plot_summary(
            &path,
            "LLTR against fill level",
            &df,
            "tank.fill",
            &["maneuver.speed_cov".to_owned()],
            &[
                ("lltr_max_mean", "mean of max LLTR (-)"),
                ("lltr_max_max", "max of max LLTR (-)"),
            ],
        )
        .unwrap();
        assert_png(&path);
        assert!(plot_summary(&path, "x", &df, "nope", &[], &[("lltr_max_mean", "y")]).is_err());
    }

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

    #[test]
    fn line_figure_is_a_png() {
        let (_keep, dir) = out_dir();
        let series: Vec<(String, Vec<f64>, Vec<f64>)> = (1..=3)
            .map(|k| {
                let xs: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
                let ys = xs
                    .iter()
                    .map(|x| (x * k as f64 * 0.5).cos() / k as f64)
                    .collect();
                (format!("mode {k}"), xs, ys)
            })
            .collect();
        let path = dir.join("lines.png");
        plot_lines(
            &path,
            "Convergence of p_exceed",
            "runs (-)",
            "p_exceed (-)",
            &series,
        )
        .unwrap();
        assert_png(&path);
    }
}
