//! Parquet results layer: per-run chunk files, the per-cell summary and single-run
//! time histories.
//!
//! Layout of a study's results directory `DIR/`:
//!
//! - `runs/part-NNNNNN.parquet`: one file per chunk of consecutive runs, one row per
//!   run, columns `run, cell, replicate, seed` (u64), for a points design whose table has
//!   ids the run's `id` (string), for a sensitivity design the run's
//!   place (Saltelli: `scramble`, `sample` (u64) and `block` (`"A"`, `"B"`, `"AB_<i>"`,
//!   `"BA_<i>"`); Morris: `trajectory`, `step` (u64)), one f64 column per factor (named
//!   by its dotted key), then the metric columns (see [`METRIC_COLUMNS`]) and `status`
//!   (`"ok"` or the error message of a failed run). Every metric of a failed run is
//!   null (never NaN).
//! - `summary.parquet`: one row per cell, sorted by cell (see [`crate::summary::write_summary`]).
//!
//! Parts are written atomically (hidden temporary file, fsync, rename, directory
//! fsync), so a part that exists under its final name is always complete: this is
//! what makes [`completed_chunks`] a safe basis for resuming an interrupted study.

use std::collections::BTreeSet;
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, bail, ensure};
// Explicit imports: the polars prelude's `PolarsContext::with_context` would clash
// with `anyhow::Context`.
use polars::prelude::{
    Column, DataFrame, DataType, KeyValueMetadata, LazyFrame, ParquetCompression, ParquetReader,
    ParquetWriter, PlRefPath, PolarsResult, ScanArgsParquet, SerReader, SortMultipleOptions,
};

use crate::error::UsageError;
pub use crate::metrics::{
    Axle, Lift, METRIC_COLUMNS, RunMetricsRow, STEADY_METRIC_COLUMNS, SteadyMetrics,
};
use crate::metrics::{MetricBuffer, RUN_METRICS, STEADY_METRICS};
/// The name of the column of a points design's row id (after `seed`).
pub const ID_COLUMN: &str = "id";
use slosh_sampler::DesignPlace;

/// The saved state of a subset study in its results directory (which marks the folder as a
/// subset study's; see [`crate::analysis::rare_event`]).
pub const SUBSET_STATE_FILE: &str = "subset_state.json";
/// Sub-directory of a results directory that holds the run parts.
pub const RUNS_DIR: &str = "runs";
/// File name of the per-cell summary inside a results directory.
pub const SUMMARY_FILE: &str = "summary.parquet";
/// Value of the `status` column for a successful run.
pub const STATUS_OK: &str = "ok";

/// The LLTR metrics that the summary aggregates, in column order.
pub const LLTR_METRICS: [&str; 5] = [
    "lltr_max",
    "lltr_front_max",
    "lltr_rear_max",
    "lltr_front_mean",
    "lltr_rear_mean",
];

/// Suffixes of the statistics computed for each of [`LLTR_METRICS`], in column order.
pub const STAT_SUFFIXES: [&str; 6] = ["mean", "std", "p05", "p50", "p95", "max"];

/// The axle-load metrics that the summary aggregates after [`LLTR_METRICS`], in column
/// order. Their worst case is the smallest value, so their statistics end in `min` (see
/// [`AXLE_STAT_SUFFIXES`]).
pub const AXLE_LOAD_METRICS: [&str; 2] = ["axle_load_min_front", "axle_load_min_rear"];

/// Suffixes of the statistics computed for each of [`AXLE_LOAD_METRICS`], in column order.
pub const AXLE_STAT_SUFFIXES: [&str; 6] = ["mean", "std", "p05", "p50", "p95", "min"];

/// The level of a categorical factor that a design value picks: a grid's values are the
/// level indices, a random design's draws on `[0, levels]` are rounded down (each level
/// equally likely).
pub fn level_index(value: f64, levels: usize) -> usize {
    (value as usize).min(levels.saturating_sub(1))
}

/// One run of a study: its identity, factor values and outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Global run index.
    pub run: u64,
    /// Design cell (combination of factor levels) of the run.
    pub cell: u64,
    /// Replicate index within the cell.
    pub replicate: u64,
    /// Random seed of the run.
    pub seed: u64,
    /// Factor values, in the order of the builder's factor names.
    pub factors: Vec<f64>,
    /// The metrics, or the error message of a failed run.
    pub outcome: Result<RunMetricsRow, String>,
    /// The run's place in a sensitivity design (`None` for grids and random designs).
    pub place: Option<DesignPlace>,
    /// Each compartment's fill as simulated, from the front, when the study has fill
    /// columns ([`ChunkBuilder::with_fill_columns`]; `None` past the run's compartments).
    pub fills: Vec<Option<f64>>,
}

