//! `slosh evaluate`: a study as a function `f(X)` of a table of points, for the drivers of
//! sensitivity and reliability studies (SALib, OpenTURNS, UQpy; see docs/python.md).
//!
//! The study gives everything but the factors; each row of `--points` is a run (with all
//! threads, in SIMD lanes, exactly as `slosh run` computes it), and the output has a row per
//! point, in the points' order: its `id` (the table's, or the row index from 0) and the
//! chosen run columns. Nothing is written before every point is known to be good.

use super::check_new_file;
use crate::error::UsageError;
use crate::exec::{self, Computer, PartRules};
use crate::results::{self, ChunkBuilder, ID_COLUMN, RunRecord};
use crate::study::{PointsInput, Study};
use anyhow::{Context, Result};
use clap::Args;
use polars::prelude::{AnyValue, Column, DataFrame};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Args)]
#[command(
    after_help = "The points' columns are study keys (tank.fill, maneuver.radius, ...; a named key such as tank.cargo by its level names), with an optional id (kept in the output) and seed (the run's seed; otherwise it derives from the study seed and the row index, as for every design). The output is a row per point, in the points' order: id (or the row index from 0), then the metrics; in CSV booleans are 1 and 0, a failed run's metrics are empty (exit code 1), and numbers read back to the same bits.\n\nExamples:\n  slosh evaluate studies/python/brake_turn.toml --points X.csv --metrics lltr_max,wheel_lift --out Y.csv\n  printf 'maneuver.radius,tank.fill\\n60,0.5\\n' | slosh evaluate studies/python/brake_turn.toml --points - --out -\n  slosh evaluate studies/brake_points.toml --points studies/brake_points.csv --out Y.parquet"
)]
pub(super) struct EvaluateArgs {
    /// The study file (TOML): everything but the factors (no [sweep]; no [design], or a
    /// points design, whose table --points replaces).
    study: PathBuf,
    /// The points: a CSV or Parquet table, one row a point, one column per study key (a
    /// named key by its level names), and optional `id` and `seed` columns; `-` reads CSV
    /// from standard input.
    #[arg(long)]
    points: String,
    /// The run columns to return, comma-separated (default: lltr_max; srt_g for a steady
    /// state). Any column of a run: lltr_max, wheel_lift, axle_load_min_front, status, ...
    #[arg(long, value_delimiter = ',')]
    metrics: Vec<String>,
    /// Output: a .csv or .parquet file, or `-` for CSV on standard output.
    #[arg(long)]
    out: String,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    threads: Option<u32>,
    /// Overwrite `--out` when it exists.
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Where the output goes.
enum Output {
    Stdout,
    Csv(PathBuf),
    Parquet(PathBuf),
}

/// Points computed and written at a time (bounds the records held in memory).
const POINTS_PER_PIECE: u64 = 1 << 16;

pub(super) fn cmd_evaluate(a: EvaluateArgs) -> Result<ExitCode> {
    let output = match a.out.as_str() {
        "-" => Output::Stdout,
        out => {
            let path = PathBuf::from(out);
            let ext = path
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            let output = match ext.as_deref() {
                Some("csv") => Output::Csv(path.clone()),
                Some("parquet") => Output::Parquet(path.clone()),
                _ => {
                    return Err(UsageError(format!(
                        "--out {out}: expected a file name ending in .csv or .parquet, or - \
                         for CSV on standard output"
                    ))
                    .into());
                }
            };
            check_new_file("--out", &path, a.force)?;
            output
        }
    };
    let points = PointsInput::read(&a.points, Path::new("."))
        .map_err(|e| UsageError(format!("--points {e}")))?;
    let pool = super::threads_pool(a.threads)?;
    let study = pool.install(|| Study::load_with_points(&a.study, Some(points)))?;
    drop(pool);
    if study.design.replicates() > 1 {
        return Err(UsageError(format!(
            "{}: replicates = {}: slosh evaluate runs each point once; expected replicates = 1 \
             (repeat a point in the table, with a seed of its own, to run it again)",
            study.path.display(),
            study.design.replicates()
        ))
        .into());
    }
    let columns = run_columns(&study)?;
    let metrics = if a.metrics.is_empty() {
        vec![
            if study.is_steady() {
                "srt_g"
            } else {
                "lltr_max"
            }
            .to_string(),
        ]
    } else {
        a.metrics.iter().map(|m| m.trim().to_string()).collect()
    };
    for (k, m) in metrics.iter().enumerate() {
        if metrics[..k].contains(m) {
            return Err(UsageError(format!(
                "--metrics {m:?}: given twice: expected each metric once"
            ))
            .into());
        }
        if m.is_empty() || !columns.iter().any(|c| c == m) || m == ID_COLUMN {
            return Err(UsageError(format!(
                "--metrics {m:?}: not a column of this study's runs: expected some of {}",
                columns.join(", ")
            ))
            .into());
        }
    }

    let n = study.design.n_runs();
    let threads = exec::worker_threads(a.threads.map(|t| t as usize), n.min(POINTS_PER_PIECE));
    let computer = Computer::new(&study, threads)?;
    let progress = exec::progress_bar(!a.quiet, n);
    let mut table: Option<DataFrame> = None;
    let (mut failed, mut first_failure) = (0u64, None);
    for start in (0..n).step_by(POINTS_PER_PIECE as usize) {
        let records = computer.compute(start..(start + POINTS_PER_PIECE).min(n), &progress);
        for r in &records {
            if let Err(e) = &r.outcome {
                failed += 1;
                first_failure.get_or_insert_with(|| (r.cell, e.clone()));
            }
        }
        let piece = select(&study, &records, &metrics)?;
        match &mut table {
            None => table = Some(piece),
            Some(t) => {
                t.vstack_mut(&piece)?;
            }
        }
    }
    progress.finish_and_clear();
    let mut table = table.expect("at least one point");
    match &output {
        Output::Stdout => {
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            write_csv(&table, &mut lock).context("writing to standard output")?;
            lock.flush().context("writing to standard output")?;
        }
        Output::Csv(path) => {
            let mut bytes = Vec::new();
            write_csv(&table, &mut bytes)?;
            crate::atomic::write_bytes(path, &bytes)?;
        }
        Output::Parquet(path) => results::write_parquet_atomic(path, &mut table)?,
    }
    if let Some((cell, e)) = first_failure {
        eprintln!(
            "warning: {failed} of {n} point(s) failed (their metrics are empty); the first, \
             row {}: {e}",
            cell + 1
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// The columns of the study's runs that a metric may name (all but the run's identity).
fn run_columns(study: &Study) -> Result<Vec<String>> {
    Ok(PartRules::of_study(study)?
        .columns
        .into_iter()
        .map(|(name, _)| name)
        .filter(|c| !matches!(c.as_str(), "run" | "cell" | "replicate"))
        .collect())
}

/// The output rows of `records` (consecutive points): `id` (the table's, or the row index)
/// and the metrics, from the columns a part of them would hold.
fn select(study: &Study, records: &[RunRecord], metrics: &[String]) -> Result<DataFrame> {
    let mut chunk = ChunkBuilder::new(&study.factor_names(), records.len())
        .with_labels(study.factors.iter().map(|f| f.labels.clone()).collect())
        .with_fill_columns(study.fill_columns.clone())
        .with_ids(study.point_ids.clone());
    if study.is_steady() {
        chunk = chunk.with_steady_columns();
    }
    for r in records {
        chunk.push(r);
    }
    let all = chunk.to_dataframe()?;
    let id = match &study.point_ids {
        Some(_) => all.column(ID_COLUMN)?.clone(),
        None => {
            let rows: Vec<u64> = records.iter().map(|r| r.cell).collect();
            Column::new(ID_COLUMN.into(), rows)
        }
    };
    let mut columns = vec![id];
    for m in metrics {
        columns.push(all.column(m)?.clone());
    }
    Ok(DataFrame::new(records.len(), columns)?)
}

/// The table as CSV: a header, then a row per point; numbers in the shortest form that reads
/// back to the same bits, booleans as 1 and 0 (so that a numeric reader takes every column),
/// missing values (a failed run's metrics) as empty fields.
fn write_csv(table: &DataFrame, out: &mut dyn std::io::Write) -> Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(table.get_column_names().iter().map(|n| n.as_str()))?;
    let columns = table.columns();
    let mut row: Vec<String> = Vec::with_capacity(columns.len());
    for i in 0..table.height() {
        row.clear();
        for c in columns {
            row.push(match c.get(i)? {
                AnyValue::Null => String::new(),
                AnyValue::Boolean(b) => u8::from(b).to_string(),
                // Debug of f64 is the shortest string that parses back exactly (with an
                // exponent for very large and very small values).
                AnyValue::Float64(x) => format!("{x:?}"),
                AnyValue::String(s) => s.to_string(),
                AnyValue::StringOwned(s) => s.to_string(),
                other => other.to_string(),
            });
        }
        w.write_record(&row)?;
    }
    w.flush()?;
    Ok(())
}
