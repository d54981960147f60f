//! A complete, validated tanker: vehicle + tank + cargo kind, resolved into the two planes
//! and the load model.

use crate::error::ParamError;
use crate::loads::LoadModel;
use crate::modal::EquivalentPlane;
use crate::plane::{LinearPlane, NonlinearPlane, PlaneParams};
use crate::tank::{LiquidOverrides, SloshModel, SloshParameters, TankParams};
use crate::vehicle::{Cargo, VehicleParams};

/// The resolved plant. Immutable: build once per configuration, share across runs.
///
/// ```
/// use slosh_core::{Cargo, Preset, TankerModel};
/// let (vehicle, tank) = Preset::Default.params();
/// let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
/// assert!((model.roll.pivot_height() - 2.5962).abs() < 1e-4);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TankerModel {
    /// The vehicle as given.
    pub vehicle: VehicleParams,
    /// The tank as given.
    pub tank: TankParams,
    /// Cargo model.
    pub cargo: Cargo,
    /// Slosh pendulum and liquid properties.
    pub slosh: SloshParameters,
    /// Roll-plane parameters.
    pub roll: PlaneParams,
    /// Pitch-plane parameters.
    pub pitch: PlaneParams,
    /// Static loads and load-transfer geometry.
    pub loads: LoadModel,
}

impl TankerModel {
    /// Validates and resolves a configuration.
    ///
    /// With the modal slosh model each plane's pendulum is the first sloshing mode (mass
    /// `m_1`, hinge `L = H_t + z_1`) plus the fixed mass `m_0` at `h_0` ([`crate::modal`]).
    ///
    /// Besides the range of every field, each plane's stiffness must hold the plane's own
    /// weight (`k > m_c g h_c + m_1 g L + m_0 g h_0` for sloshing cargo, `k > (m_c h_c + m_l h_l) g`
    /// for rigid cargo); otherwise the inverted pendulum has no stable equilibrium.
    pub fn new(
        vehicle: &VehicleParams,
        tank: &TankParams,
        cargo: Cargo,
    ) -> Result<Self, ParamError> {
        vehicle.validate()?;
        let slosh = tank.slosh(vehicle.gravity)?;
        if slosh.cg_height <= 0.0 {
            return Err(ParamError::new(
                "tank.cg_depth",
                slosh.cg_depth,
                format!(
                    "a depth that leaves the liquid's centre of gravity above the ground \
                     (it would sit {:.4} m below it)",
                    -slosh.cg_height
                ),
            ));
        }
        let plane = |roll: bool, eq: &EquivalentPlane| {
            let heights = match slosh.model {
                // The paper's pivot, computed as it always was (results stay bit for bit).
                SloshModel::Paper => (slosh.cg_height + eq.pendulum_length, slosh.cg_height),
                SloshModel::Modal | SloshModel::Geometric => (
                    tank.center_height + eq.hinge_height,
                    tank.center_height + eq.fixed_mass_height,
                ),
            };
            vehicle_plane(
                vehicle,
                roll,
                (slosh.liquid_mass, slosh.cg_height),
                eq,
                heights,
                tank.slosh_damping_ratio,
            )
        };
        let (roll, pitch) = (plane(true, &slosh.roll), plane(false, &slosh.pitch));
        for (name, p) in [
            ("vehicle.roll_stiffness", &roll),
            ("vehicle.pitch_stiffness", &pitch),
        ] {
            let (net, needed) = match cargo {
                Cargo::Sloshing => (p.net_stiffness(), p.stiffness - p.net_stiffness()),
                Cargo::Rigid => (
                    p.rigid_net_stiffness(),
                    p.stiffness - p.rigid_net_stiffness(),
                ),
            };
            if !net.is_finite() || net <= 0.0 {
                return Err(ParamError::new(
                    name,
                    p.stiffness,
                    format!(
                        "more than {needed:.6e} N m/rad, the gravity moment of the chassis and \
                         the liquid in this plane ({} cargo): a softer suspension cannot hold \
                         the vehicle upright",
                        cargo.as_str()
                    ),
                ));
            }
        }
        // A liquid too light for its inertia to register leaves a singular mass matrix: the
        // planes below could not be built from it.
        if cargo == Cargo::Sloshing {
            check_mass_matrix(&roll, tank.fill)?;
            check_mass_matrix(&pitch, tank.fill)?;
        }
        let loads = LoadModel::new(vehicle, slosh.liquid_mass);
        Ok(Self {
            vehicle: *vehicle,
            tank: *tank,
            cargo,
            slosh,
            roll,
            pitch,
            loads,
        })
    }

