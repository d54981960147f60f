//! The plant interface: a tanker's equations apart from the methods that step them.
//!
//! In the manner of diffsol's `OdeEquations`, a [`Plant`] says what its state is, where it
//! rests under constant inputs, how fast it changes ([`Plant::derivative`], for any
//! integrator) and what the loads and metrics read of it ([`Plant::observe`]); a
//! [`Stepper`] advances a plant's state over one sample step of the manoeuvre's inputs;
//! [`SteppedPlant`] is the two as one. Everything above (the breakpoint walk, the loads, the
//! metrics, the sinks, the runner's writers) is written once, against [`SteppedPlant`]:
//! `crate::run::run_plant` is the one run loop. A [`crate::Simulator`] steps one stepped
//! plant, [`crate::coupled::Vehicle`] (a chassis with its liquid in each plane, the paper's
//! linear pendulums among them), and its SIMD lanes (`crate::batch`) step the same planes.
//!
//! The plants of this crate:
//!
//! * [`PlanarPlant`]: the paper's two uncoupled planes (§3), each an inverted pendulum
//!   carrying a pendulum, with the paper's or the modal model's parameters (§12) or rigid
//!   cargo. Its steppers are the per-plane schemes of [`crate::stepper`]: the transition
//!   matrix (exact, first- or zero-order hold), the paper's lagged scheme and RK4 on the
//!   nonlinear planes, gathered as [`PlanarStepper`];
//!
//! and the generic [`Rk4`] steps any plant through its [`Plant::derivative`], which the
//! shared test harness uses as an independent integrator for every plant. (The simulator's
//! vehicle holds the same planes and steppers, plane by plane: [`crate::coupled::ExactPlane`].)
//!
//! ```
//! use slosh_core::plant::{Inputs, Plant, PlanarPlant};
//! use slosh_core::{Cargo, Preset, TankerModel};
//! let (vehicle, tank) = Preset::Default.params();
//! let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing)?;
//! let plant = PlanarPlant::of(&model);
//! // At rest in a steady gentle turn the state hardly moves (the rest state is the linear
//! // planes', where the nonlinear rate is of third order in the angles).
//! let inputs = Inputs { roll: 0.01, pitch: 0.0 };
//! let rest = plant.rest(inputs);
//! let rate = plant.derivative(&rest, inputs);
//! assert!(rate.roll.y.norm() < 1e-6 && plant.observe(&rest).roll_moment > 0.0);
//! # Ok::<(), slosh_core::ParamError>(())
//! ```

use crate::error::Plane;
use crate::input::Breakpoint;
use crate::integrate::{Axpy, pieces, rk4_step};
use crate::model::TankerModel;
use crate::plane::{LinearPlane, NonlinearPlane};
use crate::stepper::{PlaneState, PlaneStepper, StepInput};
use nalgebra::Vector4;

/// A plant's two inputs at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// Lateral acceleration `a_r` (the inertial force per unit mass toward the outside of
    /// the turn), m/s^2.
    pub roll: f64,
    /// Deceleration `a_p` (the inertial force per unit mass toward the front), m/s^2.
    pub pitch: f64,
}

/// What the loads, the metrics and the divergence check read of a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Roll moment at the suspension `M_r`, N m.
    pub roll_moment: f64,
    /// Pitch moment at the suspension `M_p` (nose down under braking), N m.
    pub pitch_moment: f64,
    /// Magnitude of the liquid's excursion relative to the tank in the roll plane, rad.
    pub slosh_roll: f64,
    /// Magnitude of the liquid's excursion relative to the tank in the pitch plane, rad.
    pub slosh_pitch: f64,
}

/// A tanker's equations of motion.
pub trait Plant {
    /// The state.
    type State: Copy + Axpy;

    /// The state at rest under constant `inputs` (a run starts there, with its first
    /// samples).
    fn rest(&self, inputs: Inputs) -> Self::State;

    /// The state's rate of change under `inputs`.
    fn derivative(&self, state: &Self::State, inputs: Inputs) -> Self::State;

    /// What the loads and metrics read of `state`.
    fn observe(&self, state: &Self::State) -> Observation;

    /// The plane whose state has left the plant's domain (diverged, or NaN), if any.
    fn diverged(&self, state: &Self::State) -> Option<Plane>;
}

/// Both channels' input over one sample step.
#[derive(Debug, Clone, Copy)]
pub struct StepInputs<'a> {
    /// The lateral acceleration over the step.
    pub roll: StepInput<'a>,
    /// The deceleration over the step.
    pub pitch: StepInput<'a>,
}

/// A method that advances a plant's state over one sample step.
pub trait Stepper<P: Plant> {
    /// Advances `state` of `plant` over one step of `inputs`.
    fn advance(&self, plant: &P, state: &mut P::State, inputs: &StepInputs<'_>);
}

/// A plant and its stepping as one: what the run loop (`crate::run::run_plant`) and the
/// metrics are written against. The state need not be `Copy` (a shallow-water liquid's
/// cells live in it) nor two `Vector4` ([`SteppedPlant::planes`] is how time histories see
/// it).
///
/// [`Stepped`] makes one of any [`Plant`] with a [`Stepper`] (the paper's planes with the
/// transition matrix); [`crate::coupled::Vehicle`] is one of a chassis with its liquid chosen
/// in each plane.
pub trait SteppedPlant {
    /// The state.
    type State: Clone;

