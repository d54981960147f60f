//! slosh-sampler: what varies from run to run of a study, turned into each run's exact input
//! histories, reproducibly, from the study seed and the run index alone.
//!
//! * [`path`]: straights and clothoid-transitioned curves, the built-in `paper-583m` road;
//! * [`maneuver`]: brake-in-turn and winding-road manoeuvres filling [`InputBuffers`];
//! * [`speed`]: constant, random (Matérn-3/2 process) and recorded speed profiles;
//! * [`factors`]: the distributions of random factors, their inverse CDFs and key checks;
//! * [`design`]: full-factorial, Monte-Carlo, Latin-hypercube and Sobol' designs, and the
//!   Saltelli and Morris designs of [`analysis`] as study designs;
//! * [`seed`]: the per-run ChaCha8 streams;
//! * [`normals`]: a run's randomness as a vector of independent standard normals;
//! * [`analysis`]: Saltelli and Morris designs with their Sobol' and Morris estimators, indicator
//!   metrics, and subset simulation of rare events.
//!
//! ```
//! use slosh_sampler::{Design, DesignSpec, GridValues, InputBuffers, ManeuverKind, ManeuverSpec,
//!                     rng_from_seed};
//!
//! // Study: the paper's winding road at 5 % speed COV, two correlation lengths, 3 replicates.
//! let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
//! spec.set_param("speed_cov", 0.05)?;
//! let design = Design::new(
//!     &DesignSpec::Grid(vec![("maneuver.correlation_length".into(), GridValues::List(vec![25.0, 50.0]))]),
//!     3,
//!     42,
//!     &|k| k.strip_prefix("maneuver.").is_some_and(|k| spec.accepts_param(k)),
//! )?;
//! assert_eq!(design.n_runs(), 6);
//!
//! let point = design.point(4); // cell 1 (l_c = 50 m), replicate 1
//! let mut run_spec = spec.clone();
//! for (key, value) in design.factor_names().iter().zip(&point.factors) {
//!     run_spec.set_param(key, *value)?;
//! }
//! let maneuver = run_spec.build()?;
//! let mut buf = InputBuffers::default();
//! let stats = maneuver.generate(0.01, &mut rng_from_seed(point.seed), &mut buf)?;
//! assert!((stats.speed_cov - 0.05).abs() < 1e-12);
//! assert!(buf.len() > 6000); // about 68 s at 8.5 m/s
//! # Ok::<(), slosh_sampler::SamplerError>(())
//! ```
#![deny(missing_docs)]

pub mod analysis;
pub mod design;
pub mod error;
pub mod factors;
mod inputs;
pub mod maneuver;
mod march;
mod normal;
pub mod normals;
pub mod path;
pub mod seed;
pub mod speed;

pub use design::{
    Design, DesignPlace, DesignSpec, Distribution, FactorDistribution, FactorKey, GridValues,
    Method, PointRows, RunPoint,
};
pub use error::SamplerError;
pub use inputs::InputBuffers;
pub use maneuver::{
    BrakeAtSpec, BrakeAtTime, BrakeInTurn, Maneuver, ManeuverKind, ManeuverSpec, PathMetrics,
    SimulatedRun, WindingRoad, simulate_batch_of,
};
pub use path::{Direction, Path, SegmentSpec, TransitionSpec};
pub use seed::{GENERATOR_NAME, rng_from_seed, run_seed};
pub use speed::{ProfileStats, SpeedProfile, SpeedProfileSpec};

/// Every numeric manoeuvre key that [`ManeuverSpec::set_param`] accepts.
pub fn numeric_keys() -> &'static [&'static str] {
    ManeuverSpec::numeric_keys()
}
