//! Figures drawn with plotters, as PNG or SVG (chosen by the file's extension), with an
//! embedded font.
//!
//! The summary figure of a results folder ([`plot_summary_figure`]) draws, against one
//! factor, the mean of a metric with its 95 % confidence interval (Student's t at n - 1
//! degrees of freedom, from the summary's mean, std and n), the 5-95 % band of the runs and
//! the largest run, and in a second panel P(wheel lift) and the exceedance probability with
//! their Wilson 95 % intervals; [`plot_heatmap`] maps one statistic over two factors.
//!
//! Plotters' `ab_glyph` text backend knows no system fonts, so the crate ships
//! DejaVu Sans (`assets/DejaVuSans.ttf`, licence in `assets/DejaVuSans-LICENSE.txt`)
//! and registers it as the `sans-serif` family before the first figure is drawn:
//! text renders the same on a machine without any fonts installed.

use std::path::Path;
use std::sync::Once;

use anyhow::{Context, anyhow, ensure};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use polars::prelude::{DataFrame, DataType};

use crate::budget::round_sig;
use crate::stats::{Z95, mean_interval, successes, wilson_interval};
use crate::study::Factor;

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

/// The image formats a figure can be written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A bitmap, `FIGURE_WIDTH` x `FIGURE_HEIGHT` pixels.
    Png,
    /// A vector drawing of the same size in SVG user units, for papers.
    Svg,
}

impl Format {
    /// The format a file name asks for by its extension (`.png` or `.svg`, any case).
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(Format::Png),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }
}

pub(crate) fn prepare(path: &Path) -> anyhow::Result<Format> {
    ensure_font()?;
    let format = Format::of(path)
        .with_context(|| format!("figure path {} must end in .png or .svg", path.display()))?;
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
    {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    Ok(format)
}

/// Runs `$body` with `$root` bound to a white drawing area of `$size` on the backend that
/// `$path`'s extension asks for, then presents it.
macro_rules! on_backend {
    ($path:expr, $size:expr, |$root:ident| $body:expr) => {{
        let path: &Path = $path;
        match prepare(path)? {
            Format::Png => {
                let $root = BitMapBackend::new(path, $size).into_drawing_area();
                $root.fill(&WHITE).map_err(draw_err)?;
                $body?;
                $root.present().map_err(draw_err)?;
            }
            Format::Svg => {
                let $root = SVGBackend::new(path, $size).into_drawing_area();
                $root.fill(&WHITE).map_err(draw_err)?;
                $body?;
                $root.present().map_err(draw_err)?;
            }
        }
        anyhow::Ok(())
    }};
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
fn draw_panel<DB: DrawingBackend>(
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
fn place_legend_box(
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

/// Time history like the paper's Fig. 5: top panel the four suspension forces (kN) FL, FR, RL, RR against t (s); bottom panel LLTR front and rear (0..1) against t.
///
/// `forces` are plotted as given and must already be in kN. The LLTR axis spans
/// 0..1, widened if the data leave that interval. All slices must have the length
/// of `t`. PNG or SVG by the extension of `path`.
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
    on_backend!(path, (FIGURE_WIDTH, FIGURE_HEIGHT), |root| draw_history(
        &root, title, t, forces, lltr_front, lltr_rear
    ))
}

fn draw_history<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    t: &[f64],
    forces: [&[f64]; 4],
    lltr_front: &[f64],
    lltr_rear: &[f64],
) -> anyhow::Result<()> {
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
    )
}

/// A numeric column of `df` as f64 values (null → NaN).
pub fn f64_column(df: &DataFrame, name: &str) -> anyhow::Result<Vec<f64>> {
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

/// A factor column of a summary or of run parts as text: a categorical factor's names, or
/// numbers rounded to four significant digits (`0.6`, not `0.6000000000000001`).
pub fn factor_texts(df: &DataFrame, name: &str) -> anyhow::Result<Vec<String>> {
    let c = df
        .column(name)
        .with_context(|| format!("summary has no column {name:?}"))?;
    if c.dtype() == &DataType::String {
        Ok(c.str()?
            .iter()
            .map(|v| v.unwrap_or("null").to_string())
            .collect())
    } else {
        Ok(f64_column(df, name)?.into_iter().map(round_sig).collect())
    }
}

// ----- units and axes -----

/// The unit of a study key (`m` for `maneuver.radius`, `-` for a ratio, `None` for a key
/// that takes names, such as `tank.cargo`, or one this table does not know).
pub fn unit(key: &str) -> Option<&'static str> {
    Some(match key {
        "vehicle.chassis_mass" | "tank.liquid_mass" => "kg",
        "vehicle.chassis_inertia_roll" | "vehicle.chassis_inertia_pitch" => "kg m²",
        "vehicle.chassis_cg_height"
        | "vehicle.track"
        | "vehicle.wheelbase"
        | "tank.diameter"
        | "tank.length"
        | "tank.center_height"
        | "tank.cg_depth"
        | "tank.pendulum_length_roll"
        | "tank.pendulum_length_pitch"
        | "maneuver.radius"
        | "maneuver.correlation_length"
        | "maneuver.lead_in"
        | "maneuver.transition"
        | "maneuver.brake_at" => "m",
        "vehicle.roll_stiffness" | "vehicle.pitch_stiffness" => "N m/rad",
        "vehicle.roll_damping" | "vehicle.pitch_damping" => "N m s/rad",
        "vehicle.gravity" | "maneuver.deceleration" => "m/s²",
        "tank.density" => "kg/m³",
        "vehicle.front_load_share"
        | "vehicle.front_roll_stiffness_share"
        | "tank.fill"
        | "tank.slosh_damping_ratio"
        | "maneuver.speed_cov"
        | "maneuver.v_min_fraction"
        | "maneuver.radius_scale" => "-",
        "solver.dt" | "solver.rk4_max_step" | "maneuver.duration" | "maneuver.brake_at_time" => "s",
        "maneuver.mean_speed" | "maneuver.initial_speed" => "m/s",
        "maneuver.mean_speed_kmh" | "maneuver.initial_speed_kmh" => "km/h",
        _ => return None,
    })
}

/// A study key with its unit, as an axis label: `maneuver.radius (m)`, `tank.fill (-)`.
pub fn key_label(key: &str) -> String {
    match unit(key) {
        Some(u) => format!("{key} ({u})"),
        None => key.to_string(),
    }
}

/// How a factor's values map onto an axis.
#[derive(Debug, Clone, PartialEq)]
pub enum Scale {
    /// Evenly in value.
    Linear,
    /// Evenly in log (levels given with `logspace`).
    Log,
    /// Named levels, one tick each in this order (their design values are the indices).
    Categorical(Vec<String>),
}

/// A factor drawn along an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted key of the factor.
    pub key: String,
    /// Axis title, with the unit.
    pub label: String,
    /// How values map onto the axis.
    pub scale: Scale,
}

