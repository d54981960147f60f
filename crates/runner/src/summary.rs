//! The per-cell summary of a results directory, in bounded memory.
//!
//! polars reads the parts, one at a time; the statistics are accumulated here. A polars
//! aggregation (group by cell, then mean, std, quantiles) materialises every row of the
//! columns it aggregates, so a study of a million runs would hold a million rows at the end
//! of a run whose chunks were otherwise streamed. Here, because a cell's runs are
//! consecutive (`run = cell * replicates + replicate`) and parts are read in run order, only
//! the cell being summarised is held, and for a cell too large to hold (more than
//! [`HELD_VALUES`] runs) the quantiles are found exactly in two passes: a histogram of the
//! values locates the bins of the ranks needed, and a second read of that cell's parts
//! collects the few values in those bins.
//!
//! Every reduction runs in run order, so the summary is the same bits whatever the number
//! of parts, their sizes or the order in which they were written. Finished cells are handed
//! on, and written, in batches ([`SUMMARY_BATCH_CELLS`]): the summary of ten million cells
//! holds a batch at a time.

use crate::results::{
    AXLE_LOAD_METRICS, AXLE_STAT_SUFFIXES, LLTR_METRICS, STAT_SUFFIXES, part_paths, summary_path,
};
use crate::stats::Z95;
use anyhow::{Context, Result, ensure};
use polars::prelude::{
    AnyValue, Column, DataFrame, ParquetCompression, ParquetReader, ParquetWriter, SerReader,
};
use std::fs::File;
use std::path::{Path, PathBuf};

/// Largest number of runs of one cell whose values are held to find its quantiles directly.
pub const HELD_VALUES: usize = 1 << 16;

/// Histogram bins over a metric's [`Summarised::range`] (values outside it are clamped into
/// the end bins, which keeps the bins ordered and the result exact).
const BINS: usize = 1 << 16;

/// A run column the summary gives statistics of.
#[derive(Debug, Clone, Copy)]
struct Summarised {
    /// The run column.
    name: &'static str,
    /// The span of its histogram's bins: where nearly all its values lie.
    range: (f64, f64),
    /// Suffixes of its statistics; the last is its worst case (`max` or `min`).
    suffixes: [&'static str; 6],
    /// Whether the worst case is the smallest value (axle loads) rather than the largest.
    worst_is_min: bool,
}

/// The metrics of a steady-state study's summary: the static rollover thresholds, sloshing
/// and rigid (g; the worst case is the smallest).
fn summarised_steady() -> Vec<Summarised> {
    ["srt_g", "srt_rigid_g"]
        .into_iter()
        .map(|name| Summarised {
            name,
            range: (0.0, 2.0),
            suffixes: AXLE_STAT_SUFFIXES,
            worst_is_min: true,
        })
        .collect()
}

/// Whether the parts are a steady-state study's (they carry the static rollover threshold).
fn steady_parts(first: &Path) -> Result<bool> {
    let file = File::open(first).with_context(|| format!("opening {}", first.display()))?;
    let schema = ParquetReader::new(file)
        .schema()
        .with_context(|| format!("reading {}", first.display()))?;
    Ok(schema.contains("srt_g"))
}

/// Every metric summarised, in column order: the LLTR metrics (in [0, 1]), then the axle-load
/// minima (fractions of the static loads: 1 at rest, at most 0 for an axle that unloaded,
/// above 1 only for an axle loaded over the whole run).
fn summarised() -> Vec<Summarised> {
    let lltr = LLTR_METRICS.iter().map(|&name| Summarised {
        name,
        range: (0.0, 1.0),
        suffixes: STAT_SUFFIXES,
        worst_is_min: false,
    });
    let axle = AXLE_LOAD_METRICS.iter().map(|&name| Summarised {
        name,
        range: (-2.0, 2.0),
        suffixes: AXLE_STAT_SUFFIXES,
        worst_is_min: true,
    });
    lltr.chain(axle).collect()
}

/// Quantiles reported, and their column suffixes.
const QUANTILES: [(f64, &str); 3] = [(0.05, "p05"), (0.50, "p50"), (0.95, "p95")];

/// Streaming statistics of one metric within one cell.
#[derive(Debug, Clone)]
struct MetricStats {
    /// The span of the histogram's bins.
    range: (f64, f64),
    worst_is_min: bool,
    n: u64,
    sum: f64,
    /// Welford's running mean and sum of squared deviations, for the standard deviation.
    mean: f64,
    m2: f64,
    /// The largest value, or the smallest where the worst case is the smallest.
    worst: f64,
    /// All values, while there are at most [`HELD_VALUES`].
    values: Vec<f64>,
    /// Counts per bin, once there are more.
    histogram: Option<Vec<u32>>,
}

fn bin(v: f64, (lo, hi): (f64, f64)) -> usize {
    (((v - lo) / (hi - lo) * BINS as f64) as isize).clamp(0, BINS as isize - 1) as usize
}

impl MetricStats {
    fn new(metric: &Summarised) -> Self {
        Self {
            range: metric.range,
            worst_is_min: metric.worst_is_min,
            n: 0,
            sum: 0.0,
            mean: 0.0,
            m2: 0.0,
            worst: 0.0,
            values: Vec::new(),
            histogram: None,
        }
    }

