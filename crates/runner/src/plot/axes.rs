//! Units, scales and ticks of the figures' axes.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use polars::prelude::DataFrame;

use crate::budget::round_sig;
use crate::plot::{f64_column, factor_texts, padded_range};
use crate::study::Factor;

/// The unit of a study key (`m` for `maneuver.radius`, `-` for a ratio, `None` for a key
/// that takes names, such as `tank.cargo`, or one this table does not know).
pub fn unit(key: &str) -> Option<&'static str> {
    Some(match key {
        "vehicle.chassis_mass" | "tank.liquid_mass" => "kg",
        "vehicle.chassis_inertia_roll" | "vehicle.chassis_inertia_pitch" => "kg m²",
        "vehicle.chassis_cg_height"
        | "vehicle.track"
        | "vehicle.wheelbase"
        | "tank.diameter"
        | "tank.length"
        | "tank.center_height"
        | "tank.cg_depth"
        | "tank.pendulum_length_roll"
        | "tank.pendulum_length_pitch"
        | "maneuver.radius"
        | "maneuver.correlation_length"
        | "maneuver.lead_in"
        | "maneuver.transition"
        | "maneuver.brake_at" => "m",
        "vehicle.roll_stiffness" | "vehicle.pitch_stiffness" => "N m/rad",
        "vehicle.roll_damping" | "vehicle.pitch_damping" => "N m s/rad",
        "vehicle.gravity" | "maneuver.deceleration" => "m/s²",
        "tank.density" => "kg/m³",
        "vehicle.front_load_share"
        | "vehicle.front_roll_stiffness_share"
        | "tank.fill"
        | "tank.slosh_damping_ratio"
        | "maneuver.speed_cov"
        | "maneuver.v_min_fraction"
        | "maneuver.radius_scale" => "-",
        "solver.dt" | "solver.rk4_max_step" | "maneuver.duration" | "maneuver.brake_at_time" => "s",
        "maneuver.mean_speed" | "maneuver.initial_speed" => "m/s",
        "maneuver.mean_speed_kmh" | "maneuver.initial_speed_kmh" => "km/h",
        _ => return None,
    })
}

/// A study key with its unit, as an axis label: `maneuver.radius (m)`, `tank.fill (-)`.
pub fn key_label(key: &str) -> String {
    match unit(key) {
        Some(u) => format!("{key} ({u})"),
        None => key.to_string(),
    }
}

/// How a factor's values map onto an axis.
#[derive(Debug, Clone, PartialEq)]
pub enum Scale {
    /// Evenly in value.
    Linear,
    /// Evenly in log (levels given with `logspace`).
    Log,
    /// Named levels, one tick each in this order (their design values are the indices).
    Categorical(Vec<String>),
}

/// A factor drawn along an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted key of the factor.
    pub key: String,
    /// Axis title, with the unit.
    pub label: String,
    /// How values map onto the axis.
    pub scale: Scale,
}

impl Axis {
    /// The axis of a study factor: log for `logspace` levels, categorical for names.
    pub fn of(factor: &Factor) -> Axis {
        Axis {
            key: factor.key.clone(),
            label: key_label(&factor.key),
            scale: match (&factor.labels, factor.log_spaced) {
                (Some(l), _) => Scale::Categorical(l.clone()),
                (None, true) => Scale::Log,
                (None, false) => Scale::Linear,
            },
        }
    }

    /// The factor column of `df` in axis values (a categorical level's index; NaN for a
    /// null or an unknown name).
    pub fn values(&self, df: &DataFrame) -> anyhow::Result<Vec<f64>> {
        match &self.scale {
            Scale::Categorical(names) => Ok(factor_texts(df, &self.key)?
                .iter()
                .map(|t| {
                    names
                        .iter()
                        .position(|n| n == t)
                        .map_or(f64::NAN, |i| i as f64)
                })
                .collect()),
            _ => f64_column(df, &self.key),
        }
    }