/// Which place columns the parts of a study carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlaceColumns {
    /// None (grids and random designs).
    #[default]
    None,
    /// `scramble`, `sample`, `block` (Saltelli designs).
    Saltelli,
    /// `trajectory`, `step` (Morris designs).
    Morris,
}

impl PlaceColumns {
    /// The place columns of a design's parts.
    pub fn of(design: &slosh_sampler::Design) -> PlaceColumns {
        if design.saltelli().is_some() {
            PlaceColumns::Saltelli
        } else if design.morris().is_some() {
            PlaceColumns::Morris
        } else {
            PlaceColumns::None
        }
    }
}

/// Columnar accumulator for one chunk (reused between chunks: clear() keeps capacity).
pub struct ChunkBuilder {
    factor_names: Vec<String>,
    /// Level names of categorical factors (their values are level indices).
    labels: Vec<Option<Vec<String>>>,
    run: Vec<u64>,
    cell: Vec<u64>,
    replicate: Vec<u64>,
    seed: Vec<u64>,
    places: PlaceColumns,
    place_a: Vec<u64>,
    place_b: Vec<u64>,
    block: Vec<String>,
    factors: Vec<Vec<f64>>,
    /// The columns of [`RUN_METRICS`], in its order.
    metrics: Vec<MetricBuffer>,
    status: Vec<String>,
    /// A subset study's place of each run in the simulation (see [`SUBSET_COLUMNS`]).
    subset: Option<SubsetColumns>,
    /// A steady-state study's metrics (the columns of [`STEADY_METRICS`]).
    steady: Option<Vec<MetricBuffer>>,
    /// The compartment fill columns' names and values.
    fill_names: Vec<String>,
    fills: Vec<Vec<Option<f64>>>,
    /// A points design's ids, by cell (the `id` column, see [`ChunkBuilder::with_ids`]).
    ids: Option<std::sync::Arc<Vec<String>>>,
}

/// The columns a subset study's runs carry after `status`: `level`, `chain`, `step` (u32) and
/// `accepted` (bool), see [`ChunkBuilder::with_subset_columns`].
pub const SUBSET_COLUMNS: [&str; 4] = ["level", "chain", "step", "accepted"];

/// A run's place in a subset simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SubsetPlace {
    /// Level (0: the independent runs).
    pub level: u32,
    /// Chain of the level (level 0: the run's index).
    pub chain: u32,
    /// Step along the chain (level 0: 0).
    pub step: u32,
    /// Whether the chain moved to the run (always true on level 0).
    pub accepted: bool,
}

#[derive(Debug, Clone, Default)]
struct SubsetColumns {
    level: Vec<u32>,
    chain: Vec<u32>,
    step: Vec<u32>,
    accepted: Vec<bool>,
}

impl ChunkBuilder {
    /// An empty builder for runs with the given factor columns, with room for
    /// `capacity` runs.
    pub fn new(factor_names: &[String], capacity: usize) -> Self {
        fn f<T>(capacity: usize) -> Vec<T> {
            Vec::with_capacity(capacity)
        }
        Self {
            factor_names: factor_names.to_vec(),
            labels: vec![None; factor_names.len()],
            run: f(capacity),
            cell: f(capacity),
            replicate: f(capacity),
            seed: f(capacity),
            places: PlaceColumns::None,
            place_a: Vec::new(),
            place_b: Vec::new(),
            block: Vec::new(),
            factors: factor_names
                .iter()
                .map(|_| Vec::with_capacity(capacity))
                .collect(),
            metrics: RUN_METRICS
                .iter()
                .map(|m| MetricBuffer::new(m.kind, capacity))
                .collect(),
            status: f(capacity),
            subset: None,
            steady: None,
            fill_names: Vec::new(),
            fills: Vec::new(),
            ids: None,
        }
    }

    /// Adds the columns of [`STEADY_METRIC_COLUMNS`] (a steady-state study).
    pub fn with_steady_columns(mut self) -> Self {
        self.steady = Some(
            STEADY_METRICS
                .iter()
                .map(|m| MetricBuffer::new(m.kind, 0))
                .collect(),
        );
        self
    }