    /// The bin of `v`.
    fn bin(&self, v: f64) -> usize {
        bin(v, self.range)
    }

    fn push(&mut self, v: f64) {
        self.n += 1;
        self.sum += v;
        let delta = v - self.mean;
        self.mean += delta / self.n as f64;
        self.m2 += delta * (v - self.mean);
        self.worst = match (self.n, self.worst_is_min) {
            (1, _) => v,
            (_, false) => self.worst.max(v),
            (_, true) => self.worst.min(v),
        };
        let range = self.range;
        match &mut self.histogram {
            Some(h) => h[bin(v, range)] += 1,
            None if self.values.len() < HELD_VALUES => self.values.push(v),
            None => {
                let mut h = vec![0u32; BINS];
                for &x in self.values.iter().chain(std::iter::once(&v)) {
                    h[bin(x, range)] += 1;
                }
                self.values = Vec::new();
                self.histogram = Some(h);
            }
        }
    }

    /// The 0-based ranks whose values the quantiles need.
    fn ranks(&self) -> Vec<u64> {
        let mut r: Vec<u64> = QUANTILES
            .iter()
            .flat_map(|(q, _)| {
                let h = q * (self.n - 1) as f64;
                [h.floor() as u64, h.ceil() as u64]
            })
            .collect();
        r.sort_unstable();
        r.dedup();
        r
    }

    /// For histogram mode: each needed rank's bin and its rank within the bin.
    fn rank_bins(&self) -> Vec<(u64, usize, u64)> {
        let h = self.histogram.as_ref().expect("histogram mode");
        let mut out = Vec::new();
        let mut below = 0u64;
        let mut ranks = self.ranks().into_iter().peekable();
        for (b, &count) in h.iter().enumerate() {
            while let Some(&r) = ranks.peek() {
                if r < below + count as u64 {
                    out.push((r, b, r - below));
                    ranks.next();
                } else {
                    break;
                }
            }
            below += count as u64;
        }
        out
    }

