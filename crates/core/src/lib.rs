//! # slosh-core
//!
//! The plant of a partly filled road tanker and its time steppers.
//!
//! Two uncoupled planar models run side by side: in the roll plane and in the pitch plane,
//! an inverted pendulum (the sprung chassis on a torsional spring and damper) carries a
//! simple pendulum (the sloshing liquid). The roll plane is excited by the lateral
//! acceleration `a_roll = v^2 kappa`, the pitch plane by the deceleration `a_pitch = -dv/dt`.
//! The four suspension forces superpose the static loads and both planes' load transfers;
//! the lateral load transfer ratio (LLTR) of each axle measures how close a wheel is to
//! lifting.
//!
//! * [`tank`]: tank geometry → slosh pendulum (frequency, length, liquid mass and CG);
//! * [`vehicle`]: chassis and suspension parameters, presets, cargo kind;
//! * [`model`]: the validated, resolved tanker;
//! * [`plane`]: linear state-space and nonlinear forms of one plane;
//! * [`stepper`]: exact (first/zero-order hold), paper-lagged and RK4 steppers;
//! * [`integrate`]: what every stepped model shares: one RK4 step, one walk of a step's input
//!   along its breakpoints, one sub-stepping that locates contacts with walls;
//! * [`loads`]: wheel forces and LLTR;
//! * [`run`]: a run over an input history, per-step outputs and per-run metrics;
//! * [`plant`]: the plant interface (equations apart from steppers) and the generic run loop's
//!   traits;
//! * [`coupled`]: the vehicle with a liquid chosen per plane (the bounded pendulum, shallow
//!   water) behind the same run loop;
//! * [`batch`]: many runs of one simulator stepped together in SIMD lanes (one plane's step in
//!   every lane a lane kernel);
//! * [`geometry`], [`statics`]: the liquid of a compartment at any tilt, exact, and the
//!   steady states and static rollover threshold of a tanker with such liquids;
//! * [`dispatch`]: the one place where CPU features are chosen at run time.
//!
//! ```
//! use slosh_core::{Cargo, Channel, Excitation, Preset, Simulator, SolverSettings, TankerModel};
//!
//! let (vehicle, tank) = Preset::Default.params();
//! let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing)?;
//! println!("roll slosh: {:.4} Hz", model.slosh.roll_frequency);
//!
//! // Discretise once, then run as many input histories as needed.
//! let sim = Simulator::new(&model, SolverSettings::default())?;
//! let a_roll: Vec<f64> = (0..=2000).map(|n| if n > 200 { 2.0 } else { 0.0 }).collect();
//! let a_pitch = vec![0.0; a_roll.len()];
//! let exc = Excitation { dt: 0.005, roll: Channel::smooth(&a_roll), pitch: Channel::smooth(&a_pitch) };
//! let metrics = sim.run(&exc, &mut ())?;
//! assert!(metrics.lltr_max > 0.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod batch;
pub mod coupled;
pub mod dispatch;
pub mod error;
pub mod geometry;
pub mod input;
pub mod integrate;
pub mod liquid;
pub mod loads;
pub mod modal;
pub mod model;
pub mod plane;
pub mod plant;
pub mod run;
mod segment;
pub mod statics;
pub mod stepper;
pub mod tank;
pub mod vehicle;

pub use error::{CoreError, ParamError, Plane, SimError};
pub use geometry::SectionShape;
pub use input::{Breakpoint, Channel, Excitation};
pub use model::{Preset, RolloverThreshold, TankerModel};
pub use run::{
    Axle, History, LINEAR_RANGE_LIMIT, RunMetrics, Simulator, SolverSettings, StepOutput, StepSink,
    WheelLift, lagged_amplification_factors,
};
pub use stepper::Scheme;
pub use tank::{GRAVITY, LiquidOverrides, SloshModel, SloshParameters, TankParams};
pub use vehicle::{Cargo, VehicleParams};