    /// Adds the `id` column after `seed`: a points design's ids, by cell (`None` adds
    /// nothing).
    pub fn with_ids(mut self, ids: Option<std::sync::Arc<Vec<String>>>) -> Self {
        self.ids = ids;
        self
    }

    /// Adds a column per name after the factor columns, holding each run's
    /// [`RunRecord::fills`] (the compartments' fills as simulated).
    pub fn with_fill_columns(mut self, names: Vec<String>) -> Self {
        self.fills = vec![Vec::new(); names.len()];
        self.fill_names = names;
        self
    }

    /// Adds the columns of [`SUBSET_COLUMNS`]; runs are then appended with
    /// [`ChunkBuilder::push_subset`].
    pub fn with_subset_columns(mut self) -> Self {
        self.subset = Some(SubsetColumns::default());
        self
    }

    /// Appends one run of a subset study with its place in the simulation.
    ///
    /// # Panics
    /// If the builder has no subset columns, or as [`ChunkBuilder::push`].
    pub fn push_subset(&mut self, r: &RunRecord, place: SubsetPlace) {
        self.push(r);
        let s = self
            .subset
            .as_mut()
            .expect("a builder made with_subset_columns");
        s.level.push(place.level);
        s.chain.push(place.chain);
        s.step.push(place.step);
        s.accepted.push(place.accepted);
    }

    /// Declares categorical factors: where `labels[i]` is given, factor `i`'s values are
    /// level indices and its column holds the level names instead.
    pub fn with_labels(mut self, labels: Vec<Option<Vec<String>>>) -> Self {
        assert_eq!(
            labels.len(),
            self.factor_names.len(),
            "one entry per factor"
        );
        self.labels = labels;
        self
    }

    /// Declares the place columns of a sensitivity design (every pushed record must then
    /// carry a place of that design).
    pub fn with_places(mut self, places: PlaceColumns) -> Self {
        self.places = places;
        self
    }

    /// The factor column names, in order.
    pub fn factor_names(&self) -> &[String] {
        &self.factor_names
    }

    /// Append one run.
    ///
    /// # Panics
    /// If `r.factors` does not have one value per factor name (a programming error
    /// of the caller, not a data error).
    pub fn push(&mut self, r: &RunRecord) {
        assert_eq!(
            r.factors.len(),
            self.factor_names.len(),
            "run {}: {} factor values for {} factor columns",
            r.run,
            r.factors.len(),
            self.factor_names.len()
        );
        self.run.push(r.run);
        self.cell.push(r.cell);
        self.replicate.push(r.replicate);
        self.seed.push(r.seed);
        match (self.places, &r.place) {
            (PlaceColumns::None, _) => {}
            (PlaceColumns::Saltelli, Some(DesignPlace::Saltelli(p))) => {
                self.place_a.push(p.scramble);
                self.place_b.push(p.sample);
                self.block.push(p.block.to_string());
            }
            (PlaceColumns::Morris, Some(DesignPlace::Morris(p))) => {
                self.place_a.push(p.trajectory);
                self.place_b.push(p.step);
            }
            (places, place) => panic!("run {}: place {place:?} for {places:?} columns", r.run),
        }
        for (col, &v) in self.factors.iter_mut().zip(&r.factors) {
            col.push(v);
        }
        for (k, col) in self.fills.iter_mut().enumerate() {
            col.push(r.fills.get(k).copied().flatten());
        }
        let steady = r.outcome.as_ref().ok().and_then(|m| m.steady);
        if let Some(columns) = &mut self.steady {
            for (c, m) in columns.iter_mut().zip(&STEADY_METRICS) {
                match &steady {
                    Some(s) => c.push((m.value)(s)),
                    None => c.push_null(),
                }
            }
        }
        match &r.outcome {
            Ok(m) if m.steady.is_some() => {
                // A steady state has no time history: its run columns are null.
                self.push_null_metrics();
                self.status.push(STATUS_OK.to_owned());
            }
            Ok(m) => {
                for (c, metric) in self.metrics.iter_mut().zip(&RUN_METRICS) {
                    c.push((metric.value)(m));
                }
                self.status.push(STATUS_OK.to_owned());
            }
            Err(msg) => {
                self.push_null_metrics();
                // An empty message would read as neither "ok" nor an error.
                self.status.push(if msg.is_empty() {
                    "error".to_owned()
                } else {
                    msg.clone()
                });
            }
        }
    }

