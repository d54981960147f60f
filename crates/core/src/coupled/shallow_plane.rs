//! Shallow water in the vehicle's pitch plane: the chassis carries its liquid as a rigid
//! body (the rigid-cargo plane, exact steps), and the liquid of each compartment
//! ([`Shallow`]) adds the moment by which its loads depart from the rigid body's.
//!
//! Over each sample step the chassis is stepped with the plane's deceleration and the slosh
//! moment `dM` held, as the equivalent acceleration `a + dM / F` (`F = m_c h_c + m_l h_l`
//! the rigid plane's forcing); each compartment's liquid is then stepped in the tank's frame
//! with the step's mean deceleration, the chassis' mean pitch and pitch rate; and `dM` is
//! the liquids' moment about the pivot less that of the same liquids frozen at rest in the
//! tank under the same effective gravity:
//!
//! ```text
//! dM = sum_c [ my_c + z_t fx_c - x_c fz_c - m_c ((z_t + z_c) b_x + x_c g_n) ]
//! ```
//!
//! (`my_c`, `fx_c`, `fz_c` the liquid's loads about its compartment's centre, `x_c` that
//! centre from the tank's, `z_t` the tank's axis above the pivot, `z_c` the liquid's rest
//! centroid from the axis, `b_x = a + g sin(theta)`, `g_n = g cos(theta)`). `dM` is 0 at rest
//! and for a liquid that moves with the tank. The liquid's loads lag its state by one step
//! (they are central differences of its balances) and the chassis takes them one step later
//! again: the coupling is explicit, 1.5 steps late (7.5 ms at 5 ms steps, about 1 % of the
//! slowest pitch mode's period). The liquids may step at a rate of their own, every few
//! samples (`solver.shallow_step`), under the means of the deceleration and the chassis'
//! tilt and rate over their step, the chassis taking their moment held meanwhile.

use super::{HeldPlane, PlaneDynamics, PlaneLoads};
use crate::error::ParamError;

use crate::input::Breakpoint;
use crate::liquid::shallow::{PitchInputs, Shallow};
use crate::model::TankerModel;
use crate::plane::{LinearPlane, PlaneParams};
use crate::plant::plane_in_bounds;
use crate::stepper::{PlaneState, PlaneStepper, Scheme, StepInput};
use crate::tank::TankParams;
use crate::vehicle::Cargo;
use nalgebra::Vector4;

/// One compartment's liquid as the plane sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Compartment {
    /// Its centre from the tank's, m (front positive).
    x: f64,
    /// Its mass, kg.
    mass: f64,
    /// Its rest centroid's height from the tank's axis, m.
    z_rest: f64,
}

/// The pitch plane with shallow water in each compartment.
#[derive(Debug, Clone, PartialEq)]
pub struct ShallowPlane {
    chassis: LinearPlane,
    stepper: PlaneStepper,
    /// The rigid plane's forcing `F`, kg m.
    forcing: f64,
    gravity: f64,
    /// The tank's axis above the pivot, m.
    axis_height: f64,
    compartments: Vec<Compartment>,
    /// The liquids at rest, and their mass, kg.
    liquids: Vec<Shallow>,
    mass: f64,
    dt: f64,
    /// The liquids take a step of their own every `every` samples.
    every: usize,
    /// The chassis held level on a prescribed motion (the tank-response problem).
    held: bool,
}

/// The state of the shallow-water plane.
#[derive(Debug, Clone, PartialEq)]
pub struct ShallowState {
    /// The chassis `[0, 0, theta, theta']`.
    pub chassis: PlaneState,
    /// Each compartment's liquid.
    pub liquids: Vec<Shallow>,
    /// The slosh moment the chassis takes over the next step, N m.
    pub moment: f64,
    /// The free surface's mean slope relative to the tank (rad, front up positive), now and
    /// a step before.
    pub slope: [f64; 2],
    /// The steepest compartment's slope now, rad.
    pub steepest: f64,
    /// The effective gravity `(b_x, g_n)` of the liquids' last two steps (oldest first): the
    /// frozen liquid's loads are taken under those the liquid's loads were.
    inputs: [(f64, f64); 2],
    /// Samples since the liquids' last step, and the integrals over them of the
    /// deceleration, the chassis' pitch and its rate.
    pending: usize,
    integrals: [f64; 3],
}

impl ShallowPlane {
    /// The pitch plane of `model` with `cells` cells of shallow water along each
    /// compartment that holds liquid, at sample step `dt`, the liquids stepped every
    /// `liquid_step` s (rounded to a whole number of samples, at least one).
    pub fn of(
        model: &TankerModel,
        dt: f64,
        liquid_step: f64,
        cells: usize,
    ) -> Result<Self, ParamError> {
        Self::in_tank(&model.tank, model.pitch, dt, liquid_step, cells, false)
    }

