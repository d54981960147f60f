//! One run of a given input history: both planes stepped side by side, loads and LLTR at
//! every sample, per-run metrics, and optional per-step output into a caller's sink.

use crate::coupled::{Liquids, PlaneDynamics, Vehicle, VehicleState};
use crate::error::{ParamError, Plane, SimError, positive};
use crate::input::{Breakpoint, Excitation};
use crate::loads::{LoadModel, WheelForces, axle_lltrs, wheel_forces_of};
use crate::model::TankerModel;
use crate::plant::{Inputs, Observation, StepInputs, SteppedPlant};
use crate::stepper::{PlaneStepper, Scheme, StepInput, lagged_amplification_factor};
use nalgebra::Vector4;

/// Relative slosh angle (rad) beyond which the linear model is not trusted.
pub const LINEAR_RANGE_LIMIT: f64 = 0.35;

/// The bounded pendulums' largest sub-step by default, s: the default sample step, so that
/// they take one exponential step a sample, whose peaks stay within 1 % of RK4 in twenty
/// times finer sub-steps (crates/core/tests/coupled.rs).
pub const LIQUID_STEP: f64 = 0.005;

/// The shallow-water liquid's step in the vehicle by default, s: two samples (its errors
/// against the CFD at this step and [`SHALLOW_CELLS`] are in docs/validation.md).
pub const SHALLOW_STEP: f64 = 0.01;

/// Cells along a compartment of the shallow-water liquid in the vehicle by default (the
/// validated resolution is 32; 24 at 10 ms steps costs a third as much, docs/validation.md).
pub const SHALLOW_CELLS: usize = 24;

/// How a run is integrated.
///
/// | field | default | unit |
/// |---|---|---|
/// | `scheme` | `ExactFoh` | – |
/// | `dt` | 0.005 | s |
/// | `rk4_max_step` (internal step of `Rk4`) | 0.001 | s |
/// | `split_kinks` | `false` | – |
/// | `liquids` | the linear pendulum in both planes | – |
/// | `liquid_step` (sub-step of the bounded pendulums) | 0.005 | s |
/// | `shallow_step` (step of the shallow-water liquid, whole samples) | 0.01 | s |
/// | `shallow_cells` (cells along a compartment) | 24 | – |
///
/// Steps are always split at the input's jumps (without that a jump drops first-order hold
/// to first order). A kink (a breakpoint where the input is continuous but its slope is
/// not) costs only a local `O(dt^2)` error once, so first-order hold stays second order
/// without splitting there; `split_kinks` splits there too, at two matrix exponentials per
/// kink, which makes piecewise-linear inputs exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Time-stepping scheme.
    pub scheme: Scheme,
    /// Sample interval of inputs and outputs, s.
    pub dt: f64,
    /// Largest internal step of the RK4 integrator, s.
    pub rk4_max_step: f64,
    /// Also split steps at kinks (continuous breakpoints).
    pub split_kinks: bool,
    /// The liquid of each plane ([`crate::coupled`]); the linear pendulums are stepped by
    /// `scheme`, any other liquid by its own method.
    pub liquids: Liquids,
    /// Largest sub-step of the bounded pendulums, s: at or above `dt`, one exponential step
    /// a sample (RK4 at the roof); below it, RK4 sub-steps throughout.
    pub liquid_step: f64,
    /// The shallow-water liquid's step, s, rounded to a whole number of samples (at least
    /// one): the chassis takes its moment held between its steps.
    pub shallow_step: f64,
    /// Cells along each compartment of the shallow-water liquid.
    pub shallow_cells: usize,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            scheme: Scheme::ExactFoh,
            dt: 0.005,
            rk4_max_step: 0.001,
            split_kinks: false,
            liquids: Liquids::LINEAR,
            liquid_step: LIQUID_STEP,
            shallow_step: SHALLOW_STEP,
            shallow_cells: SHALLOW_CELLS,
        }
    }
}

/// An axle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axle {
    /// The front axle.
    Front,
    /// The rear axle.
    Rear,
}

