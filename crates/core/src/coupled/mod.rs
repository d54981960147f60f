//! The vehicle with a liquid chosen in each plane: the chassis coupled with the liquid the
//! study names for its roll and for its pitch plane (docs/model.md, "The liquid of each
//! plane in the vehicle").
//!
//! One plane of the vehicle, its chassis and its liquid, is a [`PlaneDynamics`]: it rests
//! under a constant acceleration, advances over a sample step of its input, and says what
//! the suspension carries and how far its liquid has moved. The implementors:
//!
//! * [`ExactPlane`]: the linear pendulum (the paper's or the modal model's, or rigid cargo),
//!   stepped by the settings' scheme: its transition matrix (docs/model.md §3, §12), the
//!   paper's lagged scheme or RK4 — the planes of [`crate::plant::PlanarPlant`];
//! * [`bounded::BoundedPlane`]: the same pendulum nonlinear and stopped where the surface it
//!   stands for wets the roof, with impacts that never add energy, stepped by RK4 with the
//!   contacts located inside the step;
//! * [`shallow_plane::ShallowPlane`]: the chassis carrying its liquid as a rigid body, plus
//!   the moment by which one-dimensional shallow water in each compartment
//!   ([`crate::liquid::shallow::Shallow`]) departs from it (the pitch plane only).
//!
//! [`Vehicle`] is a [`SteppedPlant`] generic over its two planes, and the plant of every
//! run of a [`crate::Simulator`]: the run loop, the loads and the metrics (`crate::run`) and
//! the SIMD lanes (`crate::batch`) are the same for every choice. The same planes with the
//! chassis held level answer the tank-response problem (`slosh liquid --motion`, [`held`]).
//!
//! A new liquid model is one implementor of [`PlaneDynamics`] and one variant of
//! [`PlaneModel`] (with its name in [`PlaneLiquid`]). Its runs then share the lanes, each lane
//! stepped by the model's own `advance`; a kernel that steps all lanes at once is optional,
//! for speed (`crate::batch`'s `LaneKernel`). [`held::HeldPlane`] (its liquid's loads on a
//! held tank) lets the CFD suite judge it as the vehicle steps it.
//!
//! ```
//! use slosh_core::coupled::{Liquids, PlaneLiquid};
//! use slosh_core::{Cargo, Channel, Excitation, Preset, Simulator, SolverSettings, TankerModel};
//! let (vehicle, mut tank) = Preset::Default.params();
//! tank.slosh_model = slosh_core::SloshModel::Modal;
//! let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing)?;
//! let settings = SolverSettings { liquids: Liquids::CHOSEN, ..SolverSettings::default() };
//! let sim = Simulator::new(&model, settings)?;
//! // Braking at 3.5 m/s^2 from the first second, in a gentle turn.
//! let pitch: Vec<f64> = (0..=2000).map(|n| if n >= 200 { 3.5 } else { 0.0 }).collect();
//! let roll = vec![0.5; pitch.len()];
//! let exc = Excitation { dt: 0.005, roll: Channel::smooth(&roll), pitch: Channel::smooth(&pitch) };
//! let m = sim.run(&exc, &mut ())?;
//! assert!(m.lltr_max > 0.0 && m.lltr_max < 1.0 && m.axle_load_min_rear < 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bounded;
pub mod held;
pub mod shallow_plane;

use crate::error::{ParamError, Plane};
use crate::model::TankerModel;
use crate::plane::LinearPlane;
use crate::plant::{Inputs, Observation, StepInputs, SteppedPlant, plane_in_bounds};
use crate::stepper::{PlaneState, PlaneStepper, StepInput};
use crate::vehicle::Cargo;
use bounded::{BoundedPlane, BoundedState};
use nalgebra::Vector4;
use shallow_plane::{ShallowPlane, ShallowState};

/// The liquid of one plane of the vehicle, as a study names it (`liquid.roll`,
/// `liquid.pitch`); its parameters come from `tank.slosh_model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PlaneLiquid {
    /// The linear pendulum of the slosh model (the paper's or the modal one), exact steps.
    #[default]
    Pendulum,
    /// The same pendulum nonlinear and bounded by the tank's roof, with impacts.
    BoundedPendulum,
    /// One-dimensional dispersive shallow water along each compartment (pitch only).
    ShallowWater,
}

