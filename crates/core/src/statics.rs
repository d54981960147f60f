//! The geometric liquid at rest and in steady turns and braking: the exact static rollover
//! threshold (SRT) of a tanker whose compartments each hold their own fill (docs/model.md §15,
//! "Static rollover threshold, exact"; docs/model.md, "The geometric liquid").
//!
//! Body axes of the chassis at rest: origin on the ground under the tank centre, `x` forward,
//! `y` toward the outside of the turn (where `a_r` pushes), `z` up. The chassis (mass `m_c`,
//! CG at `(0, 0, h_c)`) rolls by `tr` and pitches by `tp` about the origin, pitch first, on
//! torsional springs `k_roll`, `k_pitch`; compartment `i` (from the front, centred at
//! `x_i = l_t/2 - (i - 1/2) l`) holds a liquid of mass `m_i` whose centre of gravity is
//! `(x_i, 0, H_t) + c_i(alpha_i, beta_i)`, the exact centroid of [`crate::geometry`] at the
//! free surface's angles relative to the tank. Under constant inputs `(a_p, a_r)` the
//! potential is
//!
//! ```text
//! U = sum over the chassis and the liquids of m (g Z'' - a_p X'' - a_r Y'')
//!     + k_roll tr^2 / 2 + k_pitch tp^2 / 2
//! ```
//!
//! (`X'', Y'', Z''` a point's coordinates after the chassis' pitch and roll). A steady state
//! is a stationary point of `U`. The centroid's tangent plane is parallel to the free surface
//! (the metacentric property), so `dU/dalpha_i = dU/dbeta_i = 0` holds exactly where each
//! surface is normal to the effective gravity `(a_p, a_r, -g)` seen in the tilted tank: the
//! liquid's part of the stationary point is explicit in `(tr, tp)`, and only the chassis'
//! two equations `dU/dtr = dU/dtp = 0` are solved, by Newton's method. With the liquid frozen
//! at its rest shape (rigid cargo) the centroids stay where the rest state puts them.
//!
//! The wheel loads are §5's: `M_r = k_roll tr`, `M_p = k_pitch tp` on the static axle loads
//! of the whole weight (the liquid's weight off the tank centre, as unequal fills put it,
//! reaches the axles through `M_p`, once). The SRT is the smallest steady `a_r` (in g) at
//! which a wheel's load reaches zero, for a given deceleration: a root of the smallest wheel
//! load, bracketed and then bisected to [`SRT_TOLERANCE`].
//!
//! ```
//! use slosh_core::statics::{GeometricTanker, Liquid};
//! use slosh_core::geometry::SectionShape;
//! use slosh_core::VehicleParams;
//! let tanker = GeometricTanker::new(
//!     &VehicleParams::default(),
//!     SectionShape::Circle { diameter: 2.4 },
//!     6.6,
//!     2.2,
//!     1000.0,
//!     &[0.5],
//! )?;
//! let sloshing = tanker.rollover_threshold(0.0, Liquid::Sloshing)?;
//! let rigid = tanker.rollover_threshold(0.0, Liquid::Frozen)?;
//! assert!(sloshing.g < rigid.g && rigid.g < 1.0);
//! # Ok::<(), slosh_core::ParamError>(())
//! ```

use crate::error::{ParamError, positive};
use crate::geometry::{CompartmentGeometry, GeometryError, LiquidState, SectionShape};
use crate::loads::{LoadModel, WheelForces};
use crate::modal::{ModalGeometry, solve as modal_solve};
use crate::tank::fill_key;
use crate::vehicle::VehicleParams;
use std::f64::consts::PI;

/// The SRT is bisected until its bracket is this narrow, in g.
pub const SRT_TOLERANCE: f64 = 1e-10;

/// The largest steady lateral acceleration searched for a wheel lift, in g.
pub const SRT_SEARCH_LIMIT: f64 = 2.0;

/// How the liquid responds to the steady inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Liquid {
    /// Each free surface normal to the effective gravity in its tilted compartment.
    Sloshing,
    /// Frozen at its rest shape (rigid cargo).
    Frozen,
}

/// One compartment's liquid: its geometry, its mass and where it sits.
#[derive(Debug, Clone, PartialEq)]
pub struct CompartmentLiquid {
    /// Its exact geometry.
    pub geometry: CompartmentGeometry,
    /// Position of its centre along the tank axis from the tank's centre, m (front positive).
    pub x: f64,
    /// Liquid mass, kg.
    pub mass: f64,
}

