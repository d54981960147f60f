//! `slosh show`: the per-cell summary of a results folder as an aligned table or as CSV,
//! also while the study is running (from the parts written so far).

use crate::budget::round_sig;
use crate::error::UsageError;
use crate::manifest::Manifest;
use crate::plot::{f64_column, factor_texts};
use crate::results::{self, LLTR_METRICS};
use crate::summary;
use anyhow::{Context, Result};
use polars::prelude::{DataFrame, ParquetReader, SerReader};
use std::path::Path;
use std::time::SystemTime;

/// Where a summary came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// `summary.parquet`, newer than every part.
    File,
    /// Computed from the parts on disk (no `summary.parquet` yet, or an older one); nothing
    /// was written.
    Parts {
        /// Parts found.
        parts: u64,
        /// Parts of the complete study.
        of: u64,
    },
}

/// The summary of a results folder as it stands: `summary.parquet` when it is at least as
/// new as every part, otherwise computed from the parts written so far (the study is
/// running, was interrupted or is sharded), writing nothing. Its parts are checked as
/// `merge` checks them ([`crate::exec::check_parts_belong`]): a part of another study or a
/// damaged one is refused, not shown as the study's.
pub fn current_summary(dir: &Path, manifest: &Manifest) -> Result<(DataFrame, Source)> {
    crate::exec::check_parts_belong(dir, &crate::exec::PartRules::of_manifest(dir, manifest)?)?;
    let parts = results::part_paths(dir)?;
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let newest_part = parts
        .iter()
        .filter_map(|p| modified(p))
        .max()
        .unwrap_or(SystemTime::UNIX_EPOCH);
    let summary_file = results::summary_path(dir);
    if let Some(t) = modified(&summary_file)
        && t >= newest_part
    {
        let file = std::fs::File::open(&summary_file)
            .with_context(|| format!("opening {}", summary_file.display()))?;
        let summary = ParquetReader::new(file).finish().map_err(|e| {
            UsageError(format!(
                "{}: not a readable summary: {e}; rebuild it with slosh merge {}",
                summary_file.display(),
                dir.display()
            ))
        })?;
        return Ok((summary, Source::File));
    }
    if parts.is_empty() {
        return Err(UsageError(format!(
            "{}: no runs written yet (no parts in {})",
            dir.display(),
            results::runs_dir(dir).display()
        ))
        .into());
    }
    let df = summary::summarize(
        dir,
        &summary::cell_keys(manifest.point_ids, &manifest.factor_names()),
        manifest.lltr_threshold,
    )?;
    Ok((
        df,
        Source::Parts {
            parts: parts.len() as u64,
            of: manifest.chunks,
        },
    ))
}

/// Whether a summary is a steady-state study's (it has the static rollover threshold).
pub fn is_steady(summary: &DataFrame) -> bool {
    summary.column("srt_g_mean").is_ok()
}

/// The metrics of a steady-state study's summary.
pub const STEADY_METRICS: [&str; 2] = ["srt_g", "srt_rigid_g"];

/// The summary metrics of a study: the static rollover thresholds of a steady-state study,
/// the LLTR metrics otherwise.
pub fn summary_metrics(steady: bool) -> &'static [&'static str] {
    if steady {
        &STEADY_METRICS
    } else {
        &LLTR_METRICS
    }
}

/// The metric shown when none is asked for: `srt_g` for a steady-state study, `lltr_max`
/// otherwise.
pub fn default_metric(steady: bool) -> &'static str {
    summary_metrics(steady)[0]
}

/// The metric of `--metric` (`given`, or the summary's default) checked against the
/// summary's kind, and whether the summary is a steady-state study's.
pub fn chosen_metric(summary: &DataFrame, given: Option<&str>) -> Result<(String, bool)> {
    let steady = is_steady(summary);
    let metric = given.unwrap_or(default_metric(steady)).to_string();
    check_metric("--metric", &metric, steady)?;
    Ok((metric, steady))
}

/// Checks a metric name against the summary's metrics (`lltr_max`, ... or `srt_g`, ...).
pub fn check_metric(option: &str, metric: &str, steady: bool) -> Result<()> {
    let metrics = summary_metrics(steady);
    if metrics.contains(&metric) {
        Ok(())
    } else {
        Err(UsageError(format!(
            "{option} {metric}: expected one of the summary's metrics: {}",
            metrics.join(", ")
        ))
        .into())
    }
}

