//! The winding road (the paper's Figs. 10-12) at the paper's three speed COVs.

#![allow(clippy::needless_range_loop)]

use super::*;
use crate::results;
use anyhow::{Result, bail};
use std::fmt::Write as _;
use std::path::Path;

// ---------------------------------------------------------------------------------------

/// Per reading, per paper COV: (mean, p05, p95, max) of the per-run max LLTR.
pub(super) struct WindingData {
    pub(super) stats: [[[f64; 4]; 3]; 2],
    /// Per reading, per paper COV: fraction of runs that lift a wheel.
    pub(super) lift: [[f64; 3]; 2],
}

pub(super) const SCALE_KEY: &str = "maneuver.radius_scale";
pub(super) const COV_KEY: &str = "maneuver.speed_cov";

pub(super) fn scale_for(k: usize) -> f64 {
    if k == 0 { 1.0 } else { READING_B_SCALE }
}

pub(super) fn winding_section(run: &Ran, out: &Path, rep: &mut Report) -> Result<WindingData> {
    let st = &run.study;
    let mut stats = [[[0.0; 4]; 3]; 2];
    let mut lift = [[0.0; 3]; 2];
    let mut body = String::new();
    let _ = writeln!(
        body,
        "Study `{}` ({}): the 583 m road `{}` at a mean of {} km/h, {} speed profile(s) per \
         cell. Statistics of the per-run max LLTR (the larger axle over the whole road); the \
         history shown is the replicate whose max LLTR is the median of its cell.\n",
        st.name,
        run.file.display(),
        st.base.maneuver.road.as_deref().unwrap_or("paper-583m"),
        fmt_num(st.base.maneuver.mean_speed_kmh.unwrap_or(f64::NAN)),
        st.design.replicates()
    );
    let _ = writeln!(
        body,
        "| reading | speed COV | runs | mean | p05 | p50 | p95 | max | P(wheel lift) | measured \
         speed COV (mean) |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    let figs = ["10", "11", "12"];
    let mut figs_md = String::new();
    for k in 0..2 {
        for (j, &cov) in PAPER_COVS.iter().enumerate() {
            let by = [(COV_KEY, Lv::N(cov)), (SCALE_KEY, Lv::N(scale_for(k)))];
            let g = |c: &str| one(&run.summary, &by, c);
            let s = [
                g("lltr_max_mean")?,
                g("lltr_max_p05")?,
                g("lltr_max_p95")?,
                g("lltr_max_max")?,
            ];
            stats[k][j] = s;
            lift[k][j] = g("p_wheel_lift")?;
            let rows = select(&run.runs, &by)?;
            let ok = strs(&rows, "status")?;
            let lm = f64s(&rows, "lltr_max")?;
            let idx = f64s(&rows, "run")?;
            let cv = f64s(&rows, "speed_cov")?;
            let mut good: Vec<(f64, f64)> = lm
                .iter()
                .zip(&idx)
                .zip(&ok)
                .filter(|(_, s)| s.as_str() == results::STATUS_OK)
                .map(|((l, i), _)| (*l, *i))
                .collect();
            good.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let cv_mean = cv.iter().sum::<f64>() / cv.len().max(1) as f64;
            let _ = writeln!(
                body,
                "| {} | {} % | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} % |",
                reading_name(k),
                fmt_num(cov * 100.0),
                g("n")?,
                s[0],
                s[1],
                g("lltr_max_p50")?,
                s[2],
                s[3],
                g("p_wheel_lift")?,
                cv_mean * 100.0
            );
            let Some(&(_, median_run)) = good.get(good.len() / 2) else {
                bail!("{}: no successful run at COV {cov}", st.name);
            };
            let tr = simulate_run(st, median_run as u64)?;
            let file = format!(
                "fig{}_winding_cov{}_{}.png",
                figs[j],
                fmt_num(cov * 100.0),
                reading_tag(k)
            );
            draw_history(
                out,
                &file,
                &format!(
                    "Fig. {}, reading {}: winding road, speed COV {} %, run {}",
                    figs[j],
                    reading_name(k),
                    fmt_num(cov * 100.0),
                    median_run
                ),
                &tr,
                rep,
            )?;
            let _ = writeln!(
                figs_md,
                "![Fig. {}, reading {}]({file})\n",
                figs[j],
                reading_name(k)
            );
        }
    }
    body += "\n";
    body += &figs_md;
    rep.section("Winding road (Figs. 10-12)", body);
    Ok(WindingData { stats, lift })
}

// ---------------------------------------------------------------------------------------
