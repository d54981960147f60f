//! The sensitivity figure: Sobol' first-order and total indices (or Morris' mu* and sigma)
//! of each metric with their intervals.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;
use slosh_sampler::analysis::sensitivity::IndexEstimate;

use super::{FONT, color, draw_err, ensure_font};
use slosh_sampler::analysis::morris::MorrisIndices;
use slosh_sampler::analysis::sensitivity::SobolIndices;

/// The half-width drawn for an index: the scramble interval when there is one (the honest one
/// for a scrambled design), else the bootstrap one.
pub(super) fn drawn_interval(e: &IndexEstimate) -> (f64, f64) {
    match &e.scrambles {
        Some(s) => (s.mean, s.conf),
        None => (e.value, e.conf),
    }
}

/// A tick label of a quantity in the metric's own units, of any magnitude.
pub(super) fn tick(v: &f64) -> String {
    if *v == 0.0 || (1e-3..1e4).contains(&v.abs()) {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.2e}")
    }
}

/// What the sensitivity figure draws: the indices of each metric over the factors (the
/// figure's own input, which the analysis fills, so that drawing knows nothing of how the
/// indices were computed).
pub struct SensitivityFigure<'a> {
    /// Factor keys, in the study's order.
    pub factors: &'a [String],
    /// The metrics' names, in the order of `indices`.
    pub metrics: Vec<String>,
    /// Each metric's indices.
    pub indices: FigureIndices<'a>,
    /// Scrambles of a Saltelli design (1 for Morris).
    pub scrambles: u64,
}

