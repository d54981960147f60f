//! `slosh show`: the per-cell summary of a results folder as an aligned table or as CSV,
//! also while the study is running (from the parts written so far).

use crate::budget::round_sig;
use crate::error::UsageError;
use crate::manifest::Manifest;
use crate::plot::{f64_column, factor_texts};
use crate::results::{self, LLTR_METRICS};
use crate::summary;
use anyhow::Result;
use polars::prelude::{
    DataFrame, DataType, Engine, Expr, IntoLazy, JoinArgs, JoinType, LazyFrame, PlRefPath,
    ScanArgsParquet, SchemaRef, SortMultipleOptions, col, len, lit, when,
};
use std::path::{Path, PathBuf};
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

/// The summary of a results folder, not yet read: a lazy scan of `summary.parquet` (a
/// query reads only the columns it names and, through its filters and limits, only the
/// cells it needs: a summary of ten million cells is never held whole), or the summary
/// computed from the parts.
pub struct Summary {
    frame: LazyFrame,
    schema: SchemaRef,
    /// Where it came from.
    pub source: Source,
    /// The results folder, and `summary.parquet` when it is read from there.
    dir: PathBuf,
    file: Option<PathBuf>,
}

impl Summary {
    /// The summary as it is in memory (a run's table, tests).
    pub fn of_frame(df: DataFrame) -> Result<Summary> {
        let mut frame = df.lazy();
        let schema = frame.collect_schema()?;
        Ok(Summary {
            frame,
            schema,
            source: Source::File,
            dir: PathBuf::new(),
            file: None,
        })
    }

    /// The lazy frame of every cell, to build a query on.
    pub fn frame(&self) -> LazyFrame {
        self.frame.clone()
    }

    /// Whether the summary has a column `name`.
    pub fn has(&self, name: &str) -> bool {
        self.schema.contains(name)
    }

    /// The type of column `name`.
    pub fn dtype(&self, name: &str) -> Option<&DataType> {
        self.schema.get(name)
    }

    /// The column names, in file order.
    pub fn names(&self) -> Vec<String> {
        self.schema.iter_names().map(|n| n.to_string()).collect()
    }

    /// Runs `query` in the streaming engine (a sort with a limit keeps only the rows it
    /// returns, a filter drops cells as they are read). A damaged `summary.parquet` is
    /// the user's to rebuild (exit code 2).
    pub fn collect(&self, query: LazyFrame) -> Result<DataFrame> {
        query
            .collect_with_engine(Engine::Streaming)
            .map(|r| r.unwrap_single())
            .map_err(|e| match &self.file {
                Some(file) => UsageError(format!(
                    "{}: not a readable summary: {e}; rebuild it with slosh merge {}",
                    file.display(),
                    self.dir.display()
                ))
                .into(),
                None => e.into(),
            })
    }

    /// The number of cells matching `filter` (all when `None`).
    pub fn count(&self, filter: Option<Expr>) -> Result<u64> {
        let mut q = self.frame();
        if let Some(f) = filter {
            q = q.filter(f);
        }
        let df = self.collect(q.select([len().alias("n")]))?;
        Ok(f64_column(&df, "n")?.first().copied().unwrap_or(0.0) as u64)
    }

    /// Whether factor `key` has more than one level as printed. Numbers print in order
    /// (rounding to four significant digits never reverses two values), so the smallest
    /// and largest tell: a factor of ten million distinct values is not listed for this.
    pub fn varies(&self, key: &str) -> Result<bool> {
        if self.dtype(key) == Some(&DataType::String) {
            let df = self.collect(self.frame().select([col(key).n_unique().alias("n")]))?;
            return Ok(f64_column(&df, "n")?.first().copied().unwrap_or(0.0) > 1.0);
        }
        let c = col(key).cast(DataType::Float64);
        let df = self.collect(
            self.frame()
                .select([c.clone().min().alias("lo"), c.max().alias("hi")]),
        )?;
        let (lo, hi) = (f64_column(&df, "lo")?[0], f64_column(&df, "hi")?[0]);
        Ok(round_sig(lo) != round_sig(hi))
    }