impl Axle {
    /// `"front"` or `"rear"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Axle::Front => "front",
            Axle::Rear => "rear",
        }
    }
}

/// The first sample at which a wheel carried no load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelLift {
    /// Sample index.
    pub index: usize,
    /// Time, s.
    pub time: f64,
    /// The axle whose wheel lifted (front if both lifted at the same sample).
    pub axle: Axle,
}

/// Everything one sample of a run produces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutput {
    /// Sample index.
    pub index: usize,
    /// Time, s.
    pub t: f64,
    /// Roll-plane state `[phi, phi', theta, theta']`.
    pub roll: Vector4<f64>,
    /// Pitch-plane state `[phi, phi', theta, theta']`.
    pub pitch: Vector4<f64>,
    /// Roll moment `M_r`, N m.
    pub roll_moment: f64,
    /// Pitch moment `M_p`, N m.
    pub pitch_moment: f64,
    /// Suspension forces FL, FR, RL, RR, N.
    pub forces: WheelForces,
    /// Front-axle LLTR in [0, 1].
    pub lltr_front: f64,
    /// Rear-axle LLTR in [0, 1].
    pub lltr_rear: f64,
}

/// Receives every sample of a run. `()` discards them.
pub trait StepSink {
    /// Called once per sample, in order, starting with the initial state at `t = 0`.
    fn record(&mut self, out: &StepOutput);
}

impl StepSink for () {
    #[inline(always)]
    fn record(&mut self, _: &StepOutput) {}
}

/// A sink that keeps every sample (for single-run time histories).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct History {
    /// The samples in order.
    pub samples: Vec<StepOutput>,
}

impl StepSink for History {
    fn record(&mut self, out: &StepOutput) {
        self.samples.push(*out);
    }
}

/// Per-run results that do not depend on the manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunMetrics {
    /// Number of samples (steps + 1).
    pub samples: usize,
    /// Largest front LLTR.
    pub lltr_front_max: f64,
    /// Largest rear LLTR.
    pub lltr_rear_max: f64,
    /// Largest LLTR of either axle.
    pub lltr_max: f64,
    /// Arithmetic mean of the front LLTR over all samples.
    pub lltr_front_mean: f64,
    /// Arithmetic mean of the rear LLTR over all samples.
    pub lltr_rear_mean: f64,
    /// Arithmetic mean of `max(front, rear)` over all samples.
    pub lltr_mean: f64,
    /// Sample index of the first occurrence of `lltr_max`.
    pub peak_index: usize,
    /// Time of the peak, s.
    pub t_peak: f64,
    /// Axle of the peak (front on a tie).
    pub peak_axle: Axle,
    /// First wheel lift, if any.
    pub wheel_lift: Option<WheelLift>,
    /// Largest |liquid angle relative to the tank| in the roll plane, rad.
    pub slosh_angle_roll_max: f64,
    /// Largest |liquid angle relative to the tank| in the pitch plane, rad.
    pub slosh_angle_pitch_max: f64,
    /// The slosh angle of a plane with the linear pendulum exceeded [`LINEAR_RANGE_LIMIT`]
    /// (the bounded pendulum and shallow water are not linear models: their planes never
    /// set it).
    pub outside_linear_range: bool,
    /// Smallest total front axle load over the run as a fraction of its static load
    /// ([`LoadModel::axle_loads`]; 1 at rest, `<= 0` once the axle lifted as a whole).
    pub axle_load_min_front: f64,
    /// Smallest total rear axle load over the run as a fraction of its static load.
    pub axle_load_min_rear: f64,
    /// An axle's total load fell to zero or below: the axle lifted as a whole, and its LLTR
    /// (1 from then on) says nothing about roll-over.
    pub axle_unload: bool,
}

