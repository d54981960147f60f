//! `manifest.json`: what a results directory holds and how it was made.

use crate::error::UsageError;
use crate::shard::Shard;
use crate::study::{Factor, Study};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// File name of the manifest inside a results directory.
pub const MANIFEST_FILE: &str = "manifest.json";

/// The manifest of a results directory.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    /// Study name.
    pub study: String,
    /// Study file as given on the command line.
    pub study_file: String,
    /// SHA-256 of the resolved study (see [`Study::fingerprint`]).
    pub fingerprint: String,
    /// Version of slosh that wrote the results.
    pub version: String,
    /// Study seed.
    pub seed: u64,
    /// The per-run random generator.
    pub generator: String,
    /// Runs in the study.
    pub runs: u64,
    /// Design cells.
    pub cells: u64,
    /// Runs per cell.
    pub replicates: u64,
    /// Runs per part.
    pub chunk_size: u64,
    /// Parts in the complete study.
    pub chunks: u64,
    /// Factor columns.
    pub factors: Vec<Factor>,
    /// LLTR threshold of `p_exceed`.
    pub lltr_threshold: f64,
    /// Time-stepping scheme of the base configuration.
    pub scheme: String,
    /// Time step of the base configuration, s.
    pub dt: f64,
    /// The slosh model of the base configuration (`paper` or `modal`).
    #[serde(default)]
    pub slosh_model: String,
    /// The liquid of the base configuration's roll and pitch planes (`pendulum`,
    /// `bounded-pendulum`, `shallow-water`; empty in folders written before the liquids could
    /// be chosen, whose runs all had the linear pendulum).
    #[serde(default)]
    pub liquids: [String; 2],
    /// The static rollover threshold of the base configuration's tanker, g.
    #[serde(default)]
    pub static_rollover_threshold: Option<StaticRolloverThreshold>,
    /// The last writer's timings.
    pub timings: Timings,
    /// The sensitivity design and its analysis, for a Saltelli or Morris study (what
    /// `slosh analyze` needs to recompute the indices from the parts alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<SensitivityRecord>,
    /// The columns of the compartments' fills in every part (`tank.fill_1`, ...).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fill_columns: Vec<String>,
    /// Whether the runs are steady states (their parts carry the threshold columns).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub steady_state: bool,
    /// Whether the runs carry a points design's `id` column.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub point_ids: bool,
}

impl Manifest {
    /// The base configuration's liquids in words: "liquid: roll bounded-pendulum, pitch
    /// shallow-water (modal parameters)".
    pub fn liquids_line(&self) -> String {
        let [roll, pitch] = &self.liquids;
        if roll.is_empty() {
            return format!(
                "liquid: the {} model's linear pendulum in both planes",
                self.slosh_model
            );
        }
        crate::study::liquids_line(roll, pitch, &self.slosh_model)
    }
}

/// A sensitivity design and its analysis settings, as recorded in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensitivityRecord {
    /// `saltelli` or `morris`.
    pub method: String,
    /// Base points per scramble (Saltelli).
    #[serde(default)]
    pub samples: u64,
    /// Whether the design has the `BA_i` blocks (Saltelli).
    #[serde(default)]
    pub second_order: bool,
    /// Scrambles (Saltelli).
    #[serde(default)]
    pub scrambles: u64,
    /// Trajectories (Morris).
    #[serde(default)]
    pub trajectories: u64,
    /// Grid levels (Morris).
    #[serde(default)]
    pub levels: u32,
    /// Each factor's distribution, in factor order, as written in a study
    /// (`{ uniform = [lo, hi] }`).
    pub distributions: Vec<String>,
    /// The metrics analysed by default.
    pub metrics: Vec<String>,
    /// Bootstrap resamples by default.
    pub resamples: usize,
    /// Confidence level by default.
    pub confidence: f64,
}

impl SensitivityRecord {
    /// The record of a study with a sensitivity design (`None` otherwise).
    pub fn of(study: &Study) -> Option<SensitivityRecord> {
        use slosh_sampler::DesignSpec;
        let analysis = study.analysis.as_ref()?;
        let (method, samples, second_order, scrambles, trajectories, levels, factors) = match &study
            .design_spec
        {
            DesignSpec::Saltelli(s) => (
                "saltelli",
                s.samples,
                s.second_order,
                s.scrambles,
                0,
                0,
                &s.factors,
            ),
            DesignSpec::Morris(m) => ("morris", 0, false, 0, m.trajectories, m.levels, &m.factors),
            _ => return None,
        };
        Some(SensitivityRecord {
            method: method.into(),
            samples,
            second_order,
            scrambles,
            trajectories,
            levels,
            distributions: factors.iter().map(|(_, d)| d.to_string()).collect(),
            metrics: analysis.metrics.iter().map(|m| m.to_string()).collect(),
            resamples: analysis.resamples,
            confidence: analysis.confidence,
        })
    }
}