    /// The levels of factor `key` as printed (names, or numbers to four significant digits),
    /// in order of first appearance in cell order, each with the values that print so.
    pub fn levels(&self, key: &str) -> Result<Levels> {
        // Each distinct value with the first cell that has it, in that order.
        let first = self
            .frame()
            .with_row_index("__row", None)
            .group_by([col(key)])
            .agg([col("__row").min()])
            .sort(["__row"], SortMultipleOptions::default());
        let df = self.collect(first)?;
        let texts = factor_texts(&df, key)?;
        let named = self.dtype(key) == Some(&DataType::String);
        let values = if named {
            vec![f64::NAN; texts.len()]
        } else {
            f64_column(&df, key)?
        };
        let mut levels = Levels {
            key: key.to_string(),
            named,
            texts: Vec::new(),
            values: Vec::new(),
        };
        for (t, v) in texts.into_iter().zip(values) {
            match levels.texts.iter().position(|s| *s == t) {
                Some(i) => levels.values[i].push(v),
                None => {
                    levels.texts.push(t);
                    levels.values.push(vec![v]);
                }
            }
        }
        Ok(levels)
    }
}

/// The distinct levels of a factor as printed, in order of first appearance.
#[derive(Debug, Clone)]
pub struct Levels {
    key: String,
    named: bool,
    /// The levels as printed.
    pub texts: Vec<String>,
    /// The numbers that print as each level (empty for names).
    values: Vec<Vec<f64>>,
}

impl Levels {
    /// The levels for a message: all of them, or the first twenty and how many there are.
    pub fn listed(&self) -> String {
        const SHOWN: usize = 20;
        if self.texts.len() <= SHOWN {
            self.texts.join(", ")
        } else {
            format!(
                "{}, ... ({} levels)",
                self.texts[..SHOWN].join(", "),
                self.texts.len()
            )
        }
    }

    /// The cells at level `text` (as printed), or `None` when the factor has no such level.
    pub fn at(&self, text: &str) -> Option<Expr> {
        let i = self.texts.iter().position(|t| t == text)?;
        if self.named {
            return Some(col(self.key.as_str()).eq(lit(text)));
        }
        self.values[i]
            .iter()
            .map(|&v| col(self.key.as_str()).cast(DataType::Float64).eq(lit(v)))
            .reduce(|a, b| a.or(b))
    }

    /// A level's rank in first-appearance order (the study's order of a named factor), to
    /// sort by.
    pub fn rank(&self) -> Expr {
        let mut rank = lit(self.texts.len() as u32);
        for (i, t) in self.texts.iter().enumerate().rev() {
            rank = when(self.at(t).unwrap_or(lit(false)))
                .then(lit(i as u32))
                .otherwise(rank);
        }
        rank
    }
}

