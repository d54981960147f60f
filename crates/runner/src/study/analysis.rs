//! The analyses a study may ask for: the sensitivity analysis of a Saltelli or Morris
//! design (`[analysis]`) and the event and settings of a subset simulation.

use slosh_sampler::analysis::morris::MorrisSpec;
use slosh_sampler::analysis::sensitivity::SaltelliSpec;
use slosh_sampler::{DesignSpec, Distribution};

use super::file::{DesignMethod, DesignTable};
use crate::metrics::{analysis_columns, subset_metrics};

/// Default metric of a sensitivity analysis.
pub const DEFAULT_METRIC: &str = "lltr_max";
/// Default bootstrap replicates of a sensitivity analysis.
pub const DEFAULT_RESAMPLES: usize = 1000;
/// Default confidence level of a sensitivity analysis.
pub const DEFAULT_CONFIDENCE: f64 = 0.95;

/// What a sensitivity analysis computes (`[analysis]`), resolved and validated.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisSettings {
    /// The metrics analysed, as written (each a run column or an indicator expression).
    pub metrics: Vec<slosh_sampler::analysis::metric::Metric>,
    /// Bootstrap replicates (0: none).
    pub resamples: usize,
    /// Confidence level of the intervals.
    pub confidence: f64,
}

impl AnalysisSettings {
    /// Validates metric expressions and options; `key` prefixes messages (e.g.
    /// `analysis.metrics` or `--metric`).
    pub fn new(
        metrics: &[String],
        resamples: usize,
        confidence: f64,
        keys: (&str, &str, &str),
    ) -> Result<AnalysisSettings, String> {
        use slosh_sampler::analysis::metric::Metric;
        let (metrics_key, resamples_key, confidence_key) = keys;
        if metrics.is_empty() {
            return Err(format!(
                "{metrics_key} = []: expected at least one metric, e.g. [\"lltr_max\"]"
            ));
        }
        let mut parsed = Vec::new();
        for m in metrics {
            let metric = Metric::parse(m)
                .map_err(|e| e.to_string().replacen("analysis.metrics", metrics_key, 1))?;
            let columns = analysis_columns();
            if !columns.contains(&metric.column()) {
                return Err(format!(
                    "{metrics_key}: {m:?}: unknown run column {:?}; expected one of {}",
                    metric.column(),
                    columns.join(", ")
                ));
            }
            if parsed
                .iter()
                .any(|p: &Metric| p.to_string() == metric.to_string())
            {
                return Err(format!("{metrics_key}: {m:?} is given twice"));
            }
            parsed.push(metric);
        }
        if !(confidence > 0.0 && confidence < 1.0) {
            return Err(format!(
                "{confidence_key} = {confidence}: expected a level strictly between 0 and 1, e.g. 0.95"
            ));
        }
        if resamples == 1 || resamples > 100_000 {
            return Err(format!(
                "{resamples_key} = {resamples}: expected 0 (no bootstrap) or 2 to 100000 bootstrap resamples"
            ));
        }
        Ok(AnalysisSettings {
            metrics: parsed,
            resamples,
            confidence,
        })
    }
}

/// The keys that only `method = "subset"` takes.
pub(super) const SUBSET_KEYS: [&str; 5] = [
    "metric",
    "threshold",
    "samples_per_level",
    "p0",
    "max_levels",
];

/// Default metric of a subset simulation.
pub const DEFAULT_SUBSET_METRIC: &str = "lltr_max";

/// A rare-event study: `[design] method = "subset"` (see [`crate::analysis::rare_event`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SubsetSpec {
    /// The run column `Y` (one of [`crate::metrics::subset_metrics`]).
    pub metric: String,
    /// The event is `Y >= threshold`.
    pub threshold: f64,
    /// Samples per level, `p0`, level limit and the study seed.
    pub settings: slosh_sampler::analysis::subset::SubsetSettings,
    /// The random factors (`[design.factors]`), beside the manoeuvre's speed profile.
    pub factors: Vec<(String, Distribution)>,
}

/// Resolves the keys of a `method = "subset"` design.
pub(super) fn subset_spec(
    d: &DesignTable,
    seed: u64,
    factors: &[(String, Distribution)],
) -> Result<SubsetSpec, String> {
    use slosh_sampler::analysis::subset::{
        DEFAULT_MAX_LEVELS, DEFAULT_P0, DEFAULT_SAMPLES_PER_LEVEL, SubsetSettings,
    };
    let metric = d
        .metric
        .clone()
        .unwrap_or_else(|| DEFAULT_SUBSET_METRIC.to_string());
    let subset_metrics = subset_metrics();
    if !subset_metrics.contains(&metric.as_str()) {
        let why = if crate::metrics::METRIC_COLUMNS.contains(&metric.as_str()) {
            "is not a numeric metric of every run (a name, a flag, or null without a lift; \
             for a wheel lift take metric = \"lltr_max\" with threshold = 1.0)"
        } else {
            "is not a run column"
        };
        return Err(format!(
            "design.metric = {metric:?} {why}: expected one of {}",
            subset_metrics.join(", ")
        ));
    }
    let threshold = d.threshold.ok_or_else(|| {
        format!(
            "design.threshold: missing; expected the value y* of the event {metric} >= y* \
             (e.g. threshold = 1.0 for a wheel lift with metric = \"lltr_max\")"
        )
    })?;
    if !threshold.is_finite() {
        return Err(format!(
            "design.threshold = {threshold}: expected a finite number"
        ));
    }
    let p0 = d.p0.unwrap_or(DEFAULT_P0);
    if !(p0 > 0.0 && p0 <= 0.5) {
        return Err(format!(
            "design.p0 = {p0}: expected a conditional probability in (0, 0.5]"
        ));
    }
    let n = d
        .samples_per_level
        .unwrap_or(DEFAULT_SAMPLES_PER_LEVEL as u64);
    if n < 2 || n > u32::MAX as u64 || (p0 * n as f64).round() < 1.0 {
        return Err(format!(
            "design.samples_per_level = {n}: expected at least 1 / p0 = {} runs per level \
             (so that p0 N rounds to a chain or more), and fewer than 2^32",
            (1.0 / p0).ceil()
        ));
    }
    let max_levels = d.max_levels.unwrap_or(DEFAULT_MAX_LEVELS as u64);
    if !(1..=1000).contains(&max_levels) {
        return Err(format!(
            "design.max_levels = {max_levels}: expected 1 to 1000 levels (level 0 included)"
        ));
    }
    Ok(SubsetSpec {
        metric,
        threshold,
        settings: SubsetSettings {
            samples_per_level: n as usize,
            p0,
            max_levels: max_levels as usize,
            seed,
        },
        factors: factors.to_vec(),
    })
}

