//! Vehicle parameters and the cargo kind (the named presets of a vehicle and its tank are
//! [`crate::model::Preset`]).

use crate::error::{
    ParamError, in_closed_unit, in_magnitude, in_open_unit, non_negative, positive,
};

/// Standard gravity used by the defaults, m/s^2.
pub const GRAVITY: f64 = 9.81;

/// The sprung chassis and suspension of a two-axle straight tanker.
///
/// Defaults are the paper's Table 1 where it gives a value, and otherwise chosen here
/// (marked *chosen*); all are overridable.
///
/// | field | default | unit | source |
/// |---|---|---|---|
/// | `chassis_mass` | 4000 | kg | Table 1 |
/// | `chassis_inertia_roll` (about the chassis CG) | 1305 | kg m^2 | Table 1 |
/// | `chassis_inertia_pitch` (about the chassis CG) | 652 | kg m^2 | Table 1 |
/// | `chassis_cg_height` (above the roll/pitch pivot at the ground) | 1.1 | m | chosen |
/// | `track` | 2.0 | m | chosen |
/// | `wheelbase` | 6.5 | m | Table 1 |
/// | `roll_stiffness` | 7.056e6 | N m/rad | Table 1 |
/// | `pitch_stiffness` | 118.3e6 | N m/rad | Table 1 |
/// | `roll_damping` | 180e3 | N m s/rad | chosen |
/// | `pitch_damping` | 700e3 | N m s/rad | chosen |
/// | `front_load_share` (static share of weight on the front axle) | 0.40 | – | chosen |
/// | `front_roll_stiffness_share` | 0.5 | – | chosen |
/// | `gravity` | 9.81 | m/s^2 | chosen |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleParams {
    /// Sprung chassis mass `m_c`, kg.
    pub chassis_mass: f64,
    /// Chassis roll inertia about its CG, kg m^2.
    pub chassis_inertia_roll: f64,
    /// Chassis pitch inertia about its CG, kg m^2.
    pub chassis_inertia_pitch: f64,
    /// Chassis CG height `h_c` above the pivot (the ground), m.
    pub chassis_cg_height: f64,
    /// Track width `T`, m.
    pub track: f64,
    /// Wheelbase `b`, m.
    pub wheelbase: f64,
    /// Equivalent roll stiffness `k`, N m/rad.
    pub roll_stiffness: f64,
    /// Equivalent pitch stiffness `k`, N m/rad.
    pub pitch_stiffness: f64,
    /// Equivalent roll damping `c`, N m s/rad.
    pub roll_damping: f64,
    /// Equivalent pitch damping `c`, N m s/rad.
    pub pitch_damping: f64,
    /// Static share of the total weight on the front axle `s_f`.
    pub front_load_share: f64,
    /// Share of the roll moment carried by the front axle `psi_f`.
    pub front_roll_stiffness_share: f64,
    /// Gravitational acceleration `g`, m/s^2.
    pub gravity: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            chassis_mass: 4000.0,
            chassis_inertia_roll: 1305.0,
            chassis_inertia_pitch: 652.0,
            chassis_cg_height: 1.1,
            track: 2.0,
            wheelbase: 6.5,
            roll_stiffness: 7.056e6,
            pitch_stiffness: 118.3e6,
            roll_damping: 180e3,
            pitch_damping: 700e3,
            front_load_share: 0.40,
            front_roll_stiffness_share: 0.5,
            gravity: GRAVITY,
        }
    }
}

impl VehicleParams {
    /// Checks the range of every field; the error names it (`vehicle.<field>`).
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("vehicle.chassis_mass", self.chassis_mass)?;
        non_negative("vehicle.chassis_inertia_roll", self.chassis_inertia_roll)?;
        non_negative("vehicle.chassis_inertia_pitch", self.chassis_inertia_pitch)?;
        positive("vehicle.chassis_cg_height", self.chassis_cg_height)?;
        positive("vehicle.track", self.track)?;
        positive("vehicle.wheelbase", self.wheelbase)?;
        positive("vehicle.roll_stiffness", self.roll_stiffness)?;
        positive("vehicle.pitch_stiffness", self.pitch_stiffness)?;
        non_negative("vehicle.roll_damping", self.roll_damping)?;
        non_negative("vehicle.pitch_damping", self.pitch_damping)?;
        in_open_unit("vehicle.front_load_share", self.front_load_share)?;
        in_closed_unit(
            "vehicle.front_roll_stiffness_share",
            self.front_roll_stiffness_share,
        )?;
        positive("vehicle.gravity", self.gravity)?;
        for (field, value) in [
            ("vehicle.chassis_mass", self.chassis_mass),
            ("vehicle.chassis_inertia_roll", self.chassis_inertia_roll),
            ("vehicle.chassis_inertia_pitch", self.chassis_inertia_pitch),
            ("vehicle.chassis_cg_height", self.chassis_cg_height),
            ("vehicle.track", self.track),
            ("vehicle.wheelbase", self.wheelbase),
            ("vehicle.roll_stiffness", self.roll_stiffness),
            ("vehicle.pitch_stiffness", self.pitch_stiffness),
            ("vehicle.roll_damping", self.roll_damping),
            ("vehicle.pitch_damping", self.pitch_damping),
            ("vehicle.gravity", self.gravity),
            ("vehicle.front_load_share", self.front_load_share),
            (
                "vehicle.front_roll_stiffness_share",
                self.front_roll_stiffness_share,
            ),
        ] {
            in_magnitude(field, value)?;
        }
        Ok(())
    }
}

/// How the cargo is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Cargo {
    /// Sloshing liquid: a simple pendulum in each plane (2 degrees of freedom per plane).
    #[default]
    Sloshing,
    /// The liquid frozen at its static centre of gravity (1 degree of freedom per plane).
    Rigid,
}

impl Cargo {
    /// `"sloshing"` or `"rigid"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Cargo::Sloshing => "sloshing",
            Cargo::Rigid => "rigid",
        }
    }
}
