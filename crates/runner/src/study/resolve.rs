//! A study file resolved, part by part: its base configuration and its designs (the
//! errors named by the caller's `err`, which adds the file).

use super::analysis::{
    SUBSET_KEYS, SubsetSpec, check_method_keys, sensitivity_spec_of, subset_spec,
};
use super::config::{
    CATEGORICAL, MAX_COMPARTMENTS, ROLL_LIQUIDS, RunConfig, SectionKeys, parse_cargo, set_tank,
    vehicle_field,
};
use super::factor::Factor;
use super::file::{DesignMethod, DesignTable, StudyFile, floats, level_names};
use serde::Deserialize;
use slosh_core::coupled::{Liquids, PlaneLiquid};
use slosh_core::{Cargo, Preset, Scheme, SloshModel, SolverSettings};
use slosh_sampler::{DesignSpec, Distribution, GridValues, Method};

/// The base configuration of a study: the preset's vehicle and tank, then every key the
/// study gives them, and its solver.
pub(super) fn base_config<E>(raw: &StudyFile, err: &impl Fn(String) -> E) -> Result<RunConfig, E> {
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
    let fills_listed = match &t.fills {
        None => None,
        Some(fills) => {
            if t.fill.is_some() {
                return Err(err(
                    "tank.fills and tank.fill are both given: expected one of them (a fill \
                     per compartment, or one for all)"
                        .into(),
                ));
            }
            if fills.is_empty() || fills.len() > MAX_COMPARTMENTS as usize {
                return Err(err(format!(
                    "tank.fills: {} fill(s): expected one fill per compartment, 1 to {}",
                    fills.len(),
                    MAX_COMPARTMENTS
                )));
            }
            tank.set_fill(fills[0]);
            for (i, &f) in fills.iter().enumerate() {
                tank.set_compartment_fill(i, f);
            }
            Some(fills.len())
        }
    };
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
    let (ellipse, rectangle) = match t.section.as_deref() {
        None | Some("circle") => (false, false),
        Some("ellipse") => (true, false),
        Some("rectangle") => (false, true),
        Some(name) => {
            return Err(err(format!(
                "tank.section = {name:?}: expected \"circle\", \"ellipse\" or \"rectangle\""
            )));
        }
    };
    let section = SectionKeys {
        ellipse,
        rectangle,
        diameter: t.diameter.unwrap_or(SectionKeys::default().diameter),
        width: t.width,
        height: t.height,
    };
    tank.section = section.section();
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
    if let Some(h) = raw.solver.liquid_step {
        solver.liquid_step = h;
    }
    if let Some(h) = raw.solver.shallow_step {
        solver.shallow_step = h;
    }
    if let Some(n) = raw.solver.shallow_cells {
        solver.shallow_cells = super::config::shallow_cells(n).map_err(err)?;
    }
    for (key, name, names) in [
        ("liquid.roll", &raw.liquid.roll, &ROLL_LIQUIDS[..]),
        ("liquid.pitch", &raw.liquid.pitch, &PlaneLiquid::NAMES[..]),
    ] {
        if let Some(name) = name {
            let liquid = PlaneLiquid::from_name(name)
                .filter(|_| names.contains(&name.as_str()))
                .ok_or_else(|| {
                    err(format!(
                        "{key} = {name:?}: expected one of {}",
                        names.join(", ")
                    ))
                })?;
            if key == "liquid.roll" {
                solver.liquids.roll = liquid;
            } else {
                solver.liquids.pitch = liquid;
            }
        }
    }
    Ok(RunConfig {
        vehicle,
        tank,
        cargo,
        solver,
        maneuver: raw.maneuver.clone(),
        section,
        fills_listed,
        highest_fill_key: None,
    })
}

