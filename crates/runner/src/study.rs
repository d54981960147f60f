//! Study files: parsed as written (`StudyFile`, the "low" form), then resolved once into a
//! validated [`Study`] (base configuration, expanded design, output settings) before anything
//! runs. Every error names the file, the key and what was expected.

use crate::budget::Budget;
pub use crate::results::level_index;
use serde::Deserialize;
use sha2::{Digest, Sha256};
use slosh_core::{
    Cargo, Preset, RolloverThreshold, Scheme, Section, Simulator, SloshModel, SolverSettings,
    TankParams, TankerModel, VehicleParams,
};
use slosh_sampler::analysis::morris::MorrisSpec;
use slosh_sampler::analysis::sensitivity::SaltelliSpec;
use slosh_sampler::{
    Design, DesignSpec, Direction, Distribution, GridValues, Maneuver, ManeuverSpec, Method,
};
use std::path::{Path, PathBuf};

/// A study file that cannot be used. Always a user error (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct StudyError {
    /// The study file.
    pub file: String,
    /// What is wrong (names the key and what is expected).
    pub message: String,
}

/// Default number of runs per Parquet part.
pub const DEFAULT_CHUNK_SIZE: u64 = 4096;
/// Default LLTR threshold of the exceedance probability.
pub const DEFAULT_LLTR_THRESHOLD: f64 = 0.6;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    name: String,
    seed: u64,
    replicates: Option<u64>,
    description: Option<String>,
    #[serde(default)]
    vehicle: VehicleTable,
    #[serde(default)]
    tank: TankTable,
    #[serde(default)]
    solver: SolverTable,
    maneuver: ManeuverSpec,
    sweep: Option<toml::Table>,
    design: Option<DesignTable>,
    analysis: Option<AnalysisTable>,
    #[serde(default)]
    output: OutputTable,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleTable {
    preset: Option<String>,
    chassis_mass: Option<f64>,
    chassis_inertia_roll: Option<f64>,
    chassis_inertia_pitch: Option<f64>,
    chassis_cg_height: Option<f64>,
    track: Option<f64>,
    wheelbase: Option<f64>,
    roll_stiffness: Option<f64>,
    pitch_stiffness: Option<f64>,
    roll_damping: Option<f64>,
    pitch_damping: Option<f64>,
    front_load_share: Option<f64>,
    front_roll_stiffness_share: Option<f64>,
    gravity: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct TankTable {
    diameter: Option<f64>,
    length: Option<f64>,
    center_height: Option<f64>,
    density: Option<f64>,
    fill: Option<f64>,
    slosh_damping_ratio: Option<f64>,
    cargo: Option<String>,
    liquid_mass: Option<f64>,
    cg_depth: Option<f64>,
    pendulum_length_roll: Option<f64>,
    pendulum_length_pitch: Option<f64>,
    slosh_model: Option<String>,
    section: Option<String>,
    width: Option<f64>,
    height: Option<f64>,
    longitudinal_baffle: Option<bool>,
    compartments: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SolverTable {
    scheme: Option<String>,
    dt: Option<f64>,
    rk4_max_step: Option<f64>,
    split_kinks: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DesignTable {
    method: DesignMethod,
    samples: Option<u64>,
    factors: Option<toml::Table>,
    // Sensitivity designs (`method = "saltelli"` or `"morris"`).
    second_order: Option<bool>,
    scrambles: Option<u64>,
    trajectories: Option<u64>,
    levels: Option<u32>,
    // Subset simulation (`method = "subset"`).
    metric: Option<String>,
    threshold: Option<f64>,
    samples_per_level: Option<u64>,
    p0: Option<f64>,
    max_levels: Option<u64>,
}

/// `[design] method`: a placement of random points, a sensitivity design, or subset
/// simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum DesignMethod {
    #[serde(alias = "monte-carlo")]
    Mc,
    #[serde(alias = "latin-hypercube")]
    Lhs,
    Sobol,
    Saltelli,
    Morris,
    Subset,
}

impl DesignMethod {
    fn as_str(self) -> &'static str {
        match self {
            DesignMethod::Mc => "mc",
            DesignMethod::Lhs => "lhs",
            DesignMethod::Sobol => "sobol",
            DesignMethod::Saltelli => "saltelli",
            DesignMethod::Morris => "morris",
            DesignMethod::Subset => "subset",
        }
    }
}

/// The `[analysis]` table of a sensitivity study.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct AnalysisTable {
    metrics: Option<Vec<String>>,
    resamples: Option<usize>,
    confidence: Option<f64>,
}

/// Default metric of a sensitivity analysis.
pub const DEFAULT_METRIC: &str = "lltr_max";
/// Default bootstrap replicates of a sensitivity analysis.
pub const DEFAULT_RESAMPLES: usize = 1000;
/// Default confidence level of a sensitivity analysis.
pub const DEFAULT_CONFIDENCE: f64 = 0.95;

