//! Plain line charts and stacked line panels, as the paper's report draws them.

use std::path::Path;

use anyhow::ensure;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::panel::{Series, draw_panel};
use crate::plot::{
    FIGURE_HEIGHT, FIGURE_WIDTH, FONT, color, draw_err, finite_points, padded_range,
};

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

pub(super) fn draw_line_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[LinePanel<'_>],
) -> anyhow::Result<()> {
    let root = root
        .titled(title, (FONT, crate::plot::title_size(root, title, 28)))
        .map_err(draw_err)?;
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

pub(super) fn line_chart(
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

pub(super) fn draw_lines<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
    markers: bool,
) -> anyhow::Result<()> {
    let root = root
        .titled(title, (FONT, crate::plot::title_size(root, title, 28)))
        .map_err(draw_err)?;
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
    use crate::plot::test_support::{assert_png, out_dir};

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