/// A tanker discretised for one solver setting: build once per configuration, then call
/// [`Simulator::run`] for any number of input histories (from any number of threads).
///
/// ```
/// use slosh_core::{Cargo, Channel, Excitation, Preset, Simulator, SolverSettings, TankerModel};
/// let (vehicle, tank) = Preset::Default.params();
/// let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
/// let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
/// // Two seconds of a 1 m/s^2 lateral step, no braking.
/// let roll = vec![1.0; 401];
/// let pitch = vec![0.0; 401];
/// let exc = Excitation { dt: 0.005, roll: Channel::smooth(&roll), pitch: Channel::smooth(&pitch) };
/// let m = sim.run(&exc, &mut ()).unwrap();
/// assert!(m.lltr_max > 0.0 && m.lltr_max < 1.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Simulator {
    pub(crate) settings: SolverSettings,
    /// The plant every run steps: the linear pendulums of the settings' scheme, or the
    /// liquids the settings chose.
    pub(crate) vehicle: Vehicle,
    pub(crate) loads: LoadModel,
    hint: String,
}

impl Simulator {
    /// Discretises `model` for `settings`.
    pub fn new(model: &TankerModel, settings: SolverSettings) -> Result<Self, ParamError> {
        positive("solver.dt", settings.dt)?;
        positive("solver.rk4_max_step", settings.rk4_max_step)?;
        positive("solver.liquid_step", settings.liquid_step)?;
        positive("solver.shallow_step", settings.shallow_step)?;
        let stepper = |p| {
            PlaneStepper::new(
                p,
                model.cargo,
                settings.scheme,
                settings.dt,
                settings.rk4_max_step,
            )
            .splitting_kinks(settings.split_kinks)
        };
        let hint = if settings.scheme == Scheme::PaperLagged {
            let (r, p) = lagged_amplification_factors(model, settings.dt);
            format!(
                "; its one-step amplification factor is {r:.4} (roll) and {p:.4} (pitch) at \
                 dt = {} s, and above 1 it cannot converge: use exact-foh",
                settings.dt
            )
        } else {
            String::new()
        };
        let vehicle = Vehicle::of(
            model,
            settings.liquids,
            [stepper(&model.roll), stepper(&model.pitch)],
            settings.dt,
            settings.liquid_step,
            settings.shallow_step,
            settings.shallow_cells,
        )?;
        Ok(Self {
            vehicle,
            settings,
            loads: model.loads,
            hint,
        })
    }

    /// The settings this simulator was built for.
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// The vehicle every run steps: each plane's chassis with its liquid (the linear
    /// pendulums, stepped by the settings' scheme, unless the settings chose others).
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// Runs one input history. The plant starts at rest with the first samples.
    ///
    /// `sink` receives every sample; pass `&mut ()` to keep only the metrics.
    pub fn run<S: StepSink>(
        &self,
        exc: &Excitation<'_>,
        sink: &mut S,
    ) -> Result<RunMetrics, SimError> {
        let n = exc.roll.samples.len();
        self.check(exc)?;
        let mut run = self.start_at(
            [exc.roll.samples[0], exc.pitch.samples[0]],
            [exc.roll.breakpoints, exc.pitch.breakpoints],
        );
        run.acc
            .sample(&self.vehicle, &self.loads, 0, 0.0, &run.state, sink);
        self.finish_run(run, exc, 0..n - 1, sink)
    }