/// The numeric run columns a sensitivity metric may read (booleans count as 0/1): every
/// metric column of a run that every successful run has (not the lift's time, distance and
/// axle, nor the peak's axle name).
pub const ANALYSIS_COLUMNS: [&str; 16] = [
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
];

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
            if !ANALYSIS_COLUMNS.contains(&metric.column()) {
                return Err(format!(
                    "{metrics_key}: {m:?}: unknown run column {:?}; expected one of {}",
                    metric.column(),
                    ANALYSIS_COLUMNS.join(", ")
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
const SUBSET_KEYS: [&str; 5] = [
    "metric",
    "threshold",
    "samples_per_level",
    "p0",
    "max_levels",
];

/// The run columns a subset simulation can take as its metric `Y`: the numeric metrics that
/// every successful run has.
pub const SUBSET_METRICS: [&str; 11] = [
    "lltr_max",
    "lltr_front_max",
    "lltr_rear_max",
    "lltr_front_mean",
    "lltr_rear_mean",
    "t_peak",
    "s_peak",
    "slosh_angle_roll_max",
    "slosh_angle_pitch_max",
    "speed_mean",
    "speed_cov",
];

/// Default metric of a subset simulation.
pub const DEFAULT_SUBSET_METRIC: &str = "lltr_max";

/// A rare-event study: `[design] method = "subset"` (see [`crate::analysis::rare_event`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SubsetSpec {
    /// The run column `Y` (one of [`SUBSET_METRICS`]).
    pub metric: String,
    /// The event is `Y >= threshold`.
    pub threshold: f64,
    /// Samples per level, `p0`, level limit and the study seed.
    pub settings: slosh_sampler::analysis::subset::SubsetSettings,
    /// The random factors (`[design.factors]`), beside the manoeuvre's speed profile.
    pub factors: Vec<(String, Distribution)>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputTable {
    dir: Option<PathBuf>,
    lltr_threshold: Option<f64>,
    chunk_size: Option<u64>,
}

/// Everything one run needs to know about its configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// Vehicle parameters.
    pub vehicle: VehicleParams,
    /// Tank parameters.
    pub tank: TankParams,
    /// Cargo model.
    pub cargo: Cargo,
    /// Solver settings.
    pub solver: SolverSettings,
    /// Manoeuvre as described (factors set into it).
    pub maneuver: ManeuverSpec,
    /// The tank section as the study gives it (`tank.section`, `tank.width`, `tank.height`);
    /// `tank.section` follows it.
    pub section: SectionKeys,
}

/// The tank section as a study gives it: `tank.section = "circle" | "ellipse"` and the
/// ellipse's `tank.width` and `tank.height`, each the tank's diameter unless given (a circle
/// takes `tank.diameter` and ignores them, so that a sweep may switch between the two).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SectionKeys {
    /// `tank.section = "ellipse"`.
    pub ellipse: bool,
    /// `tank.width`, m.
    pub width: Option<f64>,
    /// `tank.height`, m.
    pub height: Option<f64>,
}

impl SectionKeys {
    /// The section of a tank of diameter `diameter`.
    pub fn section(&self, diameter: f64) -> Section {
        if self.ellipse {
            Section::Ellipse {
                width: self.width.unwrap_or(diameter),
                height: self.height.unwrap_or(diameter),
            }
        } else {
            Section::Circle
        }
    }
}

/// The most compartments a tank may be divided into.
pub const MAX_COMPARTMENTS: f64 = 100.0;

/// The keys whose values are names rather than numbers, and the names they take.
const CATEGORICAL: &[(&str, &[&str])] = &[
    ("tank.cargo", &["sloshing", "rigid"]),
    ("solver.scheme", &Scheme::NAMES),
    ("maneuver.direction", &["left", "right"]),
    ("tank.slosh_model", &SloshModel::NAMES),
    ("tank.section", &["circle", "ellipse"]),
    ("tank.longitudinal_baffle", &["false", "true"]),
];

const VEHICLE_KEYS: &[&str] = &[
    "chassis_mass",
    "chassis_inertia_roll",
    "chassis_inertia_pitch",
    "chassis_cg_height",
    "track",
    "wheelbase",
    "roll_stiffness",
    "pitch_stiffness",
    "roll_damping",
    "pitch_damping",
    "front_load_share",
    "front_roll_stiffness_share",
    "gravity",
];

const TANK_KEYS: &[&str] = &[
    "diameter",
    "length",
    "center_height",
    "density",
    "fill",
    "slosh_damping_ratio",
    "liquid_mass",
    "cg_depth",
    "pendulum_length_roll",
    "pendulum_length_pitch",
    "width",
    "height",
    "compartments",
];

fn vehicle_field<'a>(v: &'a mut VehicleParams, key: &str) -> Option<&'a mut f64> {
    Some(match key {
        "chassis_mass" => &mut v.chassis_mass,
        "chassis_inertia_roll" => &mut v.chassis_inertia_roll,
        "chassis_inertia_pitch" => &mut v.chassis_inertia_pitch,
        "chassis_cg_height" => &mut v.chassis_cg_height,
        "track" => &mut v.track,
        "wheelbase" => &mut v.wheelbase,
        "roll_stiffness" => &mut v.roll_stiffness,
        "pitch_stiffness" => &mut v.pitch_stiffness,
        "roll_damping" => &mut v.roll_damping,
        "pitch_damping" => &mut v.pitch_damping,
        "front_load_share" => &mut v.front_load_share,
        "front_roll_stiffness_share" => &mut v.front_roll_stiffness_share,
        "gravity" => &mut v.gravity,
        _ => return None,
    })
}

/// Sets a numeric tank key (the section's keys excepted: see [`RunConfig::set_number`]).
fn set_tank(t: &mut TankParams, key: &str, value: f64) -> Result<bool, String> {
    let o = &mut t.overrides;
    match key {
        "diameter" => t.diameter = value,
        "length" => t.length = value,
        "center_height" => t.center_height = value,
        "density" => t.density = value,
        "fill" => t.fill = value,
        "slosh_damping_ratio" => t.slosh_damping_ratio = value,
        "liquid_mass" => o.liquid_mass = Some(value),
        "cg_depth" => o.cg_depth = Some(value),
        "pendulum_length_roll" => o.pendulum_length_roll = Some(value),
        "pendulum_length_pitch" => o.pendulum_length_pitch = Some(value),
        "compartments" => {
            if !(value.fract() == 0.0 && (1.0..=MAX_COMPARTMENTS).contains(&value)) {
                return Err(format!(
                    "tank.compartments = {value}: expected a whole number of equal compartments \
                     from 1 to {MAX_COMPARTMENTS}"
                ));
            }
            t.compartments = value as u32;
        }
        _ => return Ok(false),
    }
    Ok(true)
}