    /// `[mean, std, p05, p50, p95, max]` (`min` last where the worst case is the smallest),
    /// given the values at the needed ranks.
    fn finish(&self, at_rank: &dyn Fn(u64) -> f64) -> [Option<f64>; 6] {
        if self.n == 0 {
            return [None; 6];
        }
        let n = self.n as f64;
        let std = (self.n >= 2).then(|| (self.m2 / (n - 1.0)).sqrt());
        let quantile = |q: f64| {
            // Linear interpolation between the order statistics around q (n - 1).
            let h = q * (n - 1.0);
            let (lo, hi) = (at_rank(h.floor() as u64), at_rank(h.ceil() as u64));
            lo + (h - h.floor()) * (hi - lo)
        };
        [
            Some(self.sum / n),
            std,
            Some(quantile(QUANTILES[0].0)),
            Some(quantile(QUANTILES[1].0)),
            Some(quantile(QUANTILES[2].0)),
            Some(self.worst),
        ]
    }
}

/// One cell being accumulated.
#[derive(Debug, Clone)]
struct CellStats {
    cell: u64,
    factors: Vec<AnyValue<'static>>,
    n_failed: u64,
    exceed: u64,
    lift: u64,
    unload: u64,
    outside: u64,
    metrics: Vec<MetricStats>,
    /// Parts (indices into the part list) holding this cell's runs.
    parts: (usize, usize),
}

/// The summary's output columns, filled cell by cell.
struct Output {
    cells: Vec<u64>,
    factors: Vec<Vec<AnyValue<'static>>>,
    n: Vec<u64>,
    stats: Vec<[Vec<Option<f64>>; 6]>,
    p: [Vec<Option<f64>>; 4],
    /// Wilson intervals `(lo, hi)` of `p_exceed` and `p_wheel_lift`.
    intervals: [Vec<Option<(f64, f64)>>; 2],
    n_failed: Vec<u64>,
}

/// The Wilson score interval (95 %) of a binomial proportion: `k` successes in `n` trials.
///
/// With `p = k / n` and `z` = [`Z95`](crate::stats::Z95), the interval is
/// `(p + z^2 / (2n) -+ z sqrt(p (1 - p) / n + z^2 / (4 n^2))) / (1 + z^2 / n)`, clamped to
/// [0, 1] (its ends are exactly 0 at `k = 0` and 1 at `k = n`). Unlike the normal
/// approximation it stays inside [0, 1] and keeps a positive width at `k = 0`, where a rare
/// event's estimate usually is. `None` for `n = 0`.
///
/// ```
/// let (lo, hi) = slosh_runner::summary::wilson_interval(0, 100).unwrap();
/// assert_eq!(lo, 0.0);
/// assert!((hi - 0.036_993_5).abs() < 1e-6);
/// ```
pub fn wilson_interval(k: u64, n: u64) -> Option<(f64, f64)> {
    crate::stats::wilson_interval(k, n, Z95)
}

/// The columns that name a summary's cells besides `cell`: a points design's `id` (when its
/// runs carry one), then the factors.
pub fn cell_keys(ids: bool, factor_names: &[String]) -> Vec<String> {
    let id = ids.then(|| crate::results::ID_COLUMN.to_string());
    id.into_iter().chain(factor_names.iter().cloned()).collect()
}

/// The columns a summary reads.
fn columns(factor_names: &[String], metrics: &[Summarised]) -> Vec<String> {
    let mut c = vec!["cell".to_string()];
    c.extend(factor_names.iter().cloned());
    c.extend(metrics.iter().map(|m| m.name.to_string()));
    c.push("wheel_lift".into());
    c.push("axle_unload".into());
    c.push("outside_linear_range".into());
    c
}

fn read_part(path: &Path, columns: &[String]) -> Result<DataFrame> {
    let file = File::open(path).with_context(|| format!("opening {}", path.display()))?;
    ParquetReader::new(file)
        .with_columns(Some(columns.to_vec()))
        .finish()
        .map_err(|e| crate::results::unreadable(path, e))
}

/// Cells of the summary held at a time: [`summarize_batches`] hands on the summary's rows in
/// batches of this many (about 1 kB a cell while they are built). It is the row-group size of
/// polars' Parquet writer, so that a summary written batch by batch has the row groups, and
/// the bytes, of one written whole.
pub const SUMMARY_BATCH_CELLS: usize = 512 * 512;

/// The summary of every part under `dir/runs/`, one row per cell in cell order (see
/// [`write_summary`] for the columns), as one table.
pub fn summarize(dir: &Path, factor_names: &[String], lltr_threshold: f64) -> Result<DataFrame> {
    let mut whole: Option<DataFrame> = None;
    summarize_batches(dir, factor_names, lltr_threshold, &mut |batch| {
        match &mut whole {
            None => whole = Some(batch),
            Some(w) => {
                w.vstack_mut(&batch)?;
            }
        }
        Ok(())
    })?;
    Ok(whole.expect("at least one batch"))
}

/// The summary of every part under `dir/runs/`, handed to `sink` in batches of consecutive
/// cells ([`SUMMARY_BATCH_CELLS`] at most; at least one batch, empty when no cell ran), so
/// that a summary of any number of cells is built in bounded memory.
pub fn summarize_batches(
    dir: &Path,
    factor_names: &[String],
    lltr_threshold: f64,
    sink: &mut dyn FnMut(DataFrame) -> Result<()>,
) -> Result<()> {
    summarize_in_batches_of(dir, factor_names, lltr_threshold, SUMMARY_BATCH_CELLS, sink)
}

fn summarize_in_batches_of(
    dir: &Path,
    factor_names: &[String],
    lltr_threshold: f64,
    batch_cells: usize,
    sink: &mut dyn FnMut(DataFrame) -> Result<()>,
) -> Result<()> {
    let parts = part_paths(dir)?;
    ensure!(
        !parts.is_empty(),
        "no completed result parts in {}",
        crate::results::runs_dir(dir).display()
    );
    let steady = steady_parts(&parts[0])?;
    let summarised = if steady {
        summarised_steady()
    } else {
        summarised()
    };
    let columns = columns(factor_names, &summarised);
    let second_pass: Vec<String> = std::iter::once("cell")
        .chain(summarised.iter().map(|m| m.name))
        .map(str::to_string)
        .collect();
    let empty = || Output {
        cells: Vec::new(),
        factors: vec![Vec::new(); factor_names.len()],
        n: Vec::new(),
        stats: (0..summarised.len()).map(|_| Default::default()).collect(),
        p: Default::default(),
        intervals: Default::default(),
        n_failed: Vec::new(),
    };
    let mut out = empty();
    let mut current: Option<CellStats> = None;
    for (part_index, path) in parts.iter().enumerate() {
        let df = read_part(path, &columns)?;
        let cell = df.column("cell")?.u64()?.clone();
        let metrics = summarised
            .iter()
            .map(|m| Ok(df.column(m.name)?.f64()?.clone()))
            .collect::<Result<Vec<_>>>()?;
        let lift = df.column("wheel_lift")?.bool()?.clone();
        let unload = df.column("axle_unload")?.bool()?.clone();
        let outside = df.column("outside_linear_range")?.bool()?.clone();
        for row in 0..df.height() {
            let c = cell.get(row).context("a run without a cell")?;
            if current.as_ref().is_none_or(|s| s.cell != c) {
                if let Some(done) = current.take() {
                    if done.cell >= c {
                        return Err(crate::error::UsageError(format!(
                            "{}: its runs are out of cell order, or repeat those of an \
                             earlier part: a damaged or copied part; remove it (a resumed run \
                             computes it again)",
                            path.display()
                        ))
                        .into());
                    }
                    finish_cell(done, &parts, &second_pass, &summarised, &mut out)?;
                    if out.cells.len() == batch_cells {
                        let full = std::mem::replace(&mut out, empty());
                        sink(build(full, factor_names, &summarised, steady)?)?;
                    }
                }
                let factors = factor_names
                    .iter()
                    .map(|f| Ok(df.column(f)?.get(row)?.into_static()))
                    .collect::<Result<Vec<_>>>()?;
                current = Some(CellStats {
                    cell: c,
                    factors,
                    n_failed: 0,
                    exceed: 0,
                    lift: 0,
                    unload: 0,
                    outside: 0,
                    metrics: summarised.iter().map(MetricStats::new).collect(),
                    parts: (part_index, part_index),
                });
            }
            let s = current.as_mut().expect("set above");
            s.parts.1 = part_index;
            // A run succeeded exactly when its metrics are present.
            let Some(lltr_max) = metrics[0].get(row) else {
                s.n_failed += 1;
                continue;
            };
            s.exceed += (lltr_max > lltr_threshold) as u64;
            s.lift += lift.get(row).unwrap_or(false) as u64;
            s.unload += unload.get(row).unwrap_or(false) as u64;
            s.outside += outside.get(row).unwrap_or(false) as u64;
            for (acc, values) in s.metrics.iter_mut().zip(&metrics) {
                acc.push(
                    values
                        .get(row)
                        .context("a successful run without a metric")?,
                );
            }
        }
    }
    if let Some(done) = current {
        finish_cell(done, &parts, &second_pass, &summarised, &mut out)?;
    }
    sink(build(out, factor_names, &summarised, steady)?)
}

/// Completes a cell: its quantiles (with a second pass over its parts when it was too
/// large to hold) and its output row.
fn finish_cell(
    s: CellStats,
    parts: &[PathBuf],
    columns: &[String],
    summarised: &[Summarised],
    out: &mut Output,
) -> Result<()> {
    // Second pass, only for metrics in histogram mode: collect the values in the bins
    // of the ranks needed, in run order.
    let wanted: Vec<Vec<(u64, usize, u64)>> = s
        .metrics
        .iter()
        .map(|m| {
            if m.histogram.is_some() {
                m.rank_bins()
            } else {
                Vec::new()
            }
        })
        .collect();
    let mut in_bins: Vec<Vec<(usize, f64)>> = vec![Vec::new(); s.metrics.len()];
    if wanted.iter().any(|w| !w.is_empty()) {
        for path in &parts[s.parts.0..=s.parts.1] {
            let df = read_part(path, columns)?;
            let cell = df.column("cell")?.u64()?.clone();
            for (k, m) in summarised.iter().enumerate() {
                if wanted[k].is_empty() {
                    continue;
                }
                let values = df.column(m.name)?.f64()?.clone();
                for row in 0..df.height() {
                    if cell.get(row) != Some(s.cell) {
                        continue;
                    }
                    if let Some(v) = values.get(row) {
                        let b = s.metrics[k].bin(v);
                        if wanted[k].iter().any(|(_, wb, _)| *wb == b) {
                            in_bins[k].push((b, v));
                        }
                    }
                }
            }
        }
    }
    let n_ok = s.metrics[0].n;
    out.cells.push(s.cell);
    for (col, v) in out.factors.iter_mut().zip(s.factors) {
        col.push(v);
    }
    out.n.push(n_ok);
    for (k, m) in s.metrics.iter().enumerate() {
        let stats = if m.histogram.is_none() {
            let mut sorted = m.values.clone();
            sorted.sort_by(f64::total_cmp);
            m.finish(&|r| sorted[r as usize])
        } else {
            let mut by_bin = in_bins[k].clone();
            by_bin.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let lookup = |rank: u64| -> f64 {
                let (_, b, within) = wanted[k]
                    .iter()
                    .find(|(r, _, _)| *r == rank)
                    .copied()
                    .expect("every needed rank was located");
                let start = by_bin.partition_point(|(bb, _)| *bb < b);
                by_bin[start + within as usize].1
            };
            m.finish(&lookup)
        };
        for (col, v) in out.stats[k].iter_mut().zip(stats) {
            col.push(v);
        }
    }
    let share = |count: u64| (n_ok > 0).then(|| count as f64 / n_ok as f64);
    out.p[0].push(share(s.exceed));
    out.p[1].push(share(s.lift));
    out.p[2].push(share(s.unload));
    out.p[3].push(share(s.outside));
    out.intervals[0].push(wilson_interval(s.exceed, n_ok));
    out.intervals[1].push(wilson_interval(s.lift, n_ok));
    out.n_failed.push(s.n_failed);
    Ok(())
}

fn build(
    out: Output,
    factor_names: &[String],
    summarised: &[Summarised],
    steady: bool,
) -> Result<DataFrame> {
    let height = out.cells.len();
    let mut cols: Vec<Column> = vec![Column::new("cell".into(), out.cells)];
    for (name, values) in factor_names.iter().zip(&out.factors) {
        cols.push(Column::new(name.as_str().into(), values.as_slice()));
    }
    cols.push(Column::new("n".into(), out.n));
    for (m, stats) in summarised.iter().zip(&out.stats) {
        for (suffix, values) in m.suffixes.iter().zip(stats) {
            cols.push(Column::new(format!("{}_{suffix}", m.name).into(), values));
        }
    }
    // A steady state has no time history: no lift, unload or exceedance to count.
    let probabilities: &[&str] = if steady {
        &[]
    } else {
        &[
            "p_exceed",
            "p_wheel_lift",
            "p_axle_unload",
            "p_outside_linear_range",
        ]
    };
    for (k, (name, values)) in probabilities.iter().zip(&out.p).enumerate() {
        cols.push(Column::new((*name).into(), values));
        if let Some(intervals) = out.intervals.get(k) {
            let lo: Vec<Option<f64>> = intervals.iter().map(|i| i.map(|i| i.0)).collect();
            let hi: Vec<Option<f64>> = intervals.iter().map(|i| i.map(|i| i.1)).collect();
            cols.push(Column::new(format!("{name}_lo").into(), lo));
            cols.push(Column::new(format!("{name}_hi").into(), hi));
        }
    }
    cols.push(Column::new("n_failed".into(), out.n_failed));
    Ok(DataFrame::new(height, cols)?)
}

/// Build and write DIR/summary.parquet from all parts; returns the summary DataFrame.
///
/// One row per cell, sorted by cell: `cell`, the factor columns, `n` (ok runs), for each
/// LLTR metric `_mean, _std, _p05, _p50, _p95, _max` over the ok runs (std with ddof 1,
/// null below two runs; quantiles by linear interpolation), for each axle-load minimum
/// (`axle_load_min_front`, `axle_load_min_rear`) `_mean, _std, _p05, _p50, _p95, _min`,
/// `p_exceed` (share of ok runs with `lltr_max` above the threshold) with its Wilson 95 %
/// interval `p_exceed_lo`, `p_exceed_hi` ([`wilson_interval`]; null where `n = 0`),
/// `p_wheel_lift` with `p_wheel_lift_lo`, `p_wheel_lift_hi`, then `p_axle_unload`,
/// `p_outside_linear_range` and `n_failed`.
///
/// The summary is built and written in batches of [`SUMMARY_BATCH_CELLS`] cells, so its
/// memory does not grow with the number of cells; the file is written under a temporary
/// name and renamed into place when complete.
pub fn write_summary(
    dir: &Path,
    factor_names: &[String],
    lltr_threshold: f64,
) -> Result<SummaryTotals> {
    let mut totals = SummaryTotals::default();
    crate::atomic::replace(&summary_path(dir), |file| {
        // Written as `write_parquet_atomic` writes a table (zstd, polars' row groups).
        let (mut file, mut writer) = (Some(file), None);
        summarize_batches(dir, factor_names, lltr_threshold, &mut |batch| {
            totals.cells += batch.height() as u64;
            let failed = batch.column("n_failed")?.u64()?;
            totals.failed += polars::prelude::ChunkAgg::sum(failed).unwrap_or(0);
            if writer.is_none() {
                writer = Some(
                    ParquetWriter::new(file.take().expect("the file, once"))
                        .with_compression(ParquetCompression::Zstd(None))
                        .batched(batch.schema())?,
                );
            }
            Ok(writer
                .as_mut()
                .expect("created above")
                .write_batch(&batch)?)
        })?;
        writer.expect("at least one batch").finish()?;
        Ok(())
    })?;
    Ok(totals)
}

/// What [`write_summary`] wrote.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SummaryTotals {
    /// Rows (cells) of the summary.
    pub cells: u64,
    /// Failed runs over every cell.
    pub failed: u64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::fixtures::*;
    use crate::results::read_runs;
    use std::fs;

