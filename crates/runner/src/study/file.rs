//! A study file as the user wrote it (the "low" form): its TOML tables deserialised with
//! unknown keys refused, and nothing resolved yet. [`super::Study::parse`] resolves it.

use serde::Deserialize;
use slosh_sampler::ManeuverSpec;
use std::path::PathBuf;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct StudyFile {
    pub(super) name: String,
    pub(super) seed: u64,
    pub(super) replicates: Option<u64>,
    pub(super) description: Option<String>,
    #[serde(default)]
    pub(super) vehicle: VehicleTable,
    #[serde(default)]
    pub(super) tank: TankTable,
    #[serde(default)]
    pub(super) solver: SolverTable,
    #[serde(default)]
    pub(super) liquid: LiquidTable,
    pub(super) maneuver: ManeuverSpec,
    pub(super) sweep: Option<toml::Table>,
    pub(super) design: Option<DesignTable>,
    pub(super) analysis: Option<AnalysisTable>,
    #[serde(default)]
    pub(super) output: OutputTable,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct VehicleTable {
    pub(super) preset: Option<String>,
    pub(super) chassis_mass: Option<f64>,
    pub(super) chassis_inertia_roll: Option<f64>,
    pub(super) chassis_inertia_pitch: Option<f64>,
    pub(super) chassis_cg_height: Option<f64>,
    pub(super) track: Option<f64>,
    pub(super) wheelbase: Option<f64>,
    pub(super) roll_stiffness: Option<f64>,
    pub(super) pitch_stiffness: Option<f64>,
    pub(super) roll_damping: Option<f64>,
    pub(super) pitch_damping: Option<f64>,
    pub(super) front_load_share: Option<f64>,
    pub(super) front_roll_stiffness_share: Option<f64>,
    pub(super) gravity: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TankTable {
    pub(super) diameter: Option<f64>,
    pub(super) length: Option<f64>,
    pub(super) center_height: Option<f64>,
    pub(super) density: Option<f64>,
    pub(super) fill: Option<f64>,
    pub(super) fills: Option<Vec<f64>>,
    pub(super) slosh_damping_ratio: Option<f64>,
    pub(super) cargo: Option<String>,
    pub(super) liquid_mass: Option<f64>,
    pub(super) cg_depth: Option<f64>,
    pub(super) pendulum_length_roll: Option<f64>,
    pub(super) pendulum_length_pitch: Option<f64>,
    pub(super) slosh_model: Option<String>,
    pub(super) section: Option<String>,
    pub(super) width: Option<f64>,
    pub(super) height: Option<f64>,
    pub(super) longitudinal_baffle: Option<bool>,
    pub(super) compartments: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SolverTable {
    pub(super) scheme: Option<String>,
    pub(super) dt: Option<f64>,
    pub(super) rk4_max_step: Option<f64>,
    pub(super) split_kinks: Option<bool>,
    pub(super) liquid_step: Option<f64>,
    pub(super) shallow_step: Option<f64>,
    pub(super) shallow_cells: Option<f64>,
}

/// `[liquid]`: the liquid of each plane (`roll`, `pitch`), apart from where its parameters
/// come from (`tank.slosh_model`).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LiquidTable {
    pub(super) roll: Option<String>,
    pub(super) pitch: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DesignTable {
    #[serde(alias = "kind")]
    pub(super) method: DesignMethod,
    /// A points design's table (`method = "points"`).
    pub(super) file: Option<String>,
    pub(super) samples: Option<u64>,
    pub(super) factors: Option<toml::Table>,
    // Sensitivity designs (`method = "saltelli"` or `"morris"`).
    pub(super) second_order: Option<bool>,
    pub(super) scrambles: Option<u64>,
    pub(super) trajectories: Option<u64>,
    pub(super) levels: Option<u32>,
    // Subset simulation (`method = "subset"`).
    pub(super) metric: Option<String>,
    pub(super) threshold: Option<f64>,
    pub(super) samples_per_level: Option<u64>,
    pub(super) p0: Option<f64>,
    pub(super) max_levels: Option<u64>,
}

/// `[design] method` (or `kind`): a placement of random points, a sensitivity design, subset
/// simulation, or points given in a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum DesignMethod {
    #[serde(alias = "monte-carlo")]
    Mc,
    #[serde(alias = "latin-hypercube")]
    Lhs,
    Sobol,
    Saltelli,
    Morris,
    Subset,
    Points,
}

impl DesignMethod {
    pub(super) fn as_str(self) -> &'static str {
        match self {
            DesignMethod::Mc => "mc",
            DesignMethod::Lhs => "lhs",
            DesignMethod::Sobol => "sobol",
            DesignMethod::Saltelli => "saltelli",
            DesignMethod::Morris => "morris",
            DesignMethod::Subset => "subset",
            DesignMethod::Points => "points",
        }
    }
}

/// The `[analysis]` table of a sensitivity study.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct AnalysisTable {
    pub(super) metrics: Option<Vec<String>>,
    pub(super) resamples: Option<usize>,
    pub(super) confidence: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct OutputTable {
    pub(super) dir: Option<PathBuf>,
    pub(super) lltr_threshold: Option<f64>,
    pub(super) chunk_size: Option<u64>,
}

/// The level names of a categorical factor given as a list of names (or of booleans, for
/// `tank.longitudinal_baffle`); `None` for anything else or an empty list.
pub(super) fn level_names(value: &toml::Value) -> Option<Vec<String>> {
    let names: Option<Vec<String>> = value
        .as_array()?
        .iter()
        .map(|v| match v {
            toml::Value::String(s) => Some(s.clone()),
            toml::Value::Boolean(b) => Some(b.to_string()),
            _ => None,
        })
        .collect();
    names.filter(|n| !n.is_empty())
}

/// Converts TOML integers to floats inside a value, so that `[1, 2]` and `[1.0, 2.0]`
/// mean the same in a sweep.
pub(crate) fn floats(v: &toml::Value) -> toml::Value {
    match v {
        toml::Value::Integer(i) => toml::Value::Float(*i as f64),
        toml::Value::Array(a) => toml::Value::Array(a.iter().map(floats).collect()),
        toml::Value::Table(t) => {
            toml::Value::Table(t.iter().map(|(k, v)| (k.clone(), floats(v))).collect())
        }
        other => other.clone(),
    }
}

/// A TOML error as one readable message (the parser's own text, which names the key and the
/// line, without the source excerpt's trailing blank lines).
pub(super) fn toml_message(e: &toml::de::Error) -> String {
    e.to_string().trim_end().replace("\n\n", "\n")
}