/// `"false"` or `"true"` as a boolean.
fn parse_bool(name: &str) -> Option<bool> {
    match name {
        "false" => Some(false),
        "true" => Some(true),
        _ => None,
    }
}

fn parse_cargo(name: &str) -> Option<Cargo> {
    match name {
        "sloshing" => Some(Cargo::Sloshing),
        "rigid" => Some(Cargo::Rigid),
        _ => None,
    }
}

impl RunConfig {
    /// Whether `key` is a numeric parameter that a factor can set.
    pub fn is_numeric_key(&self, key: &str) -> bool {
        match key.split_once('.') {
            Some(("vehicle", k)) => VEHICLE_KEYS.contains(&k),
            Some(("tank", k)) => TANK_KEYS.contains(&k),
            Some(("solver", k)) => k == "dt" || k == "rk4_max_step",
            Some(("maneuver", k)) => self.maneuver.accepts_param(k),
            _ => false,
        }
    }

    /// Sets a numeric parameter by its dotted key.
    pub fn set_number(&mut self, key: &str, value: f64) -> Result<(), String> {
        let ok = match key.split_once('.') {
            Some(("vehicle", k)) => vehicle_field(&mut self.vehicle, k)
                .map(|f| *f = value)
                .is_some(),
            Some(("tank", "width")) => {
                self.section.width = Some(value);
                true
            }
            Some(("tank", "height")) => {
                self.section.height = Some(value);
                true
            }
            Some(("tank", k)) => set_tank(&mut self.tank, k, value)?,
            Some(("solver", "dt")) => {
                self.solver.dt = value;
                true
            }
            Some(("solver", "rk4_max_step")) => {
                self.solver.rk4_max_step = value;
                true
            }
            Some(("maneuver", k)) => {
                return self.maneuver.set_param(k, value).map_err(|e| e.to_string());
            }
            _ => false,
        };
        if ok {
            self.tank.section = self.section.section(self.tank.diameter);
            Ok(())
        } else if CATEGORICAL.iter().any(|(k, _)| *k == key) {
            Err(format!(
                "{key}: takes a name, not a number (sweep its names, or draw them in a random \
                 design with {{ levels = [..] }})"
            ))
        } else {
            Err(format!("{key}: unknown parameter"))
        }
    }

    /// Sets a categorical parameter (`tank.cargo`, `tank.slosh_model`, `tank.section`,
    /// `tank.longitudinal_baffle`, `solver.scheme`, `maneuver.direction`).
    pub fn set_label(&mut self, key: &str, label: &str) -> Result<(), String> {
        let bad = || {
            let names = CATEGORICAL
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, n)| n.join(", "))
                .unwrap_or_default();
            format!("{key} = {label:?}: expected one of {names}")
        };
        match key {
            "tank.cargo" => self.cargo = parse_cargo(label).ok_or_else(bad)?,
            "tank.slosh_model" => {
                self.tank.slosh_model = SloshModel::from_name(label).ok_or_else(bad)?
            }
            "tank.section" => {
                self.section.ellipse = match label {
                    "circle" => false,
                    "ellipse" => true,
                    _ => return Err(bad()),
                };
                self.tank.section = self.section.section(self.tank.diameter);
            }
            "tank.longitudinal_baffle" => {
                self.tank.longitudinal_baffle = parse_bool(label).ok_or_else(bad)?
            }
            "solver.scheme" => self.solver.scheme = Scheme::from_name(label).ok_or_else(bad)?,
            "maneuver.direction" => {
                self.maneuver.direction = Some(match label {
                    "left" => Direction::Left,
                    "right" => Direction::Right,
                    _ => return Err(bad()),
                })
            }
            _ => return Err(format!("{key}: not a parameter that takes a name")),
        }
        Ok(())
    }

    /// Builds the plant and the manoeuvre (validating both).
    pub fn build(&self, study_dir: &Path) -> Result<(TankerModel, Maneuver), String> {
        let model =
            TankerModel::new(&self.vehicle, &self.tank, self.cargo).map_err(|e| e.to_string())?;
        let maneuver = self
            .maneuver
            .build_in(study_dir)
            .map_err(|e| e.to_string())?;
        Ok((model, maneuver))
    }

    /// The part of the configuration that fixes the discretised plant: runs that agree on it
    /// share one [`Simulator`].
    pub fn same_plant(&self, other: &RunConfig) -> bool {
        self.vehicle == other.vehicle
            && self.tank == other.tank
            && self.section == other.section
            && self.cargo == other.cargo
            && self.solver == other.solver
    }
}

/// One factor of the design: its key, and the names of its levels for a categorical factor
/// (whose design values are then the level indices 0, 1, ...).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Factor {
    /// Dotted key, e.g. `tank.fill`.
    pub key: String,
    /// Level names of a categorical factor.
    pub labels: Option<Vec<String>>,
    /// Whether the levels were given as `{ logspace = [a, b, n] }` (figures then draw the
    /// factor on a log axis). Absent from manifests written before it was recorded.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub log_spaced: bool,
}

/// A factor's key and labels, formatted as the fingerprint has always formatted a factor.
struct FactorKeyAndLabels<'a>(&'a Factor);

impl std::fmt::Debug for FactorKeyAndLabels<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Factor")
            .field("key", &self.0.key)
            .field("labels", &self.0.labels)
            .finish()
    }
}

/// Output settings.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSettings {
    /// Results directory.
    pub dir: PathBuf,
    /// LLTR threshold of the exceedance probability.
    pub lltr_threshold: f64,
    /// Runs per Parquet part.
    pub chunk_size: u64,
}