/// The liquids of a time-history study (docs/study-files.md, "The liquid of each plane"): a
/// study that names no liquid and no slosh model runs the liquids the validation chose
/// ([`Liquids::CHOSEN`]) with the modal model's parameters; one that names a slosh model
/// (anywhere: its base, a sweep, a design, a points column; or the paper's by giving its
/// explicit liquid, as the paper-table1 preset does), or a time-stepping scheme other than
/// the default (which steps the linear pendulums), and no liquid keeps that model's
/// linear pendulums in both planes, as study files meant before the liquids could be
/// chosen; a plane a study does not name takes the chosen liquid. `named_factor` says
/// whether a factor sets a key.
fn default_liquids(raw: &StudyFile, base: &mut RunConfig, named_factor: impl Fn(&str) -> bool) {
    // The paper's explicit liquid (its mass, centre of gravity or pendulum lengths, given or
    // from the paper-table1 preset) names the paper's model too.
    let o = &base.tank.overrides;
    let paper_liquid = o.liquid_mass.is_some()
        || o.cg_depth.is_some()
        || o.pendulum_length_roll.is_some()
        || o.pendulum_length_pitch.is_some();
    let paper_keys = [
        "liquid_mass",
        "cg_depth",
        "pendulum_length_roll",
        "pendulum_length_pitch",
    ]
    .iter()
    .any(|k| named_factor(&format!("tank.{k}")));
    // A time-stepping scheme steps the linear pendulums: naming one other than the default
    // (the paper's lagged scheme, zero-order hold, RK4), or sweeping it, names them.
    let scheme_named = raw
        .solver
        .scheme
        .as_deref()
        .is_some_and(|s| s != "exact-foh")
        || named_factor("solver.scheme");
    let model_named = raw.tank.slosh_model.is_some()
        || named_factor("tank.slosh_model")
        || paper_liquid
        || paper_keys
        || scheme_named;
    let roll_named = raw.liquid.roll.is_some() || named_factor("liquid.roll");
    let pitch_named = raw.liquid.pitch.is_some() || named_factor("liquid.pitch");
    if !(roll_named || pitch_named) && model_named {
        return;
    }
    if !model_named {
        base.tank.slosh_model = SloshModel::Modal;
    }
    if !roll_named {
        base.solver.liquids.roll = Liquids::CHOSEN.roll;
    }
    if !pitch_named {
        base.solver.liquids.pitch = Liquids::CHOSEN.pitch;
    }
}

/// The liquids of a study with its `factors`: a time history's by [`default_liquids`]; a
/// steady state takes no liquid key (its liquid is the statics of its slosh model).
pub(super) fn liquids(
    raw: &StudyFile,
    base: &mut RunConfig,
    factors: &[Factor],
    steady: bool,
) -> Result<(), String> {
    if !steady {
        default_liquids(raw, base, |key| factors.iter().any(|f| f.key == key));
        return Ok(());
    }
    let why = "a steady state's liquid is the statics of its slosh model; expected no liquid key \
               in a steady-state study";
    for (key, given) in [("roll", &raw.liquid.roll), ("pitch", &raw.liquid.pitch)] {
        if let Some(v) = given {
            return Err(format!("liquid.{key} = {v:?}: {why}"));
        }
    }
    match factors.iter().find(|f| f.key.starts_with("liquid.")) {
        Some(f) => Err(format!("{}: {why}", f.key)),
        None => Ok(()),
    }
}

/// A `[sweep]`'s full-factorial grid and its factors (a named key's levels become level
/// indices).
pub(super) fn grid_design<E>(
    sweep: &toml::Table,
    err: &impl Fn(String) -> E,
) -> Result<(DesignSpec, Vec<Factor>), E> {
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
            let values = GridValues::deserialize(floats(value)).map_err(|e: toml::de::Error| {
                err(format!(
                    "sweep.\"{key}\" = {value}: {}; expected a list of numbers, \
                         {{ linspace = [start, stop, n] }} or {{ logspace = [start, \
                         stop, n] }}",
                    e.message()
                ))
            })?;
            let log_spaced = matches!(values, GridValues::Logspace { .. });
            grid.push((key.clone(), values));
            factors.push(Factor {
                key: key.clone(),
                labels: None,
                log_spaced,
            });
        }
    }
    Ok((DesignSpec::Grid(grid), factors))
}

/// A random, sensitivity or subset `[design]` and its factors, with a subset study's event
/// and settings.
pub(super) fn random_design<E>(
    d: &DesignTable,
    raw: &StudyFile,
    err: &impl Fn(String) -> E,
) -> Result<(DesignSpec, Vec<Factor>, Option<SubsetSpec>), E> {
    let mut subset = None;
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
        let dist = Distribution::deserialize(floats(value)).map_err(|e: toml::de::Error| {
            err(format!(
                "design.factors.\"{key}\" = {value}: {}; expected {{ uniform = \
                     [lo, hi] }}, {{ normal = [mean, sd] }} (optionally with \
                     truncate = [lo, hi]) or {{ lognormal = [mu, sigma] }}",
                e.message()
            ))
        })?;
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
        // Points designs are resolved above.
        DesignMethod::Saltelli | DesignMethod::Morris | DesignMethod::Points => None,
        DesignMethod::Mc | DesignMethod::Subset => Some(Method::Mc),
        DesignMethod::Lhs => Some(Method::Lhs),
        DesignMethod::Sobol => Some(Method::Sobol),
    };
    let (spec, factors) = if let Some(method) = method {
        let samples = match (d.samples, &subset) {
            (Some(s), _) => s,
            (None, Some(s)) => s.settings.samples_per_level as u64,
            (None, None) => {
                return Err(err(
                    "design.samples: missing; expected the number of random points".into(),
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
    };
    Ok((spec, factors, subset))
}