    /// The state at rest under constant `inputs`.
    fn rest(&self, inputs: Inputs) -> Self::State;

    /// Advances `state` over one sample step of `inputs`.
    fn advance(&self, state: &mut Self::State, inputs: &StepInputs<'_>);

    /// What the loads and metrics read of `state`.
    fn observe(&self, state: &Self::State) -> Observation;

    /// The plane whose state has left the plant's domain (diverged, or NaN), if any.
    fn diverged(&self, state: &Self::State) -> Option<Plane>;

    /// The roll plane's and the pitch plane's `[liquid angle, its rate, chassis angle, its
    /// rate]`, as time histories show them.
    fn planes(&self, state: &Self::State) -> (Vector4<f64>, Vector4<f64>);
}

/// A [`Plant`] stepped by a [`Stepper`]: the two as one [`SteppedPlant`].
#[derive(Debug, Clone, Copy)]
pub struct Stepped<'a, P, St> {
    /// The equations.
    pub plant: &'a P,
    /// The method that steps them.
    pub stepper: &'a St,
}

impl<P: Plant, St: Stepper<P>> SteppedPlant for Stepped<'_, P, St>
where
    P::State: PlaneView,
{
    type State = P::State;

    #[inline(always)]
    fn rest(&self, inputs: Inputs) -> P::State {
        self.plant.rest(inputs)
    }

    #[inline(always)]
    fn advance(&self, state: &mut P::State, inputs: &StepInputs<'_>) {
        self.stepper.advance(self.plant, state, inputs);
    }

    #[inline(always)]
    fn observe(&self, state: &P::State) -> Observation {
        self.plant.observe(state)
    }

    #[inline(always)]
    fn diverged(&self, state: &P::State) -> Option<Plane> {
        self.plant.diverged(state)
    }

    #[inline(always)]
    fn planes(&self, state: &P::State) -> (Vector4<f64>, Vector4<f64>) {
        state.planes()
    }
}

/// A state seen as the two planes' `[liquid angle, its rate, chassis angle, its rate]`, as
/// time histories show it.
pub trait PlaneView {
    /// The roll plane's and the pitch plane's four numbers.
    fn planes(&self) -> (Vector4<f64>, Vector4<f64>);
}

/// The state of the two planes: `[phi, phi', theta, theta']` each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarState {
    /// The roll plane.
    pub roll: PlaneState,
    /// The pitch plane.
    pub pitch: PlaneState,
}

impl PlaneView for PlanarState {
    #[inline(always)]
    fn planes(&self) -> (Vector4<f64>, Vector4<f64>) {
        (self.roll.y, self.pitch.y)
    }
}

/// The paper's plant: two uncoupled planes, each linear for the transition matrix and
/// nonlinear (the full Lagrangian) for RK4 (§3; §12 for the modal model's parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarPlant {
    /// The roll plane, linear.
    pub roll: LinearPlane,
    /// The pitch plane, linear.
    pub pitch: LinearPlane,
    /// The roll plane, nonlinear.
    pub roll_nonlinear: NonlinearPlane,
    /// The pitch plane, nonlinear.
    pub pitch_nonlinear: NonlinearPlane,
}

impl PlanarPlant {
    /// The planes of a model.
    pub fn of(model: &TankerModel) -> Self {
        let (roll, pitch) = model.linear_planes();
        let (roll_nonlinear, pitch_nonlinear) = model.nonlinear_planes();
        Self {
            roll,
            pitch,
            roll_nonlinear,
            pitch_nonlinear,
        }
    }

    /// The observation of the two planes' states (the one expression the single runs and
    /// the lanes both compute).
    #[inline(always)]
    pub fn observe_planes(&self, roll: &Vector4<f64>, pitch: &Vector4<f64>) -> Observation {
        Observation {
            roll_moment: self.roll.suspension_moment(roll),
            pitch_moment: self.pitch.suspension_moment(pitch),
            slosh_roll: self.roll.slosh_angle(roll).abs(),
            slosh_pitch: self.pitch.slosh_angle(pitch).abs(),
        }
    }
}

/// The bounds of a plane's state: the chassis within a quarter turn, the liquid within half
/// a turn. NaN fails both comparisons, so it is caught too.
#[inline(always)]
pub(crate) fn plane_in_bounds(y: &Vector4<f64>) -> bool {
    y[2].abs() <= std::f64::consts::FRAC_PI_2 && y[0].abs() <= std::f64::consts::PI
}

impl Axpy for PlanarState {
    #[inline]
    fn plus_scaled(&self, rate: &PlanarState, h: f64) -> PlanarState {
        PlanarState {
            roll: PlaneState::at(self.roll.y.plus_scaled(&rate.roll.y, h)),
            pitch: PlaneState::at(self.pitch.y.plus_scaled(&rate.pitch.y, h)),
        }
    }
}