/// A validated study, ready to run.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file.
    pub path: PathBuf,
    /// Study name.
    pub name: String,
    /// Free-text description.
    pub description: Option<String>,
    /// Study seed.
    pub seed: u64,
    /// The configuration before factors are applied.
    pub base: RunConfig,
    /// The expanded design.
    pub design: Design,
    /// The design as described.
    pub design_spec: DesignSpec,
    /// Factors, in the order of the design's factor columns.
    pub factors: Vec<Factor>,
    /// Output settings.
    pub output: OutputSettings,
    /// Resource estimates (see [`crate::budget`]).
    pub budget: Budget,
    /// What `check` and `run` warn about (steps too coarse for the fastest mode, slow RK4).
    pub warnings: Vec<String>,
    /// The sensitivity analysis of a Saltelli or Morris design (`None` for other designs).
    pub analysis: Option<AnalysisSettings>,
    /// SHA-256 of every file the study reads (recorded speed traces), by path as written.
    pub input_digests: Vec<(String, String)>,
    /// A rare-event study (`[design] method = "subset"`): its event and settings. Its
    /// `design` then holds the first level's factor draws only for the checks above.
    pub subset: Option<SubsetSpec>,
}

/// Longest study name (it names the default results folder).
pub const MAX_NAME_LEN: usize = 100;

/// Checks that a study name can name a folder on its own: letters, digits, `-`, `_` and `.`,
/// not starting with `.` or `-`, at most [`MAX_NAME_LEN`] characters. A name is never a path.
pub fn check_name(name: &str) -> Result<(), String> {
    let plain = !name.is_empty()
        && name.len() <= MAX_NAME_LEN
        && !name.starts_with(['.', '-'])
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if plain {
        Ok(())
    } else {
        let shown: String = name
            .chars()
            .take(40)
            .collect::<String>()
            .escape_debug()
            .to_string();
        Err(format!(
            "name = \"{shown}{}\": expected a plain folder name (letters, digits, '-', '_' and \
             '.', not starting with '.' or '-', at most {MAX_NAME_LEN} characters)",
            if name.chars().count() > 40 { "..." } else { "" }
        ))
    }
}

