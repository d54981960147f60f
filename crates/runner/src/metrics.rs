//! The metrics of a run: what a run's row holds ([`RunMetricsRow`]) and one table of its
//! columns ([`RUN_METRICS`], [`STEADY_METRICS`]) that drives everything that names them: the
//! parts' columns and their order, the row builder, the metrics a sensitivity analysis or a
//! subset simulation may take, and the lookup of a metric's value by name. Adding a metric is
//! a field of [`RunMetricsRow`] and one entry of [`RUN_METRICS`].
//!
//! ```
//! use slosh_runner::metrics::{METRIC_COLUMNS, RUN_METRICS, analysis_columns, subset_metrics};
//! assert_eq!(METRIC_COLUMNS[0], "lltr_max");
//! assert_eq!(RUN_METRICS.len(), METRIC_COLUMNS.len());
//! // A subset simulation takes a number every successful run has; an analysis takes those
//! // and the indicators too.
//! assert!(subset_metrics().contains(&"lltr_max") && !subset_metrics().contains(&"wheel_lift"));
//! assert!(analysis_columns().contains(&"wheel_lift") && analysis_columns().contains(&"srt_g"));
//! ```

use polars::prelude::Column;

/// How a metric is stored: its Parquet column's type (each nullable: a failed run's metrics
/// are null).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MetricKind {
    /// A float (`f64`).
    Float,
    /// A flag (`bool`).
    Flag,
    /// A name (a string: an axle, a wheel).
    Name,
}

/// A metric's value in one run (`None` where the run has none, e.g. the time of a lift-off
/// that did not happen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MetricValue {
    /// Of a [`MetricKind::Float`] metric.
    Float(Option<f64>),
    /// Of a [`MetricKind::Flag`] metric.
    Flag(Option<bool>),
    /// Of a [`MetricKind::Name`] metric.
    Name(Option<&'static str>),
}

impl MetricValue {
    /// The value as a number, if it is a float that the run has.
    pub fn as_f64(self) -> Option<f64> {
        match self {
            MetricValue::Float(v) => v,
            _ => None,
        }
    }
}

/// What a sensitivity analysis and a subset simulation may take of a metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Use {
    /// A number that every successful run has: a subset simulation's `Y`, and an analysis'.
    Subset,
    /// A number or a flag every run of its kind has: an analysis may take it (a flag as 0/1).
    Analysis,
    /// Only recorded (a name, or a number not every run has).
    Recorded,
}

/// One metric column, of the metrics `T` of a run.
pub struct MetricColumn<T> {
    /// The column's name.
    pub name: &'static str,
    /// Its type.
    pub kind: MetricKind,
    /// Who may take it.
    pub used: Use,
    /// Its value in a run's metrics.
    pub value: fn(&T) -> MetricValue,
}

const fn column<T>(
    name: &'static str,
    kind: MetricKind,
    used: Use,
    value: fn(&T) -> MetricValue,
) -> MetricColumn<T> {
    MetricColumn {
        name,
        kind,
        used,
        value,
    }
}

use MetricKind::{Flag, Float, Name};
use MetricValue as V;

/// The metric columns of every run part, in column order (between the factor columns and
/// `status`). A steady-state run leaves them null.
pub const RUN_METRICS: [MetricColumn<RunMetricsRow>; 20] = [
    column("lltr_max", Float, Use::Subset, |m| {
        V::Float(Some(m.lltr_max))
    }),
    column("lltr_front_max", Float, Use::Subset, |m| {
        V::Float(Some(m.lltr_front_max))
    }),
    column("lltr_rear_max", Float, Use::Subset, |m| {
        V::Float(Some(m.lltr_rear_max))
    }),
    column("lltr_front_mean", Float, Use::Subset, |m| {
        V::Float(Some(m.lltr_front_mean))
    }),
    column("lltr_rear_mean", Float, Use::Subset, |m| {
        V::Float(Some(m.lltr_rear_mean))
    }),
    column("t_peak", Float, Use::Subset, |m| V::Float(Some(m.t_peak))),
    column("s_peak", Float, Use::Subset, |m| V::Float(Some(m.s_peak))),
    column("peak_axle", Name, Use::Recorded, |m| {
        V::Name(Some(m.peak_axle.as_str()))
    }),
    column("wheel_lift", Flag, Use::Analysis, |m| {
        V::Flag(Some(m.lift.is_some()))
    }),
    column("t_lift", Float, Use::Recorded, |m| {
        V::Float(m.lift.map(|l| l.t))
    }),
    column("s_lift", Float, Use::Recorded, |m| {
        V::Float(m.lift.map(|l| l.s))
    }),
    column("lift_axle", Name, Use::Recorded, |m| {
        V::Name(m.lift.map(|l| l.axle.as_str()))
    }),
    column("slosh_angle_roll_max", Float, Use::Subset, |m| {
        V::Float(Some(m.slosh_angle_roll_max))
    }),
    column("slosh_angle_pitch_max", Float, Use::Subset, |m| {
        V::Float(Some(m.slosh_angle_pitch_max))
    }),
    column("outside_linear_range", Flag, Use::Analysis, |m| {
        V::Flag(Some(m.outside_linear_range))
    }),
    // Not a subset simulation's `Y`: the worst case is the smallest value.
    column("axle_load_min_front", Float, Use::Analysis, |m| {
        V::Float(Some(m.axle_load_min_front))
    }),
    column("axle_load_min_rear", Float, Use::Analysis, |m| {
        V::Float(Some(m.axle_load_min_rear))
    }),
    column("axle_unload", Flag, Use::Analysis, |m| {
        V::Flag(Some(m.axle_unload))
    }),
    column("speed_mean", Float, Use::Subset, |m| {
        V::Float(Some(m.speed_mean))
    }),
    column("speed_cov", Float, Use::Subset, |m| {
        V::Float(Some(m.speed_cov))
    }),
];

