//! What a subset simulation reports: each level's summary and samples, the design point,
//! the tail curve and the estimate.

use serde::Serialize;

/// What [`SubsetSimulation::status`] says about a state.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// More levels are needed: call [`SubsetSimulation::step`].
    Running,
    /// The event's threshold was reached: the estimate.
    Converged(Box<SubsetResult>),
}

/// A level as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LevelSummary {
    /// Level index (0 = the independent samples).
    pub level: u32,
    /// The level's `(1 - p0)` quantile `b_j`, the threshold of the next level; on the last
    /// level of a converged simulation the event's threshold `y*`.
    pub threshold: f64,
    /// The level's conditional probability: `p_j = N_c / N` (`p0`), on the last level
    /// `N_F / N`.
    pub conditional_probability: f64,
    /// Accepted chain steps / proposed chain steps (`None` on level 0).
    pub acceptance: Option<f64>,
    /// The pCN correlation the level's chains used (`None` on level 0).
    pub rho: Option<f64>,
    /// Runs evaluated on the level.
    pub runs: u64,
    /// The chain-correlation factor `gamma_j` (0 on level 0, and never below 0).
    pub gamma: f64,
    /// The level's term of `delta^2`: `(1 - p_j) / (p_j N) (1 + gamma_j)`.
    pub cov_squared_term: f64,
}

/// An evaluated sample's place in the simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleLabel {
    /// Sample id (see [`Candidate::sample`]).
    pub sample: u64,
    /// Level.
    pub level: u32,
    /// Chain (level 0: the sample's index).
    pub chain: u32,
    /// Step (level 0: 0).
    pub step: u32,
    /// Whether the chain moved to it (always true on level 0).
    pub accepted: bool,
    /// Its value `Y`.
    pub y: f64,
}

/// What one [`SubsetSimulation::step`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelReport {
    /// The level just completed.
    pub summary: LevelSummary,
    /// Its evaluated samples, in id order.
    pub samples: Vec<SampleLabel>,
}

/// The most likely failure found: the sample in the event with the smallest `|u|`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignPoint {
    /// Its sample id.
    pub sample: u64,
    /// Its level.
    pub level: u32,
    /// `|u|`.
    pub u_norm: f64,
    /// Its value `Y`.
    pub y: f64,
    /// Its standard normals (to rerun it).
    pub u: Vec<f64>,
}

/// A point of the tail curve `P(Y >= y)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TailPoint {
    /// The value `y`.
    pub y: f64,
    /// Estimated `P(Y >= y)`.
    pub probability: f64,
    /// Its coefficient of variation (the levels below it with their chain factors, and the
    /// term of `y`'s own level with that level's `gamma_j`).
    pub cov: f64,
}

/// The outcome of a converged subset simulation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SubsetResult {
    /// The event's threshold `y*`.
    pub threshold: f64,
    /// The estimate of `P(Y >= y*)`.
    pub probability: f64,
    /// Its coefficient of variation `delta` (Au & Beck).
    pub cov: f64,
    /// Per level.
    pub levels: Vec<LevelSummary>,
    /// Runs evaluated in all.
    pub runs: u64,
    /// Runs plain Monte Carlo needs for the same c.o.v.: `(1 - P) / (P cov^2)`.
    pub mc_equivalent_runs: f64,
    /// The failing sample with the smallest `|u|`.
    pub design_point: DesignPoint,
    /// `P(Y >= y)` from the levels, by increasing `y`.
    pub tail: Vec<TailPoint>,
    /// Every evaluated sample, in id order.
    pub samples: Vec<SampleLabel>,
}
