//! One run's configuration ([`RunConfig`]) and the dotted keys that set it: the base
//! configuration of a study with a design point's factor values applied.

use slosh_core::coupled::PlaneLiquid;
use slosh_core::{
    Cargo, Scheme, SectionShape, SloshModel, SolverSettings, TankParams, TankerModel, VehicleParams,
};
use slosh_sampler::{Direction, Maneuver, ManeuverSpec};
use std::path::Path;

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
    /// How many fills `tank.fills` lists (`None` when it is not given).
    pub fills_listed: Option<usize>,
    /// The highest compartment a `tank.fill_<i>` factor sets, from 1.
    pub highest_fill_key: Option<usize>,
}

/// The tank section as a study gives it: `tank.section = "circle" | "ellipse" | "rectangle"`,
/// `tank.diameter`, and the ellipse's or rectangle's `tank.width` and `tank.height`, each the
/// diameter unless given (a circle takes `tank.diameter` and ignores them, so that a sweep
/// may switch between them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionKeys {
    /// `tank.section = "ellipse"`.
    pub ellipse: bool,
    /// `tank.section = "rectangle"`.
    pub rectangle: bool,
    /// `tank.diameter`, m.
    pub diameter: f64,
    /// `tank.width`, m.
    pub width: Option<f64>,
    /// `tank.height`, m.
    pub height: Option<f64>,
}

/// The default tank's: a circle of its diameter.
impl Default for SectionKeys {
    fn default() -> Self {
        Self {
            ellipse: false,
            rectangle: false,
            diameter: TankParams::default().section.size().1,
            width: None,
            height: None,
        }
    }
}

impl SectionKeys {
    /// The section these keys give.
    pub fn section(&self) -> SectionShape {
        let diameter = self.diameter;
        let (width, height) = (
            self.width.unwrap_or(diameter),
            self.height.unwrap_or(diameter),
        );
        if self.rectangle {
            SectionShape::Rectangle { width, height }
        } else if self.ellipse {
            SectionShape::Ellipse { width, height }
        } else {
            SectionShape::Circle { diameter }
        }
    }

    /// `circle`, `ellipse` or `rectangle`.
    pub fn name(&self) -> &'static str {
        if self.rectangle {
            "rectangle"
        } else if self.ellipse {
            "ellipse"
        } else {
            "circle"
        }
    }
}

/// A configuration's liquids in words: "liquid: roll bounded-pendulum, pitch shallow-water
/// (modal parameters)", as `check`, `show` and the manifest say them.
pub fn liquids_line(roll: &str, pitch: &str, slosh_model: &str) -> String {
    format!("liquid: roll {roll}, pitch {pitch} ({slosh_model} parameters)")
}

/// `solver.shallow_cells` from a study's number: a whole number of 8 to 4096 cells.
pub(super) fn shallow_cells(value: f64) -> Result<usize, String> {
    if value.fract() == 0.0 && (8.0..=4096.0).contains(&value) {
        Ok(value as usize)
    } else {
        Err(format!(
            "solver.shallow_cells = {value}: expected a whole number of 8 to 4096 cells"
        ))
    }
}

/// The most compartments a tank may be divided into.
pub const MAX_COMPARTMENTS: f64 = 100.0;

/// The keys whose values are names rather than numbers, and the names they take.
pub(super) const CATEGORICAL: &[(&str, &[&str])] = &[
    ("tank.cargo", &["sloshing", "rigid"]),
    ("solver.scheme", &Scheme::NAMES),
    ("maneuver.direction", &["left", "right"]),
    ("tank.slosh_model", &SloshModel::NAMES),
    ("tank.section", &["circle", "ellipse", "rectangle"]),
    ("tank.longitudinal_baffle", &["false", "true"]),
    ("liquid.roll", &ROLL_LIQUIDS),
    ("liquid.pitch", &PlaneLiquid::NAMES),
];

/// The liquids of the roll plane (shallow water runs along the compartments: pitch only).
pub(super) const ROLL_LIQUIDS: [&str; 2] = [PlaneLiquid::NAMES[0], PlaneLiquid::NAMES[1]];

