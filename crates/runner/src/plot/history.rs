//! The time history of one run: suspension forces and LLTR against time.

use std::path::Path;

use anyhow::ensure;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::panel::{Series, draw_panel};
use crate::plot::{
    FIGURE_HEIGHT, FIGURE_WIDTH, FONT, color, draw_err, finite_points, padded_range,
};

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

pub(super) fn draw_history<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    t: &[f64],
    forces: [&[f64]; 4],
    lltr_front: &[f64],
    lltr_rear: &[f64],
) -> anyhow::Result<()> {
    let root = root
        .titled(title, (FONT, crate::plot::title_size(root, title, 28)))
        .map_err(draw_err)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_support::{assert_png, out_dir};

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
}