    /// A run at rest with its first samples `[roll, pitch]`, with its channels'
    /// breakpoints, before its first sample is recorded.
    pub(crate) fn start_at<'a>(
        &self,
        [roll, pitch]: [f64; 2],
        breakpoints: [&'a [Breakpoint]; 2],
    ) -> RunInProgress<'a, VehicleState> {
        RunInProgress::at_rest(
            &self.vehicle,
            Inputs { roll, pitch },
            breakpoints,
            self.settings.dt,
        )
    }

    /// Takes `run` over `steps` of `exc` (step `i` goes from sample `i` to `i + 1`; the
    /// run's cursors walk `exc`'s breakpoints), recording each new sample, to the end of
    /// `exc`'s samples: its metrics. Linear planes are stepped as such
    /// ([`Vehicle::as_linear`]), any others through their model's choice at each step.
    pub(crate) fn finish_run<S: StepSink>(
        &self,
        run: RunInProgress<'_, VehicleState>,
        exc: &Excitation<'_>,
        steps: std::ops::Range<usize>,
        sink: &mut S,
    ) -> Result<RunMetrics, SimError> {
        let acc = match self.vehicle.as_linear() {
            Some(linear) => {
                let mut run =
                    run.map_state(|(roll, pitch)| (roll.into_exact(), pitch.into_exact()));
                self.step_run(&linear, &mut run, exc, steps, sink)?;
                run.acc
            }
            None => {
                let mut run = run;
                self.step_run(&self.vehicle, &mut run, exc, steps, sink)?;
                run.acc
            }
        };
        Ok(self.finish(acc, exc.roll.samples.len()))
    }

    /// [`Self::finish_run`]'s steps on `vehicle`, these planes of this simulator's.
    fn step_run<R: PlaneDynamics, P: PlaneDynamics, S: StepSink>(
        &self,
        vehicle: &Vehicle<R, P>,
        run: &mut RunInProgress<'_, (R::State, P::State)>,
        exc: &Excitation<'_>,
        steps: std::ops::Range<usize>,
        sink: &mut S,
    ) -> Result<(), SimError> {
        // The steps' `mul_add`s as FMA instructions where the CPU has them: the same results
        // as the C library's `fma`, which the baseline build calls, only faster.
        crate::dispatch::fused(
            #[inline(always)]
            || run_plant(vehicle, &self.loads, run, exc, steps, sink),
        )
        .map_err(|e| self.diverged(e))
    }

    /// The metrics of a run of `samples` samples that gathered `acc`. Only a linear
    /// pendulum has a linear range to leave.
    pub(crate) fn finish(&self, acc: MetricsAccumulator, samples: usize) -> RunMetrics {
        let mut metrics = acc.finish(samples, self.settings.dt, &self.loads);
        let [roll, pitch] = self.vehicle.linear_planes();
        metrics.outside_linear_range = (roll && metrics.slosh_angle_roll_max > LINEAR_RANGE_LIMIT)
            || (pitch && metrics.slosh_angle_pitch_max > LINEAR_RANGE_LIMIT);
        metrics
    }

    /// The error of a run that left the plant's domain at `time` in `plane`.
    fn diverged(&self, (time, plane): (f64, Plane)) -> SimError {
        SimError::Diverged {
            time,
            plane,
            scheme: if self.vehicle.is_linear() {
                self.settings.scheme.as_str()
            } else {
                "the liquids' own steps"
            },
            hint: self.hint.clone(),
        }
    }

    pub(crate) fn check(&self, exc: &Excitation<'_>) -> Result<(), SimError> {
        self.check_inputs(exc, true)
    }

    /// [`Self::check`] without the test that every sample is finite, for callers that test
    /// that on their way through the samples (`crate::batch`).
    pub(crate) fn check_shape(&self, exc: &Excitation<'_>) -> Result<(), SimError> {
        self.check_inputs(exc, false)
    }

    fn check_inputs(&self, exc: &Excitation<'_>, samples_too: bool) -> Result<(), SimError> {
        let n = exc.roll.samples.len();
        if n == 0 || exc.pitch.samples.len() != n {
            return Err(SimError::InvalidInput(format!(
                "roll and pitch need the same, non-zero number of samples (got {} and {})",
                n,
                exc.pitch.samples.len()
            )));
        }
        if (exc.dt - self.settings.dt).abs() > 1e-12 * self.settings.dt {
            return Err(SimError::InvalidInput(format!(
                "inputs sampled at dt = {} s, simulator built for dt = {} s",
                exc.dt, self.settings.dt
            )));
        }
        for (name, ch) in [("a_roll", exc.roll), ("a_pitch", exc.pitch)] {
            if samples_too && let Some(i) = ch.samples.iter().position(|v| !v.is_finite()) {
                return Err(SimError::InvalidInput(format!("{name}[{i}] is not finite")));
            }
            if let Err(t) = check_breakpoints(ch.breakpoints) {
                return Err(SimError::InvalidInput(format!(
                    "{name} breakpoints must be finite and in time order (at t = {t})"
                )));
            }
        }
        Ok(())
    }
}

