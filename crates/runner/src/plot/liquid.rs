//! The liquid of a tank at a tilt: the section (looking forward, through the middle of each
//! compartment) and the side view (at the tank's centre plane), the liquid shaded, its free
//! surface and its centre of gravity marked.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::plot::{FIGURE_HEIGHT, FIGURE_WIDTH, FONT, color, draw_err};
use slosh_core::geometry::SectionShape;

/// One compartment's liquid as drawn.
#[derive(Debug, Clone)]
pub struct DrawnCompartment {
    /// Centre along the tank axis from the tank's centre, m.
    pub x: f64,
    /// Compartment length, m.
    pub length: f64,
    /// Free-surface offset `z0` above the compartment's centre on the axis, m.
    pub surface_offset: f64,
    /// The liquid's centre of gravity relative to the compartment's centre, m (`None` when
    /// the compartment is empty).
    pub centroid: Option<[f64; 3]>,
}

/// A tank's liquid at free-surface angles `(alpha, beta)` relative to the tank.
#[derive(Debug, Clone)]
pub struct LiquidFigure {
    /// Figure title.
    pub title: String,
    /// The section.
    pub section: SectionShape,
    /// Surface angles, rad.
    pub alpha: f64,
    /// Surface angles, rad.
    pub beta: f64,
    /// The compartments, from the front.
    pub compartments: Vec<DrawnCompartment>,
}

/// The section's outline, counter-clockwise, as a polygon of `(y, z)` points.
fn outline(section: SectionShape) -> Vec<(f64, f64)> {
    let (w, h) = section.size();
    match section {
        SectionShape::Rectangle { .. } => vec![
            (-w / 2.0, -h / 2.0),
            (w / 2.0, -h / 2.0),
            (w / 2.0, h / 2.0),
            (-w / 2.0, h / 2.0),
        ],
        _ => (0..360)
            .map(|k| {
                let t = 2.0 * std::f64::consts::PI * k as f64 / 360.0;
                (w / 2.0 * t.cos(), h / 2.0 * t.sin())
            })
            .collect(),
    }
}

/// The part of a convex polygon where `below(p) >= 0` (Sutherland–Hodgman with one plane).
fn clip(polygon: &[(f64, f64)], below: impl Fn((f64, f64)) -> f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let (fa, fb) = (below(a), below(b));
        if fa >= 0.0 {
            out.push(a);
        }
        if (fa >= 0.0) != (fb >= 0.0) {
            let t = fa / (fa - fb);
            out.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
        }
    }
    out
}

/// The ranges that show `x` and `y` at the same scale (m per pixel) in an area of `pixels`
/// (the plotting area, without its labels), each centred on its data.
fn equal_scale(x: (f64, f64), y: (f64, f64), pixels: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (pw, ph) = (f64::from(pixels.0.max(1)), f64::from(pixels.1.max(1)));
    let scale = ((x.1 - x.0) / pw).max((y.1 - y.0) / ph);
    let widen = |(a, b): (f64, f64), px: f64| {
        let half = 0.5 * scale * px;
        let mid = 0.5 * (a + b);
        (mid - half, mid + half)
    };
    (widen(x, pw), widen(y, ph))
}

/// Label areas and margin of both panels, px.
const LEFT: u32 = 60;
const BOTTOM: u32 = 45;
const MARGIN: u32 = 16;
const CAPTION: u32 = 30;

fn plotting_pixels<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> (u32, u32) {
    let (w, h) = area.dim_in_pixel();
    (
        w.saturating_sub(LEFT + 2 * MARGIN),
        h.saturating_sub(BOTTOM + 2 * MARGIN + CAPTION),
    )
}

/// Draws the figure to `path` (PNG or SVG by its extension).
pub fn plot_liquid(path: &Path, fig: &LiquidFigure) -> anyhow::Result<()> {
    on_backend!(path, (FIGURE_WIDTH, FIGURE_HEIGHT), |root| draw_liquid(
        &root, fig
    ))
}