    /// Null in every run metric (a failed run's, or a steady state's, which has no time
    /// history).
    fn push_null_metrics(&mut self) {
        for c in &mut self.metrics {
            c.push_null();
        }
    }

    /// Number of runs in the chunk.
    pub fn len(&self) -> usize {
        self.run.len()
    }

    /// Whether the chunk holds no runs.
    pub fn is_empty(&self) -> bool {
        self.run.is_empty()
    }

    /// Remove all runs, keeping the allocated capacity.
    pub fn clear(&mut self) {
        self.run.clear();
        self.cell.clear();
        self.replicate.clear();
        self.seed.clear();
        self.place_a.clear();
        self.place_b.clear();
        self.block.clear();
        for c in &mut self.factors {
            c.clear();
        }
        for c in &mut self.metrics {
            c.clear();
        }
        self.status.clear();
        if let Some(s) = &mut self.subset {
            *s = SubsetColumns::default();
        }
        for c in self.steady.iter_mut().flatten() {
            c.clear();
        }
        for c in &mut self.fills {
            c.clear();
        }
    }

    /// The chunk as a DataFrame with the run-part schema (column order as documented
    /// in the module docs).
    pub fn to_dataframe(&self) -> anyhow::Result<DataFrame> {
        let n = self.len();
        let mut cols: Vec<Column> =
            Vec::with_capacity(4 + self.factors.len() + METRIC_COLUMNS.len() + 1);
        cols.push(Column::new("run".into(), &self.run));
        cols.push(Column::new("cell".into(), &self.cell));
        cols.push(Column::new("replicate".into(), &self.replicate));
        cols.push(Column::new("seed".into(), &self.seed));
        if let Some(ids) = &self.ids {
            let id: Vec<&str> = self
                .cell
                .iter()
                .map(|&c| ids[c as usize].as_str())
                .collect();
            cols.push(Column::new(ID_COLUMN.into(), id));
        }
        match self.places {
            PlaceColumns::None => {}
            PlaceColumns::Saltelli => {
                cols.push(Column::new("scramble".into(), &self.place_a));
                cols.push(Column::new("sample".into(), &self.place_b));
                let block: Vec<&str> = self.block.iter().map(String::as_str).collect();
                cols.push(Column::new("block".into(), block));
            }
            PlaceColumns::Morris => {
                cols.push(Column::new("trajectory".into(), &self.place_a));
                cols.push(Column::new("step".into(), &self.place_b));
            }
        }
        for ((name, values), labels) in self
            .factor_names
            .iter()
            .zip(&self.factors)
            .zip(&self.labels)
        {
            match labels {
                Some(l) => {
                    let names: Vec<&str> = values
                        .iter()
                        .map(|&v| l[level_index(v, l.len())].as_str())
                        .collect();
                    cols.push(Column::new(name.as_str().into(), names));
                }
                None => cols.push(Column::new(name.as_str().into(), values)),
            }
        }
        for (name, values) in self.fill_names.iter().zip(&self.fills) {
            cols.push(Column::new(name.as_str().into(), values));
        }
        for (c, m) in self.metrics.iter().zip(&RUN_METRICS) {
            cols.push(c.to_column(m.name));
        }
        for (c, m) in self.steady.iter().flatten().zip(&STEADY_METRICS) {
            cols.push(c.to_column(m.name));
        }
        let status: Vec<&str> = self.status.iter().map(String::as_str).collect();
        cols.push(Column::new("status".into(), status));
        if let Some(s) = &self.subset {
            cols.push(Column::new("level".into(), &s.level));
            cols.push(Column::new("chain".into(), &s.chain));
            cols.push(Column::new("step".into(), &s.step));
            cols.push(Column::new("accepted".into(), &s.accepted));
        }
        Ok(DataFrame::new(n, cols)?)
    }
}

/// `DIR/runs`.
pub fn runs_dir(dir: &Path) -> PathBuf {
    dir.join(RUNS_DIR)
}