    /// State-space forms of the roll and pitch planes.
    pub fn linear_planes(&self) -> (LinearPlane, LinearPlane) {
        (
            LinearPlane::new(&self.roll, self.cargo),
            LinearPlane::new(&self.pitch, self.cargo),
        )
    }

    /// Nonlinear forms of the roll and pitch planes.
    pub fn nonlinear_planes(&self) -> (NonlinearPlane, NonlinearPlane) {
        (
            NonlinearPlane::new(&self.roll, self.cargo),
            NonlinearPlane::new(&self.pitch, self.cargo),
        )
    }
}

/// Static rollover threshold of a configuration, in g, for both cargo kinds.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RolloverThreshold {
    /// With the liquid frozen at its centre of gravity.
    pub rigid: f64,
    /// With the liquid at its steady deflection (the slosh model's pendulum).
    pub sloshing: f64,
}

impl TankerModel {
    /// The steady lateral acceleration (in g) at which the first wheel lifts, from the
    /// linear roll plane's steady state `K q = F a`: the suspension moment is `k theta`,
    /// `theta = a F_theta / K_theta`, and the inner wheel of an axle carries
    /// `W_axle / 2 - psi_axle k theta / T`, linear in `a`. A steady pendulum transmits its
    /// weight and inertial force at its hinge, so sloshing cargo acts as if its pendulum
    /// mass sat at the hinge. Zero where the plane has no stable equilibrium.
    ///
    /// ```
    /// use slosh_core::{Cargo, Preset, TankerModel};
    /// let (vehicle, tank) = Preset::Default.params();
    /// let srt = TankerModel::new(&vehicle, &tank, Cargo::Sloshing)?.static_rollover_threshold();
    /// assert!(srt.sloshing < srt.rigid && srt.rigid < 1.0);
    /// # Ok::<(), slosh_core::ParamError>(())
    /// ```
    pub fn static_rollover_threshold(&self) -> RolloverThreshold {
        self.static_rollover_threshold_braking(0.0)
    }

    /// The wheel that lifts first at [`Self::static_rollover_threshold_braking`]'s thresholds,
    /// `(sloshing, rigid)`: the inner wheel (the left one: a steady turn toward `+y`
    /// unloads the left wheels) of the axle with the smaller `axle load / roll share`, `FL`
    /// or `RL`.
    pub fn static_rollover_wheels(&self, a_p: f64) -> (&'static str, &'static str) {
        let wheel = |forcing: f64, net: f64| {
            let m_pitch = if a_p == 0.0 {
                0.0
            } else {
                self.pitch.stiffness * forcing / net * a_p
            };
            let [front, rear] = self.loads.axle_loads(m_pitch);
            let psi = self.loads.front_roll_share;
            if front / psi <= rear / (1.0 - psi) {
                "FL"
            } else {
                "RL"
            }
        };
        (
            wheel(self.pitch.forcing()[1], self.pitch.net_stiffness()),
            wheel(self.pitch.rigid_forcing(), self.pitch.rigid_net_stiffness()),
        )
    }

    /// [`Self::static_rollover_threshold`] under a steady deceleration `a_p` (m/s^2) as well:
    /// the linear pitch plane's steady state `K q = F a_p` moves `M_p / b` of load from the
    /// rear axle to the front, and the first inner wheel to lift is that of the axle with
    /// the smaller `axle load / roll share`. With `a_p = 0` it is the threshold without
    /// braking, to the bit.
    pub fn static_rollover_threshold_braking(&self, a_p: f64) -> RolloverThreshold {
        let p = &self.roll;
        let pitch = &self.pitch;
        // The steady pitch moment: the rigid plane's or the sloshing plane's, like the roll's.
        let pitch_moment = |forcing: f64, net: f64| {
            if a_p == 0.0 {
                0.0
            } else {
                pitch.stiffness * forcing / net * a_p
            }
        };
        let threshold = |forcing: f64, net: f64, m_pitch: f64| {
            if net.is_nan() || net <= 0.0 {
                return 0.0;
            }
            // Suspension moment per unit acceleration.
            let moment = p.stiffness * forcing / net;
            let psi = self.loads.front_roll_share;
            let track = self.loads.track;
            let [front, rear] = if m_pitch == 0.0 {
                [self.loads.front_static, self.loads.rear_static]
            } else {
                self.loads.axle_loads(m_pitch)
            };
            let lift = |axle_load: f64, share: f64| {
                if axle_load <= 0.0 {
                    0.0
                } else if share > 0.0 {
                    0.5 * axle_load * track / (share * moment)
                } else {
                    f64::INFINITY
                }
            };
            lift(front, psi).min(lift(rear, 1.0 - psi)) / p.gravity
        };
        RolloverThreshold {
            rigid: threshold(
                p.rigid_forcing(),
                p.rigid_net_stiffness(),
                pitch_moment(pitch.rigid_forcing(), pitch.rigid_net_stiffness()),
            ),
            sloshing: threshold(
                p.forcing()[1],
                p.net_stiffness(),
                pitch_moment(pitch.forcing()[1], pitch.net_stiffness()),
            ),
        }
    }
}