/// Whether `breakpoints` are finite and in time order, as runs need them; the error is the
/// time of the first that is not.
pub(crate) fn check_breakpoints(breakpoints: &[Breakpoint]) -> Result<(), f64> {
    let mut last = f64::NEG_INFINITY;
    for bp in breakpoints {
        if !(bp.t.is_finite() && bp.before.is_finite() && bp.after.is_finite()) || bp.t < last {
            return Err(bp.t);
        }
        last = bp.t;
    }
    Ok(())
}

/// The lagged scheme's amplification factors `(roll, pitch)` for a model at step `dt`.
pub fn lagged_amplification_factors(model: &TankerModel, dt: f64) -> (f64, f64) {
    (
        lagged_amplification_factor(&model.roll, model.cargo, dt),
        lagged_amplification_factor(&model.pitch, model.cargo, dt),
    )
}

/// A run part-way through: the plant's state, where each channel's breakpoints stand, and
/// the metrics so far.
pub(crate) struct RunInProgress<'a, State> {
    pub(crate) state: State,
    pub(crate) roll_cursor: BreakpointCursor<'a>,
    pub(crate) pitch_cursor: BreakpointCursor<'a>,
    pub(crate) acc: MetricsAccumulator,
}

impl<'a> RunInProgress<'a, ()> {
    /// A run's cursors over its channels' breakpoints `[roll, pitch]` at sample step `dt`
    /// and its empty metrics, without the plant's state (which the lanes hold).
    pub(crate) fn without_state(
        [roll_breakpoints, pitch_breakpoints]: [&'a [Breakpoint]; 2],
        dt: f64,
    ) -> Self {
        Self {
            state: (),
            roll_cursor: BreakpointCursor::new(roll_breakpoints, dt),
            pitch_cursor: BreakpointCursor::new(pitch_breakpoints, dt),
            acc: MetricsAccumulator::new(),
        }
    }
}

impl<'a, State> RunInProgress<'a, State> {
    /// A run of `plant` at rest under `inputs`, with its channels' breakpoints `[roll,
    /// pitch]` at sample step `dt`, before its first sample is recorded.
    pub(crate) fn at_rest<P: SteppedPlant<State = State>>(
        plant: &P,
        inputs: Inputs,
        breakpoints: [&'a [Breakpoint]; 2],
        dt: f64,
    ) -> Self {
        RunInProgress::without_state(breakpoints, dt).map_state(|()| plant.rest(inputs))
    }

    /// The same run with its state mapped by `f`.
    pub(crate) fn map_state<T>(self, f: impl FnOnce(State) -> T) -> RunInProgress<'a, T> {
        RunInProgress {
            state: f(self.state),
            roll_cursor: self.roll_cursor,
            pitch_cursor: self.pitch_cursor,
            acc: self.acc,
        }
    }
}

/// The one run loop: takes `run` of `plant` over `steps` of `exc` (step `i` from sample `i`
/// to `i + 1`; the run's cursors walk `exc`'s breakpoints), records each new sample's loads
/// and metrics, and stops at the first state outside the plant's domain, giving its time
/// and plane.
#[inline(always)]
pub(crate) fn run_plant<P: SteppedPlant, S: StepSink>(
    plant: &P,
    loads: &LoadModel,
    run: &mut RunInProgress<'_, P::State>,
    exc: &Excitation<'_>,
    steps: std::ops::Range<usize>,
    sink: &mut S,
) -> Result<(), (f64, Plane)> {
    let dt = exc.dt;
    let (roll, pitch) = (exc.roll.samples, exc.pitch.samples);
    for i in steps {
        let inputs = StepInputs {
            roll: run.roll_cursor.step(i, roll),
            pitch: run.pitch_cursor.step(i, pitch),
        };
        plant.advance(&mut run.state, &inputs);
        let t1 = (i + 1) as f64 * dt;
        if let Some(plane) = plant.diverged(&run.state) {
            return Err((i as f64 * dt + dt, plane));
        }
        run.acc.sample(plant, loads, i + 1, t1, &run.state, sink);
    }
    Ok(())
}

/// Walks a channel's breakpoints forward, step by step. It holds the breakpoints alone, so
/// that it can run ahead of the samples (`crate::batch` finds its lanes' slow steps before
/// their samples exist); each step is given the samples.
pub(crate) struct BreakpointCursor<'a> {
    breakpoints: &'a [Breakpoint],
    dt: f64,
    eps: f64,
    next: usize,
    /// Time of breakpoint `next` (infinity past the last): steps ending well before it
    /// take the fast path.
    next_t: f64,
}