/// The steady lateral acceleration at which the first wheel lifts, g.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticRolloverThreshold {
    /// With the cargo rigid.
    pub rigid: f64,
    /// With the liquid at its steady deflection.
    pub sloshing: f64,
}

/// Timings of the last process that wrote to the directory.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Timings {
    /// The shard it ran, `K/N`.
    pub shard: String,
    /// Worker threads.
    pub threads: usize,
    /// `running`, `complete` or `interrupted`.
    pub status: String,
    /// Runs it computed.
    pub runs_computed: u64,
    /// Its wall time, s.
    pub elapsed_s: f64,
    /// Runs per second.
    pub runs_per_s: f64,
}

/// The temporary file a manifest is written to before it is renamed into place:
/// `.manifest.json.<pid>.tmp`.
const MANIFEST_TMP_PREFIX: &str = ".manifest.json.";
const MANIFEST_TMP_SUFFIX: &str = ".tmp";

/// Whether `name` is a manifest being written ([`Manifest::write`]'s temporary file).
pub fn is_manifest_in_flight(name: &str) -> bool {
    name.strip_prefix(MANIFEST_TMP_PREFIX)
        .and_then(|rest| rest.strip_suffix(MANIFEST_TMP_SUFFIX))
        .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
}

impl Manifest {
    /// Path of the manifest in `dir`.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join(MANIFEST_FILE)
    }

    /// The manifest of a study about to run.
    pub fn new(study: &Study, shard: Shard, threads: usize) -> Self {
        let runs = study.design.n_runs();
        Self {
            study: study.name.clone(),
            study_file: study.path.display().to_string(),
            fingerprint: study.fingerprint(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            seed: study.seed,
            generator: slosh_sampler::GENERATOR_NAME.to_string(),
            runs,
            cells: study.design.n_cells(),
            replicates: study.design.replicates(),
            chunk_size: study.output.chunk_size,
            chunks: runs.div_ceil(study.output.chunk_size),
            factors: study.factors.clone(),
            lltr_threshold: study.output.lltr_threshold,
            scheme: study.base.solver.scheme.as_str().to_string(),
            dt: study.base.solver.dt,
            slosh_model: study.base.tank.slosh_model.as_str().to_string(),
            liquids: [
                study.base.solver.liquids.roll.as_str().to_string(),
                study.base.solver.liquids.pitch.as_str().to_string(),
            ],
            static_rollover_threshold: study.static_rollover_threshold().map(|t| {
                StaticRolloverThreshold {
                    rigid: t.rigid,
                    sloshing: t.sloshing,
                }
            }),
            timings: Timings {
                shard: shard.to_string(),
                threads,
                status: "running".into(),
                ..Timings::default()
            },
            sensitivity: SensitivityRecord::of(study),
            fill_columns: if study.subset.is_some() {
                Vec::new()
            } else {
                study.fill_columns.clone()
            },
            steady_state: study.is_steady(),
            point_ids: study.point_ids.is_some(),
        }
    }

    /// Records the end of a run.
    pub fn finish(&mut self, elapsed: Duration, computed: u64, interrupted: bool) {
        let t = &mut self.timings;
        t.status = if interrupted {
            "interrupted"
        } else {
            "complete"
        }
        .into();
        t.runs_computed = computed;
        t.elapsed_s = elapsed.as_secs_f64();
        t.runs_per_s = computed as f64 / elapsed.as_secs_f64().max(1e-9);
    }

    /// Factor keys in column order.
    pub fn factor_names(&self) -> Vec<String> {
        self.factors.iter().map(|f| f.key.clone()).collect()
    }

    /// Reads `dir/manifest.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = Self::path(dir);
        // A manifest that cannot be read is the user's to fix (or to remove): exit code 2.
        let text = std::fs::read_to_string(&path).map_err(|e| {
            UsageError(format!("{}: cannot read the manifest: {e}", path.display()))
        })?;
        serde_json::from_str(&text).map_err(|e| {
            UsageError(format!(
                "{}: not a manifest of slosh ({e}); it was edited or written by something else",
                path.display()
            ))
            .into()
        })
    }

    /// Writes `dir/manifest.json` atomically (a temporary file renamed over it), so that
    /// concurrent shards and a kill at any moment leave a whole manifest.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self)? + "\n";
        // Its temporary file is `.manifest.json.<pid>.tmp` ([`is_manifest_in_flight`]).
        crate::atomic::write_bytes(&Self::path(dir), text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_manifests_own_temporary_file_is_in_flight() {
        assert!(is_manifest_in_flight(".manifest.json.4242.tmp"));
        for name in [
            MANIFEST_FILE,
            ".manifest.json..tmp",
            ".manifest.json.42x.tmp",
            "manifest.json.42.tmp",
            ".manifest.json.42",
            "notes.txt",
        ] {
            assert!(!is_manifest_in_flight(name), "{name}");
        }
    }
}
