//! A whole tank's liquid in a prescribed motion: one liquid per compartment (§15's flat
//! surface, the surge model or the shallow water), their loads summed about the tank's
//! centre, and the equivalent planes of the linear slosh models, whose bounded pendulums the
//! vehicle's planes step ([`crate::coupled::held`]).

use super::flat::FlatSurface;
use super::motion::Motion;
use super::shallow::Shallow;
use super::surge::Surge;
use super::{Loads, ResponseRow, TankLiquid, respond};
use crate::SloshModel;
use crate::error::ParamError;
use crate::geometry::SectionShape;
use crate::modal::{EquivalentPlane, rectangular_plane};
use crate::tank::TankParams;

/// The walls' coefficient of restitution of the bounded models (docs/model.md §15's default).
pub const DEFAULT_RESTITUTION: f64 = 0.5;

/// The flat-surface liquid of a tank: each non-empty compartment's, at its centre `x` (m,
/// front positive, from the tank's centre).
#[derive(Debug, Clone, PartialEq)]
pub struct TankLiquids {
    /// `(x, liquid)` per compartment that holds liquid, from the front.
    pub compartments: Vec<(f64, FlatSurface)>,
    /// Gravity, m/s^2.
    pub gravity: f64,
}

impl TankLiquids {
    /// The liquid of `tank` as §15's flat surface per compartment that holds liquid (the
    /// geometric model; the tank's own slosh model is not read), the damping ratio the
    /// tank's, the walls' restitution `restitution`.
    pub fn new(tank: &TankParams, gravity: f64, restitution: f64) -> Result<Self, ParamError> {
        let mut geometric = *tank;
        geometric.slosh_model = SloshModel::Geometric;
        geometric.validate()?;
        let n = tank.compartments as usize;
        let l = tank.length / n as f64;
        let mut compartments = Vec::with_capacity(n);
        for (i, fill) in tank.compartment_fills().into_iter().enumerate() {
            if fill == 0.0 {
                continue;
            }
            let liquid = FlatSurface::new(
                tank.section,
                l,
                fill,
                tank.density,
                gravity,
                tank.slosh_damping_ratio,
                restitution,
            )
            .map_err(|mut e| {
                if n > 1 && e.field == "tank.fill" {
                    e.field = format!("tank.fills[{i}]");
                }
                e
            })?;
            compartments.push((0.5 * tank.length - (i as f64 + 0.5) * l, liquid));
        }
        Ok(Self {
            compartments,
            gravity,
        })
    }

    /// The liquid's mass, kg.
    pub fn mass(&self) -> f64 {
        self.compartments.iter().map(|(_, l)| l.mass()).sum()
    }

    /// The response of the tank's liquid to `motion` ([`respond`] per compartment), its
    /// loads summed about the tank's centre and its centroid the mass-weighted one.
    pub fn respond(&self, motion: &Motion, dt: f64, max_step: f64) -> Vec<ResponseRow> {
        combine(
            self.compartments
                .iter()
                .map(|(x, liquid)| {
                    (
                        *x,
                        liquid.mass(),
                        respond(liquid, motion, self.gravity, dt, max_step),
                    )
                })
                .collect(),
        )
    }
}

/// The equivalent planes `(mass, roll, pitch)` of `tank`'s liquid under the linear slosh
/// model `model` (`Paper` or `Modal`; the tank's own model is not read). A box's modal planes
/// are its first modes in closed form (the modal solver, docs/model.md §12, is for round
/// sections), for equal fills only.
pub fn equivalent_planes(
    tank: &TankParams,
    model: SloshModel,
    gravity: f64,
) -> Result<(f64, EquivalentPlane, EquivalentPlane), ParamError> {
    if let (SloshModel::Modal, SectionShape::Rectangle { width, height }) = (model, tank.section) {
        if tank.compartment_fills().iter().any(|&f| f != tank.fill) {
            return Err(ParamError::new(
                "tank.fills",
                tank.fill,
                "equal fills for the modal model (unequal fills need the geometric model)",
            ));
        }
        let l = tank.length / tank.compartments as f64;
        let mass = tank.density * width * height * tank.fill * tank.length;
        let roll = rectangular_plane(mass, width, height, tank.fill);
        let pitch = rectangular_plane(mass, l, height, tank.fill);
        return Ok((mass, roll, pitch));
    }
    let mut linear = *tank;
    linear.slosh_model = model;
    let slosh = linear.slosh(gravity)?;
    Ok((slosh.liquid_mass, slosh.roll, slosh.pitch))
}