impl PlaneLiquid {
    /// The names a study writes, in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["pendulum", "bounded-pendulum", "shallow-water"];

    /// The liquid's name as a study writes it.
    pub fn as_str(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Parses a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| [Self::Pendulum, Self::BoundedPendulum, Self::ShallowWater][i])
    }
}

/// The liquid of each plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Liquids {
    /// The roll plane's.
    pub roll: PlaneLiquid,
    /// The pitch plane's.
    pub pitch: PlaneLiquid,
}

impl Liquids {
    /// The linear pendulums in both planes (the paper's model).
    pub const LINEAR: Liquids = Liquids {
        roll: PlaneLiquid::Pendulum,
        pitch: PlaneLiquid::Pendulum,
    };

    /// The liquids the CFD validation chose (docs/validation.md): the bounded pendulum in
    /// roll (with the modal model's parameters, it meets every roll gate), shallow water in
    /// pitch (the best by the moment about the road).
    pub const CHOSEN: Liquids = Liquids {
        roll: PlaneLiquid::BoundedPendulum,
        pitch: PlaneLiquid::ShallowWater,
    };

    /// Whether both planes keep the linear pendulum (the paper's plant, stepped by the
    /// settings' scheme).
    pub fn is_linear(&self) -> bool {
        *self == Self::LINEAR
    }

    /// Refuses shallow water in the roll plane.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.roll == PlaneLiquid::ShallowWater {
            return Err(ParamError::new(
                "liquid.roll",
                f64::NAN,
                "\"pendulum\" or \"bounded-pendulum\" (shallow water runs along the \
                 compartments: the pitch plane only)",
            ));
        }
        Ok(())
    }
}

/// One plane of the vehicle: its chassis and its liquid, stepped together.
pub trait PlaneDynamics {
    /// The plane's state.
    type State: Clone;

    /// The state at rest under a constant acceleration `a`, m/s^2.
    fn rest(&self, a: f64) -> Self::State;

    /// Advances `state` over one sample step of the plane's input.
    fn advance(&self, state: &mut Self::State, input: &StepInput<'_>);

    /// The moment the suspension carries, `k theta + c theta'`, N m.
    fn suspension_moment(&self, state: &Self::State) -> f64;

    /// The magnitude of the liquid's excursion relative to the tank, rad.
    fn excursion(&self, state: &Self::State) -> f64;

    /// `[liquid angle, its rate, chassis angle, its rate]` (a liquid without one pendulum
    /// angle shows its free surface's mean slope).
    fn view(&self, state: &Self::State) -> Vector4<f64>;

    /// Whether the state is inside the plane's domain (the chassis within a quarter turn,
    /// the liquid within half a turn, nothing NaN).
    fn in_bounds(&self, state: &Self::State) -> bool;

    /// Whether [`Self::advance`] reads the breakpoints inside `input` (a step that does is
    /// taken lane by lane in `crate::batch`, with them). By default any interior breakpoint
    /// counts: a plane that steps through every piece of its input.
    #[inline]
    fn splits(&self, input: &StepInput<'_>) -> bool {
        !input.interior.is_empty()
    }
}

/// The loads of a plane's liquid on the tank, in the plane, about the point of the tank's
/// axis at its centre.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlaneLoads {
    /// The force along the plane's horizontal axis (`fy` in roll, `fx` in pitch), N.
    pub horizontal: f64,
    /// The vertical force `fz`, N (minus the weight at rest).
    pub vertical: f64,
    /// The moment, right-handed about the axis normal to the plane (`mx` about `x` in roll,
    /// `my` about `y` in pitch), N m.
    pub moment: f64,
    /// The liquid's centroid `(horizontal, vertical)` from that point, m.
    pub centroid: [f64; 2],
}

/// A plane of the vehicle whose chassis is held level (the tank-response problem, [`held`]):
/// its liquid's loads on the tank.
pub trait HeldPlane: PlaneDynamics {
    /// The liquid's loads in `state`, the plane's acceleration being `a` (m/s^2).
    fn liquid_loads(&self, state: &Self::State, a: f64) -> PlaneLoads;