pub(super) const VEHICLE_KEYS: &[&str] = &[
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

pub(super) const TANK_KEYS: &[&str] = &[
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

pub(super) fn vehicle_field<'a>(v: &'a mut VehicleParams, key: &str) -> Option<&'a mut f64> {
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

/// The compartment (from 1) of a `fill_<i>` key, `i` from 1 to [`MAX_COMPARTMENTS`].
pub(crate) fn compartment_of_fill_key(key: &str) -> Option<usize> {
    let i: usize = key.strip_prefix("fill_")?.parse().ok()?;
    (1..=MAX_COMPARTMENTS as usize).contains(&i).then_some(i)
}

/// Sets a numeric tank key (the section's keys excepted: see [`RunConfig::set_number`]).
pub(super) fn set_tank(t: &mut TankParams, key: &str, value: f64) -> Result<bool, String> {
    let o = &mut t.overrides;
    match key {
        "length" => t.length = value,
        "center_height" => t.center_height = value,
        "density" => t.density = value,
        "fill" => t.set_fill(value),
        "slosh_damping_ratio" => t.slosh_damping_ratio = value,
        k if compartment_of_fill_key(k).is_some() => {
            let i = compartment_of_fill_key(k).expect("matched");
            t.set_compartment_fill(i - 1, value);
        }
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
pub(super) fn parse_bool(name: &str) -> Option<bool> {
    match name {
        "false" => Some(false),
        "true" => Some(true),
        _ => None,
    }
}

pub(super) fn parse_cargo(name: &str) -> Option<Cargo> {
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
            Some(("tank", k)) => TANK_KEYS.contains(&k) || compartment_of_fill_key(k).is_some(),
            Some(("solver", k)) => [
                "dt",
                "rk4_max_step",
                "liquid_step",
                "shallow_step",
                "shallow_cells",
            ]
            .contains(&k),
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
            Some(("tank", "diameter")) => {
                self.section.diameter = value;
                true
            }
            Some(("tank", "width")) => {
                self.section.width = Some(value);
                true
            }
            Some(("tank", "height")) => {
                self.section.height = Some(value);
                true
            }
            Some(("tank", k)) => {
                if let Some(i) = compartment_of_fill_key(k) {
                    self.highest_fill_key = Some(self.highest_fill_key.map_or(i, |h| h.max(i)));
                } else if k == "fill" {
                    self.fills_listed = None;
                    self.highest_fill_key = None;
                }
                set_tank(&mut self.tank, k, value)?
            }
            Some(("solver", "dt")) => {
                self.solver.dt = value;
                true
            }
            Some(("solver", "rk4_max_step")) => {
                self.solver.rk4_max_step = value;
                true
            }
            Some(("solver", "liquid_step")) => {
                self.solver.liquid_step = value;
                true
            }
            Some(("solver", "shallow_step")) => {
                self.solver.shallow_step = value;
                true
            }
            Some(("solver", "shallow_cells")) => {
                self.solver.shallow_cells = shallow_cells(value)?;
                true
            }
            Some(("maneuver", k)) => {
                return self.maneuver.set_param(k, value).map_err(|e| e.to_string());
            }
            _ => false,
        };
        if ok {
            self.tank.section = self.section.section();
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
    /// `tank.longitudinal_baffle`, `solver.scheme`, `maneuver.direction`, `liquid.roll`,
    /// `liquid.pitch`).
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
                (self.section.ellipse, self.section.rectangle) = match label {
                    "circle" => (false, false),
                    "ellipse" => (true, false),
                    "rectangle" => (false, true),
                    _ => return Err(bad()),
                };
                self.tank.section = self.section.section();
            }
            "tank.longitudinal_baffle" => {
                self.tank.longitudinal_baffle = parse_bool(label).ok_or_else(bad)?
            }
            "solver.scheme" => self.solver.scheme = Scheme::from_name(label).ok_or_else(bad)?,
            "liquid.roll" if ROLL_LIQUIDS.contains(&label) => {
                self.solver.liquids.roll = PlaneLiquid::from_name(label).ok_or_else(bad)?
            }
            "liquid.pitch" => {
                self.solver.liquids.pitch = PlaneLiquid::from_name(label).ok_or_else(bad)?
            }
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
        self.check_fills()?;
        self.check_diameter()?;
        self.check_paper_keys()?;
        if self.tank.slosh_model == SloshModel::Geometric {
            return Err(format!(
                "tank.slosh_model = \"geometric\" with maneuver.kind = \"{}\": expected \
                 maneuver.kind = \"steady-state\" (the geometric liquid's statics) or another \
                 slosh model (\"paper\", \"modal\") for a time history",
                self.maneuver.kind.as_str()
            ));
        }
        let l = self.solver.liquids;
        if !l.is_linear() && self.solver.scheme != Scheme::ExactFoh && self.cargo == Cargo::Sloshing
        {
            return Err(format!(
                "solver.scheme = \"{}\" with liquid.roll = \"{}\", liquid.pitch = \"{}\": the \
                 scheme steps the linear pendulums, and these liquids take their own steps \
                 (solver.liquid_step); expected no solver.scheme, or liquid.roll = liquid.pitch = \
                 \"pendulum\"",
                self.solver.scheme.as_str(),
                l.roll.as_str(),
                l.pitch.as_str()
            ));
        }
        let model =
            TankerModel::new(&self.vehicle, &self.tank, self.cargo).map_err(|e| e.to_string())?;
        let maneuver = self
            .maneuver
            .build_in(study_dir)
            .map_err(|e| e.to_string())?;
        Ok((model, maneuver))
    }

    /// Checks a steady-state run's configuration: its deceleration, fills and tanker (the
    /// geometric liquid's, or the pendulum model's), as its run will build them.
    pub fn check_steady(&self) -> Result<(), String> {
        self.check_fills()?;
        self.check_diameter()?;
        self.check_paper_keys()?;
        self.maneuver
            .steady_deceleration()
            .map_err(|e| e.to_string())?;
        if self.tank.slosh_model == SloshModel::Geometric {
            self.tank
                .geometric_tanker(&self.vehicle)
                .map_err(|e| e.to_string())?;
        } else {
            TankerModel::new(&self.vehicle, &self.tank, self.cargo).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// Refuses a `tank.diameter` out of range whatever the section: an ellipse or a
    /// rectangle takes it for a size not given, and a sweep may switch back to a circle.
    pub fn check_diameter(&self) -> Result<(), String> {
        let d = self.section.diameter;
        if d.is_finite() && d > 0.0 && d <= slosh_core::error::MAX_PARAMETER_MAGNITUDE {
            Ok(())
        } else {
            Err(format!(
                "tank.diameter = {d}: expected a finite number > 0 and at most {:e}",
                slosh_core::error::MAX_PARAMETER_MAGNITUDE
            ))
        }
    }

    /// Refuses the keys the paper's pendulum does not take (a non-circular section, a
    /// longitudinal baffle) and a rectangle on another model than the geometric one.
    pub fn check_paper_keys(&self) -> Result<(), String> {
        // Named by their values as the study writes them (the plant's own check knows only
        // numbers).
        if self.section.rectangle && self.tank.slosh_model != SloshModel::Geometric {
            return Err(format!(
                "tank.section = \"rectangle\" with tank.slosh_model = \"{}\": expected the \
                 geometric slosh model (tank.slosh_model = \"geometric\"), the one model of a \
                 rectangular section",
                self.tank.slosh_model.as_str()
            ));
        }
        if self.tank.slosh_model == SloshModel::Paper {
            let modal_only = "expected the modal slosh model (tank.slosh_model = \"modal\"): \
                              the paper's pendulum is for one circular compartment";
            if self.section.ellipse || self.section.rectangle {
                return Err(format!(
                    "tank.section = \"{}\": {modal_only}",
                    self.section.name()
                ));
            }
            if self.tank.longitudinal_baffle {
                return Err(format!("tank.longitudinal_baffle = true: {modal_only}"));
            }
        }
        Ok(())
    }

    /// Checks that `tank.fills` gives one fill per compartment and that no `tank.fill_<i>`
    /// names a compartment the tank does not have.
    pub fn check_fills(&self) -> Result<(), String> {
        let n = self.tank.compartments as usize;
        if let Some(listed) = self.fills_listed
            && listed != n
        {
            return Err(format!(
                "tank.fills: {listed} fill(s) for {n} compartment(s) (tank.compartments = {n}); \
                 expected one fill per compartment, from the front"
            ));
        }
        if let Some(i) = self.highest_fill_key
            && i > n
        {
            return Err(format!(
                "tank.fill_{i}: compartment {i} of a tank of {n} compartment(s); expected \
                 tank.fill_1 to tank.fill_{n}"
            ));
        }
        Ok(())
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
