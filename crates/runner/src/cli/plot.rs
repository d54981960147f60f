//! `slosh plot`: the summary of a results directory as lines with bands or a heat map.

use super::check_new_file;
use crate::error::UsageError;
use crate::exec::{self};
use crate::manifest::Manifest;
use crate::{budget, plot, show};
use anyhow::Result;
use clap::Args;
use polars::prelude::{DataType, Expr, LazyFrame, NULL, col, len, lit, when};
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
    let summary = show::current_summary(&a.dir, &manifest)?;
    let source = summary.source;
    let (metric, steady) = show::chosen_metric(&summary, a.metric.as_deref())?;
    let stat_column = if crate::results::STAT_SUFFIXES.contains(&a.stat.as_str()) || a.stat == "min"
    {
        format!("{metric}_{}", a.stat)
    } else {
        stat_column
    };
    // --at KEY=VALUE: keep the cells at that level (compared as printed: names, or numbers
    // to four significant digits). Only the factor's distinct levels are read here; the
    // cells themselves are filtered as the summary is scanned.
    let mut fixed: Vec<(String, String)> = Vec::new();
    let mut filter: Option<Expr> = None;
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
        let levels = summary.levels(&f.key)?;
        let Some(cells) = levels.at(&shown) else {
            return Err(UsageError(format!(
                "--at {at}: {} has no level {value}; its levels are {}",
                f.key,
                levels.listed()
            ))
            .into());
        };
        filter = Some(match filter {
            Some(g) => g.and(cells),
            None => cells,
        });
        fixed.push((f.key.clone(), shown));
    }
    let kept = |q: LazyFrame| match &filter {
        Some(f) => q.filter(f.clone()),
        None => q,
    };
    let (n_lo, n_hi, n_cells) = {
        let df = summary.collect(kept(summary.frame()).select([
            col("n").cast(DataType::Float64).min().alias("lo"),
            col("n").cast(DataType::Float64).max().alias("hi"),
            len().cast(DataType::Float64).alias("cells"),
        ]))?;
        let first = |c: &str| -> Result<f64> {
            Ok(plot::f64_column(&df, c)?
                .first()
                .copied()
                .unwrap_or(f64::NAN))
        };
        (first("lo")?, first("hi")?, first("cells")? as u64)
    };
    if n_cells == 0 {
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
        .chain(fixed.iter().map(|f| f.0.as_str()))
        .collect();
    let mut free: Vec<String> = Vec::new();
    for k in &names {
        if !used.contains(&k.as_str()) && summary.varies(k)? {
            free.push(k.clone());
        }
    }
    if (by.is_some() || second.is_some()) && !free.is_empty() {
        let f = &free[0];
        return Err(UsageError(format!(
            "{}: the study also varies {f} ({}): fix it with --at {f}=VALUE",
            if by.is_some() { "--by" } else { "--heatmap" },
            summary.levels(f)?.listed()
        ))
        .into());
    }
    let at_text: Vec<String> = fixed.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    let runs_per_cell = if n_lo == n_hi {
        format!("{} per cell", plot::counted(n_lo as u64, "run"))
    } else {
        format!("{n_lo}-{n_hi} runs per cell")
    };
    let mut title = format!("{}: ", manifest.study);
    let x_axis = plot::Axis::of(x);
    if let Some(y) = second {
        title += &format!("{stat_column} over {} and {}", x.key, y.key);
        let mut notes = at_text.clone();
        notes.push(runs_per_cell);
        title += &format!(" ({})", notes.join(", "));
        let y_axis = plot::Axis::of(y);
        let cells = summary.collect(kept(summary.frame()).select([
            col(x.key.as_str()),
            col(y.key.as_str()),
            col(stat_column.as_str()),
        ]))?;
        let xs = x_axis.values(&cells)?;
        let ys = y_axis.values(&cells)?;
        let vs = plot::f64_column(&cells, &stat_column)?;
        let map = plot::Heatmap {
            title,
            x: x_axis,
            y: y_axis,
            value_label: stat_label(&stat_column),
            cells: (0..cells.height()).map(|r| (xs[r], ys[r], vs[r])).collect(),
        };
        plot::plot_heatmap(&out, &map)?;
    } else {
        let mut by_keys: Vec<String> = match by {
            Some(f) => vec![f.key.clone()],
            None => free.clone(),
        };
        // More lines than a legend can tell apart: the cells at each x are pooled over the
        // free factors into one line, aggregated as the summary is scanned.
        let pooled = by.is_none() && line_count(&summary, &kept, &by_keys)? > MAX_LINES;
        let pooled_note = pooled.then(|| {
            format!(
                "pooled over {}: {} per point",
                free.join(" and "),
                plot::counted(
                    n_cells / x_count(&summary, &kept, &x.key).unwrap_or(1).max(1),
                    "cell"
                )
            )
        });
        if pooled {
            by_keys.clear();
        }
        if steady {
            title += &format!("static rollover threshold against {}", x.key);
            let mut notes = at_text.clone();
            notes.extend(pooled_note);
            if !notes.is_empty() {
                title += &format!(" ({})", notes.join(", "));
            }
            let cells = if pooled {
                pooled_thresholds(&summary, &kept, &x.key)?
            } else {
                let mut columns = vec![
                    col(x.key.as_str()),
                    col("srt_g_mean"),
                    col("srt_rigid_g_mean"),
                ];
                columns.extend(by_keys.iter().map(|k| col(k.as_str())));
                summary.collect(kept(summary.frame()).select(columns))?
            };
            let fig = envelope(&cells, &x_axis, &by_keys, title)?;
            plot::envelope::plot_envelope(&out, &fig)?;
            if let show::Source::Parts { parts, of } = source {
                eprintln!(
                    "drawn from the {parts} of {} written so far",
                    plot::counted(of, "part")
                );
            }
            println!("{}", out.display());
            return Ok(ExitCode::SUCCESS);
        }
        title += &format!("{} against {}", metric, x.key);
        let mut notes = at_text.clone();
        notes.extend(pooled_note);
        notes.push(runs_per_cell);
        title += &format!(" ({})", notes.join(", "));
        let lines = if pooled {
            vec![plot::Line {
                label: String::new(),
                cells: pooled_cells(&summary, &kept, &x_axis, &metric)?,
            }]
        } else {
            let mut columns: Vec<Expr> = [x.key.as_str(), "n", "p_wheel_lift", "p_exceed"]
                .into_iter()
                .map(col)
                .collect();
            for stat in ["mean", "std", "p05", "p95", "max"] {
                columns.push(col(format!("{metric}_{stat}").as_str()));
            }
            columns.extend(by_keys.iter().map(|k| col(k.as_str())));
            let cells = summary.collect(kept(summary.frame()).select(columns))?;
            let rows: Vec<usize> = (0..cells.height()).collect();
            plot::summary_lines(&cells, &rows, &x_axis, &by_keys, &metric)?
        };
        let fig = plot::SummaryFigure {
            title,
            x: x_axis,
            metric_label: stat_label(&metric),
            exceed_label: format!(
                "P(lltr_max > {})",
                budget::round_sig(manifest.lltr_threshold)
            ),
            pooled,
            lines,
        };
        plot::plot_summary_figure(&out, &fig)?;
    }
    if let show::Source::Parts { parts, of } = source {
        eprintln!(
            "drawn from the {parts} of {} written so far",
            plot::counted(of, "part")
        );
    }
    println!("{}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// Lines a figure tells apart by colour and legend; with more, the cells are pooled.
const MAX_LINES: u64 = 12;

/// The number of distinct combinations of the `by` factors among the kept cells.
fn line_count(
    summary: &show::Summary,
    kept: &dyn Fn(LazyFrame) -> LazyFrame,
    by: &[String],
) -> Result<u64> {
    if by.is_empty() {
        return Ok(1);
    }
    let keys: Vec<Expr> = by.iter().map(|k| col(k.as_str())).collect();
    let groups = kept(summary.frame())
        .group_by(keys)
        .agg([len().alias("cells")]);
    Ok(summary
        .collect(groups.select([len().alias("lines")]))?
        .column("lines")?
        .cast(&DataType::Float64)?
        .f64()?
        .get(0)
        .unwrap_or(0.0) as u64)
}

/// The number of distinct values of `x` among the kept cells.
fn x_count(summary: &show::Summary, kept: &dyn Fn(LazyFrame) -> LazyFrame, x: &str) -> Result<u64> {
    let df = summary.collect(kept(summary.frame()).select([col(x).n_unique().alias("n")]))?;
    Ok(df
        .column("n")?
        .cast(&DataType::Float64)?
        .f64()?
        .get(0)
        .unwrap_or(0.0) as u64)
}

/// `c` with NaN as null (which sums, minima and maxima pass over).
fn finite(c: Expr) -> Expr {
    when(c.clone().is_nan())
        .then(lit(NULL).cast(DataType::Float64))
        .otherwise(c)
}

/// The kept cells at each `x` pooled into one: the runs counted together, their mean
/// (weighted by each cell's runs) and standard deviation (within and between the cells),
/// the lowest 5 % and the highest 95 % quantile of the cells, the largest run, and the
/// shares of runs that lifted a wheel or exceeded the threshold; in x order.
fn pooled_cells(
    summary: &show::Summary,
    kept: &dyn Fn(LazyFrame) -> LazyFrame,
    x: &plot::Axis,
    metric: &str,
) -> Result<Vec<plot::CellStats>> {
    let m = |s: &str| finite(col(format!("{metric}_{s}").as_str()));
    let n = col("n").cast(DataType::Float64);
    let run = |e: Expr| when(n.clone().gt(lit(0.0))).then(e).otherwise(lit(0.0));
    let groups = kept(summary.frame()).group_by([col(x.key.as_str())]).agg([
        n.clone().sum().alias("n"),
        run(n.clone() * m("mean")).sum().alias("sum"),
        run(n.clone() * m("mean") * m("mean")).sum().alias("sum_sq"),
        // A cell of one run has no standard deviation and adds nothing within.
        when(n.clone().gt(lit(1.0)))
            .then((n.clone() - lit(1.0)) * m("std") * m("std"))
            .otherwise(lit(0.0))
            .sum()
            .alias("within"),
        m("p05").min().alias("p05"),
        m("p95").max().alias("p95"),
        m("max").max().alias("max"),
        run(n.clone() * finite(col("p_wheel_lift")))
            .sum()
            .alias("lift"),
        run(n.clone() * finite(col("p_exceed")))
            .sum()
            .alias("exceed"),
    ]);
    let df = summary.collect(groups)?;
    let xs = x.values(&df)?;
    let c = |name: &str| plot::f64_column(&df, name);
    let (n, sum, sum_sq, within) = (c("n")?, c("sum")?, c("sum_sq")?, c("within")?);
    let (p05, p95, max, lift, exceed) = (c("p05")?, c("p95")?, c("max")?, c("lift")?, c("exceed")?);
    let mut cells: Vec<plot::CellStats> = (0..df.height())
        .map(|i| {
            let total = n[i];
            let mean = if total > 0.0 {
                sum[i] / total
            } else {
                f64::NAN
            };
            // Within-cell plus between-cell squares about the pooled mean.
            let squares = within[i] + (sum_sq[i] - total * mean * mean).max(0.0);
            plot::CellStats {
                x: xs[i],
                n: total as u64,
                mean,
                std: if total > 1.0 {
                    (squares / (total - 1.0)).sqrt()
                } else {
                    f64::NAN
                },
                p05: p05[i],
                p95: p95[i],
                max: max[i],
                p_wheel_lift: if total > 0.0 {
                    lift[i] / total
                } else {
                    f64::NAN
                },
                p_exceed: if total > 0.0 {
                    exceed[i] / total
                } else {
                    f64::NAN
                },
            }
        })
        .collect();
    cells.sort_by(|a, b| a.x.total_cmp(&b.x));
    Ok(cells)
}

/// A steady-state summary's kept cells at each `x` pooled into one: the mean thresholds
/// weighted by each cell's runs (columns `x`, `srt_g_mean`, `srt_rigid_g_mean`).
fn pooled_thresholds(
    summary: &show::Summary,
    kept: &dyn Fn(LazyFrame) -> LazyFrame,
    x: &str,
) -> Result<polars::prelude::DataFrame> {
    let n = col("n").cast(DataType::Float64);
    let weighted = |c: &str| {
        (when(n.clone().gt(lit(0.0)))
            .then(n.clone() * finite(col(c)))
            .otherwise(lit(0.0))
            .sum()
            / n.clone().sum())
        .alias(c)
    };
    summary.collect(
        kept(summary.frame())
            .group_by([col(x)])
            .agg([weighted("srt_g_mean"), weighted("srt_rigid_g_mean")]),
    )
}

/// The envelope of a steady-state summary's cells: the mean thresholds against `x`, a
/// line per combination of the `by` factors' levels.
fn envelope(
    summary: &polars::prelude::DataFrame,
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
    for r in 0..summary.height() {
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
