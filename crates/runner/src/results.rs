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
pub use crate::study::points::ID_COLUMN;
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

/// The metric columns of a run part, in order (between the factor columns and `status`).
pub const METRIC_COLUMNS: [&str; 20] = [
    "lltr_max",
    "lltr_front_max",
    "lltr_rear_max",
    "lltr_front_mean",
    "lltr_rear_mean",
    "t_peak",
    "s_peak",
    "peak_axle",
    "wheel_lift",
    "t_lift",
    "s_lift",
    "lift_axle",
    "slosh_angle_roll_max",
    "slosh_angle_pitch_max",
    "outside_linear_range",
    "axle_load_min_front",
    "axle_load_min_rear",
    "axle_unload",
    "speed_mean",
    "speed_cov",
];

/// The metric columns of a steady-state study's runs, after [`METRIC_COLUMNS`] (which such a
/// run leaves null): the exact or linear static rollover threshold under the manoeuvre's
/// deceleration, sloshing and rigid, in g, and the wheel that lifts first.
pub const STEADY_METRIC_COLUMNS: [&str; 4] =
    ["srt_g", "srt_rigid_g", "srt_wheel", "srt_rigid_wheel"];

/// A steady-state run's metrics (see [`STEADY_METRIC_COLUMNS`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyMetrics {
    /// The static rollover threshold with the liquid sloshing, g.
    pub srt_g: f64,
    /// The static rollover threshold with the liquid frozen (rigid cargo), g.
    pub srt_rigid_g: f64,
    /// The wheel that lifts first with the liquid sloshing (`FL`, `RL`, ...).
    pub srt_wheel: &'static str,
    /// The wheel that lifts first with the liquid frozen.
    pub srt_rigid_wheel: &'static str,
}

/// An axle of the tanker (`as_str` gives the name stored in the results files).
pub use slosh_core::Axle;

/// The first wheel lift-off of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lift {
    /// Time of the lift-off (s).
    pub t: f64,
    /// Distance travelled at the lift-off (m).
    pub s: f64,
    /// Axle whose wheel lifted first.
    pub axle: Axle,
}

/// Metrics of one successful run (filled by the executor).
#[derive(Debug, Clone, PartialEq)]
pub struct RunMetricsRow {
    /// Maximum of |LLTR| over both axles and the whole run.
    pub lltr_max: f64,
    /// Maximum |LLTR| of the front axle.
    pub lltr_front_max: f64,
    /// Maximum |LLTR| of the rear axle.
    pub lltr_rear_max: f64,
    /// Time mean of |LLTR| of the front axle.
    pub lltr_front_mean: f64,
    /// Time mean of |LLTR| of the rear axle.
    pub lltr_rear_mean: f64,
    /// Time of the LLTR peak (s).
    pub t_peak: f64,
    /// Distance travelled at the LLTR peak (m).
    pub s_peak: f64,
    /// Axle on which the LLTR peak occurred.
    pub peak_axle: Axle,
    /// First wheel lift-off, if any.
    pub lift: Option<Lift>,
    /// Maximum roll angle of the liquid free surface (rad).
    pub slosh_angle_roll_max: f64,
    /// Maximum pitch angle of the liquid free surface (rad).
    pub slosh_angle_pitch_max: f64,
    /// Whether the slosh model left its range of validity during the run.
    pub outside_linear_range: bool,
    /// Smallest total front axle load over the run as a fraction of its static load (-).
    pub axle_load_min_front: f64,
    /// Smallest total rear axle load over the run as a fraction of its static load (-).
    pub axle_load_min_rear: f64,
    /// Whether an axle's total load fell to zero or below (the axle lifted as a whole).
    pub axle_unload: bool,
    /// Mean forward speed (m/s).
    pub speed_mean: f64,
    /// Coefficient of variation of the forward speed (-).
    pub speed_cov: f64,
    /// A steady-state run's metrics: then the fields above are not used (their columns are
    /// null).
    pub steady: Option<SteadyMetrics>,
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
    lltr_max: Vec<Option<f64>>,
    lltr_front_max: Vec<Option<f64>>,
    lltr_rear_max: Vec<Option<f64>>,
    lltr_front_mean: Vec<Option<f64>>,
    lltr_rear_mean: Vec<Option<f64>>,
    t_peak: Vec<Option<f64>>,
    s_peak: Vec<Option<f64>>,
    peak_axle: Vec<Option<&'static str>>,
    wheel_lift: Vec<Option<bool>>,
    t_lift: Vec<Option<f64>>,
    s_lift: Vec<Option<f64>>,
    lift_axle: Vec<Option<&'static str>>,
    slosh_angle_roll_max: Vec<Option<f64>>,
    slosh_angle_pitch_max: Vec<Option<f64>>,
    outside_linear_range: Vec<Option<bool>>,
    axle_load_min_front: Vec<Option<f64>>,
    axle_load_min_rear: Vec<Option<f64>>,
    axle_unload: Vec<Option<bool>>,
    speed_mean: Vec<Option<f64>>,
    speed_cov: Vec<Option<f64>>,
    status: Vec<String>,
    /// A subset study's place of each run in the simulation (see [`SUBSET_COLUMNS`]).
    subset: Option<SubsetColumns>,
    /// A steady-state study's metrics ([`STEADY_METRIC_COLUMNS`]).
    steady: Option<SteadyColumns>,
    /// The compartment fill columns' names and values.
    fill_names: Vec<String>,
    fills: Vec<Vec<Option<f64>>>,
    /// A points design's ids, by cell (the `id` column, see [`ChunkBuilder::with_ids`]).
    ids: Option<std::sync::Arc<Vec<String>>>,
}

