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
//!
//! One module per figure kind, over the shared pieces here (the font, the palette, output
//! formats) and in [`axes`] (units, scales, ticks) and `panel` (a panel of lines with its
//! legend):
//!
//! * [`summary`]: lines with bands, the summary figure of a results folder;
//! * [`envelope`]: a steady-state study's static rollover thresholds against a factor;
//! * [`heatmap`]: one statistic over two factors;
//! * [`history`]: the time history of one run;
//! * [`liquid`]: a tank's liquid at a tilt, in section and side view;
//! * [`lines`]: plain line charts and stacked line panels (the paper's report);
//! * [`sensitivity`]: Sobol' and Morris indices with their intervals;
//! * [`tail`]: the tail curve and estimate of a subset study.

use std::path::Path;
use std::sync::Once;

use anyhow::{Context, anyhow, ensure};
use plotters::prelude::*;
use polars::prelude::{DataFrame, DataType};

use crate::budget::round_sig;

/// Width of every figure (px).
pub const FIGURE_WIDTH: u32 = 1200;
/// Height of every figure (px).
pub const FIGURE_HEIGHT: u32 = 800;

/// The font family of every figure (registered by `ensure_font`).
pub(crate) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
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

/// The font size (px) at which `title` fits the width of `root` with a margin: `preferred`,
/// or smaller for a long title (a title built from a study's factors and levels can be long),
/// but not below 12 px.
pub(crate) fn title_size<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    preferred: u32,
) -> u32 {
    let (w, _) = root.dim_in_pixel();
    let mut size = preferred;
    while size > 12 {
        match root.estimate_text_size(title, &(FONT, size).into_text_style(root)) {
            Ok((tw, _)) if tw + 24 > w => size -= 1,
            _ => break,
        }
    }
    size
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

/// Writes a figure ([`crate::atomic::replace_by_path`]): `draw` draws it into a new temporary
/// file beside `path` (hidden, with `path`'s extension, which picks the encoder), which is
/// then synced and renamed over `path`. A
/// figure is so never written through a link planted at its name (the rename replaces the
/// link), and a drawing that fails leaves what was at `path` as it was. A folder the
/// temporary file cannot be created in is the user's to fix (exit code 2).
pub(crate) fn write_figure(
    path: &Path,
    draw: impl FnOnce(&Path) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let folder = crate::atomic::parent_dir(path);
    crate::atomic::replace_by_path(
        path,
        |e| {
            crate::error::UsageError(format!(
                "{}: cannot write a figure into {}: {e}",
                path.display(),
                folder.display()
            ))
            .into()
        },
        draw,
    )
}

/// Runs `$body` with `$root` bound to a white drawing area of `$size` on the backend that
/// `$path`'s extension asks for, then presents it (through [`write_figure`]).
macro_rules! on_backend {
    ($path:expr, $size:expr, |$root:ident| $body:expr) => {{
        let path: &Path = $path;
        let format = $crate::plot::prepare(path)?;
        $crate::plot::write_figure(path, |tmp: &Path| {
            match format {
                $crate::plot::Format::Png => {
                    let $root = BitMapBackend::new(tmp, $size).into_drawing_area();
                    $root.fill(&WHITE).map_err($crate::plot::draw_err)?;
                    $body?;
                    $root.present().map_err($crate::plot::draw_err)?;
                }
                $crate::plot::Format::Svg => {
                    let $root = SVGBackend::new(tmp, $size).into_drawing_area();
                    $root.fill(&WHITE).map_err($crate::plot::draw_err)?;
                    $body?;
                    $root.present().map_err($crate::plot::draw_err)?;
                }
            }
            anyhow::Ok(())
        })
    }};
}

pub mod axes;
pub mod envelope;
pub mod heatmap;
pub mod history;
pub mod lines;
pub mod liquid;
mod panel;
pub mod sensitivity;
pub mod summary;
pub mod tail;

pub use axes::{Axis, Scale, Ticked, key_label, unit};
pub use heatmap::{Heatmap, plot_heatmap};
pub use history::plot_history;
pub use lines::{LinePanel, plot_line_panels, plot_lines, plot_lines_with_markers};
pub use summary::{CellStats, Line, SummaryFigure, plot_summary_figure, summary_lines};

/// A count with its noun, as a person writes it: `1 compartment`, `3 compartments`
/// (`noun` is the singular; its plural adds an `s`).
pub fn counted(n: u64, noun: &str) -> String {
    format!("{n} {noun}{}", if n == 1 { "" } else { "s" })
}

/// A tank's compartments and fills for a title: `1 compartment, fill 0.5`,
/// `3 compartments, fills 0.5, 0.7, 0.9`.
pub fn compartments_text(fills: &[f64]) -> String {
    format!(
        "{}, {} {}",
        counted(fills.len() as u64, "compartment"),
        if fills.len() == 1 { "fill" } else { "fills" },
        fills
            .iter()
            .map(|f| f.to_string())
            .collect::<Vec<_>>()
            .join(", ")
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

#[cfg(test)]
pub(crate) mod test_support {
    use std::path::Path;

    /// Where test figures go: `SLOSH_TEST_FIGURES` (kept for inspection) or a
    /// temporary directory.
    pub(crate) fn out_dir() -> (Option<tempfile::TempDir>, std::path::PathBuf) {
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

    pub(crate) fn assert_png(path: &Path) {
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
}