    /// [`Self::of`] for the pitch plane `pitch` of a chassis carrying `tank` (its liquid
    /// fields are the liquids' at rest, as computed here), the chassis `held` level or not.
    fn in_tank(
        tank: &TankParams,
        pitch: PlaneParams,
        dt: f64,
        liquid_step: f64,
        cells: usize,
        held: bool,
    ) -> Result<Self, ParamError> {
        let n = tank.compartments as usize;
        let length = tank.length / n as f64;
        let gravity = pitch.gravity;
        let shape = tank.section;
        let (mut compartments, mut liquids) = (Vec::new(), Vec::new());
        for (i, fill) in tank.compartment_fills().into_iter().enumerate() {
            if fill == 0.0 {
                continue;
            }
            let liquid = Shallow::new(shape, length, fill, tank.density, gravity, cells).map_err(
                |mut e| {
                    if n > 1 && e.field == "tank.fill" {
                        e.field = format!("tank.fills[{i}]");
                    }
                    e
                },
            )?;
            compartments.push(Compartment {
                x: 0.5 * tank.length - (i as f64 + 0.5) * length,
                mass: liquid.mass(),
                z_rest: liquid.loads().centroid[2],
            });
            liquids.push(liquid);
        }
        // The rigid body the chassis carries is these liquids at rest.
        let mass: f64 = compartments.iter().map(|c| c.mass).sum();
        let mut params = pitch;
        params.liquid_mass = mass;
        params.liquid_cg_height =
            tank.center_height + compartments.iter().map(|c| c.mass * c.z_rest).sum::<f64>() / mass;
        let net = params.rigid_net_stiffness();
        // A held chassis needs no suspension to stand.
        let stands = held || (net.is_finite() && net > 0.0);
        if !stands {
            return Err(ParamError::new(
                "vehicle.pitch_stiffness",
                params.stiffness,
                format!(
                    "more than {:.6e} N m/rad, the gravity moment of the chassis and the \
                     liquid in the pitch plane",
                    params.stiffness - net
                ),
            ));
        }
        Ok(Self {
            chassis: LinearPlane::new(&params, Cargo::Rigid),
            stepper: PlaneStepper::new(&params, Cargo::Rigid, Scheme::ExactFoh, dt, dt),
            forcing: params.rigid_forcing(),
            gravity,
            axis_height: tank.center_height,
            compartments,
            liquids,
            mass,
            dt,
            every: ((liquid_step / dt).round() as usize).max(1),
            held,
        })
    }

    /// The pitch plane `pitch` of a chassis carrying `tank`, held level: only the liquids
    /// move, under the plane's prescribed deceleration (the tank-response problem,
    /// [`super::held::respond_held`]).
    pub fn held_of(
        tank: &TankParams,
        pitch: PlaneParams,
        dt: f64,
        liquid_step: f64,
        cells: usize,
    ) -> Result<Self, ParamError> {
        Self::in_tank(tank, pitch, dt, liquid_step, cells, true)
    }

    /// The free surface's mean slope in each liquid, the mass-weighted mean and the largest
    /// in magnitude (rad, front up positive).
    fn slopes(&self, liquids: &[Shallow]) -> (f64, f64) {
        let (mut mean, mut largest) = (0.0, 0.0_f64);
        for (c, l) in self.compartments.iter().zip(liquids) {
            let x = l.cell_centres();
            let (rear, front) = l.end_surfaces();
            let slope = ((front - rear) / (x[x.len() - 1] - x[0])).atan();
            mean += c.mass / self.mass * slope;
            if slope.abs() > largest.abs() {
                largest = slope;
            }
        }
        (mean, largest)
    }

    /// The chassis over one sample step under the deceleration and the slosh moment held.
    #[inline]
    fn advance_chassis(&self, state: &mut ShallowState, input: &StepInput<'_>) {
        let shift = state.moment / self.forcing;
        // (An empty step's breakpoints collect into a vector that allocates nothing.)
        let interior: Vec<Breakpoint> = input
            .interior
            .iter()
            .map(|b| Breakpoint {
                t: b.t,
                before: b.before + shift,
                after: b.after + shift,
            })
            .collect();
        let shifted = StepInput {
            t0: input.t0,
            start: input.start + shift,
            end: input.end + shift,
            interior: &interior,
        };
        // Its exact step's `mul_add`s as FMA instructions where the CPU has them (the same
        // bits as the library's `fma`, which this function, not inlined into the run loop's
        // FMA build, would call otherwise).
        crate::dispatch::fused(
            #[inline(always)]
            || self.stepper.advance(&mut state.chassis, &shifted),
        );
    }
}