/// Creates `DIR/runs` unless it is there, as a folder of the results folder itself: a
/// `runs` that is a link (to another user's folder, say) or a file is refused (exit code 2),
/// so that no part is written through it.
pub fn create_runs_dir(dir: &Path) -> anyhow::Result<()> {
    let runs = runs_dir(dir);
    // Another shard may create it at the same moment.
    if let Err(e) = fs::create_dir(&runs)
        && e.kind() != std::io::ErrorKind::AlreadyExists
    {
        return Err(e).with_context(|| format!("creating {}", runs.display()));
    }
    match fs::symlink_metadata(&runs) {
        Ok(meta) if meta.is_dir() => Ok(()),
        Ok(meta) => Err(UsageError(format!(
            "{}: is {}, not a folder of the results folder: slosh writes its parts only into \
             a folder of its own; remove it, or choose another --out",
            runs.display(),
            if meta.file_type().is_symlink() {
                "a symbolic link"
            } else {
                "a file"
            }
        ))
        .into()),
        Err(e) => Err(e).with_context(|| format!("creating {}", runs.display())),
    }
}

/// `DIR/summary.parquet`.
pub fn summary_path(dir: &Path) -> PathBuf {
    dir.join(SUMMARY_FILE)
}

/// File name of chunk `chunk_index`: `part-NNNNNN.parquet` (zero-padded to 6 digits).
pub fn part_file_name(chunk_index: u64) -> String {
    format!("part-{chunk_index:06}.parquet")
}

/// `DIR/runs/part-NNNNNN.parquet`.
pub fn part_path(dir: &Path, chunk_index: u64) -> PathBuf {
    runs_dir(dir).join(part_file_name(chunk_index))
}

/// Chunk index of a completed part's file name, `None` for any other name
/// (temporary files start with a dot and end in `.tmp`, so they never match).
pub(crate) fn parse_part_name(name: &str) -> Option<u64> {
    let digits = name.strip_prefix("part-")?.strip_suffix(".parquet")?;
    if digits.len() < 6 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// Whether `name` is one of our temporary part files (`.part-*.parquet.tmp`).
/// Chunk index of a temporary part `.part-NNNNNN.parquet.<pid>.tmp`.
fn tmp_part_index(name: &str) -> Option<u64> {
    let rest = name.strip_prefix(".part-")?.strip_suffix(".tmp")?;
    let (digits, _) = rest.split_once(".parquet")?;
    digits.parse().ok()
}

/// Deletes the temporary files that killed writers left for the chunks `owned` selects.
///
/// Only a shard's own chunks are cleaned: another shard may be writing its parts into the
/// same directory right now.
pub fn remove_stale_parts(dir: &Path, owned: impl Fn(u64) -> bool) -> anyhow::Result<()> {
    let runs = runs_dir(dir);
    let Ok(entries) = fs::read_dir(&runs) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        if let Some(idx) = entry.file_name().to_str().and_then(tmp_part_index)
            && owned(idx)
        {
            let _ = fs::remove_file(entry.path());
        }
    }
    Ok(())
}

/// Write `df` to `path` atomically: a hidden temporary file beside it, fsync, rename,
/// fsync of the directory. A crash leaves either the old state or the complete file.
pub(crate) fn write_parquet_atomic(path: &Path, df: &mut DataFrame) -> anyhow::Result<()> {
    write_parquet_atomic_with(path, df, &[])
}

/// [`write_parquet_atomic`] with file-level key-value metadata.
fn write_parquet_atomic_with(
    path: &Path,
    df: &mut DataFrame,
    metadata: &[(&str, &str)],
) -> anyhow::Result<()> {
    crate::atomic::replace(path, |file| {
        let metadata = (!metadata.is_empty()).then(|| {
            KeyValueMetadata::from_static(
                metadata
                    .iter()
                    .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
                    .collect(),
            )
        });
        ParquetWriter::new(file)
            .with_key_value_metadata(metadata)
            .with_compression(ParquetCompression::Zstd(None))
            // One row group per file: chunks are small and readers scan whole files.
            .with_row_group_size(Some(df.height().max(1)))
            .finish(df)?;
        Ok(())
    })
}

/// Write a chunk atomically: write `runs/.part-NNNNNN.parquet.tmp` (hidden, not matched by readers), fsync, rename to `runs/part-NNNNNN.parquet`, fsync the directory.
///
/// An existing part of the same index is replaced.
pub fn write_part(
    dir: &Path,
    chunk_index: u64,
    chunk: &ChunkBuilder,
    fingerprint: &str,
) -> anyhow::Result<()> {
    let runs = runs_dir(dir);
    fs::create_dir_all(&runs).with_context(|| format!("creating {}", runs.display()))?;
    let mut df = chunk.to_dataframe()?;
    write_parquet_atomic_with(
        &part_path(dir, chunk_index),
        &mut df,
        &[(FINGERPRINT_KEY, fingerprint)],
    )
}

