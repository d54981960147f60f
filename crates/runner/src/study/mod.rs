//! Study files: parsed as written ([`file`], the "low" form), then resolved once into a
//! validated [`Study`] (the "high" form: base configuration, expanded design, output
//! settings) before anything runs. Every error names the file, the key and what was
//! expected.
//!
//! * [`file`]: the TOML tables as written;
//! * [`config`]: one run's configuration and the keys that set it;
//! * [`analysis`]: the analyses a study asks for (sensitivity, subset simulation);
//! * [`fingerprint`]: the hash of a resolved study that results folders carry;
//! * here: [`Study`], its resolution and validation.

pub mod analysis;
pub mod config;
mod factor;
mod file;
pub mod fingerprint;
pub mod points;
mod resolve;

pub use analysis::{
    AnalysisSettings, DEFAULT_CONFIDENCE, DEFAULT_METRIC, DEFAULT_RESAMPLES, DEFAULT_SUBSET_METRIC,
    SubsetSpec,
};
pub use config::{MAX_COMPARTMENTS, RunConfig, SectionKeys};
pub use factor::Factor;
pub(crate) use file::floats;
pub use points::{PointsFormat, PointsInput};

use analysis::{check_method_keys, distribution_ends};
use config::CATEGORICAL;
pub use config::liquids_line;
use file::{DesignMethod, StudyFile, toml_message};
use resolve::{base_config, grid_design, random_design};

use crate::budget::Budget;
pub use crate::results::level_index;
use sha2::{Digest, Sha256};
use slosh_core::{Cargo, RolloverThreshold, Simulator, SloshModel, TankerModel};
use slosh_sampler::analysis::morris::MorrisSpec;
use slosh_sampler::analysis::sensitivity::SaltelliSpec;
use slosh_sampler::{Design, DesignSpec, ManeuverSpec};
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
    /// The columns of each compartment's fill as simulated (`tank.fill_1`, ...), written
    /// beside the factor columns of a study whose compartments hold fills of their own (none
    /// otherwise; a fill that is a factor keeps its factor column).
    pub fill_columns: Vec<String>,
    /// A points design's table as messages name it (`None` for other designs).
    pub points_name: Option<String>,
    /// Each point's id, when a points design's table has an `id` column: the runs carry it
    /// (in an `id` column after `seed`).
    pub point_ids: Option<std::sync::Arc<Vec<String>>>,
}

/// Most combinations of the levels of the factors that shape a run (the manoeuvre's and the
/// solver's) checked together by [`Study::parse`]; a larger grid is checked cell by cell.
const MAX_SIZE_COMBINATIONS: u64 = 1 << 16;

/// Largest study file read, bytes (16 MiB: a study is a page of TOML, and a file this large
/// is not one).
pub const MAX_STUDY_BYTES: u64 = 16 << 20;

/// Largest speed trace read, bytes (256 MiB: ten million rows of distance and speed).
pub const MAX_TRACE_BYTES: u64 = 256 << 20;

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