/// A tanker whose liquid keeps the exact geometry of its compartments.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometricTanker {
    vehicle: VehicleParams,
    /// Height of the tank axis above the ground `H_t`, m.
    axis_height: f64,
    compartments: Vec<CompartmentLiquid>,
    loads: LoadModel,
    /// Each liquid at rest (its surface angles relative to the tank and its state), which
    /// frozen cargo keeps.
    rest: Vec<([f64; 2], LiquidState)>,
}

/// A steady state: the chassis' tilt, each liquid's free surface and centroid, the loads.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    /// Chassis roll `tr` (positive leaning toward `+y`), rad.
    pub roll: f64,
    /// Chassis pitch `tp` (positive nose down), rad.
    pub pitch: f64,
    /// Each compartment's liquid: its surface angles `(alpha, beta)` relative to the tank
    /// (for frozen cargo, those of its rest shape), its offset, centroid (relative to the
    /// compartment's centre) and the walls its surface meets.
    pub liquids: Vec<([f64; 2], LiquidState)>,
    /// Roll moment `M_r = k_roll tr`, N m.
    pub roll_moment: f64,
    /// Pitch moment `M_p = k_pitch tp`, N m.
    pub pitch_moment: f64,
    /// Wheel loads FL, FR, RL, RR, N (the left wheels are the inner ones under `a_r > 0`).
    pub wheel_forces: WheelForces,
}

/// The wheels, as [`WheelForces`] orders them.
pub const WHEELS: [&str; 4] = ["FL", "FR", "RL", "RR"];

/// An exact static rollover threshold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Threshold {
    /// The steady lateral acceleration at which the first wheel lifts, in g (0 when a wheel
    /// carries no load even without it; infinite when none lifts up to
    /// [`SRT_SEARCH_LIMIT`]).
    pub g: f64,
    /// The wheel that lifts first ([`WHEELS`]; the left wheels are the inner ones).
    pub wheel: &'static str,
}

/// A compartment's small-amplitude dynamics (§15's inertia factors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertiaFactors {
    /// First lateral sloshing frequency of the section at the compartment's fill, Hz.
    pub lateral_frequency: f64,
    /// First longitudinal sloshing frequency of the compartment, Hz.
    pub longitudinal_frequency: f64,
    /// `kappa_y = g c_z,aa / (w_y^2 |c_a|^2)` at rest.
    pub kappa_y: f64,
    /// `kappa_x = g c_z,bb / (w_x^2 |c_b|^2)` at rest.
    pub kappa_x: f64,
}

impl InertiaFactors {
    /// The inertia factors of a compartment of `geometry` under `gravity` (`None` when it is
    /// empty): the first lateral and longitudinal sloshing frequencies at its fill (the
    /// modal model's section modes, §12, for a circle or an ellipse; the closed form
    /// `w^2 = g k tanh(k h)` for a rectangle), and `kappa = g c_z'' / (w^2 |c'|^2)` at rest.
    /// A `kappa` below 1 (the liquid would move less than its centre of gravity) is an
    /// error naming `fill_key`, the compartment's fill as the study names it.
    ///
    /// ```
    /// use slosh_core::geometry::{CompartmentGeometry, SectionShape};
    /// use slosh_core::statics::InertiaFactors;
    /// let box_ = CompartmentGeometry::new(SectionShape::Rectangle { width: 2.4, height: 2.4 }, 2.2, 0.5)?;
    /// let f = InertiaFactors::of(&box_, 9.81, "tank.fill")?.expect("a liquid");
    /// // The box's first longitudinal mode: w^2 = g k tanh(k h), k = pi / 2.2, h = 1.2.
    /// let k = std::f64::consts::PI / 2.2;
    /// let w = (9.81 * k * (k * 1.2).tanh()).sqrt();
    /// assert!((f.longitudinal_frequency - w / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn of(
        geometry: &CompartmentGeometry,
        gravity: f64,
        fill_key: &str,
    ) -> Result<Option<Self>, ParamError> {
        let g = gravity;
        let fill = geometry.fill();
        if fill == 0.0 {
            return Ok(None);
        }
        let (width, height) = geometry.section().size();
        let (w2_y, w2_x) = match geometry.section() {
            SectionShape::Rectangle { .. } => {
                let depth = fill * height;
                let mode = |span: f64| {
                    let k = PI / span;
                    g * k * (k * depth).tanh()
                };
                (mode(width), mode(geometry.length()))
            }
            _ => {
                let modal = ModalGeometry::new(width, height, false, geometry.length())?;
                let modes = modal_solve(&modal, fill).map_err(|e| {
                    ParamError::new(
                        fill_key,
                        fill,
                        format!("a fill at which the section has sloshing modes ({e})"),
                    )
                })?;
                (g * modes.roll.lambda, g * modes.pitch.lambda)
            }
        };
        let jet = geometry.liquid_jet(0.0, 0.0)?;
        let d = &jet.centroid_derivatives;
        let norm2 = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>();
        let kappa_y = g * d.alpha_alpha[2] / (w2_y * norm2(d.alpha));
        let kappa_x = g * d.beta_beta[2] / (w2_x * norm2(d.beta));
        for (name, kappa) in [("kappa_y", kappa_y), ("kappa_x", kappa_x)] {
            if kappa.is_nan() || kappa < 1.0 {
                return Err(ParamError::new(
                    fill_key,
                    fill,
                    format!(
                        "a fill at which the compartment has {name} >= 1 (it is {kappa}: its \
                         liquid would move less than its centre of gravity)"
                    ),
                ));
            }
        }
        Ok(Some(Self {
            lateral_frequency: w2_y.sqrt() / (2.0 * PI),
            longitudinal_frequency: w2_x.sqrt() / (2.0 * PI),
            kappa_y,
            kappa_x,
        }))
    }
}

