//! What a tank-response error means for the vehicle: a liquid's loads on a tank held on a
//! prescribed motion (the CFD's, or a model's) put on the default vehicle's chassis, one way,
//! and the axles' answers compared (docs/validation.md, "In the vehicle's terms").
//!
//! The liquid's loads `(fx, fy, fz, mx, my)` about the tank's centre are scaled to the
//! vehicle's tank at the case's fill (by the ratio of the liquids' weights: the suite's
//! two-dimensional sections are a metre thick). The chassis of that plane is the rigid-cargo
//! plane of the vehicle with that liquid frozen, stepped exactly with the motion's
//! acceleration and the slosh moment held linear between samples, as the equivalent
//! acceleration `a + dM / F` (`F` the rigid plane's forcing), where `dM` is the liquid's moment
//! about the pivot less the frozen liquid's:
//!
//! ```text
//! pitch: dM = my + z_t fx - m (z_t + c_z0) a_p      roll: dM = z_t fy - mx - m (z_t + c_z0) a_r
//! ```
//!
//! (`z_t` the tank's axis above the pivot, `c_z0` the liquid's rest centroid from the axis).
//! The other plane stays at rest. The loads give each axle's LLTR and its total load.

use crate::response::Columns;
use anyhow::{Result, anyhow};
use slosh_core::liquid::motion::Motion;
use slosh_core::loads::axle_lltr;
use slosh_core::plane::LinearPlane;
use slosh_core::stepper::{PlaneState, PlaneStepper, Scheme, StepInput};
use slosh_core::{Cargo, Preset, TankerModel};

/// The axles' answers to a liquid's loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleReading {
    /// The largest LLTR of either axle.
    pub lltr_max: f64,
    /// Each axle's smallest total load, a fraction of its static load: front, rear.
    pub axle_load_min: [f64; 2],
}

fn column<'a>(cols: &'a Columns, name: &str) -> Result<&'a [f64]> {
    cols.iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_slice())
        .ok_or_else(|| anyhow!("the response has no column {name}"))
}

/// The reading of the loads `cols` (sampled every `dt` from 0) of a liquid moved by
/// `motion` in the `roll` plane (else pitch), put on the default vehicle with its tank at
/// `fill`.
pub fn vehicle_reading(
    cols: &Columns,
    motion: &Motion,
    roll: bool,
    fill: f64,
    dt: f64,
) -> Result<VehicleReading> {
    let (vehicle, mut tank) = Preset::Default.params();
    tank.fill = fill;
    let model = TankerModel::new(&vehicle, &tank, Cargo::Rigid)?;
    let params = if roll { model.roll } else { model.pitch };
    let (fx, fy, fz) = (
        column(cols, "fx")?,
        column(cols, "fy")?,
        column(cols, "fz")?,
    );
    let (mx, my, cz) = (
        column(cols, "mx")?,
        column(cols, "my")?,
        column(cols, "cz")?,
    );
    let g = vehicle.gravity;
    let mass = -fz[0] / g;
    let scale = model.slosh.liquid_mass / mass;
    let z_t = tank.center_height;
    let n = fx.len();
    let a: Vec<f64> = (0..n)
        .map(|k| {
            let (a_p, a_r) = motion.at(k as f64 * dt, true);
            if roll { a_r } else { a_p }
        })
        .collect();
    let forcing = params.rigid_forcing();
    let equivalent: Vec<f64> = (0..n)
        .map(|k| {
            let moving = if roll {
                z_t * fy[k] - mx[k]
            } else {
                my[k] + z_t * fx[k]
            };
            let frozen = mass * (z_t + cz[0]) * a[k];
            a[k] + scale * (moving - frozen) / forcing
        })
        .collect();
    let plane = LinearPlane::new(&params, Cargo::Rigid);
    let stepper = PlaneStepper::new(&params, Cargo::Rigid, Scheme::ExactFoh, dt, dt);
    // The chassis starts at rest under the motion's input before it starts, where the liquid
    // is at rest and moves as the frozen one (`dM = 0`). Not at the first sample's: a
    // response's first sample may be taken after a step at `t = 0` (a model's) or before it
    // (the CFD's initial field), and a chassis started on the step's own equilibrium would
    // not overshoot it.
    let (a_p0, a_r0) = motion.at(0.0, false);
    let mut state = PlaneState::at(plane.equilibrium(if roll { a_r0 } else { a_p0 }));
    let loads = &model.loads;
    let mut reading = VehicleReading {
        lltr_max: 0.0,
        axle_load_min: [f64::INFINITY; 2],
    };
    let mut read = |state: &PlaneState| {
        let moment = plane.suspension_moment(&state.y);
        let (m_roll, m_pitch) = if roll { (moment, 0.0) } else { (0.0, moment) };
        let f = loads.wheel_forces(m_roll, m_pitch);
        let front = axle_lltr(f[0], f[1]).0;
        let rear = axle_lltr(f[2], f[3]).0;
        reading.lltr_max = reading.lltr_max.max(front).max(rear);
        reading.axle_load_min[0] = reading.axle_load_min[0].min((f[0] + f[1]) / loads.front_static);
        reading.axle_load_min[1] = reading.axle_load_min[1].min((f[2] + f[3]) / loads.rear_static);
    };
    read(&state);
    for k in 0..n - 1 {
        let input = StepInput {
            t0: k as f64 * dt,
            start: equivalent[k],
            end: equivalent[k + 1],
            interior: &[],
        };
        stepper.advance(&mut state, &input);
        read(&state);
    }
    Ok(reading)
}