/// The key of a part's file-level metadata that holds the fingerprint of the study that
/// wrote it (see [`crate::study::Study::fingerprint`]).
pub const FINGERPRINT_KEY: &str = "slosh.study_fingerprint";

/// The study fingerprint a part was written with (`None` for a part without one).
pub fn part_fingerprint(path: &Path) -> anyhow::Result<Option<String>> {
    let file = File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut reader = ParquetReader::new(file);
    let meta = reader.get_metadata().map_err(|e| unreadable(path, e))?;
    Ok(meta.key_value_metadata().as_ref().and_then(|kv| {
        kv.iter()
            .find(|kv| kv.key == FINGERPRINT_KEY)
            .and_then(|kv| kv.value.clone())
    }))
}

/// The columns of a part with their types, in order, as its footer says. The names are the
/// Parquet schema's (the columns the file holds); the types are those of the Arrow schema
/// that writers store beside it, unless that schema names other columns (a file rewritten
/// with its old metadata), whose columns then have no type here (`Null`).
pub fn part_columns(path: &Path) -> anyhow::Result<Vec<(String, DataType)>> {
    let file = File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut reader = ParquetReader::new(file);
    let stored: Vec<String> = reader
        .get_metadata()
        .map_err(|e| unreadable(path, e))?
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().to_string())
        .collect();
    let schema = reader.schema().map_err(|e| unreadable(path, e))?;
    let typed: Vec<(String, DataType)> = schema
        .iter_values()
        .map(|f| (f.name.to_string(), DataType::from_arrow_field(f)))
        .collect();
    if typed.iter().map(|(n, _)| n).eq(stored.iter()) {
        Ok(typed)
    } else {
        Ok(stored.into_iter().map(|n| (n, DataType::Null)).collect())
    }
}

/// The `run` column of a part.
pub fn part_runs(path: &Path) -> anyhow::Result<Vec<u64>> {
    let file = File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let df = ParquetReader::new(file)
        .with_columns(Some(vec!["run".into()]))
        .finish()
        .map_err(|e| unreadable(path, e))?;
    let runs = df
        .column("run")
        .and_then(|c| c.u64())
        .map_err(|e| unreadable(path, e))?;
    Ok(runs.into_no_null_iter().collect())
}

/// A part that cannot be read: damaged (truncated, edited) or not a part at all, which is
/// the user's to remove (exit code 2).
pub(crate) fn unreadable(path: &Path, e: impl std::fmt::Display) -> anyhow::Error {
    UsageError(format!(
        "{}: not a readable Parquet part: {e}; remove it (a resumed run computes it again)",
        path.display()
    ))
    .into()
}

/// The columns of the parts of a study with the factors `names` (`labels`: the level names
/// of a categorical factor, whose column holds them as text), the place columns `places`
/// and, for a subset study, the columns of [`SUBSET_COLUMNS`]; then the compartments' fill
/// columns `fill_columns` and, for a steady-state study, [`STEADY_METRIC_COLUMNS`]: those
/// [`ChunkBuilder`] writes.
pub fn expected_part_columns(
    names: &[String],
    labels: Vec<Option<Vec<String>>>,
    places: PlaceColumns,
    subset: bool,
    fill_columns: Vec<String>,
    steady: bool,
    ids: bool,
) -> anyhow::Result<Vec<(String, DataType)>> {
    let mut chunk = ChunkBuilder::new(names, 0)
        .with_labels(labels)
        .with_places(places)
        .with_fill_columns(fill_columns)
        .with_ids(ids.then(Default::default));
    if subset {
        chunk = chunk.with_subset_columns();
    }
    if steady {
        chunk = chunk.with_steady_columns();
    }
    Ok(chunk
        .to_dataframe()?
        .schema()
        .iter()
        .map(|(name, dtype)| (name.to_string(), dtype.clone()))
        .collect())
}