/// Named starting points for a configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Preset {
    /// The defaults of [`VehicleParams`] and [`TankParams`]; liquid values from the geometry.
    #[default]
    Default,
    /// As `Default`, but with the paper's rounded Table 1 liquid values: 15000 kg, CG 0.5 m
    /// below the surface, pendulums 0.9 m (roll) and 4.06 m (pitch).
    PaperTable1,
}

impl Preset {
    /// Parses a preset name as written in a study file.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "default" => Some(Preset::Default),
            "paper-table1" => Some(Preset::PaperTable1),
            _ => None,
        }
    }

    /// The names [`Preset::from_name`] accepts.
    pub const NAMES: [&'static str; 2] = ["default", "paper-table1"];

    /// The vehicle and tank this preset starts from.
    pub fn params(self) -> (VehicleParams, TankParams) {
        let vehicle = VehicleParams::default();
        let mut tank = TankParams::default();
        if self == Preset::PaperTable1 {
            tank.overrides = LiquidOverrides {
                liquid_mass: Some(15000.0),
                cg_depth: Some(0.5),
                pendulum_length_roll: Some(0.9),
                pendulum_length_pitch: Some(4.06),
            };
        }
        (vehicle, tank)
    }
}

/// Refuses a sloshing plane whose mass matrix cannot be inverted (a liquid too light for its
/// inertia to register beside the chassis'), which [`crate::plane::LinearPlane`] needs.
fn check_mass_matrix(p: &PlaneParams, fill: f64) -> Result<(), ParamError> {
    let resolved = p
        .mass_matrix()
        .try_inverse()
        .is_some_and(|m| m.iter().all(|x| x.is_finite()));
    if resolved {
        Ok(())
    } else {
        Err(ParamError::new(
            "tank.fill",
            fill,
            format!(
                "a liquid whose sloshing mass the model can resolve (it is {:e} kg here): a \
                 fuller, denser or larger tank",
                p.sloshing_mass
            ),
        ))
    }
}

/// The roll (`roll`) or pitch plane of `vehicle` carrying a liquid of `(mass, cg_height)`
/// (its centre of gravity above the pivot) as the equivalent plane `eq`, its hinge and its
/// fixed mass at `(hinge_height, fixed_mass_height)` above the pivot.
pub(crate) fn vehicle_plane(
    vehicle: &VehicleParams,
    roll: bool,
    (liquid_mass, liquid_cg_height): (f64, f64),
    eq: &EquivalentPlane,
    (hinge_height, fixed_mass_height): (f64, f64),
    slosh_damping_ratio: f64,
) -> PlaneParams {
    let v = vehicle;
    let (chassis_inertia, stiffness, damping) = if roll {
        (v.chassis_inertia_roll, v.roll_stiffness, v.roll_damping)
    } else {
        (v.chassis_inertia_pitch, v.pitch_stiffness, v.pitch_damping)
    };
    PlaneParams {
        chassis_mass: v.chassis_mass,
        chassis_cg_height: v.chassis_cg_height,
        chassis_inertia,
        stiffness,
        damping,
        liquid_mass,
        pendulum_length: eq.pendulum_length,
        liquid_cg_height,
        sloshing_mass: eq.sloshing_mass,
        hinge_height,
        fixed_mass: eq.fixed_mass,
        fixed_mass_height,
        slosh_damping_ratio,
        gravity: v.gravity,
    }
}

#[cfg(test)]
mod mass_matrix_tests {
    use super::*;

    #[test]
    fn a_plane_whose_mass_matrix_is_singular_is_an_error_not_a_panic() {
        let (vehicle, tank) = crate::Preset::Default.params();
        let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
        check_mass_matrix(&model.roll, tank.fill).unwrap();
        let mut light = model.roll;
        light.sloshing_mass = 5e-324;
        let e = check_mass_matrix(&light, tank.fill).unwrap_err();
        assert_eq!(e.field, "tank.fill");
        assert!(e.expected.contains("sloshing mass"), "{}", e.expected);
    }
}