/// A point's coordinates after the chassis' pitch `tp`, then roll `tr` (§15 "Kinematics"),
/// with the intermediate `Z'`: `(X'', Y'', Z'', Z')`.
fn tilted([x, y, z]: [f64; 3], (sr, cr): (f64, f64), (sp, cp): (f64, f64)) -> [f64; 4] {
    let x1 = x * cp + z * sp;
    let z1 = -x * sp + z * cp;
    [x1, y * cr + z1 * sr, -y * sr + z1 * cr, z1]
}

impl GeometricTanker {
    /// A tanker of `vehicle` with a tank of `section`, `length` m long, its axis
    /// `axis_height` m above the ground, in `fills.len()` equal compartments holding the
    /// liquid of `density` at `fills` (from the front; each in `[0, 1)`). The errors name the
    /// parameter (`tank.fills[i]` for a compartment's fill).
    pub fn new(
        vehicle: &VehicleParams,
        section: SectionShape,
        length: f64,
        axis_height: f64,
        density: f64,
        fills: &[f64],
    ) -> Result<Self, ParamError> {
        vehicle.validate()?;
        positive("tank.length", length)?;
        positive("tank.density", density)?;
        positive("tank.center_height", axis_height)?;
        if fills.is_empty() {
            return Err(ParamError::new(
                "tank.compartments",
                0.0,
                "at least 1 compartment",
            ));
        }
        let n = fills.len();
        let l = length / n as f64;
        let mut compartments = Vec::with_capacity(n);
        for (i, &fill) in fills.iter().enumerate() {
            let geometry = CompartmentGeometry::new(section, l, fill).map_err(|e| match e {
                GeometryError::Parameter {
                    field: "tank.fill",
                    value,
                    expected,
                } if n > 1 => ParamError::new(fill_key(i), value, expected),
                other => other.into(),
            })?;
            compartments.push(CompartmentLiquid {
                mass: density * geometry.volume(),
                x: length / 2.0 - (i as f64 + 0.5) * l,
                geometry,
            });
        }
        let half_height = section.size().1 / 2.0;
        if axis_height < half_height {
            return Err(ParamError::new(
                "tank.center_height",
                axis_height,
                format!(
                    "at least half the tank's section height ({half_height} m): the tank cannot \
                     reach below the ground"
                ),
            ));
        }
        let liquid_mass = compartments.iter().map(|c| c.mass).sum();
        let mut tanker = Self {
            vehicle: *vehicle,
            axis_height,
            loads: LoadModel::new(vehicle, liquid_mass),
            rest: Vec::new(),
            compartments,
        };
        tanker.rest = tanker.steady_state(0.0, 0.0, Liquid::Sloshing)?.liquids;
        Ok(tanker)
    }

    /// The compartments, from the front.
    pub fn compartments(&self) -> &[CompartmentLiquid] {
        &self.compartments
    }

    /// The static axle loads and load geometry.
    pub fn loads(&self) -> &LoadModel {
        &self.loads
    }

    /// Total liquid mass, kg.
    pub fn liquid_mass(&self) -> f64 {
        self.compartments.iter().map(|c| c.mass).sum()
    }