/// A step that reaches a breakpoint, as its breakpoints set it: the values they give its
/// ends (`None` where the end is the sample's) and the breakpoints inside it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SlowStep<'a> {
    pub(crate) t0: f64,
    pub(crate) start: Option<f64>,
    pub(crate) end: Option<f64>,
    pub(crate) interior: &'a [Breakpoint],
}

impl<'a> SlowStep<'a> {
    /// The step's input, with the samples at its ends.
    #[inline]
    pub(crate) fn input(&self, start: f64, end: f64) -> StepInput<'a> {
        StepInput {
            t0: self.t0,
            start: self.start.unwrap_or(start),
            end: self.end.unwrap_or(end),
            interior: self.interior,
        }
    }
}

impl<'a> BreakpointCursor<'a> {
    pub(crate) fn new(breakpoints: &'a [Breakpoint], dt: f64) -> Self {
        Self {
            breakpoints,
            dt,
            // Breakpoints this close to a sample are taken to fall on it.
            eps: 1e-9 * dt,
            next: 0,
            next_t: breakpoints.first().map_or(f64::INFINITY, |b| b.t),
        }
    }

    /// The first step from step `i` on that reaches a breakpoint (and so needs
    /// [`Self::slow_step`]); `usize::MAX` if none does. Steps before it take the fast path:
    /// their input runs from `samples[j]` to `samples[j + 1]` and the cursor does not move.
    pub(crate) fn first_slow_step(&self, i: usize) -> usize {
        if self.next_t == f64::INFINITY {
            return usize::MAX;
        }
        // The same test as `step`'s fast path, so both agree to the last bit.
        let fast = |j: usize| self.next_t > j as f64 * self.dt + self.dt + self.eps;
        let estimate = ((self.next_t - self.eps) / self.dt - 1.0).floor();
        let mut j = if estimate > i as f64 {
            estimate as usize
        } else {
            i
        };
        while fast(j) {
            j += 1;
        }
        while j > i && !fast(j - 1) {
            j -= 1;
        }
        j
    }

    /// The input over step `i` (from sample `i` to `i + 1` of `samples`).
    #[inline(always)]
    pub(crate) fn step(&mut self, i: usize, samples: &[f64]) -> StepInput<'a> {
        let t0 = i as f64 * self.dt;
        if self.next_t > t0 + self.dt + self.eps {
            return StepInput {
                t0,
                start: samples[i],
                end: samples[i + 1],
                interior: &[],
            };
        }
        self.slow_step(i).input(samples[i], samples[i + 1])
    }

    /// What the breakpoints make of step `i`, moving the cursor past those it reaches
    /// (nothing, on the fast path).
    pub(crate) fn step_ahead(&mut self, i: usize) -> SlowStep<'a> {
        let t0 = i as f64 * self.dt;
        if self.next_t > t0 + self.dt + self.eps {
            return SlowStep {
                t0,
                start: None,
                end: None,
                interior: &[],
            };
        }
        self.slow_step(i)
    }

    /// Step `i`, which reaches a breakpoint: moves the cursor past it.
    #[inline(never)]
    fn slow_step(&mut self, i: usize) -> SlowStep<'a> {
        let t0 = i as f64 * self.dt;
        let t1 = t0 + self.dt;
        let bps = self.breakpoints;
        let (mut start, mut end) = (None, None);
        // Skip breakpoints behind this step; one on the step's start sets its start value.
        while self.next < bps.len() && bps[self.next].t <= t0 + self.eps {
            if bps[self.next].t >= t0 - self.eps {
                start = Some(bps[self.next].after);
            }
            self.next += 1;
        }
        let first = self.next;
        let mut last = first;
        while last < bps.len() && bps[last].t < t1 - self.eps {
            last += 1;
        }
        if last < bps.len() && bps[last].t <= t1 + self.eps {
            end = Some(bps[last].before);
        }
        self.next = last;
        self.next_t = bps.get(last).map_or(f64::INFINITY, |b| b.t);
        SlowStep {
            t0,
            start,
            end,
            interior: &bps[first..last],
        }
    }
}