/// The responses of compartments `(x, mass, rows)` (sampled alike) as the tank's: loads summed
/// about the tank's centre, the centroid mass-weighted.
pub fn combine(parts: Vec<(f64, f64, Vec<ResponseRow>)>) -> Vec<ResponseRow> {
    let mass: f64 = parts.iter().map(|p| p.1).sum();
    let mut total: Vec<ResponseRow> = Vec::new();
    for (x, m, rows) in parts {
        let w = m / mass;
        if total.is_empty() {
            total = rows
                .iter()
                .map(|r| ResponseRow {
                    t: r.t,
                    loads: Loads {
                        force: [0.0; 3],
                        moment: [0.0; 2],
                        centroid: [0.0; 3],
                    },
                    force: [0.0; 3],
                })
                .collect();
        }
        for (sum, r) in total.iter_mut().zip(&rows) {
            let f = r.loads.force;
            for (total, part) in sum.loads.force.iter_mut().zip(f) {
                *total += part;
            }
            // Moved from the compartment's centre `(x, 0, 0)` to the tank's: `my += -x fz`
            // (`mx` has no lever along `x`).
            sum.loads.moment[0] += r.loads.moment[0];
            sum.loads.moment[1] += r.loads.moment[1] - x * f[2];
            let c = r.loads.centroid;
            sum.loads.centroid[0] += w * (c[0] + x);
            sum.loads.centroid[1] += w * c[1];
            sum.loads.centroid[2] += w * c[2];
            sum.force = sum.loads.force;
        }
    }
    total
}

/// The surge model's response of a box tank's compartments to `motion` ([`Surge`], the
/// pitch plane only), on `cells` cells per compartment.
pub fn surge_response(
    tank: &TankParams,
    gravity: f64,
    motion: &Motion,
    dt: f64,
    cells: usize,
) -> Result<Vec<ResponseRow>, ParamError> {
    tank.validate()?;
    let SectionShape::Rectangle { width, height } = tank.section else {
        return Err(ParamError::new(
            "tank.section",
            f64::NAN,
            "a rectangular section for the surge model (its liquid runs along a flat bottom)",
        ));
    };
    let n = tank.compartments as usize;
    let l = tank.length / n as f64;
    let mut parts = Vec::new();
    for (i, fill) in tank.compartment_fills().into_iter().enumerate() {
        if fill == 0.0 {
            continue;
        }
        let surge = Surge::new(l, width, height, fill, tank.density, gravity, cells)?;
        let x = 0.5 * tank.length - (i as f64 + 0.5) * l;
        parts.push((x, surge.mass(), surge.respond(motion, dt)?));
    }
    Ok(combine(parts))
}

/// The shallow-water pitch liquid's response of a tank's compartments to `motion`
/// ([`Shallow`]: any section, the pitch plane only), on `cells` cells per compartment, in
/// steps of at most `step` ([`Shallow::respond_with_step`]).
pub fn shallow_response(
    tank: &TankParams,
    gravity: f64,
    motion: &Motion,
    dt: f64,
    cells: usize,
    step: f64,
) -> Result<Vec<ResponseRow>, ParamError> {
    let mut geometric = *tank;
    geometric.slosh_model = SloshModel::Geometric;
    geometric.validate()?;
    let n = tank.compartments as usize;
    let l = tank.length / n as f64;
    let mut parts = Vec::new();
    for (i, fill) in tank.compartment_fills().into_iter().enumerate() {
        if fill == 0.0 {
            continue;
        }
        let liquid = Shallow::new(tank.section, l, fill, tank.density, gravity, cells).map_err(
            |mut e| {
                if n > 1 && e.field == "tank.fill" {
                    e.field = format!("tank.fills[{i}]");
                }
                e
            },
        )?;
        let x = 0.5 * tank.length - (i as f64 + 0.5) * l;
        parts.push((
            x,
            liquid.mass(),
            liquid.respond_with_step(motion, gravity, dt, step)?,
        ));
    }
    Ok(combine(parts))
}