    /// The free-surface angles relative to the tank that are normal to the effective gravity
    /// `(a_p, a_r, -g)` when the chassis is tilted by `(tr, tp)`.
    fn surface_angles(&self, a_r: f64, a_p: f64, tr: f64, tp: f64) -> [f64; 2] {
        let g = self.vehicle.gravity;
        let (sr, cr) = tr.sin_cos();
        let (sp, cp) = tp.sin_cos();
        // The effective gravity in body axes: the transposed pitch of the transposed roll.
        let (gx1, gy, gz1) = (a_p, cr * a_r + sr * g, sr * a_r - cr * g);
        let (gx, gz) = (cp * gx1 - sp * gz1, sp * gx1 + cp * gz1);
        [(gy / -gz).atan(), (gx / -gz).atan()]
    }

    /// The liquid of every compartment at chassis tilt `(tr, tp)`: surface angles and state.
    fn liquids(
        &self,
        a_r: f64,
        a_p: f64,
        tr: f64,
        tp: f64,
        liquid: Liquid,
    ) -> Result<Vec<([f64; 2], LiquidState)>, ParamError> {
        if liquid == Liquid::Frozen {
            return Ok(self.rest.clone());
        }
        let [alpha, beta] = self.surface_angles(a_r, a_p, tr, tp);
        self.compartments
            .iter()
            .map(|c| Ok(([alpha, beta], c.geometry.liquid(alpha, beta)?)))
            .collect()
    }

    /// Body positions and masses of the chassis and the liquids with the given centroids.
    fn masses_at(&self, centroids: &[[f64; 3]]) -> Vec<(f64, [f64; 3])> {
        let v = &self.vehicle;
        let mut out = vec![(v.chassis_mass, [0.0, 0.0, v.chassis_cg_height])];
        for (c, centroid) in self.compartments.iter().zip(centroids) {
            if c.mass > 0.0 {
                out.push((
                    c.mass,
                    [
                        c.x + centroid[0],
                        centroid[1],
                        self.axis_height + centroid[2],
                    ],
                ));
            }
        }
        out
    }

    /// `(dU/dtr, dU/dtp)` of point masses at chassis tilt `(tr, tp)`.
    fn gradient(
        &self,
        a_r: f64,
        a_p: f64,
        tr: f64,
        tp: f64,
        masses: &[(f64, [f64; 3])],
    ) -> [f64; 2] {
        let v = &self.vehicle;
        let g = v.gravity;
        let (sr, cr) = tr.sin_cos();
        let (sp, cp) = tp.sin_cos();
        let mut roll = v.roll_stiffness * tr;
        let mut pitch = v.pitch_stiffness * tp;
        for &(m, r) in masses {
            let [x2, y2, z2, z1] = tilted(r, (sr, cr), (sp, cp));
            roll -= m * (g * y2 + a_r * z2);
            pitch += m * (-g * cr * x2 - a_p * z1 + a_r * sr * x2);
        }
        [roll, pitch]
    }