impl Axis {
    /// The axis of a study factor: log for `logspace` levels, categorical for names.
    pub fn of(factor: &Factor) -> Axis {
        Axis {
            key: factor.key.clone(),
            label: key_label(&factor.key),
            scale: match (&factor.labels, factor.log_spaced) {
                (Some(l), _) => Scale::Categorical(l.clone()),
                (None, true) => Scale::Log,
                (None, false) => Scale::Linear,
            },
        }
    }

    /// The factor column of `df` in axis values (a categorical level's index; NaN for a
    /// null or an unknown name).
    pub fn values(&self, df: &DataFrame) -> anyhow::Result<Vec<f64>> {
        match &self.scale {
            Scale::Categorical(names) => Ok(factor_texts(df, &self.key)?
                .iter()
                .map(|t| {
                    names
                        .iter()
                        .position(|n| n == t)
                        .map_or(f64::NAN, |i| i as f64)
                })
                .collect()),
            _ => f64_column(df, &self.key),
        }
    }

    /// Where a value lies in the chart's coordinates (its log for a log axis).
    fn place(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Log if v > 0.0 => v.ln(),
            Scale::Log => f64::NAN,
            _ => v,
        }
    }

    /// The chart range over the placed values `placed`, padded.
    fn range(&self, placed: &[f64]) -> (f64, f64) {
        match &self.scale {
            Scale::Categorical(names) => (-0.5, names.len() as f64 - 0.5),
            _ => padded_range(placed),
        }
    }

    /// The coordinate of the axis over `range` (placed values), with its ticks, and the
    /// tick labels in the factor's own values.
    fn coord(&self, range: (f64, f64)) -> (Ticked, TickLabels) {
        let (lo, hi) = range;
        let (ticks, labels): (Vec<f64>, TickLabels) = match &self.scale {
            Scale::Categorical(names) => {
                let names = names.clone();
                (
                    (0..names.len()).map(|i| i as f64).collect(),
                    Box::new(move |v: &f64| {
                        names
                            .get(v.round().max(0.0) as usize)
                            .cloned()
                            .unwrap_or_default()
                    }),
                )
            }
            Scale::Log => (
                log_ticks(lo.exp(), hi.exp())
                    .into_iter()
                    .map(f64::ln)
                    .collect(),
                Box::new(|v: &f64| round_sig(v.exp())),
            ),
            Scale::Linear => {
                let ticks = nice_ticks(lo, hi);
                let decimals = step_decimals(&ticks);
                (
                    ticks,
                    Box::new(move |v: &f64| {
                        let s = format!("{v:.decimals$}");
                        if s.parse::<f64>() == Ok(0.0) {
                            format!("{:.decimals$}", 0.0)
                        } else {
                            s
                        }
                    }),
                )
            }
        };
        let light = match self.scale {
            Scale::Linear => nice_ticks_between(lo, hi, 16),
            Scale::Log => log_light_ticks(lo.exp(), hi.exp())
                .into_iter()
                .map(f64::ln)
                .collect(),
            Scale::Categorical(_) => Vec::new(),
        };
        (Ticked::new(range, ticks, light), labels)
    }

    /// As [`Self::coord`], with a tick at each of `levels` (placed values) on a numeric
    /// axis, labelled to four significant digits: for a grid's cells.
    fn level_coord(&self, range: (f64, f64), levels: &[f64]) -> (Ticked, TickLabels) {
        match self.scale {
            Scale::Categorical(_) => self.coord(range),
            Scale::Log => (
                Ticked::new(range, levels.to_vec(), Vec::new()),
                Box::new(|v: &f64| round_sig(v.exp())),
            ),
            Scale::Linear => (
                Ticked::new(range, levels.to_vec(), Vec::new()),
                Box::new(|v: &f64| round_sig(*v)),
            ),
        }
    }
}