impl Study {
    /// Reads and validates a study file.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        Self::load_with_points(path, None)
    }

    /// [`Study::load`], with the points of `slosh evaluate` (see
    /// [`Study::parse_with_points`]).
    pub fn load_with_points(path: &Path, points: Option<PointsInput>) -> Result<Study, StudyError> {
        let file = path.display().to_string();
        let err = |message: String| StudyError {
            file: file.clone(),
            message,
        };
        let cannot = |e: std::io::Error| err(format!("cannot read the study file: {e}"));
        let bytes = std::fs::File::open(path)
            .and_then(|f| crate::input::read_bounded(f, MAX_STUDY_BYTES))
            .map_err(cannot)?
            .ok_or_else(|| {
                err(format!(
                    "the study file is larger than {} MiB: expected a study file (TOML) of at \
                     most {} MiB",
                    MAX_STUDY_BYTES >> 20,
                    MAX_STUDY_BYTES >> 20
                ))
            })?;
        let text = String::from_utf8(bytes).map_err(|_| {
            cannot(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                "stream did not contain valid UTF-8",
            ))
        })?;
        Self::parse_with_points(&text, path, points)
    }

    /// Validates a study given as text (`path` names it in messages and anchors relative paths).
    pub fn parse(text: &str, path: &Path) -> Result<Study, StudyError> {
        Self::parse_with_points(text, path, None)
    }

    /// [`Study::parse`], with the points of `slosh evaluate`: the study (without `[sweep]`,
    /// and without `[design]` or with a points design, whose table they replace) then runs
    /// one cell per point.
    pub fn parse_with_points(
        text: &str,
        path: &Path,
        given_points: Option<PointsInput>,
    ) -> Result<Study, StudyError> {
        let file = path.display().to_string();
        let err = |message: String| StudyError {
            file: file.clone(),
            message,
        };
        let raw: StudyFile = toml::from_str(text).map_err(|e| err(toml_message(&e)))?;
        let study_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();

        let mut base = base_config(&raw, &err)?;
        let t = &raw.tank;

        // The design: categorical sweep entries become level indices.
        let replicates = raw.replicates.unwrap_or(1);
        let mut subset = None;
        // The keys a factor may set are the base's (its manoeuvre's parameters).
        let keys = base.clone();
        let known =
            |key: &str| keys.is_numeric_key(key) || CATEGORICAL.iter().any(|(k, _)| *k == key);
        if given_points.is_some() {
            let other = match (&raw.sweep, &raw.design) {
                (Some(_), _) => Some("[sweep]".to_string()),
                (_, Some(d)) if d.method != DesignMethod::Points => {
                    Some(format!("[design] method = \"{}\"", d.method.as_str()))
                }
                _ => None,
            };
            if let Some(other) = other {
                return Err(err(format!(
                    "{other}: the points of slosh evaluate are the design: expected a study \
                     without [sweep] or [design] (or with method = \"points\", whose table \
                     --points replaces)"
                )));
            }
        }
        let mut points: Option<(PointsInput, Option<Vec<String>>, f64)> = None;
        let (design_spec, factors) = match (&raw.sweep, &raw.design) {
            (None, Some(d)) if d.method == DesignMethod::Points || given_points.is_some() => {
                if let Some(f) = &d.factors {
                    let key = f
                        .keys()
                        .next()
                        .map_or(String::new(), |k| format!(".\"{k}\""));
                    return Err(err(format!(
                        "design.factors{key}: not a key of method = \"points\": expected the \
                         factors as the columns of design.file"
                    )));
                }
                check_method_keys(d).map_err(err)?;
                let input = match (given_points, &d.file) {
                    (Some(input), _) => input,
                    // Standard input is `slosh evaluate --points -`'s: a study's table
                    // must be there again for a resume, a shard or a cluster task.
                    (None, Some(f)) if f == "-" => {
                        return Err(err(
                            "design.file = \"-\": expected the path of a CSV or Parquet file \
                             (a study reads its table again to resume, shard or check it; \
                             standard input is for slosh evaluate --points -)"
                                .into(),
                        ));
                    }
                    (None, Some(f)) => PointsInput::read(f, &study_dir)
                        .map_err(|e| err(format!("design.file = {f:?}: {e}")))?,
                    (None, None) => {
                        return Err(err(
                            "design.file: missing; expected the table of points (a CSV or \
                             Parquet file, one row a point, one column per study key)"
                                .into(),
                        ));
                    }
                };
                let table = points::parse(&input, &known).map_err(err)?;
                points = Some((input, table.ids, table.bytes));
                (DesignSpec::Points(table.rows), table.factors)
            }
            (None, None) if given_points.is_some() => {
                let input = given_points.expect("given");
                let table = points::parse(&input, &known).map_err(err)?;
                points = Some((input, table.ids, table.bytes));
                (DesignSpec::Points(table.rows), table.factors)
            }
            (Some(_), Some(_)) => {
                return Err(err(
                    "[sweep] and [design] are both given: expected one of them (a grid or a \
                     random design)"
                        .into(),
                ));
            }
            (None, None) => (DesignSpec::Single, vec![]),
            (Some(sweep), None) => grid_design(sweep, &err)?,
            (None, Some(d)) => {
                let (spec, factors, drawn_subset) = random_design(d, &raw, &err)?;
                subset = drawn_subset;
                (spec, factors)
            }
        };
        // An ellipse's or rectangle's sizes on a tank that is always a circle would be silently
        // ignored (a study that sweeps the section keeps them for its ellipses and rectangles).
        let has_sizes = |l: &str| l == "ellipse" || l == "rectangle";
        let can_have_sizes = base.section.ellipse
            || base.section.rectangle
            || factors.iter().any(|f| {
                f.key == "tank.section"
                    && f.labels
                        .as_ref()
                        .is_some_and(|l| l.iter().any(|l| has_sizes(l)))
            });
        if !can_have_sizes {
            let ellipse_only = "for an elliptic or rectangular section (tank.section = \
                                \"ellipse\" or \"rectangle\"); a circle takes tank.diameter";
            for (key, value) in [("width", t.width), ("height", t.height)] {
                if let Some(v) = value {
                    return Err(err(format!("tank.{key} = {v}: {ellipse_only}")));
                }
            }
            let table = if raw.sweep.is_some() {
                "sweep"
            } else {
                "design.factors"
            };
            if let Some(f) = factors
                .iter()
                .find(|f| f.key == "tank.width" || f.key == "tank.height")
            {
                return Err(err(format!("{table}.\"{}\": {ellipse_only}", f.key)));
            }
        }
        // A steady state's runs give both thresholds (srt_g with sloshing cargo, srt_rigid_g
        // with rigid cargo) and step no time: its cargo, solver and liquid keys would change
        // nothing.
        let steady = base.maneuver.kind == slosh_sampler::ManeuverKind::SteadyState;
        resolve::liquids(&raw, &mut base, &factors, steady).map_err(err)?;
        if base.maneuver.kind == slosh_sampler::ManeuverKind::SteadyState {
            let cargo_why = "a steady state gives both thresholds, srt_g (sloshing cargo) and \
                             srt_rigid_g (rigid cargo); expected no tank.cargo in a steady-state \
                             study";
            let solver_why = "a steady state steps no time; expected no solver key in a \
                              steady-state study";
            if let Some(c) = &t.cargo {
                return Err(err(format!("tank.cargo = {c:?}: {cargo_why}")));
            }
            let s = &raw.solver;
            for (key, given) in [
                ("scheme", s.scheme.as_ref().map(|v| format!("{v:?}"))),
                ("dt", s.dt.map(|v| v.to_string())),
                ("rk4_max_step", s.rk4_max_step.map(|v| v.to_string())),
                ("split_kinks", s.split_kinks.map(|v| v.to_string())),
                ("liquid_step", s.liquid_step.map(|v| v.to_string())),
                ("shallow_step", s.shallow_step.map(|v| v.to_string())),
                ("shallow_cells", s.shallow_cells.map(|v| v.to_string())),
            ] {
                if let Some(v) = given {
                    return Err(err(format!("solver.{key} = {v}: {solver_why}")));
                }
            }
            if let Some(f) = factors
                .iter()
                .find(|f| f.key == "tank.cargo" || f.key.starts_with("solver."))
            {
                let place = match (&points, &raw.sweep) {
                    (Some((input, _, _)), _) => format!("{}: column \"{}\"", input.name, f.key),
                    (None, Some(_)) => format!("sweep.\"{}\"", f.key),
                    (None, None) => format!("design.factors.\"{}\"", f.key),
                };
                let why = if f.key == "tank.cargo" {
                    cargo_why
                } else {
                    solver_why
                };
                return Err(err(format!("{place}: {why}")));
            }
        }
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
                let metrics = a.and_then(|a| a.metrics.clone()).unwrap_or_else(|| {
                    // A steady state's one metric is its threshold.
                    let steady = base.maneuver.kind == slosh_sampler::ManeuverKind::SteadyState;
                    vec![if steady { "srt_g" } else { DEFAULT_METRIC }.to_string()]
                });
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
        if let Some(a) = &analysis {
            let steady = base.maneuver.kind == slosh_sampler::ManeuverKind::SteadyState;
            if let Some(m) = a
                .metrics
                .iter()
                .find(|m| m.column().starts_with("srt_") != steady)
            {
                return Err(err(format!(
                    "analysis.metrics: {:?}: not a metric of a {} study's runs; expected {}",
                    m.to_string(),
                    base.maneuver.kind.as_str(),
                    if steady {
                        "srt_g or srt_rigid_g (a steady state has no time history)"
                    } else {
                        "a run column of a time history, such as lltr_max (srt_g is a \
                         steady-state study's)"
                    }
                )));
            }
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
        if let Some(a) = &analysis {
            budget.analysis_bytes = crate::budget::analysis_bytes(design.n_runs(), a.metrics.len());
        }
        let mut input_digests = input_digests(&base.maneuver, &study_dir).map_err(err)?;
        let (points_name, point_ids) = match points {
            Some((input, ids, bytes)) => {
                budget.points_bytes = bytes;
                input_digests.push((format!("design.file = {:?}", input.name), input.digest()));
                (Some(input.name), ids.map(std::sync::Arc::new))
            }
            None => (None, None),
        };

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
            fill_columns: Vec::new(),
            points_name,
            point_ids,
        };
        let mut study = study;
        study.fill_columns = study.compute_fill_columns();
        if let Err(e) = study.validate_levels(&study_dir) {
            // A table's bad value is named by its row: the first row that fails.
            let e = match study.points_name {
                Some(_) => study.validate_cells(&study_dir).err().unwrap_or(e),
                None => e,
            };
            return Err(err(e));
        }
        study.validate_run_sizes(&study_dir).map_err(err)?;
        study.validate_cells(&study_dir).map_err(err)?;
        if let Some(s) = &study.subset {
            let inputs = study.normal_inputs().map_err(err)?;
            crate::budget::check_subset(
                s.settings.samples_per_level as u64,
                inputs.len(),
                study.factors.len(),
                s.settings.max_levels as u64,
                &mut study.budget,
            )
            .map_err(err)?;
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

    /// Factor values as the runs record them: the values simulated ([`Self::number`]: a
    /// random design's draw of `tank.compartments` is the whole number it simulates), level
    /// indices of named factors as they are.
    pub fn recorded(&self, values: &[f64]) -> Vec<f64> {
        self.factors
            .iter()
            .zip(values)
            .map(|(f, &v)| match f.labels {
                Some(_) => v,
                None => self.number(&f.key, v),
            })
            .collect()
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

    /// Whether the study's runs are steady states (`maneuver.kind = "steady-state"`).
    pub fn is_steady(&self) -> bool {
        self.base.maneuver.kind == slosh_sampler::ManeuverKind::SteadyState
    }

    /// The fill columns (see [`Study::fill_columns`]): one per compartment of the largest
    /// tank of the design, when the compartments hold fills of their own (`tank.fills`, a
    /// `tank.fill_<i>` factor) or the geometric model's tank has more than one.
    fn compute_fill_columns(&self) -> Vec<String> {
        let is_fill_factor = |k: &str| {
            k.strip_prefix("tank.")
                .and_then(config::compartment_of_fill_key)
                .is_some()
        };
        let compartments_factor = self
            .factors
            .iter()
            .position(|f| f.key == "tank.compartments");
        let most = match compartments_factor {
            None => self.base.tank.compartments as usize,
            Some(i) => match (&self.design_spec, self.design.grid_levels()) {
                (DesignSpec::Grid(_), Some(grid)) => {
                    grid[i].iter().fold(0.0_f64, |m, v| m.max(*v)) as usize
                }
                (DesignSpec::Random { factors, .. }, _)
                | (DesignSpec::Saltelli(SaltelliSpec { factors, .. }), _)
                | (DesignSpec::Morris(MorrisSpec { factors, .. }), _) => {
                    distribution_ends(&factors[i].1)
                        .into_iter()
                        .fold(0.0_f64, f64::max)
                        .round() as usize
                }
                (DesignSpec::Points(rows), _) => rows.column(i).fold(0.0_f64, f64::max) as usize,
                _ => self.base.tank.compartments as usize,
            },
        }
        .clamp(1, MAX_COMPARTMENTS as usize);
        let own_fills = self.base.tank.has_compartment_fills()
            || self.factors.iter().any(|f| is_fill_factor(&f.key));
        let geometric_compartments =
            self.base.tank.slosh_model == SloshModel::Geometric && most > 1;
        if !(own_fills || geometric_compartments) {
            return Vec::new();
        }
        (1..=most)
            .map(|i| format!("tank.fill_{i}"))
            .filter(|name| !self.factors.iter().any(|f| &f.key == name))
            .collect()
    }

    /// A run's values of the fill columns: its compartments' fills (`None` past its
    /// compartments, or for a configuration that could not be resolved).
    pub fn fill_values(&self, config: Option<&RunConfig>) -> Vec<Option<f64>> {
        self.fill_columns
            .iter()
            .map(|name| {
                let i: usize = name["tank.fill_".len()..].parse().expect("a fill column");
                config
                    .filter(|c| i <= c.tank.compartments as usize)
                    .map(|c| c.tank.fill_of(i - 1))
            })
            .collect()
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
        // `tank.fill` sets every compartment's fill, so it goes before any `tank.fill_<i>`
        // (whatever the column or key order) rather than undoing them.
        let whole_fill_first = self
            .factors
            .iter()
            .zip(factor_values)
            .filter(|(f, _)| f.key == "tank.fill")
            .chain(
                self.factors
                    .iter()
                    .zip(factor_values)
                    .filter(|(f, _)| f.key != "tank.fill"),
            );
        for (factor, &value) in whole_fill_first {
            match &factor.labels {
                Some(labels) => {
                    config.set_label(&factor.key, &labels[level_index(value, labels.len())])?
                }
                None => config.set_number(&factor.key, self.number(&factor.key, value))?,
            }
        }
        Ok(())
    }

    /// The values at which each factor is checked on its own: every level of a grid factor
    /// and of a categorical one, the ends of a random factor's range
    /// ([`analysis::distribution_ends`]); with the factor's index and its key as the study
    /// writes it (`sweep."tank.fill"`, `design.factors."tank.fill"`).
    fn factor_levels(&self) -> Vec<(usize, String, Vec<f64>)> {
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
            (DesignSpec::Points(rows), _) => {
                // The ends of each column (every level present, for a named key): the box
                // the points span, as for a random design's ranges.
                let name = self.points_name.as_deref().unwrap_or("design.file");
                for (i, factor) in self.factors.iter().enumerate() {
                    let values = match &factor.labels {
                        Some(_) => {
                            let present: std::collections::BTreeSet<u64> =
                                rows.column(i).map(|v| v as u64).collect();
                            present.into_iter().map(|l| l as f64).collect()
                        }
                        None => {
                            let (lo, hi) = rows.column_range(i);
                            if lo == hi { vec![lo] } else { vec![lo, hi] }
                        }
                    };
                    levels.push((i, format!("{name}: column \"{}\"", factor.key), values));
                }
            }
            _ => {}
        }
        levels
    }

    /// Checks every level of every factor on its own (each grid level, each random factor at
    /// the ends of its range) against the base configuration, and takes the resource budget
    /// and the step warnings over them. The levels are independent per factor, so this
    /// covers a grid of any size; [`Self::validate_run_sizes`] and [`Self::validate_cells`]
    /// then check combinations.
    fn validate_levels(&mut self, study_dir: &Path) -> Result<(), String> {
        let mut budget = self.budget.clone();
        let mut warnings = Vec::new();
        let check = |config: &RunConfig,
                     what: &str,
                     budget: &mut Budget,
                     warnings: &mut Vec<String>|
         -> Result<(), String> {
            if config.maneuver.kind == slosh_sampler::ManeuverKind::SteadyState {
                return config.check_steady();
            }
            let (model, maneuver) = config.build(study_dir)?;
            crate::budget::check_config(&model, &maneuver, &config.solver, what, budget, warnings)?;
            Simulator::new(&model, config.solver).map_err(|e| e.to_string())?;
            Ok(())
        };
        // A key that the design gives every cell (a swept radius) need not be in the base:
        // when the base alone is not a run, the levels are checked against the design's first
        // cell (every grid factor at its first level, a table's first row), and the base's
        // error stands when that cell is no run either.
        let reference = match check(&self.base, "", &mut budget, &mut warnings) {
            Ok(()) => self.base.clone(),
            Err(e) if self.factors.is_empty() || self.design.n_cells() == 0 => return Err(e),
            Err(e) => {
                let first = self.design.cell_factors(0);
                match self.config_for(&first) {
                    Ok(c) if check(&c, "", &mut budget, &mut warnings).is_ok() => c,
                    _ => return Err(e),
                }
            }
        };
        // A table's columns are not independent (a row's compartments and its fills, its
        // diameter and its centre height): its rows decide, each checked whole by
        // `validate_cells`, and a column's end that fails on its own is left to them.
        let points = matches!(self.design_spec, DesignSpec::Points(_));
        let levels = self.factor_levels();
        // A compartment's fill is checked on the largest tank the design has (the cells
        // that have fewer compartments than it names are each refused by `validate_cells`).
        let most_compartments = levels
            .iter()
            .find(|(i, _, _)| self.factors[*i].key == "tank.compartments")
            .and_then(|(_, _, v)| v.iter().copied().reduce(f64::max))
            .map(|n| self.number("tank.compartments", n));
        for (i, key, values) in levels.iter().cloned() {
            let fill_of_compartment = self.factors[i]
                .key
                .strip_prefix("tank.")
                .and_then(config::compartment_of_fill_key)
                .is_some();
            for value in values {
                let mut config = reference.clone();
                if fill_of_compartment
                    && let Some(n) = most_compartments
                    && let Err(e) = config.set_number("tank.compartments", n)
                {
                    if points {
                        continue;
                    }
                    return Err(e);
                }
                let shown = match self.set_level(&mut config, i, value) {
                    Ok(shown) => shown,
                    Err(_) if points => continue,
                    Err(e) => return Err(e),
                };
                let what = format!("{key} = {shown}");
                match check(&config, &what, &mut budget, &mut warnings) {
                    Ok(()) => {}
                    Err(_) if points => {}
                    Err(e) if e.contains(&what) => return Err(e),
                    Err(e) => return Err(format!("{what}: {e}")),
                }
            }
        }
        self.budget = budget;
        self.warnings = warnings;
        Ok(())
    }

    /// Sets factor `i` of `config` to its design value `value`; returns the value as shown
    /// in messages (a level's name in quotes, or the number).
    fn set_level(&self, config: &mut RunConfig, i: usize, value: f64) -> Result<String, String> {
        let factor = &self.factors[i];
        Ok(match &factor.labels {
            Some(labels) => {
                let label = &labels[level_index(value, labels.len())];
                config.set_label(&factor.key, label)?;
                format!("{label:?}")
            }
            None => {
                config.set_number(&factor.key, self.number(&factor.key, value))?;
                crate::budget::round_sig(value)
            }
        })
    }

    /// Checks the size of a run ([`crate::budget::check_run`]: `dt` against the run's
    /// duration, its samples and RK4 steps) on every combination of the levels of the factors
    /// that shape a run, the manoeuvre's and the solver's, and takes the budget over them. A
    /// run's size comes from those keys together, which [`Self::validate_levels`] takes one
    /// at a time: this covers every run size of a grid, and for a random design the corners of
    /// the box its factors' ranges span, which its draws come arbitrarily close to. Past
    /// [`MAX_SIZE_COMBINATIONS`] combinations [`Self::validate_cells`] is left to check each
    /// cell. A combination whose manoeuvre cannot be built is left to that check too.
    fn validate_run_sizes(&mut self, study_dir: &Path) -> Result<(), String> {
        let shaping: Vec<(usize, String, Vec<f64>)> = self
            .factor_levels()
            .into_iter()
            .filter(|(i, _, _)| {
                let key = &self.factors[*i].key;
                key.starts_with("maneuver.") || key.starts_with("solver.")
            })
            .collect();
        let combinations = shaping
            .iter()
            .try_fold(1u64, |n, (_, _, values)| n.checked_mul(values.len() as u64));
        if shaping.len() < 2 || combinations.is_none_or(|n| n > MAX_SIZE_COMBINATIONS) {
            return Ok(());
        }
        let mut budget = self.budget.clone();
        for k in 0..combinations.unwrap_or(0) {
            let mut config = self.base.clone();
            let mut what = Vec::with_capacity(shaping.len());
            let mut rest = k;
            for (i, key, values) in &shaping {
                let value = values[(rest % values.len() as u64) as usize];
                rest /= values.len() as u64;
                what.push(format!(
                    "{key} = {}",
                    self.set_level(&mut config, *i, value)?
                ));
            }
            // A steady-state run has no time history to size.
            if config.maneuver.kind == slosh_sampler::ManeuverKind::SteadyState {
                continue;
            }
            let Ok(maneuver) = config.maneuver.build_in(study_dir) else {
                continue;
            };
            crate::budget::check_run(&maneuver, &config.solver, &what.join(", "))?
                .into_budget(&mut budget);
        }
        self.budget = budget;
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
        // A table of points is checked row by row however long: its rows were written one
        // by one, and a bad one is the user's to fix.
        let n = match self.points_name {
            Some(_) => self.design.n_cells(),
            None => self.design.n_cells().min(1_000_000),
        };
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
            // Values in the shortest form that reads back (1e300, not 301 digits).
            let describe = || {
                self.factors
                    .iter()
                    .zip(&values)
                    .map(|(f, v)| match &f.labels {
                        Some(l) => format!("{} = {:?}", f.key, l[level_index(*v, l.len())]),
                        None => format!("{} = {v:?}", f.key),
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let in_cell = |e: String| match &self.points_name {
                Some(name) => format!("{name}: row {} ({}): {e}", cell + 1, describe()),
                None if self.factors.is_empty() => e,
                None => format!("design cell {cell} ({}): {e}", describe()),
            };
            let config = self.config_for(&values).map_err(in_cell)?;
            if last.as_ref().is_some_and(|l| l == &config) {
                continue;
            }
            if config.maneuver.kind == slosh_sampler::ManeuverKind::SteadyState {
                config.check_steady().map_err(in_cell)?;
                last = Some(config);
                continue;
            }
            let (model, maneuver) = config.build(study_dir).map_err(in_cell)?;
            if !self.factors.is_empty() {
                let what = match &self.points_name {
                    Some(name) => format!("{name}: row {}: {}", cell + 1, describe()),
                    None => format!("design cell {cell}: {}", describe()),
                };
                crate::budget::check_run(&maneuver, &config.solver, &what)?;
            }
            if last.as_ref().is_none_or(|l| !l.same_plant(&config)) {
                Simulator::new(&model, config.solver).map_err(|e| e.to_string())?;
            }
            last = Some(config);
        }
        Ok(())
    }

    /// A hash of the resolved study (everything that determines the results; not the output
    /// folder), so that `--resume` refuses to mix results of different studies: see
    /// [`fingerprint`].
    pub fn fingerprint(&self) -> String {
        fingerprint::fingerprint(self)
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
        // Read before the trace is parsed: an endless device is cut here.
        let bytes = std::fs::File::open(&path)
            .and_then(|f| crate::input::read_bounded(f, MAX_TRACE_BYTES))
            .map_err(|e| {
                format!(
                    "maneuver.speed_profile.csv = {:?}: cannot read {}: {e}",
                    csv.csv,
                    path.display()
                )
            })?
            .ok_or_else(|| {
                format!(
                    "maneuver.speed_profile.csv = {:?}: {} is larger than {} MiB: expected a \
                     speed trace (CSV) of at most {} MiB",
                    csv.csv,
                    path.display(),
                    MAX_TRACE_BYTES >> 20,
                    MAX_TRACE_BYTES >> 20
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