impl Plant for PlanarPlant {
    type State = PlanarState;

    fn rest(&self, inputs: Inputs) -> PlanarState {
        PlanarState {
            roll: PlaneState::at(self.roll.equilibrium(inputs.roll)),
            pitch: PlaneState::at(self.pitch.equilibrium(inputs.pitch)),
        }
    }

    fn derivative(&self, state: &PlanarState, inputs: Inputs) -> PlanarState {
        PlanarState {
            roll: PlaneState::at(self.roll_nonlinear.derivative(&state.roll.y, inputs.roll)),
            pitch: PlaneState::at(
                self.pitch_nonlinear
                    .derivative(&state.pitch.y, inputs.pitch),
            ),
        }
    }

    #[inline(always)]
    fn observe(&self, state: &PlanarState) -> Observation {
        self.observe_planes(&state.roll.y, &state.pitch.y)
    }

    #[inline(always)]
    fn diverged(&self, state: &PlanarState) -> Option<Plane> {
        if !plane_in_bounds(&state.roll.y) {
            Some(Plane::Roll)
        } else if !plane_in_bounds(&state.pitch.y) {
            Some(Plane::Pitch)
        } else {
            None
        }
    }
}

/// The planes' steppers: one per plane, of the scheme the settings chose (the transition
/// matrix, the paper's lagged scheme or RK4 on the nonlinear plane), each discretised once.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarStepper {
    /// The roll plane's.
    pub roll: PlaneStepper,
    /// The pitch plane's.
    pub pitch: PlaneStepper,
}

impl Stepper<PlanarPlant> for PlanarStepper {
    #[inline(always)]
    fn advance(&self, _plant: &PlanarPlant, state: &mut PlanarState, inputs: &StepInputs<'_>) {
        self.roll.advance(&mut state.roll, &inputs.roll);
        self.pitch.advance(&mut state.pitch, &inputs.pitch);
    }
}

/// Classic fourth-order Runge-Kutta on any plant's [`Plant::derivative`], in equal
/// sub-steps of at most `max_step`, with the step split at every breakpoint inside it (the
/// input linear between them, one-sided values at each). An integrator independent of a
/// plant's own stepper, of known order, for the shared test harness and for plants that
/// have no exact stepper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    /// The sample step, s.
    pub dt: f64,
    /// Largest sub-step, s.
    pub max_step: f64,
}

impl Rk4 {
    /// Integrates `state` over `[t0, t0 + h]` with both inputs linear from `u0` to `u1`.
    fn piece<P: Plant>(&self, plant: &P, state: &mut P::State, h: f64, u0: Inputs, u1: Inputs) {
        if h <= 0.0 {
            return;
        }
        let n = (h / self.max_step).ceil().max(1.0) as usize;
        let k = h / n as f64;
        let at = |s: f64| Inputs {
            roll: u0.roll + (u1.roll - u0.roll) * (s / h),
            pitch: u0.pitch + (u1.pitch - u0.pitch) * (s / h),
        };
        for i in 0..n {
            let s = i as f64 * k;
            let inputs = (at(s), at(s + 0.5 * k), at(s + k));
            *state = rk4_step(state, k, inputs, |y, u| plant.derivative(y, u));
        }
    }
}

impl<P: Plant> Stepper<P> for Rk4 {
    fn advance(&self, plant: &P, state: &mut P::State, inputs: &StepInputs<'_>) {
        // The union of both channels' breakpoints, in time order.
        let (r, p) = (&inputs.roll, &inputs.pitch);
        let value_at = |input: &StepInput<'_>, t: f64, side_after: bool| -> f64 {
            // The channel's value at `t` inside the step: linear between its own
            // breakpoints, one-sided at them.
            let mut t_prev = input.t0;
            let mut v_prev = input.start;
            for bp in input.interior {
                if t < bp.t || (t == bp.t && !side_after) {
                    let w = (t - t_prev) / (bp.t - t_prev);
                    return v_prev + (bp.before - v_prev) * if w.is_finite() { w } else { 0.0 };
                }
                if t == bp.t {
                    return bp.after;
                }
                t_prev = bp.t;
                v_prev = bp.after;
            }
            let w = (t - t_prev) / (input.t0 + self.dt - t_prev);
            v_prev + (input.end - v_prev) * if w.is_finite() { w } else { 0.0 }
        };
        let mut cuts: Vec<&Breakpoint> = r.interior.iter().chain(p.interior).collect();
        cuts.sort_by(|a, b| a.t.total_cmp(&b.t));
        let both = |t: f64, side_after: bool| Inputs {
            roll: value_at(r, t, side_after),
            pitch: value_at(p, t, side_after),
        };
        let start = Inputs {
            roll: r.start,
            pitch: p.start,
        };
        let end = Inputs {
            roll: r.end,
            pitch: p.end,
        };
        let interior = cuts
            .iter()
            .map(|bp| (bp.t, both(bp.t, false), both(bp.t, true)));
        pieces(
            (r.t0, r.t0 + self.dt),
            (start, end),
            interior,
            |h, u0, u1| self.piece(plant, state, h, u0, u1),
        );
    }
}