    /// Writes the summary of `dir` and reads it back.
    fn written(dir: &Path) -> DataFrame {
        let totals = write_summary(dir, &factors(), 0.5).unwrap();
        let file = File::open(summary_path(dir)).unwrap();
        let df = ParquetReader::new(file).finish().unwrap();
        assert_eq!(totals.cells, df.height() as u64);
        df
    }

    #[test]
    fn a_summary_in_batches_is_the_summary_whole() {
        let tmp = tempfile::tempdir().unwrap();
        let data = dataset();
        write_chunks(tmp.path(), &[(0, &data[..3]), (1, &data[3..])]);
        let whole = summarize(tmp.path(), &factors(), 0.5).unwrap();
        assert_eq!(whole.height(), 3);
        for batch_cells in [1, 2, 3] {
            let mut batches = Vec::new();
            summarize_in_batches_of(tmp.path(), &factors(), 0.5, batch_cells, &mut |b| {
                batches.push(b);
                Ok(())
            })
            .unwrap();
            assert_eq!(batches.len(), 3usize.div_ceil(batch_cells));
            let mut joined = batches[0].clone();
            for b in &batches[1..] {
                joined.vstack_mut(b).unwrap();
            }
            assert!(
                joined.equals_missing(&whole),
                "{batch_cells}: {joined}\n{whole}"
            );
        }
    }

