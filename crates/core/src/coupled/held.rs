//! The vehicle's planes with the chassis held level on a prescribed motion: the
//! tank-response problem (`slosh liquid --motion`, docs/validation.md) answered by the same
//! planes that every vehicle run steps.
//!
//! A held plane ([`HeldPlane`]) is a [`super::PlaneDynamics`] built with its chassis held
//! (`BoundedPlane::held_of`, `ShallowPlane::held_of`): its liquid alone answers the plane's
//! acceleration, and it says what that liquid's loads on the tank are ([`PlaneLoads`]).
//! [`respond_held`] feeds it a motion as a run feeds a plane its excitation: samples every
//! `dt`, the motion's rows as breakpoints, walked by the run's breakpoint cursor into the
//! plane's own `advance`. The input walk, the RK4 sub-steps and the contacts are the
//! vehicle's. [`planes_response`] puts the chosen liquid of each plane together: the bounded
//! modal pendulum in roll, shallow water in pitch at the vehicle's resolution.
//!
//! ```
//! use slosh_core::coupled::held::planes_response;
//! use slosh_core::liquid::motion::{Motion, MotionRow};
//! use slosh_core::{Preset, SectionShape};
//! let (vehicle, mut tank) = Preset::Default.params();
//! tank.section = SectionShape::Circle { diameter: 2.4 };
//! tank.fill = 0.5;
//! // Braking at 3.5 m/s^2 from t = 0 for 2 s.
//! let motion = Motion::new(vec![
//!     MotionRow { t: 0.0, a_p: 0.0, a_r: 0.0 },
//!     MotionRow { t: 0.0, a_p: 3.5, a_r: 0.0 },
//!     MotionRow { t: 2.0, a_p: 3.5, a_r: 0.0 },
//! ])?;
//! let rows = planes_response(&tank, &vehicle, 0.5, &motion, 0.005, 0.001, 0.01, 24)?;
//! assert_eq!(rows.len(), 401);
//! // The liquid surges forward: its force on the tank points forward, its centroid moves so.
//! let mass = -rows[0].force[2] / vehicle.gravity;
//! assert!(rows.iter().any(|r| r.force[0] > 3.5 * mass));
//! assert!(rows[200].loads.centroid[0] > 0.0);
//! # Ok::<(), slosh_core::ParamError>(())
//! ```

use super::bounded::{BoundedPlane, Held};
use super::shallow_plane::ShallowPlane;
pub use super::{HeldPlane, PlaneLoads};
use crate::error::ParamError;
use crate::input::Breakpoint;
use crate::liquid::motion::Motion;
use crate::liquid::tank::equivalent_planes;
use crate::liquid::{Loads, ResponseRow};
use crate::modal::EquivalentPlane;
use crate::model::vehicle_plane;
use crate::plane::PlaneParams;
use crate::run::BreakpointCursor;
use crate::tank::{SloshModel, TankParams};
use crate::vehicle::VehicleParams;

/// The loads of `plane`'s liquid, its chassis held, under the roll (`roll`) or the pitch
/// component of `motion`, every `dt` from `t = 0` to the motion's end: the first at rest
/// under the motion's first inputs, each later one the loads at its sample (a lagging
/// liquid is stepped [`HeldPlane::loads_lag`] samples past the end, the inputs held).
pub fn respond_held<P: HeldPlane>(
    plane: &P,
    motion: &Motion,
    roll: bool,
    dt: f64,
) -> Vec<PlaneLoads> {
    let input = |t: f64, after: bool| {
        let (a_p, a_r) = motion.at(t, after);
        if roll { a_r } else { a_p }
    };
    let n = (motion.duration() / dt).round() as usize;
    let lag = plane.loads_lag();
    let steps = n + lag;
    let samples: Vec<f64> = (0..=steps).map(|k| input(k as f64 * dt, false)).collect();
    // Every row after the first is a kink or a jump of the input.
    let breakpoints: Vec<Breakpoint> = motion
        .breakpoints()
        .into_iter()
        .map(|t| Breakpoint {
            t,
            before: input(t, false),
            after: input(t, true),
        })
        .collect();
    let mut cursor = BreakpointCursor::new(&breakpoints, dt);
    let mut state = plane.rest(samples[0]);
    let mut recorded = Vec::with_capacity(steps + 1);
    recorded.push(plane.liquid_loads(&state, input(0.0, true)));
    for i in 0..steps {
        plane.advance(&mut state, &cursor.step(i, &samples));
        recorded.push(plane.liquid_loads(&state, input((i + 1) as f64 * dt, true)));
    }
    (0..=n)
        .map(|j| {
            if j == 0 {
                recorded[0]
            } else {
                recorded[j + lag]
            }
        })
        .collect()
}