    /// How many samples [`Self::liquid_loads`] lags the state (a liquid whose loads are
    /// differences of its balances gives those of a step before).
    fn loads_lag(&self) -> usize {
        0
    }
}

/// A plane borrowed: the vehicle of a simulator's linear planes
/// ([`Vehicle::as_linear`]) steps them in place.
impl<T: PlaneDynamics> PlaneDynamics for &T {
    type State = T::State;

    #[inline(always)]
    fn rest(&self, a: f64) -> T::State {
        (**self).rest(a)
    }

    #[inline(always)]
    fn advance(&self, state: &mut T::State, input: &StepInput<'_>) {
        (**self).advance(state, input)
    }

    #[inline(always)]
    fn suspension_moment(&self, state: &T::State) -> f64 {
        (**self).suspension_moment(state)
    }

    #[inline(always)]
    fn excursion(&self, state: &T::State) -> f64 {
        (**self).excursion(state)
    }

    #[inline(always)]
    fn view(&self, state: &T::State) -> Vector4<f64> {
        (**self).view(state)
    }

    #[inline(always)]
    fn in_bounds(&self, state: &T::State) -> bool {
        (**self).in_bounds(state)
    }

    #[inline(always)]
    fn splits(&self, input: &StepInput<'_>) -> bool {
        (**self).splits(input)
    }
}

/// The linear pendulum's plane, stepped by its transition matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactPlane {
    /// The plane.
    pub plane: LinearPlane,
    /// Its stepper.
    pub stepper: PlaneStepper,
}

impl PlaneDynamics for ExactPlane {
    type State = PlaneState;

    fn rest(&self, a: f64) -> PlaneState {
        PlaneState::at(self.plane.equilibrium(a))
    }

    // Inlined into the caller's loop, which is compiled for FMA where the CPU has it (the run
    // loop, the lanes' blocks): the exact step's `mul_add`s are then FMA instructions, not
    // calls of the library's `fma` (the same bits, faster). No dispatch of its own here: one
    // at every step would keep the step out of the loop.
    #[inline(always)]
    fn advance(&self, state: &mut PlaneState, input: &StepInput<'_>) {
        self.stepper.advance(state, input)
    }

    #[inline]
    fn suspension_moment(&self, state: &PlaneState) -> f64 {
        self.plane.suspension_moment(&state.y)
    }

    #[inline]
    fn excursion(&self, state: &PlaneState) -> f64 {
        self.plane.slosh_angle(&state.y).abs()
    }

    #[inline]
    fn view(&self, state: &PlaneState) -> Vector4<f64> {
        state.y
    }

    #[inline]
    fn in_bounds(&self, state: &PlaneState) -> bool {
        plane_in_bounds(&state.y)
    }

    /// The exact schemes step over a kink in one piece unless told to split there.
    #[inline]
    fn splits(&self, input: &StepInput<'_>) -> bool {
        self.stepper.splits(input)
    }
}

/// A plane of any of the liquids: the vehicle's planes chosen at run time.
#[derive(Debug, Clone, PartialEq)]
// One per plane of a simulator, built once: the sizes of its variants do not matter.
#[allow(clippy::large_enum_variant)]
pub enum PlaneModel {
    /// The linear pendulum.
    Exact(ExactPlane),
    /// The bounded pendulum.
    Bounded(BoundedPlane),
    /// Shallow water per compartment.
    Shallow(ShallowPlane),
}

/// The state of a [`PlaneModel`].
#[derive(Debug, Clone, PartialEq)]
pub enum PlaneModelState {
    /// The linear pendulum's.
    Exact(PlaneState),
    /// The bounded pendulum's.
    Bounded(BoundedState),
    /// The shallow-water plane's.
    Shallow(ShallowState),
}

/// The state of one model given to another: a plane is always given its own.
fn mismatch() -> ! {
    unreachable!("a plane's state is always its own model's")
}

impl PlaneDynamics for PlaneModel {
    type State = PlaneModelState;

    fn rest(&self, a: f64) -> PlaneModelState {
        match self {
            Self::Exact(p) => PlaneModelState::Exact(p.rest(a)),
            Self::Bounded(p) => PlaneModelState::Bounded(p.rest(a)),
            Self::Shallow(p) => PlaneModelState::Shallow(p.rest(a)),
        }
    }