    /// Solves the chassis' balance `dU/dtr = dU/dtp = 0` under `(a_r, a_p)`, the masses at
    /// each tilt given by `masses_at_tilt`: Newton's method with a central-difference
    /// Jacobian, from no tilt. Returns the tilt and the masses there.
    #[allow(clippy::type_complexity)]
    fn balance(
        &self,
        a_r: f64,
        a_p: f64,
        masses_at_tilt: impl Fn(f64, f64) -> Result<Vec<(f64, [f64; 3])>, ParamError>,
    ) -> Result<(f64, f64, Vec<(f64, [f64; 3])>), ParamError> {
        let residual = |tr: f64, tp: f64| -> Result<[f64; 2], ParamError> {
            Ok(self.gradient(a_r, a_p, tr, tp, &masses_at_tilt(tr, tp)?))
        };
        let (mut tr, mut tp) = (0.0_f64, 0.0_f64);
        let h = 1e-7;
        for _ in 0..60 {
            let r = residual(tr, tp)?;
            let (rp, rm) = (residual(tr + h, tp)?, residual(tr - h, tp)?);
            let (pp, pm) = (residual(tr, tp + h)?, residual(tr, tp - h)?);
            let j = [
                [(rp[0] - rm[0]) / (2.0 * h), (pp[0] - pm[0]) / (2.0 * h)],
                [(rp[1] - rm[1]) / (2.0 * h), (pp[1] - pm[1]) / (2.0 * h)],
            ];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det.is_nan() || det <= 0.0 {
                // The springs no longer hold the tilt: no stable steady state.
                break;
            }
            let dtr = (j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let dtp = (j[0][0] * r[1] - j[1][0] * r[0]) / det;
            tr -= dtr;
            tp -= dtp;
            if !(tr.is_finite() && tp.is_finite()) || tr.abs() > 1.0 || tp.abs() > 1.0 {
                break;
            }
            if dtr.abs().max(dtp.abs()) < 1e-14 {
                let masses = masses_at_tilt(tr, tp)?;
                return Ok((tr, tp, masses));
            }
        }
        Err(ParamError::new(
            "maneuver.lateral_acceleration",
            a_r,
            format!(
                "a steady state: under a_r = {a_r} m/s^2 and a_p = {a_p} m/s^2 the suspension \
                 cannot hold the chassis at any tilt"
            ),
        ))
    }

    /// The steady state under a constant lateral acceleration `a_r` and deceleration `a_p`
    /// (m/s^2), with the liquid sloshing or frozen.
    pub fn steady_state(
        &self,
        a_r: f64,
        a_p: f64,
        liquid: Liquid,
    ) -> Result<SteadyState, ParamError> {
        let centroids_at = |tr: f64, tp: f64| -> Result<Vec<(f64, [f64; 3])>, ParamError> {
            let liquids = self.liquids(a_r, a_p, tr, tp, liquid)?;
            let centroids: Vec<[f64; 3]> = liquids.iter().map(|(_, s)| s.centroid).collect();
            Ok(self.masses_at(&centroids))
        };
        let (tr, tp, _) = self.balance(a_r, a_p, centroids_at)?;
        let liquids = self.liquids(a_r, a_p, tr, tp, liquid)?;
        let v = &self.vehicle;
        let (roll_moment, pitch_moment) = (v.roll_stiffness * tr, v.pitch_stiffness * tp);
        Ok(SteadyState {
            roll: tr,
            pitch: tp,
            liquids,
            roll_moment,
            pitch_moment,
            wheel_forces: self.loads.wheel_forces(roll_moment, pitch_moment),
        })
    }

    /// The lightest wheel's load (N) and index in the steady state under `a_r`, `a_p`; an
    /// input with no steady state (the suspension gives way) counts as a lift.
    fn lightest_wheel(&self, a_r: f64, a_p: f64, liquid: Liquid) -> (f64, usize) {
        match self.steady_state(a_r, a_p, liquid) {
            Ok(s) => {
                let f = s.wheel_forces;
                let i = (0..4).fold(0, |best, i| if f[i] < f[best] { i } else { best });
                (f[i], i)
            }
            Err(_) => (f64::NEG_INFINITY, 0),
        }
    }

    /// The exact static rollover threshold under a steady deceleration `a_p` (m/s^2).
    pub fn rollover_threshold(&self, a_p: f64, liquid: Liquid) -> Result<Threshold, ParamError> {
        let g = self.vehicle.gravity;
        let lightest = |a: f64| self.lightest_wheel(a * g, a_p, liquid);
        let (at_zero, wheel) = lightest(0.0);
        if at_zero <= 0.0 {
            // Braking alone (or the rest state) unloads a wheel.
            return Ok(Threshold {
                g: 0.0,
                wheel: WHEELS[wheel],
            });
        }
        let (mut lo, mut hi) = (0.0, 0.05);
        loop {
            if lightest(hi).0 <= 0.0 {
                break;
            }
            lo = hi;
            hi *= 2.0;
            if hi > SRT_SEARCH_LIMIT {
                return Ok(Threshold {
                    g: f64::INFINITY,
                    wheel: "none",
                });
            }
        }
        while hi - lo > SRT_TOLERANCE {
            let mid = 0.5 * (lo + hi);
            if lightest(mid).0 <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let (_, wheel) = lightest(hi);
        Ok(Threshold {
            g: hi,
            wheel: WHEELS[wheel],
        })
    }

    /// Each compartment's inertia factors (`None` for an empty one): see
    /// [`InertiaFactors::of`]. The errors name the compartment's fill (`tank.fill_<i>`).
    pub fn inertia_factors(&self) -> Result<Vec<Option<InertiaFactors>>, ParamError> {
        let g = self.vehicle.gravity;
        self.compartments
            .iter()
            .enumerate()
            .map(|(i, c)| InertiaFactors::of(&c.geometry, g, &fill_key(i)))
            .collect()
    }
}

/// The geometric liquid of a tank (here rather than beside the tank, which knows nothing of
/// the statics built on it).
impl crate::tank::TankParams {
    /// The geometric liquid of this tank on `vehicle`: its compartments' exact geometry and
    /// steady states ([`crate::statics`]).
    pub fn geometric_tanker(
        &self,
        vehicle: &crate::vehicle::VehicleParams,
    ) -> Result<GeometricTanker, ParamError> {
        self.validate()?;
        GeometricTanker::new(
            vehicle,
            self.section,
            self.length,
            self.center_height,
            self.density,
            &self.compartment_fills(),
        )
    }
}