/// The indices a [`SensitivityFigure`] draws, one entry per metric.
pub enum FigureIndices<'a> {
    /// Sobol' first-order and total indices.
    Sobol(&'a [SobolIndices]),
    /// Morris' mu* and sigma.
    Morris(&'a [MorrisIndices]),
}

/// Draws the figure of an analysis (see the module docs).
pub fn draw(path: &Path, a: &SensitivityFigure<'_>) -> Result<()> {
    super::write_figure(path, |tmp| draw_to(tmp, a))
}

fn draw_to(path: &Path, a: &SensitivityFigure<'_>) -> Result<()> {
    ensure_font()?;
    let n = a.metrics.len().max(1);
    let height = (360 * n as u32).clamp(500, 2400);
    let root = BitMapBackend::new(path, (1200, height)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let panels = root.split_evenly((n, 1));
    let d = a.factors.len();
    let names = a.factors.to_vec();
    for (p, m) in a.metrics.iter().enumerate() {
        let area = &panels[p];
        match &a.indices {
            FigureIndices::Sobol(all) => {
                let si = &all[p];
                let bars: Vec<[(f64, f64); 2]> = (0..d)
                    .map(|i| [drawn_interval(&si.s1[i]), drawn_interval(&si.st[i])])
                    .collect();
                let (mut lo, mut hi) = (0.0f64, 1.0f64);
                for b in bars.iter().flatten().filter(|b| b.0.is_finite()) {
                    let c = if b.1.is_finite() { b.1 } else { 0.0 };
                    lo = lo.min(b.0 - c);
                    hi = hi.max(b.0 + c);
                }
                let interval = if si.constant {
                    "constant in every run: no variance, the indices are undefined".to_string()
                } else if a.scrambles > 1 {
                    format!("mean and t-interval over {} scrambles", a.scrambles)
                } else {
                    "bootstrap intervals".to_string()
                };
                let mut chart = ChartBuilder::on(area)
                    .margin(12)
                    .caption(format!("Sobol' indices of {m} ({interval})"), (FONT, 22))
                    .x_label_area_size(40)
                    .y_label_area_size(70)
                    .build_cartesian_2d(-0.5f64..(d as f64 - 0.5), lo..hi * 1.05)
                    .map_err(draw_err)?;
                let label = |x: &f64| {
                    let i = x.round();
                    if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < d {
                        names[i as usize].clone()
                    } else {
                        String::new()
                    }
                };
                chart
                    .configure_mesh()
                    .disable_x_mesh()
                    .x_labels(4 * d + 1)
                    .x_label_formatter(&label)
                    .y_desc("index")
                    .label_style((FONT, 16))
                    .axis_desc_style((FONT, 18))
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw()
                    .map_err(draw_err)?;
                for (k, name) in ["S1", "ST"].iter().enumerate() {
                    let c = color(k);
                    let offset = if k == 0 { -0.2 } else { 0.2 };
                    let drawn = chart
                        .draw_series(bars.iter().enumerate().filter_map(|(i, b)| {
                            // An undefined index (a constant metric) has no bar.
                            let x = i as f64 + offset;
                            b[k].0.is_finite().then(|| {
                                Rectangle::new([(x - 0.17, 0.0), (x + 0.17, b[k].0)], c.filled())
                            })
                        }))
                        .map_err(draw_err)?;
                    drawn.label(*name).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 6), (x + 16, y + 6)], c.filled())
                    });
                    chart
                        .draw_series(bars.iter().enumerate().filter_map(|(i, b)| {
                            let (v, h) = b[k];
                            (v.is_finite() && h.is_finite()).then(|| {
                                let x = i as f64 + offset;
                                PathElement::new(
                                    vec![
                                        (x - 0.06, v - h),
                                        (x + 0.06, v - h),
                                        (x, v - h),
                                        (x, v + h),
                                        (x - 0.06, v + h),
                                        (x + 0.06, v + h),
                                    ],
                                    BLACK.stroke_width(2),
                                )
                            })
                        }))
                        .map_err(draw_err)?;
                }
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font((FONT, 16))
                    .draw()
                    .map_err(draw_err)?;
            }
            FigureIndices::Morris(all) => {
                let mi = &all[p];
                let xs: Vec<f64> = mi
                    .factors
                    .iter()
                    .map(|f| f.mu_star + f.mu_star_conf.max(0.0))
                    .chain(mi.factors.iter().map(|f| f.mu_star))
                    .collect();
                let ys: Vec<f64> = mi.factors.iter().map(|f| f.sigma).collect();
                let top = |v: &[f64]| {
                    let m = v
                        .iter()
                        .copied()
                        .filter(|x| x.is_finite())
                        .fold(0.0, f64::max);
                    if m > 0.0 { m * 1.25 } else { 1.0 }
                };
                let mut chart = ChartBuilder::on(area)
                    .margin(12)
                    .caption(format!("Morris screening of {m}"), (FONT, 22))
                    .x_label_area_size(50)
                    .y_label_area_size(90)
                    .build_cartesian_2d(0.0..top(&xs), 0.0..top(&ys))
                    .map_err(draw_err)?;
                chart
                    .configure_mesh()
                    .x_desc("mu* (mean |elementary effect|)")
                    .y_desc("sigma")
                    .x_label_formatter(&tick)
                    .y_label_formatter(&tick)
                    .label_style((FONT, 15))
                    .axis_desc_style((FONT, 18))
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw()
                    .map_err(draw_err)?;
                for (i, f) in mi.factors.iter().enumerate() {
                    let c = color(i);
                    let (x, y) = (f.mu_star, f.sigma);
                    if !(x.is_finite() && y.is_finite()) {
                        continue;
                    }
                    chart
                        .draw_series(std::iter::once(Circle::new((x, y), 6, c.filled())))
                        .map_err(draw_err)?;
                    if f.mu_star_conf.is_finite() {
                        let h = f.mu_star_conf;
                        chart
                            .draw_series(std::iter::once(PathElement::new(
                                vec![(x - h, y), (x + h, y)],
                                c.stroke_width(2),
                            )))
                            .map_err(draw_err)?;
                    }
                    chart
                        .draw_series(std::iter::once(Text::new(
                            names[i].clone(),
                            (x, y),
                            (FONT, 16).into_font(),
                        )))
                        .map_err(draw_err)?;
                }
            }
        }
    }
    root.present().map_err(draw_err)?;
    Ok(())
}