    #[test]
    fn summary_matches_hand_computed_values() {
        let tmp = tempfile::tempdir().unwrap();
        let data = dataset();
        write_chunks(tmp.path(), &[(0, &data[..3]), (1, &data[3..])]);
        let s = written(tmp.path());
        assert!(summary_path(tmp.path()).is_file());
        assert_eq!(s.height(), 3);

        let names: Vec<&str> = s.get_column_names().iter().map(|s| s.as_str()).collect();
        assert_eq!(
            &names[..4],
            ["cell", "tank.fill", "maneuver.speed_cov", "n"]
        );
        assert_eq!(names.len(), 4 + 7 * 6 + 9);
        assert_eq!(names[4], "lltr_max_mean");
        assert_eq!(names[33], "lltr_rear_mean_max");
        assert_eq!(names[34], "axle_load_min_front_mean");
        assert_eq!(names[45], "axle_load_min_rear_min");
        assert_eq!(
            &names[46..],
            [
                "p_exceed",
                "p_exceed_lo",
                "p_exceed_hi",
                "p_wheel_lift",
                "p_wheel_lift_lo",
                "p_wheel_lift_hi",
                "p_axle_unload",
                "p_outside_linear_range",
                "n_failed"
            ]
        );

        let close = |a: Option<f64>, b: f64| {
            let a = a.expect("value is null");
            assert!((a - b).abs() < 1e-12, "{a} != {b}");
        };
        assert_eq!(u64_at(&s, "cell", 0), Some(0));
        assert_eq!(f64_at(&s, "tank.fill", 0), Some(0.25));
        assert_eq!(u64_at(&s, "n", 0), Some(4));
        assert_eq!(u64_at(&s, "n_failed", 0), Some(1));
        close(f64_at(&s, "lltr_max_mean", 0), 0.5);
        close(f64_at(&s, "lltr_max_std", 0), (0.2f64 / 3.0).sqrt());
        // Linear interpolation at position q (n - 1) = 0.15, 1.5, 2.85.
        close(f64_at(&s, "lltr_max_p05", 0), 0.23);
        close(f64_at(&s, "lltr_max_p50", 0), 0.5);
        close(f64_at(&s, "lltr_max_p95", 0), 0.77);
        close(f64_at(&s, "lltr_max_max", 0), 0.8);
        close(f64_at(&s, "lltr_front_max_mean", 0), 0.25);
        close(f64_at(&s, "lltr_front_mean_max", 0), 0.2);
        close(f64_at(&s, "p_exceed", 0), 0.5);
        close(f64_at(&s, "p_wheel_lift", 0), 0.5);
        close(f64_at(&s, "p_outside_linear_range", 0), 0.25);
        // Wilson at 2 of 4 by hand: the centre (p + z^2/8) / (1 + z^2/4) is 1/2 and the
        // half-width z sqrt(1/16 + z^2/64) / (1 + z^2/4) simplifies to z / (2 sqrt(4 + z^2)).
        let z = 1.959_963_984_540_054_f64;
        let half = z / (2.0 * (4.0 + z * z).sqrt());
        assert!((half - 0.349_961).abs() < 1e-6);
        for p in ["p_exceed", "p_wheel_lift"] {
            close(f64_at(&s, &format!("{p}_lo"), 0), 0.5 - half);
            close(f64_at(&s, &format!("{p}_hi"), 0), 0.5 + half);
        }
        // Axle loads 1 - lltr_max (front) and 0.9 - lltr_max (rear), unloading above 0.75.
        close(f64_at(&s, "axle_load_min_front_mean", 0), 0.5);
        close(f64_at(&s, "axle_load_min_front_min", 0), 0.2);
        close(f64_at(&s, "axle_load_min_rear_min", 0), 0.1);
        close(f64_at(&s, "axle_load_min_rear_p05", 0), 0.9 - 0.77);
        close(f64_at(&s, "axle_load_min_rear_p95", 0), 0.9 - 0.23);
        close(f64_at(&s, "p_axle_unload", 0), 0.25);
        close(f64_at(&s, "axle_load_min_front_min", 2), 0.7);

        // All-failed cell: a row with n = 0 and null statistics.
        assert_eq!(u64_at(&s, "cell", 1), Some(1));
        assert_eq!(f64_at(&s, "tank.fill", 1), Some(0.5));
        assert_eq!(u64_at(&s, "n", 1), Some(0));
        assert_eq!(u64_at(&s, "n_failed", 1), Some(2));
        for c in [
            "lltr_max_mean",
            "lltr_max_std",
            "lltr_max_p05",
            "lltr_max_p95",
            "lltr_max_max",
            "p_exceed",
            "p_exceed_lo",
            "p_exceed_hi",
            "p_wheel_lift",
            "p_wheel_lift_hi",
        ] {
            assert_eq!(f64_at(&s, c, 1), None, "{c}");
        }

        // Single-run cell: quantiles are the value, std is null.
        assert_eq!(u64_at(&s, "n", 2), Some(1));
        close(f64_at(&s, "lltr_max_p05", 2), 0.3);
        close(f64_at(&s, "lltr_max_p95", 2), 0.3);
        assert_eq!(f64_at(&s, "lltr_max_std", 2), None);
        close(f64_at(&s, "p_exceed", 2), 0.0);
        // 0 of 1: from 0 to z^2 / (1 + z^2) = 0.7935.
        assert_eq!(f64_at(&s, "p_exceed_lo", 2), Some(0.0));
        close(f64_at(&s, "p_exceed_hi", 2), z * z / (1.0 + z * z));

        // The file holds the same frame.
        let back = ParquetReader::new(File::open(summary_path(tmp.path())).unwrap())
            .finish()
            .unwrap();
        assert!(back.equals_missing(&s));
    }

