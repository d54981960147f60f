//! The roll-over envelope of a steady-state study: the static rollover threshold against a
//! factor, one line per level of another, sloshing (solid) and rigid (dashed), beside the
//! thresholds regulators set for heavy vehicles and tank trucks (0.35 g and 0.40 g).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use plotters::coord::types::RangedCoordf64;

use crate::plot::panel::free_corner;
use crate::plot::{FIGURE_HEIGHT, FIGURE_WIDTH, FONT, color, draw_err, padded_range};

/// The regulators' minimum static rollover thresholds drawn for reference, g.
pub const REFERENCE_THRESHOLDS: [(f64, &str); 2] = [
    (0.35, "0.35 g (heavy vehicles)"),
    (0.40, "0.40 g (tank trucks)"),
];

/// One level's line: its label and points `(x, sloshing, rigid)`.
#[derive(Debug, Clone)]
pub struct EnvelopeLine {
    /// The level, as the legend shows it.
    pub label: String,
    /// `(x, SRT sloshing, SRT rigid)`, g.
    pub points: Vec<(f64, f64, f64)>,
}

/// An envelope figure.
#[derive(Debug, Clone)]
pub struct Envelope {
    /// Figure title.
    pub title: String,
    /// The x axis' title (with its unit).
    pub x_label: String,
    /// The lines.
    pub lines: Vec<EnvelopeLine>,
}

/// Draws the figure to `path` (PNG or SVG by its extension).
pub fn plot_envelope(path: &Path, fig: &Envelope) -> anyhow::Result<()> {
    anyhow::ensure!(
        fig.lines.iter().any(|l| !l.points.is_empty()),
        "no cell to draw"
    );
    on_backend!(path, (FIGURE_WIDTH, FIGURE_HEIGHT), |root| draw_envelope(
        &root, fig
    ))
}

/// A legend entry's glyph, drawn at a point of the legend.
type Glyph<DB> = Box<dyn Fn((i32, i32)) -> DynElement<'static, DB, (i32, i32)>>;

const SLOSHING_TEXT: &str = "sloshing (solid)";
const RIGID_TEXT: &str = "rigid, the liquid frozen (dashed)";

/// The legend of an envelope figure at `pos` of `chart`: the references, the line styles
/// once, then a colour per level.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    fig: &Envelope,
    pos: SeriesLabelPosition,
) -> anyhow::Result<()> {
    let grey = RGBColor(110, 110, 110);
    let mut entry = |label: &str, glyph: Glyph<DB>| -> anyhow::Result<()> {
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(draw_err)?
            .label(label)
            .legend(glyph);
        Ok(())
    };
    for (k, (_, label)) in REFERENCE_THRESHOLDS.iter().enumerate() {
        let style = grey.stroke_width(if k == 0 { 1 } else { 2 });
        entry(
            label,
            Box::new(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style).into_dyn()),
        )?;
    }
    entry(
        SLOSHING_TEXT,
        Box::new(|(x, y)| {
            PathElement::new([(x, y), (x + 24, y)], BLACK.stroke_width(3)).into_dyn()
        }),
    )?;
    entry(
        RIGID_TEXT,
        Box::new(|(x, y)| PathElement::new([(x, y), (x + 8, y)], BLACK.stroke_width(2)).into_dyn()),
    )?;
    for (i, line) in fig.lines.iter().enumerate() {
        let c = color(i);
        entry(
            &line.label,
            Box::new(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 24, y + 5)], c.filled()).into_dyn()
            }),
        )?;
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(pos)
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

fn draw_envelope<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Envelope,
) -> anyhow::Result<()> {
    let root = root
        .titled(
            &fig.title,
            (FONT, crate::plot::title_size(root, &fig.title, 24)),
        )
        .map_err(draw_err)?;
    let xs: Vec<f64> = fig
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.0))
        .filter(|x| x.is_finite())
        .collect();
    let mut ys: Vec<f64> = fig
        .lines
        .iter()
        .flat_map(|l| l.points.iter().flat_map(|p| [p.1, p.2]))
        .filter(|y| y.is_finite())
        .collect();
    ys.extend(REFERENCE_THRESHOLDS.iter().map(|r| r.0));
    let x_range = padded_range(&xs);
    let y_range = padded_range(&ys);
    let grey = RGBColor(110, 110, 110);
    // The legend in a corner the lines leave free, else beside the plot: the y axis fits
    // the thresholds and the references, not the legend.
    let mut occupied: Vec<Vec<(f64, f64)>> = REFERENCE_THRESHOLDS
        .iter()
        .map(|(level, _)| vec![(x_range.0, *level), (x_range.1, *level)])
        .collect();
    for line in &fig.lines {
        occupied.push(line.points.iter().map(|p| (p.0, p.1)).collect());
        occupied.push(line.points.iter().map(|p| (p.0, p.2)).collect());
    }
    let labels: Vec<&str> = REFERENCE_THRESHOLDS
        .iter()
        .map(|r| r.1)
        .chain([SLOSHING_TEXT, RIGID_TEXT])
        .chain(fig.lines.iter().map(|l| l.label.as_str()))
        .collect();
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    let (w, h) = root.dim_in_pixel();
    let plot_px = (w.saturating_sub(80 + 40), h.saturating_sub(50 + 40));
    let corner = free_corner(&occupied, labels.len(), chars, x_range, y_range, plot_px);
    let side_px = match corner {
        Some(_) => 0,
        None => (chars as u32 * 8 + 70).min(w / 3),
    };
    let (plot_area, side) = root.split_horizontally(w - side_px);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(fig.x_label.as_str())
        .y_desc("static rollover threshold (g)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .draw()
        .map_err(draw_err)?;
    for (k, (level, _)) in REFERENCE_THRESHOLDS.iter().enumerate() {
        let style = grey.stroke_width(if k == 0 { 1 } else { 2 });
        chart
            .draw_series(DashedLineSeries::new(
                [(x_range.0, *level), (x_range.1, *level)],
                8,
                6,
                style,
            ))
            .map_err(draw_err)?;
    }
    for (i, line) in fig.lines.iter().enumerate() {
        let c = color(i);
        let sloshing: Vec<(f64, f64)> = line.points.iter().map(|p| (p.0, p.1)).collect();
        let rigid: Vec<(f64, f64)> = line.points.iter().map(|p| (p.0, p.2)).collect();
        chart
            .draw_series(LineSeries::new(sloshing.clone(), c.stroke_width(3)))
            .map_err(draw_err)?;
        chart
            .draw_series(sloshing.iter().map(|p| Circle::new(*p, 4, c.filled())))
            .map_err(draw_err)?;
        chart
            .draw_series(DashedLineSeries::new(rigid, 10, 5, c.stroke_width(2)))
            .map_err(draw_err)?;
    }
    match corner {
        Some(pos) => legend(&mut chart, fig, pos)?,
        None => {
            // An empty chart on the strip beside the plot carries the legend.
            let mut beside = ChartBuilder::on(&side)
                .margin(20)
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)
                .map_err(draw_err)?;
            legend(&mut beside, fig, SeriesLabelPosition::UpperLeft)?;
        }
    }
    Ok(())
}