/// Refuses the keys of one `[design]` method given to another.
pub(super) fn check_method_keys(d: &DesignTable) -> Result<(), String> {
    let method = d.method.as_str();
    let allowed: &[&str] = match d.method {
        DesignMethod::Saltelli => &["samples", "second_order", "scrambles"],
        DesignMethod::Morris => &["trajectories", "levels"],
        DesignMethod::Mc | DesignMethod::Lhs | DesignMethod::Sobol => &["samples"],
        // The subset keys are checked with the subset settings.
        DesignMethod::Subset => &["samples"],
        // A points design's only key, `file`, is checked with its table.
        DesignMethod::Points => &["file"],
    };
    let given: [(&str, bool); 6] = [
        ("file", d.file.is_some()),
        ("samples", d.samples.is_some()),
        ("second_order", d.second_order.is_some()),
        ("scrambles", d.scrambles.is_some()),
        ("trajectories", d.trajectories.is_some()),
        ("levels", d.levels.is_some()),
    ];
    for (key, present) in given {
        if present && !allowed.contains(&key) {
            return Err(format!(
                "design.{key}: not a key of method = \"{method}\" (expected {})",
                allowed
                    .iter()
                    .map(|k| format!("design.{k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    Ok(())
}

/// The Saltelli or Morris design a `[design]` table describes.
pub(super) fn sensitivity_spec_of(
    d: &DesignTable,
    factors: Vec<(String, Distribution)>,
) -> Result<DesignSpec, String> {
    let method = d.method.as_str();
    if d.factors.is_none() {
        return Err(format!(
            "design.factors: missing; expected a [design.factors] table with a distribution \
             per factor for method = \"{method}\""
        ));
    }
    Ok(match d.method {
        DesignMethod::Saltelli => {
            let samples = d.samples.ok_or_else(|| {
                "design.samples: missing; expected the number of base points for method = \
                 \"saltelli\""
                    .to_string()
            })?;
            let mut spec = SaltelliSpec::new(factors, samples);
            spec.second_order = d.second_order.unwrap_or(false);
            spec.scrambles = d.scrambles.unwrap_or(1);
            DesignSpec::Saltelli(spec)
        }
        _ => {
            let trajectories = d.trajectories.ok_or_else(|| {
                "design.trajectories: missing; expected the number of trajectories for method = \
                 \"morris\""
                    .to_string()
            })?;
            let mut spec = MorrisSpec::new(factors, trajectories);
            if let Some(levels) = d.levels {
                spec.levels = levels;
            }
            DesignSpec::Morris(spec)
        }
    })
}

/// The values at which a random factor's range is checked: its bounds, or for an unbounded
/// distribution the quantiles 1e-9 and 1 - 1e-9 (6 standard deviations of a normal), beyond
/// which a draw is practically impossible.
pub(super) fn distribution_ends(dist: &Distribution) -> Vec<f64> {
    const TAILS: f64 = 6.0;
    match *dist {
        Distribution::Uniform { lo, hi } => vec![lo, hi],
        Distribution::Normal {
            truncate: Some((lo, hi)),
            ..
        } => vec![lo, hi],
        Distribution::Normal {
            mean,
            sd,
            truncate: None,
        } => vec![mean - TAILS * sd, mean + TAILS * sd],
        Distribution::LogNormal { mu_log, sd_log } => {
            vec![
                (mu_log - TAILS * sd_log).exp(),
                (mu_log + TAILS * sd_log).exp(),
            ]
        }
    }
}

#[cfg(test)]
mod tests {

    /// The metrics the analyses may read are the run columns they read before the table
    /// drove them (a change of the table that drops one is seen here).
    #[test]
    fn analysis_and_subset_metrics_are_the_numbers_every_run_has() {
        assert_eq!(
            crate::metrics::analysis_columns(),
            [
                "lltr_max",
                "lltr_front_max",
                "lltr_rear_max",
                "lltr_front_mean",
                "lltr_rear_mean",
                "t_peak",
                "s_peak",
                "wheel_lift",
                "slosh_angle_roll_max",
                "slosh_angle_pitch_max",
                "outside_linear_range",
                "axle_load_min_front",
                "axle_load_min_rear",
                "axle_unload",
                "speed_mean",
                "speed_cov",
                "srt_g",
                "srt_rigid_g",
            ]
        );
        let subset = crate::metrics::subset_metrics();
        assert_eq!(subset.len(), 11);
        assert!(
            !subset
                .iter()
                .any(|m| m.starts_with("axle") || m.ends_with("lift"))
        );
    }
}