/// Running maxima and sums for [`RunMetrics`].
pub(crate) struct MetricsAccumulator {
    pub(crate) front_max: f64,
    pub(crate) rear_max: f64,
    pub(crate) best: f64,
    pub(crate) peak_index: usize,
    pub(crate) peak_axle: Axle,
    pub(crate) sum_front: f64,
    pub(crate) sum_rear: f64,
    pub(crate) sum_max: f64,
    pub(crate) lift: Option<WheelLift>,
    pub(crate) slosh_roll: f64,
    pub(crate) slosh_pitch: f64,
    /// Smallest halves of the front and rear axle loads so far, N (doubled when the run is
    /// finished).
    pub(crate) front_half_min: f64,
    pub(crate) rear_half_min: f64,
}

impl MetricsAccumulator {
    pub(crate) fn new() -> Self {
        Self {
            front_max: 0.0,
            rear_max: 0.0,
            best: -1.0,
            peak_index: 0,
            peak_axle: Axle::Front,
            sum_front: 0.0,
            sum_rear: 0.0,
            sum_max: 0.0,
            lift: None,
            slosh_roll: 0.0,
            slosh_pitch: 0.0,
            front_half_min: f64::INFINITY,
            rear_half_min: f64::INFINITY,
        }
    }

    #[inline(always)]
    pub(crate) fn sample<P: SteppedPlant, S: StepSink>(
        &mut self,
        plant: &P,
        loads: &LoadModel,
        index: usize,
        t: f64,
        state: &P::State,
        sink: &mut S,
    ) {
        let o = plant.observe(state);
        let (forces, front, rear) = self.add(loads, index, t, o);
        let (roll, pitch) = plant.planes(state);
        sink.record(&StepOutput {
            index,
            t,
            roll,
            pitch,
            roll_moment: o.roll_moment,
            pitch_moment: o.pitch_moment,
            forces,
            lltr_front: front,
            lltr_rear: rear,
        });
    }

    /// Adds one sample, given what the metrics read of its state; returns its forces and
    /// LLTR.
    #[inline(always)]
    fn add(
        &mut self,
        loads: &LoadModel,
        index: usize,
        t: f64,
        o: Observation,
    ) -> (WheelForces, f64, f64) {
        let Observation {
            roll_moment,
            pitch_moment,
            slosh_roll,
            slosh_pitch,
        } = o;
        let (halves, transfers) = loads.halves_and_transfers(roll_moment, pitch_moment);
        let [front_half, rear_half] = halves;
        let forces = wheel_forces_of(halves, transfers);
        self.front_half_min = self.front_half_min.min(front_half);
        self.rear_half_min = self.rear_half_min.min(rear_half);
        let ([front, rear], [front_lift, rear_lift]) = axle_lltrs(halves, transfers);
        self.front_max = self.front_max.max(front);
        self.rear_max = self.rear_max.max(rear);
        let worst = front.max(rear);
        if worst > self.best {
            self.best = worst;
            self.peak_index = index;
            self.peak_axle = if front >= rear {
                Axle::Front
            } else {
                Axle::Rear
            };
        }
        self.sum_front += front;
        self.sum_rear += rear;
        self.sum_max += worst;
        if self.lift.is_none() && (front_lift || rear_lift) {
            self.lift = Some(WheelLift {
                index,
                time: t,
                axle: if front_lift { Axle::Front } else { Axle::Rear },
            });
        }
        self.slosh_roll = self.slosh_roll.max(slosh_roll);
        self.slosh_pitch = self.slosh_pitch.max(slosh_pitch);
        (forces, front, rear)
    }