/// The chosen liquid of each plane (docs/validation.md, "The chosen liquid of each plane"),
/// as the vehicle steps them, with the chassis of `vehicle` held level: the bounded modal
/// pendulum in roll (restitution `restitution`, RK4 sub-steps of at most `max_step`) under
/// the motion's `a_r`, shallow water in pitch (`cells` cells per compartment, steps of
/// `shallow_step` s) under its `a_p`, sampled every `dt`. `fy`, `mx` and `cy` are the roll
/// liquid's, `fx`, `my` and `cx` the pitch liquid's, and each plane adds its departure from
/// rest to `fz` and `cz`.
#[allow(clippy::too_many_arguments)]
pub fn planes_response(
    tank: &TankParams,
    vehicle: &VehicleParams,
    restitution: f64,
    motion: &Motion,
    dt: f64,
    max_step: f64,
    shallow_step: f64,
    cells: usize,
) -> Result<Vec<ResponseRow>, ParamError> {
    let (mass, roll_plane, pitch_plane) =
        equivalent_planes(tank, SloshModel::Modal, vehicle.gravity)?;
    let roll_params = held_params(vehicle, tank, true, mass, &roll_plane);
    let pitch_params = held_params(vehicle, tank, false, mass, &pitch_plane);
    let roll_plane = BoundedPlane::held_of(roll_params, tank, true, restitution, dt, max_step)?;
    // The shallow water steps every few samples (the vehicle's way): a step shorter than `dt`
    // takes samples of its own, `inner` to each of `dt`, of which every `inner`-th is kept.
    let inner = (dt / shallow_step - 1e-9).ceil().max(1.0) as usize;
    let fine = dt / inner as f64;
    let pitch_plane = ShallowPlane::held_of(tank, pitch_params, fine, shallow_step, cells)?;
    let fine_rows = respond_held(&pitch_plane, motion, false, fine);
    let roll = respond_held(&roll_plane, motion, true, dt);
    let pitch: Vec<PlaneLoads> = (0..roll.len())
        .map(|k| fine_rows[(k * inner).min(fine_rows.len() - 1)])
        .collect();
    Ok(combine_planes(&roll, &pitch, dt))
}

/// The loads of a roll and a pitch liquid sampled alike every `dt` as the tank's: `fy`,
/// `mx` and `cy` the roll liquid's, `fx`, `my` and `cx` the pitch liquid's, and each
/// plane's departure from rest added to `fz` and `cz`.
fn combine_planes(roll: &[PlaneLoads], pitch: &[PlaneLoads], dt: f64) -> Vec<ResponseRow> {
    let (weight, cz_rest) = (-pitch[0].vertical, pitch[0].centroid[1]);
    roll.iter()
        .zip(pitch)
        .enumerate()
        .map(|(j, (r, p))| {
            // Each plane's departure from rest, the pitch liquid's first (0 exactly at rest).
            let force = [
                p.horizontal,
                r.horizontal,
                r.vertical + (p.vertical + weight),
            ];
            ResponseRow {
                t: j as f64 * dt,
                force,
                loads: Loads {
                    force,
                    moment: [r.moment, p.moment],
                    centroid: [
                        p.centroid[0],
                        r.centroid[0],
                        r.centroid[1] + (p.centroid[1] - cz_rest),
                    ],
                },
            }
        })
        .collect()
}

/// The bounded pendulums of the linear slosh model `model` (`Paper` or `Modal`: docs/model.md
/// §16's "modal pendulum bounded by the tank") in both planes, as the vehicle steps them
/// with the chassis of `vehicle` held level: the roll pendulum under the motion's `a_r`, the
/// pitch pendulum under its `a_p` (the planes share no mass), restitution `restitution`,
/// RK4 sub-steps of at most `max_step`, sampled every `dt`. `fy`, `mx` and `cy` are the roll
/// pendulum's, `fx`, `my` and `cx` the pitch pendulum's, and each adds its departure from
/// rest to `fz` and `cz`.
pub fn pendulums_response(
    tank: &TankParams,
    vehicle: &VehicleParams,
    model: SloshModel,
    restitution: f64,
    motion: &Motion,
    dt: f64,
    max_step: f64,
) -> Result<Vec<ResponseRow>, ParamError> {
    let [roll_plane, pitch_plane] =
        held_pendulums(tank, vehicle, model, restitution, dt, max_step)?;
    Ok(combine_planes(
        &respond_held(&roll_plane, motion, true, dt),
        &respond_held(&pitch_plane, motion, false, dt),
        dt,
    ))
}

/// The held planes `[roll, pitch]` of [`pendulums_response`]: the bounded pendulums of
/// `model` in `tank` on the chassis of `vehicle`, held level.
pub fn held_pendulums(
    tank: &TankParams,
    vehicle: &VehicleParams,
    model: SloshModel,
    restitution: f64,
    dt: f64,
    max_step: f64,
) -> Result<[BoundedPlane<Held>; 2], ParamError> {
    let (mass, roll, pitch) = equivalent_planes(tank, model, vehicle.gravity)?;
    let plane = |roll_plane: bool, eq: &EquivalentPlane| {
        let params = held_params(vehicle, tank, roll_plane, mass, eq);
        BoundedPlane::held_of(params, tank, roll_plane, restitution, dt, max_step)
    };
    Ok([plane(true, &roll)?, plane(false, &pitch)?])
}

/// The roll (`roll`) or pitch plane of `vehicle` carrying `tank`'s liquid of `mass` as the
/// equivalent plane `eq` (heights from the tank's axis), as the vehicle's model builds it
/// for the modal pendulum (`TankerModel::new`). Held, the chassis only sets the frame.
fn held_params(
    vehicle: &VehicleParams,
    tank: &TankParams,
    roll: bool,
    mass: f64,
    eq: &EquivalentPlane,
) -> PlaneParams {
    let rest = (eq.fixed_mass * eq.fixed_mass_height
        + eq.sloshing_mass * (eq.hinge_height - eq.pendulum_length))
        / mass;
    let axis = tank.center_height;
    vehicle_plane(
        vehicle,
        roll,
        (mass, axis + rest),
        eq,
        (axis + eq.hinge_height, axis + eq.fixed_mass_height),
        tank.slosh_damping_ratio,
    )
}