/// The decimals that label evenly spaced ticks exactly (3 for a step of 0.025).
fn step_decimals(ticks: &[f64]) -> usize {
    let step = match ticks {
        [a, b, ..] => (b - a).abs(),
        _ => return 1,
    };
    (0..=8)
        .find(|&d| {
            let scaled = step * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(8)
}

/// The grid lines of a log axis: every integer multiple of the powers of ten in [lo, hi].
fn log_light_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo) {
        return Vec::new();
    }
    let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (d0..=d1)
        .flat_map(|d| (1..10).map(move |m| f64::from(m) * 10f64.powi(d)))
        .filter(|v| *v >= lo && *v <= hi)
        .collect()
}

/// A linear f64 coordinate with ticks of our choosing (bold ones labelled, light ones for
/// the grid), labelled by the chart's formatter.
pub struct Ticked {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ticked {
    fn new((lo, hi): (f64, f64), bold: Vec<f64>, light: Vec<f64>) -> Self {
        Ticked {
            inner: (lo..hi).into(),
            bold,
            light,
        }
    }
}

impl Ranged for Ticked {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }
}

type TickLabels = Box<dyn Fn(&f64) -> String>;

/// About eight round ticks (1, 2, 2.5 or 5 times a power of ten apart) inside [lo, hi].
fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    nice_ticks_between(lo, hi, 8)
}

fn nice_ticks_between(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater)
        || !lo.is_finite()
        || !hi.is_finite()
    {
        return vec![lo];
    }
    let raw = (hi - lo) / target as f64;
    let power = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * power)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * power);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < step * 1e-9 { 0.0 } else { v }
        })
        .collect()
}

/// Ticks of a log axis over [lo, hi] (> 0): 1, 2 and 5 times the powers of ten inside it;
/// every integer multiple when that gives fewer than three, 1, 2, 3 and 5 times when fewer
/// than six, only the powers of ten when more than twelve.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo) {
        return vec![lo];
    }
    let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let with = |mantissas: &[f64]| -> Vec<f64> {
        (d0..=d1)
            .flat_map(|d| mantissas.iter().map(move |m| m * 10f64.powi(d)))
            .filter(|v| *v >= lo * (1.0 - 1e-12) && *v <= hi * (1.0 + 1e-12))
            .collect()
    };
    let ticks = with(&[1.0, 2.0, 5.0]);
    if ticks.len() < 3 {
        with(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
    } else if ticks.len() < 6 {
        with(&[1.0, 2.0, 3.0, 5.0])
    } else if ticks.len() > 12 {
        with(&[1.0])
    } else {
        ticks
    }
}

// ----- the summary figure -----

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
fn band(lower: &[(f64, f64)], upper: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let ok = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut v: Vec<(f64, f64)> = lower.iter().filter(ok).copied().collect();
    v.extend(upper.iter().rev().filter(ok).copied());
    v
}

