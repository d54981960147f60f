//! `slosh plot`: the summary of a results directory as lines with bands or a heat map.

use super::check_new_file;
use crate::error::UsageError;
use crate::exec::{self};
use crate::manifest::Manifest;
use crate::{budget, plot, show};
use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  slosh plot results/example\n  slosh plot results/radius-sensitivity --x maneuver.radius --by tank.cargo --at tank.fill=0.5\n  slosh plot results/radius-sensitivity --heatmap tank.fill --at tank.cargo=sloshing --stat p_wheel_lift --out map.svg"
)]
pub(super) struct PlotArgs {
    /// A results directory.
    dir: PathBuf,
    /// The factor on the horizontal axis (default: the first numeric factor).
    #[arg(long)]
    x: Option<String>,
    /// The summary metric drawn: lltr_max, lltr_front_max, lltr_rear_max, lltr_front_mean
    /// or lltr_rear_mean (default lltr_max); srt_g or srt_rigid_g for a steady-state study
    /// (default srt_g; its figure draws both).
    #[arg(long)]
    metric: Option<String>,
    /// One line per level of this factor, with a legend (default: one line per combination
    /// of the factors other than --x).
    #[arg(long, value_name = "KEY")]
    by: Option<String>,
    /// Draw a map over --x and this factor of one statistic (--stat) instead of lines.
    #[arg(long, value_name = "KEY2")]
    heatmap: Option<String>,
    /// The statistic of a heat map: mean, std, p05, p50, p95, max (of --metric),
    /// p_exceed, p_wheel_lift, p_outside_linear_range or n_failed.
    #[arg(long, default_value = "mean")]
    stat: String,
    /// Keep only the cells where factor KEY has the level VALUE (repeatable).
    #[arg(long, value_name = "KEY=VALUE")]
    at: Vec<String>,
    /// Output file: .png or .svg (default: DIR/summary.png, which is redrawn in place).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Overwrite an existing --out file (plot's own DIR/summary.png or .svg is redrawn
    /// without it).
    #[arg(long)]
    force: bool,
}