/// Chunk indices already complete on disk (files `runs/part-*.parquet` only; temporary
/// files of writes in flight or killed are ignored, see [`remove_stale_parts`]). A missing
/// `runs/` directory means no chunk is complete.
pub fn completed_chunks(dir: &Path) -> anyhow::Result<BTreeSet<u64>> {
    let runs = runs_dir(dir);
    let mut done = BTreeSet::new();
    let entries = match fs::read_dir(&runs) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(done),
        Err(e) => return Err(e).with_context(|| format!("listing {}", runs.display())),
    };
    for entry in entries {
        let entry = entry.with_context(|| format!("listing {}", runs.display()))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if let Some(idx) = parse_part_name(name)
            && entry.file_type().map(|t| t.is_file()).unwrap_or(false)
        {
            done.insert(idx);
        }
    }
    Ok(done)
}

/// Paths of all completed parts, in chunk order.
pub fn part_paths(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let runs = runs_dir(dir);
    let mut parts = Vec::new();
    let entries = match fs::read_dir(&runs) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("listing {}", runs.display())),
    };
    for entry in entries {
        let entry = entry.with_context(|| format!("listing {}", runs.display()))?;
        if let Some(idx) = entry.file_name().to_str().and_then(parse_part_name) {
            parts.push((idx, entry.path()));
        }
    }
    parts.sort();
    Ok(parts.into_iter().map(|(_, p)| p).collect())
}

/// A lazy scan over all completed parts (no globbing: the file list is ours, so
/// temporary files can never be picked up).
pub fn scan_runs(dir: &Path) -> anyhow::Result<LazyFrame> {
    let paths = part_paths(dir)?;
    if paths.is_empty() {
        bail!("no completed result parts in {}", runs_dir(dir).display());
    }
    let paths = paths
        .iter()
        .map(|p| PlRefPath::try_from_path(p))
        .collect::<PolarsResult<Vec<_>>>()?;
    let args = ScanArgsParquet {
        glob: false,
        ..Default::default()
    };
    Ok(LazyFrame::scan_parquet_files(paths.into(), args)?)
}

/// All runs, sorted by run (for tests and small studies).
pub fn read_runs(dir: &Path) -> anyhow::Result<DataFrame> {
    let df = scan_runs(dir)?
        .sort(["run"], SortMultipleOptions::default())
        .collect()
        .with_context(|| format!("reading runs of {}", dir.display()))?;
    Ok(df)
}

/// A single run's time history: named f64 columns of equal length, written to .parquet or .csv by extension (CSV: header line, then rows; full-precision floats, e.g. via `{}` Display of f64 which round-trips). Errors on unknown extension.
///
/// In CSV, non-finite values are written as `NaN`, `inf` and `-inf` (Rust's
/// spelling, which `str::parse::<f64>` reads back); header names containing a comma,
/// quote or line break are quoted.
pub fn write_history(path: &Path, columns: &[(&str, &[f64])]) -> anyhow::Result<()> {
    let n = columns.first().map_or(0, |(_, v)| v.len());
    for (name, v) in columns {
        ensure!(
            v.len() == n,
            "history column {name:?} has {} values, expected {n}",
            v.len()
        );
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("parquet") => {
            let cols = columns
                .iter()
                .map(|(name, v)| Column::new((*name).into(), *v))
                .collect();
            let mut df = DataFrame::new(n, cols)?;
            crate::atomic::replace(path, |file| {
                ParquetWriter::new(file)
                    .with_compression(ParquetCompression::Zstd(None))
                    .finish(&mut df)?;
                Ok(())
            })?;
        }
        Some("csv") => crate::atomic::replace(path, |file| {
            let mut w = BufWriter::new(file);
            let header: Vec<String> = columns.iter().map(|(name, _)| csv_field(name)).collect();
            writeln!(w, "{}", header.join(","))?;
            for i in 0..n {
                for (j, (_, v)) in columns.iter().enumerate() {
                    if j > 0 {
                        w.write_all(b",")?;
                    }
                    // Display of f64 is the shortest string that parses back exactly.
                    write!(w, "{}", v[i])?;
                }
                w.write_all(b"\n")?;
            }
            Ok(w.flush()?)
        })?,
        _ => bail!(
            "unknown history file extension of {} (expected .parquet or .csv)",
            path.display()
        ),
    }
    Ok(())
}

/// Quote a CSV header field when needed (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// Test fixtures shared by the results and summary tests: a small dataset of runs
/// (ok, failed, lifted) and helpers to write it as parts and read cells back.
#[cfg(test)]
pub(crate) mod fixtures;

#[cfg(test)]
mod tests;