/// A legend entry: its text and how its glyph is drawn.
#[derive(Clone, Copy)]
enum Glyph {
    Line(RGBColor),
    Dashed(RGBColor),
    Band(RGBColor, f64),
    LineOnBand(RGBColor, f64),
}

fn legend_entry<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<Ticked, RangedCoordf64>>,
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

const GREY: RGBColor = RGBColor(90, 90, 90);
const RUNS_ALPHA: f64 = 0.13;
const CI_ALPHA: f64 = 0.38;
const WILSON_ALPHA: f64 = 0.16;

fn draw_summary<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &SummaryFigure,
) -> anyhow::Result<()> {
    let root = root.titled(&fig.title, (FONT, 26)).map_err(draw_err)?;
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
    } else {
        ["mean, 95 % CI (Student t)", "5-95 % of runs", "largest run"]
    };
    entries.push((mean_text.into(), Glyph::LineOnBand(style, CI_ALPHA)));
    entries.push((runs_text.into(), Glyph::Band(style, RUNS_ALPHA)));
    entries.push((max_text.into(), Glyph::Dashed(style)));
    let (mut chart, legend_pos) = panel_chart(
        &top,
        &fig.x,
        x_range,
        y_range,
        &fig.metric_label,
        &levels,
        &occupied,
        &entries,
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
    draw_legend(&mut chart, legend_pos, entries)?;

    // --- bottom panel: probabilities with Wilson intervals ---
    let wilson = |p: f64, n: u64| {
        if p.is_finite() {
            wilson_interval(successes(p, n), n, Z95)
        } else {
            None
        }
    };
    let mut occupied: Vec<Vec<(f64, f64)>> = Vec::new();
    for (i, l) in fig.lines.iter().enumerate() {
        for f in [
            (&|c: &CellStats| c.p_wheel_lift) as &dyn Fn(&CellStats) -> f64,
            &|c: &CellStats| c.p_exceed,
            &|c: &CellStats| wilson(c.p_wheel_lift, c.n).map_or(f64::NAN, |w| w.1),
            &|c: &CellStats| wilson(c.p_exceed, c.n).map_or(f64::NAN, |w| w.1),
            &|c: &CellStats| wilson(c.p_wheel_lift, c.n).map_or(f64::NAN, |w| w.0),
            &|c: &CellStats| wilson(c.p_exceed, c.n).map_or(f64::NAN, |w| w.0),
        ] {
            occupied.push(placed(l, i, f));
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
    let entries = vec![
        (lift_text, Glyph::LineOnBand(style, WILSON_ALPHA)),
        (exceed_text, Glyph::Dashed(style)),
    ];
    let (mut chart, legend_pos) = panel_chart(
        &bottom,
        &fig.x,
        x_range,
        (-0.02, 1.02),
        "probability (-)",
        &levels,
        &occupied,
        &entries,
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
    draw_legend(&mut chart, legend_pos, entries)?;
    Ok(())
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Ticked, RangedCoordf64>>;

/// A panel's chart with its mesh drawn, and where its legend goes (the y range stretched
/// when no corner is free).
#[allow(clippy::too_many_arguments)]
fn panel_chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    x: &Axis,
    x_range: (f64, f64),
    y_range: (f64, f64),
    y_label: &str,
    levels: &[f64],
    occupied: &[Vec<(f64, f64)>],
    entries: &[(String, Glyph)],
) -> anyhow::Result<(Chart<'a, DB>, SeriesLabelPosition)> {
    let (w, h) = area.dim_in_pixel();
    let plot_px = (w.saturating_sub(90 + 24), h.saturating_sub(55 + 24));
    let chars = entries
        .iter()
        .map(|e| e.0.chars().count())
        .max()
        .unwrap_or(0);
    let (legend_pos, y_range) =
        place_legend_box(occupied, entries.len(), chars, x_range, y_range, plot_px);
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
    Ok((chart, legend_pos))
}

fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    pos: SeriesLabelPosition,
    entries: Vec<(String, Glyph)>,
) -> anyhow::Result<()> {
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

// ----- the heat map -----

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
const VIRIDIS: [(u8, u8, u8); 9] = [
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
fn viridis(t: f64) -> RGBColor {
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
fn cell_edges(levels: &[f64]) -> Vec<f64> {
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

fn distinct_sorted(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.filter(|v| v.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

fn draw_heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &Heatmap,
) -> anyhow::Result<()> {
    let root = root.titled(&map.title, (FONT, 26)).map_err(draw_err)?;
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

/// One panel of [`plot_line_panels`]: its caption, axis labels and series
/// (label, xs, ys).
pub struct LinePanel<'a> {
    /// Caption above the panel.
    pub caption: &'a str,
    /// Label of the x axis.
    pub x_label: &'a str,
    /// Label of the y axis.
    pub y_label: &'a str,
    /// The series, as for [`plot_lines`].
    pub series: &'a [(String, Vec<f64>, Vec<f64>)],
}

/// As [`plot_lines`], in panels stacked top to bottom under one title.
pub fn plot_line_panels(path: &Path, title: &str, panels: &[LinePanel<'_>]) -> anyhow::Result<()> {
    ensure!(
        !panels.is_empty(),
        "a figure of panels needs at least one panel"
    );
    for p in panels {
        for (label, xs, ys) in p.series {
            ensure!(
                xs.len() == ys.len(),
                "series {label:?} has {} x values and {} y values",
                xs.len(),
                ys.len()
            );
        }
    }
    on_backend!(
        path,
        (FIGURE_WIDTH, FIGURE_HEIGHT),
        |root| draw_line_panels(&root, title, panels)
    )
}

fn draw_line_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[LinePanel<'_>],
) -> anyhow::Result<()> {
    let root = root.titled(title, (FONT, 28)).map_err(draw_err)?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, p) in areas.iter().zip(panels) {
        let drawn: Vec<Series<'_>> = p
            .series
            .iter()
            .enumerate()
            .map(|(i, (label, xs, ys))| Series {
                label: label.as_str(),
                points: finite_points(xs, ys),
                color: color(i),
                markers: false,
            })
            .collect();
        let x_range = padded_range(drawn.iter().flat_map(|s| s.points.iter().map(|p| &p.0)));
        let y_range = padded_range(drawn.iter().flat_map(|s| s.points.iter().map(|p| &p.1)));
        let legend = p.series.iter().any(|(l, _, _)| !l.is_empty());
        draw_panel(
            area,
            Some(p.caption),
            p.x_label,
            p.y_label,
            x_range,
            y_range,
            &drawn,
            legend,
        )?;
    }
    Ok(())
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
    on_backend!(path, (FIGURE_WIDTH, FIGURE_HEIGHT), |root| draw_lines(
        &root, title, x_label, y_label, series, markers
    ))
}

fn draw_lines<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
    markers: bool,
) -> anyhow::Result<()> {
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
    )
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

    #[test]
    fn ticks_are_round_and_labelled_exactly() {
        assert_eq!(
            log_ticks(25.0, 500.0),
            [30.0, 50.0, 100.0, 200.0, 300.0, 500.0]
        );
        assert_eq!(
            log_ticks(1.0, 1000.0),
            [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0]
        );
        assert_eq!(log_ticks(1e-3, 1e6).len(), 10);
        assert_eq!(
            nice_ticks(0.0, 0.15),
            [0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14]
        );
        assert_eq!(step_decimals(&[0.0, 0.025]), 3);
        assert_eq!(step_decimals(&[100.0, 200.0]), 0);
        assert_eq!(unit("maneuver.radius"), Some("m"));
        assert_eq!(key_label("tank.cargo"), "tank.cargo");
        assert_eq!(Format::of(Path::new("a/b.SVG")), Some(Format::Svg));
        assert_eq!(Format::of(Path::new("a/b.pdf")), None);
    }

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(cell_edges(&[1.0, 2.0, 4.0]), [0.5, 1.5, 3.0, 5.0]);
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

    #[test]
    fn line_panels_figure_is_a_png() {
        let (_keep, dir) = out_dir();
        let xs: Vec<f64> = (0..50).map(|i| 0.05 + i as f64 * 0.018).collect();
        let top = vec![(
            "a".to_owned(),
            xs.clone(),
            xs.iter().map(|x| 1.0 - x).collect(),
        )];
        let bottom = vec![(
            "b".to_owned(),
            xs.clone(),
            xs.iter().map(|x| x.sqrt()).collect(),
        )];
        let panel = |caption, series| LinePanel {
            caption,
            x_label: "fill (-)",
            y_label: "y (-)",
            series,
        };
        let path = dir.join("panels.png");
        plot_line_panels(
            &path,
            "Two panels",
            &[panel("top", &top), panel("bottom", &bottom)],
        )
        .unwrap();
        assert_png(&path);
        let bad = vec![("c".to_owned(), xs.clone(), vec![1.0])];
        assert!(plot_line_panels(&dir.join("bad.png"), "x", &[panel("bad", &bad)]).is_err());
        assert!(plot_line_panels(&dir.join("none.png"), "x", &[]).is_err());
    }
}