pub(super) fn cmd_plot(a: PlotArgs) -> Result<ExitCode> {
    exec::require_results_dir(&a.dir)?;
    let manifest = Manifest::read(&a.dir)?;
    let names = manifest.factor_names();
    if names.is_empty() {
        return Err(UsageError(format!(
            "{}: the study has no factors, so there is nothing to plot against",
            a.dir.display()
        ))
        .into());
    }
    let factor = |option: &str, key: &str| -> Result<&crate::study::Factor> {
        manifest
            .factors
            .iter()
            .find(|f| f.key == key)
            .ok_or_else(|| {
                UsageError(format!(
                    "{option} {key}: expected one of the study's factors: {}",
                    names.join(", ")
                ))
                .into()
            })
    };
    let x = match &a.x {
        Some(x) => factor("--x", x)?,
        None => manifest
            .factors
            .iter()
            .find(|f| f.labels.is_none() && Some(&f.key) != a.heatmap.as_ref())
            .unwrap_or(&manifest.factors[0]),
    };
    let by = a.by.as_deref().map(|k| factor("--by", k)).transpose()?;
    let second = a
        .heatmap
        .as_deref()
        .map(|k| factor("--heatmap", k))
        .transpose()?;
    for (option, f) in [("--by", by), ("--heatmap", second)] {
        if let Some(f) = f
            && f.key == x.key
        {
            return Err(UsageError(format!(
                "{option} {}: the same factor as --x; expected another of: {}",
                f.key,
                names.join(", ")
            ))
            .into());
        }
    }
    if by.is_some() && second.is_some() {
        return Err(UsageError(
            "--by and --heatmap: expected one of them (a heat map has no lines)".into(),
        )
        .into());
    }
    let stat_column = if [
        "p_exceed",
        "p_wheel_lift",
        "p_outside_linear_range",
        "n_failed",
    ]
    .contains(&a.stat.as_str())
    {
        a.stat.clone()
    } else if crate::results::STAT_SUFFIXES.contains(&a.stat.as_str()) || a.stat == "min" {
        // Completed once the summary (and so the metric) is known.
        String::new()
    } else {
        return Err(UsageError(format!(
            "--stat {}: expected one of {}, p_exceed, p_wheel_lift, p_outside_linear_range, \
             n_failed",
            a.stat,
            crate::results::STAT_SUFFIXES.join(", ")
        ))
        .into());
    };
    let out = a.out.unwrap_or_else(|| a.dir.join("summary.png"));
    if plot::Format::of(&out).is_none() {
        return Err(UsageError(format!(
            "--out {}: expected a file name ending in .png or .svg",
            out.display()
        ))
        .into());
    }
    check_new_file("--out", &out, a.force || is_own_figure(&a.dir, &out))?;
    let (summary, source) = show::current_summary(&a.dir, &manifest)?;
    let (metric, steady) = show::chosen_metric(&summary, a.metric.as_deref())?;
    let stat_column = if crate::results::STAT_SUFFIXES.contains(&a.stat.as_str()) || a.stat == "min"
    {
        format!("{metric}_{}", a.stat)
    } else {
        stat_column
    };
    let texts: Vec<(String, Vec<String>)> = names
        .iter()
        .map(|k| Ok((k.clone(), plot::factor_texts(&summary, k)?)))
        .collect::<Result<_>>()?;
    let levels = |key: &str| -> Vec<String> {
        let mut seen: Vec<String> = Vec::new();
        for t in &texts.iter().find(|(k, _)| k == key).expect("a factor").1 {
            if !seen.contains(t) {
                seen.push(t.clone());
            }
        }
        seen
    };
    // --at KEY=VALUE: keep the rows at that level (compared as printed: names, or numbers
    // to four significant digits).
    let mut fixed: Vec<String> = Vec::new();
    let mut rows: Vec<usize> = (0..summary.height()).collect();
    for at in &a.at {
        let Some((key, value)) = at.split_once('=') else {
            return Err(UsageError(format!("--at {at}: expected KEY=VALUE")).into());
        };
        let f = factor("--at", key.trim())?;
        let value = value.trim();
        let shown = match value.parse::<f64>() {
            Ok(v) if f.labels.is_none() => budget::round_sig(v),
            _ => value.to_string(),
        };
        let column = &texts.iter().find(|(k, _)| *k == f.key).expect("a factor").1;
        if !column.contains(&shown) {
            return Err(UsageError(format!(
                "--at {at}: {} has no level {value}; its levels are {}",
                f.key,
                levels(&f.key).join(", ")
            ))
            .into());
        }
        rows.retain(|&r| column[r] == shown);
        fixed.push(f.key.clone());
    }
    if rows.is_empty() {
        // Each filter matches a level, but not all of them together (a key given twice
        // with two levels, or levels that no cell combines).
        let filters: Vec<String> =
            a.at.iter()
                .filter_map(|at| at.split_once('='))
                .map(|(k, v)| format!("{} = {}", k.trim(), v.trim()))
                .collect();
        return Err(UsageError(format!(
            "--at {}: no cell has {}; expected levels that a cell of the study combines",
            a.at.join(" --at "),
            filters.join(" and ")
        ))
        .into());
    }
    let used: Vec<&str> = [Some(x), by, second]
        .into_iter()
        .flatten()
        .map(|f| f.key.as_str())
        .chain(fixed.iter().map(String::as_str))
        .collect();
    let free: Vec<String> = names
        .iter()
        .filter(|k| !used.contains(&k.as_str()) && levels(k).len() > 1)
        .cloned()
        .collect();
    if (by.is_some() || second.is_some()) && !free.is_empty() {
        let f = &free[0];
        return Err(UsageError(format!(
            "{}: the study also varies {f} ({}): fix it with --at {f}=VALUE",
            if by.is_some() { "--by" } else { "--heatmap" },
            levels(f).join(", ")
        ))
        .into());
    }
    let at_text: Vec<String> = fixed
        .iter()
        .map(|k| {
            format!(
                "{k} = {}",
                texts.iter().find(|(n, _)| n == k).unwrap().1[rows[0]]
            )
        })
        .collect();
    let runs_per_cell = {
        let n = plot::f64_column(&summary, "n")?;
        let (lo, hi) = rows
            .iter()
            .map(|&r| n[r])
            .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if lo == hi {
            format!("{lo} run{} per cell", if lo == 1.0 { "" } else { "s" })
        } else {
            format!("{lo}-{hi} runs per cell")
        }
    };
    let mut title = format!("{}: ", manifest.study);
    let x_axis = plot::Axis::of(x);
    if let Some(y) = second {
        title += &format!("{stat_column} over {} and {}", x.key, y.key);
        let mut notes = at_text.clone();
        notes.push(runs_per_cell);
        title += &format!(" ({})", notes.join(", "));
        let y_axis = plot::Axis::of(y);
        let xs = x_axis.values(&summary)?;
        let ys = y_axis.values(&summary)?;
        let vs = plot::f64_column(&summary, &stat_column)?;
        let map = plot::Heatmap {
            title,
            x: x_axis,
            y: y_axis,
            value_label: stat_label(&stat_column),
            cells: rows.iter().map(|&r| (xs[r], ys[r], vs[r])).collect(),
        };
        plot::plot_heatmap(&out, &map)?;
    } else {
        let by_keys: Vec<String> = match by {
            Some(f) => vec![f.key.clone()],
            None => free.clone(),
        };
        if steady {
            title += &format!("static rollover threshold against {}", x.key);
            if !at_text.is_empty() {
                title += &format!(" ({})", at_text.join(", "));
            }
            let fig = envelope(&summary, &rows, &x_axis, &by_keys, title)?;
            plot::envelope::plot_envelope(&out, &fig)?;
            if let show::Source::Parts { parts, of } = source {
                eprintln!("drawn from the {parts} of {of} part(s) written so far");
            }
            println!("{}", out.display());
            return Ok(ExitCode::SUCCESS);
        }
        title += &format!("{} against {}", metric, x.key);
        let mut notes = at_text.clone();
        notes.push(runs_per_cell);
        title += &format!(" ({})", notes.join(", "));
        let lines = plot::summary_lines(&summary, &rows, &x_axis, &by_keys, &metric)?;
        let fig = plot::SummaryFigure {
            title,
            x: x_axis,
            metric_label: stat_label(&metric),
            exceed_label: format!(
                "P(lltr_max > {})",
                budget::round_sig(manifest.lltr_threshold)
            ),
            lines,
        };
        plot::plot_summary_figure(&out, &fig)?;
    }
    if let show::Source::Parts { parts, of } = source {
        eprintln!("drawn from the {parts} of {of} part(s) written so far");
    }
    println!("{}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// The envelope of a steady-state summary's `rows`: the mean thresholds against `x`, a line
/// per combination of the `by` factors' levels.
fn envelope(
    summary: &polars::prelude::DataFrame,
    rows: &[usize],
    x: &plot::Axis,
    by: &[String],
    title: String,
) -> Result<plot::envelope::Envelope> {
    let xs = x.values(summary)?;
    let sloshing = plot::f64_column(summary, "srt_g_mean")?;
    let rigid = plot::f64_column(summary, "srt_rigid_g_mean")?;
    let labels: Vec<Vec<String>> = by
        .iter()
        .map(|k| plot::factor_texts(summary, k))
        .collect::<Result<_>>()?;
    let mut lines: Vec<plot::envelope::EnvelopeLine> = Vec::new();
    for &r in rows {
        let label = by
            .iter()
            .zip(&labels)
            .map(|(k, l)| format!("{k} = {}", l[r]))
            .collect::<Vec<_>>()
            .join(", ");
        let point = (xs[r], sloshing[r], rigid[r]);
        match lines.iter_mut().find(|l| l.label == label) {
            Some(l) => l.points.push(point),
            None => lines.push(plot::envelope::EnvelopeLine {
                label,
                points: vec![point],
            }),
        }
    }
    for l in &mut lines {
        l.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    Ok(plot::envelope::Envelope {
        title,
        x_label: x.label.clone(),
        lines,
    })
}

/// Whether `out` is plot's own figure of the results folder `dir` (`DIR/summary.png` or
/// `DIR/summary.svg`), which it redraws in place.
fn is_own_figure(dir: &Path, out: &Path) -> bool {
    let named = out
        .file_name()
        .is_some_and(|n| n == "summary.png" || n == "summary.svg");
    let folder = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    named
        && match (folder.canonicalize(), dir.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        }
}

/// An axis or colour-bar title for a summary column, with its unit.
fn stat_label(column: &str) -> String {
    if column == "n_failed" {
        "n_failed (runs)".into()
    } else if column.starts_with("srt_") {
        format!("{column} (g)")
    } else {
        // LLTR and probabilities are ratios.
        format!("{column} (-)")
    }
}