    #[test]
    fn wilson_intervals_by_hand() {
        assert_eq!(wilson_interval(3, 0), None);
        // 0 of n: [0, z^2 / (n + z^2)]; n of n: its mirror.
        let z2 = Z95 * Z95;
        assert_eq!(wilson_interval(0, 100), Some((0.0, z2 / (100.0 + z2))));
        let (lo, hi) = wilson_interval(100, 100).unwrap();
        assert_eq!(hi, 1.0);
        assert!((lo - 100.0 / (100.0 + z2)).abs() < 1e-15);
        // 15 of 100,000 (a wheel lift at 1.5e-4), worked out with the formula of the docs:
        // centre 1.69201e-4, half-width 7.8293e-5.
        let (lo, hi) = wilson_interval(15, 100_000).unwrap();
        assert!((lo - 9.0908e-5).abs() < 1e-9, "{lo}");
        assert!((hi - 2.47494e-4).abs() < 1e-9, "{hi}");
    }

    #[test]
    fn summary_is_independent_of_chunking_and_write_order() {
        // Values whose floating-point sums depend on the order of addition.
        let mut data = Vec::new();
        for run in 0..40u64 {
            let v = 0.1 + ((run * 7919) % 97) as f64 * 0.0123456789;
            let outcome = if run % 11 == 5 {
                Err("failed".to_owned())
            } else {
                Ok(metrics(v, run % 3 == 0))
            };
            // Cells are runs `cell * replicates ..`, as the design numbers them.
            data.push(rec(run, run / 10, run % 10, outcome));
        }
        let a = tempfile::tempdir().unwrap();
        write_chunks(a.path(), &[(0, &data[..17]), (1, &data[17..])]);
        // Parts always hold consecutive runs in run order (the executor writes them so);
        // their number, sizes and the order in which they were written vary.
        let b = tempfile::tempdir().unwrap();
        write_chunks(
            b.path(),
            &[
                (3, &data[25..]),
                (1, &data[5..12]),
                (2, &data[12..25]),
                (0, &data[..5]),
            ],
        );
        let sa = written(a.path());
        let sb = written(b.path());
        assert!(sa.equals_missing(&sb));
        assert_eq!(
            fs::read(summary_path(a.path())).unwrap(),
            fs::read(summary_path(b.path())).unwrap()
        );
        assert_eq!(read_runs(a.path()).unwrap().height(), 40);
    }