    /// Where a value lies in the chart's coordinates (its log for a log axis).
    pub(super) fn place(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Log if v > 0.0 => v.ln(),
            Scale::Log => f64::NAN,
            _ => v,
        }
    }

    /// The chart range over the placed values `placed`, padded.
    pub(super) fn range(&self, placed: &[f64]) -> (f64, f64) {
        match &self.scale {
            Scale::Categorical(names) => (-0.5, names.len() as f64 - 0.5),
            _ => padded_range(placed),
        }
    }

    /// The coordinate of the axis over `range` (placed values), with its ticks, and the
    /// tick labels in the factor's own values.
    pub(super) fn coord(&self, range: (f64, f64)) -> (Ticked, TickLabels) {
        let (lo, hi) = range;
        let (ticks, labels): (Vec<f64>, TickLabels) = match &self.scale {
            Scale::Categorical(names) => {
                let names = names.clone();
                (
                    (0..names.len()).map(|i| i as f64).collect(),
                    Box::new(move |v: &f64| {
                        names
                            .get(v.round().max(0.0) as usize)
                            .cloned()
                            .unwrap_or_default()
                    }),
                )
            }
            Scale::Log => (
                log_ticks(lo.exp(), hi.exp())
                    .into_iter()
                    .map(f64::ln)
                    .collect(),
                Box::new(|v: &f64| round_sig(v.exp())),
            ),
            Scale::Linear => {
                let ticks = nice_ticks(lo, hi);
                let decimals = step_decimals(&ticks);
                (
                    ticks,
                    Box::new(move |v: &f64| {
                        let s = format!("{v:.decimals$}");
                        if s.parse::<f64>() == Ok(0.0) {
                            format!("{:.decimals$}", 0.0)
                        } else {
                            s
                        }
                    }),
                )
            }
        };
        let light = match self.scale {
            Scale::Linear => nice_ticks_between(lo, hi, 16),
            Scale::Log => log_light_ticks(lo.exp(), hi.exp())
                .into_iter()
                .map(f64::ln)
                .collect(),
            Scale::Categorical(_) => Vec::new(),
        };
        (Ticked::new(range, ticks, light), labels)
    }

    /// As [`Self::coord`], with a tick at each of `levels` (placed values) on a numeric
    /// axis, labelled to four significant digits: for a grid's cells.
    pub(super) fn level_coord(&self, range: (f64, f64), levels: &[f64]) -> (Ticked, TickLabels) {
        match self.scale {
            Scale::Categorical(_) => self.coord(range),
            Scale::Log => (
                Ticked::new(range, levels.to_vec(), Vec::new()),
                Box::new(|v: &f64| round_sig(v.exp())),
            ),
            Scale::Linear => (
                Ticked::new(range, levels.to_vec(), Vec::new()),
                Box::new(|v: &f64| round_sig(*v)),
            ),
        }
    }
}

/// The decimals that label evenly spaced ticks exactly (3 for a step of 0.025).
pub(super) fn step_decimals(ticks: &[f64]) -> usize {
    let step = match ticks {
        [a, b, ..] => (b - a).abs(),
        _ => return 1,
    };
    (0..=8)
        .find(|&d| {
            let scaled = step * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(8)
}

/// The grid lines of a log axis: every integer multiple of the powers of ten in [lo, hi].
pub(super) fn log_light_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo) {
        return Vec::new();
    }
    let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (d0..=d1)
        .flat_map(|d| (1..10).map(move |m| f64::from(m) * 10f64.powi(d)))
        .filter(|v| *v >= lo && *v <= hi)
        .collect()
}

/// A linear f64 coordinate with ticks of our choosing (bold ones labelled, light ones for
/// the grid), labelled by the chart's formatter.
pub struct Ticked {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ticked {
    pub(super) fn new((lo, hi): (f64, f64), bold: Vec<f64>, light: Vec<f64>) -> Self {
        Ticked {
            inner: (lo..hi).into(),
            bold,
            light,
        }
    }
}

impl Ranged for Ticked {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }
}

type TickLabels = Box<dyn Fn(&f64) -> String>;

/// About eight round ticks (1, 2, 2.5 or 5 times a power of ten apart) inside [lo, hi].
pub(super) fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    nice_ticks_between(lo, hi, 8)
}

pub(super) fn nice_ticks_between(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater)
        || !lo.is_finite()
        || !hi.is_finite()
    {
        return vec![lo];
    }
    let raw = (hi - lo) / target as f64;
    let power = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * power)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * power);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < step * 1e-9 { 0.0 } else { v }
        })
        .collect()
}

/// Ticks of a log axis over [lo, hi] (> 0): 1, 2 and 5 times the powers of ten inside it;
/// every integer multiple when that gives fewer than three, 1, 2, 3 and 5 times when fewer
/// than six, only the powers of ten when more than twelve.
pub(super) fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo) {
        return vec![lo];
    }
    let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let with = |mantissas: &[f64]| -> Vec<f64> {
        (d0..=d1)
            .flat_map(|d| mantissas.iter().map(move |m| m * 10f64.powi(d)))
            .filter(|v| *v >= lo * (1.0 - 1e-12) && *v <= hi * (1.0 + 1e-12))
            .collect()
    };
    let ticks = with(&[1.0, 2.0, 5.0]);
    if ticks.len() < 3 {
        with(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
    } else if ticks.len() < 6 {
        with(&[1.0, 2.0, 3.0, 5.0])
    } else if ticks.len() > 12 {
        with(&[1.0])
    } else {
        ticks
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::Format;
    use std::path::Path;

    #[test]
    fn ticks_are_round_and_labelled_exactly() {
        assert_eq!(
            log_ticks(25.0, 500.0),
            [30.0, 50.0, 100.0, 200.0, 300.0, 500.0]
        );
        assert_eq!(
            log_ticks(1.0, 1000.0),
            [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0]
        );
        assert_eq!(log_ticks(1e-3, 1e6).len(), 10);
        assert_eq!(
            nice_ticks(0.0, 0.15),
            [0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14]
        );
        assert_eq!(step_decimals(&[0.0, 0.025]), 3);
        assert_eq!(step_decimals(&[100.0, 200.0]), 0);
        assert_eq!(unit("maneuver.radius"), Some("m"));
        assert_eq!(key_label("tank.cargo"), "tank.cargo");
        assert_eq!(Format::of(Path::new("a/b.SVG")), Some(Format::Svg));
        assert_eq!(Format::of(Path::new("a/b.pdf")), None);
    }
}