    #[inline(always)]
    fn advance(&self, state: &mut PlaneModelState, input: &StepInput<'_>) {
        match (self, state) {
            (Self::Exact(p), PlaneModelState::Exact(s)) => p.advance(s, input),
            (Self::Bounded(p), PlaneModelState::Bounded(s)) => p.advance(s, input),
            (Self::Shallow(p), PlaneModelState::Shallow(s)) => p.advance(s, input),
            _ => mismatch(),
        }
    }

    #[inline]
    fn suspension_moment(&self, state: &PlaneModelState) -> f64 {
        match (self, state) {
            (Self::Exact(p), PlaneModelState::Exact(s)) => p.suspension_moment(s),
            (Self::Bounded(p), PlaneModelState::Bounded(s)) => p.suspension_moment(s),
            (Self::Shallow(p), PlaneModelState::Shallow(s)) => p.suspension_moment(s),
            _ => mismatch(),
        }
    }

    #[inline]
    fn excursion(&self, state: &PlaneModelState) -> f64 {
        match (self, state) {
            (Self::Exact(p), PlaneModelState::Exact(s)) => p.excursion(s),
            (Self::Bounded(p), PlaneModelState::Bounded(s)) => p.excursion(s),
            (Self::Shallow(p), PlaneModelState::Shallow(s)) => p.excursion(s),
            _ => mismatch(),
        }
    }

    #[inline]
    fn view(&self, state: &PlaneModelState) -> Vector4<f64> {
        match (self, state) {
            (Self::Exact(p), PlaneModelState::Exact(s)) => p.view(s),
            (Self::Bounded(p), PlaneModelState::Bounded(s)) => p.view(s),
            (Self::Shallow(p), PlaneModelState::Shallow(s)) => p.view(s),
            _ => mismatch(),
        }
    }

    #[inline]
    fn in_bounds(&self, state: &PlaneModelState) -> bool {
        match (self, state) {
            (Self::Exact(p), PlaneModelState::Exact(s)) => p.in_bounds(s),
            (Self::Bounded(p), PlaneModelState::Bounded(s)) => p.in_bounds(s),
            (Self::Shallow(p), PlaneModelState::Shallow(s)) => p.in_bounds(s),
            _ => mismatch(),
        }
    }

    #[inline]
    fn splits(&self, input: &StepInput<'_>) -> bool {
        match self {
            Self::Exact(p) => p.splits(input),
            Self::Bounded(p) => p.splits(input),
            Self::Shallow(p) => p.splits(input),
        }
    }
}

impl PlaneModel {
    /// The plane of `liquid` for `model`'s plane (`roll` or pitch) at sample step `dt`: the
    /// linear pendulum stepped by `pendulum` (the stepper of the settings' scheme), the
    /// bounded pendulum's RK4 sub-steps at most `max_step`, the shallow water's steps and
    /// cells `shallow`.
    pub fn of(
        model: &TankerModel,
        roll: bool,
        liquid: PlaneLiquid,
        pendulum: PlaneStepper,
        dt: f64,
        max_step: f64,
        shallow: (f64, usize),
    ) -> Result<Self, ParamError> {
        let params = if roll { &model.roll } else { &model.pitch };
        Ok(match liquid {
            PlaneLiquid::Pendulum => Self::Exact(ExactPlane {
                plane: LinearPlane::new(params, model.cargo),
                stepper: pendulum,
            }),
            PlaneLiquid::BoundedPendulum => {
                Self::Bounded(BoundedPlane::of(model, roll, dt, max_step)?)
            }
            PlaneLiquid::ShallowWater => {
                Self::Shallow(ShallowPlane::of(model, dt, shallow.0, shallow.1)?)
            }
        })
    }
}

/// The vehicle: a roll plane and a pitch plane, each its chassis with its liquid, uncoupled
/// as in the paper (§3). The loads and the metrics read the two suspension moments.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle<R = PlaneModel, P = PlaneModel> {
    /// The roll plane.
    pub roll: R,
    /// The pitch plane.
    pub pitch: P,
}

/// The state of a [`Vehicle`]: its roll plane's and its pitch plane's.
pub type VehicleState = (PlaneModelState, PlaneModelState);