/// The level names of a categorical factor given as a list of names (or of booleans, for
/// `tank.longitudinal_baffle`); `None` for anything else or an empty list.
fn level_names(value: &toml::Value) -> Option<Vec<String>> {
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

impl Study {
    /// Reads and validates a study file.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let file = path.display().to_string();
        let err = |message: String| StudyError {
            file: file.clone(),
            message,
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| err(format!("cannot read the study file: {e}")))?;
        Self::parse(&text, path)
    }

    /// Validates a study given as text (`path` names it in messages and anchors relative paths).
    pub fn parse(text: &str, path: &Path) -> Result<Study, StudyError> {
        let file = path.display().to_string();
        let err = |message: String| StudyError {
            file: file.clone(),
            message,
        };
        let raw: StudyFile = toml::from_str(text).map_err(|e| err(toml_message(&e)))?;
        let study_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();

        // Vehicle and tank: the preset first, then every explicit key.
        let preset = match raw.vehicle.preset.as_deref() {
            None => Preset::Default,
            Some(name) => Preset::from_name(name).ok_or_else(|| {
                err(format!(
                    "vehicle.preset = {name:?}: expected one of {}",
                    Preset::NAMES.join(", ")
                ))
            })?,
        };
        let (mut vehicle, mut tank) = preset.params();
        let v = &raw.vehicle;
        for (key, value) in [
            ("chassis_mass", v.chassis_mass),
            ("chassis_inertia_roll", v.chassis_inertia_roll),
            ("chassis_inertia_pitch", v.chassis_inertia_pitch),
            ("chassis_cg_height", v.chassis_cg_height),
            ("track", v.track),
            ("wheelbase", v.wheelbase),
            ("roll_stiffness", v.roll_stiffness),
            ("pitch_stiffness", v.pitch_stiffness),
            ("roll_damping", v.roll_damping),
            ("pitch_damping", v.pitch_damping),
            ("front_load_share", v.front_load_share),
            ("front_roll_stiffness_share", v.front_roll_stiffness_share),
            ("gravity", v.gravity),
        ] {
            if let Some(value) = value {
                *vehicle_field(&mut vehicle, key).expect("listed key") = value;
            }
        }
        let t = &raw.tank;
        for (key, value) in [
            ("diameter", t.diameter),
            ("length", t.length),
            ("center_height", t.center_height),
            ("density", t.density),
            ("fill", t.fill),
            ("slosh_damping_ratio", t.slosh_damping_ratio),
            ("liquid_mass", t.liquid_mass),
            ("cg_depth", t.cg_depth),
            ("pendulum_length_roll", t.pendulum_length_roll),
            ("pendulum_length_pitch", t.pendulum_length_pitch),
        ] {
            if let Some(value) = value {
                set_tank(&mut tank, key, value).map_err(err)?;
            }
        }
        if let Some(n) = t.compartments {
            set_tank(&mut tank, "compartments", n).map_err(err)?;
        }
        if let Some(name) = t.slosh_model.as_deref() {
            tank.slosh_model = SloshModel::from_name(name).ok_or_else(|| {
                err(format!(
                    "tank.slosh_model = {name:?}: expected one of {}",
                    SloshModel::NAMES.join(", ")
                ))
            })?;
        }
        if let Some(baffle) = t.longitudinal_baffle {
            tank.longitudinal_baffle = baffle;
        }
        let section = SectionKeys {
            ellipse: match t.section.as_deref() {
                None | Some("circle") => false,
                Some("ellipse") => true,
                Some(name) => {
                    return Err(err(format!(
                        "tank.section = {name:?}: expected \"circle\" or \"ellipse\""
                    )));
                }
            },
            width: t.width,
            height: t.height,
        };
        tank.section = section.section(tank.diameter);
        let cargo = match t.cargo.as_deref() {
            None => Cargo::Sloshing,
            Some(name) => parse_cargo(name).ok_or_else(|| {
                err(format!(
                    "tank.cargo = {name:?}: expected \"sloshing\" or \"rigid\""
                ))
            })?,
        };
        let mut solver = SolverSettings::default();
        if let Some(name) = raw.solver.scheme.as_deref() {
            solver.scheme = Scheme::from_name(name).ok_or_else(|| {
                err(format!(
                    "solver.scheme = {name:?}: expected one of {}",
                    Scheme::NAMES.join(", ")
                ))
            })?;
        }
        if let Some(dt) = raw.solver.dt {
            solver.dt = dt;
        }
        if let Some(h) = raw.solver.rk4_max_step {
            solver.rk4_max_step = h;
        }
        if let Some(split) = raw.solver.split_kinks {
            solver.split_kinks = split;
        }
        let base = RunConfig {
            vehicle,
            tank,
            cargo,
            solver,
            maneuver: raw.maneuver.clone(),
            section,
        };

        // The design: categorical sweep entries become level indices.
        let replicates = raw.replicates.unwrap_or(1);
        let mut subset = None;
        let (design_spec, factors) = match (&raw.sweep, &raw.design) {
            (Some(_), Some(_)) => {
                return Err(err(
                    "[sweep] and [design] are both given: expected one of them (a grid or a \
                     random design)"
                        .into(),
                ));
            }
            (None, None) => (DesignSpec::Single, vec![]),
            (Some(sweep), None) => {
                let mut grid = Vec::new();
                let mut factors = Vec::new();
                for (key, value) in sweep {
                    if let Some((_, names)) = CATEGORICAL.iter().find(|(k, _)| k == key) {
                        let labels = level_names(value);
                        let labels = labels.filter(|l| !l.is_empty()).ok_or_else(|| {
                            err(format!(
                                "sweep.\"{key}\" = {value}: expected a list of names from {}",
                                names.join(", ")
                            ))
                        })?;
                        for l in &labels {
                            if !names.contains(&l.as_str()) {
                                return Err(err(format!(
                                    "sweep.\"{key}\" = {value}: {l:?} is not one of {}",
                                    names.join(", ")
                                )));
                            }
                        }
                        let levels = (0..labels.len()).map(|i| i as f64).collect();
                        grid.push((key.clone(), GridValues::List(levels)));
                        factors.push(Factor {
                            key: key.clone(),
                            labels: Some(labels),
                            log_spaced: false,
                        });
                    } else {
                        let values = GridValues::deserialize(floats(value)).map_err(
                            |e: toml::de::Error| {
                                err(format!(
                                    "sweep.\"{key}\" = {value}: {}; expected a list of numbers, \
                                     {{ linspace = [start, stop, n] }} or {{ logspace = [start, \
                                     stop, n] }}",
                                    e.message()
                                ))
                            },
                        )?;
                        let log_spaced = matches!(values, GridValues::Logspace { .. });
                        grid.push((key.clone(), values));
                        factors.push(Factor {
                            key: key.clone(),
                            labels: None,
                            log_spaced,
                        });
                    }
                }
                (DesignSpec::Grid(grid), factors)
            }
            (None, Some(d)) => {
                let subset_method = d.method == DesignMethod::Subset;
                let given = [
                    d.metric.is_some(),
                    d.threshold.is_some(),
                    d.samples_per_level.is_some(),
                    d.p0.is_some(),
                    d.max_levels.is_some(),
                ];
                if !subset_method && let Some(k) = given.iter().position(|&g| g) {
                    return Err(err(format!(
                        "design.{}: a key of method = \"subset\" only; expected it with \
                         method = \"subset\", or without it",
                        SUBSET_KEYS[k]
                    )));
                }
                if subset_method && d.samples.is_some() {
                    return Err(err(
                        "design.samples: not a key of method = \"subset\"; expected \
                         design.samples_per_level (runs per level, default 2000)"
                            .into(),
                    ));
                }
                let empty = toml::Table::new();
                let table = match (&d.factors, subset_method) {
                    (Some(f), _) => f,
                    (None, true) => &empty,
                    (None, false) => {
                        return Err(err(
                            "design.factors: missing; expected a [design.factors] table of \
                             random factors"
                                .into(),
                        ));
                    }
                };
                let mut dists = Vec::new();
                let mut factors = Vec::new();
                for (key, value) in table {
                    if let Some((_, names)) = CATEGORICAL.iter().find(|(k, _)| k == key) {
                        // A named parameter draws one of its levels, each equally likely: a
                        // uniform draw on [0, levels], rounded down.
                        let labels = value
                            .as_table()
                            .filter(|t| t.len() == 1)
                            .and_then(|t| t.get("levels"))
                            .and_then(level_names)
                            .ok_or_else(|| {
                                err(format!(
                                    "design.factors.\"{key}\" = {value}: expected {{ levels = \
                                     [..] }} with names from {}",
                                    names.join(", ")
                                ))
                            })?;
                        if let Some(l) = labels.iter().find(|l| !names.contains(&l.as_str())) {
                            return Err(err(format!(
                                "design.factors.\"{key}\" = {value}: {l:?} is not one of {}",
                                names.join(", ")
                            )));
                        }
                        dists.push((
                            key.clone(),
                            Distribution::Uniform {
                                lo: 0.0,
                                hi: labels.len() as f64,
                            },
                        ));
                        factors.push(Factor {
                            key: key.clone(),
                            labels: Some(labels),
                            log_spaced: false,
                        });
                        continue;
                    }
                    let dist = Distribution::deserialize(floats(value)).map_err(
                        |e: toml::de::Error| {
                            err(format!(
                                "design.factors.\"{key}\" = {value}: {}; expected {{ uniform = \
                                 [lo, hi] }}, {{ normal = [mean, sd] }} (optionally with \
                                 truncate = [lo, hi]) or {{ lognormal = [mu, sigma] }}",
                                e.message()
                            ))
                        },
                    )?;
                    dists.push((key.clone(), dist));
                    factors.push(Factor {
                        key: key.clone(),
                        labels: None,
                        log_spaced: false,
                    });
                }
                if subset_method {
                    subset = Some(subset_spec(d, raw.seed, &dists).map_err(err)?);
                    if raw.replicates.is_some() {
                        return Err(err("replicates: not a key of a subset study; expected \
                             design.samples_per_level"
                            .into()));
                    }
                }
                check_method_keys(d).map_err(err)?;
                let method = match d.method {
                    DesignMethod::Saltelli | DesignMethod::Morris => None,
                    DesignMethod::Mc | DesignMethod::Subset => Some(Method::Mc),
                    DesignMethod::Lhs => Some(Method::Lhs),
                    DesignMethod::Sobol => Some(Method::Sobol),
                };
                if let Some(method) = method {
                    let samples = match (d.samples, &subset) {
                        (Some(s), _) => s,
                        (None, Some(s)) => s.settings.samples_per_level as u64,
                        (None, None) => {
                            return Err(err(
                                "design.samples: missing; expected the number of random points"
                                    .into(),
                            ));
                        }
                    };
                    if subset.is_some() && dists.is_empty() {
                        (DesignSpec::Single, factors)
                    } else {
                        (
                            DesignSpec::Random {
                                method,
                                samples,
                                factors: dists,
                            },
                            factors,
                        )
                    }
                } else {
                    (sensitivity_spec_of(d, dists).map_err(err)?, factors)
                }
            }
        };
        let known =
            |key: &str| base.is_numeric_key(key) || CATEGORICAL.iter().any(|(k, _)| *k == key);
        // The sampler names a grid `design.grid` and the replicates `design.replicates`; the
        // study file calls them `[sweep]` and `replicates`.
        let design = Design::new(&design_spec, replicates, raw.seed, &known).map_err(|e| {
            let message = e.to_string().replace("design.replicates", "replicates");
            err(match design_spec {
                DesignSpec::Grid(_) => message.replace("design.grid.", "sweep."),
                _ => message,
            })
        })?;

        let output = OutputSettings {
            dir: raw
                .output
                .dir
                .clone()
                .unwrap_or_else(|| PathBuf::from("results").join(&raw.name)),
            lltr_threshold: raw.output.lltr_threshold.unwrap_or(DEFAULT_LLTR_THRESHOLD),
            chunk_size: raw.output.chunk_size.unwrap_or(DEFAULT_CHUNK_SIZE),
        };
        if !(output.lltr_threshold.is_finite() && (0.0..=1.0).contains(&output.lltr_threshold)) {
            return Err(err(format!(
                "output.lltr_threshold = {}: expected a number in [0, 1]",
                output.lltr_threshold
            )));
        }
        if output.chunk_size == 0 {
            return Err(err(
                "output.chunk_size = 0: expected at least 1 run per part".into(),
            ));
        }
        check_name(&raw.name).map_err(err)?;
        let sensitivity = matches!(design_spec, DesignSpec::Saltelli(_) | DesignSpec::Morris(_));
        let analysis = match (&raw.analysis, sensitivity) {
            (Some(_), false) => {
                return Err(err(
                    "[analysis]: expected only with [design] method = \"saltelli\" or \
                     \"morris\" (the sensitivity analysis of such a design)"
                        .into(),
                ));
            }
            (_, false) => None,
            (a, true) => {
                let a = a.as_ref();
                let metrics = a
                    .and_then(|a| a.metrics.clone())
                    .unwrap_or_else(|| vec![DEFAULT_METRIC.to_string()]);
                Some(
                    AnalysisSettings::new(
                        &metrics,
                        a.and_then(|a| a.resamples).unwrap_or(DEFAULT_RESAMPLES),
                        a.and_then(|a| a.confidence).unwrap_or(DEFAULT_CONFIDENCE),
                        (
                            "analysis.metrics",
                            "analysis.resamples",
                            "analysis.confidence",
                        ),
                    )
                    .map_err(err)?,
                )
            }
        };
        if sensitivity && design.n_cells() > crate::budget::MAX_CELLS {
            return Err(err(format!(
                "design.samples: the {} runs of this design are each a cell of the per-run \
                 summary, more than the {} it may hold: expected fewer samples, scrambles or \
                 factors",
                design.n_runs(),
                crate::budget::MAX_CELLS
            )));
        }
        let mut budget = Budget::default();
        crate::budget::check_design(
            design.n_runs(),
            design.n_cells(),
            output.chunk_size,
            factors.len(),
            &mut budget,
        )
        .map_err(err)?;
        let input_digests = input_digests(&base.maneuver, &study_dir).map_err(err)?;

        let study = Study {
            path: path.to_path_buf(),
            name: raw.name,
            description: raw.description,
            seed: raw.seed,
            base,
            design,
            design_spec,
            factors,
            output,
            budget,
            warnings: Vec::new(),
            analysis,
            input_digests,
            subset,
        };
        let mut study = study;
        study.validate_levels(&study_dir).map_err(err)?;
        study.validate_cells(&study_dir).map_err(err)?;
        if study.subset.is_some() {
            study.normal_inputs().map_err(err)?;
        }
        Ok(study)
    }

    /// The standard-normal layout of a subset study's random inputs: the manoeuvre's speed
    /// noise, then one normal per factor. An error (naming `design.method`) when nothing is
    /// random, or for a study that is not a subset study.
    pub fn normal_inputs(&self) -> Result<slosh_sampler::normals::NormalInputs, String> {
        let Some(s) = &self.subset else {
            return Err("design.method: not a subset study".into());
        };
        slosh_sampler::normals::NormalInputs::new(&self.base.maneuver, &self.dir(), &s.factors)
            .map_err(|e| e.to_string())
    }

    /// The value a numeric factor sets: its design value, except that a random design's draws
    /// of a whole-number key (`tank.compartments`) are rounded to the nearest whole number.
    fn number(&self, key: &str, value: f64) -> f64 {
        if key == "tank.compartments" && matches!(self.design_spec, DesignSpec::Random { .. }) {
            value.round()
        } else {
            value
        }
    }

    /// The static rollover threshold (g) of the base configuration's tanker, with rigid and
    /// with sloshing cargo (whatever the base's own cargo); `None` where the base tank has no
    /// slosh model (which [`Study::parse`] has already refused).
    pub fn static_rollover_threshold(&self) -> Option<RolloverThreshold> {
        let base = &self.base;
        TankerModel::new(&base.vehicle, &base.tank, Cargo::Sloshing)
            .ok()
            .map(|m| m.static_rollover_threshold())
    }

    /// The study file's folder (relative paths in the study are anchored here).
    pub fn dir(&self) -> PathBuf {
        self.path.parent().unwrap_or(Path::new(".")).to_path_buf()
    }

    /// Factor keys in column order.
    pub fn factor_names(&self) -> Vec<String> {
        self.factors.iter().map(|f| f.key.clone()).collect()
    }

    /// The configuration of a design cell (factor values applied to the base).
    pub fn config_for(&self, factor_values: &[f64]) -> Result<RunConfig, String> {
        let mut config = self.base.clone();
        self.apply(&mut config, factor_values)?;
        Ok(config)
    }

    /// Applies factor values to a configuration.
    pub fn apply(&self, config: &mut RunConfig, factor_values: &[f64]) -> Result<(), String> {
        for (factor, &value) in self.factors.iter().zip(factor_values) {
            match &factor.labels {
                Some(labels) => {
                    config.set_label(&factor.key, &labels[level_index(value, labels.len())])?
                }
                None => config.set_number(&factor.key, self.number(&factor.key, value))?,
            }
        }
        Ok(())
    }

    /// Checks every level of every factor on its own (each grid level, each random factor at
    /// the ends of its range) against the base configuration, and takes the resource budget
    /// and the step warnings over them. The levels are independent per factor, so this
    /// covers a grid of any size; [`Self::validate_cells`] then checks combinations.
    fn validate_levels(&mut self, study_dir: &Path) -> Result<(), String> {
        let mut budget = self.budget.clone();
        let mut warnings = Vec::new();
        let check = |config: &RunConfig,
                     what: &str,
                     budget: &mut Budget,
                     warnings: &mut Vec<String>|
         -> Result<(), String> {
            let (model, maneuver) = config.build(study_dir)?;
            crate::budget::check_config(&model, &maneuver, &config.solver, what, budget, warnings)?;
            Simulator::new(&model, config.solver).map_err(|e| e.to_string())?;
            Ok(())
        };
        check(&self.base, "", &mut budget, &mut warnings)?;
        let mut levels: Vec<(usize, String, Vec<f64>)> = Vec::new();
        match (&self.design_spec, self.design.grid_levels()) {
            (DesignSpec::Grid(_), Some(grid)) => {
                for (i, values) in grid.iter().enumerate() {
                    levels.push((
                        i,
                        format!("sweep.\"{}\"", self.factors[i].key),
                        values.clone(),
                    ));
                }
            }
            (DesignSpec::Random { factors, .. }, _)
            | (DesignSpec::Saltelli(SaltelliSpec { factors, .. }), _)
            | (DesignSpec::Morris(MorrisSpec { factors, .. }), _) => {
                for (i, (key, dist)) in factors.iter().enumerate() {
                    let values = match &self.factors[i].labels {
                        Some(labels) => (0..labels.len()).map(|l| l as f64).collect(),
                        None => distribution_ends(dist),
                    };
                    levels.push((i, format!("design.factors.\"{key}\""), values));
                }
            }
            _ => {}
        }
        for (i, key, values) in levels {
            let factor = &self.factors[i];
            for value in values {
                let mut config = self.base.clone();
                let shown = match &factor.labels {
                    Some(labels) => {
                        let label = &labels[level_index(value, labels.len())];
                        config.set_label(&factor.key, label)?;
                        format!("{label:?}")
                    }
                    None => {
                        config.set_number(&factor.key, self.number(&factor.key, value))?;
                        crate::budget::round_sig(value)
                    }
                };
                let what = format!("{key} = {shown}");
                check(&config, &what, &mut budget, &mut warnings).map_err(|e| {
                    if e.contains(&what) {
                        e
                    } else {
                        format!("{what}: {e}")
                    }
                })?;
            }
        }
        self.budget = budget;
        self.warnings = warnings;
        Ok(())
    }

    /// Checks every grid cell (or every random point, for up to a million points) before
    /// anything runs, so that a bad level is a study error rather than a night of failures.
    /// A random design builds a plant for every point, so the points are checked in
    /// parallel (on the calling rayon pool: `slosh run` loads its study on the pool of its
    /// `--threads`), in blocks of consecutive cells; the error is the first failing cell's,
    /// in cell order, as a check one cell after the other would give.
    fn validate_cells(&self, study_dir: &Path) -> Result<(), String> {
        use rayon::prelude::*;
        /// Cells checked one after the other by a thread (a few ms of work).
        const BLOCK: u64 = 512;
        let n = self.design.n_cells().min(1_000_000);
        (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| self.validate_cell_range(study_dir, b * BLOCK..((b + 1) * BLOCK).min(n)))
            .find_first(Result::is_err)
            .unwrap_or(Ok(()))
    }

    /// [`Self::validate_cells`] of `cells`, in order: a cell whose configuration is the one
    /// before's (a grid cell's replicates, a random design's repeated levels) is not built
    /// again.
    fn validate_cell_range(
        &self,
        study_dir: &Path,
        cells: std::ops::Range<u64>,
    ) -> Result<(), String> {
        let mut last: Option<RunConfig> = None;
        for cell in cells {
            let values = self.design.cell_factors(cell);
            let config = self.config_for(&values)?;
            if last.as_ref().is_some_and(|l| l == &config) {
                continue;
            }
            let describe = || {
                self.factors
                    .iter()
                    .zip(&values)
                    .map(|(f, v)| match &f.labels {
                        Some(l) => format!("{} = {:?}", f.key, l[level_index(*v, l.len())]),
                        None => format!("{} = {v}", f.key),
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let (model, _) = config.build(study_dir).map_err(|e| {
                if self.factors.is_empty() {
                    e
                } else {
                    format!("design cell {cell} ({}): {e}", describe())
                }
            })?;
            if last.as_ref().is_none_or(|l| !l.same_plant(&config)) {
                Simulator::new(&model, config.solver).map_err(|e| e.to_string())?;
            }
            last = Some(config);
        }
        Ok(())
    }

    /// A hash of the resolved study (everything that determines the results; not the output
    /// folder), so that `--resume` refuses to mix results of different studies.
    pub fn fingerprint(&self) -> String {
        let resolved = format!(
            "{:?}|{:?}|{:?}|{:?}|{}|{}|{}|{}",
            self.input_digests,
            self.base,
            self.design_spec,
            // As the factors were written before their spacing was recorded (the design
            // spec holds it already), so that earlier results folders still resume.
            self.factors
                .iter()
                .map(FactorKeyAndLabels)
                .collect::<Vec<_>>(),
            self.seed,
            self.design.replicates(),
            self.output.chunk_size,
            slosh_sampler::GENERATOR_NAME,
        );
        // A subset study adds its event and settings (other studies keep their fingerprints).
        let resolved = match &self.subset {
            Some(s) => format!(
                "{resolved}|subset|{}|{:016x}|{}|{:016x}|{}",
                s.metric,
                s.threshold.to_bits(),
                s.settings.samples_per_level,
                s.settings.p0.to_bits(),
                s.settings.max_levels
            ),
            None => resolved,
        };
        let digest = Sha256::digest(resolved.as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// Resolves the keys of a `method = "subset"` design.
fn subset_spec(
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
    if !SUBSET_METRICS.contains(&metric.as_str()) {
        let why = if crate::results::METRIC_COLUMNS.contains(&metric.as_str()) {
            "is not a numeric metric of every run (a name, a flag, or null without a lift; \
             for a wheel lift take metric = \"lltr_max\" with threshold = 1.0)"
        } else {
            "is not a run column"
        };
        return Err(format!(
            "design.metric = {metric:?} {why}: expected one of {}",
            SUBSET_METRICS.join(", ")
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
fn check_method_keys(d: &DesignTable) -> Result<(), String> {
    let method = d.method.as_str();
    let allowed: &[&str] = match d.method {
        DesignMethod::Saltelli => &["samples", "second_order", "scrambles"],
        DesignMethod::Morris => &["trajectories", "levels"],
        DesignMethod::Mc | DesignMethod::Lhs | DesignMethod::Sobol => &["samples"],
        // The subset keys are checked with the subset settings.
        DesignMethod::Subset => &["samples"],
    };
    let given: [(&str, bool); 5] = [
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
fn sensitivity_spec_of(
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
fn distribution_ends(dist: &Distribution) -> Vec<f64> {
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

/// SHA-256 of every file the manoeuvre reads, so that an edited trace makes another study.
fn input_digests(
    maneuver: &ManeuverSpec,
    study_dir: &Path,
) -> Result<Vec<(String, String)>, String> {
    let mut digests = Vec::new();
    if let Some(slosh_sampler::SpeedProfileSpec::Csv(csv)) = &maneuver.speed_profile {
        let path = study_dir.join(&csv.csv);
        let bytes = std::fs::read(&path).map_err(|e| {
            format!(
                "maneuver.speed_profile.csv = {:?}: cannot read {}: {e}",
                csv.csv,
                path.display()
            )
        })?;
        let digest = Sha256::digest(&bytes);
        digests.push((
            csv.csv.clone(),
            digest.iter().map(|b| format!("{b:02x}")).collect(),
        ));
    }
    Ok(digests)
}

/// A TOML error as one readable message (the parser's own text, which names the key and the
/// line, without the source excerpt's trailing blank lines).
fn toml_message(e: &toml::de::Error) -> String {
    e.to_string().trim_end().replace("\n\n", "\n")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::METRIC_COLUMNS;

    /// The metrics the analyses may read are run columns, and every numeric or boolean metric
    /// column of a run is one a sensitivity analysis can read: a column added to the runs
    /// without being added here would be refused as "unknown".
    #[test]
    fn analysis_metrics_cover_the_run_columns() {
        let not_for_analysis = ["peak_axle", "t_lift", "s_lift", "lift_axle"];
        for c in METRIC_COLUMNS {
            assert_eq!(
                ANALYSIS_COLUMNS.contains(&c),
                !not_for_analysis.contains(&c),
                "{c}"
            );
        }
        for c in ANALYSIS_COLUMNS.iter().chain(&SUBSET_METRICS) {
            assert!(METRIC_COLUMNS.contains(c), "{c} is not a run column");
        }
    }
}
