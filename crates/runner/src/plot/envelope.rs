//! The roll-over envelope of a steady-state study: the static rollover threshold against a
//! factor, one line per level of another, sloshing (solid) and rigid (dashed), beside the
//! thresholds regulators set for heavy vehicles and tank trucks (0.35 g and 0.40 g).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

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

fn draw_envelope<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Envelope,
) -> anyhow::Result<()> {
    let root = root
        .titled(
            &fig.title,
            (FONT, crate::plot::title_size(&root, &fig.title, 24)),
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
    let (y_lo, y_hi) = padded_range(&ys);
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.0..x_range.1, y_lo.min(0.0).max(y_lo - 0.05)..y_hi)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(fig.x_label.as_str())
        .y_desc("static rollover threshold (g)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .draw()
        .map_err(draw_err)?;
    let grey = RGBColor(110, 110, 110);
    for (k, (level, label)) in REFERENCE_THRESHOLDS.iter().enumerate() {
        let style = grey.stroke_width(if k == 0 { 1 } else { 2 });
        chart
            .draw_series(DashedLineSeries::new(
                [(x_range.0, *level), (x_range.1, *level)],
                8,
                6,
                style,
            ))
            .map_err(draw_err)?
            .label(*label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
    }
    // The line styles once, then a colour per level.
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(draw_err)?
        .label("sloshing (solid)")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], BLACK.stroke_width(3)));
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(draw_err)?
        .label("rigid, the liquid frozen (dashed)")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 8, y)], BLACK.stroke_width(2)));
    for (i, line) in fig.lines.iter().enumerate() {
        let c = color(i);
        let sloshing: Vec<(f64, f64)> = line.points.iter().map(|p| (p.0, p.1)).collect();
        let rigid: Vec<(f64, f64)> = line.points.iter().map(|p| (p.0, p.2)).collect();
        chart
            .draw_series(LineSeries::new(sloshing.clone(), c.stroke_width(3)))
            .map_err(draw_err)?
            .label(line.label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 24, y + 5)], c.filled()));
        chart
            .draw_series(sloshing.iter().map(|p| Circle::new(*p, 4, c.filled())))
            .map_err(draw_err)?;
        chart
            .draw_series(DashedLineSeries::new(rigid, 10, 5, c.stroke_width(2)))
            .map_err(draw_err)?;
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerLeft)
        .draw()
        .map_err(draw_err)?;
    Ok(())
}