/// The metric columns of a steady-state study's runs, after [`RUN_METRICS`]: the exact or
/// linear static rollover threshold under the manoeuvre's deceleration, sloshing and rigid,
/// in g, and the wheel that lifts first.
pub const STEADY_METRICS: [MetricColumn<SteadyMetrics>; 4] = [
    column("srt_g", Float, Use::Analysis, |m| V::Float(Some(m.srt_g))),
    column("srt_rigid_g", Float, Use::Analysis, |m| {
        V::Float(Some(m.srt_rigid_g))
    }),
    column("srt_wheel", Name, Use::Recorded, |m| {
        V::Name(Some(m.srt_wheel))
    }),
    column("srt_rigid_wheel", Name, Use::Recorded, |m| {
        V::Name(Some(m.srt_rigid_wheel))
    }),
];

const fn names<T, const N: usize>(columns: &[MetricColumn<T>; N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = columns[i].name;
        i += 1;
    }
    out
}

/// The names of [`RUN_METRICS`], in column order.
pub const METRIC_COLUMNS: [&str; RUN_METRICS.len()] = names(&RUN_METRICS);

/// The names of [`STEADY_METRICS`], in column order.
pub const STEADY_METRIC_COLUMNS: [&str; STEADY_METRICS.len()] = names(&STEADY_METRICS);

/// The run columns a sensitivity analysis can take (a number or an indicator).
pub fn analysis_columns() -> Vec<&'static str> {
    let run = RUN_METRICS.iter().filter(|m| m.used != Use::Recorded);
    let steady = STEADY_METRICS.iter().filter(|m| m.used != Use::Recorded);
    run.map(|m| m.name).chain(steady.map(|m| m.name)).collect()
}

/// The run columns a subset simulation can take as its metric `Y`: the numeric metrics that
/// every successful run has.
pub fn subset_metrics() -> Vec<&'static str> {
    RUN_METRICS
        .iter()
        .filter(|m| m.used == Use::Subset)
        .map(|m| m.name)
        .collect()
}

/// The value of the run metric `name` in `metrics` (`None` for a name that is not one of
/// [`RUN_METRICS`]).
pub fn run_metric(name: &str, metrics: &RunMetricsRow) -> Option<MetricValue> {
    RUN_METRICS
        .iter()
        .find(|m| m.name == name)
        .map(|m| (m.value)(metrics))
}

/// The values of one metric column of a chunk of runs, as it is built.
#[derive(Debug, Clone)]
pub enum MetricBuffer {
    /// Floats.
    Float(Vec<Option<f64>>),
    /// Flags.
    Flag(Vec<Option<bool>>),
    /// Names.
    Name(Vec<Option<&'static str>>),
}

impl MetricBuffer {
    /// An empty column of `kind` with room for `capacity` runs.
    pub fn new(kind: MetricKind, capacity: usize) -> Self {
        match kind {
            Float => MetricBuffer::Float(Vec::with_capacity(capacity)),
            Flag => MetricBuffer::Flag(Vec::with_capacity(capacity)),
            Name => MetricBuffer::Name(Vec::with_capacity(capacity)),
        }
    }

    /// Appends a run's value (of this column's kind).
    ///
    /// # Panics
    /// On a value of another kind (a table entry whose kind and value disagree).
    pub fn push(&mut self, value: MetricValue) {
        match (self, value) {
            (MetricBuffer::Float(c), V::Float(v)) => c.push(v),
            (MetricBuffer::Flag(c), V::Flag(v)) => c.push(v),
            (MetricBuffer::Name(c), V::Name(v)) => c.push(v),
            (c, v) => panic!("a {v:?} pushed onto a column of {c:?}"),
        }
    }

    /// Appends a null (a failed run's value, or a metric its kind of run lacks).
    pub fn push_null(&mut self) {
        match self {
            MetricBuffer::Float(c) => c.push(None),
            MetricBuffer::Flag(c) => c.push(None),
            MetricBuffer::Name(c) => c.push(None),
        }
    }

    /// Removes every value, keeping the capacity.
    pub fn clear(&mut self) {
        match self {
            MetricBuffer::Float(c) => c.clear(),
            MetricBuffer::Flag(c) => c.clear(),
            MetricBuffer::Name(c) => c.clear(),
        }
    }

    /// The column named `name`.
    pub fn to_column(&self, name: &str) -> Column {
        match self {
            MetricBuffer::Float(c) => Column::new(name.into(), c),
            MetricBuffer::Flag(c) => Column::new(name.into(), c),
            MetricBuffer::Name(c) => Column::new(name.into(), c),
        }
    }
}

/// A steady-state run's metrics (see [`STEADY_METRICS`]).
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