fn draw_liquid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &LiquidFigure,
) -> anyhow::Result<()> {
    let title = format!(
        "{}; free surface at alpha = {:.3} rad, beta = {:.3} rad",
        fig.title, fig.alpha, fig.beta
    );
    let root = root
        .titled(&title, (FONT, crate::plot::title_size(root, &title, 24)))
        .map_err(draw_err)?;
    let (w, h) = fig.section.size();
    let (section_area, side_area) = root.split_horizontally(FIGURE_WIDTH * 2 / 5);
    let water = RGBColor(70, 130, 200);
    // One compartment in water's colour; several each in its own.
    let shade = |i: usize| {
        if fig.compartments.len() == 1 {
            water
        } else {
            color(i)
        }
    };
    let (ta, tb) = (fig.alpha.tan(), fig.beta.tan());
    let shell = outline(fig.section);
    let length: f64 = fig.compartments.iter().map(|c| c.length).sum();

    // The section, through each compartment's middle (x = x_i): the liquid below its line.
    let pad = 0.12 * w.max(h);
    let (xr, zr) = equal_scale(
        (-w / 2.0 - pad, w / 2.0 + pad),
        (-h / 2.0 - pad, h / 2.0 + pad),
        plotting_pixels(&section_area),
    );
    let mut chart = view(
        &section_area,
        "section at each compartment's middle",
        "y (m)",
        (xr, zr),
    )?;
    for (i, c) in fig.compartments.iter().enumerate() {
        // The middle slice's line: z = z0 + y tan(alpha).
        let liquid = clip(&shell, |(y, z)| c.surface_offset + y * ta - z);
        let shade = shade(i);
        if liquid.len() >= 3 {
            chart
                .draw_series(std::iter::once(Polygon::new(liquid, shade.mix(0.35))))
                .map_err(draw_err)?;
        }
        if let Some(cg) = c.centroid {
            chart
                .draw_series(std::iter::once(Cross::new(
                    (cg[1], cg[2]),
                    8,
                    shade.stroke_width(3),
                )))
                .map_err(draw_err)?;
        }
    }
    let mut closed = shell.clone();
    closed.push(shell[0]);
    chart
        .draw_series(std::iter::once(PathElement::new(
            closed,
            BLACK.stroke_width(2),
        )))
        .map_err(draw_err)?;

    // The side view at y = 0, every compartment between its bulkheads.
    let pad_x = 0.05 * length;
    let (xr, zr) = equal_scale(
        (-length / 2.0 - pad_x, length / 2.0 + pad_x),
        (-h / 2.0 - pad, h / 2.0 + pad),
        plotting_pixels(&side_area),
    );
    let mut chart = view(
        &side_area,
        "side view at the centre plane, the front to the right",
        "x along the tank (m)",
        (xr, zr),
    )?;
    for (i, c) in fig.compartments.iter().enumerate() {
        let (x0, x1) = (c.x - c.length / 2.0, c.x + c.length / 2.0);
        let boxed = [(x0, -h / 2.0), (x1, -h / 2.0), (x1, h / 2.0), (x0, h / 2.0)];
        let liquid = clip(&boxed, |(x, z)| c.surface_offset + (x - c.x) * tb - z);
        let shade = shade(i);
        if liquid.len() >= 3 {
            chart
                .draw_series(std::iter::once(Polygon::new(liquid, shade.mix(0.35))))
                .map_err(draw_err)?;
        }
        let mut walls = boxed.to_vec();
        walls.push(boxed[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(
                walls,
                BLACK.stroke_width(2),
            )))
            .map_err(draw_err)?;
        if let Some(cg) = c.centroid {
            chart
                .draw_series(std::iter::once(Cross::new(
                    (c.x + cg[0], cg[2]),
                    8,
                    shade.stroke_width(3),
                )))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// A panel of the figure with equal scales: its caption, the horizontal axis' title and the
/// ranges, z up.
fn view<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    x_desc: &str,
    (xr, zr): ((f64, f64), (f64, f64)),
) -> anyhow::Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 18))
        .margin(MARGIN)
        .x_label_area_size(BOTTOM)
        .y_label_area_size(LEFT)
        .build_cartesian_2d(xr.0..xr.1, zr.0..zr.1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("z above the tank axis (m)")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .draw()
        .map_err(draw_err)?;
    Ok(chart)
}