    /// The metrics of a run of `samples` samples at step `dt`, with the static axle loads of
    /// `loads`.
    pub(crate) fn finish(self, samples: usize, dt: f64, loads: &LoadModel) -> RunMetrics {
        let n = samples as f64;
        RunMetrics {
            samples,
            lltr_front_max: self.front_max,
            lltr_rear_max: self.rear_max,
            lltr_max: self.best,
            lltr_front_mean: self.sum_front / n,
            lltr_rear_mean: self.sum_rear / n,
            lltr_mean: self.sum_max / n,
            peak_index: self.peak_index,
            t_peak: self.peak_index as f64 * dt,
            peak_axle: self.peak_axle,
            wheel_lift: self.lift,
            slosh_angle_roll_max: self.slosh_roll,
            slosh_angle_pitch_max: self.slosh_pitch,
            // Only the simulator knows which planes have a linear range (`Simulator::finish`).
            outside_linear_range: false,
            // Twice the half loads: exactly the axle loads' minima.
            axle_load_min_front: 2.0 * self.front_half_min / loads.front_static,
            axle_load_min_rear: 2.0 * self.rear_half_min / loads.rear_static,
            axle_unload: self.front_half_min <= 0.0 || self.rear_half_min <= 0.0,
        }
    }
}

/// The run loop through the CPU dispatch (`crate::dispatch`), tested here since the dispatch
/// knows nothing of runs.
#[cfg(test)]
mod dispatch_tests {
    use super::{History, RunInProgress, run_plant};
    use crate::input::{Breakpoint, Channel, Excitation};
    use crate::plant::{Inputs, PlanarPlant, PlanarStepper, Stepped};
    use crate::stepper::{PlaneStepper, Scheme};
    use crate::{Cargo, Preset, Simulator, SolverSettings, TankerModel};

    /// A run stepped through [`crate::dispatch::fused`] (FMA instructions where the CPU has them) and
    /// the same run stepped by the portable loop (the C library's `fma`) agree to the bit, at
    /// every sample and in every metric.
    #[test]
    fn fused_and_portable_runs_give_the_same_bits() {
        let (vehicle, tank) = Preset::Default.params();
        let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
        let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
        let n = 3001;
        let roll: Vec<f64> = (0..n).map(|i| 2.0 * (i as f64 * 0.004).sin()).collect();
        let pitch: Vec<f64> = (0..n).map(|i| if i > 700 { 3.5 } else { 0.0 }).collect();
        let jump = [Breakpoint {
            t: 3.5025,
            before: 0.0,
            after: 3.5,
        }];
        let exc = Excitation {
            dt: 0.005,
            roll: Channel::smooth(&roll),
            pitch: Channel {
                samples: &pitch,
                breakpoints: &jump,
            },
        };
        let mut fused = History::default();
        let fused_metrics = sim.run(&exc, &mut fused).unwrap();

        // The same plant as the paper's planar one, whose stepper is not fused.
        let stepper = |p| PlaneStepper::new(p, model.cargo, Scheme::ExactFoh, 0.005, 0.001);
        let planar = Stepped {
            plant: &PlanarPlant::of(&model),
            stepper: &PlanarStepper {
                roll: stepper(&model.roll),
                pitch: stepper(&model.pitch),
            },
        };
        let mut portable = History::default();
        let mut run = RunInProgress::at_rest(
            &planar,
            Inputs {
                roll: roll[0],
                pitch: pitch[0],
            },
            [&[], &jump],
            0.005,
        );
        run.acc
            .sample(&planar, &sim.loads, 0, 0.0, &run.state, &mut portable);
        run_plant(&planar, &sim.loads, &mut run, &exc, 0..n - 1, &mut portable).unwrap();
        let portable_metrics = sim.finish(run.acc, n);
        assert_eq!(fused_metrics, portable_metrics);
        let bits = |h: &History| -> Vec<u64> {
            h.samples
                .iter()
                .flat_map(|s| s.roll.iter().chain(s.pitch.iter()).copied())
                .map(f64::to_bits)
                .collect()
        };
        assert_eq!(bits(&fused), bits(&portable));
    }
}
