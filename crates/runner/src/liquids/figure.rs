//! The report's figure: the peak LLTR against the turn radius at every fill, with the
//! default liquids and with the paper's linear pendulum.

use super::report::Report;
use crate::plot::{LinePanel, plot_line_panels};
use anyhow::Result;
use std::path::Path;

/// Draws `report`'s radius sweep into `path` (PNG).
pub(super) fn draw(report: &Report, path: &Path) -> Result<()> {
    let series = |grid: &[Vec<super::Answer>]| -> Vec<(String, Vec<f64>, Vec<f64>)> {
        report
            .fills
            .iter()
            .zip(grid)
            .map(|(fill, row)| {
                (
                    format!("fill {}", crate::budget::round_sig(*fill)),
                    report.radii.clone(),
                    row.iter().map(|a| a.lltr_max).collect(),
                )
            })
            .collect()
    };
    let mut rigid = series(&report.rigid);
    for s in &mut rigid {
        s.0 = format!("{}, rigid", s.0);
    }
    let chosen = series(&report.grids[0]);
    let paper = series(&report.grids[1]);
    let captions = [
        format!("sloshing: {}", super::VARIANTS[0].name),
        format!("sloshing: {}", super::VARIANTS[1].name),
        "rigid cargo".to_string(),
    ];
    let panels = [
        LinePanel {
            caption: &captions[0],
            x_label: "turn radius (m)",
            y_label: "peak LLTR",
            series: &chosen,
        },
        LinePanel {
            caption: &captions[1],
            x_label: "turn radius (m)",
            y_label: "peak LLTR",
            series: &paper,
        },
        LinePanel {
            caption: &captions[2],
            x_label: "turn radius (m)",
            y_label: "peak LLTR",
            series: &rigid,
        },
    ];
    plot_line_panels(
        path,
        "Braking at 3.5 m/s^2 from 30 km/h in a turn: peak LLTR by radius and fill",
        &panels,
    )
}