impl Vehicle {
    /// The vehicle of `model` with `liquids`, at sample step `dt`: a plane with the linear
    /// pendulum is stepped by `pendulums` (`[roll, pitch]`, the steppers of the settings'
    /// scheme), the bounded pendulum by RK4 sub-steps of at most `max_step`, shallow water in
    /// steps `shallow_step` long on `shallow_cells` cells.
    /// Rigid cargo has no liquid to choose: its planes are the linear ones.
    pub fn of(
        model: &TankerModel,
        liquids: Liquids,
        [roll_pendulum, pitch_pendulum]: [PlaneStepper; 2],
        dt: f64,
        max_step: f64,
        shallow_step: f64,
        shallow_cells: usize,
    ) -> Result<Self, ParamError> {
        liquids.validate()?;
        let shallow = (shallow_step, shallow_cells);
        let liquids = if model.cargo == Cargo::Rigid {
            Liquids::LINEAR
        } else {
            liquids
        };
        Ok(Self {
            roll: PlaneModel::of(
                model,
                true,
                liquids.roll,
                roll_pendulum,
                dt,
                max_step,
                shallow,
            )?,
            pitch: PlaneModel::of(
                model,
                false,
                liquids.pitch,
                pitch_pendulum,
                dt,
                max_step,
                shallow,
            )?,
        })
    }

    /// Whether each plane, roll and pitch, has the linear pendulum (whose linear range the
    /// metrics watch).
    pub fn linear_planes(&self) -> [bool; 2] {
        [&self.roll, &self.pitch].map(|p| matches!(p, PlaneModel::Exact(_)))
    }

    /// Whether both planes have the linear pendulum (the paper's plant, stepped by the
    /// settings' scheme alone).
    pub fn is_linear(&self) -> bool {
        self.linear_planes() == [true, true]
    }

    /// The vehicle's planes as linear pendulums, where both are: the same plant with its
    /// planes' types known when compiled, which the run loop steps without a choice of model
    /// at every step (a single run of the paper's model measured 1.2 to 1.4 times slower
    /// through [`PlaneModel`]'s choice; criterion, `run/winding_road_simulation`).
    pub fn as_linear(&self) -> Option<Vehicle<&ExactPlane, &ExactPlane>> {
        match (&self.roll, &self.pitch) {
            (PlaneModel::Exact(roll), PlaneModel::Exact(pitch)) => Some(Vehicle { roll, pitch }),
            _ => None,
        }
    }
}

impl PlaneModelState {
    /// The linear pendulum's state; panics for another model's (a plane is always given its
    /// own model's state).
    pub fn into_exact(self) -> PlaneState {
        match self {
            Self::Exact(state) => state,
            _ => mismatch(),
        }
    }
}

impl<R: PlaneDynamics, P: PlaneDynamics> SteppedPlant for Vehicle<R, P> {
    type State = (R::State, P::State);

    fn rest(&self, inputs: Inputs) -> Self::State {
        (self.roll.rest(inputs.roll), self.pitch.rest(inputs.pitch))
    }

    #[inline(always)]
    fn advance(&self, state: &mut Self::State, inputs: &StepInputs<'_>) {
        self.roll.advance(&mut state.0, &inputs.roll);
        self.pitch.advance(&mut state.1, &inputs.pitch);
    }

    #[inline]
    fn observe(&self, state: &Self::State) -> Observation {
        Observation {
            roll_moment: self.roll.suspension_moment(&state.0),
            pitch_moment: self.pitch.suspension_moment(&state.1),
            slosh_roll: self.roll.excursion(&state.0),
            slosh_pitch: self.pitch.excursion(&state.1),
        }
    }

    #[inline]
    fn diverged(&self, state: &Self::State) -> Option<Plane> {
        if !self.roll.in_bounds(&state.0) {
            Some(Plane::Roll)
        } else if !self.pitch.in_bounds(&state.1) {
            Some(Plane::Pitch)
        } else {
            None
        }
    }

    #[inline]
    fn planes(&self, state: &Self::State) -> (Vector4<f64>, Vector4<f64>) {
        (self.roll.view(&state.0), self.pitch.view(&state.1))
    }
}