impl PlaneDynamics for ShallowPlane {
    type State = ShallowState;

    /// The chassis at its rigid-cargo equilibrium under `a` (level when held), the liquids
    /// level in the tank (at rest exactly when `a` is 0, as every manoeuvre and motion
    /// starts).
    fn rest(&self, a: f64) -> ShallowState {
        ShallowState {
            chassis: PlaneState::at(if self.held {
                Vector4::zeros()
            } else {
                self.chassis.equilibrium(a)
            }),
            liquids: self.liquids.clone(),
            moment: 0.0,
            slope: [0.0; 2],
            steepest: 0.0,
            inputs: [(0.0, self.gravity); 2],
            pending: 0,
            integrals: [0.0; 3],
        }
    }

    fn advance(&self, state: &mut ShallowState, input: &StepInput<'_>) {
        let dt = self.dt;
        let (theta0, rate0) = (state.chassis.y[2], state.chassis.y[3]);
        if !self.held {
            self.advance_chassis(state, input);
        }
        // The integrals of the deceleration, the chassis' tilt and its rate since the
        // liquids' last step.
        let mut impulse = 0.0;
        input.pieces(dt, |h, u0, u1| impulse += 0.5 * h * (u0 + u1));
        state.integrals[0] += impulse;
        state.integrals[1] += 0.5 * dt * (theta0 + state.chassis.y[2]);
        state.integrals[2] += 0.5 * dt * (rate0 + state.chassis.y[3]);
        state.pending += 1;
        if state.pending < self.every {
            return;
        }
        // The liquids' step, under the means over it.
        let h = dt * state.pending as f64;
        let [a, pitch, rate] = state.integrals.map(|v| v / h);
        state.pending = 0;
        state.integrals = [0.0; 3];
        let inputs = PitchInputs {
            a_x: a,
            gravity: self.gravity,
            pitch,
            pitch_rate: rate,
        };
        for liquid in &mut state.liquids {
            liquid.step(inputs, h);
        }
        state.inputs = [state.inputs[1], (inputs.b_x(), inputs.g_n())];
        // The loads are those at the end of the step before: under the mean of the last two
        // steps' effective gravity, as the liquid takes them.
        let b_x = 0.5 * (state.inputs[0].0 + state.inputs[1].0);
        let g_n = 0.5 * (state.inputs[0].1 + state.inputs[1].1);
        let z_t = self.axis_height;
        state.moment = self
            .compartments
            .iter()
            .zip(&state.liquids)
            .map(|(c, liquid)| {
                let l = liquid.loads();
                let moving = l.moment[1] + z_t * l.force[0] - c.x * l.force[2];
                let frozen = c.mass * ((z_t + c.z_rest) * b_x + c.x * g_n);
                moving - frozen
            })
            .sum();
        let (mean, steepest) = self.slopes(&state.liquids);
        state.slope = [mean, state.slope[0]];
        state.steepest = steepest;
    }

    #[inline]
    fn suspension_moment(&self, state: &ShallowState) -> f64 {
        self.chassis.suspension_moment(&state.chassis.y)
    }

    #[inline]
    fn excursion(&self, state: &ShallowState) -> f64 {
        state.steepest.abs()
    }

    #[inline]
    fn view(&self, state: &ShallowState) -> Vector4<f64> {
        let y = state.chassis.y;
        let rate = (state.slope[0] - state.slope[1]) / (self.dt * self.every as f64);
        Vector4::new(y[2] + state.slope[0], y[3] + rate, y[2], y[3])
    }

    #[inline]
    fn in_bounds(&self, state: &ShallowState) -> bool {
        plane_in_bounds(&state.chassis.y) && state.moment.is_finite()
    }
}

/// The liquids' loads on the held tank, summed about the tank's centre (a compartment's
/// `my` moved by `-x fz`) and their centroid mass-weighted; those at the start of the
/// liquids' last step, as [`Shallow::loads`] gives them.
impl HeldPlane for ShallowPlane {
    fn liquid_loads(&self, state: &ShallowState, _a: f64) -> PlaneLoads {
        let mut sum = PlaneLoads::default();
        for (c, liquid) in self.compartments.iter().zip(&state.liquids) {
            let l = liquid.loads();
            let w = c.mass / self.mass;
            sum.horizontal += l.force[0];
            sum.vertical += l.force[2];
            sum.moment += l.moment[1] - c.x * l.force[2];
            sum.centroid[0] += w * (l.centroid[0] + c.x);
            sum.centroid[1] += w * l.centroid[2];
        }
        sum
    }

    fn loads_lag(&self) -> usize {
        self.every
    }
}
