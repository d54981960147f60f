//! Speed dispersion (the paper's Fig. 13): the mean of the per-run maximum LLTR against the
//! speed COV.

#![allow(clippy::needless_range_loop)]

use super::*;
use crate::plot;
use anyhow::Result;
use std::fmt::Write as _;
use std::path::Path;

// Speed COV (Fig. 13)
// ---------------------------------------------------------------------------------------

pub(super) struct CovData {
    /// Per reading: (cov, mean of per-run max LLTR) in COV order.
    pub(super) mean: [Vec<(f64, f64)>; 2],
}

pub(super) fn cov_section(run: &Ran, out: &Path, rep: &mut Report) -> Result<CovData> {
    let st = &run.study;
    let mut body = String::new();
    let _ = writeln!(
        body,
        "Study `{}` ({}): {} speed profile(s) per COV level. \"Mean LLTR\" is read as the mean \
         over the profiles of the per-run max LLTR; the mean over the profiles of the \
         time-mean LLTR (front axle) is shown too.\n",
        st.name,
        run.file.display(),
        st.design.replicates()
    );
    let _ = writeln!(
        body,
        "| reading | speed COV | mean of max LLTR | p95 of max LLTR | largest max LLTR | mean of \
         time-mean LLTR front |\n|---|---|---|---|---|---|"
    );
    let mut mean: [Vec<(f64, f64)>; 2] = [vec![], vec![]];
    let mut figs_md = String::new();
    for k in 0..2 {
        let rows = select(&run.summary, &[(SCALE_KEY, Lv::N(scale_for(k)))])?;
        let covs = f64s(&rows, COV_KEY)?;
        let mut order: Vec<usize> = (0..covs.len()).collect();
        order.sort_by(|a, b| covs[*a].total_cmp(&covs[*b]));
        let col = |c: &str| -> Result<Vec<f64>> {
            let v = f64s(&rows, c)?;
            Ok(order.iter().map(|&i| v[i]).collect())
        };
        let xs: Vec<f64> = order.iter().map(|&i| covs[i] * 100.0).collect();
        let (mm, p95, mx, tm) = (
            col("lltr_max_mean")?,
            col("lltr_max_p95")?,
            col("lltr_max_max")?,
            col("lltr_front_mean_mean")?,
        );
        for i in 0..xs.len() {
            let _ = writeln!(
                body,
                "| {} | {} % | {:.3} | {:.3} | {:.3} | {:.4} |",
                reading_name(k),
                fmt_num(xs[i]),
                mm[i],
                p95[i],
                mx[i],
                tm[i]
            );
        }
        mean[k] = xs
            .iter()
            .map(|x| x / 100.0)
            .zip(mm.iter().copied())
            .collect();
        let file = format!("fig13_cov_{}.png", reading_tag(k));
        plot::plot_lines_with_markers(
            &out.join(&file),
            &format!(
                "Fig. 13, reading {}: LLTR against speed COV (mean {} km/h)",
                reading_name(k),
                fmt_num(st.base.maneuver.mean_speed_kmh.unwrap_or(f64::NAN))
            ),
            "speed COV (%)",
            "LLTR (-)",
            &[
                ("mean of max LLTR".into(), xs.clone(), mm),
                ("95th percentile of max LLTR".into(), xs.clone(), p95),
                ("largest max LLTR".into(), xs.clone(), mx),
                ("mean of time-mean LLTR, front".into(), xs.clone(), tm),
            ],
        )?;
        rep.figures += 1;
        let _ = writeln!(figs_md, "![Fig. 13, reading {}]({file})\n", reading_name(k));
    }
    body += "\n";
    body += &figs_md;
    rep.section("Speed dispersion (Fig. 13)", body);
    Ok(CovData { mean })
}

pub(super) fn interp(points: &[(f64, f64)], x: f64) -> f64 {
    for w in points.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if x >= x0 - 1e-12 && x <= x1 + 1e-12 {
            return if x1 > x0 {
                y0 + (y1 - y0) * (x - x0) / (x1 - x0)
            } else {
                y0
            };
        }
    }
    f64::NAN
}

// ---------------------------------------------------------------------------------------
// The claim table