#[derive(Debug, Clone, Default)]
struct SteadyColumns {
    srt_g: Vec<Option<f64>>,
    srt_rigid_g: Vec<Option<f64>>,
    srt_wheel: Vec<Option<&'static str>>,
    srt_rigid_wheel: Vec<Option<&'static str>>,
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
            lltr_max: f(capacity),
            lltr_front_max: f(capacity),
            lltr_rear_max: f(capacity),
            lltr_front_mean: f(capacity),
            lltr_rear_mean: f(capacity),
            t_peak: f(capacity),
            s_peak: f(capacity),
            peak_axle: f(capacity),
            wheel_lift: f(capacity),
            t_lift: f(capacity),
            s_lift: f(capacity),
            lift_axle: f(capacity),
            slosh_angle_roll_max: f(capacity),
            slosh_angle_pitch_max: f(capacity),
            outside_linear_range: f(capacity),
            axle_load_min_front: f(capacity),
            axle_load_min_rear: f(capacity),
            axle_unload: f(capacity),
            speed_mean: f(capacity),
            speed_cov: f(capacity),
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
        self.steady = Some(SteadyColumns::default());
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
        if let Some(c) = &mut self.steady {
            c.srt_g.push(steady.map(|s| s.srt_g));
            c.srt_rigid_g.push(steady.map(|s| s.srt_rigid_g));
            c.srt_wheel.push(steady.map(|s| s.srt_wheel));
            c.srt_rigid_wheel.push(steady.map(|s| s.srt_rigid_wheel));
        }
        match &r.outcome {
            Ok(m) if m.steady.is_some() => {
                // A steady state has no time history: its run columns are null.
                self.push_null_metrics();
                self.status.push(STATUS_OK.to_owned());
            }
            Ok(m) => {
                self.lltr_max.push(Some(m.lltr_max));
                self.lltr_front_max.push(Some(m.lltr_front_max));
                self.lltr_rear_max.push(Some(m.lltr_rear_max));
                self.lltr_front_mean.push(Some(m.lltr_front_mean));
                self.lltr_rear_mean.push(Some(m.lltr_rear_mean));
                self.t_peak.push(Some(m.t_peak));
                self.s_peak.push(Some(m.s_peak));
                self.peak_axle.push(Some(m.peak_axle.as_str()));
                self.wheel_lift.push(Some(m.lift.is_some()));
                self.t_lift.push(m.lift.map(|l| l.t));
                self.s_lift.push(m.lift.map(|l| l.s));
                self.lift_axle.push(m.lift.map(|l| l.axle.as_str()));
                self.slosh_angle_roll_max.push(Some(m.slosh_angle_roll_max));
                self.slosh_angle_pitch_max
                    .push(Some(m.slosh_angle_pitch_max));
                self.outside_linear_range.push(Some(m.outside_linear_range));
                self.axle_load_min_front.push(Some(m.axle_load_min_front));
                self.axle_load_min_rear.push(Some(m.axle_load_min_rear));
                self.axle_unload.push(Some(m.axle_unload));
                self.speed_mean.push(Some(m.speed_mean));
                self.speed_cov.push(Some(m.speed_cov));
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

    /// The nullable f64 metric columns (null for a failed run).
    /// Null in every run metric (a failed run's, or a steady state's, which has no time
    /// history).
    fn push_null_metrics(&mut self) {
        for c in self.float_metrics() {
            c.push(None);
        }
        self.peak_axle.push(None);
        self.lift_axle.push(None);
        self.wheel_lift.push(None);
        self.outside_linear_range.push(None);
        self.axle_unload.push(None);
    }

    fn float_metrics(&mut self) -> [&mut Vec<Option<f64>>; 15] {
        [
            &mut self.lltr_max,
            &mut self.lltr_front_max,
            &mut self.lltr_rear_max,
            &mut self.lltr_front_mean,
            &mut self.lltr_rear_mean,
            &mut self.t_peak,
            &mut self.s_peak,
            &mut self.t_lift,
            &mut self.s_lift,
            &mut self.slosh_angle_roll_max,
            &mut self.slosh_angle_pitch_max,
            &mut self.axle_load_min_front,
            &mut self.axle_load_min_rear,
            &mut self.speed_mean,
            &mut self.speed_cov,
        ]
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
        for c in self.float_metrics() {
            c.clear();
        }
        self.peak_axle.clear();
        self.lift_axle.clear();
        self.wheel_lift.clear();
        self.outside_linear_range.clear();
        self.axle_unload.clear();
        self.status.clear();
        if let Some(s) = &mut self.subset {
            *s = SubsetColumns::default();
        }
        if let Some(s) = &mut self.steady {
            *s = SteadyColumns::default();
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
        cols.push(Column::new("lltr_max".into(), &self.lltr_max));
        cols.push(Column::new("lltr_front_max".into(), &self.lltr_front_max));
        cols.push(Column::new("lltr_rear_max".into(), &self.lltr_rear_max));
        cols.push(Column::new("lltr_front_mean".into(), &self.lltr_front_mean));
        cols.push(Column::new("lltr_rear_mean".into(), &self.lltr_rear_mean));
        cols.push(Column::new("t_peak".into(), &self.t_peak));
        cols.push(Column::new("s_peak".into(), &self.s_peak));
        cols.push(Column::new("peak_axle".into(), &self.peak_axle));
        cols.push(Column::new("wheel_lift".into(), &self.wheel_lift));
        cols.push(Column::new("t_lift".into(), &self.t_lift));
        cols.push(Column::new("s_lift".into(), &self.s_lift));
        cols.push(Column::new("lift_axle".into(), &self.lift_axle));
        cols.push(Column::new(
            "slosh_angle_roll_max".into(),
            &self.slosh_angle_roll_max,
        ));
        cols.push(Column::new(
            "slosh_angle_pitch_max".into(),
            &self.slosh_angle_pitch_max,
        ));
        cols.push(Column::new(
            "outside_linear_range".into(),
            &self.outside_linear_range,
        ));
        cols.push(Column::new(
            "axle_load_min_front".into(),
            &self.axle_load_min_front,
        ));
        cols.push(Column::new(
            "axle_load_min_rear".into(),
            &self.axle_load_min_rear,
        ));
        cols.push(Column::new("axle_unload".into(), &self.axle_unload));
        cols.push(Column::new("speed_mean".into(), &self.speed_mean));
        cols.push(Column::new("speed_cov".into(), &self.speed_cov));
        if let Some(c) = &self.steady {
            cols.push(Column::new("srt_g".into(), &c.srt_g));
            cols.push(Column::new("srt_rigid_g".into(), &c.srt_rigid_g));
            cols.push(Column::new("srt_wheel".into(), &c.srt_wheel));
            cols.push(Column::new("srt_rigid_wheel".into(), &c.srt_rigid_wheel));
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

/// The folder `path` is in (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes `path` whole or not at all: `write` fills a new temporary file in the same folder
/// (named after the file and this process, so that two writers of one file never share it),
/// which is synced and renamed into place, and the folder synced; on an error the temporary
/// file is removed and `path` is as it was.
pub(crate) fn replace_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let parent = parent_dir(path);
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .with_context(|| format!("{} has no UTF-8 file name", path.display()))?;
    // A file named in a folder yet to make (`--out new/y.csv`) gets its folder, as results
    // folders and figures do; the commands check before computing that it can be made.
    fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
    let tmp = parent.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| -> anyhow::Result<()> {
        let mut file = create_new(&tmp)?;
        write(&mut file).with_context(|| format!("writing {}", tmp.display()))?;
        file.sync_all()
            .with_context(|| format!("syncing {}", tmp.display()))?;
        drop(file);
        fs::rename(&tmp, path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
        sync_dir(parent)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Writes `bytes` to `path` ([`replace_atomically`]).
pub(crate) fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    replace_atomically(path, |file| Ok(file.write_all(bytes)?))
}

/// [`write_parquet_atomic`] with file-level key-value metadata.
fn write_parquet_atomic_with(
    path: &Path,
    df: &mut DataFrame,
    metadata: &[(&str, &str)],
) -> anyhow::Result<()> {
    replace_atomically(path, |file| {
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

/// Creates the temporary file `path` afresh: a leftover of a killed writer with the same
/// process id is removed first, and `create_new` never opens a file through a link planted at
/// the name (it fails on any existing name, a link included), so a write into a results
/// folder never lands outside it.
pub(crate) fn create_new(path: &Path) -> anyhow::Result<File> {
    let _ = fs::remove_file(path);
    fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .with_context(|| format!("creating {}", path.display()))
}

/// Make a rename inside `dir` durable.
fn sync_dir(dir: &Path) -> anyhow::Result<()> {
    // Directories can be opened read-only and fsynced on Unix; elsewhere this is a
    // best effort.
    match File::open(dir) {
        Ok(d) => {
            if let Err(e) = d.sync_all()
                && cfg!(unix)
            {
                return Err(e).with_context(|| format!("syncing directory {}", dir.display()));
            }
            Ok(())
        }
        Err(e) if cfg!(unix) => {
            Err(e).with_context(|| format!("opening directory {}", dir.display()))
        }
        Err(_) => Ok(()),
    }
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
    // Written whole or not at all (`replace_atomically`, which also makes its folder): a
    // failure leaves no half file, and a link at the name is replaced, not written through.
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
            replace_atomically(path, |file| {
                ParquetWriter::new(file)
                    .with_compression(ParquetCompression::Zstd(None))
                    .finish(&mut df)?;
                Ok(())
            })?;
        }
        Some("csv") => replace_atomically(path, |file| {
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
            w.flush()?;
            Ok(())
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
pub(crate) mod fixtures {
    use super::*;

    pub(crate) fn factors() -> Vec<String> {
        vec!["tank.fill".to_owned(), "maneuver.speed_cov".to_owned()]
    }

    pub(crate) fn metrics(lltr_max: f64, lift: bool) -> RunMetricsRow {
        RunMetricsRow {
            lltr_max,
            lltr_front_max: lltr_max * 0.5,
            lltr_rear_max: lltr_max,
            lltr_front_mean: lltr_max * 0.25,
            lltr_rear_mean: lltr_max * 0.5,
            t_peak: 3.5,
            s_peak: 70.0,
            peak_axle: Axle::Rear,
            lift: lift.then_some(Lift {
                t: 3.25,
                s: 65.0,
                axle: Axle::Front,
            }),
            slosh_angle_roll_max: 0.1,
            slosh_angle_pitch_max: 0.02,
            outside_linear_range: lltr_max > 0.7,
            axle_load_min_front: 1.0 - lltr_max,
            axle_load_min_rear: 0.9 - lltr_max,
            axle_unload: lltr_max > 0.75,
            speed_mean: 20.0,
            steady: None,
            speed_cov: 0.01,
        }
    }

    pub(crate) fn rec(
        run: u64,
        cell: u64,
        replicate: u64,
        outcome: Result<RunMetricsRow, String>,
    ) -> RunRecord {
        RunRecord {
            run,
            cell,
            replicate,
            seed: 1000 + run,
            factors: vec![0.25 * (cell + 1) as f64, 0.1],
            outcome,
            fills: Vec::new(),
            place: None,
        }
    }

    /// Cell 0: lltr_max 0.2, 0.4, 0.6, 0.8 and one failed run; cell 1: two failed
    /// runs; cell 2: a single ok run.
    pub(crate) fn dataset() -> Vec<RunRecord> {
        vec![
            rec(0, 0, 0, Ok(metrics(0.2, false))),
            rec(1, 0, 1, Ok(metrics(0.8, true))),
            rec(2, 0, 2, Err("integrator diverged".to_owned())),
            rec(3, 0, 3, Ok(metrics(0.4, false))),
            rec(4, 0, 4, Ok(metrics(0.6, true))),
            rec(5, 1, 0, Err("bad fill".to_owned())),
            rec(6, 1, 1, Err("bad fill".to_owned())),
            rec(7, 2, 0, Ok(metrics(0.3, false))),
        ]
    }

    pub(crate) fn write_chunks(dir: &Path, chunks: &[(u64, &[RunRecord])]) {
        let mut b = ChunkBuilder::new(&factors(), 4);
        for (idx, runs) in chunks {
            b.clear();
            for r in *runs {
                b.push(r);
            }
            write_part(dir, *idx, &b, "test").unwrap();
        }
    }

    pub(crate) fn f64_at(df: &DataFrame, name: &str, i: usize) -> Option<f64> {
        df.column(name).unwrap().f64().unwrap().get(i)
    }

    pub(crate) fn u64_at(df: &DataFrame, name: &str, i: usize) -> Option<u64> {
        df.column(name).unwrap().u64().unwrap().get(i)
    }
}

#[cfg(test)]
mod tests {
    use super::fixtures::*;
    use super::*;
    use polars::prelude::{DataType, ParquetReader, SerReader};

    #[test]
    fn part_round_trip_keeps_nulls_and_schema() {
        let tmp = tempfile::tempdir().unwrap();
        let data = dataset();
        write_chunks(tmp.path(), &[(0, &data[..])]);
        let df = read_runs(tmp.path()).unwrap();
        assert_eq!(df.height(), data.len());

        let names: Vec<&str> = df.get_column_names().iter().map(|s| s.as_str()).collect();
        let mut expected = vec![
            "run",
            "cell",
            "replicate",
            "seed",
            "tank.fill",
            "maneuver.speed_cov",
        ];
        expected.extend(METRIC_COLUMNS);
        expected.push("status");
        assert_eq!(names, expected);

        // Run 2 failed: every metric is null, not NaN; status holds the message.
        for m in METRIC_COLUMNS {
            let c = df.column(m).unwrap();
            assert!(
                c.get(2).unwrap().is_null(),
                "{m} of the failed run is not null"
            );
        }
        assert_eq!(
            df.column("status").unwrap().str().unwrap().get(2),
            Some("integrator diverged")
        );
        assert_eq!(
            df.column("status").unwrap().str().unwrap().get(0),
            Some("ok")
        );
        // Factors of the failed run are kept.
        assert_eq!(f64_at(&df, "tank.fill", 2), Some(0.25));

        // Run 1 lifted, run 0 did not.
        assert_eq!(f64_at(&df, "lltr_max", 1), Some(0.8));
        assert_eq!(
            df.column("wheel_lift").unwrap().bool().unwrap().get(1),
            Some(true)
        );
        assert_eq!(
            df.column("wheel_lift").unwrap().bool().unwrap().get(0),
            Some(false)
        );
        assert_eq!(f64_at(&df, "t_lift", 1), Some(3.25));
        assert_eq!(f64_at(&df, "t_lift", 0), None);
        assert_eq!(
            df.column("lift_axle").unwrap().str().unwrap().get(1),
            Some("front")
        );
        assert_eq!(df.column("lift_axle").unwrap().str().unwrap().get(0), None);
        assert_eq!(
            df.column("peak_axle").unwrap().str().unwrap().get(0),
            Some("rear")
        );
        assert_eq!(u64_at(&df, "seed", 7), Some(1007));
        assert_eq!(df.column("run").unwrap().dtype(), &DataType::UInt64);
        assert_eq!(df.column("status").unwrap().null_count(), 0);
    }

    #[test]
    fn completed_chunks_ignores_tmp_files_and_stale_ones_are_removed_per_shard() {
        let tmp = tempfile::tempdir().unwrap();
        assert!(completed_chunks(tmp.path()).unwrap().is_empty());
        let data = dataset();
        write_chunks(
            tmp.path(),
            &[(0, &data[..2]), (7, &data[2..4]), (1_234_567, &data[4..])],
        );
        let runs = runs_dir(tmp.path());
        assert!(runs.join("part-000007.parquet").is_file());
        fs::write(runs.join(".part-000003.parquet.4242.tmp"), b"partial").unwrap();
        fs::write(runs.join(".part-000004.parquet.4243.tmp"), b"partial").unwrap();
        fs::write(runs.join("part-abc.parquet"), b"junk").unwrap();
        fs::write(runs.join("notes.txt"), b"junk").unwrap();
        let done = completed_chunks(tmp.path()).unwrap();
        assert_eq!(done.into_iter().collect::<Vec<_>>(), vec![0, 7, 1_234_567]);
        // A shard owning odd chunks cleans chunk 3's leftover, not chunk 4's.
        remove_stale_parts(tmp.path(), |c| c % 2 == 1).unwrap();
        assert!(!runs.join(".part-000003.parquet.4242.tmp").exists());
        assert!(runs.join(".part-000004.parquet.4243.tmp").exists());
        fs::remove_file(runs.join(".part-000004.parquet.4243.tmp")).unwrap();
        // No temporary file is left behind by write_part itself.
        assert!(
            fs::read_dir(&runs).unwrap().all(|e| !e
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".tmp"))
        );
        // Readers only see the real parts.
        assert_eq!(read_runs(tmp.path()).unwrap().height(), data.len());
    }

    #[test]
    fn chunk_builder_clear_keeps_capacity() {
        let mut b = ChunkBuilder::new(&factors(), 8);
        for r in dataset() {
            b.push(&r);
        }
        assert_eq!(b.len(), 8);
        b.clear();
        assert!(b.is_empty());
        assert!(b.run.capacity() >= 8 && b.factors[0].capacity() >= 8);
        assert_eq!(b.to_dataframe().unwrap().height(), 0);
    }

    #[test]
    fn history_round_trips_through_csv_and_parquet() {
        let tmp = tempfile::tempdir().unwrap();
        let t = [0.0, 0.1, 0.2, 1.0 / 3.0];
        let f = [1.0e-17, -2.5, f64::MAX, 123456.789];
        let cols: [(&str, &[f64]); 2] = [("t", &t), ("force, FL", &f)];

        let csv = tmp.path().join("h.csv");
        write_history(&csv, &cols).unwrap();
        let text = fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("t,\"force, FL\""));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 4);
        for (i, row) in rows.iter().enumerate() {
            assert_eq!(row[0].to_bits(), t[i].to_bits());
            assert_eq!(row[1].to_bits(), f[i].to_bits());
        }

        let pq = tmp.path().join("h.parquet");
        write_history(&pq, &cols).unwrap();
        let df = ParquetReader::new(File::open(&pq).unwrap())
            .finish()
            .unwrap();
        assert_eq!(df.height(), 4);
        let back: Vec<f64> = df
            .column("force, FL")
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect();
        assert_eq!(back, f);

        assert!(write_history(&tmp.path().join("h.txt"), &cols).is_err());
        let short: [(&str, &[f64]); 2] = [("t", &t), ("x", &f[..2])];
        assert!(write_history(&tmp.path().join("h2.csv"), &short).is_err());
    }
}