/// The table `slosh show` prints: a header and rows of cells as text, and which columns
/// are numbers (right-aligned).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, in the order printed.
    pub rows: Vec<Vec<String>>,
    /// Whether each column holds numbers.
    pub numeric: Vec<bool>,
    /// The first `groups` columns name the groups that blank lines separate (`--by`).
    pub groups: usize,
}

/// The per-cell table of `metric`: the factor columns (those of `by` first, then the others
/// in study order; categorical factors by their names), then `n`, the metric's mean, p05,
/// p95 and max, `p_wheel_lift` and `n_failed`. Rows are sorted by the `by` factors' values,
/// then in cell order. `full` keeps every digit (for CSV); otherwise numbers are rounded to
/// four significant digits.
pub fn table(
    summary: &DataFrame,
    factors: &[String],
    by: &[String],
    metric: &str,
    full: bool,
) -> Result<Table> {
    let mut keys: Vec<String> = by.to_vec();
    keys.extend(factors.iter().filter(|f| !by.contains(f)).cloned());
    let number = |v: f64| {
        if !v.is_finite() {
            String::new()
        } else if full {
            format!("{v}")
        } else {
            round_sig(v)
        }
    };
    let mut columns: Vec<(String, Vec<String>, bool)> = Vec::new();
    for k in &keys {
        let numeric = summary.column(k)?.dtype().is_primitive_numeric();
        let texts = if numeric && full {
            f64_column(summary, k)?.into_iter().map(number).collect()
        } else {
            factor_texts(summary, k)?
        };
        columns.push((k.clone(), texts, numeric));
    }
    let count = |name: &str| -> Result<Vec<String>> {
        Ok(f64_column(summary, name)?
            .into_iter()
            .map(|v| format!("{v:.0}"))
            .collect())
    };
    columns.push(("n".into(), count("n")?, true));
    // The worst case: the largest LLTR, the smallest threshold.
    let worst = if summary.column(&format!("{metric}_max")).is_ok() {
        "max"
    } else {
        "min"
    };
    for stat in ["mean", "p05", "p95", worst] {
        let name = format!("{metric}_{stat}");
        let values = f64_column(summary, &name)?
            .into_iter()
            .map(number)
            .collect();
        columns.push((name, values, true));
    }
    if summary.column("p_wheel_lift").is_ok() {
        let lift = f64_column(summary, "p_wheel_lift")?
            .into_iter()
            .map(number)
            .collect();
        columns.push(("p_wheel_lift".into(), lift, true));
    }
    columns.push(("n_failed".into(), count("n_failed")?, true));

    // Sort by the `by` factors: numbers by value, names in the study's order of levels
    // (first appearance in cell order).
    let mut order: Vec<usize> = (0..summary.height()).collect();
    let mut sort_keys: Vec<Vec<f64>> = Vec::new();
    for k in by {
        let c = summary.column(k)?;
        if c.dtype().is_primitive_numeric() {
            sort_keys.push(f64_column(summary, k)?);
        } else {
            let texts = factor_texts(summary, k)?;
            let mut seen: Vec<&String> = Vec::new();
            sort_keys.push(
                texts
                    .iter()
                    .map(|t| {
                        let i = seen.iter().position(|s| *s == t).unwrap_or_else(|| {
                            seen.push(t);
                            seen.len() - 1
                        });
                        i as f64
                    })
                    .collect(),
            );
        }
    }
    order.sort_by(|&a, &b| {
        sort_keys
            .iter()
            .map(|k| k[a].total_cmp(&k[b]))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(Table {
        header: columns.iter().map(|c| c.0.clone()).collect(),
        rows: order
            .iter()
            .map(|&r| columns.iter().map(|c| c.1[r].clone()).collect())
            .collect(),
        numeric: columns.iter().map(|c| c.2).collect(),
        groups: by.len().min(1),
    })
}

impl Table {
    /// The table aligned in columns (numbers to the right), with a blank line between the
    /// groups of the first `--by` factor.
    pub fn aligned(&self) -> String {
        let widths: Vec<usize> = (0..self.header.len())
            .map(|c| {
                self.rows
                    .iter()
                    .map(|r| r[c].chars().count())
                    .chain(std::iter::once(self.header[c].chars().count()))
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let line = |cells: &[String]| -> String {
            let parts: Vec<String> = cells
                .iter()
                .enumerate()
                .map(|(c, t)| {
                    if self.numeric[c] {
                        format!("{t:>w$}", w = widths[c])
                    } else {
                        format!("{t:<w$}", w = widths[c])
                    }
                })
                .collect();
            parts.join("  ").trim_end().to_string() + "\n"
        };
        let mut out = line(&self.header);
        for (i, r) in self.rows.iter().enumerate() {
            if self.groups > 0 && i > 0 && self.rows[i - 1][..self.groups] != r[..self.groups] {
                out.push('\n');
            }
            out += &line(r);
        }
        out
    }

    /// The table as CSV (a header line, then a line per row; fields with a comma or a
    /// quote quoted).
    pub fn csv(&self) -> String {
        let field = |t: &String| {
            if t.contains([',', '"', '\n']) {
                format!("\"{}\"", t.replace('"', "\"\""))
            } else {
                t.clone()
            }
        };
        let line = |cells: &[String]| cells.iter().map(field).collect::<Vec<_>>().join(",") + "\n";
        let mut out = line(&self.header);
        for r in &self.rows {
            out += &line(r);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars::prelude::Column;

    fn summary() -> DataFrame {
        let cargo = ["sloshing", "rigid", "sloshing", "rigid"];
        let radius = [30.0, 30.0, 60.000000000000001, 60.000000000000001];
        let mut cols = vec![
            Column::new("cell".into(), [0u64, 1, 2, 3]),
            Column::new("maneuver.radius".into(), radius),
            Column::new("tank.cargo".into(), cargo),
            Column::new("n".into(), [5u64, 5, 5, 5]),
        ];
        for (stat, v) in [
            ("mean", [0.61234567, 0.5, 0.4, 0.3]),
            ("p05", [0.6, 0.5, 0.4, 0.3]),
            ("p95", [0.7, 0.5, 0.4, 0.3]),
            ("max", [0.8, 0.5, 0.4, 0.3]),
        ] {
            cols.push(Column::new(format!("lltr_max_{stat}").into(), v));
        }
        cols.push(Column::new("p_wheel_lift".into(), [0.4, 0.0, 0.2, 0.0]));
        cols.push(Column::new("n_failed".into(), [0u64, 0, 1, 0]));
        DataFrame::new(4, cols).unwrap()
    }

    #[test]
    fn table_puts_factors_first_and_rounds_for_people() {
        let factors = ["maneuver.radius".to_string(), "tank.cargo".to_string()];
        let t = table(&summary(), &factors, &[], "lltr_max", false).unwrap();
        assert_eq!(
            t.header,
            [
                "maneuver.radius",
                "tank.cargo",
                "n",
                "lltr_max_mean",
                "lltr_max_p05",
                "lltr_max_p95",
                "lltr_max_max",
                "p_wheel_lift",
                "n_failed"
            ]
        );
        assert_eq!(
            t.rows[0],
            [
                "30", "sloshing", "5", "0.6123", "0.6", "0.7", "0.8", "0.4", "0"
            ]
        );
        assert_eq!(t.rows[2][0], "60");
        let text = t.aligned();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 5);
        // Every row is as wide as the header's columns: numbers end in the same place.
        let end = lines[0].find("n_failed").unwrap() + "n_failed".len();
        assert!(lines[1..].iter().all(|l| l.len() == end), "{text}");

        // Grouped by cargo: rows of one cargo together, names in the study's order.
        let t = table(
            &summary(),
            &factors,
            &[factors[1].clone()],
            "lltr_max",
            true,
        )
        .unwrap();
        assert_eq!(t.header[0], "tank.cargo");
        let firsts: Vec<&str> = t.rows.iter().map(|r| r[0].as_str()).collect();
        assert_eq!(firsts, ["sloshing", "sloshing", "rigid", "rigid"]);
        assert_eq!(t.rows[0][3], "0.61234567");
        assert_eq!(t.aligned().lines().filter(|l| l.is_empty()).count(), 1);
        let csv = t.csv();
        assert!(csv.starts_with("tank.cargo,maneuver.radius,n,lltr_max_mean"));
        assert_eq!(csv.lines().count(), 5);
    }
}
