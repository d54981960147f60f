//! Slosh damping: how the results move with the slosh damping ratio the paper leaves open.

#![allow(clippy::needless_range_loop)]

use super::*;
use crate::plot;
use anyhow::Result;
use polars::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

// ---------------------------------------------------------------------------------------

pub(super) fn damping_section(
    run: &Ran,
    base_zeta: f64,
    out: &Path,
    rep: &mut Report,
) -> Result<()> {
    let st = &run.study;
    let zetas = levels(&run.summary, "tank.slosh_damping_ratio")?;
    let radii = levels(&run.summary, "maneuver.radius")?;
    let mut body = String::new();
    let _ = writeln!(
        body,
        "The paper gives no slosh damping; everything else here uses {}. Study `{}` ({}): \
         peak LLTR (larger axle) of the sloshing tanker braking in a turn, against the slosh \
         damping ratio.\n",
        fmt_num(base_zeta),
        st.name,
        run.file.display()
    );
    let _ = writeln!(
        body,
        "| R (m) | slosh damping ratio | max LLTR up to the stop | max LLTR over the run | \
         first wheel lift (s) |\n|---|---|---|---|---|"
    );
    let mut series = Vec::new();
    for &r in &radii {
        let mut ys = Vec::new();
        for &z in &zetas {
            let by = [
                ("maneuver.radius", Lv::N(r)),
                ("tank.slosh_damping_ratio", Lv::N(z)),
            ];
            let tr = simulate_run(st, run_of(&run.runs, &by)?)?;
            let m = brake_metrics(&tr);
            let _ = writeln!(
                body,
                "| {} | {} | {:.3} | {:.3} | {} |",
                fmt_num(r),
                fmt_num(z),
                m.peak_to_stop(),
                one(&run.runs, &by, "lltr_max")?,
                m.lift_time
                    .map(|t| format!("{t:.2}"))
                    .unwrap_or_else(|| "none".into())
            );
            ys.push(m.peak_to_stop());
        }
        let reading = if PAPER_RADII.iter().any(|p| (p - r).abs() < 1e-9) {
            "A"
        } else {
            "B"
        };
        series.push((
            format!("R = {} m ({reading})", fmt_num(r)),
            zetas.clone(),
            ys,
        ));
    }
    let rel: Vec<String> = series
        .iter()
        .map(|(l, _, ys)| {
            format!(
                "{l}: {:+.1} % from {} to {}",
                (ys[ys.len() - 1] / ys[0] - 1.0) * 100.0,
                fmt_num(zetas[0]),
                fmt_num(zetas[zetas.len() - 1])
            )
        })
        .collect();
    let _ = writeln!(
        body,
        "\nChange of the braking-phase peak across the damping range: {}.\n",
        rel.join("; ")
    );
    let file = "slosh_damping.png";
    plot::plot_lines_with_markers(
        &out.join(file),
        "Effect of slosh damping: brake in turn, sloshing cargo",
        "slosh damping ratio (-)",
        "max LLTR up to the stop (-)",
        &series,
    )?;
    rep.figures += 1;
    let _ = writeln!(body, "![Slosh damping]({file})\n");
    rep.section("Effect of the slosh damping ratio", body);
    Ok(())
}

/// The distinct values of a numeric summary column, sorted.
pub(super) fn levels(df: &DataFrame, name: &str) -> Result<Vec<f64>> {
    let mut v = f64s(df, name)?;
    v.sort_by(|a, b| a.total_cmp(b));
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    Ok(v)
}

// ---------------------------------------------------------------------------------------
// Lagged TMM vs exact