    #[test]
    fn histogram_quantiles_equal_sorted_ones() {
        // More values than are held, so the two-pass path runs; compare with a full sort.
        // Once for an LLTR metric, once for an axle-load minimum (whose values here also
        // fall outside its bins' range, into the end bins).
        let n = HELD_VALUES + 12_345;
        let unit: Vec<f64> = (0..n)
            .map(|i| ((i as u64 * 2_654_435_761) % 1_000_003) as f64 / 1_000_003.0)
            .collect();
        let metrics = summarised();
        for (metric, scale, offset) in [(&metrics[0], 1.0, 0.0), (&metrics[5], 5.0, -3.0)] {
            let values: Vec<f64> = unit.iter().map(|u| u * scale + offset).collect();
            let mut m = MetricStats::new(metric);
            for &v in &values {
                m.push(v);
            }
            assert!(m.histogram.is_some());
            let wanted = m.rank_bins();
            let mut in_bins: Vec<(usize, f64)> = values
                .iter()
                .filter(|v| wanted.iter().any(|(_, b, _)| *b == m.bin(**v)))
                .map(|&v| (m.bin(v), v))
                .collect();
            in_bins.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let lookup = |rank: u64| {
                let (_, b, within) = *wanted.iter().find(|(r, _, _)| *r == rank).unwrap();
                in_bins[in_bins.partition_point(|(bb, _)| *bb < b) + within as usize].1
            };
            let mut sorted = values.clone();
            sorted.sort_by(f64::total_cmp);
            let direct = m.finish(&|r| sorted[r as usize]);
            let two_pass = m.finish(&lookup);
            assert_eq!(direct, two_pass, "{}", metric.name);
            let worst = if metric.worst_is_min {
                sorted[0]
            } else {
                sorted[n - 1]
            };
            assert_eq!(direct[5], Some(worst), "{}", metric.name);
        }
    }
}