/// The summary of a results folder as it stands: `summary.parquet` when it is at least as
/// new as every part (scanned, not read), otherwise computed from the parts written so far
/// (the study is running, was interrupted or is sharded), writing nothing. Its parts are
/// checked as `merge` checks them ([`crate::exec::check_parts_belong`]): a part of another
/// study or a damaged one is refused, not shown as the study's.
pub fn current_summary(dir: &Path, manifest: &Manifest) -> Result<Summary> {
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
        let unreadable = |e: &dyn std::fmt::Display| {
            UsageError(format!(
                "{}: not a readable summary: {e}; rebuild it with slosh merge {}",
                summary_file.display(),
                dir.display()
            ))
        };
        let path = PlRefPath::try_from_path(&summary_file).map_err(|e| unreadable(&e))?;
        let args = ScanArgsParquet {
            glob: false,
            ..Default::default()
        };
        let mut frame = LazyFrame::scan_parquet(path, args).map_err(|e| unreadable(&e))?;
        let schema = frame.collect_schema().map_err(|e| unreadable(&e))?;
        return Ok(Summary {
            frame,
            schema,
            source: Source::File,
            dir: dir.to_path_buf(),
            file: Some(summary_file),
        });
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
    let mut s = Summary::of_frame(df)?;
    s.source = Source::Parts {
        parts: parts.len() as u64,
        of: manifest.chunks,
    };
    s.dir = dir.to_path_buf();
    Ok(s)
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
pub fn chosen_metric(summary: &Summary, given: Option<&str>) -> Result<(String, bool)> {
    let steady = summary.has("srt_g_mean");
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

/// The columns of `metric`'s table, after the factors: `n`, the metric's mean, p05, p95 and
/// worst case (the largest LLTR, the smallest threshold), `p_wheel_lift` when the summary
/// has it, and `n_failed`.
pub fn table_columns(summary: &Summary, metric: &str) -> Vec<String> {
    let worst = if summary.has(&format!("{metric}_max")) {
        "max"
    } else {
        "min"
    };
    let mut columns = vec!["n".to_string()];
    columns.extend(["mean", "p05", "p95", worst].map(|s| format!("{metric}_{s}")));
    if summary.has("p_wheel_lift") {
        columns.push("p_wheel_lift".into());
    }
    columns.push("n_failed".into());
    columns
}

/// A comparison of `--where`: `KEY OP VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// The condition as given.
    pub text: String,
    /// A column of the summary.
    pub key: String,
    /// `=`, `!=`, `<`, `<=`, `>` or `>=`.
    pub op: &'static str,
    /// The value compared with.
    pub value: String,
}

impl Condition {
    /// Parses `KEY OP VALUE` (spaces around the operator allowed).
    pub fn parse(text: &str) -> Result<Condition> {
        let bad = || {
            UsageError(format!(
                "--where {text}: expected KEY OP VALUE with OP one of =, !=, <, <=, >, >= \
                 (e.g. --where 'lltr_max_max>0.8' or --where tank.cargo=rigid)"
            ))
        };
        let at = text.find(['=', '!', '<', '>']).ok_or_else(bad)?;
        let rest = &text[at..];
        let op = ["<=", ">=", "!=", "=", "<", ">"]
            .into_iter()
            .find(|op| rest.starts_with(op))
            .ok_or_else(bad)?;
        let key = text[..at].trim();
        let value = rest[op.len()..].trim();
        if key.is_empty() || value.is_empty() {
            return Err(bad().into());
        }
        Ok(Condition {
            text: text.to_string(),
            key: key.to_string(),
            op,
            value: value.to_string(),
        })
    }

    /// The cells that meet the condition. A factor is compared with `=` and `!=` as printed
    /// (a name, or a number to four significant digits, as `plot --at` compares it); other
    /// columns by number. A NaN statistic (a cell whose runs all failed) meets no
    /// comparison but `!=`.
    pub fn expr(&self, summary: &Summary, factors: &[String]) -> Result<Expr> {
        let Some(dtype) = summary.dtype(&self.key) else {
            return Err(UsageError(format!(
                "--where {}: {} is not a column of the summary; expected a factor ({}) or a \
                 column such as n, lltr_max_mean, p_wheel_lift",
                self.text,
                self.key,
                factors.join(", ")
            ))
            .into());
        };
        let equality = matches!(self.op, "=" | "!=");
        if factors.contains(&self.key) && equality {
            let levels = summary.levels(&self.key)?;
            let shown = match self.value.parse::<f64>() {
                Ok(v) if !levels.named => round_sig(v),
                _ => self.value.clone(),
            };
            let at = levels.at(&shown).ok_or_else(|| {
                UsageError(format!(
                    "--where {}: {} has no level {}; its levels are {}",
                    self.text,
                    self.key,
                    self.value,
                    levels.texts.join(", ")
                ))
            })?;
            return Ok(if self.op == "=" { at } else { at.not() });
        }
        if dtype == &DataType::String {
            return Err(UsageError(format!(
                "--where {}: {} holds names; expected = or != with one of its levels",
                self.text, self.key
            ))
            .into());
        }
        let v: f64 = self.value.parse().map_err(|_| {
            UsageError(format!(
                "--where {}: expected a number after {}, found {:?}",
                self.text, self.op, self.value
            ))
        })?;
        let c = col(self.key.as_str()).cast(DataType::Float64);
        let compared = match self.op {
            "=" => c.clone().eq(lit(v)),
            "!=" => c.clone().neq(lit(v)),
            "<" => c.clone().lt(lit(v)),
            "<=" => c.clone().lt_eq(lit(v)),
            ">" => c.clone().gt(lit(v)),
            _ => c.clone().gt_eq(lit(v)),
        };
        // polars orders NaN above every number; a statistic that does not exist meets no
        // bound.
        Ok(if self.op == "!=" {
            compared.or(c.is_nan())
        } else {
            compared.and(c.is_not_nan())
        })
    }
}

/// What `slosh show` asks of a summary.
#[derive(Debug, Clone, Default)]
pub struct Request {
    /// The factors, in study order.
    pub factors: Vec<String>,
    /// `--by`: these factors first, in their order of levels.
    pub by: Vec<String>,
    /// `--sort`: then these columns.
    pub sort: Vec<String>,
    /// `--desc`: the `--sort` columns largest first.
    pub descending: bool,
    /// `--where`: the cells kept.
    pub conditions: Vec<Condition>,
    /// At most this many rows (all when `None`).
    pub limit: Option<u64>,
}

/// The rows `slosh show` prints, in order, and how many cells there are.
pub struct Shown {
    /// The rows printed (the columns of `columns`).
    pub rows: DataFrame,
    /// Cells that meet the `--where` conditions.
    pub matched: u64,
    /// Cells of the summary.
    pub total: u64,
}

/// The cells of a request, sorted and limited in the query, so that only the rows shown
/// are ever held (a sort with a limit keeps the best rows as it reads). Ties, and a request
/// without a sort, keep cell order. `columns` are the summary columns shown after the
/// factors.
pub fn shown(summary: &Summary, request: &Request, columns: &[String]) -> Result<Shown> {
    for k in &request.sort {
        if !summary.has(k) {
            return Err(UsageError(format!(
                "--sort {k}: not a column of the summary; expected a factor ({}) or a column \
                 shown ({}), or another of the summary's columns",
                request.factors.join(", "),
                columns.join(", ")
            ))
            .into());
        }
    }
    let filter = request
        .conditions
        .iter()
        .map(|c| c.expr(summary, &request.factors))
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .reduce(|a, b| a.and(b));
    let total = summary.count(None)?;
    let matched = match &filter {
        Some(f) => summary.count(Some(f.clone()))?,
        None => total,
    };
    let sorted = !request.by.is_empty() || !request.sort.is_empty();
    let mut keys: Vec<Expr> = Vec::new();
    let mut descending: Vec<bool> = Vec::new();
    for (i, (k, desc)) in request
        .by
        .iter()
        .map(|k| (k, false))
        .chain(request.sort.iter().map(|k| (k, request.descending)))
        .enumerate()
    {
        let key = if summary.dtype(k) == Some(&DataType::String) {
            summary.levels(k)?.rank()
        } else {
            // NaN (a statistic that does not exist) last, whatever the direction.
            let c = col(k.as_str()).cast(DataType::Float64);
            when(c.clone().is_nan())
                .then(lit(polars::prelude::NULL).cast(DataType::Float64))
                .otherwise(c)
        };
        keys.push(key.alias(format!("__key{i}")));
        descending.push(desc);
    }
    let mut shown: Vec<String> = request.by.clone();
    shown.extend(
        request
            .factors
            .iter()
            .filter(|f| !request.by.contains(f))
            .cloned(),
    );
    shown.extend(columns.iter().cloned());
    let shown: Vec<Expr> = shown.iter().map(|c| col(c.as_str())).collect();
    let limited = |q: LazyFrame| match request.limit {
        Some(n) => q.limit(n.min(u32::MAX as u64) as _),
        None => q,
    };
    let kept = |q: LazyFrame| match &filter {
        Some(f) => q.filter(f.clone()),
        None => q,
    };
    let rows = if sorted {
        // Two passes: the sort keys and cell index alone find the rows shown (polars' sort
        // holds every row it sorts, so it sorts a few columns, not all), then only those
        // rows are read in full.
        let n_keys = keys.len();
        let mut by: Vec<Expr> = (0..n_keys)
            .map(|i| col(format!("__key{i}").as_str()))
            .collect();
        by.push(col("__row"));
        descending.push(false);
        let mut selected = vec![col("__row")];
        selected.extend(keys);
        let order = summary.collect(
            limited(
                kept(summary.frame().with_row_index("__row", None))
                    .select(selected)
                    .sort_by_exprs(
                        by,
                        SortMultipleOptions::new()
                            .with_order_descending_multi(descending)
                            .with_nulls_last(true),
                    ),
            )
            .select([col("__row")])
            .with_row_index("__rank", None),
        )?;
        summary.collect(
            summary
                .frame()
                .with_row_index("__row", None)
                .join(
                    order.lazy(),
                    [col("__row")],
                    [col("__row")],
                    JoinArgs::new(JoinType::Inner),
                )
                .sort(["__rank"], SortMultipleOptions::default())
                .select(shown),
        )?
    } else {
        summary.collect(limited(kept(summary.frame())).select(shown))?
    };
    Ok(Shown {
        rows,
        matched,
        total,
    })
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

    fn request(factors: &[&str]) -> Request {
        Request {
            factors: factors.iter().map(|f| f.to_string()).collect(),
            ..Default::default()
        }
    }

    #[test]
    fn show_sorts_filters_and_limits_in_the_query() {
        let s = Summary::of_frame(summary()).unwrap();
        let factors = ["maneuver.radius", "tank.cargo"];
        let columns = table_columns(&s, "lltr_max");
        assert_eq!(
            columns,
            [
                "n",
                "lltr_max_mean",
                "lltr_max_p05",
                "lltr_max_p95",
                "lltr_max_max",
                "p_wheel_lift",
                "n_failed"
            ]
        );
        let radii = |r: &Request| -> Vec<String> {
            let shown = shown(&s, r, &columns).unwrap();
            factor_texts(&shown.rows, "maneuver.radius").unwrap()
        };
        // The two worst cells, largest max first.
        let mut r = request(&factors);
        r.sort = vec!["lltr_max_max".into()];
        r.descending = true;
        r.limit = Some(2);
        let top = shown(&s, &r, &columns).unwrap();
        assert_eq!(f64_column(&top.rows, "lltr_max_max").unwrap(), [0.8, 0.5]);
        assert_eq!((top.matched, top.total), (4, 4));
        // Without a sort, the first cells in cell order.
        let mut r = request(&factors);
        r.limit = Some(3);
        assert_eq!(radii(&r), ["30", "30", "60"]);
        // A factor compared as printed (60.000000000000001 is 60), a statistic by number.
        let mut r = request(&factors);
        r.conditions = vec![
            Condition::parse("maneuver.radius = 60").unwrap(),
            Condition::parse("p_wheel_lift>0").unwrap(),
        ];
        let kept = shown(&s, &r, &columns).unwrap();
        assert_eq!((kept.matched, kept.total), (1, 4));
        assert_eq!(
            factor_texts(&kept.rows, "tank.cargo").unwrap(),
            ["sloshing"]
        );
        let mut r = request(&factors);
        r.conditions = vec![Condition::parse("tank.cargo!=sloshing").unwrap()];
        assert_eq!(shown(&s, &r, &columns).unwrap().matched, 2);
        // --by a named factor: the study's order of levels, then --sort within the groups.
        let mut r = request(&factors);
        r.by = vec!["tank.cargo".into()];
        r.sort = vec!["maneuver.radius".into()];
        r.descending = true;
        let by = shown(&s, &r, &columns).unwrap();
        assert_eq!(
            factor_texts(&by.rows, "tank.cargo").unwrap(),
            ["sloshing", "sloshing", "rigid", "rigid"]
        );
        assert_eq!(radii(&r), ["60", "30", "60", "30"]);
    }

    #[test]
    fn show_refuses_what_it_cannot_compare() {
        let s = Summary::of_frame(summary()).unwrap();
        let factors = ["maneuver.radius".to_string(), "tank.cargo".to_string()];
        for (text, mention) in [
            ("tank.fill", "expected KEY OP VALUE"),
            ("=0.5", "expected KEY OP VALUE"),
            ("tank.fill<", "expected KEY OP VALUE"),
        ] {
            let e = Condition::parse(text).unwrap_err().to_string();
            assert!(e.contains(mention), "{text}: {e}");
        }
        for (text, mention) in [
            ("tank.fill=0.5", "not a column of the summary"),
            ("maneuver.radius=45", "its levels are 30, 60"),
            ("tank.cargo<rigid", "holds names"),
            ("lltr_max_max>high", "expected a number"),
        ] {
            let c = Condition::parse(text).unwrap();
            let e = c.expr(&s, &factors).unwrap_err().to_string();
            assert!(e.contains(mention), "{text}: {e}");
        }
        let mut r = request(&["maneuver.radius", "tank.cargo"]);
        r.sort = vec!["nope".into()];
        let e = shown(&s, &r, &[]).err().unwrap().to_string();
        assert!(e.contains("--sort nope: not a column"), "{e}");
    }
}
